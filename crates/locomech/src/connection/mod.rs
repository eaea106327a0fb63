//! The generic kinematic engine: local connections `A(b)` with `ξ = −A(b) ḃ`, their exact
//! derivatives, exterior derivatives and Lie brackets, and evaluation over shape grids.
//!
//! * [`LocalConnection`]: any map from shapes to `NG × NB` matrices, generic over the scalar so
//!   that derivatives come from the same code as values (dual numbers).
//! * [`pfaffian`]: the connection of any kinematic system from its reduced Pfaffian constraints
//!   `ω_ξ(b) ξ + ω_b(b) ḃ = 0`, i.e. `A = ω_ξ⁻¹ ω_b`, with singular shapes reported as errors.
//! * [`grid`]: values over a square shape grid, singular points masked.

// Indexing cannot panic here: fixed-size matrices indexed below their const dimensions.
#![allow(clippy::indexing_slicing)]

pub mod grid;
pub mod metric;
pub mod optimal;
pub mod pfaffian;
pub mod rotated;
pub mod slice;

use crate::Scalar;
use crate::lie;
use nalgebra::{SMatrix, SVector};
use num_dual::DualSVec64;

pub use pfaffian::PfaffianSystem;
pub use slice::{Slice, SliceError};

/// Why a connection could not be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConnectionError {
    /// The constraints do not determine the fiber velocity at this shape.
    #[error("singular shape {}: {reason}", fmt_shape(.shape))]
    SingularShape {
        /// The shape.
        shape: Vec<f64>,
        /// What degenerates there.
        reason: String,
    },
    /// The connection's value overflows double precision at this shape (an extreme scale).
    #[error("the connection at shape {} is not representable in double precision (overflow)", fmt_shape(.shape))]
    NotRepresentable {
        /// The shape.
        shape: Vec<f64>,
    },
    /// A shape coordinate is NaN or infinite.
    #[error("shape {} is not finite", fmt_shape(.shape))]
    NonFiniteShape {
        /// The shape.
        shape: Vec<f64>,
    },
    /// Another input of a velocity (a pose, a background flow) is NaN or infinite.
    #[error("the {what} is not finite: {values:?}")]
    NonFiniteInput {
        /// Which input.
        what: &'static str,
        /// Its values.
        values: Vec<f64>,
    },
}

/// Formats a shape as `(α1, α2, …) = (…)`.
pub fn fmt_shape(shape: &[f64]) -> String {
    let names: Vec<String> = (1..=shape.len()).map(|i| format!("α{i}")).collect();
    let vals: Vec<String> = shape.iter().map(|v| format!("{v:?}")).collect();
    format!("({}) = ({})", names.join(", "), vals.join(", "))
}

/// A local connection `A(b)`: fiber velocities (dimension `NG`) from shape velocities
/// (dimension `NB`) by `ξ = −A(b) ḃ`.
pub trait LocalConnection<const NG: usize, const NB: usize>: Sync {
    /// `A(b)` for any scalar (values with `f64`, derivatives with dual numbers).
    ///
    /// # Errors
    /// [`ConnectionError`] at singular or non-finite shapes, or where the value overflows.
    fn connection<T: Scalar>(&self, b: &SVector<T, NB>) -> Result<SMatrix<T, NG, NB>, ConnectionError>;

    /// `A(b)` written as `N(b) / s(b)` with `N` and `s` analytic through the singular set
    /// (`s = 0` there). Gaits use it to pass removable singularities exactly. The default
    /// (`s = 1`) declares a connection without singularities.
    ///
    /// # Errors
    /// [`ConnectionError`] where the constraints cannot be evaluated.
    fn fraction<T: Scalar>(&self, b: &SVector<T, NB>) -> Result<(SMatrix<T, NG, NB>, T), ConnectionError> {
        Ok((self.connection(b)?, T::one()))
    }

    /// A smooth indicator of singularity, normalised to `[−1, 1]` and zero exactly on the
    /// singular set. The default declares a connection without singularities.
    fn singularity_measure<T: Scalar>(&self, _b: &SVector<T, NB>) -> T {
        T::one()
    }

    /// The fiber velocity `ξ = −A(b) ḃ`.
    ///
    /// # Errors
    /// [`ConnectionError`] at singular or non-finite shapes.
    fn velocity<T: Scalar>(
        &self,
        b: &SVector<T, NB>,
        b_dot: &SVector<T, NB>,
    ) -> Result<SVector<T, NG>, ConnectionError> {
        Ok(-(self.connection(b)? * b_dot))
    }

    /// `A(b)` at a numeric shape.
    ///
    /// # Errors
    /// [`ConnectionError`] at singular or non-finite shapes.
    fn connection_at(&self, b: [f64; NB]) -> Result<SMatrix<f64, NG, NB>, ConnectionError> {
        check_finite(&b)?;
        self.connection(&SVector::from(b))
    }

    /// `A(b)` and its partial derivatives `∂A/∂b_k`, exact (automatic differentiation).
    ///
    /// # Errors
    /// [`ConnectionError`] at singular or non-finite shapes.
    fn jacobian(&self, b: [f64; NB]) -> Result<Jacobian<NG, NB>, ConnectionError> {
        check_finite(&b)?;
        let bd: SVector<DualSVec64<NB>, NB> = SVector::from_fn(|i, _| DualSVec64::<NB>::from_re(b[i]).derivative(i));
        let a = self.connection(&bd)?;
        let value = a.map(|v| v.re);
        let partials = std::array::from_fn(|k| a.map(|v| v.eps.0.map_or(0.0, |e| e[k])));
        Ok(Jacobian { value, partials })
    }

