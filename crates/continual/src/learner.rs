//! One agent carried across the tasks of a sequence: the agents' [`Learner`] (a DQN or a PPO
//! agent), with what the sequence runner needs besides ([`TaskLearner`]: the samples of a
//! finished task, the agent for the strategies).

use cropcrl_agents::replay::ReplayBatch;
pub use cropcrl_agents::Learner;
use cropcrl_agents::{PpoAgent, VecEnvLike};

use crate::error::{ContinualError, Result};
use crate::strategy::AgentMut;

/// Seed of the rollout that collects a PPO task's samples (plus the task index).
pub const SAMPLE_SEED: u64 = 2_000_000;

/// What a task sequence needs of a [`Learner`] beyond training and acting.
pub trait TaskLearner {
    /// The agent itself, for the strategies' end-of-task work.
    fn agent_mut(&mut self) -> AgentMut<'_>;

    /// Prepares the agent for a task of `episodes` episodes: a PPO learning-rate decay
    /// restarts over the task.
    fn begin_task(&mut self, episodes: u64) -> Result<()>;

    /// Up to `n` transitions of the task just trained: the DQN's most recent replay
    /// transitions (the data it learned from), or `n` steps of the PPO policy (sampled
    /// actions, as in training) on `env` from seed [`SAMPLE_SEED`]` + task`.
    fn task_samples(
        &mut self,
        env: &mut dyn VecEnvLike,
        n: usize,
        task: usize,
    ) -> Result<ReplayBatch>;
}

impl TaskLearner for Learner {
    fn agent_mut(&mut self) -> AgentMut<'_> {
        match self {
            Learner::Dqn(a) => AgentMut::Dqn(a),
            Learner::Ppo(a) => AgentMut::Ppo(a),
        }
    }

    fn begin_task(&mut self, episodes: u64) -> Result<()> {
        if let Learner::Ppo(a) = self {
            a.restart_lr_anneal(episodes)?;
        }
        Ok(())
    }

    fn task_samples(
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
