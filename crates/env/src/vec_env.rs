//! N environments stepped together (rayon), with automatic reset, returning batched arrays
//! (`obs` is `[n, dim]` row-major), so an agent acts on all N in one forward pass.
//!
//! Auto-reset (Gymnasium's "same-step" mode): when env `i` ends, its final observation is
//! kept in `final_obs[i]`, and `obs[i]` is already the first observation of its next
//! episode. Episode `e` of env `i` uses seed [`episode_seed`]`(base_seed, i, e)`, so a
//! vectorized run is reproducible and equals N single envs reset with those seeds.

use crate::action::{Action, ActionSpace};
use crate::env::{Env, StepCore};
use crate::error::EnvError;
use crate::observation::ObservationSpace;
use rayon::prelude::*;

/// Seed of episode `episode` of env `index` in a vector env reset with `base_seed`
/// (SplitMix64 mixing: distinct, well spread, identical on every machine).
pub fn episode_seed(base_seed: u64, index: usize, episode: u64) -> u64 {
    let mix = |mut z: u64| {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    mix(mix(base_seed ^ mix(index as u64)) ^ episode.wrapping_mul(0xD1B5_4A32_D192_ED03))
}

/// One vector step's results (views into the vector env's buffers).
pub struct VecStep<'a> {
    /// `[n, dim]`: next observation of each env (first of a new episode where one ended).
    pub obs: &'a [f32],
    pub rewards: &'a [f64],
    pub terminated: &'a [bool],
    pub truncated: &'a [bool],
    /// `[n, dim]`: final observation of the episodes that ended this step (else stale).
    pub final_obs: &'a [f32],
}

/// Envs stepped in parallel.
pub struct VecEnv<E: Env + Clone> {
    envs: Vec<Slot<E>>,
    dim: usize,
    base_seed: u64,
    obs: Vec<f32>,
    final_obs: Vec<f32>,
    rewards: Vec<f64>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    /// Envs per rayon task (a few, so that scheduling costs little against the steps).
    min_chunk: usize,
}

#[derive(Clone)]
struct Slot<E> {
    env: E,
    episodes: u64,
    ready: bool,
}

impl<E: Env + Clone> VecEnv<E> {
    /// `n` copies of `env`.
    pub fn new(env: E, n: usize) -> Result<Self, EnvError> {
        if n == 0 {
            return Err(EnvError::Config {
                name: "num_envs".into(),
                message: "must be at least 1".into(),
            });
        }
        let dim = env.observation_space().dim();
        Ok(VecEnv {
            envs: vec![
                Slot {
                    env,
                    episodes: 0,
                    ready: false,
                };
                n
            ],
            dim,
            base_seed: 0,
            obs: vec![0.0; n * dim],
            final_obs: vec![0.0; n * dim],
            rewards: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            min_chunk: 16,
        })
    }

    /// Whether all envs fit in one rayon task: then they are stepped on the calling thread,
    /// which saves handing one task to the pool and waiting for it at every step.
    fn sequential(&self) -> bool {
        self.envs.len() <= self.min_chunk
    }

    pub fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// Observation length of one env.
    pub fn obs_dim(&self) -> usize {
        self.dim
    }

    /// The observation space of one env (each row of `obs`).
    pub fn observation_space(&self) -> &ObservationSpace {
        self.envs[0].env.observation_space()
    }

    /// The action space of each env.
    pub fn action_space(&self) -> &ActionSpace {
        self.envs[0].env.action_space()
    }

    pub fn env(&self, i: usize) -> &E {
        &self.envs[i].env
    }

