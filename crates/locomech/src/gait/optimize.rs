//! Optimal Fourier gaits: the gait of order 1–5 in all joints that maximises a net displacement
//! per period (`x`, `y` or `θ` of `g(T)`) or an efficiency (`x` displacement per path length in
//! a shape metric: constant, or shape-dependent like a swimmer's dissipated power), or that
//! reaches a target displacement at the least path length,
//! with every joint bounded and the whole gait kept clear of the singular set.
//!
//! * **Exact objective.** The displacement is the reconstruction's `g(T)` (the integration of
//!   [`reconstruct_integrated()`](crate::gait::reconstruct_integrated()), whose dense output
//!   the gradient needs), not a Stokes estimate; the returned optimum's displacement is
//!   [`reconstruct()`](crate::gait::reconstruct())'s.
//! * **Exact gradient.** With `ġ = g ξ` and `ξ = −A(b) b'`, the first variation of the
//!   reconstruction is `δg(T) g(T)⁻¹ = ∫₀^{2π} Ad_{g(s)} δξ(s) ds`, with
//!   `δξ = −(∂_i A b') δb_i − A_i δb'_i` from the exact connection Jacobian (dual numbers),
//!   integrated by Simpson's rule on the reconstruction's own dense output (the integrand is
//!   smooth but not periodic, since `g(2π) ≠ g(0)`) ([`displacement_gradient`]; tested against
//!   finite differences).
//! * **Constraints, typed.** Every joint obeys `|b_i(s)| ≤ B`, and the singularity measure
//!   `σ` of the connection keeps one sign with `side · σ(b(s)) ≥ ε` along the whole gait, so
//!   a gait never meets the singular set, removably or not (a removable crossing is a set of
//!   measure zero among gaits, and near a non-removable one the displacement grows without
//!   bound: the clearance `ε` is what makes the problem well posed). Each constraint is
//!   evaluated at its minimum along the gait (samples, then golden-section refinement of every
//!   local minimum). The optimiser is a log-barrier method: L-BFGS (argmin) with a backtracking
//!   Armijo line search on `−J − μ Σ ln(slack)`, whose cost is `+∞` outside the feasible set,
//!   so no accepted iterate violates a constraint; `μ` falls by ten per stage. The returned gait
//!   is checked again on a scan twice as fine, and a violation is an error
//!   ([`OptimizeError::ConstraintViolated`]), never a result.
//! * **Targets.** The equality `g(T) = target` of [`GaitProblem::reach`] is an augmented
//!   Lagrangian on top of the barrier; a target no run reaches within its tolerance is
//!   [`OptimizeError::Unreachable`], and the returned gait's own reconstruction must reach it.

// Indexing cannot panic here: coefficient vectors hold NB (2N + 1) entries, indexed by the
// layout of `coefficient_index`.
#![allow(clippy::indexing_slicing)]

use super::velocity::golden_min;
use super::{FourierGait, Gait, GaitError, InvalidGait, reconstruct, trajectory};
use crate::connection::metric::ShapeMetric;
use crate::connection::{ConnectionError, LocalConnection};
use crate::lie::Pose;
use crate::ode::OdeOptions;
use argmin::core::observers::{Observe, ObserverMode};
use argmin::core::{CostFunction, Executor, Gradient, IterState, KV, State, TerminationReason};
use argmin::solver::linesearch::BacktrackingLineSearch;
use argmin::solver::linesearch::condition::ArmijoCondition;
use argmin::solver::quasinewton::LBFGS;
use nalgebra::{SMatrix, SVector};
use num_dual::Dual64;
use std::cell::{Cell, RefCell};
use std::f64::consts::TAU;
use std::sync::{Arc, Mutex};

/// The highest Fourier order optimised.
pub const MAX_ORDER: usize = 5;

/// What the optimiser maximises.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Objective {
    /// The net displacement `x(T)` per period (in the initial body frame).
    X,
    /// The net displacement `y(T)` per period.
    Y,
    /// The net rotation `θ(T)` per period.
    Theta,
    /// `x(T)` per unit path length of the gait in the shape metric.
    Efficiency,
    /// The least path length in the shape metric among the gaits whose `g(T)` equals a target
    /// displacement (posed by [`GaitProblem::reach`]).
    Target,
}

/// A problem that cannot be posed, or an optimum that cannot be certified.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OptimizeError {
    /// A setting is out of range.
    #[error("invalid {name} {value}: {reason}")]
    InvalidParameter {
        /// The setting.
        name: &'static str,
        /// Its value, as given.
        value: String,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// No small gait inside the bounds keeps the clearance.
    #[error(
        "no starting gait: no shape with |b_i| ≤ B/2 has singularity measure above the clearance {clearance} (the feasible set is empty or too thin)"
    )]
    NoFeasibleStart {
        /// The clearance asked for.
        clearance: f64,
    },
    /// A gait violates a constraint (checked on every returned gait).
    #[error("the gait violates the {constraint} at phase {phase:.6}: slack {slack:e}")]
    ConstraintViolated {
        /// Which constraint.
        constraint: String,
        /// Where along the gait.
        phase: f64,
        /// The (non-positive) slack there.
        slack: f64,
    },
    /// A gait cannot be built from the coefficients.
    #[error(transparent)]
    Gait(#[from] InvalidGait),
    /// The reconstruction failed.
    #[error(transparent)]
    Reconstruction(#[from] GaitError),
    /// No gait within the bounds and the clearance was found whose displacement equals the
    /// target.
    #[error(
        "the target displacement (x, y, θ) = ({:.6}, {:.6}, {:.6}) is not reached within the joint bound and the clearance: the closest gait found reaches ({:.6}, {:.6}, {:.6}), off by {residual:.3e}",
        target[0], target[1], target[2], closest[0], closest[1], closest[2]
    )]
    Unreachable {
        /// The target `(x, y, θ)`.
        target: [f64; 3],
        /// The displacement of the closest gait found.
        closest: [f64; 3],
        /// The largest component of `closest − target`.
        residual: f64,
    },
    /// The shape metric cannot be evaluated along the gait.
    #[error("the shape metric cannot be evaluated along the gait: {0}")]
    Metric(#[from] ConnectionError),
    /// The optimiser itself failed.
    #[error("the optimiser failed: {0}")]
    Solver(String),
}

/// The optimisation problem: objective, gait order, constraints, accuracy and budget.
#[derive(Debug, Clone, PartialEq)]
pub struct GaitProblem<const NB: usize> {
    objective: Objective,
    order: usize,
    bound: f64,
    clearance: f64,
    metric: ShapeMetric<NB>,
    rtol: f64,
    max_iter: u64,
    target: Option<[f64; 3]>,
    target_tol: f64,
}

