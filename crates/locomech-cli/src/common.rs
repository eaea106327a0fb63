//! Conventions shared by every command: `--param NAME=VALUE`, number lists, output formats,
//! progress.

use anyhow::{Context, Result, bail};
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::Write;

/// Progress bars and messages on stderr, per `--quiet` / `--verbose`.
#[derive(Debug, Clone, Copy)]
pub struct Ui {
    quiet: bool,
    verbose: bool,
}

impl Ui {
    /// The settings of one invocation.
    pub fn new(quiet: bool, verbose: bool) -> Self {
        Self { quiet, verbose }
    }

    /// Whether `--verbose` was given.
    #[cfg(feature = "serve")]
    pub fn verbose(&self) -> bool {
        self.verbose
    }

    /// A progress bar over `len` items; drawn only on a terminal and never with `--quiet`.
    pub fn progress(&self, len: usize, what: &str) -> indicatif::ProgressBar {
        if self.quiet {
            return indicatif::ProgressBar::hidden();
        }
        let bar = indicatif::ProgressBar::with_draw_target(Some(len as u64), indicatif::ProgressDrawTarget::stderr());
        let template = format!("{{bar:40}} {{pos}}/{{len}} {what} ({{elapsed}}, ~{{eta}} left)");
        bar.set_style(
            indicatif::ProgressStyle::with_template(&template)
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    }

    /// A progress bar over simulated time `[0, t_end]`: set its position with
    /// [`TimeBar::at`]. Drawn only on a terminal and never with `--quiet`.
    pub fn time_progress(&self, t_end: f64, what: &str) -> TimeBar {
        let bar = if self.quiet {
            indicatif::ProgressBar::hidden()
        } else {
            let bar =
                indicatif::ProgressBar::with_draw_target(Some(TimeBar::STEPS), indicatif::ProgressDrawTarget::stderr());
            let template = format!("{{bar:40}} {{percent}}% of {what} ({{elapsed}}, ~{{eta}} left)");
            bar.set_style(
                indicatif::ProgressStyle::with_template(&template)
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            bar
        };
        TimeBar { bar, t_end }
    }

    /// A spinner naming the phase of a long computation (change it with `set_message`).
    /// Drawn only on a terminal and never with `--quiet`.
    pub fn spinner(&self, msg: &str) -> indicatif::ProgressBar {
        if self.quiet {
            return indicatif::ProgressBar::hidden();
        }
        let bar = indicatif::ProgressBar::with_draw_target(None, indicatif::ProgressDrawTarget::stderr());
        bar.set_style(
            indicatif::ProgressStyle::with_template("{spinner} {msg} ({elapsed})")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
        );
        bar.set_message(msg.to_string());
        bar.enable_steady_tick(std::time::Duration::from_millis(120));
        bar
    }

    /// An informational message (suppressed by `--quiet`).
    pub fn info(&self, msg: impl std::fmt::Display) {
        if !self.quiet {
            errln!("{msg}");
        }
    }

    /// A detail shown only with `--verbose`.
    pub fn detail(&self, msg: impl std::fmt::Display) {
        if self.verbose {
            errln!("{msg}");
        }
    }
}

/// A progress bar over simulated time.
pub struct TimeBar {
    bar: indicatif::ProgressBar,
    t_end: f64,
}

impl TimeBar {
    const STEPS: u64 = 1000;

    /// The integration has reached time `t`.
    pub fn at(&self, t: f64) {
        let frac = (t / self.t_end).clamp(0.0, 1.0);
        self.bar.set_position((frac * Self::STEPS as f64) as u64);
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// How results are printed on stdout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Format {
    /// Aligned text for people.
    #[default]
    Table,
    /// One JSON document.
    Json,
    /// Comma-separated values with a header row.
    Csv,
}

/// The format of an output file: the explicit `--format` if given, else its extension
/// (`.json`, `.csv`, `.txt` for a table), else `fallback`.
pub fn file_format(path: &std::path::Path, explicit: Option<Format>, fallback: Format) -> Format {
    if let Some(f) = explicit {
        return f;
    }
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("json") => Format::Json,
        Some("csv") => Format::Csv,
        Some("txt") => Format::Table,
        _ => fallback,
    }
}

/// A finite number (a clap value parser: its message completes "invalid value … for --flag").
pub fn finite(s: &str) -> std::result::Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err("must be a finite number".into()),
        Err(_) => Err("not a number".into()),
    }
}

/// Comma-separated numbers given as one flag value.
#[derive(Debug, Clone, PartialEq)]
pub struct Numbers(pub Vec<f64>);

