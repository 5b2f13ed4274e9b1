//! The command line's spelling of the requests' enums (`--actions all`, `--backend dssat`,
//! ...): one clap `ValueEnum` per enum, with the help of each value, converted both ways, so
//! a value on one side without its match on the other does not compile.

use crate::commands::action_options::{Actions, SpaceKind};
use crate::commands::crl::DistillLossName;
use crate::commands::simulate::{BackendKind, Format};
use crate::commands::train::Preset;
use crate::commands::validate::Format as ValidateFormat;
use crate::env_options::InfoLevel;
use crate::trained_run::Algo;

/// A clap value enum `$arg` mirroring the request enum `$domain` variant for variant.
macro_rules! values_of {
    ($(#[$meta:meta])* $arg:ident => $domain:ident { $($(#[$vmeta:meta])* $v:ident,)* }) => {
        $(#[$meta])*
        #[derive(Copy, Clone, Debug, PartialEq, Eq, clap::ValueEnum)]
        pub enum $arg {
            $($(#[$vmeta])* $v,)*
        }

        impl From<$arg> for $domain {
            fn from(a: $arg) -> Self {
                match a {
                    $($arg::$v => $domain::$v,)*
                }
            }
        }

        impl From<$domain> for $arg {
            fn from(d: $domain) -> Self {
                match d {
                    $($domain::$v => $arg::$v,)*
                }
            }
        }
    };
}

values_of! {
    /// `--actions`: a mode, or (as before) the fertilization mode in a space.
    ActionsArg => Actions {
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
}

values_of! {
    /// `--action-space`.
    SpaceKindArg => SpaceKind {
        Discrete,
        Continuous,
    }
}

values_of! {
    /// `--format` of `simulate`, `evaluate` and `season`.
    FormatArg => Format {
        Text,
        Json,
        Csv,
    }
}

values_of! {
    /// `--format` of `validate`.
    ValidateFormatArg => ValidateFormat {
        Text,
        Json,
    }
}

values_of! {
    /// `--backend`: the crop simulator behind the environment.
    BackendArg => BackendKind {
        /// cropcrl's own CERES-Maize simulator.
        Native,
        /// The DSSAT-CSM 4.8 executable (DSSAT_CSM, DSSAT_HOME, or `pip install dssattools`),
        /// replayed event by event: (applications + 1) DSSAT runs per episode.
        Dssat,
    }
}

values_of! {
    /// `--info` of `env-server`: what the info of each step holds.
    InfoLevelArg => InfoLevel {
        /// Day, stage, N and leaching (today and in total), yield, status, seed, steps.
        Summary,
        /// The summary plus the simulator's whole daily state, and the season summary once the
        /// episode is over.
        Full,
    }
}

values_of! {
    /// `--preset`: starting agent settings (options given on top override them).
    PresetArg => Preset {
        /// `DqnConfig::paper` / `PpoConfig::paper`: settings that learn the task in budget.
        Default,
        /// `DqnConfig::paper_exact` / `PpoConfig::paper_exact`: the paper's stated settings.
        Paper,
    }
}

values_of! {
    /// `--algo`: the learning algorithm.
    AlgoArg => Algo {
        Dqn,
        Ppo,
    }
}

values_of! {
    /// `--distill-loss`: what distillation matches of the teacher's Q-values.
    DistillLossArg => DistillLossName {
        /// The Q-values themselves (mean squared gap).
        Mse,
        /// Their ranking: a KL divergence of softmax(Q / --distill-temperature).
        Kl,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::ValueEnum;
    use serde::Serialize;

    /// Every command-line value is spelled as its request value is in JSON.
    fn spelled_alike<A: ValueEnum + Copy + Into<D>, D: Serialize>() {
        for a in A::value_variants() {
            let name = a.to_possible_value().unwrap().get_name().to_string();
            let json = serde_json::to_value((*a).into()).unwrap();
            assert_eq!(json, serde_json::Value::String(name));
        }
    }

    #[test]
    fn command_line_values_are_the_requests_json_values() {
        spelled_alike::<ActionsArg, Actions>();
        spelled_alike::<SpaceKindArg, SpaceKind>();
        spelled_alike::<FormatArg, Format>();
        spelled_alike::<ValidateFormatArg, ValidateFormat>();
        spelled_alike::<DistillLossArg, DistillLossName>();
        spelled_alike::<InfoLevelArg, InfoLevel>();
        spelled_alike::<BackendArg, BackendKind>();
        spelled_alike::<PresetArg, Preset>();
        spelled_alike::<AlgoArg, Algo>();
        assert_eq!(Actions::from(ActionsArg::All), Actions::All);
        assert_eq!(BackendArg::from(BackendKind::Dssat), BackendArg::Dssat);
    }
}
