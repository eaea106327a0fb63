//! Figures of the three-link robot on a movable platform.

// Indexing cannot panic here: the runs and grids this module builds have the fixed sizes it indexes.
#![allow(clippy::indexing_slicing)]

use super::{
    Check, Detail, Figure, FigureError, Table, columns_table, curvature_field, curvature_table, gait_path, number,
};
use crate::analysis::drive::{DriveOptions, DriveOutcome, PlatformInputs, drive};
use crate::analysis::harmonic::{HarmonicBalance, harmonic_balance};
use crate::connection::grid::{GridField, ShapeGrid};
use crate::connection::rotated::{Rotated, ShapeRotated};
use crate::gait::{EllipseGait, Pushed, push, trajectory};
use crate::lie::Pose;
use crate::ode::OdeOptions;
use crate::system::platform::OnPlatform;
use crate::system::wheeled_chain::{BodyFrame, WheeledChain};
use std::f64::consts::{FRAC_PI_2, PI};

/// The robot-on-platform parameters (paper symbols).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlatformParams {
    /// Link length `R`.
    pub r: f64,
    /// Link mass `M^l`.
    pub ml: f64,
    /// Link inertia `J`.
    pub j: f64,
    /// Platform mass `M^p`.
    pub mp: f64,
}

impl Default for PlatformParams {
    /// `R = 1`, `M^l = 1`, `J = 0.1`, `M^p = 1` (the paper does not state its values).
    fn default() -> Self {
        Self {
            r: 1.0,
            ml: 1.0,
            j: 0.1,
            mp: 1.0,
        }
    }
}

impl PlatformParams {
    /// The system these parameters describe.
    ///
    /// # Errors
    /// [`InvalidParameter`](crate::param::InvalidParameter) for non-positive lengths or masses or a negative inertia.
    pub fn system(&self) -> Result<OnPlatform<WheeledChain, 3>, FigureError> {
        let chain = WheeledChain::three_link(self.r, BodyFrame::Link1)?;
        Ok(OnPlatform::wheeled_chain(chain, self.ml, self.j, self.mp)?)
    }
}

/// The gait of Figs. platform-curv and bodyPlatformControl: the centred clockwise unit circle
/// (`B1 = B2 = 1`, `φ = −π/2`), which moves the robot forward without net rotation.
pub fn forward_gait() -> EllipseGait {
    EllipseGait::from_valid_parts([0.0, 0.0], [1.0, 1.0], -FRAC_PI_2, 1.0)
}

/// The parameters of the curvature figures: the system and the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvatureParams {
    /// The system.
    pub system: PlatformParams,
    /// The grid over `[−π/2, π/2]²`.
    pub grid: ShapeGrid,
}

impl CurvatureParams {
    /// Default parameters on a 151×151 grid ([`Detail::Full`]) or a 41×41 one.
    pub fn at(detail: Detail) -> Self {
        let n = match detail {
            Detail::Full => 151,
            Detail::Reduced => 41,
        };
        Self {
            system: PlatformParams::default(),
            grid: ShapeGrid::from_valid_parts(-FRAC_PI_2, FRAC_PI_2, n),
        }
    }
}

/// Largest relative difference between two fields on the points where both are regular.
fn field_difference<const K: usize>(a: &GridField<K>, b: &GridField<K>, scale: impl Fn(&[f64; K]) -> [f64; K]) -> f64 {
    a.values.iter().zip(&b.values).fold(0.0f64, |m, (x, y)| match (x, y) {
        (Some(x), Some(y)) => {
            let y = scale(y);
            (0..K).fold(m, |m, k| m.max((x[k] - y[k]).abs() / (1.0 + x[k].abs())))
        }
        _ => m,
    })
}

/// Fig. platform-curv: `d(−A_ext)` (u_p and v_p) compared with the robot's `d(−A)`.
#[derive(Debug, Clone)]
pub struct PlatformCurv {
    /// Parameters.
    pub params: PlatformParams,
    /// `d(−A_ext)` (components u, v).
    pub external: GridField<2>,
    /// The robot's `d(−A)` (x, y, θ) on the same grid.
    pub internal: GridField<3>,
    /// The gait drawn.
    pub path: Vec<[f64; 2]>,
    /// Grid points where `d(−A)_x > 0` but `d(−A_ext)_u ≥ 0`.
    pub sign_violations: usize,
    /// Grid points compared.
    pub compared: usize,
    /// Range of `d(−A_ext)_u / d(−A)_x`.
    pub ratio: (f64, f64),
    /// Correlation of `asinh d(−A_ext)_v(α1, α2)` with `asinh d(−A)_θ(−α2, −α1)`.
    pub v_theta_correlation: f64,
    /// On the whole torus `[−π, π]²`: points where the sign relation fails, of those compared,
    /// and one of them.
    pub torus_violations: (usize, usize, Option<[f64; 2]>),
    /// Largest relative change of `d(−A_ext)` when `J` is multiplied by 10.
    pub j_dependence: f64,
    /// Largest relative deviation of `d(−A_ext)` with `M^p` tripled from the field scaled by the
    /// ratio of `M^l/(3M^l + M^p)`.
    pub mass_scaling: f64,
    /// The grid parameters.
    pub setup: CurvatureParams,
}

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    sab / (saa * sbb).sqrt()
}

