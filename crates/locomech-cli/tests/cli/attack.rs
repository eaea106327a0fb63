//! Black-box regression tests for known defects of the `locomech` binary (hangs, silent wrong
//! answers, NaN/inf printed with exit status 0, journals corrupted by concurrent runs or by
//! damaged lines, unbounded memory, `--out` replacing special files or inputs, misleading
//! messages), plus a property test over random finite parameters for every command family.
//!
//! Every run goes through one watchdog ([`run`]): a hang or a run over its time bound fails the
//! test with the command line. The product's promises checked throughout:
//!
//! * bad input: a non-zero exit status and exactly one stderr line starting with `error: `
//!   that never repeats one of its clauses, no panic, no `NaN`/`inf` on stdout;
//! * success: exit status 0 and, for `--format json`, one JSON document whose numbers are all
//!   finite (a `null` only where a value is documented as optional, see [`NULL_OK`]);
//! * a failed command leaves no output files behind.
//!
//! The memory test (peak RSS of each child via `wait4`) is heavy and runs only with
//! `LOCOMECH_FULL_TESTS=1`.

#![allow(unsafe_code)] // wait4 and kill: the peak memory of a child, and a watchdog

use serde_json::Value;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

// ---------------------------------------------------------------------------------------------
// running the binary
// ---------------------------------------------------------------------------------------------

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_locomech")
}

fn secs(s: u64) -> Duration {
    Duration::from_secs(s)
}

/// The command line, for messages (long arguments shortened).
fn show(args: &[&str]) -> String {
    let parts: Vec<String> = args
        .iter()
        .map(|a| {
            if a.len() > 400 {
                format!(
                    "{}…({} bytes)",
                    &a[..a.char_indices().nth(40).map_or(a.len(), |(i, _)| i)],
                    a.len()
                )
            } else {
                a.to_string()
            }
        })
        .collect();
    format!("`locomech {}`", parts.join(" "))
}

/// At most `n` bytes of a text, for messages.
fn excerpt(s: &str, n: usize) -> String {
    if s.len() <= n {
        return s.to_string();
    }
    let cut = (0..=n).rev().find(|i| s.is_char_boundary(*i)).unwrap_or(0);
    format!("{}…({} bytes)", &s[..cut], s.len())
}

/// What a finished run printed.
struct Outcome {
    what: String,
    code: Option<i32>,
    stdout: String,
    stderr: String,
    elapsed: Duration,
}

fn reader<R: Read + Send + 'static>(mut r: R) -> JoinHandle<Vec<u8>> {
    std::thread::spawn(move || {
        let mut buf = Vec::new();
        let _ = r.read_to_end(&mut buf);
        buf
    })
}

/// Options of a run besides its arguments.
#[derive(Default)]
struct Opts<'a> {
    dir: Option<&'a Path>,
    env: Vec<(&'a str, &'a str)>,
}

/// Runs the binary with a watchdog: if it has not ended after `timeout` it is killed and the
/// test fails, naming the command.
fn run(args: &[&str], timeout: Duration) -> Outcome {
    run_opts(args, timeout, &Opts::default())
}

fn run_opts(args: &[&str], timeout: Duration, opts: &Opts<'_>) -> Outcome {
    let what = show(args);
    let mut cmd = Command::new(bin());
    cmd.args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    if let Some(d) = opts.dir {
        cmd.current_dir(d);
    }
    for (k, v) in &opts.env {
        cmd.env(k, v);
    }
    let mut child = cmd.spawn().expect("the binary runs");
    let out = reader(child.stdout.take().unwrap());
    let err = reader(child.stderr.take().unwrap());
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            let stderr = String::from_utf8_lossy(&err.join().unwrap()).to_string();
            panic!(
                "{what} did not end within {timeout:?} (killed); stderr: {}",
                excerpt(&stderr, 600)
            );
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    let elapsed = start.elapsed();
    Outcome {
        what,
        code: status.code(),
        stdout: String::from_utf8_lossy(&out.join().unwrap()).to_string(),
        stderr: String::from_utf8_lossy(&err.join().unwrap()).to_string(),
        elapsed,
    }
}

/// Spawns the binary in the background (stdout discarded, stderr collected).
fn spawn(args: &[&str]) -> (Child, JoinHandle<Vec<u8>>) {
    let mut child = Command::new(bin())
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let err = reader(child.stderr.take().unwrap());
    (child, err)
}

/// Waits for a background run with a watchdog; returns its exit code and stderr.
fn finish(mut child: Child, err: JoinHandle<Vec<u8>>, timeout: Duration, what: &str) -> (Option<i32>, String) {
    let start = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return (s.code(), String::from_utf8_lossy(&err.join().unwrap()).to_string());
        }
        if start.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what} did not end within {timeout:?} (killed)");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

// ---------------------------------------------------------------------------------------------
// what a run must look like
// ---------------------------------------------------------------------------------------------

/// Words on stdout that mean a non-finite number was printed.
fn bad_tokens(text: &str) -> Vec<String> {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .filter(|t| matches!(*t, "NaN" | "nan" | "inf" | "Inf" | "Infinity" | "infinity"))
        .map(str::to_string)
        .collect()
}

fn assert_no_panic(o: &Outcome) {
    assert!(
        !o.stderr.contains("panicked") && !o.stderr.contains("RUST_BACKTRACE"),
        "{} panicked: {}",
        o.what,
        excerpt(&o.stderr, 1500)
    );
}

fn assert_no_bad_numbers(o: &Outcome) {
    let bad = bad_tokens(&o.stdout);
    assert!(
        bad.is_empty(),
        "{} printed non-finite numbers {bad:?} on stdout: {}",
        o.what,
        excerpt(&o.stdout, 1500)
    );
}

/// Splits a message into its clauses (at `: `, `; `, ` (` and `)`).
fn clauses(line: &str) -> Vec<String> {
    let mut out = vec![String::new()];
    let mut rest = line;
    while let Some(c) = rest.chars().next() {
        let sep = [": ", "; ", " (", ")"].iter().find(|s| rest.starts_with(**s));
        match sep {
            Some(s) => {
                out.push(String::new());
                rest = &rest[s.len()..];
            }
            None => {
                out.last_mut().unwrap().push(c);
                rest = &rest[c.len_utf8()..];
            }
        }
    }
    out.into_iter()
        .map(|c| c.trim().to_string())
        .filter(|c| c.chars().count() >= 15)
        .collect()
}

/// A message never repeats itself: no clause of 15 or more characters appears twice (or
/// inside another clause).
fn assert_no_repeated_clause(line: &str, what: &str) {
    let body = line.strip_prefix("error: ").unwrap_or(line);
    let cs = clauses(body);
    for (i, a) in cs.iter().enumerate() {
        for (j, b) in cs.iter().enumerate() {
            assert!(
                i == j || !b.contains(a.as_str()),
                "{what}: the message repeats the clause \"{}\": {}",
                excerpt(a, 200),
                excerpt(line, 1000)
            );
        }
    }
}

/// The run failed cleanly: non-zero exit status, one `error: ` line on stderr that does not
/// repeat itself, no panic, no non-finite numbers on stdout. Returns the error line.
fn assert_clean_error(o: &Outcome) -> String {
    assert_no_panic(o);
    assert!(
        matches!(o.code, Some(c) if c != 0),
        "{} should fail with a non-zero exit status, got {:?}; stdout: {} stderr: {}",
        o.what,
        o.code,
        excerpt(&o.stdout, 800),
        excerpt(&o.stderr, 800)
    );
    let err = o.stderr.trim_end_matches('\n');
    assert_eq!(
        err.lines().count(),
        1,
        "{}: stderr is not exactly one line: {}",
        o.what,
        excerpt(err, 1500)
    );
    assert!(err.starts_with("error: "), "{}: {}", o.what, excerpt(err, 1000));
    assert_no_repeated_clause(err, &o.what);
    assert_no_bad_numbers(o);
    if let Ok(v) = serde_json::from_str::<Value>(&o.stdout) {
        assert_finite_json(&v, &o.what);
    }
    err.to_string()
}

/// The run succeeded without printing a non-finite number; every stderr line that reports an
/// error does not repeat itself.
fn assert_ok(o: &Outcome) {
    assert_no_panic(o);
    assert_eq!(
        o.code,
        Some(0),
        "{} should succeed; stderr: {}",
        o.what,
        excerpt(&o.stderr, 1500)
    );
    assert_no_bad_numbers(o);
}

