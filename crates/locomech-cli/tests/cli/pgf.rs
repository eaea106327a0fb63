//! The PGFPlots output of `locomech reproduce` compiles with `pdflatex`: a heat-map figure, a
//! line figure and a 10⁴-point time-coloured trajectory with its legend and arrows, each to a
//! PDF with pages.
//!
//! Runs where `pdflatex` is installed; with `LOCOMECH_FULL_TESTS=1` (scripts/test, which
//! installs TeX Live) a missing `pdflatex` fails the test.

use crate::common::locomech;
use std::path::Path;
use std::process::Command;

fn pdflatex_available() -> bool {
    Command::new("pdflatex")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Compiles `<dir>/<label>.tex` and returns the page count pdflatex reports.
fn compile(dir: &Path, label: &str) -> usize {
    let out = Command::new("pdflatex")
        .args(["-interaction=nonstopmode", "-halt-on-error", &format!("{label}.tex")])
        .current_dir(dir)
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "pdflatex failed on {label}.tex:\n{log}");
    assert!(dir.join(format!("{label}.pdf")).exists(), "no PDF for {label}");
    // "Output written on X.pdf (N pages, M bytes)."
    log.split("Output written on")
        .nth(1)
        .and_then(|rest| rest.split('(').nth(1))
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(0)
}

#[test]
fn the_pgf_output_of_heat_map_line_and_trajectory_figures_compiles_to_pages() {
    if !pdflatex_available() {
        if std::env::var("LOCOMECH_FULL_TESTS").as_deref() == Ok("1") {
            panic!(
                "pdflatex is not installed, so the PGF test cannot run and does not pass (scripts/test installs TeX Live)"
            );
        }
        eprintln!(
            "PGF test skipped: pdflatex is not installed (scripts/test installs it; set LOCOMECH_FULL_TESTS=1 to require it)"
        );
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for label in ["TL-ED", "momentumplot", "trajectoryabovemodal"] {
        let o = locomech(&["reproduce", "--only", label, "--out", dir.path().to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let folder = dir.path().join(label);
        let tex = std::fs::read_to_string(folder.join(format!("{label}.tex"))).unwrap();
        assert!(tex.contains("\\begin{groupplot}"), "{tex}");
        let pages = compile(&folder, label);
        assert!(pages >= 1, "{label}.pdf has {pages} pages");
    }
}
