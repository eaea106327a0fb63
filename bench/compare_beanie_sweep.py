#!/usr/bin/env python3
"""Compare locomech against the SciPy and numba baselines on the beanie frequency sweep.

Runs, each as a whole process:
  (a) locomech:  <locomech> beanie sweep --frequencies 0.3:2.0:100 --t-end 300 --format json
                 (best of --reps-locomech, default 15; frequencies run in parallel on all
                 cores; a second row runs it with RAYON_NUM_THREADS=1 unless
                 --skip-locomech-serial)
  (b) SciPy:     bench/beanie_sweep_scipy.py   (default once; it is the slow one)
  (c) numba:     bench/beanie_sweep_numba.py   (best of --reps-numba, default 3)

checks that mean J_LT agrees frequency by frequency, separately inside the band
[omega_nat, omega_mod] = [1, sqrt 2] (where the forward momentum grows steadily and
the integrators must agree to about the tolerance) and outside it (where the motion is
irregular and trajectories computed with different step sequences drift apart, so
agreement is not expected), and prints a markdown table of whole-process wall times,
RHS evaluations and the speed-up of locomech over each baseline. With --report the
same text is written to a file.
"""

import argparse
import json
import math
import os
import statistics
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
from beanie_sweep_common import (  # noqa: E402
    N_FREQ, OMEGA_HI, OMEGA_LO, T_END, frequencies, omega_mod, omega_nat,
)
from compare_snake_batch import (  # noqa: E402
    BenchError, add_common_args, ensure_locomech, fmt_int, log, machine_info, run_repeated, run_script,
)


# ----------------------------------------------------------------------------
# the implementations


def parse_locomech_output(text, omegas):
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise BenchError(f"locomech stdout is not JSON: {e}; first 500 chars:\n{text[:500]}") from e
    if not isinstance(data, dict) or not isinstance(data.get("points"), list):
        raise BenchError("locomech output: expected a JSON object with a 'points' array")
    points = data["points"]
    if len(points) != len(omegas):
        raise BenchError(f"locomech output has {len(points)} points, expected {len(omegas)}")
    means = []
    for p, w in zip(points, omegas):
        if abs(float(p["omega"]) - w) > 1e-12 * max(1.0, abs(w)):
            raise BenchError(f"locomech point at omega = {p['omega']}, expected {w}")
        v = p.get("mean_J_LT")
        means.append(float(v) if v is not None else math.nan)
    evals = data.get("rhs_evals")
    if not isinstance(evals, int):
        per_point = [p.get("rhs_evals") for p in points]
        evals = sum(per_point) if all(isinstance(e, int) for e in per_point) else None
    band = (data.get("omega_nat"), data.get("omega_mod"))
    return means, evals, band


def bench_locomech(args, omegas, serial=False):
    exe = ensure_locomech(args)
    cmd = [exe, "beanie", "sweep", "--frequencies", f"{OMEGA_LO}:{OMEGA_HI}:{len(omegas)}",
           "--t-end", f"{T_END:g}", "--format", "json"] + args.locomech_arg
    env = {"RAYON_NUM_THREADS": "1"} if serial else None
    label = "locomech (Rust CLI, 1 thread)" if serial else "locomech (Rust CLI)"
    log("running: " + ("RAYON_NUM_THREADS=1 " if serial else "") + " ".join(cmd))
    walls, stdout = run_repeated(cmd, args.reps_locomech, label, env)
    means, evals, band = parse_locomech_output(stdout, omegas)
    note = "1 thread" if serial else f"frequencies in parallel ({os.cpu_count()} logical CPUs)"
    return {"name": label, "walls": walls, "means": means, "nfev": evals, "inner": None, "inner_note": note,
            "command": ("RAYON_NUM_THREADS=1 " if serial else "") + " ".join(cmd), "band": band}


