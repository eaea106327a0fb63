//! Platform design for the Chaplygin beanie: the amplitude `A` and frequency `ω` of the platform
//! motion that give the most forward momentum per unit of platform work over a given time `T`,
//! for the heading-locked law `(x_p, y_p) = Rot(θ)(0, A sin ωt)` (the paper's Eq.
//! controlrotated, read as a position law) and the fixed-axis law `(x_p, y_p) = (0, A sin ωt)`.
//!
//! **Measures.** The beanie starts at rest relative to the platform, with heading and rotor
//! angle `(θ0, φ0)`.
//! * Forward momentum gained: the mean of `J_LT` over the final three forcing periods before
//!   `T` (the paper's sweep metric, Simpson's rule) minus `J_LT(0)`.
//! * Platform work: the platform is a servo whose force `F` acts on the platform only, and the
//!   wheel's constraint forces do no work, so the power it delivers is `P = F · ẋ_p = dE/dt`,
//!   `E` the total energy (kinetic energy of beanie and platform, spring energy). A servo pays
//!   for negative work too, so the work is `W = ∫₀ᵀ |P| dt`, the total variation of `E(t)`: the
//!   sum of `|ΔE|` between the successive turning points of `E` on a sampling of 64 points per
//!   forcing period, each sampled turning point refined by the parabola through it and its
//!   neighbours. The net work `E(T) − E(0)` is reported beside it.
//! * Efficiency: momentum gained per unit work.
//!
//! **Search.** A bounded two-parameter search for each law: an `n × n` grid over the box
//! `[A_lo, A_hi] × [ω_lo, ω_hi]` (in parallel, deterministic), then Nelder–Mead (argmin) in the
//! box's unit square from the best grid point, with a simplex of one grid cell; points outside
//! the box are infeasible. The optimum returned is the best point evaluated, so it is at least as
//! good as every grid point.

// Indexing cannot panic here: coordinates of the fixed six-component beanie state.
#![allow(clippy::indexing_slicing)]

use super::DesignError;
use crate::ode::OdeOptions;
use crate::system::beanie::{
    BeanieParams, Beanies, DriveLaw, PlatformDrive, PlatformLaw, Request, Simulation, SimulationError, simulate_one,
    simulate_one_reduced,
};
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use nalgebra::SVector;
#[cfg(feature = "rayon")]
use rayon::prelude::*;
use std::f64::consts::TAU;
use std::sync::atomic::{AtomicUsize, Ordering};

/// How the platform follows the beanie.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Law {
    /// `(x_p, y_p) = Rot(θ)(0, A sin ωt)`: across the beanie's current heading.
    HeadingLocked,
    /// `(x_p, y_p) = (0, A sin ωt)`: along a fixed axis.
    FixedAxis,
}

impl Law {
    /// Both laws.
    pub const BOTH: [Self; 2] = [Self::HeadingLocked, Self::FixedAxis];

    /// The platform law simulated.
    pub fn drive(self) -> DriveLaw {
        match self {
            Self::HeadingLocked => DriveLaw::RotatedSine,
            Self::FixedAxis => DriveLaw::FixedSine,
        }
    }

    /// `heading-locked` or `fixed-axis`.
    pub fn name(self) -> &'static str {
        match self {
            Self::HeadingLocked => "heading-locked",
            Self::FixedAxis => "fixed-axis",
        }
    }
}

/// Samples of `E(t)` per forcing period for the work.
pub const SAMPLES_PER_PERIOD: usize = 64;

/// The largest grid (per axis).
pub const MAX_GRID: usize = 50;

/// The longest final time (forcing periods at the highest frequency).
pub const MAX_PERIODS: f64 = 1e5;

/// A beanie design problem: the beanie, the time and the box searched.
#[derive(Debug, Clone, PartialEq)]
pub struct BeanieProblem {
    beanie: BeanieParams,
    platform_mass: f64,
    t_end: f64,
    amplitude: [f64; 2],
    frequency: [f64; 2],
    grid: usize,
    initial: (f64, f64),
    ode: OdeOptions,
    max_iter: u64,
}

fn invalid(name: &'static str, value: impl std::fmt::Debug, reason: impl Into<String>) -> DesignError {
    DesignError::InvalidParameter {
        name,
        value: format!("{value:?}"),
        reason: reason.into(),
    }
}

