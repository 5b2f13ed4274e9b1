//! The environment, in the Gymnasium shape: `reset(seed) -> (obs, info)`,
//! `step(action) -> (obs, reward, terminated, truncated, info)`.
//!
//! One episode is one season. `reset` builds the season of the task for that seed and
//! simulates the pre-plant days (simulation start, DOY 115 by default, to the day before
//! planting) without agent decisions, as gym-DSSAT does; the agent then acts once a day from
//! the planting day on (its first action is applied on the planting day). The observation
//! given with each decision is the state at the end of the previous day.
//!
//! The episode ends:
//! - **terminated** at physiological maturity, or when cold kills the crop (the crop is
//!   harvested as it is);
//! - **truncated** when the season has not matured after `max_days_after_planting` agent
//!   days (default [`DEFAULT_MAX_DAYS_AFTER_PLANTING`]), when the weather series ends, or when
//!   the simulator hits its own day limit.
//!
//! In every case the last step carries the harvest part of Eq. 2, `w1*Y`, with `Y` the grain
//! yield of the simulator's season summary at that day, so that the return of an episode is
//! always `w1*Y - w2*sum(N) - w3*sum(L) - w4*sum(I)` over the agent's days (`I`: the agent's
//! irrigation, mm; none in the fertilization mode, where it is Eq. 2).

use crate::action::{Action, ActionSpace};
use crate::error::EnvError;
use crate::model::{Backend, CropModel, NativeBackend};
use crate::observation::{self, ObsField, ObservationPrecision, ObservationSpace};
use crate::reward::RewardWeights;
use crate::task::Task;
use cropcrl_crop::{DailyState, SeasonResult, SeasonStatus, SimConfig};
use cropcrl_weather::WeatherSeries;
use std::sync::Arc;

/// Agent days after which a season that has not matured is truncated.
pub const DEFAULT_MAX_DAYS_AFTER_PLANTING: u32 = 250;

/// The information returned with every observation (like Gymnasium's `info` dict).
#[derive(Debug, Clone, PartialEq)]
pub struct Info {
    /// The summary fields, what an agent's info carries every step.
    pub summary: InfoSummary,
    /// Full simulator state at the end of the last simulated day.
    pub state: DailyState,
    /// The season summary, once the episode is over.
    pub result: Option<SeasonResult>,
}

/// The summary fields of [`Info`], without the daily state and the season summary.
/// [`Env::summary`] gives it without building the state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InfoSummary {
    pub status: SeasonStatus,
    /// Agent decisions taken so far in this episode.
    pub steps: u32,
    /// N applied by the last action, kg N/ha.
    pub n_today_kg_ha: f64,
    /// N applied by the agent this episode, kg N/ha.
    pub n_applied_kg_ha: f64,
    /// Irrigation applied by the last action, mm.
    pub irrigation_today_mm: f64,
    /// Irrigation applied by the agent this episode, mm.
    pub irrigation_mm: f64,
    /// Nitrate leached on the last simulated day, kg N/ha.
    pub leached_today_kg_ha: f64,
    /// Nitrate leached since planting (the agent's days), kg N/ha.
    pub leached_kg_ha: f64,
    /// Grain yield so far (final at the end of the episode), kg/ha.
    pub yield_kg_ha: f64,
    /// CERES-Maize stage of the last simulated day.
    pub istage: u8,
    /// Days after planting of the last simulated day.
    pub dap: i32,
    /// Seed of the episode.
    pub seed: u64,
}

/// Reward and end flags of one step (the observation is written into a caller's buffer).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepCore {
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
}

impl StepCore {
    pub fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// Everything `step` returns, owned.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    pub obs: Vec<f32>,
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
    pub info: Info,
}

/// A Gymnasium-shaped environment. The `_into` methods write into a caller's buffer (no
/// allocation: the vectorized env and the wrappers use them); `reset`/`step` are the
/// convenient owned forms.
pub trait Env: Send {
    fn observation_space(&self) -> &ObservationSpace;
    fn action_space(&self) -> &ActionSpace;
    /// Start the episode of `seed`; writes its first observation into `obs`.
    fn reset_into(&mut self, seed: u64, obs: &mut [f32]) -> Result<(), EnvError>;
    /// Apply `action` today, simulate the day; writes the next observation into `obs`.
    fn step_into(&mut self, action: Action, obs: &mut [f32]) -> Result<StepCore, EnvError>;
    /// The info of the current state.
    fn info(&self) -> Result<Info, EnvError>;
    /// The summary fields of [`Env::info`]; an env overrides it to skip building the daily
    /// state (a vector env reads it of every env at every step).
    fn summary(&self) -> Result<InfoSummary, EnvError> {
        self.info().map(|info| info.summary)
    }

