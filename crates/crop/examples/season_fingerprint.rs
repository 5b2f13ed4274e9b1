//! Exact fingerprint of many seasons, to check that a speed change leaves every number
//! unchanged: for WGEN years x N rates x populations (plus agent top-dressings), prints one
//! line per season with a hash of the full-precision daily states and balances, and the
//! season result. Compare two builds with `diff`.
//!
//! `cargo run --release -p cropcrl-crop --example season_fingerprint > fp.txt`

use cropcrl_crop::{Management, SimConfig, Simulation};
use cropcrl_weather::{wgen, Site};
use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};
use std::sync::Arc;

fn main() {
    let years = 12;
    let weather = Arc::new(wgen::generate(
        &wgen::WgenParams::ames(),
        &Site::ames(),
        2001,
        years,
        11,
    ));
    for year in 2001..2001 + years as i32 - 1 {
        for pop in [4.7, 7.5] {
            for n_kg_ha in [0.0, 60.0, 150.0, 250.0] {
                for topdress in [false, true] {
                    let config = SimConfig::ames_reference(
                        Site::ames(),
                        Management::ames_reference(year, pop).with_fertilizer_at_dap(0, n_kg_ha),
                    );
                    let mut sim = Simulation::new(Arc::new(config), weather.clone()).unwrap();
                    let mut h = DefaultHasher::new();
                    let mut day = 0;
                    while !sim.is_done() {
                        let extra = if topdress && day % 17 == 5 { 20.0 } else { 0.0 };
                        let s = sim.step(extra);
                        format!("{s:?}").hash(&mut h);
                        format!("{:?}", sim.balances()).hash(&mut h);
                        day += 1;
                    }
                    println!(
                        "{year} pop {pop} N {n_kg_ha} top {topdress}: {:016x} {:?}",
                        h.finish(),
                        sim.result()
                    );
                }
            }
        }
    }
}
