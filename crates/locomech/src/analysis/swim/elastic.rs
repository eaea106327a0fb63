//! Passive swimmers with elastic joints, moved only by the fluid, and the inverse flow problem:
//! the incompressible linear flow that makes such a swimmer perform a wanted gait.
//!
//! Joint `j` carries a spring with torque `−k_j (b_j − b_rest,j)` (`k_j > 0`). Without
//! inertia the fluid's loads balance: zero net force and torque on the body, and at each joint
//! the fluid's moment on the links beyond it ([`ViscousChain::drag_loads`]) balances the
//! spring's. The drag is linear in the motion relative to the fluid, so in a linear flow
//! `u = U + Γ X` (world frame) the joint balance reads, with the body free,
//!
//! ```text
//! M(b) ḃ + K (b − b_rest) = τ_flow(b, θ; Γ) ,
//! ```
//!
//! `M` the power metric ([`ViscousChain::power_metric`]) and `τ_flow` the flow's torques on the
//! swimmer held at its shape ([`ViscousChain::held_joint_torques`]), linear in `Γ`. The body
//! velocity is then the connection's plus the drift, `ξ = −A(b) ḃ + ξ_flow(g, b)`.
//!
//! * **Forward** ([`passive_swim`]): given `Γ(t)`, solve for `ḃ` and `ξ` and integrate the
//!   shape and the world pose.
//! * **Inverse** ([`inverse_flow`]): given a gait `b(t)`, the left side is known; `τ_flow` sees
//!   only the strain of `Γ` (a uniform velocity and a rotation of the fluid are rigid motions
//!   that load no joint), so with `Γ` traceless `τ_flow = C(b, θ) (E₁₁, E₁₂)`, `C` an `NB × 2`
//!   matrix. The least-norm `Γ` (Frobenius norm `‖Γ‖² = 2(E₁₁² + E₁₂²) + 2ω²`, `ω` the rotation)
//!   is the pure strain `C⁺ (M ḃ + K (b − b_rest))`, with no rotation and `U = 0`. Where the
//!   wanted torques are not in the range of `C` — for more than two joints almost always, and
//!   at the straight shape, where a strain loads no joint at all — the problem has no solution
//!   and [`InverseFlowError::Unreachable`] says so. The heading enters only through the
//!   rotation of the strain into the body frame, and `θ̇` does not depend on the pose, so the
//!   world pose is integrated along.
//!
//! [`LeastNormFlow`] is the inverse's `Γ(t)` as a [`Flow`] (the heading by Gauss–Legendre
//! quadrature of `θ̇`), so the forward problem can be run in it: the swimmer then performs the
//! wanted gait.

// Indexing cannot panic here: fixed-size states and the NB ≤ MAX_LINKS − 1 joints.
#![allow(clippy::indexing_slicing)]

use super::{Flow, MAX_SAMPLES};
use crate::connection::ConnectionError;
use crate::gait::Gait;
use crate::lie::Pose;
use crate::ode::{OdeError, OdeOptions, OdeStats, OdeSystem, Sampler, integrate};
use crate::param::{InvalidParameter, finite, positive};
use crate::system::chain::MAX_LINKS;
use crate::system::viscous_chain::ViscousChain;
use nalgebra::{SMatrix, SVector};

/// The state of a passive swim: `[x, y, θ, b₁ … b_NB]`, padded to the largest chain.
const STATE: usize = MAX_LINKS + 2;

/// The relative residual above which wanted joint torques count as out of a strain's reach.
pub const REACH_TOLERANCE: f64 = 1e-8;

/// The singular-value ratio of the strain's torque map below which a direction counts as lost:
/// near a shape where the map loses rank the strain needed grows like the inverse distance, and
/// a gait that crosses such a shape needs an unbounded flow.
pub const RANK_TOLERANCE: f64 = 1e-8;

/// A swimmer whose joints are springs: torque `−k_j (b_j − b_rest,j)`.
#[derive(Debug, Clone, PartialEq)]
pub struct ElasticSwimmer<const NB: usize> {
    chain: ViscousChain<NB>,
    stiffness: [f64; NB],
    rest: [f64; NB],
}

