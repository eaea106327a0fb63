//! `locomech platform design`: platform inputs designed for a passive robot — the input a wanted
//! gait requires (`--gait`), the least-effort input around a loop of a given signed area or net
//! displacement (`--area`, `--displacement`), and for the beanie the most efficient platform
//! amplitude and frequency (`--beanie`).

use super::SystemArgs;
use crate::common::{self, Format, Numbers, Ui, exactly, print_csv, print_json};
use crate::output::{fmt, num};
use anyhow::{Result, bail};
use clap::{Args, ValueEnum};
use locomech::analysis::design::beanie::{self, BeanieDesign, BeanieProblem, Law};
use locomech::analysis::design::{
    Effort, Evaluation, LoopDesign, LoopProblem, Target, design, drive_gain, evaluate, signed_area,
};
use locomech::connection::LocalConnection;
use locomech::gait::optimize::Monitor;
use locomech::gait::{FourierGait, Gait, push};
use locomech::ode::OdeOptions;
use locomech::system::platform::OnPlatform;
use locomech::system::wheeled_chain::WheeledChain;
use serde_json::{Value, json};
use std::f64::consts::TAU;
use std::path::PathBuf;
use std::process::ExitCode;

/// Which platform effort is minimised (a flag value).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum EffortArg {
    /// ∫|ẍ_p|² dt, the inertial platform acceleration.
    #[default]
    Acceleration,
    /// ∫|ẋ_p|² dt, the inertial platform velocity (constant drift removed).
    Velocity,
}

impl EffortArg {
    fn effort(self) -> Effort {
        match self {
            Self::Acceleration => Effort::Acceleration,
            Self::Velocity => Effort::Velocity,
        }
    }
    fn name(self) -> &'static str {
        match self {
            Self::Acceleration => "acceleration",
            Self::Velocity => "velocity",
        }
    }
}

/// The beanie's platform laws (a flag value).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum LawArg {
    /// (x_p, y_p) = Rot(θ)(0, A sin ωt), across the beanie's heading.
    HeadingLocked,
    /// (x_p, y_p) = (0, A sin ωt), along a fixed axis.
    FixedAxis,
    /// Both, side by side.
    #[default]
    Both,
}

impl LawArg {
    fn laws(self) -> Vec<Law> {
        match self {
            Self::HeadingLocked => vec![Law::HeadingLocked],
            Self::FixedAxis => vec![Law::FixedAxis],
            Self::Both => Law::BOTH.to_vec(),
        }
    }
}

