//! Drag-dominated swimmers: chains of slender links in a viscous fluid (Purcell's three-link
//! swimmer and its relatives), by resistive force theory.
//!
//! Links `i = 1 … n` of lengths `ℓ_i` are joined end to end ([`chain`](super::chain)): shape
//! `b = (α1 … α_{n−1})`, body frames as for the wheeled chains. Each element `ds` of a link
//! feels the drag `df = −(c_t (u·v) u + c_n (n·v) n) ds` of its velocity `v` relative to the
//! fluid (`u` along the link, `n` across it; `c_t`, `c_n` per unit length). A link's velocity is
//! affine along it, `v(s) = V + s Ω n` (`s` from its centre), so its force and its torque about
//! its centre are exact polynomials in `ℓ`:
//!
//! ```text
//! F = −ℓ (c_t (u·V) u + c_n (n·V) n),      τ = −c_n ℓ³ Ω / 12 .
//! ```
//!
//! With `(V_i, Ω_i) = J_ξ,i ξ + J_b,i ḃ` (the body twist moved to the link's centre, and the
//! link's own motion with the shape) and `K_i` the link's resistance above, zero net force and
//! torque on the swimmer are three linear equations
//!
//! ```text
//! ω_ξ ξ + ω_b ḃ = 0,   ω_ξ = Σ J_ξᵀ K J_ξ,   ω_b = Σ J_ξᵀ K J_b ,
//! ```
//!
//! a reduced Pfaffian form ([`PfaffianSystem`]): the connection `A = ω_ξ⁻¹ ω_b`, its exact
//! derivatives (the rows are generic over the scalar, so dual numbers give them), `d(−A)`,
//! the brackets, gaits and Stokes estimates all come from the generic engine. `ω_ξ` is the
//! swimmer's (symmetric positive definite) drag tensor; it is written about the body frame's
//! origin in its axes, so it stays symmetric in every frame.
//!
//! The power dissipated in the fluid is `P = Σ wᵢᵀ Kᵢ wᵢ = ḃᵀ M(b) ḃ` with the Schur complement
//! `M = Σ J_bᵀ K J_b − ω_bᵀ ω_ξ⁻¹ ω_b` ([`ViscousChain::power_metric`]): a shape metric
//! ([`MetricField`]) whose path length is the physical cost of a gait.
//!
//! A moving fluid: for a linear background flow `u(X) = U + Γ X` (world frame) the drag acts on
//! the velocity relative to the local flow, and the balance gains a drift term,
//! `ξ = −A(b) ḃ + ξ_flow(g, b)` ([`ViscousChain::flow_twist`]): the rigid part of the flow
//! (translation and half its vorticity) carries the swimmer along exactly, and its strain adds
//! `ω_ξ⁻¹ Σ J_ξᵀ K w_E` with `w_E` the strain's velocity at each link. For a uniform `U` the
//! drift is `(Rot(−θ) U, 0)`; a shear breaks the symmetry in `y` and `θ` (the paper's
//! non-symmetric fibers, `g_non = (y, θ)`).

// Indexing cannot panic here: link indices run below the validated link count (n = NB + 1 ≤
// MAX_LINKS) and the fixed 2-, 3- and NB-dimensional vectors and matrices.
#![allow(clippy::indexing_slicing)]

use crate::Scalar;
use crate::connection::metric::{MetricField, MetricValue};
use crate::connection::optimal::{FrameFit, FrameFitError, Region, minimum_perturbation};
use crate::connection::pfaffian::{self, PfaffianSystem};
use crate::connection::{ConnectionError, LocalConnection};
use crate::lie::Pose;
use crate::param::{InvalidParameter, non_negative, positive};
use crate::system::chain::{BodyFrame, ChainError, ChainGeometry, MAX_LINKS, perp};
use nalgebra::{SMatrix, SVector};
use num_dual::DualSVec64;

/// The drag of a slender link per unit length: tangential `c_t` (along it) and normal `c_n`
/// (across it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drag {
    /// `c_t ≥ 0` (zero: the link slides freely along itself).
    pub tangential: f64,
    /// `c_n > 0`.
    pub normal: f64,
}

impl Drag {
    /// `c_t`, `c_n`.
    ///
    /// # Errors
    /// [`InvalidParameter`] for a tangential coefficient that is negative or not finite, or a
    /// normal one that is not finite and positive.
    pub fn new(tangential: f64, normal: f64) -> Result<Self, InvalidParameter> {
        non_negative("c_t", tangential)?;
        positive("c_n", normal)?;
        Ok(Self { tangential, normal })
    }

