//! Why the forward momentum of a beanie on a shaken platform grows only in a band of
//! frequencies: the small-amplitude theory, computed from the engine's own equations.
//!
//! Under a rotated platform law `(x_p, y_p) = Rot(θ)(0, A sin ωt)` the beanie's equations live
//! on `y = [φ, u, θ̇, φ̇]` ([`Shape`]). At `A = 0` the rest state `y = 0` is an equilibrium. To
//! first order in `A` the fast variables obey a linear system forced at `ω`,
//!
//! ```text
//! ẏ₁ = L y₁ + b_c cos ωt + b_s sin ωt,      L = ∂F/∂y (0),  b = ∂F/∂A (t, 0),
//! ```
//!
//! whose periodic response is `y₁ = Re(Y e^{iωt})`, `(iω − L) Y = b_c − i b_s`; it exists unless
//! `iω` is an eigenvalue of `L` (a resonance). The forward speed has no linear part: its rate is
//! quadratic, so on the periodic response `J_LT` drifts at the period-averaged rate
//!
//! ```text
//! ⟨J̇_LT⟩ = g(ω) A²,      g(ω) = m ⟨½ ∂²/∂ε² F_u(t, ε y₁(t); A = ε)⟩,
//! ```
//!
//! (`J_LT = m (u + ṗ·e₁)` and the platform term is periodic, so it does not drift). `L`, `b`
//! and the second derivative are central differences of the engine's right-hand side, taken
//! in the beanie's own units (mass `m`, length `a`, time `√(m a²/k)`) where every entry is of
//! moderate size; each is checked by a second step size. The band is where `g > 0`, located
//! from the sign changes of `g` alone; docs/theory.md derives the closed forms the tests
//! compare with (`g ∝ (ω² − ω_mod²)/(ω² − ω_nat²)`, so the band is `[ω_nat, ω_mod]`).
//!
//! [`Shape`]: crate::system::beanie::Shape

// Indexing cannot panic here: fixed four-component states and 4 × 4 matrices.
#![allow(clippy::indexing_slicing)]

use crate::analysis::floquet::{FloquetError, PeriodicOrbit, shoot};
use crate::analysis::frequency::simpson_mean;
use crate::dynamics::DynamicsError;
use crate::ode::{OdeError, OdeOptions, OdeSystem, Sampler, integrate, linspace};
use crate::param::{InvalidParameter, positive};
use crate::system::beanie::{BeanieParams, Beanies, DriveLaw, PlatformDrive, Shape, shape_momentum, shape_system};
use nalgebra::{Complex, Matrix4, Vector4};
use std::f64::consts::TAU;

/// The components of the shape state `[φ, u, θ̇, φ̇]`.
const U: usize = 1;

/// Phases per period for the averages (the integrands are trigonometric polynomials of low
/// degree, so the trapezoidal rule is exact well before this).
const NODES: usize = 32;

/// Why an analysis cannot be made or did not converge.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BandError {
    /// A parameter is out of range.
    #[error(transparent)]
    Parameter(#[from] InvalidParameter),
    /// The law is not one the theory covers.
    #[error(
        "the band theory needs a rotated platform law (the platform turns with the beanie); under the fixed-axis law the heading enters the equations"
    )]
    FixedAxis,
    /// The frequency is at a resonance of the linearised beanie.
    #[error(
        "ω = {omega} is at the resonance ω_r = {resonance} of the beanie linearised at rest, where its small-amplitude response is unbounded"
    )]
    Resonance {
        /// The frequency asked for.
        omega: f64,
        /// The resonance.
        resonance: f64,
    },
    /// The parameters span too many orders of magnitude for double precision.
    #[error(
        "the parameters are too extreme: {quantity} is {value:e}, outside the range the equations resolve in double precision"
    )]
    OutOfRange {
        /// Which quantity.
        quantity: &'static str,
        /// Its value.
        value: f64,
    },
    /// A derivative of the engine's equations is not resolved by its finite differences.
    #[error("the linearisation did not converge: {what} changes by {residual:e} (relative) between step sizes")]
    NotConverged {
        /// Which derivative.
        what: &'static str,
        /// The relative change between the two step sizes.
        residual: f64,
    },
    /// The rate has no single interval of growth in the frequencies searched.
    #[error("no single band of growth: {reason}")]
    NoBand {
        /// What was found.
        reason: String,
    },
    /// The engine's equations failed.
    #[error("the equations of motion failed")]
    Engine(#[from] DynamicsError),
    /// A simulation failed.
    #[error("the simulation failed")]
    Integration(#[from] OdeError<DynamicsError>),
    /// A long run is too short to fit a growth law.
    #[error("T = {t_end} is too short: the fit needs at least 100 forcing periods, T ≥ {minimum}")]
    TooShort {
        /// The final time asked for.
        t_end: f64,
        /// The shortest accepted.
        minimum: f64,
    },
    /// The orbit is so unstable that its period map leaves double precision.
    #[error(
        "the undulation at J_LT = {j_lt} is too unstable to shoot: a perturbation grows by e^{efolds:.0} per period (the wheel leads), beyond double precision"
    )]
    TooUnstable {
        /// The momentum asked for.
        j_lt: f64,
        /// The largest growth exponent times the period.
        efolds: f64,
    },
    /// No periodic orbit was found.
    #[error(transparent)]
    Orbit(#[from] FloquetError<DynamicsError>),
}

/// A beanie in its own units: mass `m`, length `a`, time `τ = √(m a²/k)`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Units {
    /// The beanie with `m = a = k = 1`.
    hat: BeanieParams,
    /// `m`.
    mass: f64,
    /// `a`.
    length: f64,
    /// `τ`.
    time: f64,
}

impl Units {
    fn new(p: &BeanieParams) -> Result<Self, BandError> {
        let p = BeanieParams::new(p.m, p.b, p.c, p.k, p.a)?;
        let time = in_range("the time unit √(m a²/k)", (p.m / p.k).sqrt() * p.a)?;
        let inertia = |name, v: f64| within(name, v / p.m / p.a / p.a, MAX_RATIO);
        Ok(Self {
            hat: BeanieParams {
                m: 1.0,
                b: inertia("B/(m a²)", p.b)?,
                c: inertia("C/(m a²)", p.c)?,
                k: 1.0,
                a: 1.0,
            },
            mass: p.m,
            length: p.a,
            time,
        })
    }

