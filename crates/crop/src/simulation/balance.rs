//! Mass-balance bookkeeping of a running simulation: what is stored in the soil and what has
//! flowed in and out since the start. Used by the conservation tests and by `cropcrl season`.

use super::Simulation;
use serde::Serialize;

/// Stores and cumulative flows since the start of the simulation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Balances {
    /// Water held in the soil profile, mm.
    pub profile_water_mm: f64,
    /// Snow pack, mm of water.
    pub snow_mm: f64,
    /// Rain since the start, mm.
    pub rain_mm: f64,
    /// Irrigation that reached the soil since the start (applied times the efficiency), mm.
    pub irrigation_mm: f64,
    /// Irrigation lost before reaching the soil (applied less effective), mm.
    pub irrigation_loss_mm: f64,
    /// Soil evaporation, plant transpiration, runoff and drainage since the start, mm.
    pub soil_evaporation_mm: f64,
    pub transpiration_mm: f64,
    pub runoff_mm: f64,
    pub drainage_mm: f64,
    /// Soil mineral N (NO3 + NH4) and all soil N (mineral + urea + organic), kg N/ha.
    pub mineral_n_kg_ha: f64,
    pub soil_n_total_kg_ha: f64,
    /// N flows since the start, kg N/ha.
    pub fertilizer_n_kg_ha: f64,
    /// Plant residue N returned to the soil (senesced roots...).
    pub residue_n_kg_ha: f64,
    pub uptake_n_kg_ha: f64,
    pub leached_n_kg_ha: f64,
    pub denitrified_n_kg_ha: f64,
    pub volatilized_n_kg_ha: f64,
    /// N2O and NO emitted by nitrification and denitrification, kg N/ha.
    pub gaseous_n_kg_ha: f64,
    /// Net mineralization of soil organic N, kg N/ha.
    pub mineralized_net_n_kg_ha: f64,
}

impl Simulation {
    /// Current stores and cumulative flows.
    pub fn balances(&self) -> Balances {
        let w = &self.water;
        let n = &self.nitrogen;
        let t = &n.totals;
        Balances {
            profile_water_mm: w.total_mm(&self.setup.layers),
            snow_mm: w.snow_mm,
            rain_mm: w.rain_cum_mm,
            irrigation_mm: w.irrigation_cum_mm,
            irrigation_loss_mm: self.totals.irrigation_mm - w.irrigation_cum_mm,
            soil_evaporation_mm: w.es_cum_mm,
            transpiration_mm: w.ep_cum_mm,
            runoff_mm: w.runoff_cum_mm,
            drainage_mm: w.drainage_cum_mm,
            mineral_n_kg_ha: n.mineral_n_kg_ha(),
            soil_n_total_kg_ha: n.total_n_kg_ha(),
            fertilizer_n_kg_ha: t.fertilizer_kg_ha,
            residue_n_kg_ha: t.residue_added_kg_ha,
            uptake_n_kg_ha: t.uptake_kg_ha,
            leached_n_kg_ha: t.leached_kg_ha,
            denitrified_n_kg_ha: t.denitrified_kg_ha,
            volatilized_n_kg_ha: t.volatilized_kg_ha,
            gaseous_n_kg_ha: t.gaseous_kg_ha,
            mineralized_net_n_kg_ha: t.mineralized_net_kg_ha,
        }
    }
}
