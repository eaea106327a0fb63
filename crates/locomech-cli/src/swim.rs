//! `locomech swim …`: swimmers (robot files of kind `viscous-chain`) in a moving fluid —
//! `swim simulate` integrates the world pose of a swimmer running a gait in still fluid, a
//! uniform flow, a shear `u = (γ y, 0)` or any linear flow; `swim inverse` finds the
//! least-norm incompressible linear flow that makes a passive swimmer with elastic joints
//! perform a gait; `swim average` gives the representative system over a range of headings
//! (the heading-averaged connection, its exterior derivative, drift and heading rate).

use crate::common::{self, Format, Numbers, exactly, print_csv, print_json};
use crate::output::{fmt, num};
use crate::robot::load;
use crate::snake::{lags, read_gait, values};
use anyhow::{Result, anyhow, bail};
use clap::{Args, Subcommand, ValueEnum};
use locomech::analysis::swim::average::{HEADING_NODES, HeadingRange, heading_average};
use locomech::analysis::swim::elastic::{ElasticSwimmer, InverseFlow, inverse_flow};
use locomech::analysis::swim::{LinearFlow, RigidShape, Swim, swim};
use locomech::gait::{FourierGait, Gait};
use locomech::lie::Pose;
use locomech::model::Robot;
use locomech::ode::OdeOptions;
use locomech::system::viscous_chain::ViscousChain;
use locomech::with_chain;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `locomech swim`.
#[derive(Args)]
pub struct SwimArgs {
    #[command(subcommand)]
    command: SwimCommand,
}

/// The background flow.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
enum FlowArg {
    /// Still fluid.
    #[default]
    None,
    /// A uniform flow U = --velocity.
    Uniform,
    /// The shear u = (γ y, 0), γ = --rate (plus --velocity, if given).
    Shear,
    /// u = U + G X with G = --gradient (plus U = --velocity, if given).
    Linear,
}

/// The background-flow flags of `swim simulate` and `swim average`.
#[derive(Args)]
struct FlowArgs {
    /// The background flow.
    #[arg(long, value_enum, default_value_t)]
    flow: FlowArg,
    /// Shear rate γ of --flow shear (1/time).
    #[arg(long, value_name = "γ", allow_hyphen_values = true, value_parser = common::finite)]
    rate: Option<f64>,
    /// Flow velocity Ux,Uy at the origin: --flow uniform, or added to shear and linear flows.
    #[arg(long, value_name = "UX,UY", allow_hyphen_values = true, value_parser = common::list)]
    velocity: Option<Numbers>,
    /// Velocity gradient G11,G12,G21,G22 (G_rc = ∂u_r/∂X_c) of --flow linear.
    #[arg(long, value_name = "G11,G12,G21,G22", allow_hyphen_values = true, value_parser = common::list)]
    gradient: Option<Numbers>,
}

