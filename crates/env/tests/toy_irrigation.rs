//! The irrigation and `all` action modes, their reward, baselines and oracle, on the toy crop
//! model (whose soil-water bucket responds to irrigation).

use cropcrl_crop::soil_layers::SoilLayers;
use cropcrl_env::oracle::{IrrigationGrid, Oracle, OracleGrid};
use cropcrl_env::policy::SchedulePolicy;
use cropcrl_env::task::FieldSetup;
use cropcrl_env::toy::ToyBackend;
use cropcrl_env::*;
use cropcrl_weather::wth::{self, ReadOptions};
use rand::{Rng, SeedableRng};
use std::path::PathBuf;
use std::sync::Arc;

/// 1999 at Ames with a rain scenario (`none`: as it was); `None` without ../shared.
fn task_1999(scenario: &str) -> Option<Arc<Task>> {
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
        Task::years("1999", vec![w], scenario, FieldSetup::default()).unwrap(),
    ))
}

fn config(action: ActionSpace) -> EnvConfig {
    EnvConfig {
        action,
        ..EnvConfig::default()
    }
}

fn toy(task: &Arc<Task>, action: ActionSpace) -> CropEnv<ToyBackend> {
    CropEnv::new(task.clone(), ToyBackend::default(), &config(action)).unwrap()
}

fn run(env: &mut CropEnv<ToyBackend>, spec: &str, seed: u64) -> EpisodeSummary {
    let mut p = spec
        .parse::<Baseline>()
        .unwrap()
        .policy(env.task())
        .unwrap()
        .unwrap();
    run_episode(env, &mut p, seed).unwrap()
}

#[test]
fn return_is_eq2_minus_the_water_cost_in_every_mode() {
    let Some(task) = task_1999("p-30") else {
        return;
    };
    let w = RewardWeights::default();
    let levels = IrrigationLevels::default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    for mode in [
        ActionMode::Fertilization,
        ActionMode::Irrigation,
        ActionMode::All,
    ] {
        for continuous in [false, true] {
            let space = ActionSpace::of(mode, continuous, levels);
            let mut env = toy(&task, space);
            let (_, info0) = env.reset(1).unwrap();
            let (mut total, mut n, mut mm, mut leach) = (0.0, 0.0, 0.0, 0.0);
            loop {
                let action = match (space.discrete_n(), rng.random_bool(0.15)) {
                    (_, false) => space.largest_within_day(DayManagement::default()).0,
                    (Some(k), true) => Action::Discrete(rng.random_range(0..k)),
                    (None, true) => {
                        let (kg, water) =
                            (rng.random_range(0.0..200.0), rng.random_range(0.0..50.0));
                        match mode {
                            ActionMode::Fertilization => Action::Continuous(kg),
                            ActionMode::Irrigation => Action::Continuous(water),
                            ActionMode::All => Action::Joint([kg, water]),
                        }
                    }
                };
                let day = space.day(action).unwrap();
                let s = env.step(action).unwrap();
                total += s.reward;
                n += day.n_kg_ha;
                mm += day.irrigation_mm;
                leach += s.info.summary.leached_today_kg_ha;
                assert_eq!(s.info.summary.irrigation_today_mm, day.irrigation_mm);
                if s.terminated || s.truncated {
                    let r = s.info.result.unwrap();
                    let want = w.season_with_water(r.yield_kg_ha, n, leach, mm);
                    assert!((total - want).abs() < 1e-9, "{mode:?}: {total} vs {want}");
                    assert!((s.info.summary.irrigation_mm - mm).abs() < 1e-9);
                    assert!((leach - (s.info.state.cleach - info0.state.cleach)).abs() < 1e-9);
                    match mode {
                        ActionMode::Fertilization => assert!(n > 0.0 && mm == 0.0),
                        ActionMode::Irrigation => assert!(n == 0.0 && mm > 0.0),
                        ActionMode::All => assert!(n > 0.0 && mm > 0.0),
                    }
                    break;
                }
            }
        }
    }
}

