//! Swimmers (`kind = "viscous-chain"`) through the command line: `snake connection|gait|
//! curvature` on Purcell's swimmer give the SymPy oracle's numbers with the keys the wheeled
//! snake prints, `gait optimize` runs in the power metric and its gait round-trips, and bad
//! swimmer files get one-line errors.

use crate::common::{entry, f, json, locomech, oracle};
use serde_json::Value;
use std::path::PathBuf;

fn purcell() -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/robots/purcell-swimmer.toml");
    p.to_str().unwrap().to_string()
}

fn keys(v: &Value) -> Vec<String> {
    v.as_object().unwrap().keys().cloned().collect()
}

fn nums(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(f).collect()
}

fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol * scale)
}

#[test]
fn purcell_swimmer_runs_the_snake_commands_with_the_oracle_numbers_and_the_snake_keys() {
    let reference = oracle("swimmer_reference.json");
    let case = entry(&reference["cases"], |c| c["name"] == "purcell-middle");
    let path = purcell();
    let snake = json(&["snake", "connection", "--shape", "0.5,-0.3", "--format", "json"]);
    for p in case["points"].as_array().unwrap() {
        let shape = nums(&p["shape"]);
        let arg = format!("{},{}", shape[0], shape[1]);
        let v = json(&[
            "snake",
            "connection",
            "--robot",
            &path,
            "--shape",
            &arg,
            "--format",
            "json",
        ]);
        assert_eq!(keys(&v), keys(&snake));
        let a: Vec<f64> = v["A"].as_array().unwrap().iter().flat_map(nums).collect();
        let want: Vec<f64> = p["A"].as_array().unwrap().iter().flat_map(nums).collect();
        assert!(close(&a, &want, 1e-12), "{a:?} vs {want:?}");
        assert!(close(&nums(&v["dA"]), &nums(&p["dA"][0]), 1e-12));
        assert!(close(&nums(&v["bracket"]), &nums(&p["bracket"][0]), 1e-12));
        assert_eq!(v["frame"], "link2");
    }
    let snake_gait = json(&[
        "snake",
        "gait",
        "--amplitude",
        "1,1",
        "--phase",
        "1.5",
        "--format",
        "json",
    ]);
    for g in case["gaits"].as_array().unwrap() {
        let (c, b, ph) = (nums(&g["center"]), nums(&g["amplitude"]), nums(&g["phases"]));
        let v = json(&[
            "snake",
            "gait",
            "--robot",
            &path,
            "--amplitude",
            &format!("{},{}", b[0], b[1]),
            "--phase",
            &format!("{}", ph[1]),
            "--center",
            &format!("{},{}", c[0], c[1]),
            "--rtol",
            "1e-12",
            "--format",
            "json",
        ]);
        assert_eq!(keys(&v), keys(&snake_gait));
        assert!(close(&nums(&v["displacement"]), &nums(&g["displacement"]), 1e-9), "{v}");
    }
    let curv = json(&[
        "snake",
        "curvature",
        "--robot",
        &path,
        "--grid",
        "21",
        "--format",
        "json",
    ]);
    let snake_curv = json(&["snake", "curvature", "--grid", "21", "--format", "json"]);
    assert_eq!(keys(&curv), keys(&snake_curv));
    // a swimmer has no singular set: nothing is masked
    assert_eq!(curv["summary"]["masked"], 0);
    assert_eq!(curv["points"].as_array().unwrap().len(), 21 * 21);
}

