//! Soil organic matter and fresh residue decomposition: mineralization/immobilization.
//!
//! CERES/Godwin soil organic matter (DSSAT-CSM `Soil/CERES_OrganicMatter/SoilOrg.for`, MESOM G;
//! Godwin & Jones 1991, ASA Monograph 31). Two kinds of pool per layer:
//! - fresh organic matter (FOM) in three fractions, carbohydrate, cellulose and lignin, each with
//!   its own potential decay rate, plus the N it holds (FON);
//! - stable humus, as C and N (C:N 10 when the soil gives no total N).
//!
//! Decay is the potential rate times temperature, water and C:N factors. 20 % of the decomposed
//! FOM (and of its N) goes to humus, the rest to CO2; humus decays at `DMINR * SLNF`. Net N
//! released is added to NH4 by the caller; net immobilization is taken from mineral N.
//! Every transfer is between pools, so organic N + returned mineral N is conserved exactly.

use crate::simulation::MAX_LAYERS;
use crate::soil_constants::SoilConstants;
use crate::soil_layers::SoilLayers;

#[cfg(target_arch = "x86_64")]
mod avx2;

/// Potential daily decay rates of the FOM fractions (carbohydrate, cellulose, lignin), 1/d
/// (SoilOrg: RDCHO, RDCEL, RDLIG).
const FOM_DECAY_RATE: [f64; 3] = [0.2, 0.05, 0.0095];
/// Potential daily decay rate of humus, 1/d (IPSOIL DMINR).
const HUMUS_DECAY_RATE: f64 = 8.3e-5;
/// Carbon fraction of FOM dry matter (SoilOrg FOMCFrac).
const FOM_C_FRACTION: f64 = 0.4;
/// Humus C:N ratio used when the soil gives no total N (SoilOrg_init).
const HUMUS_CN_RATIO: f64 = 10.0;
/// Critical C:N ratio of decomposing FOM (CNRF).
const CRITICAL_CN: f64 = 25.0;
/// N concentration decomposing FOM needs; below it, mineral N is immobilized (REQN, non-flooded).
const FOM_N_REQUIRED: f64 = 0.02;
/// Fraction of decomposed FOM (C and N) that becomes humus.
const FOM_TO_HUMUS: f64 = 0.2;
/// FOM below this, kg/ha, does not decompose (SoilOrg DECFACT = 0).
const FOM_MIN_DECOMPOSING_KG_HA: f64 = 5.0;

/// Composition of maize root residue (DSSAT RESCH048.SDA, RE203 MZ: PRLIG 0.10, RCN 0.90 %;
/// IPSOIL legacy PRCHO 0.2, PRCEL 0.7 rescaled so the three sum to 1).
pub const MAIZE_ROOT_FRACTIONS: [f64; 3] = [0.2, 0.7, 0.1];
/// N content of maize root residue, % of dry matter.
pub const MAIZE_ROOT_N_PCT: f64 = 0.9;

/// Organic pools per layer, kg/ha (fixed arrays).
#[derive(Debug, Clone, PartialEq)]
pub struct OrganicMatter {
    /// FOM dry matter per fraction and layer: `fom_kg_ha[i][l]`, fraction i = carbohydrate,
    /// cellulose, lignin, kg DM/ha (fraction-major, so a fraction of consecutive layers is
    /// one vector load).
    pub fom_kg_ha: [[f64; MAX_LAYERS]; 3],
    /// N in FOM, kg N/ha.
    pub fom_n_kg_ha: [f64; MAX_LAYERS],
    /// Humus carbon, kg C/ha.
    pub humus_c_kg_ha: [f64; MAX_LAYERS],
    /// Humus N, kg N/ha.
    pub humus_n_kg_ha: [f64; MAX_LAYERS],
    /// Soil mineralisation factor SLNF (DSSAT DMOD), 0-1.
    pub mineralization_factor: f64,
}

