//! Connections of kinematic systems from their reduced Pfaffian constraints.
//!
//! A kinematic system on `SE(2) × B` whose constraints have as many independent rows as fiber
//! dimensions can be written `ω_ξ(b) ξ + ω_b(b) ḃ = 0` with `ω_ξ` square; then
//! `ξ = −ω_ξ⁻¹ ω_b ḃ`, so `A = ω_ξ⁻¹ ω_b`. Where `ω_ξ` loses rank the constraints no longer
//! determine `ξ`: those shapes are reported as [`ConnectionError::SingularShape`].
//!
//! **Units.** A system states its constraints in units of its own length scale `L`
//! ([`PfaffianSystem::length_scale`]): `ω_ξ` acts on `(ξx/L, ξy/L, ξθ)`, so every entry is
//! dimensionless and the singularity test does not depend on the robot's size. The engine
//! restores the units (`A_lin = L Â_lin`): a robot `10⁻¹⁵⁰` or `10¹⁵⁰` times the paper's size
//! has exactly the paper's singular set and a connection scaled by `L`.

// Indexing cannot panic here: fixed 3×3 and 3×NB matrices indexed below their const dimensions.
#![allow(clippy::indexing_slicing)]

use super::{ConnectionError, Jacobian, LocalConnection, check_finite};
use crate::Scalar;
use nalgebra::{SMatrix, SVector};
use num_dual::DualSVec64;

/// Shapes whose normalised determinant `|det ω_ξ| / ∏‖rows‖` is below this are singular.
pub const SINGULAR_TOLERANCE: f64 = 1e-12;

/// A kinematic system given by its reduced Pfaffian constraints on an SE(2) fiber.
pub trait PfaffianSystem<const NB: usize>: Sync {
    /// `(ω_ξ(b), ω_b(b))`, one row per constraint, with lengths in units of
    /// [`Self::length_scale`].
    fn pfaffian<T: Scalar>(&self, b: &SVector<T, NB>) -> (SMatrix<T, 3, 3>, SMatrix<T, 3, NB>);

    /// The length `L` in whose units [`Self::pfaffian`] is written (positive, finite). The
    /// default, 1, means the constraints are in the caller's units.
    fn length_scale(&self) -> f64 {
        1.0
    }

    /// `(ω_ξ, ω_b)` and their partial derivatives `∂/∂b_k` at a numeric shape. The default
    /// pushes dual numbers through [`Self::pfaffian`] ([`pfaffian_derivatives_by_duals`]);
    /// systems with closed forms may supply them.
    fn pfaffian_derivatives(&self, b: &SVector<f64, NB>) -> PfaffianDerivatives<NB> {
        pfaffian_derivatives_by_duals(self, b)
    }

    /// What degenerates where `ω_ξ` is singular (used in error messages).
    fn singularity_reason(&self) -> &'static str {
        "the constraints do not determine the body velocity"
    }
}

/// Reduced Pfaffian constraints and their first partial derivatives at a shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PfaffianDerivatives<const NB: usize> {
    /// `ω_ξ`.
    pub wx: SMatrix<f64, 3, 3>,
    /// `ω_b`.
    pub wb: SMatrix<f64, 3, NB>,
    /// `∂ω_ξ/∂b_k`.
    pub dwx: [SMatrix<f64, 3, 3>; NB],
    /// `∂ω_b/∂b_k`.
    pub dwb: [SMatrix<f64, 3, NB>; NB],
}

