//! Computational soil layers: the `.SOL` profile subdivided the way DSSAT does it.
//!
//! DSSAT (LYRSET, DSSAT-CSM `Soil/SOILDYN`) forces the top of the profile into a 0-5 cm and a
//! 5-15 cm layer so that surface processes (evaporation, infiltration, fertilizer) act on thin
//! layers; deeper layers keep the profile's boundaries. For ISUV950008 this gives the 11 layers
//! 0-5, 5-15, 15-18, 18-31, 31-46, 46-56, 56-66, 66-91, 91-111, 111-132, 132-152 cm that DSSAT
//! reports. Properties are copied from the profile layer that contains each computational layer.

use crate::inputs::soil_profile::SoilProfile;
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
    /// SLNF: soil mineralisation factor of the profile, 0-1 (1 when missing or out of range).
    pub mineralization_factor: f64,
}

/// Boundaries DSSAT forces near the surface, cm.
const FORCED_TOP_BOUNDARIES_CM: [f64; 2] = [5.0, 15.0];
/// A forced boundary is not inserted if it would leave a slice thinner than this, cm.
const MIN_SLICE_CM: f64 = 1.0;

impl SoilLayers {
    /// Subdivide `profile` into computational layers.
    /// Returns an error message if the profile has no layers or more than `MAX_LAYERS` result.
    pub fn from_profile(profile: &SoilProfile) -> Result<SoilLayers, String> {
        if profile.layers.is_empty() {
            return Err(format!("soil profile {} has no layers", profile.id));
        }
        let mut bottoms: Vec<(f64, usize)> = Vec::new();
        let mut top = 0.0;
        for (i, layer) in profile.layers.iter().enumerate() {
            for b in FORCED_TOP_BOUNDARIES_CM {
                if b > top + MIN_SLICE_CM && b < layer.bottom_cm - MIN_SLICE_CM {
                    bottoms.push((b, i));
                }
            }
            bottoms.push((layer.bottom_cm, i));
            top = layer.bottom_cm;
        }
        if bottoms.len() > MAX_LAYERS {
            return Err(format!(
                "soil profile {} gives {} computational layers; at most {MAX_LAYERS} are supported",
                profile.id,
                bottoms.len()
            ));
        }
        let mut s = SoilLayers::empty(bottoms.len());
        let mut top = 0.0;
        for (l, &(bottom, i)) in bottoms.iter().enumerate() {
            let p = &profile.layers[i];
            s.top_cm[l] = top;
            s.bottom_cm[l] = bottom;
            s.thickness_cm[l] = bottom - top;
            s.ll[l] = p.ll;
            s.dul[l] = p.dul;
            s.sat[l] = p.sat;
            s.srgf[l] = p.srgf;
            s.ksat_cm_h[l] = p.ksat_cm_h.unwrap_or(-99.0);
            s.bulk_density[l] = p.bulk_density_g_cm3;
            s.org_carbon_pct[l] = p.org_carbon_pct;
            s.clay_pct[l] = p.clay_pct.unwrap_or(0.0);
            s.silt_pct[l] = p.silt_pct.unwrap_or(0.0);
            s.ph[l] = p.ph_water.unwrap_or(7.0);
            s.total_n_pct[l] = p.total_n_pct.unwrap_or(0.0).max(0.0);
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

    /// kg/ha per ppm (mg/kg) in layer `l`: bulk density * thickness * 0.1.
    pub fn kg_ha_per_ppm(&self, l: usize) -> f64 {
        self.bulk_density[l] * self.thickness_cm[l] * 0.1
    }
}
