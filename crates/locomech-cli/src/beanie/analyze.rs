//! `locomech beanie analyze …`: the band, the growth law and the stability of the undulation of
//! a beanie on a shaken platform (docs/theory.md).

use super::{ParamArgs, check_rtol, check_t_end};
use crate::common::{self, Format, print_csv, print_json};
use crate::output::{fmt, num};
use crate::robot::BeanieSystem;
use anyhow::{Result, bail};
use clap::{Subcommand, ValueEnum};
use locomech::analysis::band::{BandError, Start, Theory};
use locomech::analysis::frequency::frequencies;
use locomech::ode::OdeOptions;
use locomech::system::beanie::DriveLaw;
use serde_json::json;
use std::process::ExitCode;

/// The rotated platform laws (the theory's).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum Law {
    /// (x_p, y_p) = Rot(θ)(0, A sin ωt), the paper's Eq. controlrotated as a position law.
    #[default]
    RotatedSine,
    /// (ẋ_p, ẏ_p) = Rot(θ)(0, Aω cos ωt), the velocity reading.
    RotatedSineVelocity,
}

impl Law {
    fn drive_law(self) -> DriveLaw {
        match self {
            Self::RotatedSine => DriveLaw::RotatedSine,
            Self::RotatedSineVelocity => DriveLaw::RotatedSineVelocity,
        }
    }
}

/// Where the check's simulations start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum CheckStart {
    /// On the linear periodic response (the theory's rate g).
    #[default]
    Response,
    /// At rest relative to the platform (g plus the free modes).
    Rest,
}

/// The most simulations one command runs (a study runs more, resumably).
const MAX_RUNS: usize = 2000;

/// The largest amplitude accepted, in units of the wheel distance a.
const MAX_AMPLITUDE: f64 = 1e3;

