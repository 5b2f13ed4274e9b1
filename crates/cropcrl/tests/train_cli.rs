//! `cropcrl train`, `evaluate`, `simulate --policy runs/NAME`: tiny runs on the 1999 weather.

use serde_json::Value;
use std::path::Path;

mod common;
use common::{failure, ok_output as ok, read};

const WEATHER_1999: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/dssat/Weather/IUAF9901.WTH"
);

/// A tiny DQN run: few transitions before learning, small batches, checkpoints every 2 episodes.
fn train_dqn(out: &Path, episodes: &str, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "train",
        "--quiet",
        "--algo",
        "dqn",
        "--weather",
        WEATHER_1999,
        "--fill-missing",
        "--episodes",
        episodes,
        "--seed",
        "3",
        "--learning-starts",
        "50",
        "--batch-size",
        "32",
        "--target-update-interval",
        "100",
        "--checkpoint-every",
        "2",
        "--eval-episodes",
        "1",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    ok(&args)
}

/// One short PPO run (one episode, 1-epoch updates of 32-window batches) into `out`.
fn train_ppo(out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "train",
        "--quiet",
        "--algo",
        "ppo",
        "--weather",
        WEATHER_1999,
        "--fill-missing",
        "--episodes",
        "1",
        "--batch-size",
        "32",
        "--n-epochs",
        "1",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    ok(&args)
}

/// `cropcrl evaluate --policy POLICY` on the 1999 weather for `episodes` episodes, then `extra`.
fn evaluate_1999<'a>(policy: &'a Path, episodes: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "evaluate",
        "--policy",
        policy.to_str().unwrap(),
        "--weather",
        WEATHER_1999,
        "--fill-missing",
        "--episodes",
        episodes,
    ];
    args.extend_from_slice(extra);
    args
}

