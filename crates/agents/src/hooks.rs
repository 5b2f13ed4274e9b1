//! Extension points of the agents' updates, for continual-learning strategies that live
//! outside this crate (EWC, rehearsal, ...): a hook can add a gradient to the loss
//! gradient just before the optimiser step, and (DQN) compose the mini-batch itself.
//! Without a hook the agents behave exactly as before.

use rand_chacha::ChaCha8Rng;

use crate::error::Result;
use crate::params::ParamSet;
use crate::replay::{ReplayBatch, ReplayBuffer};

/// Called by [`crate::DqnAgent`] and [`crate::PpoAgent`] inside every gradient update.
pub trait UpdateHook: Send {
    /// Adds to `grads` (one flat vector per parameter, in the order of `sets`, as the
    /// optimiser steps them: DQN `[online]`, PPO `[actor, critic]`) the gradient of an extra
    /// loss term, before gradient clipping and the optimiser step. Returns that term's value.
    fn add_gradients(&mut self, sets: &[&ParamSet], grads: &mut [Vec<f32>]) -> Result<f64>;

    /// DQN: draws the mini-batch of `batch` transitions instead of `replay.sample` (the
    /// agent's replay holds the current task's data). `None` = the agent samples as usual.
    fn sample_batch(
        &mut self,
        _replay: &ReplayBuffer,
        _batch: usize,
        _rng: &mut ChaCha8Rng,
    ) -> Option<Result<ReplayBatch>> {
        None
    }
}
