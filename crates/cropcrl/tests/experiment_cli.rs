//! `cropcrl run` and `cropcrl report` on a miniature experiment: real trainings, baselines
//! and paired evaluations in seconds, checked for real values, resumability and sharding.

use assert_cmd::Command;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const MINI: &str = r#"
[experiment]
name = "mini"
section = "test"
title = "miniature"

[years.base]
file = "Weather/IUAF9901.WTH"
standin = { wgen_seed = 11, calendar_year = 1999 }

[[condition]]
name = "normal"
year = "base"

[[condition]]
name = "hot"
year = "base"
scenario = "t+3"

[[condition]]
name = "gen-normal"
year = "base"
wgen = true

[[condition]]
name = "gen-hot"
year = "base"
scenario = "t+3"
wgen = true

[[policy]]
name = "fixed"
train = { algo = "dqn", condition = "normal" }

[[policy]]
name = "hot-DQN"
train = { algo = "dqn", condition = "hot" }

[[policy]]
name = "joint"
joint = { algo = "dqn", conditions = ["normal", "hot"] }

[evaluation]
conditions = ["normal", "hot", "gen-normal", "gen-hot"]
seed = 3
baselines = ["none", "farmer:150", "oracle"]

[[report.figure]]
name = "fig"
title = "mini figure"
conditions = ["normal", "hot"]
policies = ["fixed", "hot-DQN", "none", "farmer:150", "oracle"]
normalise_to = { "normal" = "farmer:150", "hot" = "oracle" }
published = [{ condition = "hot", policy = "farmer:150", value = 0.66, source = "test" }]
claim = [{ better = "oracle", than = "none", on = "mean", source = "test" }]

[[report.table]]
name = "tab"
title = "mini table"
policy = "hot-DQN"
relative_to = "fixed"
conditions = ["gen-normal", "gen-hot"]
published = [{ condition = "gen-hot", reward_pct = 8.77, yield_pct = 2.5, n_pct = -21.28, leaching_pct = -50.0 }]

[profiles.smoke]
first_task_episodes = 2
later_task_episodes = 1
wgen_eval_episodes = 3
seeds = [0]
jobs = 2
dqn = { learning_starts = 30, batch_size = 8, buffer_size = 1000, eps_decay_steps = 100 }
oracle = { days = "0,35", amounts = "50,100,150", max_applications = 2 }
"#;

fn cropcrl(args: &[&str]) -> std::process::Output {
    Command::cargo_bin("cropcrl")
        .unwrap()
        .args(args)
        .output()
        .unwrap()
}

fn ok(out: &std::process::Output) -> String {
    assert!(
        out.status.success(),
        "stdout: {}\nstderr: {}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The columns of `policies.csv` before the intervals over seeds were added: outside checks
/// read them, so they stay first and in this order.
const POLICIES_COLUMNS: &str =
    "policy,condition,episodes,reward,yield_kg_ha,n_applied_kg_ha,n_leached_kg_ha";

/// `policies.csv` as (policy, condition) -> [episodes, reward, yield, N, leached].
fn policies(dir: &Path) -> BTreeMap<(String, String), Vec<f64>> {
    let text = std::fs::read_to_string(dir.join("report/policies.csv")).unwrap();
    let mut lines = text.lines();
    assert!(lines.next().unwrap().starts_with(POLICIES_COLUMNS));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let v = f[2..7].iter().map(|x| x.parse::<f64>().unwrap()).collect();
            ((f[0].to_string(), f[1].to_string()), v)
        })
        .collect()
}

/// A report CSV as rows of named fields.
fn csv_rows(path: &Path) -> Vec<BTreeMap<String, String>> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            header
                .iter()
                .cloned()
                .zip(r.iter().map(String::from))
                .collect()
        })
        .collect()
}

