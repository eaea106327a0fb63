//! `locomech snake …`: the three-link kinematic wheeled snake.

use crate::common::{self, Format, Ui, csv_num, fmt, number, numbers, print_csv, print_json};
use crate::journal::Journal;
use crate::plots;
use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand, ValueEnum};
use locomech::connection::grid::ShapeGrid;
use locomech::connection::{lie_bracket, report};
use locomech::figures::{curvature_field, curvature_table};
use locomech::gait::{EllipseGait, GaitError, reconstruct, stokes};
use locomech::ode::OdeOptions;
use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `locomech snake`.
#[derive(Args)]
pub struct SnakeArgs {
    #[command(subcommand)]
    command: SnakeCommand,
}

/// The body frame, as a flag value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum Frame {
    /// Centre of link 1, x-axis towards link 2 (the paper's frame).
    #[default]
    Link1,
    /// Centre of the middle link, x-axis along it.
    Middle,
}

/// The robot: its frame and link lengths.
#[derive(Args, Debug, Clone)]
pub struct RobotArgs {
    /// Body frame.
    #[arg(long, value_enum, default_value_t = Frame::Link1)]
    frame: Frame,
    /// Parameters: R=… (equal links) or R1=…,R2=…,R3=… (default 1).
    #[arg(long = "param", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    params: Vec<String>,
}

impl RobotArgs {
    /// The wheeled chain these arguments describe.
    pub fn chain(&self) -> Result<WheeledChain> {
        let p = common::params(&self.params, &["R", "R1", "R2", "R3"])?;
        let frame = match self.frame {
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
}

#[derive(Subcommand)]
enum SnakeCommand {
    /// The local connection A (ξ = −A ḃ), its exterior derivative dA and the bracket [A1, A2] at a shape.
    Connection {
        /// The shape α1,α2.
        #[arg(long, value_name = "A1,A2", allow_hyphen_values = true)]
        shape: String,
        #[command(flatten)]
        robot: RobotArgs,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
    /// Net displacement of the gait α1 = c1 + B1 cos ωt, α2 = c2 + B2 cos(ωt − φ) over one period.
    Gait {
        /// Amplitudes B1,B2.
        #[arg(
            long,
            value_name = "B1,B2",
            allow_hyphen_values = true,
            required_unless_present = "batch"
        )]
        amplitude: Option<String>,
        /// Phase lag φ of α2 behind α1 (radians).
        #[arg(
            long,
            value_name = "PHI",
            allow_hyphen_values = true,
            required_unless_present = "batch"
        )]
        phase: Option<String>,
        /// Centre c1,c2.
        #[arg(long, value_name = "C1,C2", allow_hyphen_values = true, default_value = "0,0")]
        center: String,
        /// Angular frequency ω (only rescales time).
        #[arg(long, value_name = "W", default_value = "1", allow_hyphen_values = true)]
        frequency: String,
        /// Relative tolerance of the integration.
        #[arg(long, default_value = "1e-10", allow_hyphen_values = true)]
        rtol: String,
        /// A CSV file with columns B1,B2,phase,c1,c2: evaluate every row (in parallel).
        #[arg(long, value_name = "FILE.csv", conflicts_with_all = ["amplitude", "phase"])]
        batch: Option<PathBuf>,
        /// With --batch: write the results to this file (durably row by row, see --resume)
        /// instead of stdout.
        #[arg(long, value_name = "FILE", requires = "batch")]
        out: Option<PathBuf>,
        /// Continue an interrupted --batch --out run: compute only the missing rows.
        #[arg(long, requires = "out")]
        resume: bool,
        #[command(flatten)]
        robot: RobotArgs,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
    /// The exterior derivative d(−A) over a shape grid: CSV data and a figure.
    Curvature {
        /// Points per axis.
        #[arg(long, value_name = "N", default_value = "201", allow_hyphen_values = true)]
        grid: String,
        /// Range LO,HI of both joint angles (default ±π/2).
        #[arg(long, value_name = "LO,HI", allow_hyphen_values = true)]
        range: Option<String>,
        /// Output folder.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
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
        SnakeCommand::Connection { shape, robot, format } => connection(&shape, &robot, format),
        SnakeCommand::Gait {
            amplitude,
            phase,
            center,
            frequency,
            rtol,
            batch,
            out,
            resume,
            robot,
            format,
        } => {
            let chain = robot.chain()?;
            let omega = number(&frequency, "--frequency")?;
            let rtol = number(&rtol, "--rtol")?;
            if !(1e-14..=1e-2).contains(&rtol) {
                bail!("invalid --rtol '{rtol}': must lie in [1e-14, 1e-2]");
            }
            match batch {
                Some(file) => gait_batch(
                    &chain,
                    &file,
                    Settings {
                        omega,
                        rtol,
                        format,
                        out: out.as_deref(),
                        resume,
                    },
                    ui,
                ),
                None => {
                    let amplitude = numbers::<2>(amplitude.as_deref().unwrap_or_default(), "--amplitude B1,B2")?;
                    let phase = number(phase.as_deref().unwrap_or_default(), "--phase")?;
                    let center = numbers::<2>(&center, "--center C1,C2")?;
                    let gait = EllipseGait::new(center, amplitude, phase, omega)?;
                    let row = evaluate_gait(&chain, &gait, rtol)?;
                    print_gait(&row, format)?;
                    Ok(ExitCode::SUCCESS)
                }
            }
        }
        SnakeCommand::Curvature {
            grid,
            range,
            out,
            robot,
            format,
        } => curvature(&grid, range.as_deref(), &out, &robot, format, ui),
    }
}

