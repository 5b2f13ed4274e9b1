//! `cropcrl report`: tables, figures and the paper comparison of an experiment's results.

use anyhow::Result;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The report of one experiment results folder (the options of `cropcrl report`, whose help
/// explains each: [`crate::cli::ReportArgs`]).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ReportRequest {
    /// A folder written by `cropcrl run`.
    pub results: PathBuf,
}

pub fn run(args: ReportRequest) -> Result<()> {
    let written = crate::experiment::report::write(&args.results)?;
    if written.missing_units > 0 {
        eprintln!(
            "note: {} units are not finished; their cells are left out",
            written.missing_units
        );
    }
    println!("report: {}", written.report_md.display());
    println!(
        "figures and tables: {} ({} files)",
        written.dir.display(),
        written.files.len()
    );
    Ok(())
}
