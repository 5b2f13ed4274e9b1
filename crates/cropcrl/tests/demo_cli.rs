//! `cropcrl demo`: the README's main job, on embedded defaults.

use assert_cmd::Command;

#[test]
fn demo_writes_results_summary_and_plot_and_refuses_to_clobber() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("demo");
    let run = |force: bool| {
        let mut c = Command::cargo_bin("cropcrl").unwrap();
        c.args(["demo", "--seasons", "3", "--out", out_dir.to_str().unwrap()]);
        if force {
            c.arg("--force");
        }
        c.output().unwrap()
    };
    let out = run(false);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("best N today"), "{stdout}");
    let csv = std::fs::read_to_string(out_dir.join("results.csv")).unwrap();
    // 2 climates x 3 seasons x 11 N levels, plus the header.
    assert_eq!(csv.lines().count(), 1 + 2 * 3 * 11);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
            .unwrap();
    let curve = summary["curve"].as_array().unwrap();
    assert_eq!(curve.len(), 22);
    // Fertilized maize yields more than unfertilized maize in both climates.
    for climate in ["today", "t+2,p-35"] {
        let y = |n: f64| {
            curve
                .iter()
                .find(|p| p["climate"] == climate && p["n_kg_ha"] == n)
                .unwrap()["mean_yield_kg_ha"]
                .as_f64()
                .unwrap()
        };
        assert!(y(150.0) > y(0.0), "{climate}");
    }
    let share = summary["fixed_policy_share"].as_f64().unwrap();
    assert!(share > 0.0 && share <= 1.0 + 1e-12, "{share}");
    assert!(std::fs::read_to_string(out_dir.join("n_response.svg"))
        .unwrap()
        .starts_with("<svg"));
    let again = run(false);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    assert!(run(true).status.success());
}
