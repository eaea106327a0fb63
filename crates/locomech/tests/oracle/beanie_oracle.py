"""Reference values for the Chaplygin beanie riding on a free (passive) translating platform.

Derived independently with SymPy from the Lagrangian and the wheel constraint.

Model.  q = (x, y, θ, φ, xp, yp): (x, y) is the beanie's centre of mass relative to the platform,
θ its heading, φ the rotor angle relative to the body, (xp, yp) the platform's inertial position.

    L = ½ m ((ẋ+ẋp)² + (ẏ+ẏp)²) + ½ C θ̇² + ½ B (θ̇+φ̇)² + ½ M (ẋp² + ẏp²) − ½ k φ²,
    W(q) q̇ = −ẋ sin θ + ẏ cos θ − a θ̇ = 0      (wheel rolls on the platform).

Derivation (all symbolic):

1. Lagrange–d'Alembert.  Mq = ∂²T/∂q̇² (constant), ∂V/∂q = (0, 0, 0, kφ, 0, 0) and the KKT system

       [ Mq  −Wᵀ ] [ q̈ ]   [ −∂V/∂q ]
       [ W    0  ] [ λ  ] = [ −Ẇ q̇   ],       Ẇ q̇ = Σ_ij ∂W_j/∂q_i q̇_i q̇_j,

   is solved for (q̈, λ) in closed form and simplified.
2. Momenta.  J_LT, J_RW, J_X, J_Y are defined by the formulas below as functions of (q, q̇).  Their
   exact rates are the chain-rule derivatives along the dynamics, J̇ = ∂J/∂q · q̇ + ∂J/∂q̇ · q̈, with
   q̈ from step 1, and α̇ = φ̈.  The six linear equations (J_LT, J_RW, J_X, J_Y, α = φ̇, W q̇ = 0) are
   solved for q̇ at a given θ; substituting this map into the rates gives the evolution equations
   in (J_LT, J_RW, J_X, J_Y, α, φ), which are checked to be free of θ and compared with the
   printed ones (differences simplified symbolically).
3. Reduced variables r = J_LT/d, w = (J_RW − Bα)/d, p_x = J_X/d, p_y = J_Y/d, with
   d = m(B+C) + M(ma² + B + C) and D = B(mMa² + C(m+M)).  The rates are expanded as polynomials
   in (r, w, p_x, p_y, φ) and the constants γ, λ, μ, ν are read off as coefficients (ν0 = B/d is
   taken as the definition of the splitting ẇ = λ1 r p_y + λ2 r w − ν0 α̇).  It is then checked
   that no other monomials occur, i.e. that the printed structure holds.
4. Linearisation on p_x = p_y = 0 at fixed r = r_c: the (w, φ, α) subsystem is linear; its
   Jacobian Λ and characteristic polynomial det(pI − Λ) are computed symbolically, and the
   identity c2 c1 − c0 = −ν0 ν1 ν3 r_c is verified.  Eigenvalues are the roots of the polynomial
   (mpmath.polyroots), sorted by real part then imaginary part.
5. Asymptotics for the system released at rest with φ(0) = φ0.  Total linear momentum
   P = m u + M vp (u = absolute beanie velocity) is conserved and zero; with θ̇ → 0, α → 0, φ → 0
   the energy ½kφ0² is purely translational, ½ m|u|² (m+M)/M, so J_LT → |φ0| √(k m M/(m+M)).
   This relation is solved symbolically from energy and momentum, and r_c = J_LT_inf/d; it is
   confirmed numerically by integrating each stability case from rest to t = 200 (DOP853).

Trajectories integrate the full first-order LdA system (q, q̇) with the closed-form q̈ using
mpmath's Taylor-series ODE solver (mpmath.odefun) at 25 significant digits; they are
cross-checked against scipy solve_ivp (DOP853, rtol = 1e-13, atol = 1e-14) and against the
conserved energy and total momentum.  All other values are evaluated with mpmath at 30 digits and
stored as floats.

Run:  python3 beanie_oracle.py   (writes beanie_reference.json next to this file)
"""
import json
import os

import mpmath as mp
import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

mp.mp.dps = 30

