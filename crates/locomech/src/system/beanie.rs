//! Chaplygin beanies on a movable platform.
//!
//! Each beanie `i` has coordinates `(x_i, y_i, θ_i, φ_i)`: its centre of mass relative to the
//! platform, its heading and its rotor angle relative to the body; the platform's inertial
//! position `(x_p, y_p)` comes last. With `m` the beanie's mass, `C` its body inertia, `B` the
//! rotor inertia, `k` the torsional spring between rotor and body, `a` the distance from the
//! centre of mass back to the wheel and `M` the platform mass,
//!
//! ```text
//! L = Σ_i [½ m_i |(ẋ_i, ẏ_i) + (ẋ_p, ẏ_p)|² + ½ C_i θ̇_i² + ½ B_i (θ̇_i + φ̇_i)² − ½ k_i φ_i²] + ½ M |(ẋ_p, ẏ_p)|²
//! −ẋ_i sin θ_i + ẏ_i cos θ_i − a_i θ̇_i = 0          (the wheel rolls on the platform)
//! ```
//!
//! The mass matrix is constant, so the velocity terms vanish. [`Beanies`] is one type for any
//! number of beanies (the engine's sizes are fixed per count: one to four beanies).

// Indexing cannot panic here: coordinates 4i..4i+3 and 4K, 4K+1 of N = 4K + 2, tied by the trait bounds.
#![allow(clippy::indexing_slicing)]

use crate::Scalar;
use crate::dynamics::reduced::{self, QuasiVelocities, Reduced};
use crate::dynamics::{ConstrainedLagrangian, Free, ServoLaw};
use crate::ode::OdeSystem;
use crate::param::{InvalidParameter, finite, positive};
use nalgebra::{SMatrix, SVector};

/// The parameters of one beanie (paper symbols).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BeanieParams {
    /// Mass `m`.
    pub m: f64,
    /// Rotor inertia `B`.
    #[cfg_attr(feature = "serde", serde(rename = "B"))]
    pub b: f64,
    /// Body (cart) inertia `C`.
    #[cfg_attr(feature = "serde", serde(rename = "C"))]
    pub c: f64,
    /// Spring stiffness `k`.
    pub k: f64,
    /// Distance from the centre of mass to the wheel `a`.
    pub a: f64,
}

impl Default for BeanieParams {
    /// The paper's unit parameters.
    fn default() -> Self {
        Self {
            m: 1.0,
            b: 1.0,
            c: 1.0,
            k: 1.0,
            a: 1.0,
        }
    }
}

impl BeanieParams {
    /// Validated parameters: all positive and finite.
    ///
    /// # Errors
    /// [`InvalidParameter`] for a parameter that is not finite and positive.
    pub fn new(m: f64, b: f64, c: f64, k: f64, a: f64) -> Result<Self, InvalidParameter> {
        Ok(Self {
            m: positive("m", m)?,
            b: positive("B", b)?,
            c: positive("C", c)?,
            k: positive("k", k)?,
            a: positive("a", finite("a", a)?)?,
        })
    }

    /// The rotor's natural frequency `ω_nat = √(k/B)`.
    pub fn omega_nat(&self) -> f64 {
        (self.k / self.b).sqrt()
    }

    /// The modal frequency of the body–rotor couple in free space, `ω_mod = √(k(B+C)/(BC))`.
    pub fn omega_mod(&self) -> f64 {
        (self.k * (self.b + self.c) / (self.b * self.c)).sqrt()
    }
}

/// The nonholonomic momenta of one beanie on the platform.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Momenta {
    /// Forward translational momentum of the beanie.
    #[cfg_attr(feature = "serde", serde(rename = "J_LT"))]
    pub j_lt: f64,
    /// Angular momentum about the wheel's contact point.
    #[cfg_attr(feature = "serde", serde(rename = "J_RW"))]
    pub j_rw: f64,
    /// Forward momentum of beanie and platform.
    #[cfg_attr(feature = "serde", serde(rename = "J_X"))]
    pub j_x: f64,
    /// Lateral momentum of beanie and platform.
    #[cfg_attr(feature = "serde", serde(rename = "J_Y"))]
    pub j_y: f64,
}

/// `K` beanies on one platform of mass `M`; coordinates `4K + 2`.
#[derive(Debug, Clone, PartialEq)]
pub struct Beanies<const K: usize> {
    beanies: [BeanieParams; K],
    platform_mass: f64,
}

impl<const K: usize> Beanies<K> {
    /// Beanies on a platform of mass `M > 0`.
    ///
    /// # Errors
    /// [`InvalidParameter`] for invalid beanie parameters or a non-positive platform mass.
    pub fn new(beanies: [BeanieParams; K], platform_mass: f64) -> Result<Self, InvalidParameter> {
        for b in &beanies {
            BeanieParams::new(b.m, b.b, b.c, b.k, b.a)?;
        }
        positive("M", platform_mass)?;
        Ok(Self { beanies, platform_mass })
    }

    /// The beanies' parameters.
    pub fn beanies(&self) -> &[BeanieParams; K] {
        &self.beanies
    }

    /// The platform mass `M`.
    pub fn platform_mass(&self) -> f64 {
        self.platform_mass
    }

    /// Index of the platform's `x_p` coordinate.
    pub const PLATFORM: usize = 4 * K;

    /// The momenta of beanie `i` (with the platform mass `M`, as in the paper for one beanie);
    /// `None` when there is no beanie `i`. The state size `N` is tied to `K` by the bound:
    ///
    /// ```
    /// use locomech::system::beanie::{BeanieParams, Beanies};
    /// let sys = Beanies::new([BeanieParams::default()], 1.0).unwrap();
    /// let q = nalgebra::SVector::<f64, 6>::zeros();
    /// assert!(sys.momenta(0, &q, &q).is_some());
    /// assert!(sys.momenta(1, &q, &q).is_none());
    /// ```
    ///
    /// ```compile_fail
    /// use locomech::system::beanie::{BeanieParams, Beanies};
    /// let sys = Beanies::new([BeanieParams::default()], 1.0).unwrap();
    /// // one beanie on a platform has 6 coordinates, not 10
    /// let q = nalgebra::SVector::<f64, 10>::zeros();
    /// let _ = sys.momenta(0, &q, &q);
    /// ```
    pub fn momenta<const N: usize>(&self, i: usize, q: &SVector<f64, N>, q_dot: &SVector<f64, N>) -> Option<Momenta>
    where
        Self: ConstrainedLagrangian<N, K>,
    {
        let p = self.beanies.get(i)?;
        let o = 4 * i;
        let (s, c) = q[o + 2].sincos();
        let (xd, yd) = (
            q_dot[o] + q_dot[Self::PLATFORM],
            q_dot[o + 1] + q_dot[Self::PLATFORM + 1],
        );
        let (xpd, ypd) = (q_dot[Self::PLATFORM], q_dot[Self::PLATFORM + 1]);
        let mm = self.platform_mass;
        Some(Momenta {
            j_lt: p.m * (xd * c + yd * s),
            j_rw: p.m * p.a * (-xd * s + yd * c) + (p.b + p.c) * q_dot[o + 2] + p.b * q_dot[o + 3],
            j_x: p.m * (xd * c + yd * s) + mm * (xpd * c + ypd * s),
            j_y: p.m * (-xd * s + yd * c) + mm * (-xpd * s + ypd * c),
        })
    }

