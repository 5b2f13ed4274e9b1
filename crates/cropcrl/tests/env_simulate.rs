//! `cropcrl simulate`: episodes of the fertilization env from the command line.

use assert_cmd::Command;
use serde_json::Value;

const WEATHER: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/dssat/Weather"
);

fn simulate(args: &[&str]) -> std::process::Output {
    Command::cargo_bin("cropcrl")
        .unwrap()
        .arg("simulate")
        .arg("--quiet")
        .args(args)
        .output()
        .unwrap()
}

fn json(args: &[&str]) -> Value {
    let mut a = args.to_vec();
    a.extend(["--format", "json"]);
    let out = simulate(&a);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn json_episodes_carry_eq2_rewards_and_means() {
    let v = json(&["--policy", "farmer:120", "--episodes", "3", "--seed", "10"]);
    let eps = v["episodes"].as_array().unwrap();
    assert_eq!(eps.len(), 3);
    let mut sum = 0.0;
    for (k, e) in eps.iter().enumerate() {
        assert_eq!(e["seed"].as_u64().unwrap(), 10 + k as u64);
        let (y, n, l) = (
            e["yield_kg_ha"].as_f64().unwrap(),
            e["n_applied_kg_ha"].as_f64().unwrap(),
            e["n_leached_kg_ha"].as_f64().unwrap(),
        );
        let r = e["reward"].as_f64().unwrap();
        assert!(
            (r - (0.07087 * y - 0.39 * n - 1.95 * l)).abs() < 1e-6,
            "{e}"
        );
        assert_eq!(n, 120.0);
        assert_eq!(e["applications"], serde_json::json!([[0, 120.0]]));
        sum += r;
    }
    assert!((v["mean"]["reward"].as_f64().unwrap() - sum / 3.0).abs() < 1e-9);
}

#[test]
fn same_seed_same_episodes_in_two_processes() {
    let a = simulate(&[
        "--policy",
        "split",
        "--episodes",
        "2",
        "--seed",
        "4",
        "--format",
        "csv",
    ]);
    let b = simulate(&[
        "--policy",
        "split",
        "--episodes",
        "2",
        "--seed",
        "4",
        "--format",
        "csv",
    ]);
    let c = simulate(&[
        "--policy",
        "split",
        "--episodes",
        "2",
        "--seed",
        "5",
        "--format",
        "csv",
    ]);
    assert!(a.status.success());
    assert_eq!(a.stdout, b.stdout);
    assert_ne!(a.stdout, c.stdout);
    let text = String::from_utf8(a.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3, "header + one row per episode");
    assert!(lines[0].starts_with("task,seed,reward,yield_kg_ha"));
}

#[test]
fn fixed_year_scenario_and_discrete_actions() {
    let w = format!("{WEATHER}/IUAF9901.WTH");
    let base = json(&["--policy", "iuaf224", "--weather", &w, "--fill-missing"]);
    let e = &base["episodes"][0];
    assert_eq!(
        e["applications"],
        serde_json::json!([[0, 200.0], [1, 24.0]])
    );
    assert_eq!(e["status"], "matured");
    let disc = json(&[
        "--policy",
        "iuaf224",
        "--weather",
        &w,
        "--fill-missing",
        "--actions",
        "discrete",
    ]);
    assert_eq!(
        disc["episodes"][0]["applications"],
        serde_json::json!([[0, 200.0], [1, 20.0]])
    );
    let hot = json(&[
        "--policy",
        "iuaf224",
        "--weather",
        &w,
        "--fill-missing",
        "--scenario",
        "t+4",
    ]);
    let (y0, y4) = (
        e["yield_kg_ha"].as_f64().unwrap(),
        hot["episodes"][0]["yield_kg_ha"].as_f64().unwrap(),
    );
    assert_ne!(y0, y4);
}

#[test]
fn task_files_run_every_task() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("tasks.toml");
    std::fs::write(
        &file,
        format!(
            "[[task]]\nname = \"y83\"\nweather = \"{WEATHER}/IUAF8301.WTH\"\nfill_missing = true\n\n\
             [[task]]\nname = \"gen-hot\"\nwgen = true\nscenario = \"t+2,p-35\"\n"
        ),
    )
    .unwrap();
    let v = json(&[
        "--policy",
        "none",
        "--episodes",
        "2",
        "--task",
        file.to_str().unwrap(),
    ]);
    let eps = v["episodes"].as_array().unwrap();
    assert_eq!(eps.len(), 4);
    assert_eq!(eps[0]["task"], "y83");
    assert_eq!(eps[3]["task"], "gen-hot");
    // a fixed year gives the same season whatever the seed
    assert_eq!(eps[0]["yield_kg_ha"], eps[1]["yield_kg_ha"]);
    assert_ne!(eps[2]["yield_kg_ha"], eps[3]["yield_kg_ha"]);
}

#[test]
fn bad_input_gives_clear_errors() {
    let out = simulate(&["--policy", "fertilize-a-lot"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("unknown policy") && err.contains("farmer[:KG]"),
        "{err}"
    );
    let out = simulate(&["--episodes", "0"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("at least 1"));
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("t.toml");
    std::fs::write(&file, "[[task]]\nweather = \"nowhere.WTH\"\n").unwrap();
    let out = simulate(&["--task", file.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("t.toml") && err.contains("nowhere.WTH"),
        "{err}"
    );
    let out = simulate(&["--policy", "split", "--scenario", "t+2x"]);
    assert!(!out.status.success());
}

#[test]
fn oracle_beats_every_schedule_of_its_grid() {
    let w = format!("{WEATHER}/IUAF8301.WTH");
    let common = ["--weather", w.as_str(), "--fill-missing"];
    let reward = |policy: &[&str]| {
        let mut a = common.to_vec();
        a.extend(policy);
        json(&a)["episodes"][0]["reward"].as_f64().unwrap()
    };
    let grid = [
        "--oracle-days",
        "0,30",
        "--oracle-amounts",
        "60,120",
        "--oracle-max-applications",
        "2",
    ];
    let mut a = vec!["--policy", "oracle"];
    a.extend(grid);
    let oracle = reward(&a);
    for p in ["none", "farmer:60", "farmer:120"] {
        let r = reward(&["--policy", p]);
        assert!(oracle >= r - 1e-9, "oracle {oracle} < {p} {r}");
    }
    let mut bad = vec![
        "--policy",
        "oracle",
        "--actions",
        "discrete",
        "--oracle-amounts",
        "25",
    ];
    bad.extend(common);
    let out = simulate(&bad);
    assert!(String::from_utf8_lossy(&out.stderr).contains("--oracle-amounts"));
}

#[test]
fn dssat_backend_reproduces_the_reference_season() {
    if let Err(e) = cropcrl_env::dssat::DssatBackend::locate() {
        assert_ne!(
            std::env::var("CROPCRL_REQUIRE_DSSAT").as_deref(),
            Ok("1"),
            "{e}"
        );
        eprintln!("skipping: {e}");
        return;
    }
    let w = format!("{WEATHER}/IUAF9901.WTH");
    let v = json(&[
        "--policy",
        "farmer:150",
        "--weather",
        &w,
        "--fill-missing",
        "--backend",
        "dssat",
    ]);
    // dssat_grid_odd_years.csv: 1999, 7.5 pl/m2, N150_at_plant: HWAM 9725
    assert_eq!(v["episodes"][0]["yield_kg_ha"].as_f64().unwrap(), 9725.0);
    assert_eq!(v["episodes"][0]["status"], "matured");
}
