//! Periodic orbits of time-periodic systems by shooting, and their Floquet multipliers.
//!
//! For `ẏ = f(t, y)` with `f(t + T, ·) = f(t, ·)`, a periodic orbit is a fixed point of the
//! period map `P(y₀) = y(t₀ + T)`. Its derivative, the monodromy matrix `M = ∂P/∂y₀`, comes
//! from the variational equations `Φ̇ = ∂f/∂y (t, y(t)) Φ`, `Φ(t₀) = I`, integrated with the
//! orbit under the same error control (the Jacobian by central differences of `f`). Newton's
//! method on `P(y) − y = 0` with the Jacobian `M − I` finds the orbit; the eigenvalues of `M`
//! are its Floquet multipliers: the orbit is asymptotically stable when all lie inside the unit
//! circle, and a real multiplier crossing `−1` is a period doubling.

// Indexing cannot panic here: fixed sizes N and S = N (N + 1), tied by a compile-time check.
#![allow(clippy::indexing_slicing)]

use crate::ode::{NoObserver, OdeError, OdeOptions, OdeSystem, integrate};
use nalgebra::{DMatrix, DVector};

/// Why an orbit was not found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FloquetError<E> {
    /// The request is unusable.
    #[error("invalid request: {reason}")]
    Invalid {
        /// What is wrong.
        reason: String,
    },
    /// Newton's iteration did not reach a periodic orbit.
    #[error(
        "no periodic orbit found: after {iterations} Newton steps |P(y) − y| is {residual:e} (relative), above the tolerance {tolerance:e}"
    )]
    NotConverged {
        /// Steps taken.
        iterations: usize,
        /// The last relative residual.
        residual: f64,
        /// The tolerance asked for.
        tolerance: f64,
    },
    /// `M − I` is singular: a multiplier equal to one (a family of orbits, or a bifurcation).
    #[error("the shooting Jacobian M − I is singular (a Floquet multiplier equals 1)")]
    Singular,
    /// The integration failed.
    #[error("the integration failed")]
    Integration(#[from] OdeError<E>),
}

/// A system with its variational equations: the state `[y, Φ]` (`Φ` column by column).
struct Variational<'a, Sys, const N: usize> {
    sys: &'a Sys,
}

impl<Sys: OdeSystem<N>, const N: usize> Variational<'_, Sys, N> {
    /// `∂f/∂y` by central differences, steps relative to each component's size.
    fn jacobian(&self, t: f64, y: &[f64; N]) -> Result<[[f64; N]; N], Sys::Error> {
        let mut j = [[0.0; N]; N];
        for c in 0..N {
            let h = 1e-6 * y[c].abs().max(1.0);
            let (mut yp, mut ym) = (*y, *y);
            yp[c] += h;
            ym[c] -= h;
            let (mut fp, mut fm) = ([0.0; N], [0.0; N]);
            self.sys.rhs(t, &yp, &mut fp)?;
            self.sys.rhs(t, &ym, &mut fm)?;
            for r in 0..N {
                j[r][c] = (fp[r] - fm[r]) / (yp[c] - ym[c]);
            }
        }
        Ok(j)
    }
}

impl<Sys: OdeSystem<N>, const N: usize, const S: usize> OdeSystem<S> for Variational<'_, Sys, N> {
    type Error = Sys::Error;

    fn rhs(&self, t: f64, state: &[f64; S], d: &mut [f64; S]) -> Result<(), Sys::Error> {
        const { assert!(S == N * (N + 1), "the variational state is [y, Φ]: S must be N (N + 1)") };
        let y: [f64; N] = std::array::from_fn(|i| state[i]);
        let mut f = [0.0; N];
        self.sys.rhs(t, &y, &mut f)?;
        d[..N].copy_from_slice(&f);
        let j = self.jacobian(t, &y)?;
        for c in 0..N {
            for r in 0..N {
                d[N + c * N + r] = (0..N).map(|k| j[r][k] * state[N + c * N + k]).sum();
            }
        }
        Ok(())
    }
}

/// The state one period on and the monodromy matrix.
pub type PeriodMap<const N: usize> = ([f64; N], DMatrix<f64>);

/// The end of one period from `y0` and the monodromy matrix there.
///
/// `S` must be `N (N + 1)` (checked at compile time).
///
/// # Errors
/// [`FloquetError`] for a non-positive or non-finite period, or a failed integration.
pub fn period_map<Sys: OdeSystem<N>, const N: usize, const S: usize>(
    sys: &Sys,
    t0: f64,
    y0: &[f64; N],
    period: f64,
    ode: &OdeOptions,
) -> Result<PeriodMap<N>, FloquetError<Sys::Error>> {
    if !(period > 0.0 && period.is_finite() && t0.is_finite()) {
        return Err(FloquetError::Invalid {
            reason: format!("the period must be positive and finite, got {period:?} (from t0 = {t0:?})"),
        });
    }
    let mut state = [0.0; S];
    state[..N].copy_from_slice(y0);
    for i in 0..N {
        state[N + i * N + i] = 1.0;
    }
    let sol = integrate(&Variational { sys }, t0, state, t0 + period, ode, &mut NoObserver)?;
    let end = std::array::from_fn(|i| sol.y[i]);
    let m = DMatrix::from_fn(N, N, |r, c| sol.y[N + c * N + r]);
    Ok((end, m))
}

