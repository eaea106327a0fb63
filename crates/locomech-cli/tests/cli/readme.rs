//! Every `locomech …` command of the README runs, verbatim, from the repository's root: the
//! README cannot drift from the tool. (The commands run in a scratch folder holding a copy of
//! `examples/`, with the built binary first on `PATH`.)

use std::path::Path;
use std::process::Command;

/// The `locomech …` lines of the README's `sh` code blocks, comments removed.
fn readme_commands(readme: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut in_sh = false;
    for line in readme.lines() {
        let t = line.trim();
        if t.starts_with("```") {
            in_sh = !in_sh && t == "```sh";
            continue;
        }
        if in_sh && t.starts_with("locomech ") {
            let cmd = t.split(" # ").next().unwrap().trim_end();
            out.push(cmd.to_string());
        }
    }
    out
}

/// Whether a Slurm controller answers (`scontrol ping`).
fn slurm_answers() -> bool {
    Command::new("scontrol")
        .arg("ping")
        .output()
        .is_ok_and(|o| o.status.success() && String::from_utf8_lossy(&o.stdout).contains("UP"))
}

/// The results folder of a `study slurm` command: `--out DIR`, or the study file's stem.
fn study_folder(cmd: &str) -> String {
    let words: Vec<&str> = cmd.split_whitespace().collect();
    if let Some(k) = words.iter().position(|w| *w == "--out") {
        return words[k + 1].to_string();
    }
    let file = words.iter().find(|w| w.ends_with(".toml")).unwrap();
    Path::new(file).file_stem().unwrap().to_string_lossy().into_owned()
}

/// Waits (at most five minutes) for a submitted study's merge job to write its results.
fn wait_for_merge(dir: &Path) {
    let started = std::time::Instant::now();
    while !dir.join("results.csv").exists() {
        assert!(
            started.elapsed() < std::time::Duration::from_secs(300),
            "the Slurm jobs of {} did not finish within five minutes",
            dir.display()
        );
        std::thread::sleep(std::time::Duration::from_millis(500));
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let dest = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &dest);
        } else {
            std::fs::copy(e.path(), dest).unwrap();
        }
    }
}

#[test]
fn every_readme_command_runs_as_written() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let commands = readme_commands(&readme);
    assert!(commands.len() >= 12, "the README's commands: {commands:?}");
    let dir = tempfile::tempdir().unwrap();
    copy_dir(&root.join("examples"), &dir.path().join("examples"));
    let bin_dir = Path::new(env!("CARGO_BIN_EXE_locomech"))
        .parent()
        .unwrap()
        .to_path_buf();
    let path = format!("{}:{}", bin_dir.display(), std::env::var("PATH").unwrap_or_default());
    let slurm = slurm_answers();
    for cmd in &commands {
        // a submission needs a Slurm cluster: with one (scripts/test starts one) it runs as
        // written and is waited for; without, the scripts are written but not submitted
        let submits = cmd.contains(" --submit");
        let cmd = &if submits && !slurm {
            eprintln!("no Slurm cluster here: `{cmd}` runs without --submit");
            cmd.replace(" --submit", "")
        } else {
            cmd.clone()
        };
        let out = Command::new("sh")
            .arg("-c")
            .arg(cmd)
            .current_dir(dir.path())
            .env("PATH", &path)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "`{cmd}` failed ({:?}): {}",
            out.status.code(),
            String::from_utf8_lossy(&out.stderr)
        );
        if submits && slurm {
            wait_for_merge(&dir.path().join(study_folder(cmd)));
        }
    }
    // what the README says these commands write
    for file in [
        "results.json",
        "curv/curvature.csv",
        "curv4/curvature.png",
        "sweep.csv",
        "out/index.html",
        "out/TL-ED/TL-ED.png",
        "band/results.csv",
        "gaits/results.csv",
        "beanie-band/slurm/array.sbatch",
    ] {
        assert!(dir.path().join(file).is_file(), "{file} was not written");
    }
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("results.json")).unwrap()).unwrap();
    assert_eq!(
        results.as_array().unwrap().len(),
        5,
        "one row per gait of examples/gaits.csv"
    );
}
