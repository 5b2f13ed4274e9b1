//! `cropcrl crl`: continual reinforcement learning of one fertilization policy across a
//! sequence of weather tasks (paper Sect. 2.3-2.4): `dqn` / `ppo` fine-tuning, CRL-EQ
//! (DQN + EWC), CRL-RQ (DQN + rehearsal), CRL-EP (PPO + EWC). The learning itself is
//! `cropcrl-continual`; this file turns the options into tasks and writes the run folder.

use crate::commands::simulate::{build_tasks, TaskOptions};
use crate::commands::train::HyperParams;
use crate::output::write_atomic;
use crate::rl_bridge::AgentEnv;
use crate::setup;
use crate::trained_run::{learner_env, Algo, RunConfig, EVAL_SEED};
use anyhow::{bail, Context, Result};
use cropcrl_agents::replay::DistillLoss;
use cropcrl_agents::{EpisodeRecord, PolicyKind, VecEnvLike};
use cropcrl_continual::sequence::{
    adopt_first_task, finished_tasks, run_sequence, SequenceRun, SequenceSpec,
};
use cropcrl_continual::{
    DqnFisherObjective, Learner, Method, Observer, Plugins, SelectionConfig, SequenceResult,
    StrategySettings, TaskEnvs,
};
use cropcrl_env::Task;
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A continual-learning run: one policy trained on a sequence of tasks, measuring what it
/// forgets (the options of `cropcrl crl`, whose help explains each: [`crate::cli::CrlArgs`]).
/// `method` and `tasks` are required unless the run is resumed (`resume`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrlRequest {
    /// dqn, crl-eq, crl-rq, crl-ep, ppo, crl-dq or crl-dqs (a resumed run keeps its own).
    pub method: Option<Method>,
    /// The tasks, comma-separated: weather files, years of `data_dir`, or scenarios on `base`.
    pub tasks: Option<String>,
    /// Training episodes per task, comma-separated; the last value repeats [default: 6000,3000].
    pub episodes: Option<String>,
    /// Base weather year of scenario tasks (t+2, p-35, t+2;p-35).
    pub base: Option<PathBuf>,
    /// Folder of yearly weather files for year tasks (1982 -> IUAF8201.WTH).
    pub data_dir: Option<PathBuf>,
    /// Seed of the agent and of the training episodes.
    pub seed: u64,
    /// Greedy evaluation episodes per task after each task (seeds 1000000..).
    pub eval_episodes: usize,
    /// The run directory.
    pub out: PathBuf,
    /// Replace an existing run directory.
    pub force: bool,
    /// Continue the run in `out` after its last finished task, with its config.json.
    pub resume: bool,
    /// Start from the first task of another crl run (its folder) instead of training it
    /// again: the same first task, agent settings, seed, budget, history, envs and threads,
    /// and a DQN method that leaves the agent as trained (dqn, crl-eq, crl-dq, crl-dqs). This run's
    /// strategies consolidate that agent; the result is the one training it again gives.
    pub first_task_from: Option<PathBuf>,
    /// Single-task optimum reward per task, comma-separated (for the normalised metrics).
    pub optima: Option<String>,
    /// EWC: penalty weight lambda (100).
    pub ewc_lambda: Option<f64>,
    /// EWC: samples of a finished task the Fisher information is estimated on (10000).
    pub fisher_samples: Option<usize>,
    /// EWC with DQN: q-value (default: squared gradients of the replayed action's Q), td-loss,
    /// greedy-log-softmax or taken-log-softmax.
    pub fisher_objective: Option<DqnFisherObjective>,
    /// Online EWC: one running Fisher decayed by this factor per task (default: one penalty per task).
    pub online_ewc_decay: Option<f64>,
    /// Rehearsal: transitions per memory pool (75000).
    pub memory_size: Option<usize>,
    /// Rehearsal, beyond the paper: weight of a conservative term (CQL) on the old pools'
    /// rows, against the extrapolation error of their greedy targets (default 0: none).
    pub rehearsal_conservative: Option<f64>,
    /// Distillation (crl-dq, beyond the paper): weight of the regression of Q-values onto the
    /// old tasks' teacher values on their states, beside the TD loss (0.3).
    pub distill_weight: Option<f64>,
    /// Distillation: states kept per finished task (75000).
    pub distill_memory: Option<usize>,
    /// Distillation: match the teacher's Q-values (mse) or their ranking (kl, a KL divergence
    /// of softmax(Q / `distill_temperature`), blind to the values' level).
    pub distill_loss: Option<DistillLossName>,
    /// Distillation with `distill_loss` kl: the softmax temperature, in the network's
    /// (reward-scaled) Q units (0.01).
    pub distill_temperature: Option<f32>,
    /// Validated selection: training episodes between two candidates of a later task
    /// (crl-dqs: 50; 0: off).
    pub select_every: Option<u64>,
    /// DQN: start epsilon's schedule again at each later task.
    #[serde(default)]
    pub explore_each_task: bool,
    /// DQN: Adam's learning rate from the second task on (none: the first task's).
    #[serde(default)]
    pub later_lr: Option<f64>,
    /// DQN: each later task starts with an empty replay.
    #[serde(default)]
    pub fresh_replay: bool,
    /// Environments stepped together.
    pub num_envs: usize,
    /// Observations in the GRU's window.
    pub history: usize,
    /// Threads for training (results are reproducible for a given value).
    pub threads: usize,
    /// Field, season and reward options shared by every task (their weather, WGEN, task file
    /// and scenario are replaced by `tasks`).
    pub task_args: TaskOptions,
    pub hyper: HyperParams,
    /// No progress bar.
    pub quiet: bool,
}

