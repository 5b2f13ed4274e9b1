//! The task-sequence runner: one agent trained on tasks one after another (each with its
//! episode budget; the paper: 6000 episodes, then 3000 per later task), the strategies
//! consolidating after each task, a checkpoint after every task, and a greedy evaluation
//! of the current policy on *every* task after each one (row i of the matrix R).
//!
//! Output folder: `initial.json` (returns of the untrained agent, for forward transfer),
//! `task-<i>/` per finished task (`checkpoint/` = the agent, with `continual/<strategy>/`
//! inside; `episodes.csv`; `evaluation.json` = row i of R, written last), `matrix.csv`
//! (header `after_task,<task names>`), and `metrics.json` once the sequence is complete.
//! With validated selection ([`crate::selection`]) a later task's folder also holds
//! `selection.csv` (its candidates' returns on the tasks seen so far, the kept one marked).
//! A task folder is assembled as `task-<i>.partial/` and renamed when complete, so an
//! interrupted run resumes at the last task boundary.

use std::path::{Path, PathBuf};

use cropcrl_agents::{EpisodeRecord, PolicyKind, VecEnvLike};
use serde::{Deserialize, Serialize};

use crate::error::{ContinualError, Result};
use crate::learner::{Learner, TaskLearner};
use crate::metrics::{metrics, Metrics};
use crate::selection::{train_selected, SelectionConfig};
use crate::store;
use crate::strategy::Plugins;

pub const INITIAL_FILE: &str = "initial.json";
pub const MATRIX_CSV: &str = "matrix.csv";
pub const METRICS_FILE: &str = "metrics.json";
pub const CHECKPOINT_DIR: &str = "checkpoint";
pub const STRATEGY_DIR: &str = "continual";
pub const EVALUATION_FILE: &str = "evaluation.json";
pub const EPISODES_CSV: &str = "episodes.csv";
pub const SELECTION_CSV: &str = "selection.csv";

/// The environments of the tasks of a sequence (built on demand).
pub trait TaskEnvs {
    fn len(&self) -> usize;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    fn name(&self, task: usize) -> String;
    /// The environment task `task` is trained on.
    fn train_env(&self, task: usize) -> Result<Box<dyn VecEnvLike>>;
    /// The environment task `task` is evaluated on (greedy policy).
    fn eval_env(&self, task: usize) -> Result<Box<dyn VecEnvLike>>;
}

/// How the sequence is run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SequenceSpec {
    /// Training episodes of each task.
    pub episodes: Vec<u64>,
    /// Greedy evaluation episodes per task and row of R.
    pub eval_episodes: usize,
    /// Seed of the first evaluation episode (the same for every row).
    pub eval_seed: u64,
    /// Single-task optimum per task (normalised metrics), if known.
    #[serde(default)]
    pub optima: Option<Vec<f64>>,
    /// Validated selection of each later task's weights ([`crate::selection`]); none: a
    /// task ends with the weights its last episode left.
    #[serde(default)]
    pub selection: Option<SelectionConfig>,
    /// DQN: epsilon's schedule starts again at each later task (exploration of the new
    /// condition as of a fresh agent, from the weights of the last one).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub explore_each_task: bool,
    /// DQN: Adam's learning rate from the second task on (none: the first task's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub later_task_lr: Option<f64>,
    /// DQN: each later task starts with an empty replay, so that its updates never mix the
    /// old condition's transitions (other dynamics, the same observations) with its own.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub fresh_replay_each_task: bool,
}

/// What a sequence is run with: its output folder, the tasks' environments, the budgets and
/// evaluation, the agent's algorithm and the continual strategies.
#[derive(Clone, Copy)]
pub struct SequenceRun<'a> {
    pub out: &'a Path,
    pub envs: &'a dyn TaskEnvs,
    pub spec: &'a SequenceSpec,
    pub kind: PolicyKind,
    pub plugins: &'a Plugins,
}

/// Callbacks for progress and for files the caller adds to each task folder.
pub trait Observer {
    fn task_started(&mut self, _task: usize, _name: &str, _episodes: u64) {}
    fn episode(&mut self, _task: usize, _record: &EpisodeRecord) {}
    /// Called on the folder of a finished task before it is published.
    fn task_finished(&mut self, _task: usize, _dir: &Path, _returns: &[f64]) -> Result<()> {
        Ok(())
    }
}

