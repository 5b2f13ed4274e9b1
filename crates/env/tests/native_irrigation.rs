//! The irrigation and `all` action modes on the native CERES-Maize simulator (its water
//! balance takes the day's irrigation): the reward identity, the simulator's own irrigation
//! accounts, and the `auto-irrigate` baseline against the simulator's DSSAT automatic
//! irrigation.

use cropcrl_crop::{AutoIrrigation, AutoIrrigationAmount, DayManagement, SeasonStatus, Simulation};
use cropcrl_env::task::FieldSetup;
use cropcrl_env::*;
use cropcrl_weather::wth::{self, ReadOptions};
use rand::{Rng, SeedableRng};
use std::path::PathBuf;
use std::sync::Arc;

/// 1999 at Ames with a rain scenario; `None` without ../shared.
fn task_1999(scenario: &str) -> Option<Arc<Task>> {
    task_1999_on(scenario, FieldSetup::default())
}

fn task_1999_on(scenario: &str, field: FieldSetup) -> Option<Arc<Task>> {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/dssat/Weather/IUAF9901.WTH"
    ));
    if !p.is_file() {
        eprintln!("skipping: {} is absent", p.display());
        return None;
    }
    let w = wth::read_file(&p, &ReadOptions::fill()).unwrap();
    let scenario = task::parse_scenario(scenario).unwrap();
    Some(Arc::new(
        Task::years("1999", vec![w], scenario, field).unwrap(),
    ))
}

fn env(task: &Arc<Task>, action: ActionSpace) -> CropEnv {
    let config = EnvConfig {
        action,
        ..EnvConfig::default()
    };
    CropEnv::native(task.clone(), &config).unwrap()
}

/// One episode of the baseline `spec` on `task` from seed 0.
fn run_baseline(env: &mut CropEnv, task: &Arc<Task>, spec: &str) -> EpisodeSummary {
    let mut policy = spec
        .parse::<Baseline>()
        .unwrap()
        .policy(task)
        .unwrap()
        .unwrap();
    run_episode(env, &mut policy, 0).unwrap()
}

#[test]
fn native_return_is_eq2_minus_the_water_cost() {
    let Some(task) = task_1999("p-40") else {
        return;
    };
    let w = RewardWeights::default();
    let levels = IrrigationLevels::default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for continuous in [false, true] {
        let space = ActionSpace::of(ActionMode::All, continuous, levels);
        let mut env = env(&task, space);
        let (_, info0) = env.reset(0).unwrap();
        let (mut total, mut n, mut mm, mut leach) = (0.0, 0.0, 0.0, 0.0);
        loop {
            let action = match (continuous, rng.random_bool(0.08)) {
                (_, false) => space.largest_within_day(DayManagement::default()).0,
                (false, true) => Action::Discrete(rng.random_range(0..126)),
                (true, true) => {
                    Action::Joint([rng.random_range(0.0..200.0), rng.random_range(0.0..50.0)])
                }
            };
            let day = space.day(action).unwrap();
            let s = env.step(action).unwrap();
            total += s.reward;
            n += day.n_kg_ha;
            mm += day.irrigation_mm;
            leach += s.info.summary.leached_today_kg_ha;
            // the simulator books the day's water as the env gave it
            assert_eq!(s.info.state.irrigation_mm, day.irrigation_mm);
            if s.terminated || s.truncated {
                let r = s.info.result.unwrap();
                assert_eq!(r.status, SeasonStatus::Matured);
                let want = w.season_with_water(r.yield_kg_ha, n, leach, mm);
                assert!((total - want).abs() < 1e-6, "{total} vs {want}");
                assert!(mm > 0.0 && n > 0.0);
                assert!(
                    (r.irrigation_mm - mm).abs() < 1e-9,
                    "IRCM {}",
                    r.irrigation_mm
                );
                assert!((s.info.state.irrigation_cum_mm - mm).abs() < 1e-9);
                assert!((s.info.summary.irrigation_mm - mm).abs() < 1e-9);
                assert!((leach - (s.info.state.cleach - info0.state.cleach)).abs() < 1e-9);
                break;
            }
        }
    }
}

#[test]
fn irrigation_observations_are_the_days_water() {
    let Some(task) = task_1999("none") else {
        return;
    };
    let config = EnvConfig {
        observation: vec!["irrigation".into(), "irrigation_cum".into(), "dap".into()],
        action: ActionSpace::of(ActionMode::Irrigation, false, IrrigationLevels::default()),
        ..EnvConfig::default()
    };
    let mut env = CropEnv::native(task, &config).unwrap();
    env.reset(0).unwrap();
    let a = env.step(Action::Discrete(3)).unwrap();
    assert_eq!(a.obs, [30.0, 30.0, 0.0]);
    let b = env.step(Action::Discrete(0)).unwrap();
    assert_eq!(b.obs, [0.0, 30.0, 1.0]);
    let c = env.step(Action::Discrete(5)).unwrap();
    assert_eq!(c.obs, [50.0, 80.0, 2.0]);
    assert_eq!(c.info.summary.irrigation_today_mm, 50.0);
    assert_eq!(c.info.summary.irrigation_mm, 80.0);
}