impl<const NB: usize> GaitProblem<NB> {
    /// A problem with the identity metric, `rtol = 1e-10` and at most 3000 iterations.
    ///
    /// ```
    /// use locomech::gait::optimize::{GaitProblem, Objective};
    /// assert!(GaitProblem::<2>::new(Objective::X, 1, 1.0, 0.1).is_ok());
    /// assert!(GaitProblem::<2>::new(Objective::X, 6, 1.0, 0.1).is_err());
    /// assert!(GaitProblem::<2>::new(Objective::X, 1, -1.0, 0.1).is_err());
    /// ```
    ///
    /// # Errors
    /// [`OptimizeError::InvalidParameter`] for an order outside 1–5, a bound that is not a
    /// positive finite angle, a clearance outside `(0, 1)`, or [`Objective::Target`] (a target
    /// is posed by [`Self::reach`]).
    pub fn new(objective: Objective, order: usize, bound: f64, clearance: f64) -> Result<Self, OptimizeError> {
        if objective == Objective::Target {
            return Err(OptimizeError::InvalidParameter {
                name: "objective",
                value: "target".into(),
                reason: "a target displacement is posed with its target (GaitProblem::reach)",
            });
        }
        if !(1..=MAX_ORDER).contains(&order) {
            return Err(OptimizeError::InvalidParameter {
                name: "order",
                value: order.to_string(),
                reason: "Fourier gaits of order 1 to 5 are optimised",
            });
        }
        if !(bound > 0.0 && bound.is_finite()) {
            return Err(OptimizeError::InvalidParameter {
                name: "bound",
                value: format!("{bound:?}"),
                reason: "the joint bound must be a positive finite angle",
            });
        }
        if !(clearance > 0.0 && clearance < 1.0) {
            return Err(OptimizeError::InvalidParameter {
                name: "clearance",
                value: format!("{clearance:?}"),
                reason: "the clearance bounds the singularity measure, which lies in [-1, 1]; it must lie in (0, 1)",
            });
        }
        Ok(Self {
            objective,
            order,
            bound,
            clearance,
            metric: ShapeMetric::identity(),
            rtol: 1e-10,
            max_iter: 3000,
            target: None,
            target_tol: 1e-7,
        })
    }

    /// The gait of least path length (in the shape metric) whose net displacement `g(T)`
    /// equals `target = (x, y, θ)` within the target tolerance (default `1e-7` in every
    /// component), under the same bound and clearance.
    ///
    /// ```
    /// use locomech::gait::optimize::{GaitProblem, Objective};
    /// let p = GaitProblem::<2>::reach([0.5, 0.0, 0.0], 1, 1.0, 0.1).unwrap();
    /// assert_eq!(p.objective(), Objective::Target);
    /// assert!(GaitProblem::<2>::reach([0.0; 3], 1, 1.0, 0.1).is_err());
    /// ```
    ///
    /// # Errors
    /// [`OptimizeError::InvalidParameter`] as for [`Self::new`], and for a target that is not
    /// finite or is zero (the least-cost gait would not move).
    pub fn reach(target: [f64; 3], order: usize, bound: f64, clearance: f64) -> Result<Self, OptimizeError> {
        let mut p = Self::new(Objective::X, order, bound, clearance)?;
        let bad = |reason| OptimizeError::InvalidParameter {
            name: "target",
            value: format!("{target:?}"),
            reason,
        };
        if target.iter().any(|v| !v.is_finite()) {
            return Err(bad("every component must be finite"));
        }
        if target.iter().all(|v| *v == 0.0) {
            return Err(bad("a zero displacement needs no motion: the target must be non-zero"));
        }
        p.objective = Objective::Target;
        p.target = Some(target);
        Ok(p)
    }

    /// The same problem with another target tolerance: the largest admissible component of
    /// `g(T) − target`.
    ///
    /// # Errors
    /// [`OptimizeError::InvalidParameter`] outside `[1e-9, 1e-2]` (the reconstruction's own
    /// accuracy bounds it below).
    pub fn with_target_tolerance(mut self, tol: f64) -> Result<Self, OptimizeError> {
        if !(1e-9..=1e-2).contains(&tol) {
            return Err(OptimizeError::InvalidParameter {
                name: "target-tol",
                value: format!("{tol:?}"),
                reason: "the target tolerance must lie in [1e-9, 1e-2]",
            });
        }
        self.target_tol = tol;
        Ok(self)
    }

    /// The target displacement (for [`Objective::Target`]).
    pub fn target(&self) -> Option<[f64; 3]> {
        self.target
    }

    /// The target tolerance.
    pub fn target_tolerance(&self) -> f64 {
        self.target_tol
    }

    /// The same problem with a constant shape metric (symmetric positive definite).
    ///
    /// # Errors
    /// [`OptimizeError::InvalidParameter`] for a metric that is not finite, symmetric and
    /// positive definite.
    pub fn with_metric(mut self, metric: SMatrix<f64, NB, NB>) -> Result<Self, OptimizeError> {
        let bad = |reason| OptimizeError::InvalidParameter {
            name: "metric",
            value: format!("{:?}", metric.as_slice()),
            reason,
        };
        if metric.iter().any(|v| !v.is_finite()) {
            return Err(bad("every entry must be finite"));
        }
        if (metric - metric.transpose()).amax() > 1e-12 * metric.amax() {
            return Err(bad("the metric must be symmetric"));
        }
        if metric.cholesky().is_none() {
            return Err(bad("the metric must be positive definite"));
        }
        self.metric = ShapeMetric::Constant(metric);
        Ok(self)
    }

    /// The same problem with any shape metric: constant (checked as by [`Self::with_metric`])
    /// or shape-dependent (e.g. a swimmer's power metric), whose path length
    /// `∮ √(b'ᵀ M(b) b') ds` is then the cost.
    ///
    /// # Errors
    /// [`OptimizeError::InvalidParameter`] for a constant metric that is not finite, symmetric
    /// and positive definite.
    pub fn with_shape_metric(self, metric: ShapeMetric<NB>) -> Result<Self, OptimizeError> {
        match metric {
            ShapeMetric::Constant(g) => self.with_metric(g),
            field => Ok(Self { metric: field, ..self }),
        }
    }

    /// The same problem with another iteration budget (L-BFGS iterations over all stages).
    ///
    /// # Errors
    /// [`OptimizeError::InvalidParameter`] for zero.
    pub fn with_max_iter(mut self, max_iter: u64) -> Result<Self, OptimizeError> {
        if max_iter == 0 {
            return Err(OptimizeError::InvalidParameter {
                name: "max-iter",
                value: "0".into(),
                reason: "at least one iteration is needed",
            });
        }
        self.max_iter = max_iter;
        Ok(self)
    }