/// Does nothing.
pub struct Silent;
impl Observer for Silent {}

#[derive(Clone, Debug, Serialize, Deserialize)]
struct Evaluation {
    after_task: usize,
    task: String,
    /// Mean greedy return on each task of the sequence.
    returns: Vec<f64>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
struct Initial {
    returns: Vec<f64>,
}

/// What a complete (or resumed-to-completion) sequence gives.
#[derive(Clone, Debug)]
pub struct SequenceResult {
    pub names: Vec<String>,
    /// R[i][j].
    pub matrix: Vec<Vec<f64>>,
    /// Returns of the untrained agent per task.
    pub initial: Vec<f64>,
    pub metrics: Metrics,
}

pub fn task_dir(out: &Path, task: usize) -> PathBuf {
    out.join(format!("task-{task}"))
}

/// Number of consecutive finished tasks in `out` (task-0, task-1, ... with their evaluation).
pub fn finished_tasks(out: &Path) -> usize {
    (0..)
        .take_while(|&i| task_dir(out, i).join(EVALUATION_FILE).is_file())
        .count()
}

/// Runs (or, with `resume`, continues) the sequence in `run.out`. `fresh` builds the untrained
/// agent; on resume the agent and the strategies come from the last finished task's
/// checkpoint.
pub fn run_sequence(
    run: &SequenceRun<'_>,
    fresh: impl FnOnce() -> cropcrl_agents::Result<Learner>,
    observer: &mut dyn Observer,
) -> Result<SequenceResult> {
    let SequenceRun {
        out,
        envs,
        spec,
        kind,
        plugins,
    } = *run;
    let t = envs.len();
    if t == 0 {
        return Err(ContinualError::config("tasks", "the sequence has no task"));
    }
    if spec.episodes.len() != t || spec.episodes.contains(&0) {
        return Err(ContinualError::config(
            "episodes",
            format!(
                "need one budget of at least 1 episode per task ({t}), got {:?}",
                spec.episodes
            ),
        ));
    }
    if spec.eval_episodes == 0 {
        return Err(ContinualError::config(
            "eval episodes",
            "must be at least 1",
        ));
    }
    store::create_dir(out)?;
    let done = finished_tasks(out).min(t);
    let names: Vec<String> = (0..t).map(|i| envs.name(i)).collect();
    let mut learner = if done == 0 {
        fresh()?
    } else {
        let ckpt = task_dir(out, done - 1).join(CHECKPOINT_DIR);
        let learner = Learner::load(kind, &ckpt)?;
        plugins.load(&ckpt.join(STRATEGY_DIR))?;
        learner
    };
    let initial_path = out.join(INITIAL_FILE);
    let initial = if initial_path.is_file() {
        store::read_json::<Initial>(&initial_path)?.returns
    } else if done == 0 {
        let returns = evaluate_all(&learner, envs, spec)?;
        store::write_json(
            &initial_path,
            &Initial {
                returns: returns.clone(),
            },
        )?;
        returns
    } else {
        return Err(ContinualError::file(
            &initial_path,
            "missing; cannot resume",
        ));
    };
    let mut matrix = Vec::with_capacity(t);
    for i in 0..done {
        let path = task_dir(out, i).join(EVALUATION_FILE);
        let e: Evaluation = store::read_json(&path)?;
        if e.returns.len() != t {
            return Err(ContinualError::file(
                &path,
                format!("{} returns for a sequence of {t} tasks", e.returns.len()),
            ));
        }
        matrix.push(e.returns);
    }
    for (i, name) in names.iter().enumerate().skip(done) {
        let row = train_task(run, i, name, &mut learner, observer)?;
        matrix.push(row);
        write_matrix(&out.join(MATRIX_CSV), &names, &matrix)?;
    }
    write_matrix(&out.join(MATRIX_CSV), &names, &matrix)?;
    let metrics = metrics(&matrix, Some(&initial), spec.optima.as_deref())?;
    store::write_json(&out.join(METRICS_FILE), &metrics)?;
    Ok(SequenceResult {
        names,
        matrix,
        initial,
        metrics,
    })
}

/// Starts the sequence in `run.out` from the first task of another sequence: `source` is that
/// run's `task-0` folder, trained on the same first task with the same agent, seed and
/// budget (the caller checks), by a method whose strategies leave the agent as it is after
/// the task (fine-tuning, EWC, distillation). Its agent becomes this sequence's after task
/// 0, this sequence's strategies consolidate it as if they had trained it, row 0 of R is
/// evaluated on this sequence's tasks, and [`run_sequence`] then goes on from task 1. Does
/// nothing once task 0 is finished in `out`. The result is the one training task 0 again
/// would give.
pub fn adopt_first_task(
    run: &SequenceRun<'_>,
    source: &Path,
    fresh: impl FnOnce() -> cropcrl_agents::Result<Learner>,
    observer: &mut dyn Observer,
) -> Result<()> {
    let SequenceRun {
        out,
        envs,
        spec,
        kind,
        ..
    } = *run;
    if finished_tasks(out) > 0 {
        return Ok(());
    }
    if !source.join(EVALUATION_FILE).is_file() {
        return Err(ContinualError::file(
            source,
            "is not a finished first task (no evaluation.json)",
        ));
    }
    store::create_dir(out)?;
    let initial_path = out.join(INITIAL_FILE);
    if !initial_path.is_file() {
        let returns = evaluate_all(&fresh()?, envs, spec)?;
        store::write_json(&initial_path, &Initial { returns })?;
    }
    let mut learner = Learner::load(kind, &source.join(CHECKPOINT_DIR))?;
    let log = std::fs::read(source.join(EPISODES_CSV)).map_err(|e| ContinualError::Io {
        path: source.join(EPISODES_CSV),
        source: e,
    })?;
    let mut env = envs.train_env(0)?;
    let finished = FinishedTask {
        task: 0,
        name: &envs.name(0),
        log: &log,
        selection: None,
    };
    finish_task(run, finished, env.as_mut(), &mut learner, observer)?;
    Ok(())
}

fn evaluate_all(learner: &Learner, envs: &dyn TaskEnvs, spec: &SequenceSpec) -> Result<Vec<f64>> {
    (0..envs.len())
        .map(|j| {
            let mut env = envs.eval_env(j)?;
            Ok(learner.evaluate(env.as_mut(), spec.eval_episodes, spec.eval_seed)?)
        })
        .collect()
}

fn train_task(
    run: &SequenceRun<'_>,
    task: usize,
    name: &str,
    learner: &mut Learner,
    observer: &mut dyn Observer,
) -> Result<Vec<f64>> {
    let episodes = run.spec.episodes[task];
    observer.task_started(task, name, episodes);
    let mut env = run.envs.train_env(task)?;
    let mut log = String::from("episode,return,length,epsilon,loss,transitions,penalty\n");
    learner.begin_task(episodes)?;
    if task > 0 {
        begin_later_task(run.spec, learner)?;
    }
    learner.set_hook(run.plugins.hook());
    let on_episode = |rec: &EpisodeRecord| {
        log.push_str(&format!(
            "{},{:.6},{},{:.5},{:.6e},{},{:.6e}\n",
            rec.episode,
            rec.total_reward,
            rec.length,
            rec.epsilon,
            rec.last_loss,
            rec.transitions,
            rec.last_penalty
        ));
        observer.episode(task, rec);
    };
    let trained = match &run.spec.selection {
        Some(config) if task > 0 => {
            train_with_selection(run, task, learner, env.as_mut(), config, on_episode).map(Some)
        }
        _ => learner
            .train(env.as_mut(), episodes, on_episode)
            .map(|()| None)
            .map_err(ContinualError::from),
    };
    learner.set_hook(None);
    let selection = trained?;
    let finished = FinishedTask {
        task,
        name,
        log: log.as_bytes(),
        selection: selection.as_deref(),
    };
    finish_task(run, finished, env.as_mut(), learner, observer)
}

/// What the spec changes in the agent when a later task begins (DQN settings).
fn begin_later_task(spec: &SequenceSpec, learner: &mut Learner) -> Result<()> {
    if spec.explore_each_task {
        learner.restart_exploration()?;
    }
    if let Some(lr) = spec.later_task_lr {
        learner.set_lr(lr)?;
    }
    if spec.fresh_replay_each_task {
        learner.clear_replay()?;
    }
    Ok(())
}

/// Trains task `task` with validated selection on the tasks seen so far; returns the
/// selection's log as CSV.
fn train_with_selection(
    run: &SequenceRun<'_>,
    task: usize,
    learner: &mut Learner,
    env: &mut dyn VecEnvLike,
    config: &SelectionConfig,
    on_episode: impl FnMut(&EpisodeRecord),
) -> Result<String> {
    let mut seen = (0..=task)
        .map(|j| run.envs.train_env(j))
        .collect::<Result<Vec<_>>>()?;
    let episodes = run.spec.episodes[task];
    let log = train_selected(learner, env, &mut seen, episodes, config, on_episode)?;
    let names: Vec<String> = (0..=task).map(|j| run.envs.name(j)).collect();
    Ok(log.to_csv(&names))
}

/// A task whose training is over (or was taken from another run), with its episode log and,
/// with validated selection, the selection's log.
struct FinishedTask<'a> {
    task: usize,
    name: &'a str,
    log: &'a [u8],
    selection: Option<&'a str>,
}

