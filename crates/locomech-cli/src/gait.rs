//! `locomech gait …`: gaits of any kinematic chain — `gait optimize`, the optimal Fourier gait
//! under joint bounds and a clearance from the singular set.

use crate::common::{self, Format, Ui, print_csv, print_json};
use crate::output::{fmt, num};
use crate::snake::RobotArgs;
use anyhow::Result;
use clap::{Args, Subcommand, ValueEnum};
use locomech::gait::optimize::{GaitProblem, Monitor, Objective, Optimum, coefficients, optimize};
use locomech::system::wheeled_chain::WheeledChain;
use locomech::with_chain;
use serde_json::json;
use std::process::ExitCode;

/// Arguments of `locomech gait`.
#[derive(Args)]
pub struct GaitArgs {
    #[command(subcommand)]
    command: GaitCommand,
}

/// What `gait optimize` maximises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ObjectiveArg {
    /// Net displacement x(T) per period (initial body frame).
    X,
    /// Net displacement y(T) per period.
    Y,
    /// Net rotation θ(T) per period.
    Theta,
    /// x(T) per unit path length in the shape metric (identity).
    Efficiency,
}

impl ObjectiveArg {
    fn objective(self) -> Objective {
        match self {
            Self::X => Objective::X,
            Self::Y => Objective::Y,
            Self::Theta => Objective::Theta,
            Self::Efficiency => Objective::Efficiency,
        }
    }
    fn name(self) -> &'static str {
        match self {
            Self::X => "x",
            Self::Y => "y",
            Self::Theta => "theta",
            Self::Efficiency => "efficiency",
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
        /// What to maximise.
        #[arg(long, value_enum)]
        objective: ObjectiveArg,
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
            order,
            bound,
            clearance,
            max_iter,
            rtol,
            format,
        } => {
            let set = Settings {
                objective,
                order,
                bound,
                clearance,
                max_iter: max_iter as u64,
                rtol,
                format,
            };
            with_chain!(robot.chain()?, c => optimize_gait(&c, &set, ui))
        }
    }
}

struct Settings {
    objective: ObjectiveArg,
    order: usize,
    bound: f64,
    clearance: f64,
    max_iter: u64,
    rtol: f64,
    format: Format,
}

fn optimize_gait<const NB: usize>(chain: &WheeledChain<NB>, set: &Settings, ui: &Ui) -> Result<ExitCode> {
    let problem = GaitProblem::<NB>::new(set.objective.objective(), set.order, set.bound, set.clearance)?
        .with_max_iter(set.max_iter)?
        .with_rtol(set.rtol)?;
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
    print_optimum(&o, set)?;
    Ok(ExitCode::SUCCESS)
}

fn print_optimum<const NB: usize>(o: &Optimum<NB>, set: &Settings) -> Result<()> {
    match set.format {
        Format::Json => print_json(&json!({
            "gait": o.gait,
            "displacement": o.displacement,
            "cost": o.cost,
            "efficiency": o.efficiency,
            "iterations": o.iterations,
            "converged": o.converged,
            "objective": set.objective.name(),
            "order": set.order,
            "bound": set.bound,
            "clearance": set.clearance,
            "stop": o.stop,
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
            let d = o.displacement;
            outln!(
                "displacement g(T)   x {}   y {}   θ {}",
                fmt(d[0]),
                fmt(d[1]),
                fmt(d[2])
            );
            outln!("path length (cost)  {}", fmt(o.cost));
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
