//! [`OrganicMatter::decompose_layer`](super::OrganicMatter) four layers at a time with AVX2:
//! the same operations lane by lane (branches become blends), so the same bits; the tests
//! compare them. A layer whose residue C:N is above the critical 25 needs the C:N factor's
//! `exp` (libm) and is decomposed by the scalar code, as is any lane past the last layer.

use super::{
    layer_factors, OrganicMatter, CRITICAL_CN, FOM_C_FRACTION, FOM_DECAY_RATE,
    FOM_MIN_DECOMPOSING_KG_HA, FOM_N_REQUIRED, FOM_TO_HUMUS, HUMUS_DECAY_RATE,
};
use crate::fast_math::avx2::{clamp, lanes, load_layers as load, splat, store_layers};
use crate::simulation::MAX_LAYERS;
use crate::soil_constants::SoilConstants;
use crate::soil_layers::SoilLayers;
use std::arch::x86_64::*;

/// What the decay factors of a layer are computed from.
pub(super) struct LayerSoil<'a> {
    pub layers: &'a SoilLayers,
    pub consts: &'a SoilConstants,
    pub sw: &'a [f64; MAX_LAYERS],
    pub st_c: &'a [f64; MAX_LAYERS],
}

/// `decay_water_factor` and `decay_temperature_factor` of a group, lane by lane.
#[inline(always)]
unsafe fn factors(soil: &LayerSoil, first: usize) -> (__m256d, __m256d) {
    let sw = load(soil.sw, first);
    let dul = load(&soil.layers.dul, first);
    let sat = load(&soil.layers.sat, first);
    let air_dry = load(&soil.consts.decay_air_dry, first);
    let below = _mm256_div_pd(_mm256_sub_pd(sw, air_dry), _mm256_sub_pd(dul, air_dry));
    let above = _mm256_sub_pd(
        splat(1.0),
        _mm256_div_pd(
            _mm256_mul_pd(splat(0.5), _mm256_sub_pd(sw, dul)),
            _mm256_sub_pd(sat, dul),
        ),
    );
    let water = clamp(
        _mm256_blendv_pd(above, below, _mm256_cmp_pd(sw, dul, _CMP_LE_OQ)),
        0.0,
        1.0,
    );
    let st = load(soil.st_c, first);
    let warm = clamp(
        _mm256_div_pd(_mm256_sub_pd(st, splat(5.0)), splat(30.0)),
        0.0,
        1.0,
    );
    let temperature = _mm256_blendv_pd(
        warm,
        _mm256_setzero_pd(),
        _mm256_cmp_pd(st, splat(5.0), _CMP_LT_OQ),
    );
    (water, temperature)
}

/// Decompose layers `0..n` with the decay factors of `soil` and the start-of-day mineral N,
/// writing each layer's net N release into `net`. Groups of four layers are read whole from
/// the fixed arrays (`MAX_LAYERS` is a multiple of 4); lanes past `n` are computed and
/// dropped.
///
/// # Safety
/// Needs AVX2.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn decompose(
    om: &mut OrganicMatter,
    n: usize,
    soil: &LayerSoil,
    mineral_n_kg_ha: &[f64; MAX_LAYERS],
    net: &mut [f64; MAX_LAYERS],
) {
    for first in (0..n.min(MAX_LAYERS)).step_by(4) {
        let lanes_used = (n - first).min(4);
        let (water, temperature) = factors(soil, first);
        let mineral = _mm256_max_pd(load(mineral_n_kg_ha, first), _mm256_setzero_pd());
        let out = Lanes::compute(
            [0, 1, 2].map(|i| load(&om.fom_kg_ha[i], first)),
            load(&om.fom_n_kg_ha, first),
            load(&om.humus_c_kg_ha, first),
            load(&om.humus_n_kg_ha, first),
            water,
            temperature,
            load(&soil.consts.decay_ph_factor, first),
            mineral,
            splat(om.mineralization_factor),
        );
        if lanes_used == 4 && out.slow == 0 {
            let store = |a: &mut [f64; MAX_LAYERS], v: __m256d| store_layers(a, first, v);
            for (pool, v) in om.fom_kg_ha.iter_mut().zip(out.pools) {
                store(pool, v);
            }
            store(&mut om.fom_n_kg_ha, out.fon);
            store(&mut om.humus_c_kg_ha, out.humus_c);
            store(&mut om.humus_n_kg_ha, out.humus_n);
            store(net, out.net);
            continue;
        }
        let pools = out.pools.map(|v| lanes(v));
        let (fon, hc, hn, released) = (
            lanes(out.fon),
            lanes(out.humus_c),
            lanes(out.humus_n),
            lanes(out.net),
        );
        for i in 0..lanes_used {
            let l = first + i;
            if out.slow & (1 << i) != 0 {
                let f = layer_factors(soil.layers, soil.consts, soil.sw, soil.st_c, l);
                net[l] = om.decompose_layer(l, f, mineral_n_kg_ha[l].max(0.0));
            } else {
                for (pool, v) in om.fom_kg_ha.iter_mut().zip(&pools) {
                    pool[l] = v[i];
                }
                om.fom_n_kg_ha[l] = fon[i];
                om.humus_c_kg_ha[l] = hc[i];
                om.humus_n_kg_ha[l] = hn[i];
                net[l] = released[i];
            }
        }
    }
}

