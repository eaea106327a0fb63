//! `locomech beanie …`: the Chaplygin beanie on a platform, and (with `--robot`) any
//! mechanical system of a robot file.

mod analyze;
mod general;

use crate::common::Ui;
use crate::common::{self, Format, Numbers, print_csv, print_json};
use crate::journal::Journal;
use crate::output::{self, fmt, num};
use crate::robot::BeanieSystem;
use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand, ValueEnum};
use locomech::analysis::frequency::{Sweep, SweepPoint, frequencies, mean_forward_momentum, sweep_with};
use locomech::analysis::stability::stability;
use locomech::ode::OdeOptions;
use locomech::system::beanie::{
    BeanieParams, Beanies, DriveLaw, MAX_T_END, PlatformDrive, PlatformLaw, Request, simulate_one_with_progress,
};
use nalgebra::SVector;
use serde_json::json;
use std::process::ExitCode;

/// Arguments of `locomech beanie`.
#[derive(Args)]
pub struct BeanieArgs {
    #[command(subcommand)]
    command: BeanieCommand,
}

/// The system: a robot file, or the paper's beanie with its parameters.
#[derive(Args, Debug, Clone)]
pub struct ParamArgs {
    /// A robot file (TOML, kind = "mechanical"; see docs/robot-files.md) instead of the paper's
    /// beanie.
    #[arg(long, value_name = "FILE.toml")]
    robot: Option<std::path::PathBuf>,
    /// Parameters m, B, C, k, a (beanie) and M (platform mass); default 1.
    #[arg(
        long = "param",
        value_name = "NAME=VALUE",
        allow_hyphen_values = true,
        conflicts_with = "robot"
    )]
    params: Vec<String>,
}

impl ParamArgs {
    /// The system: the paper's beanie (from `--param`, or a file with its body plan) or a
    /// general mechanical system.
    fn system(&self) -> Result<BeanieSystem> {
        match &self.robot {
            Some(path) => BeanieSystem::from_file(path),
            None => {
                let (b, m) = self.parse()?;
                Ok(BeanieSystem::Paper(b, m))
            }
        }
    }

    fn parse(&self) -> Result<(BeanieParams, f64)> {
        system(&common::params(&self.params, &PARAM_NAMES)?)
    }
}

/// The names of the beanie and platform parameters (each 1 unless given).
pub const PARAM_NAMES: [&str; 6] = ["m", "B", "C", "k", "a", "M"];

/// The beanie and the platform mass from named parameters ([`PARAM_NAMES`], others ignored).
pub fn system(p: &std::collections::BTreeMap<String, f64>) -> Result<(BeanieParams, f64)> {
    let g = |k: &str| p.get(k).copied().unwrap_or(1.0);
    let beanie = BeanieParams::new(g("m"), g("B"), g("C"), g("k"), g("a"))?;
    let mm = g("M");
    locomech::param::positive("M", mm)?;
    Ok((beanie, mm))
}

/// How the platform moves, as a flag value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum Platform {
    /// A free platform.
    #[default]
    Passive,
    /// (x_p, y_p) = Rot(θ)(0, A sin ωt), the paper's Eq. controlrotated as a position law.
    RotatedSine,
    /// (ẋ_p, ẏ_p) = Rot(θ)(0, Aω cos ωt), the velocity reading.
    RotatedSineVelocity,
    /// (x_p, y_p) = (0, A sin ωt), fixed-axis actuation.
    FixedSine,
}

/// The names of the state entries `[q, q̇]` of one beanie on its platform.
pub const STATE_NAMES: [&str; 12] = [
    "x", "y", "theta", "phi", "xp", "yp", "xd", "yd", "thetad", "phid", "xpd", "ypd",
];

/// Parses `--initial NAME=VALUE,…` into `[q, q̇]` (missing entries zero).
pub(crate) fn initial_state(raw: &[String]) -> Result<[f64; 12]> {
    let p = common::params(raw, &STATE_NAMES)
        .map_err(|e| anyhow::anyhow!("{}", e.to_string().replace("--param", "--initial")))?;
    let mut y = [0.0; 12];
    for (i, n) in STATE_NAMES.iter().enumerate() {
        if let Some(v) = p.get(*n) {
            y[i] = *v;
        }
    }
    Ok(y)
}

