//! Validation against real DSSAT runs: run every row of a reference grid through our
//! simulator and measure the errors against the fidelity targets (`targets.rs`).

pub mod daily;
pub mod metrics;
pub mod reference;
pub mod sites;
pub mod targets;

use crate::setup::{self, SeasonSpec, WeatherSource};
use cropcrl_crop::{Cultivar, Ecotype, SeasonResult, SoilProfile};
use cropcrl_weather::scenario::Scenario;
use cropcrl_weather::Date;
use rayon::prelude::*;
use reference::ReferenceRow;
use serde::Serialize;
use std::path::Path;

/// Our result for one reference row.
#[derive(Debug, Clone, Serialize)]
pub struct RowOutcome {
    /// Our season, or why it could not run.
    pub result: Result<SeasonResult, String>,
}

impl RowOutcome {
    /// Our status in the reference's vocabulary.
    pub fn status(&self) -> &str {
        match &self.result {
            Ok(r) => match r.status {
                cropcrl_crop::SeasonStatus::Matured => "ok",
                cropcrl_crop::SeasonStatus::KilledByCold => "terminated_cold_days",
                cropcrl_crop::SeasonStatus::WeatherEnded => "weather_file_ended_before_maturity",
                cropcrl_crop::SeasonStatus::Truncated => "truncated",
                cropcrl_crop::SeasonStatus::Running => "running",
            },
            Err(_) => "stopped_weather_data_error",
        }
    }
}

/// The season a reference row describes, as our options.
pub fn row_spec(row: &ReferenceRow, weather_dir: &Path) -> SeasonSpec {
    let scenario = (row.dtemp_c != 0.0 || row.rain_mult != 1.0).then_some(Scenario {
        dtemp_c: row.dtemp_c,
        rain_change_pct: (row.rain_mult - 1.0) * 100.0,
    });
    SeasonSpec {
        weather: WeatherSource::File(weather_dir.join(&row.weather_file)),
        start_date: Date::new(row.year, row.sim_start_doy),
        plant_date: Date::new(row.year, row.plant_doy),
        population_pl_m2: row.population_pl_m2,
        fert: row.fert_spec(),
        scenario,
        ..SeasonSpec::default()
    }
}

/// Run every row (in parallel). Weather files with defects inside the season are reported as
/// errors, like DSSAT stopping on them; defects outside the season (e.g. 1999's day 22) are
/// repaired and do not matter.
pub fn run_rows(
    rows: &[ReferenceRow],
    weather_dir: &Path,
    soil: &SoilProfile,
    cultivar: &(Cultivar, Ecotype),
    progress: &indicatif::ProgressBar,
) -> Vec<RowOutcome> {
    rows.par_iter()
        .map(|row| {
            let spec = row_spec(row, weather_dir);
            let result = season_for_row(&spec, soil, cultivar).map_err(|e| format!("{e:#}"));
            progress.inc(1);
            RowOutcome { result }
        })
        .collect()
}

fn season_for_row(
    spec: &SeasonSpec,
    soil: &SoilProfile,
    cultivar: &(Cultivar, Ecotype),
) -> anyhow::Result<SeasonResult> {
    setup::check_season_weather(spec)?;
    let (r, _) = crate::commands::season::simulate(spec, soil, cultivar, true, false)?;
    Ok(r)
}
