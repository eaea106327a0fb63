"""Reference values for the Chaplygin beanie on a servo (prescribed) platform: the frequency band
in which a small lateral shake of the platform drives the beanie forward, and the slow growth of
its forward momentum once it moves fast.

Derived independently with SymPy from the Lagrangian, the wheel constraint and the servo law.

Model.  q = (x, y, θ, φ, xp, yp): (x, y) is the beanie's centre of mass relative to the platform,
θ its heading, φ the rotor angle relative to the body, (xp, yp) the platform's inertial position.

    L = ½ m ((ẋ+ẋp)² + (ẏ+ẏp)²) + ½ C θ̇² + ½ B (θ̇+φ̇)² − ½ k φ²,
    W q̇ = −ẋ sin θ + ẏ cos θ − a θ̇ = 0                 (wheel rolls on the platform),
    (xp, yp) = A sin ωt · (−sin θ, cos θ)               (servo: a position law in the body frame),
    J_LT = m ((ẋ+ẋp) cos θ + (ẏ+ẏp) sin θ)              (forward momentum, absolute velocity).

Derivation (all symbolic):

1. Lagrange–d'Alembert on the beanie's coordinates only.  With x, y, θ, φ, xp, yp functions of t,
   E_i = d/dt ∂L/∂q̇_i − ∂L/∂q_i − λ W_i for i = x, y, θ, φ (W = (−sin θ, cos θ, −a, 0); the
   servo force acts on xp, yp only, so their equations are not used).  The servo law is then
   substituted for xp(t), yp(t) (its second derivative contains θ̈ and θ̇²), the second time
   derivative of the constraint is appended, and the five equations, linear in (ẍ, ÿ, θ̈, φ̈, λ),
   are solved.  sin θ, cos θ are carried as polynomial variables reduced modulo sin² + cos² = 1.
2. Reduction.  The relative velocity is written in the body frame, ẋ = u cos θ − aθ̇ sin θ,
   ẏ = u sin θ + aθ̇ cos θ (this solves the constraint), so J_LT = m (u − A sin ωt θ̇).  Its exact
   rate along the dynamics is J̇ = ∂J/∂t + Σ ∂J/∂q q̇ + ∂J/∂q̇ q̈.  Eliminating u for J_LT gives a
   closed system in (J_LT, θ̇, φ, φ̇), checked to be free of θ, x, y:

       (C + m a²) θ̈ = k φ − a θ̇ J_LT + a m A ω² sin ωt,     B (θ̈ + φ̈) = −k φ,
       J̇_LT = m θ̇ (a θ̇ + A ω cos ωt).

   The position-law terms (those ∝ A sin ωt, e.g. the −A sin ωt θ̇ along the heading in the platform
   velocity and the −A sin ωt θ̈ in its acceleration) only appear in J_LT − m u; they cancel
   exactly from J̇_LT and from the θ̈ equation written in J_LT.  (In the relative speed u they show
   up as the oscillating −m A sin ωt θ̇, whose rate averages to zero on a periodic response.)
3. Small amplitude about J_LT = 0 (rest relative to the platform, φ = 0, θ = 0 without loss of
   generality).  With θ̇ = A Ω1, φ = A φ1, J_LT = A² J2 the O(A) equations are read off as the
   coefficient of A; J2 does not enter.  The forced periodic response Ω1 = c1 cos ωt + c2 sin ωt,
   φ1 = c3 cos ωt + c4 sin ωt is found by harmonic balance (four linear equations; the free
   modes — a constant heading rate and the undamped oscillation at ω_r — are left out); its
   determinant vanishes only at the resonance ω_r.  The O(A²) part of J̇_LT is averaged over a
   period (⟨cos^i sin^j⟩ rules), giving g(ω) A².
4. Large forward momentum.  With J_LT frozen (J > 0) the same harmonic balance gives the exact
   frozen-J period average G(J) A² of J̇_LT on the periodic response.  G is rational in J; p is the
   degree gap (denominator − numerator in J) and c = lim J^p G.  The next term of the expansion
   in 1/J is computed too (relative correction O(1/J²)).  Assumptions: J > 0, so the wheel trails
   the centre of mass and the fast system is damped (Routh–Hurwitz on its characteristic
   polynomial is checked symbolically), hence the periodic response is the attracting one; and
   a J ≫ |K(ω)| with K = ω D(ω)/N(ω) below, so ω must stay away from ω_nat, where c has a pole
   while G stays bounded (G → 0 there): the limits J → ∞ and ω → ω_nat do not commute.

Results (N = k − B ω², D = k (B + C + m a²) − B (C + m a²) ω²):

    g(ω)  = m² a ω² (k − Bω²)(BCω² − k(B + C)) / (2 D²)
    ω_r²  = k (B + C + m a²) / (B (C + m a²)) = k/B + k/(C + m a²)
    G(J)  = m² a ω⁴ (BCω² − k(B+C)) N / (2 (a² J² N² + ω² D²))      (exact, frozen J; G(0) = g)
    p = 2,  c(ω) = m² ω⁴ (BCω² − k(B + C)) / (2 a (k − Bω²)),   i.e. ⟨J̇_LT⟩ ≈ c A² / J_LT²
          (in u = J_LT/m: ⟨J̇_LT⟩ ≈ (c/m²) A²/u²),  G = c/J² (1 − ω² D²/(a² N² J²) + O(J⁻⁴)).

g vanishes at ω_nat = √(k/B) and ω_mod = √(k(B+C)/(BC)) and is positive exactly on
ω_nat < ω < ω_mod; ω_nat < ω_r < ω_mod always, and g → +∞ (double pole) at ω_r.  c has the same
sign pattern (positive on the same band, with a simple pole at ω_nat instead of at ω_r).

Numerical checks: (i) the unreduced LdA equations (step 1, θ-dependent, started at heading 0.4)
are integrated over one period with classical RK4 (4000 steps, double precision) from the
first-order periodic state, for a few (parameter set, ω).  The reduced equations are invariant
under (A, θ̇, φ) → −(A, θ̇, φ), so ΔJ_LT/(A² T) = g + O(A²); Richardson extrapolation from
A = 10⁻³ and 2·10⁻³ agrees with g to better than 1e-8 relative.  (ii) The exact frozen-J average
is recomputed numerically from complex amplitudes of ż = Λ z + f sin ωt (z = (θ̇, φ, φ̇), Λ the
Jacobian of the reduced equations) at u = J/m = 10³ and 10⁴; it matches G to 25 digits, and its
relative deviation from c/J², recorded in "checks", falls like 1/u² (ratio 100 between the two
speeds, checked to 1e-3).

All values are evaluated with mpmath at 30 significant digits and stored as floats.

Run:  python3 band_oracle.py   (writes band_reference.json next to this file)
"""
import json
import math
import os

