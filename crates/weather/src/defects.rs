//! Defects of real `.WTH` files, each located (file, line, field or day).
//!
//! [`inspect_file`] lists everything odd in a file, whether it stops reading or not:
//!
//! | defect | stops [`crate::wth::read_file`] by default? |
//! |---|---|
//! | blank required field (SRAD TMAX TMIN RAIN) | yes |
//! | required value `-99` | yes |
//! | duplicate day | yes |
//! | day out of order | yes |
//! | gap (days absent) | yes |
//! | impossible value (outside [`crate::plausibility`]'s physical bounds, e.g. RAIN < 0) | yes, even with repair |
//! | commented-out record (`!99276 ...`) | no (a comment) |
//! | implausible value: TMIN > TMAX, TMAX - TMIN > [`MAX_DIURNAL_RANGE_C`], a temperature beyond ±[`MAX_ABS_TEMP_C`] | no (DSSAT uses it as is; a simulation refuses TMIN > TMAX on the days it uses) |
//! | the same SRAD TMAX TMIN RAIN on [`REPEAT_MIN_DAYS`] or more records in a row (filler) | no |
//! | note after the last column (`NOTE: TMIN ACTUALLY -1.9`) | no (ignored, as DSSAT does) |
//! | site value `-99` (TAV, AMP, ...) | no (`Site` field is `None`) |
//! | series starts after Jan 1 / ends before Dec 31 | no (a short file is valid) |
//!
//! The ones that stop reading are repaired, on request, by [`crate::repair`].

use crate::wth::{self, RawValue, RawWeatherFile, DAILY_FIELDS, REQUIRED_FIELDS};
use crate::{plausibility, Date, WeatherSeries};
use dssat_format::{FormatError, Location};
use std::collections::HashMap;
use std::fmt;
use std::path::Path;

/// A located defect.
#[derive(Debug, Clone, PartialEq)]
pub struct Defect {
    /// File and line (line 0: the file as a whole).
    pub at: Location,
    pub kind: DefectKind,
}