/// The decay factors of layer `l` (WFSOM, TFSOM, PHMIN).
fn layer_factors(
    layers: &SoilLayers,
    consts: &SoilConstants,
    sw: &[f64; MAX_LAYERS],
    st_c: &[f64; MAX_LAYERS],
    l: usize,
) -> DecayFactors {
    DecayFactors {
        water: decay_water_factor(layers, l, sw[l]),
        temperature: decay_temperature_factor(st_c[l]),
        ph: consts.decay_ph_factor[l],
    }
}

/// Environmental factors of one layer for decomposition (SoilOrg WFSOM, TFSOM, PHMIN).
#[derive(Debug, Clone, Copy)]
struct DecayFactors {
    /// Water factor WFSOM, 0-1.
    water: f64,
    /// Temperature factor TFSOM, 0-1.
    temperature: f64,
    /// pH factor PHMIN, 0-1.
    ph: f64,
}

impl OrganicMatter {
    /// Humus from the organic carbon of each layer (C:N 10), plus `root_residue_kg_ha` of maize
    /// root residue spread over the profile the way DSSAT SoilOrg_init does (exponential
    /// decrease of concentration with depth, weighted by bulk density and thickness).
    ///
    /// `mineral_n_kg_ha` (initial NO3 + NH4 per layer) is only used when the soil gives total N
    /// (SLNI): humus N is then total N less mineral N, with a C:N of at least 10.
    #[allow(clippy::needless_range_loop)] // parallel per-layer arrays
    pub fn new(
        layers: &SoilLayers,
        root_residue_kg_ha: f64,
        mineral_n_kg_ha: &[f64; MAX_LAYERS],
    ) -> OrganicMatter {
        let mineralization_factor = layers.mineralization_factor;
        let mut om = OrganicMatter {
            fom_kg_ha: [[0.0; MAX_LAYERS]; 3],
            fom_n_kg_ha: [0.0; MAX_LAYERS],
            humus_c_kg_ha: [0.0; MAX_LAYERS],
            humus_n_kg_ha: [0.0; MAX_LAYERS],
            mineralization_factor: mineralization_factor.clamp(0.0, 1.0),
        };
        for l in 0..layers.n.min(MAX_LAYERS) {
            // SoilOrg_init: SSOMC = OC% * 1000 * BD * DLAYR (kg C/ha); N at C:N 10 (min 0.01).
            let c = layers.org_carbon_pct[l].max(0.0)
                * 1000.0
                * layers.bulk_density[l]
                * layers.thickness_cm[l];
            om.humus_c_kg_ha[l] = c;
            // SOILDYN TotOrgN = TOTN% * 1e4 ppm less mineral N; C:N limited to >= 10.
            let total_n_kg_ha = layers.total_n_pct[l] * 1.0e4 * layers.kg_ha_per_ppm(l);
            let n = if total_n_kg_ha > 1e-3 {
                (total_n_kg_ha - mineral_n_kg_ha[l]).clamp(0.0, c / HUMUS_CN_RATIO)
            } else {
                c / HUMUS_CN_RATIO
            };
            om.humus_n_kg_ha[l] = n.max(0.01);
        }
        om.add_root_residue(layers, root_residue_kg_ha.max(0.0));
        om
    }

    /// Initial root residue distribution (SoilOrg_init: WRN = exp(-3 z / depth) * BD * DLAYR).
    fn add_root_residue(&mut self, layers: &SoilLayers, residue_kg_ha: f64) {
        if residue_kg_ha <= 1e-4 {
            return;
        }
        let depth = layers.depth_cm();
        let mut weight = [0.0; MAX_LAYERS];
        let mut sum = 0.0;
        for (l, w) in weight.iter_mut().enumerate().take(layers.n) {
            let mid_cm = layers.top_cm[l] + layers.thickness_cm[l] / 2.0;
            *w = (-3.0 * mid_cm / depth).exp() * layers.bulk_density[l] * layers.thickness_cm[l];
            sum += *w;
        }
        let n_kg_ha = residue_kg_ha * MAIZE_ROOT_N_PCT / 100.0;
        for (l, &w) in weight.iter().enumerate().take(layers.n) {
            let share = w / sum;
            self.add_residue(
                l,
                residue_kg_ha * share,
                n_kg_ha * share,
                MAIZE_ROOT_FRACTIONS,
            );
        }
    }