/// Computes Fig. platform-curv.
///
/// # Errors
/// [`FigureError`] for invalid parameters or a gait that cannot be executed.
pub fn platform_curv(cp: &CurvatureParams) -> Result<PlatformCurv, FigureError> {
    let p = &cp.system;
    let sys = p.system()?;
    let grid = cp.grid;
    let external = curvature_field(&sys, &grid);
    let internal = curvature_field(sys.robot(), &grid);
    let n = grid.n();
    let (mut violations, mut compared) = (0, 0);
    let mut ratio = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut va, mut vb) = (Vec::new(), Vec::new());
    for i2 in 0..n {
        for i1 in 0..n {
            if let (Some(e), Some(i)) = (external.get(i1, i2), internal.get(i1, i2)) {
                compared += 1;
                if i[0] > 0.0 && e[0] >= 0.0 {
                    violations += 1;
                }
                let r = e[0] / i[0];
                ratio = (ratio.0.min(r), ratio.1.max(r));
                if let Some(t) = internal.get(n - 1 - i2, n - 1 - i1) {
                    va.push(e[1].asinh());
                    vb.push(t[2].asinh());
                }
            }
        }
    }
    let torus = ShapeGrid::new(-PI, PI, (grid.n() * 4 / 5).max(21))?;
    let (te, ti) = (curvature_field(&sys, &torus), curvature_field(sys.robot(), &torus));
    let mut torus_violations = (0, 0, None);
    for (k, (e, i)) in te.values.iter().zip(&ti.values).enumerate() {
        if let (Some(e), Some(i)) = (e, i) {
            torus_violations.1 += 1;
            if i[0] > 0.0 && e[0] >= 0.0 {
                torus_violations.0 += 1;
                torus_violations
                    .2
                    .get_or_insert(torus.shape(k % torus.n(), k / torus.n()));
            }
        }
    }
    let heavy_j = PlatformParams { j: 10.0 * p.j, ..*p }.system()?;
    let j_dependence = field_difference(&curvature_field(&heavy_j, &grid), &external, |v| *v);
    let heavy_p = PlatformParams { mp: 3.0 * p.mp, ..*p };
    let ratio_of = |q: &PlatformParams| q.ml / (3.0 * q.ml + q.mp);
    let factor = ratio_of(&heavy_p) / ratio_of(p);
    let mass_scaling = field_difference(&curvature_field(&heavy_p.system()?, &grid), &external, |v| {
        v.map(|x| x * factor)
    });
    Ok(PlatformCurv {
        torus_violations,
        j_dependence,
        mass_scaling,
        setup: *cp,
        params: *p,
        external,
        internal,
        path: gait_path(&forward_gait(), 400),
        sign_violations: violations,
        compared,
        ratio,
        v_theta_correlation: correlation(&va, &vb),
    })
}

impl Figure for PlatformCurv {
    type Params = CurvatureParams;
    const LABEL: &'static str = "platform-curv";

    fn params(detail: Detail) -> Result<CurvatureParams, FigureError> {
        Ok(CurvatureParams::at(detail))
    }

    fn compute(p: &CurvatureParams) -> Result<Self, FigureError> {
        platform_curv(p)
    }

    fn parameters(&self) -> &CurvatureParams {
        &self.setup
    }

    fn title(&self) -> String {
        "u_p (top) and v_p (bottom) components of d(−A_ext), the exterior derivative of the mechanical connection from the robot's joint velocities to the platform's velocity in the robot's body frame".into()
    }

    fn claim(&self) -> String {
        "The u_p plot is in general a flipped version of the robot's x plot of Fig. TL-ED (the platform moves opposite to the robot, preserving zero momentum); the v_p plot resembles the robot's θ plot reflected about α1 = −α2.".into()
    }

    fn notes(&self) -> String {
        let p = &self.params;
        format!(
            "R = {}, M^l = {}, J = {}, M^p = {} (M = {}); {} regular grid points of the plotted range compared. The ratio d(−A_ext)_u / d(−A)_x ranges over [{}, {}] (−3M^l/M = {} would be an exact flip). Both fields inherit the 1/(α1 − α2)² growth at the singular line α1 = α2 (masked).",
            p.r,
            p.ml,
            p.j,
            p.mp,
            3.0 * p.ml + p.mp,
            self.compared,
            number(self.ratio.0),
            number(self.ratio.1),
            number(-3.0 * p.ml / (3.0 * p.ml + p.mp)),
        )
    }

    fn checks(&self) -> Vec<Check> {
        let (tv, tn, tb) = self.torus_violations;
        let tb = tb.unwrap_or([f64::NAN; 2]);
        let mut torus = vec![("violations", tv as f64), ("points", tn as f64)];
        if tv > 0 {
            torus.extend([("example α1", tb[0]), ("example α2", tb[1])]);
        }
        vec![
            Check::claim(
                "u-flips-the-sign-of-x",
                "d(−A_ext)_u < 0 wherever d(−A)_x > 0 on the plotted range",
                self.sign_violations == 0 && self.compared > 0,
                &[
                    ("violations", self.sign_violations as f64),
                    ("points", self.compared as f64),
                ],
            ),
            Check::claim(
                "v-resembles-reflected-theta",
                "d(−A_ext)_v correlates with d(−A)_θ reflected about α1 = −α2 (correlation of asinh-scaled values above 0.9)",
                self.v_theta_correlation > 0.9,
                &[("correlation", self.v_theta_correlation)],
            ),
            Check::finding(
                "u-is-not-a-scaled-copy",
                "d(−A_ext)_u / d(−A)_x is not constant (its range is wider than 0.1)",
                self.ratio.1 - self.ratio.0 > 0.1,
                &[("min ratio", self.ratio.0), ("max ratio", self.ratio.1)],
            ),
            Check::finding(
                "sign-flip-fails-somewhere-on-the-torus",
                "on the whole torus [−π, π]² the sign relation fails at some points",
                tv > 0,
                &torus,
            ),
            Check::finding(
                "independent-of-J",
                "d(−A_ext) does not change when J is multiplied by 10 (relative change below 1e-12)",
                self.j_dependence < 1e-12,
                &[("relative change", self.j_dependence)],
            ),
            Check::finding(
                "scales-with-mass-ratio",
                "d(−A_ext) scales exactly with M^l/(3M^l + M^p) when M^p is tripled (relative deviation below 1e-12)",
                self.mass_scaling < 1e-12,
                &[("relative deviation", self.mass_scaling)],
            ),
        ]
    }

