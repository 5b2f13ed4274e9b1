//! Computational soil layers: the `.SOL` profile subdivided the way DSSAT 4.8 does it.
//!
//! DSSAT-CSM (`LYRSET2`, Soil/SoilUtilities/LMATCH.for, the default soil layer method MESOL 2)
//! fixes a 0-5 and a 5-15 cm layer, then keeps each deeper profile layer, splitting a thick one
//! into two to four equal slices (thicker than 15 cm above 90 cm, 30 cm below, 90 cm below
//! 200 cm), and adds a layer thinner than 2 cm to the next. Each property of a computational
//! layer is the depth-weighted mean of the profile layers it overlaps (`LMATCH`); a value
//! missing (-99) in any of them is missing there. For ISUV950008 this gives the 11 layers 0-5,
//! 5-15, 15-18, 18-31, 31-46, 46-56, 56-66, 66-91, 91-111, 111-132, 132-152 cm that DSSAT
//! reports.

use crate::inputs::soil_profile::{SoilLayerInput, SoilProfile};
use crate::simulation::MAX_LAYERS;

/// Static per-layer soil properties on the computational grid (fixed arrays: no allocation).
#[derive(Debug, Clone, PartialEq)]
pub struct SoilLayers {
    /// Number of layers in use (the arrays are valid for `0..n`).
    pub n: usize,
    /// Layer top and bottom depth, cm.
    pub top_cm: [f64; MAX_LAYERS],
    pub bottom_cm: [f64; MAX_LAYERS],
    /// Layer thickness, cm.
    pub thickness_cm: [f64; MAX_LAYERS],
    /// Lower limit, drained upper limit, saturation, cm3/cm3.
    pub ll: [f64; MAX_LAYERS],
    pub dul: [f64; MAX_LAYERS],
    pub sat: [f64; MAX_LAYERS],
    /// Root growth factor (SRGF), 0-1.
    pub srgf: [f64; MAX_LAYERS],
    /// Saturated hydraulic conductivity, cm/h (-99 mapped to a large value by consumers).
    pub ksat_cm_h: [f64; MAX_LAYERS],
    /// Bulk density, g/cm3.
    pub bulk_density: [f64; MAX_LAYERS],
    /// Organic carbon, %.
    pub org_carbon_pct: [f64; MAX_LAYERS],
    /// Clay and silt, % (0 when the profile gives -99).
    pub clay_pct: [f64; MAX_LAYERS],
    pub silt_pct: [f64; MAX_LAYERS],
    /// pH in water (7 when the profile gives -99).
    pub ph: [f64; MAX_LAYERS],
    /// Total N (SLNI), % (0 when the profile gives -99).
    pub total_n_pct: [f64; MAX_LAYERS],
    /// Cation exchange capacity (SCEC), cmol/kg (DSSAT's 15.5 when the profile gives -99).
    pub cec_cmol_kg: [f64; MAX_LAYERS],
    /// SLNF: soil mineralisation factor of the profile, 0-1 (1 when missing or out of range).
    pub mineralization_factor: f64,
}

/// DSSAT-CSM SOILDYN's cation exchange capacity for a layer without one, cmol/kg.
pub const DEFAULT_CEC_CMOL_KG: f64 = 15.5;

/// DSSAT's `LYRSET2`: the bottoms (cm) of the computational layers of a profile whose layers
/// end at `profile_bottoms_cm` (increasing).
pub fn lyrset2(profile_bottoms_cm: &[f64]) -> Vec<f64> {
    let mut ds = vec![5.0, 15.0];
    for &cumdep in profile_bottoms_cm {
        let previous = ds[ds.len() - 1];
        let thickness = cumdep - previous;
        if cumdep <= 15.0 || thickness < 2.0 {
            continue; // within the fixed top layers, or thin: joins the next layer
        }
        let slices = if within(cumdep, thickness, [15.0, 30.0, 90.0]) {
            1
        } else if within(cumdep, thickness, [30.0, 60.0, 180.0]) {
            2
        } else if within(cumdep, thickness, [45.0, 90.0, 270.0]) {
            3
        } else {
            4
        };
        // Fortran NINT: to the nearest whole cm, halves away from zero (f64::round).
        for k in (1..slices).rev() {
            ds.push(cumdep - (thickness * f64::from(k) / f64::from(slices)).round());
        }
        ds.push(cumdep);
    }
    let deepest = profile_bottoms_cm.last().copied().unwrap_or(0.0);
    let last = ds.len() - 1;
    if deepest > ds[last] {
        ds[last] = deepest;
    }
    ds
}

/// Whether a layer of `thickness` ending at `cumdep` (cm) is within the limits of one split
/// class: `[above 90 cm, from 90 cm, from 200 cm]`, as LYRSET2 tests them in order.
fn within(cumdep: f64, thickness: f64, limits: [f64; 3]) -> bool {
    (cumdep < 90.0 && thickness <= limits[0])
        || (cumdep >= 90.0 && thickness <= limits[1])
        || (cumdep >= 200.0 && thickness <= limits[2])
}

