//! The passive stability result (the paper's Proposition 1), with corrected constants.
//!
//! A passive beanie on a free platform, started at rest with rotor angle `φ0`, converts all the
//! spring energy `½ k φ0²` into forward translation: total linear momentum stays zero, so
//! `J_LT → |φ0| √(k m M / (m + M))`. On the invariant set `p_x = p_y = 0` and for a fixed
//! `r = r_c = J_LT/d`, the reduced dynamics of `(w, φ, α)` linearise to
//!
//! ```text
//! Λ = [[(λ2 − ν0 ν3) r_c, −ν0 ν1, 0], [0, 0, 1], [ν3 r_c, ν1, 0]]
//! ```
//!
//! (the paper prints entry (1,1) as `λ2 ν0 ν3 r_c`; its constants `ν2 … ν5` lack a factor
//! `d²`). The characteristic polynomial is `p³ + c2 p² + c1 p + c0` with
//! `c2 = (ν0ν3 − λ2) r_c`, `c1 = −ν1`, `c0 = λ2 ν1 r_c`; Descartes' rule of signs does not show
//! that its roots have negative real parts, Routh–Hurwitz does: `c2, c1, c0 > 0` and
//! `c2 c1 − c0 = −ν0 ν1 ν3 r_c > 0`.

// Indexing cannot panic here: fixed 3×3 matrices and six-component reduced states.
#![allow(clippy::indexing_slicing)]

use crate::param::{InvalidParameter, finite, positive};
use crate::system::beanie::BeanieParams;
use nalgebra::Matrix3;

/// The constants of the reduced dynamics (corrected).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ReducedConstants {
    /// `d = m(B + C) + M(m a² + B + C)`.
    pub d: f64,
    /// `D = B(m M a² + C(m + M))`.
    #[cfg_attr(feature = "serde", serde(rename = "D"))]
    pub big_d: f64,
    /// `λ2 = −a(m + M)`.
    pub lambda2: f64,
    /// `ν0 = B/d`.
    pub nu0: f64,
    /// `ν1 = −d k / D`.
    pub nu1: f64,
    /// `ν3 = a B (m + M)² d / D`.
    pub nu3: f64,
    /// `γ1 = −m² a (B + C) / d`.
    pub gamma1: f64,
    /// `γ2 = (m (m + M)(B + C) − m² M a²) / d`.
    pub gamma2: f64,
    /// `γ3 = m M a (m + M) / d`.
    pub gamma3: f64,
    /// `λ1 = m a²`.
    pub lambda1: f64,
    /// `μ1 = −m a`.
    pub mu1: f64,
    /// `μ2 = m + M`.
    pub mu2: f64,
    /// `ν2 = −B m a² (m + M) d / D`.
    pub nu2: f64,
    /// `ν4 = B m² a² d / D`.
    pub nu4: f64,
    /// `ν5 = −m B a (m + M) d / D`.
    pub nu5: f64,
}

impl ReducedConstants {
    /// The constants for a beanie on a platform of mass `M`.
    pub fn new(p: &BeanieParams, platform_mass: f64) -> Self {
        let (m, b, c, k, a, mm) = (p.m, p.b, p.c, p.k, p.a, platform_mass);
        let d = m * (b + c) + mm * (m * a * a + b + c);
        let big_d = b * (m * mm * a * a + c * (m + mm));
        Self {
            d,
            big_d,
            lambda2: -a * (m + mm),
            nu0: b / d,
            nu1: -d * k / big_d,
            nu3: a * b * (m + mm).powi(2) * d / big_d,
            gamma1: -m * m * a * (b + c) / d,
            gamma2: (m * (m + mm) * (b + c) - m * m * mm * a * a) / d,
            gamma3: m * mm * a * (m + mm) / d,
            lambda1: m * a * a,
            mu1: -m * a,
            mu2: m + mm,
            nu2: -b * m * a * a * (m + mm) * d / big_d,
            nu4: b * m * m * a * a * d / big_d,
            nu5: -m * b * a * (m + mm) * d / big_d,
        }
    }

    /// `ν2 … ν5` as the paper prints them (too small by a factor `d²`).
    pub fn printed_nu(&self) -> [f64; 4] {
        let d2 = self.d * self.d;
        [self.nu2 / d2, self.nu3 / d2, self.nu4 / d2, self.nu5 / d2]
    }

    /// The reduced dynamics (the paper's Eq. neaterdyn with corrected constants) of
    /// `[r, w, p_x, p_y, φ, α]`, `r = J_LT/d`, `w = (J_RW − Bα)/d`, `p = J/d`.
    pub fn reduced_rhs(&self, y: &[f64; 6]) -> [f64; 6] {
        let [r, w, px, py, phi, alpha] = *y;
        let acc = self.nu1 * phi + self.nu2 * r * py + self.nu3 * r * w + self.nu4 * px * py + self.nu5 * px * w;
        [
            self.gamma1 * py * py + self.gamma2 * py * w + self.gamma3 * w * w,
            self.lambda1 * r * py + self.lambda2 * r * w - self.nu0 * acc,
            self.mu1 * py * py + self.mu2 * py * w,
            -self.mu1 * px * py - self.mu2 * px * w,
            alpha,
            acc,
        ]
    }
}