impl Default for CrlRequest {
    /// The defaults (those `cropcrl crl` shows), with no method, no tasks and an empty `out`.
    fn default() -> Self {
        CrlRequest {
            method: None,
            tasks: None,
            episodes: None,
            base: None,
            data_dir: None,
            seed: 0,
            eval_episodes: 1,
            out: PathBuf::new(),
            force: false,
            resume: false,
            first_task_from: None,
            optima: None,
            ewc_lambda: None,
            fisher_samples: None,
            fisher_objective: None,
            online_ewc_decay: None,
            memory_size: None,
            rehearsal_conservative: None,
            distill_weight: None,
            distill_memory: None,
            distill_loss: None,
            distill_temperature: None,
            select_every: None,
            explore_each_task: false,
            later_lr: None,
            fresh_replay: false,
            num_envs: 1,
            history: 5,
            threads: 2,
            task_args: TaskOptions::default(),
            hyper: HyperParams::default(),
            quiet: false,
        }
    }
}

impl CrlRequest {
    /// `method` over `tasks` (comma-separated, as `--tasks`) into `out`, with every other
    /// option at its default.
    pub fn new(method: Method, tasks: &str, out: impl Into<PathBuf>) -> Self {
        CrlRequest {
            method: Some(method),
            tasks: Some(tasks.into()),
            out: out.into(),
            ..CrlRequest::default()
        }
    }
}

/// What distillation matches of the teacher's Q-values (`--distill-loss`).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DistillLossName {
    /// The Q-values themselves (mean squared gap).
    Mse,
    /// Their ranking: a KL divergence of softmax(Q / temperature), blind to the values' level.
    Kl,
}

/// The distillation loss the options ask for, on top of `default`.
fn distill_loss(args: &CrlRequest, default: DistillLoss) -> Result<DistillLoss> {
    let default_temperature = match default {
        DistillLoss::Kl { temperature } => temperature,
        DistillLoss::Mse => 0.01,
    };
    let kind = args.distill_loss.unwrap_or(match default {
        DistillLoss::Kl { .. } => DistillLossName::Kl,
        DistillLoss::Mse => DistillLossName::Mse,
    });
    Ok(match kind {
        DistillLossName::Kl => DistillLoss::Kl {
            temperature: args.distill_temperature.unwrap_or(default_temperature),
        },
        _ if args.distill_temperature.is_some() => {
            bail!("--distill-temperature applies to --distill-loss kl")
        }
        DistillLossName::Mse => DistillLoss::Mse,
    })
}

