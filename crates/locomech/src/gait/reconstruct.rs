//! Exact reconstruction of the net displacement of one gait cycle.
//!
//! The reconstruction is carried out in phase `s ∈ [0, 2π]` (`dg/ds = T_eL_g ξ_s` with
//! `ξ_s = −A b'(s)`), so it does not depend on the gait's frequency. Absolute tolerances scale
//! with the size of the motion the gait produces: a gait of amplitude `10⁻¹⁰` is reconstructed
//! to the same relative accuracy as one of amplitude 1.

// Indexing cannot panic here: the fixed seven-component state and three-component twists.
#![allow(clippy::indexing_slicing)]

use super::Gait;
use super::velocity::{Crossing, GaitError, GaitVelocity};
use crate::connection::{ConnectionError, LocalConnection};
use crate::lie::Pose;
use crate::ode::{NoObserver, OdeOptions, OdeStats, OdeSystem, Sampler, integrate};
use nalgebra::SVector;
use std::cell::Cell;
use std::f64::consts::TAU;

/// The result of one gait cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct GaitOutcome {
    /// `g(T)` with `g(0) = e`: the net displacement expressed in the initial body frame.
    pub displacement: Pose<f64>,
    /// The body-frame loop integral `∫ξ dt = −∮A`.
    pub loop_integral: [f64; 3],
    /// Removable crossings of the singular set passed on the way.
    pub crossings: Vec<Crossing>,
    /// Integrator counters.
    pub stats: OdeStats,
}

struct Reconstruction<'v, 'a, C, G, const NB: usize> {
    velocity: &'v GaitVelocity<'a, C, G, 3, NB>,
    /// The last `(s, ξ(s))`: DOP853 evaluates its last stage and the next step's first at the
    /// same phase, and `ξ` depends on `s` only.
    last: Cell<(f64, SVector<f64, 3>)>,
    /// Per-component magnitudes of the state.
    scale: [f64; 7],
}

/// State `[x, y, cos θ, sin θ, ∫ξx, ∫ξy, ∫ξθ]`: the heading is carried by its cosine and sine
/// (no trigonometry in the right-hand side) and recovered exactly as `θ = ∫ξθ`.
impl<C: LocalConnection<3, NB>, G: Gait<NB>, const NB: usize> OdeSystem<7> for Reconstruction<'_, '_, C, G, NB> {
    type Error = ConnectionError;
    fn rhs(&self, s: f64, y: &[f64; 7], dy: &mut [f64; 7]) -> Result<(), ConnectionError> {
        let (sl, xl) = self.last.get();
        let xi = if sl == s {
            xl
        } else {
            let xi = self.velocity.eval(s)?;
            self.last.set((s, xi));
            xi
        };
        let (c, sn) = (y[2], y[3]);
        dy[0] = c * xi[0] - sn * xi[1];
        dy[1] = sn * xi[0] + c * xi[1];
        dy[2] = -sn * xi[2];
        dy[3] = c * xi[2];
        dy[4] = xi[0];
        dy[5] = xi[1];
        dy[6] = xi[2];
        Ok(())
    }

    fn tolerance_scale(&self) -> [f64; 7] {
        self.scale
    }
}

/// Scans the gait's motion and prepares its reconstruction.
///
/// Tolerances scale with the problem. Over a loop of radius `δ` in shape space the body
/// oscillates by about `|ξ| ≈ |A| δ` while its net displacement is of order `|dA| δ²`: both
/// tolerances are tightened by `min(δ, 1)` (the absolute one taken relative to each
/// component's excursion), so that the net displacement of a tiny gait is resolved to the
/// requested relative accuracy, down to the limit that round-off puts on the cancellation
/// (a relative tolerance of 10⁻¹⁵ on the excursion).
fn prepare<'v, 'a, C, G, const NB: usize>(
    velocity: &'v GaitVelocity<'a, C, G, 3, NB>,
    opts: &OdeOptions,
) -> Result<(Reconstruction<'v, 'a, C, G, NB>, OdeOptions), GaitError>
where
    C: LocalConnection<3, NB>,
    G: Gait<NB>,
{
    let m = velocity.magnitude(velocity.gait().scan_samples())?;
    let (scale, o) = tolerances(velocity.gait(), &[m[0], m[1], m[2]], opts);
    Ok((
        Reconstruction {
            velocity,
            last: Cell::new((f64::NAN, SVector::zeros())),
            scale,
        },
        o,
    ))
}

