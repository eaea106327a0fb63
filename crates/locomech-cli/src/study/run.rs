//! Running a study: all points or one shard, in parallel, journalled point by point; merging
//! shards; the status of a results folder.
//!
//! A results folder holds `study.toml` (the study file's bytes: every run into the folder must
//! bring the same file), `results.csv` (+ `results.parquet`, `study.json`) and, for sharded
//! runs, `shards/K-of-N.csv`. Shard `K/N` (K = 1 … N) holds the points whose index `i` has
//! `i mod N = K − 1`: neighbouring points, which tend to cost alike, go to different shards.
//! Every file appears atomically; a journal (`….partial`) holds the finished points of a run
//! in progress or interrupted, and `--resume` continues it.

use super::file::Study;
use super::results::{self, RESULTS_CSV, ROBOT_COPY, STUDY_COPY};
use crate::common::Ui;
use crate::journal::{Journal, journal_path};
use anyhow::{Context, Result, anyhow, bail};
use rayon::prelude::*;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// One shard of a study: `k` of `n` (1-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which (1 … n).
    pub k: usize,
    /// Of how many.
    pub n: usize,
}

impl Shard {
    /// The whole study.
    pub const ALL: Shard = Shard { k: 1, n: 1 };

    /// Parses `K/N` (a clap value parser).
    pub fn parse(s: &str) -> std::result::Result<Self, String> {
        let Some((k, n)) = s.trim().split_once('/') else {
            return Err("expected K/N (shard K of N, K = 1 … N)".into());
        };
        let n: usize = n.trim().parse().map_err(|_| "N must be a whole number".to_string())?;
        let k: usize = k.trim().parse().map_err(|_| "K must be a whole number".to_string())?;
        if n == 0 {
            return Err("N must be at least 1".into());
        }
        if !(1..=n).contains(&k) {
            return Err(format!(
                "the shard index K = {k} is out of range: it must lie in 1..={n}"
            ));
        }
        Ok(Self { k, n })
    }

    /// How many of `points` points it holds.
    pub fn len(&self, points: usize) -> usize {
        let first = self.k - 1;
        if first >= points {
            0
        } else {
            (points - first).div_ceil(self.n)
        }
    }

    /// The study index of its `j`-th point.
    pub fn index(&self, j: usize) -> usize {
        self.k - 1 + j * self.n
    }

    /// Checks that every shard of `n` has a point.
    ///
    /// # Errors
    /// More shards than points.
    pub fn check_count(n: usize, points: usize) -> Result<()> {
        if n > points {
            bail!("{n} shards are more than the study's {points} points; use at most {points}");
        }
        Ok(())
    }

    /// The file name of a finished shard: `K-of-N.csv`.
    pub fn file_name(&self) -> String {
        format!("{}-of-{}.csv", self.k, self.n)
    }
}

/// The shards folder of a results folder.
pub fn shards_dir(dir: &Path) -> PathBuf {
    dir.join("shards")
}

/// The first line of a shard file, naming the study, the shard, its points and the version.
fn shard_identity(study: &Study, shard: Shard) -> String {
    format!(
        "# locomech study {} shard {}/{} points {} version {}",
        study.hash,
        shard.k,
        shard.n,
        shard.len(study.points),
        results::VERSION
    )
}

/// What a shard file's first line says.
struct Identity {
    hash: String,
    shard: Shard,
    points: usize,
    version: String,
}

fn parse_identity(line: &str) -> Option<Identity> {
    let rest = line.strip_prefix("# locomech study ")?;
    let words: Vec<&str> = rest.split(' ').collect();
    let [hash, "shard", shard, "points", points, "version", version] = words.as_slice() else {
        return None;
    };
    Some(Identity {
        hash: hash.to_string(),
        shard: Shard::parse(shard).ok()?,
        points: points.parse().ok()?,
        version: version.to_string(),
    })
}