    /// Total linear momentum of beanies and platform (inertial frame).
    pub fn linear_momentum<const N: usize>(&self, q_dot: &SVector<f64, N>) -> [f64; 2]
    where
        Self: ConstrainedLagrangian<N, K>,
    {
        let (xpd, ypd) = (q_dot[Self::PLATFORM], q_dot[Self::PLATFORM + 1]);
        let mut p = [self.platform_mass * xpd, self.platform_mass * ypd];
        for (i, b) in self.beanies.iter().enumerate() {
            p[0] += b.m * (q_dot[4 * i] + xpd);
            p[1] += b.m * (q_dot[4 * i + 1] + ypd);
        }
        p
    }
}

impl<const K: usize> Beanies<K> {
    /// The wheel constraints `W` (one row per beanie: `−ẋ sin θ + ẏ cos θ − a θ̇ = 0`) and, given
    /// `q̇`, their drift `Ẇ q̇ = −θ̇ (ẋ cos θ + ẏ sin θ)`: the single source of both, so the
    /// projection and the right-hand side use the same bits.
    fn wheel_rows<T: Scalar, const N: usize>(
        &self,
        q: &SVector<T, N>,
        q_dot: Option<&SVector<T, N>>,
    ) -> (SMatrix<T, K, N>, SVector<T, K>) {
        let mut w = SMatrix::<T, K, N>::zeros();
        let mut d = SVector::<T, K>::zeros();
        for (i, b) in self.beanies.iter().enumerate() {
            let o = 4 * i;
            let (s, c) = q[o + 2].sincos();
            w[(i, o)] = -s;
            w[(i, o + 1)] = c;
            w[(i, o + 2)] = T::cst(-b.a);
            if let Some(v) = q_dot {
                d[i] = -v[o + 2] * (v[o] * c + v[o + 1] * s);
            }
        }
        (w, d)
    }
}

macro_rules! beanies_lagrangian {
    ($($k:literal => $n:literal),*) => {$(
        impl ConstrainedLagrangian<$n, $k> for Beanies<$k> {
            fn mass_matrix<T: Scalar>(&self, _q: &SVector<T, $n>) -> SMatrix<T, $n, $n> {
                let mut m = SMatrix::<T, $n, $n>::zeros();
                let p = Self::PLATFORM;
                let mut total = self.platform_mass;
                for (i, b) in self.beanies.iter().enumerate() {
                    let o = 4 * i;
                    m[(o, o)] = T::cst(b.m);
                    m[(o + 1, o + 1)] = T::cst(b.m);
                    m[(o + 2, o + 2)] = T::cst(b.b + b.c);
                    m[(o + 2, o + 3)] = T::cst(b.b);
                    m[(o + 3, o + 2)] = T::cst(b.b);
                    m[(o + 3, o + 3)] = T::cst(b.b);
                    m[(o, p)] = T::cst(b.m);
                    m[(p, o)] = T::cst(b.m);
                    m[(o + 1, p + 1)] = T::cst(b.m);
                    m[(p + 1, o + 1)] = T::cst(b.m);
                    total += b.m;
                }
                m[(p, p)] = T::cst(total);
                m[(p + 1, p + 1)] = T::cst(total);
                m
            }

            fn potential<T: Scalar>(&self, q: &SVector<T, $n>) -> T {
                self.beanies.iter().enumerate().fold(T::zero(), |acc, (i, b)| {
                    let phi = q[4 * i + 3];
                    acc + T::cst(0.5 * b.k) * phi * phi
                })
            }

            fn constraints<T: Scalar>(&self, q: &SVector<T, $n>) -> SMatrix<T, $k, $n> {
                self.wheel_rows(q, None).0
            }

            fn potential_gradient(&self, q: &SVector<f64, $n>) -> SVector<f64, $n> {
                let mut g = SVector::<f64, $n>::zeros();
                for (i, b) in self.beanies.iter().enumerate() {
                    g[4 * i + 3] = b.k * q[4 * i + 3];
                }
                g
            }

            /// The mass matrix is constant.
            fn velocity_terms(&self, _q: &SVector<f64, $n>, _q_dot: &SVector<f64, $n>) -> SVector<f64, $n> {
                SVector::zeros()
            }

            fn constraints_and_drift(&self, q: &SVector<f64, $n>, q_dot: &SVector<f64, $n>) -> (SMatrix<f64, $k, $n>, SVector<f64, $k>) {
                self.wheel_rows(q, Some(q_dot))
            }

            fn constraint_drift(&self, q: &SVector<f64, $n>, q_dot: &SVector<f64, $n>) -> SVector<f64, $k> {
                self.wheel_rows(q, Some(q_dot)).1
            }
        }
    )*};
}

beanies_lagrangian!(1 => 6, 2 => 10, 3 => 14, 4 => 18);

impl<const K: usize> Beanies<K> {
    /// The admissible velocities of each beanie in its own frame, in columns `3i..3i + 3`:
    /// forward speed `u` (`ẋ, ẏ = u (cos θ, sin θ)`), heading rate `ω` (with the sideways
    /// speed `a ω` the wheel constraint asks for) and rotor rate `φ̇`; with `free_platform`,
    /// the platform velocity in the last two columns.
    fn body_basis<T: Scalar, const N: usize, const NV: usize>(
        &self,
        q: &SVector<T, N>,
        free_platform: bool,
    ) -> SMatrix<T, N, NV> {
        let mut e = SMatrix::<T, N, NV>::zeros();
        for (i, b) in self.beanies.iter().enumerate() {
            let (o, col) = (4 * i, 3 * i);
            let (s, c) = q[o + 2].sincos();
            e[(o, col)] = c;
            e[(o + 1, col)] = s;
            e[(o, col + 1)] = -s * T::cst(b.a);
            e[(o + 1, col + 1)] = c * T::cst(b.a);
            e[(o + 2, col + 1)] = T::one();
            e[(o + 3, col + 2)] = T::one();
        }
        if free_platform {
            e[(Self::PLATFORM, 3 * K)] = T::one();
            e[(Self::PLATFORM + 1, 3 * K + 1)] = T::one();
        }
        e
    }

