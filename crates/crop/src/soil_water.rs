//! Ritchie-type soil water balance (DSSAT-CSM WATBAL, "tipping bucket"): SCS curve-number
//! runoff, infiltration cascade and saturated drainage with the profile drainage constant SLDR,
//! and the mapping of initial conditions onto the computational layers.
//!
//! The day is split in two calls, as in DSSAT (WATBAL rate, then SPAM rate, then integration):
//! [`SoilWater::infiltrate_and_drain`] moves rain and drainage water and applies it to `sw`;
//! [`SoilWater::evapotranspire`] (evapotranspiration.rs) then computes soil evaporation,
//! upward flow and root uptake from the start-of-day water plus the drainage change, and
//! applies them. Evaporation, upward flow and uptake use start-of-day water as DSSAT does.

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
    /// Surface parameters with DSSAT's substitutions for missing or out-of-range values
    /// (SOILDYN: SALB 0.15, CN clamped to 25..98 (80 if missing), U 6 mm, SWCON 0.25).
    pub fn from_profile(profile: &SoilProfile) -> SoilSurface {
        let albedo = if profile.albedo < 1e-4 {
            0.15
        } else {
            profile.albedo
        };
        let runoff_curve = if profile.runoff_curve <= 0.0 {
            80.0
        } else {
            profile.runoff_curve.clamp(25.0, 98.0)
        };
        let slu1_mm = if profile.slu1_mm < 1e-4 {
            6.0
        } else {
            profile.slu1_mm
        };
        let drainage_rate = if profile.drainage_rate < 1e-4 {
            0.25
        } else {
            profile.drainage_rate
        };
        SoilSurface {
            albedo,
            slu1_mm,
            drainage_rate,
            runoff_curve,
        }
    }

    /// Bare-soil albedo corrected for the wetness of the top layer (DSSAT SOILDYN ALBEDO_avg:
    /// SWALB = SALB * (1 - 0.45 * FF), FF = (SW1 - 0.03) / (DUL1 - 0.03) limited to 0..2).
    /// This is DSSAT's MSALB without mulch, used by Priestley-Taylor and soil temperature.
    pub fn wet_albedo(&self, sw1: f64, dul1: f64) -> f64 {
        wet_soil_albedo(self.albedo, sw1, dul1)
    }
}

/// Water moved by rain, irrigation and drainage on one day.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaterFluxes {
    pub runoff_mm: f64,
    /// Water that entered the soil (rain plus effective irrigation, less runoff), mm.
    pub infiltration_mm: f64,
    /// Effective irrigation of the day (part of `infiltration_mm + runoff_mm`), mm.
    pub irrigation_mm: f64,
    /// Drainage out of the bottom of the profile, mm.
    pub drainage_mm: f64,
    /// Water leaving layer l downward, mm (the last layer's value is the drainage).
    pub flux_down_mm: [f64; MAX_LAYERS],
}

/// How soil evaporation and upward flow are computed (DSSAT FileX `MESEV`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EvaporationMethod {
    /// `S`: Suleiman-Ritchie (ESR_SoilEvap), evaporation drawn from every layer with
    /// depth-dependent coefficients; it also provides the upward flow. The reference runs use it.
    #[default]
    SuleimanRitchie,
    /// `R`: Ritchie's two-stage evaporation from the top layer (SOILEV: stage 1 at the potential
    /// rate until SLU1 mm, then 3.5 sqrt(t) mm in stage 2) with unsaturated upward flow (UP_FLOW).
    RitchieTwoStage,
}