    /// `c_t = 1`, `c_n = ratio` (slender bodies have a ratio near 2).
    ///
    /// # Errors
    /// [`InvalidParameter`] for a ratio that is not finite and positive.
    pub fn with_ratio(ratio: f64) -> Result<Self, InvalidParameter> {
        positive("drag ratio c_n/c_t", ratio)?;
        Ok(Self {
            tangential: 1.0,
            normal: ratio,
        })
    }

    /// `c_n / c_t` (infinite for `c_t = 0`).
    pub fn ratio(&self) -> f64 {
        self.normal / self.tangential
    }
}

/// One link of a swimmer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViscousLink {
    /// Length `ℓ`.
    pub length: f64,
    /// Drag per unit length.
    pub drag: Drag,
}

/// Why a swimmer cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ViscousChainError {
    /// The links or the body frame are not a chain.
    #[error(transparent)]
    Chain(#[from] ChainError),
    /// A drag coefficient is out of range.
    #[error("link {link}: {source}")]
    Drag {
        /// The link (1-based).
        link: usize,
        /// What is wrong.
        source: InvalidParameter,
    },
    /// The drag resists no rigid motion at any shape.
    #[error(
        "the drag does not determine the body velocity at any shape (some rigid motion of the swimmer meets no resistance)"
    )]
    SingularDrag,
}

/// The fluid's loads on a swimmer ([`ViscousChain::drag_loads`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DragLoads<const NB: usize> {
    /// Force `(F_x, F_y)` and torque about the body frame's origin, in its axes.
    pub wrench: [f64; 3],
    /// The moment about each joint of the loads on the links beyond it (away from link 1).
    pub joint_torques: [f64; NB],
}

/// A chain of `NB + 1` slender links in a viscous fluid (resistive force theory).
///
/// ```
/// use locomech::connection::LocalConnection;
/// use locomech::system::viscous_chain::{Drag, ViscousChain, ViscousLink};
/// use locomech::system::wheeled_chain::BodyFrame;
/// // Purcell's swimmer: three unit links, c_n = 2 c_t, the middle link's frame
/// let purcell = ViscousChain::purcell(2.0, BodyFrame::Middle).unwrap();
/// let a = purcell.connection_at([0.5, -0.3]).unwrap();
/// assert!(a.iter().all(|v| v.is_finite()));
/// // the straight swimmer is symmetric: bending a joint only turns and moves it sideways
/// let a0 = purcell.connection_at([0.0, 0.0]).unwrap();
/// assert!(a0[(0, 0)].abs() < 1e-15);
/// assert!(ViscousChain::purcell(-1.0, BodyFrame::Middle).is_err());
/// let link = ViscousLink { length: 1.0, drag: Drag::new(1.0, 2.0).unwrap() };
/// assert!(ViscousChain::<1>::from_links(vec![link, link], BodyFrame::Link1).is_ok());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ViscousChain<const NB: usize = 2> {
    links: Vec<ViscousLink>,
    geometry: ChainGeometry<NB>,
    /// `(c_t, c_n)` of each link over the largest coefficient.
    drag: Vec<[f64; 2]>,
    /// The largest drag coefficient (the unit of `drag`).
    drag_scale: f64,
}

/// The drag balance at a shape: `ω_ξ`, `ω_b` and `K_bb = Σ J_bᵀ K J_b`, in units of the
/// longest link and the largest drag coefficient.
struct Balance<T: Scalar, const NB: usize> {
    wx: SMatrix<T, 3, 3>,
    wb: SMatrix<T, 3, NB>,
    kbb: SMatrix<T, NB, NB>,
    frame: Option<(Pose<T>, SMatrix<T, 3, NB>)>,
}

impl ViscousChain<2> {
    /// Purcell's three-link swimmer: three unit links with `c_t = 1`, `c_n = ratio`.
    ///
    /// # Errors
    /// [`ViscousChainError`] for a ratio that is not finite and positive, or a frame the chain
    /// does not admit.
    pub fn purcell(ratio: f64, frame: BodyFrame) -> Result<Self, ViscousChainError> {
        let drag = Drag::with_ratio(ratio).map_err(|source| ViscousChainError::Drag { link: 1, source })?;
        Self::from_links(vec![ViscousLink { length: 1.0, drag }; 3], frame)
    }
}

