//! Policy distillation on the old tasks' states (CRL-DQ, beyond the paper): after a task,
//! the observation windows of its last M transitions are frozen together with the Q-values
//! the policy of that moment gives them (the teacher). Every later update adds to the TD
//! loss of the current task a regression of the network's Q-values onto the teacher's on a
//! mini-batch of those windows (policy distillation, Rusu et al. 2016; the behaviour
//! cloning of old experience in CLEAR, Rolnick et al. 2019).
//!
//! Unlike rehearsal, the old transitions get no TD update: their greedy targets would be
//! bootstrapped by the current network on actions the old data rarely holds
//! (extrapolation error, Fujimoto et al. 2019), which is how rehearsal lets doses run away
//! on the old task. The teacher's values are fixed, so the old task's greedy policy is kept
//! where its own policy went, however the current task pulls. DQN only.

use std::collections::HashMap;
use std::path::Path;

use candle_core::{Device, Tensor};
use cropcrl_agents::replay::{DistillBatch, DistillLoss, ReplayBatch, ReplayBuffer};
use cropcrl_agents::DqnAgent;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{ContinualError, Result};
use crate::pool_store;
use crate::store;
use crate::strategy::{AgentMut, Strategy};

fn default_pool() -> usize {
    75_000
}

fn default_weight() -> f64 {
    0.3
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DistillationConfig {
    /// States kept per finished task, M (default 75 000, rehearsal's pool size).
    #[serde(default = "default_pool")]
    pub pool_size: usize,
    /// Weight of the distillation term beside the TD loss (default 0.3: docs/demo.md).
    #[serde(default = "default_weight")]
    pub weight: f64,
    /// What is matched: the Q-values (`mse`) or their ranking (`kl`, with a temperature).
    #[serde(default)]
    pub loss: DistillLoss,
}

impl Default for DistillationConfig {
    fn default() -> Self {
        DistillationConfig {
            pool_size: default_pool(),
            weight: default_weight(),
            loss: DistillLoss::default(),
        }
    }
}

impl DistillationConfig {
    pub fn validate(&self) -> Result<()> {
        if self.pool_size == 0 {
            return Err(ContinualError::config(
                "distillation memory size",
                "must be at least 1",
            ));
        }
        if !(self.weight > 0.0 && self.weight.is_finite()) {
            return Err(ContinualError::config(
                "distillation weight",
                format!("must be a finite number > 0, got {}", self.weight),
            ));
        }
        if let DistillLoss::Kl { temperature } = self.loss {
            if !(temperature > 0.0 && temperature.is_finite()) {
                return Err(ContinualError::config(
                    "distillation temperature",
                    format!("must be a finite number > 0, got {temperature}"),
                ));
            }
        }
        Ok(())
    }
}

/// The frozen states of one finished task and the teacher's Q-values on them.
#[derive(Clone, Debug, PartialEq)]
pub struct TeacherPool {
    /// `[rows, window]`.
    pub windows: Vec<f32>,
    /// `[rows, actions]`.
    pub teacher_q: Vec<f32>,
    pub window: usize,
    pub actions: usize,
}

impl TeacherPool {
    pub fn rows(&self) -> usize {
        self.teacher_q.len() / self.actions.max(1)
    }

    /// The pool as the tensors of its file: `windows` `[rows, window]` and `teacher_q`
    /// `[rows, actions]`.
    fn tensors(&self) -> Result<HashMap<String, Tensor>> {
        let (dev, rows) = (Device::Cpu, self.rows());
        Ok(HashMap::from([
            (
                "windows".to_string(),
                Tensor::from_slice(&self.windows, (rows, self.window), &dev)?,
            ),
            (
                "teacher_q".to_string(),
                Tensor::from_slice(&self.teacher_q, (rows, self.actions), &dev)?,
            ),
        ]))
    }

    /// A pool from the tensors of [`TeacherPool::tensors`], read from `path`.
    fn from_tensors(map: &HashMap<String, Tensor>, path: &Path) -> Result<TeacherPool> {
        let dims = |key: &str| -> Result<(usize, usize)> {
            let t = map
                .get(key)
                .ok_or_else(|| ContinualError::file(path, format!("tensor {key} missing")))?;
            Ok(t.dims2()?)
        };
        let ((rows, window), (q_rows, actions)) = (dims("windows")?, dims("teacher_q")?);
        if rows != q_rows || rows == 0 {
            return Err(ContinualError::file(
                path,
                format!("{rows} windows for {q_rows} rows of teacher Q-values"),
            ));
        }
        Ok(TeacherPool {
            windows: store::take_vector(map, "windows", path)?,
            teacher_q: store::take_vector(map, "teacher_q", path)?,
            window,
            actions,
        })
    }

    /// `count` rows drawn uniformly with replacement, appended to `out`.
    fn sample_into(&self, count: usize, rng: &mut ChaCha8Rng, out: &mut DistillBatch) {
        let (w, a) = (self.window, self.actions);
        for _ in 0..count {
            let i = rng.random_range(0..self.rows());
            out.windows
                .extend_from_slice(&self.windows[i * w..(i + 1) * w]);
            out.teacher_q
                .extend_from_slice(&self.teacher_q[i * a..(i + 1) * a]);
        }
    }

    /// Share of the rows whose greedy action under `q` (`[rows, actions]`) is the teacher's.
    pub fn agreement(&self, q: &[f32]) -> f64 {
        let a = self.actions;
        let rows = self.rows();
        if rows == 0 || q.len() != self.teacher_q.len() {
            return 0.0;
        }
        let same = (0..rows)
            .filter(|&i| {
                argmax(&q[i * a..(i + 1) * a]) == argmax(&self.teacher_q[i * a..(i + 1) * a])
            })
            .count();
        same as f64 / rows as f64
    }
}

fn argmax(row: &[f32]) -> usize {
    row.iter()
        .enumerate()
        .fold((0, f32::NEG_INFINITY), |best, (i, &v)| {
            if v > best.1 {
                (i, v)
            } else {
                best
            }
        })
        .0
}

pub struct Distillation {
    cfg: DistillationConfig,
    pools: Vec<TeacherPool>,
}

/// The strategy's settings file beside its pools.
const SETTINGS_FILE: &str = "distillation.json";

/// Q-values of `windows` (`rows` of them) under the agent's online network, in chunks.
fn teacher_values(agent: &DqnAgent, windows: &[f32], rows: usize) -> Result<Vec<f32>> {
    const CHUNK: usize = 4096;
    let w = agent.config().net.window_size();
    let mut q = Vec::with_capacity(rows * agent.config().net.outputs);
    for start in (0..rows).step_by(CHUNK) {
        let n = CHUNK.min(rows - start);
        q.extend(agent.q_values(&windows[start * w..(start + n) * w], n)?);
    }
    Ok(q)
}

impl Distillation {
    pub fn new(cfg: DistillationConfig) -> Result<Self> {
        cfg.validate()?;
        Ok(Distillation {
            cfg,
            pools: Vec::new(),
        })
    }

    /// The frozen pools of the finished tasks, oldest first.
    pub fn pools(&self) -> &[TeacherPool] {
        &self.pools
    }

    /// Freezes the latest states of the agent's replay with the agent's Q-values on them.
    pub fn freeze(&mut self, agent: &DqnAgent) -> Result<()> {
        let latest = agent.replay().latest(self.cfg.pool_size);
        let rows = latest.actions.len();
        if rows == 0 {
            return Err(ContinualError::config(
                "distillation",
                "the finished task left no transition in the replay to distil",
            ));
        }
        let teacher_q = teacher_values(agent, &latest.windows, rows)?;
        self.pools.push(TeacherPool {
            windows: latest.windows,
            teacher_q,
            window: agent.config().net.window_size(),
            actions: agent.config().net.outputs,
        });
        Ok(())
    }
}

impl Strategy for Distillation {
    fn name(&self) -> &'static str {
        "distillation"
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
        let mut out = match replay.sample(batch, rng) {
            Ok(b) => b,
            Err(e) => return Some(Err(e.into())),
        };
        // as many distilled rows as TD rows, shared equally by the old tasks
        let mut distill = DistillBatch {
            weight: self.cfg.weight as f32,
            loss: self.cfg.loss,
            ..Default::default()
        };
        let share = batch / self.pools.len();
        for (k, pool) in self.pools.iter().enumerate() {
            let count = if k == 0 {
                batch - share * (self.pools.len() - 1)
            } else {
                share
            };
            pool.sample_into(count, rng, &mut distill);
        }
        out.distill = Some(distill);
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
                "distillation",
                "distillation is for DQN (crl-dq); PPO's continual method is EWC (crl-ep)",
            ));
        };
        self.freeze(agent)
    }

    fn save(&self, dir: &Path) -> Result<()> {
        pool_store::save_pools(
            dir,
            SETTINGS_FILE,
            &self.cfg,
            &self.pools,
            TeacherPool::tensors,
        )
    }

    fn load(&mut self, dir: &Path) -> Result<()> {
        self.pools = pool_store::load_pools::<DistillationConfig, _>(
            dir,
            SETTINGS_FILE,
            TeacherPool::from_tensors,
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn pool(rows: usize, value: f32) -> TeacherPool {
        TeacherPool {
            windows: vec![value; rows * 2],
            teacher_q: (0..rows * 3).map(|i| (i % 3) as f32 + value).collect(),
            window: 2,
            actions: 3,
        }
    }

    #[test]
    fn batches_carry_as_many_distilled_rows_as_td_rows_from_every_old_task() {
        let mut d = Distillation::new(DistillationConfig {
            pool_size: 10,
            weight: 0.5,
            loss: DistillLoss::Kl { temperature: 0.1 },
        })
        .unwrap();
        let mut replay = ReplayBuffer::new(10, 2).unwrap();
        replay
            .push(&[9.0, 9.0], 1, 0.0, &[9.0, 9.0], false)
            .unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        assert!(
            d.sample_batch(&replay, 5, &mut rng).is_none(),
            "no old task yet"
        );
        d.pools = vec![pool(4, 1.0), pool(4, 2.0)];
        let b = d.sample_batch(&replay, 5, &mut rng).unwrap().unwrap();
        assert_eq!(b.actions, [1; 5], "the TD rows are the current task's");
        let distill = b.distill.unwrap();
        assert_eq!(distill.weight, 0.5);
        assert_eq!(distill.loss, DistillLoss::Kl { temperature: 0.1 });
        // 3 rows from the first pool (the remainder), 2 from the second; each row's teacher
        // values belong to its window
        assert_eq!(distill.windows.len(), 5 * 2);
        assert_eq!(distill.teacher_q.len(), 5 * 3);
        let firsts: Vec<f32> = distill.windows.chunks(2).map(|w| w[0]).collect();
        assert_eq!(firsts, [1.0, 1.0, 1.0, 2.0, 2.0]);
        for (w, q) in distill.windows.chunks(2).zip(distill.teacher_q.chunks(3)) {
            assert_eq!(q, [w[0], w[0] + 1.0, w[0] + 2.0]);
        }
    }

    #[test]
    fn agreement_counts_rows_with_the_teachers_greedy_action() {
        let p = pool(2, 0.0); // teacher's greedy action is 2 on both rows
        assert_eq!(p.agreement(&[0.0, 0.0, 1.0, 1.0, 0.0, 0.0]), 0.5);
        assert_eq!(p.agreement(&p.teacher_q), 1.0);
    }

    #[test]
    fn settings_are_checked() {
        let bad = |pool_size, weight, temperature| {
            let loss = DistillLoss::Kl { temperature };
            Distillation::new(DistillationConfig {
                pool_size,
                weight,
                loss,
            })
            .err()
            .unwrap()
            .to_string()
        };
        assert!(bad(0, 1.0, 0.1).contains("memory size"));
        assert!(bad(10, 0.0, 0.1).contains("weight"));
        assert!(bad(10, f64::NAN, 0.1).contains("weight"));
        assert!(bad(10, 1.0, -1.0).contains("temperature"));
    }
}
