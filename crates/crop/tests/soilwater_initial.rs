//! Initial conditions on the computational layers vs DSSAT's DAS-0 row.
mod soilwater_support;

use cropcrl_crop::inputs::management::iuaf9901_initial_layers;
use cropcrl_crop::soil_water::{initial_layer_values, SoilWater};
use cropcrl_crop::InitialLayer;
use soilwater_support::*;

#[test]
fn initial_sw_matches_dssat_das0_row_to_3_decimals() {
    let layers = layers();
    assert_eq!(layers.n, 11);
    let (sw, nh4, no3) = initial_layer_values(&layers, &iuaf9901_initial_layers());
    let rows = read_daily("daily_1999_pop7.5_N000_at_plant.csv");
    let das0 = &rows[0];
    assert_eq!(das0["das"], "0");
    for (l, &value) in sw.iter().enumerate().take(11) {
        let want = num(das0, &format!("sw{}", l + 1));
        let got = (value * 1000.0).round() / 1000.0;
        assert!(
            (got - want).abs() < 1e-9,
            "layer {}: got {got}, DSSAT {want}",
            l + 1
        );
    }
    // DSSAT's profile total on the DAS-0 row (SWTD, mm, rounded).
    let total = SoilWater::new(&layers, &sw).total_mm(&layers);
    assert!((total - num(das0, "sw_total_mm")).abs() < 0.5, "{total}");
    // NO3 1 ppm to 15 cm, 0.5 ppm for 15-20 cm, none below; no NH4.
    assert!((no3[0] - 1.0).abs() < 1e-12 && (no3[1] - 1.0).abs() < 1e-12);
    assert!((no3[2] - 0.5).abs() < 1e-12);
    assert!((no3[3] - 0.5 * 2.0 / 13.0).abs() < 1e-12);
    assert!(no3[4..11].iter().all(|&v| v == 0.0));
    assert!(nh4[..11].iter().all(|&v| v == 0.0));
}

#[test]
fn initial_values_extend_the_deepest_row_and_weight_by_depth() {
    let layers = layers();
    let table = [
        InitialLayer {
            bottom_cm: 10.0,
            sw: 0.2,
            nh4_ppm: 2.0,
            no3_ppm: 4.0,
        },
        InitialLayer {
            bottom_cm: 40.0,
            sw: 0.3,
            nh4_ppm: 1.0,
            no3_ppm: 1.0,
        },
    ];
    let (sw, nh4, no3) = initial_layer_values(&layers, &table);
    // 5-15 cm: half in each row.
    assert!((sw[1] - 0.25).abs() < 1e-12);
    assert!((nh4[1] - 1.5).abs() < 1e-12);
    assert!((no3[1] - 2.5).abs() < 1e-12);
    // Below 40 cm the last row continues.
    assert!(sw[4..11].iter().all(|&v| (v - 0.3).abs() < 1e-12));
    let (sw, _, _) = initial_layer_values(&layers, &[]);
    assert!(sw.iter().all(|&v| v == 0.0));
}

#[test]
fn water_below_lower_limit_is_raised_as_in_dssat() {
    let layers = layers();
    let mut sw = [0.0; cropcrl_crop::MAX_LAYERS];
    sw[..11].fill(0.01);
    let water = SoilWater::new(&layers, &sw);
    // Top layer may be air dry (0.3 LL), deeper layers not below LL.
    assert!((water.sw[0] - 0.3 * 0.110).abs() < 1e-12);
    assert!((water.sw[1] - 0.110).abs() < 1e-12);
    assert!((water.sw[10] - 0.107).abs() < 1e-12);
}
