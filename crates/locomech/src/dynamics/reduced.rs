//! The equations of motion in quasi-velocities adapted to the constraints (Boltzmann–Hamel
//! form): no multipliers, no projection, a smaller state.
//!
//! A system that knows a basis `E(q)` (`N × NV`, full column rank) of its admissible
//! velocities — `W(q) E(q) = 0`, zero rows on the servo coordinates — writes every admissible
//! free velocity as `q̇ = E ν`. With the servo accelerations `q̈_s = J q̈ + γ` substituted,
//!
//! ```text
//! q̈ = F ν̇ + f₀,      F = E + Σ J E,      f₀ = Ė ν + Σ (J Ė ν + γ)
//! ```
//!
//! (`Σ` embeds the servo rows), and projecting the Lagrange–d'Alembert equations
//! `M q̈ = b + Wᵀ λ + Σ τ` on the admissible directions (`Eᵀ Wᵀ = 0`, `Eᵀ Σ = 0`) removes both the
//! constraint forces and the servo forces:
//!
//! ```text
//! (Eᵀ M F) ν̇ = Eᵀ (b − M f₀),      b = Q − c(q, q̇) − ∂V/∂q.
//! ```
//!
//! `Ė ν` is the directional derivative of the basis along `q̇`, from dual numbers unless the
//! system gives it in closed form ([`QuasiVelocities::basis_rate`]); everything
//! else comes from the system's [`ConstrainedLagrangian`] and the [`ServoLaw`]. The state is
//! `[q, ν]` (`S = N + NV`), so the constraints hold exactly by construction. For the beanie
//! family, written in the bodies' own frames, `Eᵀ M E` is constant; the servo makes `Eᵀ M F`
//! depend on time and heading, so the small `NV × NV` system is solved at every evaluation.
//! The full KKT path ([`super::Dynamics`]) is the reference this one is tested against.

// Indexing cannot panic here: fixed-size vectors and matrices indexed below N, NS and NV.
#![allow(clippy::indexing_slicing)]

use super::{ConstrainedLagrangian, DynamicsError, ServoLaw, kkt};
use crate::Scalar;
use crate::ode::OdeSystem;
use nalgebra::{SMatrix, SVector};
use num_dual::Dual64;

/// A basis of a system's admissible velocities: quasi-velocities `ν` with `q̇ = E(q) ν`.
pub trait QuasiVelocities<const N: usize, const K: usize, const NV: usize>: ConstrainedLagrangian<N, K> {
    /// `E(q)` (`N × NV`): full column rank, `W(q) E(q) = 0`, and zero rows on the coordinates a
    /// servo law prescribes.
    fn basis<T: Scalar>(&self, q: &SVector<T, N>) -> SMatrix<T, N, NV>;

    /// `Ė`, the basis differentiated along `q̇` at `q`, where `e` is [`Self::basis`] at `q`.
    /// By default from dual numbers; a system that knows `Ė` in closed form (usually from the
    /// entries of `e`, without new trigonometry) overrides it.
    fn basis_rate(&self, q: &SVector<f64, N>, q_dot: &SVector<f64, N>, e: &SMatrix<f64, N, NV>) -> SMatrix<f64, N, NV> {
        let _ = e;
        let qe: SVector<Dual64, N> = SVector::from_fn(|i, _| Dual64::new(q[i], q_dot[i]));
        self.basis(&qe).map(|x| x.eps)
    }

    /// `Eᵀ M(q)` (`NV × N`), where `e` is [`Self::basis`] at `q`: the momenta conjugate to the
    /// quasi-velocities as a map on `q̇`. By default the product; a system whose mass matrix is
    /// sparse writes it out.
    fn basis_momentum_map(&self, q: &SVector<f64, N>, e: &SMatrix<f64, N, NV>) -> SMatrix<f64, NV, N> {
        e.transpose() * self.mass_matrix(q)
    }
}

/// A system in quasi-velocities with a servo law on its last `NS` coordinates, ready to
/// integrate on the state `[q, ν]` of size `S = N + NV`.
pub struct Reduced<'a, Sys, L, const N: usize, const K: usize, const NS: usize, const NV: usize> {
    sys: &'a Sys,
    law: &'a L,
}