/// The stability analysis of the passive system started at rest with rotor angle `φ0`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Stability {
    /// `lim J_LT = |φ0| √(k m M / (m + M))`.
    #[cfg_attr(feature = "serde", serde(rename = "J_LT_inf"))]
    pub j_lt_inf: f64,
    /// `r_c = J_LT_inf / d`.
    pub r_c: f64,
    /// The Jacobian `Λ` at `(w, φ, α) = 0`, rows.
    pub jacobian: [[f64; 3]; 3],
    /// `[1, c2, c1, c0]`.
    pub char_poly: [f64; 4],
    /// Eigenvalues `[re, im]`, sorted by real then imaginary part.
    pub eigenvalues: Vec<[f64; 2]>,
    /// Routh–Hurwitz: `c2 > 0`, `c0 > 0` and `c2 c1 > c0` (all roots in the left half-plane).
    pub routh_hurwitz: bool,
    /// `c2 c1 − c0` (equal to `−ν0 ν1 ν3 r_c`).
    pub hurwitz_determinant: f64,
    /// The constants used.
    pub constants: ReducedConstants,
}

/// Why the stability analysis cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StabilityError {
    /// A parameter is out of range.
    #[error(transparent)]
    Parameter(#[from] InvalidParameter),
    /// A quantity of the analysis overflows or underflows double precision.
    #[error(
        "the parameters are too extreme for double precision: {quantity} is {value:e} (the mass, length and time ratios of the system span too many orders of magnitude)"
    )]
    OutOfRange {
        /// Which quantity.
        quantity: &'static str,
        /// Its value.
        value: f64,
    },
    /// Round-off decides the Routh–Hurwitz test, which the theorem settles (the parameters
    /// are too extreme for the computed coefficients to carry the sign).
    #[error(
        "the Routh–Hurwitz test is decided by round-off at these parameters (c2 c1 − c0 = {computed:e}, while −ν0 ν1 ν3 r_c = {closed_form:e}); the parameters are too extreme for double precision"
    )]
    Precision {
        /// `c2 c1 − c0` as computed.
        computed: f64,
        /// Its closed form.
        closed_form: f64,
    },
    /// Round-off puts a computed eigenvalue at or right of zero, which the theorem rules out.
    #[error(
        "the eigenvalues are not resolved in double precision at these parameters (a computed real part is {real_part:e}, which the theorem rules out); the spectrum spans too many orders of magnitude"
    )]
    EigenvaluePrecision {
        /// The offending real part.
        real_part: f64,
    },
    /// The eigenvalue iteration did not converge.
    #[error("the eigenvalues of the linearisation did not converge")]
    Eigenvalues,
}

fn in_range(quantity: &'static str, value: f64) -> Result<f64, StabilityError> {
    if value.is_finite() && (value == 0.0 || value.abs() >= f64::MIN_POSITIVE) {
        Ok(value)
    } else {
        Err(StabilityError::OutOfRange { quantity, value })
    }
}

/// `hat · factor` back in the caller's units; an overflow, or an underflow of a non-zero
/// value, is an error.
fn convert(quantity: &'static str, hat: f64, factor: f64) -> Result<f64, StabilityError> {
    let v = hat * factor;
    if hat != 0.0 && (v == 0.0 || !v.is_normal()) {
        return Err(StabilityError::OutOfRange { quantity, value: v });
    }
    in_range(quantity, v)
}

