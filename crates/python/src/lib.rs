//! `cropcrl._cropcrl`, the compiled half of the `cropcrl` Python package: the fertilization
//! environment in the Python process, one env ([`single::NativeEnv`]) or many stepped in
//! parallel in Rust ([`vector::NativeVectorEnv`]), with NumPy arrays in and out. The
//! package's Python half (python/src/cropcrl/) makes them Gymnasium and Stable-Baselines3 envs.
//!
//! Options come as a JSON object of `cropcrl env-server`'s long options and build the env
//! through [`cropcrl::env_options::EnvOptions`], as the env-server does; every refusal is a
//! `cropcrl.CropcrlError` carrying the Rust message.

use pyo3::prelude::*;

mod convert;
mod single;
mod vector;

pyo3::create_exception!(
    _cropcrl,
    CropcrlError,
    pyo3::exceptions::PyValueError,
    "The environment refused its options or a request (the message says which and why)."
);

/// A refusal as the Python exception, with the whole chain of causes.
pub(crate) fn refused(error: anyhow::Error) -> PyErr {
    CropcrlError::new_err(format!("{error:#}"))
}

/// Seed of episode `episode` of env `index` in a vector env reset with `base_seed`.
#[pyfunction]
fn episode_seed(base_seed: u64, index: usize, episode: u64) -> u64 {
    cropcrl_env::episode_seed(base_seed, index, episode)
}

#[pymodule]
fn _cropcrl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("CropcrlError", m.py().get_type::<CropcrlError>())?;
    m.add("PROTOCOL", cropcrl::env_options::PROTOCOL)?;
    m.add("VERSION", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(episode_seed, m)?)?;
    m.add_class::<single::NativeEnv>()?;
    m.add_class::<vector::NativeVectorEnv>()?;
    Ok(())
}