impl std::ops::Deref for Numbers {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        &self.0
    }
}

/// Comma-separated finite numbers (a clap value parser).
pub fn list(s: &str) -> std::result::Result<Numbers, String> {
    s.split(',')
        .map(|p| finite(p).map_err(|e| format!("'{}' {e}", crate::output::excerpt(p.trim()))))
        .collect::<std::result::Result<Vec<f64>, String>>()
        .map(Numbers)
}

/// A whole number (a clap value parser).
pub fn count(s: &str) -> std::result::Result<usize, String> {
    s.trim().parse::<usize>().map_err(|_| "expected a whole number".into())
}

/// Exactly `N` numbers of a list, naming the flag and its form (e.g. `--shape A1,A2`).
pub fn exactly<const N: usize>(v: &[f64], what: &str) -> Result<[f64; N]> {
    v.try_into()
        .map_err(|_| anyhow::anyhow!("invalid {what}: expected {N} comma-separated numbers, got {}", v.len()))
}

/// Parses a number, naming the flag in the error.
pub fn number(s: &str, what: &str) -> Result<f64> {
    let shown = crate::output::excerpt(s);
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| anyhow::anyhow!("invalid {what} '{shown}': not a number"))?;
    if !v.is_finite() {
        bail!("invalid {what} '{shown}': must be a finite number");
    }
    Ok(v)
}

/// Parses repeated `--param NAME=VALUE[,NAME=VALUE…]` against the names a command knows.
pub fn params(raw: &[String], known: &[&str]) -> Result<BTreeMap<String, f64>> {
    let mut out = BTreeMap::new();
    for item in raw.iter().flat_map(|r| r.split(',')) {
        let item = item.trim();
        if item.is_empty() {
            bail!("invalid --param '': expected NAME=VALUE");
        }
        let Some((name, value)) = item.split_once('=') else {
            bail!("invalid --param '{item}': expected NAME=VALUE");
        };
        let name = name.trim();
        if !known.contains(&name) {
            bail!(
                "unknown parameter '{name}' in --param '{item}' (known: {})",
                known.join(", ")
            );
        }
        let v = number(value, &format!("--param {name}"))?;
        if out.insert(name.to_string(), v).is_some() {
            bail!("parameter '{name}' given twice");
        }
    }
    Ok(out)
}

/// Parses `LO:HI:N` (a frequency range with N points).
pub fn frequency_spec(spec: &str) -> Result<(f64, f64, usize)> {
    let parts: Vec<&str> = spec.split(':').collect();
    if parts.len() != 3 {
        bail!("invalid --frequencies '{spec}': expected LO:HI:N");
    }
    let lo = number(parts[0], "--frequencies LO")?;
    let hi = number(parts[1], "--frequencies HI")?;
    let n: usize = parts[2]
        .trim()
        .parse()
        .map_err(|_| anyhow::anyhow!("invalid --frequencies '{spec}': N must be a whole number"))?;
    Ok((lo, hi, n))
}

/// Prints a serialisable value as one JSON document.
pub fn print_json<T: Serialize + ?Sized>(value: &T) -> Result<()> {
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    serde_json::to_writer_pretty(&mut out, value)?;
    writeln!(out)?;
    out.flush()?;
    Ok(())
}

/// Prints CSV rows under a header.
pub fn print_csv(header: &[&str], rows: &[Vec<String>]) -> Result<()> {
    let mut w = csv::Writer::from_writer(std::io::BufWriter::new(std::io::stdout().lock()));
    w.write_record(header)?;
    for r in rows {
        w.write_record(r)?;
    }
    w.flush()?;
    Ok(())
}

/// A table as CSV bytes (`None` cells empty), rows formatted in parallel.
pub fn table_csv(table: &locomech::figures::Table) -> Result<Vec<u8>> {
    use rayon::prelude::*;
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(&table.columns)?;
    let mut out = w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))?;
    // Numbers never need CSV quoting: format the rows directly, in parallel blocks.
    let blocks: Vec<Vec<u8>> = table
        .rows
        .par_chunks(4096)
        .map(|rows| {
            let mut b = Vec::with_capacity(rows.len() * 24 * table.columns.len());
            for r in rows {
                for (k, v) in r.iter().enumerate() {
                    if k > 0 {
                        b.push(b',');
                    }
                    if let Some(x) = v {
                        crate::output::push_num(&mut b, *x);
                    }
                }
                b.push(b'\n');
            }
            b
        })
        .collect();
    out.reserve(blocks.iter().map(Vec::len).sum());
    for b in &blocks {
        out.extend_from_slice(b);
    }
    Ok(out)
}

