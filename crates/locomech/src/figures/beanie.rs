//! Figures of the Chaplygin beanie on a platform.

// Indexing cannot panic here: the runs and samples this module builds have the fixed sizes it indexes (one or two beanies, N = 6 or 10).
#![allow(clippy::indexing_slicing)]

use super::{Check, Detail, Figure, FigureError, Table, columns_table, number};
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

/// The parameters of the passive run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassiveParams {
    /// The beanie.
    pub beanie: BeanieParams,
    /// Platform mass.
    pub platform_mass: f64,
    /// Initial heading `θ0` and rotor angle `φ0`.
    pub initial: (f64, f64),
    /// Duration.
    pub t_end: f64,
}

impl Default for PassiveParams {
    /// The paper's run: unit parameters, `θ0 = −π/4`, `φ0 = π`, at rest, 60 s.
    fn default() -> Self {
        Self {
            beanie: BeanieParams::default(),
            platform_mass: 1.0,
            initial: (-FRAC_PI_4, PI),
            t_end: 60.0,
        }
    }
}

/// The passive run of Figs. beanieplattraj and momentumplot.
#[derive(Debug, Clone)]
pub struct PassiveRun {
    /// The run's parameters.
    pub setup: PassiveParams,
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

/// The passive beanie started at rest (the paper's run: [`PassiveParams::default`]).
///
/// # Errors
/// [`FigureError`] when the simulation or the stability analysis fails.
pub fn passive_run(setup: &PassiveParams) -> Result<PassiveRun, FigureError> {
    let params = setup.beanie;
    let sys = Beanies::new([params], setup.platform_mass)?;
    let initial = setup.initial;
    let mut q0 = SVector::<f64, 6>::zeros();
    q0[2] = initial.0;
    q0[3] = initial.1;
    let t_end = setup.t_end;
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
        setup: *setup,
        params,
        initial,
        stability: stability(&params, setup.platform_mass, initial.1)?,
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

    fn last(&self) -> Option<&Sample> {
        self.samples.last()
    }

    /// Inertial displacements of the beanie's centre of mass and of the platform over the run.
    pub fn displacements(&self) -> ([f64; 2], [f64; 2]) {
        let at = |s: &Sample| {
            (
                [s.state[0] + s.state[4], s.state[1] + s.state[5]],
                [s.state[4], s.state[5]],
            )
        };
        match (self.samples.first(), self.samples.last()) {
            (Some(a), Some(b)) => {
                let ((b0, p0), (b1, p1)) = (at(a), at(b));
                ([b1[0] - b0[0], b1[1] - b0[1]], [p1[0] - p0[0], p1[1] - p0[1]])
            }
            _ => ([f64::NAN; 2], [f64::NAN; 2]),
        }
    }

    /// The time after which `|θ̇|` stays below `rate`.
    pub fn settling_time(&self, rate: f64) -> f64 {
        self.samples
            .iter()
            .rev()
            .find(|s| s.state[8].abs() >= rate)
            .map_or(0.0, |s| s.t)
    }

    fn accuracy(&self) -> Vec<Check> {
        vec![Check::finding(
            "conservation",
            "energy (relative), total linear momentum and the wheel constraint are kept to 1e-9",
            self.energy_drift < 1e-9 && self.momentum_drift < 1e-9 && self.constraint_residual < 1e-9,
            &[
                ("energy drift", self.energy_drift),
                ("momentum", self.momentum_drift),
                ("constraint residual", self.constraint_residual),
            ],
        )]
    }
}

/// Fig. beanieplattraj: the passive run's trajectory.
#[derive(Debug, Clone)]
pub struct BeaniePlatTraj(pub PassiveRun);

/// Fig. momentumplot: the passive run's momenta.
#[derive(Debug, Clone)]
pub struct MomentumPlot(pub PassiveRun);

impl Figure for BeaniePlatTraj {
    type Params = PassiveParams;
    const LABEL: &'static str = "beanieplattraj";

    fn params(_: Detail) -> Result<PassiveParams, FigureError> {
        Ok(PassiveParams::default())
    }

    fn compute(p: &PassiveParams) -> Result<Self, FigureError> {
        passive_run(p).map(Self)
    }

    fn parameters(&self) -> &PassiveParams {
        &self.0.setup
    }

    fn title(&self) -> String {
        "Trajectory of a passive Chaplygin beanie (blue, inertial centre of mass) atop a free platform (red), started at rest with θ0 = −π/4, φ0 = π, unit parameters".into()
    }