    /// `Ė` along `q̇` from the entries of `e = body_basis(q)`: only the heading columns move,
    /// `d/dt (cos θ, sin θ) = θ̇ (−sin θ, cos θ)`, so no trigonometry is repeated.
    fn body_basis_rate<const N: usize, const NV: usize>(
        &self,
        q_dot: &SVector<f64, N>,
        e: &SMatrix<f64, N, NV>,
    ) -> SMatrix<f64, N, NV> {
        let mut r = SMatrix::<f64, N, NV>::zeros();
        for (i, b) in self.beanies.iter().enumerate() {
            let (o, col) = (4 * i, 3 * i);
            let (c, s, th_d) = (e[(o, col)], e[(o + 1, col)], q_dot[o + 2]);
            r[(o, col)] = -s * th_d;
            r[(o + 1, col)] = c * th_d;
            r[(o, col + 1)] = -c * b.a * th_d;
            r[(o + 1, col + 1)] = -s * b.a * th_d;
        }
        r
    }

    /// `Eᵀ M` written out: each beanie's rows touch its own coordinates and the platform's
    /// (its mass moves with the platform), the free platform's rows every beanie's position.
    fn body_momentum_map<const N: usize, const NV: usize>(
        &self,
        e: &SMatrix<f64, N, NV>,
        free_platform: bool,
    ) -> SMatrix<f64, NV, N> {
        let p = Self::PLATFORM;
        let mut r = SMatrix::<f64, NV, N>::zeros();
        let mut total = self.platform_mass;
        for (i, b) in self.beanies.iter().enumerate() {
            let (o, row) = (4 * i, 3 * i);
            let (c, s) = (e[(o, row)], e[(o + 1, row)]);
            // forward speed: m (cos θ, sin θ) on the beanie's and the platform's position
            r[(row, o)] = b.m * c;
            r[(row, o + 1)] = b.m * s;
            r[(row, p)] = b.m * c;
            r[(row, p + 1)] = b.m * s;
            // heading rate: the sideways part a (−sin θ, cos θ), then the body and rotor inertia
            let (ms, mc) = (-b.m * b.a * s, b.m * b.a * c);
            r[(row + 1, o)] = ms;
            r[(row + 1, o + 1)] = mc;
            r[(row + 1, o + 2)] = b.b + b.c;
            r[(row + 1, o + 3)] = b.b;
            r[(row + 1, p)] = ms;
            r[(row + 1, p + 1)] = mc;
            // rotor rate
            r[(row + 2, o + 2)] = b.b;
            r[(row + 2, o + 3)] = b.b;
            if free_platform {
                r[(3 * K, o)] = b.m;
                r[(3 * K + 1, o + 1)] = b.m;
            }
            total += b.m;
        }
        if free_platform {
            r[(3 * K, p)] = total;
            r[(3 * K + 1, p + 1)] = total;
        }
        r
    }
}

macro_rules! beanies_quasi_velocities {
    ($($k:literal => $n:literal, $driven:literal, $free:literal);*) => {$(
        /// A prescribed platform: the beanies' own quasi-velocities.
        impl QuasiVelocities<$n, $k, $driven> for Beanies<$k> {
            fn basis<T: Scalar>(&self, q: &SVector<T, $n>) -> SMatrix<T, $n, $driven> {
                self.body_basis(q, false)
            }
            fn basis_rate(&self, _q: &SVector<f64, $n>, q_dot: &SVector<f64, $n>, e: &SMatrix<f64, $n, $driven>) -> SMatrix<f64, $n, $driven> {
                self.body_basis_rate(q_dot, e)
            }
            fn basis_momentum_map(&self, _q: &SVector<f64, $n>, e: &SMatrix<f64, $n, $driven>) -> SMatrix<f64, $driven, $n> {
                self.body_momentum_map(e, false)
            }
        }
        /// A free platform: its velocity too.
        impl QuasiVelocities<$n, $k, $free> for Beanies<$k> {
            fn basis<T: Scalar>(&self, q: &SVector<T, $n>) -> SMatrix<T, $n, $free> {
                self.body_basis(q, true)
            }
            fn basis_rate(&self, _q: &SVector<f64, $n>, q_dot: &SVector<f64, $n>, e: &SMatrix<f64, $n, $free>) -> SMatrix<f64, $n, $free> {
                self.body_basis_rate(q_dot, e)
            }
            fn basis_momentum_map(&self, _q: &SVector<f64, $n>, e: &SMatrix<f64, $n, $free>) -> SMatrix<f64, $free, $n> {
                self.body_momentum_map(e, true)
            }
        }
    )*};
}

beanies_quasi_velocities!(1 => 6, 3, 5; 2 => 10, 6, 8; 3 => 14, 9, 11; 4 => 18, 12, 14);

/// How the platform moves, for `K` beanies.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum PlatformLaw<const K: usize> {
    /// A free platform of mass `M`.
    Passive,
    /// A prescribed (servo) platform.
    Driven(PlatformDrive<K>),
}

/// The form of a prescribed platform motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum DriveLaw {
    /// The paper's Eq. controlrotated read as a position law:
    /// `(x_p, y_p) = Rot(θ_leader)(0, A sin ωt)`; its acceleration contains `θ̈_leader`.
    RotatedSine,
    /// The velocity reading: `(ẋ_p, ẏ_p) = Rot(θ_leader)(0, A ω cos ωt)`.
    RotatedSineVelocity,
    /// Fixed-axis actuation `(x_p, y_p) = (0, A sin ωt)`.
    FixedSine,
}

/// A prescribed platform motion (a servo: its force acts on the platform only) for a platform
/// carrying `K` beanies. Built only through [`PlatformDrive::new`], so its amplitude is finite,
/// its frequency positive and its leader one of the `K` beanies:
///
/// ```compile_fail
/// use locomech::system::beanie::{DriveLaw, PlatformDrive};
/// let d = PlatformDrive::<1> { law: DriveLaw::RotatedSine, amplitude: 1.0, omega: -1.0, leader: 5 };
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PlatformDrive<const K: usize> {
    law: DriveLaw,
    amplitude: f64,
    omega: f64,
    leader: usize,
}

