"""Reference values for drag-dominated swimmers (resistive force theory), derived independently
with SymPy.

What is derived, and how:

* A chain of n slender links (lengths l_i, drag per unit length c_t along and c_n across the
  link) joined end to end. The body frame sits on link k at an offset o along it, its x-axis
  along link k; the fiber g = (x, y, theta) is its world pose. Link headings psi_k = theta,
  psi_{i+1} = psi_i + alpha_i (and backwards from link k), so the world position of the
  material point at arc length s from link i's centre is an explicit function
  X_i(x, y, theta, alpha, s), built outward from the frame's link through the joints.
* Its velocity is obtained by substituting functions of time for (x, y, theta, alpha),
  differentiating X_i and freezing the result. The fluid's velocity there is
  u(X) = U + Gamma X (a linear background flow; U = Gamma = 0 for still fluid), and the force
  per unit length is f = -(c_t (t.v) t + c_n (n.v) n) with v = Xdot - u(X), t = (cos psi_i,
  sin psi_i), n = (-sin psi_i, cos psi_i). Force and torque (about the frame's origin) are the
  integrals over s in [-l_i/2, l_i/2], summed over links, done symbolically.
* Zero force and torque are three equations linear in (xdot, ydot, thetadot, alphadot, U,
  Gamma): W qdot + W_b alphadot + W_U U + W_G vec(Gamma) = 0, read off by differentiation.
  With (xdot, ydot) = Rot(theta)(xi_x, xi_y), thetadot = xi_theta: xi = -A alphadot (still
  fluid), and the drift of a rigid shape in a flow is xi at alphadot = 0. W, W_b are evaluated
  at a world pose away from the identity and A is checked to be independent of it.
* dA_ij from the exact derivatives of the symbolic W and W_b (dA/dalpha_k = W^-1 (dW_b/dalpha_k
  - dW/dalpha_k A)), checked against fourth-order central differences of A at 70 digits.
  [A_i, A_j] is the commutator of the columns' se(2) matrices.
* The dissipated power Q = sum of int (c_t (t.v)^2 + c_n (n.v)^2) ds in still fluid is a
  quadratic form in (qdot, alphadot); with qdot = -W^-1 W_b alphadot it is alphadotT M alphadot,
  and M is reported (no Schur complement of the library's drag tensor is used).
* Gait displacements: b_k(s) = c_k + B_k cos(s - phi_k), g(2 pi) from g(0) = e by mp.odefun,
  repeated at a higher precision to bound the integration error.
* Shear u = (gamma y, 0) on rigid shapes: thetadot(theta) is -gamma/2 plus a combination of
  cos 2 theta and sin 2 theta (checked at a fourth heading); with thetadot = -gamma/2 +
  (gamma/2)(B1 cos 2 theta + B2 sin 2 theta) and B^2 = B1^2 + B2^2 < 1 the shape turns by pi in
  the time 2 pi / (gamma sqrt(1 - B^2)) (the integral of dtheta / |thetadot| over a half turn).
  A straight chain has B = 1: thetadot = -gamma sin^2 theta.

All values at 32 significant digits; parameters and shapes enter as the exact binary values of
the doubles the tests use.

Run:  python3 swimmer_oracle.py   (writes swimmer_reference.json next to this file)
"""
import json
import os
import sys
from fractions import Fraction

import mpmath as mp
import sympy as sp

DIGITS = 32
mp.mp.dps = DIGITS
HERE = os.path.dirname(os.path.abspath(__file__))


def exact(v):
    return sp.Rational(Fraction(v))


def mpf(v):
    return mp.mpf(float(v))


def unit(a):
    return sp.Matrix([sp.cos(a), sp.sin(a)])