    fn claim(&self) -> String {
        "The beanie settles onto a stable straight trajectory; the platform moves the opposite way.".into()
    }

    fn notes(&self) -> String {
        let r = &self.0;
        let th = r.last().map_or(f64::NAN, |l| l.state[2]);
        let (b, p) = r.displacements();
        format!(
            "Over {} s the heading settles at θ = {}; |θ̇| stays below 1e-3 rad/s after t = {} s. The beanie's centre of mass moves by ({}, {}), the platform by ({}, {}).",
            r.setup.t_end,
            number(th),
            number(r.settling_time(1e-3)),
            number(b[0]),
            number(b[1]),
            number(p[0]),
            number(p[1])
        )
    }

    fn checks(&self) -> Vec<Check> {
        let r = &self.0;
        let rate = r.last().map_or(f64::INFINITY, |l| l.state[8].abs());
        let (b, p) = r.displacements();
        let cos = (b[0] * p[0] + b[1] * p[1]) / (b[0].hypot(b[1]) * p[0].hypot(p[1]));
        let mut checks = vec![
            Check::claim(
                "settles-on-a-straight-line",
                "the heading settles: |θ̇| at the end below 1e-3 rad/s",
                rate < 1e-3,
                &[("final |θ̇|", rate)],
            ),
            Check::claim(
                "platform-moves-the-opposite-way",
                "the platform's displacement points opposite to the beanie's (cosine of the angle between them below −0.99)",
                cos < -0.99,
                &[("cosine", cos)],
            ),
        ];
        checks.extend(r.accuracy());
        checks
    }

    fn tables(&self) -> Vec<Table> {
        self.0.tables(Self::LABEL)
    }
}

impl Figure for MomentumPlot {
    type Params = PassiveParams;
    const LABEL: &'static str = "momentumplot";

    fn params(_: Detail) -> Result<PassiveParams, FigureError> {
        Ok(PassiveParams::default())
    }

    fn compute(p: &PassiveParams) -> Result<Self, FigureError> {
        passive_run(p).map(Self)
    }

    fn parameters(&self) -> &PassiveParams {
        &self.0.setup
    }

    fn title(&self) -> String {
        "Rotational momentum about the rear wheel J_RW, longitudinal translational momentum J_LT, and the rotor angle φ of the passive run".into()
    }

    fn claim(&self) -> String {
        "Proposition 1: J_LT approaches a positive constant while J_RW, φ and φ̇ decay exponentially to zero; the proof rests on Descartes' rule of signs for the cubic.".into()
    }

    fn notes(&self) -> String {
        let r = &self.0;
        let s = &r.stability;
        format!(
            "Linearisation at r_c = {} (corrected constants): eigenvalues {}; characteristic polynomial p³ + {} p² + {} p + {}; c2 c1 − c0 = {} (= −ν0ν1ν3 r_c). The rotor oscillation's peaks decay at {}/s.",
            number(s.r_c),
            s.eigenvalues
                .iter()
                .map(|e| format!("{}{:+.4}i", number(e[0]), e[1]))
                .collect::<Vec<_>>()
                .join(", "),
            number(s.char_poly[1]),
            number(s.char_poly[2]),
            number(s.char_poly[3]),
            number(s.hurwitz_determinant),
            number(r.fitted_decay),
        )
    }

