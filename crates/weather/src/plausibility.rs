//! Physical bounds of daily weather: values no station can observe are refused wherever weather
//! enters (a `.WTH` file, a generated or a perturbed series). The bounds and their sources are
//! listed in `docs/plausibility.md`.
//!
//! | field | refused when | source |
//! |---|---|---|
//! | SRAD | < 0 or > [`MAX_SRAD_MJ_M2`] | DSSAT-CSM `DailyWeatherCheck` (IPWTH_alt.for) refuses SRAD < 0; the top-of-atmosphere maximum is about 48 MJ/m2/day (FAO-56 eq. 21, poles at the solstice), a clear sky passes at most about 0.8 of it |
//! | TMAX, TMIN | outside [`MIN_TEMP_C`]..=[`MAX_TEMP_C`] | air-temperature records: -89.2 °C (Vostok) and 56.7 °C (Death Valley) |
//! | RAIN | < 0 or > [`MAX_RAIN_MM`] | DSSAT refuses RAIN < 0 (error 3); the 24-hour world record is 1825 mm (Foc-Foc, Réunion, 1966) |
//! | RAIN, any [`RAIN_WINDOW_DAYS`] days | total > [`MAX_RAIN_WINDOW_MM`] | the one-month world record is 9300 mm (Cherrapunji, July 1861) |
//! | DEWP | outside the temperature bounds | as TMAX, TMIN |
//! | WIND | < 0 or > [`MAX_WIND_KM_D`] | a day-long mean of 50 m/s, beyond any measured daily wind run |
//! | PAR | < 0 or > [`MAX_PAR_MOL_M2`] | 2.3 mol per MJ of [`MAX_SRAD_MJ_M2`] |
//! | RHUM | outside 0..=100 % | definition |
//!
//! TMIN above TMAX is what DSSAT refuses on a day it simulates (error 6); it is checked for the
//! days a simulation uses ([`check_tmin_below_tmax`]), because real files carry it on days no
//! season reaches (IUAF8501.WTH on 1 March). Values between these bounds that are still odd
//! (beyond ±50 °C, more than 35 °C in a day) are reported by [`crate::defects`], not refused.

use crate::{DailyWeather, Date, WeatherSeries};

/// Largest daily solar radiation at the ground, MJ/m2/day.
pub const MAX_SRAD_MJ_M2: f64 = 45.0;
/// Lowest air temperature accepted, °C.
pub const MIN_TEMP_C: f64 = -90.0;
/// Highest air temperature accepted, °C: above the 56.7 °C record by more than the errors of
/// real station files that DSSAT runs as written (IUAF9701.WTH has TMAX 66.3 on 2 September).
pub const MAX_TEMP_C: f64 = 70.0;
/// Largest daily rain, mm.
pub const MAX_RAIN_MM: f64 = 2000.0;
/// Length of the running window of [`MAX_RAIN_WINDOW_MM`], days.
pub const RAIN_WINDOW_DAYS: usize = 31;
/// Largest rain over [`RAIN_WINDOW_DAYS`] consecutive days, mm.
pub const MAX_RAIN_WINDOW_MM: f64 = 10_000.0;
/// Largest daily wind run, km/day (50 m/s all day).
pub const MAX_WIND_KM_D: f64 = 4320.0;
/// Largest daily photosynthetically active radiation, mol/m2/day.
pub const MAX_PAR_MOL_M2: f64 = 2.3 * MAX_SRAD_MJ_M2;
/// DSSAT raises a daily SRAD below this to it, with a warning (DailyWeatherCheck).
pub const DSSAT_MIN_SRAD_MJ_M2: f64 = 0.1;

/// The accepted range of each daily field, in the order of [`crate::wth::DAILY_FIELDS`].
pub const FIELD_RANGES: [(f64, f64, &str); 8] = [
    (0.0, MAX_SRAD_MJ_M2, "MJ/m2/day"),
    (MIN_TEMP_C, MAX_TEMP_C, "°C"),
    (MIN_TEMP_C, MAX_TEMP_C, "°C"),
    (0.0, MAX_RAIN_MM, "mm/day"),
    (MIN_TEMP_C, MAX_TEMP_C, "°C"),
    (0.0, MAX_WIND_KM_D, "km/day"),
    (0.0, MAX_PAR_MOL_M2, "mol/m2/day"),
    (0.0, 100.0, "%"),
];