/// [`PfaffianSystem::pfaffian_derivatives`] by dual numbers through the system's `pfaffian`.
pub fn pfaffian_derivatives_by_duals<S: PfaffianSystem<NB> + ?Sized, const NB: usize>(
    sys: &S,
    b: &SVector<f64, NB>,
) -> PfaffianDerivatives<NB> {
    let bd: SVector<DualSVec64<NB>, NB> = SVector::from_fn(|i, _| DualSVec64::<NB>::from_re(b[i]).derivative(i));
    let (wx, wb) = sys.pfaffian(&bd);
    let mut out = PfaffianDerivatives {
        wx: SMatrix::zeros(),
        wb: SMatrix::zeros(),
        dwx: [SMatrix::zeros(); NB],
        dwb: [SMatrix::zeros(); NB],
    };
    for (i, v) in wx.iter().enumerate() {
        out.wx[i] = v.re;
        if let Some(e) = v.eps.0 {
            for k in 0..NB {
                out.dwx[k][i] = e[k];
            }
        }
    }
    for (i, v) in wb.iter().enumerate() {
        out.wb[i] = v.re;
        if let Some(e) = v.eps.0 {
            for k in 0..NB {
                out.dwb[k][i] = e[k];
            }
        }
    }
    out
}

/// Re-expresses reduced Pfaffian constraints in another body frame `g' = g h(b)`.
///
/// With `J_h = h⁻¹ ∂h/∂b`, `ξ = Ad_h (ξ' − J_h ḃ)`, so `ω_ξ ξ + ω_b ḃ = 0` becomes
/// `(ω_ξ Ad_h) ξ' + (ω_b − ω_ξ Ad_h J_h) ḃ = 0`.
pub fn change_frame<T: Scalar, const NB: usize>(
    wx: &SMatrix<T, 3, 3>,
    wb: &SMatrix<T, 3, NB>,
    h: &crate::lie::Pose<T>,
    jh: &SMatrix<T, 3, NB>,
) -> (SMatrix<T, 3, 3>, SMatrix<T, 3, NB>) {
    let wx2 = wx * h.adjoint();
    let wb2 = wb - wx2 * jh;
    (wx2, wb2)
}

/// The cofactor (adjugate) matrix `adj(M)` with `M adj(M) = det(M) I`.
pub fn adjugate3<T: Scalar>(m: &SMatrix<T, 3, 3>) -> SMatrix<T, 3, 3> {
    let c = |r0: usize, r1: usize, c0: usize, c1: usize| m[(r0, c0)] * m[(r1, c1)] - m[(r0, c1)] * m[(r1, c0)];
    SMatrix::<T, 3, 3>::new(
        c(1, 2, 1, 2),
        -c(0, 2, 1, 2),
        c(0, 1, 1, 2),
        -c(1, 2, 0, 2),
        c(0, 2, 0, 2),
        -c(0, 1, 0, 2),
        c(1, 2, 0, 1),
        -c(0, 2, 0, 1),
        c(0, 1, 0, 1),
    )
}

fn det3<T: Scalar>(m: &SMatrix<T, 3, 3>) -> T {
    m[(0, 0)] * (m[(1, 1)] * m[(2, 2)] - m[(1, 2)] * m[(2, 1)])
        - m[(0, 1)] * (m[(1, 0)] * m[(2, 2)] - m[(1, 2)] * m[(2, 0)])
        + m[(0, 2)] * (m[(1, 0)] * m[(2, 1)] - m[(1, 1)] * m[(2, 0)])
}

fn row_norm_product<T: Scalar>(m: &SMatrix<T, 3, 3>) -> T {
    (0..3).fold(T::one(), |acc, r| {
        let n = (m[(r, 0)] * m[(r, 0)] + m[(r, 1)] * m[(r, 1)] + m[(r, 2)] * m[(r, 2)]).sqrt();
        acc * n
    })
}

/// Whether `m` passes the engine's singularity test, `|det m| / ∏‖rows‖ ≥`
/// [`SINGULAR_TOLERANCE`] (systems that solve their own constraints use the same test).
pub fn regular(m: &SMatrix<f64, 3, 3>) -> bool {
    regular_det(det3(m), m)
}

/// `|det| / ∏‖rows‖ ≥ SINGULAR_TOLERANCE`, without square roots (a zero row is singular).
fn regular_det(det: f64, m: &SMatrix<f64, 3, 3>) -> bool {
    let rows = (0..3).fold(1.0, |acc, r| {
        acc * (m[(r, 0)].powi(2) + m[(r, 1)].powi(2) + m[(r, 2)].powi(2))
    });
    rows > 0.0 && det * det >= SINGULAR_TOLERANCE * SINGULAR_TOLERANCE * rows
}

