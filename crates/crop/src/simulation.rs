//! The daily engine: builds the components from a [`SimConfig`] and drives them one day at a
//! time, in DSSAT's order:
//!
//! 1. weather of the day (a missing next day ends the season: [`SeasonStatus::WeatherEnded`]);
//! 2. fertilizer events of the day plus the `extra_n_kg_ha` of [`Simulation::step`]
//!    (default material FE004 at 20 cm);
//! 3. infiltration, runoff and drainage; soil N transformations and nitrate transport with the
//!    day's water fluxes (rates from the start-of-day water and yesterday's soil temperature);
//!    soil temperature; ET and root water uptake with the plant's RLV and yesterday's LAI;
//! 4. the plant from the planting day on: phenology (`MZ_PHENOL`), growth (`MZ_GROSUB`), N demand
//!    -> [`SoilNitrogen::uptake`](crate::soil_nitrogen::SoilNitrogen) -> plant N, senesced root N
//!    back to the soil, then root growth (`MZ_ROOTGR`);
//! 5. totals and the last day's record ([`Simulation::state`] builds the [`DailyState`]).
//!
//! The season ends at maturity (including DSSAT's slowed-grain-filling rule; a drought crop
//! failure, DSSAT CropStatus 33, also ends as `Matured` since DSSAT reports an MDAT for it),
//! at the cold kill (`KilledByCold`), when the weather ends, or after [`MAX_SEASON_DAYS`]
//! (`Truncated`). Site latitude, TAV and AMP come from the weather series' site (the `.WTH`
//! header, as in DSSAT), with DSSAT's 20 / 5 °C defaults when TAV/AMP are missing.
//!
//! The public API (re-exported here from `config`, `state`, `result`, `error`) is used by the
//! CLI, the RL environment and the validation harness: extend it, do not break it.

mod balance;
mod config;
mod error;
mod result;
mod setup;
mod state;
use crate::evapotranspiration::Canopy;
use crate::inputs::management::{DEFAULT_FERT_DEPTH_CM, DEFAULT_FERT_MATERIAL};
use crate::irrigation::{self, IrrigationDay};
use crate::n_uptake::NUptake;
use crate::oxidation_layer::SurfaceDay;
use crate::phenology::PhenologyInput;
use crate::plant::{CropFailure, CropParams, Plant, PlantDay};
use crate::residue;
use crate::roots::RootSoil;
use crate::soil_layers::SoilLayers;
use crate::soil_nitrogen::SoilNitrogen;
use crate::soil_temperature::SoilTemperature;
use crate::soil_water::SoilWater;
pub use balance::Balances;
use config::validate;
pub use config::{DayManagement, SimConfig, MAX_LAYERS};
use cropcrl_weather::{DailyWeather, Date, WeatherSeries};
pub use error::SimError;
pub use result::SeasonResult;
use setup::{check_weather_covers, Setup};
pub use state::{DailyState, SeasonStatus};
use std::sync::Arc;

/// Longest season simulated, days after the simulation start; reaching it gives `Truncated`.
pub const MAX_SEASON_DAYS: i64 = 300;

/// Running totals that are not part of a component.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Totals {
    rain_mm: f64,
    /// Irrigation applied (DSSAT TOTIR).
    irrigation_mm: f64,
    et_mm: f64,
    runoff_mm: f64,
    drain_mm: f64,
    leached_kg_ha: f64,
    denit_kg_ha: f64,
    fert_kg_ha: f64,
}

