//! Values over a square grid of shapes, evaluated in parallel (with the `rayon` feature),
//! singular points masked.

// Indexing cannot panic here: row ranges are clamped to the grid before slicing.
#![allow(clippy::indexing_slicing)]

use super::ConnectionError;
#[cfg(feature = "rayon")]
use rayon::prelude::*;

/// A square grid `[lo, hi]²` with `n` points per axis (endpoints included). Built only by
/// [`ShapeGrid::new`]: the range is finite, non-empty and representable, `2 ≤ n ≤ MAX_GRID`.
///
/// ```
/// use locomech::connection::grid::ShapeGrid;
/// assert!(ShapeGrid::new(-1.0, 1.0, 0).is_err());
/// assert_eq!(ShapeGrid::new(-1.0, 1.0, 3).unwrap().axis(), [-1.0, 0.0, 1.0]);
/// ```
///
/// ```compile_fail
/// let g = locomech::connection::grid::ShapeGrid { lo: 0.0, hi: 1.0, n: 0 };
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ShapeGrid {
    lo: f64,
    hi: f64,
    n: usize,
}

/// A grid that cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid shape grid: {reason}")]
pub struct GridError {
    /// What is wrong.
    pub reason: String,
}

/// The largest accepted number of points per axis.
pub const MAX_GRID: usize = 4001;

impl ShapeGrid {
    /// A grid over `[lo, hi]²` with `n ≥ 2` points per axis.
    ///
    /// # Errors
    /// [`GridError`] for a non-finite, empty, reversed or unrepresentable range, or `n` outside `2..=MAX_GRID`.
    pub fn new(lo: f64, hi: f64, n: usize) -> Result<Self, GridError> {
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(GridError {
                reason: format!("the range {lo:?},{hi:?} must be finite"),
            });
        }
        if lo >= hi {
            return Err(GridError {
                reason: format!("the range {lo:?},{hi:?} is empty or reversed (need LO < HI)"),
            });
        }
        if !(hi - lo).is_finite() {
            return Err(GridError {
                reason: format!("the range {lo:?},{hi:?} is wider than double precision can span"),
            });
        }
        if !(2..=MAX_GRID).contains(&n) {
            return Err(GridError {
                reason: format!("{n} points per axis; need 2 to {MAX_GRID}"),
            });
        }
        Ok(Self { lo, hi, n })
    }

    /// A grid from constants known to be valid (the paper's grids).
    pub(crate) const fn from_valid_parts(lo: f64, hi: f64, n: usize) -> Self {
        Self { lo, hi, n }
    }

    /// Lower end of both axes.
    pub fn lo(&self) -> f64 {
        self.lo
    }

    /// Upper end of both axes.
    pub fn hi(&self) -> f64 {
        self.hi
    }

    /// Points per axis.
    pub fn n(&self) -> usize {
        self.n
    }

    /// The `i`-th axis value (`i` is clamped to the last point).
    pub fn coordinate(&self, i: usize) -> f64 {
        if i >= self.n - 1 {
            self.hi
        } else {
            self.lo + (self.hi - self.lo) * i as f64 / (self.n - 1) as f64
        }
    }

    /// All axis values.
    pub fn axis(&self) -> Vec<f64> {
        (0..self.n).map(|i| self.coordinate(i)).collect()
    }

    /// The shape at column `i1` (α1) and row `i2` (α2).
    pub fn shape(&self, i1: usize, i2: usize) -> [f64; 2] {
        [self.coordinate(i1), self.coordinate(i2)]
    }
}

/// `K` values at every grid point; `None` where the evaluation failed (singular shapes).
#[derive(Debug, Clone, PartialEq)]
pub struct GridField<const K: usize> {
    /// The grid.
    pub grid: ShapeGrid,
    /// Row-major values: index `i2 * n + i1` (rows are α2, columns α1).
    pub values: Vec<Option<[f64; K]>>,
}

impl<const K: usize> GridField<K> {
    /// The value at column `i1`, row `i2`; `None` where masked or outside the grid.
    pub fn get(&self, i1: usize, i2: usize) -> Option<[f64; K]> {
        let n = self.grid.n;
        if i1 >= n || i2 >= n {
            return None;
        }
        self.values.get(i2 * n + i1).copied().flatten()
    }

    /// Component `k` over the grid (`None` where masked, everywhere for `k ≥ K`).
    pub fn component(&self, k: usize) -> Vec<Option<f64>> {
        self.values.iter().map(|v| v.and_then(|a| a.get(k).copied())).collect()
    }

    /// Number of masked points.
    pub fn masked(&self) -> usize {
        self.values.iter().filter(|v| v.is_none()).count()
    }

    /// Applies `f` to every unmasked value.
    pub fn map<const M: usize>(&self, f: impl Fn([f64; K]) -> [f64; M]) -> GridField<M> {
        GridField {
            grid: self.grid,
            values: self.values.iter().map(|v| v.map(&f)).collect(),
        }
    }
}

/// Evaluates `f` at every point of `grid`, rows in parallel; errors (and non-finite values)
/// become masked points.
pub fn evaluate<const K: usize, F>(grid: &ShapeGrid, f: F) -> GridField<K>
where
    F: Fn([f64; 2]) -> Result<[f64; K], ConnectionError> + Sync,
{
    GridField {
        grid: *grid,
        values: evaluate_rows(grid, 0..grid.n, f),
    }
}

/// Evaluates `f` on the rows `rows` (values of α2) of `grid`, rows in parallel, row-major;
/// errors and non-finite values become masked points. Streams a large grid in blocks of rows.
pub fn evaluate_rows<const K: usize, F>(grid: &ShapeGrid, rows: std::ops::Range<usize>, f: F) -> Vec<Option<[f64; K]>>
where
    F: Fn([f64; 2]) -> Result<[f64; K], ConnectionError> + Sync,
{
    let n = grid.n;
    let axis = grid.axis();
    let rows = rows.start.min(n)..rows.end.min(n);
    let mut values = vec![None; n * rows.len()];
    let fill = |(row, &a2): (&mut [Option<[f64; K]>], &f64)| {
        for (v, &a1) in row.iter_mut().zip(&axis) {
            *v = f([a1, a2]).ok().filter(|x| x.iter().all(|c| c.is_finite()));
        }
    };
    #[cfg(feature = "rayon")]
    values.par_chunks_mut(n).zip(axis[rows].par_iter()).for_each(fill);
    #[cfg(not(feature = "rayon"))]
    values.chunks_mut(n).zip(axis[rows].iter()).for_each(fill);
    values
}
