//! Denitrification of nitrate.
//!
//! CERES denitrification (DSSAT-CSM `Soil/GHG/Denit_Ceres.for`; Godwin & Jones 1991):
//! only in wet soil (SW > DUL), above 5 °C, with nitrate above 0.01 ppm, and only after the
//! layer has been wet for 5 days in a row (DLAG). Rate, kg N/ha/d:
//! `6e-4 * CW * NO3_ppm * WFDENIT * TFDENIT / KG2PPM`, with water-extractable carbon
//! `CW = 24.5 + 0.0031 * (humus C + 0.2 * FOM C) * KG2PPM` (ppm),
//! `TFDENIT = 0.1 exp(0.046 ST)` and `WFDENIT = 1 - (SAT - SW) / (SAT - DUL)`, both 0-1.

/// Consecutive wet days needed before denitrification starts (Denit_Ceres: DLAG < 5 -> none).
const WET_DAYS_NEEDED: u16 = 5;

/// Inputs of one layer for one day.
#[derive(Debug, Clone, Copy)]
pub struct DenitLayer {
    pub no3_kg_ha: f64,
    /// kg/ha per ppm of the layer.
    pub kg_ha_per_ppm: f64,
    pub sw: f64,
    pub dul: f64,
    pub sat: f64,
    pub st_c: f64,
    /// Humus C and fresh organic matter C, kg C/ha.
    pub humus_c_kg_ha: f64,
    pub fom_c_kg_ha: f64,
}

/// Denitrification of one layer, kg N/ha, updating the layer's wet-day counter `wet_days`.
/// The result is not limited by the nitrate left after other processes; the caller does that.
pub fn denitrification_kg_ha(layer: &DenitLayer, wet_days: &mut u16) -> f64 {
    let no3_ppm = layer.no3_kg_ha / layer.kg_ha_per_ppm;
    if !(no3_ppm > 0.01 && layer.sw > layer.dul && layer.st_c >= 5.0) {
        *wet_days = 0;
        return 0.0;
    }
    let ppm_per_kg = 1.0 / layer.kg_ha_per_ppm;
    let cw_ppm = 24.5 + 0.0031 * (layer.humus_c_kg_ha + 0.2 * layer.fom_c_kg_ha) * ppm_per_kg;
    let t_factor = (0.1 * (0.046 * layer.st_c).exp()).clamp(0.0, 1.0);
    let mut w_factor = (1.0 - (layer.sat - layer.sw) / (layer.sat - layer.dul)).clamp(0.0, 1.0);
    if w_factor > 0.0 {
        *wet_days = wet_days.saturating_add(1);
    } else {
        *wet_days = 0;
    }
    if *wet_days < WET_DAYS_NEEDED {
        w_factor = 0.0;
    }
    (6.0e-4 * cw_ppm * no3_ppm * w_factor * t_factor * layer.kg_ha_per_ppm).max(0.0)
}
