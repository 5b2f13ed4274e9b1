//! Physically impossible weather and WGEN parameters are refused by the commands a user runs,
//! with the file, line and field.

mod common;
use common::{failure, ok};
use std::path::{Path, PathBuf};

const HEAD: &str = "*WEATHER DATA : SYNTHETIC

@ INSI      LAT     LONG  ELEV   TAV   AMP REFHT WNDHT
  SYNT   42.020  -93.750   335   9.1  15.5  1.5   3.00
@DATE  SRAD  TMAX  TMIN  RAIN
";

/// A 2001 weather file in `dir` whose day `doy` (on line 5 + doy) is `row(doy)`.
fn write_year(dir: &Path, name: &str, row: impl Fn(u16) -> [&'static str; 4]) -> PathBuf {
    let mut text = HEAD.to_string();
    for doy in 1..=365u16 {
        let [s, x, m, r] = row(doy);
        text.push_str(&format!("01{doy:03} {s:>5} {x:>5} {m:>5} {r:>5}\n"));
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn ordinary(doy: u16) -> [&'static str; 4] {
    let rain = if doy.is_multiple_of(3) { "6.0" } else { "0.0" };
    ["18.0", "26.0", "13.0", rain]
}

fn season_csv(weather: &Path) -> Vec<String> {
    [
        "season",
        "--weather",
        weather.to_str().unwrap(),
        "--fill-missing",
        "--fert",
        "0:150",
        "--format",
        "csv",
    ]
    .map(String::from)
    .to_vec()
}

fn fails(args: &[String]) -> String {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    failure(&args)
}

#[test]
fn season_refuses_impossible_weather_naming_file_line_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let good = write_year(dir.path(), "GOOD.WTH", ordinary);
    let args = season_csv(&good);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    assert!(ok(&args).contains("yield"), "the ordinary year simulates");

    let cases: [(&str, [&str; 4], &str); 5] = [
        (
            "RAIN1E300.WTH",
            ["18.0", "26.0", "13.0", "1e300"],
            "RAIN 1e300",
        ),
        ("RAINNEG.WTH", ["18.0", "26.0", "13.0", "-4.0"], "RAIN -4"),
        ("SRADNEG.WTH", ["-5.0", "26.0", "13.0", "0.0"], "SRAD -5"),
        (
            "SRAD1E300.WTH",
            ["1e300", "26.0", "13.0", "0.0"],
            "SRAD 1e300",
        ),
        ("TMAX99.WTH", ["18.0", "99.0", "13.0", "0.0"], "TMAX 99"),
    ];
    for (name, bad, shown) in cases {
        let f = write_year(dir.path(), name, move |doy| {
            if doy == 200 {
                bad
            } else {
                ordinary(doy)
            }
        });
        let err = fails(&season_csv(&f));
        assert!(err.contains(&format!("{name}:205")), "{name}: {err}");
        assert!(err.contains(shown), "{name}: {err}");
        assert!(err.contains("physical range"), "{name}: {err}");
    }
}

#[test]
fn season_refuses_tmin_above_tmax_and_rain_beyond_the_monthly_record() {
    let dir = tempfile::tempdir().unwrap();
    let swapped = write_year(dir.path(), "SWAPPED.WTH", |_| {
        ["18.0", "13.0", "26.0", "0.0"]
    });
    let err = fails(&season_csv(&swapped));
    assert!(err.contains("TMIN 26 °C is above TMAX 13 °C"), "{err}");
    assert!(
        err.contains("2001 DOY 115"),
        "the first simulated day: {err}"
    );

    let flood = write_year(dir.path(), "FLOOD.WTH", |_| {
        ["18.0", "26.0", "13.0", "900.0"]
    });
    let err = fails(&season_csv(&flood));
    assert!(err.contains("FLOOD.WTH:17"), "{err}");
    assert!(err.contains("more than 10000 mm in 31 days"), "{err}");
}

#[test]
fn weather_summary_lists_impossible_values_and_fails_even_with_fill_missing() {
    let dir = tempfile::tempdir().unwrap();
    let f = write_year(dir.path(), "BAD.WTH", |doy| {
        if doy == 10 {
            ["18.0", "26.0", "13.0", "1e300"]
        } else {
            ordinary(doy)
        }
    });
    let err = failure(&["weather", "summary", f.to_str().unwrap(), "--fill-missing"]);
    assert!(err.contains("outside the physical bounds"), "{err}");
}

#[test]
fn weather_generate_refuses_out_of_range_parameters_naming_file_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let params = cropcrl_weather::wgen::WgenParams::ames().to_toml();
    let first = params.find("gamma_scale_mm = ").unwrap();
    let end = first + params[first..].find('\n').unwrap();
    let bad = format!(
        "{}gamma_scale_mm = 1e300{}",
        &params[..first],
        &params[end..]
    );
    let path = dir.path().join("huge.toml");
    std::fs::write(&path, bad).unwrap();
    let out = dir.path().join("w.WTH");
    let err = failure(&[
        "weather",
        "generate",
        "--params",
        path.to_str().unwrap(),
        "--years",
        "1",
        "--seed",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(err.contains("huge.toml"), "{err}");
    assert!(err.contains("months[0].gamma_scale_mm"), "{err}");
    assert!(!out.exists());
}