#[test]
fn purcell_gait_optimize_uses_the_power_metric_and_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let path = purcell();
    let base = [
        "gait",
        "optimize",
        "--robot",
        &path,
        "--objective",
        "efficiency",
        "--order",
        "1",
        "--bound",
        "1",
        "--rtol",
        "1e-9",
        "--format",
        "json",
    ];
    let power = json(&base);
    assert_eq!(power["metric"], "power");
    assert_eq!(power["converged"], true);
    let gait = dir.path().join("gait.json");
    std::fs::write(&gait, power["gait"].to_string()).unwrap();
    let g = json(&[
        "snake",
        "gait",
        "--robot",
        &path,
        "--gait",
        gait.to_str().unwrap(),
        "--rtol",
        "1e-9",
        "--format",
        "json",
    ]);
    assert_eq!(g["displacement"], power["displacement"]);
    let mut identity = base.to_vec();
    identity.extend(["--metric", "identity"]);
    let plain = json(&identity);
    assert_eq!(plain["metric"], "identity");
    // different costs, different optima: the power optimum is the more efficient in power
    assert!(f(&power["efficiency"]) > 0.0 && f(&plain["efficiency"]) > 0.0);
    assert_ne!(power["gait"], plain["gait"]);
    // the power metric needs a swimmer
    let out = locomech(&[
        "gait",
        "optimize",
        "--objective",
        "efficiency",
        "--order",
        "1",
        "--bound",
        "1",
        "--metric",
        "power",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.trim_end().lines().count() == 1, "{err}");
    assert!(err.contains("power"), "{err}");
}

#[test]
fn bad_swimmer_files_get_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(purcell()).unwrap();
    let cases: Vec<(&str, String, &[&str], &str)> = vec![
        (
            "zero-ratio",
            text.replace("ratio = 2.0", "ratio = 0.0"),
            &["snake", "connection", "--shape", "0,0"],
            "drag.ratio",
        ),
        (
            "negative-ratio",
            text.replace("ratio = 2.0", "ratio = -2.0"),
            &["snake", "connection", "--shape", "0,0"],
            "drag.ratio",
        ),
        (
            "nan-length",
            text.replacen("length = 1.0", "length = nan", 1),
            &["snake", "gait", "--amplitude", "1,1", "--phase", "1"],
            "links[0].length",
        ),
        (
            "unknown-key",
            text.replace("ratio = 2.0", "ratoi = 2.0"),
            &["snake", "connection", "--shape", "0,0"],
            "ratoi",
        ),
        (
            "two-links",
            text.replacen("[[links]]\nlength = 1.0\n", "", 1)
                .replace("link = 2", "link = 1"),
            &["snake", "connection", "--shape", "0"],
            "scallop",
        ),
        (
            "singular-drag",
            text.replace("tangential = 1.0\nratio = 2.0", "tangential = 0.0\nnormal = 2.0"),
            &["snake", "connection", "--shape", "0,0"],
            "singular shape",
        ),
    ];
    for (name, body, args, key) in cases {
        let file = dir.path().join(format!("{name}.toml"));
        std::fs::write(&file, &body).unwrap();
        let mut a = args.to_vec();
        let p = file.to_str().unwrap();
        a.extend(["--robot", p]);
        let out = locomech(&a);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{name}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{name}: {err}");
        assert!(err.contains(key), "{name} names {key}: {err}");
    }
}

/// `swim simulate`'s JSON: `{samples: [{t, pose: [x, y, θ], shape}], displacement}`.
fn simulate(extra: &[&str]) -> Value {
    let path = purcell();
    let mut args = vec!["swim", "simulate", "--robot", &path, "--format", "json"];
    args.extend(extra);
    json(&args)
}

const CYCLE: &str = "6.283185307179586";

