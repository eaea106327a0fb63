#!/usr/bin/env python3
"""Fast Python route: the beanie frequency sweep with numba + numbalsoda.

Same model as beanie_sweep_scipy.py. The right-hand side is compiled with numba as
a C callback (`cfunc`, numbalsoda's `lsoda_sig`) and integrated by
`numbalsoda.dop853` with rtol=1e-8, atol=1e-10; the loop over frequencies (window
nodes, J_LT, Simpson mean) is itself a numba `njit` function, so the Python
interpreter is not involved during the sweep.

The 5x5 system for (x'', y'', theta'', phi'', lam) is solved inside the cfunc,
either by the closed-form elimination (default, --solver elimination: the constraint
row gives lam = m (r + a theta'' - g) because s Jx - c Jy = 0) or by hand-written
Gaussian elimination with partial pivoting (--solver gauss). Parameters reach the
RHS through the `data` array; data[N_PAR] counts RHS evaluations (numbalsoda does not
report them itself) and the Gaussian variant uses the slots after it as scratch space
for the augmented matrix, so the RHS never allocates.

numbalsoda's dop853 integrates once from t_eval[0] to t_eval[-1] and fills the other
t_eval points from the DOP853 dense output (iout=3; 3 extra RHS evaluations on every
step that passes an output point, included in nfev). t_eval[0] is the initial time, so
t_eval = [0, then the 601 Simpson nodes of the final three periods]; the last node is T.

Importing the `numbalsoda` package also compiles its `solve_ivp` driver (several
seconds, unrelated to dop853). By default this script loads only numbalsoda's dop853
driver module; --package-import uses the plain `from numbalsoda import dop853`.

Reports (one JSON line on stdout):
  seconds_compile       numba compilation of the RHS and of the sweep loop
                        (the loop is compiled by a warm-up call on one frequency with T = 3P)
  seconds_solve         the sweep loop only (already compiled)
  seconds_total         compile + solve
  seconds_with_imports  from the start of the script (imports included)
"""

import time

_T_START = time.perf_counter()

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import os  # noqa: E402
import sys  # noqa: E402

import numpy as np  # noqa: E402
from numba import cfunc, njit  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from numbalsoda_dop853 import PACKAGE_IMPORT, dop853, lsoda_sig  # noqa: E402
from beanie_sweep_common import (  # noqa: E402
    AMPLITUDE, ATOL, N_FREQ, PARAMS, RTOL, T_END, WINDOW_INTERVALS, WINDOW_PERIODS, count_nonfinite, frequencies,
    result_records,
)

# data layout: [omega, A, m, B, C, k, a, rhs-eval counter, 30 scratch slots (5x6 augmented matrix)]
N_PAR = 7
I_COUNT = N_PAR
I_WORK = N_PAR + 1
N_DATA = I_WORK + 30
MXSTEP = 1_000_000  # maximal number of steps of one integration over [0, T]


def build_rhs(solver):
    """Compile (cfunc compiles on decoration) only the selected right-hand side."""
    if solver == "elimination":
        return _build_rhs_elimination()
    return _build_rhs_gauss()


def _build_rhs_elimination():
    @cfunc(lsoda_sig)
    def rhs_elimination(t, u, du, p):
        omega = p[0]
        amp = p[1]
        m = p[2]
        bb = p[3]
        cc = p[4]
        kk = p[5]
        a = p[6]
        th = u[2]
        ph = u[3]
        xd = u[4]
        yd = u[5]
        thd = u[6]
        s = np.sin(th)
        c = np.cos(th)
        sw = np.sin(omega * t)
        cw = np.cos(omega * t)
        jx = -amp * sw * c
        jy = -amp * sw * s
        gx = amp * omega * omega * sw * s + 2.0 * (-amp * omega * cw * c) * thd + (amp * sw * s) * thd * thd
        gy = -amp * omega * omega * sw * c + 2.0 * (-amp * omega * cw * s) * thd + (-amp * sw * c) * thd * thd
        r = thd * (xd * c + yd * s)
        g = s * gx - c * gy
        thdd = (kk * ph - a * m * (r - g)) / (cc + m * a * a)
        lam = m * (r + a * thdd - g)
        du[0] = xd
        du[1] = yd
        du[2] = thd
        du[3] = u[7]
        du[4] = -jx * thdd - gx - s * lam / m
        du[5] = -jy * thdd - gy + c * lam / m
        du[6] = thdd
        du[7] = -kk * ph / bb - thdd
        p[I_COUNT] += 1.0

    return rhs_elimination


