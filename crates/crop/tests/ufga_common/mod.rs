//! The UFGA8201 experiment and the UFGA grid (Gainesville fine sand, cultivar IB0035) from
//! DSSAT's own files in `../shared`, and DSSAT 4.8.2's outputs of them: the treatments are read
//! with the FileX reader and given the irrigation of the FileX (`*IRRIGATION AND WATER
//! MANAGEMENT` and the automatic line) by a small parser here, the soil
//! is the IBMZ910014 profile cut out of SOIL.SOL, the cultivar and ecotype come from
//! MZCER048.CUL/.ECO. `None` (with a message) when ../shared is absent.
#![allow(dead_code)]

use cropcrl_crop::inputs::cul_eco::{read_cultivar, read_ecotype};
use cropcrl_crop::inputs::filex::parse_filex;
use cropcrl_crop::inputs::sol::parse_profiles;
use cropcrl_crop::{
    AutoIrrigation, AutoIrrigationAmount, Cultivar, Ecotype, Irrigation, IrrigationEvent,
    SimConfig, SoilProfile, SurfaceResidue,
};
use cropcrl_weather::wth::{self, parse_dssat_date, ReadOptions};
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

/// A treatment ready to run: its configuration and weather.
pub struct Treatment {
    pub number: u32,
    pub config: SimConfig,
    pub weather: Arc<WeatherSeries>,
}

/// The Gainesville field: soil IBMZ910014 (from SOIL.SOL), cultivar IB0035 and its ecotype.
pub fn ufga_field() -> (SoilProfile, Cultivar, Ecotype) {
    let soil = profile_from_sol(&shared("data/dssat-sites/Soil/SOIL.SOL"), "IBMZ910014");
    let cul = shared("data/dssat/Genotype/MZCER048.CUL");
    let cultivar = read_cultivar(&cul, "IB0035").unwrap_or_else(|e| panic!("{e}"));
    let ecotype = read_ecotype(&cul.with_extension("ECO"), &cultivar.ecotype_id)
        .unwrap_or_else(|e| panic!("{e}"));
    (soil, cultivar, ecotype)
}

