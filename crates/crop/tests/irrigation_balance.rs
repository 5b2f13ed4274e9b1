//! Irrigation in the water balance on the embedded Ames field with generated weather (no
//! ../shared needed): water is conserved with it (rain + effective irrigation = runoff +
//! drainage + ET + change in soil water), the day-by-day irrigation of `step_with` is the same
//! water as a scheduled event, the efficiency loss is booked, and unsimulated codes are refused.

use cropcrl_crop::soil_layers::SoilLayers;
use cropcrl_crop::soil_water::{SoilSurface, SoilWater};
use cropcrl_crop::{
    DailyState, DayManagement, IrrigationEvent, Management, SimConfig, SimError, Simulation,
    SoilProfile, MAX_LAYERS,
};
use cropcrl_weather::{wgen, Site, WeatherSeries};
use std::sync::Arc;

fn weather(seed: u64) -> Arc<WeatherSeries> {
    Arc::new(wgen::generate(
        &wgen::WgenParams::ames(),
        &Site::ames(),
        2001,
        1,
        seed,
    ))
}

fn management() -> Management {
    Management::ames_reference(2001, 7.5).with_fertilizer_at_dap(0, 150.0)
}

fn config(m: Management) -> Arc<SimConfig> {
    Arc::new(SimConfig::ames_reference(Site::ames(), m))
}

/// Weekly 25 mm sprinkler events from planting for 12 weeks.
fn weekly_events(m: &Management) -> Vec<IrrigationEvent> {
    (0..12)
        .map(|week| IrrigationEvent {
            date: m.plant_date.add_days(7 * week),
            amount_mm: 25.0,
            operation: "IR004".into(),
        })
        .collect()
}

#[test]
fn water_is_conserved_with_scheduled_and_daily_irrigation_at_80_percent_efficiency() {
    for seed in [3, 8, 21] {
        let mut m = management();
        m.irrigation.events = weekly_events(&m);
        m.irrigation.efficiency = 0.8;
        let mut sim = Simulation::new(config(m), weather(seed)).unwrap();
        let start = sim.balances();
        let mut agent_mm = 0.0;
        let mut day = 0;
        let mut last = sim.state();
        while !sim.is_done() {
            let irrigation_mm = if day % 10 == 4 { 12.5 } else { 0.0 };
            agent_mm += irrigation_mm;
            let before = last.irrigation_cum_mm;
            last = sim.step_with(DayManagement {
                n_kg_ha: 0.0,
                irrigation_mm,
            });
            assert_eq!(last.irrigation_cum_mm - before, last.irrigation_mm);
            day += 1;
        }
        let end = sim.balances();
        let applied = 12.0 * 25.0 + agent_mm;
        let result = sim.result();
        assert!(
            (result.irrigation_mm - applied).abs() < 1e-9,
            "{}",
            result.irrigation_mm
        );
        assert!((last.irrigation_cum_mm - applied).abs() < 1e-9);
        assert!((end.irrigation_mm - 0.8 * applied).abs() < 1e-9);
        assert!((end.irrigation_loss_mm - 0.2 * applied).abs() < 1e-9);
        let stored =
            (end.profile_water_mm + end.snow_mm) - (start.profile_water_mm + start.snow_mm);
        let out = end.soil_evaporation_mm + end.transpiration_mm + end.runoff_mm + end.drainage_mm;
        let residual = end.rain_mm + end.irrigation_mm - out - stored;
        assert!(residual.abs() < 0.01, "seed {seed}: residual {residual} mm");
        // The season's ET and rain of SeasonResult are those of the balances.
        assert!((result.rain_mm - end.rain_mm).abs() < 1e-9);
    }
}

#[test]
fn irrigation_given_day_by_day_is_the_same_water_as_a_scheduled_event() {
    let m = management();
    let events = weekly_events(&m);
    let mut scheduled = m.clone();
    scheduled.irrigation.events = events.clone();
    let w = weather(5);
    let mut by_schedule = Simulation::new(config(scheduled), w.clone()).unwrap();
    let start = m.start_date;
    let mut by_agent = Simulation::new(config(m), w).unwrap();
    let mut days = 0;
    while !by_schedule.is_done() {
        let date = start.add_days(days);
        let irrigation_mm = events
            .iter()
            .filter(|e| e.date == date)
            .map(|e| e.amount_mm)
            .sum::<f64>()
            .max(0.0);
        let a = by_schedule.step(0.0);
        let b = by_agent.step_with(DayManagement {
            n_kg_ha: 0.0,
            irrigation_mm,
        });
        assert_eq!(a, b, "{}", a.date);
        days += 1;
    }
    assert!(by_agent.is_done() && days > 100);
    assert_eq!(by_schedule.result().irrigation_mm, 300.0);
}