class Swimmer:
    """`links`: list of (length, c_t, c_n); frame: link index k (0-based) and offset o."""

    POSE = ("0.37", "-1.21", "2.03")

    def __init__(self, name, links, frame_link, frame_offset=0.0):
        self.name = name
        self.links = links
        self.k = frame_link
        self.offset = frame_offset
        self.n = len(links)
        self.nb = self.n - 1
        self._derive()

    def _derive(self):
        n, nb, k = self.n, self.nb, self.k
        al = sp.symbols(f"alpha1:{nb + 1}", real=True)
        x, y, th = sp.symbols("x y theta", real=True)
        s = sp.symbols("s", real=True)
        U = sp.symbols("U_x U_y", real=True)
        G = sp.symbols("G_xx G_xy G_yx G_yy", real=True)
        Gm = sp.Matrix([[G[0], G[1]], [G[2], G[3]]])
        L = [exact(l) for l, _, _ in self.links]
        ct = [exact(c) for _, c, _ in self.links]
        cn = [exact(c) for _, _, c in self.links]
        # headings: psi_k = theta, outward through the joints
        psi = [None] * n
        psi[k] = th
        for i in range(k + 1, n):
            psi[i] = psi[i - 1] + al[i - 1]
        for i in range(k - 1, -1, -1):
            psi[i] = psi[i + 1] - al[i]
        # centres: the frame's origin is at offset o along link k from its centre
        c = [None] * n
        c[k] = sp.Matrix([x, y]) - exact(self.offset) * unit(th)
        for i in range(k + 1, n):
            c[i] = c[i - 1] + L[i - 1] / 2 * unit(psi[i - 1]) + L[i] / 2 * unit(psi[i])
        for i in range(k - 1, -1, -1):
            c[i] = c[i + 1] - L[i + 1] / 2 * unit(psi[i + 1]) - L[i] / 2 * unit(psi[i])
        t = sp.symbols("t", real=True)
        qs = [x, y, th] + list(al)
        F = [sp.Function(f"F{i}")(t) for i in range(len(qs))]
        vs = sp.symbols(f"v0:{len(qs)}")
        to_t = dict(zip(qs, F))
        freeze_d = {f.diff(t): v for f, v in zip(F, vs)}
        freeze = dict(zip(F, qs))
        force = sp.Matrix([0, 0])
        torque = sp.Integer(0)
        power = sp.Integer(0)
        origin = sp.Matrix([x, y])
        for i in range(n):
            X = c[i] + s * unit(psi[i])
            Xd = X.subs(to_t).diff(t).subs(freeze_d).subs(freeze)
            v = Xd - (sp.Matrix(U) + Gm * X)
            tt = unit(psi[i])
            nn = sp.Matrix([-sp.sin(psi[i]), sp.cos(psi[i])])
            vt = (tt.T * v)[0]
            vn = (nn.T * v)[0]
            f = -(ct[i] * vt * tt + cn[i] * vn * nn)
            r = X - origin
            h = L[i] / 2

            def integral(e):
                e = sp.expand(e)
                poly = sp.Poly(e, s)
                out = 0
                for (deg,), coeff in poly.terms():
                    out += coeff * (h ** (deg + 1) - (-h) ** (deg + 1)) / (deg + 1)
                return sp.expand(out)

            force += sp.Matrix([integral(f[0]), integral(f[1])])
            torque += integral(r[0] * f[1] - r[1] * f[0])
            # still-fluid power (U = Gamma = 0)
            still = {u: 0 for u in list(U) + list(G)}
            power += integral((ct[i] * vt**2 + cn[i] * vn**2).subs(still))
        eqs = [force[0], force[1], torque]
        qd = vs[:3]
        ad = vs[3:]
        W = sp.Matrix([[sp.diff(e, v) for v in qd] for e in eqs])
        Wb = sp.Matrix([[sp.diff(e, v) for v in ad] for e in eqs])
        WU = sp.Matrix([[sp.diff(e, v) for v in U] for e in eqs])
        WG = sp.Matrix([[sp.diff(e, v) for v in G] for e in eqs])
        for e, wr, br, ur, gr in zip(eqs, W.tolist(), Wb.tolist(), WU.tolist(), WG.tolist()):
            rest = e - sum(a * v for a, v in zip(wr, qd)) - sum(a * v for a, v in zip(br, ad))
            rest -= sum(a * v for a, v in zip(ur, U)) + sum(a * v for a, v in zip(gr, G))
            assert sp.simplify(sp.expand(rest)) == 0
        H = sp.hessian(power, vs) / 2
        args = list(al) + [x, y, th]
        self._W = sp.lambdify(args, W, "mpmath")
        self._Wb = sp.lambdify(args, Wb, "mpmath")
        self._WU = sp.lambdify(args, WU, "mpmath")
        self._WG = sp.lambdify(args, WG, "mpmath")
        self._H = sp.lambdify(args, H, "mpmath")
        self._dW = [sp.lambdify(args, W.diff(a), "mpmath") for a in al]
        self._dWb = [sp.lambdify(args, Wb.diff(a), "mpmath") for a in al]

    def _args(self, b, pose):
        return [mp.mpf(v) for v in b] + [mp.mpf(v) for v in pose]

    @staticmethod
    def _body(q, theta):
        """World velocities (xdot, ydot, thetadot) as body velocities."""
        c, sn = mp.cos(theta), mp.sin(theta)
        return mp.matrix([c * q[0] + sn * q[1], -sn * q[0] + c * q[1], q[2]])

    def connection(self, b, pose=POSE):
        a = self._args(b, pose)
        W, Wb = mp.matrix(self._W(*a)), mp.matrix(self._Wb(*a))
        S = -(mp.inverse(W) * Wb)  # qdot = S alphadot
        th = mp.mpf(pose[2])
        A = mp.matrix(3, self.nb)
        for j in range(self.nb):
            xi = self._body([S[0, j], S[1, j], S[2, j]], th)
            for r in range(3):
                A[r, j] = -xi[r]
        return A

    def connection_and_partials(self, b):
        """A and dA/dalpha_k in the world-velocity form, then rotated to the body."""
        a = self._args(b, self.POSE)
        th = mp.mpf(self.POSE[2])
        W, Wb = mp.matrix(self._W(*a)), mp.matrix(self._Wb(*a))
        Wi = mp.inverse(W)
        Aw = Wi * Wb  # qdot = -Aw alphadot
        rot = mp.matrix([[mp.cos(th), mp.sin(th), 0], [-mp.sin(th), mp.cos(th), 0], [0, 0, 1]])
        partials = [rot * (Wi * (mp.matrix(self._dWb[k](*a)) - mp.matrix(self._dW[k](*a)) * Aw)) for k in range(self.nb)]
        return rot * Aw, partials

    def power_metric(self, b, pose=POSE):
        a = self._args(b, pose)
        W, Wb = mp.matrix(self._W(*a)), mp.matrix(self._Wb(*a))
        S = -(mp.inverse(W) * Wb)
        Z = mp.matrix(3 + self.nb, self.nb)
        for j in range(self.nb):
            for r in range(3):
                Z[r, j] = S[r, j]
            Z[3 + j, j] = 1
        return Z.T * mp.matrix(self._H(*a)) * Z

    def flow_twist(self, b, pose, U, G):
        """xi of a rigid shape (alphadot = 0) at `pose` in u = U + G X."""
        a = self._args(b, pose)
        W = mp.matrix(self._W(*a))
        rhs = mp.matrix(self._WU(*a)) * mp.matrix([mpf(v) for v in U]) + mp.matrix(self._WG(*a)) * mp.matrix(
            [mpf(G[0][0]), mpf(G[0][1]), mpf(G[1][0]), mpf(G[1][1])]
        )
        q = -(mp.inverse(W) * rhs)
        return self._body(q, mp.mpf(pose[2]))

    def check(self, b):
        A, partials = self.connection_and_partials(b)
        A0 = self.connection(b, pose=("0", "0", "0"))
        assert mp.mnorm(A - A0, 1) < mp.mpf(10) ** (8 - DIGITS) * (1 + mp.mnorm(A, 1)), "pose dependence"
        M0, M1 = self.power_metric(b), self.power_metric(b, pose=("0", "0", "0"))
        assert mp.mnorm(M0 - M1, 1) < mp.mpf(10) ** (8 - DIGITS) * (1 + mp.mnorm(M0, 1)), "power pose dependence"
        with mp.workdps(70):
            h = mp.mpf(10) ** -14
            for k in range(self.nb):
                def at(d):
                    bb = [mp.mpf(v) for v in b]
                    bb[k] += d
                    return self.connection(bb)
                fd = (8 * (at(h) - at(-h)) - (at(2 * h) - at(-2 * h))) / (12 * h)
                err = mp.mnorm(fd - partials[k], 1)
                assert err < mp.mpf(10) ** (6 - DIGITS) * (1 + mp.mnorm(partials[k], 1)), (self.name, b, k, err)

    def evaluate(self, b):
        b = [mpf(v) for v in b]
        self.check(b)
        A, partials = self.connection_and_partials(b)
        pairs = [(i, j) for i in range(self.nb) for j in range(i + 1, self.nb)]
        dA = [[partials[i][r, j] - partials[j][r, i] for r in range(3)] for i, j in pairs]
        br = [bracket([A[r, i] for r in range(3)], [A[r, j] for r in range(3)]) for i, j in pairs]
        M = self.power_metric(b)
        return {
            "A": [[float(A[r, j]) for j in range(self.nb)] for r in range(3)],
            "dA": [[float(v) for v in d] for d in dA],
            "bracket": [[float(v) for v in g] for g in br],
            "power_metric": [[float(M[r, j]) for j in range(self.nb)] for r in range(self.nb)],
        }

    def describe(self):
        return {
            "links": [{"length": l, "tangential": a, "normal": c} for l, a, c in self.links],
            "frame": {"link": self.k, "offset": self.offset},
            "joints": self.nb,
            "pairs": [[i + 1, j + 1] for i in range(self.nb) for j in range(i + 1, self.nb)],
        }


