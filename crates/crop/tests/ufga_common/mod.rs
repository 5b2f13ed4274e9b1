//! The UFGA8201 experiment (Gainesville fine sand, cultivar IB0035) from DSSAT's own files in
//! `../shared`, and DSSAT 4.8.2's outputs of it: the treatments are read with the FileX reader
//! and given the irrigation of the FileX (`*IRRIGATION AND WATER MANAGEMENT`) by hand, the soil
//! is the IBMZ910014 profile cut out of SOIL.SOL, the cultivar and ecotype come from
//! MZCER048.CUL/.ECO. `None` (with a message) when ../shared is absent.
#![allow(dead_code)]

use cropcrl_crop::inputs::cul_eco::{read_cultivar, read_ecotype};
use cropcrl_crop::inputs::filex::read_filex;
use cropcrl_crop::inputs::sol::parse_profiles;
use cropcrl_crop::{Irrigation, IrrigationEvent, SimConfig, SoilProfile};
use cropcrl_weather::wth::{self, ReadOptions};
use cropcrl_weather::{Date, WeatherSeries};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared");

fn shared(rel: &str) -> PathBuf {
    Path::new(SHARED).join(rel)
}

/// One soil profile cut out of a multi-profile `.SOL` file (from its `*ID` line to the next).
pub fn profile_from_sol(sol: &Path, id: &str) -> SoilProfile {
    let text = std::fs::read_to_string(sol).unwrap_or_else(|e| panic!("{}: {e}", sol.display()));
    let start = text
        .find(&format!("*{id}"))
        .unwrap_or_else(|| panic!("{id} not in {}", sol.display()));
    let rest = &text[start..];
    let end = rest[1..].find("\n*").map_or(rest.len(), |i| i + 2);
    let profiles = parse_profiles(&rest[..end], sol).unwrap_or_else(|e| panic!("{e}"));
    profiles.into_iter().next().expect("one profile")
}

/// The FileX's irrigation levels (`MI`), as the FileX gives them: level 1 a single 13 mm
/// application (the "rainfed" treatments 1-2), level 2 the full schedule (3-4), level 3 the
/// vegetative-stress schedule (5-6); all IR001 (furrow), EFIR 1.
fn irrigation_level(level: usize) -> Irrigation {
    let level1: &[(u16, f64)] = &[(63, 13.0)];
    let level2: &[(u16, f64)] = &[
        (63, 13.0),
        (77, 10.0),
        (94, 10.0),
        (107, 13.0),
        (111, 18.0),
        (122, 25.0),
        (126, 25.0),
        (129, 13.0),
        (132, 15.0),
        (134, 19.0),
        (137, 20.0),
        (141, 20.0),
        (148, 15.0),
        (158, 19.0),
        (161, 4.0),
        (162, 25.0),
    ];
    let level3: &[(u16, f64)] = &[
        (63, 13.0),
        (77, 10.0),
        (94, 10.0),
        (107, 13.0),
        (111, 18.0),
        (133, 30.0),
        (134, 4.0),
        (137, 20.0),
        (141, 20.0),
        (148, 15.0),
        (158, 19.0),
        (161, 4.0),
        (162, 25.0),
    ];
    let rows = [level1, level2, level3][level - 1];
    Irrigation {
        events: rows
            .iter()
            .map(|&(doy, amount_mm)| IrrigationEvent {
                date: Date::new(1982, doy).unwrap(),
                amount_mm,
                operation: "IR001".into(),
            })
            .collect(),
        efficiency: 1.0,
        automatic: None,
    }
}

/// A treatment ready to run: its configuration and weather.
pub struct Treatment {
    pub number: u32,
    pub config: SimConfig,
    pub weather: Arc<WeatherSeries>,
}

/// UFGA8201's six treatments (irrigation level (n + 1) / 2).
pub fn ufga8201() -> Option<Vec<Treatment>> {
    let mzx = shared("data/dssat-sites/Maize/UFGA8201.MZX");
    if !mzx.is_file() {
        eprintln!("{} not found: UFGA8201 test skipped", mzx.display());
        return None;
    }
    let soil = profile_from_sol(&shared("data/dssat-sites/Soil/SOIL.SOL"), "IBMZ910014");
    let cul = shared("data/dssat/Genotype/MZCER048.CUL");
    let cultivar = read_cultivar(&cul, "IB0035").unwrap_or_else(|e| panic!("{e}"));
    let ecotype = read_ecotype(&cul.with_extension("ECO"), &cultivar.ecotype_id)
        .unwrap_or_else(|e| panic!("{e}"));
    let weather = wth::read_file(
        &shared("data/dssat-sites/Weather/UFGA8201.WTH"),
        &ReadOptions::fill(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let weather = Arc::new(weather);
    let treatments = read_filex(&mzx).unwrap_or_else(|e| panic!("{e}"));
    Some(
        treatments
            .into_iter()
            .map(|t| {
                let mut management = t.management;
                management.irrigation = irrigation_level((t.number as usize).div_ceil(2));
                Treatment {
                    number: t.number,
                    config: SimConfig {
                        site: weather.site.clone(),
                        soil: soil.clone(),
                        cultivar: cultivar.clone(),
                        ecotype: ecotype.clone(),
                        management,
                        co2_ppm: None,
                    },
                    weather: weather.clone(),
                }
            })
            .collect(),
    )
}

/// DSSAT's Summary.OUT of an experiment (`summary.csv`): one map column -> text per treatment.
pub fn summary(experiment: &str) -> Vec<HashMap<String, String>> {
    let path = shared(&format!("reference/dssat-sites/{experiment}/summary.csv"));
    let mut reader = csv::Reader::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
    let header = reader.headers().unwrap().clone();
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            header
                .iter()
                .map(str::to_string)
                .zip(r.iter().map(|v| v.trim().to_string()))
                .collect()
        })
        .collect()
}

/// One day of a DSSAT daily `.OUT` table (`YEAR DOY` plus columns by name).
pub struct OutDay {
    pub date: Date,
    pub values: HashMap<String, f64>,
}

/// The `*RUN n` blocks of a DSSAT daily output file (e.g. SoilWat.OUT), in run order.
pub fn daily_out(experiment: &str, file: &str) -> Vec<Vec<OutDay>> {
    let path = shared(&format!("reference/dssat-sites/{experiment}/{file}"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut runs: Vec<Vec<OutDay>> = Vec::new();
    let mut header: Vec<String> = Vec::new();
    for line in text.lines() {
        if line.starts_with("*RUN") {
            runs.push(Vec::new());
        } else if let Some(h) = line.strip_prefix('@') {
            header = h.split_whitespace().map(str::to_string).collect();
        } else if !header.is_empty() && line.starts_with(' ') && !line.trim().is_empty() {
            let values: HashMap<String, f64> = header
                .iter()
                .cloned()
                .zip(
                    line.split_whitespace()
                        .map(|v| v.parse().unwrap_or(f64::NAN)),
                )
                .collect();
            let (Some(&y), Some(&d)) = (values.get("YEAR"), values.get("DOY")) else {
                continue;
            };
            let Some(date) = Date::new(y as i32, d as u16) else {
                continue;
            };
            if let Some(run) = runs.last_mut() {
                run.push(OutDay { date, values });
            }
        }
    }
    runs
}
