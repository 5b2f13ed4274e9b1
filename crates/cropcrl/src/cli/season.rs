//! `cropcrl season`'s command line: its options, help and defaults, as a [`SeasonRequest`].

use crate::cli::task::parse_date;
use crate::cli::values::FormatArg;
use crate::cli::FieldArgs;
use crate::commands::season::SeasonRequest;
use clap::Args;
use cropcrl_weather::Date;
use std::path::PathBuf;

/// Simulate one maize season (planting to maturity) and print its summary.
///
/// Defaults reproduce the DSSAT reference set-up at Ames, Iowa: start on day 115 of the weather
/// year with the initial soil water and N of IUAF9901.MZX, plant on day 147 at 7.5 plants/m2,
/// soil ISUV950008, cultivar IB1052. Examples:
///
///   cropcrl season --weather IUAF9901.WTH --fert 0:150
///
///   cropcrl season --wgen-seed 7 --scenario t+2,p-35 --format json
///
///   cropcrl season --batch runs.csv --threads 2 > results.csv
#[derive(Args, Debug, Clone, PartialEq)]
#[command(verbatim_doc_comment)]
pub struct SeasonArgs {
    /// Daily weather file (.WTH). Without it (and without --wgen-seed), one WGEN Ames year with seed 0.
    #[arg(long, conflicts_with = "wgen_seed")]
    pub weather: Option<PathBuf>,
    /// Generate the season's weather from the embedded Ames WGEN parameters with this seed.
    #[arg(long)]
    pub wgen_seed: Option<u64>,
    /// Repair missing or duplicated weather records (each repair is reported) instead of failing.
    #[arg(long)]
    pub fill_missing: bool,
    /// Soil profile and cultivar.
    #[command(flatten)]
    pub field: FieldArgs,
    /// Simulation start (initial conditions), YYYY-MM-DD. Default: day 115 of the weather year.
    #[arg(long, value_parser = parse_date)]
    pub start_date: Option<Date>,
    /// Planting date, YYYY-MM-DD. Default: day 147 of the start year.
    #[arg(long, value_parser = parse_date)]
    pub plant_date: Option<Date>,
    /// Plant population, plants/m2.
    #[arg(long, default_value_t = SeasonRequest::default().population, allow_negative_numbers = true)]
    pub population: f64,
    /// Fertilizer as DAP:KG[,DAP:KG...] (days after planting : kg N/ha), or `none`.
    #[arg(long, default_value_t = SeasonRequest::default().fert)]
    pub fert: String,
    /// DSSAT fertilizer material code (FE004 anhydrous ammonia, FE005 urea, FE001 ammonium nitrate...).
    #[arg(long, default_value_t = SeasonRequest::default().fert_material)]
    pub fert_material: String,
    /// Fertilizer placement depth, cm.
    #[arg(long, default_value_t = SeasonRequest::default().fert_depth, allow_negative_numbers = true)]
    pub fert_depth: f64,
    /// Climate scenario applied to the weather, e.g. t+2 (°C on Tmax/Tmin), p-35 (% rain), t+2,p-35.
    #[arg(long, default_value_t = SeasonRequest::default().scenario)]
    pub scenario: String,
    /// Output format of the summary.
    #[arg(long, value_enum, default_value_t = FormatArg::from(SeasonRequest::default().format))]
    pub format: FormatArg,
    /// Also write the daily state to this CSV file.
    #[arg(long)]
    pub daily: Option<PathBuf>,
    /// Overwrite an existing --daily file.
    #[arg(long)]
    pub force: bool,
    /// Run every row of this CSV (columns named like the long options, `-` as `_`; must have `id`)
    /// and print one CSV row per input row to standard output.
    #[arg(long)]
    pub batch: Option<PathBuf>,
    /// Run the treatments of a DSSAT FileX (.MZX) instead, one CSV row each: management,
    /// initial conditions, cultivar (INGENO, DSSAT 4.8's cultivars embedded) and soil (ID_SOIL)
    /// come from it; weather <WSTA><YY>01.WTH or <WSTA>.WTH and soil <XX>.SOL or SOIL.SOL are
    /// found in <filex dir>/../Weather and ../Soil as DSSAT finds them (--data-dir, --weather,
    /// --soil/--profile, --genotype-dir override). When a FileA (.MZA) sits next to it,
    /// observed yields are printed beside ours. --scenario applies on top of the FileX's own
    /// environment modifications; --daily needs a single treatment.
    #[arg(
        long,
        conflicts_with_all = [
            "batch", "wgen_seed", "start_date", "plant_date", "population", "fert",
            "fert_material", "fert_depth", "threads",
        ]
    )]
    pub filex: Option<PathBuf>,
    /// With --filex: the DSSAT data folder holding Weather/, Soil/ and Genotype/.
    #[arg(long, requires = "filex")]
    pub data_dir: Option<PathBuf>,
    /// With --filex: run treatments that ask for what cropcrl does not simulate (pests, P, K,
    /// tillage...) without it, printing each ignored item to stderr, instead of refusing them.
    #[arg(long, requires = "filex")]
    pub ignore_unsupported: bool,
    /// With --filex: run only this treatment number (default: all).
    #[arg(long, requires = "filex")]
    pub treatment: Option<u32>,
    /// Maximum number of threads for --batch (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