#[derive(Subcommand)]
enum SwimCommand {
    /// The motion of a swimmer running a gait in a background flow: world pose and shape at
    /// equal time steps, and the world-frame displacement.
    Simulate {
        /// A robot file of kind viscous-chain (see docs/robot-files.md).
        #[arg(long, value_name = "FILE.toml")]
        robot: PathBuf,
        #[command(flatten)]
        flow: FlowArgs,
        /// Amplitudes B1,B2,… (one per joint; all zero: the shape is held at --center).
        #[arg(
            long,
            value_name = "B1,B2,…",
            allow_hyphen_values = true,
            required_unless_present = "gait",
            value_parser = common::list
        )]
        amplitude: Option<Numbers>,
        /// Phase lags φ2,… of joints 2, … behind joint 1 (radians).
        #[arg(
            long,
            value_name = "PHI,…",
            allow_hyphen_values = true,
            required_unless_present = "gait",
            value_parser = common::list
        )]
        phase: Option<Numbers>,
        /// Centre c1,c2,… [default: 0 for every joint].
        #[arg(long, value_name = "C1,C2,…", allow_hyphen_values = true, value_parser = common::list)]
        center: Option<Numbers>,
        /// A Fourier gait (the JSON of snake gait and gait optimize) instead of
        /// --amplitude/--phase/--center.
        #[arg(long, value_name = "FILE.json", conflicts_with_all = ["amplitude", "phase", "center", "frequency"])]
        gait: Option<PathBuf>,
        /// Angular frequency ω of the gait (rad per unit time).
        #[arg(long, value_name = "W", default_value = "1", allow_hyphen_values = true, value_parser = common::finite)]
        frequency: f64,
        /// The start pose x,y,θ of the body frame in the world.
        #[arg(long, value_name = "X,Y,THETA", allow_hyphen_values = true, value_parser = common::list)]
        start: Option<Numbers>,
        /// Final time.
        #[arg(long, value_name = "T", allow_hyphen_values = true, value_parser = common::finite)]
        t_end: f64,
        /// Time steps sampled (samples + 1 points, both ends).
        #[arg(long, value_name = "N", default_value = "200", value_parser = common::count)]
        samples: usize,
        /// Relative tolerance of the integration.
        #[arg(long, default_value = "1e-10", allow_hyphen_values = true, value_parser = common::finite)]
        rtol: f64,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
    /// The representative system over a range of headings, as the paper does for the
    /// platform: the heading-averaged world-frame connection Ā(b) = (⟨Rot θ⟩ A_xy, A_θ), its
    /// exterior derivative, the averaged flow drift at a position and the mean heading rate.
    Average {
        /// A robot file of kind viscous-chain (see docs/robot-files.md).
        #[arg(long, value_name = "FILE.toml")]
        robot: PathBuf,
        #[command(flatten)]
        flow: FlowArgs,
        /// The heading range θ0,θ1 (radians, 0 ≤ θ1 − θ0 ≤ 2π; θ1 = θ0 gives the pointwise
        /// values).
        #[arg(long, value_name = "T0,T1", allow_hyphen_values = true, value_parser = common::list)]
        heading_range: Numbers,
        /// The shape α1,α2,… (one per joint).
        #[arg(long, value_name = "A1,A2,…", allow_hyphen_values = true, value_parser = common::list)]
        shape: Numbers,
        /// The world position X,Y of the body frame at which the drift is averaged (a shear's
        /// drift depends on Y).
        #[arg(long, value_name = "X,Y", allow_hyphen_values = true, value_parser = common::list)]
        position: Option<Numbers>,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
    /// The least-norm incompressible linear flow (velocity gradient Γ(t), centred on the
    /// swimmer) that makes a passive swimmer with elastic joints (torque −k (b − 0)) perform a
    /// gait, with its body velocity; an error where no strain exerts the torques needed.
    Inverse {
        /// A robot file of kind viscous-chain (see docs/robot-files.md).
        #[arg(long, value_name = "FILE.toml")]
        robot: PathBuf,
        /// Joint stiffness k > 0: one for every joint, or k1,k2,… (torque per radian).
        #[arg(long, value_name = "K[,K2,…]", allow_hyphen_values = true, value_parser = common::list)]
        stiffness: Numbers,
        /// Amplitudes B1,B2,… (one per joint).
        #[arg(long, value_name = "B1,B2,…", allow_hyphen_values = true, value_parser = common::list)]
        amplitude: Numbers,
        /// Phase lags φ2,… of joints 2, … behind joint 1 (radians).
        #[arg(long, value_name = "PHI,…", allow_hyphen_values = true, value_parser = common::list)]
        phase: Numbers,
        /// Centre c1,c2,… [default: 0 for every joint].
        #[arg(long, value_name = "C1,C2,…", allow_hyphen_values = true, value_parser = common::list)]
        center: Option<Numbers>,
        /// Angular frequency ω of the gait (rad per unit time).
        #[arg(long, value_name = "W", default_value = "1", allow_hyphen_values = true, value_parser = common::finite)]
        frequency: f64,
        /// The start pose x,y,θ of the body frame in the world.
        #[arg(long, value_name = "X,Y,THETA", allow_hyphen_values = true, value_parser = common::list)]
        start: Option<Numbers>,
        /// Final time [default: one period of the gait].
        #[arg(long, value_name = "T", allow_hyphen_values = true, value_parser = common::finite)]
        t_end: Option<f64>,
        /// Time steps sampled (samples + 1 points, both ends).
        #[arg(long, value_name = "N", default_value = "100", value_parser = common::count)]
        samples: usize,
        /// Relative tolerance of the integration.
        #[arg(long, default_value = "1e-10", allow_hyphen_values = true, value_parser = common::finite)]
        rtol: f64,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
}

/// The most samples printed.
const MAX_SAMPLES: usize = 100_000;

/// What `swim simulate` was asked for, checked.
struct Request<'a> {
    flow: LinearFlow,
    amplitude: Option<&'a [f64]>,
    phase: Option<&'a [f64]>,
    center: Option<&'a [f64]>,
    gait: Option<&'a Path>,
    omega: f64,
    start: Pose<f64>,
    t_end: f64,
    samples: usize,
    opts: OdeOptions,
    format: Format,
}

