//! The fiber velocity per unit phase, `−A(b(s)) b'(s)`, along a gait.
//!
//! A gait may cross the singular set of its connection. Writing `A = N/σ` (see
//! [`LocalConnection::fraction`]), a crossing at phase `s_c` is *removable* when the numerator
//! `N(b(s_c)) b'(s_c)` vanishes too (e.g. a centred `B1 = B2` ellipse crossing `α1 = α2` at
//! right angles): the velocity is then analytic through `s_c` and is evaluated there from
//! third-order Taylor expansions of numerator and denominator (dual numbers in `s`), avoiding
//! the cancellation of `0/0`. Otherwise the crossing is a pole of the velocity (the gait is not
//! executable) and is reported as [`GaitError::SlantCrossing`] with its time and shape.
//!
//! Everything here is in phase `s = ωt` (period `2π`), so no threshold depends on `ω`.

// Indexing cannot panic here: the scan arrays hold exactly `m` samples, indexed by k < m (and k + 1 < m).
#![allow(clippy::indexing_slicing)]

use super::Gait;
use crate::connection::{ConnectionError, LocalConnection, fmt_shape};
use crate::ode::OdeError;
use nalgebra::SVector;
use num_dual::Dual3_64;
use std::f64::consts::TAU;

/// Relative size of `N b'` at a crossing below which the crossing counts as removable.
const REMOVABLE_TOLERANCE: f64 = 1e-7;

/// Half-width of the Taylor window around a removable crossing, in radians of phase.
const WINDOW: f64 = 1e-4;

/// A removable crossing of the singular set.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Crossing {
    /// Time within the period (`phase / ω`).
    pub t: f64,
    /// Phase within the cycle, in `[0, 2π)`.
    #[cfg_attr(feature = "serde", serde(default))]
    pub phase: f64,
    /// Shape at the crossing.
    pub shape: Vec<f64>,
}

/// Why a gait cannot be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GaitError {
    /// The gait crosses the singular set where the velocity has a pole.
    #[error(
        "the gait crosses the singular set at a slant at t = {t:.6} (shape {}): the connection has a pole there, so the gait cannot be executed",
        fmt_shape(.shape)
    )]
    SlantCrossing {
        /// Time within the period.
        t: f64,
        /// Phase within the cycle.
        phase: f64,
        /// Shape at the crossing.
        shape: Vec<f64>,
    },
    /// The gait touches the singular set without crossing it.
    #[error("the gait touches the singular set at t = {t:.6} (shape {}) without crossing it; it cannot be executed", fmt_shape(.shape))]
    Tangency {
        /// Time within the period.
        t: f64,
        /// Phase within the cycle.
        phase: f64,
        /// Shape at the contact.
        shape: Vec<f64>,
    },
    /// The whole gait lies in the singular set.
    #[error("the gait runs along the singular set; it cannot be executed")]
    OnSingularSet,
    /// The connection failed.
    #[error(transparent)]
    Connection(#[from] ConnectionError),
    /// The integration failed.
    #[error("integration along the gait failed")]
    Integration(#[from] OdeError<ConnectionError>),
}

struct Patch<const NG: usize> {
    s_c: f64,
    num: [SVector<f64, NG>; 3],
    den: [f64; 3],
}

/// `s ↦ −A(b(s)) b'(s)` for one gait and connection, singular-set crossings resolved.
pub struct GaitVelocity<'a, C, G, const NG: usize, const NB: usize> {
    conn: &'a C,
    gait: &'a G,
    patches: Vec<Patch<NG>>,
    /// The removable crossings found, in phase order.
    pub crossings: Vec<Crossing>,
}

