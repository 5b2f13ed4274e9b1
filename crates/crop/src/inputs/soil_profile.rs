//! Soil profiles as written in a DSSAT `.SOL` file (one profile).

use serde::{Deserialize, Serialize};

/// One layer of a `.SOL` profile, as written (before DSSAT's computational subdivision).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SoilLayerInput {
    /// SLB: depth of the layer bottom, cm.
    pub bottom_cm: f64,
    /// SLLL: lower limit of plant-extractable water, cm3/cm3.
    pub ll: f64,
    /// SDUL: drained upper limit, cm3/cm3.
    pub dul: f64,
    /// SSAT: saturated water content, cm3/cm3.
    pub sat: f64,
    /// SRGF: root growth factor, 0-1.
    pub srgf: f64,
    /// SSKS: saturated hydraulic conductivity, cm/h (`None` for -99).
    pub ksat_cm_h: Option<f64>,
    /// SBDM: bulk density, g/cm3.
    pub bulk_density_g_cm3: f64,
    /// SLOC: organic carbon, %.
    pub org_carbon_pct: f64,
    /// SLCL: clay, %.
    pub clay_pct: Option<f64>,
    /// SLSI: silt, %.
    pub silt_pct: Option<f64>,
    /// SLCF: coarse fraction, %.
    pub coarse_pct: Option<f64>,
    /// SLNI: total nitrogen, %.
    pub total_n_pct: Option<f64>,
    /// SLHW: pH in water.
    pub ph_water: Option<f64>,
    /// SLHB: pH in buffer.
    pub ph_buffer: Option<f64>,
    /// SCEC: cation exchange capacity, cmol/kg.
    pub cec_cmol_kg: Option<f64>,
}

/// A soil profile (`*ID` block of a `.SOL` file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SoilProfile {
    /// Profile id, e.g. `ISUV950008`.
    pub id: String,
    /// Source and description text from the `*` line.
    pub description: String,
    /// SALB: bare soil albedo.
    pub albedo: f64,
    /// SLU1: upper limit of stage-1 soil evaporation, mm.
    pub slu1_mm: f64,
    /// SLDR: drainage rate, fraction/day.
    pub drainage_rate: f64,
    /// SLRO: SCS runoff curve number.
    pub runoff_curve: f64,
    /// SLNF: mineralisation factor, 0-1.
    pub mineralization_factor: f64,
    /// SLPF: photosynthesis (soil fertility) factor, 0-1.
    pub fertility_factor: f64,
    /// Latitude from the `@SITE` line, if given.
    pub lat_deg: Option<f64>,
    pub layers: Vec<SoilLayerInput>,
}
