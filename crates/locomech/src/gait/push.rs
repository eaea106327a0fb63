//! Pushing a gait through a connection: the fiber velocity `−A(b(t)) ḃ(t)` as a time series,
//! and its exact mean over one period (`−(1/T) ∮ A`), e.g. the platform velocities a gait
//! requires through the mechanical connection.

use super::Gait;
use super::velocity::{GaitError, GaitVelocity};
use crate::connection::{ConnectionError, LocalConnection};
use crate::ode::{NoObserver, OdeOptions, OdeSystem, integrate};
use std::f64::consts::TAU;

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
    fn rhs(&self, s: f64, _y: &[f64; NG], dy: &mut [f64; NG]) -> Result<(), ConnectionError> {
        let v = self.velocity.eval(s)?;
        dy.copy_from_slice(v.as_slice());
        Ok(())
    }
}

/// `(t, b(t), −A(b(t)) ḃ(t))` at `samples + 1` evenly spaced times of one period (both ends),
/// passed to `each` in order; returns the exact mean over the period (to the tolerance of
/// `opts`). Nothing is stored: any number of samples runs in constant memory.
///
/// # Errors
/// [`GaitError`] when the gait cannot be executed or the integration fails.
pub fn push_each<C, G, const NG: usize, const NB: usize>(
    conn: &C,
    gait: &G,
    samples: usize,
    opts: &OdeOptions,
    each: &mut dyn FnMut(f64, [f64; NB], [f64; NG]),
) -> Result<[f64; NG], GaitError>
where
    C: LocalConnection<NG, NB>,
    G: Gait<NB>,
{
    let velocity = GaitVelocity::new(conn, gait, gait.scan_samples())?;
    let omega = gait.omega();
    let period = gait.period();
    let n = samples.max(2);
    for k in 0..=n {
        let s = if k == n { TAU } else { TAU * k as f64 / n as f64 };
        let t = if k == n { period } else { period * k as f64 / n as f64 };
        let b = gait.shape_at_phase(s);
        let v = velocity.eval(s)? * omega;
        let mut bb = [0.0; NB];
        bb.copy_from_slice(b.as_slice());
        let mut vv = [0.0; NG];
        vv.copy_from_slice(v.as_slice());
        each(t, bb, vv);
    }
    let mut o = *opts;
    o.h_max = o.h_max.min(TAU / 8.0);
    let sol = integrate(
        &Quadrature { velocity: &velocity },
        0.0,
        [0.0; NG],
        TAU,
        &o,
        &mut NoObserver,
    )?;
    // (1/T) ∫ v dt = (ω/2π) ∫ (−A b') ds
    Ok(sol.y.map(|v| v * (omega / TAU)))
}

/// [`push_each`] collecting the samples.
///
/// # Errors
/// [`GaitError`] when the gait cannot be executed or the integration fails.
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
    let mut series = Vec::with_capacity(samples.max(2) + 1);
    let mean = push_each(conn, gait, samples, opts, &mut |t, b, v| series.push((t, b, v)))?;
    Ok(Pushed { series, mean })
}