    fn tables(&self) -> Vec<Table> {
        vec![
            curvature_table("platform-curv", &self.external, &["u", "v"]),
            columns_table(
                "platform-curv-gait",
                &[
                    ("alpha1", self.path.iter().map(|b| b[0]).collect()),
                    ("alpha2", self.path.iter().map(|b| b[1]).collect()),
                ],
            ),
        ]
    }
}

/// Fig. bodyPlatformControl: a desired forward motion and the platform inputs it requires.
#[derive(Debug, Clone)]
pub struct BodyPlatformControl {
    /// Parameters.
    pub params: PlatformParams,
    /// The gait.
    pub gait: EllipseGait,
    /// Robot trajectory `(t, b, g)` over several cycles.
    pub trajectory: Vec<(f64, [f64; 2], Pose<f64>)>,
    /// Required body-frame platform velocities over one period, and their mean.
    pub inputs: Pushed<2, 2>,
}

/// Gait cycles of Fig. bodyPlatformControl.
pub const CYCLES: usize = 4;

/// Computes Fig. bodyPlatformControl ([`CYCLES`] gait cycles).
///
/// # Errors
/// [`FigureError`] for invalid parameters or a gait that cannot be pushed through the connection.
pub fn body_platform_control(p: &PlatformParams) -> Result<BodyPlatformControl, FigureError> {
    let sys = p.system()?;
    let gait = forward_gait();
    let opts = OdeOptions::with_tolerances(1e-11, 1e-13);
    Ok(BodyPlatformControl {
        params: *p,
        trajectory: trajectory(sys.robot(), &gait, CYCLES, 100, &opts)?,
        inputs: push(&sys, &gait, 400, &opts)?,
        gait,
    })
}

impl Figure for BodyPlatformControl {
    type Params = PlatformParams;
    const LABEL: &'static str = "bodyPlatformControl";

    fn params(_: Detail) -> Result<PlatformParams, FigureError> {
        Ok(PlatformParams::default())
    }

    fn compute(p: &PlatformParams) -> Result<Self, FigureError> {
        body_platform_control(p)
    }

    fn parameters(&self) -> &PlatformParams {
        &self.params
    }

    fn title(&self) -> String {
        "Top: the robot's desired fiber trajectory, forward without reorientation. Bottom: the body-frame platform velocities that produce it through the mechanical connection".into()
    }

    fn claim(&self) -> String {
        "Pushing the gait of Fig. platform-curv through the platform connection gives the required platform inputs; they contain a constant nonzero offset in u̇_p, so the platform has to travel with the robot.".into()
    }

    fn notes(&self) -> String {
        let last = self.last();
        format!(
            "Gait B1 = B2 = {}, φ = {} (centred, clockwise), {CYCLES} cycles: per cycle the robot's link-1 frame moves by (x, y) = ({}, {}) in its initial frame ({}° from the link-1 axis). Required inputs over one period: mean (u̇_p, v̇_p) = ({}, {}), peak magnitudes ({}, {}). The inputs stay finite at the two removable crossings of α1 = α2.",
            self.gait.amplitude()[0],
            number(self.gait.phase()),
            number(last.x / CYCLES as f64),
            number(last.y / CYCLES as f64),
            number(last.y.atan2(last.x).to_degrees()),
            number(self.inputs.mean[0]),
            number(self.inputs.mean[1]),
            number(self.peak(0)),
            number(self.peak(1)),
        )
    }

    fn checks(&self) -> Vec<Check> {
        let last = self.last();
        let m = self.inputs.mean;
        let finite = self.inputs.series.iter().all(|s| s.2.iter().all(|v| v.is_finite()));
        vec![
            Check::claim(
                "u-has-a-nonzero-offset",
                "the mean of u̇_p over a period is nonzero (above 1 % of its peak magnitude)",
                m[0].abs() > 0.01 * self.peak(0),
                &[("mean u̇_p", m[0]), ("peak |u̇_p|", self.peak(0))],
            ),
            Check::finding(
                "v-averages-to-zero",
                "the mean of v̇_p over a period vanishes (below 1e-9 of its peak magnitude)",
                m[1].abs() < 1e-9 * self.peak(1),
                &[("mean v̇_p", m[1]), ("peak |v̇_p|", self.peak(1))],
            ),
            Check::finding(
                "platform-recoils",
                "the u̇_p offset is backwards (the platform recoils while the robot advances)",
                m[0] < 0.0 && last.x > 0.0,
                &[("mean u̇_p", m[0]), ("robot x after the cycles", last.x)],
            ),
            Check::finding(
                "forward-without-reorienting",
                "the robot advances (x > 0) with net rotation below 1e-9 rad over the cycles shown",
                last.x > 0.0 && last.theta.abs() < 1e-9,
                &[("x", last.x), ("θ", last.theta)],
            ),
            Check::finding(
                "inputs-finite",
                "the required inputs are finite at every sample, including the crossings of α1 = α2",
                finite && !self.inputs.series.is_empty(),
                &[("samples", self.inputs.series.len() as f64)],
            ),
        ]
    }

