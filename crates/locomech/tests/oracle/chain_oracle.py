"""Reference values for general kinematic wheeled chains, derived independently with SymPy.

What is derived, and how:

* A chain of n links (lengths R_i) joined end to end, described in the link-1 frame: link
  headings psi_1 = 0, psi_{i+1} = psi_i + alpha_i; link 1's centre at the origin; the centre of
  link i+1 is c_i + (R_i/2) u(psi_i) + (R_{i+1}/2) u(psi_{i+1}), u(psi) = (cos psi, sin psi).
* The body frame is a pose h(alpha) in the link-1 frame: the centre of link 1 ("link1"), the
  point c_k + o u(psi_k) of link k with heading psi_k ("link"), or the mass-weighted mean of the
  link centres with the mass-weighted mean heading ("centre-of-mass").
* The fiber g = (x, y, theta) is the world pose of the body frame. The world pose of the link-1
  frame is g h^-1, so every point of the chain has a world position as an explicit function of
  (x, y, theta, alpha).
* A wheel on link i at distance s from its centre, rolling at angle beta to the link, has its
  contact point at c_i + s u(psi_i) and rolls along the world direction at angle
  theta - theta_h + psi_i + beta. Its constraint is that the world velocity of the contact
  point has no component across that direction. The velocity is obtained by substituting
  functions of time for (x, y, theta, alpha), differentiating the world position, and freezing
  the result; (xdot, ydot) = Rot(theta) (xi_x, xi_y) and thetadot = xi_theta then give three
  rows W xi + W_b alphadot = 0, so xi = -A alphadot with A = W^-1 W_b. Nothing here uses the
  library's reduced Pfaffian rows; W and W_b are evaluated at a world pose away from the
  identity and the result is checked to be independent of that pose.
* dA_ij = dA_{:,j}/dalpha_i - dA_{:,i}/dalpha_j from the exact derivatives of the symbolic W and
  W_b (dA/dalpha_k = W^-1 (dW_b/dalpha_k - dW/dalpha_k A)), checked against fourth-order
  central differences of A at 70 digits.
* The se(2) bracket [A_i, A_j] of two columns is the matrix commutator XY - YX of their 3x3
  matrix forms [[0, -w, vx], [w, 0, vy], [0, 0, 0]].
* Gait displacements: b_k(s) = c_k + B_k cos(s - phi_k), s in [0, 2 pi], and g(2 pi) from
  g(0) = identity of g' = g xi (xdot = cos theta xi_x - sin theta xi_y, ...), integrated with
  mpmath's Taylor-series ODE solver (mp.odefun) and repeated at a higher precision to bound the
  integration error.

All values are evaluated with mpmath at 32 significant digits (derivative checks at 70). Chain
parameters and shapes enter as the exact binary values of the doubles the tests use.

Cases: the four-link snake of examples/robots/four-link-snake.toml (link-1 frame; A, every dA_ij
and bracket at several shapes, a gait, and a curvature slice on the CLI's grid), a five-link
chain with off-centre angled wheels on links 1, 3 and 5 and a frame on link 3 at an offset, a
six-link chain with the centre-of-mass frame and unequal masses, and the paper's three-link snake
(unit links, centred wheels), cross-checked against snake_reference.json.

Run:  python3 chain_oracle.py   (writes chain_reference.json next to this file; a few minutes)
"""
import json
import math
import os
import sys
import tomllib
from fractions import Fraction

import mpmath as mp
import sympy as sp

DIGITS = 32
mp.mp.dps = DIGITS

HERE = os.path.dirname(os.path.abspath(__file__))

# Shapes whose normalised determinant |det W| / prod(row norms) is below this are not used.
WELL_CONDITIONED = 0.02


def exact(v):
    """The exact binary value of a double, as a SymPy rational."""
    return sp.Rational(Fraction(v))


def mpf(v):
    """The exact binary value of a double, as an mpmath number."""
    return mp.mpf(float(v))


def rot(a):
    return sp.Matrix([[sp.cos(a), -sp.sin(a)], [sp.sin(a), sp.cos(a)]])


def u(a):
    return sp.Matrix([sp.cos(a), sp.sin(a)])


