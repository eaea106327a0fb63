//! `locomech serve`: the explorer's JSON API on a real server bound to a free port on
//! 127.0.0.1 — every endpoint against the CLI command it mirrors, bad input, oversized
//! requests, 50 concurrent requests, a sweep that does not hold up a gait, cancellation, the
//! job cap, and a clean stop on SIGINT.

use crate::common::{f, json};
use serde_json::{Value, json};
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// A running `locomech serve --port 0`, stopped when dropped.
struct Server {
    child: Child,
    base: String,
    /// What the server wrote on stderr after its first line.
    log: Arc<Mutex<Vec<String>>>,
}

impl Server {
    fn start(extra: &[&str]) -> Self {
        let mut child = Command::new(env!("CARGO_BIN_EXE_locomech"))
            .args(["serve", "--port", "0"])
            .args(extra)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("the binary runs");
        let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
        let first = lines.next().expect("a first line").unwrap();
        let base = first
            .split("http://")
            .nth(1)
            .and_then(|s| s.split('/').next())
            .map(|a| format!("http://{a}"))
            .unwrap_or_else(|| panic!("no address in {first:?}"));
        // keep draining stderr, so the server never blocks on a full pipe
        let log = Arc::new(Mutex::new(Vec::new()));
        let sink = log.clone();
        std::thread::spawn(move || {
            for line in lines.map_while(Result::ok) {
                sink.lock().unwrap().push(line);
            }
        });
        Self { child, base, log }
    }

    fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    fn post(&self, path: &str, body: &str) -> (u16, Value) {
        answer(
            ureq::post(&self.url(path))
                .set("Content-Type", "application/json")
                .send_string(body),
        )
    }

    fn get(&self, path: &str) -> (u16, Value) {
        answer(ureq::get(&self.url(path)).call())
    }

    fn delete(&self, path: &str) -> (u16, Value) {
        answer(ureq::delete(&self.url(path)).call())
    }

