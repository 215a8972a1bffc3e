//! [`PresetError`]: why a preset could not be read or written.

use std::io;

use grass_wind::ModelError;

/// Why a preset could not be read or written. It names the file, and the line and
/// column where the text was wrong; the cause is kept as its own error.
#[derive(Debug, thiserror::Error)]
pub enum PresetError {
    /// The text is not a valid preset at this place (RON syntax, a wrong type, or a
    /// value out of range, which names the field and its limit).
    #[error("{file}:{line}:{column}: {source}")]
    Parse {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What was wrong.
        #[source]
        source: ron::error::Error,
    },
    /// The file could not be read or written (its `kind()` says why: not found,
    /// permission denied, not UTF-8 text as `InvalidData`, …).
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// What went wrong.
        #[source]
        source: io::Error,
    },
    /// The preset reads, but a setting breaks a rule that spans fields (a wind's
    /// direction with no horizontal part); the place is the end of that setting.
    #[error("{file}:{line}:{column}: {source}")]
    Invalid {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The setting and the rule.
        #[source]
        source: ModelError,
    },
    /// The file is not UTF-8 text: the first bad byte is at this place.
    #[error("{file}:{line}:{column}: not UTF-8 text")]
    NotText {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column (in bytes).
        column: usize,
    },
    /// A name to save a preset as is refused.
    #[error("cannot save a preset as {name:?}: {reason}")]
    Name {
        /// The name given.
        name: String,
        /// The rule it broke.
        reason: &'static str,
    },
}

impl PresetError {
    /// The file the error is about.
    pub fn file(&self) -> &str {
        match self {
            PresetError::Parse { file, .. }
            | PresetError::Io { file, .. }
            | PresetError::Invalid { file, .. }
            | PresetError::NotText { file, .. } => file,
            PresetError::Name { name, .. } => name,
        }
    }
}
