//! Gaits (closed shape trajectories), their exact SE(2) reconstruction, body-frame loop
//! integrals and Stokes estimates.
//!
//! A gait is a closed curve in shape space parameterised by its phase `s ∈ [0, 2π)`, run at an
//! angular frequency `ω`: `b(t) = b̂(ωt)`. Everything geometric about it (net displacement,
//! loop integrals, Stokes estimates, crossings of the singular set) depends on the curve only,
//! so it is computed in phase, and `ω` merely rescales time: any finite `ω > 0` gives the same
//! displacement, bit for bit.
//!
//! * [`Gait`]: a phase-parameterised shape curve, generic over the scalar (derivatives by AD);
//!   [`EllipseGait`] (`α1 = c1 + B1 cos s`, `α2 = c2 + B2 cos(s − φ)`), [`FourierGait`], and
//!   [`Reversed`].
//! * [`velocity`]: the fiber velocity per unit phase `−A(b(s)) b'(s)` along a gait, with
//!   removable singular-set crossings evaluated exactly and non-removable ones reported.
//! * [`reconstruct()`]: `dg/ds = T_eL_g ξ` over one cycle from `g(0) = e`, and `−∮A`.
//! * [`stokes()`]: `∬(−dA)` and `∬(−dA + [A1, A2])` over the enclosed region.

// Indexing cannot panic here: shape vectors indexed below their const dimension NB.
#![allow(clippy::indexing_slicing)]

pub mod optimize;
pub mod push;
pub mod reconstruct;
pub mod spectral;
pub mod stokes;
pub mod velocity;

use crate::Scalar;
use nalgebra::SVector;
use std::f64::consts::TAU;

pub use push::{Pushed, push, push_each};
pub use reconstruct::{GaitOutcome, reconstruct, reconstruct_integrated, trajectory};
pub use stokes::{StokesEstimate, StokesStatus, stokes};
pub use velocity::{Crossing, GaitError, GaitVelocity};

/// A closed trajectory in an `NB`-dimensional shape space: a `2π`-periodic curve of its phase
/// `s`, traversed at angular frequency `ω` (`s = ωt`).
pub trait Gait<const NB: usize>: Sync {
    /// The angular frequency `ω > 0` (its period `2π/ω` is finite).
    fn omega(&self) -> f64;

    /// `(b(s), db/ds)` at phase `s`.
    fn at_phase<T: Scalar>(&self, s: T) -> (SVector<T, NB>, SVector<T, NB>);

    /// Samples per cycle when scanning the gait for singular-set crossings (more for gaits with
    /// higher harmonics).
    fn scan_samples(&self) -> usize {
        64
    }

    /// The period `T = 2π/ω`.
    fn period(&self) -> f64 {
        TAU / self.omega()
    }

    /// `b(s)` at phase `s`.
    fn shape_at_phase<T: Scalar>(&self, s: T) -> SVector<T, NB> {
        self.at_phase(s).0
    }

    /// `b(t)` at time `t`.
    fn shape<T: Scalar>(&self, t: T) -> SVector<T, NB> {
        self.at_phase(t * T::cst(self.omega())).0
    }

    /// `(b(t), ḃ(t))` at time `t`.
    fn state<T: Scalar>(&self, t: T) -> (SVector<T, NB>, SVector<T, NB>) {
        let w = self.omega();
        let (b, db) = self.at_phase(t * T::cst(w));
        (b, db * T::cst(w))
    }
}

/// A gait that cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InvalidGait {
    /// A coefficient is NaN or infinite.
    #[error("invalid gait: the {what} must be finite, got {values:?}")]
    NonFinite {
        /// Which coefficients.
        what: &'static str,
        /// Their values.
        values: Vec<f64>,
    },
    /// The frequency is not positive, or its period `2π/ω` is not a finite number.
    #[error("invalid gait: the frequency must be positive with a finite period 2π/ω, got ω = {omega:?}")]
    Frequency {
        /// The rejected frequency.
        omega: f64,
    },
    /// All oscillating coefficients vanish.
    #[error("invalid gait: every amplitude is zero, so the gait does not move")]
    Motionless,
    /// A coefficient vector does not hold `NB (2N + 1)` numbers.
    #[error("invalid gait: {len} coefficients do not form a Fourier gait in {joints} joints (NB (2N + 1) numbers)")]
    Coefficients {
        /// Numbers given.
        len: usize,
        /// Joints.
        joints: usize,
    },
    /// Cosine and sine harmonics do not match.
    #[error("invalid gait: {cos} cosine but {sin} sine harmonics")]
    Harmonics {
        /// Cosine harmonics given.
        cos: usize,
        /// Sine harmonics given.
        sin: usize,
    },
}