/// Why an inverse flow or a passive swim could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InverseFlowError {
    /// A setting is out of range.
    #[error(transparent)]
    Parameter(#[from] InvalidParameter),
    /// The drag balance failed at a shape.
    #[error(transparent)]
    Connection(#[from] ConnectionError),
    /// No incompressible linear flow gives the wanted shape velocity.
    #[error(
        "no incompressible linear flow makes the elastic swimmer take shape velocity {b_dot:?} at shape {shape:?}{}: the joint torques this needs are not ones a strain can exert (relative residual {residual:.3e}; a strain exerts torques of rank {rank} at this shape)",
        t.map_or(String::new(), |t| format!(" (t = {t})"))
    )]
    Unreachable {
        /// The time along the gait, if known.
        t: Option<f64>,
        /// The shape.
        shape: Vec<f64>,
        /// The wanted shape velocity.
        b_dot: Vec<f64>,
        /// `‖C e − τ‖ / ‖τ‖` of the least-squares strain.
        residual: f64,
        /// The rank of `C` (0, 1 or 2).
        rank: usize,
    },
    /// The integration failed.
    #[error("the swimmer's motion could not be integrated: {0}")]
    Integration(OdeError<()>),
}

impl From<OdeError<InverseFlowError>> for InverseFlowError {
    fn from(e: OdeError<InverseFlowError>) -> Self {
        let plain = match e {
            OdeError::System { t, source } => return source.at_time(t),
            OdeError::NonFinite { t } => OdeError::NonFinite { t },
            OdeError::StepSizeTooSmall { t } => OdeError::StepSizeTooSmall { t },
            OdeError::MaxSteps { t, max_steps } => OdeError::MaxSteps { t, max_steps },
            OdeError::TooMuchWork {
                t,
                t_end,
                steps,
                estimated,
                max_steps,
            } => OdeError::TooMuchWork {
                t,
                t_end,
                steps,
                estimated,
                max_steps,
            },
            OdeError::InvalidRequest { reason } => OdeError::InvalidRequest { reason },
        };
        InverseFlowError::Integration(plain)
    }
}

impl InverseFlowError {
    /// The same error, placed at time `t` along the gait if it is an unreachable shape.
    fn at_time(self, t: f64) -> Self {
        match self {
            InverseFlowError::Unreachable {
                shape,
                b_dot,
                residual,
                rank,
                ..
            } => InverseFlowError::Unreachable {
                t: Some(t),
                shape,
                b_dot,
                residual,
                rank,
            },
            other => other,
        }
    }
}

/// The least-norm flow at one instant ([`ElasticSwimmer::least_norm_gradient`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseInstant<const NB: usize> {
    /// The traceless symmetric velocity gradient `Γ` (world frame, `Γ[r][c] = ∂u_r/∂X_c`).
    pub gradient: [[f64; 2]; 2],
    /// `U = −Γ X₀`: the flow `U + Γ X` is at rest at the body frame's origin `X₀`.
    pub velocity: [f64; 2],
    /// The body velocity `ξ` it gives (body frame), relative to the fluid at its origin.
    pub body_velocity: [f64; 3],
    /// The joint torques the flow must exert, `M ḃ + K (b − b_rest)`.
    pub torques: [f64; NB],
}

impl<const NB: usize> ElasticSwimmer<NB> {
    /// A swimmer with springs of stiffness `stiffness[j]` at rest at `rest`.
    ///
    /// ```
    /// use locomech::analysis::swim::elastic::ElasticSwimmer;
    /// use locomech::system::viscous_chain::ViscousChain;
    /// use locomech::system::wheeled_chain::BodyFrame;
    /// let purcell = ViscousChain::purcell(2.0, BodyFrame::Middle).unwrap();
    /// assert!(ElasticSwimmer::new(purcell.clone(), [1.0, 2.0], [0.0; 2]).is_ok());
    /// assert!(ElasticSwimmer::new(purcell.clone(), [1.0, 0.0], [0.0; 2]).is_err());
    /// assert!(ElasticSwimmer::uniform(purcell, f64::NAN).is_err());
    /// ```
    ///
    /// # Errors
    /// [`InvalidParameter`] for a stiffness that is not finite and positive, or a rest angle
    /// that is not finite.
    pub fn new(chain: ViscousChain<NB>, stiffness: [f64; NB], rest: [f64; NB]) -> Result<Self, InvalidParameter> {
        for (j, k) in stiffness.iter().enumerate() {
            positive(&format!("joint stiffness k{}", j + 1), *k)?;
        }
        for (j, r) in rest.iter().enumerate() {
            finite(&format!("rest angle b{}", j + 1), *r)?;
        }
        Ok(Self { chain, stiffness, rest })
    }

