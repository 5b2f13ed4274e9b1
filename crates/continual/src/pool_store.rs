//! The files of a strategy that keeps frozen pools (rehearsal's transitions, distillation's
//! teacher values): one `pool-<k>.safetensors` per pool, k = 0, 1, ..., and a settings file
//! (`rehearsal.json`, `distillation.json`) holding the strategy's config and the number of
//! pools, `{"config": ..., "pools": n}`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use candle_core::Tensor;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::store;

/// The settings file of a pooled strategy.
#[derive(Serialize, Deserialize)]
struct PoolSettings<C> {
    config: C,
    pools: usize,
}

fn pool_file(dir: &Path, k: usize) -> PathBuf {
    dir.join(format!("pool-{k}.safetensors"))
}

/// Writes `pools` into `dir`, each as the tensors `tensors` gives of it, then the settings
/// file `settings` with `config` and the number of pools.
pub fn save_pools<C: Serialize, P>(
    dir: &Path,
    settings: &str,
    config: &C,
    pools: &[P],
    tensors: impl Fn(&P) -> Result<HashMap<String, Tensor>>,
) -> Result<()> {
    for (k, pool) in pools.iter().enumerate() {
        store::save_tensors(&pool_file(dir, k), &tensors(pool)?)?;
    }
    store::write_json(
        &dir.join(settings),
        &PoolSettings {
            config,
            pools: pools.len(),
        },
    )
}

/// Reads the pools [`save_pools`] wrote into `dir` (as many as its settings file `settings`
/// says), each rebuilt from its tensors by `pool` (given the file, for its errors).
pub fn load_pools<C: DeserializeOwned, P>(
    dir: &Path,
    settings: &str,
    pool: impl Fn(&HashMap<String, Tensor>, &Path) -> Result<P>,
) -> Result<Vec<P>> {
    let saved: PoolSettings<C> = store::read_json(&dir.join(settings))?;
    (0..saved.pools)
        .map(|k| {
            let path = pool_file(dir, k);
            pool(&store::load_tensors(&path)?, &path)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tensors(values: &[f32]) -> Result<HashMap<String, Tensor>> {
        Ok(HashMap::from([(
            "values".to_string(),
            store::vector(values)?,
        )]))
    }

    fn values(map: &HashMap<String, Tensor>, path: &Path) -> Result<Vec<f32>> {
        store::take_vector(map, "values", path)
    }

    #[test]
    fn pools_load_as_they_were_saved_with_their_count_and_config() {
        let dir = tempfile::tempdir().unwrap();
        let pools = vec![vec![1.0f32, 2.0], vec![3.0], vec![4.0, 5.0, 6.0]];
        save_pools(dir.path(), "x.json", &"settings", &pools, |p| tensors(p)).unwrap();
        let text = std::fs::read_to_string(dir.path().join("x.json")).unwrap();
        let json: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(json, serde_json::json!({"config": "settings", "pools": 3}));
        assert!(dir.path().join("pool-2.safetensors").is_file());
        let loaded = load_pools::<String, _>(dir.path(), "x.json", values).unwrap();
        assert_eq!(loaded, pools);
    }

    #[test]
    fn a_missing_pool_file_is_named() {
        let dir = tempfile::tempdir().unwrap();
        save_pools(dir.path(), "x.json", &0u8, &[vec![1.0f32]], |p| tensors(p)).unwrap();
        std::fs::write(dir.path().join("x.json"), r#"{"config": 0, "pools": 2}"#).unwrap();
        let e = load_pools::<u8, _>(dir.path(), "x.json", values).unwrap_err();
        assert!(e.to_string().contains("pool-1.safetensors"), "{e}");
    }
}
