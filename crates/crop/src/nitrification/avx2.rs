//! The AVX2 form of [`no_n2o_ratios`](super::no_n2o_ratios):
//! [`relative_diffusivity_with`](super::relative_diffusivity_with) and
//! [`no_n2o_ratio`](super::no_n2o_ratio) lane by lane, each branch a blend. A
//! layer needs one power (tp3 below DUL, tp6 above it, none at DUL), so each lane raises the
//! one it needs; a lane whose power leaves the fast range of `fast_math` is recomputed by the
//! scalar code.

use super::layer_no_n2o_ratio;
use crate::fast_math::avx2::{abs, atan, exp, ln, load_layers, splat, store_layers};
use crate::simulation::MAX_LAYERS;
use std::arch::x86_64::*;

/// Most groups of four layers (`MAX_LAYERS` is a multiple of 4).
const MAX_GROUPS: usize = MAX_LAYERS / 4;

/// # Safety
/// Needs AVX2.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn no_n2o_ratios(
    n: usize,
    sw: &[f64; MAX_LAYERS],
    dul: &[f64; MAX_LAYERS],
    inter_por: &[f64; MAX_LAYERS],
    inter_por_pow: &[f64; MAX_LAYERS],
) -> [f64; MAX_LAYERS] {
    let inputs = [sw, dul, inter_por, inter_por_pow];
    // The number of groups as a constant, so that each stage is unrolled over them.
    let (mut out, slow) = match n.min(MAX_LAYERS).div_ceil(4) {
        0 => return [0.0; MAX_LAYERS],
        1 => groups::<1>(inputs),
        2 => groups::<2>(inputs),
        3 => groups::<3>(inputs),
        4 => groups::<4>(inputs),
        _ => groups::<MAX_GROUPS>(inputs),
    };
    for (g, &slow) in slow.iter().enumerate() {
        if slow == 0 {
            continue;
        }
        let group = out
            .iter_mut()
            .enumerate()
            .take((4 * g + 4).min(n))
            .skip(4 * g);
        for (l, ratio) in group {
            if slow & (1 << (l % 4)) != 0 {
                *ratio = layer_no_n2o_ratio(l, sw, dul, inter_por, inter_por_pow);
            }
        }
    }
    out
}

/// Ratios of the first `G` groups of four layers (lanes past the profile unspecified) and
/// each group's mask of lanes to recompute with the scalar code. Stage by stage over all
/// groups, so that the groups' dependency chains overlap.
#[inline(always)]
unsafe fn groups<const G: usize>(
    [sw, dul, inter_por, inter_por_pow]: [&[f64; MAX_LAYERS]; 4],
) -> ([f64; MAX_LAYERS], [i32; MAX_GROUPS]) {
    // (Loops, not `array::from_fn`: a closure would not inherit the AVX2 target feature.)
    let mut pre = [Prepared::default(); G];
    for (g, p) in pre.iter_mut().enumerate() {
        *p = prepare(
            load_layers(sw, 4 * g),
            load_layers(dul, 4 * g),
            load_layers(inter_por, 4 * g),
            load_layers(inter_por_pow, 4 * g),
        );
    }
    let mut ln_base = [_mm256_setzero_pd(); G];
    for g in 0..G {
        ln_base[g] = ln(pre[g].base);
    }
    let mut raised = [(_mm256_setzero_pd(), 0); G];
    for g in 0..G {
        raised[g] = raise(&pre[g], ln_base[g]);
    }
    let mut arg = [_mm256_setzero_pd(); G];
    for g in 0..G {
        arg[g] = atan_argument(&pre[g], raised[g].0);
    }
    let mut out = [0.0; MAX_LAYERS];
    let mut slow = [0; MAX_GROUPS];
    for g in 0..G {
        let ratio = ratio_of_atan(atan(arg[g]));
        store_layers(&mut out, 4 * g, ratio);
        slow[g] = raised[g].1;
    }
    (out, slow)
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
    let abs = abs(y_ln_x);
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
