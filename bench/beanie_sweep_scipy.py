#!/usr/bin/env python3
"""Baseline: frequency sweep of a Chaplygin beanie on a prescribed platform, with SciPy.

Free coordinates q = (x, y, theta, phi): beanie CM relative to the platform, heading,
rotor angle. The platform position is prescribed,
x_p = -A sin(wt) sin(theta), y_p = A sin(wt) cos(theta), so its acceleration depends
on theta'': x_p'' = Jx theta'' + gx, y_p'' = Jy theta'' + gy. With s = sin theta,
c = cos theta and the wheel constraint -x' s + y' c - a theta' = 0 (multiplier lam):

    m x'' + m x_p''             = -s lam
    m y'' + m y_p''             =  c lam
    (B + C) theta'' + B phi''   = -a lam
    B theta'' + B phi'' + k phi = 0
    -s x'' + c y'' - a theta'' - theta' (x' c + y' s) = 0

is a 5x5 linear system for (x'', y'', theta'', phi'', lam), solved at every RHS
evaluation with numpy.linalg.solve (or, with --solver elimination, by the closed-form
elimination used in beanie_sweep_numba.py). Each frequency is integrated with
scipy.integrate.solve_ivp(method="DOP853", rtol=1e-8, atol=1e-10) on [0, 300] from
rest, with t_eval = the 601 Simpson nodes of the final three forcing periods
(dense output), one frequency after another.

Writes the results (JSON list of {omega, mean_J_LT}) to --out and prints one JSON
line with the wall time and the total number of RHS evaluations.
"""

import time

_T_START = time.perf_counter()

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import os  # noqa: E402
import sys  # noqa: E402

import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from beanie_sweep_common import (  # noqa: E402
    AMPLITUDE, ATOL, N_FREQ, PARAMS, RTOL, T_END, count_nonfinite, frequencies, result_records, simpson_mean,
    window_times,
)

M, B, C, K, A_CM = (PARAMS[n] for n in ("m", "B", "C", "k", "a"))


def platform_terms(t, th, thd, omega, amp):
    """(x_p', y_p', Jx, Jy, gx, gy) of the prescribed platform."""
    s, c = math.sin(th), math.cos(th)
    sw, cw = math.sin(omega * t), math.cos(omega * t)
    xpd = -amp * omega * cw * s - thd * amp * sw * c
    ypd = amp * omega * cw * c - thd * amp * sw * s
    jx = -amp * sw * c
    jy = -amp * sw * s
    gx = amp * omega**2 * sw * s + 2.0 * (-amp * omega * cw * c) * thd + (amp * sw * s) * thd**2
    gy = -amp * omega**2 * sw * c + 2.0 * (-amp * omega * cw * s) * thd + (-amp * sw * c) * thd**2
    return xpd, ypd, jx, jy, gx, gy


def rhs_linalg(t, u, omega, amp):
    _, _, th, ph, xd, yd, thd, phd = u
    s, c = math.sin(th), math.cos(th)
    _, _, jx, jy, gx, gy = platform_terms(t, th, thd, omega, amp)
    mat = np.array([
        [M, 0.0, M * jx, 0.0, s],
        [0.0, M, M * jy, 0.0, -c],
        [0.0, 0.0, B + C, B, A_CM],
        [0.0, 0.0, B, B, 0.0],
        [-s, c, -A_CM, 0.0, 0.0],
    ])
    rhs = np.array([-M * gx, -M * gy, 0.0, -K * ph, thd * (xd * c + yd * s)])
    xdd, ydd, thdd, phdd, _ = np.linalg.solve(mat, rhs)
    return [xd, yd, thd, phd, xdd, ydd, thdd, phdd]


def rhs_elimination(t, u, omega, amp):
    # -s x'' + c y'' = (s gx - c gy) + lam/m and s Jx - c Jy = 0, so the constraint row
    # gives lam = m (r + a theta'' - g) with g = s gx - c gy = A sin(wt)(w^2 + theta'^2).
    _, _, th, ph, xd, yd, thd, phd = u
    s, c = math.sin(th), math.cos(th)
    _, _, jx, jy, gx, gy = platform_terms(t, th, thd, omega, amp)
    r = thd * (xd * c + yd * s)
    g = s * gx - c * gy
    thdd = (K * ph - A_CM * M * (r - g)) / (C + M * A_CM * A_CM)
    phdd = -K * ph / B - thdd
    lam = M * (r + A_CM * thdd - g)
    xdd = -jx * thdd - gx - s * lam / M
    ydd = -jy * thdd - gy + c * lam / M
    return [xd, yd, thd, phd, xdd, ydd, thdd, phdd]


def j_lt(t, u, omega, amp):
    _, _, th, _, xd, yd, thd, _ = u
    xpd, ypd, *_ = platform_terms(t, th, thd, omega, amp)
    return M * ((xd + xpd) * math.cos(th) + (yd + ypd) * math.sin(th))


def solve_sweep(omegas, rhs, t_end=T_END, amp=AMPLITUDE):
    means = []
    nfev = 0
    failures = 0
    for omega in omegas:
        times = window_times(omega, t_end)
        sol = solve_ivp(
            rhs,
            (0.0, t_end),
            np.zeros(8),
            method="DOP853",
            t_eval=times,
            rtol=RTOL,
            atol=ATOL,
            args=(omega, amp),
        )
        nfev += int(sol.nfev)
        if not sol.success or sol.y.shape[1] != len(times):
            failures += 1
            means.append(math.nan)
            continue
        j = [j_lt(t, sol.y[:, i], omega, amp) for i, t in enumerate(sol.t)]
        means.append(simpson_mean(j, omega))
    return means, nfev, failures


def main():
    ap = argparse.ArgumentParser(description="SciPy DOP853 baseline for the beanie frequency sweep")
    ap.add_argument("--out", help="write results JSON here")
    ap.add_argument("-n", type=int, default=N_FREQ, help="number of frequencies over 0.3:2.0 (default 100)")
    ap.add_argument("--solver", choices=("linalg", "elimination"), default="linalg",
                    help="5x5 solve: numpy.linalg.solve (default) or closed-form elimination")
    args = ap.parse_args()

    omegas = frequencies(args.n)
    rhs = rhs_linalg if args.solver == "linalg" else rhs_elimination
    t0 = time.perf_counter()
    means, nfev, failures = solve_sweep(omegas, rhs)
    t1 = time.perf_counter()

    if args.out:
        with open(args.out, "w") as f:
            json.dump(result_records(omegas, means), f)

    print(
        json.dumps(
            {
                "impl": "scipy-dop853",
                "solver": args.solver,
                "n_freq": len(omegas),
                "seconds": t1 - t0,
                "seconds_with_imports": t1 - _T_START,
                "nfev": nfev,
                "failures": failures,
                "nonfinite": count_nonfinite(means),
            }
        )
    )


if __name__ == "__main__":
    main()
