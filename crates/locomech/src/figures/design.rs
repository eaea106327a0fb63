//! A figure beyond the paper: the least-effort platform input for a loop like the paper's gait.
//! The paper pushes its gait (the centred clockwise unit circle) through `A_ext` to get the
//! platform input it requires; that gait crosses both singular sets, so no platform input can
//! drive a passive robot around it. The least-acceleration input for a clockwise loop of the
//! same period, kept clear of both sets, is designed ([`crate::analysis::design`]), drawn on the
//! map of `A_ext`'s normalised determinant against the naive circle of the same area, and
//! driven forward to check that it reproduces its loop.

use super::platform::{PlatformParams, forward_gait};
use super::{Check, Detail, Figure, FigureError, Table, columns_table, gait_path, number};
use crate::analysis::design::{
    DesignError, Effort, Evaluation, LoopDesign, LoopProblem, Target, design, evaluate, signed_area,
};
use crate::analysis::drive::{DriveOptions, drive_input_each};
use crate::connection::LocalConnection;
use crate::connection::grid::{GridField, ShapeGrid, evaluate as grid_evaluate};
use crate::gait::{FourierGait, Gait};
use std::f64::consts::TAU;

/// The parameters of Fig. platformDesign.
#[derive(Debug, Clone, PartialEq)]
pub struct PlatformDesignParams {
    /// The robot and platform.
    pub system: PlatformParams,
    /// The signed area of the loop (negative: clockwise, as the paper's gait).
    pub area: f64,
    /// The period (the paper's gait runs at ω = 1).
    pub period: f64,
    /// Fourier order of the loop.
    pub order: usize,
    /// Joint bound `B`.
    pub bound: f64,
    /// Clearance from both singular sets.
    pub clearance: f64,
    /// The grid of the map.
    pub grid: ShapeGrid,
    /// Phases of the independent constraint check.
    pub check_samples: usize,
}

/// A loop of the figure and its platform motion.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopSummary {
    /// The curve in shape space.
    pub path: Vec<[f64; 2]>,
    /// The platform motion on the effort's phases.
    pub evaluation: Evaluation,
    /// The acceleration effort `∫|ẍ_p|² dt`.
    pub effort: f64,
    /// The signed area.
    pub area: f64,
    /// The smallest `|σ|` of `A_int` along the loop (dense sampling).
    pub min_internal: f64,
    /// The smallest `|det_n A_ext|` along the loop.
    pub min_external: f64,
    /// Whether each measure keeps one sign along the loop.
    pub one_side: bool,
    /// The largest `|α_i|`.
    pub extent: f64,
}

/// Fig. platformDesign.
#[derive(Debug, Clone)]
pub struct PlatformDesign {
    /// The parameters.
    pub params: PlatformDesignParams,
    /// `det A_ext / (‖row u‖ ‖row v‖)` on the grid (masked at singular shapes of `A_int`).
    pub field: GridField<1>,
    /// The design.
    pub design: LoopDesign,
    /// The designed loop.
    pub designed: LoopSummary,
    /// The naive circle of the same area.
    pub naive: LoopSummary,
    /// The paper's gait (shape space only: it cannot be evaluated on the singular sets).
    pub paper_path: Vec<[f64; 2]>,
    /// The smallest `|σ|` of `A_int` along the paper's gait.
    pub paper_min_internal: f64,
    /// The smallest `|det_n A_ext|` along the paper's gait.
    pub paper_min_external: f64,
    /// The passive robot driven by the designed input: `(t, shape)`.
    pub driven: Vec<(f64, [f64; 2])>,
    /// The largest joint deviation of the drive from the loop (`None`: the drive stopped).
    pub drive_error: Option<f64>,
    /// The largest deviation of the driven pose after one period from the loop's `g(T)`.
    pub drive_pose_error: Option<f64>,
    /// The effort of the design on four times the optimiser's phases.
    pub effort_fine: f64,
}

impl From<DesignError> for FigureError {
    fn from(e: DesignError) -> Self {
        FigureError::Design(Box::new(e))
    }
}

