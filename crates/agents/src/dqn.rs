//! DQN with a GRU Q-network over observation windows (paper Sect. 2.2; Mnih et al. 2015):
//! an online ("evaluation") network trained from a FIFO replay of windows and a target network
//! updated by copy (or Polyak averaging), epsilon-greedy exploration, optional Double DQN
//! (van Hasselt et al. 2016). Truncated episodes bootstrap, terminated ones do not.

use std::path::Path;

use candle_core::{Device, Tensor};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::checkpoint;
use crate::episode::{argmax_rows, check_step, segment_seed, EpisodeRecord, EpisodeTracker};
use crate::error::{AgentError, Result};
use crate::hooks::UpdateHook;
use crate::network::{GruBackend, GruMlp, NetConfig, WindowNet};
use crate::optim::{clip_grad_norm, collect_grads, Adam, AdamConfig};
use crate::replay::{DistillBatch, DistillLoss, ReplayBatch, ReplayBuffer};
use crate::vec_env::{VecEnvLike, VecStep};

/// TD loss on Q(o, a) - y.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TdLoss {
    /// Smooth L1 with threshold 1 (PyTorch `smooth_l1_loss`, SB3's DQN loss).
    Huber,
    /// Mean squared error.
    Mse,
}

/// DQN settings. Step counts are in transitions (one per environment per vector step).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DqnConfig {
    pub net: NetConfig,
    pub backend: GruBackend,
    /// Row blocks (threads) of the fused kernels; results are reproducible for a given value.
    pub threads: usize,
    /// Discount factor γ.
    pub gamma: f64,
    pub adam: AdamConfig,
    /// Mini-batch size (paper: 640).
    pub batch_size: usize,
    /// Replay capacity in transitions (default 75 000, the paper's memory-pool size).
    pub buffer_size: usize,
    /// Transitions collected before the first update (default 1 000).
    pub learning_starts: u64,
    /// One round of `gradient_steps` updates every `train_freq` transitions (default 4).
    pub train_freq: u64,
    pub gradient_steps: u32,
    /// Target update every this many transitions (default 1 000).
    pub target_update_interval: u64,
    /// 1.0 = hard copy (the paper); below 1, Polyak averaging with this weight.
    pub tau: f64,
    /// Epsilon decays linearly from `eps_start` to `eps_end` over `eps_decay_steps` transitions.
    pub eps_start: f64,
    pub eps_end: f64,
    pub eps_decay_steps: u64,
    pub loss: TdLoss,
    pub double_dqn: bool,
    /// Global gradient-norm clip (default 10, as SB3); `None` = no clipping.
    pub max_grad_norm: Option<f64>,
    pub seed: u64,
    /// Rewards are multiplied by this in the TD targets (reward scaling, as in Mnih et al.
    /// 2015's reward clipping and Henderson et al. 2018): a positive factor leaves the greedy
    /// policy unchanged but keeps TD errors near the Huber threshold of 1. Default 1 (none).
    #[serde(default = "one")]
    pub reward_scale: f64,
    /// Exploration prior (Rosman & Ramamoorthy 2012, "action priors"): a random epsilon action
    /// is `explore_default_action` with this probability, otherwise uniform over all actions.
    /// Default 0 (plain uniform epsilon-greedy).
    #[serde(default)]
    pub explore_default_prob: f64,
    #[serde(default)]
    pub explore_default_action: usize,
    /// An action that combines independent choices (`a = i0 * f1 + i1` for two factors, as
    /// [`crate::VecEnvLike::action_factors`]) is explored factor by factor: each factor is its
    /// index 0 with probability `explore_default_prob`, otherwise uniform over that factor,
    /// so each choice is tried as often as it would be alone (a factored action prior, as in
    /// Tavakoli et al. 2018's action branching). Empty or one factor: the whole action, as above.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub explore_factors: Vec<usize>,
    /// Steps of the TD return (1 = one-step DQN; n > 1: n-step returns as in Rainbow,
    /// see `dqn/nstep.rs`).
    #[serde(default = "one_step")]
    pub n_step: usize,
}