m, B, C, k, a, M = sp.symbols("m B C k a M", positive=True)
PARS = (m, B, C, k, a, M)
x, y, th, ph, xp, yp = sp.symbols("x y theta phi x_p y_p", real=True)
q = sp.Matrix([x, y, th, ph, xp, yp])
qd = sp.Matrix(sp.symbols("xd yd thd phd xpd ypd", real=True))
xd, yd, thd, phd, xpd, ypd = qd

JLT, JRW, JX, JY, al = sp.symbols("J_LT J_RW J_X J_Y alpha", real=True)
r, w, px, py, rc = sp.symbols("r w p_x p_y r_c", real=True)

d = m * (B + C) + M * (m * a**2 + B + C)
D = B * (m * M * a**2 + C * (m + M))

T = (sp.Rational(1, 2) * m * ((xd + xpd) ** 2 + (yd + ypd) ** 2) + sp.Rational(1, 2) * C * thd**2
     + sp.Rational(1, 2) * B * (thd + phd) ** 2 + sp.Rational(1, 2) * M * (xpd**2 + ypd**2))
V = sp.Rational(1, 2) * k * ph**2
ENERGY = T + V

# Trigonometric functions of θ are carried as polynomial variables cs = cos θ, sn = sin θ; every
# expression is reduced modulo cs² + sn² − 1 (normal form with sn of degree ≤ 1) and cancelled.
cs, sn = sp.symbols("c_theta s_theta", real=True)
TRIG = sn**2 + cs**2 - 1
TO_TRIG = {cs: sp.cos(th), sn: sp.sin(th)}


def nf(poly):
    return sp.reduced(sp.expand(poly), [TRIG], sn, cs)[1]


def red(e):
    """Canonical rational form of e modulo cs² + sn² = 1."""
    n_, d_ = sp.fraction(sp.cancel(sp.together(e)))
    return sp.factor(sp.cancel(nf(n_) / nf(d_)))


def dq(e, i):
    """∂e/∂q_i, with θ entering through cs, sn."""
    if i == 2:
        return -sn * sp.diff(e, cs) + cs * sp.diff(e, sn)
    return sp.diff(e, q[i])


ux, uy = xd + xpd, yd + ypd
MOM = {
    "J_LT": m * ux * cs + m * uy * sn,
    "J_RW": -m * a * ux * sn + m * a * uy * cs + (B + C) * thd + B * phd,
    "J_X": m * ux * cs + m * uy * sn + M * (xpd * cs + ypd * sn),
    "J_Y": -m * ux * sn + m * uy * cs + M * (-xpd * sn + ypd * cs),
}
KEYS = ("J_LT", "J_RW", "J_X", "J_Y")


def kkt():
    """Closed-form constrained accelerations and multiplier."""
    Mq = sp.hessian(T, qd)
    W = sp.Matrix([[-sn, cs, -a, 0, 0, 0]])
    Wdq = sum(dq(W[0, j], i) * qd[i] * qd[j] for i in range(6) for j in range(6))
    dV = sp.Matrix([sp.diff(V, v) for v in q])
    K = sp.zeros(7, 7)
    K[:6, :6] = Mq
    K[:6, 6] = -W.T
    K[6, :6] = W
    sol = K.LUsolve(sp.Matrix.vstack(-dV, sp.Matrix([-Wdq])))
    sol = sol.applyfunc(red)
    # residual check of the KKT system itself
    res = (K * sol - sp.Matrix.vstack(-dV, sp.Matrix([-Wdq]))).applyfunc(red)
    assert res == sp.zeros(7, 1)
    return W, sol[:6, 0], sol[6, 0]


W, QDD_T, LAM_T = kkt()


def rate(expr):
    """Time derivative of expr(q, q̇) along the LdA dynamics."""
    return sum(dq(expr, i) * qd[i] + sp.diff(expr, qd[i]) * QDD_T[i] for i in range(6))


MOM_DOT_T = {kk: red(rate(v)) for kk, v in MOM.items()}

