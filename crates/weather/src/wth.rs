//! DSSAT `.WTH` daily weather files: read (with located errors) and write.
//!
//! # Layout
//! ```text
//! *WEATHER DATA : AMES, IA, U.S.A.              <- site name (text after ':')
//! @ INSI      LAT     LONG  ELEV   TAV   AMP REFHT WNDHT  CO2
//!   IUAF   42.020   93.750   335   9.1  15.5  1.5   3.00  365
//! @DATE  SRAD  TMAX  TMIN  RAIN                  <- any order; DEWP WIND PAR RHUM optional
//! 99001   3.2 -10.9 -17.8   0.0
//! ```
//! Columns are found by header name. Values are read by the header's column positions
//! (right-aligned under the name), so a blank field is reported as blank at its line and field
//! instead of shifting the values after it. Text to the right of the last column (a note such as
//! `NOTE: TMIN ACTUALLY -1.9`) is ignored, as DSSAT ignores it, and listed as a defect.
//! `!` lines are comments; a comment that holds a
//! record (`!99276   5.8 ...`) is kept aside as a *commented-out record* for
//! [`crate::defects`]. The longitude is kept as written (these files write Ames as 93.75).
//!
//! # Dates
//! `YYYYDDD` (7 digits) is read as is. `YYDDD` (5 digits or fewer) follows DSSAT 4.8's
//! `Y2K_DOY` rule: YY <= 35 is 20YY, otherwise 19YY; after the first record a 2-digit year
//! that falls more than 50 years back (99 -> 00) moves to the next century, so a file may cross
//! 2000 as DSSAT's `Y2K_DOYW` allows.
//!
//! # Missing values ([`MissingPolicy`])
//! A required value (SRAD TMAX TMIN RAIN) that is `-99` or blank, a duplicate day, a day out
//! of order or a gap in the days is an error by default ([`MissingPolicy::Error`]), naming the
//! file, line and field or day. With [`MissingPolicy::Fill`] the file is repaired as described
//! in [`crate::repair`], and [`read_file_reporting`] returns the list of every repair made.
//! Optional columns (DEWP WIND PAR RHUM) may be -99 or blank: the day then has `None`.
//! TAV/AMP/REFHT/WNDHT/CO2 of -99 give `None` in [`Site`]. A file that ends (or starts)
//! part-way through a year is valid: [`crate::defects::inspect_file`] lists it.
//!
//! # Impossible values
//! A value outside the physical bounds of [`crate::plausibility`] (RAIN < 0, SRAD 1e300,
//! TMAX 99, ...) is an error naming the file, line and field under either policy: no repair
//! can tell what was meant. A SRAD below 0.1 MJ/m2 is raised to 0.1, as DSSAT does, and
//! reported as a repair.

use crate::date::days_in_year;
use crate::repair::{self, Repair};
use crate::{Date, Site, WeatherSeries};
use dssat_format::{format_exact, is_missing, ColumnLayout, FormatError, Line, Location};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What to do with missing or defective daily records.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MissingPolicy {
    /// Any missing required value, duplicate day, day out of order or gap is an error.
    #[default]
    Error,
    /// Repair them (see [`crate::repair`]); every repair is reported by [`read_file_reporting`].
    Fill,
}

/// Options of [`read_file`] / [`parse_str`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ReadOptions {
    pub missing: MissingPolicy,
}

impl ReadOptions {
    /// Options that repair defects ([`MissingPolicy::Fill`]).
    pub fn fill() -> ReadOptions {
        ReadOptions {
            missing: MissingPolicy::Fill,
        }
    }
}

/// Names of the daily fields, in the order of [`RawRecord::values`].
pub const DAILY_FIELDS: [&str; 8] = [
    "SRAD", "TMAX", "TMIN", "RAIN", "DEWP", "WIND", "PAR", "RHUM",
];
/// How many of [`DAILY_FIELDS`] are required.
pub const REQUIRED_FIELDS: usize = 4;
pub const SRAD: usize = 0;
pub const TMAX: usize = 1;
pub const TMIN: usize = 2;
pub const RAIN: usize = 3;

/// A daily value as found in the file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RawValue {
    Value(f64),
    /// `-99` (DSSAT's missing marker).
    Missing,
    /// Nothing under the column's header (or no such column for an optional field).
    Blank,
}

impl RawValue {
    pub fn value(self) -> Option<f64> {
        match self {
            RawValue::Value(v) => Some(v),
            _ => None,
        }
    }
}

