//! The task options of `simulate`, `train`, `evaluate`, `env-server` and `crl`, as
//! [`TaskOptions`].

use crate::cli::{ActionArgs, FieldArgs};
use crate::commands::simulate::TaskOptions;
use clap::Args;
use cropcrl_env::ObservationPrecision;
use cropcrl_weather::Date;
use std::path::PathBuf;

/// The task options shared by `simulate`, `train` and `evaluate`: weather, field set-up,
/// season limit and reward weights.
#[derive(Args, Debug, Clone, PartialEq)]
pub struct TaskArgs {
    /// A fixed weather year (.WTH): every episode has this weather.
    #[arg(long, conflicts_with_all = ["wgen", "task"])]
    pub weather: Option<PathBuf>,
    /// A fresh WGEN Ames year per episode, from the episode seed (the default).
    #[arg(long, conflicts_with = "task")]
    pub wgen: bool,
    /// Tasks from a TOML file ([[task]] tables: weather, weather_years or wgen, scenario, ...).
    #[arg(long = "task", id = "task", value_name = "TASK")]
    pub task_file: Option<PathBuf>,
    /// A DSSAT FileX (.MZX) whose treatment (--treatment) makes the task: its field, soil,
    /// cultivar, initial conditions, residue, planting, fertilizer and irrigation events and
    /// weather, found as `season --filex` finds them (--data-dir, --weather, --soil/--profile
    /// and --genotype-dir override the search). The agent's actions come on top of the
    /// treatment's events.
    #[arg(long, conflicts_with_all = ["wgen", "task", "start_date", "plant_date", "population", "cultivar"])]
    pub filex: Option<PathBuf>,
    /// With --filex: the treatment number (needed when the FileX has several).
    #[arg(long, requires = "filex")]
    pub treatment: Option<u32>,
    /// With --filex: the DSSAT data folder holding Weather/, Soil/ and Genotype/ (default:
    /// the folder above the FileX's).
    #[arg(
        long = "data-dir",
        id = "filex_data_dir",
        value_name = "DATA_DIR",
        requires = "filex"
    )]
    pub data_dir: Option<PathBuf>,
    /// With --filex: the agent's actions replace the treatment's fertilizer and irrigation
    /// events (and its automatic irrigation) instead of coming on top of them.
    #[arg(long, requires = "filex")]
    pub replace_management: bool,
    /// Repair missing or duplicated weather records instead of failing.
    #[arg(long)]
    pub fill_missing: bool,
    /// Soil profile and cultivar.
    #[command(flatten)]
    pub field: FieldArgs,
    /// Simulation start, YYYY-MM-DD (its day of year is used for every season). Default: day 115.
    #[arg(long, value_parser = parse_date)]
    pub start_date: Option<Date>,
    /// Planting date, YYYY-MM-DD (its day of year is used). Default: day 147.
    #[arg(long, value_parser = parse_date)]
    pub plant_date: Option<Date>,
    /// Plant population, plants/m2.
    #[arg(long, default_value_t = TaskOptions::default().population)]
    pub population: f64,
    /// Climate scenario on the weather, e.g. t+2, p-35, t+2,p-35 (tasks of --task set their own).
    #[arg(long, default_value_t = TaskOptions::default().scenario)]
    pub scenario: String,
    /// Truncate seasons that have not matured after this many days after planting.
    #[arg(long, default_value_t = TaskOptions::default().max_days)]
    pub max_days: u32,
    /// Reward weights w1 (per kg grain), w2 (per kg N), w3 (per kg N leached).
    #[arg(long, default_value_t = TaskOptions::default().w1)]
    pub w1: f64,
    #[arg(long, default_value_t = TaskOptions::default().w2)]
    pub w2: f64,
    #[arg(long, default_value_t = TaskOptions::default().w3)]
    pub w3: f64,
    /// Water cost w4, per mm of irrigation on a hectare (default: pumping at about US$4 per
    /// acre-inch, see docs/irrigation.md).
    #[arg(long, default_value_t = TaskOptions::default().w4)]
    pub w4: f64,
    /// Which decisions the agent takes, in which space (docs/irrigation.md).
    #[command(flatten)]
    pub action: ActionArgs,
    /// How exactly the agent observes the state: exact, or dssat (each field rounded to the
    /// decimals DSSAT prints it with, as a policy meets it with --backend dssat)
    #[arg(long, default_value = "exact")]
    pub observation_precision: ObservationPrecision,
}

