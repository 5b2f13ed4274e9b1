//! Requests: the options of a command as a typed value (serde), built in code as well as
//! from the command line. The command-line parser is the one source of every default.

use anyhow::Result;
use clap::{Args, FromArgMatches};

/// The options `T` with every default of the command line, after the `given` arguments
/// (which must include the options the command requires).
pub fn with_defaults<T: Args + FromArgMatches>(given: &[&str]) -> Result<T> {
    let cmd = T::augment_args(clap::Command::new("cropcrl").no_binary_name(true));
    let matches = cmd
        .try_get_matches_from(given)
        .map_err(|e| anyhow::anyhow!("{}: {e}", given.join(" ")))?;
    Ok(T::from_arg_matches(&matches)?)
}

/// `request` with the command-line arguments `extra` applied on top (e.g. a spec's list of
/// extra options); options not in `extra` keep their values.
pub fn update_from<T: Args + FromArgMatches>(request: &mut T, extra: &[String]) -> Result<()> {
    if extra.is_empty() {
        return Ok(());
    }
    let cmd = T::augment_args_for_update(clap::Command::new("cropcrl").no_binary_name(true));
    let matches = cmd
        .try_get_matches_from(extra)
        .map_err(|e| anyhow::anyhow!("{}: {e}", extra.join(" ")))?;
    request.update_from_arg_matches(&matches)?;
    Ok(())
}
