//! Validation on DSSAT's own maize experiments (the layout of
//! `shared/reference/dssat-sites/`, see its README): each experiment folder's `summary.csv`
//! (DSSAT's Summary.OUT per treatment) and the `ufga_grid/` folder (its FileX files and
//! `ufga_grid.csv`). Every treatment runs through the FileX path; one that asks for what the
//! simulator does not model is listed as refused, with the reason.

use super::targets::Comparison;
use crate::filex::locate::DataOverrides;
use crate::filex::run::run_treatment;
use anyhow::{Context, Result};
use cropcrl_crop::inputs::filea::read_filea;
use cropcrl_crop::inputs::filex::{read_filex_with, FilexTreatment, UnsupportedPolicy};
use cropcrl_crop::SeasonResult;
use cropcrl_weather::wth::parse_dssat_date;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// DSSAT's values for one treatment (-99 read as absent).
#[derive(Debug, Clone, Default, Serialize)]
pub struct SiteReference {
    pub trno: u32,
    pub hwam: Option<f64>,
    pub cwam: Option<f64>,
    /// ADAT and MDAT as days after planting (PDAT).
    pub adat_dap: Option<f64>,
    pub mdat_dap: Option<f64>,
    pub ircm: Option<f64>,
    pub nucm: Option<f64>,
    pub nlcm: Option<f64>,
    pub etcm: Option<f64>,
}

/// One experiment: its FileX and DSSAT's results per treatment.
#[derive(Debug, Clone)]
pub struct Experiment {
    pub name: String,
    pub filex: PathBuf,
    pub reference: Vec<SiteReference>,
}

/// The experiments of `sites`: each folder with a `summary.csv` (its FileX is
/// `<data_dir>/Maize/<folder>.MZX`), then each FileX of `ufga_grid/ufga_grid.csv`.
pub fn experiments(sites: &Path, data_dir: &Path) -> Result<Vec<Experiment>> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(sites)
        .with_context(|| format!("cannot read {}", sites.display()))?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.join("summary.csv").is_file())
        .collect();
    dirs.sort();
    let mut out = Vec::new();
    for d in dirs {
        let name = d
            .file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .to_string();
        out.push(Experiment {
            filex: data_dir.join("Maize").join(format!("{name}.MZX")),
            reference: read_summary(&d.join("summary.csv"))?,
            name,
        });
    }
    let grid = sites.join("ufga_grid/ufga_grid.csv");
    if grid.is_file() {
        out.extend(read_grid(&grid)?);
    }
    Ok(out)
}

/// A column of a CSV record by any of `names`, as a number (`None` when absent or -99).
fn value(h: &csv::StringRecord, r: &csv::StringRecord, names: &[&str]) -> Option<f64> {
    let i = h.iter().position(|c| names.contains(&c))?;
    let v: f64 = r.get(i)?.trim().parse().ok()?;
    (v > -98.0).then_some(v)
}

/// Days from the PDAT column to a date column (both `YYYYDDD`).
fn dap(h: &csv::StringRecord, r: &csv::StringRecord, name: &str) -> Option<f64> {
    let date = |n: &str| {
        let i = h.iter().position(|c| c == n)?;
        parse_dssat_date(r.get(i)?.trim()).ok()
    };
    Some(date("PDAT")?.days_until(date(name)?) as f64)
}

fn reference_row(h: &csv::StringRecord, r: &csv::StringRecord) -> SiteReference {
    SiteReference {
        trno: value(h, r, &["TRNO", "trno"]).map_or(0, |v| v as u32),
        hwam: value(h, r, &["HWAM", "HWAM_kg_ha"]),
        cwam: value(h, r, &["CWAM", "CWAM_kg_ha"]),
        adat_dap: dap(h, r, "ADAT"),
        mdat_dap: dap(h, r, "MDAT"),
        ircm: value(h, r, &["IRCM", "IRCM_mm"]),
        nucm: value(h, r, &["NUCM", "NUCM_kg_ha"]),
        nlcm: value(h, r, &["NLCM", "NLCM_kg_ha"]),
        etcm: value(h, r, &["ETCM", "ETCM_mm"]),
    }
}

fn read_summary(path: &Path) -> Result<Vec<SiteReference>> {
    let mut rd =
        csv::Reader::from_path(path).with_context(|| format!("cannot read {}", path.display()))?;
    let h = rd.headers()?.clone();
    rd.records()
        .map(|r| {
            Ok(reference_row(
                &h,
                &r.with_context(|| path.display().to_string())?,
            ))
        })
        .collect()
}