fn check_range(name: &'static str, r: [f64; 2]) -> Result<(), DesignError> {
    if !(r[0] > 0.0 && r[0].is_finite() && r[1].is_finite() && r[1] > r[0]) {
        return Err(invalid(name, r, "the range LO,HI must satisfy 0 < LO < HI < ∞"));
    }
    Ok(())
}

impl BeanieProblem {
    /// A problem over amplitudes `[A_lo, A_hi]` and frequencies `[ω_lo, ω_hi]` up to the final
    /// time `T` (at least three periods of the lowest frequency, at most [`MAX_PERIODS`] of the
    /// highest), a 7 × 7 grid, from `θ0 = φ0 = 0`, `rtol = 1e-8`, at most 60 Nelder–Mead
    /// iterations.
    ///
    /// ```
    /// use locomech::analysis::design::beanie::BeanieProblem;
    /// use locomech::system::beanie::BeanieParams;
    /// let b = BeanieParams::default();
    /// assert!(BeanieProblem::new(b, 1.0, 60.0, [0.2, 1.5], [0.5, 2.5]).is_ok());
    /// // three periods of ω = 0.1 do not fit in T = 60
    /// assert!(BeanieProblem::new(b, 1.0, 60.0, [0.2, 1.5], [0.1, 2.5]).is_err());
    /// assert!(BeanieProblem::new(b, 1.0, 60.0, [1.5, 0.2], [0.5, 2.5]).is_err());
    /// ```
    ///
    /// # Errors
    /// [`DesignError::InvalidParameter`] for invalid beanie parameters or platform mass, a
    /// range that is not `0 < LO < HI < ∞`, or a final time that is not finite or does not fit
    /// the frequencies.
    pub fn new(
        beanie: BeanieParams,
        platform_mass: f64,
        t_end: f64,
        amplitude: [f64; 2],
        frequency: [f64; 2],
    ) -> Result<Self, DesignError> {
        Beanies::new([beanie], platform_mass).map_err(|e| invalid("beanie", beanie, e.to_string()))?;
        check_range("amplitude", amplitude)?;
        check_range("frequency", frequency)?;
        let window = 3.0 * TAU / frequency[0];
        if !(t_end.is_finite() && t_end >= window) {
            return Err(invalid(
                "t-end",
                t_end,
                format!("the final time must hold three periods of the lowest frequency (3·2π/ω_lo = {window})"),
            ));
        }
        let periods = t_end * frequency[1] / TAU;
        if !(periods <= MAX_PERIODS && t_end <= crate::system::beanie::MAX_T_END) {
            return Err(invalid(
                "t-end",
                t_end,
                format!(
                    "at most {MAX_PERIODS:e} periods of the highest frequency and t-end ≤ {:e} (got {periods:.3e} periods)",
                    crate::system::beanie::MAX_T_END
                ),
            ));
        }
        Ok(Self {
            beanie,
            platform_mass,
            t_end,
            amplitude,
            frequency,
            grid: 7,
            initial: (0.0, 0.0),
            ode: OdeOptions::with_tolerances(1e-8, 1e-10),
            max_iter: 60,
        })
    }

    /// The same problem on an `n × n` grid (2 to [`MAX_GRID`]).
    ///
    /// # Errors
    /// [`DesignError::InvalidParameter`] outside that range.
    pub fn with_grid(mut self, n: usize) -> Result<Self, DesignError> {
        if !(2..=MAX_GRID).contains(&n) {
            return Err(invalid(
                "grid",
                n,
                format!("the grid has 2 to {MAX_GRID} points per axis"),
            ));
        }
        self.grid = n;
        Ok(self)
    }

    /// The same problem from another initial heading and rotor angle.
    ///
    /// # Errors
    /// [`DesignError::InvalidParameter`] for non-finite angles.
    pub fn with_initial(mut self, theta: f64, phi: f64) -> Result<Self, DesignError> {
        if !(theta.is_finite() && phi.is_finite()) {
            return Err(invalid("initial", (theta, phi), "the initial angles must be finite"));
        }
        self.initial = (theta, phi);
        Ok(self)
    }

    /// The same problem with another relative tolerance (absolute: 1e-2 of it).
    ///
    /// # Errors
    /// [`DesignError::InvalidParameter`] outside `[1e-14, 1e-3]`.
    pub fn with_rtol(mut self, rtol: f64) -> Result<Self, DesignError> {
        if !(1e-14..=1e-3).contains(&rtol) {
            return Err(invalid("rtol", rtol, "the tolerance must lie in [1e-14, 1e-3]"));
        }
        self.ode = OdeOptions::with_tolerances(rtol, rtol * 1e-2);
        Ok(self)
    }

