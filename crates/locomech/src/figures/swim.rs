//! Figures beyond the paper: Purcell's three-link swimmer (resistive force theory, drag ratio 2,
//! the middle link's frame).
//!
//! * [`PurcellOptimal`] — `d(−A)` of the swimmer with its most efficient order-1 gaits in the
//!   identity and in the dissipated power's metric.
//! * [`PurcellStokes`] — displacement per cycle against the amplitude of a centred circle,
//!   exact against the Stokes estimates and the small-amplitude law.
//! * [`ShearSwimmer`] — the swimmer in a shear flow `u = (γ y, 0)`: trajectories and headings
//!   from several starting headings, and the start dependence of a cycle's displacement.

use super::{Check, Detail, Figure, FigureError, Table, columns_table, curvature_field, curvature_table, number};
use crate::analysis::swim::{LinearFlow, SwimError, swim};
use crate::connection::LocalConnection;
use crate::connection::grid::{GridField, ShapeGrid};
use crate::connection::metric::ShapeMetric;
use crate::gait::optimize::{GaitProblem, Objective, Optimum, optimize, path_length_in};
use crate::gait::{FourierGait, Gait, reconstruct, stokes, trajectory};
use crate::lie::Pose;
use crate::ode::OdeOptions;
use crate::system::kinematic::KinematicChain;
use crate::system::viscous_chain::{ViscousChain, ViscousChainError};
use crate::system::wheeled_chain::BodyFrame;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Why a swimmer figure could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SwimFigureError {
    /// The swimmer cannot be built.
    #[error(transparent)]
    Swimmer(#[from] ViscousChainError),
    /// A swim failed.
    #[error(transparent)]
    Swim(#[from] SwimError),
}

/// Purcell's swimmer in the middle link's frame.
fn purcell(ratio: f64) -> Result<ViscousChain<2>, FigureError> {
    ViscousChain::purcell(ratio, BodyFrame::Middle).map_err(|e| FigureError::Swimmer(e.into()))
}

/// The winding number of a closed curve about a point (counter-clockwise positive).
fn winding(path: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let mut total = 0.0;
    for w in path.windows(2) {
        if let [a, b] = w {
            let a0 = (a[1] - p[1]).atan2(a[0] - p[0]);
            let b0 = (b[1] - p[1]).atan2(b[0] - p[0]);
            let mut d = b0 - a0;
            while d > PI {
                d -= TAU;
            }
            while d < -PI {
                d += TAU;
            }
            total += d;
        }
    }
    total / TAU
}

// --- Fig. purcellOptimal -------------------------------------------------------------------

/// The parameters of Fig. purcellOptimal.
#[derive(Debug, Clone, PartialEq)]
pub struct PurcellOptimalParams {
    /// The drag ratio `c_n / c_t`.
    pub ratio: f64,
    /// The joint bound `B`.
    pub bound: f64,
    /// The clearance of the optimiser (the swimmer has no singular set; its measure stays far
    /// above it).
    pub clearance: f64,
    /// The grid of the `d(−A)` map.
    pub grid: ShapeGrid,
    /// Relative tolerance of the optimiser's reconstructions.
    pub rtol: f64,
}

/// One optimum, drawn and measured in both metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct SwimmerOptimum {
    /// Which metric it is optimal in.
    pub metric: &'static str,
    /// The optimiser's result.
    pub optimum: Optimum<2>,
    /// Its curve in shape space.
    pub path: Vec<[f64; 2]>,
    /// The middle link's centre over one cycle.
    pub motion: Vec<[f64; 2]>,
    /// `x(T)` per path length in the identity metric.
    pub efficiency_identity: f64,
    /// `x(T)` per path length in the power metric.
    pub efficiency_power: f64,
    /// The bracket-corrected Stokes estimate `∬(−dA + [A1, A2])_x` (over the region with the
    /// gait's orientation).
    pub stokes_x: f64,
    /// The largest `|α_i|` along the gait.
    pub extent: f64,
    /// The winding number of the gait about the straight shape.
    pub winding: f64,
}

/// Fig. purcellOptimal.
#[derive(Debug, Clone)]
pub struct PurcellOptimal {
    /// The parameters.
    pub params: PurcellOptimalParams,
    /// `d(−A)` on the grid.
    pub field: GridField<3>,
    /// The most efficient gait in the identity metric.
    pub identity: SwimmerOptimum,
    /// The most efficient gait in the power metric.
    pub power: SwimmerOptimum,
    /// The smallest singularity measure on the grid.
    pub min_measure: f64,
}

fn summarise_optimum(
    chain: &KinematicChain<2>,
    metric: &'static str,
    optimum: Optimum<2>,
    power: &ShapeMetric<2>,
    opts: &OdeOptions,
) -> Result<SwimmerOptimum, FigureError> {
    let gait = &optimum.gait;
    let motion = trajectory(chain, gait, 1, 200, opts)?
        .iter()
        .map(|(_, _, g)| [g.x, g.y])
        .collect();
    let (li, _) = path_length_in(gait, &ShapeMetric::identity(), 1024)?;
    let (lp, _) = path_length_in(gait, power, 1024)?;
    let x = optimum.displacement[0];
    let st = stokes(chain, gait, &[], 1e-10);
    let path = super::gait_path(gait, 400);
    let extent = (0..2048)
        .map(|k| gait.shape_at_phase(TAU * k as f64 / 2048.0).amax())
        .fold(0.0, f64::max);
    Ok(SwimmerOptimum {
        metric,
        winding: winding(&path, [0.0, 0.0]),
        path,
        motion,
        efficiency_identity: x / li,
        efficiency_power: x / lp,
        stokes_x: st.bracket_corrected.map_or(f64::NAN, |s| s[0]),
        extent,
        optimum,
    })
}

/// Computes Fig. purcellOptimal.
///
/// # Errors
/// [`FigureError`] when the swimmer, the problem or an optimisation fails.
pub fn purcell_optimal(p: &PurcellOptimalParams) -> Result<PurcellOptimal, FigureError> {
    let chain = KinematicChain::from(purcell(p.ratio)?);
    let power = chain
        .power_metric()
        .ok_or(FigureError::NoData { what: "power metric" })?;
    let base = GaitProblem::<2>::new(Objective::Efficiency, 1, p.bound, p.clearance)?.with_rtol(p.rtol)?;
    let opts = base.ode_options();
    let identity = optimize(&chain, &base, None)?;
    let in_power = optimize(&chain, &base.clone().with_shape_metric(power.clone())?, None)?;
    let min_measure = p
        .grid
        .axis()
        .iter()
        .flat_map(|a| p.grid.axis().into_iter().map(move |b| [*a, b]))
        .map(|b| chain.singularity_measure(&nalgebra::SVector::<f64, 2>::from(b)))
        .fold(f64::INFINITY, f64::min);
    Ok(PurcellOptimal {
        params: p.clone(),
        field: curvature_field(&chain, &p.grid),
        identity: summarise_optimum(&chain, "identity", identity, &power, &opts)?,
        power: summarise_optimum(&chain, "power", in_power, &power, &opts)?,
        min_measure,
    })
}

impl Figure for PurcellOptimal {
    type Params = PurcellOptimalParams;
    const LABEL: &'static str = "purcellOptimal";

    /// Drag ratio 2, `B = 1`, `ε = 0.1`; the map over `[−1.2, 1.2]²` (161² points, 41² reduced);
    /// the optimiser at `rtol = 1e-10` (`1e-8` reduced).
    fn params(detail: Detail) -> Result<PurcellOptimalParams, FigureError> {
        let (n, rtol) = match detail {
            Detail::Full => (161, 1e-10),
            Detail::Reduced => (41, 1e-8),
        };
        Ok(PurcellOptimalParams {
            ratio: 2.0,
            bound: 1.0,
            clearance: 0.1,
            grid: ShapeGrid::new(-1.2, 1.2, n)?,
            rtol,
        })
    }

    fn compute(p: &PurcellOptimalParams) -> Result<Self, FigureError> {
        purcell_optimal(p)
    }

    fn parameters(&self) -> &PurcellOptimalParams {
        &self.params
    }

    fn title(&self) -> String {
        "Beyond the paper: Purcell's three-link swimmer (resistive force theory, c_n = 2 c_t, middle-link frame): d(−A)_x with its most efficient order-1 gaits within |α_i| ≤ B, in the identity metric and in the metric of the power dissipated in the fluid, and the middle link's motion over one cycle".into()
    }

    fn claim(&self) -> String {
        "Not in the paper. A swimmer's connection comes from its drag balance, without singular set; the most efficient gait depends on how the cost is measured: each optimum beats the other in its own metric, both circle the straight shape clockwise (the negative lobe of d(−A)_x), and the bracket-corrected Stokes integral estimates their displacement to within 10 %.".into()
    }

    fn notes(&self) -> String {
        let f = |o: &SwimmerOptimum| {
            let g = &o.optimum.gait;
            format!(
                "{} metric: mean ({}, {}), cos ({}, {}), sin ({}, {}); g(T) = ({}, {}, {}), efficiency {} (identity) and {} (power), {} iterations",
                o.metric,
                number(g.mean()[0]),
                number(g.mean()[1]),
                number(g.cos()[0][0]),
                number(g.cos()[0][1]),
                number(g.sin()[0][0]),
                number(g.sin()[0][1]),
                number(o.optimum.displacement[0]),
                number(o.optimum.displacement[1]),
                number(o.optimum.displacement[2]),
                number(o.efficiency_identity),
                number(o.efficiency_power),
                o.optimum.iterations
            )
        };
        format!(
            "Drag ratio {}, B = {}, ε = {} (the smallest singularity measure on the map is {}). Most efficient ellipses — {}; {}. Lengths in link lengths; the power metric in units of c_t × length³.",
            self.params.ratio,
            self.params.bound,
            self.params.clearance,
            number(self.min_measure),
            f(&self.identity),
            f(&self.power)
        )
    }

    fn checks(&self) -> Vec<Check> {
        let (i, p) = (&self.identity, &self.power);
        let stokes_err =
            |o: &SwimmerOptimum| (o.stokes_x - o.optimum.displacement[0]).abs() / o.optimum.displacement[0].abs();
        vec![
            Check::finding(
                "optimisers-converged",
                "both optimisations converged",
                i.optimum.converged && p.optimum.converged,
                &[
                    ("iterations identity", i.optimum.iterations as f64),
                    ("iterations power", p.optimum.iterations as f64),
                ],
            ),
            Check::finding(
                "no-singular-set",
                "the swimmer's singularity measure stays above the clearance on the whole map",
                self.min_measure > self.params.clearance,
                &[("smallest measure", self.min_measure), ("ε", self.params.clearance)],
            ),
            Check::finding(
                "optima-keep-the-bounds",
                "both optima keep |α_i| ≤ B (2048 phases)",
                i.extent <= self.params.bound + 1e-9 && p.extent <= self.params.bound + 1e-9,
                &[("extent identity", i.extent), ("extent power", p.extent)],
            ),
            Check::claim(
                "each-optimum-wins-in-its-metric",
                "the identity optimum is the more efficient in the identity metric, the power optimum in the power metric",
                i.efficiency_identity > p.efficiency_identity && p.efficiency_power > i.efficiency_power,
                &[
                    ("identity optimum, identity efficiency", i.efficiency_identity),
                    ("power optimum, identity efficiency", p.efficiency_identity),
                    ("identity optimum, power efficiency", i.efficiency_power),
                    ("power optimum, power efficiency", p.efficiency_power),
                ],
            ),
            Check::claim(
                "optima-circle-the-straight-shape-clockwise",
                "both optima wind once clockwise around the straight shape (winding number −1) and move forward (x > 0)",
                (i.winding + 1.0).abs() < 1e-6
                    && (p.winding + 1.0).abs() < 1e-6
                    && i.optimum.displacement[0] > 0.0
                    && p.optimum.displacement[0] > 0.0,
                &[("winding identity", i.winding), ("winding power", p.winding)],
            ),
            Check::claim(
                "stokes-estimates-the-optima",
                "the bracket-corrected Stokes integral ∬(−dA + [A1, A2])_x of each optimum is within 10 % of its exact x",
                stokes_err(i) < 0.1 && stokes_err(p) < 0.1,
                &[
                    ("relative error identity", stokes_err(i)),
                    ("relative error power", stokes_err(p)),
                ],
            ),
            Check::finding(
                "power-optimum-is-smaller",
                "the power optimum gives up displacement for efficiency: its x per cycle is smaller",
                p.optimum.displacement[0] < i.optimum.displacement[0],
                &[
                    ("x identity optimum", i.optimum.displacement[0]),
                    ("x power optimum", p.optimum.displacement[0]),
                ],
            ),
        ]
    }

    fn tables(&self) -> Vec<Table> {
        let path = |name: &str, o: &SwimmerOptimum| {
            columns_table(
                name,
                &[
                    ("alpha1", o.path.iter().map(|b| b[0]).collect()),
                    ("alpha2", o.path.iter().map(|b| b[1]).collect()),
                ],
            )
        };
        let both = [&self.identity, &self.power];
        vec![
            curvature_table("purcellOptimal", &self.field, &["x", "y", "theta"]),
            path("purcellOptimal-identity", &self.identity),
            path("purcellOptimal-power", &self.power),
            columns_table(
                "purcellOptimal-motion",
                &[
                    ("x_identity", self.identity.motion.iter().map(|m| m[0]).collect()),
                    ("y_identity", self.identity.motion.iter().map(|m| m[1]).collect()),
                    ("x_power", self.power.motion.iter().map(|m| m[0]).collect()),
                    ("y_power", self.power.motion.iter().map(|m| m[1]).collect()),
                ],
            ),
            columns_table(
                "purcellOptimal-summary",
                &[
                    ("is_power_optimum", vec![0.0, 1.0]),
                    ("x", both.iter().map(|o| o.optimum.displacement[0]).collect()),
                    ("y", both.iter().map(|o| o.optimum.displacement[1]).collect()),
                    ("theta", both.iter().map(|o| o.optimum.displacement[2]).collect()),
                    (
                        "efficiency_identity",
                        both.iter().map(|o| o.efficiency_identity).collect(),
                    ),
                    ("efficiency_power", both.iter().map(|o| o.efficiency_power).collect()),
                    ("stokes_bracket_x", both.iter().map(|o| o.stokes_x).collect()),
                ],
            ),
        ]
    }
}

// --- Fig. purcellStokes --------------------------------------------------------------------

/// The parameters of Fig. purcellStokes.
#[derive(Debug, Clone, PartialEq)]
pub struct PurcellStokesParams {
    /// The drag ratio.
    pub ratio: f64,
    /// The radii of the centred clockwise circles.
    pub amplitudes: Vec<f64>,
    /// Relative tolerance of the reconstructions.
    pub rtol: f64,
}

/// One circle of Fig. purcellStokes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AmplitudeRow {
    /// The radius `a`.
    pub amplitude: f64,
    /// `x(T)` exactly.
    pub exact: f64,
    /// `∬(−dA)_x` (over the region with the loop's orientation).
    pub plain: f64,
    /// `∬(−dA + [A1, A2])_x`.
    pub corrected: f64,
    /// The small-amplitude law `π a² c`.
    pub law: f64,
}

