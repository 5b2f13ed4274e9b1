//! Fitting WGEN parameters to observed daily weather.
//!
//! - Rain occurrence: monthly transition counts of a first-order two-state Markov chain
//!   (Richardson 1981).
//! - Wet-day amounts: monthly gamma distribution, maximum-likelihood shape from the
//!   Greenwood & Durand (1960) rational approximation (Thom 1958 beyond its range).
//! - Tmax, Tmin, Srad: seasonal means and standard deviations as Fourier curves (least squares
//!   over the day of year), conditioned on wet/dry days (Tmin pooled, as in Richardson 1981);
//!   standardized residuals follow a lag-1 multivariate model (Matalas 1967).

use super::fourier::{day_angle, CurveFitter, SeasonalCurve};
use super::matrix3::{cholesky, inverse, make_positive_definite, mul, sub, transpose, Mat3};
use super::params::{ConditionedCurves, MonthRain, ResidualModel, WgenParams};
use crate::date::days_in_year;
use crate::{DailyWeather, Date, WeatherSeries};

/// Choices of the fit. The defaults are those of the embedded Ames table.
///
/// Mean curves are fitted to the twelve monthly means (see `fit_monthly_means`); with six
/// harmonics (13 coefficients for 12 means) the curve passes through every monthly mean, with
/// fewer it is smoother and misses them (five: Ames February wet-day Tmax 0.6 °C off).
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// Harmonics of the seasonal mean curves.
    pub mean_harmonics: usize,
    /// Harmonics of the seasonal standard deviation curves.
    pub sd_harmonics: usize,
    /// Rain at or above this (mm) makes a wet day.
    pub wet_threshold_mm: f64,
    /// Fewest wet days a calendar month needs (all years together) to fit its gamma distribution.
    pub min_wet_days_per_month: usize,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            mean_harmonics: 6,
            sd_harmonics: 2,
            wet_threshold_mm: 0.1,
            min_wet_days_per_month: 10,
        }
    }
}

/// Why one series cannot be used to fit WGEN.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SeriesDefect {
    #[error(
        "covers {first} to {last}; WGEN is fitted on whole calendar years (1 January to 31 December)"
    )]
    NotWholeYears { first: Date, last: Date },
    #[error("{field} = {value} on {date} (day {doy}) is outside the plausible range {allowed}", doy = date.doy)]
    BadValue {
        date: Date,
        field: &'static str,
        value: f64,
        allowed: &'static str,
    },
}

/// Why WGEN parameters cannot be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    #[error("no weather series to fit")]
    NoData,
    #[error("series {} of {count} (station {site}): {defect}", index + 1)]
    Defective {
        index: usize,
        count: usize,
        site: String,
        defect: SeriesDefect,
    },
    #[error("year {year} appears in series {} and in series {}; give each year once", first + 1, second + 1)]
    DuplicateYear {
        year: i32,
        first: usize,
        second: usize,
    },
    #[error("month {month}: {found} wet days in all years, at least {needed} are needed to fit rain amounts")]
    TooFewWetDays {
        month: u8,
        found: usize,
        needed: usize,
    },
    #[error("month {month}: all wet-day amounts are equal ({value} mm); a gamma distribution cannot be fitted")]
    DegenerateAmounts { month: u8, value: f64 },
    #[error("cannot fit the seasonal curve of {what}: too few days or all at one time of year")]
    Curve { what: String },
    #[error("the correlation matrix of the residuals is singular (a variable is constant?)")]
    SingularCorrelation,
}

/// Check that `series` can be fitted: whole calendar years and plausible values.
pub fn check_series(series: &WeatherSeries) -> Result<(), SeriesDefect> {
    let first = series.first_date();
    let last = series.last_date();
    if first.doy != 1 || last.doy != days_in_year(last.year) {
        return Err(SeriesDefect::NotWholeYears { first, last });
    }
    for d in series.days() {
        check_day(d)?;
    }
    Ok(())
}

fn check_day(d: &DailyWeather) -> Result<(), SeriesDefect> {
    let checks: [(&'static str, f64, f64, f64, &'static str); 4] = [
        ("SRAD", d.srad_mj_m2, 0.0, 45.0, "0..45 MJ/m2/day"),
        ("TMAX", d.tmax_c, -60.0, 60.0, "-60..60 °C"),
        ("TMIN", d.tmin_c, -60.0, 60.0, "-60..60 °C"),
        ("RAIN", d.rain_mm, 0.0, 1000.0, "0..1000 mm"),
    ];
    for (field, value, lo, hi, allowed) in checks {
        if value.is_nan() || value < lo || value > hi {
            return Err(SeriesDefect::BadValue {
                date: d.date,
                field,
                value,
                allowed,
            });
        }
    }
    Ok(())
}

