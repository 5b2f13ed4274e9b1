//! The parameters of the WGEN generator (Richardson 1981; Richardson & Wright 1984), as they
//! are fitted, stored (TOML) and read back.

use super::fourier::{DayBasis, SeasonalCurve};
use super::matrix3::{cholesky, Mat3};
use crate::date::{days_in_month, Date};
use crate::plausibility::short_number;
use crate::Site;
use serde::{Deserialize, Serialize};

/// Rain occurrence and amount of one calendar month.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MonthRain {
    /// Calendar month, 1-12.
    pub month: u8,
    /// P(wet today | wet yesterday), first-order two-state Markov chain.
    pub p_wet_after_wet: f64,
    /// P(wet today | dry yesterday).
    pub p_wet_after_dry: f64,
    /// Shape (alpha) of the gamma distribution of wet-day amounts.
    pub gamma_shape: f64,
    /// Scale (beta, mm) of the gamma distribution; mean wet-day rain = shape * scale.
    pub gamma_scale_mm: f64,
}

impl MonthRain {
    /// Long-run fraction of wet days of the Markov chain: P(W|D) / (1 - P(W|W) + P(W|D)).
    pub fn wet_fraction(&self) -> f64 {
        let denom = 1.0 - self.p_wet_after_wet + self.p_wet_after_dry;
        if denom <= 0.0 {
            1.0
        } else {
            self.p_wet_after_dry / denom
        }
    }

    /// Mean rain of a wet day, mm.
    pub fn mean_wet_day_mm(&self) -> f64 {
        self.gamma_shape * self.gamma_scale_mm
    }
}

/// Seasonal mean and standard deviation of one variable, on dry and on wet days.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConditionedCurves {
    pub mean_dry: SeasonalCurve,
    pub mean_wet: SeasonalCurve,
    pub sd_dry: SeasonalCurve,
    pub sd_wet: SeasonalCurve,
}

impl ConditionedCurves {
    /// Mean on day `doy` of `year`, for a wet or a dry day.
    pub fn mean(&self, year: i32, doy: u16, wet: bool) -> f64 {
        if wet {
            self.mean_wet.at(year, doy)
        } else {
            self.mean_dry.at(year, doy)
        }
    }

    /// Standard deviation on day `doy`, never below `floor`.
    pub fn sd(&self, year: i32, doy: u16, wet: bool, floor: f64) -> f64 {
        let sd = if wet {
            self.sd_wet.at(year, doy)
        } else {
            self.sd_dry.at(year, doy)
        };
        sd.max(floor)
    }

    /// [`ConditionedCurves::mean`] on the day of `basis`.
    pub fn mean_on(&self, basis: &DayBasis, wet: bool) -> f64 {
        if wet {
            self.mean_wet.at_basis(basis)
        } else {
            self.mean_dry.at_basis(basis)
        }
    }

    /// [`ConditionedCurves::sd`] on the day of `basis`.
    pub fn sd_on(&self, basis: &DayBasis, wet: bool, floor: f64) -> f64 {
        let sd = if wet {
            self.sd_wet.at_basis(basis)
        } else {
            self.sd_dry.at_basis(basis)
        };
        sd.max(floor)
    }

    /// Most harmonics of the four curves.
    pub fn max_harmonics(&self) -> usize {
        self.curves()
            .iter()
            .map(|(_, c)| c.harmonics())
            .max()
            .unwrap_or(0)
    }

    fn curves(&self) -> [(&'static str, &SeasonalCurve); 4] {
        [
            ("mean_dry", &self.mean_dry),
            ("mean_wet", &self.mean_wet),
            ("sd_dry", &self.sd_dry),
            ("sd_wet", &self.sd_wet),
        ]
    }
}

/// Lag-1 multivariate model of the standardized residuals of (Tmax, Tmin, Srad)
/// (Matalas 1967): `chi_t = A chi_{t-1} + B eps_t`, eps independent standard normal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResidualModel {
    /// Lag-0 correlation matrix M0 of (Tmax, Tmin, Srad) residuals.
    pub lag0: Mat3,
    /// Lag-1 correlation matrix M1: `M1[i][j] = corr(chi_i(t), chi_j(t-1))`.
    pub lag1: Mat3,
    /// A = M1 M0^-1.
    pub a: Mat3,
    /// B, lower triangular, with B B^T = M0 - A M1^T.
    pub b: Mat3,
}

