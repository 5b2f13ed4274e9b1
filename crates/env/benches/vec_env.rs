//! Env-steps per second of the vectorized env, N = 1, 64, 1024 (criterion reports the
//! throughput in elements/s = env-steps/s). Default observation (Table 1), Discrete(21),
//! auto-reset included, for two tasks: one fixed year (`vec_env_native_fixed`, like the
//! paper's single-year tasks) and a fresh WGEN Ames year per episode (`vec_env_native_wgen`,
//! the default task; each auto-reset also generates a year of weather).
//!
//! `cargo bench -p cropcrl-env --bench vec_env` (native simulator);
//! `CROPCRL_BENCH_BACKEND=toy cargo bench ...` for the env machinery alone;
//! `CROPCRL_BENCH_TASK=fixed` or `=wgen` for one of the two tasks only.
//! Threads: rayon's default (all cores), or `RAYON_NUM_THREADS=2`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use cropcrl_env::toy::ToyBackend;
use cropcrl_env::{Backend, CropEnv, EnvConfig, NativeBackend, Task, VecEnv};
use std::sync::Arc;

mod common;

/// The benchmarked tasks (both unless `CROPCRL_BENCH_TASK` names one).
fn tasks() -> Vec<(Task, &'static str)> {
    let only = std::env::var("CROPCRL_BENCH_TASK").ok();
    let mut tasks = Vec::new();
    if only.as_deref() != Some("wgen") {
        tasks.push((common::fixed_year_task(), "fixed"));
    }
    if only.as_deref() != Some("fixed") {
        tasks.push((Task::ames_wgen(), "wgen"));
    }
    tasks
}

fn bench_backend<B: Backend + 'static>(c: &mut Criterion, backend: B) {
    for (task, kind) in tasks() {
        bench_task(c, backend.clone(), Arc::new(task), kind);
    }
}

fn bench_task<B: Backend + 'static>(c: &mut Criterion, backend: B, task: Arc<Task>, kind: &str) {
    let env = CropEnv::new(task, backend.clone(), &EnvConfig::default()).expect("env");
    let mut group = c.benchmark_group(format!("vec_env_{}_{kind}", backend.name()));
    for n in [1usize, 64, 1024] {
        let mut venv = VecEnv::new(env.clone(), n).expect("vec env");
        venv.reset(1).expect("reset");
        let actions = common::exploring_actions(n);
        let mut t = 0;
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                t = (t + 1) % actions.len();
                venv.step(&actions[t]).expect("step").rewards[0]
            })
        });
    }
    group.finish();
}

fn benches(c: &mut Criterion) {
    match std::env::var("CROPCRL_BENCH_BACKEND").as_deref() {
        Ok("toy") => bench_backend(c, ToyBackend::default()),
        _ => bench_backend(c, NativeBackend),
    }
}

criterion_group!(name = vec_env; config = Criterion::default().sample_size(20); targets = benches);
criterion_main!(vec_env);