import mpmath as mp
import sympy as sp

mp.mp.dps = 30

m, B, C, k, a = sp.symbols("m B C k a", positive=True)
A, w = sp.symbols("A omega", positive=True)
PARS = (m, B, C, k, a)
t = sp.symbols("t", real=True)

# ---------------------------------------------------------------- step 1: LdA with the servo law
FX, FY, FTH, FPH, FXP, FYP = [sp.Function(n)(t) for n in ("x", "y", "theta", "phi", "x_p", "y_p")]
x, y, th, ph = sp.symbols("x y theta phi", real=True)
xd, yd, thd, phd = sp.symbols("xd yd thd phd", real=True)
xdd, ydd, thdd, phdd = sp.symbols("xdd ydd thdd phdd", real=True)
lam = sp.symbols("lambda", real=True)
cs, sn = sp.symbols("c_theta s_theta", real=True)  # cos θ, sin θ
cw, sw = sp.symbols("c_w s_w", real=True)  # cos ωt, sin ωt
u, J = sp.symbols("u J", real=True)  # relative forward speed along the heading, J_LT

half = sp.Rational(1, 2)
LAG = (half * m * ((FX.diff(t) + FXP.diff(t)) ** 2 + (FY.diff(t) + FYP.diff(t)) ** 2)
       + half * C * FTH.diff(t) ** 2 + half * B * (FTH.diff(t) + FPH.diff(t)) ** 2 - half * k * FPH ** 2)