fn one_step() -> usize {
    1
}

fn one() -> f64 {
    1.0
}

impl DqnConfig {
    /// The defaults of `cropcrl train`: the paper's network (GRU 64 -> 64 -> actions), batch
    /// 640 and 75 000-transition memory pool, with documented remedies that make it learn the
    /// maize task (a harvest reward of ~700 after ~155 daily decisions) within the paper's
    /// 6000-episode budget, where [`DqnConfig::paper_exact`] learns "apply nothing":
    /// - `reward_scale` 0.01: TD errors of order 1, inside the Huber loss's quadratic zone
    ///   (unscaled, every error is clipped to slope 1 and values of ~700 take ages to fit);
    /// - Adam lr 1e-4 (SB3's DQN default) instead of the paper's 1e-5;
    /// - `explore_default_prob` 0.9 towards action 0 ("apply nothing"): uniform epsilon
    ///   actions would apply ~100 kg/ha on nearly every day (~15 000 kg/ha a season) and teach
    ///   only saturated-N states;
    /// - `n_step` 5: the harvest reward reaches early decisions five times faster;
    /// - `gamma` 1: an episode is one finite season scored by its undiscounted return; with
    ///   0.99 a dose at planting is charged in full while the yield it buys ~150 days later
    ///   counts ~22 %, so the discounted optimum is not the season's.
    pub fn paper(obs_dim: usize, num_actions: usize) -> Self {
        DqnConfig {
            gamma: 1.0,
            adam: AdamConfig::with_lr(1e-4),
            reward_scale: 0.01,
            explore_default_prob: 0.9,
            explore_default_action: 0,
            n_step: 5,
            ..Self::paper_exact(obs_dim, num_actions)
        }
    }

    /// The paper's stated settings (Adam lr 1e-5, batch 640, GRU 64 -> 64 -> actions) and
    /// the documented defaults above for the rest, without reward scaling, with uniform
    /// exploration and one-step targets (`cropcrl train --preset paper`).
    pub fn paper_exact(obs_dim: usize, num_actions: usize) -> Self {
        DqnConfig {
            net: NetConfig::paper(obs_dim, num_actions),
            backend: GruBackend::Fused,
            threads: 2,
            gamma: 0.99,
            adam: AdamConfig::with_lr(1e-5),
            batch_size: 640,
            buffer_size: 75_000,
            learning_starts: 1_000,
            train_freq: 4,
            gradient_steps: 1,
            target_update_interval: 1_000,
            tau: 1.0,
            eps_start: 1.0,
            eps_end: 0.05,
            eps_decay_steps: 100_000,
            loss: TdLoss::Huber,
            double_dqn: false,
            max_grad_norm: Some(10.0),
            seed: 0,
            reward_scale: 1.0,
            explore_default_prob: 0.0,
            explore_default_action: 0,
            explore_factors: Vec::new(),
            n_step: 1,
        }
    }

    /// Factored exploration needs factors that multiply to the action count, and "do nothing"
    /// as the default (index 0 of every factor, action 0).
    fn validate_factors(&self) -> Result<()> {
        let f = &self.explore_factors;
        if f.len() <= 1 {
            return Ok(());
        }
        let product = f.iter().try_fold(1usize, |p, &x| p.checked_mul(x));
        if f.contains(&0) || product != Some(self.net.outputs) {
            return Err(AgentError::config(
                "explore_factors",
                format!(
                    "{f:?} must be positive and multiply to the {} actions",
                    self.net.outputs
                ),
            ));
        }
        if self.explore_default_action != 0 {
            return Err(AgentError::config(
                "explore_default_action",
                format!(
                    "with explore_factors the default is index 0 of each factor (action 0), got {}",
                    self.explore_default_action
                ),
            ));
        }
        Ok(())
    }

