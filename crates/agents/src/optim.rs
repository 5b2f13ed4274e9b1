//! Adam (Kingma & Ba 2015, PyTorch's `torch.optim.Adam` update) on raw parameter data,
//! with global-norm gradient clipping and an optimiser state that checkpoints exactly.

use std::collections::HashMap;
use std::path::Path;

use candle_core::backprop::GradStore;
use candle_core::Tensor;
use serde::{Deserialize, Serialize};

use crate::error::{AgentError, Result};
use crate::params::ParamSet;

/// Adam hyper-parameters; `weight_decay` is PyTorch Adam's L2 term (0 = plain Adam).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AdamConfig {
    pub lr: f64,
    pub beta1: f64,
    pub beta2: f64,
    pub eps: f64,
    pub weight_decay: f64,
}

impl AdamConfig {
    /// PyTorch's defaults with learning rate `lr`.
    pub fn with_lr(lr: f64) -> Self {
        AdamConfig {
            lr,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
            weight_decay: 0.0,
        }
    }

    pub fn validate(&self) -> Result<()> {
        if !(self.lr > 0.0 && self.lr.is_finite()) {
            return Err(AgentError::config(
                "lr",
                format!("must be > 0, got {}", self.lr),
            ));
        }
        for (field, b) in [("beta1", self.beta1), ("beta2", self.beta2)] {
            if !(0.0..1.0).contains(&b) {
                return Err(AgentError::config(
                    field,
                    format!("must be in [0, 1), got {b}"),
                ));
            }
        }
        if self.eps <= 0.0 || self.weight_decay < 0.0 {
            return Err(AgentError::config(
                "eps/weight_decay",
                "eps > 0 and weight_decay >= 0",
            ));
        }
        Ok(())
    }
}

/// Adam over one or more parameter sets (e.g. actor and critic), in a fixed order.
pub struct Adam {
    cfg: AdamConfig,
    step: u64,
    m: Vec<Vec<f32>>,
    v: Vec<Vec<f32>>,
}

/// Flattened gradients in parameter order; zeros for parameters the loss does not touch.
pub fn collect_grads(sets: &[&ParamSet], grads: &GradStore) -> Result<Vec<Vec<f32>>> {
    let mut out = Vec::new();
    for set in sets {
        for var in set.vars() {
            match grads.get(var.as_tensor()) {
                Some(g) => out.push(g.flatten_all()?.to_vec1::<f32>()?),
                None => out.push(vec![0.0; var.elem_count()]),
            }
        }
    }
    Ok(out)
}

/// Scales gradients so their global L2 norm is at most `max_norm` (as PyTorch's
/// `clip_grad_norm_`); returns the norm before clipping.
pub fn clip_grad_norm(grads: &mut [Vec<f32>], max_norm: f64) -> f64 {
    let total: f64 = grads
        .iter()
        .flat_map(|g| g.iter())
        .map(|&x| (x as f64) * (x as f64))
        .sum::<f64>()
        .sqrt();
    let coef = max_norm / (total + 1e-6);
    if coef < 1.0 {
        let c = coef as f32;
        grads
            .iter_mut()
            .flat_map(|g| g.iter_mut())
            .for_each(|x| *x *= c);
    }
    total
}

impl Adam {
    pub fn new(cfg: AdamConfig, sets: &[&ParamSet]) -> Result<Self> {
        cfg.validate()?;
        let sizes: Vec<usize> = sets
            .iter()
            .flat_map(|s| s.vars().map(|v| v.elem_count()))
            .collect();
        Ok(Adam {
            cfg,
            step: 0,
            m: sizes.iter().map(|&n| vec![0.0; n]).collect(),
            v: sizes.iter().map(|&n| vec![0.0; n]).collect(),
        })
    }

    pub fn config(&self) -> &AdamConfig {
        &self.cfg
    }

    pub fn steps_taken(&self) -> u64 {
        self.step
    }

    /// Sets the learning rate (schedules).
    pub fn set_lr(&mut self, lr: f64) {
        self.cfg.lr = lr;
    }

    /// One Adam step: p -= lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps).
    pub fn step(&mut self, sets: &[&ParamSet], grads: &[Vec<f32>]) -> Result<()> {
        let vars: Vec<_> = sets.iter().flat_map(|s| s.vars()).collect();
        if vars.len() != grads.len() || vars.len() != self.m.len() {
            return Err(AgentError::shape(
                "adam parameter count",
                self.m.len(),
                grads.len(),
            ));
        }
        self.step += 1;
        let t = self.step as i32;
        let (b1, b2) = (self.cfg.beta1 as f32, self.cfg.beta2 as f32);
        let bc1 = 1.0 - self.cfg.beta1.powi(t);
        let bc2_sqrt = (1.0 - self.cfg.beta2.powi(t)).sqrt();
        let step_size = (self.cfg.lr / bc1) as f32;
        let (eps, wd) = (self.cfg.eps as f32, self.cfg.weight_decay as f32);
        let inv_bc2 = (1.0 / bc2_sqrt) as f32;
        for (k, var) in vars.iter().enumerate() {
            let g = &grads[k];
            let mut p = var.as_tensor().flatten_all()?.to_vec1::<f32>()?;
            if g.len() != p.len() {
                return Err(AgentError::shape("adam gradient", p.len(), g.len()));
            }
            let (m, v) = (&mut self.m[k], &mut self.v[k]);
            for i in 0..p.len() {
                let gi = g[i] + wd * p[i];
                m[i] = b1 * m[i] + (1.0 - b1) * gi;
                v[i] = b2 * v[i] + (1.0 - b2) * gi * gi;
                let denom = v[i].sqrt() * inv_bc2 + eps;
                p[i] -= step_size * m[i] / denom;
            }
            var.set(&Tensor::from_vec(p, var.shape(), var.device())?)?;
        }
        Ok(())
    }

