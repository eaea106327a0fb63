#!/usr/bin/env python3
"""locomech from Python against numba + numbalsoda in the same process, after the JIT warm-up.

Workloads (the same as compare_snake_batch.py and compare_beanie_sweep.py):

  1. snake gait batch: the 1000 gaits of bench/snake_batch.csv, DOP853 rtol 1e-9;
     `locomech.Snake().gaits(B1, B2, phase, c1, c2, rtol=1e-9)` (parallel, GIL released)
     vs `snake_batch_numba.solve_batch` (njit loop over numbalsoda.dop853).
  2. beanie sweep: 100 platform frequencies over 0.3:2.0, T = 300, DOP853 rtol 1e-8;
     `locomech.Beanie().sweep(omegas, t_end=300)` vs `beanie_sweep_numba.solve_sweep`.

Each timing is the best of --reps calls, each call timed from Python (array conversion and
call overhead included); both sides are warmed up first (numba's compilation, locomech's
thread pool). Prints a markdown table and the largest disagreement of the two results: the
absolute difference of the displacements, the relative difference of mean J_LT inside the band
[ω_nat, ω_mod] (where the integrators must agree to about the tolerance).
Needs `pip install ./python numba numbalsoda` (see README.md).
"""

import argparse
import csv
import math
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import locomech  # noqa: E402
import beanie_sweep_common as bc  # noqa: E402
import beanie_sweep_numba as bn  # noqa: E402
import snake_batch_numba as sn  # noqa: E402
from snake_gaits import ATOL, PERIOD, RTOL, gait_params  # noqa: E402


def best(fn, reps):
    times = []
    out = None
    for _ in range(reps):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def snake_batch(reps):
    with open(os.path.join(HERE, "snake_batch.csv")) as f:
        rows = list(csv.DictReader(f))
    cols = {k: np.array([float(r[k]) for r in rows]) for k in ("B1", "B2", "phase", "c1", "c2")}
    snake = locomech.Snake()

    def lm():
        return snake.gaits(cols["B1"], cols["B2"], cols["phase"], cols["c1"], cols["c2"], rtol=RTOL)

    params = gait_params(len(rows))
    amps = np.array([p[1] for p in params])
    phases = np.array([p[2] for p in params])
    funcptr = sn.build_rhs().address

    def nb():
        return sn.solve_batch(funcptr, amps, phases, PERIOD, RTOL, ATOL)

    nb()  # compiles
    lm()  # starts the thread pool
    t_lm, (d_lm, errors) = best(lm, reps)
    t_nb, (d_nb, _, ok) = best(nb, reps)
    assert all(e is None for e in errors), [e for e in errors if e is not None][:3]
    assert ok.all()
    # both are the same gaits: the CSV was written from gait_params
    np.testing.assert_array_equal(cols["B1"], amps)
    return t_lm, t_nb, float(np.max(np.abs(d_lm - d_nb)))


def beanie_sweep(reps):
    omegas = np.array(bc.frequencies())
    beanie = locomech.Beanie(**bc.PARAMS)

    def lm():
        return beanie.sweep(omegas, t_end=bc.T_END, amplitude=bc.AMPLITUDE, rtol=bc.RTOL)

    params = np.array([bc.AMPLITUDE] + [bc.PARAMS[k] for k in ("m", "B", "C", "k", "a")])
    funcptr = bn.build_rhs("elimination").address

    def nb():
        return bn.solve_sweep(funcptr, omegas, params, bc.T_END, bc.RTOL, bc.ATOL)

    bn.solve_sweep(funcptr, omegas[:1], params, bc.WINDOW_PERIODS * 2.0 * math.pi / omegas[0], bc.RTOL, bc.ATOL)
    lm()
    t_lm, r_lm = best(lm, reps)
    t_nb, (means, _, ok) = best(nb, reps)
    assert ok.all()
    # agreement is expected inside the band [ω_nat, ω_mod] only (outside it the motion is
    # sensitive to the integration; see compare_beanie_sweep.py)
    inside = (omegas >= bc.omega_nat()) & (omegas <= bc.omega_mod())
    a, b = r_lm["mean_J_LT"][inside], means[inside]
    return t_lm, t_nb, float(np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-300)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=5, help="calls per implementation (best is reported)")
    args = ap.parse_args()
    rows = [
        ("snake gait batch (1000 gaits)", *snake_batch(args.reps)),
        ("beanie sweep (100 ω, T = 300)", *beanie_sweep(args.reps)),
    ]
    print(f"in-process, best of {args.reps}; {os.cpu_count()} cores; locomech {locomech.__version__}\n")
    print("| workload | locomech (Python) | numba + numbalsoda (warm) | speed-up | max difference |")
    print("|---|---|---|---|---|")
    for (name, t_lm, t_nb, diff), unit in zip(rows, ["abs", "rel, in band"]):
        print(f"| {name} | {t_lm * 1e3:.1f} ms | {t_nb * 1e3:.1f} ms | {t_nb / t_lm:.2f}x | {diff:.1e} {unit} |")


if __name__ == "__main__":
    main()
