//! The command line's side of the requests: one clap `Args` struct per request, with the
//! flags and help texts of `cropcrl --help`, converted into its plain request (`From`). The
//! requests know nothing of clap; their `Default` is the one source of the defaults the
//! options show, and the tests of each file check that a command line without options gives
//! the request's `Default`, and that every option reaches its field.

pub mod action;
pub mod bench;
pub mod crl;
pub mod demo;
pub mod env_server;
pub mod evaluate;
pub mod field;
pub mod hyper;
pub mod report;
pub mod run;
pub mod season;
pub mod simulate;
pub mod task;
pub mod train;
pub mod validate;
pub mod values;
pub mod weather;

pub use action::ActionArgs;
pub use bench::BenchCommand;
pub use crl::CrlArgs;
pub use demo::DemoArgs;
pub use env_server::EnvServerArgs;
pub use evaluate::EvaluateArgs;
pub use field::FieldArgs;
pub use hyper::HyperArgs;
pub use report::ReportArgs;
pub use run::RunArgs;
pub use season::SeasonArgs;
pub use simulate::SimulateArgs;
pub use task::TaskArgs;
pub use train::TrainArgs;
pub use validate::ValidateArgs;
pub use weather::WeatherCommand;

/// `T` parsed from `argv` (no binary name) as a command with only `T`'s options.
#[cfg(test)]
pub(crate) fn parse<T: clap::Args + clap::FromArgMatches>(argv: &[&str]) -> Result<T, clap::Error> {
    let command = T::augment_args(clap::Command::new("cropcrl").no_binary_name(true));
    T::from_arg_matches(&command.try_get_matches_from(argv)?)
}
