"""Reference values for the three-link wheeled snake riding on a translating platform.

The robot (three links R1, R2, R3, one wheel at each link centre) is described relative to the
platform by the pose (x, y, θ) of link 1's centre (x-axis along link 1, towards link 2) and the
joint angles α1, α2.  Link headings are θ1 = θ, θ2 = θ + α1, θ3 = θ + α1 + α2 and the link centres,
relative to the platform, are

    c1 = (x, y)
    c2 = c1 + (R1/2) e(θ1) + (R2/2) e(θ2)
    c3 = c2 + (R2/2) e(θ2) + (R3/2) e(θ3),         e(φ) = (cos φ, sin φ).

The platform translates without rotating; its inertial position is (xp, yp).

Derivation (all symbolic, SymPy):

1. The relative velocities ċ_i are obtained by the chain rule from c_i(x, y, θ, α1, α2).  The
   wheels roll on the platform, so −ċ_ix sin θ_i + ċ_iy cos θ_i = 0 for i = 1, 2, 3.  These three
   equations are solved for (ẋ, ẏ, θ̇) as linear functions of (α̇1, α̇2).
2. The Lagrangian uses inertial velocities,
       L = ½ Σ_i [ Ml |(ẋp, ẏp) + ċ_i|² + J θ̇_i² ] + ½ Mp (ẋp² + ẏp²),
   with the constrained robot velocities substituted.  The platform momentum is
   p = (∂L/∂ẋp, ∂L/∂ẏp), obtained by differentiating L itself.
3. p = P is solved for (ẋp, ẏp).  With P = 0 the body-frame platform velocity
   (u̇p, v̇p) = Rot(θ)ᵀ (ẋp, ẏp) is linear in α̇ and defines the external connection by
   (u̇p, v̇p) = −A_ext(α) α̇  (rows u, v; columns α1, α2).
4. The curvature-like terms dA_ext_i = ∂A_ext[i,1]/∂α1 − ∂A_ext[i,0]/∂α2 are obtained by symbolic
   differentiation of the expressions from step 3, and det A_ext from the 2×2 determinant.
5. The robot's own connection A (rows x, y, θ) is recorded as well: ξ = −A α̇ with
   (ẋ, ẏ) = Rot(θ) (ξx, ξy), θ̇ = ξθ.

The expressions are not simplified; they still contain θ (and nominally J), so independence of
θ, x, y, xp, yp and J is checked numerically at random points at 30 digits, and the symbolic
derivatives are cross-checked against mpmath numerical differentiation.  All values are evaluated
with mpmath at 30 significant digits and stored as floats.

The "momentum" cases solve p = P for (ẋp, ẏp) directly from the Lagrangian for a nonzero
platform momentum P, at a given heading θ, shape and shape rate.

Run:  python3 platform_oracle.py   (writes platform_reference.json next to this file)
"""
import json
import os
import random

import mpmath as mp
import sympy as sp

mp.mp.dps = 30

a1, a2 = sp.symbols("alpha1 alpha2", real=True)
R1, R2, R3 = sp.symbols("R1 R2 R3", positive=True)
Ml, Mp, J = sp.symbols("Ml Mp J", positive=True)
x, y, th, xp, yp = sp.symbols("x y theta xp yp", real=True)
dx, dy, dth, da1, da2 = sp.symbols("dx dy dth da1 da2", real=True)
dxp, dyp = sp.symbols("dxp dyp", real=True)
P1, P2 = sp.symbols("P1 P2", real=True)

Q = [x, y, th, a1, a2]
DQ = [dx, dy, dth, da1, da2]
ARGS = (a1, a2, th, x, y, xp, yp, R1, R2, R3, Ml, Mp, J)


def e(phi):
    return sp.Matrix([sp.cos(phi), sp.sin(phi)])


def rot(phi):
    return sp.Matrix([[sp.cos(phi), -sp.sin(phi)], [sp.sin(phi), sp.cos(phi)]])


