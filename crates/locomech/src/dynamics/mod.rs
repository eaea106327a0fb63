//! The Lagrange–d'Alembert engine for mechanical systems with Pfaffian constraints.
//!
//! A system supplies its mass matrix `M(q)`, potential `V(q)` and constraints `W(q) q̇ = 0`
//! (all generic over the scalar); the engine solves, at each state,
//!
//! ```text
//! M q̈ + c(q, q̇) + ∂V/∂q = Q(q, q̇) + Wᵀ λ        c = Ṁ q̇ − ∂_q(½ q̇ᵀ M q̇)
//! W q̈ + Ẇ q̇ = 0
//! ```
//!
//! for the accelerations `q̈` and multipliers `λ` (one LU solve of the KKT matrix); `Q` holds
//! the non-conservative generalized forces (viscous dampers), zero by default. Derivatives (`∂V/∂q`, `c`, `Ẇ q̇`) come from automatic differentiation unless a
//! system supplies closed forms.
//!
//! **Prescribed (servo) coordinates**: the last `NS` coordinates may follow a [`ServoLaw`]
//! instead of their equations of motion (an actuator applies whatever force that takes); their
//! accelerations `q̈_s = J q̈_f + γ` are substituted into the free coordinates' equations, so a
//! law that depends on the free coordinates (e.g. a platform that follows the robot's heading)
//! moves its acceleration terms to the left-hand side.
//!
//! Simulation state is `[q, q̇]`; after every accepted step the velocities are projected back
//! onto the constraints (`M`-orthogonally, servo velocities fixed), so constraint residuals stay
//! at round-off.

// Indexing cannot panic here: fixed-size vectors and matrices indexed below their const dimensions N, K, NS, D.
#![allow(clippy::indexing_slicing)]

pub mod kkt;
pub mod reduced;

use crate::Scalar;
use crate::ode::OdeSystem;
use nalgebra::{SMatrix, SVector};
use num_dual::{Dual64, DualSVec64};

/// Why the dynamics cannot be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DynamicsError {
    /// The KKT matrix is singular (dependent constraints or a degenerate mass matrix).
    #[error("the constrained equations of motion are singular at q = {q:?}")]
    Singular {
        /// The configuration.
        q: Vec<f64>,
    },
    /// A state is not finite.
    #[error("the state is not finite: {state:?}")]
    NonFinite {
        /// The state.
        state: Vec<f64>,
    },
}

/// A mechanical system on `N` coordinates with `K` Pfaffian constraints.
pub trait ConstrainedLagrangian<const N: usize, const K: usize>: Sync {
    /// The mass matrix `M(q)` (kinetic energy `½ q̇ᵀ M q̇`).
    fn mass_matrix<T: Scalar>(&self, q: &SVector<T, N>) -> SMatrix<T, N, N>;
    /// The potential energy.
    fn potential<T: Scalar>(&self, q: &SVector<T, N>) -> T;
    /// The constraint matrix `W(q)` (`W q̇ = 0`).
    fn constraints<T: Scalar>(&self, q: &SVector<T, N>) -> SMatrix<T, K, N>;

    /// `∂V/∂q` (automatic differentiation by default).
    fn potential_gradient(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        let qd: SVector<DualSVec64<N>, N> = SVector::from_fn(|i, _| DualSVec64::<N>::from_re(q[i]).derivative(i));
        let v = self.potential(&qd);
        v.eps.0.unwrap_or_else(SVector::zeros)
    }

    /// `c(q, q̇) = Ṁ q̇ − ∂_q(½ q̇ᵀ M q̇)` (automatic differentiation by default; zero when `M`
    /// is constant).
    fn velocity_terms(&self, q: &SVector<f64, N>, q_dot: &SVector<f64, N>) -> SVector<f64, N> {
        // Ṁ q̇: directional derivative of M along q̇
        let qe: SVector<Dual64, N> = SVector::from_fn(|i, _| Dual64::new(q[i], q_dot[i]));
        let m_dot = self.mass_matrix(&qe).map(|v| v.eps);
        // ∂_q(½ q̇ᵀ M q̇)
        let qg: SVector<DualSVec64<N>, N> = SVector::from_fn(|i, _| DualSVec64::<N>::from_re(q[i]).derivative(i));
        let mg = self.mass_matrix(&qg);
        let mut grad = SVector::<f64, N>::zeros();
        for r in 0..N {
            for c in 0..N {
                if let Some(e) = mg[(r, c)].eps.0 {
                    grad += e * (0.5 * q_dot[r] * q_dot[c]);
                }
            }
        }
        m_dot * q_dot - grad
    }

