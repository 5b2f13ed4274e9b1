//! Elastic Weight Consolidation (Kirkpatrick et al. 2017): after a task, the diagonal
//! empirical Fisher information F of the network parameters on samples of that task, and
//! the parameters θ* at that point; while later tasks are learned the loss gains
//! `sum_t lambda/2 * sum_i F_t,i (θ_i - θ*_t,i)^2`, whose gradient `lambda F (θ - θ*)` is
//! added to the loss gradient before clipping and the optimiser step.
//!
//! Empirical Fisher = mean over samples of the squared per-sample gradient of an objective
//! (agents' `fisher::diagonal_fisher`, one sample per backward pass):
//! - DQN (CRL-EQ), default [`DqnFisherObjective::QValue`]: the Q-value of the replayed
//!   action, F = E[(dQ(o, a)/dθ)^2] (the Fisher of a unit-variance Gaussian around Q): how
//!   sensitive the network's outputs are to each weight on the task's own states. It does
//!   not vanish when the Q-values of the actions are far apart, which the log-softmax
//!   alternatives do (softmax(Q) saturates at the greedy action when Q spans tens of reward
//!   units, as in the maize task), nor when the TD errors are small at convergence.
//!   Alternatives: `td-loss` (the agent's own Huber/MSE TD loss of each transition, with
//!   targets from the target network and gamma^n for n-step returns), `greedy-log-softmax`
//!   (log-softmax of Q at the greedy action: Q as policy logits) and `taken-log-softmax`
//!   (at the replayed action).
//! - PPO (CRL-EP): the actor's log-likelihood `log π(a|o)` of the sampled actions and the
//!   critic's value loss `(V(o) - y)^2` with the TD(0) target `y = r + γ V(o')`; both
//!   networks are penalised, each with its own Fisher (as the paper does).
//!
//! Several tasks: one penalty per finished task (default), or online EWC (Schwarz et al.
//! 2018): one running Fisher `F <- decay F + F_task` anchored at the latest parameters.
//! The Fisher and anchors are stored in the checkpoint (`ewc/penalties.safetensors`).

use std::collections::HashMap;
use std::path::Path;

use candle_core::{Tensor, D};
use cropcrl_agents::dqn::td_targets;
use cropcrl_agents::fisher::diagonal_fisher;
use cropcrl_agents::replay::ReplayBatch;
use cropcrl_agents::{DqnAgent, ParamSet, PpoAgent, TdLoss, WindowNet};
use serde::{Deserialize, Serialize};

use crate::error::{ContinualError, Result};
use crate::store;
use crate::strategy::{AgentMut, Strategy};

/// What the DQN's per-sample gradients are taken of.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DqnFisherObjective {
    TdLoss,
    #[default]
    QValue,
    GreedyLogSoftmax,
    TakenLogSoftmax,
}

impl std::str::FromStr for DqnFisherObjective {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "td-loss" => Ok(DqnFisherObjective::TdLoss),
            "q-value" => Ok(DqnFisherObjective::QValue),
            "greedy-log-softmax" => Ok(DqnFisherObjective::GreedyLogSoftmax),
            "taken-log-softmax" => Ok(DqnFisherObjective::TakenLogSoftmax),
            _ => Err(format!(
                "{s:?} is not a Fisher objective (q-value, td-loss, greedy-log-softmax, taken-log-softmax)"
            )),
        }
    }
}

fn default_lambda() -> f64 {
    100.0
}
fn default_samples() -> usize {
    10_000
}
fn default_objective() -> DqnFisherObjective {
    DqnFisherObjective::QValue
}

/// EWC settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EwcConfig {
    /// Penalty weight λ (default 100).
    #[serde(default = "default_lambda")]
    pub lambda: f64,
    /// Samples of a finished task the Fisher is estimated on (default 10 000).
    #[serde(default = "default_samples")]
    pub fisher_samples: usize,
    #[serde(default = "default_objective")]
    pub dqn_objective: DqnFisherObjective,
    /// `Some(decay)`: online EWC with this decay of the running Fisher; `None`: one penalty
    /// per finished task.
    #[serde(default)]
    pub online_decay: Option<f64>,
}

