//! Ritchie-type soil water balance: SCS runoff, infiltration, drainage, upward flow.
//! Priestley-Taylor potential ET, two-stage soil evaporation, transpiration.
//! Root water uptake per layer and the water stress factors SWFAC/TURFAC.
//! Soil temperature per layer (DSSAT/EPIC-style damping from TAV/AMP).

use crate::inputs::management::InitialLayer;
use crate::inputs::soil_profile::SoilProfile;
use crate::simulation::MAX_LAYERS;
use crate::soil_layers::SoilLayers;

/// Surface properties of the soil, from the `.SOL` profile header.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoilSurface {
    /// SALB: bare soil albedo.
    pub albedo: f64,
    /// SLU1: upper limit of stage-1 evaporation, mm.
    pub slu1_mm: f64,
    /// SLDR: drainage rate (SWCON), fraction/day.
    pub drainage_rate: f64,
    /// SLRO: SCS runoff curve number.
    pub runoff_curve: f64,
}

impl SoilSurface {
    pub fn from_profile(profile: &SoilProfile) -> SoilSurface {
        SoilSurface {
            albedo: profile.albedo,
            slu1_mm: profile.slu1_mm,
            drainage_rate: profile.drainage_rate,
            runoff_curve: profile.runoff_curve,
        }
    }
}

/// Water moved by rain and drainage on one day.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaterFluxes {
    pub runoff_mm: f64,
    pub infiltration_mm: f64,
    /// Drainage out of the bottom of the profile, mm.
    pub drainage_mm: f64,
    /// Water leaving layer l downward, mm (the last layer's value is the drainage).
    pub flux_down_mm: [f64; MAX_LAYERS],
}

/// Soil water state: per-layer water content, evaporation stage memory, season totals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoilWater {
    /// Volumetric soil water per layer, cm3/cm3.
    pub sw: [f64; MAX_LAYERS],
    /// Cumulative stage-1 soil evaporation since the last wetting, mm (SUMES1).
    pub stage1_cum_mm: f64,
    /// Cumulative stage-2 soil evaporation, mm (SUMES2).
    pub stage2_cum_mm: f64,
    /// Days since stage 2 began (T in Ritchie's sqrt(t) rule).
    pub stage2_days: f64,
    /// Season totals since the start, mm.
    pub rain_cum_mm: f64,
    pub runoff_cum_mm: f64,
    pub drainage_cum_mm: f64,
    pub es_cum_mm: f64,
    pub ep_cum_mm: f64,
}

impl SoilWater {
    pub fn new(layers: &SoilLayers, initial_sw: &[f64; MAX_LAYERS]) -> SoilWater {
        let _ = (layers, initial_sw);
        todo!("soil-water helper")
    }

    pub fn infiltrate_and_drain(
        &mut self,
        layers: &SoilLayers,
        surface: &SoilSurface,
        rain_mm: f64,
        cover_lai: f64,
    ) -> WaterFluxes {
        let _ = (layers, surface, rain_mm, cover_lai);
        todo!("soil-water helper")
    }

    /// Profile water, mm.
    pub fn total_mm(&self, layers: &SoilLayers) -> f64 {
        (0..layers.n)
            .map(|l| self.sw[l] * layers.thickness_cm[l] * 10.0)
            .sum()
    }
}

/// Map the initial-condition table onto the computational layers (sw, NH4 ppm, NO3 ppm).
pub fn initial_layer_values(
    layers: &SoilLayers,
    initial: &[InitialLayer],
) -> ([f64; MAX_LAYERS], [f64; MAX_LAYERS], [f64; MAX_LAYERS]) {
    let _ = (layers, initial);
    todo!("soil-water helper")
}