fn connection(shape: &str, robot: &RobotArgs, format: Format) -> Result<ExitCode> {
    let chain = robot.chain()?;
    let b = numbers::<2>(shape, "--shape A1,A2")?;
    let r = report(&chain, b)?;
    let br = lie_bracket(&r.a);
    let a_rows: Vec<[f64; 2]> = (0..3).map(|i| [r.a[(i, 0)], r.a[(i, 1)]]).collect();
    match format {
        Format::Json => print_json(&json!({
            "shape": b,
            "A": a_rows,
            "dA": [r.d_a[0], r.d_a[1], r.d_a[2]],
            "bracket": [br[0], br[1], br[2]],
            "frame": frame_name(chain.frame()),
            "lengths": chain.lengths(),
        }))?,
        Format::Csv => {
            let mut header = vec!["alpha1", "alpha2"];
            header.extend(["A_x1", "A_x2", "A_y1", "A_y2", "A_theta1", "A_theta2"]);
            header.extend(["dA_x", "dA_y", "dA_theta", "bracket_x", "bracket_y", "bracket_theta"]);
            let mut row = vec![b[0], b[1]];
            row.extend(a_rows.iter().flatten());
            row.extend(r.d_a.iter());
            row.extend(br.iter());
            print_csv(&header, &[row.iter().map(|v| v.to_string()).collect()])?;
        }
        Format::Table => {
            outln!(
                "shape (α1, α2) = ({}, {})   frame {}   links {:?}",
                b[0],
                b[1],
                frame_name(chain.frame()),
                chain.lengths()
            );
            outln!("A (ξ = −A ḃ):       column α1      column α2");
            for (name, row) in ["x", "y", "θ"].iter().zip(&a_rows) {
                outln!("  {name}  {:>16} {:>14}", fmt(row[0]), fmt(row[1]));
            }
            outln!(
                "dA       x {}   y {}   θ {}",
                fmt(r.d_a[0]),
                fmt(r.d_a[1]),
                fmt(r.d_a[2])
            );
            outln!("[A1,A2]  x {}   y {}   θ {}", fmt(br[0]), fmt(br[1]), fmt(br[2]));
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn frame_name(f: BodyFrame) -> &'static str {
    match f {
        BodyFrame::Link1 => "link1",
        BodyFrame::Middle => "middle",
    }
}

/// The result of one gait, as printed.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GaitRow {
    /// Batch row number (1-based), only in batch output.
    #[serde(skip_serializing_if = "Option::is_none")]
    row: Option<usize>,
    displacement: [f64; 3],
    loop_integral: [f64; 3],
    stokes: Option<[f64; 3]>,
    stokes_note: String,
    stokes_bracket: Option<[f64; 3]>,
    crossings: Vec<locomech::gait::Crossing>,
    rhs_evals: usize,
    gait: EllipseGait,
}

fn evaluate_gait(chain: &WheeledChain, gait: &EllipseGait, rtol: f64) -> Result<GaitRow, GaitError> {
    let opts = OdeOptions::with_tolerances(rtol, rtol * 1e-3);
    let out = reconstruct(chain, gait, &opts)?;
    let st = stokes(chain, gait, &out.crossings, rtol.max(1e-12));
    Ok(GaitRow {
        row: None,
        displacement: out.displacement.into(),
        loop_integral: out.loop_integral,
        stokes: st.plain,
        stokes_note: st.note,
        stokes_bracket: st.bracket_corrected,
        crossings: out.crossings,
        rhs_evals: out.stats.rhs_evals,
        gait: *gait,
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

fn gait_csv_row(r: &GaitRow) -> Vec<String> {
    let mut row: Vec<String> = r
        .displacement
        .iter()
        .chain(&r.loop_integral)
        .map(|v| v.to_string())
        .collect();
    for s in [r.stokes, r.stokes_bracket] {
        row.extend((0..3).map(|k| csv_num(s.map(|v| v[k]))));
    }
    row.push(r.stokes_note.clone());
    row
}

fn print_gait(r: &GaitRow, format: Format) -> Result<()> {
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
                    outln!("∬(−dA + [A1,A2])    {}", v(b));
                }
                _ => outln!("Stokes              none"),
            }
            outln!("note: {}", r.stokes_note);
            for c in &r.crossings {
                outln!(
                    "removable crossing of the singular set at t = {:.6}, shape ({:.6}, {:.6})",
                    c.t,
                    c.shape[0],
                    c.shape[1]
                );
            }
            Ok(())
        }
    }
}