/// Arguments of `locomech platform design`.
#[derive(Args, Debug)]
#[command(group(clap::ArgGroup::new("mode").required(true).args(["area", "displacement", "gait", "beanie"])))]
pub struct DesignArgs {
    /// Least-effort loop of this signed area ½∮(α1 dα2 − α2 dα1) (rad²; positive:
    /// counter-clockwise).
    #[arg(long, value_name = "A", allow_hyphen_values = true, value_parser = common::finite)]
    area: Option<f64>,
    /// Least-effort loop whose net displacement per cycle has this component: x=V, y=V or
    /// theta=V (initial body frame of link 1).
    #[arg(long, value_name = "x=V|y=V|theta=V", allow_hyphen_values = true)]
    displacement: Option<String>,
    /// The required platform input of a wanted joint gait (the JSON Fourier form `snake gait
    /// --gait` accepts; its omega sets the period), with its efforts.
    #[arg(long, value_name = "FILE.json")]
    gait: Option<PathBuf>,
    /// The beanie instead: the platform amplitude and frequency with the most forward momentum
    /// per unit of platform work over --t-end.
    #[arg(long)]
    beanie: bool,
    /// The effort minimised (and reported first).
    #[arg(long, value_enum, default_value_t)]
    effort: EffortArg,
    /// Period T of the loop (time units).
    #[arg(long, value_name = "T", default_value = "6.283185307179586", allow_hyphen_values = true, value_parser = common::finite)]
    period: f64,
    /// Fourier order of the loop (1 to 5; 1 is an ellipse).
    #[arg(long, value_name = "N", default_value = "2", value_parser = common::count)]
    order: usize,
    /// Joint bound B: both joints stay within [−B, B] (radians).
    #[arg(long, value_name = "B", default_value = "2", allow_hyphen_values = true, value_parser = common::finite)]
    bound: f64,
    /// Clearance from the singular sets of A_int and A_ext: both normalised measures stay above
    /// it in magnitude along the whole loop (in (0, 1); larger: a less sensitive open-loop drive).
    #[arg(long, value_name = "EPS", default_value = "0.1", allow_hyphen_values = true, value_parser = common::finite)]
    clearance: f64,
    /// The most L-BFGS iterations (over every barrier stage).
    #[arg(long, value_name = "K", default_value = "3000", value_parser = common::count)]
    max_iter: usize,
    /// Start from a circle about this centre only (default: the best of a 7×7 grid).
    #[arg(long, value_name = "C1,C2", allow_hyphen_values = true, value_parser = common::list)]
    center: Option<Numbers>,
    /// Phases per cycle of the effort quadrature (even, 32 to 4096); the design is reported on
    /// twice as many.
    #[arg(long, value_name = "M", default_value = "128", value_parser = common::count)]
    samples: usize,
    /// Beanie: the platform laws compared.
    #[arg(long, value_enum, default_value_t, requires = "beanie")]
    law: LawArg,
    /// Beanie: the final time T (the momentum is averaged over the final three periods).
    #[arg(long = "t-end", value_name = "T", requires = "beanie", allow_hyphen_values = true, value_parser = common::finite)]
    t_end: Option<f64>,
    /// Beanie: the amplitudes searched, LO,HI.
    #[arg(long, value_name = "LO,HI", default_value = "0.2,1.5", requires = "beanie", allow_hyphen_values = true, value_parser = common::list)]
    amplitude: Numbers,
    /// Beanie: the angular frequencies searched, LO,HI.
    #[arg(long, value_name = "LO,HI", default_value = "0.5,2.5", requires = "beanie", allow_hyphen_values = true, value_parser = common::list)]
    frequency: Numbers,
    /// Beanie: grid points per axis before the Nelder–Mead refinement (2 to 50).
    #[arg(long, value_name = "N", default_value = "7", requires = "beanie", value_parser = common::count)]
    grid: usize,
    /// The robot on its platform (with --beanie, --param takes the beanie's m, B, C, k, a and
    /// the platform mass M).
    #[command(flatten)]
    system: SystemArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    format: Format,
}

/// The target of `--displacement x=V`.
fn displacement_target(spec: &str) -> Result<Target> {
    let Some((name, value)) = spec.split_once('=') else {
        bail!("invalid --displacement '{spec}': expected x=V, y=V or theta=V");
    };
    let component = match name.trim() {
        "x" => 0,
        "y" => 1,
        "theta" => 2,
        other => bail!("invalid --displacement '{spec}': unknown component '{other}' (x, y or theta)"),
    };
    let value = common::number(value, "--displacement")?;
    Ok(Target::Displacement { component, value })
}

const COMPONENTS: [&str; 3] = ["x", "y", "theta"];

