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

/// [`no_n2o_ratio`] of [`relative_diffusivity_with`] for each layer `l < out.len()`, into
/// `out[l]`. The same bits as the per-layer calls; on x86-64 CPUs with AVX2 four layers at a
/// time (see `fast_math::avx2`: one layer after the other, this chain of divisions bounded
/// the whole simulated day).
pub fn no_n2o_ratios(
    sw: &[f64],
    dul: &[f64],
    inter_por: &[f64],
    inter_por_pow: &[f64],
    out: &mut [f64],
) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            unsafe { avx2_ratios::no_n2o_ratios(sw, dul, inter_por, inter_por_pow, out) };
            return;
        }
    }
    for (l, ratio) in out.iter_mut().enumerate() {
        *ratio = no_n2o_ratio(relative_diffusivity_with(
            sw[l],
            dul[l],
            inter_por[l],
            inter_por_pow[l],
        ));
    }
}

/// The AVX2 form of [`no_n2o_ratios`]: [`relative_diffusivity_with`] and [`no_n2o_ratio`]
/// lane by lane, each branch a blend. A layer needs one power (tp3 below DUL, tp6 above it,
/// none at DUL), so each lane raises the one it needs; a lane whose power leaves the fast
/// range of `fast_math` is recomputed by the scalar code.
#[cfg(target_arch = "x86_64")]
mod avx2_ratios {
    use super::{no_n2o_ratio, relative_diffusivity_with};
    use crate::fast_math::avx2::{atan, exp, ln, splat};
    use std::arch::x86_64::*;

    /// Most groups of four layers (20 layers).
    const MAX_GROUPS: usize = crate::simulation::MAX_LAYERS.div_ceil(4);

    #[target_feature(enable = "avx2")]
    pub unsafe fn no_n2o_ratios(
        sw: &[f64],
        dul: &[f64],
        inter_por: &[f64],
        inter_por_pow: &[f64],
        out: &mut [f64],
    ) {
        let n = out.len();
        if n > 4 * MAX_GROUPS {
            // More layers than the engine allows: in pieces.
            let (head, tail) = out.split_at_mut(4 * MAX_GROUPS);
            let m = 4 * MAX_GROUPS;
            no_n2o_ratios(sw, dul, inter_por, inter_por_pow, head);
            no_n2o_ratios(
                &sw[m..],
                &dul[m..],
                &inter_por[m..],
                &inter_por_pow[m..],
                tail,
            );
            return;
        }
        let groups = n.div_ceil(4);
        // Stage by stage over all groups, so that the groups' chains overlap.
        let mut pre = [Prepared::default(); MAX_GROUPS];
        for (g, p) in pre.iter_mut().enumerate().take(groups) {
            // A partial group is padded with a plain layer (its lanes are dropped).
            let load = |a: &[f64], pad: f64| {
                let mut v = [pad; 4];
                for (i, x) in v.iter_mut().enumerate() {
                    if let Some(&y) = a.get(4 * g + i) {
                        *x = y;
                    }
                }
                _mm256_loadu_pd(v.as_ptr())
            };
            *p = prepare(
                load(sw, 0.2),
                load(dul, 0.3),
                load(inter_por, 0.2),
                load(inter_por_pow, 0.1),
            );
        }
        let mut ln_base = [_mm256_setzero_pd(); MAX_GROUPS];
        for g in 0..groups {
            ln_base[g] = ln(pre[g].base);
        }
        let mut power = [_mm256_setzero_pd(); MAX_GROUPS];
        let mut slow = [0; MAX_GROUPS];
        for g in 0..groups {
            (power[g], slow[g]) = raise(&pre[g], ln_base[g]);
        }
        let mut arg = [_mm256_setzero_pd(); MAX_GROUPS];
        for g in 0..groups {
            arg[g] = atan_argument(&pre[g], power[g]);
        }
        let mut ratio = [[0.0; 4]; MAX_GROUPS];
        for g in 0..groups {
            _mm256_storeu_pd(ratio[g].as_mut_ptr(), ratio_of_atan(atan(arg[g])));
        }
        for (l, r) in out.iter_mut().enumerate() {
            *r = if slow[l / 4] & (1 << (l % 4)) != 0 {
                no_n2o_ratio(relative_diffusivity_with(
                    sw[l],
                    dul[l],
                    inter_por[l],
                    inter_por_pow[l],
                ))
            } else {
                ratio[l / 4][l % 4]
            };
        }
    }

