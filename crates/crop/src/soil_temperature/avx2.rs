//! The daily layer temperatures of [`SoilTemperature`](super::SoilTemperature) four layers at
//! a time with AVX2: the same operations as [`super::layer_temperatures`]'s scalar loop, lane
//! by lane, so the same bits (the tests compare them). Lanes outside the kernels' fast ranges
//! are recomputed by the scalar code.

use super::{layer_temperature_scalar, LayerWave};
use crate::fast_math::avx2::{abs, cos, exp, lanes, load_layers, splat, store_layers};
use crate::simulation::MAX_LAYERS;
use std::arch::x86_64::*;

/// # Safety
/// Needs AVX2.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn layer_temperatures(
    n: usize,
    neg_mid_mm: &[f64; MAX_LAYERS],
    wave: &LayerWave,
    out: &mut [f64; MAX_LAYERS],
) {
    let n = n.min(MAX_LAYERS);
    for first in (0..n).step_by(4) {
        // Whole groups from the fixed array; only layers below `n` are written.
        let mid = load_layers(neg_mid_mm, first);
        let (st, slow) = group(mid, wave);
        let used = (n - first).min(4);
        if used == 4 && slow == 0 {
            store_layers(out, first, st);
            continue;
        }
        let v = lanes(st);
        for i in 0..used {
            out[first + i] = if slow & (1 << i) != 0 {
                layer_temperature_scalar(neg_mid_mm[first + i], wave)
            } else {
                v[i]
            };
        }
    }
}

/// Four layers' temperatures and the mask of lanes to recompute with the scalar code.
#[inline(always)]
unsafe fn group(neg_mid_mm: __m256d, wave: &LayerWave) -> (__m256d, i32) {
    let zd = _mm256_div_pd(neg_mid_mm, splat(wave.dd_mm));
    let phase = _mm256_add_pd(splat(wave.alx), zd);
    let fast_terms = _mm256_and_pd(
        _mm256_cmp_pd(abs(phase), splat(1e4), _CMP_LT_OQ),
        _mm256_cmp_pd(abs(zd), splat(700.0), _CMP_LT_OQ),
    );
    let zero = _mm256_setzero_pd();
    let cos_wave = cos(_mm256_blendv_pd(zero, phase, fast_terms));
    let damping = exp(_mm256_blendv_pd(zero, zd, fast_terms));
    // tav + (amp/2 wave + dt) damping, kept to 0.001 °C.
    let inner = _mm256_add_pd(
        _mm256_mul_pd(splat(wave.half_amp_c), cos_wave),
        splat(wave.dt_c),
    );
    let st = _mm256_add_pd(splat(wave.tav_c), _mm256_mul_pd(inner, damping));
    let milli = _mm256_mul_pd(st, splat(1e3));
    let (rounded, fast_round) = round_half_away(milli);
    let slow = _mm256_movemask_pd(_mm256_andnot_pd(
        _mm256_and_pd(fast_terms, fast_round),
        _mm256_castsi256_pd(_mm256_set1_epi64x(-1)),
    ));
    (_mm256_div_pd(rounded, splat(1e3)), slow)
}

/// `super::round_half_away` lane by lane, and the mask of lanes in its fast range.
#[inline(always)]
unsafe fn round_half_away(x: __m256d) -> (__m256d, __m256d) {
    const SHIFT: f64 = 6755399441055744.0;
    let sign = splat(-0.0);
    let fast = _mm256_cmp_pd(
        _mm256_andnot_pd(sign, x),
        splat(2_251_799_813_685_248.0),
        _CMP_LT_OQ,
    );
    let nearest = _mm256_sub_pd(_mm256_add_pd(x, splat(SHIFT)), splat(SHIFT));
    let rest = _mm256_sub_pd(x, nearest);
    let zero = _mm256_setzero_pd();
    let up = _mm256_and_pd(
        _mm256_cmp_pd(rest, splat(0.5), _CMP_EQ_OQ),
        _mm256_cmp_pd(x, zero, _CMP_GT_OQ),
    );
    let down = _mm256_and_pd(
        _mm256_cmp_pd(rest, splat(-0.5), _CMP_EQ_OQ),
        _mm256_cmp_pd(x, zero, _CMP_LT_OQ),
    );
    let rounded = _mm256_blendv_pd(nearest, _mm256_add_pd(nearest, splat(1.0)), up);
    let rounded = _mm256_blendv_pd(rounded, _mm256_sub_pd(nearest, splat(1.0)), down);
    // copysign(rounded, x)
    let signed = _mm256_or_pd(_mm256_andnot_pd(sign, rounded), _mm256_and_pd(sign, x));
    (signed, fast)
}
