//! The `locomech beanie` commands, run as real processes.

use crate::common::{f, json};

#[test]
fn simulate_reports_samples_momenta_and_energy() {
    let v = json(&[
        "beanie",
        "simulate",
        "--initial",
        "theta=-0.7853981633974483,phi=3.141592653589793",
        "--t-end",
        "100",
        "--times",
        "0,50,100",
        "--format",
        "json",
    ]);
    let s = v["samples"].as_array().unwrap();
    assert_eq!(s.len(), 3);
    assert_eq!(s[0]["state"].as_array().unwrap().len(), 12);
    for k in ["J_LT", "J_RW", "J_X", "J_Y"] {
        assert!(s[2]["momenta"][k].is_number());
    }
    assert!((f(&s[2]["momenta"]["J_LT"]) - std::f64::consts::PI * 0.5f64.sqrt()).abs() < 1e-5);
    assert!((f(&s[2]["energy"]) - f(&s[0]["energy"])).abs() < 1e-8);
    // a driven platform
    let d = json(&[
        "beanie",
        "simulate",
        "--platform",
        "rotated-sine",
        "--amplitude",
        "1",
        "--frequency",
        "1.2",
        "--t-end",
        "20",
        "--times",
        "20",
        "--format",
        "json",
    ]);
    assert!(f(&d["samples"][0]["momenta"]["J_LT"]).is_finite());
    assert_eq!(d["omega_nat"], 1.0);
}

#[test]
fn sweep_and_stability() {
    let v = json(&[
        "beanie",
        "sweep",
        "--frequencies",
        "1.1:1.3:3",
        "--t-end",
        "60",
        "--format",
        "json",
    ]);
    assert_eq!(v["omega_nat"], 1.0);
    assert!((f(&v["omega_mod"]) - 2f64.sqrt()).abs() < 1e-15);
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), 3);
    assert_eq!(f(&pts[0]["omega"]), 1.1);
    assert_eq!(f(&pts[2]["omega"]), 1.3);
    assert!(pts.iter().all(|p| f(&p["mean_J_LT"]) > 1.0));
    let s = json(&["beanie", "stability", "--format", "json"]);
    assert!((f(&s["J_LT_inf"]) - std::f64::consts::PI * 0.5f64.sqrt()).abs() < 1e-14);
    assert_eq!(s["routh_hurwitz"], true);
    assert_eq!(s["char_poly"].as_array().unwrap().len(), 4);
    assert_eq!(s["eigenvalues"].as_array().unwrap().len(), 3);
    assert!(s["r_c"].is_number());
}

#[test]
fn analyze_band_growth_and_floquet() {
    let v = json(&["beanie", "analyze", "band", "--param", "C=0.5", "--format", "json"]);
    // the band from the rate's sign changes is [ω_nat, ω_mod]
    assert!((f(&v["band"][0]) - f(&v["omega_nat"])).abs() < 1e-9);
    assert!((f(&v["band"][1]) - 3f64.sqrt()).abs() < 1e-9);
    let primary = crate::common::entry(&v["resonances"], |r| r["order"] == 1);
    assert!((f(&primary["omega"]) - (1.0f64 + 1.0 / 1.5).sqrt()).abs() < 1e-9);
    let c = json(&[
        "beanie",
        "analyze",
        "band",
        "--param",
        "C=0.5",
        "--check",
        "0.5:2.2:5",
        "--format",
        "json",
    ]);
    let points = c["check"]["points"].as_array().unwrap();
    assert_eq!(points.len(), 5);
    assert!(points.iter().all(|p| p["agree"] == true), "{points:?}");
    let g = json(&[
        "beanie",
        "analyze",
        "growth",
        "--param",
        "C=0.5",
        "--frequency",
        "1.3",
        "--t-end",
        "2000",
        "--format",
        "json",
    ]);
    assert_eq!(g["law"]["p"], 2.0);
    assert!((f(&g["long_run"]["exponent"]) - 1.0 / 3.0).abs() < 0.02);
    assert!((f(&g["long_run"]["rate"]) / f(&g["law"]["asymptotic_rate"]) - 1.0).abs() < 0.01);
    let q = json(&[
        "beanie",
        "analyze",
        "floquet",
        "--param",
        "C=0.5",
        "--frequency",
        "1.3",
        "--amplitude",
        "1",
        "--t-end",
        "600",
        "--format",
        "json",
    ]);
    assert_eq!(q["verdict"], "stable");
    assert!(f(&q["J_LT"]) > 0.0 && f(&q["spectral_radius"]) < 1.0);
    assert_eq!(q["multipliers"].as_array().unwrap().len(), 3);
    let r = json(&[
        "beanie",
        "analyze",
        "reversals",
        "--param",
        "C=0.5",
        "--frequencies",
        "0.6:1.3:2",
        "--t-end",
        "1500",
        "--format",
        "json",
    ]);
    let runs = r["runs"].as_array().unwrap();
    // below the band J_LT reverses, inside it grows
    assert!(runs[0]["momentum_reversals"].as_u64().unwrap() > 0 && runs[0]["momentum_time"].is_number());
    assert_eq!(runs[1]["momentum_reversals"], 0);
    assert!(runs[1]["momentum_time"].is_null() && f(&runs[1]["final_J_LT"]) > 1.0);
}

#[test]
fn analyze_refuses_bad_requests_in_one_line() {
    for args in [
        &["beanie", "analyze", "band", "--param", "B=0"][..],
        &["beanie", "analyze", "growth", "--frequency", "1.3", "--amplitude", "-1"],
        &[
            "beanie",
            "analyze",
            "growth",
            "--frequency",
            "1.3",
            "--amplitude",
            "1e9",
        ],
        &["beanie", "analyze", "growth", "--frequency", "1.3", "--t-end", "1e7"],
        &["beanie", "analyze", "growth", "--frequency", "1.3", "--t-end", "20"],
        &["beanie", "analyze", "growth", "--frequency", "0"],
        &[
            "beanie",
            "analyze",
            "floquet",
            "--frequency",
            "1.2247448713915890",
            "--momentum",
            "0",
        ],
        &["beanie", "analyze", "floquet", "--frequency", "1.3", "--rtol", "1"],
        &[
            "beanie",
            "analyze",
            "reversals",
            "--frequencies",
            "0.6:1.3:2",
            "--t-end",
            "100",
        ],
        &["beanie", "analyze", "band", "--check", "0.5:0.4:3"],
    ] {
        let out = crate::common::locomech(args);
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}
