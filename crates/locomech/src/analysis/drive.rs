//! Driving a passive robot with platform inputs.
//!
//! Prescribed body-frame platform velocities `w(t) = (u̇_p, v̇_p)` move a passive robot's
//! joints by `ḃ = −A_ext(b)⁻¹ w` (the mechanical connection inverted), and its pose relative to
//! the platform by `ξ = −A_int(b) ḃ`. Both connections have singular sets — `A_int` on
//! `α1 = α2` (and `α = ±π`), `A_ext⁻¹` where `det A_ext = 0` (`α1 = −α2` for equal links) — at
//! which the joint velocity blows up. The integration stops cleanly before either (when a
//! normalised singularity measure falls to `margin`), and says where and why.

// Indexing cannot panic here: the fixed five-component drive state and 2-vectors.
#![allow(clippy::indexing_slicing)]

use crate::connection::{ConnectionError, LocalConnection};
use crate::ode::{Control, Observer, OdeError, OdeOptions, OdeStats, OdeSystem, StepView, integrate};
use crate::system::RigidBodies;
use crate::system::platform::OnPlatform;
use nalgebra::SVector;

/// Platform inputs `u̇_p = E sin ωt`, `v̇_p = E sin(ωt − φ(t))`, `φ(t) = φ0 + φ' t`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PlatformInputs {
    /// Amplitude `E`.
    pub amplitude: f64,
    /// Angular frequency `ω`.
    pub omega: f64,
    /// Initial relative phase `φ0`.
    pub phase: f64,
    /// Phase drift rate `φ'`.
    pub phase_rate: f64,
}

/// A body-frame platform input `t ↦ (u̇_p, v̇_p)` that a drive can follow.
pub trait PlatformInput: Sync {
    /// `(u̇_p, v̇_p)` at time `t`.
    fn input(&self, t: f64) -> [f64; 2];
}

impl PlatformInput for PlatformInputs {
    fn input(&self, t: f64) -> [f64; 2] {
        self.at(t)
    }
}

impl PlatformInputs {
    /// `(u̇_p, v̇_p)` at time `t`.
    pub fn at(&self, t: f64) -> [f64; 2] {
        let wt = self.omega * t;
        [
            self.amplitude * wt.sin(),
            self.amplitude * (wt - self.phase - self.phase_rate * t).sin(),
        ]
    }
}

/// One sample of a drive.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct DriveSample {
    /// Time.
    pub t: f64,
    /// Joint angles.
    pub shape: [f64; 2],
    /// Pose of the robot's body frame relative to the platform (starts at the origin).
    pub pose: [f64; 3],
    /// The platform inputs `(u̇_p, v̇_p)`.
    pub input: [f64; 2],
}

/// What a drive ran into.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(tag = "kind", rename_all = "kebab-case"))]
pub enum StopReason {
    /// The normalised singularity measure of `A_int` fell to the margin (the wheel axles meet in
    /// a point: `α1 = α2` for equal links, or `α = ±π`).
    InternalSingularity {
        /// The margin.
        margin: f64,
    },
    /// The normalised determinant of `A_ext` fell to the margin (`α1 = −α2` for equal links,
    /// where the platform cannot drive the joints in every direction; it also tends to zero at
    /// `α1 = α2`, where `A_ext` has a pole of rank one).
    ExternalSingularity {
        /// The margin.
        margin: f64,
    },
    /// A connection became singular inside an integrator step, before the margin check at the
    /// step's end: the joint velocity blew up there.
    SingularWithinStep {
        /// The singularity measure of `A_int` at the last sample.
        internal: f64,
        /// The normalised determinant of `A_ext` at the last sample.
        external: f64,
    },
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::InternalSingularity { margin } => write!(
                f,
                "approaching a singular shape of A_int (the wheel axles meet in a point: α1 = α2 for equal links, or α = ±π); its normalised measure fell to {margin:e}"
            ),
            Self::ExternalSingularity { margin } => write!(
                f,
                "approaching a shape where A_ext is not invertible: its normalised determinant fell to {margin:e} (it vanishes on α1 = −α2 for equal links, where the platform cannot drive the joints in every direction, and tends to zero at α1 = α2, where A_ext has a pole of rank one)"
            ),
            Self::SingularWithinStep { internal, external } => write!(
                f,
                "the joint velocity blew up at a singular shape within one integrator step (at the last sample the A_int measure was {internal:.1e} and the A_ext determinant {external:.1e})"
            ),
        }
    }
}

