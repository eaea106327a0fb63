//! `locomech snake …`: the three-link kinematic wheeled snake.

use crate::common::{self, Format, Numbers, Ui, exactly, number, print_csv, print_json};
use crate::journal::Journal;
use crate::output::{self, Staging, fmt, num};
use crate::plots;
use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand, ValueEnum};
use locomech::connection::grid::{ShapeGrid, evaluate_rows};
use locomech::connection::{LocalConnection, lie_bracket, report};
use locomech::figures::curvature_field;
use locomech::gait::{EllipseGait, GaitError, StokesStatus, reconstruct, stokes};
use locomech::ode::OdeOptions;
use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::io::Write;
use std::path::{Path, PathBuf};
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
        chain(&common::params(&self.params, &LENGTH_NAMES)?, self.frame)
    }
}

/// The names of the link-length parameters: `R` (equal links) or `R1`, `R2`, `R3` (each 1
/// unless given).
pub const LENGTH_NAMES: [&str; 4] = ["R", "R1", "R2", "R3"];

/// The wheeled chain of named link lengths ([`LENGTH_NAMES`], others ignored) in `frame`.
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
    /// The local connection A (ξ = −A ḃ), its exterior derivative dA and the bracket [A1, A2] at a shape.
    Connection {
        /// The shape α1,α2.
        #[arg(long, value_name = "A1,A2", allow_hyphen_values = true, value_parser = common::list)]
        shape: Numbers,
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
            required_unless_present = "batch",
            value_parser = common::list
        )]
        amplitude: Option<Numbers>,
        /// Phase lag φ of α2 behind α1 (radians).
        #[arg(
            long,
            value_name = "PHI",
            allow_hyphen_values = true,
            required_unless_present = "batch",
            value_parser = common::finite
        )]
        phase: Option<f64>,
        /// Centre c1,c2.
        #[arg(long, value_name = "C1,C2", allow_hyphen_values = true, default_value = "0,0", value_parser = common::list)]
        center: Numbers,
        /// Angular frequency ω (only rescales time).
        #[arg(long, value_name = "W", default_value = "1", allow_hyphen_values = true, value_parser = common::finite)]
        frequency: f64,
        /// Relative tolerance of the integration.
        #[arg(long, default_value = "1e-10", allow_hyphen_values = true, value_parser = common::finite)]
        rtol: f64,
        /// A CSV file with columns B1,B2,phase,c1,c2: evaluate every row (in parallel).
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
    /// The exterior derivative d(−A) over a shape grid: CSV data and a figure.
    Curvature {
        /// Points per axis.
        #[arg(long, value_name = "N", default_value = "201", allow_hyphen_values = true, value_parser = common::count)]
        grid: usize,
        /// Range LO,HI of both joint angles (default ±π/2).
        #[arg(long, value_name = "LO,HI", allow_hyphen_values = true, value_parser = common::list)]
        range: Option<Numbers>,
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
            let omega = frequency;
            check_rtol(rtol)?;
            match batch {
                Some(file) => {
                    let format = match &out {
                        Some(path) => {
                            crate::output::check_out_file(path, &[&file])?;
                            common::file_format(path, format, Format::Table)
                        }
                        None => format.unwrap_or_default(),
                    };
                    gait_batch(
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
                    )
                }
                None => {
                    let amplitude = exactly::<2>(amplitude.as_deref().unwrap_or_default(), "--amplitude B1,B2")?;
                    let phase = phase.unwrap_or_default();
                    let center = exactly::<2>(&center, "--center C1,C2")?;
                    let gait = EllipseGait::new(center, amplitude, phase, omega)?;
                    let row = evaluate_gait(&chain, &gait, rtol)?;
                    print_gait(&row, format.unwrap_or_default())?;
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
        } => curvature(grid, range.as_deref(), out.as_deref(), &robot, format, ui),
    }
}

