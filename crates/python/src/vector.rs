//! N environments stepped together in Rust (rayon, outside the GIL), NumPy arrays in and out,
//! with the env-server's same-step autoreset.

use crate::{convert, refused};
use anyhow::{anyhow, Context};
use cropcrl::boxed_env::BoxedEnv;
use cropcrl::env_info::{integer_action, number_action, pair_action};
use cropcrl::env_options::{EnvOptions, InfoLevel};
use cropcrl_env::{Action, ActionSpace, Env, Info, LastEpisode, VecEnv};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{IntoPyDict, PyDict, PyList, PyString};
use pyo3::{intern, IntoPyObjectExt};
use rayon::prelude::*;
use std::sync::{Mutex, MutexGuard};

type Vector = VecEnv<LastEpisode<BoxedEnv>>;

/// `num_envs` fertilization envs (cropcrl.VectorEnv wraps it as a
/// `gymnasium.vector.VectorEnv`). Env i of `reset(seed)` plays the episodes of seeds
/// `episode_seed(seed, i, 0)`, `episode_seed(seed, i, 1)`, ...
#[pyclass(module = "cropcrl._cropcrl", frozen)]
pub struct NativeVectorEnv {
    vector: Mutex<Vector>,
    info: InfoLevel,
    #[pyo3(get)]
    num_envs: usize,
    /// The env-server's hello (with `num_envs`), as JSON.
    #[pyo3(get)]
    description: String,
}

/// What one vector step returns to Python.
type StepOut<'py> = (
    Bound<'py, PyAny>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyAny>,
    Bound<'py, PyList>,
);

#[pymethods]
impl NativeVectorEnv {
    #[new]
    fn new(options: &str, num_envs: usize) -> PyResult<Self> {
        let built = EnvOptions::from_json(options)
            .and_then(|o| o.build())
            .map_err(refused)?;
        let vector = VecEnv::new(LastEpisode::new(built.env), num_envs)
            .map_err(|e| refused(anyhow!(e).context("num_envs")))?;
        let mut description = built.description;
        description["num_envs"] = num_envs.into();
        Ok(NativeVectorEnv {
            vector: Mutex::new(vector),
            info: built.info,
            num_envs,
            description: description.to_string(),
        })
    }

    /// Start every env: (observations `[n, dim]`, infos).
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: u64,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let mut guard = self.lock();
        let vector: &mut Vector = &mut guard;
        let (obs, infos) = py
            .detach(|| {
                let obs = vector.reset(seed)?.to_vec();
                Ok::<_, cropcrl_env::EnvError>((obs, current_infos(vector)?))
            })
            .map_err(|e| refused(e.into()))?;
        let obs = rows(py, &obs, vector.obs_dim())?;
        Ok((obs, self.infos(py, &infos)?))
    }

    /// Step env i with `actions[i]` (an integer array when discrete, a number array when
    /// continuous; one each): (observations, rewards, terminated, truncated, infos, finals),
    /// where finals lists `(i, final observation, final info)` of each env whose episode
    /// ended (its observation is already the next episode's first). Refused actions change
    /// nothing.
    fn step<'py>(&self, py: Python<'py>, actions: &Bound<'py, PyAny>) -> PyResult<StepOut<'py>> {
        let mut guard = self.lock();
        let vector: &mut Vector = &mut guard;
        let actions = read_actions(vector.action_space(), self.num_envs, actions)?;
        let ((obs, rewards, terminated, truncated, final_obs), infos) = py
            .detach(|| {
                let out = vector.step(&actions).map(|s| {
                    let ended: Vec<usize> = (0..s.rewards.len())
                        .filter(|&i| s.terminated[i] || s.truncated[i])
                        .collect();
                    (
                        s.obs.to_vec(),
                        s.rewards.to_vec(),
                        s.terminated.to_vec(),
                        s.truncated.to_vec(),
                        ended_rows(s.final_obs, &ended, s.obs.len() / s.rewards.len()),
                    )
                })?;
                Ok::<_, cropcrl_env::EnvError>((out, current_infos(vector)?))
            })
            .map_err(|e| refused(e.into()))?;
        let dim = vector.obs_dim();
        let finals = PyList::empty(py);
        for (i, row) in final_obs {
            let last = vector.env(i).last().ok_or_else(|| {
                refused(anyhow!("env {i} ended an episode and kept no final info"))
            })?;
            let info = convert::info(py, last, self.info)?;
            finals.append((i, PyArray1::from_slice(py, &row), info))?;
        }
        Ok((
            rows(py, &obs, dim)?,
            PyArray1::from_slice(py, &rewards),
            PyArray1::from_slice(py, &terminated),
            PyArray1::from_slice(py, &truncated),
            self.infos(py, &infos)?,
            finals,
        ))
    }
}

