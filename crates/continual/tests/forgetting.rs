//! Fine-tuning forgets task 0 of the flag-bandit sequence; EWC and rehearsal keep it.

mod common;

use common::{dqn_config, ppo_config, FlagTasks, LENGTH};
use cropcrl_agents::PolicyKind;
use cropcrl_continual::sequence::{run_sequence, SequenceRun};
use cropcrl_continual::{
    DistillationConfig, EwcConfig, Learner, Method, Plugins, RehearsalConfig, SequenceSpec, Silent,
    StrategySettings,
};

const EPISODES: u64 = 150;

fn spec() -> SequenceSpec {
    SequenceSpec {
        episodes: vec![EPISODES, 300],
        eval_episodes: 10,
        eval_seed: 99,
        optima: Some(vec![LENGTH as f64, LENGTH as f64]),
        selection: None,
        explore_each_task: false,
        later_task_lr: None,
        fresh_replay_each_task: false,
    }
}

fn settings() -> StrategySettings {
    StrategySettings {
        ewc: EwcConfig {
            lambda: std::env::var("CRL_LAMBDA")
                .ok()
                .and_then(|v| v.parse().ok())
                .unwrap_or(100.0),
            dqn_objective: std::env::var("CRL_OBJ")
                .ok()
                .and_then(|v| v.parse().ok())
                .unwrap_or_default(),
            fisher_samples: 400,
            ..EwcConfig::default()
        },
        rehearsal: RehearsalConfig {
            pool_size: 400,
            ..Default::default()
        },
        distillation: DistillationConfig {
            pool_size: 400,
            ..Default::default()
        },
    }
}

/// R of one method and seed.
fn matrix(method: Method, seed: u64) -> Vec<Vec<f64>> {
    let dir = tempfile::tempdir().unwrap();
    let plugins = Plugins::new(method.strategies(&settings()).unwrap());
    let kind = method.algo();
    let sequence = SequenceRun {
        out: dir.path(),
        envs: &FlagTasks,
        spec: &spec(),
        kind,
        plugins: &plugins,
    };
    let fresh = || match kind {
        PolicyKind::Dqn => Learner::dqn(dqn_config(seed)),
        PolicyKind::Ppo => Learner::ppo(ppo_config(seed)),
    };
    let r = run_sequence(&sequence, fresh, &mut Silent).unwrap();
    r.matrix
}

#[test]
fn ewc_rehearsal_and_distillation_keep_task_0_that_fine_tuning_forgets() {
    let seeds = [1u64, 2, 3, 4, 5, 6];
    let mut kept = std::collections::BTreeMap::new();
    for method in [Method::Dqn, Method::CrlEq, Method::CrlRq, Method::CrlDq] {
        let rows: Vec<_> = seeds.iter().map(|&s| matrix(method, s)).collect();
        kept.insert(method.name(), rows);
    }
    let mean = |m: &str, f: &dyn Fn(&Vec<Vec<f64>>) -> f64| {
        kept[m].iter().map(f).sum::<f64>() / seeds.len() as f64
    };
    let learned = mean("dqn", &|r| r[0][0]);
    let forgotten = mean("dqn", &|r| r[1][0]);
    eprintln!("{kept:?}");
    eprintln!(
        "task 0 after task 0: {learned:.2}; after task 1: dqn {forgotten:.2}, crl-eq {:.2}, crl-rq {:.2}, crl-dq {:.2} (of {LENGTH})",
        mean("crl-eq", &|r| r[1][0]),
        mean("crl-rq", &|r| r[1][0]),
        mean("crl-dq", &|r| r[1][0])
    );
    assert!(
        learned > 0.8 * LENGTH as f64,
        "task 0 not learned: {learned}"
    );
    assert!(
        learned - forgotten > 3.0,
        "fine-tuning did not forget: {learned} -> {forgotten}"
    );
    for m in ["crl-eq", "crl-rq", "crl-dq"] {
        let final0 = mean(m, &|r| r[1][0]);
        assert!(
            final0 > forgotten + 2.0,
            "{m} keeps {final0}, fine-tuning {forgotten}"
        );
        // and in most seeds, not on average only
        let wins = (0..seeds.len())
            .filter(|&k| kept[m][k][1][0] > kept["dqn"][k][1][0])
            .count();
        assert!(
            wins >= 4,
            "{m} beats fine-tuning in {wins} of {} seeds",
            seeds.len()
        );
        // while still learning task 1
        let final1 = mean(m, &|r| r[1][1]);
        assert!(
            final1 > 0.6 * LENGTH as f64,
            "{m} did not learn task 1: {final1}"
        );
    }
}
