//! The summary info (`Env::summary`, what the Python envs report every step without building
//! the daily state) is the full info's summary, and agrees with the daily state it leaves out;
//! a vector env reads it of each env as it steps that env.

use cropcrl_crop::SeasonStatus;
use cropcrl_env::*;
use std::sync::Arc;

fn env(action: ActionSpace, max_days_after_planting: u32) -> CropEnv {
    let config = EnvConfig {
        action,
        max_days_after_planting,
        ..EnvConfig::default()
    };
    CropEnv::native(Arc::new(Task::ames_wgen()), &config).unwrap()
}

/// Checks the summary against the full info; returns the info.
fn checked(env: &impl Env) -> Info {
    let info = env.info().unwrap();
    let summary = env.summary().unwrap();
    assert_eq!(summary, info.summary);
    assert_eq!(summary.dap, info.state.dap);
    assert_eq!(summary.istage, info.state.istage);
    match &info.result {
        Some(result) => assert_eq!(summary.yield_kg_ha, result.yield_kg_ha),
        None => assert_eq!(summary.yield_kg_ha, info.state.grnwt),
    }
    if summary.steps > 0 {
        assert_eq!(summary.leached_today_kg_ha, info.state.tleachd);
    } else {
        assert_eq!(summary.leached_today_kg_ha, 0.0);
    }
    info
}

/// Runs episode `seed` with action `pattern(step)`, checking every step; the last info.
fn episode(env: &mut impl Env, seed: u64, pattern: impl Fn(u32) -> Action) -> Info {
    env.reset(seed).unwrap();
    checked(env);
    for step in 0.. {
        let core = env.step(pattern(step)).unwrap();
        let info = checked(env);
        assert_eq!(info, core.info);
        if core.terminated || core.truncated {
            return info;
        }
    }
    unreachable!()
}

#[test]
fn summary_is_the_full_infos_every_step_to_maturity() {
    let mut env = env(ActionSpace::default(), DEFAULT_MAX_DAYS_AFTER_PLANTING);
    let dose = |step| Action::Discrete(if step % 20 == 3 { 6 } else { 0 });
    let last = episode(&mut env, 3, dose);
    assert_eq!(last.summary.status, SeasonStatus::Matured);
    assert!(
        last.summary.yield_kg_ha > 0.0
            && last.summary.n_applied_kg_ha == 60.0 * last.summary.steps.div_ceil(20) as f64
    );
}

#[test]
fn summary_of_a_season_cut_by_the_day_limit_says_truncated() {
    let mut env = env(ActionSpace::default(), 30);
    let last = episode(&mut env, 5, |_| Action::Discrete(1));
    assert_eq!(
        (last.summary.status, last.summary.steps),
        (SeasonStatus::Truncated, 30)
    );
    assert_eq!(env.summary().unwrap().status, SeasonStatus::Truncated);
}

#[test]
fn summary_with_irrigation_carries_the_water_and_the_wrappers_pass_it_on() {
    let space = ActionSpace::of(ActionMode::All, false, IrrigationLevels::default());
    let mut wrapped = LastEpisode::new(History::new(Normalize::new(env(space, 250)), 3).unwrap());
    // k = n_index * levels + irrigation_index: 20 kg N/ha and the second water level
    let last = episode(&mut wrapped, 8, |step| {
        Action::Discrete(if step % 10 == 0 { 2 * 6 + 1 } else { 0 })
    });
    assert!(
        last.summary.irrigation_mm > 0.0
            && last.summary.irrigation_mm == 10.0 * last.summary.steps.div_ceil(10) as f64
    );
    assert_eq!(wrapped.last().unwrap(), &last);
}

#[test]
fn summary_before_reset_is_refused_as_the_info_is() {
    let env = env(ActionSpace::default(), 250);
    assert!(matches!(env.summary(), Err(EnvError::NotReset)));
    assert!(matches!(env.info(), Err(EnvError::NotReset)));
}

#[test]
fn vector_env_reads_each_env_after_its_step_and_autoreset() {
    let n = 3;
    let mut venv = VecEnv::new(LastEpisode::new(env(ActionSpace::default(), 7)), n).unwrap();
    venv.reset(5).unwrap();
    let mut read = vec![None; n];
    let summary = |e: &LastEpisode<CropEnv>| e.summary().map(Some);
    for step in 1..=10 {
        let actions = vec![Action::Discrete(1); n];
        let s = venv.step_reading(&actions, &mut read, summary).unwrap();
        let ended: Vec<bool> = s.truncated.to_vec();
        for (i, got) in read.iter().enumerate() {
            let now = venv.env(i).summary().unwrap();
            assert_eq!(*got, Some(now), "env {i} at step {step}");
            // seasons cut at 7 days start over in the same step
            assert_eq!((now.steps, ended[i]), (step % 7, step == 7));
            assert_eq!(now.seed, episode_seed(5, i, (step / 7).into()));
        }
    }
    let err = venv
        .step_reading(&[Action::Discrete(0); 3], &mut read[..2], summary)
        .err()
        .unwrap();
    assert_eq!(
        err.to_string(),
        EnvError::Config {
            name: "out".into(),
            message: "2 slots for 3 envs".into()
        }
        .to_string()
    );
}
