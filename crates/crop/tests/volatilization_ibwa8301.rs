//! Ammonia volatilisation from urea left on the surface (IBWA8301: FE005 with FACD -99, which
//! DSSAT reads as AP001): the season's loss against DSSAT 4.8.2's AMLC (SoilNi.OUT), and the
//! soil N balance with it. Skips without ../shared.

mod ufga_common;

use cropcrl_crop::fertilizer::Placement;
use cropcrl_crop::inputs::cul_eco::{read_cultivar, read_ecotype};
use cropcrl_crop::inputs::filex::read_filex;
use cropcrl_crop::{SimConfig, Simulation};
use cropcrl_weather::wth::{self, ReadOptions};
use std::path::Path;
use std::sync::Arc;
use ufga_common::{daily_out, profile_from_sol, SHARED};

#[test]
fn surface_urea_volatilises_as_dssat_and_the_n_balance_closes() {
    let shared = Path::new(SHARED);
    let mzx = shared.join("data/dssat-sites/Maize/IBWA8301.MZX");
    if !mzx.is_file() {
        eprintln!("{} not found: skipped", mzx.display());
        return;
    }
    let treatments = read_filex(&mzx).unwrap();
    let soil = profile_from_sol(&shared.join("data/dssat-sites/Soil/SOIL.SOL"), "IBMZ910013");
    let weather = wth::read_file(
        &shared.join("data/dssat-sites/Weather/IBWA8302.WTH"),
        &ReadOptions::fill(),
    )
    .unwrap();
    let weather = Arc::new(weather);
    let cul = shared.join("data/dssat/Genotype/MZCER048.CUL");
    let dssat = daily_out("IBWA8301", "SoilNi.OUT");
    assert_eq!(treatments.len(), 6);
    for (t, days) in treatments.iter().zip(&dssat) {
        // FACD -99 on every fertilizer row: read as AP001 and reported, line by line.
        let rows = t.management.fertilizer.len();
        assert!(t
            .management
            .fertilizer
            .iter()
            .all(|f| f.placement == Placement::Surface));
        assert_eq!(t.repaired.len(), rows, "T{}", t.number);
        for (r, line) in t.repaired.iter().zip(&t.source.fertilizer) {
            assert_eq!((r.field.as_str(), r.at.line), ("FACD", *line));
            assert!(r.what.contains("-99") && r.what.contains("AP001"), "{r}");
        }
        let cultivar = read_cultivar(&cul, &t.cultivar_id).unwrap();
        let ecotype = read_ecotype(&cul.with_extension("ECO"), &cultivar.ecotype_id).unwrap();
        let config = SimConfig {
            site: weather.site.clone(),
            soil: soil.clone(),
            cultivar,
            ecotype,
            management: t.management.clone(),
            co2_ppm: None,
        };
        let mut sim = Simulation::new(Arc::new(config), weather.clone()).unwrap();
        let start = sim.balances();
        while !sim.is_done() {
            sim.advance(0.0);
        }
        let b = sim.balances();
        let amlc = days.last().unwrap().values["AMLC"];
        eprintln!(
            "T{}: volatilised {:.2} kg N/ha vs DSSAT AMLC {amlc:.2}",
            t.number, b.volatilized_n_kg_ha
        );
        // 0, 8.9 and 89.8 kg N/ha at 0, 51 and 201 kg N/ha of urea.
        assert!(
            (b.volatilized_n_kg_ha - amlc).abs() < 0.01 * amlc + 0.1,
            "T{}: {} vs {amlc}",
            t.number,
            b.volatilized_n_kg_ha
        );
        let inputs = b.fertilizer_n_kg_ha + b.residue_n_kg_ha;
        let outputs = b.uptake_n_kg_ha
            + b.leached_n_kg_ha
            + b.denitrified_n_kg_ha
            + b.volatilized_n_kg_ha
            + b.gaseous_n_kg_ha;
        let change = b.soil_n_total_kg_ha - start.soil_n_total_kg_ha;
        assert!(
            (change - (inputs - outputs)).abs() < 1e-6,
            "T{}: soil N changed {change}, inputs - outputs {}",
            t.number,
            inputs - outputs
        );
    }
}
