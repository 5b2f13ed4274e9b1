//! `cropcrl weather perturb`.

use anyhow::Result;
use clap::Args;

#[derive(Args)]
pub struct PerturbArgs {}

pub fn run(_args: PerturbArgs) -> Result<()> {
    anyhow::bail!("weather perturb: not implemented yet")
}
