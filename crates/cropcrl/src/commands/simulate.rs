//! `cropcrl simulate`: run a policy for N episodes of the fertilization environment.

use crate::filex::task::load_treatment;
use crate::setup;
use anyhow::{bail, Context, Result};
use cropcrl_env::dssat::DssatBackend;
use cropcrl_env::oracle::{IrrigationGrid, Oracle, OracleGrid, OraclePolicy};
use cropcrl_env::task::{self, FieldSetup, Task, TreatmentRequest};
use cropcrl_env::{
    run_episode, ActionSpace, Backend, Baseline, CropEnv, DayManagement, EnvConfig, EpisodeSummary,
    NativeBackend, ObservationPrecision, Policy, RewardWeights,
};
use cropcrl_weather::Date;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use std::path::PathBuf;
use std::sync::Arc;

/// Episodes of one policy (a baseline, the oracle or a trained run folder) on the tasks of
/// the task options (the options of `cropcrl simulate`, whose help explains each:
/// [`crate::cli::SimulateArgs`]).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct SimulateRequest {
    /// The policy to run: a baseline (`none`, `farmer:150`, ...), `oracle`, or a run folder.
    pub policy: String,
    /// Number of episodes (per task).
    pub episodes: u32,
    /// Seed of the first episode (episode k uses seed + k).
    pub seed: u64,
    pub task_args: TaskOptions,
    /// The crop simulator behind the environment.
    pub backend: BackendKind,
    /// Oracle: candidate application days (days after planting), comma-separated.
    pub oracle_days: String,
    /// Oracle: candidate amounts per application, kg N/ha, comma-separated.
    pub oracle_amounts: String,
    /// Oracle: most applications in a schedule.
    pub oracle_max_applications: usize,
    /// Output format.
    pub format: Format,
    /// No progress bar.
    pub quiet: bool,
    /// A trained PPO policy: draw each day's action from its distribution (seeded by the
    /// episode seed) instead of taking the most probable one, as `evaluate --sample-actions`.
    pub sample_actions: bool,
}

impl Default for SimulateRequest {
    /// The defaults (those `cropcrl simulate` shows): one episode of no fertilizer.
    fn default() -> Self {
        SimulateRequest {
            policy: "none".into(),
            episodes: 1,
            seed: 0,
            task_args: TaskOptions::default(),
            backend: BackendKind::Native,
            oracle_days: "0,14,28,42,56,70".into(),
            oracle_amounts: "20,40,60,80,100,120,140,160,180,200".into(),
            oracle_max_applications: 3,
            format: Format::Text,
            quiet: false,
            sample_actions: false,
        }
    }
}

