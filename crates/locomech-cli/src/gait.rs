//! `locomech gait …`: gaits of any kinematic chain — `gait optimize`, the optimal Fourier gait
//! (or the cheapest one reaching a target displacement) under joint bounds and a clearance from
//! the singular set, its cost measured in the robot file's `[metric]` (default: the identity;
//! `--metric` chooses the identity or, for a swimmer, its dissipated power instead).

use crate::common::{self, Format, Numbers, Ui, print_csv, print_json};
use crate::output::{fmt, num};
use crate::robot::{chain_of, load};
use crate::snake::RobotArgs;
use anyhow::{Result, anyhow, bail};
use clap::{Args, Subcommand, ValueEnum};
use locomech::connection::metric::ShapeMetric;
use locomech::gait::optimize::{GaitProblem, Monitor, Objective, Optimum, coefficients, optimize};
use locomech::model::{ChainSpec, MetricChoice, Robot, ViscousChainSpec};
use locomech::system::kinematic::KinematicChain;
use locomech::with_chain;
use serde_json::json;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `locomech gait`.
#[derive(Args)]
pub struct GaitArgs {
    #[command(subcommand)]
    command: GaitCommand,
}

/// The shape metric of the cost (`--metric`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub(crate) enum MetricArg {
    /// The robot file's `[metric]` table (the identity without one).
    #[default]
    File,
    /// The identity.
    Identity,
    /// The power dissipated in the fluid, ḃᵀ M(b) ḃ (viscous chains).
    Power,
}

/// What `gait optimize` maximises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum ObjectiveArg {
    /// Net displacement x(T) per period (initial body frame).
    X,
    /// Net displacement y(T) per period.
    Y,
    /// Net rotation θ(T) per period.
    Theta,
    /// x(T) per unit path length in the shape metric (the robot file's `[metric]` table, else identity).
    Efficiency,
    /// The least path length in the shape metric among the gaits with g(T) = --target.
    Target,
}

impl ObjectiveArg {
    fn objective(self) -> Objective {
        match self {
            Self::X => Objective::X,
            Self::Y => Objective::Y,
            Self::Theta => Objective::Theta,
            Self::Efficiency => Objective::Efficiency,
            Self::Target => Objective::Target,
        }
    }
    pub(crate) fn name(self) -> &'static str {
        match self {
            Self::X => "x",
            Self::Y => "y",
            Self::Theta => "theta",
            Self::Efficiency => "efficiency",
            Self::Target => "target",
        }
    }
}

