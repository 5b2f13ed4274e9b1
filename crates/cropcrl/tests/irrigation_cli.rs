//! The irrigation and `all` action modes from the command line: simulate a combined baseline,
//! train a DQN on the flattened `all` actions, and evaluate it in the mode it was trained in.

use serde_json::Value;

mod common;
use common::{failure, ok_output as ok};

const WEATHER_1999: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/dssat/Weather/IUAF9901.WTH"
);

fn shared_present() -> bool {
    let present = std::path::Path::new(WEATHER_1999).is_file();
    if !present {
        eprintln!("skipping: {WEATHER_1999} is absent");
    }
    present
}

#[test]
fn simulate_runs_n_and_water_baselines_in_the_all_mode() {
    if !shared_present() {
        return;
    }
    let args = [
        "simulate",
        "--quiet",
        "--weather",
        WEATHER_1999,
        "--fill-missing",
        "--scenario",
        "p-70",
        "--actions",
        "all",
        "--policy",
        "farmer:150+auto-irrigate:50",
        "--format",
        "json",
    ];
    let out = ok(&args);
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    let episode = &report["episodes"][0];
    assert_eq!(episode["applications"][0][1], 150.0, "{episode}");
    // the water the baseline gave, day by day
    let irrigations = episode["irrigations"].as_array().unwrap();
    assert!(irrigations.len() > 2, "{episode}");
    let mm: f64 = irrigations.iter().map(|i| i[1].as_f64().unwrap()).sum();
    assert!((episode["irrigation_mm"].as_f64().unwrap() - mm).abs() < 1e-9);
    // the old meaning of --actions stays, and a contradiction is explained
    let e = failure(&[
        "simulate",
        "--actions",
        "discrete",
        "--action-space",
        "continuous",
    ]);
    assert!(e.contains("disagree"), "{e}");
    let e = failure(&["simulate", "--policy", "irrigate:20@7", "--quiet"]);
    assert!(e.contains("irrigates") && e.contains("--actions"), "{e}");
}

#[test]
fn dqn_trains_on_the_flattened_all_actions_and_evaluates_in_them() {
    if !shared_present() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let out = out.to_str().unwrap();
    ok(&[
        "train",
        "--quiet",
        "--algo",
        "dqn",
        "--weather",
        WEATHER_1999,
        "--fill-missing",
        "--actions",
        "all",
        "--episodes",
        "2",
        "--learning-starts",
        "50",
        "--batch-size",
        "32",
        "--eval-episodes",
        "1",
        "--out",
        out,
    ]);
    let eval = ok(&[
        "evaluate",
        "--policy",
        out,
        "--weather",
        WEATHER_1999,
        "--fill-missing",
        "--episodes",
        "1",
        "--format",
        "json",
    ]);
    let report: Value = serde_json::from_slice(&eval.stdout).unwrap();
    // The policy's water is reported, and with it the return is Eq. 2 less the water cost.
    let task = &report["tasks"][0];
    let mean = |k: &str| {
        task[k]["mean"]
            .as_f64()
            .unwrap_or_else(|| panic!("{k}: {report}"))
    };
    let eq2 = 0.07087 * mean("yield_kg_ha")
        - 0.39 * mean("n_applied_kg_ha")
        - 1.95 * mean("n_leached_kg_ha")
        - 0.39 * mean("irrigation_mm");
    assert!(
        (mean("reward") - eq2).abs() < 1e-6 * (1.0 + eq2.abs()),
        "{report}"
    );
    let e = failure(&[
        "evaluate",
        "--policy",
        out,
        "--weather",
        WEATHER_1999,
        "--fill-missing",
        "--actions",
        "fertilization",
    ]);
    assert!(e.contains("trained in the All action mode"), "{e}");
}