#[test]
fn irrigation_relieves_the_toy_crops_drought_and_costs_w4_per_mm() {
    let Some(dry) = task_1999("p-80") else {
        return;
    };
    let space = ActionSpace::of(ActionMode::All, false, IrrigationLevels::default());
    let mut env = toy(&dry, space);
    let rainfed = run(&mut env, "farmer:150", 2);
    let watered = run(&mut env, "farmer:150+auto-irrigate:50", 2);
    let flooded = run(&mut env, "farmer:150+irrigate:20@4", 2);
    assert!(rainfed.irrigations.is_empty() && rainfed.irrigation_mm == 0.0);
    assert_eq!(&flooded.irrigations[..2], [(0, 20.0), (4, 20.0)]);
    for s in [&watered, &flooded] {
        let sum: f64 = s.irrigations.iter().map(|i| i.1).sum();
        assert!((s.irrigation_mm - sum).abs() < 1e-9, "{s:?}");
    }
    // water when the soil is dry: more grain; water beyond the crop's use drains and leaches
    assert!(
        watered.yield_kg_ha > 1.2 * rainfed.yield_kg_ha,
        "{} vs {}",
        watered.yield_kg_ha,
        rainfed.yield_kg_ha
    );
    assert!(watered.reward > rainfed.reward);
    assert!(flooded.n_leached_kg_ha > 10.0 * watered.n_leached_kg_ha.max(1.0));
    // the same N and more grain, less the water's cost
    let w = RewardWeights::default();
    let gain = w.harvest(watered.yield_kg_ha - rainfed.yield_kg_ha)
        - w.leach_per_kg * (watered.n_leached_kg_ha - rainfed.n_leached_kg_ha)
        - w.water_per_mm * watered.irrigation_mm;
    assert!((watered.reward - rainfed.reward - gain).abs() < 1e-9);
}

#[test]
fn auto_irrigation_refills_the_top_30_cm_at_the_threshold_as_dssat_does() {
    let Some(dry) = task_1999("p-60") else {
        return;
    };
    // one action can refill any deficit, so each day's water is that day's decision
    let space = ActionSpace::IrrigationContinuous { max_mm: 500.0 };
    let mut env = toy(&dry, space);
    let soil = SoilLayers::from_profile(&dry.field.soil).unwrap();
    let mut policy = "auto-irrigate:50"
        .parse::<Baseline>()
        .unwrap()
        .policy(&dry)
        .unwrap()
        .unwrap();
    let (mut obs, info) = env.reset(0).unwrap();
    policy
        .begin_episode(&EpisodeContext {
            seed: 0,
            observation_space: env.observation_space(),
            action_space: &space,
        })
        .unwrap();
    let mut state = info.state;
    let (mut fired, mut quiet) = (0, 0);
    loop {
        // DSSAT SWDEFICIT on the state the decision sees: top 30 cm, refill to DUL
        let (mut cap, mut water) = (0.0, 0.0);
        for l in 0..soil.n {
            let dz = (soil.bottom_cm[l].min(30.0) - soil.top_cm[l]).max(0.0);
            cap += (soil.dul[l] - soil.ll[l]) * dz;
            water += (state.sw[l] - soil.ll[l]) * dz;
        }
        let action = policy.act(&obs).unwrap();
        let mm = space.day(action).unwrap().irrigation_mm;
        if water / cap <= 0.5 {
            // f32 observations: within a hundredth of a mm of DSSAT's amount
            assert!((mm - ((cap - water) * 10.0 + 5.0)).abs() < 0.01, "{mm}");
            fired += 1;
        } else {
            assert_eq!(mm, 0.0);
            quiet += 1;
        }
        let s = env.step(action).unwrap();
        (obs, state) = (s.obs, s.info.state);
        if s.terminated || s.truncated {
            break;
        }
    }
    assert!(
        fired > 2 && quiet > fired,
        "{fired} irrigations, {quiet} dry days"
    );
    // the rule reads the soil water it is given: without it, a clear refusal
    let blind = EnvConfig {
        observation: vec!["dap".into()],
        ..config(space)
    };
    let mut env = CropEnv::new(dry.clone(), ToyBackend::default(), &blind).unwrap();
    let mut p = "auto-irrigate:50"
        .parse::<Baseline>()
        .unwrap()
        .policy(&dry)
        .unwrap()
        .unwrap();
    let e = run_episode(&mut env, &mut p, 0).unwrap_err().to_string();
    assert!(e.contains("`sw1`") && e.contains("top 30 cm"), "{e}");
}