/// The task of `simulate`, `train`, `evaluate`, `env-server` and `crl`: weather, field
/// set-up, season limit, reward weights and actions (their help explains each:
/// [`crate::cli::TaskArgs`]); stored in a run's `run.json`.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct TaskOptions {
    /// A fixed weather year (.WTH): every episode has this weather.
    pub weather: Option<PathBuf>,
    /// A fresh WGEN Ames year per episode, from the episode seed (the default).
    pub wgen: bool,
    /// Tasks from a TOML file ([[task]] tables: weather, weather_years or wgen, scenario, ...).
    pub task_file: Option<PathBuf>,
    /// A DSSAT FileX (.MZX) whose treatment (`treatment`) makes the task: its field, soil,
    /// cultivar, initial conditions, residue, planting, fertilizer and irrigation events and
    /// weather, found as `season --filex` finds them (`data_dir`, `weather` and the field's
    /// soil, profile and genotype folder override the search). The agent's actions come on top of the
    /// treatment's events.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub filex: Option<PathBuf>,
    /// With `filex`: the treatment number (needed when the FileX has several).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub treatment: Option<u32>,
    /// With `filex`: the DSSAT data folder holding Weather/, Soil/ and Genotype/ (default:
    /// the folder above the FileX's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub data_dir: Option<PathBuf>,
    /// With `filex`: the agent's actions replace the treatment's fertilizer and irrigation
    /// events (and its automatic irrigation) instead of coming on top of them.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub replace_management: bool,
    /// Repair missing or duplicated weather records instead of failing.
    pub fill_missing: bool,
    /// Soil profile and cultivar.
    #[serde(flatten)]
    pub field: setup::FieldOptions,
    /// Simulation start, YYYY-MM-DD (its day of year is used for every season). Default: day 115.
    pub start_date: Option<Date>,
    /// Planting date, YYYY-MM-DD (its day of year is used). Default: day 147.
    pub plant_date: Option<Date>,
    /// Plant population, plants/m2.
    pub population: f64,
    /// Climate scenario on the weather, e.g. t+2, p-35, t+2,p-35 (the tasks of a task file set their own).
    pub scenario: String,
    /// Truncate seasons that have not matured after this many days after planting.
    pub max_days: u32,
    /// Reward weights w1 (per kg grain), w2 (per kg N), w3 (per kg N leached).
    pub w1: f64,
    pub w2: f64,
    pub w3: f64,
    /// Water cost w4, per mm of irrigation on a hectare (default: pumping at about US$4 per
    /// acre-inch, see docs/irrigation.md).
    #[serde(default = "default_w4")]
    pub w4: f64,
    /// Which decisions the agent takes, in which space (docs/irrigation.md).
    #[serde(flatten)]
    pub action: ActionOptions,
    /// How exactly the agent observes the state: exact, or dssat (each field rounded to the
    /// decimals DSSAT prints it with, as a policy meets it on the DSSAT backend)
    #[serde(default)]
    pub observation_precision: ObservationPrecision,
}

impl Default for TaskOptions {
    /// A fresh WGEN Ames year per episode, the reference set-up and the paper's reward.
    fn default() -> Self {
        TaskOptions {
            weather: None,
            wgen: false,
            task_file: None,
            filex: None,
            treatment: None,
            data_dir: None,
            replace_management: false,
            fill_missing: false,
            field: setup::FieldOptions::default(),
            start_date: None,
            plant_date: None,
            population: setup::DEFAULT_POPULATION,
            scenario: "none".into(),
            max_days: cropcrl_env::DEFAULT_MAX_DAYS_AFTER_PLANTING,
            w1: DEFAULT_W1,
            w2: DEFAULT_W2,
            w3: DEFAULT_W3,
            w4: default_w4(),
            action: ActionOptions::default(),
            observation_precision: ObservationPrecision::Exact,
        }
    }
}

/// The paper's reward weights (Eq. 2): per kg grain, per kg N applied, per kg N leached.
pub const DEFAULT_W1: f64 = 0.07087;
pub const DEFAULT_W2: f64 = 0.39;
pub const DEFAULT_W3: f64 = 1.95;

