//! Files of the continual state: JSON settings and safetensors maps, written atomically
//! (a temporary file in the same folder, then a rename), errors naming the file.

use std::collections::HashMap;
use std::path::Path;

use candle_core::{Device, Tensor};
use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::error::{ContinualError, Result};

pub fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|source| ContinualError::Io {
        path: dir.to_path_buf(),
        source,
    })
}

/// Writes `bytes` to `path` atomically (a temporary file in the same folder, then a rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    Ok(cropcrl_files::write_atomic(path, bytes)?)
}

pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    Ok(cropcrl_files::write_json(path, value)?)
}

pub fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|source| ContinualError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| ContinualError::file(path, e.to_string()))
}

pub fn save_tensors(path: &Path, map: &HashMap<String, Tensor>) -> Result<()> {
    candle_core::safetensors::save(map, path).map_err(|e| ContinualError::file(path, e.to_string()))
}

pub fn load_tensors(path: &Path) -> Result<HashMap<String, Tensor>> {
    candle_core::safetensors::load(path, &Device::Cpu)
        .map_err(|e| ContinualError::file(path, e.to_string()))
}

/// A 1-D f32 tensor of `values`.
pub fn vector(values: &[f32]) -> Result<Tensor> {
    Ok(Tensor::from_slice(values, values.len(), &Device::Cpu)?)
}

/// The values of `map[key]`, or an error naming the file and the key.
pub fn take_vector(map: &HashMap<String, Tensor>, key: &str, path: &Path) -> Result<Vec<f32>> {
    let t = map
        .get(key)
        .ok_or_else(|| ContinualError::file(path, format!("tensor {key} missing")))?;
    Ok(t.flatten_all()?.to_vec1::<f32>()?)
}