class Chain:
    """A chain: `links` is a list of (length, wheel) with wheel None or (position, angle);
    `frame` is {"kind": "link1"}, {"kind": "link", "index": k (0-based), "offset": o} or
    {"kind": "centre-of-mass", "masses": [...]}."""

    def __init__(self, name, links, frame):
        self.name = name
        self.links = links
        self.frame = frame
        self.n = len(links)
        self.nb = self.n - 1
        assert sum(w is not None for _, w in links) == 3, "exactly three wheels"
        self._derive()

    def _derive(self):
        nb = self.nb
        al = sp.symbols(f"alpha1:{nb + 1}", real=True)
        x, y, th = sp.symbols("x y theta", real=True)
        R = [exact(l) for l, _ in self.links]
        # headings and centres in the link-1 frame
        psi = [sp.Integer(0)]
        for a in al:
            psi.append(psi[-1] + a)
        c = [sp.Matrix([0, 0])]
        for i in range(1, self.n):
            c.append(c[-1] + R[i - 1] / 2 * u(psi[i - 1]) + R[i] / 2 * u(psi[i]))
        # the body frame h = (p_h, theta_h) in the link-1 frame
        kind = self.frame["kind"]
        if kind == "link1":
            ph, thh = sp.Matrix([0, 0]), sp.Integer(0)
        elif kind == "link":
            k = self.frame["index"]
            ph = c[k] + exact(self.frame["offset"]) * u(psi[k])
            thh = psi[k]
        elif kind == "centre-of-mass":
            m = [exact(v) for v in self.frame["masses"]]
            w = [mi / sum(m) for mi in m]
            ph = sum((wi * ci for wi, ci in zip(w, c)), sp.Matrix([0, 0]))
            thh = sum(wi * p for wi, p in zip(w, psi))
        else:
            raise ValueError(kind)
        # world pose of the link-1 frame: g h^-1
        th1 = th - thh
        X1 = sp.Matrix([x, y]) - rot(th1) * ph

        def world(q):
            return X1 + rot(th1) * q

        # velocities along a curve: functions of t, differentiated, then frozen
        t = sp.symbols("t", real=True)
        F = [sp.Function(f"F{i}")(t) for i in range(3 + nb)]
        qs = [x, y, th] + list(al)
        vs = sp.symbols(f"v0:{3 + nb}")
        to_t = dict(zip(qs, F))
        freeze_d = {f.diff(t): v for f, v in zip(F, vs)}
        freeze = dict(zip(F, qs))
        rows = []
        for i, (_, wheel) in enumerate(self.links):
            if wheel is None:
                continue
            s, beta = exact(wheel[0]), exact(wheel[1])
            P = world(c[i] + s * u(psi[i]))
            phi = th1 + psi[i] + beta
            vel = P.subs(to_t).diff(t)
            across = -vel[0] * sp.sin(phi.subs(to_t)) + vel[1] * sp.cos(phi.subs(to_t))
            across = across.subs(freeze_d).subs(freeze)
            rows.append(sp.expand(across))
        # body velocity: (xdot, ydot) = Rot(theta) (xi_x, xi_y), thetadot = xi_theta
        xi = sp.symbols("xi_x xi_y xi_theta")
        body = {
            vs[0]: sp.cos(th) * xi[0] - sp.sin(th) * xi[1],
            vs[1]: sp.sin(th) * xi[0] + sp.cos(th) * xi[1],
            vs[2]: xi[2],
        }
        rows = [sp.expand(r.subs(body)) for r in rows]
        W = sp.Matrix([[sp.diff(r, v) for v in xi] for r in rows])
        Wb = sp.Matrix([[sp.diff(r, v) for v in vs[3:]] for r in rows])
        # the rows are linear in the velocities
        for r, wrow, brow in zip(rows, W.tolist(), Wb.tolist()):
            rest = r - sum(a * v for a, v in zip(wrow, xi)) - sum(a * v for a, v in zip(brow, vs[3:]))
            assert sp.expand(rest) == 0
        args = list(al) + [x, y, th]
        self._W = sp.lambdify(args, W, "mpmath")
        self._Wb = sp.lambdify(args, Wb, "mpmath")
        self._dW = [sp.lambdify(args, W.diff(a), "mpmath") for a in al]
        self._dWb = [sp.lambdify(args, Wb.diff(a), "mpmath") for a in al]
        # the same rows at the identity pose (cheaper; used along gaits once pose independence is
        # checked at every tabulated shape)
        ident = {x: 0, y: 0, th: 0}
        self._W0 = sp.lambdify(list(al), W.subs(ident), "mpmath")
        self._Wb0 = sp.lambdify(list(al), Wb.subs(ident), "mpmath")

    # --- numerics ---------------------------------------------------------------------------

    # an arbitrary world pose: the connection must not depend on it
    POSE = ("0.37", "-1.21", "2.03")

    def _args(self, b, pose):
        return [mp.mpf(v) for v in b] + [mp.mpf(v) for v in pose]

    def w_matrices(self, b, pose=POSE):
        a = self._args(b, pose)
        return mp.matrix(self._W(*a)), mp.matrix(self._Wb(*a))

    def measure(self, b):
        W, _ = self.w_matrices(b)
        norms = 1
        for r in range(3):
            norms *= mp.sqrt(sum(W[r, c] ** 2 for c in range(3)))
        det = (
            W[0, 0] * (W[1, 1] * W[2, 2] - W[1, 2] * W[2, 1])
            - W[0, 1] * (W[1, 0] * W[2, 2] - W[1, 2] * W[2, 0])
            + W[0, 2] * (W[1, 0] * W[2, 1] - W[1, 1] * W[2, 0])
        )
        return det / norms

    def connection(self, b, pose=POSE):
        W, Wb = self.w_matrices(b, pose)
        return mp.inverse(W) * Wb

    def connection_at_identity(self, b):
        return mp.inverse(mp.matrix(self._W0(*b))) * mp.matrix(self._Wb0(*b))

    def connection_and_partials(self, b):
        """A and dA/dalpha_k, k = 0 .. nb-1 (exact derivatives of the symbolic rows)."""
        a = self._args(b, self.POSE)
        W, Wb = mp.matrix(self._W(*a)), mp.matrix(self._Wb(*a))
        Wi = mp.inverse(W)
        A = Wi * Wb
        partials = [Wi * (mp.matrix(self._dWb[k](*a)) - mp.matrix(self._dW[k](*a)) * A) for k in range(self.nb)]
        return A, partials

    def check(self, b):
        """Internal consistency at a shape: pose independence and derivatives by differences."""
        A, partials = self.connection_and_partials(b)
        A0 = self.connection(b, pose=("0", "0", "0"))
        A1 = self.connection_at_identity(b)
        for other in (A0, A1):
            assert mp.mnorm(A - other, 1) < mp.mpf(10) ** (8 - DIGITS) * (1 + mp.mnorm(A, 1)), "pose dependence"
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
        """Everything at one shape, as doubles."""
        b = [mpf(v) for v in b]
        self.check(b)
        A, partials = self.connection_and_partials(b)
        pairs = [(i, j) for i in range(self.nb) for j in range(i + 1, self.nb)]
        dA = [[partials[i][r, j] - partials[j][r, i] for r in range(3)] for i, j in pairs]
        br = [bracket([A[r, i] for r in range(3)], [A[r, j] for r in range(3)]) for i, j in pairs]
        return {
            "A": [[float(A[r, k]) for k in range(self.nb)] for r in range(3)],
            "dA": [[float(v) for v in d] for d in dA],
            "bracket": [[float(v) for v in g] for g in br],
            "singularity_measure": float(self.measure(b)),
        }

    def describe(self):
        return {
            "links": [
                {
                    "length": l,
                    "wheel": None if w is None else {"position": w[0], "angle": w[1]},
                }
                for l, w in self.links
            ],
            "frame": self.frame,
            "joints": self.nb,
            "pairs": [[i + 1, j + 1] for i in range(self.nb) for j in range(i + 1, self.nb)],
        }


