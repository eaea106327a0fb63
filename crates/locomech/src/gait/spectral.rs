//! One gait cycle by spectral quadrature on SE(2): far fewer connection evaluations than a
//! step-by-step integration, for the same accuracy.
//!
//! The body velocity per unit phase `ξ(s) = −A(b(s)) b'(s)` depends on the phase alone, so
//! `ġ = T_eL_g ξ` from `g(0) = e` is nested quadrature: the heading is `θ(s) = ∫₀ˢ ξ_θ` and the
//! position, as a complex number, `z(2π) = ∫₀^{2π} e^{iθ(s)} (ξ_x + i ξ_y) ds`. Along a
//! closed gait `ξ` is periodic and analytic (removable crossings of the singular set
//! included: [`GaitVelocity`] evaluates them from Taylor patches), so its samples at `n`
//! equispaced phases determine it to an error that falls geometrically with `n`:
//!
//! - `ξ_θ = c₀ + Σ c_k e^{iks}`, so `θ(s) = c₀ s + θ̃(s)` with the periodic
//!   `θ̃(s) = Σ c_k (e^{iks} − 1)/(ik)`, at the nodes by one transform and its inverse;
//! - `p(s) = e^{iθ̃(s)} (ξ_x + i ξ_y)` is periodic too, `p = Σ P_k e^{iks}`, and
//!   `z(2π) = Σ P_k F(c₀ + k)` with `F(ε) = ∫₀^{2π} e^{iεs} ds = (e^{2πiε} − 1)/(iε)`: exact
//!   for the net rotation `c₀`, which is not a whole number of turns in general.
//!
//! The node count doubles from 16 (each level reuses the previous level's samples) until two
//! successive results agree to the tolerance; a gait that needs more than [`MAX_NODES`]
//! (a loop passing very close to a pole of the connection) is left to the integrator.

// Indexing cannot panic here: the sample and spectrum buffers all hold exactly `n` entries.
#![allow(clippy::indexing_slicing)]

use super::Gait;
use super::velocity::GaitVelocity;
use crate::connection::{ConnectionError, LocalConnection};
use nalgebra::SVector;
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};
use std::f64::consts::TAU;
use std::sync::{Arc, OnceLock};

/// The first level's node count.
const FIRST_NODES: usize = 16;

/// The most nodes tried before the integrator takes over.
pub const MAX_NODES: usize = 1024;

/// A planned transform.
type Transform = Arc<dyn Fft<f64>>;

/// Forward and inverse transforms for `16 · 2^l` nodes, planned once per process.
struct Plans(Vec<(Transform, Transform)>);

/// The accepted error per component of `[x, y, θ]`, given the result and the largest `|ξ|`
/// per component seen at the nodes.
pub(crate) type Tolerance<'a> = &'a dyn Fn(&[f64; 3], &[f64; 3]) -> [f64; 3];

fn plans() -> &'static Plans {
    static PLANS: OnceLock<Plans> = OnceLock::new();
    PLANS.get_or_init(|| {
        let mut planner = FftPlanner::new();
        let mut v = Vec::new();
        let mut n = FIRST_NODES;
        while n <= MAX_NODES {
            v.push((planner.plan_fft_forward(n), planner.plan_fft_inverse(n)));
            n *= 2;
        }
        Plans(v)
    })
}

/// The result of a converged spectral cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SpectralCycle {
    /// `[x, y, θ]` of `g(2π)`.
    pub(crate) pose: [f64; 3],
    /// `∫ξ ds` over the cycle.
    pub(crate) loop_integral: [f64; 3],
    /// Velocity evaluations used.
    pub(crate) evals: usize,
}

/// `g(2π)` by spectral quadrature; `Ok(None)` when `max_nodes` nodes do not reach the
/// tolerance.
///
/// # Errors
/// [`ConnectionError`] where the connection cannot be evaluated.
pub(crate) fn cycle<C, G, const NB: usize>(
    velocity: &GaitVelocity<'_, C, G, 3, NB>,
    max_nodes: usize,
    tolerance: Tolerance<'_>,
) -> Result<Option<SpectralCycle>, ConnectionError>
where
    C: LocalConnection<3, NB>,
    G: Gait<NB>,
{
    let mut samples: Vec<SVector<f64, 3>> = (0..FIRST_NODES)
        .map(|j| velocity.eval(TAU * j as f64 / FIRST_NODES as f64))
        .collect::<Result<_, _>>()?;
    let mut level = 0;
    let mut previous = quadrature(&samples, level);
    while 2 * samples.len() <= max_nodes.min(MAX_NODES) {
        // the new nodes sit halfway between the old ones
        let n = 2 * samples.len();
        let mut finer = Vec::with_capacity(n);
        for (j, x) in samples.iter().enumerate() {
            finer.push(*x);
            finer.push(velocity.eval(TAU * (2 * j + 1) as f64 / n as f64)?);
        }
        samples = finer;
        level += 1;
        let current = quadrature(&samples, level);
        let mut magnitude = [0.0f64; 3];
        for x in &samples {
            for i in 0..3 {
                magnitude[i] = magnitude[i].max(x[i].abs());
            }
        }
        let tol = tolerance(&current.0, &magnitude);
        let converged = (0..3).all(|i| (current.0[i] - previous.0[i]).abs() <= tol[i]);
        if converged && current.0.iter().all(|v| v.is_finite()) {
            return Ok(Some(SpectralCycle {
                pose: current.0,
                loop_integral: current.1,
                evals: n,
            }));
        }
        previous = current;
    }
    Ok(None)
}