fn summarise(
    sys: &crate::system::platform::OnPlatform<crate::system::wheeled_chain::WheeledChain, 3>,
    gait: &FourierGait<2>,
    evaluation: Evaluation,
    samples: usize,
) -> LoopSummary {
    let n = samples.max(16);
    let (mut min_internal, mut min_external, mut extent) = (f64::INFINITY, f64::INFINITY, 0.0f64);
    let (mut signs_int, mut signs_ext) = ([false; 2], [false; 2]);
    for k in 0..n {
        let b = gait.shape_at_phase(TAU * k as f64 / n as f64);
        let s = sys.robot().singularity_measure(&b);
        let e = sys.invertibility([b[0], b[1]]).unwrap_or(0.0);
        min_internal = min_internal.min(s.abs());
        min_external = min_external.min(e.abs());
        signs_int[usize::from(s > 0.0)] = true;
        signs_ext[usize::from(e > 0.0)] = true;
        extent = extent.max(b.amax());
    }
    LoopSummary {
        path: gait_path(gait, 400),
        effort: evaluation.acceleration_effort,
        evaluation,
        area: signed_area(gait).0,
        min_internal,
        min_external,
        one_side: !(signs_int[0] && signs_int[1] || signs_ext[0] && signs_ext[1]),
        extent,
    }
}

/// Computes Fig. platformDesign.
///
/// # Errors
/// [`FigureError`] when the problem cannot be posed or solved, or the drive cannot start.
pub fn platform_design(p: &PlatformDesignParams) -> Result<PlatformDesign, FigureError> {
    let sys = p.system.system()?;
    let problem = LoopProblem::new(
        Effort::Acceleration,
        Target::Area(p.area),
        p.period,
        p.order,
        p.bound,
        p.clearance,
    )?;
    let d = design(&sys, &problem, None)?;
    let fine = 2 * problem.samples();
    let designed = summarise(&sys, &d.gait, d.evaluation.clone(), p.check_samples);
    let naive_eval = evaluate(&sys, &d.naive, Effort::Acceleration, fine)?;
    let naive = summarise(&sys, &d.naive, naive_eval, p.check_samples);
    let effort_fine = evaluate(&sys, &d.gait, Effort::Acceleration, 4 * fine)?.acceleration_effort;
    // the paper's gait, in shape space
    let paper = forward_gait();
    let (mut paper_min_internal, mut paper_min_external) = (f64::INFINITY, f64::INFINITY);
    for k in 0..p.check_samples.max(16) {
        let b = paper.shape_at_phase(TAU * k as f64 / p.check_samples.max(16) as f64);
        paper_min_internal = paper_min_internal.min(sys.robot().singularity_measure(&b).abs());
        paper_min_external = paper_min_external.min(sys.invertibility([b[0], b[1]]).map_or(0.0, f64::abs));
    }
    // the designed input, driven forward from the loop's first shape
    let b0 = d.gait.shape(0.0);
    let opts = DriveOptions {
        sample_dt: p.period / 200.0,
        ..DriveOptions::default()
    };
    let mut driven = Vec::new();
    let mut worst = 0.0f64;
    let end = drive_input_each(&sys, &d.input, [b0[0], b0[1]], p.period, &opts, &mut |s| {
        let want = d.gait.shape(s.t);
        worst = worst
            .max((s.shape[0] - want[0]).abs())
            .max((s.shape[1] - want[1]).abs());
        driven.push((s.t, s.shape));
    })?;
    let reached = end.stopped.is_none();
    let pose_error = end
        .last
        .pose
        .iter()
        .zip(d.displacement)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    let field = grid_evaluate(&p.grid, |b| {
        sys.robot().connection_at(b)?;
        Ok([sys.invertibility(b)?])
    });
    Ok(PlatformDesign {
        params: p.clone(),
        field,
        designed,
        naive,
        paper_path: gait_path(&paper, 400),
        paper_min_internal,
        paper_min_external,
        driven,
        drive_error: reached.then_some(worst),
        drive_pose_error: reached.then_some(pose_error),
        effort_fine,
        design: d,
    })
}

impl Figure for PlatformDesign {
    type Params = PlatformDesignParams;
    const LABEL: &'static str = "platformDesign";

