//! Header-named, whitespace-separated tables, the common shape of DSSAT sections.

use crate::{FormatError, Location};
use std::path::Path;

/// DSSAT's "no value" marker.
pub const MISSING: f64 = -99.0;

/// True for DSSAT's missing-value markers (`-99`, `-99.0`, `-99.9`...).
pub fn is_missing(value: f64) -> bool {
    value <= -98.99 && value > -100.0
}

/// One non-blank line of a file, with its 1-based number.
#[derive(Debug, Clone, Copy)]
pub struct Line<'a> {
    pub number: usize,
    pub text: &'a str,
}

impl<'a> Line<'a> {
    /// The lines of `text`, numbered from 1, with trailing `\r` removed.
    pub fn all(text: &'a str) -> impl Iterator<Item = Line<'a>> {
        text.lines().enumerate().map(|(i, t)| Line {
            number: i + 1,
            text: t.trim_end_matches('\r'),
        })
    }

    pub fn is_blank(&self) -> bool {
        self.text.trim().is_empty()
    }
    pub fn is_comment(&self) -> bool {
        self.text.trim_start().starts_with('!')
    }
    pub fn is_header(&self) -> bool {
        self.text.starts_with('@')
    }
    pub fn is_section(&self) -> bool {
        self.text.starts_with('*')
    }
}

/// A header line (`@ INSI LAT LONG ...`): column names in order.
#[derive(Debug, Clone)]
pub struct HeaderLine {
    pub names: Vec<String>,
    pub line: usize,
}

impl HeaderLine {
    /// Parse the names of an `@` line. A lone `@` token (as in `@ INSI`) is dropped;
    /// `@DATE` becomes `DATE`. Dots used as padding (`VRNAME..........`) are trimmed.
    pub fn parse(line: Line<'_>) -> HeaderLine {
        let body = line.text.trim_start_matches('@');
        let names = body
            .split_whitespace()
            .map(|n| n.trim_matches('.').to_string())
            .filter(|n| !n.is_empty())
            .collect();
        HeaderLine {
            names,
            line: line.number,
        }
    }

    /// Index of a column, if present.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n.eq_ignore_ascii_case(name))
    }

    /// Index of a required column, or a located `MissingColumn` error.
    pub fn require(&self, file: &Path, name: &str) -> Result<usize, FormatError> {
        self.find(name).ok_or_else(|| FormatError::MissingColumn {
            at: Location::new(file, self.line),
            column: name.to_string(),
        })
    }
}

/// A field as a finite number (`NaN`, `inf` and text are none).
pub(crate) fn parse_number(raw: &str) -> Option<f64> {
    raw.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// Parse whitespace-separated field `index` (0-based) of a data line as f64,
/// naming `field` in the error. `-99` is returned as is; use [`is_missing`] to test it.
pub fn number_field(
    file: &Path,
    line: Line<'_>,
    fields: &[&str],
    index: usize,
    field: &str,
) -> Result<f64, FormatError> {
    let raw = fields.get(index).ok_or_else(|| FormatError::Truncated {
        at: Location::new(file, line.number),
        field: field.to_string(),
        found: fields.len(),
        expected: index + 1,
    })?;
    parse_number(raw).ok_or_else(|| FormatError::NotANumber {
        at: Location::new(file, line.number),
        field: field.to_string(),
        value: raw.to_string(),
    })
}

impl<'a> Line<'a> {
    /// The whitespace-separated fields of this line.
    pub fn fields(&self) -> Vec<&'a str> {
        self.text.split_whitespace().collect()
    }

    /// Field `index` as a number (see [`number_field`]).
    pub fn number(
        &self,
        file: &Path,
        fields: &[&str],
        index: usize,
        field: &str,
    ) -> Result<f64, FormatError> {
        number_field(file, *self, fields, index, field)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_names_drop_at_and_dots() {
        let h = HeaderLine::parse(Line {
            number: 3,
            text: "@VAR#  VRNAME.......... EXPNO   ECO#    P1",
        });
        assert_eq!(h.names, vec!["VAR#", "VRNAME", "EXPNO", "ECO#", "P1"]);
        let h = HeaderLine::parse(Line {
            number: 1,
            text: "@ INSI      LAT",
        });
        assert_eq!(h.names, vec!["INSI", "LAT"]);
        assert_eq!(h.find("lat"), Some(1));
    }

    #[test]
    fn number_errors_are_located() {
        let line = Line {
            number: 7,
            text: "99001  3.2 abc",
        };
        let f = line.fields();
        let file = Path::new("X.WTH");
        let e = line.number(file, &f, 2, "TMAX").unwrap_err();
        assert_eq!(
            e.to_string(),
            "X.WTH:7: field TMAX: cannot read \"abc\" as a number"
        );
        let e = line.number(file, &f, 4, "RAIN").unwrap_err();
        assert!(matches!(e, FormatError::Truncated { found: 3, .. }), "{e}");
        assert!(e.to_string().contains("X.WTH:7"));
        assert!(is_missing(line.number(file, &["-99"], 0, "X").unwrap()));
    }
}
