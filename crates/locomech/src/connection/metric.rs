//! Metrics on shape space: the cost of a gait is its path length `∮ √(b'ᵀ M(b) b') ds` in a
//! metric `M`, constant (a matrix given by the user) or shape-dependent (a system's own, e.g.
//! the power a swimmer dissipates in its fluid, `P = ḃᵀ M(b) ḃ`).

use super::ConnectionError;
use nalgebra::SMatrix;
use std::sync::Arc;

/// A shape-dependent metric `M(b)` (symmetric positive definite) with its exact partial
/// derivatives.
pub trait MetricField<const NB: usize>: Send + Sync + std::fmt::Debug {
    /// `M(b)` and `∂M/∂b_k` for `k = 0..NB`.
    ///
    /// # Errors
    /// [`ConnectionError`] where the metric cannot be evaluated (a singular or non-finite
    /// shape).
    fn metric_with_partials(&self, b: [f64; NB]) -> Result<MetricValue<NB>, ConnectionError>;

    /// What the metric measures (for messages and reports).
    fn name(&self) -> &'static str {
        "shape-dependent"
    }
}

/// A metric's value `M(b)` and its partial derivatives `∂M/∂b_k`.
pub type MetricValue<const NB: usize> = (SMatrix<f64, NB, NB>, [SMatrix<f64, NB, NB>; NB]);

/// The metric of a gait's cost.
#[derive(Debug, Clone)]
pub enum ShapeMetric<const NB: usize> {
    /// A constant matrix `G`.
    Constant(SMatrix<f64, NB, NB>),
    /// A shape-dependent metric.
    Field(Arc<dyn MetricField<NB>>),
}

impl<const NB: usize> ShapeMetric<NB> {
    /// The identity.
    pub fn identity() -> Self {
        Self::Constant(SMatrix::identity())
    }

    /// `M(b)` and `∂M/∂b_k`.
    ///
    /// # Errors
    /// [`ConnectionError`] where a shape-dependent metric cannot be evaluated.
    pub fn at(&self, b: [f64; NB]) -> Result<MetricValue<NB>, ConnectionError> {
        match self {
            Self::Constant(g) => Ok((*g, [SMatrix::zeros(); NB])),
            Self::Field(f) => f.metric_with_partials(b),
        }
    }

    /// `"constant"` or the field's name.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Constant(_) => "constant",
            Self::Field(f) => f.name(),
        }
    }
}

impl<const NB: usize> PartialEq for ShapeMetric<NB> {
    /// Constant metrics by value, fields by identity.
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Self::Constant(a), Self::Constant(b)) => a == b,
            (Self::Field(a), Self::Field(b)) => Arc::ptr_eq(a, b),
            _ => false,
        }
    }
}
