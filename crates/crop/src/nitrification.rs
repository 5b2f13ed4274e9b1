//! Nitrification of ammonium to nitrate.
//!
//! DSSAT-CSM `SoilNi.for` (since 2002, after Gilmour 1984): a first-order rate on the layer's
//! ammonium at the start of the day, `NFAC = TFACTOR * WF2 * PHFACT` (the flood lag TLAG is 1
//! on upland soils), with
//! - temperature `TFACTOR = exp(-6572 / (ST + 273) + 21.4)`,
//! - water from the water-filled fraction of saturation `WFPL = SW / SAT`: above DUL
//!   `WF2 = 2.55 - 2.5 WFPL`, else `3.15 WFPL - 0.1` below `WFPL` 0.4 and 1 above,
//! - pH `PHFACT = min(1, 0.33 pH - 1.36)`,
//!   all limited to 0-1.

/// Fraction of the layer's ammonium nitrified in one day, 0-1.
pub fn nitrification_fraction(st_c: f64, sw: f64, dul: f64, sat: f64, ph: f64) -> f64 {
    nitrification_fraction_with(st_c, sw, dul, sat, (0.33 * ph - 1.36).min(1.0))
}

/// [`nitrification_fraction`] with the pH factor precomputed (`min(1, 0.33 pH - 1.36)`).
pub fn nitrification_fraction_with(st_c: f64, sw: f64, dul: f64, sat: f64, ph_factor: f64) -> f64 {
    let t_factor = (-6572.0 / (st_c + 273.0) + 21.4).exp();
    let wfpl = sw / sat;
    let w_factor = if sw > dul {
        -2.5 * wfpl + 2.55
    } else if wfpl > 0.4 {
        1.0
    } else {
        3.15 * wfpl - 0.1
    }
    .clamp(0.0, 1.0);
    (t_factor * w_factor * ph_factor).clamp(0.0, 1.0)
}

/// Fraction of nitrified N emitted as N2O (SoilNi `pN2Onitrif`, DayCent calibration).
const N2O_FRACTION_OF_NITRIFICATION: f64 = 0.001;

/// N2O and NO emitted during nitrification of `nitrified_kg_ha`, kg N/ha (DSSAT-CSM SoilNi, after
/// DayCent, Parton et al. 2001): N2O is 0.1 % of the nitrified N; NO is N2O times the NO:N2O
/// ratio `0.5 * (8 + 18 atan(0.75 pi (10 D - 1.86)) / pi)` of the relative gas diffusivity D,
/// times the rain pulse multiplier; both limited to the nitrified N.
pub fn nitrification_gas_kg_ha(
    nitrified_kg_ha: f64,
    rel_diffusivity: f64,
    rain_pulse: f64,
) -> (f64, f64) {
    if nitrified_kg_ha <= 1e-6 {
        return (0.0, 0.0);
    }
    nitrification_gas_at_ratio_kg_ha(nitrified_kg_ha, no_n2o_ratio(rel_diffusivity), rain_pulse)
}

/// [`nitrification_gas_kg_ha`] with the NO:N2O ratio already computed (`no_n2o_ratio`), for
/// callers that also need the ratio; `nitrified_kg_ha` must be above 1e-6.
pub fn nitrification_gas_at_ratio_kg_ha(
    nitrified_kg_ha: f64,
    ratio: f64,
    rain_pulse: f64,
) -> (f64, f64) {
    let n2o = N2O_FRACTION_OF_NITRIFICATION * nitrified_kg_ha;
    let remaining = nitrified_kg_ha - n2o;
    let no = (ratio * rain_pulse * n2o).clamp(0.0, remaining);
    (n2o, no)
}

/// NO:N2O ratio of nitrification from the relative gas diffusivity (DayCent, halved for
/// agricultural soils as in DSSAT-CSM SoilNi).
pub fn no_n2o_ratio(rel_diffusivity: f64) -> f64 {
    let pi = std::f64::consts::PI;
    0.5 * (8.0 + 18.0 * (0.75 * pi * (10.0 * rel_diffusivity - 1.86)).atan() / pi)
}

/// Relative gas diffusivity of the soil (0-1) from water content, DUL and porosity
/// (DayCent `diffusiv`, Millington & Shearer 1971, as in DSSAT-CSM `DayCent_diffusivity`).
pub fn relative_diffusivity(sw: f64, dul: f64, porosity: f64) -> f64 {
    let inter_por = porosity - dul;
    let inter_por_pow = inter_por.max(0.0).powf(0.5 * inter_por + 1.16);
    relative_diffusivity_with(sw, dul, inter_por, inter_por_pow)
}