/// The run succeeded and printed one JSON document with only finite numbers.
fn ok_json(o: &Outcome) -> Value {
    assert_ok(o);
    let v: Value = serde_json::from_str(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "{}: stdout is not one JSON document ({e}): {}",
            o.what,
            excerpt(&o.stdout, 800)
        )
    });
    assert_finite_json(&v, &o.what);
    v
}

/// Either finite numbers (exit 0, JSON with only finite numbers) or one clean error line.
fn finite_or_error(o: &Outcome) -> Option<Value> {
    if o.code == Some(0) {
        Some(ok_json(o))
    } else {
        assert_clean_error(o);
        None
    }
}

/// Keys whose value may be `null` (documented as optional). `displacement` only inside a
/// failed batch row (an object with an `error`); the curvature ranges (`neg_dA_*` or their
/// `min`/`max`) only when every grid point is masked.
const NULL_OK: [&str; 4] = ["stokes", "stokes_bracket", "heading", "stopped"];

/// Every `null` in a JSON document where a number belongs, as paths.
fn json_nulls(v: &Value) -> Vec<String> {
    let all_masked = match (v.get("masked").and_then(Value::as_u64), v["grid"]["n"].as_u64()) {
        (Some(m), Some(n)) => m == n * n,
        _ => false,
    };
    let mut bad = Vec::new();
    walk(v, "", all_masked, &mut bad);
    bad
}

fn walk(v: &Value, path: &str, all_masked: bool, bad: &mut Vec<String>) {
    match v {
        Value::Null => bad.push(if path.is_empty() { "(root)".into() } else { path.into() }),
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                walk(x, &format!("{path}[{i}]"), all_masked, bad);
            }
        }
        Value::Object(m) => {
            for (k, x) in m {
                let allowed = NULL_OK.contains(&k.as_str())
                    || (k == "displacement" && m.contains_key("error"))
                    || (all_masked && (k == "min" || k == "max" || k.starts_with("neg_dA")));
                if x.is_null() && allowed {
                    continue;
                }
                walk(x, &format!("{path}.{k}"), all_masked, bad);
            }
        }
        Value::Number(n) if !n.as_f64().is_some_and(f64::is_finite) => bad.push(format!("{path} = {n}")),
        _ => {}
    }
}

fn assert_finite_json(v: &Value, what: &str) {
    let bad = json_nulls(v);
    assert!(
        bad.is_empty(),
        "{what}: JSON has null or non-finite numbers at {:?}",
        &bad[..bad.len().min(10)]
    );
}

/// All numbers of a JSON value (arrays flattened).
fn nums(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(a) => a.iter().flat_map(nums).collect(),
        Value::Number(n) => vec![n.as_f64().unwrap()],
        other => panic!("expected numbers, got {other}"),
    }
}

/// `got ≈ want` entry by entry, relative to the largest entry of `want`.
fn assert_scaled(got: &[f64], want: &[f64], rel: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: {got:?} vs {want:?}");
    let scale = want.iter().fold(0.0f64, |m, w| m.max(w.abs()));
    for (g, w) in got.iter().zip(want) {
        assert!(
            (g - w).abs() <= rel * scale,
            "{what}: got {got:?}, expected {want:?} (relative tolerance {rel:e})"
        );
    }
}

