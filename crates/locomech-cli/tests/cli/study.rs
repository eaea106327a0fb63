//! `locomech study`: sharded runs merge to exactly the bytes of an unsharded run (whatever the
//! thread counts), killed runs resume to the same bytes, bad study files and shards are one-line
//! errors, the status and the Slurm scripts say what they should, and the Parquet results read
//! back as the CSV.

use crate::common::json;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_locomech"))
}

/// Runs `locomech` with `threads` worker threads.
pub fn run(args: &[&str], threads: &str) -> Output {
    bin().args(args).env("RAYON_NUM_THREADS", threads).output().unwrap()
}

/// Runs a command that must succeed; returns its stderr.
pub fn ok(args: &[&str], threads: &str) -> String {
    let out = run(args, threads);
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "{args:?}: {stderr}");
    stderr
}

/// Runs a command that must fail with one `error: …` line; returns that line.
fn fails(args: &[&str]) -> String {
    let out = run(args, "2");
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!out.status.success(), "{args:?} succeeded: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: not one line: {stderr}");
    assert!(lines[0].starts_with("error: "), "{stderr}");
    lines[0].to_string()
}

/// The repository's example studies.
pub fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/studies")
        .join(name)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A robot file of the repository's examples, as an absolute path.
fn robot(name: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/robots")
        .join(name);
    std::fs::canonicalize(p).unwrap().to_str().unwrap().to_string()
}

/// The rows of a results CSV (the header first).
fn rows(p: &Path) -> Vec<Vec<String>> {
    csv::ReaderBuilder::new()
        .has_headers(false)
        .from_path(p)
        .unwrap()
        .records()
        .map(|r| r.unwrap().iter().map(str::to_string).collect())
        .collect()
}

/// The cell of column `name` in `row`.
fn cell<'a>(header: &[String], row: &'a [String], name: &str) -> &'a str {
    let k = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    &row[k]
}

/// A robot-file study reads its robot relative to the study file, carries the robot's bytes in
/// its hash and its results folder, gives the rows `snake gait --robot` prints, and shards and
/// resumes from the folder's own copies (as the Slurm scripts run them).
#[test]
fn robot_file_studies_run_the_files_robot() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir_all(d.join("robots")).unwrap();
    std::fs::create_dir_all(d.join("studies")).unwrap();
    let robot_file = d.join("robots/four-link-snake.toml");
    std::fs::copy(robot("four-link-snake.toml"), &robot_file).unwrap();
    let study = d.join("studies/four.toml");
    std::fs::copy(example("four-link-gaits.toml"), &study).unwrap();
    check_shard_equivalence(&study, &d.join("four"), &[3]);
    let whole = d.join("four/whole");
    assert_eq!(read(&whole.join("robot.toml")), read(&robot_file));
    let table = rows(&whole.join("results.csv"));
    let (header, body) = table.split_first().unwrap();
    assert_eq!(body.len(), 12);
    for row in body.iter().step_by(5) {
        assert_eq!(cell(header, row, "error"), "", "{row:?}");
        let b = cell(header, row, "B1");
        let amplitude = [b, cell(header, row, "B2"), cell(header, row, "B3")].join(",");
        let phase = [cell(header, row, "phase"), cell(header, row, "phase3")].join(",");
        let v = json(&[
            "snake",
            "gait",
            "--robot",
            s(&robot_file),
            "--amplitude",
            &amplitude,
            "--phase",
            &phase,
            "--center",
            "0.5,-0.1,-0.7",
            "--format",
            "json",
        ]);
        for (k, name) in ["displacement_x", "displacement_y", "displacement_theta"]
            .iter()
            .enumerate()
        {
            let study_value: f64 = cell(header, row, name).parse().unwrap();
            assert_eq!(study_value, v["displacement"][k].as_f64().unwrap(), "{name} of {row:?}");
        }
    }
    // a shard run from the folder's own copy (as the Slurm array runs it) reads the robot copy
    let out = d.join("copy");
    ok(&["study", "run", s(&study), "--shard", "1/2", "--out", s(&out)], "2");
    let own = out.join("study.toml");
    ok(&["study", "run", s(&own), "--shard", "2/2", "--out", s(&out)], "2");
    ok(&["study", "merge", s(&out)], "2");
    assert_eq!(read(&out.join("results.csv")), read(&whole.join("results.csv")));
    // an edited robot file is another study
    let edited = d.join("edited");
    ok(&["study", "run", s(&study), "--shard", "1/2", "--out", s(&edited)], "2");
    let text = std::fs::read_to_string(&robot_file).unwrap();
    std::fs::write(&robot_file, text.replacen("length = 0.5", "length = 0.6", 1)).unwrap();
    let line = fails(&["study", "run", s(&study), "--shard", "2/2", "--out", s(&edited)]);
    assert!(line.contains("with another robot file"), "{line}");
}

