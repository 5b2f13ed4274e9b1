//! The sequence runner's files, its exact resume at a task boundary, and the strategies'
//! checkpoints.

mod common;

use common::{dqn_config, ppo_config, FlagTasks};
use cropcrl_agents::PolicyKind;
use cropcrl_continual::selection::SELECTION_SEED;
use cropcrl_continual::sequence::{
    adopt_first_task, finished_tasks, read_matrix, run_sequence, task_dir, SequenceRun,
};
use cropcrl_continual::{
    DistillationConfig, EwcConfig, Learner, Method, Plugins, RehearsalConfig, SelectionConfig,
    SequenceSpec, Silent, StrategySettings, TaskEnvs,
};
use std::path::Path;

fn spec() -> SequenceSpec {
    SequenceSpec {
        episodes: vec![40, 30],
        eval_episodes: 3,
        eval_seed: 5,
        optima: None,
        selection: None,
        explore_each_task: false,
        later_task_lr: None,
        fresh_replay_each_task: false,
    }
}

fn settings() -> StrategySettings {
    StrategySettings {
        ewc: EwcConfig {
            fisher_samples: 200,
            ..EwcConfig::default()
        },
        rehearsal: RehearsalConfig {
            pool_size: 150,
            ..Default::default()
        },
        distillation: DistillationConfig {
            pool_size: 150,
            ..Default::default()
        },
    }
}

/// The selection of the methods that select: a candidate every 10 episodes, 3 episodes each.
fn spec_of(method: Method) -> SequenceSpec {
    SequenceSpec {
        selection: method.selects().then_some(SelectionConfig {
            every_episodes: 10,
            episodes: 3,
        }),
        ..spec()
    }
}

fn run(dir: &Path, method: Method) -> cropcrl_continual::Result<cropcrl_continual::SequenceResult> {
    let plugins = Plugins::new(method.strategies(&settings())?);
    let kind = method.algo();
    let sequence = SequenceRun {
        out: dir,
        envs: &FlagTasks,
        spec: &spec_of(method),
        kind,
        plugins: &plugins,
    };
    let fresh = || match kind {
        PolicyKind::Dqn => Learner::dqn(dqn_config(7)),
        PolicyKind::Ppo => Learner::ppo(ppo_config(7)),
    };
    run_sequence(&sequence, fresh, &mut Silent)
}

#[test]
fn resuming_after_a_task_gives_the_same_matrix_as_one_go() {
    for method in [
        Method::CrlEq,
        Method::CrlRq,
        Method::CrlEp,
        Method::Dqn,
        Method::CrlDq,
        Method::CrlDqs,
    ] {
        let whole = tempfile::tempdir().unwrap();
        let once = run(whole.path(), method).unwrap();
        assert_eq!(once.matrix.len(), 2);
        assert_eq!(finished_tasks(whole.path()), 2);
        let (names, rows) = read_matrix(&whole.path().join("matrix.csv")).unwrap();
        assert_eq!(names, vec!["flag0", "flag1"]);
        for (a, b) in rows.iter().flatten().zip(once.matrix.iter().flatten()) {
            assert!((a - b).abs() < 1e-5, "{method}: {a} vs {b}");
        }
        assert!(whole.path().join("metrics.json").is_file());
        let ckpt = task_dir(whole.path(), 0).join("checkpoint");
        assert!(ckpt.join("config.json").is_file());
        match method {
            Method::CrlEq | Method::CrlEp => {
                assert!(ckpt.join("continual/ewc/penalties.safetensors").is_file())
            }
            Method::CrlRq => assert!(ckpt
                .join("continual/rehearsal/pool-0.safetensors")
                .is_file()),
            Method::CrlDq | Method::CrlDqs => assert!(ckpt
                .join("continual/distillation/pool-0.safetensors")
                .is_file()),
            _ => {}
        }

        // interrupted during task 1: its folder never appeared
        let cut = tempfile::tempdir().unwrap();
        run(cut.path(), method).unwrap();
        std::fs::remove_dir_all(task_dir(cut.path(), 1)).unwrap();
        std::fs::remove_file(cut.path().join("matrix.csv")).unwrap();
        std::fs::create_dir(cut.path().join("task-1.partial")).unwrap();
        assert_eq!(finished_tasks(cut.path()), 1);
        let resumed = run(cut.path(), method).unwrap();
        assert_eq!(resumed.matrix, once.matrix, "{method}");
        assert_eq!(resumed.initial, once.initial, "{method}");
    }
}