    /// Every joint with stiffness `k`, at rest straight.
    ///
    /// # Errors
    /// As [`Self::new`].
    pub fn uniform(chain: ViscousChain<NB>, k: f64) -> Result<Self, InvalidParameter> {
        Self::new(chain, [k; NB], [0.0; NB])
    }

    /// The swimmer.
    pub fn chain(&self) -> &ViscousChain<NB> {
        &self.chain
    }

    /// The springs' stiffnesses.
    pub fn stiffness(&self) -> [f64; NB] {
        self.stiffness
    }

    /// The springs' rest angles.
    pub fn rest(&self) -> [f64; NB] {
        self.rest
    }

    /// The torques `K (b − b_rest)` the fluid must exert on the joints to hold shape `b`.
    pub fn spring_load(&self, b: &[f64; NB]) -> [f64; NB] {
        std::array::from_fn(|j| self.stiffness[j] * (b[j] - self.rest[j]))
    }

    /// The passive motion at shape `b` and world pose `pose` in the flow `U + Γ X`: `(ξ, ḃ)`
    /// with `M ḃ = τ_flow − K (b − b_rest)` and `ξ = −A ḃ + ξ_flow`.
    ///
    /// # Errors
    /// [`ConnectionError`] for non-finite input or a singular drag balance.
    pub fn velocities(
        &self,
        b: [f64; NB],
        pose: &Pose<f64>,
        velocity: [f64; 2],
        gradient: [[f64; 2]; 2],
    ) -> Result<([f64; 3], [f64; NB]), ConnectionError> {
        let tau = self.chain.held_joint_torques(b, pose, velocity, gradient)?;
        let spring = self.spring_load(&b);
        let rhs = SVector::<f64, NB>::from_fn(|j, _| tau[j] - spring[j]);
        let m = self.chain.power_metric(&SVector::<f64, NB>::from(b))?;
        let Some(chol) = m.cholesky() else {
            return Err(ConnectionError::SingularShape {
                shape: b.to_vec(),
                reason: "the power metric is not positive definite (a shape change meets no drag)".to_string(),
            });
        };
        let bd: [f64; NB] = chol.solve(&rhs).into();
        let xi: [f64; 3] = self.chain.body_velocity(b, bd, pose, velocity, gradient)?.into();
        if bd.iter().chain(&xi).all(|v| v.is_finite()) {
            Ok((xi, bd))
        } else {
            Err(ConnectionError::NotRepresentable { shape: b.to_vec() })
        }
    }

