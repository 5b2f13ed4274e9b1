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
        conservative: Vec::new(),
        distill: None,
    };
    for objective in [
        DqnFisherObjective::QValue,
        DqnFisherObjective::TdLoss,
        DqnFisherObjective::GreedyLogSoftmax,
        DqnFisherObjective::TakenLogSoftmax,
    ] {
        let (t, cpu) = (Instant::now(), cpu_s());
        dqn_fisher(&dqn, &batch, objective).unwrap();
        report(&format!("fisher_dqn_{objective:?}_{n}"), t, cpu);
    }
    let ppo = PpoAgent::new(PpoConfig::paper(obs, actions), &Device::Cpu).unwrap();
    let (t, cpu) = (Instant::now(), cpu_s());
    ppo_fisher(&ppo, &batch).unwrap();
    report(&format!("fisher_ppo_actor_critic_{n}"), t, cpu);
}

/// Wall seconds, and CPU seconds of this process (less inflated by a busy machine).
fn report(name: &str, wall: Instant, cpu: f64) {
    println!(
        "{name} {:.3} s (cpu {:.3} s)",
        wall.elapsed().as_secs_f64(),
        cpu_s() - cpu
    );
}

/// User + system CPU seconds of this process (Linux /proc; 0 elsewhere).
fn cpu_s() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // after "(command)": state is field 0, utime 11, stime 12, in clock ticks (100 per second)
    let after = stat.rsplit(')').next().unwrap_or("");
    let fields: Vec<&str> = after.split_whitespace().collect();
    let ticks = |i: usize| {
        fields
            .get(i)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    (ticks(11) + ticks(12)) / 100.0
}