/// Creates the results folder and records the study in it (`study.toml`), or checks that the
/// study recorded there is this one.
///
/// # Errors
/// A folder that holds another study, or that cannot be written.
pub fn adopt_folder(study: &Study, dir: &Path) -> Result<()> {
    if check_folder(study, dir)? {
        return Ok(());
    }
    crate::output::create_dir(dir)?;
    // the robot first: a folder whose study copy exists has its robot copy too
    if let Some(r) = &study.robot {
        crate::output::write_atomic(&dir.join(ROBOT_COPY), &r.bytes)?;
    }
    crate::output::write_atomic(&dir.join(STUDY_COPY), &study.bytes)
}

/// Checks that `dir` can hold the results of `study`: a folder (or nothing yet) whose recorded
/// study, if any, is this one. Returns whether it records it already.
///
/// # Errors
/// Something else than a folder, or a folder of another study.
pub fn check_folder(study: &Study, dir: &Path) -> Result<bool> {
    if dir.exists() && !dir.is_dir() {
        bail!("--out {}: exists and is not a folder", dir.display());
    }
    let copy = dir.join(STUDY_COPY);
    match std::fs::read(&copy) {
        Ok(bytes) if bytes == study.bytes => {
            let Some(r) = &study.robot else { return Ok(true) };
            let robot = dir.join(ROBOT_COPY);
            match std::fs::read(&robot) {
                Ok(b) if b == r.bytes => Ok(true),
                Ok(_) => bail!(
                    "{} holds results of the same study file with another robot file ({} differs from {}): use another --out folder",
                    dir.display(),
                    robot.display(),
                    r.name
                ),
                Err(e) => Err(e).with_context(|| format!("cannot read {}", robot.display())),
            }
        }
        Ok(bytes) => bail!(
            "{} holds results of another study (hash {}; {} has hash {}): use another --out folder",
            dir.display(),
            super::file::hash(&bytes),
            study.path.display(),
            study.hash
        ),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(false),
        Err(e) => Err(e).with_context(|| format!("cannot read {}", copy.display())),
    }
}

/// The study recorded in a results folder.
///
/// # Errors
/// A folder without one, or an unreadable or invalid one.
pub fn folder_study(dir: &Path) -> Result<Study> {
    let copy = dir.join(STUDY_COPY);
    if !dir.is_dir() {
        bail!("{} is not a results folder (no such folder)", dir.display());
    }
    if !copy.exists() {
        bail!(
            "{} is not a results folder: it has no {STUDY_COPY} (written by locomech study run or study slurm)",
            dir.display()
        );
    }
    let robot = dir.join(ROBOT_COPY);
    Study::load_with(&copy, robot.exists().then_some(robot.as_path()))
}