WROW = [-sp.sin(FTH), sp.cos(FTH), -a, 0]
SERVO = {FXP: -A * sp.sin(w * t) * sp.sin(FTH), FYP: A * sp.sin(w * t) * sp.cos(FTH)}
JLT_F = m * ((FX.diff(t) + FXP.diff(t)) * sp.cos(FTH) + (FY.diff(t) + FYP.diff(t)) * sp.sin(FTH))
TRIG = sn ** 2 + cs ** 2 - 1


def freeze(e):
    """Replace the functions of t and their derivatives by symbols; trig by polynomial variables."""
    fs = (FX, FY, FTH, FPH)
    e = e.subs({f.diff(t, 2): s for f, s in zip(fs, (xdd, ydd, thdd, phdd))})
    e = e.subs({f.diff(t): s for f, s in zip(fs, (xd, yd, thd, phd))})
    e = e.subs({f: s for f, s in zip(fs, (x, y, th, ph))})
    return e.subs({sp.sin(th): sn, sp.cos(th): cs, sp.sin(w * t): sw, sp.cos(w * t): cw})


def nf(poly):
    return sp.reduced(sp.expand(poly), [TRIG], sn, cs)[1]


def red(e):
    """Canonical rational form modulo cos² θ + sin² θ = 1."""
    n_, d_ = sp.fraction(sp.cancel(sp.together(e)))
    return sp.factor(sp.cancel(nf(n_) / nf(d_)))


def lda():
    el = [sp.diff(LAG, f.diff(t)).diff(t) - sp.diff(LAG, f) - lam * wi
          for f, wi in zip((FX, FY, FTH, FPH), WROW)]
    con = -FX.diff(t) * sp.sin(FTH) + FY.diff(t) * sp.cos(FTH) - a * FTH.diff(t)
    eqs = [sp.expand(freeze(e.subs(SERVO).doit())) for e in el] + [sp.expand(freeze(con.diff(t)))]
    unk = [xdd, ydd, thdd, phdd, lam]
    K, rhs = sp.linear_eq_to_matrix(eqs, unk)
    sol = K.LUsolve(rhs).applyfunc(red)
    res = (K * sol - rhs).applyfunc(red)
    assert res == sp.zeros(5, 1), "KKT residual"
    return dict(zip(unk, sol))


ACC = lda()  # accelerations and multiplier in (x, y, θ, φ, ẋ, ẏ, θ̇, φ̇, t)
JLT = sp.expand(freeze(JLT_F.subs(SERVO).doit()))
JLT_DOT = freeze(JLT_F.subs(SERVO).doit().diff(t)).subs(ACC)

# ---------------------------------------------------------------- step 2: reduction
BODY = {xd: u * cs - a * thd * sn, yd: u * sn + a * thd * cs}
assert red((-xd * sn + yd * cs - a * thd).subs(BODY)) == 0
J_OF_U = red(JLT.subs(BODY))
assert sp.expand(J_OF_U - m * (u - A * sw * thd)) == 0
U_OF_J = sp.solve(sp.Eq(J_OF_U, J), u)[0]


def reduced(e):
    """Expression in (J, θ̇, φ, φ̇, t); must not depend on θ, x, y."""
    r_ = red(red(e.subs(BODY)).subs(u, U_OF_J))
    assert not r_.free_symbols & {cs, sn, x, y, th}, "reduced dynamics must not depend on the pose"
    return sp.factor(r_)