/// Fit WGEN to one or more whole years of daily weather with the default [`FitOptions`].
pub fn fit(series: &[WeatherSeries]) -> Result<WgenParams, FitError> {
    fit_with(series, &FitOptions::default())
}

/// Fit WGEN with explicit options.
pub fn fit_with(series: &[WeatherSeries], opts: &FitOptions) -> Result<WgenParams, FitError> {
    let years = check_all(series)?;
    let months = fit_rain(series, opts)?;
    let wet = |d: &DailyWeather| d.rain_mm >= opts.wet_threshold_mm;
    let tmax_c = fit_curves(series, opts, "Tmax", true, &wet, |d| d.tmax_c)?;
    let tmin_c = fit_curves(series, opts, "Tmin", false, &wet, |d| d.tmin_c)?;
    let srad_mj_m2 = fit_curves(series, opts, "Srad", true, &wet, |d| d.srad_mj_m2)?;
    let residuals = fit_residuals(series, &wet, [&tmax_c, &tmin_c, &srad_mj_m2])?;
    let site = &series[0].site;
    Ok(WgenParams {
        description: format!("{} ({}), {} years", site.code, site.name, years.len()),
        years_fitted: years,
        wet_threshold_mm: opts.wet_threshold_mm,
        srad_min_fraction: 0.03,
        srad_max_fraction: 0.80,
        months,
        tmax_c,
        tmin_c,
        srad_mj_m2,
        residuals,
        site: Some(site.clone()),
    })
}

/// Every series whole and plausible, no year twice. Returns the sorted years.
fn check_all(series: &[WeatherSeries]) -> Result<Vec<i32>, FitError> {
    if series.is_empty() {
        return Err(FitError::NoData);
    }
    let mut seen: Vec<(i32, usize)> = Vec::new();
    for (index, s) in series.iter().enumerate() {
        check_series(s).map_err(|defect| FitError::Defective {
            index,
            count: series.len(),
            site: s.site.code.clone(),
            defect,
        })?;
        for year in s.first_date().year..=s.last_date().year {
            if let Some(&(_, first)) = seen.iter().find(|(y, _)| *y == year) {
                return Err(FitError::DuplicateYear {
                    year,
                    first,
                    second: index,
                });
            }
            seen.push((year, index));
        }
    }
    let mut years: Vec<i32> = seen.into_iter().map(|(y, _)| y).collect();
    years.sort_unstable();
    Ok(years)
}

/// Monthly Markov chain and gamma amounts.
fn fit_rain(series: &[WeatherSeries], opts: &FitOptions) -> Result<Vec<MonthRain>, FitError> {
    // per month: [wet->wet, wet->any, dry->wet, dry->any]
    let mut transitions = [[0usize; 4]; 12];
    let mut amounts: Vec<Vec<f64>> = vec![Vec::new(); 12];
    for s in series {
        let days = s.days();
        for (i, d) in days.iter().enumerate() {
            let m = d.date.month() as usize - 1;
            let wet = d.rain_mm >= opts.wet_threshold_mm;
            if wet {
                amounts[m].push(d.rain_mm);
            }
            if i > 0 {
                let was_wet = days[i - 1].rain_mm >= opts.wet_threshold_mm;
                let t = &mut transitions[m];
                let base = if was_wet { 0 } else { 2 };
                t[base + 1] += 1;
                if wet {
                    t[base] += 1;
                }
            }
        }
    }
    let mut months = Vec::with_capacity(12);
    for m in 0..12 {
        let month = m as u8 + 1;
        let a = &amounts[m];
        if a.len() < opts.min_wet_days_per_month {
            return Err(FitError::TooFewWetDays {
                month,
                found: a.len(),
                needed: opts.min_wet_days_per_month,
            });
        }
        let (shape, scale) =
            fit_gamma(a).ok_or(FitError::DegenerateAmounts { month, value: a[0] })?;
        let t = transitions[m];
        months.push(MonthRain {
            month,
            p_wet_after_wet: ratio(t[0], t[1]),
            p_wet_after_dry: ratio(t[2], t[3]),
            gamma_shape: shape,
            gamma_scale_mm: scale,
        });
    }
    Ok(months)
}

fn ratio(n: usize, of: usize) -> f64 {
    if of == 0 {
        0.0
    } else {
        n as f64 / of as f64
    }
}