impl<const NB: usize> ViscousChain<NB> {
    /// A swimmer from its links (`NB + 1` of them) and body frame.
    ///
    /// # Errors
    /// [`ViscousChainError`] for a wrong number of links, invalid lengths or drag
    /// coefficients, a frame the chain does not admit, or a drag that resists no rigid motion
    /// at any shape.
    pub fn from_links(links: Vec<ViscousLink>, frame: BodyFrame) -> Result<Self, ViscousChainError> {
        let geometry = ChainGeometry::new(links.iter().map(|l| l.length).collect(), frame)?;
        for (i, l) in links.iter().enumerate() {
            Drag::new(l.drag.tangential, l.drag.normal)
                .map_err(|source| ViscousChainError::Drag { link: i + 1, source })?;
        }
        let drag_scale = links
            .iter()
            .fold(0.0f64, |m, l| m.max(l.drag.tangential).max(l.drag.normal));
        let drag = links
            .iter()
            .map(|l| [l.drag.tangential / drag_scale, l.drag.normal / drag_scale])
            .collect();
        let chain = Self {
            links,
            geometry,
            drag,
            drag_scale,
        };
        // a balance that is singular at every shape cannot be driven at all
        let probe = |k: usize| SVector::<f64, NB>::from_fn(|j, _| 0.37 + 0.61 * ((k * NB + j) as f64).sin());
        if (0..8).all(|k| chain.singularity_measure(&probe(k)).abs() < 1e-9) {
            return Err(ViscousChainError::SingularDrag);
        }
        Ok(chain)
    }

    /// The links.
    pub fn links(&self) -> &[ViscousLink] {
        &self.links
    }

    /// Link lengths.
    pub fn lengths(&self) -> Vec<f64> {
        self.geometry.lengths().to_vec()
    }

    /// The body frame.
    pub fn frame(&self) -> &BodyFrame {
        self.geometry.frame()
    }

    /// The lengths and body frame.
    pub fn geometry(&self) -> &ChainGeometry<NB> {
        &self.geometry
    }

    /// The same swimmer with another body frame.
    ///
    /// # Errors
    /// [`ViscousChainError`] for a frame the chain does not admit.
    pub fn with_frame(&self, frame: BodyFrame) -> Result<Self, ViscousChainError> {
        Self::from_links(self.links.clone(), frame)
    }

    /// The same swimmer with every drag coefficient multiplied by `factor` (the connection
    /// does not change; the power does, in proportion).
    ///
    /// # Errors
    /// [`ViscousChainError`] for a factor that is not finite and positive.
    pub fn with_drag_scaled(&self, factor: f64) -> Result<Self, ViscousChainError> {
        positive("drag factor", factor).map_err(|source| ViscousChainError::Drag { link: 1, source })?;
        let links = self
            .links
            .iter()
            .map(|l| ViscousLink {
                length: l.length,
                drag: Drag {
                    tangential: l.drag.tangential * factor,
                    normal: l.drag.normal * factor,
                },
            })
            .collect();
        Self::from_links(links, self.frame().clone())
    }

    /// The swimmer in its minimum-perturbation frame over `region` (polynomial `degree`),
    /// with the fit's figures, relative to the link-1 frame.
    ///
    /// # Errors
    /// [`FrameFitError`] for a bad region or degree.
    pub fn minimum_perturbation(&self, region: &Region<NB>, degree: usize) -> Result<(Self, FrameFit), FrameFitError> {
        let base = self
            .with_frame(BodyFrame::Link1)
            .map_err(|e| FrameFitError::Region { reason: e.to_string() })?;
        let fit = minimum_perturbation(&base, region, degree, self.geometry.scale())?;
        let chain = self
            .with_frame(BodyFrame::Polynomial(fit.frame.clone()))
            .map_err(|e| FrameFitError::Region { reason: e.to_string() })?;
        Ok((chain, fit))
    }