    /// Add fresh residue (e.g. senesced roots) to layer `l`: dry matter split into
    /// carbohydrate/cellulose/lignin by `fractions`.
    pub fn add_residue(
        &mut self,
        l: usize,
        dry_matter_kg_ha: f64,
        n_kg_ha: f64,
        fractions: [f64; 3],
    ) {
        for (pool, frac) in self.fom_kg_ha.iter_mut().zip(fractions) {
            pool[l] += dry_matter_kg_ha.max(0.0) * frac;
        }
        self.fom_n_kg_ha[l] += n_kg_ha.max(0.0);
    }

    /// FOM dry matter of layer `l`, kg/ha.
    pub fn fom_total_kg_ha(&self, l: usize) -> f64 {
        self.pools(l).iter().sum()
    }

    /// FOM dry matter of layer `l` per fraction (carbohydrate, cellulose, lignin), kg/ha.
    pub fn pools(&self, l: usize) -> [f64; 3] {
        [
            self.fom_kg_ha[0][l],
            self.fom_kg_ha[1][l],
            self.fom_kg_ha[2][l],
        ]
    }

    /// Organic N (FOM + humus) in the first `n` layers, kg N/ha.
    pub fn total_n_kg_ha(&self, n: usize) -> f64 {
        (0..n)
            .map(|l| self.fom_n_kg_ha[l] + self.humus_n_kg_ha[l])
            .sum()
    }

    /// One day of FOM and humus decomposition. `mineral_n_kg_ha` is NO3 + NH4 per layer at the
    /// start of the day (it limits immobilization). Writes the net N mineralized per layer into
    /// `net_n_kg_ha` (negative: immobilized) and updates the pools.
    pub fn decompose(
        &mut self,
        layers: &SoilLayers,
        sw: &[f64; MAX_LAYERS],
        st_c: &[f64; MAX_LAYERS],
        mineral_n_kg_ha: &[f64; MAX_LAYERS],
        net_n_kg_ha: &mut [f64; MAX_LAYERS],
    ) {
        let consts = SoilConstants::new(layers);
        self.decompose_with(layers, &consts, sw, st_c, mineral_n_kg_ha, net_n_kg_ha);
    }

    /// [`OrganicMatter::decompose`] with the layers' precomputed constants.
    pub fn decompose_with(
        &mut self,
        layers: &SoilLayers,
        consts: &SoilConstants,
        sw: &[f64; MAX_LAYERS],
        st_c: &[f64; MAX_LAYERS],
        mineral_n_kg_ha: &[f64; MAX_LAYERS],
        net_n_kg_ha: &mut [f64; MAX_LAYERS],
    ) {
        *net_n_kg_ha = [0.0; MAX_LAYERS];
        let n = layers.n.min(MAX_LAYERS);
        #[cfg(target_arch = "x86_64")]
        {
            if crate::fast_math::avx2_enabled() {
                let soil = avx2::LayerSoil {
                    layers,
                    consts,
                    sw,
                    st_c,
                };
                // SAFETY: `avx2_enabled` implies the CPU supports AVX2.
                unsafe { avx2::decompose(self, n, &soil, mineral_n_kg_ha, net_n_kg_ha) };
                return;
            }
        }
        for l in 0..n {
            let f = layer_factors(layers, consts, sw, st_c, l);
            net_n_kg_ha[l] = self.decompose_layer(l, f, mineral_n_kg_ha[l].max(0.0));
        }
    }

