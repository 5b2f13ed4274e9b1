//! One agent carried across the tasks of a sequence: a DQN or a PPO agent behind what the
//! sequence runner needs (train, act greedily, checkpoint, samples of a finished task).

use std::path::Path;

use candle_core::Device;
use cropcrl_agents::replay::ReplayBatch;
use cropcrl_agents::{
    DqnAgent, DqnConfig, EpisodeRecord, PolicyKind, PpoAgent, PpoConfig, UpdateHook, VecEnvLike,
};

use crate::error::{ContinualError, Result};
use crate::strategy::AgentMut;

/// Seed of the rollout that collects a PPO task's samples (plus the task index).
pub const SAMPLE_SEED: u64 = 2_000_000;

pub enum Learner {
    Dqn(Box<DqnAgent>),
    Ppo(Box<PpoAgent>),
}

impl Learner {
    pub fn dqn(cfg: DqnConfig) -> Result<Learner> {
        Ok(Learner::Dqn(Box::new(DqnAgent::new(cfg, &Device::Cpu)?)))
    }

    pub fn ppo(cfg: PpoConfig) -> Result<Learner> {
        Ok(Learner::Ppo(Box::new(PpoAgent::new(cfg, &Device::Cpu)?)))
    }

    pub fn kind(&self) -> PolicyKind {
        match self {
            Learner::Dqn(_) => PolicyKind::Dqn,
            Learner::Ppo(_) => PolicyKind::Ppo,
        }
    }

    /// Restores a checkpoint written by [`Learner::save`].
    pub fn load(kind: PolicyKind, dir: &Path) -> Result<Learner> {
        Ok(match kind {
            PolicyKind::Dqn => Learner::Dqn(Box::new(DqnAgent::load(dir, &Device::Cpu)?)),
            PolicyKind::Ppo => Learner::Ppo(Box::new(PpoAgent::load(dir, &Device::Cpu)?)),
        })
    }

    pub fn save(&self, dir: &Path) -> Result<()> {
        match self {
            Learner::Dqn(a) => a.save(dir)?,
            Learner::Ppo(a) => a.save(dir)?,
        }
        Ok(())
    }

    /// Episodes trained so far (all tasks).
    pub fn episodes(&self) -> u64 {
        match self {
            Learner::Dqn(a) => a.counters().episodes,
            Learner::Ppo(a) => a.counters().episodes,
        }
    }

    pub fn set_hook(&mut self, hook: Option<Box<dyn UpdateHook>>) {
        match self {
            Learner::Dqn(a) => a.set_hook(hook),
            Learner::Ppo(a) => a.set_hook(hook),
        };
    }

    pub fn agent_mut(&mut self) -> AgentMut<'_> {
        match self {
            Learner::Dqn(a) => AgentMut::Dqn(a),
            Learner::Ppo(a) => AgentMut::Ppo(a),
        }
    }

    /// Prepares the agent for a task of `episodes` episodes: a PPO learning-rate decay
    /// restarts over the task.
    pub fn begin_task(&mut self, episodes: u64) -> Result<()> {
        if let Learner::Ppo(a) = self {
            a.restart_lr_anneal(episodes)?;
        }
        Ok(())
    }

    pub fn train(
        &mut self,
        env: &mut dyn VecEnvLike,
        episodes: u64,
        on_episode: impl FnMut(&EpisodeRecord),
    ) -> Result<()> {
        match self {
            Learner::Dqn(a) => a.train_episodes(env, episodes, on_episode)?,
            Learner::Ppo(a) => a.train_episodes(env, episodes, on_episode)?,
        }
        Ok(())
    }

    /// Greedy actions (argmax Q, or the most probable action).
    pub fn greedy(&self, windows: &[f32], n: usize) -> cropcrl_agents::Result<Vec<usize>> {
        match self {
            Learner::Dqn(a) => a.greedy(windows, n),
            Learner::Ppo(a) => a.greedy(windows, n),
        }
    }

    /// Mean total reward of the greedy policy over `episodes` episodes from `seed`.
    pub fn evaluate(&self, env: &mut dyn VecEnvLike, episodes: usize, seed: u64) -> Result<f64> {
        let totals = cropcrl_agents::evaluate(env, episodes, seed, |w, n| self.greedy(w, n))?;
        Ok(totals.iter().sum::<f64>() / totals.len().max(1) as f64)
    }

    /// Up to `n` transitions of the task just trained: the DQN's most recent replay
    /// transitions (the data it learned from), or `n` steps of the PPO policy (sampled
    /// actions, as in training) on `env` from seed [`SAMPLE_SEED`]` + task`.
    pub fn task_samples(
        &mut self,
        env: &mut dyn VecEnvLike,
        n: usize,
        task: usize,
    ) -> Result<ReplayBatch> {
        match self {
            Learner::Dqn(a) => Ok(a.replay().latest(n)),
            Learner::Ppo(a) => rollout(a, env, n, SAMPLE_SEED + task as u64),
        }
    }
}

fn rollout(
    agent: &mut PpoAgent,
    env: &mut dyn VecEnvLike,
    n: usize,
    seed: u64,
) -> Result<ReplayBatch> {
    let k = env.num_envs();
    let w = env.window_size();
    let mut windows = env.reset(seed).map_err(ContinualError::Env)?;
    let mut out = ReplayBatch::default();
    while out.actions.len() < n {
        let (actions, _) = agent.sample(&windows, k)?;
        let step = env.step(&actions).map_err(ContinualError::Env)?;
        for i in 0..k {
            if out.actions.len() == n {
                break;
            }
            out.windows.extend_from_slice(&windows[i * w..(i + 1) * w]);
            out.next_windows
                .extend_from_slice(&step.next_windows[i * w..(i + 1) * w]);
            out.actions.push(actions[i] as u32);
            out.rewards.push(step.rewards[i]);
            out.terminated
                .push(if step.terminated[i] { 1.0 } else { 0.0 });
        }
        windows = step.windows;
    }
    Ok(out)
}
