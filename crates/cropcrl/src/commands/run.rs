//! `cropcrl run`: run an experiment spec (one paper section) into a results folder.

use crate::experiment::runner::{self, RunOptions};
use crate::experiment::shard::Shard;
use crate::experiment::spec::Spec;
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// Run an experiment spec: every training, continual-learning sequence and evaluation it
/// defines, resumably (finished units are skipped), with a progress bar and ETA.
///
/// The results folder holds experiment.json (the spec, resolved profile and plan), weather/
/// (the prepared weather), units/<id>/ (each unit: unit.json, done.json with version, git
/// commit and timings, and its output) and runs/ (timings of each call). When every unit
/// is finished the report is written into <out>/report/ (as `cropcrl report` does).
///
/// Without --data-dir the real years are replaced by generated Ames seasons (see the spec's
/// `standin` of each year); with --data-dir the real DSSAT weather files are used.
///
///   cropcrl run experiments/sec31_heatwave.toml --out results/sec31 --profile quick
///
///   cropcrl run experiments/sec32_climate.toml --out results/sec32 --data-dir ../shared/data/dssat
///
///   cropcrl run experiments/sec33_uncertainty.toml --out results/sec33 --reuse results/sec32
///
///   cropcrl run experiments/sec32_climate.toml --out results/sec32 --shard 3/8   # then: cropcrl report results/sec32
#[derive(Args, Debug)]
#[command(verbatim_doc_comment)]
pub struct RunArgs {
    /// The experiment spec (TOML).
    pub spec: PathBuf,
    /// The results folder (created; a folder of the same spec and profile is resumed).
    #[arg(long)]
    pub out: PathBuf,
    /// Budgets: smoke (seconds), quick (the whole paper in about 30 min on 2 cores), paper.
    #[arg(long, default_value = "quick")]
    pub profile: String,
    /// Run only this share I/N of the units (1-based; e.g. $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT).
    #[arg(long)]
    pub shard: Option<Shard>,
    /// DSSAT data folder (Weather/*.WTH): the real years instead of generated stand-ins.
    #[arg(long)]
    pub data_dir: Option<PathBuf>,
    /// Redo the units (of this shard) even when finished, and accept a changed spec or profile.
    #[arg(long)]
    pub force: bool,
    /// Units run at the same time (default: the profile's `jobs`).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Results folders whose finished trainings with the same settings, by the same cropcrl
    /// commit, are used, not redone.
    #[arg(long)]
    pub reuse: Vec<PathBuf>,
    /// No progress bar or unit lines.
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(args: RunArgs) -> Result<()> {
    let spec = Spec::read(&args.spec)?;
    let opts = RunOptions {
        spec_file: args.spec.clone(),
        spec,
        out: args.out.clone(),
        profile: args.profile.clone(),
        shard: args.shard.unwrap_or(Shard::ALL),
        data_dir: args.data_dir.clone(),
        force: args.force,
        jobs: args.jobs,
        reuse: args.reuse.clone(),
        quiet: args.quiet,
    };
    let summary = runner::run(&opts)?;
    eprintln!(
        "{} units run, {} already done, in {:.1} s; results in {}",
        summary.run,
        summary.skipped,
        summary.wall_s,
        args.out.display()
    );
    if summary.complete {
        let written = crate::experiment::report::write(&args.out)?;
        println!("report: {}", written.report_md.display());
        println!("figures and tables: {}", written.dir.display());
    } else {
        println!(
            "other shards' units are not finished yet; when they are: cropcrl report {}",
            args.out.display()
        );
    }
    Ok(())
}