    /// The least-norm traceless velocity gradient that makes the swimmer at shape `b` and world
    /// pose `pose` take shape velocity `b_dot` (a pure strain, see the module documentation),
    /// and the body velocity in the flow centred on the swimmer, `u = Γ (X − X₀)`.
    ///
    /// ```
    /// use locomech::analysis::swim::elastic::ElasticSwimmer;
    /// use locomech::lie::Pose;
    /// use locomech::system::viscous_chain::ViscousChain;
    /// use locomech::system::wheeled_chain::BodyFrame;
    /// let purcell = ViscousChain::purcell(2.0, BodyFrame::Middle).unwrap();
    /// let elastic = ElasticSwimmer::uniform(purcell, 0.5).unwrap();
    /// let (b, bd, pose) = ([0.9, -0.6], [0.2, 0.3], Pose::new(1.0, 2.0, 0.4));
    /// let inv = elastic.least_norm_gradient(b, bd, &pose).unwrap();
    /// // run forward in that flow, the swimmer takes the wanted shape velocity
    /// let (_, got) = elastic.velocities(b, &pose, [0.0; 2], inv.gradient).unwrap();
    /// assert!((got[0] - bd[0]).abs() < 1e-12 && (got[1] - bd[1]).abs() < 1e-12);
    /// // a straight swimmer cannot be bent by any strain
    /// assert!(elastic.least_norm_gradient([0.0; 2], bd, &pose).is_err());
    /// ```
    ///
    /// # Errors
    /// [`InverseFlowError::Unreachable`] where no strain exerts the needed joint torques;
    /// [`ConnectionError`] for non-finite input or a singular drag balance.
    pub fn least_norm_gradient(
        &self,
        b: [f64; NB],
        b_dot: [f64; NB],
        pose: &Pose<f64>,
    ) -> Result<InverseInstant<NB>, InverseFlowError> {
        crate::connection::check_finite(&b_dot)?;
        let m = self.chain.power_metric(&SVector::<f64, NB>::from(b))?;
        let spring = SVector::<f64, NB>::from(self.spring_load(&b));
        let q = m * SVector::<f64, NB>::from(b_dot) + spring;
        // the two strains (E₁₁ = −E₂₂, E₁₂ = E₂₁) and the torques each exerts
        let basis = [[[1.0, 0.0], [0.0, -1.0]], [[0.0, 1.0], [1.0, 0.0]]];
        let mut c = SMatrix::<f64, NB, 2>::zeros();
        for (k, g) in basis.iter().enumerate() {
            let t = self.chain.held_joint_torques(b, pose, [0.0; 2], *g)?;
            for j in 0..NB {
                c[(j, k)] = t[j];
            }
        }
        // the torque a unit strain exerts on a link of the swimmer's size
        let l = self.chain.geometry().scale();
        let drag = self
            .chain
            .links()
            .iter()
            .fold(0.0f64, |m, k| m.max(k.drag.normal).max(k.drag.tangential));
        let (e, rank) = least_norm(&c, &q, drag * l * l * l);
        let qn = q.norm();
        let residual = if qn > 0.0 { (c * e - q).norm() / qn } else { 0.0 };
        if residual.is_nan() || residual > REACH_TOLERANCE {
            return Err(InverseFlowError::Unreachable {
                t: None,
                shape: b.to_vec(),
                b_dot: b_dot.to_vec(),
                residual,
                rank,
            });
        }
        let gradient = [[e[0], e[1]], [e[1], -e[0]]];
        let velocity = [
            -(gradient[0][0] * pose.x + gradient[0][1] * pose.y),
            -(gradient[1][0] * pose.x + gradient[1][1] * pose.y),
        ];
        let xi: [f64; 3] = self.chain.body_velocity(b, b_dot, pose, velocity, gradient)?.into();
        if gradient.iter().flatten().chain(&xi).all(|v| v.is_finite()) {
            Ok(InverseInstant {
                gradient,
                velocity,
                body_velocity: xi,
                torques: q.into(),
            })
        } else {
            Err(ConnectionError::NotRepresentable { shape: b.to_vec() }.into())
        }
    }

    /// The relative residual of the balance at a motion: the net load on the body (force times
    /// the length scale, torque) and the joint torques' excess over the springs'
    /// (`drag − K (b − b_rest)`), over the largest of the spring torques and the drag torques
    /// `M ḃ` — evaluated by summing the drag link by link ([`ViscousChain::drag_loads`]).
    ///
    /// # Errors
    /// [`ConnectionError`] for non-finite input or a singular drag balance.
    pub fn balance_residual(
        &self,
        b: [f64; NB],
        b_dot: [f64; NB],
        xi: [f64; 3],
        pose: &Pose<f64>,
        velocity: [f64; 2],
        gradient: [[f64; 2]; 2],
    ) -> Result<f64, ConnectionError> {
        let loads = self.chain.drag_loads(b, b_dot, xi, pose, velocity, gradient)?;
        let spring = self.spring_load(&b);
        let m = self.chain.power_metric(&SVector::<f64, NB>::from(b))?;
        let drag = m * SVector::<f64, NB>::from(b_dot);
        let scale = spring
            .iter()
            .chain(drag.iter())
            .fold(0.0f64, |s, v| s.max(v.abs()))
            .max(f64::MIN_POSITIVE);
        let l = self.chain.geometry().scale();
        let body = [loads.wrench[0] * l, loads.wrench[1] * l, loads.wrench[2]];
        let joints = (0..NB).map(|j| loads.joint_torques[j] - spring[j]);
        Ok(body.into_iter().chain(joints).fold(0.0f64, |s, v| s.max(v.abs())) / scale)
    }
}

