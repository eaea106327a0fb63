//! Stokes estimates of the displacement of a gait: area integrals of the exterior derivative
//! (and of the bracket-corrected curvature) over the region the gait encloses.
//!
//! With `ξ = −A ḃ` and the se(2) matrix commutator, a small counter-clockwise loop gives
//! `g(T) ≈ ∬(−dA + [A1, A2])`, while `∬(−dA)` is exactly the loop integral `−∮A` (Stokes). The
//! region is covered by the cone of segments from the gait's centroid `c` to the curve,
//! `b(r, t) = c + r (γ(t) − c)`, whose signed Jacobian `r (γ − c) × γ'` carries the gait's
//! orientation; Gauss–Legendre in `r`, the trapezoidal rule (spectral for periodic integrands)
//! in `t`, refined until two levels agree.
//!
//! Where the region contains singular shapes the integrand grows like `1/dist²` and the plain
//! area integral does not exist; this is reported instead of a number.

use super::Gait;
use super::velocity::Crossing;
use crate::connection::{LocalConnection, curl, lie_bracket};
use gauss_quad::GaussLegendre;
use serde::Serialize;

/// The Stokes estimates of one gait.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StokesEstimate {
    /// `∬(−dA)`, or `None` where it does not exist.
    pub plain: Option<[f64; 3]>,
    /// `∬(−dA + [A1, A2])`, or `None` where it does not exist.
    pub bracket_corrected: Option<[f64; 3]>,
    /// How the value was obtained, or why there is none.
    pub note: String,
    /// Integrand evaluations used.
    pub evaluations: usize,
}

/// Finest quadrature level tried (radial nodes × angular nodes = 512 × 4096).
const MAX_LEVEL: u32 = 6;

/// Stokes estimates for `gait` (its removable `crossings` from the reconstruction, if any).
pub fn stokes<C, G>(conn: &C, gait: &G, crossings: &[Crossing], rtol: f64) -> StokesEstimate
where
    C: LocalConnection<3, 2>,
    G: Gait<2>,
{
    let finite_part = "its Hadamard finite part equals the loop integral −∮A";
    if let Some(c) = crossings.first() {
        return StokesEstimate {
            plain: None,
            bracket_corrected: None,
            note: format!(
                "no value: the gait crosses the singular set (first at t = {:.6}, shape ({:.6}, {:.6})), so the enclosed region contains singular shapes where dA grows like 1/dist²; the plain area integral diverges, and {finite_part}",
                c.t, c.shape[0], c.shape[1]
            ),
            evaluations: 0,
        };
    }
    let period = gait.period();
    let nc = 512;
    let mut centre = [0.0; 2];
    for k in 0..nc {
        let b = gait.shape(period * k as f64 / nc as f64);
        centre[0] += b[0] / nc as f64;
        centre[1] += b[1] / nc as f64;
    }
    let s_centre = conn.singularity_measure(&nalgebra::SVector::<f64, 2>::from(centre));
    let singular_note = |at: [f64; 2]| StokesEstimate {
        plain: None,
        bracket_corrected: None,
        note: format!(
            "no value: the enclosed region contains singular shapes (e.g. near ({:.6}, {:.6})) where dA grows like 1/dist²; the plain area integral diverges, and {finite_part}",
            at[0], at[1]
        ),
        evaluations: 0,
    };
    let mut evaluations = 0usize;
    let mut previous: Option<([f64; 3], [f64; 3])> = None;
    for level in 0..=MAX_LEVEL {
        let n_r = 8usize << level;
        let n_t = 64usize << level;
        let Ok(rule) = GaussLegendre::new(n_r) else {
            break;
        };
        let mut plain = [0.0; 3];
        let mut corrected = [0.0; 3];
        let dt = period / n_t as f64;
        for j in 0..n_t {
            let t = dt * j as f64;
            let g = gait.shape(t);
            let gd = gait.velocity(t);
            let d = [g[0] - centre[0], g[1] - centre[1]];
            let cross = d[0] * gd[1] - d[1] * gd[0];
            for &(x, w) in rule.as_node_weight_pairs() {
                let r = 0.5 * (x + 1.0);
                let p = [centre[0] + r * d[0], centre[1] + r * d[1]];
                let s = conn.singularity_measure(&nalgebra::SVector::<f64, 2>::from(p));
                if s == 0.0 || s.signum() != s_centre.signum() {
                    return singular_note(p);
                }
                let Ok(jac) = conn.jacobian(p) else {
                    return singular_note(p);
                };
                evaluations += 1;
                let da = curl(&jac);
                let br = lie_bracket(&jac.value);
                let weight = 0.5 * w * dt * r * cross;
                for i in 0..3 {
                    plain[i] -= weight * da[i];
                    corrected[i] += weight * (br[i] - da[i]);
                }
            }
        }
        if let Some((pp, pc)) = previous {
            let scale = plain.iter().chain(corrected.iter()).fold(0.0f64, |m, v| m.max(v.abs()));
            let change = (0..3).fold(0.0f64, |m, i| {
                m.max((plain[i] - pp[i]).abs()).max((corrected[i] - pc[i]).abs())
            });
            if change <= rtol * scale.max(f64::MIN_POSITIVE) || change == 0.0 {
                return StokesEstimate {
                    plain: Some(plain),
                    bracket_corrected: Some(corrected),
                    note: format!(
                        "area integral over the enclosed region ({n_r}×{n_t} nodes on the cone from the centroid, converged to {rtol:e})"
                    ),
                    evaluations,
                };
            }
        }
        previous = Some((plain, corrected));
    }
    let (plain, corrected) = previous.unwrap_or(([f64::NAN; 3], [f64::NAN; 3]));
    StokesEstimate {
        plain: Some(plain),
        bracket_corrected: Some(corrected),
        note: format!(
            "area integral over the enclosed region, not converged to {rtol:e} at the finest level (the region comes close to the singular set)"
        ),
        evaluations,
    }
}
