//! The one error type of the model: a value that is out of its range.

use core::fmt;

/// A setting that the model cannot work with.
///
/// It names the field, the value that was given and the limit it broke, so a message
/// built from it tells the user what to change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} = {value} is invalid: {limit}")]
pub struct ModelError {
    /// The field or parameter, as the API spells it (`height`, `segments`, `layers[1].step`).
    pub field: String,
    /// The value that was given, printed as the user would write it.
    pub value: String,
    /// The rule the value broke, such as `must be finite and > 0`.
    pub limit: String,
}

impl ModelError {
    /// An error for `field`, whose `value` broke `limit`.
    pub fn new(
        field: impl Into<String>,
        value: impl fmt::Display,
        limit: impl Into<String>,
    ) -> Self {
        Self {
            field: field.into(),
            value: value.to_string(),
            limit: limit.into(),
        }
    }

    /// The same error, its field put under `prefix` (`layers[0]` + `step` → `layers[0].step`).
    pub fn within(mut self, prefix: &str) -> Self {
        self.field = format!("{prefix}.{}", self.field);
        self
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive_finite(field: &str, value: f64) -> Result<f64, ModelError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ModelError::new(field, value, "must be finite and > 0"))
    }
}

/// Checks that `value` is finite.
pub(crate) fn finite(field: &str, value: f64) -> Result<f64, ModelError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ModelError::new(field, value, "must be finite"))
    }
}

/// Checks that `value` lies in `[lo, hi]` (and so is not NaN).
pub(crate) fn in_range(field: &str, value: f64, lo: f64, hi: f64) -> Result<f64, ModelError> {
    if (lo..=hi).contains(&value) {
        Ok(value)
    } else {
        Err(ModelError::new(
            field,
            value,
            format!("must be in [{lo}, {hi}]"),
        ))
    }
}
