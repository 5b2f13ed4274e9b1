//! `.WTH` reading, writing, defects and repairs on the real shared files and synthetic ones.

use cropcrl_weather::defects::{inspect_file, inspect_str, DefectKind};
use cropcrl_weather::repair::{FillMethod, RepairAction};
use cropcrl_weather::wth::{
    parse_str, parse_str_reporting, read_file, read_file_reporting, write_string, ReadOptions,
};
use cropcrl_weather::Date;
use dssat_format::FormatError;
use std::path::{Path, PathBuf};

fn weather_dir() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/dssat/Weather"
    ))
}

fn wth(name: &str) -> PathBuf {
    weather_dir().join(name)
}

fn shared_available() -> bool {
    let ok = weather_dir().is_dir();
    if !ok {
        eprintln!(
            "shared data not found at {}: skipped",
            weather_dir().display()
        );
    }
    ok
}

fn day(year: i32, doy: u16) -> Date {
    Date::new(year, doy).unwrap()
}

fn all_files() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(weather_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "WTH"))
        .collect();
    v.sort();
    v
}

#[test]
fn every_shared_file_parses_with_fill_and_clean_ones_without() {
    if !shared_available() {
        return;
    }
    let defective = ["IUAF9201", "IUAF9401", "IUAF9701", "IUAF9901"];
    let files = all_files();
    assert_eq!(files.len(), 20);
    for f in files {
        let stem = f.file_stem().unwrap().to_str().unwrap().to_string();
        let (s, repairs) = read_file_reporting(&f, &ReadOptions::fill())
            .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        let year = 1900 + stem[4..6].parse::<i32>().unwrap();
        assert_eq!(s.first_date().year, year, "{stem}");
        assert!(s.days().len() > 150, "{stem}");
        let strict = read_file(&f, &ReadOptions::default());
        if defective.contains(&stem.as_str()) {
            assert!(!repairs.is_empty(), "{stem}");
            let e = strict.expect_err(&stem);
            assert!(e.to_string().contains(&stem), "{e}");
        } else {
            assert!(repairs.is_empty(), "{stem}: {repairs:?}");
            assert_eq!(strict.unwrap(), s, "{stem}");
        }
    }
}

#[test]
fn clean_file_values_and_site() {
    if !shared_available() {
        return;
    }
    let s = read_file(&wth("IUAF8001.WTH"), &ReadOptions::default()).unwrap();
    assert_eq!(s.site.code, "IUAF");
    assert_eq!(s.site.name, "I.S.U. Agron Farm, Story Co., IA");
    assert_eq!(
        (s.site.lat_deg, s.site.long_deg, s.site.elev_m),
        (42.02, 93.8, 0.0)
    );
    assert_eq!((s.site.tav_c, s.site.amp_c), (Some(9.1), Some(15.5)));
    assert_eq!(s.site.co2_ppm, None);
    assert_eq!(s.days().len(), 366); // 1980 is a leap year
    let d = s.get(day(1980, 1)).unwrap();
    assert_eq!(
        (d.srad_mj_m2, d.tmax_c, d.tmin_c, d.rain_mm),
        (1.8, -0.5, -3.8, 0.0)
    );
    assert_eq!(s.last_date(), day(1980, 366));
}

#[test]
fn shared_files_round_trip_exactly() {
    if !shared_available() {
        return;
    }
    for f in all_files() {
        let s = read_file(&f, &ReadOptions::fill()).unwrap();
        let text = write_string(&s);
        let back = parse_str(&text, Path::new("rewritten.WTH"), &ReadOptions::default())
            .unwrap_or_else(|e| panic!("{}: {e}\n{text}", f.display()));
        assert_eq!(back, s, "{}", f.display());
    }
    // Two-decimal TMIN of IUAF9401 is kept.
    let s = read_file(&wth("IUAF9401.WTH"), &ReadOptions::fill()).unwrap();
    assert_eq!(s.get(day(1994, 121)).unwrap().tmin_c, 0.21);
    assert!(write_string(&s).contains("\n94121  14.7  11.7  0.21   0.0\n"));
}

