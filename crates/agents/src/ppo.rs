//! PPO (Schulman et al. 2017) with a GRU actor (categorical policy) and a GRU critic over
//! observation windows (paper Sect. 2.2/3), following SB3's PPO: GAE(λ) advantages,
//! clipped surrogate, optionally clipped value loss, entropy bonus, mini-batches of windows,
//! several epochs per rollout, per-mini-batch advantage normalisation, and truncated episodes
//! bootstrapped through the reward (r += γ V(o_final)).

use std::path::Path;

use candle_core::{Device, Tensor, D};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::checkpoint;
use crate::episode::{check_step, segment_seed, EpisodeRecord, EpisodeTracker};
use crate::error::{AgentError, Result};
use crate::hooks::UpdateHook;
use crate::network::{GruBackend, GruMlp, NetConfig, WindowNet};
use crate::optim::{clip_grad_norm, collect_grads, Adam, AdamConfig};
use crate::vec_env::VecEnvLike;

/// PPO settings (defaults of SB3's PPO unless the paper says otherwise).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PpoConfig {
    /// Actor network; `outputs` = number of actions.
    pub actor: NetConfig,
    /// Critic network; `outputs` must be 1.
    pub critic: NetConfig,
    pub backend: GruBackend,
    pub threads: usize,
    pub gamma: f64,
    pub gae_lambda: f64,
    pub clip_range: f64,
    /// Clip of the value change per update (SB3 `clip_range_vf`); `None` = unclipped.
    pub clip_range_vf: Option<f64>,
    pub ent_coef: f64,
    pub vf_coef: f64,
    pub max_grad_norm: Option<f64>,
    /// Steps per environment per rollout.
    pub n_steps: usize,
    /// Mini-batch size in windows.
    pub batch_size: usize,
    pub n_epochs: usize,
    pub normalize_advantage: bool,
    pub adam: AdamConfig,
    pub seed: u64,
    /// Rewards are multiplied by this before GAE and the value targets (reward scaling,
    /// Engstrom et al. 2020; Henderson et al. 2018): a positive factor leaves the optimal
    /// policy unchanged but keeps the critic's targets of order 1. Default 1 (none).
    #[serde(default = "one")]
    pub reward_scale: f64,
    /// Linear decay of the learning rate over a span of episodes (CleanRL's `anneal_lr`);
    /// `None` keeps `adam.lr` constant (SB3's default).
    #[serde(default)]
    pub lr_anneal: Option<LrAnneal>,
    /// Stop an update's epochs once a mini-batch's approximate KL to the rollout policy
    /// exceeds 1.5 x this (SB3's `target_kl`); `None` = always run `n_epochs`.
    #[serde(default)]
    pub target_kl: Option<f64>,
    /// Action prior of the initial policy (Rosman & Ramamoorthy 2012, the policy-side twin of
    /// DQN's `explore_default_prob`): the untrained actor picks `initial_default_action` with
    /// this probability and the others equally, whatever it observes (its head's weights are
    /// scaled by 0.01 as in CleanRL/SB3, its biases set to give these probabilities; with a
    /// branching actor, a product of one categorical per branch, each branch its part of the
    /// action). `None` = PyTorch's default initialisation (near-uniform, input-dependent).
    #[serde(default)]
    pub initial_default_prob: Option<f64>,
    #[serde(default)]
    pub initial_default_action: usize,
}

fn one() -> f64 {
    1.0
}

/// Learning rate falling linearly from `adam.lr` at `from_episode` to
/// `final_fraction * adam.lr` at `to_episode` (and staying there), evaluated before each
/// update from the episodes finished so far.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LrAnneal {
    pub from_episode: u64,
    pub to_episode: u64,
    /// Fraction of the initial rate left at the end (0 = CleanRL's decay to zero).
    #[serde(default)]
    pub final_fraction: f64,
}

impl LrAnneal {
    /// Linear decay over the next `episodes` episodes after `from_episode`, to zero.
    pub fn over(from_episode: u64, episodes: u64) -> Self {
        LrAnneal {
            from_episode,
            to_episode: from_episode + episodes,
            final_fraction: 0.0,
        }
    }

