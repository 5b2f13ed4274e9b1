//! `Simulation::new_like`: a simulation that shares the previous one's set-up when the
//! configuration and the weather's site terms and first day allow it is the very simulation
//! `Simulation::new` builds, and it builds afresh when they do not.

use cropcrl_crop::{DailyState, Management, SimConfig, SimError, Simulation};
use cropcrl_weather::{wgen, Site, WeatherSeries};
use std::sync::Arc;

fn config() -> Arc<SimConfig> {
    Arc::new(SimConfig::ames_reference(
        Site::ames(),
        Management::ames_reference(2001, 7.5).with_fertilizer_at_dap(0, 120.0),
    ))
}

fn year(seed: u64) -> WeatherSeries {
    wgen::generate(&wgen::WgenParams::ames(), &Site::ames(), 2001, 1, seed)
}

fn season(mut sim: Simulation) -> Vec<DailyState> {
    let mut days = Vec::new();
    while !sim.is_done() {
        days.push(sim.step(0.0));
    }
    days
}

#[test]
fn a_shared_set_up_gives_the_fresh_simulation_day_by_day() {
    let config = config();
    let first = Simulation::new(config.clone(), Arc::new(year(1))).unwrap();
    for seed in [2, 3] {
        let w = Arc::new(year(seed));
        let shared = Simulation::new_like(&first, config.clone(), w.clone()).unwrap();
        let fresh = Simulation::new(config.clone(), w).unwrap();
        let (a, b) = (season(shared), season(fresh));
        assert!(a.len() > 100, "{}", a.len());
        assert_eq!(a, b, "seed {seed}");
    }
}

#[test]
fn other_sites_starts_and_configurations_build_afresh() {
    let config = config();
    let first = Simulation::new(config.clone(), Arc::new(year(1))).unwrap();
    // A warmer site (soil temperature's annual mean), a series one day shorter at the start
    // (the start's index), and an equal but separate configuration.
    let mut warm = year(2);
    warm.site.tav_c = Some(14.0);
    let later = year(2);
    let later = WeatherSeries::new(later.site.clone(), later.days()[1..].to_vec()).unwrap();
    let other_config = Arc::new((*config).clone());
    for (c, w) in [
        (config.clone(), warm),
        (config.clone(), later),
        (other_config, year(2)),
    ] {
        let w = Arc::new(w);
        let like = Simulation::new_like(&first, c.clone(), w.clone()).unwrap();
        let fresh = Simulation::new(c, w).unwrap();
        assert_eq!(season(like), season(fresh));
    }
    // Weather that misses the start is refused as by `new`.
    let short = year(2);
    let days = short.days()[200..].to_vec();
    let short = Arc::new(WeatherSeries::new(short.site.clone(), days).unwrap());
    let e = Simulation::new_like(&first, config.clone(), short.clone()).unwrap_err();
    assert!(matches!(e, SimError::WeatherStartsLate { .. }), "{e}");
    assert_eq!(e, Simulation::new(config, short).unwrap_err());
}
