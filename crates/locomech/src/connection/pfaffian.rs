//! Connections of kinematic systems from their reduced Pfaffian constraints.
//!
//! A kinematic system on `SE(2) × B` whose constraints have as many independent rows as fiber
//! dimensions can be written `ω_ξ(b) ξ + ω_b(b) ḃ = 0` with `ω_ξ` square; then
//! `ξ = −ω_ξ⁻¹ ω_b ḃ`, so `A = ω_ξ⁻¹ ω_b`. Where `ω_ξ` loses rank the constraints no longer
//! determine `ξ`: those shapes are reported as [`ConnectionError::SingularShape`].

use super::{ConnectionError, Jacobian, LocalConnection, check_finite};
use crate::Scalar;
use nalgebra::{SMatrix, SVector};
use num_dual::DualSVec64;

/// Shapes whose normalised determinant `|det ω_ξ| / ∏‖rows‖` is below this are singular.
pub const SINGULAR_TOLERANCE: f64 = 1e-12;

/// A kinematic system given by its reduced Pfaffian constraints on an SE(2) fiber.
pub trait PfaffianSystem<const NB: usize>: Sync {
    /// `(ω_ξ(b), ω_b(b))`, one row per constraint.
    fn pfaffian<T: Scalar>(&self, b: &SVector<T, NB>) -> (SMatrix<T, 3, 3>, SMatrix<T, 3, NB>);

    /// What degenerates where `ω_ξ` is singular (used in error messages).
    fn singularity_reason(&self) -> &'static str {
        "the constraints do not determine the body velocity"
    }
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

fn singular<S: PfaffianSystem<NB> + ?Sized, const NB: usize, T: Scalar>(s: &S, b: &SVector<T, NB>) -> ConnectionError {
    ConnectionError::SingularShape {
        shape: b.iter().map(|v| v.value()).collect(),
        reason: s.singularity_reason().to_string(),
    }
}

impl<S: PfaffianSystem<NB>, const NB: usize> LocalConnection<3, NB> for S {
    fn connection<T: Scalar>(&self, b: &SVector<T, NB>) -> Result<SMatrix<T, 3, NB>, ConnectionError> {
        if b.iter().any(|v| !v.value().is_finite()) {
            return Err(ConnectionError::NonFiniteShape {
                shape: b.iter().map(|v| v.value()).collect(),
            });
        }
        let (wx, wb) = self.pfaffian(b);
        let measure = det3(&wx) / row_norm_product(&wx);
        if measure.value().is_nan() || measure.value().abs() < SINGULAR_TOLERANCE {
            return Err(singular(self, b));
        }
        wx.lu().solve(&wb).ok_or_else(|| singular(self, b))
    }

    fn fraction<T: Scalar>(&self, b: &SVector<T, NB>) -> Result<(SMatrix<T, 3, NB>, T), ConnectionError> {
        let (wx, wb) = self.pfaffian(b);
        let scale = row_norm_product(&wx);
        Ok((adjugate3(&wx) * wb / scale, det3(&wx) / scale))
    }

    fn singularity_measure<T: Scalar>(&self, b: &SVector<T, NB>) -> T {
        let (wx, _) = self.pfaffian(b);
        det3(&wx) / row_norm_product(&wx)
    }

    /// Exact derivatives without pushing dual numbers through the solve:
    /// `∂A = ω_ξ⁻¹ (∂ω_b − ∂ω_ξ A)`.
    fn jacobian(&self, b: [f64; NB]) -> Result<Jacobian<3, NB>, ConnectionError> {
        check_finite(&b)?;
        let bd: SVector<DualSVec64<NB>, NB> = SVector::from_fn(|i, _| DualSVec64::<NB>::from_re(b[i]).derivative(i));
        let (wx, wb) = self.pfaffian(&bd);
        let wx0 = wx.map(|v| v.re);
        let wb0 = wb.map(|v| v.re);
        let measure = det3(&wx0) / row_norm_product(&wx0);
        if measure.is_nan() || measure.abs() < SINGULAR_TOLERANCE {
            return Err(singular(self, &SVector::<f64, NB>::from(b)));
        }
        let lu = wx0.lu();
        let value = lu
            .solve(&wb0)
            .ok_or_else(|| singular(self, &SVector::<f64, NB>::from(b)))?;
        let mut partials = [SMatrix::<f64, 3, NB>::zeros(); NB];
        for (k, p) in partials.iter_mut().enumerate() {
            let dwx = wx.map(|v| v.eps.0.map_or(0.0, |e| e[k]));
            let dwb = wb.map(|v| v.eps.0.map_or(0.0, |e| e[k]));
            let rhs = dwb - dwx * value;
            *p = lu
                .solve(&rhs)
                .ok_or_else(|| singular(self, &SVector::<f64, NB>::from(b)))?;
        }
        Ok(Jacobian { value, partials })
    }
}