/// Fig. purcellStokes.
#[derive(Debug, Clone)]
pub struct PurcellStokes {
    /// The parameters.
    pub params: PurcellStokesParams,
    /// One row per amplitude.
    pub rows: Vec<AmplitudeRow>,
    /// The Stokes coefficient `c = −(−dA + [A1, A2])_x` at the straight shape (clockwise loops).
    pub coefficient: f64,
    /// `(−dA)_x` and `[A1, A2]_x` at the straight shape.
    pub parts: [f64; 2],
}

/// Computes Fig. purcellStokes.
///
/// # Errors
/// [`FigureError`] when a gait cannot be reconstructed.
pub fn purcell_stokes(p: &PurcellStokesParams) -> Result<PurcellStokes, FigureError> {
    let chain = purcell(p.ratio)?;
    let opts = OdeOptions::with_tolerances(p.rtol, p.rtol * 1e-3);
    let jac = chain.jacobian([0.0, 0.0])?;
    let d = -jac.pair(0, 1)[0];
    let br = jac.bracket(0, 1)[0];
    // a clockwise loop reverses the orientation of the area integrals
    let coefficient = -(d + br);
    let mut rows = Vec::with_capacity(p.amplitudes.len());
    for &a in &p.amplitudes {
        let gait = FourierGait::harmonic([0.0, 0.0], [a, a], [0.0, -FRAC_PI_2], 1.0)?;
        let exact = reconstruct(&chain, &gait, &opts)?.displacement.x;
        let st = stokes(&chain, &gait, &[], 1e-10);
        let (plain, corrected) = match (st.plain, st.bracket_corrected) {
            (Some(s), Some(b)) => (s[0], b[0]),
            _ => {
                return Err(FigureError::NoData {
                    what: "a Stokes estimate",
                });
            }
        };
        rows.push(AmplitudeRow {
            amplitude: a,
            exact,
            plain,
            corrected,
            law: PI * a * a * coefficient,
        });
    }
    Ok(PurcellStokes {
        params: p.clone(),
        rows,
        coefficient,
        parts: [d, br],
    })
}

