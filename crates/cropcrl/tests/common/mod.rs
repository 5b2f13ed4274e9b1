//! Helpers shared by the CLI tests: run the built `cropcrl` binary and check the outcome,
//! naming the command and its stderr when it is not the expected one.

// each test binary uses a subset
#![allow(dead_code)]

use assert_cmd::Command;
use std::path::Path;
use std::process::Output;

/// Runs `cropcrl ARGS`.
pub fn cropcrl(args: &[&str]) -> Output {
    Command::cargo_bin("cropcrl")
        .unwrap()
        .args(args)
        .output()
        .unwrap()
}

/// Runs `cropcrl ARGS`, which must succeed.
pub fn ok_output(args: &[&str]) -> Output {
    let out = cropcrl(args);
    assert!(
        out.status.success(),
        "cropcrl {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Runs `cropcrl ARGS`, which must succeed; its standard output.
pub fn ok(args: &[&str]) -> String {
    String::from_utf8_lossy(&ok_output(args).stdout).into_owned()
}

/// Runs `cropcrl ARGS`, which must fail; its standard error.
pub fn failure(args: &[&str]) -> String {
    let out = cropcrl(args);
    assert!(!out.status.success(), "cropcrl {args:?} should fail");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The text of `path`; panics naming the file when it cannot be read.
pub fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}