fn default_w4() -> f64 {
    cropcrl_env::reward::DEFAULT_WATER_PER_MM
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Format {
    Text,
    Json,
    Csv,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BackendKind {
    /// cropcrl's own CERES-Maize simulator.
    Native,
    /// The DSSAT-CSM 4.8 executable (DSSAT_CSM, DSSAT_HOME, or `pip install dssattools`),
    /// replayed event by event: (applications + 1) DSSAT runs per episode.
    Dssat,
}

pub use crate::commands::action_options::{ActionOptions, Actions, SpaceKind};

/// One episode in the output.
#[derive(Debug, Serialize)]
struct EpisodeRow {
    task: String,
    seed: u64,
    reward: f64,
    yield_kg_ha: f64,
    n_applied_kg_ha: f64,
    n_leached_kg_ha: f64,
    applications: Vec<(i32, f64)>,
    /// Water the policy gave, mm (irrigation and all modes only).
    #[serde(skip_serializing_if = "Option::is_none")]
    irrigation_mm: Option<f64>,
    /// `(DAP, mm)` of each irrigation (irrigation and all modes only).
    #[serde(skip_serializing_if = "Option::is_none")]
    irrigations: Option<Vec<(i32, f64)>>,
    status: &'static str,
}

#[derive(Debug, Serialize)]
struct Means {
    reward: f64,
    yield_kg_ha: f64,
    n_applied_kg_ha: f64,
    n_leached_kg_ha: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    irrigation_mm: Option<f64>,
}

#[derive(Debug, Serialize)]
struct Report {
    policy: String,
    episodes: Vec<EpisodeRow>,
    mean: Means,
}

pub fn run(args: SimulateRequest) -> Result<()> {
    let irrigates = args.task_args.action.mode() != cropcrl_env::ActionMode::Fertilization;
    let rows = episodes(&args)?
        .into_iter()
        .map(|(task, s)| row_of(&task, s, irrigates))
        .collect();
    print_report(&args, rows);
    Ok(())
}

/// The episodes `run` prints, returned instead (for `cropcrl run` experiments): each with
/// its task, tasks in order, episodes in seed order.
pub fn episodes(args: &SimulateRequest) -> Result<Vec<(Arc<Task>, EpisodeSummary)>> {
    if PathBuf::from(&args.policy).is_dir() {
        return run_trained(args);
    }
    let baseline: Baseline = args.policy.parse()?;
    if args.sample_actions {
        bail!(
            "--sample-actions samples a trained PPO policy's actions; {:?} is a baseline",
            args.policy
        );
    }
    if args.episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    let grid = oracle_grid(args)?;
    let tasks = build_tasks(&args.task_args)?;
    let space = args.task_args.action.space(SpaceKind::Continuous)?;
    let config = env_config(&args.task_args, space);
    let total = tasks.len() as u64 * args.episodes as u64;
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(total)
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} episodes {elapsed} (eta {eta})")
            .expect("valid template"),
    );
    let mut rows = Vec::new();
    for task in tasks {
        let summaries = match args.backend {
            BackendKind::Native => {
                run_task(NativeBackend, &task, &config, &baseline, &grid, args, &bar)?
            }
            BackendKind::Dssat => run_task(
                DssatBackend::locate()?,
                &task,
                &config,
                &baseline,
                &grid,
                args,
                &bar,
            )?,
        };
        rows.extend(summaries.into_iter().map(|s| (task.clone(), s)));
    }
    bar.finish_and_clear();
    Ok(rows)
}

/// `--policy runs/NAME`: a policy trained by `cropcrl train`, acting greedily (or sampling, PPO
/// with --sample-actions) in the discrete action space it was trained in (native simulator, or
/// DSSAT with --backend dssat).
fn run_trained(args: &SimulateRequest) -> Result<Vec<(Arc<Task>, EpisodeSummary)>> {
    if args.episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    cropcrl_agents::bench::configure_cpu_threads(1);
    let mut trained = crate::trained_run::TrainedRun::open(std::path::Path::new(&args.policy))?;
    if args.sample_actions {
        trained = trained.with_sampled_actions()?;
    }
    let dssat = match args.backend {
        BackendKind::Native => None,
        BackendKind::Dssat => Some(DssatBackend::locate()?),
    };
    let mut rows = Vec::new();
    for task in build_tasks(&args.task_args)? {
        let summaries = match &dssat {
            None => crate::commands::evaluate::run_episodes(
                &trained,
                &task,
                &args.task_args,
                args.seed,
                args.episodes,
            )?,
            Some(b) => crate::commands::evaluate::run_episodes_on(
                b.clone(),
                &trained,
                &task,
                &args.task_args,
                args.seed,
                args.episodes,
            )?,
        };
        rows.extend(summaries.into_iter().map(|s| (task.clone(), s)));
    }
    Ok(rows)
}

fn row_of(task: &Task, s: EpisodeSummary, irrigates: bool) -> EpisodeRow {
    EpisodeRow {
        task: task.name.clone(),
        seed: s.seed,
        reward: s.reward,
        yield_kg_ha: s.yield_kg_ha,
        n_applied_kg_ha: s.n_applied_kg_ha,
        n_leached_kg_ha: s.n_leached_kg_ha,
        applications: s.applications,
        irrigation_mm: irrigates.then_some(s.irrigation_mm),
        irrigations: irrigates.then_some(s.irrigations),
        status: s.status.as_str(),
    }
}