#[test]
fn iuaf9401_blank_rain_fields_are_located() {
    if !shared_available() {
        return;
    }
    let f = wth("IUAF9401.WTH");
    let e = read_file(&f, &ReadOptions::default()).unwrap_err();
    assert!(
        matches!(&e, FormatError::Blank { field, at } if field == "RAIN" && at.line == 62),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("IUAF9401.WTH:62: field RAIN is blank"),
        "{e}"
    );
    let defects = inspect_file(&f).unwrap();
    let blank: Vec<(usize, Date)> = defects
        .iter()
        .filter_map(|d| match d.kind {
            DefectKind::BlankField {
                date,
                field: "RAIN",
            } => Some((d.at.line, date)),
            _ => None,
        })
        .collect();
    assert_eq!(blank.len(), 10, "{defects:#?}");
    assert_eq!(blank[0], (62, day(1994, 177)));
    assert_eq!(blank[9], (169, day(1994, 284)));
    // TAV/AMP = -99 and the partial year are reported too.
    assert!(defects
        .iter()
        .any(|d| d.kind == DefectKind::SiteValueMissing { field: "TAV" } && d.at.line == 4));
    let (s, repairs) = read_file_reporting(&f, &ReadOptions::fill()).unwrap();
    assert_eq!(s.get(day(1994, 177)).unwrap().rain_mm, 0.0);
    let rain_fills = repairs
        .iter()
        .filter(|r| {
            matches!(
                r.action,
                RepairAction::FilledValue {
                    field: "RAIN",
                    method: FillMethod::Zero,
                    ..
                }
            )
        })
        .count();
    assert_eq!(rain_fills, 10);
    // and SRAD 0.0 on DOY 295 is raised to 0.1 MJ/m2, as DSSAT does
    assert_eq!(repairs.len(), 11, "{repairs:#?}");
    assert!(repairs.iter().any(|r| r.date == day(1994, 295)
        && r.action
            == RepairAction::FilledValue {
                field: "SRAD",
                value: 0.1,
                method: FillMethod::DssatMinimum
            }));
    assert_eq!(s.get(day(1994, 295)).unwrap().srad_mj_m2, 0.1);
}

#[test]
fn iuaf9701_duplicate_day_200_and_absent_day_202() {
    if !shared_available() {
        return;
    }
    let f = wth("IUAF9701.WTH");
    let e = read_file(&f, &ReadOptions::default()).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.starts_with(&format!(
            "{}:142: field DATE: duplicate day 1997 DOY 200",
            f.display()
        )),
        "{msg}"
    );
    let defects = inspect_file(&f).unwrap();
    let kinds: Vec<(usize, &DefectKind)> = defects.iter().map(|d| (d.at.line, &d.kind)).collect();
    assert!(kinds.contains(&(
        142,
        &DefectKind::DuplicateDay {
            date: day(1997, 200),
            first_line: 141
        }
    )));
    assert!(kinds.contains(&(
        144,
        &DefectKind::Gap {
            first: day(1997, 202),
            last: day(1997, 202)
        }
    )));
    let (s, repairs) = read_file_reporting(&f, &ReadOptions::fill()).unwrap();
    // The first record of DOY 200 is kept (SRAD 11.3, TMIN 19.0), as DSSAT does.
    let d200 = s.get(day(1997, 200)).unwrap();
    assert_eq!(
        (d200.srad_mj_m2, d200.tmin_c, d200.rain_mm),
        (11.3, 19.0, 0.0)
    );
    // DOY 202 is interpolated between 201 (8.2 35.1 20.3) and 203 (8.5 31.6 19.5); rain 0.
    let d202 = s.get(day(1997, 202)).unwrap();
    assert!((d202.srad_mj_m2 - 8.35).abs() < 1e-9);
    assert!((d202.tmax_c - 33.35).abs() < 1e-9);
    assert!((d202.tmin_c - 19.9).abs() < 1e-9);
    assert_eq!(d202.rain_mm, 0.0);
    assert!(repairs.iter().any(
        |r| r.action == RepairAction::DroppedDuplicate { kept_line: 141 } && r.at.line == 142
    ));
    assert!(repairs
        .iter()
        .any(|r| r.action == RepairAction::InsertedDay && r.date == day(1997, 202)));
    assert_eq!(repairs.len(), 1 + 1 + 4, "{repairs:#?}");
}

