//! Representative connections of a swimmer in a linear flow, averaged over a range of headings
//! — the paper's treatment of the platform (its Fig. averagePlatformCurv), carried over to the
//! non-symmetric fibers of a swimmer in a shear or any other linear flow.
//!
//! With time as a base coordinate the swimmer's world-frame motion is
//!
//! ```text
//! ẋ = Rot(θ) [−A_xy(b) ḃ + ξ_flow,xy(x, y, θ, b)],   θ̇ = −A_θ(b) ḃ + ξ_flow,θ(θ, b) ,
//! ```
//!
//! the connection's translation rows and the drift's translation part turned into the world
//! frame. It depends on the heading `θ`, a fiber variable that the shape does not reduce away.
//! Over a heading range `[θ0, θ1]` (a robot whose heading stays in it, as the paper's
//! "limited reorientation over its trajectory") the uniform average over `θ` gives a
//! representative system on the shape alone:
//!
//! * the **ḃ columns**, `Ā(b) = (⟨Rot θ⟩ A_xy(b), A_θ(b))`
//!   ([`AveragedConnection`]). `A(b)` does not depend on the heading, so the average acts
//!   on the rotation only, and in closed form: `⟨Rot θ⟩ = sinc(w/2) Rot(θ̄)` with the range's
//!   width `w` and midpoint `θ̄` ([`HeadingRange::mean_rotation`]) — exact, no quadrature. It
//!   vanishes over a full turn (`sinc π = 0`): a swimmer whose heading runs over every
//!   direction uniformly has no mean world-frame velocity from its shape changes.
//!   `AveragedConnection` is a [`LocalConnection`], so its exterior derivative `d(−Ā)` and
//!   its brackets come exactly (dual numbers) from the same engine as `d(−A)`; since
//!   `⟨Rot θ⟩` is constant in the shape, `dĀ = (⟨Rot θ⟩ dA_xy, dA_θ)`. So, unlike the
//!   platform's (where the heading follows the shape and the edges of the plots deform first),
//!   a swimmer's uniformly averaged connection is the one at the midpoint heading shrunk by
//!   `sinc(w/2)`: by 1.1 % over the paper's ranges of width `π/6`, by 10 % over `π/2`.
//! * the **drift column**, `⟨(Rot θ ξ_flow,xy, ξ_flow,θ)⟩` at a given body-frame position
//!   `(x, y)` ([`averaged_drift`]): a linear flow's velocity depends on the position (a shear
//!   `u = (γ y, 0)` on `y` only), so the average is taken at a fixed `(x, y)` and the result
//!   depends on it. It is computed by Gauss–Legendre quadrature in `θ` with
//!   [`HEADING_NODES`] nodes. In a linear flow the world-frame drift is a trigonometric
//!   polynomial of degree at most 3 in `θ` (the flow turned into the body frame is of degree
//!   ≤ 2, turned back once more), and the heading rate of degree ≤ 2, so for any range up to a
//!   full turn the rule's error is round-off: for `cos kθ`, `sin kθ` with `k ≤ 3` over a full
//!   turn it is below `1e-15` (tested).
//! * the **heading rate** `⟨θ̇_flow⟩` (the drift's third component, which no rotation touches):
//!   for a rigid straight chain in shear `θ̇ = −γ sin²θ`, whose average over `[θ0, θ1]` is
//!   `−γ/2 (1 − (sin 2θ1 − sin 2θ0) / (2 (θ1 − θ0)))`, and `−γ/2` over a full turn.
//!
//! A range of zero width (`θ1 = θ0`) is allowed: every average is then the pointwise value at
//! `θ0`. A range with `θ1 < θ0`, a non-finite end, or a width above `2π` (that would count
//! some headings twice) is a [`HeadingRangeError`].

// Indexing cannot panic here: the fixed three-component drift and 2×2 rotations.
#![allow(clippy::indexing_slicing)]

use super::{LinearFlow, SwimError};
use crate::Scalar;
use crate::connection::{ConnectionError, LocalConnection, joint_pairs};
use crate::lie::Pose;
use crate::system::viscous_chain::ViscousChain;
use gauss_quad::GaussLegendre;
use nalgebra::{SMatrix, SVector};
use std::f64::consts::TAU;
use std::num::NonZeroUsize;

/// The Gauss–Legendre nodes of the heading averages (see the module documentation for the
/// accuracy).
pub const HEADING_NODES: usize = 24;