/// What is wrong.
#[derive(Debug, Clone, PartialEq)]
pub enum DefectKind {
    /// Nothing under the column of a required field.
    BlankField { date: Date, field: &'static str },
    /// A required field is `-99`.
    MissingValue { date: Date, field: &'static str },
    /// The day was already given, on `first_line`.
    DuplicateDay { date: Date, first_line: usize },
    /// The day comes after a later day.
    OutOfOrder { date: Date, after: Date },
    /// Days `first..=last` have no record (located at the record after the gap).
    Gap { first: Date, last: Date },
    /// A comment holding a record; `replaced` when an active record has the same day.
    CommentedOutRecord { date: Date, replaced: bool },
    /// A value outside the physical bounds of [`crate::plausibility`]: never read.
    ImpossibleValue {
        date: Date,
        field: &'static str,
        message: String,
    },
    /// A value that cannot be a real observation (see [`find`] for the rules); read as is.
    ImplausibleValue {
        date: Date,
        field: &'static str,
        message: String,
    },
    /// `days` consecutive records (`first..=last`) with identical SRAD TMAX TMIN RAIN:
    /// most likely filler, not observations.
    RepeatedRecord {
        first: Date,
        last: Date,
        days: usize,
    },
    /// Text to the right of the last column, ignored.
    TrailingNote { date: Date, text: String },
    /// A site field (TAV, AMP, REFHT, WNDHT, CO2) is `-99`.
    SiteValueMissing { field: &'static str },
    /// The first record is after January 1.
    StartsAfterJan1 { first: Date },
    /// The last record is before December 31.
    EndsBeforeDec31 { last: Date },
}

impl DefectKind {
    /// True for defects that make [`crate::wth::read_file`] fail unless asked to repair.
    pub fn blocks_reading(&self) -> bool {
        matches!(
            self,
            DefectKind::BlankField { .. }
                | DefectKind::MissingValue { .. }
                | DefectKind::DuplicateDay { .. }
                | DefectKind::OutOfOrder { .. }
                | DefectKind::Gap { .. }
                | DefectKind::ImpossibleValue { .. }
        )
    }

    /// True for defects that no repair can mend (the value is refused).
    pub fn is_impossible(&self) -> bool {
        matches!(self, DefectKind::ImpossibleValue { .. })
    }

    /// A short stable name (`blank_field`, `gap`, ...), for tables and JSON.
    pub fn code(&self) -> &'static str {
        match self {
            DefectKind::BlankField { .. } => "blank_field",
            DefectKind::MissingValue { .. } => "missing_value",
            DefectKind::DuplicateDay { .. } => "duplicate_day",
            DefectKind::OutOfOrder { .. } => "out_of_order",
            DefectKind::Gap { .. } => "gap",
            DefectKind::CommentedOutRecord { .. } => "commented_out_record",
            DefectKind::ImpossibleValue { .. } => "impossible_value",
            DefectKind::ImplausibleValue { .. } => "implausible_value",
            DefectKind::RepeatedRecord { .. } => "repeated_record",
            DefectKind::TrailingNote { .. } => "trailing_note",
            DefectKind::SiteValueMissing { .. } => "site_value_missing",
            DefectKind::StartsAfterJan1 { .. } => "starts_after_jan1",
            DefectKind::EndsBeforeDec31 { .. } => "ends_before_dec31",
        }
    }
}

/// `1997 DOY 200 (1997-07-19)`.
pub fn describe_day(date: Date) -> String {
    format!("{} DOY {} ({date})", date.year, date.doy)
}

impl fmt::Display for DefectKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DefectKind::BlankField { date, field } => {
                write!(f, "field {field} is blank on {}", describe_day(*date))
            }
            DefectKind::MissingValue { date, field } => {
                write!(
                    f,
                    "field {field} is -99 (missing) on {}",
                    describe_day(*date)
                )
            }
            DefectKind::DuplicateDay { date, first_line } => write!(
                f,
                "duplicate day {}: already on line {first_line} (DSSAT keeps the first)",
                describe_day(*date)
            ),
            DefectKind::OutOfOrder { date, after } => write!(
                f,
                "day {} out of order: comes after {}",
                describe_day(*date),
                describe_day(*after)
            ),
            DefectKind::Gap { first, last } if first == last => {
                write!(f, "gap: no record for {}", describe_day(*first))
            }
            DefectKind::Gap { first, last } => write!(
                f,
                "gap: no records for {} days, {} to {}",
                first.days_until(*last) + 1,
                describe_day(*first),
                describe_day(*last)
            ),
            DefectKind::CommentedOutRecord { date, replaced } => write!(
                f,
                "commented-out record for {}{}",
                describe_day(*date),
                if *replaced {
                    " (an active record for that day follows or precedes it)"
                } else {
                    " (no active record for that day)"
                }
            ),
            DefectKind::ImpossibleValue {
                date,
                field,
                message,
            } => write!(
                f,
                "impossible {field} on {}: {message}",
                describe_day(*date)
            ),
            DefectKind::ImplausibleValue {
                date,
                field,
                message,
            } => write!(
                f,
                "implausible {field} on {}: {message}",
                describe_day(*date)
            ),
            DefectKind::RepeatedRecord { first, last, days } => write!(
                f,
                "{days} records in a row, {} to {}, have the same SRAD TMAX TMIN RAIN \
                 (filler, not observations?)",
                describe_day(*first),
                describe_day(*last)
            ),
            DefectKind::TrailingNote { date, text } => write!(
                f,
                "note after the last column on {}, ignored: {text:?}",
                describe_day(*date)
            ),
            DefectKind::SiteValueMissing { field } => {
                write!(f, "site field {field} is -99 (missing)")
            }
            DefectKind::StartsAfterJan1 { first } => {
                write!(
                    f,
                    "series starts on {}, after January 1",
                    describe_day(*first)
                )
            }
            DefectKind::EndsBeforeDec31 { last } => write!(
                f,
                "series ends on {}, before December 31",
                describe_day(*last)
            ),
        }
    }
}

