//! `cropcrl run`: run an experiment spec (one paper section) into a results folder.

use crate::experiment::runner::{self, RunOptions};
use crate::experiment::shard::Shard;
use crate::experiment::spec::Spec;
use anyhow::Result;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// One experiment spec run into a results folder, resumably (the options of `cropcrl run`,
/// whose help explains each: [`crate::cli::RunArgs`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRequest {
    /// The experiment spec (TOML).
    pub spec: PathBuf,
    /// The results folder (created; a folder of the same spec and profile is resumed).
    pub out: PathBuf,
    /// The budgets' profile: smoke (seconds), quick (the whole paper in about 30 min on 2
    /// cores), paper.
    pub profile: String,
    /// The share of the units to run (all of them by default).
    pub shard: Shard,
    /// DSSAT data folder (Weather/*.WTH): the real years instead of generated stand-ins.
    pub data_dir: Option<PathBuf>,
    /// Redo the units (of this shard) even when finished, and accept a changed spec or profile.
    pub force: bool,
    /// Units run at the same time (default: the profile's `jobs`).
    pub jobs: Option<usize>,
    /// Results folders whose finished trainings with the same settings, by the same cropcrl
    /// commit, are used, not redone.
    pub reuse: Vec<PathBuf>,
    /// Other cropcrl commits (full hashes or prefixes of 7+ digits) whose `reuse` trainings
    /// count as this commit's: only for commits known to train alike.
    #[serde(default)]
    pub reuse_commits: Vec<String>,
    /// No progress bar or unit lines.
    pub quiet: bool,
}

impl Default for RunRequest {
    /// The defaults (those `cropcrl run` shows): every unit at the quick profile, with an
    /// empty `spec` and `out`.
    fn default() -> Self {
        RunRequest {
            spec: PathBuf::new(),
            out: PathBuf::new(),
            profile: "quick".into(),
            shard: Shard::ALL,
            data_dir: None,
            force: false,
            jobs: None,
            reuse: Vec::new(),
            reuse_commits: Vec::new(),
            quiet: false,
        }
    }
}

pub fn run(args: RunRequest) -> Result<()> {
    let spec = Spec::read(&args.spec)?;
    let opts = RunOptions {
        spec_file: args.spec.clone(),
        spec,
        out: args.out.clone(),
        profile: args.profile.clone(),
        shard: args.shard,
        data_dir: args.data_dir.clone(),
        force: args.force,
        jobs: args.jobs,
        reuse: args.reuse.clone(),
        reuse_commits: args.reuse_commits.clone(),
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
