//! Potential evapotranspiration and its partition (DSSAT-CSM SPAM with EVAPO R):
//! Priestley-Taylor EO after Ritchie (PETPT), potential soil evaporation under the canopy
//! (PSE), actual soil evaporation and the upward flow it drives by the Suleiman-Ritchie
//! method (DSSAT's default MESEV S, ESR_SoilEvap) or, as an option, Ritchie's two-stage
//! evaporation with unsaturated upward flow (MESEV R: SOILEV, UP_FLOW), potential transpiration
//! with the CO2 effect on stomata (TRANS/TRATIO), then root uptake and the day's integration.

use crate::root_water_uptake::{extract_water, potential_uptake, water_stress, RootParams};
use crate::simulation::MAX_LAYERS;
use crate::soil_constants::SoilConstants;
use crate::soil_layers::SoilLayers;
use crate::soil_water::{
    unsaturated_flow, EvaporationMethod, SoilSurface, SoilWater, AIR_DRY_FRACTION_OF_LL,
};
use cropcrl_weather::DailyWeather;

/// What the soil water balance needs to know of the crop canopy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Canopy {
    /// Leaf area index, m2/m2 (yesterday's, as DSSAT uses it).
    pub lai: f64,
    /// Canopy light extinction coefficient (ecotype KCAN).
    pub kcan: f64,
    /// Atmospheric CO2, ppm, for the stomatal effect on transpiration (330 = none).
    pub co2_ppm: f64,
}

/// CO2 concentration at which TRATIO is 1, ppm (DSSAT TRATIO reference).
pub const REFERENCE_CO2_PPM: f64 = 330.0;

impl Canopy {
    pub fn new(lai: f64, kcan: f64, co2_ppm: f64) -> Canopy {
        Canopy { lai, kcan, co2_ppm }
    }

    /// No crop: bare soil.
    pub fn bare() -> Canopy {
        Canopy {
            lai: 0.0,
            kcan: 0.85,
            co2_ppm: REFERENCE_CO2_PPM,
        }
    }

    /// Energy extinction coefficient for ET partition, CERES-Maize KEP = KCAN/(1-0.07)*(1-0.25)
    /// (MZ_PHENOL); DSSAT uses it for both transpiration (KTRANS) and soil evaporation (KSEVAP).
    pub fn kep(&self) -> f64 {
        self.kcan / (1.0 - 0.07) * (1.0 - 0.25)
    }
}

/// The water moved by evaporation, transpiration and upward flow on one day.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EtDay {
    /// Potential evapotranspiration, mm.
    pub eo_mm: f64,
    /// Potential soil evaporation under the canopy, mm.
    pub eos_mm: f64,
    /// Potential transpiration, mm.
    pub eop_mm: f64,
    /// Actual soil evaporation, mm.
    pub es_mm: f64,
    /// Actual plant transpiration (= total root uptake), mm.
    pub ep_mm: f64,
    /// Potential root water uptake of the profile (DSSAT TRWUP), mm.
    pub trwu_mm: f64,
    /// Water stress on photosynthesis, 1 = none (CERES SWFAC = TRWUP / EOP).
    pub swfac: f64,
    /// Water stress on expansion, 1 = none (CERES TURFAC, RWUEP1 = 1.5).
    pub turfac: f64,
    /// Water moving up from layer l+1 into l, mm.
    pub flux_up_mm: [f64; MAX_LAYERS],
    /// Root water uptake per layer, mm.
    pub uptake_mm: [f64; MAX_LAYERS],
    /// Soil evaporation drawn from each layer, mm.
    pub es_layer_mm: [f64; MAX_LAYERS],
}

impl SoilWater {
    /// Evaporation, upward flow, transpiration and root uptake of the day, then the day's
    /// integration of `sw`. Call after [`SoilWater::infiltrate_and_drain`] of the same day.
    pub fn evapotranspire(
        &mut self,
        layers: &SoilLayers,
        surface: &SoilSurface,
        weather: &DailyWeather,
        canopy: &Canopy,
        rlv_cm_cm3: &[f64; MAX_LAYERS],
    ) -> EtDay {
        let consts = SoilConstants::new(layers);
        self.evapotranspire_with(layers, &consts, surface, weather, canopy, rlv_cm_cm3)
    }

