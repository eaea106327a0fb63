//! Platform-actuated gait design: the least-effort platform input that drives a passive robot
//! around a closed joint loop of a given signed area, or that moves it by a given net
//! displacement per cycle.
//!
//! **Model.** A passive robot on a translating platform, from rest (platform momentum `p = 0`),
//! obeys `w = (u̇_p, v̇_p) = −A_ext(b) ḃ` in its body frame; the platform's inertial velocity is
//! `ẋ_p = Rot(θ) w + v₀`. The constant `v₀ = p/M` is the gauge of the paper (the platform's
//! momentum): adding it to the platform moves the robot's inertial frame uniformly and changes
//! nothing in the joints. So a wanted joint loop `b(t)` fixes the platform input up to `v₀`,
//! and [`crate::analysis::drive`] with the body-frame input `w(t)` reproduces the loop
//! (`ḃ = −A_ext⁻¹ w`) wherever `A_ext` is invertible.
//!
//! **Efforts.** With `b(t) = b̂(ωt)`, `ω = 2π/T`, `W(s) = −A_ext(b̂) b̂'(s)` and
//! `Θ'(s) = −A_int,θ(b̂) b̂'(s)` (phase derivatives):
//! * acceleration: `E_a = ∫₀ᵀ |ẍ_p|² dt = ω³ ∫₀^{2π} |W' + Θ' J W|² ds`, since
//!   `ẍ_p = Rot(θ)(ẇ + θ̇ J w)`; independent of `v₀`;
//! * velocity: `E_v = min_{v₀} ∫₀ᵀ |ẋ_p|² dt = ω ∫|W|² ds − (ω/2π) |∫ Rot(Θ) W ds|²`, the gauge
//!   chosen so that the platform has no net drift over a cycle.
//!
//! Both are evaluated on `M` equally spaced phases: `W'` by spectral differentiation
//! (`½ (−1)^j cot(jh/2)`), `Θ` by spectral integration of `Θ'`, `∫|·|²` of periodic integrands
//! by the trapezoidal rule (spectrally accurate) and the non-periodic `∫ Rot(Θ) W` by
//! Simpson's rule. The gradient with respect to the loop's Fourier coefficients is the exact
//! derivative of that discrete effort (adjoint of the linear steps, exact connection Jacobians;
//! tested against finite differences), and the returned optimum is evaluated once more on
//! `2M` phases.
//!
//! **Problem.** Over Fourier loops `b̂` of order `N ≤ 5` at a fixed period `T` (the Fourier
//! series covers the loop's shape and its timing), minimise `E` subject to
//! * the target as an equality: the signed area `½∮(α1 dα2 − α2 dα1) = π Σ k (a1k s2k − s1k a2k)`,
//!   or one component of the net displacement `g(T)` (exact reconstruction), held exactly by
//!   scaling the loop about its mean (`p = (m, λ o)`, `λ` in closed form for the area, by
//!   Newton's method for a displacement; gradients by the implicit function theorem);
//! * hard constraints: the normalised singularity measures of `A_int` and of `A_ext` (its
//!   normalised determinant, zero on `α1 = −α2` and at the pole `α1 = α2` for equal links)
//!   keep their sign with `side · σ ≥ ε` along the whole loop, and `|b_i| ≤ B`.
//!
//! The optimiser is the log-barrier L-BFGS of [`crate::gait::optimize`], whose iterates never
//! leave the feasible set; the returned loop is checked again on a scan twice as fine. The
//! naive input it is compared with is the least-effort circle meeting the target among the
//! feasible centres tried (the start).
//!
//! **Sensitivity.** Least effort pushes a loop onto the clearance of `A_ext`'s singular set,
//! where `A_ext` nearly annihilates the joint velocity: little platform motion, but the passive
//! joints respond to input errors there with a gain `1/σ`. Every design reports the drive gain
//! ([`drive_gain`]), the largest amplification of a shape error over one cycle of the
//! open-loop drive: below about 10⁶ the input driven forward reproduces the loop to the
//! integrator's accuracy; loops that run along the clearance can reach 10¹⁸, and then only a
//! larger clearance gives an input that can be run open loop.
//!
//! The beanie's design (the platform amplitude and frequency) is [`beanie`].

// Indexing cannot panic here: node arrays of length M (indices reduced mod M), coefficient
// vectors of length 2 (2N + 1) in the layout of `optimize::coefficients`.
#![allow(clippy::indexing_slicing)]

use crate::analysis::drive::PlatformInput;
use crate::connection::{ConnectionError, LocalConnection};
use crate::gait::optimize::{
    self, Feasible, GaitProblem, Monitor, Objective, OptimizeError, Point, Slack, basis, coefficients,
    displacement_gradient, from_coefficients,
};
use crate::gait::{FourierGait, Gait, GaitError, InvalidGait, reconstruct};
use crate::ode::OdeOptions;
use crate::system::RigidBodies;
use crate::system::platform::OnPlatform;
use nalgebra::{SMatrix, SVector};
use num_dual::Dual64;
use std::cell::RefCell;
use std::f64::consts::{PI, TAU};
use std::sync::{Arc, Mutex};

pub mod beanie;

/// Which platform effort is minimised.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Effort {
    /// `∫|ẍ_p|² dt` (inertial platform acceleration).
    Acceleration,
    /// `min_{v₀} ∫|ẋ_p|² dt` (inertial platform velocity, gauge without net drift).
    Velocity,
}