impl PurcellStokes {
    /// The relative error of an estimate in a row.
    pub fn error(row: &AmplitudeRow, estimate: f64) -> f64 {
        (estimate - row.exact).abs() / row.exact.abs()
    }
}

impl Figure for PurcellStokes {
    type Params = PurcellStokesParams;
    const LABEL: &'static str = "purcellStokes";

    /// Drag ratio 2; clockwise centred circles of radius 0.02 to 1.2 (30 of them, 8 reduced).
    fn params(detail: Detail) -> Result<PurcellStokesParams, FigureError> {
        let n = match detail {
            Detail::Full => 30,
            Detail::Reduced => 8,
        };
        let amplitudes = (0..n)
            .map(|k| 0.02 + (1.2 - 0.02) * k as f64 / (n - 1) as f64)
            .collect();
        Ok(PurcellStokesParams {
            ratio: 2.0,
            amplitudes,
            rtol: 1e-11,
        })
    }

    fn compute(p: &PurcellStokesParams) -> Result<Self, FigureError> {
        purcell_stokes(p)
    }

    fn parameters(&self) -> &PurcellStokesParams {
        &self.params
    }

    fn title(&self) -> String {
        "Beyond the paper: displacement per cycle of Purcell's swimmer on clockwise circles about the straight shape, against their radius: exact, the Stokes integral ∬(−dA), the bracket-corrected ∬(−dA + [A1, A2]) and the small-amplitude law π a² c".into()
    }

