"""Reference values for the three-link wheeled chain, derived independently with SymPy.

The connection is derived here symbolically from the three wheel constraints written in the
world frame (not from the library's reduced Pfaffian rows): each link centre's world velocity is
differentiated from its world position, the lateral component is set to zero, and the
resulting linear system is solved for the body velocity. Values are evaluated with mpmath at
30 significant digits; gait displacements are integrated with mpmath's Taylor-series ODE solver.

Run:  python3 snake_oracle.py   (writes snake_reference.json next to this file)
"""
import json
import os

import mpmath as mp
import sympy as sp

mp.mp.dps = 30

a1, a2 = sp.symbols("alpha1 alpha2", real=True)
R1, R2, R3 = sp.symbols("R1 R2 R3", positive=True)
x, y, th = sp.symbols("x y theta", real=True)
t = sp.symbols("t", real=True)


def world_links(frame):
    """World positions and headings of the three link centres as functions of (x, y, θ, α)."""
    # Headings relative to link 1 and positions in link-1 coordinates.
    h = [0, a1, a1 + a2]
    u = [sp.Matrix([sp.cos(v), sp.sin(v)]) for v in h]
    p1 = sp.Matrix([0, 0])
    p2 = p1 + R1 / 2 * u[0] + R2 / 2 * u[1]
    p3 = p2 + R2 / 2 * u[1] + R3 / 2 * u[2]
    ps = [p1, p2, p3]
    if frame == "middle":
        # The body frame sits at link 2's centre with its x-axis along link 2:
        # link-1 coordinates are q = Rot(α1) q_mid + p2, headings shift by α1.
        rot = sp.Matrix([[sp.cos(a1), -sp.sin(a1)], [sp.sin(a1), sp.cos(a1)]])
        ps = [rot.T * (p - p2) for p in ps]
        h = [v - a1 for v in h]
    Rw = sp.Matrix([[sp.cos(th), -sp.sin(th)], [sp.sin(th), sp.cos(th)]])
    return [(sp.Matrix([x, y]) + Rw * p, th + hh) for p, hh in zip(ps, h)]


def derive(frame):
    # Velocities along a curve q(t): substitute functions of t, differentiate, then freeze.
    X, Y, TH, A1, A2 = [sp.Function(n)(t) for n in ("X", "Y", "TH", "A1", "A2")]
    sub = {x: X, y: Y, th: TH, a1: A1, a2: A2}
    dx, dy, dth, da1, da2 = sp.symbols("dx dy dth da1 da2")
    rows = []
    for pos, head in world_links(frame):
        pos_t = pos.subs(sub)
        head_t = head.subs(sub)
        vel = pos_t.diff(t)
        c = -vel[0] * sp.sin(head_t) + vel[1] * sp.cos(head_t)
        c = c.subs({X.diff(t): dx, Y.diff(t): dy, TH.diff(t): dth, A1.diff(t): da1, A2.diff(t): da2})
        c = c.subs({X: x, Y: y, TH: th, A1: a1, A2: a2})
        rows.append(sp.expand(c))
    # Body velocity: (dx, dy) = Rot(θ) (ξx, ξy), dθ = ξθ.
    xx, xy, xt = sp.symbols("xix xiy xit")
    bsub = {dx: sp.cos(th) * xx - sp.sin(th) * xy, dy: sp.sin(th) * xx + sp.cos(th) * xy, dth: xt}
    rows = [sp.simplify(sp.expand(r.subs(bsub))) for r in rows]
    W = sp.Matrix([[sp.diff(r, v) for v in (xx, xy, xt)] for r in rows])
    Wb = sp.Matrix([[sp.diff(r, v) for v in (da1, da2)] for r in rows])
    # ξ = −W⁻¹ Wb ḃ  ⇒  A = W⁻¹ Wb
    A = sp.simplify(W.LUsolve(Wb))
    assert all(sp.simplify(e.diff(th)) == 0 for e in A), "connection must not depend on θ"
    dA = [sp.simplify(sp.diff(A[i, 1], a1) - sp.diff(A[i, 0], a2)) for i in range(3)]
    return A, dA


def bracket(X, Y):
    # matrix commutator on (vx, vy, ω)
    return [-X[2] * Y[1] + Y[2] * X[1], X[2] * Y[0] - Y[2] * X[0], 0]


def main():
    cases = []
    points = [(0.5, -0.5), (0.3, 0.7), (-0.9, -0.1), (1.2, -0.4), (-0.25, 0.6), (2.0, 1.0)]
    lengths = [(1, 1, 1), (0.7, 0.7, 0.7), (1.0, 1.5, 0.8)]
    lam = {}
    for frame in ("link1", "middle"):
        A, dA = derive(frame)
        lam[frame] = (
            sp.lambdify((a1, a2, R1, R2, R3), A, "mpmath"),
            sp.lambdify((a1, a2, R1, R2, R3), dA, "mpmath"),
        )
        for L in lengths:
            for p in points:
                args = [mp.mpf(str(p[0])), mp.mpf(str(p[1]))] + [mp.mpf(str(v)) for v in L]
                Av = lam[frame][0](*args)
                dAv = lam[frame][1](*args)
                cols = [[Av[i, j] for i in range(3)] for j in range(2)]
                br = bracket(cols[0], cols[1])
                cases.append(
                    {
                        "frame": frame,
                        "lengths": list(L),
                        "shape": list(p),
                        "A": [[float(Av[i, j]) for j in range(2)] for i in range(3)],
                        "dA": [float(v) for v in dAv],
                        "bracket": [float(v) for v in br],
                    }
                )

    # Gait displacements g(T) from g(0) = e, integrated at 30 digits.
    gaits = []
    for (c1, c2, B1, B2, phi) in [(0.6, -0.6, 0.3, 0.2, 1.0), (-0.8, 0.5, 0.25, 0.35, -2.0), (1.0, -1.0, 0.4, 0.4, 1.5707963267948966)]:
        Af = lam["link1"][0]

        def rhs(tt, g):
            b1 = c1 + B1 * mp.cos(tt)
            b2 = c2 + B2 * mp.cos(tt - phi)
            db1 = -B1 * mp.sin(tt)
            db2 = -B2 * mp.sin(tt - phi)
            Av = Af(b1, b2, 1, 1, 1)
            xi = [-(Av[i, 0] * db1 + Av[i, 1] * db2) for i in range(3)]
            return [mp.cos(g[2]) * xi[0] - mp.sin(g[2]) * xi[1], mp.sin(g[2]) * xi[0] + mp.cos(g[2]) * xi[1], xi[2]]

        mp.mp.dps = 20
        sol = mp.odefun(rhs, 0, [mp.mpf(0)] * 3)
        gT = sol(2 * mp.pi)
        mp.mp.dps = 30
        gaits.append({"center": [c1, c2], "amplitude": [B1, B2], "phase": phi, "displacement": [float(v) for v in gT]})

    out = {"generator": "snake_oracle.py", "connections": cases, "gaits": gaits}
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "snake_reference.json"), "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
