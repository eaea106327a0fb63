//! Figures of the Chaplygin beanie on a platform.

// Indexing cannot panic here: the runs and samples this module builds have the fixed sizes it indexes (one or two beanies, N = 6 or 10).
#![allow(clippy::indexing_slicing)]

use super::{Caption, FigureError, Table, columns_table};
use crate::analysis::frequency::{Sweep, SweepPoint, frequencies, sweep};
use crate::analysis::stability::{Stability, stability};
use crate::ode::OdeOptions;
use crate::system::beanie::{
    BeanieParams, Beanies, DriveLaw, PlatformDrive, PlatformLaw, Request, Sample, simulate_one, simulate_two,
};
use nalgebra::SVector;
use std::f64::consts::{FRAC_PI_4, PI};

fn opts() -> OdeOptions {
    OdeOptions::with_tolerances(1e-10, 1e-12)
}

fn grid_times(t_end: f64, dt: f64) -> Vec<f64> {
    let n = (t_end / dt).round() as usize;
    (0..=n).map(|k| if k == n { t_end } else { dt * k as f64 }).collect()
}

/// The passive run of Figs. beanieplattraj and momentumplot.
#[derive(Debug, Clone)]
pub struct PassiveRun {
    /// Parameters (unit), platform mass 1.
    pub params: BeanieParams,
    /// Initial heading and rotor angle.
    pub initial: (f64, f64),
    /// The samples.
    pub samples: Vec<Sample>,
    /// The stability analysis at `φ0`.
    pub stability: Stability,
    /// Largest relative energy drift.
    pub energy_drift: f64,
    /// Largest total linear momentum (it starts at zero).
    pub momentum_drift: f64,
    /// Largest constraint residual `|−ẋ sin θ + ẏ cos θ − aθ̇|` at the samples.
    pub constraint_residual: f64,
    /// Decay rate of the rotor oscillation fitted to its late peaks.
    pub fitted_decay: f64,
}

/// The passive beanie started at rest at `θ0 = −π/4` with `φ0 = π` (the paper's run), for 60 s.
///
/// # Errors
/// [`FigureError`] when the simulation or the stability analysis fails.
pub fn passive_run() -> Result<PassiveRun, FigureError> {
    let params = BeanieParams::default();
    let sys = Beanies::new([params], 1.0)?;
    let initial = (-FRAC_PI_4, PI);
    let mut q0 = SVector::<f64, 6>::zeros();
    q0[2] = initial.0;
    q0[3] = initial.1;
    let t_end = 60.0;
    let req = Request {
        q0,
        q_dot0: SVector::zeros(),
        t_end,
        times: grid_times(t_end, 0.02),
        ode: OdeOptions::with_tolerances(1e-12, 1e-14),
    };
    let sim = simulate_one(&sys, &PlatformLaw::Passive, &req)?;
    let e0 = sim.samples[0].energy;
    let mut energy_drift = 0.0f64;
    let mut momentum_drift = 0.0f64;
    let mut constraint_residual = 0.0f64;
    for s in &sim.samples {
        energy_drift = energy_drift.max((s.energy - e0).abs() / e0);
        let qd = SVector::<f64, 6>::from_fn(|i, _| s.state[6 + i]);
        let p = sys.linear_momentum(&qd);
        momentum_drift = momentum_drift.max(p[0].abs()).max(p[1].abs());
        let (sn, cs) = s.state[2].sin_cos();
        constraint_residual =
            constraint_residual.max((-s.state[6] * sn + s.state[7] * cs - params.a * s.state[8]).abs());
    }
    Ok(PassiveRun {
        params,
        initial,
        stability: stability(&params, 1.0, initial.1)?,
        fitted_decay: decay_rate(&sim.samples, 15.0, 45.0).ok_or(FigureError::NoData {
            what: "rotor-angle peaks between t = 15 and 45",
        })?,
        samples: sim.samples,
        energy_drift,
        momentum_drift,
        constraint_residual,
    })
}