    /// Multiplier of the initial learning rate after `episodes_done` episodes.
    pub fn factor(&self, episodes_done: u64) -> f64 {
        let span = self.to_episode.saturating_sub(self.from_episode).max(1) as f64;
        let progress = episodes_done.saturating_sub(self.from_episode) as f64 / span;
        1.0 - progress.min(1.0) * (1.0 - self.final_fraction)
    }
}

impl PpoConfig {
    /// The defaults of `cropcrl train`: [`PpoConfig::paper_exact`] with
    /// - the rewards scaled by 0.01, so that the critic fits returns of order 1 instead of
    ///   ~700 (whose value loss would dominate the clipped gradient);
    /// - γ = 1 and λ = 1: an episode is a finite season scored by its undiscounted return, so
    ///   the advantage of a day's action is the season's return from that day minus the
    ///   critic's value. With SB3's γ 0.99 / λ 0.95 a harvest reward 100+ days away reaches an
    ///   early decision only through the critic's bootstrapped values, whose errors drove the
    ///   policy to over- or under-fertilise (docs/training.md).
    ///
    /// (`cropcrl train` also decays the learning rate over the run by default.)
    pub fn paper(obs_dim: usize, num_actions: usize) -> Self {
        PpoConfig {
            reward_scale: 0.01,
            gamma: 1.0,
            gae_lambda: 1.0,
            ..Self::paper_exact(obs_dim, num_actions)
        }
    }

    /// GRU(64) + Linear(64) + ReLU actor and critic (paper), SB3 defaults otherwise
    /// (lr 3e-4, 2048 steps, batch 64, 10 epochs, γ 0.99, λ 0.95, clip 0.2, vf 0.5, grad 0.5),
    /// no reward scaling (`cropcrl train --preset paper`).
    pub fn paper_exact(obs_dim: usize, num_actions: usize) -> Self {
        PpoConfig {
            actor: NetConfig::paper(obs_dim, num_actions),
            critic: NetConfig::paper(obs_dim, 1),
            backend: GruBackend::Fused,
            threads: 2,
            gamma: 0.99,
            gae_lambda: 0.95,
            clip_range: 0.2,
            clip_range_vf: None,
            ent_coef: 0.0,
            vf_coef: 0.5,
            max_grad_norm: Some(0.5),
            n_steps: 2048,
            batch_size: 64,
            n_epochs: 10,
            normalize_advantage: true,
            adam: AdamConfig::with_lr(3e-4),
            seed: 0,
            reward_scale: 1.0,
            lr_anneal: None,
            target_kl: None,
            initial_default_prob: None,
            initial_default_action: 0,
        }
    }

    pub fn validate(&self) -> Result<()> {
        self.actor.validate()?;
        self.critic.validate()?;
        self.adam.validate()?;
        if self.critic.outputs != 1 {
            return Err(AgentError::config(
                "critic.outputs",
                "the critic has one output",
            ));
        }
        if self.actor.obs_dim != self.critic.obs_dim
            || self.actor.window_len != self.critic.window_len
        {
            return Err(AgentError::config(
                "critic",
                "actor and critic must see the same windows",
            ));
        }
        for (field, v) in [("gamma", self.gamma), ("gae_lambda", self.gae_lambda)] {
            if !(0.0..=1.0).contains(&v) {
                return Err(AgentError::config(
                    field,
                    format!("must be in [0, 1], got {v}"),
                ));
            }
        }
        if !(self.reward_scale.is_finite() && self.reward_scale > 0.0) {
            return Err(AgentError::config(
                "reward_scale",
                format!("must be a finite number > 0, got {}", self.reward_scale),
            ));
        }
        if self.clip_range <= 0.0 {
            return Err(AgentError::config("clip_range", "must be > 0"));
        }
        if let Some(kl) = self.target_kl {
            if !(kl.is_finite() && kl > 0.0) {
                return Err(AgentError::config(
                    "target_kl",
                    format!("must be a finite number > 0, got {kl}"),
                ));
            }
        }
        if let Some(p) = self.initial_default_prob {
            if !(p > 0.0 && p < 1.0) || self.initial_default_action >= self.actor.outputs {
                return Err(AgentError::config(
                    "initial_default_prob",
                    format!(
                        "needs a probability in (0, 1) and an action below {}, got {p} for action {}",
                        self.actor.outputs, self.initial_default_action
                    ),
                ));
            }
        }
        if let Some(a) = &self.lr_anneal {
            if a.to_episode <= a.from_episode || !(0.0..=1.0).contains(&a.final_fraction) {
                return Err(AgentError::config(
                    "lr_anneal",
                    format!(
                        "needs to_episode > from_episode and final_fraction in [0, 1], got {a:?}"
                    ),
                ));
            }
        }
        for (field, v) in [
            ("n_steps", self.n_steps),
            ("batch_size", self.batch_size),
            ("n_epochs", self.n_epochs),
            ("threads", self.threads),
        ] {
            if v == 0 {
                return Err(AgentError::config(field, "must be at least 1"));
            }
        }
        Ok(())
    }
}