#[derive(Subcommand)]
enum GaitCommand {
    /// The Fourier gait of order N (all joints) that maximises a displacement per period or an
    /// efficiency, with |b_i| ≤ B and the singularity measure kept above a clearance.
    Optimize {
        #[command(flatten)]
        robot: RobotArgs,
        /// What to maximise (target: the least path length reaching --target).
        #[arg(long, value_enum)]
        objective: ObjectiveArg,
        /// The net displacement g(T) = (x, y, θ) per period that --objective target must reach.
        #[arg(long, value_name = "X,Y,THETA", allow_hyphen_values = true, value_parser = common::list)]
        target: Option<Numbers>,
        /// The largest admissible component of g(T) − target.
        #[arg(long, value_name = "TOL", default_value = "1e-7", allow_hyphen_values = true, value_parser = common::finite)]
        target_tol: f64,
        /// Fourier order of the gait (1 to 5; 1 is an ellipse).
        #[arg(long, value_name = "N", value_parser = common::count)]
        order: usize,
        /// Joint bound B: every joint stays within [−B, B] (radians).
        #[arg(long, value_name = "B", allow_hyphen_values = true, value_parser = common::finite)]
        bound: f64,
        /// Clearance from the singular set: the normalised singularity measure stays above it
        /// in magnitude along the whole gait (in (0, 1)).
        #[arg(long, value_name = "EPS", default_value = "0.1", allow_hyphen_values = true, value_parser = common::finite)]
        clearance: f64,
        /// The most L-BFGS iterations (over every barrier stage and start).
        #[arg(long, value_name = "K", default_value = "3000", value_parser = common::count)]
        max_iter: usize,
        /// Relative tolerance of every reconstruction.
        #[arg(long, default_value = "1e-10", allow_hyphen_values = true, value_parser = common::finite)]
        rtol: f64,
        /// The shape metric of the cost (efficiency, target): the robot file's, the identity,
        /// or a swimmer's dissipated power.
        #[arg(long, value_enum, default_value_t)]
        metric: MetricArg,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
}

/// Runs `locomech gait …`.
pub fn run(args: GaitArgs, ui: &Ui) -> Result<ExitCode> {
    match args.command {
        GaitCommand::Optimize {
            robot,
            objective,
            target,
            target_tol,
            order,
            bound,
            clearance,
            max_iter,
            rtol,
            metric,
            format,
        } => {
            let target = match (objective, target) {
                (ObjectiveArg::Target, Some(t)) => Some(common::exactly::<3>(&t, "--target (x,y,θ)")?),
                (ObjectiveArg::Target, None) => bail!("--objective target needs --target X,Y,THETA"),
                (_, Some(_)) => bail!(
                    "--target is the goal of --objective target, not of --objective {}",
                    objective.name()
                ),
                (_, None) => None,
            };
            let set = Settings {
                objective,
                target,
                target_tol,
                order,
                bound,
                clearance,
                max_iter: max_iter as u64,
                rtol,
                metric,
                format,
            };
            // a robot file may carry the shape metric of the cost
            let (chain, spec) = match robot.file() {
                Some(path) => {
                    let file = load(path)?;
                    let chain = chain_of(&file, path)?;
                    let spec = match file {
                        Robot::Chain(spec) => FileMetric::Chain(spec, path.to_path_buf()),
                        Robot::Viscous(spec) => FileMetric::Viscous(spec, path.to_path_buf()),
                        Robot::OnPlatform(_) | Robot::Mechanical(_) => FileMetric::None,
                    };
                    (chain, spec)
                }
                None => (robot.chain()?, FileMetric::None),
            };
            with_chain!(chain, c => optimize_gait(&c, &spec, &set, ui))
        }
    }
}

/// What to optimise, and how.
pub(crate) struct Settings {
    pub(crate) objective: ObjectiveArg,
    pub(crate) target: Option<[f64; 3]>,
    pub(crate) target_tol: f64,
    pub(crate) order: usize,
    pub(crate) bound: f64,
    pub(crate) clearance: f64,
    pub(crate) max_iter: u64,
    pub(crate) rtol: f64,
    pub(crate) metric: MetricArg,
    pub(crate) format: Format,
}

/// The names of the objectives.
pub(crate) const OBJECTIVES: [&str; 5] = ["x", "y", "theta", "efficiency", "target"];

/// The robot file whose `[metric]` the cost may use.
pub(crate) enum FileMetric {
    /// No file, or a file without a metric of its own.
    None,
    /// A wheeled chain's file.
    Chain(ChainSpec, PathBuf),
    /// A swimmer's file.
    Viscous(ViscousChainSpec, PathBuf),
}

/// The shape metric of the cost and its name: `--metric`, else the file's `[metric]`, else the
/// identity.
fn shape_metric<const NB: usize>(
    chain: &KinematicChain<NB>,
    file: &FileMetric,
    arg: MetricArg,
) -> Result<(ShapeMetric<NB>, &'static str)> {
    let power = || {
        chain.power_metric().map(|m| (m, "power")).ok_or_else(|| {
            anyhow!("--metric power: a wheeled chain dissipates no power; the power metric is the cost of viscous-chain robot files")
        })
    };
    let identity = Ok((ShapeMetric::identity(), "identity"));
    match (arg, file) {
        (MetricArg::Identity, _) | (MetricArg::File, FileMetric::None) => identity,
        (MetricArg::Power, _) => power(),
        (MetricArg::File, FileMetric::Chain(spec, path)) => {
            match spec.metric::<NB>().map_err(|e| anyhow!("{}: {e}", path.display()))? {
                Some(g) => Ok((ShapeMetric::Constant(g), "constant")),
                None => identity,
            }
        }
        (MetricArg::File, FileMetric::Viscous(spec, path)) => {
            match spec.metric::<NB>().map_err(|e| anyhow!("{}: {e}", path.display()))? {
                Some(MetricChoice::Constant(g)) => Ok((ShapeMetric::Constant(g), "constant")),
                Some(MetricChoice::Power) => power(),
                None => identity,
            }
        }
    }
}

/// The optimisation problem of these settings on a chain, and the name of its cost's metric.
///
/// # Errors
/// Settings the library rejects (an order, bound, clearance or tolerance out of range), or a
/// metric the robot cannot have.
pub(crate) fn problem<const NB: usize>(
    chain: &KinematicChain<NB>,
    file: &FileMetric,
    set: &Settings,
) -> Result<(GaitProblem<NB>, &'static str)> {
    let problem = match set.target {
        Some(t) => {
            GaitProblem::<NB>::reach(t, set.order, set.bound, set.clearance)?.with_target_tolerance(set.target_tol)?
        }
        None => GaitProblem::<NB>::new(set.objective.objective(), set.order, set.bound, set.clearance)?,
    };
    let (metric, metric_name) = shape_metric(chain, file, set.metric)?;
    let problem = problem
        .with_max_iter(set.max_iter)?
        .with_rtol(set.rtol)?
        .with_shape_metric(metric)?;
    Ok((problem, metric_name))
}

fn optimize_gait<const NB: usize>(
    chain: &KinematicChain<NB>,
    file: &FileMetric,
    set: &Settings,
    ui: &Ui,
) -> Result<ExitCode> {
    let (problem, metric_name) = problem(chain, file, set)?;
    let bar = ui.spinner("optimising the gait");
    let shown = bar.clone();
    let monitor: Monitor = Box::new(move |p| {
        shown.set_message(format!(
            "optimising the gait: iteration {}/{}, barrier stage {}/{}, cost {}",
            p.iterations,
            p.max_iter,
            p.stage.0 + 1,
            p.stage.1,
            fmt(p.cost)
        ));
    });
    let start = std::time::Instant::now();
    let result = optimize(chain, &problem, Some(monitor));
    bar.finish_and_clear();
    let o = result?;
    ui.detail(format!("optimised in {:.3} s", start.elapsed().as_secs_f64()));
    if !o.converged {
        errln!(
            "warning: the optimiser did not converge: {}; the gait printed is the best feasible one found",
            o.stop
        );
    }
    print_optimum(&o, set, metric_name)?;
    Ok(ExitCode::SUCCESS)
}

/// The largest component of `g(T) − target`.
fn residual<const NB: usize>(o: &Optimum<NB>, t: [f64; 3]) -> f64 {
    o.displacement
        .iter()
        .zip(t)
        .map(|(d, t)| (d - t).abs())
        .fold(0.0, f64::max)
}

fn print_optimum<const NB: usize>(o: &Optimum<NB>, set: &Settings, metric: &str) -> Result<()> {
    match set.format {
        Format::Json => print_json(&json!({
            "gait": o.gait,
            "displacement": o.displacement,
            "cost": o.cost,
            "metric": metric,
            "efficiency": o.efficiency,
            "iterations": o.iterations,
            "converged": o.converged,
            "objective": set.objective.name(),
            "order": set.order,
            "bound": set.bound,
            "clearance": set.clearance,
            "stop": o.stop,
            "target": set.target,
            "target_tol": set.target.map(|_| set.target_tol),
            "residual": set.target.map(|t| residual(o, t)),
            "slacks": o.slacks.iter().map(|s| json!({"constraint": s.constraint, "slack": s.slack, "phase": s.phase})).collect::<Vec<_>>(),
        })),
        Format::Csv => {
            let mut header: Vec<String> = [
                "objective",
                "order",
                "bound",
                "clearance",
                "displacement_x",
                "displacement_y",
                "displacement_theta",
                "cost",
                "efficiency",
                "iterations",
                "converged",
            ]
            .iter()
            .map(|s| s.to_string())
            .collect();
            header.extend((1..=NB).map(|i| format!("mean_{i}")));
            for k in 1..=o.gait.order() {
                header.extend((1..=NB).map(|i| format!("cos{k}_{i}")));
                header.extend((1..=NB).map(|i| format!("sin{k}_{i}")));
            }
            let mut row = vec![
                set.objective.name().to_string(),
                set.order.to_string(),
                num(set.bound),
                num(set.clearance),
            ];
            row.extend(o.displacement.iter().map(|v| num(*v)));
            row.extend([
                num(o.cost),
                num(o.efficiency),
                o.iterations.to_string(),
                o.converged.to_string(),
            ]);
            row.extend(coefficients(&o.gait).iter().map(|v| num(*v)));
            let header: Vec<&str> = header.iter().map(String::as_str).collect();
            print_csv(&header, &[row])
        }
        Format::Table => {
            outln!(
                "optimal order-{} gait for {} (|b_i| ≤ {}, clearance {})",
                set.order,
                set.objective.name(),
                num(set.bound),
                num(set.clearance)
            );
            if let Some(t) = set.target {
                outln!(
                    "target g(T)         x {}   y {}   θ {}   (reached within {})",
                    fmt(t[0]),
                    fmt(t[1]),
                    fmt(t[2]),
                    fmt(residual(o, t))
                );
            }
            let d = o.displacement;
            outln!(
                "displacement g(T)   x {}   y {}   θ {}",
                fmt(d[0]),
                fmt(d[1]),
                fmt(d[2])
            );
            outln!("path length (cost)  {}   (metric: {metric})", fmt(o.cost));
            outln!("efficiency x/L      {}", fmt(o.efficiency));
            outln!(
                "iterations          {} ({})",
                o.iterations,
                if o.converged { "converged" } else { "not converged" }
            );
            let row = |v: &[f64]| v.iter().map(|x| format!("{:>12}", fmt(*x))).collect::<String>();
            outln!("mean                {}", row(&o.gait.mean()));
            for (k, (c, s)) in o.gait.cos().iter().zip(o.gait.sin()).enumerate() {
                outln!("cos {}               {}", k + 1, row(c));
                outln!("sin {}               {}", k + 1, row(s));
            }
            for s in &o.slacks {
                outln!("slack {:<32} {}", s.constraint, fmt(s.slack));
            }
            Ok(())
        }
    }
}
