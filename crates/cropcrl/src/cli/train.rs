//! `cropcrl train`'s command line: its options, help and defaults, as a [`TrainRequest`].

use crate::cli::values::AlgoArg;
use crate::cli::HyperArgs;
use crate::cli::TaskArgs;
use crate::commands::train::TrainRequest;
use clap::Args;
use std::path::PathBuf;

/// Train a GRU-DQN or GRU-PPO policy on one task (the task options of `cropcrl simulate`),
/// or jointly on the tasks of a --task file.
///
/// Writes into --out: run.json (the resolved settings, seed and cropcrl version),
/// episodes.csv (one row per episode), checkpoint/ (the agent: weights, optimiser,
/// replay, RNG and counters), saved every --checkpoint-every episodes and at the end, and
/// curve.png (training returns, their moving average, the greedy evaluations of eval.csv and
/// the no-N and farmer:150 baselines on the evaluation seed; --curve-oracle adds the oracle).
/// With --eval-episodes, best/ holds the policy of the best greedy evaluation so far
/// (`cropcrl evaluate --policy runs/NAME/best`).
/// --resume continues a run exactly from its last checkpoint with the settings of its
/// run.json, for --episodes more episodes. A --task file with several [[task]] tables
/// (real years, one soil) trains one policy on all of them at once, one year of one task
/// drawn per episode: joint training, the bar a continual-learning sequence is measured by.
///
///   cropcrl train --algo dqn --weather IUAF9901.WTH --episodes 6000 --seed 1 --out runs/dqn99
///
///   cropcrl train --resume --out runs/dqn99 --episodes 1000
#[derive(Args, Debug, Clone, PartialEq)]
#[command(verbatim_doc_comment)]
pub struct TrainArgs {
    /// The learning algorithm (a resumed run keeps its own).
    #[arg(long, value_enum, required_unless_present = "resume")]
    pub algo: Option<AlgoArg>,
    /// Episodes (seasons) to train in this call.
    #[arg(long)]
    pub episodes: u64,
    /// Seed of the agent and of the environment's episodes.
    #[arg(long, default_value_t = TrainRequest::default().seed)]
    pub seed: u64,
    /// The run directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace an existing run directory.
    #[arg(long, conflicts_with = "resume")]
    pub force: bool,
    /// Continue the run in --out from its last checkpoint.
    #[arg(long)]
    pub resume: bool,
    /// Save a checkpoint every this many episodes (and at the end).
    #[arg(long, default_value_t = TrainRequest::default().checkpoint_every)]
    pub checkpoint_every: u64,
    /// Greedy evaluation episodes at each checkpoint, on fixed seeds 1000000.. (eval.csv); 0 = none.
    #[arg(long, default_value_t = TrainRequest::default().eval_episodes)]
    pub eval_episodes: u32,
    /// Environments stepped together.
    #[arg(long, default_value_t = TrainRequest::default().num_envs)]
    pub num_envs: usize,
    /// Observations in the GRU's window.
    #[arg(long, default_value_t = TrainRequest::default().history)]
    pub history: usize,
    /// Threads for training (results are reproducible for a given value).
    #[arg(long, default_value_t = TrainRequest::default().threads)]
    pub threads: usize,
    #[command(flatten)]
    pub task_args: TaskArgs,
    #[command(flatten)]
    pub hyper: HyperArgs,
    /// Also draw the oracle's best open-loop schedule in curve.png (a search of seconds).
    #[arg(long)]
    pub curve_oracle: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

impl From<TrainArgs> for TrainRequest {
    fn from(a: TrainArgs) -> Self {
        TrainRequest {
            algo: a.algo.map(Into::into),
            episodes: a.episodes,
            seed: a.seed,
            out: a.out,
            force: a.force,
            resume: a.resume,
            checkpoint_every: a.checkpoint_every,
            eval_episodes: a.eval_episodes,
            num_envs: a.num_envs,
            history: a.history,
            threads: a.threads,
            task_args: a.task_args.into(),
            hyper: a.hyper.into(),
            curve_oracle: a.curve_oracle,
            quiet: a.quiet,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::parse;
    use crate::commands::simulate::TaskOptions;
    use crate::commands::train::HyperParams;
    use crate::trained_run::Algo;

    #[test]
    fn the_command_line_defaults_are_the_requests() {
        let parsed: TrainArgs = parse(&["--algo", "ppo", "--episodes", "7", "--out", "o"]).unwrap();
        assert_eq!(
            TrainRequest::from(parsed),
            TrainRequest::new(Algo::Ppo, 7, "o")
        );
        let resumed: TrainArgs = parse(&["--resume", "--episodes", "2", "--out", "o"]).unwrap();
        assert_eq!(
            TrainRequest::from(resumed),
            TrainRequest {
                resume: true,
                episodes: 2,
                out: "o".into(),
                ..TrainRequest::default()
            }
        );
    }

    #[test]
    fn every_option_reaches_its_field() {
        let argv = [
            "--algo",
            "dqn",
            "--episodes",
            "9",
            "--seed",
            "4",
            "--out",
            "o",
            "--force",
            "--checkpoint-every",
            "3",
            "--eval-episodes",
            "2",
            "--num-envs",
            "2",
            "--history",
            "4",
            "--threads",
            "1",
            "--scenario",
            "t+2",
            "--double-dqn",
            "--curve-oracle",
            "--quiet",
        ];
        let parsed: TrainArgs = parse(&argv).unwrap();
        let defaults = TrainRequest::default();
        let expected = TrainRequest {
            algo: Some(Algo::Dqn),
            episodes: 9,
            seed: 4,
            out: "o".into(),
            force: true,
            resume: false,
            checkpoint_every: 3,
            eval_episodes: 2,
            num_envs: 2,
            history: 4,
            threads: 1,
            task_args: TaskOptions {
                scenario: "t+2".into(),
                ..defaults.task_args.clone()
            },
            hyper: HyperParams {
                double_dqn: true,
                ..HyperParams::default()
            },
            curve_oracle: true,
            quiet: true,
        };
        assert_eq!(TrainRequest::from(parsed), expected);
        let e = parse::<TrainArgs>(&["--resume", "--force", "--episodes", "1", "--out", "o"])
            .unwrap_err()
            .to_string();
        assert!(e.contains("--force") && e.contains("--resume"), "{e}");
    }
}
