//! The `locomech platform` commands, run as real processes.

use crate::common::{entry, f, json, locomech, oracle};

#[test]
fn connection_reports_a_ext_its_curvature_and_determinant() {
    let v = json(&["platform", "connection", "--shape", "0.5,-0.3", "--format", "json"]);
    // against the SymPy derivation from the Lagrangian
    let refs = oracle("platform_reference.json");
    let want = entry(&refs["cases"], |c| {
        c["params"]["Ml"] == 1
            && c["params"]["Mp"] == 1
            && c["params"]["R1"] == 1
            && c["shape"] == serde_json::json!([0.5, -0.3])
    });
    for i in 0..2 {
        for j in 0..2 {
            assert!(
                (f(&v["A_ext"][i][j]) - f(&want["A_ext"][i][j])).abs() < 1e-12,
                "A_ext[{i}][{j}]"
            );
        }
        assert!(
            (f(&v["dA_ext"][i]) - f(&want["dA_ext"][i])).abs() < 1e-10,
            "dA_ext[{i}]"
        );
    }
    assert!((f(&v["det"]) - f(&want["det"])).abs() < 1e-14);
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
    for j in 0..2 {
        assert!((f(&r["A_ext"][0][j]) + f(&want["A_ext"][1][j])).abs() < 1e-12);
        assert!((f(&r["A_ext"][1][j]) - f(&want["A_ext"][0][j])).abs() < 1e-12);
    }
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
    // a drive that stops at a singular shape exits with status 3, its output complete
    let out = locomech(&[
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
    assert_eq!(out.status.code(), Some(3), "{}", String::from_utf8_lossy(&out.stderr));
    let d: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(f(&d["stopped"]["t"]) < 1.0);
    assert!(d["stopped"]["reason"].as_str().unwrap().contains("A_ext"));
    assert_eq!(d["stopped"]["cause"]["kind"], "external-singularity");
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
