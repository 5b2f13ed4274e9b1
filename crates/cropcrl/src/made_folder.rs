//! Folders cropcrl made, and only those, may be replaced by `--force`: a folder is one when it
//! holds the marker file its command writes first (`run.json` of a training run, `config.json`
//! of a continual sequence, `unit.json` of an experiment unit), or nothing at all. Any other
//! folder is refused, so `--force --out ~/data` cannot delete data.

use anyhow::{bail, Context, Result};
use std::path::Path;

/// Refuses `dir` unless it is absent, empty, or a `what` folder holding `marker`.
pub fn check_made_folder(dir: &Path, marker: &str, what: &str) -> Result<()> {
    if !dir.exists() {
        return Ok(());
    }
    if !dir.is_dir() {
        bail!(
            "{} is a file, not a {what} folder: --force replaces only folders cropcrl made",
            dir.display()
        );
    }
    let empty = std::fs::read_dir(dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .next()
        .is_none();
    if !empty && !dir.join(marker).is_file() {
        bail!(
            "{} holds no {marker}: it is not a {what} folder cropcrl made, and --force removes \
             only those (choose another --out, or remove the folder yourself)",
            dir.display()
        );
    }
    Ok(())
}

/// Removes `dir` with everything in it, after [`check_made_folder`].
pub fn remove_made_folder(dir: &Path, marker: &str, what: &str) -> Result<()> {
    check_made_folder(dir, marker, what)?;
    if dir.exists() {
        std::fs::remove_dir_all(dir).with_context(|| format!("removing {}", dir.display()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_absent_empty_or_marked_folders_are_removed() {
        let root = tempfile::tempdir().unwrap();
        let data = root.path().join("data");
        std::fs::create_dir_all(data.join("sub")).unwrap();
        std::fs::write(data.join("thesis.tex"), "years of work").unwrap();
        let e = remove_made_folder(&data, "run.json", "training run").unwrap_err();
        assert!(e.to_string().contains("holds no run.json"), "{e}");
        assert!(data.join("thesis.tex").exists() && data.join("sub").is_dir());

        let run = root.path().join("run");
        std::fs::create_dir_all(run.join("checkpoint")).unwrap();
        std::fs::write(run.join("run.json"), "{}").unwrap();
        remove_made_folder(&run, "run.json", "training run").unwrap();
        assert!(!run.exists());

        let empty = root.path().join("empty");
        std::fs::create_dir(&empty).unwrap();
        remove_made_folder(&empty, "run.json", "training run").unwrap();
        assert!(!empty.exists());
        remove_made_folder(&empty, "run.json", "training run").unwrap();

        let file = root.path().join("file");
        std::fs::write(&file, "x").unwrap();
        assert!(remove_made_folder(&file, "run.json", "training run").is_err());
        assert!(file.exists());
    }
}