/// What the loop must achieve, exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Target {
    /// The signed area `½∮(α1 dα2 − α2 dα1)` (positive: counter-clockwise).
    Area(f64),
    /// One component (0: x, 1: y, 2: θ) of the net displacement `g(T)` per cycle, in the
    /// initial body frame.
    Displacement {
        /// 0, 1 or 2.
        component: usize,
        /// The value.
        value: f64,
    },
}

impl Target {
    fn value(&self) -> f64 {
        match *self {
            Self::Area(a) => a,
            Self::Displacement { value, .. } => value,
        }
    }
}

/// Why a design cannot be posed or certified.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// A setting is out of range.
    #[error("invalid {name} {value}: {reason}")]
    InvalidParameter {
        /// The setting.
        name: &'static str,
        /// Its value, as given.
        value: String,
        /// Why it is rejected.
        reason: String,
    },
    /// No circle meeting the target keeps the constraints.
    #[error(
        "the target {target} is unreachable from any starting circle: no circle meeting it about the centres tried stays within |b_i| ≤ {bound} and clearance {clearance} of the singular sets of A_int and A_ext"
    )]
    NoFeasibleStart {
        /// The target value.
        target: f64,
        /// The joint bound.
        bound: f64,
        /// The clearance.
        clearance: f64,
    },
    /// The returned loop violates a constraint.
    #[error("the loop violates the {constraint} at phase {phase:.6}: slack {slack:e}")]
    ConstraintViolated {
        /// Which constraint.
        constraint: String,
        /// Where.
        phase: f64,
        /// The (non-positive) slack.
        slack: f64,
    },
    /// The returned loop's independent reconstruction misses the target.
    #[error(
        "the designed loop misses its target: an adaptive reconstruction gives {achieved:e} for the target {target:e} (relative tolerance {TARGET_TOLERANCE:e})"
    )]
    TargetMissed {
        /// The target value.
        target: f64,
        /// What the loop achieves.
        achieved: f64,
    },
    /// A beanie parameter is out of range.
    #[error(transparent)]
    Parameter(#[from] crate::param::InvalidParameter),
    /// A beanie simulation failed.
    #[error(transparent)]
    Beanie(#[from] crate::system::beanie::SimulationError),
    /// A platform motion did no work (so its efficiency is undefined).
    #[error("the platform motion A = {amplitude}, ω = {omega} does no measurable work ({work:e})")]
    NoWork {
        /// Amplitude.
        amplitude: f64,
        /// Frequency.
        omega: f64,
        /// The work found.
        work: f64,
    },
    /// The optimiser's shared machinery failed.
    #[error(transparent)]
    Optimize(#[from] OptimizeError),
    /// A loop cannot be built.
    #[error(transparent)]
    Gait(#[from] InvalidGait),
    /// A loop cannot be reconstructed.
    #[error(transparent)]
    Reconstruction(#[from] GaitError),
    /// A connection failed on the loop.
    #[error(transparent)]
    Connection(#[from] ConnectionError),
}

fn invalid(name: &'static str, value: impl std::fmt::Debug, reason: impl Into<String>) -> DesignError {
    DesignError::InvalidParameter {
        name,
        value: format!("{value:?}"),
        reason: reason.into(),
    }
}

/// A least-effort loop design problem.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopProblem {
    effort: Effort,
    target: Target,
    period: f64,
    constraints: GaitProblem<2>,
    center: Option<[f64; 2]>,
    samples: usize,
}

/// The most phases per cycle.
pub const MAX_SAMPLES: usize = 4096;

/// The most Newton steps holding a displacement target.
const NEWTON_STEPS: usize = 40;

/// Start centres per axis.
const START_GRID: usize = 7;

/// The relative accuracy to which a designed loop meets a displacement target (the area is met
/// to round-off): `|achieved − target| ≤ TARGET_TOLERANCE · |target|`.
pub const TARGET_TOLERANCE: f64 = 1e-9;

impl LoopProblem {
    /// A problem: `effort` to minimise, `target` to meet, period `T`, Fourier order `N`
    /// (1–5), joint bound `B` and clearance `ε` from both singular sets; 128 phases, at most
    /// 3000 iterations.
    ///
    /// ```
    /// use locomech::analysis::design::{Effort, LoopProblem, Target};
    /// assert!(LoopProblem::new(Effort::Acceleration, Target::Area(0.5), 6.0, 2, 1.5, 0.05).is_ok());
    /// assert!(LoopProblem::new(Effort::Acceleration, Target::Area(0.0), 6.0, 2, 1.5, 0.05).is_err());
    /// assert!(LoopProblem::new(Effort::Velocity, Target::Area(0.5), -1.0, 2, 1.5, 0.05).is_err());
    /// ```
    ///
    /// # Errors
    /// [`DesignError::InvalidParameter`] for a zero or non-finite target, a displacement
    /// component other than 0–2, a period that is not positive and finite, and the order,
    /// bound and clearance rules of [`GaitProblem::new`].
    pub fn new(
        effort: Effort,
        target: Target,
        period: f64,
        order: usize,
        bound: f64,
        clearance: f64,
    ) -> Result<Self, DesignError> {
        let v = target.value();
        if !(v.is_finite() && v != 0.0) {
            return Err(invalid("target", v, "the target must be finite and nonzero"));
        }
        if let Target::Displacement { component, .. } = target
            && component > 2
        {
            return Err(invalid(
                "component",
                component,
                "the displacement component is x, y or θ (0, 1, 2)",
            ));
        }
        if !(period > 0.0 && period.is_finite() && (TAU / period).is_finite()) {
            return Err(invalid("period", period, "the period must be positive and finite"));
        }
        let constraints = GaitProblem::new(Objective::X, order, bound, clearance)?;
        Ok(Self {
            effort,
            target,
            period,
            constraints,
            center: None,
            samples: 128,
        })
    }

    /// The same problem started from a circle about `center` only.
    ///
    /// # Errors
    /// [`DesignError::InvalidParameter`] for a non-finite centre or one outside the bounds.
    pub fn with_center(mut self, center: [f64; 2]) -> Result<Self, DesignError> {
        let b = self.constraints.bound();
        if center.iter().any(|c| !c.is_finite() || c.abs() >= b) {
            return Err(invalid(
                "center",
                center,
                format!("the centre must be finite and inside |b_i| < {b}"),
            ));
        }
        self.center = Some(center);
        Ok(self)
    }

    /// The same problem with another iteration budget.
    ///
    /// # Errors
    /// [`DesignError::InvalidParameter`] for zero.
    pub fn with_max_iter(mut self, max_iter: u64) -> Result<Self, DesignError> {
        self.constraints = self.constraints.with_max_iter(max_iter)?;
        Ok(self)
    }

    /// The same problem on another number of phases per cycle (even, 32 to [`MAX_SAMPLES`]).
    ///
    /// # Errors
    /// [`DesignError::InvalidParameter`] outside that range or for an odd number.
    pub fn with_samples(mut self, samples: usize) -> Result<Self, DesignError> {
        if !(32..=MAX_SAMPLES).contains(&samples) || !samples.is_multiple_of(2) {
            return Err(invalid(
                "samples",
                samples,
                format!("the phases per cycle must be even, from 32 to {MAX_SAMPLES}"),
            ));
        }
        self.samples = samples;
        Ok(self)
    }

    /// The effort minimised.
    pub fn effort(&self) -> Effort {
        self.effort
    }

    /// The target.
    pub fn target(&self) -> Target {
        self.target
    }

    /// The period `T`.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The Fourier order.
    pub fn order(&self) -> usize {
        self.constraints.order()
    }

    /// The joint bound.
    pub fn bound(&self) -> f64 {
        self.constraints.bound()
    }

    /// The clearance.
    pub fn clearance(&self) -> f64 {
        self.constraints.clearance()
    }

    /// Phases per cycle.
    pub fn samples(&self) -> usize {
        self.samples
    }

    fn omega(&self) -> f64 {
        TAU / self.period
    }

    /// The integration of every displacement the optimiser differentiates: adaptive, at a
    /// tolerance well below [`TARGET_TOLERANCE`] (its step sequence makes `g(T)` jump by about
    /// the tolerance between nearby loops; Newton's method stops at that resolution and the
    /// line search of the barrier runner too).
    fn target_options(&self) -> OdeOptions {
        OdeOptions::with_tolerances(1e-12, 1e-15)
    }

    /// The adaptive integration that certifies a returned loop's displacement.
    fn check_options() -> OdeOptions {
        OdeOptions::with_tolerances(1e-13, 1e-16)
    }
}

/// The platform motion along a loop at one phase node.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct InputSample {
    /// Time.
    pub t: f64,
    /// Joint angles.
    pub shape: [f64; 2],
    /// Body-frame platform velocity `(u̇_p, v̇_p) = −A_ext ḃ` (the input a drive follows).
    pub body_velocity: [f64; 2],
    /// Robot heading `θ(t)` (θ(0) = 0).
    pub heading: f64,
    /// Inertial platform velocity `Rot(θ) w + v₀`.
    pub velocity: [f64; 2],
    /// Inertial platform acceleration `Rot(θ)(ẇ + θ̇ J w)`.
    pub acceleration: [f64; 2],
}

/// Both efforts of a loop, the gradient of one, and the platform motion at the nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// `∫|ẍ_p|² dt`.
    pub acceleration_effort: f64,
    /// `min_{v₀} ∫|ẋ_p|² dt`.
    pub velocity_effort: f64,
    /// The gauge velocity `v₀` (no net platform drift per cycle).
    pub gauge: [f64; 2],
    /// The gradient of the requested effort with respect to the loop's coefficients.
    pub gradient: Vec<f64>,
    /// The nodes.
    pub nodes: Vec<InputSample>,
}

/// `½ (−1)^j cot(jh/2)`: the spectral differentiation weights on `m` (even) nodes.
fn diff_weights(m: usize) -> Vec<f64> {
    let h = TAU / m as f64;
    (0..m)
        .map(|j| {
            if j == 0 {
                0.0
            } else {
                let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
                0.5 * sign / (j as f64 * h / 2.0).tan()
            }
        })
        .collect()
}

/// `(2/m) Σ_{n=1}^{m/2−1} sin(n j h)/n`: the spectral antiderivative weights of zero-mean data.
fn integral_weights(m: usize) -> Vec<f64> {
    let h = TAU / m as f64;
    (0..m)
        .map(|j| {
            (1..m / 2)
                .map(|n| (n as f64 * j as f64 * h).sin() / n as f64)
                .sum::<f64>()
                * 2.0
                / m as f64
        })
        .collect()
}

fn rot(t: f64) -> SMatrix<f64, 2, 2> {
    let (s, c) = t.sin_cos();
    SMatrix::<f64, 2, 2>::new(c, -s, s, c)
}

fn perp(v: SVector<f64, 2>) -> SVector<f64, 2> {
    SVector::<f64, 2>::new(-v[1], v[0])
}

/// Both efforts of `gait` (its frequency gives `ω`) on `samples` phases (rounded up to even,
/// at least 16), the gradient of `effort`, and the platform motion at the nodes.
///
/// # Errors
/// [`ConnectionError`] where the loop meets a singular shape of `A_int`.
pub fn evaluate<S>(
    sys: &OnPlatform<S, 3>,
    gait: &FourierGait<2>,
    effort: Effort,
    samples: usize,
) -> Result<Evaluation, ConnectionError>
where
    S: LocalConnection<3, 2> + RigidBodies<3, 2>,
{
    let m = samples.max(16).next_multiple_of(2);
    let h = TAU / m as f64;
    let w = gait.omega();
    let nblocks = 2 * gait.order() + 1;
    let mut wv = Vec::with_capacity(m);
    let mut tv = Vec::with_capacity(m);
    // ∂W/∂b_i, ∂W/∂b'_i, ∂Θ'/∂b_i, ∂Θ'/∂b'_i
    let mut local = Vec::with_capacity(m);
    let mut shapes = Vec::with_capacity(m);
    for k in 0..m {
        let s = h * k as f64;
        let (b, bd) = gait.at_phase(s);
        let je = sys.jacobian([b[0], b[1]])?;
        let ji = sys.robot().jacobian([b[0], b[1]])?;
        wv.push(-(je.value * bd));
        tv.push(-(ji.value.row(2) * bd)[0]);
        let dw_db: [SVector<f64, 2>; 2] = std::array::from_fn(|i| -(je.partials[i] * bd));
        let dw_dbd: [SVector<f64, 2>; 2] = std::array::from_fn(|i| -je.value.column(i).into_owned());
        let dt_db: [f64; 2] = std::array::from_fn(|i| -(ji.partials[i].row(2) * bd)[0]);
        let dt_dbd: [f64; 2] = std::array::from_fn(|i| -ji.value[(2, i)]);
        local.push((dw_db, dw_dbd, dt_db, dt_dbd));
        shapes.push([b[0], b[1]]);
    }
    let d = diff_weights(m);
    let sig = integral_weights(m);
    // W' = D W, Θ = L Θ'
    let dw: Vec<SVector<f64, 2>> = (0..m)
        .map(|k| (0..m).fold(SVector::<f64, 2>::zeros(), |acc, j| acc + wv[j] * d[(k + m - j) % m]))
        .collect();
    let mean_t = tv.iter().sum::<f64>() / m as f64;
    let prim: Vec<f64> = (0..m)
        .map(|k| (0..m).map(|j| tv[j] * sig[(k + m - j) % m]).sum())
        .collect();
    // Θ_k for k = 0..=m (Θ_m = 2π · mean Θ')
    let theta: Vec<f64> = (0..=m).map(|k| mean_t * h * k as f64 + prim[k % m] - prim[0]).collect();
    let acc: Vec<SVector<f64, 2>> = (0..m).map(|k| dw[k] + perp(wv[k]) * tv[k]).collect();
    let e_acc = w.powi(3) * h * acc.iter().map(|a| a.norm_squared()).sum::<f64>();
    let simpson = |k: usize| {
        h / 3.0
            * if k == 0 || k == m {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            }
    };
    let v = (0..=m).fold(SVector::<f64, 2>::zeros(), |acc, k| {
        acc + rot(theta[k]) * wv[k % m] * simpson(k)
    });
    let e_vel = w * h * wv.iter().map(|x| x.norm_squared()).sum::<f64>() - w / TAU * v.norm_squared();
    // the gauge without net drift: v₀ = −(1/T) ∫ Rot(θ) w dt = −V/T
    let gauge = -(v * (w / TAU));
    // adjoints: gw = dE/dW_k, gt = dE/dΘ'_k
    let mut gw = vec![SVector::<f64, 2>::zeros(); m];
    let mut gt = vec![0.0; m];
    match effort {
        Effort::Acceleration => {
            let ga: Vec<SVector<f64, 2>> = acc.iter().map(|a| a * (2.0 * w.powi(3) * h)).collect();
            for j in 0..m {
                let mut g = SVector::<f64, 2>::zeros();
                for k in 0..m {
                    g += ga[k] * d[(k + m - j) % m];
                }
                // (J^T g) = (g_y, −g_x)
                g += SVector::<f64, 2>::new(ga[j][1], -ga[j][0]) * tv[j];
                gw[j] = g;
                gt[j] = ga[j].dot(&perp(wv[j]));
            }
        }
        Effort::Velocity => {
            let mut g_theta = vec![0.0; m + 1];
            for k in 0..=m {
                let c = simpson(k) * w / PI;
                gw[k % m] -= rot(theta[k]).transpose() * v * c;
                g_theta[k] = -c * v.dot(&(rot(theta[k]) * perp(wv[k % m])));
            }
            for (k, x) in wv.iter().enumerate() {
                gw[k] += x * (2.0 * w * h);
            }
            for (j, g) in gt.iter_mut().enumerate() {
                *g = (0..=m)
                    .map(|k| g_theta[k] * (h * k as f64 / m as f64 + sig[(k + m - j) % m] - sig[(m - j) % m]))
                    .sum();
            }
        }
    }
    let mut gradient = vec![0.0; 2 * nblocks];
    for k in 0..m {
        let s = h * k as f64;
        let (dw_db, dw_dbd, dt_db, dt_dbd) = &local[k];
        for i in 0..2 {
            let gb = gw[k].dot(&dw_db[i]) + gt[k] * dt_db[i];
            let gbd = gw[k].dot(&dw_dbd[i]) + gt[k] * dt_dbd[i];
            for block in 0..nblocks {
                let (f, fd) = basis(block, s);
                gradient[block * 2 + i] += gb * f + gbd * fd;
            }
        }
    }
    let nodes = (0..m)
        .map(|k| {
            let r = rot(theta[k]);
            let body = wv[k] * w;
            let vel = r * body + gauge;
            let a = r * acc[k] * (w * w);
            InputSample {
                t: h * k as f64 / w,
                shape: shapes[k],
                body_velocity: [body[0], body[1]],
                heading: theta[k],
                velocity: [vel[0], vel[1]],
                acceleration: [a[0], a[1]],
            }
        })
        .collect();
    Ok(Evaluation {
        acceleration_effort: e_acc,
        velocity_effort: e_vel,
        gauge: [gauge[0], gauge[1]],
        gradient,
        nodes,
    })
}

/// The sensitivity of the open-loop drive along a loop: the drive `ḃ = −A_ext(b)⁻¹ w(t)` with
/// the loop's own input has the variational equation `dΦ/ds = K(s) Φ`, `Φ(0) = I`, with columns
/// `K_i = −A_ext⁻¹ (∂_i A_ext) b'` (in phase; independent of the period), integrated by the
/// classical Runge–Kutta method on `steps` steps per cycle. Returns `max_s ‖Φ(s)‖₂`: a shape
/// error at the start of a cycle is amplified at most this much during it.
///
/// # Errors
/// [`ConnectionError`] where the loop meets a singular shape of `A_int` or `A_ext`.
pub fn drive_gain<S>(sys: &OnPlatform<S, 3>, gait: &FourierGait<2>, steps: usize) -> Result<f64, ConnectionError>
where
    S: LocalConnection<3, 2> + RigidBodies<3, 2>,
{
    let k_at = |s: f64| -> Result<SMatrix<f64, 2, 2>, ConnectionError> {
        let (b, bd) = gait.at_phase(s);
        let je = sys.jacobian([b[0], b[1]])?;
        let inv = je.value.try_inverse().ok_or_else(|| ConnectionError::SingularShape {
            shape: vec![b[0], b[1]],
            reason: "A_ext is not invertible on the loop".into(),
        })?;
        let cols: [SVector<f64, 2>; 2] = std::array::from_fn(|i| -(inv * (je.partials[i] * bd)));
        Ok(SMatrix::<f64, 2, 2>::from_columns(&cols))
    };
    let n = steps.max(16);
    let h = TAU / n as f64;
    let mut phi = SMatrix::<f64, 2, 2>::identity();
    let mut gain = 1.0f64;
    let mut k0 = k_at(0.0)?;
    for j in 0..n {
        let s = h * j as f64;
        let km = k_at(s + 0.5 * h)?;
        let k1 = k_at(s + h)?;
        let a = k0 * phi;
        let b = km * (phi + a * (0.5 * h));
        let c = km * (phi + b * (0.5 * h));
        let d = k1 * (phi + c * h);
        phi += (a + b * 2.0 + c * 2.0 + d) * (h / 6.0);
        // ‖Φ‖₂² is the larger eigenvalue of ΦᵀΦ
        let m = phi.transpose() * phi;
        let (tr, det) = (m.trace(), m.determinant());
        gain = gain.max((0.5 * (tr + (tr * tr - 4.0 * det).max(0.0).sqrt())).sqrt());
        k0 = k1;
    }
    if !gain.is_finite() {
        return Err(ConnectionError::NotRepresentable {
            shape: gait.shape_at_phase(0.0).iter().copied().collect(),
        });
    }
    Ok(gain)
}

/// The signed area `½∮(α1 dα2 − α2 dα1) = π Σ_k k (a1k s2k − s1k a2k)` of a two-joint
/// Fourier loop and its gradient.
pub fn signed_area(gait: &FourierGait<2>) -> (f64, Vec<f64>) {
    let p = coefficients(gait);
    let mut g = vec![0.0; p.len()];
    let mut a = 0.0;
    for k in 1..=gait.order() {
        let (c, s) = ((2 * k - 1) * 2, 2 * k * 2);
        let kf = PI * k as f64;
        a += kf * (p[c] * p[s + 1] - p[s] * p[c + 1]);
        g[c] += kf * p[s + 1];
        g[s + 1] += kf * p[c];
        g[s] -= kf * p[c + 1];
        g[c + 1] -= kf * p[s];
    }
    (a, g)
}

/// A body-frame platform input as a Fourier series in time (the trigonometric interpolant of
/// the required input on the design's phases, trailing harmonics below 1e-14 of the largest
/// coefficient dropped).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct FourierInput {
    /// `(u̇_p, v̇_p)` as a Fourier series in `s = ωt` (the series' own frequency is `ω`).
    pub series: FourierGait<2>,
}

impl PlatformInput for FourierInput {
    fn input(&self, t: f64) -> [f64; 2] {
        let b = self.series.shape(t);
        [b[0], b[1]]
    }
}

impl FourierInput {
    /// The interpolant of `values` at `m` equally spaced phases (`m` even) at frequency `ω`.
    ///
    /// # Errors
    /// [`InvalidGait`] for non-finite values, a bad frequency or an input that vanishes.
    pub fn interpolate(values: &[[f64; 2]], omega: f64) -> Result<Self, InvalidGait> {
        let m = values.len();
        let h = TAU / m.max(1) as f64;
        let mut mean = [0.0; 2];
        for v in values {
            mean[0] += v[0] / m as f64;
            mean[1] += v[1] / m as f64;
        }
        let (mut cos, mut sin) = (Vec::new(), Vec::new());
        for n in 1..m / 2 {
            let (mut c, mut s) = ([0.0; 2], [0.0; 2]);
            for (k, v) in values.iter().enumerate() {
                let (sn, cs) = (n as f64 * h * k as f64).sin_cos();
                for i in 0..2 {
                    c[i] += 2.0 / m as f64 * v[i] * cs;
                    s[i] += 2.0 / m as f64 * v[i] * sn;
                }
            }
            cos.push(c);
            sin.push(s);
        }
        let peak = cos.iter().chain(&sin).flatten().fold(0.0f64, |a, v| a.max(v.abs()));
        while cos.len() > 1
            && cos
                .last()
                .into_iter()
                .chain(sin.last())
                .flatten()
                .all(|v| v.abs() < 1e-14 * peak)
        {
            cos.pop();
            sin.pop();
        }
        Ok(Self {
            series: FourierGait::new(mean, cos, sin, omega)?,
        })
    }
}

/// A designed loop and its input, with the certificate.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopDesign {
    /// The joint loop (its frequency is `2π/T`).
    pub gait: FourierGait<2>,
    /// The naive loop it improves on (the least-effort circle meeting the target).
    pub naive: FourierGait<2>,
    /// The minimised effort of the design on `2M` phases.
    pub effort: f64,
    /// The same effort of the naive loop on `2M` phases.
    pub naive_effort: f64,
    /// Both efforts and the platform motion of the design on `2M` phases.
    pub evaluation: Evaluation,
    /// The body-frame input (drive it with [`crate::analysis::drive::drive_input_each`]).
    pub input: FourierInput,
    /// The target quantity at the design (signed area, or the displacement component by
    /// reconstruction).
    pub achieved: f64,
    /// `g(T)` of the design.
    pub displacement: [f64; 3],
    /// The slack of every constraint on the fine scan (all positive).
    pub slacks: Vec<Slack>,
    /// Signs of the `A_int` and `A_ext` measures the loop keeps.
    pub sides: [f64; 2],
    /// The largest amplification `max_s ‖Φ(s)‖₂` of a shape error during one cycle of the
    /// open-loop drive ([`drive_gain`]): how sensitive the passive robot's response to this
    /// input is (it grows without bound near the singular set of `A_ext`).
    pub drive_gain: f64,
    /// L-BFGS iterations.
    pub iterations: u64,
    /// Whether every barrier stage converged.
    pub converged: bool,
    /// Why the optimiser stopped.
    pub stop: String,
}