impl<const K: usize> PlatformDrive<K> {
    /// A drive of amplitude `A` and frequency `ω` whose heading follows beanie `leader`
    /// (ignored by [`DriveLaw::FixedSine`]).
    ///
    /// # Errors
    /// [`InvalidParameter`] for a non-finite amplitude, a frequency that is not positive with a
    /// finite period, or a leader that is not one of the `K` beanies.
    pub fn new(law: DriveLaw, amplitude: f64, omega: f64, leader: usize) -> Result<Self, InvalidParameter> {
        finite("A", amplitude)?;
        positive("omega", omega)?;
        if !(std::f64::consts::TAU / omega).is_finite() {
            return Err(InvalidParameter::new("omega", omega, "its period 2π/ω overflows"));
        }
        if leader >= K {
            return Err(InvalidParameter::new("leader", leader as f64, "no such beanie"));
        }
        Ok(Self {
            law,
            amplitude,
            omega,
            leader,
        })
    }

    /// The law.
    pub fn law(&self) -> DriveLaw {
        self.law
    }

    /// The amplitude `A`.
    pub fn amplitude(&self) -> f64 {
        self.amplitude
    }

    /// The forcing frequency `ω`.
    pub fn omega(&self) -> f64 {
        self.omega
    }

    /// The beanie whose heading the platform follows.
    pub fn leader(&self) -> usize {
        self.leader
    }

    /// Velocities `q̇_s` and `(J, γ)` with `q̈_s = J q̈ + γ`, sharing the trigonometry, with the
    /// leader's heading at coordinate `4 · leader + 2` (in range, since `N = 4K + 2` and
    /// `leader < K`).
    fn kinematics<const N: usize>(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        q_dot: &SVector<f64, N>,
    ) -> (SVector<f64, 2>, SMatrix<f64, 2, N>, SVector<f64, 2>) {
        self.kinematics_at(4 * self.leader + 2, t, q, q_dot)
    }

    /// [`Self::kinematics`] with the leader's heading at coordinate `i < N`.
    pub(crate) fn kinematics_at<const N: usize>(
        &self,
        i: usize,
        t: f64,
        q: &SVector<f64, N>,
        q_dot: &SVector<f64, N>,
    ) -> (SVector<f64, 2>, SMatrix<f64, 2, N>, SVector<f64, 2>) {
        let mut j = SMatrix::<f64, 2, N>::zeros();
        let (a, w) = (self.amplitude, self.omega);
        let (sw, cw) = crate::scalar::sin_cos(w * t);
        match self.law {
            DriveLaw::RotatedSine => {
                // h = A sin ωt (−sin θ, cos θ):
                // q̇_s = h_t + h_θ θ̇,  q̈_s = h_θ θ̈ + h_tt + 2 h_tθ θ̇ + h_θθ θ̇²
                let (s, c) = crate::scalar::sin_cos(q[i]);
                let th_d = q_dot[i];
                let v = SVector::<f64, 2>::new(-a * w * cw * s - th_d * a * sw * c, a * w * cw * c - th_d * a * sw * s);
                j[(0, i)] = -a * sw * c;
                j[(1, i)] = -a * sw * s;
                let h_tt = [a * w * w * sw * s, -a * w * w * sw * c];
                let h_tth = [-a * w * cw * c, -a * w * cw * s];
                let h_thth = [a * sw * s, -a * sw * c];
                let g = SVector::<f64, 2>::from_fn(|r, _| h_tt[r] + 2.0 * h_tth[r] * th_d + h_thth[r] * th_d * th_d);
                (v, j, g)
            }
            DriveLaw::RotatedSineVelocity => {
                // q̇_s = Rot(θ)(0, Aω cos ωt),  q̈_s = its time derivative (no θ̈ term)
                let (s, c) = crate::scalar::sin_cos(q[i]);
                let th_d = q_dot[i];
                let v = SVector::<f64, 2>::new(-a * w * cw * s, a * w * cw * c);
                let g = SVector::<f64, 2>::new(
                    a * w * w * sw * s - a * w * cw * c * th_d,
                    -a * w * w * sw * c - a * w * cw * s * th_d,
                );
                (v, j, g)
            }
            DriveLaw::FixedSine => (
                SVector::<f64, 2>::new(0.0, a * w * cw),
                j,
                SVector::<f64, 2>::new(0.0, -a * w * w * sw),
            ),
        }
    }
}

/// The platform law of `K` beanies drives the last two of their `N = 4K + 2` coordinates (the
/// bound ties `N` to `K`, so the leader's heading is always in range).
impl<const N: usize, const K: usize> ServoLaw<N, 2> for PlatformDrive<K>
where
    Beanies<K>: ConstrainedLagrangian<N, K>,
{
    fn velocities(&self, t: f64, q: &SVector<f64, N>, q_dot: &SVector<f64, N>) -> SVector<f64, 2> {
        self.kinematics(t, q, q_dot).0
    }

    fn accelerations(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        q_dot: &SVector<f64, N>,
    ) -> (SMatrix<f64, 2, N>, SVector<f64, 2>) {
        let (_, j, g) = self.kinematics(t, q, q_dot);
        (j, g)
    }

    fn motion(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        q_dot: &SVector<f64, N>,
    ) -> (SVector<f64, 2>, SMatrix<f64, 2, N>, SVector<f64, 2>) {
        self.kinematics(t, q, q_dot)
    }

    fn positions(&self, t: f64, q: &SVector<f64, N>) -> Option<SVector<f64, 2>> {
        self.positions_at(4 * self.leader + 2, t, q)
    }
}

impl<const K: usize> PlatformDrive<K> {
    /// The prescribed platform position of a position-level law, with the leader's heading at
    /// coordinate `i < N`.
    pub(crate) fn positions_at<const N: usize>(
        &self,
        i: usize,
        t: f64,
        q: &SVector<f64, N>,
    ) -> Option<SVector<f64, 2>> {
        let (a, w) = (self.amplitude, self.omega);
        let sw = crate::scalar::sin_cos(w * t).0;
        match self.law {
            DriveLaw::RotatedSine => {
                let (s, c) = crate::scalar::sin_cos(q[i]);
                Some(SVector::<f64, 2>::new(-a * sw * s, a * sw * c))
            }
            DriveLaw::FixedSine => Some(SVector::<f64, 2>::new(0.0, a * sw)),
            DriveLaw::RotatedSineVelocity => None,
        }
    }
}

