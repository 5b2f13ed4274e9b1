//! `cropcrl train`: train a GRU-DQN or GRU-PPO fertilization policy on one task.

use crate::figures::curve;

use crate::commands::simulate::{build_tasks, SimulateRequest, SpaceKind, TaskOptions};
use crate::rl_bridge::{AgentEnv, SeasonOutcome};
use crate::trained_run::{
    learner_env, Algo, LearnerEnv, RunConfig, CHECKPOINT_DIR, EPISODES_CSV, EVAL_CSV, EVAL_SEED,
    RUN_FILE,
};
use anyhow::{bail, Context, Result};
use cropcrl_agents::{DqnConfig, EpisodeRecord, Learner, LrAnneal, PpoConfig, VecEnvLike};
use cropcrl_env::{Action, Env, Task};
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A training run of one policy on one task, or jointly on the tasks of a task file (the
/// options of `cropcrl train`, whose help explains each: [`crate::cli::TrainArgs`]). `algo`
/// is required unless the run is resumed (`resume`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainRequest {
    /// The learning algorithm (a resumed run keeps its own).
    pub algo: Option<Algo>,
    /// Episodes (seasons) to train in this call.
    pub episodes: u64,
    /// Seed of the agent and of the environment's episodes.
    pub seed: u64,
    /// The run directory.
    pub out: PathBuf,
    /// Replace an existing run directory.
    pub force: bool,
    /// Continue the run in `out` from its last checkpoint.
    pub resume: bool,
    /// Save a checkpoint every this many episodes (and at the end).
    pub checkpoint_every: u64,
    /// Greedy evaluation episodes at each checkpoint, on fixed seeds 1000000.. (eval.csv); 0 = none.
    pub eval_episodes: u32,
    /// Environments stepped together.
    pub num_envs: usize,
    /// Observations in the GRU's window.
    pub history: usize,
    /// Threads for training (results are reproducible for a given value).
    pub threads: usize,
    pub task_args: TaskOptions,
    pub hyper: HyperParams,
    /// Also draw the oracle's best open-loop schedule in curve.png (a search of seconds).
    pub curve_oracle: bool,
    /// No progress bar.
    pub quiet: bool,
}

impl Default for TrainRequest {
    /// The defaults (those `cropcrl train` shows), with no algorithm, no episodes and an
    /// empty `out`.
    fn default() -> Self {
        TrainRequest {
            algo: None,
            episodes: 0,
            seed: 0,
            out: PathBuf::new(),
            force: false,
            resume: false,
            checkpoint_every: 100,
            eval_episodes: 0,
            num_envs: 1,
            history: 5,
            threads: 2,
            task_args: TaskOptions::default(),
            hyper: HyperParams::default(),
            curve_oracle: false,
            quiet: false,
        }
    }
}

impl TrainRequest {
    /// `episodes` of `algo` into the run folder `out`, every other option at its default.
    pub fn new(algo: Algo, episodes: u64, out: impl Into<PathBuf>) -> Self {
        TrainRequest {
            algo: Some(algo),
            episodes,
            out: out.into(),
            ..TrainRequest::default()
        }
    }
}

/// Policy directory (run.json + checkpoint/) of the best greedy evaluation of a run, kept
/// as SB3's EvalCallback keeps its best model: `evaluate --policy runs/NAME/best`.
pub const BEST_DIR: &str = "best";

/// File of the learning curve in a run directory.
pub const CURVE_PNG: &str = "curve.png";

