//! Studies on a Slurm cluster: a job array whose task `K` runs shard `K/N`
//! (`locomech study run … --shard $SLURM_ARRAY_TASK_ID/N --resume`), and a merge job that runs
//! after every task succeeded (`--dependency=afterok`). The scripts go to `DIR/slurm/`; with
//! `--submit` they are submitted with `sbatch` and the job ids recorded in `DIR/slurm/jobs`.
//! Failed or unfinished shards are resubmitted alone with `--missing` (they resume from their
//! journals).

use super::file::Study;
use super::results::STUDY_COPY;
use super::run::{self, Shard};
use crate::common::Ui;
use anyhow::{Context, Result, anyhow, bail};
use std::path::{Path, PathBuf};
use std::process::Command;

/// What `study slurm` is asked for.
pub struct Options {
    /// Number of shards (array tasks).
    pub shards: usize,
    /// `--partition`.
    pub partition: Option<String>,
    /// `--time` limit of each job.
    pub time: Option<String>,
    /// CPUs per array task (its worker threads).
    pub cpus: usize,
    /// Further `#SBATCH` options, each as written (`--mem=4G`).
    pub extra: Vec<String>,
    /// Only the shards that are not finished.
    pub missing: bool,
    /// Submit with `sbatch`.
    pub submit: bool,
}

/// A value safe to write into a `#SBATCH` line (no white space, quotes or shell syntax).
fn check_word(what: &str, v: &str, allowed: &dyn Fn(char) -> bool) -> Result<()> {
    if v.is_empty() || !v.chars().all(allowed) {
        bail!(
            "invalid {what} '{}': use letters, digits and {}",
            crate::output::excerpt(v),
            match what {
                "--time" => "':' or '-' (e.g. 02:00:00 or 1-00:00:00)",
                _ => "'_', '-', '.', ','",
            }
        );
    }
    Ok(())
}

fn check_options(o: &Options) -> Result<()> {
    if let Some(p) = &o.partition {
        check_word("--partition", p, &|c| c.is_ascii_alphanumeric() || "_-.,".contains(c))?;
    }
    if let Some(t) = &o.time {
        check_word("--time", t, &|c| c.is_ascii_digit() || ":-".contains(c))?;
    }
    if o.cpus == 0 {
        bail!("invalid --cpus 0: each shard needs at least one CPU");
    }
    for e in &o.extra {
        if !e.starts_with('-') || e.chars().any(|c| c.is_control() || c.is_whitespace()) {
            bail!(
                "invalid --sbatch-arg '{}': one sbatch option such as --mem=4G (no spaces)",
                crate::output::excerpt(e)
            );
        }
    }
    Ok(())
}

/// `'text'` for a POSIX shell.
fn quote(p: &Path) -> String {
    format!("'{}'", p.display().to_string().replace('\'', r"'\''"))
}

/// Array indices as Slurm writes them: `1-4,7,9-10`.
fn array_spec(ks: &[usize]) -> String {
    let mut parts = Vec::new();
    let mut i = 0;
    while i < ks.len() {
        let mut j = i;
        while j + 1 < ks.len() && ks[j + 1] == ks[j] + 1 {
            j += 1;
        }
        parts.push(if j == i {
            ks[i].to_string()
        } else {
            format!("{}-{}", ks[i], ks[j])
        });
        i = j + 1;
    }
    parts.join(",")
}

/// A job name from the study file's name.
fn job_name(study: &Study) -> String {
    let stem = study
        .path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let clean: String = stem
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "_-.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .take(40)
        .collect();
    format!("locomech-{clean}")
}

/// The `#SBATCH` lines shared by both scripts.
fn common_lines(o: &Options) -> String {
    let mut s = String::from("#SBATCH --ntasks=1\n");
    if let Some(p) = &o.partition {
        s += &format!("#SBATCH --partition={p}\n");
    }
    if let Some(t) = &o.time {
        s += &format!("#SBATCH --time={t}\n");
    }
    for e in &o.extra {
        s += &format!("#SBATCH {e}\n");
    }
    s
}

/// The files `study slurm` writes.
pub struct Scripts {
    /// The job array.
    pub array: PathBuf,
    /// The merge job.
    pub merge: PathBuf,
    /// A shell script submitting both.
    pub submit: PathBuf,
    /// The array indices.
    pub spec: String,
}