/// The `task-0` folder of `source` when that run can lend this one its first task: a
/// finished first task of the same settings, by a method that leaves the agent as trained.
fn check_first_task_source(config: &CrlConfig, source: &Path) -> Result<PathBuf> {
    let path = source.join(CONFIG_FILE);
    let text = std::fs::read_to_string(&path).with_context(|| {
        format!(
            "--first-task-from {}: not a crl run folder (cannot read {})",
            source.display(),
            path.display()
        )
    })?;
    let other: CrlConfig =
        serde_json::from_str(&text).with_context(|| path.display().to_string())?;
    let lends = other.method.keeps_first_task_agent();
    if !lends || config.method.algo() != PolicyKind::Dqn {
        bail!(
            "--first-task-from {}: its method {} and this run's {} must both be DQN methods that \
             leave the agent as trained (dqn, crl-eq, crl-dq, crl-dqs; rehearsal replaces the replay)",
            source.display(),
            other.method,
            config.method
        );
    }
    let first = |c: &CrlConfig| -> Result<serde_json::Value> {
        let t = c.tasks.first().context("a crl run without tasks")?;
        Ok(serde_json::to_value(&t.task)?)
    };
    let checks: [(&str, serde_json::Value, serde_json::Value); 7] = [
        ("first task", first(&other)?, first(config)?),
        ("agent settings", other.agent.clone(), config.agent.clone()),
        ("seed", other.seed.into(), config.seed.into()),
        (
            "first task's episodes",
            other.sequence.episodes.first().copied().into(),
            config.sequence.episodes.first().copied().into(),
        ),
        ("history", other.history.into(), config.history.into()),
        ("num_envs", other.num_envs.into(), config.num_envs.into()),
        ("threads", other.threads.into(), config.threads.into()),
    ];
    for (what, theirs, ours) in checks {
        if let Some((at, a, b)) = first_difference(&theirs, &ours, String::new()) {
            let at = if at.is_empty() {
                at
            } else {
                format!(" at {at}")
            };
            bail!(
                "--first-task-from {}: its {what} differ{at} from this run's ({a} vs {b})",
                source.display()
            );
        }
    }
    let task = cropcrl_continual::sequence::task_dir(source, 0);
    if !task.join("evaluation.json").is_file() {
        bail!(
            "--first-task-from {}: its first task is not finished (resume that run first)",
            source.display()
        );
    }
    Ok(task)
}

/// The first place (a dotted path of object keys) where two JSON values differ.
fn first_difference(
    a: &serde_json::Value,
    b: &serde_json::Value,
    at: String,
) -> Option<(String, serde_json::Value, serde_json::Value)> {
    use serde_json::Value;
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
            keys.into_iter().find_map(|k| {
                let path = if at.is_empty() {
                    k.clone()
                } else {
                    format!("{at}.{k}")
                };
                first_difference(
                    x.get(k).unwrap_or(&Value::Null),
                    y.get(k).unwrap_or(&Value::Null),
                    path,
                )
            })
        }
        _ if a != b => Some((at, a.clone(), b.clone())),
        _ => None,
    }
}

/// File of the resolved settings in a crl run directory.
pub const CONFIG_FILE: &str = "config.json";
pub const HEATMAP_FILE: &str = "heatmap.png";

/// One task of the sequence: its name and the task options that build it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SequenceTask {
    pub name: String,
    pub task: TaskOptions,
}

/// Everything a crl run is made with (`config.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CrlConfig {
    pub cropcrl_version: String,
    pub method: Method,
    pub seed: u64,
    pub tasks: Vec<SequenceTask>,
    pub sequence: SequenceSpec,
    pub num_envs: usize,
    pub history: usize,
    pub threads: usize,
    pub strategies: StrategySettings,
    /// The agent's configuration (`DqnConfig` or `PpoConfig`).
    pub agent: serde_json::Value,
    /// The crl run whose first task this one started from (`--first-task-from`).
    #[serde(default)]
    pub first_task_from: Option<PathBuf>,
}

