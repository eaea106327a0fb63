//! The results of a study: one row per point (`index`, the axis values, the outputs, `error`),
//! as CSV lines in the project's number format (shortest round trip), so a row's bytes depend
//! only on the point; the manifest (`study.json`: hash, version, columns); Parquet beside the
//! CSV when the study asks for it and the binary has the `parquet` feature.

use super::eval::{Cell, Type, Value};
use super::file::Study;
use crate::output::{Pending, num};
use anyhow::{Context, Result, bail};
use std::io::{BufRead, Write};
use std::path::Path;

/// The results file of a folder.
pub const RESULTS_CSV: &str = "results.csv";
/// The Parquet results of a folder.
pub const RESULTS_PARQUET: &str = "results.parquet";
/// The manifest of a folder.
pub const MANIFEST: &str = "study.json";
/// The copy of the study file in a folder.
pub const STUDY_COPY: &str = "study.toml";

/// The copy of the study's robot file in a results folder (for studies that name one).
pub const ROBOT_COPY: &str = "robot.toml";

/// The locomech version written into results.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The columns of a study's results: name and type.
pub fn columns(study: &Study) -> Vec<(String, Type)> {
    let mut c = vec![("index".to_string(), Type::I64)];
    for (j, a) in study.axes.iter().enumerate() {
        c.push((a.name.clone(), study.axis_type(j)));
    }
    let outputs = study.evaluator.outputs();
    for &k in &study.outputs {
        if let Some(o) = outputs.get(k) {
            c.push((o.name.to_string(), o.ty));
        }
    }
    c.push(("error".to_string(), Type::Text));
    c
}

/// One CSV record (without its newline).
fn record<S: AsRef<[u8]>>(cells: impl IntoIterator<Item = S>) -> Result<String> {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    w.write_record(cells)?;
    let mut bytes = w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))?;
    if bytes.last() == Some(&b'\n') {
        bytes.pop();
    }
    String::from_utf8(bytes).context("a results row is not UTF-8")
}

/// The CSV header line (without its newline).
pub fn header(study: &Study) -> Result<String> {
    record(columns(study).iter().map(|(n, _)| n.as_str()))
}

/// Text on one line (a newline would end the row).
fn one_line(s: &str) -> String {
    s.replace(['\n', '\r'], " ")
}

fn value_cell(v: &Value) -> String {
    match v {
        Value::Num(x) => num(*x),
        Value::Bool(b) => b.to_string(),
        Value::Text(s) => one_line(s),
    }
}

/// The leading cells of point `i`'s row: its index and axis values.
pub fn prefix(i: usize, axis_values: &[Value]) -> Vec<String> {
    std::iter::once(i.to_string())
        .chain(axis_values.iter().map(value_cell))
        .collect()
}

/// Computes point `i` and formats its row (without its newline); the second value says whether
/// the point has an error. A point that fails, or whose output is not a finite number, has
/// its message in the `error` column and empty outputs.
pub fn compute_row(study: &Study, i: usize) -> Result<(String, bool)> {
    let ax = study.axis_values(i);
    let values = study.values(&ax);
    let e = study.evaluator;
    let outcome = e.evaluate(&study.params(&values)).and_then(|cells| {
        if let Some(k) = cells.iter().position(|c| matches!(c, Cell::Num(v) if !v.is_finite())) {
            let name = e.outputs().get(k).map_or("?", |o| o.name);
            bail!("the output {name} overflows double precision");
        }
        Ok(cells)
    });
    let mut row = prefix(i, &ax);
    let failed = outcome.is_err();
    match outcome {
        Ok(cells) => {
            for &k in &study.outputs {
                row.push(match cells.get(k) {
                    Some(Cell::Num(v)) => num(*v),
                    Some(Cell::Int(n)) => n.to_string(),
                    Some(Cell::Text(s)) => one_line(s),
                    Some(Cell::Bool(b)) => b.to_string(),
                    Some(Cell::Null) | None => String::new(),
                });
            }
            row.push(String::new());
        }
        Err(err) => {
            row.extend(study.outputs.iter().map(|_| String::new()));
            let msg = one_line(&format!("{err:#}"));
            // never empty: an empty error cell means success
            row.push(if msg.is_empty() { "failed".into() } else { msg });
        }
    }
    Ok((record(&row)?, failed))
}

/// The cells of one row as [`compute_row`] writes them (RFC 4180: a cell holding a comma or a
/// quote is quoted, its quotes doubled); `None` for a malformed row.
pub fn cells(line: &str) -> Option<Vec<String>> {
    let mut out = Vec::new();
    let mut chars = line.chars().peekable();
    loop {
        let mut cell = String::new();
        if chars.peek() == Some(&'"') {
            chars.next();
            loop {
                match chars.next()? {
                    '"' if chars.peek() == Some(&'"') => {
                        chars.next();
                        cell.push('"');
                    }
                    '"' => break,
                    c => cell.push(c),
                }
            }
            match chars.next() {
                None => {
                    out.push(cell);
                    return Some(out);
                }
                Some(',') => out.push(cell),
                Some(_) => return None,
            }
        } else {
            loop {
                match chars.next() {
                    None => {
                        out.push(cell);
                        return Some(out);
                    }
                    Some(',') => break,
                    Some('"') => return None,
                    Some(c) => cell.push(c),
                }
            }
            out.push(cell);
        }
    }
}

