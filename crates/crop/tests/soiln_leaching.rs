//! Nitrate moves with water: down with drainage, up with upward flow, out of the bottom only
//! with drainage from the bottom layer, never with zero flow.

mod soiln_common;

use cropcrl_crop::nitrate_transport::move_with_water;
use cropcrl_crop::soil_nitrogen::SoilNitrogen;
use cropcrl_crop::soil_water::WaterFluxes;
use cropcrl_crop::MAX_LAYERS;
use soiln_common::*;

fn profile_sw(layers: &cropcrl_crop::soil_layers::SoilLayers) -> [f64; MAX_LAYERS] {
    let mut sw = [0.0; MAX_LAYERS];
    sw[..layers.n].copy_from_slice(&layers.dul[..layers.n]);
    sw
}

#[test]
fn zero_flux_moves_nothing() {
    let layers = reference_layers();
    let mut no3 = [0.0; MAX_LAYERS];
    for (l, n) in no3.iter_mut().enumerate().take(layers.n) {
        *n = 10.0 + l as f64;
    }
    let mut delta = [0.0; MAX_LAYERS];
    let zero = [0.0; MAX_LAYERS];
    let leached = move_with_water(
        &layers,
        &no3,
        &mut delta,
        &profile_sw(&layers),
        &zero,
        &zero,
    );
    assert_eq!(leached, 0.0);
    assert!(delta.iter().all(|&d| d == 0.0));
}

#[test]
fn drainage_moves_nitrate_down_and_conserves_it() {
    let layers = reference_layers();
    let sw = profile_sw(&layers);
    let mut no3 = [0.0; MAX_LAYERS];
    no3[0] = 20.0;
    let mut down = [0.0; MAX_LAYERS];
    down[0] = 10.0; // 10 mm out of the top layer only
    let mut delta = [0.0; MAX_LAYERS];
    let leached = move_with_water(&layers, &no3, &mut delta, &sw, &down, &[0.0; MAX_LAYERS]);
    // Share of the layer's water that leaves: 1 cm / (0.30 * 5 cm + 1 cm) = 0.4.
    let expected = 20.0 * 1.0 / (sw[0] * layers.thickness_cm[0] + 1.0);
    assert!((delta[0] + expected).abs() < 1e-12 && (delta[1] - expected).abs() < 1e-12);
    assert_eq!(leached, 0.0);
    assert!(delta.iter().sum::<f64>().abs() < 1e-12);
}

#[test]
fn big_drainage_event_carries_nitrate_out_of_the_bottom() {
    let layers = reference_layers();
    let n = layers.n;
    let sw = profile_sw(&layers);
    let mut no3 = [0.0; MAX_LAYERS];
    no3[..n].fill(10.0);
    let mut down = [0.0; MAX_LAYERS];
    down[..n].fill(150.0); // 150 mm through every layer
    let mut delta = [0.0; MAX_LAYERS];
    let leached = move_with_water(&layers, &no3, &mut delta, &sw, &down, &[0.0; MAX_LAYERS]);
    // The bottom layer passes on the share of its water that drains, including what arrived
    // from above the same day, limited to what it held (NFLUX).
    assert!(leached > 5.0 && leached <= 10.0 + 1e-9, "leached {leached}");
    assert!(
        (delta.iter().sum::<f64>() + leached).abs() < 1e-9,
        "N not conserved"
    );
    // More drainage leaches more.
    let mut delta2 = [0.0; MAX_LAYERS];
    down[..n].fill(40.0);
    let leached2 = move_with_water(&layers, &no3, &mut delta2, &sw, &down, &[0.0; MAX_LAYERS]);
    assert!(leached2 < leached && leached2 > 0.0);
    // Like DSSAT, a layer can pass on no more than it held at the start of the day, so nitrate
    // entering an empty layer stays there that day.
    let mut top_only = [0.0; MAX_LAYERS];
    top_only[0] = 50.0;
    let mut delta3 = [0.0; MAX_LAYERS];
    down[..n].fill(150.0);
    let leached3 = move_with_water(
        &layers,
        &top_only,
        &mut delta3,
        &sw,
        &down,
        &[0.0; MAX_LAYERS],
    );
    assert_eq!(leached3, 0.0);
    assert!(delta3[1] > 0.0 && delta3[2..].iter().all(|&d| d == 0.0));
}

#[test]
fn upward_flow_moves_nitrate_towards_the_surface() {
    let layers = reference_layers();
    let sw = profile_sw(&layers);
    let mut no3 = [0.0; MAX_LAYERS];
    no3[2] = 10.0;
    let mut up = [0.0; MAX_LAYERS];
    up[2] = 3.0; // 3 mm upward between layers 3 and 4 (DSSAT UPFLOW(3))
    let mut delta = [0.0; MAX_LAYERS];
    let leached = move_with_water(&layers, &no3, &mut delta, &sw, &[0.0; MAX_LAYERS], &up);
    assert_eq!(leached, 0.0);
    assert!(delta[2] < 0.0 && delta[1] > 0.0);
    assert!((delta[1] + delta[2]).abs() < 1e-12);
}

#[test]
fn daily_leaching_is_reported_and_zero_without_drainage() {
    let layers = reference_layers();
    let mut soil_n = SoilNitrogen::new(&layers, &initial_layers(), 0.0);
    let n = layers.n;
    soil_n.no3_kg_ha[n - 1] = 30.0;
    let sw = profile_sw(&layers);
    let st = [15.0; MAX_LAYERS];
    let none = WaterFluxes {
        runoff_mm: 0.0,
        infiltration_mm: 0.0,
        irrigation_mm: 0.0,
        drainage_mm: 0.0,
        flux_down_mm: [0.0; MAX_LAYERS],
    };
    let day = soil_n.daily(&layers, &sw, &st, &none, &[0.0; MAX_LAYERS]);
    assert_eq!(day.leached_kg_ha, 0.0);
    let mut down = [0.0; MAX_LAYERS];
    down[n - 1] = 40.0;
    let drain = WaterFluxes {
        runoff_mm: 0.0,
        infiltration_mm: 0.0,
        irrigation_mm: 0.0,
        drainage_mm: 40.0,
        flux_down_mm: down,
    };
    let before = soil_n.no3_kg_ha[n - 1];
    let day = soil_n.daily(&layers, &sw, &st, &drain, &[0.0; MAX_LAYERS]);
    let expected = before * 4.0 / (sw[n - 1] * layers.thickness_cm[n - 1] + 4.0);
    assert!(
        (day.leached_kg_ha - expected).abs() < 1e-9,
        "{} vs {expected}",
        day.leached_kg_ha
    );
    assert!((soil_n.totals.leached_kg_ha - expected).abs() < 1e-9);
}