#[test]
fn rehearsal_refuses_ppo_and_budgets_must_match_the_tasks() {
    let dir = tempfile::tempdir().unwrap();
    let plugins = Plugins::new(Method::CrlRq.strategies(&settings()).unwrap());
    let ppo = SequenceRun {
        out: dir.path(),
        envs: &FlagTasks,
        spec: &spec(),
        kind: PolicyKind::Ppo,
        plugins: &plugins,
    };
    let err = run_sequence(&ppo, || Learner::ppo(ppo_config(1)), &mut Silent)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("rehearsal is for DQN"), "{err}");
    let bad = SequenceSpec {
        episodes: vec![10],
        ..spec()
    };
    let one_budget = SequenceRun {
        spec: &bad,
        kind: PolicyKind::Dqn,
        plugins: &Plugins::new(Vec::new()),
        ..ppo
    };
    let err = run_sequence(&one_budget, || Learner::dqn(dqn_config(1)), &mut Silent)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("one budget"), "{err}");
}

#[test]
fn a_sequence_started_from_another_runs_first_task_ends_as_if_it_had_trained_it() {
    // the first task of a fine-tuning or EWC run, adopted by EWC, distillation and
    // fine-tuning sequences: each ends with the matrix of its own run from scratch
    for source_method in [Method::Dqn, Method::CrlEq] {
        let source = tempfile::tempdir().unwrap();
        run(source.path(), source_method).unwrap();
        for method in [Method::CrlEq, Method::CrlDq, Method::Dqn, Method::CrlDqs] {
            let own = tempfile::tempdir().unwrap();
            let whole = run(own.path(), method).unwrap();
            let adopted = tempfile::tempdir().unwrap();
            let plugins = Plugins::new(method.strategies(&settings()).unwrap());
            let adopting = SequenceRun {
                out: adopted.path(),
                envs: &FlagTasks,
                spec: &spec_of(method),
                kind: PolicyKind::Dqn,
                plugins: &plugins,
            };
            let first = task_dir(source.path(), 0);
            adopt_first_task(
                &adopting,
                &first,
                || Learner::dqn(dqn_config(7)),
                &mut Silent,
            )
            .unwrap();
            assert_eq!(finished_tasks(adopted.path()), 1);
            let r = run(adopted.path(), method).unwrap();
            assert_eq!(r.matrix, whole.matrix, "{method} from {source_method}");
            assert_eq!(r.initial, whole.initial, "{method} from {source_method}");
        }
    }
    // a folder without a finished first task is refused, naming it
    let empty = tempfile::tempdir().unwrap();
    let run = SequenceRun {
        out: &empty.path().join("out"),
        envs: &FlagTasks,
        spec: &spec(),
        kind: PolicyKind::Dqn,
        plugins: &Plugins::new(Vec::new()),
    };
    let e = adopt_first_task(
        &run,
        empty.path(),
        || Learner::dqn(dqn_config(7)),
        &mut Silent,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("is not a finished first task"), "{e}");
}

