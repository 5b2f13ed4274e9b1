//! Running one FileX treatment: its inputs found as DSSAT finds them, the environment
//! modifications applied to the weather and CO2, the plausibility checks that need the soil
//! and the weather, then the season.

use super::locate::{locate, DataOverrides};
use crate::setup::{self, WeatherSource};
use anyhow::{Context, Result};
use cropcrl_crop::co2::mauna_loa_ppm;
use cropcrl_crop::inputs::filex::{environment, FilexTreatment};
use cropcrl_crop::{DailyState, SeasonResult, SimConfig, Simulation};
use cropcrl_weather::scenario::Scenario;
use cropcrl_weather::WeatherSeries;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Simulate treatment `t` of `filex`.
pub fn run_treatment(
    filex: &Path,
    t: &FilexTreatment,
    overrides: &DataOverrides,
    fill_missing: bool,
) -> Result<SeasonResult> {
    let run = TreatmentRun {
        fill_missing,
        ..TreatmentRun::default()
    };
    Ok(run_treatment_with(filex, t, overrides, &run)?.0)
}

/// How a treatment runs beyond its FileX: weather repairs, a climate scenario on top of the
/// FileX's environment modifications, and whether the daily states are kept.
#[derive(Debug, Clone, Default)]
pub struct TreatmentRun {
    pub fill_missing: bool,
    pub scenario: Option<Scenario>,
    pub keep_daily: bool,
}

/// Simulate treatment `t` of `filex` as `run` says: the season's result and, if asked, every
/// daily state.
pub fn run_treatment_with(
    filex: &Path,
    t: &FilexTreatment,
    overrides: &DataOverrides,
    run: &TreatmentRun,
) -> Result<(SeasonResult, Vec<DailyState>)> {
    let mut season = treatment_season(filex, t, overrides, run.fill_missing)?;
    if let Some(scenario) = &run.scenario {
        scenario
            .apply_to_series(&mut season.weather)
            .with_context(|| format!("{}: --scenario", season.weather_file.display()))?;
    }
    let mut sim = Simulation::new(Arc::new(season.config), Arc::new(season.weather))
        .with_context(|| format!("{}: treatment {}", filex.display(), t.number))?;
    let mut daily = Vec::new();
    while !sim.is_done() {
        let day = sim.step(0.0);
        if run.keep_daily {
            daily.push(day);
        }
    }
    Ok((sim.result(), daily))
}

/// A treatment's season, ready to simulate.
#[derive(Debug, Clone)]
pub struct TreatmentSeason {
    pub config: SimConfig,
    /// The FileX's environment modifications applied.
    pub weather: WeatherSeries,
    /// The file the weather was read from.
    pub weather_file: PathBuf,
}

/// The simulator configuration and weather of treatment `t` of `filex`, checked against each
/// other.
pub fn treatment_season(
    filex: &Path,
    t: &FilexTreatment,
    overrides: &DataOverrides,
    fill_missing: bool,
) -> Result<TreatmentSeason> {
    let inputs = locate(filex, t, overrides)?;
    let mut weather = setup::load_weather(
        &WeatherSource::File(inputs.weather.clone()),
        None,
        fill_missing,
    )?;
    environment::apply_to_weather(&t.environment, &mut weather);
    t.check_initial_water(&inputs.soil)?;
    t.check_dates_before(weather.last_date())?;
    let start = t.management.start_date;
    let config = SimConfig {
        site: weather.site.clone(),
        soil: inputs.soil,
        cultivar: inputs.cultivar.0,
        ecotype: inputs.cultivar.1,
        management: t.management.clone(),
        co2_ppm: environment::season_co2_ppm(&t.environment, start, mauna_loa_ppm(start.year)),
    };
    Ok(TreatmentSeason {
        config,
        weather,
        weather_file: inputs.weather,
    })
}