/// Runs (or resumes) the sequence and writes the run folder; prints a summary.
pub fn run(args: CrlRequest) -> Result<()> {
    let quiet = args.quiet;
    let out = args.out.clone();
    let result = run_crl(args)?;
    if !quiet {
        println!("{}", matrix_text(&result));
        let m = &result.metrics;
        println!(
            "average performance {:.2}, forgetting {}, BWT {}, FWT {} ({})",
            m.average_performance,
            opt(m.forgetting),
            opt(m.bwt),
            opt(m.fwt),
            out.display()
        );
    }
    Ok(())
}

fn opt(v: Option<f64>) -> String {
    v.map(|v| format!("{v:.2}")).unwrap_or_else(|| "-".into())
}

fn matrix_text(r: &SequenceResult) -> String {
    let mut s = format!("{:<12}", "after \\ on");
    for n in &r.names {
        s.push_str(&format!(" {n:>12}"));
    }
    for (i, row) in r.matrix.iter().enumerate() {
        s.push_str(&format!("\n{:<12}", r.names[i]));
        for v in row {
            s.push_str(&format!(" {v:>12.2}"));
        }
    }
    s
}

/// Runs (or resumes) the sequence; returns the matrix and metrics instead of printing.
pub fn run_crl(args: CrlRequest) -> Result<SequenceResult> {
    crate::thread_count::check_thread_count("--threads", args.threads)?;
    cropcrl_agents::bench::configure_cpu_threads(args.threads);
    if args.num_envs == 0 || args.history == 0 {
        bail!("--num-envs and --history must be at least 1");
    }
    let config = if args.resume {
        resumed_config(&args)?
    } else {
        fresh_config(&args)?
    };
    let envs = SequenceEnvs::new(&config)?;
    if !args.resume {
        crate::made_folder::remove_made_folder(&args.out, CONFIG_FILE, "crl sequence")?;
        crate::made_folder::create_out_folder(&args.out)?;
        write_atomic(
            &args.out.join(CONFIG_FILE),
            (serde_json::to_string_pretty(&config)? + "\n").as_bytes(),
            false,
        )?;
    }
    let plugins = Plugins::new(config.method.strategies(&config.strategies)?);
    let done = finished_tasks(&args.out);
    // a first task taken from another run is not trained here
    let trained_from = if config.first_task_from.is_some() {
        done.max(1)
    } else {
        done
    };
    let remaining: u64 = config.sequence.episodes.iter().skip(trained_from).sum();
    let mut observer = Progress::new(&config, remaining, args.quiet);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(config.threads)
        .build()?;
    let kind = config.method.algo();
    let agent = config.agent.clone();
    // made on the pool's thread: a SequenceRun holds a `&dyn TaskEnvs`, which is not Send
    let sequence = || SequenceRun {
        out: &args.out,
        envs: &envs,
        spec: &config.sequence,
        kind,
        plugins: &plugins,
    };
    // once its first task is in --out, a run no longer needs the one it came from
    let source = config.first_task_from.as_ref().filter(|_| done == 0);
    if let Some(source) = source {
        let source_task = check_first_task_source(&config, source)?;
        let agent = agent.clone();
        pool.install(|| {
            let fresh = || Learner::from_config(kind, agent);
            adopt_first_task(&sequence(), &source_task, fresh, &mut observer)
        })
        .with_context(|| format!("starting {} from {}", args.out.display(), source.display()))?;
    }
    let result = pool.install(|| {
        let fresh = || Learner::from_config(kind, agent);
        run_sequence(&sequence(), fresh, &mut observer)
    });
    observer.bar.finish_and_clear();
    let result = result.with_context(|| format!("continual run in {}", args.out.display()))?;
    crate::figures::heatmap::write_png(
        &result.names,
        &result.matrix,
        &args.out.join(HEATMAP_FILE),
    )?;
    Ok(result)
}