    /// Decompose one layer; returns the net N released, kg/ha.
    fn decompose_layer(&mut self, l: usize, f: DecayFactors, mineral_n_kg_ha: f64) -> f64 {
        let fom = self.fom_total_kg_ha(l);
        let fon = self.fom_n_kg_ha[l];
        // SoilOrg: CMF, the water factor on humus decay, is 1 without FOM.
        let mut humus_water = 1.0;
        let mut fom_frac = 0.0;
        let mut fom_decomposed = [0.0; 3];
        let mut immobilized = 0.0;
        if fom >= 1e-3 {
            humus_water = (f.water + 0.25).clamp(0.0, 1.0);
            // C:N of the residue including the mineral N of the layer; factor exp(-0.693 (CNR-25)/25).
            let cn = if fon + mineral_n_kg_ha > 1e-6 {
                FOM_C_FRACTION * fom / (fon + mineral_n_kg_ha)
            } else {
                CRITICAL_CN
            };
            // exp of a non-negative argument is >= 1: no exp needed at or below the critical C:N.
            let cn_factor = if cn <= CRITICAL_CN {
                1.0
            } else {
                (-0.693 * (cn - CRITICAL_CN) / CRITICAL_CN).exp().min(1.0)
            };
            let mut decay = if fom < FOM_MIN_DECOMPOSING_KG_HA {
                0.0
            } else {
                f.temperature * f.water * cn_factor
            };
            let pools = self.pools(l);
            fom_frac = decay * (0..3).map(|i| pools[i] * FOM_DECAY_RATE[i]).sum::<f64>() / fom;
            // Immobilization when the residue holds less than 2 % N, limited to mineral N.
            immobilized = (fom_frac * fom * (FOM_N_REQUIRED - fon / fom)).max(0.0);
            if immobilized > mineral_n_kg_ha {
                let reduce = mineral_n_kg_ha / immobilized;
                immobilized = mineral_n_kg_ha;
                fom_frac *= reduce;
                decay *= reduce;
            }
            for i in 0..3 {
                fom_decomposed[i] = pools[i] * decay * FOM_DECAY_RATE[i];
            }
        }
        let fom_lost: f64 = fom_decomposed.iter().sum();
        // Change of FON: immobilized N enters, the decomposed share of FON leaves.
        let d_fon = immobilized - fom_frac * fon;
        // Humus: decays at DMINR * TFSOM * CMF * SLNF * PHMIN, gains 20 % of the decomposed FOM.
        let humus_frac =
            HUMUS_DECAY_RATE * f.temperature * humus_water * self.mineralization_factor * f.ph;
        let d_humus_c =
            -humus_frac * self.humus_c_kg_ha[l] + FOM_TO_HUMUS * FOM_C_FRACTION * fom_lost;
        let d_humus_n = -humus_frac * self.humus_n_kg_ha[l] + FOM_TO_HUMUS * fom_frac * fon;

        for (pool, lost) in self.fom_kg_ha.iter_mut().zip(fom_decomposed) {
            pool[l] = (pool[l] - lost).max(0.0);
        }
        self.fom_n_kg_ha[l] += d_fon;
        self.humus_c_kg_ha[l] += d_humus_c;
        self.humus_n_kg_ha[l] += d_humus_n;
        -(d_fon + d_humus_n)
    }
}

/// WFSOM: 0 at air dry, 1 at DUL, falling to 0.5 at saturation. The top layer's air-dry water
/// content is below LL (SWEF = 0.9 - 0.00038 (DLAYR1 - 30)^2).
pub fn decay_water_factor(layers: &SoilLayers, l: usize, sw: f64) -> f64 {
    let (dul, sat) = (layers.dul[l], layers.sat[l]);
    let wf = if sw <= dul {
        let air_dry = decay_air_dry(layers, l);
        (sw - air_dry) / (dul - air_dry)
    } else {
        1.0 - 0.5 * (sw - dul) / (sat - dul)
    };
    wf.clamp(0.0, 1.0)
}

