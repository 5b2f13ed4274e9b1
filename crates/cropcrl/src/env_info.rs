//! The info of a step and the actions of a request as the env's front ends (the env-server,
//! the Python package) report and read them, so that they agree field for field and error for
//! error.

use crate::env_options::InfoLevel;
use anyhow::{bail, Result};
use cropcrl_crop::{DailyState, SeasonResult};
use cropcrl_env::{Action, ActionSpace, Info};
use serde::Serialize;

/// The info of a step: the summary, and with [`InfoLevel::Full`] the daily state and the
/// season summary (null until the episode is over). Serialised as is (no JSON tree built).
#[derive(Serialize)]
pub struct InfoReply<'a> {
    pub seed: u64,
    pub steps: u32,
    pub dap: i32,
    pub istage: u8,
    pub status: &'static str,
    pub n_today_kg_ha: f64,
    pub n_applied_kg_ha: f64,
    pub leached_today_kg_ha: f64,
    pub leached_kg_ha: f64,
    pub yield_kg_ha: f64,
    pub irrigation_today_mm: f64,
    pub irrigation_mm: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub state: Option<&'a DailyState>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub result: Option<Option<&'a SeasonResult>>,
}

impl<'a> InfoReply<'a> {
    pub fn new(info: &'a Info, level: InfoLevel) -> Self {
        let full = level == InfoLevel::Full;
        let s = &info.summary;
        InfoReply {
            seed: s.seed,
            steps: s.steps,
            dap: s.dap,
            istage: s.istage,
            status: s.status.as_str(),
            n_today_kg_ha: s.n_today_kg_ha,
            n_applied_kg_ha: s.n_applied_kg_ha,
            leached_today_kg_ha: s.leached_today_kg_ha,
            leached_kg_ha: s.leached_kg_ha,
            yield_kg_ha: s.yield_kg_ha,
            irrigation_today_mm: s.irrigation_today_mm,
            irrigation_mm: s.irrigation_mm,
            state: full.then_some(&info.state),
            result: full.then_some(info.result.as_ref()),
        }
    }
}

/// The action of an integer: an index in a discrete `space`, an amount in a one-value
/// continuous one (refused in the two-value `all` Box), checked.
pub fn integer_action(space: &ActionSpace, value: i64) -> Result<Action> {
    let action = match (space.discrete_n(), space.continuous_dim()) {
        (Some(_), _) => match u32::try_from(value) {
            Ok(k) => Action::Discrete(k),
            Err(_) => return Err(wrong_action(space, &value.to_string())),
        },
        (None, Some(1)) => Action::Continuous(value as f64),
        _ => return Err(wrong_action(space, &value.to_string())),
    };
    checked(space, action)
}

/// The action of a number (kg N/ha, or mm in the irrigation mode) in a one-value continuous
/// `space` (refused in any other), checked.
pub fn number_action(space: &ActionSpace, amount: f64) -> Result<Action> {
    match space.continuous_dim() {
        Some(1) => checked(space, Action::Continuous(amount)),
        _ => Err(wrong_action(space, &amount.to_string())),
    }
}

/// The action of `[kg N/ha, mm]` in the continuous `all` space (refused in any other),
/// checked.
pub fn pair_action(space: &ActionSpace, pair: [f64; 2]) -> Result<Action> {
    match space.continuous_dim() {
        Some(2) => checked(space, Action::Joint(pair)),
        _ => Err(wrong_action(space, &format!("{pair:?}"))),
    }
}

/// Why `shown` is no action of `space`.
pub fn wrong_action(space: &ActionSpace, shown: &str) -> anyhow::Error {
    if let Some(n) = space.discrete_n() {
        return anyhow::anyhow!(
            "action {shown}: the action space is Discrete({n}), give an integer 0..={}",
            n.saturating_sub(1)
        );
    }
    let (kg, mm) = (space.max_kg_ha(), space.max_irrigation_mm());
    match space.continuous_dim() {
        Some(2) => anyhow::anyhow!(
            "action {shown}: the action space is a Box [kg N/ha 0..={kg}, irrigation mm \
             0..={mm}], give two numbers"
        ),
        _ if kg > 0.0 => {
            anyhow::anyhow!("action {shown}: the action space is continuous, give kg N/ha 0..={kg}")
        }
        _ => anyhow::anyhow!(
            "action {shown}: the action space is continuous, give irrigation mm 0..={mm}"
        ),
    }
}

/// `action` if it lies in `space`, else why not.
fn checked(space: &ActionSpace, action: Action) -> Result<Action> {
    if let Err(e) = space.kg_ha(action) {
        bail!("{e}");
    }
    Ok(action)
}