/// One sample of a beanie simulation.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Sample {
    /// Time.
    pub t: f64,
    /// `[q, q̇]`: per beanie `(x, y, θ, φ)`, then `(x_p, y_p)`; then the velocities.
    pub state: Vec<f64>,
    /// The nonholonomic momenta of each beanie.
    pub momenta: Vec<Momenta>,
    /// Total energy (kinetic of beanies and platform, plus springs).
    pub energy: f64,
}

/// Why a simulation could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationError {
    /// A parameter is out of range.
    #[error(transparent)]
    Parameter(#[from] InvalidParameter),
    /// The initial velocity violates a wheel constraint.
    #[error(
        "the initial velocity violates the wheel constraint of beanie {beanie}: −ẋ sin θ + ẏ cos θ − a θ̇ = {residual:e} (must be 0)"
    )]
    ConstraintViolation {
        /// Which beanie (1-based).
        beanie: usize,
        /// The residual.
        residual: f64,
    },
    /// The initial velocity violates a knife edge of a mechanical system.
    #[error(
        "the initial velocity violates knife edge {edge} (on body `{body}`): its sideways velocity is {residual:e} (must be 0)"
    )]
    KnifeEdgeViolation {
        /// Which knife edge (1-based).
        edge: usize,
        /// The body it is on.
        body: String,
        /// The residual.
        residual: f64,
    },
    /// A momentum is asked of a body without a knife edge.
    #[error("body `{body}` has no knife edge of its own, so its forward momentum J_LT is not defined")]
    NoMomentum {
        /// The body.
        body: String,
    },
    /// The initial platform position disagrees with a position-level law.
    #[error("the platform law prescribes the initial platform position ({expected:?}); got ({given:?})")]
    PlatformPosition {
        /// What the law prescribes.
        expected: [f64; 2],
        /// What was given.
        given: [f64; 2],
    },
    /// The times are unusable.
    #[error("invalid times: {reason}")]
    Times {
        /// What is wrong.
        reason: String,
    },
    /// The initial state is not finite, or so large that its energy overflows.
    #[error("the initial state is not usable: {reason}")]
    InitialState {
        /// What is wrong.
        reason: String,
    },
    /// Frequencies of a sweep are unusable.
    #[error("invalid frequencies: {reason}")]
    Frequencies {
        /// What is wrong.
        reason: String,
    },
    /// A reported quantity (state, momentum or energy) overflows double precision.
    #[error("the {quantity} overflows double precision at t = {t:?}")]
    NotRepresentable {
        /// Which quantity.
        quantity: &'static str,
        /// When.
        t: f64,
    },
    /// The integration failed.
    #[error("the simulation failed")]
    Integration(#[from] crate::ode::OdeError<crate::dynamics::DynamicsError>),
}

/// The longest simulated time accepted.
pub const MAX_T_END: f64 = 1e6;

/// A validated simulation request for `K` beanies.
#[derive(Debug, Clone, PartialEq)]
pub struct Request<const N: usize> {
    /// Initial configuration.
    pub q0: SVector<f64, N>,
    /// Initial velocities (platform velocity entries are ignored for a driven platform).
    pub q_dot0: SVector<f64, N>,
    /// Final time.
    pub t_end: f64,
    /// Output times, increasing, in `[0, t_end]`.
    pub times: Vec<f64>,
    /// Integrator settings.
    pub ode: crate::ode::OdeOptions,
}

/// Simulates beanies on a platform.
///
/// ```
/// use locomech::system::beanie::{BeanieParams, Beanies, PlatformLaw, Request, simulate_one};
/// use nalgebra::SVector;
/// let sys = Beanies::new([BeanieParams::default()], 1.0).unwrap();
/// let mut q0 = SVector::<f64, 6>::zeros();
/// q0[3] = 1.0; // rotor wound up, at rest
/// let req = Request { q0, q_dot0: SVector::zeros(), t_end: 5.0, times: vec![0.0, 5.0], ode: Default::default() };
/// let out = simulate_one(&sys, &PlatformLaw::Passive, &req).unwrap();
/// // energy is conserved by the passive system
/// assert!((out.samples[1].energy - out.samples[0].energy).abs() < 1e-8);
/// ```
///
/// The sizes are fixed per beanie count: `N = 4K + 2` coordinates, `DF = N + K` and
/// `DD = N − 2 + K` (free and driven KKT systems), `S = 2N` (state); see [`simulate_one`] and
/// [`simulate_two`]. `progress` is called with the time reached after every integrator step.
///
/// # Errors
/// [`SimulationError`] for unusable times or initial states, an initial velocity off the wheel constraints, a platform position that disagrees with a position-level law, a failed integration or an unrepresentable result.
pub fn simulate<const K: usize, const N: usize, const DF: usize, const DD: usize, const S: usize>(
    sys: &Beanies<K>,
    law: &PlatformLaw<K>,
    req: &Request<N>,
    progress: &mut dyn FnMut(f64),
) -> Result<Simulation, SimulationError>
where
    Beanies<K>: ConstrainedLagrangian<N, K>,
{
    let drive = match law {
        PlatformLaw::Passive => None,
        PlatformLaw::Driven(d) => Some(d),
    };
    simulate_system::<_, _, K, N, DF, DD, S>(
        sys,
        drive,
        req,
        progress,
        &|q, qd| (0..K).filter_map(|i| sys.momenta(i, q, qd)).collect(),
        &|i, residual| SimulationError::ConstraintViolation {
            beanie: i + 1,
            residual,
        },
    )
}

/// The momenta reported with each sample of a simulation.
pub(crate) type MomentaOf<'a, const N: usize> = &'a dyn Fn(&SVector<f64, N>, &SVector<f64, N>) -> Vec<Momenta>;

/// The error for an initial velocity that violates constraint `i` by `residual`.
pub(crate) type ViolationOf<'a> = &'a dyn Fn(usize, f64) -> SimulationError;

/// Simulates any constrained system whose last two coordinates are a platform's position
/// (free when `drive` is `None`, else following it): the request's checks, the integration
/// with velocity projection, and sampled states with their `momenta` and energy.
pub(crate) fn simulate_system<
    Sys,
    L,
    const K: usize,
    const N: usize,
    const DF: usize,
    const DD: usize,
    const S: usize,
