//! `cropcrl weather perturb`: a climate scenario applied to every day of a `.WTH` file.

use super::generate::{write_series, OutputFormat};
use anyhow::Result;
use cropcrl_weather::scenario::Scenario;
use cropcrl_weather::wth::{self, ReadOptions};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// `cropcrl weather perturb`: a climate scenario applied to every day of a weather file (the
/// command's help explains each field: [`crate::cli::weather::PerturbArgs`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PerturbRequest {
    /// The DSSAT weather file (.WTH) to change.
    pub file: PathBuf,
    /// Climate scenario.
    pub scenario: Scenario,
    /// Output file: .WTH or .csv.
    pub out: PathBuf,
    /// Replace `out` if it exists.
    pub force: bool,
    /// Repair defects while reading, printing each repair.
    pub fill_missing: bool,
}

pub fn run(args: PerturbRequest) -> Result<()> {
    let format = OutputFormat::of(&args.out)?;
    let opts = if args.fill_missing {
        ReadOptions::fill()
    } else {
        ReadOptions::default()
    };
    let (mut series, repairs) = wth::read_file_reporting(&args.file, &opts)?;
    for r in &repairs {
        eprintln!("repaired {r}");
    }
    args.scenario
        .apply_to_series(&mut series)
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.file.display()))?;
    if !args.scenario.is_none() {
        series.site.name = format!("{} (scenario {})", series.site.name, args.scenario);
    }
    write_series(&series, &args.out, format, 2, args.force)?;
    eprintln!(
        "applied scenario {} to {} days of {}: {}",
        args.scenario,
        series.days().len(),
        args.file.display(),
        args.out.display()
    );
    Ok(())
}
