//! `cropcrl crl`'s command line: its options, help and defaults, as a [`CrlRequest`].

use crate::cli::values::DistillLossArg;
use crate::cli::HyperArgs;
use crate::cli::TaskArgs;
use crate::commands::crl::CrlRequest;
use clap::Args;
use cropcrl_continual::{DqnFisherObjective, Method};
use std::path::PathBuf;

/// Train one policy on a sequence of tasks (continual RL) and measure what it forgets.
///
/// METHOD: dqn (DQN fine-tuned task after task), crl-eq (DQN + EWC), crl-rq (DQN +
/// rehearsal of frozen memory pools), crl-ep (PPO + EWC on actor and critic), ppo; beyond the
/// paper, crl-dq (DQN + distillation of the old tasks' Q-values on their states).
///
/// TASKS (comma-separated, in training order), each one of:
///   a weather file (IUAF8201.WTH), a year of --data-dir (1982 -> the *8201.WTH file there),
///   or with --base FILE.WTH a climate scenario on that year: t+0, t+2, p-20; a combined
///   scenario joins its parts with ';' (t+2;p-35), since ',' separates tasks. With --filex
///   (and --treatment) every task is that treatment's, and a scenario changes its own weather
///   unless --base is given (its DSSAT data folder is --filex-data-dir here).
///
/// --episodes: training episodes per task; a shorter list repeats its last value
/// (default 6000,3000: 6000 for the first task, 3000 for each later one, as the paper).
/// After each task the greedy policy is evaluated on every task (--eval-episodes each).
///
/// Writes into --out: config.json (resolved settings, seed, version), task-<i>/ per finished
/// task (a policy directory for `simulate --policy` / `evaluate --policy`: run.json +
/// checkpoint/, with the strategies' state in checkpoint/continual/, episodes.csv,
/// evaluation.json), matrix.csv (R: row = after training task i, column = mean greedy reward
/// on task j), metrics.json (average performance, forgetting, BWT, FWT; *_normalised with
/// --optima), heatmap.png (and .svg). --resume continues at the last finished task.
///
///   cropcrl crl --method crl-eq --tasks 1982,1983 --data-dir ../shared/data/dssat/Weather --out runs/8283EQ
///
///   cropcrl crl --method crl-eq --base IUAF9901.WTH --tasks t+0,t+1,t+2,t+3,t+4,t+5 --out runs/EQT
#[derive(Args, Debug, Clone, PartialEq)]
#[command(verbatim_doc_comment)]
// crl's --data-dir is the folder of year tasks; the FileX data folder takes another name
#[command(mut_arg("filex_data_dir", |a| a.long("filex-data-dir")))]
pub struct CrlArgs {
    /// dqn, crl-eq, crl-rq, crl-ep, ppo or crl-dq (a resumed run keeps its own).
    #[arg(long, value_parser = parse_method, required_unless_present = "resume")]
    pub method: Option<Method>,
    /// The tasks, comma-separated (see above).
    #[arg(long, required_unless_present = "resume")]
    pub tasks: Option<String>,
    /// Training episodes per task, comma-separated; the last value repeats [default: 6000,3000].
    #[arg(long)]
    pub episodes: Option<String>,
    /// Base weather year of scenario tasks (t+2, p-35, t+2;p-35).
    #[arg(long)]
    pub base: Option<PathBuf>,
    /// Folder of yearly weather files for year tasks (1982 -> IUAF8201.WTH).
    #[arg(long)]
    pub data_dir: Option<PathBuf>,
    /// Seed of the agent and of the training episodes.
    #[arg(long, default_value_t = CrlRequest::default().seed)]
    pub seed: u64,
    /// Greedy evaluation episodes per task after each task (seeds 1000000..).
    #[arg(long, default_value_t = CrlRequest::default().eval_episodes)]
    pub eval_episodes: usize,
    /// The run directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace an existing run directory.
    #[arg(long, conflicts_with = "resume")]
    pub force: bool,
    /// Continue the run in --out after its last finished task, with its config.json.
    #[arg(long)]
    pub resume: bool,
    /// Start from the first task of another crl run (its folder) instead of training it
    /// again: the same first task, agent settings, seed, budget, history, envs and threads,
    /// and a DQN method that leaves the agent as trained (dqn, crl-eq, crl-dq, crl-dqs). This run's
    /// strategies consolidate that agent; the result is the one training it again gives.
    #[arg(long, conflicts_with = "resume")]
    pub first_task_from: Option<PathBuf>,
    /// Single-task optimum reward per task, comma-separated (for the normalised metrics).
    #[arg(long)]
    pub optima: Option<String>,
    /// EWC: penalty weight lambda (100).
    #[arg(long)]
    pub ewc_lambda: Option<f64>,
    /// EWC: samples of a finished task the Fisher information is estimated on (10000).
    #[arg(long)]
    pub fisher_samples: Option<usize>,
    /// EWC with DQN: q-value (default: squared gradients of the replayed action's Q), td-loss,
    /// greedy-log-softmax or taken-log-softmax.
    #[arg(long, value_parser = parse_objective)]
    pub fisher_objective: Option<DqnFisherObjective>,
    /// Online EWC: one running Fisher decayed by this factor per task (default: one penalty per task).
    #[arg(long)]
    pub online_ewc_decay: Option<f64>,
    /// Rehearsal: transitions per memory pool (75000).
    #[arg(long)]
    pub memory_size: Option<usize>,
    /// Rehearsal, beyond the paper: weight of a conservative term (CQL) on the old pools'
    /// rows, against the extrapolation error of their greedy targets (default 0: none).
    #[arg(long, allow_hyphen_values = true)]
    pub rehearsal_conservative: Option<f64>,
    /// Distillation (crl-dq, beyond the paper): weight of the regression of Q-values onto the
    /// old tasks' teacher values on their states, beside the TD loss (0.3).
    #[arg(long)]
    pub distill_weight: Option<f64>,
    /// Distillation: states kept per finished task (75000).
    #[arg(long)]
    pub distill_memory: Option<usize>,
    /// Distillation: match the teacher's Q-values (mse) or their ranking (kl, a KL divergence
    /// of softmax(Q / --distill-temperature), blind to the values' level).
    #[arg(long, value_enum)]
    pub distill_loss: Option<DistillLossArg>,
    /// Distillation with --distill-loss kl: the softmax temperature, in the network's
    /// (reward-scaled) Q units (0.01).
    #[arg(long)]
    pub distill_temperature: Option<f32>,
    /// Validated selection (beyond the paper): train each later task in stretches of this
    /// many episodes and keep the weights with the best mean greedy return over the tasks
    /// seen so far, the incoming policy included (crl-dqs: 50; 0: off; any method may use it).
    #[arg(long)]
    pub select_every: Option<u64>,
    /// DQN: start epsilon's schedule again (from 1) at each later task, exploring
    /// the new condition as a fresh agent would, from the last task's weights.
    #[arg(long)]
    pub explore_each_task: bool,
    /// DQN: Adam's learning rate from the second task on (default: the first task's, --lr),
    /// for fine-tuning a converged network more gently than it was trained.
    #[arg(long)]
    pub later_lr: Option<f64>,
    /// DQN: start each later task with an empty replay, so that its updates learn from the
    /// new condition's transitions only (updates wait for --learning-starts of them).
    #[arg(long)]
    pub fresh_replay: bool,
    /// Environments stepped together.
    #[arg(long, default_value_t = CrlRequest::default().num_envs)]
    pub num_envs: usize,
    /// Observations in the GRU's window.
    #[arg(long, default_value_t = CrlRequest::default().history)]
    pub history: usize,
    /// Threads for training (results are reproducible for a given value).
    #[arg(long, default_value_t = CrlRequest::default().threads)]
    pub threads: usize,
    /// Field, season and reward options shared by every task (--weather, --wgen, --task and
    /// --scenario are replaced by --tasks).
    #[command(flatten)]
    pub task_args: TaskArgs,
    #[command(flatten)]
    pub hyper: HyperArgs,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

impl From<CrlArgs> for CrlRequest {
    fn from(a: CrlArgs) -> Self {
        CrlRequest {
            method: a.method,
            tasks: a.tasks,
            episodes: a.episodes,
            base: a.base,
            data_dir: a.data_dir,
            seed: a.seed,
            eval_episodes: a.eval_episodes,
            out: a.out,
            force: a.force,
            resume: a.resume,
            first_task_from: a.first_task_from,
            optima: a.optima,
            ewc_lambda: a.ewc_lambda,
            fisher_samples: a.fisher_samples,
            fisher_objective: a.fisher_objective,
            online_ewc_decay: a.online_ewc_decay,
            memory_size: a.memory_size,
            rehearsal_conservative: a.rehearsal_conservative,
            distill_weight: a.distill_weight,
            distill_memory: a.distill_memory,
            distill_loss: a.distill_loss.map(Into::into),
            distill_temperature: a.distill_temperature,
            select_every: a.select_every,
            explore_each_task: a.explore_each_task,
            later_lr: a.later_lr,
            fresh_replay: a.fresh_replay,
            num_envs: a.num_envs,
            history: a.history,
            threads: a.threads,
            task_args: a.task_args.into(),
            hyper: a.hyper.into(),
            quiet: a.quiet,
        }
    }
}

fn parse_method(s: &str) -> std::result::Result<Method, String> {
    s.parse()
        .map_err(|e: cropcrl_continual::ContinualError| e.to_string())
}

fn parse_objective(s: &str) -> std::result::Result<DqnFisherObjective, String> {
    s.parse()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::parse;
    use crate::commands::simulate::TaskOptions;
    use crate::commands::train::HyperParams;

    #[test]
    fn the_command_line_defaults_are_the_requests() {
        let parsed: CrlArgs =
            parse(&["--method", "crl-eq", "--tasks", "a,b", "--out", "o"]).unwrap();
        assert_eq!(
            CrlRequest::from(parsed),
            CrlRequest::new(Method::CrlEq, "a,b", "o")
        );
        let resumed: CrlArgs = parse(&["--resume", "--out", "o"]).unwrap();
        assert_eq!(
            CrlRequest::from(resumed),
            CrlRequest {
                resume: true,
                out: "o".into(),
                ..CrlRequest::default()
            }
        );
    }

    #[test]
    fn every_option_reaches_its_field() {
        let argv = [
            "--method",
            "crl-dq",
            "--tasks",
            "t+0,t+1",
            "--episodes",
            "4,2",
            "--base",
            "B.WTH",
            "--data-dir",
            "years",
            "--seed",
            "3",
            "--eval-episodes",
            "2",
            "--out",
            "o",
            "--force",
            "--first-task-from",
            "other",
            "--optima",
            "1,2",
            "--ewc-lambda",
            "50",
            "--fisher-samples",
            "20",
            "--fisher-objective",
            "td-loss",
            "--online-ewc-decay",
            "0.9",
            "--memory-size",
            "30",
            "--rehearsal-conservative",
            "-0.5",
            "--distill-weight",
            "0.4",
            "--distill-memory",
            "40",
            "--distill-loss",
            "kl",
            "--distill-temperature",
            "0.02",
            "--select-every",
            "25",
            "--explore-each-task",
            "--num-envs",
            "3",
            "--history",
            "4",
            "--threads",
            "1",
            "--quiet",
            "--filex",
            "X.MZX",
            "--filex-data-dir",
            "dssat",
            "--lr",
            "0.01",
            "--later-lr",
            "0.00002",
            "--fresh-replay",
        ];
        let parsed: CrlArgs = parse(&argv).unwrap();
        let defaults = CrlRequest::default();
        let expected = CrlRequest {
            method: Some(Method::CrlDq),
            tasks: Some("t+0,t+1".into()),
            episodes: Some("4,2".into()),
            base: Some("B.WTH".into()),
            data_dir: Some("years".into()),
            seed: 3,
            eval_episodes: 2,
            out: "o".into(),
            force: true,
            resume: false,
            first_task_from: Some("other".into()),
            optima: Some("1,2".into()),
            ewc_lambda: Some(50.0),
            fisher_samples: Some(20),
            fisher_objective: Some(DqnFisherObjective::TdLoss),
            online_ewc_decay: Some(0.9),
            memory_size: Some(30),
            rehearsal_conservative: Some(-0.5),
            distill_weight: Some(0.4),
            distill_memory: Some(40),
            distill_loss: Some(crate::commands::crl::DistillLossName::Kl),
            distill_temperature: Some(0.02),
            select_every: Some(25),
            explore_each_task: true,
            later_lr: Some(2e-5),
            fresh_replay: true,
            num_envs: 3,
            history: 4,
            threads: 1,
            // crl's --data-dir is the folder of year tasks, --filex-data-dir the FileX's
            task_args: TaskOptions {
                filex: Some("X.MZX".into()),
                data_dir: Some("dssat".into()),
                ..defaults.task_args.clone()
            },
            hyper: HyperParams {
                lr: Some(0.01),
                ..HyperParams::default()
            },
            quiet: true,
        };
        assert_eq!(CrlRequest::from(parsed), expected);
    }

    #[test]
    fn a_bad_method_is_refused_with_the_known_ones() {
        let e = parse::<CrlArgs>(&["--method", "crl-zz", "--tasks", "x", "--out", "o"])
            .unwrap_err()
            .to_string();
        assert!(e.contains("crl-eq"), "{e}");
        let e = parse::<CrlArgs>(&["--tasks", "x", "--out", "o"])
            .unwrap_err()
            .to_string();
        assert!(e.contains("--method"), "{e}");
    }
}