/// Runs `locomech platform design`.
pub fn run(args: DesignArgs, ui: &Ui) -> Result<ExitCode> {
    if args.beanie {
        return beanie_design(&args, ui);
    }
    let sys = args.system.two_joints(
        "design",
        "its two platform velocities must determine both joint velocities",
    )?;
    if let Some(path) = &args.gait {
        return gait_input(&sys, path, &args);
    }
    let target = match (&args.area, &args.displacement) {
        (Some(a), None) => Target::Area(*a),
        (None, Some(d)) => displacement_target(d)?,
        _ => bail!("give one of --area A and --displacement x=V"),
    };
    let mut problem = LoopProblem::new(
        args.effort.effort(),
        target,
        args.period,
        args.order,
        args.bound,
        args.clearance,
    )?
    .with_max_iter(args.max_iter as u64)?
    .with_samples(args.samples)?;
    if let Some(c) = &args.center {
        problem = problem.with_center(exactly::<2>(c, "--center C1,C2")?)?;
    }
    let bar = ui.spinner("designing the platform input");
    let shown = bar.clone();
    let monitor: Monitor = Box::new(move |p| {
        shown.set_message(format!(
            "designing the platform input: iteration {}/{}, barrier stage {}/{}, cost {}",
            p.iterations,
            p.max_iter,
            p.stage.0 + 1,
            p.stage.1,
            fmt(p.cost)
        ));
    });
    let start = std::time::Instant::now();
    let result = design(&sys, &problem, Some(monitor));
    bar.finish_and_clear();
    let d = result?;
    ui.detail(format!("designed in {:.3} s", start.elapsed().as_secs_f64()));
    if !d.converged {
        errln!(
            "warning: the optimiser did not converge: {}; the loop printed is the best feasible one found",
            d.stop
        );
    }
    if d.drive_gain > GAIN_WARNING {
        errln!(
            "warning: driven open loop, this input amplifies shape errors up to {:.1e}-fold within a cycle (the loop runs close to the singular set of A_ext); a larger --clearance gives a less sensitive input",
            d.drive_gain
        );
    }
    print_design(&d, &problem, &args)?;
    Ok(ExitCode::SUCCESS)
}

/// Drive gains above this are reported as a warning.
const GAIN_WARNING: f64 = 1e6;

fn target_json(t: Target) -> Value {
    match t {
        Target::Area(a) => json!({"area": a}),
        Target::Displacement { component, value } => json!({
            "displacement": {"component": COMPONENTS.get(component).copied().unwrap_or("?"), "value": value}
        }),
    }
}

fn samples_json(e: &Evaluation) -> Value {
    Value::Array(
        e.nodes
            .iter()
            .map(|n| {
                json!({
                    "t": n.t,
                    "shape": n.shape,
                    "body_velocity": n.body_velocity,
                    "heading": n.heading,
                    "velocity": n.velocity,
                    "acceleration": n.acceleration,
                })
            })
            .collect(),
    )
}

const SAMPLE_CSV: [&str; 10] = [
    "t", "alpha1", "alpha2", "u_p_dot", "v_p_dot", "theta", "x_p_dot", "y_p_dot", "x_p_ddot", "y_p_ddot",
];

fn print_samples_csv(e: &Evaluation) -> Result<()> {
    let rows: Vec<Vec<String>> = e
        .nodes
        .iter()
        .map(|n| {
            [
                n.t,
                n.shape[0],
                n.shape[1],
                n.body_velocity[0],
                n.body_velocity[1],
                n.heading,
                n.velocity[0],
                n.velocity[1],
                n.acceleration[0],
                n.acceleration[1],
            ]
            .iter()
            .map(|v| num(*v))
            .collect()
        })
        .collect();
    print_csv(&SAMPLE_CSV, &rows)
}

