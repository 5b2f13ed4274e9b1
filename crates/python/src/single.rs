//! One environment in the Python process.

use crate::{convert, refused};
use cropcrl::boxed_env::BoxedEnv;
use cropcrl::env_options::{EnvOptions, InfoLevel};
use cropcrl_env::Env;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::{Mutex, MutexGuard};

/// One fertilization env: `reset(seed)` and `step(action)` as the env-server's single
/// session (cropcrl.FertilizationEnv wraps it as a `gymnasium.Env`).
#[pyclass(module = "cropcrl._cropcrl", frozen)]
pub struct NativeEnv {
    env: Mutex<BoxedEnv>,
    info: InfoLevel,
    /// The summary info's keys ([`convert::summary_keys`]), copied for every info.
    summary_keys: Py<PyDict>,
    /// The env-server's hello, as JSON.
    #[pyo3(get)]
    description: String,
}

#[pymethods]
impl NativeEnv {
    /// The env of `options`, a JSON object of the env-server's long options.
    #[new]
    fn new(py: Python<'_>, options: &str) -> PyResult<Self> {
        let built = EnvOptions::from_json(options)
            .and_then(|o| o.build())
            .map_err(refused)?;
        Ok(NativeEnv {
            env: Mutex::new(built.env),
            info: built.info,
            summary_keys: convert::summary_keys(py)?.unbind(),
            description: built.description.to_string(),
        })
    }

    /// Start the season of `seed`: (observation, info).
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: u64,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyAny>)> {
        let mut env = self.lock();
        let obs = PyArray1::<f32>::zeros(py, env.observation_space().dim(), false);
        // SAFETY: the array was just created here, contiguous, and nothing else refers to it.
        env.reset_into(seed, unsafe { obs.as_slice_mut() }?)
            .map_err(|e| refused(e.into()))?;
        Ok((obs, self.current_info(py, &env)?))
    }

    /// Apply today's action, simulate the day: (observation, reward, terminated, truncated,
    /// info). A refused action changes nothing.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f64,
        bool,
        bool,
        Bound<'py, PyAny>,
    )> {
        let mut env = self.lock();
        let action = convert::action(env.action_space(), action)?;
        let obs = PyArray1::<f32>::zeros(py, env.observation_space().dim(), false);
        // SAFETY: as in `reset`
        let core = env
            .step_into(action, unsafe { obs.as_slice_mut() }?)
            .map_err(|e| refused(e.into()))?;
        Ok((
            obs,
            core.reward,
            core.terminated,
            core.truncated,
            self.current_info(py, &env)?,
        ))
    }
}

impl NativeEnv {
    /// The env's info dict: the summary, read without building the daily state, or (with
    /// `info="full"`) the whole info.
    fn current_info<'py>(&self, py: Python<'py>, env: &BoxedEnv) -> PyResult<Bound<'py, PyAny>> {
        if self.info == InfoLevel::Full {
            let info = env.info().map_err(|e| refused(e.into()))?;
            return convert::info(py, &info, self.info);
        }
        let summary = env.summary().map_err(|e| refused(e.into()))?;
        convert::summary_into(self.summary_keys.bind(py).copy()?, &summary)
    }

    fn lock(&self) -> MutexGuard<'_, BoxedEnv> {
        // a panic while stepping cannot leave an env half-updated in a way that matters
        // more than the panic itself, which Python has already seen
        self.env
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }
}