/// One element of the batch output.
#[derive(Serialize, Deserialize)]
#[serde(untagged)]
enum BatchItem {
    Done(GaitRow),
    Failed {
        row: usize,
        error: String,
        displacement: Option<[f64; 3]>,
    },
}

/// One parsed batch row.
struct BatchRow {
    amplitude: [f64; 2],
    phase: f64,
    center: [f64; 2],
}

/// Parses a batch CSV (columns B1,B2,phase,c1,c2), naming the file, line and column of any
/// bad cell.
fn parse_batch<R: std::io::Read>(name: &str, input: R) -> Result<Vec<BatchRow>> {
    let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(input);
    let headers = reader
        .headers()
        .with_context(|| format!("cannot read the header of {name}"))?
        .clone();
    let need = ["B1", "B2", "phase", "c1", "c2"];
    let mut idx = [0usize; 5];
    for (k, col) in need.iter().enumerate() {
        idx[k] = headers
            .iter()
            .position(|h| h == *col)
            .with_context(|| format!("{name}: missing column '{col}' (need B1,B2,phase,c1,c2)"))?;
    }
    let mut rows = Vec::new();
    for (i, rec) in reader.records().enumerate() {
        let line = i + 2;
        let rec = rec.with_context(|| format!("{name}: malformed row at line {line}"))?;
        let mut v = [0.0; 5];
        for (k, col) in need.iter().enumerate() {
            let cell = rec.get(idx[k]).unwrap_or("");
            v[k] = number(cell, &format!("{name} line {line} column {col}"))?;
        }
        rows.push(BatchRow {
            amplitude: [v[0], v[1]],
            phase: v[2],
            center: [v[3], v[4]],
        });
    }
    if rows.is_empty() {
        bail!("{name}: the batch file has no rows");
    }
    Ok(rows)
}

/// How a batch is run and written.
struct Settings<'a> {
    omega: f64,
    rtol: f64,
    format: Format,
    out: Option<&'a std::path::Path>,
    resume: bool,
}

/// FNV-1a, to identify a batch file's content in a journal header.
fn fingerprint(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf29ce484222325u64, |h, b| {
        (h ^ *b as u64).wrapping_mul(0x100000001b3)
    })
}