#[test]
fn swim_simulate_prints_poses_and_the_displacement_in_each_flow() {
    let gait = [
        "--amplitude",
        "1,1",
        "--phase",
        "1.5707963267948966",
        "--t-end",
        CYCLE,
        "--rtol",
        "1e-12",
    ];
    let still = simulate(&gait);
    assert_eq!(keys(&still), ["displacement", "samples"]);
    let samples = still["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 201);
    assert_eq!(keys(&samples[0]), ["pose", "shape", "t"]);
    assert_eq!(nums(&samples[0]["pose"]), [0.0, 0.0, 0.0]);
    assert_eq!(f(&samples[200]["t"]), std::f64::consts::TAU);
    // in still fluid from the identity: the displacement of snake gait
    let g = json(&[
        "snake",
        "gait",
        "--robot",
        &purcell(),
        "--amplitude",
        "1,1",
        "--phase",
        "1.5707963267948966",
        "--rtol",
        "1e-12",
        "--format",
        "json",
    ]);
    assert!(
        close(&nums(&still["displacement"]), &nums(&g["displacement"]), 1e-9),
        "{still} {g}"
    );
    // a uniform flow adds U T
    let mut uniform = gait.to_vec();
    uniform.extend(["--flow", "uniform", "--velocity", "0.2,-0.3"]);
    let u = simulate(&uniform);
    let (d0, d1) = (nums(&still["displacement"]), nums(&u["displacement"]));
    let t = std::f64::consts::TAU;
    assert!((d1[0] - d0[0] - 0.2 * t).abs() < 1e-9 && (d1[1] - d0[1] + 0.3 * t).abs() < 1e-9);
    assert!((d1[2] - d0[2]).abs() < 1e-10);
    // a shear: the start's y adds γ y T to x, its heading changes everything
    let mut shear = gait.to_vec();
    shear.extend(["--flow", "shear", "--rate", "0.1"]);
    let mut high = shear.clone();
    high.extend(["--start", "0,2,0"]);
    let mut turned = shear.clone();
    turned.extend(["--start", "0,0,1.5707963267948966"]);
    let (s0, s1, s2) = (simulate(&shear), simulate(&high), simulate(&turned));
    let (a, b, c) = (
        nums(&s0["displacement"]),
        nums(&s1["displacement"]),
        nums(&s2["displacement"]),
    );
    assert!((b[0] - a[0] - 0.1 * 2.0 * t).abs() < 1e-9 && (b[1] - a[1]).abs() < 1e-10);
    assert!((c[2] - a[2]).abs() > 1e-2, "{a:?} {c:?}");
    // CSV and table agree with JSON
    let out = locomech(&[
        "swim",
        "simulate",
        "--robot",
        &purcell(),
        "--amplitude",
        "1,1",
        "--phase",
        "1.5707963267948966",
        "--t-end",
        CYCLE,
        "--rtol",
        "1e-12",
        "--samples",
        "4",
        "--format",
        "csv",
    ]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().next().unwrap(), "t,x,y,theta,alpha1,alpha2");
    assert_eq!(text.lines().count(), 6);
}

#[test]
fn a_rigid_straight_swimmer_in_shear_turns_like_a_jeffery_rod() {
    let v = simulate(&[
        "--amplitude",
        "0,0",
        "--phase",
        "0",
        "--flow",
        "shear",
        "--rate",
        "0.1",
        "--start",
        "0,0.5,2",
        "--t-end",
        "40",
        "--samples",
        "8",
    ]);
    for s in v["samples"].as_array().unwrap() {
        let t = f(&s["t"]);
        let want = 1.0f64.atan2(1.0 / 2.0f64.tan() + 0.1 * t);
        let th = nums(&s["pose"])[2];
        assert!((th - want).abs() < 1e-8, "t {t}: {th} vs {want}");
    }
}

#[test]
fn bad_swim_requests_get_one_line_errors() {
    let path = purcell();
    let snake = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/robots/three-link-snake.toml");
    let snake = snake.to_str().unwrap();
    let base = ["--amplitude", "1,1", "--phase", "1", "--t-end", "1"];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--flow", "shear", "--rate", "nan"], "finite"),
        (vec!["--flow", "shear"], "--rate"),
        (vec!["--flow", "uniform"], "--velocity"),
        (vec!["--rate", "0.1"], "--flow none"),
        (vec!["--flow", "uniform", "--velocity", "1"], "--velocity"),
        (vec!["--flow", "linear", "--gradient", "1,2,3"], "--gradient"),
        (vec!["--flow", "sheer", "--rate", "1"], "sheer"),
        (vec!["--start", "0,0"], "--start"),
        (vec!["--samples", "0"], "--samples"),
    ];
    for (extra, words) in cases {
        let mut args = vec!["swim", "simulate", "--robot", &path];
        args.extend(base);
        args.extend(extra.iter());
        let out = locomech(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && out.stdout.is_empty(), "{extra:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{extra:?}: {err}");
        assert!(err.contains(words), "{extra:?}: {err}");
    }
    for args in [
        vec![
            "swim",
            "simulate",
            "--robot",
            snake,
            "--amplitude",
            "1,1",
            "--phase",
            "1",
            "--t-end",
            "1",
        ],
        vec![
            "swim",
            "simulate",
            "--robot",
            &path,
            "--amplitude",
            "1,1",
            "--phase",
            "1",
            "--t-end",
            "-1",
        ],
        vec![
            "swim",
            "simulate",
            "--robot",
            &path,
            "--amplitude",
            "1,1,1",
            "--phase",
            "1",
            "--t-end",
            "1",
        ],
    ] {
        let out = locomech(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.trim_end().lines().count() == 1,
            "{args:?}: {err}"
        );
    }
}

