#!/usr/bin/env python3
"""All benchmark workloads side by side, in one run, in one markdown table.

  1. snake gait batch   (compare_snake_batch.py): 1000 gaits of the three-link snake, DOP853
                        rtol 1e-9; whole processes: locomech CLI vs numba and SciPy scripts.
  2. beanie sweep       (compare_beanie_sweep.py): 100 platform frequencies, T = 300, DOP853
                        rtol 1e-8; whole processes: locomech CLI vs numba and SciPy scripts.
  3. dA grid 201x201    locomech's in-process median from the divan benchmark
                        `cargo bench -p locomech --bench snake -- exterior_derivative_grid_201x201`
                        (run by this script) vs the in-process time of da_grid_numpy.py (best of 20).

Prints the table, the machine and the detailed report of each workload; --report FILE writes
the same text to a file. --quick leaves out the SciPy runs and lowers the repetition counts
(smoke test).
"""

import argparse
import datetime
import json
import math
import os
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import compare_beanie_sweep as beanie  # noqa: E402
import compare_snake_batch as snake  # noqa: E402
from beanie_sweep_common import frequencies, omega_mod, omega_nat  # noqa: E402
from snake_gaits import N_GAITS, gait_params  # noqa: E402

DA_BENCH = "exterior_derivative_grid_201x201"


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def fmt_s(x):
    if not isinstance(x, (int, float)) or not math.isfinite(x):
        return "n/a"
    if x < 0.1:
        return f"{x * 1e3:.2f} ms"
    return f"{x:.3f} s"


def try_run(label, fn, *a):
    try:
        return fn(*a)
    except snake.BenchError as e:
        log(f"{label}: {e}")
        return None


def run_implementations(args, ns, workload, name, script_prefix, data):
    """locomech, then the numba and (unless --quick) SciPy scripts `<script_prefix>_{numba,scipy}.py`
    of one workload module; returns (results, notes on the runs that failed)."""
    runs = []
    if not args.skip_locomech:
        runs.append(("locomech", workload.bench_locomech, (ns, data)))
    runs.append(("numba", workload.bench_python_script,
                 (ns, f"{script_prefix}_numba.py", ns.reps_numba, "numba + numbalsoda dop853", data)))
    if not args.quick:
        runs.append(("SciPy", workload.bench_python_script,
                     (ns, f"{script_prefix}_scipy.py", 1, "SciPy solve_ivp DOP853", data)))
    results = []
    errors = []
    for label, fn, fn_args in runs:
        r = try_run(f"{name} / {label}", fn, *fn_args)
        if r:
            results.append(r)
        else:
            errors.append(f"{label} run failed")
    return results, errors


# ----------------------------------------------------------------------------
# workloads


def workload_snake(args):
    ns = argparse.Namespace(
        locomech=args.locomech, locomech_arg=[], build=args.build, no_build=args.no_build,
        reps_locomech=args.reps_locomech, reps_numba=args.reps_numba, reps_scipy=1,
        batch=os.path.join(HERE, "snake_batch.csv"), rtol="1e-9", python=args.python,
    )
    params = gait_params(N_GAITS)
    if not os.path.exists(ns.batch):
        subprocess.run([args.python, os.path.join(HERE, "make_snake_batch.py"), "--out", ns.batch], check=True)
    results, errors = run_implementations(args, ns, snake, "snake", "snake_batch", params)
    detail = snake.build_report(snake.machine_info(), results, len(params), ns.rtol) if results else ""
    loco = next((r for r in results if r["name"].startswith("locomech")), None)
    notes = []
    if loco:
        worst = 0.0
        for r in results:
            if r is not loco:
                w, _ = snake.max_abs_diff(loco["disps"], r["disps"])
                worst = max(worst, max(w))
        if len(results) > 1:
            notes.append(f"max abs Δ displacement vs locomech {worst:.1e}")
    notes.append("whole processes (start-up, imports, JIT included); locomech gaits in parallel")
    return {"results": results, "detail": detail, "notes": notes + errors}


