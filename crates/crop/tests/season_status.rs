//! How seasons end: cold kill (1985), weather file ending (1991), maturity, and the engine's
//! value semantics (clone to branch, Send, bounded state size, extra N through `step`).

mod season_common;
use cropcrl_crop::plant::Plant;
use cropcrl_crop::{DailyState, SeasonStatus, Simulation};
use season_common::*;
use std::sync::Arc;

fn run(year: i32, pop: f64, n: f64) -> (Simulation, cropcrl_crop::SeasonResult) {
    let w = Arc::new(weather(year));
    let mut sim = Simulation::new(reference_config(&w, year, pop, n), w).unwrap();
    while !sim.is_done() {
        sim.step(0.0);
    }
    let r = sim.result();
    (sim, r)
}

#[test]
fn cold_1985_kills_the_crop_on_doy_314() {
    let (sim, r) = run(1985, 7.5, 150.0);
    assert_eq!(r.status, SeasonStatus::KilledByCold);
    assert_eq!(r.last_date.doy, 314);
    // DSSAT sets MDAT to the day the crop died (167 days after planting).
    assert_eq!(r.maturity_dap, Some(167));
    assert_eq!(sim.state().date.doy, 314);
}

#[test]
fn weather_1991_ends_before_maturity() {
    let (sim, r) = run(1991, 7.5, 150.0);
    assert_eq!(r.status, SeasonStatus::WeatherEnded);
    assert_eq!(r.last_date.doy, 275, "IUAF9101.WTH ends on DOY 275");
    assert_eq!(r.maturity_dap, None);
    assert_eq!(r.anthesis_dap, Some(66));
    assert!(r.yield_kg_ha > 0.0);
    // Stepping a finished simulation changes nothing.
    let mut again = sim.clone();
    let before = again.state();
    again.step(50.0);
    assert_eq!(again.state(), before);
}

#[test]
fn extra_n_through_step_is_applied_and_counted() {
    let w = Arc::new(weather(1999));
    let mut a = Simulation::new(reference_config(&w, 1999, 7.5, 0.0), w).unwrap();
    for _ in 0..40 {
        a.step(0.0);
    }
    let mut b = a.clone();
    let mineral = |s: &DailyState| s.no3.iter().chain(s.nh4.iter()).sum::<f64>();
    let na = mineral(&a.step(0.0));
    let nb = mineral(&b.step(60.0));
    assert!((b.state().cumsumfert - 60.0).abs() < 1e-9);
    assert!(
        (nb - na - 60.0).abs() < 1.0,
        "mineral N rose by {}",
        nb - na
    );
    while !a.is_done() {
        a.step(0.0);
    }
    while !b.is_done() {
        b.step(0.0);
    }
    assert!(b.result().n_uptake_kg_ha > a.result().n_uptake_kg_ha);
    assert!(b.result().yield_kg_ha > a.result().yield_kg_ha);
}

#[test]
fn simulation_is_a_small_send_value() {
    use cropcrl_crop::soil_nitrogen::SoilNitrogen;
    use cropcrl_crop::soil_temperature::SoilTemperature;
    use cropcrl_crop::soil_water::SoilWater;
    use std::mem::size_of;
    fn is_send<T: Send + Clone>() {}
    is_send::<Simulation>();
    let plant = size_of::<Plant>();
    let sim = size_of::<Simulation>();
    let soil = size_of::<SoilNitrogen>() + size_of::<SoilWater>() + size_of::<SoilTemperature>();
    let state = size_of::<DailyState>();
    eprintln!(
        "size_of Plant {plant} B, soil components {soil} B, DailyState {state} B, Simulation {sim} B"
    );
    // The plant and the engine's own bookkeeping stay within 2 KiB; the whole per-step value
    // (with the soil components and the reported DailyState) stays a few KiB, no heap.
    assert!(plant <= 1024, "plant state {plant} B");
    assert!(
        sim - soil - state <= 2048,
        "engine + plant {} B",
        sim - soil - state
    );
    assert!(sim <= 8192, "per-step state {sim} B");
}

/// Two years of mild constant weather at Ames, starting on 1 January 1999.
fn mild_weather() -> Arc<cropcrl_weather::WeatherSeries> {
    use cropcrl_weather::{DailyWeather, Date, Site, WeatherSeries};
    let mut date = Date::new(1999, 1).unwrap();
    let mut days = Vec::new();
    for _ in 0..730 {
        days.push(DailyWeather {
            date,
            srad_mj_m2: 18.0,
            tmax_c: 24.0,
            tmin_c: 12.0,
            rain_mm: if date.doy.is_multiple_of(4) { 8.0 } else { 0.0 },
            dewp_c: None,
            wind_km_d: None,
            par_mol_m2: None,
            rhum_pct: None,
        });
        date = date.succ();
    }
    Arc::new(WeatherSeries::new(Site::ames(), days).unwrap())
}

#[test]
fn a_season_that_never_matures_is_truncated_at_the_day_limit() {
    let w = mild_weather();
    let base = reference_config(&w, 1999, 7.5, 150.0);
    let mut config = (*base).clone();
    config.cultivar.p5 = 50_000.0;
    let mut sim = Simulation::new(Arc::new(config), w).unwrap();
    let mut days = 0;
    while !sim.is_done() {
        sim.step(0.0);
        days += 1;
    }
    assert_eq!(sim.status(), SeasonStatus::Truncated);
    assert_eq!(days, cropcrl_crop::simulation::MAX_SEASON_DAYS);
    assert!(sim.result().maturity_dap.is_none());
}

#[test]
fn bad_set_ups_are_refused_with_the_reason() {
    use cropcrl_crop::SimError;
    let w = mild_weather();
    let base = reference_config(&w, 1999, 7.5, 0.0);
    let mut zero_pop = (*base).clone();
    zero_pop.management.population_pl_m2 = 0.0;
    match Simulation::new(Arc::new(zero_pop), w.clone()) {
        Err(SimError::InvalidParameter { name, .. }) => assert_eq!(name, "population_pl_m2"),
        other => panic!("expected InvalidParameter, got {:?}", other.map(|_| ())),
    }
    let late = Arc::new(weather(1999));
    let mut early_start = (*base).clone();
    early_start.management.start_date = cropcrl_weather::Date::new(1998, 300).unwrap();
    let err = Simulation::new(Arc::new(early_start), late).err().unwrap();
    assert!(matches!(err, SimError::WeatherStartsLate { .. }), "{err}");
}

#[test]
fn too_deep_a_sowing_never_emerges() {
    // 25 cm: 45 + 6 * 25 = 195 °C·d to emergence exceeds the seed reserves (DGET 150).
    let w = Arc::new(weather(1999));
    let mut config = (*reference_config(&w, 1999, 7.5, 150.0)).clone();
    config.management.sowing_depth_cm = 25.0;
    let mut sim = Simulation::new(Arc::new(config), w).unwrap();
    while !sim.is_done() {
        sim.step(0.0);
    }
    let r = sim.result();
    assert_eq!(r.status, SeasonStatus::Matured);
    assert_eq!(r.emergence_dap, None);
    assert_eq!(r.yield_kg_ha, 0.0);
    assert!(r.maturity_dap.unwrap() < 30, "{:?}", r.maturity_dap);
}
