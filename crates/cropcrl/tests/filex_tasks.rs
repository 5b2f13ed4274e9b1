//! RL tasks from a DSSAT FileX treatment (`--filex X.MZX --treatment N`, `filex =` in task
//! files, `filex` in the env options) on gym-DSSAT's default task, UFGA8201 treatment 1 (skipped
//! without ../shared).

mod common;

use common::{failure, ok};
use cropcrl::commands::simulate::{build_tasks, episodes, Actions, SimulateRequest, TaskOptions};
use cropcrl::env_options::EnvOptions;
use cropcrl::filex::locate::DataOverrides;
use cropcrl::filex::run::run_treatment;
use cropcrl_crop::inputs::filex::{read_filex, FilexTreatment};
use cropcrl_crop::SeasonResult;
use cropcrl_env::{Action, CropEnv, Env, EnvConfig, NativeBackend, Task};
use std::path::{Path, PathBuf};
use std::sync::Arc;

const UFGA8201: &str = "data/dssat-sites/Maize/UFGA8201.MZX";

fn shared(rel: &str) -> Option<PathBuf> {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/")).join(rel);
    p.exists().then_some(p).or_else(|| {
        eprintln!("{rel} not found: skipped");
        None
    })
}

fn treatment(filex: &Path, n: u32) -> FilexTreatment {
    read_filex(filex)
        .unwrap()
        .into_iter()
        .find(|t| t.number == n)
        .unwrap()
}

/// The task options of treatment `n` of the FileX `filex`.
fn treatment_options(filex: &Path, n: u32) -> TaskOptions {
    TaskOptions {
        filex: Some(filex.into()),
        treatment: Some(n),
        ..TaskOptions::default()
    }
}

/// The task options of the task file `file`.
fn task_file_options(file: &Path) -> TaskOptions {
    TaskOptions {
        task_file: Some(file.into()),
        ..TaskOptions::default()
    }
}

fn task_of(options: TaskOptions) -> Arc<Task> {
    let mut tasks = build_tasks(&options).unwrap();
    assert_eq!(tasks.len(), 1);
    tasks.remove(0)
}

/// The season of an episode whose agent gives no N and no water, to its end.
fn season_without_agent(task: Arc<Task>) -> SeasonResult {
    let mut env = CropEnv::new(task, NativeBackend, &EnvConfig::default()).unwrap();
    env.reset(0).unwrap();
    loop {
        let step = env.step(Action::Discrete(0)).unwrap();
        if step.terminated || step.truncated {
            assert!(step.terminated, "the season should mature: {:?}", step.info);
            return step.info.result.expect("the season summary at the end");
        }
    }
}

#[test]
fn an_episode_without_agent_inputs_is_the_treatments_season() {
    let Some(x) = shared(UFGA8201) else {
        return;
    };
    let t = treatment(&x, 1);
    let season = run_treatment(&x, &t, &DataOverrides::default(), false).unwrap();
    let episode = season_without_agent(task_of(treatment_options(&x, 1)));
    // the treatment's own fertilizer and irrigation events are applied in the episode
    let events_n: f64 = t.management.fertilizer.iter().map(|f| f.n_kg_ha).sum();
    let events_mm: f64 = t
        .management
        .irrigation
        .events
        .iter()
        .map(|e| e.amount_mm)
        .sum();
    assert!(events_n > 0.0 && events_mm > 0.0);
    assert_eq!(episode.n_applied_kg_ha, events_n);
    assert_eq!(episode.irrigation_mm, events_mm);
    assert_eq!(episode.yield_kg_ha, season.yield_kg_ha);
    assert_eq!(episode.n_uptake_kg_ha, season.n_uptake_kg_ha);
    assert_eq!(episode, season);
}

