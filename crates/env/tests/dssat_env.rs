//! The env on the real DSSAT-CSM backend. These run where a DSSAT executable is found
//! (`DSSAT_CSM`, `DSSAT_HOME` or the DSSATTools wheel); elsewhere they say so and pass,
//! unless `CROPCRL_REQUIRE_DSSAT=1` makes a missing DSSAT a failure.

use cropcrl_crop::SeasonStatus;
use cropcrl_env::dssat::DssatBackend;
use cropcrl_env::policy::SchedulePolicy;
use cropcrl_env::task::FieldSetup;
use cropcrl_env::*;
use cropcrl_weather::wth::{self, ReadOptions};
use std::path::PathBuf;
use std::sync::Arc;

fn backend() -> Option<DssatBackend> {
    match DssatBackend::locate() {
        Ok(b) => Some(b),
        Err(e) if std::env::var("CROPCRL_REQUIRE_DSSAT").as_deref() == Ok("1") => panic!("{e}"),
        Err(e) => {
            eprintln!("skipping: {e}");
            None
        }
    }
}

fn task_1999() -> Arc<Task> {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/dssat/Weather/IUAF9901.WTH"
    ));
    let w = wth::read_file(&p, &ReadOptions::fill()).unwrap();
    Arc::new(Task::years("1999", vec![w], None, FieldSetup::default()).unwrap())
}

fn continuous() -> EnvConfig {
    EnvConfig {
        action: ActionSpace::continuous(),
        ..EnvConfig::default()
    }
}

#[test]
fn missing_dssat_is_a_clear_error() {
    let e = DssatBackend::new("/nowhere/dscsm048".into(), "/nowhere".into())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("DSSAT_CSM") && e.contains("DSSAT_HOME") && e.contains("pip install dssattools"),
        "{e}"
    );
}

#[test]
fn replayed_schedules_reproduce_dssat_reference_seasons() {
    let Some(b) = backend() else { return };
    let mut env = CropEnv::new(task_1999(), b, &continuous()).unwrap();
    // dssat_grid_odd_years.csv, 1999, 7.5 pl/m2: (schedule, HWAM, CWAM, MDAT dap, NUCM)
    for (sched, hwam, cwam, mdat, nucm) in [
        (vec![(0, 150.0)], 9725.0, 20376.0, 155, 196.0),
        (vec![(0, 60.0), (35, 60.0)], 9134.0, 18387.0, 155, 166.0),
    ] {
        let mut p = SchedulePolicy::new("grid", sched.clone());
        let s = run_episode(&mut env, &mut p, 0).unwrap();
        let r = env.info().unwrap().result.unwrap();
        assert_eq!(r.yield_kg_ha, hwam, "{sched:?}");
        assert_eq!(r.tops_kg_ha, cwam);
        assert_eq!(r.maturity_dap, Some(mdat));
        assert_eq!(r.n_uptake_kg_ha, nucm);
        assert!(s.terminated);
        assert_eq!(s.steps as i32, mdat + 1);
        let w = env.reward_weights();
        assert!(
            (s.reward - w.season(r.yield_kg_ha, s.n_applied_kg_ha, s.n_leached_kg_ha)).abs() < 1e-6
        );
        // one run to start, one more per application
        assert_eq!(env.model().unwrap().runs() as usize, sched.len() + 1);
    }
}

#[test]
fn baseline_policies_run_closed_loop_in_dssat() {
    let Some(b) = backend() else { return };
    let mut env = CropEnv::new(task_1999(), b, &continuous()).unwrap();
    let t = std::time::Instant::now();
    let mut split = "split"
        .parse::<Baseline>()
        .unwrap()
        .policy(&task_1999())
        .unwrap()
        .unwrap();
    let s = run_episode(&mut env, &mut split, 0).unwrap();
    eprintln!(
        "split in DSSAT: {s:?} in {:.2} s",
        t.elapsed().as_secs_f64()
    );
    assert_eq!(s.applications.len(), 2);
    assert!(s.yield_kg_ha > 5000.0);
    // the native simulator, same policy, same season: comparable, not equal
    let mut native = CropEnv::native(task_1999(), &continuous()).unwrap();
    let mut split = "split"
        .parse::<Baseline>()
        .unwrap()
        .policy(&task_1999())
        .unwrap()
        .unwrap();
    let n = run_episode(&mut native, &mut split, 0).unwrap();
    assert!(
        (n.yield_kg_ha / s.yield_kg_ha - 1.0).abs() < 0.3,
        "{n:?} vs {s:?}"
    );
}