    /// [`SoilWater::evapotranspire`] with the layers' precomputed constants.
    pub fn evapotranspire_with(
        &mut self,
        layers: &SoilLayers,
        consts: &SoilConstants,
        surface: &SoilSurface,
        weather: &DailyWeather,
        canopy: &Canopy,
        rlv_cm_cm3: &[f64; MAX_LAYERS],
    ) -> EtDay {
        if !self.drained_today {
            self.sw_start = self.sw;
            self.winf_mm = 0.0;
        }
        let drain_delta = self.drain_delta();
        self.drained_today = false;
        let n = layers.n.min(MAX_LAYERS);
        // (`self.sw_start` is the start-of-day water throughout; read in place, not copied.)
        let lai = canopy.lai.max(0.0);
        let kep = canopy.kep();
        let params = RootParams::maize();

        let albedo = surface.wet_albedo(self.sw_start[0], layers.dul[0]);
        let eo_mm = priestley_taylor_eo_mm(
            albedo,
            weather.srad_mj_m2,
            weather.tmax_c,
            weather.tmin_c,
            lai,
        );
        let potential = if lai > 0.0 {
            potential_uptake(
                layers,
                &self.sw_start,
                rlv_cm_cm3,
                &mut self.saturated_days,
                &params,
            )
        } else {
            [0.0; MAX_LAYERS]
        };
        let trwup_mm: f64 = potential[..n].iter().sum();

        // PSE with KSEVAP = KEP: EOS = EO exp(-KEP LAI); TRANS intercepts the rest.
        let transmitted = (-kep * lai).exp();
        let eos_mm = (eo_mm * transmitted).max(0.0);
        let (es_layer_mm, upflow_delta, upflow_mm) =
            self.soil_evaporation(layers, consts, surface, eos_mm, &drain_delta);
        let es_mm: f64 = es_layer_mm[..n].iter().sum();

        let eop_mm = if lai > 1e-6 {
            let tavg_c = 0.5 * (weather.tmax_c + weather.tmin_c);
            let wind_km_d = weather.wind_km_d.filter(|w| *w > 0.0);
            let trat = transpiration_ratio(canopy.co2_ppm, tavg_c, wind_km_d, lai);
            potential_transpiration_at_mm(eo_mm, es_mm, transmitted, trat)
        } else {
            0.0
        };
        let ep_demand_mm = if lai > 1e-4 && eop_mm > 1e-4 {
            eop_mm.min(trwup_mm)
        } else {
            0.0
        };

        let mut available = [0.0; MAX_LAYERS];
        for l in 0..n {
            let dl_mm = layers.thickness_cm[l] * 10.0;
            available[l] = (self.sw_start[l] + drain_delta[l] + upflow_delta[l]
                - es_layer_mm[l] / dl_mm)
                .max(0.0);
        }
        let uptake_mm = extract_water(layers, &self.sw_start, &available, &potential, ep_demand_mm);
        let ep_mm: f64 = uptake_mm[..n].iter().sum();

        // Integration (WATBAL INTEGR): start-of-day water + drainage + evaporation + uptake;
        // the result is also the next start of day (layers below `n` are equal in both).
        for l in 0..n {
            let dl_mm = layers.thickness_cm[l] * 10.0;
            let sw = self.sw_start[l] + drain_delta[l] + upflow_delta[l]
                - es_layer_mm[l] / dl_mm
                - uptake_mm[l] / dl_mm;
            self.sw[l] = sw;
            self.sw_start[l] = sw;
        }

        let flux_up_mm = upflow_mm;
        self.es_cum_mm += es_mm;
        self.ep_cum_mm += ep_mm;
        let (swfac, turfac) = water_stress(trwup_mm, eop_mm, params.rwuep1);
        EtDay {
            eo_mm,
            eos_mm,
            eop_mm,
            es_mm,
            ep_mm,
            trwu_mm: trwup_mm,
            swfac,
            turfac,
            flux_up_mm,
            uptake_mm,
            es_layer_mm,
        }
    }