fn print_report(args: &SimulateRequest, rows: Vec<EpisodeRow>) {
    let n = rows.len() as f64;
    let mean = |f: fn(&EpisodeRow) -> f64| rows.iter().map(f).sum::<f64>() / n;
    let report = Report {
        policy: args.policy.clone(),
        mean: Means {
            reward: mean(|r| r.reward),
            yield_kg_ha: mean(|r| r.yield_kg_ha),
            n_applied_kg_ha: mean(|r| r.n_applied_kg_ha),
            n_leached_kg_ha: mean(|r| r.n_leached_kg_ha),
            irrigation_mm: rows
                .iter()
                .map(|r| r.irrigation_mm)
                .sum::<Option<f64>>()
                .map(|mm| mm / n),
        },
        episodes: rows,
    };
    print!("{}", format_report(&report, args.format));
}

/// The episodes of one task on one backend, in parallel.
fn run_task<B: Backend + 'static>(
    backend: B,
    task: &Arc<Task>,
    config: &EnvConfig,
    baseline: &Baseline,
    grid: &OracleGrid,
    args: &SimulateRequest,
    bar: &ProgressBar,
) -> Result<Vec<EpisodeSummary>> {
    let env = CropEnv::new(task.clone(), backend.clone(), config)?;
    (0..args.episodes)
        .into_par_iter()
        .map(|k| {
            let seed = args.seed.wrapping_add(k as u64);
            let mut env = env.clone();
            let mut policy = make_policy(&backend, baseline, task, config, grid)?;
            let s = run_episode(&mut env, &mut policy, seed)
                .with_context(|| format!("task {}, episode seed {seed}", task.name))?;
            bar.inc(1);
            Ok(s)
        })
        .collect()
}

fn make_policy<B: Backend + 'static>(
    backend: &B,
    baseline: &Baseline,
    task: &Arc<Task>,
    config: &EnvConfig,
    grid: &OracleGrid,
) -> Result<Box<dyn Policy>> {
    Ok(match baseline.policy(task)? {
        Some(p) => p,
        None => {
            let oracle = Oracle::new(
                task.clone(),
                backend.clone(),
                config.reward,
                config.max_days_after_planting,
                grid.clone(),
            )?;
            let oracle = match irrigation_grid(&config.action) {
                Some(water) => oracle.with_irrigation(water, config.action.max_kg_ha() > 0.0)?,
                None => oracle,
            };
            Box::new(OraclePolicy::new(oracle))
        }
    })
}

/// The oracle's irrigation grid in a space that irrigates: the default days (0, 7, ..., 105
/// after planting), and 40 % of the largest amount (on the space's grid) and the largest.
fn irrigation_grid(space: &ActionSpace) -> Option<IrrigationGrid> {
    let max_mm = space.max_irrigation_mm();
    if max_mm == 0.0 {
        return None;
    }
    let water = |mm: f64| DayManagement {
        n_kg_ha: 0.0,
        irrigation_mm: mm,
    };
    let part = space
        .largest_within_day(water(0.4 * max_mm))
        .1
        .irrigation_mm;
    let amounts_mm = [part, max_mm].into_iter().filter(|mm| *mm > 0.0);
    let mut amounts_mm: Vec<f64> = amounts_mm.collect();
    amounts_mm.dedup();
    Some(IrrigationGrid {
        amounts_mm,
        ..IrrigationGrid::default()
    })
}

/// The oracle's grid from the options; amounts must be ones the action space can give.
fn oracle_grid(args: &SimulateRequest) -> Result<OracleGrid> {
    fn list<T: std::str::FromStr>(text: &str, what: &str) -> Result<Vec<T>> {
        text.split(',')
            .map(|t| {
                t.trim()
                    .parse()
                    .map_err(|_| anyhow::anyhow!("{what}: {t:?} is not a number"))
            })
            .collect()
    }
    let grid = OracleGrid {
        days: list(&args.oracle_days, "--oracle-days")?,
        amounts_kg_ha: list(&args.oracle_amounts, "--oracle-amounts")?,
        max_applications: args.oracle_max_applications,
    };
    let space = args.task_args.action.space(SpaceKind::Continuous)?;
    if space.max_kg_ha() == 0.0 {
        // the irrigation mode: the oracle searches water only
        return Ok(grid);
    }
    for a in &grid.amounts_kg_ha {
        if space.largest_within(*a).1 != *a {
            bail!("--oracle-amounts: {a} kg N/ha cannot be given in one action of {space:?}");
        }
    }
    Ok(grid)
}