/// The six-link swimmer (a discrete serpenoid body): a travelling wave of joint angles drives
/// it against the wave, and reversing the wave reverses the motion (`g(T)` of the reversed
/// gait is `g(T)⁻¹`, here, with θ(T) = 0, `−(x, y)`).
#[test]
fn a_six_link_swimmer_swims_against_its_travelling_wave() {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/robots/six-link-swimmer.toml");
    let p = p.to_str().unwrap();
    let run = |phase: &str| {
        let v = json(&[
            "snake",
            "gait",
            "--robot",
            p,
            "--amplitude",
            "0.5,0.5,0.5,0.5,0.5",
            "--phase",
            phase,
            "--rtol",
            "1e-12",
            "--format",
            "json",
        ]);
        nums(&v["displacement"])
    };
    // joint k lags joint 1 by (k − 1) π/3: the wave runs from link 1 to link 6, along +x
    let forward = run("1.0471975511965976,2.0943951023931953,3.141592653589793,4.1887902047863905");
    let backward = run("-1.0471975511965976,-2.0943951023931953,-3.141592653589793,-4.1887902047863905");
    assert!(forward[0] < -0.05, "{forward:?}");
    assert!(forward[2].abs() < 1e-12, "{forward:?}");
    assert!(
        close(&backward, &[-forward[0], -forward[1], -forward[2]], 1e-9),
        "{forward:?} {backward:?}"
    );
    let slice = json(&[
        "snake",
        "curvature",
        "--robot",
        p,
        "--grid",
        "11",
        "--slice",
        "2,4",
        "--format",
        "json",
    ]);
    assert_eq!(slice["summary"]["masked"], 0);
}