impl Default for EwcConfig {
    fn default() -> Self {
        EwcConfig {
            lambda: default_lambda(),
            fisher_samples: default_samples(),
            dqn_objective: default_objective(),
            online_decay: None,
        }
    }
}

impl EwcConfig {
    pub fn validate(&self) -> Result<()> {
        if !(self.lambda.is_finite() && self.lambda >= 0.0) {
            return Err(ContinualError::config(
                "ewc lambda",
                format!("must be a finite number >= 0, got {}", self.lambda),
            ));
        }
        if self.fisher_samples == 0 {
            return Err(ContinualError::config(
                "fisher samples",
                "must be at least 1",
            ));
        }
        if let Some(d) = self.online_decay {
            if !(0.0..=1.0).contains(&d) {
                return Err(ContinualError::config(
                    "online ewc decay",
                    format!("must be in [0, 1], got {d}"),
                ));
            }
        }
        Ok(())
    }
}

/// Fisher and anchor of one consolidated task, one flat vector per parameter (in the
/// order the optimiser steps them).
#[derive(Clone, Debug, PartialEq)]
pub struct Penalty {
    pub fisher: Vec<Vec<f32>>,
    pub anchor: Vec<Vec<f32>>,
}

pub struct Ewc {
    cfg: EwcConfig,
    penalties: Vec<Penalty>,
}

#[derive(Serialize, Deserialize)]
struct EwcState {
    config: EwcConfig,
    penalties: usize,
}

impl Ewc {
    pub fn new(cfg: EwcConfig) -> Result<Self> {
        cfg.validate()?;
        Ok(Ewc {
            cfg,
            penalties: Vec::new(),
        })
    }

    pub fn penalties(&self) -> &[Penalty] {
        &self.penalties
    }

    /// The penalty's value at the parameters `sets` (no gradient).
    pub fn penalty_value(&self, sets: &[&ParamSet]) -> Result<f64> {
        let mut grads: Vec<Vec<f32>> = sets
            .iter()
            .flat_map(|s| s.vars().map(|v| vec![0.0; v.elem_count()]))
            .collect();
        self.penalty_gradients(sets, &mut grads)
    }

    fn penalty_gradients(&self, sets: &[&ParamSet], grads: &mut [Vec<f32>]) -> Result<f64> {
        let lambda = self.cfg.lambda as f32;
        let mut value = 0.0f64;
        for p in &self.penalties {
            if p.fisher.len() != grads.len() {
                return Err(ContinualError::config(
                    "ewc",
                    format!(
                        "penalty has {} parameters, the network {}",
                        p.fisher.len(),
                        grads.len()
                    ),
                ));
            }
        }
        let mut first = 0;
        for set in sets {
            let count = set.len();
            let penalties = &self.penalties;
            let grads = &mut grads[first..first + count];
            let offset = first;
            set.with_slices(|slices| -> Result<()> {
                for (j, theta) in slices.iter().enumerate() {
                    for p in penalties {
                        let (f, a) = (&p.fisher[offset + j], &p.anchor[offset + j]);
                        if f.len() != theta.len() || grads[j].len() != theta.len() {
                            return Err(ContinualError::config(
                                "ewc",
                                format!("parameter {} changed size", offset + j),
                            ));
                        }
                        for i in 0..theta.len() {
                            let d = theta[i] - a[i];
                            let fd = f[i] * d;
                            grads[j][i] += lambda * fd;
                            value += 0.5 * (lambda * fd * d) as f64;
                        }
                    }
                }
                Ok(())
            })??;
            first += count;
        }
        Ok(value)
    }

    fn consolidate(&mut self, fisher: Vec<Vec<f32>>, anchor: Vec<Vec<f32>>) {
        match (self.cfg.online_decay, self.penalties.first_mut()) {
            (Some(decay), Some(p)) => {
                for (old, new) in p.fisher.iter_mut().zip(&fisher) {
                    old.iter_mut()
                        .zip(new)
                        .for_each(|(o, n)| *o = decay as f32 * *o + n);
                }
                p.anchor = anchor;
            }
            _ => self.penalties.push(Penalty { fisher, anchor }),
        }
    }
}

