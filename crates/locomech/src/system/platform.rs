//! A robot on a translating platform: the mechanical (external) connection.
//!
//! The robot's wheels roll on the platform, so its constraints — and its local connection
//! `A_int` — involve velocities relative to the platform; its kinetic energy involves inertial
//! velocities, platform velocity plus relative velocity. For bodies `k` of mass `m_k` at
//! body-frame positions `p_k(b)` and a platform of mass `M_p`, the Lagrangian
//!
//! `L = ½ Σ_k (m_k |ẋ_p + Rot(θ) V_k|² + I_k ω_k²) + ½ M_p |ẋ_p|²`,
//! `V_k = ξ_lin + ξ_θ perp(p_k) + ∂p_k/∂b ḃ`, `ω_k = ξ_θ + ∂ψ_k/∂b ḃ`
//!
//! has the conserved platform momentum `p = ∂L/∂ẋ_p = M ẋ_p + Rot(θ) Σ_k m_k V_k` with
//! `M = M_p + Σ m_k`. With `ξ = −A_int ḃ` this gives
//! `ẋ_p = −Rot(θ) A_ext(b) ḃ + p/M`, `A_ext = (1/M) Σ_k m_k (∂p_k − A_lin − perp(p_k) A_θ)`,
//! and from rest, in the robot's body frame, `(u̇_p, v̇_p) = −A_ext(b) ḃ`. `A_ext` does not
//! depend on the inertias `I_k`, and for equal link masses scales with `M^l/(3M^l + M^p)`.
//! Together `A_int` and `A_ext` form the stratified bundle of the paper.

// Indexing cannot panic here: fixed 2×NB and 3×NB matrices indexed below their const dimensions.
#![allow(clippy::indexing_slicing)]

use crate::Scalar;
use crate::connection::{ConnectionError, LocalConnection};
use crate::lie::rot;
use crate::param::{InvalidParameter, non_negative, positive};
use crate::system::RigidBodies;
use crate::system::wheeled_chain::WheeledChain;
use nalgebra::{SMatrix, SVector};

/// Normalised determinant `|det A_ext| / (‖row u‖ ‖row v‖)` below which `A_ext` is treated as
/// not invertible.
pub const INVERTIBILITY_TOLERANCE: f64 = 1e-9;

/// A kinematic robot of `NK` rigid bodies on a platform that translates freely.
#[derive(Debug, Clone, PartialEq)]
pub struct OnPlatform<S, const NK: usize> {
    robot: S,
    masses: [f64; NK],
    inertias: [f64; NK],
    platform_mass: f64,
    /// `m_k / M`: `A_ext` depends on the masses only through these (no overflow at extreme
    /// masses, no division of dual numbers).
    fractions: [f64; NK],
}

impl OnPlatform<WheeledChain, 3> {
    /// The paper's robot on a platform: links of mass `Ml` and inertia `J`, platform mass `Mp`.
    ///
    /// ```
    /// use locomech::system::platform::OnPlatform;
    /// use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
    /// use locomech::connection::LocalConnection;
    /// let chain = WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap();
    /// let p = OnPlatform::wheeled_chain(chain, 1.0, 0.1, 1.0).unwrap();
    /// assert_eq!(p.total_mass(), 4.0);
    /// let a = p.connection_at([0.5, -0.3]).unwrap();
    /// assert!(a.iter().all(|v| v.is_finite()));
    /// ```
    ///
    /// # Errors
    /// [`InvalidParameter`] for a non-positive mass, a negative inertia or a non-positive platform mass.
    pub fn wheeled_chain(chain: WheeledChain, ml: f64, j: f64, mp: f64) -> Result<Self, InvalidParameter> {
        positive("Ml", ml)?;
        non_negative("J", j)?;
        positive("Mp", mp)?;
        Self::new(chain, [ml; 3], [j; 3], mp)
    }
}

impl<S, const NK: usize> OnPlatform<S, NK> {
    /// A robot with body masses, body inertias and a platform mass.
    ///
    /// # Errors
    /// [`InvalidParameter`] for a non-positive mass, a negative inertia or a non-positive platform mass.
    pub fn new(robot: S, masses: [f64; NK], inertias: [f64; NK], platform_mass: f64) -> Result<Self, InvalidParameter> {
        for (k, m) in masses.iter().enumerate() {
            positive(&format!("m{}", k + 1), *m)?;
        }
        for (k, i) in inertias.iter().enumerate() {
            non_negative(&format!("J{}", k + 1), *i)?;
        }
        positive("Mp", platform_mass)?;
        // M = M_p + Σ m_k, summed scaled so that masses near f64::MAX do not overflow
        let big = masses.iter().fold(platform_mass, |m, v| m.max(*v));
        let total_scaled = masses.iter().fold(platform_mass / big, |acc, m| acc + m / big);
        let fractions = masses.map(|m| (m / big) / total_scaled);
        Ok(Self {
            robot,
            masses,
            inertias,
            platform_mass,
            fractions,
        })
    }

