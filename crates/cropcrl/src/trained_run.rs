//! A training run directory (`cropcrl train --out runs/NAME`): its resolved settings
//! (`run.json`), the learner's environment built from them, and the trained policy as a
//! [`Policy`] for `cropcrl evaluate` and `cropcrl simulate --policy runs/NAME`.

use crate::commands::simulate::{env_config, SpaceKind, TaskOptions};
use anyhow::{bail, Context, Result};
use candle_core::Device;
use cropcrl_agents::{GreedyPolicy, PolicyKind};
use cropcrl_env::{
    Action, Backend, CropEnv, EnvError, EpisodeContext, History, NativeBackend, Normalize, Policy,
    Task,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// File of the resolved settings in a run directory.
pub const RUN_FILE: &str = "run.json";
/// Folder of the latest checkpoint in a run directory.
pub const CHECKPOINT_DIR: &str = "checkpoint";
/// Per-episode training log in a run directory.
pub const EPISODES_CSV: &str = "episodes.csv";

/// Greedy evaluations during training, one row per checkpoint, in a run directory.
pub const EVAL_CSV: &str = "eval.csv";
/// Seed of the first evaluation episode during training (the same at every checkpoint).
pub const EVAL_SEED: u64 = 1_000_000;

/// The learning algorithm.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Algo {
    Dqn,
    Ppo,
}

impl std::str::FromStr for Algo {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "dqn" => Ok(Algo::Dqn),
            "ppo" => Ok(Algo::Ppo),
            other => Err(format!("unknown algorithm {other:?} (dqn or ppo)")),
        }
    }
}

impl Algo {
    /// The agents' name for the algorithm.
    pub fn kind(self) -> PolicyKind {
        match self {
            Algo::Dqn => PolicyKind::Dqn,
            Algo::Ppo => PolicyKind::Ppo,
        }
    }
}

/// Everything a run was made with (written as `run.json` before training starts).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunConfig {
    pub cropcrl_version: String,
    pub algo: Algo,
    pub seed: u64,
    /// Environments stepped together.
    pub num_envs: usize,
    /// Observations stacked into the GRU's window (the paper: 5).
    pub history: usize,
    /// A checkpoint every this many episodes (and at the end).
    pub checkpoint_every: u64,
    /// Greedy evaluation episodes at each checkpoint (seeds from [`EVAL_SEED`]; 0 = none).
    #[serde(default)]
    pub eval_episodes: u32,
    /// Threads for training.
    pub threads: usize,
    pub task: TaskOptions,
    /// The agent's configuration (`DqnConfig` or `PpoConfig`, as in the checkpoint).
    pub agent: serde_json::Value,
}

impl RunConfig {
    pub fn read(run_dir: &Path) -> Result<RunConfig> {
        let path = run_dir.join(RUN_FILE);
        let text = std::fs::read_to_string(&path).with_context(|| {
            format!(
                "{} is not a training run directory: cannot read {}",
                run_dir.display(),
                path.display()
            )
        })?;
        serde_json::from_str(&text).with_context(|| format!("{}", path.display()))
    }
}

/// The environment a learner sees: normalised Table 1 observations, the last `history`
/// of them stacked, the paper's `Discrete(21)` actions.
pub type LearnerEnv = History<Normalize<CropEnv>>;

pub fn learner_env(task: Arc<Task>, task_args: &TaskOptions, history: usize) -> Result<LearnerEnv> {
    learner_env_on(NativeBackend, task, task_args, history)
}

/// The learner's view (as [`learner_env`]) on any crop-model backend, e.g. the real DSSAT
/// for `cropcrl evaluate --backend dssat`.
pub fn learner_env_on<B: Backend>(
    backend: B,
    task: Arc<Task>,
    task_args: &TaskOptions,
    history: usize,
) -> Result<History<Normalize<CropEnv<B>>>> {
    let config = env_config(task_args, task_args.action.space(SpaceKind::Discrete)?);
    let env = CropEnv::new(task, backend, &config)?;
    Ok(History::new(Normalize::new(env), history)?)
}