# Velocity map q̇(θ, J_LT, J_RW, J_X, J_Y, α).
eqs = [MOM["J_LT"] - JLT, MOM["J_RW"] - JRW, MOM["J_X"] - JX, MOM["J_Y"] - JY, phd - al, (W * qd)[0]]
Amat, bvec = sp.linear_eq_to_matrix(eqs, list(qd))
VEL = dict(zip(qd, [red(v) for v in Amat.LUsolve(bvec)]))
assert all(red(e.subs(VEL)) == 0 for e in eqs)
THD_J = sp.factor(VEL[thd])  # heading rate in momenta
assert not THD_J.free_symbols & {cs, sn}


def in_momenta(expr):
    e = red(expr.subs(VEL))
    assert not e.free_symbols & {cs, sn, th}, "evolution must not depend on θ"
    return e


JDOT = {kk: in_momenta(MOM_DOT_T[kk]) for kk in KEYS}
ALDOT = in_momenta(QDD_T[3])

# Expressions in θ for numerical evaluation.
QDD = QDD_T.subs(TO_TRIG)
LAM = LAM_T.subs(TO_TRIG)
MOM_DOT = {kk: v.subs(TO_TRIG) for kk, v in MOM_DOT_T.items()}
MOM = {kk: v.subs(TO_TRIG) for kk, v in MOM.items()}

wp = JRW - B * al
PRINTED = {
    "J_LT": -m * ((B + C) * JY + M * a * wp) * (m * a * JY - (m + M) * wp) / d**2,
    "J_RW": a * JLT * (m * a * JY - (m + M) * wp) / d,
    "J_X": -JY * (m * a * JY + (m + M) * wp) / d,
    "J_Y": -JX * (-m * a * JY + (m + M) * wp) / d,
}
DIFF = {kk: sp.factor(sp.cancel(JDOT[kk] - PRINTED[kk])) for kk in KEYS}

# Reduced variables.
RED = {JLT: d * r, JRW: d * w + B * al, JX: d * px, JY: d * py}
ALDOT_R = sp.expand(sp.cancel(ALDOT.subs(RED)))
RDOT = sp.expand(sp.cancel(JDOT["J_LT"].subs(RED) / d))
WDOT = sp.expand(sp.cancel((JDOT["J_RW"].subs(RED) - B * ALDOT.subs(RED)) / d))
PXDOT = sp.expand(sp.cancel(JDOT["J_X"].subs(RED) / d))
PYDOT = sp.expand(sp.cancel(JDOT["J_Y"].subs(RED) / d))
THD_R = sp.expand(sp.cancel(THD_J.subs(RED)))
assert sp.cancel(sp.diff(ALDOT_R, al)) == 0 and sp.cancel(sp.diff(WDOT, al)) == 0

GENS = (r, w, px, py, ph)


def coeffs(expr, allowed):
    """Coefficients of expr as a polynomial in (r, w, p_x, p_y, φ), keyed by monomial."""
    P = sp.Poly(expr, *GENS)
    out = {}
    for mon, c in P.terms():
        key = sp.Mul(*[g**e for g, e in zip(GENS, mon)])
        assert key in allowed, f"unexpected monomial {key}"
        out[key] = sp.factor(sp.cancel(c))
    return out


c_al = coeffs(ALDOT_R, {ph, r * py, r * w, px * py, px * w})
nu0 = B / d
c_w = coeffs(sp.expand(WDOT + nu0 * ALDOT_R), {r * py, r * w})
c_r = coeffs(RDOT, {py**2, py * w, w**2})
c_px = coeffs(PXDOT, {py**2, py * w})
c_py = coeffs(PYDOT, {px * py, px * w})


def get(cs_, key):
    return cs_.get(key, sp.Integer(0))


CONST = {
    "d": d,
    "D": D,
    "gamma1": get(c_r, py**2),
    "gamma2": get(c_r, py * w),
    "gamma3": get(c_r, w**2),
    "lambda1": get(c_w, r * py),
    "lambda2": get(c_w, r * w),
    "mu1": get(c_px, py**2),
    "mu2": get(c_px, py * w),
    "nu0": nu0,
    "nu1": get(c_al, ph),
    "nu2": get(c_al, r * py),
    "nu3": get(c_al, r * w),
    "nu4": get(c_al, px * py),
    "nu5": get(c_al, px * w),
}
CONST = {kk: sp.factor(sp.cancel(v)) for kk, v in CONST.items()}
# The p_y equation must be the mirror of the p_x one: ṗ_y = −μ1 p_x p_y − μ2 p_x w.
assert sp.cancel(get(c_py, px * py) + CONST["mu1"]) == 0
assert sp.cancel(get(c_py, px * w) + CONST["mu2"]) == 0

