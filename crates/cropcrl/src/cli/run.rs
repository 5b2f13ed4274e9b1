//! `cropcrl run`'s command line: its options, help and defaults, as a [`RunRequest`].

use crate::commands::run::RunRequest;
use crate::experiment::shard::Shard;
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
#[derive(Args, Debug, Clone, PartialEq)]
#[command(verbatim_doc_comment)]
pub struct RunArgs {
    /// The experiment spec (TOML).
    pub spec: PathBuf,
    /// The results folder (created; a folder of the same spec and profile is resumed).
    #[arg(long)]
    pub out: PathBuf,
    /// Budgets: smoke (seconds), quick (the whole paper in about 30 min on 2 cores), paper.
    #[arg(long, default_value_t = RunRequest::default().profile)]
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
    /// With --reuse: a cropcrl commit (hash or a prefix of 7+ digits) whose trainings count
    /// as this one's. Only for a commit known to train alike (the same unit trained by both
    /// gives identical files); repeatable.
    #[arg(long, value_parser = parse_commit)]
    pub reuse_commit: Vec<String>,
    /// No progress bar or unit lines.
    #[arg(long)]
    pub quiet: bool,
}

fn parse_commit(s: &str) -> std::result::Result<String, String> {
    if s.len() >= 7 && s.len() <= 40 && s.chars().all(|c| c.is_ascii_hexdigit()) {
        Ok(s.to_ascii_lowercase())
    } else {
        Err(format!(
            "{s:?} is not a git commit (7 to 40 hexadecimal digits)"
        ))
    }
}

impl From<RunArgs> for RunRequest {
    fn from(a: RunArgs) -> Self {
        RunRequest {
            spec: a.spec,
            out: a.out,
            profile: a.profile,
            shard: a.shard.unwrap_or(Shard::ALL),
            data_dir: a.data_dir,
            force: a.force,
            jobs: a.jobs,
            reuse: a.reuse,
            reuse_commits: a.reuse_commit,
            quiet: a.quiet,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::parse;

    #[test]
    fn the_command_line_defaults_are_the_requests() {
        let parsed: RunArgs = parse(&["s.toml", "--out", "o"]).unwrap();
        let expected = RunRequest {
            spec: "s.toml".into(),
            out: "o".into(),
            ..RunRequest::default()
        };
        assert_eq!(RunRequest::from(parsed), expected);
    }

    #[test]
    fn every_option_reaches_its_field() {
        let argv = [
            "s.toml",
            "--out",
            "o",
            "--profile",
            "smoke",
            "--shard",
            "3/8",
            "--data-dir",
            "D",
            "--force",
            "--jobs",
            "2",
            "--reuse",
            "r1",
            "--reuse",
            "r2",
            "--reuse-commit",
            "9B2C25F",
            "--quiet",
        ];
        let parsed: RunArgs = parse(&argv).unwrap();
        let expected = RunRequest {
            spec: "s.toml".into(),
            out: "o".into(),
            profile: "smoke".into(),
            shard: Shard { index: 3, count: 8 },
            data_dir: Some("D".into()),
            force: true,
            jobs: Some(2),
            reuse: vec!["r1".into(), "r2".into()],
            reuse_commits: vec!["9b2c25f".into()],
            quiet: true,
        };
        assert_eq!(RunRequest::from(parsed), expected);
        let bad = parse::<RunArgs>(&["s.toml", "--out", "o", "--reuse-commit", "main"]);
        assert!(bad.unwrap_err().to_string().contains("not a git commit"));
    }
}
