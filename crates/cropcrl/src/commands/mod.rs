//! One module per subcommand.

pub mod bench;
pub mod crl;
pub mod demo;
pub mod evaluate;
pub mod filex_run;
pub mod season;
pub mod simulate;
pub mod train;
pub mod validate;
pub mod weather;
