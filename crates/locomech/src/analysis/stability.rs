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

use crate::param::{InvalidParameter, finite, positive};
use crate::system::beanie::BeanieParams;
use nalgebra::Matrix3;
use serde::Serialize;

/// The constants of the reduced dynamics (corrected).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReducedConstants {
    /// `d = m(B + C) + M(m a² + B + C)`.
    pub d: f64,
    /// `D = B(m M a² + C(m + M))`.
    #[serde(rename = "D")]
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
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stability {
    /// `lim J_LT = |φ0| √(k m M / (m + M))`.
    #[serde(rename = "J_LT_inf")]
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

/// Analyses the passive system with platform mass `M` and initial rotor angle `φ0 ≠ 0`.
pub fn stability(p: &BeanieParams, platform_mass: f64, phi0: f64) -> Result<Stability, InvalidParameter> {
    let p = BeanieParams::new(p.m, p.b, p.c, p.k, p.a)?;
    positive("M", platform_mass)?;
    finite("phi0", phi0)?;
    if phi0 == 0.0 {
        return Err(InvalidParameter::new(
            "phi0",
            phi0,
            "must be nonzero: a beanie at rest with an unwound rotor stays at rest",
        ));
    }
    let k = ReducedConstants::new(&p, platform_mass);
    let (m, mm) = (p.m, platform_mass);
    let j_lt_inf = phi0.abs() * (p.k * m * mm / (m + mm)).sqrt();
    let r_c = j_lt_inf / k.d;
    let l = Matrix3::new(
        (k.lambda2 - k.nu0 * k.nu3) * r_c,
        -k.nu0 * k.nu1,
        0.0,
        0.0,
        0.0,
        1.0,
        k.nu3 * r_c,
        k.nu1,
        0.0,
    );
    let c2 = -l.trace();
    let minors = l[(0, 0)] * l[(1, 1)] - l[(0, 1)] * l[(1, 0)] + l[(0, 0)] * l[(2, 2)] - l[(0, 2)] * l[(2, 0)]
        + l[(1, 1)] * l[(2, 2)]
        - l[(1, 2)] * l[(2, 1)];
    let c1 = minors;
    let c0 = -l.determinant();
    let mut eigenvalues: Vec<[f64; 2]> = l.complex_eigenvalues().iter().map(|z| [z.re, z.im]).collect();
    eigenvalues.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let hurwitz_determinant = c2 * c1 - c0;
    Ok(Stability {
        j_lt_inf,
        r_c,
        jacobian: [
            [l[(0, 0)], l[(0, 1)], l[(0, 2)]],
            [l[(1, 0)], l[(1, 1)], l[(1, 2)]],
            [l[(2, 0)], l[(2, 1)], l[(2, 2)]],
        ],
        char_poly: [1.0, c2, c1, c0],
        eigenvalues,
        routh_hurwitz: c2 > 0.0 && c0 > 0.0 && hurwitz_determinant > 0.0,
        hurwitz_determinant,
        constants: k,
    })
}
