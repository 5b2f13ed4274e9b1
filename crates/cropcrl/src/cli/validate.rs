//! `cropcrl validate`'s command line: its options, help and defaults, as a
//! [`ValidateRequest`].

use crate::cli::values::ValidateFormatArg;
use crate::cli::FieldArgs;
use crate::commands::validate::ValidateRequest;
use clap::Args;
use std::path::PathBuf;

/// Run every row of a DSSAT reference grid (the format of
/// shared/reference/dssat/dssat_grid_odd_years.csv, described in its README) through our
/// simulator, then print per-row errors and a summary against the fidelity targets.
///
///   cropcrl validate --reference ../shared/reference/dssat/dssat_grid_odd_years.csv
///
///   cropcrl validate --reference grid.csv --weather-dir DIR --format json > summary.json
#[derive(Args, Debug, Clone, PartialEq)]
#[command(verbatim_doc_comment)]
pub struct ValidateArgs {
    /// The reference grid CSV.
    #[arg(long, required_unless_present = "sites", conflicts_with = "sites")]
    pub reference: Option<PathBuf>,
    /// Instead: a folder of DSSAT runs of DSSAT's own experiments (the layout of
    /// shared/reference/dssat-sites: one folder per experiment with its summary.csv, and
    /// ufga_grid/); each treatment runs through the FileX path.
    #[arg(long)]
    pub sites: Option<PathBuf>,
    /// With --sites: the DSSAT data folder of the FileX files (Maize/, Weather/, Soil/).
    /// Default: ../../data/dssat-sites next to the sites folder.
    #[arg(long, requires = "sites")]
    pub data_dir: Option<PathBuf>,
    /// Folder of the weather files named in the grid. Default: ../../data/dssat/Weather
    /// next to the reference file (the layout of the shared folder).
    #[arg(long)]
    pub weather_dir: Option<PathBuf>,
    /// Soil profile and cultivar (the reference set-up's by default).
    #[command(flatten)]
    pub field: FieldArgs,
    /// text: per-row table then summary; json: the summary (and targets) as JSON.
    #[arg(long, value_enum, default_value_t = ValidateFormatArg::from(ValidateRequest::default().format))]
    pub format: ValidateFormatArg,
    /// Also write one CSV row per reference row (DSSAT and ours side by side) to this file.
    #[arg(long)]
    pub rows: Option<PathBuf>,
    /// Overwrite an existing --rows file.
    #[arg(long)]
    pub force: bool,
    /// Folder of DSSAT daily trajectories to compare as well. Default: `daily/` next to the
    /// reference file, when it exists.
    #[arg(long)]
    pub daily_dir: Option<PathBuf>,
    /// Threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

impl From<ValidateArgs> for ValidateRequest {
    fn from(a: ValidateArgs) -> Self {
        ValidateRequest {
            reference: a.reference,
            sites: a.sites,
            data_dir: a.data_dir,
            weather_dir: a.weather_dir,
            field: a.field.into(),
            format: a.format.into(),
            rows: a.rows,
            force: a.force,
            daily_dir: a.daily_dir,
            threads: a.threads,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::parse;
    use crate::commands::validate::Format;
    use crate::setup::FieldOptions;

    #[test]
    fn the_command_line_defaults_are_the_requests() {
        let parsed: ValidateArgs = parse(&["--reference", "grid.csv"]).unwrap();
        let expected = ValidateRequest {
            reference: Some("grid.csv".into()),
            ..ValidateRequest::default()
        };
        assert_eq!(ValidateRequest::from(parsed), expected);
    }

    #[test]
    fn every_option_reaches_its_field() {
        let argv = [
            "--reference",
            "grid.csv",
            "--weather-dir",
            "W",
            "--cultivar",
            "C1",
            "--format",
            "json",
            "--rows",
            "rows.csv",
            "--force",
            "--daily-dir",
            "daily",
            "--threads",
            "2",
        ];
        let parsed: ValidateArgs = parse(&argv).unwrap();
        let expected = ValidateRequest {
            reference: Some("grid.csv".into()),
            sites: None,
            data_dir: None,
            weather_dir: Some("W".into()),
            field: FieldOptions {
                cultivar: Some("C1".into()),
                ..FieldOptions::default()
            },
            format: Format::Json,
            rows: Some("rows.csv".into()),
            force: true,
            daily_dir: Some("daily".into()),
            threads: Some(2),
        };
        assert_eq!(ValidateRequest::from(parsed), expected);
        let sites: ValidateArgs = parse(&["--sites", "S", "--data-dir", "D"]).unwrap();
        let expected = ValidateRequest {
            sites: Some("S".into()),
            data_dir: Some("D".into()),
            ..ValidateRequest::default()
        };
        assert_eq!(ValidateRequest::from(sites), expected);
    }
}