#[test]
fn short_files_report_the_last_day_but_read_fine() {
    if !shared_available() {
        return;
    }
    for (name, year, last) in [
        ("IUAF9101.WTH", 1991, 275),
        ("IUAF9301.WTH", 1993, 284),
        ("IUAF9501.WTH", 1995, 278),
    ] {
        let f = wth(name);
        let s = read_file(&f, &ReadOptions::default()).unwrap();
        assert_eq!(s.last_date(), day(year, last), "{name}");
        let defects = inspect_file(&f).unwrap();
        let end = defects
            .iter()
            .find(|d| matches!(d.kind, DefectKind::EndsBeforeDec31 { .. }))
            .unwrap_or_else(|| panic!("{name}: {defects:#?}"));
        assert_eq!(
            end.kind,
            DefectKind::EndsBeforeDec31 {
                last: day(year, last)
            }
        );
        assert!(
            end.to_string()
                .contains(&format!("series ends on {year} DOY {last}")),
            "{end}"
        );
        assert!(!end.kind.blocks_reading());
    }
}

#[test]
fn iuaf9501_tav_amp_missing() {
    if !shared_available() {
        return;
    }
    let f = wth("IUAF9501.WTH");
    let s = read_file(&f, &ReadOptions::default()).unwrap();
    assert_eq!((s.site.tav_c, s.site.amp_c), (None, None));
    assert_eq!(s.site.refht_m, Some(2.0));
    let defects = inspect_file(&f).unwrap();
    let site: Vec<String> = defects
        .iter()
        .filter(|d| matches!(d.kind, DefectKind::SiteValueMissing { .. }))
        .map(|d| d.to_string())
        .collect();
    assert_eq!(
        site,
        [
            format!("{}:4: site field TAV is -99 (missing)", f.display()),
            format!("{}:4: site field AMP is -99 (missing)", f.display())
        ]
    );
}

#[test]
fn iuaf9901_commented_records_and_missing_tmin() {
    if !shared_available() {
        return;
    }
    let f = wth("IUAF9901.WTH");
    let e = read_file(&f, &ReadOptions::default()).unwrap_err();
    assert!(
        matches!(&e, FormatError::MissingValue { field, at, .. } if field == "TMIN" && at.line == 27),
        "{e}"
    );
    let defects = inspect_file(&f).unwrap();
    let commented: Vec<(usize, &DefectKind)> = defects
        .iter()
        .filter(|d| matches!(d.kind, DefectKind::CommentedOutRecord { .. }))
        .map(|d| (d.at.line, &d.kind))
        .collect();
    assert_eq!(
        commented,
        [
            (
                283,
                &DefectKind::CommentedOutRecord {
                    date: day(1999, 276),
                    replaced: true
                }
            ),
            (
                284,
                &DefectKind::CommentedOutRecord {
                    date: day(1999, 277),
                    replaced: true
                }
            ),
        ]
    );
    let (s, repairs) = read_file_reporting(&f, &ReadOptions::fill()).unwrap();
    // TMIN DOY 22 between DOY 21 (-4.9) and 23 (-1.8).
    assert!((s.get(day(1999, 22)).unwrap().tmin_c - (-3.35)).abs() < 1e-9);
    assert_eq!(repairs.len(), 1);
    // The active records of DOY 276/277 are used, not the commented ones.
    assert_eq!(s.get(day(1999, 276)).unwrap().tmax_c, 6.7);
    assert_eq!(s.days().len(), 365);
}

#[test]
fn iuaf9201_has_a_gap_at_doy_100() {
    if !shared_available() {
        return;
    }
    let f = wth("IUAF9201.WTH");
    let e = read_file(&f, &ReadOptions::default()).unwrap_err();
    assert!(
        e.to_string()
            .contains("IUAF9201.WTH:15: field DATE: gap: no record for 1992 DOY 100"),
        "{e}"
    );
    let s = read_file(&f, &ReadOptions::fill()).unwrap();
    assert_eq!(s.get(day(1992, 100)).unwrap().tmax_c, 11.7);
    assert_eq!(s.site.code, "AMES");
}