    fn tables(&self) -> Vec<Table> {
        let tr = &self.trajectory;
        let inp = &self.inputs.series;
        vec![
            columns_table(
                "bodyPlatformControl-trajectory",
                &[
                    ("t", tr.iter().map(|s| s.0).collect()),
                    ("alpha1", tr.iter().map(|s| s.1[0]).collect()),
                    ("alpha2", tr.iter().map(|s| s.1[1]).collect()),
                    ("x", tr.iter().map(|s| s.2.x).collect()),
                    ("y", tr.iter().map(|s| s.2.y).collect()),
                    ("theta", tr.iter().map(|s| s.2.theta).collect()),
                ],
            ),
            columns_table(
                "bodyPlatformControl-inputs",
                &[
                    ("t", inp.iter().map(|s| s.0).collect()),
                    ("alpha1", inp.iter().map(|s| s.1[0]).collect()),
                    ("alpha2", inp.iter().map(|s| s.1[1]).collect()),
                    ("u_p_dot", inp.iter().map(|s| s.2[0]).collect()),
                    ("v_p_dot", inp.iter().map(|s| s.2[1]).collect()),
                ],
            ),
        ]
    }
}

impl BodyPlatformControl {
    fn last(&self) -> Pose<f64> {
        self.trajectory.last().map(|s| s.2).unwrap_or_else(Pose::identity)
    }

    fn peak(&self, k: usize) -> f64 {
        self.inputs.series.iter().map(|s| s.2[k].abs()).fold(0.0, f64::max)
    }
}

/// One drive of Fig. UVPlatformFeedback.
#[derive(Debug, Clone)]
pub struct DriveRun {
    /// Short name.
    pub label: String,
    /// Initial shape.
    pub shape0: [f64; 2],
    /// Inputs.
    pub inputs: PlatformInputs,
    /// Outcome.
    pub outcome: DriveOutcome,
}

/// Fig. UVPlatformFeedback: platform inputs with a drifting relative phase driving a passive robot.
#[derive(Debug, Clone)]
pub struct UvPlatformFeedback {
    /// Parameters.
    pub params: PlatformParams,
    /// The runs: small amplitude over the paper's horizon, and unit amplitude.
    pub runs: Vec<DriveRun>,
    /// Centre of the joint oscillation over successive input periods of the first run.
    pub centres: Vec<(f64, [f64; 2])>,
    /// Input amplitudes tried, largest first, until one ran the full 100 s.
    pub amplitudes_tried: Vec<f64>,
}

/// Computes Fig. UVPlatformFeedback.
///
/// # Errors
/// [`FigureError`] for invalid parameters or a drive that cannot start.
pub fn uv_platform_feedback(p: &PlatformParams) -> Result<UvPlatformFeedback, FigureError> {
    let sys = p.system()?;
    let opts = DriveOptions {
        sample_dt: 0.02,
        ..DriveOptions::default()
    };
    // The paper does not state its input amplitude: take the largest of a few that lets the
    // passive robot run the paper's 100 s, then show what unit inputs do.
    let b0 = [-0.6, -0.15];
    let mk = |amplitude: f64| PlatformInputs {
        amplitude,
        omega: 1.0,
        phase: FRAC_PI_2,
        phase_rate: PI / 100.0,
    };
    let run = |label: String, inputs: PlatformInputs| -> Result<DriveRun, FigureError> {
        // large inputs reach a singular shape within a fraction of a second: sample them finely
        let opts = DriveOptions {
            sample_dt: if inputs.amplitude >= 0.1 { 0.002 } else { opts.sample_dt },
            ..opts
        };
        let outcome = drive(&sys, inputs, b0, 100.0, &opts)?;
        Ok(DriveRun {
            label,
            shape0: b0,
            inputs,
            outcome,
        })
    };
    let mut runs = Vec::new();
    let mut tried = Vec::new();
    for e in [0.01, 0.005, 0.003, 0.002, 0.001, 0.0005] {
        let r = run(format!("E = {e}, phase lag growing by π over 100 s"), mk(e))?;
        let survived = r.outcome.stopped.is_none();
        tried.push(e);
        if survived {
            runs.push(r);
            break;
        }
    }
    if runs.is_empty() {
        runs.push(run("E = 0.0005".into(), mk(0.0005))?);
    }
    runs.push(run("unit inputs E = 1".into(), mk(1.0))?);
    // centre of the joint oscillation over each input period of the first run
    let first = &runs[0];
    let period = std::f64::consts::TAU / first.inputs.omega;
    let mut centres = Vec::new();
    let mut acc = ([0.0; 2], 0usize, 0.0);
    for s in &first.outcome.series {
        let k = (s.t / period).floor();
        if k > acc.2 && acc.1 > 0 {
            centres.push((
                (acc.2 + 0.5) * period,
                [acc.0[0] / acc.1 as f64, acc.0[1] / acc.1 as f64],
            ));
            acc = ([0.0; 2], 0, k);
        }
        acc.0[0] += s.shape[0];
        acc.0[1] += s.shape[1];
        acc.1 += 1;
        acc.2 = k;
    }
    Ok(UvPlatformFeedback {
        params: *p,
        runs,
        centres,
        amplitudes_tried: tried,
    })
}

impl UvPlatformFeedback {
    /// Heading change of the first run over `[t0, t1]` (from its nearest samples).
    pub fn heading_change(&self, t0: f64, t1: f64) -> f64 {
        let s = &self.runs[0].outcome.series;
        let at = |t: f64| {
            s.iter()
                .min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()))
                .map_or(0.0, |v| v.pose[2])
        };
        at(t1) - at(t0)
    }
}

impl Figure for UvPlatformFeedback {
    type Params = PlatformParams;
    const LABEL: &'static str = "UVPlatformFeedback";

    fn params(_: Detail) -> Result<PlatformParams, FigureError> {
        Ok(PlatformParams::default())
    }

