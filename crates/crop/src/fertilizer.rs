//! Fertilizer placement: materials, depth, partition to NH4/NO3/urea.
//!
//! Material codes and their N forms follow DSSAT's `FERCH048.SDA` (NO3%, NH4%, Urea% of total N).
//! Placement follows DSSAT `Fert_Place`/`FertLayers`: a fertilizer given a depth goes into the
//! layer whose bottom is at or below that depth (`IDLAYR`, "deep placement", e.g. AP009 injected
//! anhydrous ammonia); a surface application (depth 0) goes into the top layer.

use crate::soil_layers::SoilLayers;

/// How the N of a fertilizer material is split between nitrate, ammonium and urea (fractions, sum 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NForms {
    pub no3_frac: f64,
    pub nh4_frac: f64,
    pub urea_frac: f64,
}

impl NForms {
    const fn pct(no3: f64, nh4: f64, urea: f64) -> NForms {
        let total = no3 + nh4 + urea;
        NForms {
            no3_frac: no3 / total,
            nh4_frac: nh4 / total,
            urea_frac: urea / total,
        }
    }
}

/// N-bearing materials of DSSAT `FERCH048.SDA` (code, NO3 %, NH4 %, urea %).
const MATERIALS: [(&str, f64, f64, f64); 34] = [
    ("FE001", 50.0, 50.0, 0.0),  // ammonium nitrate
    ("FE002", 0.0, 100.0, 0.0),  // ammonium sulfate
    ("FE003", 33.0, 67.0, 0.0),  // ammonium nitrate sulfate
    ("FE004", 0.0, 100.0, 0.0),  // anhydrous ammonia
    ("FE005", 0.0, 0.0, 100.0),  // urea
    ("FE006", 0.0, 100.0, 0.0),  // diammonium phosphate
    ("FE007", 0.0, 100.0, 0.0),  // monoammonium phosphate
    ("FE008", 100.0, 0.0, 0.0),  // calcium nitrate
    ("FE009", 0.0, 100.0, 0.0),  // aqua ammonia
    ("FE010", 28.0, 28.0, 44.0), // urea ammonium nitrate
    ("FE011", 50.0, 50.0, 0.0),  // calcium ammonium nitrate
    ("FE012", 0.0, 100.0, 0.0),  // ammonium polyphosphate
    ("FE017", 100.0, 0.0, 0.0),  // potassium nitrate
    ("FE019", 0.0, 0.0, 100.0),  // urea super granules
    ("FE023", 0.0, 50.0, 50.0),  // urea ammonium sulfate
    ("FE027", 50.0, 50.0, 0.0),  // NPK - ammonium nitrate
    ("FE028", 0.0, 0.0, 100.0),  // NPK - urea
    ("FE029", 25.0, 25.0, 50.0), // NPK - ammonium nitrate urea
    ("FE036", 28.1, 28.1, 43.8), // 32% UAN
    ("FE037", 28.0, 28.0, 44.0), // 30% UAN
    ("FE038", 28.6, 28.5, 42.9), // 28% UAN
    ("FE039", 50.0, 50.0, 0.0),  // 21% AN solution
    ("FE040", 50.0, 50.0, 0.0),  // 19% AN solution
    ("FE041", 50.0, 50.0, 0.0),  // ammonium nitrate limestone
    ("FE042", 0.0, 100.0, 0.0),  // ammoniated superphosphate
    ("FE043", 50.0, 50.0, 0.0),  // ammonium phosphate nitrate
    ("FE044", 0.0, 100.0, 0.0),  // ammonium phosphate sulfate
    ("FE045", 28.0, 28.0, 44.0), // urea ammonium phosphate
    ("FE046", 0.0, 0.0, 100.0),  // urea phosphate
    ("FE050", 2.0, 98.0, 0.0),   // calcium cyanamide
    ("FE051", 20.0, 0.0, 80.0),  // calcium nitrate-urea
    ("FE055", 100.0, 0.0, 0.0),  // sodium nitrate
    ("FE057", 0.0, 100.0, 0.0),  // ammonium thiosulfate
    ("FE065", 0.0, 0.0, 100.0),  // urea solution
];

/// N forms of a DSSAT fertilizer material code (case-insensitive), `None` if unknown.
pub fn n_forms(material: &str) -> Option<NForms> {
    let code = material.trim();
    MATERIALS
        .iter()
        .find(|(c, ..)| c.eq_ignore_ascii_case(code))
        .map(|&(_, no3, nh4, urea)| NForms::pct(no3, nh4, urea))
}

/// The N-bearing material codes known, in `FERCH048.SDA` order (`FE001`, `FE002`, ...).
pub fn material_codes() -> impl Iterator<Item = &'static str> {
    MATERIALS.iter().map(|(code, ..)| *code)
}

/// Check a material code, for input validation: the error names the code.
pub fn check_material(material: &str) -> Result<NForms, String> {
    n_forms(material).ok_or_else(|| {
        format!("unknown fertilizer material '{material}' (expected a DSSAT FERCH048 code with N, e.g. FE004, FE005, FE001)")
    })
}

/// Layer receiving a fertilizer placed at `depth_cm` (DSSAT IDLAYR: first layer whose bottom is
/// at or below the depth; the last layer if deeper; the top layer for surface placement).
pub fn placement_layer(layers: &SoilLayers, depth_cm: f64) -> usize {
    if depth_cm.is_nan() || depth_cm <= 0.0 {
        0
    } else {
        layers.layer_at(depth_cm)
    }
}
