//! Single processes of the soil water balance against hand-computed values and expected behaviour.
mod soilwater_support;

use cropcrl_crop::evapotranspiration::{priestley_taylor_eo_mm, transpiration_ratio, Canopy};
use cropcrl_crop::root_water_uptake::{extract_water, water_stress};
use cropcrl_crop::soil_water::{scs_runoff_mm, SoilWater};
use cropcrl_crop::MAX_LAYERS;
use cropcrl_weather::{DailyWeather, Date};
use soilwater_support::*;

fn uniform_sw(value: f64) -> [f64; MAX_LAYERS] {
    let mut sw = [0.0; MAX_LAYERS];
    sw[..11].fill(value);
    sw
}

fn day(doy: u16, srad: f64, tmax: f64, tmin: f64, rain: f64) -> DailyWeather {
    DailyWeather {
        date: Date::new(1999, doy).unwrap(),
        srad_mj_m2: srad,
        tmax_c: tmax,
        tmin_c: tmin,
        rain_mm: rain,
        dewp_c: None,
        wind_km_d: None,
        par_mol_m2: None,
        rhum_pct: None,
    }
}

#[test]
fn scs_runoff_matches_hand_computation() {
    let layers = layers();
    // CN 84: SMX = 254 (100/84 - 1) = 48.381 mm. With SW1 = SW2 = 0.189, SAT 0.361, LL 0.110:
    // SWABI = 0.15 * 2 * (0.361-0.189)/(0.361-0.055) = 0.168627; Ia = 8.158 mm.
    let sw = uniform_sw(0.189);
    let r44 = scs_runoff_mm(&layers, &sw, 84.0, 44.0);
    assert!((r44 - 15.2527).abs() < 1e-3, "{r44}"); // (44-8.158)^2/(44+0.83137*48.381)
    let r15 = scs_runoff_mm(&layers, &sw, 84.0, 15.0);
    assert!((r15 - 0.84763).abs() < 1e-4, "{r15}");
    assert_eq!(scs_runoff_mm(&layers, &sw, 84.0, 5.0), 0.0); // below initial abstraction
    assert_eq!(scs_runoff_mm(&layers, &sw, 84.0, 0.0), 0.0);
    // Wetter top layers: smaller abstraction, more runoff (SW 0.33: SWABI 0.0304).
    let wet = scs_runoff_mm(&layers, &uniform_sw(0.33), 84.0, 20.0);
    assert!((wet - 5.13142).abs() < 1e-4, "{wet}");
    // Higher curve number, more runoff.
    assert!(scs_runoff_mm(&layers, &sw, 95.0, 44.0) > r44);
}

#[test]
fn runoff_is_removed_before_infiltration() {
    let layers = layers();
    let surface = surface();
    let mut water = SoilWater::new(&layers, &uniform_sw(0.189));
    let before = water.total_mm(&layers);
    let f = water.infiltrate_and_drain(&layers, &surface, 44.0, 0.0);
    assert!((f.runoff_mm - 15.2527).abs() < 1e-3);
    assert!((f.infiltration_mm - (44.0 - f.runoff_mm)).abs() < 1e-12);
    let gained = water.total_mm(&layers) - before;
    assert!((gained - (f.infiltration_mm - f.drainage_mm)).abs() < 1e-9);
    // The wetting front: top layers gain, the deepest layers do not.
    assert!(water.sw[0] > 0.3 && water.sw[10] < 0.19);
    // Flux out of each layer decreases with depth on a dry profile.
    assert!(f.flux_down_mm[0] >= f.flux_down_mm[3] && f.flux_down_mm[3] >= f.flux_down_mm[10]);
}

#[test]
fn drainage_from_a_saturated_profile_follows_sldr() {
    let layers = layers();
    let surface = surface();
    // All layers at SAT; layer 11: SAT 0.369, DUL 0.229, 20 cm: flux out of a layer is
    // what drains from it plus what comes from above, so the bottom flux is the profile sum.
    let mut sat = [0.0; MAX_LAYERS];
    sat[..11].copy_from_slice(&layers.sat[..11]);
    let mut water = SoilWater::new(&layers, &sat);
    let f = water.infiltrate_and_drain(&layers, &surface, 0.0, 0.0);
    let expected_cm: f64 = (0..11)
        .map(|l| (layers.sat[l] - layers.dul[l]) * 0.40 * layers.thickness_cm[l])
        .sum();
    assert!(
        (f.drainage_mm - expected_cm * 10.0).abs() < 1e-9,
        "{}",
        f.drainage_mm
    );
    // No layer may exceed saturation or drain below DUL in a day.
    for l in 0..11 {
        assert!(water.sw[l] <= layers.sat[l] + 1e-12);
        assert!(water.sw[l] >= layers.dul[l] - 1e-12);
    }
}