#[test]
fn baselines_refuse_what_the_action_mode_cannot_give() {
    let Some(task) = task_1999("none") else {
        return;
    };
    let levels = IrrigationLevels::default();
    let mut irrigation_only = toy(
        &task,
        ActionSpace::of(ActionMode::Irrigation, false, levels),
    );
    let mut p = "farmer"
        .parse::<Baseline>()
        .unwrap()
        .policy(&task)
        .unwrap()
        .unwrap();
    let e = run_episode(&mut irrigation_only, &mut p, 0).unwrap_err();
    assert!(e.to_string().contains("applies N"), "{e}");
    let s = run(&mut irrigation_only, "irrigate:30@10", 0);
    assert!(s.applications.is_empty() && s.irrigations[0] == (0, 30.0));
    let mut fertilization = toy(&task, ActionSpace::default());
    let mut p = "irrigate:30@10"
        .parse::<Baseline>()
        .unwrap()
        .policy(&task)
        .unwrap()
        .unwrap();
    let e = run_episode(&mut fertilization, &mut p, 0).unwrap_err();
    assert!(e.to_string().contains("irrigates"), "{e}");
}

/// A return with its N and water schedules.
type Best = (f64, Vec<(u32, f64)>, Vec<(u32, f64)>);

/// The best joint schedule of the grids by brute force (every N schedule with every water
/// schedule, played through the env), and the number played.
fn brute_force(
    env: &mut CropEnv<ToyBackend>,
    n_grid: &OracleGrid,
    water_grid: &IrrigationGrid,
    seed: u64,
) -> (Best, usize) {
    let mut n_schedules = vec![vec![]];
    for &d in &n_grid.days {
        for &a in &n_grid.amounts_kg_ha {
            n_schedules.push(vec![(d, a)]);
        }
    }
    let options: Vec<f64> = std::iter::once(0.0)
        .chain(water_grid.amounts_mm.iter().copied())
        .collect();
    let mut best = (f64::NEG_INFINITY, vec![], vec![]);
    let mut played = 0;
    for n in &n_schedules {
        for code in 0..options.len().pow(water_grid.days.len() as u32) {
            let mut c = code;
            let mut water = vec![];
            for &d in &water_grid.days {
                let mm = options[c % options.len()];
                c /= options.len();
                if mm > 0.0 {
                    water.push((d, mm));
                }
            }
            let mut p = SchedulePolicy::new("s", n.clone()).with_irrigation(water.clone());
            let r = run_episode(env, &mut p, seed).unwrap().reward;
            played += 1;
            if r > best.0 {
                best = (r, n.clone(), water);
            }
        }
    }
    (best, played)
}

#[test]
fn joint_oracle_reaches_the_brute_force_optimum_of_a_small_grid() {
    let n_grid = OracleGrid {
        days: vec![0, 30],
        amounts_kg_ha: vec![60.0, 120.0],
        max_applications: 1,
    };
    let water_grid = IrrigationGrid {
        days: vec![10, 30, 50, 70],
        amounts_mm: vec![25.0, 50.0],
        rounds: 3,
    };
    let space = ActionSpace::AllContinuous {
        max_kg_ha: 200.0,
        max_mm: 50.0,
    };
    let w = RewardWeights::default();
    for scenario in ["p-60", "p-30", "p-80,t+2"] {
        let Some(dry) = task_1999(scenario) else {
            return;
        };
        let oracle = Oracle::new(dry.clone(), ToyBackend::default(), w, 250, n_grid.clone())
            .unwrap()
            .with_irrigation(water_grid.clone(), true)
            .unwrap();
        let found = oracle.search(5).unwrap();
        let mut env = toy(&dry, space);
        let (best, played) = brute_force(&mut env, &n_grid, &water_grid, 5);
        assert_eq!(played, 5 * 81);
        let gap = (best.0 - found.best.reward) / best.0.abs();
        eprintln!(
            "{scenario}: joint oracle {:.3} ({} schedules) vs brute force {:.3} ({played}): gap {:.4} %",
            found.best.reward,
            found.schedules_evaluated,
            best.0,
            100.0 * gap
        );
        assert!(
            found.best.reward <= best.0 + 1e-9,
            "nothing beats the brute force"
        );
        assert!(gap < 1e-9, "{scenario}: {found:?} vs {best:?}");
        assert!(found.schedules_evaluated < played);
        assert!(!found.best.irrigation.is_empty(), "{scenario} is irrigated");
        // played as a policy, it earns what it found
        let mut policy = OraclePolicy::new(oracle);
        let s = run_episode(&mut env, &mut policy, 5).unwrap();
        assert!((s.reward - found.best.reward).abs() < 1e-9);
        let mm: f64 = found.best.irrigation.iter().map(|x| x.1).sum();
        assert_eq!(s.irrigation_mm, mm);
    }
}
