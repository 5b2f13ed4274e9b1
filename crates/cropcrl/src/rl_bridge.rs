//! The bridge between the maize environment (`cropcrl-env`) and the learners
//! (`cropcrl-agents`), which know nothing of each other: [`AgentEnv`] presents a
//! `VecEnv<History<...>>` as the agents' [`VecEnvLike`], and [`SeasonOutcome`] keeps the
//! yield, N and leaching of each finished season for the per-episode CSV.
//!
//! Both crates lay a window out the same way: `k` frames of `d` values, oldest first,
//! zeros before the episode's first frame.

use cropcrl_agents::{VecEnvLike, VecStep};
use cropcrl_env::{Action, Env, EnvError, Info, LastEpisode, VecEnv};
use std::sync::{Arc, Mutex, MutexGuard};

/// What one finished season gave.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SeasonOutcome {
    pub yield_kg_ha: f64,
    pub n_applied_kg_ha: f64,
    pub n_leached_kg_ha: f64,
}

impl SeasonOutcome {
    /// The outcome in an episode's final info.
    pub fn of(info: &Info) -> Self {
        SeasonOutcome {
            yield_kg_ha: info.summary.yield_kg_ha,
            n_applied_kg_ha: info.summary.n_applied_kg_ha,
            n_leached_kg_ha: info.summary.leached_kg_ha,
        }
    }
}

/// The last season outcome of each env of an [`AgentEnv`], shared with a training callback.
#[derive(Clone, Debug)]
pub struct Outcomes(Arc<Mutex<Vec<SeasonOutcome>>>);

impl Outcomes {
    pub fn lock(&self) -> MutexGuard<'_, Vec<SeasonOutcome>> {
        // a panic elsewhere cannot leave these plain values half-written
        self.0.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// A vector of history-stacked envs as the agents see it. `outcomes()[i]` is the outcome of
/// the episode env `i` finished last (shared, so a training callback can read it while the
/// agent holds the env).
pub struct AgentEnv<E: Env + Clone> {
    vec: VecEnv<LastEpisode<E>>,
    window_len: usize,
    num_actions: usize,
    action_factors: Vec<usize>,
    outcomes: Outcomes,
    actions: Vec<Action>,
}

impl<E: Env + Clone> AgentEnv<E> {
    /// `num_envs` copies of `env`, whose observation is a stack of `window_len` frames and
    /// whose action space is discrete.
    pub fn new(env: E, num_envs: usize, window_len: usize) -> Result<Self, EnvError> {
        let (num_actions, action_factors) = match (
            env.action_space().discrete_n(),
            env.action_space().discrete_factors(),
        ) {
            (Some(n), Some(factors)) => (n as usize, factors),
            _ => {
                return Err(EnvError::Config {
                    name: "actions".into(),
                    message: "the agents need a discrete action space".into(),
                })
            }
        };
        let dim = env.observation_space().dim();
        if window_len == 0 || !dim.is_multiple_of(window_len) {
            return Err(EnvError::Config {
                name: "history".into(),
                message: format!("observation of {dim} values is not {window_len} frames"),
            });
        }
        Ok(AgentEnv {
            vec: VecEnv::new(LastEpisode::new(env), num_envs)?,
            window_len,
            num_actions,
            action_factors,
            outcomes: Outcomes(Arc::new(Mutex::new(vec![
                SeasonOutcome::default();
                num_envs
            ]))),
            actions: Vec::with_capacity(num_envs),
        })
    }