def hat(v):
    return mp.matrix([[0, -v[2], v[0]], [v[2], 0, v[1]], [0, 0, 0]])


def bracket(X, Y):
    """The se(2) bracket as the commutator of the 3x3 matrix forms."""
    M = hat(X) * hat(Y) - hat(Y) * hat(X)
    assert M[2, 0] == 0 and M[2, 1] == 0 and M[2, 2] == 0 and M[0, 0] == 0 and M[1, 1] == 0
    assert M[0, 1] == -M[1, 0]
    return [M[0, 2], M[1, 2], M[1, 0]]


# --- gaits ------------------------------------------------------------------------------------


def harmonic(center, amplitude, phases):
    """b_k(s) = c_k + B_k cos(s - phi_k) and its derivative, at the working precision."""
    c = [mpf(v) for v in center]
    B = [mpf(v) for v in amplitude]
    p = [mpf(v) for v in phases]

    def at(s):
        return [c[k] + B[k] * mp.cos(s - p[k]) for k in range(len(c))], [-B[k] * mp.sin(s - p[k]) for k in range(len(c))]

    return at


def displacement(chain, gait, dps):
    """g(2 pi) from g(0) = e, g' = g xi, xi = -A(b) b', by mp.odefun at `dps` digits."""
    with mp.workdps(dps):
        def rhs(s, g):
            b, db = gait(s)
            A = chain.connection_at_identity(b)
            xi = [-sum(A[r, k] * db[k] for k in range(chain.nb)) for r in range(3)]
            c, sn = mp.cos(g[2]), mp.sin(g[2])
            return [c * xi[0] - sn * xi[1], sn * xi[0] + c * xi[1], xi[2]]

        sol = mp.odefun(rhs, 0, [mp.mpf(0)] * 3)
        return [+v for v in sol(2 * mp.pi)]