/// Soil water state: per-layer water content, the day's pending change, season totals.
///
/// With [`EvaporationMethod::RitchieTwoStage`] `stage1_cum_mm`/`stage2_cum_mm`/`stage2_days`
/// are SOILEV's state (SUMES1, SUMES2, T). The Suleiman-Ritchie method keeps no stage memory;
/// there they record the same bookkeeping of the evaporation that happened, for diagnostics.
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
    /// Effective irrigation (the water that reached the soil), mm.
    pub irrigation_cum_mm: f64,
    pub runoff_cum_mm: f64,
    pub drainage_cum_mm: f64,
    pub es_cum_mm: f64,
    pub ep_cum_mm: f64,
    /// Snow pack, mm of water (DSSAT SNOWFALL).
    pub snow_mm: f64,
    /// Evaporation method (default: DSSAT's `MESEV S`).
    pub evaporation_method: EvaporationMethod,
    /// Water that entered the surface today (rain less SCS runoff, DSSAT WINF), mm.
    pub(crate) winf_mm: f64,
    /// Whether the evaporation stages have been set from the initial water (SOILEV init).
    pub(crate) stages_initialized: bool,
    /// Soil water at the start of the day (before today's drainage), cm3/cm3. Between
    /// `infiltrate_and_drain` and `evapotranspire`, `sw - sw_start` is the day's change from
    /// infiltration and drainage (DSSAT SWDELTS); otherwise `sw_start == sw`.
    pub(crate) sw_start: [f64; MAX_LAYERS],
    /// True between `infiltrate_and_drain` and `evapotranspire` of the same day.
    pub(crate) drained_today: bool,
    /// Days each layer has been near saturation (ROOTWU TSS).
    pub(crate) saturated_days: [u16; MAX_LAYERS],
}

impl SoilWater {
    /// Start from `initial_sw` (cm3/cm3). As DSSAT's IPWBAL, water below the lower limit is
    /// raised to it, except in the top layer, which may be as dry as air dry (0.3 * LL).
    pub fn new(layers: &SoilLayers, initial_sw: &[f64; MAX_LAYERS]) -> SoilWater {
        let mut sw = [0.0; MAX_LAYERS];
        for l in 0..layers.n.min(MAX_LAYERS) {
            let floor = if l == 0 {
                AIR_DRY_FRACTION_OF_LL * layers.ll[0]
            } else {
                layers.ll[l]
            };
            sw[l] = if initial_sw[l] < layers.ll[l] {
                initial_sw[l].max(floor)
            } else {
                initial_sw[l]
            };
        }
        SoilWater {
            sw,
            stage1_cum_mm: 0.0,
            stage2_cum_mm: 0.0,
            stage2_days: 0.0,
            rain_cum_mm: 0.0,
            irrigation_cum_mm: 0.0,
            runoff_cum_mm: 0.0,
            drainage_cum_mm: 0.0,
            es_cum_mm: 0.0,
            ep_cum_mm: 0.0,
            snow_mm: 0.0,
            evaporation_method: EvaporationMethod::default(),
            winf_mm: 0.0,
            stages_initialized: false,
            sw_start: sw,
            drained_today: false,
            saturated_days: [0; MAX_LAYERS],
        }
    }

    /// The same state with another evaporation method.
    pub fn with_evaporation_method(mut self, method: EvaporationMethod) -> SoilWater {
        self.evaporation_method = method;
        self
    }

    /// Snow accumulation and melt (DSSAT SNOWFALL): on days with TMAX <= 1 °C the rain is
    /// stored as snow; on warmer days up to TMAX + 0.4 * rain mm melts. Returns the water
    /// reaching the soil surface today, mm; pass it to [`SoilWater::infiltrate_and_drain`].
    pub fn snowfall(&mut self, tmax_c: f64, rain_mm: f64) -> f64 {
        if tmax_c <= 1.0 {
            self.snow_mm += rain_mm;
            0.0
        } else {
            let melt = (tmax_c + rain_mm * 0.4).min(self.snow_mm);
            self.snow_mm -= melt;
            if self.snow_mm < 0.001 {
                // DSSAT drops a trace of snow; keep the water in the day's input instead.
                let trace = self.snow_mm;
                self.snow_mm = 0.0;
                return rain_mm + melt + trace;
            }
            rain_mm + melt
        }
    }

    /// One day of runoff, infiltration and drainage for `rain_mm` of water reaching the surface
    /// (rain plus snowmelt), without irrigation. Applies the change to `sw`.
    /// `cover_lai` is accepted for canopy effects on runoff; DSSAT's SCS method (RNOFF) has
    /// none without mulch, so it does not change the result.
    pub fn infiltrate_and_drain(
        &mut self,
        layers: &SoilLayers,
        surface: &SoilSurface,
        rain_mm: f64,
        cover_lai: f64,
    ) -> WaterFluxes {
        self.infiltrate_and_drain_irrigated(layers, surface, rain_mm, 0.0, cover_lai)
    }

