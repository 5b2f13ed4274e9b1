//! What made a result: cropcrl version, git commit, time, machine threads.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Provenance {
    pub cropcrl_version: String,
    /// The commit the binary was built from (build.rs: `git rev-parse HEAD`, suffix `-dirty`
    /// with local changes), else the working directory's, else `unknown`.
    pub git_commit: String,
    /// Seconds since the Unix epoch.
    pub started_unix_s: u64,
    pub available_cores: usize,
}

impl Provenance {
    pub fn now() -> Provenance {
        Provenance {
            cropcrl_version: env!("CARGO_PKG_VERSION").into(),
            git_commit: git_commit(),
            started_unix_s: unix_now(),
            available_cores: std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1),
        }
    }
}

pub fn unix_now() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0)
}

fn git_in(dir: &std::path::Path, args: &[&str]) -> Option<String> {
    let out = std::process::Command::new("git")
        .arg("-C")
        .arg(dir)
        .args(args)
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// The commit the binary was built from (recorded by build.rs), else that of the working
/// directory's repository or of the executable's (a build inside its checkout).
fn git_commit() -> String {
    if let Some(built) = option_env!("CROPCRL_GIT_COMMIT").filter(|c| !c.is_empty()) {
        return built.to_string();
    }
    let exe_dir = std::env::current_exe()
        .ok()
        .and_then(|p| p.parent().map(|d| d.to_path_buf()));
    let dirs = std::iter::once(std::path::PathBuf::from(".")).chain(exe_dir);
    for dir in dirs {
        if let Some(head) = git_in(&dir, &["rev-parse", "HEAD"]).filter(|h| !h.is_empty()) {
            let dirty = git_in(&dir, &["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            return if dirty { format!("{head}-dirty") } else { head };
        }
    }
    "unknown".to_string()
}
