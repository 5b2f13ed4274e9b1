//! Checkpoint files: JSON for configuration and counters (with the RNG position), safetensors
//! for weights, optimiser moments and replay.

use std::path::Path;

use rand_chacha::ChaCha8Rng;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::error::{AgentError, Result};
use crate::optim::Adam;
use crate::params::ParamSet;

/// Exact position of a ChaCha8 generator.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RngState {
    pub seed: [u8; 32],
    pub stream: u64,
    /// 128-bit word position as a decimal string (JSON numbers are not that wide).
    pub word_pos: String,
}

impl RngState {
    pub fn of(rng: &ChaCha8Rng) -> Self {
        RngState {
            seed: rng.get_seed(),
            stream: rng.get_stream(),
            word_pos: rng.get_word_pos().to_string(),
        }
    }

    pub fn restore(&self, source: &Path) -> Result<ChaCha8Rng> {
        use rand::SeedableRng;
        let pos: u128 = self.word_pos.parse().map_err(|_| AgentError::Checkpoint {
            path: source.to_path_buf(),
            message: format!("rng.word_pos {:?} is not an integer", self.word_pos),
        })?;
        let mut rng = ChaCha8Rng::from_seed(self.seed);
        rng.set_stream(self.stream);
        rng.set_word_pos(pos);
        Ok(rng)
    }
}

/// Counters plus RNG of an agent.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct AgentState<C> {
    pub counters: C,
    pub rng: RngState,
}

/// Reads a number that JSON wrote as `null`: serde_json writes a NaN (a loss before the first
/// update) so, and it must read back as NaN for a checkpoint to resume.
pub(crate) fn f64_or_nan<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

pub(crate) fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|source| AgentError::Io {
        path: dir.to_path_buf(),
        source,
    })
}

pub(crate) fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    Ok(cropcrl_files::write_json(path, value)?)
}

pub(crate) fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|source| AgentError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| AgentError::Checkpoint {
        path: path.to_path_buf(),
        message: format!("line {}, column {}: {e}", e.line(), e.column()),
    })
}

/// The files every agent checkpoint has: `config.json`, one safetensors file per network
/// (`name.safetensors`), the optimiser's moments (of the networks it trains) and
/// `state.json` (counters and RNG).
pub(crate) struct AgentFiles<'a, C, K> {
    pub config: &'a C,
    pub nets: &'a [(&'a str, &'a ParamSet)],
    pub adam: &'a Adam,
    /// The parameter sets `adam` updates, in its order.
    pub optimised: &'a [&'a ParamSet],
    pub counters: &'a K,
    pub rng: &'a ChaCha8Rng,
}

impl<C: Serialize, K: Serialize + Clone> AgentFiles<'_, C, K> {
    pub(crate) fn save(&self, dir: &Path) -> Result<()> {
        create_dir(dir)?;
        write_json(&dir.join("config.json"), self.config)?;
        for (name, params) in self.nets {
            params.save_safetensors(&dir.join(format!("{name}.safetensors")))?;
        }
        crate::optim::save_map(
            &self.adam.state_tensors(self.optimised)?,
            &dir.join("optimizer.safetensors"),
        )?;
        let state = AgentState {
            counters: self.counters.clone(),
            rng: RngState::of(self.rng),
        };
        write_json(&dir.join("state.json"), &state)
    }
}

/// Loads what [`AgentFiles::save`] wrote into a fresh agent's networks and optimiser;
/// returns its counters and RNG.
pub(crate) fn load_agent_files<K: DeserializeOwned>(
    dir: &Path,
    nets: &[(&str, &ParamSet)],
    adam: &mut Adam,
) -> Result<(K, ChaCha8Rng)> {
    for (name, params) in nets {
        params.load_safetensors(&dir.join(format!("{name}.safetensors")))?;
    }
    let opt_path = dir.join("optimizer.safetensors");
    adam.load_state(&crate::optim::load_map(&opt_path)?, &opt_path)?;
    let state_path = dir.join("state.json");
    let state: AgentState<K> = read_json(&state_path)?;
    Ok((state.counters, state.rng.restore(&state_path)?))
}

#[cfg(test)]
mod tests {
    use crate::dqn::DqnCounters;
    use crate::ppo::PpoCounters;

    #[test]
    fn counters_before_the_first_update_read_back_with_their_nan_loss() {
        let dqn = DqnCounters {
            last_loss: f64::NAN,
            ..Default::default()
        };
        let text = serde_json::to_string(&dqn).unwrap();
        assert!(text.contains("\"last_loss\":null"), "{text}");
        let back: DqnCounters = serde_json::from_str(&text).unwrap();
        assert!(back.last_loss.is_nan());
        let ppo = PpoCounters {
            last_loss: 0.25,
            ..Default::default()
        };
        let back: PpoCounters =
            serde_json::from_str(&serde_json::to_string(&ppo).unwrap()).unwrap();
        assert_eq!(back, ppo);
    }
}