/// A running simulation: a plain value (clone it to branch a rollout), `Send`, no I/O.
#[derive(Debug, Clone)]
pub struct Simulation {
    setup: Arc<Setup>,
    weather: Arc<WeatherSeries>,
    /// The next day to simulate, and its index in the (consecutive) weather days.
    next_date: Date,
    next_index: u32,
    water: SoilWater,
    temperature: SoilTemperature,
    nitrogen: SoilNitrogen,
    plant: Plant,
    totals: Totals,
    status: SeasonStatus,
    /// Weather and flows of the last simulated day (`None` before the first step): with the
    /// components they make the [`DailyState`], built on demand instead of stored.
    last_day: Option<LastDay>,
    /// Yesterday's evaporative upward flow per layer, mm: DSSAT's soil N (SOIL) runs before
    /// SPAM, so NFLUX moves nitrate with the UPFLOW of the day before (DSSAT 4.8 LAND.for).
    upflow_yesterday_mm: [f64; MAX_LAYERS],
}

/// What the [`DailyState`] of the last simulated day needs beyond the components' state.
#[derive(Debug, Clone, Copy, PartialEq)]
struct LastDay {
    date: Date,
    dap: i32,
    rain_mm: f64,
    srad_mj_m2: f64,
    tmax_c: f64,
    tmin_c: f64,
    ep_mm: f64,
    es_mm: f64,
    eo_mm: f64,
    irrigation_mm: f64,
    runoff_mm: f64,
    drain_mm: f64,
    leached_kg_ha: f64,
    denitrified_kg_ha: f64,
}

impl Simulation {
    /// Build a simulation; the state is that of the start date, before its weather.
    pub fn new(
        config: Arc<SimConfig>,
        weather: Arc<WeatherSeries>,
    ) -> Result<Simulation, SimError> {
        let setup = Setup::new(config, &weather)?;
        Ok(Simulation::start(Arc::new(setup), weather))
    }

    /// [`Simulation::new`], sharing `previous`'s set-up (soil layers and their constants,
    /// species, day curves) instead of deriving it again when `previous` was built from this
    /// very `config` (the same `Arc`) and the weather has the same site terms and first day:
    /// successive episodes on fresh generated years of one task. The same simulation either way.
    pub fn new_like(
        previous: &Simulation,
        config: Arc<SimConfig>,
        weather: Arc<WeatherSeries>,
    ) -> Result<Simulation, SimError> {
        let setup = &previous.setup;
        if !Arc::ptr_eq(&setup.config, &config) {
            return Simulation::new(config, weather);
        }
        // The config is the previous one's, so it is valid; only the weather is new.
        check_weather_covers(&config, &weather)?;
        if !setup.fits(&weather) {
            return Simulation::new(config, weather);
        }
        Ok(Simulation::start(Arc::clone(setup), weather))
    }

    /// The state at the start date, from the set-up.
    fn start(setup: Arc<Setup>, weather: Arc<WeatherSeries>) -> Simulation {
        let m = &setup.config.management;
        let layers = &setup.layers;
        let start = m.start_date;
        let water = SoilWater::new(layers, &setup.sw0);
        let temperature =
            SoilTemperature::new(layers, setup.tav_c, setup.amp_c, setup.lat_deg, start.doy);
        let mut nitrogen =
            SoilNitrogen::new(layers, &m.initial_layers, m.initial_root_residue_kg_ha);
        if let Some(r) = &m.initial_surface_residue {
            residue::incorporate(&mut nitrogen.organic, layers, r);
        }
        Simulation {
            next_index: setup.start_index,
            setup,
            weather,
            next_date: start,
            water,
            temperature,
            nitrogen,
            plant: Plant::new(),
            totals: Totals::default(),
            status: SeasonStatus::Running,
            last_day: None,
            upflow_yesterday_mm: [0.0; MAX_LAYERS],
        }
    }

    /// Simulate one day, with `extra_n_kg_ha` of fertilizer applied that day on top of the
    /// scheduled events (default material and depth; zero, negative or non-finite amounts are
    /// ignored). Returns the new state. Once the season is over this changes nothing.
    /// The same as [`Simulation::step_with`] without irrigation.
    pub fn step(&mut self, extra_n_kg_ha: f64) -> DailyState {
        self.step_with(DayManagement {
            n_kg_ha: extra_n_kg_ha,
            irrigation_mm: 0.0,
        })
    }

