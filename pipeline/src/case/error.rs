//! The error a bad case file gives: the file, the field and what was expected, in one line.

use std::borrow::Cow;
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
        let file = self.file.display().to_string();
        let (file, field, message) = (
            one_line(&file),
            one_line(&self.field),
            one_line(&self.message),
        );
        if field.is_empty() {
            write!(f, "{file}: {message}")
        } else {
            write!(f, "{file}: {field}: {message}")
        }
    }
}

/// `s` with control characters escaped (`\n`): names and values quoted from the file may hold
/// a newline, and the error must stay one line.
fn one_line(s: &str) -> Cow<'_, str> {
    if !s.chars().any(char::is_control) {
        return Cow::Borrowed(s);
    }
    Cow::Owned(
        s.chars()
            .map(|c| {
                if c.is_control() {
                    c.escape_default().to_string()
                } else {
                    c.to_string()
                }
            })
            .collect(),
    )
}

impl std::error::Error for CaseError {}