def workload_beanie(args):
    ns = argparse.Namespace(
        locomech=args.locomech, locomech_arg=[], build=args.build, no_build=args.no_build,
        reps_locomech=args.reps_locomech, reps_numba=args.reps_numba, reps_scipy=1, python=args.python,
    )
    omegas = frequencies()
    band = (omega_nat(), omega_mod())
    results, errors = run_implementations(args, ns, beanie, "beanie", "beanie_sweep", omegas)
    detail = beanie.build_report(snake.machine_info(), results, omegas, band) if results else ""
    loco = next((r for r in results if r["name"].startswith("locomech")), None)
    notes = []
    if loco and len(results) > 1:
        worst = 0.0
        for r in results:
            if r is not loco:
                worst = max(worst, beanie.agreement(loco["means"], r["means"], omegas, band)["inside"]["max_rel"])
        notes.append(f"max rel Δ mean J_LT vs locomech in [ω_nat, ω_mod] {worst:.1e}")
    numba_r = next((r for r in results if r["name"].startswith("numba")), None)
    if numba_r and isinstance(numba_r.get("inner"), (int, float)):
        notes.append(f"numba solve alone {fmt_s(numba_r['inner'])}")
    notes.append("whole processes; locomech frequencies in parallel, baselines sequential")
    return {"results": results, "detail": detail, "notes": notes + errors}


