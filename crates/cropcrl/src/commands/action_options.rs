//! The action options every environment command shares: which decisions the agent takes
//! (`--actions fertilization|irrigation|all`), in which space (`--action-space
//! discrete|continuous`), and the irrigation levels.
//!
//! Contract: `--actions discrete` and `--actions continuous` keep their meaning (the
//! fertilization mode in that space); `--actions MODE` takes the space from `--action-space`,
//! else the command's own default (`simulate`: continuous; `env-server`, `train`, `crl`,
//! `evaluate`: discrete, the agents' space). Giving both a space in `--actions` and a different
//! `--action-space` is refused.

use anyhow::{bail, Result};
use cropcrl_env::{ActionMode, ActionSpace, IrrigationLevels};
use serde::{Deserialize, Serialize};

/// `--actions`: a mode, or (as before) the fertilization mode in a space.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Actions {
    /// Fertilization, discrete: the paper's Discrete(21), 10 kg N/ha steps.
    Discrete,
    /// Fertilization, continuous: 0..200 kg N/ha.
    Continuous,
    /// Fertilizer N only (the paper's problem).
    Fertilization,
    /// Irrigation water only (the --irrigation-levels).
    Irrigation,
    /// N and water as one action (discrete: k = n_index * irrigation levels + irrigation index).
    All,
}

/// `--action-space`.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SpaceKind {
    Discrete,
    Continuous,
}

/// Irrigation levels by default, mm: 0, 10, ..., 50.
pub const DEFAULT_IRRIGATION_LEVELS: &str = "0:50:10";

fn default_levels() -> String {
    DEFAULT_IRRIGATION_LEVELS.into()
}

/// The action options (their command line: [`crate::cli::ActionArgs`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActionOptions {
    /// Which decisions the agent takes: fertilization (default), irrigation or all (N and
    /// water); discrete / continuous: fertilization in that space.
    #[serde(default)]
    pub actions: Option<Actions>,
    /// Discrete or continuous (default: simulate continuous, the other commands discrete).
    #[serde(default)]
    pub action_space: Option<SpaceKind>,
    /// Irrigation levels, mm, 0:MAX:STEP (discrete: 0, STEP, ..., MAX; continuous: 0..MAX).
    #[serde(default = "default_levels")]
    pub irrigation_levels: String,
}

impl Default for ActionOptions {
    fn default() -> Self {
        ActionOptions {
            actions: None,
            action_space: None,
            irrigation_levels: default_levels(),
        }
    }
}

impl ActionOptions {
    /// The mode these options select.
    pub fn mode(&self) -> ActionMode {
        match self.actions {
            Some(Actions::Irrigation) => ActionMode::Irrigation,
            Some(Actions::All) => ActionMode::All,
            _ => ActionMode::Fertilization,
        }
    }

    /// The action space, `default` when neither option names one.
    pub fn space(&self, default: SpaceKind) -> Result<ActionSpace> {
        let implied = match self.actions {
            Some(Actions::Discrete) => Some(SpaceKind::Discrete),
            Some(Actions::Continuous) => Some(SpaceKind::Continuous),
            _ => None,
        };
        let kind = match (implied, self.action_space) {
            (Some(a), Some(b)) if a != b => bail!(
                "--actions {} and --action-space {} disagree (give --actions fertilization \
                 with --action-space)",
                kebab(a),
                kebab(b)
            ),
            (Some(k), _) | (None, Some(k)) => k,
            (None, None) => default,
        };
        let levels: IrrigationLevels = self
            .irrigation_levels
            .parse()
            .map_err(|e| anyhow::anyhow!("--irrigation-levels: {e}"))?;
        Ok(ActionSpace::of(
            self.mode(),
            kind == SpaceKind::Continuous,
            levels,
        ))
    }
}

fn kebab(k: SpaceKind) -> &'static str {
    match k {
        SpaceKind::Discrete => "discrete",
        SpaceKind::Continuous => "continuous",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(actions: Option<Actions>, space: Option<SpaceKind>) -> ActionOptions {
        ActionOptions {
            actions,
            action_space: space,
            ..ActionOptions::default()
        }
    }

    #[test]
    fn old_values_keep_their_meaning_and_modes_take_the_space() {
        let d = SpaceKind::Discrete;
        let c = SpaceKind::Continuous;
        // nothing given: fertilization in the command's default space (unchanged)
        assert_eq!(
            args(None, None).space(c).unwrap(),
            ActionSpace::continuous()
        );
        assert_eq!(args(None, None).space(d).unwrap(), ActionSpace::default());
        assert_eq!(
            args(Some(Actions::Discrete), None).space(c).unwrap(),
            ActionSpace::default()
        );
        assert_eq!(
            args(Some(Actions::Continuous), Some(c)).space(d).unwrap(),
            ActionSpace::continuous()
        );
        let all = args(Some(Actions::All), None).space(d).unwrap();
        assert_eq!(all.discrete_n(), Some(21 * 6));
        let all = args(Some(Actions::All), Some(c)).space(d).unwrap();
        assert_eq!(all.continuous_dim(), Some(2));
        let irr = ActionOptions {
            irrigation_levels: "0:40:20".into(),
            ..args(Some(Actions::Irrigation), None)
        };
        assert_eq!(
            irr.space(d).unwrap(),
            ActionSpace::IrrigationDiscrete {
                levels: 3,
                step_mm: 20.0
            }
        );
        let e = args(Some(Actions::Discrete), Some(c)).space(d).unwrap_err();
        assert!(e.to_string().contains("disagree"), "{e}");
        let bad = ActionOptions {
            irrigation_levels: "0:45:10".into(),
            ..args(Some(Actions::All), None)
        };
        let e = bad.space(d).unwrap_err().to_string();
        assert!(
            e.contains("--irrigation-levels") && e.contains("0:45:10"),
            "{e}"
        );
    }
}