    /// Reads a job's event stream to its end: the names of the events, and the last one's data.
    fn events(&self, id: u64) -> (Vec<String>, Value) {
        let res = ureq::get(&self.url(&format!("/api/jobs/{id}/events"))).call().unwrap();
        assert_eq!(res.header("content-type"), Some("text/event-stream"));
        let mut names = Vec::new();
        let mut last = Value::Null;
        for line in BufReader::new(res.into_reader()).lines() {
            let line = line.unwrap();
            if let Some(name) = line.strip_prefix("event: ") {
                names.push(name.to_string());
            } else if let Some(data) = line.strip_prefix("data: ") {
                last = serde_json::from_str(data).unwrap();
                if ["done", "cancelled", "failed"].contains(&names.last().map_or("", String::as_str)) {
                    break;
                }
            }
        }
        (names, last)
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn answer(r: Result<ureq::Response, ureq::Error>) -> (u16, Value) {
    match r {
        Ok(res) => (res.status(), res.into_json().unwrap()),
        Err(ureq::Error::Status(code, res)) => (code, res.into_json().unwrap()),
        Err(e) => panic!("transport error: {e}"),
    }
}

/// The one-line error message the CLI prints for `args`.
fn cli_error(args: &[&str]) -> String {
    let out = crate::common::locomech(args);
    assert!(!out.status.success(), "{args:?} should fail");
    let text = String::from_utf8_lossy(&out.stderr).trim().to_string();
    text.strip_prefix("error: ").unwrap_or(&text).to_string()
}

#[test]
fn every_endpoint_answers_as_its_cli_command() {
    let s = Server::start(&[]);
    let (code, info) = s.get("/api/info");
    assert_eq!(code, 200);
    assert_eq!(
        info["snake"]["frames"],
        json!(["link1", "middle", "minimum-perturbation"])
    );
    assert_eq!(info["limits"]["max_grid"], json!(401));

    // the page and its assets, embedded
    for (path, kind) in [
        ("/", "text/html"),
        ("/app.js", "text/javascript"),
        ("/style.css", "text/css"),
    ] {
        let res = ureq::get(&s.url(path)).call().unwrap();
        assert!(res.content_type().starts_with(kind), "{path}: {}", res.content_type());
        assert!(res.into_string().unwrap().len() > 1000, "{path} has content");
    }

    let (code, conn) = s.post("/api/snake/connection", r#"{"shape": [0.5, -0.5], "frame": "middle"}"#);
    assert_eq!(code, 200);
    assert_eq!(
        conn,
        json(&[
            "snake",
            "connection",
            "--shape",
            "0.5,-0.5",
            "--frame",
            "middle",
            "--format",
            "json"
        ])
    );

    let gait = r#"{"amplitude": [0.3, 0.3], "phase": 1.2, "center": [0.5, -0.5]}"#;
    let (code, g) = s.post("/api/snake/gait", gait);
    assert_eq!(code, 200);
    let cli = json(&[
        "snake",
        "gait",
        "--amplitude",
        "0.3,0.3",
        "--phase",
        "1.2",
        "--center",
        "0.5,-0.5",
        "--format",
        "json",
    ]);
    assert_eq!(g, cli);

    // the trajectory: one period later the pose is the gait's displacement, and the links join
    let (code, t) = s.post(
        "/api/snake/trajectory",
        r#"{"amplitude": [0.3, 0.3], "phase": 1.2, "center": [0.5, -0.5], "cycles": 2, "samples": 50}"#,
    );
    assert_eq!(code, 200);
    assert_eq!(t["t"].as_array().unwrap().len(), 101);
    let pose = &t["pose"][50];
    for k in 0..3 {
        assert!(
            (f(&pose[k]) - f(&g["displacement"][k])).abs() < 1e-7,
            "pose after one period {pose} against g(T) {}",
            g["displacement"]
        );
    }
    let lengths: Vec<f64> = t["lengths"].as_array().unwrap().iter().map(f).collect();
    for links in t["links"].as_array().unwrap() {
        let l = links.as_array().unwrap();
        assert_eq!(l.len(), 3);
        for i in 0..2 {
            let end = |j: usize, sign: f64| {
                let (x, y, h) = (f(&l[j][0]), f(&l[j][1]), f(&l[j][2]));
                [
                    x + sign * lengths[j] / 2.0 * h.cos(),
                    y + sign * lengths[j] / 2.0 * h.sin(),
                ]
            };
            let (a, b) = (end(i, 1.0), end(i + 1, -1.0));
            assert!((a[0] - b[0]).hypot(a[1] - b[1]) < 1e-12, "links {i} and {} meet", i + 1);
        }
    }
    // sample 0: the body frame at the origin, link 1's centre there (the link-1 frame)
    assert!(f(&t["links"][0][0][0]).abs() < 1e-15 && f(&t["links"][0][0][1]).abs() < 1e-15);

    // the curvature map: every value is the CLI's
    let (code, m) = s.post("/api/snake/curvature", r#"{"grid": 31}"#);
    assert_eq!(code, 200);
    let cli = json(&["snake", "curvature", "--grid", "31", "--format", "json"]);
    let points = cli["points"].as_array().unwrap();
    assert_eq!(points.len(), 31 * 31);
    assert_eq!(m["masked"], cli["summary"]["masked"]);
    for (k, p) in points.iter().enumerate() {
        for (i, c) in ["neg_dA_x", "neg_dA_y", "neg_dA_theta"].iter().enumerate() {
            let (a, b) = (&m["values"][c][k], &p["neg_dA"][i]);
            match (a.as_f64(), b.as_f64()) {
                (Some(a), Some(b)) => assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{c} at {k}: {a} vs {b}"),
                _ => assert!(a.is_null() && b.is_null(), "{c} at {k}: {a} vs {b}"),
            }
        }
    }

    // a map asked again comes from the cache, the same; another frame or range is another map
    assert_eq!(s.post("/api/snake/curvature", r#"{"grid": 31}"#).1, m);
    let (_, middle) = s.post("/api/snake/curvature", r#"{"grid": 31, "frame": "middle"}"#);
    let cli = json(&[
        "snake",
        "curvature",
        "--grid",
        "31",
        "--frame",
        "middle",
        "--format",
        "json",
    ]);
    let k = 31 * 7 + 20;
    assert_ne!(middle["values"]["neg_dA_x"][k], m["values"]["neg_dA_x"][k]);
    let b = f(&cli["points"][k]["neg_dA"][0]);
    assert!((f(&middle["values"]["neg_dA_x"][k]) - b).abs() <= 1e-12 * b.abs().max(1.0));
    let (_, one) = s.post(
        "/api/snake/curvature",
        r#"{"grid": 31, "components": ["neg_dA_theta"]}"#,
    );
    assert_eq!(one["values"].as_object().unwrap().len(), 1);
    assert_eq!(one["values"]["neg_dA_theta"], m["values"]["neg_dA_theta"]);
    let (_, narrow) = s.post("/api/snake/curvature", r#"{"grid": 31, "range": [-1, 1]}"#);
    assert_eq!(narrow["grid"]["lo"], json!(-1.0));
    assert_ne!(narrow["values"]["neg_dA_x"][k], m["values"]["neg_dA_x"][k]);

    // a beanie simulation: the CLI's document
    let (code, sim) = s.post(
        "/api/beanie/simulate",
        r#"{"params": {"C": 0.5}, "platform": "rotated-sine", "amplitude": 0.5, "frequency": 1.2, "t_end": 30, "samples": 101}"#,
    );
    assert_eq!(code, 200);
    let cli = json(&[
        "beanie",
        "simulate",
        "--param",
        "C=0.5",
        "--platform",
        "rotated-sine",
        "--amplitude",
        "0.5",
        "--frequency",
        "1.2",
        "--t-end",
        "30",
        "--format",
        "json",
    ]);
    assert!(sim == cli, "the simulation differs from the CLI's");

    let (code, st) = s.post("/api/beanie/stability", r#"{"params": {"k": 2}, "phi0": 2.5}"#);
    assert_eq!(code, 200, "{st}");
    assert_eq!(
        st,
        json(&[
            "beanie",
            "stability",
            "--param",
            "k=2",
            "--phi0",
            "2.5",
            "--format",
            "json"
        ])
    );

    // a sweep job: progress events, then the CLI's sweep
    let (code, job) = s.post(
        "/api/beanie/sweep",
        r#"{"frequencies": "0.8:1.3:6", "t_end": 60, "amplitude": 0.5}"#,
    );
    assert_eq!(code, 202);
    let id = job["id"].as_u64().unwrap();
    let (names, last) = s.events(id);
    assert_eq!(names.last().map(String::as_str), Some("done"), "{names:?}");
    assert!(names.iter().all(|n| n == "progress" || n == "done"), "{names:?}");
    let cli = json(&[
        "beanie",
        "sweep",
        "--frequencies",
        "0.8:1.3:6",
        "--t-end",
        "60",
        "--amplitude",
        "0.5",
        "--format",
        "json",
    ]);
    assert!(
        last["result"] == cli,
        "the sweep differs from the CLI's: {} against {cli}",
        last["result"]
    );
    let (code, st) = s.get(&format!("/api/jobs/{id}"));
    assert_eq!((code, &st["state"], &st["done"]), (200, &json!("done"), &json!(6)));
}

/// The largest drift of the centre of mass of platform and links, `M_p x_p + M_l Σ x_k`, over
/// a motion answer, relative to the path's extent.
fn centre_of_mass_drift(m: &Value, ml: f64, mp: f64) -> f64 {
    let com: Vec<[f64; 2]> = (0..m["t"].as_array().unwrap().len())
        .map(|k| {
            let p = &m["platform"][k];
            let links = m["links"][k].as_array().unwrap();
            let mut c = [mp * f(&p[0]), mp * f(&p[1])];
            for l in links {
                c[0] += ml * f(&l[0]);
                c[1] += ml * f(&l[1]);
            }
            c
        })
        .collect();
    let extent = m["links"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| f(&l[0][0]).hypot(f(&l[0][1])))
        .fold(0.0, f64::max);
    com.iter()
        .map(|c| (c[0] - com[0][0]).hypot(c[1] - com[0][1]))
        .fold(0.0, f64::max)
        / (extent * (mp + 3.0 * ml))
}

#[test]
fn the_platform_endpoints_answer_as_the_cli_and_conserve_momentum() {
    let s = Server::start(&[]);
    let (code, c) = s.post(
        "/api/platform/connection",
        r#"{"shape": [0.4, -0.2], "heading": 0.3, "params": {"Mp": 2}}"#,
    );
    assert_eq!(code, 200, "{c}");
    assert_eq!(
        c,
        json(&[
            "platform",
            "connection",
            "--shape",
            "0.4,-0.2",
            "--heading",
            "0.3",
            "--param",
            "Mp=2",
            "--format",
            "json",
        ])
    );
    let (code, i) = s.post(
        "/api/platform/inputs",
        r#"{"amplitude": [1, 1], "phase": -1.5707963267948966, "samples": 40, "params": {"Ml": 2}}"#,
    );
    assert_eq!(code, 200, "{i}");
    let cli = json(&[
        "platform",
        "inputs",
        "--amplitude",
        "1,1",
        "--phase=-1.5707963267948966",
        "--samples",
        "40",
        "--param",
        "Ml=2",
        "--format",
        "json",
    ]);
    assert!(i == cli, "the inputs differ from the CLI's");

    let (code, hb) = s.post(
        "/api/platform/harmonic-balance",
        r#"{"amplitude": [0.3, 0.3], "phase": 1.0, "center": [0.5, -0.5]}"#,
    );
    assert_eq!(code, 200, "{hb}");
    assert_eq!(
        hb,
        json(&[
            "platform",
            "harmonic-balance",
            "--amplitude",
            "0.3,0.3",
            "--phase",
            "1.0",
            "--center",
            "0.5,-0.5",
            "--format",
            "json",
        ])
    );
    let (code, d) = s.post(
        "/api/platform/drive",
        r#"{"shape0": [-0.6, -0.15], "amplitude": 0.0005, "frequency": 1, "phase": 1.57, "phase_rate": 0.0314, "t_end": 10, "dt": 0.5}"#,
    );
    assert_eq!(code, 200, "{d}");
    let cli = json(&[
        "platform",
        "drive",
        "--shape0=-0.6,-0.15",
        "--amplitude",
        "0.0005",
        "--frequency",
        "1",
        "--phase",
        "1.57",
        "--phase-rate",
        "0.0314",
        "--t-end",
        "10",
        "--dt",
        "0.5",
        "--format",
        "json",
    ]);
    assert!(d == cli, "the drive differs from the CLI's: {d} against {cli}");

    // d(−A_ext) on a grid: the CLI's value at a grid point; det A_ext vanishes on α1 = −α2
    let (code, m) = s.post("/api/platform/curvature", r#"{"grid": 21}"#);
    assert_eq!(code, 200, "{m}");
    let axis: Vec<f64> = m["axis"].as_array().unwrap().iter().map(f).collect();
    let (i1, i2) = (14, 3);
    let at = json(&[
        "platform",
        "connection",
        "--shape",
        &format!("{:?},{:?}", axis[i1], axis[i2]),
        "--format",
        "json",
    ]);
    for (k, c) in ["neg_dA_ext_u", "neg_dA_ext_v"].iter().enumerate() {
        let (a, b) = (f(&m["values"][c][i2 * 21 + i1]), -f(&at["dA_ext"][k]));
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{c}: {a} vs {b}");
    }
    // (the centre is also on α1 = α2, where A_int is singular: masked)
    let anti: Vec<f64> = (0..21)
        .filter_map(|k| m["values"]["det_normalised"][k * 21 + (20 - k)].as_f64())
        .collect();
    assert_eq!(anti.len(), 20);
    assert!(
        anti.iter().all(|d| d.abs() < 1e-12),
        "det A_ext on the anti-diagonal: {anti:?}"
    );

    // the motion: platform and links keep their centre of mass (zero momentum from rest), to the
    // trapezoidal rule's second order in the sample spacing
    let motion = |samples: usize| {
        let (code, m) = s.post(
            "/api/platform/motion",
            &format!(
                r#"{{"amplitude": [1, 1], "phase": -1.5707963267948966, "cycles": 2, "samples": {samples}, "params": {{"Ml": 1.5, "Mp": 2}}}}"#
            ),
        );
        assert_eq!(code, 200, "{m}");
        m
    };
    let (coarse, fine) = (motion(60), motion(240));
    let (e1, e2) = (
        centre_of_mass_drift(&coarse, 1.5, 2.0),
        centre_of_mass_drift(&fine, 1.5, 2.0),
    );
    assert!(e2 < 2e-4, "centre of mass drifts by {e2:e}");
    assert!(e1 / e2 > 10.0, "second order: {e1:e} → {e2:e}");
    // the robot relative to the platform is the kinematic snake's motion
    let (_, t) = s.post(
        "/api/snake/trajectory",
        r#"{"amplitude": [1, 1], "phase": -1.5707963267948966, "cycles": 2, "samples": 60, "rtol": 1e-11}"#,
    );
    let (a, b) = (coarse["pose"].as_array().unwrap(), t["pose"].as_array().unwrap());
    assert_eq!(a.len(), b.len());
    for (p, q) in a.iter().zip(b) {
        for k in 0..3 {
            assert!((f(&p[k]) - f(&q[k])).abs() < 1e-9, "pose {p} against the snake's {q}");
        }
    }
}

#[test]
fn bad_input_is_a_400_with_the_clis_message() {
    let s = Server::start(&[]);
    let bad = |path: &str, body: &str| {
        let (code, v) = s.post(path, body);
        assert_eq!(code, 400, "{path} {body}: {v}");
        let msg = v["error"].as_str().unwrap().to_string();
        assert!(!msg.is_empty() && !msg.contains('\n'), "{msg:?}");
        msg
    };
    // the library's and the CLI's messages, word for word
    assert_eq!(
        bad(
            "/api/snake/gait",
            r#"{"amplitude": [1, 1], "phase": 0, "frequency": -1}"#
        ),
        cli_error(&["snake", "gait", "--amplitude", "1,1", "--phase", "0", "--frequency=-1"])
    );
    // a gait through the singular set at a slant cannot be executed
    assert_eq!(
        bad(
            "/api/snake/gait",
            r#"{"amplitude": [0.6, 0.4], "phase": 1.2, "center": [0.1, -0.3]}"#
        ),
        cli_error(&[
            "snake",
            "gait",
            "--amplitude",
            "0.6,0.4",
            "--phase",
            "1.2",
            "--center",
            "0.1,-0.3"
        ])
    );
    assert_eq!(
        bad("/api/beanie/simulate", r#"{"params": {"m": -1}}"#),
        cli_error(&["beanie", "simulate", "--param", "m=-1", "--t-end", "10"])
    );
    assert_eq!(
        bad("/api/snake/gait", r#"{"amplitude": [1, 1], "phase": 0, "rtol": 0.5}"#),
        cli_error(&["snake", "gait", "--amplitude", "1,1", "--phase", "0", "--rtol", "0.5"])
    );
    assert_eq!(
        bad("/api/beanie/simulate", r#"{"platform": "rotated-sine"}"#),
        "a driven platform needs frequency"
    );
    // malformed requests name what is wrong
    assert!(bad("/api/snake/gait", "{").contains("invalid request"));
    assert!(
        bad("/api/snake/gait", r#"{"amplitude": [1, 1], "phase": 0, "speed": 2}"#).contains("unknown field `speed`")
    );
    assert!(bad("/api/snake/gait", r#"{"amplitude": [1], "phase": 0}"#).contains("invalid length 1"));
    assert!(bad("/api/snake/gait", r#"{"amplitude": [1e400, 1], "phase": 0}"#).contains("number out of range"));
    assert!(bad("/api/snake/connection", r#"{"shape": [0.3, 0.3]}"#).contains("singular"));
    assert!(bad("/api/snake/curvature", r#"{"frame": "tail"}"#).contains("invalid frame 'tail'"));
    assert!(bad("/api/snake/curvature", r#"{"grid": 1}"#).contains("grid"));
    assert!(bad("/api/snake/curvature", r#"{"components": ["neg_dA_z"]}"#).contains("invalid component 'neg_dA_z'"));
    assert!(bad("/api/platform/curvature", r#"{"components": ["det"]}"#).contains("invalid component 'det'"));
    assert_eq!(
        bad("/api/beanie/stability", r#"{"params": {"B": 0}}"#),
        cli_error(&["beanie", "stability", "--param", "B=0"])
    );
    assert_eq!(
        bad(
            "/api/platform/drive",
            r#"{"shape0": [0.3, -0.4], "amplitude": 0.5, "frequency": -1, "phase": 0, "t_end": 4}"#
        ),
        "invalid frequency '-1.0': must be positive"
    );
    assert!(
        bad(
            "/api/platform/inputs",
            r#"{"amplitude": [1, 1], "phase": 0, "params": {"Mp": 0}}"#
        )
        .contains("Mp")
    );
    assert!(bad("/api/beanie/simulate", r#"{"platform": "wobbly"}"#).contains("invalid platform 'wobbly'"));
    assert!(bad("/api/beanie/simulate", r#"{"params": {"q": 1}}"#).contains("unknown parameter 'q'"));
    assert!(bad("/api/beanie/sweep", r#"{"frequencies": "2:1:10"}"#).contains("invalid frequencies"));
    assert!(bad("/api/beanie/sweep", r#"{"frequencies": "0.1:1:10", "t_end": 20}"#).contains("three forcing periods"));
    assert!(
        bad(
            "/api/snake/trajectory",
            r#"{"amplitude": [1, 1], "phase": 0, "cycles": 0}"#
        )
        .contains("cycles")
    );
    // not found, wrong method
    assert_eq!(s.get("/api/nothing").0, 404);
    assert_eq!(s.get("/api/jobs/999").0, 404);
    assert_eq!(s.delete("/api/jobs/x").0, 404);
    let (code, v) = s.get("/api/snake/gait");
    assert_eq!(code, 405);
    assert!(v["error"].as_str().unwrap().contains("does not take that method"));
    // the server is still there
    assert_eq!(s.get("/api/info").0, 200);
}

#[test]
fn extreme_magnitudes_get_answers_or_one_line_errors() {
    let s = Server::start(&[]);
    for (path, body, want) in [
        ("/api/snake/gait", r#"{"amplitude": [1e300, 1], "phase": 0}"#, 400),
        (
            "/api/snake/gait",
            r#"{"amplitude": [1e-300, 1e-300], "phase": 1, "center": [0.5, -0.5]}"#,
            200,
        ),
        ("/api/snake/gait", r#"{"amplitude": [1e-300, 1e-300], "phase": 1}"#, 400),
        (
            "/api/snake/gait",
            r#"{"amplitude": [1, 1], "phase": 0, "frequency": 1e-300}"#,
            400,
        ),
        ("/api/snake/connection", r#"{"shape": [1e300, -1e-300]}"#, 200),
        ("/api/snake/curvature", r#"{"grid": 41, "range": [-1e300, 1e300]}"#, 200),
        (
            "/api/beanie/simulate",
            r#"{"initial": {"phi": 1e308}, "t_end": 10}"#,
            400,
        ),
        (
            "/api/beanie/simulate",
            r#"{"params": {"m": 1e300, "B": 1e-300}, "t_end": 10}"#,
            400,
        ),
        (
            "/api/beanie/simulate",
            r#"{"params": {"m": 1e-3, "B": 1e3}, "t_end": 10}"#,
            200,
        ),
        ("/api/beanie/sweep", r#"{"frequencies": "1e-300:1e300:10"}"#, 400),
        (
            "/api/platform/connection",
            r#"{"shape": [1e300, 0], "params": {"Mp": 1e300}}"#,
            200,
        ),
        (
            "/api/snake/gait",
            &format!("{}1{}", "[".repeat(10_000), "]".repeat(10_000)),
            400,
        ),
    ] {
        let (code, v) = s.post(path, body);
        assert_eq!(code, want, "{path} {}: {v}", &body[..body.len().min(80)]);
        if code == 400 {
            assert!(!v["error"].as_str().unwrap().contains('\n'), "{v}");
        } else {
            // every number of an answer is finite (JSON has no NaN: a non-finite value would be null)
            let text = v.to_string();
            assert!(!text.contains("NaN") && !text.contains("inf"), "{path}: {text:.200}");
        }
    }
    assert_eq!(s.get("/api/jobs/99999999999999999999999").0, 404);
    assert_eq!(s.get("/api/info").0, 200);
    // a second server on the same port says why it cannot start
    let port = s.base.rsplit(':').next().unwrap();
    let out = crate::common::locomech(&["serve", "--port", port]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("could not listen on 127.0.0.1:") && err.lines().count() == 1,
        "{err}"
    );
}

#[test]
fn oversized_requests_are_refused_naming_the_limit() {
    let s = Server::start(&[]);
    let huge = format!(
        r#"{{"amplitude": [1, 1], "phase": 0, "pad": "{}"}}"#,
        "x".repeat(100_000)
    );
    let (code, v) = s.post("/api/snake/gait", &huge);
    assert_eq!(code, 413, "{v}");
    assert!(v["error"].as_str().unwrap().contains("65536 bytes"), "{v}");
    for (path, body, limit) in [
        ("/api/snake/curvature", r#"{"grid": 402}"#, "limit of 401"),
        ("/api/beanie/simulate", r#"{"t_end": 5000}"#, "limit of 2000.0"),
        ("/api/beanie/simulate", r#"{"samples": 1000000}"#, "limit of 20000"),
        ("/api/beanie/sweep", r#"{"frequencies": "0.5:2:5000"}"#, "limit of 1000"),
        (
            "/api/beanie/sweep",
            r#"{"frequencies": "0.5:2:10", "t_end": 3000}"#,
            "limit of 2000.0",
        ),
        (
            "/api/beanie/sweep",
            r#"{"frequencies": "50:100:1000", "t_end": 2000}"#,
            "forcing periods in all",
        ),
        (
            "/api/platform/drive",
            r#"{"shape0": [0.3, -0.4], "amplitude": 0.5, "frequency": 1, "phase": 0, "t_end": 2000, "dt": 0.01}"#,
            "limit of 20000",
        ),
        (
            "/api/beanie/simulate",
            r#"{"platform": "rotated-sine", "frequency": 1000, "t_end": 2000}"#,
            "forcing periods, over the limit of 1e5",
        ),
        (
            "/api/snake/trajectory",
            r#"{"amplitude": [1, 1], "phase": 0, "cycles": 10, "samples": 5000}"#,
            "limit of 20000 samples",
        ),
    ] {
        let (code, v) = s.post(path, body);
        assert_eq!(code, 422, "{path} {body}: {v}");
        assert!(v["error"].as_str().unwrap().contains(limit), "{path}: {v}");
    }
}

#[test]
fn fifty_concurrent_requests_get_their_own_answers() {
    let s = Server::start(&[]);
    let body = |k: usize| {
        format!(
            r#"{{"amplitude": [{}, 0.5], "phase": 1.0, "center": [0.2, -0.4]}}"#,
            0.2 + 0.01 * k as f64
        )
    };
    let expected: Vec<Value> = (0..50).map(|k| s.post("/api/snake/gait", &body(k)).1).collect();
    let answers: Vec<(u16, Value)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..50)
            .map(|k| {
                let (s, b) = (&s, body(k));
                scope.spawn(move || s.post("/api/snake/gait", &b))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (k, (code, v)) in answers.iter().enumerate() {
        assert_eq!(*code, 200, "{v}");
        assert_eq!(v, &expected[k], "request {k}");
    }
}

/// Starts a sweep long enough to cancel (or to outlast a gait request).
fn long_sweep(s: &Server) -> u64 {
    let (code, job) = s.post("/api/beanie/sweep", r#"{"frequencies": "0.9:1.4:1000", "t_end": 2000}"#);
    assert_eq!(code, 202, "{job}");
    job["id"].as_u64().unwrap()
}

#[test]
fn a_sweep_neither_blocks_a_gait_nor_outlives_its_cancellation() {
    let s = Server::start(&[]);
    let id = long_sweep(&s);
    // a gait answers while the sweep runs
    let (code, _) = s.post("/api/snake/gait", r#"{"amplitude": [1, 1], "phase": -1.5}"#);
    assert_eq!(code, 200);
    let (_, st) = s.get(&format!("/api/jobs/{id}"));
    assert_eq!(
        st["state"], "running",
        "the sweep was still running when the gait answered"
    );
    // a second sweep fits, a third does not
    let second = long_sweep(&s);
    let (code, v) = s.post("/api/beanie/sweep", r#"{"frequencies": "0.9:1.4:10"}"#);
    assert_eq!(code, 429, "{v}");
    assert!(v["error"].as_str().unwrap().contains("2 sweeps are running"));
    // cancel both: their streams end with `cancelled` and their slots are free again
    let started = Instant::now();
    for job in [id, second] {
        let (code, v) = s.delete(&format!("/api/jobs/{job}"));
        assert_eq!((code, &v["cancelled"]), (200, &json!(true)), "{v}");
    }
    for job in [id, second] {
        let (names, last) = s.events(job);
        assert_eq!(names.last().map(String::as_str), Some("cancelled"), "{names:?}");
        assert!(f(&last["done"]) < f(&last["total"]), "{last}");
    }
    assert!(
        started.elapsed() < Duration::from_secs(30),
        "cancelled in {:?}",
        started.elapsed()
    );
    let (code, st) = s.get(&format!("/api/jobs/{id}"));
    assert_eq!((code, &st["state"]), (200, &json!("cancelled")));
    let (code, v) = s.post("/api/beanie/sweep", r#"{"frequencies": "1:1.2:3", "t_end": 30}"#);
    assert_eq!(code, 202, "{v}");
    let (names, _) = s.events(v["id"].as_u64().unwrap());
    assert_eq!(names.last().map(String::as_str), Some("done"));
}

#[test]
fn ctrl_c_stops_the_server_cleanly_even_mid_sweep() {
    let mut s = Server::start(&["--verbose"]);
    long_sweep(&s);
    // --verbose: one line per request
    assert_eq!(s.post("/api/snake/curvature", r#"{"grid": 5000}"#).0, 422);
    let log = s.log.clone();
    let logged = move |needle: &str| log.lock().unwrap().iter().any(|l| l.starts_with(needle));
    let started = Instant::now();
    while !(logged("POST /api/beanie/sweep 202 ") && logged("POST /api/snake/curvature 422 ")) {
        assert!(
            started.elapsed() < Duration::from_secs(10),
            "{:?}",
            s.log.lock().unwrap()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let pid = libc::pid_t::try_from(s.child.id()).unwrap();
    // SIGINT, as Ctrl-C sends
    #[allow(unsafe_code)]
    // SAFETY: kill(2) on our own child's pid, which has not been reaped
    let rc = unsafe { libc::kill(pid, libc::SIGINT) };
    assert_eq!(rc, 0);
    let started = Instant::now();
    let status = loop {
        if let Some(st) = s.child.try_wait().unwrap() {
            break st;
        }
        assert!(started.elapsed() < Duration::from_secs(20), "the server did not stop");
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(status.success(), "{status:?}");
    // the port is free again
    let addr = s.base.trim_start_matches("http://").to_string();
    assert!(
        std::net::TcpStream::connect(&addr).is_err(),
        "still listening on {addr}"
    );
}

#[test]
fn robot_files_choose_the_snake_and_more_joints_are_refused_at_start() {
    let robots = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/robots/");
    let out = crate::common::locomech(&[
        "serve",
        "--port",
        "0",
        "--robot",
        &format!("{robots}four-link-snake.toml"),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("two-joint chains") && err.contains("3 joints"), "{err}");
    let s = Server::start(&["--robot", &format!("{robots}purcell-swimmer.toml")]);
    let (code, info) = s.get("/api/info");
    assert_eq!(code, 200);
    assert!(
        info["snake"]["robot"]
            .as_str()
            .unwrap()
            .ends_with("purcell-swimmer.toml")
    );
    let (code, v) = s.post(
        "/api/snake/gait",
        r#"{"amplitude": [1, 1], "phase": 1, "frame": "middle"}"#,
    );
    assert_eq!(code, 400);
    assert!(v["error"].as_str().unwrap().contains("names its own body frame"), "{v}");
    let (code, g) = s.post("/api/snake/gait", r#"{"amplitude": [0.5, 0.5], "phase": 1}"#);
    assert_eq!(code, 200);
    let cli = json(&[
        "snake",
        "gait",
        "--robot",
        &format!("{robots}purcell-swimmer.toml"),
        "--amplitude",
        "0.5,0.5",
        "--phase",
        "1",
        "--format",
        "json",
    ]);
    assert_eq!(g, cli);
}
