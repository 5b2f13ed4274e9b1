//! The reinforcement-learning view of cropcrl's maize simulator, in the Gymnasium shape
//! (as gym-DSSAT's fertilization mode and the paper's Section 2.1):
//!
//! - [`env`]: [`Env`] (`reset(seed) -> (obs, info)`, `step(action) -> obs, reward,
//!   terminated, truncated, info`) and [`CropEnv`], one season per episode, planting to maturity.
//! - [`observation`]: Table 1's ten variables by default (flat `f32`, named, with units), any
//!   subset of the simulator state, or all of it; fixed normalisation scales.
//! - [`action`]: the fertilization mode (default: `Discrete(21)` = 0, 10, ..., 200 kg N/ha, or
//!   continuous 0..200), the irrigation mode (0..50 mm) and `all` (both), discrete or continuous.
//! - [`reward`]: Eq. 2, `-w2*N - w3*L` each day plus `w1*Y` at harvest, `- w4*I` with irrigation.
//! - [`task`]: weather per episode (a fixed year, a scenario on it, WGEN years, a list of years).
//! - [`wrappers`]: [`Normalize`](wrappers::Normalize), [`History`](wrappers::History) (k = 5),
//!   [`LastEpisode`](wrappers::LastEpisode) (the finished episode's info), composable.
//! - [`vec_env`]: N envs stepped in parallel with auto-reset and batched arrays.
//! - [`policy`], [`oracle`]: the [`Policy`](policy::Policy) trait and the baselines.
//! - [`model`]: the [`CropModel`]/[`Backend`] traits the env drives: the native simulator,
//!   [`dssat`] (the real DSSAT-CSM 4.8 executable, by event-driven replay), and [`toy`], a
//!   tiny model for tests of the env machinery.
//!
//! ```no_run
//! use cropcrl_env::{Action, CropEnv, Env, EnvConfig, Task};
//! use std::sync::Arc;
//! let mut env = CropEnv::native(Arc::new(Task::ames_wgen()), &EnvConfig::default())?;
//! let (mut obs, _info) = env.reset(42)?;
//! loop {
//!     let step = env.step(Action::Discrete(if obs[1] < 0.5 { 15 } else { 0 }))?;
//!     obs = step.obs;
//!     if step.terminated || step.truncated { break; }
//! }
//! # Ok::<(), cropcrl_env::EnvError>(())
//! ```

pub mod action;
pub mod dssat;
pub mod dssat_filex;
pub mod env;
pub mod error;
pub mod model;
pub mod observation;
pub mod oracle;
pub mod policy;
pub mod reward;
pub mod task;
pub mod toy;
pub mod vec_env;
pub mod wrappers;

pub use action::{Action, ActionMode, ActionSpace, DayManagement, IrrigationLevels};
pub use env::{
    CropEnv, Env, EnvConfig, Info, InfoSummary, Step, StepCore, DEFAULT_MAX_DAYS_AFTER_PLANTING,
};
pub use error::EnvError;
pub use model::{Backend, CropModel, NativeBackend};
pub use observation::{ObsField, ObservationPrecision, ObservationSpace};
pub use oracle::{Oracle, OracleGrid, OraclePolicy, OracleResult};
pub use policy::{run_episode, Baseline, EpisodeContext, EpisodeSummary, Policy};
pub use reward::RewardWeights;
pub use task::{FieldSetup, Task, TaskSpec};
pub use vec_env::{episode_seed, VecEnv};
pub use wrappers::{History, LastEpisode, Normalize};