PAPER = {
    "gamma1": -m**2 * a * (B + C) / d,
    "gamma2": (m * (m + M) * (B + C) - m**2 * M * a**2) / d,
    "gamma3": m * M * a * (m + M) / d,
    "lambda1": m * a**2,
    "lambda2": -a * (m + M),
    "mu1": -m * a,
    "mu2": m + M,
    "nu0": B / d,
    "nu1": -d * k / D,
    "nu2": -B * m * a**2 * (m + M) / (d * D),
    "nu3": a * B * (m + M) ** 2 / (d * D),
    "nu4": B * m**2 * a**2 / (d * D),
    "nu5": -m * B * a * (m + M) / (d * D),
}
RATIO = {kk: sp.factor(sp.cancel(CONST[kk] / PAPER[kk])) for kk in PAPER}
for kk in ("nu2", "nu3", "nu4", "nu5"):
    assert sp.cancel(RATIO[kk] - d**2) == 0
for kk in PAPER:
    if kk not in ("nu2", "nu3", "nu4", "nu5"):
        assert sp.cancel(RATIO[kk] - 1) == 0, kk

# Assembled reduced system with the corrected constants reproduces the derived rates.
g1, g2, g3, l1, l2, m1, m2, n0, n1, n2, n3, n4, n5 = [CONST[kk] for kk in (
    "gamma1", "gamma2", "gamma3", "lambda1", "lambda2", "mu1", "mu2",
    "nu0", "nu1", "nu2", "nu3", "nu4", "nu5")]
AL_FORM = n1 * ph + n2 * r * py + n3 * r * w + n4 * px * py + n5 * px * w
assert sp.cancel(RDOT - (g1 * py**2 + g2 * py * w + g3 * w**2)) == 0
assert sp.cancel(WDOT - (l1 * r * py + l2 * r * w - n0 * AL_FORM)) == 0
assert sp.cancel(PXDOT - (m1 * py**2 + m2 * py * w)) == 0
assert sp.cancel(PYDOT - (-m1 * px * py - m2 * px * w)) == 0
assert sp.cancel(ALDOT_R - AL_FORM) == 0
assert sp.cancel(THD_R - ((m + M) * w - m * a * py)) == 0

# Linearisation on p_x = p_y = 0, r = r_c.
ON = {px: 0, py: 0, r: rc}
F = sp.Matrix([WDOT.subs(ON), al, ALDOT_R.subs(ON)])
LAMBDA = F.jacobian([w, ph, al]).applyfunc(sp.simplify)
assert sp.cancel(F - LAMBDA * sp.Matrix([w, ph, al])) == sp.zeros(3, 1)  # exactly linear
assert sp.cancel(LAMBDA[0, 0] - (l2 - n0 * n3) * rc) == 0
pp = sp.symbols("p")
CHAR = sp.Poly(sp.expand((pp * sp.eye(3) - LAMBDA).det()), pp)
cc = [sp.cancel(c) for c in CHAR.all_coeffs()]
assert cc[0] == 1
c2, c1, c0 = cc[1], cc[2], cc[3]
assert sp.cancel(c2 * c1 - c0 + n0 * n1 * n3 * rc) == 0
assert sp.cancel(c0 - n1 * l2 * rc) == 0

# Asymptotic forward momentum from energy and zero total momentum.
u_s, vp_s, E0, phi0 = sp.symbols("u v_p E_0 phi_0", real=True)
asol = sp.solve([m * u_s + M * vp_s, sp.Rational(1, 2) * m * u_s**2 + sp.Rational(1, 2) * M * vp_s**2
                 - sp.Rational(1, 2) * k * phi0**2], [u_s, vp_s], dict=True)
JINF = [sp.simplify(m * s[u_s]) for s in asol]
JINF_FORMULA = sp.Abs(phi0) * sp.sqrt(k * m * M / (m + M))
assert any(sp.simplify(sp.Abs(j) - JINF_FORMULA) == 0 for j in JINF)