def gait_entry(chain, center, amplitude, phases):
    """A harmonic gait's displacement, after checking that the loop stays off the singular set."""
    gait = harmonic(center, amplitude, phases)
    # stay away from the singular set along the whole loop
    with mp.workdps(20):
        m = min(abs(chain.measure(gait(2 * mp.pi * k / 720)[0])) for k in range(720))
    assert m > 0.1, (chain.name, m)
    g = displacement(chain, gait, 22)
    check = displacement(chain, gait, 17)
    spread = max(abs(a - b) for a, b in zip(g, check))
    assert spread < 1e-15 * max(1, max(abs(v) for v in g)), (chain.name, spread)
    return {
        "center": center,
        "amplitude": amplitude,
        "phases": phases,
        "omega": 1.0,
        "displacement": [float(v) for v in g],
        "min_singularity_measure": float(m),
        "odefun_17_vs_22_digits": float(spread),
    }


# --- the cases --------------------------------------------------------------------------------

CENTRED = (0.0, 0.0)


def four_link():
    """examples/robots/four-link-snake.toml, read here to describe the same chain."""
    path = os.path.join(HERE, "..", "..", "..", "..", "examples", "robots", "four-link-snake.toml")
    with open(path, "rb") as f:
        spec = tomllib.load(f)
    links = []
    for l in spec["links"]:
        w = l.get("wheel")
        links.append((float(l["length"]), None if w is None else (float(w.get("position", 0.0)), float(w.get("angle", 0.0)))))
    assert links == [(1.0, CENTRED), (0.5, None), (1.0, CENTRED), (1.0, CENTRED)], links
    assert spec["frame"] == {"kind": "link", "link": 1}
    return Chain("four-link-snake", links, {"kind": "link1"})


def table(chain, shapes):
    out = []
    for b in shapes:
        e = chain.evaluate(b)
        assert abs(e["singularity_measure"]) > WELL_CONDITIONED, (chain.name, b, e["singularity_measure"])
        out.append(dict(shape=list(b), **e))
    return out


def progress(what):
    print(what, file=sys.stderr, flush=True)


def curvature_slice(chain, slice_, fixed, n, lo, hi):
    """-dA at every point of the CLI's grid on a 2-D slice (joints 1-based), on the grid's own
    doubles: coordinate i is lo + (hi - lo) * i / (n - 1), the last one hi."""
    axis = [hi if i == n - 1 else lo + (hi - lo) * i / (n - 1) for i in range(n)]
    i, j = slice_[0] - 1, slice_[1] - 1
    pairs = [(p, q) for p in range(chain.nb) for q in range(p + 1, chain.nb)]
    points = []
    for i2 in range(n):
        for i1 in range(n):
            full = [fixed.get(k + 1, 0.0) for k in range(chain.nb)]
            full[i], full[j] = axis[i1], axis[i2]
            e = chain.evaluate(full)
            d = e["dA"][pairs.index((i, j))] if i < j else [-v for v in e["dA"][pairs.index((j, i))]]
            points.append(
                {
                    "shape": [axis[i1], axis[i2]],
                    "full_shape": full,
                    "neg_dA": [-v for v in d],
                    "neg_dA_pairs": [[-v for v in p] for p in e["dA"]],
                    "singularity_measure": e["singularity_measure"],
                }
            )
    return {
        "slice": list(slice_),
        "fix": {str(k): v for k, v in fixed.items()},
        "grid": n,
        "range": [lo, hi],
        "points": points,
    }


