//! `cropcrl weather summary` on real and synthetic `.WTH` files.

use assert_cmd::Command;
use predicates::prelude::*;
use std::path::PathBuf;

fn weather(name: &str) -> Option<PathBuf> {
    let p = PathBuf::from(format!(
        "{}/../../../shared/data/dssat/Weather/{name}",
        env!("CARGO_MANIFEST_DIR")
    ));
    p.is_file().then_some(p).or_else(|| {
        eprintln!("shared weather not found: skipped");
        None
    })
}

fn summary() -> Command {
    let mut c = Command::cargo_bin("cropcrl").unwrap();
    c.args(["weather", "summary"]);
    c
}

#[test]
fn clean_file_prints_the_monthly_table_and_exits_0() {
    let Some(f) = weather("IUAF8001.WTH") else {
        return;
    };
    summary()
        .arg(&f)
        .assert()
        .success()
        .stdout(predicate::str::contains("366 records, 1980 DOY 1"))
        // January 1980: mean TMAX -2.0, TMIN -10.4, SRAD 5.0, 28.7 mm on 8 wet days.
        .stdout(predicate::str::contains(
            "Jan      31    -2.0   -10.4      5.0     28.7       8.0        0",
        ))
        .stdout(predicate::str::contains("defects: 0 (0 stop reading"));
}

#[test]
fn defective_file_lists_defects_and_exits_1_unless_filled() {
    let Some(f) = weather("IUAF9701.WTH") else {
        return;
    };
    summary()
        .arg(&f)
        .assert()
        .code(1)
        .stdout(predicate::str::contains(
            "IUAF9701.WTH:142: duplicate day 1997 DOY 200 (1997-07-19): already on line 141",
        ))
        .stdout(predicate::str::contains(
            "IUAF9701.WTH:144: gap: no record for 1997 DOY 202",
        ))
        .stderr(predicate::str::contains("rerun with --fill-missing"));
    summary()
        .arg(&f)
        .arg("--fill-missing")
        .assert()
        .success()
        .stdout(predicate::str::contains("repairs: 6"))
        .stdout(predicate::str::contains(
            "TMAX on 1997 DOY 202 (1997-07-21) = 33.35, interpolated",
        ));
}

#[test]
fn json_lists_months_defects_and_repairs() {
    let Some(f) = weather("IUAF9901.WTH") else {
        return;
    };
    let out = summary()
        .arg(&f)
        .args(["--fill-missing", "--format", "json"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    assert_eq!(v["months"].as_array().unwrap().len(), 12);
    assert_eq!(v["months"][0]["days"], 31);
    let kinds: Vec<&str> = v["defects"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["kind"].as_str().unwrap())
        .collect();
    assert_eq!(
        kinds,
        [
            "missing_value",
            "commented_out_record",
            "commented_out_record"
        ]
    );
    assert_eq!(v["defects"][0]["line"], 27);
    assert_eq!(v["repairs"].as_array().unwrap().len(), 1);
}

#[test]
fn csv_has_one_row_per_month_and_defects_on_stderr() {
    let Some(f) = weather("IUAF9401.WTH") else {
        return;
    };
    let a = summary().arg(&f).args(["--format", "csv"]).assert().code(1);
    let out = String::from_utf8(a.get_output().stdout.clone()).unwrap();
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 13);
    assert!(lines[0].starts_with("month,days,complete_months,tmax_mean_c"));
    // June 1994 has 4 blank rain fields (DOY 177, 178, 180, 181), July 4 more.
    assert!(lines[6].starts_with("6,30,0,27.200,"), "{}", lines[6]);
    assert!(lines[6].ends_with(",4"), "{}", lines[6]);
    assert!(lines[7].ends_with(",4"), "{}", lines[7]);
    assert!(lines[5].starts_with("5,31,1,"), "{}", lines[5]);
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(err.contains("defect: "), "{err}");
    assert!(
        err.contains("IUAF9401.WTH:62: field RAIN is blank on 1994 DOY 177"),
        "{err}"
    );
}

#[test]
fn unreadable_and_malformed_files_are_clear_errors() {
    summary()
        .arg("/nonexistent/NONE.WTH")
        .assert()
        .code(1)
        .stderr(predicate::str::contains(
            "/nonexistent/NONE.WTH: cannot read file",
        ));
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("BAD.WTH");
    std::fs::write(
        &f,
        "*WEATHER: X\n@ INSI      LAT     LONG  ELEV\n  XXXX   42.000   93.000   300\n@DATE  SRAD  TMAX  TMIN  RAIN\n01001   3.2  abc   -5.0   0.0\n",
    )
    .unwrap();
    summary()
        .arg(&f)
        .assert()
        .code(1)
        .stderr(predicate::str::contains(
            "BAD.WTH:5: field TMAX: cannot read \"abc\" as a number",
        ));
}

#[test]
fn help_explains_the_repairs_and_exit_status() {
    summary()
        .arg("--help")
        .assert()
        .success()
        .stdout(predicate::str::contains("--fill-missing"))
        .stdout(predicate::str::contains("Exit status"))
        .stdout(predicate::str::contains("missing RAIN -> 0 mm"));
}
