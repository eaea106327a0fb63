//! `locomech snake …`: kinematic wheeled snakes — the paper's three-link robot by default, any
//! chain of a robot file with `--robot`.

mod batch;
mod curvature;

use crate::common::{self, Format, Numbers, Ui, exactly, print_csv, print_json};
use crate::output::{fmt, num};
use crate::robot::chain_from_file;
use anyhow::{Result, bail};
use clap::{Args, Subcommand, ValueEnum};
use locomech::connection::{LocalConnection, joint_pairs};
use locomech::gait::{EllipseGait, FourierGait, Gait, GaitError, StokesStatus, reconstruct, stokes};
use locomech::model::AnyChain;
use locomech::ode::OdeOptions;
use locomech::system::kinematic::KinematicChain;
use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
use locomech::with_chain;
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `locomech snake`.
#[derive(Args)]
pub struct SnakeArgs {
    #[command(subcommand)]
    command: SnakeCommand,
}

/// The body frame of the built-in snake, as a flag value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum Frame {
    /// Centre of link 1, x-axis towards link 2 (the paper's frame).
    #[default]
    Link1,
    /// Centre of the middle link, x-axis along it.
    Middle,
}

/// The robot: a robot file, or the paper's snake with its frame and link lengths.
#[derive(Args, Debug, Clone)]
pub struct RobotArgs {
    /// A robot file (TOML; see docs/robot-files.md) instead of the paper's three-link snake.
    #[arg(long, value_name = "FILE.toml")]
    robot: Option<PathBuf>,
    /// Body frame of the paper's snake [default: link1] (a robot file names its own).
    #[arg(long, value_enum, conflicts_with = "robot")]
    frame: Option<Frame>,
    /// Parameters of the paper's snake: R=… (equal links) or R1=…,R2=…,R3=… (default 1).
    #[arg(
        long = "param",
        value_name = "NAME=VALUE",
        allow_hyphen_values = true,
        conflicts_with = "robot"
    )]
    params: Vec<String>,
}

impl RobotArgs {
    /// The chain these arguments describe.
    pub fn chain(&self) -> Result<AnyChain> {
        if let Some(path) = &self.robot {
            return chain_from_file(path);
        }
        Ok(AnyChain::J2(self.paper_chain()?.into()))
    }

    /// The robot file given, if any.
    pub fn file(&self) -> Option<&std::path::Path> {
        self.robot.as_deref()
    }

    /// The paper's snake with the `--frame` and `--param` given.
    fn paper_chain(&self) -> Result<WheeledChain> {
        chain(
            &common::params(&self.params, &LENGTH_NAMES)?,
            self.frame.unwrap_or_default(),
        )
    }
}

/// The names of the link-length parameters: `R` (equal links) or `R1`, `R2`, `R3` (each 1
/// unless given).
pub const LENGTH_NAMES: [&str; 4] = ["R", "R1", "R2", "R3"];

/// The paper's three-link snake of named link lengths ([`LENGTH_NAMES`], others ignored) in
/// `frame`.
pub fn chain(p: &std::collections::BTreeMap<String, f64>, frame: Frame) -> Result<WheeledChain> {
    let frame = match frame {
        Frame::Link1 => BodyFrame::Link1,
        Frame::Middle => BodyFrame::Middle,
    };
    let individual = ["R1", "R2", "R3"].iter().any(|k| p.contains_key(*k));
    if p.contains_key("R") && individual {
        bail!("give either R (equal links) or R1,R2,R3, not both");
    }
    if let Some(r) = p.get("R") {
        return Ok(WheeledChain::three_link(*r, frame)?);
    }
    let len = |k: &str| p.get(k).copied().unwrap_or(1.0);
    Ok(WheeledChain::new([len("R1"), len("R2"), len("R3")], frame)?)
}

/// Checks the relative tolerance of a gait's integration: `[1e-14, 1e-2]`.
pub fn check_rtol(rtol: f64) -> Result<()> {
    if !(1e-14..=1e-2).contains(&rtol) {
        bail!("invalid --rtol '{rtol:?}': must lie in [1e-14, 1e-2]");
    }
    Ok(())
}