UNITS = {"ns": 1e-9, "µs": 1e-6, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def divan_estimate(bench=DA_BENCH):
    """(seconds, description): the median of a divan benchmark of `cargo bench --bench snake`,
    or (None, reason)."""
    cmd = ["cargo", "bench", "-q", "-p", "locomech", "--bench", "snake", "--", bench]
    log("running: " + " ".join(cmd))
    try:
        proc = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    except OSError as e:
        return None, f"cannot run cargo ({e})"
    for line in proc.stdout.splitlines():
        if bench in line:
            # name │ fastest │ slowest │ median │ mean │ samples │ iters
            cells = [c.strip() for c in line.split("│")]
            value, unit = cells[3].split()
            return float(value) * UNITS[unit], "divan median"
    return None, f"`{' '.join(cmd)}` printed no {bench} row ({proc.stderr.strip()[-200:]})"


def workload_da(args):
    loco_s, loco_note = divan_estimate()
    cmd = [args.python, os.path.join(HERE, "da_grid_numpy.py")]
    exe = os.path.abspath(args.locomech)
    if not args.skip_locomech and os.path.exists(exe):
        cmd += ["--locomech", exe]
    log("running: " + " ".join(cmd))
    proc = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    info = None
    notes = [loco_note]
    if proc.returncode != 0:
        notes.append("da_grid_numpy.py failed")
        log(proc.stderr.strip())
    else:
        lines = [ln for ln in proc.stdout.strip().splitlines() if ln.startswith("{")]
        info = json.loads(lines[-1])
        log(f"  numpy FD: {json.dumps(info)}")
        notes.append(f"FD max rel err vs closed form {info['max_rel_err_x_vs_closed_form']:.1e}")
        cmp = info.get("max_rel_diff_vs_locomech")
        if isinstance(cmp, dict):
            notes.append(f"max rel Δ vs `locomech snake curvature` {max(cmp.values()):.1e}")
    notes.append("in-process; locomech exact (dual numbers), grid rows in parallel; numpy central FD h = 1e-5")
    results = []
    results.append({"name": "locomech (divan)", "seconds": loco_s})
    if info:
        results.append({"name": "numpy FD", "seconds": info["seconds"]})
    return {"results": results, "notes": notes, "detail": ""}


# ----------------------------------------------------------------------------
# table


def row_from_wall_results(workload, w):
    results = w["results"]
    loco = next((r for r in results if r["name"].startswith("locomech")), None)
    others = [r for r in results if r is not loco]
    loco_cell = "n/a"
    if loco:
        walls = loco["walls"]
        loco_cell = f"{fmt_s(min(walls))} (best of {len(walls)}, median {fmt_s(statistics.median(walls))})"
    base = "; ".join(f"{r['name']} {fmt_s(min(r['walls']))}" for r in others) or "n/a"
    ratio = "; ".join(
        f"{min(r['walls']) / min(loco['walls']):.1f}x" if loco else "n/a" for r in others
    ) or "n/a"
    return f"| {workload} | {loco_cell} | {base} | {ratio} | {'; '.join(w['notes'])} |"


def row_from_da(workload, w):
    results = w["results"]
    loco = results[0]
    others = results[1:]
    loco_cell = fmt_s(loco["seconds"]) if loco["seconds"] is not None else "n/a"
    base = "; ".join(f"{r['name']} {fmt_s(r['seconds'])} (best of 20)" for r in others) or "n/a"
    ratio = "; ".join(
        f"{r['seconds'] / loco['seconds']:.1f}x" if loco["seconds"] else "n/a" for r in others
    ) or "n/a"
    return f"| {workload} | {loco_cell} | {base} | {ratio} | {'; '.join(w['notes'])} |"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--locomech", default=snake.DEFAULT_LOCOMECH, help="path of the locomech binary")
    ap.add_argument("--build", action="store_true", help="always run `cargo build --release -p locomech-cli` first")
    ap.add_argument("--no-build", action="store_true", help="never build the locomech binary")
    ap.add_argument("--skip-locomech", action="store_true", help="run the baselines only")
    ap.add_argument("--quick", action="store_true", help="skip the SciPy runs, fewer repetitions (smoke test)")
    ap.add_argument("--reps-locomech", type=int, default=None, help="default 15 (2 with --quick)")
    ap.add_argument("--reps-numba", type=int, default=None, help="default 3 (1 with --quick)")
    ap.add_argument("--python", default=sys.executable, help="Python interpreter for the baseline scripts")
    ap.add_argument("--report", help="also write the markdown report to this file")
    args = ap.parse_args()
    if args.reps_locomech is None:
        args.reps_locomech = 2 if args.quick else 15
    if args.reps_numba is None:
        args.reps_numba = 1 if args.quick else 3

    machine = snake.machine_info()
    t0 = time.perf_counter()
    log("== snake gait batch")
    w_snake = workload_snake(args)
    log("== beanie frequency sweep")
    w_beanie = workload_beanie(args)
    log("== dA grid")
    w_da = workload_da(args)
    elapsed = time.perf_counter() - t0

    lines = ["# locomech benchmarks", ""]
    lines.append(f"Machine: {machine['cpu']}, nproc = {machine['nproc']}, {machine['os']}, Python {machine['python']} ("
                 + ", ".join(f"{k} {v}" for k, v in machine["versions"].items()) + ")")
    lines.append("")
    if args.quick:
        lines.append("Quick run: SciPy baselines skipped, fewer repetitions.")
        lines.append("")
    lines.append("Ratio = baseline time / locomech time (above 1x: locomech is faster).")
    lines.append("")
    lines.append("| Workload | locomech | Baseline(s) | Ratio(s) | Notes |")
    lines.append("|---|---:|---|---|---|")
    lines.append(row_from_wall_results("Snake gait batch, 1000 gaits, DOP853 rtol 1e-9", w_snake))
    lines.append(row_from_wall_results("Beanie frequency sweep, 100 ω, T = 300, DOP853 rtol 1e-8", w_beanie))
    lines.append(row_from_da("Exact dA on a 201×201 shape grid", w_da))
    lines.append("")
    lines.append(f"Total benchmark time {elapsed:.0f} s.")
    lines.append("")
    for w in (w_snake, w_beanie):
        if w["detail"]:
            detail = w["detail"]
            lines.append("#" + detail if detail.startswith("## ") else detail)
    report = "\n".join(lines)
    print(report)
    if args.report:
        with open(args.report, "w") as f:
            f.write(report)
    failed = any("failed" in n for w in (w_snake, w_beanie, w_da) for n in w["notes"])
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
