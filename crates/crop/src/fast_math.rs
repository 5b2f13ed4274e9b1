//! Inline `exp`, `cos`, `atan`, `ln` and `pow` for the soil temperature wave, the root
//! mineral-N factor and the gas diffusivity and NO:N2O ratio of nitrification, where the libm
//! calls (per soil layer per day) cost more than the process around them.
//!
//! They are classic table/polynomial kernels, accurate to about 1 ulp (relative error below
//! 5e-16 for `exp` and 3e-16 for `atan`, absolute below 3e-16 for `cos`) over the argument
//! ranges stated on each function; outside them they fall back to `std`. The tests below check
//! the bounds against `std`. Results can differ from `std` in the last bit, so they are only
//! used where that cannot move a model threshold: where the result is rounded right after
//! (STEMP keeps 0.001 °C, MZ_ROOTGR truncates RLV to 0.001 cm/cm3), or where it only sizes a
//! gas loss that leaves the system (the soil gas diffusivity and NO:N2O ratio, which only size
//! the NO of nitrification, ~1e-3 of the nitrified N; the season results of
//! `season_fingerprint` and every `cropcrl validate` figure are unchanged by it). Elsewhere
//! such differences reach the thresholds of the model (drainage at DUL + 0.003, RLV rounded to
//! 0.001 ...) and move season results by up to ~1e-3, so other processes keep `std`. Unlike
//! the platform libm, these kernels give the same bits on every machine. `avx2` has
//! four-lane versions with the same bits, for the per-layer kernels of the processes.
//!
//! - `exp`: `x = (k + j/64) ln 2 + r`, `|r| <= ln 2 / 128`, `2^(j/64)` from a table, degree-5
//!   Taylor polynomial for `e^r` (truncation below 4e-17);
//! - `cos`: Cody-Waite reduction by pi/2 and fdlibm's (Sun Microsystems 1993)
//!   `__kernel_cos`/`__kernel_sin` minimax polynomials on `|r| <= pi/4`;
//! - `atan`: Cephes' reduction and rational minimax (below);
//! - `ln`: fdlibm's `__ieee754_log`; `pow(x, y) = exp(y ln x)`.
// The guards are written `!(in range)` so that NaN takes the `std` fallback.
#![allow(
    clippy::excessive_precision,
    clippy::unreadable_literal,
    clippy::neg_cmp_op_on_partial_ord,
    clippy::manual_range_contains,
    clippy::approx_constant
)]

#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2;

use std::sync::atomic::{AtomicU8, Ordering};

/// Whether the AVX2 layer kernels run: 0 not decided yet, 1 yes, 2 no.
static AVX2_STATE: AtomicU8 = AtomicU8::new(0);

/// Whether the per-layer processes use their AVX2 kernels (four layers at a time): on x86-64
/// CPUs with AVX2, unless the environment variable `CROPCRL_SIMD` is `off` (read once) or
/// [`set_simd_enabled`] said otherwise. Both paths give the same bits; only the speed differs.
#[inline]
pub fn avx2_enabled() -> bool {
    match AVX2_STATE.load(Ordering::Relaxed) {
        1 => true,
        2 => false,
        _ => {
            let on = avx2_supported() && std::env::var("CROPCRL_SIMD").map_or(true, |v| v != "off");
            AVX2_STATE.store(if on { 1 } else { 2 }, Ordering::Relaxed);
            on
        }
    }
}

/// Turn the AVX2 kernels on (where the CPU has AVX2) or off, for the whole process: to time
/// or compare the scalar path. Returns whether they are now on.
pub fn set_simd_enabled(on: bool) -> bool {
    let on = on && avx2_supported();
    AVX2_STATE.store(if on { 1 } else { 2 }, Ordering::Relaxed);
    on
}

