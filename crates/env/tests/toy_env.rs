//! The env machinery on the toy crop model (independent of the real simulator).

use cropcrl_env::oracle::{Oracle, OracleGrid};
use cropcrl_env::policy::SchedulePolicy;
use cropcrl_env::task::{read_task_file, FieldSetup};
use cropcrl_env::toy::ToyBackend;
use cropcrl_env::*;
use cropcrl_weather::wth::{self, ReadOptions};
use cropcrl_weather::WeatherSeries;
use rand::{Rng, SeedableRng};
use std::path::PathBuf;
use std::sync::Arc;

fn shared(rel: &str) -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/dssat/"
    ))
    .join(rel)
}

fn year(yy: u32) -> WeatherSeries {
    wth::read_file(
        &shared(&format!("Weather/IUAF{yy:02}01.WTH")),
        &ReadOptions::fill(),
    )
    .unwrap()
}

fn task_1999() -> Arc<Task> {
    Arc::new(Task::years("1999", vec![year(99)], None, FieldSetup::default()).unwrap())
}

fn toy_env(task: Arc<Task>, config: &EnvConfig) -> CropEnv<ToyBackend> {
    CropEnv::new(task, ToyBackend::default(), config).unwrap()
}

fn random_action(rng: &mut impl Rng) -> Action {
    // mostly zero, sometimes a dose, as an exploring agent would
    if rng.random_bool(0.1) {
        Action::Discrete(rng.random_range(1..21))
    } else {
        Action::Discrete(0)
    }
}

#[test]
fn sum_of_rewards_is_eq2_over_the_season() {
    let mut env = toy_env(task_1999(), &EnvConfig::default());
    let w = RewardWeights::default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let (_, info0) = env.reset(11).unwrap();
    assert_eq!(
        info0.summary.dap, -1,
        "first decision is on planting day, observing the day before"
    );
    let (mut total, mut n, mut leach) = (0.0, 0.0, 0.0);
    loop {
        let a = random_action(&mut rng);
        let s = env.step(a).unwrap();
        total += s.reward;
        n += env.action_space().kg_ha(a).unwrap();
        leach += s.info.state.tleachd;
        if s.terminated || s.truncated {
            assert!(s.terminated, "the toy season matures");
            let r = s.info.result.clone().unwrap();
            let want = w.yield_per_kg * r.yield_kg_ha - w.n_per_kg * n - w.leach_per_kg * leach;
            assert!((total - want).abs() < 1e-9, "{total} vs {want}");
            // L over the agent's days = cumulative leaching since the day before planting
            assert!((leach - (s.info.state.cleach - info0.state.cleach)).abs() < 1e-9);
            assert!((s.info.summary.n_applied_kg_ha - n).abs() < 1e-12);
            assert!(n > 0.0 && leach > 0.0 && r.yield_kg_ha > 0.0);
            break;
        }
    }
}

#[test]
fn episode_lifecycle_errors_are_errors_not_panics() {
    let mut env = toy_env(task_1999(), &EnvConfig::default());
    assert_eq!(
        env.step(Action::Discrete(0)).unwrap_err(),
        EnvError::NotReset
    );
    env.reset(1).unwrap();
    let before = env.info().unwrap();
    let e = env.step(Action::Discrete(21)).unwrap_err();
    assert!(matches!(e, EnvError::InvalidAction { .. }), "{e}");
    assert!(env.step(Action::Continuous(10.0)).is_err());
    assert_eq!(
        env.info().unwrap(),
        before,
        "a refused action changes nothing"
    );
    let mut obs = vec![0.0; 3];
    assert!(matches!(
        env.step_into(Action::Discrete(0), &mut obs),
        Err(EnvError::ObsBuffer { got: 3, .. })
    ));
    loop {
        let s = env.step(Action::Discrete(0)).unwrap();
        if s.terminated || s.truncated {
            break;
        }
    }
    assert_eq!(
        env.step(Action::Discrete(0)).unwrap_err(),
        EnvError::EpisodeOver
    );
    env.reset(2).unwrap();
    env.step(Action::Discrete(0)).unwrap();
}

