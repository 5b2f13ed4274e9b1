//! Test support for whole-season runs of the engine on the reference set-up.
#![allow(dead_code)]

use cropcrl_crop::{Management, SimConfig};
use cropcrl_weather::WeatherSeries;
use std::sync::Arc;

#[path = "../plant_common/mod.rs"]
pub mod plant_common;
pub use plant_common::*;

/// The DSSAT grid set-up for `year`, `pop` plants/m2 and `n_at_plant` kg N/ha at planting.
pub fn reference_config(w: &WeatherSeries, year: i32, pop: f64, n_at_plant: f64) -> Arc<SimConfig> {
    let mut management = Management::ames_reference(year, pop);
    if n_at_plant > 0.0 {
        management = management.with_fertilizer_at_dap(0, n_at_plant);
    }
    Arc::new(SimConfig::ames_reference(w.site.clone(), management))
}

pub fn rmse(pairs: &[(f64, f64)]) -> f64 {
    (pairs.iter().map(|(a, b)| (a - b).powi(2)).sum::<f64>() / pairs.len() as f64).sqrt()
}