    /// The `(α1, α2)` component of the exterior derivative,
    /// `dA_i = ∂A_{i,2}/∂α1 − ∂A_{i,1}/∂α2` (the whole 2-form when `NB = 2`), exact.
    ///
    /// # Errors
    /// [`ConnectionError`] at singular or non-finite shapes.
    fn exterior_derivative(&self, b: [f64; NB]) -> Result<SVector<f64, NG>, ConnectionError> {
        if NB < 2 {
            return Ok(SVector::zeros());
        }
        self.exterior_derivative_pair(b, 0, 1)
    }

    /// The `(b_i, b_j)` component of the exterior derivative,
    /// `dA_ij = ∂A_{:,j}/∂b_i − ∂A_{:,i}/∂b_j`, exact (zero unless `i, j < NB`).
    ///
    /// # Errors
    /// [`ConnectionError`] at singular or non-finite shapes.
    fn exterior_derivative_pair(&self, b: [f64; NB], i: usize, j: usize) -> Result<SVector<f64, NG>, ConnectionError> {
        if i >= NB || j >= NB {
            return Ok(SVector::zeros());
        }
        let jac = self.jacobian(b)?;
        Ok(jac.pair(i, j))
    }
}

/// The joint pairs `(i, j)`, `i < j < NB`, in order: `(0, 1), (0, 2), …, (1, 2), …`.
pub fn joint_pairs<const NB: usize>() -> impl Iterator<Item = (usize, usize)> {
    (0..NB).flat_map(|i| (i + 1..NB).map(move |j| (i, j)))
}

impl<const NG: usize, const NB: usize> Jacobian<NG, NB> {
    /// `dA_ij = ∂A_{:,j}/∂b_i − ∂A_{:,i}/∂b_j` (zero unless `i, j < NB`).
    pub fn pair(&self, i: usize, j: usize) -> SVector<f64, NG> {
        match (self.partials.get(i), self.partials.get(j)) {
            (Some(pi), Some(pj)) if j < NB && i < NB => pi.column(j) - pj.column(i),
            _ => SVector::zeros(),
        }
    }
}

impl<const NB: usize> Jacobian<3, NB> {
    /// The se(2) bracket `[A_i, A_j]` of two columns (zero unless `i, j < NB`).
    pub fn bracket(&self, i: usize, j: usize) -> SVector<f64, 3> {
        if i >= NB || j >= NB {
            return SVector::zeros();
        }
        lie::bracket(&self.value.column(i).into_owned(), &self.value.column(j).into_owned())
    }
}

/// A connection value with its exact partial derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jacobian<const NG: usize, const NB: usize> {
    /// `A(b)`.
    pub value: SMatrix<f64, NG, NB>,
    /// `∂A/∂b_k` for `k = 0..NB`.
    pub partials: [SMatrix<f64, NG, NB>; NB],
}

/// Rejects NaN or infinite shapes.
///
/// # Errors
/// [`ConnectionError::NonFiniteShape`] when a coordinate is NaN or infinite.
pub fn check_finite<const NB: usize>(b: &[f64; NB]) -> Result<(), ConnectionError> {
    if b.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(ConnectionError::NonFiniteShape { shape: b.to_vec() })
    }
}

/// The exterior derivative of a connection over a 2-D shape space,
/// `dA_i = ∂A_{i,2}/∂α1 − ∂A_{i,1}/∂α2`, exact.
///
/// # Errors
/// [`ConnectionError`] at singular or non-finite shapes.
pub fn exterior_derivative<const NG: usize, C: LocalConnection<NG, 2> + ?Sized>(
    c: &C,
    b: [f64; 2],
) -> Result<SVector<f64, NG>, ConnectionError> {
    c.exterior_derivative(b)
}

/// `∂_1 A_{:,2} − ∂_2 A_{:,1}` from a Jacobian.
pub fn curl<const NG: usize>(j: &Jacobian<NG, 2>) -> SVector<f64, NG> {
    j.partials[0].column(1) - j.partials[1].column(0)
}

/// The se(2) Lie bracket `[A1, A2]` of the two columns of an SE(2) connection.
pub fn lie_bracket(a: &SMatrix<f64, 3, 2>) -> SVector<f64, 3> {
    lie::bracket(&a.column(0).into_owned(), &a.column(1).into_owned())
}

/// Everything the `snake connection` command reports at one shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConnectionReport<const NG: usize> {
    /// `A(b)`.
    pub a: SMatrix<f64, NG, 2>,
    /// `dA(b)`.
    pub d_a: SVector<f64, NG>,
}

/// `A`, `dA` at one shape.
///
/// # Errors
/// [`ConnectionError`] at singular or non-finite shapes.
pub fn report<const NG: usize, C: LocalConnection<NG, 2> + ?Sized>(
    c: &C,
    b: [f64; 2],
) -> Result<ConnectionReport<NG>, ConnectionError> {
    let j = c.jacobian(b)?;
    Ok(ConnectionReport {
        a: j.value,
        d_a: curl(&j),
    })
}