# ---------------------------------------------------------------- numerics
def num(expr, par, extra=None):
    sub = {s: mp.mpf(str(v)) for s, v in zip(PARS, par)}
    if extra:
        sub.update(extra)
    f = sp.lambdify(list(sub.keys()), expr, "mpmath")
    return f(*sub.values())


def pdict(par):
    return dict(zip(("m", "B", "C", "k", "a", "M"), par))


STATE = list(q) + list(qd)
F_QDD = sp.lambdify(list(PARS) + STATE, list(QDD), "mpmath")
F_QDD_NP = sp.lambdify(list(PARS) + STATE, list(QDD), "numpy")
F_MOM = sp.lambdify(list(PARS) + STATE, [MOM[kk] for kk in KEYS], "mpmath")
F_E = sp.lambdify(list(PARS) + STATE, ENERGY, "mpmath")
PTOT = sp.Matrix([sp.diff(T, xpd), sp.diff(T, ypd)])
F_P = sp.lambdify(list(PARS) + STATE, list(PTOT), "mpmath")

PARAMS = [(1, 1, 1, 1, 1, 1), (2, 0.5, 0.7, 1.5, 0.8, 3), (1, 1, 0.5, 1, 1, 1)]
STATES = [
    # (x, y, θ, φ, xp, yp), (ẋ, θ̇, φ̇, ẋp, ẏp); ẏ from the constraint
    ((0.3, -0.2, 0.4, 0.9, 0.1, -0.5), (0.7, -0.3, 1.1, 0.2, -0.4)),
    ((-1.0, 0.5, -1.1, -2.0, 2.0, 1.0), (-0.25, 0.8, -0.6, -0.3, 0.9)),
]


def accel_case(par, qv, vv):
    P = [mp.mpf(str(v)) for v in par]
    Q = [mp.mpf(str(v)) for v in qv]
    xdv, thdv, phdv, xpdv, ypdv = [mp.mpf(str(v)) for v in vv]
    av = P[4]
    ydv = (xdv * mp.sin(Q[2]) + av * thdv) / mp.cos(Q[2])
    Qd = [xdv, ydv, thdv, phdv, xpdv, ypdv]
    Wv = -Qd[0] * mp.sin(Q[2]) + Qd[1] * mp.cos(Q[2]) - av * Qd[2]
    assert abs(Wv) < mp.mpf(10) ** -25
    S = dict(zip(STATE, Q + Qd))
    sub = {s: v for s, v in zip(PARS, P)}
    sub.update(S)
    qdd = F_QDD(*P, *Q, *Qd)
    lam = sp.lambdify(list(sub.keys()), LAM, "mpmath")(*sub.values())
    mom = F_MOM(*P, *Q, *Qd)
    momv = dict(zip(KEYS, mom))
    # exact rates from the chain rule along the dynamics
    mdot = {kk: sp.lambdify(list(sub.keys()), MOM_DOT[kk], "mpmath")(*sub.values()) for kk in KEYS}
    # same rates from the evolution equations in momentum variables
    jsub = {s: v for s, v in zip(PARS, P)}
    jsub.update({JLT: momv["J_LT"], JRW: momv["J_RW"], JX: momv["J_X"], JY: momv["J_Y"], al: Qd[3], ph: Q[3]})
    for kk in KEYS:
        ev = sp.lambdify(list(jsub.keys()), JDOT[kk], "mpmath")(*jsub.values())
        assert abs(ev - mdot[kk]) < mp.mpf(10) ** -20
    evA = sp.lambdify(list(jsub.keys()), ALDOT, "mpmath")(*jsub.values())
    assert abs(evA - qdd[3]) < mp.mpf(10) ** -20
    # heading rate from the momenta
    evT = sp.lambdify(list(jsub.keys()), THD_J, "mpmath")(*jsub.values())
    assert abs(evT - thdv) < mp.mpf(10) ** -20
    printed = {kk: sp.lambdify(list(jsub.keys()), PRINTED[kk], "mpmath")(*jsub.values()) for kk in KEYS}
    return {
        "params": pdict(par),
        "q": [float(v) for v in Q],
        "qdot": [float(v) for v in Qd],
        "qddot": [float(v) for v in qdd],
        "lambda": float(lam),
        "momenta": {kk: float(momv[kk]) for kk in KEYS},
        "momenta_dot": {kk: float(mdot[kk]) for kk in KEYS},
        "printed_momenta_dot": {kk: float(printed[kk]) for kk in KEYS},
        "energy": float(F_E(*P, *Q, *Qd)),
    }