impl<'a, Sys, L, const N: usize, const K: usize, const NS: usize, const NV: usize> Reduced<'a, Sys, L, N, K, NS, NV>
where
    Sys: QuasiVelocities<N, K, NV>,
    L: ServoLaw<N, NS>,
{
    /// Couples a system with a servo law (use [`super::Free`] for none).
    pub fn new(sys: &'a Sys, law: &'a L) -> Self {
        const { assert!(NS <= N, "more servo coordinates than coordinates") };
        const { assert!(NV + NS <= N, "more quasi-velocities than free coordinates") };
        Self { sys, law }
    }

    /// The servo law.
    pub fn law(&self) -> &L {
        self.law
    }

    /// The full velocity `q̇ = E ν` with the servo entries from the law.
    pub fn velocities(&self, t: f64, q: &SVector<f64, N>, nu: &SVector<f64, NV>) -> SVector<f64, N> {
        let mut v = self.sys.basis(q) * nu;
        if NS > 0 {
            let vs = self.law.velocities(t, q, &v);
            for i in 0..NS {
                v[N - NS + i] = vs[i];
            }
        }
        v
    }

    /// The quasi-velocities of an admissible free velocity `q̇` (least squares on the basis;
    /// exact when `W q̇ = 0`; servo entries are ignored).
    ///
    /// # Errors
    /// [`DynamicsError`] for a non-finite state or a basis that is not of full rank.
    pub fn quasi_velocities(
        &self,
        q: &SVector<f64, N>,
        q_dot: &SVector<f64, N>,
    ) -> Result<SVector<f64, NV>, DynamicsError> {
        if q.iter().chain(q_dot.iter()).any(|v| !v.is_finite()) {
            return Err(DynamicsError::NonFinite {
                state: q.iter().chain(q_dot.iter()).copied().collect(),
            });
        }
        let e = self.sys.basis(q);
        let mut free = *q_dot;
        for i in 0..NS {
            free[N - NS + i] = 0.0;
        }
        (e.transpose() * e)
            .cholesky()
            .map(|c| c.solve(&(e.transpose() * free)))
            .ok_or_else(|| DynamicsError::Singular {
                q: q.iter().copied().collect(),
            })
    }

    /// `(q̇, ν̇)` at time `t` and state `(q, ν)`.
    ///
    /// # Errors
    /// [`DynamicsError`] for a non-finite state or a singular reduced mass matrix.
    pub fn evaluate(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        nu: &SVector<f64, NV>,
    ) -> Result<(SVector<f64, N>, SVector<f64, NV>), DynamicsError> {
        if q.iter().chain(nu.iter()).any(|v| !v.is_finite()) {
            return Err(DynamicsError::NonFinite {
                state: q.iter().chain(nu.iter()).copied().collect(),
            });
        }
        let e = self.sys.basis(q);
        let mut v = e * nu;
        let (j, g) = if NS > 0 {
            let (vs, j, g) = self.law.motion(t, q, &v);
            for i in 0..NS {
                v[N - NS + i] = vs[i];
            }
            (j, g)
        } else {
            (SMatrix::<f64, NS, N>::zeros(), SVector::<f64, NS>::zeros())
        };
        // Ė ν: the basis differentiated along q̇
        let edot_nu = self.sys.basis_rate(q, &v, &e) * nu;
        let mut b = -(self.sys.velocity_terms(q, &v) + self.sys.potential_gradient(q));
        if let Some(force) = self.sys.generalized_force(q, &v) {
            b += force;
        }
        // F = E + Σ J E and f₀ = Ė ν + Σ (J Ė ν + γ)
        let mut f = e;
        let mut f0 = edot_nu;
        if NS > 0 {
            let je = j * e;
            let j_edot = j * edot_nu;
            for s in 0..NS {
                for c in 0..NV {
                    f[(N - NS + s, c)] += je[(s, c)];
                }
                f0[N - NS + s] += j_edot[s] + g[s];
            }
        }
        let etm = self.sys.basis_momentum_map(q, &e);
        let lhs = etm * f;
        let rhs = e.transpose() * b - etm * f0;
        let singular = || DynamicsError::Singular {
            q: q.iter().copied().collect(),
        };
        // one quasi-velocity per degree of freedom of a beanie: the 3 × 3 closed form
        if NV == 3 {
            let a = SMatrix::<f64, 3, 3>::from_fn(|r, c| lhs[(r, c)]);
            let x = kkt::solve3(&a, &SVector::<f64, 3>::from_fn(|r, _| rhs[r])).ok_or_else(singular)?;
            return Ok((v, SVector::from_fn(|r, _| x[r])));
        }
        let a: [[f64; NV]; NV] = std::array::from_fn(|r| std::array::from_fn(|c| lhs[(r, c)]));
        let nu_dot = kkt::solve_rows(a, rhs.into()).ok_or_else(singular)?;
        Ok((v, SVector::from(nu_dot)))
    }
}

/// A [`Reduced`] system whose equations do not depend on some of its coordinates (ignorable,
/// or cyclic, coordinates: a robot's position and heading under a symmetry that the servo law
/// respects, a driven platform's position), integrated on the others alone.
///
/// The state is `[q_r, ν]` (`S = NR + NV`), `q_r` the `NR` coordinates in `keep`; the ignored
/// ones stay at their values in `base` (for a symmetry, the group's identity). Every
/// evaluation is [`Reduced::evaluate`] at that configuration, so the equations are the
/// engine's. That the ignored coordinates really are ignorable is the caller's claim, about
/// the system and the law together; a test must check it, since a law that breaks the symmetry
/// (e.g. a platform shaken along a fixed axis) makes the equations depend on the heading.
pub struct Ignoring<'a, Sys, L, const N: usize, const K: usize, const NS: usize, const NV: usize, const NR: usize> {
    reduced: Reduced<'a, Sys, L, N, K, NS, NV>,
    base: SVector<f64, N>,
    keep: [usize; NR],
}

