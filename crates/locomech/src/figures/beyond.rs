//! Figures beyond the paper: the four-link wheeled snake's `d(−A)` on slices of its
//! three-dimensional shape space, and how much a minimum-perturbation body frame improves the
//! Stokes estimate of its gaits.

use super::{Check, Detail, Figure, FigureError, Table, columns_table, curvature_field, curvature_table, number};
use crate::connection::Slice;
use crate::connection::grid::{GridField, ShapeGrid};
use crate::connection::optimal::{FrameFit, FrameFitError, Region};
use crate::gait::{FourierGait, Gait, reconstruct, stokes};
use crate::ode::OdeOptions;
use crate::system::wheeled_chain::WheeledChain;

/// Why the four-link figure could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BeyondError {
    /// The frame fit failed.
    #[error(transparent)]
    Frame(#[from] FrameFitError),
    /// A slice is unusable.
    #[error(transparent)]
    Slice(#[from] crate::connection::SliceError),
    /// A gait's plain Stokes estimate does not exist (it encloses a singular shape).
    #[error("the plain Stokes estimate of the gait of amplitude {amplitude} does not exist")]
    NoEstimate {
        /// The gait's amplitude.
        amplitude: f64,
    },
}

/// The parameters of Fig. fourLinkStokes.
#[derive(Debug, Clone, PartialEq)]
pub struct FourLinkParams {
    /// The robot, in its link-1 frame.
    pub chain: WheeledChain<3>,
    /// Where the minimum-perturbation frame is fitted.
    pub region: Region<3>,
    /// Polynomial degree of the frame change.
    pub degree: usize,
    /// Centre of the gait family.
    pub center: [f64; 3],
    /// Phases of the three joints.
    pub phases: [f64; 3],
    /// Amplitudes of the family (the same in every joint).
    pub amplitudes: Vec<f64>,
    /// The grid of each slice.
    pub grid: ShapeGrid,
}

impl FourLinkParams {
    /// The family of harmonic gaits about `(0.5, −0.1, −0.7)` with phases `(0, 1.2, 2.4)`,
    /// amplitudes 0.05 to 0.3, and the frame fitted over the box they sweep.
    ///
    /// # Errors
    /// [`FigureError`] for an invalid grid.
    pub fn new(chain: WheeledChain<3>, detail: Detail) -> Result<Self, FigureError> {
        let (n, samples) = match detail {
            Detail::Full => (121, 9),
            Detail::Reduced => (31, 7),
        };
        Ok(Self {
            chain,
            region: Region {
                lo: [0.2, -0.4, -1.0],
                hi: [0.8, 0.2, -0.4],
                samples,
            },
            degree: 2,
            center: [0.5, -0.1, -0.7],
            phases: [0.0, 1.2, 2.4],
            amplitudes: vec![0.05, 0.1, 0.15, 0.2, 0.25, 0.3],
            grid: ShapeGrid::new(-1.2, 1.2, n)?,
        })
    }
}

/// One slice of `d(−A)`.
#[derive(Debug, Clone)]
pub struct SliceMap {
    /// The two joints spanning it (0-based).
    pub axes: [usize; 2],
    /// The fixed joint (0-based) and its value.
    pub fixed: (usize, f64),
    /// `d(−A)` on the slice.
    pub field: GridField<3>,
}

/// The Stokes error of one gait in both frames.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StokesError {
    /// The gait's amplitude.
    pub amplitude: f64,
    /// Relative error of the plain estimate's translation in the link-1 frame.
    pub link1: f64,
    /// The same in the minimum-perturbation frame.
    pub fitted: f64,
    /// Largest error of the rotation estimate (exact in every frame).
    pub rotation: f64,
}

/// Fig. fourLinkStokes.
#[derive(Debug, Clone)]
pub struct FourLinkStokes {
    /// The parameters.
    pub params: FourLinkParams,
    /// The fitted frame.
    pub fit: FrameFit,
    /// Slices through the family's centre.
    pub slices: Vec<SliceMap>,
    /// The largest gait's curve in shape space.
    pub path: Vec<[f64; 3]>,
    /// Errors per gait.
    pub errors: Vec<StokesError>,
}