fn fresh_config(args: &CrlRequest) -> Result<CrlConfig> {
    if args.out.exists() && !args.force {
        bail!(
            "{} already exists; pass --resume to continue that run or --force to replace it",
            args.out.display()
        );
    }
    crate::made_folder::check_made_folder(&args.out, CONFIG_FILE, "crl sequence")?;
    let t = &args.task_args;
    if t.weather.is_some() || t.wgen || t.task_file.is_some() || t.scenario.trim() != "none" {
        bail!("--weather, --wgen, --task and --scenario do not apply to crl: give the tasks with --tasks");
    }
    let method = args.method.context("--method is required")?;
    let list = args.tasks.as_deref().context("--tasks is required")?;
    let tasks = resolve_tasks(list, args.base.as_deref(), args.data_dir.as_deref(), t)?;
    let episodes = match &args.episodes {
        Some(text) => episode_budgets(text, tasks.len())?,
        // the paper's budgets: 6000 episodes for the first task, 3000 for each later one
        None => (0..tasks.len())
            .map(|i| if i == 0 { 6000 } else { 3000 })
            .collect(),
    };
    let optima = args
        .optima
        .as_deref()
        .map(|s| number_list::<f64>(s, "--optima"))
        .transpose()?;
    if let Some(o) = &optima {
        if o.len() != tasks.len() {
            bail!(
                "--optima: {} values for {} tasks (one per task)",
                o.len(),
                tasks.len()
            );
        }
    }
    if args.eval_episodes == 0 {
        bail!("--eval-episodes must be at least 1");
    }
    let mut strategies = StrategySettings::default();
    let e = &mut strategies.ewc;
    e.lambda = args.ewc_lambda.unwrap_or(e.lambda);
    e.fisher_samples = args.fisher_samples.unwrap_or(e.fisher_samples);
    e.dqn_objective = args.fisher_objective.unwrap_or(e.dqn_objective);
    e.online_decay = args.online_ewc_decay.or(e.online_decay);
    e.validate()?;
    let r = &mut strategies.rehearsal;
    r.pool_size = args.memory_size.unwrap_or(r.pool_size);
    if r.pool_size == 0 {
        bail!("--memory-size must be at least 1");
    }
    r.conservative_alpha = args.rehearsal_conservative.unwrap_or(r.conservative_alpha);
    r.validate()?;
    let d = &mut strategies.distillation;
    d.weight = args.distill_weight.unwrap_or(d.weight);
    d.pool_size = args.distill_memory.unwrap_or(d.pool_size);
    d.loss = distill_loss(args, d.loss)?;
    d.validate()?;
    let uses_ewc = matches!(method, Method::CrlEq | Method::CrlEp);
    if !uses_ewc
        && (args.ewc_lambda.is_some()
            || args.fisher_samples.is_some()
            || args.fisher_objective.is_some()
            || args.online_ewc_decay.is_some())
    {
        bail!("the EWC options apply to crl-eq and crl-ep, not {method}");
    }
    if method != Method::CrlRq && args.memory_size.is_some() {
        bail!("--memory-size applies to crl-rq, not {method}");
    }
    if method != Method::CrlRq && args.rehearsal_conservative.is_some() {
        bail!("--rehearsal-conservative applies to crl-rq, not {method}");
    }
    if !method.distills()
        && (args.distill_weight.is_some()
            || args.distill_memory.is_some()
            || args.distill_loss.is_some()
            || args.distill_temperature.is_some())
    {
        bail!("the --distill-* options apply to crl-dq and crl-dqs, not {method}");
    }
    if args.explore_each_task && method.algo() != PolicyKind::Dqn {
        bail!("--explore-each-task applies to DQN methods (epsilon-greedy), not {method}");
    }
    if args.fresh_replay && method.algo() != PolicyKind::Dqn {
        bail!("--fresh-replay applies to DQN methods (a replay buffer), not {method}");
    }
    if let Some(lr) = args.later_lr {
        if method.algo() != PolicyKind::Dqn {
            bail!("--later-lr applies to DQN methods, not {method} (PPO's rate decays over each task)");
        }
        if !(lr > 0.0 && lr.is_finite()) {
            bail!("--later-lr must be a finite number > 0, got {lr}");
        }
    }
    let selection = match args.select_every {
        Some(0) => None,
        Some(every) => Some(SelectionConfig {
            every_episodes: every,
            ..SelectionConfig::default()
        }),
        None => method.selects().then(SelectionConfig::default),
    };
    // the first task's environment gives the network's input and output sizes
    let first = &tasks[0];
    let task = build_tasks(&first.task)?
        .into_iter()
        .next()
        .context("no task")?;
    let probe = AgentEnv::new(
        learner_env(task, &first.task, args.history)?,
        1,
        args.history,
    )?;
    let agent = crate::commands::train::agent_config(
        &args.hyper,
        match method.algo() {
            PolicyKind::Dqn => Algo::Dqn,
            PolicyKind::Ppo => Algo::Ppo,
        },
        args.seed,
        args.threads,
        crate::commands::train::EnvShape::of(&probe, args.history),
        // a PPO learning-rate decay restarts over each task's budget (`Learner::begin_task`)
        episodes[0],
    )?;
    Ok(CrlConfig {
        cropcrl_version: env!("CARGO_PKG_VERSION").into(),
        method,
        seed: args.seed,
        tasks,
        sequence: SequenceSpec {
            episodes,
            eval_episodes: args.eval_episodes,
            eval_seed: EVAL_SEED,
            optima,
            selection,
            explore_each_task: args.explore_each_task,
            later_task_lr: args.later_lr,
            fresh_replay_each_task: args.fresh_replay,
        },
        num_envs: args.num_envs,
        history: args.history,
        threads: args.threads,
        strategies,
        agent,
        first_task_from: args.first_task_from.clone(),
    })
}