/// Writes (and with `--submit`, submits) the scripts of a study into `dir/slurm/`.
///
/// # Errors
/// Invalid options, a point with invalid parameters, a folder of another study or with shards
/// of another count, or a failed `sbatch`.
pub fn slurm(study: &Study, dir: &Path, o: &Options, ui: &Ui) -> Result<Option<Scripts>> {
    check_options(o)?;
    Shard::check_count(o.shards, study.points)?;
    run::check_points(study, Shard::ALL, ui)?;
    run::adopt_folder(study, dir)?;
    let dir = std::fs::canonicalize(dir).with_context(|| format!("cannot resolve {}", dir.display()))?;
    if dir
        .to_string_lossy()
        .chars()
        .any(|c| c.is_whitespace() || c.is_control() || "'\"".contains(c))
    {
        bail!(
            "the results folder {} has white space or quotes in its path, which #SBATCH lines cannot hold: use another --out",
            dir.display()
        );
    }
    let n = o.shards;
    if let Some(other) = run::shard_counts(&dir)?.into_iter().find(|c| *c != n) {
        bail!(
            "{} already holds shards of {other}: use --shards {other}, or another --out folder",
            run::shards_dir(&dir).display()
        );
    }
    let ks: Vec<usize> = if o.missing {
        run::shard_states(study, &dir, n)
            .into_iter()
            .filter(|s| !s.complete)
            .map(|s| s.shard.k)
            .collect()
    } else {
        (1..=n).collect()
    };
    if ks.is_empty() {
        ui.info(format!(
            "every shard of {n} is finished: merge them with locomech study merge {}",
            dir.display()
        ));
        return Ok(None);
    }
    let bin = std::env::current_exe().context("cannot find the locomech executable")?;
    let bin = std::fs::canonicalize(&bin).unwrap_or(bin);
    let sdir = dir.join("slurm");
    let logs = sdir.join("logs");
    crate::output::create_dir(&logs)?;
    let spec = array_spec(&ks);
    let name = job_name(study);
    let header = format!(
        "# locomech study {} ({}, {} points) in {n} shards: written by locomech study slurm\n",
        study.hash,
        study.evaluator.command(),
        study.points
    );
    let array = format!(
        "#!/bin/bash\n{header}# Array task K runs shard K/{n}, resuming from its journal if an earlier run was cut short.\n\
         #SBATCH --job-name={name}\n#SBATCH --array={spec}\n#SBATCH --cpus-per-task={cpus}\n{common}\
         #SBATCH --output={log}\nset -euo pipefail\nexport RAYON_NUM_THREADS=\"${{SLURM_CPUS_PER_TASK:-{cpus}}}\"\n\
         exec {bin} study run {study_file} --shard \"${{SLURM_ARRAY_TASK_ID}}/{n}\" --out {dir} --resume\n",
        cpus = o.cpus,
        common = common_lines(o),
        log = logs.join(format!("shard-%a-of-{n}.%A.out")).display(),
        bin = quote(&bin),
        study_file = quote(&dir.join(STUDY_COPY)),
        dir = quote(&dir),
    );
    let merge = format!(
        "#!/bin/bash\n{header}# Merges the {n} shards into results.csv; submitted to run after every shard succeeded.\n\
         #SBATCH --job-name={name}-merge\n#SBATCH --cpus-per-task=1\n{common}#SBATCH --output={log}\n\
         set -euo pipefail\nexec {bin} study merge {dir}\n",
        common = common_lines(o),
        log = logs.join("merge.%j.out").display(),
        bin = quote(&bin),
        dir = quote(&dir),
    );
    let submit = "#!/bin/sh\n# Submits the shards, then the merge to run after all of them succeeded.\nset -eu\n\
                  cd \"$(dirname \"$0\")\"\narray=$(sbatch --parsable array.sbatch)\narray=${array%%;*}\n\
                  merge=$(sbatch --parsable --dependency=afterok:\"$array\" merge.sbatch)\n\
                  echo \"shards: job $array; merge: job ${merge%%;*} (after every shard succeeded)\"\n"
        .to_string();
    let scripts = Scripts {
        array: sdir.join("array.sbatch"),
        merge: sdir.join("merge.sbatch"),
        submit: sdir.join("submit.sh"),
        spec,
    };
    crate::output::write_atomic(&scripts.array, array.as_bytes())?;
    crate::output::write_atomic(&scripts.merge, merge.as_bytes())?;
    crate::output::write_atomic(&scripts.submit, submit.as_bytes())?;
    make_executable(&scripts.submit)?;
    let what = if o.missing {
        format!("shards {} of {n}", scripts.spec)
    } else {
        format!("{n} shards")
    };
    if !o.submit {
        ui.info(format!(
            "wrote {} ({what}) and {}; submit both with sh {} (or rerun with --submit)",
            scripts.array.display(),
            scripts.merge.display(),
            scripts.submit.display()
        ));
        return Ok(Some(scripts));
    }
    let jobs = sdir.join("jobs");
    if o.missing
        && let Some(old) = last_merge_job(&jobs)
    {
        // its dependency failed, so it can never start: replace it
        let _ = Command::new("scancel").arg(&old).output();
        ui.info(format!("cancelled the earlier merge job {old}"));
    }
    let array_id = sbatch(&[], &scripts.array)?;
    let merge_id = sbatch(&[format!("--dependency=afterok:{array_id}")], &scripts.merge)?;
    let mut record = std::fs::read_to_string(&jobs).unwrap_or_default();
    record += &format!("array {array_id} {}/{n}\nmerge {merge_id}\n", scripts.spec);
    crate::output::write_atomic(&jobs, record.as_bytes())?;
    ui.info(format!(
        "submitted {what} as job array {array_id} and the merge as job {merge_id} (after every shard succeeded); follow with locomech study status {}",
        dir.display()
    ));
    Ok(Some(scripts))
}

