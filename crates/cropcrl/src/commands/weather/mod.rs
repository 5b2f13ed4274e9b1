//! `cropcrl weather ...`: one file per subcommand.

mod fit;
mod generate;
mod perturb;
mod summary;

use anyhow::Result;
use clap::Subcommand;

#[derive(Subcommand)]
pub enum WeatherCommand {
    /// Monthly table of a .WTH file: means, totals, wet days, missing values and defects.
    Summary(summary::SummaryArgs),
    /// Fit WGEN parameters to one or more years of daily weather (.WTH files).
    Fit(fit::FitArgs),
    /// Generate years of daily weather from WGEN parameters (default: embedded Ames).
    Generate(generate::GenerateArgs),
    /// Apply a climate scenario (e.g. t+2,p-35) to a .WTH file.
    Perturb(perturb::PerturbArgs),
}

pub fn run(cmd: WeatherCommand) -> Result<()> {
    match cmd {
        WeatherCommand::Summary(a) => summary::run(a),
        WeatherCommand::Fit(a) => fit::run(a),
        WeatherCommand::Generate(a) => generate::run(a),
        WeatherCommand::Perturb(a) => perturb::run(a),
    }
}