    /// The robot.
    pub fn robot(&self) -> &S {
        &self.robot
    }

    /// `M = M_p + Σ m_k`.
    pub fn total_mass(&self) -> f64 {
        self.platform_mass + self.masses.iter().sum::<f64>()
    }

    /// The platform mass.
    pub fn platform_mass(&self) -> f64 {
        self.platform_mass
    }
}

impl<S, const NK: usize> OnPlatform<S, NK> {
    /// `Σ_k (m_k/M) (s ∂p_k − A_lin − perp(p_k) A_θ)` for a given `A_int` (`A_ext` when
    /// `s = 1`).
    fn weighted<T: Scalar, const NB: usize>(
        &self,
        b: &SVector<T, NB>,
        a: &SMatrix<T, 3, NB>,
        scale: T,
    ) -> SMatrix<T, 2, NB>
    where
        S: LocalConnection<3, NB> + RigidBodies<NK, NB>,
    {
        let bodies = self.robot.bodies(b);
        let mut out = SMatrix::<T, 2, NB>::zeros();
        for (body, &m) in bodies.iter().zip(&self.fractions) {
            let m = T::cst(m);
            let p = body.position;
            for j in 0..NB {
                out[(0, j)] += m * (body.d_position[(0, j)] * scale - a[(0, j)] + p[1] * a[(2, j)]);
                out[(1, j)] += m * (body.d_position[(1, j)] * scale - a[(1, j)] - p[0] * a[(2, j)]);
            }
        }
        out
    }

    /// `A_int` and `A_ext` at one shape (the stratified bundle).
    ///
    /// # Errors
    /// [`ConnectionError`] at singular or non-finite shapes, or where `A_ext` overflows.
    pub fn stratified<T: Scalar, const NB: usize>(
        &self,
        b: &SVector<T, NB>,
    ) -> Result<(SMatrix<T, 3, NB>, SMatrix<T, 2, NB>), ConnectionError>
    where
        S: LocalConnection<3, NB> + RigidBodies<NK, NB>,
    {
        let a = self.robot.connection(b)?;
        let ext = self.weighted(b, &a, T::one());
        if ext.iter().any(|v| !v.value().is_finite()) {
            return Err(ConnectionError::NotRepresentable {
                shape: b.iter().map(|v| v.value()).collect(),
            });
        }
        Ok((a, ext))
    }

    /// The platform's inertial velocity `ẋ_p = −Rot(θ) A_ext(b) ḃ + p/M` for platform
    /// momentum `p` (the paper's Eq. simple-reconstruction).
    ///
    /// # Errors
    /// [`ConnectionError`] at singular or non-finite shapes.
    pub fn platform_velocity<const NB: usize>(
        &self,
        theta: f64,
        b: [f64; NB],
        b_dot: [f64; NB],
        p: [f64; 2],
    ) -> Result<[f64; 2], ConnectionError>
    where
        S: LocalConnection<3, NB> + RigidBodies<NK, NB>,
    {
        let a = self.connection_at(b)?;
        let v = -(rot(theta) * a * SVector::<f64, NB>::from(b_dot)) + SVector::<f64, 2>::from(p) / self.total_mass();
        Ok([v[0], v[1]])
    }

    /// The total linear momentum `∂L/∂ẋ_p` of robot and platform, in the inertial frame, for
    /// robot heading `theta`, robot body velocity `xi`, shape velocity `b_dot` and platform
    /// velocity `xp_dot` (all independent: no constraint is assumed).
    pub fn momentum<const NB: usize>(
        &self,
        theta: f64,
        b: [f64; NB],
        xi: [f64; 3],
        b_dot: [f64; NB],
        xp_dot: [f64; 2],
    ) -> [f64; 2]
    where
        S: LocalConnection<3, NB> + RigidBodies<NK, NB>,
    {
        let bodies = self.robot.bodies(&SVector::<f64, NB>::from(b));
        let r = rot(theta);
        let mut p = SVector::<f64, 2>::from(xp_dot) * self.platform_mass;
        for (body, &m) in bodies.iter().zip(&self.masses) {
            let v_body = SVector::<f64, 2>::new(xi[0] - xi[2] * body.position[1], xi[1] + xi[2] * body.position[0])
                + body.d_position * SVector::<f64, NB>::from(b_dot);
            p += (SVector::<f64, 2>::from(xp_dot) + r * v_body) * m;
        }
        [p[0], p[1]]
    }

