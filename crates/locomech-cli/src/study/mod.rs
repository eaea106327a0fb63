//! `locomech study …`: parameter studies described by a TOML file (docs/studies.md), run
//! locally with rayon and a journal, in deterministic shards, or as a Slurm job array, and
//! merged into one results file that does not depend on how the study was split.
//!
//! The engine: [`file`](mod@file) reads and checks the study file, [`axes`] turns it into points,
//! [`eval`] computes a point with the library, [`results`] formats rows and writes the result
//! files (CSV, the manifest, Parquet with the `parquet` feature), [`run`](mod@run) runs, merges and
//! inspects results folders (durably, through [`crate::journal`]), and [`slurm`] writes and
//! submits the batch scripts.

pub mod axes;
pub mod eval;
pub mod file;
#[cfg(feature = "parquet")]
pub mod parquet;
pub mod results;
pub mod run;
pub mod slurm;

use crate::common::{Format, Ui, print_json};
use anyhow::Result;
use clap::{Args, Subcommand};
use file::Study;
use run::Shard;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `locomech study`.
#[derive(Args)]
pub struct StudyArgs {
    #[command(subcommand)]
    command: StudyCommand,
}

#[derive(Subcommand)]
enum StudyCommand {
    /// The number of points of a study and its estimated cost (times a few points).
    Plan {
        /// The study file (TOML, see docs/studies.md).
        file: PathBuf,
        /// How many points to time (spread over the study).
        #[arg(long = "time-points", value_name = "N", default_value = "3", value_parser = crate::common::count)]
        time_points: usize,
        /// Also estimate the wall time of this many shards run at once.
        #[arg(long, value_name = "N", value_parser = crate::common::count)]
        shards: Option<usize>,
        /// CPUs per shard for that estimate.
        #[arg(long, value_name = "C", default_value = "1", value_parser = crate::common::count)]
        cpus: usize,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
    /// Runs a study, or one shard of it, into a results folder (durably point by point).
    Run {
        /// The study file.
        file: PathBuf,
        /// The results folder.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Run only shard K of N (K = 1 … N): the points whose index i has i mod N = K − 1.
        #[arg(long, value_name = "K/N", value_parser = Shard::parse)]
        shard: Option<Shard>,
        /// Continue an interrupted run: compute only the points its journal does not hold.
        #[arg(long)]
        resume: bool,
    },
    /// Merges the shards of a results folder into results.csv (checked complete and consistent).
    Merge {
        /// The results folder.
        dir: PathBuf,
    },
    /// Writes Slurm scripts for a study (a job array of shards, then a merge job); --submit submits them.
    Slurm {
        /// The study file.
        file: PathBuf,
        /// Number of shards (array tasks).
        #[arg(long, value_name = "N", value_parser = crate::common::count)]
        shards: usize,
        /// The results folder (default: the study file's name without .toml, in the current folder).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Slurm partition.
        #[arg(long, value_name = "P")]
        partition: Option<String>,
        /// Time limit of each job (Slurm's format, e.g. 02:00:00).
        #[arg(long, value_name = "T")]
        time: Option<String>,
        /// CPUs per shard (its worker threads).
        #[arg(long, value_name = "C", default_value = "1", value_parser = crate::common::count)]
        cpus: usize,
        /// A further #SBATCH option for both jobs, e.g. --sbatch-arg=--mem=4G (repeatable).
        #[arg(long = "sbatch-arg", value_name = "OPTION", allow_hyphen_values = true)]
        sbatch_arg: Vec<String>,
        /// Only the shards that are not finished (failed, cut short or never run): resubmits them alone.
        #[arg(long)]
        missing: bool,
        /// Submit the scripts with sbatch.
        #[arg(long)]
        submit: bool,
    },
    /// Shows what a results folder holds: finished, partial and missing shards, the merge.
    Status {
        /// The results folder.
        dir: PathBuf,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
}

/// Runs `locomech study …`.
pub fn run(args: StudyArgs, ui: &Ui) -> Result<ExitCode> {
    match args.command {
        StudyCommand::Plan {
            file,
            time_points,
            shards,
            cpus,
            format,
        } => plan(&Study::load(&file)?, time_points, shards, cpus, format, ui),
        StudyCommand::Run {
            file,
            out,
            shard,
            resume,
        } => {
            let study = run::study_for(&file, &out)?;
            let s = run::run(&study, &out, shard, resume, ui)?;
            if s.computed > 0 {
                ui.info(format!(
                    "{} point{} in {:.2} s ({:.1} points/s){}",
                    s.computed,
                    if s.computed == 1 { "" } else { "s" },
                    s.seconds,
                    s.computed as f64 / s.seconds.max(1e-9),
                    match shard {
                        Some(sh) => format!(", shard {}/{}", sh.k, sh.n),
                        None => String::new(),
                    }
                ));
            }
            if let Some((i, msg)) = &s.first_error {
                ui.info(format!(
                    "note: {} of {} points {} an error in their error column (first: point {i}: {msg})",
                    s.errors,
                    s.points,
                    if s.errors == 1 { "has" } else { "have" }
                ));
            }
            let written = match shard {
                Some(sh) => run::shards_dir(&out).join(sh.file_name()),
                None => out.join(results::RESULTS_CSV),
            };
            ui.info(format!("wrote {}", written.display()));
            Ok(ExitCode::SUCCESS)
        }
        StudyCommand::Merge { dir } => {
            let (study, errors) = run::merge(&dir, ui)?;
            if errors > 0 {
                ui.info(format!(
                    "note: {errors} of {} points {} an error in their error column",
                    study.points,
                    if errors == 1 { "has" } else { "have" }
                ));
            }
            ui.info(format!("wrote {}", dir.join(results::RESULTS_CSV).display()));
            Ok(ExitCode::SUCCESS)
        }
        StudyCommand::Slurm {
            file,
            shards,
            out,
            partition,
            time,
            cpus,
            sbatch_arg,
            missing,
            submit,
        } => {
            let study = Study::load(&file)?;
            let out = out.unwrap_or_else(|| default_folder(&file));
            let opts = slurm::Options {
                shards,
                partition,
                time,
                cpus,
                extra: sbatch_arg,
                missing,
                submit,
            };
            slurm::slurm(&study, &out, &opts, ui)?;
            Ok(ExitCode::SUCCESS)
        }
        StudyCommand::Status { dir, format } => status(&dir, format),
    }
}

/// `beanie-band.toml` → `./beanie-band`.
fn default_folder(file: &Path) -> PathBuf {
    PathBuf::from(file.file_stem().map_or_else(|| "study".into(), |s| s.to_os_string()))
}

/// Times `n` points spread over the study (one thread) and extrapolates.
fn plan(study: &Study, n: usize, shards: Option<usize>, cpus: usize, format: Format, ui: &Ui) -> Result<ExitCode> {
    let p = study.points;
    run::check_points(study, Shard::ALL, ui)?;
    let n = n.clamp(1, p);
    let picks: Vec<usize> = (0..n).map(|k| if n == 1 { 0 } else { k * (p - 1) / (n - 1) }).collect();
    let bar = ui.progress(n, "points timed");
    let mut times = Vec::with_capacity(n);
    let mut errors = 0;
    for &i in &picks {
        let started = std::time::Instant::now();
        let (_, failed) = results::compute_row(study, i)?;
        times.push(started.elapsed().as_secs_f64());
        errors += usize::from(failed);
        bar.inc(1);
    }
    bar.finish_and_clear();
    let mean = times.iter().sum::<f64>() / times.len() as f64;
    let max = times.iter().copied().fold(0.0, f64::max);
    let threads = rayon::current_num_threads();
    let core_seconds = mean * p as f64;
    let local = core_seconds / threads as f64;
    let per_shard = shards.map(|s| {
        let pts = p.div_ceil(s.max(1));
        mean * pts as f64 / cpus.max(1) as f64
    });
    match format {
        Format::Json => print_json(&json!({
            "study": study.path.display().to_string(),
            "study_hash": study.hash,
            "command": study.evaluator.command(),
            "points": p,
            "design": study.design.describe(&study.axes),
            "axes": study.axes.iter().map(|a| json!({"name": a.name, "values": a.values.describe()})).collect::<Vec<_>>(),
            "timed_points": picks,
            "seconds_per_point": {"mean": mean, "max": max},
            "timed_errors": errors,
            "core_seconds": core_seconds,
            "threads": threads,
            "local_seconds": local,
            "shards": shards,
            "cpus_per_shard": cpus,
            "seconds_per_shard": per_shard,
            "parquet": study.parquet,
        }))?,
        Format::Csv => crate::common::print_csv(
            &[
                "points",
                "seconds_per_point",
                "core_seconds",
                "threads",
                "local_seconds",
            ],
            &[vec![
                p.to_string(),
                crate::output::num(mean),
                crate::output::num(core_seconds),
                threads.to_string(),
                crate::output::num(local),
            ]],
        )?,
        Format::Table => {
            outln!(
                "{} ({}, hash {}): {p} points",
                study.path.display(),
                study.evaluator.command(),
                study.hash
            );
            if let Some(d) = &study.description {
                outln!("  {}", d.split_whitespace().collect::<Vec<_>>().join(" "));
            }
            outln!("  {}", study.design.describe(&study.axes));
            for a in &study.axes {
                outln!("  {:<14} {}", a.name, a.values.describe());
            }
            outln!(
                "timed {n} point{} on one thread: {} per point (slowest {}){}",
                if n == 1 { "" } else { "s" },
                duration(mean),
                duration(max),
                if errors > 0 {
                    format!(", {errors} with an error")
                } else {
                    String::new()
                }
            );
            outln!(
                "estimate: {} of CPU time; {} here on {threads} thread{}",
                duration(core_seconds),
                duration(local),
                if threads == 1 { "" } else { "s" }
            );
            if let (Some(s), Some(t)) = (shards, per_shard) {
                outln!(
                    "  {s} shards of {cpus} CPU{}: {} each",
                    if cpus == 1 { "" } else { "s" },
                    duration(t)
                );
            }
            if study.parquet && !results::parquet_built_in() {
                outln!("{}", results::PARQUET_MISSING);
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `4.1 ms`, `12 s`, `3.2 h`.
fn duration(s: f64) -> String {
    if s < 1e-3 {
        format!("{:.0} µs", s * 1e6)
    } else if s < 1.0 {
        format!("{:.1} ms", s * 1e3)
    } else if s < 120.0 {
        format!("{s:.1} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

/// Prints what a results folder holds.
fn status(dir: &Path, format: Format) -> Result<ExitCode> {
    let study = run::folder_study(dir)?;
    let results_csv = dir.join(results::RESULTS_CSV);
    let merged = results_csv.exists() && !crate::journal::journal_path(&results_csv).exists();
    let unsharded_partial = crate::journal::journal_path(&results_csv).exists();
    let counts = run::shard_counts(dir)?;
    let jobs = slurm::recorded_jobs(dir);
    let mut shard_sets = Vec::new();
    for &n in &counts {
        let states = run::shard_states(&study, dir, n);
        shard_sets.push((n, states));
    }
    match format {
        Format::Json => {
            let sets: Vec<_> = shard_sets
                .iter()
                .map(|(n, states)| {
                    json!({
                        "shards": n,
                        "complete": states.iter().filter(|s| s.complete).count(),
                        "states": states.iter().map(|s| json!({
                            "shard": s.shard.k,
                            "points": s.shard.len(study.points),
                            "complete": s.complete,
                            "journalled": s.journalled,
                            "problem": s.problem,
                        })).collect::<Vec<_>>(),
                    })
                })
                .collect();
            print_json(&json!({
                "study_hash": study.hash,
                "command": study.evaluator.command(),
                "points": study.points,
                "results": merged,
                "partial": unsharded_partial,
                "shard_sets": sets,
                "jobs": jobs.iter().map(|(k, id, d)| json!({"kind": k, "id": id, "detail": d})).collect::<Vec<_>>(),
            }))?;
        }
        Format::Csv => {
            let mut rows = Vec::new();
            for (n, states) in &shard_sets {
                for s in states {
                    rows.push(vec![
                        format!("{}/{n}", s.shard.k),
                        s.shard.len(study.points).to_string(),
                        state_word(s).to_string(),
                        s.journalled.map(|j| j.to_string()).unwrap_or_default(),
                    ]);
                }
            }
            crate::common::print_csv(&["shard", "points", "state", "journalled"], &rows)?;
        }
        Format::Table => {
            outln!(
                "{} ({}, hash {}): {} points",
                dir.display(),
                study.evaluator.command(),
                study.hash,
                study.points
            );
            if merged {
                outln!("results.csv: complete");
            } else if unsharded_partial {
                outln!(
                    "results.csv: a run of the whole study is in progress or was cut short ({} points journalled; continue with --resume)",
                    run::count_journal(&crate::journal::journal_path(&results_csv))
                );
            } else {
                outln!("results.csv: not yet written");
            }
            for (n, states) in &shard_sets {
                let done = states.iter().filter(|s| s.complete).count();
                outln!("shards: {done} of {n} finished");
                for s in states {
                    let pts = s.shard.len(study.points);
                    let detail = match (&s.problem, s.journalled) {
                        (Some(p), _) => p.clone(),
                        (None, Some(j)) => {
                            format!("{j} of {pts} points (running, or cut short: continues with --resume)")
                        }
                        (None, None) if s.complete => format!("{pts} points"),
                        (None, None) => String::new(),
                    };
                    outln!("  {:>7}  {:<12} {detail}", format!("{}/{n}", s.shard.k), state_word(s));
                }
                if done < *n {
                    outln!(
                        "resubmit the unfinished shards alone: locomech study slurm {} --shards {n} --out {} --missing --submit",
                        dir.join(results::STUDY_COPY).display(),
                        dir.display()
                    );
                } else if !merged {
                    outln!("every shard is finished: locomech study merge {}", dir.display());
                }
            }
            for (kind, id, detail) in &jobs {
                outln!("slurm {kind} job {id} {detail}");
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn state_word(s: &run::ShardState) -> &'static str {
    if s.complete {
        "finished"
    } else if s.problem.is_some() {
        "bad"
    } else if s.journalled.is_some() {
        "partial"
    } else {
        "not started"
    }
}