    /// The same problem with another relative tolerance of the reconstruction.
    ///
    /// # Errors
    /// [`OptimizeError::InvalidParameter`] outside `[1e-14, 1e-6]`.
    pub fn with_rtol(mut self, rtol: f64) -> Result<Self, OptimizeError> {
        if !(1e-14..=1e-6).contains(&rtol) {
            return Err(OptimizeError::InvalidParameter {
                name: "rtol",
                value: format!("{rtol:?}"),
                reason: "the optimiser's tolerance must lie in [1e-14, 1e-6]",
            });
        }
        self.rtol = rtol;
        Ok(self)
    }

    /// The objective.
    pub fn objective(&self) -> Objective {
        self.objective
    }

    /// The Fourier order.
    pub fn order(&self) -> usize {
        self.order
    }

    /// The joint bound `B`.
    pub fn bound(&self) -> f64 {
        self.bound
    }

    /// The iteration budget.
    pub fn max_iter(&self) -> u64 {
        self.max_iter
    }

    /// The clearance `ε` from the singular set.
    pub fn clearance(&self) -> f64 {
        self.clearance
    }

    /// The shape metric.
    pub fn metric(&self) -> &ShapeMetric<NB> {
        &self.metric
    }

    /// The integration options of every reconstruction (those of `snake gait` at this `rtol`).
    pub fn ode_options(&self) -> OdeOptions {
        OdeOptions::with_tolerances(self.rtol, self.rtol * 1e-3)
    }
}

/// The coefficient vector `[mean, cos₁, sin₁, …, cos_N, sin_N]` (each block one value per
/// joint) of a Fourier gait.
pub fn coefficients<const NB: usize>(g: &FourierGait<NB>) -> Vec<f64> {
    let mut p = g.mean().to_vec();
    for (c, s) in g.cos().iter().zip(g.sin()) {
        p.extend_from_slice(c);
        p.extend_from_slice(s);
    }
    p
}

/// The Fourier gait of a coefficient vector laid out as by [`coefficients`].
///
/// # Errors
/// [`InvalidGait`] for a length that is not `NB (2N + 1)`, non-finite values or a motionless gait.
pub fn from_coefficients<const NB: usize>(p: &[f64], omega: f64) -> Result<FourierGait<NB>, InvalidGait> {
    let blocks = p.len() / NB.max(1);
    if NB == 0 || !p.len().is_multiple_of(NB) || blocks.is_multiple_of(2) {
        return Err(InvalidGait::Coefficients {
            len: p.len(),
            joints: NB,
        });
    }
    let block = |k: usize| -> [f64; NB] { std::array::from_fn(|i| p[k * NB + i]) };
    let order = (blocks - 1) / 2;
    FourierGait::new(
        block(0),
        (0..order).map(|k| block(2 * k + 1)).collect(),
        (0..order).map(|k| block(2 * k + 2)).collect(),
        omega,
    )
}

/// `(φ(s), φ'(s))` of the basis function of block `block` (0: mean, `2k − 1`: `cos ks`, `2k`:
/// `sin ks`).
pub(crate) fn basis(block: usize, s: f64) -> (f64, f64) {
    if block == 0 {
        return (1.0, 0.0);
    }
    let k = block.div_ceil(2) as f64;
    let (sn, cs) = (k * s).sin_cos();
    if block % 2 == 1 { (cs, -k * sn) } else { (sn, k * cs) }
}

/// The net displacement `g(T) = (x, y, θ)` of a Fourier gait and its exact gradient with
/// respect to the coefficients (layout of [`coefficients`]).
#[derive(Debug, Clone, PartialEq)]
pub struct DisplacementGradient {
    /// `(x, y, θ)` of `g(T)`.
    pub displacement: [f64; 3],
    /// `∂x/∂p`, `∂y/∂p`, `∂θ/∂p`.
    pub gradient: [Vec<f64>; 3],
}

/// The trapezoidal nodes per cycle of the gradient integrals.
fn gradient_samples(order: usize) -> usize {
    256 * order.max(1)
}

