//! `cropcrl crl`: a tiny two-task sequence on a generated weather year and a scenario of
//! it; its task folders are policies that `evaluate` accepts and that score what matrix.csv
//! says; refusing to clobber, exact resume, clear errors.

use serde_json::Value;
use std::path::Path;

mod common;
use common::{cropcrl, failure, ok, read};

/// One generated Ames year (no shared data needed).
fn weather(dir: &Path) -> String {
    let path = dir.join("GEN.WTH");
    ok(&[
        "weather",
        "generate",
        "--years",
        "1",
        "--seed",
        "4",
        "--out",
        path.to_str().unwrap(),
    ]);
    path.to_str().unwrap().to_string()
}

fn crl(method: &str, base: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "crl",
        "--quiet",
        "--method",
        method,
        "--base",
        base,
        "--tasks",
        "t+0,t+3;p-40",
        "--episodes",
        "2,1",
        "--seed",
        "2",
        "--learning-starts",
        "60",
        "--batch-size",
        "16",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    cropcrl(&args)
}

#[test]
fn crl_writes_policies_matrix_and_metrics_and_resumes_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let base = weather(dir.path());
    let out = dir.path().join("run");
    let r = crl("crl-eq", &base, &out, &["--fisher-samples", "50"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let matrix = read(&out.join("matrix.csv"));
    let mut lines = matrix.lines();
    assert_eq!(lines.next(), Some("after_task,t+0,t+3;p-40"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').skip(1).map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 2);
    let config: Value = serde_json::from_str(&read(&out.join("config.json"))).unwrap();
    assert_eq!(config["method"], "crl-eq");
    assert_eq!(config["tasks"][1]["task"]["scenario"], "t+3,p-40");
    let metrics: Value = serde_json::from_str(&read(&out.join("metrics.json"))).unwrap();
    let last_mean = (rows[1][0] + rows[1][1]) / 2.0;
    assert!((metrics["average_performance"].as_f64().unwrap() - last_mean).abs() < 1e-4);
    let bwt = rows[1][0] - rows[0][0];
    assert!((metrics["bwt"].as_f64().unwrap() - bwt).abs() < 1e-4);
    assert!(read(&out.join("task-0/checkpoint/continual/ewc/ewc.json")).contains("lambda"));
    // The EWC penalty is logged per episode: none while the first task trains (no finished
    // task to anchor to), positive once the second task's updates move the weights.
    let penalties = |task: &str| -> Vec<f64> {
        let log = read(&out.join(task).join("episodes.csv"));
        let mut lines = log.lines();
        let header = lines.next().unwrap();
        assert!(header.ends_with(",loss,transitions,penalty"), "{header}");
        lines
            .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
            .collect()
    };
    assert!(penalties("task-0").iter().all(|&p| p == 0.0));
    assert!(penalties("task-1").last().is_some_and(|&p| p > 0.0));
    assert_eq!(
        &std::fs::read(out.join("heatmap.png")).unwrap()[1..4],
        b"PNG"
    );

    // task-1 is a policy: evaluate scores on the hot-dry task what the matrix says
    let eval = ok(&[
        "evaluate",
        "--policy",
        out.join("task-1").to_str().unwrap(),
        "--weather",
        &base,
        "--scenario",
        "t+3,p-40",
        "--episodes",
        "1",
        "--seed",
        "1000000",
        "--format",
        "json",
    ]);
    let eval: Value = serde_json::from_str(&eval).unwrap();
    let reward = eval["tasks"][0]["reward"]["mean"].as_f64().unwrap();
    assert!(
        (reward - rows[1][1]).abs() < 1e-3,
        "{reward} vs {}",
        rows[1][1]
    );

    // no clobbering; an interrupted second task resumes to the same matrix
    let e = String::from_utf8_lossy(&crl("crl-eq", &base, &out, &[]).stderr).into_owned();
    assert!(e.contains("--force"), "{e}");
    std::fs::remove_dir_all(out.join("task-1")).unwrap();
    ok(&["crl", "--quiet", "--resume", "--out", out.to_str().unwrap()]);
    assert_eq!(read(&out.join("matrix.csv")), matrix);
}

#[test]
fn crl_rq_and_bad_tasks() {
    let dir = tempfile::tempdir().unwrap();
    let base = weather(dir.path());
    let out = dir.path().join("rq");
    let r = crl(
        "crl-rq",
        &base,
        &out,
        &["--memory-size", "100", "--rehearsal-conservative", "0.5"],
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(out
        .join("task-0/checkpoint/continual/rehearsal/pool-0.safetensors")
        .is_file());
    let config: Value = serde_json::from_str(&read(&out.join("config.json"))).unwrap();
    let text = config.to_string();
    assert!(
        text.contains(r#""conservative_alpha":0.5"#) && text.contains(r#""pool_size":100"#),
        "{text}"
    );
    for (method, value, want) in [
        ("crl-eq", "0.5", "applies to crl-rq"),
        ("crl-rq", "-1", "finite number >= 0"),
    ] {
        let o = dir.path().join(format!("c-{method}"));
        let r = crl(method, &base, &o, &["--rehearsal-conservative", value]);
        let e = String::from_utf8_lossy(&r.stderr);
        assert!(
            !r.status.success() && e.contains(want),
            "{method} {value}: {e}"
        );
        assert!(!o.exists());
    }
    let o = dir.path().join("x");
    let o = o.to_str().unwrap();
    let e = failure(&["crl", "--method", "dqn", "--tasks", "t+2", "--out", o]);
    assert!(e.contains("--base"), "{e}");
    let e = failure(&["crl", "--method", "dqn", "--tasks", "1982", "--out", o]);
    assert!(e.contains("--data-dir"), "{e}");
    let e = failure(&[
        "crl",
        "--method",
        "dqn",
        "--tasks",
        "nowhere.WTH",
        "--out",
        o,
    ]);
    assert!(e.contains("nowhere.WTH"), "{e}");
    let e = failure(&[
        "crl",
        "--method",
        "dqn",
        "--base",
        &base,
        "--tasks",
        "t+0",
        "--out",
        o,
        "--ewc-lambda",
        "5",
    ]);
    assert!(e.contains("crl-eq"), "{e}");
    assert!(!Path::new(o).exists());
}

#[test]
fn a_sequence_can_start_from_another_runs_first_task_and_ends_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let base = weather(dir.path());
    let lender = dir.path().join("eq");
    let r = crl("crl-eq", &base, &lender, &["--fisher-samples", "50"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let own = dir.path().join("dq");
    let r = crl("crl-dq", &base, &own, &[]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let borrowed = dir.path().join("dq-borrowed");
    let from = ["--first-task-from", lender.to_str().unwrap()];
    let r = crl("crl-dq", &base, &borrowed, &from);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(
        read(&borrowed.join("matrix.csv")),
        read(&own.join("matrix.csv")),
        "distillation from the EWC run's first task = distillation trained from scratch"
    );
    let config: Value = serde_json::from_str(&read(&borrowed.join("config.json"))).unwrap();
    assert_eq!(
        config["first_task_from"],
        Value::from(lender.to_str().unwrap())
    );
    // other settings, or a lender whose strategy changes the agent, are refused
    let other_history = crl(
        "crl-dq",
        &base,
        &dir.path().join("x"),
        &[&from[..], &["--history", "3"]].concat(),
    );
    let e = refused(&other_history);
    assert!(
        e.contains("its agent settings differ at net.window_len from this run's (5 vs 3)"),
        "{e}"
    );
    let rq = dir.path().join("rq");
    assert!(crl("crl-rq", &base, &rq, &[]).status.success());
    let e = refused(&crl(
        "crl-dq",
        &base,
        &dir.path().join("y"),
        &["--first-task-from", rq.to_str().unwrap()],
    ));
    assert!(e.contains("its method crl-rq"), "{e}");
}

/// The stderr of a run that must have failed.
fn refused(out: &std::process::Output) -> String {
    assert!(!out.status.success(), "should fail");
    String::from_utf8_lossy(&out.stderr).into_owned()
}
