//! Tasks: where the weather of each episode comes from, and the field it falls on.
//!
//! A task is one of (Section 2 of the paper, and its continual-learning experiments):
//! - a fixed real year (one `.WTH` file), optionally under a climate scenario (`t+2,p-35`);
//! - a list of real years, one drawn per episode from the episode seed;
//! - a fresh WGEN year per episode, generated from the episode seed, optionally under a scenario.
//!
//! Scenarios are applied to the daily series (also for WGEN years), so that the same seed gives
//! the same weather events, shifted: paired comparisons across scenarios.
//! The same seed gives the same episode on any machine (ChaCha for the draw, WGEN's own seeded
//! generator for the weather).
//!
//! Task files (TOML) hold one or more `[[task]]` tables:
//!
//! ```toml
//! [[task]]
//! name = "1983 heat"                 # optional
//! weather = "IUAF8301.WTH"           # a fixed year (paths relative to the task file), or
//! # weather_years = ["IUAF8201.WTH", "IUAF8301.WTH"]   # one drawn per episode, or
//! # wgen = true                      # a fresh WGEN year per episode (embedded Ames parameters)
//! # wgen_params = "params.toml"      #   ... or fitted parameters
//! # wgen_year = 2001                 #   calendar year given to generated seasons
//! scenario = "t+2"                   # optional climate scenario
//! population = 7.5                   # plants/m2
//! start_doy = 115                    # simulation start (initial conditions)
//! plant_doy = 147
//! fill_missing = false               # repair missing weather records instead of failing
//! ```
//!
//! or a DSSAT FileX treatment, whose field, soil, cultivar, initial conditions, planting,
//! management and weather make the task (the caller finds its inputs, see
//! [`TreatmentRequest`]):
//!
//! ```toml
//! [[task]]
//! filex = "UFGA8201.MZX"             # paths relative to the task file
//! treatment = 1                      # optional when the FileX has one treatment
//! # data_dir = "data"                #   DSSAT data folder (Weather/, Soil/, Genotype/)
//! # weather = "UFGA8201.WTH"         #   instead of the treatment's weather file
//! # replace_management = true        #   the agent's actions replace its N and water events
//! scenario = "p-40"
//! ```

use crate::error::EnvError;
use cropcrl_crop::{Cultivar, Ecotype, Management, SimConfig, SoilProfile};
pub use cropcrl_weather::scenario::Scenario;
use cropcrl_weather::wgen::{WgenClimate, WgenParams};
use cropcrl_weather::wth::{self, MissingPolicy, ReadOptions};
use cropcrl_weather::{Date, Site, WeatherSeries};
use rand::{Rng, SeedableRng};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Day of year of the simulation start by default (the reference set-up).
pub const DEFAULT_START_DOY: u16 = 115;
/// Day of year of planting by default.
pub const DEFAULT_PLANT_DOY: u16 = 147;
/// Plants per m2 by default.
pub const DEFAULT_POPULATION: f64 = 7.5;
/// Calendar year of generated seasons by default (as `cropcrl season --wgen-seed`).
pub const DEFAULT_WGEN_YEAR: i32 = 2001;

/// The field of every episode of a task: soil, cultivar, dates, population.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldSetup {
    pub soil: SoilProfile,
    pub cultivar: Cultivar,
    pub ecotype: Ecotype,
    pub population_pl_m2: f64,
    pub start_doy: u16,
    pub plant_doy: u16,
    /// Atmospheric CO2, ppm (the simulator's Mauna Loa value for the year when `None`).
    pub co2_ppm: Option<f64>,
}

impl Default for FieldSetup {
    /// Ames: Clarion loam ISUV950008, IB1052 "DK 611", 7.5 pl/m2, start DOY 115, plant DOY 147.
    fn default() -> Self {
        FieldSetup {
            soil: SoilProfile::isuv950008(),
            cultivar: Cultivar::ib1052(),
            ecotype: Ecotype::ib0001(),
            population_pl_m2: DEFAULT_POPULATION,
            start_doy: DEFAULT_START_DOY,
            plant_doy: DEFAULT_PLANT_DOY,
            co2_ppm: None,
        }
    }
}