#[test]
fn priestley_taylor_matches_hand_computation() {
    // SRAD 20, TMAX 25, TMIN 15, albedo 0.09, no crop:
    // TD = 21; EEQ = 20*23.923*(2.04e-4 - 1.83e-4*0.09)*(21+29) = 4.4863; EO = 1.1 EEQ.
    let eo = priestley_taylor_eo_mm(0.09, 20.0, 25.0, 15.0, 0.0);
    let eeq = 20.0 * 23.923 * (2.04e-4 - 1.83e-4 * 0.09) * 50.0;
    assert!((eo - 1.1 * eeq).abs() < 1e-12);
    assert!((eo - 4.93497).abs() < 1e-4, "{eo}");
    // Hot day: the 1.1 factor grows by 0.05 per degree above 35 °C.
    let hot = priestley_taylor_eo_mm(0.09, 20.0, 38.0, 22.0, 0.0);
    let eeq_hot = 20.0 * 23.923 * (2.04e-4 - 1.83e-4 * 0.09) * (0.6 * 38.0 + 0.4 * 22.0 + 29.0);
    assert!((hot - eeq_hot * (3.0 * 0.05 + 1.1)).abs() < 1e-12);
    // A full canopy raises the albedo towards 0.23 and lowers EO.
    assert!(priestley_taylor_eo_mm(0.09, 20.0, 25.0, 15.0, 4.0) < eo);
}

#[test]
fn transpiration_ratio_falls_with_co2() {
    assert_eq!(transpiration_ratio(330.0, 20.0, None, 3.0), 1.0);
    let r = transpiration_ratio(368.0, 20.0, None, 3.0);
    assert!(r < 1.0 && r > 0.9, "{r}");
    assert!(transpiration_ratio(550.0, 20.0, None, 3.0) < r);
    assert_eq!(transpiration_ratio(550.0, 20.0, None, 0.0), 1.0);
}

#[test]
fn water_stress_factors() {
    // No demand: no stress.
    assert_eq!(water_stress(0.0, 0.0, 1.5), (1.0, 1.0));
    // Supply well above demand.
    assert_eq!(water_stress(9.0, 5.0, 1.5), (1.0, 1.0));
    // Supply 1.2 x demand: expansion stressed (1.2/1.5), photosynthesis not.
    let (swfac, turfac) = water_stress(6.0, 5.0, 1.5);
    assert_eq!(swfac, 1.0);
    assert!((turfac - 0.8).abs() < 1e-12);
    // Supply half the demand.
    let (swfac, turfac) = water_stress(2.5, 5.0, 1.5);
    assert!((swfac - 0.5).abs() < 1e-12);
    assert!((turfac - 0.5 / 1.5).abs() < 1e-12);
}

#[test]
fn swfac_is_one_when_wet_and_falls_as_the_soil_dries() {
    let layers = layers();
    let surface = surface();
    let mut dul = [0.0; MAX_LAYERS];
    dul[..11].copy_from_slice(&layers.dul[..11]);
    let mut water = SoilWater::new(&layers, &dul);
    let canopy = Canopy::new(3.5, 0.85, 368.0);
    let rlv = synthetic_rlv(&layers, 2.0, 100.0);
    let hot = day(200, 25.0, 32.0, 20.0, 0.0);
    let mut history = Vec::new();
    for _ in 0..60 {
        water.infiltrate_and_drain(&layers, &surface, 0.0, canopy.lai);
        let et = water.evapotranspire(&layers, &surface, &hot, &canopy, &rlv);
        assert!(et.ep_mm <= et.eop_mm + 1e-9 && et.ep_mm <= et.trwu_mm + 1e-9);
        assert!(et.turfac <= et.swfac + 1e-12);
        history.push(et);
    }
    assert_eq!(history[0].swfac, 1.0);
    assert_eq!(history[0].turfac, 1.0);
    let last = history.last().unwrap();
    assert!(last.swfac < 0.5, "SWFAC after 60 dry days: {}", last.swfac);
    for w in history.windows(2) {
        assert!(w[1].swfac <= w[0].swfac + 1e-9);
        assert!(w[1].turfac <= w[0].turfac + 1e-9);
    }
    // Roots stop at the lower limit; only evaporation (which draws on every layer in the
    // Suleiman-Ritchie method) may dry a layer further, down to air dry (0.3 LL).
    for l in 0..11 {
        assert!(
            water.sw[l] >= 0.3 * layers.ll[l] - 1e-9,
            "layer {l}: {}",
            water.sw[l]
        );
    }
}