    /// The drag balance in the link-1 frame, in units of the longest link and the largest
    /// drag coefficient, and the body frame's pose `h(b)` with `J_h` (same units).
    #[inline(always)]
    fn balance_in_link1<T: Scalar>(&self, b: &SVector<T, NB>) -> Balance<T, NB> {
        let unit = 1.0 / self.geometry.scale();
        let halves = self.geometry.halves();
        let mut wx = SMatrix::<T, 3, 3>::zeros();
        let mut wb = SMatrix::<T, 3, NB>::zeros();
        let mut kbb = SMatrix::<T, NB, NB>::zeros();
        let frame = self.geometry.walk_to_frame(b, unit, |i, st| {
            let [ct, cn] = self.drag[i];
            let l = 2.0 * halves[i];
            let (u, p) = (st.u, st.p);
            let n = perp(&u);
            // the link's resistance about its centre: K = diag(K₂, k₃) with
            // K₂ = ℓ (c_t u uᵀ + c_n n nᵀ) and k₃ = c_n ℓ³/12
            let mut k2 = [[T::zero(); 2]; 2];
            for r in 0..2 {
                for c in 0..2 {
                    k2[r][c] = u[r] * u[c] * (l * ct) + n[r] * n[c] * (l * cn);
                }
            }
            let k3 = T::cst(cn * l * l * l / 12.0);
            // The link centre's twist is J_x ξ + J_b ḃ with J_x = [I r; 0 1], r = (−p_y, p_x),
            // and J_b = [∂p/∂b; e], e_j = 1 for the joints before link i. The sums
            // J_xᵀ K J_x, J_xᵀ K J_b and J_bᵀ K J_b, written out block by block (most entries
            // of J_x and K are 0 or 1):
            let rv = [-p[1], p[0]];
            let q = [k2[0][0] * rv[0] + k2[0][1] * rv[1], k2[1][0] * rv[0] + k2[1][1] * rv[1]];
            for r in 0..2 {
                for c in 0..2 {
                    wx[(r, c)] += k2[r][c];
                }
                wx[(r, 2)] += q[r];
                wx[(2, r)] += q[r];
            }
            wx[(2, 2)] += rv[0] * q[0] + rv[1] * q[1] + k3;
            // K₂ ∂p/∂b, column by column
            let mut kdp = [[T::zero(); NB]; 2];
            for j in 0..NB {
                let (d0, d1) = (st.dp[(0, j)], st.dp[(1, j)]);
                kdp[0][j] = k2[0][0] * d0 + k2[0][1] * d1;
                kdp[1][j] = k2[1][0] * d0 + k2[1][1] * d1;
                let e_j = if j < i { k3 } else { T::zero() };
                wb[(0, j)] += kdp[0][j];
                wb[(1, j)] += kdp[1][j];
                wb[(2, j)] += q[0] * d0 + q[1] * d1 + e_j;
            }
            for a in 0..NB {
                for j in 0..NB {
                    let e = if a < i && j < i { k3 } else { T::zero() };
                    kbb[(a, j)] += st.dp[(0, a)] * kdp[0][j] + st.dp[(1, a)] * kdp[1][j] + e;
                }
            }
        });
        Balance { wx, wb, kbb, frame }
    }

    /// The dissipated power's metric `M(b)` (`P = ḃᵀ M ḃ`, in units of the drag coefficients
    /// times length³): the Schur complement `Σ J_bᵀ K J_b − ω_bᵀ ω_ξ⁻¹ ω_b`, the same in every
    /// body frame.
    ///
    /// # Errors
    /// [`ConnectionError`] at a non-finite shape or where the drag balance is singular.
    pub fn power_metric<T: Scalar>(&self, b: &SVector<T, NB>) -> Result<SMatrix<T, NB, NB>, ConnectionError> {
        if b.iter().any(|v| !v.value().is_finite()) {
            return Err(ConnectionError::NonFiniteShape {
                shape: b.iter().map(|v| v.value()).collect(),
            });
        }
        let bal = self.balance_in_link1(b);
        if !pfaffian::regular(&bal.wx.map(|v| v.value())) {
            return Err(self.singular(b));
        }
        let adj = pfaffian::adjugate3(&bal.wx);
        let det = bal.wx[(0, 0)] * adj[(0, 0)] + bal.wx[(0, 1)] * adj[(1, 0)] + bal.wx[(0, 2)] * adj[(2, 0)];
        let inv = adj * (T::one() / det);
        let l = self.geometry.scale();
        let m = (bal.kbb - bal.wb.transpose() * inv * bal.wb) * T::cst(self.drag_scale * l * l * l);
        // symmetric by construction; symmetrise the round-off
        Ok((m + m.transpose()) * T::cst(0.5))
    }

    /// The dissipated power `ḃᵀ M(b) ḃ` at shape `b` and shape velocity `ḃ`.
    ///
    /// # Errors
    /// As [`Self::power_metric`].
    pub fn power(&self, b: [f64; NB], b_dot: [f64; NB]) -> Result<f64, ConnectionError> {
        let m = self.power_metric(&SVector::from(b))?;
        let v = SVector::from(b_dot);
        Ok(v.dot(&(m * v)))
    }