    /// `Ẇ q̇` (automatic differentiation by default).
    fn constraint_drift(&self, q: &SVector<f64, N>, q_dot: &SVector<f64, N>) -> SVector<f64, K> {
        let qe: SVector<Dual64, N> = SVector::from_fn(|i, _| Dual64::new(q[i], q_dot[i]));
        self.constraints(&qe).map(|v| v.eps) * q_dot
    }

    /// Non-conservative generalized forces `Q(q, q̇)` (dampers), `None` for a conservative
    /// system (the default). The energy then changes at the rate `Q · q̇` (plus the work of any
    /// servo).
    fn generalized_force(&self, _q: &SVector<f64, N>, _q_dot: &SVector<f64, N>) -> Option<SVector<f64, N>> {
        None
    }

    /// `(W(q), Ẇ q̇)` together (systems may share work between them).
    fn constraints_and_drift(
        &self,
        q: &SVector<f64, N>,
        q_dot: &SVector<f64, N>,
    ) -> (SMatrix<f64, K, N>, SVector<f64, K>) {
        (self.constraints(q), self.constraint_drift(q, q_dot))
    }

    /// Total energy `½ q̇ᵀ M q̇ + V`.
    fn energy(&self, q: &SVector<f64, N>, q_dot: &SVector<f64, N>) -> f64 {
        0.5 * q_dot.dot(&(self.mass_matrix(q) * q_dot)) + self.potential(q)
    }
}

/// A law for the last `NS` coordinates: `q̇_s` as a function of time and state, and
/// `q̈_s = J q̈ + γ` (`J` is `NS × N`, with zero columns on the servo coordinates).
pub trait ServoLaw<const N: usize, const NS: usize>: Sync {
    /// The prescribed servo velocities.
    fn velocities(&self, t: f64, q: &SVector<f64, N>, q_dot: &SVector<f64, N>) -> SVector<f64, NS>;
    /// `(J, γ)` with `q̈_s = J q̈ + γ`.
    fn accelerations(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        q_dot: &SVector<f64, N>,
    ) -> (SMatrix<f64, NS, N>, SVector<f64, NS>);
    /// The servo positions when the law prescribes them (position-level laws), else `None`.
    fn positions(&self, t: f64, q: &SVector<f64, N>) -> Option<SVector<f64, NS>>;
    /// Velocities and `(J, γ)` together (laws may share work between them); `q_dot` holds the
    /// free velocities.
    fn motion(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        q_dot: &SVector<f64, N>,
    ) -> (SVector<f64, NS>, SMatrix<f64, NS, N>, SVector<f64, NS>) {
        let v = self.velocities(t, q, q_dot);
        let (j, g) = self.accelerations(t, q, q_dot);
        (v, j, g)
    }
}

/// No servo coordinates.
#[derive(Debug, Clone, Copy, Default)]
pub struct Free;

impl<const N: usize> ServoLaw<N, 0> for Free {
    fn velocities(&self, _t: f64, _q: &SVector<f64, N>, _q_dot: &SVector<f64, N>) -> SVector<f64, 0> {
        SVector::zeros()
    }
    fn accelerations(
        &self,
        _t: f64,
        _q: &SVector<f64, N>,
        _q_dot: &SVector<f64, N>,
    ) -> (SMatrix<f64, 0, N>, SVector<f64, 0>) {
        (SMatrix::zeros(), SVector::zeros())
    }
    fn positions(&self, _t: f64, _q: &SVector<f64, N>) -> Option<SVector<f64, 0>> {
        None
    }
}

/// Accelerations, multipliers (and servo forces) at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accelerations<const N: usize, const K: usize> {
    /// `q̈`.
    pub q_ddot: SVector<f64, N>,
    /// `λ` (constraint forces `Wᵀ λ`).
    pub lambda: SVector<f64, K>,
}

/// A mechanical system with a servo law, ready to integrate. `D = N − NS + K` and `S = 2N` are
/// the sizes of the reduced KKT system (servo accelerations eliminated) and of the state
/// (checked at compile time).
pub struct Dynamics<'a, Sys, L, const N: usize, const K: usize, const NS: usize, const D: usize> {
    sys: &'a Sys,
    law: &'a L,
}

