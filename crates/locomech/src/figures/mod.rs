//! Every figure of the paper as a named, pure function from parameters to data, with the
//! numbers that check the paper's claim about it. Plotting and files are layers on top.

// Indexing cannot panic here: grid values are indexed below the grid size and K.
#![allow(clippy::indexing_slicing)]

pub mod band;
pub mod beanie;
pub mod beyond;
pub mod design;
pub mod optimal;
pub mod platform;
pub mod snake;
pub mod swim;

use crate::connection::grid::{GridError, GridField, ShapeGrid, evaluate};
use crate::connection::{ConnectionError, LocalConnection};
use crate::gait::Gait;
use crate::gait::{GaitError, InvalidGait};
use crate::param::InvalidParameter;
use std::collections::BTreeMap;

/// Why a figure could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FigureError {
    /// A parameter is out of range.
    #[error(transparent)]
    Parameter(#[from] InvalidParameter),
    /// A chain cannot be built.
    #[error(transparent)]
    Chain(#[from] crate::system::wheeled_chain::ChainError),
    /// The grid is unusable.
    #[error(transparent)]
    Grid(#[from] GridError),
    /// The gait is unusable.
    #[error(transparent)]
    InvalidGait(#[from] InvalidGait),
    /// A gait could not be evaluated.
    #[error(transparent)]
    Gait(#[from] GaitError),
    /// A connection could not be evaluated.
    #[error(transparent)]
    Connection(#[from] ConnectionError),
    /// A drive could not be run.
    #[error(transparent)]
    Drive(#[from] crate::analysis::drive::DriveError),
    /// A stability analysis could not be made.
    #[error(transparent)]
    Stability(#[from] crate::analysis::stability::StabilityError),
    /// A simulation could not be run.
    #[error(transparent)]
    Simulation(#[from] crate::system::beanie::SimulationError),
    /// No gait of the family reaches the heading amplitude a figure asks for.
    #[error("no gait up to B = {max_amplitude:?} reaches the heading amplitude Θ = {target:?}")]
    Unreachable {
        /// The largest amplitude tried.
        max_amplitude: f64,
        /// The heading amplitude asked for.
        target: f64,
    },
    /// A figure's data set needed for a statistic is empty.
    #[error("no data for {what}")]
    NoData {
        /// Which data.
        what: &'static str,
    },
    /// A harmonic balance could not be made.
    #[error(transparent)]
    Harmonic(#[from] crate::analysis::harmonic::HarmonicError),
    /// A figure beyond the paper could not be computed.
    #[error(transparent)]
    Beyond(#[from] beyond::BeyondError),
    /// An optimal gait could not be found.
    #[error(transparent)]
    Optimize(#[from] crate::gait::optimize::OptimizeError),
    /// A platform input could not be designed.
    #[error(transparent)]
    Design(Box<crate::analysis::design::DesignError>),
    /// A swimmer figure could not be computed.
    #[error(transparent)]
    Swimmer(#[from] swim::SwimFigureError),
    /// An analysis of the shaken beanie could not be made.
    #[error(transparent)]
    Band(Box<crate::analysis::band::BandError>),
}

/// A table of numbers (a figure's data), `None` for masked entries.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Table {
    /// File stem (`<label>` or `<label>-<part>`).
    pub name: String,
    /// Column names.
    pub columns: Vec<String>,
    /// Rows.
    pub rows: Vec<Vec<Option<f64>>>,
}

/// What the paper claims about a figure and what the computation shows.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Caption {
    /// The paper's figure label without `fig:`.
    pub label: String,
    /// The paper's caption, shortened.
    pub title: String,
    /// What the paper claims.
    pub claim: String,
    /// What the computation shows, with numbers: the verdict and every check, assembled from
    /// [`Self::checks`].
    pub finding: String,
    /// The figure's parameters, as computed.
    #[cfg_attr(feature = "serde", serde(default))]
    pub parameters: String,
    /// The computed checks behind the finding.
    #[cfg_attr(feature = "serde", serde(default))]
    pub checks: Vec<Check>,
    /// The verdict on the paper's claim, from the claim checks (none: the figure tests no claim).
    #[cfg_attr(feature = "serde", serde(default))]
    pub verdict: Option<Verdict>,
}

/// One computed statement about a figure's numbers.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Check {
    /// Short identifier (kebab-case), stable across runs.
    pub name: String,
    /// Whether the statement holds for the computed numbers.
    pub holds: bool,
    /// The numbers the statement was decided on.
    pub values: BTreeMap<String, f64>,
    /// Whether the statement is (part of) the paper's claim; otherwise it is a property of the
    /// computation itself (accuracy, a conservation law, a finding the paper does not state).
    #[cfg_attr(feature = "serde", serde(default))]
    pub claim: bool,
    /// The statement, as the caption prints it.
    #[cfg_attr(feature = "serde", serde(default))]
    pub statement: String,
}

impl Check {
    /// A check of (part of) the paper's claim.
    pub fn claim(name: &str, statement: impl Into<String>, holds: bool, values: &[(&str, f64)]) -> Self {
        Self::make(name, statement.into(), holds, values, true)
    }

    /// A check of the computation itself, or of a finding the paper does not state.
    pub fn finding(name: &str, statement: impl Into<String>, holds: bool, values: &[(&str, f64)]) -> Self {
        Self::make(name, statement.into(), holds, values, false)
    }

    fn make(name: &str, statement: String, holds: bool, values: &[(&str, f64)], claim: bool) -> Self {
        Self {
            name: name.to_string(),
            holds,
            values: values.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
            claim,
            statement,
        }
    }

    /// The statement with its numbers and whether it holds.
    pub fn sentence(&self) -> String {
        let values: Vec<String> = self
            .values
            .iter()
            .map(|(k, v)| format!("{k} = {}", number(*v)))
            .collect();
        format!(
            "{} [{}]: {}",
            self.statement,
            values.join(", "),
            if self.holds { "holds" } else { "does not hold" }
        )
    }
}

/// A number for a caption: six significant digits, scientific notation for very large or
/// small magnitudes.
pub fn number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-3..1e6).contains(&a) {
        let digits = (5 - a.log10().floor() as i32).clamp(0, 8) as usize;
        let s = format!("{v:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{v:.3e}")
    }
}

/// The verdict on a figure's claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Verdict {
    /// Every claim check holds.
    Reproduced,
    /// Some claim checks hold, some do not.
    PartlyReproduced,
    /// No claim check holds.
    Refuted,
}

impl Verdict {
    /// The verdict of a figure's claim checks (none when it has none).
    pub fn of(checks: &[Check]) -> Option<Self> {
        let claims: Vec<bool> = checks.iter().filter(|c| c.claim).map(|c| c.holds).collect();
        if claims.is_empty() {
            None
        } else if claims.iter().all(|h| *h) {
            Some(Self::Reproduced)
        } else if claims.iter().any(|h| *h) {
            Some(Self::PartlyReproduced)
        } else {
            Some(Self::Refuted)
        }
    }

    /// The verdict as a caption says it.
    pub fn words(self) -> &'static str {
        match self {
            Self::Reproduced => "reproduced",
            Self::PartlyReproduced => "partly reproduced",
            Self::Refuted => "refuted",
        }
    }
}

/// How finely a figure is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Detail {
    /// The resolution of the published figures.
    Full,
    /// Coarser grids and sweeps with the same claims (for tests).
    Reduced,
}

/// A figure: parameters, a computation, the checks of what the paper claims about it, and a
/// caption assembled from those checks.
pub trait Figure: Sized {
    /// The parameters (printed in the caption).
    type Params: std::fmt::Debug + Clone;
    /// The paper's label without `fig:`.
    const LABEL: &'static str;
    /// The parameters at a level of detail.
    ///
    /// # Errors
    /// [`FigureError`] when the default parameters cannot be built.
    fn params(detail: Detail) -> Result<Self::Params, FigureError>;
    /// Computes the figure's data.
    ///
    /// # Errors
    /// [`FigureError`] when a parameter is out of range or a computation fails.
    fn compute(params: &Self::Params) -> Result<Self, FigureError>;
    /// The parameters the data was computed with.
    fn parameters(&self) -> &Self::Params;
    /// The paper's caption, shortened.
    fn title(&self) -> String;
    /// What the paper claims.
    fn claim(&self) -> String;
    /// Numbers that describe the result (no verdicts: those come from [`Self::checks`]).
    fn notes(&self) -> String;
    /// The checks, computed from the data.
    fn checks(&self) -> Vec<Check>;
    /// The data tables.
    fn tables(&self) -> Vec<Table>;

    /// The caption: the verdict and every check's sentence, after the notes.
    fn caption(&self) -> Caption {
        let checks = self.checks();
        let verdict = Verdict::of(&checks);
        let claims = checks.iter().filter(|c| c.claim).count();
        let held = checks.iter().filter(|c| c.claim && c.holds).count();
        let head = match verdict {
            Some(v) => {
                let mut w = v.words().to_string();
                if let Some(first) = w.get_mut(0..1) {
                    first.make_ascii_uppercase();
                }
                format!("{w}: {held} of {claims} claim checks hold. ")
            }
            None => String::new(),
        };
        let sentences: Vec<String> = checks
            .iter()
            .map(|c| format!("{}{}", if c.claim { "Claim: " } else { "" }, c.sentence()))
            .collect();
        Caption {
            label: Self::LABEL.to_string(),
            title: self.title(),
            claim: self.claim(),
            finding: format!("{head}{} Checks: {}.", self.notes(), sentences.join("; ")),
            parameters: format!("{:?}", self.parameters()),
            checks,
            verdict,
        }
    }
}

/// `d(−A) = −dA` of a connection over a grid, singular points masked.
pub fn curvature_field<const NG: usize, C: LocalConnection<NG, 2>>(conn: &C, grid: &ShapeGrid) -> GridField<NG> {
    evaluate(grid, |b| {
        conn.exterior_derivative(b).map(|d| std::array::from_fn(|i| -d[i]))
    })
}

/// The CSV table of a curvature field: `alpha1, alpha2, neg_dA_<name>…` (empty where masked).
pub fn curvature_table<const NG: usize>(name: &str, field: &GridField<NG>, components: &[&str; NG]) -> Table {
    let n = field.grid.n();
    let mut rows = Vec::with_capacity(n * n);
    for i2 in 0..n {
        for i1 in 0..n {
            let b = field.grid.shape(i1, i2);
            let v = field.get(i1, i2);
            let mut row = vec![Some(b[0]), Some(b[1])];
            row.extend((0..NG).map(|k| v.map(|v| v[k])));
            rows.push(row);
        }
    }
    let mut columns = vec!["alpha1".to_string(), "alpha2".to_string()];
    columns.extend(components.iter().map(|c| format!("neg_dA_{c}")));
    Table {
        name: name.to_string(),
        columns,
        rows,
    }
}

/// Points of a gait's closed curve in shape space.
pub fn gait_path<G: Gait<2>>(gait: &G, points: usize) -> Vec<[f64; 2]> {
    let t = gait.period();
    (0..=points)
        .map(|k| {
            let b = gait.shape(t * k as f64 / points as f64);
            [b[0], b[1]]
        })
        .collect()
}

/// A table from named columns of equal length.
pub fn columns_table(name: &str, columns: &[(&str, Vec<f64>)]) -> Table {
    let n = columns.first().map_or(0, |c| c.1.len());
    Table {
        name: name.to_string(),
        columns: columns.iter().map(|c| c.0.to_string()).collect(),
        rows: (0..n)
            .map(|i| columns.iter().map(|c| c.1.get(i).copied()).collect())
            .collect(),
    }
}