    fn checks(&self) -> Vec<Check> {
        let r = &self.0;
        let s = &r.stability;
        let (j_lt, j_rw, phi) = r.last().map_or((f64::NAN, f64::NAN, f64::NAN), |l| {
            (l.momenta[0].j_lt, l.momenta[0].j_rw, l.state[3])
        });
        let peak_rw = r.samples.iter().map(|x| x.momenta[0].j_rw.abs()).fold(0.0, f64::max);
        let slowest = s.eigenvalues.iter().map(|e| e[0]).fold(f64::NEG_INFINITY, f64::max);
        let all_real = s.eigenvalues.iter().all(|e| e[1].abs() < 1e-12);
        let mut checks = vec![
            Check::claim(
                "j-lt-approaches-a-positive-constant",
                "J_LT at the end matches the energy-balance limit |φ0|√(kmM/(m+M)) > 0 to 1e-6 (relative)",
                s.j_lt_inf > 0.0 && ((j_lt - s.j_lt_inf) / s.j_lt_inf).abs() < 1e-6,
                &[("J_LT(end)", j_lt), ("limit", s.j_lt_inf)],
            ),
            Check::claim(
                "j-rw-and-phi-decay",
                "J_RW and φ decay: at the end below 1 % of their peak values",
                j_rw.abs() < 0.01 * peak_rw && phi.abs() < 0.01 * r.initial.1.abs(),
                &[
                    ("J_RW(end)", j_rw),
                    ("peak |J_RW|", peak_rw),
                    ("φ(end)", phi),
                    ("φ0", r.initial.1),
                ],
            ),
            Check::claim(
                "descartes-rule-suffices",
                "Descartes' rule of signs settles the sign of every root's real part (it does only when all roots are real)",
                all_real,
                &[(
                    "largest |imaginary part|",
                    s.eigenvalues.iter().map(|e| e[1].abs()).fold(0.0, f64::max),
                )],
            ),
            Check::finding(
                "routh-hurwitz-holds",
                "Routh–Hurwitz: all coefficients positive and c2 c1 − c0 > 0, so every root has a negative real part",
                s.routh_hurwitz && slowest < 0.0,
                &[("c2 c1 − c0", s.hurwitz_determinant), ("slowest real part", slowest)],
            ),
            Check::finding(
                "decay-rate-matches-linearisation",
                "the fitted decay rate of the rotor's peaks matches the slowest linear rate within 5 %",
                ((r.fitted_decay - slowest) / slowest).abs() < 0.05,
                &[("fitted", r.fitted_decay), ("linear", slowest)],
            ),
        ];
        checks.extend(r.accuracy());
        checks
    }

    fn tables(&self) -> Vec<Table> {
        self.0.tables(Self::LABEL)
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

fn response(label: &str, params: BeanieParams, setup: &SweepParams) -> Result<Response, FigureError> {
    let s = Sweep {
        beanie: params,
        platform_mass: 1.0,
        amplitude: 1.0,
        t_end: setup.t_end,
        initial: (0.0, 0.0),
        ode: OdeOptions::with_tolerances(1e-8, 1e-10),
        velocity_law: false,
    };
    let om = frequencies(setup.omega.0, setup.omega.1, setup.count)?;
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
            "{}: ω_nat = {}, ω_mod = {}; mean J_LT averages {} inside the band and {} outside, peak at ω = {}",
            self.label,
            number(self.omega_nat),
            number(self.omega_mod),
            number(inside),
            number(outside),
            number(peak)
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

/// The parameters of a frequency-response figure.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepParams {
    /// The parameter sets, each with its name.
    pub variations: Vec<(String, BeanieParams)>,
    /// The frequency range.
    pub omega: (f64, f64),
    /// Frequencies in the range.
    pub count: usize,
    /// Duration of each run.
    pub t_end: f64,
}

impl SweepParams {
    fn count(detail: Detail) -> usize {
        match detail {
            Detail::Full => 100,
            Detail::Reduced => 24,
        }
    }
}

/// Figs. frequencyresponse (one response) and frequencyresponse2 (parameter variations).
#[derive(Debug, Clone)]
pub struct FrequencyResponses {
    /// The parameters.
    pub setup: SweepParams,
    /// The responses.
    pub responses: Vec<Response>,
}

/// Computes the responses of a frequency-response figure.
///
/// # Errors
/// [`FigureError`] when a simulation fails.
pub fn frequency_responses(p: &SweepParams) -> Result<FrequencyResponses, FigureError> {
    Ok(FrequencyResponses {
        setup: p.clone(),
        responses: p
            .variations
            .iter()
            .map(|(label, params)| response(label, *params, p))
            .collect::<Result<_, _>>()?,
    })
}

/// Fig. frequencyresponse: unit parameters.
#[derive(Debug, Clone)]
pub struct FrequencyResponse(pub FrequencyResponses);

/// Fig. frequencyresponse2: the variations `C = 0.5`, `k = 2` and `B = 0.5` (others 1), swept
/// over `[0.3, 2.5]` so that every band is inside the range.
#[derive(Debug, Clone)]
pub struct FrequencyResponse2(pub FrequencyResponses);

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

    fn claim() -> String {
        "The rotor's natural frequency ω_nat = √(k/B) and the free-space modal frequency ω_mod = √(k(B+C)/(BC)) bound a region of high mean forward momentum J_LT (final three periods).".into()
    }

    fn notes(&self) -> String {
        let desc: Vec<String> = self.responses.iter().map(|r| r.describe()).collect();
        format!(
            "A = 1, T = {} (the paper does not state T; the metric depends on it, since J_LT keeps growing inside the band, roughly like t^(1/3), rather than settling on a limit cycle), {} frequencies in [{}, {}], each from rest relative to the platform with θ0 = φ0 = 0. {}.",
            self.setup.t_end,
            self.setup.count,
            self.setup.omega.0,
            self.setup.omega.1,
            desc.join("; ")
        )
    }

    fn checks(&self) -> Vec<Check> {
        let mut out = Vec::new();
        for r in &self.responses {
            let (inside, outside, peak) = r.summary();
            let name = r.label.replace(" = ", "-").replace(' ', "");
            out.push(Check::claim(
                &format!("peak-inside-the-band-{name}"),
                format!("{}: the largest mean J_LT lies in [ω_nat, ω_mod]", r.label),
                (r.omega_nat..=r.omega_mod).contains(&peak),
                &[("peak ω", peak), ("ω_nat", r.omega_nat), ("ω_mod", r.omega_mod)],
            ));
            out.push(Check::claim(
                &format!("high-inside-the-band-{name}"),
                format!(
                    "{}: mean J_LT inside the band exceeds ten times its magnitude outside",
                    r.label
                ),
                inside > 10.0 * outside.abs(),
                &[("mean inside", inside), ("mean outside", outside)],
            ));
        }
        out
    }
}

/// The [`Figure`] methods both frequency-response figures take from their
/// [`FrequencyResponses`] (they differ only in label, parameters and title).
macro_rules! frequency_response_methods {
    () => {
        fn compute(p: &SweepParams) -> Result<Self, FigureError> {
            frequency_responses(p).map(Self)
        }

        fn parameters(&self) -> &SweepParams {
            &self.0.setup
        }

        fn claim(&self) -> String {
            FrequencyResponses::claim()
        }

        fn notes(&self) -> String {
            self.0.notes()
        }

        fn checks(&self) -> Vec<Check> {
            self.0.checks()
        }

        fn tables(&self) -> Vec<Table> {
            self.0.tables(Self::LABEL)
        }
    };
}

impl Figure for FrequencyResponse {
    type Params = SweepParams;
    const LABEL: &'static str = "frequencyresponse";