    pub fn validate(&self) -> Result<()> {
        self.net.validate()?;
        self.adam.validate()?;
        if !(0.0..=1.0).contains(&self.gamma) {
            return Err(AgentError::config(
                "gamma",
                format!("must be in [0, 1], got {}", self.gamma),
            ));
        }
        if !(self.tau > 0.0 && self.tau <= 1.0) {
            return Err(AgentError::config(
                "tau",
                format!("must be in (0, 1], got {}", self.tau),
            ));
        }
        for (field, v) in [
            ("batch_size", self.batch_size as u64),
            ("buffer_size", self.buffer_size as u64),
            ("train_freq", self.train_freq),
            ("target_update_interval", self.target_update_interval),
            ("threads", self.threads as u64),
            ("n_step", self.n_step as u64),
        ] {
            if v == 0 {
                return Err(AgentError::config(field, "must be at least 1"));
            }
        }
        if !(self.reward_scale.is_finite() && self.reward_scale > 0.0) {
            return Err(AgentError::config(
                "reward_scale",
                format!("must be a finite number > 0, got {}", self.reward_scale),
            ));
        }
        if self.explore_default_action >= self.net.outputs {
            return Err(AgentError::config(
                "explore_default_action",
                format!(
                    "must be an action below {}, got {}",
                    self.net.outputs, self.explore_default_action
                ),
            ));
        }
        self.validate_factors()?;
        for (field, e) in [
            ("eps_start", self.eps_start),
            ("eps_end", self.eps_end),
            ("explore_default_prob", self.explore_default_prob),
        ] {
            if !(0.0..=1.0).contains(&e) {
                return Err(AgentError::config(
                    field,
                    format!("must be in [0, 1], got {e}"),
                ));
            }
        }
        Ok(())
    }
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

/// Counters of a DQN run (checkpointed).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DqnCounters {
    pub transitions: u64,
    pub updates: u64,
    pub episodes: u64,
    pub segments: u64,
    /// Update rounds done (`transitions / train_freq` once learning started).
    pub train_rounds: u64,
    pub target_updates: u64,
    /// NaN before the first update.
    #[serde(deserialize_with = "crate::checkpoint::f64_or_nan")]
    pub last_loss: f64,
    /// The update hook's penalty at the last update (0 without one; absent in old checkpoints).
    #[serde(default)]
    pub last_penalty: f64,
    /// Transitions when exploration last (re)started: epsilon decays from there (0, not
    /// written, for a run that never restarts it).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub explore_from: u64,
    /// Transitions when the replay was last emptied: updates wait for `learning_starts` new
    /// transitions from there (0, not written, for a run that never empties it).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub learn_from: u64,
}

/// A DQN agent: networks, optimiser, replay, RNG and counters.
pub struct DqnAgent {
    cfg: DqnConfig,
    online: GruMlp,
    target: GruMlp,
    adam: Adam,
    replay: ReplayBuffer,
    rng: ChaCha8Rng,
    counters: DqnCounters,
    device: Device,
    /// Continual-learning hook (extra gradient, batch composition); not checkpointed.
    hook: Option<Box<dyn UpdateHook>>,
    /// Decisions waiting for their n-step return (n_step > 1); emptied at each segment start.
    nstep: nstep::NStepQueue,
}

/// TD targets y = r + γ (1 - terminated) Q_target(o', a'), with a' = argmax Q_target (DQN) or
/// argmax Q_online (Double DQN).
pub fn td_targets(
    rewards: &[f32],
    terminated: &[f32],
    q_next_target: &[f32],
    q_next_online: Option<&[f32]>,
    num_actions: usize,
    gamma: f64,
) -> Vec<f32> {
    let choose = argmax_rows(q_next_online.unwrap_or(q_next_target), num_actions);
    rewards
        .iter()
        .zip(terminated)
        .zip(choose)
        .enumerate()
        .map(|(i, ((&r, &term), a))| {
            let q = q_next_target[i * num_actions + a];
            r + (gamma as f32) * (1.0 - term) * q
        })
        .collect()
}