/// Why a heading range is not usable.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum HeadingRangeError {
    /// An end is NaN or infinite.
    #[error("invalid heading range [{lo:?}, {hi:?}]: both ends must be finite")]
    NotFinite {
        /// `θ0`.
        lo: f64,
        /// `θ1`.
        hi: f64,
    },
    /// `θ1 < θ0`.
    #[error("invalid heading range [{lo:?}, {hi:?}]: θ1 must not be below θ0")]
    Reversed {
        /// `θ0`.
        lo: f64,
        /// `θ1`.
        hi: f64,
    },
    /// `θ1 − θ0 > 2π`.
    #[error("invalid heading range [{lo:?}, {hi:?}]: its width {width:?} exceeds a full turn 2π")]
    WiderThanTurn {
        /// `θ0`.
        lo: f64,
        /// `θ1`.
        hi: f64,
        /// `θ1 − θ0`.
        width: f64,
    },
}

/// A range of headings `[θ0, θ1]`, `0 ≤ θ1 − θ0 ≤ 2π`, averaged over uniformly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingRange {
    lo: f64,
    hi: f64,
}

impl HeadingRange {
    /// `[lo, hi]`.
    ///
    /// ```
    /// use locomech::analysis::swim::average::{HeadingRange, HeadingRangeError};
    /// assert!(HeadingRange::new(0.5, 0.5).is_ok()); // zero width: the pointwise value
    /// assert!(matches!(HeadingRange::new(1.0, 0.0), Err(HeadingRangeError::Reversed { .. })));
    /// assert!(matches!(HeadingRange::new(0.0, f64::NAN), Err(HeadingRangeError::NotFinite { .. })));
    /// assert!(matches!(HeadingRange::new(0.0, 7.0), Err(HeadingRangeError::WiderThanTurn { .. })));
    /// ```
    ///
    /// # Errors
    /// [`HeadingRangeError`] for an end that is not finite, `hi < lo`, or `hi − lo > 2π`.
    pub fn new(lo: f64, hi: f64) -> Result<Self, HeadingRangeError> {
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(HeadingRangeError::NotFinite { lo, hi });
        }
        if hi < lo {
            return Err(HeadingRangeError::Reversed { lo, hi });
        }
        let width = hi - lo;
        // a full turn written as [θ0, θ0 + 2π] may round just above 2π
        if width > TAU * (1.0 + 4.0 * f64::EPSILON) {
            return Err(HeadingRangeError::WiderThanTurn { lo, hi, width });
        }
        Ok(Self { lo, hi })
    }

    /// The full turn `[lo, lo + 2π]`.
    ///
    /// # Errors
    /// [`HeadingRangeError::NotFinite`] for a start that is not finite.
    pub fn full_turn(lo: f64) -> Result<Self, HeadingRangeError> {
        if !lo.is_finite() {
            return Err(HeadingRangeError::NotFinite { lo, hi: lo + TAU });
        }
        Ok(Self { lo, hi: lo + TAU })
    }

    /// `θ0`.
    pub fn lo(&self) -> f64 {
        self.lo
    }

    /// `θ1`.
    pub fn hi(&self) -> f64 {
        self.hi
    }

    /// `θ1 − θ0`.
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }

    /// `⟨Rot θ⟩ = sinc(w/2) Rot(θ̄)`, in closed form (`Rot(θ0)` for a zero width).
    pub fn mean_rotation(&self) -> SMatrix<f64, 2, 2> {
        let half = 0.5 * self.width();
        let sinc = if half == 0.0 { 1.0 } else { half.sin() / half };
        crate::lie::rot(0.5 * (self.lo + self.hi)) * sinc
    }

    /// The Gauss–Legendre rule of `n` nodes on the range: `(θ_k, w_k)` with `Σ w_k = 1`, so
    /// that `⟨f⟩ ≈ Σ w_k f(θ_k)`.
    pub fn nodes(&self, n: NonZeroUsize) -> Vec<(f64, f64)> {
        let mid = 0.5 * (self.lo + self.hi);
        let half = 0.5 * self.width();
        GaussLegendre::new(n)
            .as_node_weight_pairs()
            .iter()
            .map(|&(x, w)| (mid + half * x, 0.5 * w))
            .collect()
    }

    /// The rule of [`HEADING_NODES`] nodes.
    pub fn heading_nodes(&self) -> Vec<(f64, f64)> {
        self.nodes(NonZeroUsize::new(HEADING_NODES).unwrap_or(NonZeroUsize::MIN))
    }
}