#[test]
fn uptake_is_scaled_to_demand_and_stops_at_the_lower_limit() {
    let layers = layers();
    let sw = uniform_sw(0.2);
    let mut available = sw;
    available[2] = layers.ll[2] + 0.001; // 0.03 mm left above LL in this 3 cm layer
    let mut potential = [0.0; MAX_LAYERS];
    potential[..4].copy_from_slice(&[1.0, 2.0, 0.5, 0.5]);
    let up = extract_water(&layers, &sw, &available, &potential, 2.0);
    // Demand 2 of potential 4: half of each layer's potential, layer 3 limited to 0.03 mm.
    assert!((up[0] - 0.5).abs() < 1e-12 && (up[1] - 1.0).abs() < 1e-12);
    assert!((up[2] - 0.03).abs() < 1e-9 && (up[3] - 0.25).abs() < 1e-12);
    // Demand above the potential: each layer gives its potential.
    let up = extract_water(&layers, &sw, &sw, &potential, 10.0);
    assert!((up[..4].iter().sum::<f64>() - 4.0).abs() < 1e-12);
    // A layer at the lower limit gives nothing.
    let mut dry = sw;
    dry[0] = layers.ll[0];
    let up = extract_water(&layers, &dry, &dry, &potential, 10.0);
    assert_eq!(up[0], 0.0);
    assert!(extract_water(&layers, &sw, &sw, &potential, 0.0)
        .iter()
        .all(|&u| u == 0.0));
}

#[test]
fn soil_evaporation_has_a_potential_and_a_falling_stage() {
    let layers = layers();
    let surface = surface();
    let mut water = SoilWater::new(&layers, &uniform_sw(0.25));
    let no_roots = [0.0; MAX_LAYERS];
    let bare = Canopy::bare();
    let sunny = day(160, 22.0, 27.0, 14.0, 0.0);
    // Wet the surface with 25 mm.
    water.infiltrate_and_drain(&layers, &surface, 25.0, 0.0);
    let mut es = Vec::new();
    let mut eos = Vec::new();
    let mut first = None;
    for _ in 0..20 {
        let et = water.evapotranspire(&layers, &surface, &sunny, &bare, &no_roots);
        first.get_or_insert(et);
        assert!(et.es_mm <= et.eos_mm + 1e-9);
        assert_eq!(et.ep_mm, 0.0);
        es.push(et.es_mm);
        eos.push(et.eos_mm);
        water.infiltrate_and_drain(&layers, &surface, 0.0, 0.0);
    }
    let first = first.unwrap();
    // Bare soil: potential soil evaporation equals EO.
    assert!((first.eos_mm - first.eo_mm).abs() < 1e-12);
    // Suleiman-Ritchie (DSSAT MESEV S): while a layer of the top metre is above DUL the
    // profile is "wet" and evaporation runs at the potential rate (energy limited); once the
    // profile is below DUL the rate is set by the soil and falls day by day.
    let at_potential = es
        .iter()
        .zip(&eos)
        .filter(|(e, p)| (*e - *p).abs() < 1e-9)
        .count();
    assert!(at_potential >= 1, "{es:?}");
    for w in es[8..].windows(2) {
        assert!(w[1] < w[0], "{es:?}");
    }
    assert!(es[19] < 0.2 * first.eos_mm, "day 20 ES {}", es[19]);
    // The top layer dries most, but never below air dry (0.3 LL).
    assert!(water.sw[0] < water.sw[3]);
    assert!(water.sw[0] >= 0.3 * layers.ll[0] - 1e-12);
    // A canopy shades the soil: EOS = EO exp(-KEP LAI).
    let mut wet = SoilWater::new(&layers, &uniform_sw(0.3));
    let shaded = Canopy::new(3.0, 0.85, 330.0);
    wet.infiltrate_and_drain(&layers, &surface, 25.0, 0.0);
    let et = wet.evapotranspire(&layers, &surface, &sunny, &shaded, &no_roots);
    assert!((et.eos_mm - et.eo_mm * (-shaded.kep() * 3.0).exp()).abs() < 1e-12);
    // Energy-limited: the wet soil could lose more, so it loses exactly the potential.
    assert!(
        (et.es_mm - et.eos_mm).abs() < 1e-9,
        "ES {} EOS {}",
        et.es_mm,
        et.eos_mm
    );
    assert!(wet.stage1_cum_mm > 0.0 && wet.stage2_days == 0.0);
}

#[test]
fn snow_is_stored_and_melts_on_warm_days() {
    let layers = layers();
    let mut water = SoilWater::new(&layers, &uniform_sw(0.2));
    assert_eq!(water.snowfall(-2.0, 10.0), 0.0);
    assert_eq!(water.snow_mm, 10.0);
    // Melt: TMAX + 0.4 rain = 3 + 0.8 mm.
    let reaching = water.snowfall(3.0, 2.0);
    assert!((reaching - (2.0 + 3.8)).abs() < 1e-12);
    assert!((water.snow_mm - 6.2).abs() < 1e-12);
    let reaching = water.snowfall(20.0, 0.0);
    assert!((reaching - 6.2).abs() < 1e-12);
    assert_eq!(water.snow_mm, 0.0);
}
