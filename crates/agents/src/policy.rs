//! A trained policy loaded from a checkpoint directory for acting only
//! (`cropcrl evaluate --policy`, `cropcrl simulate --policy`): the DQN online network
//! (argmax Q) or the PPO actor (most probable action).

use std::path::Path;

use candle_core::Device;

use crate::checkpoint::read_json;
use crate::dqn::DqnConfig;
use crate::episode::argmax_rows;
use crate::error::{AgentError, Result};
use crate::network::{GruMlp, NetConfig, WindowNet};
use crate::ppo::PpoConfig;

/// Which algorithm wrote the checkpoint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PolicyKind {
    Dqn,
    Ppo,
}

/// Greedy policy over observation windows.
pub struct GreedyPolicy {
    kind: PolicyKind,
    net: GruMlp,
}

impl GreedyPolicy {
    /// Reads `config.json` and the acting network's weights from a checkpoint directory
    /// written by [`crate::DqnAgent::save`] or [`crate::PpoAgent::save`].
    pub fn load(dir: &Path, device: &Device) -> Result<Self> {
        let config_path = dir.join("config.json");
        let value: serde_json::Value = read_json(&config_path)?;
        let is_ppo = value.get("actor").is_some();
        let as_config = |e: serde_json::Error| AgentError::Checkpoint {
            path: config_path.clone(),
            message: e.to_string(),
        };
        let (kind, net_cfg, backend, file): (PolicyKind, NetConfig, _, _) = if is_ppo {
            let cfg: PpoConfig = serde_json::from_value(value).map_err(as_config)?;
            (PolicyKind::Ppo, cfg.actor, cfg.backend, "actor.safetensors")
        } else {
            let cfg: DqnConfig = serde_json::from_value(value).map_err(as_config)?;
            (PolicyKind::Dqn, cfg.net, cfg.backend, "online.safetensors")
        };
        let net = GruMlp::new(net_cfg, 0, device)?.with_backend(backend);
        net.params().load_safetensors(&dir.join(file))?;
        Ok(GreedyPolicy { kind, net })
    }

    pub fn kind(&self) -> PolicyKind {
        self.kind
    }

    pub fn net(&self) -> &GruMlp {
        &self.net
    }

    /// One action per window.
    pub fn act(&self, windows: &[f32], n: usize) -> Result<Vec<usize>> {
        let out = self.net.forward_values(windows, n)?;
        Ok(argmax_rows(&out, self.net.config().outputs))
    }

    /// One action per window drawn from the PPO actor's categorical distribution, by
    /// inverting its CDF at `uniforms[i]` in [0, 1) (as `PpoAgent::sample` does in training).
    /// A DQN has no action distribution: error.
    pub fn sample(&self, windows: &[f32], n: usize, uniforms: &[f32]) -> Result<Vec<usize>> {
        if self.kind != PolicyKind::Ppo {
            return Err(AgentError::config(
                "policy",
                "only a PPO policy has an action distribution to sample (a DQN acts greedily)",
            ));
        }
        if uniforms.len() != n {
            return Err(AgentError::config(
                "uniforms",
                format!("one per window: {} for {n}", uniforms.len()),
            ));
        }
        let a = self.net.config().outputs;
        let logits = self.net.forward_values(windows, n)?;
        Ok(logits
            .chunks(a)
            .zip(uniforms)
            .map(|(row, &u)| crate::ppo::inverse_cdf(&crate::ppo::softmax_row(row), u))
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::NetConfig;
    use crate::{DqnAgent, PpoAgent};

    fn windows(n: usize, size: usize) -> Vec<f32> {
        (0..n * size)
            .map(|i| ((i * 37) % 11) as f32 / 5.0 - 1.0)
            .collect()
    }

    #[test]
    fn loads_dqn_and_ppo_checkpoints_and_acts_like_the_agent() {
        let net = NetConfig {
            obs_dim: 3,
            window_len: 4,
            gru_hidden: 8,
            mlp_hidden: vec![8],
            outputs: 5,
            dueling: false,
            branches: Vec::new(),
        };
        let dir = tempfile::tempdir().unwrap();
        let mut dqn_cfg = DqnConfig::paper(3, 5);
        dqn_cfg.net = net.clone();
        let dqn = DqnAgent::new(dqn_cfg, &Device::Cpu).unwrap();
        dqn.save(&dir.path().join("dqn")).unwrap();
        let mut ppo_cfg = PpoConfig::paper(3, 5);
        ppo_cfg.actor = net.clone();
        ppo_cfg.critic = NetConfig {
            outputs: 1,
            dueling: false,
            branches: Vec::new(),
            ..net.clone()
        };
        let ppo = PpoAgent::new(ppo_cfg, &Device::Cpu).unwrap();
        ppo.save(&dir.path().join("ppo")).unwrap();
        let w = windows(30, net.window_size());
        let p = GreedyPolicy::load(&dir.path().join("dqn"), &Device::Cpu).unwrap();
        assert_eq!(p.kind(), PolicyKind::Dqn);
        assert_eq!(p.act(&w, 30).unwrap(), dqn.greedy(&w, 30).unwrap());
        let p = GreedyPolicy::load(&dir.path().join("ppo"), &Device::Cpu).unwrap();
        assert_eq!(p.kind(), PolicyKind::Ppo);
        assert_eq!(p.act(&w, 30).unwrap(), ppo.greedy(&w, 30).unwrap());
        // sampling inverts the actor's CDF: u -> 0 gives the first action with mass, and
        // the frequencies follow the probabilities
        let probs = ppo.probabilities(&w[..net.window_size()], 1).unwrap();
        let draws = 2000;
        let u: Vec<f32> = (0..draws)
            .map(|i| (i as f32 + 0.5) / draws as f32)
            .collect();
        let one = w[..net.window_size()].repeat(draws);
        let picks = p.sample(&one, draws, &u).unwrap();
        for (k, &pk) in probs.iter().enumerate() {
            let freq = picks.iter().filter(|&&x| x == k).count() as f32 / draws as f32;
            assert!((freq - pk).abs() < 2e-3, "action {k}: {freq} vs {pk}");
        }
        let dqn_policy = GreedyPolicy::load(&dir.path().join("dqn"), &Device::Cpu).unwrap();
        let err = dqn_policy
            .sample(&w, 30, &[0.5; 30])
            .unwrap_err()
            .to_string();
        assert!(err.contains("PPO"), "{err}");
        let err = GreedyPolicy::load(&dir.path().join("missing"), &Device::Cpu)
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("config.json"), "{err}");
    }
}