#[derive(Subcommand)]
pub enum AnalyzeCommand {
    /// The band where the small-amplitude growth rate of J_LT is positive, and the resonances.
    Band {
        #[command(flatten)]
        params: ParamArgs,
        /// The platform law.
        #[arg(long, value_enum, default_value_t)]
        law: Law,
        /// Frequencies scanned for the sign changes of the rate.
        #[arg(long, default_value = "400", value_parser = common::count)]
        samples: usize,
        /// Also list the scanned rate g(ω).
        #[arg(long)]
        scan: bool,
        /// Check the theory against the nonlinear engine at these frequencies (LO:HI:N): the
        /// early growth of J_LT over --check-periods periods at --check-amplitude.
        #[arg(long, value_name = "LO:HI:N")]
        check: Option<String>,
        /// Amplitude of the check's simulations.
        #[arg(long, default_value = "0.01", allow_hyphen_values = true, value_parser = common::finite)]
        check_amplitude: f64,
        /// Forcing periods of each check simulation.
        #[arg(long, default_value = "20", value_parser = common::count)]
        check_periods: usize,
        /// Where the check's simulations start.
        #[arg(long, value_enum, default_value_t)]
        check_start: CheckStart,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
    /// The growth of J_LT: the small-amplitude rate, the large-J_LT law dJ/dt ≈ c A²/J^p and a
    /// long run from rest fitted by J ∝ t^γ.
    Growth {
        #[command(flatten)]
        params: ParamArgs,
        /// The platform law.
        #[arg(long, value_enum, default_value_t)]
        law: Law,
        /// Platform angular frequency ω.
        #[arg(long, value_name = "W", allow_hyphen_values = true, value_parser = common::finite)]
        frequency: f64,
        /// Platform amplitude A.
        #[arg(long, value_name = "A", default_value = "1", allow_hyphen_values = true, value_parser = common::finite)]
        amplitude: f64,
        /// Final time of the long run (at least 100 forcing periods).
        #[arg(long = "t-end", value_name = "T", default_value = "10000", allow_hyphen_values = true, value_parser = common::finite)]
        t_end: f64,
        /// Relative tolerance of the long run (absolute: 1e-2 of it).
        #[arg(long, default_value = "1e-9", allow_hyphen_values = true, value_parser = common::finite)]
        rtol: f64,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
    /// Reversals of long runs from rest: mean times between sign changes of J_LT and between
    /// switches of the turning direction.
    Reversals {
        #[command(flatten)]
        params: ParamArgs,
        /// The platform law.
        #[arg(long, value_enum, default_value_t)]
        law: Law,
        /// Frequencies LO:HI:N (N points, endpoints included).
        #[arg(long, value_name = "LO:HI:N")]
        frequencies: String,
        /// Platform amplitude A.
        #[arg(long, value_name = "A", default_value = "1", allow_hyphen_values = true, value_parser = common::finite)]
        amplitude: f64,
        /// Final time of each run (at least 100 forcing periods).
        #[arg(long = "t-end", value_name = "T", default_value = "3000", allow_hyphen_values = true, value_parser = common::finite)]
        t_end: f64,
        /// Forcing periods over which the heading rate is averaged before its sign is read.
        #[arg(long, default_value = "10", value_parser = common::count)]
        heading_window: usize,
        /// Relative tolerance (absolute: 1e-2 of it).
        #[arg(long, default_value = "1e-8", allow_hyphen_values = true, value_parser = common::finite)]
        rtol: f64,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
    /// The undulation's periodic orbit (fast variables with J_LT held) and its Floquet
    /// multipliers.
    Floquet {
        #[command(flatten)]
        params: ParamArgs,
        /// The platform law.
        #[arg(long, value_enum, default_value_t)]
        law: Law,
        /// Platform angular frequency ω.
        #[arg(long, value_name = "W", allow_hyphen_values = true, value_parser = common::finite)]
        frequency: f64,
        /// Platform amplitude A.
        #[arg(long, value_name = "A", default_value = "1", allow_hyphen_values = true, value_parser = common::finite)]
        amplitude: f64,
        /// The forward momentum held (default: the period mean J_LT reached at --t-end from
        /// rest).
        #[arg(long, value_name = "J", allow_hyphen_values = true, value_parser = common::finite)]
        momentum: Option<f64>,
        /// The run from rest that gives the momentum when --momentum is not given.
        #[arg(long = "t-end", value_name = "T", default_value = "1000", allow_hyphen_values = true, value_parser = common::finite)]
        t_end: f64,
        /// Relative tolerance (absolute: 1e-2 of it).
        #[arg(long, default_value = "1e-11", allow_hyphen_values = true, value_parser = common::finite)]
        rtol: f64,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
}

/// The theory of the paper's beanie of `--param`.
fn theory(params: &ParamArgs, law: Law, command: &str) -> Result<Theory> {
    let (beanie, _) = match params.system()? {
        BeanieSystem::Paper(b, m) => (b, m),
        BeanieSystem::General(g) => bail!(
            "analyze {command}: the theory is that of the paper's beanie (one cart, one knife edge behind its centre of mass, a spring-loaded rotor); {} describes another system",
            g.file()
        ),
    };
    Ok(Theory::new(&beanie, law.drive_law())?)
}

/// Checks `--amplitude`: positive, at most `MAX_AMPLITUDE` wheel distances.
fn check_amplitude(flag: &str, a: f64, wheel: f64) -> Result<f64> {
    if !(a > 0.0 && a <= MAX_AMPLITUDE * wheel) {
        bail!("invalid {flag} '{a:?}': must lie in (0, {MAX_AMPLITUDE:e} a] (a = {wheel:?}, the wheel distance)");
    }
    Ok(a)
}

fn check_frequency(w: f64) -> Result<f64> {
    if w.is_nan() || w <= 0.0 {
        bail!("invalid --frequency '{w:?}': must be positive");
    }
    Ok(w)
}

fn ode(rtol: f64) -> Result<OdeOptions> {
    let rtol = check_rtol(rtol).map_err(|e| anyhow::anyhow!("invalid --rtol '{rtol:?}': {e}"))?;
    Ok(OdeOptions::with_tolerances(rtol, rtol * 1e-2))
}

fn wheel(params: &ParamArgs) -> Result<f64> {
    Ok(match params.system()? {
        BeanieSystem::Paper(b, _) => b.a,
        BeanieSystem::General(_) => 1.0,
    })
}

/// Runs `locomech beanie analyze …`.
pub fn run(command: AnalyzeCommand) -> Result<ExitCode> {
    match command {
        AnalyzeCommand::Band {
            params,
            law,
            samples,
            scan,
            check,
            check_amplitude: amplitude,
            check_periods,
            check_start,
            format,
        } => {
            let th = theory(&params, law, "band")?;
            if !(16..=100_000).contains(&samples) {
                bail!("invalid --samples '{samples}': must lie in 16..=100000");
            }
            if !(2..=10_000).contains(&check_periods) {
                bail!("invalid --check-periods '{check_periods}': must lie in 2..=10000");
            }
            let band = th.band(samples)?;
            let checks = match &check {
                None => Vec::new(),
                Some(spec) => {
                    let a = check_amplitude("--check-amplitude", amplitude, wheel(&params)?)?;
                    let (lo, hi, n) = common::frequency_spec(spec)?;
                    let omegas =
                        frequencies(lo, hi, n).map_err(|e| anyhow::anyhow!("invalid --check '{spec}': {e}"))?;
                    let start = match check_start {
                        CheckStart::Response => Start::Response,
                        CheckStart::Rest => Start::Rest,
                    };
                    let ode = OdeOptions::with_tolerances(1e-11, 1e-13);
                    let mut rows = Vec::with_capacity(omegas.len());
                    for w in omegas {
                        match th.early_growth(w, a, check_periods, start, &ode) {
                            Ok(e) => rows.push(json!({
                                "omega": w,
                                "measured": e.rate,
                                "theory": e.theory,
                                "agree": (e.rate > 0.0) == (e.theory > 0.0),
                            })),
                            // a check frequency on a resonance has no theory to compare with
                            Err(BandError::Resonance { resonance, .. }) => rows.push(json!({
                                "omega": w,
                                "resonance": resonance,
                            })),
                            Err(e) => return Err(e.into()),
                        }
                    }
                    rows
                }
            };
            match format {
                Format::Json => {
                    let mut out = json!({
                        "omega_nat": band.omega_nat,
                        "omega_mod": band.omega_mod,
                        "band": band.band,
                        "resonances": band.resonances,
                    });
                    if scan {
                        out["scan"] = json!(
                            band.scan
                                .iter()
                                .map(|[w, g]| json!({"omega": w, "g": g}))
                                .collect::<Vec<_>>()
                        );
                    }
                    if check.is_some() {
                        out["check"] = json!({
                            "amplitude": amplitude,
                            "periods": check_periods,
                            "start": match check_start { CheckStart::Response => "response", CheckStart::Rest => "rest" },
                            "points": checks,
                        });
                    }
                    print_json(&out)?;
                }
                Format::Csv => {
                    let rows: Vec<Vec<String>> = band.scan.iter().map(|[w, g]| vec![num(*w), num(*g)]).collect();
                    print_csv(&["omega", "g"], &rows)?;
                }
                Format::Table => {
                    outln!(
                        "band (g > 0): [{}, {}]   ω_nat = {}, ω_mod = {}",
                        fmt(band.band[0]),
                        fmt(band.band[1]),
                        fmt(band.omega_nat),
                        fmt(band.omega_mod)
                    );
                    for r in &band.resonances {
                        let what = if r.order == 1 {
                            "resonance ω_r".to_string()
                        } else {
                            format!("subharmonic ω_r/{}", r.order)
                        };
                        outln!("{what}: {}", fmt(r.omega));
                    }
                    let agree = checks.iter().filter(|c| c["agree"] == true).count();
                    let compared = checks.iter().filter(|c| c.get("agree").is_some()).count();
                    if check.is_some() {
                        outln!("check: the sign of the early growth agrees at {agree} of {compared} frequencies");
                    }
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        AnalyzeCommand::Growth {
            params,
            law,
            frequency,
            amplitude,
            t_end,
            rtol,
            format,
        } => {
            let th = theory(&params, law, "growth")?;
            let w = check_frequency(frequency)?;
            let a = check_amplitude("--amplitude", amplitude, wheel(&params)?)?;
            check_t_end(t_end).map_err(|e| anyhow::anyhow!("invalid --t-end '{t_end:?}': {e}"))?;
            let ode = ode(rtol)?;
            let small = th.growth(w)?;
            let law_ = th.asymptotic(w)?;
            let run = th.long_run(w, a, t_end, &ode)?;
            let predicted = 1.0 / (law_.power + 1.0);
            let last = run.points.last().map_or(f64::NAN, |p| p[1]);
            match format {
                Format::Json => print_json(&json!({
                    "omega": w,
                    "amplitude": a,
                    "small_amplitude": {"g": small.rate, "rest_rate": small.rest_rate, "onset_rate": small.rate * a * a},
                    "law": {
                        "p": law_.power,
                        "c": law_.coefficient,
                        "predicted_exponent": predicted,
                        "asymptotic_rate": law_.coefficient * a * a,
                    },
                    "long_run": {
                        "t_end": t_end,
                        "rtol": rtol,
                        "exponent": run.exponent,
                        "exponent_se": run.exponent_se,
                        "rate": run.rate,
                        "J_LT_end": last,
                        "rhs_evals": run.rhs_evals,
                    },
                }))?,
                Format::Csv => print_csv(
                    &["t", "J_LT"],
                    &run.points
                        .iter()
                        .map(|p| vec![num(p[0]), num(p[1])])
                        .collect::<Vec<_>>(),
                )?,
                Format::Table => {
                    outln!("small amplitude: ⟨dJ_LT/dt⟩ = g A² with g = {}", fmt(small.rate));
                    outln!(
                        "large J_LT: dJ/dt ≈ c A²/J^{} with c = {}, so J ∝ t^{}",
                        law_.power,
                        fmt(law_.coefficient),
                        fmt(predicted)
                    );
                    outln!(
                        "long run to T = {}: J ∝ t^({} ± {}), J³/(3t) → {} (c A² = {})",
                        fmt(t_end),
                        fmt(run.exponent),
                        fmt(run.exponent_se),
                        fmt(run.rate),
                        fmt(law_.coefficient * a * a)
                    );
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        AnalyzeCommand::Reversals {
            params,
            law,
            frequencies: spec,
            amplitude,
            t_end,
            heading_window,
            rtol,
            format,
        } => {
            let th = theory(&params, law, "reversals")?;
            if heading_window == 0 {
                bail!("invalid --heading-window '0': must be at least one period");
            }
            let a = check_amplitude("--amplitude", amplitude, wheel(&params)?)?;
            check_t_end(t_end).map_err(|e| anyhow::anyhow!("invalid --t-end '{t_end:?}': {e}"))?;
            let ode = ode(rtol)?;
            let (lo, hi, n) = common::frequency_spec(&spec)?;
            if n > MAX_RUNS {
                bail!("invalid --frequencies '{spec}': at most {MAX_RUNS} frequencies (use a study for more)");
            }
            let omegas = frequencies(lo, hi, n).map_err(|e| anyhow::anyhow!("invalid --frequencies '{spec}': {e}"))?;
            let runs = omegas
                .iter()
                .map(|&w| th.reversals(w, a, t_end, heading_window, &ode))
                .collect::<Result<Vec<_>, _>>()?;
            let opt = |v: Option<f64>| v.map_or_else(String::new, num);
            match format {
                Format::Json => print_json(&json!({
                    "amplitude": a,
                    "t_end": t_end,
                    "heading_window": heading_window,
                    "runs": runs,
                }))?,
                Format::Csv => print_csv(
                    &[
                        "omega",
                        "momentum_reversals",
                        "heading_switches",
                        "momentum_time",
                        "heading_time",
                        "final_J_LT",
                    ],
                    &runs
                        .iter()
                        .map(|r| {
                            vec![
                                num(r.omega),
                                r.momentum_reversals.to_string(),
                                r.heading_switches.to_string(),
                                opt(r.momentum_time),
                                opt(r.heading_time),
                                num(r.final_momentum),
                            ]
                        })
                        .collect::<Vec<_>>(),
                )?,
                Format::Table => {
                    let every = |v: Option<f64>, count: usize| {
                        v.map_or_else(
                            || "never".to_string(),
                            |t| format!("every {} s ({count} times)", fmt(t)),
                        )
                    };
                    for r in &runs {
                        outln!(
                            "ω = {}: J_LT reverses {}, the turning direction switches {}",
                            fmt(r.omega),
                            every(r.momentum_time, r.momentum_reversals),
                            every(r.heading_time, r.heading_switches)
                        );
                    }
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        AnalyzeCommand::Floquet {
            params,
            law,
            frequency,
            amplitude,
            momentum,
            t_end,
            rtol,
            format,
        } => {
            let th = theory(&params, law, "floquet")?;
            let w = check_frequency(frequency)?;
            let a = check_amplitude("--amplitude", amplitude, wheel(&params)?)?;
            let ode = ode(rtol)?;
            let (j, source) = match momentum {
                Some(j) => (j, json!("given")),
                None => {
                    check_t_end(t_end).map_err(|e| anyhow::anyhow!("invalid --t-end '{t_end:?}': {e}"))?;
                    let run = th.long_run(w, a, t_end, &ode)?;
                    let j = run.points.last().map_or(f64::NAN, |p| p[1]);
                    (j, json!({"run_from_rest_to": t_end}))
                }
            };
            let und = th.undulation(w, a, j, &ode)?;
            let verdict = if und.orbit.stable {
                "stable"
            } else if und.orbit.spectral_radius > 1.0 + 1e-8 {
                "unstable"
            } else {
                "neutral"
            };
            match format {
                Format::Json => print_json(&json!({
                    "omega": w,
                    "amplitude": a,
                    "J_LT": j,
                    "J_LT_source": source,
                    "initial": {"phi": und.initial[0], "thetad": und.initial[1], "phid": und.initial[2]},
                    "multipliers": und.orbit.multipliers,
                    "spectral_radius": und.orbit.spectral_radius,
                    "exponents": und.exponents,
                    "stable": und.orbit.stable,
                    "period_doubling": und.orbit.period_doubling,
                    "verdict": verdict,
                    "residual": und.orbit.residual,
                    "iterations": und.orbit.iterations,
                }))?,
                Format::Csv => print_csv(
                    &["re", "im", "modulus"],
                    &und.orbit
                        .multipliers
                        .iter()
                        .map(|z| vec![num(z[0]), num(z[1]), num(z[0].hypot(z[1]))])
                        .collect::<Vec<_>>(),
                )?,
                Format::Table => {
                    outln!(
                        "undulation at J_LT = {} (ω = {}, A = {}): {verdict}",
                        fmt(j),
                        fmt(w),
                        fmt(a)
                    );
                    for z in &und.orbit.multipliers {
                        outln!(
                            "multiplier {} {} {}i  (|μ| = {})",
                            fmt(z[0]),
                            if z[1] < 0.0 { '−' } else { '+' },
                            fmt(z[1].abs()),
                            fmt(z[0].hypot(z[1]))
                        );
                    }
                    outln!(
                        "period doubling: {}",
                        if und.orbit.period_doubling { "yes" } else { "no" }
                    );
                }
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