#[test]
fn a_miniature_experiment_runs_resumes_shards_and_reports_real_values() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("mini.toml");
    std::fs::write(&spec, MINI).unwrap();
    let out = tmp.path().join("res");
    let (spec_s, out_s) = (spec.to_str().unwrap(), out.to_str().unwrap());
    let stdout = ok(&cropcrl(&[
        "run",
        spec_s,
        "--out",
        out_s,
        "--profile",
        "smoke",
    ]));
    assert!(stdout.contains("report:"), "{stdout}");

    let table = policies(&out);
    // 3 policies + 3 baselines on 4 conditions
    assert_eq!(table.len(), 6 * 4, "{table:?}");
    for ((p, c), v) in &table {
        let episodes = if c.starts_with("gen") { 3.0 } else { 1.0 };
        assert_eq!(v[0], episodes, "{p} {c}");
        // Eq. 2: 0.07087 * yield - 0.39 * N - 1.95 * leaching; a barely trained policy may
        // apply far too much N, so only the upper end is bounded for it
        assert!(v[1].is_finite() && v[1] < 1200.0, "{p} {c} reward {}", v[1]);
        assert!((0.0..20000.0).contains(&v[2]), "{p} {c} yield {}", v[2]);
        assert!(v[3] >= 0.0 && v[4] >= 0.0, "{p} {c}");
        let recomputed = 0.07087 * v[2] - 0.39 * v[3] - 1.95 * v[4];
        assert!(
            (recomputed - v[1]).abs() < 0.01 * v[1].abs() + 1.0,
            "{p} {c}"
        );
    }
    for c in ["normal", "hot", "gen-normal", "gen-hot"] {
        let r = |p: &str| table[&(p.to_string(), c.to_string())][1];
        assert!(r("none") > 0.0 && r("none") < r("farmer:150"), "{c}");
        assert!(r("farmer:150") <= r("oracle") + 1e-6, "{c}");
        assert!(r("oracle") < 1200.0, "{c}");
        assert_eq!(table[&("none".to_string(), c.to_string())][3], 0.0);
        assert_eq!(table[&("farmer:150".to_string(), c.to_string())][3], 150.0);
    }
    // the reference policy of each condition is 1; the others are shares of it
    let fig = csv_rows(&out.join("report/fig.csv"));
    let norm = |p: &str, c: &str| -> String {
        let row = fig
            .iter()
            .find(|r| r["condition"] == c && r["policy"] == p)
            .unwrap_or_else(|| panic!("{p} {c} in\n{fig:?}"));
        row["normalised"].clone()
    };
    assert_eq!(norm("farmer:150", "normal"), "1.0000");
    assert_eq!(norm("oracle", "hot"), "1.0000");
    for (p, c, reference) in [
        ("none", "normal", "farmer:150"),
        ("fixed", "hot", "oracle"),
        ("hot-DQN", "normal", "farmer:150"),
    ] {
        let want = table[&(p.into(), c.into())][1] / table[&(reference.into(), c.into())][1];
        let got: f64 = norm(p, c).parse().unwrap();
        assert!(
            (got - want).abs() < 1e-3,
            "{p} {c}: {got} vs {want}\n{fig:?}"
        );
    }
    // the paired table has its 4 metrics per condition and the paper's row beside ours
    let tab = std::fs::read_to_string(out.join("report/tab.csv")).unwrap();
    assert_eq!(tab.lines().count(), 1 + 2 * 4, "{tab}");
    assert!(
        csv_rows(&out.join("report/tab.csv"))
            .iter()
            .any(|r| r["condition"] == "gen-hot"
                && r["metric"] == "reward"
                && r["pairs"] == "3"
                && r["paper_pct"] == "8.77"),
        "{tab}"
    );
    let md = std::fs::read_to_string(out.join("report/report.md")).unwrap();
    for want in [
        "Paper vs ours",
        "| farmer:150 in hot (test) | 0.660 |",
        "oracle > none on mean",
        "holds",
        "WGEN Ames season, seed 11",
    ] {
        assert!(md.contains(want), "{want:?} missing in\n{md}");
    }
    assert!(std::fs::read_to_string(out.join("report/fig.svg"))
        .unwrap()
        .starts_with("<svg"));
    // one training seed: values, and no invented interval
    assert!(md.contains("n = 1, no interval"), "{md}");
    let rows = csv_rows(&out.join("report/policies.csv"));
    let fixed = rows
        .iter()
        .find(|r| r["policy"] == "fixed" && r["condition"] == "gen-hot")
        .unwrap();
    assert_eq!(fixed["seeds"], "1");
    assert_eq!(fixed["reward_ci95_seeds_low"], "");
    // three seasons of one seed still give an interval over seasons
    let lo: f64 = fixed["reward_ci95_seeds_seasons_low"].parse().unwrap();
    let hi: f64 = fixed["reward_ci95_seeds_seasons_high"].parse().unwrap();
    let mean: f64 = fixed["reward"].parse().unwrap();
    assert!(lo <= mean && mean <= hi, "{fixed:?}");
    let claims = csv_rows(&out.join("report/fig_claims.csv"));
    assert_eq!(claims.len(), 1);
    assert_eq!(
        (claims[0]["seeds"].as_str(), claims[0]["holds"].as_str()),
        ("1", "every_seed")
    );
    // provenance of every unit
    let units: Vec<_> = std::fs::read_dir(out.join("units"))
        .unwrap()
        .flatten()
        .collect();
    assert!(!units.is_empty());
    for u in &units {
        let done: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(u.path().join("done.json")).unwrap())
                .unwrap();
        assert_eq!(
            done["provenance"]["cropcrl_version"],
            env!("CARGO_PKG_VERSION")
        );
        assert!(done["provenance"]["git_commit"]
            .as_str()
            .is_some_and(|s| !s.is_empty()));
        assert!(done["seconds"].as_f64().unwrap() >= 0.0);
    }

    // resumable: nothing left to do
    let again = cropcrl(&["run", spec_s, "--out", out_s, "--profile", "smoke"]);
    ok(&again);
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert!(
        stderr.contains(&format!("0 units run, {} already done", units.len())),
        "{stderr}"
    );

    // two shards + report merge to the same numbers
    let sharded = tmp.path().join("sharded");
    let sh = sharded.to_str().unwrap();
    let first = ok(&cropcrl(&[
        "run",
        spec_s,
        "--out",
        sh,
        "--profile",
        "smoke",
        "--shard",
        "1/2",
    ]));
    assert!(first.contains("cropcrl report"), "{first}");
    let half = ok(&cropcrl(&["report", sh]));
    assert!(half.contains("report:"));
    assert!(std::fs::read_to_string(sharded.join("report/report.md"))
        .unwrap()
        .contains("incomplete"));
    ok(&cropcrl(&[
        "run",
        spec_s,
        "--out",
        sh,
        "--profile",
        "smoke",
        "--shard",
        "2/2",
    ]));
    assert_eq!(policies(&sharded), table);
}