    /// A frequency in the beanie's units.
    fn omega_hat(&self, omega: f64) -> Result<f64, BandError> {
        positive("omega", omega)?;
        within("ω √(m a²/k)", omega * self.time, MAX_RATIO.sqrt())
    }

    /// A forward momentum in the beanie's units.
    fn momentum_hat(&self, j_lt: f64) -> Result<f64, BandError> {
        let j = crate::param::finite("J_LT", j_lt)? / (self.mass * self.length / self.time);
        if j.abs() > MAX_RATIO.sqrt() || !j.is_finite() {
            return Err(BandError::OutOfRange {
                quantity: "J_LT √(m a²/k)/(m a)",
                value: j,
            });
        }
        Ok(if j.abs() < f64::MIN_POSITIVE { 0.0 } else { j })
    }
}

/// The base state `[φ, u, θ̇, φ̇] = [0, u, 0, 0]`: rest relative to the platform for `u = 0`,
/// steady forward motion otherwise (an equilibrium of the unforced equations).
fn base(u: f64) -> [f64; 4] {
    [0.0, u, 0.0, 0.0]
}

/// How far from the beanie's own units a ratio (inertia, squared frequency or momentum) may be:
/// beyond, the engine's equations lose their digits.
const MAX_RATIO: f64 = 1e12;

/// A positive value within `[1/max, max]`, else [`BandError::OutOfRange`].
fn within(quantity: &'static str, value: f64, max: f64) -> Result<f64, BandError> {
    if value.is_finite() && value >= 1.0 / max && value <= max {
        Ok(value)
    } else {
        Err(BandError::OutOfRange { quantity, value })
    }
}

/// A finite, normal (or zero) value, else [`BandError::OutOfRange`].
fn in_range(quantity: &'static str, value: f64) -> Result<f64, BandError> {
    if value.is_finite() && (value == 0.0 || value.abs() >= f64::MIN_POSITIVE) {
        Ok(value)
    } else {
        Err(BandError::OutOfRange { quantity, value })
    }
}

/// The engine's right-hand side on `[φ, u, θ̇, φ̇]` for a unit beanie (`m = a = k = 1`).
#[derive(Debug)]
struct Engine {
    sys: Beanies<1>,
    law: DriveLaw,
}

impl Engine {
    fn new(hat: BeanieParams, law: DriveLaw) -> Result<Self, BandError> {
        if law == DriveLaw::FixedSine {
            return Err(BandError::FixedAxis);
        }
        // the platform's mass does not enter a prescribed platform's equations
        Ok(Self {
            sys: Beanies::new([hat], 1.0)?,
            law,
        })
    }

    fn drive(&self, amplitude: f64, omega: f64) -> Result<PlatformDrive<1>, BandError> {
        Ok(PlatformDrive::new(self.law, amplitude, omega, 0)?)
    }

    fn rhs(&self, amplitude: f64, omega: f64, t: f64, y: &[f64; 4]) -> Result<[f64; 4], BandError> {
        let drive = self.drive(amplitude, omega)?;
        let shape = shape_system(&self.sys, &drive).ok_or(BandError::FixedAxis)?;
        let mut dy = [0.0; 4];
        shape.rhs(t, y, &mut dy)?;
        Ok(dy)
    }
}

