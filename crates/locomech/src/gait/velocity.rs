//! The fiber velocity `−A(b(t)) ḃ(t)` along a gait.
//!
//! A gait may cross the singular set of its connection. Writing `A = N/s` (see
//! [`LocalConnection::fraction`]), a crossing at `t_c` is *removable* when the numerator
//! `N(b(t_c)) ḃ(t_c)` vanishes too (e.g. a centred `B1 = B2` ellipse crossing `α1 = α2` at
//! right angles): the velocity is then analytic through `t_c` and is evaluated there from
//! third-order Taylor expansions of numerator and denominator (dual numbers in `t`), avoiding
//! the cancellation of `0/0`. Otherwise the crossing is a pole of the velocity (the gait is not
//! executable) and is reported as [`GaitError::SlantCrossing`] with its time and shape.

use super::Gait;
use crate::connection::{ConnectionError, LocalConnection, fmt_shape};
use crate::ode::OdeError;
use nalgebra::SVector;
use num_dual::Dual3_64;
use serde::Serialize;

/// Relative size of `N ḃ` at a crossing below which the crossing counts as removable.
const REMOVABLE_TOLERANCE: f64 = 1e-7;

/// Half-width of the Taylor window around a removable crossing, in units of `T/2π`.
const WINDOW: f64 = 1e-4;

/// A removable crossing of the singular set.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Crossing {
    /// Time within the period.
    pub t: f64,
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
        /// Shape at the crossing.
        shape: Vec<f64>,
    },
    /// The gait touches the singular set without crossing it.
    #[error("the gait touches the singular set at t = {t:.6} (shape {}) without crossing it; it cannot be executed", fmt_shape(.shape))]
    Tangency {
        /// Time within the period.
        t: f64,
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
    #[error("integration along the gait failed: {0}")]
    Integration(#[from] OdeError<ConnectionError>),
}

struct Patch<const NG: usize> {
    t_c: f64,
    num: [SVector<f64, NG>; 3],
    den: [f64; 3],
}

/// `t ↦ −A(b(t)) ḃ(t)` for one gait and connection, singular-set crossings resolved.
pub struct GaitVelocity<'a, C, G, const NG: usize, const NB: usize> {
    conn: &'a C,
    gait: &'a G,
    period: f64,
    window: f64,
    patches: Vec<Patch<NG>>,
    /// The removable crossings found, in time order.
    pub crossings: Vec<Crossing>,
}

