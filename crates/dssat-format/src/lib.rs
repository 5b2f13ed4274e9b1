//! Shared machinery for DSSAT's text file formats (`.WTH`, `.SOL`, `.CUL`, `.ECO`, `.SPE`, FileX,
//! and the `.OUT` tables that DSSAT-CSM writes).
//!
//! DSSAT files are line oriented: `*` starts a section, `@` starts a header line naming the
//! columns of the lines that follow, `!` starts a comment. This crate knows that grammar and
//! nothing of weather, soils or crops: domain crates build their records on top of it.
//!
//! Every error carries the file, the 1-based line number and the field name, so a user can
//! go straight to the bad value.

mod columns;
mod error;
mod output;
mod table;

pub use columns::{exact_decimals, format_exact, Column, ColumnLayout};
pub use error::{FormatError, Location};
pub use output::{OutputRow, OutputTable};
pub use table::{is_missing, HeaderLine, Line, MISSING};
