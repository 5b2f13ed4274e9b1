//! AVX2 versions of the [`fast_math`](super) kernels `ln`, `exp`, `cos` and `atan`, four lanes per
//! register.
//!
//! Each lane performs exactly the IEEE operations of the scalar kernel, in the same order
//! (a branch of the scalar code becomes a per-lane blend; Rust and these intrinsics never fuse
//! a multiply and an add), so every lane gives the scalar result bit for bit; the tests check
//! that. The kernels assume their fast range (`ln`: normal positive x; `exp`: |x| < 700;
//! `cos`: |x| < 1e4); callers send other lanes to the scalar code. The helpers below move
//! groups of four consecutive layers between the simulator's fixed per-layer arrays and
//! registers.
//!
//! Why: the NO:N2O ratio of nitrification chains about six divisions and fifty dependent
//! flops per soil layer. One layer after the other, that chain is longer than the CPU's
//! reorder window can overlap, and it bounded the whole simulated day.
//!
//! Every function here is `unsafe`: call it only when AVX2 is available
//! ([`super::avx2_enabled`]).

use super::{
    ATAN_MOREBITS, ATAN_P, ATAN_Q, C1, C2, C3, C4, C5, C6, EXP2_TABLE, LG, LN2_HI, LN2_LO, PIO2_1,
    PIO2_1T, ROUND_SHIFT, S1, S2, S3, S4, S5, S6, TAN_3PI_8, TWO_OVER_PI,
};
use crate::simulation::MAX_LAYERS;
use std::arch::x86_64::*;

// Groups of four layers tile the fixed per-layer arrays.
const _: () = assert!(MAX_LAYERS.is_multiple_of(4));

/// Layers `first..first + 4` of a per-layer array (`first` a multiple of 4 below
/// `MAX_LAYERS`; lanes past the profile hold whatever the array holds there).
#[inline(always)]
pub(crate) unsafe fn load_layers(a: &[f64; MAX_LAYERS], first: usize) -> __m256d {
    _mm256_loadu_pd(a[first..first + 4].as_ptr())
}

/// Store `v` into layers `first..first + 4` of a per-layer array.
#[inline(always)]
pub(crate) unsafe fn store_layers(a: &mut [f64; MAX_LAYERS], first: usize, v: __m256d) {
    _mm256_storeu_pd(a[first..first + 4].as_mut_ptr(), v);
}

/// The four lanes of `v`.
#[inline(always)]
pub(crate) unsafe fn lanes(v: __m256d) -> [f64; 4] {
    let mut a = [0.0; 4];
    _mm256_storeu_pd(a.as_mut_ptr(), v);
    a
}

/// `|x|` lane by lane.
#[inline(always)]
pub(crate) unsafe fn abs(x: __m256d) -> __m256d {
    _mm256_andnot_pd(splat(-0.0), x)
}

/// Rust's `f64::clamp(x, lo, hi)` lane by lane: `lo` where x < lo, then `hi` where x > hi
/// (NaN stays NaN).
#[inline(always)]
pub(crate) unsafe fn clamp(x: __m256d, lo: f64, hi: f64) -> __m256d {
    let x = _mm256_blendv_pd(x, splat(lo), _mm256_cmp_pd(x, splat(lo), _CMP_LT_OQ));
    _mm256_blendv_pd(x, splat(hi), _mm256_cmp_pd(x, splat(hi), _CMP_GT_OQ))
}

/// Four copies of `x`.
#[inline(always)]
pub(crate) unsafe fn splat(x: f64) -> __m256d {
    _mm256_set1_pd(x)
}

/// `a * b + c` as two roundings (never fused).
#[inline(always)]
unsafe fn mul_add(a: __m256d, b: __m256d, c: __m256d) -> __m256d {
    _mm256_add_pd(_mm256_mul_pd(a, b), c)
}

/// `x * scale` rounded to the nearest integer k (ties to even), as the integer and as a
/// double: the low bits of `x * scale + 1.5 * 2^52` hold it (the scalar kernels' reduction).
#[inline(always)]
unsafe fn nearest_multiple(x: __m256d, scale: f64) -> (__m256i, __m256d) {
    let shifted = _mm256_add_pd(_mm256_mul_pd(x, splat(scale)), splat(ROUND_SHIFT));
    let k = _mm256_sub_epi64(
        _mm256_castpd_si256(shifted),
        _mm256_set1_epi64x(ROUND_SHIFT.to_bits() as i64),
    );
    (k, _mm256_sub_pd(shifted, splat(ROUND_SHIFT)))
}

