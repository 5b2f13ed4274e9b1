//! N environments stepped together in Rust (rayon, outside the GIL), NumPy arrays in and out,
//! with the env-server's same-step autoreset.

use crate::{convert, refused};
use anyhow::{anyhow, Context};
use cropcrl::boxed_env::BoxedEnv;
use cropcrl::env_info::{integer_action, number_action, pair_action};
use cropcrl::env_options::{EnvOptions, InfoLevel};
use cropcrl_env::{Action, ActionSpace, Env, EnvError, Info, InfoSummary, LastEpisode, VecEnv};
use numpy::{
    Element, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods,
};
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
    envs: Mutex<Envs>,
    info: InfoLevel,
    #[pyo3(get)]
    num_envs: usize,
    /// The env-server's hello (with `num_envs`), as JSON.
    #[pyo3(get)]
    description: String,
    /// The `_name` mask of every summary field: all true (every env has every field),
    /// read-only, and shared by the infos of every step.
    all_true: Py<PyArray1<bool>>,
}

/// The vector env and the summary infos its last reset or step read (empty before the first
/// reset).
struct Envs {
    vector: Vector,
    summaries: Vec<InfoSummary>,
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

/// The envs' current infos, read outside the GIL: the summaries (in [`Envs::summaries`]), or
/// whole infos with `info="full"`.
enum Infos {
    Summary,
    Full(Vec<Info>),
}

#[pymethods]
impl NativeVectorEnv {
    #[new]
    fn new(py: Python<'_>, options: &str, num_envs: usize) -> PyResult<Self> {
        let built = EnvOptions::from_json(options)
            .and_then(|o| o.build())
            .map_err(refused)?;
        let vector = VecEnv::new(LastEpisode::new(built.env), num_envs)
            .map_err(|e| refused(anyhow!(e).context("num_envs")))?;
        let mut description = built.description;
        description["num_envs"] = num_envs.into();
        Ok(NativeVectorEnv {
            envs: Mutex::new(Envs {
                vector,
                summaries: Vec::new(),
            }),
            info: built.info,
            num_envs,
            description: description.to_string(),
            all_true: read_only(&PyArray1::from_slice(py, &vec![true; num_envs]))?.unbind(),
        })
    }

    /// Start every env: (observations `[n, dim]`, infos).
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: u64,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let mut guard = self.lock();
        let envs: &mut Envs = &mut guard;
        let full = self.info == InfoLevel::Full;
        let infos = py
            .detach(|| {
                envs.vector.reset(seed)?;
                if full {
                    return full_infos(&envs.vector).map(Infos::Full);
                }
                envs.summaries = (0..self.num_envs)
                    .map(|i| envs.vector.env(i).summary())
                    .collect::<Result<_, _>>()?;
                Ok::<_, EnvError>(Infos::Summary)
            })
            .map_err(|e| refused(e.into()))?;
        let obs = rows(py, envs.vector.last_step().obs, envs.vector.obs_dim())?;
        Ok((obs, self.infos(py, envs, &infos)?))
    }