impl FieldSetup {
    /// The simulator configuration for a season in `year` at `site` (no scheduled fertilizer:
    /// the agent decides).
    pub fn sim_config(&self, site: &Site, year: i32) -> Result<SimConfig, String> {
        let day = |doy: u16| {
            Date::new(year, doy)
                .ok_or_else(|| format!("day of year {doy} does not exist in {year}"))
        };
        let (start, plant) = (day(self.start_doy)?, day(self.plant_doy)?);
        if plant < start {
            return Err(format!(
                "planting (day {}) is before the simulation start (day {})",
                self.plant_doy, self.start_doy
            ));
        }
        if !(0.1..=30.0).contains(&self.population_pl_m2) {
            return Err(format!(
                "population {} pl/m2 is outside 0.1..30",
                self.population_pl_m2
            ));
        }
        let mut management = Management::ames_reference(year, self.population_pl_m2);
        management.start_date = start;
        management.plant_date = plant;
        Ok(SimConfig {
            site: site.clone(),
            soil: self.soil.clone(),
            cultivar: self.cultivar.clone(),
            ecotype: self.ecotype.clone(),
            management,
            co2_ppm: self.co2_ppm,
        })
    }
}

/// Where each episode's weather comes from.
pub enum TaskWeather {
    /// Real years (a single one = a fixed year); one is drawn per episode from its seed.
    Years(Vec<Arc<WeatherSeries>>),
    /// A fresh WGEN year per episode, from the episode seed.
    Wgen {
        /// The generator at the site, with its seed-independent daily terms computed once
        /// per task (so a reset only draws the random numbers).
        climate: Arc<WgenClimate>,
        year: i32,
        /// The configuration every generated year shares (the same site and dates, checked
        /// once on a probe season), so successive episodes' simulations share what they
        /// derive from it.
        config: Arc<SimConfig>,
    },
}

/// A resolved task: everything an episode needs, in memory (no I/O at reset).
pub struct Task {
    pub name: String,
    pub field: FieldSetup,
    weather: TaskWeather,
    scenario: Option<Scenario>,
    /// Years with the scenario applied, each with its simulator configuration.
    prepared: Vec<(Arc<SimConfig>, Arc<WeatherSeries>)>,
}

impl Task {
    /// A fixed real year, or a list of real years drawn per episode.
    pub fn years(
        name: &str,
        years: Vec<WeatherSeries>,
        scenario: Option<Scenario>,
        field: FieldSetup,
    ) -> Result<Task, EnvError> {
        if years.is_empty() {
            return Err(task_err(name, "no weather year given"));
        }
        let mut prepared = Vec::with_capacity(years.len());
        let mut stored = Vec::with_capacity(years.len());
        for mut series in years {
            if let Some(s) = &scenario {
                s.apply_to_series(&mut series)
                    .map_err(|e| task_err(name, &e.to_string()))?;
            }
            let config = Self::config_for(name, &field, &series)?;
            let series = Arc::new(series);
            stored.push(series.clone());
            prepared.push((Arc::new(config), series));
        }
        Ok(Task {
            name: name.into(),
            field,
            weather: TaskWeather::Years(stored),
            scenario,
            prepared,
        })
    }

    /// One season whose whole configuration is given (a FileX treatment: its own dates,
    /// initial conditions and fertilizer and irrigation events, which the agent's actions come
    /// on top of), optionally under a climate scenario.
    pub fn season(
        name: &str,
        config: SimConfig,
        mut weather: WeatherSeries,
        scenario: Option<Scenario>,
    ) -> Result<Task, EnvError> {
        if let Some(s) = &scenario {
            s.apply_to_series(&mut weather)
                .map_err(|e| task_err(name, &e.to_string()))?;
        }
        check_weather_covers(name, &weather, &config.management)?;
        let m = &config.management;
        let field = FieldSetup {
            soil: config.soil.clone(),
            cultivar: config.cultivar.clone(),
            ecotype: config.ecotype.clone(),
            population_pl_m2: m.population_pl_m2,
            start_doy: m.start_date.doy,
            plant_doy: m.plant_date.doy,
            co2_ppm: config.co2_ppm,
        };
        let weather = Arc::new(weather);
        Ok(Task {
            name: name.into(),
            field,
            weather: TaskWeather::Years(vec![weather.clone()]),
            scenario,
            prepared: vec![(Arc::new(config), weather)],
        })
    }

