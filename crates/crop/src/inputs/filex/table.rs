//! The tables of a FileX: `*` sections, each `@` header with the data rows under it, and
//! typed access to a row's fields by column name.

use cropcrl_weather::wth::parse_dssat_date;
use cropcrl_weather::Date;
use dssat_format::{is_missing, ColumnLayout, FormatError, Line, Location};
use std::collections::BTreeMap;
use std::path::Path;

/// A data row of a FileX table: its line, its header and its whitespace tokens.
pub(super) struct Row<'a> {
    pub file: &'a Path,
    pub line: Line<'a>,
    pub header: &'a ColumnLayout,
    pub tokens: Vec<&'a str>,
}

impl<'a> Row<'a> {
    pub fn at(&self) -> Location {
        Location::new(self.file, self.line.number)
    }

    pub fn has(&self, name: &str) -> bool {
        self.header.find(name).is_some()
    }

    /// Raw token of column `name`, assuming no column before it holds spaces.
    pub fn raw(&self, name: &str) -> Result<&'a str, FormatError> {
        let i = self.header.require(self.file, name)?;
        self.tokens
            .get(i)
            .copied()
            .ok_or_else(|| FormatError::Truncated {
                at: self.at(),
                field: name.into(),
                found: self.tokens.len(),
                expected: i + 1,
            })
    }

    /// Upper-case code of column `name` (`Y`, `N`, `R`, `IR001`...), `None` without the column.
    pub fn code(&self, name: &str) -> Result<Option<String>, FormatError> {
        if !self.has(name) {
            return Ok(None);
        }
        Ok(Some(self.raw(name)?.to_ascii_uppercase()))
    }

    /// A number, `None` for -99.
    pub fn number(&self, name: &str) -> Result<Option<f64>, FormatError> {
        let raw = self.raw(name)?;
        let v = raw
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| FormatError::NotANumber {
                at: self.at(),
                field: name.into(),
                value: raw.into(),
            })?;
        Ok((!is_missing(v)).then_some(v))
    }

    pub fn required(&self, name: &str) -> Result<f64, FormatError> {
        self.number(name)?.ok_or_else(|| FormatError::MissingValue {
            at: self.at(),
            field: name.into(),
            value: "-99".into(),
        })
    }

    /// A required number that must not be negative.
    pub fn non_negative(&self, name: &str) -> Result<f64, FormatError> {
        let v = self.required(name)?;
        if v < 0.0 {
            return Err(self.invalid(name, format!("{v} must not be negative")));
        }
        Ok(v)
    }

    pub fn invalid(&self, name: &str, message: String) -> FormatError {
        FormatError::Invalid {
            at: self.at(),
            field: name.into(),
            message,
        }
    }

    /// The factor level in the first column.
    pub fn level(&self) -> Result<u32, FormatError> {
        let name = self.header.columns[0].name.clone();
        let raw = self.tokens[0];
        raw.parse().map_err(|_| FormatError::NotANumber {
            at: self.at(),
            field: name,
            value: raw.into(),
        })
    }

    /// A date (`YYDDD` by DSSAT's rule, YY <= 35 is 20YY, or `YYYYDDD`); `None` for -99.
    pub fn date(&self, name: &str) -> Result<Option<Date>, FormatError> {
        let raw = self.raw(name)?;
        if raw.parse::<f64>().is_ok_and(is_missing) {
            return Ok(None);
        }
        parse_dssat_date(raw)
            .map(Some)
            .map_err(|message| self.invalid(name, message))
    }

    pub fn required_date(&self, name: &str) -> Result<Date, FormatError> {
        self.date(name)?.ok_or_else(|| FormatError::MissingValue {
            at: self.at(),
            field: name.into(),
            value: "-99".into(),
        })
    }

    /// A date written as days after `plant` (DSSAT's `D` options), or as a date.
    pub fn date_or_dap(&self, name: &str, days_after: Option<Date>) -> Result<Date, FormatError> {
        match days_after {
            Some(plant) => Ok(plant.add_days(self.required(name)? as i64)),
            None => self.required_date(name),
        }
    }
}

/// The tables of one `*` section: each `@` header with the rows under it.
#[derive(Default)]
pub(super) struct Section<'a> {
    pub line: usize,
    pub tables: Vec<(ColumnLayout, Vec<Line<'a>>)>,
}

impl<'a> Section<'a> {
    /// Rows of every table whose header has `column`, in file order: DSSAT repeats a table per
    /// level (`@C ICBL SH2O ...` under each initial-condition level), so all of them count.
    pub fn rows<'s>(&'s self, file: &'s Path, column: &str) -> Vec<Row<'s>>
    where
        'a: 's,
    {
        self.tables
            .iter()
            .filter(|(h, _)| h.find(column).is_some())
            .flat_map(|(h, lines)| {
                lines.iter().map(move |l| Row {
                    file,
                    line: *l,
                    header: h,
                    tokens: l.text.split_whitespace().collect(),
                })
            })
            .collect()
    }

    /// Every data row of the section, whatever its table.
    pub fn all_rows<'s>(&'s self, file: &'s Path) -> Vec<Row<'s>>
    where
        'a: 's,
    {
        self.tables
            .iter()
            .flat_map(|(h, lines)| {
                lines.iter().map(move |l| Row {
                    file,
                    line: *l,
                    header: h,
                    tokens: l.text.split_whitespace().collect(),
                })
            })
            .collect()
    }
}

/// Split the file into sections by their `*` title (upper case, first word(s) before `(`/`:`).
pub(super) fn sections(text: &str) -> BTreeMap<String, Section<'_>> {
    let mut out: BTreeMap<String, Section<'_>> = BTreeMap::new();
    let mut current: Option<String> = None;
    for line in Line::all(text) {
        if line.is_blank() || line.is_comment() {
            continue;
        }
        if line.is_section() {
            let key = section_key(line.text);
            out.entry(key.clone()).or_insert_with(|| Section {
                line: line.number,
                tables: Vec::new(),
            });
            current = Some(key);
            continue;
        }
        let Some(section) = current.as_ref().and_then(|k| out.get_mut(k)) else {
            continue;
        };
        if line.is_header() {
            section.tables.push((ColumnLayout::parse(line), Vec::new()));
        } else if let Some((_, rows)) = section.tables.last_mut() {
            rows.push(line);
        }
    }
    out
}

fn section_key(text: &str) -> String {
    text.trim_start_matches('*')
        .split("  ")
        .next()
        .unwrap_or_default()
        .split(['(', ':'])
        .next()
        .unwrap_or_default()
        .trim()
        .to_ascii_uppercase()
}

/// The rows of `rows` at `level`.
pub(super) fn at_level<'r, 's>(
    rows: &'r [Row<'s>],
    level: u32,
) -> Result<Vec<&'r Row<'s>>, FormatError> {
    let mut out = Vec::new();
    for r in rows {
        if r.level()? == level {
            out.push(r);
        }
    }
    Ok(out)
}
