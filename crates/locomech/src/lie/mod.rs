//! The Lie group SE(2) of planar rigid motions and its Lie algebra se(2).
//!
//! A [`Pose`] `g = (x, y, θ)` is the homogeneous matrix `[[R(θ), (x, y)], [0, 1]]`; the heading
//! is kept unwrapped (a real number, not reduced modulo 2π) so that reconstructed trajectories
//! are continuous. A [`Twist`] `ξ = (ξx, ξy, ξθ)` is a body velocity, the matrix
//! `[[ξθ^, (ξx, ξy)], [0, 0]]`. Everything is generic over [`Scalar`] (`f64` and dual numbers).
//!
//! Conventions:
//! * `ġ = T_eL_g ξ` with [`Pose::left_lift`] `= [[R(θ), 0], [0, 1]]` (body to world velocities);
//! * the bracket is the matrix commutator `[X, Y] = XY − YX`;
//! * [`Pose::adjoint`] is `Ad_g`, with `g exp(ξ) g⁻¹ = exp(Ad_g ξ)`.

use crate::Scalar;
use nalgebra::{SMatrix, SVector};

/// Below this |θ| the exponential and logarithm use Taylor series (exact to round-off there).
const SMALL_ANGLE: f64 = 1e-4;

/// An element of SE(2): position `(x, y)` and heading `theta` (radians, unwrapped).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Pose<T = f64> {
    /// x coordinate of the origin of the moving frame.
    pub x: T,
    /// y coordinate of the origin of the moving frame.
    pub y: T,
    /// Heading of the moving frame's x-axis.
    pub theta: T,
}

/// An element of se(2): a body velocity `(ξx, ξy, ξθ)`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Twist<T = f64> {
    /// Longitudinal velocity.
    pub vx: T,
    /// Lateral velocity.
    pub vy: T,
    /// Angular velocity.
    pub omega: T,
}

impl<T: Scalar> Pose<T> {
    /// A pose from its coordinates.
    pub fn new(x: T, y: T, theta: T) -> Self {
        Self { x, y, theta }
    }

    /// The identity `e`.
    pub fn identity() -> Self {
        Self::new(T::zero(), T::zero(), T::zero())
    }

    /// From `[x, y, θ]`.
    pub fn from_vector(v: &SVector<T, 3>) -> Self {
        Self::new(v[0], v[1], v[2])
    }

    /// As `[x, y, θ]`.
    pub fn to_vector(&self) -> SVector<T, 3> {
        SVector::<T, 3>::new(self.x, self.y, self.theta)
    }

    /// The group product `self · other` (apply `other` in the frame of `self`).
    pub fn compose(&self, other: &Self) -> Self {
        let (s, c) = self.theta.sin_cos();
        Self::new(
            self.x + c * other.x - s * other.y,
            self.y + s * other.x + c * other.y,
            self.theta + other.theta,
        )
    }

    /// The inverse `g⁻¹`.
    pub fn inverse(&self) -> Self {
        let (s, c) = self.theta.sin_cos();
        Self::new(-(c * self.x + s * self.y), s * self.x - c * self.y, -self.theta)
    }

    /// The image of a point of the moving frame in the fixed frame.
    pub fn act(&self, p: [T; 2]) -> [T; 2] {
        let (s, c) = self.theta.sin_cos();
        [self.x + c * p[0] - s * p[1], self.y + s * p[0] + c * p[1]]
    }

    /// The 3×3 homogeneous matrix.
    pub fn to_matrix(&self) -> SMatrix<T, 3, 3> {
        let (s, c) = self.theta.sin_cos();
        let (o, l) = (T::zero(), T::one());
        SMatrix::<T, 3, 3>::new(c, -s, self.x, s, c, self.y, o, o, l)
    }

    /// The lifted left action `T_eL_g`, mapping body velocities to `(ẋ, ẏ, θ̇)`.
    pub fn left_lift(&self) -> SMatrix<T, 3, 3> {
        let (s, c) = self.theta.sin_cos();
        let (o, l) = (T::zero(), T::one());
        SMatrix::<T, 3, 3>::new(c, -s, o, s, c, o, o, o, l)
    }

    /// The adjoint representation `Ad_g` acting on `[ξx, ξy, ξθ]`.
    pub fn adjoint(&self) -> SMatrix<T, 3, 3> {
        let (s, c) = self.theta.sin_cos();
        let (o, l) = (T::zero(), T::one());
        SMatrix::<T, 3, 3>::new(c, -s, self.y, s, c, -self.x, o, o, l)
    }