    /// Joint (multi-task) training's task: the years of several real-year tasks, each with its
    /// own scenario and field already applied, one drawn per episode from its seed (every
    /// year of every task equally likely). The continual-learning bar: one policy learns all
    /// the tasks at once. The tasks must share the soil profile (the observation's layers);
    /// WGEN tasks have no fixed years to mix.
    pub fn joint(name: &str, tasks: &[Arc<Task>]) -> Result<Task, EnvError> {
        let first = tasks
            .first()
            .ok_or_else(|| task_err(name, "joint training needs at least one task"))?;
        let mut prepared = Vec::new();
        for t in tasks {
            if matches!(t.weather, TaskWeather::Wgen { .. }) {
                return Err(task_err(
                    name,
                    &format!(
                        "task `{}` generates its weather (WGEN); joint training mixes real years",
                        t.name
                    ),
                ));
            }
            if t.field.soil != first.field.soil {
                return Err(task_err(
                    name,
                    &format!(
                        "task `{}` has another soil profile than `{}`; joint tasks share one",
                        t.name, first.name
                    ),
                ));
            }
            prepared.extend(t.prepared.iter().cloned());
        }
        Ok(Task {
            name: name.into(),
            field: first.field.clone(),
            weather: TaskWeather::Years(prepared.iter().map(|(_, w)| w.clone()).collect()),
            scenario: None,
            prepared,
        })
    }

    /// A fresh WGEN year per episode (calendar `year` at `site`).
    pub fn wgen(
        name: &str,
        params: WgenParams,
        site: Site,
        year: i32,
        scenario: Option<Scenario>,
        field: FieldSetup,
    ) -> Result<Task, EnvError> {
        let climate =
            WgenClimate::new(&params, &site).map_err(|e| task_err(name, &e.to_string()))?;
        // Check the field once, on a first generated season.
        let probe = climate
            .generate(year, 1, 0)
            .map_err(|e| task_err(name, &e.to_string()))?;
        let config = Self::config_for(name, &field, &probe)?;
        Ok(Task {
            name: name.into(),
            field,
            weather: TaskWeather::Wgen {
                climate: Arc::new(climate),
                year,
                config: Arc::new(config),
            },
            scenario,
            prepared: Vec::new(),
        })
    }

    /// The embedded default: fresh WGEN Ames years on the default field.
    pub fn ames_wgen() -> Task {
        Task::wgen(
            "wgen-ames",
            WgenParams::ames(),
            Site::ames(),
            DEFAULT_WGEN_YEAR,
            None,
            FieldSetup::default(),
        )
        .expect("the embedded task is valid")
    }

    /// How this task draws its weather.
    pub fn weather(&self) -> &TaskWeather {
        &self.weather
    }

    fn config_for(
        name: &str,
        field: &FieldSetup,
        series: &WeatherSeries,
    ) -> Result<SimConfig, EnvError> {
        let year = series.first_date().year;
        let config = field
            .sim_config(&series.site, year)
            .map_err(|m| task_err(name, &m))?;
        check_weather_covers(name, series, &config.management)?;
        Ok(config)
    }

    /// Configuration and weather of the episode with this seed.
    pub fn episode(&self, seed: u64) -> Result<(Arc<SimConfig>, Arc<WeatherSeries>), EnvError> {
        match &self.weather {
            TaskWeather::Years(_) => {
                let i = if self.prepared.len() == 1 {
                    0
                } else {
                    rand_chacha::ChaCha8Rng::seed_from_u64(seed)
                        .random_range(0..self.prepared.len())
                };
                let (c, w) = &self.prepared[i];
                Ok((c.clone(), w.clone()))
            }
            TaskWeather::Wgen {
                climate,
                year,
                config,
            } => {
                // The season needs the days from its start on (the generator still runs the
                // year from 1 January, so they are the same days).
                let start = config.management.start_date;
                let mut series = climate
                    .generate_from(*year, 1, seed, start)
                    .map_err(|e| task_err(&self.name, &e.to_string()))?;
                if let Some(s) = &self.scenario {
                    s.apply_to_series(&mut series)
                        .map_err(|e| task_err(&self.name, &e.to_string()))?;
                }
                Ok((Arc::clone(config), Arc::new(series)))
            }
        }
    }