/// Files left in a folder (none if it does not exist).
fn files_in(dir: &Path) -> Vec<String> {
    match std::fs::read_dir(dir) {
        Ok(rd) => {
            let mut v: Vec<String> = rd
                .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
                .collect();
            v.sort();
            v
        }
        Err(_) => Vec::new(),
    }
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The journal of an output file.
fn journal_of(out: &Path) -> PathBuf {
    out.with_file_name(format!("{}.partial", out.file_name().unwrap().to_string_lossy()))
}

/// A batch file of `n` off-singular gaits with Stokes estimates.
fn write_batch(path: &Path, n: usize) {
    let mut csv = String::from("B1,B2,phase,c1,c2\n");
    for k in 0..n {
        let b = 0.1 + 0.2 * (k % 10) as f64 / 10.0;
        csv.push_str(&format!("{b},{},{},0.8,-0.7\n", b * 0.9, 0.3 + 0.001 * k as f64));
    }
    std::fs::write(path, csv).unwrap();
}

// ---------------------------------------------------------------------------------------------
// 1. hangs
// ---------------------------------------------------------------------------------------------

#[test]
fn beanie_stability_with_huge_parameters_ends_promptly() {
    for p in ["m=1e300", "m=1e200", "M=1e300", "B=1e300", "a=1e160"] {
        let o = run(&["beanie", "stability", "--param", p, "--format", "json"], secs(5));
        finite_or_error(&o);
    }
}

// ---------------------------------------------------------------------------------------------
// 2. the frequency only rescales time
// ---------------------------------------------------------------------------------------------

fn gait_displacement(freq: &str, bound: Duration) -> Option<Vec<f64>> {
    let o = run(
        &[
            "snake",
            "gait",
            "--amplitude",
            "1,1",
            "--phase",
            "1",
            "--frequency",
            freq,
            "--format",
            "json",
        ],
        bound,
    );
    finite_or_error(&o).map(|v| nums(&v["displacement"]))
}

#[test]
fn snake_gait_displacement_does_not_depend_on_the_frequency() {
    let reference = gait_displacement("1", secs(10)).expect("the ω = 1 gait runs");
    for w in ["1e16", "1e15", "1e14", "1e-6"] {
        let d = gait_displacement(w, secs(5)).unwrap_or_else(|| panic!("ω = {w} fails, but ω only rescales time"));
        assert_scaled(&d, &reference, 1e-9, &format!("displacement at ω = {w} vs ω = 1"));
    }
}

// ---------------------------------------------------------------------------------------------
// 3. default output times end exactly at t_end
// ---------------------------------------------------------------------------------------------

#[test]
fn beanie_simulate_default_times_end_exactly_at_t_end() {
    // 0.1 + 0.2 = 0.30000000000000004; 12.358 and 21.001 give (100 t) / 100 < t, 0.123 and
    // 3.206 give (100 t) / 100 > t
    for t in [
        "0.123",
        "0.3",
        "0.7",
        "1.1",
        "2.9",
        "12.3",
        "0.30000000000000004",
        "3.206",
        "12.358",
        "21.001",
    ] {
        let o = run(&["beanie", "simulate", "--t-end", t, "--format", "json"], secs(20));
        let v = ok_json(&o);
        let samples = v["samples"].as_array().unwrap();
        let times: Vec<f64> = samples.iter().map(|s| s["t"].as_f64().unwrap()).collect();
        assert_eq!(times[0], 0.0, "{}", o.what);
        assert!(
            times.windows(2).all(|w| w[0] < w[1]),
            "{}: times not increasing",
            o.what
        );
        let t_end: f64 = t.parse().unwrap();
        assert_eq!(
            *times.last().unwrap(),
            t_end,
            "{}: the last sample is not at t_end",
            o.what
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 4. NaN / inf in output with exit status 0
// ---------------------------------------------------------------------------------------------

fn platform_connection(params: &str) -> (Vec<f64>, Vec<f64>) {
    let o = run(
        &[
            "platform",
            "connection",
            "--shape",
            "0.5,-0.3",
            "--param",
            params,
            "--format",
            "json",
        ],
        secs(10),
    );
    let v = ok_json(&o);
    (nums(&v["A_ext"]), nums(&v["dA_ext"]))
}

#[test]
fn platform_connection_with_huge_masses_is_finite_and_depends_on_the_mass_ratio_only() {
    let (a1, da1) = platform_connection("Ml=1,Mp=1");
    let (a, da) = platform_connection("Ml=1e160,Mp=1e160");
    assert_scaled(&a, &a1, 1e-12, "A_ext with Ml = Mp = 1e160 vs Ml = Mp = 1");
    assert_scaled(&da, &da1, 1e-10, "dA_ext with Ml = Mp = 1e160 vs Ml = Mp = 1");
    // A_ext scales with Ml/(3 Ml + Mp): 1/4 at Ml = Mp, 1/3 when Mp/Ml → 0
    let (a, da) = platform_connection("Ml=1e160");
    let want: Vec<f64> = a1.iter().map(|x| x * 4.0 / 3.0).collect();
    let dwant: Vec<f64> = da1.iter().map(|x| x * 4.0 / 3.0).collect();
    assert_scaled(&a, &want, 1e-12, "A_ext with Ml = 1e160 vs 4/3 of Ml = 1");
    assert_scaled(&da, &dwant, 1e-10, "dA_ext with Ml = 1e160 vs 4/3 of Ml = 1");
}

#[test]
fn platform_connection_scales_with_the_link_length() {
    let (a1, da1) = platform_connection("R=1");
    for (r, scale) in [
        ("R=1e155", 1e155),
        ("R=1e150", 1e150),
        ("R=1e100", 1e100),
        ("R=1e20", 1e20),
    ] {
        let (a, da) = platform_connection(r);
        let want: Vec<f64> = a1.iter().map(|x| x * scale).collect();
        let dwant: Vec<f64> = da1.iter().map(|x| x * scale).collect();
        assert_scaled(&a, &want, 1e-12, &format!("A_ext with {r} vs R = 1 scaled"));
        assert_scaled(&da, &dwant, 1e-10, &format!("dA_ext with {r} vs R = 1 scaled"));
    }
}

/// Every cell of a curvature CSV is empty (masked) or a finite number.
fn assert_csv_finite(csv: &str, what: &str) {
    for (i, line) in csv.lines().enumerate().skip(1) {
        for cell in line.split(',') {
            assert!(
                cell.is_empty() || cell.parse::<f64>().is_ok_and(f64::is_finite),
                "{what}: line {} holds '{}': {}",
                i + 1,
                excerpt(cell, 60),
                excerpt(line, 300)
            );
        }
    }
}

#[test]
fn snake_curvature_csv_never_holds_nan_or_inf() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("curv");
    let o = run(
        &[
            "snake",
            "curvature",
            "--grid",
            "21",
            "--param",
            "R=1e300",
            "--out",
            s(&out),
            "--format",
            "json",
        ],
        secs(20),
    );
    ok_json(&o);
    let csv = std::fs::read_to_string(out.join("curvature.csv")).unwrap();
    assert_csv_finite(&csv, &o.what);
}

#[test]
fn beanie_simulate_with_a_huge_initial_velocity_prints_finite_numbers_or_fails() {
    let o = run(
        &[
            "beanie",
            "simulate",
            "--initial",
            "xpd=1e200",
            "--t-end",
            "1",
            "--format",
            "json",
        ],
        secs(10),
    );
    finite_or_error(&o);
}

#[test]
fn beanie_stability_with_a_huge_stiffness_prints_finite_numbers_or_fails() {
    for format in ["json", "table", "csv"] {
        let o = run(
            &["beanie", "stability", "--param", "k=1e300", "--format", format],
            secs(5),
        );
        if format == "json" {
            finite_or_error(&o);
        } else if o.code == Some(0) {
            assert_ok(&o);
        } else {
            assert_clean_error(&o);
        }
    }
}

#[test]
fn a_fully_masked_curvature_grid_prints_no_inf_in_any_format() {
    // both grid points per axis are within 1e-14: every point is (numerically) singular; and
    // R = 1e20 masks every point today
    let dir = tempfile::tempdir().unwrap();
    let cases: [&[&str]; 2] = [
        &["--grid", "2", "--range", "0.3,0.30000000000001"],
        &["--grid", "11", "--param", "R=1e20"],
    ];
    for (k, extra) in cases.iter().enumerate() {
        for format in ["table", "csv", "json"] {
            let out = dir.path().join(format!("c{k}-{format}"));
            let mut args = vec!["snake", "curvature", "--out", s(&out), "--format", format];
            args.extend_from_slice(extra);
            let o = run(&args, secs(20));
            if o.code == Some(0) {
                assert_ok(&o);
                if format == "json" {
                    ok_json(&o);
                }
                assert_csv_finite(&std::fs::read_to_string(out.join("curvature.csv")).unwrap(), &o.what);
            } else {
                assert_clean_error(&o);
                assert!(files_in(&out).is_empty(), "{} left {:?}", o.what, files_in(&out));
            }
        }
    }
}

#[test]
fn a_huge_curvature_range_gives_finite_coordinates_or_leaves_no_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("curv");
    let o = run(
        &[
            "snake",
            "curvature",
            "--range",
            "-1e308,1e308",
            "--grid",
            "11",
            "--out",
            s(&out),
        ],
        secs(20),
    );
    if o.code == Some(0) {
        assert_ok(&o);
        let csv = std::fs::read_to_string(out.join("curvature.csv")).unwrap();
        assert_csv_finite(&csv, &o.what);
        for line in csv.lines().skip(1) {
            let mut cells = line.split(',');
            for _ in 0..2 {
                assert!(cells.next().is_some_and(|c| !c.is_empty()), "{}: {line}", o.what);
            }
        }
    } else {
        assert_clean_error(&o);
        assert!(
            files_in(&out).is_empty(),
            "{} failed but left {:?}",
            o.what,
            files_in(&out)
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 5. concurrent runs on one journal
// ---------------------------------------------------------------------------------------------

/// Runs `args` (which write `out`) in the background and, while it runs, the same command
/// again (plainly, then with `--resume`): the second must be refused promptly naming the first
/// run's pid; the first must finish with `out` identical to `reference`.
fn concurrent_runs_are_refused(args: &[&str], out: &Path, reference: &[u8]) {
    let journal = journal_of(out);
    for second_extra in [&[][..], &["--resume"][..]] {
        let _ = std::fs::remove_file(out);
        let _ = std::fs::remove_file(&journal);
        let (mut first, first_err) = spawn(args);
        let pid = first.id();
        let start = Instant::now();
        while !journal.exists() {
            if first.try_wait().unwrap().is_some() {
                panic!("{}: the first run ended before its journal appeared", show(args));
            }
            if start.elapsed() > secs(20) {
                let _ = first.kill();
                let _ = first.wait();
                panic!("{}: no journal after 20 s", show(args));
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        // give the first run time to take whatever lock it takes after creating its journal
        std::thread::sleep(Duration::from_millis(100));
        assert!(
            first.try_wait().unwrap().is_none(),
            "{}: the first run finished too fast for the test",
            show(args)
        );
        let mut second_args = args.to_vec();
        second_args.extend_from_slice(second_extra);
        let second = run(&second_args, secs(10));
        let still_running = first.try_wait().unwrap().is_none();
        let (code, err) = finish(first, first_err, secs(120), &show(args));
        assert_eq!(code, Some(0), "{}: the first run failed: {err}", show(args));
        let msg = assert_clean_error(&second);
        assert!(
            second.elapsed < secs(5),
            "{}: refused only after {:?}",
            second.what,
            second.elapsed
        );
        assert!(
            msg.contains("pid") && msg.contains(&pid.to_string()),
            "{}: the refusal must name the running process (pid {pid}): {msg}",
            second.what
        );
        assert!(still_running, "the first run ended while the second ran: inconclusive");
        assert_eq!(
            std::fs::read(out).unwrap(),
            reference,
            "{}: output differs from an uninterrupted run",
            show(args)
        );
        assert!(!journal.exists(), "journal left behind");
    }
}

#[test]
fn a_second_sweep_on_the_same_output_is_refused_while_the_first_runs() {
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("ref.csv");
    let sweep = |out: &Path| -> Vec<String> {
        [
            "beanie",
            "sweep",
            "--frequencies",
            "0.3:2.0:40",
            "--t-end",
            "2000",
            "--out",
            s(out),
            "--format",
            "csv",
        ]
        .iter()
        .map(|x| x.to_string())
        .collect()
    };
    let r = sweep(&reference);
    assert_ok(&run(&r.iter().map(String::as_str).collect::<Vec<_>>(), secs(120)));
    let reference = std::fs::read(&reference).unwrap();
    let out = dir.path().join("F.csv");
    let a = sweep(&out);
    concurrent_runs_are_refused(&a.iter().map(String::as_str).collect::<Vec<_>>(), &out, &reference);
}

#[test]
fn a_second_gait_batch_on_the_same_output_is_refused_while_the_first_runs() {
    let dir = tempfile::tempdir().unwrap();
    let batch = dir.path().join("b.csv");
    write_batch(&batch, 600);
    let reference = dir.path().join("ref.json");
    let args = |out: &Path| -> Vec<String> {
        [
            "snake",
            "gait",
            "--batch",
            s(&batch),
            "--out",
            s(out),
            "--format",
            "json",
        ]
        .iter()
        .map(|x| x.to_string())
        .collect()
    };
    let r = args(&reference);
    assert_ok(&run(&r.iter().map(String::as_str).collect::<Vec<_>>(), secs(120)));
    let reference = std::fs::read(&reference).unwrap();
    let out = dir.path().join("OUT.json");
    let a = args(&out);
    concurrent_runs_are_refused(&a.iter().map(String::as_str).collect::<Vec<_>>(), &out, &reference);
}

// ---------------------------------------------------------------------------------------------
// 6. memory (heavy, gated)
// ---------------------------------------------------------------------------------------------

/// Peak RSS allowed per run.
const MEMORY_LIMIT_KIB: i64 = 500_000_000 / 1024;
/// A run is killed beyond this RSS (to protect the machine); it then fails the limit.
const MEMORY_KILL_KIB: u64 = 1_500_000;

/// What a measured run did.
struct Measured {
    what: String,
    code: Option<i32>,
    stderr: String,
    stdout_bytes: u64,
    peak_kib: i64,
    elapsed: Duration,
    killed: Option<String>,
}

fn rss_kib(pid: u32) -> u64 {
    std::fs::read_to_string(format!("/proc/{pid}/status"))
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1).and_then(|v| v.parse().ok()))
        })
        .unwrap_or(0)
}

/// Runs the binary, discarding (and counting) its stdout; measures its peak RSS with `wait4`.
fn measure(args: &[&str], timeout: Duration) -> Measured {
    let mut child = Command::new(bin())
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let pid = child.id();
    let mut stdout = child.stdout.take().unwrap();
    let counter = std::thread::spawn(move || {
        let mut buf = vec![0u8; 1 << 16];
        let mut n = 0u64;
        while let Ok(k) = stdout.read(&mut buf) {
            if k == 0 {
                break;
            }
            n += k as u64;
        }
        n
    });
    let err = reader(child.stderr.take().unwrap());
    let start = Instant::now();
    let mut killed = None;
    let (status, usage) = loop {
        let mut status = 0;
        // SAFETY: rusage is plain data; wait4 fills it for our own child.
        let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
        // SAFETY: waiting for our own child, which no one else reaps.
        let r = unsafe { libc::wait4(pid as libc::pid_t, &mut status, libc::WNOHANG, &mut usage) };
        if r == pid as libc::pid_t {
            break (status, usage);
        }
        assert!(r == 0, "wait4 failed");
        if killed.is_none() {
            let rss = rss_kib(pid);
            if start.elapsed() > timeout {
                killed = Some(format!("killed after {timeout:?}"));
            } else if rss > MEMORY_KILL_KIB {
                killed = Some(format!("killed at RSS {} MB", rss / 1000));
            }
            if killed.is_some() {
                // SAFETY: the child has not been reaped, so the pid is still ours.
                unsafe { libc::kill(pid as libc::pid_t, libc::SIGKILL) };
            }
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let elapsed = start.elapsed();
    drop(child); // already reaped by wait4
    let code = if libc::WIFEXITED(status) {
        Some(libc::WEXITSTATUS(status))
    } else {
        None
    };
    Measured {
        what: show(args),
        code,
        stderr: String::from_utf8_lossy(&err.join().unwrap()).to_string(),
        stdout_bytes: counter.join().unwrap(),
        peak_kib: usage.ru_maxrss,
        elapsed,
        killed,
    }
}

#[test]
fn memory_stays_bounded_on_huge_inputs_and_outputs() {
    if !crate::common::full_tests("memory test") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let batch = dir.path().join("million.csv");
    {
        use std::io::Write as _;
        let mut w = std::io::BufWriter::new(std::fs::File::create(&batch).unwrap());
        writeln!(w, "B1,B2,phase,c1,c2").unwrap();
        // small centred B1 = B2 gaits (cheap: removable crossings, no area integral)
        for k in 0..1_000_000u32 {
            let b = 0.1 + f64::from(k % 1000) * 1e-5;
            let phase = if k % 2 == 0 { 1.0 } else { 1.5 };
            writeln!(w, "{b},{b},{phase},0,0").unwrap();
        }
    }
    let curv = dir.path().join("curv");
    // the drive reaches t = 1e6 (10^7 samples); with --amplitude 1e-4 --frequency 1e-3 it
    // stops near a singular shape at t ≈ 1491 and prints only 15,000 samples
    // (command, must succeed, time bound)
    let cases: Vec<(Vec<&str>, bool, u64)> = vec![
        (vec!["snake", "gait", "--batch", "/dev/zero"], false, 10),
        (
            vec!["snake", "curvature", "--grid", "4001", "--out", s(&curv)],
            true,
            600,
        ),
        (
            vec![
                "platform",
                "drive",
                "--shape0",
                "-0.6,-0.15",
                "--amplitude",
                "1e-6",
                "--frequency",
                "0.1",
                "--phase",
                "1.57",
                "--t-end",
                "1e6",
                "--dt",
                "0.1",
                "--format",
                "json",
            ],
            true,
            600,
        ),
        (
            vec!["snake", "gait", "--batch", s(&batch), "--format", "json"],
            true,
            600,
        ),
        (
            vec![
                "platform",
                "inputs",
                "--amplitude",
                "0.3,0.3",
                "--phase",
                "1",
                "--center",
                "0.6,-0.6",
                "--samples",
                "1000000",
                "--format",
                "json",
            ],
            true,
            600,
        ),
    ];
    let mut report = Vec::new();
    let mut failures = Vec::new();
    for (args, must_succeed, bound) in &cases {
        let m = measure(args, secs(*bound));
        let line = format!(
            "{}: peak RSS {:.1} MB, exit {:?}, {} bytes on stdout, {:.1} s{}",
            m.what,
            m.peak_kib as f64 * 1024.0 / 1e6,
            m.code,
            m.stdout_bytes,
            m.elapsed.as_secs_f64(),
            m.killed.as_deref().map(|k| format!(" ({k})")).unwrap_or_default()
        );
        eprintln!("{line}");
        let err = m.stderr.trim_end();
        let mut problems = Vec::new();
        if m.peak_kib >= MEMORY_LIMIT_KIB {
            problems.push("peak RSS over 500 MB".to_string());
        }
        if m.killed.is_some() {
            problems.push("killed".to_string());
        }
        if err.contains("panicked") {
            problems.push(format!("panicked: {}", excerpt(err, 300)));
        }
        if *must_succeed && m.code != Some(0) {
            problems.push(format!("failed: {}", excerpt(err, 300)));
        }
        if !*must_succeed && (m.code == Some(0) || err.lines().count() != 1 || !err.starts_with("error: ")) {
            problems.push(format!("must fail with one error line: {}", excerpt(err, 300)));
        }
        if !problems.is_empty() {
            failures.push(format!("{line}: {}", problems.join("; ")));
        }
        report.push(line);
    }
    assert!(
        failures.is_empty(),
        "memory limits (500 MB):\n{}\nall measurements:\n{}",
        failures.join("\n"),
        report.join("\n")
    );
}

// ---------------------------------------------------------------------------------------------
// 7. --out never replaces special files, inputs or stdout
// ---------------------------------------------------------------------------------------------

fn mkfifo(path: &Path) {
    let st = Command::new("mkfifo").arg(path).status().expect("mkfifo runs");
    assert!(st.success(), "mkfifo {}", path.display());
}

fn is_fifo(path: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_fifo())
}

/// The commands writing `--out`: (name, arguments before `--out`).
fn out_commands(batch: &Path) -> Vec<(&'static str, Vec<String>)> {
    vec![
        (
            "snake gait --batch",
            ["snake", "gait", "--batch", s(batch)]
                .iter()
                .map(|x| x.to_string())
                .collect(),
        ),
        (
            "beanie sweep",
            ["beanie", "sweep", "--frequencies", "0.5:1.5:3", "--t-end", "50"]
                .iter()
                .map(|x| x.to_string())
                .collect(),
        ),
    ]
}

fn with_out(base: &[String], out: &str) -> Vec<String> {
    let mut v = base.to_vec();
    v.push("--out".into());
    v.push(out.into());
    v
}

fn run_strings(args: &[String], timeout: Duration, opts: &Opts<'_>) -> Outcome {
    run_opts(&args.iter().map(String::as_str).collect::<Vec<_>>(), timeout, opts)
}

#[test]
fn out_refuses_a_fifo_or_a_device_and_leaves_it_alone() {
    let inputs = tempfile::tempdir().unwrap();
    let batch = inputs.path().join("b.csv");
    std::fs::write(&batch, "B1,B2,phase,c1,c2\n0.1,0.1,1.0,0.6,-0.6\n").unwrap();
    for (name, base) in out_commands(&batch) {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("fifo");
        mkfifo(&fifo);
        let o = run_strings(&with_out(&base, s(&fifo)), secs(10), &Opts::default());
        assert_clean_error(&o);
        assert!(is_fifo(&fifo), "{name}: --out replaced the FIFO {}", fifo.display());
        assert_eq!(files_in(dir.path()), ["fifo"], "{name}: stray files");
        // a device, through a symlink in the temporary folder (replacing it would only
        // replace the link, never the device)
        let link = dir.path().join("full");
        std::os::unix::fs::symlink("/dev/full", &link).unwrap();
        let o = run_strings(&with_out(&base, s(&link)), secs(10), &Opts::default());
        assert_clean_error(&o);
        assert_eq!(
            std::fs::read_link(&link).ok().as_deref(),
            Some(Path::new("/dev/full")),
            "{name}: --out replaced the symlink to /dev/full"
        );
        assert_eq!(files_in(dir.path()), ["fifo", "full"], "{name}: stray files");
    }
}

#[test]
fn out_refuses_to_overwrite_the_batch_input() {
    let dir = tempfile::tempdir().unwrap();
    let batch = dir.path().join("b.csv");
    let content = "B1,B2,phase,c1,c2\n0.1,0.1,1.0,0.6,-0.6\n";
    std::fs::write(&batch, content).unwrap();
    let o = run(&["snake", "gait", "--batch", s(&batch), "--out", s(&batch)], secs(10));
    assert_clean_error(&o);
    assert_eq!(
        std::fs::read_to_string(&batch).unwrap(),
        content,
        "the input was changed"
    );
    assert_eq!(files_in(dir.path()), ["b.csv"], "stray files");
    // the same file under another name
    let o = run(
        &[
            "snake",
            "gait",
            "--batch",
            s(&batch),
            "--out",
            &format!("{}/./b.csv", s(dir.path())),
        ],
        secs(10),
    );
    assert_clean_error(&o);
    assert_eq!(
        std::fs::read_to_string(&batch).unwrap(),
        content,
        "the input was changed"
    );
}

#[test]
fn out_refuses_stdout() {
    let inputs = tempfile::tempdir().unwrap();
    let batch = inputs.path().join("b.csv");
    std::fs::write(&batch, "B1,B2,phase,c1,c2\n0.1,0.1,1.0,0.6,-0.6\n").unwrap();
    let mentions_stdout = |m: &str| m.contains("stdout") || m.contains("standard output");
    for (name, base) in out_commands(&batch) {
        // the literal `-`, run in an empty folder
        let cwd = tempfile::tempdir().unwrap();
        let o = run_strings(
            &with_out(&base, "-"),
            secs(10),
            &Opts {
                dir: Some(cwd.path()),
                ..Opts::default()
            },
        );
        let msg = assert_clean_error(&o);
        assert!(
            mentions_stdout(&msg),
            "{name}: --out - must be refused naming stdout: {msg}"
        );
        assert!(
            files_in(cwd.path()).is_empty(),
            "{name}: left {:?}",
            files_in(cwd.path())
        );
        // the kernel's name of the process's stdout (/dev/stdout links there); nothing can be
        // created in /proc, so this is safe even for a binary that would replace the target
        let o = run_strings(&with_out(&base, "/proc/self/fd/1"), secs(10), &Opts::default());
        let msg = assert_clean_error(&o);
        assert!(
            mentions_stdout(&msg),
            "{name}: --out /proc/self/fd/1 must be refused naming stdout: {msg}"
        );
        // a symlink to /dev/stdout in a temporary folder (replacing it would only replace the link)
        let dir = tempfile::tempdir().unwrap();
        let link = dir.path().join("result.csv");
        std::os::unix::fs::symlink("/dev/stdout", &link).unwrap();
        let o = run_strings(&with_out(&base, s(&link)), secs(10), &Opts::default());
        assert_clean_error(&o);
        assert_eq!(
            std::fs::read_link(&link).ok().as_deref(),
            Some(Path::new("/dev/stdout")),
            "{name}: --out replaced the symlink to /dev/stdout"
        );
        assert_eq!(files_in(dir.path()), ["result.csv"], "{name}: stray files");
    }
}

// ---------------------------------------------------------------------------------------------
// 8. false stop reasons
// ---------------------------------------------------------------------------------------------

#[test]
fn platform_drive_with_extreme_inputs_fails_promptly_without_blaming_a_singular_shape() {
    let cases: [&[&str]; 4] = [
        &["--amplitude", "0.0005", "--frequency", "1e308", "--t-end", "100"],
        &[
            "--amplitude",
            "0.0005",
            "--frequency",
            "1",
            "--phase-rate",
            "1e308",
            "--t-end",
            "100",
        ],
        &["--amplitude", "1e308", "--frequency", "1", "--t-end", "100"],
        &[
            "--amplitude",
            "1e-9",
            "--frequency",
            "1e6",
            "--t-end",
            "1e6",
            "--dt",
            "1",
        ],
    ];
    for extra in cases {
        let mut args = vec!["platform", "drive", "--shape0", "-0.6,-0.15", "--phase", "1.57"];
        args.extend_from_slice(extra);
        let o = run(&args, secs(5));
        let msg = assert_clean_error(&o);
        assert!(!msg.contains("singular"), "{}: blames a singular shape: {msg}", o.what);
    }
}

// ---------------------------------------------------------------------------------------------
// 9. slow failures
// ---------------------------------------------------------------------------------------------

#[test]
fn a_sweep_with_a_huge_amplitude_ends_within_10_s() {
    let o = run(
        &[
            "beanie",
            "sweep",
            "--frequencies",
            "0.5:1.5:4",
            "--t-end",
            "300",
            "--amplitude",
            "1e10",
            "--format",
            "json",
        ],
        secs(10),
    );
    finite_or_error(&o);
}

#[test]
fn a_long_fast_spinning_simulation_ends_within_10_s() {
    let o = run(
        &[
            "beanie",
            "simulate",
            "--t-end",
            "1e6",
            "--initial",
            "phid=1e3",
            "--format",
            "json",
        ],
        secs(10),
    );
    finite_or_error(&o);
}

// ---------------------------------------------------------------------------------------------
// 10. singularity tests independent of scale
// ---------------------------------------------------------------------------------------------

fn snake_a(r: &str) -> Vec<Vec<f64>> {
    let o = run(
        &[
            "snake",
            "connection",
            "--shape",
            "0.5,-0.5",
            "--param",
            r,
            "--format",
            "json",
        ],
        secs(10),
    );
    let v = ok_json(&o);
    v["A"].as_array().unwrap().iter().map(nums).collect()
}

#[test]
fn snake_connection_of_a_tiny_robot_is_the_scaled_connection() {
    let a1 = snake_a("R=1");
    for (r, scale) in [("R=1e-150", 1e-150), ("R=1e20", 1e20)] {
        let a = snake_a(r);
        let xy: Vec<f64> = a[..2].concat();
        let want: Vec<f64> = a1[..2].concat().iter().map(|x| x * scale).collect();
        assert_scaled(&xy, &want, 1e-12, &format!("A's x, y rows with {r}"));
        assert_scaled(&a[2], &a1[2], 1e-12, &format!("A's θ row with {r}"));
    }
}

#[test]
fn snake_curvature_masks_the_same_points_at_every_scale() {
    let dir = tempfile::tempdir().unwrap();
    let masked = |r: &str| {
        let out = dir.path().join(r);
        let o = run(
            &[
                "snake",
                "curvature",
                "--grid",
                "11",
                "--param",
                r,
                "--out",
                s(&out),
                "--format",
                "json",
            ],
            secs(20),
        );
        ok_json(&o)["masked"].as_u64().unwrap()
    };
    let reference = masked("R=1");
    assert_eq!(reference, 11, "the diagonal of the grid");
    for r in ["R=1e20", "R=1e300"] {
        assert_eq!(masked(r), reference, "masked points with {r} vs R = 1");
    }
}

// ---------------------------------------------------------------------------------------------
// 11. small gaits
// ---------------------------------------------------------------------------------------------

#[test]
fn small_gaits_match_their_stokes_estimate() {
    // the relative difference of g(T) and ∬(−dA + [A1, A2]) is O(B) (≈ 0.22 B here)
    for (b, tol) in [("1e-10", 1e-3), ("1e-6", 1e-6)] {
        let amp = format!("{b},{b}");
        let o = run(
            &[
                "snake",
                "gait",
                "--amplitude",
                &amp,
                "--phase",
                "1",
                "--center",
                "0.5,-0.5",
                "--format",
                "json",
            ],
            secs(10),
        );
        let v = ok_json(&o);
        let x = v["displacement"][0].as_f64().unwrap();
        let sb = v["stokes_bracket"][0]
            .as_f64()
            .expect("a Stokes estimate off the singular set");
        let rel = (x - sb).abs() / sb.abs();
        assert!(
            rel < tol,
            "{}: displacement x = {x:e}, stokes_bracket x = {sb:e}: relative difference {rel:e} ≥ {tol:e}",
            o.what
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 12. journal repair
// ---------------------------------------------------------------------------------------------

fn repair_sweep(out: &Path) -> Vec<String> {
    [
        "beanie",
        "sweep",
        "--frequencies",
        "0.3:2.0:60",
        "--t-end",
        "1000",
        "--out",
        s(out),
        "--format",
        "csv",
    ]
    .iter()
    .map(|x| x.to_string())
    .collect()
}

/// Kills the sweep into `out` once its journal holds at least `lines` entries and no output
/// exists; returns the journal's path.
fn interrupted_sweep(out: &Path, lines: usize) -> PathBuf {
    let journal = journal_of(out);
    let args = repair_sweep(out);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    for _ in 0..5 {
        let _ = std::fs::remove_file(out);
        let _ = std::fs::remove_file(&journal);
        let (mut child, _err) = spawn(&args);
        let start = Instant::now();
        loop {
            let n = std::fs::read(&journal)
                .map(|b| b.iter().filter(|c| **c == b'\n').count())
                .unwrap_or(0);
            if n > lines || child.try_wait().unwrap().is_some() || start.elapsed() > secs(30) {
                break;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        let _ = child.kill();
        let _ = child.wait();
        if journal.exists() && !out.exists() {
            return journal;
        }
    }
    panic!("no kill interrupted the sweep into {}", out.display());
}

/// Resumes the sweep into `out`, reading its journal while it runs; returns whether a NUL byte
/// was ever seen in the journal.
fn resume_watching_for_nul(out: &Path) -> bool {
    let journal = journal_of(out);
    let mut args = repair_sweep(out);
    args.push("--resume".into());
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (mut child, err) = spawn(&args);
    let mut nul = false;
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() && start.elapsed() < secs(60) {
        if let Ok(b) = std::fs::read(&journal) {
            nul |= b.contains(&0);
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let (code, err) = finish(child, err, secs(60), &show(&args));
    assert_eq!(code, Some(0), "{}: {err}", show(&args));
    nul
}

#[test]
fn a_journal_line_with_invalid_utf8_is_repaired_without_nul_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("full.csv");
    assert_ok(&run_strings(&repair_sweep(&full), secs(120), &Opts::default()));
    let reference = std::fs::read(&full).unwrap();
    let out = dir.path().join("part.csv");
    let journal = interrupted_sweep(&out, 3);
    let mut bytes = std::fs::read(&journal).unwrap();
    // the first entry after the header: one byte of its payload becomes 0xFF
    let first_nl = bytes.iter().position(|b| *b == b'\n').unwrap();
    let key = b"\"mean_J_LT\":";
    let at = bytes[first_nl..]
        .windows(key.len())
        .position(|w| w == key)
        .expect("a journal entry")
        + first_nl
        + key.len();
    bytes[at] = 0xFF;
    std::fs::write(&journal, &bytes).unwrap();
    let nul = resume_watching_for_nul(&out);
    let result = std::fs::read(&out).unwrap();
    assert!(!result.contains(&0), "the output holds NUL bytes");
    assert!(!nul, "the resumed journal held NUL bytes");
    assert_eq!(
        result, reference,
        "the resumed output differs from an uninterrupted run"
    );
    assert!(!journal.exists(), "journal left behind");
}

#[test]
fn a_hand_edited_journal_entry_does_not_reach_the_output() {
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("full.csv");
    assert_ok(&run_strings(&repair_sweep(&full), secs(120), &Opts::default()));
    let reference = std::fs::read(&full).unwrap();
    let out = dir.path().join("part.csv");
    let journal = interrupted_sweep(&out, 3);
    let text = String::from_utf8(std::fs::read(&journal).unwrap()).unwrap();
    let mut lines: Vec<String> = text.split_inclusive('\n').map(str::to_string).collect();
    // entry 2 (the third line): its frequency becomes 99
    let line = &lines[2];
    let start = line.find("\"omega\":").expect("an omega") + "\"omega\":".len();
    let end = start + line[start..].find(',').unwrap();
    lines[2] = format!("{}99{}", &line[..start], &line[end..]);
    std::fs::write(&journal, lines.concat()).unwrap();
    let mut args = repair_sweep(&out);
    args.push("--resume".into());
    let o = run_strings(&args, secs(60), &Opts::default());
    assert_ok(&o);
    let result = std::fs::read_to_string(&out).unwrap();
    assert!(
        !result.contains("\n99,"),
        "the edited entry reached the output:\n{result}"
    );
    assert_eq!(
        result.as_bytes(),
        reference,
        "the resumed output differs from an uninterrupted run"
    );
}

// ---------------------------------------------------------------------------------------------
// 14. smaller defects
// ---------------------------------------------------------------------------------------------

#[test]
fn out_with_a_trailing_slash_leaves_nothing_in_the_current_folder() {
    let inputs = tempfile::tempdir().unwrap();
    let batch = inputs.path().join("b.csv");
    std::fs::write(&batch, "B1,B2,phase,c1,c2\n0.1,0.1,1.0,0.6,-0.6\n").unwrap();
    let cwd = tempfile::tempdir().unwrap();
    let o = run_opts(
        &["snake", "gait", "--batch", s(&batch), "--out", "x/"],
        secs(10),
        &Opts {
            dir: Some(cwd.path()),
            ..Opts::default()
        },
    );
    assert_clean_error(&o);
    assert!(
        files_in(cwd.path()).is_empty(),
        "{} left {:?} in the current folder",
        o.what,
        files_in(cwd.path())
    );
}

#[test]
fn error_messages_do_not_repeat_themselves() {
    // each of these reads "A: A" (or "A: A: A") today; a run that succeeds is fine too
    let cases: [&[&str]; 5] = [
        &["snake", "gait", "--amplitude", "1e300,1e300", "--phase", "1"],
        &["beanie", "simulate", "--t-end", "1", "--param", "m=1e-300"],
        &["platform", "inputs", "--amplitude", "1e300,1e300", "--phase", "1"],
        &[
            "platform",
            "harmonic-balance",
            "--amplitude",
            "1e300,1e300",
            "--phase",
            "1",
        ],
        &[
            "beanie",
            "sweep",
            "--frequencies",
            "1:2:2",
            "--t-end",
            "20",
            "--amplitude",
            "1e300",
        ],
    ];
    for args in cases {
        let o = run(args, secs(10));
        if o.code == Some(0) {
            assert_ok(&o);
        } else {
            assert_clean_error(&o);
        }
    }
}

/// Tokens (split at white space, commas and parentheses) longer than 40 characters.
fn long_tokens(text: &str) -> Vec<String> {
    text.split(|c: char| c.is_whitespace() || c == ',' || c == '(' || c == ')')
        .filter(|t| t.chars().count() > 40)
        .map(|t| excerpt(t, 60))
        .collect()
}

#[test]
fn tiny_and_huge_numbers_are_not_printed_as_hundreds_of_digits() {
    for format in ["csv", "table"] {
        let o = run(
            &["snake", "connection", "--shape", "1e-300,0.5", "--format", format],
            secs(10),
        );
        assert_ok(&o);
        let long = long_tokens(&o.stdout);
        assert!(long.is_empty(), "{}: tokens over 40 characters: {long:?}", o.what);
    }
    // in an error message
    let o = run(
        &[
            "platform",
            "harmonic-balance",
            "--amplitude",
            "1e300,1e300",
            "--phase",
            "1",
        ],
        secs(10),
    );
    let long = long_tokens(&o.stderr);
    assert!(long.is_empty(), "{}: tokens over 40 characters: {long:?}", o.what);
    // in a data file
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("curv");
    let o = run(
        &[
            "snake",
            "curvature",
            "--grid",
            "5",
            "--param",
            "R=1e300",
            "--out",
            s(&out),
        ],
        secs(20),
    );
    assert_ok(&o);
    let long = long_tokens(&std::fs::read_to_string(out.join("curvature.csv")).unwrap());
    assert!(
        long.is_empty(),
        "{}: curvature.csv has tokens over 40 characters: {long:?}",
        o.what
    );
}

#[test]
fn a_huge_bad_batch_cell_is_not_echoed_in_full() {
    let dir = tempfile::tempdir().unwrap();
    let batch = dir.path().join("big.csv");
    std::fs::write(
        &batch,
        format!("B1,B2,phase,c1,c2\n{},1,1,0,0\n", "x".repeat(10_000_000)),
    )
    .unwrap();
    let o = run(&["snake", "gait", "--batch", s(&batch)], secs(20));
    let msg = assert_clean_error(&o);
    assert!(msg.len() < 1000, "{}: a {}-byte error line", o.what, msg.len());
    assert!(msg.contains("big.csv"), "{}: {}", o.what, excerpt(&msg, 300));
}

#[test]
fn batch_errors_report_physical_line_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "blank.csv",
            "B1,B2,phase,c1,c2\n0.1,0.1,1,0.6,-0.6\n\n0.1,0.1,abc,0.6,-0.6\n",
        ),
        (
            "quoted.csv",
            "B1,B2,phase,c1,c2\n\"0.1\n\",0.1,1,0.6,-0.6\n0.1,0.1,abc,0.6,-0.6\n",
        ),
    ];
    for (name, content) in cases {
        let batch = dir.path().join(name);
        std::fs::write(&batch, content).unwrap();
        let o = run(&["snake", "gait", "--batch", s(&batch)], secs(10));
        let msg = assert_clean_error(&o);
        assert!(
            msg.contains("line 4") && !msg.contains("line 3"),
            "{}: the bad cell is on line 4: {msg}",
            o.what
        );
    }
}

#[test]
fn a_double_crossing_of_the_singular_set_is_not_called_a_touch() {
    // α1 − α2 = −δ + K sin(…) with K = 2 B sin(φ/2): δ = K (1 − 1e-3) crosses α1 = α2 twice,
    // 0.09 rad of phase apart, reaching 1e-4 rad beyond it
    let (b, phi) = (0.1f64, 1.0f64);
    let k = 2.0 * b * (phi / 2.0).sin();
    for c2 in [0.5 + k * (1.0 - 1e-3), 0.5 - k * (1.0 - 1e-3)] {
        let center = format!("0.5,{c2}");
        let o = run(
            &[
                "snake",
                "gait",
                "--amplitude",
                "0.1,0.1",
                "--phase",
                "1",
                "--center",
                &center,
            ],
            secs(10),
        );
        let msg = assert_clean_error(&o);
        assert!(
            !msg.contains("without crossing") && !msg.contains("touches"),
            "{}: the gait crosses the singular set twice: {msg}",
            o.what
        );
        assert!(msg.contains("cross"), "{}: {msg}", o.what);
    }
}

#[test]
fn a_batch_that_is_a_folder_is_named_in_the_error() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(&["snake", "gait", "--batch", s(dir.path())], secs(10));
    let msg = assert_clean_error(&o);
    assert!(msg.contains(s(dir.path())), "{}: {msg}", o.what);
}

#[test]
fn a_tiny_frequency_gives_the_same_gait_or_a_clear_error() {
    let reference = gait_displacement("1", secs(10)).expect("the ω = 1 gait runs");
    let o = run(
        &[
            "snake",
            "gait",
            "--amplitude",
            "1,1",
            "--phase",
            "1",
            "--frequency",
            "1e-308",
            "--format",
            "json",
        ],
        secs(10),
    );
    match finite_or_error(&o) {
        Some(v) => assert_scaled(&nums(&v["displacement"]), &reference, 1e-9, &o.what),
        None => {
            assert!(!o.stderr.contains("NaN"), "{}: {}", o.what, o.stderr.trim());
            assert!(o.stderr.contains("frequency"), "{}: {}", o.what, o.stderr.trim());
        }
    }
}

#[test]
fn reproduce_survives_a_corrupt_caption_of_another_figure() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("momentumplot")).unwrap();
    std::fs::write(dir.path().join("momentumplot/caption.json"), "garbage{\u{1}").unwrap();
    let o = run(&["reproduce", "--only", "TL-ED", "--out", s(dir.path())], secs(120));
    assert_ok(&o);
    let index = std::fs::read_to_string(dir.path().join("index.html")).unwrap();
    assert!(index.contains("TL-ED/TL-ED.png"), "index.html lacks TL-ED");
}

#[test]
fn a_duplicate_batch_column_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let batch = dir.path().join("dup.csv");
    std::fs::write(&batch, "B1,B2,phase,c1,c2,B1\n0.1,0.1,1,0.6,-0.6,0.2\n").unwrap();
    let o = run(&["snake", "gait", "--batch", s(&batch)], secs(10));
    let msg = assert_clean_error(&o);
    assert!(msg.contains("B1"), "{}: {msg}", o.what);
}

#[test]
fn no_subcommand_is_an_error() {
    let o = run(&[], secs(10));
    assert_no_panic(&o);
    assert!(
        matches!(o.code, Some(c) if c != 0),
        "`locomech` without a command exits with {:?}",
        o.code
    );
}

#[test]
fn extreme_but_valid_beanies_are_never_reported_unstable() {
    for args in [
        &["--phi0", "1e200"][..],
        &["--param", "k=1e-300"],
        &["--param", "B=1e300"],
        &["--param", "C=1e300"],
    ] {
        for format in ["table", "json"] {
            let mut a = vec!["beanie", "stability", "--format", format];
            a.extend_from_slice(args);
            let o = run(&a, secs(5));
            if format == "json" {
                if let Some(v) = finite_or_error(&o) {
                    assert_eq!(v["routh_hurwitz"], true, "{}: the theorem proves stability", o.what);
                }
            } else if o.code == Some(0) {
                assert_ok(&o);
                assert!(!o.stdout.contains("not stable"), "{}: {}", o.what, o.stdout);
            } else {
                assert_clean_error(&o);
            }
        }
    }
}

#[test]
fn a_long_output_file_name_works() {
    let dir = tempfile::tempdir().unwrap();
    let name = format!("{}.csv", "a".repeat(240));
    let out = dir.path().join(&name);
    let o = run(
        &[
            "beanie",
            "sweep",
            "--frequencies",
            "0.5:1.5:3",
            "--t-end",
            "50",
            "--out",
            s(&out),
        ],
        secs(30),
    );
    assert_ok(&o);
    assert!(std::fs::read_to_string(&out).unwrap().starts_with("omega,"));
    assert_eq!(files_in(dir.path()), [name]);
}

#[test]
fn a_huge_thread_count_does_not_stall_a_sweep() {
    let o = run_opts(
        &["beanie", "sweep", "--frequencies", "0.5:1.5:4", "--t-end", "50"],
        secs(20),
        &Opts {
            env: vec![("RAYON_NUM_THREADS", "100000")],
            ..Opts::default()
        },
    );
    assert_ok(&o);
}

// ---------------------------------------------------------------------------------------------
// property test: random finite parameters for every command
// ---------------------------------------------------------------------------------------------

/// SplitMix64: a small seeded generator (reproducible draws without shrinking reruns).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn coin(&mut self) -> bool {
        self.next() & 1 == 1
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    /// Log-uniform in [1e-12, 1e12].
    fn mag(&mut self) -> f64 {
        10f64.powf(-12.0 + 24.0 * self.unit())
    }
    /// A log-uniform magnitude with a random sign.
    fn signed(&mut self) -> f64 {
        if self.coin() { self.mag() } else { -self.mag() }
    }
    /// Log-uniform in [1e-12, hi].
    fn upto(&mut self, hi: f64) -> f64 {
        let top = hi.log10();
        10f64.powf(-12.0 + (top + 12.0) * self.unit())
    }
}

/// `NAME=VALUE` for a random subset of `names` (magnitudes), joined with commas.
fn random_params(rng: &mut Rng, names: &[&str]) -> Option<String> {
    let mut parts = Vec::new();
    for n in names {
        if rng.coin() {
            parts.push(format!("{n}={:e}", rng.mag()));
        }
    }
    (!parts.is_empty()).then(|| parts.join(","))
}

fn pair(a: f64, b: f64) -> String {
    format!("{a:e},{b:e}")
}

/// Runs `cases` random command lines made by `draw` (given a scratch folder per case): each
/// must end within 20 s with finite JSON or one clean error line. Stops after three failures.
fn property(seed: u64, cases: usize, draw: impl Fn(&mut Rng, &Path) -> Vec<String>) {
    let mut rng = Rng(seed);
    let dir = tempfile::tempdir().unwrap();
    let mut failures: Vec<String> = Vec::new();
    let started = Instant::now();
    let (mut succeeded, mut refused) = (0, 0);
    for k in 0..cases {
        let scratch = dir.path().join(format!("case{k}"));
        let mut args = draw(&mut rng, &scratch);
        // mostly JSON (every number checked), sometimes the table and CSV (no NaN/inf printed)
        let format = ["json", "json", "json", "json", "table", "csv"][rng.below(6) as usize];
        args.extend(["--format".to_string(), format.to_string()]);
        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
        let result = std::panic::catch_unwind(|| {
            let o = run(&argv, secs(20));
            if stopped_early(&o, format) {
                return false;
            }
            let ok = if format == "json" {
                finite_or_error(&o).is_some()
            } else if o.code == Some(0) {
                assert_ok(&o);
                true
            } else {
                assert_clean_error(&o);
                false
            };
            if !ok && scratch.is_dir() {
                let left = files_in(&scratch);
                assert!(left.is_empty(), "{} failed but left {left:?}", o.what);
            }
            ok
        });
        match &result {
            Ok(true) => succeeded += 1,
            Ok(false) => refused += 1,
            Err(_) => {}
        }
        if let Err(e) = result {
            let msg = e
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            failures.push(excerpt(&msg, 1500));
            if failures.len() >= 3 {
                break;
            }
        }
    }
    eprintln!(
        "random cases (seed {seed}): {succeeded} succeeded, {refused} refused cleanly, {} failed, in {:.1} s",
        failures.len(),
        started.elapsed().as_secs_f64()
    );
    assert!(
        failures.is_empty(),
        "{} random case(s) failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// A drive that stopped at a singular shape before its final time may exit with status 3
/// (`STOPPED_EARLY`), its output complete up to the stop and one `note:`/`error:` line on
/// stderr: accepted when that output is finite.
fn stopped_early(o: &Outcome, format: &str) -> bool {
    if o.code != Some(3) || !o.what.starts_with("`locomech platform drive ") {
        return false;
    }
    assert_no_panic(o);
    assert_no_bad_numbers(o);
    if format == "json" {
        let v: Value = serde_json::from_str(&o.stdout)
            .unwrap_or_else(|e| panic!("{}: stdout is not one JSON document ({e})", o.what));
        assert_finite_json(&v, &o.what);
    }
    let err = o.stderr.trim_end_matches('\n');
    assert!(
        err.lines().count() == 1 && (err.starts_with("note: ") || err.starts_with("error: ")),
        "{}: exit status 3 with stderr {}",
        o.what,
        excerpt(err, 600)
    );
    assert_no_repeated_clause(err, &o.what);
    true
}

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|x| x.to_string()).collect()
}

const CASES: usize = 20;

#[test]
fn property_snake_connection() {
    property(1, CASES, |r, _| {
        let mut a = strings(&["snake", "connection", "--shape"]);
        a.push(pair(r.signed(), r.signed()));
        if r.coin() {
            a.extend(strings(&["--frame", "middle"]));
        }
        let names: &[&str] = if r.coin() { &["R"] } else { &["R1", "R2", "R3"] };
        if let Some(p) = random_params(r, names) {
            a.extend(["--param".into(), p]);
        }
        a
    });
}

#[test]
fn property_snake_gait() {
    property(2, CASES, |r, _| {
        let mut a = strings(&["snake", "gait", "--amplitude"]);
        a.push(pair(r.signed(), r.signed()));
        a.extend(["--phase".into(), format!("{:e}", r.signed())]);
        if r.coin() {
            a.extend(["--center".into(), pair(r.signed(), r.signed())]);
        }
        if r.coin() {
            a.extend(["--frequency".into(), format!("{:e}", r.mag())]);
        }
        if let Some(p) = random_params(r, &["R"]) {
            a.extend(["--param".into(), p]);
        }
        a
    });
}

#[test]
fn property_snake_curvature() {
    property(3, CASES, |r, scratch| {
        let mut a = strings(&["snake", "curvature", "--grid"]);
        a.push((2 + r.below(20)).to_string());
        if r.coin() {
            let (x, y) = (r.signed(), r.signed());
            a.extend(["--range".into(), pair(x.min(y), x.max(y))]);
        }
        if let Some(p) = random_params(r, &["R"]) {
            a.extend(["--param".into(), p]);
        }
        a.extend(["--out".into(), s(scratch).to_string()]);
        a
    });
}

#[test]
fn property_platform_connection() {
    property(4, CASES, |r, _| {
        let mut a = strings(&["platform", "connection", "--shape"]);
        a.push(pair(r.signed(), r.signed()));
        if r.coin() {
            a.extend(["--heading".into(), format!("{:e}", r.signed())]);
        }
        if let Some(p) = random_params(r, &["R", "Ml", "Mp", "J"]) {
            a.extend(["--param".into(), p]);
        }
        a
    });
}

#[test]
fn property_platform_inputs() {
    property(5, CASES, |r, _| {
        let mut a = strings(&["platform", "inputs", "--amplitude"]);
        a.push(pair(r.signed(), r.signed()));
        a.extend(["--phase".into(), format!("{:e}", r.signed())]);
        if r.coin() {
            a.extend(["--center".into(), pair(r.signed(), r.signed())]);
        }
        a.extend(["--samples".into(), (2 + r.below(49)).to_string()]);
        if let Some(p) = random_params(r, &["R", "Ml", "Mp", "J"]) {
            a.extend(["--param".into(), p]);
        }
        a
    });
}

#[test]
fn property_platform_drive() {
    property(6, CASES, |r, _| {
        let mut a = strings(&["platform", "drive", "--shape0"]);
        a.push(pair(r.signed(), r.signed()));
        a.extend(["--amplitude".into(), format!("{:e}", r.signed())]);
        a.extend(["--frequency".into(), format!("{:e}", r.mag())]);
        a.extend(["--phase".into(), format!("{:e}", r.signed())]);
        if r.coin() {
            a.extend(["--phase-rate".into(), format!("{:e}", r.signed())]);
        }
        a.extend(["--t-end".into(), format!("{:e}", r.upto(20.0))]);
        if r.coin() {
            a.extend(["--dt".into(), format!("{:e}", r.mag())]);
        }
        if let Some(p) = random_params(r, &["R", "Ml", "Mp", "J"]) {
            a.extend(["--param".into(), p]);
        }
        a
    });
}

#[test]
fn property_platform_harmonic_balance() {
    property(7, CASES, |r, _| {
        let mut a = strings(&["platform", "harmonic-balance", "--amplitude"]);
        a.push(pair(r.signed(), r.signed()));
        a.extend(["--phase".into(), format!("{:e}", r.signed())]);
        if r.coin() {
            a.extend(["--center".into(), pair(r.signed(), r.signed())]);
        }
        if let Some(p) = random_params(r, &["R", "Ml", "Mp", "J"]) {
            a.extend(["--param".into(), p]);
        }
        a
    });
}

const BEANIE_PARAMS: [&str; 6] = ["m", "B", "C", "k", "a", "M"];

#[test]
fn property_beanie_simulate() {
    property(8, CASES, |r, _| {
        let mut a = strings(&["beanie", "simulate", "--t-end"]);
        a.push(format!("{:e}", r.upto(20.0)));
        if let Some(p) = random_params(r, &BEANIE_PARAMS) {
            a.extend(["--param".into(), p]);
        }
        let platforms = ["passive", "rotated-sine", "rotated-sine-velocity", "fixed-sine"];
        let platform = platforms[r.below(4) as usize];
        if platform != "passive" {
            a.extend(["--platform".into(), platform.into()]);
            a.extend(["--amplitude".into(), format!("{:e}", r.signed())]);
            a.extend(["--frequency".into(), format!("{:e}", r.mag())]);
        }
        let mut init = Vec::new();
        for n in ["theta", "phi", "xd", "thetad", "phid", "xpd", "ypd"] {
            if r.below(3) == 0 {
                init.push(format!("{n}={:e}", r.signed()));
            }
        }
        if !init.is_empty() {
            a.extend(["--initial".into(), init.join(",")]);
        }
        a
    });
}

#[test]
fn property_beanie_sweep() {
    property(9, CASES, |r, _| {
        let (x, y) = (r.mag(), r.mag());
        let mut a = strings(&["beanie", "sweep", "--frequencies"]);
        a.push(format!("{:e}:{:e}:{}", x.min(y), x.max(y), 1 + r.below(3)));
        a.extend(["--t-end".into(), format!("{:e}", r.upto(20.0))]);
        if r.coin() {
            a.extend(["--amplitude".into(), format!("{:e}", r.signed())]);
        }
        if let Some(p) = random_params(r, &BEANIE_PARAMS) {
            a.extend(["--param".into(), p]);
        }
        if r.coin() {
            a.extend([
                "--initial".into(),
                format!("theta={:e},phi={:e}", r.signed(), r.signed()),
            ]);
        }
        a
    });
}

#[test]
fn property_beanie_stability() {
    property(10, CASES, |r, _| {
        let mut a = strings(&["beanie", "stability"]);
        if let Some(p) = random_params(r, &BEANIE_PARAMS) {
            a.extend(["--param".into(), p]);
        }
        if r.coin() {
            a.extend(["--phi0".into(), format!("{:e}", r.signed())]);
        }
        a
    });
}