    fn reset(&mut self, seed: u64) -> Result<(Vec<f32>, Info), EnvError> {
        let mut obs = vec![0.0; self.observation_space().dim()];
        self.reset_into(seed, &mut obs)?;
        Ok((obs, self.info()?))
    }

    fn step(&mut self, action: Action) -> Result<Step, EnvError> {
        let mut obs = vec![0.0; self.observation_space().dim()];
        let core = self.step_into(action, &mut obs)?;
        Ok(Step {
            obs,
            reward: core.reward,
            terminated: core.terminated,
            truncated: core.truncated,
            info: self.info()?,
        })
    }
}

/// Which observation, actions, reward and limit an env uses.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvConfig {
    /// Observation fields by name (see [`observation`]); default: Table 1.
    pub observation: Vec<String>,
    /// How exactly the observation reports the state (default: as simulated).
    pub observation_precision: ObservationPrecision,
    pub action: ActionSpace,
    pub reward: RewardWeights,
    pub max_days_after_planting: u32,
}

impl Default for EnvConfig {
    fn default() -> Self {
        EnvConfig {
            observation: vec!["table1".into()],
            observation_precision: ObservationPrecision::Exact,
            action: ActionSpace::default(),
            reward: RewardWeights::default(),
            max_days_after_planting: DEFAULT_MAX_DAYS_AFTER_PLANTING,
        }
    }
}

/// Per-episode bookkeeping.
#[derive(Debug, Clone, Default)]
struct Episode {
    seed: u64,
    steps: u32,
    n_today_kg_ha: f64,
    n_applied_kg_ha: f64,
    irrigation_today_mm: f64,
    irrigation_mm: f64,
    leached_kg_ha: f64,
    done: bool,
    truncated_by_limit: bool,
    /// The daily-state fields of the summary, of the last simulated day.
    day: DayFields,
}

/// The fields of the model's daily state that the summary info reports, kept from the state
/// each reset and step already read, so that a summary needs no new state.
#[derive(Debug, Clone, Copy, Default)]
struct DayFields {
    dap: i32,
    istage: u8,
    grain_kg_ha: f64,
    leached_today_kg_ha: f64,
}

impl DayFields {
    fn of(state: &DailyState) -> Self {
        DayFields {
            dap: state.dap,
            istage: state.istage,
            grain_kg_ha: state.grnwt,
            leached_today_kg_ha: state.tleachd,
        }
    }
}

/// The fertilization (and irrigation) environment on a crop backend (the native simulator by
/// default).
#[derive(Clone)]
pub struct CropEnv<B: Backend = NativeBackend> {
    task: Arc<Task>,
    backend: B,
    reward: RewardWeights,
    max_days_after_planting: u32,
    fields: Arc<[ObsField]>,
    precision: ObservationPrecision,
    obs_space: Arc<ObservationSpace>,
    action_space: ActionSpace,
    model: Option<B::Model>,
    episode: Episode,
    /// The model at planting of the last episode's inputs. A task of fixed years hands out the
    /// same `config` and `weather` every episode of a year, and the pre-plant days take no
    /// decision, so that model is cloned instead of simulating those days again.
    at_planting: Option<AtPlanting<B::Model>>,
}

/// A model at planting and the inputs it was started from (kept alive, so that pointer
/// equality means the same inputs).
#[derive(Clone)]
struct AtPlanting<M> {
    config: Arc<SimConfig>,
    weather: Arc<WeatherSeries>,
    model: M,
}

impl CropEnv<NativeBackend> {
    /// The env on cropcrl's native simulator.
    pub fn native(task: Arc<Task>, config: &EnvConfig) -> Result<Self, EnvError> {
        CropEnv::new(task, NativeBackend, config)
    }
}