fn resumed_config(args: &CrlRequest) -> Result<CrlConfig> {
    let path = args.out.join(CONFIG_FILE);
    let text = std::fs::read_to_string(&path).with_context(|| {
        format!(
            "{} is not a crl run directory: cannot read {}",
            args.out.display(),
            path.display()
        )
    })?;
    let config: CrlConfig =
        serde_json::from_str(&text).with_context(|| format!("{}", path.display()))?;
    if let Some(m) = args.method.filter(|m| *m != config.method) {
        bail!("--method {m} differs from the run's {}", config.method);
    }
    if let Some(list) = &args.tasks {
        let names: Vec<&str> = config.tasks.iter().map(|t| t.name.as_str()).collect();
        let given: Vec<String> = list.split(',').map(|t| task_name(t.trim())).collect();
        if given != names {
            bail!(
                "--tasks {list} differs from the run's {}; leave it out with --resume",
                names.join(",")
            );
        }
    }
    if args.threads != config.threads {
        eprintln!(
            "note: the run was trained with --threads {}; resuming with {} changes its results",
            config.threads, args.threads
        );
    }
    Ok(CrlConfig {
        threads: args.threads,
        ..config
    })
}

fn number_list<T: std::str::FromStr>(text: &str, what: &str) -> Result<Vec<T>> {
    text.split(',')
        .map(|t| {
            t.trim()
                .parse()
                .map_err(|_| anyhow::anyhow!("{what}: {:?} is not a number", t.trim()))
        })
        .collect()
}

/// One budget per task: the list as given, its last value repeated for later tasks.
pub fn episode_budgets(text: &str, tasks: usize) -> Result<Vec<u64>> {
    let given: Vec<u64> = number_list(text, "--episodes")?;
    if given.contains(&0) {
        bail!("--episodes: every budget must be at least 1 episode");
    }
    if given.len() > tasks {
        bail!("--episodes gives {} budgets for {tasks} tasks", given.len());
    }
    let last = *given.last().context("--episodes is empty")?;
    Ok((0..tasks)
        .map(|i| given.get(i).copied().unwrap_or(last))
        .collect())
}