/// The new pools of four layers, their net N release and the lanes left to the scalar code.
struct Lanes {
    pools: [__m256d; 3],
    fon: __m256d,
    humus_c: __m256d,
    humus_n: __m256d,
    net: __m256d,
    slow: i32,
}

impl Lanes {
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    unsafe fn compute(
        p: [__m256d; 3],
        fon: __m256d,
        hc: __m256d,
        hn: __m256d,
        water: __m256d,
        temperature: __m256d,
        ph: __m256d,
        mineral: __m256d,
        minf: __m256d,
    ) -> Lanes {
        let zero = _mm256_setzero_pd();
        let rate = FOM_DECAY_RATE.map(|r| splat(r));
        let fom = _mm256_add_pd(_mm256_add_pd(p[0], p[1]), p[2]);
        let has_fom = _mm256_cmp_pd(fom, splat(1e-3), _CMP_GE_OQ);
        let humus_water = _mm256_blendv_pd(
            splat(1.0),
            clamp(_mm256_add_pd(water, splat(0.25)), 0.0, 1.0),
            has_fom,
        );
        // C:N of the residue with the layer's mineral N; above 25 the scalar code's exp.
        let fon_mineral = _mm256_add_pd(fon, mineral);
        let cn = _mm256_blendv_pd(
            splat(CRITICAL_CN),
            _mm256_div_pd(_mm256_mul_pd(splat(FOM_C_FRACTION), fom), fon_mineral),
            _mm256_cmp_pd(fon_mineral, splat(1e-6), _CMP_GT_OQ),
        );
        let needs_exp = _mm256_and_pd(has_fom, _mm256_cmp_pd(cn, splat(CRITICAL_CN), _CMP_NLE_UQ));
        let slow = _mm256_movemask_pd(needs_exp);
        // (cn_factor is 1 on the lanes kept here.)
        let decay = _mm256_blendv_pd(
            _mm256_mul_pd(_mm256_mul_pd(temperature, water), splat(1.0)),
            zero,
            _mm256_cmp_pd(fom, splat(FOM_MIN_DECOMPOSING_KG_HA), _CMP_LT_OQ),
        );
        let weighted = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(p[0], rate[0]), _mm256_mul_pd(p[1], rate[1])),
            _mm256_mul_pd(p[2], rate[2]),
        );
        let fom_frac = _mm256_div_pd(_mm256_mul_pd(decay, weighted), fom);
        let n_gap = _mm256_sub_pd(splat(FOM_N_REQUIRED), _mm256_div_pd(fon, fom));
        let immobilized = _mm256_max_pd(_mm256_mul_pd(_mm256_mul_pd(fom_frac, fom), n_gap), zero);
        // Immobilization limited to the mineral N.
        let over = _mm256_cmp_pd(immobilized, mineral, _CMP_GT_OQ);
        let reduce = _mm256_div_pd(mineral, immobilized);
        let immobilized = _mm256_and_pd(has_fom, _mm256_blendv_pd(immobilized, mineral, over));
        let fom_frac = _mm256_and_pd(
            has_fom,
            _mm256_blendv_pd(fom_frac, _mm256_mul_pd(fom_frac, reduce), over),
        );
        let decay = _mm256_blendv_pd(decay, _mm256_mul_pd(decay, reduce), over);
        let lost: [__m256d; 3] = std::array::from_fn(|i| {
            _mm256_and_pd(has_fom, _mm256_mul_pd(_mm256_mul_pd(p[i], decay), rate[i]))
        });
        let fom_lost = _mm256_add_pd(_mm256_add_pd(lost[0], lost[1]), lost[2]);
        let d_fon = _mm256_sub_pd(immobilized, _mm256_mul_pd(fom_frac, fon));
        let humus_frac = _mm256_mul_pd(
            _mm256_mul_pd(
                _mm256_mul_pd(
                    _mm256_mul_pd(splat(HUMUS_DECAY_RATE), temperature),
                    humus_water,
                ),
                minf,
            ),
            ph,
        );
        let neg_humus_frac = _mm256_xor_pd(humus_frac, splat(-0.0));
        let d_hc = _mm256_add_pd(
            _mm256_mul_pd(neg_humus_frac, hc),
            _mm256_mul_pd(splat(FOM_TO_HUMUS * FOM_C_FRACTION), fom_lost),
        );
        let d_hn = _mm256_add_pd(
            _mm256_mul_pd(neg_humus_frac, hn),
            _mm256_mul_pd(_mm256_mul_pd(splat(FOM_TO_HUMUS), fom_frac), fon),
        );
        Lanes {
            pools: std::array::from_fn(|i| _mm256_max_pd(_mm256_sub_pd(p[i], lost[i]), zero)),
            fon: _mm256_add_pd(fon, d_fon),
            humus_c: _mm256_add_pd(hc, d_hc),
            humus_n: _mm256_add_pd(hn, d_hn),
            net: _mm256_xor_pd(_mm256_add_pd(d_fon, d_hn), splat(-0.0)),
            slow,
        }
    }
}
