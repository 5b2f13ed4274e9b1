//! Explicit, reported repair of defective `.WTH` records ([`crate::wth::MissingPolicy::Fill`]).
//!
//! Rules, applied in this order; each change is one [`Repair`] in the returned list:
//! 1. **Duplicate day**: the first record of the day is kept (as DSSAT does), later ones are
//!    dropped ([`RepairAction::DroppedDuplicate`]).
//! 2. **Day out of order**: the record is moved to its place in the calendar
//!    ([`RepairAction::Reordered`]).
//! 3. **Gap**: each absent day is inserted ([`RepairAction::InsertedDay`]) with all its
//!    values missing, then filled by rule 4.
//! 4. **Missing value** (`-99` or blank) of SRAD, TMAX or TMIN: linear interpolation in time
//!    between the nearest earlier and later days that have the value; before the first or
//!    after the last such day, the nearest value is repeated ([`RepairAction::FilledValue`],
//!    with the method). Missing **RAIN** is set to 0 mm ([`FillMethod::Zero`]): rain cannot be
//!    interpolated, and 0 is what a dry day reads; it is reported like any other fill.
//!    Optional fields (DEWP WIND PAR RHUM) that are missing stay `None` and are not repairs.
//! 5. **SRAD below 0.1 MJ/m2** is raised to 0.1, as DSSAT-CSM's `DailyWeatherCheck`
//!    (IPWTH_alt.for) does with a warning ([`FillMethod::DssatMinimum`]). This rule applies
//!    under either [`crate::wth::MissingPolicy`], since DSSAT applies it to every file.
//!
//! Nothing is repaired silently: what cannot be repaired (a required column with no value at
//! all) is an error.

use crate::wth::{RawRecord, RawValue, RawWeatherFile, DAILY_FIELDS, RAIN, REQUIRED_FIELDS, SRAD};
use crate::{DailyWeather, Date, WeatherSeries};
use dssat_format::{FormatError, Location};
use std::fmt;

/// One change made to the file's records.
#[derive(Debug, Clone, PartialEq)]
pub struct Repair {
    /// The line concerned (for an inserted day: the record after the gap).
    pub at: Location,
    pub date: Date,
    pub action: RepairAction,
}

/// How a value was filled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FillMethod {
    /// Linear interpolation between the nearest days before and after that have the value.
    Interpolated,
    /// Copied from the nearest day that has the value (at the start or end of the series).
    Nearest,
    /// Set to 0 (rain).
    Zero,
    /// Raised to DSSAT's smallest SRAD ([`crate::plausibility::DSSAT_MIN_SRAD_MJ_M2`]).
    DssatMinimum,
}

/// What was done.
#[derive(Debug, Clone, PartialEq)]
pub enum RepairAction {
    DroppedDuplicate {
        kept_line: usize,
    },
    Reordered,
    InsertedDay,
    FilledValue {
        field: &'static str,
        value: f64,
        method: FillMethod,
    },
}

impl fmt::Display for Repair {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let day = crate::defects::describe_day(self.date);
        match &self.action {
            RepairAction::DroppedDuplicate { kept_line } => write!(
                f,
                "{}: dropped duplicate record of {day} (kept line {kept_line})",
                self.at
            ),
            RepairAction::Reordered => write!(f, "{}: moved {day} to its place", self.at),
            RepairAction::InsertedDay => {
                write!(
                    f,
                    "{}: inserted absent day {day} (values filled below)",
                    self.at
                )
            }
            RepairAction::FilledValue {
                field,
                value,
                method,
            } => {
                let how = match method {
                    FillMethod::Interpolated => "interpolated between neighbouring days",
                    FillMethod::Nearest => "copied from the nearest day with a value",
                    FillMethod::Zero => "set to 0 (missing rain)",
                    FillMethod::DssatMinimum => "raised to DSSAT's minimum SRAD (was below it)",
                };
                write!(f, "{}: {field} on {day} = {value:.2}, {how}", self.at)
            }
        }
    }
}

/// A record placed on the calendar, with the line it comes from.
struct Slot {
    date: Date,
    line: usize,
    values: [RawValue; 8],
}

/// Build the series from a scanned file, repairing defects; returns the repairs made
/// (none when the file has no defect that blocks reading).
pub fn repair(raw: &RawWeatherFile) -> Result<(WeatherSeries, Vec<Repair>), FormatError> {
    let mut repairs = Vec::new();
    let kept = dedupe_and_order(raw, &mut repairs);
    let mut slots = fill_gaps(raw, kept, &mut repairs);
    for k in 0..REQUIRED_FIELDS {
        fill_field(raw, &mut slots, k, &mut repairs)?;
    }
    raise_low_srad(raw, &mut slots, &mut repairs);
    let days = slots
        .iter()
        .map(|s| {
            let v = |k: usize| s.values[k].value();
            DailyWeather {
                date: s.date,
                srad_mj_m2: v(0).unwrap_or_default(),
                tmax_c: v(1).unwrap_or_default(),
                tmin_c: v(2).unwrap_or_default(),
                rain_mm: v(3).unwrap_or_default(),
                dewp_c: v(4),
                wind_km_d: v(5),
                par_mol_m2: v(6),
                rhum_pct: v(7),
            }
        })
        .collect();
    let series =
        WeatherSeries::new(raw.site.clone(), days).map_err(|e| FormatError::Structure {
            at: Location::new(&raw.file, 0),
            message: e.to_string(),
        })?;
    Ok((series, repairs))
}