impl<'a, C, G, const NG: usize, const NB: usize> GaitVelocity<'a, C, G, NG, NB>
where
    C: LocalConnection<NG, NB>,
    G: Gait<NB>,
{
    /// Scans the gait (`samples` points per cycle) and prepares its velocity.
    ///
    /// Sign changes of the singularity measure between samples are roots; local minima of its
    /// magnitude are refined, so that a pair of close roots or a tangential contact between two
    /// samples is not missed.
    ///
    /// # Errors
    /// [`GaitError::SlantCrossing`], [`GaitError::Tangency`] and [`GaitError::OnSingularSet`]
    /// for gaits that cannot be executed; [`GaitError::Connection`] for non-finite shapes.
    pub fn new(conn: &'a C, gait: &'a G, samples: usize) -> Result<Self, GaitError> {
        let m = samples.max(16);
        let h = TAU / m as f64;
        let phases: Vec<f64> = (0..m).map(|k| h * k as f64).collect();
        let measure = |s: f64| conn.singularity_measure(&gait.shape_at_phase(s));
        let mut sig = Vec::with_capacity(m);
        for &s in &phases {
            let b = gait.shape_at_phase(s);
            if b.iter().any(|v| !v.is_finite()) {
                return Err(ConnectionError::NonFiniteShape {
                    shape: b.iter().copied().collect(),
                }
                .into());
            }
            sig.push(conn.singularity_measure(&b));
        }
        if sig.iter().all(|v| v.abs() < 1e-9) {
            return Err(GaitError::OnSingularSet);
        }
        let omega = gait.omega();
        let shape_at = |s: f64| -> Vec<f64> { gait.shape_at_phase(s).iter().copied().collect() };

        let mut roots = Vec::new();
        for k in 0..m {
            let (s0, v0) = (phases[k], sig[k]);
            let (s1, v1) = if k + 1 < m {
                (phases[k + 1], sig[k + 1])
            } else {
                (TAU, sig[0])
            };
            if v0 == 0.0 {
                roots.push(s0);
            } else if v1 != 0.0 && v0.signum() != v1.signum() {
                roots.push(refine_root(&measure, s0, s1, v0, v1));
            }
        }
        // Local minima of |σ| without a sign change at the samples: where the parabola through
        // the three samples dips to (or through) zero, minimise the measure signed towards
        // zero; a minimum beyond zero means two close roots, one at zero a tangential contact.
        for k in 0..m {
            let (prev, here, next) = (sig[(k + m - 1) % m], sig[k], sig[(k + 1) % m]);
            let same = prev.signum() == here.signum() && next.signum() == here.signum();
            if here == 0.0 || !same || here.abs() > prev.abs() || here.abs() > next.abs() {
                continue;
            }
            let curv = 0.5 * (prev + next) - here;
            let slope = 0.5 * (next - prev);
            let dip = if curv != 0.0 {
                here - slope * slope / (4.0 * curv)
            } else {
                here
            };
            if dip.abs() > 0.25 * here.abs() && dip.signum() == here.signum() {
                continue;
            }
            let sign = here.signum();
            let (sm, _) = golden_min(&|s| sign * measure(s), phases[k] - h, phases[k] + h);
            let vm = measure(sm);
            if vm.signum() != sign && vm != 0.0 {
                roots.push(refine_root(&measure, phases[k] - h, sm, prev, vm).rem_euclid(TAU));
                roots.push(refine_root(&measure, sm, phases[k] + h, vm, next).rem_euclid(TAU));
            } else if vm.abs() < 1e-12 {
                let sm = sm.rem_euclid(TAU);
                return Err(GaitError::Tangency {
                    t: sm / omega,
                    phase: sm,
                    shape: shape_at(sm),
                });
            }
        }
        roots.sort_by(f64::total_cmp);

        let mut patches = Vec::with_capacity(roots.len());
        let mut crossings = Vec::with_capacity(roots.len());
        for &s_c in &roots {
            let sd = Dual3_64::from_re(s_c).derivative();
            let (b, bd) = gait.at_phase(sd);
            let (n, den) = conn.fraction(&b)?;
            let num: SVector<Dual3_64, NG> = -(n * bd);
            let n0 = num.map(|v| v.re).norm();
            // the size of the terms whose cancellation makes N b' vanish at a removable crossing
            let nscale = n.map(|v| v.re).norm() * bd.map(|v| v.re).norm();
            if n0 > REMOVABLE_TOLERANCE * nscale.max(f64::MIN_POSITIVE) {
                return Err(GaitError::SlantCrossing {
                    t: s_c / omega,
                    phase: s_c,
                    shape: shape_at(s_c),
                });
            }
            if den.v1.abs() < 1e-9 {
                return Err(GaitError::Tangency {
                    t: s_c / omega,
                    phase: s_c,
                    shape: shape_at(s_c),
                });
            }
            patches.push(Patch {
                s_c,
                num: [num.map(|v| v.v1), num.map(|v| v.v2 / 2.0), num.map(|v| v.v3 / 6.0)],
                den: [den.v1, den.v2 / 2.0, den.v3 / 6.0],
            });
            crossings.push(Crossing {
                t: s_c / omega,
                phase: s_c,
                shape: shape_at(s_c),
            });
        }
        Ok(Self {
            conn,
            gait,
            patches,
            crossings,
        })
    }

    /// The gait.
    pub fn gait(&self) -> &G {
        self.gait
    }

    /// `−A(b(s)) b'(s)` at phase `s` (any `s`: the gait is periodic).
    ///
    /// # Errors
    /// [`ConnectionError`] where the connection cannot be evaluated.
    pub fn eval(&self, s: f64) -> Result<SVector<f64, NG>, ConnectionError> {
        let sw = if (0.0..=TAU).contains(&s) { s } else { s.rem_euclid(TAU) };
        for p in &self.patches {
            let mut tau = sw - p.s_c;
            if tau > 0.5 * TAU {
                tau -= TAU;
            } else if tau < -0.5 * TAU {
                tau += TAU;
            }
            if tau.abs() < WINDOW {
                let num = p.num[0] + (p.num[1] + p.num[2] * tau) * tau;
                let den = p.den[0] + (p.den[1] + p.den[2] * tau) * tau;
                return Ok(num / den);
            }
        }
        let (b, bd) = self.gait.at_phase(s);
        self.conn.velocity(&b, &bd)
    }

    /// The largest `|−A b'|` per component over `samples` phases of one cycle: the scale of
    /// the motion the gait produces (for tolerances that scale with the problem).
    ///
    /// # Errors
    /// [`ConnectionError`] where the connection cannot be evaluated.
    pub fn magnitude(&self, samples: usize) -> Result<SVector<f64, NG>, ConnectionError> {
        let mut m = SVector::<f64, NG>::zeros();
        for k in 0..samples.max(1) {
            let v = self.eval(TAU * k as f64 / samples.max(1) as f64)?;
            for i in 0..NG {
                m[i] = m[i].max(v[i].abs());
            }
        }
        Ok(m)
    }
}

/// Bracketed root of `f` on `[a, b]` with `f(a) = fa`, `f(b) = fb` of opposite signs.
fn refine_root(f: &impl Fn(f64) -> f64, mut a: f64, mut b: f64, mut fa: f64, mut fb: f64) -> f64 {
    let mut side = 0i8;
    for _ in 0..200 {
        if (b - a).abs() <= 2.0 * f64::EPSILON * a.abs().max(b.abs()).max(1e-300) {
            break;
        }
        let mut c = b - fb * (b - a) / (fb - fa);
        if !(c > a.min(b) && c < a.max(b)) {
            c = 0.5 * (a + b);
        }
        let fc = f(c);
        if fc == 0.0 {
            return c;
        }
        if fc.signum() == fb.signum() {
            b = c;
            fb = fc;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        } else {
            a = c;
            fa = fc;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        }
    }
    if fa.abs() < fb.abs() { a } else { b }
}

/// Golden-section minimisation of a unimodal `f` on `[a, b]`.
pub(crate) fn golden_min(f: &impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> (f64, f64) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..80 {
        if (b - a).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs()).max(1.0) {
            break;
        }
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    if fc < fd { (c, fc) } else { (d, fd) }
}