/// Agent settings on top of a preset; unset ones keep the documented defaults
/// (`DqnConfig::paper`, `PpoConfig::paper`). The options of `cropcrl train` and `crl`, whose
/// help explains each: [`crate::cli::HyperArgs`].
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct HyperParams {
    /// Starting settings: `default` (the paper's network and batch with reward scaling, and
    /// no discounting (gamma 1), for DQN lr 1e-4, no-op-biased exploration and 5-step returns,
    /// for PPO Monte Carlo advantages (lambda 1) and a decaying lr) or `paper` (exactly the
    /// paper's lr 1e-5 and batch 640, unscaled rewards, uniform exploration, one-step DQN,
    /// gamma 0.99; SB3's PPO).
    pub preset: Option<Preset>,
    /// Adam learning rate (DQN 1e-4, paper preset 1e-5; PPO 3e-4).
    pub lr: Option<f64>,
    /// Discount factor (1: the undiscounted season return; paper preset 0.99).
    pub gamma: Option<f64>,
    /// Mini-batch size (DQN 640, PPO 64).
    pub batch_size: Option<usize>,
    /// DQN: transitions before the first update (1000).
    pub learning_starts: Option<u64>,
    /// DQN: one update every this many transitions (4).
    pub train_freq: Option<u64>,
    /// DQN: replay capacity in transitions (75000).
    pub buffer_size: Option<usize>,
    /// DQN: transitions over which epsilon falls from 1 to 0.05 (100000).
    pub eps_decay_steps: Option<u64>,
    /// DQN: target-network copy every this many transitions (1000).
    pub target_update_interval: Option<u64>,
    /// DQN: Double DQN targets.
    pub double_dqn: bool,
    /// DQN: dueling Q-network head, Q = V + A - mean(A) (Wang et al. 2016).
    pub dueling: bool,
    /// DQN: final exploration rate (0.05).
    pub eps_end: Option<f64>,
    /// Rewards are multiplied by this in the TD / value targets (0.01; paper preset 1).
    pub reward_scale: Option<f64>,
    /// PPO: entropy bonus coefficient (0).
    pub ent_coef: Option<f64>,
    /// DQN: a random (epsilon) action is "apply nothing" with this probability, else uniform
    /// (0.9; paper preset 0).
    pub explore_noop_prob: Option<f64>,
    /// DQN: steps of the TD return (5; paper preset 1 = one-step targets).
    pub n_step: Option<usize>,
    /// PPO: steps per environment per rollout (2048).
    pub n_steps: Option<usize>,
    /// PPO: lambda of the generalized advantage estimate (1 = Monte Carlo returns minus the
    /// critic's value; paper preset 0.95).
    pub gae_lambda: Option<f64>,
    /// PPO: passes over each rollout (10).
    pub n_epochs: Option<usize>,
    /// PPO: decay the learning rate linearly to 0 over the run's episodes (over each
    /// task's episodes in `crl`), as CleanRL's anneal_lr; a resumed run keeps its schedule.
    /// On by default; off with `constant_lr` or the paper preset.
    pub anneal_lr: bool,
    /// PPO: keep the learning rate constant (SB3's default; the paper preset does).
    pub constant_lr: bool,
    /// PPO: stop an update's epochs once a mini-batch's approximate KL divergence from the
    /// rollout policy exceeds 1.5 x this (SB3's target_kl; e.g. 0.02).
    pub target_kl: Option<f64>,
    /// PPO: the untrained policy applies nothing with this probability on every day (an action
    /// prior; e.g. 0.99 starts near one application a season instead of a random dose daily).
    pub initial_noop_prob: Option<f64>,
}

/// Starting agent settings of `cropcrl train` (options given on top override them).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// `DqnConfig::paper` / `PpoConfig::paper`: settings that learn the task in budget.
    Default,
    /// `DqnConfig::paper_exact` / `PpoConfig::paper_exact`: the paper's stated settings.
    Paper,
}

/// What the networks see and choose from.
#[derive(Clone, Debug)]
pub(crate) struct EnvShape {
    /// Observations per input window (`--history`).
    pub window: usize,
    pub obs_dim: usize,
    pub actions: usize,
    /// The independent choices an action combines (`[N levels, irrigation levels]` for `all`).
    pub action_factors: Vec<usize>,
}

impl EnvShape {
    pub(crate) fn of(env: &dyn VecEnvLike, window: usize) -> Self {
        EnvShape {
            window,
            obs_dim: env.obs_dim(),
            actions: env.num_actions(),
            action_factors: env.action_factors(),
        }
    }
}

