//! Soil temperature per layer, DSSAT STEMP (EPIC-style damping of the annual wave from TAV/AMP).

use crate::simulation::MAX_LAYERS;
use crate::soil_layers::SoilLayers;
use cropcrl_weather::DailyWeather;

/// Soil temperature state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoilTemperature {
    /// Temperature at each layer's centre, °C.
    pub st_c: [f64; MAX_LAYERS],
    /// Surface temperature, °C.
    pub surface_c: f64,
    /// Mean temperature of the last 5 days, ring buffer (TMA), °C.
    pub recent_mean_c: [f64; 5],
}

impl SoilTemperature {
    pub fn new(layers: &SoilLayers, tav_c: f64, amp_c: f64, lat_deg: f64, start_doy: u16) -> Self {
        let _ = (layers, tav_c, amp_c, lat_deg, start_doy);
        todo!("soil-water helper")
    }

    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        layers: &SoilLayers,
        sw: &[f64; MAX_LAYERS],
        weather: &DailyWeather,
        albedo: f64,
        tav_c: f64,
        amp_c: f64,
        lat_deg: f64,
    ) {
        let _ = (layers, sw, weather, albedo, tav_c, amp_c, lat_deg);
        todo!("soil-water helper")
    }
}