#[test]
fn a_selected_task_keeps_its_best_scored_weights_and_logs_every_candidate() {
    let dir = tempfile::tempdir().unwrap();
    let r = run(dir.path(), Method::CrlDqs).unwrap();
    assert_eq!(r.matrix.len(), 2);
    // no selection on the first task; on the second a candidate before training and one
    // after every 10 of its 30 episodes
    assert!(!task_dir(dir.path(), 0).join("selection.csv").exists());
    let text = std::fs::read_to_string(task_dir(dir.path(), 1).join("selection.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("episodes,selected,flag0,flag1"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let episodes: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(episodes, vec![0.0, 10.0, 20.0, 30.0]);
    let chosen: Vec<&Vec<f64>> = rows.iter().filter(|r| r[1] == 1.0).collect();
    assert_eq!(chosen.len(), 1, "{text}");
    let score = |r: &Vec<f64>| (r[2] + r[3]) / 2.0;
    let best = rows.iter().map(score).fold(f64::MIN, f64::max);
    let first_best = rows.iter().position(|r| score(r) == best).unwrap();
    assert_eq!(
        rows[first_best][1], 1.0,
        "the first of the best is kept: {text}"
    );
    // the task's checkpoint holds the kept weights: scored again, it gives their returns
    let kept = Learner::load(PolicyKind::Dqn, &task_dir(dir.path(), 1).join("checkpoint")).unwrap();
    for (j, expected) in chosen[0][2..].iter().enumerate() {
        let mut env = FlagTasks.train_env(j).unwrap();
        let again = kept.evaluate(env.as_mut(), 3, SELECTION_SEED).unwrap();
        assert!(
            (again - expected).abs() < 1e-5,
            "task {j}: {again} vs {expected}"
        );
    }
}

/// A sequence of `spec` without strategies, from a fresh agent (DQN: `dqn`; PPO of its seed).
fn plain_sequence(
    dir: &Path,
    kind: PolicyKind,
    spec: &SequenceSpec,
    dqn: cropcrl_agents::DqnConfig,
) -> cropcrl_continual::Result<cropcrl_continual::SequenceResult> {
    let run = SequenceRun {
        out: dir,
        envs: &FlagTasks,
        spec,
        kind,
        plugins: &Plugins::new(Vec::new()),
    };
    let fresh = || match kind {
        PolicyKind::Dqn => Learner::dqn(dqn.clone()),
        PolicyKind::Ppo => Learner::ppo(ppo_config(dqn.seed)),
    };
    run_sequence(&run, fresh, &mut Silent)
}

/// The DQN agent a sequence in `dir` checkpointed after `task`.
fn dqn_after(dir: &Path, task: usize) -> cropcrl_agents::DqnAgent {
    match Learner::load(PolicyKind::Dqn, &task_dir(dir, task).join("checkpoint")).unwrap() {
        Learner::Dqn(a) => *a,
        Learner::Ppo(_) => unreachable!("a DQN checkpoint"),
    }
}

#[test]
fn a_later_task_learning_rate_changes_the_later_tasks_only() {
    let sequence = |dir: &Path, kind: PolicyKind, lr: Option<f64>| {
        let spec = SequenceSpec {
            later_task_lr: lr,
            ..spec()
        };
        plain_sequence(dir, kind, &spec, dqn_config(3))
    };
    let (plain, gentle) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    sequence(plain.path(), PolicyKind::Dqn, None).unwrap();
    sequence(gentle.path(), PolicyKind::Dqn, Some(1e-7)).unwrap();
    let weights = |dir: &Path, task: usize| {
        std::fs::read(task_dir(dir, task).join("checkpoint/online.safetensors")).unwrap()
    };
    assert_eq!(weights(plain.path(), 0), weights(gentle.path(), 0));
    assert_ne!(weights(plain.path(), 1), weights(gentle.path(), 1));
    // at 1e-7 the second task barely moves the weights the first one left; at the first
    // task's rate it moves them
    let windows = FlagTasks.train_env(0).unwrap().reset(11).unwrap();
    let params = |dir: &Path, task: usize| dqn_after(dir, task).q_values(&windows, 1).unwrap();
    let moved = |dir: &Path| {
        let (a, b) = (params(dir, 0), params(dir, 1));
        a.iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f32::max)
    };
    let (plain_moved, gentle_moved) = (moved(plain.path()), moved(gentle.path()));
    assert!(
        gentle_moved < 1e-3 && plain_moved > 100.0 * gentle_moved,
        "largest Q-value change in task 1: {plain_moved} at the first task's rate, {gentle_moved} at 1e-7"
    );
    let ppo = tempfile::tempdir().unwrap();
    let err = sequence(ppo.path(), PolicyKind::Ppo, Some(1e-4))
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("applies to DQN"), "{err}");
}

#[test]
fn a_fresh_replay_each_task_learns_the_later_task_from_its_own_transitions() {
    let sequence = |dir: &Path, kind: PolicyKind, fresh_replay: bool| {
        let spec = SequenceSpec {
            fresh_replay_each_task: fresh_replay,
            ..spec()
        };
        let dqn = cropcrl_agents::DqnConfig {
            buffer_size: 1000,
            ..dqn_config(4)
        };
        plain_sequence(dir, kind, &spec, dqn)
    };
    // the replay's tasks, read off the flag each observation carries
    let flags = |a: &cropcrl_agents::DqnAgent| {
        let rows = a.replay().latest(a.replay().len());
        let width = rows.windows.len() / rows.actions.len();
        let mut seen: Vec<u32> = rows
            .windows
            .chunks(width)
            .map(|w| (w[width - 1] / common::FLAG).round() as u32)
            .collect();
        seen.sort_unstable();
        seen.dedup();
        seen
    };
    let (mixed, own) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    sequence(mixed.path(), PolicyKind::Dqn, false).unwrap();
    sequence(own.path(), PolicyKind::Dqn, true).unwrap();
    let first_task_transitions = dqn_after(own.path(), 0).counters().transitions;
    assert_eq!(
        dqn_after(mixed.path(), 0).counters(),
        dqn_after(own.path(), 0).counters()
    );
    let (m, o) = (dqn_after(mixed.path(), 1), dqn_after(own.path(), 1));
    assert_eq!(flags(&m), vec![0, 1]);
    assert_eq!(flags(&o), vec![1]);
    assert_eq!(o.counters().learn_from, first_task_transitions);
    assert_eq!(
        o.replay().len() as u64,
        o.counters().transitions - first_task_transitions
    );
    // updates wait for learning_starts new transitions
    assert!(o.counters().updates < m.counters().updates);
    let ppo = tempfile::tempdir().unwrap();
    let err = sequence(ppo.path(), PolicyKind::Ppo, true)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("not PPO"), "{err}");
}
