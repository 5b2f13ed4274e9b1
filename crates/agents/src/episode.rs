//! Episode bookkeeping shared by the trainers, and greedy evaluation.

use crate::error::{AgentError, Result};
use crate::vec_env::{VecEnvLike, VecStep};

/// One finished training episode (a row of the per-episode CSV).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct EpisodeRecord {
    /// 1-based count of episodes finished by this agent (across segments and resumes).
    pub episode: u64,
    /// Which environment of the vector ran it.
    pub env_index: usize,
    pub total_reward: f64,
    pub length: u64,
    /// Transitions collected by the agent so far.
    pub transitions: u64,
    /// Exploration rate when the episode ended (DQN), 0 for PPO.
    pub epsilon: f64,
    /// Most recent training loss (NaN before the first update).
    pub last_loss: f64,
    /// Value of the update hook's penalty at the most recent update (e.g. EWC's
    /// `lambda/2 sum F (theta - theta*)^2`, in the loss's units); 0 without a hook.
    pub last_penalty: f64,
}

/// Running returns and lengths per environment.
#[derive(Clone, Debug)]
pub(crate) struct EpisodeTracker {
    returns: Vec<f64>,
    lengths: Vec<u64>,
}

impl EpisodeTracker {
    pub fn new(num_envs: usize) -> Self {
        EpisodeTracker {
            returns: vec![0.0; num_envs],
            lengths: vec![0; num_envs],
        }
    }

    /// Adds a step; returns (env, return, length) of each episode that ended.
    pub fn record(&mut self, step: &VecStep) -> Vec<(usize, f64, u64)> {
        let mut ended = Vec::new();
        for i in 0..self.returns.len() {
            self.returns[i] += step.rewards[i] as f64;
            self.lengths[i] += 1;
            if step.terminated[i] || step.truncated[i] {
                ended.push((i, self.returns[i], self.lengths[i]));
                self.returns[i] = 0.0;
                self.lengths[i] = 0;
            }
        }
        ended
    }
}

/// Seed of the `segment`-th reset of a run (SplitMix64 of the pair).
pub(crate) fn segment_seed(seed: u64, segment: u64) -> u64 {
    let mut z = seed
        ^ segment
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(0xD1B5_4A32_D192_ED03);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Checks that a step from the environment has one entry per env and whole windows.
pub(crate) fn check_step(step: &VecStep, n: usize, window: usize) -> Result<()> {
    let ok = step.rewards.len() == n
        && step.terminated.len() == n
        && step.truncated.len() == n
        && step.windows.len() == n * window
        && step.next_windows.len() == n * window;
    if ok {
        Ok(())
    } else {
        Err(AgentError::Env(format!(
            "step output sizes do not match {n} envs with windows of {window} values"
        )))
    }
}

/// Runs `episodes` episodes with `policy` (windows, count -> actions) from a reset with
/// `seed`; returns the total reward of each, in the order they finish.
pub fn evaluate(
    env: &mut dyn VecEnvLike,
    episodes: usize,
    seed: u64,
    mut policy: impl FnMut(&[f32], usize) -> Result<Vec<usize>>,
) -> Result<Vec<f64>> {
    let n = env.num_envs();
    let mut windows = env.reset(seed).map_err(AgentError::Env)?;
    let mut tracker = EpisodeTracker::new(n);
    let mut totals = Vec::with_capacity(episodes);
    while totals.len() < episodes {
        let actions = policy(&windows, n)?;
        let step = env.step(&actions).map_err(AgentError::Env)?;
        check_step(&step, n, env.window_size())?;
        for (_, ret, _) in tracker.record(&step) {
            if totals.len() < episodes {
                totals.push(ret);
            }
        }
        windows = step.windows;
    }
    Ok(totals)
}

/// Index of the largest value of each row of `values` `[rows * width]` (first on ties).
pub fn argmax_rows(values: &[f32], width: usize) -> Vec<usize> {
    values
        .chunks_exact(width)
        .map(|row| {
            let mut best = 0;
            for (j, &v) in row.iter().enumerate() {
                if v > row[best] {
                    best = j;
                }
            }
            best
        })
        .collect()
}