    /// The group exponential of a twist (the pose reached after following `ξ` for unit time).
    pub fn exp(xi: &Twist<T>) -> Self {
        let w = xi.omega;
        // a = sin(w)/w, b = (1 − cos w)/w = 2 sin²(w/2)/w (no cancellation)
        let (a, b) = if w.value().abs() < SMALL_ANGLE {
            let w2 = w * w;
            (
                T::one() - w2 / T::cst(6.0) + w2 * w2 / T::cst(120.0),
                w / T::cst(2.0) - w * w2 / T::cst(24.0) + w * w2 * w2 / T::cst(720.0),
            )
        } else {
            let sh = (w / T::cst(2.0)).sin();
            (w.sin() / w, T::cst(2.0) * sh * sh / w)
        };
        Self::new(a * xi.vx - b * xi.vy, b * xi.vx + a * xi.vy, w)
    }

    /// The principal logarithm: the twist `ξ` with `|ξθ| ≤ π` and `exp(ξ) = g` (the heading is
    /// first reduced to `(−π, π]`).
    pub fn log(&self) -> Twist<T> {
        let w = wrap_angle(self.theta);
        let half = w / T::cst(2.0);
        // k = (w/2) cot(w/2)
        let k = if w.value().abs() < SMALL_ANGLE {
            let w2 = w * w;
            T::one() - w2 / T::cst(12.0) - w2 * w2 / T::cst(720.0)
        } else {
            half * half.cos() / half.sin()
        };
        Twist::new(k * self.x + half * self.y, -half * self.x + k * self.y, w)
    }
}

/// Reduces an angle to `(−π, π]` (keeps derivative parts).
pub fn wrap_angle<T: Scalar>(theta: T) -> T {
    let two_pi = std::f64::consts::TAU;
    let v = theta.value();
    let wrapped = v - two_pi * ((v + std::f64::consts::PI) / two_pi).floor();
    // floor maps exactly π to −π; keep π.
    let wrapped = if wrapped == -std::f64::consts::PI {
        std::f64::consts::PI
    } else {
        wrapped
    };
    theta - T::cst(v - wrapped)
}

impl<T: Scalar> Twist<T> {
    /// A twist from its components.
    pub fn new(vx: T, vy: T, omega: T) -> Self {
        Self { vx, vy, omega }
    }

    /// The zero twist.
    pub fn zero() -> Self {
        Self::new(T::zero(), T::zero(), T::zero())
    }

    /// From `[ξx, ξy, ξθ]`.
    pub fn from_vector(v: &SVector<T, 3>) -> Self {
        Self::new(v[0], v[1], v[2])
    }

    /// As `[ξx, ξy, ξθ]`.
    pub fn to_vector(&self) -> SVector<T, 3> {
        SVector::<T, 3>::new(self.vx, self.vy, self.omega)
    }

    /// The 3×3 matrix `[[ξθ^, v], [0, 0]]`.
    pub fn to_matrix(&self) -> SMatrix<T, 3, 3> {
        let o = T::zero();
        SMatrix::<T, 3, 3>::new(o, -self.omega, self.vx, self.omega, o, self.vy, o, o, o)
    }

    /// The Lie bracket (matrix commutator) `[self, other]`.
    pub fn bracket(&self, other: &Self) -> Self {
        bracket(&self.to_vector(), &other.to_vector()).into()
    }
}

impl<T: Scalar> From<SVector<T, 3>> for Twist<T> {
    fn from(v: SVector<T, 3>) -> Self {
        Self::from_vector(&v)
    }
}

/// The se(2) bracket `[X, Y] = XY − YX` on vectors `[ξx, ξy, ξθ]`.
pub fn bracket<T: Scalar>(x: &SVector<T, 3>, y: &SVector<T, 3>) -> SVector<T, 3> {
    SVector::<T, 3>::new(-x[2] * y[1] + y[2] * x[1], x[2] * y[0] - y[2] * x[0], T::zero())
}

/// The 2×2 rotation matrix `Rot(θ)`.
pub fn rot<T: Scalar>(theta: T) -> SMatrix<T, 2, 2> {
    let (s, c) = theta.sin_cos();
    SMatrix::<T, 2, 2>::new(c, -s, s, c)
}

impl From<Pose<f64>> for [f64; 3] {
    fn from(g: Pose<f64>) -> Self {
        [g.x, g.y, g.theta]
    }
}

impl From<Twist<f64>> for [f64; 3] {
    fn from(xi: Twist<f64>) -> Self {
        [xi.vx, xi.vy, xi.omega]
    }
}
