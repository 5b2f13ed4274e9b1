//! cropcrl's application layer: what the `cropcrl` command does, as a library.
//!
//! - `setup`: command-line choices -> simulator inputs (weather, soil, cultivar, management).
//! - `figures`: every figure (plotters; PNG with an embedded font, and SVG).
//! - `experiment`: the paper's sections as TOML specs, units, the resumable runner, reports.
//! - `filex`: DSSAT experiment files run as DSSAT runs them (inputs found by its rules).
//! - `validation`: runs against real DSSAT references and their error metrics.
//! - `rl_bridge`, `trained_run`: training and evaluating agents on the environment.
//! - `env_options`, `boxed_env`, `env_info`: the RL environment as its front ends (the
//!   env-server, the Python package) build and report it.
//! - `commands`: one module per subcommand (its request and what it does).
//! - `cli`: the command line (clap) of the requests, converted into them.
//! - `output`: atomic writes and printing helpers.
//! - `made_folder`: what `--force` may remove (only folders cropcrl made).
//! - `thread_count`: the one rule of every `--threads` / `--jobs` option.

pub mod boxed_env;
pub mod cli;
pub mod commands;
pub mod env_info;
pub mod env_options;
pub mod experiment;
pub mod figures;
pub mod filex;
pub mod made_folder;
pub mod output;
pub mod rl_bridge;
pub mod setup;
pub mod thread_count;
pub mod trained_run;
pub mod unapplied;
pub mod validation;