/// `([x, y, θ] of g(2π), ∫ξ)` from `ξ` at the `n = 16 · 2^level` phases `2πj/n`.
fn quadrature(samples: &[SVector<f64, 3>], level: usize) -> ([f64; 3], [f64; 3]) {
    let n = samples.len();
    let Some((forward, inverse)) = plans().0.get(level) else {
        return ([f64::NAN; 3], [f64::NAN; 3]);
    };
    let len = forward.get_inplace_scratch_len().max(inverse.get_inplace_scratch_len());
    let mut scratch = vec![Complex64::default(); len];
    let inv_n = 1.0 / n as f64;
    // the heading rate's coefficients c_k (the transform is unnormalised)
    let mut spec: Vec<Complex64> = samples.iter().map(|x| Complex64::new(x[2], 0.0)).collect();
    forward.process_with_scratch(&mut spec, &mut scratch);
    let c0 = spec[0].re * inv_n;
    // θ̃ = Σ_{k≠0} c_k (e^{iks} − 1)/(ik); the Nyquist term vanishes at the nodes
    let mut offset = Complex64::default();
    for (k, c) in spec.iter_mut().enumerate() {
        let freq = signed(k, n);
        *c = if k == 0 || 2 * k == n {
            Complex64::default()
        } else {
            *c * inv_n / Complex64::new(0.0, freq)
        };
        offset += *c;
    }
    inverse.process_with_scratch(&mut spec, &mut scratch);
    // p = e^{iθ̃} (ξ_x + i ξ_y) at the nodes, then its coefficients P_k
    for (p, x) in spec.iter_mut().zip(samples) {
        let (s, c) = crate::scalar::sin_cos((*p - offset).re);
        *p = Complex64::new(c, s) * Complex64::new(x[0], x[1]);
    }
    forward.process_with_scratch(&mut spec, &mut scratch);
    // z(2π) = Σ P_k F(c₀ + k); the Nyquist coefficient stands for ½(e^{iNs/2} + e^{−iNs/2})
    let turn = crate::scalar::sin_cos(TAU * c0);
    let mut z = Complex64::default();
    for (k, p) in spec.iter().enumerate() {
        let freq = signed(k, n);
        let weight = if 2 * k == n {
            0.5 * (ramp(c0 + freq, turn) + ramp(c0 - freq, turn))
        } else {
            ramp(c0 + freq, turn)
        };
        z += *p * inv_n * weight;
    }
    let mean = samples.iter().fold(SVector::<f64, 3>::zeros(), |acc, x| acc + x) * inv_n;
    let theta = TAU * c0;
    ([z.re, z.im, theta], [TAU * mean[0], TAU * mean[1], theta])
}

/// The frequency of coefficient `k` of an `n`-point transform: `k` below `n/2`, `k − n` above
/// (`n/2` itself, the Nyquist frequency, as `n/2`).
fn signed(k: usize, n: usize) -> f64 {
    if 2 * k <= n { k as f64 } else { k as f64 - n as f64 }
}

/// `F(ε) = ∫₀^{2π} e^{iεs} ds = (e^{2πiε} − 1)/(iε)`, given `turn = (sin, cos)(2πc₀)` for the
/// `ε = c₀ + k` that differ from `c₀` by whole numbers: far from zero by the shared turn, near
/// zero from `ε` itself (`sin 2πε / ε` and `2 sin² πε / ε`, no cancellation), `2π` at zero.
fn ramp(eps: f64, turn: (f64, f64)) -> Complex64 {
    if eps.abs() >= 0.5 {
        Complex64::new(turn.0 / eps, (1.0 - turn.1) / eps)
    } else if eps == 0.0 {
        Complex64::new(TAU, 0.0)
    } else {
        let half = crate::scalar::sin_cos(0.5 * TAU * eps).0;
        Complex64::new(crate::scalar::sin_cos(TAU * eps).0 / eps, 2.0 * half * half / eps)
    }
}
