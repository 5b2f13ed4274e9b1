//! Shared helpers of the soil-water tests: the ISUV950008 profile, a minimal reader of the
//! 4-column IUAF `.WTH` files and of the DSSAT daily reference CSVs in `../shared`.
#![allow(dead_code)]

use cropcrl_crop::inputs::management::iuaf9901_initial_layers;
use cropcrl_crop::soil_layers::SoilLayers;
use cropcrl_crop::soil_water::{initial_layer_values, SoilSurface, SoilWater};
use cropcrl_crop::{SoilLayerInput, SoilProfile, MAX_LAYERS};
use cropcrl_weather::{DailyWeather, Date};
use std::collections::HashMap;

pub const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared");

/// ISUV950008 (Clarion loam) as written in `Soil/ISUV950008.SOL`.
pub fn isuv950008() -> SoilProfile {
    // SLB, SLLL, SDUL, SSAT, SRGF, SBDM, SLOC, SLCL, SLHW
    let rows = [
        (5.0, 0.110, 0.300, 0.361, 1.0, 1.45, 2.03, 21.0, 6.4),
        (18.0, 0.110, 0.300, 0.361, 1.0, 1.45, 2.03, 21.0, 6.4),
        (31.0, 0.110, 0.300, 0.361, 1.0, 1.45, 2.03, 21.0, 6.4),
        (46.0, 0.110, 0.300, 0.361, 1.0, 1.45, 2.03, 27.0, 6.4),
        (56.0, 0.129, 0.310, 0.371, 1.0, 1.60, 0.44, 27.0, 6.7),
        (66.0, 0.129, 0.310, 0.371, 1.0, 1.60, 0.44, 27.0, 6.7),
        (91.0, 0.129, 0.310, 0.371, 0.5, 1.60, 0.44, 27.0, 6.7),
        (111.0, 0.107, 0.229, 0.369, 0.5, 1.60, 0.15, 17.0, 7.9),
        (132.0, 0.107, 0.229, 0.369, 0.5, 1.60, 0.15, 17.0, 7.9),
        (152.0, 0.107, 0.229, 0.369, 0.5, 1.60, 0.15, 17.0, 7.9),
    ];
    SoilProfile {
        id: "ISUV950008".into(),
        description: "CLARION LOAM".into(),
        albedo: 0.09,
        slu1_mm: 9.8,
        drainage_rate: 0.40,
        runoff_curve: 84.0,
        mineralization_factor: 0.5,
        fertility_factor: 1.0,
        lat_deg: Some(42.0),
        layers: rows
            .iter()
            .map(
                |&(b, ll, dul, sat, srgf, bd, oc, clay, ph)| SoilLayerInput {
                    bottom_cm: b,
                    ll,
                    dul,
                    sat,
                    srgf,
                    ksat_cm_h: Some(3.30),
                    bulk_density_g_cm3: bd,
                    org_carbon_pct: oc,
                    clay_pct: Some(clay),
                    silt_pct: None,
                    coarse_pct: None,
                    total_n_pct: None,
                    ph_water: Some(ph),
                    ph_buffer: None,
                    cec_cmol_kg: None,
                },
            )
            .collect(),
    }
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

/// Minimal reader of a DSSAT `.WTH` file with the columns DATE SRAD TMAX TMIN RAIN
/// (lines starting with `!` are comments; -99 kept as is).
pub fn read_wth(name: &str) -> Vec<DailyWeather> {
    let path = format!("{SHARED}/data/dssat/Weather/{name}");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut days = Vec::new();
    let mut in_data = false;
    for line in text.lines() {
        if line.starts_with('!') || line.trim().is_empty() {
            continue;
        }
        if line.starts_with("@DATE") {
            in_data = true;
            continue;
        }
        if !in_data {
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        let code: u32 = f[0].parse().expect("date");
        let yy = (code / 1000) as i32;
        let year = if yy < 50 { 2000 + yy } else { 1900 + yy };
        let doy = (code % 1000) as u16;
        let num = |i: usize| f[i].parse::<f64>().expect("number");
        days.push(DailyWeather {
            date: Date::new(year, doy).expect("date"),
            srad_mj_m2: num(1),
            tmax_c: num(2),
            tmin_c: num(3),
            rain_mm: num(4),
            dewp_c: None,
            wind_km_d: None,
            par_mol_m2: None,
            rhum_pct: None,
        });
    }
    days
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
