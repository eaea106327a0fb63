//! The `locomech platform` commands, run as real processes.

use serde_json::Value;
use std::process::{Command, Output};

fn locomech(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_locomech"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn json(args: &[&str]) -> Value {
    let out = locomech(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON document")
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

#[test]
fn connection_reports_a_ext_its_curvature_and_determinant() {
    let v = json(&["platform", "connection", "--shape", "0.5,-0.3", "--format", "json"]);
    assert!((f(&v["A_ext"][0][0]) + 0.43612309956070817).abs() < 1e-12);
    assert!((f(&v["dA_ext"][0]) - 1.2481113653742767).abs() < 1e-10);
    assert!((f(&v["det"]) + 0.002_984_413_304_227_428).abs() < 1e-14);
    // the rotated connection at 90°: rows (x_p, y_p) = (−v_p, u_p)
    let r = json(&[
        "platform",
        "connection",
        "--shape",
        "0.5,-0.3",
        "--heading",
        "1.5707963267948966",
        "--format",
        "json",
    ]);
    assert!((f(&r["A_ext"][0][0]) - 0.111_061_952_171_198).abs() < 1e-12);
    assert!((f(&r["A_ext"][1][0]) + 0.43612309956070817).abs() < 1e-12);
    // masses enter only through M^l / M
    let m = json(&[
        "platform",
        "connection",
        "--shape",
        "0.5,-0.3",
        "--param",
        "Ml=2,Mp=5,J=3",
        "--format",
        "json",
    ]);
    assert!((f(&m["A_ext"][0][0]) * 11.0 / 2.0 - f(&v["A_ext"][0][0]) * 4.0).abs() < 1e-12);
    let d = json(&["platform", "connection", "--shape", "0.4,-0.4", "--format", "json"]);
    assert!(f(&d["det"]).abs() < 1e-15);
}

#[test]
fn inputs_drive_and_harmonic_balance() {
    let v = json(&[
        "platform",
        "inputs",
        "--amplitude",
        "1,1",
        "--phase",
        "-1.5707963267948966",
        "--samples",
        "50",
        "--format",
        "json",
    ]);
    assert!(f(&v["mean_velocity"][0]) < -0.2);
    assert!(f(&v["mean_velocity"][1]).abs() < 1e-9);
    assert_eq!(v["series"].as_array().unwrap().len(), 51);
    let d = json(&[
        "platform",
        "drive",
        "--shape0",
        "-0.6,-0.15",
        "--amplitude",
        "1",
        "--frequency",
        "1",
        "--phase",
        "1.57",
        "--t-end",
        "10",
        "--format",
        "json",
    ]);
    assert!(f(&d["stopped"]["t"]) < 1.0);
    assert!(d["stopped"]["reason"].as_str().unwrap().contains("A_ext"));
    assert_eq!(d["final"]["pose"].as_array().unwrap().len(), 3);
    let ok = json(&[
        "platform",
        "drive",
        "--shape0",
        "-0.6,-0.15",
        "--amplitude",
        "0.0005",
        "--frequency",
        "1",
        "--phase",
        "1.57",
        "--phase-rate",
        "0.0314",
        "--t-end",
        "5",
        "--format",
        "json",
    ]);
    assert!(ok["stopped"].is_null());
    assert!((f(&ok["final"]["t"]) - 5.0).abs() < 1e-9);
    let h = json(&[
        "platform",
        "harmonic-balance",
        "--amplitude",
        "0.37,0.37",
        "--phase",
        "-1.5707963267948966",
        "--format",
        "json",
    ]);
    for k in ["Theta", "psi", "C", "a1", "a2", "residual_rms"] {
        assert!(h[k].is_number(), "{k}");
    }
    assert!((f(&h["a1"]) + 0.5).abs() < 0.01);
}

#[test]
fn platform_bad_input_is_a_one_line_error() {
    let cases: &[(&[&str], &str)] = &[
        (
            &["platform", "connection", "--shape", "0.2,0.2"],
            "(α1, α2) = (0.2, 0.2)",
        ),
        (
            &["platform", "connection", "--shape", "0.2,0.1", "--param", "Ml=-1"],
            "Ml = -1",
        ),
        (
            &["platform", "connection", "--shape", "0.2,0.1", "--param", "Mp=0"],
            "Mp = 0",
        ),
        (
            &["platform", "connection", "--shape", "0.2,0.1", "--param", "J=-0.1"],
            "J = -0.1",
        ),
        (
            &["platform", "connection", "--shape", "0.2,0.1", "--heading", "inf"],
            "--heading",
        ),
        (
            &[
                "platform",
                "drive",
                "--shape0",
                "0.3,-0.3",
                "--amplitude",
                "1",
                "--frequency",
                "1",
                "--phase",
                "0",
                "--t-end",
                "1",
            ],
            "invertib",
        ),
        (
            &[
                "platform",
                "drive",
                "--shape0",
                "0.5,0",
                "--amplitude",
                "1",
                "--frequency",
                "1",
                "--phase",
                "0",
                "--t-end",
                "-1",
            ],
            "--t-end",
        ),
        (
            &[
                "platform",
                "drive",
                "--shape0",
                "0.5,0",
                "--amplitude",
                "1",
                "--frequency",
                "0",
                "--phase",
                "0",
                "--t-end",
                "1",
            ],
            "--frequency",
        ),
        (
            &["platform", "harmonic-balance", "--amplitude", "0.5,0.4", "--phase", "0"],
            "undetermined",
        ),
        (
            &[
                "platform",
                "inputs",
                "--amplitude",
                "1,0.9",
                "--phase",
                "1.5707963267948966",
            ],
            "slant",
        ),
    ];
    for (args, needle) in cases {
        let out = locomech(args);
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(!err.contains("panicked"));
    }
}
