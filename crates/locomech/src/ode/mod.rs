//! The integrator layer: adaptive Dormand–Prince 8(5,3) with dense output, event location on
//! the dense output, and typed errors.
//!
//! The stepper is our own DOP853 (see `dop853.rs` for why); this module owns the driver loop, so
//! the rest of the crate sees only [`OdeSystem`], [`Observer`], [`OdeOptions`] and [`OdeError`].
//! States are fixed-size arrays (`[f64; N]`): right-hand sides never allocate.

// Indexing cannot panic here: the sampler's times are indexed by `next`, checked against their length first.
#![allow(clippy::indexing_slicing)]

mod dop853;

use dop853::{Attempt, Dop853, Settings, StepFailure};
use std::cell::RefCell;

/// A system `ẏ = f(t, y)` whose evaluation may fail (e.g. a singular shape).
pub trait OdeSystem<const N: usize> {
    /// The error a right-hand-side evaluation can report.
    type Error;
    /// Writes `f(t, y)` into `dy`.
    ///
    /// # Errors
    /// The system's own error, e.g. a singular shape.
    fn rhs(&self, t: f64, y: &[f64; N], dy: &mut [f64; N]) -> Result<(), Self::Error>;

    /// Projects an accepted state back onto an invariant manifold (e.g. velocity constraints).
    /// Returns `true` when `y` was changed. The default does nothing.
    ///
    /// # Errors
    /// The system's own error.
    fn project(&self, _t: f64, _y: &mut [f64; N]) -> Result<bool, Self::Error> {
        Ok(false)
    }

    /// The typical magnitude of each component (positive): the absolute tolerance of
    /// component `i` is `atol · tolerance_scale()[i]`, so that a problem whose solution is tiny
    /// (or huge) is solved to the same relative accuracy. The default is 1 for every component.
    fn tolerance_scale(&self) -> [f64; N] {
        [1.0; N]
    }
}

/// Accuracy and budget of an integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdeOptions {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest step (also bounds how far events can hide between steps).
    pub h_max: f64,
    /// Most steps (accepted and rejected) before giving up.
    pub max_steps: usize,
    /// A fixed step: every step has this size and error control is off (convergence studies).
    pub fixed_step: Option<f64>,
}

impl Default for OdeOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-10,
            atol: 1e-12,
            h_max: f64::INFINITY,
            max_steps: 5_000_000,
            fixed_step: None,
        }
    }
}

impl OdeOptions {
    /// Options with the given tolerances.
    pub fn with_tolerances(rtol: f64, atol: f64) -> Self {
        Self {
            rtol,
            atol,
            ..Self::default()
        }
    }
}

/// Why an integration could not finish.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OdeError<E> {
    /// The right-hand side reported an error.
    #[error("the right-hand side failed at t = {t:?}")]
    System {
        /// Time of the failed evaluation.
        t: f64,
        /// The system's error.
        source: E,
    },
    /// The right-hand side returned a non-finite value.
    #[error("the right-hand side is not finite at t = {t:?}")]
    NonFinite {
        /// Time of the evaluation.
        t: f64,
    },
    /// The step size collapsed (a singularity or stiffness).
    #[error("step size too small at t = {t:?}")]
    StepSizeTooSmall {
        /// Time reached.
        t: f64,
    },
    /// The step budget was exhausted.
    #[error("step limit of {max_steps} reached at t = {t:?}")]
    MaxSteps {
        /// Time reached.
        t: f64,
        /// The budget.
        max_steps: usize,
    },
    /// The steps taken so far project a total far beyond the budget: the run stops early
    /// instead of exhausting it.
    #[error(
        "the integration would need about {estimated:.1e} steps to reach t = {t_end:?} (the limit is {max_steps}): {steps} steps reached only t = {t:?}"
    )]
    TooMuchWork {
        /// Time reached.
        t: f64,
        /// The requested final time.
        t_end: f64,
        /// Steps taken.
        steps: usize,
        /// Projected total steps.
        estimated: f64,
        /// The budget.
        max_steps: usize,
    },
    /// The options or the interval are unusable.
    #[error("invalid integration request: {reason}")]
    InvalidRequest {
        /// What is wrong.
        reason: String,
    },
}

/// Counters of one integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct OdeStats {
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
}

impl std::ops::AddAssign for OdeStats {
    fn add_assign(&mut self, o: Self) {
        self.rhs_evals += o.rhs_evals;
        self.accepted += o.accepted;
        self.rejected += o.rejected;
    }
}

