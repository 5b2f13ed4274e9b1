//! Climate scenarios: a temperature shift and a relative rain change, written `t+2,p-35`.
//!
//! A scenario transforms either
//! - a daily series (paper Section 3.2, as DSSAT's `EMAX A dT`, `EMIN A dT`, `ERAIN M r`):
//!   dT is added to every Tmax and Tmin, every day's rain is multiplied by (1 + p/100); or
//! - the WGEN generator (paper Section 3.3): the seasonal means of Tmax and Tmin move by dT and
//!   the gamma scale of wet-day rain by the factor (1 + p/100), so monthly means and totals follow
//!   the scenario while the days stay random. Occurrence (wet-day chain), gamma shape, variances
//!   and correlations are unchanged, and generation consumes random numbers identically, so the
//!   same seed gives the same wet days and residuals under every scenario (paired comparisons).
//!
//! Solar radiation is never changed (the DSSAT reference runs use `SRAD A 0`).

use crate::wgen::WgenParams;
use crate::WeatherSeries;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Largest temperature shift accepted, °C.
pub const MAX_DTEMP_C: f64 = 20.0;
/// Largest rain increase accepted, %.
pub const MAX_RAIN_INCREASE_PCT: f64 = 300.0;

/// A climate scenario: `dtemp_c` added to Tmax and Tmin; rain changed by `rain_change_pct`
/// percent (`-35` multiplies rain by 0.65).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Scenario {
    pub dtemp_c: f64,
    pub rain_change_pct: f64,
}

/// Why a scenario text cannot be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    #[error("empty scenario: write e.g. t+2, p-35, t+2,p-35 or none")]
    Empty,
    #[error("scenario item {item:?}: expected t<sign><°C> or p<sign><percent>, e.g. t+2 or p-35")]
    UnknownItem { item: String },
    #[error("scenario item {item:?}: the sign (+ or -) is required after {kind}, e.g. {kind}+2")]
    MissingSign { item: String, kind: char },
    #[error("scenario item {item:?}: {text:?} is not a number")]
    BadNumber { item: String, text: String },
    #[error("scenario item {item:?}: {kind} is given twice (at most one t and one p)")]
    Duplicate { item: String, kind: char },
    #[error("scenario item {item:?}: {message}")]
    OutOfRange { item: String, message: String },
}

impl Scenario {
    /// No change.
    pub const NONE: Scenario = Scenario {
        dtemp_c: 0.0,
        rain_change_pct: 0.0,
    };

    /// A checked scenario (the same limits as the text form).
    pub fn new(dtemp_c: f64, rain_change_pct: f64) -> Result<Scenario, ScenarioError> {
        let s = Scenario {
            dtemp_c,
            rain_change_pct,
        };
        check_dtemp(dtemp_c, &s.to_string())?;
        check_rain(rain_change_pct, &s.to_string())?;
        Ok(s)
    }

    /// Factor applied to rain: 1 + p/100.
    pub fn rain_multiplier(&self) -> f64 {
        1.0 + self.rain_change_pct / 100.0
    }

    pub fn is_none(&self) -> bool {
        self.dtemp_c == 0.0 && self.rain_change_pct == 0.0
    }

    /// `self` followed by `next`: shifts add, rain factors multiply.
    pub fn then(&self, next: &Scenario) -> Scenario {
        Scenario {
            dtemp_c: self.dtemp_c + next.dtemp_c,
            // (1 + a)(1 + b) - 1 = a + b + ab, in percent
            rain_change_pct: self.rain_change_pct
                + next.rain_change_pct
                + self.rain_change_pct * next.rain_change_pct / 100.0,
        }
    }

    /// Paper Section 3.2: change every day of `series`. The site's TAV moves by dT too.
    /// The changed series must stay within the physical bounds
    /// ([`crate::plausibility::check_series`]): `t+20` on a TMAX of 55 °C, or `p+300` on a
    /// day of 600 mm, is an error naming the day (the series is then left changed).
    pub fn apply_to_series(
        &self,
        series: &mut WeatherSeries,
    ) -> Result<(), crate::plausibility::ImplausibleDay> {
        let m = self.rain_multiplier();
        for d in series.values_mut() {
            d.tmax_c += self.dtemp_c;
            d.tmin_c += self.dtemp_c;
            d.rain_mm *= m;
        }
        if let Some(tav) = series.site.tav_c.as_mut() {
            *tav += self.dtemp_c;
        }
        crate::plausibility::check_series(series).map_err(|e| crate::plausibility::ImplausibleDay {
            message: format!("{} after scenario {self}", e.message),
            ..e
        })
    }

