//! The weather inputs of an experiment: real years of a DSSAT data folder, or generated
//! stand-ins on embedded defaults, and the task options each condition gives the commands.
//!
//! Without `--data-dir`, every year of a spec is a WGEN Ames season (embedded parameters,
//! its `standin` seed and calendar year, the stand-in scenario applied to the generator as
//! `cropcrl weather generate --scenario` does): e.g. the 1983 heat wave is the generator's
//! season under `t+3,p-50`. Generated (`wgen`) conditions draw a new season per episode from
//! WGEN parameters fitted to the real year (`cropcrl weather fit`), or from the embedded Ames
//! parameters on embedded defaults. The files are written under `<out>/weather/`; the same
//! spec always writes the same bytes, so shards may write them concurrently.

use super::spec::{ConditionSpec, Spec};
use crate::commands::simulate::TaskOptions;
use crate::commands::weather::{FitRequest, GenerateRequest};
use anyhow::{bail, Context, Result};
use cropcrl_weather::scenario::Scenario;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A year ready to use: the weather file and how to read it.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ResolvedYear {
    pub wth: PathBuf,
    pub fill_missing: bool,
    /// Where it comes from, for the report.
    pub source: String,
    /// WGEN parameters fitted to it (only for years that `wgen` conditions use).
    pub wgen_params: Option<PathBuf>,
    /// Scenario of the stand-in (added to every condition on a generated `wgen` year).
    pub standin_scenario: Scenario,
    pub calendar_year: i32,
    /// The FileX treatment on this weather (real years only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub filex: Option<(PathBuf, Option<u32>)>,
}

/// Folder of the prepared weather inside an experiment's output.
pub const WEATHER_DIR: &str = "weather";

/// Prepare every year of the spec under `out/weather/`.
pub fn prepare_years(
    spec: &Spec,
    data_dir: Option<&Path>,
    out: &Path,
) -> Result<BTreeMap<String, ResolvedYear>> {
    let dir = out.join(WEATHER_DIR);
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut years = BTreeMap::new();
    for (key, y) in &spec.years {
        let needs_wgen = spec.conditions.iter().any(|c| c.wgen && &c.year == key);
        let standin_scenario: Scenario = y
            .standin
            .scenario
            .parse()
            .map_err(|e| anyhow::anyhow!("years.{key}.standin.scenario: {e}"))?;
        let resolved = match data_dir {
            Some(data) => {
                let wth = data.join(&y.file);
                if !wth.is_file() {
                    bail!(
                        "years.{key}.file: {} does not exist (--data-dir {})",
                        wth.display(),
                        data.display()
                    );
                }
                let filex = match &y.filex {
                    Some(f) => {
                        let path = data.join(f);
                        if !path.is_file() {
                            bail!(
                                "years.{key}.filex: {} does not exist (--data-dir {})",
                                path.display(),
                                data.display()
                            );
                        }
                        if needs_wgen {
                            bail!(
                                "years.{key}: a FileX year cannot give generated (wgen) conditions"
                            );
                        }
                        Some((path, y.treatment))
                    }
                    None if y.treatment.is_some() => {
                        bail!("years.{key}.treatment chooses a treatment of `filex`, and no `filex` is given")
                    }
                    None => None,
                };
                let mut source = format!("{} (real weather)", y.file.display());
                if let Some(f) = &y.filex {
                    let t = y
                        .treatment
                        .map(|n| format!(" treatment {n}"))
                        .unwrap_or_default();
                    source.push_str(&format!("; field and management of {}{t}", f.display()));
                }
                let wgen_params = if needs_wgen {
                    let p = dir.join(format!("{key}.wgen.toml"));
                    if !p.is_file() {
                        let fit = FitRequest {
                            files: vec![wth.clone()],
                            out: p.clone(),
                            force: true,
                            fill_missing: y.fill_missing,
                            any_station: false,
                        };
                        if let Err(e) = crate::commands::weather::fit::run(fit) {
                            // one year may hold too few wet days in a month to fit rain
                            eprintln!(
                                "note: WGEN cannot be fitted to year {key} alone ({e:#}); \
                                 its generated seasons use the embedded Ames parameters (1980-1999)"
                            );
                        }
                    }
                    if p.is_file() {
                        source.push_str("; generated seasons from WGEN fitted to it");
                        Some(p)
                    } else {
                        source.push_str(
                            "; generated seasons from the embedded Ames WGEN parameters \
                             (this year alone cannot be fitted)",
                        );
                        None
                    }
                } else {
                    None
                };
                ResolvedYear {
                    wth,
                    fill_missing: y.fill_missing,
                    source,
                    wgen_params,
                    standin_scenario: Scenario::NONE,
                    calendar_year: y.standin.calendar_year,
                    filex,
                }
            }
            None => {
                let wth = dir.join(format!("{key}.WTH"));
                if !wth.is_file() {
                    let generate = GenerateRequest {
                        params: None,
                        years: 1,
                        seed: y.standin.wgen_seed,
                        first_year: y.standin.calendar_year,
                        scenario: standin_scenario,
                        out: wth.clone(),
                        force: true,
                    };
                    crate::commands::weather::generate::run(generate)
                        .with_context(|| format!("generating the stand-in of year {key}"))?;
                }
                ResolvedYear {
                    wth,
                    fill_missing: false,
                    source: format!(
                        "WGEN Ames season, seed {}, {}, scenario {} (stand-in for {})",
                        y.standin.wgen_seed,
                        y.standin.calendar_year,
                        standin_scenario,
                        y.file.display()
                    ),
                    wgen_params: None,
                    standin_scenario,
                    calendar_year: y.standin.calendar_year,
                    filex: None,
                }
            }
        };
        years.insert(key.clone(), resolved);
    }
    Ok(years)
}

