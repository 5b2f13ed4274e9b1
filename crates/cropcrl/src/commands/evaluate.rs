//! `cropcrl evaluate`: a trained policy's mean and 95 % confidence interval of reward,
//! yield, N applied and N leached over N episodes, on the native simulator or closed-loop in
//! the real DSSAT-CSM (`--backend dssat`).

use crate::commands::simulate::{build_tasks, BackendKind, Format, TaskOptions};
use crate::trained_run::TrainedRun;
use anyhow::{bail, Context, Result};
use cropcrl_env::dssat::DssatBackend;
use cropcrl_env::{run_episode, ActionMode, Backend, EpisodeSummary, NativeBackend};
use serde::Serialize;
use std::path::PathBuf;

/// A trained policy's episodes on the tasks of the task options, summarised per task (the
/// options of `cropcrl evaluate`, whose help explains each: [`crate::cli::EvaluateArgs`]).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct EvaluateRequest {
    /// The run folder written by `cropcrl train` (or its checkpoint folder) whose policy acts.
    pub policy: PathBuf,
    /// Episodes per task.
    pub episodes: u32,
    /// Seed of the first episode (episode k uses seed + k).
    pub seed: u64,
    pub task_args: TaskOptions,
    /// The crop model the policy acts in.
    pub backend: BackendKind,
    /// Output format.
    pub format: Format,
    /// PPO policies: draw each day's action from the policy's distribution (seeded by the
    /// episode seed) instead of taking the most probable one, i.e. the policy PPO trains.
    pub sample_actions: bool,
}

impl Default for EvaluateRequest {
    /// The defaults (those `cropcrl evaluate` shows): 100 greedy episodes from seed 0 on the
    /// native simulator, with an empty `policy`.
    fn default() -> Self {
        EvaluateRequest {
            policy: PathBuf::new(),
            episodes: 100,
            seed: 0,
            task_args: TaskOptions::default(),
            backend: BackendKind::Native,
            format: Format::Text,
            sample_actions: false,
        }
    }
}

/// Mean and 95 % confidence interval of one quantity.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Interval {
    pub mean: f64,
    pub ci95_low: f64,
    pub ci95_high: f64,
    pub std: f64,
}

