//! Named parameters of a network as candle `Var`s, in a fixed order.
//!
//! The order is the order of creation, so flattening, gradient-norm sums and optimiser state
//! are deterministic. Names follow PyTorch's state-dict names (`gru.weight_ih_l0`, ...).

use std::collections::HashMap;
use std::path::Path;

use candle_core::{DType, Device, Storage, Tensor, Var};
use rand::Rng;

use crate::error::{AgentError, Result};
use crate::gru_op::cpu_slice;

/// An ordered list of named trainable tensors.
#[derive(Clone, Debug, Default)]
pub struct ParamSet {
    entries: Vec<(String, Var)>,
}

impl ParamSet {
    pub fn new() -> Self {
        ParamSet::default()
    }

    /// Adds a parameter; names must be unique.
    pub fn push(&mut self, name: impl Into<String>, var: Var) -> Result<()> {
        let name = name.into();
        if self.get(&name).is_some() {
            return Err(AgentError::config(
                "params",
                format!("duplicate parameter name {name}"),
            ));
        }
        self.entries.push((name, var));
        Ok(())
    }

    /// Adds a parameter with values drawn uniformly from `[-bound, bound]`.
    pub fn push_uniform(
        &mut self,
        name: &str,
        shape: &[usize],
        bound: f32,
        rng: &mut impl Rng,
        device: &Device,
    ) -> Result<()> {
        let len: usize = shape.iter().product();
        let values: Vec<f32> = (0..len).map(|_| rng.random_range(-bound..=bound)).collect();
        let var = Var::from_tensor(&Tensor::from_vec(values, shape, device)?)?;
        self.push(name, var)
    }

    pub fn iter(&self) -> impl Iterator<Item = (&str, &Var)> {
        self.entries.iter().map(|(n, v)| (n.as_str(), v))
    }

    pub fn vars(&self) -> impl Iterator<Item = &Var> {
        self.entries.iter().map(|(_, v)| v)
    }

    pub fn names(&self) -> Vec<&str> {
        self.entries.iter().map(|(n, _)| n.as_str()).collect()
    }

    pub fn get(&self, name: &str) -> Option<&Var> {
        self.entries.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }

    /// The parameter `name`, or a configuration error naming it.
    pub fn expect(&self, name: &str) -> Result<&Var> {
        self.get(name)
            .ok_or_else(|| AgentError::config("params", format!("missing parameter {name}")))
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Total number of scalars.
    pub fn num_scalars(&self) -> usize {
        self.entries.iter().map(|(_, v)| v.elem_count()).sum()
    }

    /// A copy with fresh `Var`s (a target network's parameters).
    pub fn deep_clone(&self) -> Result<ParamSet> {
        let mut out = ParamSet::new();
        for (name, var) in self.iter() {
            out.push(name, Var::from_tensor(&var.as_tensor().copy()?)?)?;
        }
        Ok(out)
    }

    fn check_same_layout(&self, other: &ParamSet) -> Result<()> {
        if self.names() != other.names() {
            return Err(AgentError::config(
                "params",
                format!(
                    "parameter names differ: {:?} vs {:?}",
                    self.names(),
                    other.names()
                ),
            ));
        }
        for ((name, a), (_, b)) in self.iter().zip(other.iter()) {
            if a.shape() != b.shape() {
                return Err(AgentError::config(
                    "params",
                    format!("{name}: shape {:?} vs {:?}", a.dims(), b.dims()),
                ));
            }
        }
        Ok(())
    }

    /// Hard copy: self := other (target-network update).
    pub fn copy_from(&self, other: &ParamSet) -> Result<()> {
        self.check_same_layout(other)?;
        for (a, b) in self.vars().zip(other.vars()) {
            a.set(&b.as_tensor().copy()?)?;
        }
        Ok(())
    }

    /// Polyak averaging: self := (1 - tau) self + tau other.
    pub fn polyak_from(&self, other: &ParamSet, tau: f64) -> Result<()> {
        self.check_same_layout(other)?;
        for (a, b) in self.vars().zip(other.vars()) {
            let mixed = ((a.as_tensor() * (1.0 - tau))? + (b.as_tensor() * tau)?)?;
            a.set(&mixed)?;
        }
        Ok(())
    }

    /// All values concatenated in parameter order.
    pub fn flat_values(&self) -> Result<Vec<f32>> {
        let mut out = Vec::with_capacity(self.num_scalars());
        for var in self.vars() {
            out.extend(var.as_tensor().flatten_all()?.to_vec1::<f32>()?);
        }
        Ok(out)
    }

    /// Name -> tensor map (for safetensors), with an optional name prefix.
    pub fn tensor_map(&self, prefix: &str) -> HashMap<String, Tensor> {
        self.iter()
            .map(|(n, v)| (format!("{prefix}{n}"), v.as_tensor().clone()))
            .collect()
    }

    /// Sets every parameter from `map[prefix + name]`; every name must be there with its shape.
    pub fn load_map(
        &self,
        map: &HashMap<String, Tensor>,
        prefix: &str,
        source: &Path,
    ) -> Result<()> {
        for (name, var) in self.iter() {
            let key = format!("{prefix}{name}");
            let t = map.get(&key).ok_or_else(|| AgentError::Checkpoint {
                path: source.to_path_buf(),
                message: format!("tensor {key} missing"),
            })?;
            if t.shape() != var.shape() || t.dtype() != DType::F32 {
                return Err(AgentError::Checkpoint {
                    path: source.to_path_buf(),
                    message: format!(
                        "tensor {key}: {:?} {:?}, expected {:?} f32",
                        t.dims(),
                        t.dtype(),
                        var.dims()
                    ),
                });
            }
            var.set(&t.to_device(var.device())?)?;
        }
        Ok(())
    }

    /// Writes the parameters as a safetensors file with PyTorch-style names.
    pub fn save_safetensors(&self, path: &Path) -> Result<()> {
        candle_core::safetensors::save(&self.tensor_map(""), path).map_err(|e| {
            AgentError::Checkpoint {
                path: path.to_path_buf(),
                message: e.to_string(),
            }
        })
    }

    /// Reads parameters written by [`ParamSet::save_safetensors`] (or by PyTorch).
    pub fn load_safetensors(&self, path: &Path) -> Result<()> {
        let device = self
            .entries
            .first()
            .map(|(_, v)| v.device().clone())
            .unwrap_or(Device::Cpu);
        let map =
            candle_core::safetensors::load(path, &device).map_err(|e| AgentError::Checkpoint {
                path: path.to_path_buf(),
                message: e.to_string(),
            })?;
        self.load_map(&map, "", path)
    }

    /// Runs `f` on the contiguous CPU data of every parameter, in order, without copying.
    pub fn with_slices<R>(&self, f: impl FnOnce(&[&[f32]]) -> R) -> Result<R> {
        let guards: Vec<_> = self
            .vars()
            .map(|v| v.as_tensor().storage_and_layout())
            .collect();
        let mut slices = Vec::with_capacity(guards.len());
        for (storage, layout) in &guards {
            match &**storage {
                Storage::Cpu(cpu) => slices.push(cpu_slice(cpu, layout)?),
                _ => {
                    return Err(AgentError::config(
                        "device",
                        "raw parameter access needs the CPU",
                    ))
                }
            }
        }
        Ok(f(&slices))
    }
}