/// What an observer tells the driver after a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Control<const N: usize> {
    /// Go on.
    Continue,
    /// Stop at this point inside the last step (typically a located event).
    StopAt(f64, [f64; N]),
}

/// The last accepted step, with its dense output.
pub struct StepView<'a, const N: usize> {
    /// Start of the step.
    pub t_prev: f64,
    /// End of the step.
    pub t: f64,
    /// State at `t_prev`.
    pub y_prev: [f64; N],
    /// State at `t`.
    pub y: [f64; N],
    interp: Option<&'a mut dyn FnMut(f64) -> [f64; N]>,
}

impl<const N: usize> StepView<'_, N> {
    /// The dense-output state at `t_prev ≤ s ≤ t` (7th order for DOP853).
    pub fn at(&mut self, s: f64) -> [f64; N] {
        if s <= self.t_prev {
            return self.y_prev;
        }
        if s >= self.t {
            return self.y;
        }
        match self.interp.as_mut() {
            Some(f) => f(s),
            None => self.y,
        }
    }

    /// Locates a sign change of `g(t, y)` over this step on the dense output, to round-off in
    /// `t`. Returns `None` when `g` has the same sign at both ends.
    pub fn locate(&mut self, mut g: impl FnMut(f64, &[f64; N]) -> f64) -> Option<(f64, [f64; N])> {
        let (mut a, mut b) = (self.t_prev, self.t);
        let ga0 = g(a, &self.y_prev);
        let gb0 = g(b, &self.y);
        if ga0 == 0.0 {
            return Some((a, self.y_prev));
        }
        if ga0.signum() == gb0.signum() || !ga0.is_finite() || !gb0.is_finite() {
            return None;
        }
        let (mut ga, mut gb) = (ga0, gb0);
        // Illinois-modified regula falsi, falling back to bisection when it stalls.
        let mut side = 0i8;
        for _ in 0..200 {
            if (b - a).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs()).max(1e-300) {
                break;
            }
            let mut c = b - gb * (b - a) / (gb - ga);
            if !(c > a.min(b) && c < a.max(b)) {
                c = 0.5 * (a + b);
            }
            let yc = self.at(c);
            let gc = g(c, &yc);
            if gc == 0.0 {
                return Some((c, yc));
            }
            if gc.signum() == gb.signum() {
                b = c;
                gb = gc;
                if side == 1 {
                    ga *= 0.5;
                }
                side = 1;
            } else {
                a = c;
                ga = gc;
                if side == -1 {
                    gb *= 0.5;
                }
                side = -1;
            }
        }
        // Return the end on the original start's side, so the event is never overshot.
        let tc = if ga0.signum() == ga.signum() { a } else { b };
        let yc = self.at(tc);
        Some((tc, yc))
    }
}

/// Receives the integration step by step.
pub trait Observer<const N: usize> {
    /// Called once with the initial point (`t_prev == t`), then after every accepted step.
    fn observe(&mut self, step: &mut StepView<'_, N>) -> Control<N>;
}

/// An observer that does nothing.
pub struct NoObserver;

impl<const N: usize> Observer<N> for NoObserver {
    fn observe(&mut self, _step: &mut StepView<'_, N>) -> Control<N> {
        Control::Continue
    }
}

/// Records the dense-output state at given increasing times.
#[derive(Debug, Clone)]
pub struct Sampler<const N: usize> {
    times: Vec<f64>,
    next: usize,
    /// The recorded `(t, y)` pairs, in the order of `times`.
    pub samples: Vec<(f64, [f64; N])>,
}

impl<const N: usize> Sampler<N> {
    /// A sampler for increasing `times`.
    pub fn new(times: Vec<f64>) -> Self {
        let n = times.len();
        Self {
            times,
            next: 0,
            samples: Vec::with_capacity(n),
        }
    }
}

impl<const N: usize> Observer<N> for Sampler<N> {
    fn observe(&mut self, step: &mut StepView<'_, N>) -> Control<N> {
        while self.next < self.times.len() && self.times[self.next] <= step.t {
            let s = self.times[self.next];
            if s >= step.t_prev {
                let y = step.at(s);
                self.samples.push((s, y));
            }
            self.next += 1;
        }
        Control::Continue
    }
}

/// Calls `f(t)` after every accepted step, e.g. to drive a progress bar.
pub struct Progress<F>(pub F);

impl<const N: usize, F: FnMut(f64)> Observer<N> for Progress<F> {
    fn observe(&mut self, step: &mut StepView<'_, N>) -> Control<N> {
        (self.0)(step.t);
        Control::Continue
    }
}

impl<const N: usize, A: Observer<N>, B: Observer<N>> Observer<N> for (A, B) {
    fn observe(&mut self, step: &mut StepView<'_, N>) -> Control<N> {
        match self.0.observe(step) {
            Control::Continue => self.1.observe(step),
            stop => stop,
        }
    }
}

/// The end of an integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution<const N: usize> {
    /// Final time (`t1`, or the stop time requested by an observer).
    pub t: f64,
    /// Final state.
    pub y: [f64; N],
    /// `true` when an observer stopped the integration before `t1`.
    pub stopped: bool,
    /// Counters.
    pub stats: OdeStats,
}

