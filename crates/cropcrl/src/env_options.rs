//! The options of the fertilization environment as one typed struct, for every front end that
//! serves it: `cropcrl env-server`'s command line converts to it, and the Python package
//! deserialises its keyword options into it. Both then build the env with
//! [`EnvOptions::build`], so they accept the same options with the same errors.

use crate::boxed_env::BoxedEnv;
use crate::commands::simulate::{
    build_tasks, env_config, ActionOptions, Actions, BackendKind, SpaceKind, TaskOptions,
};
use crate::setup::FieldOptions;
use anyhow::{bail, Context, Result};
use cropcrl_env::dssat::DssatBackend;
use cropcrl_env::{
    ActionSpace, Backend, CropEnv, EnvConfig, History, NativeBackend, Normalize,
    ObservationPrecision, Task,
};
use cropcrl_weather::Date;
use serde::{Deserialize, Deserializer, Serialize};
use serde_json::{json, Value};
use std::path::PathBuf;
use std::sync::Arc;

/// The protocol name and version of the env's description (the env-server's hello line).
pub const PROTOCOL: &str = "cropcrl-env/1";

/// What the info of each step holds.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InfoLevel {
    /// Day, stage, N and leaching (today and in total), yield, status, seed, steps.
    Summary,
    /// The summary plus the simulator's whole daily state, and the season summary once the
    /// episode is over.
    Full,
}

/// Every option of the environment, named as `cropcrl env-server`'s long options (`_` for
/// `-`; `task` is the task file). A missing option takes its default
/// ([`EnvOptions::default`], the command line's too); an unknown one is refused.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnvOptions {
    /// A fixed weather year (.WTH).
    pub weather: Option<PathBuf>,
    /// A fresh WGEN Ames year per episode (the default when no weather or task is given).
    pub wgen: bool,
    /// A TOML file of `[[task]]` tables.
    pub task: Option<PathBuf>,
    /// With `task`: which of the file's tasks.
    pub task_name: Option<String>,
    /// A DSSAT FileX (.MZX) whose treatment makes the task.
    pub filex: Option<PathBuf>,
    /// With `filex`: the treatment number.
    pub treatment: Option<u32>,
    /// With `filex`: the DSSAT data folder (Weather/, Soil/, Genotype/).
    pub data_dir: Option<PathBuf>,
    /// With `filex`: the agent's actions replace the treatment's fertilizer and irrigation.
    pub replace_management: bool,
    pub fill_missing: bool,
    pub soil: Option<PathBuf>,
    pub profile: Option<String>,
    pub cultivar: Option<String>,
    pub genotype_dir: Option<PathBuf>,
    /// YYYY-MM-DD.
    #[serde(deserialize_with = "iso_date")]
    pub start_date: Option<Date>,
    /// YYYY-MM-DD.
    #[serde(deserialize_with = "iso_date")]
    pub plant_date: Option<Date>,
    pub population: f64,
    pub scenario: String,
    pub max_days: u32,
    pub w1: f64,
    pub w2: f64,
    pub w3: f64,
    /// Water cost, per mm of irrigation on a hectare.
    pub w4: f64,
    /// fertilization (default), irrigation or all; discrete / continuous: fertilization in
    /// that space.
    pub actions: Option<Actions>,
    /// discrete (default) or continuous.
    pub action_space: Option<SpaceKind>,
    /// Irrigation levels, mm, `0:MAX:STEP`.
    pub irrigation_levels: String,
    /// Observation fields, comma-separated (`table1`, `all`, or daily-state names).
    pub observation: String,
    /// exact (default) or dssat: each field rounded to the decimals DSSAT prints it with.
    pub observation_precision: ObservationPrecision,
    pub normalize: bool,
    /// Observations stacked, oldest first.
    pub history: usize,
    pub info: InfoLevel,
    pub backend: BackendKind,
}

/// The observation fields served by default: the paper's Table 1.
pub const DEFAULT_OBSERVATION: &str = "table1";

impl Default for EnvOptions {
    /// The default task ([`TaskOptions::default`]) served as the agents see it.
    fn default() -> Self {
        EnvOptions::serving(&TaskOptions::default())
    }
}

/// An env built from its options, with what a client needs to know of it.
pub struct BuiltEnv {
    pub env: BoxedEnv,
    /// The env's description: protocol, task, observation names, units and bounds (an
    /// infinite bound is null), action space, reward weights, season limit.
    pub description: Value,
    pub info: InfoLevel,
}