/// Counters of a PPO run (checkpointed).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PpoCounters {
    pub transitions: u64,
    pub rollouts: u64,
    pub updates: u64,
    pub episodes: u64,
    pub segments: u64,
    /// NaN before the first update.
    #[serde(deserialize_with = "crate::checkpoint::f64_or_nan")]
    pub last_loss: f64,
    /// The update hook's penalty at the last update (0 without one; absent in old checkpoints).
    #[serde(default)]
    pub last_penalty: f64,
}

/// Statistics of one rollout's update (means over mini-batches).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PpoStats {
    pub policy_loss: f64,
    pub value_loss: f64,
    pub entropy: f64,
    pub approx_kl: f64,
    pub clip_fraction: f64,
}

/// One rollout, step-major: index = step * num_envs + env.
#[derive(Clone, Debug, Default)]
pub struct Rollout {
    pub windows: Vec<f32>,
    pub actions: Vec<u32>,
    pub log_probs: Vec<f32>,
    pub values: Vec<f32>,
    /// Rewards, plus γ V(o_final) on truncated steps.
    pub rewards: Vec<f32>,
    /// The episode ended at this step (terminated or truncated).
    pub dones: Vec<bool>,
    pub advantages: Vec<f32>,
    pub returns: Vec<f32>,
}

/// GAE(λ): fills `advantages` and `returns` from rewards, values, dones and the values of the
/// windows after the last step (`last_values`, one per env).
pub fn compute_gae(r: &mut Rollout, num_envs: usize, last_values: &[f32], gamma: f64, lambda: f64) {
    let len = r.rewards.len();
    let steps = len / num_envs;
    let (g, l) = (gamma as f32, lambda as f32);
    r.advantages = vec![0.0; len];
    for (e, &last_value) in last_values.iter().enumerate().take(num_envs) {
        let mut gae = 0.0f32;
        for t in (0..steps).rev() {
            let i = t * num_envs + e;
            let next_value = if t + 1 == steps {
                last_value
            } else {
                r.values[i + num_envs]
            };
            let non_terminal = if r.dones[i] { 0.0 } else { 1.0 };
            let delta = r.rewards[i] + g * next_value * non_terminal - r.values[i];
            gae = delta + g * l * non_terminal * gae;
            r.advantages[i] = gae;
        }
    }
    r.returns = r
        .advantages
        .iter()
        .zip(&r.values)
        .map(|(a, v)| a + v)
        .collect();
}

/// A PPO agent: actor, critic, one Adam over both, RNG and counters.
pub struct PpoAgent {
    cfg: PpoConfig,
    actor: GruMlp,
    critic: GruMlp,
    adam: Adam,
    rng: ChaCha8Rng,
    counters: PpoCounters,
    device: Device,
    /// Continual-learning hook (extra gradient); not checkpointed.
    hook: Option<Box<dyn UpdateHook>>,
}