    /// Simulate one day with `day`'s fertilizer and irrigation on top of the scheduled events
    /// (see [`DayManagement`]). Returns the new state; once the season is over this changes
    /// nothing.
    pub fn step_with(&mut self, day: DayManagement) -> DailyState {
        self.advance_with(day);
        self.state()
    }

    /// [`Simulation::step`] without building the day's [`DailyState`] (for season runs that
    /// only need the result; [`Simulation::state`] gives it afterwards).
    pub fn advance(&mut self, extra_n_kg_ha: f64) {
        self.advance_with(DayManagement {
            n_kg_ha: extra_n_kg_ha,
            irrigation_mm: 0.0,
        });
    }

    /// [`Simulation::step_with`] without building the day's [`DailyState`].
    pub fn advance_with(&mut self, day: DayManagement) {
        let extra_n_kg_ha = day.n_kg_ha;
        if self.status != SeasonStatus::Running {
            return;
        }
        let date = self.next_date;
        let Some(weather) = self.weather.days().get(self.next_index as usize).copied() else {
            self.status = SeasonStatus::WeatherEnded;
            return;
        };
        let setup: &Setup = &self.setup;
        let layers = &setup.layers;
        let m = &setup.config.management;
        // Days after planting (the weather days are consecutive from the start).
        let dap =
            (i64::from(self.next_index - setup.start_index) - setup.start_to_plant_days) as i32;

        // Fertilizer of the day (scheduled + the agent's), placed before the day's water flow.
        let mut fert_today = 0.0;
        for ev in m
            .fertilizer
            .iter()
            .filter(|e| e.date == date && e.n_kg_ha > 0.0)
        {
            self.nitrogen.apply_fertilizer_placed(
                layers,
                ev.n_kg_ha,
                &ev.material,
                ev.depth_cm,
                ev.placement,
            );
            fert_today += ev.n_kg_ha;
        }
        if extra_n_kg_ha > 0.0 && extra_n_kg_ha.is_finite() {
            self.nitrogen.apply_fertilizer(
                layers,
                extra_n_kg_ha,
                DEFAULT_FERT_MATERIAL,
                DEFAULT_FERT_DEPTH_CM,
            );
            fert_today += extra_n_kg_ha;
        }
        self.totals.fert_kg_ha += fert_today;
        let irrigation = self.irrigation_of_day(date, day.irrigation_mm);

        // The NO:N2O ratios of nitrification depend only on the start-of-day water: started
        // first, their long division chain overlaps with the water flows below.
        let no_n2o_ratios = self
            .nitrogen
            .no_n2o_ratios(layers, &setup.consts, &self.water.sw);
        // Water first: infiltration, runoff and drainage (the start-of-day water stays in
        // `sw_start` until the ET of the day).
        let fluxes = self.water.infiltrate_and_drain_irrigated(
            layers,
            &setup.surface,
            weather.rain_mm,
            irrigation.effective_mm,
            self.plant.lai,
        );
        // Soil N transformations and nitrate transport with the day's water fluxes: its rates
        // use the start-of-day water and yesterday's soil temperature (DSSAT's SOIL runs
        // before STEMP and SPAM), and nothing of today's ET, so it runs before both; and before
        // the plant: DSSAT's uptake sees the day's transformed N.
        // The surface film of soil N reads the day's surface only while it runs.
        let surface = self
            .nitrogen
            .film
            .active
            .then(|| self.film_surface_day(&weather));
        let nday = self.nitrogen.daily_with(
            layers,
            &setup.consts,
            &self.water.sw_start,
            &no_n2o_ratios,
            &self.temperature.st_c,
            &fluxes,
            &self.upflow_yesterday_mm,
            surface.as_ref(),
        );
        // Soil temperature with the start-of-day water, then ET and root uptake.
        self.temperature.update_with(
            layers,
            &setup.consts,
            &self.water.sw_start,
            weather.date.doy,
            // TAVG, kept by STEMP to 0.0001 °C (the linear form differs by < 5e-14 °C).
            setup
                .solar
                .stemp_tavg_c(weather.date.doy, weather.tmax_c, weather.tmin_c),
            setup.tav_c,
            setup.amp_c,
            setup.lat_deg,
        );
        let canopy = Canopy::new(self.plant.lai, setup.config.ecotype.kcan, setup.co2_ppm);
        let et = self.water.evapotranspire_with(
            layers,
            &setup.consts,
            &setup.surface,
            &weather,
            &canopy,
            &self.plant.roots.rlv_cm_cm3,
        );
        self.upflow_yesterday_mm = et.flux_up_mm;

        // The plant, from the planting day on.
        if dap >= 0 {
            Self::plant_day(
                setup,
                &mut self.plant,
                &self.water,
                &mut self.nitrogen,
                &weather,
                dap,
                et.swfac,
                et.turfac,
            );
        }

        let t = &mut self.totals;
        t.rain_mm += weather.rain_mm;
        t.irrigation_mm += irrigation.applied_mm;
        t.et_mm += et.es_mm + et.ep_mm;
        t.runoff_mm += fluxes.runoff_mm;
        t.drain_mm += fluxes.drainage_mm;
        t.leached_kg_ha += nday.leached_kg_ha;
        t.denit_kg_ha += nday.denitrified_kg_ha;

        self.last_day = Some(LastDay {
            date: weather.date,
            dap,
            rain_mm: weather.rain_mm,
            srad_mj_m2: weather.srad_mj_m2,
            tmax_c: weather.tmax_c,
            tmin_c: weather.tmin_c,
            ep_mm: et.ep_mm,
            es_mm: et.es_mm,
            eo_mm: et.eo_mm,
            irrigation_mm: irrigation.applied_mm,
            runoff_mm: fluxes.runoff_mm,
            drain_mm: fluxes.drainage_mm,
            leached_kg_ha: nday.leached_kg_ha,
            denitrified_kg_ha: nday.denitrified_kg_ha,
        });
        self.next_date = date.succ();
        self.next_index += 1;
        self.status = self.status_after_day();
    }