def hat(v):
    return mp.matrix([[0, -v[2], v[0]], [v[2], 0, v[1]], [0, 0, 0]])


def bracket(X, Y):
    M = hat(X) * hat(Y) - hat(Y) * hat(X)
    return [M[0, 2], M[1, 2], M[1, 0]]


def harmonic(center, amplitude, phases):
    c = [mpf(v) for v in center]
    B = [mpf(v) for v in amplitude]
    p = [mpf(v) for v in phases]

    def at(s):
        return [c[k] + B[k] * mp.cos(s - p[k]) for k in range(len(c))], [-B[k] * mp.sin(s - p[k]) for k in range(len(c))]

    return at


def displacement(sw, gait, dps):
    with mp.workdps(dps):
        def rhs(s, g):
            b, db = gait(s)
            A = sw.connection(b, pose=("0", "0", "0"))
            xi = [-sum(A[r, k] * db[k] for k in range(sw.nb)) for r in range(3)]
            c, sn = mp.cos(g[2]), mp.sin(g[2])
            return [c * xi[0] - sn * xi[1], sn * xi[0] + c * xi[1], xi[2]]

        sol = mp.odefun(rhs, 0, [mp.mpf(0)] * 3)
        return [+v for v in sol(2 * mp.pi)]


def gait_entry(sw, center, amplitude, phases):
    gait = harmonic(center, amplitude, phases)
    g = displacement(sw, gait, 22)
    check = displacement(sw, gait, 17)
    spread = max(abs(a - b) for a, b in zip(g, check))
    assert spread < 1e-15 * max(1, max(abs(v) for v in g)), (sw.name, spread)
    return {
        "center": center,
        "amplitude": amplitude,
        "phases": phases,
        "displacement": [float(v) for v in g],
        "odefun_17_vs_22_digits": float(spread),
    }


