//! Branch-free `exp`, `sigmoid` and `tanh` that the compiler can vectorise, plus the runtime
//! dispatch that compiles a loop once for AVX-512, once for AVX2+FMA and once for the baseline.

/// exp(x) to about 2 ulp for x in [-87, 88] (Cephes `expf`: range reduction by ln 2 and a
/// degree-6 polynomial); inputs outside are clamped, so the result is always finite.
#[inline(always)]
pub(crate) fn exp(x: f32) -> f32 {
    const LOG2E: f32 = std::f32::consts::LOG2_E;
    const C1: f32 = 0.693_359_4;
    const C2: f32 = -2.121_944_4e-4;
    // max/min (not clamp) also map NaN into the range, so the conversion below is defined
    #[allow(clippy::manual_clamp)] // clamp would keep NaN
    let x = x.max(-87.0).min(88.0);
    let fx = x * LOG2E + 0.5;
    // SAFETY: |fx| <= 128, representable in i32 (plain `as` would add saturation checks
    // that keep the loop from vectorising).
    let mut n = unsafe { fx.to_int_unchecked::<i32>() } as f32;
    if n > fx {
        n -= 1.0; // floor for negative values
    }
    let r = x - n * C1 - n * C2;
    let mut p = 1.987_569_1e-4_f32;
    p = p * r + 1.398_199_9e-3;
    p = p * r + 8.333_452e-3;
    p = p * r + 4.166_579_6e-2;
    p = p * r + 1.666_666_5e-1;
    p = p * r + 0.5;
    let poly = p * r * r + r + 1.0;
    // SAFETY: n is an integer in [-126, 128]
    let scale = f32::from_bits(((unsafe { n.to_int_unchecked::<i32>() } + 127) as u32) << 23);
    poly * scale
}

/// The logistic function 1 / (1 + e^-x).
#[inline(always)]
pub(crate) fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + exp(-x))
}

/// tanh(x) = 1 - 2 / (e^{2x} + 1), absolute error below 1e-7.
#[inline(always)]
pub(crate) fn tanh(x: f32) -> f32 {
    1.0 - 2.0 / (exp(2.0 * x) + 1.0)
}

/// Defines `pub(crate) fn $name(args)` that runs `$body` compiled for the best instruction set
/// the CPU has (AVX-512F, else AVX2+FMA, else the build's baseline).
macro_rules! dispatch_simd {
    ($(#[$meta:meta])* fn $name:ident($($arg:ident : $ty:ty),* $(,)?) $body:block) => {
        $(#[$meta])*
        #[allow(clippy::too_many_arguments)]
        pub(crate) fn $name($($arg: $ty),*) {
            #[inline(always)]
            #[allow(clippy::too_many_arguments)]
            fn generic($($arg: $ty),*) $body
            #[cfg(target_arch = "x86_64")]
            {
                #[allow(clippy::too_many_arguments)]
                #[target_feature(enable = "avx512f,avx2,fma")]
                unsafe fn avx512($($arg: $ty),*) { generic($($arg),*) }
                #[allow(clippy::too_many_arguments)]
                #[target_feature(enable = "avx2,fma")]
                unsafe fn avx2($($arg: $ty),*) { generic($($arg),*) }
                if std::arch::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the CPU supports the features the function was compiled for.
                    return unsafe { avx512($($arg),*) };
                }
                if std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
                {
                    // SAFETY: as above.
                    return unsafe { avx2($($arg),*) };
                }
            }
            generic($($arg),*)
        }
    };
}
pub(crate) use dispatch_simd;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_sigmoid_tanh_match_std() {
        let mut worst_exp_rel = 0.0f32;
        let mut worst_abs = 0.0f32;
        for i in -20_000..=20_000 {
            let x = i as f32 * 0.004; // [-80, 80]
            let e = exp(x);
            let want = x.exp();
            worst_exp_rel = worst_exp_rel.max(((e - want) / want).abs());
            let small = x / 8.0;
            worst_abs = worst_abs.max((sigmoid(small) - 1.0 / (1.0 + (-small).exp())).abs());
            worst_abs = worst_abs.max((tanh(small) - small.tanh()).abs());
        }
        assert!(worst_exp_rel < 5e-7, "exp relative error {worst_exp_rel}");
        assert!(worst_abs < 3e-7, "sigmoid/tanh absolute error {worst_abs}");
        assert_eq!(tanh(100.0), 1.0);
        assert_eq!(tanh(-100.0), -1.0);
        assert!(sigmoid(-1000.0) >= 0.0 && sigmoid(1000.0) == 1.0);
    }
}