/// `ufga_grid.csv`: one experiment per FileX named in it (`UFGA7901.MZX` is
/// `UFGA7901_grid.MZX` of the same folder).
fn read_grid(path: &Path) -> Result<Vec<Experiment>> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut rd =
        csv::Reader::from_path(path).with_context(|| format!("cannot read {}", path.display()))?;
    let h = rd.headers()?.clone();
    let col = h
        .iter()
        .position(|c| c == "filex")
        .context("ufga_grid.csv has no filex column")?;
    let mut by_file: BTreeMap<String, Vec<SiteReference>> = BTreeMap::new();
    for r in rd.records() {
        let r = r.with_context(|| path.display().to_string())?;
        let file = r.get(col).unwrap_or_default().to_string();
        by_file.entry(file).or_default().push(reference_row(&h, &r));
    }
    Ok(by_file
        .into_iter()
        .map(|(file, reference)| {
            let stem = file.trim_end_matches(".MZX");
            let grid_file = dir.join(format!("{stem}_grid.MZX"));
            Experiment {
                name: format!("ufga_grid/{stem}"),
                filex: if grid_file.is_file() {
                    grid_file
                } else {
                    dir.join(&file)
                },
                reference,
            }
        })
        .collect())
}

/// One treatment's outcome.
#[derive(Debug, Clone, Serialize)]
pub struct TreatmentOutcome {
    pub experiment: String,
    pub trno: u32,
    pub name: String,
    pub reference: SiteReference,
    /// The FileA's observed grain yield, kg/ha.
    pub observed_hwam: Option<f64>,
    /// Why the treatment is not run: what it asks for that is not simulated.
    pub refused: Option<String>,
    /// Our season, or why it failed.
    pub result: Option<Result<SeasonResult, String>>,
}

/// Run every treatment of every experiment (in parallel).
pub fn run_experiments(experiments: &[Experiment], data_dir: &Path) -> Vec<TreatmentOutcome> {
    let jobs: Vec<(&Experiment, Result<FilexTreatment, String>, SiteReference)> = experiments
        .iter()
        .flat_map(|e| treatments_of(e).into_iter().map(move |(t, r)| (e, t, r)))
        .collect();
    let overrides = DataOverrides {
        data_dir: Some(data_dir.to_path_buf()),
        ..DataOverrides::default()
    };
    jobs.par_iter()
        .map(|(e, t, reference)| outcome(e, t, reference, &overrides))
        .collect()
}

/// Each reference row with its treatment (or why the FileX could not be read).
fn treatments_of(e: &Experiment) -> Vec<(Result<FilexTreatment, String>, SiteReference)> {
    let read = read_filex_with(&e.filex, UnsupportedPolicy::Ignore).map_err(|x| x.to_string());
    e.reference
        .iter()
        .map(|r| {
            let t = match &read {
                Ok(ts) => ts
                    .iter()
                    .find(|t| t.number == r.trno)
                    .cloned()
                    .ok_or_else(|| format!("{}: no treatment {}", e.filex.display(), r.trno)),
                Err(x) => Err(x.clone()),
            };
            (t, r.clone())
        })
        .collect()
}

fn outcome(
    e: &Experiment,
    t: &Result<FilexTreatment, String>,
    reference: &SiteReference,
    overrides: &DataOverrides,
) -> TreatmentOutcome {
    let observed_hwam = read_filea(&e.filex.with_extension("MZA"))
        .ok()
        .and_then(|o| o.into_iter().find(|x| x.trno == reference.trno))
        .and_then(|x| x.values.get("HWAM").copied());
    let mut o = TreatmentOutcome {
        experiment: e.name.clone(),
        trno: reference.trno,
        name: String::new(),
        reference: reference.clone(),
        observed_hwam,
        refused: None,
        result: None,
    };
    match t {
        Err(x) => o.result = Some(Err(x.clone())),
        Ok(t) => {
            o.name = t.name.clone();
            for r in &t.repaired {
                eprintln!("treatment {}: repaired: {r}", t.number);
            }
            if let Some(u) = t.ignored.first() {
                o.refused = Some(u.to_error().to_string());
            } else {
                // Weather defects are repaired (each repair is listed by `cropcrl weather
                // summary --fill-missing`), as `validate --reference` does: DSSAT's own files
                // have -99 site values (IBWA8302.WTH's ELEV) that DSSAT reads past.
                o.result =
                    Some(run_treatment(&e.filex, t, overrides, true).map_err(|x| format!("{x:#}")));
            }
        }
    }
    o
}

/// An experiment's state in the summary.
#[derive(Debug, Clone, Serialize)]
pub struct ExperimentStatus {
    pub name: String,
    pub treatments: usize,
    pub ran: usize,
    pub failed: usize,
    /// Set when every treatment is refused: the first reason.
    pub refused: Option<String>,
}

/// One compared variable over every treatment that ran.
#[derive(Debug, Clone, Serialize)]
pub struct VariableSummary {
    pub dssat: &'static str,
    #[serde(flatten)]
    pub comparison: Comparison,
    pub max_abs_error: f64,
}

