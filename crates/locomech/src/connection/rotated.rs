//! Planar connections re-expressed in a rotated frame: `Rot(θ) A(b)` at a fixed heading, and
//! the representative connection `Rot(θ(b)) A(b)` where the heading is itself a function of the
//! shape (harmonic balance: `θ = a·(b − c) + C`).

// Indexing cannot panic here: shape vectors indexed below their const dimension NB.
#![allow(clippy::indexing_slicing)]

use super::{ConnectionError, LocalConnection};
use crate::Scalar;
use crate::lie::rot;
use nalgebra::{SMatrix, SVector};

/// `Rot(θ) A(b)` for a fixed heading `θ`: platform velocities in the inertial frame when the
/// robot's heading is `θ` (the paper's `A^non_θ`).
#[derive(Debug, Clone, Copy)]
pub struct Rotated<'a, C> {
    /// The connection in the body frame.
    pub inner: &'a C,
    /// The heading.
    pub theta: f64,
}

impl<C: LocalConnection<2, NB>, const NB: usize> LocalConnection<2, NB> for Rotated<'_, C> {
    fn connection<T: Scalar>(&self, b: &SVector<T, NB>) -> Result<SMatrix<T, 2, NB>, ConnectionError> {
        Ok(rot(T::cst(self.theta)) * self.inner.connection(b)?)
    }
    fn fraction<T: Scalar>(&self, b: &SVector<T, NB>) -> Result<(SMatrix<T, 2, NB>, T), ConnectionError> {
        let (n, s) = self.inner.fraction(b)?;
        Ok((rot(T::cst(self.theta)) * n, s))
    }
    fn singularity_measure<T: Scalar>(&self, b: &SVector<T, NB>) -> T {
        self.inner.singularity_measure(b)
    }
}

/// `Rot(θ(b)) A(b)` with `θ(b) = Σ a_i (b_i − c_i) + C`: the representative connection of a
/// robot whose heading follows its shape.
#[derive(Debug, Clone, Copy)]
pub struct ShapeRotated<'a, C, const NB: usize> {
    /// The connection in the body frame.
    pub inner: &'a C,
    /// Coefficients `a_i`.
    pub coefficients: [f64; NB],
    /// Centre `c` of the gait.
    pub center: [f64; NB],
    /// Constant `C`.
    pub offset: f64,
}

impl<C, const NB: usize> ShapeRotated<'_, C, NB> {
    fn heading<T: Scalar>(&self, b: &SVector<T, NB>) -> T {
        (0..NB).fold(T::cst(self.offset), |acc, i| {
            acc + T::cst(self.coefficients[i]) * (b[i] - T::cst(self.center[i]))
        })
    }
}

impl<C: LocalConnection<2, NB>, const NB: usize> LocalConnection<2, NB> for ShapeRotated<'_, C, NB> {
    fn connection<T: Scalar>(&self, b: &SVector<T, NB>) -> Result<SMatrix<T, 2, NB>, ConnectionError> {
        Ok(rot(self.heading(b)) * self.inner.connection(b)?)
    }
    fn fraction<T: Scalar>(&self, b: &SVector<T, NB>) -> Result<(SMatrix<T, 2, NB>, T), ConnectionError> {
        let (n, s) = self.inner.fraction(b)?;
        Ok((rot(self.heading(b)) * n, s))
    }
    fn singularity_measure<T: Scalar>(&self, b: &SVector<T, NB>) -> T {
        self.inner.singularity_measure(b)
    }
}