#[test]
fn step_is_step_with_no_irrigation_and_irrigation_raises_dry_season_et() {
    let w = weather(13);
    let mut plain = Simulation::new(config(management()), w.clone()).unwrap();
    let mut with = Simulation::new(config(management()), w.clone()).unwrap();
    let mut irrigated = Simulation::new(config(management()), w).unwrap();
    let mut plain_days: Vec<DailyState> = Vec::new();
    while !plain.is_done() {
        let n_kg_ha = if plain_days.len() == 40 { 30.0 } else { 0.0 };
        plain_days.push(plain.step(n_kg_ha));
        let s = with.step_with(DayManagement {
            n_kg_ha,
            irrigation_mm: 0.0,
        });
        assert_eq!(plain_days.last(), Some(&s));
        irrigated.step_with(DayManagement {
            n_kg_ha,
            irrigation_mm: 6.0,
        });
    }
    assert_eq!(plain.result(), with.result());
    let (dry, wet) = (plain.result(), irrigated.result());
    assert_eq!(dry.irrigation_mm, 0.0);
    assert!(wet.irrigation_mm > 600.0, "{}", wet.irrigation_mm);
    assert!(
        wet.et_mm > dry.et_mm + 20.0,
        "ET {} vs {}",
        wet.et_mm,
        dry.et_mm
    );
    assert!(wet.drainage_mm > dry.drainage_mm, "drainage");
}

#[test]
fn irrigation_makes_no_curve_number_runoff_but_rain_does() {
    let profile = SoilProfile::isuv950008();
    let layers = SoilLayers::from_profile(&profile).unwrap();
    let surface = SoilSurface::from_profile(&profile);
    let mut sw = [0.0; MAX_LAYERS];
    sw[..layers.n].copy_from_slice(&layers.dul[..layers.n]);
    let start = SoilWater::new(&layers, &sw);
    let mut rained = start;
    let rain = rained.infiltrate_and_drain(&layers, &surface, 40.0, 0.0);
    let mut irrigated = start;
    let irr = irrigated.infiltrate_and_drain_irrigated(&layers, &surface, 0.0, 40.0, 0.0);
    assert!(rain.runoff_mm > 1.0, "rain runoff {}", rain.runoff_mm);
    assert_eq!(irr.runoff_mm, 0.0);
    assert_eq!(irr.infiltration_mm, 40.0);
    assert_eq!(irr.irrigation_mm, 40.0);
    let gained = irrigated.total_mm(&layers) - start.total_mm(&layers);
    assert!((gained + irr.drainage_mm - 40.0).abs() < 1e-9);
    // Rain and irrigation together: the runoff is the rain's alone (as DSSAT's WATBAL).
    let mut both = start;
    let b = both.infiltrate_and_drain_irrigated(&layers, &surface, 40.0, 40.0, 0.0);
    assert_eq!(b.runoff_mm, rain.runoff_mm);
    assert_eq!(b.infiltration_mm, 80.0 - rain.runoff_mm);
}

#[test]
fn flood_codes_and_bad_efficiencies_are_refused_with_the_field() {
    let mut m = management();
    m.irrigation.events = weekly_events(&m);
    m.irrigation.events[3].operation = "IR009".into();
    let e = Simulation::new(config(m.clone()), weather(1)).unwrap_err();
    let SimError::InvalidParameter { name, message } = e else {
        panic!("{e}")
    };
    assert_eq!(name, "irrigation.events[3].operation");
    assert!(message.contains("IR009 on 2001-"), "{message}");
    m.irrigation.events[3].operation = "IR004".into();
    m.irrigation.efficiency = 1.5;
    let e = Simulation::new(config(m), weather(1)).unwrap_err();
    assert!(e.to_string().contains("irrigation.efficiency"), "{e}");
}
