//! Shared helpers of the WGEN tests: a synthetic parameter set with known values, and monthly
//! statistics of a series computed here (independently of the code under test).
#![allow(dead_code)]

use cropcrl_weather::wgen::fourier::SeasonalCurve;
use cropcrl_weather::wgen::matrix3::{cholesky, inverse, mul, sub, transpose};
use cropcrl_weather::wgen::{ConditionedCurves, MonthRain, ResidualModel, WgenParams};
use cropcrl_weather::WeatherSeries;

fn curve(c: &[f64]) -> SeasonalCurve {
    SeasonalCurve {
        coefficients: c.to_vec(),
    }
}

/// Richardson (1981)'s typical lag-0 and lag-1 correlations of (Tmax, Tmin, Srad) residuals.
pub const M0: [[f64; 3]; 3] = [
    [1.0, 0.633, 0.186],
    [0.633, 1.0, -0.193],
    [0.186, -0.193, 1.0],
];
pub const M1: [[f64; 3]; 3] = [
    [0.621, 0.445, 0.087],
    [0.563, 0.674, -0.100],
    [0.015, -0.091, 0.251],
];

/// A hand-made, Ames-like parameter set whose values the tests know.
pub fn synthetic_params() -> WgenParams {
    let months = (1..=12u8)
        .map(|m| {
            let summer = (((m as f64 - 1.0) / 12.0) * std::f64::consts::TAU).cos() * -0.5 + 0.5; // 0 in Jan, 1 in Jul
            MonthRain {
                month: m,
                p_wet_after_wet: 0.35 + 0.15 * summer,
                p_wet_after_dry: 0.15 + 0.10 * summer,
                gamma_shape: 0.75,
                gamma_scale_mm: 4.0 + 10.0 * summer,
            }
        })
        .collect();
    let a = mul(&M1, &inverse(&M0).unwrap());
    let b = cholesky(&sub(&M0, &mul(&a, &transpose(&M1)))).unwrap();
    WgenParams {
        description: "synthetic".into(),
        years_fitted: vec![],
        wet_threshold_mm: 0.1,
        srad_min_fraction: 0.03,
        srad_max_fraction: 0.80,
        months,
        tmax_c: ConditionedCurves {
            mean_dry: curve(&[15.0, -15.0, -3.0]),
            mean_wet: curve(&[12.5, -14.0, -3.0]),
            sd_dry: curve(&[5.0, 1.5, 0.0]),
            sd_wet: curve(&[4.5, 1.5, 0.0]),
        },
        tmin_c: ConditionedCurves {
            mean_dry: curve(&[3.0, -14.0, -3.0]),
            mean_wet: curve(&[3.0, -14.0, -3.0]),
            sd_dry: curve(&[4.5, 1.5, 0.0]),
            sd_wet: curve(&[4.5, 1.5, 0.0]),
        },
        srad_mj_m2: ConditionedCurves {
            mean_dry: curve(&[16.0, -8.0, -1.0]),
            mean_wet: curve(&[10.0, -5.0, -1.0]),
            sd_dry: curve(&[4.5, -1.5, 0.0]),
            sd_wet: curve(&[4.0, -1.5, 0.0]),
        },
        residuals: ResidualModel {
            lag0: M0,
            lag1: M1,
            a,
            b,
        },
        site: None,
    }
}

/// Statistics of each calendar month over all years of a series (index 0 = January).
#[derive(Debug, Clone, Default)]
pub struct MonthStats {
    pub tmax_mean_c: [f64; 12],
    pub tmin_mean_c: [f64; 12],
    pub srad_mean: [f64; 12],
    /// Mean over years of the monthly rain total, mm.
    pub rain_total_mm: [f64; 12],
    /// Fraction of days with rain >= threshold.
    pub wet_fraction: [f64; 12],
}

pub fn month_stats(series: &[WeatherSeries], wet_threshold_mm: f64) -> MonthStats {
    let mut n = [0usize; 12];
    let mut years = [0.0f64; 12];
    let mut s = MonthStats::default();
    for ser in series {
        let mut month_years = std::collections::HashSet::new();
        for d in ser.days() {
            let m = d.date.month() as usize - 1;
            month_years.insert((d.date.year, m));
            n[m] += 1;
            s.tmax_mean_c[m] += d.tmax_c;
            s.tmin_mean_c[m] += d.tmin_c;
            s.srad_mean[m] += d.srad_mj_m2;
            s.rain_total_mm[m] += d.rain_mm;
            if d.rain_mm >= wet_threshold_mm {
                s.wet_fraction[m] += 1.0;
            }
        }
        for (_, m) in month_years {
            years[m] += 1.0;
        }
    }
    for m in 0..12 {
        let k = n[m] as f64;
        s.tmax_mean_c[m] /= k;
        s.tmin_mean_c[m] /= k;
        s.srad_mean[m] /= k;
        s.wet_fraction[m] /= k;
        s.rain_total_mm[m] /= years[m];
    }
    s
}

/// Lag-1 autocorrelation of daily Tmax anomalies (departures from the calendar-month mean),
/// pairs taken within each series.
pub fn tmax_lag1_autocorrelation(series: &[WeatherSeries], stats: &MonthStats) -> f64 {
    let anomaly = |d: &cropcrl_weather::DailyWeather| {
        d.tmax_c - stats.tmax_mean_c[d.date.month() as usize - 1]
    };
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for ser in series {
        for w in ser.days().windows(2) {
            let (x, y) = (anomaly(&w[0]), anomaly(&w[1]));
            sxy += x * y;
            sxx += x * x;
            syy += y * y;
        }
    }
    sxy / (sxx * syy).sqrt()
}

/// Same-day correlation of Tmax and Tmin anomalies (from calendar-month means).
pub fn tmax_tmin_correlation(series: &[WeatherSeries], stats: &MonthStats) -> f64 {
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for ser in series {
        for d in ser.days() {
            let m = d.date.month() as usize - 1;
            let x = d.tmax_c - stats.tmax_mean_c[m];
            let y = d.tmin_c - stats.tmin_mean_c[m];
            sxy += x * y;
            sxx += x * x;
            syy += y * y;
        }
    }
    sxy / (sxx * syy).sqrt()
}