/// The least-norm least-squares solution of `C e = q` for an `NB × 2` matrix `C`, by a QR
/// factorisation with column pivoting (Gram–Schmidt, orthogonalised twice: accurate to the
/// round-off times the condition of `C`, not its square); a second direction whose `R₂₂` is
/// below [`RANK_TOLERANCE`] of `R₁₁` is dropped, and so is the first where `R₁₁` is below
/// [`RANK_TOLERANCE`] of `unit` (the torque scale of a unit strain): round-off. Returns `e` and
/// the rank kept.
fn least_norm<const NB: usize>(c: &SMatrix<f64, NB, 2>, q: &SVector<f64, NB>, unit: f64) -> (SVector<f64, 2>, usize) {
    let cols = [c.column(0).into_owned(), c.column(1).into_owned()];
    let norms = [cols[0].norm(), cols[1].norm()];
    let (p0, p1) = if norms[0] >= norms[1] { (0, 1) } else { (1, 0) };
    let r11 = norms[p0];
    let mut e = SVector::<f64, 2>::zeros();
    if !(r11 > RANK_TOLERANCE * unit && r11.is_finite()) {
        return (e, 0);
    }
    let q1 = cols[p0] / r11;
    let mut v = cols[p1];
    let mut r12 = 0.0;
    for _ in 0..2 {
        let d = q1.dot(&v);
        r12 += d;
        v -= q1 * d;
    }
    let r22 = v.norm();
    let y1 = q1.dot(q);
    if r22 > RANK_TOLERANCE * r11 {
        let y2 = (v / r22).dot(q);
        e[p1] = y2 / r22;
        e[p0] = (y1 - r12 * e[p1]) / r11;
        (e, 2)
    } else {
        // C ≈ q₁ (r₁₁, r₁₂): the least-norm e with (r₁₁, r₁₂)·e = q₁·q
        let s = y1 / (r11 * r11 + r12 * r12);
        e[p0] = r11 * s;
        e[p1] = r12 * s;
        (e, 1)
    }
}

/// One sample of an inverse flow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseSample<const NB: usize> {
    /// Time.
    pub t: f64,
    /// The least-norm velocity gradient (world frame).
    pub gradient: [[f64; 2]; 2],
    /// The flow's velocity at the world origin, `−Γ X₀` (the fluid at rest at the swimmer).
    pub velocity: [f64; 2],
    /// The wanted shape.
    pub shape: [f64; NB],
    /// The body velocity (body frame).
    pub body_velocity: [f64; 3],
    /// The body frame's world pose.
    pub pose: Pose<f64>,
    /// The balance residual there ([`ElasticSwimmer::balance_residual`]).
    pub residual: f64,
}

/// The flow that makes an elastic swimmer perform a gait.
#[derive(Debug, Clone, PartialEq)]
pub struct InverseFlow<const NB: usize> {
    /// Samples at equal time steps, both ends included.
    pub samples: Vec<InverseSample<NB>>,
    /// The largest balance residual of the samples.
    pub max_residual: f64,
    /// Integrator counters of the pose.
    pub stats: OdeStats,
}

fn check_run(start: &Pose<f64>, t_end: f64, samples: usize) -> Result<(), InvalidParameter> {
    positive("t_end", t_end)?;
    finite("start x", start.x)?;
    finite("start y", start.y)?;
    finite("start θ", start.theta)?;
    if !(1..=MAX_SAMPLES).contains(&samples) {
        return Err(InvalidParameter::new(
            "samples",
            samples as f64,
            "must lie in 1 to 1000000",
        ));
    }
    Ok(())
}

fn times(t_end: f64, samples: usize) -> Vec<f64> {
    (0..=samples)
        .map(|k| {
            if k == samples {
                t_end
            } else {
                t_end * k as f64 / samples as f64
            }
        })
        .collect()
}

struct InverseSystem<'a, G, const NB: usize> {
    swimmer: &'a ElasticSwimmer<NB>,
    gait: &'a G,
    scale: [f64; 3],
}

impl<G: Gait<NB>, const NB: usize> OdeSystem<3> for InverseSystem<'_, G, NB> {
    type Error = InverseFlowError;
    fn rhs(&self, t: f64, y: &[f64; 3], dy: &mut [f64; 3]) -> Result<(), InverseFlowError> {
        let (b, bd) = self.gait.state(t);
        let pose = Pose::new(y[0], y[1], y[2]);
        let xi = self
            .swimmer
            .least_norm_gradient(b.into(), bd.into(), &pose)?
            .body_velocity;
        let (s, c) = y[2].sin_cos();
        dy[0] = c * xi[0] - s * xi[1];
        dy[1] = s * xi[0] + c * xi[1];
        dy[2] = xi[2];
        Ok(())
    }

    fn tolerance_scale(&self) -> [f64; 3] {
        self.scale
    }
}