pub(crate) fn softmax_row(logits: &[f32]) -> Vec<f32> {
    let m = logits.iter().cloned().fold(f32::NEG_INFINITY, f32::max);
    let e: Vec<f32> = logits.iter().map(|v| (v - m).exp()).collect();
    let s: f32 = e.iter().sum();
    e.into_iter().map(|v| v / s).collect()
}

/// The action whose cumulative probability first exceeds `u` (the last one if rounding
/// leaves `u` beyond the total).
pub(crate) fn inverse_cdf(probs: &[f32], u: f32) -> usize {
    let mut acc = 0.0;
    for (j, &p) in probs.iter().enumerate() {
        acc += p;
        if u < acc {
            return j;
        }
    }
    probs.len() - 1
}

impl PpoAgent {
    pub fn new(cfg: PpoConfig, device: &Device) -> Result<Self> {
        cfg.validate()?;
        let actor = GruMlp::new(cfg.actor.clone(), cfg.seed, device)?
            .with_backend(cfg.backend)
            .with_threads(cfg.threads);
        if let Some(prob) = cfg.initial_default_prob {
            actor.set_softmax_prior(cfg.initial_default_action, prob, 0.01)?;
        }
        let critic = GruMlp::new(cfg.critic.clone(), cfg.seed ^ 0xC41_71C, device)?
            .with_backend(cfg.backend)
            .with_threads(cfg.threads);
        let adam = Adam::new(cfg.adam.clone(), &[actor.params(), critic.params()])?;
        let rng = ChaCha8Rng::seed_from_u64(segment_seed(cfg.seed, u64::MAX));
        Ok(PpoAgent {
            cfg,
            actor,
            critic,
            adam,
            rng,
            counters: PpoCounters {
                last_loss: f64::NAN,
                ..Default::default()
            },
            device: device.clone(),
            hook: None,
        })
    }

    /// Sets (or removes) the learning-rate decay; checkpointed with the config.
    pub fn set_lr_anneal(&mut self, anneal: Option<LrAnneal>) -> Result<()> {
        let mut cfg = self.cfg.clone();
        cfg.lr_anneal = anneal;
        cfg.validate()?;
        self.cfg = cfg;
        Ok(())
    }

    /// Restarts an active learning-rate decay over the next `episodes` episodes (a new task
    /// of a sequence); a constant rate stays constant.
    pub fn restart_lr_anneal(&mut self, episodes: u64) -> Result<()> {
        match self.cfg.lr_anneal {
            Some(a) => self.set_lr_anneal(Some(LrAnneal {
                from_episode: self.counters.episodes,
                to_episode: self.counters.episodes + episodes.max(1),
                ..a
            })),
            None => Ok(()),
        }
    }

    /// The learning rate of the next rollout's update.
    pub fn current_lr(&self) -> f64 {
        let base = self.cfg.adam.lr;
        match &self.cfg.lr_anneal {
            Some(a) => base * a.factor(self.counters.episodes),
            None => base,
        }
    }

    /// Installs (or removes) the update hook; returns the previous one.
    pub fn set_hook(&mut self, hook: Option<Box<dyn UpdateHook>>) -> Option<Box<dyn UpdateHook>> {
        std::mem::replace(&mut self.hook, hook)
    }

    pub fn config(&self) -> &PpoConfig {
        &self.cfg
    }
    pub fn counters(&self) -> &PpoCounters {
        &self.counters
    }
    pub fn actor(&self) -> &GruMlp {
        &self.actor
    }
    pub fn critic(&self) -> &GruMlp {
        &self.critic
    }

    /// Action probabilities `[n * actions]`.
    pub fn probabilities(&self, windows: &[f32], n: usize) -> Result<Vec<f32>> {
        let a = self.cfg.actor.outputs;
        let logits = self.actor.forward_values(windows, n)?;
        Ok(logits.chunks_exact(a).flat_map(softmax_row).collect())
    }

