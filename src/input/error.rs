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

/// Where some keys of the rotor file stand, for the checks made after parsing (a verdict that
/// needs the analysis, e.g. the operating range against the analysed speeds): their errors name
/// the file, line and column like the parser's. Empty for a rotor not read from a file.
#[derive(Clone, Debug, Default)]
pub struct KeyLocations {
    file: String,
    keys: Vec<(String, usize, usize)>,
}

/// Where a rotor was written is not part of the rotor: the same rotor read from two files (or a
/// written file read back) is equal whatever its locations.
impl PartialEq for KeyLocations {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl KeyLocations {
    /// No file.
    pub(crate) fn of_file(file: &str) -> Self {
        Self {
            file: file.to_string(),
            keys: Vec::new(),
        }
    }

    /// Records `key` at the byte `offset` of the text `loc` reads.
    pub(crate) fn record(&mut self, loc: &Locator<'_>, key: &str, offset: usize) {
        let (line, column) = loc.line_col(offset);
        self.keys.push((key.to_string(), line, column));
    }

    /// `FILE:LINE:COLUMN: ` of `key`, or the empty string when it was not recorded.
    pub fn prefix(&self, key: &str) -> String {
        self.keys
            .iter()
            .find(|(k, _, _)| k == key)
            .map_or(String::new(), |(_, l, c)| {
                format!("{}:{l}:{c}: ", self.file)
            })
    }
}
