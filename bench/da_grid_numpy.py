#!/usr/bin/env python3
"""Baseline: the exterior derivative dA of the three-link snake connection on a 201x201 grid, numpy.

The local connection A (3x2, rows x, y, theta; columns alpha1, alpha2) of the three-link
kinematic wheeled snake with equal links R = 1 and body frame link 1 is minus the
reconstruction matrix (xi = -A alpha'):

    D  = (2/R) (-sin a1 - sin(a1 - a2) + sin a2)
    -A = (1/D) [[cos a1 + cos(a1 - a2), 1 + cos a1],
                [0, 0],
                [(2/R)(sin a1 + sin(a1 - a2)), (2/R) sin a1]]

and dA_i = dA_{i,alpha2}/d alpha1 - dA_{i,alpha1}/d alpha2. It is computed on the whole
grid at once (201 points per axis over [-pi/2, pi/2], both ends included) with vectorised
central finite differences, step h = 1e-5; points with |a1 - a2| < 1e-12 (D = 0) are NaN.
The timed function builds the grid, evaluates the four shifted connections, differences
them and masks the diagonal; the time is the best of 20 (timeit).

The x component is checked against the closed form dA_x = -R / (4 sin^2((a1 - a2)/2)) and the
y component against 0. With --locomech PATH the whole grid is also compared with
`locomech snake curvature` (which writes -dA to a CSV file).

Prints one JSON line: {"impl": "numpy-fd", "seconds": best, ...}.
"""

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import timeit

import numpy as np

R = 1.0
N = 201
LO = -math.pi / 2.0
HI = math.pi / 2.0
H = 1e-5
MASK_TOL = 1e-12


def axis(n=N, lo=LO, hi=HI):
    """n points from lo to hi, the last exactly hi (same spacing formula as locomech's ShapeGrid)."""
    a = lo + (hi - lo) * np.arange(n, dtype=np.float64) / (n - 1)
    a[-1] = hi
    return a


def connection(a1, a2):
    """A (3x2) over arrays of shapes: returns [[A_x1, A_x2], [A_y1, A_y2], [A_th1, A_th2]]."""
    s1 = np.sin(a1)
    s12 = np.sin(a1 - a2)
    c1 = np.cos(a1)
    d = (2.0 / R) * (-s1 - s12 + np.sin(a2))
    zero = np.zeros_like(a1)
    return [
        [-(c1 + np.cos(a1 - a2)) / d, -(1.0 + c1) / d],
        [zero, zero],
        [-(2.0 / R) * (s1 + s12) / d, -(2.0 / R) * s1 / d],
    ]


def da_grid(n=N, h=H):
    """dA on the n x n grid; array of shape (3, n, n), index [component, i2 (alpha2), i1 (alpha1)]."""
    ax = axis(n)
    a1, a2 = np.meshgrid(ax, ax)  # a1 varies along the last axis
    a_p1 = connection(a1 + h, a2)
    a_m1 = connection(a1 - h, a2)
    a_p2 = connection(a1, a2 + h)
    a_m2 = connection(a1, a2 - h)
    inv = 1.0 / (2.0 * h)
    out = np.empty((3, n, n))
    for i in range(3):
        out[i] = (a_p1[i][1] - a_m1[i][1]) * inv - (a_p2[i][0] - a_m2[i][0]) * inv
    out[:, np.abs(a1 - a2) < MASK_TOL] = np.nan
    return out


def closed_form_x(n=N):
    ax = axis(n)
    a1, a2 = np.meshgrid(ax, ax)
    with np.errstate(divide="ignore"):
        exact = -R / (4.0 * np.sin((a1 - a2) / 2.0) ** 2)
    exact[np.abs(a1 - a2) < MASK_TOL] = np.nan
    return exact


def max_rel_err(approx, exact):
    ok = np.isfinite(approx) & np.isfinite(exact)
    return float(np.max(np.abs(approx[ok] - exact[ok]) / np.abs(exact[ok])))


def compare_locomech(exe, da, n):
    """Run `locomech snake curvature` and compare its -dA grid with the finite differences."""
    with tempfile.TemporaryDirectory(prefix="da_grid_") as tmp:
        cmd = [exe, "snake", "curvature", "--grid", str(n), "--out", tmp, "--format", "json"]
        proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} failed:\n{proc.stderr.strip()}")
        path = os.path.join(tmp, "curvature.csv")
        loco = np.full((3, n, n), np.nan)
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    if len(rows) != n * n:
        raise RuntimeError(f"locomech wrote {len(rows)} grid rows, expected {n * n}")
    ax = axis(n)
    for k, row in enumerate(rows):  # rows run over alpha1 fastest, then alpha2
        i2, i1 = divmod(k, n)
        if abs(float(row["alpha1"]) - ax[i1]) > 1e-12 or abs(float(row["alpha2"]) - ax[i2]) > 1e-12:
            raise RuntimeError(f"unexpected grid order in {path} at row {k}")
        for c, name in enumerate(("neg_dA_x", "neg_dA_y", "neg_dA_theta")):
            if row[name] != "":
                loco[c, i2, i1] = -float(row[name])
    both = np.isfinite(loco) & np.isfinite(da)
    masked_mismatch = int(np.sum(np.isfinite(loco) != np.isfinite(da)))
    scale = np.maximum(np.abs(loco), 1.0)
    err = np.where(both, np.abs(da - loco) / scale, 0.0)
    return {
        "max_rel_diff_vs_locomech": {name: float(err[c].max()) for c, name in enumerate(("x", "y", "theta"))},
        "mask_mismatches_vs_locomech": masked_mismatch,
    }


def main():
    ap = argparse.ArgumentParser(description="numpy finite-difference baseline for the 201x201 dA grid")
    ap.add_argument("-n", type=int, default=N, help="points per axis (default 201)")
    ap.add_argument("--repeat", type=int, default=20, help="timeit repetitions; the best is reported (default 20)")
    ap.add_argument("--locomech", help="also compare the grid with `PATH snake curvature`")
    args = ap.parse_args()

    timer = timeit.Timer(lambda: da_grid(args.n))
    best = min(timer.repeat(repeat=args.repeat, number=1))
    da = da_grid(args.n)
    summary = {
        "impl": "numpy-fd",
        "grid": args.n,
        "h": H,
        "seconds": best,
        "repeat": args.repeat,
        "masked": int(np.isnan(da[0]).sum()),
        "max_rel_err_x_vs_closed_form": max_rel_err(da[0], closed_form_x(args.n)),
        "max_abs_y": float(np.nanmax(np.abs(da[1]))),
    }
    if args.locomech:
        try:
            summary.update(compare_locomech(args.locomech, da, args.n))
        except (OSError, RuntimeError) as e:
            print(f"warning: locomech comparison failed: {e}", file=sys.stderr)
            summary["locomech_comparison"] = "failed"
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