    /// Soil evaporation per layer (mm), the change from upward flow (cm3/cm3) and the upward
    /// flux into each layer from the one below (mm), by the chosen method.
    fn soil_evaporation(
        &mut self,
        layers: &SoilLayers,
        consts: &SoilConstants,
        surface: &SoilSurface,
        eos_mm: f64,
        drain_delta: &[f64; MAX_LAYERS],
    ) -> ([f64; MAX_LAYERS], [f64; MAX_LAYERS], [f64; MAX_LAYERS]) {
        let n = layers.n.min(MAX_LAYERS);
        if !self.stages_initialized {
            self.initialize_stages(layers, surface);
        }
        let sw0 = &self.sw_start;
        match self.evaporation_method {
            EvaporationMethod::SuleimanRitchie => {
                let es = if eos_mm > 1e-6 {
                    suleiman_ritchie_evaporation_with(layers, consts, sw0, drain_delta, eos_mm)
                } else {
                    [0.0; MAX_LAYERS]
                };
                let total: f64 = es[..n].iter().sum();
                self.record_stages(surface, total, eos_mm);
                // UPFLOW(L) of ESR_SoilEvap: the evaporative flux through the top of layer L,
                // the sum of the layer losses from L down (DSSAT 4.8 SPAM/ESR_SoilEvap.for);
                // NFLUX moves layer L's nitrate up with it.
                let mut flux_up = [0.0; MAX_LAYERS];
                let mut from_here_down = 0.0;
                for l in (0..n).rev() {
                    from_here_down += es[l];
                    flux_up[l] = from_here_down;
                }
                (es, [0.0; MAX_LAYERS], flux_up)
            }
            EvaporationMethod::RitchieTwoStage => {
                let mut after_drain = [0.0; MAX_LAYERS];
                for l in 0..n {
                    after_drain[l] = (sw0[l] + drain_delta[l]).max(0.0);
                }
                let (delta, flux_up) = unsaturated_flow(layers, sw0, &after_drain);
                let avail1 = (sw0[0] + drain_delta[0] + delta[0]).max(0.0);
                let mut es = [0.0; MAX_LAYERS];
                if eos_mm > 1e-6 {
                    es[0] = self.ritchie_two_stage_mm(layers, surface, eos_mm, avail1);
                }
                (es, delta, flux_up)
            }
        }
    }

    /// SOILEV seasonal initialization: stages from the initial deficit of the top layer.
    fn initialize_stages(&mut self, layers: &SoilLayers, surface: &SoilSurface) {
        self.stages_initialized = true;
        let u = surface.slu1_mm;
        let sw1 = self.sw_start[0];
        let relative = ((sw1 - layers.ll[0]) / (layers.dul[0] - layers.ll[0])).max(0.0);
        let deficit_mm = (layers.dul[0] - sw1) * layers.thickness_cm[0] * 10.0;
        (self.stage1_cum_mm, self.stage2_cum_mm, self.stage2_days) = if relative >= 1.0 {
            (0.0, 0.0, 0.0)
        } else if deficit_mm <= u {
            (deficit_mm, 0.0, 0.0)
        } else {
            let s2 = deficit_mm - u;
            (u, s2, (s2 / 3.5).powi(2))
        };
    }

    /// Ritchie's two-stage soil evaporation, mm (DSSAT SOILEV/ESUP, Ritchie 1972): stage 1 at
    /// the potential rate until SLU1 (U) mm have evaporated since wetting, then stage 2 with
    /// cumulative evaporation 3.5 sqrt(t) mm; infiltration refills the stage sums; limited by
    /// the water of the top layer above air dry (SWEF LL, SWEF = 0.9 - 0.00038 (DLAYR1 - 30)^2).
    fn ritchie_two_stage_mm(
        &mut self,
        layers: &SoilLayers,
        surface: &SoilSurface,
        eos_mm: f64,
        avail1: f64,
    ) -> f64 {
        let u = surface.slu1_mm;
        let winf = self.winf_mm;
        let (s1, s2, t) = (
            &mut self.stage1_cum_mm,
            &mut self.stage2_cum_mm,
            &mut self.stage2_days,
        );
        let stage1 = |s1: &mut f64, s2: &mut f64, t: &mut f64| -> f64 {
            *s1 += eos_mm;
            if *s1 > u {
                let es = eos_mm - 0.4 * (*s1 - u);
                *s2 = 0.6 * (*s1 - u);
                *t = (*s2 / 3.5).powi(2);
                *s1 = u;
                es
            } else {
                eos_mm
            }
        };
        let mut es;
        if *s1 >= u && winf >= *s2 {
            let winf_mod = winf - *s2;
            *s1 = if winf_mod > u { 0.0 } else { u - winf_mod };
            *s2 = 0.0;
            *t = 0.0;
            es = stage1(s1, s2, t);
        } else if *s1 >= u {
            *t += 1.0;
            es = 3.5 * t.sqrt() - *s2;
            if winf > 0.0 {
                let mut esx = 0.8 * winf;
                if esx <= es {
                    esx = es + winf;
                }
                es = esx.min(eos_mm);
            } else if es > eos_mm {
                es = eos_mm;
            }
            *s2 += es - winf;
            *t = (*s2 / 3.5).powi(2);
        } else if winf >= *s1 {
            *s1 = 0.0;
            es = stage1(s1, s2, t);
        } else {
            *s1 -= winf;
            es = stage1(s1, s2, t);
        }
        let dl_mm = layers.thickness_cm[0] * 10.0;
        let swef = 0.9 - 0.00038 * (layers.thickness_cm[0] - 30.0).powi(2);
        let awev1 = ((self.sw_start[0] - layers.ll[0] * swef) * dl_mm).max(0.0);
        let (s1, s2, t) = (
            &mut self.stage1_cum_mm,
            &mut self.stage2_cum_mm,
            &mut self.stage2_days,
        );
        if awev1 < es {
            if *s1 >= u && *s2 > es {
                *s2 = *s2 - es + awev1;
                *t = (*s2 / 3.5).powi(2);
            } else if *s1 >= u && *s2 < es && *s2 > 0.0 {
                *s1 -= es - *s2;
                *s2 = (*s1 + awev1 - u).max(0.0);
                *s1 = (*s1 + awev1).min(u);
                *t = (*s2 / 3.5).powi(2);
            } else {
                *s1 = *s1 - es + awev1;
            }
            es = awev1;
        }
        let swmin = (avail1 - swef * layers.ll[0]).max(0.0);
        es.min(swmin * dl_mm).max(0.0)
    }