/// Computes Fig. fourLinkStokes.
///
/// # Errors
/// [`FigureError`] for a region where no frame can be fitted, a gait that cannot be executed or
/// encloses a singular shape.
pub fn four_link_stokes(p: &FourLinkParams) -> Result<FourLinkStokes, FigureError> {
    let (fitted, fit) = p
        .chain
        .minimum_perturbation(&p.region, p.degree)
        .map_err(BeyondError::from)?;
    let slices = [([0, 1], 2), ([1, 2], 0)]
        .into_iter()
        .map(|(axes, k)| -> Result<SliceMap, FigureError> {
            let slice = Slice::new(&p.chain, axes, p.center).map_err(BeyondError::from)?;
            Ok(SliceMap {
                axes,
                fixed: (k, p.center.get(k).copied().unwrap_or(0.0)),
                field: curvature_field(&slice, &p.grid),
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let opts = OdeOptions::with_tolerances(1e-12, 1e-15);
    let mut errors = Vec::new();
    let mut path = Vec::new();
    for &amplitude in &p.amplitudes {
        let gait = FourierGait::harmonic(p.center, [amplitude; 3], p.phases, 1.0)?;
        let mut rel = [0.0; 2];
        let mut rotation = 0.0f64;
        for (k, chain) in [&p.chain, &fitted].into_iter().enumerate() {
            let r = reconstruct(chain, &gait, &opts)?;
            let s = stokes(chain, &gait, &r.crossings, 1e-10)
                .plain
                .ok_or(BeyondError::NoEstimate { amplitude })?;
            let d = r.displacement;
            if let Some(e) = rel.get_mut(k) {
                *e = (d.x - s[0]).hypot(d.y - s[1]) / d.x.hypot(d.y);
            }
            rotation = rotation.max((s[2] - d.theta).abs());
        }
        errors.push(StokesError {
            amplitude,
            link1: rel[0],
            fitted: rel[1],
            rotation,
        });
        let t = gait.period();
        path = (0..=200)
            .map(|k| {
                let b = gait.shape(t * k as f64 / 200.0);
                [b[0], b[1], b[2]]
            })
            .collect();
    }
    Ok(FourLinkStokes {
        params: p.clone(),
        fit,
        slices,
        path,
        errors,
    })
}

impl Figure for FourLinkStokes {
    type Params = FourLinkParams;
    const LABEL: &'static str = "fourLinkStokes";

    /// The four-link snake of `examples/robots/four-link-snake.toml` (wheels on links 1, 3, 4).
    fn params(detail: Detail) -> Result<FourLinkParams, FigureError> {
        use crate::system::wheeled_chain::{BodyFrame, Link, Wheel};
        let w = Link {
            length: 1.0,
            wheel: Some(Wheel::CENTRED),
        };
        let bare = Link {
            length: 0.5,
            wheel: None,
        };
        FourLinkParams::new(
            WheeledChain::<3>::from_links(vec![w, bare, w, w], BodyFrame::Link1)?,
            detail,
        )
    }

    fn compute(p: &FourLinkParams) -> Result<Self, FigureError> {
        four_link_stokes(p)
    }

    fn parameters(&self) -> &FourLinkParams {
        &self.params
    }

    fn title(&self) -> String {
        "Beyond the paper: d(−A) of the four-link wheeled snake on two slices through the centre of a gait family (the largest gait projected on each), and the plain Stokes estimate's error in the link-1 frame and in the minimum-perturbation frame".into()
    }

    fn claim(&self) -> String {
        "Not in the paper. A body frame that minimises the connection over the region of a gait family makes the plain estimate ∬(−dA) a good approximation of the exact SE(2) displacement.".into()
    }

    fn notes(&self) -> String {
        let e: Vec<String> = self
            .errors
            .iter()
            .map(|e| format!("{}: {} → {}", e.amplitude, number(e.link1), number(e.fitted)))
            .collect();
        format!(
            "Links {:?}; harmonic gaits about {:?} with phases {:?}; frame of degree {} fitted over [{:?}, {:?}] ({} samples, {} left out as near-singular), mean ‖A‖² {} → {}. Relative translation error of ∬(−dA) per amplitude, link-1 frame → fitted frame: {}.",
            self.params.chain.lengths(),
            self.params.center,
            self.params.phases,
            self.params.degree,
            self.params.region.lo,
            self.params.region.hi,
            self.fit.samples,
            self.fit.excluded,
            number(self.fit.cost_before),
            number(self.fit.cost_after),
            e.join(", ")
        )
    }

    fn checks(&self) -> Vec<Check> {
        let worst_ratio = self.errors.iter().map(|e| e.fitted / e.link1).fold(0.0, f64::max);
        let least_link1 = self.errors.iter().map(|e| e.link1).fold(f64::INFINITY, f64::min);
        let rotation = self.errors.iter().map(|e| e.rotation).fold(0.0, f64::max);
        vec![
            Check::claim(
                "fitted-frame-error-below-a-fifth",
                "the minimum-perturbation frame's Stokes error is below 0.2 × the link-1 frame's on every gait of the family",
                !self.errors.is_empty() && worst_ratio < 0.2,
                &[("largest ratio", worst_ratio), ("gaits", self.errors.len() as f64)],
            ),
            Check::finding(
                "fit-reduces-the-connection",
                "the fitted frame reduces the mean ‖A‖² over the region",
                self.fit.cost_after < self.fit.cost_before,
                &[("before", self.fit.cost_before), ("after", self.fit.cost_after)],
            ),
            Check::finding(
                "link-1-estimate-is-poor",
                "in the link-1 frame the plain estimate is off by more than 10 % on every gait",
                least_link1 > 0.1,
                &[("smallest error", least_link1)],
            ),
            Check::finding(
                "rotation-estimate-is-exact",
                "the rotation estimate equals the exact net rotation in both frames (within 1e-8)",
                rotation < 1e-8,
                &[("largest error", rotation)],
            ),
        ]
    }

    fn tables(&self) -> Vec<Table> {
        let mut out: Vec<Table> = self
            .slices
            .iter()
            .map(|s| {
                let mut t = curvature_table(
                    &format!("fourLinkStokes-slice-a{}a{}", s.axes[0] + 1, s.axes[1] + 1),
                    &s.field,
                    &["x", "y", "theta"],
                );
                if let [a, b, ..] = t.columns.as_mut_slice() {
                    *a = format!("alpha{}", s.axes[0] + 1);
                    *b = format!("alpha{}", s.axes[1] + 1);
                }
                t
            })
            .collect();
        out.push(columns_table(
            "fourLinkStokes-errors",
            &[
                ("amplitude", self.errors.iter().map(|e| e.amplitude).collect()),
                ("error_link1", self.errors.iter().map(|e| e.link1).collect()),
                ("error_fitted", self.errors.iter().map(|e| e.fitted).collect()),
            ],
        ));
        out.push(columns_table(
            "fourLinkStokes-gait",
            &[
                ("alpha1", self.path.iter().map(|b| b[0]).collect()),
                ("alpha2", self.path.iter().map(|b| b[1]).collect()),
                ("alpha3", self.path.iter().map(|b| b[2]).collect()),
            ],
        ));
        out
    }
}
