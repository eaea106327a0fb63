//! A study through a real Slurm: `study slurm --submit` on the single-node cluster that
//! `scripts/test` starts (it finds it through `SLURM_CONF`), a 4-shard job array and its merge
//! job, waited for with a time bound, must give the bytes of a local run; one shard lost
//! afterwards is resubmitted alone with `--missing` and the merge repeats them.
//!
//! Runs with `LOCOMECH_FULL_TESTS=1`; there, a Slurm that cannot be reached fails the test (it
//! never counts as passed without a cluster).

use crate::study::{example, ok};
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

/// How long the cluster may take for one submission (array and merge).
const TIMEOUT: Duration = Duration::from_secs(300);

/// Whether sbatch, squeue and scontrol are on PATH and the controller answers; why not if not.
fn slurm_available() -> Result<(), String> {
    for tool in ["sbatch", "squeue", "scontrol"] {
        match Command::new(tool).arg("--version").output() {
            Ok(o) if o.status.success() => {}
            Ok(o) => {
                return Err(format!(
                    "{tool} --version failed: {}",
                    String::from_utf8_lossy(&o.stderr).trim()
                ));
            }
            Err(e) => return Err(format!("{tool} is not on PATH ({e})")),
        }
    }
    let o = Command::new("scontrol")
        .arg("ping")
        .output()
        .map_err(|e| e.to_string())?;
    let text = String::from_utf8_lossy(&o.stdout);
    if !o.status.success() || !text.contains("UP") {
        return Err(format!(
            "the Slurm controller does not answer (scontrol ping: {} {})",
            text.trim(),
            String::from_utf8_lossy(&o.stderr).trim()
        ));
    }
    Ok(())
}

/// The job ids `study slurm --submit` recorded.
fn recorded_jobs(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("slurm/jobs"))
        .unwrap_or_default()
        .lines()
        .filter_map(|l| l.split_whitespace().nth(1).map(str::to_string))
        .collect()
}

/// The job logs and the queue, for a failure message.
fn diagnostics(dir: &Path) -> String {
    let mut s = String::new();
    if let Ok(entries) = std::fs::read_dir(dir.join("slurm/logs")) {
        for e in entries.flatten() {
            s += &format!(
                "--- {}\n{}\n",
                e.path().display(),
                std::fs::read_to_string(e.path()).unwrap_or_default()
            );
        }
    }
    let q = Command::new("squeue").args(["-h", "-o", "%i %T %r"]).output();
    if let Ok(q) = q {
        s += &format!("--- squeue\n{}", String::from_utf8_lossy(&q.stdout));
    }
    s
}

/// Waits until `results.csv` appears (the merge job ran), failing if the jobs leave the queue
/// without it or the time bound passes.
fn wait_for_results(dir: &Path) {
    let started = Instant::now();
    let results = dir.join("results.csv");
    let jobs = recorded_jobs(dir);
    assert!(!jobs.is_empty(), "no job ids recorded in {}", dir.display());
    loop {
        if results.exists() {
            eprintln!(
                "Slurm: the array and the merge finished in {:.1} s",
                started.elapsed().as_secs_f64()
            );
            return;
        }
        let q = Command::new("squeue")
            .args(["-h", "-o", "%i", "-j", &jobs.join(",")])
            .output()
            .unwrap();
        let queued = String::from_utf8_lossy(&q.stdout).trim().to_string();
        if q.status.success() && queued.is_empty() {
            // a last look: the merge may have finished between the two checks
            std::thread::sleep(Duration::from_millis(500));
            assert!(
                results.exists(),
                "the jobs left the queue without writing results.csv:\n{}",
                diagnostics(dir)
            );
            continue;
        }
        assert!(
            started.elapsed() < TIMEOUT,
            "the Slurm jobs did not finish within {TIMEOUT:?}:\n{}",
            diagnostics(dir)
        );
        std::thread::sleep(Duration::from_millis(500));
    }
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn a_study_runs_as_a_slurm_job_array_and_merges_to_the_bytes_of_a_local_run() {
    // scripts/test also starts a single-node Slurm cluster for it
    if !crate::common::full_tests("Slurm test") {
        return;
    }
    if let Err(why) = slurm_available() {
        panic!(
            "Slurm is not available, so the Slurm test cannot run and does not pass: {why}. scripts/test installs slurm-wlm and munge and starts a single-node cluster when it runs as root"
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("band.toml");
    std::fs::copy(example("beanie-band.toml"), &study).unwrap();
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let local = dir.path().join("local");
    ok(&["study", "run", &s(&study), "--out", &s(&local)], "2");
    let out = dir.path().join("cluster");
    let args = [
        "study",
        "slurm",
        &s(&study),
        "--shards",
        "4",
        "--out",
        &s(&out),
        "--partition",
        "debug",
        "--time",
        "00:10:00",
        "--cpus",
        "1",
        "--submit",
    ];
    let stderr = ok(&args, "2");
    assert!(stderr.contains("submitted 4 shards as job array"), "{stderr}");
    wait_for_results(&out);
    for f in ["results.csv", "study.json", "results.parquet"] {
        if local.join(f).exists() {
            assert_eq!(
                read(&out.join(f)),
                read(&local.join(f)),
                "{f} differs from the local run"
            );
        }
    }
    for k in 1..=4 {
        let log = out.join(format!("slurm/logs/shard-{k}-of-4.{}.out", recorded_jobs(&out)[0]));
        assert!(log.exists(), "no log of array task {k}: {}", diagnostics(&out));
    }
    // a shard lost after the fact: resubmitted alone, merged again
    std::fs::remove_file(out.join("shards/3-of-4.csv")).unwrap();
    std::fs::remove_file(out.join("results.csv")).unwrap();
    let st = Command::new(env!("CARGO_BIN_EXE_locomech"))
        .args(["study", "status", &s(&out)])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&st.stdout);
    assert!(text.contains("shards: 3 of 4 finished"), "{text}");
    let mut again: Vec<&str> = args.to_vec();
    again.insert(again.len() - 1, "--missing");
    let stderr = ok(&again, "2");
    assert!(stderr.contains("submitted shards 3 of 4 as job array"), "{stderr}");
    let array = std::fs::read_to_string(out.join("slurm/array.sbatch")).unwrap();
    assert!(array.contains("#SBATCH --array=3\n"), "{array}");
    wait_for_results(&out);
    assert_eq!(read(&out.join("results.csv")), read(&local.join("results.csv")));
}
