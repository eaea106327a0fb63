//! `locomech snake gait --batch`: many two-joint gaits from a CSV file, evaluated in parallel
//! and written durably row by row (resumable).

use super::{GAIT_CSV, GaitRow, evaluate_gait, gait_csv_row};
use crate::common::{Format, Ui, number};
use crate::journal::Journal;
use crate::output::{self, fmt};
use anyhow::{Context, Result, bail};
use locomech::gait::EllipseGait;
use locomech::system::kinematic::KinematicChain;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

/// One element of the batch output.
#[derive(Serialize, Deserialize)]
#[serde(untagged)]
enum BatchItem {
    Done(Box<GaitRow<EllipseGait>>),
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
pub struct Settings<'a> {
    /// Angular frequency of every gait.
    pub omega: f64,
    /// Relative tolerance of the integration.
    pub rtol: f64,
    /// Output format.
    pub format: Format,
    /// The output file, if any.
    pub out: Option<&'a std::path::Path>,
    /// Whether to continue an interrupted run.
    pub resume: bool,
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

pub fn gait_batch(chain: &KinematicChain, file: &Path, set: Settings<'_>, ui: &Ui) -> Result<ExitCode> {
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
