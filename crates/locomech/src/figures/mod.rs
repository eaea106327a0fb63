//! Every figure of the paper as a named, pure function from parameters to data, with the
//! numbers that check the paper's claim about it. Plotting and files are layers on top.

// Indexing cannot panic here: grid values are indexed below the grid size and K.
#![allow(clippy::indexing_slicing)]

pub mod beanie;
pub mod platform;
pub mod snake;

use crate::connection::grid::{GridError, GridField, ShapeGrid, evaluate};
use crate::connection::{ConnectionError, LocalConnection};
use crate::gait::Gait;
use crate::gait::{GaitError, InvalidGait};
use crate::param::InvalidParameter;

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
    /// What the computation shows, with numbers (and where it disagrees).
    pub finding: String,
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