impl<'a, Sys, L, const N: usize, const K: usize, const NS: usize, const NV: usize, const NR: usize>
    Ignoring<'a, Sys, L, N, K, NS, NV, NR>
where
    Sys: QuasiVelocities<N, K, NV>,
    L: ServoLaw<N, NS>,
{
    /// Integrates `reduced` on the coordinates `keep` (increasing, below `N`, no servo
    /// coordinate), the others held at `base`; `None` for indices that break these rules.
    pub fn new(reduced: Reduced<'a, Sys, L, N, K, NS, NV>, base: SVector<f64, N>, keep: [usize; NR]) -> Option<Self> {
        let ordered = keep.windows(2).all(|w| w[0] < w[1]);
        let free = keep.iter().all(|&i| i < N - NS);
        (ordered && free && base.iter().all(|v| v.is_finite())).then_some(Self { reduced, base, keep })
    }

    /// The system in quasi-velocities.
    pub fn reduced(&self) -> &Reduced<'a, Sys, L, N, K, NS, NV> {
        &self.reduced
    }

    /// The full configuration of the reduced coordinates `q_r`: `base` with `q_r` in place.
    pub fn configuration(&self, q_r: &[f64; NR]) -> SVector<f64, N> {
        let mut q = self.base;
        for (&i, &v) in self.keep.iter().zip(q_r) {
            q[i] = v;
        }
        q
    }

    /// `(q̇, ν̇)` at the configuration of `q_r`: [`Reduced::evaluate`] there.
    ///
    /// # Errors
    /// As [`Reduced::evaluate`].
    pub fn evaluate(
        &self,
        t: f64,
        q_r: &[f64; NR],
        nu: &SVector<f64, NV>,
    ) -> Result<(SVector<f64, N>, SVector<f64, NV>), DynamicsError> {
        self.reduced.evaluate(t, &self.configuration(q_r), nu)
    }

    /// The state `[q_r, ν]` of a configuration and its quasi-velocities.
    pub fn state<const S: usize>(&self, q: &SVector<f64, N>, nu: &SVector<f64, NV>) -> [f64; S] {
        const { assert!(S == NR + NV, "the state is [q_r, ν]: S must be NR + NV") };
        let mut y = [0.0; S];
        for (r, &i) in self.keep.iter().enumerate() {
            y[r] = q[i];
        }
        for i in 0..NV {
            y[NR + i] = nu[i];
        }
        y
    }

    /// Splits a state `[q_r, ν]`.
    pub fn split<const S: usize>(y: &[f64; S]) -> ([f64; NR], SVector<f64, NV>) {
        const { assert!(S == NR + NV, "the state is [q_r, ν]: S must be NR + NV") };
        (std::array::from_fn(|i| y[i]), SVector::from_fn(|i, _| y[NR + i]))
    }
}

impl<Sys, L, const N: usize, const K: usize, const NS: usize, const NV: usize, const NR: usize, const S: usize>
    OdeSystem<S> for Ignoring<'_, Sys, L, N, K, NS, NV, NR>
where
    Sys: QuasiVelocities<N, K, NV>,
    L: ServoLaw<N, NS>,
{
    type Error = DynamicsError;

    /// `d/dt [q_r, ν] = [(E ν)_r, ν̇]`.
    fn rhs(&self, t: f64, y: &[f64; S], dy: &mut [f64; S]) -> Result<(), DynamicsError> {
        let (q_r, nu) = Self::split(y);
        let (v, nu_dot) = self.evaluate(t, &q_r, &nu)?;
        for (r, &i) in self.keep.iter().enumerate() {
            dy[r] = v[i];
        }
        for i in 0..NV {
            dy[NR + i] = nu_dot[i];
        }
        Ok(())
    }
}

/// Splits a reduced state `[q, ν]` of size `S = N + NV` (checked at compile time).
pub fn split<const N: usize, const NV: usize, const S: usize>(y: &[f64; S]) -> (SVector<f64, N>, SVector<f64, NV>) {
    const { assert!(S == N + NV, "the reduced state is [q, ν]: S must be N + NV") };
    (SVector::from_fn(|i, _| y[i]), SVector::from_fn(|i, _| y[N + i]))
}

impl<Sys, L, const N: usize, const K: usize, const NS: usize, const NV: usize, const S: usize> OdeSystem<S>
    for Reduced<'_, Sys, L, N, K, NS, NV>
where
    Sys: QuasiVelocities<N, K, NV>,
    L: ServoLaw<N, NS>,
{
    type Error = DynamicsError;

    /// `d/dt [q, ν] = [E ν (servo entries from the law), ν̇]`.
    fn rhs(&self, t: f64, y: &[f64; S], dy: &mut [f64; S]) -> Result<(), DynamicsError> {
        let (q, nu) = split::<N, NV, S>(y);
        let (v, nu_dot) = self.evaluate(t, &q, &nu)?;
        for i in 0..N {
            dy[i] = v[i];
        }
        for i in 0..NV {
            dy[N + i] = nu_dot[i];
        }
        Ok(())
    }
}
