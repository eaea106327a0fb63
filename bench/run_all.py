#!/usr/bin/env python3
"""All benchmark workloads side by side, in one run, in one markdown table.

  1. snake gait batch   (compare_snake_batch.py): 1000 gaits of the three-link snake, DOP853
                        rtol 1e-9; whole processes: locomech CLI vs numba and SciPy scripts;
                        the C++ baseline in-process (cpp_baseline.py).
  2. beanie sweep       (compare_beanie_sweep.py): 100 platform frequencies, T = 300, DOP853
                        rtol 1e-8; whole processes: locomech CLI vs numba and SciPy scripts;
                        the C++ baseline in-process.
  3. dA grid 201x201    locomech's in-process median from the divan benchmark
                        `cargo bench -p locomech-bench --bench snake -- exterior_derivative_grid_201x201`
                        (run by this script) vs the in-process time of da_grid_numpy.py (best of 20).
  4. curvature grid     `locomech snake curvature --grid 1501 --out DIR` as whole processes
                        (locomech only, best and median of a few runs) writing into a temporary
                        directory, with the peak resident memory of the process.

The C++ baseline (shared/baselines/cpp beside the repository, or --cpp-dir) is compiled into
bench/.cache/ when g++ and the Boost headers are present; otherwise its column says why it is
missing. Its times are measured inside its process (start-up excluded), locomech's are whole
processes. Prints the table, the machine and the detailed report of each ODE workload (RHS
evaluations and agreement of every implementation); --report FILE writes the same text to a
file. --quick leaves out the SciPy runs and lowers the repetition counts (smoke test).
"""

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import compare_beanie_sweep as beanie  # noqa: E402
import compare_snake_batch as snake  # noqa: E402
import cpp_baseline  # noqa: E402
from beanie_sweep_common import N_FREQ, frequencies, omega_mod, omega_nat  # noqa: E402
from snake_gaits import N_GAITS, gait_params  # noqa: E402

DA_BENCH = "exterior_derivative_grid_201x201"
CURVATURE_GRID = 1501
NO_BASELINE = "—"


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


def locomech_result(results):
    return next((r for r in results if r["label"] == "locomech"), None)


def agreement_note(results, what, diff):
    """`what vs locomech: <baseline> <diff(locomech, baseline)>, ...`, or None without a pair."""
    loco = locomech_result(results)
    pairs = [f"{r['label']} {diff(loco, r):.1e}" for r in results if loco and r is not loco]
    return f"{what} vs locomech: " + ", ".join(pairs) if pairs else None


def run_implementations(args, ns, workload, name, script_prefix, data, cpp_bench, n_full):
    """locomech, the C++ baseline (cpp_bench(exe, reps, n), if it was built), then the numba and
    (unless --quick) SciPy scripts `<script_prefix>_{numba,scipy}.py` of one workload module.

    Returns (results, each with a short `label`; errors of the runs that failed)."""
    runs = []
    if not args.skip_locomech:
        runs.append(("locomech", workload.bench_locomech, (ns, data)))
    if args.cpp_exe:
        runs.append(("C++", cpp_bench, (args.cpp_exe, args.reps_cpp, n_full)))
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
            r["label"] = label
            results.append(r)
        else:
            errors.append(f"{label} run failed")
    return results, errors


def run_with_peak_rss(cmd):
    """Run cmd to completion; return (wall seconds, peak resident set size of that process in bytes).

    os.wait4 reports the resources of this one child; getrusage(RUSAGE_CHILDREN) would give the
    maximum over every child this script has waited for (numba processes, cargo)."""
    with tempfile.TemporaryFile() as err:
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=err)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
        proc.returncode = os.waitstatus_to_exitcode(status)
        if proc.returncode != 0:
            err.seek(0)
            raise snake.BenchError(f"command failed with exit code {proc.returncode}: {' '.join(cmd)}\n"
                                   + err.read().decode(errors="replace").strip())
    return wall, usage.ru_maxrss * (1 if sys.platform == "darwin" else 1024)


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
    results, errors = run_implementations(args, ns, snake, "snake", "snake_batch", params,
                                          cpp_baseline.bench_snake, N_GAITS)
    detail = snake.build_report(snake.machine_info(), results, len(params), ns.rtol) if results else ""
    notes = [agreement_note(results, "max abs Δg over the gaits",
                            lambda a, b: max(snake.max_abs_diff(a["disps"], b["disps"])[0])),
             "locomech and the Python baselines whole processes (start-up, imports, JIT included); "
             "locomech and C++ gaits in parallel"]
    return {"results": results, "detail": detail, "notes": [n for n in notes if n], "errors": errors}