/// The `auto-irrigate` baseline (the agent's actions) and the simulator's own automatic
/// irrigation of the management (DSSAT IRRIG = A) apply the same rule to the same start-of-day
/// water, so they give the same season (up to the observation's f32 rounding).
#[test]
fn auto_irrigate_baseline_is_the_simulators_automatic_irrigation() {
    // the simulation starts on the planting day: DSSAT's rule irrigates from the simulation
    // start, the agent from planting
    let field = FieldSetup {
        start_doy: FieldSetup::default().plant_doy,
        ..FieldSetup::default()
    };
    let Some(task) = task_1999_on("p-60", field) else {
        return;
    };
    let space = ActionSpace::IrrigationContinuous { max_mm: 500.0 };
    let mut env = env(&task, space);
    let mut policy = "auto-irrigate:50"
        .parse::<Baseline>()
        .unwrap()
        .policy(&task)
        .unwrap()
        .unwrap();
    let agent = run_episode(&mut env, &mut policy, 0).unwrap();
    // the same season with the management's automatic irrigation and no agent
    let (config, weather) = task.episode(0).unwrap();
    let mut config = (*config).clone();
    config.management.irrigation.automatic = Some(AutoIrrigation {
        management_depth_cm: 30.0,
        threshold_pct: 50.0,
        refill_pct: 100.0,
        end_stage: "GS000".into(),
        operation: "IR001".into(),
        amount: AutoIrrigationAmount::Refill,
        efficiency: 1.0,
    });
    let plant = config.management.plant_date;
    let mut sim = Simulation::new(Arc::new(config), weather).unwrap();
    let mut dssat_rule = Vec::new();
    while sim.status() == SeasonStatus::Running {
        let s = sim.step_with(DayManagement::default());
        if s.irrigation_mm > 0.0 {
            dssat_rule.push((plant.days_until(s.date) as i32, s.irrigation_mm));
        }
    }
    let own = sim.result();
    assert!(agent.irrigations.len() > 2, "{agent:?}");
    assert_eq!(agent.irrigations.len(), dssat_rule.len());
    for ((d1, mm1), (d2, mm2)) in agent.irrigations.iter().zip(&dssat_rule) {
        assert_eq!(d1, d2);
        assert!((mm1 - mm2).abs() < 0.01, "DAP {d1}: {mm1} vs {mm2}");
    }
    assert!((agent.irrigation_mm - own.irrigation_mm).abs() < 0.05);
    assert!(
        (agent.yield_kg_ha / own.yield_kg_ha - 1.0).abs() < 1e-4,
        "{} vs {}",
        agent.yield_kg_ha,
        own.yield_kg_ha
    );
}

#[test]
fn irrigation_raises_the_yield_of_a_dry_year() {
    let Some(dry) = task_1999("p-70") else {
        return;
    };
    let space = ActionSpace::of(ActionMode::All, false, IrrigationLevels::default());
    let mut env = env(&dry, space);
    let rainfed = run_baseline(&mut env, &dry, "farmer:150");
    let watered = run_baseline(&mut env, &dry, "farmer:150+auto-irrigate:50");
    eprintln!(
        "1999 p-70, farmer:150: rainfed {:.0} kg/ha, reward {:.1}; auto-irrigate:50 {:.0} kg/ha \
         with {:.0} mm, reward {:.1}",
        rainfed.yield_kg_ha,
        rainfed.reward,
        watered.yield_kg_ha,
        watered.irrigation_mm,
        watered.reward
    );
    assert!(watered.irrigation_mm > 50.0);
    assert!(watered.yield_kg_ha > rainfed.yield_kg_ha * 1.05);
}

/// A schedule printed by an episode (`n:DAP=KG,...+water:DAP=MM,...`) replays that episode
/// exactly: the same applications, irrigations, yield and reward.
#[test]
fn a_printed_schedule_replays_its_episode() {
    let Some(dry) = task_1999("p-70") else {
        return;
    };
    let space = ActionSpace::of(ActionMode::All, false, IrrigationLevels::default());
    let mut env = env(&dry, space);
    let original = run_baseline(&mut env, &dry, "split:40:80:6+auto-irrigate:50");
    let dated = |events: &[(i32, f64)]| -> String {
        let items: Vec<String> = events.iter().map(|(d, x)| format!("{d}={x}")).collect();
        items.join(",")
    };
    assert!(original.applications.len() == 2 && original.irrigations.len() >= 2);
    let spec = format!(
        "n:{}+water:{}",
        dated(&original.applications),
        dated(&original.irrigations)
    );
    let replay = run_baseline(&mut env, &dry, &spec);
    assert_eq!(replay.applications, original.applications, "{spec}");
    assert_eq!(replay.irrigations, original.irrigations, "{spec}");
    assert_eq!(replay.yield_kg_ha, original.yield_kg_ha, "{spec}");
    assert_eq!(replay.reward, original.reward, "{spec}");
}