    /// The day's irrigation: the scheduled events, or the automatic rule on the start-of-day
    /// water, plus the caller's `extra_mm` (zero, negative or non-finite amounts are ignored)
    /// at the treatment's efficiency.
    fn irrigation_of_day(&self, date: Date, extra_mm: f64) -> IrrigationDay {
        let irrigation = &self.setup.config.management.irrigation;
        let mut day = irrigation::scheduled(irrigation, date);
        if let Some(auto) = &irrigation.automatic {
            day = day.plus(irrigation::automatic(
                auto,
                &self.setup.layers,
                &self.water.sw,
            ));
        }
        if extra_mm > 0.0 && extra_mm.is_finite() {
            day = day.plus(IrrigationDay::at_efficiency(
                extra_mm,
                irrigation.efficiency,
            ));
        }
        day
    }

    /// The day's surface as the surface film of soil N sees it. DSSAT's SOIL runs before SPAM,
    /// so it reads yesterday's soil evaporation and albedo: the bare-soil SALB wetted by the top
    /// layer's water at the end of yesterday, which is still today's start-of-day water
    /// (`sw_start`, until today's ET); on the first day, no evaporation and SALB itself.
    fn film_surface_day(&self, weather: &DailyWeather) -> SurfaceDay {
        let setup = &self.setup;
        let sw1 = self.water.sw_start[0];
        let (es_mm, albedo) = match &self.last_day {
            Some(yesterday) => (
                yesterday.es_mm,
                setup.surface.wet_albedo(sw1, setup.layers.dul[0]),
            ),
            None => (0.0, setup.surface.albedo),
        };
        SurfaceDay {
            srad_mj_m2: weather.srad_mj_m2,
            tmax_c: weather.tmax_c,
            tmin_c: weather.tmin_c,
            es_mm,
            lai: self.plant.lai,
            albedo,
            st1_c: self.temperature.st_c[0],
            sw1,
        }
    }