// ---- synthetic files ----

const HEAD: &str = "*WEATHER DATA : TEST\n\n@ INSI      LAT     LONG  ELEV   TAV   AMP REFHT WNDHT\n  TEST   42.000   93.000   300   9.0  15.0  2.0   3.0\n@DATE  SRAD  TMAX  TMIN  RAIN\n";

fn synth(body: &str) -> String {
    format!("{HEAD}{body}")
}

fn strict(body: &str) -> Result<cropcrl_weather::WeatherSeries, FormatError> {
    parse_str(&synth(body), Path::new("T.WTH"), &ReadOptions::default())
}

#[test]
fn truncated_line_is_located() {
    let e = strict("01001   3.2  -1.0  -5.0   0.0\n01002   3.2\n").unwrap_err();
    assert_eq!(
        e.to_string(),
        "T.WTH:7: field TMAX is blank (no value under its header)"
    );
}

#[test]
fn non_numeric_value_is_an_error_even_with_fill() {
    let body = "01001   3.2  -1.0  -5.0   0.0\n01002   3.2  abc   -5.0   0.0\n";
    let e = strict(body).unwrap_err();
    assert_eq!(
        e.to_string(),
        "T.WTH:7: field TMAX: cannot read \"abc\" as a number"
    );
    let e = parse_str(&synth(body), Path::new("T.WTH"), &ReadOptions::fill()).unwrap_err();
    assert!(matches!(e, FormatError::NotANumber { .. }));
}

#[test]
fn missing_column_is_located_at_the_header() {
    let text = HEAD.replace("  RAIN", "") + "01001   3.2  -1.0  -5.0\n";
    let e = parse_str(&text, Path::new("T.WTH"), &ReadOptions::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "T.WTH:5: required column RAIN is not in the header"
    );
}

#[test]
fn columns_are_found_by_name_in_any_order_with_optional_ones() {
    let text = HEAD.replace(
        "@DATE  SRAD  TMAX  TMIN  RAIN\n",
        "@DATE  RAIN  TMIN  TMAX  SRAD  WIND\n01001   1.5  -5.0  -1.0   3.2   -99\n01002   0.0  -4.0   2.0   4.0 120.0\n",
    );
    let s = parse_str(&text, Path::new("T.WTH"), &ReadOptions::default()).unwrap();
    let d = s.days()[0];
    assert_eq!(
        (d.srad_mj_m2, d.tmax_c, d.tmin_c, d.rain_mm, d.wind_km_d),
        (3.2, -1.0, -5.0, 1.5, None)
    );
    assert_eq!(s.days()[1].wind_km_d, Some(120.0));
    assert_eq!(s.first_date(), day(2001, 1));
}

#[test]
fn seven_digit_dates() {
    let text = HEAD.replace("@DATE", "@  DATE");
    let text = text + "1985001   3.2  -1.0  -5.0   0.0\n1985002   3.3  -1.0  -5.0   0.0\n";
    let s = parse_str(&text, Path::new("T.WTH"), &ReadOptions::default()).unwrap();
    assert_eq!(s.last_date(), day(1985, 2));
}

#[test]
fn dates_out_of_order() {
    let body = "01001   3.2  -1.0  -5.0   0.0\n01003   3.0  -1.0  -5.0   0.0\n01002   3.1  -1.0  -5.0   0.0\n";
    let e = strict(body).unwrap_err();
    assert!(
        e.to_string().starts_with(
            "T.WTH:8: field DATE: day 2001 DOY 2 (2001-01-02) out of order: comes after 2001 DOY 3"
        ),
        "{e}"
    );
    let (s, repairs) =
        parse_str_reporting(&synth(body), Path::new("T.WTH"), &ReadOptions::fill()).unwrap();
    assert_eq!(
        s.days().iter().map(|d| d.srad_mj_m2).collect::<Vec<_>>(),
        [3.2, 3.1, 3.0]
    );
    assert_eq!(repairs.len(), 1);
    assert_eq!(repairs[0].action, RepairAction::Reordered);
    assert_eq!(repairs[0].at.line, 8);
}