/// Why a drive stopped before its final time.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct DriveStop {
    /// When.
    pub t: f64,
    /// The shape there.
    pub shape: [f64; 2],
    /// Why.
    pub reason: StopReason,
}

/// The result of a drive.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct DriveOutcome {
    /// Samples every `sample_dt` (and the final point).
    pub series: Vec<DriveSample>,
    /// The last state reached.
    #[cfg_attr(feature = "serde", serde(rename = "final"))]
    pub last: DriveSample,
    /// `None` when the drive reached its final time.
    pub stopped: Option<DriveStop>,
    /// Integrator counters.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub stats: OdeStats,
}

/// The end of a streamed drive ([`drive_each`]).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct DriveEnd {
    /// The last state reached.
    #[cfg_attr(feature = "serde", serde(rename = "final"))]
    pub last: DriveSample,
    /// `None` when the drive reached its final time.
    pub stopped: Option<DriveStop>,
    /// Integrator counters.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub stats: OdeStats,
}

/// Options of a drive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveOptions {
    /// Integrator settings.
    pub ode: OdeOptions,
    /// Sampling interval of the output series.
    pub sample_dt: f64,
    /// Stop when a normalised singularity measure of `A_int` or `A_ext` falls below this.
    pub margin: f64,
}

impl Default for DriveOptions {
    fn default() -> Self {
        Self {
            ode: OdeOptions::with_tolerances(1e-10, 1e-12),
            sample_dt: 0.05,
            margin: 1e-4,
        }
    }
}

/// The longest drive accepted.
pub const MAX_T_END: f64 = 1e6;

/// The most output samples a drive produces (`t_end / sample_dt`).
pub const MAX_SAMPLES: f64 = 1e7;

/// The most forcing cycles (of `ω` and of the phase drift `φ'`) a drive may span.
pub const MAX_CYCLES: f64 = 1e7;

/// Why a drive could not start or finish.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DriveError {
    /// A value is out of range.
    #[error("invalid drive: {reason}")]
    Invalid {
        /// What is wrong.
        reason: String,
    },
    /// The initial shape is singular or too close to a singular set.
    #[error(transparent)]
    Connection(#[from] ConnectionError),
    /// The integrator could not follow the motion (not a singular shape: a step-size collapse,
    /// a non-finite state far from the singular sets, or the step budget).
    #[error("the drive could not be integrated")]
    Integration(#[source] OdeError<ConnectionError>),
}

struct Drive<'a, S, I> {
    platform: &'a OnPlatform<S, 3>,
    inputs: &'a I,
}

impl<S: LocalConnection<3, 2> + RigidBodies<3, 2>, I: PlatformInput> OdeSystem<5> for Drive<'_, S, I> {
    type Error = ConnectionError;
    /// State `[α1, α2, x, y, θ]`.
    fn rhs(&self, t: f64, y: &[f64; 5], dy: &mut [f64; 5]) -> Result<(), ConnectionError> {
        let b = [y[0], y[1]];
        let bd = self.platform.shape_velocity(b, self.inputs.input(t))?;
        let a = self.platform.robot().connection_at(b)?;
        let xi = -(a * SVector::<f64, 2>::from(bd));
        let (s, c) = y[4].sin_cos();
        dy[0] = bd[0];
        dy[1] = bd[1];
        dy[2] = c * xi[0] - s * xi[1];
        dy[3] = s * xi[0] + c * xi[1];
        dy[4] = xi[2];
        Ok(())
    }
}

/// The two singularity measures (internal, external) at a state.
fn measures<S: LocalConnection<3, 2> + RigidBodies<3, 2>>(p: &OnPlatform<S, 3>, y: &[f64; 5]) -> (f64, f64) {
    let b = SVector::<f64, 2>::new(y[0], y[1]);
    let s_int = p.robot().singularity_measure(&b).abs();
    let s_ext = p.invertibility([y[0], y[1]]).map(f64::abs).unwrap_or(0.0);
    (s_int, s_ext)
}

/// Singularity measures below this count as "at a singular shape" when a step fails.
const NEAR_SINGULAR: f64 = 1e-2;