/// The text of a small input file (`what` names it in errors): a regular file of at most `max`
/// bytes of UTF-8, read in bounded memory whatever the file turns out to be.
pub fn read_text(path: &std::path::Path, what: &str, max: u64) -> Result<String> {
    use std::io::Read;
    let name = path.display();
    let meta = std::fs::metadata(path).with_context(|| format!("cannot read {what} {name}"))?;
    if meta.is_dir() {
        bail!("cannot read {what} {name}: it is a folder");
    }
    if !meta.is_file() {
        bail!("cannot read {what} {name}: not a regular file");
    }
    // at most one byte past the limit (a file may grow while it is read)
    let mut text = String::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(max + 1).read_to_string(&mut text))
        .with_context(|| format!("cannot read {what} {name} (it must be UTF-8 text)"))?;
    if text.len() as u64 > max {
        bail!("{what} {name} is larger than {max} bytes, the most accepted");
    }
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4000))]
        /// Random strings never panic the parsers of --param, number lists and --frequencies;
        /// whatever they accept is finite.
        #[test]
        fn parsers_never_panic(s in "\\PC{0,40}") {
            if let Ok(p) = params(std::slice::from_ref(&s), &["R", "R1", "m", "theta"]) {
                prop_assert!(p.values().all(|v| v.is_finite()));
            }
            if let Ok(v) = list(&s) {
                prop_assert!(v.iter().all(|x| x.is_finite()));
            }
            if let Ok((lo, hi, _)) = frequency_spec(&s) {
                prop_assert!(lo.is_finite() && hi.is_finite());
            }
            let _ = number(&s, "--x");
        }

        /// Structured near-misses of NAME=VALUE lists.
        #[test]
        fn param_lists_are_validated(parts in proptest::collection::vec("(R|m|theta|Q)?=?[-0-9.eainf]{0,6}", 0..5)) {
            let s = parts.join(",");
            let known = ["R", "m", "theta"];
            match params(std::slice::from_ref(&s), &known) {
                Ok(p) => prop_assert!(p.values().all(|v| v.is_finite())),
                Err(e) => {
                    // the message names the first offending item: malformed, unknown, not a
                    // finite number, or given twice
                    let msg = e.to_string();
                    let mut seen = Vec::new();
                    let culprit = s.split(',').map(str::trim).find(|p| {
                        let ok = p.split_once('=').is_some_and(|(n, v)| {
                            known.contains(&n.trim())
                                && v.trim().parse::<f64>().is_ok_and(f64::is_finite)
                                && !seen.contains(&n.trim().to_string())
                        });
                        if let Some((n, _)) = p.split_once('=') {
                            seen.push(n.trim().to_string());
                        }
                        !ok
                    });
                    let culprit = culprit.expect("an error has a culprit");
                    let name = culprit.split_once('=').map_or(culprit, |(n, _)| n.trim());
                    prop_assert!(
                        msg.contains(culprit) || msg.contains(&format!("'{name}'")) || msg.contains(&format!("--param {name} ")),
                        "{msg} does not name {culprit:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn parses_negative_lists_and_rejects_garbage() {
        assert_eq!(
            exactly::<2>(&list("-0.9,-0.1").unwrap(), "--shape").unwrap(),
            [-0.9, -0.1]
        );
        assert!(
            exactly::<2>(&list("1").unwrap(), "--shape")
                .unwrap_err()
                .to_string()
                .contains("expected 2")
        );
        assert_eq!(list("1,nan").unwrap_err(), "'nan' must be a finite number");
        assert_eq!(list("1,inf").unwrap_err(), "'inf' must be a finite number");
        assert_eq!(list("1;2").unwrap_err(), "'1;2' not a number");
    }

    #[test]
    fn parses_params() {
        let p = params(&["R1=1,R2=2".into(), "R3=0.5".into()], &["R", "R1", "R2", "R3"]).unwrap();
        assert_eq!(p["R2"], 2.0);
        assert!(
            params(&["Q=1".into()], &["R"])
                .unwrap_err()
                .to_string()
                .contains("unknown parameter 'Q'")
        );
        assert!(params(&["R".into()], &["R"]).is_err());
        assert!(params(&["R=1,R=2".into()], &["R"]).is_err());
        assert!(params(&["R=NaN".into()], &["R"]).is_err());
    }
}