    /// The kinetic energy of robot and platform (same arguments as [`Self::momentum`]).
    pub fn kinetic_energy<const NB: usize>(
        &self,
        theta: f64,
        b: [f64; NB],
        xi: [f64; 3],
        b_dot: [f64; NB],
        xp_dot: [f64; 2],
    ) -> f64
    where
        S: LocalConnection<3, NB> + RigidBodies<NK, NB>,
    {
        let bd = SVector::<f64, NB>::from(b_dot);
        let bodies = self.robot.bodies(&SVector::<f64, NB>::from(b));
        let r = rot(theta);
        let vp = SVector::<f64, 2>::from(xp_dot);
        let mut e = 0.5 * self.platform_mass * vp.norm_squared();
        for ((body, &m), &inertia) in bodies.iter().zip(&self.masses).zip(&self.inertias) {
            let v_body = SVector::<f64, 2>::new(xi[0] - xi[2] * body.position[1], xi[1] + xi[2] * body.position[0])
                + body.d_position * bd;
            let w = xi[2] + body.d_heading.dot(&bd);
            e += 0.5 * m * (vp + r * v_body).norm_squared() + 0.5 * inertia * w * w;
        }
        e
    }
}

impl<S, const NK: usize, const NB: usize> LocalConnection<2, NB> for OnPlatform<S, NK>
where
    S: LocalConnection<3, NB> + RigidBodies<NK, NB>,
{
    /// `A_ext(b)`, with `(u̇_p, v̇_p) = −A_ext ḃ` from rest.
    fn connection<T: Scalar>(&self, b: &SVector<T, NB>) -> Result<SMatrix<T, 2, NB>, ConnectionError> {
        Ok(self.stratified(b)?.1)
    }

    /// With `A_int = N/s`: `A_ext = [(1/M) Σ m_k (s ∂p_k − N_lin − perp(p_k) N_θ)] / s`.
    fn fraction<T: Scalar>(&self, b: &SVector<T, NB>) -> Result<(SMatrix<T, 2, NB>, T), ConnectionError> {
        let (n, s) = self.robot.fraction(b)?;
        Ok((self.weighted(b, &n, s), s))
    }

    fn singularity_measure<T: Scalar>(&self, b: &SVector<T, NB>) -> T {
        self.robot.singularity_measure(b)
    }
}

impl<S> OnPlatform<S, 3>
where
    S: LocalConnection<3, 2> + RigidBodies<3, 2>,
{
    /// `det A_ext / (‖row u‖ ‖row v‖)`: zero where the platform cannot drive the shape in every
    /// direction (`α1 = −α2` for the equal-link chain).
    ///
    /// # Errors
    /// [`ConnectionError`] at singular or non-finite shapes.
    pub fn invertibility(&self, b: [f64; 2]) -> Result<f64, ConnectionError> {
        self.invertibility_of(&SVector::<f64, 2>::from(b))
    }

    /// [`Self::invertibility`] for any scalar (its exact gradient in dual numbers).
    ///
    /// # Errors
    /// [`ConnectionError`] at singular or non-finite shapes.
    pub fn invertibility_of<T: Scalar>(&self, b: &SVector<T, 2>) -> Result<T, ConnectionError> {
        let a = self.connection(b)?;
        let norms = a.row(0).norm() * a.row(1).norm();
        let det = a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)];
        Ok(if norms.value() > 0.0 { det / norms } else { T::zero() })
    }

    /// The shape velocity `ḃ = −A_ext(b)⁻¹ (u̇_p, v̇_p)` that body-frame platform velocities
    /// produce in a passive robot (from rest).
    ///
    /// # Errors
    /// [`ConnectionError`] at singular shapes of `A_int` or where `A_ext` is not invertible.
    pub fn shape_velocity(&self, b: [f64; 2], platform: [f64; 2]) -> Result<[f64; 2], ConnectionError> {
        let a = self.connection_at(b)?;
        let norms = a.row(0).norm() * a.row(1).norm();
        let det = a.determinant();
        if det.is_nan() || det.abs() < INVERTIBILITY_TOLERANCE * norms {
            return Err(ConnectionError::SingularShape {
                shape: b.to_vec(),
                reason: format!(
                    "A_ext is not invertible there (normalised det A_ext = {:.1e}; α1 = −α2 for equal links)",
                    if norms > 0.0 { det / norms } else { 0.0 }
                ),
            });
        }
        let inv = SMatrix::<f64, 2, 2>::new(a[(1, 1)], -a[(0, 1)], -a[(1, 0)], a[(0, 0)]) / det;
        let v = -(inv * SVector::<f64, 2>::from(platform));
        Ok([v[0], v[1]])
    }
}