fn avx2_supported() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// `2^(j/64)`, j = 0..64, correctly rounded (computed at 60 digits).
const EXP2_TABLE: [u64; 64] = [
    0x3ff0000000000000,
    0x3ff02c9a3e778061,
    0x3ff059b0d3158574,
    0x3ff0874518759bc8,
    0x3ff0b5586cf9890f,
    0x3ff0e3ec32d3d1a2,
    0x3ff11301d0125b51,
    0x3ff1429aaea92de0,
    0x3ff172b83c7d517b,
    0x3ff1a35beb6fcb75,
    0x3ff1d4873168b9aa,
    0x3ff2063b88628cd6,
    0x3ff2387a6e756238,
    0x3ff26b4565e27cdd,
    0x3ff29e9df51fdee1,
    0x3ff2d285a6e4030b,
    0x3ff306fe0a31b715,
    0x3ff33c08b26416ff,
    0x3ff371a7373aa9cb,
    0x3ff3a7db34e59ff7,
    0x3ff3dea64c123422,
    0x3ff4160a21f72e2a,
    0x3ff44e086061892d,
    0x3ff486a2b5c13cd0,
    0x3ff4bfdad5362a27,
    0x3ff4f9b2769d2ca7,
    0x3ff5342b569d4f82,
    0x3ff56f4736b527da,
    0x3ff5ab07dd485429,
    0x3ff5e76f15ad2148,
    0x3ff6247eb03a5585,
    0x3ff6623882552225,
    0x3ff6a09e667f3bcd,
    0x3ff6dfb23c651a2f,
    0x3ff71f75e8ec5f74,
    0x3ff75feb564267c9,
    0x3ff7a11473eb0187,
    0x3ff7e2f336cf4e62,
    0x3ff82589994cce13,
    0x3ff868d99b4492ed,
    0x3ff8ace5422aa0db,
    0x3ff8f1ae99157736,
    0x3ff93737b0cdc5e5,
    0x3ff97d829fde4e50,
    0x3ff9c49182a3f090,
    0x3ffa0c667b5de565,
    0x3ffa5503b23e255d,
    0x3ffa9e6b5579fdbf,
    0x3ffae89f995ad3ad,
    0x3ffb33a2b84f15fb,
    0x3ffb7f76f2fb5e47,
    0x3ffbcc1e904bc1d2,
    0x3ffc199bdd85529c,
    0x3ffc67f12e57d14b,
    0x3ffcb720dcef9069,
    0x3ffd072d4a07897c,
    0x3ffd5818dcfba487,
    0x3ffda9e603db3285,
    0x3ffdfc97337b9b5f,
    0x3ffe502ee78b3ff6,
    0x3ffea4afa2a490da,
    0x3ffefa1bee615a27,
    0x3fff50765b6e4540,
    0x3fffa7c1819e90d8,
];

/// 1.5 * 2^52: adding and subtracting it rounds a double of magnitude < 2^51 to an integer.
const ROUND_SHIFT: f64 = 6755399441055744.0;
/// ln 2 split so that `k * LN2_HI` is exact for |k| < 2^21 (fdlibm).
const LN2_HI: f64 = 6.93147180369123816490e-01;
const LN2_LO: f64 = 1.90821492927058770002e-10;

/// Cephes `atan` constants: tan(3 pi/8), the low bits of pi/4, and the rational minimax.
const TAN_3PI_8: f64 = 2.41421356237309504880;
const ATAN_MOREBITS: f64 = 6.123233995736765886130e-17;
const ATAN_P: [f64; 5] = [
    -8.750608600031904122785e-1,
    -1.615753718733365076637e1,
    -7.500855792314704667340e1,
    -1.228866684490136173410e2,
    -6.485021904942025371773e1,
];
const ATAN_Q: [f64; 5] = [
    2.485846490142306297962e1,
    1.650270098316988542046e2,
    4.328810604912902668951e2,
    4.853903996359136964868e2,
    1.945506571482613964425e2,
];

/// fdlibm `__ieee754_log` minimax coefficients Lg1..Lg7.
const LG: [f64; 7] = [
    6.666666666666735130e-01,
    3.999999999940941908e-01,
    2.857142874366239149e-01,
    2.222219843214978396e-01,
    1.818357216161805012e-01,
    1.531383769920937332e-01,
    1.479819860511658591e-01,
];

/// `e^x`, relative error < 5e-16 for |x| < 700 (`f64::exp` elsewhere, NaN included).
#[inline]
pub fn exp(x: f64) -> f64 {
    if !(x.abs() < 700.0) {
        return x.exp();
    }
    const INV_LN2_64: f64 = 64.0 / std::f64::consts::LN_2;
    // k = round(x 64 / ln 2): the low bits of the shifted sum hold it (|k| < 2^16).
    let shifted = x * INV_LN2_64 + ROUND_SHIFT;
    let k = (shifted.to_bits() as i64).wrapping_sub(ROUND_SHIFT.to_bits() as i64);
    let kd = shifted - ROUND_SHIFT;
    let r = (x - kd * (LN2_HI / 64.0)) - kd * (LN2_LO / 64.0);
    let p = r + r * r * (0.5 + r * (1.0 / 6.0 + r * (1.0 / 24.0 + r * (1.0 / 120.0))));
    let scale_bits = EXP2_TABLE[(k & 63) as usize].wrapping_add(((k >> 6) as u64) << 52);
    let scale = f64::from_bits(scale_bits);
    scale + scale * p
}

