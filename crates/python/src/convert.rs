//! Python values to actions, infos to Python values: the env-server's JSON fields, as Python
//! objects built directly (a summary info is a dict of numbers and a string).

use crate::refused;
use cropcrl::env_info::{integer_action, number_action, pair_action, wrong_action, InfoReply};
use cropcrl::env_options::InfoLevel;
use cropcrl_env::{Action, ActionSpace, Info, InfoSummary};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyFloat, PyString};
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
    if level == InfoLevel::Full {
        // the whole daily state and season summary: the env-server's JSON, decoded
        let reply = InfoReply::new(info, level);
        let text = serde_json::to_string(&reply).map_err(|e| refused(e.into()))?;
        return py
            .import(intern!(py, "json"))?
            .call_method1(intern!(py, "loads"), (text,));
    }
    summary(py, &info.summary)
}

/// The keys of the summary info dict in its order (the env-server's), each with None: a copy
/// of it, filled by [`summary_into`], costs less than a dict built key by key (no resizing).
pub fn summary_keys(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let keys = PyDict::new(py);
    for key in [
        intern!(py, "seed"),
        intern!(py, "steps"),
        intern!(py, "dap"),
        intern!(py, "istage"),
        intern!(py, "status"),
        intern!(py, "n_today_kg_ha"),
        intern!(py, "n_applied_kg_ha"),
        intern!(py, "leached_today_kg_ha"),
        intern!(py, "leached_kg_ha"),
        intern!(py, "yield_kg_ha"),
        intern!(py, "irrigation_today_mm"),
        intern!(py, "irrigation_mm"),
    ] {
        keys.set_item(key, py.None())?;
    }
    Ok(keys)
}

/// The summary info dict (the env-server's summary fields, same names, order and values).
pub fn summary<'py>(py: Python<'py>, s: &InfoSummary) -> PyResult<Bound<'py, PyAny>> {
    summary_into(summary_keys(py)?, s)
}

/// `dict` (a copy of [`summary_keys`]) with the values of `s`.
pub fn summary_into<'py>(dict: Bound<'py, PyDict>, s: &InfoSummary) -> PyResult<Bound<'py, PyAny>> {
    let py = dict.py();
    dict.set_item(intern!(py, "seed"), s.seed)?;
    dict.set_item(intern!(py, "steps"), s.steps)?;
    dict.set_item(intern!(py, "dap"), s.dap)?;
    dict.set_item(intern!(py, "istage"), s.istage)?;
    dict.set_item(intern!(py, "status"), status(py, s))?;
    dict.set_item(intern!(py, "n_today_kg_ha"), s.n_today_kg_ha)?;
    dict.set_item(intern!(py, "n_applied_kg_ha"), s.n_applied_kg_ha)?;
    dict.set_item(intern!(py, "leached_today_kg_ha"), s.leached_today_kg_ha)?;
    dict.set_item(intern!(py, "leached_kg_ha"), s.leached_kg_ha)?;
    dict.set_item(intern!(py, "yield_kg_ha"), s.yield_kg_ha)?;
    dict.set_item(intern!(py, "irrigation_today_mm"), s.irrigation_today_mm)?;
    dict.set_item(intern!(py, "irrigation_mm"), s.irrigation_mm)?;
    dict.into_bound_py_any(py)
}

/// The season status of `s` as a Python string: one interned object per status, made once
/// (a vector env reads it of every env at every step).
pub fn status<'py>(py: Python<'py>, s: &InfoSummary) -> Bound<'py, PyString> {
    const KEPT: usize = 8;
    static NAMES: [PyOnceLock<Py<PyString>>; KEPT] = [const { PyOnceLock::new() }; KEPT];
    let name = || PyString::intern(py, s.status.as_str());
    match NAMES.get(s.status as usize) {
        Some(cell) => cell.get_or_init(py, || name().unbind()).bind(py).clone(),
        None => name(),
    }
}
