//! Root growth four layers at a time with AVX2: the per-layer factors and the RLV update of
//! [`Roots::grow`](super::Roots::grow), the same operations lane by lane (same bits; the tests
//! compare them). A lane whose `exp` argument leaves the fast range is recomputed by the
//! scalar code.

use super::{layer_growth_factors_scalar, MAX_RLV_CM_CM3};
use crate::fast_math::avx2::{abs, clamp, exp, lanes, load_layers as load, splat, store_layers};
use crate::simulation::MAX_LAYERS;
use crate::soil_layers::SoilLayers;
use std::arch::x86_64::*;

/// Dry-soil factor SWDF and root length distribution factor RLDF of layers `0..n` (entries
/// from `n` on unspecified).
///
/// # Safety
/// Needs AVX2.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn growth_factors(
    n: usize,
    layers: &SoilLayers,
    sw: &[f64; MAX_LAYERS],
    mineral_n_ppm: &[f64; MAX_LAYERS],
) -> ([f64; MAX_LAYERS], [f64; MAX_LAYERS]) {
    let (mut swdf_out, mut rldf_out) = ([0.0; MAX_LAYERS], [0.0; MAX_LAYERS]);
    for first in (0..n.min(MAX_LAYERS)).step_by(4) {
        let ll = load(&layers.ll, first);
        let esw = _mm256_sub_pd(load(&layers.dul, first), ll);
        let above_ll = _mm256_sub_pd(load(sw, first), ll);
        let dry = _mm256_cmp_pd(above_ll, _mm256_mul_pd(splat(0.25), esw), _CMP_LT_OQ);
        let slowed = _mm256_max_pd(
            _mm256_div_pd(_mm256_mul_pd(splat(4.0), above_ll), esw),
            _mm256_setzero_pd(),
        );
        let swdf = _mm256_blendv_pd(splat(1.0), slowed, dry);
        let arg = _mm256_mul_pd(splat(-0.15), load(mineral_n_ppm, first));
        let fast = _mm256_cmp_pd(abs(arg), splat(700.0), _CMP_LT_OQ);
        let e = exp(_mm256_blendv_pd(_mm256_setzero_pd(), arg, fast));
        let rnfac = _mm256_max_pd(
            _mm256_sub_pd(splat(1.0), _mm256_mul_pd(splat(1.17), e)),
            splat(0.01),
        );
        let rldf = _mm256_mul_pd(
            _mm256_mul_pd(_mm256_min_pd(swdf, rnfac), load(&layers.srgf, first)),
            load(&layers.thickness_cm, first),
        );
        store_layers(&mut swdf_out, first, swdf);
        store_layers(&mut rldf_out, first, rldf);
        let slow = _mm256_movemask_pd(fast) ^ 0b1111;
        if slow != 0 {
            for i in 0..4 {
                if slow & (1 << i) != 0 && first + i < n {
                    let l = first + i;
                    (swdf_out[l], rldf_out[l]) =
                        layer_growth_factors_scalar(layers, sw[l], mineral_n_ppm[l], l);
                }
            }
        }
    }
    (swdf_out, rldf_out)
}

/// The day's RLV of layers `0..=last`: new length less 0.5 %/day turnover, times survival,
/// rounded down to 0.001 and kept within 0..4 cm/cm3.
///
/// # Safety
/// Needs AVX2.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn update_rlv(
    rlv: &mut [f64; MAX_LAYERS],
    rldf: &[f64; MAX_LAYERS],
    thickness_cm: &[f64; MAX_LAYERS],
    last: usize,
    rnlf: f64,
    survival: f64,
) {
    let used = (last + 1).min(MAX_LAYERS);
    for first in (0..used).step_by(4) {
        let old = load(rlv, first);
        let grown = _mm256_div_pd(
            _mm256_mul_pd(load(rldf, first), splat(rnlf)),
            load(thickness_cm, first),
        );
        let v = _mm256_sub_pd(_mm256_add_pd(old, grown), _mm256_mul_pd(splat(0.005), old));
        let v = _mm256_mul_pd(v, splat(survival));
        let v = _mm256_div_pd(
            _mm256_round_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(_mm256_mul_pd(
                v,
                splat(1000.0),
            )),
            splat(1000.0),
        );
        let v = clamp(v, 0.0, MAX_RLV_CM_CM3);
        if first + 4 <= used {
            store_layers(rlv, first, v);
        } else {
            rlv[first..used].copy_from_slice(&lanes(v)[..used - first]);
        }
    }
}