/// pi/2 in two parts (fdlibm rem_pio2: PIO2_1 has 33 bits, so k * PIO2_1 is exact).
const PIO2_1: f64 = 1.57079632673412561417e+00;
const PIO2_1T: f64 = 6.07710050650619224932e-11;
const TWO_OVER_PI: f64 = 6.36619772367581382433e-01;
/// fdlibm `__kernel_cos` coefficients.
const C1: f64 = 4.16666666666666019037e-02;
const C2: f64 = -1.38888888888741095749e-03;
const C3: f64 = 2.48015872894767294178e-05;
const C4: f64 = -2.75573143513906633035e-07;
const C5: f64 = 2.08757232129817482790e-09;
const C6: f64 = -1.13596475577881948265e-11;
/// fdlibm `__kernel_sin` coefficients.
const S1: f64 = -1.66666666666666324348e-01;
const S2: f64 = 8.33333333332248946124e-03;
const S3: f64 = -1.98412698298579493134e-04;
const S4: f64 = 2.75573137070700676789e-06;
const S5: f64 = -2.50507602534068634195e-08;
const S6: f64 = 1.58969099521155010221e-10;

/// `cos(x)`, absolute error < 3e-16 for |x| < 1e4 (`f64::cos` elsewhere).
#[inline]
pub fn cos(x: f64) -> f64 {
    if !(x.abs() < 1e4) {
        return x.cos();
    }
    let shifted = x * TWO_OVER_PI + ROUND_SHIFT;
    let k = (shifted.to_bits() as i64).wrapping_sub(ROUND_SHIFT.to_bits() as i64);
    let kd = shifted - ROUND_SHIFT;
    let r = (x - kd * PIO2_1) - kd * PIO2_1T;
    match k & 3 {
        0 => kernel_cos(r),
        1 => -kernel_sin(r),
        2 => -kernel_cos(r),
        _ => kernel_sin(r),
    }
}

/// fdlibm `__kernel_cos` on |r| <= pi/4 (tail-free form: the argument is one double).
#[inline]
fn kernel_cos(r: f64) -> f64 {
    let z = r * r;
    let w = z * z;
    let poly = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let one_minus_hz = 1.0 - hz;
    // The rounding error of 1 - hz, added back (fdlibm's w + (((1 - w) - hz) + z*r)).
    one_minus_hz + (((1.0 - one_minus_hz) - hz) + z * poly)
}

/// fdlibm `__kernel_sin` on |r| <= pi/4.
#[inline]
fn kernel_sin(r: f64) -> f64 {
    let z = r * r;
    let w = z * z;
    let poly = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * r;
    r + v * (S1 + z * poly)
}

/// `atan(x)` for every finite x (NaN gives NaN), relative error below 3e-16: Cephes `atan`
/// (S. L. Moshier, Cephes Math Library 1984-2000): reduction to |t| <= 0.66 by
/// `atan(x) = pi/2 + atan(-1/x)` above tan(3 pi/8) and `pi/4 + atan((x - 1)/(x + 1))` above
/// 0.66, then `t + t^3 P(t^2)/Q(t^2)` with a degree-4/5 rational minimax. The reduction is
/// written as one division of selected terms, so there is no unpredictable branch.
#[inline]
pub fn atan(x: f64) -> f64 {
    let a = x.abs();
    let (num, den, base, extra) = if a > TAN_3PI_8 {
        (-1.0, a, std::f64::consts::FRAC_PI_2, ATAN_MOREBITS)
    } else if a > 0.66 {
        (
            a - 1.0,
            a + 1.0,
            std::f64::consts::FRAC_PI_4,
            0.5 * ATAN_MOREBITS,
        )
    } else {
        (a, 1.0, 0.0, 0.0)
    };
    let t = num / den;
    let z = t * t;
    // Estrin's scheme: the same polynomials as Horner's, in half the dependent steps.
    let (z2, z4) = (z * z, z * z * (z * z));
    let (p, q) = (ATAN_P, ATAN_Q);
    let p = p[0] * z4 + ((p[1] * z + p[2]) * z2 + (p[3] * z + p[4]));
    let q = (z + q[0]) * z4 + ((q[1] * z + q[2]) * z2 + (q[3] * z + q[4]));
    let y = base + ((t * (z * p / q) + t) + extra);
    y.copysign(x)
}

/// `ln(x)` for finite x > 0 (`f64::ln` elsewhere), relative error below 3e-16 away from x = 1
/// (absolute below 1e-16 near it): fdlibm's `__ieee754_log` (Sun Microsystems 1993),
/// `x = 2^k (1 + f)` with `sqrt(2)/2 <= 1 + f < sqrt(2)`, `s = f / (2 + f)` and
/// `ln(1 + f) = f - s (f - R(s^2))` with its degree-14 minimax `R`.
#[inline]
pub fn ln(x: f64) -> f64 {
    if !(x >= f64::MIN_POSITIVE && x < f64::INFINITY) {
        return x.ln();
    }
    // Split off the exponent so that the mantissa m lies in [sqrt(2)/2, sqrt(2)).
    let bits = x.to_bits();
    let mut k = ((bits >> 52) as i64) - 1023;
    let mut m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    if m >= std::f64::consts::SQRT_2 {
        m *= 0.5;
        k += 1;
    }
    let f = m - 1.0;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (LG[1] + w * (LG[3] + w * LG[5]));
    let t2 = z * (LG[0] + w * (LG[2] + w * (LG[4] + w * LG[6])));
    let r = t2 + t1;
    let hfsq = 0.5 * f * f;
    let kd = k as f64;
    kd * LN2_HI - ((hfsq - (s * (hfsq + r) + kd * LN2_LO)) - f)
}