THDD_R = reduced(ACC[thdd])
PHDD_R = reduced(ACC[phdd])
JDOT_R = reduced(JLT_DOT)
LAM_R = reduced(ACC[lam])
assert sp.cancel(THDD_R - (k * ph - a * thd * J + a * m * A * w ** 2 * sw) / (C + m * a ** 2)) == 0
assert sp.cancel(B * (THDD_R + PHDD_R) + k * ph) == 0
assert sp.expand(JDOT_R - m * thd * (a * thd + A * w * cw)) == 0
# the rate of J is the centripetal term of the lateral absolute velocity v = aθ̇ + A ω cos ωt:
# no position-law term (∝ A sin ωt) survives in it.
assert not JDOT_R.has(sw)

# ---------------------------------------------------------------- harmonic balance machinery
cc = sp.symbols("c1:5", real=True)


def avg(e):
    """Period average of a polynomial in (cos ωt, sin ωt)."""
    P = sp.Poly(sp.expand(e), cw, sw)
    out = sp.Integer(0)
    for (i, j), coef in P.terms():
        if i % 2 or j % 2:
            continue
        out += coef * sp.factorial2(i - 1) * sp.factorial2(j - 1) / sp.factorial2(i + j)
    return out


def harmonic(thdd_expr, phdd_expr):
    """Periodic response Ω = c1 cos + c2 sin, φ = c3 cos + c4 sin of the linear forced system
    Ω̇ = thdd_expr(Ω, φ), φ̈ = phdd_expr(Ω, φ), forcing ∝ sin ωt.  Returns (Ω, φ, matrix, solution)."""
    Omv = cc[0] * cw + cc[1] * sw
    phv = cc[2] * cw + cc[3] * sw
    dt = lambda e: sp.diff(e, cw) * (-w * sw) + sp.diff(e, sw) * (w * cw)
    sub = {thd: Omv, ph: phv}
    r1 = sp.expand(dt(Omv) - thdd_expr.subs(sub))
    r2 = sp.expand(dt(dt(phv)) - phdd_expr.subs(sub))
    eqs = []
    for r_ in (r1, r2):
        P = sp.Poly(r_, cw, sw)
        assert all(sum(mon) <= 1 for mon in P.monoms()) and P.coeff_monomial(1) == 0
        eqs += [P.coeff_monomial(cw), P.coeff_monomial(sw)]
    M_, rhs = sp.linear_eq_to_matrix(eqs, list(cc))
    det = sp.factor(M_.det(method="berkowitz"))
    sol = []
    for i in range(4):  # Cramer's rule
        Mi = M_.copy()
        Mi[:, i] = rhs
        sol.append(sp.cancel(Mi.det(method="berkowitz") / det))
    assert (M_ * sp.Matrix(sol) - rhs).applyfunc(sp.cancel) == sp.zeros(4, 1)
    return Omv, phv, M_, dict(zip(cc, sol))


# ---------------------------------------------------------------- step 3: small amplitude
eps, O1, P1, J2 = sp.symbols("epsilon Omega_1 phi_1 J_2", real=True)
SCALE = {thd: A * O1, ph: A * P1, J: A ** 2 * J2}
FIRST = {}
for key, e in (("thdd", THDD_R), ("phdd", PHDD_R)):
    s_ = sp.expand(e.subs(SCALE))
    assert s_.coeff(A, 0) == 0
    FIRST[key] = s_.coeff(A, 1).subs({O1: thd, P1: ph})  # O(A) equations, amplitude divided out
    assert not FIRST[key].has(J2)
assert sp.expand(JDOT_R.subs(SCALE)).coeff(A, 1) == 0  # J̇ starts at O(A²)