#[test]
fn seasons_that_never_mature_are_truncated_at_the_limit_or_the_weather_end() {
    let task = task_1999();
    let never = ToyBackend {
        maturity_gdd: f64::INFINITY,
    };
    let limit = EnvConfig {
        max_days_after_planting: 30,
        ..EnvConfig::default()
    };
    let mut env = CropEnv::new(task.clone(), never, &limit).unwrap();
    let sum = run_episode(&mut env, &mut SchedulePolicy::new("none", vec![]), 5).unwrap();
    assert_eq!(sum.steps, 30);
    assert!(!sum.terminated);
    assert_eq!(sum.status, cropcrl_crop::SeasonStatus::Truncated);
    assert_eq!(env.info().unwrap().summary.dap, 29);
    // without the limit, the weather of 1999 ends on Dec 31 (DOY 365), planting DOY 147
    let mut env = CropEnv::new(task, never, &EnvConfig::default()).unwrap();
    let sum = run_episode(&mut env, &mut SchedulePolicy::new("none", vec![]), 5).unwrap();
    assert_eq!(sum.status, cropcrl_crop::SeasonStatus::WeatherEnded);
    assert_eq!(sum.steps, 365 - 147 + 1);
    assert!(!sum.terminated);
    assert_eq!(DEFAULT_MAX_DAYS_AFTER_PLANTING, 250);
}

#[test]
fn table1_observation_is_named_and_matches_the_state() {
    let mut env = toy_env(task_1999(), &EnvConfig::default());
    let space = env.observation_space().clone();
    assert_eq!(
        space.names()[..5],
        ["cumsumfert", "dap", "istage", "pltpop", "rain"]
    );
    env.reset(0).unwrap();
    let s = env.step(Action::Discrete(5)).unwrap();
    let st = s.info.state;
    let at = |name: &str| s.obs[space.index_of(name).unwrap()] as f64;
    assert_eq!(at("cumsumfert"), 50.0);
    assert_eq!(at("dap"), 0.0);
    assert!((at("rain") - st.rain).abs() < 1e-4);
    assert!((at("tmax") - st.tmax).abs() < 1e-4);
    assert!((at("sw1") - st.sw[0]).abs() < 1e-6);
    // a chosen subset, in the given order
    let cfg = EnvConfig {
        observation: vec!["xlai".into(), "no3_1".into(), "dap".into()],
        ..EnvConfig::default()
    };
    let mut env = toy_env(task_1999(), &cfg);
    assert_eq!(env.observation_space().names(), ["xlai", "no3_1", "dap"]);
    let (obs, info) = env.reset(0).unwrap();
    assert_eq!(
        obs,
        vec![info.state.xlai as f32, info.state.no3[0] as f32, -1.0]
    );
    let bad = EnvConfig {
        observation: vec!["yield".into()],
        ..EnvConfig::default()
    };
    assert!(matches!(
        CropEnv::new(task_1999(), ToyBackend::default(), &bad),
        Err(EnvError::UnknownField { .. })
    ));
}

