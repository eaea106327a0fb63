//! Harmonic balance of the heading along an elliptical gait.
//!
//! Along `α1 = c1 + B1 cos ωt`, `α2 = c2 + B2 cos(ωt − φ)` the heading `θ(t) = ∫ξθ dt`
//! (`θ(0) = 0`) is projected exactly (quadratures integrated with the heading) onto
//! `{1, cos ωt, sin ωt}`: `θ ≈ Θ cos(ωt − ψ) + C`. Since `a1 (α1 − c1) + a2 (α2 − c2)` is the
//! same first harmonic, `θ ≈ a1 (α1 − c1) + a2 (α2 − c2) + C` with the paper's Eq. coeff (its
//! `±` is `+`, the only sign consistent with its `atan2` for ψ):
//! `(a1, a2) = (Θ sin(φ − ψ) / (B1 sin φ), Θ sin ψ / (B2 sin φ))`.

// Indexing cannot panic here: the fixed five-component quadrature state.
#![allow(clippy::indexing_slicing)]

use crate::connection::{ConnectionError, LocalConnection};
use crate::gait::{EllipseGait, GaitError, GaitVelocity};
use crate::ode::{NoObserver, OdeOptions, OdeSystem, integrate};

/// The harmonic-balance fit of the heading along a gait.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct HarmonicBalance {
    /// Amplitude `Θ` of the first harmonic.
    #[cfg_attr(feature = "serde", serde(rename = "Theta"))]
    pub theta_amplitude: f64,
    /// Phase `ψ`.
    pub psi: f64,
    /// Mean heading `C`.
    #[cfg_attr(feature = "serde", serde(rename = "C"))]
    pub c: f64,
    /// Coefficient of `α1`.
    pub a1: f64,
    /// Coefficient of `α2`.
    pub a2: f64,
    /// RMS over one period of `θ − (a1 α1 + a2 α2 + C)` (the higher harmonics).
    pub residual_rms: f64,
    /// `θ(T) − θ(0)`: non-zero when the gait rotates the robot (θ is then not periodic).
    pub net_rotation: f64,
}

/// Why a harmonic balance could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HarmonicError {
    /// The gait could not be evaluated.
    #[error(transparent)]
    Gait(#[from] GaitError),
    /// `(a1, a2)` are not determined by this gait.
    #[error("harmonic balance is undetermined: {reason}")]
    Degenerate {
        /// Why.
        reason: String,
    },
}

impl From<crate::ode::OdeError<ConnectionError>> for HarmonicError {
    fn from(e: crate::ode::OdeError<ConnectionError>) -> Self {
        Self::Gait(GaitError::Integration(e))
    }
}

/// `(Θ, ψ)` from `(a1, a2)` by the paper's formulas
/// `Θ = √((a1B1)² + (a2B2)² + 2 a1 a2 B1 B2 cos φ)`, `ψ = −atan2(−a2 B2 sin φ, a1 B1 + a2 B2 cos φ)`.
pub fn amplitude_phase(a1: f64, a2: f64, b1: f64, b2: f64, phi: f64) -> (f64, f64) {
    let theta = ((a1 * b1).powi(2) + (a2 * b2).powi(2) + 2.0 * a1 * a2 * b1 * b2 * phi.cos()).sqrt();
    let psi = -(-a2 * b2 * phi.sin()).atan2(a1 * b1 + a2 * b2 * phi.cos());
    (theta, psi)
}

/// `(a1, a2)` from `(Θ, ψ)` (the paper's Eq. coeff with the `+` sign).
///
/// # Errors
/// [`HarmonicError::Degenerate`] when the gait is a segment (`sin φ = 0` or a zero amplitude).
pub fn coefficients(theta: f64, psi: f64, b1: f64, b2: f64, phi: f64) -> Result<(f64, f64), HarmonicError> {
    let s = phi.sin();
    if s.abs() < 1e-12 || b1 == 0.0 || b2 == 0.0 {
        return Err(HarmonicError::Degenerate {
            reason: format!(
                "B1 = {b1}, B2 = {b2}, φ = {phi}: the gait is a segment (sin φ = 0 or a zero amplitude), so α1 and α2 are not independent harmonics"
            ),
        });
    }
    Ok((theta * (phi - psi).sin() / (b1 * s), theta * psi.sin() / (b2 * s)))
}

struct Heading<'v, 'a, C, const NB: usize> {
    velocity: &'v GaitVelocity<'a, C, EllipseGait, 3, NB>,
}

/// State `[θ, ∫θ, ∫θ cos s, ∫θ sin s, ∫θ²]` over the phase `s = ωt`.
impl<C: LocalConnection<3, 2>> OdeSystem<5> for Heading<'_, '_, C, 2> {
    type Error = ConnectionError;
    fn rhs(&self, phase: f64, y: &[f64; 5], dy: &mut [f64; 5]) -> Result<(), ConnectionError> {
        let xi = self.velocity.eval(phase)?;
        let (s, c) = phase.sin_cos();
        dy[0] = xi[2];
        dy[1] = y[0];
        dy[2] = y[0] * c;
        dy[3] = y[0] * s;
        dy[4] = y[0] * y[0];
        Ok(())
    }
}

/// Harmonic balance of `θ(t)` along `gait` for the connection `conn`.
///
/// # Errors
/// [`HarmonicError`] when the gait cannot be executed or the fit is undetermined.
pub fn harmonic_balance<C: LocalConnection<3, 2>>(
    conn: &C,
    gait: &EllipseGait,
    opts: &OdeOptions,
) -> Result<HarmonicBalance, HarmonicError> {
    let [b1, b2] = gait.amplitude();
    // Fail early on an undetermined fit.
    coefficients(1.0, 0.0, b1, b2, gait.phase())?;
    let velocity = GaitVelocity::new(conn, gait, crate::gait::Gait::scan_samples(gait))?;
    let period = std::f64::consts::TAU;
    let mut o = *opts;
    o.h_max = o.h_max.min(period / 8.0);
    let sys = Heading { velocity: &velocity };
    let y = integrate(&sys, 0.0, [0.0; 5], period, &o, &mut NoObserver)?.y;
    let c = y[1] / period;
    let a = 2.0 * y[2] / period;
    let b = 2.0 * y[3] / period;
    let theta_amplitude = a.hypot(b);
    let psi = b.atan2(a);
    let mean_sq = y[4] / period;
    let residual_rms = (mean_sq - c * c - 0.5 * theta_amplitude * theta_amplitude)
        .max(0.0)
        .sqrt();
    let (a1, a2) = coefficients(theta_amplitude, psi, b1, b2, gait.phase())?;
    Ok(HarmonicBalance {
        theta_amplitude,
        psi,
        c,
        a1,
        a2,
        residual_rms,
        net_rotation: y[0],
    })
}