impl NativeVectorEnv {
    fn lock(&self) -> MutexGuard<'_, Vector> {
        self.vector.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The envs' current infos: with the summary, Gymnasium's vector layout (a dict of one
    /// array per field, each with its all-true `_field` mask); with `info="full"`, a list of
    /// one info dict per env (the Python side lays them out).
    fn infos<'py>(&self, py: Python<'py>, infos: &[Info]) -> PyResult<Bound<'py, PyAny>> {
        if self.info == InfoLevel::Full {
            let list = PyList::empty(py);
            for info in infos {
                list.append(convert::info(py, info, self.info)?)?;
            }
            return list.into_bound_py_any(py);
        }
        summary_arrays(py, infos)
    }
}

/// Every env's info, read in parallel (each clones its simulator's daily state).
fn current_infos(vector: &Vector) -> Result<Vec<Info>, cropcrl_env::EnvError> {
    let n = vector.num_envs();
    if n <= 16 {
        return (0..n).map(|i| vector.env(i).info()).collect();
    }
    (0..n)
        .into_par_iter()
        .with_min_len(16)
        .map(|i| vector.env(i).info())
        .collect()
}

/// Gymnasium's vector info of the summary fields: `seed` uint64, integers int64, amounts
/// float64, `status` an object array of strings, each with its `_name` mask.
fn summary_arrays<'py>(py: Python<'py>, infos: &[Info]) -> PyResult<Bound<'py, PyAny>> {
    let dict = PyDict::new(py);
    // every field is there for every env: one all-true mask, read-only as it is shared
    let mask = PyArray1::from_slice(py, &vec![true; infos.len()]);
    mask.call_method(
        intern!(py, "setflags"),
        (),
        Some(&[("write", false)].into_py_dict(py)?),
    )?;
    let put = |name: &Bound<'py, PyString>, array: Bound<'py, PyAny>| -> PyResult<()> {
        dict.set_item(name, array)?;
        dict.set_item(format!("_{name}"), &mask)
    };
    let ints =
        |f: fn(&Info) -> i64| PyArray1::from_slice(py, &infos.iter().map(f).collect::<Vec<_>>());
    let floats =
        |f: fn(&Info) -> f64| PyArray1::from_slice(py, &infos.iter().map(f).collect::<Vec<_>>());
    let seeds: Vec<u64> = infos.iter().map(|i| i.seed).collect();
    put(
        intern!(py, "seed"),
        PyArray1::from_vec(py, seeds).into_any(),
    )?;
    put(intern!(py, "steps"), ints(|i| i.steps.into()).into_any())?;
    put(intern!(py, "dap"), ints(|i| i.dap.into()).into_any())?;
    put(intern!(py, "istage"), ints(|i| i.istage.into()).into_any())?;
    let status: Vec<Py<PyAny>> = infos
        .iter()
        .map(|i| PyString::intern(py, i.status.as_str()).into_any().unbind())
        .collect();
    put(
        intern!(py, "status"),
        PyArray1::from_vec(py, status).into_any(),
    )?;
    put(
        intern!(py, "n_today_kg_ha"),
        floats(|i| i.n_today_kg_ha).into_any(),
    )?;
    put(
        intern!(py, "n_applied_kg_ha"),
        floats(|i| i.n_applied_kg_ha).into_any(),
    )?;
    put(
        intern!(py, "leached_today_kg_ha"),
        floats(|i| i.leached_today_kg_ha).into_any(),
    )?;
    put(
        intern!(py, "leached_kg_ha"),
        floats(|i| i.leached_kg_ha).into_any(),
    )?;
    put(
        intern!(py, "yield_kg_ha"),
        floats(|i| i.yield_kg_ha).into_any(),
    )?;
    put(
        intern!(py, "irrigation_today_mm"),
        floats(|i| i.irrigation_today_mm).into_any(),
    )?;
    put(
        intern!(py, "irrigation_mm"),
        floats(|i| i.irrigation_mm).into_any(),
    )?;
    dict.into_bound_py_any(py)
}

