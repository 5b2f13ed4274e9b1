//! Climate scenarios (1983 and 1999, +dT on TMAX/TMIN, rain x r) against DSSAT's runs with
//! the same FileX environment modifications.

mod season_common;
use cropcrl_crop::{run_season, Management, SeasonStatus, SimConfig};
use cropcrl_weather::scenario::Scenario;
use season_common::*;
use std::collections::HashMap;
use std::sync::Arc;

#[test]
fn scenario_rows_follow_dssat() {
    let csv = Csv::read("reference/dssat/dssat_grid_odd_years.csv");
    let mut series = HashMap::new();
    let mut errs: HashMap<&str, Vec<f64>> = HashMap::new();
    let mut status_agree = (0, 0);
    for r in csv
        .rows
        .iter()
        .filter(|r| csv.get(r, "scenario") != "baseline")
    {
        let year: i32 = csv.get(r, "year").parse().unwrap();
        let dt = csv.num(r, "dtemp_c").unwrap();
        let mult = csv.num(r, "rain_mult").unwrap();
        let key = (year, (dt * 10.0) as i32, (mult * 100.0) as i32);
        let w = series
            .entry(key)
            .or_insert_with(|| {
                let mut w = weather(year);
                Scenario::new(dt, (mult - 1.0) * 100.0)
                    .unwrap()
                    .apply_to_series(&mut w)
                    .unwrap();
                Arc::new(w)
            })
            .clone();
        let pop = csv.num(r, "population_pl_m2").unwrap();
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
        status_agree.1 += 1;
        if (csv.get(r, "status") == "ok") == (res.status == SeasonStatus::Matured) {
            status_agree.0 += 1;
        }
        if csv.get(r, "status") != "ok" || res.status != SeasonStatus::Matured {
            continue;
        }
        let mut push = |k: &'static str, sim: f64, col: &str| {
            if let Some(obs) = csv.num(r, col) {
                errs.entry(k).or_default().push(sim - obs);
            }
        };
        push("HWAM", res.yield_kg_ha, "HWAM_kg_ha");
        push("CWAM", res.tops_kg_ha, "CWAM_kg_ha");
        push("NUCM", res.n_uptake_kg_ha, "NUCM_kg_ha");
        push("ADAT", res.anthesis_dap.unwrap_or(-99) as f64, "ADAT_dap");
        push("MDAT", res.maturity_dap.unwrap_or(-99) as f64, "MDAT_dap");
        push("ETCM", res.et_mm, "ETCM_mm");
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
    eprintln!(
        "maturity status agrees on {}/{}",
        status_agree.0, status_agree.1
    );
    let med = |k: &str| median(errs[k].iter().map(|x| x.abs()).collect());
    assert!(med("ADAT") <= 1.0 && med("MDAT") <= 3.0);
    assert!(med("HWAM") < 1500.0, "HWAM median error {}", med("HWAM"));
}
