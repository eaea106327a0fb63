#!/usr/bin/env python3
"""Write the 1000-gait batch file for `locomech snake gait --batch`.

Columns: B1,B2,phase,c1,c2 (B1 = B2 = B, c1 = c2 = 0); floats are written with
repr() so they round-trip exactly.
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from snake_gaits import N_GAITS, gait_params  # noqa: E402


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default=os.path.join(here, "snake_batch.csv"))
    ap.add_argument("-n", type=int, default=N_GAITS, help="number of gaits")
    args = ap.parse_args()
    with open(args.out, "w", newline="\n") as f:
        f.write("B1,B2,phase,c1,c2\n")
        for _, amp, phase in gait_params(args.n):
            f.write(f"{amp!r},{amp!r},{phase!r},0.0,0.0\n")
    print(f"wrote {args.n} gaits to {args.out}")


if __name__ == "__main__":
    main()
