//! `--soil`, `--profile`, `--cultivar`, `--genotype-dir`: the field options of every command
//! that simulates seasons.

use crate::setup::FieldOptions;
use std::path::PathBuf;

/// The soil and cultivar options.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct FieldArgs {
    /// Soil profile file (.SOL). Default: the embedded Clarion loam ISUV950008.
    #[arg(long)]
    pub soil: Option<PathBuf>,
    /// Profile id inside --soil.
    #[arg(long)]
    pub profile: Option<String>,
    /// Cultivar id (with --genotype-dir). Default: the embedded IB1052 "DK 611".
    #[arg(long)]
    pub cultivar: Option<String>,
    /// Folder holding MZCER048.CUL and MZCER048.ECO.
    #[arg(long)]
    pub genotype_dir: Option<PathBuf>,
}

impl From<FieldArgs> for FieldOptions {
    fn from(a: FieldArgs) -> Self {
        FieldOptions {
            soil: a.soil,
            profile: a.profile,
            cultivar: a.cultivar,
            genotype_dir: a.genotype_dir,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::parse;

    #[test]
    fn the_command_line_defaults_are_the_requests() {
        let parsed: FieldArgs = parse(&[]).unwrap();
        assert_eq!(FieldOptions::from(parsed), FieldOptions::default());
    }

    #[test]
    fn every_option_reaches_its_field() {
        let argv = [
            "--soil",
            "S.SOL",
            "--profile",
            "P1",
            "--cultivar",
            "C1",
            "--genotype-dir",
            "G",
        ];
        let parsed: FieldArgs = parse(&argv).unwrap();
        assert_eq!(
            FieldOptions::from(parsed),
            FieldOptions {
                soil: Some("S.SOL".into()),
                profile: Some("P1".into()),
                cultivar: Some("C1".into()),
                genotype_dir: Some("G".into()),
            }
        );
    }
}
