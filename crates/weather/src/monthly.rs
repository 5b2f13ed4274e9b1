//! Monthly statistics of daily weather, pooled over one or more series (years).
//!
//! Used by `cropcrl weather summary` and by the WGEN tests, so both judge weather the same way.
//!
//! Definitions (month m = calendar month 1-12, pooled over all years given):
//! - means of TMAX, TMIN, SRAD: mean over every day of month m that has the value;
//! - `rain_total_mm`: mean over the *complete* month-years (every day of that month present
//!   with a rain value) of the month's rain total; partial months (a file starting on May 8)
//!   would bias totals and are left out of it, `complete_months` says how many were used;
//! - `wet_days`: mean number of wet days (rain >= [`WET_DAY_MM`]) per complete month-year;
//! - `wet_day_fraction`: wet days / days with a rain value, over every day of month m;
//! - `rain_per_wet_day_mm`: mean rain on the wet days of month m;
//! - `missing_values`: count of missing SRAD/TMAX/TMIN/RAIN values in month m
//!   (always 0 for a [`WeatherSeries`], which is complete; see [`monthly_stats_obs`]).

use crate::{Date, WeatherSeries};
use serde::{Deserialize, Serialize};

/// A day is wet when its rain is at least this, mm (WGEN's usual threshold).
pub const WET_DAY_MM: f64 = 0.1;

/// Statistics of one calendar month.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MonthStats {
    /// 1-12.
    pub month: u8,
    /// Days of this month with a record.
    pub days: usize,
    /// Month-years complete for rain (used for `rain_total_mm` and `wet_days`).
    pub complete_months: usize,
    pub tmax_mean_c: Option<f64>,
    pub tmin_mean_c: Option<f64>,
    pub srad_mean_mj_m2: Option<f64>,
    /// Mean monthly rain total over complete month-years, mm.
    pub rain_total_mm: Option<f64>,
    /// Mean number of wet days per complete month-year.
    pub wet_days: Option<f64>,
    /// Fraction of days with rain >= [`WET_DAY_MM`].
    pub wet_day_fraction: Option<f64>,
    /// Mean rain on a wet day, mm.
    pub rain_per_wet_day_mm: Option<f64>,
    /// Missing SRAD/TMAX/TMIN/RAIN values.
    pub missing_values: usize,
}

/// One day's observed values; `None` = missing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DayObs {
    pub date: Date,
    pub srad_mj_m2: Option<f64>,
    pub tmax_c: Option<f64>,
    pub tmin_c: Option<f64>,
    pub rain_mm: Option<f64>,
}

/// Monthly statistics of complete series (e.g. several years of one station).
pub fn monthly_stats(series: &[WeatherSeries]) -> [MonthStats; 12] {
    monthly_stats_obs(series.iter().flat_map(|s| {
        s.days().iter().map(|d| DayObs {
            date: d.date,
            srad_mj_m2: Some(d.srad_mj_m2),
            tmax_c: Some(d.tmax_c),
            tmin_c: Some(d.tmin_c),
            rain_mm: Some(d.rain_mm),
        })
    }))
}

/// Monthly statistics of a `.WTH` file as written, before any repair: `-99` and blank values
/// count as missing, a duplicate day counts once (its first record, as DSSAT reads it), absent
/// days are simply absent (they are listed by [`crate::defects`]).
pub fn monthly_stats_of_file(raw: &crate::wth::RawWeatherFile) -> [MonthStats; 12] {
    use crate::wth::{RAIN, SRAD, TMAX, TMIN};
    let mut seen = std::collections::HashSet::new();
    monthly_stats_obs(
        raw.records
            .iter()
            .filter(|r| seen.insert(r.date))
            .map(|r| DayObs {
                date: r.date,
                srad_mj_m2: r.values[SRAD].value(),
                tmax_c: r.values[TMAX].value(),
                tmin_c: r.values[TMIN].value(),
                rain_mm: r.values[RAIN].value(),
            }),
    )
}

#[derive(Default, Clone, Copy)]
struct Mean {
    sum: f64,
    n: usize,
}

impl Mean {
    fn add(&mut self, v: Option<f64>) {
        if let Some(v) = v {
            self.sum += v;
            self.n += 1;
        }
    }
    fn get(self) -> Option<f64> {
        (self.n > 0).then(|| self.sum / self.n as f64)
    }
}

/// Rain of one month-year.
#[derive(Default, Clone, Copy)]
struct MonthYear {
    days_with_rain: u16,
    total_mm: f64,
    wet_days: u16,
}

