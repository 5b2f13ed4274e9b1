//! `cropcrl env-server`: the JSON-lines protocol, and the Python adapter that speaks it
//! (python/tests/test_cropcrl_gym.py, run here when python3 is there).

use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_cropcrl");

struct Server {
    child: Child,
    input: ChildStdin,
    output: BufReader<ChildStdout>,
}

impl Server {
    fn start(args: &[&str]) -> (Server, Value) {
        let mut child = Command::new(BIN)
            .arg("env-server")
            .args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let input = child.stdin.take().unwrap();
        let output = BufReader::new(child.stdout.take().unwrap());
        let mut server = Server {
            child,
            input,
            output,
        };
        let hello = server.read();
        (server, hello)
    }

    fn read(&mut self) -> Value {
        let line = self.read_text();
        serde_json::from_str(&line).unwrap_or_else(|e| panic!("{line:?}: {e}"))
    }

    /// The next response line as written.
    fn read_text(&mut self) -> String {
        let mut line = String::new();
        self.output.read_line(&mut line).unwrap();
        line
    }

    fn send(&mut self, line: &str) -> Value {
        self.write(line);
        self.read()
    }

    fn write(&mut self, line: &str) {
        writeln!(self.input, "{line}").unwrap();
        self.input.flush().unwrap();
    }

    fn request(&mut self, request: Value) -> Value {
        self.send(&request.to_string())
    }
}

fn error_of(reply: &Value) -> &str {
    reply["error"]
        .as_str()
        .unwrap_or_else(|| panic!("no error in {reply}"))
}

