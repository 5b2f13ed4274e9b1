//! The daily engine: builds the components from a [`SimConfig`] and drives them one day at a
//! time, in DSSAT's order (weather -> soil temperature -> soil water -> plant -> soil N).
//!
//! OWNER: plant/engine helper. The public API below is a contract used by the CLI, the RL
//! environment and the validation harness: extend it, do not break it.

use crate::inputs::cultivar::{Cultivar, Ecotype};
use crate::inputs::management::Management;
use crate::inputs::soil_profile::SoilProfile;
use cropcrl_weather::{Date, Site, WeatherSeries};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Everything needed to build a simulation, except the weather.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimConfig {
    pub site: Site,
    pub soil: SoilProfile,
    pub cultivar: Cultivar,
    pub ecotype: Ecotype,
    pub management: Management,
    /// Atmospheric CO2, ppm (DSSAT's Mauna Loa value for the year when `None`).
    pub co2_ppm: Option<f64>,
}

/// Why a season ended (or that it has not).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SeasonStatus {
    Running,
    /// Physiological maturity (including DSSAT's "slowed grain filling" rule).
    Matured,
    /// CDAY consecutive-ish days below TSEN killed the crop (DSSAT's cold-stress rule).
    KilledByCold,
    /// The weather series ended before maturity.
    WeatherEnded,
    /// A day limit was hit without maturity.
    Truncated,
}

impl SeasonStatus {
    pub fn as_str(self) -> &'static str {
        match self {
            SeasonStatus::Running => "running",
            SeasonStatus::Matured => "matured",
            SeasonStatus::KilledByCold => "killed_by_cold",
            SeasonStatus::WeatherEnded => "weather_ended",
            SeasonStatus::Truncated => "truncated",
        }
    }
}

/// Maximum number of computational soil layers.
pub const MAX_LAYERS: usize = 20;

/// The daily state, named like gym-DSSAT's state variables. Units in each doc comment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DailyState {
    /// Date of the day just simulated.
    pub date: Date,
    /// Days after planting (negative before planting).
    pub dap: i32,
    /// CERES-Maize stage ISTAGE (7 pre-plant, 8 plant-germ, 9 germ-emerg, 1..6).
    pub istage: u8,
    /// Thermal time of the day, °C·d (base 8 °C).
    pub dtt: f64,
    /// Cumulative thermal time since planting, °C·d.
    pub sumdtt_total: f64,
    /// Leaf tip number (VSTAGE).
    pub vstage: f64,
    /// Leaf area index, m2/m2.
    pub xlai: f64,
    /// Plant population, plants/m2 (0 before planting).
    pub pltpop: f64,
    /// Above-ground biomass, kg/ha.
    pub topwt: f64,
    /// Grain dry weight, kg/ha.
    pub grnwt: f64,
    /// Root depth, cm.
    pub rtdep: f64,
    /// Grain N concentration, %.
    pub pcngrn: f64,
    /// Water stress on photosynthesis, 1 = none, 0 = full (SWFAC).
    pub swfac: f64,
    /// Water stress on expansion, 1 = none (TURFAC).
    pub turfac: f64,
    /// Nitrogen stress, 1 = none (NSTRES).
    pub nstres: f64,
    /// Weather of the day.
    pub rain: f64,
    pub srad: f64,
    pub tmax: f64,
    pub tmin: f64,
    /// Plant transpiration (actual), mm/day.
    pub ep: f64,
    /// Soil evaporation, mm/day.
    pub es: f64,
    /// Potential ET, mm/day.
    pub eop: f64,
    /// Runoff of the day, mm.
    pub runoff: f64,
    /// Drainage out of the profile bottom of the day, mm.
    pub drain: f64,
    /// Number of computational soil layers in `sw` etc.
    pub nlayr: u8,
    /// Layer bottoms, cm.
    pub ds: [f64; MAX_LAYERS],
    /// Volumetric soil water per layer, cm3/cm3.
    pub sw: [f64; MAX_LAYERS],
    /// Nitrate and ammonium per layer, kg N/ha.
    pub no3: [f64; MAX_LAYERS],
    pub nh4: [f64; MAX_LAYERS],
    /// Water table depth, cm (no water table: profile depth).
    pub wtdep: f64,
    /// Cumulative fertilizer N applied, kg N/ha.
    pub cumsumfert: f64,
    /// Nitrate leached out of the profile bottom this day, kg N/ha.
    pub tleachd: f64,
    /// Cumulative nitrate leached, kg N/ha.
    pub cleach: f64,
    /// Denitrification this day, kg N/ha.
    pub tnoxd: f64,
    /// Plant N uptake this day, kg N/ha.
    pub trnu: f64,
    /// Cumulative plant N uptake, kg N/ha.
    pub wtnup: f64,
    /// Cumulative totals since simulation start, mm.
    pub cum_rain: f64,
    pub cum_et: f64,
    pub cum_runoff: f64,
    pub cum_drain: f64,
    /// Cumulative denitrification, kg N/ha.
    pub cum_denit: f64,
}

