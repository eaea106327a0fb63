//! Swimmers in a moving fluid: the medium as an external fiber.
//!
//! A drag-dominated swimmer ([`ViscousChain`]) in a background flow `u(X, t) = U(t) + Γ(t) X`
//! (world frame) feels the drag of its motion *relative to the local fluid*. Its body velocity
//! is the still-fluid connection's plus the flow's drift ([`ViscousChain::flow_twist`]):
//!
//! ```text
//! ġ = T_eL_g ξ,   ξ = −A(b) ḃ + ξ_flow(g, b, t) .
//! ```
//!
//! * **Uniform flow** (`Γ = 0`): `ξ_flow = (Rot(−θ) U, 0)`. The heading obeys the still-fluid
//!   equation, so `θ(t)` is the still-fluid heading, and the world position is
//!   `x(t) = x_still(t) + ∫₀ᵗ U dt'` exactly, for any `U(t)` and any start: the medium is an
//!   external fiber that translates the swimmer, as a servoed platform translates a wheeled
//!   robot (the platform construction of the paper, with the platform's motion prescribed
//!   rather than driven by the robot's momentum). A uniform flow exerts no force on a swimmer
//!   at rest relative to it, so it cannot change the shape of a passive one
//!   ([`ViscousChain::held_joint_torques`] is zero for it, and for any rigid rotation of the
//!   fluid): the inverse problem (a flow that makes a passive elastic swimmer perform a gait)
//!   has no solution in a uniform flow. Only the strain of a linear flow loads the joints.
//! * **Linear flow** (shear `u = (γ y, 0)` and any other `Γ`): the drift depends on `y` and `θ`
//!   — the paper's non-symmetric fibers `g_non = (y, θ)`. With time as a base coordinate the
//!   system is the paper's Eq. asymmetric, `[A(b), −ξ_flow(g_non, b)]` acting on `(ḃ, 1)`. In
//!   any linear flow `θ̇` depends on `θ` and the shape only, not on the position (the strain
//!   and vorticity are the same everywhere), so `θ(t)` follows from the shape alone and the
//!   position from it: the decoupled case of the paper's Section 3. A rigid straight chain turns at `θ̇ = −γ sin²θ` (Jeffery's
//!   orbit of an infinitely slender rod, whatever its drag), a bent one at
//!   `θ̇ = −γ/2 + (γ/2)(B₁ cos 2θ + B₂ sin 2θ)` with constants of its drag tensor.
//!
//! [`average`] gives the representative system over a range of headings, as the paper does
//! for the platform: the heading-averaged connection `⟨Rot θ⟩ A(b)`, its exterior derivative,
//! the averaged drift and the mean heading rate.
//!
//! [`swim`] integrates the world pose `(x, y, θ)` with the project's integrator; right-hand
//! sides do not allocate.

// Indexing cannot panic here: the fixed three-component state.
#![allow(clippy::indexing_slicing)]

pub mod average;
pub mod elastic;

use crate::Scalar;
use crate::connection::ConnectionError;
use crate::gait::Gait;
use crate::lie::Pose;
use crate::ode::{OdeError, OdeOptions, OdeStats, OdeSystem, Sampler, integrate};
use crate::param::{InvalidParameter, finite, positive};
use crate::system::viscous_chain::ViscousChain;
use nalgebra::SVector;

/// A background flow `u(X, t) = U(t) + Γ(t) X` in the world frame.
pub trait Flow: Sync {
    /// `(U(t), Γ(t))`, `Γ[r][c] = ∂u_r/∂X_c`.
    fn at(&self, t: f64) -> ([f64; 2], [[f64; 2]; 2]);
}

/// A steady linear flow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearFlow {
    velocity: [f64; 2],
    gradient: [[f64; 2]; 2],
}

impl LinearFlow {
    /// Still fluid.
    pub const STILL: LinearFlow = LinearFlow {
        velocity: [0.0; 2],
        gradient: [[0.0; 2]; 2],
    };

