//! Running DSSAT FileX experiments: their inputs found as DSSAT finds them, and each
//! treatment simulated.

pub mod locate;
pub mod run;