/// A `gait optimize` study gives, point by point, the optimum `gait optimize` prints, and its
/// `gait` column is a gait `snake gait --gait` reads back to the same displacement.
#[test]
fn gait_optimize_studies_give_the_commands_optimum() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("opt");
    ok(
        &["study", "run", s(&example("optimal-gaits.toml")), "--out", s(&out)],
        "2",
    );
    let table = rows(&out.join("results.csv"));
    let (header, body) = table.split_first().unwrap();
    assert_eq!(body.len(), 3);
    for row in body {
        assert_eq!(cell(header, row, "error"), "", "{row:?}");
        assert_eq!(cell(header, row, "converged"), "true", "{row:?}");
        let bound = cell(header, row, "bound");
        let v = json(&[
            "gait",
            "optimize",
            "--objective",
            "x",
            "--order",
            "1",
            "--bound",
            bound,
            "--format",
            "json",
        ]);
        let x: f64 = cell(header, row, "displacement_x").parse().unwrap();
        assert_eq!(x, v["displacement"][0].as_f64().unwrap(), "bound {bound}");
        let gait = dir.path().join(format!("gait-{bound}.json"));
        std::fs::write(&gait, cell(header, row, "gait")).unwrap();
        let back = json(&["snake", "gait", "--gait", s(&gait), "--format", "json"]);
        let again = back["displacement"][0].as_f64().unwrap();
        assert!((again - x).abs() < 1e-8 * x.abs().max(1.0), "{again} vs {x}");
    }
    // larger bounds give larger optima
    let xs: Vec<f64> = body
        .iter()
        .map(|r| cell(header, r, "displacement_x").parse().unwrap())
        .collect();
    assert!(xs.windows(2).all(|w| w[0] < w[1]), "{xs:?}");
}

/// A small beanie study (a product of two axes, with points whose parameters are checked
/// fine but one with an error per row is not needed): 24 points at T = 60.
const SMALL: &str = r#"
command = "beanie sweep"
formats = ["csv", "parquet"]
[params]
t_end = 60
[[axes]]
name = "frequency"
log = [0.5, 2.0]
count = 8
[[axes]]
name = "k"
values = [0.5, 1, 2]
"#;