/// [`super::ln`] for lanes with normal positive x.
#[inline(always)]
pub(crate) unsafe fn ln(x: __m256d) -> __m256d {
    let bits = _mm256_castpd_si256(x);
    // The biased exponent e as a double, exactly: (2^52 + e) - (2^52 + 1023) = e - 1023.
    let e = _mm256_srli_epi64(bits, 52);
    let two52 = _mm256_set1_epi64x(0x4330_0000_0000_0000);
    let k0 = _mm256_sub_pd(
        _mm256_castsi256_pd(_mm256_or_si256(e, two52)),
        splat(4_503_599_627_371_519.0),
    );
    let mantissa = _mm256_and_si256(bits, _mm256_set1_epi64x(0x000f_ffff_ffff_ffff));
    let m0 = _mm256_castsi256_pd(_mm256_or_si256(
        mantissa,
        _mm256_set1_epi64x(0x3ff0_0000_0000_0000),
    ));
    let high = _mm256_cmp_pd(m0, splat(std::f64::consts::SQRT_2), _CMP_GE_OQ);
    let m = _mm256_blendv_pd(m0, _mm256_mul_pd(m0, splat(0.5)), high);
    let kd = _mm256_add_pd(k0, _mm256_and_pd(high, splat(1.0)));
    let f = _mm256_sub_pd(m, splat(1.0));
    let s = _mm256_div_pd(f, _mm256_add_pd(splat(2.0), f));
    let z = _mm256_mul_pd(s, s);
    let w = _mm256_mul_pd(z, z);
    // t1 = w (Lg2 + w (Lg4 + w Lg6)), t2 = z (Lg1 + w (Lg3 + w (Lg5 + w Lg7))) (IEEE + and *
    // commute exactly, so `mul_add(w, c, d)` is the scalar `d + w * c`).
    let t1 = _mm256_mul_pd(
        w,
        mul_add(w, mul_add(w, splat(LG[5]), splat(LG[3])), splat(LG[1])),
    );
    let t2 = mul_add(w, mul_add(w, splat(LG[6]), splat(LG[4])), splat(LG[2]));
    let t2 = _mm256_mul_pd(z, mul_add(w, t2, splat(LG[0])));
    let r = _mm256_add_pd(t2, t1);
    let hfsq = _mm256_mul_pd(_mm256_mul_pd(splat(0.5), f), f);
    // kd LN2_HI - ((hfsq - (s (hfsq + r) + kd LN2_LO)) - f)
    let inner = _mm256_add_pd(
        _mm256_mul_pd(s, _mm256_add_pd(hfsq, r)),
        _mm256_mul_pd(kd, splat(LN2_LO)),
    );
    _mm256_sub_pd(
        _mm256_mul_pd(kd, splat(LN2_HI)),
        _mm256_sub_pd(_mm256_sub_pd(hfsq, inner), f),
    )
}

/// [`super::exp`] for lanes with |x| < 700.
#[inline(always)]
pub(crate) unsafe fn exp(x: __m256d) -> __m256d {
    let (k, kd) = nearest_multiple(x, 64.0 / std::f64::consts::LN_2);
    let r = _mm256_sub_pd(
        _mm256_sub_pd(x, _mm256_mul_pd(kd, splat(LN2_HI / 64.0))),
        _mm256_mul_pd(kd, splat(LN2_LO / 64.0)),
    );
    // p = r + r^2 (1/2 + r (1/6 + r (1/24 + r / 120)))
    let c = _mm256_add_pd(splat(1.0 / 24.0), _mm256_mul_pd(r, splat(1.0 / 120.0)));
    let c = _mm256_add_pd(splat(1.0 / 6.0), _mm256_mul_pd(r, c));
    let c = _mm256_add_pd(splat(0.5), _mm256_mul_pd(r, c));
    let p = _mm256_add_pd(r, _mm256_mul_pd(_mm256_mul_pd(r, r), c));
    // 2^(k/64): table entry k mod 64 plus (k >> 6) in the exponent field (only the low 12
    // bits of k >> 6 survive the shift by 52, so a logical shift does).
    let index = _mm256_and_si256(k, _mm256_set1_epi64x(63));
    let table = _mm256_i64gather_epi64::<8>(EXP2_TABLE.as_ptr().cast::<i64>(), index);
    let scale_bits = _mm256_add_epi64(table, _mm256_slli_epi64(_mm256_srli_epi64(k, 6), 52));
    let scale = _mm256_castsi256_pd(scale_bits);
    _mm256_add_pd(scale, _mm256_mul_pd(scale, p))
}

