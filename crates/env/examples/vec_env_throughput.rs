//! Env-steps per second of the vectorized env on one fixed generated year (the `vec_env`
//! bench's `fixed` task and action pattern) without criterion, for profilers:
//! `cargo run --release -p cropcrl-env --example vec_env_throughput -- 64 20000 [wgen]`
//! (N envs, steps of the whole vector; `wgen`: a fresh WGEN year per episode, the default
//! task, instead of the fixed year); threads from `RAYON_NUM_THREADS`.

use cropcrl_env::{CropEnv, EnvConfig, NativeBackend, Task, VecEnv};
use std::sync::Arc;
use std::time::Instant;

#[path = "../benches/common/mod.rs"]
mod common;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n = args.first().map(|a| a.parse()).transpose()?.unwrap_or(64);
    let steps: usize = args.get(1).map(|a| a.parse()).transpose()?.unwrap_or(2000);
    let wgen = args.get(2).is_some_and(|a| a == "wgen");
    let task = Arc::new(if wgen {
        Task::ames_wgen()
    } else {
        common::fixed_year_task()
    });
    let env = CropEnv::new(task, NativeBackend, &EnvConfig::default())?;
    let mut venv = VecEnv::new(env, n)?;
    venv.reset(1)?;
    let actions = common::exploring_actions(n);
    let start = Instant::now();
    let mut reward_sum = 0.0;
    for t in 0..steps {
        reward_sum += venv.step(&actions[t % actions.len()])?.rewards[0];
    }
    let s = start.elapsed().as_secs_f64();
    let env_steps = (n * steps) as f64;
    println!(
        "N = {n}: {env_steps} env-steps in {s:.3} s = {:.0} steps/s ({:.2} us/step; reward sum {reward_sum:.1})",
        env_steps / s,
        s / env_steps * 1e6
    );
    Ok(())
}
