#!/usr/bin/env python3
"""Compare locomech against the SciPy and numba baselines on the snake gait batch.

Runs, each as a whole process:
  (a) locomech:  <locomech> snake gait --batch bench/snake_batch.csv --format json --rtol 1e-9
                 (best of --reps-locomech, default 15)
  (b) SciPy:     bench/snake_batch_scipy.py   (default once; it is the slow one)
  (c) numba:     bench/snake_batch_numba.py   (best of --reps-numba, default 3)

checks that the displacements agree (max abs difference per pair) and prints a
markdown table of whole-process wall times, RHS evaluations (where known) and the
speed-up of locomech over each baseline. With --report the same text is written
to a file. If the locomech binary is missing it is built with
`cargo build --release -p locomech-cli` (unless --no-build).
"""

import argparse
import importlib.metadata
import json
import math
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
from snake_gaits import N_GAITS, gait_params  # noqa: E402

DEFAULT_LOCOMECH = os.path.join(ROOT, "target", "release", "locomech")
EVAL_KEYS = ("rhs_evals", "nfev", "rhs_evaluations", "n_rhs", "evals")


class BenchError(RuntimeError):
    pass


# ----------------------------------------------------------------------------
# helpers


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def run_timed(cmd, env=None, cwd=ROOT):
    """Run cmd to completion (env: extra environment variables); return (wall seconds, stdout text)."""
    full_env = None
    if env:
        full_env = dict(os.environ)
        full_env.update(env)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=full_env)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise BenchError(
            f"command failed with exit code {proc.returncode}: {' '.join(cmd)}\n"
            f"--- stderr ---\n{proc.stderr.strip()}\n--- stdout (first 2000 chars) ---\n{proc.stdout[:2000]}"
        )
    return wall, proc.stdout


def run_repeated(cmd, reps, label, env=None):
    """Run cmd reps times; return (wall seconds of every run, stdout of the last)."""
    walls = []
    stdout = None
    for i in range(reps):
        wall, stdout = run_timed(cmd, env)
        walls.append(wall)
        log(f"  {label} run {i + 1}/{reps}: {wall:.4f} s")
    return walls, stdout


def run_script(args, script, reps, label, n, n_default, extra=()):
    """Run a baseline script reps times with --out (and -n n unless n == n_default).

    Returns (walls, the JSON summary line of every run, the records of --out, the command)."""
    tmpdir = tempfile.mkdtemp(prefix="locomech_bench_")
    out = os.path.join(tmpdir, "out.json")
    cmd = [args.python, os.path.join(HERE, script), "--out", out] + list(extra)
    if n != n_default:
        cmd += ["-n", str(n)]
    log("running: " + " ".join(cmd))
    walls = []
    infos = []
    try:
        for i in range(reps):
            wall, stdout = run_timed(cmd)
            lines = [ln for ln in stdout.strip().splitlines() if ln.strip().startswith("{")]
            if not lines:
                raise BenchError(f"{script} printed no JSON summary line")
            walls.append(wall)
            infos.append(json.loads(lines[-1]))
            log(f"  {label} run {i + 1}/{reps}: {wall:.4f} s (script reports {json.dumps(infos[-1])})")
        with open(out) as f:
            records = json.load(f)
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)
    if len(records) != n:
        raise BenchError(f"{script} wrote {len(records)} results, expected {n}")
    return walls, infos, records, cmd


