//! `cropcrl bench`: throughput figures printed as `name value unit` lines.

use anyhow::Result;
use cropcrl_agents::bench::{self, BenchOptions};
use cropcrl_crop::Simulation;
use cropcrl_env::Task;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// One throughput benchmark (the subcommands of `cropcrl bench`, whose help explains each
/// option: [`crate::cli::BenchCommand`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BenchRequest {
    /// The agents' paper network: DQN updates/s (batch 640), acting latency, Fisher time.
    Agents(AgentsBenchRequest),
    /// The native simulator: seasons/s and microseconds per simulated day (one thread).
    Season(SeasonBenchRequest),
}

/// `bench agents`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgentsBenchRequest {
    /// Threads for training figures.
    pub threads: usize,
    /// Timed DQN updates.
    pub updates: usize,
    /// Also time candle's own GRU (the reference path; slow).
    pub reference: bool,
}

impl Default for AgentsBenchRequest {
    /// The defaults (those `cropcrl bench agents` shows).
    fn default() -> Self {
        AgentsBenchRequest {
            threads: 2,
            updates: 300,
            reference: false,
        }
    }
}

/// `bench season`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeasonBenchRequest {
    /// Seasons to time (WGEN Ames years, seeds 0..N).
    pub seasons: u32,
    /// Time the scalar code instead of the AVX2 layer kernels (same results; also
    /// `CROPCRL_SIMD=off`).
    pub scalar: bool,
    /// Instead: time the real DSSAT-CSM and the native simulator on every treatment of
    /// `filex` in the same sitting, and print the ratio.
    pub vs_dssat: bool,
    /// With `vs_dssat`: the DSSAT experiment file (its Weather/ and Soil/ in <filex dir>/..
    /// or `data_dir`).
    pub filex: Option<std::path::PathBuf>,
    /// With `vs_dssat`: the DSSAT data folder holding Weather/ and Soil/.
    pub data_dir: Option<std::path::PathBuf>,
    /// With `vs_dssat`: a soil file holding the FileX's ID_SOIL (given to DSSAT as SOIL.SOL).
    pub soil: Option<std::path::PathBuf>,
    /// With `vs_dssat`: repair weather defects on our side (DSSAT reads them its own way).
    pub fill_missing: bool,
    /// With `vs_dssat`: passes of the whole experiment through each simulator (medians
    /// reported).
    pub repeats: u32,
}

impl Default for SeasonBenchRequest {
    /// The defaults (those `cropcrl bench season` shows).
    fn default() -> Self {
        SeasonBenchRequest {
            seasons: 200,
            scalar: false,
            vs_dssat: false,
            filex: None,
            data_dir: None,
            soil: None,
            fill_missing: false,
            repeats: 5,
        }
    }
}

pub fn run(cmd: BenchRequest) -> Result<()> {
    match cmd {
        BenchRequest::Agents(args) => {
            crate::thread_count::check_thread_count("--threads", args.threads)?;
            bench::configure_cpu_threads(args.threads);
            let opts = BenchOptions {
                threads: args.threads,
                updates: args.updates.max(1),
                include_reference: args.reference,
                ..BenchOptions::default()
            };
            for line in bench::run(&opts)? {
                println!("{line}");
            }
        }
        BenchRequest::Season(args) => {
            bench::configure_cpu_threads(1);
            if let Some(filex) = &args.filex {
                return super::bench_vs_dssat::run(&super::bench_vs_dssat::VsDssat {
                    filex: filex.clone(),
                    data_dir: args.data_dir.clone(),
                    soil: args.soil.clone(),
                    fill_missing: args.fill_missing,
                    repeats: args.repeats,
                });
            }
            if args.scalar {
                cropcrl_crop::fast_math::set_simd_enabled(false);
            }
            let simd = if cropcrl_crop::fast_math::avx2_enabled() {
                "avx2"
            } else {
                "scalar"
            };
            let task = Task::ames_wgen();
            let seasons = args.seasons.max(1);
            let inputs = (0..seasons as u64)
                .map(|seed| task.episode(seed))
                .collect::<Result<Vec<_>, _>>()?;
            let start = Instant::now();
            let mut days = 0u64;
            for (config, weather) in inputs {
                let mut sim = Simulation::new(config, weather)?;
                while !sim.is_done() {
                    sim.step(0.0);
                    days += 1;
                }
                std::hint::black_box(sim.result());
            }
            let secs = start.elapsed().as_secs_f64();
            println!("layer_kernels {simd} -");
            println!("seasons_per_s {:.3} seasons/s", seasons as f64 / secs);
            println!("step_us {:.3} us", secs * 1e6 / days.max(1) as f64);
        }
    }
    Ok(())
}