/// A periodic orbit and its stability.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PeriodicOrbit<const N: usize> {
    /// The state on the orbit at `t0`.
    #[cfg_attr(feature = "serde", serde(with = "serde_arrays"))]
    pub initial: [f64; N],
    /// The period.
    pub period: f64,
    /// `|P(y) − y|` relative to `max(1, |y|)` at the orbit (on an unstable orbit, the
    /// integration error amplified by the multipliers).
    pub residual: f64,
    /// Newton steps taken.
    pub iterations: usize,
    /// The monodromy matrix, rows.
    pub monodromy: Vec<Vec<f64>>,
    /// The Floquet multipliers `[re, im]`, by decreasing modulus.
    pub multipliers: Vec<[f64; 2]>,
    /// The largest modulus.
    pub spectral_radius: f64,
    /// All multipliers strictly inside the unit circle (by more than `1e-8`).
    pub stable: bool,
    /// A real multiplier within `1e-3` of `−1` (a period doubling).
    pub period_doubling: bool,
}

#[cfg(feature = "serde")]
mod serde_arrays {
    pub fn serialize<S: serde::Serializer, const N: usize>(v: &[f64; N], s: S) -> Result<S::Ok, S::Error> {
        serde::Serialize::serialize(v.as_slice(), s)
    }
}

/// The multipliers of a monodromy matrix, by decreasing modulus.
pub fn multipliers(m: &DMatrix<f64>) -> Vec<[f64; 2]> {
    let mut z: Vec<[f64; 2]> = m.complex_eigenvalues().iter().map(|z| [z.re, z.im]).collect();
    z.sort_by(|a, b| {
        b[0].hypot(b[1])
            .total_cmp(&a[0].hypot(a[1]))
            .then(b[1].total_cmp(&a[1]))
    });
    z
}

/// Finds the periodic orbit of period `period` near `guess` by Newton shooting, until
/// `|P(y) − y| ≤ tolerance · max(1, |y|)` or, after a step, the step itself is that small (on
/// an unstable orbit the residual carries the integration error times the multipliers; the
/// reported residual says how large it is).
///
/// `S` must be `N (N + 1)` (checked at compile time).
///
/// # Errors
/// [`FloquetError::NotConverged`] (with the residual) when `max_iterations` steps do not reach
/// the tolerance, [`FloquetError::Singular`] for a multiplier equal to one, or a failed
/// integration.
pub fn shoot<Sys: OdeSystem<N>, const N: usize, const S: usize>(
    sys: &Sys,
    t0: f64,
    guess: &[f64; N],
    period: f64,
    ode: &OdeOptions,
    tolerance: f64,
    max_iterations: usize,
) -> Result<PeriodicOrbit<N>, FloquetError<Sys::Error>> {
    if !(tolerance > 0.0 && tolerance.is_finite()) {
        return Err(FloquetError::Invalid {
            reason: format!("the tolerance must be positive and finite, got {tolerance:?}"),
        });
    }
    if guess.iter().any(|v| !v.is_finite()) {
        return Err(FloquetError::Invalid {
            reason: "the initial guess is not finite".into(),
        });
    }
    let mut y = *guess;
    let mut residual = f64::INFINITY;
    // the last Newton step, relative: on an unstable orbit the residual carries the
    // integration error amplified by the multipliers, while the step still measures how far
    // the orbit is
    let mut last_step = f64::INFINITY;
    for iteration in 0..=max_iterations {
        let (end, m) = period_map::<Sys, N, S>(sys, t0, &y, period, ode)?;
        let r = DVector::from_fn(N, |i, _| end[i] - y[i]);
        let size = y.iter().fold(1.0_f64, |s, v| s.max(v.abs()));
        residual = r.amax() / size;
        if residual <= tolerance || last_step <= tolerance {
            let multipliers = multipliers(&m);
            let spectral_radius = multipliers.first().map_or(0.0, |z| z[0].hypot(z[1]));
            return Ok(PeriodicOrbit {
                initial: y,
                period,
                residual,
                iterations: iteration,
                monodromy: (0..N).map(|i| (0..N).map(|j| m[(i, j)]).collect()).collect(),
                period_doubling: multipliers
                    .iter()
                    .any(|z| z[1].abs() < 1e-9 && (z[0] + 1.0).abs() < 1e-3),
                stable: spectral_radius < 1.0 - 1e-8,
                spectral_radius,
                multipliers,
            });
        }
        if iteration == max_iterations {
            break;
        }
        let jac = m - DMatrix::identity(N, N);
        let step = jac.lu().solve(&(-r)).ok_or(FloquetError::Singular)?;
        if step.iter().any(|v| !v.is_finite()) {
            return Err(FloquetError::Singular);
        }
        for i in 0..N {
            y[i] += step[i];
        }
        last_step = step.amax() / y.iter().fold(1.0_f64, |s, v| s.max(v.abs()));
    }
    Err(FloquetError::NotConverged {
        iterations: max_iterations,
        residual,
        tolerance,
    })
}