impl fmt::Display for Defect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.at, self.kind)
    }
}

impl Defect {
    /// The located error [`crate::wth::read_file`] returns for this defect.
    pub fn to_error(&self) -> FormatError {
        let at = self.at.clone();
        let hint = "; read with MissingPolicy::Fill (CLI: --fill-missing) to repair it";
        match &self.kind {
            DefectKind::BlankField { field, .. } => FormatError::Blank {
                at,
                field: (*field).into(),
            },
            DefectKind::MissingValue { field, .. } => FormatError::MissingValue {
                at,
                field: (*field).into(),
                value: "-99".into(),
            },
            DefectKind::ImpossibleValue {
                date,
                field,
                message,
            } => FormatError::Invalid {
                at,
                field: (*field).into(),
                message: format!("{message} on {}", describe_day(*date)),
            },
            DefectKind::SiteValueMissing { field } => FormatError::MissingValue {
                at,
                field: (*field).into(),
                value: "-99".into(),
            },
            other => FormatError::Invalid {
                at,
                field: "DATE".into(),
                message: format!("{other}{hint}"),
            },
        }
    }
}

/// Read `path` and list all its defects, in the order of the file.
/// Errors only when the file cannot be read at all (see [`crate::wth::scan_str`]).
pub fn inspect_file(path: &Path) -> Result<Vec<Defect>, FormatError> {
    let text = FormatError::read_file(path)?;
    inspect_str(&text, path)
}

/// [`inspect_file`] on text; `file` names it.
pub fn inspect_str(text: &str, file: &Path) -> Result<Vec<Defect>, FormatError> {
    Ok(find(&wth::scan_str(text, file)?))
}

/// All defects of a scanned file, sorted by line.
pub fn find(raw: &RawWeatherFile) -> Vec<Defect> {
    let at = |line| Location::new(&raw.file, line);
    let mut out = Vec::new();
    for field in &raw.site_missing {
        out.push(Defect {
            at: at(raw.site_line),
            kind: DefectKind::SiteValueMissing { field },
        });
    }
    let mut first_line: HashMap<Date, usize> = HashMap::new();
    let mut latest: Option<Date> = None;
    for r in &raw.records {
        if let Some(text) = &r.note {
            out.push(Defect {
                at: at(r.line),
                kind: DefectKind::TrailingNote {
                    date: r.date,
                    text: text.clone(),
                },
            });
        }
        for (k, v) in r.values.iter().take(REQUIRED_FIELDS).enumerate() {
            let field = DAILY_FIELDS[k];
            let kind = match v {
                RawValue::Blank => DefectKind::BlankField {
                    date: r.date,
                    field,
                },
                RawValue::Missing => DefectKind::MissingValue {
                    date: r.date,
                    field,
                },
                RawValue::Value(_) => continue,
            };
            out.push(Defect {
                at: at(r.line),
                kind,
            });
        }
        out.extend(impossible_values(raw, r));
        for (field, message) in implausible(r) {
            out.push(Defect {
                at: at(r.line),
                kind: DefectKind::ImplausibleValue {
                    date: r.date,
                    field,
                    message,
                },
            });
        }
        if let Some(&first) = first_line.get(&r.date) {
            out.push(Defect {
                at: at(r.line),
                kind: DefectKind::DuplicateDay {
                    date: r.date,
                    first_line: first,
                },
            });
            continue;
        }
        first_line.insert(r.date, r.line);
        match latest {
            Some(after) if r.date < after => out.push(Defect {
                at: at(r.line),
                kind: DefectKind::OutOfOrder {
                    date: r.date,
                    after,
                },
            }),
            _ => latest = Some(r.date),
        }
    }
    out.extend(rain_window(raw));
    out.extend(gaps(raw, &first_line));
    out.extend(repeats(raw));
    for c in &raw.commented {
        out.push(Defect {
            at: at(c.line),
            kind: DefectKind::CommentedOutRecord {
                date: c.date,
                replaced: first_line.contains_key(&c.date),
            },
        });
    }
    out.extend(coverage(raw));
    out.sort_by_key(|d| d.at.line);
    out
}