impl FlowArgs {
    /// The flow of the flags, each flag allowed only where it means something.
    fn flow(&self) -> Result<LinearFlow> {
        let (flow, rate) = (self.flow, self.rate);
        let velocity = self
            .velocity
            .as_deref()
            .map(|v| exactly::<2>(v, "--velocity UX,UY"))
            .transpose()?;
        let gradient = self
            .gradient
            .as_deref()
            .map(|g| exactly::<4>(g, "--gradient G11,G12,G21,G22"))
            .transpose()?;
        let only = |ok: bool, flag: &str, what: &str| -> Result<()> {
            if ok {
                Ok(())
            } else {
                bail!("{flag} is {what}, not of --flow {}", flow_name(flow))
            }
        };
        only(
            rate.is_none() || flow == FlowArg::Shear,
            "--rate",
            "the rate of --flow shear",
        )?;
        only(
            gradient.is_none() || flow == FlowArg::Linear,
            "--gradient",
            "the gradient of --flow linear",
        )?;
        only(
            velocity.is_none() || flow != FlowArg::None,
            "--velocity",
            "the velocity of a moving fluid (--flow uniform, shear or linear)",
        )?;
        let u = velocity.unwrap_or([0.0; 2]);
        Ok(match flow {
            FlowArg::None => LinearFlow::STILL,
            FlowArg::Uniform => {
                let u = velocity.ok_or_else(|| anyhow!("--flow uniform needs --velocity UX,UY"))?;
                LinearFlow::uniform(u)?
            }
            FlowArg::Shear => {
                let g = rate.ok_or_else(|| anyhow!("--flow shear needs --rate γ"))?;
                LinearFlow::new(u, [[0.0, g], [0.0, 0.0]])?
            }
            FlowArg::Linear => {
                let g = gradient.ok_or_else(|| anyhow!("--flow linear needs --gradient G11,G12,G21,G22"))?;
                LinearFlow::new(u, [[g[0], g[1]], [g[2], g[3]]])?
            }
        })
    }
}

fn flow_name(f: FlowArg) -> &'static str {
    match f {
        FlowArg::None => "none",
        FlowArg::Uniform => "uniform",
        FlowArg::Shear => "shear",
        FlowArg::Linear => "linear",
    }
}