/// The relative change between two estimates of a derivative.
fn relative_change(a: &[f64], b: &[f64]) -> f64 {
    let scale = a
        .iter()
        .chain(b)
        .fold(0.0_f64, |m, v| m.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    a.iter().zip(b).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

/// Finite differences must agree to this (relative) between step sizes `h` and `4h`.
const FD_AGREEMENT: f64 = 1e-6;

/// The linearisation of the beanie at rest, in its own units.
#[derive(Debug, Clone, PartialEq)]
struct Linear {
    /// `L = ∂F/∂y` at rest and `A = 0`.
    matrix: Matrix4<f64>,
    /// `b_c, b_s`: `∂F/∂A = b_c cos ωt + b_s sin ωt` at rest.
    forcing: [Vector4<f64>; 2],
    /// The undamped frequencies of `L` (its eigenvalues `±iω_r`).
    resonances: Vec<f64>,
}

impl Engine {
    /// `L` by central differences (step `h`) at the base state of forward speed `u`.
    fn matrix(&self, u: f64, h: f64) -> Result<Matrix4<f64>, BandError> {
        let mut l = Matrix4::zeros();
        for j in 0..4 {
            let mut yp = base(u);
            yp[j] += h;
            let mut ym = base(u);
            ym[j] -= h;
            let (fp, fm) = (self.rhs(0.0, 1.0, 0.0, &yp)?, self.rhs(0.0, 1.0, 0.0, &ym)?);
            for i in 0..4 {
                l[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
            }
        }
        Ok(l)
    }

    /// `∂F/∂A` at the base state at `NODES` phases (step `h`).
    fn forcing_samples(&self, u: f64, omega: f64, h: f64) -> Result<Vec<[f64; 4]>, BandError> {
        (0..NODES)
            .map(|k| {
                let t = TAU * k as f64 / (NODES as f64 * omega);
                let (fp, fm) = (self.rhs(h, omega, t, &base(u))?, self.rhs(-h, omega, t, &base(u))?);
                Ok(std::array::from_fn(|i| (fp[i] - fm[i]) / (2.0 * h)))
            })
            .collect()
    }

    /// The linearisation about the base state of forward speed `u` (rest for `u = 0`).
    fn linearise(&self, u: f64, omega: f64) -> Result<Linear, BandError> {
        let h = 1e-6;
        let matrix = self.matrix(u, h)?;
        let coarse = self.matrix(u, 4.0 * h)?;
        let change = relative_change(matrix.as_slice(), coarse.as_slice());
        if change > FD_AGREEMENT {
            return Err(BandError::NotConverged {
                what: "∂F/∂y at rest",
                residual: change,
            });
        }
        let samples = self.forcing_samples(u, omega, h)?;
        let coarse = self.forcing_samples(u, omega, 4.0 * h)?;
        let (flat, flat_coarse): (Vec<f64>, Vec<f64>) = (
            samples.iter().flatten().copied().collect(),
            coarse.iter().flatten().copied().collect(),
        );
        let change = relative_change(&flat, &flat_coarse);
        if change > FD_AGREEMENT {
            return Err(BandError::NotConverged {
                what: "∂F/∂A at rest",
                residual: change,
            });
        }
        // the forcing's first harmonic; anything else would be a law the theory does not cover
        let mut forcing: [Vector4<f64>; 2] = [Vector4::zeros(), Vector4::zeros()];
        for (k, b) in samples.iter().enumerate() {
            let (s, c) = (TAU * k as f64 / NODES as f64).sin_cos();
            for i in 0..4 {
                forcing[0][i] += 2.0 * b[i] * c / NODES as f64;
                forcing[1][i] += 2.0 * b[i] * s / NODES as f64;
            }
        }
        let harmonic = samples
            .iter()
            .enumerate()
            .map(|(k, b)| {
                let (s, c) = (TAU * k as f64 / NODES as f64).sin_cos();
                (0..4_usize).fold(0.0_f64, |m, i| {
                    m.max((b[i] - forcing[0][i] * c - forcing[1][i] * s).abs())
                })
            })
            .fold(0.0_f64, f64::max);
        let size = flat.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if harmonic > FD_AGREEMENT * size.max(f64::MIN_POSITIVE) {
            return Err(BandError::NotConverged {
                what: "the first harmonic of ∂F/∂A",
                residual: harmonic / size,
            });
        }
        let scale = matrix.amax().max(f64::MIN_POSITIVE);
        let mut resonances: Vec<f64> = matrix
            .complex_eigenvalues()
            .iter()
            .filter(|z| z.im > 0.0 && z.re.abs() <= 1e-8 * scale)
            .map(|z| z.im)
            .collect();
        resonances.sort_by(f64::total_cmp);
        Ok(Linear {
            matrix,
            forcing,
            resonances,
        })
    }
}

/// Frequencies this close (relative) to a resonance count as at it.
const RESONANCE_GAP: f64 = 1e-9;

impl Linear {
    /// The fast block of `L`: rows and columns `φ, θ̇, φ̇` (at held `J_LT` the forward speed
    /// does not enter them).
    fn fast(&self) -> nalgebra::Matrix3<f64> {
        let idx = [0, 2, 3];
        nalgebra::Matrix3::from_fn(|r, c| self.matrix[(idx[r], idx[c])])
    }

    /// The periodic response `Y` (`y₁ = Re(Y e^{iωt})`) per unit amplitude.
    fn response(&self, omega: f64) -> Result<Vector4<Complex<f64>>, BandError> {
        if let Some(&r) = self
            .resonances
            .iter()
            .find(|&&r| (omega - r).abs() <= RESONANCE_GAP * r)
        {
            return Err(BandError::Resonance { omega, resonance: r });
        }
        let m = Matrix4::from_fn(|i, j| Complex::new(-self.matrix[(i, j)], if i == j { omega } else { 0.0 }));
        let rhs = Vector4::from_fn(|i, _| Complex::new(self.forcing[0][i], -self.forcing[1][i]));
        m.lu().solve(&rhs).ok_or(BandError::Resonance {
            omega,
            resonance: omega,
        })
    }
}

/// `y₁(t) = Re(Y e^{iωt})`.
fn at_phase(y: &Vector4<Complex<f64>>, phase: f64) -> [f64; 4] {
    let e = Complex::new(phase.cos(), phase.sin());
    std::array::from_fn(|i| (y[i] * e).re)
}

impl Engine {
    /// `⟨½ ∂²/∂ε² F_u(t, ε y₁(t); ε)⟩` by central differences (step `eps`), and the mean of
    /// its integrand's magnitude (the scale its error is measured on: the mean itself vanishes
    /// at the band's edges).
    fn drift(&self, u: f64, omega: f64, y: &Vector4<Complex<f64>>, eps: f64) -> Result<(f64, f64), BandError> {
        let (mut acc, mut size) = (0.0, 0.0);
        let at = |e: f64, y1: &[f64; 4]| -> [f64; 4] {
            let mut y = base(u);
            for i in 0..4 {
                y[i] += e * y1[i];
            }
            y
        };
        for k in 0..NODES {
            let phase = TAU * k as f64 / NODES as f64;
            let t = phase / omega;
            let y1 = at_phase(y, phase);
            let plus = self.rhs(eps, omega, t, &at(eps, &y1))?;
            let minus = self.rhs(-eps, omega, t, &at(-eps, &y1))?;
            let zero = self.rhs(0.0, omega, t, &base(u))?;
            let q = (plus[U] + minus[U] - 2.0 * zero[U]) / (2.0 * eps * eps);
            acc += q;
            size += q.abs();
        }
        Ok((acc / NODES as f64, size / NODES as f64))
    }

    /// `g` in the unit beanie's units at the base state of forward speed `u`, and the
    /// response.
    fn growth(&self, u: f64, lin: &Linear, omega: f64) -> Result<(f64, Vector4<Complex<f64>>), BandError> {
        let y = lin.response(omega)?;
        let size = y.iter().fold(1.0_f64, |m, v| m.max(v.norm()));
        let eps = 1e-4 / size;
        let (fine, scale) = self.drift(u, omega, &y, eps)?;
        let (coarse, _) = self.drift(u, omega, &y, 4.0 * eps)?;
        // the quadratic part of a polynomial in ε: exact up to ε² corrections and round-off
        let change = (fine - coarse).abs() / scale.max(f64::MIN_POSITIVE);
        if change > FD_AGREEMENT {
            return Err(BandError::NotConverged {
                what: "the second derivative of the forward speed's rate",
                residual: change,
            });
        }
        // Richardson: the ε² term removed (steps ε and 4ε)
        Ok((fine + (fine - coarse) / 15.0, y))
    }
}

impl Engine {
    /// The free modes' part of the drift from rest, `⟨½ ∂²/∂ε² F_u(ε y_h(t); A = 0)⟩`: the
    /// start at rest is the periodic response plus the free solution `y_h` with
    /// `y_h(0) = −y₁(0)`. At rest `L` has the spectrum `{0, 0, ±iω_r}`, so `L³ = −ω_r² L`, and
    /// `y_h(t) = v₀ + v cos ω_r t + (L v/ω_r) sin ω_r t` with `v = −L² y_h(0)/ω_r²` and
    /// `v₀ = y_h(0) − v`. Its cross terms with the response average out (`ω ≠ ω_r`), and so do
    /// those between `v₀` and the oscillation.
    fn free_drift(&self, lin: &Linear, y: &Vector4<Complex<f64>>) -> Result<f64, BandError> {
        let [w] = lin.resonances.as_slice() else {
            return Err(BandError::NotConverged {
                what: "the free modes at rest (one undamped oscillation expected)",
                residual: lin.resonances.len() as f64,
            });
        };
        let l = &lin.matrix;
        let y0 = -Vector4::from(at_phase(y, 0.0));
        let v = -(l * l * y0) / (w * w);
        let lv = l * v / *w;
        // the assumption L³ = −ω_r² L, checked on this state
        let defect = (l * (l * lv) + lv * (w * w)).amax() / (l.amax() * lv.amax()).max(f64::MIN_POSITIVE);
        if defect > FD_AGREEMENT {
            return Err(BandError::NotConverged {
                what: "the free modes at rest (L³ = −ω_r² L)",
                residual: defect,
            });
        }
        let v0 = y0 - v;
        let size = y0.amax().max(f64::MIN_POSITIVE);
        let eps = 1e-4 / size;
        let mut acc = 0.0;
        for k in 0..NODES {
            let (s, c) = (TAU * k as f64 / NODES as f64).sin_cos();
            let yh = v0 + v * c + lv * s;
            let plus = self.rhs(0.0, 1.0, 0.0, &(yh * eps).into())?;
            let minus = self.rhs(0.0, 1.0, 0.0, &(yh * -eps).into())?;
            acc += (plus[U] + minus[U]) / (2.0 * eps * eps);
        }
        Ok(acc / NODES as f64)
    }
}

/// The small-amplitude theory at one frequency.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Growth {
    /// The platform frequency `ω`.
    pub omega: f64,
    /// `g(ω)`: the period-averaged `dJ_LT/dt` on the periodic response, per `A²`.
    pub rate: f64,
    /// The long-time average of `dJ_LT/dt` per `A²` for a start at rest relative to the
    /// platform: `g` plus the part of the free modes (a constant heading rate and the
    /// oscillation at `ω_r`, both undamped at `J_LT = 0`), which is never negative.
    pub rest_rate: f64,
    /// The periodic response per unit amplitude at `t = 0`, `[φ, u, θ̇, φ̇]` (the state to
    /// start a simulation on it is `A` times this).
    pub initial: [f64; 4],
    /// The amplitudes `|Y|` of `[φ, u, θ̇, φ̇]` per unit amplitude.
    pub amplitudes: [f64; 4],
}

/// One resonance of the linearised beanie.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Resonance {
    /// Its frequency.
    pub omega: f64,
    /// `1` for an eigenfrequency of the linearisation, `n` for its `n`-th subharmonic `ω_r/n`
    /// (where the response's `n`-th harmonic is resonant, felt at higher orders in `A`).
    pub order: u32,
}

/// The band of growth.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Band {
    /// `ω_nat = √(k/B)` (closed form, for comparison).
    pub omega_nat: f64,
    /// `ω_mod = √(k(B + C)/(BC))` (closed form, for comparison).
    pub omega_mod: f64,
    /// Where the theory's rate is positive, from its sign changes.
    pub band: [f64; 2],
    /// The resonances: the linearisation's eigenfrequencies, then their subharmonics `ω_r/2`
    /// and `ω_r/3`.
    pub resonances: Vec<Resonance>,
    /// The rate at the frequencies scanned (`ω`, `g`), for plots.
    pub scan: Vec<[f64; 2]>,
}