    fn params(detail: Detail) -> Result<SweepParams, FigureError> {
        Ok(SweepParams {
            variations: vec![("m = B = C = k = a = 1".into(), BeanieParams::default())],
            omega: (0.3, 2.0),
            count: SweepParams::count(detail),
            t_end: SWEEP_T,
        })
    }

    fn title(&self) -> String {
        "Frequency response of a passive Chaplygin beanie under platform actuation (x_p, y_p) = Rot(θ)(0, A sin ωt), unit parameters".into()
    }

    frequency_response_methods!();
}

impl Figure for FrequencyResponse2 {
    type Params = SweepParams;
    const LABEL: &'static str = "frequencyresponse2";

    fn params(detail: Detail) -> Result<SweepParams, FigureError> {
        let base = BeanieParams::default();
        Ok(SweepParams {
            variations: vec![
                ("C = 0.5".into(), BeanieParams { c: 0.5, ..base }),
                ("k = 2".into(), BeanieParams { k: 2.0, ..base }),
                ("B = 0.5".into(), BeanieParams { b: 0.5, ..base }),
            ],
            omega: (0.3, 2.5),
            count: SweepParams::count(detail),
            t_end: SWEEP_T,
        })
    }

    fn title(&self) -> String {
        "Frequency responses of a Chaplygin beanie for parameter variations (C = 0.5, k = 2, B = 0.5; the paper shows two combinations)".into()
    }

    frequency_response_methods!();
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
    /// The rotor angle `φ` at the same times.
    pub rotor: Vec<f64>,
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
        rotor: samples.iter().map(|s| s.state[o + 3]).collect(),
        heading,
        path,
        final_rate,
        final_swing,
        distance: last.1.hypot(last.2),
        period_means,
    }
}

/// The parameters of the driven-beanie figures: platform frequencies and duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrivenParams {
    /// The beanie.
    pub beanie: BeanieParams,
    /// Platform frequencies: one inside the band (or the number of evenly spaced ones, for
    /// Fig. headinganalysis), one below `ω_nat`, one above `ω_mod`.
    pub omega: (f64, f64, f64),
    /// Duration.
    pub t_end: f64,
}