fn connection(shape: &[f64], robot: &RobotArgs, format: Format) -> Result<ExitCode> {
    let chain = robot.chain()?;
    let b = exactly::<2>(shape, "--shape A1,A2")?;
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
            print_csv(&header, &[row.iter().map(|v| num(*v)).collect()])?;
        }
        Format::Table => {
            let links: Vec<String> = chain.lengths().iter().map(|r| num(*r)).collect();
            outln!(
                "shape (α1, α2) = ({}, {})   frame {}   links [{}]",
                num(b[0]),
                num(b[1]),
                frame_name(chain.frame()),
                links.join(", ")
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
    /// `∬(−dA + [A1, A2])`, where it exists.
    pub stokes_bracket: Option<[f64; 3]>,
    /// Removable crossings of the singular set.
    pub crossings: Vec<locomech::gait::Crossing>,
    /// Right-hand-side evaluations of the reconstruction.
    pub rhs_evals: usize,
    gait: EllipseGait,
}

/// Reconstructs one gait and its Stokes estimates (what `snake gait` prints).
pub fn evaluate_gait(chain: &WheeledChain, gait: &EllipseGait, rtol: f64) -> Result<GaitRow, GaitError> {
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
    let mut row: Vec<String> = r.displacement.iter().chain(&r.loop_integral).map(|v| num(*v)).collect();
    for s in [r.stokes, r.stokes_bracket] {
        row.extend((0..3).map(|k| s.map(|v| num(v[k])).unwrap_or_default()));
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

/// One element of the batch output.
#[derive(Serialize, Deserialize)]
#[serde(untagged)]
enum BatchItem {
    Done(Box<GaitRow>),
    Failed {
        row: usize,
        error: String,
        displacement: Option<[f64; 3]>,
    },
}

impl BatchItem {
    fn row(&self) -> Option<usize> {
        match self {
            BatchItem::Done(g) => g.row,
            BatchItem::Failed { row, .. } => Some(*row),
        }
    }
}

/// One parsed batch row.
struct BatchRow {
    amplitude: [f64; 2],
    phase: f64,
    center: [f64; 2],
}

/// The most rows a batch file may hold.
pub const MAX_BATCH_ROWS: usize = 1_000_000;

/// The longest line a batch file may hold, in bytes.
const MAX_LINE: usize = 1 << 20;

/// Reads a batch file, fingerprinting its bytes (FNV-1a) and bounding its line lengths, so that
/// a file without newlines (`/dev/zero`) fails at once in bounded memory.
struct Guarded<R> {
    inner: R,
    hash: u64,
    line: usize,
}

impl<R: std::io::Read> std::io::Read for Guarded<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        for &b in &buf[..n] {
            self.hash = (self.hash ^ b as u64).wrapping_mul(0x100000001b3);
            if b == b'\n' {
                self.line = 0;
            } else {
                self.line += 1;
                if self.line > MAX_LINE {
                    return Err(std::io::Error::new(
                        std::io::ErrorKind::InvalidData,
                        format!("a line is longer than {MAX_LINE} bytes"),
                    ));
                }
            }
        }
        Ok(n)
    }
}

/// The physical line (1-based) of the first content at or after byte `offset` of the bytes
/// `input` yields (a record's offset may point at blank lines skipped before it), counting
/// every newline (blank lines and newlines inside quoted cells included).
fn physical_line(input: impl std::io::Read, offset: u64) -> usize {
    use std::io::Read;
    let mut lines = 1;
    for (i, b) in std::io::BufReader::new(input).bytes().enumerate() {
        let Ok(b) = b else { break };
        if i as u64 >= offset && b != b'\n' && b != b'\r' {
            break;
        }
        if b == b'\n' {
            lines += 1;
        }
    }
    lines
}

/// [`physical_line`] in a file.
fn line_at(file: &Path) -> impl Fn(u64) -> usize + '_ {
    move |offset| std::fs::File::open(file).map_or(0, |f| physical_line(f, offset))
}