/// The small-amplitude theory of one beanie under a rotated law.
#[derive(Debug)]
pub struct Theory {
    units: Units,
    engine: Engine,
}

impl Theory {
    /// The theory of a beanie under `law` (a rotated law).
    ///
    /// # Errors
    /// [`BandError`] for invalid or too extreme parameters, or the fixed-axis law.
    pub fn new(beanie: &BeanieParams, law: DriveLaw) -> Result<Self, BandError> {
        let units = Units::new(beanie)?;
        let engine = Engine::new(units.hat, law)?;
        Ok(Self { units, engine })
    }

    /// The growth rate `g(ω)` with `⟨dJ_LT/dt⟩ = g A²` on the periodic response.
    ///
    /// # Errors
    /// [`BandError`] for a frequency that is not positive, at a resonance, too extreme for the
    /// parameters, or a linearisation that does not converge.
    pub fn growth(&self, omega: f64) -> Result<Growth, BandError> {
        let w = self.units.omega_hat(omega)?;
        let lin = self.engine.linearise(0.0, w)?;
        let (rate, y) = self.engine.growth(0.0, &lin, w).map_err(|e| self.in_caller_units(e))?;
        let free = self.engine.free_drift(&lin, &y)?;
        let u = &self.units;
        // state units: φ 1, u a/τ, θ̇ and φ̇ 1/τ; per unit amplitude (length a)
        let per = [
            1.0 / u.length,
            1.0 / u.time,
            1.0 / (u.time * u.length),
            1.0 / (u.time * u.length),
        ];
        let conv = |name, v: f64, f: f64| if v == 0.0 { Ok(0.0) } else { in_range(name, v * f) };
        let y0 = at_phase(&y, 0.0);
        let mut initial = [0.0; 4];
        let mut amplitudes = [0.0; 4];
        for i in 0..4 {
            initial[i] = conv("the periodic response", y0[i], per[i])?;
            amplitudes[i] = conv("the periodic response", y[i].norm(), per[i])?;
        }
        Ok(Growth {
            omega,
            // J ~ m a/τ, A ~ a: g ~ m/(a τ²)
            rate: conv("g", rate, u.mass / (u.length * u.time * u.time))?,
            rest_rate: conv("g", rate + free, u.mass / (u.length * u.time * u.time))?,
            initial,
            amplitudes,
        })
    }

    /// Resonances reported in the unit beanie's frequencies, back in the caller's.
    fn in_caller_units(&self, e: BandError) -> BandError {
        match e {
            BandError::Resonance { omega, resonance } => BandError::Resonance {
                omega: omega / self.units.time,
                resonance: resonance / self.units.time,
            },
            other => other,
        }
    }

    /// The resonances of the linearisation (eigenfrequencies, then `ω_r/2`, `ω_r/3`).
    ///
    /// # Errors
    /// [`BandError`] for a linearisation that does not converge.
    pub fn resonances(&self) -> Result<Vec<Resonance>, BandError> {
        let lin = self.engine.linearise(0.0, 1.0)?;
        let mut out = Vec::new();
        for order in 1..=3_u32 {
            for &r in &lin.resonances {
                out.push(Resonance {
                    omega: r / f64::from(order) / self.units.time,
                    order,
                });
            }
        }
        Ok(out)
    }

