//! `cropcrl weather fit | generate | perturb`: the command-line contract.

use assert_cmd::Command;
use cropcrl_weather::wth::{read_file, ReadOptions};
use predicates::prelude::PredicateBooleanExt;
use predicates::str::contains;
use std::path::{Path, PathBuf};

const WEATHER_DIR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/dssat/Weather"
);

fn cropcrl() -> Command {
    Command::cargo_bin("cropcrl").unwrap()
}

fn shared(name: &str) -> Option<PathBuf> {
    let p = Path::new(WEATHER_DIR).join(name);
    if p.is_file() {
        Some(p)
    } else {
        eprintln!("{} not found: test skipped", p.display());
        None
    }
}

fn generate(dir: &Path, name: &str, extra: &[&str]) -> PathBuf {
    let out = dir.join(name);
    cropcrl()
        .args([
            "weather", "generate", "--years", "2", "--seed", "42", "--out",
        ])
        .arg(&out)
        .args(extra)
        .assert()
        .success();
    out
}

#[test]
fn generate_writes_whole_years_of_embedded_ames_weather() {
    let dir = tempfile::tempdir().unwrap();
    let out = generate(dir.path(), "a.WTH", &[]);
    let s = read_file(&out, &ReadOptions::default()).unwrap();
    assert_eq!(s.days().len(), 365 * 2);
    assert_eq!((s.first_date().year, s.last_date().year), (2001, 2002));
    assert_eq!(s.site.code, "IUAF");
    assert!(s.site.name.contains("WGEN seed 42"), "{}", s.site.name);
    assert!(s
        .days()
        .iter()
        .all(|d| d.tmin_c <= d.tmax_c && d.rain_mm >= 0.0));
    let july: Vec<_> = s.days().iter().filter(|d| d.date.month() == 7).collect();
    let tmax = july.iter().map(|d| d.tmax_c).sum::<f64>() / july.len() as f64;
    assert!((20.0..40.0).contains(&tmax), "Ames July Tmax {tmax}");
}