/// A condition's scenario in its canonical text (`none`, `t+2`, `p-35`, `t+2,p-35`).
pub fn canonical_scenario(text: &str) -> Result<Scenario> {
    Ok(cropcrl_env::task::parse_scenario(text)
        .map_err(|e| anyhow::anyhow!("{e}"))?
        .unwrap_or(Scenario::NONE))
}

/// A short key naming what a condition simulates (equal keys, equal tasks): `1999`,
/// `1999_t+2`, `wgen1999_p-35`.
pub fn condition_key(c: &ConditionSpec) -> Result<String> {
    let sc = canonical_scenario(&c.scenario)?;
    let base = if c.wgen {
        format!("wgen{}", c.year)
    } else {
        c.year.clone()
    };
    Ok(if sc.is_none() {
        base
    } else {
        format!("{base}_{}", sc.to_string().replace(',', "_"))
    })
}

/// The task options (of `train`, `evaluate`, `simulate`) that give one condition.
pub fn task_args(
    c: &ConditionSpec,
    years: &BTreeMap<String, ResolvedYear>,
    out: &Path,
) -> Result<TaskOptions> {
    let y = years
        .get(&c.year)
        .with_context(|| format!("condition {:?}: year {:?} not prepared", c.name, c.year))?;
    let sc = canonical_scenario(&c.scenario)?;
    let mut task = TaskOptions::default();
    if !c.wgen {
        task.weather = Some(y.wth.clone());
        task.scenario = sc.to_string();
        task.fill_missing = y.fill_missing;
        set_filex(&mut task, y);
        return Ok(task);
    }
    let file = out
        .join(WEATHER_DIR)
        .join(format!("{}.task.toml", condition_key(c)?));
    let scenario = y.standin_scenario.then(&sc);
    let source = match &y.wgen_params {
        Some(p) => format!(
            "wgen_params = {:?}",
            std::fs::canonicalize(p)
                .unwrap_or_else(|_| p.clone())
                .display()
                .to_string()
        ),
        None => "wgen = true".into(),
    };
    let text = format!(
        "# written by cropcrl run: condition {:?}\n[[task]]\nname = {:?}\n{source}\nwgen_year = {}\nscenario = {:?}\n",
        c.name,
        c.name,
        y.calendar_year,
        scenario.to_string()
    );
    if std::fs::read_to_string(&file).ok().as_deref() != Some(text.as_str()) {
        crate::output::write_atomic(&file, text.as_bytes(), true)?;
    }
    task.task_file = Some(file);
    Ok(task)
}

