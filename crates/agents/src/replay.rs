//! FIFO experience replay of observation windows (paper Sect. 2.2: when full, the oldest
//! transition makes room). Whole windows are stored, never hidden states.

use std::collections::HashMap;
use std::path::Path;

use candle_core::{Device, Tensor};
use rand::Rng;

use crate::error::{AgentError, Result};

/// A sampled mini-batch, flat and ready for tensors.
#[derive(Clone, Debug, Default)]
pub struct ReplayBatch {
    pub windows: Vec<f32>,
    pub next_windows: Vec<f32>,
    pub actions: Vec<u32>,
    pub rewards: Vec<f32>,
    /// 1.0 where the transition ended in a terminal state (no bootstrap), else 0.0.
    pub terminated: Vec<f32>,
    /// Per row, the weight alpha of a conservative term `alpha (logsumexp_a Q(o, a) -
    /// Q(o, a_taken))` added to the DQN loss (CQL(H), Kumar et al. 2020): it pushes down the
    /// Q-values of actions the data never took, where a greedy target would otherwise pick
    /// over-estimated ones (extrapolation error, Fujimoto et al. 2019). Empty: no such term
    /// (what the replay's own samples carry; a continual strategy may set it for old data).
    pub conservative: Vec<f32>,
    /// Rows without a transition, only a teacher's Q-values to match (see [`DistillBatch`]);
    /// `None`: no such rows (what the replay's own samples carry).
    pub distill: Option<DistillBatch>,
}

/// Observation windows of earlier tasks with the Q-values a teacher network gave them: the
/// DQN update adds `weight` times a [`DistillLoss`] between the network's Q-values and the
/// teacher's on them to its loss (policy distillation, Rusu et al. 2016), so that the greedy
/// policy on those states stays the teacher's while TD learning moves on.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DistillBatch {
    /// `[rows, window]`.
    pub windows: Vec<f32>,
    /// `[rows, actions]`.
    pub teacher_q: Vec<f32>,
    pub weight: f32,
    pub loss: DistillLoss,
}

/// How the network's Q-values are pulled to the teacher's (Rusu et al. 2016 compare both).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum DistillLoss {
    /// Mean over rows and actions of `(Q - teacher)^2`: the values themselves.
    #[default]
    Mse,
    /// Mean over rows of `tau * KL(softmax(teacher / tau) || softmax(Q / tau))`: only the
    /// ranking of the actions, whatever the level of the values (a new task may well earn
    /// less everywhere); the factor `tau` keeps the gradient, `softmax(Q / tau) -
    /// softmax(teacher / tau)`, bounded by 1 per action.
    Kl { temperature: f32 },
}

/// Ring buffer of `(window, action, reward, next_window, terminated)`.
#[derive(Clone, Debug)]
pub struct ReplayBuffer {
    capacity: usize,
    window_size: usize,
    windows: Vec<f32>,
    next_windows: Vec<f32>,
    actions: Vec<u32>,
    rewards: Vec<f32>,
    terminated: Vec<f32>,
    /// Slot the next transition goes to.
    head: usize,
    len: usize,
}