impl EnvOptions {
    /// The task `task`, served by default: its one task, the Table-1 observations, not
    /// normalised and one day at a time, the summary info, on the native simulator.
    pub fn serving(task: &TaskOptions) -> Self {
        EnvOptions {
            weather: task.weather.clone(),
            wgen: task.wgen,
            task: task.task_file.clone(),
            task_name: None,
            filex: task.filex.clone(),
            treatment: task.treatment,
            data_dir: task.data_dir.clone(),
            replace_management: task.replace_management,
            fill_missing: task.fill_missing,
            soil: task.field.soil.clone(),
            profile: task.field.profile.clone(),
            cultivar: task.field.cultivar.clone(),
            genotype_dir: task.field.genotype_dir.clone(),
            start_date: task.start_date,
            plant_date: task.plant_date,
            population: task.population,
            scenario: task.scenario.clone(),
            max_days: task.max_days,
            w1: task.w1,
            w2: task.w2,
            w3: task.w3,
            w4: task.w4,
            actions: task.action.actions,
            action_space: task.action.action_space,
            irrigation_levels: task.action.irrigation_levels.clone(),
            observation: DEFAULT_OBSERVATION.into(),
            observation_precision: task.observation_precision,
            normalize: false,
            history: 1,
            info: InfoLevel::Summary,
            backend: BackendKind::Native,
        }
    }

    /// The options of a JSON object (null values count as absent); the error names the option.
    pub fn from_json(text: &str) -> Result<Self> {
        let mut value: Value = serde_json::from_str(text).context("the options are not JSON")?;
        let Some(object) = value.as_object_mut() else {
            bail!("the options must be a JSON object of option names and values");
        };
        object.retain(|_, v| !v.is_null());
        serde_path_to_error::deserialize(value).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            if path == "." {
                anyhow::anyhow!("{inner}")
            } else {
                anyhow::anyhow!("option {path}: {inner}")
            }
        })
    }

    /// The task options of `cropcrl simulate` these options hold.
    pub fn task_args(&self) -> TaskOptions {
        TaskOptions {
            weather: self.weather.clone(),
            wgen: self.wgen,
            task_file: self.task.clone(),
            filex: self.filex.clone(),
            treatment: self.treatment,
            data_dir: self.data_dir.clone(),
            replace_management: self.replace_management,
            fill_missing: self.fill_missing,
            field: FieldOptions {
                soil: self.soil.clone(),
                profile: self.profile.clone(),
                cultivar: self.cultivar.clone(),
                genotype_dir: self.genotype_dir.clone(),
            },
            start_date: self.start_date,
            plant_date: self.plant_date,
            population: self.population,
            scenario: self.scenario.clone(),
            max_days: self.max_days,
            w1: self.w1,
            w2: self.w2,
            w3: self.w3,
            w4: self.w4,
            action: ActionOptions {
                actions: self.actions,
                action_space: self.action_space,
                irrigation_levels: self.irrigation_levels.clone(),
            },
            observation_precision: self.observation_precision,
        }
    }

    /// The env of these options, or why they do not make one.
    pub fn build(&self) -> Result<BuiltEnv> {
        self.check_sources()?;
        if self.history == 0 {
            bail!("--history must be at least 1");
        }
        let task = self.served_task()?;
        let config = EnvConfig {
            observation: self
                .observation
                .split(',')
                .map(|s| s.trim().to_string())
                .filter(|s| !s.is_empty())
                .collect(),
            ..env_config(&self.task_args(), self.action_space()?)
        };
        let env = match self.backend {
            BackendKind::Native => self.boxed(NativeBackend, &task, &config)?,
            BackendKind::Dssat => self.boxed(DssatBackend::locate()?, &task, &config)?,
        };
        let description = describe(&env, &task, &config, self.history);
        Ok(BuiltEnv {
            env,
            description,
            info: self.info,
        })
    }

    /// The action space (discrete unless asked otherwise, as the agents act).
    fn action_space(&self) -> Result<ActionSpace> {
        self.task_args().action.space(SpaceKind::Discrete)
    }

    /// At most one weather source, as the command line's conflicting options (`--weather`
    /// with `--filex` replaces the treatment's weather file).
    fn check_sources(&self) -> Result<()> {
        let given = [
            ("--filex", self.filex.is_some()),
            ("--weather", self.weather.is_some() && self.filex.is_none()),
            ("--wgen", self.wgen),
            ("--task", self.task.is_some()),
        ];
        let named: Vec<&str> = given.iter().filter(|g| g.1).map(|g| g.0).collect();
        if let [first, second, ..] = named.as_slice() {
            bail!("{first} cannot be used with {second}: give one weather source");
        }
        if self.task_name.is_some() && self.task.is_none() {
            bail!("--task-name chooses a task of --task, and no --task is given");
        }
        Ok(())
    }

    /// The one task of the options (`--task-name` picks one of a task file's).
    fn served_task(&self) -> Result<Arc<Task>> {
        let mut tasks = build_tasks(&self.task_args())?;
        let names = || {
            tasks
                .iter()
                .map(|t| t.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        match &self.task_name {
            Some(name) => match tasks.iter().position(|t| &t.name == name) {
                Some(i) => Ok(tasks.swap_remove(i)),
                None => bail!("--task-name {name:?}: the tasks are {}", names()),
            },
            None if tasks.len() == 1 => Ok(tasks.remove(0)),
            None => bail!(
                "the task file has {} tasks ({}); choose one with --task-name",
                tasks.len(),
                names()
            ),
        }
    }

    /// The env on `backend`, normalised if asked, with its history of observations.
    fn boxed<B: Backend + 'static>(
        &self,
        backend: B,
        task: &Arc<Task>,
        config: &EnvConfig,
    ) -> Result<BoxedEnv> {
        let env = CropEnv::new(task.clone(), backend, config)?;
        Ok(if self.normalize {
            BoxedEnv::new(History::new(Normalize::new(env), self.history)?)
        } else {
            BoxedEnv::new(History::new(env, self.history)?)
        })
    }
}

