//! Helpers shared by the CLI integration tests: run the real binary.

use serde_json::Value;
use std::process::{Command, Output};

/// Runs `locomech` with `args` to completion.
pub fn locomech(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_locomech"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Runs a command that must succeed and print one JSON document.
pub fn json(args: &[&str]) -> Value {
    let out = locomech(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON document")
}

/// A JSON number.
pub fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

/// A reference file written by one of the SymPy oracles (`crates/locomech/tests/oracle/`).
pub fn oracle(name: &str) -> Value {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../locomech/tests/oracle")
        .join(name);
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

/// The oracle's entry in `list` that `pred` picks.
pub fn entry(list: &Value, pred: impl Fn(&Value) -> bool) -> &Value {
    list.as_array()
        .unwrap()
        .iter()
        .find(|c| pred(c))
        .expect("the oracle has this case")
}

/// Whether the long tests and those that need an external tool run (`LOCOMECH_FULL_TESTS=1`,
/// set by scripts/test); when not, says which test is skipped and why.
pub fn full_tests(test: &str) -> bool {
    let on = std::env::var("LOCOMECH_FULL_TESTS").as_deref() == Ok("1");
    if !on {
        eprintln!("{test} skipped: set LOCOMECH_FULL_TESTS=1 (the README's test command does)");
    }
    on
}
