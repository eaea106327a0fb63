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
from matplotlib import colors  # noqa: E402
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

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), constrained_layout=True)
    x = np.ma.masked_invalid(neg_da[:, :, 0])
    theta = np.ma.masked_invalid(neg_da[:, :, 2])
    # d(−A) grows like 1/dist² towards the singular line: logarithmic colour scales, as the
    # paper's figure (x is positive; θ changes sign, so a symmetric log scale)
    panels = [
        (axes[0], x, colors.LogNorm(vmin=x.min(), vmax=x.max()), "viridis", "d(−A), x component"),
        (axes[1], theta, colors.SymLogNorm(linthresh=1.0, vmin=-abs(theta).max(), vmax=abs(theta).max()),
         "RdBu_r", "d(−A), θ component"),
    ]
    for ax, z, norm, cmap, title in panels:
        im = ax.pcolormesh(axis, axis, z, shading="auto", cmap=cmap, norm=norm)
        ax.plot(axis, axis, "w--", lw=0.8, label="singular line α1 = α2")
        ax.plot(gait["shape"][:, 0], gait["shape"][:, 1], "k-", lw=1.8, label="gait B1 = B2 = 1, φ = −π/2")
        ax.set_aspect("equal")
        ax.set_xlabel("α1 (rad)")
        ax.set_ylabel("α2 (rad)")
        ax.set_title(f"{title} (R = 1)")
        ax.legend(loc="upper left", fontsize=8)
        fig.colorbar(im, ax=ax, shrink=0.9)
    fig.suptitle("Fig. TL-ED: three-link wheeled snake, link-1 frame")
    fig.savefig(args.out, dpi=120)

    x, y, theta = gait["displacement"]
    masked = int(np.isnan(neg_da[:, :, 0]).sum())
    print(f"wrote {args.out}: {args.grid}x{args.grid} grid, {masked} singular points masked")
    print(f"g(T) = (x, y, θ) = ({x:.6f}, {y:.6f}, {theta:.2e}); Stokes: {gait['stokes_note']}")


if __name__ == "__main__":
    main()