/// What a client needs to declare its spaces.
fn describe(env: &BoxedEnv, task: &Task, config: &EnvConfig, history: usize) -> Value {
    use cropcrl_env::Env;
    let fields = &env.observation_space().fields;
    // JSON has no infinity: an unbounded side is null.
    let bound = |x: f32| x.is_finite().then_some(x);
    json!({
        "protocol": PROTOCOL,
        "cropcrl": env!("CARGO_PKG_VERSION"),
        "task": task.name,
        "observation": {
            "names": fields.iter().map(|f| f.name.as_str()).collect::<Vec<_>>(),
            "units": fields.iter().map(|f| f.unit).collect::<Vec<_>>(),
            "low": fields.iter().map(|f| bound(f.low)).collect::<Vec<_>>(),
            "high": fields.iter().map(|f| bound(f.high)).collect::<Vec<_>>(),
            "history": history,
        },
        "action": env.action_space(),
        "reward": {
            "w1": config.reward.yield_per_kg,
            "w2": config.reward.n_per_kg,
            "w3": config.reward.leach_per_kg,
            "w4": config.reward.water_per_mm,
        },
        "max_days_after_planting": config.max_days_after_planting,
    })
}

/// A date option as the command line writes it, YYYY-MM-DD.
fn iso_date<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Option<Date>, D::Error> {
    let Some(text) = Option::<String>::deserialize(deserializer)? else {
        return Ok(None);
    };
    Date::parse_iso(&text)
        .map(Some)
        .ok_or_else(|| serde::de::Error::custom(format!("{text:?} is not a date YYYY-MM-DD")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_options_take_the_command_line_defaults_for_what_they_omit() {
        let options =
            EnvOptions::from_json(r#"{"history": 5, "scenario": "t+2", "weather": null}"#).unwrap();
        assert_eq!(options.history, 5);
        assert_eq!(options.scenario, "t+2");
        assert_eq!(
            options,
            EnvOptions {
                history: 5,
                scenario: "t+2".into(),
                ..EnvOptions::default()
            }
        );
    }

    #[test]
    fn bad_json_options_are_refused_by_name() {
        let err = |text: &str| format!("{:#}", EnvOptions::from_json(text).unwrap_err());
        let unknown = err(r#"{"histroy": 5}"#);
        assert!(unknown.contains("unknown field `histroy`"), "{unknown}");
        assert!(unknown.contains("`history`"), "{unknown}");
        let typed = err(r#"{"history": "five"}"#);
        assert!(typed.starts_with("option history: invalid type"), "{typed}");
        let date = err(r#"{"plant_date": "1999-13-40"}"#);
        assert!(date.contains("option plant_date"), "{date}");
        assert!(date.contains("not a date YYYY-MM-DD"), "{date}");
        let variant = err(r#"{"actions": "binary"}"#);
        assert!(
            variant.contains("option actions: unknown variant `binary`"),
            "{variant}"
        );
        assert!(err("[1]").contains("must be a JSON object"));
    }

    #[test]
    fn options_that_make_no_env_are_refused_with_the_command_line_messages() {
        let build = |options: EnvOptions| format!("{:#}", options.build().err().unwrap());
        let history = build(EnvOptions {
            history: 0,
            ..EnvOptions::default()
        });
        assert_eq!(history, "--history must be at least 1");
        let two = build(EnvOptions {
            wgen: true,
            weather: Some("IUAF9901.WTH".into()),
            ..EnvOptions::default()
        });
        assert!(
            two.contains("--weather cannot be used with --wgen"),
            "{two}"
        );
        let observation = build(EnvOptions {
            observation: "lai_of_mars".into(),
            ..EnvOptions::default()
        });
        assert!(observation.contains("lai_of_mars"), "{observation}");
        let missing = build(EnvOptions {
            weather: Some("no/such/file.WTH".into()),
            ..EnvOptions::default()
        });
        assert!(missing.contains("no/such/file.WTH"), "{missing}");
    }

    #[test]
    fn the_default_env_is_described_as_the_paper_sets_it_up() {
        let built = EnvOptions::default().build().unwrap();
        let d = &built.description;
        assert_eq!(d["protocol"], PROTOCOL);
        assert_eq!(d["observation"]["names"][0], "cumsumfert");
        assert_eq!(d["observation"]["names"][19], "xlai");
        assert_eq!(d["action"]["kind"], "discrete");
        assert_eq!(d["action"]["n"], 21);
        assert_eq!(d["reward"]["w2"], 0.39);
    }
}