#[derive(Subcommand)]
enum SnakeCommand {
    /// The local connection A (ξ = −A ḃ), its exterior derivative dA and the brackets [A_i, A_j] at a shape.
    Connection {
        /// The shape: one joint angle per joint (α1,α2 for the paper's snake).
        #[arg(long, value_name = "A1,A2,…", allow_hyphen_values = true, value_parser = common::list)]
        shape: Numbers,
        #[command(flatten)]
        robot: RobotArgs,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
    /// Net displacement of a gait over one period: α1 = c1 + B1 cos ωt, α_k = c_k + B_k cos(ωt − φ_k)
    /// (or a Fourier gait from --gait FILE.json).
    Gait {
        /// Amplitudes B1,B2,… (one per joint).
        #[arg(
            long,
            value_name = "B1,B2,…",
            allow_hyphen_values = true,
            required_unless_present_any = ["batch", "gait"],
            value_parser = common::list
        )]
        amplitude: Option<Numbers>,
        /// Phase lags φ2,… of joints 2, … behind joint 1 (radians; one per joint after the first).
        #[arg(
            long,
            value_name = "PHI,…",
            allow_hyphen_values = true,
            required_unless_present_any = ["batch", "gait"],
            value_parser = common::list
        )]
        phase: Option<Numbers>,
        /// Centre c1,c2,… [default: 0 for every joint].
        #[arg(long, value_name = "C1,C2,…", allow_hyphen_values = true, value_parser = common::list)]
        center: Option<Numbers>,
        /// A Fourier gait (JSON: {"mean": [...], "cos": [[...], ...], "sin": [[...], ...], "omega": W},
        /// one number per joint in each harmonic) instead of --amplitude/--phase/--center.
        #[arg(long, value_name = "FILE.json", conflicts_with_all = ["amplitude", "phase", "center", "frequency", "batch"])]
        gait: Option<PathBuf>,
        /// Angular frequency ω (only rescales time).
        #[arg(long, value_name = "W", default_value = "1", allow_hyphen_values = true, value_parser = common::finite)]
        frequency: f64,
        /// Relative tolerance of the integration.
        #[arg(long, default_value = "1e-10", allow_hyphen_values = true, value_parser = common::finite)]
        rtol: f64,
        /// A CSV file with columns B1,B2,phase,c1,c2: evaluate every row (in parallel; two-joint
        /// chains).
        #[arg(long, value_name = "FILE.csv", conflicts_with_all = ["amplitude", "phase"])]
        batch: Option<PathBuf>,
        /// With --batch: write the results to this file (durably row by row, see --resume)
        /// instead of stdout; its extension chooses the format unless --format is given.
        #[arg(long, value_name = "FILE", requires = "batch")]
        out: Option<PathBuf>,
        /// Continue an interrupted --batch --out run: compute only the missing rows.
        #[arg(long, requires = "out")]
        resume: bool,
        #[command(flatten)]
        robot: RobotArgs,
        /// Output format (default: table; with --out, the file's extension: .json, .csv, .txt).
        #[arg(long, value_enum)]
        format: Option<Format>,
    },
    /// The exterior derivative d(−A) over a shape grid (a 2-D slice for more than two joints):
    /// CSV data and a figure.
    Curvature {
        /// Points per axis.
        #[arg(long, value_name = "N", default_value = "201", allow_hyphen_values = true, value_parser = common::count)]
        grid: usize,
        /// Range LO,HI of both joint angles (default ±π/2).
        #[arg(long, value_name = "LO,HI", allow_hyphen_values = true, value_parser = common::list)]
        range: Option<Numbers>,
        /// The two joints I,J (1-based) that span the map [default: 1,2].
        #[arg(long, value_name = "I,J", value_delimiter = ',', value_parser = common::count)]
        slice: Vec<usize>,
        /// Values of the other joints on the slice, as K=VALUE,… (1-based joints; default 0).
        #[arg(long, value_name = "K=VALUE,…", allow_hyphen_values = true)]
        fix: Vec<String>,
        /// Output folder for curvature.csv, .png and .svg (without it, the grid is printed).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        #[command(flatten)]
        robot: RobotArgs,
        /// Output format of the summary.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
}