    fn singular<T: Scalar>(&self, b: &SVector<T, NB>) -> ConnectionError {
        ConnectionError::SingularShape {
            shape: b.iter().map(|v| v.value()).collect(),
            reason: self.singularity_reason().to_string(),
        }
    }

    /// The drift `ξ_flow` of the body frame at shape `b` and world pose `pose` in the linear
    /// flow `u(X) = velocity + gradient · X` (world frame; `gradient[r][c] = ∂u_r/∂X_c`): the
    /// body velocity the fluid alone gives the swimmer, so that `ξ = −A(b) ḃ + ξ_flow`.
    ///
    /// ```
    /// use locomech::lie::Pose;
    /// use locomech::system::viscous_chain::ViscousChain;
    /// use locomech::system::wheeled_chain::BodyFrame;
    /// let purcell = ViscousChain::purcell(2.0, BodyFrame::Middle).unwrap();
    /// // a uniform flow carries the swimmer along: (Rot(−θ) U, 0)
    /// let xi = purcell.flow_twist([0.4, 0.2], &Pose::new(0.0, 0.0, 0.5), [1.0, 0.0], [[0.0; 2]; 2]).unwrap();
    /// assert!((xi[0] - 0.5f64.cos()).abs() < 1e-15 && (xi[1] + 0.5f64.sin()).abs() < 1e-15 && xi[2] == 0.0);
    /// // a straight swimmer in shear u = (γ y, 0) turns at θ̇ = −γ sin²θ
    /// let xi = purcell.flow_twist([0.0, 0.0], &Pose::new(0.0, 0.0, 0.5), [0.0; 2], [[0.0, 0.1], [0.0, 0.0]]).unwrap();
    /// assert!((xi[2] + 0.1 * 0.5f64.sin().powi(2)).abs() < 1e-15);
    /// ```
    ///
    /// # Errors
    /// [`ConnectionError`] at a non-finite shape or pose, or where the drag balance is
    /// singular.
    pub fn flow_twist(
        &self,
        b: [f64; NB],
        pose: &Pose<f64>,
        velocity: [f64; 2],
        gradient: [[f64; 2]; 2],
    ) -> Result<SVector<f64, 3>, ConnectionError> {
        crate::connection::check_finite(&b)?;
        let flow: Vec<f64> = velocity.iter().chain(gradient.iter().flatten()).copied().collect();
        if flow.iter().any(|v| !v.is_finite()) {
            return Err(ConnectionError::NonFiniteInput {
                what: "background flow (Ux, Uy, G11, G12, G21, G22)",
                values: flow,
            });
        }
        if ![pose.x, pose.y, pose.theta].iter().all(|v| v.is_finite()) {
            return Err(ConnectionError::NonFiniteInput {
                what: "pose (x, y, θ)",
                values: vec![pose.x, pose.y, pose.theta],
            });
        }
        let bv = SVector::<f64, NB>::from(b);
        let l = self.geometry.scale();
        // link states in the link-1 frame (units of L), and the body frame h in it
        let mut links = [(SVector::<f64, 2>::zeros(), SVector::<f64, 2>::zeros()); MAX_LINKS];
        let bal = self.balance_in_link1(&bv);
        let h = self
            .geometry
            .walk_to_frame(&bv, 1.0 / l, |i, st| links[i] = (st.p, st.u))
            .map_or(Pose::identity(), |(h, _)| h);
        // the world pose of the link-1 frame, g1 = g h⁻¹ (h in real units)
        let h_real = Pose::new(h.x * l, h.y * l, h.theta);
        let g1 = pose.compose(&h_real.inverse());
        let rot = crate::lie::rot(g1.theta);
        let grad = SMatrix::<f64, 2, 2>::new(gradient[0][0], gradient[0][1], gradient[1][0], gradient[1][1]);
        let p1 = SVector::<f64, 2>::new(g1.x, g1.y);
        let u0 = SVector::<f64, 2>::new(velocity[0], velocity[1]);
        // the flow in the link-1 frame: w + Γ_b r
        let w = rot.transpose() * (u0 + grad * p1);
        let gb = rot.transpose() * grad * rot;
        let vorticity = gb[(1, 0)] - gb[(0, 1)];
        // the rigid part moves the swimmer along; the strain E pushes on each link
        let e = (gb + gb.transpose()) * 0.5;
        let mut f = SVector::<f64, 3>::zeros();
        if e.iter().any(|v| *v != 0.0) {
            for (i, (p, u)) in links.iter().enumerate().take(NB + 1) {
                let [ct, cn] = self.drag[i];
                let len = 2.0 * self.geometry.halves()[i];
                let n = perp(u);
                // the strain's velocity at the link's centre and its rate of turning the link
                let a = e * p;
                let omega = n.dot(&(e * u));
                let fl = u * (len * ct * u.dot(&a)) + n * (len * cn * n.dot(&a));
                let tau = cn * len * len * len / 12.0 * omega;
                f += SVector::<f64, 3>::new(fl[0], fl[1], -p[1] * fl[0] + p[0] * fl[1] + tau);
            }
        }
        if !pfaffian::regular(&bal.wx) {
            return Err(self.singular(&bv));
        }
        let Some(xi_e) = bal.wx.lu().solve(&f) else {
            return Err(self.singular(&bv));
        };
        let xi1 = SVector::<f64, 3>::new(w[0] + xi_e[0] * l, w[1] + xi_e[1] * l, 0.5 * vorticity + xi_e[2]);
        // the body frame's twist at a fixed shape: Ad_{h⁻¹} ξ₁
        let xi = h_real.inverse().adjoint() * xi1;
        if xi.iter().all(|v| v.is_finite()) {
            Ok(xi)
        } else {
            Err(ConnectionError::NotRepresentable { shape: b.to_vec() })
        }
    }

