//! `locomech platform design`: a designed loop meets its target and round-trips through
//! `snake gait --gait` and `platform design --gait`; the required input of the paper's gait is
//! reported as not drivable; both beanie laws are designed; bad input gives one-line errors.

use crate::common::{f, json, locomech};

#[test]
fn designed_loop_meets_its_target_and_round_trips_through_the_gait_commands() {
    let dir = tempfile::tempdir().unwrap();
    let v = json(&[
        "platform", "design", "--area", "-0.5", "--order", "2", "--format", "json",
    ]);
    for key in [
        "gait",
        "naive_gait",
        "input",
        "samples",
        "effort",
        "naive_effort",
        "achieved",
        "displacement",
        "drive_gain",
        "iterations",
        "converged",
        "slacks",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["converged"], true);
    assert_eq!(v["effort_kind"], "acceleration");
    assert!((f(&v["achieved"]) + 0.5).abs() < 1e-12);
    assert!((f(&v["area"]) + 0.5).abs() < 1e-12);
    assert!(f(&v["effort"]) < f(&v["naive_effort"]));
    assert_eq!(f(&v["effort"]), f(&v["efforts"]["acceleration"]));
    assert!(f(&v["drive_gain"]) >= 1.0);
    for s in v["slacks"].as_array().unwrap() {
        assert!(f(&s["slack"]) > 0.0, "{s}");
    }
    // 2M = 256 samples of the platform motion over one period
    let samples = v["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 256);
    for key in ["t", "shape", "body_velocity", "heading", "velocity", "acceleration"] {
        assert!(samples[0].get(key).is_some(), "sample key {key}");
    }
    assert!(f(&samples[255]["t"]) < f(&v["period"]));
    // the gait, evaluated by snake gait: the same displacement
    let path = dir.path().join("loop.json");
    std::fs::write(&path, v["gait"].to_string()).unwrap();
    let file = path.to_str().unwrap();
    let g = json(&["snake", "gait", "--gait", file, "--format", "json"]);
    for k in 0..3 {
        assert!(
            (f(&g["displacement"][k]) - f(&v["displacement"][k])).abs() < 1e-8,
            "{k}: {} vs {}",
            g["displacement"][k],
            v["displacement"][k]
        );
    }
    // and the required input of that gait: the design's input and effort
    let r = json(&["platform", "design", "--gait", file, "--format", "json"]);
    assert_eq!(r["drivable"], true);
    let (e, want) = (f(&r["effort"]), f(&v["effort"]));
    assert!((e - want).abs() < 1e-8 * want, "{e} vs {want}");
    assert!((f(&r["drive_gain"]) - f(&v["drive_gain"])).abs() < 1e-6 * f(&v["drive_gain"]));
    assert!(f(&r["min_invertibility"]) >= 0.1 - 1e-9);
    let rs = r["samples"].as_array().unwrap();
    assert_eq!(rs.len(), 128);
    // node 2k of the design is node k of the required input
    for k in [0usize, 17, 100] {
        for c in 0..2 {
            let a = f(&rs[k]["body_velocity"][c]);
            let b = f(&samples[2 * k]["body_velocity"][c]);
            assert!((a - b).abs() < 1e-12, "node {k}: {a} vs {b}");
        }
    }
    // the CSV form: one row per sample
    let csv = locomech(&[
        "platform", "design", "--area", "-0.5", "--order", "2", "--format", "csv",
    ]);
    assert!(csv.status.success());
    let text = String::from_utf8(csv.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,alpha1,alpha2,u_p_dot,v_p_dot,theta,x_p_dot,y_p_dot,x_p_ddot,y_p_ddot"
    );
    assert_eq!(lines.count(), 256);
}

#[test]
fn a_displacement_target_is_met_and_the_velocity_effort_is_minimised() {
    let v = json(&[
        "platform",
        "design",
        "--displacement",
        "x=0.05",
        "--order",
        "1",
        "--effort",
        "velocity",
        "--format",
        "json",
    ]);
    assert_eq!(v["target"]["displacement"]["component"], "x");
    assert!((f(&v["achieved"]) - 0.05).abs() <= 1e-9 * 0.05);
    assert!((f(&v["displacement"][0]) - 0.05).abs() <= 1e-9 * 0.05);
    assert_eq!(v["effort_kind"], "velocity");
    assert_eq!(f(&v["effort"]), f(&v["efforts"]["velocity"]));
    assert!(f(&v["effort"]) < f(&v["naive_effort"]));
}

#[test]
fn the_paper_gait_needs_an_input_that_cannot_drive_the_passive_robot() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("paper.json");
    // the gait of Fig. platform-curv: the centred clockwise unit circle
    std::fs::write(
        &path,
        r#"{"mean": [0, 0], "cos": [[1, 0]], "sin": [[0, -1]], "omega": 1}"#,
    )
    .unwrap();
    let v = json(&[
        "platform",
        "design",
        "--gait",
        path.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(v["drivable"], false);
    assert!(v["effort"].is_null());
    assert!(f(&v["min_invertibility"]) < 1e-6);
    assert!(v["note"].as_str().unwrap().contains("crosses a singular set"));
    // the input itself is there, with the removable crossings of α1 = α2 resolved
    let s = v["samples"].as_array().unwrap();
    assert!(s.len() > 100);
    assert!(s.iter().all(|x| f(&x["body_velocity"][0]).is_finite()));
    assert!((f(&v["area"]) + std::f64::consts::PI).abs() < 1e-12);
}

#[test]
fn both_beanie_laws_are_designed() {
    let v = json(&[
        "platform", "design", "--beanie", "--t-end", "60", "--grid", "5", "--format", "json",
    ]);
    let d = v["designs"].as_array().unwrap();
    assert_eq!(d.len(), 2);
    assert_eq!(d[0]["law"], "heading-locked");
    assert_eq!(d[1]["law"], "fixed-axis");
    for x in d {
        let (m, w) = (f(&x["momentum"]), f(&x["work"]));
        assert!(w > 0.0 && m > 0.0);
        assert!((f(&x["efficiency"]) - m / w).abs() < 1e-12 * m / w);
        assert!(f(&x["efficiency"]) >= f(&x["grid_best"]["efficiency"]));
        let a = f(&x["amplitude"]);
        assert!((0.2..=1.5).contains(&a));
    }
    let best = v["best_law"].as_str().unwrap();
    assert!(best == "heading-locked" || best == "fixed-axis");
    let one = json(&[
        "platform",
        "design",
        "--beanie",
        "--law",
        "fixed-axis",
        "--t-end",
        "60",
        "--grid",
        "5",
        "--format",
        "json",
    ]);
    assert_eq!(one["designs"].as_array().unwrap().len(), 1);
    assert_eq!(one["designs"][0], d[1]);
}

#[test]
fn bad_design_input_gives_one_line_errors() {
    for (args, needle) in [
        (vec!["--area", "0.5", "--period", "nan"], "period"),
        (vec!["--area", "0.5", "--period", "0"], "period"),
        (vec!["--area", "0.5", "--period", "-1"], "period"),
        (vec!["--area", "0.5", "--bound", "0"], "bound"),
        (vec!["--area", "0.5", "--bound", "-1"], "bound"),
        (vec!["--area", "0.5", "--clearance", "1.5"], "clearance"),
        (vec!["--area", "0.5", "--order", "6"], "order"),
        (vec!["--area", "0.5", "--samples", "33"], "samples"),
        (vec!["--area", "0.5", "--center", "5,0"], "center"),
        (vec!["--area", "0.5", "--max-iter", "0"], "max-iter"),
        (vec!["--area", "0"], "target"),
        (vec!["--area", "50"], "unreachable"),
        (vec!["--displacement", "z=1"], "component"),
        (vec!["--displacement", "x=abc"], "displacement"),
        (vec!["--displacement", "0.1"], "x=V"),
        (vec!["--displacement", "x=5", "--order", "1"], "unreachable"),
        (vec!["--area", "0.5", "--displacement", "x=0.1"], "--displacement"),
        (vec!["--gait", "/nonexistent.json"], "nonexistent"),
        (vec!["--area", "0.5", "--robot", "/nonexistent.toml"], "nonexistent"),
        (vec!["--beanie"], "--t-end"),
        (vec!["--beanie", "--t-end", "5"], "t-end"),
        (vec!["--beanie", "--t-end", "60", "--amplitude", "1,0.5"], "amplitude"),
        (vec!["--beanie", "--t-end", "60", "--frequency", "0,2"], "frequency"),
        (vec!["--beanie", "--t-end", "60", "--grid", "1"], "grid"),
        (vec!["--beanie", "--t-end", "60", "--param", "m=-1"], "m"),
        (vec!["--beanie", "--t-end", "60", "--robot", "x.toml"], "--robot"),
        (vec!["--order", "2"], "required"),
    ] {
        let mut all = vec!["platform", "design"];
        all.extend(&args);
        let out = locomech(&all);
        assert!(!out.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(out.stdout.is_empty(), "{args:?}");
    }
}
