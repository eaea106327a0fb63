//! Gaits (closed shape trajectories), their exact SE(2) reconstruction, body-frame loop
//! integrals and Stokes estimates.
//!
//! * [`Gait`]: a periodic shape trajectory, generic over the scalar (derivatives by AD);
//!   [`EllipseGait`] (`α1 = c1 + B1 cos ωt`, `α2 = c2 + B2 cos(ωt − φ)`), [`FourierGait`], and
//!   [`Reversed`].
//! * [`velocity`]: the fiber velocity `−A(b(t)) ḃ(t)` along a gait, with removable
//!   singular-set crossings evaluated exactly and non-removable ones reported.
//! * [`reconstruct`]: `ġ = T_eL_g ξ` over one period from `g(0) = e`, and `−∮A`.
//! * [`stokes`]: `∬(−dA)` and `∬(−dA + [A1, A2])` over the enclosed region.

pub mod push;
pub mod reconstruct;
pub mod stokes;
pub mod velocity;

use crate::Scalar;
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

pub use push::{Pushed, push};
pub use reconstruct::{GaitOutcome, reconstruct, trajectory};
pub use stokes::{StokesEstimate, stokes};
pub use velocity::{Crossing, GaitError, GaitVelocity};

/// A periodic trajectory in an `NB`-dimensional shape space.
pub trait Gait<const NB: usize>: Sync {
    /// The period `T`.
    fn period(&self) -> f64;
    /// `b(t)`.
    fn shape<T: Scalar>(&self, t: T) -> SVector<T, NB>;
    /// `ḃ(t)`.
    fn velocity<T: Scalar>(&self, t: T) -> SVector<T, NB>;
    /// Samples per period when scanning the gait for singular-set crossings (more for gaits
    /// with higher harmonics).
    fn scan_samples(&self) -> usize {
        64
    }
    /// `(b(t), ḃ(t))` together (implementations share their trigonometry).
    fn state<T: Scalar>(&self, t: T) -> (SVector<T, NB>, SVector<T, NB>) {
        (self.shape(t), self.velocity(t))
    }
}

/// The elliptical gait family `α1 = c1 + B1 cos ωt`, `α2 = c2 + B2 cos(ωt − φ)`.
///
/// ```
/// use locomech::gait::{EllipseGait, Gait};
/// let g = EllipseGait::new([0.0, 0.0], [1.0, 1.0], std::f64::consts::FRAC_PI_2, 1.0).unwrap();
/// let b = g.shape(0.0_f64);
/// assert_eq!(b[0], 1.0);
/// assert!(b[1].abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EllipseGait {
    /// Centre `(c1, c2)`.
    pub center: [f64; 2],
    /// Amplitudes `(B1, B2)`.
    pub amplitude: [f64; 2],
    /// Phase lag `φ` of `α2` behind `α1`.
    pub phase: f64,
    /// Angular frequency `ω`.
    pub omega: f64,
}

/// A gait that cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid gait: {reason}")]
pub struct InvalidGait {
    /// What is wrong.
    pub reason: String,
}

fn finite_all(name: &str, v: &[f64]) -> Result<(), InvalidGait> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(InvalidGait {
            reason: format!("{name} must be finite, got {v:?}"),
        })
    }
}

impl EllipseGait {
    /// A new elliptical gait; `omega > 0`, all values finite.
    pub fn new(center: [f64; 2], amplitude: [f64; 2], phase: f64, omega: f64) -> Result<Self, InvalidGait> {
        finite_all("the centre", &center)?;
        finite_all("the amplitudes", &amplitude)?;
        finite_all("the phase", &[phase])?;
        if !(omega > 0.0 && omega.is_finite()) {
            return Err(InvalidGait {
                reason: format!("the frequency must be positive and finite, got {omega}"),
            });
        }
        if amplitude == [0.0, 0.0] {
            return Err(InvalidGait {
                reason: "both amplitudes are zero: the gait does not move".into(),
            });
        }
        Ok(Self {
            center,
            amplitude,
            phase,
            omega,
        })
    }
}