#[test]
fn gaps_are_errors_then_interpolated_on_request() {
    let body = "01001   3.0  -1.0  -5.0   0.0\n01004   6.0   2.0  -2.0   1.0\n";
    let e = strict(body).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("T.WTH:7: field DATE: gap: no records for 2 days, 2001 DOY 2"),
        "{e}"
    );
    let (s, repairs) =
        parse_str_reporting(&synth(body), Path::new("T.WTH"), &ReadOptions::fill()).unwrap();
    assert_eq!(
        s.days().iter().map(|d| d.srad_mj_m2).collect::<Vec<_>>(),
        [3.0, 4.0, 5.0, 6.0]
    );
    assert_eq!(
        s.days().iter().map(|d| d.rain_mm).collect::<Vec<_>>(),
        [0.0, 0.0, 0.0, 1.0]
    );
    // 2 inserted days x (1 insertion + 4 fills).
    assert_eq!(repairs.len(), 10);
    let defects = inspect_str(&synth(body), Path::new("T.WTH")).unwrap();
    assert!(defects.iter().any(|d| d.kind
        == DefectKind::Gap {
            first: day(2001, 2),
            last: day(2001, 3)
        }));
}

#[test]
fn duplicate_keeps_first_and_missing_at_ends_copies_nearest() {
    let body = "01001   -99  -1.0  -5.0   0.0\n01002   3.0  -1.0  -5.0   0.0\n01002   9.0  -1.0  -5.0   0.0\n01003   4.0  -1.0   -99   0.0\n";
    let e = strict(body).unwrap_err();
    assert_eq!(
        e.to_string(),
        "T.WTH:6: field SRAD: value -99 is missing (-99)"
    );
    let (s, repairs) =
        parse_str_reporting(&synth(body), Path::new("T.WTH"), &ReadOptions::fill()).unwrap();
    let v: Vec<(f64, f64)> = s.days().iter().map(|d| (d.srad_mj_m2, d.tmin_c)).collect();
    assert_eq!(v, [(3.0, -5.0), (3.0, -5.0), (4.0, -5.0)]);
    assert_eq!(repairs.len(), 3, "{repairs:#?}");
    assert!(repairs.iter().any(|r| matches!(
        r.action,
        RepairAction::FilledValue {
            field: "SRAD",
            method: FillMethod::Nearest,
            ..
        }
    ) && r.at.line == 6));
    assert!(repairs
        .iter()
        .any(|r| r.action == RepairAction::DroppedDuplicate { kept_line: 7 } && r.at.line == 8));
}

#[test]
fn no_headers_or_records_are_structure_errors() {
    let e = parse_str("*WEATHER\n", Path::new("E.WTH"), &ReadOptions::default()).unwrap_err();
    assert!(e.to_string().starts_with("E.WTH: no site line"), "{e}");
    let e = parse_str(HEAD, Path::new("E.WTH"), &ReadOptions::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "E.WTH:5: no daily records after the @DATE header"
    );
    let e = strict("01366   3.2  -1.0  -5.0   0.0\n").unwrap_err();
    assert!(
        e.to_string()
            .contains("T.WTH:6: field DATE: \"01366\": day of year 366 does not exist in 2001"),
        "{e}"
    );
}

#[test]
fn unreadable_file_names_the_path() {
    let e = read_file(Path::new("/nonexistent/X.WTH"), &ReadOptions::default()).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("/nonexistent/X.WTH: cannot read file"),
        "{e}"
    );
}

