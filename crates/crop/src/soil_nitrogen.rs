//! Soil mineral N component: state, daily driver, mass accounting.

use crate::inputs::management::InitialLayer;
use crate::simulation::MAX_LAYERS;
use crate::soil_layers::SoilLayers;
use crate::soil_water::WaterFluxes;

/// Soil N state per computational layer (fixed arrays, plain `Clone`, no allocation).
#[derive(Debug, Clone, PartialEq)]
pub struct SoilNitrogen {
    /// Nitrate N, kg N/ha.
    pub no3_kg_ha: [f64; MAX_LAYERS],
    /// Ammonium N, kg N/ha.
    pub nh4_kg_ha: [f64; MAX_LAYERS],
    /// Urea N, kg N/ha.
    pub urea_kg_ha: [f64; MAX_LAYERS],
}

/// N fluxes of one day, kg N/ha.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NitrogenDay {
    pub leached_kg_ha: f64,
    pub denitrified_kg_ha: f64,
    pub mineralized_net_kg_ha: f64,
    pub nitrified_kg_ha: f64,
}

impl SoilNitrogen {
    pub fn new(
        layers: &SoilLayers,
        initial: &[InitialLayer],
        root_residue_kg_ha: f64,
    ) -> SoilNitrogen {
        let _ = (layers, initial, root_residue_kg_ha);
        todo!("soil-N helper")
    }

    pub fn apply_fertilizer(
        &mut self,
        layers: &SoilLayers,
        n_kg_ha: f64,
        material: &str,
        depth_cm: f64,
    ) {
        let _ = (layers, n_kg_ha, material, depth_cm);
        todo!("soil-N helper")
    }

    /// One day of mineralization, nitrification, denitrification, urea hydrolysis and
    /// nitrate transport.
    pub fn daily(
        &mut self,
        layers: &SoilLayers,
        sw_before: &[f64; MAX_LAYERS],
        sw_after: &[f64; MAX_LAYERS],
        st_c: &[f64; MAX_LAYERS],
        fluxes: &WaterFluxes,
        flux_up_mm: &[f64; MAX_LAYERS],
    ) -> NitrogenDay {
        let _ = (layers, sw_before, sw_after, st_c, fluxes, flux_up_mm);
        todo!("soil-N helper")
    }

    /// Mineral N (NO3 + NH4) in the profile, kg N/ha.
    pub fn mineral_n_kg_ha(&self) -> f64 {
        todo!("soil-N helper")
    }

    /// All N in the soil (mineral + urea + organic), kg N/ha, for mass balance.
    pub fn total_n_kg_ha(&self) -> f64 {
        todo!("soil-N helper")
    }
}
