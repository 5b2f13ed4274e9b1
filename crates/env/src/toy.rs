//! A tiny crop model with the simulator's interface, for tests and benchmarks of the env
//! machinery independent of the real simulator. It is not agronomy: thermal time from the
//! weather drives leaf number and LAI, fertilizer fills one mineral-N pool that rain leaches
//! and the crop takes up, and grain yield grows with the N taken up.

use crate::error::EnvError;
use crate::model::{Backend, CropModel};
use cropcrl_crop::{DailyState, SeasonResult, SeasonStatus, SimConfig, MAX_LAYERS};
use cropcrl_weather::{Date, WeatherSeries};
use std::sync::Arc;

/// Builds [`ToyCrop`]s that mature after `maturity_gdd` °C·d after planting.
#[derive(Debug, Clone, Copy)]
pub struct ToyBackend {
    pub maturity_gdd: f64,
}

impl Default for ToyBackend {
    fn default() -> Self {
        ToyBackend {
            maturity_gdd: 1400.0,
        }
    }
}

impl Backend for ToyBackend {
    type Model = ToyCrop;
    fn name(&self) -> &'static str {
        "toy"
    }
    fn start(
        &self,
        config: Arc<SimConfig>,
        weather: Arc<WeatherSeries>,
    ) -> Result<ToyCrop, EnvError> {
        ToyCrop::new(&config, weather, self.maturity_gdd)
    }
}

/// The toy season.
#[derive(Debug, Clone)]
pub struct ToyCrop {
    weather: Arc<WeatherSeries>,
    /// Index in the weather of the next day to simulate.
    next: usize,
    plant_date: Date,
    population: f64,
    maturity_gdd: f64,
    pool_kg_ha: f64,
    plant_n_kg_ha: f64,
    state: DailyState,
    status: SeasonStatus,
    first_date: Date,
}

impl ToyCrop {
    pub fn new(
        config: &SimConfig,
        weather: Arc<WeatherSeries>,
        maturity_gdd: f64,
    ) -> Result<ToyCrop, EnvError> {
        let start = config.management.start_date;
        let next = weather.days().iter().position(|d| d.date == start).ok_or(
            EnvError::WeatherTooShort {
                weather_start: weather.first_date(),
                start,
            },
        )?;
        let mut ds = [0.0; MAX_LAYERS];
        let mut sw = [0.0; MAX_LAYERS];
        for l in 0..4 {
            ds[l] = 30.0 * (l + 1) as f64;
            sw[l] = 0.25;
        }
        let state = DailyState {
            nlayr: 4,
            ds,
            sw,
            wtdep: 120.0,
            ..DailyState::no_crop(
                start.add_days(-1),
                -(start.days_until(config.management.plant_date) as i32) - 1,
            )
        };
        Ok(ToyCrop {
            first_date: start,
            weather,
            next,
            plant_date: config.management.plant_date,
            population: config.management.population_pl_m2,
            maturity_gdd,
            pool_kg_ha: 30.0,
            plant_n_kg_ha: 0.0,
            state,
            status: SeasonStatus::Running,
        })
    }
}

impl CropModel for ToyCrop {
    fn step(&mut self, n_kg_ha: f64) -> Result<DailyState, EnvError> {
        if self.status != SeasonStatus::Running {
            return Ok(self.state);
        }
        let w = self.weather.days()[self.next];
        self.next += 1;
        let s = &mut self.state;
        s.date = w.date;
        s.dap = self.plant_date.days_until(w.date) as i32;
        (s.rain, s.tmax, s.tmin, s.srad) = (w.rain_mm, w.tmax_c, w.tmin_c, w.srad_mj_m2);
        s.cum_rain += w.rain_mm;
        self.pool_kg_ha += n_kg_ha;
        s.cumsumfert += n_kg_ha;
        let leached = self.pool_kg_ha * (w.rain_mm / 100.0).min(0.5);
        self.pool_kg_ha -= leached;
        s.tleachd = leached;
        s.cleach += leached;
        if s.dap >= 0 {
            s.pltpop = self.population;
            s.dtt = ((w.tmax_c + w.tmin_c) / 2.0 - 8.0).max(0.0);
            s.sumdtt_total += s.dtt;
            s.vstage = (s.sumdtt_total / 50.0).min(20.0);
            s.xlai = (s.vstage * 0.3).min(5.0);
            s.istage = match s.sumdtt_total {
                t if t < 60.0 => 9,
                t if t < 700.0 => 1,
                t if t < 900.0 => 3,
                t if t < self.maturity_gdd => 5,
                _ => 6,
            };
            let uptake = (self.pool_kg_ha * 0.05).min(3.0);
            self.pool_kg_ha -= uptake;
            self.plant_n_kg_ha += uptake;
            s.trnu = uptake;
            s.wtnup += uptake;
            s.topwt += 10.0 * s.xlai;
            if s.sumdtt_total > 900.0 {
                s.grnwt = 2000.0 + 40.0 * self.plant_n_kg_ha.min(200.0);
            }
        }
        s.no3[0] = self.pool_kg_ha;
        s.sw[0] = (0.15 + w.rain_mm / 100.0).min(0.4);
        if s.sumdtt_total >= self.maturity_gdd {
            self.status = SeasonStatus::Matured;
        } else if self.next >= self.weather.days().len() {
            self.status = SeasonStatus::WeatherEnded;
        }
        Ok(self.state)
    }

    fn state(&self) -> DailyState {
        self.state
    }

    fn status(&self) -> SeasonStatus {
        self.status
    }

    fn result(&self) -> SeasonResult {
        let s = &self.state;
        SeasonResult {
            status: self.status,
            yield_kg_ha: s.grnwt,
            tops_kg_ha: s.topwt,
            anthesis_dap: None,
            maturity_dap: (self.status == SeasonStatus::Matured).then_some(s.dap),
            emergence_dap: None,
            n_uptake_kg_ha: s.wtnup,
            n_leached_kg_ha: s.cleach,
            lai_max: s.xlai,
            rain_mm: s.cum_rain,
            irrigation_mm: 0.0,
            et_mm: 0.0,
            drainage_mm: 0.0,
            runoff_mm: 0.0,
            kernels_m2: 0.0,
            kernel_wt_g: 0.0,
            tops_n_kg_ha: self.plant_n_kg_ha,
            grain_n_kg_ha: 0.0,
            n_applied_kg_ha: s.cumsumfert,
            last_date: if s.date < self.first_date {
                self.first_date
            } else {
                s.date
            },
        }
    }
}
