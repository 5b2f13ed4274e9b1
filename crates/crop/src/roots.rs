//! CERES-Maize root depth and root length density (DSSAT 4.8 `MZ_ROOTGR`).

use crate::fast_math;
use crate::simulation::MAX_LAYERS;
use crate::soil_layers::SoilLayers;

#[cfg(target_arch = "x86_64")]
mod avx2;

/// Largest root length density, cm/cm3 (CERES-Maize MZ_ROOTS.for, `AMIN1(RLV(L), 4.0)`).
pub const MAX_RLV_CM_CM3: f64 = 4.0;

/// Root system state: depth and RLV per computational layer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Roots {
    /// Rooting depth RTDEP, cm.
    pub depth_cm: f64,
    /// Root length density RLV, cm root / cm3 soil.
    pub rlv_cm_cm3: [f64; MAX_LAYERS],
}

/// Soil state the roots respond to.
pub struct RootSoil<'a> {
    pub layers: &'a SoilLayers,
    pub sw: &'a [f64; MAX_LAYERS],
    /// Mineral N (NO3 + NH4) per layer, ppm.
    pub mineral_n_ppm: &'a [f64; MAX_LAYERS],
}

impl Roots {
    pub fn new() -> Roots {
        Roots {
            depth_cm: 0.0,
            rlv_cm_cm3: [0.0; MAX_LAYERS],
        }
    }

    /// Emergence: 0.2 cm root per plant spread evenly in each layer down to RTDEP.
    pub fn initialize_at_emergence(&mut self, layers: &SoilLayers, plants_m2: f64) {
        self.rlv_cm_cm3 = [0.0; MAX_LAYERS];
        let mut cumdep = 0.0;
        for l in 0..layers.n.min(MAX_LAYERS) {
            let dlayr = layers.thickness_cm[l];
            cumdep += dlayr;
            self.rlv_cm_cm3[l] = 0.20 * plants_m2 / dlayr;
            if cumdep > self.depth_cm || l == layers.n - 1 {
                self.rlv_cm_cm3[l] *= 1.0 - (cumdep - self.depth_cm) / dlayr;
                self.rlv_cm_cm3[l] = self.rlv_cm_cm3[l].max(0.0);
                break;
            }
        }
    }

    /// One day of root growth. `root_growth_g` is GRORT (g/plant/day), `rlwr` 1e4 cm/g.
    /// The stage argument is kept for callers; DSSAT 4.8 turns roots over in every stage.
    #[allow(clippy::too_many_arguments)]
    pub fn grow(
        &mut self,
        soil: &RootSoil,
        root_growth_g: f64,
        rlwr: f64,
        plants_m2: f64,
        dtt: f64,
        tt_since_germination: f64,
        swfac: f64,
        _istage: u8,
        pormin: f64,
    ) {
        if root_growth_g <= 0.0001 {
            return;
        }
        let layers = soil.layers;
        // New root length, cm root / cm2 ground.
        let rl_new = root_growth_g * rlwr * plants_m2;
        let (swdf_all, rldf_all) = growth_factors(layers, soil.sw, soil.mineral_n_ppm);
        let mut rldf = [0.0; MAX_LAYERS];
        let mut cumdep = 0.0;
        let mut last = 0;
        let mut swdf = 1.0;
        let mut l = 0;
        while cumdep < self.depth_cm && l < layers.n {
            cumdep += layers.thickness_cm[l];
            swdf = swdf_all[l];
            rldf[l] = rldf_all[l];
            last = l;
            l += 1;
        }
        // Waterlogging in the deepest rooted layer reduces survival (WDB 2003).
        let air = layers.sat[last] - soil.sw[last];
        let swexf = if air < pormin {
            (air / pormin).min(1.0)
        } else {
            1.0
        };
        let survival = (1.0 - 0.1 * (1.0 - swexf)).min(1.0);
        // Root front advance (JTR 1994): 0.1 cm per °C·d in the first 275 °C·d after
        // germination, 0.2 later, slowed by drought and by the layer's root growth factor.
        let rate = if tt_since_germination < 275.0 {
            0.1
        } else {
            0.2
        };
        self.depth_cm += dtt
            * rate
            * (layers.srgf[last] * (swfac * 2.0).min(swdf))
                .max(0.0)
                .sqrt();
        self.depth_cm = self.depth_cm.min(layers.depth_cm());
        let th = layers.thickness_cm[last];
        rldf[last] *= 1.0 - (cumdep - self.depth_cm) / th;
        let total: f64 = rldf[..=last].iter().sum();
        if total >= rl_new * 0.00001 {
            let rnlf = rl_new / total;
            update_rlv(
                &mut self.rlv_cm_cm3,
                &rldf,
                &layers.thickness_cm,
                last,
                rnlf,
                survival,
            );
        }
    }
}

