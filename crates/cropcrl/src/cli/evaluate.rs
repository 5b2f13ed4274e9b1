//! `cropcrl evaluate`'s command line: its options, help and defaults, as an
//! [`EvaluateRequest`].

use crate::cli::values::{BackendArg, FormatArg};
use crate::cli::TaskArgs;
use crate::commands::evaluate::EvaluateRequest;
use clap::Args;
use std::path::PathBuf;

/// Evaluate a trained policy (greedy actions) for N episodes per task: mean and 95 %
/// confidence interval (Student t) of reward, yield, N applied and N leached (and water
/// applied, for a policy whose actions include irrigation).
///
/// Episode k uses seed S+k, as in `cropcrl simulate`, so the figures compare with the
/// baselines of `simulate` on the same seeds.
///
/// With --backend dssat the policy acts closed-loop in the real DSSAT-CSM 4.8 (found from
/// DSSAT_CSM, DSSAT_HOME or `pip install dssattools`): one DSSAT run per application + 1.
///
///   cropcrl evaluate --policy runs/dqn99 --weather IUAF9901.WTH --episodes 1 --format json
///
///   cropcrl evaluate --policy runs/dqn99 --weather IUAF9901.WTH --episodes 1 --backend dssat
///
///   cropcrl evaluate --policy runs/dqn99 --wgen --episodes 200 --seed 1000
#[derive(Args, Debug, Clone, PartialEq)]
#[command(verbatim_doc_comment)]
pub struct EvaluateArgs {
    /// A run directory written by `cropcrl train` (or its checkpoint folder).
    #[arg(long)]
    pub policy: PathBuf,
    /// Episodes per task.
    #[arg(long, default_value_t = EvaluateRequest::default().episodes)]
    pub episodes: u32,
    /// Seed of the first episode.
    #[arg(long, default_value_t = EvaluateRequest::default().seed)]
    pub seed: u64,
    #[command(flatten)]
    pub task_args: TaskArgs,
    /// The crop model the policy acts in.
    #[arg(long, value_enum, default_value_t = BackendArg::from(EvaluateRequest::default().backend))]
    pub backend: BackendArg,
    /// Output format.
    #[arg(long, value_enum, default_value_t = FormatArg::from(EvaluateRequest::default().format))]
    pub format: FormatArg,
    /// PPO policies: draw each day's action from the policy's distribution (seeded by the
    /// episode seed) instead of taking the most probable one, i.e. the policy PPO trains.
    #[arg(long)]
    pub sample_actions: bool,
}

impl From<EvaluateArgs> for EvaluateRequest {
    fn from(a: EvaluateArgs) -> Self {
        EvaluateRequest {
            policy: a.policy,
            episodes: a.episodes,
            seed: a.seed,
            task_args: a.task_args.into(),
            backend: a.backend.into(),
            format: a.format.into(),
            sample_actions: a.sample_actions,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::parse;
    use crate::commands::simulate::{BackendKind, Format, TaskOptions};

    #[test]
    fn the_command_line_defaults_are_the_requests() {
        let parsed: EvaluateArgs = parse(&["--policy", "runs/dqn"]).unwrap();
        let expected = EvaluateRequest {
            policy: "runs/dqn".into(),
            ..EvaluateRequest::default()
        };
        assert_eq!(EvaluateRequest::from(parsed), expected);
    }

    #[test]
    fn every_option_reaches_its_field() {
        let argv = [
            "--policy",
            "runs/dqn",
            "--episodes",
            "3",
            "--seed",
            "5",
            "--wgen",
            "--backend",
            "dssat",
            "--format",
            "json",
            "--sample-actions",
        ];
        let parsed: EvaluateArgs = parse(&argv).unwrap();
        let defaults = EvaluateRequest::default();
        let expected = EvaluateRequest {
            policy: "runs/dqn".into(),
            episodes: 3,
            seed: 5,
            task_args: TaskOptions {
                wgen: true,
                ..defaults.task_args.clone()
            },
            backend: BackendKind::Dssat,
            format: Format::Json,
            sample_actions: true,
        };
        assert_eq!(EvaluateRequest::from(parsed), expected);
    }
}