/// Why a value of field `k` (of [`crate::wth::DAILY_FIELDS`]) is impossible, if it is.
pub fn field_violation(k: usize, value: f64) -> Option<String> {
    let (lo, hi, unit) = FIELD_RANGES[k];
    let name = crate::wth::DAILY_FIELDS[k];
    (!(lo..=hi).contains(&value)).then(|| {
        format!(
            "{name} {} {unit} is outside the physical range {lo}..={hi} {unit}",
            short_number(value)
        )
    })
}

/// `value` as written for a person: `1e300` rather than its 301 digits.
pub fn short_number(value: f64) -> String {
    if value != 0.0 && !(1e-3..1e6).contains(&value.abs()) {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}

/// A day of a series with an impossible value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("weather on {}: {message}", crate::defects::describe_day(*date))]
pub struct ImplausibleDay {
    pub date: Date,
    pub field: &'static str,
    pub message: String,
}

/// The values of a day, in the order of [`crate::wth::DAILY_FIELDS`].
fn day_values(d: &DailyWeather) -> [Option<f64>; 8] {
    [
        Some(d.srad_mj_m2),
        Some(d.tmax_c),
        Some(d.tmin_c),
        Some(d.rain_mm),
        d.dewp_c,
        d.wind_km_d,
        d.par_mol_m2,
        d.rhum_pct,
    ]
}

/// Every value of `series` within [`FIELD_RANGES`] and the rain of every
/// [`RAIN_WINDOW_DAYS`] days within [`MAX_RAIN_WINDOW_MM`]: for series that were generated or
/// perturbed rather than read.
pub fn check_series(series: &WeatherSeries) -> Result<(), ImplausibleDay> {
    for d in series.days() {
        for (k, v) in day_values(d).iter().enumerate() {
            if let Some(message) = v.and_then(|v| field_violation(k, v)) {
                return Err(ImplausibleDay {
                    date: d.date,
                    field: crate::wth::DAILY_FIELDS[k],
                    message,
                });
            }
        }
    }
    let days: Vec<(Date, f64)> = series.days().iter().map(|d| (d.date, d.rain_mm)).collect();
    match rain_window_excess(&days) {
        Some((date, message)) => Err(ImplausibleDay {
            date,
            field: "RAIN",
            message,
        }),
        None => Ok(()),
    }
}

/// The last day of the first run of [`RAIN_WINDOW_DAYS`] days (by date, `days` sorted by date)
/// whose rain exceeds [`MAX_RAIN_WINDOW_MM`], with what is wrong.
pub fn rain_window_excess(days: &[(Date, f64)]) -> Option<(Date, String)> {
    let mut start = 0;
    let mut total_mm = 0.0;
    for (end, &(date, rain_mm)) in days.iter().enumerate() {
        total_mm += rain_mm;
        while days[start].0.days_until(date) >= RAIN_WINDOW_DAYS as i64 {
            total_mm -= days[start].1;
            start += 1;
        }
        if total_mm > MAX_RAIN_WINDOW_MM {
            let first = days[start].0;
            return Some((
                days[end].0,
                format!(
                    "{} mm of rain from {first} to {date}, more than \
                     {MAX_RAIN_WINDOW_MM} mm in {RAIN_WINDOW_DAYS} days (world record: 9300 mm \
                     in a month)",
                    short_number(total_mm.round())
                ),
            ));
        }
    }
    None
}

/// DSSAT's error 6 (DailyWeatherCheck, IPWTH_alt.for) on the days from `from` to the end of
/// `series`: a day whose TMIN is above its TMAX stops the run.
pub fn check_tmin_below_tmax(series: &WeatherSeries, from: Date) -> Result<(), ImplausibleDay> {
    let skip = series.first_date().days_until(from).max(0) as usize;
    match series
        .days()
        .iter()
        .skip(skip)
        .find(|d| d.tmin_c > d.tmax_c)
    {
        Some(d) => Err(ImplausibleDay {
            date: d.date,
            field: "TMIN",
            message: format!(
                "TMIN {} °C is above TMAX {} °C (DSSAT stops a run on such a day)",
                d.tmin_c, d.tmax_c
            ),
        }),
        None => Ok(()),
    }
}
