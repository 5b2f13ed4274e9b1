//! The environment interface agents train on: a vector of discrete-action environments that
//! hand out observation windows. Any simulator (the maize env, toy tasks) implements it.

/// Result of one vector step; all vectors have one entry (or one window) per environment.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VecStep {
    /// The windows the actions led to (`[num_envs * window_len * obs_dim]`): the learner's
    /// next observation, also for the final step of an episode.
    pub next_windows: Vec<f32>,
    /// The windows to act on next: equal to `next_windows`, except for environments whose
    /// episode just ended, which were reset and show their first window.
    pub windows: Vec<f32>,
    pub rewards: Vec<f32>,
    /// The episode ended in a terminal state: no bootstrap.
    pub terminated: Vec<bool>,
    /// The episode was cut (time limit): bootstrap from `next_windows`.
    pub truncated: Vec<bool>,
}

/// A vectorized environment with `Discrete(num_actions)` actions. Environments reset
/// themselves when an episode ends; their reset seeds must follow from the seed given to
/// [`VecEnvLike::reset`], so a run is reproducible.
pub trait VecEnvLike {
    fn num_envs(&self) -> usize;
    fn window_len(&self) -> usize;
    fn obs_dim(&self) -> usize;
    fn num_actions(&self) -> usize;
    /// The independent choices an action combines, most significant first (`a = i0 * f1 +
    /// i1` for two), each with its index 0 the "do nothing" choice; one factor by default.
    fn action_factors(&self) -> Vec<usize> {
        vec![self.num_actions()]
    }
    /// Resets every environment; returns the first windows `[num_envs * window_len * obs_dim]`.
    fn reset(&mut self, seed: u64) -> Result<Vec<f32>, String>;
    /// Applies one action per environment.
    fn step(&mut self, actions: &[usize]) -> Result<VecStep, String>;
    /// Scalars in one window.
    fn window_size(&self) -> usize {
        self.window_len() * self.obs_dim()
    }
}

/// Keeps the last `window_len` observations of one episode, zero-padded at its start
/// (the window the paper's GRU sees).
#[derive(Clone, Debug)]
pub struct ObsWindow {
    window_len: usize,
    obs_dim: usize,
    data: Vec<f32>,
}

impl ObsWindow {
    pub fn new(window_len: usize, obs_dim: usize) -> Self {
        ObsWindow {
            window_len,
            obs_dim,
            data: vec![0.0; window_len * obs_dim],
        }
    }

    /// Starts an episode with its first observation (earlier slots are zeros).
    pub fn reset(&mut self, first_obs: &[f32]) {
        self.data.fill(0.0);
        self.push(first_obs);
    }

    /// Appends an observation, dropping the oldest.
    pub fn push(&mut self, obs: &[f32]) {
        assert_eq!(obs.len(), self.obs_dim, "observation size");
        self.data.copy_within(self.obs_dim.., 0);
        let start = (self.window_len - 1) * self.obs_dim;
        self.data[start..].copy_from_slice(obs);
    }

    /// Oldest first, `[window_len * obs_dim]`.
    pub fn as_slice(&self) -> &[f32] {
        &self.data
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_shifts_and_pads_with_zeros() {
        let mut w = ObsWindow::new(3, 2);
        w.reset(&[1.0, 2.0]);
        assert_eq!(w.as_slice(), &[0.0, 0.0, 0.0, 0.0, 1.0, 2.0]);
        w.push(&[3.0, 4.0]);
        w.push(&[5.0, 6.0]);
        w.push(&[7.0, 8.0]);
        assert_eq!(w.as_slice(), &[3.0, 4.0, 5.0, 6.0, 7.0, 8.0]);
        w.reset(&[9.0, 9.0]);
        assert_eq!(w.as_slice(), &[0.0, 0.0, 0.0, 0.0, 9.0, 9.0]);
    }
}
