//! Robot files: the paper's robots as files give the built-ins' numbers on every command, new
//! robots run through every command that applies to them (with invariants and closed forms),
//! and bad files get one-line errors that name the file, the key and the reason.

use crate::common::{f, json, locomech};
use serde_json::Value;
use std::path::PathBuf;

/// A file of `examples/robots/`.
fn robot(name: &str) -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/robots")
        .join(name);
    p.to_str().unwrap().to_string()
}

/// Every number of `a` and `b` agrees to `tol` (relative), and every key and string is equal.
fn same(a: &Value, b: &Value, tol: f64, at: &str) {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!((x - y).abs() <= tol * x.abs().max(y.abs()), "{at}: {x} vs {y}");
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}: lengths");
            for (i, (u, v)) in x.iter().zip(y).enumerate() {
                same(u, v, tol, &format!("{at}[{i}]"));
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            assert_eq!(x.keys().collect::<Vec<_>>(), y.keys().collect::<Vec<_>>(), "{at}: keys");
            for (k, u) in x {
                same(u, &y[k], tol, &format!("{at}.{k}"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

/// `args` with `--robot FILE` gives the numbers of `args` alone.
fn file_is_built_in(args: &[&str], file: &str) {
    let path = robot(file);
    let mut with = args.to_vec();
    with.extend(["--robot", &path]);
    same(&json(args), &json(&with), 1e-12, &format!("{args:?}"));
}

#[test]
fn the_paper_snake_file_is_the_built_in_snake_on_every_command() {
    let gaits = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/gaits.csv");
    let gaits = gaits.to_str().unwrap();
    for file in ["three-link-snake.toml", "snake-on-platform.toml"] {
        file_is_built_in(
            &["snake", "connection", "--shape", "0.3,-0.7", "--format", "json"],
            file,
        );
        file_is_built_in(
            &[
                "snake",
                "gait",
                "--amplitude",
                "0.5,0.4",
                "--phase",
                "1",
                "--center",
                "0.6,-0.6",
                "--format",
                "json",
            ],
            file,
        );
        file_is_built_in(&["snake", "gait", "--batch", gaits, "--format", "json"], file);
        file_is_built_in(&["snake", "curvature", "--grid", "31", "--format", "json"], file);
    }
    let p = "snake-on-platform.toml";
    file_is_built_in(
        &["platform", "connection", "--shape", "0.3,-0.7", "--format", "json"],
        p,
    );
    file_is_built_in(
        &[
            "platform",
            "connection",
            "--shape",
            "0.3,-0.7",
            "--heading",
            "0.4",
            "--format",
            "json",
        ],
        p,
    );
    file_is_built_in(
        &[
            "platform",
            "inputs",
            "--amplitude",
            "0.5,0.5",
            "--phase",
            "-1.5",
            "--samples",
            "20",
            "--format",
            "json",
        ],
        p,
    );
    file_is_built_in(
        &[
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
            "20",
            "--format",
            "json",
        ],
        p,
    );
    file_is_built_in(
        &[
            "platform",
            "harmonic-balance",
            "--amplitude",
            "0.4,0.4",
            "--phase",
            "-1.5",
            "--format",
            "json",
        ],
        p,
    );
}

#[test]
fn the_paper_beanie_file_is_the_built_in_beanie_on_every_command() {
    let b = "beanie.toml";
    file_is_built_in(
        &[
            "beanie",
            "simulate",
            "--t-end",
            "30",
            "--initial",
            "phi=2",
            "--format",
            "json",
        ],
        b,
    );
    file_is_built_in(
        &[
            "beanie",
            "simulate",
            "--t-end",
            "30",
            "--platform",
            "rotated-sine",
            "--frequency",
            "1.3",
            "--format",
            "json",
        ],
        b,
    );
    file_is_built_in(
        &[
            "beanie",
            "sweep",
            "--frequencies",
            "0.6:1.8:3",
            "--t-end",
            "40",
            "--format",
            "json",
        ],
        b,
    );
    file_is_built_in(&["beanie", "stability", "--format", "json"], b);
}

#[test]
fn a_four_link_snake_runs_through_the_snake_commands() {
    let four = robot("four-link-snake.toml");
    let c = json(&[
        "snake",
        "connection",
        "--robot",
        &four,
        "--shape",
        "0.3,-0.2,0.1",
        "--format",
        "json",
    ]);
    assert_eq!(c["A"].as_array().unwrap().len(), 3);
    assert_eq!(c["A"][0].as_array().unwrap().len(), 3);
    assert_eq!(c["pairs"], serde_json::json!([[1, 2], [1, 3], [2, 3]]));
    assert_eq!(c["dA"].as_array().unwrap().len(), 3);
    // dA_ij = ∂A_j/∂b_i − ∂A_i/∂b_j by central differences of A
    let a = |b: [f64; 3]| {
        let shape = format!("{},{},{}", b[0], b[1], b[2]);
        json(&[
            "snake",
            "connection",
            "--robot",
            &four,
            "--shape",
            &shape,
            "--format",
            "json",
        ])["A"]
            .clone()
    };
    let h = 1e-5;
    let b0 = [0.3, -0.2, 0.1];
    for (k, (i, j)) in [(0, 1), (0, 2), (1, 2)].into_iter().enumerate() {
        let step = |m: usize, s: f64| {
            let mut b = b0;
            b[m] += s;
            a(b)
        };
        let (ip, im, jp, jm) = (step(i, h), step(i, -h), step(j, h), step(j, -h));
        for r in 0..3 {
            let fd = (f(&ip[r][j]) - f(&im[r][j])) / (2.0 * h) - (f(&jp[r][i]) - f(&jm[r][i])) / (2.0 * h);
            let exact = f(&c["dA"][k][r]);
            assert!(
                (fd - exact).abs() < 1e-6 * (1.0 + exact.abs()),
                "dA_{}{} row {r}: {fd} vs {exact}",
                i + 1,
                j + 1
            );
        }
    }
    // a three-joint gait: the rotation is exactly the loop integral of A_θ, and the Stokes
    // estimate of the rotation is exact (the θ row is abelian)
    let g = json(&[
        "snake",
        "gait",
        "--robot",
        &four,
        "--amplitude",
        "0.15,0.15,0.15",
        "--phase",
        "1,2",
        "--center",
        "0.5,-0.1,-0.7",
        "--format",
        "json",
    ]);
    let (d, st) = (&g["displacement"], &g["stokes"]);
    assert!((f(&d[2]) - f(&g["loop_integral"][2])).abs() < 1e-9);
    assert!((f(&d[2]) - f(&st[2])).abs() < 1e-8, "{g}");
    // the same gait as a Fourier file
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("gait.json");
    std::fs::write(&file, serde_json::to_string(&g["gait"]).unwrap()).unwrap();
    let g2 = json(&[
        "snake",
        "gait",
        "--robot",
        &four,
        "--gait",
        file.to_str().unwrap(),
        "--format",
        "json",
    ]);
    same(&g["displacement"], &g2["displacement"], 1e-12, "gait file");
    // a slice of the curvature, through the figure
    let out = dir.path().join("curv");
    let s = json(&[
        "snake",
        "curvature",
        "--robot",
        &four,
        "--slice",
        "1,3",
        "--fix",
        "2=0.2",
        "--grid",
        "41",
        "--out",
        out.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(s["slice"]["axes"], serde_json::json!(["alpha1", "alpha3"]));
    assert_eq!(f(&s["slice"]["fixed"]["alpha2"]), 0.2);
    let csv = std::fs::read_to_string(out.join("curvature.csv")).unwrap();
    assert!(csv.starts_with("alpha1,alpha3,neg_dA_x"));
    assert!(out.join("curvature.png").exists());
}

#[test]
fn the_chaplygin_sleigh_straightens_out_through_the_command_line() {
    // mass 1, inertia 0.5, blade 0.5 behind: J = I + m a² = 0.75
    let (m, jj, a): (f64, f64, f64) = (1.0, 0.75, 0.5);
    let (v0, w0) = (0.5, 1.2);
    let init = format!("sleigh.xd={v0},sleigh.yd={},sleigh.thetad={w0}", a * w0);
    let out = json(&[
        "beanie",
        "simulate",
        "--robot",
        &robot("chaplygin-sleigh.toml"),
        "--t-end",
        "40",
        "--initial",
        &init,
        "--format",
        "json",
    ]);
    assert_eq!(
        out["coordinates"],
        serde_json::json!([
            "sleigh.x",
            "sleigh.y",
            "sleigh.theta",
            "sleigh.xd",
            "sleigh.yd",
            "sleigh.thetad"
        ])
    );
    let e = 0.5 * m * (v0 * v0 + (a * w0) * (a * w0)) + 0.5 * 0.5 * w0 * w0;
    let c = (2.0 * e / m).sqrt();
    for s in out["samples"].as_array().unwrap() {
        let t = f(&s["t"]);
        assert!((f(&s["energy"]) - e).abs() < 1e-9, "energy at {t}");
        // J_LT = m v, v(t) = c tanh(a m c t / J + atanh(v0 / c))
        let v = c * (a * m * c * t / jj + (v0 / c).atanh()).tanh();
        assert!((f(&s["momenta"][0]["J_LT"]) - m * v).abs() < 1e-7, "J_LT at {t}");
    }
}

#[test]
fn a_damped_beanie_loses_the_energy_its_damper_dissipates() {
    let n = 2000;
    let times: Vec<String> = (0..=n).map(|k| format!("{}", 20.0 * k as f64 / n as f64)).collect();
    let out = json(&[
        "beanie",
        "simulate",
        "--robot",
        &robot("damped-beanie.toml"),
        "--t-end",
        "20",
        "--initial",
        "rotor.phi=2",
        "--times",
        &times.join(","),
        "--rtol",
        "1e-12",
        "--format",
        "json",
    ]);
    let names: Vec<&str> = out["coordinates"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    let k = names.iter().position(|c| *c == "rotor.phid").unwrap();
    let s = out["samples"].as_array().unwrap();
    let power: Vec<f64> = s.iter().map(|x| 0.1 * f(&x["state"][k]).powi(2)).collect();
    let h = 20.0 / n as f64;
    let work: f64 = (0..n)
        .step_by(2)
        .map(|i| h / 3.0 * (power[i] + 4.0 * power[i + 1] + power[i + 2]))
        .sum();
    let drop = f(&s[0]["energy"]) - f(&s[n]["energy"]);
    assert!(drop > 0.1);
    assert!((drop - work).abs() < 1e-6 * drop, "{drop} vs {work}");
    assert!(
        s.windows(2).all(|w| f(&w[1]["energy"]) <= f(&w[0]["energy"]) + 1e-12),
        "energy never rises"
    );
    // no stability result for it: the paper's reduction does not apply
    let st = locomech(&["beanie", "stability", "--robot", &robot("damped-beanie.toml")]);
    assert!(!st.status.success());
    assert!(String::from_utf8_lossy(&st.stderr).contains("reduction"));
}

#[test]
fn two_beanies_on_one_platform_run_on_the_general_engine() {
    let out = json(&[
        "beanie",
        "simulate",
        "--robot",
        &robot("two-beanies.toml"),
        "--t-end",
        "20",
        "--platform",
        "rotated-sine",
        "--frequency",
        "0.7",
        "--initial",
        "cart2.y=3",
        "--format",
        "json",
    ]);
    assert_eq!(out["momenta_of"].as_array().unwrap().len(), 2);
    assert_eq!(out["platform"]["leader"], "cart1");
    let last = out["samples"].as_array().unwrap().last().unwrap();
    assert!(last["state"].as_array().unwrap().iter().all(|v| f(v).is_finite()));
}

/// Bad robot files: one line on stderr naming the file, the key and the reason, exit status 2
/// or 1, never a panic.
#[test]
fn bad_robot_files_get_one_line_errors_naming_file_key_and_reason() {
    let dir = tempfile::tempdir().unwrap();
    let snake = std::fs::read_to_string(robot("three-link-snake.toml")).unwrap();
    let beanie = std::fs::read_to_string(robot("beanie.toml")).unwrap();
    let cases: Vec<(&str, String, &[&str], &str)> = vec![
        (
            "unknown-key",
            snake.replacen("length = 1.0", "lenght = 1.0", 1),
            &["snake", "connection", "--shape", "0,0"],
            "links[0].lenght",
        ),
        (
            "missing-key",
            beanie.replacen("mass = 0.5\n", "", 1),
            &["beanie", "stability"],
            "mass",
        ),
        (
            "zero-mass",
            beanie.replacen("mass = 0.5", "mass = 0.0", 1),
            &["beanie", "stability"],
            "bodies[0].mass",
        ),
        (
            "wheel-off-link",
            snake.replacen("wheel = {}", "wheel = { position = 0.9 }", 1),
            &["snake", "connection", "--shape", "0,0"],
            "links[0].wheel.position",
        ),
        (
            "no-such-body",
            beanie.replace("body = \"cart\"", "body = \"chassis\""),
            &["beanie", "stability"],
            "knife_edges[0].body",
        ),
        (
            "joint-to-nothing",
            beanie.replace("child = \"rotor\"", "child = \"wheel\""),
            &["beanie", "stability"],
            "joints[0].child",
        ),
        (
            "nan",
            snake.replacen("length = 1.0", "length = nan", 1),
            &["snake", "connection", "--shape", "0,0"],
            "links[0].length",
        ),
        (
            "four-wheels",
            format!("{snake}\n[[links]]\nlength = 1.0\nwheel = {{}}\n")
                .replace("[frame]\nkind = \"link\"\nlink = 1\n", ""),
            &["snake", "connection", "--shape", "0,0,0"],
            "over-constrain",
        ),
        (
            "not-toml",
            "kind = \"mechanical\"\nbodies = [".into(),
            &["beanie", "stability"],
            "line",
        ),
        ("wrong-kind", snake.clone(), &["beanie", "stability"], "kind"),
        (
            "mechanical-to-snake",
            beanie.clone(),
            &["snake", "connection", "--shape", "0,0"],
            "kind",
        ),
        (
            "no-platform",
            snake.clone(),
            &["platform", "connection", "--shape", "0,0"],
            "kind",
        ),
        (
            "overflowing-number",
            beanie.replacen("mass = 0.5", "mass = 1e309", 1),
            &["beanie", "stability"],
            "line 11",
        ),
        (
            "negative-inertia",
            beanie.replacen("inertia = 1.0", "inertia = -1.0", 1),
            &["beanie", "stability"],
            "bodies[0].inertia",
        ),
        (
            "duplicate-body",
            beanie.replace("name = \"rotor\"", "name = \"cart\""),
            &["beanie", "stability"],
            "bodies[1].name",
        ),
    ];
    for (name, text, args, key) in cases {
        let file = dir.path().join(format!("{name}.toml"));
        std::fs::write(&file, &text).unwrap();
        let mut a = args.to_vec();
        let path = file.to_str().unwrap();
        a.extend(["--robot", path]);
        let out = locomech(&a);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{name}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{name}: {err}");
        assert!(err.contains(path), "{name} names the file: {err}");
        assert!(err.contains(key), "{name} names {key}: {err}");
    }
    // special files
    for special in ["/dev/zero", "/dev/null"] {
        let out = locomech(&["snake", "connection", "--shape", "0,0", "--robot", special]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains(special) && err.trim_end().lines().count() == 1,
            "{err}"
        );
    }
    let out = locomech(&[
        "snake",
        "connection",
        "--shape",
        "0,0",
        "--robot",
        dir.path().to_str().unwrap(),
    ]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("folder"));
    // the shape must match the robot's joints
    let out = locomech(&[
        "snake",
        "connection",
        "--shape",
        "0,0",
        "--robot",
        &robot("four-link-snake.toml"),
    ]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("3 joints"));
    // --param and --robot together
    let out = locomech(&[
        "snake",
        "connection",
        "--shape",
        "0,0",
        "--param",
        "R=2",
        "--robot",
        &robot("three-link-snake.toml"),
    ]);
    assert_eq!(out.status.code(), Some(2));
}