def main():
    cases = []

    four = four_link()
    cases.append(
        dict(
            name=four.name,
            robot_file="examples/robots/four-link-snake.toml",
            **four.describe(),
            points=table(
                four,
                [
                    (0.5, -0.4, 0.8),
                    (0.2, 0.9, -0.9),
                    (-0.7, 0.3, 0.5),
                    (1.1, -0.2, -0.6),
                    (-0.3, -1.2, 0.4),
                    (0.9, 0.6, 1.3),
                    (-1.4, 0.8, -0.3),
                    (2.2, -1.0, 0.7),
                ],
            ),
            gaits=[gait_entry(four, [0.2, 0.9, -0.9], [0.3, 0.25, 0.3], [0.0, 1.2, -1.0])],
            curvature=curvature_slice(four, (1, 3), {2: 0.9}, 5, -math.pi / 2, math.pi / 2),
        )
    )

    progress("four-link snake done")
    five = Chain(
        "five-link-offset-frame",
        [(1.0, (0.2, 0.3)), (0.8, None), (1.2, (-0.35, -0.25)), (0.6, None), (0.9, (0.1, 0.4))],
        {"kind": "link", "index": 2, "offset": 0.3},
    )
    cases.append(
        dict(
            name=five.name,
            **five.describe(),
            points=table(five, [(0.4, -0.3, 0.7, 0.2), (-0.6, 0.5, -0.2, 0.9), (1.0, 0.2, -0.8, -0.4), (0.1, -1.1, 0.6, 1.2)]),
            gaits=[gait_entry(five, [0.4, -0.3, 0.7, 0.2], [0.2, 0.15, 0.25, 0.2], [0.0, 0.8, -0.6, 1.5])],
        )
    )

    progress("five-link chain done")
    six = Chain(
        "six-link-centre-of-mass",
        [(0.9, None), (1.1, (-0.25, 0.2)), (0.7, None), (1.3, (0.4, -0.35)), (0.8, None), (1.0, (0.15, 0.1))],
        {"kind": "centre-of-mass", "masses": [1.0, 2.5, 0.6, 1.8, 0.9, 1.4]},
    )
    cases.append(
        dict(
            name=six.name,
            **six.describe(),
            points=table(six, [(0.3, -0.5, 0.6, 0.25, -0.4), (-0.8, 0.4, 0.1, -0.6, 0.7), (0.5, 0.9, -0.3, 0.4, 0.2)]),
            gaits=[],
        )
    )

    progress("six-link chain done")
    # The paper's snake, cross-checked against the three-link oracle where they overlap.
    three = Chain("three-link-snake", [(1.0, CENTRED)] * 3, {"kind": "link1"})
    with open(os.path.join(HERE, "snake_reference.json")) as f:
        snake = json.load(f)
    ref = [c for c in snake["connections"] if c["frame"] == "link1" and c["lengths"] == [1, 1, 1]]
    assert len(ref) >= 6
    pts = table(three, [tuple(c["shape"]) for c in ref])
    for p, c in zip(pts, ref):
        for got, want in [(p["A"], c["A"]), (p["dA"], [c["dA"]]), (p["bracket"], [c["bracket"]])]:
            g = [v for row in got for v in row]
            w = [v for row in want for v in row]
            assert max(abs(a - b) for a, b in zip(g, w)) < 1e-14 * max(1, max(map(abs, w))), (p, c)
    sg = snake["gaits"][0]
    gait = gait_entry(three, sg["center"], sg["amplitude"], [0.0, sg["phase"]])
    assert max(abs(a - b) for a, b in zip(gait["displacement"], sg["displacement"])) < 1e-14
    cases.append(dict(name=three.name, **three.describe(), points=pts, gaits=[gait]))
    progress("three-link snake done")

    out = {
        "generator": "chain_oracle.py",
        "digits": DIGITS,
        "conventions": {
            "A": "3 x joints, rows (x, y, theta), xi = -A alphadot",
            "pairs": "1-based joint pairs (i, j), i < j, in the order of dA and bracket",
            "dA": "dA_ij = dA[:, j]/dalpha_i - dA[:, i]/dalpha_j",
            "bracket": "[A_i, A_j] = XY - YX of the columns' se(2) matrices",
            "frame": "link1 | link (index 0-based, offset) | centre-of-mass (masses)",
            "gait": "b_k(s) = center_k + amplitude_k cos(s - phases_k), s in [0, 2 pi]; displacement g(2 pi) from g(0) = e",
            "curvature": "grid points of the CLI's slice: shape = the two slice coordinates, neg_dA = -dA of the slice pair",
        },
        "cases": cases,
    }
    with open(os.path.join(HERE, "chain_reference.json"), "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