def shear_entry(sw, shape, gamma):
    """thetadot(theta) of a rigid shape in u = (gamma y, 0): the constants B1, B2 and the
    half-turn time; the drift checked to be of the stated form at a fourth heading."""
    G = [[0.0, gamma], [0.0, 0.0]]

    def rate(theta):
        return sw.flow_twist(shape, ("0.3", "0", str(theta)), (0.0, 0.0), G)[2]

    g = mpf(gamma)
    r0, r1, r2 = rate(0), rate(mp.pi / 4), rate(mp.pi / 2)
    # r(theta) = -g/2 + (g/2)(B1 cos 2theta + B2 sin 2theta)
    B1 = (r0 - r2) / g
    c0 = (r0 + r2) / 2
    B2 = (r1 - c0) * 2 / g
    assert abs(c0 + g / 2) < mp.mpf(10) ** (6 - DIGITS), ("mean rotation", c0)
    th = mp.mpf("0.731")
    pred = -g / 2 + g / 2 * (B1 * mp.cos(2 * th) + B2 * mp.sin(2 * th))
    assert abs(rate(th) - pred) < mp.mpf(10) ** (6 - DIGITS), "form of the rate"
    B = mp.sqrt(B1**2 + B2**2)
    entry = {"shape": list(shape), "gamma": gamma, "B1": float(B1), "B2": float(B2), "B": float(B)}
    if B < 1:
        entry["half_turn_time"] = float(2 * mp.pi / (g * mp.sqrt(1 - B**2)))
    entry["rates"] = [{"theta": float(t), "theta_dot": float(rate(mp.mpf(t)))} for t in (0.0, 0.4, 1.1, 2.5)]
    return entry


def progress(what):
    print(what, file=sys.stderr, flush=True)