impl Interval {
    /// Student-t interval of the mean (half-width 0 for a single value).
    pub fn of(values: &[f64]) -> Interval {
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let std = if values.len() > 1 {
            (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
        } else {
            0.0
        };
        let half = if values.len() > 1 {
            t_975(values.len() - 1) * std / n.sqrt()
        } else {
            0.0
        };
        Interval {
            mean,
            ci95_low: mean - half,
            ci95_high: mean + half,
            std,
        }
    }
}

/// Two-sided 95 % quantile of Student's t with `df` degrees of freedom.
fn t_975(df: usize) -> f64 {
    const TABLE: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match df {
        0 => f64::NAN,
        1..=30 => TABLE[df - 1],
        31..=60 => 2.000,
        61..=120 => 1.980,
        _ => 1.960,
    }
}

#[derive(Debug, Serialize)]
struct TaskEvaluation {
    task: String,
    episodes: usize,
    reward: Interval,
    yield_kg_ha: Interval,
    n_applied_kg_ha: Interval,
    n_leached_kg_ha: Interval,
    /// Irrigation the policy applied, mm: for policies whose actions include water.
    #[serde(skip_serializing_if = "Option::is_none")]
    irrigation_mm: Option<Interval>,
    /// Wall time per episode (one thread; for DSSAT, its runs included).
    seconds_per_episode: f64,
}

#[derive(Debug, Serialize)]
struct Evaluation {
    policy: String,
    /// `greedy` (most probable action / argmax Q) or `sampled` (--sample-actions).
    actions: &'static str,
    algo: crate::trained_run::Algo,
    backend: &'static str,
    seed: u64,
    tasks: Vec<TaskEvaluation>,
}

pub fn run(args: EvaluateRequest) -> Result<()> {
    cropcrl_agents::bench::configure_cpu_threads(1);
    if args.episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    let mut trained = TrainedRun::open(&args.policy)?;
    if args.sample_actions {
        trained = trained.with_sampled_actions()?;
    }
    let dssat = match args.backend {
        BackendKind::Native => None,
        BackendKind::Dssat => Some(DssatBackend::locate()?),
    };
    let waters = trained.config.task.action.mode() != ActionMode::Fertilization;
    let mut tasks = Vec::new();
    let task_options = &args.task_args;
    for task in build_tasks(task_options)? {
        let started = std::time::Instant::now();
        let summaries = match &dssat {
            None => run_episodes(&trained, &task, task_options, args.seed, args.episodes)?,
            Some(b) => run_episodes_on(
                b.clone(),
                &trained,
                &task,
                task_options,
                args.seed,
                args.episodes,
            )?,
        };
        let seconds_per_episode = started.elapsed().as_secs_f64() / summaries.len() as f64;
        let of = |f: fn(&EpisodeSummary) -> f64| {
            Interval::of(&summaries.iter().map(f).collect::<Vec<_>>())
        };
        tasks.push(TaskEvaluation {
            task: task.name.clone(),
            episodes: summaries.len(),
            reward: of(|s| s.reward),
            yield_kg_ha: of(|s| s.yield_kg_ha),
            n_applied_kg_ha: of(|s| s.n_applied_kg_ha),
            n_leached_kg_ha: of(|s| s.n_leached_kg_ha),
            irrigation_mm: waters.then(|| of(|s| s.irrigation_mm)),
            seconds_per_episode,
        });
    }
    let report = Evaluation {
        policy: args.policy.display().to_string(),
        actions: if trained.sample_actions {
            "sampled"
        } else {
            "greedy"
        },
        algo: trained.config.algo,
        backend: match args.backend {
            BackendKind::Native => "native",
            BackendKind::Dssat => "dssat",
        },
        seed: args.seed,
        tasks,
    };
    print!("{}", format_evaluation(&report, args.format));
    Ok(())
}

/// Episodes `seed..seed+episodes` of one task with the trained policy (greedy).
pub fn run_episodes(
    trained: &TrainedRun,
    task: &std::sync::Arc<cropcrl_env::Task>,
    task_args: &TaskOptions,
    seed: u64,
    episodes: u32,
) -> Result<Vec<EpisodeSummary>> {
    run_episodes_on(NativeBackend, trained, task, task_args, seed, episodes)
}

/// As [`run_episodes`], with the crop model of `backend` behind the same observation
/// normalisation and history window the policy was trained with.
pub fn run_episodes_on<B: Backend>(
    backend: B,
    trained: &TrainedRun,
    task: &std::sync::Arc<cropcrl_env::Task>,
    task_args: &TaskOptions,
    seed: u64,
    episodes: u32,
) -> Result<Vec<EpisodeSummary>> {
    let mut env = trained.env_on(backend, task.clone(), task_args)?;
    let mut policy = trained.acting_policy();
    (0..episodes)
        .map(|k| {
            let seed = seed.wrapping_add(k as u64);
            run_episode(&mut env, &mut policy, seed)
                .with_context(|| format!("task {}, episode seed {seed}", task.name))
        })
        .collect()
}

fn format_evaluation(r: &Evaluation, format: Format) -> String {
    let metrics = |t: &TaskEvaluation| {
        let mut m = vec![
            ("reward", t.reward),
            ("yield_kg_ha", t.yield_kg_ha),
            ("n_applied_kg_ha", t.n_applied_kg_ha),
            ("n_leached_kg_ha", t.n_leached_kg_ha),
        ];
        m.extend(t.irrigation_mm.map(|i| ("irrigation_mm", i)));
        m
    };
    match format {
        Format::Json => serde_json::to_string_pretty(r).expect("serialisable") + "\n",
        Format::Csv => {
            let mut out = String::from("task,episodes,metric,mean,ci95_low,ci95_high,std\n");
            for t in &r.tasks {
                for (name, i) in metrics(t) {
                    out.push_str(&format!(
                        "{},{},{name},{:.4},{:.4},{:.4},{:.4}\n",
                        t.task, t.episodes, i.mean, i.ci95_low, i.ci95_high, i.std
                    ));
                }
            }
            out
        }
        Format::Text => {
            let mut out = format!(
                "policy {} ({:?}, {} actions, {} backend)\n",
                r.policy, r.algo, r.actions, r.backend
            );
            for t in &r.tasks {
                out.push_str(&format!(
                    "task {} ({} episodes, {:.3} s/episode)\n",
                    t.task, t.episodes, t.seconds_per_episode
                ));
                for (name, i) in metrics(t) {
                    out.push_str(&format!(
                        "  {name:<16} {:>10.2}  95% CI [{:.2}, {:.2}]\n",
                        i.mean, i.ci95_low, i.ci95_high
                    ));
                }
            }
            out
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interval_is_student_t_around_the_mean() {
        let i = Interval::of(&[1.0, 2.0, 3.0]);
        assert_eq!(i.mean, 2.0);
        assert!((i.std - 1.0).abs() < 1e-12);
        let half = 4.303 / 3f64.sqrt();
        assert!((i.ci95_high - 2.0 - half).abs() < 1e-12);
        assert!((2.0 - i.ci95_low - half).abs() < 1e-12);
        let one = Interval::of(&[5.0]);
        assert_eq!((one.ci95_low, one.ci95_high), (5.0, 5.0));
    }
}