/// Analyses the passive system with platform mass `M` and initial rotor angle `φ0 ≠ 0`.
///
/// The linearisation is computed in the system's own units (mass `m`, length `a`, time
/// `√(m a²/k)`), where every entry is of moderate size, and converted back; any quantity that
/// does not fit double precision is an error, never an infinity or a NaN.
///
/// # Errors
/// [`StabilityError`] for invalid parameters or parameters too extreme for double precision.
pub fn stability(p: &BeanieParams, platform_mass: f64, phi0: f64) -> Result<Stability, StabilityError> {
    let p = BeanieParams::new(p.m, p.b, p.c, p.k, p.a)?;
    positive("M", platform_mass)?;
    finite("phi0", phi0)?;
    if phi0 == 0.0 {
        return Err(InvalidParameter::new(
            "phi0",
            phi0,
            "must be nonzero: a beanie at rest with an unwound rotor stays at rest",
        )
        .into());
    }
    // the system's units: mass m, length a, time τ = √(m a² / k)
    let (mu, la) = (p.m, p.a);
    let tau = in_range("the time unit √(m a²/k)", (p.m / p.k).sqrt() * p.a)?;
    let ratio = |name: &'static str, v: f64| in_range(name, v);
    let hat = BeanieParams {
        m: 1.0,
        b: ratio("B/(m a²)", p.b / p.m / (la * la))?,
        c: ratio("C/(m a²)", p.c / p.m / (la * la))?,
        k: 1.0,
        a: 1.0,
    };
    let mm_hat = ratio("M/m", platform_mass / p.m)?;
    let kh = ReducedConstants::new(&hat, mm_hat);
    for (name, v) in [
        ("d", kh.d),
        ("D", kh.big_d),
        ("ν0", kh.nu0),
        ("ν1", kh.nu1),
        ("ν3", kh.nu3),
        ("λ2", kh.lambda2),
    ] {
        in_range(name, v)?;
    }
    let j_hat = phi0.abs() * (mm_hat / (1.0 + mm_hat)).sqrt();
    let r_hat = in_range("r_c", j_hat / kh.d)?;
    let l = Matrix3::new(
        (kh.lambda2 - kh.nu0 * kh.nu3) * r_hat,
        -kh.nu0 * kh.nu1,
        0.0,
        0.0,
        0.0,
        1.0,
        kh.nu3 * r_hat,
        kh.nu1,
        0.0,
    );
    let c2 = -l.trace();
    let c1 = l[(0, 0)] * l[(1, 1)] - l[(0, 1)] * l[(1, 0)] + l[(0, 0)] * l[(2, 2)] - l[(0, 2)] * l[(2, 0)]
        + l[(1, 1)] * l[(2, 2)]
        - l[(1, 2)] * l[(2, 1)];
    let c0 = -l.determinant();
    let hurwitz = c2 * c1 - c0;
    let closed = -kh.nu0 * kh.nu1 * kh.nu3 * r_hat;
    for (name, v) in [("c2", c2), ("c1", c1), ("c0", c0), ("c2 c1 − c0", hurwitz)] {
        in_range(name, v)?;
    }
    // The theorem: c2, c1, c0 > 0 and c2 c1 − c0 = −ν0ν1ν3 r_c > 0. Where the computed
    // coefficients disagree with the closed form's sign, round-off has decided the test.
    if hurwitz.signum() != closed.signum() || (hurwitz - closed).abs() > 1e-6 * closed.abs() {
        return Err(StabilityError::Precision {
            computed: hurwitz / tau.powi(3),
            closed_form: closed / tau.powi(3),
        });
    }
    let schur = nalgebra::Schur::try_new(l, f64::EPSILON, 10_000).ok_or(StabilityError::Eigenvalues)?;
    let hats: Vec<_> = schur.complex_eigenvalues().iter().copied().collect();
    // The theorem puts every eigenvalue in the open left half-plane; a computed real part at
    // or right of zero means round-off has swamped it (the spectrum spans too many orders).
    if let Some(z) = hats.iter().find(|z| z.re.is_nan() || z.re >= 0.0 || !z.im.is_finite()) {
        return Err(StabilityError::EigenvaluePrecision { real_part: z.re / tau });
    }
    let mut eigenvalues = hats
        .iter()
        .map(|z| {
            Ok([
                convert("an eigenvalue", z.re, 1.0 / tau)?,
                convert("an eigenvalue", z.im, 1.0 / tau)?,
            ])
        })
        .collect::<Result<Vec<[f64; 2]>, StabilityError>>()?;
    eigenvalues.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    // back to the caller's units: state (w, φ, α) in units (1/(m τ), 1, 1/τ), time in τ
    let unit = [1.0 / (mu * tau), 1.0, 1.0 / tau];
    let mut jacobian = [[0.0; 3]; 3];
    for (i, row) in jacobian.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = convert("a Jacobian entry", l[(i, j)], (unit[i] / unit[j]) / tau)?;
        }
    }
    let constants = ReducedConstants::new(&p, platform_mass);
    let all = [
        constants.d,
        constants.big_d,
        constants.lambda2,
        constants.nu0,
        constants.nu1,
        constants.nu3,
        constants.gamma1,
        constants.gamma2,
        constants.gamma3,
        constants.lambda1,
        constants.mu1,
        constants.mu2,
        constants.nu2,
        constants.nu4,
        constants.nu5,
    ];
    if let Some(v) = all.iter().find(|v| !v.is_finite()) {
        return Err(StabilityError::OutOfRange {
            quantity: "a reduced constant (ν, γ, λ, μ, d or D)",
            value: *v,
        });
    }
    let routh_hurwitz = c2 > 0.0 && c0 > 0.0 && hurwitz > 0.0;
    Ok(Stability {
        j_lt_inf: convert("J_LT_inf", j_hat, mu * la / tau)?,
        r_c: convert("r_c", r_hat, 1.0 / (mu * la * tau))?,
        jacobian,
        char_poly: [
            1.0,
            convert("c2", c2, 1.0 / tau)?,
            convert("c1", c1, 1.0 / (tau * tau))?,
            convert("c0", c0, 1.0 / tau.powi(3))?,
        ],
        eigenvalues,
        routh_hurwitz,
        hurwitz_determinant: convert("c2 c1 − c0", hurwitz, 1.0 / tau.powi(3))?,
        constants,
    })
}
