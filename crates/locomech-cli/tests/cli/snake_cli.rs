//! The `locomech snake` and `locomech reproduce` commands, run as real processes.

use crate::common::{entry, f, full_tests, json, locomech, oracle};
use serde_json::Value;
use std::path::Path;

#[test]
fn connection_reports_a_da_and_bracket() {
    let v = json(&["snake", "connection", "--shape", "0.5,-0.5", "--format", "json"]);
    assert_eq!(v["shape"], serde_json::json!([0.5, -0.5]));
    let a = v["A"].as_array().unwrap();
    assert_eq!(a.len(), 3);
    // against the SymPy derivation
    let refs = oracle("snake_reference.json");
    let want = entry(&refs["connections"], |c| {
        c["frame"] == "link1"
            && c["lengths"] == serde_json::json!([1, 1, 1])
            && c["shape"] == serde_json::json!([0.5, -0.5])
    });
    for i in 0..3 {
        for j in 0..2 {
            assert!((f(&a[i][j]) - f(&want["A"][i][j])).abs() < 1e-12, "A[{i}][{j}]");
        }
        assert!((f(&v["dA"][i]) - f(&want["dA"][i])).abs() < 1e-11, "dA[{i}]");
        assert!(
            (f(&v["bracket"][i]) - f(&want["bracket"][i])).abs() < 1e-11,
            "bracket[{i}]"
        );
    }
    // negative numbers are accepted as values; unequal links and the middle frame
    let m = json(&[
        "snake",
        "connection",
        "--shape",
        "-0.9,-0.1",
        "--frame",
        "middle",
        "--param",
        "R1=1,R2=1.5,R3=0.8",
        "--format",
        "json",
    ]);
    assert_eq!(m["frame"], "middle");
    assert_eq!(m["lengths"], serde_json::json!([1.0, 1.5, 0.8]));
    // the default table format is for people
    let t = locomech(&["snake", "connection", "--shape", "0.5,-0.5"]);
    assert!(t.status.success());
    assert!(String::from_utf8_lossy(&t.stdout).contains("dA"));
    let c = locomech(&["snake", "connection", "--shape", "0.5,-0.5", "--format", "csv"]);
    assert!(String::from_utf8_lossy(&c.stdout).starts_with("alpha1,alpha2,A_x1"));
}

#[test]
fn gait_reports_displacement_loop_integral_and_stokes() {
    let v = json(&[
        "snake",
        "gait",
        "--amplitude",
        "1,1",
        "--phase",
        "-1.5707963267948966",
        "--format",
        "json",
    ]);
    for key in ["displacement", "loop_integral", "stokes", "stokes_note"] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert!(
        f(&v["displacement"][0]) > 1.0,
        "a clockwise centred circle moves forward"
    );
    assert!(f(&v["displacement"][2]).abs() < 1e-9);
    assert!(v["stokes"].is_null());
    assert!(v["stokes_note"].as_str().unwrap().contains("finite part"));
    let off = json(&[
        "snake",
        "gait",
        "--amplitude",
        "0.3,0.2",
        "--phase",
        "1",
        "--center",
        "0.6,-0.6",
        "--format",
        "json",
    ]);
    let s = off["stokes"].as_array().unwrap();
    assert!((f(&s[0]) - f(&off["loop_integral"][0])).abs() < 1e-8);
    let want = reference_gait();
    for k in 0..3 {
        assert!((f(&off["displacement"][k]) - f(&want["displacement"][k])).abs() < 1e-9);
    }
}

/// The oracle's gait `c = (0.6, −0.6)`, `B = (0.3, 0.2)`, `φ = 1` (high-precision quadrature).
fn reference_gait() -> Value {
    entry(&oracle("snake_reference.json")["gaits"], |g| {
        g["center"] == serde_json::json!([0.6, -0.6])
    })
    .clone()
}

#[test]
fn batch_evaluates_rows_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("b.csv");
    std::fs::write(
        &file,
        "B1,B2,phase,c1,c2\n1,1,-1.5707963267948966,0,0\n0.3,0.2,1,0.6,-0.6\n0.5,0.5,1,0,0\n",
    )
    .unwrap();
    let v = json(&["snake", "gait", "--batch", file.to_str().unwrap(), "--format", "json"]);
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 3);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r["row"], i + 1);
    }
    let want = reference_gait();
    for k in 0..3 {
        assert!((f(&rows[1]["displacement"][k]) - f(&want["displacement"][k])).abs() < 1e-9);
    }
    // a row that cannot be executed is reported in place, and the exit status says so
    std::fs::write(
        &file,
        "B1,B2,phase,c1,c2\n1,0.9,1.5707963267948966,0,0\n0.3,0.2,1,0.6,-0.6\n",
    )
    .unwrap();
    let out = locomech(&["snake", "gait", "--batch", file.to_str().unwrap(), "--format", "json"]);
    assert!(!out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v[0]["error"].as_str().unwrap().contains("slant"));
    assert!(v[1]["displacement"].is_array());
    assert!(String::from_utf8_lossy(&out.stderr).contains("1 of 2 gaits failed"));
}

