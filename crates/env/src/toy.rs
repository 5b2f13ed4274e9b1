//! A tiny crop model with the simulator's interface, for tests and benchmarks of the env
//! machinery independent of the real simulator. It is not agronomy: thermal time from the
//! weather drives leaf number and LAI, fertilizer fills one mineral-N pool that the crop takes
//! up and drainage leaches, one soil-water bucket (the available water of the task's soil to
//! 1 m) fills with rain and irrigation, drains what it cannot hold and empties by a LAI-driven
//! evapotranspiration, and grain yield grows with the N taken up and shrinks with the mean
//! water stress of the crop days.

use crate::action::DayManagement;
use crate::error::EnvError;
use crate::model::{Backend, CropModel};
use cropcrl_crop::soil_layers::SoilLayers;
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
    fn simulates_irrigation(&self) -> bool {
        true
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
    /// The task's soil (the bucket's layers).
    layers: Arc<SoilLayers>,
    /// Available water of the bucket when full, mm.
    capacity_mm: f64,
    /// Available water in the bucket, mm.
    water_mm: f64,
    /// Sum of the daily water-stress factors of the crop days, and their number.
    swfac_sum: f64,
    crop_days: u32,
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
        let layers = SoilLayers::from_profile(&config.soil).map_err(EnvError::Simulator)?;
        let capacity_mm: f64 = (0..layers.n)
            .map(|l| {
                let within_m = (100.0f64.min(layers.bottom_cm[l]) - layers.top_cm[l]).max(0.0);
                (layers.dul[l] - layers.ll[l]) * within_m * 10.0
            })
            .sum();
        if capacity_mm <= 0.0 {
            return Err(EnvError::Simulator(format!(
                "soil {} holds no available water in its top metre",
                config.soil.id
            )));
        }
        let water_mm = 0.7 * capacity_mm;
        let state = DailyState {
            sw: bucket_sw(&layers, water_mm / capacity_mm),
            swfac: 1.0,
            turfac: 1.0,
            wtdep: 120.0,
            ..DailyState::no_crop_on(
                &layers,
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
            layers: Arc::new(layers),
            capacity_mm,
            water_mm,
            swfac_sum: 0.0,
            crop_days: 0,
            state,
            status: SeasonStatus::Running,
        })
    }
}

/// Volumetric water of each layer when the bucket holds `fraction` of its available water.
fn bucket_sw(layers: &SoilLayers, fraction: f64) -> [f64; MAX_LAYERS] {
    let mut sw = [0.0; MAX_LAYERS];
    for (l, v) in sw.iter_mut().enumerate().take(layers.n) {
        *v = layers.ll[l] + (layers.dul[l] - layers.ll[l]) * fraction;
    }
    sw
}

impl ToyCrop {
    /// The bucket's day: rain and irrigation in, drainage above capacity, evapotranspiration
    /// out (1 + LAI mm/day of yesterday's LAI, cut below half the available water); returns
    /// the water drained, mm, and the stress factor.
    fn water_day(&mut self, rain_mm: f64, irrigation_mm: f64, lai: f64) -> (f64, f64) {
        let wet_mm = self.water_mm + rain_mm + irrigation_mm;
        let drained_mm = (wet_mm - self.capacity_mm).max(0.0);
        self.water_mm = wet_mm - drained_mm;
        let stress = (self.water_mm / (0.5 * self.capacity_mm)).min(1.0);
        let et_mm = (1.0 + lai).min(7.0) * stress;
        self.water_mm = (self.water_mm - et_mm).max(0.0);
        (drained_mm, stress)
    }
}

impl CropModel for ToyCrop {
    fn step_with(&mut self, day: DayManagement) -> Result<DailyState, EnvError> {
        let (n_kg_ha, irrigation_mm) = (day.n_kg_ha, day.irrigation_mm);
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
        let lai = s.xlai;
        let (drained_mm, stress) = self.water_day(w.rain_mm, irrigation_mm, lai);
        let s = &mut self.state;
        s.irrigation_mm = irrigation_mm;
        s.irrigation_cum_mm += irrigation_mm;
        let leached = self.pool_kg_ha * (drained_mm / 50.0).min(0.5);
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
        }
        s.swfac = stress;
        s.turfac = stress;
        if s.dap >= 0 {
            self.swfac_sum += stress;
            self.crop_days += 1;
            if s.sumdtt_total > 900.0 {
                let water_factor = 0.2 + 0.8 * self.swfac_sum / self.crop_days as f64;
                s.grnwt = (2000.0 + 40.0 * self.plant_n_kg_ha.min(200.0)) * water_factor;
            }
        }
        s.no3[0] = self.pool_kg_ha;
        s.sw = bucket_sw(&self.layers, self.water_mm / self.capacity_mm);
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
            irrigation_mm: s.irrigation_cum_mm,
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
