//! Rehearsal (experience replay across tasks, CRL-RQ of the paper): after a task, its last
//! M transitions are frozen into a memory pool (M = 75 000 in the paper); the next task
//! fills a fresh FIFO pool of the same size (the agent's replay); every update batch is
//! drawn equally from all non-empty pools (the remainder of the division from the current
//! one), uniformly with replacement within each.
//!
//! Rehearsal is DQN-only here: PPO learns on-policy from its latest rollout, and replaying
//! old transitions would need importance weights or a behaviour-cloning term that the
//! paper does not use (its PPO variant is CRL-EP, PPO + EWC).

use std::path::Path;

use cropcrl_agents::replay::{ReplayBatch, ReplayBuffer};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{ContinualError, Result};
use crate::pool_store;
use crate::strategy::{AgentMut, Strategy};

fn default_pool() -> usize {
    75_000
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RehearsalConfig {
    /// Transitions per memory pool, M (default 75 000, the paper's).
    #[serde(default = "default_pool")]
    pub pool_size: usize,
    /// Weight of the conservative term on the old pools' rows (0 = none, the paper's
    /// rehearsal; older configs have no such key).
    #[serde(default)]
    pub conservative_alpha: f64,
}

impl Default for RehearsalConfig {
    fn default() -> Self {
        RehearsalConfig {
            pool_size: default_pool(),
            conservative_alpha: 0.0,
        }
    }
}

pub struct Rehearsal {
    cfg: RehearsalConfig,
    pools: Vec<ReplayBuffer>,
}

/// The strategy's settings file beside its pools.
const SETTINGS_FILE: &str = "rehearsal.json";

impl RehearsalConfig {
    pub fn validate(&self) -> Result<()> {
        if self.pool_size == 0 {
            return Err(ContinualError::config(
                "memory pool size",
                "must be at least 1",
            ));
        }
        if !(self.conservative_alpha >= 0.0 && self.conservative_alpha.is_finite()) {
            return Err(ContinualError::config(
                "rehearsal conservative alpha",
                format!(
                    "must be a finite number >= 0, got {}",
                    self.conservative_alpha
                ),
            ));
        }
        Ok(())
    }
}

impl Rehearsal {
    pub fn new(cfg: RehearsalConfig) -> Result<Self> {
        cfg.validate()?;
        Ok(Rehearsal {
            cfg,
            pools: Vec::new(),
        })
    }

    /// The frozen pools of the finished tasks, oldest first.
    pub fn pools(&self) -> &[ReplayBuffer] {
        &self.pools
    }
}

/// A buffer holding exactly the transitions of `batch`.
fn freeze(batch: &ReplayBatch, window: usize) -> Result<ReplayBuffer> {
    let n = batch.actions.len();
    let mut pool = ReplayBuffer::new(n.max(1), window)?;
    for i in 0..n {
        pool.push(
            &batch.windows[i * window..(i + 1) * window],
            batch.actions[i] as usize,
            batch.rewards[i],
            &batch.next_windows[i * window..(i + 1) * window],
            batch.terminated[i] > 0.5,
        )?;
    }
    Ok(pool)
}

fn append(out: &mut ReplayBatch, part: ReplayBatch) {
    out.windows.extend(part.windows);
    out.next_windows.extend(part.next_windows);
    out.actions.extend(part.actions);
    out.rewards.extend(part.rewards);
    out.terminated.extend(part.terminated);
}

impl Strategy for Rehearsal {
    fn name(&self) -> &'static str {
        "rehearsal"
    }

    fn sample_batch(
        &mut self,
        replay: &ReplayBuffer,
        batch: usize,
        rng: &mut ChaCha8Rng,
    ) -> Option<Result<ReplayBatch>> {
        if self.pools.is_empty() {
            return None;
        }
        let mut pools: Vec<&ReplayBuffer> = vec![replay];
        pools.extend(self.pools.iter());
        pools.retain(|p| !p.is_empty());
        let share = batch / pools.len();
        let mut out = ReplayBatch::default();
        for (k, pool) in pools.iter().enumerate() {
            let count = if k == 0 {
                batch - share * (pools.len() - 1)
            } else {
                share
            };
            match pool.sample(count, rng) {
                Ok(part) => append(&mut out, part),
                Err(e) => return Some(Err(e.into())),
            }
            if self.cfg.conservative_alpha > 0.0 {
                // pool 0 is the current task's
                let alpha = if k > 0 {
                    self.cfg.conservative_alpha as f32
                } else {
                    0.0
                };
                out.conservative.resize(out.actions.len(), alpha);
            }
        }
        Some(Ok(out))
    }

    fn after_task(
        &mut self,
        agent: AgentMut<'_>,
        _task: usize,
        _samples: &ReplayBatch,
    ) -> Result<()> {
        let AgentMut::Dqn(agent) = agent else {
            return Err(ContinualError::config(
                "rehearsal",
                "rehearsal is for DQN (crl-rq); PPO's continual method is EWC (crl-ep)",
            ));
        };
        let window = agent.config().net.window_size();
        let latest = agent.replay().latest(self.cfg.pool_size);
        self.pools.push(freeze(&latest, window)?);
        agent.replace_replay(ReplayBuffer::new(self.cfg.pool_size, window)?);
        Ok(())
    }

    fn save(&self, dir: &Path) -> Result<()> {
        pool_store::save_pools(dir, SETTINGS_FILE, &self.cfg, &self.pools, |pool| {
            Ok(pool.state_tensors()?)
        })
    }

    fn load(&mut self, dir: &Path) -> Result<()> {
        self.pools =
            pool_store::load_pools::<RehearsalConfig, _>(dir, SETTINGS_FILE, |map, path| {
                Ok(ReplayBuffer::from_state(map, path)?)
            })?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// A pool of `n` transitions of window 1 whose action is `action`.
    fn pool(n: usize, action: usize) -> ReplayBuffer {
        let mut p = ReplayBuffer::new(n, 1).unwrap();
        for _ in 0..n {
            p.push(&[0.0], action, 0.0, &[0.0], false).unwrap();
        }
        p
    }

    #[test]
    fn batches_mix_pools_equally_and_weight_only_the_old_rows() {
        let batch_of = |alpha: f64| {
            let mut r = Rehearsal::new(RehearsalConfig {
                pool_size: 10,
                conservative_alpha: alpha,
            })
            .unwrap();
            r.pools = vec![pool(10, 1), pool(10, 2)];
            let mut rng = ChaCha8Rng::seed_from_u64(3);
            r.sample_batch(&pool(10, 0), 8, &mut rng).unwrap().unwrap()
        };
        // 8 rows from 3 pools: 2 + 2 from the old ones, the remainder from the current one
        let plain = batch_of(0.0);
        assert_eq!(plain.actions, [0, 0, 0, 0, 1, 1, 2, 2]);
        assert!(plain.conservative.is_empty(), "the paper's rehearsal");
        let weighted = batch_of(0.5);
        assert_eq!(weighted.actions, plain.actions);
        assert_eq!(
            weighted.conservative,
            [0.0, 0.0, 0.0, 0.0, 0.5, 0.5, 0.5, 0.5]
        );
        let bad = Rehearsal::new(RehearsalConfig {
            pool_size: 10,
            conservative_alpha: -1.0,
        });
        assert!(bad.is_err());
    }
}
