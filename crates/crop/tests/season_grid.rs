//! The engine over the baseline rows of DSSAT's odd-year grid (10 years x 2 populations x 14 N
//! schedules): season outputs against DSSAT 4.8's Summary.OUT, on rows DSSAT ran to maturity.

mod season_common;
use cropcrl_crop::{run_season, Management, SeasonStatus, SimConfig};
use season_common::*;
use std::collections::HashMap;
use std::sync::Arc;

#[test]
fn baseline_grid_matches_dssat_season_outputs() {
    let csv = Csv::read("reference/dssat/dssat_grid_odd_years.csv");
    let mut weather_by_year = HashMap::new();
    let mut errs: HashMap<&str, Vec<f64>> = HashMap::new();
    let mut n = 0;
    let mut status_mismatch = 0;
    for r in csv
        .rows
        .iter()
        .filter(|r| csv.get(r, "scenario") == "baseline")
    {
        let status = csv.get(r, "status");
        if status != "ok" {
            continue;
        }
        let year: i32 = csv.get(r, "year").parse().unwrap();
        let pop = csv.num(r, "population_pl_m2").unwrap();
        let w = weather_by_year
            .entry(year)
            .or_insert_with(|| Arc::new(weather(year)))
            .clone();
        let mut m = Management::ames_reference(year, pop);
        let at_plant = csv.num(r, "n_at_plant_kg_ha").unwrap_or(0.0);
        if at_plant > 0.0 {
            m = m.with_fertilizer_at_dap(0, at_plant);
        }
        let later = csv.num(r, "n_topdress_kg_ha").unwrap_or(0.0);
        if later > 0.0 {
            let dap = csv.num(r, "n_topdress_dap").unwrap() as i64;
            m = m.with_fertilizer_at_dap(dap, later);
        }
        let base = reference_config(&w, year, pop, 0.0);
        let config = Arc::new(SimConfig {
            management: m,
            ..(*base).clone()
        });
        let res = run_season(config, w).unwrap();
        n += 1;
        if res.status != SeasonStatus::Matured {
            // DSSAT's one 1985 row that matured (DOY 315) a day after the cold kill of the others.
            eprintln!(
                "{year} {pop} {}: {:?}",
                csv.get(r, "n_schedule"),
                res.status
            );
            status_mismatch += 1;
            continue;
        }
        let mut push = |k: &'static str, sim: f64, col: &str| {
            if let Some(obs) = csv.num(r, col) {
                errs.entry(k).or_default().push(sim - obs);
            }
        };
        push("HWAM", res.yield_kg_ha, "HWAM_kg_ha");
        if (res.yield_kg_ha - csv.num(r, "HWAM_kg_ha").unwrap()).abs() > 1200.0 {
            eprintln!(
                "large HWAM error: {year} {pop} {}: {:.0} vs {} (CWAM {:.0} vs {}, H#AM {:.0} vs {}, LAIX {:.1} vs {}, ETCM {:.0} vs {}, NUCM {:.0} vs {})",
                csv.get(r, "n_schedule"),
                res.yield_kg_ha,
                csv.get(r, "HWAM_kg_ha"),
                res.tops_kg_ha,
                csv.get(r, "CWAM_kg_ha"),
                res.kernels_m2,
                csv.get(r, "H#AM_m2"),
                res.lai_max,
                csv.get(r, "LAIX"),
                res.et_mm,
                csv.get(r, "ETCM_mm"),
                res.n_uptake_kg_ha,
                csv.get(r, "NUCM_kg_ha"),
            );
        }
        if csv.num(r, "n_total_kg_ha").unwrap_or(0.0) >= 150.0 {
            push("HWAM(N>=150)", res.yield_kg_ha, "HWAM_kg_ha");
            push("CWAM(N>=150)", res.tops_kg_ha, "CWAM_kg_ha");
        }
        push("CWAM", res.tops_kg_ha, "CWAM_kg_ha");
        push("NUCM", res.n_uptake_kg_ha, "NUCM_kg_ha");
        push("LAIX", res.lai_max, "LAIX");
        push("ADAT", res.anthesis_dap.unwrap_or(-99) as f64, "ADAT_dap");
        push("MDAT", res.maturity_dap.unwrap_or(-99) as f64, "MDAT_dap");
        push("ETCM", res.et_mm, "ETCM_mm");
        push("GNAM", res.grain_n_kg_ha, "GNAM_kg_ha");
        push("H#AM", res.kernels_m2, "H#AM_m2");
    }
    let mut keys: Vec<_> = errs.keys().copied().collect();
    keys.sort();
    for k in &keys {
        let e = &errs[k];
        let bias = e.iter().sum::<f64>() / e.len() as f64;
        let rmse = (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
        let mae = median(e.iter().map(|x| x.abs()).collect());
        eprintln!(
            "{k}: n {} bias {bias:.2} RMSE {rmse:.2} median|err| {mae:.2}",
            e.len()
        );
    }
    assert!(n >= 100, "only {n} rows");
    assert!(
        status_mismatch <= 1,
        "{status_mismatch} rows did not mature"
    );
    let med = |k: &str| median(errs[k].iter().map(|x| x.abs()).collect());
    assert!(med("ADAT") <= 1.0 && med("MDAT") <= 1.0);
    assert!(med("LAIX") < 0.3, "LAIX median error {}", med("LAIX"));
    assert!(med("HWAM") < 1000.0, "HWAM median error {}", med("HWAM"));
    assert!(med("CWAM") < 1500.0, "CWAM median error {}", med("CWAM"));
}