/// Loss value and dL/dQ(o, a) of each row (mean over the batch).
fn td_loss_and_grad(q_taken: &[f32], targets: &[f32], loss: TdLoss) -> (f64, Vec<f32>) {
    let n = q_taken.len() as f32;
    let mut total = 0.0f64;
    let grads = q_taken
        .iter()
        .zip(targets)
        .map(|(&q, &y)| {
            let d = q - y;
            match loss {
                TdLoss::Huber => {
                    let a = d.abs();
                    total += if a <= 1.0 {
                        0.5 * (d * d) as f64
                    } else {
                        (a - 0.5) as f64
                    };
                    d.clamp(-1.0, 1.0) / n
                }
                TdLoss::Mse => {
                    total += (d * d) as f64;
                    2.0 * d / n
                }
            }
        })
        .collect();
    (total / n as f64, grads)
}

/// The batch's conservative term (CQL(H), Kumar et al. 2020; see
/// [`ReplayBatch::conservative`]): mean over rows of `alpha (logsumexp_a Q - Q(o, a_taken))`.
/// Adds its gradient `alpha (softmax(Q) - onehot(a_taken)) / b` to `g` (`[b, a_n]`); 0 when
/// the batch has no weights.
fn conservative_term(q: &[f32], batch: &ReplayBatch, a_n: usize, g: &mut [f32]) -> Result<f64> {
    let alpha = &batch.conservative;
    if alpha.is_empty() {
        return Ok(0.0);
    }
    let b = batch.actions.len();
    if alpha.len() != b {
        return Err(AgentError::config(
            "conservative weights",
            format!("{} weights for a batch of {b}", alpha.len()),
        ));
    }
    let mut total = 0.0f64;
    for (i, (&w, &a)) in alpha.iter().zip(&batch.actions).enumerate() {
        if w == 0.0 {
            continue;
        }
        let row = &q[i * a_n..(i + 1) * a_n];
        let max = row.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let sum: f32 = row.iter().map(|&v| (v - max).exp()).sum();
        total += (w * (max + sum.ln() - row[a as usize])) as f64;
        for (j, (gj, &v)) in g[i * a_n..(i + 1) * a_n].iter_mut().zip(row).enumerate() {
            let taken = if j == a as usize { 1.0 } else { 0.0 };
            *gj += w * ((v - max).exp() / sum - taken) / b as f32;
        }
    }
    Ok(total / b as f64)
}

/// The batch's distillation term (see [`crate::replay::DistillBatch`]) for the Q-values `q`
/// of its rows (`[rows, a_n]`); adds its gradient to `g`.
fn distillation_term(q: &[f32], d: &DistillBatch, a_n: usize, g: &mut [f32]) -> Result<f64> {
    if d.teacher_q.len() != q.len()
        || g.len() != q.len()
        || a_n == 0
        || !q.len().is_multiple_of(a_n)
    {
        return Err(AgentError::config(
            "distillation rows",
            format!(
                "{} teacher Q-values for {} network outputs",
                d.teacher_q.len(),
                q.len()
            ),
        ));
    }
    if q.is_empty() {
        return Ok(0.0);
    }
    match d.loss {
        DistillLoss::Mse => Ok(mse_distillation(q, &d.teacher_q, d.weight, g)),
        DistillLoss::Kl { temperature } => {
            if !(temperature > 0.0 && temperature.is_finite()) {
                return Err(AgentError::config(
                    "distillation temperature",
                    format!("must be a finite number > 0, got {temperature}"),
                ));
            }
            Ok(kl_distillation(
                q,
                &d.teacher_q,
                a_n,
                temperature,
                d.weight,
                g,
            ))
        }
    }
}

/// `weight * mean (Q - teacher)^2`, gradient `2 weight (Q - teacher) / n`.
fn mse_distillation(q: &[f32], teacher: &[f32], weight: f32, g: &mut [f32]) -> f64 {
    let k = 2.0 * weight / q.len() as f32;
    let mut total = 0.0f64;
    for ((gi, &qi), &ti) in g.iter_mut().zip(q).zip(teacher) {
        let e = qi - ti;
        total += (e * e) as f64;
        *gi += k * e;
    }
    weight as f64 * total / q.len() as f64
}