/// The study of `file` for a run into `out`: the folder's own copy (`out/study.toml`, as the
/// Slurm scripts run it) reads the folder's robot copy; any other file its own robot file.
///
/// # Errors
/// As [`Study::load`].
pub fn study_for(file: &Path, out: &Path) -> Result<Study> {
    let own = out.join(STUDY_COPY);
    let same = match (std::fs::canonicalize(file), std::fs::canonicalize(&own)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if same { folder_study(out) } else { Study::load(file) }
}

/// Checks the parameters of every point of `shard` in parallel (a spinner says so on large
/// studies).
///
/// # Errors
/// The first point (by index) with an invalid parameter.
pub fn check_points(study: &Study, shard: Shard, ui: &Ui) -> Result<()> {
    let count = shard.len(study.points);
    let spinner = (count >= 100_000).then(|| ui.spinner(&format!("checking the parameters of {count} points")));
    let result = (0..count)
        .into_par_iter()
        .map(|j| study.check_point(shard.index(j)))
        .find_first(Result::is_err)
        .unwrap_or(Ok(()));
    if let Some(s) = spinner {
        s.finish_and_clear();
    }
    result
}

/// What a finished run did.
pub struct Summary {
    /// Points computed by this run.
    pub computed: usize,
    /// Points in the shard (or study).
    pub points: usize,
    /// Points whose row holds an error.
    pub errors: usize,
    /// The first of those: index and message.
    pub first_error: Option<(usize, String)>,
    /// Seconds spent computing.
    pub seconds: f64,
}

/// Runs a study (or one shard of it) into `dir`: every point, in parallel, each journalled as
/// it finishes; with `resume`, only the points an interrupted run did not finish. The whole
/// study writes `results.csv`, a shard `shards/K-of-N.csv`.
///
/// # Errors
/// A folder of another study, a point with invalid parameters (checked before any work), a
/// journal of an interrupted run without `resume`, or a write failure.
pub fn run(study: &Study, dir: &Path, shard: Option<Shard>, resume: bool, ui: &Ui) -> Result<Summary> {
    let sharded = shard.is_some();
    let shard = shard.unwrap_or(Shard::ALL);
    Shard::check_count(shard.n, study.points)?;
    check_folder(study, dir)?;
    let out = if sharded {
        if let Some(other) = shard_counts(dir)?.into_iter().find(|c| *c != shard.n) {
            bail!(
                "{} already holds shards of {other}: their points would overlap with shards of {}; use --shard K/{other}, or another --out folder",
                shards_dir(dir).display(),
                shard.n
            );
        }
        shards_dir(dir).join(shard.file_name())
    } else {
        dir.join(RESULTS_CSV)
    };
    let count = shard.len(study.points);
    if out.exists() && !journal_path(&out).exists() {
        ui.info(format!(
            "{} is complete (from an earlier run); delete it to recompute",
            out.display()
        ));
        if !sharded {
            results::finalize(study, dir, ui)?;
        }
        return Ok(Summary {
            computed: 0,
            points: count,
            errors: 0,
            first_error: None,
            seconds: 0.0,
        });
    }
    // every point's parameters, before any work (or any file)
    check_points(study, shard, ui)?;
    adopt_folder(study, dir)?;
    if sharded {
        crate::output::create_dir(&shards_dir(dir))?;
    }
    let identity = shard_identity(study, shard);
    let header = format!("{identity} rows v1");
    let errors = AtomicUsize::new(0);
    let first_error: Mutex<Option<(usize, String)>> = Mutex::new(None);
    let note_error = |i: usize, line: &str| {
        errors.fetch_add(1, Ordering::Relaxed);
        if let Ok(mut f) = first_error.lock()
            && f.as_ref().is_none_or(|(j, _)| i < *j)
        {
            *f = Some((i, results::error_of(line)));
        }
    };
    let mut valid = |j: usize, line: &str| {
        let ok = j < count && results::row_matches(study, shard.index(j), line);
        if ok && results::row_failed(line) {
            note_error(shard.index(j), line);
        }
        ok
    };
    let (journal, done) = Journal::open(&out, &header, resume, &mut valid)?;
    let missing: Vec<usize> = (0..count).filter(|j| !done.contains(j)).collect();
    if resume {
        ui.info(format!(
            "resuming: {} of {count} points already done",
            count - missing.len()
        ));
    }
    let bar = ui.progress(missing.len(), "points");
    let started = std::time::Instant::now();
    missing.par_iter().try_for_each(|&j| -> Result<()> {
        let i = shard.index(j);
        let (line, failed) = results::compute_row(study, i)?;
        if failed {
            note_error(i, &line);
        }
        journal.record(j, &line)?;
        bar.inc(1);
        Ok(())
    })?;
    bar.finish_and_clear();
    let seconds = started.elapsed().as_secs_f64();
    let head = results::header(study)?;
    journal.finish(&out, count, &mut |w, j, payload| {
        if j == 0 {
            if sharded {
                writeln!(w, "{identity}")?;
            }
            writeln!(w, "{head}")?;
        }
        writeln!(w, "{payload}")?;
        Ok(())
    })?;
    if !sharded {
        results::finalize(study, dir, ui)?;
    }
    Ok(Summary {
        computed: missing.len(),
        points: count,
        errors: errors.into_inner(),
        first_error: first_error.into_inner().ok().flatten(),
        seconds,
    })
}

/// What a results folder holds for the shards of one count `n`.
pub struct ShardState {
    /// Which shard.
    pub shard: Shard,
    /// Finished (its file exists and belongs to the study).
    pub complete: bool,
    /// Points in its journal (a run in progress or interrupted), if it has one.
    pub journalled: Option<usize>,
    /// A problem with its file (another study, damaged).
    pub problem: Option<String>,
}

/// The shard counts found in a folder's `shards/` (finished files and journals).
pub fn shard_counts(dir: &Path) -> Result<Vec<usize>> {
    let d = shards_dir(dir);
    let mut counts = Vec::new();
    let Ok(entries) = std::fs::read_dir(&d) else {
        return Ok(counts);
    };
    for e in entries {
        let name = e?.file_name();
        let name = name.to_string_lossy();
        let stem = name
            .strip_suffix(".csv.partial")
            .or_else(|| name.strip_suffix(".csv"))
            .unwrap_or("");
        if let Some((k, n)) = stem.split_once("-of-")
            && let (Ok(_), Ok(n)) = (k.parse::<usize>(), n.parse::<usize>())
            && n > 0
            && !counts.contains(&n)
        {
            counts.push(n);
        }
    }
    counts.sort_unstable();
    Ok(counts)
}

/// The state of every shard of `n` in `dir`.
pub fn shard_states(study: &Study, dir: &Path, n: usize) -> Vec<ShardState> {
    (1..=n)
        .map(|k| {
            let shard = Shard { k, n };
            let file = shards_dir(dir).join(shard.file_name());
            let journal = journal_path(&file);
            let journalled = journal.exists().then(|| count_journal(&journal));
            let mut problem = None;
            let complete = file.exists() && !journal.exists() && {
                match check_shard_file(study, shard, &file) {
                    Ok(()) => true,
                    Err(e) => {
                        problem = Some(e.to_string());
                        false
                    }
                }
            };
            ShardState {
                shard,
                complete,
                journalled,
                problem,
            }
        })
        .collect()
}

/// The number of entries in a journal.
pub fn count_journal(path: &Path) -> usize {
    std::fs::File::open(path).map_or(0, |f| {
        BufReader::new(f)
            .split(b'\n')
            .skip(1)
            .filter(|l| l.as_ref().is_ok_and(|l| l.contains(&b'\t')))
            .count()
    })
}

/// Checks a finished shard file's first two lines: this study, this shard, this version.
fn check_shard_file(study: &Study, shard: Shard, file: &Path) -> Result<()> {
    let f = std::fs::File::open(file).with_context(|| format!("cannot read {}", file.display()))?;
    let mut r = BufReader::new(f);
    let mut first = String::new();
    r.read_line(&mut first)?;
    let what = format!("shard {}/{} ({})", shard.k, shard.n, file.display());
    let id = parse_identity(first.trim_end_matches('\n'))
        .ok_or_else(|| anyhow!("{what} is not a shard file of locomech study"))?;
    if id.hash != study.hash {
        bail!(
            "{what} comes from a different study file (hash {}; this study's is {})",
            id.hash,
            study.hash
        );
    }
    if id.version != results::VERSION {
        bail!(
            "{what} was computed by locomech {}, not {}: rerun it with this version",
            id.version,
            results::VERSION
        );
    }
    if id.shard != shard || id.points != shard.len(study.points) {
        bail!(
            "{what} says it is shard {}/{} of {} points",
            id.shard.k,
            id.shard.n,
            id.points
        );
    }
    let mut head = String::new();
    r.read_line(&mut head)?;
    if head.trim_end_matches('\n') != results::header(study)? {
        bail!("{what} has other columns than this study");
    }
    Ok(())
}

/// Merges the shards in `dir` into `results.csv` (byte for byte what a run of the whole study
/// writes), after checking that every shard is finished, comes from the folder's study file
/// and holds exactly its points.
///
/// # Errors
/// Missing, unfinished, foreign or damaged shards, shards of different counts, a point missing
/// or present twice: one line saying which.
pub fn merge(dir: &Path, ui: &Ui) -> Result<(Study, usize)> {
    let study = folder_study(dir)?;
    let counts = shard_counts(dir)?;
    let n = match counts.as_slice() {
        [] => bail!(
            "{} has no shards: run them with locomech study run FILE --shard K/N --out {}",
            shards_dir(dir).display(),
            dir.display()
        ),
        [n] => *n,
        many => bail!(
            "{} holds shards of different counts ({}): their points overlap; keep one set",
            shards_dir(dir).display(),
            many.iter().map(|n| format!("K/{n}")).collect::<Vec<_>>().join(" and ")
        ),
    };
    Shard::check_count(n, study.points)?;
    let states = shard_states(&study, dir, n);
    if let Some(p) = states.iter().find_map(|s| s.problem.clone()) {
        bail!("{p}");
    }
    let unfinished: Vec<String> = states
        .iter()
        .filter(|s| !s.complete)
        .map(|s| s.shard.k.to_string())
        .collect();
    if !unfinished.is_empty() {
        bail!(
            "shard{} {} of {n} {} not finished (see locomech study status {}; rerun with locomech study run {} --shard K/{n} --out {} --resume, or resubmit with study slurm … --missing)",
            if unfinished.len() == 1 { "" } else { "s" },
            unfinished.join(", "),
            if unfinished.len() == 1 { "is" } else { "are" },
            dir.display(),
            dir.join(STUDY_COPY).display(),
            dir.display()
        );
    }
    // stream: point i is the next row of shard i mod n
    let mut readers: Vec<(Shard, PathBuf, std::io::Lines<BufReader<std::fs::File>>)> = states
        .iter()
        .map(|s| {
            let file = shards_dir(dir).join(s.shard.file_name());
            let f = std::fs::File::open(&file).with_context(|| format!("cannot read {}", file.display()))?;
            let mut lines = BufReader::new(f).lines();
            lines.next();
            lines.next();
            Ok((s.shard, file, lines))
        })
        .collect::<Result<_>>()?;
    let mut errors = 0usize;
    results::write_results(&study, dir, &mut |w| {
        for i in 0..study.points {
            let (shard, file, lines) = &mut readers[i % n];
            let what = || format!("shard {}/{} ({})", shard.k, shard.n, file.display());
            let line = lines
                .next()
                .transpose()
                .with_context(|| format!("cannot read {}", file.display()))?
                .ok_or_else(|| anyhow!("{} ends early: point {i} is missing", what()))?;
            if !results::row_matches(&study, i, &line) {
                let found = line.split(',').next().unwrap_or("");
                bail!(
                    "{}: expected point {i}, found {} (a point missing, present twice or damaged)",
                    what(),
                    crate::output::excerpt(found)
                );
            }
            if results::row_failed(&line) {
                errors += 1;
            }
            writeln!(w, "{line}")?;
        }
        for (shard, file, lines) in &mut readers {
            if let Some(extra) = lines.next() {
                let extra = extra.unwrap_or_default();
                bail!(
                    "shard {}/{} ({}) has rows beyond its points (point {} present twice?)",
                    shard.k,
                    shard.n,
                    file.display(),
                    crate::output::excerpt(extra.split(',').next().unwrap_or(""))
                );
            }
        }
        Ok(())
    })?;
    results::finalize(&study, dir, ui)?;
    Ok((study, errors))
}