>(
    sys: &Sys,
    drive: Option<&L>,
    req: &Request<N>,
    progress: &mut dyn FnMut(f64),
    momenta: MomentaOf<'_, N>,
    violation: ViolationOf<'_>,
) -> Result<Simulation, SimulationError>
where
    Sys: ConstrainedLagrangian<N, K>,
    L: ServoLaw<N, 2>,
{
    use crate::dynamics::Dynamics;
    let (q0, qd0) = initial_state::<_, _, K, N>(sys, drive, req, violation)?;
    let mut y0 = [0.0; S];
    for i in 0..N {
        y0[i] = q0[i];
        y0[N + i] = qd0[i];
    }
    let mut observer = (
        crate::ode::Sampler::<S>::new(req.times.clone()),
        crate::ode::Progress(progress),
    );
    // Samples come from the dense output between projected steps: project their velocities
    // too, so every reported state satisfies the constraints to round-off.
    let (stats, states) = match drive {
        None => {
            let dyn_sys: Dynamics<'_, Sys, Free, N, K, 0, DF> = Dynamics::new(sys, &Free);
            let mut y = y0;
            dyn_sys
                .project(0.0, &mut y)
                .map_err(|e| crate::ode::OdeError::System { t: 0.0, source: e })?;
            let stats = crate::ode::integrate(&dyn_sys, 0.0, y, req.t_end, &req.ode, &mut observer)?.stats;
            (stats, report(&dyn_sys, &observer.0.samples)?)
        }
        Some(d) => {
            let dyn_sys: Dynamics<'_, Sys, L, N, K, 2, DD> = Dynamics::new(sys, d);
            let stats = crate::ode::integrate(&dyn_sys, 0.0, y0, req.t_end, &req.ode, &mut observer)?.stats;
            (stats, report(&dyn_sys, &observer.0.samples)?)
        }
    };
    Ok(Simulation {
        samples: samples_of::<_, K, N>(sys, states, momenta)?,
        stats,
    })
}

/// The checked initial state of a request: times and state usable, servo velocities (and,
/// for a position-level law, positions) from the law, the velocity on the constraints.
fn initial_state<Sys, L, const K: usize, const N: usize>(
    sys: &Sys,
    drive: Option<&L>,
    req: &Request<N>,
    violation: ViolationOf<'_>,
) -> Result<(SVector<f64, N>, SVector<f64, N>), SimulationError>
where
    Sys: ConstrainedLagrangian<N, K>,
    L: ServoLaw<N, 2>,
{
    if !(req.t_end > 0.0 && req.t_end <= MAX_T_END) {
        return Err(SimulationError::Times {
            reason: format!("the final time must lie in (0, {MAX_T_END:e}], got {:?}", req.t_end),
        });
    }
    if req.times.iter().any(|t| !(*t >= 0.0 && *t <= req.t_end)) || req.times.windows(2).any(|w| w[1] < w[0]) {
        return Err(SimulationError::Times {
            reason: format!("output times must be increasing and lie in [0, {:?}]", req.t_end),
        });
    }
    if req.q0.iter().chain(req.q_dot0.iter()).any(|v| !v.is_finite()) {
        return Err(SimulationError::InitialState {
            reason: "every entry must be finite".into(),
        });
    }
    let e0 = sys.energy(&req.q0, &req.q_dot0);
    if !e0.is_finite() {
        return Err(SimulationError::InitialState {
            reason: format!("its energy ({e0}) overflows double precision"),
        });
    }
    let mut q0 = req.q0;
    let mut qd0 = req.q_dot0;
    if let Some(d) = drive {
        let v = d.velocities(0.0, &q0, &qd0);
        qd0[N - 2] = v[0];
        qd0[N - 1] = v[1];
        if let Some(p) = d.positions(0.0, &q0) {
            let given = [q0[N - 2], q0[N - 1]];
            if (given[0] - p[0]).abs() > 1e-12 || (given[1] - p[1]).abs() > 1e-12 {
                return Err(SimulationError::PlatformPosition {
                    expected: [p[0], p[1]],
                    given,
                });
            }
            q0[N - 2] = p[0];
            q0[N - 1] = p[1];
        }
    }
    let w = sys.constraints(&q0);
    let residual = w * qd0;
    let scale = 1.0 + qd0.amax();
    for i in 0..K {
        if residual[i].abs() > 1e-10 * scale {
            return Err(violation(i, residual[i]));
        }
    }
    Ok((q0, qd0))
}

/// Samples with their momenta and energy; an error for anything that overflows.
fn samples_of<Sys, const K: usize, const N: usize>(
    sys: &Sys,
    states: Vec<State<N>>,
    momenta: MomentaOf<'_, N>,
) -> Result<Vec<Sample>, SimulationError>
where
    Sys: ConstrainedLagrangian<N, K>,
{
    states
        .into_iter()
        .map(|(t, q, qd)| {
            let s = Sample {
                t,
                state: q.iter().chain(qd.iter()).copied().collect(),
                momenta: momenta(&q, &qd),
                energy: sys.energy(&q, &qd),
            };
            let bad = |quantity| Err(SimulationError::NotRepresentable { quantity, t });
            if s.state.iter().any(|v| !v.is_finite()) {
                return bad("state");
            }
            if s.momenta
                .iter()
                .any(|m| ![m.j_lt, m.j_rw, m.j_x, m.j_y].iter().all(|v| v.is_finite()))
            {
                return bad("momentum");
            }
            if !s.energy.is_finite() {
                return bad("energy");
            }
            Ok(s)
        })
        .collect()
}

type State<const N: usize> = (f64, SVector<f64, N>, SVector<f64, N>);

/// Sampled states with servo positions and velocities from the law and velocities projected
/// onto the constraints.
fn report<Sys, const K: usize, const N: usize, const D: usize, const NS: usize, const S: usize, L: ServoLaw<N, NS>>(
    dyn_sys: &crate::dynamics::Dynamics<'_, Sys, L, N, K, NS, D>,
    samples: &[(f64, [f64; S])],
) -> Result<Vec<State<N>>, SimulationError>
where
    Sys: ConstrainedLagrangian<N, K>,
{
    samples
        .iter()
        .map(|(t, y)| {
            let (mut q, qd) = crate::dynamics::split::<N, S>(y);
            let v = dyn_sys
                .project_velocity(*t, &q, &qd)
                .map_err(|e| crate::ode::OdeError::System { t: *t, source: e })?;
            if let Some(p) = dyn_sys.law().positions(*t, &q) {
                for i in 0..NS {
                    q[N - NS + i] = p[i];
                }
            }
            Ok((*t, q, v))
        })
        .collect()
}

/// The samples of a simulation and its integrator counters.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Simulation {
    /// The samples, at the requested times.
    pub samples: Vec<Sample>,
    /// Integrator counters.
    pub stats: crate::ode::OdeStats,
}

