//! Fixed-width reading of header-named tables.
//!
//! DSSAT writes numbers right-aligned so that each value ends in the column where its header
//! name ends (`@DATE  SRAD  TMAX` / `99001   3.2 -10.9`). Splitting on whitespace loses a blank
//! field (the values after it slide one column left); [`ColumnLayout`] keeps the header's column
//! positions so that a blank field is seen as blank, at its line and under its name.

use crate::{FormatError, Location};
use std::path::Path;

/// One column of a header line: its name and the byte span of its header token.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Column {
    /// Name with `@` and padding dots removed (`VRNAME..........` -> `VRNAME`).
    pub name: String,
    /// Byte offset where the header token starts (after a leading `@`).
    pub start: usize,
    /// Byte offset one past the end of the header token, dots included.
    pub end: usize,
}

/// The columns of an `@` header line, with their positions.
#[derive(Debug, Clone)]
pub struct ColumnLayout {
    pub columns: Vec<Column>,
    /// 1-based line number of the header.
    pub line: usize,
}

/// Whitespace-separated tokens of `text` with their byte spans.
fn tokens(text: &str) -> impl Iterator<Item = (usize, usize, &str)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in text.char_indices() {
        if c.is_whitespace() {
            if let Some(s) = start.take() {
                out.push((s, i, &text[s..i]));
            }
        } else if start.is_none() {
            start = Some(i);
        }
    }
    if let Some(s) = start {
        out.push((s, text.len(), &text[s..]));
    }
    out.into_iter()
}

impl ColumnLayout {
    /// Parse an `@` line. A lone `@` is dropped and `@DATE` gives `DATE` (starting after the `@`).
    pub fn parse(line: crate::Line<'_>) -> ColumnLayout {
        let columns = tokens(line.text)
            .filter_map(|(start, end, tok)| {
                let (start, tok) = match tok.strip_prefix('@') {
                    Some(rest) => (start + 1, rest),
                    None => (start, tok),
                };
                let name = tok.trim_matches('.');
                (!name.is_empty()).then(|| Column {
                    name: name.to_string(),
                    start,
                    end,
                })
            })
            .collect();
        ColumnLayout {
            columns,
            line: line.number,
        }
    }

    /// Column names in order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.columns.iter().map(|c| c.name.as_str())
    }

    /// Index of a column (case-insensitive), if present.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.columns
            .iter()
            .position(|c| c.name.eq_ignore_ascii_case(name))
    }

    /// Index of a required column, or a located `MissingColumn` error.
    pub fn require(&self, file: &Path, name: &str) -> Result<usize, FormatError> {
        self.find(name).ok_or_else(|| FormatError::MissingColumn {
            at: Location::new(file, self.line),
            column: name.to_string(),
        })
    }

    /// The fields of a data line, one per column, `None` where the column is blank.
    ///
    /// A line with as many tokens as columns is read in order (alignment does not matter).
    /// A line with fewer tokens is read by position: each token belongs to the column whose
    /// span (previous header end, this header end] holds the token's end (right-aligned numbers);
    /// the first token always belongs to the first column (a left-aligned key).
    /// More tokens than columns, or tokens that cannot be placed, are located errors.
    pub fn fields<'a>(
        &self,
        file: &Path,
        line: crate::Line<'a>,
    ) -> Result<Vec<Option<&'a str>>, FormatError> {
        let toks: Vec<(usize, usize, &'a str)> = tokens(line.text).collect();
        self.place(file, line, toks)
    }

    /// Like [`ColumnLayout::fields`], but text that starts to the right of the last header
    /// column (a note such as `NOTE: TMIN ACTUALLY -1.9`) is returned apart instead of being
    /// an error, trimmed.
    pub fn fields_and_note<'a>(
        &self,
        file: &Path,
        line: crate::Line<'a>,
    ) -> Result<(Vec<Option<&'a str>>, Option<&'a str>), FormatError> {
        let last_end = self.columns.last().map_or(0, |c| c.end);
        let toks: Vec<(usize, usize, &'a str)> = tokens(line.text).collect();
        let split = toks
            .iter()
            .position(|t| t.0 > last_end)
            .unwrap_or(toks.len());
        let note = toks.get(split).map(|t| line.text[t.0..].trim());
        let fields = self.place(file, line, toks[..split].to_vec())?;
        Ok((fields, note))
    }

    fn place<'a>(
        &self,
        file: &Path,
        line: crate::Line<'a>,
        toks: Vec<(usize, usize, &'a str)>,
    ) -> Result<Vec<Option<&'a str>>, FormatError> {
        let n = self.columns.len();
        if toks.len() > n {
            return Err(FormatError::Structure {
                at: Location::new(file, line.number),
                message: format!(
                    "{} fields but the header on line {} names {} columns ({})",
                    toks.len(),
                    self.line,
                    n,
                    self.names().collect::<Vec<_>>().join(" ")
                ),
            });
        }
        if toks.len() == n {
            return Ok(toks.into_iter().map(|(_, _, t)| Some(t)).collect());
        }
        let mut out: Vec<Option<&'a str>> = vec![None; n];
        for (k, (start, end, tok)) in toks.into_iter().enumerate() {
            // The first column is a key (date, id) and may be left-aligned or overflow.
            let col = if k == 0 && start < self.columns[0].end {
                Some(0)
            } else {
                (0..n)
                    .find(|&i| {
                        let left = if i == 0 { 0 } else { self.columns[i - 1].end };
                        left < end && end <= self.columns[i].end
                    })
                    .filter(|&i| out[i].is_none())
            };
            match col {
                Some(i) => out[i] = Some(tok),
                None => {
                    return Err(FormatError::Structure {
                        at: Location::new(file, line.number),
                        message: format!(
                            "value {tok:?} is not under a column of the header on line {}: \
                             some field is blank and the values are not aligned, so it cannot \
                             be told which one",
                            self.line
                        ),
                    })
                }
            }
        }
        Ok(out)
    }

    /// The whitespace-separated token that overlaps the header name of column `index`, if
    /// any. For lines whose other columns hold free text with spaces and whose numbers are not
    /// aligned with the header (the `.SOL` `@SITE COUNTRY LAT LONG SCS FAMILY` line).
    pub fn overlapping_token<'a>(&self, line: &'a str, index: usize) -> Option<&'a str> {
        let col = &self.columns[index];
        tokens(line)
            .find(|&(start, end, _)| start < col.end && end > col.start)
            .map(|t| t.2)
    }

    /// A left-aligned text column that may contain spaces (`VRNAME`, `ECONAME`): the text from
    /// the column's header start to the next column's header start, trimmed.
    /// Returns the text and the byte offset where the following columns begin.
    pub fn text_field<'a>(&self, line: &'a str, index: usize) -> (&'a str, usize) {
        let start = self.columns[index].start.min(line.len());
        let end = self
            .columns
            .get(index + 1)
            .map_or(line.len(), |c| c.start)
            .min(line.len())
            .max(start);
        let (start, end) = (floor_char(line, start), floor_char(line, end));
        (line[start..end].trim(), end)
    }
}