/// Runs `locomech snake …`.
pub fn run(args: SnakeArgs, ui: &Ui) -> Result<ExitCode> {
    match args.command {
        SnakeCommand::Connection { shape, robot, format } => {
            with_chain!(robot.chain()?, c => connection(&c, &shape, format))
        }
        SnakeCommand::Gait {
            amplitude,
            phase,
            center,
            gait,
            frequency,
            rtol,
            batch,
            out,
            resume,
            robot,
            format,
        } => {
            let chain = robot.chain()?;
            check_rtol(rtol)?;
            if let Some(file) = batch {
                let AnyChain::J2(chain) = chain else {
                    bail!(
                        "--batch: batch files hold two-joint gaits (columns B1,B2,phase,c1,c2), but the robot has {} joints; run one gait at a time with --amplitude/--phase or --gait",
                        chain.joints()
                    );
                };
                let format = match &out {
                    Some(path) => {
                        crate::output::check_out_file(path, &[&file])?;
                        common::file_format(path, format, Format::Table)
                    }
                    None => format.unwrap_or_default(),
                };
                let set = batch::Settings {
                    omega: frequency,
                    rtol,
                    format,
                    out: out.as_deref(),
                    resume,
                };
                return batch::gait_batch(&chain, &file, set, ui);
            }
            let format = format.unwrap_or_default();
            match (chain, gait) {
                (AnyChain::J2(c), None) => {
                    // the paper's ellipse α2 = c2 + B2 cos(ωt − φ)
                    let amplitude = exactly::<2>(amplitude.as_deref().unwrap_or_default(), "--amplitude B1,B2")?;
                    let [phase] = exactly::<1>(phase.as_deref().unwrap_or_default(), "--phase PHI")?;
                    let center = match center.as_deref() {
                        Some(c) => exactly::<2>(c, "--center C1,C2")?,
                        None => [0.0; 2],
                    };
                    let gait = EllipseGait::new(center, amplitude, phase, frequency)?;
                    print_gait(&evaluate_gait(&c, &gait, rtol)?, 2, format)?;
                    Ok(ExitCode::SUCCESS)
                }
                (chain, file) => {
                    let spec = GaitSpec {
                        amplitude: amplitude.as_deref(),
                        phase: phase.as_deref(),
                        center: center.as_deref(),
                        file: file.as_deref(),
                        omega: frequency,
                    };
                    with_chain!(chain, c => single_gait(&c, &spec, rtol, format))
                }
            }
        }
        SnakeCommand::Curvature {
            grid,
            range,
            slice,
            fix,
            out,
            robot,
            format,
        } => {
            let set = curvature::Settings {
                n: grid,
                range: range.as_deref(),
                slice: &slice,
                fix: &fix,
                out: out.as_deref(),
                format,
            };
            with_chain!(robot.chain()?, c => curvature::curvature(&c, &set, ui))
        }
    }
}

/// The comma-separated form of `n` values named `prefix1,prefix2,…` (for error messages).
fn form(prefix: &str, n: usize) -> String {
    (1..=n).map(|k| format!("{prefix}{k}")).collect::<Vec<_>>().join(",")
}

/// `n` numbers of a list, naming the flag and its form in the error.
pub(crate) fn values<const N: usize>(v: &[f64], flag: &str, prefix: &str) -> Result<[f64; N]> {
    v.try_into().map_err(|_| {
        anyhow::anyhow!(
            "invalid {flag} {}: the robot has {N} joint{}, so {flag} takes {N} comma-separated numbers, got {}",
            form(prefix, N),
            if N == 1 { "" } else { "s" },
            v.len()
        )
    })
}