/// [`simulate`] for one beanie.
///
/// # Errors
/// As [`simulate`].
pub fn simulate_one(sys: &Beanies<1>, law: &PlatformLaw<1>, req: &Request<6>) -> Result<Simulation, SimulationError> {
    simulate_one_with_progress(sys, law, req, &mut |_| {})
}

/// [`simulate_one`], calling `progress` with the time reached after every integrator step.
///
/// # Errors
/// As [`simulate`].
pub fn simulate_one_with_progress(
    sys: &Beanies<1>,
    law: &PlatformLaw<1>,
    req: &Request<6>,
    progress: &mut dyn FnMut(f64),
) -> Result<Simulation, SimulationError> {
    simulate::<1, 6, 7, 5, 12>(sys, law, req, progress)
}

/// [`simulate`] for two beanies on one platform.
///
/// # Errors
/// As [`simulate`].
pub fn simulate_two(sys: &Beanies<2>, law: &PlatformLaw<2>, req: &Request<10>) -> Result<Simulation, SimulationError> {
    simulate::<2, 10, 12, 10, 20>(sys, law, req, &mut |_| {})
}

/// [`simulate`] in the beanies' quasi-velocities (forward speed, heading rate and rotor rate of
/// each beanie in its own frame, plus the platform velocity when it is free; see
/// [`crate::dynamics::reduced`]): the same motion without multipliers or projections, on the
/// smaller state `[q, ν]`. [`forward_momentum`] builds on it; [`simulate`] is the reference it is
/// tested against. Sizes: `NVD = 3K`, `SD = N + NVD` (driven platform), `NVF = 3K + 2`,
/// `SF = N + NVF` (free platform).
///
/// # Errors
/// As [`simulate`].
pub fn simulate_reduced<
    const K: usize,
    const N: usize,
    const NVD: usize,
    const SD: usize,
    const NVF: usize,
    const SF: usize,
>(
    sys: &Beanies<K>,
    law: &PlatformLaw<K>,
    req: &Request<N>,
) -> Result<Simulation, SimulationError>
where
    Beanies<K>: QuasiVelocities<N, K, NVD> + QuasiVelocities<N, K, NVF>,
{
    let violation = |i: usize, residual| SimulationError::ConstraintViolation {
        beanie: i + 1,
        residual,
    };
    let (stats, states) = match law {
        PlatformLaw::Passive => {
            let (q0, qd0) = initial_state::<_, PlatformDrive<K>, K, N>(sys, None, req, &violation)?;
            reduced_run::<_, _, K, N, 0, NVF, SF>(&Reduced::new(sys, &Free), q0, qd0, req)?
        }
        PlatformLaw::Driven(d) => {
            let (q0, qd0) = initial_state::<_, _, K, N>(sys, Some(d), req, &violation)?;
            reduced_run::<_, _, K, N, 2, NVD, SD>(&Reduced::new(sys, d), q0, qd0, req)?
        }
    };
    let momenta = |q: &SVector<f64, N>, qd: &SVector<f64, N>| (0..K).filter_map(|i| sys.momenta(i, q, qd)).collect();
    Ok(Simulation {
        samples: samples_of::<_, K, N>(sys, states, &momenta)?,
        stats,
    })
}

/// Integrates a reduced system from `(q0, q̇0)` and returns the sampled states `(t, q, q̇)`.
fn reduced_run<Sys, L, const K: usize, const N: usize, const NS: usize, const NV: usize, const S: usize>(
    red: &Reduced<'_, Sys, L, N, K, NS, NV>,
    q0: SVector<f64, N>,
    qd0: SVector<f64, N>,
    req: &Request<N>,
) -> Result<(crate::ode::OdeStats, Vec<State<N>>), SimulationError>
where
    Sys: QuasiVelocities<N, K, NV>,
    L: ServoLaw<N, NS>,
{
    let system_error = |t: f64| move |e| SimulationError::Integration(crate::ode::OdeError::System { t, source: e });
    let nu0 = red.quasi_velocities(&q0, &qd0).map_err(system_error(0.0))?;
    let mut y0 = [0.0; S];
    for i in 0..N {
        y0[i] = q0[i];
    }
    for i in 0..NV {
        y0[N + i] = nu0[i];
    }
    let mut sampler = crate::ode::Sampler::<S>::new(req.times.clone());
    let stats = crate::ode::integrate(red, 0.0, y0, req.t_end, &req.ode, &mut sampler)?.stats;
    let states = sampler
        .samples
        .iter()
        .map(|(t, y)| {
            let (mut q, nu) = reduced::split::<N, NV, S>(y);
            let v = red.velocities(*t, &q, &nu);
            if let Some(p) = red.law().positions(*t, &q) {
                for i in 0..NS {
                    q[N - NS + i] = p[i];
                }
            }
            (*t, q, v)
        })
        .collect();
    Ok((stats, states))
}

/// [`simulate_reduced`] for one beanie.
///
/// # Errors
/// As [`simulate`].
pub fn simulate_one_reduced(
    sys: &Beanies<1>,
    law: &PlatformLaw<1>,
    req: &Request<6>,
) -> Result<Simulation, SimulationError> {
    simulate_reduced::<1, 6, 3, 9, 5, 11>(sys, law, req)
}

/// [`simulate_reduced`] for two beanies on one platform.
///
/// # Errors
/// As [`simulate`].
pub fn simulate_two_reduced(
    sys: &Beanies<2>,
    law: &PlatformLaw<2>,
    req: &Request<10>,
) -> Result<Simulation, SimulationError> {
    simulate_reduced::<2, 10, 6, 16, 8, 18>(sys, law, req)
}

/// The forward momentum of one beanie at the requested times.
#[derive(Debug, Clone, PartialEq)]
pub struct ForwardMomentum {
    /// `(t, J_LT)` at the request's times.
    pub samples: Vec<(f64, f64)>,
    /// Integrator counters.
    pub stats: crate::ode::OdeStats,
}

/// The equations of one beanie on a platform driven by a rotated law, on `[φ, u, θ̇, φ̇]`: the
/// rotor angle, then the quasi-velocities (forward speed relative to the platform, heading
/// rate, rotor rate).
///
/// Under the rotated laws the platform turns with the beanie, so the equations in
/// quasi-velocities depend neither on the beanie's position and heading nor on the platform's
/// position: [`reduced::Ignoring`] at the identity pose keeps the rotor angle alone.
pub type Shape<'a> = reduced::Ignoring<'a, Beanies<1>, PlatformDrive<1>, 6, 1, 2, 3, 1>;