/// The environment settings of the task options, acting in `action`.
pub fn env_config(args: &TaskOptions, action: ActionSpace) -> EnvConfig {
    EnvConfig {
        action,
        reward: RewardWeights {
            yield_per_kg: args.w1,
            n_per_kg: args.w2,
            leach_per_kg: args.w3,
            water_per_mm: args.w4,
        },
        max_days_after_planting: args.max_days,
        observation_precision: args.observation_precision,
        ..EnvConfig::default()
    }
}

/// The tasks of the task options: one fixed-weather, WGEN or FileX-treatment task, or those
/// of `--task`.
pub fn build_tasks(args: &TaskOptions) -> Result<Vec<Arc<Task>>> {
    if let Some(filex) = &args.filex {
        return Ok(vec![Arc::new(filex_task(args, filex)?)]);
    }
    let filex_only = [
        ("--treatment", args.treatment.is_some()),
        ("--data-dir", args.data_dir.is_some()),
        ("--replace-management", args.replace_management),
    ];
    if let Some((option, _)) = filex_only.iter().find(|o| o.1) {
        bail!("{option} chooses a FileX treatment's task, and no --filex is given");
    }
    let soil = args.field.load_soil()?;
    let (cultivar, ecotype) = args.field.load_cultivar()?;
    let field = FieldSetup {
        soil,
        cultivar,
        ecotype,
        population_pl_m2: args.population,
        start_doy: args
            .start_date
            .map(|d| d.doy)
            .unwrap_or(setup::DEFAULT_START_DOY),
        plant_doy: args
            .plant_date
            .map(|d| d.doy)
            .unwrap_or(setup::DEFAULT_PLANT_DOY),
        co2_ppm: None,
    };
    if let Some(file) = &args.task_file {
        if args.scenario.trim() != "none" {
            bail!("--scenario cannot be combined with --task (give `scenario` in each [[task]])");
        }
        let loader =
            |r: &TreatmentRequest| load_treatment(r, &args.field).map_err(|e| format!("{e:#}"));
        return Ok(task::read_task_file_with(file, &field, &loader)?
            .into_iter()
            .map(Arc::new)
            .collect());
    }
    let scenario = setup::parse_scenario(&args.scenario)?;
    let task = match &args.weather {
        Some(path) => {
            let series = setup::load_weather(
                &setup::WeatherSource::File(path.clone()),
                None,
                args.fill_missing,
            )?;
            let name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "weather".into());
            Task::years(&name, vec![series], scenario, field)?
        }
        None => Task::wgen(
            "wgen-ames",
            cropcrl_weather::wgen::WgenParams::ames(),
            cropcrl_weather::Site::ames(),
            setup::WGEN_YEAR,
            scenario,
            field,
        )?,
    };
    Ok(vec![Arc::new(task)])
}

/// The task of `--filex`: its treatment's season, under `--scenario`. The options the
/// treatment sets itself are refused (as the command line's conflicts, for the front ends
/// that build these options without it).
fn filex_task(args: &TaskOptions, filex: &std::path::Path) -> Result<Task> {
    let set_by_treatment = [
        ("--wgen", args.wgen),
        ("--task", args.task_file.is_some()),
        ("--start-date", args.start_date.is_some()),
        ("--plant-date", args.plant_date.is_some()),
        ("--population", args.population != setup::DEFAULT_POPULATION),
        ("--cultivar", args.field.cultivar.is_some()),
    ];
    if let Some((option, _)) = set_by_treatment.iter().find(|o| o.1) {
        bail!(
            "{option} does not apply with --filex: the treatment of {} sets the task",
            filex.display()
        );
    }
    let request = TreatmentRequest {
        filex: filex.to_path_buf(),
        treatment: args.treatment,
        data_dir: args.data_dir.clone(),
        weather: args.weather.clone(),
        replace_management: args.replace_management,
        fill_missing: args.fill_missing,
    };
    let season = load_treatment(&request, &args.field)?;
    let scenario = setup::parse_scenario(&args.scenario)?;
    Ok(Task::season(
        &season.name,
        season.config,
        season.weather,
        scenario,
    )?)
}

