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
