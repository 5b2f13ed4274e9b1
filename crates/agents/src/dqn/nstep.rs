//! n-step returns for DQN (Sutton 1988; Mnih et al. 2016; Rainbow, Hessel et al. 2018):
//! each stored transition carries `R = r_t + γ r_{t+1} + ... + γ^{n-1} r_{t+n-1}` and the
//! window `n` steps later, so its TD target is `R + γ^n max_a Q(o_{t+n}, a)`. A delayed
//! reward (the harvest, ~150 days after the first decision) then reaches the early decisions
//! `n` times faster than with one-step targets. The returns are those of the behaviour
//! policy (no off-policy correction, as in Rainbow); with a small epsilon the bias is small.
//!
//! At the end of an episode: when terminated, the last `n - 1` decisions are stored with
//! their shorter returns and no bootstrap; when truncated, decisions fewer than `n` steps
//! from the end are dropped (they would need a `γ^m` bootstrap with `m < n`).

use std::collections::VecDeque;

use crate::error::Result;
use crate::replay::ReplayBuffer;

/// One decision waiting for its `n`-step return.
#[derive(Clone, Debug)]
struct Pending {
    window: Vec<f32>,
    action: usize,
    reward: f32,
}

/// Per-environment queues of the last `n - 1` decisions.
#[derive(Clone, Debug)]
pub struct NStepQueue {
    n: usize,
    gamma: f32,
    queues: Vec<VecDeque<Pending>>,
}

impl NStepQueue {
    pub fn new(n: usize, gamma: f64) -> Self {
        NStepQueue {
            n: n.max(1),
            gamma: gamma as f32,
            queues: Vec::new(),
        }
    }

    /// Forgets every pending decision (a new segment starts from fresh episodes).
    pub fn clear(&mut self) {
        self.queues.clear();
    }

    /// Decisions of `env` still waiting.
    #[cfg(test)]
    pub fn pending(&self, env: usize) -> usize {
        self.queues.get(env).map_or(0, VecDeque::len)
    }

    /// The discounted sum of the rewards waiting in `queue`, oldest first.
    fn discounted_sum(&self, queue: &VecDeque<Pending>) -> f32 {
        let mut sum = 0.0f32;
        let mut discount = 1.0f32;
        for p in queue {
            sum += discount * p.reward;
            discount *= self.gamma;
        }
        sum
    }

    /// Adds one step of environment `env` and stores in `replay` every transition whose
    /// `n`-step return is now complete; returns how many were stored.
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        env: usize,
        window: &[f32],
        action: usize,
        reward: f32,
        next_window: &[f32],
        terminated: bool,
        truncated: bool,
        replay: &mut ReplayBuffer,
    ) -> Result<usize> {
        if self.queues.len() <= env {
            self.queues.resize_with(env + 1, VecDeque::new);
        }
        let mut queue = std::mem::take(&mut self.queues[env]);
        queue.push_back(Pending {
            window: window.to_vec(),
            action,
            reward,
        });
        let mut stored = 0;
        if terminated {
            while let Some(front) = queue.front() {
                let ret = self.discounted_sum(&queue);
                replay.push(&front.window, front.action, ret, next_window, true)?;
                queue.pop_front();
                stored += 1;
            }
        } else {
            if queue.len() == self.n {
                let ret = self.discounted_sum(&queue);
                let front = queue.pop_front().expect("a full queue");
                replay.push(&front.window, front.action, ret, next_window, false)?;
                stored += 1;
            }
            if truncated {
                queue.clear();
            }
        }
        self.queues[env] = queue;
        Ok(stored)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(
        q: &mut NStepQueue,
        replay: &mut ReplayBuffer,
        t: usize,
        reward: f32,
        end: (bool, bool),
    ) -> usize {
        q.push(
            0,
            &[t as f32],
            t,
            reward,
            &[(t + 1) as f32],
            end.0,
            end.1,
            replay,
        )
        .unwrap()
    }

    #[test]
    fn three_step_returns_by_hand_and_short_tails_at_termination() {
        // rewards 1, 2, 4, 8, 16 then terminated; n = 3, gamma = 0.5
        let mut q = NStepQueue::new(3, 0.5);
        let mut replay = ReplayBuffer::new(100, 1).unwrap();
        let rewards = [1.0, 2.0, 4.0, 8.0, 16.0];
        let mut stored = Vec::new();
        for (t, &r) in rewards.iter().enumerate() {
            stored.push(step(&mut q, &mut replay, t, r, (t == 4, false)));
        }
        assert_eq!(stored, vec![0, 0, 1, 1, 3]);
        assert_eq!(q.pending(0), 0);
        let b = replay.latest(10);
        assert_eq!(b.actions, vec![0, 1, 2, 3, 4]);
        // t=0: 1 + 0.5*2 + 0.25*4 = 3; t=1: 2 + 2 + 2 = 6; t=2: 4 + 4 + 4 = 12
        // tails: t=3: 8 + 0.5*16 = 16; t=4: 16
        assert_eq!(b.rewards, vec![3.0, 6.0, 12.0, 16.0, 16.0]);
        // returns bootstrap from the window 3 steps on, unless they reach the terminal step
        // (t = 2 ends exactly there): those end at the terminal window without bootstrap
        assert_eq!(b.next_windows, vec![3.0, 4.0, 5.0, 5.0, 5.0]);
        assert_eq!(b.terminated, vec![0.0, 0.0, 1.0, 1.0, 1.0]);
    }

    #[test]
    fn truncation_drops_the_decisions_without_a_full_return() {
        let mut q = NStepQueue::new(3, 1.0);
        let mut replay = ReplayBuffer::new(100, 1).unwrap();
        for t in 0..4 {
            step(&mut q, &mut replay, t, 1.0, (false, t == 3));
        }
        let b = replay.latest(10);
        assert_eq!(b.actions, vec![0, 1]);
        assert_eq!(b.rewards, vec![3.0, 3.0]);
        assert_eq!(b.terminated, vec![0.0, 0.0]);
        assert_eq!(q.pending(0), 0, "the next episode starts empty");
    }

    #[test]
    fn one_step_stores_each_transition_as_it_comes() {
        let mut q = NStepQueue::new(1, 0.9);
        let mut replay = ReplayBuffer::new(10, 1).unwrap();
        assert_eq!(step(&mut q, &mut replay, 0, 2.0, (false, false)), 1);
        assert_eq!(step(&mut q, &mut replay, 1, 3.0, (false, true)), 1);
        let b = replay.latest(10);
        assert_eq!(b.rewards, vec![2.0, 3.0]);
        assert_eq!(b.next_windows, vec![1.0, 2.0]);
    }
}