/// Current values of every parameter of `sets`, one flat vector each.
pub fn parameter_values(sets: &[&ParamSet]) -> Result<Vec<Vec<f32>>> {
    let mut out = Vec::new();
    for set in sets {
        for var in set.vars() {
            out.push(var.as_tensor().flatten_all()?.to_vec1::<f32>()?);
        }
    }
    Ok(out)
}

/// Diagonal empirical Fisher of a DQN's online network on `samples`.
pub fn dqn_fisher(
    agent: &DqnAgent,
    samples: &ReplayBatch,
    objective: DqnFisherObjective,
) -> Result<Vec<Vec<f32>>> {
    let cfg = agent.config();
    let a_n = cfg.net.outputs;
    let n = samples.actions.len();
    let actions: Vec<usize> = samples.actions.iter().map(|&a| a as usize).collect();
    let mut k = 0usize;
    let fisher = match objective {
        DqnFisherObjective::GreedyLogSoftmax => diagonal_fisher(
            agent.online(),
            &samples.windows,
            n,
            1,
            cropcrl_agents::fisher::log_prob_of_greedy,
        )?,
        DqnFisherObjective::TakenLogSoftmax => {
            diagonal_fisher(agent.online(), &samples.windows, n, 1, |out| {
                let a = actions[k];
                k += 1;
                candle_nn::ops::log_softmax(out, D::Minus1)?
                    .narrow(1, a, 1)?
                    .sum_all()
            })?
        }
        DqnFisherObjective::QValue => {
            diagonal_fisher(agent.online(), &samples.windows, n, 1, |out| {
                let a = actions[k];
                k += 1;
                out.narrow(1, a, 1)?.sum_all()
            })?
        }
        DqnFisherObjective::TdLoss => {
            let q_next = agent.target().forward_values(&samples.next_windows, n)?;
            let q_next_online = if cfg.double_dqn {
                Some(agent.online().forward_values(&samples.next_windows, n)?)
            } else {
                None
            };
            // the agent's reward scaling, where it has one (rewards enter its targets scaled)
            let scale = serde_json::to_value(cfg)
                .ok()
                .and_then(|v| v.get("reward_scale").and_then(|s| s.as_f64()))
                .unwrap_or(1.0) as f32;
            let rewards: Vec<f32> = samples.rewards.iter().map(|r| r * scale).collect();
            let y = td_targets(
                &rewards,
                &samples.terminated,
                &q_next,
                q_next_online.as_deref(),
                a_n,
                // replayed rewards are n-step returns, bootstrapped n steps later
                cfg.gamma.powi(cfg.n_step as i32),
            );
            let q = agent.online().forward_values(&samples.windows, n)?;
            // dLoss/dQ(o, a) of each sample: the per-sample gradient is this times dQ/dθ
            let coef: Vec<f64> = (0..n)
                .map(|i| {
                    let d = (q[i * a_n + actions[i]] - y[i]) as f64;
                    match cfg.loss {
                        TdLoss::Huber => d.clamp(-1.0, 1.0),
                        TdLoss::Mse => 2.0 * d,
                    }
                })
                .collect();
            diagonal_fisher(agent.online(), &samples.windows, n, 1, |out| {
                let i = k;
                k += 1;
                out.narrow(1, actions[i], 1)?.sum_all()? * coef[i]
            })?
        }
    };
    Ok(fisher)
}

/// Diagonal empirical Fisher of a PPO agent: actor (log-likelihood of the sampled
/// actions) then critic (TD(0) value loss), in the optimiser's order.
pub fn ppo_fisher(agent: &PpoAgent, samples: &ReplayBatch) -> Result<Vec<Vec<f32>>> {
    let n = samples.actions.len();
    let actions: Vec<usize> = samples.actions.iter().map(|&a| a as usize).collect();
    let mut k = 0usize;
    let mut fisher = diagonal_fisher(agent.actor(), &samples.windows, n, 1, |out| {
        let a = actions[k];
        k += 1;
        candle_nn::ops::log_softmax(out, D::Minus1)?
            .narrow(1, a, 1)?
            .sum_all()
    })?;
    let gamma = agent.config().gamma as f32;
    let v = agent.values(&samples.windows, n)?;
    let v_next = agent.values(&samples.next_windows, n)?;
    let coef: Vec<f64> = (0..n)
        .map(|i| {
            let y = samples.rewards[i] + gamma * (1.0 - samples.terminated[i]) * v_next[i];
            2.0 * (v[i] - y) as f64
        })
        .collect();
    let mut k = 0usize;
    let critic = diagonal_fisher(agent.critic(), &samples.windows, n, 1, |out: &Tensor| {
        let i = k;
        k += 1;
        out.sum_all()? * coef[i]
    })?;
    fisher.extend(critic);
    Ok(fisher)
}

