//! Hostile input: bad command lines and files across every command. Each must end with a
//! non-zero exit status and a one-line message naming the offending input — never a panic, a
//! hang or a NaN on stdout.

use std::io::Read;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

struct Outcome {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

/// Runs the binary with a watchdog (a hang fails the test).
fn run(args: &[&str]) -> Outcome {
    let mut child = Command::new(env!("CARGO_BIN_EXE_locomech"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut stdout = String::new();
            let mut stderr = String::new();
            child.stdout.take().unwrap().read_to_string(&mut stdout).unwrap();
            child.stderr.take().unwrap().read_to_string(&mut stderr).unwrap();
            return Outcome {
                code: status.code(),
                stdout,
                stderr,
            };
        }
        if start.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("{args:?} hung");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn hostile_command_lines_fail_cleanly_and_name_the_input() {
    let dir = tempfile::tempdir().unwrap();
    let d = |name: &str| dir.path().join(name).to_string_lossy().to_string();
    let write = |name: &str, content: &str| {
        std::fs::write(dir.path().join(name), content).unwrap();
        d(name)
    };
    let empty = write("empty.csv", "");
    let header_only = write("header.csv", "B1,B2,phase,c1,c2\n");
    let ragged = write("ragged.csv", "B1,B2,phase,c1,c2\n1,1,1,0,0\n1,1\n");
    let nan = write("nan.csv", "B1,B2,phase,c1,c2\n1,NaN,1,0,0\n");
    let inf = write("inf.csv", "B1,B2,phase,c1,c2\n1,1,inf,0,0\n");
    let text = write("text.csv", "B1,B2,phase,c1,c2\n1,1,abc,0,0\n");
    let no_col = write("nocol.csv", "B1,B2,phase\n1,1,1\n");
    let zero_amp = write("zero.csv", "B1,B2,phase,c1,c2\n0,0,1,0,0\n");
    let binary = write("binary.csv", "\u{0}\u{1}\u{2}garbage\u{ff}\n");
    let out_c1 = d("c1");
    let out_c2 = d("c2");
    let out_c3 = d("c3");
    let out_c4 = d("c4");
    let out_c5 = d("c5");
    let out_c6 = d("c6");
    let out_r = d("r");
    let a_file = write("a_file", "not a folder");
    let under_file = format!("{a_file}/sub");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        // snake connection
        (
            vec!["snake", "connection", "--shape", "0.3,0.3"],
            "(α1, α2) = (0.3, 0.3)",
        ),
        (
            vec!["snake", "connection", "--shape", "3.141592653589793,0.2"],
            "singular shape",
        ),
        (vec!["snake", "connection", "--shape", "0.3;0.2"], "--shape"),
        (vec!["snake", "connection", "--shape", "0.3"], "--shape"),
        (vec!["snake", "connection", "--shape", "0.3,0.2,0.1"], "--shape"),
        (vec!["snake", "connection", "--shape", "nan,0.1"], "--shape"),
        (vec!["snake", "connection", "--shape", "1e999,0.1"], "--shape"),
        (vec!["snake", "connection", "--shape", ""], "--shape"),
        (
            vec!["snake", "connection", "--shape", "0.1,0.2", "--param", "R=-1"],
            "R = -1",
        ),
        (
            vec!["snake", "connection", "--shape", "0.1,0.2", "--param", "R=0"],
            "R = 0",
        ),
        (
            vec!["snake", "connection", "--shape", "0.1,0.2", "--param", "R=inf"],
            "--param R",
        ),
        (
            vec!["snake", "connection", "--shape", "0.1,0.2", "--param", "R2=nan"],
            "--param R2",
        ),
        (
            vec!["snake", "connection", "--shape", "0.1,0.2", "--param", "Q=1"],
            "unknown parameter 'Q'",
        ),
        (
            vec!["snake", "connection", "--shape", "0.1,0.2", "--param", "R"],
            "--param 'R'",
        ),
        (
            vec!["snake", "connection", "--shape", "0.1,0.2", "--param", "R=1,R=2"],
            "twice",
        ),
        (
            vec!["snake", "connection", "--shape", "0.1,0.2", "--param", "R=1,R1=2"],
            "either R",
        ),
        (
            vec!["snake", "connection", "--shape", "0.1,0.2", "--frame", "tail"],
            "tail",
        ),
        (
            vec!["snake", "connection", "--shape", "0.1,0.2", "--format", "xml"],
            "xml",
        ),
        // snake gait
        (
            vec!["snake", "gait", "--amplitude", "1,0.9", "--phase", "1.5707963267948966"],
            "slant",
        ),
        (vec!["snake", "gait", "--amplitude", "1,1", "--phase", "x"], "--phase"),
        (vec!["snake", "gait", "--amplitude", "1", "--phase", "1"], "--amplitude"),
        (
            vec![
                "snake",
                "gait",
                "--amplitude",
                "1,1",
                "--phase",
                "1",
                "--frequency",
                "0",
            ],
            "frequency",
        ),
        (
            vec![
                "snake",
                "gait",
                "--amplitude",
                "1,1",
                "--phase",
                "1",
                "--frequency",
                "-2",
            ],
            "frequency",
        ),
        (
            vec!["snake", "gait", "--amplitude", "1,1", "--phase", "1", "--rtol", "0"],
            "--rtol",
        ),
        (vec!["snake", "gait", "--amplitude", "0,0", "--phase", "1"], "zero"),
        (
            vec!["snake", "gait", "--amplitude", "0.7,0.7", "--phase", "0"],
            "singular set",
        ),
        (
            vec!["snake", "gait", "--batch", "/nonexistent/b.csv"],
            "/nonexistent/b.csv",
        ),
        (
            vec!["snake", "gait", "--batch", dir.path().to_str().unwrap()],
            "cannot read",
        ),
        (vec!["snake", "gait", "--batch", &empty], "missing column"),
        (vec!["snake", "gait", "--batch", &header_only], "no rows"),
        (vec!["snake", "gait", "--batch", &ragged], "line 3"),
        (vec!["snake", "gait", "--batch", &nan], "line 2 column B2"),
        (vec!["snake", "gait", "--batch", &inf], "column phase"),
        (vec!["snake", "gait", "--batch", &text], "column phase"),
        (vec!["snake", "gait", "--batch", &no_col], "missing column 'c1'"),
        (vec!["snake", "gait", "--batch", &zero_amp], "batch row 1"),
        (vec!["snake", "gait", "--batch", &binary], "missing column"),
        (
            vec!["snake", "gait", "--amplitude", "1,1", "--phase", "1", "--resume"],
            "--out",
        ),
        // snake curvature
        (
            vec![
                "snake",
                "curvature",
                "--grid",
                "10",
                "--range",
                "1,-1",
                "--out",
                &out_c1,
            ],
            "reversed",
        ),
        (
            vec!["snake", "curvature", "--grid", "10", "--range", "1,1", "--out", &out_c2],
            "empty",
        ),
        (
            vec!["snake", "curvature", "--grid", "1", "--out", &out_c3],
            "points per axis",
        ),
        (
            vec!["snake", "curvature", "--grid", "100000", "--out", &out_c4],
            "points per axis",
        ),
        (vec!["snake", "curvature", "--grid", "ten", "--out", &out_c5], "--grid"),
        (
            vec![
                "snake",
                "curvature",
                "--grid",
                "11",
                "--range",
                "-1,nan",
                "--out",
                &out_c6,
            ],
            "--range",
        ),
        (
            vec!["snake", "curvature", "--grid", "11", "--out", &under_file],
            "cannot create output folder",
        ),
        // platform
        (
            vec!["platform", "connection", "--shape", "0.2,0.2"],
            "(α1, α2) = (0.2, 0.2)",
        ),
        (
            vec!["platform", "connection", "--shape", "0.2,0.1", "--param", "Ml=-1"],
            "Ml = -1",
        ),
        (
            vec!["platform", "connection", "--shape", "0.2,0.1", "--param", "Mp=0"],
            "Mp = 0",
        ),
        (
            vec!["platform", "connection", "--shape", "0.2,0.1", "--param", "J=-0.1"],
            "J = -0.1",
        ),
        (
            vec!["platform", "connection", "--shape", "0.2,0.1", "--heading", "nan"],
            "--heading",
        ),
        (
            vec!["platform", "connection", "--shape", "0.2,0.1", "--heading", "inf"],
            "--heading",
        ),
        (
            vec![
                "platform",
                "inputs",
                "--amplitude",
                "1,0.9",
                "--phase",
                "1.5707963267948966",
            ],
            "slant",
        ),
        (
            vec![
                "platform",
                "inputs",
                "--amplitude",
                "1,1",
                "--phase",
                "1",
                "--samples",
                "0",
            ],
            "--samples",
        ),
        (
            vec![
                "platform",
                "drive",
                "--shape0",
                "0.3,-0.3",
                "--amplitude",
                "1",
                "--frequency",
                "1",
                "--phase",
                "0",
                "--t-end",
                "1",
            ],
            "invertib",
        ),
        (
            vec![
                "platform",
                "drive",
                "--shape0",
                "0.3,0.3",
                "--amplitude",
                "1",
                "--frequency",
                "1",
                "--phase",
                "0",
                "--t-end",
                "1",
            ],
            "singular",
        ),
        (
            vec![
                "platform",
                "drive",
                "--shape0",
                "0.5,0",
                "--amplitude",
                "1",
                "--frequency",
                "1",
                "--phase",
                "0",
                "--t-end",
                "-1",
            ],
            "--t-end",
        ),
        (
            vec![
                "platform",
                "drive",
                "--shape0",
                "0.5,0",
                "--amplitude",
                "1",
                "--frequency",
                "1",
                "--phase",
                "0",
                "--t-end",
                "1e300",
            ],
            "--t-end",
        ),
        (
            vec![
                "platform",
                "drive",
                "--shape0",
                "0.5,0",
                "--amplitude",
                "1",
                "--frequency",
                "0",
                "--phase",
                "0",
                "--t-end",
                "1",
            ],
            "--frequency",
        ),
        (
            vec![
                "platform",
                "drive",
                "--shape0",
                "0.5,0",
                "--amplitude",
                "inf",
                "--frequency",
                "1",
                "--phase",
                "0",
                "--t-end",
                "1",
            ],
            "--amplitude",
        ),
        (
            vec!["platform", "harmonic-balance", "--amplitude", "0.5,0.4", "--phase", "0"],
            "undetermined",
        ),
        // beanie
        (
            vec!["beanie", "simulate", "--t-end", "1", "--param", "Q=1"],
            "unknown parameter 'Q'",
        ),
        (
            vec![
                "beanie",
                "simulate",
                "--t-end",
                "1",
                "--platform",
                "rotated-sine",
                "--frequency",
                "0",
            ],
            "--frequency",
        ),
        (vec!["beanie", "simulate", "--t-end", "0"], "--t-end"),
        (vec!["beanie", "simulate", "--t-end", "1e9"], "--t-end"),
        (vec!["beanie", "simulate", "--t-end", "nan"], "--t-end"),
        (vec!["beanie", "simulate", "--t-end", "1", "--param", "m=-1"], "m = -1"),
        (vec!["beanie", "simulate", "--t-end", "1", "--param", "m=0"], "m = 0"),
        (vec!["beanie", "simulate", "--t-end", "1", "--param", "B=0"], "B = 0"),
        (vec!["beanie", "simulate", "--t-end", "1", "--param", "C=-1"], "C = -1"),
        (vec!["beanie", "simulate", "--t-end", "1", "--param", "k=0"], "k = 0"),
        (vec!["beanie", "simulate", "--t-end", "1", "--param", "M=0"], "M = 0"),
        (
            vec!["beanie", "simulate", "--t-end", "1", "--param", "a=inf"],
            "--param a",
        ),
        (
            vec!["beanie", "simulate", "--t-end", "1", "--param", "mass=1"],
            "unknown parameter 'mass'",
        ),
        (
            vec!["beanie", "simulate", "--t-end", "1", "--initial", "yd=1"],
            "wheel constraint",
        ),
        (
            vec!["beanie", "simulate", "--t-end", "1", "--initial", "theta"],
            "--initial",
        ),
        (
            vec!["beanie", "simulate", "--t-end", "1", "--initial", "theta=abc"],
            "--initial theta",
        ),
        (
            vec!["beanie", "simulate", "--t-end", "1", "--initial", "speed=1"],
            "unknown parameter 'speed'",
        ),
        (
            vec!["beanie", "simulate", "--t-end", "1", "--platform", "rotated-sine"],
            "--frequency",
        ),
        (
            vec!["beanie", "simulate", "--t-end", "1", "--platform", "wobbly"],
            "wobbly",
        ),
        (
            vec!["beanie", "simulate", "--t-end", "1", "--frequency", "1"],
            "passive",
        ),
        (
            vec!["beanie", "simulate", "--t-end", "1", "--times", "0.5,0.2"],
            "--times",
        ),
        (vec!["beanie", "simulate", "--t-end", "1", "--times", "0,2"], "--times"),
        (vec!["beanie", "simulate", "--t-end", "1", "--rtol", "1"], "--rtol"),
        (
            vec!["beanie", "sweep", "--frequencies", "2:0.3:10", "--t-end", "300"],
            "--frequencies",
        ),
        (
            vec!["beanie", "sweep", "--frequencies", "0.3:0.3:10", "--t-end", "300"],
            "--frequencies",
        ),
        (
            vec!["beanie", "sweep", "--frequencies", "0.3:2.0:0", "--t-end", "300"],
            "--frequencies",
        ),
        (
            vec!["beanie", "sweep", "--frequencies", "0:2.0:10", "--t-end", "300"],
            "--frequencies",
        ),
        (
            vec!["beanie", "sweep", "--frequencies", "0.3-2.0", "--t-end", "300"],
            "LO:HI:N",
        ),
        (
            vec!["beanie", "sweep", "--frequencies", "a:b:c", "--t-end", "300"],
            "--frequencies",
        ),
        (
            vec!["beanie", "sweep", "--frequencies", "0.3:2.0:10", "--t-end", "5"],
            "three forcing periods",
        ),
        (
            vec![
                "beanie",
                "sweep",
                "--frequencies",
                "0.3:2.0:10",
                "--t-end",
                "300",
                "--out",
                &under_file,
            ],
            "cannot create",
        ),
        (vec!["beanie", "stability", "--phi0", "0"], "phi0"),
        (vec!["beanie", "stability", "--phi0", "nan"], "--phi0"),
        (vec!["beanie", "stability", "--param", "M=-1"], "M = -1"),
        // reproduce and the rest
        (
            vec!["reproduce", "--only", "fig:nope", "--out", &out_r],
            "unknown figure label 'nope'",
        ),
        (
            vec!["reproduce", "--only", "TL-ED", "--out", &under_file],
            "cannot create output folder",
        ),
        (vec!["fly"], "fly"),
        (vec!["snake", "connection"], "--shape"),
    ];
    assert!(cases.len() >= 40);
    for (args, needle) in &cases {
        let o = run(args);
        assert!(
            matches!(o.code, Some(c) if c != 0),
            "{args:?} should fail: {:?} {}",
            o.code,
            o.stderr
        );
        let err = o.stderr.trim();
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: not one line: {err}");
        assert!(err.starts_with("error: "), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(
            !o.stdout.contains("NaN") && !o.stdout.contains("nan"),
            "{args:?}: NaN on stdout"
        );
    }
    eprintln!("{} hostile command lines rejected cleanly", cases.len());
}

/// A reader that goes away (`locomech … | head -1`) stops the tool quietly with the shell's
/// broken-pipe status, for every output format; it never panics.
#[test]
fn a_closed_stdout_stops_quietly() {
    // 10,001 output times (far more output than a pipe buffers), in one short argument
    let times: Vec<String> = (0..=10000).map(|k| format!("{}.{}", k / 10, k % 10)).collect();
    let times = times.join(",");
    for format in ["table", "csv", "json"] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_locomech"))
            .args([
                "beanie",
                "simulate",
                "--initial",
                "phi=1",
                "--t-end",
                "1000",
                "--times",
                &times,
                "--format",
                format,
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("the binary runs");
        let mut first = [0u8; 16];
        child.stdout.as_mut().unwrap().read_exact(&mut first).unwrap();
        drop(child.stdout.take());
        let mut stderr = String::new();
        child.stderr.take().unwrap().read_to_string(&mut stderr).unwrap();
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(141), "{format}: {stderr}");
        assert!(stderr.is_empty(), "{format}: {stderr}");
    }
}
