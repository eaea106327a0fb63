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
    BeanieParams, Beanies, DriveLaw, PlatformDrive, PlatformLaw, Request, SimulationError, simulate_one,
};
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
    let period = std::f64::consts::TAU / omega;
    let window = 3.0 * period;
    if !(omega > 0.0 && omega.is_finite()) {
        return Err(SimulationError::Frequencies {
            reason: format!("the frequency must be positive and finite, got {omega:?}"),
        });
    }
    if window > s.t_end {
        return Err(SimulationError::Times {
            reason: format!(
                "T = {} is shorter than three forcing periods (3·2π/ω = {window}) at ω = {omega}",
                s.t_end
            ),
        });
    }
    let n = 3 * WINDOW_SAMPLES_PER_PERIOD;
    let t0 = s.t_end - window;
    let times = crate::ode::linspace(t0, s.t_end, n + 1);
    let q0 = SVector::<f64, 6>::new(0.0, 0.0, s.initial.0, s.initial.1, 0.0, 0.0);
    let law = if s.velocity_law {
        DriveLaw::RotatedSineVelocity
    } else {
        DriveLaw::RotatedSine
    };
    let drive = PlatformDrive::<1>::new(law, s.amplitude, omega, 0)?;
    let req = Request {
        q0,
        q_dot0: SVector::zeros(),
        t_end: s.t_end,
        times,
        ode: s.ode,
    };
    let sim = simulate_one(&sys, &PlatformLaw::Driven(drive), &req)?;
    // Simpson's rule on the n (even) intervals of the n + 1 samples
    let h = window / n as f64;
    let mut acc = 0.0;
    let mut count = 0;
    for (k, x) in sim.samples.iter().enumerate() {
        let j = x.momenta.first().map_or(f64::NAN, |m| m.j_lt);
        let weight = if k == 0 || k == n {
            1.0
        } else if k % 2 == 1 {
            4.0
        } else {
            2.0
        };
        acc += weight * j;
        count += 1;
    }
    if count != n + 1 || !acc.is_finite() {
        return Err(SimulationError::NotRepresentable {
            quantity: "mean forward momentum",
            t: s.t_end,
        });
    }
    Ok(SweepPoint {
        omega,
        mean_j_lt: acc * h / 3.0 / window,
        rhs_evals: sim.stats.rhs_evals,
    })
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
    let one = |(i, &w): (usize, &f64)| {
        let r = mean_forward_momentum(s, w);
        on_done((i, &r));
        r
    };
    #[cfg(feature = "rayon")]
    return omegas.par_iter().enumerate().map(one).collect();
    #[cfg(not(feature = "rayon"))]
    return omegas.iter().enumerate().map(one).collect();
}