fn print_design(d: &LoopDesign, problem: &LoopProblem, args: &DesignArgs) -> Result<()> {
    let e = &d.evaluation;
    match args.format {
        Format::Json => print_json(&json!({
            "effort_kind": args.effort.name(),
            "target": target_json(problem.target()),
            "period": problem.period(),
            "order": problem.order(),
            "bound": problem.bound(),
            "clearance": problem.clearance(),
            "gait": d.gait,
            "naive_gait": d.naive,
            "effort": d.effort,
            "naive_effort": d.naive_effort,
            "efforts": {"acceleration": e.acceleration_effort, "velocity": e.velocity_effort},
            "achieved": d.achieved,
            "area": signed_area(&d.gait).0,
            "displacement": d.displacement,
            "gauge_velocity": e.gauge,
            "drive_gain": d.drive_gain,
            "iterations": d.iterations,
            "converged": d.converged,
            "stop": d.stop,
            "slacks": d.slacks.iter().map(|s| json!({"constraint": s.constraint, "slack": s.slack, "phase": s.phase})).collect::<Vec<_>>(),
            "input": d.input.series,
            "samples": samples_json(e),
        })),
        Format::Csv => print_samples_csv(e),
        Format::Table => {
            outln!(
                "least-{} platform input, order {}, period {} (|α_i| ≤ {}, clearance {})",
                args.effort.name(),
                problem.order(),
                num(problem.period()),
                num(problem.bound()),
                num(problem.clearance())
            );
            match problem.target() {
                Target::Area(a) => outln!("target signed area  {}   achieved {}", fmt(a), fmt(d.achieved)),
                Target::Displacement { component, value } => outln!(
                    "target {:<13}{}   achieved {}",
                    COMPONENTS.get(component).copied().unwrap_or("?"),
                    fmt(value),
                    fmt(d.achieved)
                ),
            }
            outln!(
                "effort              {}   (naive circle {}, ratio {})",
                fmt(d.effort),
                fmt(d.naive_effort),
                fmt(d.effort / d.naive_effort)
            );
            outln!(
                "both efforts        acceleration {}   velocity {}",
                fmt(e.acceleration_effort),
                fmt(e.velocity_effort)
            );
            let g = d.displacement;
            outln!(
                "displacement g(T)   x {}   y {}   θ {}",
                fmt(g[0]),
                fmt(g[1]),
                fmt(g[2])
            );
            outln!("drive gain          {}", fmt(d.drive_gain));
            outln!(
                "iterations          {} ({})",
                d.iterations,
                if d.converged { "converged" } else { "not converged" }
            );
            let row = |v: &[f64]| v.iter().map(|x| format!("{:>12}", fmt(*x))).collect::<String>();
            outln!("mean                {}", row(&d.gait.mean()));
            for (k, (c, s)) in d.gait.cos().iter().zip(d.gait.sin()).enumerate() {
                outln!("cos {}               {}", k + 1, row(c));
                outln!("sin {}               {}", k + 1, row(s));
            }
            for s in &d.slacks {
                outln!("slack {:<42} {}", s.constraint, fmt(s.slack));
            }
            Ok(())
        }
    }
}