    pub fn outcomes(&self) -> Outcomes {
        self.outcomes.clone()
    }
}

impl<E: Env + Clone> VecEnvLike for AgentEnv<E> {
    fn num_envs(&self) -> usize {
        self.vec.num_envs()
    }
    fn window_len(&self) -> usize {
        self.window_len
    }
    fn obs_dim(&self) -> usize {
        self.vec.obs_dim() / self.window_len
    }
    fn num_actions(&self) -> usize {
        self.num_actions
    }
    fn action_factors(&self) -> Vec<usize> {
        self.action_factors.clone()
    }
    fn reset(&mut self, seed: u64) -> Result<Vec<f32>, String> {
        Ok(self.vec.reset(seed).map_err(|e| e.to_string())?.to_vec())
    }
    fn step(&mut self, actions: &[usize]) -> Result<VecStep, String> {
        self.actions.clear();
        self.actions
            .extend(actions.iter().map(|&a| Action::Discrete(a as u32)));
        let dim = self.vec.obs_dim();
        let step = self.vec.step(&self.actions).map_err(|e| e.to_string())?;
        let windows = step.obs.to_vec();
        let mut next_windows = windows.clone();
        let mut outcomes = self.outcomes.lock();
        for i in 0..step.rewards.len() {
            if step.terminated[i] || step.truncated[i] {
                // the learner's next window is the episode's last, not the reset's first
                next_windows[i * dim..(i + 1) * dim]
                    .copy_from_slice(&step.final_obs[i * dim..(i + 1) * dim]);
            }
        }
        let (rewards, terminated, truncated) = (
            step.rewards.iter().map(|&r| r as f32).collect(),
            step.terminated.to_vec(),
            step.truncated.to_vec(),
        );
        for (i, out) in outcomes.iter_mut().enumerate() {
            if terminated[i] || truncated[i] {
                *out = self
                    .vec
                    .env(i)
                    .last()
                    .map(SeasonOutcome::of)
                    .unwrap_or_default();
            }
        }
        Ok(VecStep {
            next_windows,
            windows,
            rewards,
            terminated,
            truncated,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cropcrl_env::toy::ToyBackend;
    use cropcrl_env::ActionSpace;
    use cropcrl_env::{CropEnv, EnvConfig, History, Task};
    use std::sync::Arc;

    fn toy_env() -> History<CropEnv<ToyBackend>> {
        let backend = ToyBackend {
            maturity_gdd: 300.0,
        };
        let env = CropEnv::new(Arc::new(Task::ames_wgen()), backend, &EnvConfig::default());
        History::new(env.unwrap(), 2).unwrap()
    }

    #[test]
    fn ended_episode_gives_its_final_window_to_learn_and_a_fresh_one_to_act() {
        let mut env = AgentEnv::new(toy_env(), 2, 2).unwrap();
        assert_eq!(env.window_len(), 2);
        assert_eq!(env.num_actions(), 21);
        let d = env.obs_dim();
        let first = env.reset(7).unwrap();
        assert_eq!(first.len(), 2 * 2 * d);
        assert!(
            first[..d].iter().all(|&v| v == 0.0),
            "zero padding at start"
        );
        let mut steps = 0u32;
        let ended = loop {
            let step = env.step(&[3, 0]).unwrap();
            steps += 1;
            assert!(steps < 400, "toy season never ended");
            let done = |i: usize| step.terminated[i] || step.truncated[i];
            for i in 0..2 {
                let (a, b) = (i * 2 * d, (i + 1) * 2 * d);
                if done(i) {
                    assert_ne!(step.next_windows[a..b], step.windows[a..b]);
                    // the acting window starts a new episode: older frame is padding
                    assert!(step.windows[a..a + d].iter().all(|&v| v == 0.0));
                } else {
                    assert_eq!(step.next_windows[a..b], step.windows[a..b]);
                }
            }
            if done(0) {
                break step;
            }
        };
        assert!(ended.rewards.iter().all(|r| r.is_finite()));
        let outcome = env.outcomes().lock()[0];
        assert_eq!(outcome.n_applied_kg_ha, 30.0 * steps as f64);
        assert!(outcome.yield_kg_ha >= 0.0 && outcome.n_leached_kg_ha >= 0.0);
    }

    #[test]
    fn continuous_actions_are_refused() {
        let env = CropEnv::new(
            Arc::new(Task::ames_wgen()),
            ToyBackend::default(),
            &EnvConfig {
                action: ActionSpace::continuous(),
                ..EnvConfig::default()
            },
        )
        .unwrap();
        let err = AgentEnv::new(History::new(env, 5).unwrap(), 1, 5)
            .err()
            .unwrap();
        assert!(err.to_string().contains("discrete"), "{err}");
    }
}