def bench_python_script(args, script, reps, label, omegas, extra=()):
    walls, infos, records, cmd = run_script(args, script, reps, label, len(omegas), N_FREQ, extra)
    means = []
    for r, w in zip(records, omegas):
        if abs(float(r["omega"]) - w) > 1e-12 * max(1.0, abs(w)):
            raise BenchError(f"{script}: result at omega = {r['omega']}, expected {w}")
        v = r["mean_J_LT"]
        means.append(float(v) if v is not None else math.nan)
    best = infos[walls.index(min(walls))]
    if "seconds_solve" in best:
        inner = best["seconds_solve"]
        note = (f"JIT {best.get('seconds_compile', float('nan')):.2f} s, "
                f"imports + JIT + solve {best.get('seconds_with_imports', float('nan')):.2f} s")
    else:
        inner = best.get("seconds")
        note = f"imports + solve {best.get('seconds_with_imports', float('nan')):.2f} s"
    if best.get("solver"):
        note += f"; 5x5 solve: {best['solver']}"
    return {"name": label, "walls": walls, "means": means, "nfev": best.get("nfev"), "inner": inner,
            "inner_note": note, "command": " ".join(cmd), "script_info": best}


# ----------------------------------------------------------------------------
# report


def nonfinite(values):
    return sum(1 for v in values if not math.isfinite(v))


def agreement(a, b, omegas, band):
    """Max abs and relative differences of mean J_LT, inside and outside the band."""
    lo, hi = band
    out = {}
    for region in ("inside", "outside"):
        worst_abs, worst_rel, at_abs, at_rel, count = 0.0, 0.0, None, None, 0
        for w, x, y in zip(omegas, a, b):
            inside = lo <= w <= hi
            if inside != (region == "inside"):
                continue
            count += 1
            d = abs(x - y)
            if math.isnan(d):
                d = math.inf
            scale = max(abs(x), abs(y))
            rel = d / scale if scale > 0 else (0.0 if d == 0 else math.inf)
            if d > worst_abs or at_abs is None:
                worst_abs, at_abs = d, w
            if rel > worst_rel or at_rel is None:
                worst_rel, at_rel = rel, w
        out[region] = {"count": count, "max_abs": worst_abs, "omega_abs": at_abs,
                       "max_rel": worst_rel, "omega_rel": at_rel}
    return out