/// `--gait`: the required input of a wanted gait, its efforts, and whether the passive robot can
/// be driven along it.
fn gait_input(sys: &OnPlatform<WheeledChain, 3>, path: &std::path::Path, args: &DesignArgs) -> Result<ExitCode> {
    let gait: FourierGait<2> = crate::snake::read_gait::<2>(path)?;
    let n = args.samples;
    if !(32..=locomech::analysis::design::MAX_SAMPLES).contains(&n) || !n.is_multiple_of(2) {
        bail!(
            "invalid --samples '{n}': the phases per cycle must be even, from 32 to {}",
            locomech::analysis::design::MAX_SAMPLES
        );
    }
    let opts = OdeOptions::with_tolerances(1e-11, 1e-13);
    let out = locomech::gait::reconstruct(sys.robot(), &gait, &opts)?;
    let displacement: [f64; 3] = out.displacement.into();
    // the smallest normalised measures along the gait
    let m = 4096;
    let (mut int_min, mut ext_min) = (f64::INFINITY, f64::INFINITY);
    let (mut int_sign, mut ext_sign) = (std::collections::BTreeSet::new(), std::collections::BTreeSet::new());
    for k in 0..m {
        let b = gait.shape_at_phase(TAU * k as f64 / m as f64);
        let s = sys.robot().singularity_measure(&b);
        let e = sys.invertibility([b[0], b[1]]).unwrap_or(0.0);
        int_min = int_min.min(s.abs());
        ext_min = ext_min.min(e.abs());
        int_sign.insert(s > 0.0);
        ext_sign.insert(e > 0.0);
    }
    let drivable = int_sign.len() == 1 && ext_sign.len() == 1;
    // efforts and the full platform motion where the connections are regular on every node;
    // otherwise the body-frame input alone, with removable crossings resolved
    let evaluation = evaluate(sys, &gait, args.effort.effort(), n).ok();
    let gain = if drivable {
        drive_gain(sys, &gait, 4 * n).ok()
    } else {
        None
    };
    let note = match (&evaluation, drivable) {
        (Some(_), true) => "the passive robot can be driven along this gait by the platform input (drive_gain: the open-loop sensitivity)".to_string(),
        (_, false) => format!(
            "the gait crosses a singular set (smallest |σ_int| {}, smallest |det_n A_ext| {}): the input is the platform motion that accompanies the gait, but a passive robot cannot be driven through the crossing by it",
            num(int_min),
            num(ext_min)
        ),
        (None, true) => "the connections are singular at a quadrature node: efforts unavailable".to_string(),
    };
    let pushed = if evaluation.is_none() {
        Some(push(sys, &gait, n, &opts)?)
    } else {
        None
    };
    match args.format {
        Format::Json => {
            let samples = match (&evaluation, &pushed) {
                (Some(e), _) => samples_json(e),
                (None, Some(p)) => Value::Array(
                    p.series
                        .iter()
                        .map(|(t, b, v)| json!({"t": t, "shape": b, "body_velocity": v}))
                        .collect(),
                ),
                (None, None) => Value::Null,
            };
            print_json(&json!({
                "gait": gait,
                "period": TAU / gait.omega(),
                "effort_kind": args.effort.name(),
                "effort": evaluation.as_ref().map(|e| match args.effort { EffortArg::Acceleration => e.acceleration_effort, EffortArg::Velocity => e.velocity_effort }),
                "efforts": evaluation.as_ref().map(|e| json!({"acceleration": e.acceleration_effort, "velocity": e.velocity_effort})),
                "gauge_velocity": evaluation.as_ref().map(|e| e.gauge),
                "area": signed_area(&gait).0,
                "displacement": displacement,
                "min_internal_measure": int_min,
                "min_invertibility": ext_min,
                "drivable": drivable,
                "drive_gain": gain,
                "note": note,
                "samples": samples,
            }))?;
        }
        Format::Csv => match (&evaluation, &pushed) {
            (Some(e), _) => print_samples_csv(e)?,
            (None, Some(p)) => print_csv(
                &["t", "alpha1", "alpha2", "u_p_dot", "v_p_dot"],
                &p.series
                    .iter()
                    .map(|(t, b, v)| [*t, b[0], b[1], v[0], v[1]].iter().map(|x| num(*x)).collect())
                    .collect::<Vec<_>>(),
            )?,
            (None, None) => {}
        },
        Format::Table => {
            outln!(
                "required platform input of the gait (period {})",
                num(TAU / gait.omega())
            );
            match &evaluation {
                Some(e) => outln!(
                    "efforts             acceleration {}   velocity {}",
                    fmt(e.acceleration_effort),
                    fmt(e.velocity_effort)
                ),
                None => outln!("efforts             unavailable"),
            }
            outln!("signed area         {}", fmt(signed_area(&gait).0));
            let g = displacement;
            outln!(
                "displacement g(T)   x {}   y {}   θ {}",
                fmt(g[0]),
                fmt(g[1]),
                fmt(g[2])
            );
            outln!("smallest |σ_int|    {}", fmt(int_min));
            outln!("smallest |det_n A_ext| {}", fmt(ext_min));
            if let Some(g) = gain {
                outln!("drive gain          {}", fmt(g));
            }
            outln!("{note}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `--beanie`: the best amplitude and frequency for each law.
fn beanie_design(args: &DesignArgs, ui: &Ui) -> Result<ExitCode> {
    if args.system.robot.is_some() {
        bail!(
            "--beanie designs the paper's beanie (set its parameters with --param m=…,B=…,C=…,k=…,a=…,M=…); --robot does not apply"
        );
    }
    let Some(t_end) = args.t_end else {
        bail!("--beanie needs --t-end T");
    };
    let (b, mm) = crate::beanie::system(&common::params(&args.system.params, &crate::beanie::PARAM_NAMES)?)?;
    let amplitude = exactly::<2>(&args.amplitude, "--amplitude LO,HI")?;
    let frequency = exactly::<2>(&args.frequency, "--frequency LO,HI")?;
    let problem = BeanieProblem::new(b, mm, t_end, amplitude, frequency)?
        .with_grid(args.grid)?
        .with_max_iter(args.max_iter.min(200) as u64);
    let bar = ui.spinner("designing the platform motion");
    let mut designs = Vec::new();
    for law in args.law.laws() {
        let shown = bar.clone();
        let name = law.name();
        let progress =
            move |k: usize| shown.set_message(format!("designing the {name} platform motion: {k} simulations"));
        designs.push(beanie::design(&problem, law, Some(&progress))?);
    }
    bar.finish_and_clear();
    for d in designs.iter().filter(|d| d.on_boundary) {
        ui.info(format!(
            "note: the {} optimum (A = {}, ω = {}) lies on the edge of the box searched: the box, not the beanie, bounds it",
            d.law.name(),
            num(d.best.amplitude),
            num(d.best.omega)
        ));
    }
    print_beanie(&designs, &problem, args.format)?;
    Ok(ExitCode::SUCCESS)
}

fn beanie_json(d: &BeanieDesign) -> Value {
    json!({
        "law": d.law.name(),
        "amplitude": d.best.amplitude,
        "omega": d.best.omega,
        "momentum": d.best.momentum,
        "work": d.best.work,
        "net_work": d.best.net_work,
        "efficiency": d.best.efficiency,
        "grid_best": d.grid_best,
        "iterations": d.iterations,
        "evaluations": d.evaluations,
        "converged": d.converged,
        "on_boundary": d.on_boundary,
    })
}

fn print_beanie(designs: &[BeanieDesign], problem: &BeanieProblem, format: Format) -> Result<()> {
    let best = designs
        .iter()
        .max_by(|a, b| a.best.efficiency.total_cmp(&b.best.efficiency))
        .map(|d| d.law.name());
    match format {
        Format::Json => print_json(&json!({
            "t_end": problem.t_end(),
            "amplitude_range": problem.amplitude(),
            "frequency_range": problem.frequency(),
            "grid": problem.grid(),
            "beanie": problem.beanie(),
            "platform_mass": problem.platform_mass(),
            "designs": designs.iter().map(beanie_json).collect::<Vec<_>>(),
            "best_law": best,
        })),
        Format::Csv => print_csv(
            &[
                "law",
                "amplitude",
                "omega",
                "momentum",
                "work",
                "net_work",
                "efficiency",
                "iterations",
                "evaluations",
                "converged",
                "on_boundary",
            ],
            &designs
                .iter()
                .map(|d| {
                    let mut row = vec![d.law.name().to_string()];
                    row.extend(
                        [
                            d.best.amplitude,
                            d.best.omega,
                            d.best.momentum,
                            d.best.work,
                            d.best.net_work,
                            d.best.efficiency,
                        ]
                        .iter()
                        .map(|v| num(*v)),
                    );
                    row.extend([
                        d.iterations.to_string(),
                        d.evaluations.to_string(),
                        d.converged.to_string(),
                        d.on_boundary.to_string(),
                    ]);
                    row
                })
                .collect::<Vec<_>>(),
        ),
        Format::Table => {
            outln!(
                "most forward momentum per unit platform work over T = {} (A in [{}, {}], ω in [{}, {}])",
                num(problem.t_end()),
                num(problem.amplitude()[0]),
                num(problem.amplitude()[1]),
                num(problem.frequency()[0]),
                num(problem.frequency()[1])
            );
            outln!(
                "{:<16}{:>12}{:>12}{:>14}{:>14}{:>14}",
                "law",
                "A",
                "ω",
                "momentum",
                "work",
                "efficiency"
            );
            for d in designs {
                outln!(
                    "{:<16}{:>12}{:>12}{:>14}{:>14}{:>14}",
                    d.law.name(),
                    fmt(d.best.amplitude),
                    fmt(d.best.omega),
                    fmt(d.best.momentum),
                    fmt(d.best.work),
                    fmt(d.best.efficiency)
                );
            }
            if let Some(b) = best {
                outln!("most efficient law: {b}");
            }
            Ok(())
        }
    }
}