/// Runs `locomech swim …`.
pub fn run(args: SwimArgs, ui: &common::Ui) -> Result<ExitCode> {
    match args.command {
        SwimCommand::Simulate {
            robot,
            flow,
            amplitude,
            phase,
            center,
            gait,
            frequency,
            start,
            t_end,
            samples,
            rtol,
            format,
        } => {
            let flow = flow.flow()?;
            if t_end <= 0.0 {
                bail!("invalid --t-end {}: the final time must be positive", num(t_end));
            }
            if !(1..=MAX_SAMPLES).contains(&samples) {
                bail!("invalid --samples {samples}: expected 1 to {MAX_SAMPLES}");
            }
            crate::snake::check_rtol(rtol)?;
            let start = start_pose(start.as_deref())?;
            let chain = swimmer_file(&robot)?;
            let req = Request {
                flow,
                amplitude: amplitude.as_deref(),
                phase: phase.as_deref(),
                center: center.as_deref(),
                gait: gait.as_deref(),
                omega: frequency,
                start,
                t_end,
                samples,
                opts: OdeOptions::with_tolerances(rtol, rtol * 1e-3),
                format,
            };
            let started = std::time::Instant::now();
            let code = with_chain!(chain, c => {
                let sw = c
                    .as_viscous()
                    .ok_or_else(|| anyhow!("{}: not a swimmer", robot.display()))?;
                simulate(sw, &req)
            })?;
            ui.detail(format!("swum in {:.3} s", started.elapsed().as_secs_f64()));
            Ok(code)
        }
        SwimCommand::Average {
            robot,
            flow,
            heading_range,
            shape,
            position,
            format,
        } => {
            let flow = flow.flow()?;
            let [lo, hi] = exactly::<2>(&heading_range, "--heading-range T0,T1")?;
            let range = HeadingRange::new(lo, hi).map_err(|e| anyhow!("--heading-range: {e}"))?;
            let position = match position.as_deref() {
                Some(p) => exactly::<2>(p, "--position X,Y")?,
                None => [0.0; 2],
            };
            let chain = swimmer_file(&robot)?;
            with_chain!(chain, c => {
                let sw = c
                    .as_viscous()
                    .ok_or_else(|| anyhow!("{}: not a swimmer", robot.display()))?;
                average(sw, &flow, range, &shape, position, format)
            })
        }
        SwimCommand::Inverse {
            robot,
            stiffness,
            amplitude,
            phase,
            center,
            frequency,
            start,
            t_end,
            samples,
            rtol,
            format,
        } => {
            if let Some(t) = t_end
                && t <= 0.0
            {
                bail!("invalid --t-end {}: the final time must be positive", num(t));
            }
            if !(1..=MAX_SAMPLES).contains(&samples) {
                bail!("invalid --samples {samples}: expected 1 to {MAX_SAMPLES}");
            }
            crate::snake::check_rtol(rtol)?;
            for k in stiffness.iter() {
                if !(k.is_finite() && *k > 0.0) {
                    bail!(
                        "invalid --stiffness {}: a joint stiffness must be positive and finite",
                        num(*k)
                    );
                }
            }
            let start = start_pose(start.as_deref())?;
            let chain = swimmer_file(&robot)?;
            let req = InverseRequest {
                stiffness: &stiffness,
                amplitude: &amplitude,
                phase: &phase,
                center: center.as_deref(),
                omega: frequency,
                start,
                t_end,
                samples,
                opts: OdeOptions::with_tolerances(rtol, rtol * 1e-3),
                format,
            };
            with_chain!(chain, c => {
                let sw = c
                    .as_viscous()
                    .ok_or_else(|| anyhow!("{}: not a swimmer", robot.display()))?;
                inverse(sw, &req)
            })
        }
    }
}

/// A robot file of kind viscous-chain, as a chain of any supported size.
fn swimmer_file(robot: &Path) -> Result<locomech::model::AnyChain> {
    let spec = match load(robot)? {
        Robot::Viscous(spec) => spec,
        other => bail!(
            "{}: kind: swim commands need kind = \"viscous-chain\" (links with their drag); this file describes a `{}`",
            robot.display(),
            other.kind()
        ),
    };
    spec.any_chain().map_err(|e| anyhow!("{}: {e}", robot.display()))
}

fn start_pose(start: Option<&[f64]>) -> Result<Pose<f64>> {
    Ok(match start {
        Some(s) => {
            let [x, y, th] = exactly::<3>(s, "--start X,Y,THETA")?;
            Pose::new(x, y, th)
        }
        None => Pose::identity(),
    })
}