/// `g(T)` by the reconstruction and its gradient by the first variation
/// `δg(T) g(T)⁻¹ = ∫ Ad_{g(s)} δξ(s) ds` (Simpson's rule on `samples` intervals of the dense
/// output, rounded up to even; fourth order, the integrand being smooth off the singular set).
///
/// # Errors
/// [`GaitError`] when the gait cannot be reconstructed, or when it meets the singular set
/// (the gradient needs the connection's Jacobian at every node).
pub fn displacement_gradient<C, const NB: usize>(
    conn: &C,
    gait: &FourierGait<NB>,
    samples: usize,
    opts: &OdeOptions,
) -> Result<DisplacementGradient, GaitError>
where
    C: LocalConnection<3, NB>,
{
    // Simpson's rule needs an even number of intervals
    let m = samples.max(16).next_multiple_of(2);
    let traj = trajectory(conn, gait, 1, m, opts)?;
    let last = traj.last().map_or(Pose::new(0.0, 0.0, 0.0), |(_, _, g)| *g);
    let np = NB * (2 * gait.order() + 1);
    let mut w = [vec![0.0; np], vec![0.0; np], vec![0.0; np]];
    let h = TAU / m as f64;
    for (k, (s, b, g)) in traj.iter().enumerate().take(m + 1) {
        let weight = h / 3.0
            * if k == 0 || k == m {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
        let (_, bd) = gait.at_phase(*s);
        let jac = conn.jacobian(*b)?;
        let (sn, cs) = g.theta.sin_cos();
        // Ad_g (v, ω) = (R(θ) v + ω (y, −x), ω)
        let ad = |v: SVector<f64, 3>| -> [f64; 3] {
            [
                cs * v[0] - sn * v[1] + v[2] * g.y,
                sn * v[0] + cs * v[1] - v[2] * g.x,
                v[2],
            ]
        };
        for i in 0..NB {
            // δξ = u φ + a φ' for δb_i = φ
            let u = ad(-(jac.partials[i] * bd));
            let a = ad(-jac.value.column(i).into_owned());
            for block in 0..2 * gait.order() + 1 {
                let (f, fd) = basis(block, *s);
                let j = block * NB + i;
                for c in 0..3 {
                    w[c][j] += weight * (u[c] * f + a[c] * fd);
                }
            }
        }
    }
    // ∂(x, y) = W_v + W_θ (−y, x), ∂θ = W_θ at g(T)
    let [wx, wy, wt] = w;
    let gx = wx.iter().zip(&wt).map(|(a, t)| a - t * last.y).collect();
    let gy = wy.iter().zip(&wt).map(|(a, t)| a + t * last.x).collect();
    Ok(DisplacementGradient {
        displacement: [last.x, last.y, last.theta],
        gradient: [gx, gy, wt],
    })
}

/// The path length `∮ √(b'ᵀ G b') ds` of a Fourier gait in the metric `G` and its gradient
/// with respect to the coefficients (trapezoidal rule on `samples` phases: exact up to
/// round-off for a trigonometric polynomial sampled well above its order, wherever `b' ≠ 0`).
pub fn path_length<const NB: usize>(
    gait: &FourierGait<NB>,
    metric: &SMatrix<f64, NB, NB>,
    samples: usize,
) -> (f64, Vec<f64>) {
    let m = samples.max(16);
    let h = TAU / m as f64;
    let nblocks = 2 * gait.order() + 1;
    let mut grad = vec![0.0; NB * nblocks];
    let mut len = 0.0;
    for k in 0..m {
        let s = h * k as f64;
        let (_, bd) = gait.at_phase(s);
        let gb = metric * bd;
        let speed = bd.dot(&gb).max(0.0).sqrt();
        len += h * speed;
        if speed > 0.0 {
            for block in 0..nblocks {
                let (_, fd) = basis(block, s);
                for i in 0..NB {
                    grad[block * NB + i] += h * gb[i] * fd / speed;
                }
            }
        }
    }
    (len, grad)
}

/// The path length `∮ √(b'ᵀ M(b) b') ds` of a Fourier gait in any shape metric and its
/// gradient with respect to the coefficients (trapezoidal rule on `samples` phases: the
/// integrand is smooth and periodic, so the rule converges geometrically). With `δb_i = φ`,
/// `δ√(b'ᵀ M b') = (b'ᵀ M φ' + ½ b'ᵀ (∂_i M) b' φ) / √(b'ᵀ M b')`, the metric's derivatives
/// exact ([`MetricField`](crate::connection::metric::MetricField)).
///
/// # Errors
/// [`ConnectionError`] where a shape-dependent metric cannot be evaluated.
pub fn path_length_in<const NB: usize>(
    gait: &FourierGait<NB>,
    metric: &ShapeMetric<NB>,
    samples: usize,
) -> Result<(f64, Vec<f64>), ConnectionError> {
    if let ShapeMetric::Constant(g) = metric {
        return Ok(path_length(gait, g, samples));
    }
    let m = samples.max(16);
    let h = TAU / m as f64;
    let nblocks = 2 * gait.order() + 1;
    let mut grad = vec![0.0; NB * nblocks];
    let mut len = 0.0;
    for k in 0..m {
        let s = h * k as f64;
        let (b, bd) = gait.at_phase(s);
        let (g, dg) = metric.at(b.into())?;
        let gb = g * bd;
        let speed = bd.dot(&gb).max(0.0).sqrt();
        len += h * speed;
        if speed > 0.0 {
            let q: [f64; NB] = std::array::from_fn(|i| bd.dot(&(dg[i] * bd)));
            for block in 0..nblocks {
                let (f, fd) = basis(block, s);
                for i in 0..NB {
                    grad[block * NB + i] += h * (gb[i] * fd + 0.5 * q[i] * f) / speed;
                }
            }
        }
    }
    Ok((len, grad))
}

/// The tightest point of one constraint along a gait.
#[derive(Debug, Clone, PartialEq)]
pub struct Slack {
    /// Which constraint: `clearance` or `bound on joint k` (upper/lower).
    pub constraint: String,
    /// Its smallest slack along the gait (positive: satisfied).
    pub slack: f64,
    /// The phase where it is smallest.
    pub phase: f64,
    /// The gradient of the slack with respect to the coefficients (Danskin: at that phase).
    pub gradient: Vec<f64>,
}

/// The slacks of every constraint along `gait`, tightest point first refined: clearance
/// `side · σ(b) − ε` and joint bounds `B ∓ b_i`, each minimised over the gait (`samples`
/// phases, then golden-section refinement of every sampled local minimum).
pub fn slacks<C, const NB: usize>(
    conn: &C,
    gait: &FourierGait<NB>,
    problem: &GaitProblem<NB>,
    side: f64,
    samples: usize,
) -> Vec<Slack>
where
    C: LocalConnection<3, NB>,
{
    let m = samples.max(16);
    let h = TAU / m as f64;
    let (eps, bound) = (problem.clearance, problem.bound);
    let mut out = Vec::with_capacity(1 + 2 * NB);
    let nblocks = 2 * gait.order() + 1;
    let q_clear = |s: f64| side * conn.singularity_measure(&gait.shape_at_phase(s)) - eps;
    // ∂/∂p of a shape function with gradient `gb` at phase s
    let chain = |gb: &SVector<f64, NB>, s: f64| -> Vec<f64> {
        let mut g = vec![0.0; NB * nblocks];
        for block in 0..nblocks {
            let (f, _) = basis(block, s);
            for i in 0..NB {
                g[block * NB + i] = gb[i] * f;
            }
        }
        g
    };
    let (s, v) = minimum(&q_clear, m, h);
    let b = gait.shape_at_phase(s);
    let gb = SVector::<f64, NB>::from_fn(|i, _| {
        let bd = SVector::<Dual64, NB>::from_fn(|k, _| {
            let x = Dual64::from_re(b[k]);
            if k == i { x.derivative() } else { x }
        });
        side * conn.singularity_measure(&bd).eps
    });
    out.push(Slack {
        constraint: "clearance from the singular set".into(),
        slack: v,
        phase: s,
        gradient: chain(&gb, s),
    });
    for i in 0..NB {
        for (sign, what) in [(1.0, "upper"), (-1.0, "lower")] {
            let q = |s: f64| bound - sign * gait.shape_at_phase(s)[i];
            let (s, v) = minimum(&q, m, h);
            let gb = SVector::<f64, NB>::from_fn(|k, _| if k == i { -sign } else { 0.0 });
            out.push(Slack {
                constraint: format!("{what} bound on joint {}", i + 1),
                slack: v,
                phase: s,
                gradient: chain(&gb, s),
            });
        }
    }
    out
}

/// The smallest value of a periodic `q` over `[0, 2π)`: `m` samples, every sampled local
/// minimum refined by golden section over its two neighbouring intervals.
pub(crate) fn minimum(q: &impl Fn(f64) -> f64, m: usize, h: f64) -> (f64, f64) {
    let vals: Vec<f64> = (0..m).map(|k| q(h * k as f64)).collect();
    let mut best = (0.0, f64::INFINITY);
    for k in 0..m {
        let (prev, here, next) = (vals[(k + m - 1) % m], vals[k], vals[(k + 1) % m]);
        if here <= prev && here <= next {
            let s0 = h * k as f64;
            let (s, v) = golden_min(q, s0 - h, s0 + h);
            let (s, v) = if v < here { (s.rem_euclid(TAU), v) } else { (s0, here) };
            if v < best.1 {
                best = (s, v);
            }
        }
    }
    if best.1.is_infinite() {
        // a constant function: every sample is a minimum of the others' value
        best = (0.0, vals.first().copied().unwrap_or(f64::INFINITY));
    }
    best
}

/// One optimiser iteration, as reported to a progress monitor.
#[derive(Debug, Clone, PartialEq)]
pub struct Progress {
    /// The barrier stage (0-based) and the number of stages.
    pub stage: (usize, usize),
    /// L-BFGS iterations so far, over all stages.
    pub iterations: u64,
    /// The iteration budget.
    pub max_iter: u64,
    /// The barrier cost at the current iterate.
    pub cost: f64,
}

/// A progress callback, called after every iteration.
pub type Monitor = Box<dyn FnMut(&Progress) + Send>;

/// An optimal gait with its certificate.
#[derive(Debug, Clone, PartialEq)]
pub struct Optimum<const NB: usize> {
    /// The gait (ω = 1).
    pub gait: FourierGait<NB>,
    /// `g(T)` by [`reconstruct()`](crate::gait::reconstruct()) at the problem's tolerance.
    pub displacement: [f64; 3],
    /// The path length in the shape metric.
    pub cost: f64,
    /// `x(T)` per unit path length.
    pub efficiency: f64,
    /// The objective's value.
    pub objective: f64,
    /// L-BFGS iterations over all stages.
    pub iterations: u64,
    /// Whether every barrier stage converged within the budget.
    pub converged: bool,
    /// Why the optimiser stopped.
    pub stop: String,
    /// The slack of every constraint at the returned gait (all positive).
    pub slacks: Vec<Slack>,
    /// Which sign of the singularity measure the gait keeps.
    pub side: f64,
}

/// The barrier stages: `μ = |J| · 10^{−k}`, `k = 1 … STAGES`.
const STAGES: usize = 7;

/// A feasible point's objective (maximised), slacks and gradients.
#[derive(Clone)]
pub(crate) struct Point {
    pub(crate) objective: f64,
    pub(crate) gradient: Vec<f64>,
    pub(crate) slacks: Vec<Slack>,
    /// `g(T)` and its gradient, for problems with a target displacement.
    pub(crate) displacement: Option<DisplacementGradient>,
}

impl Point {
    /// `g(T)`, zero for problems without a displacement.
    fn net(&self) -> [f64; 3] {
        self.displacement.as_ref().map_or([0.0; 3], |d| d.displacement)
    }
}

/// A problem the log-barrier runner maximises: a feasible point's objective and slacks, or
/// `None` outside the feasible set.
pub(crate) trait Feasible {
    /// The objective, its gradient and the slacks at `p`, `None` where infeasible.
    fn point(&self, p: &[f64]) -> Option<Point>;
    /// A typical size of the parameters (sets the gradient tolerance).
    fn parameter_scale(&self) -> f64;
}

struct Evaluator<'a, C, const NB: usize> {
    conn: &'a C,
    problem: &'a GaitProblem<NB>,
    side: f64,
    samples: usize,
}