Om0, ph0, M0, S0 = harmonic(FIRST["thdd"].subs(A, 1), FIRST["phdd"].subs(A, 1))
DET0 = sp.factor(M0.det())
w2 = sp.symbols("w2", positive=True)
RES_POLY = [f for f, _ in sp.factor_list(sp.fraction(DET0)[0])[1] if f.has(w)]
RES_ROOTS = []
for f in RES_POLY:
    RES_ROOTS += [r_ for r_ in sp.solve(f.subs(w, sp.sqrt(w2)), w2) if r_ != 0]
assert len(RES_ROOTS) == 1
OMEGA_R2 = sp.factor(RES_ROOTS[0])
OMEGA_R = sp.sqrt(OMEGA_R2)
assert sp.cancel(OMEGA_R2 - (k / B + k / (C + m * a ** 2))) == 0

J2_AVG = avg(sp.expand(JDOT_R.subs(SCALE)).coeff(A, 2).subs({O1: Om0, P1: ph0}).subs(S0))
G_SMALL = sp.factor(J2_AVG)  # ⟨J̇⟩ = g A²
D_W = k * (B + C + m * a ** 2) - B * (C + m * a ** 2) * w ** 2
N_W = k - B * w ** 2
G_PRINT = m ** 2 * a * w ** 2 * N_W * (B * C * w ** 2 - k * (B + C)) / (2 * D_W ** 2)
assert sp.cancel(G_SMALL - G_PRINT) == 0
OMEGA_NAT = sp.sqrt(k / B)
OMEGA_MOD = sp.sqrt(k * (B + C) / (B * C))
# ω_nat < ω_r < ω_mod for all positive parameters
assert sp.simplify(OMEGA_R2 - k / B - k / (C + m * a ** 2)) == 0
assert sp.factor(k / B + k / C - OMEGA_R2).is_positive

# ---------------------------------------------------------------- step 4: frozen large J
# fast system at fixed J: damped?  state (Ω, φ, φ̇); characteristic polynomial and Routh–Hurwitz
zz = sp.symbols("z")
LIN = sp.Matrix([THDD_R.subs(A, 0), phd, PHDD_R.subs(A, 0)])
JAC = sp.Matrix([[sp.diff(LIN[0], v) for v in (thd, ph, phd)],
                 [0, 0, 1],
                 [sp.diff(LIN[2], v) for v in (thd, ph, phd)]])
assert sp.cancel(LIN - JAC * sp.Matrix([thd, ph, phd])) == sp.zeros(3, 1)  # exactly linear
CHAR = sp.Poly(sp.expand((zz * sp.eye(3) - JAC).det()), zz)
q3, q2, q1, q0 = [sp.factor(v) for v in CHAR.all_coeffs()]
assert q3 == 1
RH = sp.factor(q2 * q1 - q0)
Jp = sp.symbols("J_p", positive=True)
assert all(sp.factor(v.subs(J, Jp)).is_positive for v in (q2, q1, q0, RH))  # damped for J > 0

OmJ, phJ, MJ, SJ = harmonic(THDD_R.subs(A, 1), PHDD_R.subs(A, 1))
G_EXACT = sp.factor(avg(JDOT_R.subs(A, 1).subs({thd: OmJ, ph: phJ}).subs(SJ)))
assert sp.cancel(G_EXACT.subs(J, 0) - G_SMALL) == 0
KW = w * D_W / N_W
G_EXACT_PRINT = m ** 2 * a * w ** 4 * (B * C * w ** 2 - k * (B + C)) * N_W / (
    2 * (a ** 2 * J ** 2 * N_W ** 2 + w ** 2 * D_W ** 2))