/// Everything WGEN needs to generate daily weather at one site.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WgenParams {
    /// What the parameters were fitted to.
    pub description: String,
    /// Calendar years of the series the parameters come from.
    pub years_fitted: Vec<i32>,
    /// A day is wet when its rain is at least this (mm); generated wet days get at least this.
    pub wet_threshold_mm: f64,
    /// Generated radiation is kept within these fractions of extraterrestrial radiation.
    pub srad_min_fraction: f64,
    pub srad_max_fraction: f64,
    /// Rain of each month, January first.
    pub months: Vec<MonthRain>,
    /// Tmax, °C: mean differs on wet and dry days.
    pub tmax_c: ConditionedCurves,
    /// Tmin, °C: fitted on all days (dry and wet curves are equal).
    pub tmin_c: ConditionedCurves,
    /// Solar radiation, MJ/m2/day: mean and sd differ on wet and dry days.
    pub srad_mj_m2: ConditionedCurves,
    /// Day-to-day and cross correlation of the three residuals.
    pub residuals: ResidualModel,
    /// The station the parameters were fitted at (that of the first series), if known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub site: Option<Site>,
}

/// Parameters that cannot drive the generator, naming the offending field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamsError {
    #[error("cannot read WGEN parameters: {0}")]
    Toml(String),
    #[error("WGEN parameters: {field}: {message}")]
    Invalid { field: String, message: String },
}

fn invalid(field: impl Into<String>, message: impl Into<String>) -> ParamsError {
    ParamsError::Invalid {
        field: field.into(),
        message: message.into(),
    }
}

/// Largest gamma shape accepted (fitted wet-day amounts have shapes near 1).
pub const MAX_GAMMA_SHAPE: f64 = 20.0;
/// Largest gamma scale accepted, mm.
pub const MAX_GAMMA_SCALE_MM: f64 = 1000.0;
/// Largest mean wet-day rain accepted, mm: the wettest month measured (9300 mm in July 1861 at
/// Cherrapunji) averages 300 mm a day.
pub const MAX_MEAN_WET_DAY_MM: f64 = 300.0;
/// Largest wet-day threshold accepted, mm.
pub const MAX_WET_THRESHOLD_MM: f64 = 25.0;
/// Largest day-to-day standard deviation of a temperature accepted, °C.
pub const MAX_TEMP_SD_C: f64 = 30.0;

/// The seasonal curves of `var` stay, on every day of the year, within the physical bounds
/// ([`crate::plausibility`]): means within the temperature (or 0..=SRAD) range, standard
/// deviations at most [`MAX_TEMP_SD_C`] (or the SRAD maximum).
fn check_curve_ranges(var: &str, curves: &ConditionedCurves) -> Result<(), ParamsError> {
    use crate::plausibility::{MAX_SRAD_MJ_M2, MAX_TEMP_C, MIN_TEMP_C};
    let (mean_range, sd_max, unit) = if var == "srad_mj_m2" {
        (0.0..=MAX_SRAD_MJ_M2, MAX_SRAD_MJ_M2, "MJ/m2/day")
    } else {
        (MIN_TEMP_C..=MAX_TEMP_C, MAX_TEMP_SD_C, "°C")
    };
    for (name, c) in curves.curves() {
        let (lo, hi) = if name.starts_with("mean") {
            (*mean_range.start(), *mean_range.end())
        } else {
            (f64::NEG_INFINITY, sd_max)
        };
        // 2004 is a leap year: its days cover every phase of the curve
        if let Some((doy, v)) = (1..=366u16)
            .map(|doy| (doy, c.at(2004, doy)))
            .find(|(_, v)| !(lo..=hi).contains(v))
        {
            return Err(invalid(
                format!("{var}.{name}"),
                format!(
                    "the curve is {v:.4} {unit} on day {doy}, outside {}",
                    if lo.is_finite() {
                        format!("{lo}..={hi} {unit}")
                    } else {
                        format!("at most {hi} {unit}")
                    }
                ),
            ));
        }
    }
    Ok(())
}

