//! The AVX2 layer kernels and the scalar code give the same simulation, bit for bit: every
//! daily state, balance and season result of a set of seasons (years, N rates, populations,
//! top-dressings) with the kernels on and off. (Its own test binary: the switch is global.)

use cropcrl_crop::fast_math::{avx2_enabled, set_simd_enabled};
use cropcrl_crop::{Management, SimConfig, Simulation};
use cropcrl_weather::{wgen, Site};
use std::sync::Arc;

/// Debug text of every day (state and balances) and of the result, for each season.
fn seasons() -> Vec<String> {
    let weather = Arc::new(wgen::generate(
        &wgen::WgenParams::ames(),
        &Site::ames(),
        2001,
        4,
        23,
    ));
    let mut out = Vec::new();
    for year in 2001..2004 {
        for (pop, n_kg_ha, topdress) in [(7.5, 0.0, false), (7.5, 150.0, true), (4.7, 250.0, false)]
        {
            let config = SimConfig::ames_reference(
                Site::ames(),
                Management::ames_reference(year, pop).with_fertilizer_at_dap(0, n_kg_ha),
            );
            let mut sim = Simulation::new(Arc::new(config), weather.clone()).unwrap();
            let mut text = String::new();
            let mut day = 0;
            while !sim.is_done() {
                let extra = if topdress && day % 19 == 7 { 30.0 } else { 0.0 };
                let state = sim.step(extra);
                text.push_str(&format!("{state:?}{:?}\n", sim.balances()));
                day += 1;
            }
            text.push_str(&format!("{:?}", sim.result()));
            out.push(text);
        }
    }
    out
}

#[test]
fn avx2_kernels_and_scalar_code_give_the_same_seasons() {
    let simd = set_simd_enabled(true);
    let with_simd = seasons();
    assert!(!set_simd_enabled(false));
    assert!(!avx2_enabled());
    let scalar = seasons();
    if !simd {
        eprintln!("no AVX2 on this CPU: both runs used the scalar code");
    }
    assert_eq!(with_simd.len(), scalar.len());
    for (i, (a, b)) in with_simd.iter().zip(&scalar).enumerate() {
        assert!(a.len() > 1000, "season {i} too short");
        if a != b {
            let line = a.lines().zip(b.lines()).position(|(x, y)| x != y);
            panic!("season {i} differs from day {line:?}");
        }
    }
}