/// One daily record line, before any check of the sequence of days.
#[derive(Debug, Clone, PartialEq)]
pub struct RawRecord {
    /// 1-based line number.
    pub line: usize,
    pub date: Date,
    /// Values in the order of [`DAILY_FIELDS`].
    pub values: [RawValue; 8],
    /// Text to the right of the last column (`NOTE: TMIN ACTUALLY -1.9`), ignored but reported.
    pub note: Option<String>,
}

/// A comment line that holds a daily record (`!99276   5.8  16.7 ...`).
#[derive(Debug, Clone, PartialEq)]
pub struct CommentedRecord {
    pub line: usize,
    pub date: Date,
}

/// A `.WTH` file as written: site, records in file order, commented-out records.
#[derive(Debug, Clone, PartialEq)]
pub struct RawWeatherFile {
    pub file: PathBuf,
    pub site: Site,
    /// Line of the site values (`  IUAF   42.020 ...`).
    pub site_line: usize,
    /// Site fields written as -99 (`TAV`, `AMP`, ...).
    pub site_missing: Vec<&'static str>,
    pub records: Vec<RawRecord>,
    pub commented: Vec<CommentedRecord>,
    /// Which optional columns (DEWP WIND PAR RHUM) the daily header has.
    pub optional_columns: [bool; 4],
}

/// Read a `.WTH` file (see the module documentation for the rules).
///
/// With [`MissingPolicy::Fill`] this drops the list of repairs: call
/// [`read_file_reporting`] to show them (as `cropcrl ... --fill-missing` does).
pub fn read_file(path: &Path, opts: &ReadOptions) -> Result<WeatherSeries, FormatError> {
    read_file_reporting(path, opts).map(|(series, _)| series)
}

/// Parse the text of a `.WTH` file; `file` names it in errors.
pub fn parse_str(
    text: &str,
    file: &Path,
    opts: &ReadOptions,
) -> Result<WeatherSeries, FormatError> {
    parse_str_reporting(text, file, opts).map(|(series, _)| series)
}

/// Like [`read_file`], also returning every repair made (empty with [`MissingPolicy::Error`]).
pub fn read_file_reporting(
    path: &Path,
    opts: &ReadOptions,
) -> Result<(WeatherSeries, Vec<Repair>), FormatError> {
    let text = FormatError::read_file(path)?;
    parse_str_reporting(&text, path, opts)
}

/// Like [`parse_str`], also returning every repair made (empty with [`MissingPolicy::Error`]).
pub fn parse_str_reporting(
    text: &str,
    file: &Path,
    opts: &ReadOptions,
) -> Result<(WeatherSeries, Vec<Repair>), FormatError> {
    // A DOS end-of-file mark (Ctrl-Z) ends the text, as it ends DSSAT's reading.
    let text = text.split('\u{1a}').next().unwrap_or_default();
    let raw = scan_str(text, file)?;
    if let Some(d) = crate::defects::first_impossible(&raw) {
        return Err(d.to_error());
    }
    if opts.missing == MissingPolicy::Error {
        if let Some(d) = crate::defects::find(&raw)
            .into_iter()
            .find(|d| d.kind.blocks_reading())
        {
            return Err(d.to_error());
        }
    }
    repair::repair(&raw)
}