    /// The same problem with another Nelder–Mead budget (0: the grid alone).
    pub fn with_max_iter(mut self, max_iter: u64) -> Self {
        self.max_iter = max_iter;
        self
    }

    /// The final time `T`.
    pub fn t_end(&self) -> f64 {
        self.t_end
    }

    /// The amplitude range.
    pub fn amplitude(&self) -> [f64; 2] {
        self.amplitude
    }

    /// The frequency range.
    pub fn frequency(&self) -> [f64; 2] {
        self.frequency
    }

    /// Grid points per axis.
    pub fn grid(&self) -> usize {
        self.grid
    }

    /// The beanie.
    pub fn beanie(&self) -> BeanieParams {
        self.beanie
    }

    /// The platform mass.
    pub fn platform_mass(&self) -> f64 {
        self.platform_mass
    }

    /// The initial heading and rotor angle.
    pub fn initial(&self) -> (f64, f64) {
        self.initial
    }

    /// The grid's amplitudes or frequencies.
    fn axis(r: [f64; 2], n: usize) -> Vec<f64> {
        crate::ode::linspace(r[0], r[1], n)
    }

    /// The box point of unit-square coordinates `u`.
    fn at(&self, u: &[f64]) -> (f64, f64) {
        let lerp = |r: [f64; 2], v: f64| r[0] + (r[1] - r[0]) * v;
        (
            lerp(self.amplitude, u.first().copied().unwrap_or(f64::NAN)),
            lerp(self.frequency, u.get(1).copied().unwrap_or(f64::NAN)),
        )
    }
}

/// One platform motion and what it gives.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct BeaniePoint {
    /// Amplitude `A`.
    pub amplitude: f64,
    /// Angular frequency `ω`.
    pub omega: f64,
    /// Mean `J_LT` over the final three periods, minus `J_LT(0)`.
    pub momentum: f64,
    /// `∫₀ᵀ |P| dt`, the total variation of the energy.
    pub work: f64,
    /// `E(T) − E(0)`.
    pub net_work: f64,
    /// `momentum / work`.
    pub efficiency: f64,
}

/// The sampling times: every `P/64` back from `T` (so that the final three periods are `192`
/// equal intervals), and `0`.
fn sample_times(t_end: f64, omega: f64) -> (Vec<f64>, f64) {
    let h = TAU / omega / SAMPLES_PER_PERIOD as f64;
    let k = (t_end / h).floor() as usize;
    let mut times: Vec<f64> = (0..=k).map(|j| t_end - (k - j) as f64 * h).collect();
    if times.first().is_some_and(|t| *t > 1e-12 * t_end) {
        times.insert(0, 0.0);
    } else if let Some(t) = times.first_mut() {
        *t = 0.0;
    }
    (times, h)
}

/// `∫|dE/dt| dt` from samples `e` of spacing `h` (the first interval may be shorter): the sum
/// of `|ΔE|` between turning points, each interior sampled turning point replaced by the vertex
/// of the parabola through it and its neighbours.
pub fn total_variation(e: &[f64]) -> f64 {
    let n = e.len();
    let mut turning = Vec::with_capacity(n / 8 + 2);
    if let Some(first) = e.first() {
        turning.push(*first);
    }
    for k in 1..n.saturating_sub(1) {
        let (a, b, c) = (e[k - 1], e[k], e[k + 1]);
        let is_max = b >= a && b > c;
        let is_min = b <= a && b < c;
        if is_max || is_min {
            let curvature = a - 2.0 * b + c;
            let vertex = if curvature != 0.0 {
                b - (c - a) * (c - a) / (8.0 * curvature)
            } else {
                b
            };
            // the vertex lies between the neighbours only on an equally spaced triple
            turning.push(if k == 1 { b } else { vertex });
        }
    }
    if n > 1
        && let Some(last) = e.last()
    {
        turning.push(*last);
    }
    turning.windows(2).map(|w| (w[1] - w[0]).abs()).sum()
}

/// The reduced equations, falling back to the reference path where they fail as singular (as
/// the frequency sweeps do).
fn run(sys: &Beanies<1>, law: &PlatformLaw<1>, req: &Request<6>) -> Result<Simulation, SimulationError> {
    match simulate_one_reduced(sys, law, req) {
        Err(SimulationError::Integration(crate::ode::OdeError::System {
            source: crate::dynamics::DynamicsError::Singular { .. },
            ..
        })) => simulate_one(sys, law, req),
        other => other,
    }
}