/// For two joints, where the gait crosses a shape at which a strain's torques lose rank
/// (`det C` changes sign between scan points, 64 per period, located by bisection): there the
/// strain needed diverges unless the wanted torques happen to lie in the remaining direction.
///
/// # Errors
/// [`InverseFlowError::Unreachable`] at the first crossing where they do not.
fn crossings<G: Gait<NB>, const NB: usize>(
    swimmer: &ElasticSwimmer<NB>,
    gait: &G,
    t_end: f64,
) -> Result<(), InverseFlowError> {
    if NB != 2 {
        return Ok(());
    }
    let det = |t: f64| -> Result<f64, InverseFlowError> {
        let b: [f64; NB] = gait.shape(t).into();
        let basis = [[[1.0, 0.0], [0.0, -1.0]], [[0.0, 1.0], [1.0, 0.0]]];
        let c0 = swimmer
            .chain
            .held_joint_torques(b, &Pose::identity(), [0.0; 2], basis[0])?;
        let c1 = swimmer
            .chain
            .held_joint_torques(b, &Pose::identity(), [0.0; 2], basis[1])?;
        Ok(c0[0] * c1[1] - c0[1] * c1[0])
    };
    let steps = ((t_end / (gait.period() / 64.0)).ceil()).clamp(1.0, MAX_PANELS as f64) as usize;
    let dt = t_end / steps as f64;
    let (mut t0, mut d0) = (0.0, det(0.0)?);
    for k in 1..=steps {
        let t1 = if k == steps { t_end } else { k as f64 * dt };
        let d1 = det(t1)?;
        if d0 == 0.0 || d0 * d1 < 0.0 {
            let (mut lo, mut hi, mut dlo) = (t0, t1, d0);
            while dlo != 0.0 && hi - lo > 1e-15 * t_end.max(1.0) {
                let mid = 0.5 * (lo + hi);
                let dm = det(mid)?;
                if dm == 0.0 || dm * dlo < 0.0 {
                    hi = mid;
                } else {
                    (lo, dlo) = (mid, dm);
                }
            }
            let t = if dlo == 0.0 { lo } else { 0.5 * (lo + hi) };
            let (b, bd) = gait.state(t);
            swimmer
                .least_norm_gradient(b.into(), bd.into(), &Pose::identity())
                .map_err(|e| e.at_time(t))?;
        }
        (t0, d0) = (t1, d1);
    }
    Ok(())
}

/// The least-norm incompressible linear flow `Γ(t)` that makes `swimmer` perform `gait` from
/// the world pose `start` over `[0, t_end]`, sampled `samples + 1` times, with the body's
/// motion in it. The flow is centred on the swimmer, `u = Γ (X − X₀(t))` (a uniform part is a
/// rigid motion that changes no shape; this one leaves the fluid at rest at the body frame's
/// origin, so the pose is the swimmer's motion relative to the fluid there). Before
/// integrating, a gait of two joints is scanned for shapes where a strain's torques lose rank.
///
/// # Errors
/// [`InverseFlowError`] for a final time that is not positive and finite, a start that is not
/// finite, a number of samples outside `1..=`[`MAX_SAMPLES`], a shape along the gait where no
/// strain exerts the needed torques, or an integration that fails.
pub fn inverse_flow<G: Gait<NB>, const NB: usize>(
    swimmer: &ElasticSwimmer<NB>,
    gait: &G,
    start: Pose<f64>,
    t_end: f64,
    samples: usize,
    opts: &OdeOptions,
) -> Result<InverseFlow<NB>, InverseFlowError> {
    check_run(&start, t_end, samples)?;
    let l = swimmer.chain.geometry().scale();
    let sys = InverseSystem {
        swimmer,
        gait,
        scale: [l, l, 1.0],
    };
    crossings(swimmer, gait, t_end)?;
    let mut sampler = Sampler::<3>::new(times(t_end, samples));
    let sol = integrate(&sys, 0.0, [start.x, start.y, start.theta], t_end, opts, &mut sampler)?;
    let mut out = Vec::with_capacity(sampler.samples.len());
    let mut max_residual = 0.0f64;
    for (t, y) in &sampler.samples {
        let (b, bd) = gait.state(*t);
        let (b, bd): ([f64; NB], [f64; NB]) = (b.into(), bd.into());
        let pose = Pose::new(y[0], y[1], y[2]);
        let inst = swimmer.least_norm_gradient(b, bd, &pose).map_err(|e| e.at_time(*t))?;
        let residual = swimmer.balance_residual(b, bd, inst.body_velocity, &pose, inst.velocity, inst.gradient)?;
        max_residual = max_residual.max(residual);
        out.push(InverseSample {
            t: *t,
            gradient: inst.gradient,
            velocity: inst.velocity,
            shape: b,
            body_velocity: inst.body_velocity,
            pose,
            residual,
        });
    }
    Ok(InverseFlow {
        samples: out,
        max_residual,
        stats: sol.stats,
    })
}