#[test]
fn two_training_seeds_give_intervals_per_seed_points_and_claims_over_seeds() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("mini.toml");
    std::fs::write(&spec, MINI.replace("seeds = [0]", "seeds = [0, 1]")).unwrap();
    let out = tmp.path().join("res");
    ok(&cropcrl(&[
        "run",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--profile",
        "smoke",
        "--quiet",
    ]));
    let report = out.join("report");
    let rows = csv_rows(&report.join("policies.csv"));
    let seeds = csv_rows(&report.join("policies_seeds.csv"));
    let num = |r: &BTreeMap<String, String>, k: &str| -> f64 {
        r[k].parse().unwrap_or_else(|_| panic!("{k} in {r:?}"))
    };
    for r in &rows {
        let (p, c) = (&r["policy"], &r["condition"]);
        let mine: Vec<&BTreeMap<String, String>> = seeds
            .iter()
            .filter(|s| &s["policy"] == p && &s["condition"] == c)
            .collect();
        if ["none", "farmer:150", "oracle"].contains(&p.as_str()) {
            // not trained: no interval over seeds, no per-seed rows
            assert_eq!(
                (r["seeds"].as_str(), r["reward_ci95_seeds_low"].as_str()),
                ("0", "")
            );
            assert!(mine.is_empty(), "{p}");
            continue;
        }
        assert_eq!(r["seeds"], "2", "{r:?}");
        assert_eq!(mine.len(), 2, "{p} {c}");
        // the most N of any season: the larger of the seeds' own, never below a seed's mean
        let most = num(r, "n_applied_max_kg_ha");
        for m in &mine {
            assert!(num(m, "n_applied_max_kg_ha") <= most, "{m:?} {r:?}");
            assert!(
                num(m, "n_applied_max_kg_ha") >= num(m, "n_applied_kg_ha"),
                "{m:?}"
            );
        }
        assert!(
            mine.iter().any(|m| num(m, "n_applied_max_kg_ha") == most),
            "{r:?}"
        );
        let (a, b) = (num(mine[0], "reward"), num(mine[1], "reward"));
        // by hand: mean (a + b) / 2; sd |a - b| / sqrt 2; t(0.975, 1 df) = 12.706, so the
        // half width is 12.706 * |a - b| / 2
        let mean = (a + b) / 2.0;
        let half = 12.706 * (a - b).abs() / 2.0;
        assert!((num(r, "reward") - mean).abs() < 1e-3, "{r:?}");
        assert!(
            (num(r, "reward_ci95_seeds_low") - (mean - half)).abs() < 2e-3,
            "{r:?}"
        );
        assert!(
            (num(r, "reward_ci95_seeds_high") - (mean + half)).abs() < 2e-3,
            "{r:?}"
        );
        let generated = c.starts_with("gen");
        assert_eq!(
            r["reward_ci95_seeds_seasons_low"].is_empty(),
            !generated,
            "{r:?}"
        );
    }
    // the figure: both normalisations, a point per seed, claims judged over seeds
    let fig = csv_rows(&report.join("fig.csv"));
    for r in &fig {
        let trained = ["fixed", "hot-DQN"].contains(&r["policy"].as_str());
        assert_eq!(r["seeds"], if trained { "2" } else { "0" }, "{r:?}");
        let want = num(r, "reward") / num(r, "oracle_reward");
        assert!(
            (num(r, "normalised_to_oracle") - want).abs() < 1e-3,
            "{r:?}"
        );
        if r["policy"] == "fixed" {
            let (lo, hi) = (
                num(r, "normalised_ci95_low"),
                num(r, "normalised_ci95_high"),
            );
            assert!(
                lo <= num(r, "normalised") && num(r, "normalised") <= hi,
                "{r:?}"
            );
        }
    }
    let oracle_hot = fig
        .iter()
        .find(|r| r["policy"] == "oracle" && r["condition"] == "hot")
        .unwrap();
    assert_eq!(oracle_hot["normalised_to_oracle"], "1.0000");
    let fig_seeds = csv_rows(&report.join("fig_seeds.csv"));
    // the figure's learned policies (fixed, hot-DQN) on 2 conditions, 2 seeds
    assert_eq!(fig_seeds.len(), 2 * 2 * 2, "{fig_seeds:?}");
    for r in fig_seeds.iter().filter(|r| r["condition"] == "hot") {
        // hot is normalised to the oracle in the spec: the two columns agree
        assert_eq!(r["normalised"], r["normalised_to_oracle"], "{r:?}");
    }
    for svg in ["fig.svg", "fig_oracle.svg"] {
        let text = std::fs::read_to_string(report.join(svg)).unwrap();
        // 8 seed points and the legend's dot
        assert_eq!(text.matches("<circle").count(), 8 + 1, "{svg}");
    }
    let claims = csv_rows(&report.join("fig_claims.csv"));
    assert_eq!(claims[0]["seeds"], "2");
    // oracle > none holds for both seeds (baselines: the same every seed)
    assert_eq!(
        (
            claims[0]["seeds_holding"].as_str(),
            claims[0]["holds"].as_str()
        ),
        ("2", "every_seed")
    );
    let tab = csv_rows(&report.join("tab.csv"));
    let rewards: Vec<_> = tab.iter().filter(|r| r["metric"] == "reward").collect();
    assert_eq!(rewards.len(), 2, "{tab:?}");
    for r in rewards {
        assert_eq!(r["seeds"], "2", "{r:?}");
        let (lo, hi) = (num(r, "seed_ci95_low_pct"), num(r, "seed_ci95_high_pct"));
        assert!(
            lo <= num(r, "relative_pct") && num(r, "relative_pct") <= hi,
            "{r:?}"
        );
    }
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    for want in [
        "training seeds [0, 1]",
        "Student-t 95 % intervals of the mean of the 2 per-seed values (1 degrees of freedom)",
        "(the paper's normalisation; this figure's own normalisation)",
        "in each condition (a second normalisation, beside the figure's own)",
        "Reward normalised to the oracle",
        "![fig_oracle](fig_oracle.svg)",
        "<br>s0 ",
        " / s1 ",
        "on every seed (2 of 2)",
        "reward over training seeds",
    ] {
        assert!(md.contains(want), "{want:?} missing in\n{md}");
    }
    assert!(!md.contains("n = 1, no interval"), "{md}");
}