/// The constraint slacks along a loop: `A_int` clearance and joint bounds (as
/// [`optimize::slacks`]) and the `A_ext` clearance `side · det_n(A_ext) − ε`.
fn loop_slacks<S>(
    sys: &OnPlatform<S, 3>,
    gait: &FourierGait<2>,
    problem: &LoopProblem,
    sides: [f64; 2],
    samples: usize,
) -> Vec<Slack>
where
    S: LocalConnection<3, 2> + RigidBodies<3, 2>,
{
    let mut out = optimize::slacks(sys.robot(), gait, &problem.constraints, sides[0], samples);
    if let Some(first) = out.first_mut() {
        first.constraint = "clearance from the singular set of A_int".into();
    }
    let eps = problem.clearance();
    let m = samples.max(16);
    let h = TAU / m as f64;
    let q = |s: f64| {
        let b = gait.shape_at_phase(s);
        sys.invertibility([b[0], b[1]])
            .map_or(f64::NEG_INFINITY, |v| sides[1] * v - eps)
    };
    let (s, v) = optimize::minimum(&q, m, h);
    let b = gait.shape_at_phase(s);
    let nblocks = 2 * gait.order() + 1;
    let gb: [f64; 2] = std::array::from_fn(|i| {
        let bd = SVector::<Dual64, 2>::from_fn(|k, _| {
            let x = Dual64::from_re(b[k]);
            if k == i { x.derivative() } else { x }
        });
        sys.invertibility_of(&bd).map_or(0.0, |v| sides[1] * v.eps)
    });
    let mut g = vec![0.0; 2 * nblocks];
    for block in 0..nblocks {
        let (f, _) = basis(block, s);
        for i in 0..2 {
            g[block * 2 + i] = gb[i] * f;
        }
    }
    out.insert(
        1,
        Slack {
            constraint: "clearance from the singular set of A_ext".into(),
            slack: v,
            phase: s,
            gradient: g,
        },
    );
    out
}