/// The FileX treatment of year `y`, if it has one, in the task options.
pub fn set_filex(task: &mut TaskOptions, y: &ResolvedYear) {
    if let Some((filex, treatment)) = &y.filex {
        task.filex = Some(filex.clone());
        task.treatment = *treatment;
    }
}

/// The task options of `train` for joint training on several fixed-year conditions: a task
/// file with one `[[task]]` table per condition (its year's weather and its scenario), written
/// next to the prepared weather as `joint-<keys>.task.toml`.
pub fn joint_task_args(
    conds: &[&ConditionSpec],
    years: &BTreeMap<String, ResolvedYear>,
    out: &Path,
) -> Result<TaskOptions> {
    #[derive(serde::Serialize)]
    struct Table {
        name: String,
        weather: PathBuf,
        scenario: String,
        fill_missing: bool,
        #[serde(skip_serializing_if = "Option::is_none")]
        filex: Option<PathBuf>,
        #[serde(skip_serializing_if = "Option::is_none")]
        treatment: Option<u32>,
    }
    #[derive(serde::Serialize)]
    struct File {
        task: Vec<Table>,
    }
    let dir = out.join(WEATHER_DIR);
    // Paths in a task file are relative to it: the prepared weather beside it by name, other
    // files (a data folder's) absolute.
    let path_in_file = |wth: &Path| match (wth.parent(), wth.file_name()) {
        (Some(parent), Some(name)) if parent == dir => PathBuf::from(name),
        _ => std::fs::canonicalize(wth).unwrap_or_else(|_| wth.to_path_buf()),
    };
    let mut keys = Vec::new();
    let mut task = Vec::new();
    // (the spec refuses generated conditions in a joint policy, and `Task::joint` WGEN tasks)
    for c in conds {
        let y = years
            .get(&c.year)
            .with_context(|| format!("condition {:?}: year {:?} not prepared", c.name, c.year))?;
        keys.push(condition_key(c)?);
        task.push(Table {
            name: c.name.clone(),
            weather: path_in_file(&y.wth),
            scenario: canonical_scenario(&c.scenario)?.to_string(),
            fill_missing: y.fill_missing,
            filex: y.filex.as_ref().map(|f| path_in_file(&f.0)),
            treatment: y.filex.as_ref().and_then(|f| f.1),
        });
    }
    let file = dir.join(format!("joint-{}.task.toml", keys.join(".")));
    let text = format!(
        "# written by cropcrl run: joint training on {}\n{}",
        keys.join(", "),
        toml::to_string(&File { task })?
    );
    if std::fs::read_to_string(&file).ok().as_deref() != Some(text.as_str()) {
        crate::output::write_atomic(&file, text.as_bytes(), true)?;
    }
    Ok(TaskOptions {
        task_file: Some(file),
        ..TaskOptions::default()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cond(year: &str, scenario: &str, wgen: bool) -> ConditionSpec {
        ConditionSpec {
            name: "c".into(),
            year: year.into(),
            scenario: scenario.into(),
            wgen,
        }
    }

    #[test]
    fn equal_tasks_get_equal_keys() {
        let k = |y, s, w| condition_key(&cond(y, s, w)).unwrap();
        assert_eq!(k("1999", "t+0", false), "1999");
        assert_eq!(k("1999", "p-0", false), "1999");
        assert_eq!(k("1999", "none", false), "1999");
        assert_eq!(k("1999", "t+2", false), "1999_t+2");
        assert_eq!(k("1999", "t+2,p-35", true), "wgen1999_t+2_p-35");
    }
}
