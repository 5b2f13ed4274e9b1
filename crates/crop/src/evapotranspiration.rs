//! Priestley-Taylor potential evapotranspiration (DSSAT PETPT), Ritchie two-stage soil
//! evaporation (SOILEV) and potential transpiration, as in DSSAT's SPAM.

use crate::simulation::MAX_LAYERS;
use crate::soil_layers::SoilLayers;
use crate::soil_water::{SoilSurface, SoilWater};
use cropcrl_weather::DailyWeather;

/// What the soil water balance needs to know of the crop canopy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Canopy {
    /// Leaf area index, m2/m2.
    pub lai: f64,
    /// Canopy light extinction coefficient (ecotype KCAN).
    pub kcan: f64,
}

impl Canopy {
    /// No crop: bare soil.
    pub fn bare() -> Canopy {
        Canopy {
            lai: 0.0,
            kcan: 0.85,
        }
    }
}

/// The water moved by evaporation, transpiration and upward flow on one day.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EtDay {
    /// Potential evapotranspiration, mm.
    pub eo_mm: f64,
    /// Actual soil evaporation, mm.
    pub es_mm: f64,
    /// Actual plant transpiration, mm.
    pub ep_mm: f64,
    /// Potential root water uptake, mm.
    pub trwu_mm: f64,
    /// Water stress on photosynthesis, 1 = none.
    pub swfac: f64,
    /// Water stress on expansion, 1 = none.
    pub turfac: f64,
    /// Water moving up from layer l+1 into l, mm.
    pub flux_up_mm: [f64; MAX_LAYERS],
    /// Root water uptake per layer, mm.
    pub uptake_mm: [f64; MAX_LAYERS],
}

impl SoilWater {
    pub fn evapotranspire(
        &mut self,
        layers: &SoilLayers,
        surface: &SoilSurface,
        weather: &DailyWeather,
        canopy: &Canopy,
        rlv_cm_cm3: &[f64; MAX_LAYERS],
    ) -> EtDay {
        let _ = (layers, surface, weather, canopy, rlv_cm_cm3);
        todo!("soil-water helper")
    }
}
