//! CERES-Maize N uptake: limited by demand and by what the soil can give, zero without roots.

#![allow(clippy::needless_range_loop)]

mod soiln_common;

use cropcrl_crop::fertilizer::check_material;
use cropcrl_crop::n_uptake::uptake_water_factor;
use cropcrl_crop::soil_nitrogen::SoilNitrogen;
use cropcrl_crop::MAX_LAYERS;
use soiln_common::*;

fn rich_soil() -> (
    cropcrl_crop::soil_layers::SoilLayers,
    SoilNitrogen,
    [f64; MAX_LAYERS],
) {
    let layers = reference_layers();
    let mut soil_n = SoilNitrogen::new(&layers, &initial_layers(), 0.0);
    let mut sw = [0.0; MAX_LAYERS];
    for l in 0..layers.n {
        soil_n.no3_kg_ha[l] = 20.0;
        soil_n.nh4_kg_ha[l] = 5.0;
        sw[l] = 0.5 * (layers.dul[l] + layers.ll[l]) + 0.05;
    }
    (layers, soil_n, sw)
}

#[test]
fn zero_root_length_gives_zero_uptake() {
    let (layers, mut soil_n, sw) = rich_soil();
    let before = soil_n.clone();
    let u = soil_n.uptake(&layers, &sw, &[0.0; MAX_LAYERS], 10.0);
    assert_eq!(u.total_kg_ha, 0.0);
    assert_eq!(soil_n, before);
}

#[test]
fn uptake_meets_small_demand_exactly() {
    let (layers, mut soil_n, sw) = rich_soil();
    let rlv = [1.0; MAX_LAYERS];
    let mineral_before = soil_n.mineral_n_kg_ha();
    let u = soil_n.uptake(&layers, &sw, &rlv, 2.0);
    assert!(
        (u.total_kg_ha - 2.0).abs() < 1e-9,
        "uptake {}",
        u.total_kg_ha
    );
    assert!((mineral_before - soil_n.mineral_n_kg_ha() - u.total_kg_ha).abs() < 1e-9);
    let per_layer: f64 = (0..layers.n).map(|l| u.no3_kg_ha[l] + u.nh4_kg_ha[l]).sum();
    assert!((per_layer - u.total_kg_ha).abs() < 1e-12);
}

#[test]
fn uptake_never_exceeds_supply_or_what_the_soil_holds() {
    let (layers, mut soil_n, sw) = rich_soil();
    let rlv = [5.0; MAX_LAYERS];
    let potential = soil_n.potential_uptake(&layers, &sw, &rlv);
    let before = soil_n.clone();
    let u = soil_n.uptake(&layers, &sw, &rlv, 1.0e6);
    assert!(u.total_kg_ha <= potential.total_kg_ha + 1e-9);
    assert!(u.total_kg_ha > 0.0);
    for l in 0..layers.n {
        let kg_ppm = layers.kg_ha_per_ppm(l);
        assert!(u.no3_kg_ha[l] <= before.no3_kg_ha[l] - 0.25 * kg_ppm + 1e-9);
        assert!(u.nh4_kg_ha[l] <= (before.nh4_kg_ha[l] - 0.5 * kg_ppm).max(0.0) + 1e-9);
        assert!(soil_n.no3_kg_ha[l] >= 0.25 * kg_ppm - 1e-9);
    }
    // A nearly empty soil gives (almost) nothing.
    let mut poor = SoilNitrogen::new(&layers, &initial_layers(), 0.0);
    poor.no3_kg_ha = [0.0; MAX_LAYERS];
    poor.nh4_kg_ha = [0.0; MAX_LAYERS];
    assert_eq!(poor.uptake(&layers, &sw, &rlv, 5.0).total_kg_ha, 0.0);
}

#[test]
fn uptake_is_zero_in_dry_soil_and_for_no_demand() {
    let (layers, mut soil_n, _) = rich_soil();
    let rlv = [1.0; MAX_LAYERS];
    let mut dry = [0.0; MAX_LAYERS];
    dry[..layers.n].copy_from_slice(&layers.ll[..layers.n]);
    assert_eq!(
        uptake_water_factor(layers.ll[0], layers.ll[0], layers.sat[0]),
        0.0
    );
    assert_eq!(soil_n.uptake(&layers, &dry, &rlv, 5.0).total_kg_ha, 0.0);
    let sw = [0.25; MAX_LAYERS];
    assert_eq!(soil_n.uptake(&layers, &sw, &rlv, 0.0).total_kg_ha, 0.0);
    assert_eq!(soil_n.uptake(&layers, &sw, &rlv, f64::NAN).total_kg_ha, 0.0);
}

#[test]
fn fertilizer_materials_and_placement() {
    let layers = reference_layers();
    let mut soil_n = SoilNitrogen::new(&layers, &initial_layers(), 0.0);
    soil_n.apply_fertilizer(&layers, 100.0, "FE004", 20.0);
    // Anhydrous ammonia injected at 20 cm: all NH4, in the 18-31 cm layer.
    assert_eq!(soil_n.pending.layer_kg_ha(3), [0.0, 100.0, 0.0]);
    let pending_no3: f64 = (0..layers.n)
        .map(|l| soil_n.pending.layer_kg_ha(l)[0])
        .sum();
    assert_eq!(pending_no3, 0.0);
    soil_n.apply_fertilizer(&layers, 40.0, "fe001", 0.0);
    assert_eq!(soil_n.pending.layer_kg_ha(0)[0], 20.0);
    assert!(
        (soil_n.mineral_n_kg_ha() - soil_n.no3_total_kg_ha() - soil_n.nh4_total_kg_ha() - 140.0)
            .abs()
            < 1e-9
    );
    soil_n.apply_fertilizer(&layers, -5.0, "FE005", 0.0);
    assert_eq!(soil_n.totals.fertilizer_kg_ha, 140.0);
    soil_n.apply_fertilizer(&layers, f64::NAN, "FE004", 20.0);
    soil_n.apply_fertilizer(&layers, 10.0, "FE004", f64::NAN);
    assert_eq!(
        soil_n.pending.layer_kg_ha(0)[1],
        10.0 + 20.0,
        "NaN depth goes to the surface layer"
    );
    assert_eq!(soil_n.totals.fertilizer_kg_ha, 150.0);
    let err = check_material("FE999").unwrap_err();
    assert!(err.contains("FE999"), "{err}");
    assert!(check_material("FE010").is_ok());
}

#[test]
fn fertilizer_in_more_layers_than_pending_entries_keeps_every_kg() {
    let layers = reference_layers();
    let mut soil_n = SoilNitrogen::new(&layers, &initial_layers(), 0.0);
    let before = soil_n.total_n_kg_ha();
    // Six depths in six layers: the first MAX_PENDING_LAYERS wait for `daily`, the others
    // enter their pools at once; none is lost or counted twice.
    let depths = [2.0, 10.0, 20.0, 40.0, 60.0, 100.0];
    for (i, depth) in depths.iter().enumerate() {
        soil_n.apply_fertilizer(&layers, 10.0 + i as f64, "FE005", *depth);
    }
    let applied: f64 = (0..depths.len()).map(|i| 10.0 + i as f64).sum();
    assert!((soil_n.total_n_kg_ha() - before - applied).abs() < 1e-9);
    assert_eq!(soil_n.totals.fertilizer_kg_ha, applied);
    let first = soil_n.pending.layer_kg_ha(layers.layer_at(2.0));
    assert!(first.iter().sum::<f64>() > 9.99, "{first:?}");
    assert_eq!(soil_n.pending.layer_kg_ha(layers.layer_at(100.0)), [0.0; 3]);
}