/// The momentum gained, the work and the efficiency of one platform motion.
///
/// # Errors
/// [`DesignError::InvalidParameter`] for a non-finite or non-positive amplitude or frequency,
/// or a frequency whose three periods do not fit in `T`; [`DesignError::Beanie`] when the
/// simulation fails; [`DesignError::NoWork`] when the platform does no work.
pub fn evaluate(problem: &BeanieProblem, law: Law, amplitude: f64, omega: f64) -> Result<BeaniePoint, DesignError> {
    if !(amplitude > 0.0 && amplitude.is_finite()) {
        return Err(invalid(
            "amplitude",
            amplitude,
            "the amplitude must be positive and finite",
        ));
    }
    if !(omega > 0.0 && omega.is_finite() && 3.0 * TAU / omega <= problem.t_end) {
        return Err(invalid(
            "frequency",
            omega,
            "the frequency must be positive, with three periods within t-end",
        ));
    }
    let sys = Beanies::new([problem.beanie], problem.platform_mass)?;
    let drive = PlatformDrive::<1>::new(law.drive(), amplitude, omega, 0)?;
    let (times, h) = sample_times(problem.t_end, omega);
    let q0 = SVector::<f64, 6>::new(0.0, 0.0, problem.initial.0, problem.initial.1, 0.0, 0.0);
    let req = Request {
        q0,
        q_dot0: SVector::zeros(),
        t_end: problem.t_end,
        times,
        ode: problem.ode,
    };
    let sim = run(&sys, &PlatformLaw::Driven(drive), &req)?;
    let energy: Vec<f64> = sim.samples.iter().map(|s| s.energy).collect();
    let j: Vec<f64> = sim
        .samples
        .iter()
        .map(|s| s.momenta.first().map_or(f64::NAN, |m| m.j_lt))
        .collect();
    // Simpson over the final 3·64 intervals
    let n = 3 * SAMPLES_PER_PERIOD;
    let tail = j.get(j.len().saturating_sub(n + 1)..).unwrap_or(&[]);
    if tail.len() != n + 1 {
        return Err(invalid("frequency", omega, "three periods do not fit in t-end"));
    }
    let simpson: f64 = tail
        .iter()
        .enumerate()
        .map(|(i, v)| {
            v * if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            }
        })
        .sum::<f64>()
        * h
        / 3.0;
    let mean = simpson / (n as f64 * h);
    let momentum = mean - j.first().copied().unwrap_or(0.0);
    let work = total_variation(&energy);
    let net_work = energy.last().copied().unwrap_or(0.0) - energy.first().copied().unwrap_or(0.0);
    if !(work > 0.0 && work.is_finite() && momentum.is_finite()) {
        return Err(DesignError::NoWork { amplitude, omega, work });
    }
    Ok(BeaniePoint {
        amplitude,
        omega,
        momentum,
        work,
        net_work,
        efficiency: momentum / work,
    })
}

/// The design for one law.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct BeanieDesign {
    /// The law.
    pub law: Law,
    /// The most efficient point evaluated.
    pub best: BeaniePoint,
    /// The grid, amplitude-major (`grid[i · n + j]` at `A_i`, `ω_j`).
    pub grid: Vec<BeaniePoint>,
    /// The best grid point.
    pub grid_best: BeaniePoint,
    /// Nelder–Mead iterations.
    pub iterations: u64,
    /// Simulations run (grid and refinement).
    pub evaluations: usize,
    /// Whether Nelder–Mead met its tolerance within the budget.
    pub converged: bool,
    /// Whether the optimum lies within 1e-3 of the box width of an edge of the box (then the
    /// box, not the physics, bounds it).
    pub on_boundary: bool,
}

/// `−efficiency` over the unit square (infinite outside it or where a simulation fails).
struct Refine<'a> {
    problem: &'a BeanieProblem,
    law: Law,
    best: &'a std::sync::Mutex<Option<BeaniePoint>>,
    count: &'a AtomicUsize,
    progress: Option<&'a (dyn Fn(usize) + Sync)>,
}