def machine_info():
    try:
        nproc = subprocess.run(["nproc"], stdout=subprocess.PIPE, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        nproc = str(len(os.sched_getaffinity(0))) if hasattr(os, "sched_getaffinity") else str(os.cpu_count())
    cpu = platform.processor() or "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    versions = {}
    for pkg in ("numpy", "scipy", "numba", "numbalsoda"):
        try:
            versions[pkg] = importlib.metadata.version(pkg)
        except importlib.metadata.PackageNotFoundError:
            versions[pkg] = "not installed"
    return {
        "nproc": nproc,
        "cpu": cpu,
        "os": f"{platform.system()} {platform.release()}",
        "python": platform.python_version(),
        "versions": versions,
    }


def as_xyz(disp):
    """Accept [x, y, theta] or {"x":..,"y":..,"theta":..}."""
    if isinstance(disp, dict):
        th = disp.get("theta", disp.get("th"))
        return [float(disp["x"]), float(disp["y"]), float(th)]
    if isinstance(disp, (list, tuple)) and len(disp) == 3:
        return [float(v) if v is not None else math.nan for v in disp]
    raise BenchError(f"cannot interpret displacement {disp!r}")


def find_evals(obj):
    """Sum of the first RHS-evaluation counter found in obj (searched recursively), or None."""
    if isinstance(obj, dict):
        for key in EVAL_KEYS:
            if key in obj and isinstance(obj[key], (int, float)) and not isinstance(obj[key], bool):
                return int(obj[key])
        for value in obj.values():
            found = find_evals(value)
            if found is not None:
                return found
    return None


# ----------------------------------------------------------------------------
# the three implementations


def ensure_locomech(args):
    exe = os.path.abspath(args.locomech)
    is_default = os.path.abspath(args.locomech) == os.path.abspath(DEFAULT_LOCOMECH)
    if args.build or (not os.path.exists(exe) and is_default and not args.no_build):
        cargo = shutil.which("cargo")
        if cargo is None:
            raise BenchError("locomech binary missing and `cargo` not found on PATH")
        log("building: cargo build --release -p locomech-cli")
        proc = subprocess.run([cargo, "build", "--release", "-p", "locomech-cli"], cwd=ROOT)
        if proc.returncode != 0:
            raise BenchError("cargo build --release -p locomech-cli failed (use --skip-locomech to run the baselines only)")
    if not os.path.exists(exe):
        raise BenchError(f"locomech binary not found: {exe} (build it, pass --locomech PATH, or use --skip-locomech)")
    return exe


def parse_locomech_output(text, params):
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise BenchError(f"locomech stdout is not JSON: {e}; first 500 chars:\n{text[:500]}") from e
    if isinstance(data, dict):
        for key in ("results", "rows", "gaits"):
            if isinstance(data.get(key), list):
                data = data[key]
                break
    if not isinstance(data, list):
        raise BenchError("locomech output: expected a JSON array of per-row objects")
    if len(data) != len(params):
        raise BenchError(f"locomech output has {len(data)} rows, batch has {len(params)}")
    disps = []
    evals = []
    mismatched = 0
    for row, (_, _, phase) in zip(data, params):
        if not isinstance(row, dict) or "displacement" not in row:
            raise BenchError(f"locomech output row without 'displacement': {str(row)[:300]}")
        disps.append(as_xyz(row["displacement"]))
        evals.append(find_evals(row))
        # If the CLI echoes the phase, use it to confirm the row order.
        for key in ("phase", "phi"):
            if isinstance(row.get(key), (int, float)) and abs(row[key] - phase) > 1e-12:
                mismatched += 1
    if mismatched:
        log(f"warning: {mismatched} locomech rows echo a phase different from the batch row")
    total_evals = sum(evals) if evals and all(e is not None for e in evals) else None
    return disps, total_evals


def bench_locomech(args, params):
    exe = ensure_locomech(args)
    batch = os.path.relpath(os.path.abspath(args.batch), ROOT)
    cmd = [exe, "snake", "gait", "--batch", batch, "--format", "json", "--rtol", args.rtol] + args.locomech_arg
    log("running: " + " ".join(cmd))
    walls, stdout = run_repeated(cmd, args.reps_locomech, "locomech")
    disps, evals = parse_locomech_output(stdout, params)
    return {"name": "locomech (Rust CLI)", "walls": walls, "disps": disps, "nfev": evals, "inner": None,
            "inner_note": "", "command": " ".join(cmd)}


def bench_python_script(args, script, reps, label, params, extra=()):
    walls, infos, records, cmd = run_script(args, script, reps, label, len(params), N_GAITS, extra)
    disps = [as_xyz(r["displacement"]) for r in sorted(records, key=lambda r: r["k"])]
    best = infos[walls.index(min(walls))]
    if "seconds_solve" in best:
        inner = best["seconds_solve"]
        note = f"solve {best['seconds_solve']:.4f} s + JIT {best.get('seconds_compile', float('nan')):.2f} s"
    else:
        inner = best.get("seconds")
        note = f"solve {inner:.4f} s" if inner is not None else ""
    return {"name": label, "walls": walls, "disps": disps, "nfev": best.get("nfev"), "inner": inner,
            "inner_note": note, "command": " ".join(cmd), "script_info": best}


# ----------------------------------------------------------------------------
# report


def nonfinite(disps):
    return sum(1 for d in disps if not all(math.isfinite(v) for v in d))


def max_abs_diff(a, b):
    worst = [0.0, 0.0, 0.0]
    worst_row = [-1, -1, -1]
    for i, (da, db) in enumerate(zip(a, b)):
        for j in range(3):
            diff = abs(da[j] - db[j])
            if math.isnan(diff):
                diff = math.inf
            if diff > worst[j]:
                worst[j] = diff
                worst_row[j] = i
    return worst, worst_row


def fmt_int(n):
    return f"{n:,}" if isinstance(n, int) else "n/a"


def build_report(machine, results, n_gaits, rtol):
    lines = []
    lines.append(f"## Snake gait batch: {n_gaits} gaits, rtol = {rtol}")
    lines.append("")
    lines.append(f"Machine: {machine['cpu']}, nproc = {machine['nproc']}, {machine['os']}, "
                 f"Python {machine['python']} ("
                 + ", ".join(f"{k} {v}" for k, v in machine["versions"].items()) + ")")
    lines.append("")
    loco = next((r for r in results if r["name"].startswith("locomech")), None)
    lines.append("| Implementation | Wall s (whole process unless marked in-process) | Runs | In-script time "
                 "| RHS evaluations | locomech speed-up |")
    lines.append("|---|---:|---:|---|---:|---:|")
    for r in results:
        best = min(r["walls"])
        runs = f"best of {len(r['walls'])}" if len(r["walls"]) > 1 else "1"
        if r is loco:
            speed = "1.0x"
        elif loco is not None:
            speed = f"{best / min(loco['walls']):.1f}x"
        else:
            speed = "n/a"
        lines.append(f"| {r['name']} | {best:.4f} | {runs} | {r['inner_note'] or 'n/a'} | {fmt_int(r['nfev'])} | {speed} |")
    lines.append("")
    lines.append("Non-finite displacements: " + ", ".join(f"{r['name']}: {nonfinite(r['disps'])}" for r in results))
    lines.append("")
    if len(results) > 1:
        lines.append("| Agreement | max abs diff x | y | theta | overall |")
        lines.append("|---|---:|---:|---:|---:|")
        for i in range(len(results)):
            for j in range(i + 1, len(results)):
                a, b = results[i], results[j]
                worst, rows = max_abs_diff(a["disps"], b["disps"])
                lines.append(f"| {a['name']} vs {b['name']} | {worst[0]:.3e} (k={rows[0]}) | "
                             f"{worst[1]:.3e} (k={rows[1]}) | {worst[2]:.3e} (k={rows[2]}) | {max(worst):.3e} |")
        lines.append("")
    lines.append("Sample displacements [x, y, theta]:")
    lines.append("")
    for k in sorted({0, 1, n_gaits - 1}):
        for r in results:
            d = r["disps"][k]
            lines.append(f"- k={k} {r['name']}: [{d[0]:.12g}, {d[1]:.12g}, {d[2]:.3e}]")
    lines.append("")
    return "\n".join(lines)


def add_common_args(ap):
    """The options both comparison scripts take: which locomech, what to skip, how often to run."""
    ap.add_argument("--locomech", default=DEFAULT_LOCOMECH, help="path of the locomech binary (default target/release/locomech)")
    ap.add_argument("--locomech-arg", action="append", default=[], help="extra argument for the locomech CLI (repeatable)")
    ap.add_argument("--build", action="store_true", help="always run `cargo build --release -p locomech-cli` first")
    ap.add_argument("--no-build", action="store_true", help="never build the locomech binary")
    ap.add_argument("--skip-locomech", action="store_true")
    ap.add_argument("--skip-scipy", action="store_true")
    ap.add_argument("--skip-numba", action="store_true")
    ap.add_argument("--reps-locomech", type=int, default=15)
    ap.add_argument("--reps-scipy", type=int, default=1)
    ap.add_argument("--reps-numba", type=int, default=3)
    ap.add_argument("--numba-package-import", action="store_true",
                    help="run the numba script with --package-import (includes numbalsoda's slow package import)")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_common_args(ap)
    ap.add_argument("--batch", default=os.path.join(HERE, "snake_batch.csv"), help="batch CSV (regenerated if missing)")
    ap.add_argument("--rtol", default="1e-9", help="rtol passed to the locomech CLI (the Python scripts use 1e-9)")
    ap.add_argument("--python", default=sys.executable, help="Python interpreter for the baseline scripts")
    ap.add_argument("-n", type=int, default=N_GAITS, help="number of gaits for the Python scripts (must match the batch)")
    ap.add_argument("--report", help="also write the markdown report to this file")
    ap.add_argument("--json", help="also write raw timings (all repetitions) as JSON to this file")
    args = ap.parse_args()

    params = gait_params(args.n)
    if not os.path.exists(args.batch):
        log(f"batch file {args.batch} missing; generating it")
        subprocess.run([args.python, os.path.join(HERE, "make_snake_batch.py"), "--out", args.batch, "-n", str(args.n)],
                       check=True)

    machine = machine_info()
    print(f"Machine: nproc = {machine['nproc']}, CPU = {machine['cpu']}", flush=True)

    results = []
    try:
        if not args.skip_locomech:
            results.append(bench_locomech(args, params))
        if not args.skip_numba:
            extra = ["--package-import"] if args.numba_package_import else []
            results.append(bench_python_script(args, "snake_batch_numba.py", args.reps_numba, "numba + numbalsoda dop853",
                                               params, extra))
        if not args.skip_scipy:
            results.append(bench_python_script(args, "snake_batch_scipy.py", args.reps_scipy, "SciPy solve_ivp DOP853", params))
    except BenchError as e:
        log(f"error: {e}")
        return 1
    if not results:
        log("nothing to run")
        return 1

    report = build_report(machine, results, len(params), args.rtol)
    print(report)
    if args.report:
        with open(args.report, "w") as f:
            f.write(report)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({
                "machine": machine,
                "results": [{
                    "name": r["name"], "command": r["command"], "walls": r["walls"],
                    "best": min(r["walls"]), "median": statistics.median(r["walls"]),
                    "nfev": r["nfev"], "script_info": r.get("script_info"),
                } for r in results],
            }, f, indent=2)
    bad = sum(nonfinite(r["disps"]) for r in results)
    return 2 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