/// Fig. headinganalysis: headings for frequencies inside and outside `[ω_nat, ω_mod]`.
#[derive(Debug, Clone)]
pub struct HeadingAnalysis {
    /// The parameters.
    pub setup: DrivenParams,
    /// Runs inside the band.
    pub inside: Vec<HeadingRun>,
    /// A run below `ω_nat`.
    pub below: HeadingRun,
    /// A run above `ω_mod`.
    pub above: HeadingRun,
    /// `(ω_nat, ω_mod)`.
    pub band: (f64, f64),
}

/// Computes Fig. headinganalysis: `omega.0` evenly spaced frequencies inside the band and one
/// below and one above it.
///
/// # Errors
/// [`FigureError`] when a simulation fails.
pub fn heading_analysis(setup: &DrivenParams) -> Result<HeadingAnalysis, FigureError> {
    let p = setup.beanie;
    let (lo, hi) = (p.omega_nat(), p.omega_mod());
    let n = setup.omega.0.round().max(1.0) as usize;
    let inside = (0..n)
        .map(|k| driven_run(p, lo + (hi - lo) * (k as f64 + 0.5) / n as f64, setup.t_end))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(HeadingAnalysis {
        setup: *setup,
        inside,
        below: driven_run(p, setup.omega.1, setup.t_end)?,
        above: driven_run(p, setup.omega.2, setup.t_end)?,
        band: (lo, hi),
    })
}

fn heading_table(name: &str, runs: &[&HeadingRun]) -> Table {
    let mut cols = vec![(
        "t",
        runs.first()
            .map_or(Vec::new(), |r| r.heading.iter().map(|h| h.0).collect()),
    )];
    let names: Vec<String> = runs.iter().map(|r| format!("theta_omega_{:.4}", r.omega)).collect();
    for (r, n) in runs.iter().zip(&names) {
        cols.push((n.as_str(), r.heading.iter().map(|h| h.1).collect()));
    }
    columns_table(name, &cols)
}

/// Heading drift (rad/s) below which a heading counts as settled, and above which it counts
/// as turning.
const SETTLED_RATE: f64 = 0.01;
const TURNING_RATE: f64 = 0.1;

impl Figure for HeadingAnalysis {
    type Params = DrivenParams;
    const LABEL: &'static str = "headinganalysis";

    fn params(_: Detail) -> Result<DrivenParams, FigureError> {
        Ok(DrivenParams {
            beanie: BeanieParams::default(),
            omega: (5.0, 0.7, 1.8),
            t_end: SWEEP_T,
        })
    }

    fn compute(p: &DrivenParams) -> Result<Self, FigureError> {
        heading_analysis(p)
    }

    fn parameters(&self) -> &DrivenParams {
        &self.setup
    }

    fn title(&self) -> String {
        "Heading θ(t) of a Chaplygin beanie for platform frequencies inside (blue family) and outside (red: ω < ω_nat, green: ω > ω_mod) the band [ω_nat, ω_mod]".into()
    }

    fn claim(&self) -> String {
        "Inside the band the heading settles into stable oscillations about a fixed heading; outside it behaves differently.".into()
    }

    fn notes(&self) -> String {
        let inside: Vec<String> = self
            .inside
            .iter()
            .map(|r| {
                format!(
                    "ω = {}: swing {} rad, drift {} rad/s, distance {}",
                    number(r.omega),
                    number(r.final_swing),
                    number(r.final_rate),
                    number(r.distance)
                )
            })
            .collect();
        let out = |r: &HeadingRun| {
            format!(
                "ω = {}: swing {} rad, drift {} rad/s, distance {}",
                number(r.omega),
                number(r.final_swing),
                number(r.final_rate),
                number(r.distance)
            )
        };
        format!(
            "Unit parameters, A = 1, T = {}, band [{}, {}]; swing over the final three periods, drift over the final 50 s. Inside: {}. Below: {}; above: {}.",
            self.setup.t_end,
            number(self.band.0),
            number(self.band.1),
            inside.join("; "),
            out(&self.below),
            out(&self.above)
        )
    }