/// What `swim inverse` was asked for, checked.
struct InverseRequest<'a> {
    stiffness: &'a [f64],
    amplitude: &'a [f64],
    phase: &'a [f64],
    center: Option<&'a [f64]>,
    omega: f64,
    start: Pose<f64>,
    t_end: Option<f64>,
    samples: usize,
    opts: OdeOptions,
    format: Format,
}

/// `swim inverse` for a swimmer with `NB` joints.
fn inverse<const NB: usize>(chain: &ViscousChain<NB>, req: &InverseRequest<'_>) -> Result<ExitCode> {
    let stiffness = match req.stiffness {
        [k] => [*k; NB],
        ks => values::<NB>(ks, "--stiffness", "K")?,
    };
    let elastic = ElasticSwimmer::new(chain.clone(), stiffness, [0.0; NB])?;
    let amplitude = values::<NB>(req.amplitude, "--amplitude", "B")?;
    let center = match req.center {
        Some(c) => values::<NB>(c, "--center", "C")?,
        None => [0.0; NB],
    };
    let phases = lags::<NB>(req.phase)?;
    let gait = FourierGait::harmonic(center, amplitude, phases, req.omega)?;
    let t_end = req.t_end.unwrap_or_else(|| gait.period());
    let out = inverse_flow(&elastic, &gait, req.start, t_end, req.samples, &req.opts)?;
    print_inverse(&out, req.format)?;
    Ok(ExitCode::SUCCESS)
}

fn print_inverse<const NB: usize>(s: &InverseFlow<NB>, format: Format) -> Result<()> {
    match format {
        Format::Json => {
            let samples: Vec<serde_json::Value> = s
                .samples
                .iter()
                .map(|p| {
                    json!({
                        "t": p.t,
                        "gradient": p.gradient,
                        "shape": p.shape.to_vec(),
                        "body_velocity": p.body_velocity,
                        "pose": [p.pose.x, p.pose.y, p.pose.theta],
                    })
                })
                .collect();
            print_json(&json!({"samples": samples, "max_residual": s.max_residual}))
        }
        Format::Csv => {
            let mut header: Vec<String> = [
                "t", "g11", "g12", "g21", "g22", "xi_x", "xi_y", "xi_theta", "x", "y", "theta",
            ]
            .iter()
            .map(|c| c.to_string())
            .collect();
            header.extend((1..=NB).map(|k| format!("alpha{k}")));
            let rows: Vec<Vec<String>> = s
                .samples
                .iter()
                .map(|p| {
                    let mut r = vec![num(p.t)];
                    r.extend(p.gradient.iter().flatten().map(|v| num(*v)));
                    r.extend(p.body_velocity.iter().map(|v| num(*v)));
                    r.extend([p.pose.x, p.pose.y, p.pose.theta].iter().map(|v| num(*v)));
                    r.extend(p.shape.iter().map(|v| num(*v)));
                    r
                })
                .collect();
            let header: Vec<&str> = header.iter().map(String::as_str).collect();
            print_csv(&header, &rows)
        }
        Format::Table => {
            outln!("balance residual (relative)   {}", fmt(s.max_residual));
            let shape: String = (1..=NB).map(|k| format!("{:>15}", format!("α{k}"))).collect();
            outln!(
                "{:>15}{:>15}{:>15}{:>15}{:>15}{:>15}{:>15}{shape}",
                "t",
                "G11",
                "G12",
                "G22",
                "ξx",
                "ξy",
                "ξθ"
            );
            for p in &s.samples {
                let cells: String = p.shape.iter().map(|v| format!("{:>15}", fmt(*v))).collect();
                let g = p.gradient;
                let xi = p.body_velocity;
                outln!(
                    "{:>15}{:>15}{:>15}{:>15}{:>15}{:>15}{:>15}{cells}",
                    fmt(p.t),
                    fmt(g[0][0]),
                    fmt(g[0][1]),
                    fmt(g[1][1]),
                    fmt(xi[0]),
                    fmt(xi[1]),
                    fmt(xi[2])
                );
            }
            Ok(())
        }
    }
}