impl<C: LocalConnection<3, NB>, const NB: usize> Feasible for Evaluator<'_, C, NB> {
    fn parameter_scale(&self) -> f64 {
        self.problem.bound
    }

    /// `None` outside the feasible set (or where the gait cannot be reconstructed).
    fn point(&self, p: &[f64]) -> Option<Point> {
        let gait = from_coefficients::<NB>(p, 1.0).ok()?;
        let slacks = slacks(self.conn, &gait, self.problem, self.side, self.samples);
        if slacks.iter().any(|s| s.slack.is_nan() || s.slack <= 0.0) {
            return None;
        }
        let opts = self.problem.ode_options();
        let d = displacement_gradient(self.conn, &gait, gradient_samples(self.problem.order), &opts).ok()?;
        let (objective, gradient) = match self.problem.objective {
            Objective::X => (d.displacement[0], d.gradient[0].clone()),
            Objective::Y => (d.displacement[1], d.gradient[1].clone()),
            Objective::Theta => (d.displacement[2], d.gradient[2].clone()),
            Objective::Efficiency => {
                let (len, dl) =
                    path_length_in(&gait, &self.problem.metric, gradient_samples(self.problem.order)).ok()?;
                let x = d.displacement[0];
                let g = d.gradient[0]
                    .iter()
                    .zip(&dl)
                    .map(|(dx, dl)| (dx * len - x * dl) / (len * len))
                    .collect();
                (x / len, g)
            }
            // the least cost: maximise −L (the target enters through the penalty)
            Objective::Target => {
                let (len, dl) =
                    path_length_in(&gait, &self.problem.metric, gradient_samples(self.problem.order)).ok()?;
                (-len, dl.iter().map(|v| -v).collect())
            }
        };
        objective.is_finite().then_some(Point {
            objective,
            gradient,
            slacks,
            displacement: Some(d),
        })
    }
}

/// The augmented-Lagrangian terms `λ·c + ρ/2 |c|²` of the equality `c = g(T) − target = 0`.
#[derive(Debug, Clone, Copy)]
struct Penalty {
    target: [f64; 3],
    lambda: [f64; 3],
    rho: f64,
}

impl Penalty {
    /// `c = g(T) − target`.
    fn residual(&self, d: &[f64; 3]) -> [f64; 3] {
        std::array::from_fn(|k| d[k] - self.target[k])
    }
}

/// The barrier function of one stage (with the target's penalty, if any), caching its last
/// point.
struct Barrier<'a, E> {
    eval: &'a E,
    mu: f64,
    penalty: Option<Penalty>,
    cache: RefCell<Option<(Vec<f64>, Option<Point>)>>,
    /// The last iterate whose gradient was taken (the base of the current line search).
    anchor: RefCell<Option<Vec<f64>>>,
    /// Cost evaluations since the last gradient: the steps of the current line search.
    steps: Cell<u32>,
}

/// The most steps of one backtracking line search: its step has then shrunk by `2⁻⁶⁰`, far
/// below any change the reconstruction resolves. The line search of `argmin` has no limit of
/// its own, and a search direction that is not finite would otherwise halve its step for ever.
const MAX_STEPS: u32 = 60;

/// The message of a line search stopped at the resolution of the cost (see [`STEP_RESOLUTION`]).
const STALLED: &str = "the line search reached the resolution of the cost";

/// Line-search trial points closer than this to their base (relative to the parameter scale,
/// in every component) are not evaluated: the step has reached the accuracy of the cost and
/// its gradient, and halving further would only repeat the base point (and, with a direction
/// of zero curvature information, never end). The stage ends there as converged.
const STEP_RESOLUTION: f64 = 1e-12;

impl<'a, E: Feasible> Barrier<'a, E> {
    fn new(eval: &'a E, mu: f64, penalty: Option<Penalty>) -> Self {
        Self {
            eval,
            mu,
            penalty,
            cache: RefCell::new(None),
            anchor: RefCell::new(None),
            steps: Cell::new(0),
        }
    }

