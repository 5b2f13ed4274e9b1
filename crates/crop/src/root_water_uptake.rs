//! Root water uptake per layer and the water stress factors SWFAC/TURFAC
//! (J.T. Ritchie, DSSAT-CSM ROOTWU and XTRACT; CERES-Maize stress factors).

use crate::simulation::MAX_LAYERS;
use crate::soil_layers::SoilLayers;

/// Species parameters of root water uptake (MZCER048.SPE).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootParams {
    /// RWMX: maximum uptake per unit root length, cm3 water / cm root / day.
    pub rwumx: f64,
    /// PORM: minimum air-filled pore space for unimpeded uptake, cm3/cm3.
    pub pormin: f64,
    /// RWUEP1: ratio of potential uptake to demand below which expansion is stressed.
    pub rwuep1: f64,
}

impl RootParams {
    /// Maize values of MZCER048.SPE: RWMX 0.03, PORM 0.05, RWUEP1 1.5.
    pub fn maize() -> RootParams {
        RootParams {
            rwumx: 0.03,
            pormin: 0.05,
            rwuep1: 1.5,
        }
    }
}

/// A count of consecutive days (ROOTWU's TSS memory), kept as DSSAT's real (`f64`) or as a
/// compact integer (`u16`, saturating) in the simulation state; both count the same days.
pub trait DayCount: Copy {
    fn reset(&mut self);
    fn add_day(&mut self);
    fn days(self) -> f64;
}

impl DayCount for f64 {
    fn reset(&mut self) {
        *self = 0.0;
    }
    fn add_day(&mut self) {
        *self += 1.0;
    }
    fn days(self) -> f64 {
        self
    }
}

impl DayCount for u16 {
    fn reset(&mut self) {
        *self = 0;
    }
    fn add_day(&mut self) {
        *self = self.saturating_add(1);
    }
    fn days(self) -> f64 {
        f64::from(self)
    }
}

/// Potential uptake per layer, mm/day (ROOTWU): per unit root length
/// 1.32e-3 exp(min(SWCON2 (SW - LL), 40)) / (7.01 - ln RLV) with SWCON2 = 120 - 250 LL
/// (45 when LL > 0.30), capped at RWUMX and reduced after more than 2 days with less than
/// PORMIN air-filled pores; times RLV and layer thickness. `saturated_days` is the memory.
pub fn potential_uptake(
    layers: &SoilLayers,
    sw: &[f64; MAX_LAYERS],
    rlv_cm_cm3: &[f64; MAX_LAYERS],
    saturated_days: &mut [impl DayCount; MAX_LAYERS],
    params: &RootParams,
) -> [f64; MAX_LAYERS] {
    const SWCON1: f64 = 1.32e-3;
    const SWCON3: f64 = 7.01;
    const LN_8: f64 = 2.0794415416798357;
    let ln_rwumx_per_swcon1 = (params.rwumx / SWCON1).ln();
    let mut rwu_mm = [0.0; MAX_LAYERS];
    for l in 0..layers.n.min(MAX_LAYERS) {
        let rlv = rlv_cm_cm3[l];
        if rlv <= 0.00001 || sw[l] <= layers.ll[l] {
            continue;
        }
        let swcon2 = if layers.ll[l] > 0.30 {
            45.0
        } else {
            120.0 - 250.0 * layers.ll[l]
        };
        let denominator = if rlv > SWCON3.exp() {
            SWCON3 - SWCON3.ln()
        } else {
            SWCON3 - crate::rlv_grid::ln_rlv(rlv)
        };
        let exponent = (swcon2 * (sw[l] - layers.ll[l])).min(40.0);
        // Where SWCON1 exp(exponent) / denominator >= RWUMX the uptake per root is RWUMX (times
        // the aeration factor) whatever its exact value: the exp is skipped. ln is concave, so
        // ln(d) <= ln 8 + (d - 8) / 8 and the test below implies that inequality with a margin
        // of e^1e-6 (far above rounding).
        let saturated = exponent >= ln_rwumx_per_swcon1 + LN_8 + (denominator - 8.0) / 8.0 + 1e-6;
        let per_root = if saturated {
            f64::INFINITY
        } else {
            SWCON1 * exponent.exp() / denominator
        };
        // Aeration: days with air-filled porosity below PORMIN.
        if layers.sat[l] - sw[l] >= params.pormin || params.pormin < 1e-6 {
            saturated_days[l].reset();
        } else {
            saturated_days[l].add_day();
        }
        let excess_factor = if saturated_days[l].days() > 2.0 {
            ((layers.sat[l] - sw[l]) / params.pormin).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let per_root = per_root.min(params.rwumx * excess_factor).min(params.rwumx);
        // cm3 water / cm root / d * cm root / cm3 soil * cm = cm/d; * 10 = mm/d
        rwu_mm[l] = per_root * layers.thickness_cm[l] * rlv * 10.0;
    }
    rwu_mm
}

/// Actual uptake per layer, mm (XTRACT): the potential scaled down to the demand
/// `ep_demand_mm` (EP = min(EOP, TRWUP)), and limited to the water above the lower limit
/// left after drainage and evaporation (`available`, cm3/cm3).
pub fn extract_water(
    layers: &SoilLayers,
    sw_start: &[f64; MAX_LAYERS],
    available: &[f64; MAX_LAYERS],
    potential_mm: &[f64; MAX_LAYERS],
    ep_demand_mm: f64,
) -> [f64; MAX_LAYERS] {
    let mut uptake = [0.0; MAX_LAYERS];
    if ep_demand_mm <= 0.0 {
        return uptake;
    }
    let total: f64 = potential_mm[..layers.n].iter().sum();
    let scale = if ep_demand_mm <= total {
        ep_demand_mm / total
    } else {
        1.0
    };
    for l in 0..layers.n.min(MAX_LAYERS) {
        if sw_start[l] > layers.ll[l] {
            let limit_mm = (available[l] - layers.ll[l]).max(0.0) * layers.thickness_cm[l] * 10.0;
            uptake[l] = (potential_mm[l] * scale).min(limit_mm);
        }
    }
    uptake
}

/// CERES-Maize water stress factors (MZ_CERES, from SWFACS): with demand EOP,
/// TURFAC = TRWUP / (RWUEP1 EOP) when below 1, SWFAC = TRWUP / EOP when below 1.
/// Both are 1 when there is no demand (EOP <= 0.001 mm).
pub fn water_stress(trwup_mm: f64, eop_mm: f64, rwuep1: f64) -> (f64, f64) {
    if eop_mm <= 0.001 {
        return (1.0, 1.0);
    }
    let ratio = trwup_mm / eop_mm;
    let turfac = if ratio < rwuep1 { ratio / rwuep1 } else { 1.0 };
    let swfac = if eop_mm >= trwup_mm { ratio } else { 1.0 };
    (swfac, turfac)
}
