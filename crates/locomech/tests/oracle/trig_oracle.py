"""Reference values of sin and cos for `locomech::scalar::sin_cos` (src/scalar.rs).

The arguments are doubles; mpmath evaluates sin and cos of each exactly (50 significant
digits, far beyond the 17 a double needs) and rounds them to the nearest double. Ranges:
small, moderate, large (past 1.6e6, where argument reduction gets hard), huge, and the hardest
cases for argument reduction: the doubles nearest to multiples of pi/2.

Run:  python3 trig_oracle.py   (writes trig_reference.json next to this file)
"""

import json
import random
from pathlib import Path

import mpmath

mpmath.mp.dps = 50


def main():
    rng = random.Random(20261216)
    xs = [0.0, 1e-300, -1e-20, 1e-8, 0.5, -1.0, 3.0]
    for lo, hi, n in [(-8.0, 8.0, 400), (-400.0, 400.0, 400), (-2e6, 2e6, 400), (-1e12, 1e12, 100)]:
        xs += [rng.uniform(lo, hi) for _ in range(n)]
    xs += [1e300, -1e300, 1.5e6, 1.6e6, 1.7e6]
    # doubles nearest to k * pi / 2, where cancellation in the reduction is worst
    for k in [1, 2, 3, 7, 100, 1001, 65536, 999_999, 1_000_000, 1_018_000]:
        x = float(mpmath.mpf(k) * mpmath.pi / 2)
        xs += [x, -x]
    rows = []
    for x in xs:
        m = mpmath.mpf(x)  # exact: every double is a binary rational
        rows.append({"x": x, "sin": float(mpmath.sin(m)), "cos": float(mpmath.cos(m))})
    out = {
        "generator": "crates/locomech/tests/oracle/trig_oracle.py (mpmath %s, 50 digits)" % mpmath.__version__,
        "values": rows,
    }
    Path(__file__).with_name("trig_reference.json").write_text(json.dumps(out, separators=(",", ":")).replace("},{", "},\n{") + "\n")


if __name__ == "__main__":
    main()
