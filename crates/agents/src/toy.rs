//! Tiny environments for tests and benchmarks (in the spirit of SB3's identity envs), and
//! [`VecOf`], which turns any single [`ToyEnv`] into a seeded, auto-resetting
//! [`VecEnvLike`] with observation windows.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::vec_env::{ObsWindow, VecEnvLike, VecStep};

/// One environment with its own observations; randomness comes from the `rng` handed in.
pub trait ToyEnv: Clone {
    fn obs_dim(&self) -> usize;
    fn num_actions(&self) -> usize;
    fn reset(&mut self, rng: &mut ChaCha8Rng) -> Vec<f32>;
    /// Returns (observation, reward, terminated, truncated).
    fn step(&mut self, action: usize, rng: &mut ChaCha8Rng) -> (Vec<f32>, f32, bool, bool);
}

/// Delayed-reward memory task: the first observation shows a cue (one of two), then
/// `length - 2` blank observations, then a "decide" flag. Only the last action is rewarded:
/// +1 if it names the cue, -1 otherwise. Needs memory of the cue; with a window that covers
/// the episode a GRU can solve it, a memoryless policy gets 0 on average.
#[derive(Clone, Debug)]
pub struct MemoryCue {
    pub length: usize,
    cue: usize,
    t: usize,
}

impl MemoryCue {
    pub fn new(length: usize) -> Self {
        MemoryCue {
            length: length.max(2),
            cue: 0,
            t: 0,
        }
    }

    fn obs(&self) -> Vec<f32> {
        let mut o = vec![0.0; 3];
        if self.t == 0 {
            o[self.cue] = 1.0;
        }
        if self.t + 1 == self.length {
            o[2] = 1.0;
        }
        o
    }
}

impl ToyEnv for MemoryCue {
    fn obs_dim(&self) -> usize {
        3
    }
    fn num_actions(&self) -> usize {
        2
    }
    fn reset(&mut self, rng: &mut ChaCha8Rng) -> Vec<f32> {
        self.cue = rng.random_range(0..2);
        self.t = 0;
        self.obs()
    }
    fn step(&mut self, action: usize, _rng: &mut ChaCha8Rng) -> (Vec<f32>, f32, bool, bool) {
        let last = self.t + 1 == self.length;
        let reward = if !last {
            0.0
        } else if action == self.cue {
            1.0
        } else {
            -1.0
        };
        self.t += 1;
        (self.obs(), reward, last, false)
    }
}

/// Identity bandit: the observation is a one-hot state out of `n`; action = state earns 1.
/// Episodes are `length` steps, ended by truncation (a time limit, as SB3's IdentityEnv).
#[derive(Clone, Debug)]
pub struct Identity {
    pub n: usize,
    pub length: usize,
    state: usize,
    t: usize,
}

impl Identity {
    pub fn new(n: usize, length: usize) -> Self {
        Identity {
            n: n.max(2),
            length: length.max(1),
            state: 0,
            t: 0,
        }
    }
    fn obs(&self) -> Vec<f32> {
        let mut o = vec![0.0; self.n];
        o[self.state] = 1.0;
        o
    }
}

impl ToyEnv for Identity {
    fn obs_dim(&self) -> usize {
        self.n
    }
    fn num_actions(&self) -> usize {
        self.n
    }
    fn reset(&mut self, rng: &mut ChaCha8Rng) -> Vec<f32> {
        self.state = rng.random_range(0..self.n);
        self.t = 0;
        self.obs()
    }
    fn step(&mut self, action: usize, rng: &mut ChaCha8Rng) -> (Vec<f32>, f32, bool, bool) {
        let reward = if action == self.state { 1.0 } else { 0.0 };
        self.state = rng.random_range(0..self.n);
        self.t += 1;
        (self.obs(), reward, false, self.t >= self.length)
    }
}

/// A never-terminating chain paying 1 per step, cut by a time limit after `length` steps.
/// With bootstrapping on truncation the value of its (constant) observation is 1/(1-γ).
#[derive(Clone, Debug)]
pub struct ConstantReward {
    pub length: usize,
    t: usize,
}

impl ConstantReward {
    pub fn new(length: usize) -> Self {
        ConstantReward {
            length: length.max(1),
            t: 0,
        }
    }
}