    fn checks(&self) -> Vec<Check> {
        let max_rate = self.inside.iter().map(|r| r.final_rate.abs()).fold(0.0, f64::max);
        let max_swing = self.inside.iter().map(|r| r.final_swing).fold(0.0, f64::max);
        let outside = self.below.final_rate.abs().min(self.above.final_rate.abs());
        vec![
            Check::claim(
                "heading-settles-inside-the-band",
                format!(
                    "inside the band every heading oscillates (swing below π/2) about a fixed heading (drift below {SETTLED_RATE} rad/s)"
                ),
                max_rate < SETTLED_RATE && max_swing < std::f64::consts::FRAC_PI_2 && !self.inside.is_empty(),
                &[("largest |drift|", max_rate), ("largest swing", max_swing)],
            ),
            Check::claim(
                "heading-turns-outside-the-band",
                format!(
                    "outside the band the heading keeps turning (drift above {TURNING_RATE} rad/s below and above the band)"
                ),
                outside > TURNING_RATE,
                &[
                    ("|drift| below", self.below.final_rate.abs()),
                    ("|drift| above", self.above.final_rate.abs()),
                ],
            ),
        ]
    }

    fn tables(&self) -> Vec<Table> {
        let mut runs: Vec<&HeadingRun> = self.inside.iter().collect();
        runs.push(&self.below);
        runs.push(&self.above);
        vec![heading_table("headinganalysis", &runs)]
    }
}

/// Fig. trajectories: one run inside and one outside the band.
#[derive(Debug, Clone)]
pub struct Trajectories {
    /// The parameters (`omega.0` inside, `omega.1` outside).
    pub setup: DrivenParams,
    /// Inside the band.
    pub inside: HeadingRun,
    /// Outside the band.
    pub outside: HeadingRun,
}

/// Computes Fig. trajectories.
///
/// # Errors
/// [`FigureError`] when a simulation fails.
pub fn trajectories(setup: &DrivenParams) -> Result<Trajectories, FigureError> {
    Ok(Trajectories {
        setup: *setup,
        inside: driven_run(setup.beanie, setup.omega.0, setup.t_end)?,
        outside: driven_run(setup.beanie, setup.omega.1, setup.t_end)?,
    })
}

fn path_table(name: &str, runs: &[(&str, &HeadingRun)]) -> Table {
    let mut cols = vec![(
        "t",
        runs.first()
            .map_or(Vec::new(), |r| r.1.path.iter().map(|p| p.0).collect()),
    )];
    let names: Vec<(String, String)> = runs.iter().map(|(n, _)| (format!("x_{n}"), format!("y_{n}"))).collect();
    for ((_, r), (nx, ny)) in runs.iter().zip(&names) {
        cols.push((nx.as_str(), r.path.iter().map(|p| p.1).collect()));
        cols.push((ny.as_str(), r.path.iter().map(|p| p.2).collect()));
    }
    columns_table(name, &cols)
}

impl Figure for Trajectories {
    type Params = DrivenParams;
    const LABEL: &'static str = "trajectories";

    fn params(_: Detail) -> Result<DrivenParams, FigureError> {
        Ok(DrivenParams {
            beanie: BeanieParams::default(),
            omega: (1.2, 0.7, f64::NAN),
            t_end: SWEEP_T,
        })
    }

    fn compute(p: &DrivenParams) -> Result<Self, FigureError> {
        trajectories(p)
    }

    fn parameters(&self) -> &DrivenParams {
        &self.setup
    }

    fn title(&self) -> String {
        format!(
            "Trajectories on the platform for actuation inside (blue, ω = {}) and outside (red, ω = {}) the band [ω_nat, ω_mod]",
            self.inside.omega, self.outside.omega
        )
    }

    fn claim(&self) -> String {
        "Inside the band the beanie disperses from its initial position and undulates stably along a heading; outside it stays within some neighbourhood of its initial position.".into()
    }

    fn notes(&self) -> String {
        format!(
            "Unit parameters (a = {}), A = 1, T = {}: inside, the beanie ends {} from its start with heading drift {} rad/s; outside, it ends {} from its start.",
            self.setup.beanie.a,
            self.setup.t_end,
            number(self.inside.distance),
            number(self.inside.final_rate),
            number(self.outside.distance)
        )
    }

    fn checks(&self) -> Vec<Check> {
        let a = self.setup.beanie.a;
        vec![
            Check::claim(
                "disperses-inside-the-band",
                "inside the band the beanie ends more than 100 a from its start",
                self.inside.distance > 100.0 * a,
                &[("distance", self.inside.distance), ("a", a)],
            ),
            Check::claim(
                "undulates-along-a-heading",
                format!("inside the band the heading drift over the final 50 s is below {SETTLED_RATE} rad/s"),
                self.inside.final_rate.abs() < SETTLED_RATE,
                &[("drift", self.inside.final_rate)],
            ),
            Check::claim(
                "stays-near-its-start-outside",
                "outside the band the beanie ends within 2 a of its start",
                self.outside.distance < 2.0 * a,
                &[("distance", self.outside.distance), ("a", a)],
            ),
        ]
    }