assert sp.cancel(G_EXACT - G_EXACT_PRINT) == 0
assert sp.cancel(G_EXACT - m ** 2 * a * w ** 3 * (a ** 2 * m * w - KW) / (2 * (a ** 2 * J ** 2 + KW ** 2))) == 0
num_, den_ = sp.fraction(sp.cancel(G_EXACT))
P_EXP = sp.degree(den_, J) - sp.degree(num_, J)
C_LARGE = sp.factor(sp.limit(G_EXACT * J ** P_EXP, J, sp.oo))
SER = sp.series(G_EXACT.subs(J, 1 / eps), eps, 0, P_EXP + 3).removeO()
assert sp.expand(SER.coeff(eps, P_EXP + 1)) == 0
C_NEXT = sp.factor(SER.coeff(eps, P_EXP + 2))
C_PRINT = m ** 2 * w ** 4 * (B * C * w ** 2 - k * (B + C)) / (2 * a * (k - B * w ** 2))
assert P_EXP == 2 and sp.cancel(C_LARGE - C_PRINT) == 0
assert sp.cancel(C_NEXT / C_LARGE + w ** 2 * D_W ** 2 / (a ** 2 * N_W ** 2)) == 0

# ---------------------------------------------------------------- numerics
PARAM_SETS = [
    {"m": 1, "B": 1, "C": 1, "k": 1, "a": 1},
    {"m": 1, "B": 1, "C": 0.5, "k": 1, "a": 1},
    {"m": 2, "B": 0.7, "C": 1.3, "k": 3, "a": 0.6},
    {"m": 0.5, "B": 2, "C": 0.4, "k": 1.5, "a": 1.7},
]
OMEGAS = [0.3, 0.7, 0.95, 1.05, 1.2, 1.3, 1.45, 1.6, 2.0, 3.0]
SKIP = mp.mpf("1e-3")


def psub(par):
    return {s: mp.mpf(str(par[str(s)])) for s in PARS}


def ev(expr, par, omega=None, Jv=None):
    """Evaluate expr at a parameter set (and ω, J) with mpmath."""
    sub = psub(par)
    if omega is not None:
        sub[w] = mp.mpf(omega)
    if Jv is not None:
        sub[J] = Jv
    f = sp.lambdify(list(sub.keys()), expr, "mpmath")
    return f(*sub.values())


def band_of(par):
    """Where g > 0: the positive zeros of g's numerator, with the sign of g checked around them."""
    num_g = sp.fraction(sp.factor(G_SMALL.subs({s: sp.Rational(str(par[str(s)])) for s in PARS})))[0]
    zs = sorted(set(mp.mpf(str(r_.evalf(40))) for r_ in sp.Poly(num_g, w).real_roots() if r_ > 0))
    assert len(zs) == 2
    lo, hi = ev(OMEGA_NAT, par), ev(OMEGA_MOD, par)
    assert abs(zs[0] - lo) < 1e-25 and abs(zs[1] - hi) < 1e-25
    wr = ev(OMEGA_R, par)
    assert lo < wr < hi
    gf = lambda v: ev(G_SMALL, par, omega=v)
    assert gf(lo / 2) < 0 and gf((lo + wr) / 2) > 0 and gf((wr + hi) / 2) > 0 and gf(2 * hi) < 0
    return lo, hi


