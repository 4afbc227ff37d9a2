//! The error a bad case file gives: the file, the field and what was expected, in one line.

use std::fmt;
use std::path::PathBuf;

/// A bad case file: which file, which field, what was expected. Displays as one line.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseError {
    pub file: PathBuf,
    /// Dotted path of the field, empty when the file as a whole is at fault.
    pub field: String,
    pub message: String,
}

impl fmt::Display for CaseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.field.is_empty() {
            write!(f, "{}: {}", self.file.display(), self.message)
        } else {
            write!(
                f,
                "{}: {}: {}",
                self.file.display(),
                self.field,
                self.message
            )
        }
    }
}

impl std::error::Error for CaseError {}