    /// The fluid's loads on the swimmer at shape `b` moving with shape velocity `b_dot` and body
    /// velocity `xi` (body frame, real units) from the world pose `pose`, in the linear flow
    /// `u(X) = velocity + gradient · X`: every link's drag on its velocity relative to the local
    /// flow (the flow's velocity at its centre and its rate of turning the link, `n·Γ u`),
    /// summed link by link, not through the connection.
    ///
    /// The wrench is taken about the body frame's origin in its axes; the joint torques are, for
    /// joint `j`, the moment about the joint of the loads on the links beyond it (away from link
    /// 1), the generalised forces of the drag on `b` with link 1 held.
    ///
    /// ```
    /// use locomech::lie::Pose;
    /// use locomech::system::viscous_chain::ViscousChain;
    /// use locomech::system::wheeled_chain::BodyFrame;
    /// let purcell = ViscousChain::purcell(2.0, BodyFrame::Middle).unwrap();
    /// let (b, bd, pose) = ([0.4, -0.2], [0.3, 0.1], Pose::new(0.5, -1.0, 0.3));
    /// // the connection's body velocity balances the drag in still fluid
    /// let xi = purcell.body_velocity(b, bd, &pose, [0.0; 2], [[0.0; 2]; 2]).unwrap();
    /// let loads = purcell.drag_loads(b, bd, xi.into(), &pose, [0.0; 2], [[0.0; 2]; 2]).unwrap();
    /// assert!(loads.wrench.iter().all(|w| w.abs() < 1e-14));
    /// // and the joints then work against the power metric: ḃ·τ = −ḃᵀ M ḃ
    /// let work: f64 = loads.joint_torques.iter().zip(bd).map(|(t, v)| t * v).sum();
    /// assert!((work + purcell.power(b, bd).unwrap()).abs() < 1e-14);
    /// ```
    ///
    /// # Errors
    /// [`ConnectionError`] for a shape, shape velocity, body velocity, pose or flow that is not
    /// finite.
    pub fn drag_loads(
        &self,
        b: [f64; NB],
        b_dot: [f64; NB],
        xi: [f64; 3],
        pose: &Pose<f64>,
        velocity: [f64; 2],
        gradient: [[f64; 2]; 2],
    ) -> Result<DragLoads<NB>, ConnectionError> {
        crate::connection::check_finite(&b)?;
        let motion: Vec<f64> = b_dot.iter().chain(&xi).copied().collect();
        if motion.iter().any(|v| !v.is_finite()) {
            return Err(ConnectionError::NonFiniteInput {
                what: "shape and body velocities (ḃ, ξ)",
                values: motion,
            });
        }
        let (w, gb, h) = self.flow_in_link1(&b, pose, velocity, gradient)?;
        let l = self.geometry.scale();
        let bv = SVector::<f64, NB>::from(b);
        let bd = SVector::<f64, NB>::from(b_dot);
        // the link-1 frame's twist (units of L): ξ₁ = Ad_h (ξ − J_h ḃ)
        let xi_hat = SVector::<f64, 3>::new(xi[0] / l, xi[1] / l, xi[2]);
        let xi1 = match &h {
            None => xi_hat,
            Some((h, jh)) => h.adjoint() * (xi_hat - jh * bd),
        };
        let (f1, q) = self.link_loads(&bv, &xi1, &bd, &(w / l), &gb);
        // the wrench about the body frame's origin: Ad_hᵀ
        let f = match &h {
            None => f1,
            Some((h, _)) => h.adjoint().transpose() * f1,
        };
        let (force, torque) = (self.drag_scale * l * l, self.drag_scale * l * l * l);
        let loads = DragLoads {
            wrench: [f[0] * force, f[1] * force, f[2] * torque],
            joint_torques: std::array::from_fn(|j| q[j] * torque),
        };
        if loads.wrench.iter().chain(&loads.joint_torques).all(|v| v.is_finite()) {
            Ok(loads)
        } else {
            Err(ConnectionError::NotRepresentable { shape: b.to_vec() })
        }
    }