/// Dry-soil factor SWDF and root length distribution factor RLDF of every layer (MZ_ROOTGR):
/// roots slow below 25 % of the extractable water, and with little mineral N (Jones & Kiniry
/// 1986, min 0.01); RLDF = min(SWDF, RNFAC) * SRGF * DLAYR. Four layers at a time with AVX2.
fn growth_factors(
    layers: &SoilLayers,
    sw: &[f64; MAX_LAYERS],
    mineral_n_ppm: &[f64; MAX_LAYERS],
) -> ([f64; MAX_LAYERS], [f64; MAX_LAYERS]) {
    let n = layers.n.min(MAX_LAYERS);
    #[cfg(target_arch = "x86_64")]
    {
        if fast_math::avx2_enabled() {
            // SAFETY: `avx2_enabled` implies the CPU supports AVX2.
            return unsafe { avx2::growth_factors(n, layers, sw, mineral_n_ppm) };
        }
    }
    let (mut swdf, mut rldf) = ([0.0; MAX_LAYERS], [0.0; MAX_LAYERS]);
    for l in 0..n {
        (swdf[l], rldf[l]) = layer_growth_factors_scalar(layers, sw[l], mineral_n_ppm[l], l);
    }
    (swdf, rldf)
}

/// One layer of [`growth_factors`].
fn layer_growth_factors_scalar(
    layers: &SoilLayers,
    sw: f64,
    mineral_n_ppm: f64,
    l: usize,
) -> (f64, f64) {
    let esw = layers.dul[l] - layers.ll[l];
    let swdf = if sw - layers.ll[l] < 0.25 * esw {
        (4.0 * (sw - layers.ll[l]) / esw).max(0.0)
    } else {
        1.0
    };
    // The inline exp (within 1 ulp of std) only reaches the RLV, truncated to 0.001 below.
    let rnfac = (1.0 - 1.17 * fast_math::exp(-0.15 * mineral_n_ppm)).max(0.01);
    (
        swdf,
        swdf.min(rnfac) * layers.srgf[l] * layers.thickness_cm[l],
    )
}

/// The day's RLV of layers `0..=last` (MZ_ROOTS): new length `rldf * rnlf / DLAYR` less
/// 0.5 %/day turnover, in every stage, times `survival`; DSSAT rounds RLV down to 0.001 and
/// keeps it within 0..4 cm/cm3. Four layers at a time with AVX2.
fn update_rlv(
    rlv: &mut [f64; MAX_LAYERS],
    rldf: &[f64; MAX_LAYERS],
    thickness_cm: &[f64; MAX_LAYERS],
    last: usize,
    rnlf: f64,
    survival: f64,
) {
    #[cfg(target_arch = "x86_64")]
    {
        if fast_math::avx2_enabled() {
            // SAFETY: `avx2_enabled` implies the CPU supports AVX2.
            unsafe { avx2::update_rlv(rlv, rldf, thickness_cm, last, rnlf, survival) };
            return;
        }
    }
    for l in 0..(last + 1).min(MAX_LAYERS) {
        let old = rlv[l];
        let mut v = old + rldf[l] * rnlf / thickness_cm[l] - 0.005 * old;
        v *= survival;
        v = trunc(v * 1000.0) / 1000.0;
        rlv[l] = v.clamp(0.0, MAX_RLV_CM_CM3);
    }
}