fn write_study(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Every shard split, run with other thread counts, merges to the unsharded bytes.
fn check_shard_equivalence(study: &Path, dir: &Path, splits: &[usize]) {
    let whole = dir.join("whole");
    ok(&["study", "run", s(study), "--out", s(&whole)], "1");
    let reference = read(&whole.join("results.csv"));
    for &n in splits {
        let out = dir.join(format!("split{n}"));
        for k in 1..=n {
            let threads = if k % 2 == 0 { "2" } else { "3" };
            ok(
                &[
                    "study",
                    "run",
                    s(study),
                    "--shard",
                    &format!("{k}/{n}"),
                    "--out",
                    s(&out),
                ],
                threads,
            );
        }
        ok(&["study", "merge", s(&out)], "2");
        assert_eq!(read(&out.join("results.csv")), reference, "{n} shards");
        assert_eq!(read(&out.join("study.json")), read(&whole.join("study.json")));
        if whole.join("results.parquet").exists() {
            assert_eq!(
                read(&out.join("results.parquet")),
                read(&whole.join("results.parquet")),
                "{n} shards: Parquet"
            );
        }
    }
}

#[test]
fn shards_merge_to_the_bytes_of_an_unsharded_run() {
    let dir = tempfile::tempdir().unwrap();
    let small = write_study(dir.path(), "small.toml", SMALL);
    check_shard_equivalence(&small, &dir.path().join("small"), &[1, 3, 24]);
    let text = std::fs::read_to_string(dir.path().join("small/whole/results.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 25, "a header and one row per point");
    assert_eq!(
        lines[0],
        "index,frequency,k,mean_J_LT,rhs_evals,omega_nat,omega_mod,error"
    );
    // the last axis varies fastest; log ends are exact
    assert!(lines[1].starts_with("0,0.5,0.5,"), "{}", lines[1]);
    assert!(lines[2].starts_with("1,0.5,1.0,"), "{}", lines[2]);
    assert!(lines[24].starts_with("23,2.0,2.0,"), "{}", lines[24]);
    // the snake example (zip labels, text outputs) and a random sample
    check_shard_equivalence(&example("snake-gaits.toml"), &dir.path().join("snake"), &[4]);
    let sample = write_study(
        dir.path(),
        "sample.toml",
        "command = \"snake gait\"\n[params]\nphase = -1.5707963267948966\n[sample]\ncount = 30\nseed = 2024\n\
         [[axes]]\nname = \"B1\"\nrange = [0.1, 1.0]\n[[axes]]\nname = \"B2\"\nrange = [0.1, 1.0]\n\
         [[axes]]\nname = \"R\"\nlog = [0.1, 10]\n",
    );
    check_shard_equivalence(&sample, &dir.path().join("sample"), &[2]);
    // B1 ≠ B2 gaits cross the singular line at a slant: rows with an error, not a failed run
    let sample_text = std::fs::read_to_string(dir.path().join("sample/whole/results.csv")).unwrap();
    assert!(
        sample_text.lines().skip(1).any(|l| !l.ends_with(',')),
        "some gaits fail"
    );
}

#[test]
fn killed_study_runs_resume_to_identical_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let study = write_study(
        dir.path(),
        "long.toml",
        "command = \"beanie sweep\"\n[params]\nt_end = 1500\n[[axes]]\nname = \"frequency\"\nrange = [0.3, 2.0]\ncount = 30\n",
    );
    let full = dir.path().join("full");
    ok(&["study", "run", s(&study), "--out", s(&full)], "2");
    let reference = read(&full.join("results.csv"));
    let started = std::time::Instant::now();
    ok(&["study", "run", s(&study), "--out", s(&dir.path().join("again"))], "2");
    let full_run = started.elapsed();
    let make = |out: &Path| -> Vec<String> {
        ["study", "run", s(&study), "--out", s(out)]
            .iter()
            .map(|a| a.to_string())
            .collect()
    };
    crate::resume::interrupted_trials(
        &make,
        &|out| out.join("results.csv"),
        dir.path(),
        full_run,
        &reference,
        3,
    );
    // a shard resumes too, and its merge is the same file
    let sharded = dir.path().join("sharded");
    let shard_args = |k: usize| -> Vec<String> {
        [
            "study",
            "run",
            s(&study),
            "--shard",
            &format!("{k}/2"),
            "--out",
            s(&sharded),
            "--resume",
        ]
        .iter()
        .map(|a| a.to_string())
        .collect()
    };
    let mut child = bin()
        .args(shard_args(1))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(full_run.mul_f64(0.25));
    let _ = child.kill();
    let _ = child.wait();
    for k in [1, 2] {
        let args = shard_args(k);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        ok(&args, "2");
    }
    ok(&["study", "merge", s(&sharded)], "2");
    assert_eq!(read(&sharded.join("results.csv")), reference);
}

#[test]
fn bad_study_files_and_shards_are_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("out");
    let good = write_study(d, "good.toml", SMALL);
    let cases: Vec<(String, &str)> = vec![
        (format!("{SMALL}colour = \"red\"\n"), "unknown field `colour`"),
        (
            SMALL.replace("values = [0.5, 1, 2]", "values = []"),
            "axis 'k': values is empty",
        ),
        (SMALL.replace("count = 8", "count = 0"), "axis 'frequency': count is 0"),
        (SMALL.replace("name = \"k\"", "name = \"kk\""), "unknown parameter 'kk'"),
        (
            SMALL.replace("beanie sweep", "gait optimize"),
            "unknown parameter 't_end' in [params] (gait optimize has: objective, order, bound",
        ),
        (
            format!("robot = \"robots/snake.toml\"\n{SMALL}"),
            "cannot read robot file",
        ),
        (
            format!("robot = \"{}\"\n{SMALL}", robot("three-link-snake.toml")),
            "beanie sweep runs robot files of kind mechanical, and this one is a `kinematic-chain`",
        ),
        (
            format!("robot = \"{}\"\n{SMALL}", robot("beanie.toml")).replace("name = \"k\"", "name = \"m\""),
            "'m' is described by the robot file",
        ),
        (
            format!(
                "command = \"snake gait\"\nrobot = \"{}\"\n[params]\nphase = 1\nB3 = 0.1\n[[axes]]\nname = \"B1\"\nvalues = [0.1]\n[[axes]]\nname = \"B2\"\nvalues = [0.1]\n",
                robot("three-link-snake.toml")
            ),
            "the parameter 'B3' is set, but the robot has 2 joints",
        ),
        (
            format!(
                "command = \"snake gait\"\nrobot = \"{}\"\n[params]\nphase = 1\n[[axes]]\nname = \"B1\"\nvalues = [0.1]\n[[axes]]\nname = \"B2\"\nvalues = [0.1]\n",
                robot("four-link-snake.toml")
            ),
            "the robot has 3 joints, so the study needs the parameter 'B3'",
        ),
        (
            "command = \"gait optimize\"\n[params]\nobjective = \"target\"\norder = 1\n[[axes]]\nname = \"bound\"\nvalues = [1]\n"
                .to_string(),
            "needs the parameters target_x, target_y and target_theta",
        ),
        (
            "command = \"gait optimize\"\n[params]\nobjective = \"x\"\norder = 1e12\n[[axes]]\nname = \"bound\"\nvalues = [1e300, 1e-300]\n"
                .to_string(),
            "invalid order 1000000000000.0: must be a whole number from 1 to 5",
        ),
        (
            SMALL.replace("t_end = 60", "t_end = 1"),
            "shorter than three forcing periods",
        ),
        (SMALL.replace("t_end = 60", "t_end = 1e300"), "must lie in (0, 1e6]"),
        (
            SMALL.replace("count = 8", "count = 1000000000"),
            "count is more than 100000000",
        ),
        (
            format!("{SMALL}deep = {}{}\n", "[".repeat(100_000), "]".repeat(100_000)),
            "recursion",
        ),
        (
            format!("{SMALL}# {}\n", "x".repeat(2 << 20)),
            "larger than 1048576 bytes",
        ),
    ];
    for (k, (text, want)) in cases.iter().enumerate() {
        let f = write_study(d, &format!("bad{k}.toml"), text);
        let line = fails(&["study", "run", s(&f), "--out", s(&out)]);
        assert!(line.contains(want), "{line} does not say {want}");
        let line = fails(&["study", "plan", s(&f)]);
        assert!(line.contains(want), "{line} does not say {want}");
    }
    assert!(!out.exists(), "a refused study writes nothing");
    // shards: out of range, more than the points, foreign, mixed counts, missing
    for (shard, want) in [
        ("5/4", "out of range"),
        ("0/4", "out of range"),
        ("1/0", "at least 1"),
        ("x/4", "whole number"),
        ("25/25", "more than the study's 24 points"),
    ] {
        let line = fails(&["study", "run", s(&good), "--shard", shard, "--out", s(&out)]);
        assert!(line.contains(want), "{shard}: {line}");
    }
    ok(&["study", "run", s(&good), "--shard", "1/2", "--out", s(&out)], "2");
    let line = fails(&["study", "merge", s(&out)]);
    assert!(line.contains("shard 2 of 2 is not finished"), "{line}");
    let line = fails(&["study", "run", s(&good), "--shard", "1/3", "--out", s(&out)]);
    assert!(line.contains("already holds shards of 2"), "{line}");
    // a shard computed from another study file, copied into the folder
    let other = write_study(d, "other.toml", &format!("{SMALL}# another file\n"));
    let elsewhere = d.join("elsewhere");
    ok(
        &["study", "run", s(&other), "--shard", "2/2", "--out", s(&elsewhere)],
        "2",
    );
    let line = fails(&["study", "run", s(&other), "--shard", "2/2", "--out", s(&out)]);
    assert!(line.contains("holds results of another study"), "{line}");
    std::fs::copy(elsewhere.join("shards/2-of-2.csv"), out.join("shards/2-of-2.csv")).unwrap();
    let line = fails(&["study", "merge", s(&out)]);
    assert!(line.contains("comes from a different study file"), "{line}");
    // a damaged shard: a point missing
    ok(
        &["study", "run", s(&good), "--shard", "2/2", "--out", s(&d.join("fresh"))],
        "2",
    );
    let text = std::fs::read_to_string(d.join("fresh/shards/2-of-2.csv")).unwrap();
    let cut: Vec<&str> = text.lines().filter(|l| !l.starts_with("5,")).collect();
    std::fs::write(out.join("shards/2-of-2.csv"), cut.join("\n") + "\n").unwrap();
    let line = fails(&["study", "merge", s(&out)]);
    assert!(line.contains("expected point 5"), "{line}");
    // not a results folder, special files
    let line = fails(&["study", "merge", s(d)]);
    assert!(line.contains("not a results folder"), "{line}");
    let line = fails(&["study", "plan", "/dev/zero"]);
    assert!(line.contains("not a regular file"), "{line}");
    let line = fails(&["study", "plan", s(d)]);
    assert!(line.contains("is a folder"), "{line}");
}

/// Extreme magnitudes run to rows with finite numbers or an error, never NaN or inf.
#[test]
fn extreme_parameters_give_finite_rows_or_errors() {
    let dir = tempfile::tempdir().unwrap();
    let f = write_study(
        dir.path(),
        "extreme.toml",
        "command = \"platform drive\"\n[params]\nalpha1 = 0.5\nalpha2 = -0.2\namplitude = 0.0005\nfrequency = 1\n\
         phase = 1.57\nt_end = 10\n[[axes]]\nname = \"Mp\"\nvalues = [1, 1e300, 1e-300]\n[[axes]]\nname = \"J\"\n\
         values = [1e-300, 0.1, 1e300]\n",
    );
    let out = dir.path().join("out");
    let stderr = ok(&["study", "run", s(&f), "--out", s(&out)], "2");
    let text = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(text.lines().count(), 10);
    for line in text.lines().skip(1) {
        let bad = line
            .split(',')
            .any(|c| ["nan", "inf", "-inf", "infinity"].contains(&c.to_ascii_lowercase().as_str()));
        assert!(!bad, "a non-finite number: {line}");
    }
    assert!(stderr.contains("an error in their error column"), "{stderr}");
}

#[test]
fn status_and_slurm_scripts_say_what_is_done_and_what_to_submit() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("band");
    let study = example("beanie-band.toml");
    // scripts for 4 shards, without submitting
    ok(
        &[
            "study",
            "slurm",
            s(&study),
            "--shards",
            "4",
            "--out",
            s(&out),
            "--partition",
            "debug",
            "--time",
            "00:10:00",
            "--cpus",
            "2",
        ],
        "2",
    );
    let array = std::fs::read_to_string(out.join("slurm/array.sbatch")).unwrap();
    let real = std::fs::canonicalize(&out).unwrap();
    for want in [
        "#SBATCH --array=1-4\n",
        "#SBATCH --cpus-per-task=2\n",
        "#SBATCH --partition=debug\n",
        "#SBATCH --time=00:10:00\n",
        "--shard \"${SLURM_ARRAY_TASK_ID}/4\"",
        "--resume",
        &format!("'{}/study.toml'", real.display()),
    ] {
        assert!(array.contains(want), "array.sbatch lacks {want}:\n{array}");
    }
    let submit = std::fs::read_to_string(out.join("slurm/submit.sh")).unwrap();
    assert!(submit.contains("--dependency=afterok:"), "{submit}");
    let merge = std::fs::read_to_string(out.join("slurm/merge.sbatch")).unwrap();
    assert!(merge.contains("study merge"), "{merge}");
    // run two shards locally: status shows them, --missing writes an array of the others
    for k in ["1/4", "3/4"] {
        ok(&["study", "run", s(&study), "--shard", k, "--out", s(&out)], "2");
    }
    let st = bin().args(["study", "status", s(&out)]).output().unwrap();
    let text = String::from_utf8_lossy(&st.stdout);
    assert!(text.contains("shards: 2 of 4 finished"), "{text}");
    assert!(text.contains("--missing --submit"), "{text}");
    ok(
        &[
            "study",
            "slurm",
            s(&study),
            "--shards",
            "4",
            "--out",
            s(&out),
            "--missing",
        ],
        "2",
    );
    let array = std::fs::read_to_string(out.join("slurm/array.sbatch")).unwrap();
    assert!(array.contains("#SBATCH --array=2,4\n"), "{array}");
    let line = fails(&["study", "slurm", s(&study), "--shards", "8", "--out", s(&out)]);
    assert!(line.contains("already holds shards of 4"), "{line}");
    let line = fails(&[
        "study",
        "slurm",
        s(&study),
        "--shards",
        "4",
        "--out",
        s(&out),
        "--time",
        "1 hour",
    ]);
    assert!(line.contains("invalid --time"), "{line}");
    for k in ["2/4", "4/4"] {
        ok(&["study", "run", s(&study), "--shard", k, "--out", s(&out)], "2");
    }
    let st = bin()
        .args(["study", "status", s(&out), "--format", "json"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&st.stdout).unwrap();
    assert_eq!(v["shard_sets"][0]["complete"], 4);
    assert_eq!(v["results"], false);
    ok(&["study", "merge", s(&out)], "2");
    let v: serde_json::Value = serde_json::from_slice(
        &bin()
            .args(["study", "status", s(&out), "--format", "json"])
            .output()
            .unwrap()
            .stdout,
    )
    .unwrap();
    assert_eq!(v["results"], true);
    assert_eq!(v["points"], 50);
    let stderr = ok(
        &[
            "study",
            "slurm",
            s(&study),
            "--shards",
            "4",
            "--out",
            s(&out),
            "--missing",
        ],
        "2",
    );
    assert!(stderr.contains("every shard of 4 is finished"), "{stderr}");
}

#[test]
fn plan_counts_points_and_times_some() {
    let out = bin()
        .args([
            "study",
            "plan",
            s(&example("beanie-band.toml")),
            "--shards",
            "5",
            "--format",
            "json",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["points"], 50);
    assert_eq!(v["timed_points"], serde_json::json!([0, 24, 49]));
    let per = v["seconds_per_point"]["mean"].as_f64().unwrap();
    assert!(per > 0.0);
    let core = v["core_seconds"].as_f64().unwrap();
    assert!((core - 50.0 * per).abs() <= 1e-9 * core);
    let shard = v["seconds_per_shard"].as_f64().unwrap();
    assert!((shard - 10.0 * per).abs() <= 1e-9 * shard);
    let snake = bin()
        .args(["study", "plan", s(&example("snake-gaits.toml"))])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&snake.stdout);
    assert!(text.contains(": 48 points"), "{text}");
    assert!(text.contains("zip(B1, B2) (6) × phase (8)"), "{text}");
    // the (ω, C) map of Fig. beanieBand as a study: body inertia as an axis
    let map = bin()
        .args(["study", "plan", s(&example("beanie-band-map.toml"))])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&map.stdout);
    assert!(text.contains(": 10000 points"), "{text}");
    assert!(text.contains("frequency (100) × C (100)"), "{text}");
}

