//! Stokes estimates of the displacement of a gait: area integrals of the exterior derivative
//! (and of the bracket-corrected curvature) over the region the gait encloses.
//!
//! With `ξ = −A ḃ` and the se(2) matrix commutator, a small counter-clockwise loop gives
//! `g(T) ≈ ∬(−dA + [A1, A2])`, while `∬(−dA)` is exactly the loop integral `−∮A` (Stokes). The
//! region is covered by the cone of segments from the gait's centroid `c` to the curve,
//! `b(r, s) = c + r (γ(s) − c)`, whose signed Jacobian `r (γ − c) × γ'` carries the gait's
//! orientation; Gauss–Legendre in `r`, the trapezoidal rule (spectral for periodic integrands)
//! in the phase `s`, refined until two levels agree.
//!
//! Where the region contains singular shapes the integrand grows like `1/dist²` and the plain
//! area integral does not exist; this is reported instead of a number.

// Indexing cannot panic here: fixed 2- and 3-vectors indexed below their const dimensions.
#![allow(clippy::indexing_slicing)]

use super::Gait;
use super::velocity::Crossing;
use crate::connection::{LocalConnection, joint_pairs};
use gauss_quad::GaussLegendre;
use nalgebra::SVector;
use std::f64::consts::TAU;
use std::num::NonZeroUsize;

/// How a Stokes estimate was obtained, or why there is none.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(tag = "status", rename_all = "kebab-case"))]
pub enum StokesStatus {
    /// Two quadrature levels agreed to `rtol`.
    Converged {
        /// Radial Gauss–Legendre nodes.
        radial: usize,
        /// Nodes in phase.
        angular: usize,
        /// The requested relative agreement.
        rtol: f64,
    },
    /// The finest level did not agree with the one before to `rtol` (the region comes close to
    /// the singular set); the finest level's values are reported.
    NotConverged {
        /// The requested relative agreement.
        rtol: f64,
        /// The relative change between the last two levels.
        change: f64,
    },
    /// The gait crosses the singular set: the enclosed region contains singular shapes.
    CrossesSingularSet {
        /// The first removable crossing.
        crossing: Crossing,
    },
    /// The enclosed region contains singular shapes (the gait does not cross them).
    EnclosesSingularShapes {
        /// A singular (or sign-changing) shape inside.
        near: Vec<f64>,
    },
}

impl std::fmt::Display for StokesStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let finite_part = "its Hadamard finite part equals the loop integral −∮A";
        match self {
            Self::Converged { radial, angular, rtol } => write!(
                f,
                "area integral over the enclosed region ({radial}×{angular} nodes on the cone from the centroid, converged to {rtol:e})"
            ),
            Self::NotConverged { rtol, change } => write!(
                f,
                "area integral over the enclosed region, not converged to {rtol:e} at the finest level (last relative change {change:.1e}; the region comes close to the singular set)"
            ),
            Self::CrossesSingularSet { crossing: c } => write!(
                f,
                "no value: the gait crosses the singular set (first at t = {:.6}, shape ({})), so the enclosed region contains singular shapes where dA grows like 1/dist²; the plain area integral diverges, and {finite_part}",
                c.t,
                c.shape.iter().map(|v| format!("{v:.6}")).collect::<Vec<_>>().join(", ")
            ),
            Self::EnclosesSingularShapes { near } => write!(
                f,
                "no value: the enclosed region contains singular shapes (e.g. near ({})) where dA grows like 1/dist²; the plain area integral diverges, and {finite_part}",
                near.iter().map(|v| format!("{v:.6}")).collect::<Vec<_>>().join(", ")
            ),
        }
    }
}

/// The Stokes estimates of one gait.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct StokesEstimate {
    /// `∬(−dA)`, or `None` where it does not exist.
    pub plain: Option<[f64; 3]>,
    /// `∬(−dA + [A1, A2])`, or `None` where it does not exist.
    pub bracket_corrected: Option<[f64; 3]>,
    /// How the value was obtained, or why there is none.
    pub status: StokesStatus,
    /// Integrand evaluations used.
    pub evaluations: usize,
}

impl StokesEstimate {
    fn none(status: StokesStatus, evaluations: usize) -> Self {
        Self {
            plain: None,
            bracket_corrected: None,
            status,
            evaluations,
        }
    }