def const_case(par):
    return {"params": pdict(par), **{kk: float(num(v, par)) for kk, v in CONST.items()}}


def stability_case(par, phi0v):
    p0 = mp.mpf(str(phi0v)) if not isinstance(phi0v, mp.mpf) else phi0v
    jinf = num(JINF_FORMULA, par, {phi0: p0})
    rcv = jinf / num(d, par)
    Lv = num(LAMBDA, par, {rc: rcv})
    cv = [num(c, par, {rc: rcv}) for c in (c2, c1, c0)]
    roots = mp.polyroots([1] + cv, maxsteps=200, extraprec=60)
    roots = sorted(roots, key=lambda z: (round(float(mp.re(z)), 12), float(mp.im(z))))
    for z in roots:  # eigenvalues of Λ itself
        assert abs(mp.det(mp.matrix(Lv.tolist()) - z * mp.eye(3))) < mp.mpf(10) ** -20
    # numerical confirmation of the asymptote: release from rest, integrate to t = 200
    Pn = [float(v) for v in par]
    y0 = [0.0, 0.0, -float(mp.pi) / 4, float(p0), 0.0, 0.0] + [0.0] * 6
    rk = solve_ivp(lambda t, s: np.concatenate([s[6:], F_QDD_NP(*Pn, *s)]), (0.0, 200.0), y0,
                   method="DOP853", rtol=1e-13, atol=1e-14)
    assert rk.success and abs(float(F_MOM(*Pn, *rk.y[:, -1])[0]) - float(jinf)) < 1e-9
    rh = bool(cv[0] > 0 and cv[1] > 0 and cv[2] > 0 and cv[0] * cv[1] - cv[2] > 0)
    assert rh == all(mp.re(z) < 0 for z in roots)
    return {
        "params": pdict(par),
        "phi0": float(p0),
        "J_LT_inf": float(jinf),
        "r_c": float(rcv),
        "jacobian": [[float(Lv[i, j]) for j in range(3)] for i in range(3)],
        "char_poly": [1.0] + [float(c) for c in cv],
        "eigenvalues": [[float(mp.re(z)), float(mp.im(z))] for z in roots],
        "routh_hurwitz": rh,
    }


def trajectory(par, q0, tf):
    P = [mp.mpf(str(v)) for v in par]
    y0 = [mp.mpf(v) if isinstance(v, mp.mpf) else mp.mpf(str(v)) for v in q0] + [mp.mpf(0)] * 6

    def f(t, s):
        return list(s[6:]) + list(F_QDD(*P, *s))

    mp.mp.dps = 25
    sol = mp.odefun(f, 0, y0)
    sT = [mp.mpf(v) for v in sol(mp.mpf(tf))]
    mp.mp.dps = 30
    # cross-check with DOP853
    Pn = [float(v) for v in par]
    rk = solve_ivp(lambda t, s: np.concatenate([s[6:], F_QDD_NP(*Pn, *s)]), (0.0, tf),
                   [float(v) for v in y0], method="DOP853", rtol=1e-13, atol=1e-14)
    assert rk.success and np.max(np.abs(rk.y[:, -1] - np.array([float(v) for v in sT]))) < 1e-9
    # conserved quantities
    e0 = F_E(*P, *y0)
    assert abs(F_E(*P, *sT) - e0) < mp.mpf(10) ** -18
    assert all(abs(v) < mp.mpf(10) ** -18 for v in F_P(*P, *sT))
    assert abs(-sT[6] * mp.sin(sT[2]) + sT[7] * mp.cos(sT[2]) - P[4] * sT[8]) < mp.mpf(10) ** -18
    return {
        "params": pdict(par),
        "q0": [float(v) for v in y0[:6]],
        "qdot0": [0.0] * 6,
        "t": float(tf),
        "q": [float(v) for v in sT[:6]],
        "qdot": [float(v) for v in sT[6:]],
    }