/// The phases `(0, φ2, …, φ_NB)` of `--phase`'s lags of joints 2 … NB behind joint 1.
pub(crate) fn lags<const NB: usize>(phase: &[f64]) -> Result<[f64; NB]> {
    if phase.len() + 1 != NB {
        bail!(
            "invalid --phase: the robot has {NB} joints, so --phase takes the {} lag{} of joints 2 to {NB} behind joint 1, got {} number{}",
            NB - 1,
            if NB == 2 { "" } else { "s" },
            phase.len(),
            if phase.len() == 1 { "" } else { "s" }
        );
    }
    Ok(std::array::from_fn(|k| {
        if k == 0 {
            0.0
        } else {
            phase.get(k - 1).copied().unwrap_or(0.0)
        }
    }))
}

/// The name of a body frame as printed.
fn frame_name(f: &BodyFrame) -> String {
    match f {
        BodyFrame::Link1 => "link1".into(),
        BodyFrame::Middle => "middle".into(),
        BodyFrame::Link { index, offset } if *offset == 0.0 => format!("link{}", index + 1),
        BodyFrame::Link { index, offset } => format!("link{} offset {}", index + 1, num(*offset)),
        BodyFrame::CentreOfMass { .. } => "centre-of-mass".into(),
        BodyFrame::Polynomial(_) => "minimum-perturbation".into(),
    }
}