impl<'a, Sys, L, const N: usize, const K: usize, const NS: usize, const D: usize> Dynamics<'a, Sys, L, N, K, NS, D>
where
    Sys: ConstrainedLagrangian<N, K>,
    L: ServoLaw<N, NS>,
{
    /// Couples a system with a servo law (use [`Free`] for none).
    pub fn new(sys: &'a Sys, law: &'a L) -> Self {
        const { assert!(NS <= N, "more servo coordinates than coordinates") };
        const { assert!(D + NS == N + K, "D must be N − NS + K") };
        Self { sys, law }
    }

    /// The system.
    pub fn system(&self) -> &Sys {
        self.sys
    }

    /// The servo law.
    pub fn law(&self) -> &L {
        self.law
    }

    /// The full velocity: servo entries from the law.
    pub fn velocities(&self, t: f64, q: &SVector<f64, N>, q_dot: &SVector<f64, N>) -> SVector<f64, N> {
        let mut v = *q_dot;
        if NS > 0 {
            let vs = self.law.velocities(t, q, q_dot);
            for i in 0..NS {
                v[N - NS + i] = vs[i];
            }
        }
        v
    }

    /// Solves the reduced KKT system. With `q̈_s = J_f q̈_f + γ` substituted, the free
    /// dynamics rows and the constraint rows read
    /// `(M_ff + M_fs J_f) q̈_f − W_fᵀ λ = b_f − M_fs γ`, `(W_f + W_s J_f) q̈_f = c − W_s γ`.
    fn solve(
        &self,
        q: &SVector<f64, N>,
        m: &SMatrix<f64, N, N>,
        w: &SMatrix<f64, K, N>,
        rhs_dyn: &SVector<f64, N>,
        servo: &(SMatrix<f64, NS, N>, SVector<f64, NS>),
        rhs_con: &SVector<f64, K>,
    ) -> Result<SVector<f64, D>, DynamicsError> {
        let nf = N - NS;
        let (j, g) = servo;
        let mut a = [[0.0; D]; D];
        let mut b = [0.0; D];
        for r in 0..nf {
            for c in 0..nf {
                let mut v = m[(r, c)];
                for s in 0..NS {
                    v += m[(r, nf + s)] * j[(s, c)];
                }
                a[r][c] = v;
            }
            for k in 0..K {
                a[r][nf + k] = -w[(k, r)];
            }
            let mut rhs = rhs_dyn[r];
            for s in 0..NS {
                rhs -= m[(r, nf + s)] * g[s];
            }
            b[r] = rhs;
        }
        for k in 0..K {
            for c in 0..nf {
                let mut v = w[(k, c)];
                for s in 0..NS {
                    v += w[(k, nf + s)] * j[(s, c)];
                }
                a[nf + k][c] = v;
            }
            let mut rhs = rhs_con[k];
            for s in 0..NS {
                rhs -= w[(k, nf + s)] * g[s];
            }
            b[nf + k] = rhs;
        }
        kkt::solve_rows(a, b)
            .map(SVector::from)
            .ok_or_else(|| DynamicsError::Singular {
                q: q.iter().copied().collect(),
            })
    }

    fn check_finite(q: &SVector<f64, N>, q_dot: &SVector<f64, N>) -> Result<(), DynamicsError> {
        if q.iter().chain(q_dot.iter()).any(|v| !v.is_finite()) {
            return Err(DynamicsError::NonFinite {
                state: q.iter().chain(q_dot.iter()).copied().collect(),
            });
        }
        Ok(())
    }

    /// The full velocity and the accelerations and multipliers at `(t, q, q̇)` (servo
    /// velocities taken from the law).
    ///
    /// # Errors
    /// [`DynamicsError`] for a non-finite state or a singular KKT system.
    pub fn evaluate(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        q_dot: &SVector<f64, N>,
    ) -> Result<(SVector<f64, N>, Accelerations<N, K>), DynamicsError> {
        Self::check_finite(q, q_dot)?;
        let mut v = *q_dot;
        let servo = if NS > 0 {
            let (vs, j, g) = self.law.motion(t, q, q_dot);
            for i in 0..NS {
                v[N - NS + i] = vs[i];
            }
            (j, g)
        } else {
            (SMatrix::zeros(), SVector::zeros())
        };
        let m = self.sys.mass_matrix(q);
        let (w, drift) = self.sys.constraints_and_drift(q, &v);
        let mut rhs_dyn = -(self.sys.velocity_terms(q, &v) + self.sys.potential_gradient(q));
        if let Some(force) = self.sys.generalized_force(q, &v) {
            rhs_dyn += force;
        }
        let x = self.solve(q, &m, &w, &rhs_dyn, &servo, &(-drift))?;
        let nf = N - NS;
        let mut q_ddot = SVector::<f64, N>::zeros();
        for i in 0..nf {
            q_ddot[i] = x[i];
        }
        for s in 0..NS {
            let mut acc = servo.1[s];
            for c in 0..nf {
                acc += servo.0[(s, c)] * x[c];
            }
            q_ddot[nf + s] = acc;
        }
        Ok((
            v,
            Accelerations {
                q_ddot,
                lambda: SVector::from_fn(|k, _| x[nf + k]),
            },
        ))
    }

    /// `q̈` and `λ` at time `t` and state `(q, q̇)` (servo velocities taken from the law).
    ///
    /// # Errors
    /// [`DynamicsError`] for a non-finite state or a singular KKT system.
    pub fn accelerations(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        q_dot: &SVector<f64, N>,
    ) -> Result<Accelerations<N, K>, DynamicsError> {
        Ok(self.evaluate(t, q, q_dot)?.1)
    }

    /// The velocity closest to `q̇` (in the kinetic metric, servo velocities fixed) that
    /// satisfies the constraints.
    ///
    /// # Errors
    /// [`DynamicsError`] for a non-finite state or a singular KKT system.
    pub fn project_velocity(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        q_dot: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, DynamicsError> {
        Self::check_finite(q, q_dot)?;
        let v = self.velocities(t, q, q_dot);
        let w = self.sys.constraints(q);
        let residual = w * v;
        if residual.iter().all(|r| *r == 0.0) {
            return Ok(v);
        }
        let m = self.sys.mass_matrix(q);
        let zero_servo = (SMatrix::<f64, NS, N>::zeros(), SVector::<f64, NS>::zeros());
        let x = self.solve(q, &m, &w, &SVector::zeros(), &zero_servo, &(-residual))?;
        let mut out = v;
        for i in 0..N - NS {
            out[i] += x[i];
        }
        Ok(out)
    }
}

/// Splits a state `[q, q̇]` of size `S = 2N` (checked at compile time).
///
/// ```
/// let (q, v) = locomech::dynamics::split::<2, 4>(&[1.0, 2.0, 3.0, 4.0]);
/// assert_eq!((q[1], v[0]), (2.0, 3.0));
/// ```
///
/// A state of the wrong size does not compile:
///
/// ```compile_fail
/// let _ = locomech::dynamics::split::<3, 4>(&[1.0, 2.0, 3.0, 4.0]);
/// ```
pub fn split<const N: usize, const S: usize>(y: &[f64; S]) -> (SVector<f64, N>, SVector<f64, N>) {
    const { assert!(S == 2 * N, "the state is [q, q̇]: S must be 2N") };
    (SVector::from_fn(|i, _| y[i]), SVector::from_fn(|i, _| y[N + i]))
}

impl<Sys, L, const N: usize, const K: usize, const NS: usize, const D: usize, const S: usize> OdeSystem<S>
    for Dynamics<'_, Sys, L, N, K, NS, D>
where
    Sys: ConstrainedLagrangian<N, K>,
    L: ServoLaw<N, NS>,
{
    type Error = DynamicsError;

    /// `d/dt [q, q̇] = [q̇ (servo entries from the law), q̈]`.
    fn rhs(&self, t: f64, y: &[f64; S], dy: &mut [f64; S]) -> Result<(), DynamicsError> {
        const { assert!(S == 2 * N, "the state is [q, q̇]") };
        let (q, qd) = split::<N, S>(y);
        let (v, acc) = self.evaluate(t, &q, &qd)?;
        for i in 0..N {
            dy[i] = v[i];
            dy[N + i] = acc.q_ddot[i];
        }
        Ok(())
    }

    fn project(&self, t: f64, y: &mut [f64; S]) -> Result<bool, DynamicsError> {
        let (q, qd) = split::<N, S>(y);
        let v = self.project_velocity(t, &q, &qd)?;
        let mut changed = false;
        for i in 0..N {
            if y[N + i] != v[i] {
                y[N + i] = v[i];
                changed = true;
            }
        }
        Ok(changed)
    }
}