#[test]
fn same_seed_same_file_other_seed_other_file() {
    let dir = tempfile::tempdir().unwrap();
    let a = std::fs::read(generate(dir.path(), "a.WTH", &[])).unwrap();
    let b = std::fs::read(generate(dir.path(), "b.WTH", &[])).unwrap();
    assert_eq!(a, b);
    let out = dir.path().join("c.WTH");
    cropcrl()
        .args([
            "weather", "generate", "--years", "2", "--seed", "43", "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    assert_ne!(a, std::fs::read(out).unwrap());
}

#[test]
fn generate_refuses_to_overwrite_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("w.WTH");
    std::fs::write(&out, "keep me").unwrap();
    cropcrl()
        .args([
            "weather", "generate", "--years", "1", "--seed", "1", "--out",
        ])
        .arg(&out)
        .assert()
        .failure()
        .stderr(contains("--force"));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "keep me");
    cropcrl()
        .args([
            "weather", "generate", "--years", "1", "--seed", "1", "--force", "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    assert!(read_file(&out, &ReadOptions::default()).is_ok());
}

#[test]
fn generate_csv_by_extension_and_rejects_unknown_ones() {
    let dir = tempfile::tempdir().unwrap();
    let out = generate(dir.path(), "w.csv", &[]);
    let text = std::fs::read_to_string(out).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("date,year,doy,srad_mj_m2,tmax_c,tmin_c,rain_mm")
    );
    assert_eq!(lines.count(), 730);
    cropcrl()
        .args([
            "weather", "generate", "--years", "1", "--seed", "1", "--out",
        ])
        .arg(dir.path().join("w.txt"))
        .assert()
        .failure()
        .stderr(contains(".WTH or .csv"));
}

#[test]
fn generate_scenario_pairs_with_baseline() {
    let dir = tempfile::tempdir().unwrap();
    let base = read_file(&generate(dir.path(), "b.WTH", &[]), &ReadOptions::default()).unwrap();
    let hot = read_file(
        &generate(dir.path(), "h.WTH", &["--scenario", "t+2,p-35"]),
        &ReadOptions::default(),
    )
    .unwrap();
    for (b, h) in base.days().iter().zip(hot.days()) {
        assert!((h.tmax_c - b.tmax_c - 2.0).abs() < 0.11, "{b:?} {h:?}");
        assert_eq!(
            b.rain_mm > 0.0,
            h.rain_mm > 0.0,
            "same wet days on {}",
            b.date
        );
        assert!((h.rain_mm - 0.65 * b.rain_mm).abs() <= 0.1, "{b:?} {h:?}");
    }
    assert!(hot.site.name.contains("scenario t+2,p-35"));
}

#[test]
fn bad_scenarios_and_years_are_clear_errors() {
    for (scenario, message) in [
        ("t+x", "not a number"),
        ("p-150", "cannot fall by 150 %"),
        ("q+1", "expected t"),
    ] {
        cropcrl()
            .args([
                "weather",
                "generate",
                "--years",
                "1",
                "--seed",
                "1",
                "--out",
                "x.WTH",
                "--scenario",
                scenario,
            ])
            .assert()
            .failure()
            .stderr(contains(message));
    }
    cropcrl()
        .args([
            "weather", "generate", "--years", "0", "--seed", "1", "--out", "x.WTH",
        ])
        .assert()
        .failure()
        .stderr(contains("--years"));
    assert!(!Path::new("x.WTH").exists());
}

#[test]
fn perturb_changes_every_day_and_reports_defects() {
    let Some(src) = shared("IUAF9901.WTH") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p.WTH");
    // IUAF9901 has TMIN = -99 on day 22: refused with its line unless --fill-missing
    cropcrl()
        .args(["weather", "perturb"])
        .arg(&src)
        .args(["--scenario", "t+2,p-35", "--out"])
        .arg(&out)
        .assert()
        .failure()
        .stderr(contains("IUAF9901.WTH:27"));
    cropcrl()
        .args(["weather", "perturb"])
        .arg(&src)
        .args(["--fill-missing", "--scenario", "t+2,p-35", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stderr(contains("repaired"));
    let base = read_file(&src, &ReadOptions::fill()).unwrap();
    let pert = read_file(&out, &ReadOptions::default()).unwrap();
    assert_eq!(base.days().len(), pert.days().len());
    for (b, p) in base.days().iter().zip(pert.days()) {
        assert!(
            (p.tmax_c - b.tmax_c - 2.0).abs() < 0.006 && (p.tmin_c - b.tmin_c - 2.0).abs() < 0.006
        );
        assert!((p.rain_mm - 0.65 * b.rain_mm).abs() < 0.006, "{b:?} {p:?}");
        assert_eq!(p.srad_mj_m2, b.srad_mj_m2);
    }
}

#[test]
fn fit_skips_defective_files_loudly_and_its_table_generates() {
    let names = [
        "IUAF8001.WTH",
        "IUAF8002.WTH",
        "IUAF8101.WTH",
        "IUAF8201.WTH",
        "IUAF9101.WTH",
    ];
    let Some(files) = names.iter().map(|n| shared(n)).collect::<Option<Vec<_>>>() else {
        return;
    };
    let short = &files[4];
    let dir = tempfile::tempdir().unwrap();
    let toml = dir.path().join("p.toml");
    cropcrl()
        .args(["weather", "fit"])
        .args(&files)
        .arg("--out")
        .arg(&toml)
        .assert()
        .success()
        .stderr(contains("skipped").and(contains("year 1980 already given by")))
        .stderr(contains("covers 1991-01-01 to 1991-10-02"))
        .stderr(contains("fitted WGEN to 3 year(s)"));
    let text = std::fs::read_to_string(&toml).unwrap();
    assert!(text.starts_with("# WGEN parameters"));
    assert!(text.contains("# Skipped:") && text.contains("IUAF9101.WTH: covers"));
    // the command that made the table, to rerun it
    let command = format!(
        "# Command: cropcrl weather fit {} --out {}\n",
        files
            .iter()
            .map(|f| f.display().to_string())
            .collect::<Vec<_>>()
            .join(" "),
        toml.display()
    );
    assert!(text.contains(&command), "{text}");
    let p = cropcrl_weather::wgen::WgenParams::from_toml(&text).unwrap();
    assert_eq!(p.years_fitted, vec![1980, 1981, 1982]);
    let out = dir.path().join("g.WTH");
    cropcrl()
        .args([
            "weather", "generate", "--years", "1", "--seed", "3", "--params",
        ])
        .arg(&toml)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    assert_eq!(
        read_file(&out, &ReadOptions::default())
            .unwrap()
            .days()
            .len(),
        365
    );
    // nothing usable: an error, not an empty table
    cropcrl()
        .args(["weather", "fit"])
        .arg(short)
        .arg("--out")
        .arg(dir.path().join("none.toml"))
        .assert()
        .failure()
        .stderr(contains("none of the 1 file(s) can be fitted"));
}

#[test]
fn help_explains_each_command() {
    for (cmd, words) in [
        ("fit", ["Markov chain", "SKIPPED", "--fill-missing"]),
        (
            "generate",
            ["embedded Ames", "same --seed", "paired seasons"],
        ),
        ("perturb", ["EMAX", "ERAIN", "--force"]),
    ] {
        let out = cropcrl()
            .args(["weather", cmd, "--help"])
            .assert()
            .success();
        let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
        for w in words {
            assert!(
                text.contains(w),
                "weather {cmd} --help lacks {w:?}:\n{text}"
            );
        }
    }
}