    /// Moments as tensors `m.{k}` / `v.{k}` plus the step count, for checkpoints.
    pub fn state_tensors(&self, sets: &[&ParamSet]) -> Result<HashMap<String, Tensor>> {
        let vars: Vec<_> = sets.iter().flat_map(|s| s.vars()).collect();
        let mut map = HashMap::new();
        for (k, var) in vars.iter().enumerate() {
            map.insert(
                format!("m.{k}"),
                Tensor::from_slice(&self.m[k], var.shape(), var.device())?,
            );
            map.insert(
                format!("v.{k}"),
                Tensor::from_slice(&self.v[k], var.shape(), var.device())?,
            );
        }
        map.insert(
            "step".into(),
            Tensor::from_slice(&[self.step as i64], 1, &candle_core::Device::Cpu)?,
        );
        Ok(map)
    }

    /// Restores what [`Adam::state_tensors`] wrote.
    pub fn load_state(&mut self, map: &HashMap<String, Tensor>, source: &Path) -> Result<()> {
        let missing = |key: &str| AgentError::Checkpoint {
            path: source.to_path_buf(),
            message: format!("optimiser tensor {key} missing"),
        };
        for k in 0..self.m.len() {
            for (name, slot) in [("m", &mut self.m[k]), ("v", &mut self.v[k])] {
                let key = format!("{name}.{k}");
                let t = map.get(&key).ok_or_else(|| missing(&key))?;
                let vals = t.flatten_all()?.to_vec1::<f32>()?;
                if vals.len() != slot.len() {
                    return Err(AgentError::Checkpoint {
                        path: source.to_path_buf(),
                        message: format!(
                            "optimiser tensor {key}: {} values, expected {}",
                            vals.len(),
                            slot.len()
                        ),
                    });
                }
                *slot = vals;
            }
        }
        let step = map
            .get("step")
            .ok_or_else(|| missing("step"))?
            .to_vec1::<i64>()?;
        self.step = step.first().copied().unwrap_or(0).max(0) as u64;
        Ok(())
    }
}

/// Saves a tensor map as safetensors with the path in any error.
pub(crate) fn save_map(map: &HashMap<String, Tensor>, path: &Path) -> Result<()> {
    candle_core::safetensors::save(map, path).map_err(|e| AgentError::Checkpoint {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// Loads a safetensors file on the CPU with the path in any error.
pub(crate) fn load_map(path: &Path) -> Result<HashMap<String, Tensor>> {
    candle_core::safetensors::load(path, &candle_core::Device::Cpu).map_err(|e| {
        AgentError::Checkpoint {
            path: path.to_path_buf(),
            message: e.to_string(),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::{Device, Var};

    #[test]
    fn adam_matches_hand_computed_first_steps() {
        let mut set = ParamSet::new();
        set.push(
            "w",
            Var::from_slice(&[1.0f32, -2.0], 2, &Device::Cpu).unwrap(),
        )
        .unwrap();
        let mut adam = Adam::new(AdamConfig::with_lr(0.1), &[&set]).unwrap();
        adam.step(&[&set], &[vec![0.5, -4.0]]).unwrap();
        // first step moves each coordinate by lr * sign(g) (m̂ / sqrt(v̂) = ±1)
        let p = set.flat_values().unwrap();
        assert!(
            (p[0] - 0.9).abs() < 1e-6 && (p[1] + 1.9).abs() < 1e-6,
            "{p:?}"
        );
        adam.step(&[&set], &[vec![0.5, 0.0]]).unwrap();
        // second step, coordinate 1: m = 0.09*(-4)*... computed by hand
        let (b1, b2) = (0.9f64, 0.999f64);
        let m = b1 * (0.1 * -4.0) + 0.0;
        let v = b2 * (0.001 * 16.0) + 0.0;
        let delta = 0.1 / (1.0 - b1 * b1) * m / ((v / (1.0 - b2 * b2)).sqrt() + 1e-8);
        let p = set.flat_values().unwrap();
        assert!(
            (p[1] as f64 - (-1.9 - delta)).abs() < 1e-5,
            "{} vs {}",
            p[1],
            -1.9 - delta
        );
    }

    #[test]
    fn clipping_scales_to_max_norm() {
        let mut g = vec![vec![3.0f32], vec![4.0]];
        let norm = clip_grad_norm(&mut g, 1.0);
        assert!((norm - 5.0).abs() < 1e-9);
        assert!((g[0][0] - 0.6).abs() < 1e-5 && (g[1][0] - 0.8).abs() < 1e-5);
        let mut small = vec![vec![0.1f32]];
        clip_grad_norm(&mut small, 1.0);
        assert_eq!(small[0][0], 0.1);
    }

    #[test]
    fn rejects_bad_learning_rate() {
        let err = AdamConfig::with_lr(0.0).validate().unwrap_err().to_string();
        assert!(err.contains("lr"), "{err}");
    }
}
