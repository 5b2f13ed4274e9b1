//! Automatic irrigation (DSSAT IRRIG = A: refill the top 30 cm to 100 % when below 50 %)
//! and the dated 20 mm weekly schedule against DSSAT 4.8.2 on the UFGA grid, six Gainesville
//! years x five N rates (`ufga_grid/ufga_grid.csv`). Reads ../shared; skipped when absent.

mod ufga_common;

use cropcrl_crop::{SeasonResult, Simulation};
use std::sync::Arc;
use ufga_common::{ufga_grid_year, Treatment};

fn run(t: &Treatment) -> SeasonResult {
    let mut sim = Simulation::new(Arc::new(t.config.clone()), t.weather.clone()).unwrap();
    while !sim.is_done() {
        sim.advance(0.0);
    }
    sim.result()
}

/// `ufga_grid.csv`: (year, treatment) -> (water, HWAM, IRCM).
fn reference() -> Vec<(i32, u32, String, f64, f64)> {
    let path = format!(
        "{}/reference/dssat-sites/ufga_grid/ufga_grid.csv",
        ufga_common::SHARED
    );
    let mut reader = csv::Reader::from_path(&path).unwrap();
    let h = reader.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let (y, t, w, hw, ir) = (
        col("year"),
        col("trno"),
        col("water"),
        col("HWAM_kg_ha"),
        col("IRCM_mm"),
    );
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            (
                r[y].parse().unwrap(),
                r[t].parse().unwrap(),
                r[w].to_string(),
                r[hw].parse().unwrap(),
                r[ir].parse().unwrap(),
            )
        })
        .collect()
}

#[test]
fn irrigation_totals_and_yields_follow_dssat_on_the_ufga_grid() {
    let Some(_) = ufga_grid_year(1979) else {
        return;
    };
    let reference = reference();
    let mut auto_totals = Vec::new();
    let mut yields = Vec::new();
    let mut lines = Vec::new();
    for year in [1979, 1981, 1983, 1985, 1987, 1989] {
        for t in ufga_grid_year(year).unwrap() {
            let (_, _, water, hwam, ircm) = reference
                .iter()
                .find(|r| r.0 == year && r.1 == t.number)
                .unwrap_or_else(|| panic!("{year} T{} not in ufga_grid.csv", t.number));
            let r = run(&t);
            match water.as_str() {
                "auto50" => auto_totals.push((r.irrigation_mm, *ircm)),
                // The dated schedule is applied as written: IRCM exactly.
                _ => assert_eq!(r.irrigation_mm, *ircm, "{year} T{} {water}", t.number),
            }
            yields.push((r.yield_kg_ha, *hwam));
            lines.push(format!(
                "{year} T{:2} {water:12} IRCM {:5.0} vs {ircm:4.0}  HWAM {:6.0} vs {hwam:6.0}",
                t.number, r.irrigation_mm, r.yield_kg_ha
            ));
        }
    }
    eprintln!("{}", lines.join("\n"));
    let total = |v: &[(f64, f64)], i: usize| {
        v.iter()
            .map(|p| if i == 0 { p.0 } else { p.1 })
            .sum::<f64>()
    };
    let auto_rel = total(&auto_totals, 0) / total(&auto_totals, 1) - 1.0;
    let mean_abs =
        auto_totals.iter().map(|(a, b)| (a - b).abs()).sum::<f64>() / auto_totals.len() as f64;
    let mean_y = total(&yields, 1) / yields.len() as f64;
    let nrmse = (yields.iter().map(|(a, b)| (a - b).powi(2)).sum::<f64>() / yields.len() as f64)
        .sqrt()
        / mean_y;
    eprintln!(
        "auto IRCM: total {:+.1} % vs DSSAT, mean |error| {mean_abs:.0} mm over {} seasons; \
         yield nRMSE {:.1} % over {} seasons",
        100.0 * auto_rel,
        auto_totals.len(),
        100.0 * nrmse,
        yields.len()
    );
    assert_eq!(auto_totals.len(), 30);
    // Reached: +0.4 % on the total, 1 mm mean error per season.
    assert!(
        auto_rel.abs() < 0.02,
        "auto irrigation total {auto_rel:+.3}"
    );
    assert!(mean_abs < 3.0, "auto irrigation mean error {mean_abs} mm");
    // Reached: 0.1 % over the 90 seasons.
    assert!(nrmse < 0.01, "yield nRMSE {nrmse:.3}");
}
