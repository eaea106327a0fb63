#!/usr/bin/env python3
"""Whole-process wall times of two locomech builds on run_all.py's workloads, measured in
alternation (A, B, A, B, ...) so that both see the same machine load.

Workloads: the 1000-gait snake batch (bench/snake_batch.csv, DOP853 rtol 1e-9) and the
100-frequency beanie sweep (T = 300, rtol 1e-8), with the commands of compare_snake_batch.py and
compare_beanie_sweep.py. Prints the minimum and the median of each, and B's change against A.

Usage:  python3 bench/compare_builds.py OLD_EXE NEW_EXE [--reps N]
Build each with `cargo build --release -p locomech-cli` (e.g. the old one in a git worktree with
its own CARGO_TARGET_DIR).
"""

import argparse
import os
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)

from beanie_sweep_common import N_FREQ, OMEGA_HI, OMEGA_LO, T_END  # noqa: E402


def workloads():
    batch = os.path.relpath(os.path.join(HERE, "snake_batch.csv"), ROOT)
    return {
        "snake gait batch (1000 gaits)": ["snake", "gait", "--batch", batch, "--format", "json", "--rtol", "1e-9"],
        "beanie sweep (100 frequencies, T = 300)": [
            "beanie", "sweep", "--frequencies", f"{OMEGA_LO}:{OMEGA_HI}:{N_FREQ}", "--t-end", f"{T_END:g}", "--format", "json",
        ],
    }


def wall(exe, args):
    start = time.perf_counter()
    out = subprocess.run([exe, *args], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    elapsed = time.perf_counter() - start
    if out.returncode != 0:
        raise SystemExit(f"{exe} {' '.join(args)} failed: {out.stderr.decode(errors='replace')}")
    return elapsed, out.stdout


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("old")
    p.add_argument("new")
    p.add_argument("--reps", type=int, default=15)
    a = p.parse_args()
    print("| workload | A min | A median | B min | B median | B/A (min) |")
    print("|---|---|---|---|---|---|")
    for name, args in workloads().items():
        times = {"A": [], "B": []}
        outputs = {}
        wall(a.old, args)  # warm the file cache
        for _ in range(a.reps):
            for label, exe in (("A", a.old), ("B", a.new)):
                t, out = wall(exe, args)
                times[label].append(t)
                outputs[label] = out
        same = "identical output" if outputs["A"] == outputs["B"] else "outputs differ"
        ma, mb = min(times["A"]), min(times["B"])
        print(
            f"| {name} ({same}) | {ma * 1e3:.1f} ms | {statistics.median(times['A']) * 1e3:.1f} ms "
            f"| {mb * 1e3:.1f} ms | {statistics.median(times['B']) * 1e3:.1f} ms | {mb / ma:.3f} |"
        )


if __name__ == "__main__":
    main()
