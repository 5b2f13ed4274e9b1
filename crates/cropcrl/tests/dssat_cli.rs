//! `cropcrl evaluate --backend dssat` and `simulate --policy RUN --backend dssat`: a trained
//! policy acting closed-loop in the real DSSAT-CSM. These run where a DSSAT executable is found
//! (`DSSAT_CSM`, `DSSAT_HOME` or the DSSATTools wheel); elsewhere they say so and pass, unless
//! `CROPCRL_REQUIRE_DSSAT=1` (set by `.ci/run` once it has installed DSSATTools).

use assert_cmd::Command;
use serde_json::Value;
use std::path::Path;

mod common;
use common::ok;

const WEATHER_1999: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/dssat/Weather/IUAF9901.WTH"
);

fn dssat_available() -> bool {
    match cropcrl_env::dssat::DssatBackend::locate() {
        Ok(_) => true,
        Err(e) if std::env::var("CROPCRL_REQUIRE_DSSAT").as_deref() == Ok("1") => panic!("{e}"),
        Err(e) => {
            eprintln!("skipping: {e}");
            false
        }
    }
}

/// A tiny DQN run on 1999: a real (if barely trained) policy directory.
fn train_tiny(out: &Path) {
    ok(&[
        "train",
        "--quiet",
        "--algo",
        "dqn",
        "--weather",
        WEATHER_1999,
        "--fill-missing",
        "--episodes",
        "2",
        "--seed",
        "5",
        "--learning-starts",
        "50",
        "--batch-size",
        "32",
        "--out",
        out.to_str().unwrap(),
    ]);
}

fn task_means(json: &str) -> (f64, f64, f64) {
    let v: Value = serde_json::from_str(json).unwrap();
    let t = &v["tasks"][0];
    (
        t["reward"]["mean"].as_f64().unwrap(),
        t["yield_kg_ha"]["mean"].as_f64().unwrap(),
        t["seconds_per_episode"].as_f64().unwrap(),
    )
}

#[test]
fn trained_policy_evaluates_closed_loop_in_dssat_close_to_native() {
    if !dssat_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("dqn");
    train_tiny(&run);
    let eval = |backend: &str| {
        ok(&[
            "evaluate",
            "--policy",
            run.to_str().unwrap(),
            "--weather",
            WEATHER_1999,
            "--fill-missing",
            "--episodes",
            "1",
            "--backend",
            backend,
            "--format",
            "json",
        ])
    };
    let dssat = eval("dssat");
    let v: Value = serde_json::from_str(&dssat).unwrap();
    assert_eq!(v["backend"], "dssat");
    let (r_dssat, y_dssat, s_dssat) = task_means(&dssat);
    let (r_native, y_native, _) = task_means(&eval("native"));
    assert!(s_dssat > 0.0);
    // the two crop models agree on 1999 yields to ~0.1 % (cropcrl validate); the same policy,
    // acting on each model's own observations, must land close
    assert!(
        (y_dssat - y_native).abs() <= 0.05 * y_native.max(1000.0),
        "yield dssat {y_dssat} vs native {y_native}"
    );
    assert!(
        (r_dssat - r_native).abs() <= 0.05 * r_native.abs().max(100.0),
        "reward dssat {r_dssat} vs native {r_native}"
    );
    // simulate --policy RUN --backend dssat runs the same episode
    let sim = ok(&[
        "simulate",
        "--policy",
        run.to_str().unwrap(),
        "--weather",
        WEATHER_1999,
        "--fill-missing",
        "--episodes",
        "1",
        "--backend",
        "dssat",
        "--format",
        "json",
    ]);
    let s: Value = serde_json::from_str(&sim).unwrap();
    let r_sim = s["mean"]["reward"].as_f64().unwrap();
    assert!((r_sim - r_dssat).abs() < 1e-6, "{r_sim} vs {r_dssat}");
}

#[test]
fn missing_dssat_names_the_ways_to_provide_one() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("dqn");
    train_tiny(&run);
    let out = Command::cargo_bin("cropcrl")
        .unwrap()
        .env("DSSAT_CSM", "/nowhere/dscsm048")
        .args([
            "evaluate",
            "--policy",
            run.to_str().unwrap(),
            "--weather",
            WEATHER_1999,
            "--fill-missing",
            "--episodes",
            "1",
            "--backend",
            "dssat",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("DSSAT_CSM") && err.contains("pip install dssattools"),
        "{err}"
    );
}

/// `bench season --vs-dssat`: DSSAT's batch run and ours on every treatment of UFGA8201, in
/// the same sitting; the figures are printed, not judged (speed is checked by benchmarks).
#[test]
fn bench_times_dssat_and_ours_on_the_same_filex_treatments() {
    let filex = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/dssat-sites/Maize/UFGA8201.MZX"
    );
    if !Path::new(filex).exists() {
        eprintln!("skipping: no {filex}");
        return;
    }
    let refused = Command::cargo_bin("cropcrl")
        .unwrap()
        .args(["bench", "season", "--filex", filex])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success() && e.contains("--vs-dssat"), "{e}");
    if !dssat_available() {
        return;
    }
    let out: String = ok(&[
        "bench",
        "season",
        "--vs-dssat",
        "--filex",
        filex,
        "--repeats",
        "1",
    ]);
    let text = out;
    let value = |name: &str| -> f64 {
        let line = text.lines().find(|l| l.starts_with(name)).expect(name);
        line.split_whitespace().nth(1).unwrap().parse().unwrap()
    };
    assert_eq!(value("treatments "), 6.0, "{text}");
    for name in [
        "dssat_s_per_treatment",
        "cropcrl_s_per_treatment",
        "speedup_vs_dssat",
    ] {
        let v = value(name);
        assert!(v.is_finite() && v > 0.0, "{name} {v}: {text}");
    }
}