#[test]
fn iuaf9601_notes_after_the_last_column_are_reported() {
    if !shared_available() {
        return;
    }
    let f = wth("IUAF9601.WTH");
    let s = read_file(&f, &ReadOptions::default()).unwrap();
    assert_eq!(s.get(day(1996, 277)).unwrap().tmin_c, 0.1);
    let notes: Vec<String> = inspect_file(&f)
        .unwrap()
        .into_iter()
        .filter(|d| matches!(d.kind, DefectKind::TrailingNote { .. }))
        .map(|d| d.to_string())
        .collect();
    assert_eq!(notes.len(), 2, "{notes:?}");
    assert!(notes[0].ends_with(":154: note after the last column on 1996 DOY 277 (1996-10-03), ignored: \"NOTE: TMIN ACTUALLY -1.9\""), "{}", notes[0]);
}

#[test]
fn iuaf8002_annotated_original_records_are_listed() {
    if !shared_available() {
        return;
    }
    let f = wth("IUAF8002.WTH");
    let defects = inspect_file(&f).unwrap();
    let lines: Vec<usize> = defects.iter().map(|d| d.at.line).collect();
    assert_eq!(
        lines,
        [120, 126, 199, 209, 217, 219, 221, 223, 225],
        "{defects:#?}"
    );
    assert_eq!(
        defects[0].kind,
        DefectKind::CommentedOutRecord {
            date: day(1980, 115),
            replaced: true
        }
    );
    // The active record (45 mm of rain) is read, the original in the comment is not.
    let s = read_file(&f, &ReadOptions::default()).unwrap();
    assert_eq!(s.get(day(1980, 115)).unwrap().rain_mm, 45.0);
}

#[test]
fn inventory_of_the_shared_files() {
    if !shared_available() {
        return;
    }
    // Every defect of every shared file, as (line, kind): a change in reading shows up here.
    let expected: &[(&str, &[(usize, &str)])] = &[
        ("IUAF9101.WTH", &[(280, "ends_before_dec31")]),
        (
            "IUAF9201.WTH",
            &[
                (8, "repeated_record"),
                (8, "starts_after_jan1"),
                (15, "gap"),
                (228, "ends_before_dec31"),
            ],
        ),
        (
            "IUAF9301.WTH",
            &[
                (6, "repeated_record"),
                (6, "starts_after_jan1"),
                (188, "ends_before_dec31"),
            ],
        ),
        (
            "IUAF9501.WTH",
            &[
                (4, "site_value_missing"),
                (4, "site_value_missing"),
                (78, "implausible_value"),
                (79, "implausible_value"),
                (80, "implausible_value"),
                (84, "implausible_value"),
                (85, "implausible_value"),
                (86, "implausible_value"),
                (87, "implausible_value"),
                (88, "implausible_value"),
                (89, "implausible_value"),
                (102, "implausible_value"),
                (104, "implausible_value"),
                (105, "implausible_value"),
                (129, "implausible_value"),
                (135, "implausible_value"),
                (136, "implausible_value"),
                (150, "implausible_value"),
                (151, "implausible_value"),
                (153, "implausible_value"),
                (154, "implausible_value"),
                (155, "implausible_value"),
                (158, "implausible_value"),
                (159, "implausible_value"),
                (283, "ends_before_dec31"),
            ],
        ),
        (
            "IUAF9601.WTH",
            &[
                (6, "starts_after_jan1"),
                (154, "trailing_note"),
                (159, "trailing_note"),
                (221, "ends_before_dec31"),
            ],
        ),
        (
            "IUAF9701.WTH",
            &[
                (6, "starts_after_jan1"),
                (142, "duplicate_day"),
                (144, "gap"),
                (147, "implausible_value"),
                (147, "implausible_value"),
                (182, "implausible_value"),
                (186, "implausible_value"),
                (186, "implausible_value"),
                (241, "implausible_value"),
                (252, "ends_before_dec31"),
            ],
        ),
        ("IUAF8501.WTH", &[(65, "implausible_value")]),
        (
            "IUAF9901.WTH",
            &[
                (27, "missing_value"),
                (283, "commented_out_record"),
                (284, "commented_out_record"),
            ],
        ),
    ];
    for f in all_files() {
        let name = f.file_name().unwrap().to_str().unwrap().to_string();
        let got: Vec<(usize, &str)> = inspect_file(&f)
            .unwrap()
            .iter()
            .map(|d| (d.at.line, d.kind.code()))
            .collect();
        match expected.iter().find(|e| e.0 == name) {
            Some((_, want)) => assert_eq!(got, *want, "{name}"),
            None if name == "IUAF9401.WTH" => {
                assert_eq!(got.len(), 14, "{name}: {got:?}");
                assert_eq!(got.iter().filter(|g| g.1 == "blank_field").count(), 10);
            }
            None if name == "IUAF8002.WTH" => {
                assert!(got.iter().all(|g| g.1 == "commented_out_record"), "{got:?}")
            }
            None => assert!(got.is_empty(), "{name}: {got:?}"),
        }
    }
}

