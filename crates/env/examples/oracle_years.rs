//! The open-loop oracle on real years: best 1-, 2- and 3-application schedules and returns.
//!
//! `cargo run --release -p cropcrl-env --example oracle_years -- IUAF8201.WTH IUAF8301.WTH ...`

use cropcrl_env::oracle::{Oracle, OracleGrid};
use cropcrl_env::task::FieldSetup;
use cropcrl_env::{NativeBackend, RewardWeights, Task, DEFAULT_MAX_DAYS_AFTER_PLANTING};
use cropcrl_weather::wth::{self, ReadOptions};
use std::sync::Arc;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let paths: Vec<String> = std::env::args().skip(1).collect();
    if paths.is_empty() {
        return Err("give one or more .WTH files".into());
    }
    for path in paths {
        let series = wth::read_file(path.as_ref(), &ReadOptions::fill())?;
        let year = series.first_date().year;
        let task = Arc::new(Task::years(
            &year.to_string(),
            vec![series],
            None,
            FieldSetup::default(),
        )?);
        let oracle = Oracle::new(
            task,
            NativeBackend,
            RewardWeights::default(),
            DEFAULT_MAX_DAYS_AFTER_PLANTING,
            OracleGrid::default(),
        )?;
        let t = Instant::now();
        let r = oracle.search(0)?;
        let secs = t.elapsed().as_secs_f64();
        println!(
            "{year}: {} schedules in {secs:.2} s; best {:?} reward {:.2}",
            r.schedules_evaluated, r.best.schedule, r.best.reward
        );
        for (k, b) in r.best_by_count.iter().enumerate() {
            if let Some(b) = b {
                println!(
                    "  {k} applications: {:?} reward {:.2}",
                    b.schedule, b.reward
                );
            }
        }
    }
    Ok(())
}