    /// [`SoilWater::infiltrate_and_drain`] with `irrigation_mm` of effective irrigation: as in
    /// DSSAT WATBAL, the curve-number runoff is that of the rain alone and the irrigation joins
    /// the infiltrating water after it (WINF = rain - runoff + IRRAMT); water the profile
    /// cannot take (INFIL's excess) is runoff whatever its origin.
    pub fn infiltrate_and_drain_irrigated(
        &mut self,
        layers: &SoilLayers,
        surface: &SoilSurface,
        rain_mm: f64,
        irrigation_mm: f64,
        cover_lai: f64,
    ) -> WaterFluxes {
        let _ = cover_lai;
        let rain_mm = rain_mm.max(0.0);
        let irrigation_mm = irrigation_mm.max(0.0);
        self.sw_start = self.sw;
        let mut runoff_mm = scs_runoff_mm(layers, &self.sw, surface.runoff_curve, rain_mm);
        let water_in_mm = rain_mm + irrigation_mm;
        self.winf_mm = rain_mm - runoff_mm + irrigation_mm;
        let infiltration_cm = self.winf_mm * 0.1;
        let mut drn_cm = [0.0; MAX_LAYERS];
        if infiltration_cm > 0.0001 {
            let excess_cm = infiltrate(
                layers,
                surface.drainage_rate,
                infiltration_cm,
                &mut self.sw,
                &mut drn_cm,
            );
            runoff_mm += excess_cm * 10.0;
        } else {
            saturated_flow(layers, surface.drainage_rate, &mut self.sw, &mut drn_cm);
        }
        let n = layers.n.min(MAX_LAYERS);
        let mut flux_down_mm = [0.0; MAX_LAYERS];
        for l in 0..n {
            flux_down_mm[l] = drn_cm[l] * 10.0;
        }
        self.drained_today = true;
        let drainage_mm = flux_down_mm[n - 1];
        self.rain_cum_mm += rain_mm;
        self.irrigation_cum_mm += irrigation_mm;
        self.runoff_cum_mm += runoff_mm;
        self.drainage_cum_mm += drainage_mm;
        WaterFluxes {
            runoff_mm,
            infiltration_mm: water_in_mm - runoff_mm,
            irrigation_mm,
            drainage_mm,
            flux_down_mm,
        }
    }

    /// Today's change of each layer from infiltration and drainage (DSSAT SWDELTS), cm3/cm3:
    /// `sw - sw_start` (all 0 outside `infiltrate_and_drain`..`evapotranspire`).
    pub(crate) fn drain_delta(&self) -> [f64; MAX_LAYERS] {
        let mut delta = [0.0; MAX_LAYERS];
        for (d, (&now, &start)) in delta.iter_mut().zip(self.sw.iter().zip(&self.sw_start)) {
            *d = now - start;
        }
        delta
    }

    /// Profile water, mm.
    pub fn total_mm(&self, layers: &SoilLayers) -> f64 {
        (0..layers.n)
            .map(|l| self.sw[l] * layers.thickness_cm[l] * 10.0)
            .sum()
    }

    /// Plant-extractable water above the lower limit, mm (DSSAT SWXD-like, floored at 0).
    pub fn extractable_mm(&self, layers: &SoilLayers) -> f64 {
        (0..layers.n)
            .map(|l| (self.sw[l] - layers.ll[l]).max(0.0) * layers.thickness_cm[l] * 10.0)
            .sum()
    }
}

/// DSSAT's MSALB without mulch: SALB (1 - 0.45 FF), FF = (SW1 - 0.03)/(DUL1 - 0.03) in 0..2.
pub(crate) fn wet_soil_albedo(salb: f64, sw1: f64, dul1: f64) -> f64 {
    let ff = ((sw1 - 0.03) / (dul1 - 0.03)).clamp(0.0, 2.0);
    salb * (1.0 - 0.45 * ff)
}

/// Air-dry water content as a fraction of the lower limit (Ritchie, DSSAT SWAD = 0.30 * LL).
pub(crate) const AIR_DRY_FRACTION_OF_LL: f64 = 0.30;

