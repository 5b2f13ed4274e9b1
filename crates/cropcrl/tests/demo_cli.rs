//! `cropcrl demo`: the README's main job, on embedded defaults (the smoke profile here, so the
//! test takes seconds), and the N-response demo of `--n-response`.

use assert_cmd::Command;

#[test]
fn n_response_demo_writes_results_summary_and_plot_and_refuses_to_clobber() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("demo");
    let run = |force: bool| {
        let mut c = Command::cargo_bin("cropcrl").unwrap();
        c.args([
            "demo",
            "--n-response",
            "--seasons",
            "3",
            "--out",
            out_dir.to_str().unwrap(),
        ]);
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

#[test]
fn crl_demo_trains_fixed_and_continual_policies_and_reports_shares_of_the_oracle() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("demo");
    let run = |force: bool| {
        let mut c = Command::cargo_bin("cropcrl").unwrap();
        c.args([
            "demo",
            "--profile",
            "smoke",
            "--out",
            out_dir.to_str().unwrap(),
        ]);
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
    assert!(stdout.contains("share of the oracle's reward"), "{stdout}");
    assert!(stdout.contains("report/report.md"), "{stdout}");
    let text = std::fs::read_to_string(out_dir.join("report/demo.csv")).unwrap();
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header = reader.headers().unwrap().clone();
    let column = header.iter().position(|h| h == "normalised").unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    let csv = &text;
    let share = |policy: &str, condition: &str| -> f64 {
        let row = rows
            .iter()
            .find(|r| &r[0] == condition && &r[1] == policy)
            .unwrap_or_else(|| panic!("{policy} {condition} in\n{csv}"));
        row[column].parse().unwrap()
    };
    for condition in ["normal", "hot-dry"] {
        for policy in ["fixed", "CRL", "CRL-DQ", "CRL-DQS", "fine-tuned"] {
            let v = share(policy, condition);
            // a smoke-trained policy may well lose money: only finite shares are required
            assert!(v.is_finite(), "{policy} {condition} {v}");
        }
        // no N earns less than the farmer's 150 kg, and the oracle is the best schedule
        assert!(
            share("none", condition) < share("farmer:150", condition),
            "{csv}"
        );
        assert!(share("farmer:150", condition) <= 1.0 + 1e-9, "{csv}");
    }
    // The story's claims, each printed with the verdict its shares give (one seed), and
    // gathered in the headline as holding or not.
    let headline = stdout
        .lines()
        .find(|l| l.starts_with("On the mean of 1 training seed(s): "))
        .unwrap_or_else(|| panic!("no headline in\n{stdout}"));
    let (held, not_held) = headline
        .split_once(". Does not hold: ")
        .unwrap_or((headline, ""));
    for (better, than, on) in [
        ("CRL", "fixed", "hot-dry"),
        ("CRL", "fine-tuned", "normal"),
        ("CRL-DQ", "fixed", "hot-dry"),
        ("CRL-DQ", "CRL", "normal"),
        ("CRL-DQS", "fixed", "hot-dry"),
        ("CRL-DQS", "CRL", "normal"),
    ] {
        let holds = share(better, on) > share(than, on);
        let line = stdout
            .lines()
            .find(|l| l.starts_with(&format!("{better} > {than} on {on} (")))
            .unwrap_or_else(|| panic!("no claim line {better} > {than} on {on} in\n{stdout}"));
        let verdict = if holds {
            "): yes (one seed) ("
        } else {
            "): no (one seed) ("
        };
        assert!(line.contains(verdict), "{line} vs {csv}");
        let phrase = format!("{better} beats {than} on {on} (");
        let side = if holds { held } else { not_held };
        assert!(side.contains(&phrase), "{phrase} in {headline}");
    }
    // the profile shares the first task: CRL (EWC) trains it, the others start from it
    let unit = |m: &str| out_dir.join(format!("units/{m}-normal.hot-dry-s0/run"));
    let row0 = |m: &str| {
        let text = std::fs::read_to_string(unit(m).join("matrix.csv")).unwrap();
        text.lines().nth(1).unwrap().to_string()
    };
    for m in ["crl-crl-dq", "crl-dqn"] {
        assert_eq!(row0(m), row0("crl-crl-eq"), "{m}");
        let config = std::fs::read_to_string(unit(m).join("config.json")).unwrap();
        let from = unit("crl-crl-eq").display().to_string();
        assert!(
            config.contains(&format!("\"first_task_from\": \"{from}\"")),
            "{config}"
        );
    }
    let md = std::fs::read_to_string(out_dir.join("report/report.md")).unwrap();
    assert!(md.contains("R[i][j]"), "{md}");
    assert!(std::fs::read_to_string(out_dir.join("report/demo.svg"))
        .unwrap()
        .starts_with("<svg"));
    let again = run(false);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    assert!(run(true).status.success());
}

#[test]
fn crl_demo_trains_once_per_given_seed_and_refuses_repeated_seeds() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("demo");
    let run = |seeds: &str| {
        Command::cargo_bin("cropcrl")
            .unwrap()
            .args(["demo", "--profile", "smoke", "--training-seeds", seeds])
            .args(["--out", out_dir.to_str().unwrap()])
            .output()
            .unwrap()
    };
    let bad = run("4,4");
    assert!(!bad.status.success());
    let e = String::from_utf8_lossy(&bad.stderr);
    assert!(
        e.contains("--training-seeds") && e.contains("distinct"),
        "{e}"
    );
    assert!(!out_dir.exists(), "a refused run writes nothing");
    let out = run("4,5");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let exp: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("experiment.json")).unwrap())
            .unwrap();
    assert_eq!(exp["profile"]["seeds"], serde_json::json!([4, 5]));
    // the four sequences (CRL, CRL-DQ, CRL-DQS and fine-tuning) are trained once per seed
    let units = std::fs::read_dir(out_dir.join("units")).unwrap();
    let trainings: Vec<String> = units
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("crl-"))
        .collect();
    assert_eq!(trainings.len(), 8, "{trainings:?}");
    assert!(trainings
        .iter()
        .all(|n| n.ends_with("-s4") || n.ends_with("-s5")));
}
