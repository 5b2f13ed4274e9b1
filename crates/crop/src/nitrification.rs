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

use crate::simulation::MAX_LAYERS;

#[cfg(target_arch = "x86_64")]
mod avx2;

/// Fraction of the layer's ammonium nitrified in one day, 0-1.
pub fn nitrification_fraction(st_c: f64, sw: f64, dul: f64, sat: f64, ph: f64) -> f64 {
    nitrification_fraction_with(st_c, sw, dul, sat, (0.33 * ph - 1.36).min(1.0))
}

/// [`nitrification_fraction`] with the pH factor precomputed (`min(1, 0.33 pH - 1.36)`).
pub fn nitrification_fraction_with(st_c: f64, sw: f64, dul: f64, sat: f64, ph_factor: f64) -> f64 {
    let t_factor = temperature_factor(st_c);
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

/// TFACTOR = exp(-6572 / (ST + 273) + 21.4).
fn temperature_factor_direct(st_c: f64) -> f64 {
    (-6572.0 / (st_c + 273.0) + 21.4).exp()
}

/// Soil temperatures come from STEMP rounded to 0.001 °C (`k / 1000`); TFACTOR of those in
/// -60..80 °C is cached, lazily, per grid value. An entry is the very expression evaluated on
/// `k as f64 / 1000.0`, the temperature bit for bit, so the lookup changes no result.
const T_GRID_MIN_MILLI: i64 = -60_000;
const T_GRID_LEN: usize = 140_001;

/// [`temperature_factor_direct`], from the cache for temperatures on the 0.001 °C grid.
#[inline]
pub fn temperature_factor(st_c: f64) -> f64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    // Zero bits: not computed yet (TFACTOR is never +0.0 on the grid).
    static CACHE: [AtomicU64; T_GRID_LEN] = [const { AtomicU64::new(0) }; T_GRID_LEN];
    // Nearest 0.001 °C step (1.5 * 2^52 rounds |x| < 2^51 to an integer).
    const SHIFT: f64 = 6755399441055744.0;
    let shifted = st_c * 1000.0 + SHIFT;
    let milli = shifted - SHIFT;
    // The integer is in the low bits of the shifted sum (|st_c| < 2^40 °C; else out of range).
    let k = (shifted.to_bits() as i64).wrapping_sub(SHIFT.to_bits() as i64);
    let index = k.wrapping_sub(T_GRID_MIN_MILLI) as usize;
    if index >= T_GRID_LEN || milli / 1000.0 != st_c {
        return temperature_factor_direct(st_c);
    }
    let cached = CACHE[index].load(Ordering::Relaxed);
    if cached != 0 {
        return f64::from_bits(cached);
    }
    let value = temperature_factor_direct(st_c);
    CACHE[index].store(value.to_bits(), Ordering::Relaxed);
    value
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
    0.5 * (8.0 + 18.0 * crate::fast_math::atan(0.75 * pi * (10.0 * rel_diffusivity - 1.86)) / pi)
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
        crate::fast_math::pow(tp2, 0.5 * tp2 + 1.16)
    } else {
        0.0
    };
    let tp4 = 1.0 - inter_por_pow;
    let tp5 = inter_por - theta_p;
    // At or below DUL theta_p = 0, tp5 = inter_por and tp6 is the precomputed power.
    let tp6 = if theta_p == 0.0 {
        inter_por_pow
    } else {
        crate::fast_math::pow(tp5.max(0.0), 0.5 * tp5 + 1.16).max(0.0)
    };
    let tp7 = (1.0 - sw_p).powi(2);
    let tp8 =
        ((tp1 * tp3 * tp4 * (tp5 - tp6)) / (1e-6 + tp1 * tp3 * tp4 + tp5 - tp6) * 1e7).max(0.0);
    (tp8 / 1e7 + tp7 * tp6).max(0.0)
}

