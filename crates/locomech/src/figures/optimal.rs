//! A figure beyond the paper: the optimal order-1 gait of the paper's snake (largest `x` per
//! cycle with `|α_i| ≤ B` and a clearance from the singular line) on the `d(−A)_x` map,
//! against the centred circle through the same bounds.

use super::{Check, Detail, Figure, FigureError, Table, columns_table, curvature_field, curvature_table, number};
use crate::connection::LocalConnection;
use crate::connection::grid::{GridField, ShapeGrid};
use crate::gait::optimize::{GaitProblem, Objective, Optimum, optimize, path_length};
use crate::gait::{FourierGait, Gait, reconstruct, trajectory};
use crate::system::wheeled_chain::{BodyFrame, WheeledChain};
use nalgebra::SMatrix;
use std::f64::consts::{FRAC_PI_2, TAU};

/// The parameters of Fig. optimalGait.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimalGaitParams {
    /// Link length `R`.
    pub r: f64,
    /// The joint bound `B`: the optimum keeps `|α_i| ≤ B`, the circle has radius `B`.
    pub bound: f64,
    /// The clearance `ε` from the singular set (normalised singularity measure).
    pub clearance: f64,
    /// The grid of the `d(−A)` map.
    pub grid: ShapeGrid,
    /// Phases at which the constraints are checked independently of the optimiser.
    pub check_samples: usize,
}

/// One gait of the figure with its motion.
#[derive(Debug, Clone, PartialEq)]
pub struct GaitSummary {
    /// Its curve in shape space over one cycle.
    pub path: Vec<[f64; 2]>,
    /// The body's position `(x, y)` over one cycle, from the origin.
    pub motion: Vec<[f64; 2]>,
    /// `g(T) = (x, y, θ)`.
    pub displacement: [f64; 3],
    /// Path length in shape space (identity metric).
    pub cost: f64,
    /// `x(T)` per unit path length.
    pub efficiency: f64,
    /// The smallest `|σ|` (normalised singularity measure) along the gait.
    pub min_sigma: f64,
    /// The largest `|α_i|` along the gait.
    pub extent: f64,
}

/// Fig. optimalGait.
#[derive(Debug, Clone)]
pub struct OptimalGait {
    /// The parameters.
    pub params: OptimalGaitParams,
    /// `d(−A)` on the grid.
    pub field: GridField<3>,
    /// The optimiser's result.
    pub optimum: Optimum<2>,
    /// The optimum, drawn and checked.
    pub optimal: GaitSummary,
    /// The centred clockwise circle of radius `B`.
    pub circle: GaitSummary,
}

/// The curve, motion, cost and constraint margins of a gait.
fn summarise(
    snake: &WheeledChain,
    gait: &FourierGait<2>,
    displacement: [f64; 3],
    p: &OptimalGaitParams,
    problem: &GaitProblem<2>,
) -> Result<GaitSummary, FigureError> {
    let motion = trajectory(snake, gait, 1, 200, &problem.ode_options())?
        .iter()
        .map(|(_, _, g)| [g.x, g.y])
        .collect();
    let (cost, _) = path_length(gait, &SMatrix::identity(), 1024);
    let n = p.check_samples.max(16);
    let (mut min_sigma, mut extent) = (f64::INFINITY, 0.0f64);
    for k in 0..n {
        let b = gait.shape_at_phase(TAU * k as f64 / n as f64);
        min_sigma = min_sigma.min(snake.singularity_measure(&b).abs());
        extent = extent.max(b.amax());
    }
    Ok(GaitSummary {
        path: super::gait_path(gait, 400),
        motion,
        displacement,
        cost,
        efficiency: displacement[0] / cost,
        min_sigma,
        extent,
    })
}

