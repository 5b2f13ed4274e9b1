//! Env-steps per second of the vectorized env in the fertilization mode and in the `all` mode
//! (N and irrigation, `Discrete(21 x 6)`), side by side in one process: the two are timed in
//! alternation, `ROUNDS` times each, and the best round of each is reported, with their ratio.
//! The task and N pattern are the `vec_env` bench's (one fixed generated year); the `all`
//! actions add 30 mm of water half-way between two doses.
//! `cargo run --release -p cropcrl-env --example vec_env_modes -- 64 2000 5 [toy]`
//! (N envs, vector steps per round, rounds; `toy`: the toy model instead of the native one).

use cropcrl_env::toy::ToyBackend;
use cropcrl_env::{
    Action, ActionMode, ActionSpace, Backend, CropEnv, EnvConfig, IrrigationLevels, NativeBackend,
    VecEnv,
};
use std::sync::Arc;
use std::time::Instant;

#[path = "../benches/common/mod.rs"]
mod common;

/// Env-steps per second of `steps` vector steps of these actions, cycled.
fn rate<B: Backend + 'static>(
    venv: &mut VecEnv<CropEnv<B>>,
    actions: &[Vec<Action>],
    steps: usize,
) -> Result<f64, Box<dyn std::error::Error>> {
    let n = actions[0].len();
    let start = Instant::now();
    for t in 0..steps {
        venv.step(&actions[t % actions.len()])?;
    }
    Ok((n * steps) as f64 / start.elapsed().as_secs_f64())
}

fn compare<B: Backend + 'static>(
    backend: B,
    n: usize,
    steps: usize,
    rounds: usize,
) -> Result<(), Box<dyn std::error::Error>> {
    let task = Arc::new(common::fixed_year_task());
    let levels = IrrigationLevels::default();
    let all = EnvConfig {
        action: ActionSpace::of(ActionMode::All, false, levels),
        ..EnvConfig::default()
    };
    let mut fert = VecEnv::new(
        CropEnv::new(task.clone(), backend.clone(), &EnvConfig::default())?,
        n,
    )?;
    let mut both = VecEnv::new(CropEnv::new(task, backend.clone(), &all)?, n)?;
    fert.reset(1)?;
    both.reset(1)?;
    let (fert_actions, all_actions) = (
        common::exploring_actions(n),
        common::exploring_all_actions(n, levels.count),
    );
    let (mut best_fert, mut best_all) = (0.0f64, 0.0f64);
    for _ in 0..rounds {
        best_fert = best_fert.max(rate(&mut fert, &fert_actions, steps)?);
        best_all = best_all.max(rate(&mut both, &all_actions, steps)?);
    }
    println!(
        "{} backend, N = {n}, {steps} vector steps x {rounds} rounds (best round): \
         fertilization {best_fert:.0} env-steps/s, all {best_all:.0} env-steps/s, \
         all / fertilization = {:.3}",
        backend.name(),
        best_all / best_fert
    );
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n = args.first().map(|a| a.parse()).transpose()?.unwrap_or(64);
    let steps = args.get(1).map(|a| a.parse()).transpose()?.unwrap_or(2000);
    let rounds = args.get(2).map(|a| a.parse()).transpose()?.unwrap_or(5);
    if args.get(3).is_some_and(|a| a == "toy") {
        compare(ToyBackend::default(), n, steps, rounds)
    } else {
        compare(NativeBackend, n, steps, rounds)
    }
}
