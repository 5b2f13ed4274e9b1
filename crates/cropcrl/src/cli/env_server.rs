//! `cropcrl env-server`'s command line: its options, help and defaults, as an
//! [`EnvServerRequest`].

use crate::cli::values::{BackendArg, InfoLevelArg};
use crate::cli::TaskArgs;
use crate::commands::env_server::EnvServerRequest;
use clap::Args;

/// Serve the fertilization environment as JSON lines on standard input and output, for
/// Gymnasium in Python (python/cropcrl_gym.py) or any other language.
///
/// The first line written is the hello: the protocol ("cropcrl-env/1"), the task, the
/// observation (names, units, bounds; an infinite bound is null), the action space and the
/// reward weights. Then every request line gets one response line:
///
///   {"cmd": "reset", "seed": 3}    -> {"obs": [...], "info": {...}}
///   {"cmd": "step", "action": 15}  -> {"obs": [...], "reward": -5.85, "terminated": false,
///                                      "truncated": false, "info": {...}}
///   {"cmd": "spaces"}              -> the hello again
///   {"cmd": "close"}               -> {"closed": true}, and the server exits
///
/// With --num-envs N the server steps N envs together (in parallel) and every field is a list
/// of N, as Gymnasium's vector envs: {"cmd": "step", "actions": [15, 0, ...]} gets "obs",
/// "rewards", "terminated", "truncated", "infos" and "final" (null, or the finished episode's
/// last "obs" and "info" where an env ended: it has already started its next episode, the
/// same-step autoreset). A reset with seed S starts env i on the seed
/// `episode_seed(S, i, 0)` that its info shows.
///
/// A reset without a seed takes the last seed + 1 (0 first). Episodes are those of
/// `cropcrl simulate` with the same options and seed: a season from planting to maturity,
/// the paper's reward (Eq. 2). A request that cannot be served gets {"error": "..."} and
/// changes nothing; the end of the input closes the server. Messages go to standard error.
///
///   cropcrl env-server --weather IUAF8301.WTH --scenario t+2 --history 5
///
///   python3 -c 'import cropcrl_gym; env = cropcrl_gym.CropcrlEnv(scenario="t+2")'
#[derive(Args, Debug, Clone, PartialEq)]
#[command(verbatim_doc_comment)]
pub struct EnvServerArgs {
    #[command(flatten)]
    pub task_args: TaskArgs,
    /// With --task: the name of the task to serve (needed when the file has several).
    #[arg(long)]
    pub task_name: Option<String>,
    /// Observation fields, comma-separated: table1 (the paper's ten variables), all, or names
    /// of the daily state (e.g. xlai,vstage,sw).
    #[arg(long, default_value_t = EnvServerRequest::default().observation)]
    pub observation: String,
    /// Divide each observed value by its field's fixed scale (typical values in 0..1).
    #[arg(long)]
    pub normalize: bool,
    /// Stack the last K observations, oldest first (zeros before the episode's first day).
    #[arg(long, default_value_t = EnvServerRequest::default().history)]
    pub history: usize,
    /// The info of each response: summary, or full (adds the simulator's whole daily state,
    /// and the season summary once the episode is over).
    #[arg(long, value_enum, default_value_t = InfoLevelArg::from(EnvServerRequest::default().info))]
    pub info: InfoLevelArg,
    /// The crop simulator behind the environment.
    #[arg(long, value_enum, default_value_t = BackendArg::from(EnvServerRequest::default().backend))]
    pub backend: BackendArg,
    /// Serve N envs stepped together, with list-valued requests and replies (see above).
    #[arg(long)]
    pub num_envs: Option<usize>,
}

impl From<EnvServerArgs> for EnvServerRequest {
    fn from(a: EnvServerArgs) -> Self {
        EnvServerRequest {
            task_args: a.task_args.into(),
            task_name: a.task_name,
            observation: a.observation,
            normalize: a.normalize,
            history: a.history,
            info: a.info.into(),
            backend: a.backend.into(),
            num_envs: a.num_envs,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::parse;
    use crate::commands::simulate::{BackendKind, TaskOptions};
    use crate::env_options::InfoLevel;

    #[test]
    fn the_command_line_defaults_are_the_requests() {
        let parsed: EnvServerArgs = parse(&[]).unwrap();
        assert_eq!(EnvServerRequest::from(parsed), EnvServerRequest::default());
    }

    #[test]
    fn every_option_reaches_its_field() {
        let argv = [
            "--scenario",
            "t+2",
            "--task-name",
            "hot",
            "--observation",
            "xlai,vstage",
            "--normalize",
            "--history",
            "5",
            "--info",
            "full",
            "--backend",
            "dssat",
            "--num-envs",
            "4",
        ];
        let parsed: EnvServerArgs = parse(&argv).unwrap();
        let expected = EnvServerRequest {
            task_args: TaskOptions {
                scenario: "t+2".into(),
                ..TaskOptions::default()
            },
            task_name: Some("hot".into()),
            observation: "xlai,vstage".into(),
            normalize: true,
            history: 5,
            info: InfoLevel::Full,
            backend: BackendKind::Dssat,
            num_envs: Some(4),
        };
        assert_eq!(EnvServerRequest::from(parsed), expected);
    }
}