    /// `u(X) = velocity + gradient · X`.
    ///
    /// # Errors
    /// [`InvalidParameter`] for a component that is not finite.
    pub fn new(velocity: [f64; 2], gradient: [[f64; 2]; 2]) -> Result<Self, InvalidParameter> {
        finite("flow velocity Ux", velocity[0])?;
        finite("flow velocity Uy", velocity[1])?;
        for (r, row) in gradient.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                finite(&format!("flow gradient G{}{}", r + 1, c + 1), *v)?;
            }
        }
        Ok(Self { velocity, gradient })
    }

    /// A uniform flow `U`.
    ///
    /// # Errors
    /// [`InvalidParameter`] for a component that is not finite.
    pub fn uniform(velocity: [f64; 2]) -> Result<Self, InvalidParameter> {
        Self::new(velocity, [[0.0; 2]; 2])
    }

    /// The simple shear `u = (γ y, 0)` (vorticity `−γ`).
    ///
    /// # Errors
    /// [`InvalidParameter`] for a rate that is not finite.
    pub fn shear(rate: f64) -> Result<Self, InvalidParameter> {
        finite("shear rate", rate)?;
        Self::new([0.0; 2], [[0.0, rate], [0.0, 0.0]])
    }

    /// `U`.
    pub fn velocity(&self) -> [f64; 2] {
        self.velocity
    }

    /// `Γ`.
    pub fn gradient(&self) -> [[f64; 2]; 2] {
        self.gradient
    }
}

impl Flow for LinearFlow {
    fn at(&self, _t: f64) -> ([f64; 2], [[f64; 2]; 2]) {
        (self.velocity, self.gradient)
    }
}

/// A time-dependent flow given by a function of time (e.g. an oscillating uniform flow).
pub struct FlowFn<F>(pub F);

impl<F: Fn(f64) -> ([f64; 2], [[f64; 2]; 2]) + Sync> Flow for FlowFn<F> {
    fn at(&self, t: f64) -> ([f64; 2], [[f64; 2]; 2]) {
        (self.0)(t)
    }
}

/// A shape held fixed: a rigid swimmer (a "gait" that does not move, of period `2π`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidShape<const NB: usize>(pub [f64; NB]);

impl<const NB: usize> Gait<NB> for RigidShape<NB> {
    fn omega(&self) -> f64 {
        1.0
    }

    fn at_phase<T: Scalar>(&self, _s: T) -> (SVector<T, NB>, SVector<T, NB>) {
        (SVector::from_fn(|i, _| T::cst(self.0[i])), SVector::zeros())
    }
}

/// Why a swim could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SwimError {
    /// A setting is out of range.
    #[error(transparent)]
    Parameter(#[from] InvalidParameter),
    /// The drag balance failed at a shape.
    #[error(transparent)]
    Connection(#[from] ConnectionError),
    /// The integration failed.
    #[error("the swimmer's motion could not be integrated")]
    Integration(#[from] OdeError<ConnectionError>),
    /// A heading range is not usable ([`average::HeadingRange`]).
    #[error(transparent)]
    Range(#[from] average::HeadingRangeError),
}

/// One sample of a swim.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwimSample<const NB: usize> {
    /// Time.
    pub t: f64,
    /// The body frame's world pose.
    pub pose: Pose<f64>,
    /// The shape.
    pub shape: [f64; NB],
}

/// A swimmer's motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Swim<const NB: usize> {
    /// Samples at equal time steps, both ends included.
    pub samples: Vec<SwimSample<NB>>,
    /// The world-frame change of pose `(x(T) − x(0), y(T) − y(0), θ(T) − θ(0))`.
    pub displacement: [f64; 3],
    /// The final pose relative to the initial body frame, `g(0)⁻¹ g(T)`.
    pub relative: Pose<f64>,
    /// Integrator counters.
    pub stats: OdeStats,
}

/// The most samples of a swim.
pub const MAX_SAMPLES: usize = 1_000_000;

struct SwimSystem<'a, G, F, const NB: usize> {
    chain: &'a ViscousChain<NB>,
    gait: &'a G,
    flow: &'a F,
    scale: [f64; 3],
}

