//! Exact reconstruction of the net displacement of one gait cycle.

use super::Gait;
use super::velocity::{Crossing, GaitError, GaitVelocity};
use crate::connection::{ConnectionError, LocalConnection};
use crate::lie::Pose;
use crate::ode::{NoObserver, OdeOptions, OdeStats, OdeSystem, Sampler, integrate};
use nalgebra::SVector;
use std::cell::Cell;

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
    /// The last `(t, ξ(t))`: DOP853 evaluates its last stage and the next step's first at the
    /// same time, and `ξ` depends on `t` only.
    last: Cell<(f64, SVector<f64, 3>)>,
}

/// State `[x, y, cos θ, sin θ, ∫ξx, ∫ξy, ∫ξθ]`: the heading is carried by its cosine and sine
/// (no trigonometry in the right-hand side) and recovered exactly as `θ = ∫ξθ`.
impl<C: LocalConnection<3, NB>, G: Gait<NB>, const NB: usize> OdeSystem<7> for Reconstruction<'_, '_, C, G, NB> {
    type Error = ConnectionError;
    fn rhs(&self, t: f64, y: &[f64; 7], dy: &mut [f64; 7]) -> Result<(), ConnectionError> {
        let (tl, xl) = self.last.get();
        let xi = if tl == t {
            xl
        } else {
            let xi = self.velocity.eval(t)?;
            self.last.set((t, xi));
            xi
        };
        let (c, s) = (y[2], y[3]);
        dy[0] = c * xi[0] - s * xi[1];
        dy[1] = s * xi[0] + c * xi[1];
        dy[2] = -s * xi[2];
        dy[3] = c * xi[2];
        dy[4] = xi[0];
        dy[5] = xi[1];
        dy[6] = xi[2];
        Ok(())
    }
}

/// Integrates `ġ = T_eL_g ξ`, `ξ = −A(b) ḃ`, over one period of `gait` from `g(0) = e`.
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
/// ```
pub fn reconstruct<C, G, const NB: usize>(conn: &C, gait: &G, opts: &OdeOptions) -> Result<GaitOutcome, GaitError>
where
    C: LocalConnection<3, NB>,
    G: Gait<NB>,
{
    let velocity = GaitVelocity::new(conn, gait, gait.scan_samples())?;
    let period = gait.period();
    let mut o = *opts;
    o.h_max = o.h_max.min(period / 8.0);
    let sys = Reconstruction {
        velocity: &velocity,
        last: Cell::new((f64::NAN, SVector::zeros())),
    };
    let sol = integrate(
        &sys,
        0.0,
        [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        period,
        &o,
        &mut NoObserver,
    )?;
    let y = sol.y;
    Ok(GaitOutcome {
        displacement: Pose::new(y[0], y[1], y[6]),
        loop_integral: [y[4], y[5], y[6]],
        crossings: velocity.crossings,
        stats: sol.stats,
    })
}

/// `(t, b(t), g(t))`.
pub type TrajectorySample<const NB: usize> = (f64, [f64; NB], Pose<f64>);

/// The pose `g(t)` from `g(0) = e` over `cycles` periods, sampled `samples_per_cycle` times per
/// period (both ends included): `(t, b(t), g(t))`.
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
    let period = gait.period();
    let cycles = cycles.max(1);
    let n = cycles * samples_per_cycle.max(2);
    let t_end = period * cycles as f64;
    let times: Vec<f64> = (0..=n).map(|k| t_end * k as f64 / n as f64).collect();
    let mut sampler = Sampler::<7>::new(times);
    let mut o = *opts;
    o.h_max = o.h_max.min(period / 8.0);
    let sys = Reconstruction {
        velocity: &velocity,
        last: Cell::new((f64::NAN, SVector::zeros())),
    };
    integrate(&sys, 0.0, [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0], t_end, &o, &mut sampler)?;
    Ok(sampler
        .samples
        .iter()
        .map(|(t, y)| {
            let b = gait.shape(*t);
            let mut bb = [0.0; NB];
            bb.copy_from_slice(b.as_slice());
            (*t, bb, Pose::new(y[0], y[1], y[6]))
        })
        .collect())
}