/// Softmax of `row / tau` (max-shifted).
fn softmax(row: &[f32], tau: f32) -> Vec<f64> {
    let max = row.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let e: Vec<f64> = row
        .iter()
        .map(|&v| (((v - max) / tau) as f64).exp())
        .collect();
    let sum: f64 = e.iter().sum();
    e.into_iter().map(|x| x / sum).collect()
}

/// `weight * mean over rows of tau KL(p_teacher || p_q)` with `p = softmax(. / tau)`;
/// gradient `weight (p_q - p_teacher) / rows`.
fn kl_distillation(
    q: &[f32],
    teacher: &[f32],
    a_n: usize,
    tau: f32,
    weight: f32,
    g: &mut [f32],
) -> f64 {
    let rows = q.len() / a_n;
    let mut total = 0.0f64;
    for i in 0..rows {
        let range = i * a_n..(i + 1) * a_n;
        let p_q = softmax(&q[range.clone()], tau);
        let p_t = softmax(&teacher[range.clone()], tau);
        for (a, gi) in g[range].iter_mut().enumerate() {
            if p_t[a] > 0.0 {
                total += p_t[a] * (p_t[a].ln() - p_q[a].max(f64::MIN_POSITIVE).ln());
            }
            *gi += weight * (p_q[a] - p_t[a]) as f32 / rows as f32;
        }
    }
    (weight * tau) as f64 * total / rows as f64
}

impl DqnAgent {
    pub fn new(cfg: DqnConfig, device: &Device) -> Result<Self> {
        cfg.validate()?;
        let online = GruMlp::new(cfg.net.clone(), cfg.seed, device)?
            .with_backend(cfg.backend)
            .with_threads(cfg.threads);
        let target = online.try_clone()?;
        let adam = Adam::new(cfg.adam.clone(), &[online.params()])?;
        let replay = ReplayBuffer::new(cfg.buffer_size, cfg.net.window_size())?;
        let rng = ChaCha8Rng::seed_from_u64(segment_seed(cfg.seed, u64::MAX));
        let (n_step, gamma) = (cfg.n_step, cfg.gamma);
        Ok(DqnAgent {
            cfg,
            online,
            target,
            adam,
            replay,
            rng,
            counters: DqnCounters {
                last_loss: f64::NAN,
                ..Default::default()
            },
            device: device.clone(),
            hook: None,
            nstep: nstep::NStepQueue::new(n_step, gamma),
        })
    }

    /// Installs (or removes) the update hook; returns the previous one.
    pub fn set_hook(&mut self, hook: Option<Box<dyn UpdateHook>>) -> Option<Box<dyn UpdateHook>> {
        std::mem::replace(&mut self.hook, hook)
    }

    /// Replaces the replay buffer (e.g. an empty pool for a new task); returns the old one.
    pub fn replace_replay(&mut self, replay: ReplayBuffer) -> ReplayBuffer {
        std::mem::replace(&mut self.replay, replay)
    }

    pub fn config(&self) -> &DqnConfig {
        &self.cfg
    }

    pub fn counters(&self) -> &DqnCounters {
        &self.counters
    }

    pub fn online(&self) -> &GruMlp {
        &self.online
    }

    pub fn target(&self) -> &GruMlp {
        &self.target
    }

    pub fn replay(&self) -> &ReplayBuffer {
        &self.replay
    }

    /// Current exploration rate.
    pub fn epsilon(&self) -> f64 {
        let c = &self.cfg;
        if c.eps_decay_steps == 0 {
            return c.eps_end;
        }
        let since = self.counters.transitions - self.counters.explore_from;
        let frac = (since as f64 / c.eps_decay_steps as f64).min(1.0);
        c.eps_start + frac * (c.eps_end - c.eps_start)
    }

    /// Q-values `[n * actions]` of `n` windows (no graph).
    pub fn q_values(&self, windows: &[f32], n: usize) -> Result<Vec<f32>> {
        self.online.forward_values(windows, n)
    }

    /// Greedy actions.
    pub fn greedy(&self, windows: &[f32], n: usize) -> Result<Vec<usize>> {
        Ok(argmax_rows(
            &self.q_values(windows, n)?,
            self.cfg.net.outputs,
        ))
    }

