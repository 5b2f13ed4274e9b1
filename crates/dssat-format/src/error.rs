use std::fmt;
use std::path::{Path, PathBuf};

/// Where in a file something went wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// File name as given by the user (or a description such as `<embedded ISUV950008>`).
    pub file: PathBuf,
    /// 1-based line number; 0 when the problem concerns the whole file.
    pub line: usize,
}

impl Location {
    pub fn new(file: impl AsRef<Path>, line: usize) -> Self {
        Self {
            file: file.as_ref().to_path_buf(),
            line,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line == 0 {
            write!(f, "{}", self.file.display())
        } else {
            write!(f, "{}:{}", self.file.display(), self.line)
        }
    }
}

/// A problem with the content of a DSSAT file, always located.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FormatError {
    #[error("{at}: field {field}: cannot read {value:?} as a number")]
    NotANumber {
        at: Location,
        field: String,
        value: String,
    },
    #[error("{at}: field {field} is missing (line too short: {found} of {expected} fields)")]
    Truncated {
        at: Location,
        field: String,
        found: usize,
        expected: usize,
    },
    #[error("{at}: required column {column} is not in the header")]
    MissingColumn { at: Location, column: String },
    #[error("{at}: field {field}: value {value} is missing (-99)")]
    MissingValue {
        at: Location,
        field: String,
        value: String,
    },
    #[error("{at}: field {field} is blank (no value under its header)")]
    Blank { at: Location, field: String },
    #[error("{at}: field {field}: {message}")]
    Invalid {
        at: Location,
        field: String,
        message: String,
    },
    #[error("{at}: {message}")]
    Structure { at: Location, message: String },
    #[error("{file}: cannot read file: {message}")]
    Io { file: PathBuf, message: String },
}

impl FormatError {
    /// The location the error points at (file and line), when it has one.
    pub fn location(&self) -> Option<&Location> {
        match self {
            FormatError::NotANumber { at, .. }
            | FormatError::Truncated { at, .. }
            | FormatError::MissingColumn { at, .. }
            | FormatError::MissingValue { at, .. }
            | FormatError::Blank { at, .. }
            | FormatError::Invalid { at, .. }
            | FormatError::Structure { at, .. } => Some(at),
            FormatError::Io { .. } => None,
        }
    }

    /// Read a whole file, mapping the I/O error to a located `FormatError`.
    pub fn read_file(path: impl AsRef<Path>) -> Result<String, FormatError> {
        let path = path.as_ref();
        std::fs::read_to_string(path).map_err(|e| FormatError::Io {
            file: path.to_path_buf(),
            message: e.to_string(),
        })
    }
}