fn finite_all(what: &'static str, v: &[f64]) -> Result<(), InvalidGait> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(InvalidGait::NonFinite {
            what,
            values: v.to_vec(),
        })
    }
}

/// Accepts `ω > 0` with a finite period.
///
/// # Errors
/// [`InvalidGait::Frequency`] for `ω ≤ 0`, NaN, or a period `2π/ω` that overflows.
pub fn check_omega(omega: f64) -> Result<f64, InvalidGait> {
    if omega > 0.0 && omega.is_finite() && (TAU / omega).is_finite() {
        Ok(omega)
    } else {
        Err(InvalidGait::Frequency { omega })
    }
}

/// The elliptical gait family `α1 = c1 + B1 cos s`, `α2 = c2 + B2 cos(s − φ)`, `s = ωt`.
///
/// ```
/// use locomech::gait::{EllipseGait, Gait};
/// let g = EllipseGait::new([0.0, 0.0], [1.0, 1.0], std::f64::consts::FRAC_PI_2, 1.0).unwrap();
/// let b = g.shape(0.0_f64);
/// assert_eq!(b[0], 1.0);
/// assert!(b[1].abs() < 1e-15);
/// assert!(EllipseGait::new([0.0, 0.0], [0.0, 0.0], 1.0, 1.0).is_err());
/// ```
///
/// Its fields are private, so the checks cannot be bypassed:
///
/// ```compile_fail
/// let g = locomech::gait::EllipseGait { center: [0.0; 2], amplitude: [0.0; 2], phase: 0.0, omega: -1.0 };
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "EllipseSpec"))]
pub struct EllipseGait {
    center: [f64; 2],
    amplitude: [f64; 2],
    phase: f64,
    omega: f64,
    /// `(sin φ, cos φ)`, computed once.
    #[cfg_attr(feature = "serde", serde(skip_serializing))]
    phase_sin_cos: (f64, f64),
}

/// The unvalidated fields of an [`EllipseGait`] (its serialised form).
#[derive()]
#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
struct EllipseSpec {
    center: [f64; 2],
    amplitude: [f64; 2],
    phase: f64,
    omega: f64,
}

#[cfg(feature = "serde")]
impl TryFrom<EllipseSpec> for EllipseGait {
    type Error = InvalidGait;
    fn try_from(s: EllipseSpec) -> Result<Self, InvalidGait> {
        Self::new(s.center, s.amplitude, s.phase, s.omega)
    }
}

impl EllipseGait {
    /// A new elliptical gait: all values finite, `ω > 0` with a finite period, not both
    /// amplitudes zero.
    ///
    /// # Errors
    /// [`InvalidGait`] naming the offending values.
    pub fn new(center: [f64; 2], amplitude: [f64; 2], phase: f64, omega: f64) -> Result<Self, InvalidGait> {
        finite_all("centre", &center)?;
        finite_all("amplitudes", &amplitude)?;
        finite_all("phase", &[phase])?;
        check_omega(omega)?;
        if amplitude == [0.0, 0.0] {
            return Err(InvalidGait::Motionless);
        }
        Ok(Self {
            center,
            amplitude,
            phase,
            omega,
            phase_sin_cos: crate::scalar::sin_cos(phase),
        })
    }

    /// A gait from constants known to be valid (the paper's gaits).
    pub(crate) fn from_valid_parts(center: [f64; 2], amplitude: [f64; 2], phase: f64, omega: f64) -> Self {
        Self {
            center,
            amplitude,
            phase,
            omega,
            phase_sin_cos: crate::scalar::sin_cos(phase),
        }
    }

    /// The centre `(c1, c2)`.
    pub fn center(&self) -> [f64; 2] {
        self.center
    }

    /// The amplitudes `(B1, B2)`.
    pub fn amplitude(&self) -> [f64; 2] {
        self.amplitude
    }

    /// The phase lag `φ` of `α2` behind `α1`.
    pub fn phase(&self) -> f64 {
        self.phase
    }

    /// The same curve run at another frequency.
    ///
    /// # Errors
    /// [`InvalidGait::Frequency`] for an unusable `ω`.
    pub fn with_omega(&self, omega: f64) -> Result<Self, InvalidGait> {
        Ok(Self {
            omega: check_omega(omega)?,
            ..*self
        })
    }
}