impl ToyEnv for ConstantReward {
    fn obs_dim(&self) -> usize {
        1
    }
    fn num_actions(&self) -> usize {
        2
    }
    fn reset(&mut self, _rng: &mut ChaCha8Rng) -> Vec<f32> {
        self.t = 0;
        vec![1.0]
    }
    fn step(&mut self, _action: usize, _rng: &mut ChaCha8Rng) -> (Vec<f32>, f32, bool, bool) {
        self.t += 1;
        (vec![1.0], 1.0, false, self.t >= self.length)
    }
}

/// `num_envs` copies of a [`ToyEnv`], each with its own RNG seeded from the reset seed,
/// reset automatically at episode end.
pub struct VecOf<E: ToyEnv> {
    envs: Vec<E>,
    rngs: Vec<ChaCha8Rng>,
    windows: Vec<ObsWindow>,
    window_len: usize,
}

impl<E: ToyEnv> VecOf<E> {
    pub fn new(env: E, num_envs: usize, window_len: usize) -> Self {
        let num_envs = num_envs.max(1);
        let window_len = window_len.max(1);
        VecOf {
            windows: vec![ObsWindow::new(window_len, env.obs_dim()); num_envs],
            rngs: (0..num_envs)
                .map(|i| ChaCha8Rng::seed_from_u64(i as u64))
                .collect(),
            envs: vec![env; num_envs],
            window_len,
        }
    }
}

impl<E: ToyEnv> VecEnvLike for VecOf<E> {
    fn num_envs(&self) -> usize {
        self.envs.len()
    }
    fn window_len(&self) -> usize {
        self.window_len
    }
    fn obs_dim(&self) -> usize {
        self.envs[0].obs_dim()
    }
    fn num_actions(&self) -> usize {
        self.envs[0].num_actions()
    }
    fn reset(&mut self, seed: u64) -> Result<Vec<f32>, String> {
        let mut out = Vec::new();
        for i in 0..self.envs.len() {
            self.rngs[i] = ChaCha8Rng::seed_from_u64(
                seed.wrapping_add((i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)),
            );
            let obs = self.envs[i].reset(&mut self.rngs[i]);
            self.windows[i].reset(&obs);
            out.extend_from_slice(self.windows[i].as_slice());
        }
        Ok(out)
    }
    fn step(&mut self, actions: &[usize]) -> Result<VecStep, String> {
        let n = self.envs.len();
        if actions.len() != n {
            return Err(format!("expected {n} actions, got {}", actions.len()));
        }
        let mut out = VecStep::default();
        for (i, &a) in actions.iter().enumerate() {
            if a >= self.envs[i].num_actions() {
                return Err(format!("action {a} out of range for env {i}"));
            }
            let (obs, r, term, trunc) = self.envs[i].step(a, &mut self.rngs[i]);
            self.windows[i].push(&obs);
            out.next_windows
                .extend_from_slice(self.windows[i].as_slice());
            if term || trunc {
                let first = self.envs[i].reset(&mut self.rngs[i]);
                self.windows[i].reset(&first);
            }
            out.windows.extend_from_slice(self.windows[i].as_slice());
            out.rewards.push(r);
            out.terminated.push(term);
            out.truncated.push(trunc);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memory_cue_rewards_only_the_last_action_and_auto_resets() {
        let mut env = VecOf::new(MemoryCue::new(3), 1, 5);
        let w = env.reset(3).unwrap();
        let cue = if w[12] == 1.0 { 0 } else { 1 };
        assert_eq!(w[12] + w[13], 1.0, "first window shows the cue: {w:?}");
        let s1 = env.step(&[0]).unwrap();
        assert_eq!((s1.rewards[0], s1.terminated[0]), (0.0, false));
        let s2 = env.step(&[0]).unwrap();
        assert_eq!(&s2.next_windows[12..15], &[0.0, 0.0, 1.0]);
        let s3 = env.step(&[cue]).unwrap();
        assert_eq!((s3.rewards[0], s3.terminated[0]), (1.0, true));
        // the acting window restarted: zeros then a new cue
        assert!(s3.windows[..12].iter().all(|&v| v == 0.0));
        assert!(env.step(&[5]).is_err());
    }

    #[test]
    fn constant_reward_truncates() {
        let mut env = VecOf::new(ConstantReward::new(2), 2, 1);
        env.reset(0).unwrap();
        assert!(!env.step(&[0, 1]).unwrap().truncated[0]);
        let s = env.step(&[0, 1]).unwrap();
        assert_eq!(s.truncated, vec![true, true]);
        assert_eq!(s.terminated, vec![false, false]);
    }
}
