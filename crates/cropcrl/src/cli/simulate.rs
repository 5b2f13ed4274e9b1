//! `cropcrl simulate`'s command line: its options, help and defaults, as a
//! [`SimulateRequest`].

use crate::cli::values::{BackendArg, FormatArg};
use crate::cli::TaskArgs;
use crate::commands::simulate::SimulateRequest;
use clap::Args;

/// Run a fertilization policy for N episodes (seasons) and report reward, yield, N and leaching.
///
/// Each episode is one season from planting to maturity; the reward is the paper's Eq. 2
/// (w1*yield - w2*N - w3*leaching). Episode k uses seed S+k. Weather: a fixed year (--weather),
/// a fresh WGEN Ames year per episode (--wgen, the default), or the tasks of a TOML file (--task).
///
/// POLICY: none, farmer[:KG] (one application at planting, default 150), iuaf56, iuaf224
/// (the IUAF9901 rates, at planting), split[:P:S[:V]] (P at planting + S when VSTAGE reaches V;
/// default 40:80:6), n:DAP=KG,... (a dated schedule, days after planting), with --actions
/// irrigation or all a water rule too, alone or after `+`: rainfed, irrigate:MM@EVERY_DAYS,
/// auto-irrigate:THRESHOLD_PCT (DSSAT's automatic irrigation, top 30 cm; e.g.
/// farmer:150+auto-irrigate:50), water:DAP=MM,... (e.g. n:28=40,56=20+water:49=20, which
/// replays a schedule `simulate` printed, on either backend), oracle (the best open-loop schedule of <= 3
/// applications, and of water in those modes, knowing the weather),
/// or a run directory written by `cropcrl train` (its trained policy, acting greedily; a PPO
/// policy samples its actions instead with --sample-actions).
///
///   cropcrl simulate --policy farmer:150 --episodes 100 --seed 1 --scenario t+2 --format json
///
///   cropcrl simulate --policy oracle --weather IUAF8301.WTH
///
///   cropcrl simulate --policy split --weather IUAF9901.WTH --backend dssat
#[derive(Args, Debug, Clone, PartialEq)]
#[command(verbatim_doc_comment)]
pub struct SimulateArgs {
    /// The policy to run (see above).
    #[arg(long, default_value_t = SimulateRequest::default().policy)]
    pub policy: String,
    /// Number of episodes (per task).
    #[arg(long, default_value_t = SimulateRequest::default().episodes)]
    pub episodes: u32,
    /// Seed of the first episode (episode k uses seed + k).
    #[arg(long, default_value_t = SimulateRequest::default().seed)]
    pub seed: u64,
    #[command(flatten)]
    pub task_args: TaskArgs,
    /// The crop simulator behind the environment.
    #[arg(long, value_enum, default_value_t = BackendArg::from(SimulateRequest::default().backend))]
    pub backend: BackendArg,
    /// Oracle: candidate application days (days after planting), comma-separated.
    #[arg(long, default_value_t = SimulateRequest::default().oracle_days)]
    pub oracle_days: String,
    /// Oracle: candidate amounts per application, kg N/ha, comma-separated.
    #[arg(long, default_value_t = SimulateRequest::default().oracle_amounts)]
    pub oracle_amounts: String,
    /// Oracle: most applications in a schedule.
    #[arg(long, default_value_t = SimulateRequest::default().oracle_max_applications)]
    pub oracle_max_applications: usize,
    /// Output format.
    #[arg(long, value_enum, default_value_t = FormatArg::from(SimulateRequest::default().format))]
    pub format: FormatArg,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// A trained PPO policy: draw each day's action from its distribution (seeded by the
    /// episode seed) instead of taking the most probable one, as `evaluate --sample-actions`.
    #[arg(long)]
    pub sample_actions: bool,
}

impl From<SimulateArgs> for SimulateRequest {
    fn from(a: SimulateArgs) -> Self {
        SimulateRequest {
            policy: a.policy,
            episodes: a.episodes,
            seed: a.seed,
            task_args: a.task_args.into(),
            backend: a.backend.into(),
            oracle_days: a.oracle_days,
            oracle_amounts: a.oracle_amounts,
            oracle_max_applications: a.oracle_max_applications,
            format: a.format.into(),
            quiet: a.quiet,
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
        let parsed: SimulateArgs = parse(&[]).unwrap();
        assert_eq!(SimulateRequest::from(parsed), SimulateRequest::default());
    }

    #[test]
    fn every_option_reaches_its_field() {
        let argv = [
            "--policy",
            "oracle",
            "--episodes",
            "3",
            "--seed",
            "5",
            "--wgen",
            "--backend",
            "dssat",
            "--oracle-days",
            "0,28",
            "--oracle-amounts",
            "40,80",
            "--oracle-max-applications",
            "2",
            "--format",
            "csv",
            "--quiet",
            "--sample-actions",
        ];
        let parsed: SimulateArgs = parse(&argv).unwrap();
        let defaults = SimulateRequest::default();
        let expected = SimulateRequest {
            policy: "oracle".into(),
            episodes: 3,
            seed: 5,
            task_args: TaskOptions {
                wgen: true,
                ..defaults.task_args.clone()
            },
            backend: BackendKind::Dssat,
            oracle_days: "0,28".into(),
            oracle_amounts: "40,80".into(),
            oracle_max_applications: 2,
            format: Format::Csv,
            quiet: true,
            sample_actions: true,
        };
        assert_eq!(SimulateRequest::from(parsed), expected);
    }
}
