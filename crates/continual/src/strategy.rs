//! Continual-learning strategies as plugins of the agents' updates (in the spirit of
//! Avalanche's strategy plugins): a strategy may add a loss gradient before every
//! optimiser step, compose the DQN mini-batch, and consolidate what it needs after each
//! task (Fisher information, a frozen memory pool). The task-sequence runner calls the
//! task hooks; the agents call the update hooks through [`Plugins::hook`].
//! A new strategy (SI, LwF, ...) is one new file implementing [`Strategy`].

use std::path::Path;
use std::sync::{Arc, Mutex, MutexGuard};

use cropcrl_agents::replay::{ReplayBatch, ReplayBuffer};
use cropcrl_agents::{DqnAgent, ParamSet, PpoAgent, UpdateHook};
use rand_chacha::ChaCha8Rng;

use crate::error::Result;

/// The agent a strategy consolidates after a task.
pub enum AgentMut<'a> {
    Dqn(&'a mut DqnAgent),
    Ppo(&'a mut PpoAgent),
}

/// One continual-learning strategy.
pub trait Strategy: Send {
    /// Short name, also the name of its folder in a checkpoint.
    fn name(&self) -> &'static str;

    /// Adds the gradient of the strategy's extra loss term to `grads` (see
    /// [`UpdateHook::add_gradients`]); returns the term's value.
    fn add_gradients(&mut self, _sets: &[&ParamSet], _grads: &mut [Vec<f32>]) -> Result<f64> {
        Ok(0.0)
    }

    /// DQN: composes the mini-batch instead of the agent (`None` = the agent samples).
    fn sample_batch(
        &mut self,
        _replay: &ReplayBuffer,
        _batch: usize,
        _rng: &mut ChaCha8Rng,
    ) -> Option<Result<ReplayBatch>> {
        None
    }

    /// How many transitions of a finished task [`Strategy::after_task`] wants (0 = none).
    fn samples_wanted(&self) -> usize {
        0
    }

    /// After training task `task`: consolidate. `samples` are transitions of that task
    /// (the DQN's latest replay transitions, or a rollout of the PPO policy).
    fn after_task(&mut self, agent: AgentMut<'_>, task: usize, samples: &ReplayBatch)
        -> Result<()>;

    /// Writes the strategy's state into `dir` (a folder of its own).
    fn save(&self, dir: &Path) -> Result<()>;

    /// Restores what [`Strategy::save`] wrote.
    fn load(&mut self, dir: &Path) -> Result<()>;
}

/// The strategies of a run, shared between the runner and the agent's update hook.
#[derive(Clone)]
pub struct Plugins(Arc<Mutex<Vec<Box<dyn Strategy>>>>);

impl Plugins {
    pub fn new(strategies: Vec<Box<dyn Strategy>>) -> Self {
        Plugins(Arc::new(Mutex::new(strategies)))
    }

    pub fn lock(&self) -> MutexGuard<'_, Vec<Box<dyn Strategy>>> {
        // a panic elsewhere cannot leave the strategies' plain data half-updated in a way
        // that matters more than the panic itself
        self.0.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The hook to install on an agent (`None` when there is no strategy).
    pub fn hook(&self) -> Option<Box<dyn UpdateHook>> {
        if self.lock().is_empty() {
            None
        } else {
            Some(Box::new(self.clone()))
        }
    }

    pub fn names(&self) -> Vec<&'static str> {
        self.lock().iter().map(|s| s.name()).collect()
    }

    pub fn samples_wanted(&self) -> usize {
        self.lock()
            .iter()
            .map(|s| s.samples_wanted())
            .max()
            .unwrap_or(0)
    }

    /// Saves each strategy into `dir/<name>/`.
    pub fn save(&self, dir: &Path) -> Result<()> {
        for s in self.lock().iter() {
            let sub = dir.join(s.name());
            crate::store::create_dir(&sub)?;
            s.save(&sub)?;
        }
        Ok(())
    }

    pub fn load(&self, dir: &Path) -> Result<()> {
        for s in self.lock().iter_mut() {
            let sub = dir.join(s.name());
            s.load(&sub)?;
        }
        Ok(())
    }
}

fn agent_error(e: crate::error::ContinualError) -> cropcrl_agents::AgentError {
    match e {
        crate::error::ContinualError::Agent(a) => a,
        other => cropcrl_agents::AgentError::Env(other.to_string()),
    }
}

impl UpdateHook for Plugins {
    fn add_gradients(
        &mut self,
        sets: &[&ParamSet],
        grads: &mut [Vec<f32>],
    ) -> cropcrl_agents::Result<f64> {
        let mut total = 0.0;
        for s in self.lock().iter_mut() {
            total += s.add_gradients(sets, grads).map_err(agent_error)?;
        }
        Ok(total)
    }

    fn sample_batch(
        &mut self,
        replay: &ReplayBuffer,
        batch: usize,
        rng: &mut ChaCha8Rng,
    ) -> Option<cropcrl_agents::Result<ReplayBatch>> {
        for s in self.lock().iter_mut() {
            if let Some(b) = s.sample_batch(replay, batch, rng) {
                return Some(b.map_err(agent_error));
            }
        }
        None
    }
}