/// SCS curve-number runoff, mm (Williams-SCS as in DSSAT RNOFF, J.T. Ritchie): storage
/// SMX = 254 (100/CN - 1); the initial abstraction ratio depends on the wetness of the two top
/// layers, SWABI = 0.15 [(SAT1-SW1)/(SAT1-0.5 LL1) + (SAT2-SW2)/(SAT2-0.5 LL2)];
/// runoff = (P - SWABI SMX)^2 / (P + (1 - SWABI) SMX) when P > SWABI SMX.
pub fn scs_runoff_mm(
    layers: &SoilLayers,
    sw: &[f64; MAX_LAYERS],
    curve_number: f64,
    water_mm: f64,
) -> f64 {
    if water_mm <= 0.001 {
        return 0.0;
    }
    let smx_mm = 254.0 * (100.0 / curve_number - 1.0);
    let top2 = layers.n.min(2);
    let abstraction: f64 = (0..top2)
        .map(|l| (layers.sat[l] - sw[l]) / (layers.sat[l] - layers.ll[l] * 0.5))
        .sum::<f64>()
        * 0.15;
    let abstraction = abstraction.max(0.0);
    let pb = water_mm - abstraction * smx_mm;
    if pb > 0.0 {
        pb * pb / (water_mm + (1.0 - abstraction) * smx_mm)
    } else {
        0.0
    }
}

/// Saturated hydraulic conductivity limit on a layer's flux, cm/day (none when KSAT missing).
fn ksat_limit_cm_d(layers: &SoilLayers, l: usize) -> Option<f64> {
    let k = layers.ksat_cm_h[l];
    (k > 0.0).then_some(k * 24.0)
}

/// Infiltration of `inflow_cm` on a wet day (DSSAT INFIL, Ritchie): each layer fills to
/// saturation, passes the rest down plus its own drainage SWCON (SAT-DUL) dlayr (0.9 SWCON in
/// the top layer), limited by KSAT; water that cannot enter backs up into the layers above.
/// Updates `sw` and `drn_cm` (flux out of each layer, cm); returns the excess that cannot
/// enter the soil (cm), which DSSAT adds to runoff.
fn infiltrate(
    layers: &SoilLayers,
    swcon: f64,
    inflow_cm: f64,
    sw: &mut [f64; MAX_LAYERS],
    drn_cm: &mut [f64; MAX_LAYERS],
) -> f64 {
    let mut pinf = inflow_cm;
    let mut excess_cm = 0.0;
    for l in 0..layers.n.min(MAX_LAYERS) {
        let dlayr = layers.thickness_cm[l];
        let top_factor = if l == 0 { 0.9 } else { 1.0 };
        let hold = (layers.sat[l] - sw[l]) * dlayr;
        if pinf > 1e-4 && pinf > hold {
            let drcm = top_factor * swcon * (layers.sat[l] - layers.dul[l]) * dlayr;
            drn_cm[l] = pinf - hold + drcm;
            if let Some(kmax) = ksat_limit_cm_d(layers, l) {
                drn_cm[l] = drn_cm[l].min(kmax);
            }
            sw[l] += (pinf - drn_cm[l]) / dlayr;
            if sw[l] > layers.sat[l] {
                let mut back_cm = (sw[l] - layers.sat[l]) * dlayr;
                sw[l] = layers.sat[l];
                if l == 0 {
                    excess_cm += back_cm;
                }
                // Water backs up into the layers above.
                for lk in (0..l).rev() {
                    if back_cm < 1e-4 {
                        break;
                    }
                    let room = ((layers.sat[lk] - sw[lk]) * layers.thickness_cm[lk]).min(back_cm);
                    sw[lk] += room / layers.thickness_cm[lk];
                    drn_cm[lk] = (drn_cm[lk] - back_cm).max(0.0);
                    back_cm -= room;
                    if lk == 0 && back_cm > 0.0 {
                        excess_cm += back_cm;
                    }
                }
            }
            pinf = drn_cm[l];
        } else {
            sw[l] += pinf / dlayr;
            if sw[l] >= layers.dul[l] + 0.003 {
                let mut drcm = top_factor * (sw[l] - layers.dul[l]) * swcon * dlayr;
                if let Some(kmax) = ksat_limit_cm_d(layers, l) {
                    drcm = drcm.min(kmax);
                }
                drn_cm[l] = drcm;
                sw[l] -= drcm / dlayr;
                pinf = drcm;
            } else {
                drn_cm[l] = 0.0;
                pinf = 0.0;
            }
        }
    }
    excess_cm
}