    /// Number of soil layers the simulator will use (for observation sizes).
    pub fn soil_layers(&self) -> Result<usize, EnvError> {
        cropcrl_crop::soil_layers::SoilLayers::from_profile(&self.field.soil)
            .map(|l| l.n)
            .map_err(|m| task_err(&self.name, &format!("soil: {m}")))
    }
}

impl std::fmt::Debug for Task {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let weather = match &self.weather {
            TaskWeather::Years(y) => format!(
                "years {:?}",
                y.iter().map(|s| s.first_date().year).collect::<Vec<_>>()
            ),
            TaskWeather::Wgen { year, .. } => format!("wgen year {year}"),
        };
        f.debug_struct("Task")
            .field("name", &self.name)
            .field("weather", &weather)
            .field("field", &self.field)
            .finish_non_exhaustive()
    }
}

/// The weather starts by the simulation start and goes on after planting.
fn check_weather_covers(
    name: &str,
    series: &WeatherSeries,
    management: &Management,
) -> Result<(), EnvError> {
    let start = management.start_date;
    if series.first_date() > start {
        return Err(EnvError::WeatherTooShort {
            weather_start: series.first_date(),
            start,
        });
    }
    if series.last_date() <= management.plant_date {
        return Err(task_err(
            name,
            &format!(
                "the weather ends {} before planting {}",
                series.last_date(),
                management.plant_date
            ),
        ));
    }
    Ok(())
}

fn task_err(name: &str, message: &str) -> EnvError {
    EnvError::Task {
        task: name.into(),
        message: message.into(),
    }
}

/// One `[[task]]` table of a task file.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSpec {
    pub name: Option<String>,
    pub weather: Option<PathBuf>,
    pub weather_years: Option<Vec<PathBuf>>,
    pub wgen: Option<bool>,
    pub wgen_params: Option<PathBuf>,
    pub wgen_year: Option<i32>,
    pub scenario: Option<String>,
    pub population: Option<f64>,
    pub start_doy: Option<u16>,
    pub plant_doy: Option<u16>,
    pub fill_missing: Option<bool>,
    /// A DSSAT FileX (.MZX) whose treatment makes the task.
    pub filex: Option<PathBuf>,
    /// With `filex`: the treatment number (optional when the file has one treatment).
    pub treatment: Option<u32>,
    /// With `filex`: the DSSAT data folder holding `Weather/`, `Soil/` and `Genotype/`.
    pub data_dir: Option<PathBuf>,
    /// With `filex`: the agent's actions replace the treatment's fertilizer and irrigation
    /// events (and its automatic irrigation) instead of coming on top of them.
    pub replace_management: Option<bool>,
}

/// A FileX treatment asked for by a task, its paths resolved; the caller finds its inputs
/// (weather, soil, cultivar) as DSSAT does and returns its season.
#[derive(Debug, Clone, PartialEq)]
pub struct TreatmentRequest {
    pub filex: PathBuf,
    pub treatment: Option<u32>,
    pub data_dir: Option<PathBuf>,
    /// Instead of the treatment's weather file.
    pub weather: Option<PathBuf>,
    pub replace_management: bool,
    pub fill_missing: bool,
}

/// The season of a FileX treatment: its name for reports, its simulator configuration and
/// its weather (the FileX's environment modifications applied).
#[derive(Debug, Clone)]
pub struct TreatmentSeason {
    pub name: String,
    pub config: SimConfig,
    pub weather: WeatherSeries,
}

/// Finds the season of a FileX treatment (the error says why it cannot).
pub type TreatmentLoader<'a> = &'a dyn Fn(&TreatmentRequest) -> Result<TreatmentSeason, String>;

