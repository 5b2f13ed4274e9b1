//! Conservation of water and nitrogen over whole seasons, on every shared weather year, at 0
//! and 200 kg N/ha. Reads ../shared; skipped with a message when it is absent.

use cropcrl_crop::{Balances, Management, SimConfig, Simulation};
use cropcrl_weather::wth::{read_file, MissingPolicy, ReadOptions};
use std::path::PathBuf;
use std::sync::Arc;

fn weather_dir() -> Option<PathBuf> {
    let d = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/dssat/Weather"
    ));
    d.is_dir().then_some(d)
}

fn water_residual_mm(start: &Balances, end: &Balances) -> f64 {
    let stored = (end.profile_water_mm + end.snow_mm) - (start.profile_water_mm + start.snow_mm);
    let out = end.soil_evaporation_mm + end.transpiration_mm + end.runoff_mm + end.drainage_mm;
    end.rain_mm + end.irrigation_mm - out - stored
}

/// fertilizer + residue N returned = uptake + leached + denitrified + volatilized + gaseous
/// (N2O/NO) + change in
/// all soil N. The mineral-N form of the same identity adds net mineralization as an input.
fn nitrogen_residuals_kg_ha(start: &Balances, end: &Balances) -> (f64, f64) {
    let losses = end.uptake_n_kg_ha
        + end.leached_n_kg_ha
        + end.denitrified_n_kg_ha
        + end.volatilized_n_kg_ha
        + end.gaseous_n_kg_ha;
    let total = end.fertilizer_n_kg_ha + end.residue_n_kg_ha
        - losses
        - (end.soil_n_total_kg_ha - start.soil_n_total_kg_ha);
    let mineral = end.fertilizer_n_kg_ha + end.mineralized_net_n_kg_ha
        - losses
        - (end.mineral_n_kg_ha - start.mineral_n_kg_ha);
    (total, mineral)
}

#[test]
fn water_and_nitrogen_are_conserved_every_year_at_0_and_200_kg_n() {
    let Some(dir) = weather_dir() else {
        eprintln!("../shared not found: conservation test skipped");
        return;
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("wth")))
        .collect();
    files.sort();
    assert!(files.len() >= 20, "expected the 1980-1999 files");
    let mut checked = 0;
    let mut failures = Vec::new();
    for file in &files {
        let weather = read_file(
            file,
            &ReadOptions {
                missing: MissingPolicy::Fill,
            },
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let year = weather.first_date().year;
        let weather = Arc::new(weather);
        for n_kg_ha in [0.0, 200.0] {
            let mut management = Management::ames_reference(year, 7.5);
            // IUAF9401.WTH starts on DOY 121: start on the first day with weather.
            management.start_date = management.start_date.max(weather.first_date());
            if n_kg_ha > 0.0 {
                management = management.with_fertilizer_at_dap(0, n_kg_ha);
            }
            let config = SimConfig::ames_reference(weather.site.clone(), management);
            let mut sim = Simulation::new(Arc::new(config), weather.clone()).unwrap();
            let start = sim.balances();
            let mut days = 0;
            while !sim.is_done() {
                sim.step(0.0);
                days += 1;
            }
            let end = sim.balances();
            let name = file.file_name().unwrap().to_string_lossy();
            assert!(days > 100, "{name}: only {days} days simulated");
            assert!(end.rain_mm > 100.0, "{name}: rain {} mm", end.rain_mm);
            assert!((end.fertilizer_n_kg_ha - n_kg_ha).abs() < 1e-9, "{name}");
            let w = water_residual_mm(&start, &end);
            let (total, mineral) = nitrogen_residuals_kg_ha(&start, &end);
            if w.abs() >= 0.1 || total.abs() >= 0.1 || mineral.abs() >= 0.1 {
                failures.push(format!(
                    "{name} N{n_kg_ha}: water {w:.4} mm, total N {total:.4}, mineral N {mineral:.4} kg/ha"
                ));
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 2 * files.len());
    assert!(failures.is_empty(), "residuals:\n{}", failures.join("\n"));
}