/// Holes in the set of days present, located at the first record after each hole.
fn gaps(raw: &RawWeatherFile, first_line: &HashMap<Date, usize>) -> Vec<Defect> {
    let mut days: Vec<(Date, usize)> = first_line.iter().map(|(d, l)| (*d, *l)).collect();
    days.sort();
    days.windows(2)
        .filter(|w| w[0].0.succ() != w[1].0)
        .map(|w| Defect {
            at: Location::new(&raw.file, w[1].1),
            kind: DefectKind::Gap {
                first: w[0].0.succ(),
                last: w[1].0.add_days(-1),
            },
        })
        .collect()
}

/// The first value outside the physical bounds, in file order, or else the first run of days
/// with more rain than ever measured: what no repair can mend.
pub fn first_impossible(raw: &RawWeatherFile) -> Option<Defect> {
    raw.records
        .iter()
        .find_map(|r| impossible_values(raw, r).next())
        .or_else(|| rain_window(raw))
}

/// The values of record `r` outside the physical bounds of [`plausibility`].
fn impossible_values<'a>(
    raw: &'a RawWeatherFile,
    r: &'a crate::wth::RawRecord,
) -> impl Iterator<Item = Defect> + 'a {
    r.values.iter().enumerate().filter_map(move |(k, v)| {
        let message = plausibility::field_violation(k, v.value()?)?;
        Some(Defect {
            at: Location::new(&raw.file, r.line),
            kind: DefectKind::ImpossibleValue {
                date: r.date,
                field: DAILY_FIELDS[k],
                message,
            },
        })
    })
}

/// More rain in a month than ever measured ([`plausibility::rain_window_excess`]), located at
/// the window's last record.
fn rain_window(raw: &RawWeatherFile) -> Option<Defect> {
    let mut days: Vec<(Date, f64, usize)> = raw
        .records
        .iter()
        .filter_map(|r| {
            r.values[crate::wth::RAIN]
                .value()
                .map(|v| (r.date, v, r.line))
        })
        .collect();
    days.sort_by_key(|d| d.0);
    days.dedup_by_key(|d| d.0);
    let rain: Vec<(Date, f64)> = days.iter().map(|d| (d.0, d.1)).collect();
    let (date, message) = plausibility::rain_window_excess(&rain)?;
    let line = days.iter().find(|d| d.0 == date).map_or(0, |d| d.2);
    Some(Defect {
        at: Location::new(&raw.file, line),
        kind: DefectKind::ImpossibleValue {
            date,
            field: "RAIN",
            message,
        },
    })
}

/// Largest believable TMAX - TMIN of one day, °C (the clean Ames files reach 29.5).
pub const MAX_DIURNAL_RANGE_C: f64 = 35.0;
/// Largest believable |TMAX| or |TMIN|, °C.
pub const MAX_ABS_TEMP_C: f64 = 50.0;
/// Largest believable daily solar radiation, MJ/m2 (refused above it: [`plausibility`]).
pub const MAX_SRAD_MJ_M2: f64 = plausibility::MAX_SRAD_MJ_M2;