    /// Whether `p` is a trial point that the line search should not evaluate: not finite, or
    /// within the step resolution of the line search's base.
    fn stalled(&self, p: &[f64]) -> bool {
        if p.iter().any(|v| !v.is_finite()) {
            return true;
        }
        let tiny = STEP_RESOLUTION * self.eval.parameter_scale();
        self.anchor.borrow().as_ref().is_some_and(|a| {
            a.as_slice() != p && a.len() == p.len() && a.iter().zip(p).all(|(x, y)| (x - y).abs() <= tiny)
        })
    }
}

impl<E: Feasible> Barrier<'_, E> {
    fn point(&self, p: &[f64]) -> Option<Point> {
        if let Some((q, pt)) = self.cache.borrow().as_ref()
            && q.as_slice() == p
        {
            return pt.clone();
        }
        let pt = self.eval.point(p);
        *self.cache.borrow_mut() = Some((p.to_vec(), pt.clone()));
        pt
    }
}

impl<E: Feasible> CostFunction for Barrier<'_, E> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        let steps = self.steps.get() + 1;
        self.steps.set(steps);
        if steps > MAX_STEPS {
            return Err(argmin::core::Error::msg(format!(
                "no decrease along the search direction in {MAX_STEPS} halvings of the step"
            )));
        }
        if self.stalled(p) {
            return Err(argmin::core::Error::msg(STALLED));
        }
        Ok(match self.point(p) {
            Some(pt) => {
                let extra = self.penalty.zip(pt.displacement.as_ref()).map_or(0.0, |(pen, d)| {
                    let c = pen.residual(&d.displacement);
                    (0..3).map(|k| pen.lambda[k] * c[k] + 0.5 * pen.rho * c[k] * c[k]).sum()
                });
                -pt.objective + extra - self.mu * pt.slacks.iter().map(|s| s.slack.ln()).sum::<f64>()
            }
            None => f64::INFINITY,
        })
    }
}

impl<E: Feasible> Gradient for Barrier<'_, E> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, p: &Vec<f64>) -> Result<Vec<f64>, argmin::core::Error> {
        *self.anchor.borrow_mut() = Some(p.clone());
        self.steps.set(0);
        let pt = self
            .point(p)
            .ok_or_else(|| argmin::core::Error::msg("gradient requested outside the feasible set"))?;
        let mut g: Vec<f64> = pt.gradient.iter().map(|v| -v).collect();
        if let Some((pen, d)) = self.penalty.zip(pt.displacement.as_ref()) {
            let c = pen.residual(&d.displacement);
            for (k, dk) in d.gradient.iter().enumerate() {
                let w = pen.lambda[k] + pen.rho * c[k];
                for (gi, di) in g.iter_mut().zip(dk) {
                    *gi += w * di;
                }
            }
        }
        for s in &pt.slacks {
            for (gi, si) in g.iter_mut().zip(&s.gradient) {
                *gi -= self.mu * si / s.slack;
            }
        }
        Ok(g)
    }
}

type Iter = IterState<Vec<f64>, Vec<f64>, (), (), (), f64>;

/// Forwards argmin's iterations to a [`Monitor`].
struct Relay {
    monitor: Arc<Mutex<Option<Monitor>>>,
    stage: (usize, usize),
    before: u64,
    max_iter: u64,
}

impl Observe<Iter> for Relay {
    fn observe_iter(&mut self, state: &Iter, _kv: &KV) -> Result<(), argmin::core::Error> {
        if let Ok(mut m) = self.monitor.lock()
            && let Some(f) = m.as_mut()
        {
            f(&Progress {
                stage: self.stage,
                iterations: self.before + state.get_iter(),
                max_iter: self.max_iter,
                cost: state.get_cost(),
            });
        }
        Ok(())
    }
}

/// The result of one start.
pub(crate) struct Run {
    pub(crate) p: Vec<f64>,
    pub(crate) objective: f64,
    pub(crate) iterations: u64,
    pub(crate) converged: bool,
    pub(crate) stop: String,
    /// The largest component of `g(T) − target` (zero without a target).
    pub(crate) residual: f64,
    /// `g(T)` at `p` (zero for problems without a displacement).
    pub(crate) displacement: [f64; 3],
}

/// One L-BFGS minimisation of a barrier (and penalty) function from `p`, within `left`
/// iterations: the best iterate, its point, the iterations used and why it stopped.
struct Minimised {
    p: Vec<f64>,
    point: Point,
    iterations: u64,
    reason: Option<TerminationReason>,
}

fn minimise<E: Feasible>(
    barrier: Barrier<'_, E>,
    p: &[f64],
    (tol_grad, tol_cost): (f64, f64),
    left: u64,
    relay: Relay,
) -> Result<Minimised, OptimizeError> {
    let eval = barrier.eval;
    let ls = BacktrackingLineSearch::new(ArmijoCondition::new(1e-4).map_err(solver)?)
        .rho(0.5)
        .map_err(solver)?;
    let lbfgs = LBFGS::new(ls, 10)
        .with_tolerance_grad(tol_grad)
        .map_err(solver)?
        .with_tolerance_cost(tol_cost)
        .map_err(solver)?;
    let res = Executor::new(barrier, lbfgs)
        .configure(|s| s.param(p.to_vec()).max_iters(left))
        .add_observer(relay, ObserverMode::Always)
        .run()
        .map_err(solver)?;
    let state = res.state();
    let best = state
        .get_best_param()
        .or(state.get_param())
        .cloned()
        .unwrap_or_else(|| p.to_vec());
    let point = eval.point(&best).ok_or(OptimizeError::Solver(
        "the optimiser returned an infeasible iterate".into(),
    ))?;
    Ok(Minimised {
        p: best,
        point,
        iterations: state.get_iter(),
        // a line search at the resolution of the cost: converged as far as it can be resolved
        reason: state.get_termination_reason().cloned().map(|r| match r {
            TerminationReason::SolverExit(msg) if msg.contains(STALLED) => TerminationReason::SolverConverged,
            other => other,
        }),
    })
}

/// The message of a run stopped by the iteration budget.
fn budget_stop(iterations: u64, stage: usize) -> String {
    format!(
        "stopped after {iterations} iterations (the --max-iter budget) in barrier stage {stage} of {STAGES}, before convergence"
    )
}