impl Gait<2> for EllipseGait {
    fn period(&self) -> f64 {
        std::f64::consts::TAU / self.omega
    }
    /// An ellipse crosses a curve a few times per period; close pairs of roots are caught by
    /// refining minima of the singularity measure.
    fn scan_samples(&self) -> usize {
        32
    }
    fn shape<T: Scalar>(&self, t: T) -> SVector<T, 2> {
        self.state(t).0
    }
    fn velocity<T: Scalar>(&self, t: T) -> SVector<T, 2> {
        let wt = t * T::cst(self.omega);
        SVector::<T, 2>::new(
            -T::cst(self.amplitude[0] * self.omega) * wt.sin(),
            -T::cst(self.amplitude[1] * self.omega) * (wt - T::cst(self.phase)).sin(),
        )
    }
    fn state<T: Scalar>(&self, t: T) -> (SVector<T, 2>, SVector<T, 2>) {
        let wt = t * T::cst(self.omega);
        let (s1, c1) = wt.sincos();
        // wt − φ by the addition formulas (one sine/cosine pair per call)
        let (sp, cp) = crate::fastmath::sin_cos(self.phase);
        let (s2, c2) = (s1 * T::cst(cp) - c1 * T::cst(sp), c1 * T::cst(cp) + s1 * T::cst(sp));
        let [b1, b2] = self.amplitude;
        let w = self.omega;
        (
            SVector::<T, 2>::new(
                T::cst(self.center[0]) + T::cst(b1) * c1,
                T::cst(self.center[1]) + T::cst(b2) * c2,
            ),
            SVector::<T, 2>::new(-T::cst(b1 * w) * s1, -T::cst(b2 * w) * s2),
        )
    }
}

/// A general Fourier-series gait
/// `b_i(t) = m_i + Σ_k (a_{ik} cos kωt + s_{ik} sin kωt)`.
#[derive(Debug, Clone, PartialEq)]
pub struct FourierGait<const NB: usize> {
    /// Mean shape `m`.
    pub mean: [f64; NB],
    /// Harmonic `k = 1, 2, …`: cosine coefficients per shape coordinate.
    pub cos: Vec<[f64; NB]>,
    /// Harmonic `k = 1, 2, …`: sine coefficients per shape coordinate.
    pub sin: Vec<[f64; NB]>,
    /// Fundamental angular frequency `ω`.
    pub omega: f64,
}

impl<const NB: usize> FourierGait<NB> {
    /// A new Fourier gait; `cos` and `sin` must have the same number of harmonics.
    pub fn new(mean: [f64; NB], cos: Vec<[f64; NB]>, sin: Vec<[f64; NB]>, omega: f64) -> Result<Self, InvalidGait> {
        finite_all("the mean", &mean)?;
        if cos.len() != sin.len() {
            return Err(InvalidGait {
                reason: format!("{} cosine but {} sine harmonics", cos.len(), sin.len()),
            });
        }
        for h in cos.iter().chain(sin.iter()) {
            finite_all("the Fourier coefficients", h)?;
        }
        if !(omega > 0.0 && omega.is_finite()) {
            return Err(InvalidGait {
                reason: format!("the frequency must be positive and finite, got {omega}"),
            });
        }
        Ok(Self { mean, cos, sin, omega })
    }

    /// The ellipse `c + (B1 cos ωt, B2 cos(ωt − φ))` as a one-harmonic Fourier gait.
    pub fn from_ellipse(e: &EllipseGait) -> FourierGait<2> {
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
    fn period(&self) -> f64 {
        std::f64::consts::TAU / self.omega
    }
    fn scan_samples(&self) -> usize {
        32 * self.cos.len().max(1)
    }
    fn shape<T: Scalar>(&self, t: T) -> SVector<T, NB> {
        let mut b = SVector::<T, NB>::from_fn(|i, _| T::cst(self.mean[i]));
        for (k, (c, s)) in self.cos.iter().zip(&self.sin).enumerate() {
            let (sk, ck) = (t * T::cst(self.omega * (k + 1) as f64)).sin_cos();
            for i in 0..NB {
                b[i] += T::cst(c[i]) * ck + T::cst(s[i]) * sk;
            }
        }
        b
    }
    fn velocity<T: Scalar>(&self, t: T) -> SVector<T, NB> {
        let mut v = SVector::<T, NB>::zeros();
        for (k, (c, s)) in self.cos.iter().zip(&self.sin).enumerate() {
            let w = self.omega * (k + 1) as f64;
            let (sk, ck) = (t * T::cst(w)).sin_cos();
            for i in 0..NB {
                v[i] += T::cst(-c[i] * w) * sk + T::cst(s[i] * w) * ck;
            }
        }
        v
    }
}

/// A gait run backwards: `b_rev(t) = b(T − t)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Reversed<G>(pub G);

impl<const NB: usize, G: Gait<NB>> Gait<NB> for Reversed<G> {
    fn period(&self) -> f64 {
        self.0.period()
    }
    fn scan_samples(&self) -> usize {
        self.0.scan_samples()
    }
    fn shape<T: Scalar>(&self, t: T) -> SVector<T, NB> {
        self.0.shape(T::cst(self.0.period()) - t)
    }
    fn velocity<T: Scalar>(&self, t: T) -> SVector<T, NB> {
        -self.0.velocity(T::cst(self.0.period()) - t)
    }
}
