//! Figures of the three-link kinematic wheeled snake.

use super::{Check, Detail, Figure, FigureError, Table, curvature_field, curvature_table, gait_path, number};
use crate::connection::grid::{GridField, ShapeGrid};
use crate::gait::{EllipseGait, Gait, GaitOutcome, StokesEstimate, reconstruct, stokes, trajectory};
use crate::lie::Pose;
use crate::ode::OdeOptions;
use crate::system::wheeled_chain::{BodyFrame, WheeledChain};
use std::f64::consts::FRAC_PI_2;

/// Parameters of Fig. TL-ED.
#[derive(Debug, Clone, PartialEq)]
pub struct TlEdParams {
    /// Link length `R`.
    pub r: f64,
    /// The grid.
    pub grid: ShapeGrid,
    /// The gait drawn on the plots.
    pub gait: EllipseGait,
}

impl Default for TlEdParams {
    /// `R = 1`, a 201×201 grid over `[−π/2, π/2]²`, and the centred clockwise unit circle
    /// (`B1 = B2 = 1`, `φ = −π/2`): the gait that moves the robot forward without net rotation.
    fn default() -> Self {
        Self {
            r: 1.0,
            grid: ShapeGrid::from_valid_parts(-FRAC_PI_2, FRAC_PI_2, 201),
            gait: EllipseGait::from_valid_parts([0.0, 0.0], [1.0, 1.0], -FRAC_PI_2, 1.0),
        }
    }
}

/// The numbers behind the paper's claims about Fig. TL-ED.
#[derive(Debug, Clone, PartialEq)]
pub struct TlEdChecks {
    /// Smallest `d(−A)_x` on the grid and where.
    pub min_x: (f64, [f64; 2]),
    /// Largest relative mismatch of `d(−A)` between `(α1, α2)` and `(α2, α1)`.
    pub symmetry_error: f64,
    /// Largest relative mismatch of `d(−A)_θ(α1, α2) + d(−A)_θ(−α2, −α1)`.
    pub antisymmetry_error: f64,
    /// Largest `|d(−A)_y|`.
    pub max_abs_y: f64,
    /// Number of masked (singular) grid points.
    pub masked: usize,
}

/// Fig. TL-ED: the x and θ components of `d(−A)` over the joint space, with a gait.
#[derive(Debug, Clone)]
pub struct TlEd {
    /// The parameters used.
    pub params: TlEdParams,
    /// `d(−A)` on the grid.
    pub field: GridField<3>,
    /// The gait's curve.
    pub path: Vec<[f64; 2]>,
    /// The gait's exact displacement.
    pub outcome: GaitOutcome,
    /// Its Stokes estimate (none: the singular line is inside).
    pub stokes: StokesEstimate,
    /// The exact displacement of the same circle run the other way (counter-clockwise).
    pub reversed: GaitOutcome,
    /// The robot's motion over two cycles of the gait: `(t, shape, pose of link 1)`.
    pub trajectory: Vec<(f64, [f64; 2], Pose<f64>)>,
    /// The checks of the paper's claims.
    pub checks: TlEdChecks,
}

/// Computes Fig. TL-ED.
///
/// # Errors
/// [`FigureError`] when the gait cannot be executed.
pub fn tl_ed(p: &TlEdParams) -> Result<TlEd, FigureError> {
    let snake = WheeledChain::three_link(p.r, BodyFrame::Link1)?;
    let grid = p.grid;
    let gait = p.gait;
    let field = curvature_field(&snake, &grid);
    let n = grid.n();
    let mut min_x = (f64::INFINITY, [0.0; 2]);
    let (mut sym, mut anti, mut max_y) = (0.0f64, 0.0f64, 0.0f64);
    let rel = |a: f64, b: f64| (a - b).abs() / a.abs().max(b.abs()).max(1.0);
    for i2 in 0..n {
        for i1 in 0..n {
            let Some(v) = field.get(i1, i2) else { continue };
            if v[0] < min_x.0 {
                min_x = (v[0], grid.shape(i1, i2));
            }
            max_y = max_y.max(v[1].abs());
            if let Some(t) = field.get(i2, i1) {
                sym = sym.max(rel(v[0], t[0])).max(rel(v[2], t[2]));
            }
            // (α1, α2) → (−α2, −α1) is a grid point when the range is symmetric
            if (grid.lo() + grid.hi()).abs() < 1e-12
                && let Some(u) = field.get(n - 1 - i2, n - 1 - i1)
            {
                anti = anti.max(rel(v[2], -u[2]));
            }
        }
    }
    let ode = OdeOptions::with_tolerances(1e-11, 1e-13);
    let outcome = reconstruct(&snake, &gait, &ode)?;
    let reverse = EllipseGait::new(gait.center(), gait.amplitude(), -gait.phase(), gait.omega())?;
    let reversed = reconstruct(&snake, &reverse, &ode)?;
    let trajectory = trajectory(&snake, &gait, 2, 60, &ode)?;
    let st = stokes(&snake, &gait, &outcome.crossings, 1e-9);
    let masked = field.masked();
    Ok(TlEd {
        params: p.clone(),
        path: gait_path(&gait, 400),
        field,
        outcome,
        stokes: st,
        reversed,
        trajectory,
        checks: TlEdChecks {
            min_x,
            symmetry_error: sym,
            antisymmetry_error: anti,
            max_abs_y: max_y,
            masked,
        },
    })
}

