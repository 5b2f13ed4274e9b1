//! Plant N uptake from soil nitrate and ammonium per layer.
//!
//! CERES-Maize N uptake (DSSAT-CSM `MZ_NUPTAK`, J.T. Ritchie 1994 revision): in every layer with
//! roots the potential uptake is, kg N/ha,
//! `RNO3U = RFAC * SMDFR * 0.075 * SHF * NO3_ppm * DLAYR` and
//! `RNH4U = RFAC * SMDFR * 0.075 * SHF * (NH4_ppm - 0.5) * DLAYR`, with
//! `RFAC = 1 - exp(-8 RLV)`, the root growth factor SHF (SRGF) and the soil water factor
//! `SMDFR = 1.5 - 6 ((SW - LL) / (SAT - LL) - 0.5)^2` (0-1). The potential is scaled down to the
//! demand, then each layer keeps at least 0.25 ppm NO3 and 0.5 ppm NH4.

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

impl NUptake {
    pub const ZERO: NUptake = NUptake {
        no3_kg_ha: [0.0; MAX_LAYERS],
        nh4_kg_ha: [0.0; MAX_LAYERS],
        total_kg_ha: 0.0,
    };
}

/// Nitrate and ammonium concentrations that stay in a layer, ppm (MZ_NUPTAK XMIN).
const NO3_RESIDUAL_PPM: f64 = 0.25;
const NH4_RESIDUAL_PPM: f64 = 0.5;
/// Uptake coefficient of the supply indices FNO3 = FNH4 = SHF * 0.075.
const SUPPLY_COEFFICIENT: f64 = 0.075;

/// Soil water factor on N uptake, SMDFR (0-1).
pub fn uptake_water_factor(sw: f64, ll: f64, sat: f64) -> f64 {
    let rel = (sw - ll) / (sat - ll) - 0.5;
    (1.5 - 6.0 * rel * rel).clamp(0.0, 1.0)
}

impl SoilNitrogen {
    /// Potential (supply-limited) uptake per layer, kg N/ha, without removing anything.
    pub fn potential_uptake(
        &self,
        layers: &SoilLayers,
        sw: &[f64; MAX_LAYERS],
        rlv_cm_cm3: &[f64; MAX_LAYERS],
    ) -> NUptake {
        let mut pot = NUptake::ZERO;
        for l in 0..layers.n.min(MAX_LAYERS) {
            if rlv_cm_cm3[l] <= 0.0 {
                continue;
            }
            let kg_per_ppm = layers.kg_ha_per_ppm(l);
            let root_factor = crate::rlv_grid::n_root_factor(rlv_cm_cm3[l]);
            let water = uptake_water_factor(sw[l], layers.ll[l], layers.sat[l]);
            let supply =
                root_factor * water * SUPPLY_COEFFICIENT * layers.srgf[l] * layers.thickness_cm[l];
            let no3_ppm = self.no3_kg_ha[l] / kg_per_ppm;
            let nh4_ppm = self.nh4_kg_ha[l] / kg_per_ppm;
            pot.no3_kg_ha[l] = (supply * no3_ppm).max(0.0);
            pot.nh4_kg_ha[l] = (supply * (nh4_ppm - 0.5)).max(0.0);
            pot.total_kg_ha += pot.no3_kg_ha[l] + pot.nh4_kg_ha[l];
        }
        pot
    }

    /// CERES-Maize N uptake: potential from RLV, concentrations and soil water, limited to
    /// `demand_kg_ha`; removes it from the pools.
    pub fn uptake(
        &mut self,
        layers: &SoilLayers,
        sw: &[f64; MAX_LAYERS],
        rlv_cm_cm3: &[f64; MAX_LAYERS],
        demand_kg_ha: f64,
    ) -> NUptake {
        let pot = self.potential_uptake(layers, sw, rlv_cm_cm3);
        if demand_kg_ha.is_nan() || demand_kg_ha <= 0.0 || pot.total_kg_ha <= 0.0 {
            return NUptake::ZERO;
        }
        let scale = demand_kg_ha.min(pot.total_kg_ha) / pot.total_kg_ha;
        let mut taken = NUptake::ZERO;
        for l in 0..layers.n.min(MAX_LAYERS) {
            let kg_per_ppm = layers.kg_ha_per_ppm(l);
            let no3 = (pot.no3_kg_ha[l] * scale)
                .min(self.no3_kg_ha[l] - NO3_RESIDUAL_PPM * kg_per_ppm)
                .max(0.0);
            let nh4 = (pot.nh4_kg_ha[l] * scale)
                .min(self.nh4_kg_ha[l] - NH4_RESIDUAL_PPM * kg_per_ppm)
                .max(0.0);
            self.no3_kg_ha[l] -= no3;
            self.nh4_kg_ha[l] -= nh4;
            taken.no3_kg_ha[l] = no3;
            taken.nh4_kg_ha[l] = nh4;
            taken.total_kg_ha += no3 + nh4;
        }
        self.totals.uptake_kg_ha += taken.total_kg_ha;
        taken
    }
}
