//! Seconds to estimate EWC's diagonal Fisher of the paper's Q-network (GRU 64 -> 64 ->
//! 21 actions, windows of 5 x 18 observations) on 10 000 transitions, per objective:
//!
//!   cargo run --release -p cropcrl-continual --example fisher_speed [-- SAMPLES]

use candle_core::Device;
use cropcrl_agents::replay::ReplayBatch;
use cropcrl_agents::{DqnAgent, DqnConfig, PpoAgent, PpoConfig};
use cropcrl_continual::ewc::{dqn_fisher, ppo_fisher};
use cropcrl_continual::DqnFisherObjective;
use std::time::Instant;

fn main() {
    cropcrl_agents::bench::configure_cpu_threads(2);
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000);
    let (obs, actions) = (18, 21);
    let dqn = DqnAgent::new(DqnConfig::paper(obs, actions), &Device::Cpu).unwrap();
    let w = dqn.config().net.window_size();
    let batch = ReplayBatch {
        windows: (0..n * w)
            .map(|i| ((i * 37) % 101) as f32 / 50.0 - 1.0)
            .collect(),
        next_windows: (0..n * w)
            .map(|i| ((i * 53) % 97) as f32 / 48.0 - 1.0)
            .collect(),
        actions: (0..n).map(|i| (i % actions) as u32).collect(),
        rewards: (0..n).map(|i| (i % 7) as f32).collect(),
        terminated: (0..n).map(|i| (i % 150 == 149) as u8 as f32).collect(),
    };
    for objective in [
        DqnFisherObjective::TdLoss,
        DqnFisherObjective::GreedyLogSoftmax,
        DqnFisherObjective::TakenLogSoftmax,
    ] {
        let t = Instant::now();
        dqn_fisher(&dqn, &batch, objective).unwrap();
        println!(
            "fisher_dqn_{objective:?}_{n} {:.3} s",
            t.elapsed().as_secs_f64()
        );
    }
    let ppo = PpoAgent::new(PpoConfig::paper(obs, actions), &Device::Cpu).unwrap();
    let t = Instant::now();
    ppo_fisher(&ppo, &batch).unwrap();
    println!(
        "fisher_ppo_actor_critic_{n} {:.3} s",
        t.elapsed().as_secs_f64()
    );
}
