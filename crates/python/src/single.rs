//! One environment in the Python process.

use crate::{convert, refused};
use cropcrl::boxed_env::BoxedEnv;
use cropcrl::env_options::{EnvOptions, InfoLevel};
use cropcrl_env::Env;
use numpy::PyArray1;
use pyo3::prelude::*;
use std::sync::{Mutex, MutexGuard};

/// One fertilization env: `reset(seed)` and `step(action)` as the env-server's single
/// session (cropcrl.FertilizationEnv wraps it as a `gymnasium.Env`).
#[pyclass(module = "cropcrl._cropcrl", frozen)]
pub struct NativeEnv {
    env: Mutex<BoxedEnv>,
    info: InfoLevel,
    /// The env-server's hello, as JSON.
    #[pyo3(get)]
    description: String,
}

#[pymethods]
impl NativeEnv {
    /// The env of `options`, a JSON object of the env-server's long options.
    #[new]
    fn new(options: &str) -> PyResult<Self> {
        let built = EnvOptions::from_json(options)
            .and_then(|o| o.build())
            .map_err(refused)?;
        Ok(NativeEnv {
            env: Mutex::new(built.env),
            info: built.info,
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
        let mut obs = vec![0.0; env.observation_space().dim()];
        env.reset_into(seed, &mut obs)
            .map_err(|e| refused(e.into()))?;
        let info = env.info().map_err(|e| refused(e.into()))?;
        Ok((
            PyArray1::from_slice(py, &obs),
            convert::info(py, &info, self.info)?,
        ))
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
        let mut obs = vec![0.0; env.observation_space().dim()];
        let core = env
            .step_into(action, &mut obs)
            .map_err(|e| refused(e.into()))?;
        let info = env.info().map_err(|e| refused(e.into()))?;
        Ok((
            PyArray1::from_slice(py, &obs),
            core.reward,
            core.terminated,
            core.truncated,
            convert::info(py, &info, self.info)?,
        ))
    }
}

impl NativeEnv {
    fn lock(&self) -> MutexGuard<'_, BoxedEnv> {
        // a panic while stepping cannot leave an env half-updated in a way that matters
        // more than the panic itself, which Python has already seen
        self.env
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }
}