/// The summary info as the responses write it: the fields of the Python info dicts, in their
/// order, one number format each.
#[test]
fn summary_info_is_written_field_by_field_in_its_order() {
    let (mut server, _) = Server::start(&[]);
    let info = |line: String| {
        line[line.find("\"info\":").unwrap()..]
            .trim_end()
            .to_string()
    };
    server.write(r#"{"cmd": "reset", "seed": 3}"#);
    assert_eq!(
        info(server.read_text()),
        r#""info":{"seed":3,"steps":0,"dap":-1,"istage":7,"status":"running","n_today_kg_ha":0.0,"n_applied_kg_ha":0.0,"leached_today_kg_ha":0.0,"leached_kg_ha":0.0,"yield_kg_ha":0.0,"irrigation_today_mm":0.0,"irrigation_mm":0.0}}"#
    );
    server.write(r#"{"cmd": "step", "action": 15}"#);
    assert_eq!(
        info(server.read_text()),
        r#""info":{"seed":3,"steps":1,"dap":0,"istage":8,"status":"running","n_today_kg_ha":150.0,"n_applied_kg_ha":150.0,"leached_today_kg_ha":0.0,"leached_kg_ha":0.0,"yield_kg_ha":0.0,"irrigation_today_mm":0.0,"irrigation_mm":0.0}}"#
    );
}

#[test]
fn hello_declares_table1_the_paper_actions_and_reward() {
    let (mut server, hello) = Server::start(&[]);
    assert_eq!(hello["protocol"], "cropcrl-env/1");
    assert_eq!(hello["task"], "wgen-ames");
    let names: Vec<&str> = hello["observation"]["names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    assert_eq!(
        &names[..5],
        ["cumsumfert", "dap", "istage", "pltpop", "rain"]
    );
    assert_eq!(
        &names[names.len() - 4..],
        ["tmax", "tmin", "vstage", "xlai"]
    );
    assert!(names.contains(&"sw1"));
    let low = hello["observation"]["low"].as_array().unwrap();
    assert_eq!(low.len(), names.len());
    // an unbounded side is null (JSON has no infinity): tmax may be below zero
    assert_eq!(low[names.len() - 4], Value::Null);
    assert_eq!(
        hello["action"],
        json!({"kind": "discrete", "n": 21, "step_kg_ha": 10.0})
    );
    assert_eq!(
        hello["reward"],
        json!({"w1": 0.07087, "w2": 0.39, "w3": 1.95, "w4": 0.39})
    );
    assert_eq!(server.request(json!({"cmd": "spaces"})), hello);
    assert_eq!(
        server.request(json!({"cmd": "close"})),
        json!({"closed": true})
    );
    assert!(server.child.wait().unwrap().success());
}

#[test]
fn reward_of_each_step_is_eq2_and_sums_to_the_season() {
    let (mut server, _) = Server::start(&[]);
    let reset = server.request(json!({"cmd": "reset", "seed": 11}));
    assert_eq!(reset["info"]["seed"], 11);
    let first = server.request(json!({"cmd": "step", "action": 10}));
    // 100 kg N today: -w2 * 100, minus w3 times that day's leaching
    let leached = first["info"]["leached_today_kg_ha"].as_f64().unwrap();
    let want = -0.39 * 100.0 - 1.95 * leached;
    assert!((first["reward"].as_f64().unwrap() - want).abs() < 1e-9);
    let mut total = first["reward"].as_f64().unwrap();
    let mut last = first;
    while !(last["terminated"].as_bool().unwrap() || last["truncated"].as_bool().unwrap()) {
        last = server.request(json!({"cmd": "step", "action": 0}));
        total += last["reward"].as_f64().unwrap();
    }
    let info = &last["info"];
    let want = 0.07087 * info["yield_kg_ha"].as_f64().unwrap()
        - 0.39 * 100.0
        - 1.95 * info["leached_kg_ha"].as_f64().unwrap();
    assert!((total - want).abs() < 1e-6, "{total} vs {want}");
    assert_eq!(info["status"], "matured");
    // the episode is over: a further step is refused, a reset without seed takes seed + 1
    assert!(error_of(&server.request(json!({"cmd": "step", "action": 0}))).contains("reset"));
    let next = server.request(json!({"cmd": "reset"}));
    assert_eq!(next["info"]["seed"], 12);
}

#[test]
fn bad_requests_get_an_error_line_and_change_nothing() {
    let (mut server, _) = Server::start(&[]);
    let before = server.request(json!({"cmd": "step", "action": 0}));
    assert!(error_of(&before).contains("reset"), "{before}");
    server.request(json!({"cmd": "reset", "seed": 4}));
    let refused = [
        (
            server.send("{\"cmd\": \"step\", \"action\": 21}"),
            "Discrete(21)",
        ),
        (
            server.send("{\"cmd\": \"step\", \"action\": 2.5}"),
            "give an integer 0..=20",
        ),
        (server.send("{\"cmd\": \"step\"}"), "give \"action\""),
        (server.send("{\"cmd\": \"fly\"}"), "unknown variant `fly`"),
        (server.send("step 3"), "is not a request"),
    ];
    for (i, (reply, words)) in refused.iter().enumerate() {
        let message = error_of(reply);
        // numbered like the request lines (two requests came before these)
        assert!(
            message.starts_with(&format!("request {}:", i + 3)),
            "{message}"
        );
        assert!(message.contains(words), "{message} lacks {words:?}");
    }
    let step = server.request(json!({"cmd": "step", "action": 0}));
    assert_eq!(step["info"]["steps"], 1, "{step}");
    // the end of the input closes the server
    drop(server.input);
    assert!(server.child.wait().unwrap().success());
}

#[test]
fn continuous_actions_normalised_history_and_full_info() {
    let (mut server, hello) = Server::start(&[
        "--actions",
        "continuous",
        "--observation",
        "dap,xlai",
        "--normalize",
        "--history",
        "2",
        "--info",
        "full",
    ]);
    assert_eq!(
        hello["observation"]["names"],
        json!(["dap@t-1", "xlai@t-1", "dap", "xlai"])
    );
    assert_eq!(
        hello["action"],
        json!({"kind": "continuous", "max_kg_ha": 200.0})
    );
    server.request(json!({"cmd": "reset", "seed": 0}));
    let step = server.request(json!({"cmd": "step", "action": 42.5}));
    assert_eq!(step["info"]["n_applied_kg_ha"], 42.5);
    assert!(step["info"]["state"]["sw"].is_array(), "{}", step["info"]);
    let over = server.request(json!({"cmd": "step", "action": 250.0}));
    assert!(error_of(&over).contains("0..=200"), "{over}");
}

#[test]
fn num_envs_steps_a_vector_with_same_step_autoreset() {
    let (mut server, hello) = Server::start(&["--num-envs", "2"]);
    assert_eq!(hello["num_envs"], 2);
    let early = server.request(json!({"cmd": "step", "actions": [0, 0]}));
    assert!(error_of(&early).contains("before reset"), "{early}");
    let reset = server.request(json!({"cmd": "reset", "seed": 3}));
    let seeds: Vec<u64> = reset["infos"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["seed"].as_u64().unwrap())
        .collect();
    assert_eq!(
        seeds,
        [
            cropcrl_env::episode_seed(3, 0, 0),
            cropcrl_env::episode_seed(3, 1, 0)
        ]
    );
    // one action each, in the space, or the whole step is refused
    let refused = server.request(json!({"cmd": "step", "actions": [0]}));
    assert!(
        error_of(&refused).contains("1 actions for 2 envs"),
        "{refused}"
    );
    let refused = server.request(json!({"cmd": "step", "actions": [0, 21]}));
    assert!(
        error_of(&refused).contains("env 1: invalid action"),
        "{refused}"
    );
    let refused = server.request(json!({"cmd": "step", "action": 0}));
    assert!(error_of(&refused).contains("give \"actions\""), "{refused}");
    // env 0 gets 150 kg at planting, env 1 nothing: each episode is that of a single env
    let mut totals = [0.0; 2];
    let mut finals = [None, None];
    let mut first = true;
    while finals.iter().any(Option::is_none) {
        let dose = if first { 15 } else { 0 };
        first = false;
        let step = server.request(json!({"cmd": "step", "actions": [dose, 0]}));
        for i in 0..2 {
            if finals[i].is_none() {
                totals[i] += step["rewards"][i].as_f64().unwrap();
                if !step["final"][i].is_null() {
                    assert_eq!(step["terminated"][i], true);
                    assert_eq!(step["infos"][i]["steps"], 0, "env {i} starts over");
                    finals[i] = Some(step["final"][i]["info"].clone());
                }
            }
        }
    }
    for (i, seed) in seeds.iter().enumerate() {
        let (mut single, _) = Server::start(&[]);
        single.request(json!({"cmd": "reset", "seed": seed}));
        let mut total = 0.0;
        let mut action = if i == 0 { 15 } else { 0 };
        loop {
            let step = single.request(json!({"cmd": "step", "action": action}));
            action = 0;
            total += step["reward"].as_f64().unwrap();
            if step["terminated"].as_bool().unwrap() {
                let last = finals[i].as_ref().unwrap();
                assert_eq!(last["yield_kg_ha"], step["info"]["yield_kg_ha"]);
                break;
            }
        }
        assert!(
            (totals[i] - total).abs() < 1e-9,
            "env {i}: {} vs {total}",
            totals[i]
        );
    }
}

#[test]
fn bad_options_fail_before_the_hello() {
    let run = |args: &[&str]| {
        let out = Command::new(BIN)
            .arg("env-server")
            .args(args)
            .stdin(Stdio::null())
            .output()
            .unwrap();
        assert!(!out.status.success());
        assert!(out.stdout.is_empty());
        String::from_utf8(out.stderr).unwrap()
    };
    assert!(run(&["--history", "0"]).contains("--history must be at least 1"));
    assert!(run(&["--observation", "lai_of_mars"]).contains("lai_of_mars"));
    let dir = tempfile::tempdir().unwrap();
    let tasks = dir.path().join("two.toml");
    std::fs::write(
        &tasks,
        "[[task]]\nname = \"a\"\nwgen = true\n\n[[task]]\nname = \"b\"\nwgen = true\nscenario = \"t+2\"\n",
    )
    .unwrap();
    let tasks = tasks.to_str().unwrap();
    assert!(run(&["--task", tasks]).contains("choose one with --task-name"));
    assert!(run(&["--task", tasks, "--task-name", "c"]).contains("the tasks are a, b"));
}

/// The Python adapter's own tests, against this cropcrl (Gymnasium's env checker among them
/// when Gymnasium is installed; `CROPCRL_REQUIRE_GYMNASIUM=1` makes its absence a failure).
#[test]
fn python_adapter_tests_pass() {
    let script =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../python/tests/test_cropcrl_gym.py");
    let out = match Command::new("python3")
        .arg(&script)
        .env("CROPCRL", BIN)
        .output()
    {
        Ok(out) => out,
        Err(e) => {
            assert!(
                std::env::var("CROPCRL_REQUIRE_GYMNASIUM").is_err(),
                "python3 is required: {e}"
            );
            eprintln!("skipped: no python3 ({e})");
            return;
        }
    };
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{log}");
    assert!(log.contains("OK"), "{log}");
}

#[test]
fn every_line_gets_exactly_one_reply_whatever_its_bytes() {
    let (mut server, _) = Server::start(&[]);
    server.request(json!({"cmd": "reset", "seed": 1}));
    // not UTF-8: an error reply, and the server goes on
    server
        .input
        .write_all(b"{\"cmd\": \"st\xffep\"}\n")
        .unwrap();
    server.input.flush().unwrap();
    let reply = server.read();
    assert!(error_of(&reply).starts_with("request 2:"), "{reply}");
    assert!(error_of(&reply).contains("not UTF-8"), "{reply}");
    // an empty line is answered too (a waiting client does not block)
    let reply = server.send("");
    assert!(
        error_of(&reply).starts_with("request 3: empty line"),
        "{reply}"
    );
    // an error quotes at most 100 characters of a long request
    let long = format!(
        "{{\"cmd\": \"step\", \"action\": \"{}\"}}",
        "x".repeat(1_000_000)
    );
    let reply = server.send(&long);
    let message = error_of(&reply);
    assert!(message.len() < 1000, "{} bytes", message.len());
    assert!(message.contains("x".repeat(50).as_str()), "{message}");
    let unknown = format!("{{\"cmd\": \"{}\"}}", "y".repeat(1_000_000));
    let reply = server.send(&unknown);
    assert!(
        error_of(&reply).len() < 1000,
        "{} bytes",
        error_of(&reply).len()
    );
    // a list is not an action of a single env
    let reply = server.request(json!({"cmd": "step", "action": [1]}));
    assert!(error_of(&reply).contains("not a list"), "{reply}");
    // and nothing above changed the episode
    let step = server.request(json!({"cmd": "step", "action": 0}));
    assert_eq!(step["info"]["steps"], 1, "{step}");
    drop(server.input);
    assert!(server.child.wait().unwrap().success());
}