/// The per-component scales of `[x, y, cos θ, sin θ, ∫ξx, ∫ξy, ∫ξθ]` and the tightened
/// tolerances of [`prepare`], from the largest `|ξ|` per component `m`.
fn tolerances<G: Gait<NB>, const NB: usize>(gait: &G, m: &[f64; 3], opts: &OdeOptions) -> ([f64; 7], OdeOptions) {
    let samples = gait.scan_samples();
    // the loop's radius in shape space (sup norm about the sampled centroid)
    let shapes: Vec<_> = (0..samples)
        .map(|k| gait.shape_at_phase(TAU * k as f64 / samples as f64))
        .collect();
    let centroid = shapes.iter().fold(SVector::<f64, NB>::zeros(), |acc, b| acc + b) / samples as f64;
    let radius = shapes.iter().fold(0.0f64, |r, b| r.max((b - centroid).amax()));
    let delta = if radius > 0.0 && radius.is_finite() {
        radius.min(1.0)
    } else {
        1.0
    };
    let positive = |v: f64| if v > 0.0 && v.is_finite() { v } else { 1.0 };
    let lin = positive(m[0].max(m[1]));
    let ang = positive(m[2]);
    // typical magnitudes of [x, y, cos θ, sin θ, ∫ξx, ∫ξy, ∫ξθ] and the resolution wanted
    let typical = [lin, lin, 1.0, ang, lin, lin, ang];
    let wanted = [lin, lin, ang, ang, lin, lin, ang].map(|v| v * delta);
    let floor = 8.0 * f64::EPSILON / opts.atol.max(f64::MIN_POSITIVE);
    let mut scale = [1.0; 7];
    for i in 0..7 {
        scale[i] = wanted[i].min(typical[i]).max(floor * typical[i]);
    }
    let mut o = *opts;
    o.h_max = o.h_max.min(TAU / 8.0);
    o.rtol = (opts.rtol * delta).max(MIN_RTOL.min(opts.rtol));
    (scale, o)
}

/// The tightest relative tolerance the integrator accepts.
const MIN_RTOL: f64 = 1e-15;

/// `g(T)` over one period of `gait` from `g(0) = e`, where `ġ = T_eL_g ξ`, `ξ = −A(b) ḃ`.
///
/// By spectral quadrature on SE(2) ([`super::spectral`]): the velocity is sampled at 16, 32,
/// 64, … equispaced phases until two successive results agree to the tolerances (scaled to the
/// gait's motion as in [`reconstruct_integrated`]), typically 32 to 64 connection evaluations
/// against some 250 for the integrator. A gait that needs more than
/// [`super::spectral::MAX_NODES`] nodes, and any request for a fixed step, is integrated by
/// [`reconstruct_integrated`], the reference the tests hold this to.
///
/// ```
/// use locomech::gait::{reconstruct, EllipseGait};
/// use locomech::ode::OdeOptions;
/// use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
/// let snake = WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap();
/// // A small loop away from the singular line α1 = α2.
/// let gait = EllipseGait::new([0.6, -0.6], [0.1, 0.1], 1.0, 1.0).unwrap();
/// let out = reconstruct(&snake, &gait, &OdeOptions::with_tolerances(1e-10, 1e-12)).unwrap();
/// assert!(out.displacement.x.is_finite());
/// // the frequency only rescales time
/// let fast = reconstruct(&snake, &gait.with_omega(1e16).unwrap(), &OdeOptions::with_tolerances(1e-10, 1e-12)).unwrap();
/// assert_eq!(fast.displacement, out.displacement);
/// ```
///
/// # Errors
/// [`GaitError`] when the gait cannot be executed or the integration fails.
pub fn reconstruct<C, G, const NB: usize>(conn: &C, gait: &G, opts: &OdeOptions) -> Result<GaitOutcome, GaitError>
where
    C: LocalConnection<3, NB>,
    G: Gait<NB>,
{
    let velocity = GaitVelocity::new(conn, gait, gait.scan_samples())?;
    if opts.fixed_step.is_none() {
        // the integrator's error test on [x, y, θ]: absolute by the scaled atol, relative to the result
        let tolerance = |pose: &[f64; 3], m: &[f64; 3]| {
            let (scale, o) = tolerances(gait, m, opts);
            [
                o.atol * scale[0] + o.rtol * pose[0].abs(),
                o.atol * scale[1] + o.rtol * pose[1].abs(),
                o.atol * scale[6] + o.rtol * pose[2].abs(),
            ]
        };
        if let Some(c) = super::spectral::cycle(&velocity, super::spectral::MAX_NODES, &tolerance)? {
            return Ok(GaitOutcome {
                displacement: Pose::new(c.pose[0], c.pose[1], c.pose[2]),
                loop_integral: c.loop_integral,
                crossings: velocity.crossings,
                stats: OdeStats {
                    rhs_evals: c.evals,
                    ..OdeStats::default()
                },
            });
        }
    }
    integrated(&velocity, opts)
}

