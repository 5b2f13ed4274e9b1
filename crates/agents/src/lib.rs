//! Environment-agnostic deep RL agents for cropcrl: GRU-DQN and GRU-PPO on candle.
//!
//! Agents see observation *windows* `[batch, window_len, obs_dim]` (f32), choose one of
//! `n` discrete actions and learn from rewards with terminated/truncated flags. They know
//! nothing of maize. The GRU runs through a fused CPU kernel ([`gru_op`]); candle's own GRU
//! is kept as the reference implementation and the path for other devices.

pub mod bench;
pub mod checkpoint;
pub mod dqn;
pub mod episode;
pub mod error;
mod fast_math;
pub mod fisher;
mod gru_kernel;
pub mod gru_op;
pub mod hooks;
pub mod learner;
mod linalg;
pub mod network;
pub mod optim;
pub mod params;
pub mod policy;
pub mod ppo;
pub mod replay;
pub mod toy;
pub mod vec_env;

pub use dqn::{DqnAgent, DqnConfig, TdLoss};
pub use episode::{evaluate, EpisodeRecord};
pub use error::{AgentError, Result};
pub use hooks::UpdateHook;
pub use learner::{Learner, PolicySnapshot};
pub use network::{GruBackend, GruMlp, NetConfig, WindowNet};
pub use optim::AdamConfig;
pub use params::ParamSet;
pub use policy::{GreedyPolicy, PolicyKind};
pub use ppo::{LrAnneal, PpoAgent, PpoConfig};
pub use vec_env::{ObsWindow, VecEnvLike, VecStep};