    /// The band where `g > 0`: `g` on `samples` log-spaced frequencies around the
    /// linearisation's resonances (widened until `g < 0` at both ends), every sign change
    /// refined by bisection to round-off.
    ///
    /// # Errors
    /// [`BandError`] for a failed linearisation, or when the rate is not positive on exactly
    /// one interval.
    pub fn band(&self, samples: usize) -> Result<Band, BandError> {
        let samples = samples.clamp(16, 100_000);
        let lin = self.engine.linearise(0.0, 1.0)?;
        let centre = lin.resonances.first().copied().unwrap_or(1.0);
        let g = |w: f64| -> Result<f64, BandError> {
            let lin = self.engine.linearise(0.0, w)?;
            match self.engine.growth(0.0, &lin, w) {
                Ok((g, _)) => Ok(g),
                // exactly at a resonance: nudge off it (the rate does not change sign there)
                Err(BandError::Resonance { .. }) => Ok(self.engine.growth(0.0, &lin, w * (1.0 + 1e-6))?.0),
                Err(e) => Err(e),
            }
        };
        let (mut lo, mut hi) = (centre / 8.0, centre * 8.0);
        for _ in 0..12 {
            if g(lo)? < 0.0 {
                break;
            }
            lo /= 8.0;
        }
        for _ in 0..12 {
            if g(hi)? < 0.0 {
                break;
            }
            hi *= 8.0;
        }
        let ws: Vec<f64> = linspace(lo.ln(), hi.ln(), samples).into_iter().map(f64::exp).collect();
        let rates = ws.iter().map(|&w| g(w)).collect::<Result<Vec<_>, _>>()?;
        let mut edges = Vec::new();
        for (k, pair) in rates.windows(2).enumerate() {
            if (pair[0] > 0.0) != (pair[1] > 0.0) {
                let (mut a, mut b) = (ws[k], ws[k + 1]);
                let ga = pair[0];
                for _ in 0..200 {
                    let mid = 0.5 * (a + b);
                    if mid <= a || mid >= b {
                        break;
                    }
                    if (g(mid)? > 0.0) == (ga > 0.0) {
                        a = mid;
                    } else {
                        b = mid;
                    }
                }
                edges.push((0.5 * (a + b), pair[1] > 0.0));
            }
        }
        let t = self.units.time;
        let band = match edges.as_slice() {
            [(a, true), (b, false)] => [a / t, b / t],
            _ => {
                return Err(BandError::NoBand {
                    reason: format!(
                        "g changes sign {} times between ω = {:e} and {:e}",
                        edges.len(),
                        lo / t,
                        hi / t
                    ),
                });
            }
        };
        let scale = self.units.mass / (self.units.length * t * t);
        let p = self.units.hat;
        Ok(Band {
            omega_nat: (p.k / p.b).sqrt() / t,
            omega_mod: (p.k * (p.b + p.c) / (p.b * p.c)).sqrt() / t,
            band,
            resonances: self.resonances()?,
            scan: ws.iter().zip(&rates).map(|(w, g)| [w / t, g * scale]).collect(),
        })
    }

    /// The early growth of `J_LT` in the nonlinear engine, started on the linear periodic
    /// response at amplitude `A` or at rest relative to the platform: the least-squares slope of
    /// the period means of `J_LT` over `periods` forcing periods (Simpson on 64 intervals per
    /// period).
    ///
    /// # Errors
    /// [`BandError`] for invalid parameters, a resonance, or a failed simulation.
    pub fn early_growth(
        &self,
        omega: f64,
        amplitude: f64,
        periods: usize,
        start: Start,
        ode: &OdeOptions,
    ) -> Result<EarlyGrowth, BandError> {
        positive("A", amplitude)?;
        if !(2..=100_000).contains(&periods) {
            return Err(InvalidParameter::new("periods", periods as f64, "must lie in 2..=100000").into());
        }
        let theory = self.growth(omega)?;
        let u = &self.units;
        // the simulation in the unit beanie's units
        let (w, a_hat) = (omega * u.time, amplitude / u.length);
        let per = [u.length, u.time, u.time * u.length, u.time * u.length];
        let y0: [f64; 4] = match start {
            Start::Response => std::array::from_fn(|i| a_hat * theory.initial[i] * per[i]),
            Start::Rest => [0.0; 4],
        };
        let period = TAU / w;
        let ends: Vec<f64> = (1..=periods).map(|p| p as f64 * period).collect();
        let (blocks, rhs_evals) = self.engine.period_means(a_hat, w, y0, &ends, 64, ode)?;
        let means: Vec<[f64; 2]> = ends
            .iter()
            .zip(&blocks)
            .map(|(e, b)| [e - 0.5 * period, b[0]])
            .collect();
        let rate = fit(&means).0 * u.mass * u.length / (u.time * u.time);
        Ok(EarlyGrowth {
            omega,
            amplitude,
            rate: in_range("the early growth rate", rate)?,
            theory: match start {
                Start::Response => theory.rate,
                Start::Rest => theory.rest_rate,
            } * amplitude
                * amplitude,
            rhs_evals,
        })
    }
}

/// Where a simulation starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Start {
    /// On the linear periodic response (no free modes).
    Response,
    /// At rest relative to the platform (the paper's start: the free modes are excited too).
    Rest,
}

impl Theory {
    /// `G(J)`: the period-averaged `dJ_LT/dt` per `A²` on the periodic response of the fast
    /// variables with `J_LT` held at `J` (the averaged equation `dJ/dt = G(J) A²`); `G(0)` is
    /// [`Self::growth`]'s rate.
    ///
    /// # Errors
    /// [`BandError`] for a frequency that is not positive, a `J` that is not finite, a
    /// resonance (at `J = 0` only), or a linearisation that does not converge.
    pub fn frozen_rate(&self, omega: f64, j_lt: f64) -> Result<f64, BandError> {
        let w = self.units.omega_hat(omega)?;
        let u = &self.units;
        let j_hat = self.units.momentum_hat(j_lt)?;
        let lin = self.engine.linearise(j_hat, w)?;
        let (rate, _) = self
            .engine
            .growth(j_hat, &lin, w)
            .map_err(|e| self.in_caller_units(e))?;
        in_range("G", rate * u.mass / (u.length * u.time * u.time))
    }