    fn claim(&self) -> String {
        "Not in the paper. Small gaits move by their area times the Stokes coefficient at their centre (x ∝ a²); only the bracket-corrected integral has this limit, the plain one stays off by a fixed factor in the middle-link frame; at larger amplitudes the bracket-corrected estimate departs from the exact displacement gradually.".into()
    }

    fn notes(&self) -> String {
        let last = self.rows.last();
        format!(
            "Drag ratio {}. At the straight shape (−dA)_x = {} and [A1, A2]_x = {}: the coefficient of clockwise loops is c = {} per rad². At a = {}: exact x = {}, ∬(−dA + [A1, A2]) = {}, ∬(−dA) = {}, π a² c = {}.",
            self.params.ratio,
            number(self.parts[0]),
            number(self.parts[1]),
            number(self.coefficient),
            last.map_or(f64::NAN, |r| r.amplitude),
            number(last.map_or(f64::NAN, |r| r.exact)),
            number(last.map_or(f64::NAN, |r| r.corrected)),
            number(last.map_or(f64::NAN, |r| r.plain)),
            number(last.map_or(f64::NAN, |r| r.law)),
        )
    }

    fn checks(&self) -> Vec<Check> {
        let (Some(first), Some(second), Some(last)) = (self.rows.first(), self.rows.get(1), self.rows.last()) else {
            return vec![Check::finding("rows", "the figure has rows", false, &[])];
        };
        let slope = (second.exact / first.exact).ln() / (second.amplitude / first.amplitude).ln();
        let law_err = PurcellStokes::error(first, first.law);
        let corr = [
            PurcellStokes::error(first, first.corrected),
            PurcellStokes::error(last, last.corrected),
        ];
        let plain = PurcellStokes::error(first, first.plain);
        let monotone = self
            .rows
            .windows(2)
            .all(|w| matches!(w, [a, b] if PurcellStokes::error(a, a.corrected) <= PurcellStokes::error(b, b.corrected) + 1e-12));
        vec![
            Check::claim(
                "small-gaits-move-by-area",
                "at the two smallest radii x grows as a² (log-log slope within 0.01 of 2), and π a² c is within 1 % of x at the smallest",
                (slope - 2.0).abs() < 0.01 && law_err < 0.01,
                &[("slope", slope), ("relative error of π a² c", law_err)],
            ),
            Check::claim(
                "corrected-stokes-has-the-limit",
                "the bracket-corrected integral is within 1 % of x at the smallest radius",
                corr[0] < 0.01,
                &[("relative error at the smallest radius", corr[0])],
            ),
            Check::claim(
                "plain-stokes-stays-off",
                "the plain integral ∬(−dA) is off by more than 50 % even at the smallest radius (the bracket is of the same order as dA at the straight shape)",
                plain > 0.5,
                &[("relative error at the smallest radius", plain)],
            ),
            Check::claim(
                "corrected-error-grows-with-amplitude",
                "the bracket-corrected estimate's error grows with the radius",
                monotone,
                &[("relative error at the largest radius", corr[1])],
            ),
            Check::finding(
                "forward",
                "every clockwise circle moves the swimmer forward (x > 0)",
                self.rows.iter().all(|r| r.exact > 0.0),
                &[("x at the largest radius", last.exact)],
            ),
        ]
    }