/// Parses a batch CSV (columns B1,B2,phase,c1,c2), naming the file, line and column of any
/// bad cell; `line_of` maps a byte offset of the input to its physical line.
fn parse_batch<R: std::io::Read>(name: &str, input: R, line_of: &dyn Fn(u64) -> usize) -> Result<Vec<BatchRow>> {
    let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(input);
    let headers = reader
        .headers()
        .with_context(|| format!("cannot read the header of {name}"))?
        .clone();
    let need = ["B1", "B2", "phase", "c1", "c2"];
    let mut idx = [0usize; 5];
    for (k, col) in need.iter().enumerate() {
        let mut found = headers.iter().enumerate().filter(|(_, h)| h == col).map(|(i, _)| i);
        idx[k] = found
            .next()
            .with_context(|| format!("{name}: missing column '{col}' (need B1,B2,phase,c1,c2)"))?;
        if found.next().is_some() {
            bail!("{name}: column '{col}' appears twice in the header");
        }
    }
    let mut rows = Vec::new();
    let mut record = csv::StringRecord::new();
    loop {
        let more = match reader.read_record(&mut record) {
            Ok(more) => more,
            Err(e) => {
                let line = line_of(e.position().map_or(reader.position().byte(), |p| p.byte()));
                let what = match e.kind() {
                    csv::ErrorKind::UnequalLengths { expected_len, len, .. } => {
                        format!("{len} fields where the header has {expected_len}")
                    }
                    csv::ErrorKind::Utf8 { .. } => "the row is not valid UTF-8".to_string(),
                    csv::ErrorKind::Io(io) => io.to_string(),
                    _ => e.to_string(),
                };
                bail!("{name}: malformed row at line {line}: {what}");
            }
        };
        if !more {
            break;
        }
        let byte = record.position().map_or(0, |p| p.byte());
        if rows.len() >= MAX_BATCH_ROWS {
            bail!("{name}: more than {MAX_BATCH_ROWS} rows; split the batch into several files");
        }
        let mut v = [0.0; 5];
        for (k, col) in need.iter().enumerate() {
            let cell = record.get(idx[k]).unwrap_or("");
            v[k] = match cell.trim().parse::<f64>() {
                Ok(x) if x.is_finite() => x,
                // the line is found (by rereading the input) only for the error message
                _ => number(cell, &format!("{name} line {} column {col}", line_of(byte)))?,
            };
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

/// Rows per block: evaluated in parallel, then written in order and dropped.
const BLOCK: usize = 8192;

/// Writes batch items in one of the output formats, one at a time.
struct BatchWriter {
    format: Format,
    count: usize,
}

impl BatchWriter {
    /// Writes item `i` (of `count`) from its compact JSON (and the parsed item, if at hand),
    /// with the header before the first and the footer after the last.
    fn write(&self, w: &mut dyn Write, i: usize, json: &str, item: Option<&BatchItem>) -> Result<()> {
        let last = i + 1 == self.count;
        let parsed;
        let item = match (self.format, item) {
            (Format::Json, _) => None,
            (_, Some(item)) => Some(item),
            (_, None) => {
                parsed = serde_json::from_str::<BatchItem>(json).context("corrupt journal entry")?;
                Some(&parsed)
            }
        };
        match (self.format, item) {
            (Format::Json, _) | (_, None) => {
                if i == 0 {
                    w.write_all(b"[\n")?;
                }
                w.write_all(json.as_bytes())?;
                w.write_all(if last { b"\n]\n" } else { b",\n" })?;
            }
            (Format::Csv, Some(item)) => {
                let mut cw = csv::WriterBuilder::new().has_headers(false).from_writer(&mut *w);
                if i == 0 {
                    let mut header = vec!["row"];
                    header.extend(GAIT_CSV);
                    header.push("error");
                    cw.write_record(&header)?;
                }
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
                cw.write_record(&row)?;
                cw.flush()?;
            }
            (Format::Table, Some(item)) => {
                if i == 0 {
                    writeln!(w, "{:>7} {:>14} {:>14} {:>14}", "row", "x", "y", "θ")?;
                }
                match item {
                    BatchItem::Done(g) => writeln!(
                        w,
                        "{:>7} {:>14} {:>14} {:>14}",
                        g.row.unwrap_or(0),
                        fmt(g.displacement[0]),
                        fmt(g.displacement[1]),
                        fmt(g.displacement[2])
                    )?,
                    BatchItem::Failed { row, error, .. } => writeln!(w, "{row:>7} error: {error}")?,
                }
            }
        }
        Ok(())
    }
}

/// The first failed row and the number of failures.
#[derive(Default)]
struct Failures {
    count: usize,
    first: Option<(usize, String)>,
}

impl Failures {
    fn note(&mut self, item: &BatchItem) {
        if let BatchItem::Failed { row, error, .. } = item {
            self.count += 1;
            if self.first.as_ref().is_none_or(|(r, _)| row < r) {
                self.first = Some((*row, error.clone()));
            }
        }
    }
}

fn gait_batch(chain: &WheeledChain, file: &Path, set: Settings<'_>, ui: &Ui) -> Result<ExitCode> {
    if let Some(out) = set.out {
        output::check_out_file(out, &[file])?;
    }
    if file.is_dir() {
        bail!("cannot read batch file {}: it is a folder", file.display());
    }
    let name = file.display().to_string();
    let f = std::fs::File::open(file).with_context(|| format!("cannot read batch file {name}"))?;
    let mut input = Guarded {
        inner: std::io::BufReader::new(f),
        hash: 0xcbf29ce484222325,
        line: 0,
    };
    let rows = parse_batch(&name, &mut input, &line_at(file))?;
    let gaits: Vec<EllipseGait> = rows
        .iter()
        .enumerate()
        .map(|(i, r)| {
            EllipseGait::new(r.center, r.amplitude, r.phase, set.omega).with_context(|| format!("batch row {}", i + 1))
        })
        .collect::<Result<_>>()?;
    drop(rows);
    let n = gaits.len();
    let header = format!(
        "locomech snake gait batch v2 chain={chain:?} omega={} rtol={} format={:?} rows={n} batch={:016x}",
        set.omega, set.rtol, set.format, input.hash
    );
    let mut failures = Failures::default();
    let (journal, done) = match set.out {
        Some(path) => {
            if set.resume && path.exists() && !crate::journal::journal_path(path).exists() {
                ui.info(format!(
                    "{} was completed by an earlier run; nothing to resume (delete it to recompute)",
                    path.display()
                ));
                return Ok(ExitCode::SUCCESS);
            }
            // a journal line is kept only if it is this row's result for this row's gait
            let mut valid = |i: usize, payload: &str| {
                let Ok(item) = serde_json::from_str::<BatchItem>(payload) else {
                    return false;
                };
                let ok = i < n
                    && item.row() == Some(i + 1)
                    && match &item {
                        BatchItem::Done(g) => g.gait == gaits[i],
                        BatchItem::Failed { .. } => true,
                    };
                if ok {
                    failures.note(&item);
                }
                ok
            };
            let (j, d) = Journal::open(path, &header, set.resume, &mut valid)?;
            (Some(j), d)
        }
        None => (None, Default::default()),
    };
    let missing: Vec<usize> = (0..n).filter(|i| !done.contains(i)).collect();
    if set.resume {
        ui.info(format!("resuming: {} of {n} rows already done", n - missing.len()));
    }
    let writer = BatchWriter {
        format: set.format,
        count: n,
    };
    let bar = ui.progress(missing.len(), "gaits");
    let mut stdout = std::io::BufWriter::with_capacity(1 << 20, std::io::stdout().lock());
    let failure: std::sync::Mutex<Option<anyhow::Error>> = std::sync::Mutex::new(None);
    for block in missing.chunks(BLOCK) {
        // each row reaches the journal as soon as it is computed (a kill loses at most the
        // journal's commit interval); stdout gets the block in order
        let items: Vec<(usize, BatchItem, String)> = block
            .par_iter()
            .map(|&i| {
                let item = match evaluate_gait(chain, &gaits[i], set.rtol) {
                    Ok(mut g) => {
                        g.row = Some(i + 1);
                        BatchItem::Done(Box::new(g))
                    }
                    Err(e) => BatchItem::Failed {
                        row: i + 1,
                        error: format!("{:#}", anyhow::Error::new(e)),
                        displacement: None,
                    },
                };
                let line = serde_json::to_string(&item).unwrap_or_default();
                if let Some(j) = &journal
                    && let Err(e) = j.record(i, &line)
                    && let Ok(mut f) = failure.lock()
                {
                    f.get_or_insert(e);
                }
                bar.inc(1);
                (i, item, line)
            })
            .collect();
        if let Some(e) = failure.lock().ok().and_then(|mut f| f.take()) {
            return Err(e);
        }
        for (i, item, line) in &items {
            failures.note(item);
            if journal.is_none() {
                writer.write(&mut stdout, *i, line, Some(item))?;
            }
        }
    }
    bar.finish_and_clear();
    stdout.flush()?;
    if let (Some(j), Some(path)) = (journal, set.out) {
        j.finish(path, n, &mut |w, i, payload| writer.write(w, i, payload, None))?;
        ui.info(format!("wrote {}", path.display()));
    }
    if let Some((row, msg)) = &failures.first {
        errln!(
            "error: {} of {n} gaits failed (first: row {row}: {})",
            failures.count,
            msg
        );
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

/// Grid points drawn in the figure per axis at most (a finer grid is drawn from a uniform
/// grid of this size over the same range; its CSV holds every point).
const FIGURE_GRID: usize = 801;

/// Rows of the grid evaluated and written at a time.
const ROW_BLOCK: usize = 64;

/// Running extremes of a grid's components.
struct Extremes {
    min: [f64; 3],
    max: [f64; 3],
    masked: usize,
}

impl Extremes {
    fn new() -> Self {
        Self {
            min: [f64::INFINITY; 3],
            max: [f64::NEG_INFINITY; 3],
            masked: 0,
        }
    }
    fn add(&mut self, v: &Option<[f64; 3]>) {
        match v {
            Some(v) => {
                for ((lo, hi), x) in self.min.iter_mut().zip(self.max.iter_mut()).zip(v) {
                    *lo = lo.min(*x);
                    *hi = hi.max(*x);
                }
            }
            None => self.masked += 1,
        }
    }
    /// `[min, max]` of component `k`, `None` when every point is masked.
    fn range(&self, k: usize) -> Option<[f64; 2]> {
        (self.min[k] <= self.max[k]).then_some([self.min[k], self.max[k]])
    }
}

/// Formats rows of a curvature grid as CSV lines (`alpha1,alpha2,neg_dA_x,neg_dA_y,neg_dA_theta`,
/// masked components empty), in parallel.
fn curvature_csv_block(grid: &ShapeGrid, rows: std::ops::Range<usize>, values: &[Option<[f64; 3]>]) -> Vec<u8> {
    let n = grid.n();
    let axis = grid.axis();
    let parts: Vec<Vec<u8>> = rows
        .clone()
        .into_par_iter()
        .zip(values.par_chunks(n))
        .map(|(i2, row)| {
            let mut b = Vec::with_capacity(n * 64);
            for (i1, v) in row.iter().enumerate() {
                output::push_num(&mut b, axis[i1]);
                b.push(b',');
                output::push_num(&mut b, axis[i2]);
                for k in 0..3 {
                    b.push(b',');
                    if let Some(v) = v {
                        output::push_num(&mut b, v[k]);
                    }
                }
                b.push(b'\n');
            }
            b
        })
        .collect();
    parts.concat()
}

fn curvature(
    n: usize,
    range: Option<&[f64]>,
    out: Option<&Path>,
    robot: &RobotArgs,
    format: Format,
    ui: &Ui,
) -> Result<ExitCode> {
    let chain = robot.chain()?;
    let [lo, hi] = match range {
        Some(r) => exactly::<2>(r, "--range LO,HI")?,
        None => [-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2],
    };
    let grid = ShapeGrid::new(lo, hi, n)?;
    let neg_da = |b: [f64; 2]| chain.exterior_derivative(b).map(|d| [-d[0], -d[1], -d[2]]);
    let mut ext = Extremes::new();
    let phase = ui.spinner(&format!("evaluating d(−A) on the {n}×{n} grid"));
    let header = b"alpha1,alpha2,neg_dA_x,neg_dA_y,neg_dA_theta\n";
    // Without --out the grid goes to stdout (through a spill file, so that a failure prints
    // nothing); with --out to curvature.csv in a staged folder.
    let mut staging = out.map(Staging::new).transpose()?;
    let mut spill = match (&staging, format) {
        (None, _) => Some(output::Spill::new()?),
        _ => None,
    };
    {
        let sink: &mut dyn Write = match (&mut staging, &mut spill) {
            (Some(s), _) => s.create("curvature.csv")?,
            (None, Some(sp)) => sp,
            (None, None) => unreachable!("one sink is open"),
        };
        let table = out.is_none() && format == Format::Table;
        let json = out.is_none() && format == Format::Json;
        if json {
            sink.write_all(b"{\"points\":[\n")?;
        } else if table {
            writeln!(
                sink,
                "{:>12} {:>12} {:>14} {:>14} {:>14}",
                "α1", "α2", "d(−A)_x", "d(−A)_y", "d(−A)_θ"
            )?;
        } else {
            sink.write_all(header)?;
        }
        let axis = grid.axis();
        let mut first = true;
        for start in (0..n).step_by(ROW_BLOCK) {
            let rows = start..(start + ROW_BLOCK).min(n);
            let values = evaluate_rows(&grid, rows.clone(), neg_da);
            values.iter().for_each(|v| ext.add(v));
            if table || json {
                for (k, v) in values.iter().enumerate() {
                    let (a1, a2) = (axis[k % n], axis[rows.start + k / n]);
                    if table {
                        let c = |k: usize| v.map_or("masked".to_string(), |v| fmt(v[k]));
                        writeln!(
                            sink,
                            "{:>12} {:>12} {:>14} {:>14} {:>14}",
                            fmt(a1),
                            fmt(a2),
                            c(0),
                            c(1),
                            c(2)
                        )?;
                    } else {
                        if !first {
                            sink.write_all(b",\n")?;
                        }
                        first = false;
                        serde_json::to_writer(&mut *sink, &json!({"shape": [a1, a2], "neg_dA": v}))?;
                    }
                }
            } else {
                sink.write_all(&curvature_csv_block(&grid, rows, &values))?;
            }
        }
        if json {
            let summary = summary_json(&grid, &ext, &[]);
            write!(sink, "\n],\"summary\":")?;
            serde_json::to_writer(&mut *sink, &summary)?;
            sink.write_all(b"}\n")?;
        }
    }
    if let Some(sp) = spill {
        phase.finish_and_clear();
        sp.finish()?;
        return Ok(ExitCode::SUCCESS);
    }
    let Some(mut staging) = staging else {
        unreachable!("a staging folder without a spill")
    };
    phase.set_message("drawing the figure");
    let coarse = if n <= FIGURE_GRID {
        curvature_field(&chain, &grid)
    } else {
        curvature_field(&chain, &ShapeGrid::new(lo, hi, FIGURE_GRID)?)
    };
    let title = format!("links {:?}, frame {}", chain.lengths(), frame_name(chain.frame()));
    let fig = plots::curvature_figure(&coarse, &[], &title);
    staging.write("curvature.png", &locomech_plot::render_png(&fig)?)?;
    staging.write("curvature.svg", locomech_plot::render_svg(&fig)?.as_bytes())?;
    let dir = staging.dir().to_path_buf();
    staging.commit()?;
    phase.finish_and_clear();
    let files = ["curvature.csv", "curvature.png", "curvature.svg"];
    let summary = summary_json(&grid, &ext, &files);
    match format {
        Format::Json => print_json(&summary)?,
        Format::Csv => {
            let r = |k: usize, j: usize| ext.range(k).map(|r| num(r[j])).unwrap_or_default();
            print_csv(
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
                &[vec![
                    n.to_string(),
                    num(lo),
                    num(hi),
                    ext.masked.to_string(),
                    r(0, 0),
                    r(0, 1),
                    r(2, 0),
                    r(2, 1),
                ]],
            )?
        }
        Format::Table => {
            outln!(
                "grid {n}×{n} over [{}, {}]², {} singular points masked",
                num(lo),
                num(hi),
                ext.masked
            );
            for (k, name) in [(0, "x"), (2, "θ")] {
                match ext.range(k) {
                    Some([a, b]) => outln!("d(−A)_{name} in [{}, {}]", fmt(a), fmt(b)),
                    None => outln!("d(−A)_{name}: every point is masked"),
                }
            }
            outln!("wrote {}", dir.join("curvature.{csv,png,svg}").display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn summary_json(grid: &ShapeGrid, ext: &Extremes, files: &[&str]) -> serde_json::Value {
    let range = |k: usize| ext.range(k).map(|[a, b]| json!({"min": a, "max": b}));
    let mut v = json!({
        "grid": {"n": grid.n(), "lo": grid.lo(), "hi": grid.hi()},
        "masked": ext.masked,
        "neg_dA_x": range(0),
        "neg_dA_theta": range(2),
    });
    if !files.is_empty() {
        v["files"] = json!(files);
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn lines_of(bytes: &[u8]) -> impl Fn(u64) -> usize + '_ {
        move |offset| physical_line(bytes, offset)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4000))]
        /// Random bytes never panic the batch parser: they parse or give an error.
        #[test]
        fn batch_parser_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
            let mut input = b"B1,B2,phase,c1,c2\n".to_vec();
            input.extend(&bytes);
            if let Ok(rows) = parse_batch("fuzz.csv", &input[..], &lines_of(&input)) {
                prop_assert!(rows.iter().all(|r| r.amplitude.iter().chain(r.center.iter()).all(|v| v.is_finite()) && r.phase.is_finite()));
            }
            let _ = parse_batch("fuzz.csv", &bytes[..], &lines_of(&bytes));
        }

        /// Random cell text in a well-formed table: parsed values are always finite.
        #[test]
        fn batch_cells_are_validated(cells in proptest::collection::vec("[-+0-9.eEinfatyNI]{0,8}", 5)) {
            let input = format!("B1,B2,phase,c1,c2\n{}\n", cells.join(","));
            match parse_batch("fuzz.csv", input.as_bytes(), &lines_of(input.as_bytes())) {
                Ok(rows) => prop_assert!(rows.iter().all(|r| r.phase.is_finite() && r.amplitude[0].is_finite())),
                Err(e) => prop_assert!(e.to_string().contains("fuzz.csv")),
            }
        }
    }
}