impl<B: Backend> CropEnv<B> {
    pub fn new(task: Arc<Task>, backend: B, config: &EnvConfig) -> Result<Self, EnvError> {
        config.action.validate()?;
        config.reward.validate()?;
        if config.action.max_irrigation_mm() > 0.0 && !backend.simulates_irrigation() {
            return Err(EnvError::Config {
                name: "actions".into(),
                message: format!(
                    "the {} backend does not simulate irrigation: the {:?} action mode needs it",
                    backend.name(),
                    config.action.mode()
                ),
            });
        }
        if config.max_days_after_planting == 0 {
            return Err(EnvError::Config {
                name: "max_days_after_planting".into(),
                message: "must be at least 1".into(),
            });
        }
        let nlayr = task.soil_layers()?;
        let mut fields = Vec::new();
        for name in &config.observation {
            fields.extend(ObsField::parse(name, nlayr)?);
        }
        if fields.is_empty() {
            return Err(EnvError::Config {
                name: "observation".into(),
                message: "no field selected".into(),
            });
        }
        Ok(CropEnv {
            obs_space: Arc::new(ObservationSpace::of(&fields)),
            fields: fields.into(),
            precision: config.observation_precision,
            task,
            backend,
            reward: config.reward,
            max_days_after_planting: config.max_days_after_planting,
            action_space: config.action,
            model: None,
            episode: Episode::default(),
            at_planting: None,
        })
    }

    pub fn task(&self) -> &Arc<Task> {
        &self.task
    }

    pub fn reward_weights(&self) -> &RewardWeights {
        &self.reward
    }

    pub fn backend(&self) -> &B {
        &self.backend
    }

    pub fn max_days_after_planting(&self) -> u32 {
        self.max_days_after_planting
    }

    /// The running model (after `reset`).
    pub fn model(&self) -> Option<&B::Model> {
        self.model.as_ref()
    }

    /// Start the season and simulate the pre-plant days without decisions (the agent acts
    /// from planting on).
    fn start_to_planting(
        &self,
        seed: u64,
        config: &Arc<SimConfig>,
        weather: &Arc<WeatherSeries>,
    ) -> Result<B::Model, EnvError> {
        let pre_plant_days = config
            .management
            .start_date
            .days_until(config.management.plant_date);
        let mut model = match &self.model {
            Some(previous) => {
                self.backend
                    .start_after(previous, config.clone(), weather.clone())?
            }
            None => self.backend.start(config.clone(), weather.clone())?,
        };
        for _ in 0..pre_plant_days {
            if model.is_done() {
                break;
            }
            model.step(0.0)?;
        }
        if model.is_done() {
            return Err(EnvError::Simulator(format!(
                "the season of seed {seed} ended ({}) before planting",
                model.status().as_str()
            )));
        }
        Ok(model)
    }

    fn check_len(&self, obs: &[f32]) -> Result<(), EnvError> {
        if obs.len() != self.fields.len() {
            return Err(EnvError::ObsBuffer {
                got: obs.len(),
                want: self.fields.len(),
            });
        }
        Ok(())
    }
}

impl<B: Backend> Env for CropEnv<B> {
    fn observation_space(&self) -> &ObservationSpace {
        &self.obs_space
    }

    fn action_space(&self) -> &ActionSpace {
        &self.action_space
    }

    fn reset_into(&mut self, seed: u64, obs: &mut [f32]) -> Result<(), EnvError> {
        self.check_len(obs)?;
        let (config, weather) = self.task.episode(seed)?;
        let model = match &self.at_planting {
            Some(p) if Arc::ptr_eq(&p.config, &config) && Arc::ptr_eq(&p.weather, &weather) => {
                p.model.clone()
            }
            _ => {
                // Worth keeping only when the task holds these inputs too (fixed years); a
                // fresh generated year per episode is never handed out again.
                let shared = Arc::strong_count(&config) > 1 && Arc::strong_count(&weather) > 1;
                let model = self.start_to_planting(seed, &config, &weather)?;
                self.at_planting = shared.then(|| AtPlanting {
                    config,
                    weather,
                    model: model.clone(),
                });
                model
            }
        };
        let state = model.state();
        observation::observe(&self.fields, self.precision, &state, obs);
        self.model = Some(model);
        self.episode = Episode {
            seed,
            day: DayFields::of(&state),
            ..Episode::default()
        };
        Ok(())
    }