    /// Adam's learning rate from now on (a later task's); the checkpoint keeps the
    /// configured rate, so whoever sets another sets it again after a resume.
    pub fn set_lr(&mut self, lr: f64) -> Result<()> {
        if !(lr > 0.0 && lr.is_finite()) {
            return Err(AgentError::config(
                "learning rate",
                format!("must be a finite number > 0, got {lr}"),
            ));
        }
        self.adam.set_lr(lr);
        Ok(())
    }

    /// Empties the replay (a new task learns from its own transitions only); updates start
    /// again after `learning_starts` new transitions. The weights and the optimiser stay.
    pub fn clear_replay(&mut self) {
        self.replay.clear();
        self.counters.learn_from = self.counters.transitions;
    }

    /// Starts the exploration schedule again from `eps_start` (a new task).
    pub fn restart_exploration(&mut self) {
        self.counters.explore_from = self.counters.transitions;
    }

    /// Epsilon-greedy actions (uses and advances the agent's RNG).
    pub fn act(&mut self, windows: &[f32], n: usize) -> Result<Vec<usize>> {
        let eps = self.epsilon();
        let mut actions = self.greedy(windows, n)?;
        for a in actions.iter_mut() {
            if self.rng.random::<f64>() < eps {
                *a = self.random_action();
            }
        }
        Ok(actions)
    }

    /// An exploratory action: the default action with probability `explore_default_prob`,
    /// otherwise uniform; with several `explore_factors`, so chosen factor by factor. With the
    /// prior off, the RNG is drawn exactly as before.
    fn random_action(&mut self) -> usize {
        let c = &self.cfg;
        if c.explore_factors.len() > 1 {
            let p = c.explore_default_prob;
            return c.explore_factors.iter().fold(0, |action, &size| {
                let index = if p > 0.0 && self.rng.random::<f64>() < p {
                    0
                } else {
                    self.rng.random_range(0..size)
                };
                action * size + index
            });
        }
        if c.explore_default_prob > 0.0 && self.rng.random::<f64>() < c.explore_default_prob {
            return c.explore_default_action;
        }
        self.rng.random_range(0..self.cfg.net.outputs)
    }

    /// Stores the transitions of one vector step, then trains and updates the target as due.
    pub fn observe(&mut self, windows: &[f32], actions: &[usize], step: &VecStep) -> Result<()> {
        let w = self.cfg.net.window_size();
        let n = actions.len();
        check_step(step, n, w)?;
        if windows.len() != n * w {
            return Err(AgentError::shape("observe windows", n * w, windows.len()));
        }
        for i in 0..n {
            // terminated: no bootstrap; truncated: bootstrap from the true next window
            if self.cfg.n_step > 1 {
                self.nstep.push(
                    i,
                    &windows[i * w..(i + 1) * w],
                    actions[i],
                    step.rewards[i],
                    &step.next_windows[i * w..(i + 1) * w],
                    step.terminated[i],
                    step.truncated[i],
                    &mut self.replay,
                )?;
            } else {
                self.replay.push(
                    &windows[i * w..(i + 1) * w],
                    actions[i],
                    step.rewards[i],
                    &step.next_windows[i * w..(i + 1) * w],
                    step.terminated[i],
                )?;
            }
            self.counters.transitions += 1;
            self.maybe_train()?;
        }
        Ok(())
    }

    fn maybe_train(&mut self) -> Result<()> {
        let c = &self.counters;
        if c.transitions >= c.learn_from + self.cfg.learning_starts
            && c.transitions.is_multiple_of(self.cfg.train_freq)
            && !self.replay.is_empty()
        {
            for _ in 0..self.cfg.gradient_steps {
                self.train_step()?;
            }
            self.counters.train_rounds += 1;
        }
        if self
            .counters
            .transitions
            .is_multiple_of(self.cfg.target_update_interval)
        {
            self.update_target()?;
        }
        Ok(())
    }

    /// Copies (tau = 1) or averages the online weights into the target network.
    pub fn update_target(&mut self) -> Result<()> {
        if self.cfg.tau >= 1.0 {
            self.target.params().copy_from(self.online.params())?;
        } else {
            self.target
                .params()
                .polyak_from(self.online.params(), self.cfg.tau)?;
        }
        self.counters.target_updates += 1;
        Ok(())
    }

