//! Shared helpers of the soil-water tests: the ISUV950008 profile, the shared `.WTH` files and
//! the DSSAT daily reference CSVs in `../shared`.
#![allow(dead_code)]

use cropcrl_crop::inputs::management::iuaf9901_initial_layers;
use cropcrl_crop::soil_layers::SoilLayers;
use cropcrl_crop::soil_water::{initial_layer_values, SoilSurface, SoilWater};
use cropcrl_crop::{SoilProfile, MAX_LAYERS};
use cropcrl_weather::wth::{self, ReadOptions};
use cropcrl_weather::DailyWeather;
use std::collections::HashMap;
use std::path::Path;

pub const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared");

/// ISUV950008 (Clarion loam), the embedded profile (same values as `Soil/ISUV950008.SOL`).
pub fn isuv950008() -> SoilProfile {
    SoilProfile::isuv950008()
}

pub fn layers() -> SoilLayers {
    SoilLayers::from_profile(&isuv950008()).expect("ISUV950008 layers")
}

pub fn surface() -> SoilSurface {
    SoilSurface::from_profile(&isuv950008())
}

/// Soil water at the IUAF9901 initial conditions (DOY 115).
pub fn initial_soil_water(layers: &SoilLayers) -> SoilWater {
    let (sw, _, _) = initial_layer_values(layers, &iuaf9901_initial_layers());
    SoilWater::new(layers, &sw)
}

/// Daily weather of a shared `.WTH` file, read with the weather crate (missing values such as
/// IUAF9901's TMIN -99 on DOY 22, before the season, filled by its explicit repair policy).
pub fn read_wth(name: &str) -> Vec<DailyWeather> {
    let path = format!("{SHARED}/data/dssat/Weather/{name}");
    let series = wth::read_file(Path::new(&path), &ReadOptions::fill())
        .unwrap_or_else(|e| panic!("{path}: {e}"));
    series.days().to_vec()
}

/// Rows of a DSSAT daily reference CSV as column -> text.
pub fn read_daily(name: &str) -> Vec<HashMap<String, String>> {
    let path = format!("{SHARED}/reference/dssat/daily/{name}");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("header")
        .split(',')
        .map(str::to_string)
        .collect();
    lines
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(str::to_string))
                .collect()
        })
        .collect()
}

pub fn num(row: &HashMap<String, String>, col: &str) -> f64 {
    row[col]
        .parse()
        .unwrap_or_else(|_| panic!("column {col}: {:?}", row[col]))
}

/// Root length density for a synthetic crop: `rlv0` at the surface, falling with depth.
pub fn synthetic_rlv(layers: &SoilLayers, rlv0: f64, depth_cm: f64) -> [f64; MAX_LAYERS] {
    let mut rlv = [0.0; MAX_LAYERS];
    for (l, r) in rlv.iter_mut().enumerate().take(layers.n) {
        let mid = 0.5 * (layers.top_cm[l] + layers.bottom_cm[l]);
        if mid < depth_cm {
            *r = rlv0 * (1.0 - mid / depth_cm);
        }
    }
    rlv
}