/// The [`Shape`] equations of `sys` under `drive`; `None` for the fixed-axis law, under which
/// the heading matters.
pub fn shape_system<'a>(sys: &'a Beanies<1>, drive: &'a PlatformDrive<1>) -> Option<Shape<'a>> {
    if drive.law() == DriveLaw::FixedSine {
        return None;
    }
    reduced::Ignoring::new(Reduced::new(sys, drive), SVector::zeros(), [3])
}

/// `J_LT` at time `t` and [`Shape`] state `y = [φ, u, θ̇, φ̇]` (the absolute forward velocity,
/// platform included, times `m`): `NaN` when it is not finite.
pub fn shape_momentum(shape: &Shape<'_>, sys: &Beanies<1>, t: f64, y: &[f64; 4]) -> f64 {
    let (q_r, nu) = Shape::split(y);
    let q = shape.configuration(&q_r);
    let v = shape.reduced().velocities(t, &q, &nu);
    sys.momenta(0, &q, &v).map_or(f64::NAN, |m| m.j_lt)
}

/// The forward momentum `J_LT` of one beanie on a driven platform at the request's times,
/// from the smallest system that determines it: [`Shape`] under the rotated laws; under the
/// fixed-axis law the heading matters, and the run is [`simulate_one_reduced`]'s. The
/// frequency sweeps use this; the tests hold it to [`simulate_one`].
///
/// # Errors
/// As [`simulate`].
pub fn forward_momentum(
    sys: &Beanies<1>,
    drive: &PlatformDrive<1>,
    req: &Request<6>,
) -> Result<ForwardMomentum, SimulationError> {
    let Some(shape) = shape_system(sys, drive) else {
        let sim = simulate_one_reduced(sys, &PlatformLaw::Driven(*drive), req)?;
        let samples = sim
            .samples
            .iter()
            .map(|s| (s.t, s.momenta.first().map_or(f64::NAN, |m| m.j_lt)))
            .collect();
        return Ok(ForwardMomentum {
            samples,
            stats: sim.stats,
        });
    };
    let violation = |i: usize, residual| SimulationError::ConstraintViolation {
        beanie: i + 1,
        residual,
    };
    let (q0, qd0) = initial_state::<_, _, 1, 6>(sys, Some(drive), req, &violation)?;
    let system_error = |t: f64| move |e| SimulationError::Integration(crate::ode::OdeError::System { t, source: e });
    let nu0 = shape.reduced().quasi_velocities(&q0, &qd0).map_err(system_error(0.0))?;
    let y0: [f64; 4] = shape.state(&q0, &nu0);
    let mut sampler = crate::ode::Sampler::<4>::new(req.times.clone());
    let stats = crate::ode::integrate(&shape, 0.0, y0, req.t_end, &req.ode, &mut sampler)?.stats;
    let samples = sampler
        .samples
        .iter()
        .map(|(t, y)| {
            let j = shape_momentum(&shape, sys, *t, y);
            if j.is_finite() {
                Ok((*t, j))
            } else {
                Err(SimulationError::NotRepresentable {
                    quantity: "momentum",
                    t: *t,
                })
            }
        })
        .collect::<Result<_, _>>()?;
    Ok(ForwardMomentum { samples, stats })
}

/// Rates of the nonholonomic momenta and of the rotor speed.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct MomentumRates {
    /// `dJ/dt`.
    pub momenta: Momenta,
    /// `α̇ = φ̈` (`None` for the printed equations, which do not give it).
    pub alpha: Option<f64>,
}

impl BeanieParams {
    /// `d = m(B + C) + M(m a² + B + C)`.
    pub fn d(&self, platform_mass: f64) -> f64 {
        self.m * (self.b + self.c) + platform_mass * (self.m * self.a * self.a + self.b + self.c)
    }

    /// The heading rate `θ̇ = ((m + M) w' − m a J_Y) / d`, `w' = J_RW − B α`, of a beanie on a
    /// free platform.
    pub fn heading_rate(&self, platform_mass: f64, j: &Momenta, alpha: f64) -> f64 {
        let (m, mm) = (self.m, platform_mass);
        ((m + mm) * (j.j_rw - self.b * alpha) - m * self.a * j.j_y) / self.d(platform_mass)
    }

    /// The evolution of the nonholonomic momenta on a free platform, derived from the
    /// Lagrange–d'Alembert equations (checked against them in the tests):
    ///
    /// ```text
    /// J̇_LT = m θ̇ ((B + C) J_Y + M a w') / d      J̇_RW = −a θ̇ J_LT
    /// J̇_X  =  θ̇ J_Y                             J̇_Y  = −θ̇ J_X
    /// α̇ = −d k φ / D + (a B θ̇ / D) ((m + M) J_LT − m J_X),   D = B(m M a² + C(m + M))
    /// ```
    ///
    /// The paper's printed J̇_LT, J̇_RW and J̇_Y agree with these; its J̇_X has the wrong sign
    /// on the `w'` term (so `J_X² + J_Y²` would not be conserved).
    pub fn evolution(&self, platform_mass: f64, j: &Momenta, alpha: f64, phi: f64) -> MomentumRates {
        let (m, b, c, k, a, mm) = (self.m, self.b, self.c, self.k, self.a, platform_mass);
        let d = self.d(mm);
        let big_d = b * (m * mm * a * a + c * (m + mm));
        let wp = j.j_rw - b * alpha;
        let th = self.heading_rate(mm, j, alpha);
        MomentumRates {
            momenta: Momenta {
                j_lt: m * th * ((b + c) * j.j_y + mm * a * wp) / d,
                j_rw: -a * th * j.j_lt,
                j_x: th * j.j_y,
                j_y: -th * j.j_x,
            },
            alpha: Some(-d * k * phi / big_d + a * b * th / big_d * ((m + mm) * j.j_lt - m * j.j_x)),
        }
    }

    /// The paper's Eq. evoeqns exactly as printed.
    pub fn printed_evolution(&self, platform_mass: f64, j: &Momenta, alpha: f64) -> MomentumRates {
        let (m, b, c, a, mm) = (self.m, self.b, self.c, self.a, platform_mass);
        let d = self.d(mm);
        let wp = j.j_rw - b * alpha;
        MomentumRates {
            momenta: Momenta {
                j_lt: -m * ((b + c) * j.j_y + mm * a * wp) * (m * a * j.j_y - (m + mm) * wp) / (d * d),
                j_rw: a * j.j_lt * (m * a * j.j_y - (m + mm) * wp) / d,
                j_x: -j.j_y * (m * a * j.j_y + (m + mm) * wp) / d,
                j_y: -j.j_x * (-m * a * j.j_y + (m + mm) * wp) / d,
            },
            alpha: None,
        }
    }
}