/// Maximises a problem's objective from one feasible start: log-barrier stages with
/// `μ = |J| · 10^{−k}`, L-BFGS with a backtracking Armijo line search in each.
pub(crate) fn run_from<E: Feasible>(
    eval: &E,
    start: Vec<f64>,
    budget: u64,
    monitor: &Arc<Mutex<Option<Monitor>>>,
) -> Result<Run, OptimizeError> {
    let mut p = start;
    let mut pt = eval
        .point(&p)
        .ok_or(OptimizeError::Solver("the start is not feasible".into()))?;
    let mut iterations = 0;
    let mut converged = true;
    let mut stop = "converged".to_string();
    let scale_p = eval.parameter_scale();
    for stage in 0..STAGES {
        let scale = pt.objective.abs().max(f64::MIN_POSITIVE);
        let mu = scale * 10f64.powi(-(stage as i32 + 1));
        let barrier = Barrier::new(eval, mu, None);
        let relay = Relay {
            monitor: Arc::clone(monitor),
            stage: (stage, STAGES),
            before: iterations,
            max_iter: iterations + budget,
        };
        let left = budget.saturating_sub(iterations);
        if left == 0 {
            converged = false;
            stop = budget_stop(iterations, stage);
            break;
        }
        let before = pt.objective;
        let m = minimise(barrier, &p, (1e-2 * mu / scale_p, 1e-15 * scale), left, relay)?;
        iterations += m.iterations;
        p = m.p;
        pt = m.point;
        match m.reason {
            Some(TerminationReason::SolverConverged) | None => {}
            // the line search stalled (no representable decrease along the L-BFGS direction):
            // the next stage restarts L-BFGS from here; in the last stage, an objective that
            // the whole stage moved by less than 1e-8 of its size has converged to the noise
            // floor of the reconstruction
            Some(TerminationReason::SolverExit(why)) if why.starts_with("Line search") => {
                if stage + 1 == STAGES && (pt.objective - before).abs() > 1e-8 * scale {
                    converged = false;
                    stop = format!("barrier stage {STAGES} of {STAGES} stalled with the objective still moving: {why}");
                }
            }
            Some(TerminationReason::MaxItersReached) => {
                converged = false;
                stop = budget_stop(iterations, stage + 1);
                break;
            }
            Some(other) => {
                converged = false;
                stop = format!(
                    "barrier stage {} of {STAGES} stopped without convergence: {other}",
                    stage + 1
                );
                break;
            }
        }
    }
    Ok(Run {
        p,
        objective: pt.objective,
        iterations,
        converged,
        stop,
        residual: 0.0,
        displacement: pt.net(),
    })
}

/// The most augmented-Lagrangian rounds of a target problem.
const ROUNDS: usize = 40;

/// The least-cost gait reaching the problem's target from one feasible start: augmented
/// Lagrangian rounds on the equality `g(T) = target` (multipliers updated after each round,
/// the penalty raised tenfold when the residual falls by less than four), each an L-BFGS
/// minimisation of `L + λ·c + ρ/2 |c|² − μ Σ ln(slack)` with `μ` falling by ten per round
/// down to the last barrier stage's. Ends when the residual is within the tolerance at the
/// final `μ`, or when the penalty has grown by 10¹⁰ without reaching the target.
fn run_target<C: LocalConnection<3, NB>, const NB: usize>(
    eval: &Evaluator<'_, C, NB>,
    start: Vec<f64>,
    target: [f64; 3],
    budget: u64,
    monitor: &Arc<Mutex<Option<Monitor>>>,
) -> Result<Run, OptimizeError> {
    let mut p = start;
    let mut pt = eval
        .point(&p)
        .ok_or(OptimizeError::Solver("the start is not feasible".into()))?;
    let tol = eval.problem.target_tol;
    let len0 = (-pt.objective).max(f64::MIN_POSITIVE);
    let size = target.iter().map(|v| v * v).sum::<f64>();
    let mut pen = Penalty {
        target,
        lambda: [0.0; 3],
        rho: 10.0 * len0 / size,
    };
    let rho_max = pen.rho * 1e10;
    let (mut iterations, mut converged) = (0, false);
    let mut stop = format!("the penalty grew by 1e10 without reaching the target within {ROUNDS} rounds");
    let largest = |c: &[f64; 3]| c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut residual = largest(&pen.residual(&pt.net()));
    let mut previous = f64::INFINITY;
    for round in 0..ROUNDS {
        let stage = round.min(STAGES - 1);
        let mu = len0 * 10f64.powi(-(stage as i32 + 1));
        let left = budget.saturating_sub(iterations);
        if left == 0 {
            stop = budget_stop(iterations, stage + 1);
            break;
        }
        let barrier = Barrier::new(eval, mu, Some(pen));
        let relay = Relay {
            monitor: Arc::clone(monitor),
            stage: (stage, STAGES),
            before: iterations,
            max_iter: iterations + budget,
        };
        let m = minimise(barrier, &p, (1e-2 * mu / eval.problem.bound, 1e-15 * len0), left, relay)?;
        iterations += m.iterations;
        p = m.p;
        pt = m.point;
        let c = pen.residual(&pt.net());
        residual = largest(&c);
        let settled = matches!(m.reason, Some(TerminationReason::SolverConverged) | None);
        if matches!(m.reason, Some(TerminationReason::MaxItersReached)) {
            stop = budget_stop(iterations, stage + 1);
            break;
        }
        if residual <= tol && stage + 1 == STAGES {
            converged = settled;
            stop = if settled {
                "converged".into()
            } else {
                format!(
                    "the target is reached, but the last round stopped without convergence: {:?}",
                    m.reason
                )
            };
            break;
        }
        for (l, ck) in pen.lambda.iter_mut().zip(c) {
            *l += pen.rho * ck;
        }
        if residual > 0.25 * previous {
            pen.rho *= 10.0;
        }
        previous = residual;
        if pen.rho > rho_max {
            break;
        }
    }
    Ok(Run {
        p,
        objective: pt.objective,
        iterations,
        converged,
        stop,
        residual,
        displacement: pt.net(),
    })
}

fn solver(e: argmin::core::Error) -> OptimizeError {
    OptimizeError::Solver(e.to_string())
}

/// Small feasible circles through the grid of centres `{−B/2, 0, B/2}^NB`, the better
/// orientation of each, best objective first, with the side of the singular set they keep.
fn starts<C: LocalConnection<3, NB>, const NB: usize>(
    conn: &C,
    problem: &GaitProblem<NB>,
) -> Vec<(f64, f64, Vec<f64>)> {
    let b = problem.bound;
    let mut out = Vec::new();
    let n = 3usize.pow(NB as u32);
    for idx in 0..n {
        let centre: [f64; NB] = std::array::from_fn(|i| (((idx / 3usize.pow(i as u32)) % 3) as f64 - 1.0) * 0.5 * b);
        let sigma = conn.singularity_measure(&SVector::<f64, NB>::from(centre));
        if sigma.abs() <= problem.clearance {
            continue;
        }
        let side = sigma.signum();
        let mut best: Option<(f64, Vec<f64>)> = None;
        for dir in [1.0, -1.0] {
            let mut r = 0.25 * b;
            for _ in 0..12 {
                let amp = [r; NB];
                let phases: [f64; NB] = std::array::from_fn(|i| dir * std::f64::consts::PI * i as f64 / NB as f64);
                let Ok(mut g) = FourierGait::harmonic(centre, amp, phases, 1.0) else {
                    break;
                };
                if problem.order > 1 {
                    let mut p = coefficients(&g);
                    p.resize(NB * (2 * problem.order + 1), 0.0);
                    let Ok(h) = from_coefficients(&p, 1.0) else { break };
                    g = h;
                }
                let eval = Evaluator {
                    conn,
                    problem,
                    side,
                    samples: scan(problem.order),
                };
                let p = coefficients(&g);
                if let Some(pt) = eval.point(&p) {
                    let score = start_score(problem, &pt);
                    if best.as_ref().is_none_or(|(j, _)| score > *j) {
                        best = Some((score, p));
                    }
                    break;
                }
                r *= 0.5;
            }
        }
        if let Some((j, p)) = best {
            out.push((j, side, p));
        }
    }
    out.sort_by(|a, b| b.0.total_cmp(&a.0));
    out
}

