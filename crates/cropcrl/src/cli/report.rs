//! `cropcrl report`'s command line: its argument and help, as a [`ReportRequest`].

use crate::commands::report::ReportRequest;
use clap::Args;
use std::path::PathBuf;

/// Write the report of an experiment results folder (merging the units of every shard):
/// CSV and Markdown tables, SVG figures mirroring the paper's, and report.md, which puts
/// our numbers beside the paper's published ones. Written into <results>/report/ (rewritten
/// on every call: it is derived from the units).
///
///   cropcrl report results/sec31
#[derive(Args, Debug, Clone, PartialEq)]
#[command(verbatim_doc_comment)]
pub struct ReportArgs {
    /// A folder written by `cropcrl run`.
    pub results: PathBuf,
}

impl From<ReportArgs> for ReportRequest {
    fn from(a: ReportArgs) -> Self {
        ReportRequest { results: a.results }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::parse;

    #[test]
    fn the_results_folder_is_required() {
        assert!(parse::<ReportArgs>(&[]).is_err());
    }

    #[test]
    fn every_option_reaches_its_field() {
        let parsed: ReportArgs = parse(&["results/sec31"]).unwrap();
        let expected = ReportRequest {
            results: "results/sec31".into(),
        };
        assert_eq!(ReportRequest::from(parsed), expected);
    }
}
