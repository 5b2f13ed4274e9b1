//! Seasons per second of the bench set-up (Ames, WGEN 2001, 150 N at planting), one thread:
//! `cargo run --release -p cropcrl-crop --example season_throughput -- 2000`.
//! With `perf stat -e instructions:u` it gives a load-independent work measure.

use cropcrl_crop::{run_season, Management, SimConfig};
use cropcrl_weather::{wgen, Site};
use std::sync::Arc;
use std::time::Instant;

fn main() {
    let seasons: u32 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(2000);
    let weather = Arc::new(wgen::generate(
        &wgen::WgenParams::ames(),
        &Site::ames(),
        2001,
        1,
        7,
    ));
    let config = Arc::new(SimConfig::ames_reference(
        Site::ames(),
        Management::ames_reference(2001, 7.5).with_fertilizer_at_dap(0, 150.0),
    ));
    let start = Instant::now();
    let mut yield_sum = 0.0;
    for _ in 0..seasons {
        yield_sum += run_season(config.clone(), weather.clone())
            .unwrap()
            .yield_kg_ha;
    }
    let s = start.elapsed().as_secs_f64();
    println!(
        "{seasons} seasons in {s:.3} s: {:.1} us/season, {:.0} seasons/s (mean yield {:.1})",
        s / f64::from(seasons) * 1e6,
        f64::from(seasons) / s,
        yield_sum / f64::from(seasons)
    );
}