/// Computes Fig. optimalGait.
///
/// # Errors
/// [`FigureError`] when the problem cannot be posed or solved, or a gait cannot be executed.
pub fn optimal_gait(p: &OptimalGaitParams) -> Result<OptimalGait, FigureError> {
    let snake = WheeledChain::three_link(p.r, BodyFrame::Link1)?;
    let problem = GaitProblem::<2>::new(Objective::X, 1, p.bound, p.clearance)?;
    let optimum = optimize(&snake, &problem, None)?;
    let optimal = summarise(&snake, &optimum.gait, optimum.displacement, p, &problem)?;
    // b = (B cos s, B cos(s + π/2)): clockwise, as the gait of Fig. TL-ED
    let circle = FourierGait::harmonic([0.0, 0.0], [p.bound; 2], [0.0, -FRAC_PI_2], 1.0)?;
    let d = reconstruct(&snake, &circle, &problem.ode_options())?.displacement;
    let circle = summarise(&snake, &circle, [d.x, d.y, d.theta], p, &problem)?;
    Ok(OptimalGait {
        params: p.clone(),
        field: curvature_field(&snake, &p.grid),
        optimum,
        optimal,
        circle,
    })
}

impl Figure for OptimalGait {
    type Params = OptimalGaitParams;
    const LABEL: &'static str = "optimalGait";

    /// `R = 1`, `B = 1`, the default clearance `ε = 0.1`; the map over `[−1.2, 1.2]²` (161²
    /// points, 41² reduced); constraints checked on 4096 phases.
    fn params(detail: Detail) -> Result<OptimalGaitParams, FigureError> {
        let n = match detail {
            Detail::Full => 161,
            Detail::Reduced => 41,
        };
        Ok(OptimalGaitParams {
            r: 1.0,
            bound: 1.0,
            clearance: 0.1,
            grid: ShapeGrid::new(-1.2, 1.2, n)?,
            check_samples: 4096,
        })
    }

    fn compute(p: &OptimalGaitParams) -> Result<Self, FigureError> {
        optimal_gait(p)
    }

    fn parameters(&self) -> &OptimalGaitParams {
        &self.params
    }

    fn title(&self) -> String {
        "Beyond the paper: the optimal order-1 gait of the three-link snake (largest x per cycle with |α_i| ≤ B, kept clear of the singular line) on d(−A)_x, against the circle through the same bounds, and the body's motion over one cycle".into()
    }

    fn claim(&self) -> String {
        "Not in the paper. Kept clear of the singular line, the best ellipse within |α_i| ≤ B is not the circle through the bounds: it sits on one side of the line, touching both bounds and the clearance, covers at least 90 % of the circle's x per cycle and is more efficient (x per path length).".into()
    }

    fn notes(&self) -> String {
        let (o, c) = (&self.optimal, &self.circle);
        let g = &self.optimum.gait;
        let f = |v: [f64; 3]| format!("({}, {}, {})", number(v[0]), number(v[1]), number(v[2]));
        format!(
            "R = {}, B = {}, ε = {}. Optimum (L-BFGS with log barriers, {} iterations): mean ({}, {}), cos ({}, {}), sin ({}, {}); g(T) = {}, path length {}, efficiency {}. Circle of radius B about the straight shape (clockwise): g(T) = {}, path length {}, efficiency {}, crossing the singular line (smallest |σ| {}).",
            self.params.r,
            self.params.bound,
            self.params.clearance,
            self.optimum.iterations,
            number(g.mean()[0]),
            number(g.mean()[1]),
            number(g.cos()[0][0]),
            number(g.cos()[0][1]),
            number(g.sin()[0][0]),
            number(g.sin()[0][1]),
            f(o.displacement),
            number(o.cost),
            number(o.efficiency),
            f(c.displacement),
            number(c.cost),
            number(c.efficiency),
            number(c.min_sigma),
        )
    }