/// The tasks of `--tasks`: weather files, years of `data_dir`, or scenarios on `base`.
pub fn resolve_tasks(
    list: &str,
    base: Option<&Path>,
    data_dir: Option<&Path>,
    template: &TaskOptions,
) -> Result<Vec<SequenceTask>> {
    let mut out = Vec::new();
    for item in list.split(',').map(str::trim) {
        if item.is_empty() {
            bail!("--tasks {list:?}: empty task");
        }
        let canonical = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
        let name = task_name(item);
        let (weather, scenario) = if item.len() == 4 && item.bytes().all(|b| b.is_ascii_digit()) {
            let dir = data_dir.with_context(|| {
                format!("task {item}: a year needs --data-dir (the folder of its .WTH file)")
            })?;
            (Some(year_file(dir, item)?), "none".to_string())
        } else if Path::new(item).is_file() {
            (Some(canonical(Path::new(item))), "none".to_string())
        } else {
            let text = item.replace(';', ",");
            match setup::parse_scenario(&text) {
                // a FileX treatment's task has its own weather year
                Ok(_) if base.is_none() && template.filex.is_some() => (None, text),
                Ok(_) => {
                    let base = base.with_context(|| {
                        format!(
                            "task {item}: a scenario needs --base FILE.WTH (the year it changes) or --filex"
                        )
                    })?;
                    if !base.is_file() {
                        bail!("--base {}: no such file", base.display());
                    }
                    (Some(canonical(base)), text)
                }
                Err(e) => bail!(
                    "task {item:?}: not a weather file, a year of --data-dir, or a scenario ({e})"
                ),
            }
        };
        let task = TaskOptions {
            weather,
            scenario,
            field: template.field.map_paths(canonical),
            filex: template.filex.as_deref().map(canonical),
            data_dir: template.data_dir.as_deref().map(canonical),
            ..template.clone()
        };
        // fail now, naming the task, rather than after hours of training
        build_tasks(&task).with_context(|| format!("task {item}"))?;
        out.push(SequenceTask { name, task });
    }
    Ok(out)
}

/// A task's name: the stem of a weather file (IUAF8201), else the task as written
/// (1982, t+2;p-35).
fn task_name(item: &str) -> String {
    let path = Path::new(item);
    match path.file_stem() {
        Some(stem) if path.is_file() => stem.to_string_lossy().into_owned(),
        _ => item.to_string(),
    }
}

/// The weather file of `year` in `dir`: the one .WTH file whose name ends in YY01
/// (DSSAT's naming: IUAF8201.WTH = station IUAF, 1982, one year).
fn year_file(dir: &Path, year: &str) -> Result<PathBuf> {
    let suffix = format!("{}01", &year[2..]);
    let entries =
        std::fs::read_dir(dir).with_context(|| format!("--data-dir {}", dir.display()))?;
    let mut found: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|e| e.eq_ignore_ascii_case("wth"))
                && p.file_stem()
                    .and_then(|s| s.to_str())
                    .is_some_and(|s| s.ends_with(&suffix))
        })
        .collect();
    found.sort();
    match found.len() {
        1 => Ok(std::fs::canonicalize(&found[0]).unwrap_or_else(|_| found[0].clone())),
        0 => bail!(
            "task {year}: no *{suffix}.WTH file in --data-dir {}",
            dir.display()
        ),
        _ => bail!(
            "task {year}: several weather files for that year in {}: {}",
            dir.display(),
            found
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The tasks' environments (the learner's view of the native simulator).
struct SequenceEnvs {
    tasks: Vec<(SequenceTask, Arc<Task>)>,
    history: usize,
    num_envs: usize,
}

impl SequenceEnvs {
    fn new(config: &CrlConfig) -> Result<Self> {
        let mut tasks = Vec::new();
        for spec in &config.tasks {
            let task = build_tasks(&spec.task)
                .with_context(|| format!("task {}", spec.name))?
                .into_iter()
                .next()
                .context("no task")?;
            tasks.push((spec.clone(), task));
        }
        Ok(SequenceEnvs {
            tasks,
            history: config.history,
            num_envs: config.num_envs,
        })
    }

    fn env(&self, task: usize, num_envs: usize) -> cropcrl_continual::Result<Box<dyn VecEnvLike>> {
        let (spec, t) = &self.tasks[task];
        let as_err =
            |e: String| cropcrl_continual::ContinualError::Env(format!("task {}: {e}", spec.name));
        let env = learner_env(t.clone(), &spec.task, self.history)
            .map_err(|e| as_err(format!("{e:#}")))?;
        let env = AgentEnv::new(env, num_envs, self.history).map_err(|e| as_err(e.to_string()))?;
        Ok(Box::new(env))
    }
}

impl TaskEnvs for SequenceEnvs {
    fn len(&self) -> usize {
        self.tasks.len()
    }
    fn name(&self, task: usize) -> String {
        self.tasks[task].0.name.clone()
    }
    fn train_env(&self, task: usize) -> cropcrl_continual::Result<Box<dyn VecEnvLike>> {
        self.env(task, self.num_envs)
    }
    fn eval_env(&self, task: usize) -> cropcrl_continual::Result<Box<dyn VecEnvLike>> {
        self.env(task, 1)
    }
}

/// Progress bar, and the run.json that makes each task folder a policy directory.
struct Progress<'a> {
    config: &'a CrlConfig,
    bar: ProgressBar,
    recent: VecDeque<f64>,
    task_name: String,
}