/// [`no_n2o_ratio`] of [`relative_diffusivity_with`] for layers `0..n` (`n <= MAX_LAYERS`;
/// the entries from `n` on are unspecified). The same bits as the per-layer calls; on x86-64
/// CPUs with AVX2 four layers at a time, all groups stage by stage (see `fast_math::avx2`: one
/// layer after the other, this chain of divisions bounded the whole simulated day).
pub fn no_n2o_ratios(
    n: usize,
    sw: &[f64; MAX_LAYERS],
    dul: &[f64; MAX_LAYERS],
    inter_por: &[f64; MAX_LAYERS],
    inter_por_pow: &[f64; MAX_LAYERS],
) -> [f64; MAX_LAYERS] {
    let n = n.min(MAX_LAYERS);
    #[cfg(target_arch = "x86_64")]
    {
        if crate::fast_math::avx2_enabled() {
            // SAFETY: `avx2_enabled` implies the CPU supports AVX2.
            return unsafe { avx2::no_n2o_ratios(n, sw, dul, inter_por, inter_por_pow) };
        }
    }
    let mut out = [0.0; MAX_LAYERS];
    for (l, ratio) in out.iter_mut().enumerate().take(n) {
        *ratio = layer_no_n2o_ratio(l, sw, dul, inter_por, inter_por_pow);
    }
    out
}

/// [`no_n2o_ratios`] of layer `l` alone (the scalar code).
fn layer_no_n2o_ratio(
    l: usize,
    sw: &[f64; MAX_LAYERS],
    dul: &[f64; MAX_LAYERS],
    inter_por: &[f64; MAX_LAYERS],
    inter_por_pow: &[f64; MAX_LAYERS],
) -> f64 {
    no_n2o_ratio(relative_diffusivity_with(
        sw[l],
        dul[l],
        inter_por[l],
        inter_por_pow[l],
    ))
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
///
/// DayCent keeps each kind's multipliers in a ring that a new pulse of that kind fills
/// whole and each day resets to 1 once read; that ring's value today is therefore
/// `A exp(-b (age + 1))` within `age` < its length days after the last pulse of the kind, and 1
/// otherwise. The state keeps only those ages (and the 15 days of rain).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RainPulse {
    rain_mm: [f64; 15],
    /// Days since the last low, mid and high pulse started (`PULSE_LEN` or more: none).
    age: [u8; 3],
    /// Ring-buffer position of today in `rain_mm`.
    i_rain: u8,
    days_left: u8,
}

/// Length, peak `A` and decay `b` of the low, mid and high pulses (DayCent nox_pulse).
const PULSE_LEN: [u8; 3] = [2, 6, 13];
const PULSE_PEAK: [f64; 3] = [2.8, 3.67, 4.615];
const PULSE_DECAY: [f64; 3] = [0.805, 0.384, 0.208];

impl Default for RainPulse {
    fn default() -> Self {
        RainPulse {
            rain_mm: [0.0; 15],
            age: PULSE_LEN,
            i_rain: 0,
            days_left: 0,
        }
    }
}

impl RainPulse {
    /// Advance one day with `rain_mm`; returns the NO multiplier (>= 1).
    pub fn step(&mut self, rain_mm: f64) -> f64 {
        let i_rain = usize::from(self.i_rain);
        self.rain_mm[i_rain] = rain_mm;
        // The 14 days before today, oldest first.
        let (newer, older) = self.rain_mm.split_at(i_rain);
        // (The 14-day sum only matters on a day with rain.)
        let m = if rain_mm > 0.1 && older[1..].iter().chain(newer).sum::<f64>() <= 1.0 {
            let kind = if rain_mm < 0.5 {
                0
            } else if rain_mm <= 1.5 {
                1
            } else {
                2
            };
            self.age[kind] = 0;
            self.days_left = PULSE_LEN[kind] - 1;
            self.current_max()
        } else if self.days_left > 0 {
            self.days_left -= 1;
            self.current_max()
        } else {
            1.0
        };
        for (age, len) in self.age.iter_mut().zip(PULSE_LEN) {
            *age = (*age + 1).min(len);
        }
        self.i_rain = ((i_rain + 1) % 15) as u8;
        m
    }