/// `n ≥ 2` evenly spaced values from `lo` to `hi` with both ends exact (no round-off pushes the
/// last value past `hi`); `n = 1` gives `[lo]`, `n = 0` nothing.
///
/// ```
/// let t = locomech::ode::linspace(0.0, 0.123, 101);
/// assert_eq!(t[100], 0.123);
/// assert!(t.windows(2).all(|w| w[0] < w[1]));
/// ```
pub fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let last = n.saturating_sub(1);
    (0..n)
        .map(|k| {
            if k == 0 {
                lo
            } else if k == last {
                hi
            } else {
                // no overflow for ranges wider than f64::MAX
                let f = k as f64 / last as f64;
                lo * (1.0 - f) + hi * f
            }
        })
        .collect()
}

/// Steps after which (and after each doubling of which) the projected total is checked.
const WORK_CHECK: usize = 10_000;

/// A run stops early when its projected total exceeds the budget by this factor.
const WORK_MARGIN: f64 = 2.0;

/// Integrates `sys` from `(t0, y0)` to `t1 > t0`, reporting every accepted step to `observer`.
///
/// The run is invariant under rescaling time (no absolute time thresholds). A run whose first
/// steps project a total beyond twice `opts.max_steps` stops early with
/// [`OdeError::TooMuchWork`] instead of exhausting its budget.
///
/// # Errors
/// [`OdeError`]: a failed right-hand side, a non-finite state, a collapsed step size, the step
/// budget, or an unusable request.
///
/// ```
/// use locomech::ode::{integrate, NoObserver, OdeOptions, OdeSystem};
/// struct Decay;
/// impl OdeSystem<1> for Decay {
///     type Error = std::convert::Infallible;
///     fn rhs(&self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) -> Result<(), Self::Error> {
///         dy[0] = -y[0];
///         Ok(())
///     }
/// }
/// let sol = integrate(&Decay, 0.0, [1.0], 1.0, &OdeOptions::default(), &mut NoObserver).unwrap();
/// assert!((sol.y[0] - (-1.0f64).exp()).abs() < 1e-11);
/// ```
pub fn integrate<const N: usize, S: OdeSystem<N>, O: Observer<N>>(
    sys: &S,
    t0: f64,
    y0: [f64; N],
    t1: f64,
    opts: &OdeOptions,
    observer: &mut O,
) -> Result<Solution<N>, OdeError<S::Error>> {
    validate(t0, &y0, t1, opts)?;
    let span = t1 - t0;
    let h_max = opts.h_max.min(span);
    let fixed = opts.fixed_step.map(|h| h.min(span));
    let scale = sys.tolerance_scale();
    if scale.iter().any(|s| !(*s > 0.0 && s.is_finite())) {
        return Err(OdeError::InvalidRequest {
            reason: "the tolerance scales must be positive and finite".into(),
        });
    }
    let settings = Settings {
        rtol: opts.rtol,
        atol: scale.map(|s| opts.atol * s),
        h_max: fixed.unwrap_or(h_max),
        fixed,
    };
    let mut stepper = Dop853::new(sys, t0, y0, t1, settings).map_err(failure)?;
    let mut stats = OdeStats::default();
    {
        let mut view = StepView {
            t_prev: t0,
            t: t0,
            y_prev: y0,
            y: y0,
            interp: None,
        };
        if let Control::StopAt(t, y) = observer.observe(&mut view) {
            stats.rhs_evals = stepper.evals;
            return Ok(Solution {
                t,
                y,
                stopped: true,
                stats,
            });
        }
    }
    // Relative to the times themselves: the integration is invariant under rescaling time.
    let tiny = 16.0 * f64::EPSILON * t0.abs().max(t1.abs());
    let mut checkpoint = WORK_CHECK;
    while t1 - stepper.t > tiny {
        let steps = stats.accepted + stats.rejected;
        if steps >= opts.max_steps {
            return Err(OdeError::MaxSteps {
                t: stepper.t,
                max_steps: opts.max_steps,
            });
        }
        if steps >= checkpoint {
            checkpoint = checkpoint.saturating_mul(2);
            let estimated = steps as f64 * span / (stepper.t - t0).max(f64::MIN_POSITIVE);
            if estimated > WORK_MARGIN * opts.max_steps as f64 {
                return Err(OdeError::TooMuchWork {
                    t: stepper.t,
                    t_end: t1,
                    steps,
                    estimated,
                    max_steps: opts.max_steps,
                });
            }
        }
        let remaining = t1 - stepper.t;
        if stepper.h() >= remaining || remaining - stepper.h() < tiny {
            stepper.set_h(remaining);
        }
        match stepper.attempt(sys) {
            Attempt::Rejected => {
                stats.rejected += 1;
                continue;
            }
            Attempt::Failed(f) => return Err(failure(f)),
            Attempt::Accepted => stats.accepted += 1,
        }
        if stepper.t > t1 {
            stepper.t = t1;
        }
        let (tp, tc, yp, yc) = (stepper.t_old, stepper.t, stepper.y_old, stepper.y);
        let dense_failure: RefCell<Option<StepFailure<S::Error>>> = RefCell::new(None);
        let control = {
            let mut dense = |s: f64| match stepper.dense(sys, s) {
                Ok(y) => y,
                Err(e) => {
                    dense_failure.borrow_mut().get_or_insert(e);
                    yc
                }
            };
            let mut view = StepView {
                t_prev: tp,
                t: tc,
                y_prev: yp,
                y: yc,
                interp: Some(&mut dense),
            };
            observer.observe(&mut view)
        };
        if let Some(f) = dense_failure.into_inner() {
            return Err(failure(f));
        }
        if let Control::StopAt(ts, ys) = control {
            stats.rhs_evals = stepper.evals;
            return Ok(Solution {
                t: ts,
                y: ys,
                stopped: true,
                stats,
            });
        }
        let mut y = stepper.y;
        let projected = sys
            .project(stepper.t, &mut y)
            .map_err(|source| OdeError::System { t: stepper.t, source })?;
        if projected {
            stepper.restart(sys, y).map_err(failure)?;
        }
    }
    stats.rhs_evals = stepper.evals;
    Ok(Solution {
        t: stepper.t,
        y: stepper.y,
        stopped: false,
        stats,
    })
}

