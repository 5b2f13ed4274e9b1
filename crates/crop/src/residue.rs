//! Crop residue of the initial conditions in the soil organic matter (DSSAT-CSM
//! SoilOrg_init.for, CERES/Godwin SOM): the FileX ICRES kg/ha at ICREN % N, of which ICRIP %
//! is incorporated evenly over the top ICRID cm (at least the first layer), its share of each
//! layer the layer's part of that depth. It becomes fresh organic matter with the carbohydrate,
//! cellulose and lignin fractions of maize residue (DSSAT gives all initial FOM the fractions
//! of the previous crop; the simulator knows maize's) and decomposes, mineralizes and
//! immobilizes N as every FOM does.
//!
//! The residue left on the surface (ICRIP < 100, DSSAT's mulch: its own decomposition and its
//! effect on evaporation and infiltration) is not simulated and is refused.

use crate::inputs::management::SurfaceResidue;
use crate::organic_matter::{OrganicMatter, MAIZE_ROOT_FRACTIONS};
use crate::simulation::MAX_LAYERS;
use crate::soil_layers::SoilLayers;

/// Residue below this, kg/ha, is none (SoilOrg_init: ICRES > 1E-3).
const NO_RESIDUE_KG_HA: f64 = 1e-3;

/// Why the initial residue cannot be simulated: the field and the reason.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ResidueError {
    pub field: String,
    pub message: String,
}

/// Refuse residue left on the surface and values that cannot mean anything.
pub fn validate(residue: &SurfaceResidue) -> Result<(), ResidueError> {
    let bad = |name: &str, message: String| {
        Err(ResidueError {
            field: format!("initial_surface_residue.{name}"),
            message,
        })
    };
    if !(residue.mass_kg_ha >= 0.0 && residue.mass_kg_ha.is_finite()) {
        return bad("mass_kg_ha", format!("{} must be >= 0", residue.mass_kg_ha));
    }
    if residue.mass_kg_ha <= NO_RESIDUE_KG_HA {
        return Ok(());
    }
    if !(residue.n_pct >= 0.0 && residue.n_pct < 100.0) {
        return bad("n_pct", format!("{} % is not in [0, 100)", residue.n_pct));
    }
    // DSSAT leaves everything on the surface when ICRID < 0.01 cm.
    if residue.incorporated_pct != 100.0 || residue.depth_cm.is_nan() || residue.depth_cm < 0.01 {
        return bad(
            "incorporated_pct",
            format!(
                "{} % incorporated to {} cm leaves residue on the surface, which is not \
                 simulated (only fully incorporated residue, ICRIP 100 with ICRID > 0)",
                residue.incorporated_pct, residue.depth_cm
            ),
        );
    }
    if !residue.depth_cm.is_finite() {
        return bad("depth_cm", format!("{} cm", residue.depth_cm));
    }
    Ok(())
}

/// Each layer's share of residue incorporated evenly to `depth_cm` (at least the first layer's
/// depth): its thickness within that depth over the depth (SoilOrg_init FACTOR).
pub fn incorporation_shares(layers: &SoilLayers, depth_cm: f64) -> [f64; MAX_LAYERS] {
    let depth_cm = depth_cm.max(layers.bottom_cm[0]);
    let mut shares = [0.0; MAX_LAYERS];
    for (l, share) in shares.iter_mut().enumerate().take(layers.n) {
        let (top, bottom) = (layers.top_cm[l], layers.bottom_cm[l]);
        *share = if depth_cm <= bottom {
            (depth_cm - top) / depth_cm
        } else {
            layers.thickness_cm[l] / depth_cm
        };
        if bottom >= depth_cm {
            break;
        }
    }
    shares
}

/// Incorporate the (validated) initial residue into the fresh organic matter.
pub fn incorporate(organic: &mut OrganicMatter, layers: &SoilLayers, residue: &SurfaceResidue) {
    if residue.mass_kg_ha <= NO_RESIDUE_KG_HA {
        return;
    }
    let mass_kg_ha = residue.mass_kg_ha * residue.incorporated_pct / 100.0;
    let n_kg_ha = residue.n_pct / 100.0 * mass_kg_ha;
    let shares = incorporation_shares(layers, residue.depth_cm);
    for (l, &share) in shares.iter().enumerate().take(layers.n) {
        if share > 0.0 {
            organic.add_residue(l, mass_kg_ha * share, n_kg_ha * share, MAIZE_ROOT_FRACTIONS);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inputs::soil_profile::SoilProfile;

    fn residue(incorporated_pct: f64, depth_cm: f64) -> SurfaceResidue {
        SurfaceResidue {
            mass_kg_ha: 1000.0,
            n_pct: 0.8,
            incorporated_pct,
            depth_cm,
        }
    }

    #[test]
    fn residue_spreads_evenly_over_the_incorporation_depth() {
        let layers = SoilLayers::from_profile(&SoilProfile::isuv950008()).unwrap();
        let shares = incorporation_shares(&layers, 15.0);
        assert!((shares.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        for (l, &share) in shares.iter().enumerate().take(layers.n) {
            let within = (layers.bottom_cm[l].min(15.0) - layers.top_cm[l]).max(0.0);
            assert!((share - within / 15.0).abs() < 1e-12, "layer {l}");
        }
        let mut om = OrganicMatter::new(&layers, 0.0, &[0.0; MAX_LAYERS]);
        let before: Vec<f64> = (0..layers.n).map(|l| om.fom_total_kg_ha(l)).collect();
        incorporate(&mut om, &layers, &residue(100.0, 15.0));
        let added: f64 = (0..layers.n)
            .map(|l| om.fom_total_kg_ha(l) - before[l])
            .sum();
        let n: f64 = om.fom_n_kg_ha.iter().sum();
        assert!((added - 1000.0).abs() < 1e-9 && (n - 8.0).abs() < 1e-9);
        let below = layers.layer_at(15.5);
        assert_eq!(om.fom_total_kg_ha(below), before[below]);
        // Shallower than the first layer: all of it in the first layer.
        assert_eq!(incorporation_shares(&layers, 1.0)[0], 1.0);
    }

    #[test]
    fn residue_left_on_the_surface_is_refused() {
        assert_eq!(validate(&residue(100.0, 15.0)), Ok(()));
        let e = validate(&residue(50.0, 15.0)).unwrap_err();
        assert_eq!(e.field, "initial_surface_residue.incorporated_pct");
        assert!(e.message.contains("not simulated"), "{}", e.message);
        assert!(validate(&residue(100.0, 0.0)).is_err());
        let none = SurfaceResidue {
            mass_kg_ha: 0.0,
            ..residue(0.0, 0.0)
        };
        assert_eq!(validate(&none), Ok(()));
    }
}