/// The target quantity of a loop and its gradient.
fn target_of<S>(
    sys: &OnPlatform<S, 3>,
    gait: &FourierGait<2>,
    target: Target,
    opts: &OdeOptions,
) -> Result<(f64, Vec<f64>), GaitError>
where
    S: LocalConnection<3, 2> + RigidBodies<3, 2>,
{
    match target {
        Target::Area(_) => Ok(signed_area(gait)),
        Target::Displacement { component, .. } => {
            let d = displacement_gradient(sys.robot(), gait, 256 * gait.order(), opts)?;
            Ok((d.displacement[component], d.gradient[component].clone()))
        }
    }
}

/// `p = (m, λ o)` with `λ > 0` meeting the target, and `∇c` there; `None` where no such `λ`
/// is found.
fn scaled<S>(
    sys: &OnPlatform<S, 3>,
    q: &[f64],
    problem: &LoopProblem,
    lambda0: f64,
) -> Option<(Vec<f64>, f64, Vec<f64>)>
where
    S: LocalConnection<3, 2> + RigidBodies<3, 2>,
{
    let omega = problem.omega();
    let at = |l: f64| -> Vec<f64> {
        q.iter()
            .enumerate()
            .map(|(j, v)| if j < 2 { *v } else { v * l })
            .collect()
    };
    let target = problem.target.value();
    let opts = problem.target_options();
    match problem.target {
        Target::Area(a) => {
            let g = from_coefficients::<2>(q, omega).ok()?;
            let (aq, _) = signed_area(&g);
            let ratio = a / aq;
            if !(ratio > 0.0 && ratio.is_finite()) {
                return None;
            }
            let l = ratio.sqrt();
            let p = at(l);
            let (_, grad) = signed_area(&from_coefficients::<2>(&p, omega).ok()?);
            Some((p, l, grad))
        }
        Target::Displacement { .. } => {
            let tol = TARGET_TOLERANCE * target.abs();
            let mut l = lambda0;
            let mut best: Option<(f64, Vec<f64>, f64, Vec<f64>)> = None;
            for _ in 0..NEWTON_STEPS {
                let p = at(l);
                let g = from_coefficients::<2>(&p, omega).ok()?;
                let (c, grad) = target_of(sys, &g, problem.target, &opts).ok()?;
                let f = c - target;
                // dc/dλ = ∇_o c · o
                let slope: f64 = (2..q.len()).map(|j| grad[j] * q[j]).sum();
                let step = -f / slope;
                if best.as_ref().is_none_or(|b| f.abs() < b.0) {
                    best = Some((f.abs(), p, l, grad));
                }
                // done well inside the tolerance, or at the reconstruction's resolution
                if f.abs() <= 1e-2 * tol || step.abs() <= 1e-13 * l {
                    break;
                }
                if !step.is_finite() {
                    return None;
                }
                // at most halve or double λ per step
                l = (l + step).clamp(0.5 * l, 2.0 * l);
            }
            best.filter(|b| b.0 <= tol).map(|(_, p, l, grad)| (p, l, grad))
        }
    }
}