impl Figure for TlEd {
    type Params = TlEdParams;
    const LABEL: &'static str = "TL-ED";

    fn params(detail: Detail) -> Result<TlEdParams, FigureError> {
        let p = TlEdParams::default();
        Ok(match detail {
            Detail::Full => p,
            Detail::Reduced => TlEdParams {
                grid: ShapeGrid::from_valid_parts(-FRAC_PI_2, FRAC_PI_2, 41),
                ..p
            },
        })
    }

    fn compute(p: &TlEdParams) -> Result<Self, FigureError> {
        tl_ed(p)
    }

    fn parameters(&self) -> &TlEdParams {
        &self.params
    }

    fn title(&self) -> String {
        "x (top) and θ (bottom) components of the exterior derivative d(−A) of the three-link robot's connection, with a gait".into()
    }

    fn claim(&self) -> String {
        "The x plot is non-negative everywhere and both plots are symmetric about the α1 = α2 diagonal; the θ plot is anti-symmetric about α1 = −α2; the body-y component is zero everywhere. Any closed loop therefore yields net displacement along ξx.".into()
    }

    fn notes(&self) -> String {
        let d = self.outcome.displacement;
        let l = self.outcome.loop_integral;
        let g = &self.params.gait;
        format!(
            "{n}×{n} grid over [{lo}, {hi}]², R = {r}; in closed form d(−A)_x = R / (4 sin²((α1 − α2)/2)). The singular line α1 = α2 (dashed; {masked} grid points masked in gray) passes through the straight shape, where d(−A) grows like 1/(α1 − α2)². The drawn gait (B1 = B2 = {b1}, φ = {ph}, centred, clockwise) crosses it removably at {nc} points; its exact displacement is (x, y, θ) = ({dx}, {dy}, {dt}) and its loop integral −∮A = ({lx}, {ly}, {lt}). Every loop around the origin encloses part of the singular line, so the plain area integral of d(−A) over its interior diverges and the sign of d(−A)_x does not decide the direction of motion.",
            n = self.field.grid.n(),
            lo = number(self.field.grid.lo()),
            hi = number(self.field.grid.hi()),
            r = self.params.r,
            masked = self.checks.masked,
            b1 = g.amplitude()[0],
            ph = number(g.phase()),
            nc = self.outcome.crossings.len(),
            dx = number(d.x),
            dy = number(d.y),
            dt = number(d.theta),
            lx = number(l[0]),
            ly = number(l[1]),
            lt = number(l[2]),
        )
    }

    fn checks(&self) -> Vec<Check> {
        let c = &self.checks;
        let r = self.params.r;
        let (cw, ccw) = (self.outcome.displacement, self.reversed.displacement);
        vec![
            Check::claim(
                "x-non-negative",
                "d(−A)_x ≥ 0 on the grid (in fact ≥ R/4)",
                c.min_x.0 >= 0.0 && c.min_x.0 >= 0.25 * r * (1.0 - 1e-12),
                &[("min d(−A)_x", c.min_x.0), ("R/4", 0.25 * r)],
            ),
            Check::claim(
                "symmetric-about-diagonal",
                "d(−A)_x and d(−A)_θ are symmetric about α1 = α2 (largest relative mismatch below 1e-9)",
                c.symmetry_error < 1e-9,
                &[("mismatch", c.symmetry_error)],
            ),
            Check::claim(
                "theta-anti-symmetric",
                "d(−A)_θ is anti-symmetric about α1 = −α2 (largest relative mismatch below 1e-9)",
                c.antisymmetry_error < 1e-9,
                &[("mismatch", c.antisymmetry_error)],
            ),
            Check::claim(
                "y-zero",
                "d(−A)_y vanishes on the grid (max |d(−A)_y| below 1e-9)",
                c.max_abs_y < 1e-9,
                &[("max |d(−A)_y|", c.max_abs_y)],
            ),
            Check::claim(
                "every-loop-moves-forward",
                "the centred circle moves the robot forward (x > 0) in both directions",
                cw.x > 0.0 && ccw.x > 0.0,
                &[("x clockwise", cw.x), ("x counter-clockwise", ccw.x)],
            ),
            Check::finding(
                "drawn-gait-forward-without-rotation",
                "the drawn clockwise gait moves forward (x > 0) with net rotation below 1e-9 rad",
                cw.x > 0.0 && cw.theta.abs() < 1e-9,
                &[("x", cw.x), ("θ", cw.theta)],
            ),
            Check::finding(
                "area-integral-diverges",
                "the plain Stokes estimate of the drawn gait does not exist (the loop encloses part of the singular line)",
                self.stokes.plain.is_none(),
                &[("crossings", self.outcome.crossings.len() as f64)],
            ),
        ]
    }

    fn tables(&self) -> Vec<Table> {
        let mut gait = Table {
            name: "TL-ED-gait".into(),
            columns: vec!["alpha1".into(), "alpha2".into()],
            rows: self.path.iter().map(|b| vec![Some(b[0]), Some(b[1])]).collect(),
        };
        gait.rows.shrink_to_fit();
        vec![curvature_table("TL-ED", &self.field, &["x", "y", "theta"]), gait]
    }
}