/// DSSAT's `LMATCH`: the depth-weighted mean of `value` over the profile `layers` that the computational layer `top..bottom` overlaps; below the deepest profile
/// layer the last value continues. `None` (missing, -99) if any overlapped value is missing.
fn lmatch(
    layers: &[SoilLayerInput],
    value: impl Fn(&SoilLayerInput) -> Option<f64>,
    top: f64,
    bottom: f64,
) -> Option<f64> {
    let (mut sum_z, mut sum_v, mut missing) = (0.0, 0.0, false);
    let (mut overlapped, mut only) = (0, None);
    let mut layer_top = 0.0;
    for (k, v) in layers.iter().enumerate() {
        let layer_bottom = v.bottom_cm;
        let deepest = k + 1 == layers.len();
        let zt = top.max(layer_top);
        let zb = if deepest {
            bottom
        } else {
            bottom.min(layer_bottom)
        };
        if zb > zt {
            overlapped += 1;
            match value(v) {
                Some(x) => {
                    sum_z += zb - zt;
                    sum_v += x * (zb - zt);
                    only = Some(x);
                }
                None => missing = true,
            }
        }
        if bottom <= layer_bottom {
            break;
        }
        layer_top = layer_bottom;
    }
    if missing || sum_z <= 0.0 {
        return None;
    }
    if overlapped == 1 {
        return only; // within one profile layer: its value, exactly
    }
    Some(sum_v / sum_z)
}

impl SoilLayers {
    /// Subdivide `profile` into computational layers.
    /// Returns an error message if the profile has no layers or more than `MAX_LAYERS` result.
    pub fn from_profile(profile: &SoilProfile) -> Result<SoilLayers, String> {
        if profile.layers.is_empty() {
            return Err(format!("soil profile {} has no layers", profile.id));
        }
        let input_bottoms: Vec<f64> = profile.layers.iter().map(|l| l.bottom_cm).collect();
        let bottoms = lyrset2(&input_bottoms);
        if bottoms.len() > MAX_LAYERS {
            return Err(format!(
                "soil profile {} gives {} computational layers; at most {MAX_LAYERS} are supported",
                profile.id,
                bottoms.len()
            ));
        }
        let layers = &profile.layers;
        let mut s = SoilLayers::empty(bottoms.len());
        let mut top = 0.0;
        for (l, &bottom) in bottoms.iter().enumerate() {
            let mean = |f: fn(&SoilLayerInput) -> Option<f64>| lmatch(layers, f, top, bottom);
            let known = |f: fn(&SoilLayerInput) -> f64| {
                lmatch(layers, |p| Some(f(p)), top, bottom).unwrap_or(0.0)
            };
            s.top_cm[l] = top;
            s.bottom_cm[l] = bottom;
            s.thickness_cm[l] = bottom - top;
            s.ll[l] = known(|p| p.ll);
            s.dul[l] = known(|p| p.dul);
            s.sat[l] = known(|p| p.sat);
            s.srgf[l] = known(|p| p.srgf);
            s.ksat_cm_h[l] = mean(|p| p.ksat_cm_h).unwrap_or(-99.0);
            s.bulk_density[l] = known(|p| p.bulk_density_g_cm3);
            s.org_carbon_pct[l] = known(|p| p.org_carbon_pct);
            s.clay_pct[l] = mean(|p| p.clay_pct).unwrap_or(0.0);
            s.silt_pct[l] = mean(|p| p.silt_pct).unwrap_or(0.0);
            s.ph[l] = mean(|p| p.ph_water).unwrap_or(7.0);
            s.total_n_pct[l] = mean(|p| p.total_n_pct).unwrap_or(0.0).max(0.0);
            // DSSAT-CSM SOILDYN: a missing or non-positive CEC is taken as 15.5 cmol/kg.
            s.cec_cmol_kg[l] = mean(|p| p.cec_cmol_kg)
                .filter(|&c| c > 0.0)
                .unwrap_or(DEFAULT_CEC_CMOL_KG);
            top = bottom;
        }
        let slnf = profile.mineralization_factor;
        s.mineralization_factor = if slnf > 0.0 && slnf <= 1.0 { slnf } else { 1.0 };
        Ok(s)
    }

    fn empty(n: usize) -> SoilLayers {
        let z = [0.0; MAX_LAYERS];
        SoilLayers {
            n,
            top_cm: z,
            bottom_cm: z,
            thickness_cm: z,
            ll: z,
            dul: z,
            sat: z,
            srgf: z,
            ksat_cm_h: z,
            bulk_density: z,
            org_carbon_pct: z,
            clay_pct: z,
            silt_pct: z,
            ph: z,
            total_n_pct: z,
            cec_cmol_kg: z,
            mineralization_factor: 1.0,
        }
    }

    /// Profile depth, cm.
    pub fn depth_cm(&self) -> f64 {
        self.bottom_cm[self.n - 1]
    }

    /// Index of the layer containing depth `depth_cm` (the last layer if deeper).
    pub fn layer_at(&self, depth_cm: f64) -> usize {
        (0..self.n)
            .find(|&l| depth_cm <= self.bottom_cm[l])
            .unwrap_or(self.n - 1)
    }