#[test]
fn history_stacks_five_frames_zero_padded_and_composes_with_normalize() {
    let base = toy_env(task_1999(), &EnvConfig::default());
    let d = base.observation_space().dim();
    let mut plain = base.clone();
    let mut stacked = History::new(Normalize::new(base), 5).unwrap();
    assert_eq!(stacked.observation_space().dim(), 5 * d);
    let names = stacked.observation_space().names();
    assert_eq!(names[0], "cumsumfert@t-4");
    assert_eq!(names[4 * d], "cumsumfert");
    let scales: Vec<f32> = stacked.observation_space().fields[4 * d..]
        .iter()
        .map(|f| f.scale)
        .collect();
    let (p0, _) = plain.reset(9).unwrap();
    let (h0, _) = stacked.reset(9).unwrap();
    assert!(
        h0[..4 * d].iter().all(|v| *v == 0.0),
        "earlier frames are zeros"
    );
    let unscale =
        |frame: &[f32]| -> Vec<f32> { frame.iter().zip(&scales).map(|(v, s)| v * s).collect() };
    let close = |a: &[f32], b: &[f32]| {
        a.iter()
            .zip(b)
            .all(|(x, y)| (x - y).abs() <= 1e-4 * (1.0 + y.abs()))
    };
    assert!(close(&unscale(&h0[4 * d..]), &p0));
    let mut raw = vec![p0];
    for t in 0..7 {
        let a = Action::Discrete(if t == 0 { 8 } else { 0 });
        let p = plain.step(a).unwrap();
        let h = stacked.step(a).unwrap();
        assert_eq!(p.reward, h.reward);
        raw.push(p.obs);
        for j in 0..5 {
            let frame = &h.obs[j * d..(j + 1) * d];
            let age = 4 - j; // frame j is t-age
            match raw.len().checked_sub(1 + age) {
                Some(k) => assert!(close(&unscale(frame), &raw[k]), "frame {j} at step {t}"),
                None => assert!(frame.iter().all(|v| *v == 0.0)),
            }
        }
    }
    assert!(History::new(plain, 0).is_err());
}

