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
    /// Values the file leaves missing or invalid that DSSAT-CSM fills in, filled in the same
    /// way: one line each (`file:line: field ...`), for the user.
    #[serde(default, skip_serializing)]
    pub repaired: Vec<String>,
}

impl SoilProfile {
    /// ISUV950008, the Clarion loam (Typic Hapludoll) of the Ames experiments, as in the
    /// shared `ISUV950008.SOL` (a test checks the two are equal): 10 layers to 152 cm.
    pub fn isuv950008() -> SoilProfile {
        // (SLB cm, SLLL, SDUL, SSAT, SRGF, SBDM g/cm3, SLOC %, SLCL %, SLHW)
        const LAYERS: [[f64; 9]; 10] = [
            [5.0, 0.110, 0.300, 0.361, 1.000, 1.45, 2.03, 21.0, 6.4],
            [18.0, 0.110, 0.300, 0.361, 1.000, 1.45, 2.03, 21.0, 6.4],
            [31.0, 0.110, 0.300, 0.361, 1.000, 1.45, 2.03, 21.0, 6.4],
            [46.0, 0.110, 0.300, 0.361, 1.000, 1.45, 2.03, 27.0, 6.4],
            [56.0, 0.129, 0.310, 0.371, 1.000, 1.60, 0.44, 27.0, 6.7],
            [66.0, 0.129, 0.310, 0.371, 1.000, 1.60, 0.44, 27.0, 6.7],
            [91.0, 0.129, 0.310, 0.371, 0.500, 1.60, 0.44, 27.0, 6.7],
            [111.0, 0.107, 0.229, 0.369, 0.500, 1.60, 0.15, 17.0, 7.9],
            [132.0, 0.107, 0.229, 0.369, 0.500, 1.60, 0.15, 17.0, 7.9],
            [152.0, 0.107, 0.229, 0.369, 0.500, 1.60, 0.15, 17.0, 7.9],
        ];
        let layers = LAYERS
            .iter()
            .map(
                |&[bottom_cm, ll, dul, sat, srgf, bulk_density_g_cm3, org_carbon_pct, clay, ph]| {
                    SoilLayerInput {
                        bottom_cm,
                        ll,
                        dul,
                        sat,
                        srgf,
                        ksat_cm_h: Some(3.30),
                        bulk_density_g_cm3,
                        org_carbon_pct,
                        clay_pct: Some(clay),
                        silt_pct: None,
                        coarse_pct: None,
                        total_n_pct: None,
                        ph_water: Some(ph),
                        ph_buffer: None,
                        cec_cmol_kg: None,
                    }
                },
            )
            .collect();
        SoilProfile {
            id: "ISUV950008".into(),
            description: "AEES, AMES  -99     152 CLARION LOAM".into(),
            albedo: 0.09,
            slu1_mm: 9.8,
            drainage_rate: 0.40,
            runoff_curve: 84.0,
            mineralization_factor: 0.50,
            fertility_factor: 1.00,
            lat_deg: Some(42.0),
            repaired: Vec::new(),
            layers,
        }
    }
}
