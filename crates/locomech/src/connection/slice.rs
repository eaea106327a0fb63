//! A 2-D slice of a connection over a higher-dimensional shape space: two joints vary, the
//! others are held fixed. The slice is itself a local connection over two shape variables, so
//! curvature maps, grids and figures work on it unchanged; its exterior derivative is the
//! `(i, j)` component of the full one.

// Indexing cannot panic here: the two axes are validated below NB at construction.
#![allow(clippy::indexing_slicing)]

use super::{ConnectionError, LocalConnection};
use crate::Scalar;
use nalgebra::{SMatrix, SVector};

/// Why a slice cannot be taken.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SliceError {
    /// An axis is not a joint, or both axes are the same joint.
    #[error("a slice needs two different joints among 1 to {joints}; got {} and {}", axes[0] + 1, axes[1] + 1)]
    Axes {
        /// The axes asked for (0-based).
        axes: [usize; 2],
        /// The number of joints.
        joints: usize,
    },
    /// A fixed joint value is not finite.
    #[error("the fixed value of joint {} is {value:?}; it must be finite", joint + 1)]
    Fixed {
        /// The joint (0-based).
        joint: usize,
        /// Its value.
        value: f64,
    },
}

/// The connection restricted to the plane through `point` spanned by joints `axes`.
///
/// ```
/// use locomech::connection::{LocalConnection, Slice};
/// use locomech::system::wheeled_chain::{BodyFrame, Link, Wheel, WheeledChain};
/// let w = Link { length: 1.0, wheel: Some(Wheel::CENTRED) };
/// let bare = Link { length: 1.0, wheel: None };
/// let four = WheeledChain::<3>::from_links(vec![w, bare, w, w], BodyFrame::Link1).unwrap();
/// let s = Slice::new(&four, [0, 2], [0.0, 0.3, 0.0]).unwrap();
/// let full = four.exterior_derivative_pair([0.2, 0.3, -0.4], 0, 2).unwrap();
/// assert_eq!(s.exterior_derivative([0.2, -0.4]).unwrap(), full);
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Slice<'a, C, const NB: usize> {
    conn: &'a C,
    axes: [usize; 2],
    point: [f64; NB],
}

impl<'a, C, const NB: usize> Slice<'a, C, NB> {
    /// The slice through `point` (its values on `axes` are ignored) along joints `axes`
    /// (0-based, different).
    ///
    /// # Errors
    /// [`SliceError`] for axes that are not two different joints, or a non-finite fixed value.
    pub fn new(conn: &'a C, axes: [usize; 2], point: [f64; NB]) -> Result<Self, SliceError> {
        if axes[0] == axes[1] || axes.iter().any(|a| *a >= NB) {
            return Err(SliceError::Axes { axes, joints: NB });
        }
        if let Some((joint, value)) = point
            .iter()
            .enumerate()
            .find(|(k, v)| !axes.contains(k) && !v.is_finite())
        {
            return Err(SliceError::Fixed { joint, value: *value });
        }
        Ok(Self { conn, axes, point })
    }

    /// The joints that vary (0-based).
    pub fn axes(&self) -> [usize; 2] {
        self.axes
    }

    /// The full shape at slice coordinates `b`.
    pub fn shape<T: Scalar>(&self, b: &SVector<T, 2>) -> SVector<T, NB> {
        SVector::<T, NB>::from_fn(|k, _| {
            if k == self.axes[0] {
                b[0]
            } else if k == self.axes[1] {
                b[1]
            } else {
                T::cst(self.point[k])
            }
        })
    }

    fn columns<T: Scalar, const NG: usize>(&self, a: &SMatrix<T, NG, NB>) -> SMatrix<T, NG, 2> {
        SMatrix::<T, NG, 2>::from_fn(|r, c| a[(r, self.axes[c])])
    }
}

impl<C: LocalConnection<NG, NB>, const NG: usize, const NB: usize> LocalConnection<NG, 2> for Slice<'_, C, NB> {
    fn connection<T: Scalar>(&self, b: &SVector<T, 2>) -> Result<SMatrix<T, NG, 2>, ConnectionError> {
        Ok(self.columns(&self.conn.connection(&self.shape(b))?))
    }

    fn fraction<T: Scalar>(&self, b: &SVector<T, 2>) -> Result<(SMatrix<T, NG, 2>, T), ConnectionError> {
        let (n, s) = self.conn.fraction(&self.shape(b))?;
        Ok((self.columns(&n), s))
    }

    fn singularity_measure<T: Scalar>(&self, b: &SVector<T, 2>) -> T {
        self.conn.singularity_measure(&self.shape(b))
    }

    fn exterior_derivative_pair(&self, b: [f64; 2], i: usize, j: usize) -> Result<SVector<f64, NG>, ConnectionError> {
        let full: [f64; NB] = self.shape(&SVector::from(b)).into();
        match (i, j) {
            (0, 1) => self.conn.exterior_derivative_pair(full, self.axes[0], self.axes[1]),
            (1, 0) => self.conn.exterior_derivative_pair(full, self.axes[1], self.axes[0]),
            _ => Ok(SVector::zeros()),
        }
    }
}
