//! Errors of continual learning: agent errors, files (with their path), settings.

use std::path::PathBuf;

use cropcrl_agents::AgentError;

#[derive(Debug, thiserror::Error)]
pub enum ContinualError {
    #[error(transparent)]
    Agent(#[from] AgentError),
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: {message}", path.display())]
    File { path: PathBuf, message: String },
    #[error("{field}: {message}")]
    Config { field: String, message: String },
    #[error("environment: {0}")]
    Env(String),
}

impl From<cropcrl_files::FileError> for ContinualError {
    fn from(e: cropcrl_files::FileError) -> Self {
        match e {
            cropcrl_files::FileError::Io { path, source } => ContinualError::Io { path, source },
            cropcrl_files::FileError::Json { path, message } => {
                ContinualError::File { path, message }
            }
        }
    }
}

impl ContinualError {
    pub fn config(field: &str, message: impl Into<String>) -> Self {
        ContinualError::Config {
            field: field.into(),
            message: message.into(),
        }
    }

    pub fn file(path: &std::path::Path, message: impl Into<String>) -> Self {
        ContinualError::File {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }
}

impl From<candle_core::Error> for ContinualError {
    fn from(e: candle_core::Error) -> Self {
        ContinualError::Agent(AgentError::from(e))
    }
}

pub type Result<T> = std::result::Result<T, ContinualError>;