/// Rules 1 and 2: keep the first record of each day, in calendar order.
fn dedupe_and_order<'a>(raw: &'a RawWeatherFile, repairs: &mut Vec<Repair>) -> Vec<&'a RawRecord> {
    let at = |line| Location::new(&raw.file, line);
    let mut kept: Vec<&RawRecord> = Vec::with_capacity(raw.records.len());
    let mut first_line: std::collections::HashMap<Date, usize> = Default::default();
    let mut latest: Option<Date> = None;
    for r in &raw.records {
        if let Some(&kept_line) = first_line.get(&r.date) {
            repairs.push(Repair {
                at: at(r.line),
                date: r.date,
                action: RepairAction::DroppedDuplicate { kept_line },
            });
            continue;
        }
        first_line.insert(r.date, r.line);
        if latest.is_some_and(|l| r.date < l) {
            repairs.push(Repair {
                at: at(r.line),
                date: r.date,
                action: RepairAction::Reordered,
            });
        } else {
            latest = Some(r.date);
        }
        kept.push(r);
    }
    kept.sort_by_key(|r| r.date);
    kept
}

/// Rule 3: one slot per calendar day from the first to the last record.
fn fill_gaps(raw: &RawWeatherFile, kept: Vec<&RawRecord>, repairs: &mut Vec<Repair>) -> Vec<Slot> {
    let mut slots: Vec<Slot> = Vec::with_capacity(kept.len());
    for r in kept {
        if let Some(prev) = slots.last() {
            let mut d = prev.date.succ();
            while d < r.date {
                repairs.push(Repair {
                    at: Location::new(&raw.file, r.line),
                    date: d,
                    action: RepairAction::InsertedDay,
                });
                slots.push(Slot {
                    date: d,
                    line: r.line,
                    values: [RawValue::Blank; 8],
                });
                d = d.succ();
            }
        }
        slots.push(Slot {
            date: r.date,
            line: r.line,
            values: r.values,
        });
    }
    slots
}

/// Rule 4 for field `k`.
fn fill_field(
    raw: &RawWeatherFile,
    slots: &mut [Slot],
    k: usize,
    repairs: &mut Vec<Repair>,
) -> Result<(), FormatError> {
    let known: Vec<(usize, f64)> = slots
        .iter()
        .enumerate()
        .filter_map(|(i, s)| s.values[k].value().map(|v| (i, v)))
        .collect();
    if known.is_empty() && k != RAIN {
        return Err(FormatError::Invalid {
            at: Location::new(&raw.file, slots[0].line),
            field: DAILY_FIELDS[k].into(),
            message: "no day has a value: nothing to fill the missing values from".into(),
        });
    }
    let mut next = 0; // index into `known` of the first known slot at or after i
    for (i, slot) in slots.iter_mut().enumerate() {
        while next < known.len() && known[next].0 < i {
            next += 1;
        }
        if slot.values[k].value().is_some() {
            continue;
        }
        let (value, method) = if k == RAIN {
            (0.0, FillMethod::Zero)
        } else {
            let before = next.checked_sub(1).map(|j| known[j]);
            let after = known.get(next).copied();
            match (before, after) {
                (Some((i0, v0)), Some((i1, v1))) => {
                    let t = (i - i0) as f64 / (i1 - i0) as f64;
                    (v0 + t * (v1 - v0), FillMethod::Interpolated)
                }
                (Some((_, v)), None) | (None, Some((_, v))) => (v, FillMethod::Nearest),
                // `known` is not empty here, so one neighbour exists.
                (None, None) => continue,
            }
        };
        slot.values[k] = RawValue::Value(value);
        repairs.push(Repair {
            at: Location::new(&raw.file, slot.line),
            date: slot.date,
            action: RepairAction::FilledValue {
                field: DAILY_FIELDS[k],
                value,
                method,
            },
        });
    }
    Ok(())
}

/// Rule 5: SRAD below DSSAT's minimum is raised to it.
fn raise_low_srad(raw: &RawWeatherFile, slots: &mut [Slot], repairs: &mut Vec<Repair>) {
    let min = crate::plausibility::DSSAT_MIN_SRAD_MJ_M2;
    for slot in slots.iter_mut() {
        if slot.values[SRAD].value().is_some_and(|v| v < min) {
            slot.values[SRAD] = RawValue::Value(min);
            repairs.push(Repair {
                at: Location::new(&raw.file, slot.line),
                date: slot.date,
                action: RepairAction::FilledValue {
                    field: DAILY_FIELDS[SRAD],
                    value: min,
                    method: FillMethod::DssatMinimum,
                },
            });
        }
    }
}