impl ReplayBuffer {
    pub fn new(capacity: usize, window_size: usize) -> Result<Self> {
        if capacity == 0 || window_size == 0 {
            return Err(AgentError::config(
                "buffer_size",
                "capacity and window size must be >= 1",
            ));
        }
        Ok(ReplayBuffer {
            capacity,
            window_size,
            windows: Vec::new(),
            next_windows: Vec::new(),
            actions: Vec::new(),
            rewards: Vec::new(),
            terminated: Vec::new(),
            head: 0,
            len: 0,
        })
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Forgets every transition (the capacity stays).
    pub fn clear(&mut self) {
        for v in [
            &mut self.windows,
            &mut self.next_windows,
            &mut self.rewards,
            &mut self.terminated,
        ] {
            v.clear();
        }
        self.actions.clear();
        self.head = 0;
        self.len = 0;
    }

    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Adds one transition, overwriting the oldest when full.
    pub fn push(
        &mut self,
        window: &[f32],
        action: usize,
        reward: f32,
        next_window: &[f32],
        terminated: bool,
    ) -> Result<()> {
        let w = self.window_size;
        if window.len() != w || next_window.len() != w {
            return Err(AgentError::shape(
                "replay window",
                w,
                window.len().max(next_window.len()),
            ));
        }
        let term = if terminated { 1.0 } else { 0.0 };
        if self.windows.len() < self.capacity * w && self.head == self.actions.len() {
            self.windows.extend_from_slice(window);
            self.next_windows.extend_from_slice(next_window);
            self.actions.push(action as u32);
            self.rewards.push(reward);
            self.terminated.push(term);
        } else {
            let s = self.head;
            self.windows[s * w..(s + 1) * w].copy_from_slice(window);
            self.next_windows[s * w..(s + 1) * w].copy_from_slice(next_window);
            self.actions[s] = action as u32;
            self.rewards[s] = reward;
            self.terminated[s] = term;
        }
        self.head = (self.head + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
        Ok(())
    }

    /// `batch` transitions drawn uniformly with replacement.
    pub fn sample(&self, batch: usize, rng: &mut impl Rng) -> Result<ReplayBatch> {
        if self.len == 0 {
            return Err(AgentError::config(
                "replay",
                "cannot sample an empty buffer",
            ));
        }
        let w = self.window_size;
        let mut out = ReplayBatch {
            windows: Vec::with_capacity(batch * w),
            next_windows: Vec::with_capacity(batch * w),
            actions: Vec::with_capacity(batch),
            rewards: Vec::with_capacity(batch),
            terminated: Vec::with_capacity(batch),
            conservative: Vec::new(),
            distill: None,
        };
        for _ in 0..batch {
            let i = rng.random_range(0..self.len);
            out.windows
                .extend_from_slice(&self.windows[i * w..(i + 1) * w]);
            out.next_windows
                .extend_from_slice(&self.next_windows[i * w..(i + 1) * w]);
            out.actions.push(self.actions[i]);
            out.rewards.push(self.rewards[i]);
            out.terminated.push(self.terminated[i]);
        }
        Ok(out)
    }

    /// The `n` most recent transitions, oldest first (e.g. a rehearsal memory pool).
    pub fn latest(&self, n: usize) -> ReplayBatch {
        let n = n.min(self.len);
        let w = self.window_size;
        let mut out = ReplayBatch::default();
        for k in 0..n {
            let i = (self.head + self.capacity - n + k) % self.capacity;
            out.windows
                .extend_from_slice(&self.windows[i * w..(i + 1) * w]);
            out.next_windows
                .extend_from_slice(&self.next_windows[i * w..(i + 1) * w]);
            out.actions.push(self.actions[i]);
            out.rewards.push(self.rewards[i]);
            out.terminated.push(self.terminated[i]);
        }
        out
    }

    /// All stored data as tensors for a checkpoint.
    pub fn state_tensors(&self) -> Result<HashMap<String, Tensor>> {
        let dev = Device::Cpu;
        let n = self.actions.len();
        let mut map = HashMap::new();
        map.insert(
            "windows".into(),
            Tensor::from_slice(&self.windows, (n, self.window_size), &dev)?,
        );
        map.insert(
            "next_windows".into(),
            Tensor::from_slice(&self.next_windows, (n, self.window_size), &dev)?,
        );
        map.insert(
            "actions".into(),
            Tensor::from_slice(&self.actions, n, &dev)?,
        );
        map.insert(
            "rewards".into(),
            Tensor::from_slice(&self.rewards, n, &dev)?,
        );
        map.insert(
            "terminated".into(),
            Tensor::from_slice(&self.terminated, n, &dev)?,
        );
        let meta = [
            self.capacity as i64,
            self.window_size as i64,
            self.head as i64,
            self.len as i64,
        ];
        map.insert("meta".into(), Tensor::from_slice(&meta, 4, &dev)?);
        Ok(map)
    }

    /// Rebuilds a buffer from [`ReplayBuffer::state_tensors`].
    pub fn from_state(map: &HashMap<String, Tensor>, source: &Path) -> Result<Self> {
        let bad = |message: String| AgentError::Checkpoint {
            path: source.to_path_buf(),
            message,
        };
        let get = |k: &str| {
            map.get(k)
                .ok_or_else(|| bad(format!("replay tensor {k} missing")))
        };
        let meta = get("meta")?.to_vec1::<i64>()?;
        if meta.len() != 4 || meta.iter().any(|&v| v < 0) {
            return Err(bad(format!(
                "replay meta {meta:?} is not [capacity, window, head, len]"
            )));
        }
        let (capacity, window_size, head, len) = (
            meta[0] as usize,
            meta[1] as usize,
            meta[2] as usize,
            meta[3] as usize,
        );
        let mut buf = ReplayBuffer::new(capacity, window_size)?;
        buf.windows = get("windows")?.flatten_all()?.to_vec1()?;
        buf.next_windows = get("next_windows")?.flatten_all()?.to_vec1()?;
        buf.actions = get("actions")?.to_vec1()?;
        buf.rewards = get("rewards")?.to_vec1()?;
        buf.terminated = get("terminated")?.to_vec1()?;
        let n = buf.actions.len();
        if n > capacity
            || len > n
            || head >= capacity
            || buf.windows.len() != n * window_size
            || buf.next_windows.len() != n * window_size
            || buf.rewards.len() != n
            || buf.terminated.len() != n
        {
            return Err(bad("replay tensors have inconsistent sizes".into()));
        }
        buf.head = head;
        buf.len = len;
        Ok(buf)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn fifo_overwrites_oldest_and_keeps_windows_whole() {
        let mut buf = ReplayBuffer::new(3, 2).unwrap();
        for i in 0..5 {
            let f = i as f32;
            buf.push(&[f, f + 0.5], i, f * 10.0, &[f + 1.0, f + 1.5], i == 4)
                .unwrap();
        }
        assert_eq!(buf.len(), 3);
        let latest = buf.latest(3);
        assert_eq!(latest.actions, vec![2, 3, 4]);
        assert_eq!(latest.windows, vec![2.0, 2.5, 3.0, 3.5, 4.0, 4.5]);
        assert_eq!(latest.terminated, vec![0.0, 0.0, 1.0]);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let s = buf.sample(50, &mut rng).unwrap();
        for k in 0..50 {
            let a = s.actions[k] as f32;
            assert!((2.0..=4.0).contains(&a));
            assert_eq!(s.windows[2 * k], a);
            assert_eq!(s.next_windows[2 * k + 1], a + 1.5);
            assert_eq!(s.rewards[k], a * 10.0);
        }
    }

    #[test]
    fn state_round_trips_and_rejects_wrong_window() {
        let mut buf = ReplayBuffer::new(4, 1).unwrap();
        for i in 0..6 {
            buf.push(&[i as f32], i, 1.0, &[0.0], false).unwrap();
        }
        let back = ReplayBuffer::from_state(&buf.state_tensors().unwrap(), Path::new("x")).unwrap();
        assert_eq!(back.latest(4).actions, buf.latest(4).actions);
        assert_eq!(back.head, buf.head);
        let err = buf
            .push(&[1.0, 2.0], 0, 0.0, &[0.0], false)
            .unwrap_err()
            .to_string();
        assert!(err.contains("replay window"), "{err}");
    }
}