struct Watch<'a, 'e, S, I> {
    platform: &'a OnPlatform<S, 3>,
    inputs: &'a I,
    margin: f64,
    dt: f64,
    next: f64,
    count: u64,
    each: &'e mut dyn FnMut(&DriveSample),
    last_sample: Option<DriveSample>,
    stop: Option<DriveStop>,
}

fn sample<I: PlatformInput>(inputs: &I, t: f64, y: &[f64; 5]) -> DriveSample {
    DriveSample {
        t,
        shape: [y[0], y[1]],
        pose: [y[2], y[3], y[4]],
        input: inputs.input(t),
    }
}

impl<S: LocalConnection<3, 2> + RigidBodies<3, 2>, I: PlatformInput> Observer<5> for Watch<'_, '_, S, I> {
    fn observe(&mut self, step: &mut StepView<'_, 5>) -> Control<5> {
        let (mut t_stop, mut reason) = (f64::INFINITY, None);
        if step.t > step.t_prev {
            let (si, se) = measures(self.platform, &step.y);
            let m = self.margin;
            if si < m
                && let Some((t, _)) = step.locate(|_, y| measures(self.platform, y).0 - m)
                && t < t_stop
            {
                t_stop = t;
                reason = Some(StopReason::InternalSingularity { margin: m });
            }
            if se < m
                && let Some((t, _)) = step.locate(|_, y| measures(self.platform, y).1 - m)
                && t < t_stop
            {
                t_stop = t;
                reason = Some(StopReason::ExternalSingularity { margin: m });
            }
        }
        let end = step.t.min(t_stop);
        while self.next <= end + 1e-12 * end.abs() {
            let y = step.at(self.next);
            let s = sample(self.inputs, self.next, &y);
            (self.each)(&s);
            self.last_sample = Some(s);
            self.count += 1;
            // t_k = k·dt (no accumulated round-off)
            self.next = self.count as f64 * self.dt;
        }
        if let Some(reason) = reason {
            let y = step.at(t_stop);
            self.stop = Some(DriveStop {
                t: t_stop,
                shape: [y[0], y[1]],
                reason,
            });
            return Control::StopAt(t_stop, y);
        }
        Control::Continue
    }
}

/// Drives the passive robot from shape `b0` (pose at the origin, at rest) with `inputs` until
/// `t_end`, or until it comes within `margin` of a singular set, collecting the samples.
///
/// # Errors
/// [`DriveError`] for unusable inputs, a singular initial shape, or an integration failure that
/// is not a singular shape.
pub fn drive<S: LocalConnection<3, 2> + RigidBodies<3, 2>>(
    platform: &OnPlatform<S, 3>,
    inputs: PlatformInputs,
    b0: [f64; 2],
    t_end: f64,
    opts: &DriveOptions,
) -> Result<DriveOutcome, DriveError> {
    let mut series = Vec::new();
    let end = drive_each(platform, inputs, b0, t_end, opts, &mut |s| series.push(*s))?;
    Ok(DriveOutcome {
        series,
        last: end.last,
        stopped: end.stopped,
        stats: end.stats,
    })
}

/// [`drive`], passing each sample to `each` as it is produced instead of storing it (any
/// number of samples runs in constant memory).
///
/// # Errors
/// As [`drive`].
pub fn drive_each<S: LocalConnection<3, 2> + RigidBodies<3, 2>>(
    platform: &OnPlatform<S, 3>,
    inputs: PlatformInputs,
    b0: [f64; 2],
    t_end: f64,
    opts: &DriveOptions,
    each: &mut dyn FnMut(&DriveSample),
) -> Result<DriveEnd, DriveError> {
    let invalid = |reason: String| Err(DriveError::Invalid { reason });
    for (name, v) in [
        ("amplitude", inputs.amplitude),
        ("frequency", inputs.omega),
        ("phase", inputs.phase),
        ("phase rate", inputs.phase_rate),
    ] {
        if !v.is_finite() {
            return invalid(format!("the {name} must be finite, got {v:?}"));
        }
    }
    if inputs.omega <= 0.0 {
        return invalid(format!("the frequency must be positive, got {:?}", inputs.omega));
    }
    if !(t_end > 0.0 && t_end <= MAX_T_END) {
        return invalid(format!("the final time must lie in (0, {MAX_T_END:e}], got {t_end:?}"));
    }
    for (name, rate) in [("frequency", inputs.omega), ("phase rate", inputs.phase_rate)] {
        let cycles = rate.abs() * t_end / std::f64::consts::TAU;
        if cycles.is_nan() || cycles > MAX_CYCLES {
            return invalid(format!(
                "the {name} {rate:e} spans more than {MAX_CYCLES:e} cycles over t-end {t_end:?} (ω t-end / 2π = {cycles:.1e})"
            ));
        }
    }
    drive_input_each(platform, &inputs, b0, t_end, opts, each)
}