impl Gait<2> for EllipseGait {
    fn omega(&self) -> f64 {
        self.omega
    }
    /// An ellipse crosses a curve a few times per cycle; close pairs of roots are caught by
    /// refining minima of the singularity measure.
    fn scan_samples(&self) -> usize {
        32
    }
    fn at_phase<T: Scalar>(&self, s: T) -> (SVector<T, 2>, SVector<T, 2>) {
        let (s1, c1) = s.sincos();
        // s − φ by the addition formulas (one sine/cosine pair per call)
        let (sp, cp) = self.phase_sin_cos;
        let (s2, c2) = (s1 * T::cst(cp) - c1 * T::cst(sp), c1 * T::cst(cp) + s1 * T::cst(sp));
        let [b1, b2] = self.amplitude;
        (
            SVector::<T, 2>::new(
                T::cst(self.center[0]) + T::cst(b1) * c1,
                T::cst(self.center[1]) + T::cst(b2) * c2,
            ),
            SVector::<T, 2>::new(-T::cst(b1) * s1, -T::cst(b2) * s2),
        )
    }
}

/// A general Fourier-series gait `b_i(s) = m_i + Σ_k (a_{ik} cos ks + s_{ik} sin ks)`,
/// `s = ωt`.
///
/// ```
/// use locomech::gait::{EllipseGait, FourierGait, Gait};
/// let e = EllipseGait::new([0.1, 0.2], [0.3, 0.4], 1.0, 2.0).unwrap();
/// let f = FourierGait::from_ellipse(&e);
/// let (a, b) = (e.shape(0.7_f64), f.shape(0.7_f64));
/// assert!((a - b).norm() < 1e-15);
/// ```
///
/// ```compile_fail
/// let g = locomech::gait::FourierGait::<2> { mean: [0.0; 2], cos: vec![], sin: vec![[1.0; 2]], omega: 1.0 };
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "FourierSpec<NB>", bound = ""))]
pub struct FourierGait<const NB: usize> {
    #[cfg_attr(feature = "serde", serde(with = "serde_arrays"))]
    mean: [f64; NB],
    #[cfg_attr(feature = "serde", serde(with = "serde_array_vec"))]
    cos: Vec<[f64; NB]>,
    #[cfg_attr(feature = "serde", serde(with = "serde_array_vec"))]
    sin: Vec<[f64; NB]>,
    omega: f64,
}

/// The unvalidated fields of a [`FourierGait`] (its serialised form).
#[derive()]
#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
#[serde(bound = "")]
struct FourierSpec<const NB: usize> {
    #[serde(with = "serde_arrays")]
    mean: [f64; NB],
    #[serde(with = "serde_array_vec")]
    cos: Vec<[f64; NB]>,
    #[serde(with = "serde_array_vec")]
    sin: Vec<[f64; NB]>,
    omega: f64,
}

#[cfg(feature = "serde")]
impl<const NB: usize> TryFrom<FourierSpec<NB>> for FourierGait<NB> {
    type Error = InvalidGait;
    fn try_from(s: FourierSpec<NB>) -> Result<Self, InvalidGait> {
        Self::new(s.mean, s.cos, s.sin, s.omega)
    }
}

/// Serde for `[f64; N]` of any `N` (serde derives arrays only up to 32, and not generically).
#[cfg(feature = "serde")]
mod serde_arrays {
    use serde::{Deserialize, Deserializer, Serializer, de::Error, ser::SerializeSeq};
    pub fn serialize<S: Serializer, const N: usize>(v: &[f64; N], s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(N))?;
        for x in v {
            seq.serialize_element(x)?;
        }
        seq.end()
    }
    pub fn deserialize<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        v.as_slice()
            .try_into()
            .map_err(|_| D::Error::custom(format!("expected {N} numbers, got {}", v.len())))
    }
}

/// Serde for `Vec<[f64; N]>` of any `N`.
#[cfg(feature = "serde")]
mod serde_array_vec {
    use serde::{Deserialize, Deserializer, Serializer, de::Error, ser::SerializeSeq};
    pub fn serialize<S: Serializer, const N: usize>(v: &[[f64; N]], s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(v.len()))?;
        for x in v {
            seq.serialize_element(&x[..])?;
        }
        seq.end()
    }
    pub fn deserialize<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Vec<[f64; N]>, D::Error> {
        let v = Vec::<Vec<f64>>::deserialize(d)?;
        v.iter()
            .map(|h| {
                h.as_slice()
                    .try_into()
                    .map_err(|_| D::Error::custom(format!("expected {N} numbers per harmonic, got {}", h.len())))
            })
            .collect()
    }
}

