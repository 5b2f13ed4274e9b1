//! Plant N uptake from soil nitrate and ammonium per layer.

use crate::simulation::MAX_LAYERS;
use crate::soil_layers::SoilLayers;
use crate::soil_nitrogen::SoilNitrogen;

/// N taken up by the plant on one day, kg N/ha, per layer and in total.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NUptake {
    pub no3_kg_ha: [f64; MAX_LAYERS],
    pub nh4_kg_ha: [f64; MAX_LAYERS],
    pub total_kg_ha: f64,
}

impl SoilNitrogen {
    /// CERES-Maize N uptake: potential from RLV, concentrations and soil water, limited to
    /// `demand_kg_ha`; removes it from the pools.
    pub fn uptake(
        &mut self,
        layers: &SoilLayers,
        sw: &[f64; MAX_LAYERS],
        rlv_cm_cm3: &[f64; MAX_LAYERS],
        demand_kg_ha: f64,
    ) -> NUptake {
        let _ = (layers, sw, rlv_cm_cm3, demand_kg_ha);
        todo!("soil-N helper")
    }
}