#[test]
fn replace_management_drops_the_treatments_events() {
    let Some(x) = shared(UFGA8201) else {
        return;
    };
    let own = season_without_agent(task_of(treatment_options(&x, 1)));
    let replaced = season_without_agent(task_of(TaskOptions {
        replace_management: true,
        ..treatment_options(&x, 1)
    }));
    assert!(own.n_applied_kg_ha > 0.0 && own.irrigation_mm > 0.0);
    assert_eq!(replaced.n_applied_kg_ha, 0.0);
    assert_eq!(replaced.irrigation_mm, 0.0);
    // the same field and weather: the season's rain is the same
    assert_eq!(replaced.rain_mm, own.rain_mm);
    assert!(replaced.yield_kg_ha < own.yield_kg_ha);
}

#[test]
fn automatic_irrigation_waters_the_sandy_gainesville_field() {
    let Some(x) = shared(UFGA8201) else {
        return;
    };
    let run = |policy: &str| {
        let mut task_args = treatment_options(&x, 1);
        task_args.action.actions = Some(Actions::All);
        let request = SimulateRequest {
            policy: policy.into(),
            quiet: true,
            task_args,
            ..SimulateRequest::default()
        };
        let mut rows = episodes(&request).unwrap();
        assert_eq!(rows.len(), 1);
        rows.remove(0).1
    };
    let rainfed = run("farmer:150");
    let watered = run("farmer:150+auto-irrigate:50");
    assert_eq!(rainfed.irrigation_mm, 0.0);
    assert!(watered.irrigation_mm > 50.0, "{watered:?}");
    assert!(watered.irrigations.len() > 2, "{watered:?}");
    let total: f64 = watered.irrigations.iter().map(|(_, mm)| mm).sum();
    assert!((total - watered.irrigation_mm).abs() < 1e-9);
    // 1982 at Gainesville is dry for a crop on that sand: water raises the yield
    assert!(
        watered.yield_kg_ha > 1.5 * rainfed.yield_kg_ha,
        "{watered:?} {rainfed:?}"
    );
}

#[test]
fn gym_dssats_default_task_runs_from_the_command_line() {
    let Some(x) = shared(UFGA8201) else {
        return;
    };
    let out = ok(&[
        "simulate",
        "--filex",
        x.to_str().unwrap(),
        "--treatment",
        "1",
        "--policy",
        "farmer:150",
        "--format",
        "json",
        "--quiet",
    ]);
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    let episode = &report["episodes"][0];
    assert_eq!(episode["task"], "UFGA8201-1");
    assert_eq!(episode["n_applied_kg_ha"], 150.0);
    assert_eq!(episode["status"], "matured");
}

#[test]
fn contradictory_filex_options_are_refused() {
    let Some(x) = shared(UFGA8201) else {
        return;
    };
    let x = x.to_str().unwrap();
    let missing = failure(&["simulate", "--filex", x, "--treatment", "9"]);
    assert!(
        missing.contains("UFGA8201.MZX: no treatment 9"),
        "{missing}"
    );
    assert!(
        missing.contains("1 (RAINFED LOW NITROGEN)") && missing.contains("6 (VEG STRESS HIGH"),
        "{missing}"
    );
    let unnamed = failure(&["simulate", "--filex", x]);
    assert!(
        unnamed.contains("has 6 treatments") && unnamed.contains("--treatment"),
        "{unnamed}"
    );
    let wgen = failure(&["simulate", "--filex", x, "--treatment", "1", "--wgen"]);
    assert!(wgen.contains("--wgen"), "{wgen}");
    let alone = failure(&["simulate", "--treatment", "1"]);
    assert!(alone.contains("--filex"), "{alone}");
    // the front ends without clap's conflicts refuse the same
    let build = |options: EnvOptions| format!("{:#}", options.build().err().unwrap());
    let both = build(EnvOptions {
        filex: Some(x.into()),
        wgen: true,
        ..EnvOptions::default()
    });
    assert!(
        both.contains("--filex cannot be used with --wgen"),
        "{both}"
    );
    let population = build(EnvOptions {
        filex: Some(x.into()),
        treatment: Some(1),
        population: 9.0,
        ..EnvOptions::default()
    });
    assert!(
        population.contains("--population does not apply with --filex"),
        "{population}"
    );
    let lone = build(EnvOptions {
        treatment: Some(1),
        ..EnvOptions::default()
    });
    assert!(
        lone.contains("--treatment chooses a FileX treatment"),
        "{lone}"
    );
}