    fn tables(&self) -> Vec<Table> {
        let col = |f: fn(&AmplitudeRow) -> f64| self.rows.iter().map(f).collect::<Vec<f64>>();
        vec![columns_table(
            "purcellStokes",
            &[
                ("amplitude", col(|r| r.amplitude)),
                ("x_exact", col(|r| r.exact)),
                ("x_stokes", col(|r| r.plain)),
                ("x_stokes_bracket", col(|r| r.corrected)),
                ("x_small_amplitude_law", col(|r| r.law)),
            ],
        )]
    }
}

// --- Fig. shearSwimmer ---------------------------------------------------------------------

/// The parameters of Fig. shearSwimmer.
#[derive(Debug, Clone, PartialEq)]
pub struct ShearSwimmerParams {
    /// The drag ratio.
    pub ratio: f64,
    /// The shear rate `γ` of `u = (γ y, 0)`.
    pub rate: f64,
    /// The radius of the clockwise circle gait, at `ω = 1`.
    pub amplitude: f64,
    /// Cycles of the drawn trajectories.
    pub cycles: usize,
    /// Starting headings of the drawn trajectories.
    pub headings: Vec<f64>,
    /// Starting headings of the one-cycle scan.
    pub scan: usize,
    /// Samples per cycle of the drawn trajectories.
    pub samples_per_cycle: usize,
    /// Relative tolerance.
    pub rtol: f64,
}