    /// Phenology, growth, N uptake and roots of one day.
    #[allow(clippy::too_many_arguments)]
    fn plant_day(
        setup: &Setup,
        plant: &mut Plant,
        water: &SoilWater,
        nitrogen: &mut SoilNitrogen,
        w: &DailyWeather,
        dap: i32,
        swfac: f64,
        turfac: f64,
    ) {
        let cfg = &setup.config;
        let m = &cfg.management;
        let layers = &setup.layers;
        let params = CropParams {
            cultivar: &cfg.cultivar,
            ecotype: &cfg.ecotype,
            species: &setup.species,
        };
        if dap == 0 {
            plant.plants_m2 = m.population_pl_m2;
        }
        let (dayl_h, twilen_h) = setup.solar.day_lengths_h(w.date.doy);
        let [s0, s1] = setup.seed_layers;
        let input = PhenologyInput {
            tmax_c: w.tmax_c,
            tmin_c: w.tmin_c,
            srad_mj_m2: w.srad_mj_m2,
            dayl_h,
            twilen_h,
            leaf_no: plant.leaf_no,
            seed_sw: [water.sw[s0], water.sw[s1]],
            seed_ll: [layers.ll[s0], layers.ll[s1]],
            max_days_to_germinate: setup.species.dsgt_d,
            max_emergence_tt: setup.species.dget,
        };
        plant.develop(&input, &params, m.sowing_depth_cm, dap);
        let day = PlantDay {
            tmax_c: w.tmax_c,
            tmin_c: w.tmin_c,
            srad_mj_m2: w.srad_mj_m2,
            co2_ppm: setup.co2_ppm,
            swfac,
            turfac,
            lifac: setup.lifac,
            slpf: cfg.soil.fertility_factor,
            dap,
        };
        let growth = plant.grow(&day, &params, layers, &water.sw);
        // Initialised once, so that the uptake is written in place (no copy of its arrays).
        let taken = if growth.grew && growth.demand_kg_ha > 0.0 {
            nitrogen.uptake(
                layers,
                &water.sw,
                &plant.roots.rlv_cm_cm3,
                growth.demand_kg_ha,
            )
        } else {
            NUptake::ZERO
        };
        if growth.grew {
            let (root_n_kg_ha, ranc) = plant.take_up_n(&growth, taken.total_kg_ha);
            Self::return_senesced_roots(
                nitrogen,
                &plant.roots.rlv_cm_cm3,
                layers,
                root_n_kg_ha,
                ranc,
            );
        }
        Self::grow_roots(setup, plant, nitrogen, water, &taken);
    }

    /// Senesced root N goes to the soil organic pools of each layer in proportion to root
    /// length there; its dry matter is N / root N concentration (DSSAT MZ_NUPTAK).
    fn return_senesced_roots(
        nitrogen: &mut SoilNitrogen,
        rlv: &[f64; MAX_LAYERS],
        layers: &SoilLayers,
        n_kg_ha: f64,
        ranc: f64,
    ) {
        if n_kg_ha <= 0.0 {
            return;
        }
        let total: f64 = (0..layers.n).map(|l| rlv[l] * layers.thickness_cm[l]).sum();
        if total <= 0.0 {
            return;
        }
        for (l, (&rlv_l, &dz)) in rlv
            .iter()
            .zip(&layers.thickness_cm)
            .enumerate()
            .take(layers.n)
        {
            let n = n_kg_ha * rlv_l * dz / total;
            if n > 0.0 {
                let dry_matter = if ranc > 0.0 {
                    n / ranc
                } else {
                    n * 10.0 / 0.40
                };
                nitrogen.add_root_residue(l, dry_matter, n);
            }
        }
    }