impl<const NB: usize> FourierGait<NB> {
    /// A new Fourier gait: `cos` and `sin` hold the same number of harmonics (at least one
    /// non-zero coefficient), everything finite, `ω > 0` with a finite period.
    ///
    /// # Errors
    /// [`InvalidGait`] naming the offending values.
    pub fn new(mean: [f64; NB], cos: Vec<[f64; NB]>, sin: Vec<[f64; NB]>, omega: f64) -> Result<Self, InvalidGait> {
        finite_all("mean", &mean)?;
        if cos.len() != sin.len() {
            return Err(InvalidGait::Harmonics {
                cos: cos.len(),
                sin: sin.len(),
            });
        }
        for h in cos.iter().chain(sin.iter()) {
            finite_all("Fourier coefficients", h)?;
        }
        check_omega(omega)?;
        if cos.iter().chain(sin.iter()).flatten().all(|c| *c == 0.0) {
            return Err(InvalidGait::Motionless);
        }
        Ok(Self { mean, cos, sin, omega })
    }

    /// The one-harmonic gait `b_i(s) = c_i + B_i cos(s − φ_i)` (for two joints with `φ = (0, φ)`,
    /// the ellipse of [`EllipseGait`]).
    ///
    /// # Errors
    /// [`InvalidGait`] for non-finite values, a bad frequency, or all amplitudes zero.
    pub fn harmonic(
        center: [f64; NB],
        amplitude: [f64; NB],
        phases: [f64; NB],
        omega: f64,
    ) -> Result<Self, InvalidGait> {
        finite_all("amplitudes", &amplitude)?;
        finite_all("phases", &phases)?;
        let mut cos = [0.0; NB];
        let mut sin = [0.0; NB];
        for i in 0..NB {
            let (s, c) = phases[i].sin_cos();
            cos[i] = amplitude[i] * c;
            sin[i] = amplitude[i] * s;
        }
        Self::new(center, vec![cos], vec![sin], omega)
    }

    /// The mean shape.
    pub fn mean(&self) -> [f64; NB] {
        self.mean
    }

    /// Cosine coefficients of harmonics `k = 1, 2, …`.
    pub fn cos(&self) -> &[[f64; NB]] {
        &self.cos
    }

    /// Sine coefficients of harmonics `k = 1, 2, …`.
    pub fn sin(&self) -> &[[f64; NB]] {
        &self.sin
    }

    /// The number of harmonics.
    pub fn order(&self) -> usize {
        self.cos.len()
    }
}

impl FourierGait<2> {
    /// The ellipse `c + (B1 cos s, B2 cos(s − φ))` as a one-harmonic Fourier gait.
    pub fn from_ellipse(e: &EllipseGait) -> Self {
        let (s, c) = e.phase.sin_cos();
        FourierGait {
            mean: e.center,
            cos: vec![[e.amplitude[0], e.amplitude[1] * c]],
            sin: vec![[0.0, e.amplitude[1] * s]],
            omega: e.omega,
        }
    }
}

impl<const NB: usize> Gait<NB> for FourierGait<NB> {
    fn omega(&self) -> f64 {
        self.omega
    }
    fn scan_samples(&self) -> usize {
        32 * self.cos.len().max(1)
    }
    fn at_phase<T: Scalar>(&self, s: T) -> (SVector<T, NB>, SVector<T, NB>) {
        let mut b = SVector::<T, NB>::from_fn(|i, _| T::cst(self.mean[i]));
        let mut v = SVector::<T, NB>::zeros();
        // cos ks, sin ks by the recurrence of the addition formulas (one sine/cosine pair)
        let (s1, c1) = s.sincos();
        let (mut sk, mut ck) = (s1, c1);
        for (k, (c, sn)) in self.cos.iter().zip(&self.sin).enumerate() {
            let kf = T::cst((k + 1) as f64);
            for i in 0..NB {
                b[i] += T::cst(c[i]) * ck + T::cst(sn[i]) * sk;
                v[i] += kf * (T::cst(sn[i]) * ck - T::cst(c[i]) * sk);
            }
            let next = (sk * c1 + ck * s1, ck * c1 - sk * s1);
            sk = next.0;
            ck = next.1;
        }
        (b, v)
    }
}

/// A gait run backwards: `b_rev(s) = b(2π − s)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Reversed<G>(pub G);

impl<const NB: usize, G: Gait<NB>> Gait<NB> for Reversed<G> {
    fn omega(&self) -> f64 {
        self.0.omega()
    }
    fn scan_samples(&self) -> usize {
        self.0.scan_samples()
    }
    fn at_phase<T: Scalar>(&self, s: T) -> (SVector<T, NB>, SVector<T, NB>) {
        let (b, v) = self.0.at_phase(T::cst(TAU) - s);
        (b, -v)
    }
}