/// After a task's training: the strategies consolidate (on samples of `env`), the policy is
/// evaluated on every task (row `task` of R), and the task folder is assembled as
/// `task-<i>.partial/` and renamed; returns the row.
fn finish_task(
    run: &SequenceRun<'_>,
    finished: FinishedTask<'_>,
    env: &mut dyn VecEnvLike,
    learner: &mut Learner,
    observer: &mut dyn Observer,
) -> Result<Vec<f64>> {
    let SequenceRun {
        out,
        envs,
        spec,
        plugins,
        ..
    } = *run;
    let task = finished.task;
    let wanted = plugins.samples_wanted();
    let samples = if wanted > 0 {
        learner.task_samples(env, wanted, task)?
    } else {
        Default::default()
    };
    for s in plugins.lock().iter_mut() {
        s.after_task(learner.agent_mut(), task, &samples)?;
    }
    let returns = evaluate_all(learner, envs, spec)?;
    let partial = out.join(format!("task-{task}.partial"));
    if partial.exists() {
        std::fs::remove_dir_all(&partial).map_err(|source| ContinualError::Io {
            path: partial.clone(),
            source,
        })?;
    }
    let ckpt = partial.join(CHECKPOINT_DIR);
    learner.save(&ckpt)?;
    plugins.save(&ckpt.join(STRATEGY_DIR))?;
    store::write_atomic(&partial.join(EPISODES_CSV), finished.log)?;
    if let Some(selection) = finished.selection {
        store::write_atomic(&partial.join(SELECTION_CSV), selection.as_bytes())?;
    }
    observer.task_finished(task, &partial, &returns)?;
    store::write_json(
        &partial.join(EVALUATION_FILE),
        &Evaluation {
            after_task: task,
            task: finished.name.to_string(),
            returns: returns.clone(),
        },
    )?;
    let dir = task_dir(out, task);
    let io = |source| ContinualError::Io {
        path: dir.clone(),
        source,
    };
    if dir.exists() {
        std::fs::remove_dir_all(&dir).map_err(io)?;
    }
    std::fs::rename(&partial, &dir).map_err(io)?;
    Ok(returns)
}