/// `swim inverse`: the least-norm strain that makes a passive elastic Purcell swimmer perform a
/// gait, with the keys of the interface. Each gradient is traceless and symmetric, the printed
/// shapes are the gait's, the balance residual is at round-off, and the library's own inverse
/// gives the same numbers (bit for bit: the JSON carries shortest round-trip numbers).
#[test]
fn swim_inverse_prints_the_least_norm_strain_of_the_library() {
    use locomech::analysis::swim::elastic::{ElasticSwimmer, inverse_flow};
    use locomech::gait::FourierGait;
    use locomech::lie::Pose;
    use locomech::ode::OdeOptions;
    let path = purcell();
    let v = json(&[
        "swim",
        "inverse",
        "--robot",
        &path,
        "--stiffness",
        "0.5,0.9",
        "--amplitude",
        "0.5,0.5",
        "--phase",
        "1.5707963267948966",
        "--center",
        "1,1",
        "--start",
        "0.4,-0.3,0.6",
        "--samples",
        "8",
        "--rtol",
        "1e-11",
        "--format",
        "json",
    ]);
    let mut top = keys(&v);
    top.sort();
    assert_eq!(top, ["max_residual", "samples"]);
    assert!(f(&v["max_residual"]) < 1e-13, "{}", v["max_residual"]);
    let chain = locomech::model::parse(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let locomech::model::Robot::Viscous(spec) = chain else {
        panic!("not a swimmer")
    };
    let sw = spec.chain::<2>().unwrap();
    let elastic = ElasticSwimmer::new(sw, [0.5, 0.9], [0.0; 2]).unwrap();
    let gait = FourierGait::harmonic([1.0, 1.0], [0.5, 0.5], [0.0, std::f64::consts::FRAC_PI_2], 1.0).unwrap();
    let want = inverse_flow(
        &elastic,
        &gait,
        Pose::new(0.4, -0.3, 0.6),
        2.0 * std::f64::consts::PI,
        8,
        &OdeOptions::with_tolerances(1e-11, 1e-14),
    )
    .unwrap();
    let samples = v["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 9);
    for (s, w) in samples.iter().zip(&want.samples) {
        let mut k = keys(s);
        k.sort();
        assert_eq!(k, ["body_velocity", "gradient", "pose", "shape", "t"]);
        let g: Vec<Vec<f64>> = s["gradient"].as_array().unwrap().iter().map(nums).collect();
        assert_eq!(g[0][0], -g[1][1]);
        assert_eq!(g[0][1], g[1][0]);
        assert_eq!(f(&s["t"]), w.t);
        assert_eq!(g, w.gradient.iter().map(|r| r.to_vec()).collect::<Vec<_>>());
        assert_eq!(nums(&s["shape"]), w.shape.to_vec());
        assert_eq!(nums(&s["body_velocity"]), w.body_velocity.to_vec());
    }
    // text output
    let out = locomech(&[
        "swim",
        "inverse",
        "--robot",
        &path,
        "--stiffness",
        "1",
        "--amplitude",
        "0.5,0.5",
        "--phase",
        "1.5708",
        "--center",
        "1,1",
        "--samples",
        "2",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("balance residual") && text.lines().count() == 5, "{text}");
}

#[test]
fn bad_swim_inverse_requests_get_one_line_errors() {
    let path = purcell();
    let snake = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/robots/three-link-snake.toml");
    let snake = snake.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--robot", &path, "--stiffness", "0"], "--stiffness"),
        (vec!["--robot", &path, "--stiffness", "-2"], "--stiffness"),
        (vec!["--robot", &path, "--stiffness", "1,0"], "--stiffness"),
        (vec!["--robot", &path, "--stiffness", "nan"], "finite"),
        (vec!["--robot", &path, "--stiffness", "1,1,1"], "--stiffness"),
        (
            vec!["--robot", &path, "--stiffness", "1", "--samples", "0"],
            "--samples",
        ),
        (vec!["--robot", &path, "--stiffness", "1", "--t-end", "-1"], "--t-end"),
        (vec!["--robot", &path, "--stiffness", "1", "--start", "1,2"], "--start"),
        (vec!["--robot", snake, "--stiffness", "1"], "viscous-chain"),
        // around the straight shape, across the Z shapes where a strain loses rank
        (
            vec!["--robot", &path, "--stiffness", "1", "--center", "0,0"],
            "no incompressible linear flow",
        ),
    ];
    for (extra, words) in cases {
        let mut args = vec!["swim", "inverse"];
        args.extend(extra.iter());
        if !extra.contains(&"--center") {
            args.extend(["--center", "1,1"]);
        }
        args.extend(["--amplitude", "0.5,0.5", "--phase", "1.5708"]);
        let out = locomech(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && out.stdout.is_empty(), "{extra:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{extra:?}: {err}");
        assert!(err.contains(words), "{extra:?}: {err}");
    }
}

fn average(extra: &[&str]) -> Value {
    let path = purcell();
    let mut args = vec!["swim", "average", "--robot", &path, "--format", "json"];
    args.extend(extra);
    json(&args)
}

/// `swim average`: the heading-averaged connection is `snake connection`'s `A` with its
/// translation rows turned by the mean rotation `⟨Rot θ⟩` (computed here from
/// `(sin θ1 − sin θ0)/w` and `(cos θ0 − cos θ1)/w`), and so is its `dA`; a straight rigid
/// swimmer's mean heading rate is the averaged Jeffery rate, its drift `(γ y, 0)`; a full turn
/// cancels the translation rows and gives `−γ/2`; a zero width gives the pointwise rate.
#[test]
fn swim_average_prints_the_heading_averaged_connection_drift_and_rate() {
    let path = purcell();
    let (t0, t1, gamma) = (0.4f64, 2.1f64, 0.3f64);
    let range = format!("{t0},{t1}");
    let request = [
        "--flow",
        "shear",
        "--rate",
        "0.3",
        "--heading-range",
        &range,
        "--shape",
        "0.5,-0.3",
    ];
    let v = average(&request);
    let mut k = keys(&v);
    k.sort();
    assert_eq!(
        k,
        [
            "A",
            "dA",
            "drift",
            "heading_range",
            "heading_rate",
            "mean_rotation",
            "nodes",
            "position",
            "shape"
        ]
    );
    let snake = json(&[
        "snake",
        "connection",
        "--robot",
        &path,
        "--shape",
        "0.5,-0.3",
        "--format",
        "json",
    ]);
    let w = t1 - t0;
    let (c, s) = ((t1.sin() - t0.sin()) / w, (t0.cos() - t1.cos()) / w);
    let a: Vec<Vec<f64>> = snake["A"].as_array().unwrap().iter().map(nums).collect();
    let got: Vec<Vec<f64>> = v["A"].as_array().unwrap().iter().map(nums).collect();
    let want_x: Vec<f64> = (0..2).map(|k| c * a[0][k] - s * a[1][k]).collect();
    let want_y: Vec<f64> = (0..2).map(|k| s * a[0][k] + c * a[1][k]).collect();
    assert!(close(&got[0], &want_x, 1e-13), "{:?} vs {want_x:?}", got[0]);
    assert!(close(&got[1], &want_y, 1e-13), "{:?} vs {want_y:?}", got[1]);
    assert!(close(&got[2], &a[2], 1e-15));
    let da = nums(&snake["dA"]);
    let d = nums(&v["dA"]);
    let want_d = [c * da[0] - s * da[1], s * da[0] + c * da[1], da[2]];
    assert!(close(&d, &want_d, 1e-13), "{d:?} vs {want_d:?}");
    assert!(close(&nums(&v["mean_rotation"][0]), &[c, -s], 1e-15));
    // a straight rigid swimmer at height y = 2
    let straight = |range: &str| {
        average(&[
            "--flow",
            "shear",
            "--rate",
            "0.3",
            "--heading-range",
            range,
            "--shape",
            "0,0",
            "--position",
            "1,2",
        ])
    };
    let r = straight(&range);
    let jeffery = -gamma / 2.0 * (1.0 - ((2.0 * t1).sin() - (2.0 * t0).sin()) / (2.0 * w));
    assert!(
        (f(&r["heading_rate"]) - jeffery).abs() < 1e-15,
        "{} vs {jeffery}",
        r["heading_rate"]
    );
    let drift = nums(&r["drift"]);
    assert!(
        (drift[0] - gamma * 2.0).abs() < 1e-14 && drift[1].abs() < 1e-14,
        "{drift:?}"
    );
    assert_eq!(f(&r["drift"][2]), f(&r["heading_rate"]));
    let turn = straight("-1,5.283185307179586");
    assert!((f(&turn["heading_rate"]) + gamma / 2.0).abs() < 1e-15);
    for row in 0..2 {
        assert!(nums(&turn["A"][row]).iter().all(|x| x.abs() < 1e-15), "{}", turn["A"]);
    }
    let point = straight("0.9,0.9");
    let want = -gamma * 0.9f64.sin().powi(2);
    assert!((f(&point["heading_rate"]) - want).abs() < 1e-15);
    // the CSV and the table print the same numbers
    let run = |format: &[&str]| {
        let mut args = vec!["swim", "average", "--robot", &path];
        args.extend(request);
        args.extend(format);
        locomech(&args)
    };
    let out = run(&["--format", "csv"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let row: Vec<f64> = lines.next().unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(header.len(), row.len());
    let col = |name: &str| row[header.iter().position(|h| *h == name).unwrap()];
    assert_eq!(col("A_x1"), got[0][0]);
    assert_eq!(col("dA_theta"), d[2]);
    assert_eq!(col("drift_theta"), f(&v["heading_rate"]));
    let table = run(&[]);
    assert!(table.status.success());
    assert!(String::from_utf8_lossy(&table.stdout).contains("mean heading rate"));
}

#[test]
fn bad_swim_average_requests_get_one_line_errors() {
    let path = purcell();
    let snake = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/robots/three-link-snake.toml");
    let snake = snake.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--heading-range", "1,0.5", "--shape", "0,0"],
            "θ1 must not be below θ0",
        ),
        (vec!["--heading-range", "0,7", "--shape", "0,0"], "full turn"),
        (vec!["--heading-range", "0,nan", "--shape", "0,0"], "finite"),
        (vec!["--heading-range", "0", "--shape", "0,0"], "--heading-range"),
        (vec!["--heading-range", "0,1", "--shape", "0"], "--shape"),
        (
            vec!["--heading-range", "0,1", "--shape", "0,0", "--position", "1"],
            "--position",
        ),
        (
            vec!["--heading-range", "0,1", "--shape", "0,0", "--flow", "shear"],
            "--rate",
        ),
    ];
    for (extra, words) in cases {
        let mut args = vec!["swim", "average", "--robot", &path];
        args.extend(extra.iter());
        let out = locomech(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && out.stdout.is_empty(), "{extra:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{extra:?}: {err}");
        assert!(err.contains(words), "{extra:?}: {err}");
    }
    let out = locomech(&[
        "swim",
        "average",
        "--robot",
        snake,
        "--heading-range",
        "0,1",
        "--shape",
        "0,0",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("viscous-chain"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
}

/// With five joints `swim average` lists the joint pairs as `snake connection` does, and each
/// pair's `dA` is `snake connection`'s turned by the mean rotation.
#[test]
fn swim_average_of_a_six_link_swimmer_lists_every_joint_pair() {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/robots/six-link-swimmer.toml");
    let path = p.to_str().unwrap();
    let shape = "0.1,0.2,0.3,-0.2,0.4";
    let v = json(&[
        "swim",
        "average",
        "--robot",
        path,
        "--flow",
        "linear",
        "--gradient",
        "0.1,0.5,-0.3,-0.1",
        "--heading-range",
        "-0.5,1.0",
        "--shape",
        shape,
        "--format",
        "json",
    ]);
    let snake = json(&[
        "snake",
        "connection",
        "--robot",
        path,
        "--shape",
        shape,
        "--format",
        "json",
    ]);
    assert_eq!(v["pairs"], snake["pairs"]);
    let (t0, t1) = (-0.5f64, 1.0f64);
    let (c, s) = ((t1.sin() - t0.sin()) / (t1 - t0), (t0.cos() - t1.cos()) / (t1 - t0));
    let got = v["dA"].as_array().unwrap();
    let want = snake["dA"].as_array().unwrap();
    assert_eq!(got.len(), 10);
    for (g, w) in got.iter().zip(want) {
        let (g, w) = (nums(g), nums(w));
        let turned = [c * w[0] - s * w[1], s * w[0] + c * w[1], w[2]];
        assert!(close(&g, &turned, 1e-13), "{g:?} vs {turned:?}");
    }
    assert_eq!(v["A"].as_array().unwrap().len(), 3);
    assert_eq!(nums(&v["A"][0]).len(), 5);
}