fn render_batch(items: &[BatchItem], format: Format) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    match format {
        Format::Json => {
            // one array, one compact row per line: large batches stay small and greppable
            // (rows serialised in parallel: for fast batches the output is a visible share of the time)
            let rows = items
                .par_iter()
                .map(serde_json::to_vec)
                .collect::<std::result::Result<Vec<_>, _>>()?;
            out.reserve(rows.iter().map(|r| r.len() + 2).sum::<usize>() + 4);
            out.extend_from_slice(b"[\n");
            for (k, row) in rows.iter().enumerate() {
                out.extend_from_slice(row);
                out.extend_from_slice(if k + 1 < rows.len() { b",\n" } else { b"\n" });
            }
            out.extend_from_slice(b"]\n");
        }
        Format::Csv => {
            let mut w = csv::Writer::from_writer(&mut out);
            let mut header = vec!["row"];
            header.extend(GAIT_CSV);
            header.push("error");
            w.write_record(&header)?;
            for item in items {
                let mut row = Vec::new();
                match item {
                    BatchItem::Done(g) => {
                        row.push(g.row.unwrap_or(0).to_string());
                        row.extend(gait_csv_row(g));
                        row.push(String::new());
                    }
                    BatchItem::Failed { row: r, error, .. } => {
                        row.push(r.to_string());
                        row.extend(std::iter::repeat_n(String::new(), GAIT_CSV.len()));
                        row.push(error.clone());
                    }
                }
                w.write_record(&row)?;
            }
            w.flush()?;
        }
        Format::Table => {
            use std::io::Write as _;
            writeln!(out, "{:>6} {:>14} {:>14} {:>14}", "row", "x", "y", "θ")?;
            for item in items {
                match item {
                    BatchItem::Done(g) => writeln!(
                        out,
                        "{:>6} {:>14} {:>14} {:>14}",
                        g.row.unwrap_or(0),
                        fmt(g.displacement[0]),
                        fmt(g.displacement[1]),
                        fmt(g.displacement[2])
                    )?,
                    BatchItem::Failed { row, error, .. } => writeln!(out, "{row:>6} error: {error}")?,
                }
            }
        }
    }
    Ok(out)
}

