//! `cropcrl season --filex` on DSSAT's own experiments, found as DSSAT finds its files, and
//! `cropcrl validate --sites` on the shared DSSAT 4.8.2 reference runs.

use assert_cmd::Command;
use std::path::PathBuf;

fn cropcrl() -> Command {
    Command::cargo_bin("cropcrl").unwrap()
}

fn shared(rel: &str) -> Option<PathBuf> {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/")).join(rel);
    p.exists().then_some(p).or_else(|| {
        eprintln!("{rel} not found: skipped");
        None
    })
}

/// The CSV rows of a `season --filex` run, by column name.
fn rows(out: &[u8]) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut rd = csv::Reader::from_reader(out);
    let h = rd.headers().unwrap().clone();
    rd.records()
        .map(|r| {
            let r = r.unwrap();
            h.iter()
                .map(String::from)
                .zip(r.iter().map(String::from))
                .collect()
        })
        .collect()
}

#[test]
fn ufga8201_runs_with_no_other_option() {
    let Some(x) = shared("data/dssat-sites/Maize/UFGA8201.MZX") else {
        return;
    };
    let out = cropcrl()
        .args(["season", "--filex", x.to_str().unwrap(), "--format", "csv"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = rows(&out.stdout);
    assert_eq!(rows.len(), 6);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r["trno"], (i + 1).to_string());
        for c in [
            "yield_kg_ha",
            "tops_kg_ha",
            "anthesis_dap",
            "maturity_dap",
            "irrigation_mm",
            "n_uptake_kg_ha",
            "n_leached_kg_ha",
        ] {
            assert!(r[c].parse::<f64>().is_ok(), "{c}: {:?}", r[c]);
        }
        assert_eq!(r["status"], "matured");
        // The FileA's observed yields (UFGA8201.MZA).
        assert!(r["obs_yield_kg_ha"].parse::<f64>().unwrap() > 2000.0);
    }
    // Irrigation as DSSAT's IRCM: 13, 13, 264, 264, 201, 201 mm.
    let irr: Vec<&str> = rows.iter().map(|r| r["irrigation_mm"].as_str()).collect();
    assert_eq!(irr, ["13.0", "13.0", "264.0", "264.0", "201.0", "201.0"]);
    // Under irrigation, high N out-yields low N (treatments 3/4 and 5/6), as in DSSAT.
    let y = |i: usize| rows[i]["yield_kg_ha"].parse::<f64>().unwrap();
    assert!(y(3) > y(2) && y(5) > y(4), "{rows:?}");
}