#[test]
fn curvature_writes_data_and_figure() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("curv");
    let v = json(&[
        "snake",
        "curvature",
        "--grid",
        "41",
        "--range",
        "-1.2,1.2",
        "--out",
        out.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(v["masked"], 41);
    assert!((f(&v["neg_dA_x"]["min"]) - 0.25).abs() < 0.05);
    for name in ["curvature.csv", "curvature.png", "curvature.svg"] {
        assert!(out.join(name).metadata().unwrap().len() > 100, "{name}");
    }
    let csv = std::fs::read_to_string(out.join("curvature.csv")).unwrap();
    assert!(csv.starts_with("alpha1,alpha2,neg_dA_x,neg_dA_y,neg_dA_theta\n"));
    assert_eq!(csv.lines().count(), 41 * 41 + 1);
}

/// A grid finer than the figure's draws every second of its own points: the same figure,
/// byte for byte, as the grid of those points (a long test in a debug build: 3.6 s).
#[test]
fn a_fine_grids_figure_is_drawn_from_its_own_values() {
    if !full_tests("fine-grid figure test") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let run = |n: &str| {
        let out = dir.path().join(n);
        let o = locomech(&[
            "snake",
            "curvature",
            "--grid",
            n,
            "--range",
            "-0.5,0.5",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    };
    let (fine, coarse) = (run("1601"), run("801"));
    for name in ["curvature.svg", "curvature.png"] {
        assert!(
            std::fs::read(fine.join(name)).unwrap() == std::fs::read(coarse.join(name)).unwrap(),
            "{name} differs"
        );
    }
    let rows = std::fs::read_to_string(fine.join("curvature.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, 1601 * 1601 + 1);
}

#[test]
fn reproduce_writes_a_folder_per_figure_and_an_index() {
    let dir = tempfile::tempdir().unwrap();
    let out = locomech(&["reproduce", "--out", dir.path().to_str().unwrap(), "--only", "TL-ED"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let fig = dir.path().join("TL-ED");
    for name in [
        "TL-ED.png",
        "TL-ED.svg",
        "TL-ED.csv",
        "caption.json",
        "TL-ED.tex",
        "TL-ED.gif",
    ] {
        assert!(fig.join(name).exists(), "{name}");
    }
    let png = std::fs::read(fig.join("TL-ED.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let index = std::fs::read_to_string(dir.path().join("index.html")).unwrap();
    assert!(index.contains("TL-ED/TL-ED.png") && index.contains("Paper:") && index.contains("Computed:"));
    let caption: Value = serde_json::from_str(&std::fs::read_to_string(fig.join("caption.json")).unwrap()).unwrap();
    assert!(caption["finding"].as_str().unwrap().contains("R/4"));
    // the checks behind the verdict: {name, holds, values}
    let checks = caption["checks"].as_array().unwrap();
    assert!(checks.len() >= 5);
    for c in checks {
        assert!(
            c["name"].is_string() && c["holds"].is_boolean() && c["values"].is_object(),
            "{c}"
        );
    }
    let forward = checks.iter().find(|c| c["name"] == "every-loop-moves-forward").unwrap();
    assert_eq!(forward["holds"], false);
    assert!(f(&forward["values"]["x counter-clockwise"]) < 0.0);
    assert_eq!(caption["verdict"], "partly-reproduced");
    assert!(index.contains("TL-ED/caption.json") && index.contains("partly reproduced"));
    assert!(index.contains("TL-ED/TL-ED.gif"));
    // 300 dpi of the figure's physical size (96 SVG pixels to the inch)
    let svg = std::fs::read_to_string(fig.join("TL-ED.svg")).unwrap();
    let width: f64 = svg
        .split("width=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let png_width = u32::from_be_bytes(png[16..20].try_into().unwrap()) as f64;
    assert!(
        (png_width - (width * 300.0 / 96.0).ceil()).abs() < 1.0,
        "{png_width} px for {width} SVG px"
    );
    no_temporary_files(&fig);
}

fn no_temporary_files(dir: &Path) {
    for e in std::fs::read_dir(dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().to_string();
        assert!(!name.contains(".tmp"), "left {name}");
    }
}