fn floor_char(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// The fewest decimals (at least `min_decimals`, at most 10) with which `value` prints and
/// reads back to exactly the same `f64`; `None` if no such count exists.
pub fn exact_decimals(value: f64, min_decimals: usize) -> Option<usize> {
    (min_decimals..=10).find(|&d| format!("{value:.d$}").parse::<f64>().ok() == Some(value))
}

/// `value` with the fewest decimals (at least `min_decimals`) that read back exactly; falls
/// back to Rust's shortest round-trip form when 10 decimals do not suffice.
pub fn format_exact(value: f64, min_decimals: usize) -> String {
    match exact_decimals(value, min_decimals) {
        Some(d) => format!("{value:.d$}"),
        None => format!("{value}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Line;

    fn line(number: usize, text: &str) -> Line<'_> {
        Line { number, text }
    }

    #[test]
    fn blank_field_is_seen_at_its_column() {
        let h = ColumnLayout::parse(line(5, "@DATE  SRAD  TMAX  TMIN  RAIN"));
        assert_eq!(
            h.names().collect::<Vec<_>>(),
            ["DATE", "SRAD", "TMAX", "TMIN", "RAIN"]
        );
        assert_eq!(h.columns[0].start, 1);
        let f = Path::new("A.WTH");
        let v = h.fields(f, line(6, "94177  21.5  25.4 16.53")).unwrap();
        assert_eq!(
            v,
            [
                Some("94177"),
                Some("21.5"),
                Some("25.4"),
                Some("16.53"),
                None
            ]
        );
        let v = h
            .fields(f, line(7, "94177  21.5       16.53   3.0"))
            .unwrap();
        assert_eq!(v[2], None);
        assert_eq!(v[3], Some("16.53"));
        // Full lines are read in order even when misaligned.
        let v = h.fields(f, line(8, "1999001 3.2 -10.9 -17.8 0.0")).unwrap();
        assert_eq!(v[4], Some("0.0"));
        let e = h.fields(f, line(9, "99001 1 2 3 4 5")).unwrap_err();
        assert!(e.to_string().starts_with("A.WTH:9: 6 fields"), "{e}");
        let e = h.fields(f, line(10, "99001 1 2 3")).unwrap_err();
        assert!(e.to_string().contains("A.WTH:10"), "{e}");
        let (v, note) = h
            .fields_and_note(
                f,
                line(11, "96277  16.0  14.6   0.1   0.0    NOTE: TMIN -1.9"),
            )
            .unwrap();
        assert_eq!(v[4], Some("0.0"));
        assert_eq!(note, Some("NOTE: TMIN -1.9"));
        let e = h
            .fields(f, line(12, "96277  16.0  14.6   0.1   0.0    NOTE"))
            .unwrap_err();
        assert!(e.to_string().contains("A.WTH:12"), "{e}");
    }

    #[test]
    fn text_columns_keep_their_spaces() {
        let h = ColumnLayout::parse(line(1, "@VAR#  VRNAME.......... EXPNO   ECO#    P1"));
        let data = "IB1052 DK 611               . IB0001 260.0";
        let (name, rest) = h.text_field(data, 1);
        assert_eq!(name, "DK 611");
        assert_eq!(
            data[rest..].split_whitespace().collect::<Vec<_>>(),
            [".", "IB0001", "260.0"]
        );
    }

    #[test]
    fn overlapping_token_reads_numbers_among_free_text() {
        let h = ColumnLayout::parse(line(
            2,
            "@SITE        COUNTRY          LAT     LONG SCS FAMILY",
        ));
        // As in ISUV950008.SOL: 42.000 ends one column right of LAT.
        let data = " -99         -99            42.000     -99  TYPIC HAPLUDOLL, FINE-LOAMY";
        assert_eq!(h.overlapping_token(data, 2), Some("42.000"));
        assert_eq!(h.overlapping_token(data, 3), Some("-99"));
        assert_eq!(h.overlapping_token(" x", 3), None);
    }

    #[test]
    fn exact_formatting() {
        assert_eq!(format_exact(5.21, 1), "5.21");
        assert_eq!(format_exact(-10.9, 1), "-10.9");
        assert_eq!(format_exact(3.0, 1), "3.0");
        assert_eq!(format_exact(42.02, 3), "42.020");
        let v = 0.1 + 0.2;
        assert_eq!(format_exact(v, 1).parse::<f64>().unwrap(), v);
    }
}