/// A drawn trajectory: `(t, x, y, θ)`.
pub type Track = Vec<[f64; 4]>;

/// Fig. shearSwimmer.
#[derive(Debug, Clone)]
pub struct ShearSwimmer {
    /// The parameters.
    pub params: ShearSwimmerParams,
    /// In shear, one per starting heading.
    pub sheared: Vec<Track>,
    /// In still fluid, from the first heading.
    pub still: Track,
    /// The one-cycle scan: `(θ₀, x, y, θ)` of `g(0)⁻¹ g(T)` in shear.
    pub scan: Vec<[f64; 4]>,
    /// `g(0)⁻¹ g(T)` of one cycle in still fluid (the same from every start).
    pub still_cycle: [f64; 3],
    /// The largest spread of the still-fluid cycle over the scanned starts.
    pub still_spread: f64,
    /// `x` of the whole run from `y₀ = 1` minus from `y₀ = 0`, and `γ T`.
    pub height_shift: [f64; 2],
}

fn track<const NB: usize>(s: &crate::analysis::swim::Swim<NB>) -> Track {
    s.samples
        .iter()
        .map(|p| [p.t, p.pose.x, p.pose.y, p.pose.theta])
        .collect()
}

/// Computes Fig. shearSwimmer.
///
/// # Errors
/// [`FigureError`] when a swim fails.
pub fn shear_swimmer(p: &ShearSwimmerParams) -> Result<ShearSwimmer, FigureError> {
    let chain = purcell(p.ratio)?;
    let opts = OdeOptions::with_tolerances(p.rtol, p.rtol * 1e-3);
    let shear = LinearFlow::shear(p.rate)?;
    let gait = FourierGait::harmonic([0.0, 0.0], [p.amplitude; 2], [0.0, -FRAC_PI_2], 1.0)?;
    let t_end = TAU * p.cycles as f64;
    let n = p.cycles * p.samples_per_cycle;
    let run = |flow: &LinearFlow, start: Pose<f64>, t: f64, n: usize| {
        swim(&chain, &gait, flow, start, t, n, &opts).map_err(|e| FigureError::Swimmer(e.into()))
    };
    let mut sheared = Vec::with_capacity(p.headings.len());
    for &th in &p.headings {
        sheared.push(track(&run(&shear, Pose::new(0.0, 0.0, th), t_end, n)?));
    }
    let first = p.headings.first().copied().unwrap_or(0.0);
    let still = track(&run(&LinearFlow::STILL, Pose::new(0.0, 0.0, first), t_end, n)?);
    let mut scan = Vec::with_capacity(p.scan);
    let mut still_cycle = [f64::NAN; 3];
    let mut still_spread = 0.0f64;
    for k in 0..p.scan {
        let th = PI * k as f64 / p.scan as f64;
        let g = run(&shear, Pose::new(0.0, 0.0, th), TAU, 4)?.relative;
        scan.push([th, g.x, g.y, g.theta]);
        let s: [f64; 3] = run(&LinearFlow::STILL, Pose::new(0.0, 0.0, th), TAU, 4)?
            .relative
            .into();
        if k == 0 {
            still_cycle = s;
        }
        still_spread = still_spread.max((0..3).map(|i| (s[i] - still_cycle[i]).abs()).fold(0.0, f64::max));
    }
    let low = run(&shear, Pose::new(0.0, 0.0, first), t_end, 4)?.displacement[0];
    let high = run(&shear, Pose::new(0.0, 1.0, first), t_end, 4)?.displacement[0];
    Ok(ShearSwimmer {
        params: p.clone(),
        sheared,
        still,
        scan,
        still_cycle,
        still_spread,
        height_shift: [high - low, p.rate * t_end],
    })
}

impl ShearSwimmer {
    /// The mean heading rate of a track.
    pub fn mean_rate(t: &Track) -> f64 {
        match (t.first(), t.last()) {
            (Some(a), Some(b)) if b[0] > a[0] => (b[3] - a[3]) / (b[0] - a[0]),
            _ => f64::NAN,
        }
    }

