//! Long runs that survive interruption: real processes are killed (SIGKILL) mid-run; reruns
//! with --resume must compute only the missing points and end with a file identical to an
//! uninterrupted run. Also: results are bit-identical with one and two threads.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_locomech"))
}

fn run_ok(args: &[&str], threads: &str) -> Vec<u8> {
    let out = bin().args(args).env("RAYON_NUM_THREADS", threads).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

fn sweep_args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec![
        "beanie",
        "sweep",
        "--frequencies",
        "0.3:2.0:30",
        "--t-end",
        "3000",
        "--out",
        out,
        "--format",
        "csv",
    ];
    v.extend_from_slice(extra);
    v
}

/// Kills a run after `delay`, checks what it left, then resumes it to completion; returns
/// `true` only when the kill really interrupted the run mid-way: a journal holding finished
/// items and no output, which the resume continued (it reports the items already done).
///
/// Whatever the moment of the kill, the output file is either absent or complete (`reference`).
/// It can be complete while the journal still exists (killed between the final rename and the
/// journal's removal), and neither exists when the kill came before the run opened its journal.
fn kill_and_resume(args: &[&str], out: &Path, delay: Duration, reference: &[u8]) -> bool {
    let mut child = bin()
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(delay);
    let _ = child.kill(); // SIGKILL
    let _ = child.wait();
    let journal = out.with_file_name(format!("{}.partial", out.file_name().unwrap().to_string_lossy()));
    let finished = out.exists();
    if finished {
        assert_eq!(
            std::fs::read(out).unwrap(),
            reference,
            "{} is not complete",
            out.display()
        );
    }
    let items = std::fs::read(&journal)
        .map(|j| j.split(|b| *b == b'\n').skip(1).filter(|l| l.contains(&b'\t')).count())
        .unwrap_or(0);
    if finished && !journal.exists() {
        return false;
    }
    let mut resumed = args.to_vec();
    resumed.push("--resume");
    let status = bin()
        .args(&resumed)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&status.stderr);
    assert!(status.status.success(), "{stderr}");
    assert!(!journal.exists(), "journal removed after completion");
    assert_eq!(std::fs::read(out).unwrap(), reference, "resumed output differs");
    let interrupted = !finished && items > 0;
    if interrupted {
        assert!(
            stderr.contains(&format!("resuming: {items} of")),
            "the resume must report the {items} items the journal held: {stderr}"
        );
    }
    interrupted
}

/// Runs kill-and-resume trials at increasing fractions of a full run's duration until
/// `needed` of them interrupted the run mid-way (at most 24 trials). Trial `k` runs
/// `make_args(dir/trialk.out)`, whose output file is `output_of` that path.
pub fn interrupted_trials(
    make_args: &dyn Fn(&Path) -> Vec<String>,
    output_of: &dyn Fn(&Path) -> std::path::PathBuf,
    dir: &Path,
    full_run: Duration,
    reference: &[u8],
    needed: usize,
) {
    let mut interrupted = 0;
    let mut trials = 0;
    for k in 0..24 {
        // fractions 0.1 … 0.95, cycling with a small shift so repeated passes try new moments
        let f = 0.1 + 0.85 * ((k * 7) % 24) as f64 / 23.0;
        let out = dir.join(format!("trial{k}.out"));
        let args = make_args(&out);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        trials += 1;
        if kill_and_resume(&args, &output_of(&out), full_run.mul_f64(f), reference) {
            interrupted += 1;
        }
        if interrupted >= needed {
            eprintln!("{interrupted} of {trials} kills interrupted a run mid-way");
            return;
        }
    }
    panic!("only {interrupted} of {trials} kills interrupted a run mid-way (need {needed})");
}

#[test]
fn killed_sweeps_resume_to_an_identical_file() {
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("full.csv");
    run_ok(&sweep_args(full.to_str().unwrap(), &[]), "2");
    let reference = std::fs::read(&full).unwrap();
    assert!(
        std::str::from_utf8(&reference)
            .unwrap()
            .starts_with("omega,mean_J_LT,rhs_evals\n")
    );
    let started = std::time::Instant::now();
    run_ok(&sweep_args(full.to_str().unwrap(), &[]), "2");
    let full_run = started.elapsed();
    let make = |out: &Path| {
        sweep_args(out.to_str().unwrap(), &[])
            .iter()
            .map(|s| s.to_string())
            .collect()
    };
    interrupted_trials(&make, &|p| p.to_path_buf(), dir.path(), full_run, &reference, 4);
}