fn values<T: Scalar, const NB: usize>(b: &SVector<T, NB>) -> Vec<f64> {
    b.iter().map(|v| v.value()).collect()
}

fn singular<S: PfaffianSystem<NB> + ?Sized, const NB: usize, T: Scalar>(s: &S, b: &SVector<T, NB>) -> ConnectionError {
    ConnectionError::SingularShape {
        shape: b.iter().map(|v| v.value()).collect(),
        reason: s.singularity_reason().to_string(),
    }
}

/// `A_lin = L Â_lin`: restores the units of the translational rows.
#[inline(always)]
fn with_units<T: Scalar, const C: usize>(mut m: SMatrix<T, 3, C>, l: f64) -> SMatrix<T, 3, C> {
    if l != 1.0 {
        let l = T::cst(l);
        for c in 0..C {
            m[(0, c)] *= l;
            m[(1, c)] *= l;
        }
    }
    m
}

/// Rejects a connection value that is not representable (overflow at extreme scales); the
/// shape is copied only for the error.
#[inline(always)]
fn representable<T: Scalar, const R: usize, const C: usize>(
    b: &[f64],
    m: SMatrix<T, R, C>,
) -> Result<SMatrix<T, R, C>, ConnectionError> {
    if m.iter().all(|v| v.value().is_finite()) {
        Ok(m)
    } else {
        Err(ConnectionError::NotRepresentable { shape: b.to_vec() })
    }
}

/// [`representable`] for a shape of any scalar type.
#[inline(always)]
fn representable_at<T: Scalar, S: Scalar, const NB: usize, const R: usize, const C: usize>(
    b: &SVector<S, NB>,
    m: SMatrix<T, R, C>,
) -> Result<SMatrix<T, R, C>, ConnectionError> {
    if m.iter().all(|v| v.value().is_finite()) {
        Ok(m)
    } else {
        Err(ConnectionError::NotRepresentable { shape: values(b) })
    }
}

/// `(adj ω_ξ, det ω_ξ, ω_b)` at a finite, regular shape.
#[inline(always)]
fn solvable<S: PfaffianSystem<NB> + ?Sized, const NB: usize, T: Scalar>(
    s: &S,
    b: &SVector<T, NB>,
) -> Result<(SMatrix<T, 3, 3>, T, SMatrix<T, 3, NB>), ConnectionError> {
    if b.iter().any(|v| !v.value().is_finite()) {
        return Err(ConnectionError::NonFiniteShape {
            shape: b.iter().map(|v| v.value()).collect(),
        });
    }
    let (wx, wb) = s.pfaffian(b);
    let adj = adjugate3(&wx);
    let det = wx[(0, 0)] * adj[(0, 0)] + wx[(0, 1)] * adj[(1, 0)] + wx[(0, 2)] * adj[(2, 0)];
    if !regular_det(det.value(), &wx.map(|v| v.value())) {
        return Err(singular(s, b));
    }
    Ok((adj, det, wb))
}

impl<S: PfaffianSystem<NB>, const NB: usize> LocalConnection<3, NB> for S {
    fn connection<T: Scalar>(&self, b: &SVector<T, NB>) -> Result<SMatrix<T, 3, NB>, ConnectionError> {
        let (adj, det, wb) = solvable(self, b)?;
        let a = with_units(adj * wb * (T::one() / det), self.length_scale());
        representable_at(b, a)
    }

    /// `ξ = −adj(ω_ξ) (ω_b ḃ) / det ω_ξ`.
    fn velocity<T: Scalar>(
        &self,
        b: &SVector<T, NB>,
        b_dot: &SVector<T, NB>,
    ) -> Result<SVector<T, 3>, ConnectionError> {
        let (adj, det, wb) = solvable(self, b)?;
        let v = with_units(adj * (wb * b_dot) * (-T::one() / det), self.length_scale());
        representable_at(b, v)
    }