/// Drainage on a day without rain (DSSAT SATFLO, Ritchie): each layer above DUL + 0.003
/// drains SWCON (SW - DUL) dlayr; the flux is passed down, absorbed by layers below DUL and
/// limited by KSAT; a layer that would exceed saturation holds water back in the one above.
fn saturated_flow(
    layers: &SoilLayers,
    swcon: f64,
    sw: &mut [f64; MAX_LAYERS],
    drn_cm: &mut [f64; MAX_LAYERS],
) {
    let n = layers.n.min(MAX_LAYERS);
    // Without a layer to drain (none at DUL + 0.003 or wetter, none above saturation) every
    // flux below is 0 and the water unchanged: most dry days.
    if (0..n).all(|l| sw[l] < layers.dul[l] + 0.003 && sw[l] <= layers.sat[l]) {
        return;
    }
    for l in 0..n {
        let dlayr = layers.thickness_cm[l];
        let drmx = if sw[l] >= layers.dul[l] + 0.003 {
            ((sw[l] - layers.dul[l]) * swcon * dlayr).max(0.0)
        } else {
            0.0
        };
        drn_cm[l] = if l == 0 {
            drmx
        } else {
            let hold = if sw[l] < layers.dul[l] {
                (layers.dul[l] - sw[l]) * dlayr
            } else {
                0.0
            };
            (drn_cm[l - 1] + drmx - hold).max(0.0)
        };
        if let Some(kmax) = ksat_limit_cm_d(layers, l) {
            drn_cm[l] = drn_cm[l].min(kmax);
        }
    }
    for l in (1..n).rev() {
        let dlayr = layers.thickness_cm[l];
        let old = sw[l];
        sw[l] += (drn_cm[l - 1] - drn_cm[l]) / dlayr;
        if sw[l] > layers.sat[l] {
            drn_cm[l - 1] = ((layers.sat[l] - old) * dlayr + drn_cm[l]).max(0.0);
            sw[l] = layers.sat[l];
        }
    }
    sw[0] -= drn_cm[0] / layers.thickness_cm[0];
}