/// The water of an episode in the text table: total and `DAP:mm` days (irrigating modes).
fn water_text(e: &EpisodeRow) -> String {
    match (&e.irrigation_mm, &e.irrigations) {
        (Some(mm), Some(days)) => format!("  water {mm:.0} mm ({})", irrigations_text(days)),
        _ => String::new(),
    }
}

/// `DAP:mm;...`, mm to 0.01.
fn irrigations_text(days: &[(i32, f64)]) -> String {
    days.iter()
        .map(|(d, mm)| format!("{d}:{mm:.2}"))
        .collect::<Vec<_>>()
        .join(";")
}

fn applications_text(apps: &[(i32, f64)]) -> String {
    apps.iter()
        .map(|(d, kg)| format!("{d}:{kg}"))
        .collect::<Vec<_>>()
        .join(";")
}

/// The episodes as CSV (the csv crate quotes a task name that needs it); the irrigation
/// columns come in the irrigation and all modes.
fn csv_report(r: &Report) -> String {
    let irrigates = r.mean.irrigation_mm.is_some();
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec![
        "task",
        "seed",
        "reward",
        "yield_kg_ha",
        "n_applied_kg_ha",
        "n_leached_kg_ha",
        "applications",
    ];
    if irrigates {
        header.extend(["irrigation_mm", "irrigations"]);
    }
    header.push("status");
    w.write_record(&header).expect("in memory");
    for e in &r.episodes {
        let mut record = vec![
            e.task.clone(),
            e.seed.to_string(),
            format!("{:.4}", e.reward),
            format!("{:.1}", e.yield_kg_ha),
            format!("{:.1}", e.n_applied_kg_ha),
            format!("{:.3}", e.n_leached_kg_ha),
            applications_text(&e.applications),
        ];
        if irrigates {
            record.push(format!("{:.1}", e.irrigation_mm.unwrap_or(0.0)));
            record.push(irrigations_text(e.irrigations.as_deref().unwrap_or(&[])));
        }
        record.push(e.status.into());
        w.write_record(&record).expect("in memory");
    }
    String::from_utf8(w.into_inner().expect("in memory")).expect("UTF-8 fields")
}

fn format_report(r: &Report, format: Format) -> String {
    match format {
        Format::Json => serde_json::to_string_pretty(r).expect("serialisable") + "\n",
        Format::Csv => csv_report(r),
        Format::Text => {
            let mut out = format!(
                "{:<12} {:>6} {:>10} {:>8} {:>7} {:>8}  applications (DAP:kg)\n",
                "task", "seed", "reward", "yield", "N", "leached"
            );
            for e in &r.episodes {
                out.push_str(&format!(
                    "{:<12} {:>6} {:>10.2} {:>8.0} {:>7.1} {:>8.2}  {}{}\n",
                    e.task,
                    e.seed,
                    e.reward,
                    e.yield_kg_ha,
                    e.n_applied_kg_ha,
                    e.n_leached_kg_ha,
                    applications_text(&e.applications),
                    water_text(e)
                ));
            }
            out.push_str(&format!(
                "{:<12} {:>6} {:>10.2} {:>8.0} {:>7.1} {:>8.2}\n",
                "mean",
                r.episodes.len(),
                r.mean.reward,
                r.mean.yield_kg_ha,
                r.mean.n_applied_kg_ha,
                r.mean.n_leached_kg_ha
            ));
            out
        }
    }
}
