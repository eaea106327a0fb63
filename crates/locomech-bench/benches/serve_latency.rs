//! Latency of the explorer's API (`locomech serve`) under concurrent clients:
//! `cargo bench -p locomech-bench --bench serve_latency` (after
//! `cargo build --release -p locomech-cli --features serve`).
//!
//! Starts `locomech serve --port 0` (`$LOCOMECH_BIN`, else the release binary of the target
//! folder), then with `$SERVE_CLIENTS` (default 10) client threads, each on its own keep-alive
//! connection, times each request from sending it to having read the whole answer:
//!
//! * a gait evaluation (`POST /api/snake/gait`, the amplitude changing with every request);
//! * the 201² `d(−A)` map (`POST /api/snake/curvature`), the same map (computed once, then
//!   answered from the server's map cache) and a distinct map every request (computed), with
//!   all three components and with the one the page shows;
//! * a 100-ω sweep (`POST /api/beanie/sweep`, T = 300) to its `done` event, while the other
//!   clients keep sending gait requests (whose latencies are reported too).
//!
//! Prints a markdown table: requests, median, 90th percentile and maximum in milliseconds.

#![allow(clippy::unwrap_used, clippy::expect_used)] // a benchmark: a failure is a failed run

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

fn binary() -> PathBuf {
    if let Ok(b) = std::env::var("LOCOMECH_BIN") {
        return b.into();
    }
    let target = std::env::var("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|_| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../target")));
    target.join("release").join("locomech")
}

fn gait(k: usize) -> String {
    format!(
        r#"{{"amplitude": [{}, 0.4], "phase": 1.1, "center": [0.5, -0.5]}}"#,
        0.3 + 0.0005 * (k % 1000) as f64
    )
}

/// `clients` threads sending `per_client` requests each (`make(client, k)`: path and body);
/// the latencies in milliseconds.
fn run(
    base: &str,
    clients: usize,
    per_client: usize,
    make: &(dyn Fn(usize, usize) -> (String, String) + Sync),
) -> Vec<f64> {
    let times = Mutex::new(Vec::with_capacity(clients * per_client));
    let barrier = std::sync::Barrier::new(clients);
    std::thread::scope(|s| {
        for c in 0..clients {
            let (times, barrier) = (&times, &barrier);
            s.spawn(move || {
                let agent = ureq::AgentBuilder::new().build();
                barrier.wait();
                for k in 0..per_client {
                    let (path, body) = make(c, k);
                    let t0 = Instant::now();
                    let res = agent
                        .post(&format!("{base}{path}"))
                        .set("Content-Type", "application/json")
                        .send_string(&body)
                        .unwrap_or_else(|e| panic!("{path}: {e}"));
                    let text = res.into_string().unwrap();
                    let dt = t0.elapsed().as_secs_f64() * 1e3;
                    assert!(text.len() > 2);
                    times.lock().unwrap().push(dt);
                }
            });
        }
    });
    times.into_inner().unwrap()
}