    /// Root depth before emergence, RLV at emergence, then daily root growth (MZ_ROOTGR).
    /// Root growth sees the soil mineral N before today's uptake (`taken`): DSSAT's MZ_ROOTGR
    /// runs in the plant's integration with NO3/NH4 that the soil only debits the next day.
    fn grow_roots(
        setup: &Setup,
        plant: &mut Plant,
        nitrogen: &SoilNitrogen,
        water: &SoilWater,
        taken: &NUptake,
    ) {
        let layers = &setup.layers;
        let m = &setup.config.management;
        let ph = plant.phenology;
        match ph.istage {
            7 | 8 => plant.roots.depth_cm = m.sowing_depth_cm,
            9 => plant.roots.depth_cm += 0.15 * ph.dtt,
            _ => {}
        }
        if ph.completed_today == Some(9) {
            plant.roots.initialize_at_emergence(layers, plant.plants_m2);
        }
        if plant.phenology.completed_dap[9].is_none() {
            return;
        }
        let mut ppm = [0.0; MAX_LAYERS];
        for (l, v) in ppm.iter_mut().enumerate().take(layers.n) {
            let k = layers.kg_ha_per_ppm(l);
            if k > 0.0 {
                *v = (nitrogen.no3_kg_ha[l]
                    + nitrogen.nh4_kg_ha[l]
                    + taken.no3_kg_ha[l]
                    + taken.nh4_kg_ha[l])
                    / k;
            }
        }
        let soil = RootSoil {
            layers,
            sw: &water.sw,
            mineral_n_ppm: &ppm,
        };
        let istage = plant.phenology.istage;
        plant.roots.grow(
            &soil,
            plant.root_growth_g,
            setup.species.rlwr,
            plant.plants_m2,
            plant.phenology.dtt,
            plant.phenology.cumdtt,
            plant.swfac,
            istage,
            setup.species.pormin,
        );
    }

    fn status_after_day(&self) -> SeasonStatus {
        let plant = &self.plant;
        if plant.phenology.is_mature() {
            return match plant.failure {
                Some(CropFailure::Cold) => SeasonStatus::KilledByCold,
                // DSSAT also reports a maturity date for drought (CropStatus 33) and seed
                // failures (12, 13): the season ends there with what the crop has.
                Some(CropFailure::Drought) | Some(CropFailure::Seed) | None => {
                    SeasonStatus::Matured
                }
            };
        }
        // Days from the start to the next day (consecutive weather days).
        if i64::from(self.next_index - self.setup.start_index) >= MAX_SEASON_DAYS {
            return SeasonStatus::Truncated;
        }
        if self.weather.days().get(self.next_index as usize).is_none() {
            return SeasonStatus::WeatherEnded;
        }
        SeasonStatus::Running
    }