    /// The largest of today's low, mid and high multipliers.
    fn current_max(&self) -> f64 {
        let value = |kind: usize| {
            let age = self.age[kind];
            if age < PULSE_LEN[kind] {
                PULSE_PEAK[kind] * (-PULSE_DECAY[kind] * f64::from(age + 1)).exp()
            } else {
                1.0
            }
        };
        value(0).max(value(1)).max(value(2))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn batched_ratios_are_the_per_layer_ratios_bit_for_bit() {
        // Soils from sand to clay (and a DUL above porosity); water from air dry through DUL
        // to beyond saturation; odd group sizes.
        let (mut sw, mut dul, mut ip, mut ipp) = (vec![], vec![], vec![], vec![]);
        for (d, porosity) in [
            (0.1, 0.4),
            (0.25, 0.5),
            (0.33, 0.45),
            (0.4, 0.4),
            (0.3, 0.2),
        ] {
            let inter_por: f64 = porosity - d;
            let pow = inter_por.max(0.0).powf(0.5 * inter_por + 1.16);
            for k in 0..=121 {
                sw.push(porosity * 1.1 * f64::from(k) / 121.0);
                dul.push(d);
                ip.push(inter_por);
                ipp.push(pow);
            }
            for w in [d, porosity, d + 1e-12, d - 1e-12, 0.0, 1e-310] {
                for (v, x) in [
                    (&mut sw, w),
                    (&mut dul, d),
                    (&mut ip, inter_por),
                    (&mut ipp, pow),
                ] {
                    v.push(x);
                }
            }
        }
        for (w, d, i) in [
            (0.2, 0.0, 0.3),
            (0.2, 0.3, 0.0),
            (0.2, -0.1, 0.3),
            (0.9, 0.3, 0.6),
        ] {
            for (v, x) in [(&mut sw, w), (&mut dul, d), (&mut ip, i), (&mut ipp, 0.2)] {
                v.push(x);
            }
        }
        // In profiles of up to MAX_LAYERS layers, 0 to 20 of them used.
        let mut checked = 0;
        for start in (0..sw.len()).step_by(7) {
            for n in [MAX_LAYERS, 11, 3, 1, 0] {
                let take = |v: &[f64], pad: f64| {
                    std::array::from_fn(|i| v.get(start + i).copied().unwrap_or(pad))
                };
                let (s, d, i, p) = (
                    take(&sw, 0.2),
                    take(&dul, 0.3),
                    take(&ip, 0.2),
                    take(&ipp, 0.1),
                );
                let out = no_n2o_ratios(n, &s, &d, &i, &p);
                for l in 0..n {
                    let want = no_n2o_ratio(relative_diffusivity_with(s[l], d[l], i[l], p[l]));
                    assert_eq!(
                        out[l].to_bits(),
                        want.to_bits(),
                        "sw {} dul {} inter_por {}: {} vs {want}",
                        s[l],
                        d[l],
                        i[l],
                        out[l]
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 2000, "{checked}");
    }

    #[test]
    fn cached_temperature_factor_is_the_direct_one_bit_for_bit() {
        let mut values: Vec<f64> = Vec::new();
        // STEMP's rounding (0.001 °C, half away from zero) over the cached range and beyond.
        let mut x = -61.2345;
        while x < 81.0 {
            values.push((x * 1000.0_f64).round() / 1000.0);
            values.push(x);
            x += 0.0137;
        }
        values.extend([0.0, -0.0, 25.0, -60.0, 80.0, 80.001, -60.001, 1e300, -273.0]);
        for _ in 0..2 {
            // The second round reads what the first one cached.
            for &st in &values {
                let st = std::hint::black_box(st);
                let (a, b) = (temperature_factor(st), temperature_factor_direct(st));
                assert_eq!(a.to_bits(), b.to_bits(), "{st}");
            }
        }
        assert!(temperature_factor(f64::NAN).is_nan());
    }
}