    fn fraction<T: Scalar>(&self, b: &SVector<T, NB>) -> Result<(SMatrix<T, 3, NB>, T), ConnectionError> {
        let (wx, wb) = self.pfaffian(b);
        // a zero row (a constraint that vanishes) leaves the fraction unscaled
        let norms = row_norm_product(&wx);
        let inv_scale = if norms.value() > 0.0 {
            T::one() / norms
        } else {
            T::one()
        };
        let n = with_units(adjugate3(&wx) * wb * inv_scale, self.length_scale());
        Ok((representable_at(b, n)?, det3(&wx) * inv_scale))
    }

    /// `det ω_ξ / ∏‖rows‖` (zero where a row vanishes).
    fn singularity_measure<T: Scalar>(&self, b: &SVector<T, NB>) -> T {
        let (wx, _) = self.pfaffian(b);
        let norms = row_norm_product(&wx);
        if norms.value() > 0.0 {
            det3(&wx) / norms
        } else {
            T::zero()
        }
    }

    /// Exact derivatives without pushing dual numbers through the solve:
    /// `∂A = ω_ξ⁻¹ (∂ω_b − ∂ω_ξ A)`.
    fn jacobian(&self, b: [f64; NB]) -> Result<Jacobian<3, NB>, ConnectionError> {
        let d = DualPfaffian::new(self, b)?;
        let l = self.length_scale();
        let mut partials = [SMatrix::<f64, 3, NB>::zeros(); NB];
        for (k, p) in partials.iter_mut().enumerate() {
            *p = representable(&b, with_units(d.inv * (d.dwb[k] - d.dwx[k] * d.value), l))?;
        }
        Ok(Jacobian {
            value: representable(&b, with_units(d.value, l))?,
            partials,
        })
    }

    /// `dA_ij = ω_ξ⁻¹ [(∂_i ω_b)_j − (∂_j ω_b)_i − (∂_i ω_ξ A_j − ∂_j ω_ξ A_i)]`: one solve.
    #[inline]
    fn exterior_derivative_pair(&self, b: [f64; NB], i: usize, j: usize) -> Result<SVector<f64, 3>, ConnectionError> {
        if i >= NB || j >= NB {
            return Ok(SVector::zeros());
        }
        let d = DualPfaffian::new(self, b)?;
        let rhs =
            d.dwb[i].column(j) - d.dwb[j].column(i) - (d.dwx[i] * d.value.column(j) - d.dwx[j] * d.value.column(i));
        representable(&b, with_units(d.inv * rhs, self.length_scale()))
    }
}

/// A Pfaffian system evaluated with first derivatives, and its connection value.
struct DualPfaffian<const NB: usize> {
    inv: SMatrix<f64, 3, 3>,
    value: SMatrix<f64, 3, NB>,
    dwx: [SMatrix<f64, 3, 3>; NB],
    dwb: [SMatrix<f64, 3, NB>; NB],
}

impl<const NB: usize> DualPfaffian<NB> {
    #[inline(always)]
    fn new<S: PfaffianSystem<NB> + ?Sized>(sys: &S, b: [f64; NB]) -> Result<Self, ConnectionError> {
        check_finite(&b)?;
        let PfaffianDerivatives {
            wx: wx0,
            wb: wb0,
            dwx,
            dwb,
        } = sys.pfaffian_derivatives(&SVector::from(b));
        let adj = adjugate3(&wx0);
        let det = wx0[(0, 0)] * adj[(0, 0)] + wx0[(0, 1)] * adj[(1, 0)] + wx0[(0, 2)] * adj[(2, 0)];
        if !regular_det(det, &wx0) {
            return Err(singular(sys, &SVector::<f64, NB>::from(b)));
        }
        let inv = adj * (1.0 / det);
        Ok(Self {
            inv,
            value: inv * wb0,
            dwx,
            dwb,
        })
    }
}