/// `x^y` as `exp(y ln x)` for x > 0 and |y ln x| < 700 (`f64::powf` elsewhere), relative
/// error below `4e-16 (1 + |y ln x|)` (the rounding of `y ln x` is magnified by its size).
#[inline]
pub fn pow(x: f64, y: f64) -> f64 {
    if !(x > 0.0) {
        return x.powf(y);
    }
    exp(y * ln(x))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Largest relative error of `fast` vs `reference` over `n` points of [lo, hi].
    fn max_rel_error(fast: fn(f64) -> f64, reference: fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
        let n = 200_000;
        let mut worst = 0.0_f64;
        for i in 0..=n {
            let x = lo + (hi - lo) * (i as f64 / n as f64);
            let (a, b) = (fast(x), reference(x));
            let err = if b == 0.0 {
                a.abs()
            } else {
                ((a - b) / b).abs()
            };
            assert!(err.is_finite(), "{x}: {a} vs {b}");
            worst = worst.max(err);
        }
        worst
    }

    #[test]
    fn exp_is_within_5e_16_of_std() {
        for (lo, hi) in [(-1.0, 1.0), (-45.0, 45.0), (-699.0, 699.0), (-0.01, 0.01)] {
            let e = max_rel_error(exp, f64::exp, lo, hi);
            assert!(e < 5e-16, "exp on [{lo}, {hi}]: {e:e}");
        }
        assert_eq!(exp(0.0), 1.0);
        assert!(exp(f64::NAN).is_nan());
        assert_eq!(exp(-1000.0), 0.0);
        assert_eq!(exp(1000.0), f64::INFINITY);
    }

    #[test]
    fn cos_is_within_3e_16_of_std_absolutely() {
        for (lo, hi) in [(-7.0, 7.0), (-100.0, 100.0)] {
            let n = 400_000;
            for i in 0..=n {
                let x = lo + (hi - lo) * (i as f64 / n as f64);
                let err = (cos(x) - x.cos()).abs();
                assert!(err < 3e-16, "cos({x}): {err:e}");
            }
        }
        assert_eq!(cos(0.0), 1.0);
        assert!(cos(f64::NAN).is_nan());
    }

    #[test]
    fn atan_is_within_3e_16_of_std() {
        for (lo, hi) in [
            (-1.0, 1.0),
            (-5.0, 20.0),
            (-1e4, 1e4),
            (0.6, 0.7),
            (2.4, 2.45),
        ] {
            let e = max_rel_error(atan, f64::atan, lo, hi);
            assert!(e < 3e-16, "atan on [{lo}, {hi}]: {e:e}");
        }
        assert_eq!(atan(0.0), 0.0);
        assert_eq!(atan(f64::INFINITY), std::f64::consts::FRAC_PI_2);
        assert!(atan(f64::NAN).is_nan());
    }

    #[test]
    fn ln_is_within_3e_16_of_std() {
        for (lo, hi) in [(1e-6, 0.9), (1.1, 50.0), (1e-300, 1e-290), (0.5, 2.0)] {
            let n = 200_000;
            for i in 0..=n {
                let x = lo + (hi - lo) * (i as f64 / n as f64);
                let (a, b) = (ln(x), x.ln());
                // relative error, or absolute near ln(1) = 0
                let err = (a - b).abs() / b.abs().max(1.0);
                assert!(err < 3e-16, "ln({x}): {a} vs {b}");
            }
        }
        assert_eq!(ln(1.0), 0.0);
        assert!(ln(0.0) == f64::NEG_INFINITY && ln(-1.0).is_nan() && ln(f64::NAN).is_nan());
    }

    #[test]
    fn pow_is_within_4e_16_times_the_exponent_of_std() {
        for y in [0.5, 1.16, 1.3, 1.66, 3.75, -0.7] {
            let n = 100_000;
            for i in 1..=n {
                let x = 1e-4 + (2.0 - 1e-4) * (i as f64 / n as f64);
                let (a, b) = (pow(x, y), x.powf(y));
                let bound = 4e-16 * (1.0 + (y * x.ln()).abs());
                assert!(((a - b) / b).abs() < bound, "{x}^{y}: {a} vs {b}");
            }
        }
        assert_eq!(pow(0.0, 1.2), 0.0);
        assert!(pow(-1.0, 0.5).is_nan());
    }
}