/// The effort minimisation as a barrier problem in `q` (maximising `−E`).
struct Design<'a, S> {
    sys: &'a OnPlatform<S, 3>,
    problem: &'a LoopProblem,
    sides: [f64; 2],
    /// The last `λ` found (Newton's start for displacement targets).
    lambda: RefCell<f64>,
}

impl<S: LocalConnection<3, 2> + RigidBodies<3, 2>> Design<'_, S> {
    /// `J^T g` for `p(q) = (m, λ(q) o)` with the target held: `g_m − κ ∇_m c`,
    /// `λ (g_o − κ ∇_o c)`, `κ = (g_o · o) / (∇_o c · o)`.
    fn pull_back(g: &[f64], q: &[f64], lambda: f64, grad_c: &[f64]) -> Vec<f64> {
        let go: f64 = (2..q.len()).map(|j| g[j] * q[j]).sum();
        let co: f64 = (2..q.len()).map(|j| grad_c[j] * q[j]).sum();
        let kappa = go / co;
        (0..q.len())
            .map(|j| {
                let v = g[j] - kappa * grad_c[j];
                if j < 2 { v } else { lambda * v }
            })
            .collect()
    }
}

impl<S: LocalConnection<3, 2> + RigidBodies<3, 2>> Feasible for Design<'_, S> {
    fn parameter_scale(&self) -> f64 {
        self.problem.bound()
    }

    fn point(&self, q: &[f64]) -> Option<Point> {
        let lambda0 = *self.lambda.borrow();
        let (p, lambda, grad_c) = scaled(self.sys, q, self.problem, lambda0)?;
        let gait = from_coefficients::<2>(&p, self.problem.omega()).ok()?;
        let slacks = loop_slacks(self.sys, &gait, self.problem, self.sides, 64 * self.problem.order());
        if slacks.iter().any(|s| s.slack.is_nan() || s.slack <= 0.0) {
            return None;
        }
        let e = evaluate(self.sys, &gait, self.problem.effort, self.problem.samples).ok()?;
        let value = match self.problem.effort {
            Effort::Acceleration => e.acceleration_effort,
            Effort::Velocity => e.velocity_effort,
        };
        if !value.is_finite() {
            return None;
        }
        *self.lambda.borrow_mut() = lambda;
        let neg: Vec<f64> = e.gradient.iter().map(|v| -v).collect();
        Some(Point {
            objective: -value,
            gradient: Self::pull_back(&neg, q, lambda, &grad_c),
            slacks: slacks
                .into_iter()
                .map(|s| Slack {
                    gradient: Self::pull_back(&s.gradient, q, lambda, &grad_c),
                    ..s
                })
                .collect(),
            displacement: None,
        })
    }
}