    /// Most probable actions (evaluation).
    pub fn greedy(&self, windows: &[f32], n: usize) -> Result<Vec<usize>> {
        let logits = self.actor.forward_values(windows, n)?;
        Ok(crate::episode::argmax_rows(&logits, self.cfg.actor.outputs))
    }

    /// State values `[n]`.
    pub fn values(&self, windows: &[f32], n: usize) -> Result<Vec<f32>> {
        self.critic.forward_values(windows, n)
    }

    /// Sampled actions and their log-probabilities.
    pub fn sample(&mut self, windows: &[f32], n: usize) -> Result<(Vec<usize>, Vec<f32>)> {
        let a = self.cfg.actor.outputs;
        let probs = self.probabilities(windows, n)?;
        let mut actions = Vec::with_capacity(n);
        let mut logps = Vec::with_capacity(n);
        for row in probs.chunks_exact(a) {
            let u: f32 = self.rng.random();
            let pick = inverse_cdf(row, u);
            actions.push(pick);
            logps.push(row[pick].max(1e-30).ln());
        }
        Ok((actions, logps))
    }

    /// Trains from a fresh reset of `env` (one segment, the unit of exact resume) until at
    /// least `episodes` episodes have finished, completing the rollout in progress.
    pub fn train_episodes(
        &mut self,
        env: &mut dyn VecEnvLike,
        episodes: u64,
        mut on_episode: impl FnMut(&EpisodeRecord),
    ) -> Result<()> {
        let net = &self.cfg.actor;
        if env.obs_dim() != net.obs_dim
            || env.window_len() != net.window_len
            || env.num_actions() != net.outputs
        {
            return Err(AgentError::Env(format!(
                "environment has obs_dim {}, window {}, {} actions; the actor expects {}, {}, {}",
                env.obs_dim(),
                env.window_len(),
                env.num_actions(),
                net.obs_dim,
                net.window_len,
                net.outputs
            )));
        }
        let n = env.num_envs();
        let w = env.window_size();
        let seed = segment_seed(self.cfg.seed, self.counters.segments);
        self.counters.segments += 1;
        let mut windows = env.reset(seed).map_err(AgentError::Env)?;
        let mut tracker = EpisodeTracker::new(n);
        let mut done = 0u64;
        while done < episodes {
            // the rate of this rollout's update, from the episodes before it (CleanRL)
            self.adam.set_lr(self.current_lr());
            let mut ro = Rollout::default();
            for _ in 0..self.cfg.n_steps {
                let (actions, logps) = self.sample(&windows, n)?;
                let values = self.values(&windows, n)?;
                let step = env.step(&actions).map_err(AgentError::Env)?;
                check_step(&step, n, w)?;
                let scale = self.cfg.reward_scale as f32;
                let mut rewards: Vec<f32> = step.rewards.iter().map(|r| r * scale).collect();
                let trunc: Vec<usize> = (0..n)
                    .filter(|&i| step.truncated[i] && !step.terminated[i])
                    .collect();
                if !trunc.is_empty() {
                    let final_windows: Vec<f32> = trunc
                        .iter()
                        .flat_map(|&i| step.next_windows[i * w..(i + 1) * w].iter().copied())
                        .collect();
                    let v_final = self.values(&final_windows, trunc.len())?;
                    for (k, &i) in trunc.iter().enumerate() {
                        rewards[i] += self.cfg.gamma as f32 * v_final[k];
                    }
                }
                ro.windows.extend_from_slice(&windows);
                ro.actions.extend(actions.iter().map(|&a| a as u32));
                ro.log_probs.extend(logps);
                ro.values.extend(values);
                ro.rewards.extend(rewards);
                ro.dones
                    .extend((0..n).map(|i| step.terminated[i] || step.truncated[i]));
                self.counters.transitions += n as u64;
                for (env_index, total_reward, length) in tracker.record(&step) {
                    done += 1;
                    self.counters.episodes += 1;
                    on_episode(&EpisodeRecord {
                        episode: self.counters.episodes,
                        env_index,
                        total_reward,
                        length,
                        transitions: self.counters.transitions,
                        epsilon: 0.0,
                        last_loss: self.counters.last_loss,
                        last_penalty: self.counters.last_penalty,
                    });
                }
                windows = step.windows;
            }
            let last_values = self.values(&windows, n)?;
            compute_gae(
                &mut ro,
                n,
                &last_values,
                self.cfg.gamma,
                self.cfg.gae_lambda,
            );
            self.update(&ro)?;
            self.counters.rollouts += 1;
        }
        Ok(())
    }