    /// One gradient update on a sampled mini-batch; returns the loss.
    pub fn train_step(&mut self) -> Result<f64> {
        let hooked = self
            .hook
            .as_mut()
            .and_then(|h| h.sample_batch(&self.replay, self.cfg.batch_size, &mut self.rng));
        let batch = match hooked {
            Some(batch) => batch?,
            None => self.replay.sample(self.cfg.batch_size, &mut self.rng)?,
        };
        let loss = self.update_on(&batch)?;
        self.counters.updates += 1;
        self.counters.last_loss = loss;
        Ok(loss)
    }

    /// One gradient update on a given mini-batch (also used by rehearsal-style trainers);
    /// returns the TD loss plus the batch's conservative and distillation terms, if it has them.
    pub fn update_on(&mut self, batch: &ReplayBatch) -> Result<f64> {
        let a_n = self.cfg.net.outputs;
        let b = batch.actions.len();
        let q_next_t = self.target.forward_values(&batch.next_windows, b)?;
        let q_next_o = if self.cfg.double_dqn {
            Some(self.online.forward_values(&batch.next_windows, b)?)
        } else {
            None
        };
        let scaled: Vec<f32>;
        let rewards = if self.cfg.reward_scale == 1.0 {
            &batch.rewards
        } else {
            let k = self.cfg.reward_scale as f32;
            scaled = batch.rewards.iter().map(|r| r * k).collect();
            &scaled
        };
        let y = td_targets(
            rewards,
            &batch.terminated,
            &q_next_t,
            q_next_o.as_deref(),
            a_n,
            // n-step transitions bootstrap n steps on
            self.cfg.gamma.powi(self.cfg.n_step as i32),
        );
        let net = &self.cfg.net;
        // distillation rows ride along in the same forward pass, after the TD rows
        let d_rows = match &batch.distill {
            Some(d) => {
                let w = net.window_size();
                if !d.windows.len().is_multiple_of(w)
                    || d.windows.len() / w * a_n != d.teacher_q.len()
                {
                    return Err(AgentError::config(
                        "distillation rows",
                        format!(
                            "{} window values and {} teacher Q-values do not make rows of {w} and {a_n}",
                            d.windows.len(),
                            d.teacher_q.len()
                        ),
                    ));
                }
                d.windows.len() / w
            }
            None => 0,
        };
        let joined: Vec<f32>;
        let windows = match &batch.distill {
            Some(d) if d_rows > 0 => {
                joined = [batch.windows.as_slice(), d.windows.as_slice()].concat();
                &joined
            }
            _ => &batch.windows,
        };
        let x = Tensor::from_slice(
            windows,
            (b + d_rows, net.window_len, net.obs_dim),
            &self.device,
        )?;
        let q = self.online.forward(&x)?;
        let q_vals = q.flatten_all()?.to_vec1::<f32>()?;
        let q_taken: Vec<f32> = batch
            .actions
            .iter()
            .enumerate()
            .map(|(i, &a)| q_vals[i * a_n + a as usize])
            .collect();
        let (loss, dq) = td_loss_and_grad(&q_taken, &y, self.cfg.loss);
        if !loss.is_finite() {
            return Err(AgentError::NonFinite {
                what: "TD loss",
                updates: self.counters.updates,
            });
        }
        // dL/dQ is known in closed form: back-propagate it through sum(Q ⊙ G)
        let mut g = vec![0.0f32; (b + d_rows) * a_n];
        for (i, (&a, d)) in batch.actions.iter().zip(dq).enumerate() {
            g[i * a_n + a as usize] = d;
        }
        let (g_td, g_distill) = g.split_at_mut(b * a_n);
        let mut loss = loss + conservative_term(&q_vals[..b * a_n], batch, a_n, g_td)?;
        if let Some(d) = batch.distill.as_ref().filter(|_| d_rows > 0) {
            loss += distillation_term(&q_vals[b * a_n..], d, a_n, g_distill)?;
        }
        let g = Tensor::from_vec(g, (b + d_rows, a_n), &self.device)?;
        let grads = (q * g)?.sum_all()?.backward()?;
        let mut flat = collect_grads(&[self.online.params()], &grads)?;
        self.counters.last_penalty = match self.hook.as_mut() {
            Some(hook) => hook.add_gradients(&[self.online.params()], &mut flat)?,
            None => 0.0,
        };
        if let Some(max) = self.cfg.max_grad_norm {
            clip_grad_norm(&mut flat, max);
        }
        self.adam.step(&[self.online.params()], &flat)?;
        Ok(loss)
    }