/// One sweep from its request to its `done` event (ms).
fn sweep(base: &str) -> f64 {
    let agent = ureq::AgentBuilder::new().build();
    let t0 = Instant::now();
    let job: serde_json::Value = agent
        .post(&format!("{base}/api/beanie/sweep"))
        .send_string(r#"{"frequencies": "0.3:2:100", "t_end": 300}"#)
        .unwrap()
        .into_json()
        .unwrap();
    let events = agent
        .get(&format!("{base}{}", job["events"].as_str().unwrap()))
        .call()
        .unwrap();
    let mut last = String::new();
    for line in BufReader::new(events.into_reader()).lines() {
        let line = line.unwrap();
        if let Some(name) = line.strip_prefix("event: ") {
            last = name.to_string();
        } else if line.starts_with("data: ") && ["done", "cancelled", "failed"].contains(&last.as_str()) {
            assert_eq!(last, "done", "{line}");
            let v: serde_json::Value = serde_json::from_str(&line["data: ".len()..]).unwrap();
            assert_eq!(v["result"]["points"].as_array().unwrap().len(), 100);
            break;
        }
    }
    t0.elapsed().as_secs_f64() * 1e3
}

fn row(name: &str, mut ms: Vec<f64>) -> String {
    ms.sort_by(f64::total_cmp);
    let n = ms.len();
    let median = if n % 2 == 1 {
        ms[n / 2]
    } else {
        0.5 * (ms[n / 2 - 1] + ms[n / 2])
    };
    let p90 = ms[((0.9 * n as f64) as usize).min(n - 1)];
    format!("| {name} | {n} | {median:.2} | {p90:.2} | {:.2} |", ms[n - 1])
}

fn main() {
    let clients: usize = std::env::var("SERVE_CLIENTS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10);
    let bin = binary();
    assert!(
        bin.exists(),
        "no binary at {} (cargo build --release -p locomech-cli --features serve)",
        bin.display()
    );
    let mut child = Command::new(&bin)
        .args(["serve", "--port", "0"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let first = lines.next().unwrap().unwrap();
    let base = format!(
        "http://{}",
        first.split("http://").nth(1).unwrap().split('/').next().unwrap()
    );
    std::thread::spawn(move || for _ in lines {});

    // warm-up
    run(&base, 1, 1, &|_, k| ("/api/snake/gait".into(), gait(k)));
    let gaits = run(&base, clients, 100, &|c, k| {
        ("/api/snake/gait".into(), gait(c * 1000 + k))
    });
    let same = run(&base, clients, 10, &|_, _| {
        ("/api/snake/curvature".into(), r#"{"grid": 201}"#.into())
    });
    let distinct = run(&base, clients, 10, &|c, k| {
        let lo = -1.5 - 1e-6 * (c * 1000 + k) as f64;
        (
            "/api/snake/curvature".into(),
            format!(r#"{{"grid": 201, "range": [{lo:?}, 1.5]}}"#),
        )
    });
    // what the page asks for: the one component it shows
    let page = run(&base, clients, 10, &|c, k| {
        let lo = -1.5 - 1e-6 * (c * 1000 + k + 500) as f64;
        (
            "/api/snake/curvature".into(),
            format!(r#"{{"grid": 201, "range": [{lo:?}, 1.5], "components": ["neg_dA_x"]}}"#),
        )
    });
    let (mut sweeps, during) = (Vec::new(), Mutex::new(Vec::new()));
    for _ in 0..5 {
        let stop = AtomicBool::new(false);
        std::thread::scope(|s| {
            for c in 1..clients {
                let (stop, during, base) = (&stop, &during, &base);
                s.spawn(move || {
                    let mut k = 0;
                    while !stop.load(Ordering::Relaxed) {
                        let t = run(base, 1, 1, &|_, _| ("/api/snake/gait".into(), gait(c * 1000 + k)));
                        during.lock().unwrap().extend(t);
                        k += 1;
                    }
                });
            }
            sweeps.push(sweep(&base));
            stop.store(true, Ordering::Relaxed);
        });
    }
    let _ = child.kill();
    let _ = child.wait();

    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!("{clients} concurrent clients (threads, keep-alive), {cores} cores; from request to the whole answer\n");
    println!("| workload | requests | median ms | p90 ms | max ms |");
    println!("|---|---:|---:|---:|---:|");
    println!("{}", row("gait evaluation (`POST /api/snake/gait`)", gaits));
    println!(
        "{}",
        row("201² `d(−A)` map, the same map (cached after the first)", same)
    );
    println!(
        "{}",
        row("201² `d(−A)` map, a distinct map every request (computed)", distinct)
    );
    println!("{}", row("the same, one component (the page's request)", page));
    println!(
        "{}",
        row(
            &format!("100-ω sweep to its `done` event, {} clients sending gaits", clients - 1),
            sweeps
        )
    );
    println!(
        "{}",
        row("gait evaluation during the sweeps", during.into_inner().unwrap())
    );
}