impl Strategy for Ewc {
    fn name(&self) -> &'static str {
        "ewc"
    }

    fn add_gradients(&mut self, sets: &[&ParamSet], grads: &mut [Vec<f32>]) -> Result<f64> {
        if self.penalties.is_empty() || self.cfg.lambda == 0.0 {
            return Ok(0.0);
        }
        self.penalty_gradients(sets, grads)
    }

    fn samples_wanted(&self) -> usize {
        self.cfg.fisher_samples
    }

    fn after_task(
        &mut self,
        agent: AgentMut<'_>,
        _task: usize,
        samples: &ReplayBatch,
    ) -> Result<()> {
        if samples.actions.is_empty() {
            return Err(ContinualError::config(
                "ewc",
                "no samples of the finished task to estimate the Fisher information on",
            ));
        }
        let (fisher, anchor) = match agent {
            AgentMut::Dqn(a) => (
                dqn_fisher(a, samples, self.cfg.dqn_objective)?,
                parameter_values(&[a.online().params()])?,
            ),
            AgentMut::Ppo(a) => (
                ppo_fisher(a, samples)?,
                parameter_values(&[a.actor().params(), a.critic().params()])?,
            ),
        };
        self.consolidate(fisher, anchor);
        Ok(())
    }

    fn save(&self, dir: &Path) -> Result<()> {
        let mut map = HashMap::new();
        for (t, p) in self.penalties.iter().enumerate() {
            for (k, (f, a)) in p.fisher.iter().zip(&p.anchor).enumerate() {
                map.insert(format!("{t}.fisher.{k}"), store::vector(f)?);
                map.insert(format!("{t}.anchor.{k}"), store::vector(a)?);
            }
        }
        if !map.is_empty() {
            store::save_tensors(&dir.join("penalties.safetensors"), &map)?;
        }
        store::write_json(
            &dir.join("ewc.json"),
            &EwcState {
                config: self.cfg.clone(),
                penalties: self.penalties.len(),
            },
        )
    }

    fn load(&mut self, dir: &Path) -> Result<()> {
        let state: EwcState = store::read_json(&dir.join("ewc.json"))?;
        self.penalties.clear();
        if state.penalties == 0 {
            return Ok(());
        }
        let path = dir.join("penalties.safetensors");
        let map = store::load_tensors(&path)?;
        for t in 0..state.penalties {
            let mut p = Penalty {
                fisher: Vec::new(),
                anchor: Vec::new(),
            };
            let mut k = 0;
            while map.contains_key(&format!("{t}.fisher.{k}")) {
                p.fisher
                    .push(store::take_vector(&map, &format!("{t}.fisher.{k}"), &path)?);
                p.anchor
                    .push(store::take_vector(&map, &format!("{t}.anchor.{k}"), &path)?);
                k += 1;
            }
            if k == 0 {
                return Err(ContinualError::file(&path, format!("penalty {t} missing")));
            }
            self.penalties.push(p);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::Device;
    use cropcrl_agents::network::NetConfig;
    use cropcrl_agents::{DqnConfig, PpoConfig};

    fn small_net(outputs: usize) -> NetConfig {
        NetConfig {
            obs_dim: 3,
            window_len: 2,
            gru_hidden: 4,
            mlp_hidden: vec![5],
            outputs,
            dueling: false,
            branches: Vec::new(),
        }
    }

    fn samples(n: usize, w: usize) -> ReplayBatch {
        ReplayBatch {
            windows: (0..n * w).map(|i| ((i * 7) % 5) as f32 / 4.0).collect(),
            next_windows: (0..n * w).map(|i| ((i * 3) % 7) as f32 / 6.0).collect(),
            actions: (0..n).map(|i| (i % 3) as u32).collect(),
            rewards: (0..n).map(|i| i as f32 * 0.5).collect(),
            terminated: (0..n).map(|i| (i % 4 == 0) as u8 as f32).collect(),
            conservative: Vec::new(),
            distill: None,
        }
    }

    #[test]
    fn penalty_gradient_is_lambda_f_times_the_drift_and_survives_a_checkpoint() {
        let mut cfg = DqnConfig::paper(3, 3);
        cfg.net = small_net(3);
        let agent = DqnAgent::new(cfg, &Device::Cpu).unwrap();
        let batch = samples(12, 6);
        let mut ewc = Ewc::new(EwcConfig {
            lambda: 3.0,
            ..EwcConfig::default()
        })
        .unwrap();
        for objective in [
            DqnFisherObjective::QValue,
            DqnFisherObjective::TdLoss,
            DqnFisherObjective::GreedyLogSoftmax,
            DqnFisherObjective::TakenLogSoftmax,
        ] {
            let f = dqn_fisher(&agent, &batch, objective).unwrap();
            assert_eq!(f.len(), agent.online().params().len());
            assert!(f.iter().flatten().all(|v| *v >= 0.0 && v.is_finite()));
            assert!(f.iter().flatten().any(|v| *v > 0.0), "{objective:?}");
        }
        let sets = [agent.online().params()];
        let theta = parameter_values(&sets).unwrap();
        let fisher: Vec<Vec<f32>> = theta
            .iter()
            .map(|p| (0..p.len()).map(|i| 0.1 * (i % 3) as f32).collect())
            .collect();
        let anchor: Vec<Vec<f32>> = theta
            .iter()
            .map(|p| p.iter().map(|v| v - 0.5).collect())
            .collect();
        ewc.consolidate(fisher.clone(), anchor);
        // at θ = θ* + 0.5: gradient λ F 0.5, value λ/2 Σ F 0.25
        let mut grads: Vec<Vec<f32>> = theta.iter().map(|p| vec![1.0; p.len()]).collect();
        let value = ewc.add_gradients(&sets, &mut grads).unwrap();
        for (g, f) in grads.iter().flatten().zip(fisher.iter().flatten()) {
            assert!((g - (1.0 + 3.0 * f * 0.5)).abs() < 1e-5);
        }
        let expected: f64 = fisher
            .iter()
            .flatten()
            .map(|f| 1.5 * *f as f64 * 0.25)
            .sum();
        assert!(
            (value - expected).abs() < 1e-4 * expected.max(1.0),
            "{value} vs {expected}"
        );
        let dir = tempfile::tempdir().unwrap();
        ewc.save(dir.path()).unwrap();
        let mut back = Ewc::new(EwcConfig::default()).unwrap();
        back.load(dir.path()).unwrap();
        assert_eq!(back.penalties(), ewc.penalties());
        // a second task adds a second penalty; online EWC keeps one, decayed
        ewc.consolidate(fisher.clone(), theta.clone());
        assert_eq!(ewc.penalties().len(), 2);
        let mut online = Ewc::new(EwcConfig {
            online_decay: Some(0.5),
            ..EwcConfig::default()
        })
        .unwrap();
        online.consolidate(fisher.clone(), theta.clone());
        online.consolidate(fisher.clone(), theta.clone());
        assert_eq!(online.penalties().len(), 1);
        assert!((online.penalties()[0].fisher[0][1] - 1.5 * fisher[0][1]).abs() < 1e-6);
    }

    #[test]
    fn ppo_fisher_covers_actor_then_critic() {
        let mut cfg = PpoConfig::paper(3, 3);
        cfg.actor = small_net(3);
        cfg.critic = small_net(1);
        let agent = PpoAgent::new(cfg, &Device::Cpu).unwrap();
        let f = ppo_fisher(&agent, &samples(10, 6)).unwrap();
        let (na, nc) = (agent.actor().params().len(), agent.critic().params().len());
        assert_eq!(f.len(), na + nc);
        assert!(f[..na].iter().flatten().any(|v| *v > 0.0));
        assert!(f[na..].iter().flatten().any(|v| *v > 0.0));
        let e = Ewc::new(EwcConfig {
            lambda: -1.0,
            ..EwcConfig::default()
        })
        .err()
        .unwrap()
        .to_string();
        assert!(e.contains("lambda"), "{e}");
    }
}
