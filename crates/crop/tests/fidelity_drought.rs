//! Severe drought (1983 and 1999 with rain x 0.35, single N application at planting) against
//! DSSAT 4.8's season columns: yield, kernels per m2, tops, N uptake and ET.
//! Before RLV was capped at 4 cm/cm3 with daily turnover in every stage (MZ_ROOTS), the crop
//! lost its topsoil N to dry layers and these yields were 25-45 % low.

mod season_common;
use cropcrl_crop::{run_season, Management, SimConfig};
use cropcrl_weather::scenario::Scenario;
use season_common::*;
use std::sync::Arc;

#[test]
fn severe_drought_rows_follow_dssat() {
    let csv = Csv::read("reference/dssat/dssat_grid_odd_years.csv");
    let mut rel_err: Vec<(&str, f64)> = Vec::new();
    let mut rows = 0;
    for year in [1983, 1999] {
        let mut w = weather(year);
        Scenario::new(0.0, -65.0)
            .unwrap()
            .apply_to_series(&mut w)
            .unwrap();
        let w = Arc::new(w);
        for r in csv.rows.iter().filter(|r| {
            csv.get(r, "year") == year.to_string()
                && csv.get(r, "scenario") == "T+0_Rx0.35"
                && csv.get(r, "n_schedule").ends_with("_at_plant")
                && csv.get(r, "status") == "ok"
        }) {
            let pop = csv.num(r, "population_pl_m2").unwrap();
            let n = csv.num(r, "n_at_plant_kg_ha").unwrap_or(0.0);
            let mut m = Management::ames_reference(year, pop);
            if n > 0.0 {
                m = m.with_fertilizer_at_dap(0, n);
            }
            let base = reference_config(&w, year, pop, 0.0);
            let config = Arc::new(SimConfig {
                management: m,
                ..(*base).clone()
            });
            let res = run_season(config, Arc::clone(&w)).unwrap();
            rows += 1;
            for (k, ours, col) in [
                ("HWAM", res.yield_kg_ha, "HWAM_kg_ha"),
                ("H#AM", res.kernels_m2, "H#AM_m2"),
                ("CWAM", res.tops_kg_ha, "CWAM_kg_ha"),
                ("NUCM", res.n_uptake_kg_ha, "NUCM_kg_ha"),
                ("ETCM", res.et_mm, "ETCM_mm"),
            ] {
                let dssat = csv.num(r, col).unwrap();
                rel_err.push((k, (ours - dssat) / dssat));
            }
        }
    }
    assert_eq!(rows, 44, "2 years x 2 populations x 11 rates");
    for (k, limit) in [
        ("HWAM", 0.08),
        ("H#AM", 0.08),
        ("CWAM", 0.05),
        ("NUCM", 0.05),
        ("ETCM", 0.02),
    ] {
        let e: Vec<f64> = rel_err
            .iter()
            .filter(|(q, _)| *q == k)
            .map(|x| x.1)
            .collect();
        let bias = e.iter().sum::<f64>() / e.len() as f64;
        let worst = e.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        eprintln!("{k}: mean rel. error {bias:+.3}, worst {worst:.3}");
        assert!(
            bias.abs() < limit,
            "{k}: mean relative error {bias:+.3} (limit {limit})"
        );
        assert!(worst < 3.0 * limit, "{k}: worst relative error {worst:.3}");
    }
}