# -- (i) direct integration of the unreduced LdA equations at small amplitude (double precision)
def direct_check(par, wv, th0=0.4, Amp=1e-3, n=4000):
    """ΔJ_LT over one period of the full θ-dependent LdA system, divided by A² T.  (The reduced
    equations are invariant under (A, θ̇, φ) → −(A, θ̇, φ), so ΔJ is even in A and the error of the
    first-order initial state enters at relative O(A²).)"""
    P = {s: float(par[str(s)]) for s in PARS}
    T = 2 * math.pi / wv
    trig = {sw: sp.sin(w * t), cw: sp.cos(w * t)}
    ARGS = [t, x, y, cs, sn, ph, xd, yd, thd, phd]
    sub = dict(P)
    sub.update({A: Amp, w: wv})
    f_acc = sp.lambdify(ARGS, [ACC[v].subs(trig).subs(sub) for v in (xdd, ydd, thdd, phdd)], "math")
    f_j = sp.lambdify(ARGS, JLT.subs(trig).subs(sub), "math")
    c_ = {kk: float(v.subs(P).subs(w, wv)) for kk, v in S0.items()}
    Om_0, ph_0, phd_0 = Amp * c_[cc[0]], Amp * c_[cc[2]], Amp * wv * c_[cc[3]]
    # J_LT(0) = m (u − A sin 0 · θ̇) = 0: u = 0; lateral relative velocity a θ̇ from the constraint
    s0 = [0.0, 0.0, th0, ph_0, -P[a] * Om_0 * math.sin(th0), P[a] * Om_0 * math.cos(th0), Om_0, phd_0]

    def rhs(tv, s):
        X_, Y_, T_, P_, Xd, Yd, Td, Pd = s
        return [Xd, Yd, Td, Pd] + f_acc(tv, X_, Y_, math.cos(T_), math.sin(T_), P_, Xd, Yd, Td, Pd)

    def jl(tv, s):
        return f_j(tv, s[0], s[1], math.cos(s[2]), math.sin(s[2]), s[3], s[4], s[5], s[6], s[7])

    h = T / n
    s = list(s0)
    for i in range(n):
        tv = i * h
        k1 = rhs(tv, s)
        k2 = rhs(tv + h / 2, [p + h / 2 * q for p, q in zip(s, k1)])
        k3 = rhs(tv + h / 2, [p + h / 2 * q for p, q in zip(s, k2)])
        k4 = rhs(tv + h, [p + h * q for p, q in zip(s, k3)])
        s = [p + h / 6 * (q1 + 2 * q2 + 2 * q3 + q4) for p, q1, q2, q3, q4 in zip(s, k1, k2, k3, k4)]
    assert abs(-s[4] * math.sin(s[2]) + s[5] * math.cos(s[2]) - P[a] * s[6]) < 1e-12  # constraint kept
    return (jl(T, s) - jl(0.0, s0)) / (Amp ** 2 * T)


# -- (ii) frozen-J average by complex amplitudes on the fast system ż = Λ z + f sin ωt
FORCE = sp.Matrix([THDD_R.subs({thd: 0, ph: 0, sw: 1, A: 1}), 0, PHDD_R.subs({thd: 0, ph: 0, sw: 1, A: 1})])


def frozen_avg_numeric(par, wv, Jv):
    wn = mp.mpf(wv)
    Lam = mp.matrix([[ev(JAC[i, j], par, Jv=Jv) for j in range(3)] for i in range(3)])
    f = mp.matrix([ev(FORCE[i], par, omega=wn) for i in range(3)])
    # z = Im(Z e^{iωt}) with (iω I − Λ) Z = f
    Z = mp.lu_solve(1j * wn * mp.eye(3) - Lam, f)
    Z0 = Z[0]  # Ω = Re(Z0) sin ωt + Im(Z0) cos ωt
    mv, av = ev(m, par), ev(a, par)
    return mv * (av * abs(Z0) ** 2 / 2 + wn * mp.im(Z0) / 2)


def pdict(par):
    return {kk: float(par[kk]) for kk in ("m", "B", "C", "k", "a")}


FROZEN_J = [0.5, 3.0, 20.0]