def pretty(e):
    return sp.sstr(e).replace("**", "^")


def main():
    accel = [accel_case(par, qv, vv) for par in PARAMS for qv, vv in STATES]
    consts = [const_case(par) for par in PARAMS]
    stab = [stability_case(par, mp.pi) for par in PARAMS] + [stability_case(PARAMS[0], 1.0)]
    q0 = [0, 0, -mp.pi / 4, mp.pi, 0, 0]
    traj = [trajectory(PARAMS[0], q0, tf) for tf in (10.0, 30.0)]

    findings = {
        "J_LT_dot": (
            "J_LT_dot = m*thetadot*((B+C)*J_Y + M*a*w')/d = -m*((B+C)*J_Y + M*a*w')*(m*a*J_Y - (m+M)*w')/d^2, "
            "w' = J_RW - B*alpha, thetadot = ((m+M)*w' - m*a*J_Y)/d; identical to the printed equation "
            "(the factor m is present there; difference simplifies to " + pretty(DIFF["J_LT"]) + ")"
        ),
        "J_X_dot": (
            "J_X_dot = thetadot*J_Y = J_Y*((m+M)*w' - m*a*J_Y)/d = -J_Y*(m*a*J_Y - (m+M)*w')/d; "
            "printed -J_Y*(m*a*J_Y + (m+M)*w')/d has the wrong sign on the w' term (printed minus correct = "
            + pretty(sp.factor(-DIFF["J_X"])) + "). J_RW_dot = -a*thetadot*J_LT and J_Y_dot = -thetadot*J_X "
            "are printed correctly. alpha_dot = -d*k*phi/D + (a*B*thetadot/D)*((m+M)*J_LT - m*J_X)"
        ),
        "nu": (
            "nu1 = -d*k/D (as printed); nu2 = -B*m*a^2*(m+M)*d/D, nu3 = a*B*(m+M)^2*d/D, "
            "nu4 = B*m^2*a^2*d/D, nu5 = -m*B*a*(m+M)*d/D (printed values are too small by d^2). Units: d ~ mass^2*length^2, r ~ 1/(mass*length*time), "
            "w ~ 1/(mass*time), so nu3*r*w ~ 1/time^2 requires nu3 ~ mass^2*length, which holds for "
            "a*B*(m+M)^2*d/D but not for a*B*(m+M)^2/(d*D). "
            "gamma1..3, lambda1..2, mu1..2, nu0 = B/d are as printed; alpha_dot = "
            "-d*k*phi/D + (a*B*d/D)*((m+M)*w - m*a*p_y)*((m+M)*r - m*p_x)"
        ),
        "jacobian": (
            "state (w, phi, alpha): Lambda = [[(lambda2 - nu0*nu3)*r_c, -nu0*nu1, 0], [0, 0, 1], "
            "[nu3*r_c, nu1, 0]] with corrected nu3; c2 = (nu0*nu3 - lambda2)*r_c, c1 = -nu1, "
            "c0 = nu1*lambda2*r_c, c2*c1 - c0 = -nu0*nu1*nu3*r_c > 0 (Routh-Hurwitz holds for all r_c > 0)"
        ),
        "other": (
            "thetadot = (m+M)*w - m*a*p_y; structure of neaterdyn (r, w, p_x, p_y, alpha equations) is "
            "correct, only nu2..nu5 change; passive release from rest: J_LT_inf = |phi0|*sqrt(k*m*M/(m+M)) "
            "from energy k*phi0^2/2 and zero total momentum; lambda = m*M*(C*thetadot*s + a*k*phi)*B/D, "
            "s = xdot*cos(theta) + ydot*sin(theta)"
        ),
    }

    out = {
        "generator": "beanie_oracle.py",
        "accelerations": accel,
        "constants": consts,
        "stability": stab,
        "trajectory": traj,
        "findings": findings,
    }
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "beanie_reference.json"), "w") as fh:
        json.dump(out, fh, indent=1)
        fh.write("\n")


if __name__ == "__main__":
    main()