def _build_rhs_gauss():
    @cfunc(lsoda_sig)
    def rhs_gauss(t, u, du, p):
        omega = p[0]
        amp = p[1]
        m = p[2]
        bb = p[3]
        cc = p[4]
        kk = p[5]
        a = p[6]
        th = u[2]
        ph = u[3]
        xd = u[4]
        yd = u[5]
        thd = u[6]
        s = np.sin(th)
        c = np.cos(th)
        sw = np.sin(omega * t)
        cw = np.cos(omega * t)
        jx = -amp * sw * c
        jy = -amp * sw * s
        gx = amp * omega * omega * sw * s + 2.0 * (-amp * omega * cw * c) * thd + (amp * sw * s) * thd * thd
        gy = -amp * omega * omega * sw * c + 2.0 * (-amp * omega * cw * s) * thd + (-amp * sw * c) * thd * thd
        # augmented matrix [M | b], row-major 5x6, in the scratch part of the data array
        w = I_WORK
        for i in range(30):
            p[w + i] = 0.0
        p[w + 0] = m
        p[w + 2] = m * jx
        p[w + 4] = s
        p[w + 5] = -m * gx
        p[w + 7] = m
        p[w + 8] = m * jy
        p[w + 10] = -c
        p[w + 11] = -m * gy
        p[w + 14] = bb + cc
        p[w + 15] = bb
        p[w + 16] = a
        p[w + 20] = bb
        p[w + 21] = bb
        p[w + 23] = -kk * ph
        p[w + 24] = -s
        p[w + 25] = c
        p[w + 26] = -a
        p[w + 29] = thd * (xd * c + yd * s)
        for col in range(5):
            piv = col
            best = abs(p[w + 6 * col + col])
            for row in range(col + 1, 5):
                v = abs(p[w + 6 * row + col])
                if v > best:
                    best = v
                    piv = row
            if piv != col:
                for j in range(col, 6):
                    tmp = p[w + 6 * col + j]
                    p[w + 6 * col + j] = p[w + 6 * piv + j]
                    p[w + 6 * piv + j] = tmp
            d = p[w + 6 * col + col]
            for row in range(col + 1, 5):
                f = p[w + 6 * row + col] / d
                if f != 0.0:
                    for j in range(col, 6):
                        p[w + 6 * row + j] -= f * p[w + 6 * col + j]
        for row in range(4, -1, -1):
            acc = p[w + 6 * row + 5]
            for j in range(row + 1, 5):
                acc -= p[w + 6 * row + j] * p[w + 6 * j + 5]
            p[w + 6 * row + 5] = acc / p[w + 6 * row + row]
        du[0] = xd
        du[1] = yd
        du[2] = thd
        du[3] = u[7]
        du[4] = p[w + 5]
        du[5] = p[w + 11]
        du[6] = p[w + 17]
        du[7] = p[w + 23]
        p[I_COUNT] += 1.0

    return rhs_gauss


@njit
def solve_sweep(funcptr, omegas, params, t_end, rtol, atol):
    """params = [A, m, B, C, k, a]; returns (mean J_LT, nfev, ok) per frequency."""
    nw = omegas.shape[0]
    n = WINDOW_INTERVALS
    means = np.empty(nw)
    nfev = np.zeros(nw, dtype=np.int64)
    ok = np.zeros(nw, dtype=np.bool_)
    amp = params[0]
    m = params[1]
    for i in range(nw):
        omega = omegas[i]
        window = WINDOW_PERIODS * (2.0 * np.pi / omega)
        t0 = t_end - window
        t_eval = np.empty(n + 2)
        t_eval[0] = 0.0
        for k in range(n):
            t_eval[k + 1] = t0 + window * k / n
        t_eval[n + 1] = t_end
        data = np.zeros(N_DATA)
        data[0] = omega
        data[1:N_PAR] = params
        u0 = np.zeros(8)
        usol, success = dop853(funcptr, u0, t_eval, data=data, rtol=rtol, atol=atol, mxstep=MXSTEP)
        acc = 0.0
        for k in range(n + 1):
            t = t_eval[k + 1]
            th = usol[k + 1, 2]
            thd = usol[k + 1, 6]
            s = np.sin(th)
            c = np.cos(th)
            sw = np.sin(omega * t)
            cw = np.cos(omega * t)
            xpd = -amp * omega * cw * s - thd * amp * sw * c
            ypd = amp * omega * cw * c - thd * amp * sw * s
            j = m * ((usol[k + 1, 4] + xpd) * c + (usol[k + 1, 5] + ypd) * s)
            if k == 0 or k == n:
                acc += j
            elif k % 2 == 1:
                acc += 4.0 * j
            else:
                acc += 2.0 * j
        means[i] = acc * (window / n) / 3.0 / window
        nfev[i] = np.int64(data[I_COUNT])
        ok[i] = success
    return means, nfev, ok


def main():
    ap = argparse.ArgumentParser(description="numba + numbalsoda DOP853 route for the beanie frequency sweep")
    ap.add_argument("--out", help="write results JSON here")
    ap.add_argument("-n", type=int, default=N_FREQ, help="number of frequencies over 0.3:2.0 (default 100)")
    ap.add_argument("--solver", choices=("elimination", "gauss"), default="elimination",
                    help="5x5 solve inside the cfunc: closed-form elimination (default) or Gaussian elimination")
    ap.add_argument("--package-import", action="store_true",
                    help="import dop853 via `from numbalsoda import dop853` (slower start-up, see module docstring)")
    args = ap.parse_args()

    omegas = np.array(frequencies(args.n))
    params = np.array([AMPLITUDE] + [PARAMS[k] for k in ("m", "B", "C", "k", "a")])

    t0 = time.perf_counter()
    rhs = build_rhs(args.solver)
    funcptr = rhs.address
    # Warm-up call compiles the sweep loop: one frequency over a single window (T = 3P).
    solve_sweep(funcptr, omegas[:1], params, WINDOW_PERIODS * 2.0 * math.pi / omegas[0], RTOL, ATOL)
    t1 = time.perf_counter()
    means, nfev, ok = solve_sweep(funcptr, omegas, params, T_END, RTOL, ATOL)
    t2 = time.perf_counter()

    means = [float(v) if good else math.nan for v, good in zip(means, ok)]
    if args.out:
        with open(args.out, "w") as f:
            json.dump(result_records(omegas.tolist(), means), f)

    print(
        json.dumps(
            {
                "impl": "numba-numbalsoda-dop853",
                "numbalsoda_import": "package" if PACKAGE_IMPORT else "dop853-driver",
                "solver": args.solver,
                "n_freq": len(omegas),
                "seconds_compile": t1 - t0,
                "seconds_solve": t2 - t1,
                "seconds_total": t2 - t0,
                "seconds_with_imports": t2 - _T_START,
                "nfev": int(nfev.sum()),
                "failures": int((~ok).sum()),
                "nonfinite": count_nonfinite(means),
            }
        )
    )


if __name__ == "__main__":
    main()