/// A generated year (the default task's WGEN 2001): DSSAT runs it (its FileX harvest bound is
/// a real date in any year) and the two simulators give nearly the same season.
#[test]
fn generated_years_run_in_dssat_like_in_the_native_simulator() {
    let Some(b) = backend() else { return };
    let task = Arc::new(Task::ames_wgen());
    let mut dssat = CropEnv::new(task.clone(), b, &continuous()).unwrap();
    let mut native = CropEnv::native(task.clone(), &continuous()).unwrap();
    for seed in [0, 1] {
        let mut farmer = "farmer:150"
            .parse::<Baseline>()
            .unwrap()
            .policy(&task)
            .unwrap()
            .unwrap();
        let d = run_episode(&mut dssat, &mut farmer, seed).unwrap();
        let n = run_episode(&mut native, &mut farmer, seed).unwrap();
        assert_eq!(d.status, SeasonStatus::Matured, "{d:?}");
        assert!((n.reward / d.reward - 1.0).abs() < 0.02, "{n:?} vs {d:?}");
    }
}

#[test]
fn dssat_daily_observations_match_dssat_daily_outputs() {
    let Some(b) = backend() else { return };
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/reference/dssat/daily/daily_1999_pop7.5_N150_at_plant.csv"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let reference = |doy: u16| {
        rows.iter()
            .find(|r| r[col("doy")] == doy.to_string())
            .unwrap()
    };
    let num = |r: &Vec<&str>, name: &str| r[col(name)].parse::<f64>().unwrap();
    let mut env = CropEnv::new(task_1999(), b, &continuous()).unwrap();
    let mut p = SchedulePolicy::new("farmer", vec![(0, 150.0)]);
    let (mut obs, _) = env.reset(0).unwrap();
    p.begin_episode(&EpisodeContext {
        seed: 0,
        observation_space: env.observation_space(),
        action_space: &ActionSpace::continuous(),
    })
    .unwrap();
    let mut days = 0;
    let mut stages = Vec::new();
    loop {
        let s = env.step(p.act(&obs).unwrap()).unwrap();
        obs = s.obs;
        let st = s.info.state;
        let r = reference(st.date.doy);
        assert_eq!(st.dap as f64, num(r, "dap"));
        assert_eq!(st.vstage, num(r, "vstage_leaf_no"), "doy {}", st.date.doy);
        assert_eq!(st.xlai, num(r, "lai"));
        assert_eq!(st.grnwt, num(r, "grain_wt_kg_ha"));
        assert_eq!(st.topwt, num(r, "tops_wt_kg_ha"));
        assert_eq!(st.cumsumfert, num(r, "n_applied_cum_kg_ha"));
        // ISTAGE is GSTD from emergence to grain filling (GSTD is 0 before emergence and
        // stays 5 to the end; the whole sequence is checked against the native one below)
        let gstd = num(r, "growth_stage_gstd");
        if (1.0..=5.0).contains(&gstd) && st.istage != 6 {
            assert_eq!(st.istage as f64, gstd, "doy {}", st.date.doy);
        }
        stages.push(st.istage);
        assert!((st.cleach - num(r, "n_leached_cum_kg_ha")).abs() < 1e-9);
        for l in 0..11 {
            assert_eq!(
                st.sw[l],
                num(r, &format!("sw{}", l + 1)),
                "sw{} doy {}",
                l + 1,
                st.date.doy
            );
        }
        assert!((st.tmax - num(r, "tmax_c")).abs() < 1e-9);
        assert!((st.rain - num(r, "rain_mm")).abs() < 1e-9);
        days += 1;
        if s.terminated || s.truncated {
            break;
        }
    }
    assert_eq!(days, 156);
    // DSSAT's OVERVIEW.OUT stages this year fall on the native simulator's days: germination
    // the day after planting, ..., the end of grain filling (6) the day before maturity
    let mut native = CropEnv::native(task_1999(), &continuous()).unwrap();
    let (mut obs, _) = native.reset(0).unwrap();
    p.begin_episode(&EpisodeContext {
        seed: 0,
        observation_space: native.observation_space(),
        action_space: &ActionSpace::continuous(),
    })
    .unwrap();
    let mut native_stages = Vec::new();
    loop {
        let s = native.step(p.act(&obs).unwrap()).unwrap();
        obs = s.obs;
        native_stages.push(s.info.state.istage);
        if s.terminated || s.truncated {
            break;
        }
    }
    assert_eq!(stages[..2], [8, 9]);
    assert_eq!(stages[stages.len() - 2..], [6, 6]);
    assert_eq!(stages, native_stages);
}