    /// `n_epochs` passes of shuffled mini-batches over a rollout.
    pub fn update(&mut self, ro: &Rollout) -> Result<PpoStats> {
        let total = ro.actions.len();
        let w = self.cfg.actor.window_size();
        let mut order: Vec<usize> = (0..total).collect();
        let mut stats = PpoStats::default();
        let mut count = 0.0;
        let kl_limit = self.cfg.target_kl.map(|kl| 1.5 * kl);
        'epochs: for _ in 0..self.cfg.n_epochs {
            order.shuffle(&mut self.rng);
            for mb in order.chunks(self.cfg.batch_size) {
                let (s, stepped) = self.minibatch_step(ro, mb, w, kl_limit)?;
                stats.policy_loss += s.policy_loss;
                stats.value_loss += s.value_loss;
                stats.entropy += s.entropy;
                stats.approx_kl += s.approx_kl;
                stats.clip_fraction += s.clip_fraction;
                count += 1.0;
                if !stepped {
                    break 'epochs;
                }
            }
        }
        for v in [
            &mut stats.policy_loss,
            &mut stats.value_loss,
            &mut stats.entropy,
            &mut stats.approx_kl,
            &mut stats.clip_fraction,
        ] {
            *v /= count;
        }
        self.counters.last_loss = stats.policy_loss + self.cfg.vf_coef * stats.value_loss;
        Ok(stats)
    }

    /// One gradient step on the mini-batch `idx`, unless its approximate KL to the rollout
    /// policy exceeds `kl_limit` (SB3's early stop, checked before the step); returns the
    /// mini-batch's statistics and whether the step was taken.
    fn minibatch_step(
        &mut self,
        ro: &Rollout,
        idx: &[usize],
        w: usize,
        kl_limit: Option<f64>,
    ) -> Result<(PpoStats, bool)> {
        let b = idx.len();
        let net = &self.cfg.actor;
        let dev = &self.device;
        let windows: Vec<f32> = idx
            .iter()
            .flat_map(|&i| ro.windows[i * w..(i + 1) * w].iter().copied())
            .collect();
        let mut adv: Vec<f32> = idx.iter().map(|&i| ro.advantages[i]).collect();
        if self.cfg.normalize_advantage && b > 1 {
            let mean = adv.iter().sum::<f32>() / b as f32;
            let var = adv.iter().map(|a| (a - mean) * (a - mean)).sum::<f32>() / (b as f32 - 1.0);
            let sd = var.sqrt() + 1e-8;
            adv.iter_mut().for_each(|a| *a = (*a - mean) / sd);
        }
        let x = Tensor::from_vec(windows, (b, net.window_len, net.obs_dim), dev)?;
        let actions = Tensor::from_vec(
            idx.iter().map(|&i| ro.actions[i]).collect::<Vec<u32>>(),
            (b, 1),
            dev,
        )?;
        let old_logp = Tensor::from_vec(
            idx.iter().map(|&i| ro.log_probs[i]).collect::<Vec<f32>>(),
            b,
            dev,
        )?;
        let old_v = Tensor::from_vec(
            idx.iter().map(|&i| ro.values[i]).collect::<Vec<f32>>(),
            b,
            dev,
        )?;
        let returns = Tensor::from_vec(
            idx.iter().map(|&i| ro.returns[i]).collect::<Vec<f32>>(),
            b,
            dev,
        )?;
        let adv = Tensor::from_vec(adv, b, dev)?;

        let logits = self.actor.forward(&x)?;
        let log_probs = candle_nn::ops::log_softmax(&logits, D::Minus1)?;
        let logp = log_probs.gather(&actions, 1)?.squeeze(1)?;
        let entropy = (log_probs.exp()? * &log_probs)?.sum(1)?.neg()?.mean_all()?;
        let log_ratio = (&logp - &old_logp)?;
        let ratio = log_ratio.exp()?;
        let c = self.cfg.clip_range;
        let surr1 = (&ratio * &adv)?;
        let surr2 = (ratio.clamp(1.0 - c, 1.0 + c)? * &adv)?;
        let policy_loss = surr1.minimum(&surr2)?.mean_all()?.neg()?;

        let values = self.critic.forward(&x)?.squeeze(1)?;
        let v_pred = match self.cfg.clip_range_vf {
            Some(cv) => (&old_v + (&values - &old_v)?.clamp(-cv, cv)?)?,
            None => values,
        };
        let value_loss = (&returns - &v_pred)?.sqr()?.mean_all()?;
        let loss = ((&policy_loss - (&entropy * self.cfg.ent_coef)?)?
            + (&value_loss * self.cfg.vf_coef)?)?;
        if !loss.to_scalar::<f32>()?.is_finite() {
            return Err(AgentError::NonFinite {
                what: "PPO loss",
                updates: self.counters.updates,
            });
        }
        let ratio_v = ratio.to_vec1::<f32>()?;
        let log_ratio_v = log_ratio.to_vec1::<f32>()?;
        let clipped = ratio_v
            .iter()
            .filter(|r| (**r as f64 - 1.0).abs() > c)
            .count();
        // SB3's approx_kl: mean((r - 1) - log r)
        let kl = ratio_v
            .iter()
            .zip(&log_ratio_v)
            .map(|(r, lr)| ((r - 1.0) - lr) as f64)
            .sum::<f64>()
            / b as f64;
        let stats = PpoStats {
            policy_loss: policy_loss.to_scalar::<f32>()? as f64,
            value_loss: value_loss.to_scalar::<f32>()? as f64,
            entropy: entropy.to_scalar::<f32>()? as f64,
            approx_kl: kl,
            clip_fraction: clipped as f64 / b as f64,
        };
        if kl_limit.is_some_and(|limit| kl > limit) {
            return Ok((stats, false));
        }
        let grads = loss.backward()?;
        let sets = [self.actor.params(), self.critic.params()];
        let mut flat = collect_grads(&sets, &grads)?;
        self.counters.last_penalty = match self.hook.as_mut() {
            Some(hook) => hook.add_gradients(&sets, &mut flat)?,
            None => 0.0,
        };
        if let Some(max) = self.cfg.max_grad_norm {
            clip_grad_norm(&mut flat, max);
        }
        self.adam.step(&sets, &flat)?;
        self.counters.updates += 1;
        Ok((stats, true))
    }

    /// Writes config, actor, critic, optimiser, RNG and counters.
    pub fn save(&self, dir: &Path) -> Result<()> {
        checkpoint::AgentFiles {
            config: &self.cfg,
            nets: &[
                ("actor", self.actor.params()),
                ("critic", self.critic.params()),
            ],
            adam: &self.adam,
            optimised: &[self.actor.params(), self.critic.params()],
            counters: &self.counters,
            rng: &self.rng,
        }
        .save(dir)
    }

    /// Restores an agent written by [`PpoAgent::save`].
    pub fn load(dir: &Path, device: &Device) -> Result<Self> {
        let cfg: PpoConfig = checkpoint::read_json(&dir.join("config.json"))?;
        let mut agent = PpoAgent::new(cfg, device)?;
        let nets = [
            ("actor", agent.actor.params()),
            ("critic", agent.critic.params()),
        ];
        (agent.counters, agent.rng) = checkpoint::load_agent_files(dir, &nets, &mut agent.adam)?;
        Ok(agent)
    }
}

#[cfg(test)]
mod tests;