/// The treatments of a FileX on the Gainesville field, each with the irrigation level (MI) of
/// its FileX row, and automatic irrigation where its simulation controls (SM) are `auto_sm`.
fn treatments_of(mzx: &Path, wth: &Path, auto_sm: Option<u32>) -> Vec<Treatment> {
    let text = std::fs::read_to_string(mzx).unwrap();
    let levels = filex_irrigation_levels(&text);
    let mi_sm = filex_mi_sm(&text);
    let residue = filex_initial_residue(&text);
    let weather =
        Arc::new(wth::read_file(wth, &ReadOptions::fill()).unwrap_or_else(|e| panic!("{e}")));
    let (soil, cultivar, ecotype) = ufga_field();
    // The FileX reader reads the first simulation-control level only; the grid's level 2
    // differs from level 1 by IRRIG = A alone, which is given here: read every treatment
    // with level 1.
    let treatments =
        parse_filex(&with_first_controls(&text), mzx).unwrap_or_else(|e| panic!("{e}"));
    treatments
        .into_iter()
        .map(|t| {
            let (mi, sm) = mi_sm[&t.number];
            let mut management = t.management;
            management.irrigation = levels.get(&mi).cloned().unwrap_or_default();
            management.initial_surface_residue = Some(residue.clone());
            if Some(sm) == auto_sm {
                management.irrigation.automatic = Some(grid_auto_irrigation());
            }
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
        .collect()
}

/// UFGA8201's six treatments: irrigation levels 1 (one 13 mm application, the "rainfed"
/// treatments 1-2), 2 (the full schedule, 3-4) and 3 (vegetative stress, 5-6), all IR001.
pub fn ufga8201() -> Option<Vec<Treatment>> {
    let mzx = shared("data/dssat-sites/Maize/UFGA8201.MZX");
    if !mzx.is_file() {
        eprintln!("{} not found: UFGA8201 test skipped", mzx.display());
        return None;
    }
    let wth = shared("data/dssat-sites/Weather/UFGA8201.WTH");
    Some(treatments_of(&mzx, &wth, None))
}

/// The treatments of one year's `ufga_grid/UFGAyy01_grid.MZX`: rainfed (MI 0), the dated
/// 20 mm weekly schedule (MI 1) and automatic irrigation (simulation controls 2).
pub fn ufga_grid_year(year: i32) -> Option<Vec<Treatment>> {
    let yy = year % 100;
    let mzx = shared(&format!(
        "reference/dssat-sites/ufga_grid/UFGA{yy:02}01_grid.MZX"
    ));
    if !mzx.is_file() {
        eprintln!("{} not found: UFGA grid test skipped", mzx.display());
        return None;
    }
    let wth = shared(&format!("data/dssat-sites/Weather/UFGA{yy:02}01.WTH"));
    Some(treatments_of(&mzx, &wth, Some(2)))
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

/// The FileX's `*IRRIGATION AND WATER MANAGEMENT` levels: level -> (EFIR, `IDATE IROP IRVAL`
/// rows), read from the text (the FileX reader of this crate does not read irrigation yet).
pub fn filex_irrigation_levels(text: &str) -> HashMap<u32, Irrigation> {
    let mut levels: HashMap<u32, Irrigation> = HashMap::new();
    let mut in_section = false;
    let mut table = "";
    for line in text.lines() {
        if line.starts_with('*') {
            in_section = line.starts_with("*IRRIGATION");
            continue;
        }
        if !in_section || line.trim().is_empty() || line.starts_with('!') {
            continue;
        }
        if line.starts_with('@') {
            table = if line.contains("IDATE") {
                "events"
            } else {
                "level"
            };
            continue;
        }
        let tokens: Vec<&str> = line.split_whitespace().collect();
        let level: u32 = tokens[0].parse().unwrap();
        let irrigation = levels.entry(level).or_default();
        if table == "level" {
            irrigation.efficiency = tokens[1].parse().unwrap();
        } else {
            irrigation.events.push(IrrigationEvent {
                date: parse_dssat_date(tokens[1]).unwrap(),
                amount_mm: tokens[3].parse().unwrap(),
                operation: tokens[2].into(),
            });
        }
    }
    levels
}

/// The factor levels MI (irrigation) and SM (simulation controls) of each treatment of a FileX
/// (the last 13 tokens of a `*TREATMENTS` row are CU FL SA IC MP MI MF MR MC MT ME MH SM).
pub fn filex_mi_sm(text: &str) -> HashMap<u32, (u32, u32)> {
    let mut out = HashMap::new();
    let mut in_section = false;
    for line in text.lines() {
        if line.starts_with('*') {
            in_section = line.starts_with("*TREATMENTS");
            continue;
        }
        if !in_section || line.starts_with('@') || line.trim().is_empty() {
            continue;
        }
        let tokens: Vec<&str> = line.split_whitespace().collect();
        let levels = &tokens[tokens.len() - 13..];
        let n: u32 = tokens[0].parse().unwrap();
        out.insert(n, (levels[5].parse().unwrap(), levels[12].parse().unwrap()));
    }
    out
}

/// The automatic irrigation of the grid's simulation-control level 2 (`IRRIG = A`, the
/// `AUTOMATIC MANAGEMENT` line `IR 30 50 100 GS000 IR001 10 1`).
pub fn grid_auto_irrigation() -> AutoIrrigation {
    AutoIrrigation {
        management_depth_cm: 30.0,
        threshold_pct: 50.0,
        refill_pct: 100.0,
        end_stage: "GS000".into(),
        operation: "IR001".into(),
        amount: AutoIrrigationAmount::Refill,
        efficiency: 1.0,
    }
}

/// The FileX text with every treatment on simulation-control level 1 (its last factor level).
fn with_first_controls(text: &str) -> String {
    let mut in_section = false;
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        if line.starts_with('*') {
            in_section = line.starts_with("*TREATMENTS");
        }
        let data = in_section && !line.starts_with('*') && !line.starts_with('@');
        match line.trim_end().rsplit_once(' ') {
            Some((head, sm)) if data && sm.parse::<u32>().is_ok() => {
                out.push_str(head);
                out.push_str(&format!(" {:>w$}", 1, w = sm.len()));
            }
            _ => out.push_str(line),
        }
        out.push('\n');
    }
    out
}

/// ICRES ICREN ICRIP ICRID of the (single) `*INITIAL CONDITIONS` level of a FileX.
pub fn filex_initial_residue(text: &str) -> SurfaceResidue {
    let mut lines = text.lines().skip_while(|l| !l.starts_with("*INITIAL"));
    let header = lines
        .find(|l| l.starts_with("@C   PCR"))
        .expect("IC header");
    let row = lines.next().expect("IC row");
    let names: Vec<&str> = header[1..].split_whitespace().collect();
    let values: Vec<&str> = row.split_whitespace().collect();
    let get = |name: &str| -> f64 {
        let i = names.iter().position(|n| *n == name).expect(name);
        values[i].parse().unwrap()
    };
    SurfaceResidue {
        mass_kg_ha: get("ICRES"),
        n_pct: get("ICREN"),
        incorporated_pct: get("ICRIP"),
        depth_cm: get("ICRID"),
    }
}
