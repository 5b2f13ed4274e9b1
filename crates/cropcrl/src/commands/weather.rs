//! `cropcrl weather ...` (OWNER: formats helper for summary/perturb, WGEN helper for fit/generate).

use anyhow::Result;
use clap::Subcommand;

#[derive(Subcommand)]
pub enum WeatherCommand {}

pub fn run(cmd: WeatherCommand) -> Result<()> {
    match cmd {}
}