/// Monthly statistics of daily observations that may have missing values, in any order.
/// A day given twice counts twice.
pub fn monthly_stats_obs(days: impl IntoIterator<Item = DayObs>) -> [MonthStats; 12] {
    let mut tmax = [Mean::default(); 12];
    let mut tmin = [Mean::default(); 12];
    let mut srad = [Mean::default(); 12];
    let mut wet_rain = [Mean::default(); 12];
    let mut rain_days = [0usize; 12];
    let mut day_count = [0usize; 12];
    let mut missing = [0usize; 12];
    let mut month_years: std::collections::BTreeMap<(i32, u8), MonthYear> = Default::default();
    for d in days {
        let m = d.date.month();
        let i = (m - 1) as usize;
        day_count[i] += 1;
        tmax[i].add(d.tmax_c);
        tmin[i].add(d.tmin_c);
        srad[i].add(d.srad_mj_m2);
        missing[i] += [d.srad_mj_m2, d.tmax_c, d.tmin_c, d.rain_mm]
            .iter()
            .filter(|v| v.is_none())
            .count();
        let my = month_years.entry((d.date.year, m)).or_default();
        if let Some(r) = d.rain_mm {
            rain_days[i] += 1;
            my.days_with_rain += 1;
            my.total_mm += r;
            if r >= WET_DAY_MM {
                my.wet_days += 1;
                wet_rain[i].add(Some(r));
            }
        }
    }
    let mut totals = [Mean::default(); 12];
    let mut wet = [Mean::default(); 12];
    for ((year, m), my) in &month_years {
        if my.days_with_rain == crate::date::days_in_month(*year, *m) {
            let i = (*m - 1) as usize;
            totals[i].add(Some(my.total_mm));
            wet[i].add(Some(my.wet_days as f64));
        }
    }
    std::array::from_fn(|i| MonthStats {
        month: i as u8 + 1,
        days: day_count[i],
        complete_months: totals[i].n,
        tmax_mean_c: tmax[i].get(),
        tmin_mean_c: tmin[i].get(),
        srad_mean_mj_m2: srad[i].get(),
        rain_total_mm: totals[i].get(),
        wet_days: wet[i].get(),
        wet_day_fraction: (rain_days[i] > 0).then(|| wet_rain[i].n as f64 / rain_days[i] as f64),
        rain_per_wet_day_mm: wet_rain[i].get(),
        missing_values: missing[i],
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{DailyWeather, Site};

    fn series(year: i32, rain: impl Fn(u16) -> f64) -> WeatherSeries {
        let days = (1..=crate::date::days_in_year(year))
            .map(|doy| DailyWeather {
                date: Date::new(year, doy).unwrap(),
                srad_mj_m2: 10.0,
                tmax_c: doy as f64,
                tmin_c: -1.0,
                rain_mm: rain(doy),
                dewp_c: None,
                wind_km_d: None,
                par_mol_m2: None,
                rhum_pct: None,
            })
            .collect();
        WeatherSeries::new(Site::ames(), days).unwrap()
    }

    #[test]
    fn pooled_means_totals_and_wet_days() {
        // 1999: rain 2 mm every 3rd day (DOY 3, 6, ...); 2000: 0.05 mm every day (never wet).
        let a = series(1999, |d| if d % 3 == 0 { 2.0 } else { 0.0 });
        let b = series(2000, |_| 0.05);
        let m = monthly_stats(&[a, b]);
        let jan = m[0];
        assert_eq!(jan.days, 62);
        assert_eq!(jan.complete_months, 2);
        assert_eq!(jan.tmax_mean_c, Some(16.0)); // mean of 1..=31
                                                 // Jan 1999: 10 wet days (3..30), 20 mm; Jan 2000: 0 wet days, 1.55 mm.
        assert_eq!(jan.wet_days, Some(5.0));
        assert!((jan.rain_total_mm.unwrap() - (20.0 + 1.55) / 2.0).abs() < 1e-9);
        assert_eq!(jan.rain_per_wet_day_mm, Some(2.0));
        assert!((jan.wet_day_fraction.unwrap() - 10.0 / 62.0).abs() < 1e-12);
        // February: 28 + 29 days.
        assert_eq!(m[1].days, 57);
        assert_eq!(m[11].month, 12);
        assert!(m.iter().all(|s| s.missing_values == 0));
    }

    #[test]
    fn raw_file_counts_missing_and_first_of_duplicates() {
        let text = "*WEATHER: T\n@ INSI      LAT     LONG  ELEV\n  TEST   42.000   93.000   300\n@DATE  SRAD  TMAX  TMIN  RAIN\n01001   3.0   -99  -5.0   0.0\n01002   4.0   2.0  -4.0\n01002   9.0   9.0   9.0   9.0\n";
        let raw = crate::wth::scan_str(text, std::path::Path::new("T.WTH")).unwrap();
        let m = monthly_stats_of_file(&raw);
        assert_eq!(m[0].days, 2);
        assert_eq!(m[0].missing_values, 2); // TMAX -99, RAIN blank
        assert_eq!(m[0].srad_mean_mj_m2, Some(3.5));
        assert_eq!(m[0].tmax_mean_c, Some(2.0));
    }

    #[test]
    fn partial_months_are_left_out_of_totals_and_missing_counted() {
        let d = |doy, rain| DayObs {
            date: Date::new(1999, doy).unwrap(),
            srad_mj_m2: None,
            tmax_c: Some(20.0),
            tmin_c: Some(10.0),
            rain_mm: rain,
        };
        let m = monthly_stats_obs([d(1, Some(5.0)), d(2, None)]);
        assert_eq!(m[0].days, 2);
        assert_eq!(m[0].complete_months, 0);
        assert_eq!(m[0].rain_total_mm, None);
        assert_eq!(m[0].missing_values, 3); // two SRAD, one RAIN
        assert_eq!(m[0].srad_mean_mj_m2, None);
        assert_eq!(m[0].wet_day_fraction, Some(1.0));
        assert_eq!(m[5].days, 0);
        assert_eq!(m[5].tmax_mean_c, None);
    }
}