/// The air-dry water content of WFSOM: LL, and SWEF LL in the top layer.
pub fn decay_air_dry(layers: &SoilLayers, l: usize) -> f64 {
    let ll = layers.ll[l];
    if l == 0 {
        let swef = 0.9 - 0.00038 * (layers.thickness_cm[0] - 30.0).powi(2);
        ll * swef
    } else {
        ll
    }
}

/// TFSOM = (ST - 5) / 30, 0 below 5 °C, at most 1.
pub fn decay_temperature_factor(st_c: f64) -> f64 {
    if st_c < 5.0 {
        0.0
    } else {
        ((st_c - 5.0) / 30.0).clamp(0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inputs::soil_profile::SoilProfile;
    use rand::{Rng, SeedableRng};

    /// Layer states covering the branches of `decompose_layer` (no FOM, too little to decay,
    /// C:N below and above the critical 25, immobilization above the mineral N) and of the
    /// decay factors (dry, wet, saturated, cold, hot).
    fn states(seed: u64) -> (OrganicMatter, [[f64; MAX_LAYERS]; 3]) {
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let mut next = || rng.random::<f64>();
        let mut om = OrganicMatter {
            fom_kg_ha: [[0.0; MAX_LAYERS]; 3],
            fom_n_kg_ha: [0.0; MAX_LAYERS],
            humus_c_kg_ha: [0.0; MAX_LAYERS],
            humus_n_kg_ha: [0.0; MAX_LAYERS],
            mineralization_factor: 0.7,
        };
        // Soil water, temperature and mineral N per layer.
        let mut soil = [[0.0; MAX_LAYERS]; 3];
        for l in 0..MAX_LAYERS {
            let scale = [0.0, 1e-4, 3.0, 40.0, 800.0][(next() * 5.0) as usize];
            for pool in om.fom_kg_ha.iter_mut() {
                pool[l] = scale * next();
            }
            om.fom_n_kg_ha[l] = om.pools(l).iter().sum::<f64>() * 0.03 * next();
            om.humus_c_kg_ha[l] = 5e4 * next();
            om.humus_n_kg_ha[l] = 5e3 * next();
            soil[0][l] = 0.5 * next();
            soil[1][l] = 45.0 * next() - 5.0;
            soil[2][l] = [0.0, 1e-7, 0.3, 30.0][(next() * 4.0) as usize] * next() - 1e-3;
        }
        (om, soil)
    }

    #[test]
    fn batched_decomposition_is_the_per_layer_one_bit_for_bit() {
        let layers = SoilLayers::from_profile(&SoilProfile::isuv950008()).unwrap();
        let consts = SoilConstants::new(&layers);
        for seed in 0..400 {
            let (om, [sw, st_c, mineral]) = states(seed);
            let (mut batched, mut scalar) = (om.clone(), om.clone());
            let mut net = [f64::NAN; MAX_LAYERS];
            batched.decompose_with(&layers, &consts, &sw, &st_c, &mineral, &mut net);
            for l in 0..MAX_LAYERS {
                if l < layers.n {
                    let f = layer_factors(&layers, &consts, &sw, &st_c, l);
                    let want = scalar.decompose_layer(l, f, mineral[l].max(0.0));
                    assert_eq!(net[l].to_bits(), want.to_bits(), "seed {seed} layer {l}");
                } else {
                    assert_eq!(net[l], 0.0, "layer {l} >= {}", layers.n);
                }
            }
            let bits = |o: &OrganicMatter| {
                let mut v: Vec<u64> = o.fom_kg_ha.iter().flatten().map(|x| x.to_bits()).collect();
                for a in [&o.fom_n_kg_ha, &o.humus_c_kg_ha, &o.humus_n_kg_ha] {
                    v.extend(a.iter().map(|x| x.to_bits()));
                }
                v
            };
            assert_eq!(bits(&batched), bits(&scalar), "seed {seed}");
        }
    }
}
