//! Every figure of the paper as a named, pure function from parameters to data, with the
//! numbers that check the paper's claim about it. Plotting and files are layers on top.

pub mod snake;

use crate::connection::ConnectionError;
use crate::connection::grid::GridError;
use crate::gait::{GaitError, InvalidGait};
use crate::param::InvalidParameter;
use serde::{Deserialize, Serialize};

/// Why a figure could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FigureError {
    /// A parameter is out of range.
    #[error(transparent)]
    Parameter(#[from] InvalidParameter),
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
}

/// A table of numbers (a figure's data), `None` for masked entries.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table {
    /// File stem (`<label>` or `<label>-<part>`).
    pub name: String,
    /// Column names.
    pub columns: Vec<String>,
    /// Rows.
    pub rows: Vec<Vec<Option<f64>>>,
}

/// What the paper claims about a figure and what the computation shows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
