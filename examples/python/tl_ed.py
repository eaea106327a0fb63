#!/usr/bin/env python3
"""Fig. TL-ED of the paper from Python: the x and θ components of the curvature d(−A) of the
three-link kinematic wheeled snake over its joint space (link-1 frame, R = 1), with the centred
clockwise unit-circle gait B1 = B2 = 1, φ = −π/2 drawn on both maps.

    python examples/python/tl_ed.py [--out tl-ed.png] [--grid 201]

Singular shapes (the line α1 = α2, where the wheel axles meet) are masked. The gait crosses
that line, so its Stokes estimate does not exist; the script prints the exact displacement
g(T) from the reconstruction instead. Runs headless (matplotlib's Agg backend).
"""

import argparse
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import locomech  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="tl-ed.png", help="output image (PNG, SVG or PDF)")
    ap.add_argument("--grid", type=int, default=201, help="grid points per axis")
    args = ap.parse_args()

    snake = locomech.Snake(R=1.0, frame="link1")
    field = snake.curvature(grid=args.grid)
    axis, neg_da = field["axis"], field["neg_dA"]  # neg_dA[i2, i1, component]
    gait = snake.gait(amplitude=[1.0, 1.0], phase=-math.pi / 2, samples=400)

    fig, axes = plt.subplots(1, 2, figsize=(10, 4.4), constrained_layout=True)
    for ax, k, name in [(axes[0], 0, "x"), (axes[1], 2, "θ")]:
        z = np.ma.masked_invalid(neg_da[:, :, k])
        lim = np.nanpercentile(np.abs(neg_da[:, :, k]), 98)
        im = ax.pcolormesh(axis, axis, z, shading="auto", cmap="RdBu_r", vmin=-lim, vmax=lim)
        ax.contour(axis, axis, z.filled(np.nan), levels=12, colors="k", linewidths=0.4)
        ax.plot(gait["shape"][:, 0], gait["shape"][:, 1], "k-", lw=1.6)
        ax.set_aspect("equal")
        ax.set_xlabel("α1 (rad)")
        ax.set_ylabel("α2 (rad)")
        ax.set_title(f"d(−A)_{name}")
        fig.colorbar(im, ax=ax, shrink=0.85)
    fig.suptitle("Three-link wheeled snake, link-1 frame: curvature with the gait B1 = B2 = 1, φ = −π/2")
    fig.savefig(args.out, dpi=120)

    x, y, theta = gait["displacement"]
    masked = int(np.isnan(neg_da[:, :, 0]).sum())
    print(f"wrote {args.out}: {args.grid}x{args.grid} grid, {masked} singular points masked")
    print(f"g(T) = (x, y, θ) = ({x:.6f}, {y:.6f}, {theta:.2e}); Stokes: {gait['stokes_note']}")


if __name__ == "__main__":
    main()
