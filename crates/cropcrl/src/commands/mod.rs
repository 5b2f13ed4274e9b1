//! One module per subcommand.

pub mod demo;
pub mod filex_run;
pub mod season;
pub mod simulate;
pub mod validate;
pub mod weather;