    fn tables(&self) -> Vec<Table> {
        vec![path_table(
            "trajectories",
            &[("inside", &self.inside), ("outside", &self.outside)],
        )]
    }
}

/// The parameters of Fig. twoBeaniesOnAPlatform.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoBeaniesParams {
    /// Both beanies.
    pub beanie: BeanieParams,
    /// Platform frequency (the platform follows beanie 1).
    pub omega: f64,
    /// Beanie 2's initial heading.
    pub heading2: f64,
    /// Beanie 2's initial offset along x.
    pub offset: f64,
    /// Duration.
    pub t_end: f64,
}

/// Fig. twoBeaniesOnAPlatform.
#[derive(Debug, Clone)]
pub struct TwoBeanies {
    /// The parameters.
    pub setup: TwoBeaniesParams,
    /// Beanie 1 (the platform follows its heading).
    pub first: HeadingRun,
    /// Beanie 2.
    pub second: HeadingRun,
    /// Platform frequency.
    pub omega: f64,
    /// Beanie 2's initial heading.
    pub heading2: f64,
}

/// Computes Fig. twoBeaniesOnAPlatform.
///
/// # Errors
/// [`FigureError`] when a simulation fails.
pub fn two_beanies(setup: &TwoBeaniesParams) -> Result<TwoBeanies, FigureError> {
    let p = setup.beanie;
    let sys = Beanies::new([p, p], 1.0)?;
    let omega = setup.omega;
    let mut q0 = SVector::<f64, 10>::zeros();
    q0[4] = setup.offset;
    q0[6] = setup.heading2;
    let req = Request {
        q0,
        q_dot0: SVector::zeros(),
        t_end: setup.t_end,
        times: grid_times(setup.t_end, 0.05),
        ode: opts(),
    };
    let law = PlatformLaw::Driven(PlatformDrive::new(DriveLaw::RotatedSine, 1.0, omega, 0)?);
    let sim = simulate_two(&sys, &law, &req)?;
    let mut second = summarise(&sim.samples, 1, omega, setup.t_end);
    second.distance = second
        .path
        .last()
        .map(|p| (p.1 - setup.offset).hypot(p.2))
        .unwrap_or(0.0);
    Ok(TwoBeanies {
        setup: *setup,
        first: summarise(&sim.samples, 0, omega, setup.t_end),
        second,
        omega,
        heading2: setup.heading2,
    })
}

impl Figure for TwoBeanies {
    type Params = TwoBeaniesParams;
    const LABEL: &'static str = "twoBeaniesOnAPlatform";

    fn params(_: Detail) -> Result<TwoBeaniesParams, FigureError> {
        Ok(TwoBeaniesParams {
            beanie: BeanieParams::default(),
            omega: 0.7,
            heading2: std::f64::consts::FRAC_PI_2,
            offset: 3.0,
            t_end: SWEEP_T,
        })
    }

    fn compute(p: &TwoBeaniesParams) -> Result<Self, FigureError> {
        two_beanies(p)
    }

    fn parameters(&self) -> &TwoBeaniesParams {
        &self.setup
    }

    fn title(&self) -> String {
        "Two passive beanies on one platform actuated to follow beanie 1 at a frequency below its rotor's natural frequency (blue: beanie 1, red: beanie 2)".into()
    }

    fn claim(&self) -> String {
        "Beanie 1 stays within a neighbourhood of its initial position; beanie 2 is not controlled and, in this example, appears to locomote away.".into()
    }

    fn notes(&self) -> String {
        format!(
            "ω = {}, A = 1, T = {}, beanie 2 starting at heading {} and {} units away: beanie 1 ends {} from its start, beanie 2 {} from its start (heading drifts {} and {} rad/s). The platform follows beanie 1 only.",
            self.omega,
            self.setup.t_end,
            number(self.heading2),
            self.setup.offset,
            number(self.first.distance),
            number(self.second.distance),
            number(self.first.final_rate),
            number(self.second.final_rate)
        )
    }