/// Season summary, named like DSSAT's Summary.OUT where one exists.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeasonResult {
    pub status: SeasonStatus,
    /// HWAM: grain yield, kg dry matter/ha.
    pub yield_kg_ha: f64,
    /// CWAM: tops dry weight, kg/ha.
    pub tops_kg_ha: f64,
    /// ADAT: silking (anthesis) as days after planting.
    pub anthesis_dap: Option<i32>,
    /// MDAT: physiological maturity as days after planting.
    pub maturity_dap: Option<i32>,
    /// EDAT: emergence as days after planting.
    pub emergence_dap: Option<i32>,
    /// NUCM: season plant N uptake, kg N/ha.
    pub n_uptake_kg_ha: f64,
    /// NLCM: nitrate leached below the profile, start to harvest, kg N/ha.
    pub n_leached_kg_ha: f64,
    /// LAIX: maximum LAI.
    pub lai_max: f64,
    /// PRCM: rain from simulation start to harvest, mm.
    pub rain_mm: f64,
    /// ETCM: evapotranspiration from start to harvest, mm.
    pub et_mm: f64,
    /// DRCM, ROCM: drainage and runoff, mm.
    pub drainage_mm: f64,
    pub runoff_mm: f64,
    /// H#AM: kernels per m2; HWUM: kernel weight, g.
    pub kernels_m2: f64,
    pub kernel_wt_g: f64,
    /// CNAM, GNAM: tops N and grain N at maturity, kg N/ha.
    pub tops_n_kg_ha: f64,
    pub grain_n_kg_ha: f64,
    /// NICM: fertilizer N applied, kg N/ha.
    pub n_applied_kg_ha: f64,
    /// Date of the last simulated day.
    pub last_date: Date,
}

/// A running simulation: a plain value (clone it to branch a rollout), `Send`, no I/O.
#[derive(Debug, Clone)]
pub struct Simulation {
    _config: Arc<SimConfig>,
    _weather: Arc<WeatherSeries>,
}

/// Why a simulation cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error("weather starts {weather_start} but the simulation starts {start}")]
    WeatherStartsLate { weather_start: Date, start: Date },
    #[error("weather ends {weather_end}, before planting {plant}")]
    WeatherEndsEarly { weather_end: Date, plant: Date },
    #[error("invalid parameter {name}: {message}")]
    InvalidParameter { name: String, message: String },
}

impl Simulation {
    /// Build a simulation; the state is that of the start date, before its weather.
    pub fn new(
        config: Arc<SimConfig>,
        weather: Arc<WeatherSeries>,
    ) -> Result<Simulation, SimError> {
        let _ = (&config, &weather);
        todo!("engine helper")
    }

    /// Simulate one day, with `extra_n_kg_ha` of fertilizer applied that day on top of the
    /// scheduled events (default material and depth). Returns the new state.
    pub fn step(&mut self, extra_n_kg_ha: f64) -> &DailyState {
        let _ = extra_n_kg_ha;
        todo!("engine helper")
    }

    /// The current daily state.
    pub fn state(&self) -> &DailyState {
        todo!("engine helper")
    }

    pub fn status(&self) -> SeasonStatus {
        todo!("engine helper")
    }

    pub fn is_done(&self) -> bool {
        self.status() != SeasonStatus::Running
    }

    /// Season summary so far (final once `is_done`).
    pub fn result(&self) -> SeasonResult {
        todo!("engine helper")
    }
}

/// Run a season to its end (maturity, death, or end of weather), with no extra fertilizer.
pub fn run_season(
    config: Arc<SimConfig>,
    weather: Arc<WeatherSeries>,
) -> Result<SeasonResult, SimError> {
    let mut sim = Simulation::new(config, weather)?;
    while !sim.is_done() {
        sim.step(0.0);
    }
    Ok(sim.result())
}