impl<'a, C, G, const NG: usize, const NB: usize> GaitVelocity<'a, C, G, NG, NB>
where
    C: LocalConnection<NG, NB>,
    G: Gait<NB>,
{
    /// Scans the gait (`samples` points per period) and prepares its velocity.
    ///
    /// Sign changes of the singularity measure between samples are roots; local minima of its
    /// magnitude are refined, so that a pair of close roots or a tangential contact between two
    /// samples is not missed.
    pub fn new(conn: &'a C, gait: &'a G, samples: usize) -> Result<Self, GaitError> {
        let period = gait.period();
        let m = samples.max(16);
        let h = period / m as f64;
        let times: Vec<f64> = (0..m).map(|k| h * k as f64).collect();
        let measure = |t: f64| conn.singularity_measure(&gait.shape(t));
        let mut s = Vec::with_capacity(m);
        for &t in &times {
            let b = gait.shape(t);
            if b.iter().any(|v| !v.is_finite()) {
                return Err(ConnectionError::NonFiniteShape {
                    shape: b.iter().copied().collect(),
                }
                .into());
            }
            s.push(conn.singularity_measure(&b));
        }
        if s.iter().all(|v| v.abs() < 1e-9) {
            return Err(GaitError::OnSingularSet);
        }
        let shape_at = |t: f64| -> Vec<f64> { gait.shape(t).iter().copied().collect() };

        let mut roots = Vec::new();
        for k in 0..m {
            let (t0, s0) = (times[k], s[k]);
            let (t1, s1) = if k + 1 < m {
                (times[k + 1], s[k + 1])
            } else {
                (period, s[0])
            };
            if s0 == 0.0 {
                roots.push(t0);
            } else if s1 != 0.0 && s0.signum() != s1.signum() {
                roots.push(refine_root(&measure, t0, t1, s0, s1));
            }
        }
        // Local minima of |s| without a sign change at the samples: where the parabola through
        // the three samples dips to (or through) zero, refine; a sign change at the minimum
        // means two close roots, a vanishing minimum a tangential contact.
        for k in 0..m {
            let (prev, here, next) = (s[(k + m - 1) % m], s[k], s[(k + 1) % m]);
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
            let (tm, _) = golden_min(&|t| measure(t).abs(), times[k] - h, times[k] + h);
            let sm = measure(tm);
            if sm.abs() < 1e-12 {
                let tm = tm.rem_euclid(period);
                return Err(GaitError::Tangency {
                    t: tm,
                    shape: shape_at(tm),
                });
            }
            if sm.signum() != here.signum() {
                roots.push(refine_root(&measure, times[k] - h, tm, prev, sm).rem_euclid(period));
                roots.push(refine_root(&measure, tm, times[k] + h, sm, next).rem_euclid(period));
            }
        }
        roots.sort_by(f64::total_cmp);

        let mut patches = Vec::with_capacity(roots.len());
        let mut crossings = Vec::with_capacity(roots.len());
        for &t_c in &roots {
            let td = Dual3_64::from_re(t_c).derivative();
            let (b, bd) = gait.state(td);
            let (n, den) = conn.fraction(&b)?;
            let num: SVector<Dual3_64, NG> = -(n * bd);
            let n0 = num.map(|v| v.re).norm();
            // the size of the terms whose cancellation makes N ḃ vanish at a removable crossing
            let nscale = n.map(|v| v.re).norm() * bd.map(|v| v.re).norm();
            if n0 > REMOVABLE_TOLERANCE * nscale.max(f64::MIN_POSITIVE) {
                return Err(GaitError::SlantCrossing {
                    t: t_c,
                    shape: shape_at(t_c),
                });
            }
            let time_scale = period / std::f64::consts::TAU;
            if den.v1.abs() * time_scale < 1e-9 {
                return Err(GaitError::Tangency {
                    t: t_c,
                    shape: shape_at(t_c),
                });
            }
            patches.push(Patch {
                t_c,
                num: [num.map(|v| v.v1), num.map(|v| v.v2 / 2.0), num.map(|v| v.v3 / 6.0)],
                den: [den.v1, den.v2 / 2.0, den.v3 / 6.0],
            });
            crossings.push(Crossing {
                t: t_c,
                shape: shape_at(t_c),
            });
        }
        Ok(Self {
            conn,
            gait,
            period,
            window: WINDOW * period / std::f64::consts::TAU,
            patches,
            crossings,
        })
    }

    /// The gait's period.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// `−A(b(t)) ḃ(t)` (any `t`: the gait is periodic).
    pub fn eval(&self, t: f64) -> Result<SVector<f64, NG>, ConnectionError> {
        let tw = if (0.0..=self.period).contains(&t) {
            t
        } else {
            t.rem_euclid(self.period)
        };
        for p in &self.patches {
            let mut tau = tw - p.t_c;
            if tau > 0.5 * self.period {
                tau -= self.period;
            } else if tau < -0.5 * self.period {
                tau += self.period;
            }
            if tau.abs() < self.window {
                let num = p.num[0] + (p.num[1] + p.num[2] * tau) * tau;
                let den = p.den[0] + (p.den[1] + p.den[2] * tau) * tau;
                return Ok(num / den);
            }
        }
        let (b, bd) = self.gait.state(t);
        self.conn.velocity(&b, &bd)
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
fn golden_min(f: &impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> (f64, f64) {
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