/// The exponential rate fitted to the local maxima of |φ| for `t` in `[t0, t1]` (least squares
/// on `log |φ|`).
fn decay_rate(samples: &[Sample], t0: f64, t1: f64) -> Option<f64> {
    let phi: Vec<(f64, f64)> = samples.iter().map(|s| (s.t, s.state[3].abs())).collect();
    let mut pts = Vec::new();
    for w in phi.windows(3) {
        if w[1].0 >= t0 && w[1].0 <= t1 && w[1].1 > w[0].1 && w[1].1 >= w[2].1 && w[1].1 > 0.0 {
            pts.push((w[1].0, w[1].1.ln()));
        }
    }
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let (mt, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (t, y) in &pts {
        sxy += (t - mt) * (y - my);
        sxx += (t - mt).powi(2);
    }
    let rate = sxy / sxx;
    rate.is_finite().then_some(rate)
}

fn sample_table(name: &str, samples: &[Sample]) -> Table {
    let col = |f: &dyn Fn(&Sample) -> f64| samples.iter().map(f).collect::<Vec<f64>>();
    columns_table(
        name,
        &[
            ("t", col(&|s| s.t)),
            ("x", col(&|s| s.state[0])),
            ("y", col(&|s| s.state[1])),
            ("theta", col(&|s| s.state[2])),
            ("phi", col(&|s| s.state[3])),
            ("x_p", col(&|s| s.state[4])),
            ("y_p", col(&|s| s.state[5])),
            ("J_LT", col(&|s| s.momenta[0].j_lt)),
            ("J_RW", col(&|s| s.momenta[0].j_rw)),
            ("J_X", col(&|s| s.momenta[0].j_x)),
            ("J_Y", col(&|s| s.momenta[0].j_y)),
            ("energy", col(&|s| s.energy)),
        ],
    )
}

impl PassiveRun {
    /// Data tables.
    pub fn tables(&self, name: &str) -> Vec<Table> {
        vec![sample_table(name, &self.samples)]
    }

    fn last(&self) -> &Sample {
        self.samples.last().expect("a simulation has samples")
    }

    /// Fig. beanieplattraj.
    pub fn trajectory_caption(&self) -> Caption {
        let l = self.last();
        Caption {
            label: "beanieplattraj".into(),
            title: "Trajectory of a passive Chaplygin beanie (blue, inertial centre of mass) atop a free platform (red), started at rest with θ0 = −π/4, φ0 = π, unit parameters".into(),
            claim: "The beanie settles onto a stable straight trajectory; the platform moves the opposite way.".into(),
            finding: format!(
                "Over 60 s the heading settles at θ = {:.4} (drift |θ̇| = {:.1e} at the end), J_LT → {:.6} against |φ0|√(kmM/(m+M)) = {:.6}; the platform recoils opposite to the beanie (total linear momentum stays at {:.1e}, energy drift {:.1e}, wheel-constraint residual {:.1e}).",
                l.state[2],
                l.state[8].abs(),
                l.momenta[0].j_lt,
                self.stability.j_lt_inf,
                self.momentum_drift,
                self.energy_drift,
                self.constraint_residual
            ),
        }
    }

    /// Fig. momentumplot.
    pub fn momentum_caption(&self) -> Caption {
        let l = self.last();
        let s = &self.stability;
        let slowest = s.eigenvalues.iter().map(|e| e[0]).fold(f64::NEG_INFINITY, f64::max);
        Caption {
            label: "momentumplot".into(),
            title: "Rotational momentum about the rear wheel J_RW, longitudinal translational momentum J_LT, and the rotor angle φ of the passive run".into(),
            claim: "Proposition 1: J_LT approaches a positive constant while J_RW, φ and φ̇ decay exponentially to zero; the proof rests on Descartes' rule of signs for the cubic.".into(),
            finding: format!(
                "J_LT(60) = {:.8} vs the energy-balance limit {:.8}; J_RW(60) = {:.1e}, φ(60) = {:.1e}. Linearisation at r_c = {:.5} (corrected constants): eigenvalues {}; characteristic polynomial p³ + {:.4} p² + {:.4} p + {:.4}; Routh–Hurwitz {} (c2 c1 − c0 = {:.4} = −ν0ν1ν3 r_c). Descartes' rule alone does not establish negative real parts (the roots are a real one and a complex pair); Routh–Hurwitz does. The rotor oscillation's peaks decay at {:.4}/s, against the slowest linear rate {:.4}/s.",
                l.momenta[0].j_lt,
                s.j_lt_inf,
                l.momenta[0].j_rw,
                l.state[3],
                s.r_c,
                s.eigenvalues.iter().map(|e| format!("{:.4}{:+.4}i", e[0], e[1])).collect::<Vec<_>>().join(", "),
                s.char_poly[1],
                s.char_poly[2],
                s.char_poly[3],
                if s.routh_hurwitz { "satisfied" } else { "violated" },
                s.hurwitz_determinant,
                self.fitted_decay,
                slowest
            ),
        }
    }
}

/// A frequency response and its band.
#[derive(Debug, Clone)]
pub struct Response {
    /// Short name of the parameter set.
    pub label: String,
    /// Parameters.
    pub params: BeanieParams,
    /// `ω_nat`.
    pub omega_nat: f64,
    /// `ω_mod`.
    pub omega_mod: f64,
    /// The points.
    pub points: Vec<SweepPoint>,
}

/// The sweep settings of the frequency-response figures: `A = 1`, `T = 300`, start at rest.
pub const SWEEP_T: f64 = 300.0;

fn response(label: &str, params: BeanieParams, hi: f64) -> Result<Response, FigureError> {
    let s = Sweep {
        beanie: params,
        platform_mass: 1.0,
        amplitude: 1.0,
        t_end: SWEEP_T,
        initial: (0.0, 0.0),
        ode: OdeOptions::with_tolerances(1e-8, 1e-10),
        velocity_law: false,
    };
    let om = frequencies(0.3, hi, 100)?;
    let points = sweep(&s, &om, &|_| {}).into_iter().collect::<Result<Vec<_>, _>>()?;
    Ok(Response {
        label: label.to_string(),
        params,
        omega_nat: params.omega_nat(),
        omega_mod: params.omega_mod(),
        points,
    })
}

impl Response {
    /// Mean of `mean_J_LT` inside and outside the band, and the frequency of the maximum.
    pub fn summary(&self) -> (f64, f64, f64) {
        let (mut si, mut ni, mut so, mut no) = (0.0, 0, 0.0, 0);
        let mut best = (f64::NEG_INFINITY, 0.0);
        for p in &self.points {
            if p.omega >= self.omega_nat && p.omega <= self.omega_mod {
                si += p.mean_j_lt;
                ni += 1;
            } else {
                so += p.mean_j_lt;
                no += 1;
            }
            if p.mean_j_lt > best.0 {
                best = (p.mean_j_lt, p.omega);
            }
        }
        (si / ni.max(1) as f64, so / no.max(1) as f64, best.1)
    }

    fn describe(&self) -> String {
        let (inside, outside, peak) = self.summary();
        format!(
            "{}: ω_nat = {:.4}, ω_mod = {:.4}; mean J_LT averages {:.3} inside the band and {:.3} outside, peak at ω = {:.3}",
            self.label, self.omega_nat, self.omega_mod, inside, outside, peak
        )
    }

    fn table(&self, name: &str) -> Table {
        columns_table(
            name,
            &[
                ("omega", self.points.iter().map(|p| p.omega).collect()),
                ("mean_J_LT", self.points.iter().map(|p| p.mean_j_lt).collect()),
            ],
        )
    }
}

/// Figs. frequencyresponse (one response) and frequencyresponse2 (parameter variations).
#[derive(Debug, Clone)]
pub struct FrequencyResponses {
    /// The responses.
    pub responses: Vec<Response>,
}

/// Fig. frequencyresponse: unit parameters.
///
/// # Errors
/// [`FigureError`] when a simulation fails.
pub fn frequency_response() -> Result<FrequencyResponses, FigureError> {
    Ok(FrequencyResponses {
        responses: vec![response("m = B = C = k = a = 1", BeanieParams::default(), 2.0)?],
    })
}

/// Fig. frequencyresponse2: the variations `C = 0.5`, `k = 2` and `B = 0.5` (others 1), swept
/// over `[0.3, 2.5]` so that every band is inside the range.
///
/// # Errors
/// [`FigureError`] when a simulation fails.
pub fn frequency_response2() -> Result<FrequencyResponses, FigureError> {
    let base = BeanieParams::default();
    Ok(FrequencyResponses {
        responses: vec![
            response("C = 0.5", BeanieParams { c: 0.5, ..base }, 2.5)?,
            response("k = 2", BeanieParams { k: 2.0, ..base }, 2.5)?,
            response("B = 0.5", BeanieParams { b: 0.5, ..base }, 2.5)?,
        ],
    })
}

impl FrequencyResponses {
    /// Data tables.
    pub fn tables(&self, label: &str) -> Vec<Table> {
        self.responses
            .iter()
            .enumerate()
            .map(|(k, r)| {
                r.table(&if self.responses.len() == 1 {
                    label.to_string()
                } else {
                    format!("{label}-{}", k + 1)
                })
            })
            .collect()
    }

    /// Claim and finding.
    pub fn caption(&self, label: &str) -> Caption {
        let desc: Vec<String> = self.responses.iter().map(|r| r.describe()).collect();
        Caption {
            label: label.into(),
            title: if self.responses.len() == 1 {
                "Frequency response of a passive Chaplygin beanie under platform actuation (x_p, y_p) = Rot(θ)(0, A sin ωt), unit parameters".into()
            } else {
                "Frequency responses of a Chaplygin beanie for parameter variations (C = 0.5, k = 2, B = 0.5; the paper shows two combinations)".into()
            },
            claim: "The rotor's natural frequency ω_nat = √(k/B) and the free-space modal frequency ω_mod = √(k(B+C)/(BC)) bound a region of high mean forward momentum J_LT (final three periods).".into(),
            finding: format!(
                "A = 1, T = {SWEEP_T} (the paper does not state T; the metric depends on it, since J_LT keeps growing inside the band, roughly like t^(1/3), rather than settling on a limit cycle), 100 frequencies in [0.3, {}], each from rest relative to the platform with θ0 = φ0 = 0. {}.",
                self.responses.iter().map(|r| r.points.last().map_or(0.0, |p| p.omega)).fold(0.0, f64::max),
                desc.join("; ")
            ),
        }
    }
}

/// One heading history.
#[derive(Debug, Clone)]
pub struct HeadingRun {
    /// Platform frequency.
    pub omega: f64,
    /// `(t, θ)`.
    pub heading: Vec<(f64, f64)>,
    /// `(t, x, y)`: position relative to the platform.
    pub path: Vec<(f64, f64, f64)>,
    /// Mean heading rate over the final 50 s.
    pub final_rate: f64,
    /// Peak-to-peak heading over the final three periods.
    pub final_swing: f64,
    /// Distance from the start at the end.
    pub distance: f64,
    /// Mean J_LT per forcing period.
    pub period_means: Vec<(f64, f64)>,
}

fn driven_run(params: BeanieParams, omega: f64, t_end: f64) -> Result<HeadingRun, FigureError> {
    let sys = Beanies::new([params], 1.0)?;
    let req = Request {
        q0: SVector::zeros(),
        q_dot0: SVector::zeros(),
        t_end,
        times: grid_times(t_end, 0.05),
        ode: opts(),
    };
    let law = PlatformLaw::Driven(PlatformDrive::new(DriveLaw::RotatedSine, 1.0, omega, 0)?);
    let sim = simulate_one(&sys, &law, &req)?;
    Ok(summarise(&sim.samples, 0, omega, t_end))
}

fn summarise(samples: &[Sample], beanie: usize, omega: f64, t_end: f64) -> HeadingRun {
    let o = 4 * beanie;
    let heading: Vec<(f64, f64)> = samples.iter().map(|s| (s.t, s.state[o + 2])).collect();
    let path: Vec<(f64, f64, f64)> = samples.iter().map(|s| (s.t, s.state[o], s.state[o + 1])).collect();
    let period = std::f64::consts::TAU / omega;
    let tail: Vec<&(f64, f64)> = heading.iter().filter(|h| h.0 >= t_end - 50.0).collect();
    let final_rate = match (tail.first(), tail.last()) {
        (Some(a), Some(b)) if b.0 > a.0 => (b.1 - a.1) / (b.0 - a.0),
        _ => 0.0,
    };
    let window: Vec<f64> = heading
        .iter()
        .filter(|h| h.0 >= t_end - 3.0 * period)
        .map(|h| h.1)
        .collect();
    let final_swing =
        window.iter().fold(f64::NEG_INFINITY, |m, v| m.max(*v)) - window.iter().fold(f64::INFINITY, |m, v| m.min(*v));
    let last = path.last().copied().unwrap_or((0.0, 0.0, 0.0));
    let mut period_means = Vec::new();
    let mut acc = (0.0, 0usize, 0.0);
    for s in samples {
        let k = (s.t / period).floor();
        if k > acc.2 && acc.1 > 0 {
            period_means.push(((acc.2 + 0.5) * period, acc.0 / acc.1 as f64));
            acc = (0.0, 0, k);
        }
        acc.0 += s.momenta[beanie].j_lt;
        acc.1 += 1;
        acc.2 = k;
    }
    HeadingRun {
        omega,
        heading,
        path,
        final_rate,
        final_swing,
        distance: last.1.hypot(last.2),
        period_means,
    }
}

/// Fig. headinganalysis: headings for frequencies inside and outside `[ω_nat, ω_mod]`.
#[derive(Debug, Clone)]
pub struct HeadingAnalysis {
    /// Runs inside the band.
    pub inside: Vec<HeadingRun>,
    /// A run below `ω_nat`.
    pub below: HeadingRun,
    /// A run above `ω_mod`.
    pub above: HeadingRun,
    /// `(ω_nat, ω_mod)`.
    pub band: (f64, f64),
}

/// Computes Fig. headinganalysis (unit parameters, T = 300).
///
/// # Errors
/// [`FigureError`] when a simulation fails.
pub fn heading_analysis() -> Result<HeadingAnalysis, FigureError> {
    let p = BeanieParams::default();
    let (lo, hi) = (p.omega_nat(), p.omega_mod());
    let inside = (0..5)
        .map(|k| driven_run(p, lo + (hi - lo) * (k as f64 + 0.5) / 5.0, SWEEP_T))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(HeadingAnalysis {
        inside,
        below: driven_run(p, 0.7, SWEEP_T)?,
        above: driven_run(p, 1.8, SWEEP_T)?,
        band: (lo, hi),
    })
}

fn heading_table(name: &str, runs: &[&HeadingRun]) -> Table {
    let mut cols = vec![("t", runs[0].heading.iter().map(|h| h.0).collect::<Vec<f64>>())];
    let names: Vec<String> = runs.iter().map(|r| format!("theta_omega_{:.4}", r.omega)).collect();
    for (r, n) in runs.iter().zip(&names) {
        cols.push((n.as_str(), r.heading.iter().map(|h| h.1).collect()));
    }
    columns_table(name, &cols)
}

impl HeadingAnalysis {
    /// Data tables.
    pub fn tables(&self) -> Vec<Table> {
        let mut runs: Vec<&HeadingRun> = self.inside.iter().collect();
        runs.push(&self.below);
        runs.push(&self.above);
        vec![heading_table("headinganalysis", &runs)]
    }

    /// Claim and finding.
    pub fn caption(&self) -> Caption {
        let inside: Vec<String> = self
            .inside
            .iter()
            .map(|r| {
                format!(
                    "ω = {:.3}: swing {:.3} rad, drift {:.1e} rad/s",
                    r.omega, r.final_swing, r.final_rate
                )
            })
            .collect();
        Caption {
            label: "headinganalysis".into(),
            title: "Heading θ(t) of a Chaplygin beanie for platform frequencies inside (blue family) and outside (red: ω < ω_nat, green: ω > ω_mod) the band [ω_nat, ω_mod]".into(),
            claim: "Inside the band the heading settles into stable oscillations about a fixed heading; outside it behaves differently.".into(),
            finding: format!(
                "Unit parameters, A = 1, T = {SWEEP_T}, band [{:.4}, {:.4}]. Inside: {}. Below (ω = {:.2}): swing {:.3} rad, drift {:.1e} rad/s, distance travelled {:.3}; above (ω = {:.2}): swing {:.3} rad, drift {:.1e} rad/s, distance {:.3}. Inside-band runs travel {} from their start.",
                self.band.0,
                self.band.1,
                inside.join("; "),
                self.below.omega,
                self.below.final_swing,
                self.below.final_rate,
                self.below.distance,
                self.above.omega,
                self.above.final_swing,
                self.above.final_rate,
                self.above.distance,
                self.inside.iter().map(|r| format!("{:.1}", r.distance)).collect::<Vec<_>>().join(", ")
            ),
        }
    }
}

/// Fig. trajectories: one run inside and one outside the band.
#[derive(Debug, Clone)]
pub struct Trajectories {
    /// Inside the band.
    pub inside: HeadingRun,
    /// Outside the band.
    pub outside: HeadingRun,
}

/// Computes Fig. trajectories (ω = 1.2 inside, ω = 0.7 outside; T = 300).
///
/// # Errors
/// [`FigureError`] when a simulation fails.
pub fn trajectories() -> Result<Trajectories, FigureError> {
    let p = BeanieParams::default();
    Ok(Trajectories {
        inside: driven_run(p, 1.2, SWEEP_T)?,
        outside: driven_run(p, 0.7, SWEEP_T)?,
    })
}

fn path_table(name: &str, runs: &[(&str, &HeadingRun)]) -> Table {
    let mut cols = vec![("t", runs[0].1.path.iter().map(|p| p.0).collect::<Vec<f64>>())];
    let names: Vec<(String, String)> = runs.iter().map(|(n, _)| (format!("x_{n}"), format!("y_{n}"))).collect();
    for ((_, r), (nx, ny)) in runs.iter().zip(&names) {
        cols.push((nx.as_str(), r.path.iter().map(|p| p.1).collect()));
        cols.push((ny.as_str(), r.path.iter().map(|p| p.2).collect()));
    }
    columns_table(name, &cols)
}

impl Trajectories {
    /// Data tables.
    pub fn tables(&self) -> Vec<Table> {
        vec![path_table(
            "trajectories",
            &[("inside", &self.inside), ("outside", &self.outside)],
        )]
    }

    /// Claim and finding.
    pub fn caption(&self) -> Caption {
        Caption {
            label: "trajectories".into(),
            title: "Trajectories on the platform for actuation inside (blue, ω = 1.2) and outside (red, ω = 0.7) the band [ω_nat, ω_mod]".into(),
            claim: "Inside the band the beanie disperses from its initial position and undulates stably along a heading; outside it stays within some neighbourhood of its initial position.".into(),
            finding: format!(
                "Unit parameters, A = 1, T = {SWEEP_T}: inside, the beanie ends {:.2} from its start with heading drift {:.1e} rad/s (a stable undulation); outside, it ends {:.2} from its start.",
                self.inside.distance, self.inside.final_rate, self.outside.distance
            ),
        }
    }
}

/// Fig. twoBeaniesOnAPlatform.
#[derive(Debug, Clone)]
pub struct TwoBeanies {
    /// Beanie 1 (the platform follows its heading).
    pub first: HeadingRun,
    /// Beanie 2.
    pub second: HeadingRun,
    /// Platform frequency.
    pub omega: f64,
    /// Beanie 2's initial heading.
    pub heading2: f64,
}

/// Computes Fig. twoBeaniesOnAPlatform: two unit beanies, beanie 2 starting at heading π/2,
/// platform following beanie 1 at ω = 0.7 < ω_nat, T = 300.
///
/// # Errors
/// [`FigureError`] when a simulation fails.
pub fn two_beanies() -> Result<TwoBeanies, FigureError> {
    let p = BeanieParams::default();
    let sys = Beanies::new([p, p], 1.0)?;
    let omega = 0.7;
    let heading2 = std::f64::consts::FRAC_PI_2;
    let mut q0 = SVector::<f64, 10>::zeros();
    q0[4] = 3.0; // beanie 2 starts 3 units to the side
    q0[6] = heading2;
    let req = Request {
        q0,
        q_dot0: SVector::zeros(),
        t_end: SWEEP_T,
        times: grid_times(SWEEP_T, 0.05),
        ode: opts(),
    };
    let law = PlatformLaw::Driven(PlatformDrive::new(DriveLaw::RotatedSine, 1.0, omega, 0)?);
    let sim = simulate_two(&sys, &law, &req)?;
    let mut second = summarise(&sim.samples, 1, omega, SWEEP_T);
    let start = (3.0, 0.0);
    second.distance = second
        .path
        .last()
        .map(|p| (p.1 - start.0).hypot(p.2 - start.1))
        .unwrap_or(0.0);
    Ok(TwoBeanies {
        first: summarise(&sim.samples, 0, omega, SWEEP_T),
        second,
        omega,
        heading2,
    })
}

impl TwoBeanies {
    /// Data tables.
    pub fn tables(&self) -> Vec<Table> {
        vec![path_table(
            "twoBeaniesOnAPlatform",
            &[("beanie1", &self.first), ("beanie2", &self.second)],
        )]
    }

    /// Claim and finding.
    pub fn caption(&self) -> Caption {
        Caption {
            label: "twoBeaniesOnAPlatform".into(),
            title: "Two passive beanies on one platform actuated to follow beanie 1 at a frequency below its rotor's natural frequency (blue: beanie 1, red: beanie 2)".into(),
            claim: "Beanie 1 stays within a neighbourhood of its initial position; beanie 2 is not controlled and, in this example, appears to locomote away.".into(),
            finding: format!(
                "ω = {}, A = 1, T = {SWEEP_T}, beanie 2 starting at heading {:.4} three units away: beanie 1 ends {:.2} from its start, beanie 2 {:.2} from its start (heading drifts {:.1e} and {:.1e} rad/s). The platform follows beanie 1 only, so beanie 2's fate depends on its own heading.",
                self.omega, self.heading2, self.first.distance, self.second.distance, self.first.final_rate, self.second.final_rate
            ),
        }
    }
}

/// Fig. trajectoryabovemodal: a long run with `C = 0.5`.
#[derive(Debug, Clone)]
pub struct AboveModal {
    /// The run.
    pub run: HeadingRun,
    /// Direction reversals of the per-period mean `J_LT`.
    pub reversals: usize,
    /// `(ω_nat, ω_mod)` for `C = 0.5`.
    pub band: (f64, f64),
}

/// Computes Fig. trajectoryabovemodal: `C = 0.5`, `m = B = k = 1`, ω = 0.98, T = 500.
///
/// # Errors
/// [`FigureError`] when a simulation fails.
pub fn above_modal() -> Result<AboveModal, FigureError> {
    let p = BeanieParams {
        c: 0.5,
        ..BeanieParams::default()
    };
    let run = driven_run(p, 0.98, 500.0)?;
    let mut reversals = 0;
    let significant: Vec<f64> = run
        .period_means
        .iter()
        .map(|m| m.1)
        .filter(|v| v.abs() > 0.05)
        .collect();
    for w in significant.windows(2) {
        if w[0].signum() != w[1].signum() {
            reversals += 1;
        }
    }
    Ok(AboveModal {
        run,
        reversals,
        band: (p.omega_nat(), p.omega_mod()),
    })
}

impl AboveModal {
    /// Data tables.
    pub fn tables(&self) -> Vec<Table> {
        vec![
            path_table("trajectoryabovemodal", &[("beanie", &self.run)]),
            columns_table(
                "trajectoryabovemodal-period-means",
                &[
                    ("t", self.run.period_means.iter().map(|m| m.0).collect()),
                    ("mean_J_LT", self.run.period_means.iter().map(|m| m.1).collect()),
                ],
            ),
        ]
    }

    /// Claim and finding.
    pub fn caption(&self) -> Caption {
        Caption {
            label: "trajectoryabovemodal".into(),
            title: "Trajectory for platform actuation with C = 0.5, m = B = k = 1 over 500 s".into(),
            claim: "The robot locomotes away along some heading, reverses direction, locomotes again, switches heading and repeats: fast locomotion, slow switching (multi-scale dynamics). The label says \"above modal\" while the caption says ω < ω_mod.".into(),
            finding: format!(
                "ω = {} (band [{:.3}, {:.3}] for C = 0.5, so below ω_nat — the label/caption mismatch is the paper's; the reversal behaviour appears below ω_nat and just above ω_mod). Over T = 500 the per-period mean of J_LT changes sign {} times (direction reversals), and the beanie ends {:.2} from its start.",
                self.run.omega, self.band.0, self.band.1, self.reversals, self.run.distance
            ),
        }
    }
}
