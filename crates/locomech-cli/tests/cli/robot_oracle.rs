//! `locomech snake connection|gait|curvature --robot examples/robots/four-link-snake.toml`
//! against the general-chain oracle (`crates/locomech/tests/oracle/chain_oracle.py`): the real
//! binary, its JSON output, the oracle's values at the same shapes. Errors are normwise relative
//! (the largest deviation over the largest reference entry of the quantity).

use crate::common::{entry, f, json, oracle};
use serde_json::Value;

/// Connection values: `A`, `dA_ij`, `[A_i, A_j]`, `−dA` on a slice.
const CONNECTION_TOL: f64 = 1e-12;
/// Net displacement at `--rtol 1e-12`.
const GAIT_TOL: f64 = 1e-10;

fn four_link() -> Value {
    entry(&oracle("chain_reference.json")["cases"], |c| {
        c["name"] == "four-link-snake"
    })
    .clone()
}

/// The robot file the oracle read.
fn robot(case: &Value) -> String {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(case["robot_file"].as_str().unwrap())
        .to_str()
        .unwrap()
        .to_string()
}

fn nums(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(f).collect()
}

fn flat(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().flat_map(nums).collect()
}

/// A list flag's value, every number written so that it reads back to the same double.
fn list(v: &[f64]) -> String {
    v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(",")
}

/// `max |got − want| / max |want|`.
fn rel_err(got: &[f64], want: &[f64]) -> f64 {
    assert_eq!(got.len(), want.len());
    let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let dev = got.iter().zip(want).fold(0.0f64, |m, (g, w)| m.max((g - w).abs()));
    if scale == 0.0 { dev } else { dev / scale }
}

#[test]
fn connection_of_the_four_link_robot_file_matches_the_oracle() {
    let case = four_link();
    let file = robot(&case);
    let mut worst = [0.0f64; 3];
    for p in case["points"].as_array().unwrap() {
        let shape = list(&nums(&p["shape"]));
        let v = json(&[
            "snake",
            "connection",
            "--robot",
            &file,
            &format!("--shape={shape}"),
            "--format",
            "json",
        ]);
        assert_eq!(v["shape"], p["shape"]);
        assert_eq!(v["pairs"], case["pairs"]);
        let a = v["A"].as_array().unwrap();
        assert_eq!(a.len(), 3);
        assert!(
            a.iter().all(|r| r.as_array().unwrap().len() == 3),
            "A is 3×3: {}",
            v["A"]
        );
        let da = v["dA"].as_array().unwrap();
        let br = v["bracket"].as_array().unwrap();
        assert_eq!(da.len(), 3);
        assert_eq!(br.len(), 3);
        assert!(da.iter().chain(br).all(|d| d.as_array().unwrap().len() == 3));
        let errs = [
            rel_err(&flat(&v["A"]), &flat(&p["A"])),
            rel_err(&flat(&v["dA"]), &flat(&p["dA"])),
            rel_err(&flat(&v["bracket"]), &flat(&p["bracket"])),
        ];
        assert!(
            errs.iter().all(|e| *e <= CONNECTION_TOL),
            "shape {shape}: relative errors A, dA, bracket {errs:?}\n{v}\noracle {p}"
        );
        for (w, e) in worst.iter_mut().zip(errs) {
            *w = w.max(e);
        }
    }
    eprintln!(
        "CLI four-link: max relative error A {:.1e}, dA {:.1e}, bracket {:.1e}",
        worst[0], worst[1], worst[2]
    );
}

#[test]
fn gait_of_the_four_link_robot_file_matches_the_oracle() {
    let case = four_link();
    let file = robot(&case);
    let g = &case["gaits"][0];
    let phases = nums(&g["phases"]);
    assert_eq!(phases[0], 0.0, "--phase gives the lags behind joint 1");
    let v = json(&[
        "snake",
        "gait",
        "--robot",
        &file,
        &format!("--amplitude={}", list(&nums(&g["amplitude"]))),
        &format!("--phase={}", list(&phases[1..])),
        &format!("--center={}", list(&nums(&g["center"]))),
        "--rtol",
        "1e-12",
        "--format",
        "json",
    ]);
    assert_eq!(v["crossings"].as_array().unwrap().len(), 0);
    let e = rel_err(&nums(&v["displacement"]), &nums(&g["displacement"]));
    assert!(e <= GAIT_TOL, "{} vs {} ({e:e})", v["displacement"], g["displacement"]);
    eprintln!("CLI four-link gait: relative error of the displacement {e:.1e}");
}

#[test]
fn curvature_slice_of_the_four_link_robot_file_matches_the_oracle() {
    let case = four_link();
    let file = robot(&case);
    let cv = &case["curvature"];
    let slice: Vec<String> = nums(&cv["slice"]).iter().map(|k| format!("{k}")).collect();
    let fix: Vec<String> = cv["fix"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, v)| format!("{k}={:?}", f(v)))
        .collect();
    let n = cv["grid"].as_u64().unwrap().to_string();
    let v = json(&[
        "snake",
        "curvature",
        "--robot",
        &file,
        "--slice",
        &slice.join(","),
        "--fix",
        &fix.join(","),
        "--grid",
        &n,
        &format!("--range={}", list(&nums(&cv["range"]))),
        "--format",
        "json",
    ]);
    let points = v["points"].as_array().unwrap();
    let want = cv["points"].as_array().unwrap();
    assert_eq!(points.len(), want.len());
    let mut worst = [0.0f64; 2];
    for w in want {
        // the CLI's grid point at the oracle's exact coordinates
        let p = points
            .iter()
            .find(|p| p["shape"] == w["shape"])
            .unwrap_or_else(|| panic!("no grid point at {}", w["shape"]));
        let errs = [
            rel_err(&nums(&p["neg_dA"]), &nums(&w["neg_dA"])),
            rel_err(&flat(&p["neg_dA_pairs"]), &flat(&w["neg_dA_pairs"])),
        ];
        assert!(
            errs.iter().all(|e| *e <= CONNECTION_TOL),
            "{}: {errs:?}\n{p}\noracle {w}",
            w["shape"]
        );
        for (m, e) in worst.iter_mut().zip(errs) {
            *m = m.max(e);
        }
    }
    eprintln!(
        "CLI four-link slice: max relative error neg_dA {:.1e}, neg_dA_pairs {:.1e}",
        worst[0], worst[1]
    );
}
