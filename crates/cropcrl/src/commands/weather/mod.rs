//! `cropcrl weather ...`: one file per subcommand.

pub mod fit;
pub mod generate;
pub mod perturb;
pub mod summary;

use anyhow::Result;
use clap::Subcommand;

#[derive(Subcommand)]
pub enum WeatherCommand {
    // fit/generate/perturb take their help (short and long) from the doc of their Args struct;
    // a doc comment here would replace the long help with its one line.
    Summary(summary::SummaryArgs),
    Fit(fit::FitArgs),
    Generate(generate::GenerateArgs),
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