#[test]
fn bad_specs_and_clobbering_are_refused_with_clear_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("bad.toml");
    std::fs::write(&spec, MINI.replace("seed = 3", "seed = 3\nepisodes = 9")).unwrap();
    let out = tmp.path().join("r");
    let e = cropcrl(&[
        "run",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--profile",
        "smoke",
    ]);
    assert!(!e.status.success());
    let stderr = String::from_utf8_lossy(&e.stderr);
    assert!(
        stderr.contains("bad.toml") && stderr.contains("unknown field `episodes`"),
        "{stderr}"
    );

    std::fs::write(&spec, MINI).unwrap();
    let e = cropcrl(&[
        "run",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--profile",
        "paper",
    ]);
    assert!(String::from_utf8_lossy(&e.stderr).contains("no profile \"paper\" (known: smoke)"));
    let e = cropcrl(&[
        "run",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--profile",
        "smoke",
        "--shard",
        "3/2",
    ]);
    assert!(String::from_utf8_lossy(&e.stderr).contains("I/N"));
    let e = cropcrl(&[
        "run",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--profile",
        "smoke",
        "--data-dir",
        tmp.path().to_str().unwrap(),
    ]);
    assert!(
        String::from_utf8_lossy(&e.stderr).contains("years.base.file"),
        "{}",
        String::from_utf8_lossy(&e.stderr)
    );
    let e = cropcrl(&["report", tmp.path().to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&e.stderr).contains("not an experiment results folder"));
}