/// Maximum-likelihood gamma (shape, scale) of positive amounts. The shape solves
/// ln(shape) - digamma(shape) = A, A = ln(mean) - mean(ln x), by the rational approximation of
/// Greenwood & Durand (1960, Technometrics 2:55), exact to 0.01 %; beyond A = 17 Thom's (1958)
/// approximation. Scale = mean / shape keeps the mean amount exact.
pub fn fit_gamma(amounts: &[f64]) -> Option<(f64, f64)> {
    let n = amounts.len() as f64;
    let mean = amounts.iter().sum::<f64>() / n;
    let mean_ln = amounts.iter().map(|x| x.ln()).sum::<f64>() / n;
    let a = mean.ln() - mean_ln;
    if !a.is_finite() || a <= 1e-9 {
        return None;
    }
    let shape = if a <= 0.5772 {
        (0.500_087_6 + 0.164_885_2 * a - 0.054_427_4 * a * a) / a
    } else if a <= 17.0 {
        (8.898_919 + 9.059_950 * a + 0.977_537_3 * a * a)
            / (a * (17.797_28 + 11.968_477 * a + a * a))
    } else {
        (1.0 + (1.0 + 4.0 * a / 3.0).sqrt()) / (4.0 * a)
    };
    Some((shape, mean / shape))
}

/// Seasonal mean and sd curves of one variable. With `by_wetness` false, one curve is fitted on
/// all days and used for both.
fn fit_curves(
    series: &[WeatherSeries],
    opts: &FitOptions,
    what: &str,
    by_wetness: bool,
    wet: &dyn Fn(&DailyWeather) -> bool,
    value: fn(&DailyWeather) -> f64,
) -> Result<ConditionedCurves, FitError> {
    let class = |d: &DailyWeather| usize::from(by_wetness && wet(d));
    let n_class = if by_wetness { 2 } else { 1 };
    let curve_err = |c: usize| FitError::Curve {
        what: format!("{what}{}", ["", " on wet days"][c.min(1)]),
    };
    let means: Vec<SeasonalCurve> = (0..n_class)
        .map(|c| {
            fit_monthly_means(series, opts.mean_harmonics, |d| class(d) == c, value)
                .ok_or_else(|| curve_err(c))
        })
        .collect::<Result<_, _>>()?;
    let mut var_fit: Vec<CurveFitter> = (0..n_class)
        .map(|_| CurveFitter::new(opts.sd_harmonics))
        .collect();
    for_each_day(series, |d| {
        let c = class(d);
        let r = value(d) - means[c].at(d.date.year, d.date.doy);
        var_fit[c].add(day_angle(d.date.year, d.date.doy), r * r);
    });
    let sds: Vec<SeasonalCurve> = (0..n_class)
        .map(|c| {
            let var = var_fit[c].solve().ok_or_else(|| curve_err(c))?;
            sd_curve_from_variance(&var, opts.sd_harmonics).ok_or_else(|| curve_err(c))
        })
        .collect::<Result<_, _>>()?;
    let wet_i = n_class - 1;
    Ok(ConditionedCurves {
        mean_dry: means[0].clone(),
        mean_wet: means[wet_i].clone(),
        sd_dry: sds[0].clone(),
        sd_wet: sds[wet_i].clone(),
    })
}

/// Fourier mean curve whose averages over each calendar month match the observed monthly
/// means of the selected days (weighted least squares on the twelve monthly means, Epstein
/// 1991, J. Climate 4:365). A least-squares fit to the single days instead leaves the curve's
/// monthly averages off the observed ones by up to 0.35 °C on Ames (day-to-day noise that no
/// smooth curve follows); WGEN is asked to reproduce monthly means, so they are fitted directly.
fn fit_monthly_means(
    series: &[WeatherSeries],
    harmonics: usize,
    selected: impl Fn(&DailyWeather) -> bool,
    value: fn(&DailyWeather) -> f64,
) -> Option<SeasonalCurve> {
    let mut fitter = CurveFitter::new(harmonics);
    let k = 1 + 2 * harmonics;
    let mut basis_sum = vec![vec![0.0; k]; 12];
    let mut value_sum = [0.0; 12];
    let mut n = [0usize; 12];
    for_each_day(series, |d| {
        if !selected(d) {
            return;
        }
        let m = d.date.month() as usize - 1;
        for (acc, b) in basis_sum[m]
            .iter_mut()
            .zip(fitter.basis(day_angle(d.date.year, d.date.doy)))
        {
            *acc += b;
        }
        value_sum[m] += value(d);
        n[m] += 1;
    });
    for m in 0..12 {
        if n[m] > 0 {
            let mean_basis: Vec<f64> = basis_sum[m].iter().map(|b| b / n[m] as f64).collect();
            fitter.add_mean(&mean_basis, value_sum[m] / n[m] as f64, n[m]);
        }
    }
    fitter.solve_min_norm()
}