def main():
    cases = []
    shapes = [(0.0, 0.0), (0.5, -0.3), (1.1, 0.9), (-0.8, 1.3), (2.0, -2.5)]

    progress("purcell, middle frame")
    purcell = Swimmer("purcell-middle", [(1.0, 1.0, 2.0)] * 3, frame_link=1)
    entry = dict(name=purcell.name, **purcell.describe())
    entry["points"] = [dict(shape=list(b), **purcell.evaluate(b)) for b in shapes]
    progress("purcell gaits")
    entry["gaits"] = [
        gait_entry(purcell, [0.0, 0.0], [1.0, 1.0], [0.0, 1.5707963267948966]),
        gait_entry(purcell, [0.3, -0.2], [0.05, 0.08], [0.0, -2.0]),
    ]
    progress("purcell in shear")
    entry["shear"] = [shear_entry(purcell, b, 0.1) for b in [(0.8, 0.8), (1.0, -0.5), (0.0, 0.0)]]
    entry["linear_flow"] = []
    for b, pose, U, G in [
        ((0.4, -0.7), ("0.5", "-1.3", "0.9"), (0.2, -0.1), [[0.3, 0.7], [-0.2, -0.3]]),
        ((1.2, 0.3), ("-2.0", "0.75", "-2.2"), (0.0, 0.0), [[0.0, 0.1], [0.0, 0.0]]),
    ]:
        xi = purcell.flow_twist(b, pose, U, G)
        entry["linear_flow"].append(
            {"shape": list(b), "pose": [float(v) for v in pose], "velocity": list(U), "gradient": G, "xi": [float(v) for v in xi]}
        )
    cases.append(entry)

    progress("purcell, link-1 frame")
    p1 = Swimmer("purcell-link1", [(1.0, 1.0, 2.0)] * 3, frame_link=0)
    cases.append(dict(name=p1.name, **p1.describe(), points=[dict(shape=list(b), **p1.evaluate(b)) for b in shapes[1:4]]))

    progress("four-link non-uniform swimmer")
    four = Swimmer(
        "four-link-nonuniform",
        [(1.0, 1.0, 2.0), (0.6, 0.5, 1.5), (1.3, 1.0, 1.8), (0.8, 0.0, 2.0)],
        frame_link=2,
        frame_offset=0.2,
    )
    e4 = dict(name=four.name, **four.describe())
    e4["points"] = [dict(shape=list(b), **four.evaluate(b)) for b in [(0.5, -0.4, 0.8), (0.2, 0.9, -0.9), (-1.0, 0.3, 0.4)]]
    xi = four.flow_twist((0.5, -0.4, 0.8), ("0.5", "-1.3", "0.9"), (0.2, -0.1), [[0.3, 0.7], [-0.2, -0.3]])
    e4["linear_flow"] = [
        {
            "shape": [0.5, -0.4, 0.8],
            "pose": [0.5, -1.3, 0.9],
            "velocity": [0.2, -0.1],
            "gradient": [[0.3, 0.7], [-0.2, -0.3]],
            "xi": [float(v) for v in xi],
        }
    ]
    cases.append(e4)

    out = {
        "generator": "swimmer_oracle.py",
        "digits": DIGITS,
        "conventions": {
            "A": "3 x joints, rows (x, y, theta), xi = -A alphadot, body frame on link `frame.link` (0-based) at `frame.offset`",
            "dA": "dA_ij = dA[:, j]/dalpha_i - dA[:, i]/dalpha_j, pairs as listed (1-based)",
            "bracket": "[A_i, A_j] = XY - YX of the columns' se(2) matrices",
            "power_metric": "P = alphadot^T M alphadot in still fluid",
            "gait": "b_k(s) = center_k + amplitude_k cos(s - phases_k); displacement g(2 pi) from g(0) = e",
            "shear": "u = (gamma y, 0); thetadot = -gamma/2 + (gamma/2)(B1 cos 2 theta + B2 sin 2 theta); half-turn time 2 pi / (gamma sqrt(1 - B^2))",
            "linear_flow": "u(X) = velocity + gradient X (gradient[r][c] = du_r/dX_c); xi = body velocity of the rigid shape at pose",
        },
        "cases": cases,
    }
    path = os.path.join(HERE, "swimmer_reference.json")
    with open(path, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    progress(f"wrote {path}")


if __name__ == "__main__":
    main()