    /// Step env i with `actions[i]` (an integer array when discrete, a number array when
    /// continuous; one each): (observations, rewards, terminated, truncated, infos, finals).
    /// Where an env's episode ended (its observation is already the next episode's first),
    /// the summary infos hold its final observation and info in Gymnasium's layout
    /// (`final_obs`, `final_info` and their masks) and finals is empty; with `info="full"`,
    /// finals lists `(i, final observation, final info)` of each such env instead. Refused
    /// actions change nothing.
    fn step<'py>(&self, py: Python<'py>, actions: &Bound<'py, PyAny>) -> PyResult<StepOut<'py>> {
        let mut guard = self.lock();
        let envs: &mut Envs = &mut guard;
        let actions = read_actions(envs.vector.action_space(), self.num_envs, actions)?;
        let full = self.info == InfoLevel::Full;
        if !full && envs.summaries.len() != self.num_envs {
            return Err(refused(EnvError::NotReset.into()));
        }
        let infos = py
            .detach(|| {
                if full {
                    envs.vector.step(&actions)?;
                    return full_infos(&envs.vector).map(Infos::Full);
                }
                let summary = |env: &LastEpisode<BoxedEnv>| env.summary();
                envs.vector
                    .step_reading(&actions, &mut envs.summaries, summary)?;
                Ok::<_, EnvError>(Infos::Summary)
            })
            .map_err(|e| refused(e.into()))?;
        let dict = self.infos(py, envs, &infos)?;
        let vector = &envs.vector;
        let dim = vector.obs_dim();
        let s = vector.last_step();
        let ended: Vec<usize> = (0..self.num_envs)
            .filter(|&i| s.terminated[i] || s.truncated[i])
            .collect();
        let finals = PyList::empty(py);
        if !ended.is_empty() {
            let last = |i: usize| {
                vector.env(i).last().ok_or_else(|| {
                    refused(anyhow!("env {i} ended an episode and kept no final info"))
                })
            };
            let final_row = |i: usize| PyArray1::from_slice(py, &s.final_obs[i * dim..][..dim]);
            if full {
                for &i in &ended {
                    let info = convert::info(py, last(i)?, self.info)?;
                    finals.append((i, final_row(i), info))?;
                }
            } else {
                let summaries = ended
                    .iter()
                    .map(|&i| Ok((i, last(i)?.summary)))
                    .collect::<PyResult<Vec<_>>>()?;
                let rows = ended.iter().map(|&i| (i, final_row(i).into_any()));
                add_finals(py, &dict, self.num_envs, rows, &summaries)?;
            }
        }
        Ok((
            rows(py, s.obs, dim)?,
            PyArray1::from_slice(py, s.rewards),
            PyArray1::from_slice(py, s.terminated),
            PyArray1::from_slice(py, s.truncated),
            dict.into_any(),
            finals,
        ))
    }
}

impl NativeVectorEnv {
    fn lock(&self) -> MutexGuard<'_, Envs> {
        self.envs.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The envs' current infos: with the summary, Gymnasium's vector layout (a dict of one
    /// array per field, each with its all-true `_field` mask); with `info="full"`, a list of
    /// one info dict per env (the Python side lays them out).
    fn infos<'py>(
        &self,
        py: Python<'py>,
        envs: &Envs,
        infos: &Infos,
    ) -> PyResult<Bound<'py, PyAny>> {
        match infos {
            Infos::Full(infos) => {
                let list = PyList::empty(py);
                for info in infos {
                    list.append(convert::info(py, info, self.info)?)?;
                }
                list.into_bound_py_any(py)
            }
            Infos::Summary => {
                let all_true = self.all_true.bind(py).as_any();
                let rows = envs.summaries.iter().enumerate();
                Ok(summary_arrays(py, self.num_envs, rows, || Ok(all_true.clone()))?.into_any())
            }
        }
    }
}

/// Every env's whole info, read in parallel (each clones its simulator's daily state).
fn full_infos(vector: &Vector) -> Result<Vec<Info>, EnvError> {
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

/// `array`, made read-only (it is shared).
fn read_only<'py>(array: &Bound<'py, PyArray1<bool>>) -> PyResult<Bound<'py, PyArray1<bool>>> {
    let py = array.py();
    array.call_method(
        intern!(py, "setflags"),
        (),
        Some(&[("write", false)].into_py_dict(py)?),
    )?;
    Ok(array.clone())
}

