//! Ritchie's two-stage soil evaporation (DSSAT MESEV R: SOILEV + UP_FLOW), the alternative
//! to the default Suleiman-Ritchie method.
mod soilwater_support;

use cropcrl_crop::evapotranspiration::Canopy;
use cropcrl_crop::soil_water::{unsaturated_flow, EvaporationMethod, SoilWater};
use cropcrl_crop::MAX_LAYERS;
use cropcrl_weather::{DailyWeather, Date};
use soilwater_support::*;

/// A dull day (EO about 2 mm) so that upward flow keeps the thin top layer supplied and the
/// stage rules, not the layer's water, set the rate.
fn sunny(doy: u16) -> DailyWeather {
    DailyWeather {
        date: Date::new(1999, doy).unwrap(),
        srad_mj_m2: 9.0,
        tmax_c: 27.0,
        tmin_c: 14.0,
        rain_mm: 0.0,
        dewp_c: None,
        wind_km_d: None,
        par_mol_m2: None,
        rhum_pct: None,
    }
}

fn at_dul() -> [f64; MAX_LAYERS] {
    let layers = layers();
    let mut sw = [0.0; MAX_LAYERS];
    sw[..11].copy_from_slice(&layers.dul[..11]);
    sw
}

#[test]
fn stage_one_then_square_root_of_time() {
    let layers = layers();
    let surface = surface(); // SLU1 = 9.8 mm
    let mut water = SoilWater::new(&layers, &at_dul())
        .with_evaporation_method(EvaporationMethod::RitchieTwoStage);
    let no_roots = [0.0; MAX_LAYERS];
    let mut es = Vec::new();
    let mut eos = Vec::new();
    for d in 0..12 {
        water.infiltrate_and_drain(&layers, &surface, 0.0, 0.0);
        let et = water.evapotranspire(
            &layers,
            &surface,
            &sunny(160 + d),
            &Canopy::bare(),
            &no_roots,
        );
        es.push(et.es_mm);
        eos.push(et.eos_mm);
        // Only the top layer evaporates with this method.
        assert!(et.es_layer_mm[1..].iter().all(|&e| e == 0.0));
    }
    // Reference recursion (Ritchie 1972) without rain: stage 1 at the potential rate until
    // U = 9.8 mm; on the crossing day ES = EOS - 0.4 excess and SUMES2 = 0.6 excess; then
    // ES = 3.5 sqrt(t+1) - SUMES2 with t = (SUMES2 / 3.5)^2, never above EOS.
    let (mut s1, mut s2) = (0.0_f64, 0.0_f64);
    let mut stages = Vec::new();
    for (d, &e) in es.iter().enumerate() {
        let expected = if s1 < 9.8 {
            s1 += eos[d];
            if s1 > 9.8 {
                let excess = s1 - 9.8;
                s1 = 9.8;
                s2 = 0.6 * excess;
                eos[d] - 0.4 * excess
            } else {
                eos[d]
            }
        } else {
            let t = (s2 / 3.5).powi(2) + 1.0;
            let rate = (3.5 * t.sqrt() - s2).min(eos[d]);
            s2 += rate;
            rate
        };
        stages.push(if s2 > 0.0 { 2 } else { 1 });
        assert!(
            (e - expected).abs() < 1e-9,
            "day {}: {e} vs {expected} ({es:?})",
            d + 1
        );
    }
    assert!(stages.contains(&1) && stages.iter().filter(|&&s| s == 2).count() >= 4);
    assert!(es[11] < 0.6 * es[0], "{es:?}");
    assert!(water.stage2_days > 5.0);
    // Rain refills stage 1: the next day evaporates at the potential rate again.
    water.infiltrate_and_drain(&layers, &surface, 20.0, 0.0);
    let et = water.evapotranspire(&layers, &surface, &sunny(172), &Canopy::bare(), &no_roots);
    assert!(
        (et.es_mm - et.eos_mm).abs() < 1e-9,
        "{} vs {}",
        et.es_mm,
        et.eos_mm
    );
    assert_eq!(water.stage2_days, 0.0);
}

#[test]
fn upward_flow_moves_water_to_a_dry_layer_and_conserves_it() {
    let layers = layers();
    let mut sw = at_dul();
    sw[0] = 0.15;
    sw[1] = 0.18;
    let (delta, flux_mm) = unsaturated_flow(&layers, &sw, &sw);
    // Water moves up into the dry layers.
    assert!(flux_mm[0] > 0.0 && flux_mm[1] > 0.0, "{flux_mm:?}");
    assert!(delta[0] > 0.0);
    // Mass is conserved, no layer above DUL or below LL.
    let moved: f64 = (0..11)
        .map(|l| delta[l] * layers.thickness_cm[l] * 10.0)
        .sum();
    assert!(moved.abs() < 1e-9, "{moved}");
    for l in 0..11 {
        let new = sw[l] + delta[l];
        assert!(new <= layers.dul[l].max(sw[l]) + 1e-9 && new >= layers.ll[l] - 1e-9);
    }
    // A uniform profile at DUL has no gradient within a horizon.
    let (delta, _) = unsaturated_flow(&layers, &at_dul(), &at_dul());
    assert!(delta[..3].iter().all(|d| d.abs() < 1e-12));
}

#[test]
fn season_balance_closes_with_two_stage_evaporation() {
    let layers = layers();
    let surface = surface();
    let weather = read_wth("IUAF9901.WTH");
    let mut water =
        initial_soil_water(&layers).with_evaporation_method(EvaporationMethod::RitchieTwoStage);
    let start = water.total_mm(&layers);
    let rlv = synthetic_rlv(&layers, 2.0, 120.0);
    let (mut rain, mut out) = (0.0, 0.0);
    for day in weather
        .iter()
        .filter(|d| d.date.doy >= 115 && d.date.doy <= 300)
    {
        let lai = if day.date.doy > 160 { 3.0 } else { 0.0 };
        let canopy = Canopy::new(lai, 0.85, 368.0);
        let w = water.snowfall(day.tmax_c, day.rain_mm);
        let f = water.infiltrate_and_drain(&layers, &surface, w, lai);
        let et = water.evapotranspire(&layers, &surface, day, &canopy, &rlv);
        rain += day.rain_mm;
        out += f.runoff_mm + f.drainage_mm + et.es_mm + et.ep_mm;
        for l in 0..11 {
            assert!(water.sw[l] >= 0.0 && water.sw[l] <= layers.sat[l] + 1e-9);
        }
    }
    let residual = rain - out - (water.total_mm(&layers) - start) - water.snow_mm;
    assert!(residual.abs() < 0.1, "residual {residual}");
    assert!(water.es_cum_mm > 50.0 && water.ep_cum_mm > 100.0);
}
