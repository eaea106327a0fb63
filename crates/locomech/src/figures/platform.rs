//! Figures of the three-link robot on a movable platform.

// Indexing cannot panic here: the runs and grids this module builds have the fixed sizes it indexes.
#![allow(clippy::indexing_slicing)]

use super::{Caption, FigureError, Table, columns_table, curvature_field, curvature_table, gait_path};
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
    /// [`InvalidParameter`] for non-positive lengths or masses or a negative inertia.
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

fn default_grid() -> ShapeGrid {
    ShapeGrid::from_valid_parts(-FRAC_PI_2, FRAC_PI_2, 151)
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
pub fn platform_curv(p: &PlatformParams) -> Result<PlatformCurv, FigureError> {
    let sys = p.system()?;
    let grid = default_grid();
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
    let torus = ShapeGrid::new(-PI, PI, 121)?;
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
    Ok(PlatformCurv {
        torus_violations,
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

impl PlatformCurv {
    /// Data tables.
    pub fn tables(&self) -> Vec<Table> {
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

    /// Claim and finding.
    pub fn caption(&self) -> Caption {
        let p = &self.params;
        Caption {
            label: "platform-curv".into(),
            title: "u_p (top) and v_p (bottom) components of d(−A_ext), the exterior derivative of the mechanical connection from the robot's joint velocities to the platform's velocity in the robot's body frame".into(),
            claim: "The u_p plot is in general a flipped version of the robot's x plot of Fig. TL-ED (the platform moves opposite to the robot, preserving zero momentum); the v_p plot resembles the robot's θ plot reflected about α1 = −α2.".into(),
            finding: format!(
                "R = {}, M^l = {}, J = {}, M^p = {} (M = {}). On {} regular grid points of the plotted range d(−A_ext)_u < 0 wherever d(−A)_x > 0 ({} exceptions): the sign is flipped there{}, but the shape is not a scaled copy — the ratio d(−A_ext)_u / d(−A)_x ranges over [{:.3}, {:.3}] (−3M^l/M = {:.3} would be an exact flip). v_p against the reflected θ plot: correlation {:.3} (of asinh-scaled values) — a resemblance, not an identity. Both fields inherit the 1/(α1 − α2)² growth at the singular line α1 = α2 (masked). A_ext does not depend on J, and scales exactly with M^l/(3M^l + M^p).",
                p.r,
                p.ml,
                p.j,
                p.mp,
                3.0 * p.ml + p.mp,
                self.compared,
                self.sign_violations,
                match self.torus_violations {
                    (0, n, _) => format!(" and on the whole torus ({n} points)"),
                    (v, n, Some(b)) => format!(
                        " — though not on the whole torus: {v} of {n} points of [−π, π]² break it, e.g. ({:.3}, {:.3})",
                        b[0], b[1]
                    ),
                    (v, n, None) => format!(" ({v:?} of {n} torus points break it)"),
                },
                self.ratio.0,
                self.ratio.1,
                -3.0 * p.ml / (3.0 * p.ml + p.mp),
                self.v_theta_correlation
            ),
        }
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

/// Computes Fig. bodyPlatformControl (4 gait cycles).
///
/// # Errors
/// [`FigureError`] for invalid parameters or a gait that cannot be pushed through the connection.
pub fn body_platform_control(p: &PlatformParams) -> Result<BodyPlatformControl, FigureError> {
    let sys = p.system()?;
    let gait = forward_gait();
    let opts = OdeOptions::with_tolerances(1e-11, 1e-13);
    Ok(BodyPlatformControl {
        params: *p,
        trajectory: trajectory(sys.robot(), &gait, 4, 100, &opts)?,
        inputs: push(&sys, &gait, 400, &opts)?,
        gait,
    })
}

impl BodyPlatformControl {
    /// Data tables.
    pub fn tables(&self) -> Vec<Table> {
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

    /// Claim and finding.
    pub fn caption(&self) -> Caption {
        let last = self.trajectory.last().map(|s| s.2).unwrap_or_else(Pose::identity);
        let cycles = 4.0;
        let amp = |k: usize| self.inputs.series.iter().map(|s| s.2[k].abs()).fold(0.0, f64::max);
        let m = self.inputs.mean;
        Caption {
            label: "bodyPlatformControl".into(),
            title: "Top: the robot's desired fiber trajectory, forward without reorientation. Bottom: the body-frame platform velocities that produce it through the mechanical connection".into(),
            claim: "Pushing the gait of Fig. platform-curv through the platform connection gives the required platform inputs; they contain a constant nonzero offset in u̇_p, so the platform has to travel with the robot.".into(),
            finding: format!(
                "Gait B1 = B2 = {}, φ = {:.4} (centred, clockwise): per cycle the robot's link-1 frame moves by (x, y) = ({:.5}, {:.5}) in its initial frame ({:.1}° from the link-1 axis) with net rotation {:.1e}, so it advances steadily without reorienting ({} cycles shown). Required inputs over one period: mean (u̇_p, v̇_p) = ({:.5}, {:.1e}) against peak magnitudes ({:.4}, {:.4}); the u̇_p offset is nonzero and backwards (the platform recoils while the robot advances), v̇_p averages to zero — as the paper states. The inputs stay finite at the two removable crossings of α1 = α2.",
                self.gait.amplitude()[0],
                self.gait.phase(),
                last.x / cycles,
                last.y / cycles,
                last.y.atan2(last.x).to_degrees(),
                last.theta,
                cycles,
                m[0],
                m[1],
                amp(0),
                amp(1)
            ),
        }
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
    /// Data tables.
    pub fn tables(&self) -> Vec<Table> {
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

    /// Claim and finding.
    pub fn caption(&self) -> Caption {
        let describe = |r: &DriveRun| {
            let o = &r.outcome;
            match &o.stopped {
                Some(s) => format!(
                    "{}: stopped at t = {:.3} s at shape ({:.3}, {:.3}) — {}",
                    r.label, s.t, s.shape[0], s.shape[1], s.reason
                ),
                None => format!(
                    "{}: ran to t = {:.0} s, ending at shape ({:.3}, {:.3}) and pose (x, y, θ) = ({:.4}, {:.4}, {:.4})",
                    r.label, o.last.t, o.last.shape[0], o.last.shape[1], o.last.pose[0], o.last.pose[1], o.last.pose[2]
                ),
            }
        };
        let c0 = self.centres.first().map(|c| c.1).unwrap_or([0.0; 2]);
        let c1 = self.centres.last().map(|c| c.1).unwrap_or([0.0; 2]);
        Caption {
            label: "UVPlatformFeedback".into(),
            title: "Top: platform inputs u̇_p = E sin ωt, v̇_p = E sin(ωt − φ(t)) with a growing lag. Bottom left: the joint trajectory; bottom right: the robot's fiber trajectory".into(),
            claim: "Increasing the relative phase shifts the centre of the resulting joint gait from the third quadrant to the first; the robot first moves forward curving clockwise and, around t = 60, begins curving counter-clockwise.".into(),
            finding: format!(
                "Not reproduced with the stated model (ḃ = −A_ext⁻¹ (u̇_p, v̇_p), R = 1, M^l = 1, M^p = 1, ω = 1, φ(t) = π/2 + πt/100, start at rest at α = (−0.6, −0.15)). The paper does not state its amplitude; of E = {:?} the first to let the robot run 100 s was used. {}. The centre of the joint oscillation moved from ({:.3}, {:.3}) to ({:.3}, {:.3}): it stays in the wedge between α1 = α2 and α1 = −α2 where it started (crossing either line means passing a singular shape of A_int or A_ext), so it cannot travel from the third quadrant to the first, and the fiber motion stays small. {}: larger inputs drive the joints onto a singular line within a fraction of a second.",
                self.amplitudes_tried,
                describe(&self.runs[0]),
                c0[0],
                c0[1],
                c1[0],
                c1[1],
                describe(&self.runs[1])
            ),
        }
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
}

/// Computes Fig. rotationPlatformCurv (θ = 45°, 90°, 180°).
///
/// # Errors
/// [`FigureError`] for invalid parameters.
pub fn rotation_platform_curv(p: &PlatformParams) -> Result<RotationPlatformCurv, FigureError> {
    let sys = p.system()?;
    let grid = default_grid();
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
    Ok(RotationPlatformCurv {
        params: *p,
        headings,
        fields,
        base,
        identity_90,
        identity_180,
    })
}

impl RotationPlatformCurv {
    /// Data tables.
    pub fn tables(&self) -> Vec<Table> {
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

    /// Claim and finding.
    pub fn caption(&self) -> Caption {
        Caption {
            label: "rotationPlatformCurv".into(),
            title: "x_p (top) and y_p (bottom) components of the exterior derivative of Rot(θ) A_ext at robot headings θ = 45°, 90°, 180°".into(),
            claim: "At 90° the x_p plot equals −v_p (the v_p plot of Fig. platform-curv inverted) and y_p equals u_p; at 180° both are inverted from u_p and v_p; the plots deform smoothly with θ.".into(),
            finding: format!(
                "At fixed θ, d(Rot(θ) A_ext) = Rot(θ) dA_ext exactly. Largest relative deviation from the 90° identities x_p = −v_p(0), y_p = u_p(0): {:.1e}; from the 180° identities x_p = −u_p(0), y_p = −v_p(0): {:.1e}. At 45° each plot is the mix (u_p ∓ v_p)/√2.",
                self.identity_90, self.identity_180
            ),
        }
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
pub fn average_platform_curv(p: &PlatformParams) -> Result<AveragePlatformCurv, FigureError> {
    let sys = p.system()?;
    let grid = default_grid();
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
    Ok(AveragePlatformCurv { params: *p, rows })
}

impl AveragePlatformCurv {
    /// Data tables.
    pub fn tables(&self) -> Vec<Table> {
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

    /// Claim and finding.
    pub fn caption(&self) -> Caption {
        let row = |r: &AverageRow| {
            format!(
                "θ ∈ [{:.4}, {:.4}]: gait B1 = B2 = {:.4}, φ = −π/2 gives Θ = {:.4}, ψ = {:.4}, a1 = {:.4}, a2 = {:.4} (harmonic residual {:.1e} rad rms); median relative difference of d(−A_rep) from the fixed-heading plots at {:.0}°: x_p {:.3} inside |α| ≤ π/4 vs {:.3} outside, y_p {:.3} vs {:.3}",
                r.range.0,
                r.range.1,
                r.gait.amplitude()[0],
                r.balance.theta_amplitude,
                r.balance.psi,
                r.balance.a1,
                r.balance.a2,
                r.balance.residual_rms,
                r.reference_heading.to_degrees(),
                r.interior_difference[0],
                r.edge_difference[0],
                r.interior_difference[1],
                r.edge_difference[1]
            )
        };
        Caption {
            label: "averagePlatformCurv".into(),
            title: "Exterior derivatives of the representative connection Rot(a1 α1 + a2 α2 + C) A_ext for θ between π/2 and 2π/3 (top) and between π and 7π/6 (bottom); left: θ(t) and its harmonic-balance fit".into(),
            claim: "The x_p plot of the first row and the y_p plot of the second are not very different from their constant-θ counterparts at 90° and 180°; the other two deform, first at the edges.".into(),
            finding: format!(
                "{}. {}. The heading is set to span each range (C' at its midpoint). Which plot stays close is decided by which component of d(−A_ext) dominates: here |d(−A_ext)_u| is {:.1}× |d(−A_ext)_v| (medians), and a small extra rotation δ changes x_p ≈ −v_p − δ u_p a lot but y_p ≈ u_p − δ v_p little at 90° (the reverse at 180°). So the stable plots are y_p in the first row and x_p in the second — the opposite pairing from the paper's text; the deformations do grow towards the edges, where |a1 α1 + a2 α2| is large.",
                row(&self.rows[0]),
                row(&self.rows[1]),
                self.rows[0].u_over_v
            ),
        }
    }
}
