//! Env-steps per second of the vectorized env on one fixed generated year (the `vec_env`
//! bench's `fixed` task and action pattern) without criterion, for profilers:
//! `cargo run --release -p cropcrl-env --example vec_env_throughput -- 64 20000 [wgen]`
//! (N envs, steps of the whole vector; `wgen`: a fresh WGEN year per episode, the default
//! task, instead of the fixed year); threads from `RAYON_NUM_THREADS`.

use cropcrl_env::{Action, CropEnv, EnvConfig, NativeBackend, Task, VecEnv};
use std::sync::Arc;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n = args.first().map(|a| a.parse()).transpose()?.unwrap_or(64);
    let steps: usize = args.get(1).map(|a| a.parse()).transpose()?.unwrap_or(2000);
    let wgen = args.get(2).is_some_and(|a| a == "wgen");
    let year = cropcrl_weather::wgen::generate(
        &cropcrl_weather::wgen::WgenParams::ames(),
        &cropcrl_weather::Site::ames(),
        2001,
        1,
        1,
    );
    let task = Arc::new(if wgen {
        Task::ames_wgen()
    } else {
        Task::years("fixed", vec![year], None, Default::default())?
    });
    let env = CropEnv::new(task, NativeBackend, &EnvConfig::default())?;
    let mut venv = VecEnv::new(env, n)?;
    venv.reset(1)?;
    let actions: Vec<Vec<Action>> = (0..16)
        .map(|t| {
            (0..n)
                .map(|i| Action::Discrete(if (i + t) % 16 == 0 { 6 } else { 0 }))
                .collect()
        })
        .collect();
    let start = Instant::now();
    let mut reward_sum = 0.0;
    for t in 0..steps {
        reward_sum += venv.step(&actions[t % 16])?.rewards[0];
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
