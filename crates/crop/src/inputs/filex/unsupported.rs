//! What a FileX asks for that cropcrl does not simulate: refused by default, or run anyway and
//! reported.

use dssat_format::{FormatError, Location};
use std::fmt;

/// One thing a treatment asks for that the simulator does not model.
#[derive(Debug, Clone, PartialEq)]
pub struct Unsupported {
    pub at: Location,
    /// The FileX field that asks for it, e.g. `DISES`.
    pub field: String,
    /// What it asks for, e.g. `pests and diseases (DISES = Y)`.
    pub what: String,
}

impl Unsupported {
    pub fn new(at: Location, field: &str, what: String) -> Unsupported {
        Unsupported {
            at,
            field: field.into(),
            what,
        }
    }

    /// The refusal as a located error.
    pub fn to_error(&self) -> FormatError {
        FormatError::Invalid {
            at: self.at.clone(),
            field: self.field.clone(),
            message: format!("{}, which cropcrl does not simulate", self.what),
        }
    }
}

impl fmt::Display for Unsupported {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: field {}: {} (not simulated)",
            self.at, self.field, self.what
        )
    }
}

/// What to do with a treatment that asks for something not simulated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum UnsupportedPolicy {
    /// Refuse: reading fails with the first such item.
    #[default]
    Refuse,
    /// Read the treatment anyway; each item is kept in [`super::FilexTreatment::ignored`].
    Ignore,
}