/// `swim average` for a swimmer with `NB` joints.
fn average<const NB: usize>(
    chain: &ViscousChain<NB>,
    flow: &LinearFlow,
    range: HeadingRange,
    shape: &[f64],
    position: [f64; 2],
    format: Format,
) -> Result<ExitCode> {
    let b = values::<NB>(shape, "--shape", "A")?;
    let avg = heading_average(chain, flow, position, b, range)?;
    let a_rows: Vec<Vec<f64>> = (0..3)
        .map(|i| (0..NB).map(|k| avg.connection[(i, k)]).collect())
        .collect();
    let d_a: Vec<[f64; 3]> = avg.neg_d_connection.iter().map(|(_, d)| (-d).into()).collect();
    let pairs: Vec<(usize, usize)> = avg.neg_d_connection.iter().map(|(p, _)| *p).collect();
    let m = avg.mean_rotation;
    let drift: [f64; 3] = avg.drift.into();
    match format {
        Format::Json => {
            let mut v = json!({
                "shape": b.to_vec(),
                "heading_range": [range.lo(), range.hi()],
                "position": position,
                "mean_rotation": [[m[(0, 0)], m[(0, 1)]], [m[(1, 0)], m[(1, 1)]]],
                "A": a_rows,
                "drift": drift,
                "heading_rate": avg.heading_rate,
                "nodes": HEADING_NODES,
            });
            if NB == 2 {
                v["dA"] = json!(d_a.first());
            } else {
                v["pairs"] = json!(pairs.iter().map(|(i, j)| [i + 1, j + 1]).collect::<Vec<_>>());
                v["dA"] = json!(d_a);
            }
            print_json(&v)?;
        }
        Format::Csv => {
            let mut header: Vec<String> = (1..=NB).map(|k| format!("alpha{k}")).collect();
            header.extend(["theta0", "theta1", "x", "y"].iter().map(|c| c.to_string()));
            for c in ["x", "y", "theta"] {
                header.extend((1..=NB).map(|k| format!("A_{c}{k}")));
            }
            for (i, j) in &pairs {
                for c in ["x", "y", "theta"] {
                    header.push(if NB == 2 {
                        format!("dA_{c}")
                    } else {
                        format!("dA_{c}_{}{}", i + 1, j + 1)
                    });
                }
            }
            header.extend(["drift_x", "drift_y", "drift_theta"].iter().map(|c| c.to_string()));
            let mut row: Vec<f64> = b.to_vec();
            row.extend([range.lo(), range.hi(), position[0], position[1]]);
            row.extend(a_rows.iter().flatten());
            row.extend(d_a.iter().flatten());
            row.extend(drift);
            let header: Vec<&str> = header.iter().map(String::as_str).collect();
            print_csv(&header, &[row.iter().map(|v| num(*v)).collect()])?;
        }
        Format::Table => {
            outln!(
                "headings [{}, {}]   ⟨Rot θ⟩ = [[{}, {}], [{}, {}]]",
                fmt(range.lo()),
                fmt(range.hi()),
                fmt(m[(0, 0)]),
                fmt(m[(0, 1)]),
                fmt(m[(1, 0)]),
                fmt(m[(1, 1)])
            );
            let columns: String = (1..=NB).map(|k| format!("{:>15}", format!("column α{k}"))).collect();
            outln!("Ā (mean ġ = −Ā ḃ + drift):{columns}");
            for (name, row) in ["x", "y", "θ"].iter().zip(&a_rows) {
                let cells: String = row.iter().map(|v| format!("{:>15}", fmt(*v))).collect();
                outln!("  {name}                        {cells}");
            }
            for ((i, j), d) in pairs.iter().zip(&d_a) {
                outln!(
                    "dĀ ({}, {})   x {}   y {}   θ {}",
                    i + 1,
                    j + 1,
                    fmt(d[0]),
                    fmt(d[1]),
                    fmt(d[2])
                );
            }
            outln!(
                "drift at ({}, {})   x {}   y {}   θ {}",
                fmt(position[0]),
                fmt(position[1]),
                fmt(drift[0]),
                fmt(drift[1]),
                fmt(drift[2])
            );
            outln!("mean heading rate   {}", fmt(avg.heading_rate));
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `swim simulate` for a swimmer with `NB` joints.
fn simulate<const NB: usize>(chain: &ViscousChain<NB>, req: &Request<'_>) -> Result<ExitCode> {
    let out = match req.gait {
        Some(path) => {
            let gait = read_gait::<NB>(path)?;
            run_gait(chain, &gait, req)?
        }
        None => {
            let amplitude = values::<NB>(req.amplitude.unwrap_or_default(), "--amplitude", "B")?;
            let center = match req.center {
                Some(c) => values::<NB>(c, "--center", "C")?,
                None => [0.0; NB],
            };
            let phases = lags::<NB>(req.phase.unwrap_or_default())?;
            if amplitude.iter().all(|a| *a == 0.0) {
                // a rigid swimmer: the shape held at the centre
                locomech::gait::check_omega(req.omega)?;
                run_gait(chain, &RigidShape(center), req)?
            } else {
                let gait = FourierGait::harmonic(center, amplitude, phases, req.omega)?;
                run_gait(chain, &gait, req)?
            }
        }
    };
    print_swim(&out, req.format)?;
    Ok(ExitCode::SUCCESS)
}

fn run_gait<const NB: usize, G: Gait<NB>>(chain: &ViscousChain<NB>, gait: &G, req: &Request<'_>) -> Result<Swim<NB>> {
    Ok(swim(
        chain,
        gait,
        &req.flow,
        req.start,
        req.t_end,
        req.samples,
        &req.opts,
    )?)
}

fn print_swim<const NB: usize>(s: &Swim<NB>, format: Format) -> Result<()> {
    match format {
        Format::Json => {
            let samples: Vec<serde_json::Value> = s
                .samples
                .iter()
                .map(|p| json!({"t": p.t, "pose": [p.pose.x, p.pose.y, p.pose.theta], "shape": p.shape.to_vec()}))
                .collect();
            print_json(&json!({"samples": samples, "displacement": s.displacement}))
        }
        Format::Csv => {
            let mut header: Vec<String> = ["t", "x", "y", "theta"].iter().map(|c| c.to_string()).collect();
            header.extend((1..=NB).map(|k| format!("alpha{k}")));
            let rows: Vec<Vec<String>> = s
                .samples
                .iter()
                .map(|p| {
                    let mut r = vec![num(p.t), num(p.pose.x), num(p.pose.y), num(p.pose.theta)];
                    r.extend(p.shape.iter().map(|v| num(*v)));
                    r
                })
                .collect();
            let header: Vec<&str> = header.iter().map(String::as_str).collect();
            print_csv(&header, &rows)
        }
        Format::Table => {
            let d = s.displacement;
            outln!(
                "displacement (world)   x {}   y {}   θ {}",
                fmt(d[0]),
                fmt(d[1]),
                fmt(d[2])
            );
            let r = s.relative;
            outln!(
                "in the start frame     x {}   y {}   θ {}",
                fmt(r.x),
                fmt(r.y),
                fmt(r.theta)
            );
            let shape: String = (1..=NB).map(|k| format!("{:>15}", format!("α{k}"))).collect();
            outln!("{:>15}{:>15}{:>15}{:>15}{shape}", "t", "x", "y", "θ");
            for p in &s.samples {
                let cells: String = p.shape.iter().map(|v| format!("{:>15}", fmt(*v))).collect();
                outln!(
                    "{:>15}{:>15}{:>15}{:>15}{cells}",
                    fmt(p.t),
                    fmt(p.pose.x),
                    fmt(p.pose.y),
                    fmt(p.pose.theta)
                );
            }
            Ok(())
        }
    }
}