fn gait_batch(chain: &WheeledChain, file: &std::path::Path, set: Settings<'_>, ui: &Ui) -> Result<ExitCode> {
    let content = std::fs::read(file).with_context(|| format!("cannot read batch file {}", file.display()))?;
    let rows = parse_batch(&file.display().to_string(), &content[..])?;
    let gaits: Vec<EllipseGait> = rows
        .iter()
        .enumerate()
        .map(|(i, r)| {
            EllipseGait::new(r.center, r.amplitude, r.phase, set.omega).with_context(|| format!("batch row {}", i + 1))
        })
        .collect::<Result<_>>()?;
    let header = format!(
        "locomech snake gait batch v1 chain={chain:?} omega={} rtol={} format={:?} rows={} batch={:016x}",
        set.omega,
        set.rtol,
        set.format,
        gaits.len(),
        fingerprint(&content)
    );
    let (journal, done) = match set.out {
        Some(path) => {
            let (j, d) = Journal::open(path, &header, set.resume)?;
            (Some(j), d)
        }
        None => (None, Default::default()),
    };
    let mut items: Vec<Option<BatchItem>> = (0..gaits.len()).map(|_| None).collect();
    for (i, payload) in done {
        if i < items.len()
            && let Ok(item) = serde_json::from_str::<BatchItem>(&payload)
        {
            items[i] = Some(item);
        }
    }
    let missing: Vec<usize> = (0..gaits.len()).filter(|i| items[*i].is_none()).collect();
    if set.resume {
        ui.info(format!(
            "resuming: {} of {} rows already done",
            gaits.len() - missing.len(),
            gaits.len()
        ));
    }
    let bar = ui.progress(missing.len(), "gaits");
    let failure: std::sync::Mutex<Option<anyhow::Error>> = std::sync::Mutex::new(None);
    let computed: Vec<BatchItem> = missing
        .par_iter()
        .map(|&i| {
            let item = match evaluate_gait(chain, &gaits[i], set.rtol) {
                Ok(mut g) => {
                    g.row = Some(i + 1);
                    BatchItem::Done(g)
                }
                Err(e) => BatchItem::Failed {
                    row: i + 1,
                    error: e.to_string(),
                    displacement: None,
                },
            };
            if let Some(j) = &journal {
                let line = serde_json::to_string(&item).unwrap_or_default();
                if let Err(e) = j.record(i, &line)
                    && let Ok(mut f) = failure.lock()
                {
                    f.get_or_insert(e);
                }
            }
            bar.inc(1);
            item
        })
        .collect();
    bar.finish_and_clear();
    if let Some(e) = failure.into_inner().ok().flatten() {
        return Err(e);
    }
    for (k, item) in computed.into_iter().enumerate() {
        items[missing[k]] = Some(item);
    }
    let items: Vec<BatchItem> = items.into_iter().map(|i| i.expect("every row computed")).collect();
    let failures: Vec<(usize, String)> = items
        .iter()
        .filter_map(|i| match i {
            BatchItem::Failed { row, error, .. } => Some((*row, error.clone())),
            BatchItem::Done(_) => None,
        })
        .collect();
    let bytes = render_batch(&items, set.format)?;
    match (journal, set.out) {
        (Some(j), Some(path)) => {
            j.finish(path, &bytes)?;
            ui.info(format!("wrote {}", path.display()));
        }
        _ => {
            use std::io::Write as _;
            let mut stdout = std::io::stdout().lock();
            stdout.write_all(&bytes)?;
            stdout.flush()?;
        }
    }
    if let Some((row, msg)) = failures.first() {
        errln!(
            "error: {} of {} gaits failed (first: row {row}: {msg})",
            failures.len(),
            items.len()
        );
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

fn curvature(
    grid: &str,
    range: Option<&str>,
    out: &std::path::Path,
    robot: &RobotArgs,
    format: Format,
    ui: &Ui,
) -> Result<ExitCode> {
    let chain = robot.chain()?;
    let n: usize = grid
        .trim()
        .parse()
        .map_err(|_| anyhow::anyhow!("invalid --grid '{grid}': expected a whole number of points per axis"))?;
    let [lo, hi] = match range {
        Some(r) => numbers::<2>(r, "--range LO,HI")?,
        None => [-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2],
    };
    let grid = ShapeGrid::new(lo, hi, n)?;
    common::create_dir(out)?;
    let phase = ui.spinner(&format!("evaluating dA on the {n}×{n} grid"));
    let field = curvature_field(&chain, &grid);
    phase.set_message("writing curvature.csv");
    let table = curvature_table("curvature", &field, &["x", "y", "theta"]);
    common::write_atomic(&out.join("curvature.csv"), &common::table_csv(&table)?)?;
    phase.set_message("drawing the figure");
    let title = format!("links {:?}, frame {}", chain.lengths(), frame_name(chain.frame()));
    let fig = plots::curvature_figure(&field, &[], &title);
    common::write_atomic(&out.join("curvature.png"), &locomech_plot::render_png(&fig)?)?;
    common::write_atomic(&out.join("curvature.svg"), locomech_plot::render_svg(&fig)?.as_bytes())?;
    phase.finish_and_clear();
    let comp = |k: usize| {
        field
            .values
            .iter()
            .flatten()
            .map(|v| v[k])
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)))
    };
    let (xmin, xmax) = comp(0);
    let (tmin, tmax) = comp(2);
    let summary = json!({
        "grid": {"n": n, "lo": lo, "hi": hi},
        "masked": field.masked(),
        "neg_dA_x": {"min": xmin, "max": xmax},
        "neg_dA_theta": {"min": tmin, "max": tmax},
        "files": ["curvature.csv", "curvature.png", "curvature.svg"],
    });
    match format {
        Format::Json => print_json(&summary)?,
        Format::Csv => print_csv(
            &[
                "n",
                "lo",
                "hi",
                "masked",
                "neg_dA_x_min",
                "neg_dA_x_max",
                "neg_dA_theta_min",
                "neg_dA_theta_max",
            ],
            &[[n as f64, lo, hi, field.masked() as f64, xmin, xmax, tmin, tmax]
                .iter()
                .map(|v| v.to_string())
                .collect()],
        )?,
        Format::Table => {
            outln!(
                "grid {n}×{n} over [{lo}, {hi}]², {} singular points masked",
                field.masked()
            );
            outln!("d(−A)_x in [{}, {}]", fmt(xmin), fmt(xmax));
            outln!("d(−A)_θ in [{}, {}]", fmt(tmin), fmt(tmax));
            outln!("wrote {}", out.join("curvature.{csv,png,svg}").display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4000))]
        /// Random bytes never panic the batch parser: they parse or give an error.
        #[test]
        fn batch_parser_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
            let mut input = b"B1,B2,phase,c1,c2\n".to_vec();
            input.extend(&bytes);
            if let Ok(rows) = parse_batch("fuzz.csv", &input[..]) {
                prop_assert!(rows.iter().all(|r| r.amplitude.iter().chain(r.center.iter()).all(|v| v.is_finite()) && r.phase.is_finite()));
            }
            let _ = parse_batch("fuzz.csv", &bytes[..]);
        }

        /// Random cell text in a well-formed table: parsed values are always finite.
        #[test]
        fn batch_cells_are_validated(cells in proptest::collection::vec("[-+0-9.eEinfatyNI]{0,8}", 5)) {
            let input = format!("B1,B2,phase,c1,c2\n{}\n", cells.join(","));
            match parse_batch("fuzz.csv", input.as_bytes()) {
                Ok(rows) => prop_assert!(rows.iter().all(|r| r.phase.is_finite() && r.amplitude[0].is_finite())),
                Err(e) => prop_assert!(e.to_string().contains("fuzz.csv")),
            }
        }
    }
}