    fn compute(p: &PlatformParams) -> Result<Self, FigureError> {
        uv_platform_feedback(p)
    }

    fn parameters(&self) -> &PlatformParams {
        &self.params
    }

    fn title(&self) -> String {
        "Top: platform inputs u̇_p = E sin ωt, v̇_p = E sin(ωt − φ(t)) with a growing lag. Bottom left: the joint trajectory; bottom right: the robot's fiber trajectory".into()
    }

    fn claim(&self) -> String {
        "Increasing the relative phase shifts the centre of the resulting joint gait from the third quadrant to the first; the robot first moves forward curving clockwise and, around t = 60, begins curving counter-clockwise.".into()
    }

    fn notes(&self) -> String {
        let describe = |r: &DriveRun| {
            let o = &r.outcome;
            match &o.stopped {
                Some(s) => format!(
                    "{}: stopped at t = {} s at shape ({}, {}) — {}",
                    r.label,
                    number(s.t),
                    number(s.shape[0]),
                    number(s.shape[1]),
                    s.reason
                ),
                None => format!(
                    "{}: ran to t = {} s, ending at shape ({}, {}) and pose (x, y, θ) = ({}, {}, {})",
                    r.label,
                    number(o.last.t),
                    number(o.last.shape[0]),
                    number(o.last.shape[1]),
                    number(o.last.pose[0]),
                    number(o.last.pose[1]),
                    number(o.last.pose[2])
                ),
            }
        };
        let runs: Vec<String> = self.runs.iter().map(describe).collect();
        format!(
            "Model ḃ = −A_ext⁻¹ (u̇_p, v̇_p), ω = 1, φ(t) = π/2 + πt/100, start at rest at α = (−0.6, −0.15). The paper does not state its amplitude; of E = {:?} the first to let the robot run 100 s was used. {}. Crossing α1 = α2 or α1 = −α2 means passing a singular shape of A_int or A_ext.",
            self.amplitudes_tried,
            runs.join("; ")
        )
    }

    fn checks(&self) -> Vec<Check> {
        let c0 = self.centres.first().map_or([f64::NAN; 2], |c| c.1);
        let c1 = self.centres.last().map_or([f64::NAN; 2], |c| c.1);
        let wedge = |c: [f64; 2]| ((c[0] - c[1]).signum(), (c[0] + c[1]).signum());
        let in_wedge = self.centres.iter().all(|c| wedge(c.1) == wedge(c0));
        let (early, late) = (self.heading_change(0.0, 60.0), self.heading_change(60.0, 100.0));
        let first = &self.runs[0].outcome;
        let unit = self.runs.last().map(|r| &r.outcome);
        let unit_stop = unit.and_then(|o| o.stopped.as_ref()).map_or(f64::INFINITY, |s| s.t);
        vec![
            Check::claim(
                "centre-moves-to-the-first-quadrant",
                "the centre of the joint oscillation ends in the first quadrant (α1, α2 > 0)",
                c1[0] > 0.0 && c1[1] > 0.0,
                &[("final centre α1", c1[0]), ("final centre α2", c1[1])],
            ),
            Check::claim(
                "turns-clockwise-then-counter-clockwise",
                "the heading decreases over 0 ≤ t ≤ 60 and increases over 60 ≤ t ≤ 100",
                early < 0.0 && late > 0.0,
                &[("Δθ over [0, 60]", early), ("Δθ over [60, 100]", late)],
            ),
            Check::finding(
                "centre-stays-in-its-wedge",
                "the centre stays in the wedge between α1 = α2 and α1 = −α2 where it started",
                in_wedge && !self.centres.is_empty(),
                &[
                    ("initial centre α1", c0[0]),
                    ("initial centre α2", c0[1]),
                    ("final centre α1", c1[0]),
                    ("final centre α2", c1[1]),
                ],
            ),
            Check::finding(
                "small-inputs-run-the-full-horizon",
                "the small-amplitude run reaches t = 100 s without meeting a singular shape",
                first.stopped.is_none(),
                &[("final t", first.last.t)],
            ),
            Check::finding(
                "unit-inputs-reach-a-singular-shape",
                "unit inputs drive the joints to a singular shape within 1 s",
                unit_stop < 1.0,
                &[("stop t", unit_stop)],
            ),
        ]
    }

    fn tables(&self) -> Vec<Table> {
        let mut out = Vec::new();
        for (k, r) in self.runs.iter().enumerate() {
            let s = &r.outcome.series;
            out.push(columns_table(
                &format!("UVPlatformFeedback-run{}", k + 1),
                &[
                    ("t", s.iter().map(|v| v.t).collect()),
                    ("u_p_dot", s.iter().map(|v| v.input[0]).collect()),
                    ("v_p_dot", s.iter().map(|v| v.input[1]).collect()),
                    ("alpha1", s.iter().map(|v| v.shape[0]).collect()),
                    ("alpha2", s.iter().map(|v| v.shape[1]).collect()),
                    ("x", s.iter().map(|v| v.pose[0]).collect()),
                    ("y", s.iter().map(|v| v.pose[1]).collect()),
                    ("theta", s.iter().map(|v| v.pose[2]).collect()),
                ],
            ));
        }
        out.push(columns_table(
            "UVPlatformFeedback-centres",
            &[
                ("t", self.centres.iter().map(|c| c.0).collect()),
                ("alpha1", self.centres.iter().map(|c| c.1[0]).collect()),
                ("alpha2", self.centres.iter().map(|c| c.1[1]).collect()),
            ],
        ));
        out
    }
}