#[cfg(unix)]
fn make_executable(p: &Path) -> Result<()> {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(p, std::fs::Permissions::from_mode(0o755))
        .with_context(|| format!("cannot make {} executable", p.display()))
}

#[cfg(not(unix))]
fn make_executable(_: &Path) -> Result<()> {
    Ok(())
}

/// The last merge job recorded in `jobs`.
fn last_merge_job(jobs: &Path) -> Option<String> {
    std::fs::read_to_string(jobs)
        .ok()?
        .lines()
        .rev()
        .find_map(|l| l.strip_prefix("merge ").map(|id| id.trim().to_string()))
}

/// The job ids recorded in a results folder: `(kind, id, detail)`.
pub fn recorded_jobs(dir: &Path) -> Vec<(String, String, String)> {
    let text = std::fs::read_to_string(dir.join("slurm").join("jobs")).unwrap_or_default();
    text.lines()
        .filter_map(|l| {
            let mut w = l.split_whitespace();
            Some((
                w.next()?.to_string(),
                w.next()?.to_string(),
                w.next().unwrap_or("").to_string(),
            ))
        })
        .collect()
}

/// Submits a script with `sbatch --parsable`, returning the job id.
fn sbatch(args: &[String], script: &Path) -> Result<String> {
    let out = Command::new("sbatch")
        .arg("--parsable")
        .args(args)
        .arg(script)
        .output()
        .map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                anyhow!("sbatch is not on PATH: --submit needs a Slurm login node (the scripts are written; submit them there)")
            } else {
                anyhow!("cannot run sbatch: {e}")
            }
        })?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    let id = stdout.trim().split(';').next().unwrap_or("").trim().to_string();
    if !out.status.success() || id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        let stderr = String::from_utf8_lossy(&out.stderr);
        let msg = stderr
            .lines()
            .map(str::trim)
            .find(|l| !l.is_empty())
            .unwrap_or("no message");
        bail!(
            "sbatch {} failed ({}): {}",
            script.display(),
            out.status,
            crate::output::excerpt(msg.trim_start_matches("sbatch: error: "))
        );
    }
    Ok(id)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_specs_compress_runs() {
        assert_eq!(array_spec(&[1, 2, 3, 4]), "1-4");
        assert_eq!(array_spec(&[2]), "2");
        assert_eq!(array_spec(&[1, 2, 4, 6, 7, 8]), "1-2,4,6-8");
    }

    #[test]
    fn options_that_would_break_the_script_are_refused() {
        let mut o = Options {
            shards: 4,
            partition: Some("debug".into()),
            time: Some("00:10:00".into()),
            cpus: 1,
            extra: vec!["--mem=2G".into()],
            missing: false,
            submit: false,
        };
        assert!(check_options(&o).is_ok());
        o.partition = Some("debug\n#SBATCH --x".into());
        assert!(check_options(&o).is_err());
        o.partition = None;
        o.time = Some("1 hour".into());
        assert!(check_options(&o).is_err());
        o.time = None;
        o.extra = vec!["--mem 2G".into()];
        assert!(check_options(&o).is_err());
        assert_eq!(quote(Path::new("/a b/c'd")), r"'/a b/c'\''d'");
    }
}