impl<G: Gait<NB>, F: Flow, const NB: usize> OdeSystem<3> for SwimSystem<'_, G, F, NB> {
    type Error = ConnectionError;
    fn rhs(&self, t: f64, y: &[f64; 3], dy: &mut [f64; 3]) -> Result<(), ConnectionError> {
        let (b, bd) = self.gait.state(t);
        let (u, grad) = self.flow.at(t);
        let pose = Pose::new(y[0], y[1], y[2]);
        let xi = self.chain.body_velocity(b.into(), bd.into(), &pose, u, grad)?;
        let (s, c) = crate::scalar::sin_cos(y[2]);
        dy[0] = c * xi[0] - s * xi[1];
        dy[1] = s * xi[0] + c * xi[1];
        dy[2] = xi[2];
        Ok(())
    }

    fn tolerance_scale(&self) -> [f64; 3] {
        self.scale
    }
}

/// The motion of `chain` running `gait` in `flow` from the world pose `start` over `[0, t_end]`,
/// sampled `samples + 1` times (both ends).
///
/// ```
/// use locomech::analysis::swim::{LinearFlow, swim};
/// use locomech::gait::FourierGait;
/// use locomech::lie::Pose;
/// use locomech::ode::OdeOptions;
/// use locomech::system::viscous_chain::ViscousChain;
/// use locomech::system::wheeled_chain::BodyFrame;
/// let purcell = ViscousChain::purcell(2.0, BodyFrame::Middle).unwrap();
/// let gait = FourierGait::harmonic([0.0; 2], [1.0, 1.0], [0.0, 1.5707963267948966], 1.0).unwrap();
/// let opts = OdeOptions::with_tolerances(1e-10, 1e-12);
/// let t = 2.0 * std::f64::consts::PI;
/// let still = swim(&purcell, &gait, &LinearFlow::STILL, Pose::identity(), t, 10, &opts).unwrap();
/// let flow = LinearFlow::uniform([0.3, -0.1]).unwrap();
/// let moving = swim(&purcell, &gait, &flow, Pose::identity(), t, 10, &opts).unwrap();
/// // a uniform flow adds its own displacement, U t, and leaves the heading alone (both up to
/// // the integration error: the flow changes the steps the integrator takes)
/// assert!((moving.displacement[0] - still.displacement[0] - 0.3 * t).abs() < 1e-8);
/// assert!((moving.displacement[2] - still.displacement[2]).abs() < 1e-8);
/// ```
///
/// # Errors
/// [`SwimError`] for a final time that is not positive and finite, a start that is not finite,
/// a number of samples outside `1..=`[`MAX_SAMPLES`], or a drag balance or integration that
/// fails.
pub fn swim<G: Gait<NB>, F: Flow, const NB: usize>(
    chain: &ViscousChain<NB>,
    gait: &G,
    flow: &F,
    start: Pose<f64>,
    t_end: f64,
    samples: usize,
    opts: &OdeOptions,
) -> Result<Swim<NB>, SwimError> {
    positive("t_end", t_end)?;
    finite("start x", start.x)?;
    finite("start y", start.y)?;
    finite("start θ", start.theta)?;
    if !(1..=MAX_SAMPLES).contains(&samples) {
        return Err(InvalidParameter::new("samples", samples as f64, "must lie in 1 to 1000000").into());
    }
    let l = chain.geometry().scale();
    let sys = SwimSystem {
        chain,
        gait,
        flow,
        scale: [l, l, 1.0],
    };
    let times: Vec<f64> = (0..=samples)
        .map(|k| {
            if k == samples {
                t_end
            } else {
                t_end * k as f64 / samples as f64
            }
        })
        .collect();
    let mut sampler = Sampler::<3>::new(times);
    let y0 = [start.x, start.y, start.theta];
    let sol = integrate(&sys, 0.0, y0, t_end, opts, &mut sampler)?;
    let out: Vec<SwimSample<NB>> = sampler
        .samples
        .iter()
        .map(|(t, y)| SwimSample {
            t: *t,
            pose: Pose::new(y[0], y[1], y[2]),
            shape: gait.shape(*t).into(),
        })
        .collect();
    let end = Pose::new(sol.y[0], sol.y[1], sol.y[2]);
    Ok(Swim {
        samples: out,
        displacement: [end.x - start.x, end.y - start.y, end.theta - start.theta],
        relative: start.inverse().compose(&end),
        stats: sol.stats,
    })
}