def case(par, with_direct):
    wr = ev(OMEGA_R, par)
    wn = ev(OMEGA_NAT, par)
    lo, hi = band_of(par)
    growth, clist, checks = [], [], []
    for wv in OMEGAS:
        W_ = mp.mpf(str(wv))
        if abs(W_ - wr) > SKIP:
            growth.append({"omega": wv, "g": float(ev(G_SMALL, par, omega=W_))})
        if abs(W_ - wn) > SKIP:
            cv = ev(C_LARGE, par, omega=W_)
            clist.append({"omega": wv, "c": float(cv)})
            row = {"omega": wv}
            for uu in (10 ** 3, 10 ** 4):
                Jv = ev(m, par) * uu
                ex = ev(G_EXACT, par, omega=W_, Jv=Jv)
                hb = frozen_avg_numeric(par, W_, Jv)
                assert abs(hb - ex) <= mp.mpf("1e-25") * abs(ex)
                row[f"rel_dev_u{uu}"] = float((ex * Jv ** 2 - cv) / cv)
            # relative deviation ∝ 1/u²
            assert abs(row["rel_dev_u1000"]) < 1e-2 and abs(row["rel_dev_u10000"] * 100 / row["rel_dev_u1000"] - 1) < 1e-3
            checks.append(row)
    # the exact frozen-J average at moderate momenta J (in the parameters' units)
    frozen = []
    for wv in OMEGAS:
        W_ = mp.mpf(str(wv))
        for jv in FROZEN_J:
            Jv = mp.mpf(str(jv))
            frozen.append({"omega": wv, "J": jv, "G": float(ev(G_EXACT, par, omega=W_, Jv=Jv))})
    direct = []
    if with_direct:
        for wv in with_direct:
            # ΔJ/(A²T) = g + O(A²): Richardson extrapolation from A and 2A
            gd = (4 * direct_check(par, wv, Amp=1e-3) - direct_check(par, wv, Amp=2e-3)) / 3
            gs = ev(G_SMALL, par, omega=mp.mpf(str(wv)))
            assert abs(gd - gs) < 1e-8 * abs(gs), (wv, gd, gs)
            direct.append({"omega": wv, "g_integrated": float(gd), "g": float(gs)})
    return {
        "params": pdict(par),
        "omega_nat": float(wn),
        "omega_mod": float(ev(OMEGA_MOD, par)),
        "omega_res": float(wr),
        "band": [float(lo), float(hi)],
        "growth": growth,
        "large_J": {"p": int(P_EXP), "c": clist},
        "frozen": frozen,
        "checks": {"frozen_J_average_vs_c_over_J2": checks, "direct_integration": direct},
    }


def main():
    cases = []
    for i, par in enumerate(PARAM_SETS):
        cases.append(case(par, [0.7, 1.2, 1.3] if i == 0 else ([1.45] if i == 3 else [])))
    formulas = {
        "theta_ddot": str(THDD_R),
        "phi_ddot": str(PHDD_R),
        "J_LT_dot": str(JDOT_R),
        "lambda": str(LAM_R),
        "J_LT_in_u": str(J_OF_U),
        "g": str(G_SMALL),
        "omega_res_squared": str(OMEGA_R2),
        "omega_res": str(OMEGA_R),
        "omega_nat": str(OMEGA_NAT),
        "omega_mod": str(OMEGA_MOD),
        "band": "omega_nat < omega < omega_mod (g > 0); omega_nat < omega_res < omega_mod, g -> +oo at omega_res",
        "G_exact_frozen_J": str(G_EXACT),
        "p": str(P_EXP),
        "c": str(C_LARGE),
        "c_next_J^-4": str(C_NEXT),
        "fast_char_poly": str(sp.Poly(CHAR.as_expr(), zz).as_expr()),
        "fast_routh_hurwitz_c2c1_minus_c0": str(RH),
    }
    out = {
        "generator": "band_oracle.py",
        "conventions": (
            "platform (x_p, y_p) = A sin(omega t) (-sin theta, cos theta); J_LT = m * absolute CM "
            "velocity along the heading; <dJ_LT/dt> = g A^2 about J_LT = 0 and ~ c A^2 / J_LT^p for "
            "J_LT -> +oo (J_LT > 0: wheel trailing, fast system damped)"
        ),
        "formulas": formulas,
        "cases": cases,
    }
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "band_reference.json"), "w") as fh:
        json.dump(out, fh, indent=1)
        fh.write("\n")


if __name__ == "__main__":
    main()