/// The agent's configuration from the options (also `cropcrl crl`'s): the defaults of
/// `--preset`, then every option given.
pub(crate) fn agent_config(
    h: &HyperParams,
    algo: Algo,
    seed: u64,
    threads: usize,
    shape: EnvShape,
    episodes: u64,
) -> Result<serde_json::Value> {
    let EnvShape {
        window,
        obs_dim,
        actions,
        action_factors,
    } = shape;
    Ok(match algo {
        Algo::Dqn => {
            if h.n_steps.is_some()
                || h.n_epochs.is_some()
                || h.ent_coef.is_some()
                || h.anneal_lr
                || h.constant_lr
                || h.target_kl.is_some()
                || h.initial_noop_prob.is_some()
                || h.gae_lambda.is_some()
            {
                bail!("--n-steps, --n-epochs, --gae-lambda, --ent-coef, --anneal-lr, --constant-lr, --target-kl and --initial-noop-prob are PPO settings (--algo ppo; crl methods crl-ep, ppo)");
            }
            let mut c = match h.preset {
                Some(Preset::Paper) => DqnConfig::paper_exact(obs_dim, actions),
                _ => DqnConfig::paper(obs_dim, actions),
            };
            c.net.window_len = window;
            c.seed = seed;
            c.threads = threads;
            c.adam.lr = h.lr.unwrap_or(c.adam.lr);
            c.gamma = h.gamma.unwrap_or(c.gamma);
            c.batch_size = h.batch_size.unwrap_or(c.batch_size);
            c.learning_starts = h.learning_starts.unwrap_or(c.learning_starts);
            c.train_freq = h.train_freq.unwrap_or(c.train_freq);
            c.buffer_size = h.buffer_size.unwrap_or(c.buffer_size);
            c.eps_decay_steps = h.eps_decay_steps.unwrap_or(c.eps_decay_steps);
            c.target_update_interval = h.target_update_interval.unwrap_or(c.target_update_interval);
            c.double_dqn = h.double_dqn;
            c.net.dueling = h.dueling;
            c.eps_end = h.eps_end.unwrap_or(c.eps_end);
            c.reward_scale = h.reward_scale.unwrap_or(c.reward_scale);
            c.n_step = h.n_step.unwrap_or(c.n_step);
            if let Some(p) = h.explore_noop_prob {
                // action 0 is the zero dose of the paper's Discrete(21) doses
                c.explore_default_action = 0;
                c.explore_default_prob = p;
            }
            if action_factors.len() > 1 {
                if c.net.dueling {
                    bail!(
                        "--dueling is for one decision a day: with --actions all the DQN's \
                         branching head (N and water advantages) has its own value unit"
                    );
                }
                // N and water explored apart, each as often as in its own mode, and valued
                // by a branching head
                c.net.branches = action_factors.clone();
                c.explore_factors = action_factors;
            }
            c.validate()?;
            serde_json::to_value(c)?
        }
        Algo::Ppo => {
            if h.learning_starts.is_some()
                || h.train_freq.is_some()
                || h.buffer_size.is_some()
                || h.eps_decay_steps.is_some()
                || h.target_update_interval.is_some()
                || h.double_dqn
                || h.dueling
                || h.eps_end.is_some()
                || h.explore_noop_prob.is_some()
                || h.n_step.is_some()
            {
                bail!(
                    "--learning-starts, --train-freq, --buffer-size, --eps-decay-steps, \
                     --eps-end, --explore-noop-prob, --n-step, --target-update-interval, --double-dqn and --dueling \
                     are DQN settings (--algo dqn; crl methods dqn, crl-eq, crl-rq, crl-dq)"
                );
            }
            let mut c = match h.preset {
                Some(Preset::Paper) => PpoConfig::paper_exact(obs_dim, actions),
                _ => PpoConfig::paper(obs_dim, actions),
            };
            c.actor.window_len = window;
            c.critic.window_len = window;
            c.seed = seed;
            c.threads = threads;
            c.adam.lr = h.lr.unwrap_or(c.adam.lr);
            c.gamma = h.gamma.unwrap_or(c.gamma);
            c.batch_size = h.batch_size.unwrap_or(c.batch_size);
            c.n_steps = h.n_steps.unwrap_or(c.n_steps);
            c.n_epochs = h.n_epochs.unwrap_or(c.n_epochs);
            c.gae_lambda = h.gae_lambda.unwrap_or(c.gae_lambda);
            c.reward_scale = h.reward_scale.unwrap_or(c.reward_scale);
            c.ent_coef = h.ent_coef.unwrap_or(c.ent_coef);
            c.target_kl = h.target_kl.or(c.target_kl);
            let anneal = match h.preset {
                Some(Preset::Paper) => h.anneal_lr,
                _ => !h.constant_lr,
            };
            if anneal {
                c.lr_anneal = Some(LrAnneal::over(0, episodes));
            }
            if let Some(p) = h.initial_noop_prob {
                // action 0 is the zero dose of the paper's Discrete(21) doses
                c.initial_default_action = 0;
                c.initial_default_prob = Some(p);
            }
            if action_factors.len() > 1 {
                // N and water as two categoricals (SB3's MultiDiscrete): the branching head's
                // outputs are the logits of their product
                c.actor.branches = action_factors;
            }
            c.validate()?;
            serde_json::to_value(c)?
        }
    })
}

