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
