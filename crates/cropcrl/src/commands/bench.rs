//! `cropcrl bench`: throughput figures printed as `name value unit` lines.

use anyhow::Result;
use clap::{Args, Subcommand};
use cropcrl_agents::bench::{self, BenchOptions};
use cropcrl_crop::Simulation;
use cropcrl_env::Task;
use std::time::Instant;

/// Throughput benchmarks, printed as `name value unit` lines.
#[derive(Subcommand, Debug)]
pub enum BenchCommand {
    /// The agents' paper network: DQN updates/s (batch 640), acting latency, Fisher time.
    Agents(AgentsArgs),
    /// The native simulator: seasons/s and microseconds per simulated day (one thread).
    Season(SeasonBenchArgs),
}

#[derive(Args, Debug)]
pub struct AgentsArgs {
    /// Threads for training figures.
    #[arg(long, default_value_t = 2)]
    pub threads: usize,
    /// Timed DQN updates.
    #[arg(long, default_value_t = 300)]
    pub updates: usize,
    /// Also time candle's own GRU (the reference path; slow).
    #[arg(long)]
    pub reference: bool,
}

#[derive(Args, Debug)]
pub struct SeasonBenchArgs {
    /// Seasons to time (WGEN Ames years, seeds 0..N).
    #[arg(long, default_value_t = 200)]
    pub seasons: u32,
    /// Time the scalar code instead of the AVX2 layer kernels (same results; also
    /// `CROPCRL_SIMD=off`).
    #[arg(long)]
    pub scalar: bool,
    /// Instead: time the real DSSAT-CSM (found as `--backend dssat` finds it) and the native
    /// simulator on every treatment of --filex in the same sitting, and print the ratio.
    #[arg(long, requires = "filex")]
    pub vs_dssat: bool,
    /// With --vs-dssat: the DSSAT experiment file (its Weather/ and Soil/ in <filex dir>/..
    /// or --data-dir).
    #[arg(long, requires = "vs_dssat")]
    pub filex: Option<std::path::PathBuf>,
    /// With --vs-dssat: the DSSAT data folder holding Weather/ and Soil/.
    #[arg(long, requires = "vs_dssat")]
    pub data_dir: Option<std::path::PathBuf>,
    /// With --vs-dssat: a soil file holding the FileX's ID_SOIL (given to DSSAT as SOIL.SOL).
    #[arg(long, requires = "vs_dssat")]
    pub soil: Option<std::path::PathBuf>,
    /// With --vs-dssat: repair weather defects on our side (DSSAT reads them its own way).
    #[arg(long, requires = "vs_dssat")]
    pub fill_missing: bool,
    /// With --vs-dssat: passes of the whole experiment through each simulator (medians
    /// reported).
    #[arg(long, default_value_t = 5)]
    pub repeats: u32,
}

pub fn run(cmd: BenchCommand) -> Result<()> {
    match cmd {
        BenchCommand::Agents(args) => {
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
        BenchCommand::Season(args) => {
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