    fn checks(&self) -> Vec<Check> {
        let a = self.setup.beanie.a;
        vec![
            Check::claim(
                "beanie-1-stays-near-its-start",
                "beanie 1 ends within 2 a of its start",
                self.first.distance < 2.0 * a,
                &[("distance", self.first.distance), ("a", a)],
            ),
            Check::claim(
                "beanie-2-locomotes-away",
                "beanie 2 ends more than 10 a from its start",
                self.second.distance > 10.0 * a,
                &[("distance", self.second.distance), ("a", a)],
            ),
        ]
    }

    fn tables(&self) -> Vec<Table> {
        vec![path_table(
            "twoBeaniesOnAPlatform",
            &[("beanie1", &self.first), ("beanie2", &self.second)],
        )]
    }
}

/// Fig. trajectoryabovemodal: a long run with `C = 0.5`.
#[derive(Debug, Clone)]
pub struct AboveModal {
    /// The parameters (`omega.0` is the frequency).
    pub setup: DrivenParams,
    /// The run.
    pub run: HeadingRun,
    /// Direction reversals of the per-period mean `J_LT`.
    pub reversals: usize,
    /// `(ω_nat, ω_mod)` for `C = 0.5`.
    pub band: (f64, f64),
}

/// Computes Fig. trajectoryabovemodal.
///
/// # Errors
/// [`FigureError`] when a simulation fails.
pub fn above_modal(setup: &DrivenParams) -> Result<AboveModal, FigureError> {
    let p = setup.beanie;
    let run = driven_run(p, setup.omega.0, setup.t_end)?;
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
        setup: *setup,
        run,
        reversals,
        band: (p.omega_nat(), p.omega_mod()),
    })
}

impl AboveModal {
    /// Range of the heading over the run (largest minus smallest).
    pub fn heading_range(&self) -> f64 {
        let h = self.run.heading.iter().map(|h| h.1);
        h.clone().fold(f64::NEG_INFINITY, f64::max) - h.fold(f64::INFINITY, f64::min)
    }
}

impl Figure for AboveModal {
    type Params = DrivenParams;
    const LABEL: &'static str = "trajectoryabovemodal";

    fn params(_: Detail) -> Result<DrivenParams, FigureError> {
        Ok(DrivenParams {
            beanie: BeanieParams {
                c: 0.5,
                ..BeanieParams::default()
            },
            omega: (0.98, f64::NAN, f64::NAN),
            t_end: 500.0,
        })
    }

    fn compute(p: &DrivenParams) -> Result<Self, FigureError> {
        above_modal(p)
    }

    fn parameters(&self) -> &DrivenParams {
        &self.setup
    }

    fn title(&self) -> String {
        format!(
            "Trajectory for platform actuation with C = 0.5, m = B = k = 1 over {} s",
            self.setup.t_end
        )
    }

    fn claim(&self) -> String {
        "The robot locomotes away along some heading, reverses direction, locomotes again, switches heading and repeats: fast locomotion, slow switching (multi-scale dynamics). The label says \"above modal\" while the caption says ω < ω_mod.".into()
    }

    fn notes(&self) -> String {
        format!(
            "ω = {}, band [{}, {}] for C = 0.5. Over T = {} the per-period mean of J_LT changes sign {} times (periods with |mean J_LT| ≤ 0.05 skipped); the heading spans {} rad and the beanie ends {} from its start.",
            self.run.omega,
            number(self.band.0),
            number(self.band.1),
            self.setup.t_end,
            self.reversals,
            number(self.heading_range()),
            number(self.run.distance)
        )
    }

    fn checks(&self) -> Vec<Check> {
        let w = self.run.omega;
        vec![
            Check::claim(
                "reverses-direction-repeatedly",
                "the per-period mean of J_LT changes sign at least twice",
                self.reversals >= 2,
                &[("reversals", self.reversals as f64)],
            ),
            Check::claim(
                "switches-heading",
                "the heading changes by more than π/2 over the run",
                self.heading_range() > std::f64::consts::FRAC_PI_2,
                &[("heading range", self.heading_range())],
            ),
            Check::claim(
                "frequency-below-modal",
                "the platform frequency is below ω_mod, as the caption says",
                w < self.band.1,
                &[("ω", w), ("ω_mod", self.band.1)],
            ),
            Check::finding(
                "frequency-below-natural",
                "the platform frequency is below ω_nat too, so the label \"above modal\" does not describe it",
                w < self.band.0,
                &[("ω", w), ("ω_nat", self.band.0)],
            ),
        ]
    }

    fn tables(&self) -> Vec<Table> {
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
}