impl CostFunction for Refine<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, u: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        if u.iter().any(|v| !v.is_finite()) {
            return Ok(f64::INFINITY);
        }
        // projected onto the box, so that the simplex can slide along an edge
        let clamped: Vec<f64> = u.iter().map(|v| v.clamp(0.0, 1.0)).collect();
        let (a, w) = self.problem.at(&clamped);
        let done = self.count.fetch_add(1, Ordering::Relaxed) + 1;
        if let Some(p) = self.progress {
            p(done);
        }
        Ok(match evaluate(self.problem, self.law, a, w) {
            Ok(pt) => {
                if let Ok(mut b) = self.best.lock()
                    && b.is_none_or(|b| pt.efficiency > b.efficiency)
                {
                    *b = Some(pt);
                }
                -pt.efficiency
            }
            Err(_) => f64::INFINITY,
        })
    }
}

/// The most efficient amplitude and frequency for `law`: the grid, then Nelder–Mead from its
/// best point. `progress` is called with the number of simulations finished (from any thread).
///
/// # Errors
/// [`DesignError`] when a grid point cannot be simulated.
pub fn design(
    problem: &BeanieProblem,
    law: Law,
    progress: Option<&(dyn Fn(usize) + Sync)>,
) -> Result<BeanieDesign, DesignError> {
    let n = problem.grid;
    let amps = BeanieProblem::axis(problem.amplitude, n);
    let freqs = BeanieProblem::axis(problem.frequency, n);
    let count = AtomicUsize::new(0);
    let point = |k: usize| {
        let a = amps.get(k / n).copied().unwrap_or(f64::NAN);
        let w = freqs.get(k % n).copied().unwrap_or(f64::NAN);
        let r = evaluate(problem, law, a, w);
        let done = count.fetch_add(1, Ordering::Relaxed) + 1;
        if let Some(p) = progress {
            p(done);
        }
        r
    };
    #[cfg(feature = "rayon")]
    let grid: Vec<Result<BeaniePoint, DesignError>> = (0..n * n).into_par_iter().map(point).collect();
    #[cfg(not(feature = "rayon"))]
    let grid: Vec<Result<BeaniePoint, DesignError>> = (0..n * n).map(point).collect();
    let grid: Vec<BeaniePoint> = grid.into_iter().collect::<Result<_, _>>()?;
    let (k_best, grid_best) = grid
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.efficiency.total_cmp(&b.1.efficiency))
        .map(|(k, p)| (k, *p))
        .ok_or_else(|| invalid("grid", n, "the grid is empty"))?;
    let cell = 1.0 / (n - 1) as f64;
    let u0 = [(k_best / n) as f64 * cell, (k_best % n) as f64 * cell];
    // a simplex of one grid cell, pointing into the box
    let toward = |v: f64| if v + cell <= 1.0 { v + cell } else { v - cell };
    let simplex = vec![u0.to_vec(), vec![toward(u0[0]), u0[1]], vec![u0[0], toward(u0[1])]];
    let found = std::sync::Mutex::new(Some(grid_best));
    let refine = Refine {
        problem,
        law,
        best: &found,
        count: &count,
        progress,
    };
    let (mut iterations, mut converged) = (0, true);
    let mut best = grid_best;
    if problem.max_iter > 0 {
        let tol = 1e-6 * grid_best.efficiency.abs().max(f64::MIN_POSITIVE);
        let nm = NelderMead::new(simplex)
            .with_sd_tolerance(tol)
            .map_err(|e| DesignError::Optimize(crate::gait::optimize::OptimizeError::Solver(e.to_string())))?;
        let res = Executor::new(refine, nm)
            .configure(|s| s.max_iters(problem.max_iter))
            .run()
            .map_err(|e| DesignError::Optimize(crate::gait::optimize::OptimizeError::Solver(e.to_string())))?;
        iterations = res.state().get_iter();
        converged = matches!(
            res.state().get_termination_reason(),
            Some(argmin::core::TerminationReason::SolverConverged)
        );
        if let Some(b) = found.lock().ok().and_then(|b| *b) {
            best = b;
        }
    }
    let edge = |v: f64, r: [f64; 2]| {
        let tol = 1e-3 * (r[1] - r[0]);
        (v - r[0]).abs() <= tol || (r[1] - v).abs() <= tol
    };
    let on_boundary = edge(best.amplitude, problem.amplitude) || edge(best.omega, problem.frequency);
    Ok(BeanieDesign {
        law,
        best,
        grid,
        grid_best,
        iterations,
        evaluations: count.load(Ordering::Relaxed),
        converged,
        on_boundary,
    })
}
