//! Running DSSAT FileX experiments: their inputs found as DSSAT finds them, each treatment
//! simulated, or made an RL task.

pub mod locate;
pub mod run;
pub mod task;