/// `f64::trunc` without the libm call (x86-64's baseline has no rounding instruction): the
/// conversion to an integer truncates toward zero, exactly for |x| < 2^52 (larger values are
/// integers already); the sign of a zero result follows `x`, as `trunc` keeps it.
fn trunc(x: f64) -> f64 {
    if x.abs() < 4_503_599_627_370_496.0 {
        ((x as i64) as f64).copysign(x)
    } else {
        x
    }
}

impl Default for Roots {
    fn default() -> Self {
        Roots::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_root_growth_is_the_scalar_one_bit_for_bit() {
        if !std::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 on this CPU: the AVX2 root kernels are not used here");
            return;
        }
        let layers =
            SoilLayers::from_profile(&crate::inputs::soil_profile::SoilProfile::isuv950008())
                .unwrap();
        let mut rng = rand::rngs::StdRng::seed_from_u64(7u64);
        let mut next = || rng.random::<f64>();
        for _ in 0..2000 {
            let sw: [f64; MAX_LAYERS] = std::array::from_fn(|_| 0.5 * next());
            // Mineral N from none to far beyond the fast exp range.
            let ppm: [f64; MAX_LAYERS] =
                std::array::from_fn(|_| [0.0, 3.0, 80.0, 9e3][(next() * 4.0) as usize] * next());
            // SAFETY: AVX2 is available (checked above).
            let (swdf, rldf) = unsafe { avx2::growth_factors(layers.n, &layers, &sw, &ppm) };
            for l in 0..layers.n {
                let (s, r) = layer_growth_factors_scalar(&layers, sw[l], ppm[l], l);
                assert_eq!(
                    (swdf[l].to_bits(), rldf[l].to_bits()),
                    (s.to_bits(), r.to_bits())
                );
            }
            let rlv0: [f64; MAX_LAYERS] = std::array::from_fn(|_| 4.5 * next() - 0.2);
            let (last, rnlf, survival) =
                ((next() * 11.0) as usize, 3.0 * next(), 0.9 + 0.1 * next());
            let (mut a, mut b) = (rlv0, rlv0);
            // SAFETY: AVX2 is available (checked above).
            unsafe { avx2::update_rlv(&mut a, &rldf, &layers.thickness_cm, last, rnlf, survival) };
            for l in 0..=last {
                let old = b[l];
                let mut v = old + rldf[l] * rnlf / layers.thickness_cm[l] - 0.005 * old;
                v *= survival;
                v = trunc(v * 1000.0) / 1000.0;
                b[l] = v.clamp(0.0, MAX_RLV_CM_CM3);
            }
            assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "last {last}");
        }
    }

    #[test]
    fn inline_trunc_is_f64_trunc_bit_for_bit() {
        let mut x = 1e-310_f64;
        while x < 1e300 {
            for v in [x, -x, x + 0.5, -(x + 0.5), x * 1000.0 + 0.999] {
                assert_eq!(trunc(v).to_bits(), v.trunc().to_bits(), "{v}");
            }
            x *= 1.37;
        }
        for v in [
            0.0,
            -0.0,
            4503599627370495.5,
            -4503599627370495.5,
            f64::INFINITY,
            f64::MIN,
        ] {
            assert_eq!(trunc(v).to_bits(), v.trunc().to_bits(), "{v}");
        }
        assert!(trunc(f64::NAN).is_nan());
    }
    use crate::inputs::soil_profile::{SoilLayerInput, SoilProfile};

    fn layers() -> SoilLayers {
        let layer = |bottom_cm| SoilLayerInput {
            bottom_cm,
            ll: 0.1,
            dul: 0.3,
            sat: 0.45,
            srgf: 1.0,
            ksat_cm_h: None,
            bulk_density_g_cm3: 1.3,
            org_carbon_pct: 1.0,
            clay_pct: None,
            silt_pct: None,
            coarse_pct: None,
            total_n_pct: None,
            ph_water: None,
            ph_buffer: None,
            cec_cmol_kg: None,
        };
        let p = SoilProfile {
            id: "T".into(),
            description: String::new(),
            albedo: 0.13,
            slu1_mm: 6.0,
            drainage_rate: 0.5,
            runoff_curve: 70.0,
            mineralization_factor: 1.0,
            fertility_factor: 1.0,
            lat_deg: None,
            repaired: Vec::new(),
            layers: vec![layer(30.0), layer(60.0), layer(100.0)],
        };
        SoilLayers::from_profile(&p).unwrap()
    }

    #[test]
    fn new_root_length_is_conserved_and_depth_advances() {
        let layers = layers();
        let mut r = Roots::new();
        r.depth_cm = 10.0;
        r.initialize_at_emergence(&layers, 7.5);
        let sw = [0.3; MAX_LAYERS];
        let n = [20.0; MAX_LAYERS];
        let soil = RootSoil {
            layers: &layers,
            sw: &sw,
            mineral_n_ppm: &n,
        };
        let before: f64 = (0..layers.n)
            .map(|l| r.rlv_cm_cm3[l] * layers.thickness_cm[l])
            .sum();
        r.grow(&soil, 1.0, 0.98, 7.5, 15.0, 500.0, 1.0, 2, 0.05);
        let after: f64 = (0..layers.n)
            .map(|l| r.rlv_cm_cm3[l] * layers.thickness_cm[l])
            .sum();
        assert!((r.depth_cm - 13.0).abs() < 1e-9);
        // 1 g/plant * 0.98 * 7.5 = 7.35 cm/cm2, less rounding per layer.
        assert!((after - before - 7.35).abs() < 0.05, "{}", after - before);
        assert!(r.rlv_cm_cm3[3] == 0.0);
    }

    #[test]
    fn dry_soil_stops_root_front() {
        let layers = layers();
        let mut r = Roots::new();
        r.depth_cm = 10.0;
        r.initialize_at_emergence(&layers, 7.5);
        let sw = [0.1; MAX_LAYERS];
        let n = [20.0; MAX_LAYERS];
        let soil = RootSoil {
            layers: &layers,
            sw: &sw,
            mineral_n_ppm: &n,
        };
        r.grow(&soil, 1.0, 0.98, 7.5, 15.0, 500.0, 1.0, 2, 0.05);
        assert!((r.depth_cm - 10.0).abs() < 1e-9);
    }

    #[test]
    fn root_length_density_turns_over_and_is_capped() {
        let layers = layers();
        let mut r = Roots::new();
        r.depth_cm = 100.0;
        r.rlv_cm_cm3[0] = 3.99;
        r.rlv_cm_cm3[1] = 1.0;
        // Dry layers get no new roots (SWDF = 0), so layer 2 only turns over, even before
        // silking; layer 1 gets all new roots and stops at 4 cm/cm3.
        let mut sw = [0.1; MAX_LAYERS];
        sw[0] = 0.3;
        let n = [20.0; MAX_LAYERS];
        let soil = RootSoil {
            layers: &layers,
            sw: &sw,
            mineral_n_ppm: &n,
        };
        r.grow(&soil, 1.0, 0.98, 7.5, 15.0, 500.0, 1.0, 3, 0.05);
        assert_eq!(r.rlv_cm_cm3[0], MAX_RLV_CM_CM3);
        assert!(
            (r.rlv_cm_cm3[1] - 0.995).abs() < 1e-9,
            "{}",
            r.rlv_cm_cm3[1]
        );
    }
}
