//! Physically impossible weather, WGEN parameters and cultivar or ecotype parameters are
//! refused by the commands a user runs, with the file, line and field.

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
    let out = common::cropcrl(&["weather", "summary", f.to_str().unwrap(), "--fill-missing"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("outside the physical bounds"), "{err}");
    // the table and the defects write 1e300, not its 301 digits
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("Jan ") && text.contains(" 1e300 "), "{text}");
    assert!(
        text.contains("1e300 mm of rain from 2001-01-01 to 2001-01-10"),
        "{text}"
    );
    assert!(text.lines().all(|l| l.len() < 200), "{text}");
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
    assert!(
        err.contains("months[0].gamma_scale_mm: 1e300 must be a positive number"),
        "{err}"
    );
    assert!(!out.exists());
}

/// A genotype folder in `dir` holding DSSAT 4.8's MZCER048.CUL/.ECO with `edit` applied to the
/// line of `id` in the file named by `ext`; returns the folder and that line's number.
fn genotype_dir(
    dir: &Path,
    ext: &str,
    id: &str,
    edit: impl Fn(&str) -> String,
) -> (PathBuf, usize) {
    use cropcrl_crop::inputs::embedded_genotypes::{MZCER048_CUL, MZCER048_ECO};
    let folder = dir.join(format!("genotype-{ext}-{id}"));
    std::fs::create_dir_all(&folder).unwrap();
    let mut line = 0;
    for (name, text) in [("CUL", MZCER048_CUL), ("ECO", MZCER048_ECO)] {
        let mut out = String::new();
        for (i, l) in text.lines().enumerate() {
            if name == ext && l.starts_with(id) && line == 0 {
                line = i + 1;
                out.push_str(&edit(l));
            } else {
                out.push_str(l);
            }
            out.push('\n');
        }
        std::fs::write(folder.join(format!("MZCER048.{name}")), out).unwrap();
    }
    assert!(line > 0, "no {id} in MZCER048.{ext}");
    (folder, line)
}

#[test]
fn season_refuses_impossible_cultivar_and_ecotype_parameters_naming_file_line_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let ib1052 = "IB1052 DK 611               . IB0001 260.0 0.100 800.0 980.0  5.70 48.00";
    let cases: [(&str, &str, String, &str); 4] = [
        ("CUL", "IB1052", ib1052.replace("800.0", "-80.0"), "field P5: P5 -80 is outside"),
        ("CUL", "IB1052", ib1052.replace("48.00", " 0.00"), "field PHINT: PHINT 0 is outside"),
        ("CUL", "IB1052", ib1052.replace("980.0", " 9e99"), "field G2: G2 9e99 is outside"),
        (
            "ECO",
            "IB0001",
            "IB0001 GENERIC MIDWEST1   12.0 10.0  34.0  12.5   4.0   6.0   170.  4.2   0.85   6.0  15.0"
                .into(),
            "field TOPT: TOPT 10 °C must be above TBASE 12 °C",
        ),
    ];
    for (ext, id, replacement, words) in cases {
        let (folder, line) = genotype_dir(dir.path(), ext, id, |l| {
            assert!(l.starts_with(id));
            replacement.clone()
        });
        let err = failure(&[
            "season",
            "--wgen-seed",
            "3",
            "--genotype-dir",
            folder.to_str().unwrap(),
            "--cultivar",
            "IB1052",
        ]);
        assert!(
            err.contains(&format!("MZCER048.{ext}:{line}: {words}")),
            "{err}"
        );
    }
    // DSSAT's own file writes IB0067 on two lines with other values: which one is ambiguous
    let (folder, _) = genotype_dir(dir.path(), "CUL", "IB1052", str::to_string);
    let err = failure(&[
        "season",
        "--wgen-seed",
        "3",
        "--genotype-dir",
        folder.to_str().unwrap(),
        "--cultivar",
        "IB0067",
    ]);
    assert!(
        err.contains("field VAR#: cultivar IB0067 is also on line"),
        "{err}"
    );
    // the unedited file runs IB1052
    let text = ok(&[
        "season",
        "--wgen-seed",
        "3",
        "--genotype-dir",
        folder.to_str().unwrap(),
        "--cultivar",
        "IB1052",
        "--format",
        "csv",
    ]);
    assert!(text.contains("matured"), "{text}");
}