/// Whether a journalled row is point `i`'s (its index and axis values) with every column.
pub fn row_matches(study: &Study, i: usize, line: &str) -> bool {
    let want = prefix(i, &study.axis_values(i));
    cells(line)
        .is_some_and(|c| c.len() == want.len() + study.outputs.len() + 1 && want.iter().zip(&c).all(|(a, b)| a == b))
}

/// Whether a row has a non-empty `error` column (its last: an empty one leaves the row ending
/// in a comma).
pub fn row_failed(line: &str) -> bool {
    !line.ends_with(',')
}

/// The `error` cell of a row.
pub fn error_of(line: &str) -> String {
    cells(line).and_then(|mut c| c.pop()).unwrap_or_default()
}

/// The manifest: what the results are, for tools that read CSV.
fn manifest(study: &Study, errors: usize, parquet: bool) -> Result<Vec<u8>> {
    let cols: Vec<serde_json::Value> = columns(study)
        .iter()
        .map(|(n, t)| serde_json::json!({"name": n, "type": t.name()}))
        .collect();
    let mut files = vec![RESULTS_CSV];
    if parquet {
        files.push(RESULTS_PARQUET);
    }
    let m = serde_json::json!({
        "study": STUDY_COPY,
        "study_hash": study.hash,
        "locomech_version": VERSION,
        "command": study.evaluator.command(),
        "points": study.points,
        "errors": errors,
        "columns": cols,
        "files": files,
    });
    let mut out = serde_json::to_vec_pretty(&m)?;
    out.push(b'\n');
    Ok(out)
}

/// Counts the rows of a results file with an error (streaming).
fn count_errors(csv_path: &Path) -> Result<usize> {
    let f = std::fs::File::open(csv_path).with_context(|| format!("cannot read {}", csv_path.display()))?;
    let mut n = 0;
    let mut r = std::io::BufReader::with_capacity(1 << 20, f);
    let mut line = Vec::new();
    r.read_until(b'\n', &mut line)?;
    loop {
        line.clear();
        if r.read_until(b'\n', &mut line)? == 0 {
            return Ok(n);
        }
        if !line.ends_with(b",\n") {
            n += 1;
        }
    }
}

/// What a finished folder holds besides `results.csv`: the Parquet file (when asked for and
/// built in) and the manifest, written from `results.csv` atomically. Returns the number of
/// points with an error.
pub fn finalize(study: &Study, dir: &Path, ui: &crate::common::Ui) -> Result<usize> {
    let csv_path = dir.join(RESULTS_CSV);
    let errors = count_errors(&csv_path)?;
    let parquet = study.parquet && parquet_built_in();
    if parquet {
        write_parquet(study, &csv_path, &dir.join(RESULTS_PARQUET))?;
    } else if study.parquet {
        ui.info(PARQUET_MISSING);
    }
    crate::output::write_atomic(&dir.join(MANIFEST), &manifest(study, errors, parquet)?)?;
    Ok(errors)
}

/// The note printed when a study asks for Parquet from a binary without it.
pub const PARQUET_MISSING: &str = "note: results.parquet not written: this locomech was built without Parquet support (build it with --features parquet); results.csv holds the same data";

/// Whether this binary writes Parquet.
pub fn parquet_built_in() -> bool {
    cfg!(feature = "parquet")
}

#[cfg(feature = "parquet")]
fn write_parquet(study: &Study, csv_path: &Path, out: &Path) -> Result<()> {
    super::parquet::write(study, &columns(study), csv_path, out)
}

#[cfg(not(feature = "parquet"))]
fn write_parquet(_: &Study, _: &Path, _: &Path) -> Result<()> {
    bail!("{PARQUET_MISSING}")
}

/// Writes `results.csv` from rows in index order (`rows` yields them), atomically.
pub fn write_results(study: &Study, dir: &Path, rows: &mut dyn FnMut(&mut dyn Write) -> Result<()>) -> Result<()> {
    let mut p = Pending::create(&dir.join(RESULTS_CSV))?;
    writeln!(p.writer(), "{}", header(study)?)?;
    rows(p.writer())?;
    p.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_read_back_what_records_write() {
        for row in [
            vec!["0", "1.5", "", "x"],
            vec!["1", "a,b", "say \"hi\"", ""],
            vec!["2", "", "", "the frequency, ω = 0.1, is \"low\","],
        ] {
            let line = record(&row).unwrap();
            assert_eq!(cells(&line).unwrap(), row, "{line}");
            assert_eq!(row_failed(&line), !row[3].is_empty(), "{line}");
            assert_eq!(error_of(&line), row[3]);
        }
        assert!(cells("1,\"open").is_none());
        assert!(cells("1,a\"b").is_none());
        assert!(cells("1,\"a\"b").is_none());
    }
}