/// The effort a problem minimises, of a loop, on `samples` phases.
fn effort_of<S>(sys: &OnPlatform<S, 3>, gait: &FourierGait<2>, effort: Effort, samples: usize) -> Option<f64>
where
    S: LocalConnection<3, 2> + RigidBodies<3, 2>,
{
    let e = evaluate(sys, gait, effort, samples).ok()?;
    Some(match effort {
        Effort::Acceleration => e.acceleration_effort,
        Effort::Velocity => e.velocity_effort,
    })
}

/// A circle about `c` meeting the target, padded to the problem's order, with the sides of the
/// singular sets it keeps; `None` if none is feasible.
fn circle_start<S>(sys: &OnPlatform<S, 3>, problem: &LoopProblem, c: [f64; 2]) -> Option<(f64, [f64; 2], Vec<f64>)>
where
    S: LocalConnection<3, 2> + RigidBodies<3, 2>,
{
    let cb = SVector::<f64, 2>::from(c);
    let sides = [
        sys.robot().singularity_measure(&cb).signum(),
        sys.invertibility(c).ok()?.signum(),
    ];
    let np = 2 * (2 * problem.order() + 1);
    let circle = |dir: f64, r: f64| -> Vec<f64> {
        let mut p = vec![0.0; np];
        p[0] = c[0];
        p[1] = c[1];
        p[2] = r;
        p[5] = dir * r;
        p
    };
    let mut best: Option<(f64, [f64; 2], Vec<f64>)> = None;
    for dir in [1.0, -1.0] {
        let q = circle(dir, 0.1 * problem.bound());
        let d = Design {
            sys,
            problem,
            sides,
            lambda: RefCell::new(1.0),
        };
        let Some((p, _, _)) = scaled(sys, &q, problem, 1.0) else {
            continue;
        };
        if d.point(&p).is_none() {
            continue;
        }
        let gait = from_coefficients::<2>(&p, problem.omega()).ok()?;
        let e = effort_of(sys, &gait, problem.effort, problem.samples)?;
        if best.as_ref().is_none_or(|b| e < b.0) {
            best = Some((e, sides, p));
        }
    }
    best
}