/// Starts a sweep into `out` and kills it mid-run: retries with longer delays until the kill
/// leaves a journal and no output, and returns the journal's path.
fn interrupted_sweep(out: &Path) -> std::path::PathBuf {
    let journal = out.with_file_name(format!("{}.partial", out.file_name().unwrap().to_string_lossy()));
    for ms in [20u64, 40, 80, 160, 320] {
        let _ = std::fs::remove_file(out);
        let _ = std::fs::remove_file(&journal);
        let mut child = bin()
            .args(sweep_args(out.to_str().unwrap(), &[]))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(ms));
        let _ = child.kill();
        let _ = child.wait();
        if journal.exists() && !out.exists() {
            return journal;
        }
    }
    panic!("no kill interrupted the sweep into {}", out.display());
}

#[test]
fn a_torn_journal_tail_is_dropped_and_a_foreign_journal_refused() {
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("full.csv");
    run_ok(&sweep_args(full.to_str().unwrap(), &[]), "2");
    // a kill in the middle of a write: a valid journal with a torn last line
    let out = dir.path().join("torn.csv");
    let journal = interrupted_sweep(&out);
    let mut text = std::fs::read(&journal).unwrap();
    text.extend_from_slice(b"17\t{\"omega\":1.3,\"mean_J_L");
    std::fs::write(&journal, text).unwrap();
    let o = bin()
        .args(sweep_args(out.to_str().unwrap(), &["--resume"]))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&full).unwrap());
    // a journal from other settings is refused, and one without --resume too
    let other = dir.path().join("other.csv");
    interrupted_sweep(&other);
    let o = bin()
        .args([
            "beanie",
            "sweep",
            "--frequencies",
            "0.3:2.0:31",
            "--t-end",
            "200",
            "--out",
            other.to_str().unwrap(),
            "--resume",
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("different run"));
    let o = bin().args(sweep_args(other.to_str().unwrap(), &[])).output().unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
}

#[test]
fn killed_gait_batches_resume_to_an_identical_file() {
    let dir = tempfile::tempdir().unwrap();
    // off-singular gaits with Stokes estimates: slow enough to be interrupted
    let mut csv = String::from("B1,B2,phase,c1,c2\n");
    for k in 0..1500 {
        let b = 0.1 + 0.2 * (k % 10) as f64 / 10.0;
        csv.push_str(&format!("{b},{},{},0.8,-0.7\n", b * 0.9, 0.3 + 0.01 * k as f64));
    }
    let batch = dir.path().join("b.csv");
    std::fs::write(&batch, csv).unwrap();
    let b = batch.to_str().unwrap();
    let full = dir.path().join("full.json");
    run_ok(
        &[
            "snake",
            "gait",
            "--batch",
            b,
            "--out",
            full.to_str().unwrap(),
            "--format",
            "json",
        ],
        "2",
    );
    let reference = std::fs::read(&full).unwrap();
    let v: serde_json::Value = serde_json::from_slice(&reference).unwrap();
    assert_eq!(v.as_array().unwrap().len(), 1500);
    let started = std::time::Instant::now();
    run_ok(
        &[
            "snake",
            "gait",
            "--batch",
            b,
            "--out",
            dir.path().join("again.json").to_str().unwrap(),
            "--format",
            "json",
        ],
        "2",
    );
    let full_run = started.elapsed();
    let make = |out: &Path| {
        [
            "snake",
            "gait",
            "--batch",
            b,
            "--out",
            out.to_str().unwrap(),
            "--format",
            "json",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };
    interrupted_trials(&make, &|p| p.to_path_buf(), dir.path(), full_run, &reference, 3);
}

#[test]
fn results_are_bit_identical_with_one_and_two_threads() {
    let batch = concat!(env!("CARGO_MANIFEST_DIR"), "/../../bench/snake_batch.csv");
    let a = run_ok(
        &["snake", "gait", "--batch", batch, "--format", "json", "--rtol", "1e-9"],
        "1",
    );
    let b = run_ok(
        &["snake", "gait", "--batch", batch, "--format", "json", "--rtol", "1e-9"],
        "2",
    );
    assert_eq!(a, b);
    let s1 = run_ok(
        &[
            "beanie",
            "sweep",
            "--frequencies",
            "0.3:2.0:20",
            "--t-end",
            "100",
            "--format",
            "json",
        ],
        "1",
    );
    let s2 = run_ok(
        &[
            "beanie",
            "sweep",
            "--frequencies",
            "0.3:2.0:20",
            "--t-end",
            "100",
            "--format",
            "json",
        ],
        "2",
    );
    assert_eq!(s1, s2);
}
