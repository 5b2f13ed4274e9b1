//! One module per subcommand.

pub mod season;
pub mod validate;
pub mod weather;