const BASELINES_ONLY: &str = r#"
[experiment]
name = "baselines"
section = "test"
title = "baselines only"

[years.base]
file = "Weather/IUAF9901.WTH"
standin = { wgen_seed = 11, calendar_year = 1999 }

[[condition]]
name = "normal"
year = "base"

[evaluation]
conditions = ["normal"]
seed = 0
baselines = ["none", "farmer:150"]

[[report.figure]]
name = "fig"
title = "t"
conditions = ["normal"]
policies = ["none"]
normalise_to = "farmer:150"

[profiles.smoke]
first_task_episodes = 1
later_task_episodes = 1
wgen_eval_episodes = 1
seeds = [0]

[profiles.other]
first_task_episodes = 1
later_task_episodes = 1
wgen_eval_episodes = 1
seeds = [0, 1]
"#;

#[test]
fn a_folder_of_another_profile_is_not_clobbered() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("b.toml");
    std::fs::write(&spec, BASELINES_ONLY).unwrap();
    let out = tmp.path().join("r");
    let run = |profile: &str, force: bool| {
        let mut args = vec![
            "run",
            spec.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--profile",
            profile,
        ];
        if force {
            args.push("--force");
        }
        cropcrl(&args)
    };
    ok(&run("smoke", false));
    let e = run("other", false);
    assert!(!e.status.success());
    let stderr = String::from_utf8_lossy(&e.stderr);
    assert!(
        stderr.contains("profile smoke (now other)") && stderr.contains("--force"),
        "{stderr}"
    );
    ok(&run("other", true));
    let resolved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("experiment.json")).unwrap())
            .unwrap();
    assert_eq!(resolved["profile_name"], "other");
    // a none policy gets less than the farmer: normalised reward below 1
    let fig = csv_rows(&out.join("report/fig.csv"));
    let v: f64 = fig[0]["normalised"].parse().unwrap();
    assert!(v > 0.0 && v < 1.0, "{fig:?}");
}

#[test]
fn reuse_takes_the_trainings_of_the_same_code_only() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("mini.toml");
    std::fs::write(&spec, MINI).unwrap();
    let run = |out: &str, reuse: Option<&Path>| {
        let out = tmp.path().join(out);
        let mut args = vec![
            "run".to_string(),
            spec.display().to_string(),
            "--out".into(),
            out.display().to_string(),
            "--profile".into(),
            "smoke".into(),
        ];
        if let Some(r) = reuse {
            args.extend(["--reuse".into(), r.display().to_string()]);
        }
        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = cropcrl(&argv);
        ok(&o);
        (out, String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let (first, _) = run("first", None);
    // the three trainings (fixed, hot-DQN, joint) come from the first folder, and their
    // evaluations, run again, give the same numbers
    let (second, stderr) = run("second", Some(&first));
    assert!(stderr.contains(", 3 already done,"), "{stderr}");
    assert_eq!(policies(&second), policies(&first));
    let done: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(second.join("units/train-dqn-base-s0/done.json")).unwrap(),
    )
    .unwrap();
    let from = done["reused_from"].as_str().unwrap();
    assert!(from.ends_with("first/units/train-dqn-base-s0"), "{from}");
    // a training of other code is redone: the command line does not hold its defaults
    let path = first.join("units/train-dqn-base-s0/done.json");
    let mut done: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    done["provenance"]["git_commit"] = "0123abc".into();
    std::fs::write(&path, done.to_string()).unwrap();
    let (_, stderr) = run("third", Some(&first));
    assert!(
        stderr.contains("not reusing") && stderr.contains("trained by commit 0123abc"),
        "{stderr}"
    );
    assert!(stderr.contains(", 2 already done,"), "{stderr}");
    // and a report says when its units come from several versions
    ok(&cropcrl(&["report", first.to_str().unwrap()]));
    let md = std::fs::read_to_string(first.join("report/report.md")).unwrap();
    assert!(
        md.contains("computed by 2 versions of cropcrl") && md.contains("0123abc (1 units)"),
        "{md}"
    );
    let md = std::fs::read_to_string(second.join("report/report.md")).unwrap();
    assert!(md.contains("every unit computed by cropcrl "), "{md}");
}