/// The task of the options; a --task file with several [[task]] tables gives their joint
/// task (one year of one task per episode: joint training, the bar of continual learning).
fn training_task(args: &TaskOptions) -> Result<Arc<Task>> {
    let mut tasks = build_tasks(args)?;
    if tasks.len() == 1 {
        return Ok(tasks.remove(0));
    }
    let names: Vec<&str> = tasks.iter().map(|t| t.name.as_str()).collect();
    let name = format!("joint: {}", names.join(" + "));
    Ok(Arc::new(Task::joint(&name, &tasks)?))
}

pub fn run(args: TrainRequest) -> Result<()> {
    crate::thread_count::check_thread_count("--threads", args.threads)?;
    cropcrl_agents::bench::configure_cpu_threads(args.threads);
    if args.episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    if args.checkpoint_every == 0 {
        bail!("--checkpoint-every must be at least 1");
    }
    if args.num_envs == 0 || args.history == 0 {
        bail!("--num-envs and --history must be at least 1");
    }
    let config = if args.resume {
        resumed_config(&args)?
    } else {
        fresh_config(&args)?
    };
    let env = learner_env(training_task(&config.task)?, &config.task, config.history)?;
    let mut eval_env = env.clone();
    let mut env = AgentEnv::new(env, config.num_envs, config.history)?;
    let ckpt = args.out.join(CHECKPOINT_DIR);
    let mut learner = if args.resume {
        Learner::load(config.algo.kind(), &ckpt)
            .with_context(|| format!("loading the checkpoint {}", ckpt.display()))?
    } else {
        Learner::from_config(config.algo.kind(), config.agent.clone())?
    };
    if args.resume {
        // one row per episode of the checkpoint must be there (eval.csv has one per segment)
        let episodes = learner.episodes();
        truncate_log(&args.out.join(EPISODES_CSV), LOG_HEADER, episodes, episodes)?;
        if config.eval_episodes > 0 {
            truncate_log(&args.out.join(EVAL_CSV), EVAL_HEADER, episodes, 0)?;
        }
    } else {
        crate::made_folder::create_out_folder(&args.out)?;
        std::fs::write(
            args.out.join(RUN_FILE),
            serde_json::to_string_pretty(&config)? + "\n",
        )?;
        write_log_header(&args.out.join(EPISODES_CSV), LOG_HEADER)?;
        if config.eval_episodes > 0 {
            write_log_header(&args.out.join(EVAL_CSV), EVAL_HEADER)?;
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(config.threads)
        .build()?;
    let bar = progress_bar(args.episodes, args.quiet);
    let target = learner.episodes() + args.episodes;
    let outcomes = env.outcomes();
    let mut recent = VecDeque::with_capacity(RECENT);
    let references = curve_references(&config, args.curve_oracle)?;
    // the best greedy evaluation so far (its policy is in best/)
    let mut best = if config.eval_episodes > 0 {
        best_eval_reward(&args.out)?
    } else {
        f64::NEG_INFINITY
    };
    let started = std::time::Instant::now();
    pool.install(|| -> Result<()> {
        while learner.episodes() < target {
            let done = learner.episodes();
            let k = config.checkpoint_every;
            // segments end on multiples of K, so a run resumed from a checkpoint continues
            // exactly as it would have without the interruption
            let segment = (k - done % k).min(target - done);
            let mut rows = Vec::new();
            learner.train(&mut env, segment, |rec| {
                let outcome = outcomes.lock()[rec.env_index];
                rows.push(log_row(rec, &outcome));
                if recent.len() == RECENT {
                    recent.pop_front();
                }
                recent.push_back(rec.total_reward);
                let mean = recent.iter().sum::<f64>() / recent.len() as f64;
                bar.set_message(format!("mean return (last {}) {mean:.1}", recent.len()));
                bar.inc(1);
            })?;
            // the log first: a run stopped between the two resumes from the older checkpoint
            // and drops the extra rows, instead of missing rows it cannot get back
            append_log(&args.out.join(EPISODES_CSV), &rows)?;
            save_checkpoint(&learner, &args.out)?;
            if config.eval_episodes > 0 {
                let row = evaluate_greedy(&learner, &mut eval_env, config.eval_episodes)?;
                append_log(&args.out.join(EVAL_CSV), &[row])?;
                let latest = best_eval_reward(&args.out)?;
                if latest > best {
                    best = latest;
                    save_best(&learner, &args.out)?;
                }
            }
            write_curve(&args.out, &config, &references)?;
        }
        Ok(())
    })?;
    bar.finish_and_clear();
    let secs = started.elapsed().as_secs_f64();
    if !args.quiet {
        eprintln!(
            "trained {} episodes in {secs:.1} s ({:.2} episodes/s); {} episodes in {}",
            args.episodes,
            args.episodes as f64 / secs,
            learner.episodes(),
            args.out.display()
        );
    }
    Ok(())
}

const RECENT: usize = 20;

/// The baselines of the learning curve: mean reward of `none` and `farmer:150` (and of the
/// oracle when asked) on the evaluation seeds of the run's task.
fn curve_references(config: &RunConfig, oracle: bool) -> Result<Vec<curve::Reference>> {
    let mut policies = vec!["none", "farmer:150"];
    if oracle {
        policies.push("oracle");
    }
    let mut out = Vec::new();
    for policy in policies {
        let mut sim = SimulateRequest {
            policy: policy.into(),
            episodes: config.eval_episodes.max(1),
            seed: EVAL_SEED,
            quiet: true,
            task_args: config.task.clone(),
            ..SimulateRequest::default()
        };
        sim.task_args.action.action_space = Some(SpaceKind::Discrete);
        let rows = crate::commands::simulate::episodes(&sim)
            .with_context(|| format!("the {policy} baseline of the learning curve"))?;
        let mean = rows.iter().map(|r| r.1.reward).sum::<f64>() / rows.len().max(1) as f64;
        out.push(curve::Reference {
            name: policy.to_string(),
            value: mean,
        });
    }
    Ok(out)
}

/// Redraws curve.png (and curve.svg) from episodes.csv and eval.csv.
fn write_curve(out: &Path, config: &RunConfig, references: &[curve::Reference]) -> Result<()> {
    let eval_path = out.join(EVAL_CSV);
    let eval = if eval_path.is_file() {
        curve::read_pairs(&eval_path, "reward")?
    } else {
        Vec::new()
    };
    let task = config
        .task
        .weather
        .as_ref()
        .or(config.task.task_file.as_ref())
        .and_then(|w| w.file_stem())
        .map_or("generated weather".to_string(), |s| {
            s.to_string_lossy().into_owned()
        });
    let algo = format!("{:?}", config.algo).to_uppercase();
    let curve = curve::Curve {
        title: format!("{algo} on {task}"),
        training: curve::read_pairs(&out.join(EPISODES_CSV), "return")?,
        eval,
        references: references.to_vec(),
    };
    curve::write_png(&curve, &out.join(CURVE_PNG))
}

fn fresh_config(args: &TrainRequest) -> Result<RunConfig> {
    if args.out.exists() && !args.force {
        bail!(
            "{} already exists; pass --resume to continue that run or --force to replace it",
            args.out.display()
        );
    }
    crate::made_folder::check_made_folder(&args.out, RUN_FILE, "training run")?;
    let algo = args.algo.context("--algo is required")?;
    let env = learner_env(
        training_task(&args.task_args)?,
        &args.task_args,
        args.history,
    )?;
    let probe = AgentEnv::new(env, 1, args.history)?;
    let config = RunConfig {
        cropcrl_version: env!("CARGO_PKG_VERSION").into(),
        algo,
        seed: args.seed,
        num_envs: args.num_envs,
        history: args.history,
        checkpoint_every: args.checkpoint_every,
        eval_episodes: args.eval_episodes,
        threads: args.threads,
        task: absolute_paths(&args.task_args),
        agent: agent_config(
            &args.hyper,
            algo,
            args.seed,
            args.threads,
            EnvShape::of(&probe, args.history),
            args.episodes,
        )?,
    };
    // the old run is removed only once the new settings are known to be valid
    crate::made_folder::remove_made_folder(&args.out, RUN_FILE, "training run")?;
    Ok(config)
}

/// The task options with their files as absolute paths, so a run resumes from anywhere.
fn absolute_paths(task: &TaskOptions) -> TaskOptions {
    let abs = |p: &Option<PathBuf>| {
        p.as_ref()
            .map(|p| std::fs::canonicalize(p).unwrap_or_else(|_| p.clone()))
    };
    TaskOptions {
        weather: abs(&task.weather),
        task_file: abs(&task.task_file),
        filex: abs(&task.filex),
        data_dir: abs(&task.data_dir),
        field: task
            .field
            .map_paths(|p| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf())),
        ..task.clone()
    }
}

/// The settings of the run being resumed; options that would change them are refused.
fn resumed_config(args: &TrainRequest) -> Result<RunConfig> {
    let config = RunConfig::read(&args.out)?;
    if !args.out.join(CHECKPOINT_DIR).join("state.json").is_file() {
        bail!(
            "{} has no checkpoint to resume from ({}/ is missing)",
            args.out.display(),
            CHECKPOINT_DIR
        );
    }
    let given = serde_json::to_value(&args.task_args)?;
    if given != serde_json::to_value(TaskOptions::default())?
        && given != serde_json::to_value(&config.task)?
        && serde_json::to_value(absolute_paths(&args.task_args))?
            != serde_json::to_value(&config.task)?
    {
        bail!(
            "--resume continues with the task of {}; leave the task options out",
            args.out.join(RUN_FILE).display()
        );
    }
    if args.hyper != HyperParams::default() {
        bail!(
            "--resume continues with the agent settings of {}; leave the agent options out",
            args.out.join(RUN_FILE).display()
        );
    }
    if let Some(algo) = args.algo.filter(|a| *a != config.algo) {
        bail!("--algo {algo:?} differs from the run's {:?}", config.algo);
    }
    if args.threads != config.threads {
        eprintln!(
            "note: the run was trained with --threads {}; resuming with {} changes its results",
            config.threads, args.threads
        );
    }
    Ok(RunConfig {
        threads: args.threads,
        ..config
    })
}

/// The highest mean reward of eval.csv (minus infinity without rows); ties keep the earliest.
fn best_eval_reward(out: &Path) -> Result<f64> {
    let path = out.join(EVAL_CSV);
    if !path.is_file() {
        return Ok(f64::NEG_INFINITY);
    }
    Ok(curve::read_pairs(&path, "reward")?
        .into_iter()
        .map(|p| p.1)
        .fold(f64::NEG_INFINITY, f64::max))
}

/// Writes the learner as the policy directory best/ (its run.json and checkpoint/), built
/// next to the old one and swapped in.
fn save_best(learner: &Learner, out: &Path) -> Result<()> {
    let fresh = out.join(format!("{BEST_DIR}.new"));
    let current = out.join(BEST_DIR);
    if fresh.exists() {
        std::fs::remove_dir_all(&fresh)?;
    }
    std::fs::create_dir_all(&fresh)?;
    std::fs::copy(out.join(RUN_FILE), fresh.join(RUN_FILE))?;
    learner.save(&fresh.join(CHECKPOINT_DIR))?;
    if current.exists() {
        std::fs::remove_dir_all(&current)?;
    }
    std::fs::rename(&fresh, &current)
        .with_context(|| format!("moving the best policy to {}", current.display()))
}

/// Writes the checkpoint next to the old one, then swaps them, so an interruption always
/// leaves one complete checkpoint.
fn save_checkpoint(learner: &Learner, out: &Path) -> Result<()> {
    let fresh = out.join(format!("{CHECKPOINT_DIR}.new"));
    let old = out.join(format!("{CHECKPOINT_DIR}.old"));
    let current = out.join(CHECKPOINT_DIR);
    for dir in [&fresh, &old] {
        if dir.exists() {
            std::fs::remove_dir_all(dir)?;
        }
    }
    learner.save(&fresh)?;
    if current.exists() {
        std::fs::rename(&current, &old)?;
    }
    std::fs::rename(&fresh, &current)
        .with_context(|| format!("moving the checkpoint to {}", current.display()))?;
    if old.exists() {
        std::fs::remove_dir_all(&old)?;
    }
    Ok(())
}

const EVAL_HEADER: &str =
    "episode,eval_episodes,reward,yield_kg_ha,n_applied_kg_ha,n_leached_kg_ha\n";

/// The greedy policy's mean reward, yield, N and leaching over the fixed evaluation seeds,
/// as an eval.csv row (the agent's RNG is not touched, so training continues unchanged).
fn evaluate_greedy(learner: &Learner, env: &mut LearnerEnv, episodes: u32) -> Result<String> {
    let mut obs = vec![0.0f32; env.observation_space().dim()];
    let mut sums = [0.0f64; 4];
    for k in 0..episodes as u64 {
        env.reset_into(EVAL_SEED + k, &mut obs)?;
        loop {
            let action = Action::Discrete(learner.greedy(&obs, 1)?[0] as u32);
            let core = env.step_into(action, &mut obs)?;
            sums[0] += core.reward;
            if core.done() {
                break;
            }
        }
        let info = env.info()?;
        sums[1] += info.summary.yield_kg_ha;
        sums[2] += info.summary.n_applied_kg_ha;
        sums[3] += info.summary.leached_kg_ha;
    }
    let n = episodes as f64;
    Ok(format!(
        "{},{episodes},{:.6},{:.3},{:.3},{:.4}\n",
        learner.episodes(),
        sums[0] / n,
        sums[1] / n,
        sums[2] / n,
        sums[3] / n
    ))
}

const LOG_HEADER: &str = "episode,env,return,length,yield_kg_ha,n_applied_kg_ha,n_leached_kg_ha,epsilon,loss,transitions\n";

fn log_row(rec: &EpisodeRecord, o: &SeasonOutcome) -> String {
    format!(
        "{},{},{:.6},{},{:.3},{:.3},{:.4},{:.5},{:.6e},{}\n",
        rec.episode,
        rec.env_index,
        rec.total_reward,
        rec.length,
        o.yield_kg_ha,
        o.n_applied_kg_ha,
        o.n_leached_kg_ha,
        rec.epsilon,
        rec.last_loss,
        rec.transitions
    )
}

fn write_log_header(path: &Path, header: &str) -> Result<()> {
    std::fs::write(path, header).with_context(|| format!("writing {}", path.display()))
}

fn append_log(path: &Path, rows: &[String]) -> Result<()> {
    let mut file = std::fs::OpenOptions::new()
        .append(true)
        .open(path)
        .with_context(|| format!("opening {}", path.display()))?;
    for row in rows {
        file.write_all(row.as_bytes())?;
    }
    Ok(())
}

/// Keeps the header and the rows of the first `episodes` episodes (those the checkpoint holds).
/// Keep the rows of episodes up to `episodes` (those the checkpoint holds). Fewer than
/// `min_rows` kept means the log was emptied or cut: resuming would lose those rows for good,
/// so it is refused and the file left as it is.
fn truncate_log(path: &Path, header: &str, episodes: u64, min_rows: u64) -> Result<()> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot resume: cannot read {}", path.display()))?;
    let mut kept = String::from(header);
    let mut rows = 0;
    for (i, line) in text.lines().enumerate().skip(1) {
        let episode: u64 = line
            .split(',')
            .next()
            .and_then(|f| f.parse().ok())
            .with_context(|| format!("{}: line {}: bad episode field", path.display(), i + 1))?;
        if episode <= episodes {
            kept.push_str(line);
            kept.push('\n');
            rows += 1;
        }
    }
    if rows < min_rows {
        bail!(
            "cannot resume: {} has {rows} episode rows but the checkpoint holds {episodes} \
             episodes (the log was emptied or cut); restore the file, or start a new run \
             (--out elsewhere)",
            path.display()
        );
    }
    std::fs::write(path, kept).with_context(|| format!("writing {}", path.display()))
}

fn progress_bar(total: u64, quiet: bool) -> ProgressBar {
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
    bar
}