    /// The paper's robot and platform, a clockwise loop of area −0.5 rad² over the paper's
    /// period 2π, `|α_i| ≤ 2`, clearance 0.1; order 3 on a 161² map (order 2 on 41² reduced).
    fn params(detail: Detail) -> Result<PlatformDesignParams, FigureError> {
        let (order, n) = match detail {
            Detail::Full => (3, 161),
            Detail::Reduced => (2, 41),
        };
        Ok(PlatformDesignParams {
            system: PlatformParams::default(),
            area: -0.5,
            period: TAU,
            order,
            bound: 2.0,
            clearance: 0.1,
            grid: ShapeGrid::new(-2.4, 2.4, n)?,
            check_samples: 4096,
        })
    }

    fn compute(p: &PlatformDesignParams) -> Result<Self, FigureError> {
        platform_design(p)
    }

    fn parameters(&self) -> &PlatformDesignParams {
        &self.params
    }

    fn title(&self) -> String {
        "Beyond the paper: the least-acceleration platform input for a clockwise loop like the paper's gait, kept clear of the singular sets of A_int and A_ext, against the naive circle of the same area, on the map of A_ext's normalised determinant; and the platform velocities over one period".into()
    }

    fn claim(&self) -> String {
        "Not in the paper. The paper's gait crosses both singular sets, so no platform input drives a passive robot around it. A clockwise loop of the same period kept clear of both sets has an input of least acceleration effort ∫|ẍ_p|² dt at most half that of the naive circle of the same area; it meets its area exactly, and driven forward through the passive robot it reproduces the loop and its net displacement.".into()
    }

    fn notes(&self) -> String {
        let (d, p) = (&self.design, &self.params);
        format!(
            "R = {}, M^l = {}, J = {}, M^p = {}; area {} rad², period {} s, order {}, |α_i| ≤ {}, clearance ε = {}. Design ({} L-BFGS iterations): effort {} against the naive circle's {} (ratio {}), velocity effort {}, net displacement per cycle g(T) = ({}, {}, {}); it runs along the clearance of det A_ext (slack {}), where the open-loop drive amplifies shape errors at most {}-fold within a cycle.",
            p.system.r,
            p.system.ml,
            p.system.j,
            p.system.mp,
            number(p.area),
            number(p.period),
            p.order,
            number(p.bound),
            number(p.clearance),
            d.iterations,
            number(d.effort),
            number(d.naive_effort),
            number(d.effort / d.naive_effort),
            number(d.evaluation.velocity_effort),
            number(d.displacement[0]),
            number(d.displacement[1]),
            number(d.displacement[2]),
            number(
                d.slacks
                    .iter()
                    .find(|s| s.constraint.contains("A_ext"))
                    .map_or(f64::NAN, |s| s.slack)
            ),
            number(d.drive_gain),
        )
    }

