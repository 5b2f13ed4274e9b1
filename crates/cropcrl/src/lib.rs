//! cropcrl's application layer: what the `cropcrl` command does, as a library.
//!
//! - `setup`: command-line choices -> simulator inputs (weather, soil, cultivar, management).
//! - `figures`: every figure (plotters; PNG with an embedded font, and SVG).
//! - `experiment`: the paper's sections as TOML specs, units, the resumable runner, reports.
//! - `validation`: runs against real DSSAT references and their error metrics.
//! - `rl_bridge`, `trained_run`: training and evaluating agents on the environment.
//! - `env_options`, `boxed_env`, `env_info`: the RL environment as its front ends (the
//!   env-server, the Python package) build and report it.
//! - `commands`: one module per subcommand (its options and what it does).
//! - `output`: atomic writes and printing helpers.
//! - `request`: typed command options with the command line's defaults.

pub mod boxed_env;
pub mod commands;
pub mod env_info;
pub mod env_options;
pub mod experiment;
pub mod figures;
pub mod output;
pub mod request;
pub mod rl_bridge;
pub mod setup;
pub mod trained_run;
pub mod validation;