/// Read the file into a [`RawWeatherFile`] without judging the sequence of days or the
/// missing values. Errors only for what cannot be read at all: missing headers or columns,
/// non-numeric values, bad dates, misaligned lines.
pub fn scan_str(text: &str, file: &Path) -> Result<RawWeatherFile, FormatError> {
    let mut name = String::new();
    let mut site: Option<(Site, usize, Vec<&'static str>)> = None;
    let mut site_layout: Option<ColumnLayout> = None;
    let mut daily: Option<DailyLayout> = None;
    let mut records = Vec::new();
    let mut commented = Vec::new();
    let mut years = YearReader::default();

    for line in Line::all(text) {
        if line.is_blank() {
            continue;
        }
        if line.is_section() {
            if name.is_empty() {
                name = section_title(line.text);
            }
            continue;
        }
        if line.is_header() {
            let layout = ColumnLayout::parse(line);
            if layout.find("DATE").is_some() {
                daily = Some(DailyLayout::new(file, layout)?);
                site_layout = None;
            } else if layout.find("INSI").is_some() {
                site_layout = Some(layout);
            }
            continue;
        }
        if line.is_comment() {
            if daily.is_some() {
                if let Some(date) = commented_date(line.text, &years) {
                    commented.push(CommentedRecord {
                        line: line.number,
                        date,
                    });
                }
            }
            continue;
        }
        if let Some(layout) = site_layout.take() {
            site = Some(parse_site(file, line, &layout)?);
            continue;
        }
        let Some(layout) = daily.as_ref() else {
            return Err(FormatError::Structure {
                at: Location::new(file, line.number),
                message: "data line before any @DATE header".into(),
            });
        };
        records.push(layout.record(file, line, &mut years)?);
    }

    let (mut site, site_line, site_missing) = site.ok_or_else(|| FormatError::Structure {
        at: Location::new(file, 0),
        message: "no site line (`@ INSI LAT LONG ELEV TAV AMP ...` followed by its values)".into(),
    })?;
    site.name = name;
    let daily = daily.ok_or_else(|| FormatError::Structure {
        at: Location::new(file, 0),
        message: "no daily header (`@DATE SRAD TMAX TMIN RAIN`)".into(),
    })?;
    if records.is_empty() {
        return Err(FormatError::Structure {
            at: Location::new(file, daily.layout.line),
            message: "no daily records after the @DATE header".into(),
        });
    }
    Ok(RawWeatherFile {
        file: file.to_path_buf(),
        site,
        site_line,
        site_missing,
        records,
        commented,
        optional_columns: std::array::from_fn(|i| daily.index[REQUIRED_FIELDS + i].is_some()),
    })
}

/// `*WEATHER DATA : AMES, IA` -> `AMES, IA`; `*WEATHER` alone -> empty.
fn section_title(text: &str) -> String {
    let body = text.trim_start_matches('*');
    match body.split_once(':') {
        Some((_, rest)) => rest.trim().to_string(),
        None => body
            .trim()
            .strip_prefix("WEATHER")
            .unwrap_or(body)
            .trim()
            .to_string(),
    }
}

fn parse_site(
    file: &Path,
    line: Line<'_>,
    layout: &ColumnLayout,
) -> Result<(Site, usize, Vec<&'static str>), FormatError> {
    let fields = layout.fields(file, line)?;
    let at = || Location::new(file, line.number);
    let text = |name: &str| layout.find(name).and_then(|i| fields[i]);
    let mut missing = Vec::new();
    let mut number = |name: &'static str, required: bool| -> Result<Option<f64>, FormatError> {
        let Some(i) = layout.find(name) else {
            if required {
                return Err(FormatError::MissingColumn {
                    at: Location::new(file, layout.line),
                    column: name.into(),
                });
            }
            return Ok(None);
        };
        let Some(raw) = fields[i] else {
            if required {
                return Err(FormatError::Blank {
                    at: at(),
                    field: name.into(),
                });
            }
            return Ok(None);
        };
        let v = parse_number(file, line.number, name, raw)?;
        if is_missing(v) {
            if required {
                return Err(FormatError::MissingValue {
                    at: at(),
                    field: name.into(),
                    value: raw.into(),
                });
            }
            missing.push(name);
            return Ok(None);
        }
        Ok(Some(v))
    };
    let lat_deg = number("LAT", true)?.unwrap_or_default();
    let long_deg = number("LONG", true)?.unwrap_or_default();
    // ELEV -99 is read past, as DSSAT does (only its FAO-56 ET needs it; cropcrl's
    // Priestley-Taylor does not): 0, listed among the missing site values.
    let elev_m = number("ELEV", false)?.unwrap_or_default();
    let tav_c = number("TAV", false)?;
    let amp_c = number("AMP", false)?;
    let refht_m = number("REFHT", false)?;
    let wndht_m = number("WNDHT", false)?;
    let co2_ppm = number("CO2", false)?;
    let code = text("INSI")
        .ok_or_else(|| FormatError::Blank {
            at: at(),
            field: "INSI".into(),
        })?
        .to_string();
    let site = Site {
        code,
        name: String::new(),
        lat_deg,
        long_deg,
        elev_m,
        tav_c,
        amp_c,
        refht_m,
        wndht_m,
        co2_ppm,
    };
    Ok((site, line.number, missing))
}

fn parse_number(file: &Path, line: usize, field: &str, raw: &str) -> Result<f64, FormatError> {
    raw.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| FormatError::NotANumber {
            at: Location::new(file, line),
            field: field.into(),
            value: raw.into(),
        })
}

/// Column indices of the daily header.
struct DailyLayout {
    layout: ColumnLayout,
    date: usize,
    /// Column of each of [`DAILY_FIELDS`], if present.
    index: [Option<usize>; 8],
}