    fn checks(&self) -> Vec<Check> {
        let (d, o, c, p) = (&self.design, &self.designed, &self.naive, &self.params);
        let ratio = d.effort / d.naive_effort;
        let drive = self.drive_error.unwrap_or(f64::INFINITY);
        let pose = self.drive_pose_error.unwrap_or(f64::INFINITY);
        vec![
            Check::finding(
                "paper-gait-crosses-both-singular-sets",
                "the paper's gait meets the singular sets of A_int and of A_ext (smallest |σ| and |det_n A_ext| along it below 1e-6)",
                self.paper_min_internal < 1e-6 && self.paper_min_external < 1e-6,
                &[
                    ("smallest |σ| of A_int", self.paper_min_internal),
                    ("smallest |det_n A_ext|", self.paper_min_external),
                ],
            ),
            Check::finding(
                "optimiser-converged",
                "every barrier stage of the optimiser converged",
                d.converged,
                &[("iterations", d.iterations as f64)],
            ),
            Check::claim(
                "target-area-met",
                "the designed loop's signed area equals the target (within 1e-12)",
                (o.area - p.area).abs() <= 1e-12 * p.area.abs() && (c.area - p.area).abs() <= 1e-12 * p.area.abs(),
                &[("area", o.area), ("target", p.area), ("naive circle area", c.area)],
            ),
            Check::claim(
                "clear-of-both-singular-sets",
                format!(
                    "on {} phases the designed loop keeps |σ| of A_int and |det_n A_ext| above ε, each on one side, and |α_i| ≤ B",
                    p.check_samples
                ),
                o.min_internal > p.clearance && o.min_external > p.clearance && o.one_side && o.extent <= p.bound,
                &[
                    ("smallest |σ|", o.min_internal),
                    ("smallest |det_n A_ext|", o.min_external),
                    ("ε", p.clearance),
                    ("largest |α_i|", o.extent),
                ],
            ),
            Check::claim(
                "effort-at-most-half-of-naive",
                "the design's acceleration effort is at most half that of the naive circle of the same area",
                ratio <= 0.5,
                &[("effort", d.effort), ("naive effort", d.naive_effort), ("ratio", ratio)],
            ),
            Check::finding(
                "effort-resolved",
                "the design's effort on four times the phases agrees within 1e-9",
                (self.effort_fine - d.effort).abs() <= 1e-9 * d.effort,
                &[("effort", d.effort), ("effort, 4× phases", self.effort_fine)],
            ),
            Check::claim(
                "forward-drive-reproduces-the-loop",
                "the designed input, driven forward through the passive robot for one period, keeps the joints on the loop and ends at its g(T) (within 1e-6)",
                drive < 1e-6 && pose < 1e-6,
                &[("largest joint deviation", drive), ("largest g(T) deviation", pose)],
            ),
            Check::finding(
                "open-loop-gain-moderate",
                "the open-loop drive amplifies shape errors less than 1e6-fold within a cycle",
                d.drive_gain < 1e6,
                &[("drive gain", d.drive_gain)],
            ),
        ]
    }

    fn tables(&self) -> Vec<Table> {
        let n = self.field.grid.n();
        let mut rows = Vec::with_capacity(n * n);
        for i2 in 0..n {
            for i1 in 0..n {
                let b = self.field.grid.shape(i1, i2);
                rows.push(vec![Some(b[0]), Some(b[1]), self.field.get(i1, i2).map(|v| v[0])]);
            }
        }
        let map = Table {
            name: "platformDesign".into(),
            columns: vec!["alpha1".into(), "alpha2".into(), "det_n_A_ext".into()],
            rows,
        };
        let path = |name: &str, g: &[[f64; 2]]| {
            columns_table(
                name,
                &[
                    ("alpha1", g.iter().map(|b| b[0]).collect()),
                    ("alpha2", g.iter().map(|b| b[1]).collect()),
                ],
            )
        };
        let input = |name: &str, e: &Evaluation| {
            columns_table(
                name,
                &[
                    ("t", e.nodes.iter().map(|n| n.t).collect()),
                    ("alpha1", e.nodes.iter().map(|n| n.shape[0]).collect()),
                    ("alpha2", e.nodes.iter().map(|n| n.shape[1]).collect()),
                    ("u_p_dot", e.nodes.iter().map(|n| n.body_velocity[0]).collect()),
                    ("v_p_dot", e.nodes.iter().map(|n| n.body_velocity[1]).collect()),
                    ("x_p_ddot", e.nodes.iter().map(|n| n.acceleration[0]).collect()),
                    ("y_p_ddot", e.nodes.iter().map(|n| n.acceleration[1]).collect()),
                ],
            )
        };
        vec![
            map,
            path("platformDesign-design", &self.designed.path),
            path("platformDesign-naive", &self.naive.path),
            path("platformDesign-paper", &self.paper_path),
            input("platformDesign-design-input", &self.designed.evaluation),
            input("platformDesign-naive-input", &self.naive.evaluation),
            columns_table(
                "platformDesign-drive",
                &[
                    ("t", self.driven.iter().map(|s| s.0).collect()),
                    ("alpha1", self.driven.iter().map(|s| s.1[0]).collect()),
                    ("alpha2", self.driven.iter().map(|s| s.1[1]).collect()),
                ],
            ),
        ]
    }
}