/// A Fourier curve of the standard deviation: least squares on sqrt(variance curve) over a year
/// (variance floored at 1 % of its annual mean, so the root exists everywhere).
fn sd_curve_from_variance(var: &SeasonalCurve, harmonics: usize) -> Option<SeasonalCurve> {
    let year = 2001;
    let floor = 0.01 * var.coefficients[0].abs().max(1e-12);
    let mut f = CurveFitter::new(harmonics);
    for doy in 1..=days_in_year(year) {
        f.add(day_angle(year, doy), var.at(year, doy).max(floor).sqrt());
    }
    f.solve()
}

fn for_each_day(series: &[WeatherSeries], mut f: impl FnMut(&DailyWeather)) {
    for s in series {
        for d in s.days() {
            f(d);
        }
    }
}

/// Standardized residuals (Tmax, Tmin, Srad) of one day.
pub(crate) fn standardized(
    d: &DailyWeather,
    wet: bool,
    curves: [&ConditionedCurves; 3],
) -> [f64; 3] {
    let (y, doy) = (d.date.year, d.date.doy);
    let x = [d.tmax_c, d.tmin_c, d.srad_mj_m2];
    let mut chi = [0.0; 3];
    for k in 0..3 {
        chi[k] = (x[k] - curves[k].mean(y, doy, wet)) / curves[k].sd(y, doy, wet, 1e-6);
    }
    chi
}

/// Lag-0 and lag-1 correlations of the residuals, then A = M1 M0^-1 and B B^T = M0 - A M1^T
/// (Matalas 1967). A B B^T that is not positive definite (possible with short records) is
/// repaired by raising its eigenvalues to 1e-6 before the Cholesky factor is taken.
fn fit_residuals(
    series: &[WeatherSeries],
    wet: &dyn Fn(&DailyWeather) -> bool,
    curves: [&ConditionedCurves; 3],
) -> Result<ResidualModel, FitError> {
    let mut s0 = [[0.0; 3]; 3];
    let mut s1 = [[0.0; 3]; 3];
    let (mut n0, mut n1) = (0usize, 0usize);
    for s in series {
        let mut prev: Option<[f64; 3]> = None;
        for d in s.days() {
            let chi = standardized(d, wet(d), curves);
            accumulate(&mut s0, &chi, &chi);
            n0 += 1;
            if let Some(p) = prev {
                accumulate(&mut s1, &chi, &p);
                n1 += 1;
            }
            prev = Some(chi);
        }
    }
    let sd: Vec<f64> = (0..3).map(|k| (s0[k][k] / n0 as f64).sqrt()).collect();
    if sd.iter().any(|&v| v.is_nan() || v <= 0.0) || n1 == 0 {
        return Err(FitError::SingularCorrelation);
    }
    let mut lag0 = [[0.0; 3]; 3];
    let mut lag1 = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            lag0[i][j] = s0[i][j] / n0 as f64 / (sd[i] * sd[j]);
            lag1[i][j] = s1[i][j] / n1 as f64 / (sd[i] * sd[j]);
        }
    }
    let (lag0, _) = make_positive_definite(&lag0, 1e-6);
    let a = mul(&lag1, &inverse(&lag0).ok_or(FitError::SingularCorrelation)?);
    let bbt: Mat3 = sub(&lag0, &mul(&a, &transpose(&lag1)));
    let (bbt, _repaired) = make_positive_definite(&bbt, 1e-6);
    let b = cholesky(&bbt).ok_or(FitError::SingularCorrelation)?;
    Ok(ResidualModel { lag0, lag1, a, b })
}

fn accumulate(sum: &mut Mat3, x: &[f64; 3], y: &[f64; 3]) {
    for i in 0..3 {
        for j in 0..3 {
            sum[i][j] += x[i] * y[j];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_fit_recovers_exponential_shape() {
        // Quantiles of an exponential (shape 1, scale 8): the MLE shape must come out near 1.
        let n = 2000;
        let xs: Vec<f64> = (0..n)
            .map(|i| -8.0 * (1.0 - (i as f64 + 0.5) / n as f64).ln())
            .collect();
        let (shape, scale) = fit_gamma(&xs).unwrap();
        assert!((shape - 1.0).abs() < 0.03, "shape {shape}");
        assert!((shape * scale - 8.0).abs() < 0.05, "mean {}", shape * scale);
        assert!(fit_gamma(&[2.0, 2.0, 2.0]).is_none());
    }
}