/// The embedded Ames table: fitted by our own `fit` (see the header of `ames.toml` for the
/// exact command and files).
const AMES_TOML: &str = include_str!("ames.toml");

impl WgenParams {
    /// WGEN parameters of Ames, Iowa (IUAF), fitted to the whole years of the shared DSSAT
    /// weather files 1980-1999 that can be fitted (the header of `wgen/ames.toml` lists them).
    /// Parsed once per process, then cloned.
    pub fn ames() -> WgenParams {
        static AMES: std::sync::OnceLock<WgenParams> = std::sync::OnceLock::new();
        AMES.get_or_init(|| {
            WgenParams::from_toml(AMES_TOML).expect("the embedded ames.toml is valid (tested)")
        })
        .clone()
    }

    /// Read parameters from TOML text and check them.
    pub fn from_toml(text: &str) -> Result<WgenParams, ParamsError> {
        let p: WgenParams = toml::from_str(text).map_err(|e| ParamsError::Toml(e.to_string()))?;
        p.validate()?;
        Ok(p)
    }

    /// The parameters as TOML (floats written with full precision, so they read back exactly).
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("WgenParams always serializes")
    }

    /// Rain parameters of the month of `date`.
    pub fn month_rain(&self, date: Date) -> &MonthRain {
        &self.months[date.month() as usize - 1]
    }

    /// Check that every parameter can be used and lies within its physical range:
    /// probabilities in [0, 1], gamma parameters positive and bounded (mean wet-day rain at
    /// most [`MAX_MEAN_WET_DAY_MM`]), SRAD fractions in [0, 1], seasonal curves within the
    /// bounds of [`crate::plausibility`] on every day, correlations in [-1, 1], a usable
    /// residual model and a real latitude. Errors name the field (`months[3].gamma_scale_mm`).
    pub fn validate(&self) -> Result<(), ParamsError> {
        if self.months.len() != 12 {
            return Err(invalid(
                "months",
                format!("need 12 months, found {}", self.months.len()),
            ));
        }
        for (i, m) in self.months.iter().enumerate() {
            let at = |f: &str| format!("months[{i}].{f}");
            if m.month as usize != i + 1 {
                return Err(invalid(
                    at("month"),
                    format!("expected {}, found {}", i + 1, m.month),
                ));
            }
            for (name, p) in [
                ("p_wet_after_wet", m.p_wet_after_wet),
                ("p_wet_after_dry", m.p_wet_after_dry),
            ] {
                if !(0.0..=1.0).contains(&p) {
                    return Err(invalid(
                        at(name),
                        format!("{} is not a probability in [0, 1]", short_number(p)),
                    ));
                }
            }
            for (name, v, max) in [
                ("gamma_shape", m.gamma_shape, MAX_GAMMA_SHAPE),
                ("gamma_scale_mm", m.gamma_scale_mm, MAX_GAMMA_SCALE_MM),
            ] {
                if !v.is_finite() || v <= 0.0 || v > max {
                    return Err(invalid(
                        at(name),
                        format!(
                            "{} must be a positive number of at most {max}",
                            short_number(v)
                        ),
                    ));
                }
            }
            if m.mean_wet_day_mm() > MAX_MEAN_WET_DAY_MM {
                return Err(invalid(
                    at("gamma_scale_mm"),
                    format!(
                        "mean wet-day rain gamma_shape x gamma_scale_mm = {} mm is more than \
                         {MAX_MEAN_WET_DAY_MM} mm",
                        m.mean_wet_day_mm()
                    ),
                ));
            }
        }
        for (name, v, max) in [
            (
                "wet_threshold_mm",
                self.wet_threshold_mm,
                MAX_WET_THRESHOLD_MM,
            ),
            ("srad_min_fraction", self.srad_min_fraction, 1.0),
            ("srad_max_fraction", self.srad_max_fraction, 1.0),
        ] {
            if !v.is_finite() || !(0.0..=max).contains(&v) {
                return Err(invalid(
                    name,
                    format!("{} must be a number in [0, {max}]", short_number(v)),
                ));
            }
        }
        if self.srad_max_fraction <= self.srad_min_fraction {
            return Err(invalid(
                "srad_max_fraction",
                "must be greater than srad_min_fraction",
            ));
        }
        for (var, curves) in [
            ("tmax_c", &self.tmax_c),
            ("tmin_c", &self.tmin_c),
            ("srad_mj_m2", &self.srad_mj_m2),
        ] {
            for (name, c) in curves.curves() {
                let n = c.coefficients.len();
                if n == 0 || n % 2 == 0 {
                    return Err(invalid(
                        format!("{var}.{name}"),
                        format!("needs 1 + 2 x harmonics coefficients, found {n}"),
                    ));
                }
                if c.coefficients.iter().any(|v| !v.is_finite()) {
                    return Err(invalid(
                        format!("{var}.{name}"),
                        "coefficients must be finite",
                    ));
                }
            }
            check_curve_ranges(var, curves)?;
        }
        let r = &self.residuals;
        for (name, m) in [
            ("lag0", &r.lag0),
            ("lag1", &r.lag1),
            ("a", &r.a),
            ("b", &r.b),
        ] {
            if m.iter().flatten().any(|v| !v.is_finite()) {
                return Err(invalid(
                    format!("residuals.{name}"),
                    "entries must be finite",
                ));
            }
        }
        for (name, m) in [("lag0", &r.lag0), ("lag1", &r.lag1)] {
            // correlations (1.0000000000000002 is a fitted diagonal)
            if let Some(v) = m.iter().flatten().find(|v| v.abs() > 1.0 + 1e-9) {
                return Err(invalid(
                    format!("residuals.{name}"),
                    format!("{} is not a correlation in [-1, 1]", short_number(*v)),
                ));
            }
        }
        if let Some(site) = &self.site {
            if !(-90.0..=90.0).contains(&site.lat_deg) {
                return Err(invalid(
                    "site.lat_deg",
                    format!("{} is not a latitude in [-90, 90]", site.lat_deg),
                ));
            }
        }
        if cholesky(&r.lag0).is_none() {
            return Err(invalid(
                "residuals.lag0",
                "is not a positive definite correlation matrix",
            ));
        }
        Ok(())
    }

    /// Long-run monthly mean of (Tmax + Tmin) / 2 in `year`, °C, wet and dry days weighted by the
    /// Markov chain's wet fraction.
    pub fn monthly_mean_temperature_c(&self, year: i32) -> [f64; 12] {
        let mut out = [0.0; 12];
        let mut doy = 1u16;
        for (m, slot) in out.iter_mut().enumerate() {
            let wet = self.months[m].wet_fraction();
            let n = days_in_month(year, m as u8 + 1);
            let mut sum = 0.0;
            for d in doy..doy + n {
                let tmax = wet * self.tmax_c.mean(year, d, true)
                    + (1.0 - wet) * self.tmax_c.mean(year, d, false);
                let tmin = wet * self.tmin_c.mean(year, d, true)
                    + (1.0 - wet) * self.tmin_c.mean(year, d, false);
                sum += 0.5 * (tmax + tmin);
            }
            *slot = sum / n as f64;
            doy += n;
        }
        out
    }

    /// `site` with the TAV and AMP of the generator's climate ([`Self::tav_amp_c`]), as every
    /// generated series carries it (so a soil-temperature model sees the climate it is given).
    pub fn climate_site(&self, site: &Site) -> Site {
        let (tav, amp) = self.tav_amp_c();
        Site {
            tav_c: Some(tav),
            amp_c: Some(amp),
            ..site.clone()
        }
    }

    /// DSSAT's TAV (annual mean temperature) and AMP (half the range of monthly means), °C,
    /// of the generator's climate.
    pub fn tav_amp_c(&self) -> (f64, f64) {
        let monthly = self.monthly_mean_temperature_c(2001);
        let tav = monthly.iter().sum::<f64>() / 12.0;
        let hi = monthly.iter().copied().fold(f64::MIN, f64::max);
        let lo = monthly.iter().copied().fold(f64::MAX, f64::min);
        (tav, 0.5 * (hi - lo))
    }
}