/// The least-effort platform input for `problem`: from the least-effort feasible circle
/// meeting the target (centres on a 7 × 7 grid over `[−3B/4, 3B/4]²` outside the clearance of both sets, or the problem's centre), a log-barrier
/// L-BFGS run; the optimum is certified on a scan twice as fine, its efforts evaluated on
/// `2M` phases, and its target recomputed (area in closed form, displacement by
/// reconstruction).
///
/// # Errors
/// [`DesignError::NoFeasibleStart`] when no circle keeps the constraints;
/// [`DesignError::ConstraintViolated`] if the returned loop fails the final check; failures
/// of the optimiser or the reconstruction.
pub fn design<S>(
    sys: &OnPlatform<S, 3>,
    problem: &LoopProblem,
    monitor: Option<Monitor>,
) -> Result<LoopDesign, DesignError>
where
    S: LocalConnection<3, 2> + RigidBodies<3, 2>,
{
    let b = problem.bound();
    let centres: Vec<[f64; 2]> = match problem.center {
        Some(c) => vec![c],
        // 7 × 7 centres in [−3B/4, 3B/4]², those inside the clearance of either set left out
        None => (0..START_GRID * START_GRID)
            .map(|k| {
                let f = |i: usize| (i as f64 / (START_GRID - 1) as f64 - 0.5) * 1.5 * b;
                [f(k % START_GRID), f(k / START_GRID)]
            })
            .filter(|c| {
                let sigma = sys.robot().singularity_measure(&SVector::<f64, 2>::from(*c));
                let det = sys.invertibility(*c).unwrap_or(0.0);
                sigma.abs() > problem.clearance() && det.abs() > problem.clearance()
            })
            .collect(),
    };
    let start = centres
        .iter()
        .filter_map(|c| circle_start(sys, problem, *c))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    let Some((_, sides, p0)) = start else {
        return Err(DesignError::NoFeasibleStart {
            target: problem.target.value(),
            bound: b,
            clearance: problem.clearance(),
        });
    };
    let d = Design {
        sys,
        problem,
        sides,
        lambda: RefCell::new(1.0),
    };
    let monitor = Arc::new(Mutex::new(monitor));
    let run = optimize::run_from(&d, p0.clone(), problem.constraints.max_iter(), &monitor)?;
    let lambda0 = *d.lambda.borrow();
    let (p, _, _) = scaled(sys, &run.p, problem, lambda0)
        .ok_or(OptimizeError::Solver("the optimum does not meet the target".into()))?;
    let omega = problem.omega();
    let gait = from_coefficients::<2>(&p, omega)?;
    let naive = from_coefficients::<2>(&p0, omega)?;
    let slacks = loop_slacks(sys, &gait, problem, sides, 128 * problem.order());
    if let Some(v) = slacks.iter().find(|v| v.slack.is_nan() || v.slack <= 0.0) {
        return Err(DesignError::ConstraintViolated {
            constraint: v.constraint.clone(),
            phase: v.phase,
            slack: v.slack,
        });
    }
    let fine = 2 * problem.samples;
    let evaluation = evaluate(sys, &gait, problem.effort, fine)?;
    let naive_eval = evaluate(sys, &naive, problem.effort, fine)?;
    let pick = |e: &Evaluation| match problem.effort {
        Effort::Acceleration => e.acceleration_effort,
        Effort::Velocity => e.velocity_effort,
    };
    let out = reconstruct(sys.robot(), &gait, &LoopProblem::check_options())?;
    let displacement: [f64; 3] = out.displacement.into();
    let achieved = match problem.target {
        Target::Area(_) => signed_area(&gait).0,
        Target::Displacement { component, .. } => displacement[component],
    };
    let wanted = problem.target.value();
    if (achieved - wanted).abs().is_nan() || (achieved - wanted).abs() > TARGET_TOLERANCE * wanted.abs() {
        return Err(DesignError::TargetMissed {
            target: wanted,
            achieved,
        });
    }
    let drive_gain = drive_gain(sys, &gait, 4 * problem.samples)?;
    let values: Vec<[f64; 2]> = evaluation.nodes.iter().map(|n| n.body_velocity).collect();
    let input = FourierInput::interpolate(&values, omega)?;
    Ok(LoopDesign {
        effort: pick(&evaluation),
        naive_effort: pick(&naive_eval),
        naive,
        evaluation,
        input,
        achieved,
        displacement,
        slacks,
        sides,
        drive_gain,
        iterations: run.iterations,
        converged: run.converged,
        stop: run.stop,
        gait,
    })
}