    /// Stage bookkeeping for the Suleiman-Ritchie method (diagnostic): infiltration restarts
    /// stage 1; a day at the potential rate within SLU1 mm is stage 1, any other is stage 2.
    fn record_stages(&mut self, surface: &SoilSurface, es_mm: f64, eos_mm: f64) {
        if self.winf_mm > 0.0 {
            self.stage1_cum_mm = (self.stage1_cum_mm - self.winf_mm).max(0.0);
            self.stage2_cum_mm = 0.0;
            self.stage2_days = 0.0;
            self.winf_mm = 0.0;
        }
        let at_potential = eos_mm > 0.0 && es_mm >= eos_mm - 1e-9;
        if at_potential && self.stage1_cum_mm + es_mm <= surface.slu1_mm {
            self.stage1_cum_mm += es_mm;
        } else {
            self.stage1_cum_mm = self.stage1_cum_mm.max(surface.slu1_mm);
            self.stage2_cum_mm += es_mm;
            self.stage2_days += 1.0;
        }
    }
}

/// Priestley-Taylor potential ET, mm/day (Ritchie's form, DSSAT PETPT): albedo of soil and
/// crop 0.23 - (0.23 - soil) exp(-0.75 LAI); EEQ = SRAD 23.923 (2.04e-4 - 1.83e-4 albedo)
/// (0.6 TMAX + 0.4 TMIN + 29); EO = 1.1 EEQ, raised above TMAX 35 °C, lowered below 5 °C.
pub fn priestley_taylor_eo_mm(
    soil_albedo: f64,
    srad_mj_m2: f64,
    tmax_c: f64,
    tmin_c: f64,
    lai: f64,
) -> f64 {
    let td = 0.60 * tmax_c + 0.40 * tmin_c;
    let albedo = if lai <= 0.0 {
        soil_albedo
    } else {
        0.23 - (0.23 - soil_albedo) * (-0.75 * lai).exp()
    };
    let slang = srad_mj_m2 * 23.923;
    let eeq = slang * (2.04e-4 - 1.83e-4 * albedo) * (td + 29.0);
    let eo = if tmax_c > 35.0 {
        eeq * ((tmax_c - 35.0) * 0.05 + 1.1)
    } else if tmax_c < 5.0 {
        eeq * 0.01 * (0.18 * (tmax_c + 20.0)).exp()
    } else {
        eeq * 1.1
    };
    eo.max(0.0001)
}

/// Soil evaporation by layer, mm, Suleiman & Ritchie (2003), Ritchie et al. (2009) as in DSSAT
/// ESR_SoilEvap: each layer loses (SW - SW_airdry) * C(depth) where the coefficient depends on
/// whether the profile is wet (a layer in the top 100 cm above DUL), intermediate (wet but a
/// dry top layer) or dry; the sum is capped by the potential `eos_mm`.
pub fn suleiman_ritchie_evaporation(
    layers: &SoilLayers,
    sw: &[f64; MAX_LAYERS],
    drain_delta: &[f64; MAX_LAYERS],
    eos_mm: f64,
) -> [f64; MAX_LAYERS] {
    let consts = SoilConstants::new(layers);
    suleiman_ritchie_evaporation_with(layers, &consts, sw, drain_delta, eos_mm)
}

