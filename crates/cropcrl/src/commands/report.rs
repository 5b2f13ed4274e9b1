//! `cropcrl report`: tables, figures and the paper comparison of an experiment's results.

use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// Write the report of an experiment results folder (merging the units of every shard):
/// CSV and Markdown tables, SVG figures mirroring the paper's, and report.md, which puts
/// our numbers beside the paper's published ones. Written into <results>/report/ (rewritten
/// on every call: it is derived from the units).
///
///   cropcrl report results/sec31
#[derive(Args, Debug)]
#[command(verbatim_doc_comment)]
pub struct ReportArgs {
    /// A folder written by `cropcrl run`.
    pub results: PathBuf,
}

pub fn run(args: ReportArgs) -> Result<()> {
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
