//! `fit` refuses defective input loudly, naming the series, the day and the field.

mod wgen_support;

use cropcrl_weather::wgen::{check_series, fit, generate, FitError, SeriesDefect};
use cropcrl_weather::{Date, Site, WeatherSeries};
use wgen_support::synthetic_params;

fn years(first: i32, n: u32, seed: u64) -> WeatherSeries {
    generate(&synthetic_params(), &Site::ames(), first, n, seed)
}

#[test]
fn no_series_is_an_error() {
    assert_eq!(fit(&[]).unwrap_err(), FitError::NoData);
}

#[test]
fn a_series_ending_early_is_refused_with_its_dates() {
    let full = years(1991, 1, 1);
    let partial = WeatherSeries::new(full.site.clone(), full.days()[..275].to_vec()).unwrap();
    let e = fit(&[years(1990, 1, 2), partial]).unwrap_err();
    match &e {
        FitError::Defective {
            index: 1,
            defect: SeriesDefect::NotWholeYears { first, last },
            ..
        } => {
            assert_eq!(*first, Date::new(1991, 1).unwrap());
            assert_eq!(*last, Date::new(1991, 275).unwrap());
        }
        other => panic!("unexpected {other:?}"),
    }
    let text = e.to_string();
    assert!(
        text.contains("series 2 of 2") && text.contains("1991-10-02"),
        "{text}"
    );
}

#[test]
fn a_missing_value_sentinel_is_refused_with_day_and_field() {
    let mut s = years(1999, 1, 3);
    for d in s.values_mut() {
        if d.date.doy == 22 {
            d.tmin_c = -99.0;
        }
    }
    let e = check_series(&s).unwrap_err();
    assert_eq!(
        e,
        SeriesDefect::BadValue {
            date: Date::new(1999, 22).unwrap(),
            field: "TMIN",
            value: -99.0,
            allowed: "-60..60 °C"
        }
    );
    let text = fit(&[s]).unwrap_err().to_string();
    assert!(text.contains("TMIN = -99 on 1999-01-22 (day 22)"), "{text}");
}

#[test]
fn negative_rain_and_nan_are_refused() {
    let mut s = years(1984, 1, 4);
    s.values_mut().nth(40).unwrap().rain_mm = -1.0;
    assert!(matches!(
        check_series(&s),
        Err(SeriesDefect::BadValue { field: "RAIN", .. })
    ));
    let mut s = years(1984, 1, 4);
    s.values_mut().nth(40).unwrap().srad_mj_m2 = f64::NAN;
    assert!(matches!(
        check_series(&s),
        Err(SeriesDefect::BadValue { field: "SRAD", .. })
    ));
}

#[test]
fn a_year_given_twice_is_refused() {
    let e = fit(&[years(1980, 2, 1), years(1982, 1, 2), years(1981, 1, 3)]).unwrap_err();
    assert_eq!(
        e,
        FitError::DuplicateYear {
            year: 1981,
            first: 0,
            second: 2
        }
    );
    assert!(
        e.to_string()
            .contains("year 1981 appears in series 1 and in series 3"),
        "{e}"
    );
}

#[test]
fn a_month_without_enough_wet_days_is_refused() {
    let mut s = years(1980, 2, 5);
    for d in s.values_mut() {
        if d.date.month() == 8 {
            d.rain_mm = 0.0;
        }
    }
    let e = fit(&[s]).unwrap_err();
    assert!(
        matches!(
            e,
            FitError::TooFewWetDays {
                month: 8,
                found: 0,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn several_years_fit_and_are_listed() {
    let p = fit(&[years(1983, 1, 1), years(1980, 3, 2)]).unwrap();
    assert_eq!(p.years_fitted, vec![1980, 1981, 1982, 1983]);
    p.validate().unwrap();
    let back = cropcrl_weather::wgen::WgenParams::from_toml(&p.to_toml()).unwrap();
    assert_eq!(back, p, "TOML round trip must be exact");
}