#[test]
fn season_end_status_agrees_with_dssat_on_baseline_rows() {
    let csv = Csv::read("reference/dssat/dssat_grid_odd_years.csv");
    let mut weather_by_year = HashMap::new();
    let (mut agree, mut total) = (0, 0);
    let mut edat_off = Vec::new();
    let mut hwam_err = Vec::new();
    for r in csv
        .rows
        .iter()
        .filter(|r| csv.get(r, "scenario") == "baseline")
    {
        let expected = match csv.get(r, "status") {
            "ok" => SeasonStatus::Matured,
            "terminated_cold_days" => SeasonStatus::KilledByCold,
            "weather_file_ended_before_maturity" => SeasonStatus::WeatherEnded,
            _ => continue, // 1997: DSSAT stopped on a weather-file error
        };
        let year: i32 = csv.get(r, "year").parse().unwrap();
        let pop = csv.num(r, "population_pl_m2").unwrap();
        let w = weather_by_year
            .entry(year)
            .or_insert_with(|| Arc::new(weather(year)))
            .clone();
        let mut m = Management::ames_reference(year, pop);
        let at_plant = csv.num(r, "n_at_plant_kg_ha").unwrap_or(0.0);
        if at_plant > 0.0 {
            m = m.with_fertilizer_at_dap(0, at_plant);
        }
        let later = csv.num(r, "n_topdress_kg_ha").unwrap_or(0.0);
        if later > 0.0 {
            let dap = csv.num(r, "n_topdress_dap").unwrap() as i64;
            m = m.with_fertilizer_at_dap(dap, later);
        }
        let base = reference_config(&w, year, pop, 0.0);
        let config = Arc::new(SimConfig {
            management: m,
            ..(*base).clone()
        });
        let res = run_season(config, w).unwrap();
        total += 1;
        if let (Some(e), Some(sim)) = (csv.num(r, "EDAT_dap"), res.emergence_dap) {
            if (sim as f64 - e).abs() > 1.0 {
                edat_off.push(format!("{year} {pop}: EDAT {sim} vs {e}"));
            }
        }
        if res.status == expected {
            agree += 1;
            if expected != SeasonStatus::Matured {
                hwam_err.push(res.yield_kg_ha - csv.num(r, "HWAM_kg_ha").unwrap());
            }
        }
    }
    let bias = hwam_err.iter().sum::<f64>() / hwam_err.len() as f64;
    eprintln!(
        "status agrees on {agree}/{total} rows; HWAM bias on cold-killed and weather-ended rows {bias:.0} kg/ha (n {})",
        hwam_err.len()
    );
    eprintln!("emergence off by more than a day: {edat_off:?}");
    assert!(agree + 2 >= total, "{agree}/{total}");
    assert!(edat_off.len() <= 4, "{edat_off:?}");
}