#[test]
fn vector_env_equals_single_envs_across_auto_resets() {
    let base = toy_env(task_1999(), &EnvConfig::default());
    let n = 5;
    // LastEpisode keeps each finished episode's info through the auto-reset
    let mut venv = VecEnv::new(LastEpisode::new(base.clone()), n).unwrap();
    let mut singles: Vec<_> = (0..n).map(|_| base.clone()).collect();
    let mut episodes = vec![0u64; n];
    let d = venv.obs_dim();
    assert_eq!(venv.observation_space(), base.observation_space());
    assert_eq!(*venv.action_space(), ActionSpace::default());
    let obs = venv.reset(77).unwrap().to_vec();
    for (i, e) in singles.iter_mut().enumerate() {
        let (o, _) = e.reset(episode_seed(77, i, 0)).unwrap();
        assert_eq!(&obs[i * d..(i + 1) * d], &o[..]);
        episodes[i] = 1;
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let mut ended = 0;
    for _ in 0..350 {
        let actions: Vec<Action> = (0..n).map(|_| random_action(&mut rng)).collect();
        let step = venv.step(&actions).unwrap();
        let mut finished = Vec::new();
        for (i, e) in singles.iter_mut().enumerate() {
            let s = e.step(actions[i]).unwrap();
            assert_eq!(step.rewards[i], s.reward);
            assert_eq!(step.terminated[i], s.terminated);
            assert_eq!(step.truncated[i], s.truncated);
            if s.terminated || s.truncated {
                ended += 1;
                finished.push((i, s.info.clone()));
                assert_eq!(&step.final_obs[i * d..(i + 1) * d], &s.obs[..]);
                let (o, _) = e.reset(episode_seed(77, i, episodes[i])).unwrap();
                episodes[i] += 1;
                assert_eq!(&step.obs[i * d..(i + 1) * d], &o[..]);
            } else {
                assert_eq!(&step.obs[i * d..(i + 1) * d], &s.obs[..]);
            }
        }
        let returned = (
            step.obs.to_vec(),
            step.rewards.to_vec(),
            step.final_obs.to_vec(),
        );
        let flags = (step.terminated.to_vec(), step.truncated.to_vec());
        for (i, info) in finished {
            assert_eq!(venv.env(i).last(), Some(&info));
            assert_eq!(
                venv.env(i).info().unwrap().summary.steps,
                0,
                "env {i} started over"
            );
        }
        // the step's results stay readable after its borrow ends
        let last = venv.last_step();
        assert_eq!((last.obs, last.rewards), (&returned.0[..], &returned.1[..]));
        assert_eq!(last.final_obs, &returned.2[..]);
        assert_eq!(
            (last.terminated, last.truncated),
            (&flags.0[..], &flags.1[..])
        );
    }
    assert!(ended >= n, "every env went through an auto-reset ({ended})");
    assert!(matches!(
        venv.step(&[Action::Discrete(0)]),
        Err(EnvError::ActionCount { got: 1, want: 5 })
    ));
    let bad = vec![Action::Discrete(99); n];
    assert!(venv.step(&bad).is_err());
}

#[test]
fn year_lists_draw_per_seed_reproducibly_and_wgen_years_follow_the_seed() {
    let years = vec![year(82), year(83), year(99)];
    let task = Arc::new(Task::years("3y", years, None, FieldSetup::default()).unwrap());
    let draw = |seed| task.episode(seed).unwrap().1.first_date().year;
    let drawn: Vec<i32> = (0..40).map(draw).collect();
    assert_eq!(drawn, (0..40).map(draw).collect::<Vec<_>>());
    for y in [1982, 1983, 1999] {
        assert!(drawn.contains(&y), "{y} drawn in 40 seeds: {drawn:?}");
    }
    let task = Arc::new(Task::ames_wgen());
    let (_, w1) = task.episode(5).unwrap();
    let (_, w1b) = task.episode(5).unwrap();
    let (_, w2) = task.episode(6).unwrap();
    assert_eq!(w1.days(), w1b.days());
    assert_ne!(w1.days(), w2.days());
    // and the episodes on the env are the same for the same seed
    let mut env = toy_env(task.clone(), &EnvConfig::default());
    let mut other = toy_env(task, &EnvConfig::default());
    let (a, _) = env.reset(5).unwrap();
    let (b, _) = other.reset(5).unwrap();
    assert_eq!(a, b);
}

#[test]
fn scenario_shifts_the_weather_of_a_fixed_year() {
    let hot: task::Scenario = "t+2,p-50".parse().unwrap();
    let base = Task::years("b", vec![year(99)], None, FieldSetup::default()).unwrap();
    let warm = Task::years("w", vec![year(99)], Some(hot), FieldSetup::default()).unwrap();
    let (_, b) = base.episode(0).unwrap();
    let (_, w) = warm.episode(0).unwrap();
    let d = 180;
    assert!((w.days()[d].tmax_c - b.days()[d].tmax_c - 2.0).abs() < 1e-9);
    let rain = |s: &WeatherSeries| s.days().iter().map(|d| d.rain_mm).sum::<f64>();
    assert!((rain(&w) / rain(&b) - 0.5).abs() < 0.02);
}

#[test]
fn a_joint_task_draws_the_years_of_every_task_with_their_own_scenario() {
    let hot: task::Scenario = "t+3,p-50".parse().unwrap();
    let base = Arc::new(Task::years("b", vec![year(99)], None, FieldSetup::default()).unwrap());
    let warm = Task::years("w", vec![year(99)], Some(hot), FieldSetup::default()).unwrap();
    let warm = Arc::new(warm);
    let two =
        Arc::new(Task::years("2y", vec![year(82), year(83)], None, FieldSetup::default()).unwrap());
    let joint = Task::joint("joint", &[base.clone(), warm.clone(), two]).unwrap();
    let (_, b) = base.episode(0).unwrap();
    let (_, w) = warm.episode(0).unwrap();
    let d = 180;
    let mut seen = std::collections::BTreeSet::new();
    for seed in 0..60 {
        let (config, series) = joint.episode(seed).unwrap();
        assert_eq!(config.management.plant_date.year, series.first_date().year);
        let kind = match series.first_date().year {
            1999 if series.days()[d].tmax_c == b.days()[d].tmax_c => "1999",
            1999 => {
                // the warm task's own scenario, not the other 1999's
                assert_eq!(series.days()[d].tmax_c, w.days()[d].tmax_c);
                "1999 t+3,p-50"
            }
            1982 => "1982",
            1983 => "1983",
            y => panic!("year {y} is in no task"),
        };
        seen.insert(kind);
        // the same seed draws the same year
        assert_eq!(joint.episode(seed).unwrap().1.days(), series.days());
    }
    assert_eq!(seen.len(), 4, "drawn in 60 seeds: {seen:?}");
    // generated weather has no years to mix; another soil has other observation layers
    let wgen = Arc::new(Task::ames_wgen());
    let e = Task::joint("j", &[base.clone(), wgen])
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("task j:") && e.contains("WGEN"), "{e}");
    let mut field = FieldSetup::default();
    field.soil.layers.pop();
    let other = Arc::new(Task::years("thin", vec![year(99)], None, field).unwrap());
    let e = Task::joint("j", &[base, other]).unwrap_err().to_string();
    assert!(e.contains("soil profile") && e.contains("`thin`"), "{e}");
    assert!(Task::joint("j", &[]).is_err());
}