impl DailyLayout {
    fn new(file: &Path, layout: ColumnLayout) -> Result<DailyLayout, FormatError> {
        let date = layout.require(file, "DATE")?;
        let mut index = [None; 8];
        for (k, name) in DAILY_FIELDS.iter().enumerate() {
            index[k] = if k < REQUIRED_FIELDS {
                Some(layout.require(file, name)?)
            } else {
                layout.find(name)
            };
        }
        Ok(DailyLayout {
            layout,
            date,
            index,
        })
    }

    fn record(
        &self,
        file: &Path,
        line: Line<'_>,
        years: &mut YearReader,
    ) -> Result<RawRecord, FormatError> {
        let (fields, note) = self.layout.fields_and_note(file, line)?;
        let raw_date = fields[self.date].ok_or_else(|| FormatError::Blank {
            at: Location::new(file, line.number),
            field: "DATE".into(),
        })?;
        let date = years
            .parse(raw_date)
            .map_err(|message| FormatError::Invalid {
                at: Location::new(file, line.number),
                field: "DATE".into(),
                message,
            })?;
        let mut values = [RawValue::Blank; 8];
        for (k, col) in self.index.iter().enumerate() {
            let Some(col) = *col else { continue };
            values[k] = match fields[col] {
                None => RawValue::Blank,
                Some(raw) => {
                    let v = parse_number(file, line.number, DAILY_FIELDS[k], raw)?;
                    if is_missing(v) {
                        RawValue::Missing
                    } else {
                        RawValue::Value(v)
                    }
                }
            };
        }
        Ok(RawRecord {
            line: line.number,
            date,
            values,
            note: note.map(str::to_string),
        })
    }
}

/// Reads DATE fields, remembering the year of the previous record for 2-digit years.
#[derive(Debug, Default, Clone, Copy)]
struct YearReader {
    last_year: Option<i32>,
}

impl YearReader {
    fn parse(&mut self, raw: &str) -> Result<Date, String> {
        let date = self.peek(raw)?;
        self.last_year = Some(date.year);
        Ok(date)
    }

    /// The date of `raw` without remembering it.
    fn peek(&self, raw: &str) -> Result<Date, String> {
        if raw.is_empty() || !raw.bytes().all(|b| b.is_ascii_digit()) {
            return Err(format!("{raw:?} is not a date (YYDDD or YYYYDDD)"));
        }
        let n: i64 = raw
            .parse()
            .map_err(|_| format!("{raw:?} is not a date (YYDDD or YYYYDDD)"))?;
        let doy = (n % 1000) as u16;
        let year = match raw.len() {
            1..=5 => self.full_year((n / 1000) as i32),
            7 => (n / 1000) as i32,
            _ => return Err(format!("{raw:?} is not a date (YYDDD or YYYYDDD)")),
        };
        Date::new(year, doy).ok_or_else(|| {
            format!(
                "{raw:?}: day of year {doy} does not exist in {year} (1-{})",
                days_in_year(year)
            )
        })
    }

    /// DSSAT 4.8 `Y2K_DOY`: YY <= 35 -> 20YY, else 19YY; then keep the sequence across 2000.
    fn full_year(&self, yy: i32) -> i32 {
        let mut year = if yy <= 35 { 2000 + yy } else { 1900 + yy };
        if let Some(last) = self.last_year {
            while year < last - 50 {
                year += 100;
            }
            while year > last + 50 {
                year -= 100;
            }
        }
        year
    }
}

/// A DSSAT date field on its own (`99115`, `1999115`): `YYDDD` by DSSAT 4.8's rule
/// (YY <= 35 is 20YY, otherwise 19YY) or `YYYYDDD`. The error says what is wrong.
pub fn parse_dssat_date(raw: &str) -> Result<Date, String> {
    YearReader::default().peek(raw)
}

/// The date of a commented-out record, if the comment holds one: a date (`YYDDD`/`YYYYDDD`)
/// followed by at least four numbers, possibly after words (`!99276   5.8 ...`,
/// `!Original 80115  25.7  18.3   1.6   0.0`).
fn commented_date(text: &str, years: &YearReader) -> Option<Date> {
    let body = text.trim_start().strip_prefix('!')?;
    let toks: Vec<&str> = body.split_whitespace().collect();
    toks.iter().enumerate().find_map(|(i, t)| {
        let numbers = toks[i + 1..]
            .iter()
            .take_while(|v| v.parse::<f64>().is_ok())
            .count();
        let is_date = (t.len() == 5 || t.len() == 7) && t.bytes().all(|b| b.is_ascii_digit());
        if is_date && numbers >= 4 {
            years.peek(t).ok()
        } else {
            None
        }
    })
}