/// Fig. rotationPlatformCurv: `d(Rot(θ) A_ext)` at fixed headings.
#[derive(Debug, Clone)]
pub struct RotationPlatformCurv {
    /// Parameters.
    pub params: PlatformParams,
    /// The headings (radians).
    pub headings: Vec<f64>,
    /// `d(−Rot(θ) A_ext)` (x_p, y_p) per heading.
    pub fields: Vec<GridField<2>>,
    /// `d(−A_ext)` at θ = 0.
    pub base: GridField<2>,
    /// Largest deviation from the 90° identity `x_p = −v_p(0)`, `y_p = u_p(0)`.
    pub identity_90: f64,
    /// Largest deviation from the 180° identity `x_p = −u_p(0)`, `y_p = −v_p(0)`.
    pub identity_180: f64,
    /// Largest deviation from the 45° mix `x_p = (u_p − v_p)/√2`, `y_p = (u_p + v_p)/√2`.
    pub identity_45: f64,
    /// The grid parameters.
    pub setup: CurvatureParams,
}

/// Computes Fig. rotationPlatformCurv (θ = 45°, 90°, 180°).
///
/// # Errors
/// [`FigureError`] for invalid parameters.
pub fn rotation_platform_curv(cp: &CurvatureParams) -> Result<RotationPlatformCurv, FigureError> {
    let p = &cp.system;
    let sys = p.system()?;
    let grid = cp.grid;
    let headings = vec![PI / 4.0, FRAC_PI_2, PI];
    let fields: Vec<GridField<2>> = headings
        .iter()
        .map(|&theta| curvature_field(&Rotated { inner: &sys, theta }, &grid))
        .collect();
    let base = curvature_field(&sys, &grid);
    let dev = |f: &GridField<2>, map: &dyn Fn([f64; 2]) -> [f64; 2]| {
        f.values
            .iter()
            .zip(&base.values)
            .fold(0.0f64, |m, (a, b)| match (a, b) {
                (Some(a), Some(b)) => {
                    let e = map(*b);
                    let s = 1.0 + b[0].abs().max(b[1].abs());
                    m.max((a[0] - e[0]).abs() / s).max((a[1] - e[1]).abs() / s)
                }
                _ => m,
            })
    };
    let identity_90 = dev(&fields[1], &|b| [-b[1], b[0]]);
    let identity_180 = dev(&fields[2], &|b| [-b[0], -b[1]]);
    let r = std::f64::consts::FRAC_1_SQRT_2;
    let identity_45 = dev(&fields[0], &|b| [r * (b[0] - b[1]), r * (b[0] + b[1])]);
    Ok(RotationPlatformCurv {
        setup: *cp,
        identity_45,
        params: *p,
        headings,
        fields,
        base,
        identity_90,
        identity_180,
    })
}

impl Figure for RotationPlatformCurv {
    type Params = CurvatureParams;
    const LABEL: &'static str = "rotationPlatformCurv";

    fn params(detail: Detail) -> Result<CurvatureParams, FigureError> {
        Ok(CurvatureParams::at(detail))
    }

    fn compute(p: &CurvatureParams) -> Result<Self, FigureError> {
        rotation_platform_curv(p)
    }

    fn parameters(&self) -> &CurvatureParams {
        &self.setup
    }

    fn title(&self) -> String {
        "x_p (top) and y_p (bottom) components of the exterior derivative of Rot(θ) A_ext at robot headings θ = 45°, 90°, 180°".into()
    }

    fn claim(&self) -> String {
        "At 90° the x_p plot equals −v_p (the v_p plot of Fig. platform-curv inverted) and y_p equals u_p; at 180° both are inverted from u_p and v_p; the plots deform smoothly with θ.".into()
    }

    fn notes(&self) -> String {
        "At fixed θ, d(Rot(θ) A_ext) = Rot(θ) dA_ext exactly, so each plot is a rotation of the pair (u_p, v_p) of Fig. platform-curv; deviations are relative to 1 + |d(−A_ext)|.".into()
    }

    fn checks(&self) -> Vec<Check> {
        vec![
            Check::claim(
                "identities-at-90-degrees",
                "at 90°, x_p = −v_p(0) and y_p = u_p(0) (largest deviation below 1e-12)",
                self.identity_90 < 1e-12,
                &[("deviation", self.identity_90)],
            ),
            Check::claim(
                "identities-at-180-degrees",
                "at 180°, x_p = −u_p(0) and y_p = −v_p(0) (largest deviation below 1e-12)",
                self.identity_180 < 1e-12,
                &[("deviation", self.identity_180)],
            ),
            Check::claim(
                "smooth-mix-at-45-degrees",
                "at 45°, x_p = (u_p − v_p)/√2 and y_p = (u_p + v_p)/√2 (largest deviation below 1e-12)",
                self.identity_45 < 1e-12,
                &[("deviation", self.identity_45)],
            ),
        ]
    }

    fn tables(&self) -> Vec<Table> {
        self.headings
            .iter()
            .zip(&self.fields)
            .map(|(h, f)| {
                curvature_table(
                    &format!("rotationPlatformCurv-{:.0}deg", h.to_degrees()),
                    f,
                    &["x_p", "y_p"],
                )
            })
            .collect()
    }
}