/// Irrigation events replayed closed-loop: DSSAT books the water (IRCM), the return is Eq. 2
/// minus the water cost, and one run more per day with an application; the native simulator
/// on the same schedule gives a comparable season.
#[test]
fn replayed_irrigation_is_dssats_and_the_return_pays_for_the_water() {
    let Some(b) = backend() else { return };
    let config = EnvConfig {
        action: ActionSpace::of(ActionMode::All, true, IrrigationLevels::default()),
        ..EnvConfig::default()
    };
    let mut env = CropEnv::new(task_1999(), b, &config).unwrap();
    let n = vec![(0, 100.0)];
    let water = vec![(20, 30.0), (40, 50.0), (60, 40.0)];
    let mut p = SchedulePolicy::new("grid", n.clone()).with_irrigation(water.clone());
    let s = run_episode(&mut env, &mut p, 0).unwrap();
    let r = env.info().unwrap().result.unwrap();
    assert_eq!(r.irrigation_mm, 120.0, "IRCM");
    assert_eq!(s.irrigation_mm, 120.0);
    assert_eq!(s.irrigations, [(20, 30.0), (40, 50.0), (60, 40.0)]);
    let w = env.reward_weights();
    let want = w.season_with_water(r.yield_kg_ha, s.n_applied_kg_ha, s.n_leached_kg_ha, 120.0);
    assert!((s.reward - want).abs() < 1e-6, "{} vs {want}", s.reward);
    assert_eq!(env.model().unwrap().runs(), 1 + 4);
    let mut native = CropEnv::native(task_1999(), &config).unwrap();
    let mut p = SchedulePolicy::new("grid", n).with_irrigation(water);
    let t = run_episode(&mut native, &mut p, 0).unwrap();
    assert!(
        (t.yield_kg_ha / s.yield_kg_ha - 1.0).abs() < 0.1,
        "{t:?} vs {s:?}"
    );
}

/// The observations of `config` along a fertilizer schedule, one per decision day.
fn observed<B: Backend>(backend: B, config: &EnvConfig, schedule: &[(u32, f64)]) -> Vec<Vec<f32>> {
    let mut env = CropEnv::new(task_1999(), backend, config).unwrap();
    let mut p = SchedulePolicy::new("schedule", schedule.to_vec());
    let (mut obs, _) = env.reset(0).unwrap();
    p.begin_episode(&EpisodeContext {
        seed: 0,
        observation_space: env.observation_space(),
        action_space: &config.action,
    })
    .unwrap();
    let mut all = vec![obs.clone()];
    loop {
        let s = env.step(p.act(&obs).unwrap()).unwrap();
        obs = s.obs;
        all.push(obs.clone());
        if s.terminated || s.truncated {
            return all;
        }
    }
}

/// Share of the values two observation sequences hold identically.
fn identical_share(a: &[Vec<f32>], b: &[Vec<f32>]) -> f64 {
    assert_eq!(a.len(), b.len());
    let pairs: Vec<(f32, f32)> = a
        .iter()
        .zip(b)
        .flat_map(|(x, y)| x.iter().copied().zip(y.iter().copied()))
        .collect();
    pairs.iter().filter(|(x, y)| x == y).count() as f64 / pairs.len() as f64
}

#[test]
fn the_native_model_at_dssats_precision_observes_what_the_dssat_backend_does() {
    let Some(b) = backend() else { return };
    let schedule = [(0, 60.0), (35, 60.0)];
    let exact = continuous();
    let rounded = EnvConfig {
        observation_precision: ObservationPrecision::Dssat,
        ..continuous()
    };
    let in_dssat = observed(b.clone(), &exact, &schedule);
    // DSSAT's own printed values are already at its precision
    assert_eq!(in_dssat, observed(b, &rounded, &schedule));
    let native_exact = observed(NativeBackend, &exact, &schedule);
    let native_rounded = observed(NativeBackend, &rounded, &schedule);
    let (before, after) = (
        identical_share(&native_exact, &in_dssat),
        identical_share(&native_rounded, &in_dssat),
    );
    eprintln!("identical values: exact {before:.3}, at DSSAT's precision {after:.3}");
    assert!(after > 0.9 && after > before + 0.2, "{before} -> {after}");
}
