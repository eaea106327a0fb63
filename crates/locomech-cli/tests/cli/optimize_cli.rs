//! `locomech gait optimize`: the printed gait evaluates to the printed displacement through
//! `snake gait --gait`, the formats agree, and bad input gives one-line errors.

use crate::common::{f, json, locomech};

#[test]
fn optimal_gait_round_trips_through_snake_gait() {
    let dir = tempfile::tempdir().unwrap();
    let v = json(&[
        "gait",
        "optimize",
        "--objective",
        "x",
        "--order",
        "1",
        "--bound",
        "1",
        "--format",
        "json",
    ]);
    for key in ["gait", "displacement", "cost", "efficiency", "iterations", "converged"] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    assert_eq!(v["converged"], true);
    let path = dir.path().join("gait.json");
    std::fs::write(&path, v["gait"].to_string()).unwrap();
    let g = json(&["snake", "gait", "--gait", path.to_str().unwrap(), "--format", "json"]);
    // the same reconstruction at the same tolerance: the same bits
    assert_eq!(g["displacement"], v["displacement"]);
    assert!(g["crossings"].as_array().unwrap().is_empty());
    let x = f(&v["displacement"][0]);
    assert!((f(&v["efficiency"]) - x / f(&v["cost"])).abs() < 1e-12);
    // every joint within the bound, every slack positive
    for s in v["slacks"].as_array().unwrap() {
        assert!(f(&s["slack"]) > 0.0, "{s}");
    }
    let csv = locomech(&[
        "gait",
        "optimize",
        "--objective",
        "x",
        "--order",
        "1",
        "--bound",
        "1",
        "--format",
        "csv",
    ]);
    assert!(csv.status.success());
    let text = String::from_utf8(csv.stdout).unwrap();
    let mut lines = text.lines();
    assert!(
        lines
            .next()
            .unwrap()
            .starts_with("objective,order,bound,clearance,displacement_x")
    );
    let row: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(row[4].parse::<f64>().unwrap(), x);
}

#[test]
fn a_small_budget_is_reported_as_not_converged() {
    let out = locomech(&[
        "gait",
        "optimize",
        "--objective",
        "theta",
        "--order",
        "1",
        "--bound",
        "1",
        "--max-iter",
        "3",
        "--format",
        "json",
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["converged"], false);
    assert!(v["iterations"].as_u64().unwrap() <= 3);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("did not converge"), "{err}");
}

#[test]
fn bad_optimisation_input_gives_one_line_errors() {
    for (args, needle) in [
        (vec!["--objective", "x", "--order", "6", "--bound", "1"], "order"),
        (vec!["--objective", "x", "--order", "0", "--bound", "1"], "order"),
        (vec!["--objective", "x", "--order", "1", "--bound", "-1"], "bound"),
        (vec!["--objective", "x", "--order", "1", "--bound", "nan"], "bound"),
        (
            vec!["--objective", "x", "--order", "1", "--bound", "1", "--clearance", "1.5"],
            "clearance",
        ),
        (
            vec!["--objective", "x", "--order", "1", "--bound", "1", "--max-iter", "0"],
            "max-iter",
        ),
        (
            vec!["--objective", "speed", "--order", "1", "--bound", "1"],
            "objective",
        ),
        (
            vec![
                "--objective",
                "x",
                "--order",
                "1",
                "--bound",
                "0.1",
                "--clearance",
                "0.9",
            ],
            "no starting gait",
        ),
        (
            vec![
                "--objective",
                "x",
                "--order",
                "1",
                "--bound",
                "1",
                "--robot",
                "/nonexistent.toml",
            ],
            "nonexistent",
        ),
    ] {
        let mut all = vec!["gait", "optimize"];
        all.extend(&args);
        let out = locomech(&all);
        assert!(!out.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(out.stdout.is_empty());
    }
}
