#!/usr/bin/env python3
"""Baseline: the 1000-gait three-link wheeled-snake batch with SciPy.

Each gait is reconstructed with scipy.integrate.solve_ivp(method="DOP853",
rtol=1e-9, atol=1e-12) over one period, sequentially. The body velocity is
xi = M(alpha) alpha_dot in the link-1 body frame (equal link lengths R = 1):

    D = (2/R) (-sin a1 - sin(a1 - a2) + sin a2)
    M = (1/D) [[cos a1 + cos(a1 - a2), 1 + cos a1],
               [0, 0],
               [(2/R)(sin a1 + sin(a1 - a2)), (2/R) sin a1]]

and g = (x, y, theta) follows x' = cos th xi_x - sin th xi_y,
y' = sin th xi_x + cos th xi_y, th' = xi_th from g(0) = 0.

Writes the results (JSON list of {k, B, phase, displacement}) to --out and
prints one JSON line with the wall time and the total number of RHS evaluations.
"""

import time

_T_START = time.perf_counter()

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import os  # noqa: E402
import sys  # noqa: E402

from scipy.integrate import solve_ivp  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from snake_gaits import ATOL, N_GAITS, PERIOD, RTOL, count_nonfinite, gait_params, result_records  # noqa: E402

R = 1.0


def rhs(t, g, amp, phase):
    a1 = amp * math.cos(t)
    a2 = amp * math.cos(t - phase)
    da1 = -amp * math.sin(t)
    da2 = -amp * math.sin(t - phase)
    s1 = math.sin(a1)
    s12 = math.sin(a1 - a2)
    d = (2.0 / R) * (-s1 - s12 + math.sin(a2))
    xi_x = ((math.cos(a1) + math.cos(a1 - a2)) * da1 + (1.0 + math.cos(a1)) * da2) / d
    xi_y = 0.0
    xi_th = ((2.0 / R) * (s1 + s12) * da1 + (2.0 / R) * s1 * da2) / d
    c = math.cos(g[2])
    s = math.sin(g[2])
    return [c * xi_x - s * xi_y, s * xi_x + c * xi_y, xi_th]


def solve_batch(params):
    displacements = []
    nfev = 0
    failures = 0
    for _, amp, phase in params:
        sol = solve_ivp(
            rhs,
            (0.0, PERIOD),
            [0.0, 0.0, 0.0],
            method="DOP853",
            rtol=RTOL,
            atol=ATOL,
            args=(amp, phase),
        )
        if not sol.success:
            failures += 1
        nfev += int(sol.nfev)
        displacements.append([float(v) for v in sol.y[:, -1]])
    return displacements, nfev, failures


def main():
    ap = argparse.ArgumentParser(description="SciPy DOP853 baseline for the snake gait batch")
    ap.add_argument("--out", help="write results JSON here")
    ap.add_argument("-n", type=int, default=N_GAITS, help="number of gaits (default 1000)")
    args = ap.parse_args()

    params = gait_params(args.n)
    t0 = time.perf_counter()
    displacements, nfev, failures = solve_batch(params)
    t1 = time.perf_counter()

    if args.out:
        with open(args.out, "w") as f:
            json.dump(result_records(params, displacements), f)

    print(
        json.dumps(
            {
                "impl": "scipy-dop853",
                "n_gaits": len(params),
                "seconds": t1 - t0,
                "seconds_with_imports": t1 - _T_START,
                "nfev": nfev,
                "failures": failures,
                "nonfinite": count_nonfinite(displacements),
            }
        )
    )


if __name__ == "__main__":
    main()