    /// The layer germination reads (DSSAT-CSM MZ_PHENOL, L0): the first layer whose bottom is
    /// strictly below the sowing depth, so a seed at a layer boundary sits in the layer
    /// beneath it; the last layer if the seed is deeper than the profile.
    pub fn seed_layer(&self, sowing_depth_cm: f64) -> usize {
        (0..self.n)
            .find(|&l| sowing_depth_cm < self.bottom_cm[l])
            .unwrap_or(self.n - 1)
    }

    /// kg/ha per ppm (mg/kg) in layer `l`: bulk density * thickness * 0.1.
    pub fn kg_ha_per_ppm(&self, l: usize) -> f64 {
        self.bulk_density[l] * self.thickness_cm[l] * 0.1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lyrset2_keeps_fixed_top_layers_and_splits_thick_ones_as_dssat() {
        // IBMZ910023 (Norfolk loamy sand): DSSAT 4.8 reports 10 layers down to 151 cm.
        let ds = lyrset2(&[10.0, 20.0, 41.0, 71.0, 101.0, 126.0, 151.0]);
        assert_eq!(
            ds,
            [5.0, 15.0, 20.0, 30.0, 41.0, 56.0, 71.0, 101.0, 126.0, 151.0]
        );
        // ISUV950008 (Clarion loam, Ames): the 11 layers DSSAT reports.
        let ds = lyrset2(&[18.0, 31.0, 46.0, 56.0, 66.0, 91.0, 111.0, 132.0, 152.0]);
        assert_eq!(
            ds,
            [5.0, 15.0, 18.0, 31.0, 46.0, 56.0, 66.0, 91.0, 111.0, 132.0, 152.0]
        );
        // Three slices above 90 cm; from 200 cm up to 180 cm is two (the second test of
        // LYRSET2 comes first); four slices; a 1 cm layer joins the next; the deepest bottom is
        // kept.
        assert_eq!(
            lyrset2(&[15.0, 60.0, 200.0]),
            [5.0, 15.0, 30.0, 45.0, 60.0, 130.0, 200.0]
        );
        assert_eq!(lyrset2(&[15.0, 75.0]), [5.0, 15.0, 30.0, 45.0, 60.0, 75.0]);
        assert_eq!(lyrset2(&[16.0, 30.0]), [5.0, 15.0, 30.0]);
        assert_eq!(lyrset2(&[10.0]), [5.0, 15.0]);
    }

    fn layer(bottom_cm: f64, ll: f64, clay: Option<f64>) -> SoilLayerInput {
        SoilLayerInput {
            bottom_cm,
            ll,
            dul: 0.3,
            sat: 0.4,
            srgf: 1.0,
            ksat_cm_h: None,
            bulk_density_g_cm3: 1.4,
            org_carbon_pct: 1.0,
            clay_pct: clay,
            silt_pct: None,
            coarse_pct: None,
            total_n_pct: None,
            ph_water: None,
            ph_buffer: None,
            cec_cmol_kg: None,
        }
    }

    #[test]
    fn lmatch_weights_by_depth_and_keeps_missing_values_missing() {
        let layers = [
            layer(10.0, 0.10, Some(20.0)),
            layer(20.0, 0.20, None),
            layer(40.0, 0.30, Some(40.0)),
        ];
        let ll = |top, bottom| lmatch(&layers, |p| Some(p.ll), top, bottom).unwrap();
        assert!((ll(0.0, 5.0) - 0.10).abs() < 1e-12);
        // 5-15 cm: half from each of the first two layers.
        assert!((ll(5.0, 15.0) - 0.15).abs() < 1e-12);
        // 15-30 cm: 5 cm of 0.20 and 10 cm of 0.30.
        assert!((ll(15.0, 30.0) - (0.20 * 5.0 + 0.30 * 10.0) / 15.0).abs() < 1e-12);
        // below the profile the deepest layer continues
        assert!((ll(40.0, 60.0) - 0.30).abs() < 1e-12);
        assert_eq!(lmatch(&layers, |p| p.clay_pct, 0.0, 5.0), Some(20.0));
        assert_eq!(lmatch(&layers, |p| p.clay_pct, 5.0, 15.0), None);
        assert_eq!(lmatch(&layers, |p| p.clay_pct, 20.0, 40.0), Some(40.0));
    }

    #[test]
    fn seed_on_a_layer_boundary_sits_in_the_layer_below_as_dssat_l0() {
        let layers =
            SoilLayers::from_profile(&crate::inputs::soil_profile::SoilProfile::isuv950008())
                .unwrap();
        // Layers 0-5, 5-15, 15-18 cm, ...
        assert_eq!(layers.seed_layer(4.0), 0);
        assert_eq!(layers.seed_layer(5.0), 1);
        assert_eq!(layers.seed_layer(15.0), 2);
        assert_eq!(layers.seed_layer(500.0), layers.n - 1);
        // Placement by depth (layer_at) keeps a boundary depth in the layer above.
        assert_eq!(layers.layer_at(5.0), 0);
    }
}
