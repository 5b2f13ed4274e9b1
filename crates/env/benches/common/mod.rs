//! The set-up shared by the `vec_env` bench and the `vec_env_throughput` example, so that
//! both time the same thing.

use cropcrl_env::{Action, Task};

/// One fixed generated Ames year (WGEN 2001, seed 1) as a task.
pub fn fixed_year_task() -> Task {
    let year = cropcrl_weather::wgen::generate(
        &cropcrl_weather::wgen::WgenParams::ames(),
        &cropcrl_weather::Site::ames(),
        2001,
        1,
        1,
    );
    Task::years("fixed", vec![year], None, Default::default()).expect("fixed-year task")
}

/// 16 steps of actions for `n` envs, cycled: a dose now and then, like an exploring agent
/// (the fertilization mode's `Discrete(21)`).
pub fn exploring_actions(n: usize) -> Vec<Vec<Action>> {
    (0..16)
        .map(|t| {
            (0..n)
                .map(|i| Action::Discrete(if (i + t) % 16 == 0 { 6 } else { 0 }))
                .collect()
        })
        .collect()
}

/// The same doses in the `all` mode's flattened space (`k = n_index * irrigation_levels +
/// irrigation_index`), with 30 mm of water half-way between two doses.
#[allow(dead_code)] // the bench uses the fertilization actions only
pub fn exploring_all_actions(n: usize, irrigation_levels: u32) -> Vec<Vec<Action>> {
    (0..16)
        .map(|t| {
            (0..n)
                .map(|i| {
                    let k = match (i + t) % 16 {
                        0 => 6 * irrigation_levels,
                        8 => 3,
                        _ => 0,
                    };
                    Action::Discrete(k)
                })
                .collect()
        })
        .collect()
}
