//! Frequency responses of a beanie on an actuated platform.
//!
//! For each platform frequency `ω` the beanie starts at rest relative to the platform and the
//! platform follows `(x_p, y_p) = Rot(θ)(0, A sin ωt)`; the metric is the mean forward momentum
//! `J_LT` over the final three forcing periods before `T` (Simpson's rule on the dense output).
//! In the band `[ω_nat, ω_mod]` `J_LT` keeps growing (roughly like `t^{1/3}`), so the metric
//! depends on `T`: always state it. Frequencies run in parallel (rayon) and results are
//! bit-identical whatever the thread count.

use crate::ode::OdeOptions;
use crate::system::beanie::{
    BeanieParams, Beanies, DriveLaw, PlatformDrive, PlatformLaw, Request, SimulationError, forward_momentum,
    simulate_one,
};
use crate::system::mechanical::{self, Mechanical};
use nalgebra::SVector;
#[cfg(feature = "rayon")]
use rayon::prelude::*;

/// Samples per forcing period for the final-window average (Simpson; even total).
const WINDOW_SAMPLES_PER_PERIOD: usize = 200;

/// One point of a frequency response.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SweepPoint {
    /// Platform angular frequency.
    pub omega: f64,
    /// Mean `J_LT` over the final three periods before `T`.
    #[cfg_attr(feature = "serde", serde(rename = "mean_J_LT"))]
    pub mean_j_lt: f64,
    /// Right-hand-side evaluations used.
    pub rhs_evals: usize,
}

/// A frequency-sweep request.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The beanie.
    pub beanie: BeanieParams,
    /// Platform mass (it does not enter a prescribed-platform run, but defines the momenta).
    pub platform_mass: f64,
    /// Amplitude `A`.
    pub amplitude: f64,
    /// Final time `T`.
    pub t_end: f64,
    /// Initial heading and rotor angle `(θ0, φ0)`.
    pub initial: (f64, f64),
    /// Integrator settings.
    pub ode: OdeOptions,
    /// Use the velocity reading of the platform law instead of the position law.
    pub velocity_law: bool,
}

/// `n` evenly spaced frequencies from `lo` to `hi`, both included.
///
/// # Errors
/// [`SimulationError::Frequencies`] for a non-finite, non-positive or empty range, or `n` outside `1..=1000000`.
pub fn frequencies(lo: f64, hi: f64, n: usize) -> Result<Vec<f64>, SimulationError> {
    let bad = |reason: String| Err(SimulationError::Frequencies { reason });
    if !(lo.is_finite() && hi.is_finite()) || lo <= 0.0 {
        return bad(format!("frequencies must be positive and finite, got {lo:?}:{hi:?}"));
    }
    if n == 0 || n > 1_000_000 {
        return bad(format!("the number of frequencies must lie in 1..=1000000, got {n}"));
    }
    if n == 1 {
        return if lo == hi {
            Ok(vec![lo])
        } else {
            bad(format!("one frequency needs LO = HI, got {lo:?}:{hi:?}"))
        };
    }
    if hi <= lo {
        return bad(format!("the frequency range {lo:?}:{hi:?} is empty or reversed"));
    }
    Ok((0..n)
        .map(|k| {
            if k + 1 == n {
                hi
            } else {
                lo + (hi - lo) * k as f64 / (n - 1) as f64
            }
        })
        .collect())
}

/// The mean `J_LT` over `[T − 3·2π/ω, T]` for one platform frequency.
///
/// # Errors
/// [`SimulationError`] for invalid parameters, a `T` shorter than three forcing periods, or a failed simulation.
pub fn mean_forward_momentum(s: &Sweep, omega: f64) -> Result<SweepPoint, SimulationError> {
    let sys = Beanies::new([s.beanie], s.platform_mass)?;
    let q0 = SVector::<f64, 6>::new(0.0, 0.0, s.initial.0, s.initial.1, 0.0, 0.0);
    let req = window_request(q0, s.t_end, omega, s.ode)?;
    let drive = PlatformDrive::<1>::new(drive_law(s.velocity_law), s.amplitude, omega, 0)?;
    // The reduced equations carry products such as m a² that the KKT form keeps apart, so at
    // extreme scales (beyond ~1e150) they lose their digits or overflow first: where their
    // integration fails, the reference path decides (and reports its own error, if any).
    let (j, stats): (Vec<f64>, _) = match forward_momentum(&sys, &drive, &req) {
        Err(SimulationError::Integration(_)) => {
            let sim = simulate_one(&sys, &PlatformLaw::Driven(drive), &req)?;
            let j = sim
                .samples
                .iter()
                .map(|x| x.momenta.first().map_or(f64::NAN, |m| m.j_lt))
                .collect();
            (j, sim.stats)
        }
        other => {
            let f = other?;
            (f.samples.iter().map(|&(_, j)| j).collect(), f.stats)
        }
    };
    window_mean(&j, stats.rhs_evals, omega, s.t_end)
}

/// The position law, or its velocity reading.
fn drive_law(velocity_law: bool) -> DriveLaw {
    if velocity_law {
        DriveLaw::RotatedSineVelocity
    } else {
        DriveLaw::RotatedSine
    }
}

