//! The robots, as parameterised data. Each uses the generic engines of
//! [`connection`](crate::connection) and [`dynamics`](crate::dynamics).

pub mod beanie;
pub mod chain;
pub mod kinematic;
pub mod mechanical;
pub mod platform;
pub mod viscous_chain;
pub mod wheeled_chain;

use nalgebra::{SMatrix, SVector};

/// Position and heading of a rigid body of a robot in the robot's body frame, with their shape
/// derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body<T, const NB: usize> {
    /// Position of the body's centre of mass in the body frame.
    pub position: SVector<T, 2>,
    /// Heading relative to the body frame.
    pub heading: T,
    /// `(cos, sin)` of the heading.
    pub direction: SVector<T, 2>,
    /// `∂position/∂b_j` as columns.
    pub d_position: SMatrix<T, 2, NB>,
    /// `∂heading/∂b_j` (constant for chains of revolute joints).
    pub d_heading: SVector<f64, NB>,
}

impl<T: crate::Scalar, const NB: usize> Body<T, NB> {
    /// A body at the origin, heading 0, not moving with the shape.
    pub fn zeros() -> Self {
        Self {
            position: SVector::zeros(),
            heading: T::zero(),
            direction: SVector::<T, 2>::new(T::one(), T::zero()),
            d_position: SMatrix::zeros(),
            d_heading: SVector::zeros(),
        }
    }
}

/// A robot made of `NK` rigid bodies whose poses in its body frame depend on its shape.
pub trait RigidBodies<const NK: usize, const NB: usize>: Sync {
    /// The bodies at shape `b`.
    fn bodies<T: crate::Scalar>(&self, b: &SVector<T, NB>) -> [Body<T, NB>; NK];
}