    /// The growth law for large `J_LT`: `G(J) → c J^{−p}` (`dJ/dt ≈ c A²/J^p`), from
    /// [`Self::frozen_rate`] at `J` doubled until `J^p G(J)` settles (relative change below
    /// `1e-6`); `p` is the local slope `−d ln|G| / d ln J` there.
    ///
    /// # Errors
    /// [`BandError`] as for [`Self::frozen_rate`], or [`BandError::NotConverged`] when `J^p G`
    /// has not settled by `J ≈ 10⁶` natural units (near `ω_nat`, where the expansion in `1/J`
    /// fails).
    pub fn asymptotic(&self, omega: f64) -> Result<Asymptotic, BandError> {
        let u = &self.units;
        let j_unit = u.mass * u.length / u.time;
        let mut j = 1e2 * j_unit;
        let mut last: Option<(f64, f64)> = None;
        for _ in 0..40 {
            let (g1, g2) = (self.frozen_rate(omega, j)?, self.frozen_rate(omega, 2.0 * j)?);
            let p = -(g2.abs() / g1.abs()).ln() / std::f64::consts::LN_2;
            let c = g2 * (2.0 * j).powf(p.round());
            if let Some((c_prev, _)) = last {
                let change = ((c - c_prev) / c).abs();
                if change < 1e-6 {
                    return Ok(Asymptotic {
                        omega,
                        exponent: p,
                        power: p.round(),
                        coefficient: c,
                        momentum: 2.0 * j,
                        residual: change,
                    });
                }
                // the next doubling would leave the momenta the equations resolve
                if 8.0 * j > MAX_RATIO.sqrt() * j_unit {
                    return Err(BandError::NotConverged {
                        what: "J^p G(J) as J grows",
                        residual: change,
                    });
                }
            }
            last = Some((c, p));
            j *= 4.0;
        }
        Err(BandError::NotConverged {
            what: "J^p G(J) as J grows",
            residual: f64::NAN,
        })
    }

    /// The growth of `J_LT` over a long run from rest (the paper's start): period means of
    /// `J_LT` at 48 log-spaced times in `[T/10, T]`, fitted by `ln J = γ ln t + b` (least
    /// squares: `γ` and its standard error) and by `J³ = 3 r t + s` (the asymptotic rate
    /// `r = c A²` of the averaged law `dJ/dt = c A²/J²`, to compare with [`Self::asymptotic`]).
    ///
    /// # Errors
    /// [`BandError`] for invalid parameters, a `T` shorter than 100 forcing periods, or a
    /// failed simulation.
    pub fn long_run(&self, omega: f64, amplitude: f64, t_end: f64, ode: &OdeOptions) -> Result<LongRun, BandError> {
        let (w, a_hat, t_hat) = self.long_request(omega, amplitude, t_end)?;
        let u = &self.units;
        let period = TAU / w;
        let windows = 48;
        // one-period windows ending at log-spaced times, none overlapping the one before
        let mut ends: Vec<f64> = Vec::with_capacity(windows);
        for end in linspace((t_hat / 10.0).ln(), t_hat.ln(), windows)
            .into_iter()
            .map(f64::exp)
        {
            if ends.last().is_none_or(|&prev| end - period >= prev) {
                ends.push(end);
            }
        }
        let (blocks, rhs_evals) = self.engine.period_means(a_hat, w, [0.0; 4], &ends, 64, ode)?;
        let j_unit = u.mass * u.length / u.time;
        let points: Vec<[f64; 2]> = ends
            .iter()
            .zip(&blocks)
            .map(|(&end, b)| [(end - 0.5 * period) * u.time, b[0] * j_unit])
            .collect();
        if points.iter().any(|p| !(p[1] > 0.0 && p[1].is_finite())) {
            return Err(BandError::NoBand {
                reason: format!(
                    "J_LT does not stay positive over [T/10, T] at ω = {omega} (outside the band it does not grow)"
                ),
            });
        }
        let log: Vec<[f64; 2]> = points.iter().map(|p| [p[0].ln(), p[1].ln()]).collect();
        let (exponent, exponent_se) = fit(&log);
        let cubes: Vec<[f64; 2]> = points.iter().map(|p| [p[0], p[1].powi(3)]).collect();
        let (slope, _) = fit(&cubes);
        Ok(LongRun {
            omega,
            amplitude,
            t_end,
            exponent,
            exponent_se,
            rate: slope / 3.0,
            points,
            rhs_evals,
        })
    }
}

impl Theory {
    /// A long run's frequency, amplitude and final time in the beanie's units, checked: `A`
    /// positive, `T` at most [`crate::system::beanie::MAX_T_END`] and at least 100 periods.
    fn long_request(&self, omega: f64, amplitude: f64, t_end: f64) -> Result<(f64, f64, f64), BandError> {
        positive("A", amplitude)?;
        positive("T", t_end)?;
        if t_end > crate::system::beanie::MAX_T_END {
            return Err(InvalidParameter::new("T", t_end, "must not exceed 1e6").into());
        }
        let u = &self.units;
        let (w, t_hat) = (u.omega_hat(omega)?, t_end / u.time);
        let period = TAU / w;
        if t_hat < 100.0 * period {
            return Err(BandError::TooShort {
                t_end,
                minimum: 100.0 * period * u.time,
            });
        }
        Ok((w, amplitude / u.length, t_hat))
    }
}

impl Engine {
    /// A run of the [`Shape`] equations at amplitude `a` and frequency `omega` from `y0` at
    /// `t = 0`, averaged over the forcing period ending at each of `ends` (increasing, each at
    /// least a period after the one before): `[mean J_LT, mean θ̇]` per period (Simpson on
    /// `intervals` intervals), and the right-hand-side evaluations.
    ///
    /// [`Shape`]: crate::system::beanie::Shape
    fn period_means(
        &self,
        a: f64,
        omega: f64,
        y0: [f64; 4],
        ends: &[f64],
        intervals: usize,
        ode: &OdeOptions,
    ) -> Result<(Vec<[f64; 2]>, usize), BandError> {
        let drive = self.drive(a, omega)?;
        let shape = shape_system(&self.sys, &drive).ok_or(BandError::FixedAxis)?;
        let period = TAU / omega;
        // one block of samples per period (a shared end is repeated)
        let times: Vec<f64> = ends
            .iter()
            .flat_map(|&e| linspace(e - period, e, intervals + 1))
            .collect();
        let t_end = ends.last().copied().unwrap_or(period);
        let mut sampler = Sampler::<4>::new(times);
        let sol = integrate(&shape, 0.0, y0, t_end, ode, &mut sampler)?;
        let (mut j, mut th) = (Vec::with_capacity(intervals + 1), Vec::with_capacity(intervals + 1));
        let means = sampler
            .samples
            .chunks_exact(intervals + 1)
            .map(|block| {
                j.clear();
                th.clear();
                for (t, y) in block {
                    j.push(shape_momentum(&shape, &self.sys, *t, y));
                    th.push(y[2]);
                }
                [simpson_mean(&j), simpson_mean(&th)]
            })
            .collect();
        Ok((means, sol.stats.rhs_evals))
    }
}

