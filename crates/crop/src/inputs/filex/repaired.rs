//! What a FileX leaves missing or invalid that DSSAT-CSM fills in itself: filled in the same way
//! and reported, never silently.

use dssat_format::Location;
use std::fmt;

/// One value filled in as DSSAT fills it.
#[derive(Debug, Clone, PartialEq)]
pub struct Repaired {
    pub at: Location,
    /// The FileX field, e.g. `FACD`.
    pub field: String,
    /// What was found and what is used instead, e.g. `-99: AP001 (DSSAT's default method)`.
    pub what: String,
}

impl fmt::Display for Repaired {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: field {}: {} (as DSSAT-CSM does)",
            self.at, self.field, self.what
        )
    }
}