#[test]
fn several_levels_cultivars_and_soils_found_as_dssat_does() {
    for (file, n) in [
        ("FLSC8101.MZX", 2),
        ("IBWA8301.MZX", 6),
        ("SIAZ9601.MZX", 9),
    ] {
        let Some(x) = shared(&format!("data/dssat-sites/Maize/{file}")) else {
            return;
        };
        let out = cropcrl()
            .args(["season", "--filex", x.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{file}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(rows(&out.stdout).len(), n, "{file}");
    }
    // --data-dir points at the data folder explicitly; --treatment picks one.
    let (Some(x), Some(d)) = (
        shared("reference/dssat-sites/ufga_grid/UFGA7901_grid.MZX"),
        shared("data/dssat-sites"),
    ) else {
        return;
    };
    let out = cropcrl()
        .args([
            "season",
            "--filex",
            x.to_str().unwrap(),
            "--data-dir",
            d.to_str().unwrap(),
            "--treatment",
            "11",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(rows(&out.stdout)[0]["trno"], "11");
    // Without it the grid's folder has no ../Weather: the error names the files looked for.
    let out = cropcrl()
        .args(["season", "--filex", x.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no weather file UFGA7901.WTH or UFGA.WTH"),
        "{err}"
    );
}

#[test]
fn pest_damage_is_refused_unless_ignored() {
    let Some(x) = shared("data/dssat-sites/Maize/IUAF9902.MZX") else {
        return;
    };
    let out = cropcrl()
        .args(["season", "--filex", x.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("IUAF9902.MZX:68: field DISES: pests and diseases (DISES = Y, damage from the FileT), which cropcrl does not simulate"),
        "{err}"
    );
    let out = cropcrl()
        .args([
            "season",
            "--filex",
            x.to_str().unwrap(),
            "--ignore-unsupported",
            "--fill-missing",
            "--treatment",
            "2",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("treatment 2: ignored: ") && err.contains("field DISES"),
        "{err}"
    );
    assert_eq!(rows(&out.stdout).len(), 1);
}

#[test]
fn validate_sites_runs_every_experiment_and_lists_the_refused_one() {
    let Some(sites) = shared("reference/dssat-sites") else {
        return;
    };
    let out = cropcrl()
        .args([
            "validate",
            "--sites",
            sites.to_str().unwrap(),
            "--format",
            "json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let exps = v["experiments"].as_array().unwrap();
    let names: Vec<&str> = exps.iter().map(|e| e["name"].as_str().unwrap()).collect();
    for n in [
        "FLSC8101",
        "IBWA8301",
        "IUAF9902",
        "SIAZ9601",
        "UFGA8201",
        "ufga_grid/UFGA7901",
    ] {
        assert!(names.contains(&n), "{names:?}");
    }
    let iuaf = exps.iter().find(|e| e["name"] == "IUAF9902").unwrap();
    assert!(
        iuaf["refused"].as_str().unwrap().contains("field DISES"),
        "{iuaf}"
    );
    assert_eq!(v["treatments_refused"], 7);
    assert_eq!(v["treatments_failed"], 0, "{}", v["treatments"]);
    // 6 + 2 + 6 + 9 experiment treatments and 6 years x 15 of the grid ran.
    assert_eq!(v["treatments_run"], 23 + 90);
    for var in [
        "yield_kg_ha",
        "tops_kg_ha",
        "anthesis_dap",
        "maturity_dap",
        "irrigation_mm",
        "n_uptake_kg_ha",
        "n_leached_kg_ha",
        "et_mm",
    ] {
        let c = &v["vs_dssat"][var];
        assert_eq!(c["n"], 113, "{var}");
        assert!(
            c["nrmse"].as_f64().unwrap().is_finite() && c["r"].as_f64().unwrap().abs() <= 1.0,
            "{var}: {c}"
        );
    }
    // Fidelity to DSSAT 4.8.2 over the 113 treatments (measured: yield nRMSE 0.001, r 1.000,
    // max 30 kg/ha; ET nRMSE 0.001; N uptake 0.002; N leached 0.017, r 1.000; IRCM 0.009;
    // anthesis and maturity on DSSAT's day), with a margin.
    let at = |var: &str, key: &str| v["vs_dssat"][var][key].as_f64().unwrap();
    assert!(at("yield_kg_ha", "nrmse") < 0.005, "{}", v["vs_dssat"]);
    assert!(at("yield_kg_ha", "r") > 0.999, "{}", v["vs_dssat"]);
    assert!(
        at("yield_kg_ha", "max_abs_error") < 100.0,
        "{}",
        v["vs_dssat"]
    );
    assert!(at("tops_kg_ha", "nrmse") < 0.005, "{}", v["vs_dssat"]);
    assert!(at("et_mm", "nrmse") < 0.005, "{}", v["vs_dssat"]);
    assert!(at("n_uptake_kg_ha", "nrmse") < 0.01, "{}", v["vs_dssat"]);
    assert!(at("n_leached_kg_ha", "nrmse") < 0.05, "{}", v["vs_dssat"]);
    assert!(at("n_leached_kg_ha", "r") > 0.995, "{}", v["vs_dssat"]);
    assert!(at("irrigation_mm", "nrmse") < 0.02, "{}", v["vs_dssat"]);
    assert!(
        at("anthesis_dap", "max_abs_error") <= 1.0,
        "{}",
        v["vs_dssat"]
    );
    assert!(
        at("maturity_dap", "max_abs_error") <= 1.0,
        "{}",
        v["vs_dssat"]
    );
    // Observed yields of the FileAs (UFGA8201, FLSC8101 treatment 1, IBWA8301, SIAZ9601).
    assert!(
        v["vs_observed_yield"]["n"].as_u64().unwrap() >= 10,
        "{}",
        v["vs_observed_yield"]
    );
}

#[test]
fn filex_daily_output_scenario_and_refused_options() {
    let Some(x) = shared("data/dssat-sites/Maize/FLSC8101.MZX") else {
        return;
    };
    let x = x.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let daily = dir.path().join("daily.csv");
    let run = |extra: &[&str]| {
        cropcrl()
            .args(["season", "--filex", x])
            .args(extra)
            .output()
            .unwrap()
    };
    // the rainfed treatment, day by day: the last day is the reported maturity
    let out = run(&["--treatment", "2", "--daily", daily.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let season = &rows(&out.stdout)[0];
    let days = std::fs::read_to_string(&daily).unwrap();
    let last = days.lines().last().unwrap();
    let header: Vec<&str> = days.lines().next().unwrap().split(',').collect();
    let dap = header.iter().position(|h| *h == "dap").unwrap();
    assert_eq!(last.split(',').nth(dap).unwrap(), season["maturity_dap"]);
    // a drier season on top of the FileX gives less grain on the rainfed treatment
    let dry = run(&["--treatment", "2", "--scenario", "p-50"]);
    assert!(
        dry.status.success(),
        "{}",
        String::from_utf8_lossy(&dry.stderr)
    );
    let dry_yield: f64 = rows(&dry.stdout)[0]["yield_kg_ha"].parse().unwrap();
    let yield_kg_ha: f64 = season["yield_kg_ha"].parse().unwrap();
    assert!(dry_yield < yield_kg_ha, "{dry_yield} vs {yield_kg_ha}");
    // options the FileX already gives, or that cannot apply, are refused instead of ignored
    let both = run(&["--daily", daily.to_str().unwrap(), "--force"]);
    let e = String::from_utf8_lossy(&both.stderr);
    assert!(
        !both.status.success() && e.contains("choose one with --treatment"),
        "{e}"
    );
    for extra in [
        &["--fert", "0:100"][..],
        &["--population", "5"],
        &["--plant-date", "1981-04-01"],
    ] {
        let out = run(extra);
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && e.contains("cannot be used with"),
            "{extra:?}: {e}"
        );
    }
    let json = run(&["--format", "json"]);
    let e = String::from_utf8_lossy(&json.stderr);
    assert!(
        !json.status.success() && e.contains("one CSV row per treatment"),
        "{e}"
    );
}

#[test]
fn a_fertilizer_date_after_the_harvest_date_is_refused() {
    let (Some(x), Some(data)) = (
        shared("data/dssat/Maize/IUAF9901.MZX"),
        shared("data/dssat"),
    ) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let late = dir.path().join("IUAF9901.MZX");
    let text = std::fs::read_to_string(x).unwrap();
    let row = " 1 99130 FE004 AP009    20    56";
    assert!(text.contains(row));
    std::fs::write(&late, text.replace(row, " 1 99330 FE004 AP009    20    56")).unwrap();
    let out = cropcrl()
        .args(["season", "--filex", late.to_str().unwrap()])
        .args(["--data-dir", data.to_str().unwrap(), "--fill-missing"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(
            "IUAF9901.MZX:57: field FDATE: 1999-11-26 is after the harvest on 1999-10-31 \
             (HDATE): it would never be applied"
        ),
        "{err}"
    );
}