/// [`drive_each`] for any body-frame platform input (e.g. a designed one,
/// [`crate::analysis::design`]).
///
/// # Errors
/// As [`drive`].
pub fn drive_input_each<S: LocalConnection<3, 2> + RigidBodies<3, 2>, I: PlatformInput>(
    platform: &OnPlatform<S, 3>,
    inputs: &I,
    b0: [f64; 2],
    t_end: f64,
    opts: &DriveOptions,
    each: &mut dyn FnMut(&DriveSample),
) -> Result<DriveEnd, DriveError> {
    let invalid = |reason: String| Err(DriveError::Invalid { reason });
    if !(t_end > 0.0 && t_end <= MAX_T_END) {
        return invalid(format!("the final time must lie in (0, {MAX_T_END:e}], got {t_end:?}"));
    }
    if !(opts.sample_dt > 0.0 && opts.sample_dt.is_finite()) || t_end / opts.sample_dt > MAX_SAMPLES {
        return invalid(format!(
            "the sampling interval {} gives more than {MAX_SAMPLES:e} samples over t-end {t_end}",
            opts.sample_dt
        ));
    }
    let y0 = [b0[0], b0[1], 0.0, 0.0, 0.0];
    platform.robot().connection_at(b0)?;
    let (si, se) = measures(platform, &y0);
    if si < opts.margin || se < opts.margin {
        return Err(ConnectionError::SingularShape {
            shape: b0.to_vec(),
            reason: format!(
                "the initial shape is within the stopping margin of a singular set (A_int measure {si:.1e}, A_ext invertibility {se:.1e})"
            ),
        }
        .into());
    }
    let sys = Drive { platform, inputs };
    let mut watch = Watch {
        platform,
        inputs,
        margin: opts.margin,
        dt: opts.sample_dt,
        next: 0.0,
        count: 0,
        each,
        last_sample: None,
        stop: None,
    };
    let result = integrate(&sys, 0.0, y0, t_end, &opts.ode, &mut watch);
    let (t, y, stats) = match result {
        Ok(sol) => (sol.t, sol.y, sol.stats),
        Err(e) => {
            let last = watch.last_sample.unwrap_or(sample(inputs, 0.0, &y0));
            let y = [last.shape[0], last.shape[1], last.pose[0], last.pose[1], last.pose[2]];
            let (si, se) = measures(platform, &y);
            // A connection that failed inside a step is a singular shape; a collapsed step or a
            // non-finite state counts as one only next to a singular set.
            let near = si < NEAR_SINGULAR || se < NEAR_SINGULAR;
            let singular = match &e {
                OdeError::System { .. } => true,
                OdeError::StepSizeTooSmall { .. } | OdeError::NonFinite { .. } => near,
                OdeError::MaxSteps { .. } | OdeError::TooMuchWork { .. } | OdeError::InvalidRequest { .. } => false,
            };
            if !singular {
                return Err(DriveError::Integration(e));
            }
            let t_fail = match &e {
                OdeError::System { t, .. } | OdeError::StepSizeTooSmall { t } | OdeError::NonFinite { t } => *t,
                _ => last.t,
            };
            watch.stop = Some(DriveStop {
                t: t_fail,
                shape: last.shape,
                reason: StopReason::SingularWithinStep {
                    internal: si,
                    external: se,
                },
            });
            (last.t, y, OdeStats::default())
        }
    };
    let last = sample(inputs, t, &y);
    if watch.last_sample.is_none_or(|s| s.t < t) {
        (watch.each)(&last);
    }
    Ok(DriveEnd {
        last,
        stopped: watch.stop,
        stats,
    })
}