/// A request from rest at `q0` sampled over the final three forcing periods before `t_end`.
fn window_request<const N: usize>(
    q0: SVector<f64, N>,
    t_end: f64,
    omega: f64,
    ode: OdeOptions,
) -> Result<Request<N>, SimulationError> {
    if !(omega > 0.0 && omega.is_finite()) {
        return Err(SimulationError::Frequencies {
            reason: format!("the frequency must be positive and finite, got {omega:?}"),
        });
    }
    let window = 3.0 * (std::f64::consts::TAU / omega);
    if window > t_end {
        return Err(SimulationError::Times {
            reason: format!("T = {t_end} is shorter than three forcing periods (3·2π/ω = {window}) at ω = {omega}"),
        });
    }
    let n = 3 * WINDOW_SAMPLES_PER_PERIOD;
    Ok(Request {
        q0,
        q_dot0: SVector::zeros(),
        t_end,
        times: crate::ode::linspace(t_end - window, t_end, n + 1),
        ode,
    })
}

/// The mean of the `J_LT` samples of a [`window_request`] (Simpson's rule on the `n` (even)
/// intervals of the `n + 1` samples).
fn window_mean(j_lt: &[f64], rhs_evals: usize, omega: f64, t_end: f64) -> Result<SweepPoint, SimulationError> {
    let n = 3 * WINDOW_SAMPLES_PER_PERIOD;
    let mean = simpson_mean(j_lt);
    if j_lt.len() != n + 1 || !mean.is_finite() {
        return Err(SimulationError::NotRepresentable {
            quantity: "mean forward momentum",
            t: t_end,
        });
    }
    Ok(SweepPoint {
        omega,
        mean_j_lt: mean,
        rhs_evals,
    })
}

/// The mean of samples at `n + 1` even spacings over an interval (Simpson's rule, `n` even).
pub(crate) fn simpson_mean(samples: &[f64]) -> f64 {
    let n = samples.len().saturating_sub(1);
    let sum: f64 = samples
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            w * v
        })
        .sum();
    sum / (3.0 * n as f64)
}

/// A frequency sweep of a [`Mechanical`] system on a driven platform: the mean forward momentum
/// of the leader's first knife edge.
#[derive(Debug, Clone)]
pub struct MechanicalSweep<'a, const N: usize, const K: usize> {
    /// The system (on a platform).
    pub system: &'a Mechanical<N, K>,
    /// The body whose heading the platform follows (a root body with a knife edge).
    pub leader: usize,
    /// The initial configuration (the system starts at rest relative to the platform).
    pub q0: SVector<f64, N>,
    /// Amplitude `A`.
    pub amplitude: f64,
    /// Final time `T`.
    pub t_end: f64,
    /// Integrator settings.
    pub ode: OdeOptions,
    /// Use the velocity reading of the platform law instead of the position law.
    pub velocity_law: bool,
}

/// The mean `J_LT` of the leader's first knife edge over `[T − 3·2π/ω, T]` (sizes as for
/// [`mechanical::simulate`]).
///
/// # Errors
/// [`SimulationError`] for a leader without a knife edge, a system without a platform, invalid
/// times or frequencies, or a failed simulation.
pub fn mechanical_forward_momentum<const N: usize, const K: usize, const DF: usize, const DD: usize, const S: usize>(
    s: &MechanicalSweep<'_, N, K>,
    omega: f64,
) -> Result<SweepPoint, SimulationError> {
    let sys = s.system;
    let k = sys
        .momentum_edges()
        .iter()
        .position(|&e| sys.knife_edges().get(e).is_some_and(|e| e.body == s.leader))
        .ok_or_else(|| SimulationError::NoMomentum {
            body: sys.bodies().get(s.leader).map_or_else(String::new, |b| b.name.clone()),
        })?;
    let req = window_request(s.q0, s.t_end, omega, s.ode)?;
    let drive = sys.drive(drive_law(s.velocity_law), s.amplitude, omega, s.leader)?;
    let sim = mechanical::simulate::<N, K, DF, DD, S>(sys, Some(&drive), &req, &mut |_| {})?;
    let j: Vec<f64> = sim
        .samples
        .iter()
        .map(|x| x.momenta.get(k).map_or(f64::NAN, |m| m.j_lt))
        .collect();
    window_mean(&j, sim.stats.rhs_evals, omega, s.t_end)
}

/// A finished frequency: its index in the request and its result.
pub type Finished<'a> = (usize, &'a Result<SweepPoint, SimulationError>);

/// Sweeps the platform frequency; `on_done` is called once per finished frequency, from any
/// thread, as soon as it is computed (for progress and durable journals). Results come back
/// in the order of `omegas`.
pub fn sweep(
    s: &Sweep,
    omegas: &[f64],
    on_done: &(dyn Fn(Finished<'_>) + Sync),
) -> Vec<Result<SweepPoint, SimulationError>> {
    sweep_with(&|w| mean_forward_momentum(s, w), omegas, on_done)
}

/// [`sweep`] of any point function (e.g. [`mechanical_forward_momentum`]).
pub fn sweep_with(
    point: &(dyn Fn(f64) -> Result<SweepPoint, SimulationError> + Sync),
    omegas: &[f64],
    on_done: &(dyn Fn(Finished<'_>) + Sync),
) -> Vec<Result<SweepPoint, SimulationError>> {
    let one = |(i, &w): (usize, &f64)| {
        let r = point(w);
        on_done((i, &r));
        r
    };
    #[cfg(feature = "rayon")]
    return omegas.par_iter().enumerate().map(one).collect();
    #[cfg(not(feature = "rayon"))]
    return omegas.iter().enumerate().map(one).collect();
}
