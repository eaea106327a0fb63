"""Reference solutions of two of Hairer, Nørsett & Wanner's test problems (Solving ODEs I,
§II.10) for the integrator tests, by mpmath's arbitrary-precision Taylor-series solver.

* Brusselator: y1' = 1 + y1² y2 − 4 y1, y2' = 3 y1 − y1² y2, y(0) = (1.5, 3), at t = 1, 10, 20.
* Arenstorf orbit (restricted three-body problem): the periodic orbit of period
  T = 17.0652165601579625588917206249, whose state must return to y(0) at t = T; the state is
  also given at t = T/2.

Run:  python3 ode_oracle.py   (writes ode_reference.json next to this file)
"""

import json
from pathlib import Path

import mpmath

mpmath.mp.dps = 30


def brusselator():
    f = lambda t, y: [1 + y[0] ** 2 * y[1] - 4 * y[0], 3 * y[0] - y[0] ** 2 * y[1]]
    sol = mpmath.odefun(f, 0, [mpmath.mpf("1.5"), mpmath.mpf(3)])
    return [{"t": t, "y": [float(v) for v in sol(t)]} for t in [1, 10, 20]]


MU = mpmath.mpf("0.012277471")
T = mpmath.mpf("17.0652165601579625588917206249")
Y0 = [mpmath.mpf("0.994"), mpmath.mpf(0), mpmath.mpf(0), mpmath.mpf("-2.00158510637908252240537862224")]


def arenstorf():
    mu, nu = MU, 1 - MU

    def f(t, y):
        x, z, xd, zd = y
        d1 = ((x + mu) ** 2 + z ** 2) ** mpmath.mpf(1.5)
        d2 = ((x - nu) ** 2 + z ** 2) ** mpmath.mpf(1.5)
        return [xd, zd, x + 2 * zd - nu * (x + mu) / d1 - mu * (x - nu) / d2, z - 2 * xd - nu * z / d1 - mu * z / d2]

    sol = mpmath.odefun(f, 0, Y0)
    return [{"t": float(t), "y": [float(v) for v in sol(t)]} for t in [T / 2, T]]


def main():
    out = {
        "generator": "crates/locomech/tests/oracle/ode_oracle.py (mpmath %s, 30 digits)" % mpmath.__version__,
        "brusselator": {"y0": [1.5, 3.0], "solution": brusselator()},
        "arenstorf": {"mu": float(MU), "period": float(T), "y0": [float(v) for v in Y0], "solution": arenstorf()},
    }
    Path(__file__).with_name("ode_reference.json").write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
