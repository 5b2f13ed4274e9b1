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

/// Creates the output folder `dir` and any missing parents, and says on stderr which parents
/// it had to create, so a mistyped `--out` does not quietly grow a tree. Returns the parents
/// created, outermost first.
pub fn create_out_folder(dir: &Path) -> Result<Vec<std::path::PathBuf>> {
    let mut missing: Vec<std::path::PathBuf> = dir
        .ancestors()
        .skip(1)
        .filter(|p| !p.as_os_str().is_empty() && !p.exists())
        .map(Path::to_path_buf)
        .collect();
    missing.reverse();
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    if let Some(top) = missing.first() {
        eprintln!(
            "note: {} did not exist; created it to hold {}",
            top.display(),
            dir.display()
        );
    }
    Ok(missing)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_parents_of_an_output_folder_are_created_and_named() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("a").join("b").join("run");
        let made = create_out_folder(&out).unwrap();
        assert_eq!(
            made,
            vec![root.path().join("a"), root.path().join("a").join("b")]
        );
        assert!(out.is_dir());
        // again: nothing is missing any more
        assert!(create_out_folder(&out).unwrap().is_empty());
        // a file in the way is an error naming it
        let file = root.path().join("f");
        std::fs::write(&file, "x").unwrap();
        let e = create_out_folder(&file.join("run")).unwrap_err();
        assert!(format!("{e:#}").contains("creating"), "{e:#}");
    }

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