    /// The cycle-averaged heading dynamics of the drawn runs: for every cycle of every start,
    /// the mean heading `θ̄` and the mean rate `r = Δθ / T`, fitted by Jeffery's form
    /// `r = c₀ + c₁ cos 2θ̄ + c₂ sin 2θ̄` (least squares); returns `[c₀, c₁, c₂]` and the rms
    /// residual.
    pub fn jeffery_fit(&self) -> ([f64; 3], f64) {
        let n = self.params.samples_per_cycle;
        let mut pts = Vec::new();
        for t in &self.sheared {
            for c in 0..self.params.cycles {
                let Some(cycle) = t.get(c * n..=(c + 1) * n) else {
                    continue;
                };
                let (Some(a), Some(b)) = (cycle.first(), cycle.last()) else {
                    continue;
                };
                let mean = cycle.iter().take(n).map(|r| r[3]).sum::<f64>() / n as f64;
                pts.push((mean, (b[3] - a[3]) / (b[0] - a[0])));
            }
        }
        let mut ata = nalgebra::SMatrix::<f64, 3, 3>::zeros();
        let mut atb = nalgebra::SVector::<f64, 3>::zeros();
        for (th, r) in &pts {
            let row = nalgebra::SVector::<f64, 3>::new(1.0, (2.0 * th).cos(), (2.0 * th).sin());
            ata += row * row.transpose();
            atb += row * *r;
        }
        let c = ata
            .lu()
            .solve(&atb)
            .unwrap_or_else(|| nalgebra::SVector::from([f64::NAN; 3]));
        let rms = (pts
            .iter()
            .map(|(th, r)| (c[0] + c[1] * (2.0 * th).cos() + c[2] * (2.0 * th).sin() - r).powi(2))
            .sum::<f64>()
            / pts.len().max(1) as f64)
            .sqrt();
        ([c[0], c[1], c[2]], rms)
    }

    /// The largest and smallest `x` of a cycle over the scanned starts, and their mean.
    pub fn scan_x(&self) -> [f64; 3] {
        let xs: Vec<f64> = self.scan.iter().map(|s| s[1]).collect();
        let mean = xs.iter().sum::<f64>() / xs.len().max(1) as f64;
        [
            xs.iter().copied().fold(f64::INFINITY, f64::min),
            xs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            mean,
        ]
    }
}

impl Figure for ShearSwimmer {
    type Params = ShearSwimmerParams;
    const LABEL: &'static str = "shearSwimmer";

    /// Drag ratio 2, `γ = 0.1`, the clockwise unit circle at `ω = 1` (γ T = 0.2π per cycle);
    /// trajectories over 16 cycles from four headings (long enough for the headings to settle,
    /// at either detail); the one-cycle scan over 36 headings in `[0, π)` (12 reduced).
    fn params(detail: Detail) -> Result<ShearSwimmerParams, FigureError> {
        let (cycles, scan) = match detail {
            Detail::Full => (16, 36),
            Detail::Reduced => (16, 12),
        };
        Ok(ShearSwimmerParams {
            ratio: 2.0,
            rate: 0.1,
            amplitude: 1.0,
            cycles,
            headings: vec![0.0, FRAC_PI_2 / 2.0, FRAC_PI_2, 3.0 * FRAC_PI_2 / 2.0],
            scan,
            samples_per_cycle: 64,
            rtol: 1e-10,
        })
    }

    fn compute(p: &ShearSwimmerParams) -> Result<Self, FigureError> {
        shear_swimmer(p)
    }

    fn parameters(&self) -> &ShearSwimmerParams {
        &self.params
    }

    fn title(&self) -> String {
        "Beyond the paper: Purcell's swimmer on the clockwise unit circle in the shear flow u = (γ y, 0), started at the origin with four headings: trajectories, headings, and the displacement of one cycle (in the start frame) against the starting heading, with the still-fluid value".into()
    }

    fn claim(&self) -> String {
        "Not in the paper. A shear breaks the symmetry of the fibers y and θ (the paper's non-symmetric case): a cycle's displacement depends on the heading it starts from, while in still fluid it does not; a start higher by Δy adds exactly the uniform flow's γ Δy T to x; and, averaged over its stroke, the swimmer turns like a rigid body in Jeffery's orbit, clockwise at a rate between 0 and γ: it tumbles, dwelling near alignment with the flow, where its straight mean shape, a slender rod, would align and stay.".into()
    }

