//! The action options every environment command shares, as [`ActionOptions`] (which
//! states their contract).

use crate::cli::values::{ActionsArg, SpaceKindArg};
use crate::commands::action_options::ActionOptions;
use clap::Args;

/// The action options (`--actions`, `--action-space`, `--irrigation-levels`).
#[derive(Args, Debug, Clone, PartialEq)]
pub struct ActionArgs {
    /// Which decisions the agent takes: fertilization (default), irrigation or all (N and
    /// water); discrete / continuous: fertilization in that space.
    #[arg(long, value_enum)]
    pub actions: Option<ActionsArg>,
    /// Discrete or continuous (default: simulate continuous, the other commands discrete).
    #[arg(long, value_enum)]
    pub action_space: Option<SpaceKindArg>,
    /// Irrigation levels, mm, 0:MAX:STEP (discrete: 0, STEP, ..., MAX; continuous: 0..MAX).
    #[arg(long, default_value_t = ActionOptions::default().irrigation_levels)]
    pub irrigation_levels: String,
}

impl From<ActionArgs> for ActionOptions {
    fn from(a: ActionArgs) -> Self {
        ActionOptions {
            actions: a.actions.map(Into::into),
            action_space: a.action_space.map(Into::into),
            irrigation_levels: a.irrigation_levels,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::parse;
    use crate::commands::action_options::{Actions, SpaceKind};

    #[test]
    fn the_command_line_defaults_are_the_requests() {
        let parsed: ActionArgs = parse(&[]).unwrap();
        assert_eq!(ActionOptions::from(parsed), ActionOptions::default());
    }

    #[test]
    fn every_option_reaches_its_field() {
        let argv = [
            "--actions",
            "irrigation",
            "--action-space",
            "continuous",
            "--irrigation-levels",
            "0:40:20",
        ];
        let parsed: ActionArgs = parse(&argv).unwrap();
        let expected = ActionOptions {
            actions: Some(Actions::Irrigation),
            action_space: Some(SpaceKind::Continuous),
            irrigation_levels: "0:40:20".into(),
        };
        assert_eq!(ActionOptions::from(parsed), expected);
        assert!(parse::<ActionArgs>(&["--actions", "binary"]).is_err());
    }
}