/// [`relative_diffusivity`] with the layer's static terms precomputed
/// ([`SoilConstants`](crate::soil_constants::SoilConstants): `inter_por` = porosity - DUL and
/// `inter_por_pow` = `inter_por ^ (0.5 inter_por + 1.16)`); powers of zero are skipped.
pub fn relative_diffusivity_with(sw: f64, dul: f64, inter_por: f64, inter_por_pow: f64) -> f64 {
    if inter_por <= 0.0 || dul <= 0.0 {
        return 0.0;
    }
    let theta_v = if sw >= dul {
        dul + ((sw - dul) / inter_por).min(1.0) * inter_por
    } else {
        sw
    };
    let theta_p = (theta_v - dul).max(0.0);
    let theta_a = dul.min(theta_v);
    let s_wat = (sw / dul).min(1.0);
    let sw_p = (theta_p / inter_por).min(1.0);
    let tp1 = (1.0 - s_wat).powi(2);
    let tp2 = (dul - theta_a) / (1.0 - inter_por);
    // 0^x = 0 for the positive exponents here: no powf at or above DUL.
    let tp3 = if tp2 > 0.0 {
        tp2.powf(0.5 * tp2 + 1.16)
    } else {
        0.0
    };
    let tp4 = 1.0 - inter_por_pow;
    let tp5 = inter_por - theta_p;
    // At or below DUL theta_p = 0, tp5 = inter_por and tp6 is the precomputed power.
    let tp6 = if theta_p == 0.0 {
        inter_por_pow
    } else {
        tp5.max(0.0).powf(0.5 * tp5 + 1.16).max(0.0)
    };
    let tp7 = (1.0 - sw_p).powi(2);
    let tp8 =
        ((tp1 * tp3 * tp4 * (tp5 - tp6)) / (1e-6 + tp1 * tp3 * tp4 + tp5 - tp6) * 1e7).max(0.0);
    (tp8 / 1e7 + tp7 * tp6).max(0.0)
}

/// Soil porosity as DSSAT SOILDYN sets it: `1 - BD / 2.65`, or SAT when that is below DUL.
pub fn porosity(bulk_density: f64, dul: f64, sat: f64) -> f64 {
    let p = 1.0 - bulk_density / 2.65;
    if p < dul {
        sat
    } else {
        p
    }
}

/// DayCent NOx pulse after rain on dry soil (`nox_pulse`, as called by DSSAT-CSM SoilNi with
/// the day's rain in mm): after 14 days with at most 1 mm, a day with more than 0.1 mm starts a
/// pulse decaying over 2, 6 or 13 days depending on the amount (< 0.5, 0.5-1.5, > 1.5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RainPulse {
    rain_mm: [f64; 15],
    low: [f64; 2],
    mid: [f64; 6],
    high: [f64; 13],
    /// Ring-buffer positions of today in `rain_mm`, `low`, `mid`, `high`.
    i_rain: u8,
    i_low: u8,
    i_mid: u8,
    i_high: u8,
    days_left: u8,
}

impl Default for RainPulse {
    fn default() -> Self {
        RainPulse {
            rain_mm: [0.0; 15],
            low: [1.0; 2],
            mid: [1.0; 6],
            high: [1.0; 13],
            i_rain: 0,
            i_low: 0,
            i_mid: 0,
            i_high: 0,
            days_left: 0,
        }
    }
}

impl RainPulse {
    /// Advance one day with `rain_mm`; returns the NO multiplier (>= 1).
    pub fn step(&mut self, rain_mm: f64) -> f64 {
        let (i_rain, i_low, i_mid, i_high) = (
            usize::from(self.i_rain),
            usize::from(self.i_low),
            usize::from(self.i_mid),
            usize::from(self.i_high),
        );
        self.rain_mm[i_rain] = rain_mm;
        let earlier: f64 = (1..15).map(|k| self.rain_mm[(i_rain + k) % 15]).sum();
        let current_max = |p: &RainPulse| p.low[i_low].max(p.mid[i_mid]).max(p.high[i_high]);
        let m = if earlier <= 1.0 && rain_mm > 0.1 {
            if rain_mm < 0.5 {
                for k in 0..2 {
                    self.low[(i_low + k) % 2] = 2.8 * (-0.805 * (k + 1) as f64).exp();
                }
                self.days_left = 2;
            } else if rain_mm <= 1.5 {
                for k in 0..6 {
                    self.mid[(i_mid + k) % 6] = 3.67 * (-0.384 * (k + 1) as f64).exp();
                }
                self.days_left = 6;
            } else {
                for k in 0..13 {
                    self.high[(i_high + k) % 13] = 4.615 * (-0.208 * (k + 1) as f64).exp();
                }
                self.days_left = 13;
            }
            self.days_left -= 1;
            current_max(self)
        } else if self.days_left > 0 {
            self.days_left -= 1;
            current_max(self)
        } else {
            1.0
        };
        self.low[i_low] = 1.0;
        self.mid[i_mid] = 1.0;
        self.high[i_high] = 1.0;
        self.i_low = ((i_low + 1) % 2) as u8;
        self.i_mid = ((i_mid + 1) % 6) as u8;
        self.i_high = ((i_high + 1) % 13) as u8;
        self.i_rain = ((i_rain + 1) % 15) as u8;
        m
    }
}