/// How good a start is: its objective, or for a target the negative squared distance of its
/// displacement from the target.
fn start_score<const NB: usize>(problem: &GaitProblem<NB>, pt: &Point) -> f64 {
    match problem.target {
        Some(t) if problem.objective == Objective::Target => -(0..3).map(|k| (pt.net()[k] - t[k]).powi(2)).sum::<f64>(),
        _ => pt.objective,
    }
}

/// Starts run when the feasible set lies on one side of the singular set (or there is none).
const ONE_SIDED_STARTS: usize = 4;

/// Constraint samples per cycle.
fn scan(order: usize) -> usize {
    64 * order.max(1)
}

/// The optimal gait: from the best small feasible circle on each side of the singular set
/// (centres on the grid `{−B/2, 0, B/2}^NB`; the best four when every start lies on one side,
/// as for a connection without singular set), a log-barrier L-BFGS run; the better optimum is
/// checked on a scan twice as fine and reconstructed once more at the problem's tolerance.
/// For a target ([`GaitProblem::reach`]) each run is an augmented-Lagrangian sequence from the
/// start nearest the target, and the cheaper gait that reaches it wins; the final
/// reconstruction must reach it too.
///
/// # Errors
/// [`OptimizeError::NoFeasibleStart`] when no start keeps the clearance;
/// [`OptimizeError::Unreachable`] when no run reaches the target within its tolerance;
/// [`OptimizeError::ConstraintViolated`] if the returned gait fails the final check;
/// [`OptimizeError::Reconstruction`] and [`OptimizeError::Solver`] for failures on the way.
pub fn optimize<C, const NB: usize>(
    conn: &C,
    problem: &GaitProblem<NB>,
    monitor: Option<Monitor>,
) -> Result<Optimum<NB>, OptimizeError>
where
    C: LocalConnection<3, NB>,
{
    let candidates = starts(conn, problem);
    let monitor = Arc::new(Mutex::new(monitor));
    let target = problem.target.filter(|_| problem.objective == Objective::Target);
    let tol = problem.target_tol;
    // a run that reaches the target beats one that does not; then the better objective
    let better = |a: &Run, b: &Run| match target {
        Some(_) => match (a.residual <= tol, b.residual <= tol) {
            (true, true) => a.objective > b.objective,
            (false, false) => a.residual < b.residual,
            (reached, _) => reached,
        },
        None => a.objective > b.objective,
    };
    let mut best: Option<(Run, f64)> = None;
    let mut used = 0;
    // one run per side of the singular set; a connection without one (a swimmer) has a single
    // connected feasible box, often with several local optima: its best few starts all run
    let one_sided = !(candidates.iter().any(|c| c.1 > 0.0) && candidates.iter().any(|c| c.1 < 0.0));
    let per_side = if one_sided { ONE_SIDED_STARTS } else { 1 };
    for side in [1.0, -1.0] {
        for (_, _, p) in candidates.iter().filter(|c| c.1 == side).take(per_side) {
            let eval = Evaluator {
                conn,
                problem,
                side,
                samples: scan(problem.order),
            };
            let left = problem.max_iter.saturating_sub(used);
            if left == 0 && best.is_some() {
                break;
            }
            let run = match target {
                Some(t) => run_target(&eval, p.clone(), t, left, &monitor)?,
                None => run_from(&eval, p.clone(), left, &monitor)?,
            };
            used += run.iterations;
            if best.as_ref().is_none_or(|(b, _)| better(&run, b)) {
                best = Some((run, side));
            }
        }
    }
    let Some((run, side)) = best else {
        return Err(OptimizeError::NoFeasibleStart {
            clearance: problem.clearance,
        });
    };
    let unreachable = |closest: [f64; 3], residual: f64| OptimizeError::Unreachable {
        target: target.unwrap_or_default(),
        closest,
        residual,
    };
    if target.is_some() && run.residual > tol {
        return Err(unreachable(run.displacement, run.residual));
    }
    let gait = from_coefficients::<NB>(&run.p, 1.0)?;
    let slacks = certify(conn, &gait, problem, side)?;
    let out = reconstruct(conn, &gait, &problem.ode_options())?;
    let displacement: [f64; 3] = out.displacement.into();
    if let Some(t) = target {
        // the certificate of a target: the final reconstruction reaches it too
        let residual = (0..3).map(|k| (displacement[k] - t[k]).abs()).fold(0.0, f64::max);
        if residual > tol {
            return Err(unreachable(displacement, residual));
        }
    }
    let (cost, _) = path_length_in(&gait, &problem.metric, gradient_samples(problem.order))?;
    let efficiency = displacement[0] / cost;
    let objective = match problem.objective {
        Objective::X => displacement[0],
        Objective::Y => displacement[1],
        Objective::Theta => displacement[2],
        Objective::Efficiency => efficiency,
        Objective::Target => cost,
    };
    Ok(Optimum {
        gait,
        displacement,
        cost,
        efficiency,
        objective,
        iterations: used,
        converged: run.converged,
        stop: run.stop,
        slacks,
        side,
    })
}

/// Checks every constraint of `problem` along `gait` on a scan twice as fine as the
/// optimiser's, keeping `side · σ > ε`.
///
/// # Errors
/// [`OptimizeError::ConstraintViolated`] naming the first violated constraint.
pub fn certify<C, const NB: usize>(
    conn: &C,
    gait: &FourierGait<NB>,
    problem: &GaitProblem<NB>,
    side: f64,
) -> Result<Vec<Slack>, OptimizeError>
where
    C: LocalConnection<3, NB>,
{
    let s = slacks(conn, gait, problem, side, 2 * scan(gait.order()));
    if let Some(v) = s.iter().find(|v| v.slack.is_nan() || v.slack <= 0.0) {
        return Err(OptimizeError::ConstraintViolated {
            constraint: v.constraint.clone(),
            phase: v.phase,
            slack: v.slack,
        });
    }
    Ok(s)
}