impl Theory {
    /// The reversals of a long run from rest: the period means of `J_LT` and of the heading
    /// rate over every forcing period after the first ten (the start's transient), and the mean
    /// times between their sign changes: `J_LT` reverses when the wheel starts to lead, the
    /// heading's turning direction switches on a slower scale (its rate averaged over
    /// `heading_window` periods).
    ///
    /// # Errors
    /// [`BandError`] for invalid parameters, a `T` shorter than 100 periods, or a failed
    /// simulation.
    pub fn reversals(
        &self,
        omega: f64,
        amplitude: f64,
        t_end: f64,
        heading_window: usize,
        ode: &OdeOptions,
    ) -> Result<Reversals, BandError> {
        let (w, a_hat, t_hat) = self.long_request(omega, amplitude, t_end)?;
        let u = &self.units;
        let period = TAU / w;
        let periods = (t_hat / period).floor() as usize;
        let ends: Vec<f64> = (1..=periods).map(|p| p as f64 * period).collect();
        let (blocks, rhs_evals) = self.engine.period_means(a_hat, w, [0.0; 4], &ends, 16, ode)?;
        let skip = 10;
        let j_means: Vec<f64> = blocks.iter().skip(skip).map(|b| b[0]).collect();
        let rates: Vec<f64> = blocks.iter().skip(skip).map(|b| b[1]).collect();
        let window = heading_window.max(1);
        let smooth: Vec<f64> = rates
            .chunks(window)
            .map(|c| c.iter().sum::<f64>() / c.len() as f64)
            .collect();
        let changes = |v: &[f64]| v.windows(2).filter(|p| (p[0] > 0.0) != (p[1] > 0.0)).count();
        let span = (periods - skip) as f64 * period * u.time;
        let (jc, hc) = (changes(&j_means), changes(&smooth));
        Ok(Reversals {
            omega,
            amplitude,
            t_end,
            momentum_reversals: jc,
            heading_switches: hc,
            momentum_time: (jc > 0).then(|| span / jc as f64),
            heading_time: (hc > 0).then(|| span / hc as f64),
            final_momentum: j_means.last().map_or(f64::NAN, |j| j * u.mass * u.length / u.time),
            rhs_evals,
        })
    }
}

/// The reversals of a long run from rest.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Reversals {
    /// Frequency.
    pub omega: f64,
    /// Amplitude.
    pub amplitude: f64,
    /// Final time.
    pub t_end: f64,
    /// Sign changes of the period mean of `J_LT`.
    pub momentum_reversals: usize,
    /// Sign changes of the heading rate averaged over the heading window.
    pub heading_switches: usize,
    /// The mean time between reversals of `J_LT` (`None`: none in the run).
    pub momentum_time: Option<f64>,
    /// The mean time between switches of the turning direction (`None`: none in the run).
    pub heading_time: Option<f64>,
    /// The period mean of `J_LT` over the last period.
    #[cfg_attr(feature = "serde", serde(rename = "final_J_LT"))]
    pub final_momentum: f64,
    /// Right-hand-side evaluations used.
    pub rhs_evals: usize,
}

/// The least-squares slope of `points` (`[x, y]`) and its standard error.
fn fit(points: &[[f64; 2]]) -> (f64, f64) {
    let n = points.len() as f64;
    let (xm, ym) = (
        points.iter().map(|p| p[0]).sum::<f64>() / n,
        points.iter().map(|p| p[1]).sum::<f64>() / n,
    );
    let (sxy, sxx) = points.iter().fold((0.0, 0.0), |(sxy, sxx), p| {
        (sxy + (p[0] - xm) * (p[1] - ym), sxx + (p[0] - xm) * (p[0] - xm))
    });
    let slope = sxy / sxx;
    let rss: f64 = points.iter().map(|p| (p[1] - ym - slope * (p[0] - xm)).powi(2)).sum();
    (slope, (rss / (n - 2.0) / sxx).sqrt())
}

/// The large-`J_LT` law of the averaged equation.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Asymptotic {
    /// Frequency.
    pub omega: f64,
    /// The local exponent `p = −d ln|G| / d ln J` at [`Self::momentum`].
    pub exponent: f64,
    /// `p` rounded: the power of the law.
    pub power: f64,
    /// `c` in `G(J) ≈ c J^{−p}`: `dJ/dt ≈ c A²/J^p` (positive in the band).
    pub coefficient: f64,
    /// The `J` at which `J^p G` settled.
    pub momentum: f64,
    /// The relative change of `J^p G` at the last doubling.
    pub residual: f64,
}

/// A long run from rest and its fitted growth law.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct LongRun {
    /// Frequency.
    pub omega: f64,
    /// Amplitude.
    pub amplitude: f64,
    /// Final time.
    pub t_end: f64,
    /// `γ` of `J ∝ t^γ` fitted on `[T/10, T]`.
    pub exponent: f64,
    /// Its standard error.
    pub exponent_se: f64,
    /// `r` of `J³ = 3 r t + s` on `[T/10, T]` (compare `c A²`).
    pub rate: f64,
    /// `(t, period mean of J_LT)`.
    pub points: Vec<[f64; 2]>,
    /// Right-hand-side evaluations used.
    pub rhs_evals: usize,
}

/// The fast variables `[φ, θ̇, φ̇]` of the engine's [`Shape`] equations with `J_LT` held at `j`
/// (the forward speed `u` solved from it at every evaluation: `J_LT` is affine in `u`, with
/// slope `m`).
struct Frozen<'a> {
    shape: Shape<'a>,
    sys: &'a Beanies<1>,
    j: f64,
}

impl Frozen<'_> {
    /// The full shape state of fast variables `y` at time `t`.
    fn full(&self, t: f64, y: &[f64; 3]) -> [f64; 4] {
        let m = self.sys.beanies()[0].m;
        let mut full = [y[0], self.j / m, y[1], y[2]];
        let j = shape_momentum(&self.shape, self.sys, t, &full);
        full[U] += (self.j - j) / m;
        full
    }
}

impl OdeSystem<3> for Frozen<'_> {
    type Error = DynamicsError;

    fn rhs(&self, t: f64, y: &[f64; 3], d: &mut [f64; 3]) -> Result<(), DynamicsError> {
        let mut dy = [0.0; 4];
        self.shape.rhs(t, &self.full(t, y), &mut dy)?;
        *d = [dy[0], dy[2], dy[3]];
        Ok(())
    }
}