/// Unsaturated flow between neighbouring layers (DSSAT UP_FLOW, J.T. Ritchie), used with
/// Ritchie's two-stage evaporation: a diffusivity 0.88 exp(35.4 * mean extractable water / 2)
/// (at most 100 cm2/d) times the gradient of relative extractable water. Positive flux moves
/// water up from layer l+1 into l; it never fills a layer beyond DUL nor beyond saturation with
/// the day's drainage, nor takes a layer below LL. `sw` is start-of-day water, `available` the
/// water after drainage. Returns the change of each layer (cm3/cm3) and the fluxes (mm).
pub fn unsaturated_flow(
    layers: &SoilLayers,
    sw: &[f64; MAX_LAYERS],
    available: &[f64; MAX_LAYERS],
) -> ([f64; MAX_LAYERS], [f64; MAX_LAYERS]) {
    let n = layers.n.min(MAX_LAYERS);
    let dl = &layers.thickness_cm;
    let mut swtemp = *sw;
    let mut sw_inf = *available;
    let mut avail = [0.0; MAX_LAYERS];
    let mut esw = [0.0; MAX_LAYERS];
    for l in 0..n {
        avail[l] = (available[l] - layers.ll[l]).max(0.0);
        esw[l] = layers.dul[l] - layers.ll[l];
    }
    let mut flow_cm = [0.0; MAX_LAYERS];
    let first = if dl[0] >= 5.0 { 0 } else { 1 };
    for l in first..n.saturating_sub(1) {
        let m = l + 1;
        let old = swtemp[l];
        let thet1 = (swtemp[l] - layers.ll[l]).min(esw[l]).max(0.0);
        let thet2 = (swtemp[m] - layers.ll[m]).min(esw[m]).max(0.0);
        let dbar = (0.88
            * (35.4 * ((thet1 * dl[l] + thet2 * dl[m]) / (dl[l] + dl[m])) * 0.5).exp())
        .min(100.0);
        let grad =
            (thet2 / esw[m] - thet1 / esw[l]) * (esw[m] * dl[m] + esw[l] * dl[l]) / (dl[m] + dl[l]);
        let mut flow = dbar * grad / ((dl[l] + dl[m]) * 0.5);
        if flow > 0.0 {
            if swtemp[l] <= layers.dul[l] {
                swtemp[l] += flow / dl[l];
                sw_inf[l] += flow / dl[l];
                if swtemp[l] > layers.dul[l] || sw_inf[l] > layers.sat[l] {
                    let fix = ((swtemp[l] - layers.dul[l]) * dl[l])
                        .max((sw_inf[l] - layers.sat[l]) * dl[l])
                        .max(0.0)
                        .min(flow);
                    flow -= fix;
                    swtemp[l] = old + flow / dl[l];
                }
            } else {
                flow = 0.0;
            }
            if flow / dl[m] > avail[m] {
                flow = avail[m] * dl[m];
                swtemp[l] = old + flow / dl[l];
            }
            swtemp[m] -= flow / dl[m];
        } else if flow < 0.0 {
            if swtemp[l] >= layers.ll[l] {
                if (flow / dl[l]).abs() > avail[l] {
                    flow = -avail[l] * dl[l];
                }
                swtemp[l] += flow / dl[l];
                swtemp[m] -= flow / dl[m];
                sw_inf[m] -= flow / dl[m];
                if sw_inf[m] > layers.sat[m] {
                    let fix = flow.abs().min((sw_inf[m] - layers.sat[m]) * dl[m]);
                    flow += fix;
                    swtemp[l] = old + flow / dl[l];
                    swtemp[m] -= fix / dl[m];
                }
            } else {
                flow = 0.0;
            }
        }
        flow_cm[l] = flow;
    }
    let mut delta = [0.0; MAX_LAYERS];
    let mut flux_mm = [0.0; MAX_LAYERS];
    for l in 0..n {
        delta[l] = swtemp[l] - sw[l];
        flux_mm[l] = flow_cm[l] * 10.0;
    }
    (delta, flux_mm)
}

/// Map the initial-condition table onto the computational layers (sw, NH4 ppm, NO3 ppm).
///
/// Each computational layer gets the depth-weighted mean of the table layers it overlaps
/// (DSSAT LMATCH); below the deepest table layer the last value continues.
/// An empty table gives all zeros.
pub fn initial_layer_values(
    layers: &SoilLayers,
    initial: &[InitialLayer],
) -> ([f64; MAX_LAYERS], [f64; MAX_LAYERS], [f64; MAX_LAYERS]) {
    let mut sw = [0.0; MAX_LAYERS];
    let mut nh4 = [0.0; MAX_LAYERS];
    let mut no3 = [0.0; MAX_LAYERS];
    let Some(last) = initial.last() else {
        return (sw, nh4, no3);
    };
    for l in 0..layers.n.min(MAX_LAYERS) {
        let (top, bottom) = (layers.top_cm[l], layers.bottom_cm[l]);
        let mut acc = [0.0; 3];
        let mut covered = 0.0;
        let mut table_top = 0.0;
        for row in initial {
            let overlap = (bottom.min(row.bottom_cm) - top.max(table_top)).max(0.0);
            acc[0] += overlap * row.sw;
            acc[1] += overlap * row.nh4_ppm;
            acc[2] += overlap * row.no3_ppm;
            covered += overlap;
            table_top = row.bottom_cm;
        }
        // Depth below the table takes the deepest row's values.
        let below = (bottom - top.max(table_top)).max(0.0);
        acc[0] += below * last.sw;
        acc[1] += below * last.nh4_ppm;
        acc[2] += below * last.no3_ppm;
        covered += below;
        if covered > 0.0 {
            sw[l] = acc[0] / covered;
            nh4[l] = acc[1] / covered;
            no3[l] = acc[2] / covered;
        }
    }
    (sw, nh4, no3)
}