/// One row of Fig. averagePlatformCurv.
#[derive(Debug, Clone)]
pub struct AverageRow {
    /// The heading range `[lo, hi]`.
    pub range: (f64, f64),
    /// The gait whose heading spans the range (centred, `B1 = B2`, `φ = −π/2`).
    pub gait: EllipseGait,
    /// Harmonic balance of the heading along it.
    pub balance: HarmonicBalance,
    /// The constant of the representative heading `θ = a1 α1 + a2 α2 + C'`, `C' = (lo + hi)/2`.
    pub offset: f64,
    /// `d(−A_rep)` (x_p, y_p).
    pub field: GridField<2>,
    /// The fixed-heading counterpart (90° or 180°).
    pub reference_heading: f64,
    /// `d(−Rot(θ_ref) A_ext)`.
    pub reference: GridField<2>,
    /// Median relative difference to the reference, (x_p, y_p), inside `|α| ≤ half range`.
    pub interior_difference: [f64; 2],
    /// Same, in the outer band.
    pub edge_difference: [f64; 2],
    /// `(t, θ(t) + C' − C, fit)` over one period.
    pub heading: Vec<(f64, f64, f64)>,
    /// Median `|d(−A_ext)_u| / median |d(−A_ext)_v|` over the grid.
    pub u_over_v: f64,
}

/// Fig. averagePlatformCurv: representative connections for two heading ranges.
#[derive(Debug, Clone)]
pub struct AveragePlatformCurv {
    /// Parameters.
    pub params: PlatformParams,
    /// The two rows.
    pub rows: Vec<AverageRow>,
    /// The grid parameters.
    pub setup: CurvatureParams,
}