    fn checks(&self) -> Vec<Check> {
        let (o, c, p) = (&self.optimal, &self.circle, &self.params);
        let slack = |name: &str| {
            self.optimum
                .slacks
                .iter()
                .find(|s| s.constraint == name)
                .map_or(f64::INFINITY, |s| s.slack)
        };
        let active = [
            slack("upper bound on joint 1"),
            slack("lower bound on joint 2"),
            slack("clearance from the singular set"),
        ];
        let ratio = o.displacement[0] / c.displacement[0];
        vec![
            Check::finding(
                "optimiser-converged",
                "every barrier stage of the optimiser converged",
                self.optimum.converged,
                &[("iterations", self.optimum.iterations as f64)],
            ),
            Check::finding(
                "optimum-keeps-bounds-and-clearance",
                format!("on {} phases the optimum keeps |α_i| ≤ B and |σ| > ε", p.check_samples),
                o.extent <= p.bound && o.min_sigma > p.clearance,
                &[
                    ("largest |α_i|", o.extent),
                    ("B", p.bound),
                    ("smallest |σ|", o.min_sigma),
                    ("ε", p.clearance),
                ],
            ),
            Check::claim(
                "optimum-touches-bounds-and-clearance",
                "the optimum touches the upper bound of α_1, the lower bound of α_2 and the clearance (slacks below 1e-5)",
                active.iter().all(|s| *s < 1e-5),
                &[
                    ("slack α_1 ≤ B", active[0]),
                    ("slack α_2 ≥ −B", active[1]),
                    ("slack clearance", active[2]),
                ],
            ),
            Check::finding(
                "circle-crosses-the-singular-line",
                "the circle through the bounds meets the singular line (smallest |σ| below ε), which the optimum may not",
                c.min_sigma < p.clearance,
                &[("smallest |σ| of the circle", c.min_sigma), ("ε", p.clearance)],
            ),
            Check::claim(
                "optimum-covers-most-of-the-circle-x",
                "the optimum's x per cycle is at least 90 % of the circle's",
                ratio >= 0.9,
                &[
                    ("x optimum", o.displacement[0]),
                    ("x circle", c.displacement[0]),
                    ("ratio", ratio),
                ],
            ),
            Check::claim(
                "optimum-more-efficient-than-circle",
                "the optimum's efficiency x / path length exceeds the circle's",
                o.efficiency > c.efficiency,
                &[
                    ("efficiency optimum", o.efficiency),
                    ("efficiency circle", c.efficiency),
                ],
            ),
            Check::finding(
                "optimum-reconstructs-to-its-displacement",
                "the drawn motion of the optimum ends at its reported g(T) (within 1e-9)",
                o.motion.last().is_some_and(|e| {
                    (e[0] - o.displacement[0]).abs() < 1e-9 && (e[1] - o.displacement[1]).abs() < 1e-9
                }),
                &[
                    ("x end of motion", o.motion.last().map_or(f64::NAN, |e| e[0])),
                    ("x", o.displacement[0]),
                ],
            ),
        ]
    }

    fn tables(&self) -> Vec<Table> {
        let path = |name: &str, g: &GaitSummary| {
            columns_table(
                name,
                &[
                    ("alpha1", g.path.iter().map(|b| b[0]).collect()),
                    ("alpha2", g.path.iter().map(|b| b[1]).collect()),
                ],
            )
        };
        let motion = |name: &str, g: &GaitSummary| {
            columns_table(
                name,
                &[
                    ("x", g.motion.iter().map(|b| b[0]).collect()),
                    ("y", g.motion.iter().map(|b| b[1]).collect()),
                ],
            )
        };
        let both = [&self.optimal, &self.circle];
        vec![
            curvature_table("optimalGait", &self.field, &["x", "y", "theta"]),
            path("optimalGait-optimum", &self.optimal),
            path("optimalGait-circle", &self.circle),
            motion("optimalGait-optimum-motion", &self.optimal),
            motion("optimalGait-circle-motion", &self.circle),
            columns_table(
                "optimalGait-summary",
                &[
                    ("is_circle", vec![0.0, 1.0]),
                    ("x", both.iter().map(|g| g.displacement[0]).collect()),
                    ("y", both.iter().map(|g| g.displacement[1]).collect()),
                    ("theta", both.iter().map(|g| g.displacement[2]).collect()),
                    ("path_length", both.iter().map(|g| g.cost).collect()),
                    ("efficiency", both.iter().map(|g| g.efficiency).collect()),
                    ("min_abs_sigma", both.iter().map(|g| g.min_sigma).collect()),
                ],
            ),
        ]
    }
}