/// Eight-point Gauss–Legendre nodes on `[−1, 1]` and their weights (exact for degree 15).
const GL_NODES: [f64; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
const GL_WEIGHTS: [f64; 4] = [
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// `∫_a^b f` by eight-point Gauss–Legendre.
fn gauss8(a: f64, b: f64, mut f: impl FnMut(f64) -> Result<f64, InverseFlowError>) -> Result<f64, InverseFlowError> {
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    let mut sum = 0.0;
    for (x, w) in GL_NODES.iter().zip(&GL_WEIGHTS) {
        sum += w * (f(mid - half * x)? + f(mid + half * x)?);
    }
    Ok(sum * half)
}

/// The most quadrature panels of a [`LeastNormFlow`].
pub const MAX_PANELS: usize = 1_000_000;

/// The inverse problem's `Γ(t)` as a [`Flow`] over `[0, t_end]` (with `U = 0`; a uniform part
/// changes neither the shape nor the heading): at each time the least-norm strain for the gait,
/// rotated by the heading the swimmer has then. The heading rate does not
/// depend on the pose, so the heading is `θ₀ + ∫θ̇`, by eight-point Gauss–Legendre on panels
/// of a fiftieth of the gait's period (exact to round-off for these smooth integrands);
/// outside `[0, t_end]` the flow is NaN, which a swim reports as an error.
pub struct LeastNormFlow<'a, G, const NB: usize> {
    swimmer: &'a ElasticSwimmer<NB>,
    gait: &'a G,
    width: f64,
    t_end: f64,
    /// The heading at the start of each panel.
    headings: Vec<f64>,
}

impl<'a, G: Gait<NB>, const NB: usize> LeastNormFlow<'a, G, NB> {
    /// The flow that makes `swimmer` perform `gait` from heading `theta0`, over `[0, t_end]`.
    ///
    /// # Errors
    /// [`InverseFlowError`] for a bad `t_end` or heading, too many panels, or a shape where no
    /// strain exerts the needed torques (at a quadrature node).
    pub fn new(
        swimmer: &'a ElasticSwimmer<NB>,
        gait: &'a G,
        theta0: f64,
        t_end: f64,
    ) -> Result<Self, InverseFlowError> {
        positive("t_end", t_end)?;
        finite("start θ", theta0)?;
        let step = gait.period() / 50.0;
        let panels = (t_end / step).ceil();
        if panels.is_nan() || panels > MAX_PANELS as f64 {
            return Err(InvalidParameter::new("t_end", t_end, "needs more than 1000000 quadrature panels").into());
        }
        let panels = (panels as usize).max(1);
        let width = t_end / panels as f64;
        let mut flow = Self {
            swimmer,
            gait,
            width,
            t_end,
            headings: Vec::with_capacity(panels + 1),
        };
        let mut theta = theta0;
        flow.headings.push(theta);
        for k in 0..panels {
            theta += gauss8(k as f64 * width, (k + 1) as f64 * width, |s| flow.heading_rate(s))?;
            flow.headings.push(theta);
        }
        Ok(flow)
    }

    fn heading_rate(&self, t: f64) -> Result<f64, InverseFlowError> {
        let (b, bd) = self.gait.state(t);
        Ok(self
            .swimmer
            .least_norm_gradient(b.into(), bd.into(), &Pose::identity())?
            .body_velocity[2])
    }

    /// The heading at time `t` in `[0, t_end]`.
    ///
    /// # Errors
    /// As [`Self::new`], and [`InvalidParameter`] for a time outside `[0, t_end]`.
    pub fn heading(&self, t: f64) -> Result<f64, InverseFlowError> {
        if !(0.0..=self.t_end).contains(&t) {
            return Err(InvalidParameter::new("t", t, "must lie in [0, t_end]").into());
        }
        let k = ((t / self.width).floor() as usize).min(self.headings.len() - 2);
        let t0 = k as f64 * self.width;
        Ok(self.headings[k] + gauss8(t0, t, |s| self.heading_rate(s))?)
    }

    fn gradient(&self, t: f64) -> Result<[[f64; 2]; 2], InverseFlowError> {
        let theta = self.heading(t)?;
        let (b, bd) = self.gait.state(t);
        Ok(self
            .swimmer
            .least_norm_gradient(b.into(), bd.into(), &Pose::new(0.0, 0.0, theta))?
            .gradient)
    }
}

impl<G: Gait<NB> + Sync, const NB: usize> Flow for LeastNormFlow<'_, G, NB> {
    fn at(&self, t: f64) -> ([f64; 2], [[f64; 2]; 2]) {
        ([0.0; 2], self.gradient(t).unwrap_or([[f64::NAN; 2]; 2]))
    }
}