/// `after_task,<names>` then one row per finished task.
pub fn write_matrix(path: &Path, names: &[String], rows: &[Vec<f64>]) -> Result<()> {
    let bad = |e: csv::Error| ContinualError::file(path, e.to_string());
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(std::iter::once("after_task").chain(names.iter().map(String::as_str)))
        .map_err(bad)?;
    for (i, row) in rows.iter().enumerate() {
        let cells = std::iter::once(i.to_string()).chain(row.iter().map(|v| format!("{v:.6}")));
        w.write_record(cells).map_err(bad)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| ContinualError::file(path, e.to_string()))?;
    store::write_atomic(path, &bytes)
}

/// Reads a matrix written by [`write_matrix`]: task names and rows.
pub fn read_matrix(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    let bad = |e: csv::Error| ContinualError::file(path, e.to_string());
    let mut r = csv::Reader::from_path(path).map_err(bad)?;
    let names: Vec<String> = r
        .headers()
        .map_err(bad)?
        .iter()
        .skip(1)
        .map(String::from)
        .collect();
    let mut rows = Vec::new();
    for (k, record) in r.records().enumerate() {
        let record = record.map_err(bad)?;
        let row: std::result::Result<Vec<f64>, _> =
            record.iter().skip(1).map(|f| f.parse::<f64>()).collect();
        let row = row.map_err(|e| ContinualError::file(path, format!("line {}: {e}", k + 2)))?;
        rows.push(row);
    }
    Ok((names, rows))
}
