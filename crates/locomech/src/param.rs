//! Validation of physical parameters, shared by every system.

/// A parameter value that a system cannot accept.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid parameter {name} = {value:?}: {reason}")]
pub struct InvalidParameter {
    /// The parameter's name, in the paper's symbols (`R`, `Ml`, `k`, ...).
    pub name: String,
    /// The rejected value.
    pub value: f64,
    /// Why it was rejected.
    pub reason: &'static str,
}

impl InvalidParameter {
    /// A new error for parameter `name`.
    pub fn new(name: impl Into<String>, value: f64, reason: &'static str) -> Self {
        Self {
            name: name.into(),
            value,
            reason,
        }
    }
}

/// Accepts a finite value.
///
/// # Errors
/// [`InvalidParameter`] for NaN or an infinity.
pub fn finite(name: &str, value: f64) -> Result<f64, InvalidParameter> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(InvalidParameter::new(name, value, "must be a finite number"))
    }
}

/// Accepts a finite, strictly positive value.
///
/// # Errors
/// [`InvalidParameter`] for a value that is not finite and positive.
pub fn positive(name: &str, value: f64) -> Result<f64, InvalidParameter> {
    finite(name, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(InvalidParameter::new(name, value, "must be positive"))
    }
}

/// Accepts a finite, non-negative value.
///
/// # Errors
/// [`InvalidParameter`] for a value that is not finite and non-negative.
pub fn non_negative(name: &str, value: f64) -> Result<f64, InvalidParameter> {
    finite(name, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(InvalidParameter::new(name, value, "must not be negative"))
    }
}