/// One sample of a passive swim.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassiveSample<const NB: usize> {
    /// Time.
    pub t: f64,
    /// The body frame's world pose.
    pub pose: Pose<f64>,
    /// The shape.
    pub shape: [f64; NB],
}

/// The motion of a passive elastic swimmer.
#[derive(Debug, Clone, PartialEq)]
pub struct PassiveSwim<const NB: usize> {
    /// Samples at equal time steps, both ends included.
    pub samples: Vec<PassiveSample<NB>>,
    /// Integrator counters.
    pub stats: OdeStats,
}

struct PassiveSystem<'a, F, const NB: usize> {
    swimmer: &'a ElasticSwimmer<NB>,
    flow: &'a F,
    scale: [f64; STATE],
}

impl<F: Flow, const NB: usize> OdeSystem<STATE> for PassiveSystem<'_, F, NB> {
    type Error = InverseFlowError;
    fn rhs(&self, t: f64, y: &[f64; STATE], dy: &mut [f64; STATE]) -> Result<(), InverseFlowError> {
        let (u, g) = self.flow.at(t);
        let pose = Pose::new(y[0], y[1], y[2]);
        let b: [f64; NB] = std::array::from_fn(|j| y[3 + j]);
        let (xi, bd) = self.swimmer.velocities(b, &pose, u, g)?;
        let (s, c) = y[2].sin_cos();
        *dy = [0.0; STATE];
        dy[0] = c * xi[0] - s * xi[1];
        dy[1] = s * xi[0] + c * xi[1];
        dy[2] = xi[2];
        dy[3..3 + NB].copy_from_slice(&bd);
        Ok(())
    }

    fn tolerance_scale(&self) -> [f64; STATE] {
        self.scale
    }
}

/// The motion of the passive `swimmer` in `flow` from the world pose `start` and shape `b0`
/// over `[0, t_end]`, sampled `samples + 1` times: `M ḃ = τ_flow − K (b − b_rest)`,
/// `ξ = −A ḃ + ξ_flow`, integrated on `[x, y, θ, b]`.
///
/// # Errors
/// [`InverseFlowError`] for a bad final time, start, shape or number of samples, or a drag
/// balance or integration that fails (a flow that is not finite included).
pub fn passive_swim<F: Flow, const NB: usize>(
    swimmer: &ElasticSwimmer<NB>,
    flow: &F,
    start: Pose<f64>,
    b0: [f64; NB],
    t_end: f64,
    samples: usize,
    opts: &OdeOptions,
) -> Result<PassiveSwim<NB>, InverseFlowError> {
    check_run(&start, t_end, samples)?;
    for (j, v) in b0.iter().enumerate() {
        finite(&format!("start shape b{}", j + 1), *v)?;
    }
    if NB + 3 > STATE {
        return Err(InvalidParameter::new("joints", NB as f64, "a passive swim takes at most 5 joints").into());
    }
    let l = swimmer.chain.geometry().scale();
    let mut scale = [1.0; STATE];
    scale[0] = l;
    scale[1] = l;
    let sys = PassiveSystem { swimmer, flow, scale };
    let mut y0 = [0.0; STATE];
    y0[0] = start.x;
    y0[1] = start.y;
    y0[2] = start.theta;
    y0[3..3 + NB].copy_from_slice(&b0);
    let mut sampler = Sampler::<STATE>::new(times(t_end, samples));
    let sol = integrate(&sys, 0.0, y0, t_end, opts, &mut sampler)?;
    let samples = sampler
        .samples
        .iter()
        .map(|(t, y)| PassiveSample {
            t: *t,
            pose: Pose::new(y[0], y[1], y[2]),
            shape: std::array::from_fn(|j| y[3 + j]),
        })
        .collect();
    Ok(PassiveSwim {
        samples,
        stats: sol.stats,
    })
}
