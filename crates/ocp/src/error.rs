//! Errors from reading and validating a problem file.

use std::fmt;
use std::path::PathBuf;

/// What went wrong with a problem file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SpecErrorKind {
    /// The file could not be read.
    Io,
    /// The TOML is malformed, has an unknown key or a value of the wrong type.
    Parse,
    /// The values parse but violate a rule (bounds, ranges, dimensions).
    Invalid,
}

/// An error in a problem file, naming the file, the key and the reason.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SpecError {
    /// The problem file.
    pub file: PathBuf,
    /// Dotted key path, e.g. `problem.dt` (empty when the error concerns the whole file).
    pub key: String,
    /// Human-readable reason.
    pub reason: String,
    /// Kind of error.
    pub kind: SpecErrorKind,
}

impl SpecError {
    /// A validation error at `key`.
    pub fn invalid(
        file: impl Into<PathBuf>,
        key: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        Self {
            file: file.into(),
            key: key.into(),
            reason: reason.into(),
            kind: SpecErrorKind::Invalid,
        }
    }
}

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.key.is_empty() {
            write!(f, "{}: {}", self.file.display(), self.reason)
        } else {
            write!(
                f,
                "{}: key `{}`: {}",
                self.file.display(),
                self.key,
                self.reason
            )
        }
    }
}

impl std::error::Error for SpecError {}
