//! `cropcrl weather fit`.

use anyhow::Result;
use clap::Args;

#[derive(Args)]
pub struct FitArgs {}

pub fn run(_args: FitArgs) -> Result<()> {
    anyhow::bail!("weather fit: not implemented yet")
}