/// Plausibility checks of one record: (field, what is wrong).
fn implausible(r: &crate::wth::RawRecord) -> Vec<(&'static str, String)> {
    use crate::wth::{TMAX, TMIN};
    let v = |k: usize| r.values[k].value();
    let mut out = Vec::new();
    if let (Some(tx), Some(tn)) = (v(TMAX), v(TMIN)) {
        if tn > tx {
            out.push((
                "TMIN",
                format!("TMIN {tn} is above TMAX {tx} (a simulation that reaches this day stops)"),
            ));
        } else if tx - tn > MAX_DIURNAL_RANGE_C {
            out.push((
                "TMIN",
                format!(
                    "TMAX {tx} - TMIN {tn} = {:.1} °C, more than {MAX_DIURNAL_RANGE_C} °C in a day",
                    tx - tn
                ),
            ));
        }
    }
    for (k, name) in [(TMAX, "TMAX"), (TMIN, "TMIN")] {
        let possible = plausibility::MIN_TEMP_C..=plausibility::MAX_TEMP_C;
        if let Some(t) = v(k).filter(|t| t.abs() > MAX_ABS_TEMP_C && possible.contains(t)) {
            out.push((
                name,
                format!("{name} {t} °C is beyond ±{MAX_ABS_TEMP_C} °C"),
            ));
        }
    }
    out
}

/// Records in a row with identical required values that make a [`DefectKind::RepeatedRecord`].
pub const REPEAT_MIN_DAYS: usize = 5;

/// Runs of at least [`REPEAT_MIN_DAYS`] identical records, located at the run's first line.
fn repeats(raw: &RawWeatherFile) -> Vec<Defect> {
    let key = |r: &crate::wth::RawRecord| r.values[..REQUIRED_FIELDS].to_vec();
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=raw.records.len() {
        let same = i < raw.records.len() && key(&raw.records[i]) == key(&raw.records[start]);
        if same {
            continue;
        }
        let days = i - start;
        if days >= REPEAT_MIN_DAYS {
            out.push(Defect {
                at: Location::new(&raw.file, raw.records[start].line),
                kind: DefectKind::RepeatedRecord {
                    first: raw.records[start].date,
                    last: raw.records[i - 1].date,
                    days,
                },
            });
        }
        start = i;
    }
    out
}

/// Days of year on which two series of different years have identical records
/// (SRAD TMAX TMIN RAIN), as runs `(first_doy, last_doy)` of at least `min_days`: a sign that
/// one year was filled with another's data (IUAF9101.WTH repeats DOY 1-92 of IUAF9001.WTH).
pub fn copied_runs(a: &WeatherSeries, b: &WeatherSeries, min_days: usize) -> Vec<(u16, u16)> {
    let same = |doy: u16| {
        let (Some(da), Some(db)) = (day_of(a, doy), day_of(b, doy)) else {
            return false;
        };
        (da.srad_mj_m2, da.tmax_c, da.tmin_c, da.rain_mm)
            == (db.srad_mj_m2, db.tmax_c, db.tmin_c, db.rain_mm)
    };
    let mut out = Vec::new();
    let mut run: Option<u16> = None;
    for doy in 1..=367u16 {
        match (same(doy), run) {
            (true, None) => run = Some(doy),
            (false, Some(start)) => {
                if (doy - start) as usize >= min_days {
                    out.push((start, doy - 1));
                }
                run = None;
            }
            _ => {}
        }
    }
    out
}

/// The record of day-of-year `doy` in the first year of `s`.
fn day_of(s: &WeatherSeries, doy: u16) -> Option<&crate::DailyWeather> {
    Date::new(s.first_date().year, doy).and_then(|d| s.get(d))
}

/// Start after January 1 / end before December 31.
fn coverage(raw: &RawWeatherFile) -> Vec<Defect> {
    let mut out = Vec::new();
    let first = raw.records.iter().min_by_key(|r| r.date);
    let last = raw.records.iter().max_by_key(|r| r.date);
    if let Some(r) = first.filter(|r| r.date.doy != 1) {
        out.push(Defect {
            at: Location::new(&raw.file, r.line),
            kind: DefectKind::StartsAfterJan1 { first: r.date },
        });
    }
    if let Some(r) = last.filter(|r| r.date.succ().doy != 1) {
        out.push(Defect {
            at: Location::new(&raw.file, r.line),
            kind: DefectKind::EndsBeforeDec31 { last: r.date },
        });
    }
    out
}
