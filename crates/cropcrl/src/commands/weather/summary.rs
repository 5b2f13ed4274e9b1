//! `cropcrl weather summary`.

use anyhow::Result;
use clap::Args;

#[derive(Args)]
pub struct SummaryArgs {}

pub fn run(_args: SummaryArgs) -> Result<()> {
    anyhow::bail!("weather summary: not implemented yet")
}
