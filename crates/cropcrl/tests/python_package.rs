//! The `cropcrl` Python package (`pip install ./python`): its pytest suite
//! (python/tests/test_cropcrl_native.py), run here against the installed package, with this
//! build's `cropcrl` for the `cropcrl simulate` and env-server references. Where the package
//! or pytest is missing the test skips, unless `CROPCRL_REQUIRE_PYTHON_PACKAGE=1` (set by
//! `.ci/run` once it has installed them) makes that a failure.

use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_cropcrl");

fn required() -> bool {
    std::env::var("CROPCRL_REQUIRE_PYTHON_PACKAGE").is_ok_and(|v| v == "1")
}

/// Whether python3 imports `module`.
fn imports(module: &str) -> bool {
    Command::new("python3")
        .args(["-c", &format!("import {module}")])
        .output()
        .is_ok_and(|out| out.status.success())
}

#[test]
fn python_package_tests_pass() {
    let missing: Vec<&str> = ["pytest", "cropcrl._cropcrl"]
        .into_iter()
        .filter(|m| !imports(m))
        .collect();
    if !missing.is_empty() {
        assert!(
            !required(),
            "CROPCRL_REQUIRE_PYTHON_PACKAGE=1 but python3 cannot import {missing:?} \
             (pip install pytest ./python)"
        );
        eprintln!("skipped: python3 cannot import {missing:?} (pip install pytest ./python)");
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = Command::new("python3")
        .args([
            "-m",
            "pytest",
            "-q",
            "-p",
            "no:cacheprovider",
            "python/tests/test_cropcrl_native.py",
        ])
        .current_dir(&root)
        .env("CROPCRL", BIN)
        .env("CROPCRL_REQUIRE_PYTHON_PACKAGE", "1")
        .output()
        .expect("python3 runs");
    let log = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{log}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(log.contains(" passed"), "{log}");
    assert!(!log.contains(" failed"), "{log}");
}