impl From<TaskArgs> for TaskOptions {
    fn from(a: TaskArgs) -> Self {
        TaskOptions {
            weather: a.weather,
            wgen: a.wgen,
            task_file: a.task_file,
            filex: a.filex,
            treatment: a.treatment,
            data_dir: a.data_dir,
            replace_management: a.replace_management,
            fill_missing: a.fill_missing,
            field: a.field.into(),
            start_date: a.start_date,
            plant_date: a.plant_date,
            population: a.population,
            scenario: a.scenario,
            max_days: a.max_days,
            w1: a.w1,
            w2: a.w2,
            w3: a.w3,
            w4: a.w4,
            action: a.action.into(),
            observation_precision: a.observation_precision,
        }
    }
}

/// A date option, YYYY-MM-DD.
pub(crate) fn parse_date(s: &str) -> std::result::Result<Date, String> {
    Date::parse_iso(s).ok_or_else(|| format!("{s:?} is not a date YYYY-MM-DD"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::parse;
    use crate::commands::simulate::{ActionOptions, Actions, SpaceKind};
    use crate::setup;

    #[test]
    fn the_command_line_defaults_are_the_requests() {
        let parsed: TaskArgs = parse(&[]).unwrap();
        assert_eq!(TaskOptions::from(parsed), TaskOptions::default());
    }

    #[test]
    fn every_option_reaches_its_field() {
        let argv = [
            "--weather",
            "W.WTH",
            "--filex",
            "X.MZX",
            "--treatment",
            "2",
            "--data-dir",
            "D",
            "--replace-management",
            "--fill-missing",
            "--soil",
            "S.SOL",
            "--profile",
            "P",
            "--genotype-dir",
            "G",
            "--scenario",
            "t+2",
            "--max-days",
            "200",
            "--w1",
            "0.1",
            "--w2",
            "0.2",
            "--w3",
            "0.3",
            "--w4",
            "0.4",
            "--actions",
            "all",
            "--action-space",
            "continuous",
            "--irrigation-levels",
            "0:40:20",
            "--observation-precision",
            "dssat",
        ];
        let parsed: TaskArgs = parse(&argv).unwrap();
        let expected = TaskOptions {
            weather: Some("W.WTH".into()),
            wgen: false,
            task_file: None,
            filex: Some("X.MZX".into()),
            treatment: Some(2),
            data_dir: Some("D".into()),
            replace_management: true,
            fill_missing: true,
            field: setup::FieldOptions {
                soil: Some("S.SOL".into()),
                profile: Some("P".into()),
                cultivar: None,
                genotype_dir: Some("G".into()),
            },
            start_date: None,
            plant_date: None,
            population: setup::DEFAULT_POPULATION,
            scenario: "t+2".into(),
            max_days: 200,
            w1: 0.1,
            w2: 0.2,
            w3: 0.3,
            w4: 0.4,
            action: ActionOptions {
                actions: Some(Actions::All),
                action_space: Some(SpaceKind::Continuous),
                irrigation_levels: "0:40:20".into(),
            },
            observation_precision: ObservationPrecision::Dssat,
        };
        assert_eq!(TaskOptions::from(parsed), expected);
        // the options --filex refuses, and the other weather sources
        let argv = [
            "--wgen",
            "--cultivar",
            "C",
            "--start-date",
            "1999-04-25",
            "--plant-date",
            "1999-05-27",
            "--population",
            "8",
        ];
        let parsed = TaskOptions::from(parse::<TaskArgs>(&argv).unwrap());
        assert!(parsed.wgen);
        assert_eq!(parsed.field.cultivar.as_deref(), Some("C"));
        assert_eq!(parsed.start_date, Date::parse_iso("1999-04-25"));
        assert_eq!(parsed.plant_date, Date::parse_iso("1999-05-27"));
        assert_eq!(parsed.population, 8.0);
        let parsed = TaskOptions::from(parse::<TaskArgs>(&["--task", "T.toml"]).unwrap());
        assert_eq!(parsed.task_file, Some("T.toml".into()));
        assert!(parse::<TaskArgs>(&["--wgen", "--task", "T.toml"]).is_err());
        assert!(parse::<TaskArgs>(&["--filex", "X.MZX", "--population", "8"]).is_err());
        let e = parse::<TaskArgs>(&["--start-date", "1999-13-01"]).unwrap_err();
        assert!(e.to_string().contains("not a date YYYY-MM-DD"), "{e}");
    }
}
