//! Progress bars are for people at a terminal: with stderr redirected, the long-running
//! commands print nothing there (unless asked to with `--verbose`), and `--quiet` silences
//! informational messages too.

use crate::common::locomech;

fn silent(args: &[&str]) {
    let out = locomech(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "{args:?} wrote to a redirected stderr: {:?}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!out.stdout.is_empty(), "{args:?} printed no result");
}

#[test]
fn long_commands_draw_no_progress_when_stderr_is_not_a_terminal() {
    let dir = tempfile::tempdir().unwrap();
    let batch = dir.path().join("batch.csv");
    std::fs::write(&batch, "B1,B2,phase,c1,c2\n0.5,0.5,1.5708,0,0\n0.8,0.8,1.0472,0,0\n").unwrap();
    let batch = batch.to_str().unwrap();
    let curv = dir.path().join("curv");
    let figs = dir.path().join("figs");
    silent(&["snake", "gait", "--batch", batch, "--format", "json"]);
    silent(&["snake", "curvature", "--grid", "21", "--out", curv.to_str().unwrap()]);
    silent(&[
        "beanie",
        "simulate",
        "--t-end",
        "50",
        "--platform",
        "rotated-sine",
        "--amplitude",
        "0.5",
        "--frequency",
        "1",
        "--format",
        "csv",
    ]);
    silent(&[
        "beanie",
        "sweep",
        "--frequencies",
        "0.5:1.5:3",
        "--t-end",
        "60",
        "--format",
        "json",
    ]);
    // --quiet: nothing on either stream, and the figure written
    let out = locomech(&[
        "--quiet",
        "reproduce",
        "--out",
        figs.to_str().unwrap(),
        "--only",
        "TL-ED",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        out.stdout.is_empty() && out.stderr.is_empty(),
        "--quiet reproduce printed"
    );
    assert!(figs.join("TL-ED/TL-ED.png").is_file());
}
