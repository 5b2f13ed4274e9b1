//! `cropcrl validate` (OWNER: lead).

use anyhow::Result;
use clap::Args;

#[derive(Args)]
pub struct ValidateArgs {}

pub fn run(_args: ValidateArgs) -> Result<()> {
    anyhow::bail!("not implemented yet")
}
