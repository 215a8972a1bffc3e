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
