//! The env on the native CERES-Maize simulator (the shared DSSAT weather files).

use cropcrl_env::policy::SchedulePolicy;
use cropcrl_env::task::FieldSetup;
use cropcrl_env::*;
use cropcrl_weather::wth::{self, ReadOptions};
use cropcrl_weather::WeatherSeries;
use rand::{Rng, SeedableRng};
use std::path::PathBuf;
use std::sync::Arc;

fn year(yy: u32) -> WeatherSeries {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/dssat/Weather"
    ))
    .join(format!("IUAF{yy:02}01.WTH"));
    // the shared files have deliberate defects (-99, gaps): repaired explicitly
    wth::read_file(&p, &ReadOptions::fill()).unwrap()
}

fn task(yy: u32, field: FieldSetup) -> Arc<Task> {
    Arc::new(Task::years(&format!("19{yy}"), vec![year(yy)], None, field).unwrap())
}

#[test]
fn native_reward_sums_to_eq2_and_episode_runs_planting_to_maturity() {
    let mut env = CropEnv::native(task(99, FieldSetup::default()), &EnvConfig::default()).unwrap();
    let w = RewardWeights::default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let (obs, info0) = env.reset(0).unwrap();
    assert_eq!(obs.len(), 9 + info0.state.nlayr as usize);
    assert_eq!(info0.summary.dap, -1);
    assert_eq!(info0.state.date.doy, 146);
    let (mut total, mut n, mut leach) = (0.0, 0.0, 0.0);
    let mut first = None;
    loop {
        let a = if rng.random_bool(0.05) {
            Action::Discrete(rng.random_range(1..21))
        } else {
            Action::Discrete(0)
        };
        let s = env.step(a).unwrap();
        first.get_or_insert(s.info.state.date);
        total += s.reward;
        n += env.action_space().kg_ha(a).unwrap();
        leach += s.info.summary.leached_today_kg_ha;
        if s.terminated || s.truncated {
            assert!(s.terminated && !s.truncated, "1999 matures");
            let r = s.info.result.unwrap();
            assert_eq!(r.status, cropcrl_crop::SeasonStatus::Matured);
            let want = w.season(r.yield_kg_ha, n, leach);
            assert!((total - want).abs() < 1e-6, "{total} vs {want}");
            assert!(
                (leach - (s.info.state.cleach - info0.state.cleach)).abs() < 1e-9,
                "daily L sums to the simulator's cumulative leaching"
            );
            assert!(
                (r.n_applied_kg_ha - n).abs() < 1e-9,
                "{} vs {n}",
                r.n_applied_kg_ha
            );
            assert_eq!(Some(s.info.summary.dap), r.maturity_dap);
            assert!(r.yield_kg_ha > 1000.0, "{}", r.yield_kg_ha);
            break;
        }
    }
    assert_eq!(
        first.unwrap().doy,
        147,
        "the first action falls on the planting day"
    );
}

#[test]
fn native_truncation_limit_and_unripe_late_season() {
    let cfg = EnvConfig {
        max_days_after_planting: 40,
        ..EnvConfig::default()
    };
    let mut env = CropEnv::native(task(99, FieldSetup::default()), &cfg).unwrap();
    let s = run_episode(&mut env, &mut SchedulePolicy::new("none", vec![]), 0).unwrap();
    assert_eq!((s.steps, s.terminated), (40, false));
    assert_eq!(s.status, cropcrl_crop::SeasonStatus::Truncated);
    // planted in late August: no maturity before the weather ends or cold kills the crop
    let late = FieldSetup {
        plant_doy: 240,
        ..FieldSetup::default()
    };
    let mut env = CropEnv::native(task(99, late), &EnvConfig::default()).unwrap();
    let s = run_episode(&mut env, &mut SchedulePolicy::new("none", vec![]), 0).unwrap();
    assert_ne!(s.status, cropcrl_crop::SeasonStatus::Matured, "{s:?}");
    assert!(s.steps <= 365 - 240 + 1);
}

#[test]
fn native_vector_env_equals_single_envs() {
    let base = CropEnv::native(task(83, FieldSetup::default()), &EnvConfig::default()).unwrap();
    let n = 3;
    let mut venv = VecEnv::new(base.clone(), n).unwrap();
    let mut singles: Vec<_> = (0..n).map(|_| base.clone()).collect();
    let d = venv.obs_dim();
    venv.reset(5).unwrap();
    for (i, e) in singles.iter_mut().enumerate() {
        e.reset(episode_seed(5, i, 0)).unwrap();
    }
    for t in 0..200 {
        let actions: Vec<Action> = (0..n)
            .map(|i| Action::Discrete(if t == 10 * i { 12 } else { 0 }))
            .collect();
        let step = venv.step(&actions).unwrap();
        for (i, e) in singles.iter_mut().enumerate() {
            let s = e.step(actions[i]).unwrap();
            assert_eq!(step.rewards[i], s.reward);
            let got = if s.terminated || s.truncated {
                e.reset(episode_seed(5, i, 1)).unwrap();
                &step.final_obs[i * d..(i + 1) * d]
            } else {
                &step.obs[i * d..(i + 1) * d]
            };
            assert_eq!(got, &s.obs[..]);
        }
    }
}

#[test]
fn native_baselines_rank_sensibly_in_1999() {
    let t = task(99, FieldSetup::default());
    let cont = EnvConfig {
        action: ActionSpace::continuous(),
        ..EnvConfig::default()
    };
    let mut env = CropEnv::native(t.clone(), &cont).unwrap();
    let mut run = |spec: &str| {
        let mut p = spec
            .parse::<Baseline>()
            .unwrap()
            .policy(&t)
            .unwrap()
            .unwrap();
        run_episode(&mut env, &mut p, 0).unwrap()
    };
    let none = run("none");
    let n56 = run("iuaf56");
    let n224 = run("iuaf224");
    assert!(n56.yield_kg_ha > none.yield_kg_ha);
    assert!(n224.yield_kg_ha > n56.yield_kg_ha, "{n224:?} {n56:?}");
    assert!(n224.n_leached_kg_ha >= none.n_leached_kg_ha);
    assert_eq!(n224.applications, vec![(0, 200.0), (1, 24.0)]);
}