impl From<SeasonArgs> for SeasonRequest {
    fn from(a: SeasonArgs) -> Self {
        SeasonRequest {
            weather: a.weather,
            wgen_seed: a.wgen_seed,
            fill_missing: a.fill_missing,
            field: a.field.into(),
            start_date: a.start_date,
            plant_date: a.plant_date,
            population: a.population,
            fert: a.fert,
            fert_material: a.fert_material,
            fert_depth: a.fert_depth,
            scenario: a.scenario,
            format: a.format.into(),
            daily: a.daily,
            force: a.force,
            batch: a.batch,
            filex: a.filex,
            data_dir: a.data_dir,
            ignore_unsupported: a.ignore_unsupported,
            treatment: a.treatment,
            threads: a.threads,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::parse;
    use crate::commands::simulate::Format;
    use crate::setup::FieldOptions;

    #[test]
    fn the_command_line_defaults_are_the_requests() {
        let parsed: SeasonArgs = parse(&[]).unwrap();
        assert_eq!(SeasonRequest::from(parsed), SeasonRequest::default());
    }

    #[test]
    fn every_option_reaches_its_field() {
        let argv = [
            "--wgen-seed",
            "7",
            "--fill-missing",
            "--soil",
            "S.SOL",
            "--start-date",
            "1999-04-25",
            "--plant-date",
            "1999-05-27",
            "--population",
            "6.5",
            "--fert",
            "0:150",
            "--fert-material",
            "FE005",
            "--fert-depth",
            "5",
            "--scenario",
            "t+2",
            "--format",
            "json",
            "--daily",
            "d.csv",
            "--force",
            "--batch",
            "b.csv",
            "--threads",
            "2",
        ];
        let parsed: SeasonArgs = parse(&argv).unwrap();
        let expected = SeasonRequest {
            weather: None,
            wgen_seed: Some(7),
            fill_missing: true,
            field: FieldOptions {
                soil: Some("S.SOL".into()),
                ..FieldOptions::default()
            },
            start_date: Date::parse_iso("1999-04-25"),
            plant_date: Date::parse_iso("1999-05-27"),
            population: 6.5,
            fert: "0:150".into(),
            fert_material: "FE005".into(),
            fert_depth: 5.0,
            scenario: "t+2".into(),
            format: Format::Json,
            daily: Some("d.csv".into()),
            force: true,
            batch: Some("b.csv".into()),
            filex: None,
            data_dir: None,
            ignore_unsupported: false,
            treatment: None,
            threads: Some(2),
        };
        assert_eq!(SeasonRequest::from(parsed), expected);
        let filex: SeasonArgs = parse(&[
            "--weather",
            "W.WTH",
            "--filex",
            "X.MZX",
            "--data-dir",
            "D",
            "--ignore-unsupported",
            "--treatment",
            "3",
        ])
        .unwrap();
        let expected = SeasonRequest {
            weather: Some("W.WTH".into()),
            filex: Some("X.MZX".into()),
            data_dir: Some("D".into()),
            ignore_unsupported: true,
            treatment: Some(3),
            ..SeasonRequest::default()
        };
        assert_eq!(SeasonRequest::from(filex), expected);
    }
}
