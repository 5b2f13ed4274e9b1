//! Either agent behind one type: what training loops (`cropcrl train`, the continual
//! sequences) need of a DQN or a PPO agent without caring which it is.

use std::path::Path;

use candle_core::Device;

use crate::episode::{evaluate, EpisodeRecord};
use crate::error::Result;
use crate::hooks::UpdateHook;
use crate::network::WindowNet;
use crate::params::ParamSet;
use crate::policy::PolicyKind;
use crate::vec_env::VecEnvLike;
use crate::{DqnAgent, DqnConfig, PpoAgent, PpoConfig};

/// The weights that make an agent's policy, copied out of it (DQN: online and target
/// networks; PPO: actor and critic), to be put back with [`Learner::restore`].
pub struct PolicySnapshot(Vec<ParamSet>);

/// A DQN or a PPO agent (boxed: both are large).
pub enum Learner {
    Dqn(Box<DqnAgent>),
    Ppo(Box<PpoAgent>),
}

impl Learner {
    pub fn dqn(cfg: DqnConfig) -> Result<Learner> {
        Ok(Learner::Dqn(Box::new(DqnAgent::new(cfg, &Device::Cpu)?)))
    }

    pub fn ppo(cfg: PpoConfig) -> Result<Learner> {
        Ok(Learner::Ppo(Box::new(PpoAgent::new(cfg, &Device::Cpu)?)))
    }

    /// A fresh agent of `kind` from its configuration as JSON (a run's `config.json` part).
    pub fn from_config(kind: PolicyKind, config: serde_json::Value) -> Result<Learner> {
        let bad = |e: serde_json::Error| crate::AgentError::config("agent", e.to_string());
        match kind {
            PolicyKind::Dqn => Learner::dqn(serde_json::from_value(config).map_err(bad)?),
            PolicyKind::Ppo => Learner::ppo(serde_json::from_value(config).map_err(bad)?),
        }
    }

    pub fn kind(&self) -> PolicyKind {
        match self {
            Learner::Dqn(_) => PolicyKind::Dqn,
            Learner::Ppo(_) => PolicyKind::Ppo,
        }
    }

    /// Restores a checkpoint written by [`Learner::save`].
    pub fn load(kind: PolicyKind, dir: &Path) -> Result<Learner> {
        Ok(match kind {
            PolicyKind::Dqn => Learner::Dqn(Box::new(DqnAgent::load(dir, &Device::Cpu)?)),
            PolicyKind::Ppo => Learner::Ppo(Box::new(PpoAgent::load(dir, &Device::Cpu)?)),
        })
    }

    pub fn save(&self, dir: &Path) -> Result<()> {
        match self {
            Learner::Dqn(a) => a.save(dir),
            Learner::Ppo(a) => a.save(dir),
        }
    }

    /// Episodes trained so far.
    pub fn episodes(&self) -> u64 {
        match self {
            Learner::Dqn(a) => a.counters().episodes,
            Learner::Ppo(a) => a.counters().episodes,
        }
    }

    pub fn set_hook(&mut self, hook: Option<Box<dyn UpdateHook>>) {
        match self {
            Learner::Dqn(a) => a.set_hook(hook),
            Learner::Ppo(a) => a.set_hook(hook),
        };
    }

    pub fn train(
        &mut self,
        env: &mut dyn VecEnvLike,
        episodes: u64,
        on_episode: impl FnMut(&EpisodeRecord),
    ) -> Result<()> {
        match self {
            Learner::Dqn(a) => a.train_episodes(env, episodes, on_episode),
            Learner::Ppo(a) => a.train_episodes(env, episodes, on_episode),
        }
    }

    /// Greedy actions (argmax Q, or the most probable action), one per window.
    pub fn greedy(&self, windows: &[f32], n: usize) -> Result<Vec<usize>> {
        match self {
            Learner::Dqn(a) => a.greedy(windows, n),
            Learner::Ppo(a) => a.greedy(windows, n),
        }
    }

    /// Mean total reward of the greedy policy over `episodes` episodes from `seed`.
    pub fn evaluate(&self, env: &mut dyn VecEnvLike, episodes: usize, seed: u64) -> Result<f64> {
        let totals = evaluate(env, episodes, seed, |w, n| self.greedy(w, n))?;
        Ok(totals.iter().sum::<f64>() / totals.len().max(1) as f64)
    }

    /// DQN: Adam's learning rate from now on (a later task's); PPO's rate follows its decay
    /// over each task and is not set this way (an error).
    pub fn set_lr(&mut self, lr: f64) -> Result<()> {
        self.dqn_for(
            "later task learning rate",
            "applies to DQN, not PPO (whose rate decays over each task)",
        )?
        .set_lr(lr)
    }

    /// DQN: empties the replay (a new task learns from its own transitions); PPO keeps no
    /// replay (an error).
    pub fn clear_replay(&mut self) -> Result<()> {
        self.dqn_for(
            "fresh replay each task",
            "applies to DQN (a replay buffer), not PPO",
        )?
        .clear_replay();
        Ok(())
    }

    /// DQN: starts epsilon's schedule again (a new task); PPO explores by its policy's
    /// entropy and has nothing to restart (an error).
    pub fn restart_exploration(&mut self) -> Result<()> {
        self.dqn_for(
            "explore each task",
            "applies to DQN (epsilon-greedy), not PPO",
        )?
        .restart_exploration();
        Ok(())
    }

    /// The DQN agent, for a setting only DQN has (`option`; `why` says so for PPO).
    fn dqn_for(&mut self, option: &'static str, why: &str) -> Result<&mut DqnAgent> {
        match self {
            Learner::Dqn(a) => Ok(a),
            Learner::Ppo(_) => Err(crate::AgentError::config(option, why)),
        }
    }

    fn networks(&self) -> [&ParamSet; 2] {
        match self {
            Learner::Dqn(a) => [a.online().params(), a.target().params()],
            Learner::Ppo(a) => [a.actor().params(), a.critic().params()],
        }
    }

    /// A copy of the policy's weights as they are now (the optimiser, replay and counters
    /// are not part of it).
    pub fn snapshot(&self) -> Result<PolicySnapshot> {
        let sets = self.networks().into_iter().map(ParamSet::deep_clone);
        Ok(PolicySnapshot(sets.collect::<Result<_>>()?))
    }

    /// Puts the weights of `snapshot` (taken from this agent) back; training goes on from
    /// them with the optimiser, replay and counters as they are.
    pub fn restore(&mut self, snapshot: &PolicySnapshot) -> Result<()> {
        for (p, s) in self.networks().into_iter().zip(&snapshot.0) {
            p.copy_from(s)?;
        }
        Ok(())
    }
}
