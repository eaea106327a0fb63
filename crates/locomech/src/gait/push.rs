//! Pushing a gait through a connection: the fiber velocity `−A(b(t)) ḃ(t)` as a time series,
//! and its exact mean over one period (`−(1/T) ∮ A`), e.g. the platform velocities a gait
//! requires through the mechanical connection.

use super::Gait;
use super::velocity::{GaitError, GaitVelocity};
use crate::connection::{ConnectionError, LocalConnection};
use crate::ode::{NoObserver, OdeOptions, OdeSystem, integrate};
use nalgebra::SVector;

/// The fiber velocity along one period of a gait.
#[derive(Debug, Clone, PartialEq)]
pub struct Pushed<const NG: usize, const NB: usize> {
    /// `(t, b(t), −A(b(t)) ḃ(t))` at evenly spaced times over one period.
    pub series: Vec<(f64, [f64; NB], [f64; NG])>,
    /// The exact time average over the period, `−(1/T) ∮ A`.
    pub mean: [f64; NG],
}

struct Quadrature<'v, 'a, C, G, const NG: usize, const NB: usize> {
    velocity: &'v GaitVelocity<'a, C, G, NG, NB>,
}

impl<C: LocalConnection<NG, NB>, G: Gait<NB>, const NG: usize, const NB: usize> OdeSystem<NG>
    for Quadrature<'_, '_, C, G, NG, NB>
{
    type Error = ConnectionError;
    fn rhs(&self, t: f64, _y: &[f64; NG], dy: &mut [f64; NG]) -> Result<(), ConnectionError> {
        let v = self.velocity.eval(t)?;
        dy.copy_from_slice(v.as_slice());
        Ok(())
    }
}

/// Samples `−A(b(t)) ḃ(t)` at `samples` evenly spaced times of one period and integrates its
/// mean exactly (to the tolerance of `opts`).
pub fn push<C, G, const NG: usize, const NB: usize>(
    conn: &C,
    gait: &G,
    samples: usize,
    opts: &OdeOptions,
) -> Result<Pushed<NG, NB>, GaitError>
where
    C: LocalConnection<NG, NB>,
    G: Gait<NB>,
{
    let velocity = GaitVelocity::new(conn, gait, gait.scan_samples())?;
    let period = gait.period();
    let n = samples.max(2);
    let mut series = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let t = period * k as f64 / n as f64;
        let b = gait.shape(t);
        let v = velocity.eval(t)?;
        let mut bb = [0.0; NB];
        bb.copy_from_slice(b.as_slice());
        let mut vv = [0.0; NG];
        vv.copy_from_slice(v.as_slice());
        series.push((t, bb, vv));
    }
    let mut o = *opts;
    o.h_max = o.h_max.min(period / 8.0);
    let sol = integrate(
        &Quadrature { velocity: &velocity },
        0.0,
        [0.0; NG],
        period,
        &o,
        &mut NoObserver,
    )?;
    let mean = SVector::<f64, NG>::from(sol.y) / period;
    let mut m = [0.0; NG];
    m.copy_from_slice(mean.as_slice());
    Ok(Pushed { series, mean: m })
}
