//! The state of a season day by day: why it ended (or that it runs) and the daily record.

use super::MAX_LAYERS;
use crate::soil_layers::SoilLayers;
use cropcrl_weather::Date;
use serde::{Deserialize, Serialize};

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
    /// Irrigation applied this day (before the application efficiency), mm.
    pub irrigation_mm: f64,
    /// Irrigation applied since the start (DSSAT's IRRC with efficiency 1), mm.
    pub irrigation_cum_mm: f64,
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

impl DailyState {
    /// The state of a day without a crop: stage 7 (pre-planting), no stress (factors 1), and
    /// every store, flow and soil layer at zero. Backends fill in what they know.
    pub fn no_crop(date: Date, dap: i32) -> DailyState {
        DailyState {
            date,
            dap,
            istage: 7,
            dtt: 0.0,
            sumdtt_total: 0.0,
            vstage: 0.0,
            xlai: 0.0,
            pltpop: 0.0,
            topwt: 0.0,
            grnwt: 0.0,
            rtdep: 0.0,
            pcngrn: 0.0,
            swfac: 1.0,
            turfac: 1.0,
            nstres: 1.0,
            rain: 0.0,
            srad: 0.0,
            tmax: 0.0,
            tmin: 0.0,
            ep: 0.0,
            es: 0.0,
            eop: 0.0,
            irrigation_mm: 0.0,
            irrigation_cum_mm: 0.0,
            runoff: 0.0,
            drain: 0.0,
            nlayr: 0,
            ds: [0.0; MAX_LAYERS],
            sw: [0.0; MAX_LAYERS],
            no3: [0.0; MAX_LAYERS],
            nh4: [0.0; MAX_LAYERS],
            wtdep: 0.0,
            cumsumfert: 0.0,
            tleachd: 0.0,
            cleach: 0.0,
            tnoxd: 0.0,
            trnu: 0.0,
            wtnup: 0.0,
            cum_rain: 0.0,
            cum_et: 0.0,
            cum_runoff: 0.0,
            cum_drain: 0.0,
            cum_denit: 0.0,
        }
    }

    /// [`DailyState::no_crop`] on the computational soil layers `layers`: their number and
    /// bottoms; what the layers hold (water, nitrate, ammonium) is left at zero for the
    /// backend to fill.
    pub fn no_crop_on(layers: &SoilLayers, date: Date, dap: i32) -> DailyState {
        let mut ds = [0.0; MAX_LAYERS];
        ds[..layers.n].copy_from_slice(&layers.bottom_cm[..layers.n]);
        DailyState {
            nlayr: layers.n as u8,
            ds,
            ..DailyState::no_crop(date, dap)
        }
    }
}
