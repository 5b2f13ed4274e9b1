//! DSSAT-CSM run on a whole experiment file (`dscsm048 A X.MZX`): every treatment of a FileX
//! with the experiment's own weather and soil folders, as DSSAT's batch mode runs it. Used to
//! time the real DSSAT beside the native simulator on the same treatments.

use crate::dssat::DssatBackend;
use crate::error::EnvError;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicU64, Ordering};

/// Where a FileX's inputs are: its Weather/ and Soil/ folders (DSSAT's data layout), or one
/// soil file that DSSAT is given as its SOIL.SOL.
#[derive(Debug, Clone)]
pub struct FilexData {
    pub filex: PathBuf,
    pub weather_dir: PathBuf,
    pub soil_dir: PathBuf,
    pub soil_file: Option<PathBuf>,
}

impl DssatBackend {
    /// Run every treatment of `data.filex` in DSSAT; returns its Summary.OUT. The run folder
    /// (under the backend's work root) is removed afterwards unless `CROPCRL_DSSAT_KEEP` is set.
    pub fn run_filex(&self, data: &FilexData) -> Result<String, EnvError> {
        static RUNS: AtomicU64 = AtomicU64::new(0);
        let dir = self.work_root.join(format!(
            "cropcrl-dssatx-{}-{}",
            std::process::id(),
            RUNS.fetch_add(1, Ordering::Relaxed)
        ));
        let result = self.run_filex_in(&dir, data);
        if std::env::var_os("CROPCRL_DSSAT_KEEP").is_none() {
            let _ = std::fs::remove_dir_all(&dir);
        }
        result
    }

    fn run_filex_in(&self, dir: &Path, data: &FilexData) -> Result<String, EnvError> {
        let io = |what: &str, e: std::io::Error| {
            EnvError::Simulator(format!("DSSAT run folder {}: {what}: {e}", dir.display()))
        };
        let name = data.filex.file_name().ok_or_else(|| {
            EnvError::Simulator(format!("{}: no file name", data.filex.display()))
        })?;
        std::fs::create_dir_all(dir).map_err(|e| io("create", e))?;
        std::fs::copy(&data.filex, dir.join(name)).map_err(|e| io("FileX copy", e))?;
        // DSSAT keeps paths in short fixed-width strings: reach the folders through short links
        let link = |target: &Path, short: &str| -> Result<String, EnvError> {
            let target = std::fs::canonicalize(target).map_err(|e| io("folder", e))?;
            std::os::unix::fs::symlink(target, dir.join(short)).map_err(|e| io("link", e))?;
            Ok(dir.join(short).display().to_string())
        };
        let s = match &data.soil_file {
            Some(file) => {
                let file = std::fs::canonicalize(file).map_err(|e| io("soil file", e))?;
                std::fs::create_dir(dir.join("S")).map_err(|e| io("soil folder", e))?;
                std::os::unix::fs::symlink(file, dir.join("S/SOIL.SOL"))
                    .map_err(|e| io("link", e))?;
                dir.join("S").display().to_string()
            }
            None => link(&data.soil_dir, "S")?,
        };
        let (w, d) = (link(&data.weather_dir, "W")?, link(&self.data_dir, "D")?);
        let here = dir.display();
        std::fs::write(
            dir.join("DSSATPRO.L48"),
            format!(
                "WED    {w}\nMMZ    {here} dscsm048 MZCER048\nCRD    {d}/Genotype\nPSD    {d}/Pest\nSLD    {s}\nSTD    {d}/StandardData\n"
            ),
        )
        .map_err(|e| io("DSSATPRO.L48", e))?;
        let out = Command::new(&self.exe)
            .arg("A")
            .arg(name)
            .current_dir(dir)
            .env("DSSAT_HOME", format!("{d}/"))
            .output()
            .map_err(|e| EnvError::Simulator(format!("cannot run {}: {e}", self.exe.display())))?;
        std::fs::read_to_string(dir.join("Summary.OUT")).map_err(|e| {
            EnvError::Simulator(format!(
                "DSSAT wrote no Summary.OUT for {} ({e}); exit {:?}; ERROR.OUT: {}",
                data.filex.display(),
                out.status.code(),
                std::fs::read_to_string(dir.join("ERROR.OUT")).unwrap_or_default()
            ))
        })
    }
}

/// The treatment numbers (TRNO) of the runs in a DSSAT Summary.OUT.
pub fn summary_treatments(summary: &str) -> Vec<u32> {
    let mut lines = summary.lines().skip_while(|l| !l.starts_with("@"));
    let Some(header) = lines.next() else {
        return Vec::new();
    };
    let Some(col) = header.split_whitespace().position(|h| h == "TRNO") else {
        return Vec::new();
    };
    // "@   RUNNO   TRNO ..." : the header's "@" is its own field
    lines
        .filter_map(|l| l.split_whitespace().nth(col - 1)?.parse().ok())
        .collect()
}
