//! Test support for the plant tests: reference data paths, a CSV reader, and a
//! "potential production" run of the plant alone (no water or N limitation) on real weather.
#![allow(dead_code)]

use cropcrl_crop::co2::mauna_loa_ppm;
use cropcrl_crop::inputs::soil_profile::{SoilLayerInput, SoilProfile};
use cropcrl_crop::inputs::species::Species;
use cropcrl_crop::phenology::{day_lengths_h, PhenologyInput};
use cropcrl_crop::plant::{CropFailure, CropParams, Plant, PlantDay};
use cropcrl_crop::soil_layers::SoilLayers;
use cropcrl_crop::{Cultivar, Ecotype, MAX_LAYERS};
use cropcrl_weather::wth::{read_file, ReadOptions};
use cropcrl_weather::{Date, WeatherSeries};
use std::collections::HashMap;
use std::path::PathBuf;

pub fn shared(rel: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/")).join(rel)
}

pub fn weather(year: i32) -> WeatherSeries {
    let path = shared(&format!("data/dssat/Weather/IUAF{:02}01.WTH", year % 100));
    read_file(&path, &ReadOptions::fill()).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A CSV file as header -> column index plus rows of fields.
pub struct Csv {
    pub columns: HashMap<String, usize>,
    pub rows: Vec<Vec<String>>,
}

impl Csv {
    pub fn read(rel: &str) -> Csv {
        let path = shared(rel);
        let text =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut lines = text.lines();
        let columns = lines
            .next()
            .unwrap()
            .split(',')
            .enumerate()
            .map(|(i, c)| (c.to_string(), i))
            .collect();
        let rows = lines
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect();
        Csv { columns, rows }
    }

    pub fn get<'a>(&self, row: &'a [String], col: &str) -> &'a str {
        &row[self.columns[col]]
    }

    pub fn num(&self, row: &[String], col: &str) -> Option<f64> {
        self.get(row, col).parse().ok()
    }
}

/// A uniform deep loam on which nothing limits the crop in these tests.
pub fn test_layers() -> SoilLayers {
    let layer = |bottom_cm| SoilLayerInput {
        bottom_cm,
        ll: 0.12,
        dul: 0.30,
        sat: 0.45,
        srgf: 1.0,
        ksat_cm_h: None,
        bulk_density_g_cm3: 1.3,
        org_carbon_pct: 1.0,
        clay_pct: None,
        silt_pct: None,
        coarse_pct: None,
        total_n_pct: None,
        ph_water: None,
        ph_buffer: None,
        cec_cmol_kg: None,
    };
    let p = SoilProfile {
        id: "TEST".into(),
        description: String::new(),
        albedo: 0.13,
        slu1_mm: 6.0,
        drainage_rate: 0.5,
        runoff_curve: 70.0,
        mineralization_factor: 1.0,
        fertility_factor: 1.0,
        lat_deg: None,
        repaired: Vec::new(),
        layers: vec![layer(30.0), layer(60.0), layer(150.0)],
    };
    SoilLayers::from_profile(&p).unwrap()
}

/// Outcome of a potential-production run.
pub struct PotentialRun {
    pub emergence_dap: Option<i32>,
    pub silking_dap: Option<i32>,
    pub maturity_dap: Option<i32>,
    pub killed_by_cold: bool,
    pub early_maturity: bool,
    pub last_doy: u16,
    pub plant: Plant,
}

/// Run the plant from planting (DOY 147) with no water or N limitation.
pub fn potential_season(w: &WeatherSeries, year: i32, plants_m2: f64) -> PotentialRun {
    let cul = Cultivar::ib1052();
    let eco = Ecotype::ib0001();
    let sp = Species::mzcer048();
    let params = CropParams {
        cultivar: &cul,
        ecotype: &eco,
        species: &sp,
    };
    let layers = test_layers();
    let sw = [0.3; MAX_LAYERS];
    let plant_date = Date::new(year, 147).unwrap();
    let mut plant = Plant::new();
    plant.plants_m2 = plants_m2;
    let mut date = plant_date;
    let mut last_doy = date.doy;
    while let Some(day) = w.get(date) {
        let dap = plant_date.days_until(date) as i32;
        let (dayl_h, twilen_h) = day_lengths_h(w.site.lat_deg, date.doy);
        let input = PhenologyInput {
            tmax_c: day.tmax_c,
            tmin_c: day.tmin_c,
            srad_mj_m2: day.srad_mj_m2,
            dayl_h,
            twilen_h,
            leaf_no: plant.leaf_no,
            seed_sw: [0.3, 0.3],
            seed_ll: [0.12, 0.12],
            max_days_to_germinate: sp.dsgt_d,
            max_emergence_tt: sp.dget,
        };
        plant.develop(&input, &params, 4.0, dap);
        let pd = PlantDay {
            tmax_c: day.tmax_c,
            tmin_c: day.tmin_c,
            srad_mj_m2: day.srad_mj_m2,
            co2_ppm: mauna_loa_ppm(year),
            swfac: 1.0,
            turfac: 1.0,
            lifac: cropcrl_crop::growth::light_extinction(76.0, 7.5),
            slpf: 1.0,
            dap,
        };
        let g = plant.grow(&pd, &params, &layers, &sw);
        if g.grew {
            let _ = plant.take_up_n(&g, g.demand_kg_ha);
        }
        last_doy = date.doy;
        if plant.phenology.is_mature() || dap > 250 {
            break;
        }
        date = date.succ();
    }
    let done = plant.phenology.completed_dap;
    PotentialRun {
        emergence_dap: done[9],
        silking_dap: done[3],
        maturity_dap: if plant.phenology.is_mature() {
            done[6]
        } else {
            None
        },
        killed_by_cold: plant.failure == Some(CropFailure::Cold),
        early_maturity: plant.early_maturity,
        last_doy,
        plant,
    }
}

pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}
