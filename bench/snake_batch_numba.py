#!/usr/bin/env python3
"""Fast Python route: the 1000-gait snake batch with numba + numbalsoda.

The right-hand side (same formula as snake_batch_scipy.py) is compiled with
numba as a C callback (`cfunc`, numbalsoda's `lsoda_sig`) and integrated by
`numbalsoda.dop853` with rtol=1e-9, atol=1e-12; the loop over gaits is itself
a numba `njit` function, so the Python interpreter is not involved during the
batch. B and the phase reach the RHS through the `data` array; data[2] counts
RHS evaluations (numbalsoda does not report them itself).

Importing the `numbalsoda` package also imports its `solve_ivp` driver, which
compiles a numba jitclass at import time (several seconds, unrelated to dop853).
By default this script therefore loads only numbalsoda's dop853 driver module
(`numbalsoda/driver_dop853.py`, the same code `from numbalsoda import dop853`
returns); pass --package-import to use the plain `from numbalsoda import dop853`.

Reports (one JSON line on stdout):
  seconds_compile       numba compilation of the RHS and of the batch loop
  seconds_solve         the batch loop only (already compiled)
  seconds_total         compile + solve
  seconds_with_imports  from the start of the script (imports included)
"""

import time

_T_START = time.perf_counter()

import argparse  # noqa: E402
import json  # noqa: E402
import os  # noqa: E402
import sys  # noqa: E402

import numpy as np  # noqa: E402
from numba import cfunc, njit  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from numbalsoda_dop853 import PACKAGE_IMPORT, dop853, lsoda_sig  # noqa: E402
from snake_gaits import ATOL, N_GAITS, PERIOD, RTOL, count_nonfinite, gait_params, result_records  # noqa: E402

R = 1.0


def build_rhs():
    @cfunc(lsoda_sig)
    def rhs(t, g, dg, p):
        amp = p[0]
        phase = p[1]
        a1 = amp * np.cos(t)
        a2 = amp * np.cos(t - phase)
        da1 = -amp * np.sin(t)
        da2 = -amp * np.sin(t - phase)
        s1 = np.sin(a1)
        s12 = np.sin(a1 - a2)
        d = (2.0 / R) * (-s1 - s12 + np.sin(a2))
        xi_x = ((np.cos(a1) + np.cos(a1 - a2)) * da1 + (1.0 + np.cos(a1)) * da2) / d
        xi_y = 0.0
        xi_th = ((2.0 / R) * (s1 + s12) * da1 + (2.0 / R) * s1 * da2) / d
        c = np.cos(g[2])
        s = np.sin(g[2])
        dg[0] = c * xi_x - s * xi_y
        dg[1] = s * xi_x + c * xi_y
        dg[2] = xi_th
        p[2] += 1.0

    return rhs


@njit
def solve_batch(funcptr, amps, phases, period, rtol, atol):
    n = amps.shape[0]
    disp = np.empty((n, 3))
    nfev = np.zeros(n, dtype=np.int64)
    ok = np.zeros(n, dtype=np.bool_)
    t_eval = np.array([0.0, period])
    for i in range(n):
        u0 = np.zeros(3)
        data = np.array([amps[i], phases[i], 0.0])
        usol, success = dop853(funcptr, u0, t_eval, data=data, rtol=rtol, atol=atol)
        disp[i, 0] = usol[1, 0]
        disp[i, 1] = usol[1, 1]
        disp[i, 2] = usol[1, 2]
        nfev[i] = np.int64(data[2])
        ok[i] = success
    return disp, nfev, ok


def main():
    ap = argparse.ArgumentParser(description="numba + numbalsoda DOP853 route for the snake gait batch")
    ap.add_argument("--out", help="write results JSON here")
    ap.add_argument("-n", type=int, default=N_GAITS, help="number of gaits (default 1000)")
    ap.add_argument("--package-import", action="store_true",
                    help="import dop853 via `from numbalsoda import dop853` (slower start-up, see module docstring)")
    args = ap.parse_args()

    params = gait_params(args.n)
    amps = np.array([p[1] for p in params])
    phases = np.array([p[2] for p in params])

    t0 = time.perf_counter()
    rhs = build_rhs()
    funcptr = rhs.address
    # First call compiles the batch loop (and solves a single gait).
    solve_batch(funcptr, amps[:1], phases[:1], PERIOD, RTOL, ATOL)
    t1 = time.perf_counter()
    disp, nfev, ok = solve_batch(funcptr, amps, phases, PERIOD, RTOL, ATOL)
    t2 = time.perf_counter()

    displacements = disp.tolist()
    if args.out:
        with open(args.out, "w") as f:
            json.dump(result_records(params, displacements), f)

    print(
        json.dumps(
            {
                "impl": "numba-numbalsoda-dop853",
                "numbalsoda_import": "package" if PACKAGE_IMPORT else "dop853-driver",
                "n_gaits": len(params),
                "seconds_compile": t1 - t0,
                "seconds_solve": t2 - t1,
                "seconds_total": t2 - t0,
                "seconds_with_imports": t2 - _T_START,
                "nfev": int(nfev.sum()),
                "failures": int((~ok).sum()),
                "nonfinite": count_nonfinite(displacements),
            }
        )
    )


if __name__ == "__main__":
    main()