    fn step_into(&mut self, action: Action, obs: &mut [f32]) -> Result<StepCore, EnvError> {
        self.check_len(obs)?;
        let day = self.action_space.day(action)?;
        let model = self.model.as_mut().ok_or(EnvError::NotReset)?;
        if self.episode.done {
            return Err(EnvError::EpisodeOver);
        }
        let state = model.step_with(day)?;
        let leached = state.tleachd;
        observation::observe(&self.fields, self.precision, &state, obs);
        let ep = &mut self.episode;
        ep.steps += 1;
        ep.n_today_kg_ha = day.n_kg_ha;
        ep.n_applied_kg_ha += day.n_kg_ha;
        ep.irrigation_today_mm = day.irrigation_mm;
        ep.irrigation_mm += day.irrigation_mm;
        ep.leached_kg_ha += leached;
        ep.day = DayFields::of(&state);
        let mut reward = self
            .reward
            .daily_with_water(day.n_kg_ha, leached, day.irrigation_mm);
        let status = model.status();
        let terminated = matches!(status, SeasonStatus::Matured | SeasonStatus::KilledByCold);
        let truncated = !terminated
            && (status != SeasonStatus::Running || ep.steps >= self.max_days_after_planting);
        if terminated || truncated {
            ep.done = true;
            ep.truncated_by_limit = status == SeasonStatus::Running;
            reward += self.reward.harvest(model.result().yield_kg_ha);
        }
        Ok(StepCore {
            reward,
            terminated,
            truncated,
        })
    }

    fn info(&self) -> Result<Info, EnvError> {
        let summary = self.summary()?;
        let model = self.model.as_ref().ok_or(EnvError::NotReset)?;
        Ok(Info {
            summary,
            state: model.state(),
            result: self.episode.done.then(|| model.result()),
        })
    }

    fn summary(&self) -> Result<InfoSummary, EnvError> {
        let model = self.model.as_ref().ok_or(EnvError::NotReset)?;
        let ep = &self.episode;
        let status = if ep.truncated_by_limit {
            SeasonStatus::Truncated
        } else {
            model.status()
        };
        Ok(InfoSummary {
            status,
            steps: ep.steps,
            n_today_kg_ha: ep.n_today_kg_ha,
            n_applied_kg_ha: ep.n_applied_kg_ha,
            irrigation_today_mm: ep.irrigation_today_mm,
            irrigation_mm: ep.irrigation_mm,
            leached_today_kg_ha: if ep.steps > 0 {
                ep.day.leached_today_kg_ha
            } else {
                0.0
            },
            leached_kg_ha: ep.leached_kg_ha,
            // the season summary's grain yield once the episode is over
            yield_kg_ha: if ep.done {
                model.result().yield_kg_ha
            } else {
                ep.day.grain_kg_ha
            },
            istage: ep.day.istage,
            dap: ep.day.dap,
            seed: ep.seed,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Observations, rewards and end flags of one episode with a dose at planting.
    fn episode(env: &mut CropEnv, seed: u64) -> Vec<(Vec<f32>, f64, bool, bool)> {
        let (obs, _) = env.reset(seed).unwrap();
        let mut out = vec![(obs, 0.0, false, false)];
        for day in 0.. {
            let a = Action::Discrete(if day == 0 { 15 } else { 0 });
            let s = env.step(a).unwrap();
            let done = s.terminated || s.truncated;
            out.push((s.obs, s.reward, s.terminated, s.truncated));
            if done {
                break;
            }
        }
        out
    }

    #[test]
    fn reused_planting_state_gives_the_episode_of_a_fresh_env() {
        let year = cropcrl_weather::wgen::generate(
            &cropcrl_weather::wgen::WgenParams::ames(),
            &cropcrl_weather::Site::ames(),
            2001,
            1,
            3,
        );
        let task = Arc::new(Task::years("fixed", vec![year], None, Default::default()).unwrap());
        let mut reused = CropEnv::native(task.clone(), &EnvConfig::default()).unwrap();
        let first = episode(&mut reused, 1);
        assert!(reused.at_planting.is_some());
        // The second episode starts from the kept planting state ...
        let second = episode(&mut reused, 2);
        // ... and is the episode a fresh env simulates from the start.
        let mut fresh = CropEnv::native(task, &EnvConfig::default()).unwrap();
        assert_eq!(second, episode(&mut fresh, 2));
        assert_eq!(first, second);
        assert!(first.len() > 100);
    }

    #[test]
    fn generated_years_are_not_kept() {
        let mut env = CropEnv::native(Arc::new(Task::ames_wgen()), &EnvConfig::default()).unwrap();
        env.reset(4).unwrap();
        assert!(env.at_planting.is_none());
    }
}
