//! Property-based fuzzing of what users type or send: experiment specs (mutated from the
//! shipped ones) never panic the parser and every refusal names the spec; the env-server
//! answers every line of a mutated request stream with exactly one JSON reply and keeps
//! serving. The mutations are the crop crate's (tests/mutation); the number of cases is fixed.

use cropcrl::experiment::spec::Spec;
use proptest::prelude::*;
use std::io::Write;
use std::process::{Command, Stdio};

#[path = "../../crop/tests/mutation/mod.rs"]
mod mutation;
use mutation::{edits, mutated};

const BIN: &str = env!("CARGO_BIN_EXE_cropcrl");

fn specs() -> Vec<(String, String)> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../experiments");
    let mut out: Vec<(String, String)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| {
            (
                p.display().to_string(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}

/// Requests a client sends, to mutate.
const REQUESTS: [&str; 6] = [
    r#"{"cmd": "reset", "seed": 3}"#,
    r#"{"cmd": "step", "action": 5}"#,
    r#"{"cmd": "step", "action": 0}"#,
    r#"{"cmd": "spaces"}"#,
    r#"{"cmd": "reset"}"#,
    r#"{"cmd": "step", "action": 20}"#,
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_specs_are_read_or_refused_by_name(edits in edits(), pick in 0usize..16) {
        let all = specs();
        let (origin, text) = &all[pick % all.len()];
        let text = mutated(text, &edits);
        if let Err(e) = Spec::parse(&text, origin) {
            prop_assert!(format!("{e:#}").contains(origin.as_str()), "{e:#}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn env_server_replies_once_to_every_mutated_line(
        lines in prop::collection::vec((0usize..6, edits()), 1..40)
    ) {
        let input: Vec<String> = lines
            .iter()
            .map(|(k, e)| mutated(REQUESTS[*k], e).replace(['\n', '\r'], " "))
            .collect();
        let mut child = Command::new(BIN)
            .arg("env-server")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        {
            let mut stdin = child.stdin.take().unwrap();
            for line in &input {
                writeln!(stdin, "{line}").unwrap();
            }
        }
        let out = child.wait_with_output().unwrap();
        prop_assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let replies: Vec<&str> = std::str::from_utf8(&out.stdout).unwrap().lines().collect();
        // the hello, then one reply per line until a close (a mutated request may be a close)
        let closed = replies.iter().position(|r| r.contains("\"closed\""));
        let expected = closed.map_or(input.len() + 1, |i| i + 1);
        prop_assert_eq!(replies.len(), expected, "{:?}\n{:?}", input, replies);
        for r in &replies {
            prop_assert!(serde_json::from_str::<serde_json::Value>(r).is_ok(), "{}", r);
        }
    }
}
