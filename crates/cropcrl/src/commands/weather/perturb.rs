//! `cropcrl weather perturb`: a climate scenario applied to every day of a `.WTH` file.

use super::generate::{write_series, OutputFormat};
use anyhow::Result;
use clap::Args;
use cropcrl_weather::scenario::Scenario;
use cropcrl_weather::wth::{self, ReadOptions};
use std::path::PathBuf;

/// Apply a climate scenario to each day of a DSSAT weather file (paper Section 3.2)
///
/// t+dT adds dT (°C) to every TMAX and TMIN (as DSSAT's EMAX A dT, EMIN A dT); p-35 multiplies
/// every day's RAIN by 0.65 (ERAIN M 0.65). SRAD and the optional columns are unchanged; the
/// header's TAV moves by dT. Scenario syntax: t+2, p-35, t+2,p-35, none.
///
/// The output format follows the extension of --out: .WTH (values rounded to 0.01) or .csv
/// (full precision). The file is written atomically and an existing file is kept unless --force.
///
/// Examples:
///   cropcrl weather perturb IUAF9901.WTH --scenario t+2,p-35 --out IUAF9901_t+2_p-35.WTH
///   cropcrl weather perturb IUAF9701.WTH --fill-missing --scenario p-50 --out dry97.WTH
#[derive(Args)]
#[command(verbatim_doc_comment)]
pub struct PerturbArgs {
    /// The DSSAT weather file (.WTH) to change.
    pub file: PathBuf,
    /// Climate scenario: t+2, p-35, t+2,p-35 or none.
    #[arg(long)]
    pub scenario: Scenario,
    /// Output file: .WTH or .csv.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace --out if it exists.
    #[arg(long)]
    pub force: bool,
    /// Repair defects while reading (duplicate day: first kept; absent day inserted; missing
    /// SRAD/TMAX/TMIN interpolated; missing RAIN = 0) and print each repair.
    #[arg(long)]
    pub fill_missing: bool,
}

pub fn run(args: PerturbArgs) -> Result<()> {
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