/// Write a series as a `.WTH` file. Every value is written with the fewest decimals (at least
/// one, as DSSAT writes) that read back exactly, so `parse_str(write_string(s)) == s` for the
/// fields kept: site (name, code, coordinates, TAV/AMP/REFHT/WNDHT/CO2) and every daily value.
/// Dates are `YYDDD` when every year is within 1936-2035 (read back by the YY rule), otherwise
/// `YYYYDDD`. Optional columns are written when at least one day has a value (`-99` elsewhere).
pub fn write_string(series: &WeatherSeries) -> String {
    let mut out = String::new();
    write_site(&mut out, &series.site);
    write_days(&mut out, series);
    out
}

/// Write [`write_string`] to `path`.
pub fn write_file(series: &WeatherSeries, path: &Path) -> std::io::Result<()> {
    std::fs::write(path, write_string(series))
}

/// Right-align each value to the widest of `min_width` and its longest value + 1.
fn column_width(min_width: usize, name: &str, values: &[String]) -> usize {
    values
        .iter()
        .map(|v| v.len() + 1)
        .chain([min_width, name.len() + 1])
        .max()
        .unwrap_or(min_width)
}

fn write_site(out: &mut String, site: &Site) {
    let num = |v: Option<f64>, min_dec: usize| v.map_or("-99".into(), |v| format_exact(v, min_dec));
    let mut cols: Vec<(&str, usize, String)> = vec![
        ("INSI", 6, site.code.clone()),
        ("LAT", 9, num(Some(site.lat_deg), 3)),
        ("LONG", 9, num(Some(site.long_deg), 3)),
        ("ELEV", 6, num(Some(site.elev_m), 0)),
        ("TAV", 6, num(site.tav_c, 1)),
        ("AMP", 6, num(site.amp_c, 1)),
        ("REFHT", 6, num(site.refht_m, 1)),
        ("WNDHT", 6, num(site.wndht_m, 1)),
    ];
    if site.co2_ppm.is_some() {
        cols.push(("CO2", 6, num(site.co2_ppm, 0)));
    }
    let _ = writeln!(out, "*WEATHER DATA : {}", site.name);
    out.push('\n');
    let mut header = String::from("@");
    let mut values = String::new();
    for (k, (name, min_width, value)) in cols.iter().enumerate() {
        let width = column_width(*min_width, name, std::slice::from_ref(value));
        if k == 0 {
            // "@ INSI" / "  IUAF": the code ends under the end of INSI.
            let _ = write!(header, "{:>w$}", name, w = width - 1);
            let _ = write!(values, "{:>w$}", value, w = width);
        } else {
            let _ = write!(header, "{:>width$}", name);
            let _ = write!(values, "{:>width$}", value);
        }
    }
    let _ = writeln!(out, "{header}");
    let _ = writeln!(out, "{values}");
}