/// The loader of [`read_task_file`]: FileX tasks need a caller that finds their inputs.
fn no_treatment_loader(r: &TreatmentRequest) -> Result<TreatmentSeason, String> {
    Err(format!(
        "{}: FileX tasks are read by the cropcrl command line and Python package",
        r.filex.display()
    ))
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TaskFile {
    task: Vec<TaskSpec>,
}

/// Parse a scenario (`none` or empty = no change).
pub fn parse_scenario(text: &str) -> Result<Option<Scenario>, String> {
    let t = text.trim();
    if t.is_empty() || t.eq_ignore_ascii_case("none") {
        return Ok(None);
    }
    t.parse::<Scenario>()
        .map(Some)
        .map_err(|e| format!("scenario {t:?}: {e}"))
}

impl TaskSpec {
    /// Resolve the spec: read the weather (paths relative to `base_dir`), build the task on
    /// `field` (its population and dates overridden by the spec's). A FileX task is refused:
    /// see [`TaskSpec::resolve_with`].
    pub fn resolve(
        &self,
        index: usize,
        base_dir: &Path,
        field: &FieldSetup,
    ) -> Result<Task, EnvError> {
        self.resolve_with(index, base_dir, field, &no_treatment_loader)
    }

    /// [`TaskSpec::resolve`], with FileX tasks found by `loader`.
    pub fn resolve_with(
        &self,
        index: usize,
        base_dir: &Path,
        field: &FieldSetup,
        loader: TreatmentLoader<'_>,
    ) -> Result<Task, EnvError> {
        if self.filex.is_some() {
            return self.resolve_treatment(index, base_dir, loader);
        }
        let name = self.name_or_default(index);
        let err = |m: String| task_err(&name, &m);
        let filex_only = [
            ("treatment", self.treatment.is_some()),
            ("data_dir", self.data_dir.is_some()),
            ("replace_management", self.replace_management.is_some()),
        ];
        if let Some((key, _)) = filex_only.iter().find(|k| k.1) {
            return Err(err(format!(
                "`{key}` chooses a FileX treatment's task, and no `filex` is given"
            )));
        }
        let mut field = field.clone();
        if let Some(p) = self.population {
            field.population_pl_m2 = p;
        }
        if let Some(d) = self.start_doy {
            field.start_doy = d;
        }
        if let Some(d) = self.plant_doy {
            field.plant_doy = d;
        }
        let scenario = parse_scenario(self.scenario.as_deref().unwrap_or("")).map_err(err)?;
        let wgen_wanted = self.wgen.unwrap_or(false) || self.wgen_params.is_some();
        let sources = [
            self.weather.is_some(),
            self.weather_years.is_some(),
            wgen_wanted,
        ];
        if sources.iter().filter(|s| **s).count() != 1 {
            return Err(err(
                "give exactly one of `weather` (a .WTH year), `weather_years` (a list), `wgen = true` / `wgen_params`".into(),
            ));
        }
        let opts = ReadOptions {
            missing: if self.fill_missing.unwrap_or(false) {
                MissingPolicy::Fill
            } else {
                MissingPolicy::Error
            },
        };
        let read = |p: &PathBuf| -> Result<WeatherSeries, EnvError> {
            let path = if p.is_relative() {
                base_dir.join(p)
            } else {
                p.clone()
            };
            wth::read_file(&path, &opts).map_err(|e| task_err(&name, &e.to_string()))
        };
        if let Some(p) = &self.weather {
            return Task::years(&name, vec![read(p)?], scenario, field);
        }
        if let Some(list) = &self.weather_years {
            let years = list.iter().map(read).collect::<Result<Vec<_>, _>>()?;
            return Task::years(&name, years, scenario, field);
        }
        let params = match &self.wgen_params {
            Some(p) => {
                let path = if p.is_relative() {
                    base_dir.join(p)
                } else {
                    p.clone()
                };
                let text = std::fs::read_to_string(&path)
                    .map_err(|e| err(format!("cannot read {}: {e}", path.display())))?;
                WgenParams::from_toml(&text).map_err(|e| err(format!("{}: {e}", path.display())))?
            }
            None => WgenParams::ames(),
        };
        Task::wgen(
            &name,
            params,
            Site::ames(),
            self.wgen_year.unwrap_or(DEFAULT_WGEN_YEAR),
            scenario,
            field,
        )
    }

    fn name_or_default(&self, index: usize) -> String {
        self.name
            .clone()
            .unwrap_or_else(|| format!("task{}", index + 1))
    }

    /// The task of a `filex` spec: the treatment's season from `loader`, under the scenario;
    /// the keys the treatment itself sets are refused.
    fn resolve_treatment(
        &self,
        index: usize,
        base_dir: &Path,
        loader: TreatmentLoader<'_>,
    ) -> Result<Task, EnvError> {
        let given_name = self.name.clone();
        let label = given_name
            .clone()
            .unwrap_or_else(|| format!("task{}", index + 1));
        let set_by_treatment = [
            ("weather_years", self.weather_years.is_some()),
            ("wgen", self.wgen.is_some()),
            ("wgen_params", self.wgen_params.is_some()),
            ("wgen_year", self.wgen_year.is_some()),
            ("population", self.population.is_some()),
            ("start_doy", self.start_doy.is_some()),
            ("plant_doy", self.plant_doy.is_some()),
        ];
        if let Some((key, _)) = set_by_treatment.iter().find(|k| k.1) {
            return Err(task_err(
                &label,
                &format!("`{key}` does not apply with `filex`: the treatment sets it"),
            ));
        }
        let scenario = parse_scenario(self.scenario.as_deref().unwrap_or(""))
            .map_err(|m| task_err(&label, &m))?;
        let relative = |p: &PathBuf| {
            if p.is_relative() {
                base_dir.join(p)
            } else {
                p.clone()
            }
        };
        let request = TreatmentRequest {
            filex: relative(self.filex.as_ref().expect("a filex spec")),
            treatment: self.treatment,
            data_dir: self.data_dir.as_ref().map(relative),
            weather: self.weather.as_ref().map(relative),
            replace_management: self.replace_management.unwrap_or(false),
            fill_missing: self.fill_missing.unwrap_or(false),
        };
        let season = loader(&request).map_err(|m| task_err(&label, &m))?;
        let name = given_name.unwrap_or(season.name);
        Task::season(&name, season.config, season.weather, scenario)
    }
}

/// Read a task file (`[[task]]` tables); paths inside are relative to the file. A FileX task
/// is refused: see [`read_task_file_with`].
pub fn read_task_file(path: &Path, field: &FieldSetup) -> Result<Vec<Task>, EnvError> {
    read_task_file_with(path, field, &no_treatment_loader)
}

/// [`read_task_file`], with FileX tasks found by `loader`.
pub fn read_task_file_with(
    path: &Path,
    field: &FieldSetup,
    loader: TreatmentLoader<'_>,
) -> Result<Vec<Task>, EnvError> {
    let file_err = |message: String| EnvError::TaskFile {
        file: path.display().to_string(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| file_err(format!("cannot read: {e}")))?;
    let parsed: TaskFile = toml::from_str(&text).map_err(|e| file_err(e.to_string()))?;
    if parsed.task.is_empty() {
        return Err(file_err("no [[task]] table".into()));
    }
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let tasks: Vec<Task> = parsed
        .task
        .iter()
        .enumerate()
        .map(|(i, spec)| {
            spec.resolve_with(i, &base, field, loader)
                .map_err(|e| file_err(format!("[[task]] number {}: {e}", i + 1)))
        })
        .collect::<Result<_, _>>()?;
    // tasks are chosen and reported by name: two of one name could not be told apart
    for (i, task) in tasks.iter().enumerate() {
        if let Some(first) = tasks[..i].iter().position(|t| t.name == task.name) {
            return Err(file_err(format!(
                "[[task]] number {} is named {:?} like [[task]] number {}: task names must differ",
                i + 1,
                task.name,
                first + 1
            )));
        }
    }
    Ok(tasks)
}