def workload_beanie(args):
    ns = argparse.Namespace(
        locomech=args.locomech, locomech_arg=[], build=args.build, no_build=args.no_build,
        reps_locomech=args.reps_locomech, reps_numba=args.reps_numba, reps_scipy=1, python=args.python,
    )
    omegas = frequencies()
    band = (omega_nat(), omega_mod())
    results, errors = run_implementations(args, ns, beanie, "beanie", "beanie_sweep", omegas,
                                          cpp_baseline.bench_beanie, N_FREQ)
    detail = beanie.build_report(snake.machine_info(), results, omegas, band) if results else ""
    notes = [agreement_note(results, "max rel Δ mean J_LT in [ω_nat, ω_mod]",
                            lambda a, b: beanie.agreement(a["means"], b["means"], omegas, band)["inside"]["max_rel"])]
    numba_r = next((r for r in results if r["label"] == "numba"), None)
    if numba_r and isinstance(numba_r.get("inner"), (int, float)):
        notes.append(f"numba solve alone {fmt_s(numba_r['inner'])}")
    notes.append("locomech and the Python baselines whole processes; locomech and C++ frequencies in parallel, "
                 "Python baselines sequential")
    return {"results": results, "detail": detail, "notes": [n for n in notes if n], "errors": errors}


UNITS = {"ns": 1e-9, "µs": 1e-6, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def divan_estimate(bench=DA_BENCH):
    """(seconds, description): the median of a divan benchmark of `cargo bench -p locomech-bench --bench snake`,
    or (None, reason)."""
    cmd = ["cargo", "bench", "-q", "-p", "locomech-bench", "--bench", "snake", "--", bench]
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
    results = [{"label": "locomech", "seconds": loco_s, "how": loco_note if loco_s is not None else None}]
    notes = [] if loco_s is not None else [loco_note]
    errors = []
    if proc.returncode != 0:
        errors.append("da_grid_numpy.py failed")
        log(proc.stderr.strip())
    else:
        lines = [ln for ln in proc.stdout.strip().splitlines() if ln.startswith("{")]
        info = json.loads(lines[-1])
        log(f"  numpy FD: {json.dumps(info)}")
        results.append({"label": "numpy FD", "seconds": info["seconds"], "how": "best of 20"})
        notes.append(f"FD max rel err vs closed form {info['max_rel_err_x_vs_closed_form']:.1e}")
        cmp = info.get("max_rel_diff_vs_locomech")
        if isinstance(cmp, dict):
            notes.append(f"max rel Δ vs `locomech snake curvature` {max(cmp.values()):.1e}")
    notes.append("in-process; locomech exact (dual numbers), grid rows in parallel; numpy central FD h = 1e-5")
    return {"results": results, "notes": notes, "errors": errors, "detail": "", "cpp": NO_BASELINE}


def workload_curvature(args):
    """`locomech snake curvature --grid 1501 --out DIR`, whole processes, with the peak RSS."""
    w = {"results": [], "notes": [], "errors": [], "detail": "", "cpp": NO_BASELINE}
    if args.skip_locomech:
        w["notes"].append("skipped (--skip-locomech)")
        return w
    try:
        exe = snake.ensure_locomech(args)
        walls, peaks = [], []
        with tempfile.TemporaryDirectory(prefix="locomech_curvature_") as out:
            cmd = [exe, "snake", "curvature", "--grid", str(CURVATURE_GRID), "--out", out]
            log("running: " + " ".join(cmd))
            for i in range(args.reps_curvature):
                wall, peak = run_with_peak_rss(cmd)
                walls.append(wall)
                peaks.append(peak)
                log(f"  locomech run {i + 1}/{args.reps_curvature}: {wall:.4f} s, peak RSS {peak / 2**20:.1f} MiB")
            csv_bytes = os.path.getsize(os.path.join(out, "curvature.csv"))
    except (snake.BenchError, OSError) as e:
        log(f"curvature / locomech: {e}")
        w["errors"].append("locomech run failed")
        return w
    w["results"].append({"label": "locomech", "walls": walls})
    w["notes"] += [f"peak RSS {max(peaks) / 2**20:.0f} MiB",
                   f"whole process: computes the grid and writes curvature.csv ({csv_bytes / 1e6:.0f} MB), "
                   ".png and .svg into a temporary directory"]
    return w


# ----------------------------------------------------------------------------
# table


def best(r):
    return min(r["walls"]) if "walls" in r else r["seconds"]


def timing(r):
    """The best time of a result, with how it was obtained (repetitions and median)."""
    if "walls" not in r:
        return f"{fmt_s(r['seconds'])} ({r['how']})" if r["how"] else fmt_s(r["seconds"])
    walls = r["walls"]
    if len(walls) == 1:
        return f"{fmt_s(walls[0])} (1 run)"
    return f"{fmt_s(min(walls))} (best of {len(walls)}, median {fmt_s(statistics.median(walls))})"


def fmt_ratio(r, loco):
    """Baseline time / locomech time."""
    if loco is None or not best(loco) or best(r) is None:
        return "n/a"
    x = best(r) / best(loco)
    return f"{x:.2g}x" if x < 10 else f"{x:.0f}x"


def table_row(workload, w, cpp_missing):
    """One row: locomech | C++ | Python baselines | notes; each baseline with its ratio to locomech.
    cpp_missing fills the C++ cell when the workload has a C++ baseline that did not run."""
    results = w["results"]
    loco = locomech_result(results)
    cpp = next((r for r in results if r["label"] == "C++"), None)
    others = [r for r in results if r is not loco and r is not cpp]
    loco_cell = timing(loco) if loco and best(loco) is not None else "n/a"
    cpp_cell = f"{timing(cpp)}, {fmt_ratio(cpp, loco)}" if cpp else w.get("cpp", cpp_missing)
    base = "; ".join(f"{r['label']} {timing(r)}, {fmt_ratio(r, loco)}" for r in others) or NO_BASELINE
    return f"| {workload} | {loco_cell} | {cpp_cell} | {base} | {'; '.join(w['notes'] + w['errors'])} |"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--locomech", default=snake.DEFAULT_LOCOMECH, help="path of the locomech binary")
    ap.add_argument("--build", action="store_true", help="always run `cargo build --release -p locomech-cli` first")
    ap.add_argument("--no-build", action="store_true", help="never build the locomech binary")
    ap.add_argument("--skip-locomech", action="store_true", help="run the baselines only")
    ap.add_argument("--cpp-dir", default=cpp_baseline.DEFAULT_DIR,
                    help="sources of the C++ baseline (default: shared/baselines/cpp beside the repository)")
    ap.add_argument("--skip-cpp", action="store_true", help="leave the C++ baseline out")
    ap.add_argument("--quick", action="store_true", help="skip the SciPy runs, fewer repetitions (smoke test)")
    ap.add_argument("--reps-locomech", type=int, default=None, help="default 15 (2 with --quick)")
    ap.add_argument("--reps-cpp", type=int, default=None,
                    help="repetitions inside the C++ process; default 15 (2 with --quick)")
    ap.add_argument("--reps-numba", type=int, default=None, help="default 3 (1 with --quick)")
    ap.add_argument("--reps-curvature", type=int, default=None,
                    help="runs of `snake curvature --grid 1501`; default 5 (2 with --quick)")
    ap.add_argument("--python", default=sys.executable, help="Python interpreter for the baseline scripts")
    ap.add_argument("--report", help="also write the markdown report to this file")
    args = ap.parse_args()
    for name, full, quick in (("reps_locomech", 15, 2), ("reps_cpp", 15, 2), ("reps_numba", 3, 1),
                              ("reps_curvature", 5, 2)):
        if getattr(args, name) is None:
            setattr(args, name, quick if args.quick else full)

    machine = snake.machine_info()
    t0 = time.perf_counter()
    args.cpp_exe = None
    if args.skip_cpp:
        cpp_missing = "skipped (--skip-cpp)"
    else:
        try:
            args.cpp_exe = cpp_baseline.build(args.cpp_dir)
            cpp_missing = "n/a (run failed)"
        except cpp_baseline.Unavailable as e:
            log(f"C++ baseline skipped: {e}")
            cpp_missing = f"skipped: {e}"
    log("== snake gait batch")
    w_snake = workload_snake(args)
    log("== beanie frequency sweep")
    w_beanie = workload_beanie(args)
    log("== dA grid")
    w_da = workload_da(args)
    log(f"== curvature {CURVATURE_GRID}x{CURVATURE_GRID}")
    w_curv = workload_curvature(args)
    elapsed = time.perf_counter() - t0

    lines = ["# locomech benchmarks", ""]
    lines.append(f"Machine: {machine['cpu']}, nproc = {machine['nproc']}, {machine['os']}, Python {machine['python']} ("
                 + ", ".join(f"{k} {v}" for k, v in machine["versions"].items()) + ")")
    lines.append("")
    if args.quick:
        lines.append("Quick run: SciPy baselines skipped, fewer repetitions.")
        lines.append("")
    lines.append("After each baseline time: baseline time / locomech time (above 1x: locomech is faster).")
    if args.cpp_exe:
        lines.append(f"C++: {os.path.relpath(args.cpp_dir, ROOT)} built with `{cpp_baseline.compiler_version()} "
                     f"{' '.join(cpp_baseline.CXXFLAGS)}`, {cpp_baseline.cpu_count()} threads; its times are "
                     "measured inside its process (start-up excluded), locomech's are whole processes.")
    lines.append("")
    lines.append("| Workload | locomech | C++ (in-process) | Python baseline(s) | Notes |")
    lines.append("|---|---|---|---|---|")
    lines.append(table_row("Snake gait batch, 1000 gaits, DOP853 rtol 1e-9", w_snake, cpp_missing))
    lines.append(table_row("Beanie frequency sweep, 100 ω, T = 300, DOP853 rtol 1e-8", w_beanie, cpp_missing))
    lines.append(table_row("Exact dA on a 201×201 shape grid", w_da, cpp_missing))
    lines.append(table_row(f"`snake curvature --grid {CURVATURE_GRID} --out DIR`", w_curv, cpp_missing))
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
    return 1 if any(w["errors"] for w in (w_snake, w_beanie, w_da, w_curv)) else 0


if __name__ == "__main__":
    sys.exit(main())
