//! A FileX treatment as an RL task: the treatment's field, soil, cultivar, initial conditions,
//! residue, planting, management and weather, found as `cropcrl season --filex` finds them.
//! The agent's actions come on top of the treatment's own fertilizer and irrigation events,
//! or replace them (`replace_management`: the events and the automatic irrigation are
//! dropped; the application efficiency stays the treatment's).

use super::locate::DataOverrides;
use super::run::treatment_season;
use anyhow::{bail, Result};
use cropcrl_crop::inputs::filex::{read_filex_with, FilexTreatment, UnsupportedPolicy};
use cropcrl_env::task::{TreatmentRequest, TreatmentSeason};
use std::path::Path;

/// The season of the treatment `request` names; `field` gives the soil, profile and
/// genotype-folder overrides (`--soil`, `--profile`, `--genotype-dir`).
pub fn load_treatment(
    request: &TreatmentRequest,
    field: &crate::setup::FieldOptions,
) -> Result<TreatmentSeason> {
    let filex = &request.filex;
    let treatments = read_filex_with(filex, UnsupportedPolicy::Ignore)?;
    let t = choose(filex, treatments, request.treatment)?;
    if let Some(first) = t.ignored.first() {
        bail!(
            "{}\n(treatment {}: a task simulates everything its treatment asks for)",
            first.to_error(),
            t.number
        );
    }
    let overrides = DataOverrides {
        data_dir: request.data_dir.clone(),
        weather: request.weather.clone(),
        soil: field.soil.clone(),
        profile: field.profile.clone(),
        genotype_dir: field.genotype_dir.clone(),
    };
    let season = treatment_season(filex, &t, &overrides, request.fill_missing)?;
    let mut config = season.config;
    if request.replace_management {
        let m = &mut config.management;
        m.fertilizer.clear();
        m.irrigation.events.clear();
        m.irrigation.automatic = None;
    }
    let stem = filex
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "filex".into());
    Ok(TreatmentSeason {
        name: format!("{stem}-{}", t.number),
        config,
        weather: season.weather,
    })
}

/// Treatment `number` of the file's, or its only one; the error lists the treatments.
fn choose(
    filex: &Path,
    mut treatments: Vec<FilexTreatment>,
    number: Option<u32>,
) -> Result<FilexTreatment> {
    let listed = || {
        treatments
            .iter()
            .map(|t| format!("{} ({})", t.number, t.name.trim()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    match number {
        Some(n) => match treatments.iter().position(|t| t.number == n) {
            Some(i) => Ok(treatments.swap_remove(i)),
            None => bail!(
                "{}: no treatment {n}; its treatments are {}",
                filex.display(),
                listed()
            ),
        },
        None if treatments.len() == 1 => Ok(treatments.remove(0)),
        None => bail!(
            "{} has {} treatments: {}; choose one with --treatment",
            filex.display(),
            treatments.len(),
            listed()
        ),
    }
}
