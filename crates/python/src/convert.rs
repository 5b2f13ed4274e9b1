//! Python values to actions, infos to Python values: the env-server's JSON fields, as Python
//! objects built directly (a summary info is a dict of numbers and a string).

use crate::refused;
use cropcrl::env_info::{integer_action, number_action, pair_action, wrong_action, InfoReply};
use cropcrl::env_options::InfoLevel;
use cropcrl_env::{Action, ActionSpace, Info};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat};
use pyo3::{intern, IntoPyObjectExt};

/// The action of one Python value: an integer (a discrete index), a number (kg N/ha or mm,
/// when continuous), or a one-element array or list of either; `[kg N/ha, mm]` in the
/// continuous `all` space. Checked against `space`.
pub fn action(space: &ActionSpace, value: &Bound<'_, PyAny>) -> PyResult<Action> {
    if space.continuous_dim() == Some(2) {
        let pair = value.extract::<Vec<f64>>().ok().filter(|v| v.len() == 2);
        return match pair {
            Some(v) => pair_action(space, [v[0], v[1]]),
            None => Err(wrong_action(space, &shown(value))),
        }
        .map_err(refused);
    }
    let result = if let Ok(k) = value.extract::<i64>() {
        integer_action(space, k)
    } else if !value.is_instance_of::<PyFloat>() && value.len().is_ok() {
        return match value.len()? {
            1 => action(space, &value.get_item(0)?),
            _ => Err(refused(wrong_action(space, &shown(value)))),
        };
    } else if let Ok(kg) = value.extract::<f64>() {
        number_action(space, kg)
    } else {
        Err(wrong_action(space, &shown(value)))
    };
    result.map_err(refused)
}

/// A value as the error messages show it.
pub fn shown(value: &Bound<'_, PyAny>) -> String {
    value
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// The info dict of `info` at `level`: the env-server's info fields, same names and values.
pub fn info<'py>(py: Python<'py>, info: &Info, level: InfoLevel) -> PyResult<Bound<'py, PyAny>> {
    let reply = InfoReply::new(info, level);
    if level == InfoLevel::Full {
        // the whole daily state and season summary: the env-server's JSON, decoded
        let text = serde_json::to_string(&reply).map_err(|e| refused(e.into()))?;
        return py
            .import(intern!(py, "json"))?
            .call_method1(intern!(py, "loads"), (text,));
    }
    let dict = PyDict::new(py);
    dict.set_item(intern!(py, "seed"), reply.seed)?;
    dict.set_item(intern!(py, "steps"), reply.steps)?;
    dict.set_item(intern!(py, "dap"), reply.dap)?;
    dict.set_item(intern!(py, "istage"), reply.istage)?;
    dict.set_item(intern!(py, "status"), reply.status)?;
    dict.set_item(intern!(py, "n_today_kg_ha"), reply.n_today_kg_ha)?;
    dict.set_item(intern!(py, "n_applied_kg_ha"), reply.n_applied_kg_ha)?;
    dict.set_item(
        intern!(py, "leached_today_kg_ha"),
        reply.leached_today_kg_ha,
    )?;
    dict.set_item(intern!(py, "leached_kg_ha"), reply.leached_kg_ha)?;
    dict.set_item(intern!(py, "yield_kg_ha"), reply.yield_kg_ha)?;
    dict.set_item(
        intern!(py, "irrigation_today_mm"),
        reply.irrigation_today_mm,
    )?;
    dict.set_item(intern!(py, "irrigation_mm"), reply.irrigation_mm)?;
    dict.into_bound_py_any(py)
}