impl<'a> Progress<'a> {
    fn new(config: &'a CrlConfig, total: u64, quiet: bool) -> Self {
        let bar = if quiet {
            ProgressBar::hidden()
        } else {
            ProgressBar::new(total)
        };
        bar.set_style(
            ProgressStyle::with_template(
                "{bar:30} {pos}/{len} episodes {per_sec} {msg} {elapsed} (eta {eta})",
            )
            .expect("valid template"),
        );
        Progress {
            config,
            bar,
            recent: VecDeque::new(),
            task_name: String::new(),
        }
    }
}

impl Observer for Progress<'_> {
    fn task_started(&mut self, _task: usize, name: &str, _episodes: u64) {
        self.task_name = name.to_string();
        self.recent.clear();
    }

    fn episode(&mut self, _task: usize, rec: &EpisodeRecord) {
        if self.recent.len() == 20 {
            self.recent.pop_front();
        }
        self.recent.push_back(rec.total_reward);
        let mean = self.recent.iter().sum::<f64>() / self.recent.len() as f64;
        self.bar
            .set_message(format!("task {} mean return {mean:.1}", self.task_name));
        self.bar.inc(1);
    }

    fn task_finished(
        &mut self,
        task: usize,
        dir: &Path,
        _returns: &[f64],
    ) -> cropcrl_continual::Result<()> {
        let c = self.config;
        let run = RunConfig {
            cropcrl_version: c.cropcrl_version.clone(),
            algo: match c.method.algo() {
                PolicyKind::Dqn => Algo::Dqn,
                PolicyKind::Ppo => Algo::Ppo,
            },
            seed: c.seed,
            num_envs: c.num_envs,
            history: c.history,
            checkpoint_every: c.sequence.episodes[task],
            eval_episodes: 0,
            threads: c.threads,
            task: c.tasks[task].task.clone(),
            agent: c.agent.clone(),
        };
        let text = serde_json::to_string_pretty(&run).expect("serialisable") + "\n";
        let path = dir.join(crate::trained_run::RUN_FILE);
        std::fs::write(&path, text)
            .map_err(|source| cropcrl_continual::ContinualError::Io { path, source })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn budgets_repeat_the_last_value_and_refuse_too_many() {
        assert_eq!(
            episode_budgets("6000,3000", 4).unwrap(),
            vec![6000, 3000, 3000, 3000]
        );
        assert_eq!(episode_budgets("5", 2).unwrap(), vec![5, 5]);
        let e = episode_budgets("1,2,3", 2).unwrap_err().to_string();
        assert!(e.contains("3 budgets for 2 tasks"), "{e}");
        let e = episode_budgets("1,x", 2).unwrap_err().to_string();
        assert!(e.contains("\"x\""), "{e}");
        assert!(episode_budgets("0", 1).is_err());
    }
}