#[test]
fn task_files_resolve_and_report_errors_with_the_file() {
    let dir = std::env::temp_dir().join(format!("cropcrl-env-task-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = dir.join("tasks.toml");
    let w = shared("Weather");
    std::fs::write(
        &good,
        format!(
            "[[task]]\nname = \"1983\"\nweather = \"{0}/IUAF8301.WTH\"\nscenario = \"t+1\"\n\n\
             [[task]]\nweather_years = [\"{0}/IUAF8201.WTH\", \"{0}/IUAF8301.WTH\"]\npopulation = 4.7\n\n\
             [[task]]\nwgen = true\n",
            w.display()
        ),
    )
    .unwrap();
    let tasks = read_task_file(&good, &FieldSetup::default()).unwrap();
    assert_eq!(tasks.len(), 3);
    assert_eq!(tasks[0].name, "1983");
    assert_eq!(tasks[1].name, "task2");
    assert_eq!(tasks[1].field.population_pl_m2, 4.7);
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[[task]]\nweather = \"x.WTH\"\nwgen = true\n").unwrap();
    let e = read_task_file(&bad, &FieldSetup::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.toml") && e.contains("exactly one"), "{e}");
    std::fs::write(&bad, "[[task]]\nwether = \"x.WTH\"\n").unwrap();
    let e = read_task_file(&bad, &FieldSetup::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.toml") && e.contains("wether"), "{e}");
    std::fs::write(&bad, "[[task]]\nweather = \"missing.WTH\"\n").unwrap();
    let e = read_task_file(&bad, &FieldSetup::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.WTH"), "{e}");
    // two tasks of one name (given, or the default taskN of another) are refused
    std::fs::write(
        &bad,
        "[[task]]\nname = \"task2\"\nwgen = true\n\n[[task]]\nwgen = true\n",
    )
    .unwrap();
    let e = read_task_file(&bad, &FieldSetup::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad.toml")
            && e.contains("[[task]] number 2 is named \"task2\" like [[task]] number 1"),
        "{e}"
    );
    // FileX keys: `treatment` needs `filex`; a FileX task needs a loader that finds its inputs
    std::fs::write(&bad, "[[task]]\nwgen = true\ntreatment = 2\n").unwrap();
    let e = read_task_file(&bad, &FieldSetup::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`treatment` chooses a FileX treatment's task"),
        "{e}"
    );
    std::fs::write(&bad, "[[task]]\nfilex = \"X.MZX\"\ntreatment = 1\n").unwrap();
    let e = read_task_file(&bad, &FieldSetup::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("X.MZX: FileX tasks are read by the cropcrl"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn baselines_apply_their_doses() {
    let cont = EnvConfig {
        action: ActionSpace::continuous(),
        ..EnvConfig::default()
    };
    let mut env = toy_env(task_1999(), &cont);
    let run = |env: &mut CropEnv<ToyBackend>, spec: &str| {
        let mut p = spec
            .parse::<Baseline>()
            .unwrap()
            .policy(env.task())
            .unwrap()
            .unwrap();
        run_episode(env, &mut p, 4).unwrap()
    };
    assert!(run(&mut env, "none").applications.is_empty());
    assert_eq!(run(&mut env, "farmer").applications, vec![(0, 150.0)]);
    assert_eq!(run(&mut env, "iuaf56").applications, vec![(0, 56.0)]);
    assert_eq!(
        run(&mut env, "iuaf224").applications,
        vec![(0, 200.0), (1, 24.0)]
    );
    let split = run(&mut env, "split:40:80:6");
    assert_eq!(split.applications.len(), 2);
    assert_eq!(split.applications[0], (0, 40.0));
    // the side-dress comes the day after VSTAGE 6 is observed (toy: VSTAGE = GDD / 50)
    let mut probe = toy_env(task_1999(), &cont);
    probe.reset(4).unwrap();
    let mut first_v6_dap = None;
    while first_v6_dap.is_none() {
        let s = probe.step(Action::Continuous(0.0)).unwrap();
        if s.info.state.vstage >= 6.0 {
            first_v6_dap = Some(s.info.summary.dap);
        }
    }
    assert_eq!(split.applications[1], (first_v6_dap.unwrap() + 1, 80.0));
    assert!((split.n_applied_kg_ha - 120.0).abs() < 1e-12);
    // the split rule refuses an observation without VSTAGE
    let cfg = EnvConfig {
        observation: vec!["dap".into()],
        ..EnvConfig::default()
    };
    let mut blind = toy_env(task_1999(), &cfg);
    let mut p = "split"
        .parse::<Baseline>()
        .unwrap()
        .policy(&task_1999())
        .unwrap()
        .unwrap();
    let e = run_episode(&mut blind, &mut p, 0).unwrap_err().to_string();
    assert!(e.contains("vstage"), "{e}");
}

#[test]
fn oracle_finds_the_best_schedule_of_its_grid() {
    let task = task_1999();
    let grid = OracleGrid {
        days: vec![0, 10, 30],
        amounts_kg_ha: vec![40.0, 120.0],
        max_applications: 2,
    };
    let w = RewardWeights::default();
    let oracle = Oracle::new(task.clone(), ToyBackend::default(), w, 250, grid.clone()).unwrap();
    let found = oracle.search(8).unwrap();
    // 1 empty + 3*2 single + C(3,2)*4 double schedules
    assert_eq!(found.schedules_evaluated, 1 + 6 + 12);
    // brute force: play every schedule through the env
    let cont = EnvConfig {
        action: ActionSpace::continuous(),
        ..EnvConfig::default()
    };
    let mut env = toy_env(task, &cont);
    let mut all = vec![vec![]];
    for (i, &d1) in grid.days.iter().enumerate() {
        for &a1 in &grid.amounts_kg_ha {
            all.push(vec![(d1, a1)]);
            for &d2 in &grid.days[i + 1..] {
                for &a2 in &grid.amounts_kg_ha {
                    all.push(vec![(d1, a1), (d2, a2)]);
                }
            }
        }
    }
    let mut best = (f64::NEG_INFINITY, vec![]);
    for s in &all {
        let r = run_episode(&mut env, &mut SchedulePolicy::new("s", s.clone()), 8)
            .unwrap()
            .reward;
        if r > best.0 {
            best = (r, s.clone());
        }
    }
    assert!(
        (found.best.reward - best.0).abs() < 1e-9,
        "{found:?} vs {best:?}"
    );
    assert_eq!(found.best.schedule, best.1);
    assert_eq!(found.best_by_count.len(), 3);
    // played as a policy, it earns what it found
    let mut policy = OraclePolicy::new(oracle);
    let sum = run_episode(&mut env, &mut policy, 8).unwrap();
    assert!((sum.reward - best.0).abs() < 1e-9);
}
