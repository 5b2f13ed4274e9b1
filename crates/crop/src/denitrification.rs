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

/// Denitrification of one layer, kg N/ha, updating the layer's wet-day counter `wet_days`;
/// `None` when the layer is not in denitrifying conditions (dry, cold or without nitrate).
/// The result is not limited by the nitrate left after other processes; the caller does that.
pub fn denitrification_kg_ha(layer: &DenitLayer, wet_days: &mut u16) -> Option<f64> {
    let no3_ppm = layer.no3_kg_ha / layer.kg_ha_per_ppm;
    let wet_warm = no3_ppm > 0.01 && layer.sw > layer.dul && layer.st_c >= 5.0;
    if !wet_warm {
        *wet_days = 0;
        return None;
    }
    let ppm_per_kg = 1.0 / layer.kg_ha_per_ppm;
    let cw_ppm = 24.5 + 0.0031 * (layer.humus_c_kg_ha + 0.2 * layer.fom_c_kg_ha) * ppm_per_kg;
    let mut w_factor = (1.0 - (layer.sat - layer.sw) / (layer.sat - layer.dul)).clamp(0.0, 1.0);
    if w_factor > 0.0 {
        *wet_days = wet_days.saturating_add(1);
    } else {
        *wet_days = 0;
    }
    if *wet_days < WET_DAYS_NEEDED {
        w_factor = 0.0;
    }
    // Without the water factor the rate is a zero of the same sign whatever the (positive,
    // finite) temperature factor, so its exp is skipped.
    let t_factor = if w_factor > 0.0 {
        (0.1 * (0.046 * layer.st_c).exp()).clamp(0.0, 1.0)
    } else {
        1.0
    };
    Some((6.0e-4 * cw_ppm * no3_ppm * w_factor * t_factor * layer.kg_ha_per_ppm).max(0.0))
}

/// Share of denitrified N emitted as N2O, kg N/ha (DSSAT-CSM Denit_Ceres after DayCent,
/// Del Grosso et al. 2000): N2:N2O = max(1 / (NO3 / (NO3 + 30)) - 1, -330 + 334 WFPS + 18.4 n)
/// where n counts (up to 7) wet days with water-filled pore space >= 0.8. `wet80_days` is
/// updated; call it only on days the layer denitrifies (as DSSAT does).
pub fn denitrification_n2o_kg_ha(
    denitrified_kg_ha: f64,
    no3_ppm: f64,
    wfps: f64,
    wet80_days: &mut u8,
) -> f64 {
    let n2o_share = no3_ppm / (no3_ppm + 30.0);
    let ratio_no3 = if n2o_share > 0.0 {
        1.0 / n2o_share - 1.0
    } else {
        f64::MAX
    };
    if wfps >= 0.8 {
        *wet80_days = (*wet80_days + 1).min(7);
    } else {
        *wet80_days = 0;
    }
    let ratio_wet = if *wet80_days > 0 {
        (-330.0 + 334.0 * wfps + 18.4 * f64::from(*wet80_days)).max(0.0)
    } else {
        0.0
    };
    denitrified_kg_ha / (ratio_no3.max(ratio_wet) + 1.0)
}