def derive():
    heads = [th, th + a1, th + a1 + a2]
    c1 = sp.Matrix([x, y])
    c2 = c1 + R1 / 2 * e(heads[0]) + R2 / 2 * e(heads[1])
    c3 = c2 + R2 / 2 * e(heads[1]) + R3 / 2 * e(heads[2])
    cs = [c1, c2, c3]
    qd = sp.Matrix(DQ)
    # Relative velocities by the chain rule.
    cdots = [c.jacobian(Q) * qd for c in cs]
    hdots = [sp.Matrix([h]).jacobian(Q) * qd for h in heads]
    hdots = [h[0] for h in hdots]

    # Rolling constraints relative to the platform, solved for (ẋ, ẏ, θ̇).
    cons = [-cd[0] * sp.sin(h) + cd[1] * sp.cos(h) for cd, h in zip(cdots, heads)]
    W = sp.Matrix([[sp.diff(cn, v) for v in (dx, dy, dth)] for cn in cons])
    Wb = sp.Matrix([[sp.diff(cn, v) for v in (da1, da2)] for cn in cons])
    # Sanity: constraints are exactly linear in the velocities.
    for cn in cons:
        resid = sp.expand(cn - sum(sp.diff(cn, v) * v for v in DQ))
        assert resid == 0
    # Cramer's rule (no pivoting, valid for every θ away from the singular shapes).
    sol = W.adjugate() * (-Wb * sp.Matrix([da1, da2])) / W.det()
    rsub = {dx: sol[0], dy: sol[1], dth: sol[2]}

    # Robot connection: ξ = Rot(θ)ᵀ (ẋ, ẏ), ξθ = θ̇, ξ = −A α̇.
    xi = rot(th).T * sp.Matrix([sol[0], sol[1]])
    xi = sp.Matrix([xi[0], xi[1], sol[2]])
    A_int = -xi.jacobian([da1, da2])

    # Lagrangian with inertial velocities and constrained robot velocities.
    vp = sp.Matrix([dxp, dyp])
    L = sp.Rational(1, 2) * Mp * (dxp**2 + dyp**2)
    for cd, hd in zip(cdots, hdots):
        vi = vp + cd.subs(rsub)
        L += sp.Rational(1, 2) * (Ml * (vi[0] ** 2 + vi[1] ** 2) + J * hd.subs(rsub) ** 2)
    pmom = [sp.diff(L, dxp), sp.diff(L, dyp)]
    # p is affine in (ẋp, ẏp): p = M vp + b.  Solve M vp = P − b.
    pmom = sp.Matrix(pmom)
    M = pmom.jacobian([dxp, dyp])
    assert all(sp.diff(m, v) == 0 for m in M for v in (dxp, dyp)), "momentum must be affine in platform velocity"
    b = pmom.subs({dxp: 0, dyp: 0})
    vplat = M.adjugate() * (sp.Matrix([P1, P2]) - b) / M.det()

    # Zero momentum: body-frame platform velocity = −A_ext α̇.
    vbody = rot(th).T * vplat.subs({P1: 0, P2: 0})
    A_ext = -vbody.jacobian([da1, da2])
    # Must be linear in α̇ (no remainder).
    for i in range(2):
        resid = vbody[i] + A_ext[i, 0] * da1 + A_ext[i, 1] * da2
        chk = sp.lambdify((da1, da2) + ARGS, resid, "mpmath")
        vals = [mp.mpf(v) for v in ("0.37", "-1.1", "0.5", "-0.3", "0.7", "0.1", "0.2", "0.3", "0.4",
                                    "1", "1.5", "0.8", "0.7", "3", "0.3")]
        assert abs(chk(*vals)) < mp.mpf(10) ** -25
    dA_ext = [sp.diff(A_ext[i, 1], a1) - sp.diff(A_ext[i, 0], a2) for i in range(2)]
    det = A_ext[0, 0] * A_ext[1, 1] - A_ext[0, 1] * A_ext[1, 0]
    return A_int, A_ext, dA_ext, det, vplat


def mpf(v):
    return mp.mpf(str(v))