/// Without the `parquet` feature a study that asks for Parquet says so in one line and writes
/// the CSV; with it, the Parquet file reads back as the CSV, bit for bit.
#[test]
fn parquet_results_read_back_as_the_csv() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("band");
    let stderr = ok(
        &["study", "run", s(&example("beanie-band.toml")), "--out", s(&out)],
        "2",
    );
    let csv_text = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap()).unwrap();
    let hash = manifest["study_hash"].as_str().unwrap().to_string();
    assert_eq!(manifest["locomech_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(manifest["points"], 50);
    #[cfg(not(feature = "parquet"))]
    {
        assert!(
            stderr.contains("built without Parquet support (build it with --features parquet)"),
            "{stderr}"
        );
        assert!(!out.join("results.parquet").exists());
        let _ = (csv_text, hash);
    }
    #[cfg(feature = "parquet")]
    {
        use arrow_array::{Array, Float64Array, Int64Array};
        assert!(!stderr.contains("Parquet support"), "{stderr}");
        let f = std::fs::File::open(out.join("results.parquet")).unwrap();
        let builder = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(f).unwrap();
        let kv = builder.metadata().file_metadata().key_value_metadata().unwrap().clone();
        let get = |k: &str| kv.iter().find(|x| x.key == k).and_then(|x| x.value.clone()).unwrap();
        assert_eq!(get("locomech.study_hash"), hash);
        assert_eq!(get("locomech.version"), env!("CARGO_PKG_VERSION"));
        assert_eq!(get("locomech.command"), "beanie sweep");
        let batches: Vec<_> = builder.build().unwrap().map(|b| b.unwrap()).collect();
        let rows: Vec<Vec<&str>> = csv_text.lines().skip(1).map(|l| l.split(',').collect()).collect();
        let header: Vec<&str> = csv_text.lines().next().unwrap().split(',').collect();
        let mut r = 0;
        for b in &batches {
            let names: Vec<&str> = b.schema_ref().fields().iter().map(|f| f.name().as_str()).collect();
            assert_eq!(names, header);
            for i in 0..b.num_rows() {
                let row = &rows[r];
                let index = b.column(0).as_any().downcast_ref::<Int64Array>().unwrap();
                assert_eq!(index.value(i).to_string(), row[0]);
                for c in [1, 2, 3, 4, 5] {
                    let col = b.column(c).as_any().downcast_ref::<Float64Array>().unwrap();
                    assert_eq!(
                        col.value(i).to_bits(),
                        row[c].parse::<f64>().unwrap().to_bits(),
                        "row {r} column {c}"
                    );
                }
                let evals = b.column(6).as_any().downcast_ref::<Int64Array>().unwrap();
                assert_eq!(evals.value(i).to_string(), row[6]);
                assert!(b.column(7).is_null(i));
                r += 1;
            }
        }
        assert_eq!(r, 50);
    }
}
