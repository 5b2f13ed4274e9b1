//! `cropcrl bench`'s command line: its subcommands, options, help and defaults, as a
//! [`BenchRequest`].

use crate::commands::bench::{AgentsBenchRequest, BenchRequest, SeasonBenchRequest};
use clap::{Args, Subcommand};

/// Throughput benchmarks, printed as `name value unit` lines.
#[derive(Subcommand, Debug, Clone, PartialEq)]
pub enum BenchCommand {
    /// The agents' paper network: DQN updates/s (batch 640), acting latency, Fisher time.
    Agents(AgentsArgs),
    /// The native simulator: seasons/s and microseconds per simulated day (one thread).
    Season(SeasonBenchArgs),
}

#[derive(Args, Debug, Clone, PartialEq)]
pub struct AgentsArgs {
    /// Threads for training figures.
    #[arg(long, default_value_t = AgentsBenchRequest::default().threads)]
    pub threads: usize,
    /// Timed DQN updates.
    #[arg(long, default_value_t = AgentsBenchRequest::default().updates)]
    pub updates: usize,
    /// Also time candle's own GRU (the reference path; slow).
    #[arg(long)]
    pub reference: bool,
}

#[derive(Args, Debug, Clone, PartialEq)]
pub struct SeasonBenchArgs {
    /// Seasons to time (WGEN Ames years, seeds 0..N).
    #[arg(long, default_value_t = SeasonBenchRequest::default().seasons)]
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
    #[arg(long, default_value_t = SeasonBenchRequest::default().repeats)]
    pub repeats: u32,
}

impl From<BenchCommand> for BenchRequest {
    fn from(c: BenchCommand) -> Self {
        match c {
            BenchCommand::Agents(a) => BenchRequest::Agents(a.into()),
            BenchCommand::Season(a) => BenchRequest::Season(a.into()),
        }
    }
}

impl From<AgentsArgs> for AgentsBenchRequest {
    fn from(a: AgentsArgs) -> Self {
        AgentsBenchRequest {
            threads: a.threads,
            updates: a.updates,
            reference: a.reference,
        }
    }
}

impl From<SeasonBenchArgs> for SeasonBenchRequest {
    fn from(a: SeasonBenchArgs) -> Self {
        SeasonBenchRequest {
            seasons: a.seasons,
            scalar: a.scalar,
            vs_dssat: a.vs_dssat,
            filex: a.filex,
            data_dir: a.data_dir,
            soil: a.soil,
            fill_missing: a.fill_missing,
            repeats: a.repeats,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::parse;

    #[test]
    fn the_command_line_defaults_are_the_requests() {
        let agents: AgentsArgs = parse(&[]).unwrap();
        assert_eq!(
            AgentsBenchRequest::from(agents),
            AgentsBenchRequest::default()
        );
        let season: SeasonBenchArgs = parse(&[]).unwrap();
        assert_eq!(
            SeasonBenchRequest::from(season),
            SeasonBenchRequest::default()
        );
    }

    #[test]
    fn every_option_reaches_its_field() {
        let agents: AgentsArgs =
            parse(&["--threads", "1", "--updates", "10", "--reference"]).unwrap();
        let expected = AgentsBenchRequest {
            threads: 1,
            updates: 10,
            reference: true,
        };
        assert_eq!(AgentsBenchRequest::from(agents), expected);
        let argv = [
            "--seasons",
            "3",
            "--scalar",
            "--vs-dssat",
            "--filex",
            "X.MZX",
            "--data-dir",
            "D",
            "--soil",
            "S.SOL",
            "--fill-missing",
            "--repeats",
            "2",
        ];
        let season: SeasonBenchArgs = parse(&argv).unwrap();
        let expected = SeasonBenchRequest {
            seasons: 3,
            scalar: true,
            vs_dssat: true,
            filex: Some("X.MZX".into()),
            data_dir: Some("D".into()),
            soil: Some("S.SOL".into()),
            fill_missing: true,
            repeats: 2,
        };
        assert_eq!(SeasonBenchRequest::from(season), expected);
    }
}