#[derive(Subcommand)]
enum BeanieCommand {
    /// Simulates a beanie on a free or actuated platform.
    Simulate {
        #[command(flatten)]
        params: ParamArgs,
        /// How the platform moves.
        #[arg(long, value_enum, default_value_t)]
        platform: Platform,
        /// Platform amplitude A (driven platforms).
        #[arg(long, value_name = "A", allow_hyphen_values = true, value_parser = common::finite)]
        amplitude: Option<f64>,
        /// Platform angular frequency ω (driven platforms).
        #[arg(long, value_name = "W", allow_hyphen_values = true, value_parser = common::finite)]
        frequency: Option<f64>,
        /// Initial state entries x,y,theta,phi,xp,yp,xd,yd,thetad,phid,xpd,ypd (others zero).
        #[arg(long, value_name = "NAME=VALUE,…", allow_hyphen_values = true)]
        initial: Vec<String>,
        /// Final time.
        #[arg(long = "t-end", value_name = "T", allow_hyphen_values = true, value_parser = t_end)]
        t_end: f64,
        /// Output times (default: 101 evenly spaced from 0 to T).
        #[arg(long, value_name = "t1,t2,…", allow_hyphen_values = true, value_parser = common::list)]
        times: Option<Numbers>,
        /// Relative tolerance.
        #[arg(long, default_value = "1e-10", allow_hyphen_values = true, value_parser = rtol)]
        rtol: f64,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
    /// Sweeps the platform frequency: mean J_LT over the final three periods before T.
    Sweep {
        /// Frequencies LO:HI:N (N points, endpoints included).
        #[arg(long, value_name = "LO:HI:N", allow_hyphen_values = true)]
        frequencies: String,
        /// Final time T.
        #[arg(long = "t-end", value_name = "T", allow_hyphen_values = true, value_parser = t_end)]
        t_end: f64,
        /// Platform amplitude A.
        #[arg(long, value_name = "A", default_value = "1", allow_hyphen_values = true, value_parser = common::finite)]
        amplitude: f64,
        #[command(flatten)]
        params: ParamArgs,
        /// Initial heading and rotor angle (theta=…,phi=…); the beanie starts at rest relative to the platform.
        #[arg(long, value_name = "theta=…,phi=…", allow_hyphen_values = true)]
        initial: Vec<String>,
        /// Use the velocity reading of the platform law.
        #[arg(long)]
        velocity_law: bool,
        /// Relative tolerance (absolute tolerance is 1e-2 of it).
        #[arg(long, default_value = "1e-8", allow_hyphen_values = true, value_parser = rtol)]
        rtol: f64,
        /// Also write the points to this file (.csv or .json), durably point by point (see
        /// --resume).
        #[arg(long, value_name = "FILE.csv")]
        out: Option<std::path::PathBuf>,
        /// Continue an interrupted run with --out: compute only the missing points.
        #[arg(long, requires = "out")]
        resume: bool,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
    /// The band, the growth law and the stability of the undulation on a shaken platform.
    Analyze {
        #[command(subcommand)]
        command: analyze::AnalyzeCommand,
    },
    /// The passive stability result: asymptotic J_LT, linearisation, Routh–Hurwitz.
    Stability {
        #[command(flatten)]
        params: ParamArgs,
        /// Initial rotor angle φ0 (the beanie starts at rest).
        #[arg(
            long,
            value_name = "PHI",
            allow_hyphen_values = true,
            default_value = "3.141592653589793",
            value_parser = common::finite
        )]
        phi0: f64,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
}

/// A relative tolerance in `[1e-14, 1e-3]` (a clap value parser).
fn rtol(s: &str) -> std::result::Result<f64, String> {
    check_rtol(common::finite(s)?)
}

/// Checks a relative tolerance: `[1e-14, 1e-3]`.
pub fn check_rtol(r: f64) -> std::result::Result<f64, String> {
    if !(1e-14..=1e-3).contains(&r) {
        return Err("must lie in [1e-14, 1e-3]".into());
    }
    Ok(r)
}

/// A final time in `(0, MAX_T_END]` (a clap value parser).
fn t_end(s: &str) -> std::result::Result<f64, String> {
    check_t_end(common::finite(s)?)
}

/// Checks a final time: `(0, MAX_T_END]`.
pub fn check_t_end(t: f64) -> std::result::Result<f64, String> {
    if !(t > 0.0 && t <= MAX_T_END) {
        return Err(format!("must lie in (0, {MAX_T_END:e}]"));
    }
    Ok(t)
}

/// The platform law of `--platform`, `--amplitude`, `--frequency`: `None` for a free platform,
/// else the law, its amplitude and its frequency (`flag` prefixes their names in messages: `--`
/// on the command line).
fn drive_flags(
    platform: Platform,
    amplitude: Option<f64>,
    frequency: Option<f64>,
    flag: &str,
) -> Result<Option<(DriveLaw, f64, f64)>> {
    let law = match platform {
        Platform::Passive => {
            if amplitude.is_some() || frequency.is_some() {
                bail!(
                    "{flag}amplitude and {flag}frequency apply to driven platforms; {flag}platform passive has neither"
                );
            }
            return Ok(None);
        }
        Platform::RotatedSine => DriveLaw::RotatedSine,
        Platform::RotatedSineVelocity => DriveLaw::RotatedSineVelocity,
        Platform::FixedSine => DriveLaw::FixedSine,
    };
    let amplitude = amplitude.unwrap_or(1.0);
    let omega = frequency.with_context(|| {
        let value = if flag.is_empty() { "" } else { " W" };
        format!("a driven platform needs {flag}frequency{value}")
    })?;
    if omega <= 0.0 {
        bail!("invalid {flag}frequency '{omega:?}': must be positive");
    }
    Ok(Some((law, amplitude, omega)))
}

/// The platform law of one paper beanie from `--platform`, `--amplitude`, `--frequency` (as
/// [`drive_flags`]).
pub fn platform_law(
    platform: Platform,
    amplitude: Option<f64>,
    frequency: Option<f64>,
    flag: &str,
) -> Result<PlatformLaw<1>> {
    Ok(match drive_flags(platform, amplitude, frequency, flag)? {
        None => PlatformLaw::Passive,
        Some((law, amplitude, omega)) => PlatformLaw::Driven(PlatformDrive::new(law, amplitude, omega, 0)?),
    })
}

/// The output times of `--times` (checked against `t_end`), or 101 evenly spaced.
fn output_times(times: Option<Numbers>, t_end: f64) -> Result<Vec<f64>> {
    Ok(match times {
        Some(v) => {
            if v.iter().any(|x| *x < 0.0 || *x > t_end) || v.windows(2).any(|w| w[1] < w[0]) {
                bail!("invalid --times: times must be increasing and lie in [0, {t_end:?}]");
            }
            v.0
        }
        None => locomech::ode::linspace(0.0, t_end, 101),
    })
}

/// The JSON document of `beanie simulate --format json` (also the explorer's answer).
pub(crate) fn simulation_json(
    sim: &locomech::system::beanie::Simulation,
    beanie: &BeanieParams,
    mm: f64,
    law: &PlatformLaw<1>,
) -> serde_json::Value {
    let samples: Vec<_> = sim
        .samples
        .iter()
        .map(|s| json!({"t": s.t, "state": s.state, "momenta": s.momenta[0], "energy": s.energy}))
        .collect();
    json!({
        "samples": samples,
        "params": beanie,
        "M": mm,
        "platform": law,
        "omega_nat": beanie.omega_nat(),
        "omega_mod": beanie.omega_mod(),
        "rhs_evals": sim.stats.rhs_evals,
    })
}

/// Runs `locomech beanie …`.
pub fn run(args: BeanieArgs, ui: &Ui) -> Result<ExitCode> {
    match args.command {
        BeanieCommand::Simulate {
            params,
            platform,
            amplitude,
            frequency,
            initial,
            t_end,
            times,
            rtol,
            format,
        } => {
            let drive = drive_flags(platform, amplitude, frequency, "--")?;
            let times = output_times(times, t_end)?;
            let (beanie, mm) = match params.system()? {
                BeanieSystem::Paper(b, m) => (b, m),
                BeanieSystem::General(g) => {
                    let run = general::Run {
                        drive,
                        initial: &initial,
                        t_end,
                        times,
                        rtol,
                        format,
                    };
                    return general::simulate(&g, &run, ui);
                }
            };
            let law = match drive {
                None => PlatformLaw::Passive,
                Some((law, amplitude, omega)) => PlatformLaw::Driven(PlatformDrive::new(law, amplitude, omega, 0)?),
            };
            let y0 = initial_state(&initial)?;
            let sys = Beanies::new([beanie], mm)?;
            let req = Request {
                q0: SVector::from_fn(|i, _| y0[i]),
                q_dot0: SVector::from_fn(|i, _| y0[6 + i]),
                t_end,
                times,
                ode: OdeOptions::with_tolerances(rtol, rtol * 1e-2),
            };
            if law == PlatformLaw::Passive && y0.iter().all(|v| *v == 0.0) {
                ui.info(
                    "note: the beanie starts at rest with an unwound rotor on a free platform, so nothing moves; give --initial (e.g. phi=3.1416) or a driven --platform",
                );
            }
            let bar = ui.time_progress(t_end, "the simulation");
            let sim = simulate_one_with_progress(&sys, &law, &req, &mut |t| bar.at(t));
            bar.finish();
            let sim = sim?;
            match format {
                Format::Json => print_json(&simulation_json(&sim, &beanie, mm, &law))?,
                Format::Csv => {
                    let mut header: Vec<&str> = vec!["t"];
                    header.extend(STATE_NAMES);
                    header.extend(["J_LT", "J_RW", "J_X", "J_Y", "energy"]);
                    let rows: Vec<Vec<String>> = sim
                        .samples
                        .iter()
                        .map(|s| {
                            let m = s.momenta[0];
                            std::iter::once(s.t)
                                .chain(s.state.iter().copied())
                                .chain([m.j_lt, m.j_rw, m.j_x, m.j_y, s.energy])
                                .map(num)
                                .collect()
                        })
                        .collect();
                    print_csv(&header, &rows)?;
                }
                Format::Table => {
                    outln!(
                        "{:>10} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12}",
                        "t",
                        "x",
                        "y",
                        "θ",
                        "φ",
                        "J_LT",
                        "energy"
                    );
                    for s in &sim.samples {
                        outln!(
                            "{:>10} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12}",
                            fmt(s.t),
                            fmt(s.state[0]),
                            fmt(s.state[1]),
                            fmt(s.state[2]),
                            fmt(s.state[3]),
                            fmt(s.momenta[0].j_lt),
                            fmt(s.energy)
                        );
                    }
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        BeanieCommand::Sweep {
            frequencies: spec,
            t_end,
            amplitude,
            params,
            initial,
            velocity_law,
            rtol,
            out,
            resume,
            format,
        } => {
            let (lo, hi, n) = common::frequency_spec(&spec)?;
            let omegas = frequencies(lo, hi, n).map_err(|e| match e {
                locomech::system::beanie::SimulationError::Frequencies { reason } => {
                    anyhow::anyhow!("invalid --frequencies '{spec}': {reason}")
                }
                other => anyhow::anyhow!("invalid --frequencies '{spec}': {other}"),
            })?;
            let ode = OdeOptions::with_tolerances(rtol, rtol * 1e-2);
            let set = SweepSettings {
                omegas: &omegas,
                range: (lo, hi, n),
                t_end,
                amplitude,
                rtol,
                out: out.as_deref(),
                resume,
                format,
            };
            let (beanie, mm) = match params.system()? {
                BeanieSystem::Paper(b, m) => (b, m),
                BeanieSystem::General(g) => return general::sweep(&g, &initial, velocity_law, ode, &set, ui),
            };
            let init = common::params(&initial, &["theta", "phi"])
                .map_err(|e| anyhow::anyhow!("{}", e.to_string().replace("--param", "--initial")))?;
            let s = Sweep {
                beanie,
                platform_mass: mm,
                amplitude,
                t_end,
                initial: (
                    init.get("theta").copied().unwrap_or(0.0),
                    init.get("phi").copied().unwrap_or(0.0),
                ),
                ode,
                velocity_law,
            };
            // the run's identity, for resuming: every setting that changes the numbers
            let identity = format!(
                "locomech beanie sweep v1 params={beanie:?} M={mm} A={amplitude} T={t_end} initial={:?} velocity_law={velocity_law} rtol={rtol} frequencies={lo}:{hi}:{n}",
                s.initial
            );
            run_sweep(
                &|w| mean_forward_momentum(&s, w),
                &identity,
                Some((beanie.omega_nat(), beanie.omega_mod())),
                &set,
                ui,
            )
        }
        BeanieCommand::Analyze { command } => analyze::run(command),
        BeanieCommand::Stability { params, phi0, format } => {
            let (beanie, mm) = match params.system()? {
                BeanieSystem::Paper(b, m) => (b, m),
                BeanieSystem::General(g) => bail!(
                    "stability: the paper's reduction applies to a single beanie on a free platform (a cart with one knife edge straight behind its centre of mass and a spring-loaded rotor, without damper, at that centre); {} describes another system, so there is no stability result for it (simulate it instead)",
                    g.file()
                ),
            };
            let st = stability(&beanie, mm, phi0)?;
            match format {
                Format::Json => print_json(&st)?,
                Format::Csv => print_csv(
                    &["J_LT_inf", "r_c", "c2", "c1", "c0", "routh_hurwitz"],
                    &[vec![
                        num(st.j_lt_inf),
                        num(st.r_c),
                        num(st.char_poly[1]),
                        num(st.char_poly[2]),
                        num(st.char_poly[3]),
                        st.routh_hurwitz.to_string(),
                    ]],
                )?,
                Format::Table => {
                    outln!("J_LT → {} (r_c = {})", fmt(st.j_lt_inf), fmt(st.r_c));
                    outln!(
                        "characteristic polynomial p³ + {} p² + {} p + {}",
                        fmt(st.char_poly[1]),
                        fmt(st.char_poly[2]),
                        fmt(st.char_poly[3])
                    );
                    for e in &st.eigenvalues {
                        let sign = if e[1] < 0.0 { '−' } else { '+' };
                        outln!("eigenvalue {} {sign} {}i", fmt(e[0]), fmt(e[1].abs()));
                    }
                    outln!(
                        "Routh–Hurwitz: {} (c2 c1 − c0 = {})",
                        if st.routh_hurwitz { "stable" } else { "not stable" },
                        fmt(st.hurwitz_determinant)
                    );
                }
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// What a sweep computes and writes, whatever the system.
struct SweepSettings<'a> {
    omegas: &'a [f64],
    range: (f64, f64, usize),
    t_end: f64,
    amplitude: f64,
    rtol: f64,
    out: Option<&'a std::path::Path>,
    resume: bool,
    format: Format,
}

/// Runs a frequency sweep of `point` (journalled under `identity` with `--out`) and prints it;
/// `natural` holds `(ω_nat, ω_mod)` where the system has them.
fn run_sweep(
    point: &(dyn Fn(f64) -> Result<SweepPoint, locomech::system::beanie::SimulationError> + Sync),
    identity: &str,
    natural: Option<(f64, f64)>,
    set: &SweepSettings<'_>,
    ui: &Ui,
) -> Result<ExitCode> {
    let SweepSettings {
        omegas,
        t_end,
        amplitude,
        out,
        resume,
        format,
        ..
    } = *set;
    // every frequency must fit three periods before T
    if let Some(w) = omegas.iter().find(|w| 3.0 * std::f64::consts::TAU / **w > t_end) {
        bail!("invalid --t-end {t_end:?}: shorter than three forcing periods at ω = {w:?}");
    }
    let mut known: Vec<Option<SweepPoint>> = vec![None; omegas.len()];
    // the points file: JSON for a .json name, CSV otherwise
    let file_format = match &out {
        Some(path) => match common::file_format(path, None, Format::Csv) {
            Format::Json => Format::Json,
            _ => Format::Csv,
        },
        None => Format::Csv,
    };
    let journal = match &out {
        Some(path) => {
            output::check_out_file(path, &[])?;
            if resume && path.exists() && !crate::journal::journal_path(path).exists() {
                ui.info(format!(
                    "{} was completed by an earlier run; nothing to resume (delete it to recompute)",
                    path.display()
                ));
                return Ok(ExitCode::SUCCESS);
            }
            // a journal line is kept only if it is this frequency's finite result
            let mut valid = |i: usize, payload: &str| match serde_json::from_str::<SweepPoint>(payload) {
                Ok(p) if i < omegas.len() && p.omega.to_bits() == omegas[i].to_bits() && p.mean_j_lt.is_finite() => {
                    known[i] = Some(p);
                    true
                }
                _ => false,
            };
            Some(Journal::open(path, identity, resume, &mut valid)?.0)
        }
        None => None,
    };
    let missing: Vec<usize> = (0..omegas.len()).filter(|i| known[*i].is_none()).collect();
    if resume {
        ui.info(format!(
            "resuming: {} of {} frequencies already done",
            omegas.len() - missing.len(),
            omegas.len()
        ));
    }
    let todo: Vec<f64> = missing.iter().map(|&i| omegas[i]).collect();
    let bar = ui.progress(todo.len(), "frequencies");
    let failure: std::sync::Mutex<Option<anyhow::Error>> = std::sync::Mutex::new(None);
    let started = std::time::Instant::now();
    let results = sweep_with(point, &todo, &|(k, r)| {
        if let (Some(j), Ok(p)) = (&journal, r) {
            let line = serde_json::to_string(p).unwrap_or_default();
            if let Err(e) = j.record(missing[k], &line)
                && let Ok(mut f) = failure.lock()
            {
                f.get_or_insert(e);
            }
        }
        bar.inc(1);
    });
    bar.finish_and_clear();
    if let Some(e) = failure.into_inner().ok().flatten() {
        return Err(e);
    }
    for (k, r) in results.into_iter().enumerate() {
        known[missing[k]] = Some(r.with_context(|| format!("frequency ω = {}", todo[k]))?);
    }
    let points: Vec<SweepPoint> = known.into_iter().map(|p| p.expect("every point computed")).collect();
    ui.detail(format!(
        "{} frequencies in {:.3} s, {} right-hand-side evaluations",
        todo.len(),
        started.elapsed().as_secs_f64(),
        points.iter().map(|p| p.rhs_evals).sum::<usize>()
    ));
    if let (Some(j), Some(path)) = (journal, &out) {
        let n = points.len();
        j.finish(path, n, &mut |w, i, payload| {
            let p = &points[i];
            if file_format == Format::Json {
                w.write_all(if i == 0 { b"[\n" } else { b",\n" })?;
                w.write_all(payload.as_bytes())?;
                if i + 1 == n {
                    w.write_all(b"\n]\n")?;
                }
                return Ok(());
            }
            if i == 0 {
                writeln!(w, "omega,mean_J_LT,rhs_evals")?;
            }
            writeln!(w, "{},{},{}", num(p.omega), num(p.mean_j_lt), p.rhs_evals)?;
            Ok(())
        })?;
        ui.info(format!("wrote {}", path.display()));
    }
    match format {
        Format::Json => print_json(&SweepSummary {
            omega_nat: natural.map(|n| n.0),
            omega_mod: natural.map(|n| n.1),
            t_end,
            amplitude,
            points: &points,
            rhs_evals: points.iter().map(|p| p.rhs_evals).sum::<usize>(),
        })?,
        Format::Csv => print_csv(
            &["omega", "mean_J_LT", "rhs_evals"],
            &points
                .iter()
                .map(|p| vec![num(p.omega), num(p.mean_j_lt), p.rhs_evals.to_string()])
                .collect::<Vec<_>>(),
        )?,
        Format::Table => {
            match natural {
                Some((nat, modal)) => outln!("ω_nat = {}, ω_mod = {}, T = {t_end:?}", fmt(nat), fmt(modal)),
                None => outln!("T = {t_end:?}"),
            }
            outln!("{:>12} {:>14}", "ω", "mean J_LT");
            for p in &points {
                outln!("{:>12} {:>14}", fmt(p.omega), fmt(p.mean_j_lt));
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The JSON document of a sweep (serialised without an intermediate value tree; also the
/// explorer's sweep result).
#[derive(serde::Serialize)]
pub(crate) struct SweepSummary<'a> {
    pub omega_nat: Option<f64>,
    pub omega_mod: Option<f64>,
    pub t_end: f64,
    pub amplitude: f64,
    pub points: &'a [SweepPoint],
    pub rhs_evals: usize,
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4000))]
        /// Random --initial strings never panic; accepted states are finite.
        #[test]
        fn initial_parser_never_panics(s in "\\PC{0,40}") {
            if let Ok(y) = initial_state(&[s]) {
                prop_assert!(y.iter().all(|v| v.is_finite()));
            }
        }

        /// Near-misses built from the state names.
        #[test]
        fn initial_lists_are_validated(parts in proptest::collection::vec("(x|yd|theta|phid|speed)?=?[-0-9.e]{0,5}", 0..6)) {
            if let Ok(y) = initial_state(&[parts.join(",")]) {
                prop_assert!(y.iter().all(|v| v.is_finite()));
            }
        }
    }
}