fn failure<E>(f: StepFailure<E>) -> OdeError<E> {
    match f {
        StepFailure::System(t, source) => OdeError::System { t, source },
        StepFailure::NonFinite(t) => OdeError::NonFinite { t },
        StepFailure::StepSizeTooSmall(t) => OdeError::StepSizeTooSmall { t },
    }
}

fn validate<const N: usize, E>(t0: f64, y0: &[f64; N], t1: f64, opts: &OdeOptions) -> Result<(), OdeError<E>> {
    let bad = |reason: &str| {
        Err(OdeError::InvalidRequest {
            reason: reason.to_string(),
        })
    };
    if !t0.is_finite() || !t1.is_finite() {
        return bad("the time interval must be finite");
    }
    if t1 <= t0 {
        return bad("the final time must exceed the initial time");
    }
    if y0.iter().any(|v| !v.is_finite()) {
        return bad("the initial state must be finite");
    }
    if !(opts.rtol > 0.0 && opts.rtol.is_finite() && opts.atol > 0.0 && opts.atol.is_finite()) {
        return bad("tolerances must be positive and finite");
    }
    if opts.rtol < 1e-15 {
        return bad("the relative tolerance must be at least 1e-15");
    }
    if opts.h_max.is_nan() || opts.h_max <= 0.0 {
        return bad("the largest step must be positive");
    }
    if let Some(h) = opts.fixed_step
        && !(h > 0.0 && h.is_finite())
    {
        return bad("a fixed step must be positive and finite");
    }
    Ok(())
}