/// The heading-averaged ḃ columns of the world-frame connection,
/// `Ā(b) = (⟨Rot θ⟩ A_xy(b), A_θ(b))`: `−Ā ḃ` is the mean world velocity `(ẋ, ẏ, θ̇)` that
/// the shape changes give over the range (the drift aside).
///
/// ```
/// use locomech::analysis::swim::average::{AveragedConnection, HeadingRange};
/// use locomech::connection::LocalConnection;
/// use locomech::system::viscous_chain::ViscousChain;
/// use locomech::system::wheeled_chain::BodyFrame;
/// let purcell = ViscousChain::purcell(2.0, BodyFrame::Middle).unwrap();
/// let turn = AveragedConnection::new(&purcell, HeadingRange::full_turn(0.0).unwrap());
/// let a = turn.connection_at([0.5, -0.3]).unwrap();
/// // over a full turn the translation rows vanish; the rotation row is the body connection's
/// assert!(a.row(0).amax() < 1e-15 && a.row(1).amax() < 1e-15);
/// assert_eq!(a.row(2), purcell.connection_at([0.5, -0.3]).unwrap().row(2));
/// ```
#[derive(Debug, Clone, Copy)]
pub struct AveragedConnection<'a, C> {
    inner: &'a C,
    range: HeadingRange,
    mean: SMatrix<f64, 2, 2>,
}

impl<'a, C> AveragedConnection<'a, C> {
    /// The body connection `inner` averaged over `range`.
    pub fn new(inner: &'a C, range: HeadingRange) -> Self {
        Self {
            inner,
            range,
            mean: range.mean_rotation(),
        }
    }

    /// The range.
    pub fn range(&self) -> HeadingRange {
        self.range
    }

    /// `⟨Rot θ⟩`.
    pub fn mean_rotation(&self) -> SMatrix<f64, 2, 2> {
        self.mean
    }

    fn turn<T: Scalar, const NB: usize>(&self, a: SMatrix<T, 3, NB>) -> SMatrix<T, 3, NB> {
        let m = self.mean.map(T::cst);
        let top = m * a.fixed_rows::<2>(0);
        let mut out = a;
        out.fixed_rows_mut::<2>(0).copy_from(&top);
        out
    }
}

impl<C: LocalConnection<3, NB>, const NB: usize> LocalConnection<3, NB> for AveragedConnection<'_, C> {
    fn connection<T: Scalar>(&self, b: &SVector<T, NB>) -> Result<SMatrix<T, 3, NB>, ConnectionError> {
        Ok(self.turn(self.inner.connection(b)?))
    }
    fn fraction<T: Scalar>(&self, b: &SVector<T, NB>) -> Result<(SMatrix<T, 3, NB>, T), ConnectionError> {
        let (n, s) = self.inner.fraction(b)?;
        Ok((self.turn(n), s))
    }
    fn singularity_measure<T: Scalar>(&self, b: &SVector<T, NB>) -> T {
        self.inner.singularity_measure(b)
    }
}

/// The world-frame drift `(Rot θ ξ_flow,xy, ξ_flow,θ)` of `chain` at shape `b` and world pose
/// `pose` in `flow`: the world velocity of the body frame that the fluid alone gives it.
///
/// # Errors
/// [`ConnectionError`] as [`ViscousChain::flow_twist`].
pub fn world_drift<const NB: usize>(
    chain: &ViscousChain<NB>,
    flow: &LinearFlow,
    pose: &Pose<f64>,
    b: [f64; NB],
) -> Result<SVector<f64, 3>, ConnectionError> {
    let xi = chain.flow_twist(b, pose, flow.velocity(), flow.gradient())?;
    let (s, c) = crate::scalar::sin_cos(pose.theta);
    Ok(SVector::<f64, 3>::new(
        c * xi[0] - s * xi[1],
        s * xi[0] + c * xi[1],
        xi[2],
    ))
}

