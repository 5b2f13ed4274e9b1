//! One module per subcommand.

pub mod action_options;
pub mod bench;
pub mod bench_vs_dssat;
pub mod crl;
pub mod demo;
pub mod demo_n_response;
pub mod env_server;
pub mod evaluate;
pub mod filex_run;
pub mod report;
pub mod run;
pub mod season;
pub mod simulate;
pub mod train;
pub mod validate;
pub mod validate_sites;
pub mod weather;