    /// The joint torques ([`Self::drag_loads`]) a linear flow exerts on the swimmer held at
    /// shape `b` (`ḃ = 0`) and otherwise free, so carried by the flow at its drift
    /// [`Self::flow_twist`]: the flow's forcing of the shape. Zero for every rigid part of the
    /// flow (a uniform velocity, a rotation); only the strain deforms a swimmer.
    ///
    /// # Errors
    /// As [`Self::flow_twist`].
    pub fn held_joint_torques(
        &self,
        b: [f64; NB],
        pose: &Pose<f64>,
        velocity: [f64; 2],
        gradient: [[f64; 2]; 2],
    ) -> Result<[f64; NB], ConnectionError> {
        let xi = self.flow_twist(b, pose, velocity, gradient)?;
        Ok(self
            .drag_loads(b, [0.0; NB], xi.into(), pose, velocity, gradient)?
            .joint_torques)
    }

    /// The flow seen from the link-1 frame: its velocity at the link-1 origin in link-1 axes
    /// (real units), its gradient in link-1 axes, and the body frame `h(b)` with `J_h` (units
    /// of `L`; `None` for the link-1 frame).
    #[allow(clippy::type_complexity)]
    fn flow_in_link1(
        &self,
        b: &[f64; NB],
        pose: &Pose<f64>,
        velocity: [f64; 2],
        gradient: [[f64; 2]; 2],
    ) -> Result<
        (
            SVector<f64, 2>,
            SMatrix<f64, 2, 2>,
            Option<(Pose<f64>, SMatrix<f64, 3, NB>)>,
        ),
        ConnectionError,
    > {
        let flow: Vec<f64> = velocity.iter().chain(gradient.iter().flatten()).copied().collect();
        if flow.iter().any(|v| !v.is_finite()) {
            return Err(ConnectionError::NonFiniteInput {
                what: "background flow (Ux, Uy, G11, G12, G21, G22)",
                values: flow,
            });
        }
        if ![pose.x, pose.y, pose.theta].iter().all(|v| v.is_finite()) {
            return Err(ConnectionError::NonFiniteInput {
                what: "pose (x, y, θ)",
                values: vec![pose.x, pose.y, pose.theta],
            });
        }
        let l = self.geometry.scale();
        let h = self
            .geometry
            .walk_to_frame(&SVector::<f64, NB>::from(*b), 1.0 / l, |_, _| {});
        let h_real = h
            .as_ref()
            .map_or(Pose::identity(), |(h, _)| Pose::new(h.x * l, h.y * l, h.theta));
        let g1 = pose.compose(&h_real.inverse());
        let rot = crate::lie::rot(g1.theta);
        let grad = SMatrix::<f64, 2, 2>::new(gradient[0][0], gradient[0][1], gradient[1][0], gradient[1][1]);
        let u = SVector::<f64, 2>::new(velocity[0], velocity[1]) + grad * SVector::<f64, 2>::new(g1.x, g1.y);
        Ok((rot.transpose() * u, rot.transpose() * grad * rot, h))
    }