/// [`super::cos`] for lanes with |x| < 1e4: both fdlibm kernels, the quadrant's one picked
/// and negated per lane.
#[inline(always)]
pub(crate) unsafe fn cos(x: __m256d) -> __m256d {
    let (k, kd) = nearest_multiple(x, TWO_OVER_PI);
    let r = _mm256_sub_pd(
        _mm256_sub_pd(x, _mm256_mul_pd(kd, splat(PIO2_1))),
        _mm256_mul_pd(kd, splat(PIO2_1T)),
    );
    let z = _mm256_mul_pd(r, r);
    let w = _mm256_mul_pd(z, z);
    // kernel_cos: z (C1 + z (C2 + z C3)) + w^2 (C4 + z (C5 + z C6)), then
    // (1 - hz) + (((1 - (1 - hz)) - hz) + z poly).
    let c_low = _mm256_mul_pd(z, mul_add(z, mul_add(z, splat(C3), splat(C2)), splat(C1)));
    let c_high = _mm256_mul_pd(
        _mm256_mul_pd(w, w),
        mul_add(z, mul_add(z, splat(C6), splat(C5)), splat(C4)),
    );
    let c_poly = _mm256_add_pd(c_low, c_high);
    let hz = _mm256_mul_pd(splat(0.5), z);
    let one_minus_hz = _mm256_sub_pd(splat(1.0), hz);
    let tail = _mm256_add_pd(
        _mm256_sub_pd(_mm256_sub_pd(splat(1.0), one_minus_hz), hz),
        _mm256_mul_pd(z, c_poly),
    );
    let kc = _mm256_add_pd(one_minus_hz, tail);
    // kernel_sin: r + z r (S1 + z ((S2 + z (S3 + z S4)) + z w (S5 + z S6))).
    let s_poly = _mm256_add_pd(
        mul_add(z, mul_add(z, splat(S4), splat(S3)), splat(S2)),
        _mm256_mul_pd(_mm256_mul_pd(z, w), mul_add(z, splat(S6), splat(S5))),
    );
    let v = _mm256_mul_pd(z, r);
    let ks = _mm256_add_pd(r, _mm256_mul_pd(v, mul_add(z, s_poly, splat(S1))));
    // Quadrant k & 3: 0 cos, 1 -sin, 2 -cos, 3 sin.
    let q = _mm256_and_si256(k, _mm256_set1_epi64x(3));
    let odd = _mm256_castsi256_pd(_mm256_cmpeq_epi64(
        _mm256_and_si256(q, _mm256_set1_epi64x(1)),
        _mm256_set1_epi64x(1),
    ));
    let one_or_two = _mm256_castsi256_pd(_mm256_or_si256(
        _mm256_cmpeq_epi64(q, _mm256_set1_epi64x(1)),
        _mm256_cmpeq_epi64(q, _mm256_set1_epi64x(2)),
    ));
    let y = _mm256_blendv_pd(kc, ks, odd);
    _mm256_xor_pd(y, _mm256_and_pd(one_or_two, splat(-0.0)))
}

