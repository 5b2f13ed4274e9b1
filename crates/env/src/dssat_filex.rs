//! DSSAT-CSM run on a whole experiment file (`dscsm048 A X.MZX`): every treatment of a FileX
//! with the experiment's own weather and soil folders, as DSSAT's batch mode runs it. Used to
//! time the real DSSAT beside the native simulator on the same treatments.

use crate::dssat::DssatBackend;
use crate::error::EnvError;
use dssat_format::OutputTable;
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
    let Some(table) = OutputTable::all(summary).into_iter().next() else {
        return Vec::new();
    };
    table
        .rows
        .iter()
        .filter_map(|row| table.value(row, "TRNO"))
        .filter(|trno| trno.fract() == 0.0 && *trno >= 0.0)
        .map(|trno| trno as u32)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn treatments_are_read_from_the_summary_table() {
        let summary = "\
*SUMMARY : UFGA8201MZ N X IRRIGATION
!IDENTIFIERS......................... EXPERIMENT AND TREATMENT..........
@   RUNNO   TRNO R# O# P# CR MODEL... EXNAME.. TNAM..................... FNAM....
        1      1  1  0  1 MZ MZCER048 UFGA8201 RAINFED LOW NITROGEN      UFGA0002
        2      3  1  0  1 MZ MZCER048 UFGA8201 IRRIGATED HIGH NITROGEN   UFGA0002
";
        assert_eq!(summary_treatments(summary), [1, 3]);
        assert!(summary_treatments("*SUMMARY\n").is_empty());
    }
}
