//! Speed of the simulator: a full Ames season and a single daily step, one thread.
//! Run with `cargo bench -p cropcrl-crop --bench season`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use cropcrl_crop::{run_season, Management, SimConfig, Simulation};
use cropcrl_weather::{wgen, Site};
use std::sync::Arc;

fn setup() -> (Arc<SimConfig>, Arc<cropcrl_weather::WeatherSeries>) {
    let weather = wgen::generate(&wgen::WgenParams::ames(), &Site::ames(), 2001, 1, 7);
    let config = SimConfig::ames_reference(
        Site::ames(),
        Management::ames_reference(2001, 7.5).with_fertilizer_at_dap(0, 150.0),
    );
    (Arc::new(config), Arc::new(weather))
}

fn bench_season(c: &mut Criterion) {
    let (config, weather) = setup();
    c.bench_function("full_season_ames_150N", |b| {
        b.iter(|| run_season(black_box(config.clone()), black_box(weather.clone())).unwrap())
    });
    // One daily step in mid season (cloning a mid-season state each time so every step is real).
    let mut mid = Simulation::new(config.clone(), weather.clone()).unwrap();
    for _ in 0..80 {
        mid.step(0.0);
    }
    c.bench_function("daily_step_mid_season", |b| {
        b.iter_batched_ref(
            || mid.clone(),
            |sim| {
                black_box(sim.step(0.0));
            },
            criterion::BatchSize::SmallInput,
        )
    });
}

criterion_group!(benches, bench_season);
criterion_main!(benches);