/// [`suleiman_ritchie_evaporation`] with the depth coefficients precomputed in `consts`.
pub fn suleiman_ritchie_evaporation_with(
    layers: &SoilLayers,
    consts: &SoilConstants,
    sw: &[f64; MAX_LAYERS],
    drain_delta: &[f64; MAX_LAYERS],
    eos_mm: f64,
) -> [f64; MAX_LAYERS] {
    let n = layers.n.min(MAX_LAYERS);
    let mut sw_now = [0.0; MAX_LAYERS];
    let mid_cm = &consts.mid_cm;
    let mut wet = false;
    for l in 0..n {
        // Pseudo-integration: half of a gain from rain, all of a loss to drainage.
        sw_now[l] = if drain_delta[l] > 0.0 {
            sw[l] + 0.5 * drain_delta[l]
        } else {
            sw[l] + drain_delta[l]
        };
        if mid_cm[l] < 100.0 && sw_now[l] > layers.dul[l] {
            wet = true;
        }
    }
    let intermediate = wet && sw_now[0] < consts.esr_threshold;

    let mut es = [0.0; MAX_LAYERS];
    let mut total = 0.0;
    for l in 0..n {
        let coef = if intermediate {
            0.011
        } else if wet {
            consts.esr_wet_coef[l]
        } else {
            consts.esr_dry_coef[l]
        };
        let air_dry = AIR_DRY_FRACTION_OF_LL * layers.ll[l];
        let mut loss = (sw_now[l] - air_dry) * coef;
        let available = sw[l] + drain_delta[l] - air_dry;
        loss = loss.min(available).max(0.0);
        es[l] = loss * layers.thickness_cm[l] * 10.0;
        total += es[l];
    }
    if total > eos_mm && total > 0.0 {
        let factor = eos_mm / total;
        for v in es[..n].iter_mut() {
            *v *= factor;
        }
    }
    es
}

/// Potential transpiration, mm (DSSAT TRANS): EO (1 - exp(-KEP LAI)) times the CO2 ratio
/// TRATIO, no more than EO less the CO2 reduction and the day's soil evaporation.
pub fn potential_transpiration_mm(
    eo_mm: f64,
    es_mm: f64,
    lai: f64,
    kep: f64,
    co2_ppm: f64,
    tavg_c: f64,
    wind_km_d: Option<f64>,
) -> f64 {
    let trat = transpiration_ratio(co2_ppm, tavg_c, wind_km_d, lai);
    potential_transpiration_at_mm(eo_mm, es_mm, (-kep * lai).exp(), trat)
}

/// [`potential_transpiration_mm`] from the canopy's transmitted share of energy
/// `exp(-KEP LAI)` and the CO2 ratio `trat`, both already computed.
pub fn potential_transpiration_at_mm(eo_mm: f64, es_mm: f64, transmitted: f64, trat: f64) -> f64 {
    let intercepted = eo_mm * (1.0 - transmitted);
    let reduction = intercepted * (1.0 - trat);
    let eop = intercepted * trat;
    eop.min(eo_mm - reduction - es_mm).max(0.0)
}

/// Relative transpiration at `co2_ppm` vs 330 ppm for a C4 crop (DSSAT TRATIO, J.W. Jones;
/// Allen 1986 leaf resistance for corn, FAO-56 canopy and aerodynamic resistances).
/// `wind_km_d` is the 2 m wind run; DSSAT's 86.4 km/d (1 m/s) is used when it is missing.
pub fn transpiration_ratio(co2_ppm: f64, tavg_c: f64, wind_km_d: Option<f64>, lai: f64) -> f64 {
    if lai < 0.01 {
        return 1.0;
    }
    let uavg_m_s = wind_km_d.unwrap_or(86.4) / 86.4;
    let rb = 10.0;
    let leaf_resistance = |c: f64| 1.0 / (0.0328 - 5.49e-5 * c + 2.96e-8 * c * c) + rb;
    let rl = leaf_resistance(REFERENCE_CO2_PPM) / (0.5 * 2.88);
    let rlc = leaf_resistance(co2_ppm) / (0.5 * 2.88);
    let ra = 208.0 / uavg_m_s;
    let delta = vapour_pressure_slope_pa_k(tavg_c) / 100.0;
    let lhv = 2500.9 - 2.345 * tavg_c;
    let gamma = 1013.0 * 1.005 / (lhv * 0.622);
    (delta + gamma * (1.0 + rl / ra)) / (delta + gamma * (1.0 + rlc / ra))
}

/// Slope of the saturated vapour pressure curve, Pa/K (DSSAT HMET VPSLOP).
fn vapour_pressure_slope_pa_k(t_c: f64) -> f64 {
    let esat_pa = 610.78 * (17.269 * t_c / (t_c + 237.30)).exp();
    18.0 * (2501.0 - 2.373 * t_c) * esat_pa / (8.314 * (t_c + 273.0).powi(2))
}