    /// The drag summed link by link in the link-1 frame (units of `L` and of the largest drag
    /// coefficient): link-1 twist `xi1`, shape velocity `bd`, the flow `w + gb X` (link-1
    /// axes). Returns the wrench about the link-1 origin and the generalised forces on `b`.
    fn link_loads(
        &self,
        b: &SVector<f64, NB>,
        xi1: &SVector<f64, 3>,
        bd: &SVector<f64, NB>,
        w: &SVector<f64, 2>,
        gb: &SMatrix<f64, 2, 2>,
    ) -> (SVector<f64, 3>, SVector<f64, NB>) {
        let halves = self.geometry.halves();
        let mut f = SVector::<f64, 3>::zeros();
        let mut q = SVector::<f64, NB>::zeros();
        self.geometry.walk(b, 1.0 / self.geometry.scale(), |i, st| {
            let [ct, cn] = self.drag[i];
            let len = 2.0 * halves[i];
            let (u, p) = (st.u, st.p);
            let n = perp(&u);
            // the link's velocity at its centre and rate of turning, from the body and the shape
            let mut v = SVector::<f64, 2>::new(xi1[0] - xi1[2] * p[1], xi1[1] + xi1[2] * p[0]);
            let mut spin = xi1[2];
            for j in 0..NB {
                v[0] += st.dp[(0, j)] * bd[j];
                v[1] += st.dp[(1, j)] * bd[j];
                if j < i {
                    spin += bd[j];
                }
            }
            // relative to the local flow
            let rel = v - (w + gb * p);
            let rel_spin = spin - n.dot(&(gb * u));
            let fl = -(u * (len * ct * u.dot(&rel)) + n * (len * cn * n.dot(&rel)));
            let tau = -cn * len * len * len / 12.0 * rel_spin;
            f += SVector::<f64, 3>::new(fl[0], fl[1], p[0] * fl[1] - p[1] * fl[0] + tau);
            for j in 0..NB {
                let mut wj = st.dp[(0, j)] * fl[0] + st.dp[(1, j)] * fl[1];
                if j < i {
                    wj += tau;
                }
                q[j] += wj;
            }
        });
        (f, q)
    }

    /// The body velocity `ξ = −A(b) ḃ + ξ_flow(g, b)` in a linear flow (see
    /// [`Self::flow_twist`]).
    ///
    /// # Errors
    /// As [`Self::flow_twist`].
    pub fn body_velocity(
        &self,
        b: [f64; NB],
        b_dot: [f64; NB],
        pose: &Pose<f64>,
        velocity: [f64; 2],
        gradient: [[f64; 2]; 2],
    ) -> Result<SVector<f64, 3>, ConnectionError> {
        let still = self.velocity(&SVector::from(b), &SVector::from(b_dot))?;
        Ok(still + self.flow_twist(b, pose, velocity, gradient)?)
    }
}

impl<const NB: usize> PfaffianSystem<NB> for ViscousChain<NB> {
    /// The drag balance `ω_ξ ξ + ω_b ḃ = 0` about the body frame's origin, in its axes: in the
    /// link-1 frame, then moved by `ξ = Ad_h (ξ' − J_h ḃ)` and the wrench's `Ad_hᵀ`, so that
    /// `ω_ξ` stays the symmetric drag tensor.
    #[inline]
    fn pfaffian<T: Scalar>(&self, b: &SVector<T, NB>) -> (SMatrix<T, 3, 3>, SMatrix<T, 3, NB>) {
        let bal = self.balance_in_link1(b);
        match bal.frame {
            None => (bal.wx, bal.wb),
            Some((h, jh)) => {
                let ad = h.adjoint();
                let wx = ad.transpose() * bal.wx * ad;
                let wb = ad.transpose() * (bal.wb - bal.wx * ad * jh);
                (wx, wb)
            }
        }
    }

    fn length_scale(&self) -> f64 {
        self.geometry.scale()
    }

    fn singularity_reason(&self) -> &'static str {
        "the drag does not determine the body velocity (a rigid motion of the swimmer meets no resistance, e.g. a straight chain without tangential drag)"
    }
}

impl<const NB: usize> MetricField<NB> for ViscousChain<NB> {
    /// The power metric and its exact derivatives (dual numbers).
    fn metric_with_partials(&self, b: [f64; NB]) -> Result<MetricValue<NB>, ConnectionError> {
        let bd: SVector<DualSVec64<NB>, NB> = SVector::from_fn(|i, _| DualSVec64::<NB>::from_re(b[i]).derivative(i));
        let m = self.power_metric(&bd)?;
        let value = m.map(|v| v.re);
        let partials = std::array::from_fn(|k| m.map(|v| v.eps.0.map_or(0.0, |e| e[k])));
        if value.iter().chain(partials.iter().flatten()).all(|v| v.is_finite()) {
            Ok((value, partials))
        } else {
            Err(ConnectionError::NotRepresentable { shape: b.to_vec() })
        }
    }

    fn name(&self) -> &'static str {
        "power"
    }
}