/// [`reconstruct`] by step-by-step integration (DOP853) of `ġ = T_eL_g ξ` on
/// `[x, y, cos θ, sin θ, ∫ξ]`: the reference for the spectral path, and the path for fixed-step
/// convergence studies.
///
/// # Errors
/// [`GaitError`] when the gait cannot be executed or the integration fails.
pub fn reconstruct_integrated<C, G, const NB: usize>(
    conn: &C,
    gait: &G,
    opts: &OdeOptions,
) -> Result<GaitOutcome, GaitError>
where
    C: LocalConnection<3, NB>,
    G: Gait<NB>,
{
    integrated(&GaitVelocity::new(conn, gait, gait.scan_samples())?, opts)
}

fn integrated<C, G, const NB: usize>(
    velocity: &GaitVelocity<'_, C, G, 3, NB>,
    opts: &OdeOptions,
) -> Result<GaitOutcome, GaitError>
where
    C: LocalConnection<3, NB>,
    G: Gait<NB>,
{
    let (sys, o) = prepare(velocity, opts)?;
    let sol = integrate(&sys, 0.0, [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0], TAU, &o, &mut NoObserver)?;
    let y = sol.y;
    Ok(GaitOutcome {
        displacement: Pose::new(y[0], y[1], y[6]),
        loop_integral: [y[4], y[5], y[6]],
        crossings: velocity.crossings.clone(),
        stats: sol.stats,
    })
}

/// `(t, b(t), g(t))`.
pub type TrajectorySample<const NB: usize> = (f64, [f64; NB], Pose<f64>);

/// The pose `g(t)` from `g(0) = e` over `cycles` periods, sampled `samples_per_cycle` times per
/// period (both ends included): `(t, b(t), g(t))`.
///
/// # Errors
/// [`GaitError`] when the gait cannot be executed or the integration fails.
pub fn trajectory<C, G, const NB: usize>(
    conn: &C,
    gait: &G,
    cycles: usize,
    samples_per_cycle: usize,
    opts: &OdeOptions,
) -> Result<Vec<TrajectorySample<NB>>, GaitError>
where
    C: LocalConnection<3, NB>,
    G: Gait<NB>,
{
    let velocity = GaitVelocity::new(conn, gait, gait.scan_samples())?;
    let (sys, o) = prepare(&velocity, opts)?;
    let cycles = cycles.max(1);
    let n = cycles * samples_per_cycle.max(2);
    let s_end = TAU * cycles as f64;
    let phases: Vec<f64> = (0..=n)
        .map(|k| if k == n { s_end } else { s_end * k as f64 / n as f64 })
        .collect();
    let mut sampler = Sampler::<7>::new(phases);
    integrate(&sys, 0.0, [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0], s_end, &o, &mut sampler)?;
    let omega = gait.omega();
    Ok(sampler
        .samples
        .iter()
        .map(|(s, y)| {
            let b = gait.shape_at_phase(*s);
            let mut bb = [0.0; NB];
            bb.copy_from_slice(b.as_slice());
            (*s / omega, bb, Pose::new(y[0], y[1], y[6]))
        })
        .collect())
}
