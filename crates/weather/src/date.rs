//! Calendar dates as (year, day of year), the way DSSAT counts them.

use serde::{Deserialize, Serialize};
use std::fmt;

/// A calendar day as year and 1-based day of year.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Date {
    pub year: i32,
    pub doy: u16,
}

/// Gregorian leap year rule.
pub fn is_leap(year: i32) -> bool {
    (year % 4 == 0 && year % 100 != 0) || year % 400 == 0
}

/// Number of days in `year`.
pub fn days_in_year(year: i32) -> u16 {
    if is_leap(year) {
        366
    } else {
        365
    }
}

const MONTH_DAYS: [u16; 12] = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];

/// Days in `month` (1-12) of `year`.
pub fn days_in_month(year: i32, month: u8) -> u16 {
    if month == 2 && is_leap(year) {
        29
    } else {
        MONTH_DAYS[(month - 1) as usize]
    }
}

impl Date {
    /// A date from year and day of year; `None` if the day does not exist.
    pub fn new(year: i32, doy: u16) -> Option<Date> {
        (doy >= 1 && doy <= days_in_year(year)).then_some(Date { year, doy })
    }

    /// A date from year, month (1-12) and day of month (1-31).
    pub fn from_ymd(year: i32, month: u8, day: u8) -> Option<Date> {
        if !(1..=12).contains(&month) || day == 0 || day as u16 > days_in_month(year, month) {
            return None;
        }
        let before: u16 = (1..month).map(|m| days_in_month(year, m)).sum();
        Date::new(year, before + day as u16)
    }

    /// Parse `YYYY-MM-DD`.
    pub fn parse_iso(text: &str) -> Option<Date> {
        let mut it = text.trim().splitn(3, '-');
        let y = it.next()?.parse().ok()?;
        let m = it.next()?.parse().ok()?;
        let d = it.next()?.parse().ok()?;
        Date::from_ymd(y, m, d)
    }

    /// Month (1-12) and day of month.
    pub fn month_day(self) -> (u8, u8) {
        // Days before the end of each month, common and leap years (one leap-year test per
        // call instead of one per month: the weather generator asks every simulated day).
        const fn month_ends(leap: bool) -> [u16; 12] {
            let mut ends = [0; 12];
            let mut sum = 0;
            let mut m = 0;
            while m < 12 {
                sum += MONTH_DAYS[m] + if leap && m == 1 { 1 } else { 0 };
                ends[m] = sum;
                m += 1;
            }
            ends
        }
        const ENDS: [[u16; 12]; 2] = [month_ends(false), month_ends(true)];
        let ends = &ENDS[usize::from(is_leap(self.year))];
        let m = ends.iter().position(|&end| self.doy <= end).unwrap_or(11);
        let before = if m == 0 { 0 } else { ends[m - 1] };
        (m as u8 + 1, (self.doy - before) as u8)
    }

    /// Month 1-12.
    pub fn month(self) -> u8 {
        self.month_day().0
    }

    /// The next day.
    pub fn succ(self) -> Date {
        if self.doy < days_in_year(self.year) {
            Date {
                year: self.year,
                doy: self.doy + 1,
            }
        } else {
            Date {
                year: self.year + 1,
                doy: 1,
            }
        }
    }

    /// Days from `self` to `later` (negative if `later` is earlier).
    pub fn days_until(self, later: Date) -> i64 {
        self.ordinal() - later.ordinal()
    }

    /// A day count usable for differences (days since an arbitrary epoch).
    fn ordinal(self) -> i64 {
        let y = self.year as i64 - 1;
        -(y * 365 + y / 4 - y / 100 + y / 400 + self.doy as i64)
    }

    /// This date plus `days` (may be negative).
    pub fn add_days(self, days: i64) -> Date {
        let mut d = self;
        if days >= 0 {
            for _ in 0..days {
                d = d.succ();
            }
        } else {
            for _ in 0..(-days) {
                d = if d.doy > 1 {
                    Date {
                        year: d.year,
                        doy: d.doy - 1,
                    }
                } else {
                    Date {
                        year: d.year - 1,
                        doy: days_in_year(d.year - 1),
                    }
                };
            }
        }
        d
    }

    /// DSSAT's 7-digit form YYYYDDD.
    pub fn yyyyddd(self) -> i64 {
        self.year as i64 * 1000 + self.doy as i64
    }
}

impl fmt::Display for Date {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (m, d) = self.month_day();
        write!(f, "{:04}-{:02}-{:02}", self.year, m, d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn month_day_walks_the_months_of_common_and_leap_years() {
        for year in [1999, 2000, 2024, 1900] {
            let mut date = Date::new(year, 1).unwrap();
            let (mut month, mut day) = (1u8, 1u8);
            for _ in 0..days_in_year(year) {
                assert_eq!(date.month_day(), (month, day), "{year} doy {}", date.doy);
                if u16::from(day) == days_in_month(year, month) {
                    (month, day) = (month + 1, 1);
                } else {
                    day += 1;
                }
                date = date.succ();
            }
        }
    }

    #[test]
    fn calendar_round_trips() {
        let d = Date::from_ymd(1999, 5, 27).unwrap();
        assert_eq!(d.doy, 147);
        assert_eq!(d.to_string(), "1999-05-27");
        assert_eq!(Date::parse_iso("2000-12-31").unwrap().doy, 366);
        assert!(Date::from_ymd(1999, 2, 29).is_none());
        assert_eq!(
            Date::new(1999, 365).unwrap().succ(),
            Date::new(2000, 1).unwrap()
        );
        let a = Date::new(1999, 115).unwrap();
        let b = Date::new(1999, 147).unwrap();
        assert_eq!(a.days_until(b), 32);
        assert_eq!(a.add_days(32), b);
        assert_eq!(b.add_days(-147), Date::new(1998, 365).unwrap());
    }
}