    /// The terms of four layers before the power (`relative_diffusivity_with`'s names).
    #[derive(Clone, Copy)]
    struct Prepared {
        valid: __m256d,
        need_tp3: __m256d,
        need_tp6: __m256d,
        theta_p_zero: __m256d,
        base: __m256d,
        exponent: __m256d,
        ipp: __m256d,
        tp1: __m256d,
        tp5: __m256d,
        tp7: __m256d,
    }

    impl Default for Prepared {
        fn default() -> Self {
            // SAFETY: `_mm256_setzero_pd` only needs AVX, implied by the AVX2 caller.
            let z = unsafe { _mm256_setzero_pd() };
            Prepared {
                valid: z,
                need_tp3: z,
                need_tp6: z,
                theta_p_zero: z,
                base: z,
                exponent: z,
                ipp: z,
                tp1: z,
                tp5: z,
                tp7: z,
            }
        }
    }

    /// Everything up to the power: which power each lane needs, its base and exponent.
    #[inline(always)]
    unsafe fn prepare(sw: __m256d, dul: __m256d, ip: __m256d, ipp: __m256d) -> Prepared {
        let zero = _mm256_setzero_pd();
        let one = splat(1.0);
        // Not (inter_por <= 0 or DUL <= 0): the scalar early return gives 0.
        let valid = _mm256_and_pd(
            _mm256_cmp_pd(ip, zero, _CMP_NLE_UQ),
            _mm256_cmp_pd(dul, zero, _CMP_NLE_UQ),
        );
        let wet = _mm256_cmp_pd(sw, dul, _CMP_GE_OQ);
        let above = _mm256_mul_pd(
            _mm256_min_pd(_mm256_div_pd(_mm256_sub_pd(sw, dul), ip), one),
            ip,
        );
        let theta_v = _mm256_blendv_pd(sw, _mm256_add_pd(dul, above), wet);
        let theta_p = _mm256_max_pd(_mm256_sub_pd(theta_v, dul), zero);
        let theta_a = _mm256_min_pd(dul, theta_v);
        let s_wat = _mm256_min_pd(_mm256_div_pd(sw, dul), one);
        let sw_p = _mm256_min_pd(_mm256_div_pd(theta_p, ip), one);
        let dry = _mm256_sub_pd(one, s_wat);
        let wet_p = _mm256_sub_pd(one, sw_p);
        let tp2 = _mm256_div_pd(_mm256_sub_pd(dul, theta_a), _mm256_sub_pd(one, ip));
        let tp5 = _mm256_sub_pd(ip, theta_p);
        let need_tp3 = _mm256_and_pd(valid, _mm256_cmp_pd(tp2, zero, _CMP_GT_OQ));
        let theta_p_nonzero = _mm256_cmp_pd(theta_p, zero, _CMP_NEQ_UQ);
        let need_tp6 = _mm256_andnot_pd(need_tp3, _mm256_and_pd(valid, theta_p_nonzero));
        let pick = |tp3_case: __m256d, tp6_case: __m256d| {
            _mm256_blendv_pd(
                _mm256_blendv_pd(one, tp6_case, need_tp6),
                tp3_case,
                need_tp3,
            )
        };
        let half = splat(0.5);
        Prepared {
            valid,
            need_tp3,
            need_tp6,
            theta_p_zero: _mm256_cmp_pd(theta_p, zero, _CMP_EQ_OQ),
            base: pick(tp2, _mm256_max_pd(tp5, zero)),
            exponent: pick(
                _mm256_add_pd(_mm256_mul_pd(half, tp2), splat(1.16)),
                _mm256_add_pd(_mm256_mul_pd(half, tp5), splat(1.16)),
            ),
            ipp,
            tp1: _mm256_mul_pd(dry, dry),
            tp5,
            tp7: _mm256_mul_pd(wet_p, wet_p),
        }
    }

