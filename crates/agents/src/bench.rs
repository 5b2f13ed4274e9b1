//! `cropcrl bench agents`: throughput of the paper network, printed as `name value unit`.

use std::time::Instant;

use candle_core::Device;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::dqn::{DqnAgent, DqnConfig};
use crate::episode::argmax_rows;
use crate::error::{AgentError, Result};
use crate::fisher::{diagonal_fisher, log_prob_of_greedy};
use crate::network::{GruBackend, GruMlp, WindowNet};

/// Sets candle's thread counts for this process unless the user set them: `threads` for
/// matrix products (`RAYON_NUM_THREADS`, read by candle on every matmul; without it candle
/// re-reads /proc/cpuinfo each time) and 1 for candle's element-wise barrier pool
/// (`CANDLE_NUM_THREADS`, whose spinning workers only cost time on tensors this small).
/// The first call of a process sets them; later calls do nothing (the environment is set
/// once, so call it at program start, before any tensor operation and before other threads
/// exist: `cropcrl run` does before it starts its workers).
pub fn configure_cpu_threads(threads: usize) {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        for (key, value) in [
            ("RAYON_NUM_THREADS", threads.max(1)),
            ("CANDLE_NUM_THREADS", 1),
        ] {
            if std::env::var_os(key).is_none() {
                std::env::set_var(key, value.to_string());
            }
        }
    });
}

/// One benchmark figure.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchLine {
    pub name: String,
    pub value: f64,
    pub unit: &'static str,
}

impl std::fmt::Display for BenchLine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {:.3} {}", self.name, self.value, self.unit)
    }
}

/// What to measure: the paper's network for `obs_dim` features and `actions` actions.
#[derive(Clone, Debug)]
pub struct BenchOptions {
    pub obs_dim: usize,
    pub actions: usize,
    /// Threads for training (the speed targets are stated for 2).
    pub threads: usize,
    /// Timed DQN updates per backend.
    pub updates: usize,
    /// Windows for the Fisher figure (the reported figure is for 10 000).
    pub fisher_windows: usize,
    /// Also time candle's own GRU (the reference path).
    pub include_reference: bool,
    /// Only the DQN update figure(s).
    pub updates_only: bool,
}

impl Default for BenchOptions {
    fn default() -> Self {
        BenchOptions {
            obs_dim: 18,
            actions: 21,
            threads: 2,
            updates: 300,
            fisher_windows: 10_000,
            include_reference: true,
            updates_only: false,
        }
    }
}

fn random_agent(opts: &BenchOptions, backend: GruBackend) -> Result<DqnAgent> {
    let mut cfg = DqnConfig::paper(opts.obs_dim, opts.actions);
    cfg.backend = backend;
    cfg.threads = opts.threads;
    cfg.learning_starts = u64::MAX; // fill without training
    cfg.buffer_size = 20_000;
    let mut agent = DqnAgent::new(cfg, &Device::Cpu)?;
    let w = agent.config().net.window_size();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut window = vec![0.0f32; w];
    let mut next = vec![0.0f32; w];
    for _ in 0..5_000 {
        window
            .iter_mut()
            .for_each(|v| *v = rng.random_range(-1.0..1.0));
        next.iter_mut()
            .for_each(|v| *v = rng.random_range(-1.0..1.0));
        let step = crate::vec_env::VecStep {
            next_windows: next.clone(),
            windows: next.clone(),
            rewards: vec![rng.random_range(-1.0..1.0)],
            terminated: vec![rng.random::<f32>() < 0.01],
            truncated: vec![false],
        };
        agent.observe(&window, &[rng.random_range(0..opts.actions)], &step)?;
    }
    Ok(agent)
}

/// (updates per wall-clock second, CPU milliseconds per update over all threads).
fn updates_per_s(agent: &mut DqnAgent, updates: usize) -> Result<(f64, Option<f64>)> {
    for _ in 0..5 {
        agent.train_step()?; // warm-up
    }
    let cpu0 = process_cpu_seconds();
    let start = Instant::now();
    for _ in 0..updates {
        agent.train_step()?;
    }
    let wall = start.elapsed().as_secs_f64();
    let cpu_ms = match (cpu0, process_cpu_seconds()) {
        (Some(a), Some(b)) => Some((b - a) * 1e3 / updates as f64),
        _ => None,
    };
    Ok((updates as f64 / wall, cpu_ms))
}

/// User + system CPU seconds of this process so far (all threads), from /proc/self/stat;
/// `None` where that file does not exist.
pub fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // fields after the parenthesised command name; utime and stime are fields 14 and 15
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0) // USER_HZ is 100 on Linux
}

fn act_us(net: &GruMlp, batch: usize) -> Result<f64> {
    let w = net.config().window_size();
    let windows: Vec<f32> = (0..batch * w)
        .map(|i| ((i * 7919) % 1000) as f32 / 500.0 - 1.0)
        .collect();
    let reps = (20_000 / batch).max(200);
    let mut sink = 0usize;
    let outputs = net.config().outputs;
    for _ in 0..20 {
        sink += argmax_rows(&net.forward_values(&windows, batch)?, outputs)[0];
    }
    let start = Instant::now();
    for _ in 0..reps {
        sink += argmax_rows(&net.forward_values(&windows, batch)?, outputs)[0];
    }
    let us = start.elapsed().as_secs_f64() * 1e6 / reps as f64;
    std::hint::black_box(sink);
    Ok(us)
}

/// Runs the benchmarks; training figures inside a rayon pool of `opts.threads` threads,
/// acting on the calling thread (no pool).
pub fn run(opts: &BenchOptions) -> Result<Vec<BenchLine>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.max(1))
        .build()
        .map_err(|e| AgentError::config("threads", e.to_string()))?;
    let line = |name: &str, value: f64, unit: &'static str| BenchLine {
        name: name.into(),
        value,
        unit,
    };
    let mut lines = Vec::new();
    let mut fused = random_agent(opts, GruBackend::Fused)?;
    let (ups, cpu_ms) = pool.install(|| updates_per_s(&mut fused, opts.updates))?;
    lines.push(line("dqn_update_per_s", ups, "updates/s"));
    if let Some(ms) = cpu_ms {
        // CPU time (all threads) is what a loaded machine cannot inflate: on idle cores the
        // wall figure lies between 1000/ms and threads * 1000/ms updates/s
        lines.push(line("dqn_update_cpu_ms", ms, "ms"));
    }
    if opts.include_reference {
        let mut reference = random_agent(opts, GruBackend::Candle)?;
        let n = (opts.updates / 5).max(10);
        let (ups, _) = pool.install(|| updates_per_s(&mut reference, n))?;
        lines.push(line("dqn_update_per_s_candle_gru", ups, "updates/s"));
    }
    if opts.updates_only {
        return Ok(lines);
    }
    // acting runs on the calling thread only (no pool hand-offs), as the latency target requires
    let single = fused.online().try_clone()?.with_threads(1);
    lines.push(line("act_batch1_us", act_us(&single, 1)?, "us"));
    lines.push(line("act_batch64_us", act_us(&single, 64)?, "us"));
    let w = single.config().window_size();
    let n = opts.fisher_windows.max(1);
    let windows: Vec<f32> = (0..n * w)
        .map(|i| ((i * 104_729) % 2000) as f32 / 1000.0 - 1.0)
        .collect();
    let start = Instant::now();
    pool.install(|| diagonal_fisher(&single, &windows, n, 1, log_prob_of_greedy))?;
    let secs = start.elapsed().as_secs_f64() * 10_000.0 / n as f64;
    lines.push(line("fisher_10k_s", secs, "s"));
    Ok(lines)
}