/// [`super::atan`] for any lanes (NaN gives NaN).
#[inline(always)]
pub(crate) unsafe fn atan(x: __m256d) -> __m256d {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
    let sign_mask = splat(-0.0);
    let a = abs(x);
    let large = _mm256_cmp_pd(a, splat(TAN_3PI_8), _CMP_GT_OQ);
    let mid = _mm256_andnot_pd(large, _mm256_cmp_pd(a, splat(0.66), _CMP_GT_OQ));
    let pick = |l: __m256d, m: __m256d, small: __m256d| {
        _mm256_blendv_pd(_mm256_blendv_pd(small, m, mid), l, large)
    };
    let num = pick(splat(-1.0), _mm256_sub_pd(a, splat(1.0)), a);
    let den = pick(a, _mm256_add_pd(a, splat(1.0)), splat(1.0));
    let base = pick(splat(FRAC_PI_2), splat(FRAC_PI_4), splat(0.0));
    let extra = pick(splat(ATAN_MOREBITS), splat(0.5 * ATAN_MOREBITS), splat(0.0));
    let t = _mm256_div_pd(num, den);
    let z = _mm256_mul_pd(t, t);
    let z2 = _mm256_mul_pd(z, z);
    let z4 = _mm256_mul_pd(_mm256_mul_pd(z, z), _mm256_mul_pd(z, z));
    let (pc, qc) = (ATAN_P, ATAN_Q);
    // p = P0 z4 + ((P1 z + P2) z2 + (P3 z + P4)); q = (z + Q0) z4 + ((Q1 z + Q2) z2 + (Q3 z + Q4))
    let p = _mm256_add_pd(
        _mm256_mul_pd(splat(pc[0]), z4),
        _mm256_add_pd(
            _mm256_mul_pd(mul_add(splat(pc[1]), z, splat(pc[2])), z2),
            mul_add(splat(pc[3]), z, splat(pc[4])),
        ),
    );
    let q = _mm256_add_pd(
        _mm256_mul_pd(_mm256_add_pd(z, splat(qc[0])), z4),
        _mm256_add_pd(
            _mm256_mul_pd(mul_add(splat(qc[1]), z, splat(qc[2])), z2),
            mul_add(splat(qc[3]), z, splat(qc[4])),
        ),
    );
    let ratio = _mm256_div_pd(_mm256_mul_pd(z, p), q);
    let y = _mm256_add_pd(
        base,
        _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(t, ratio), t), extra),
    );
    // copysign(y, x)
    _mm256_or_pd(_mm256_andnot_pd(sign_mask, y), _mm256_and_pd(sign_mask, x))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arguments() -> Vec<f64> {
        let mut v = vec![
            1.0,
            f64::MIN_POSITIVE,
            0.66,
            2.414213562373095,
            2.4142135623730954,
            699.9,
            std::f64::consts::SQRT_2,
            std::f64::consts::FRAC_1_SQRT_2,
        ];
        let mut x = 1.234567e-300_f64;
        while x < 1e300 {
            v.extend([x, 1.0 + x * 1e-6, 1.0 - x * 1e-307]);
            x *= 1.0137;
        }
        v.retain(|x| x.is_finite() && *x > 0.0);
        v
    }

    /// `kernel` and `scalar` on `args` four at a time: identical bits on every lane.
    fn check(
        name: &str,
        kernel: unsafe fn(__m256d) -> __m256d,
        scalar: fn(f64) -> f64,
        args: &[f64],
    ) {
        for chunk in args.chunks(4) {
            let mut x = [1.0; 4];
            x[..chunk.len()].copy_from_slice(chunk);
            let mut y = [0.0; 4];
            // SAFETY: the callers check for AVX2.
            unsafe { _mm256_storeu_pd(y.as_mut_ptr(), kernel(_mm256_loadu_pd(x.as_ptr()))) };
            for i in 0..chunk.len() {
                let s = scalar(x[i]);
                assert!(
                    y[i].to_bits() == s.to_bits() || (y[i].is_nan() && s.is_nan()),
                    "{name}({:e}): avx2 {:e}, scalar {:e}",
                    x[i],
                    y[i],
                    s
                );
            }
        }
    }

    #[test]
    fn avx2_kernels_are_the_scalar_kernels_bit_for_bit() {
        if !is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 on this CPU: the AVX2 kernels are not used here");
            return;
        }
        let positive = arguments();
        check("ln", ln, super::super::ln, &positive);
        let exp_args: Vec<f64> = positive
            .iter()
            .flat_map(|&x| [x.ln() * 10.0, -x.ln() * 10.0, x % 699.0, -(x % 699.0)])
            .filter(|x| x.abs() < 700.0)
            .collect();
        check("exp", exp, super::super::exp, &exp_args);
        let atan_args: Vec<f64> = positive
            .iter()
            .flat_map(|&x| [x, -x, x - 1.0, f64::NAN, 0.0, -0.0])
            .collect();
        check("atan", atan, super::super::atan, &atan_args);
        let cos_args: Vec<f64> = positive
            .iter()
            .flat_map(|&x| {
                [
                    x % 9999.0,
                    -(x % 9999.0),
                    (x % 7.0) * std::f64::consts::FRAC_PI_4,
                ]
            })
            .collect();
        check("cos", cos, super::super::cos, &cos_args);
    }
}