/// The centred `B1 = B2 = B`, `φ = −π/2` gait whose heading amplitude `Θ` is `target`.
fn gait_for_amplitude<C: crate::connection::LocalConnection<3, 2>>(
    conn: &C,
    target: f64,
    opts: &OdeOptions,
) -> Result<(EllipseGait, HarmonicBalance), FigureError> {
    let make = |b: f64| EllipseGait::new([0.0, 0.0], [b, b], -FRAC_PI_2, 1.0);
    let theta = |b: f64| -> Result<(f64, HarmonicBalance), FigureError> {
        let hb = harmonic_balance(conn, &make(b)?, opts)?;
        Ok((hb.theta_amplitude, hb))
    };
    let (mut lo, mut hi) = (0.05, 1.5);
    let (t_hi, _) = theta(hi)?;
    if t_hi < target {
        return Err(FigureError::Unreachable {
            max_amplitude: hi,
            target,
        });
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if theta(mid)?.0 < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let b = 0.5 * (lo + hi);
    Ok((make(b)?, theta(b)?.1))
}

/// The median of `v` (an error naming `what` when `v` is empty).
fn median(mut v: Vec<f64>, what: &'static str) -> Result<f64, FigureError> {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().ok_or(FigureError::NoData { what })
}

/// Computes Fig. averagePlatformCurv for θ in `[π/2, 2π/3]` and `[π, 7π/6]`.
///
/// # Errors
/// [`FigureError`] for invalid parameters or a harmonic balance that cannot be made.
pub fn average_platform_curv(cp: &CurvatureParams) -> Result<AveragePlatformCurv, FigureError> {
    let p = &cp.system;
    let sys = p.system()?;
    let grid = cp.grid;
    let opts = OdeOptions::with_tolerances(1e-11, 1e-13);
    let mut rows = Vec::new();
    for (lo, hi, reference_heading) in [(FRAC_PI_2, 2.0 * PI / 3.0, FRAC_PI_2), (PI, 7.0 * PI / 6.0, PI)] {
        let (gait, balance) = gait_for_amplitude(sys.robot(), 0.5 * (hi - lo), &opts)?;
        let offset = 0.5 * (lo + hi);
        let rep = ShapeRotated {
            inner: &sys,
            coefficients: [balance.a1, balance.a2],
            center: gait.center(),
            offset,
        };
        let field = curvature_field(&rep, &grid);
        let reference = curvature_field(
            &Rotated {
                inner: &sys,
                theta: reference_heading,
            },
            &grid,
        );
        let half = 0.5 * (grid.hi() - grid.lo()) * 0.5;
        let (mut inner, mut edge) = ([Vec::new(), Vec::new()], [Vec::new(), Vec::new()]);
        let n = grid.n();
        let scale: Vec<f64> = (0..2)
            .map(|k| {
                median(
                    reference.values.iter().flatten().map(|v| v[k].abs()).collect(),
                    "the reference curvature",
                )
            })
            .collect::<Result<_, _>>()?;
        for i2 in 0..n {
            for i1 in 0..n {
                if let (Some(a), Some(r)) = (field.get(i1, i2), reference.get(i1, i2)) {
                    let b = grid.shape(i1, i2);
                    let interior = b[0].abs() <= half && b[1].abs() <= half;
                    for k in 0..2 {
                        let d = (a[k] - r[k]).abs() / (r[k].abs() + scale[k]);
                        if interior { inner[k].push(d) } else { edge[k].push(d) }
                    }
                }
            }
        }
        let base = curvature_field(&sys, &grid);
        let u_over_v = median(
            base.values.iter().flatten().map(|v| v[0].abs()).collect(),
            "d(−A_ext)_u",
        )? / median(
            base.values.iter().flatten().map(|v| v[1].abs()).collect(),
            "d(−A_ext)_v",
        )?;
        let tr = trajectory(sys.robot(), &gait, 1, 200, &opts)?;
        let heading = tr
            .iter()
            .map(|(t, b, g)| {
                let fit = balance.a1 * b[0] + balance.a2 * b[1] + offset;
                (*t, g.theta + offset - balance.c, fit)
            })
            .collect();
        rows.push(AverageRow {
            range: (lo, hi),
            gait,
            balance,
            offset,
            field,
            reference_heading,
            reference,
            interior_difference: [
                median(inner[0].clone(), "the interior of the grid")?,
                median(inner[1].clone(), "the interior of the grid")?,
            ],
            edge_difference: [
                median(edge[0].clone(), "the edge of the grid")?,
                median(edge[1].clone(), "the edge of the grid")?,
            ],
            heading,
            u_over_v,
        });
    }
    Ok(AveragePlatformCurv {
        params: *p,
        setup: *cp,
        rows,
    })
}

impl Figure for AveragePlatformCurv {
    type Params = CurvatureParams;
    const LABEL: &'static str = "averagePlatformCurv";

    fn params(detail: Detail) -> Result<CurvatureParams, FigureError> {
        Ok(CurvatureParams::at(detail))
    }

    fn compute(p: &CurvatureParams) -> Result<Self, FigureError> {
        average_platform_curv(p)
    }

    fn parameters(&self) -> &CurvatureParams {
        &self.setup
    }

    fn title(&self) -> String {
        "Exterior derivatives of the representative connection Rot(a1 α1 + a2 α2 + C) A_ext for θ between π/2 and 2π/3 (top) and between π and 7π/6 (bottom); left: θ(t) and its harmonic-balance fit".into()
    }

    fn claim(&self) -> String {
        "The x_p plot of the first row and the y_p plot of the second are not very different from their constant-θ counterparts at 90° and 180°; the other two deform, first at the edges.".into()
    }

    fn notes(&self) -> String {
        let row = |r: &AverageRow| {
            format!(
                "θ ∈ [{}, {}]: gait B1 = B2 = {}, φ = −π/2 gives Θ = {}, ψ = {}, a1 = {}, a2 = {} (harmonic residual {} rad rms); median relative difference from the fixed-heading plots at {}°: x_p {} inside |α| ≤ π/4 and {} outside, y_p {} and {}",
                number(r.range.0),
                number(r.range.1),
                number(r.gait.amplitude()[0]),
                number(r.balance.theta_amplitude),
                number(r.balance.psi),
                number(r.balance.a1),
                number(r.balance.a2),
                number(r.balance.residual_rms),
                number(r.reference_heading.to_degrees()),
                number(r.interior_difference[0]),
                number(r.edge_difference[0]),
                number(r.interior_difference[1]),
                number(r.edge_difference[1])
            )
        };
        let rows: Vec<String> = self.rows.iter().map(row).collect();
        format!(
            "{}. The heading is set to span each range (C' at its midpoint). |d(−A_ext)_u| is {}× |d(−A_ext)_v| (medians): a small extra rotation δ changes x_p ≈ −v_p − δ u_p more than y_p ≈ u_p − δ v_p at 90°, and the reverse at 180°.",
            rows.join(". "),
            number(self.rows[0].u_over_v)
        )
    }

    fn checks(&self) -> Vec<Check> {
        let (a, b) = (&self.rows[0], &self.rows[1]);
        let mut checks = vec![
            Check::claim(
                "first-row-x-stays-close",
                "in the first row x_p stays closer to its 90° counterpart than y_p (median relative difference inside |α| ≤ π/4)",
                a.interior_difference[0] < a.interior_difference[1],
                &[("x_p", a.interior_difference[0]), ("y_p", a.interior_difference[1])],
            ),
            Check::claim(
                "second-row-y-stays-close",
                "in the second row y_p stays closer to its 180° counterpart than x_p (median relative difference inside |α| ≤ π/4)",
                b.interior_difference[1] < b.interior_difference[0],
                &[("x_p", b.interior_difference[0]), ("y_p", b.interior_difference[1])],
            ),
        ];
        // the plots that stay close, whichever they are, deform towards the edges
        let close = |r: &AverageRow| usize::from(r.interior_difference[1] < r.interior_difference[0]);
        let (ka, kb) = (close(a), close(b));
        checks.push(Check::claim(
            "deformation-grows-towards-the-edges",
            "the plot that stays close in each row differs more outside |α| ≤ π/4 than inside",
            a.edge_difference[ka] > a.interior_difference[ka] && b.edge_difference[kb] > b.interior_difference[kb],
            &[
                ("row 1 inside", a.interior_difference[ka]),
                ("row 1 outside", a.edge_difference[ka]),
                ("row 2 inside", b.interior_difference[kb]),
                ("row 2 outside", b.edge_difference[kb]),
            ],
        ));
        checks.push(Check::finding(
            "opposite-pairing",
            "the plots that stay close are y_p in the first row and x_p in the second",
            ka == 1 && kb == 0,
            &[
                ("row 1 y_p", a.interior_difference[1]),
                ("row 2 x_p", b.interior_difference[0]),
            ],
        ));
        for (k, r) in self.rows.iter().enumerate() {
            let half = 0.5 * (r.range.1 - r.range.0);
            checks.push(Check::finding(
                &format!("row-{}-heading-spans-its-range", k + 1),
                format!(
                    "row {}: the gait's heading amplitude Θ equals half the range (within 1e-9) and the harmonic fit's residual is below 1 % of Θ",
                    k + 1
                ),
                (r.balance.theta_amplitude - half).abs() < 1e-9 && r.balance.residual_rms < 0.01 * half,
                &[
                    ("Θ", r.balance.theta_amplitude),
                    ("half range", half),
                    ("residual rms", r.balance.residual_rms),
                ],
            ));
        }
        checks
    }

    fn tables(&self) -> Vec<Table> {
        let mut out = Vec::new();
        for (k, r) in self.rows.iter().enumerate() {
            out.push(curvature_table(
                &format!("averagePlatformCurv-row{}", k + 1),
                &r.field,
                &["x_p", "y_p"],
            ));
            out.push(columns_table(
                &format!("averagePlatformCurv-row{}-heading", k + 1),
                &[
                    ("t", r.heading.iter().map(|h| h.0).collect()),
                    ("theta", r.heading.iter().map(|h| h.1).collect()),
                    ("theta_fit", r.heading.iter().map(|h| h.2).collect()),
                ],
            ));
        }
        out
    }
}