    /// Paper Section 3.3: a generator whose monthly statistics follow the scenario.
    pub fn apply_to_params(&self, params: &WgenParams) -> WgenParams {
        let mut p = params.clone();
        let dt = self.dtemp_c;
        for curves in [&mut p.tmax_c, &mut p.tmin_c] {
            curves.mean_dry = curves.mean_dry.shifted(dt);
            curves.mean_wet = curves.mean_wet.shifted(dt);
        }
        let m = self.rain_multiplier();
        for month in &mut p.months {
            month.gamma_scale_mm *= m;
        }
        if !self.is_none() {
            p.description = format!("{}; scenario {self}", p.description);
        }
        p
    }
}

fn check_dtemp(dt: f64, item: &str) -> Result<(), ScenarioError> {
    if !dt.is_finite() || dt.abs() > MAX_DTEMP_C {
        return Err(ScenarioError::OutOfRange {
            item: item.into(),
            message: format!("the temperature shift must be within ±{MAX_DTEMP_C} °C"),
        });
    }
    Ok(())
}

fn check_rain(pct: f64, item: &str) -> Result<(), ScenarioError> {
    if !pct.is_finite() || pct <= -100.0 || pct > MAX_RAIN_INCREASE_PCT {
        return Err(ScenarioError::OutOfRange {
            item: item.into(),
            message: format!(
                "the rain change must be above -100 % (rain cannot fall by {}) and at most +{MAX_RAIN_INCREASE_PCT} %",
                if pct <= -100.0 { format!("{} %", -pct) } else { "that".into() }
            ),
        });
    }
    Ok(())
}

/// `+2`, `-35`, `+1.5`: an explicit sign, digits, at most one decimal point.
fn parse_signed(item: &str, kind: char, rest: &str) -> Result<f64, ScenarioError> {
    let sign = match rest.chars().next() {
        Some('+') => 1.0,
        Some('-') => -1.0,
        _ => {
            return Err(ScenarioError::MissingSign {
                item: item.into(),
                kind,
            })
        }
    };
    let digits = &rest[1..];
    let well_formed = !digits.is_empty()
        && digits.chars().all(|c| c.is_ascii_digit() || c == '.')
        && digits.chars().filter(|&c| c == '.').count() <= 1
        && digits.chars().any(|c| c.is_ascii_digit());
    let value: f64 = match digits.parse() {
        Ok(v) if well_formed => v,
        _ => {
            return Err(ScenarioError::BadNumber {
                item: item.into(),
                text: digits.into(),
            })
        }
    };
    Ok(sign * value)
}

impl FromStr for Scenario {
    type Err = ScenarioError;

    fn from_str(text: &str) -> Result<Scenario, ScenarioError> {
        let text = text.trim();
        if text.is_empty() {
            return Err(ScenarioError::Empty);
        }
        if text.eq_ignore_ascii_case("none") {
            return Ok(Scenario::NONE);
        }
        let mut dtemp: Option<f64> = None;
        let mut rain: Option<f64> = None;
        for raw in text.split(',') {
            let item = raw.trim();
            let mut chars = item.chars();
            let kind = chars.next().map(|c| c.to_ascii_lowercase());
            let (slot, kind) = match kind {
                Some('t') => (&mut dtemp, 't'),
                Some('p') => (&mut rain, 'p'),
                _ => return Err(ScenarioError::UnknownItem { item: item.into() }),
            };
            let value = parse_signed(item, kind, chars.as_str())?;
            if slot.is_some() {
                return Err(ScenarioError::Duplicate {
                    item: item.into(),
                    kind,
                });
            }
            if kind == 't' {
                check_dtemp(value, item)?;
            } else {
                check_rain(value, item)?;
            }
            *slot = Some(value);
        }
        Ok(Scenario {
            dtemp_c: dtemp.unwrap_or(0.0),
            rain_change_pct: rain.unwrap_or(0.0),
        })
    }
}

/// The compact form, `t+2,p-35`, `t+1.5`, `none`; it parses back to the same scenario.
impl fmt::Display for Scenario {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_none() {
            return write!(f, "none");
        }
        let mut parts = Vec::new();
        if self.dtemp_c != 0.0 {
            parts.push(format!(
                "t{}{}",
                if self.dtemp_c < 0.0 { '-' } else { '+' },
                self.dtemp_c.abs()
            ));
        }
        if self.rain_change_pct != 0.0 {
            parts.push(format!(
                "p{}{}",
                if self.rain_change_pct < 0.0 { '-' } else { '+' },
                self.rain_change_pct.abs()
            ));
        }
        write!(f, "{}", parts.join(","))
    }
}
