//! `cropcrl season`, `cropcrl season --batch`, `--filex` and `cropcrl validate` as a user runs them.

use assert_cmd::Command;
use std::path::PathBuf;

fn cropcrl() -> Command {
    Command::cargo_bin("cropcrl").unwrap()
}

fn shared(rel: &str) -> Option<PathBuf> {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/")).join(rel);
    p.exists().then_some(p)
}

fn stdout_of(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn season_runs_on_embedded_defaults_and_formats_agree() {
    let text = stdout_of(cropcrl().args(["season", "--wgen-seed", "3", "--fert", "0:150"]));
    assert!(text.contains("status           matured"), "{text}");
    let json: serde_json::Value = serde_json::from_str(&stdout_of(cropcrl().args([
        "season",
        "--wgen-seed",
        "3",
        "--fert",
        "0:150",
        "--format",
        "json",
    ])))
    .unwrap();
    let csv = stdout_of(cropcrl().args([
        "season",
        "--wgen-seed",
        "3",
        "--fert",
        "0:150",
        "--format",
        "csv",
    ]));
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let values: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| values[header.iter().position(|h| *h == name).unwrap()];
    let y: f64 = col("yield_kg_ha").parse().unwrap();
    assert!((y - json["yield_kg_ha"].as_f64().unwrap()).abs() < 0.51);
    assert!(y > 1000.0, "a fertilized season should yield, got {y}");
    assert_eq!(col("status"), "matured");
    assert_eq!(json["n_applied_kg_ha"].as_f64().unwrap(), 150.0);
}

#[test]
fn more_nitrogen_gives_more_yield_on_the_same_weather() {
    let run = |fert: &str| -> f64 {
        let v: serde_json::Value = serde_json::from_str(&stdout_of(cropcrl().args([
            "season",
            "--wgen-seed",
            "11",
            "--fert",
            fert,
            "--format",
            "json",
        ])))
        .unwrap();
        v["yield_kg_ha"].as_f64().unwrap()
    };
    let (y0, y150) = (run("none"), run("0:150"));
    assert!(y150 > y0 * 1.3, "0 N {y0} vs 150 N {y150}");
}

#[test]
fn daily_output_refuses_to_clobber_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let daily = dir.path().join("daily.csv");
    let d = daily.to_str().unwrap();
    stdout_of(cropcrl().args(["season", "--daily", d]));
    let first = std::fs::read_to_string(&daily).unwrap();
    assert!(first.starts_with("date,year,doy,dap,istage"));
    assert!(first.lines().count() > 150);
    let out = cropcrl()
        .args(["season", "--daily", d, "--fert", "0:100"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--force"));
    assert_eq!(std::fs::read_to_string(&daily).unwrap(), first);
    stdout_of(cropcrl().args(["season", "--daily", d, "--fert", "0:100", "--force"]));
    assert_ne!(std::fs::read_to_string(&daily).unwrap(), first);
}

#[test]
fn bad_arguments_get_clear_errors() {
    for (args, expect) in [
        (vec!["--fert", "0:abc"], "amount \"abc\" is not a number"),
        (vec!["--fert", "10"], "expected DAP:KG"),
        (vec!["--population=-3"], "population -3"),
        (vec!["--scenario", "q+1"], "scenario \"q+1\""),
        (vec!["--plant-date", "2001-02-30"], "is not a date"),
        (
            vec!["--weather", "/nonexistent/X.WTH"],
            "/nonexistent/X.WTH",
        ),
        (vec!["--cultivar", "XX0001"], "not embedded"),
    ] {
        let out = cropcrl().arg("season").args(&args).output().unwrap();
        assert!(!out.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(expect), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn batch_reports_bad_rows_by_id_and_line_and_runs_the_others() {
    let dir = tempfile::tempdir().unwrap();
    let batch = dir.path().join("runs.csv");
    std::fs::write(
        &batch,
        "id,wgen_seed,fert,scenario,population\n\
         good1,1,0:150,none,7.5\n\
         bad,2,0:zz,none,7.5\n\
         good2,3,none,\"t+2,p-35\",4.7\n\
         wide,4,none,t+2,p-35\n",
    )
    .unwrap();
    let out = cropcrl()
        .args([
            "season",
            "--batch",
            batch.to_str().unwrap(),
            "--threads",
            "2",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let rows: Vec<&str> = stdout.lines().collect();
    assert_eq!(rows.len(), 5, "{stdout}");
    assert!(rows[0].starts_with("id,yield_kg_ha,"));
    assert!(rows[1].starts_with("good1,") && rows[1].ends_with(",matured"));
    assert!(rows[2].starts_with("bad,") && rows[2].ends_with(",error"));
    assert!(rows[3].starts_with("good2,") && rows[3].ends_with(",matured"));
    assert!(rows[4].ends_with(",error"));
    assert!(stderr.contains("runs.csv:3: row id=bad"), "{stderr}");
    assert!(stderr.contains("runs.csv:5: row id=wide"), "{stderr}");
    assert!(stderr.contains("2 of 4 batch rows failed"), "{stderr}");
}

#[test]
fn filex_treatments_run_beside_observed_yields() {
    let Some(mzx) = shared("data/dssat/Maize/IUAF9901.MZX") else {
        eprintln!("../shared not found: skipped");
        return;
    };
    let out =
        stdout_of(cropcrl().args(["season", "--filex", mzx.to_str().unwrap(), "--fill-missing"]));
    let rows: Vec<Vec<&str>> = out
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 4, "{out}");
    let y = |r: &Vec<&str>| r[2].parse::<f64>().unwrap();
    let obs = |r: &Vec<&str>| r[r.len() - 2].parse::<f64>().unwrap();
    // Observed (MZA): 5551, 8442, 5669, 10350; 224 N beats 56 N at both populations.
    assert_eq!(
        rows.iter().map(obs).collect::<Vec<_>>(),
        [5551.0, 8442.0, 5669.0, 10350.0]
    );
    assert!(y(&rows[1]) > y(&rows[0]) && y(&rows[3]) > y(&rows[2]));
    for r in &rows {
        assert_eq!(r[11], "matured");
    }
}

#[test]
fn validate_meets_the_phenology_and_yield_correlation_targets() {
    let Some(grid) = shared("reference/dssat/dssat_grid_odd_years.csv") else {
        eprintln!("../shared not found: skipped");
        return;
    };
    let out = stdout_of(cropcrl().args([
        "validate",
        "--reference",
        grid.to_str().unwrap(),
        "--format",
        "json",
    ]));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["rows"], 2240);
    let t = &v["targets"];
    for name in [
        "anthesis_median_abs_days",
        "maturity_median_abs_days",
        "yield_r_baseline",
        "yield_r_scenarios",
        "yield_nrmse_baseline",
        "n_uptake_mape",
    ] {
        assert_eq!(t[name]["pass"], true, "{name}: {}", t[name]);
    }
    // Every DSSAT status is reproduced except 1997 rows stopped by the weather defect.
    assert!(v["status_agreement"].as_u64().unwrap() >= 2200);
    assert_eq!(v["daily"].as_array().unwrap().len(), 4);
}

/// Output piped into a reader that stops early (`cropcrl simulate ... | head -1`) ends the
/// program as SIGPIPE ends other tools: no panic message on stderr. (The output, ~240 kB,
/// is more than a pipe holds, so the program is still writing when the reader stops.)
#[cfg(unix)]
#[test]
fn a_closed_stdout_ends_the_program_without_a_panic() {
    use std::io::{BufRead, BufReader};
    use std::os::unix::process::ExitStatusExt;
    use std::process::{Command as Std, Stdio};
    let mut child = Std::new(assert_cmd::cargo::cargo_bin("cropcrl"))
        .args([
            "simulate",
            "--wgen",
            "--episodes",
            "5000",
            "--format",
            "csv",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert!(!first.is_empty());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    // SIGPIPE is 13 on Linux and the BSDs
    assert_eq!(out.status.signal(), Some(13), "{:?}", out.status);
}