def main():
    A_int, A_ext, dA_ext, det, vplat = derive()
    f_int = sp.lambdify(ARGS, A_int, "mpmath")
    f_ext = sp.lambdify(ARGS, A_ext, "mpmath")
    f_dA = sp.lambdify(ARGS, dA_ext, "mpmath")
    f_det = sp.lambdify(ARGS, det, "mpmath")
    f_vp = sp.lambdify((da1, da2, P1, P2) + ARGS, vplat, "mpmath")

    def args(shape, params, theta=0, gx=0, gy=0, px=0, py=0, Jv=None):
        Jv = params["J"] if Jv is None else Jv
        return [mpf(shape[0]), mpf(shape[1]), mpf(theta), mpf(gx), mpf(gy), mpf(px), mpf(py),
                mpf(params["R1"]), mpf(params["R2"]), mpf(params["R3"]),
                mpf(params["Ml"]), mpf(params["Mp"]), mpf(Jv)]

    points = [(0.5, -0.3), (0.3, 0.7), (-0.9, -0.1), (1.2, -0.4), (-0.25, 0.6), (2.0, 1.0), (0.4, -0.4)]
    psets = [
        {"R1": 1, "R2": 1, "R3": 1, "Ml": 1, "Mp": 1, "J": 0.1},
        {"R1": 1, "R2": 1, "R3": 1, "Ml": 2, "Mp": 5, "J": 0},
        {"R1": 1, "R2": 1.5, "R3": 0.8, "Ml": 0.7, "Mp": 3, "J": 0.3},
    ]

    # (1) Independence of θ, x, y, xp, yp and J at random points (30 digits).
    rng = random.Random(12345)
    worst = mp.mpf(0)
    worst_int = mp.mpf(0)
    for params in psets:
        for pt in points:
            ref = f_ext(*args(pt, params))
            ref_dA = f_dA(*args(pt, params))
            ref_int = f_int(*args(pt, params))
            for _ in range(4):
                other = args(pt, params, theta=rng.uniform(-3, 3), gx=rng.uniform(-5, 5), gy=rng.uniform(-5, 5),
                             px=rng.uniform(-5, 5), py=rng.uniform(-5, 5), Jv=rng.uniform(0, 2))
                Av = f_ext(*other)
                dAv = f_dA(*other)
                Ai = f_int(*other)
                worst = max(worst, max(abs(Av[i, j] - ref[i, j]) for i in range(2) for j in range(2)),
                            max(abs(dAv[i] - ref_dA[i]) for i in range(2)))
                worst_int = max(worst_int, max(abs(Ai[i, j] - ref_int[i, j]) for i in range(3) for j in range(2)))
    print("(1) max |ΔA_ext|, |ΔdA_ext| over random θ, x, y, xp, yp, J:", mp.nstr(worst, 5))
    print("    max |ΔA_int| over the same:", mp.nstr(worst_int, 5))
    assert worst < mp.mpf(10) ** -20 and worst_int < mp.mpf(10) ** -20

    # Cross-check the symbolic curl against numerical differentiation.
    worst_d = mp.mpf(0)
    for params in psets:
        for pt in points:
            base = args(pt, params)

            def comp(i, j, u, v):
                aa = list(base)
                aa[0], aa[1] = u, v
                return f_ext(*aa)[i, j]

            dAv = f_dA(*base)
            for i in range(2):
                num = mp.diff(lambda u: comp(i, 1, u, base[1]), base[0]) - mp.diff(lambda v: comp(i, 0, base[0], v), base[1])
                worst_d = max(worst_d, abs(num - dAv[i]))
    print("    max |dA_ext(symbolic) − dA_ext(numerical)|:", mp.nstr(worst_d, 5))
    assert worst_d < mp.mpf(10) ** -15

    cases = []
    table = {}
    for pi, params in enumerate(psets):
        for pt in points:
            a = args(pt, params)
            Av = f_ext(*a)
            dAv = f_dA(*a)
            dv = f_det(*a)
            Ai = f_int(*a)
            table[(pi, pt)] = (Av, dAv, dv)
            cases.append(
                {
                    "params": params,
                    "shape": list(pt),
                    "A_ext": [[float(Av[i, j]) for j in range(2)] for i in range(2)],
                    "dA_ext": [float(v) for v in dAv],
                    "det": float(dv),
                    "A_int": [[float(Ai[i, j]) for j in range(2)] for i in range(3)],
                }
            )

    # (2) Mass scaling for equal links: A_ext ∝ Ml / (3 Ml + Mp).
    k0 = mpf(1) / (3 * 1 + 1)
    k1 = mpf(2) / (3 * 2 + 5)
    worst_s = mp.mpf(0)
    for pt in points:
        A0 = table[(0, pt)][0]
        A1 = table[(1, pt)][0]
        worst_s = max(worst_s, max(abs(A0[i, j] / k0 - A1[i, j] / k1) for i in range(2) for j in range(2)))
    print("(2) expected ratio A_ext(set1)/A_ext(set2) =", mp.nstr(k0 / k1, 20),
          "; max |A0/k0 − A1/k1| =", mp.nstr(worst_s, 5))
    r = table[(0, (0.5, -0.3))][0][0, 0] / table[(1, (0.5, -0.3))][0][0, 0]
    print("    observed ratio at (0.5, −0.3), entry uu1:", mp.nstr(r, 20))
    assert worst_s < mp.mpf(10) ** -20

    # (3) det A_ext on α1 = −α2 for equal links.
    for pi in (0, 1):
        print("(3) det A_ext at (0.4, −0.4), set", pi + 1, ":", mp.nstr(table[(pi, (0.4, -0.4))][2], 5))
    print("    det A_ext at (0.4, −0.4), set 3 (unequal links):", mp.nstr(table[(2, (0.4, -0.4))][2], 10))

    # (4) Values at (0.5, −0.3) for the first parameter set.
    Av, dAv, dv = table[(0, (0.5, -0.3))]
    print("(4) A_ext(0.5, −0.3), set 1 =", [[mp.nstr(Av[i, j], 17) for j in range(2)] for i in range(2)])
    print("    dA_ext =", [mp.nstr(v, 17) for v in dAv], " det =", mp.nstr(dv, 17))

    # Reconstruction with nonzero platform momentum, solved directly from the Lagrangian.
    mcases = [
        ({"R1": 1, "R2": 1, "R3": 1, "Ml": 1, "Mp": 2, "J": 0.1}, 0.7, (0.5, -0.3), (0.3, -0.8), (0.4, -0.25)),
        ({"R1": 1, "R2": 1.5, "R3": 0.8, "Ml": 0.7, "Mp": 3, "J": 0.3}, -1.2, (0.3, 0.7), (-0.5, 0.4), (-0.3, 0.6)),
        ({"R1": 1, "R2": 1, "R3": 1, "Ml": 2, "Mp": 5, "J": 0}, 2.5, (1.2, -0.4), (0.7, 0.2), (1.0, 0.5)),
    ]
    momentum = []
    for params, theta, shape, rate, P in mcases:
        a = args(shape, params, theta=theta)
        v = f_vp(mpf(rate[0]), mpf(rate[1]), mpf(P[0]), mpf(P[1]), *a)
        # Consistency: v = P/(3Ml+Mp) − Rot(θ) A_ext α̇.
        Av = f_ext(*a)
        m = 3 * mpf(params["Ml"]) + mpf(params["Mp"])
        c, s = mp.cos(mpf(theta)), mp.sin(mpf(theta))
        bu = -(Av[0, 0] * mpf(rate[0]) + Av[0, 1] * mpf(rate[1]))
        bv = -(Av[1, 0] * mpf(rate[0]) + Av[1, 1] * mpf(rate[1]))
        pred = [mpf(P[0]) / m + c * bu - s * bv, mpf(P[1]) / m + s * bu + c * bv]
        err = max(abs(pred[0] - v[0]), abs(pred[1] - v[1]))
        print("momentum case θ =", theta, ": platform velocity =", [mp.nstr(w, 17) for w in v],
              " |v − (P/M − Rot A_ext α̇)| =", mp.nstr(err, 5))
        assert err < mp.mpf(10) ** -20
        momentum.append(
            {
                "params": params,
                "theta": theta,
                "shape": list(shape),
                "shape_rate": list(rate),
                "p": list(P),
                "platform_velocity": [float(v[0]), float(v[1])],
            }
        )

    out = {"generator": "platform_oracle.py", "cases": cases, "momentum": momentum}
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "platform_reference.json"), "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
