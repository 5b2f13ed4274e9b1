//! The environment's view of a crop simulator: a [`CropModel`] it steps one day at a time,
//! built for each episode by a [`Backend`]. The native simulator is one backend; a second one
//! (e.g. a DSSAT-CSM executable driven by event-driven replay) only has to implement these two
//! traits to get every env feature (observations, reward, wrappers, vector envs, policies).

use crate::action::DayManagement;
use crate::error::EnvError;
use cropcrl_crop::{DailyState, SeasonResult, SeasonStatus, SimConfig, Simulation};
use cropcrl_weather::WeatherSeries;
use std::sync::Arc;

/// A running season that the environment can drive and branch (clone) at any day.
pub trait CropModel: Clone + Send + Sync {
    /// Simulate one day with the day's fertilizer N and irrigation applied; returns the new
    /// state (an error where an external backend fails, or where the model does not simulate
    /// what is asked, e.g. irrigation).
    fn step_with(&mut self, day: DayManagement) -> Result<DailyState, EnvError>;
    /// [`CropModel::step_with`] with `n_kg_ha` of fertilizer N and no irrigation.
    fn step(&mut self, n_kg_ha: f64) -> Result<DailyState, EnvError> {
        self.step_with(crate::action::fertilizer(n_kg_ha))
    }
    /// State of the last simulated day (the start state before any step).
    fn state(&self) -> DailyState;
    /// Whether the season is still running, and why not.
    fn status(&self) -> SeasonStatus;
    /// Season summary so far (final once `status() != Running`).
    fn result(&self) -> SeasonResult;
    /// Whether the season has ended.
    fn is_done(&self) -> bool {
        self.status() != SeasonStatus::Running
    }
}

/// Builds the model of one episode from its simulator configuration and weather.
pub trait Backend: Clone + Send + Sync {
    type Model: CropModel;
    /// Short name for reports (`native`, `dssat`, `toy`).
    fn name(&self) -> &'static str;
    /// Whether its models simulate irrigation water (the irrigation and `all` action modes
    /// are refused on a backend that does not).
    fn simulates_irrigation(&self) -> bool;
    fn start(
        &self,
        config: Arc<SimConfig>,
        weather: Arc<WeatherSeries>,
    ) -> Result<Self::Model, EnvError>;
    /// [`Backend::start`] of the next episode, given the model of the one before (a backend
    /// may reuse what does not change between them); the same model either way.
    fn start_after(
        &self,
        _previous: &Self::Model,
        config: Arc<SimConfig>,
        weather: Arc<WeatherSeries>,
    ) -> Result<Self::Model, EnvError> {
        self.start(config, weather)
    }
}

impl CropModel for Simulation {
    fn step_with(&mut self, day: DayManagement) -> Result<DailyState, EnvError> {
        Ok(Simulation::step_with(self, day))
    }
    fn step(&mut self, n_kg_ha: f64) -> Result<DailyState, EnvError> {
        Ok(Simulation::step(self, n_kg_ha))
    }
    fn state(&self) -> DailyState {
        Simulation::state(self)
    }
    fn status(&self) -> SeasonStatus {
        Simulation::status(self)
    }
    fn result(&self) -> SeasonResult {
        Simulation::result(self)
    }
}

/// cropcrl's own CERES-Maize simulator (`cropcrl_crop::Simulation`).
#[derive(Debug, Clone, Copy, Default)]
pub struct NativeBackend;

impl Backend for NativeBackend {
    type Model = Simulation;
    fn name(&self) -> &'static str {
        "native"
    }
    fn simulates_irrigation(&self) -> bool {
        true
    }
    fn start(
        &self,
        config: Arc<SimConfig>,
        weather: Arc<WeatherSeries>,
    ) -> Result<Simulation, EnvError> {
        Simulation::new(config, weather).map_err(|e| EnvError::Simulator(e.to_string()))
    }
    /// Shares the previous simulation's set-up (soil layers, constants) when the task hands
    /// out the same configuration again, as a WGEN task does with each fresh year.
    fn start_after(
        &self,
        previous: &Simulation,
        config: Arc<SimConfig>,
        weather: Arc<WeatherSeries>,
    ) -> Result<Simulation, EnvError> {
        Simulation::new_like(previous, config, weather)
            .map_err(|e| EnvError::Simulator(e.to_string()))
    }
}
