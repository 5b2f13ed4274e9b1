//! Finding a FileX treatment's inputs as DSSAT does (DSSAT-CSM IPEXP/IPFLD, IPSOIL): the field
//! level gives the weather station WSTA and the soil ID_SOIL; the cultivar level INGENO.
//! - Weather: `<WSTA>.WTH` when WSTA has 8 characters (station and year, e.g. `IBWA8302`),
//!   otherwise `<WSTA><YY>01.WTH` for the year of the simulation start, then `<WSTA>.WTH`;
//!   looked for in the data folder's `Weather/` (`--data-dir`, or the FileX folder's
//!   `../Weather/`), then next to the FileX.
//! - Soil: the profile ID_SOIL in `Soil/<first two letters of ID_SOIL>.SOL`, then in
//!   `Soil/SOIL.SOL` (the embedded ISUV950008 when neither has it).
//! - Cultivar: INGENO in `--genotype-dir`, else `<data dir>/Genotype` when it holds
//!   `MZCER048.CUL`, else DSSAT 4.8's embedded maize cultivars.
//!
//! `--weather`, `--soil`/`--profile` and `--genotype-dir` override each search.

use crate::setup;
use anyhow::{bail, Context, Result};
use cropcrl_crop::inputs::embedded_genotypes::embedded_cultivar;
use cropcrl_crop::inputs::filex::FilexTreatment;
use cropcrl_crop::inputs::sol;
use cropcrl_crop::{Cultivar, Ecotype, SoilProfile};
use std::path::{Path, PathBuf};

/// The user's overrides of the search.
#[derive(Debug, Clone, Default)]
pub struct DataOverrides {
    /// A DSSAT data folder holding `Weather/`, `Soil/` and `Genotype/`.
    pub data_dir: Option<PathBuf>,
    pub weather: Option<PathBuf>,
    pub soil: Option<PathBuf>,
    pub profile: Option<String>,
    pub genotype_dir: Option<PathBuf>,
}

/// The inputs found for one treatment.
#[derive(Debug, Clone)]
pub struct TreatmentInputs {
    pub weather: PathBuf,
    pub soil: SoilProfile,
    pub cultivar: (Cultivar, Ecotype),
}

/// The data folder of a FileX: `--data-dir`, or the folder above the FileX's (DSSAT's layout
/// `Maize/X.MZX` beside `Weather/` and `Soil/`).
pub fn data_dir(filex: &Path, o: &DataOverrides) -> PathBuf {
    o.data_dir
        .clone()
        .unwrap_or_else(|| filex.parent().unwrap_or(Path::new(".")).join(".."))
}

/// Find the weather, soil and cultivar of treatment `t` of `filex`.
pub fn locate(filex: &Path, t: &FilexTreatment, o: &DataOverrides) -> Result<TreatmentInputs> {
    let dir = data_dir(filex, o);
    let weather = match &o.weather {
        Some(w) => w.clone(),
        None => weather_file(filex, &dir, t)?,
    };
    let soil = match &o.soil {
        Some(f) => sol::read_profile(f, o.profile.as_deref().unwrap_or(&t.soil_id))?,
        None => soil_profile(&dir, &t.soil_id)?,
    };
    for r in &soil.repaired {
        eprintln!("treatment {}: repaired: {r}", t.number);
    }
    let cultivar = cultivar(&dir, &t.cultivar_id, o.genotype_dir.as_deref())?;
    Ok(TreatmentInputs {
        weather,
        soil,
        cultivar,
    })
}

/// The weather file names DSSAT tries for station `wsta` and a season starting in `year`.
pub fn weather_names(wsta: &str, year: i32) -> Vec<String> {
    if wsta.len() >= 8 {
        return vec![format!("{wsta}.WTH")];
    }
    vec![
        format!("{wsta}{:02}01.WTH", year.rem_euclid(100)),
        format!("{wsta}.WTH"),
    ]
}

fn weather_file(filex: &Path, dir: &Path, t: &FilexTreatment) -> Result<PathBuf> {
    let names = weather_names(&t.weather_station, t.management.start_date.year);
    let folders = [
        dir.join("Weather"),
        filex.parent().unwrap_or(Path::new(".")).to_path_buf(),
    ];
    for folder in &folders {
        for name in &names {
            let p = folder.join(name);
            if p.is_file() {
                return Ok(p);
            }
        }
    }
    bail!(
        "{}: treatment {}: no weather file {} in {} or {}; pass --weather or --data-dir",
        filex.display(),
        t.number,
        names.join(" or "),
        folders[0].display(),
        folders[1].display()
    )
}

/// Profile `id` from `<dir>/Soil/<first two letters>.SOL`, else `<dir>/Soil/SOIL.SOL`.
pub fn soil_profile(dir: &Path, id: &str) -> Result<SoilProfile> {
    let soil_dir = dir.join("Soil");
    let prefix: String = id.chars().take(2).collect::<String>().to_ascii_uppercase();
    let candidates = [
        soil_dir.join(format!("{prefix}.SOL")),
        soil_dir.join("SOIL.SOL"),
    ];
    let mut tried = Vec::new();
    for f in &candidates {
        if !f.is_file() {
            tried.push(format!("{} (absent)", f.display()));
            continue;
        }
        let text =
            std::fs::read_to_string(f).with_context(|| format!("cannot read {}", f.display()))?;
        match sol::parse_profile(&text, f, id) {
            Ok(p) => return Ok(p),
            // Not in this file: DSSAT goes on to SOIL.SOL; a broken profile is an error.
            Err(dssat_format::FormatError::Structure { at, .. }) if at.line == 0 => {
                tried.push(format!("{} (no {id})", f.display()));
            }
            Err(e) => return Err(e.into()),
        }
    }
    // The profile cropcrl embeds (the Ames Clarion loam) needs no file.
    if id.eq_ignore_ascii_case("ISUV950008") {
        return Ok(SoilProfile::isuv950008());
    }
    bail!(
        "soil profile {id} not found: {}; pass --soil FILE.SOL or --data-dir",
        tried.join(", ")
    )
}

/// Cultivar `id`: from `genotype_dir`, `<dir>/Genotype`, or the embedded DSSAT 4.8 files.
pub fn cultivar(dir: &Path, id: &str, genotype_dir: Option<&Path>) -> Result<(Cultivar, Ecotype)> {
    if let Some(g) = genotype_dir {
        return setup::load_cultivar(Some(id), Some(g));
    }
    let data_genotypes = dir.join("Genotype");
    if data_genotypes.join("MZCER048.CUL").is_file() {
        return setup::load_cultivar(Some(id), Some(&data_genotypes));
    }
    Ok(embedded_cultivar(id)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weather_names_follow_dssat() {
        assert_eq!(weather_names("UFGA", 1982), ["UFGA8201.WTH", "UFGA.WTH"]);
        assert_eq!(weather_names("UFGA", 2003), ["UFGA0301.WTH", "UFGA.WTH"]);
        assert_eq!(weather_names("IBWA8302", 1983), ["IBWA8302.WTH"]);
    }
}