def build_report(machine, results, omegas, band):
    lines = []
    lines.append(f"## Beanie frequency sweep: {len(omegas)} frequencies in [{OMEGA_LO}, {OMEGA_HI}], "
                 f"T = {T_END:g}, DOP853 rtol = 1e-8, atol = 1e-10")
    lines.append("")
    lines.append(f"Machine: {machine['cpu']}, nproc = {machine['nproc']}, {machine['os']}, "
                 f"Python {machine['python']} ("
                 + ", ".join(f"{k} {v}" for k, v in machine["versions"].items()) + ")")
    lines.append("")
    loco = next((r for r in results if r["name"].startswith("locomech")), None)
    lines.append("| Implementation | Wall s (whole process unless marked in-process) | Runs | Solve s (in script) "
                 "| Notes | RHS evaluations | locomech speed-up (wall) |")
    lines.append("|---|---:|---:|---:|---|---:|---:|")
    for r in results:
        best = min(r["walls"])
        runs = f"best of {len(r['walls'])}" if len(r["walls"]) > 1 else "1"
        if r is loco:
            speed = "1.0x"
        elif loco is not None:
            speed = f"{best / min(loco['walls']):.1f}x"
        else:
            speed = "n/a"
        inner = f"{r['inner']:.4f}" if isinstance(r.get("inner"), (int, float)) else "n/a"
        lines.append(f"| {r['name']} | {best:.4f} | {runs} | {inner} | {r['inner_note'] or ''} | {fmt_int(r['nfev'])} "
                     f"| {speed} |")
    lines.append("")
    if loco is not None:
        lines.append("locomech reports no in-process time for the sweep; its whole-process wall time is an upper "
                     "bound on its solve time. Solve-only baseline time divided by locomech's wall time: "
                     + ", ".join(f"{r['name']}: {r['inner'] / min(loco['walls']):.2f}x"
                                 for r in results if isinstance(r.get("inner"), (int, float)))
                     + " (below 1x means the baseline's compiled solve alone is faster than the whole locomech run).")
        lines.append("")
    lines.append("Non-finite results: " + ", ".join(f"{r['name']}: {nonfinite(r['means'])}" for r in results))
    lines.append("")
    if len(results) > 1:
        lo, hi = band
        lines.append(f"Agreement of mean J_LT, inside the band [ω_nat, ω_mod] = [{lo:.6g}, {hi:.6g}] "
                     "and outside it (outside, agreement is not expected):")
        lines.append("")
        lines.append("| Pair | inside: max abs | max rel | outside: max abs | max rel |")
        lines.append("|---|---:|---:|---:|---:|")
        for i in range(len(results)):
            for j in range(i + 1, len(results)):
                a, b = results[i], results[j]
                ag = agreement(a["means"], b["means"], omegas, band)
                cells = []
                for region in ("inside", "outside"):
                    g = ag[region]
                    if g["count"] == 0:
                        cells += ["n/a", "n/a"]
                    else:
                        cells += [f"{g['max_abs']:.3e} (ω={g['omega_abs']:.4f})",
                                  f"{g['max_rel']:.3e} (ω={g['omega_rel']:.4f})"]
                lines.append(f"| {a['name']} vs {b['name']} | " + " | ".join(cells) + " |")
        lines.append("")
    lines.append("Sample mean J_LT:")
    lines.append("")
    picks = sorted({0, len(omegas) // 2, len(omegas) - 1})
    for k in picks:
        vals = ", ".join(f"{r['name']}: {r['means'][k]:.12g}" for r in results)
        lines.append(f"- ω = {omegas[k]:.6g} (i = {k}): {vals}")
    lines.append("")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_common_args(ap)
    ap.add_argument("--skip-locomech-serial", action="store_true", help="skip the RAYON_NUM_THREADS=1 locomech row")
    ap.add_argument("--python", default=sys.executable, help="Python interpreter for the baseline scripts")
    ap.add_argument("-n", type=int, default=N_FREQ, help="number of frequencies over 0.3:2.0 (default 100)")
    ap.add_argument("--report", help="also write the markdown report to this file")
    ap.add_argument("--json", help="also write raw timings (all repetitions) as JSON to this file")
    args = ap.parse_args()

    omegas = frequencies(args.n)
    band = (omega_nat(), omega_mod())
    machine = machine_info()
    print(f"Machine: nproc = {machine['nproc']}, CPU = {machine['cpu']}", flush=True)

    results = []
    try:
        if not args.skip_locomech:
            r = bench_locomech(args, omegas)
            results.append(r)
            if all(isinstance(v, (int, float)) for v in r["band"]):
                if max(abs(r["band"][0] - band[0]), abs(r["band"][1] - band[1])) > 1e-12:
                    log(f"warning: locomech reports band {r['band']}, the scripts assume {band}")
            if not args.skip_locomech_serial:
                results.append(bench_locomech(args, omegas, serial=True))
        if not args.skip_numba:
            extra = ["--package-import"] if args.numba_package_import else []
            results.append(bench_python_script(args, "beanie_sweep_numba.py", args.reps_numba,
                                               "numba + numbalsoda dop853", omegas, extra))
        if not args.skip_scipy:
            results.append(bench_python_script(args, "beanie_sweep_scipy.py", args.reps_scipy,
                                               "SciPy solve_ivp DOP853", omegas))
    except BenchError as e:
        log(f"error: {e}")
        return 1
    if not results:
        log("nothing to run")
        return 1

    report = build_report(machine, results, omegas, band)
    print(report)
    if args.report:
        with open(args.report, "w") as f:
            f.write(report)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({
                "machine": machine,
                "band": list(band),
                "results": [{
                    "name": r["name"], "command": r["command"], "walls": r["walls"],
                    "best": min(r["walls"]), "median": statistics.median(r["walls"]),
                    "nfev": r["nfev"], "script_info": r.get("script_info"),
                    "agreement_vs_first": agreement(r["means"], results[0]["means"], omegas, band),
                } for r in results],
            }, f, indent=2)
    bad = sum(nonfinite(r["means"]) for r in results)
    return 2 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
