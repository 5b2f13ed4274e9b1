//! Errors of the agents crate.

use std::path::PathBuf;

/// Everything that can go wrong while building, training, saving or loading an agent.
#[derive(Debug, thiserror::Error)]
pub enum AgentError {
    /// A tensor operation failed (shape mismatch, device problem, ...).
    #[error("tensor error: {0}")]
    Tensor(#[from] candle_core::Error),
    /// A configuration value is out of its valid range.
    #[error("invalid configuration: {field}: {message}")]
    Config {
        field: &'static str,
        message: String,
    },
    /// Data handed to the agent has the wrong size.
    #[error("shape mismatch in {what}: expected {expected}, got {got}")]
    Shape {
        what: String,
        expected: usize,
        got: usize,
    },
    /// Training produced a non-finite loss (diverged: lower the learning rate or clip).
    #[error("non-finite {what} after {updates} updates")]
    NonFinite { what: &'static str, updates: u64 },
    /// The environment reported an error.
    #[error("environment error: {0}")]
    Env(String),
    /// Reading or writing a checkpoint failed.
    #[error("{path}: {message}")]
    Checkpoint { path: PathBuf, message: String },
    /// File system error with the path concerned.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
}

impl From<cropcrl_files::FileError> for AgentError {
    fn from(e: cropcrl_files::FileError) -> Self {
        match e {
            cropcrl_files::FileError::Io { path, source } => AgentError::Io { path, source },
            cropcrl_files::FileError::Json { path, message } => {
                AgentError::Checkpoint { path, message }
            }
        }
    }
}

impl AgentError {
    pub(crate) fn config(field: &'static str, message: impl Into<String>) -> Self {
        AgentError::Config {
            field,
            message: message.into(),
        }
    }

    pub(crate) fn shape(what: impl Into<String>, expected: usize, got: usize) -> Self {
        AgentError::Shape {
            what: what.into(),
            expected,
            got,
        }
    }
}

pub type Result<T, E = AgentError> = std::result::Result<T, E>;
