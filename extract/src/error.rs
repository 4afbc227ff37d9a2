//! Why an extraction stopped: one line naming the file (and the field) at fault. A leaf: it
//! uses no other module of the crate.

use std::path::Path;

/// A failure, as one line naming the file (and the field) at fault.
#[derive(Debug, thiserror::Error)]
pub enum ExtractError {
    #[error("{path}: {message}")]
    Input { path: String, message: String },
    #[error("{path}: cannot write: {message}")]
    Output { path: String, message: String },
    #[error("{0}")]
    Other(String),
}

impl ExtractError {
    pub fn input(path: &Path, message: impl Into<String>) -> ExtractError {
        ExtractError::Input {
            path: path.display().to_string(),
            message: message.into(),
        }
    }

    pub(crate) fn output(path: &Path, message: impl ToString) -> ExtractError {
        ExtractError::Output {
            path: path.display().to_string(),
            message: message.to_string(),
        }
    }
}