#[test]
fn env_options_serve_the_treatments_season() {
    let Some(x) = shared(UFGA8201) else {
        return;
    };
    let options = EnvOptions::from_json(&format!(
        r#"{{"filex": {:?}, "treatment": 1, "history": 3}}"#,
        x.to_str().unwrap()
    ))
    .unwrap();
    let mut built = options.build().unwrap();
    assert_eq!(built.description["task"], "UFGA8201-1");
    let env = &mut built.env;
    env.reset(0).unwrap();
    let served = loop {
        let step = env.step(Action::Discrete(0)).unwrap();
        if step.terminated || step.truncated {
            break step.info.result.unwrap();
        }
    };
    let t = treatment(&x, 1);
    let season = run_treatment(&x, &t, &DataOverrides::default(), false).unwrap();
    assert_eq!(served, season);
}

/// A task file in a folder beside the shared data (a link to it), naming the FileX by a
/// relative path.
fn task_file_beside(sites: &Path, body: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    std::os::unix::fs::symlink(sites, dir.path().join("sites")).unwrap();
    let file = dir.path().join("tasks.toml");
    std::fs::write(&file, body).unwrap();
    (dir, file)
}

#[test]
fn task_files_take_filex_treatments_relative_to_the_file() {
    let Some(sites) = shared("data/dssat-sites") else {
        return;
    };
    let (_dir, file) = task_file_beside(
        &sites,
        r#"
[[task]]
filex = "sites/Maize/UFGA8201.MZX"
treatment = 1

[[task]]
name = "drier"
filex = "sites/Maize/UFGA8201.MZX"
treatment = 1
scenario = "p-40"
replace_management = true
"#,
    );
    let tasks = build_tasks(&task_file_options(&file)).unwrap();
    assert_eq!(tasks[0].name, "UFGA8201-1");
    assert_eq!(tasks[1].name, "drier");
    let x = sites.join("Maize/UFGA8201.MZX");
    let cli = task_of(treatment_options(&x, 1));
    let own = season_without_agent(cli);
    assert_eq!(season_without_agent(tasks[0].clone()), own);
    let drier = season_without_agent(tasks[1].clone());
    assert_eq!(drier.irrigation_mm, 0.0);
    assert!(drier.rain_mm < 0.7 * own.rain_mm, "{drier:?}");
}

#[test]
fn task_files_refuse_what_the_treatment_sets() {
    let Some(sites) = shared("data/dssat-sites") else {
        return;
    };
    let refused = |body: &str| {
        let (_dir, file) = task_file_beside(&sites, body);
        format!("{:#}", build_tasks(&task_file_options(&file)).unwrap_err())
    };
    let population = refused(
        "[[task]]\nfilex = \"sites/Maize/UFGA8201.MZX\"\ntreatment = 1\npopulation = 8.0\n",
    );
    assert!(
        population.contains("[[task]] number 1")
            && population.contains("`population` does not apply with `filex`"),
        "{population}"
    );
    let lone = refused("[[task]]\nweather = \"w.WTH\"\ntreatment = 2\n");
    assert!(lone.contains("no `filex` is given"), "{lone}");
    let missing = refused("[[task]]\nfilex = \"sites/Maize/UFGA8201.MZX\"\ntreatment = 7\n");
    assert!(
        missing.contains("no treatment 7") && missing.contains("UFGA8201.MZX"),
        "{missing}"
    );
}
