//! Records the git commit the binary is built from (`CROPCRL_GIT_COMMIT`, suffix `-dirty` with
//! uncommitted changes to tracked files) for the provenance of experiment results. Outside a
//! git checkout (or without git) nothing is recorded and results say `unknown`.

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    if let Some(git_dir) = git(&["rev-parse", "--git-dir"]) {
        for f in ["HEAD", "index"] {
            println!("cargo:rerun-if-changed={git_dir}/{f}");
        }
        if let Some(head) = git(&["rev-parse", "HEAD"]).filter(|h| !h.is_empty()) {
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            let commit = if dirty { format!("{head}-dirty") } else { head };
            println!("cargo:rustc-env=CROPCRL_GIT_COMMIT={commit}");
        }
    }
    println!("cargo:rerun-if-changed=build.rs");
}