/// The whole comparison.
#[derive(Debug, Clone, Serialize)]
pub struct SitesSummary {
    pub experiments: Vec<ExperimentStatus>,
    /// Against DSSAT's summary.csv: yield, tops, anthesis, maturity, irrigation, N uptake, N
    /// leached, ET.
    pub vs_dssat: BTreeMap<String, VariableSummary>,
    /// Our yield against the FileA's observed HWAM.
    pub vs_observed_yield: Option<VariableSummary>,
    pub treatments_run: usize,
    pub treatments_failed: usize,
    pub treatments_refused: usize,
}

type Pick = fn(&SiteReference) -> Option<f64>;
type Ours = fn(&SeasonResult) -> Option<f64>;

/// The compared variables: our name, DSSAT's, and how each side gives it.
const VARIABLES: [(&str, &str, Pick, Ours); 8] = [
    ("yield_kg_ha", "HWAM", |r| r.hwam, |s| Some(s.yield_kg_ha)),
    ("tops_kg_ha", "CWAM", |r| r.cwam, |s| Some(s.tops_kg_ha)),
    (
        "anthesis_dap",
        "ADAT",
        |r| r.adat_dap,
        |s| s.anthesis_dap.map(f64::from),
    ),
    (
        "maturity_dap",
        "MDAT",
        |r| r.mdat_dap,
        |s| s.maturity_dap.map(f64::from),
    ),
    (
        "irrigation_mm",
        "IRCM",
        |r| r.ircm,
        |s| Some(s.irrigation_mm),
    ),
    (
        "n_uptake_kg_ha",
        "NUCM",
        |r| r.nucm,
        |s| Some(s.n_uptake_kg_ha),
    ),
    (
        "n_leached_kg_ha",
        "NLCM",
        |r| r.nlcm,
        |s| Some(s.n_leached_kg_ha),
    ),
    ("et_mm", "ETCM", |r| r.etcm, |s| Some(s.et_mm)),
];

fn variable(dssat: &'static str, pairs: &[(f64, f64)]) -> Option<VariableSummary> {
    if pairs.is_empty() {
        return None;
    }
    Some(VariableSummary {
        dssat,
        comparison: Comparison::of(pairs),
        max_abs_error: pairs.iter().map(|(o, s)| (s - o).abs()).fold(0.0, f64::max),
    })
}

pub fn summarize(outcomes: &[TreatmentOutcome]) -> SitesSummary {
    let ran: Vec<(&TreatmentOutcome, &SeasonResult)> = outcomes
        .iter()
        .filter_map(|o| match &o.result {
            Some(Ok(r)) => Some((o, r)),
            _ => None,
        })
        .collect();
    let mut vs_dssat = BTreeMap::new();
    for (ours, dssat, pick, mine) in VARIABLES {
        let pairs: Vec<(f64, f64)> = ran
            .iter()
            .filter_map(|(o, r)| Some((pick(&o.reference)?, mine(r)?)))
            .collect();
        if let Some(v) = variable(dssat, &pairs) {
            vs_dssat.insert(ours.to_string(), v);
        }
    }
    let observed: Vec<(f64, f64)> = ran
        .iter()
        .filter_map(|(o, r)| Some((o.observed_hwam?, r.yield_kg_ha)))
        .collect();
    SitesSummary {
        experiments: experiment_statuses(outcomes),
        vs_dssat,
        vs_observed_yield: variable("obs HWAM", &observed),
        treatments_run: ran.len(),
        treatments_failed: outcomes
            .iter()
            .filter(|o| matches!(o.result, Some(Err(_))))
            .count(),
        treatments_refused: outcomes.iter().filter(|o| o.refused.is_some()).count(),
    }
}

fn experiment_statuses(outcomes: &[TreatmentOutcome]) -> Vec<ExperimentStatus> {
    let mut names: Vec<&str> = Vec::new();
    for o in outcomes {
        if !names.contains(&o.experiment.as_str()) {
            names.push(&o.experiment);
        }
    }
    names
        .into_iter()
        .map(|name| {
            let of: Vec<&TreatmentOutcome> =
                outcomes.iter().filter(|o| o.experiment == name).collect();
            let all_refused = of.iter().all(|o| o.refused.is_some());
            ExperimentStatus {
                name: name.to_string(),
                treatments: of.len(),
                ran: of
                    .iter()
                    .filter(|o| matches!(o.result, Some(Ok(_))))
                    .count(),
                failed: of
                    .iter()
                    .filter(|o| matches!(o.result, Some(Err(_))))
                    .count(),
                refused: all_refused.then(|| of[0].refused.clone()).flatten(),
            }
        })
        .collect()
}