/// Gymnasium's vector info of the summary fields of `rows` (env index, summary) of `n` envs:
/// `seed` uint64, integers int64, amounts float64 (zero where `rows` has no env), `status` an
/// object array of strings (None where it has none), each followed by its `_name` mask from
/// `mask()`. The order of the single env's info dict.
fn summary_arrays<'py, 'a>(
    py: Python<'py>,
    n: usize,
    rows: impl Iterator<Item = (usize, &'a InfoSummary)> + Clone,
    mask: impl Fn() -> PyResult<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    let put = |(name, mask_name): (&Bound<'py, PyString>, &Bound<'py, PyString>),
               array: Bound<'py, PyAny>| {
        dict.set_item(name, array)?;
        dict.set_item(mask_name, mask()?)
    };
    macro_rules! key {
        ($name:literal) => {
            (intern!(py, $name), intern!(py, concat!("_", $name)))
        };
    }
    macro_rules! column {
        ($name:literal, $t:ty, $field:expr) => {
            put(key!($name), column::<$t>(py, n, rows.clone(), $field)?)?
        };
    }
    column!("seed", u64, |s| s.seed);
    column!("steps", i64, |s| s.steps.into());
    column!("dap", i64, |s| s.dap.into());
    column!("istage", i64, |s| s.istage.into());
    let mut status: Vec<Py<PyAny>> = (0..n).map(|_| py.None()).collect();
    for (i, s) in rows.clone() {
        status[i] = convert::status(py, s).into_any().unbind();
    }
    put(key!("status"), PyArray1::from_vec(py, status).into_any())?;
    column!("n_today_kg_ha", f64, |s| s.n_today_kg_ha);
    column!("n_applied_kg_ha", f64, |s| s.n_applied_kg_ha);
    column!("leached_today_kg_ha", f64, |s| s.leached_today_kg_ha);
    column!("leached_kg_ha", f64, |s| s.leached_kg_ha);
    column!("yield_kg_ha", f64, |s| s.yield_kg_ha);
    column!("irrigation_today_mm", f64, |s| s.irrigation_today_mm);
    column!("irrigation_mm", f64, |s| s.irrigation_mm);
    Ok(dict)
}

/// One array of `n` values: `field` of each of `rows`, zero elsewhere.
fn column<'py, 'a, T: Element + Copy>(
    py: Python<'py>,
    n: usize,
    rows: impl Iterator<Item = (usize, &'a InfoSummary)>,
    field: impl Fn(&InfoSummary) -> T,
) -> PyResult<Bound<'py, PyAny>> {
    let array = PyArray1::<T>::zeros(py, n, false);
    // SAFETY: the array was just created here, contiguous, and nothing else refers to it.
    let values = unsafe { array.as_slice_mut() }?;
    for (i, s) in rows {
        values[i] = field(s);
    }
    Ok(array.into_any())
}

/// Adds the episodes that ended (`summaries`: env index and final summary info; `final_obs`:
/// env index and final observation) to the step's `infos` as Gymnasium's own vector envs lay
/// them out: `final_obs`, an object array of the final observations (None where no episode
/// ended), `final_info`, the summary arrays of the final infos, and a fresh `_name` mask of
/// the ended envs for each of them.
fn add_finals<'py>(
    py: Python<'py>,
    infos: &Bound<'py, PyAny>,
    n: usize,
    final_obs: impl Iterator<Item = (usize, Bound<'py, PyAny>)>,
    summaries: &[(usize, InfoSummary)],
) -> PyResult<()> {
    let mut ended = vec![false; n];
    let mut observations: Vec<Py<PyAny>> = (0..n).map(|_| py.None()).collect();
    for (i, row) in final_obs {
        ended[i] = true;
        observations[i] = row.unbind();
    }
    let mask = || Ok(PyArray1::from_slice(py, &ended).into_any());
    infos.set_item(
        intern!(py, "final_obs"),
        PyArray1::from_vec(py, observations),
    )?;
    infos.set_item(intern!(py, "_final_obs"), mask()?)?;
    let rows = summaries.iter().map(|(i, s)| (*i, s));
    infos.set_item(
        intern!(py, "final_info"),
        summary_arrays(py, n, rows, mask)?,
    )?;
    infos.set_item(intern!(py, "_final_info"), mask()?)
}

/// `[n * dim]` observations as an `[n, dim]` float32 array.
fn rows<'py>(py: Python<'py>, flat: &[f32], dim: usize) -> PyResult<Bound<'py, PyAny>> {
    let array = PyArray2::<f32>::zeros(py, [flat.len() / dim, dim], false);
    // SAFETY: the array was just created here, C-contiguous, and nothing else refers to it.
    unsafe { array.as_slice_mut() }?.copy_from_slice(flat);
    Ok(array.into_any())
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