/// The heading-averaged drift column `⟨(Rot θ ξ_flow,xy, ξ_flow,θ)⟩` over `range` with the
/// body frame's origin at the world position `position = (x, y)` (a shear's drift depends on
/// `y`, a general linear flow's on `x` too), by Gauss–Legendre quadrature ([`HEADING_NODES`]
/// nodes; see the module documentation for its accuracy). Its third component is the mean
/// heading rate ([`averaged_heading_rate`]).
///
/// ```
/// use locomech::analysis::swim::LinearFlow;
/// use locomech::analysis::swim::average::{HeadingRange, averaged_drift};
/// use locomech::system::viscous_chain::ViscousChain;
/// use locomech::system::wheeled_chain::BodyFrame;
/// let purcell = ViscousChain::purcell(2.0, BodyFrame::Middle).unwrap();
/// let shear = LinearFlow::shear(0.1).unwrap();
/// let d = averaged_drift(&purcell, &shear, [0.0, 2.0], [0.0; 2], HeadingRange::full_turn(0.0).unwrap()).unwrap();
/// // a straight rod turns at −γ sin²θ: −γ/2 on average over a turn; at y = 2 it is carried at γ y
/// assert!((d[2] + 0.05).abs() < 1e-15 && (d[0] - 0.2).abs() < 1e-14 && d[1].abs() < 1e-15);
/// ```
///
/// # Errors
/// [`SwimError`] for a position that is not finite, or where the drag balance fails.
pub fn averaged_drift<const NB: usize>(
    chain: &ViscousChain<NB>,
    flow: &LinearFlow,
    position: [f64; 2],
    b: [f64; NB],
    range: HeadingRange,
) -> Result<SVector<f64, 3>, SwimError> {
    crate::param::finite("position x", position[0])?;
    crate::param::finite("position y", position[1])?;
    let mut sum = SVector::<f64, 3>::zeros();
    for (theta, w) in range.heading_nodes() {
        let pose = Pose::new(position[0], position[1], theta);
        sum += world_drift(chain, flow, &pose, b)? * w;
    }
    Ok(sum)
}

/// The mean heading rate `⟨θ̇_flow⟩` over `range` at shape `b` (in a linear flow the heading
/// rate does not depend on the position).
///
/// ```
/// use locomech::analysis::swim::LinearFlow;
/// use locomech::analysis::swim::average::{HeadingRange, averaged_heading_rate};
/// use locomech::system::viscous_chain::ViscousChain;
/// use locomech::system::wheeled_chain::BodyFrame;
/// let purcell = ViscousChain::purcell(2.0, BodyFrame::Middle).unwrap();
/// let (g, t0, t1) = (0.3, 0.2, 1.1);
/// let rate = averaged_heading_rate(&purcell, &LinearFlow::shear(g).unwrap(), [0.0; 2],
///     HeadingRange::new(t0, t1).unwrap()).unwrap();
/// let want = -g / 2.0 * (1.0 - ((2.0 * t1).sin() - (2.0 * t0).sin()) / (2.0 * (t1 - t0)));
/// assert!((rate - want).abs() < 1e-15);
/// ```
///
/// # Errors
/// As [`averaged_drift`].
pub fn averaged_heading_rate<const NB: usize>(
    chain: &ViscousChain<NB>,
    flow: &LinearFlow,
    b: [f64; NB],
    range: HeadingRange,
) -> Result<f64, SwimError> {
    Ok(averaged_drift(chain, flow, [0.0; 2], b, range)?[2])
}

/// The representative (heading-averaged) system of a swimmer at one shape
/// ([`heading_average`]).
#[derive(Debug, Clone, PartialEq)]
pub struct HeadingAverage<const NB: usize> {
    /// The range.
    pub range: HeadingRange,
    /// `⟨Rot θ⟩`.
    pub mean_rotation: SMatrix<f64, 2, 2>,
    /// `Ā(b)`, the ḃ columns (world frame; the mean velocity is `−Ā ḃ + drift`).
    pub connection: SMatrix<f64, 3, NB>,
    /// `d(−Ā)` for every joint pair `(i, j)`, `i < j`, in the order of
    /// [`joint_pairs`].
    pub neg_d_connection: Vec<((usize, usize), SVector<f64, 3>)>,
    /// The drift column `⟨(Rot θ ξ_flow,xy, ξ_flow,θ)⟩` at the position asked.
    pub drift: SVector<f64, 3>,
    /// `⟨θ̇_flow⟩` (the drift's third component).
    pub heading_rate: f64,
}

/// The representative system of `chain` at shape `b` over `range` in `flow`, the drift at the
/// body-frame position `position`: [`AveragedConnection`], its exterior derivative and
/// [`averaged_drift`].
///
/// # Errors
/// [`SwimError`] as [`averaged_drift`], or where the connection fails.
pub fn heading_average<const NB: usize>(
    chain: &ViscousChain<NB>,
    flow: &LinearFlow,
    position: [f64; 2],
    b: [f64; NB],
    range: HeadingRange,
) -> Result<HeadingAverage<NB>, SwimError> {
    let avg = AveragedConnection::new(chain, range);
    let jac = avg.jacobian(b)?;
    let neg_d_connection = joint_pairs::<NB>().map(|(i, j)| ((i, j), -jac.pair(i, j))).collect();
    let drift = averaged_drift(chain, flow, position, b, range)?;
    Ok(HeadingAverage {
        range,
        mean_rotation: avg.mean_rotation(),
        connection: jac.value,
        neg_d_connection,
        drift,
        heading_rate: drift[2],
    })
}