    fn notes(&self) -> String {
        let [lo, hi, mean] = self.scan_x();
        let rates: Vec<String> = self.sheared.iter().map(|t| number(Self::mean_rate(t))).collect();
        let (c, _) = self.jeffery_fit();
        let half = PI / (c[0] * c[0] - c[1] * c[1] - c[2] * c[2]).max(0.0).sqrt();
        format!(
            "Drag ratio {}, γ = {}, circle of radius {} at ω = 1 (T = 2π). One cycle in still fluid: g(T) = ({}, {}, {}). In shear, from headings in [0, π): x per cycle from {} to {} (mean over the starts {}). Mean heading rates over {} cycles: {}; the fitted Jeffery form gives a half turn every {} time units.",
            self.params.ratio,
            self.params.rate,
            self.params.amplitude,
            number(self.still_cycle[0]),
            number(self.still_cycle[1]),
            number(self.still_cycle[2]),
            number(lo),
            number(hi),
            number(mean),
            self.params.cycles,
            rates.join(", "),
            number(half)
        )
    }

    fn checks(&self) -> Vec<Check> {
        let g = self.params.rate;
        let [lo, hi, _] = self.scan_x();
        let spread = (hi - lo) / self.still_cycle[0].abs();
        let rates: Vec<f64> = self.sheared.iter().map(Self::mean_rate).collect();
        let (rmin, rmax) = rates
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| (a.min(*r), b.max(*r)));
        let shift_err = (self.height_shift[0] - self.height_shift[1]).abs();
        let (c, rms) = self.jeffery_fit();
        let amp = c[1].hypot(c[2]);
        vec![
            Check::claim(
                "turns-clockwise-slower-than-the-shear",
                "over the whole run every start turns clockwise on average, at a mean rate between −γ and 0",
                rmax < 0.0 && rmin > -g,
                &[("slowest rate", rmax), ("fastest rate", rmin), ("γ", g)],
            ),
            Check::claim(
                "tumbles-in-a-jeffery-orbit",
                "cycle by cycle the heading follows Jeffery's form r = c₀ + c₁ cos 2θ + c₂ sin 2θ (rms residual below 10 % of |c₀|) with √(c₁² + c₂²) < |c₀|: it tumbles, slowest near alignment, where its straight mean shape would only align",
                rms < 0.1 * c[0].abs() && amp < c[0].abs(),
                &[
                    ("c0", c[0]),
                    ("c1", c[1]),
                    ("c2", c[2]),
                    ("rms residual", rms),
                    ("−γ/2", -g / 2.0),
                ],
            ),
            Check::claim(
                "displacement-depends-on-the-start",
                "in shear a cycle's x (in the start frame) varies with the starting heading by more than 10 % of the still-fluid x",
                spread > 0.1,
                &[
                    ("smallest x", lo),
                    ("largest x", hi),
                    ("still-fluid x", self.still_cycle[0]),
                ],
            ),
            Check::claim(
                "still-fluid-does-not-depend-on-the-start",
                "in still fluid a cycle's displacement in the start frame is the same from every heading (within 1e-9)",
                self.still_spread < 1e-9,
                &[("largest difference", self.still_spread)],
            ),
            Check::claim(
                "height-adds-the-uniform-flow",
                "starting higher by Δy = 1 adds γ Δy T to x over the whole run (within 1e-8)",
                shift_err < 1e-8,
                &[("x difference", self.height_shift[0]), ("γ T", self.height_shift[1])],
            ),
        ]
    }

    fn tables(&self) -> Vec<Table> {
        let mut out = Vec::new();
        for (k, t) in self.sheared.iter().enumerate() {
            out.push(columns_table(
                &format!("shearSwimmer-start{}", k + 1),
                &[
                    ("t", t.iter().map(|r| r[0]).collect()),
                    ("x", t.iter().map(|r| r[1]).collect()),
                    ("y", t.iter().map(|r| r[2]).collect()),
                    ("theta", t.iter().map(|r| r[3]).collect()),
                ],
            ));
        }
        out.push(columns_table(
            "shearSwimmer-still",
            &[
                ("t", self.still.iter().map(|r| r[0]).collect()),
                ("x", self.still.iter().map(|r| r[1]).collect()),
                ("y", self.still.iter().map(|r| r[2]).collect()),
                ("theta", self.still.iter().map(|r| r[3]).collect()),
            ],
        ));
        out.push(columns_table(
            "shearSwimmer-scan",
            &[
                ("theta0", self.scan.iter().map(|r| r[0]).collect()),
                ("x", self.scan.iter().map(|r| r[1]).collect()),
                ("y", self.scan.iter().map(|r| r[2]).collect()),
                ("theta", self.scan.iter().map(|r| r[3]).collect()),
            ],
        ));
        out
    }
}