    /// The status as a sentence.
    pub fn note(&self) -> String {
        self.status.to_string()
    }
}

/// Finest quadrature level tried (radial nodes × angular nodes = 512 × 4096).
const MAX_LEVEL: u32 = 6;

/// Stokes estimates for `gait` (its removable `crossings` from the reconstruction, if any), in
/// a shape space of any dimension: the 2-form `Σ_{i<j} (−dA + [A, A])_ij db_i ∧ db_j` over the
/// cone from the gait's centroid.
///
/// Never returns a non-finite value: where the integral does not exist or its evaluation
/// fails, both estimates are `None` and the status says why.
pub fn stokes<C, G, const NB: usize>(conn: &C, gait: &G, crossings: &[Crossing], rtol: f64) -> StokesEstimate
where
    C: LocalConnection<3, NB>,
    G: Gait<NB>,
{
    if let Some(c) = crossings.first() {
        return StokesEstimate::none(StokesStatus::CrossesSingularSet { crossing: c.clone() }, 0);
    }
    let nc = 512;
    let mut centre = SVector::<f64, NB>::zeros();
    for k in 0..nc {
        centre += gait.shape_at_phase(TAU * k as f64 / nc as f64) / nc as f64;
    }
    let s_centre = conn.singularity_measure(&centre);
    let singular = |p: &SVector<f64, NB>, evaluations| {
        StokesEstimate::none(
            StokesStatus::EnclosesSingularShapes {
                near: p.iter().copied().collect(),
            },
            evaluations,
        )
    };
    let pairs: Vec<(usize, usize)> = joint_pairs::<NB>().collect();
    let mut evaluations = 0usize;
    let mut previous: Option<([f64; 3], [f64; 3])> = None;
    let mut change = f64::INFINITY;
    for level in 0..=MAX_LEVEL {
        let n_r = 8usize << level;
        let n_t = 64usize << level;
        let Some(degree) = NonZeroUsize::new(n_r) else { break };
        let rule = GaussLegendre::new(degree);
        let mut plain = [0.0; 3];
        let mut corrected = [0.0; 3];
        let ds = TAU / n_t as f64;
        for j in 0..n_t {
            let (g, gd) = gait.at_phase(ds * j as f64);
            let d = g - centre;
            for &(x, w) in rule.as_node_weight_pairs() {
                let r = 0.5 * (x + 1.0);
                let p = centre + d * r;
                let s = conn.singularity_measure(&p);
                if s == 0.0 || s.signum() != s_centre.signum() {
                    return singular(&p, evaluations);
                }
                let Ok(jac) = conn.jacobian(p.into()) else {
                    return singular(&p, evaluations);
                };
                evaluations += 1;
                let base = 0.5 * w * ds * r;
                for &(a, b) in &pairs {
                    // ∂b/∂r ∧ ∂b/∂s = d ∧ r γ'
                    let weight = base * (d[a] * gd[b] - d[b] * gd[a]);
                    let da = jac.pair(a, b);
                    let br = jac.bracket(a, b);
                    for i in 0..3 {
                        plain[i] -= weight * da[i];
                        corrected[i] += weight * (br[i] - da[i]);
                    }
                }
            }
        }
        if plain.iter().chain(corrected.iter()).any(|v| !v.is_finite()) {
            return singular(&centre, evaluations);
        }
        if let Some((pp, pc)) = previous {
            let scale = plain.iter().chain(corrected.iter()).fold(0.0f64, |m, v| m.max(v.abs()));
            let diff = (0..3).fold(0.0f64, |m, i| {
                m.max((plain[i] - pp[i]).abs()).max((corrected[i] - pc[i]).abs())
            });
            change = if scale > 0.0 { diff / scale } else { 0.0 };
            if change <= rtol {
                return StokesEstimate {
                    plain: Some(plain),
                    bracket_corrected: Some(corrected),
                    status: StokesStatus::Converged {
                        radial: n_r,
                        angular: n_t,
                        rtol,
                    },
                    evaluations,
                };
            }
        }
        previous = Some((plain, corrected));
    }
    match previous {
        Some((plain, corrected)) => StokesEstimate {
            plain: Some(plain),
            bracket_corrected: Some(corrected),
            status: StokesStatus::NotConverged { rtol, change },
            evaluations,
        },
        None => StokesEstimate::none(StokesStatus::NotConverged { rtol, change }, evaluations),
    }
}