    /// `base ^ exponent` as `exp(exponent ln base)`, and the mask of lanes that need a power
    /// outside the kernels' fast range (to be recomputed by the scalar code).
    #[inline(always)]
    unsafe fn raise(p: &Prepared, ln_base: __m256d) -> (__m256d, i32) {
        let y_ln_x = _mm256_mul_pd(p.exponent, ln_base);
        let abs = _mm256_andnot_pd(splat(-0.0), y_ln_x);
        let fast = _mm256_and_pd(
            _mm256_and_pd(
                _mm256_cmp_pd(p.base, splat(f64::MIN_POSITIVE), _CMP_GE_OQ),
                _mm256_cmp_pd(p.base, splat(f64::INFINITY), _CMP_LT_OQ),
            ),
            _mm256_cmp_pd(abs, splat(700.0), _CMP_LT_OQ),
        );
        let power = exp(_mm256_blendv_pd(_mm256_setzero_pd(), y_ln_x, fast));
        let needs_power = _mm256_or_pd(p.need_tp3, p.need_tp6);
        (
            power,
            _mm256_movemask_pd(_mm256_andnot_pd(fast, needs_power)),
        )
    }

    /// The diffusivity D from the power, and the ratio's atan argument `0.75 pi (10 D - 1.86)`.
    #[inline(always)]
    unsafe fn atan_argument(p: &Prepared, power: __m256d) -> __m256d {
        let zero = _mm256_setzero_pd();
        let one = splat(1.0);
        let tp3 = _mm256_and_pd(p.need_tp3, power);
        let tp4 = _mm256_sub_pd(one, p.ipp);
        let tp6 = _mm256_blendv_pd(_mm256_max_pd(power, zero), p.ipp, p.theta_p_zero);
        let a = _mm256_mul_pd(_mm256_mul_pd(p.tp1, tp3), tp4);
        let gap = _mm256_sub_pd(p.tp5, tp6);
        let den = _mm256_sub_pd(_mm256_add_pd(_mm256_add_pd(splat(1e-6), a), p.tp5), tp6);
        let tp8 = _mm256_max_pd(
            _mm256_mul_pd(_mm256_div_pd(_mm256_mul_pd(a, gap), den), splat(1e7)),
            zero,
        );
        let d = _mm256_max_pd(
            _mm256_add_pd(_mm256_div_pd(tp8, splat(1e7)), _mm256_mul_pd(p.tp7, tp6)),
            zero,
        );
        let d = _mm256_and_pd(p.valid, d);
        let pi = std::f64::consts::PI;
        _mm256_mul_pd(
            splat(0.75 * pi),
            _mm256_sub_pd(_mm256_mul_pd(splat(10.0), d), splat(1.86)),
        )
    }

    /// `0.5 (8 + 18 atan / pi)`.
    #[inline(always)]
    unsafe fn ratio_of_atan(at: __m256d) -> __m256d {
        let pi = splat(std::f64::consts::PI);
        let scaled = _mm256_div_pd(_mm256_mul_pd(splat(18.0), at), pi);
        _mm256_mul_pd(splat(0.5), _mm256_add_pd(splat(8.0), scaled))
    }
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
        for len in [sw.len(), 11, 3, 1, 0] {
            let mut out = vec![f64::NAN; len];
            no_n2o_ratios(&sw, &dul, &ip, &ipp, &mut out);
            for l in 0..len {
                let want = no_n2o_ratio(relative_diffusivity_with(sw[l], dul[l], ip[l], ipp[l]));
                assert_eq!(
                    out[l].to_bits(),
                    want.to_bits(),
                    "sw {} dul {} inter_por {}: {} vs {want}",
                    sw[l],
                    dul[l],
                    ip[l],
                    out[l]
                );
            }
        }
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