#[test]
fn filler_runs_and_copied_months_are_found() {
    if !shared_available() {
        return;
    }
    let d = inspect_file(&wth("IUAF9301.WTH")).unwrap();
    let rep = d
        .iter()
        .find(|d| d.kind.code() == "repeated_record")
        .unwrap();
    assert_eq!(
        rep.kind,
        DefectKind::RepeatedRecord {
            first: day(1993, 102),
            last: day(1993, 113),
            days: 12
        }
    );
    let a = read_file(&wth("IUAF9001.WTH"), &ReadOptions::default()).unwrap();
    let b = read_file(&wth("IUAF9101.WTH"), &ReadOptions::default()).unwrap();
    assert_eq!(cropcrl_weather::defects::copied_runs(&a, &b, 5), [(1, 92)]);
    let c = read_file(&wth("IUAF8101.WTH"), &ReadOptions::default()).unwrap();
    assert!(cropcrl_weather::defects::copied_runs(&a, &c, 5).is_empty());
}

#[test]
fn implausible_values_are_reported_not_changed() {
    if !shared_available() {
        return;
    }
    // IUAF9501: TMIN about -46 °C on 22 days of March-May (DSSAT runs with them).
    let f = wth("IUAF9501.WTH");
    let d: Vec<String> = inspect_file(&f)
        .unwrap()
        .iter()
        .filter(|d| d.kind.code() == "implausible_value")
        .map(|d| d.to_string())
        .collect();
    assert_eq!(d.len(), 22);
    assert!(
        d[0].ends_with(":78: implausible TMIN on 1995 DOY 73 (1995-03-14): TMAX 13.3 - TMIN -46.6 = 59.9 °C, more than 35 °C in a day"),
        "{}",
        d[0]
    );
    let s = read_file(&f, &ReadOptions::default()).unwrap();
    assert_eq!(s.get(day(1995, 73)).unwrap().tmin_c, -46.6);
    // IUAF9701: TMAX 66.3 °C on DOY 245; IUAF8501: TMIN above TMAX on DOY 60.
    let d = inspect_file(&wth("IUAF9701.WTH")).unwrap();
    assert!(d
        .iter()
        .any(|d| d.at.line == 186 && d.to_string().ends_with("TMAX 66.3 °C is beyond ±50 °C")));
    let d = inspect_file(&wth("IUAF8501.WTH")).unwrap();
    assert_eq!(
        d[0].to_string().rsplit(": ").next().unwrap(),
        "TMIN 10.5 is above TMAX 2.2 (a simulation that reaches this day stops)"
    );
}

#[test]
fn dos_end_of_file_mark_and_unknown_elevation_are_read_past() {
    let text = "*WEATHER : WAIPIO\n@ INSI      LAT     LONG  ELEV   TAV   AMP REFHT WNDHT\n  IBWA    21.00   158.00   -99   -99   -99   -99   -99\n@DATE  SRAD  TMAX  TMIN  RAIN\n83326  15.5  28.0  18.0   0.0\n83327  16.5  27.0  17.0   2.0\n\u{1a}";
    let s = cropcrl_weather::wth::parse_str(
        text,
        std::path::Path::new("T.WTH"),
        &cropcrl_weather::wth::ReadOptions::default(),
    )
    .unwrap();
    assert_eq!(s.days().len(), 2);
    assert_eq!(s.site.elev_m, 0.0);
    assert_eq!(s.days()[1].rain_mm, 2.0);
}
