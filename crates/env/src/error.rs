//! Errors of the environment: every one names what was wrong; none is a panic.

use cropcrl_weather::Date;

/// Why an environment, a task or a policy refused a request.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EnvError {
    #[error("invalid action {action}: {reason}")]
    InvalidAction { action: String, reason: String },
    #[error("step() called before reset()")]
    NotReset,
    #[error("the episode is over (terminated or truncated): call reset() before step()")]
    EpisodeOver,
    #[error("observation buffer has {got} values, the observation space has {want}")]
    ObsBuffer { got: usize, want: usize },
    #[error("unknown observation field {name:?}; known fields: {known}")]
    UnknownField { name: String, known: String },
    #[error("observation field {name:?}: soil layer {layer} does not exist (the profile has {nlayr} layers)")]
    NoSuchLayer {
        name: String,
        layer: usize,
        nlayr: usize,
    },
    #[error("the simulator refused the episode: {0}")]
    Simulator(String),
    #[error("task {task}: {message}")]
    Task { task: String, message: String },
    #[error("task file {file}: {message}")]
    TaskFile { file: String, message: String },
    #[error("weather of the episode starts {weather_start}, after the simulation start {start}")]
    WeatherTooShort { weather_start: Date, start: Date },
    #[error("policy {policy:?}: {message}")]
    Policy { policy: String, message: String },
    #[error("{got} actions given for {want} environments")]
    ActionCount { got: usize, want: usize },
    #[error("invalid setting {name}: {message}")]
    Config { name: String, message: String },
}