/// The checkpoint a policy path names: `runs/NAME` (its latest checkpoint) or a checkpoint
/// folder itself.
pub fn checkpoint_dir(policy: &Path) -> Result<PathBuf> {
    if policy.join("config.json").is_file() {
        return Ok(policy.to_path_buf());
    }
    let dir = policy.join(CHECKPOINT_DIR);
    if dir.join("config.json").is_file() {
        return Ok(dir);
    }
    bail!(
        "{} holds no trained policy (no {}/config.json; run `cropcrl train --out {}` first)",
        policy.display(),
        CHECKPOINT_DIR,
        policy.display()
    )
}

/// A trained run, ready to act.
pub struct TrainedRun {
    pub config: RunConfig,
    pub policy: Arc<GreedyPolicy>,
    pub name: String,
    /// Actions drawn from a PPO policy's distribution instead of its most probable one.
    pub sample_actions: bool,
}

impl TrainedRun {
    pub fn open(run_dir: &Path) -> Result<TrainedRun> {
        let config = RunConfig::read(run_dir)?;
        let ckpt = checkpoint_dir(run_dir)?;
        let policy = GreedyPolicy::load(&ckpt, &Device::Cpu)
            .with_context(|| format!("loading the policy of {}", ckpt.display()))?;
        Ok(TrainedRun {
            config,
            policy: Arc::new(policy),
            name: run_dir.display().to_string(),
            sample_actions: false,
        })
    }

    /// Acts by sampling the policy's action distribution (PPO only), each episode's draws
    /// seeded by its episode seed, so equal seeds give equal episodes.
    pub fn with_sampled_actions(mut self) -> Result<TrainedRun> {
        if self.policy.kind() != PolicyKind::Ppo {
            bail!(
                "{} is a DQN policy: it acts greedily and has no action distribution to sample (leave out --sample-actions)",
                self.name
            );
        }
        self.sample_actions = true;
        Ok(self)
    }

    /// The environment the policy acts in, on the crop model of `backend`: the task of
    /// `task_args` in the actions the policy was trained on (its network's outputs) and with
    /// the observation precision it was trained with (its inputs); an `--actions` mode other
    /// than the run's is refused.
    pub fn env_on<B: Backend>(
        &self,
        backend: B,
        task: Arc<Task>,
        task_args: &TaskOptions,
    ) -> Result<History<Normalize<CropEnv<B>>>> {
        let trained = &self.config.task.action;
        if task_args.action.actions.is_some() && task_args.action.mode() != trained.mode() {
            bail!(
                "{} was trained in the {:?} action mode; --actions asks for {:?}",
                self.name,
                trained.mode(),
                task_args.action.mode()
            );
        }
        let task_args = TaskOptions {
            action: trained.clone(),
            observation_precision: self.config.task.observation_precision,
            ..task_args.clone()
        };
        learner_env_on(backend, task, &task_args, self.config.history)
    }

    pub fn acting_policy(&self) -> TrainedPolicy {
        TrainedPolicy {
            name: self.name.clone(),
            policy: self.policy.clone(),
            sampler: self.sample_actions.then(|| ChaCha8Rng::seed_from_u64(0)),
        }
    }
}

/// Actions of a trained network on history windows: greedy, or sampled from a PPO policy.
pub struct TrainedPolicy {
    name: String,
    policy: Arc<GreedyPolicy>,
    /// Draws of the sampled actions, reseeded at each episode start.
    sampler: Option<ChaCha8Rng>,
}

/// Mixed into episode seeds so the action draws are not the weather generator's stream.
const ACTION_SEED_SALT: u64 = 0x5A3D_1E0F_AC71_0000;

impl Policy for TrainedPolicy {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn begin_episode(&mut self, ctx: &EpisodeContext<'_>) -> Result<(), EnvError> {
        if let Some(rng) = self.sampler.as_mut() {
            *rng = ChaCha8Rng::seed_from_u64(ctx.seed ^ ACTION_SEED_SALT);
        }
        Ok(())
    }
    fn act(&mut self, obs: &[f32]) -> Result<Action, EnvError> {
        let actions = match self.sampler.as_mut() {
            Some(rng) => {
                let u: f32 = rng.random();
                self.policy.sample(obs, 1, &[u])
            }
            None => self.policy.act(obs, 1),
        }
        .map_err(|e| EnvError::Policy {
            policy: self.name.clone(),
            message: e.to_string(),
        })?;
        Ok(Action::Discrete(actions[0] as u32))
    }
}