    /// Trains for `episodes` episodes from a fresh reset of `env` (one *segment*); calls
    /// `on_episode` after each. Segments are the unit of exact resume: a run split into
    /// segments with a checkpoint between any two gives the same result as without.
    /// With several environments, episodes still running at the end of a segment are dropped.
    pub fn train_episodes(
        &mut self,
        env: &mut dyn VecEnvLike,
        episodes: u64,
        mut on_episode: impl FnMut(&EpisodeRecord),
    ) -> Result<()> {
        let net = &self.cfg.net;
        if env.obs_dim() != net.obs_dim
            || env.window_len() != net.window_len
            || env.num_actions() != net.outputs
        {
            return Err(AgentError::Env(format!(
                "environment has obs_dim {}, window {}, {} actions; the network expects {}, {}, {}",
                env.obs_dim(),
                env.window_len(),
                env.num_actions(),
                net.obs_dim,
                net.window_len,
                net.outputs
            )));
        }
        let n = env.num_envs();
        let seed = segment_seed(self.cfg.seed, self.counters.segments);
        self.counters.segments += 1;
        self.nstep.clear();
        let mut windows = env.reset(seed).map_err(AgentError::Env)?;
        let mut tracker = EpisodeTracker::new(n);
        let mut done = 0;
        while done < episodes {
            let actions = self.act(&windows, n)?;
            let step = env.step(&actions).map_err(AgentError::Env)?;
            self.observe(&windows, &actions, &step)?;
            for (env_index, total_reward, length) in tracker.record(&step) {
                if done == episodes {
                    break;
                }
                done += 1;
                self.counters.episodes += 1;
                on_episode(&EpisodeRecord {
                    episode: self.counters.episodes,
                    env_index,
                    total_reward,
                    length,
                    transitions: self.counters.transitions,
                    epsilon: self.epsilon(),
                    last_loss: self.counters.last_loss,
                    last_penalty: self.counters.last_penalty,
                });
            }
            windows = step.windows;
        }
        Ok(())
    }

    /// Writes everything needed to continue exactly: config, both networks, optimiser,
    /// replay, RNG and counters.
    pub fn save(&self, dir: &Path) -> Result<()> {
        checkpoint::AgentFiles {
            config: &self.cfg,
            nets: &[
                ("online", self.online.params()),
                ("target", self.target.params()),
            ],
            adam: &self.adam,
            optimised: &[self.online.params()],
            counters: &self.counters,
            rng: &self.rng,
        }
        .save(dir)?;
        crate::optim::save_map(
            &self.replay.state_tensors()?,
            &dir.join("replay.safetensors"),
        )
    }

    /// Restores an agent written by [`DqnAgent::save`].
    pub fn load(dir: &Path, device: &Device) -> Result<Self> {
        let cfg: DqnConfig = checkpoint::read_json(&dir.join("config.json"))?;
        let mut agent = DqnAgent::new(cfg, device)?;
        let nets = [
            ("online", agent.online.params()),
            ("target", agent.target.params()),
        ];
        (agent.counters, agent.rng) = checkpoint::load_agent_files(dir, &nets, &mut agent.adam)?;
        let replay_path = dir.join("replay.safetensors");
        agent.replay =
            ReplayBuffer::from_state(&crate::optim::load_map(&replay_path)?, &replay_path)?;
        Ok(agent)
    }
}

mod nstep;

#[cfg(test)]
mod tests;