    /// The results of the last [`VecEnv::step`] (zeros before the first), to read them after
    /// the borrow of `step`'s own return has ended.
    pub fn last_step(&self) -> VecStep<'_> {
        VecStep {
            obs: &self.obs,
            rewards: &self.rewards,
            terminated: &self.terminated,
            truncated: &self.truncated,
            final_obs: &self.final_obs,
        }
    }

    /// Episodes started so far by env `i`.
    pub fn episodes_started(&self, i: usize) -> u64 {
        self.envs[i].episodes
    }

    /// Reset every env (env `i` gets seed `episode_seed(base_seed, i, 0)`); returns `[n, dim]`.
    pub fn reset(&mut self, base_seed: u64) -> Result<&[f32], EnvError> {
        self.base_seed = base_seed;
        let dim = self.dim;
        let min = self.min_chunk;
        let reset = |(i, (slot, obs)): (usize, (&mut Slot<E>, &mut [f32]))| {
            slot.episodes = 0;
            slot.env.reset_into(episode_seed(base_seed, i, 0), obs)?;
            slot.episodes = 1;
            slot.ready = true;
            Ok(())
        };
        if self.sequential() {
            self.envs
                .iter_mut()
                .zip(self.obs.chunks_mut(dim))
                .enumerate()
                .try_for_each(reset)?;
        } else {
            self.envs
                .par_iter_mut()
                .zip(self.obs.par_chunks_mut(dim))
                .enumerate()
                .with_min_len(min)
                .try_for_each(reset)?;
        }
        Ok(&self.obs)
    }

    /// Step env `i` with `actions[i]`; ended envs are reset at once.
    pub fn step(&mut self, actions: &[Action]) -> Result<VecStep<'_>, EnvError> {
        self.step_reading(actions, &mut vec![(); actions.len()], |_| Ok(()))
    }

    /// [`VecEnv::step`], then `read` of each env (after its reset where its episode ended)
    /// into `out[i]`, on the thread that stepped it, while its state is in that core's cache
    /// (a serial read of every env afterwards misses the cache once per env).
    pub fn step_reading<T: Send>(
        &mut self,
        actions: &[Action],
        out: &mut [T],
        read: impl Fn(&E) -> Result<T, EnvError> + Sync,
    ) -> Result<VecStep<'_>, EnvError> {
        if actions.len() != self.envs.len() {
            return Err(EnvError::ActionCount {
                got: actions.len(),
                want: self.envs.len(),
            });
        }
        if out.len() != self.envs.len() {
            return Err(EnvError::Config {
                name: "out".into(),
                message: format!("{} slots for {} envs", out.len(), self.envs.len()),
            });
        }
        let dim = self.dim;
        let base = self.base_seed;
        let min = self.min_chunk;
        type Item<'a, E, T> = (
            usize,
            (
                (
                    (
                        (
                            (
                                ((&'a mut Slot<E>, &'a mut [f32]), &'a mut [f32]),
                                &'a mut f64,
                            ),
                            &'a mut bool,
                        ),
                        &'a mut bool,
                    ),
                    &'a Action,
                ),
                &'a mut T,
            ),
        );
        let step_one = |(i, (((((((slot, obs), fin), r), term), trunc), a), o)): Item<'_, E, T>| {
            if !slot.ready {
                return Err(EnvError::NotReset);
            }
            let core: StepCore = slot.env.step_into(*a, obs)?;
            *r = core.reward;
            *term = core.terminated;
            *trunc = core.truncated;
            if core.done() {
                fin.copy_from_slice(obs);
                let seed = episode_seed(base, i, slot.episodes);
                slot.env.reset_into(seed, obs)?;
                slot.episodes += 1;
            }
            *o = read(&slot.env)?;
            Ok(())
        };
        if self.sequential() {
            self.envs
                .iter_mut()
                .zip(self.obs.chunks_mut(dim))
                .zip(self.final_obs.chunks_mut(dim))
                .zip(self.rewards.iter_mut())
                .zip(self.terminated.iter_mut())
                .zip(self.truncated.iter_mut())
                .zip(actions.iter())
                .zip(out.iter_mut())
                .enumerate()
                .try_for_each(step_one)?;
        } else {
            self.envs
                .par_iter_mut()
                .zip(self.obs.par_chunks_mut(dim))
                .zip(self.final_obs.par_chunks_mut(dim))
                .zip(self.rewards.par_iter_mut())
                .zip(self.terminated.par_iter_mut())
                .zip(self.truncated.par_iter_mut())
                .zip(actions.par_iter())
                .zip(out.par_iter_mut())
                .enumerate()
                .with_min_len(min)
                .try_for_each(step_one)?;
        }
        Ok(self.last_step())
    }
}