/// `[n * dim]` observations as an `[n, dim]` float32 array.
fn rows<'py>(py: Python<'py>, flat: &[f32], dim: usize) -> PyResult<Bound<'py, PyAny>> {
    let array = PyArray2::<f32>::zeros(py, [flat.len() / dim, dim], false);
    // SAFETY: the array was just created here, C-contiguous, and nothing else refers to it.
    unsafe { array.as_slice_mut() }?.copy_from_slice(flat);
    Ok(array.into_any())
}

/// The final observation rows of the envs in `ended`.
fn ended_rows(final_obs: &[f32], ended: &[usize], dim: usize) -> Vec<(usize, Vec<f32>)> {
    ended
        .iter()
        .map(|&i| (i, final_obs[i * dim..(i + 1) * dim].to_vec()))
        .collect()
}

/// One checked action per env from a NumPy array of `n` (shape `(n,)` or `(n, 1)`): int64
/// values, or float64 ones when the space is continuous; `(n, 2)` float64 `[kg N/ha, mm]`
/// rows in the continuous `all` space.
fn read_actions(
    space: &ActionSpace,
    n: usize,
    actions: &Bound<'_, PyAny>,
) -> PyResult<Vec<Action>> {
    let checked = |values: Vec<anyhow::Result<Action>>| {
        values
            .into_iter()
            .enumerate()
            .map(|(i, a)| a.with_context(|| format!("env {i}")))
            .collect::<anyhow::Result<Vec<Action>>>()
            .map_err(refused)
    };
    let count = |len: usize| {
        if len == n {
            Ok(())
        } else {
            Err(refused(anyhow!("{len} actions for {n} envs")))
        }
    };
    if space.continuous_dim() == Some(2) {
        if let Ok(array) = actions.extract::<PyReadonlyArrayDyn<'_, f64>>() {
            if array.len() != 2 * n || array.as_array().ndim() != 2 {
                return Err(refused(anyhow!(
                    "actions: give a float64 array of shape ({n}, 2) ([kg N/ha, mm] per env), \
                     not shape {:?}",
                    array.shape()
                )));
            }
            let flat: Vec<f64> = array.as_array().iter().copied().collect();
            let values = flat
                .chunks_exact(2)
                .map(|pair| pair_action(space, [pair[0], pair[1]]))
                .collect();
            return checked(values);
        }
        return Err(refused(anyhow!(
            "actions: give a float64 NumPy array of shape ({n}, 2) ([kg N/ha, mm] per env), \
             not {}",
            convert::shown(actions)
        )));
    }
    if let Ok(array) = actions.extract::<PyReadonlyArrayDyn<'_, i64>>() {
        count(array.len())?;
        let values = array
            .as_array()
            .iter()
            .map(|&k| integer_action(space, k))
            .collect();
        return checked(values);
    }
    if let Ok(array) = actions.extract::<PyReadonlyArrayDyn<'_, f64>>() {
        count(array.len())?;
        let values = array
            .as_array()
            .iter()
            .map(|&kg| number_action(space, kg))
            .collect();
        return checked(values);
    }
    Err(refused(anyhow!(
        "actions: give a NumPy array of {n} (int64 indices, or float64 amounts when \
         continuous), not {}",
        convert::shown(actions)
    )))
}