    /// The current daily state: the start-of-simulation state before the first step, then
    /// that of the last simulated day (built from the components on each call).
    pub fn state(&self) -> DailyState {
        let setup = &self.setup;
        let m = &setup.config.management;
        let mut s = initial_state(
            m.start_date,
            m.plant_date,
            &setup.layers,
            &self.water,
            &self.nitrogen,
        );
        let Some(d) = self.last_day else {
            return s;
        };
        let p = &self.plant;
        let t = &self.totals;
        let planted = d.dap >= 0;
        s.date = d.date;
        s.dap = d.dap;
        s.istage = if p.phenology.is_mature() {
            6
        } else {
            p.phenology.istage
        };
        s.dtt = p.phenology.dtt;
        s.sumdtt_total = p.phenology.sumdtt_total;
        s.vstage = p.leaf_no as f64;
        s.xlai = p.lai;
        s.pltpop = p.plants_m2;
        s.topwt = p.tops_kg_ha();
        s.grnwt = p.grain_kg_ha();
        s.rtdep = if planted { p.roots.depth_cm } else { 0.0 };
        s.pcngrn = p.grain_n_pct();
        s.swfac = p.swfac;
        s.turfac = p.turfac;
        s.nstres = if p.is_growing() {
            p.nfactors.nstres
        } else {
            1.0
        };
        s.rain = d.rain_mm;
        s.srad = d.srad_mj_m2;
        s.tmax = d.tmax_c;
        s.tmin = d.tmin_c;
        s.ep = d.ep_mm;
        s.es = d.es_mm;
        s.eop = d.eo_mm;
        s.irrigation_mm = d.irrigation_mm;
        s.irrigation_cum_mm = t.irrigation_mm;
        s.runoff = d.runoff_mm;
        s.drain = d.drain_mm;
        s.cumsumfert = t.fert_kg_ha;
        s.tleachd = d.leached_kg_ha;
        s.cleach = t.leached_kg_ha;
        s.tnoxd = d.denitrified_kg_ha;
        s.trnu = p.n_uptake_today_kg_ha;
        s.wtnup = p.n_uptake_cum_kg_ha;
        s.cum_rain = t.rain_mm;
        s.cum_et = t.et_mm;
        s.cum_runoff = t.runoff_mm;
        s.cum_drain = t.drain_mm;
        s.cum_denit = t.denit_kg_ha;
        s
    }

    pub fn status(&self) -> SeasonStatus {
        self.status
    }

    pub fn is_done(&self) -> bool {
        self.status() != SeasonStatus::Running
    }

    /// The plant (for diagnostics and tests).
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// Season summary so far (final once `is_done`).
    pub fn result(&self) -> SeasonResult {
        let p = &self.plant;
        let done = &p.phenology.completed_dap;
        let t = &self.totals;
        SeasonResult {
            status: self.status,
            yield_kg_ha: p.grain_kg_ha(),
            tops_kg_ha: p.tops_kg_ha(),
            anthesis_dap: done[3],
            maturity_dap: if p.phenology.is_mature() {
                done[6]
            } else {
                None
            },
            emergence_dap: done[9],
            n_uptake_kg_ha: p.n_uptake_cum_kg_ha,
            n_leached_kg_ha: t.leached_kg_ha,
            lai_max: p.lai_max,
            rain_mm: t.rain_mm,
            irrigation_mm: t.irrigation_mm,
            et_mm: t.et_mm,
            drainage_mm: t.drain_mm,
            runoff_mm: t.runoff_mm,
            kernels_m2: p.kernels_m2(),
            kernel_wt_g: p.kernel_wt_g(),
            tops_n_kg_ha: p.tops_n_kg_ha(),
            grain_n_kg_ha: p.grain_n_kg_ha(),
            n_applied_kg_ha: t.fert_kg_ha,
            last_date: self
                .last_day
                .map_or(self.setup.config.management.start_date, |d| d.date),
        }
    }
}

fn initial_state(
    start: Date,
    plant_date: Date,
    layers: &SoilLayers,
    water: &SoilWater,
    nitrogen: &SoilNitrogen,
) -> DailyState {
    DailyState {
        sw: water.sw,
        no3: nitrogen.no3_kg_ha,
        nh4: nitrogen.nh4_kg_ha,
        wtdep: layers.depth_cm(),
        ..DailyState::no_crop_on(layers, start, plant_date.days_until(start) as i32)
    }
}

/// Run a season to its end (maturity, death, or end of weather), with no extra fertilizer.
pub fn run_season(
    config: Arc<SimConfig>,
    weather: Arc<WeatherSeries>,
) -> Result<SeasonResult, SimError> {
    let mut sim = Simulation::new(config, weather)?;
    while !sim.is_done() {
        sim.advance(0.0);
    }
    Ok(sim.result())
}
