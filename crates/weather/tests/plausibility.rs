//! Physically impossible weather is refused where it enters: a `.WTH` file (file, line and
//! field in the error, under either missing-value policy), a perturbed series, a generated one;
//! DSSAT's own repair of a low SRAD is made and reported.

use cropcrl_weather::plausibility::{self, check_series, check_tmin_below_tmax};
use cropcrl_weather::repair::{FillMethod, RepairAction};
use cropcrl_weather::scenario::Scenario;
use cropcrl_weather::wgen::{generate, WgenParams};
use cropcrl_weather::wth::{parse_str, parse_str_reporting, ReadOptions};
use cropcrl_weather::{Date, Site, WeatherSeries};
use dssat_format::FormatError;
use std::path::Path;

const HEAD: &str = "*WEATHER DATA : TEST

@ INSI      LAT     LONG  ELEV   TAV   AMP REFHT WNDHT
  TEST   42.020   93.750   335   9.1  15.5  1.5   3.00
@DATE  SRAD  TMAX  TMIN  RAIN
";

/// A file of `n` days from 1999 DOY 1 (lines 6..), day `i` written by `row(i)` as
/// `(SRAD, TMAX, TMIN, RAIN)` text.
fn file(n: u16, row: impl Fn(u16) -> [String; 4]) -> String {
    let mut text = HEAD.to_string();
    for doy in 1..=n {
        let [s, x, m, r] = row(doy);
        text.push_str(&format!("99{doy:03} {s:>5} {x:>5} {m:>5} {r:>5}\n"));
    }
    text
}

fn ordinary(_: u16) -> [String; 4] {
    ["10.0", "20.0", "10.0", "1.0"].map(String::from)
}

/// The file with day `bad_doy` replaced by `bad`.
fn with_day(bad_doy: u16, bad: [&str; 4]) -> String {
    file(10, |doy| {
        if doy == bad_doy {
            bad.map(String::from)
        } else {
            ordinary(doy)
        }
    })
}

fn refused(text: &str) -> [FormatError; 2] {
    [ReadOptions::default(), ReadOptions::fill()].map(|opts| {
        parse_str(text, Path::new("BAD.WTH"), &opts).expect_err("an impossible value is refused")
    })
}

#[test]
fn each_impossible_daily_value_is_an_error_naming_file_line_and_field_under_both_policies() {
    let cases: [([&str; 4], &str, &str); 7] = [
        (["10.0", "20.0", "10.0", "1e300"], "RAIN", "1e300"),
        (["10.0", "20.0", "10.0", "-3.0"], "RAIN", "-3"),
        (["-5.0", "20.0", "10.0", "0.0"], "SRAD", "-5"),
        (["1e300", "20.0", "10.0", "0.0"], "SRAD", "1e300"),
        (["46.0", "20.0", "10.0", "0.0"], "SRAD", "46"),
        (["10.0", "99.0", "10.0", "0.0"], "TMAX", "99"),
        (["10.0", "20.0", "-95", "0.0"], "TMIN", "-95"),
    ];
    for (bad, field, shown) in cases {
        // day 4 is on line 5 + 4
        for e in refused(&with_day(4, bad)) {
            let text = e.to_string();
            assert!(text.contains("BAD.WTH:9"), "{bad:?}: {text}");
            assert!(text.contains(field), "{bad:?}: {text}");
            assert!(text.contains(shown), "{bad:?}: {text}");
            assert!(text.contains("physical range"), "{bad:?}: {text}");
            assert!(text.contains("1999 DOY 4"), "{bad:?}: {text}");
        }
    }
}

#[test]
fn the_bounds_themselves_are_accepted() {
    let text = with_day(4, ["45.0", "70.0", "-90.0", "2000.0"]);
    let s = parse_str(&text, Path::new("EDGE.WTH"), &ReadOptions::default()).unwrap();
    assert_eq!(s.days()[3].rain_mm, 2000.0);
    assert_eq!(s.days()[3].tmin_c, -90.0);
}

#[test]
fn a_month_of_900_mm_days_is_refused_at_the_day_the_total_passes_the_record() {
    let text = file(40, |_| ["10.0", "20.0", "10.0", "900.0"].map(String::from));
    for e in refused(&text) {
        let text = e.to_string();
        // 12 days of 900 mm pass 10000 mm: day 12 is on line 17
        assert!(text.contains("BAD.WTH:17"), "{text}");
        assert!(text.contains("RAIN"), "{text}");
        assert!(
            text.contains("10800 mm of rain from 1999-01-01 to 1999-01-12"),
            "{text}"
        );
    }
    // 300 mm every day stays under the monthly record (9300 mm in 31 days)
    let wet = file(40, |_| ["10.0", "20.0", "10.0", "300.0"].map(String::from));
    assert!(parse_str(&wet, Path::new("WET.WTH"), &ReadOptions::default()).is_ok());
}