/// The undulation of a beanie at a given forward momentum: the periodic orbit of its fast
/// variables with `J_LT` held, and its Floquet multipliers.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Undulation {
    /// Frequency.
    pub omega: f64,
    /// Amplitude.
    pub amplitude: f64,
    /// The forward momentum held.
    #[cfg_attr(feature = "serde", serde(rename = "J_LT"))]
    pub j_lt: f64,
    /// The orbit's state `[φ, θ̇, φ̇]` at `t = 0` (a multiple of the period), in the caller's
    /// units.
    pub initial: [f64; 3],
    /// The orbit in the beanie's own units (mass `m`, length `a`, time `√(m a²/k)`), with its
    /// monodromy matrix and multipliers (dimensionless, so the same in any units).
    pub orbit: PeriodicOrbit<3>,
    /// `ln|μ|/T` of each multiplier (per unit time, caller's units): negative when it decays.
    pub exponents: Vec<f64>,
}

impl Theory {
    /// The undulation at forward momentum `J`: the fast variables' periodic orbit of period
    /// `2π/ω` found by shooting from the linear response, with its Floquet multipliers from
    /// the variational equations.
    ///
    /// # Errors
    /// [`BandError`] for invalid parameters, a resonance at `J = 0`, or shooting that does not
    /// converge (with its residual).
    pub fn undulation(&self, omega: f64, amplitude: f64, j_lt: f64, ode: &OdeOptions) -> Result<Undulation, BandError> {
        crate::param::finite("A", amplitude)?;
        crate::param::finite("J_LT", j_lt)?;
        let u = &self.units;
        let w = u.omega_hat(omega)?;
        let a_hat = amplitude / u.length;
        let j_hat = u.momentum_hat(j_lt)?;
        let lin = self.engine.linearise(j_hat, w).map_err(|e| self.in_caller_units(e))?;
        // the fast block's growth over a period: beyond ~e^300 the period map overflows
        let efolds = lin
            .fast()
            .complex_eigenvalues()
            .iter()
            .fold(f64::NEG_INFINITY, |m, z| m.max(z.re))
            * TAU
            / w;
        if efolds > 300.0 {
            return Err(BandError::TooUnstable { j_lt, efolds });
        }
        let y = lin.response(w).map_err(|e| self.in_caller_units(e))?;
        let y0 = at_phase(&y, 0.0);
        let guess = [a_hat * y0[0], a_hat * y0[2], a_hat * y0[3]];
        let drive = self.engine.drive(a_hat, w)?;
        let shape = shape_system(&self.engine.sys, &drive).ok_or(BandError::FixedAxis)?;
        let frozen = Frozen {
            shape,
            sys: &self.engine.sys,
            j: j_hat,
        };
        let orbit = shoot::<_, 3, 12>(&frozen, 0.0, &guess, TAU / w, ode, 1e3 * ode.rtol.max(1e-14), 20)?;
        let period = TAU / omega;
        Ok(Undulation {
            omega,
            amplitude,
            j_lt,
            initial: [orbit.initial[0], orbit.initial[1] / u.time, orbit.initial[2] / u.time],
            exponents: orbit
                .multipliers
                .iter()
                .map(|z| z[0].hypot(z[1]).ln() / period)
                .collect(),
            orbit,
        })
    }

    /// The fast variables `[φ, θ̇, φ̇]` (caller's units) at `t_end` from `y0` at `t = 0`, with
    /// `J_LT` held at `J`: the flow whose periodic orbit [`Self::undulation`] finds.
    ///
    /// # Errors
    /// [`BandError`] for invalid parameters or a failed integration.
    pub fn frozen_flow(
        &self,
        omega: f64,
        amplitude: f64,
        j_lt: f64,
        y0: &[f64; 3],
        t_end: f64,
        ode: &OdeOptions,
    ) -> Result<[f64; 3], BandError> {
        let u = &self.units;
        let w = u.omega_hat(omega)?;
        let a_hat = crate::param::finite("A", amplitude)? / u.length;
        let j_hat = in_range(
            "J_LT m⁻¹ a⁻¹ √(m a²/k)",
            crate::param::finite("J_LT", j_lt)? / (u.mass * u.length / u.time),
        )?;
        let drive = self.engine.drive(a_hat, w)?;
        let shape = shape_system(&self.engine.sys, &drive).ok_or(BandError::FixedAxis)?;
        let frozen = Frozen {
            shape,
            sys: &self.engine.sys,
            j: j_hat,
        };
        let start = [y0[0], y0[1] * u.time, y0[2] * u.time];
        let end = integrate(
            &frozen,
            0.0,
            start,
            positive("T", t_end)? / u.time,
            ode,
            &mut crate::ode::NoObserver,
        )?;
        Ok([end.y[0], end.y[1] / u.time, end.y[2] / u.time])
    }

    /// The eigenvalues `[re, im]` of the fast variables' linearisation at forward momentum `J`
    /// (per unit time, caller's units): the undulation's multipliers are `exp(λ T)` when the
    /// fast equations are linear, as they are for the beanie.
    ///
    /// # Errors
    /// [`BandError`] as for [`Self::frozen_rate`].
    pub fn fast_eigenvalues(&self, j_lt: f64) -> Result<Vec<[f64; 2]>, BandError> {
        let u = &self.units;
        let j_hat = in_range(
            "J_LT m⁻¹ a⁻¹ √(m a²/k)",
            crate::param::finite("J_LT", j_lt)? / (u.mass * u.length / u.time),
        )?;
        let lin = self.engine.linearise(j_hat, 1.0)?;
        let mut z: Vec<[f64; 2]> = lin
            .fast()
            .complex_eigenvalues()
            .iter()
            .map(|z| [z.re / u.time, z.im / u.time])
            .collect();
        z.sort_by(|a, b| b[0].total_cmp(&a[0]).then(b[1].total_cmp(&a[1])));
        Ok(z)
    }
}

/// The early growth of `J_LT` in the nonlinear engine against the theory.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct EarlyGrowth {
    /// Frequency.
    pub omega: f64,
    /// Amplitude.
    pub amplitude: f64,
    /// The measured `d⟨J_LT⟩/dt`.
    pub rate: f64,
    /// The theory's `A²` times `g(ω)` (start on the response) or the rest rate (start at rest).
    pub theory: f64,
    /// Right-hand-side evaluations used.
    pub rhs_evals: usize,
}
