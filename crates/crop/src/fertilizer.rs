//! Fertilizer placement: materials, depth, partition to NH4/NO3/urea.
//!
//! Material codes and their N forms follow DSSAT's `FERCH048.SDA` (NO3%, NH4%, Urea% of total N).
//! Placement follows DSSAT `Fert_Place`/`FertLayers` and the FileX application method (FACD,
//! [`Placement`]): on the surface (into the top layer and its oxidised film, where ammonia
//! volatilises), incorporated (spread over the layers down to the depth), or deep (the layer
//! whose bottom is at or below the depth, `IDLAYR`). cropcrl's own configurations place at the
//! depth ([`Placement::AtDepth`]: the layer containing it, the top layer at depth 0).

use crate::soil_layers::SoilLayers;
use serde::{Deserialize, Serialize};

/// How a fertilizer enters the soil (DSSAT-CSM Fert_Place `FertLayers`, by FileX FACD code).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Placement {
    /// In the layer containing the depth (IDLAYR; the top layer at depth 0): cropcrl's own
    /// configurations, and AP005 (in irrigation water).
    #[default]
    AtDepth,
    /// AP001 / AP003, broadcast or banded on the surface, not incorporated: all into the top
    /// layer and its oxidation layer (DSSAT OXLAYER), whatever the depth.
    Surface,
    /// AP002 / AP004, incorporated: over the layers down to the depth, by thickness.
    Incorporated,
    /// AP007 / AP008 / AP009 / AP020, deep placement: the layer containing the depth, never the
    /// top layer (DSSAT forces it into the second).
    Deep,
}

impl Placement {
    /// The FACD code a FileX written for DSSAT-CSM gives it (AP009, injected, for placement at
    /// the depth).
    pub fn dssat_method(self) -> &'static str {
        match self {
            Placement::Surface => "AP001",
            Placement::Incorporated => "AP002",
            Placement::AtDepth | Placement::Deep => "AP009",
        }
    }
}

/// The application methods (FACD `APnnn`) cropcrl places, and what DSSAT-CSM does with the
/// others.
pub fn placement_of_method(method: u32) -> Result<Placement, &'static str> {
    match method {
        1 | 3 => Ok(Placement::Surface),
        2 | 4 => Ok(Placement::Incorporated),
        5 => Ok(Placement::AtDepth),
        7..=9 | 20 => Ok(Placement::Deep),
        6 | 10 => Err("an application method DSSAT-CSM does not apply (it adds no fertilizer)"),
        11..=19 => Err("broadcast or placed on flooded or saturated soil, partly in floodwater"),
        _ => Err("an unknown application method"),
    }
}

/// The layers a fertilizer at `depth_cm` enters and the fraction each gets (DSSAT FertLayers
/// PROF), at most `MAX_SHARES` layers (an incorporation deeper than that many layers gives the
/// rest to the last one).
pub fn layer_shares(
    layers: &SoilLayers,
    depth_cm: f64,
    placement: Placement,
) -> ([(usize, f64); MAX_SHARES], usize) {
    let mut out = [(0, 0.0); MAX_SHARES];
    let single = |l: usize| {
        let mut o = [(0, 0.0); MAX_SHARES];
        o[0] = (l, 1.0);
        (o, 1)
    };
    match placement {
        Placement::AtDepth => single(placement_layer(layers, depth_cm)),
        Placement::Surface => single(0),
        Placement::Deep => single(idlayr(layers, depth_cm).max(1).min(layers.n - 1)),
        Placement::Incorporated => {
            let kmax = idlayr(layers, depth_cm);
            if kmax == 0 {
                return single(0);
            }
            let mut len = 0;
            for l in 0..=kmax {
                let share = if depth_cm <= layers.bottom_cm[l] {
                    (depth_cm - layers.top_cm[l]) / depth_cm
                } else {
                    layers.thickness_cm[l] / depth_cm
                };
                if len < MAX_SHARES {
                    out[len] = (l, share);
                    len += 1;
                } else {
                    out[MAX_SHARES - 1].1 += share;
                }
            }
            (out, len)
        }
    }
}

/// The type number of a material code (FE005 -> 5; 0 when it has none), as DSSAT's
/// Fert_Place reads FERTYPE.
pub fn type_number(material: &str) -> u16 {
    material
        .trim()
        .get(2..)
        .and_then(|n| n.parse().ok())
        .unwrap_or(0)
}

/// Most layers one application is spread over.
pub const MAX_SHARES: usize = 4;

/// DSSAT IDLAYR: the first layer whose bottom is at or below `depth_cm` (the first layer for
/// depth 0, the last if deeper than the profile).
fn idlayr(layers: &SoilLayers, depth_cm: f64) -> usize {
    if depth_cm.is_nan() {
        0
    } else {
        layers.layer_at(depth_cm)
    }
}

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inputs::soil_profile::SoilProfile;

    fn ames() -> SoilLayers {
        // Layers 0-5, 5-15, 15-18, 18-31 cm, ...
        SoilLayers::from_profile(&SoilProfile::isuv950008()).unwrap()
    }

    #[test]
    fn methods_place_as_dssat_fertlayers() {
        let layers = ames();
        let at = |depth, p| {
            let (s, n) = layer_shares(&layers, depth, p);
            s[..n].to_vec()
        };
        // Surface: the top layer whatever the depth; deep: never the top layer.
        assert_eq!(at(10.0, Placement::Surface), [(0, 1.0)]);
        assert_eq!(at(3.0, Placement::Deep), [(1, 1.0)]);
        assert_eq!(at(20.0, Placement::Deep), [(3, 1.0)]);
        assert_eq!(at(3.0, Placement::AtDepth), [(0, 1.0)]);
        // Incorporated to 15 cm: a third in 0-5 cm, two thirds in 5-15 cm (PROF).
        let inc = at(15.0, Placement::Incorporated);
        assert_eq!(inc.len(), 2);
        assert!((inc[0].1 - 1.0 / 3.0).abs() < 1e-12 && (inc[1].1 - 2.0 / 3.0).abs() < 1e-12);
        // To 16.5 cm: the last layer takes only the part above the depth.
        let inc = at(16.5, Placement::Incorporated);
        assert_eq!(inc.iter().map(|s| s.0).collect::<Vec<_>>(), [0, 1, 2]);
        assert!((inc.iter().map(|s| s.1).sum::<f64>() - 1.0).abs() < 1e-12);
        assert_eq!(at(4.0, Placement::Incorporated), [(0, 1.0)]);
    }

    #[test]
    fn method_codes_and_material_numbers() {
        assert_eq!(placement_of_method(1), Ok(Placement::Surface));
        assert_eq!(placement_of_method(4), Ok(Placement::Incorporated));
        assert_eq!(placement_of_method(5), Ok(Placement::AtDepth));
        assert_eq!(placement_of_method(9), Ok(Placement::Deep));
        assert!(placement_of_method(6)
            .unwrap_err()
            .contains("adds no fertilizer"));
        assert!(placement_of_method(12).unwrap_err().contains("flooded"));
        assert_eq!(type_number("FE005"), 5);
        assert_eq!(type_number("fe001"), 1);
        assert_eq!(type_number("X"), 0);
        assert_eq!(Placement::Surface.dssat_method(), "AP001");
    }
}