#[test]
fn srad_below_dssat_minimum_is_raised_to_it_and_reported_under_both_policies() {
    let text = with_day(3, ["0.0", "20.0", "10.0", "0.0"]);
    for opts in [ReadOptions::default(), ReadOptions::fill()] {
        let (s, repairs) = parse_str_reporting(&text, Path::new("DIM.WTH"), &opts).unwrap();
        assert_eq!(s.days()[2].srad_mj_m2, plausibility::DSSAT_MIN_SRAD_MJ_M2);
        assert_eq!(repairs.len(), 1, "{repairs:?}");
        assert_eq!(repairs[0].at.line, 8);
        assert_eq!(
            repairs[0].action,
            RepairAction::FilledValue {
                field: "SRAD",
                value: 0.1,
                method: FillMethod::DssatMinimum
            }
        );
        assert!(repairs[0].to_string().contains("DSSAT's minimum SRAD"));
    }
}

fn series(days: usize, tmax_c: f64, tmin_c: f64, rain_mm: f64) -> WeatherSeries {
    let first = Date::new(2001, 1).unwrap();
    let days = (0..days as i64)
        .map(|i| cropcrl_weather::DailyWeather {
            date: first.add_days(i),
            srad_mj_m2: 15.0,
            tmax_c,
            tmin_c,
            rain_mm,
            dewp_c: None,
            wind_km_d: None,
            par_mol_m2: None,
            rhum_pct: None,
        })
        .collect();
    WeatherSeries::new(Site::ames(), days).unwrap()
}

#[test]
fn tmin_above_tmax_is_refused_from_the_given_day_on_only() {
    let mut s = series(30, 20.0, 10.0, 0.0);
    s.values_mut().nth(5).unwrap().tmin_c = 25.0;
    let e = check_tmin_below_tmax(&s, Date::new(2001, 1).unwrap()).unwrap_err();
    assert_eq!(e.date, Date::new(2001, 6).unwrap());
    assert_eq!(e.field, "TMIN");
    assert!(
        e.to_string().contains("TMIN 25 °C is above TMAX 20 °C"),
        "{e}"
    );
    assert!(check_tmin_below_tmax(&s, Date::new(2001, 7).unwrap()).is_ok());
}

#[test]
fn a_scenario_that_pushes_a_series_past_the_bounds_is_an_error() {
    let mut hot = series(10, 55.0, 30.0, 0.0);
    let e = Scenario::new(20.0, 0.0)
        .unwrap()
        .apply_to_series(&mut hot)
        .unwrap_err();
    assert_eq!(e.field, "TMAX");
    assert!(e.to_string().contains("after scenario"), "{e}");
    let mut wet = series(10, 20.0, 10.0, 600.0);
    let e = Scenario::new(0.0, 300.0)
        .unwrap()
        .apply_to_series(&mut wet)
        .unwrap_err();
    assert_eq!(e.field, "RAIN");
    let mut ordinary = series(10, 20.0, 10.0, 5.0);
    assert!(Scenario::new(2.0, -35.0)
        .unwrap()
        .apply_to_series(&mut ordinary)
        .is_ok());
}

#[test]
fn generated_weather_stays_within_the_bounds_even_at_the_edges_of_its_parameters() {
    // the hottest, most variable climate the parameter checks accept
    let mut p = WgenParams::ames();
    for curves in [&mut p.tmax_c, &mut p.tmin_c] {
        for c in [&mut curves.mean_dry, &mut curves.mean_wet] {
            c.coefficients = vec![60.0];
        }
        for c in [&mut curves.sd_dry, &mut curves.sd_wet] {
            c.coefficients = vec![30.0];
        }
    }
    for m in &mut p.months {
        m.p_wet_after_wet = 1.0;
        m.p_wet_after_dry = 1.0;
        m.gamma_shape = 0.3;
        m.gamma_scale_mm = 1000.0;
    }
    p.validate().unwrap();
    let s = generate(&p, &Site::ames(), 2001, 3, 7);
    let tmax = s.days().iter().map(|d| d.tmax_c).fold(f64::MIN, f64::max);
    assert_eq!(
        tmax,
        plausibility::MAX_TEMP_C,
        "the bound is reached and kept"
    );
    let rain = s.days().iter().map(|d| d.rain_mm).fold(f64::MIN, f64::max);
    assert_eq!(
        rain,
        plausibility::MAX_RAIN_MM,
        "the gamma tail is cut at the bound"
    );
    // every value is within range (the monthly rain record is a property of real climates,
    // which parameters this wet do not describe)
    for d in s.days() {
        assert!((plausibility::MIN_TEMP_C..=plausibility::MAX_TEMP_C).contains(&d.tmin_c));
        assert!((0.0..=plausibility::MAX_SRAD_MJ_M2).contains(&d.srad_mj_m2));
    }
    // Ames's own generated years pass every check
    let ames = generate(&WgenParams::ames(), &Site::ames(), 2001, 20, 3);
    check_series(&ames).unwrap();
}