#[test]
fn dqn_trains_resumes_exactly_and_its_policy_evaluates_and_simulates() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    train_dqn(&a, "2", &[]);
    let run: Value = serde_json::from_str(&read(&a.join("run.json"))).unwrap();
    assert_eq!(run["algo"], "dqn");
    assert_eq!(run["seed"], 3);
    assert_eq!(run["cropcrl_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(run["agent"]["learning_starts"], 50);
    // The soil/cultivar options sit flat beside the other task options, as in runs written
    // before they became one struct, so those runs still load.
    let task = run["task"].as_object().unwrap();
    for key in [
        "soil",
        "profile",
        "cultivar",
        "genotype_dir",
        "weather",
        "population",
    ] {
        assert!(
            task.contains_key(key),
            "run.json task lacks {key}: {task:?}"
        );
    }
    assert!(!task.contains_key("field"), "{task:?}");
    assert!(a.join("checkpoint/online.safetensors").is_file());
    let log = read(&a.join("episodes.csv"));
    let lines: Vec<&str> = log.lines().collect();
    assert!(lines[0].starts_with(
        "episode,env,return,length,yield_kg_ha,n_applied_kg_ha,n_leached_kg_ha,epsilon,loss"
    ));
    assert_eq!(lines.len(), 3, "{log}");
    let first: Vec<&str> = lines[1].split(',').collect();
    assert_eq!(first[0], "1");
    let yield_kg_ha: f64 = first[4].parse().unwrap();
    assert!(yield_kg_ha > 0.0, "{}", lines[1]);
    let length: f64 = first[3].parse().unwrap();
    assert!(length > 100.0, "a 1999 season lasts months: {}", lines[1]);

    // no silent overwrite
    let err = failure(&[
        "train",
        "--quiet",
        "--algo",
        "dqn",
        "--episodes",
        "1",
        "--out",
        a.to_str().unwrap(),
    ]);
    assert!(
        err.contains("already exists") && err.contains("--resume"),
        "{err}"
    );
    // --force with invalid settings leaves the old run in place
    let err = failure(&[
        "train",
        "--quiet",
        "--force",
        "--algo",
        "ppo",
        "--learning-starts",
        "5",
        "--episodes",
        "1",
        "--out",
        a.to_str().unwrap(),
    ]);
    assert!(err.contains("DQN settings"), "{err}");
    assert!(a.join("run.json").is_file() && a.join("checkpoint/state.json").is_file());

    // 2 + 2 resumed episodes == 4 uninterrupted (same checkpoint boundaries)
    ok(&[
        "train",
        "--quiet",
        "--resume",
        "--episodes",
        "2",
        "--out",
        a.to_str().unwrap(),
    ]);
    train_dqn(&b, "4", &[]);
    let (log_a, log_b) = (read(&a.join("episodes.csv")), read(&b.join("episodes.csv")));
    assert_eq!(log_a.lines().count(), 5, "{log_a}");
    assert_eq!(log_a, log_b);
    // one greedy evaluation per checkpoint (episodes 2 and 4), identical across the resume
    let (eval_a, eval_b) = (read(&a.join("eval.csv")), read(&b.join("eval.csv")));
    let rows: Vec<&str> = eval_a.lines().collect();
    assert_eq!(rows.len(), 3, "{eval_a}");
    assert!(
        rows[1].starts_with("2,1,") && rows[2].starts_with("4,1,"),
        "{eval_a}"
    );
    assert_eq!(eval_a, eval_b);
    let w = |p: &Path| std::fs::read(p.join("checkpoint/online.safetensors")).unwrap();
    assert_eq!(
        w(&a),
        w(&b),
        "resumed weights differ from the uninterrupted run"
    );
    // best/ is the policy of the best greedy evaluation, usable as a policy directory
    let best_reward = rows[1..]
        .iter()
        .map(|r| r.split(',').nth(2).unwrap().parse::<f64>().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    let best = a.join("best");
    let out = ok(&evaluate_1999(
        &best,
        "1",
        &["--seed", "1000000", "--format", "json"],
    ));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let reward = v["tasks"][0]["reward"]["mean"].as_f64().unwrap();
    assert!(
        (reward - best_reward).abs() < 1e-4,
        "best/ gives {reward}, eval.csv best {best_reward}"
    );
    // the learning curve is redrawn at each checkpoint
    let png = std::fs::read(a.join("curve.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let last: Vec<&str> = log_a.lines().last().unwrap().split(',').collect();
    let loss: f64 = last[8].parse().unwrap();
    assert!(loss.is_finite(), "updates happened by episode 4: {last:?}");

    // evaluate: mean and CI of reward, yield, N and leaching
    let out = ok(&evaluate_1999(&a, "2", &["--format", "json"]));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let task = &v["tasks"][0];
    assert_eq!(task["episodes"], 2);
    for key in [
        "reward",
        "yield_kg_ha",
        "n_applied_kg_ha",
        "n_leached_kg_ha",
    ] {
        let m = &task[key];
        let (lo, mean, hi) = (
            m["ci95_low"].as_f64().unwrap(),
            m["mean"].as_f64().unwrap(),
            m["ci95_high"].as_f64().unwrap(),
        );
        assert!(lo <= mean && mean <= hi, "{key}: {m}");
    }

    // simulate --policy runs/NAME: the same greedy policy, the same fixed weather
    let out = ok(&[
        "simulate",
        "--quiet",
        "--policy",
        a.to_str().unwrap(),
        "--weather",
        WEATHER_1999,
        "--fill-missing",
        "--format",
        "json",
    ]);
    let s: Value = serde_json::from_slice(&out.stdout).unwrap();
    let reward = s["episodes"][0]["reward"].as_f64().unwrap();
    let mean = task["reward"]["mean"].as_f64().unwrap();
    assert!(
        (reward - mean).abs() < 1e-9,
        "simulate {reward} vs evaluate {mean}"
    );
}

#[test]
fn ppo_trains_a_rollout_and_writes_a_loadable_policy() {
    let dir = tempfile::tempdir().unwrap();
    // a missing parent of --out is created and named, not made in silence
    let out = dir.path().join("new").join("ppo");
    let made = train_ppo(
        &out,
        &[
            "--n-steps",
            "64",
            "--num-envs",
            "2",
            "--anneal-lr",
            "--target-kl",
            "0.02",
        ],
    );
    let stderr = String::from_utf8_lossy(&made.stderr);
    let note = format!(
        "{} did not exist; created it",
        dir.path().join("new").display()
    );
    assert!(stderr.contains(&note), "{stderr}");
    let log = read(&out.join("episodes.csv"));
    assert!(log.lines().count() >= 2, "{log}");
    // the decay spans the run's episodes and is recorded with the run and its checkpoint
    for file in ["run.json", "checkpoint/config.json"] {
        let v: Value = serde_json::from_str(&read(&out.join(file))).unwrap();
        let agent = if file == "run.json" { &v["agent"] } else { &v };
        assert_eq!(agent["lr_anneal"]["to_episode"], Value::from(1), "{file}");
        assert_eq!(agent["target_kl"], Value::from(0.02), "{file}");
    }
    assert!(out.join("checkpoint/actor.safetensors").is_file());
    let out = ok(&evaluate_1999(&out, "1", &["--format", "csv"]));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.starts_with("task,episodes,metric,mean,ci95_low,ci95_high,std\n"),
        "{text}"
    );
    assert_eq!(text.lines().count(), 5, "{text}");
    // --sample-actions: the policy's own distribution, reproducible per episode seed
    let run = dir.path().join("new").join("ppo");
    let sampled = |seed: &str| -> Value {
        let out = ok(&evaluate_1999(
            &run,
            "2",
            &["--seed", seed, "--sample-actions", "--format", "json"],
        ));
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let (a, b, c) = (sampled("0"), sampled("0"), sampled("7"));
    assert_eq!(a["actions"], "sampled");
    for metric in ["reward", "n_applied_kg_ha", "yield_kg_ha"] {
        assert_eq!(
            a["tasks"][0][metric], b["tasks"][0][metric],
            "same seeds, same draws"
        );
    }
    // an untrained actor is near uniform over 21 doses: ~100 kg/ha a day, never the same
    // season twice
    assert_ne!(
        a["tasks"][0]["n_applied_kg_ha"],
        c["tasks"][0]["n_applied_kg_ha"]
    );
    assert!(a["tasks"][0]["n_applied_kg_ha"]["mean"].as_f64().unwrap() > 1000.0);
    // simulate --sample-actions: the same draws as evaluate's (the same mean reward)
    let simulated = |extra: &[&str]| -> Value {
        let mut args = vec![
            "simulate",
            "--quiet",
            "--policy",
            run.to_str().unwrap(),
            "--weather",
            WEATHER_1999,
            "--fill-missing",
            "--episodes",
            "2",
            "--format",
            "json",
        ];
        args.extend_from_slice(extra);
        serde_json::from_slice(&ok(&args).stdout).unwrap()
    };
    let (sampled_sim, greedy_sim) = (simulated(&["--sample-actions"]), simulated(&[]));
    let mean_reward = sampled_sim["mean"]["reward"].as_f64().unwrap();
    let evaluated = a["tasks"][0]["reward"]["mean"].as_f64().unwrap();
    assert!(
        (mean_reward - evaluated).abs() < 1e-9,
        "simulate {mean_reward} vs evaluate {evaluated}"
    );
    assert_ne!(sampled_sim["mean"], greedy_sim["mean"]);
}

#[test]
fn bad_arguments_are_explained() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nothing");
    let m = missing.to_str().unwrap();
    let err = failure(&["train", "--resume", "--episodes", "1", "--out", m]);
    assert!(err.contains("run.json"), "{err}");
    let err = failure(&[
        "train",
        "--algo",
        "ppo",
        "--learning-starts",
        "5",
        "--episodes",
        "1",
        "--out",
        m,
    ]);
    assert!(err.contains("DQN settings"), "{err}");
    let err = failure(&[
        "train",
        "--algo",
        "ppo",
        "--dueling",
        "--episodes",
        "1",
        "--out",
        m,
    ]);
    assert!(
        err.contains("DQN settings") && err.contains("--dueling"),
        "{err}"
    );
    let err = failure(&[
        "train",
        "--algo",
        "dqn",
        "--anneal-lr",
        "--episodes",
        "1",
        "--out",
        m,
    ]);
    assert!(err.contains("PPO settings"), "{err}");
    for (flag, value) in [("--gae-lambda", "1.0"), ("--initial-noop-prob", "0.99")] {
        let err = failure(&[
            "train",
            "--algo",
            "dqn",
            flag,
            value,
            "--episodes",
            "1",
            "--out",
            m,
        ]);
        assert!(err.contains("PPO settings") && err.contains(flag), "{err}");
    }
    let err = failure(&[
        "train",
        "--algo",
        "ppo",
        "--target-kl=-1",
        "--episodes",
        "1",
        "--out",
        m,
    ]);
    assert!(err.contains("target_kl"), "{err}");
    let err = failure(&["train", "--algo", "dqn", "--episodes", "0", "--out", m]);
    assert!(err.contains("--episodes"), "{err}");
    let dqn = dir.path().join("dqn");
    train_dqn(&dqn, "1", &[]);
    let err = failure(&evaluate_1999(&dqn, "1", &["--sample-actions"]));
    assert!(err.contains("DQN policy"), "{err}");
    let dqn_dir = dqn.to_str().unwrap();
    let err = failure(&["simulate", "--policy", dqn_dir, "--sample-actions"]);
    assert!(err.contains("DQN policy"), "{err}");
    let err = failure(&["simulate", "--policy", "farmer:150", "--sample-actions"]);
    assert!(err.contains("\"farmer:150\" is a baseline"), "{err}");
    assert!(
        !missing.exists(),
        "a refused run must not create its directory"
    );
    let err = failure(&[
        "evaluate",
        "--policy",
        dir.path().to_str().unwrap(),
        "--episodes",
        "1",
    ]);
    assert!(err.contains("not a training run directory"), "{err}");
    let err = failure(&["simulate", "--policy", dir.path().to_str().unwrap()]);
    assert!(err.contains("run.json"), "{err}");
}

#[test]
fn defaults_learn_settings_the_paper_preset_is_exact_and_old_runs_still_load() {
    let dir = tempfile::tempdir().unwrap();
    let (d, p) = (dir.path().join("default"), dir.path().join("paper"));
    train_dqn(&d, "1", &[]);
    train_dqn(&p, "1", &["--preset", "paper"]);
    let agent = |dir: &Path| -> Value {
        serde_json::from_str::<Value>(&read(&dir.join("run.json"))).unwrap()["agent"].clone()
    };
    let (a, b) = (agent(&d), agent(&p));
    assert_eq!(
        (&a["net"]["dueling"], &b["net"]["dueling"]),
        (&Value::from(false), &Value::from(false))
    );
    // a dueling network (21 advantages and a value) is recorded, saved and loads to act
    let u = dir.path().join("dueling");
    train_dqn(&u, "1", &["--dueling"]);
    assert_eq!(agent(&u)["net"]["dueling"], Value::from(true));
    ok(&evaluate_1999(&u, "1", &[]));
    // N and water: a branching head and factored exploration over [21 N, 6 water levels],
    // recorded in run.json; a one-decision run records neither
    let all = dir.path().join("all");
    train_dqn(&all, "1", &["--actions", "all"]);
    let factors = Value::from(vec![21, 6]);
    assert_eq!(agent(&all)["net"]["branches"], factors);
    assert_eq!(agent(&all)["explore_factors"], factors);
    assert!(a["net"].get("branches").is_none() && a.get("explore_factors").is_none());
    let out = dir.path().join("all-dueling");
    let err = failure(&[
        "train",
        "--algo",
        "dqn",
        "--actions",
        "all",
        "--dueling",
        "--weather",
        WEATHER_1999,
        "--fill-missing",
        "--episodes",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        err.contains("--dueling") && err.contains("branching"),
        "{err}"
    );
    assert_eq!(
        (&a["gamma"], &b["gamma"]),
        (&Value::from(1.0), &Value::from(0.99))
    );
    assert_eq!(
        (
            &a["adam"]["lr"],
            &a["reward_scale"],
            &a["n_step"],
            &a["explore_default_prob"]
        ),
        (
            &Value::from(1e-4),
            &Value::from(0.01),
            &Value::from(5),
            &Value::from(0.9)
        )
    );
    assert_eq!(
        (
            &b["adam"]["lr"],
            &b["reward_scale"],
            &b["n_step"],
            &b["explore_default_prob"]
        ),
        (
            &Value::from(1e-5),
            &Value::from(1.0),
            &Value::from(1),
            &Value::from(0.0)
        )
    );
    // a run written before these options existed (no such fields) still evaluates
    for file in ["run.json", "checkpoint/config.json"] {
        let path = p.join(file);
        let mut v: Value = serde_json::from_str(&read(&path)).unwrap();
        let cfg = if file == "run.json" {
            &mut v["agent"]
        } else {
            &mut v
        };
        let map = cfg.as_object_mut().unwrap();
        for key in [
            "reward_scale",
            "n_step",
            "explore_default_prob",
            "explore_default_action",
        ] {
            assert!(map.remove(key).is_some(), "{file}: {key}");
        }
        let net = map.get_mut("net").unwrap().as_object_mut().unwrap();
        assert!(net.remove("dueling").is_some(), "{file}: net.dueling");
        std::fs::write(&path, serde_json::to_string(&v).unwrap()).unwrap();
    }
    ok(&evaluate_1999(&p, "1", &[]));
    ok(&[
        "train",
        "--quiet",
        "--resume",
        "--episodes",
        "1",
        "--out",
        p.to_str().unwrap(),
    ]);
}

#[test]
fn ppo_defaults_are_undiscounted_monte_carlo_with_a_decaying_rate() {
    let dir = tempfile::tempdir().unwrap();
    let agent = |name: &str, extra: &[&str]| -> Value {
        let out = dir.path().join(name);
        train_ppo(&out, &[&["--n-steps", "32"], extra].concat());
        serde_json::from_str::<Value>(&read(&out.join("run.json"))).unwrap()["agent"].clone()
    };
    let settings = |a: &Value| {
        (
            a["gamma"].clone(),
            a["gae_lambda"].clone(),
            a["lr_anneal"].is_null(),
        )
    };
    let d = agent("default", &[]);
    assert_eq!(settings(&d), (Value::from(1.0), Value::from(1.0), false));
    assert_eq!(d["lr_anneal"]["to_episode"], Value::from(1));
    let p = agent("paper", &["--preset", "paper"]);
    assert_eq!(settings(&p), (Value::from(0.99), Value::from(0.95), true));
    let c = agent("constant", &["--constant-lr", "--gamma", "0.99"]);
    assert_eq!(settings(&c), (Value::from(0.99), Value::from(1.0), true));
    // N and water: the actor is a branching head (a categorical per decision), the critic
    // and a one-decision actor are not; its policy acts greedily and sampled
    let all = agent("all", &["--actions", "all", "--initial-noop-prob", "0.9"]);
    assert_eq!(all["actor"]["branches"], Value::from(vec![21, 6]));
    assert!(all["critic"].get("branches").is_none() && d["actor"].get("branches").is_none());
    let policy = dir.path().join("all");
    ok(&evaluate_1999(&policy, "1", &[]));
    ok(&evaluate_1999(&policy, "1", &["--sample-actions"]));
    let err = failure(&[
        "train",
        "--algo",
        "ppo",
        "--anneal-lr",
        "--constant-lr",
        "--out",
        dir.path().join("both").to_str().unwrap(),
    ]);
    assert!(err.contains("--constant-lr"), "{err}");
}

#[test]
fn a_task_file_of_several_tasks_trains_one_joint_policy() {
    let dir = tempfile::tempdir().unwrap();
    let tasks = dir.path().join("joint.toml");
    let table = |name: &str, scenario: &str| {
        format!("[[task]]\nname = \"{name}\"\nweather = \"{WEATHER_1999}\"\nscenario = \"{scenario}\"\nfill_missing = true\n")
    };
    std::fs::write(
        &tasks,
        table("today", "none") + &table("hot-dry", "t+3,p-50"),
    )
    .unwrap();
    let out = dir.path().join("run");
    let task = tasks.to_str().unwrap();
    ok(&joint_train_args(task, out.to_str().unwrap()));
    let episodes = read(&out.join("episodes.csv"));
    assert_eq!(episodes.lines().count(), 5, "{episodes}");
    // the trained policy evaluates on each task of the file
    let sim = ok(&[
        "simulate",
        "--policy",
        out.to_str().unwrap(),
        "--task",
        task,
        "--episodes",
        "1",
        "--quiet",
        "--format",
        "csv",
    ]);
    assert_eq!(String::from_utf8_lossy(&sim.stdout).lines().count(), 3);
    // generated weather cannot join
    std::fs::write(
        &tasks,
        table("today", "none") + "[[task]]\nname = \"gen\"\nwgen = true\n",
    )
    .unwrap();
    let refused = dir.path().join("run2");
    let e = failure(&joint_train_args(task, refused.to_str().unwrap()));
    assert!(e.contains("WGEN") && e.contains("task `gen`"), "{e}");
}

/// A tiny DQN run on a task file (4 episodes, learning after 50 transitions).
fn joint_train_args<'a>(task: &'a str, out: &'a str) -> Vec<&'a str> {
    vec![
        "train",
        "--quiet",
        "--algo",
        "dqn",
        "--task",
        task,
        "--episodes",
        "4",
        "--learning-starts",
        "50",
        "--batch-size",
        "16",
        "--out",
        out,
    ]
}

/// A log emptied (or cut) after a run is refused on --resume, and left as it was: resuming
/// would lose the rows of the checkpoint's episodes for good.
#[test]
fn resume_refuses_an_emptied_episode_log_and_keeps_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    train_dqn(&out, "2", &[]);
    let log = out.join("episodes.csv");
    let header = read(&log).lines().next().unwrap().to_string() + "\n";
    std::fs::write(&log, &header).unwrap();
    let o = out.to_str().unwrap();
    let e = failure(&[
        "train",
        "--quiet",
        "--resume",
        "--episodes",
        "2",
        "--out",
        o,
    ]);
    assert!(
        e.contains("cannot resume") && e.contains("0 episode rows"),
        "{e}"
    );
    assert!(e.contains("holds 2 episodes"), "{e}");
    assert_eq!(read(&log), header);
}

/// A run checkpointed before its first update (its loss is NaN, written as JSON null) resumes.
#[test]
fn a_run_stopped_before_its_first_update_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = out.to_str().unwrap();
    let first = [
        "train",
        "--quiet",
        "--algo",
        "dqn",
        "--wgen",
        "--episodes",
        "1",
    ];
    ok(&[&first[..], &["--out", o]].concat());
    let state = read(&out.join("checkpoint").join("state.json"));
    assert!(state.contains("\"updates\": 0"), "{state}");
    assert!(state.contains("\"last_loss\": null"), "{state}");
    ok(&[
        "train",
        "--quiet",
        "--resume",
        "--episodes",
        "2",
        "--out",
        o,
    ]);
    let log = read(&out.join("episodes.csv"));
    assert_eq!(log.lines().count(), 4, "a header and 1 + 2 episodes: {log}");
}

/// Ctrl-C (SIGINT) on a training says what was kept and how to resume, and exits with 130.
#[test]
fn sigint_says_how_to_resume_and_exits_130() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_cropcrl"))
        .args([
            "train",
            "--quiet",
            "--algo",
            "dqn",
            "--wgen",
            "--episodes",
            "100000",
        ])
        .arg("--out")
        .arg(&out)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // wait until the run has started (its run.json is written before training)
    for _ in 0..200 {
        if out.join("run.json").is_file() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let killed = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let done = child.wait_with_output().unwrap();
    let e = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(130), "{e}");
    assert!(e.contains("interrupted") && e.contains("--resume"), "{e}");
}