fn connection<const NB: usize>(chain: &KinematicChain<NB>, shape: &[f64], format: Format) -> Result<ExitCode> {
    let b = values::<NB>(shape, "--shape", "A")?;
    let jac = chain.jacobian(b)?;
    let pairs: Vec<(usize, usize)> = joint_pairs::<NB>().collect();
    let d_a: Vec<[f64; 3]> = pairs.iter().map(|&(i, j)| jac.pair(i, j).into()).collect();
    let br: Vec<[f64; 3]> = pairs.iter().map(|&(i, j)| jac.bracket(i, j).into()).collect();
    let a_rows: Vec<[f64; NB]> = (0..3).map(|i| std::array::from_fn(|k| jac.value[(i, k)])).collect();
    let pair_names: Vec<String> = pairs.iter().map(|(i, j)| format!("{}{}", i + 1, j + 1)).collect();
    match format {
        Format::Json => print_json(&connection_json(chain, &b)?)?,
        Format::Csv => {
            let mut header: Vec<String> = (1..=NB).map(|k| format!("alpha{k}")).collect();
            for c in ["x", "y", "theta"] {
                header.extend((1..=NB).map(|k| format!("A_{c}{k}")));
            }
            for what in ["dA", "bracket"] {
                for p in &pair_names {
                    for c in ["x", "y", "theta"] {
                        header.push(if NB == 2 {
                            format!("{what}_{c}")
                        } else {
                            format!("{what}_{c}_{p}")
                        });
                    }
                }
            }
            let mut row: Vec<f64> = b.to_vec();
            row.extend(a_rows.iter().flatten());
            row.extend(d_a.iter().flatten());
            row.extend(br.iter().flatten());
            let header: Vec<&str> = header.iter().map(String::as_str).collect();
            print_csv(&header, &[row.iter().map(|v| num(*v)).collect()])?;
        }
        Format::Table => {
            let links: Vec<String> = chain.lengths().iter().map(|r| num(*r)).collect();
            let shape: Vec<String> = b.iter().map(|v| num(*v)).collect();
            outln!(
                "shape ({}) = ({})   frame {}   links [{}]",
                (1..=NB).map(|k| format!("α{k}")).collect::<Vec<_>>().join(", "),
                shape.join(", "),
                frame_name(chain.frame()),
                links.join(", ")
            );
            if NB == 2 {
                outln!("A (ξ = −A ḃ):       column α1      column α2");
                for (name, row) in ["x", "y", "θ"].iter().zip(&a_rows) {
                    outln!("  {name}  {:>16} {:>14}", fmt(row[0]), fmt(row[1]));
                }
            } else {
                let columns: String = (1..=NB).map(|k| format!("{:>15}", format!("column α{k}"))).collect();
                outln!("A (ξ = −A ḃ):{columns}");
                for (name, row) in ["x", "y", "θ"].iter().zip(&a_rows) {
                    let cells: String = row.iter().map(|v| format!("{:>15}", fmt(*v))).collect();
                    outln!("  {name}          {cells}");
                }
            }
            for (&(i, j), (d, g)) in pairs.iter().zip(d_a.iter().zip(&br)) {
                let (dname, bname) = if NB == 2 {
                    ("dA     ".to_string(), "[A1,A2] ".to_string())
                } else {
                    (format!("dA_{}{}  ", i + 1, j + 1), format!("[A{},A{}] ", i + 1, j + 1))
                };
                outln!("{dname}  x {}   y {}   θ {}", fmt(d[0]), fmt(d[1]), fmt(d[2]));
                outln!("{bname} x {}   y {}   θ {}", fmt(g[0]), fmt(g[1]), fmt(g[2]));
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The JSON document of `snake connection --format json` at shape `b` (also the explorer's
/// answer).
pub(crate) fn connection_json<const NB: usize>(
    chain: &KinematicChain<NB>,
    b: &[f64; NB],
) -> Result<serde_json::Value, locomech::connection::ConnectionError> {
    let jac = chain.jacobian(*b)?;
    let pairs: Vec<(usize, usize)> = joint_pairs::<NB>().collect();
    let d_a: Vec<[f64; 3]> = pairs.iter().map(|&(i, j)| jac.pair(i, j).into()).collect();
    let br: Vec<[f64; 3]> = pairs.iter().map(|&(i, j)| jac.bracket(i, j).into()).collect();
    let a_rows: Vec<Vec<f64>> = (0..3).map(|i| (0..NB).map(|k| jac.value[(i, k)]).collect()).collect();
    let mut v = json!({
        "shape": b.to_vec(),
        "A": a_rows,
        "frame": frame_name(chain.frame()),
        "lengths": chain.lengths(),
    });
    if NB == 2 {
        // the paper's layout: the one component of dA and [A1, A2]
        v["dA"] = json!(d_a.first());
        v["bracket"] = json!(br.first());
    } else {
        v["pairs"] = json!(pairs.iter().map(|(i, j)| [i + 1, j + 1]).collect::<Vec<_>>());
        v["dA"] = json!(d_a);
        v["bracket"] = json!(br);
    }
    Ok(v)
}

/// A single gait as given on the command line.
struct GaitSpec<'a> {
    amplitude: Option<&'a [f64]>,
    phase: Option<&'a [f64]>,
    center: Option<&'a [f64]>,
    file: Option<&'a Path>,
    omega: f64,
}

/// The largest gait file read.
const MAX_GAIT_FILE: u64 = 1 << 20;

/// Reads a Fourier gait from a JSON file, naming the file in errors.
pub(crate) fn read_gait<const NB: usize>(path: &Path) -> Result<FourierGait<NB>> {
    let text = common::read_text(path, "gait file", MAX_GAIT_FILE)?;
    serde_json::from_str(&text).map_err(|e| anyhow::anyhow!("gait file {}: {e}", path.display()))
}

fn single_gait<const NB: usize>(
    chain: &KinematicChain<NB>,
    spec: &GaitSpec<'_>,
    rtol: f64,
    format: Format,
) -> Result<ExitCode> {
    if let Some(path) = spec.file {
        let gait = read_gait::<NB>(path)?;
        print_gait(&evaluate_gait(chain, &gait, rtol)?, NB, format)?;
        return Ok(ExitCode::SUCCESS);
    }
    let amplitude = values::<NB>(spec.amplitude.unwrap_or_default(), "--amplitude", "B")?;
    let center = match spec.center {
        Some(c) => values::<NB>(c, "--center", "C")?,
        None => [0.0; NB],
    };
    let phase = spec.phase.unwrap_or_default();
    let phases = lags::<NB>(phase)?;
    let gait = FourierGait::harmonic(center, amplitude, phases, spec.omega)?;
    print_gait(&evaluate_gait(chain, &gait, rtol)?, NB, format)?;
    Ok(ExitCode::SUCCESS)
}

/// The result of one gait, as printed.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GaitRow<G> {
    /// Batch row number (1-based), only in batch output.
    #[serde(skip_serializing_if = "Option::is_none")]
    row: Option<usize>,
    /// The net displacement `g(T)`.
    pub displacement: [f64; 3],
    /// The loop integral `−∮A`.
    pub loop_integral: [f64; 3],
    /// `∬(−dA)`, where it exists.
    pub stokes: Option<[f64; 3]>,
    /// How the Stokes estimate was obtained, or why there is none.
    pub stokes_note: String,
    #[serde(skip_deserializing, skip_serializing_if = "Option::is_none")]
    stokes_status: Option<StokesStatus>,
    /// `∬(−dA + [A, A])`, where it exists.
    pub stokes_bracket: Option<[f64; 3]>,
    /// Removable crossings of the singular set.
    pub crossings: Vec<locomech::gait::Crossing>,
    /// Right-hand-side evaluations of the reconstruction.
    pub rhs_evals: usize,
    gait: G,
}

/// Reconstructs one gait and its Stokes estimates (what `snake gait` prints).
pub fn evaluate_gait<const NB: usize, G: Gait<NB> + Clone>(
    chain: &KinematicChain<NB>,
    gait: &G,
    rtol: f64,
) -> Result<GaitRow<G>, GaitError> {
    let opts = OdeOptions::with_tolerances(rtol, rtol * 1e-3);
    let out = reconstruct(chain, gait, &opts)?;
    let st = stokes(chain, gait, &out.crossings, rtol.max(1e-12));
    Ok(GaitRow {
        row: None,
        displacement: out.displacement.into(),
        loop_integral: out.loop_integral,
        stokes: st.plain,
        stokes_note: st.note(),
        stokes_status: Some(st.status),
        stokes_bracket: st.bracket_corrected,
        crossings: out.crossings,
        rhs_evals: out.stats.rhs_evals,
        gait: gait.clone(),
    })
}

const GAIT_CSV: [&str; 13] = [
    "displacement_x",
    "displacement_y",
    "displacement_theta",
    "loop_x",
    "loop_y",
    "loop_theta",
    "stokes_x",
    "stokes_y",
    "stokes_theta",
    "stokes_bracket_x",
    "stokes_bracket_y",
    "stokes_bracket_theta",
    "stokes_note",
];

fn gait_csv_row<G>(r: &GaitRow<G>) -> Vec<String> {
    let mut row: Vec<String> = r.displacement.iter().chain(&r.loop_integral).map(|v| num(*v)).collect();
    for s in [r.stokes, r.stokes_bracket] {
        row.extend((0..3).map(|k| s.map(|v| num(v[k])).unwrap_or_default()));
    }
    row.push(r.stokes_note.clone());
    row
}

/// Prints one gait's result (`joints`: the shape dimension, for the labels).
fn print_gait<G: Serialize>(r: &GaitRow<G>, joints: usize, format: Format) -> Result<()> {
    match format {
        Format::Json => print_json(r),
        Format::Csv => print_csv(&GAIT_CSV, &[gait_csv_row(r)]),
        Format::Table => {
            let v = |a: [f64; 3]| format!("x {}   y {}   θ {}", fmt(a[0]), fmt(a[1]), fmt(a[2]));
            outln!("displacement g(T)   {}", v(r.displacement));
            outln!("loop integral −∮A   {}", v(r.loop_integral));
            match (r.stokes, r.stokes_bracket) {
                (Some(s), Some(b)) => {
                    outln!("Stokes ∬(−dA)       {}", v(s));
                    if joints == 2 {
                        outln!("∬(−dA + [A1,A2])    {}", v(b));
                    } else {
                        outln!("∬(−dA + Σ[A_i,A_j]) {}", v(b));
                    }
                }
                _ => outln!("Stokes              none"),
            }
            outln!("note: {}", r.stokes_note);
            for c in &r.crossings {
                let shape: Vec<String> = c.shape.iter().map(|v| format!("{v:.6}")).collect();
                outln!(
                    "removable crossing of the singular set at t = {}, shape ({})",
                    fmt(c.t),
                    shape.join(", ")
                );
            }
            Ok(())
        }
    }
}