fn write_days(out: &mut String, series: &WeatherSeries) {
    let days = series.days();
    let short_years = days.iter().all(|d| (1936..=2035).contains(&d.date.year));
    let dates: Vec<String> = days
        .iter()
        .map(|d| {
            if short_years {
                format!("{:02}{:03}", d.date.year % 100, d.date.doy)
            } else {
                format!("{:04}{:03}", d.date.year, d.date.doy)
            }
        })
        .collect();
    type Getter = fn(&crate::DailyWeather) -> Option<f64>;
    let getters: [(&str, Getter); 8] = [
        ("SRAD", |d| Some(d.srad_mj_m2)),
        ("TMAX", |d| Some(d.tmax_c)),
        ("TMIN", |d| Some(d.tmin_c)),
        ("RAIN", |d| Some(d.rain_mm)),
        ("DEWP", |d| d.dewp_c),
        ("WIND", |d| d.wind_km_d),
        ("PAR", |d| d.par_mol_m2),
        ("RHUM", |d| d.rhum_pct),
    ];
    let mut columns: Vec<(&str, Vec<String>)> = Vec::new();
    for (k, (name, get)) in getters.iter().enumerate() {
        let vals: Vec<Option<f64>> = days.iter().map(get).collect();
        if k >= REQUIRED_FIELDS && vals.iter().all(Option::is_none) {
            continue;
        }
        // One decimal count per column (at least 1) so the column stays aligned.
        let decimals = vals
            .iter()
            .flatten()
            .map(|v| dssat_format::exact_decimals(*v, 1))
            .try_fold(1usize, |acc, d| d.map(|d| acc.max(d)));
        let text = vals
            .iter()
            .map(|v| match (v, decimals) {
                (None, _) => "-99".to_string(),
                (Some(v), Some(d)) => format!("{v:.d$}"),
                (Some(v), None) => format!("{v}"),
            })
            .collect();
        columns.push((name, text));
    }
    let date_width = dates[0].len();
    let widths: Vec<usize> = columns
        .iter()
        .map(|(name, vals)| column_width(6, name, vals))
        .collect();
    let mut header = format!("@{:>w$}", "DATE", w = date_width - 1);
    for ((name, _), w) in columns.iter().zip(&widths) {
        let _ = write!(header, "{:>w$}", name);
    }
    let _ = writeln!(out, "{header}");
    for (i, date) in dates.iter().enumerate() {
        out.push_str(date);
        for ((_, vals), w) in columns.iter().zip(&widths) {
            let _ = write!(out, "{:>w$}", vals[i]);
        }
        out.push('\n');
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SMALL: &str = "*WEATHER: AMES, IA, U.S.A.

@ INSI      LAT     LONG  ELEV   TAV   AMP REFHT WNDHT  CO2
  IUAF   42.020   93.750   335   9.1  15.5  1.5   3.00  365
@DATE  SRAD  TMAX  TMIN  RAIN
99365   3.2 -10.9 -17.8   0.0
00001   5.4  -9.0 -11.1   1.5
";

    #[test]
    fn reads_site_and_days_and_crosses_2000() {
        let s = parse_str(SMALL, Path::new("S.WTH"), &ReadOptions::default()).unwrap();
        assert_eq!(s.site.code, "IUAF");
        assert_eq!(s.site.name, "AMES, IA, U.S.A.");
        assert_eq!(s.site.co2_ppm, Some(365.0));
        assert_eq!(s.site.refht_m, Some(1.5));
        assert_eq!(s.first_date(), Date::new(1999, 365).unwrap());
        assert_eq!(s.last_date(), Date::new(2000, 1).unwrap());
        assert_eq!(s.days()[1].rain_mm, 1.5);
        assert_eq!(s.days()[0].tmin_c, -17.8);
    }

    #[test]
    fn two_digit_years_follow_dssat() {
        let r = YearReader::default();
        assert_eq!(r.peek("35001").unwrap().year, 2035);
        assert_eq!(r.peek("36001").unwrap().year, 1936);
        assert_eq!(r.peek("1001").unwrap(), Date::new(2001, 1).unwrap());
        assert_eq!(r.peek("1850120").unwrap().year, 1850);
        assert!(r.peek("99366").unwrap_err().contains("366"));
        assert!(r.peek("990012").is_err());
    }

    #[test]
    fn write_read_round_trip_exact() {
        let s = parse_str(SMALL, Path::new("S.WTH"), &ReadOptions::default()).unwrap();
        let text = write_string(&s);
        let back = parse_str(&text, Path::new("W.WTH"), &ReadOptions::default()).unwrap();
        assert_eq!(back, s, "{text}");
        assert!(
            text.contains("@DATE  SRAD  TMAX  TMIN  RAIN\n99365   3.2 -10.9 -17.8   0.0\n"),
            "{text}"
        );
    }

    #[test]
    fn round_trip_keeps_extra_decimals_optional_columns_and_long_dates() {
        let mut s = parse_str(SMALL, Path::new("S.WTH"), &ReadOptions::default()).unwrap();
        for (i, d) in s.values_mut().enumerate() {
            d.tmin_c = 5.21;
            d.srad_mj_m2 = 0.1 + 0.2; // needs 17 significant digits
            d.wind_km_d = (i == 1).then_some(123.25);
        }
        s.site.tav_c = None;
        let text = write_string(&s);
        let back = parse_str(&text, Path::new("W.WTH"), &ReadOptions::default()).unwrap();
        assert_eq!(back, s, "{text}");
        let days: Vec<_> = s
            .days()
            .iter()
            .map(|d| {
                let mut d = *d;
                d.date.year += 200;
                d
            })
            .collect();
        let far = WeatherSeries::new(s.site.clone(), days).unwrap();
        let text = write_string(&far);
        assert!(text.contains("\n2199365"), "{text}");
        let back = parse_str(&text, Path::new("W.WTH"), &ReadOptions::default()).unwrap();
        assert_eq!(back, far);
    }
}
