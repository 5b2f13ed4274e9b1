//! `cropcrl season` (OWNER: lead).

use anyhow::Result;
use clap::Args;

#[derive(Args)]
pub struct SeasonArgs {}

pub fn run(_args: SeasonArgs) -> Result<()> {
    anyhow::bail!("not implemented yet")
}
