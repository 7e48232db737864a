//! Errors of the rotor file: every one names the file, the line and column, the key and why.

use std::path::PathBuf;

/// An error in a rotor file, or in reading it.
#[derive(Debug, thiserror::Error)]
pub enum RotorFileError {
    /// The file could not be read.
    #[error("{file}: cannot read the rotor file: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file was read, but a key is missing, unknown or has a bad value.
    #[error("{file}:{line}:{column}: `{key}`: {reason}")]
    Invalid {
        file: String,
        line: usize,
        column: usize,
        key: String,
        reason: String,
    },
}

impl RotorFileError {
    /// The line (1-based) the error points to, when it points into the file.
    pub fn line(&self) -> Option<usize> {
        match self {
            Self::Invalid { line, .. } => Some(*line),
            Self::Io { .. } => None,
        }
    }

    /// The key the error is about (dotted path, e.g. `shaft[2].outer_diameter`).
    pub fn key(&self) -> Option<&str> {
        match self {
            Self::Invalid { key, .. } => Some(key),
            Self::Io { .. } => None,
        }
    }
}

/// Maps byte offsets of the source text to 1-based line and column.
pub(crate) struct Locator<'a> {
    pub file: &'a str,
    pub text: &'a str,
}

impl Locator<'_> {
    /// Line and column (both 1-based) of a byte offset.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let column = before.rfind('\n').map_or(offset, |p| offset - p - 1) + 1;
        (line, column)
    }

    /// An error at a byte span of the file.
    pub fn error(
        &self,
        span: std::ops::Range<usize>,
        key: impl Into<String>,
        reason: impl Into<String>,
    ) -> RotorFileError {
        let (line, column) = self.line_col(span.start);
        RotorFileError::Invalid {
            file: self.file.to_string(),
            line,
            column,
            key: key.into(),
            reason: reason.into(),
        }
    }
}
