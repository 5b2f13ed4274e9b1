//! Per-layer quantities of the soil processes that depend only on the static layer properties,
//! computed once per simulation (they live in the shared, `Arc`'d set-up, not in the per-step
//! state). Each value is the very expression the process would evaluate every day, so using
//! them changes no result; it only saves the `powf`/`exp`/`ln` calls.
//!
//! The processes' public functions that take only [`SoilLayers`] build these on the fly; the
//! engine passes its precomputed copy to the `*_with` variants.

use crate::nitrification::porosity;
use crate::simulation::MAX_LAYERS;
use crate::soil_layers::SoilLayers;

/// Static per-layer constants of soil water, temperature and N processes.
#[derive(Debug, Clone, PartialEq)]
pub struct SoilConstants {
    /// Soil porosity as DSSAT SOILDYN sets it (`nitrification::porosity`).
    pub porosity: [f64; MAX_LAYERS],
    /// DayCent inter-aggregate porosity, porosity - DUL.
    pub inter_por: [f64; MAX_LAYERS],
    /// DayCent diffusivity term `inter_por ^ (0.5 inter_por + 1.16)` (tp4 = 1 - it, and the
    /// tp6 of a layer at or below DUL).
    pub inter_por_pow: [f64; MAX_LAYERS],
    /// Nitrification pH factor `min(1, 0.33 pH - 1.36)` (SoilNi PHFACT).
    pub nitrification_ph_factor: [f64; MAX_LAYERS],
    /// Organic matter decomposition pH factor (SoilOrg PHMIN).
    pub decay_ph_factor: [f64; MAX_LAYERS],
    /// Air-dry water content of the decomposition water factor
    /// ([`decay_air_dry`](crate::organic_matter::decay_air_dry)).
    pub decay_air_dry: [f64; MAX_LAYERS],
    /// Layer mid depth, cm (`bottom - thickness / 2`).
    pub mid_cm: [f64; MAX_LAYERS],
    /// Suleiman-Ritchie evaporation coefficient of a wet profile, `0.26 mid^-0.70`.
    pub esr_wet_coef: [f64; MAX_LAYERS],
    /// Suleiman-Ritchie coefficient of a dry profile, `(0.5 + 0.24 DUL) mid^(-2.04 + 0.20 DUL)`.
    pub esr_dry_coef: [f64; MAX_LAYERS],
    /// Suleiman-Ritchie top-layer water below which a wet profile is "intermediate".
    pub esr_threshold: f64,
    /// Soil temperature (STEMP): depth of each layer's centre, negated, mm.
    pub st_neg_mid_mm: [f64; MAX_LAYERS],
    /// STEMP damping: maximum damping depth DP (mm), ln(500 / DP), WW, depth-summed LL (cm).
    pub st_dp_mm: f64,
    pub st_b: f64,
    pub st_ww: f64,
    pub st_tll_cm: f64,
}

impl SoilConstants {
    /// The constants of `layers`.
    pub fn new(layers: &SoilLayers) -> SoilConstants {
        let z = [0.0; MAX_LAYERS];
        let mut c = SoilConstants {
            porosity: z,
            inter_por: z,
            inter_por_pow: z,
            nitrification_ph_factor: z,
            decay_ph_factor: z,
            decay_air_dry: z,
            mid_cm: z,
            esr_wet_coef: z,
            esr_dry_coef: z,
            esr_threshold: 0.0,
            st_neg_mid_mm: z,
            st_dp_mm: 0.0,
            st_b: 0.0,
            st_ww: 0.0,
            st_tll_cm: 0.0,
        };
        let n = layers.n.min(MAX_LAYERS);
        let mut depth_mid_mm = 0.0;
        for l in 0..n {
            let dul = layers.dul[l];
            let p = porosity(layers.bulk_density[l], dul, layers.sat[l]);
            c.porosity[l] = p;
            c.inter_por[l] = p - dul;
            c.inter_por_pow[l] = c.inter_por[l].max(0.0).powf(0.5 * c.inter_por[l] + 1.16);
            c.nitrification_ph_factor[l] = (0.33 * layers.ph[l] - 1.36).min(1.0);
            c.decay_ph_factor[l] = (layers.ph[l] / 3.0 - 1.1).clamp(0.0, 1.0);
            c.decay_air_dry[l] = crate::organic_matter::decay_air_dry(layers, l);
            let mid = layers.bottom_cm[l] - layers.thickness_cm[l] / 2.0;
            c.mid_cm[l] = mid;
            c.esr_wet_coef[l] = 0.26 * mid.powf(-0.70);
            let a = 0.5 + 0.24 * dul;
            let b = -2.04 + 0.20 * dul;
            c.esr_dry_coef[l] = a * mid.powf(b);
            let dl_mm = layers.thickness_cm[l] * 10.0;
            c.st_neg_mid_mm[l] = -(depth_mid_mm + dl_mm / 2.0);
            depth_mid_mm += dl_mm;
        }
        if n > 0 {
            let dul1 = layers.dul[0];
            c.esr_threshold =
                0.275 * dul1 + 1.165 * dul1 * dul1 + 1.2 * dul1.powf(3.75) * c.mid_cm[0];
            let depth_sum = |f: &dyn Fn(usize) -> f64| -> f64 {
                (0..n).map(|l| f(l) * layers.thickness_cm[l]).sum()
            };
            let tbd = depth_sum(&|l| layers.bulk_density[l]);
            c.st_tll_cm = depth_sum(&|l| layers.ll[l]);
            let abd = tbd / layers.depth_cm();
            let fx = abd / (abd + 686.0 * (-5.63 * abd).exp());
            c.st_dp_mm = 1000.0 + 2500.0 * fx;
            c.st_ww = 0.356 - 0.144 * abd;
            c.st_b = (500.0 / c.st_dp_mm).ln();
        }
        c
    }
}