/// Every shipped spec runs on the real DSSAT weather of `--data-dir` (its smoke profile).
#[test]
fn every_spec_runs_on_the_shared_data_dir() {
    let data = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/dssat"
    ));
    if !data.is_dir() {
        eprintln!("../shared not found: skipped");
        return;
    }
    let specs = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../experiments"));
    let mut names: Vec<PathBuf> = std::fs::read_dir(&specs)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    names.sort();
    assert!(names.len() >= 4, "{names:?}");
    for spec in names {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("out");
        let o = cropcrl(&[
            "run",
            spec.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--profile",
            "smoke",
            "--data-dir",
            data.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(
            o.status.success(),
            "{}: {}",
            spec.display(),
            String::from_utf8_lossy(&o.stderr)
        );
        let resolved = std::fs::read_to_string(out.join("experiment.json")).unwrap();
        assert!(resolved.contains("(real weather)"), "{}", spec.display());
        if spec.ends_with("irrigation_gainesville.toml") {
            water_is_reported(&out);
        }
    }
}

/// The water a policy applied reaches the report: DSSAT's automatic irrigation waters the
/// sandy Gainesville field, farmer practice alone does not.
fn water_is_reported(out: &Path) {
    let rows = csv_rows(&out.join("report/policies.csv"));
    let water = |policy: &str| -> f64 {
        let row = rows
            .iter()
            .find(|r| r["policy"] == policy && r["condition"] == "p-0")
            .unwrap_or_else(|| panic!("no {policy} row at p-0: {rows:?}"));
        row["irrigation_mm"].parse().unwrap()
    };
    assert_eq!(water("farmer:150"), 0.0);
    let most_n = |policy: &str| -> f64 {
        let row = rows
            .iter()
            .find(|r| r["policy"] == policy && r["condition"] == "p-0")
            .unwrap();
        row["n_applied_max_kg_ha"].parse().unwrap()
    };
    assert_eq!(most_n("farmer:150"), 150.0);
    assert_eq!(most_n("none"), 0.0);
    assert!(water("farmer:150+auto-irrigate:50") > 50.0, "{rows:?}");
    let md = std::fs::read_to_string(out.join("report/report.md")).unwrap();
    assert!(md.contains("| water mm |"), "{md}");
}

/// An evaluation unit marked done whose episodes.csv was emptied is not counted as done (run)
/// nor reported as n/a cells (report): both name the file.
#[test]
fn an_emptied_episode_file_of_a_finished_unit_is_refused_by_run_and_report() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("mini.toml");
    std::fs::write(&spec, MINI).unwrap();
    let out = tmp.path().join("res");
    let (spec_s, out_s) = (spec.to_str().unwrap(), out.to_str().unwrap());
    ok(&cropcrl(&[
        "run",
        spec_s,
        "--out",
        out_s,
        "--profile",
        "smoke",
        "--quiet",
    ]));
    let emptied = std::fs::read_dir(out.join("units"))
        .unwrap()
        .map(|e| e.unwrap().path().join("episodes.csv"))
        .find(|p| p.is_file())
        .expect("an evaluation unit");
    let text = std::fs::read_to_string(&emptied).unwrap();
    std::fs::write(&emptied, text.lines().next().unwrap().to_string() + "\n").unwrap();
    for args in [
        vec![
            "run",
            spec_s,
            "--out",
            out_s,
            "--profile",
            "smoke",
            "--quiet",
        ],
        vec!["report", out_s],
    ] {
        let o = cropcrl(&args);
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} should fail");
        assert!(e.contains("holds no episodes"), "{args:?}: {e}");
        assert!(e.contains(emptied.to_str().unwrap()), "{args:?}: {e}");
    }
}
