//! What a simulation derives once from its configuration and the weather's site: soil layers
//! and their constants, species, day curves, initial water, CO2, the seed layers.

use super::{validate, SimConfig, SimError, MAX_LAYERS};
use crate::co2::mauna_loa_ppm;
use crate::daylight::{solar_year, SolarYear};
use crate::growth::light_extinction;
use crate::inputs::species::Species;
use crate::soil_constants::SoilConstants;
use crate::soil_layers::SoilLayers;
use crate::soil_water::{initial_layer_values, SoilSurface};
use cropcrl_weather::WeatherSeries;
use std::sync::Arc;

/// DSSAT's defaults for the soil temperature routine when the weather file gives -99 TAV/AMP.
const DEFAULT_TAV_C: f64 = 20.0;

const DEFAULT_AMP_C: f64 = 5.0;

/// Everything that does not change during a run (shared between clones).
#[derive(Debug)]
pub(super) struct Setup {
    /// The caller's configuration, shared (not copied).
    pub(super) config: Arc<SimConfig>,
    pub(super) species: Species,
    pub(super) layers: SoilLayers,
    /// Static per-layer terms of the soil processes.
    pub(super) consts: SoilConstants,
    /// Day lengths and hourly temperature curves of the site's latitude (shared cache).
    pub(super) solar: Arc<SolarYear>,
    pub(super) surface: SoilSurface,
    /// Initial volumetric water per layer (the start-of-season profile).
    pub(super) sw0: [f64; MAX_LAYERS],
    pub(super) co2_ppm: f64,
    /// Light interception coefficient LIFAC of the row spacing and population.
    pub(super) lifac: f64,
    pub(super) tav_c: f64,
    pub(super) amp_c: f64,
    pub(super) lat_deg: f64,
    /// Layer holding the seed and the one below (germination water check).
    pub(super) seed_layers: [usize; 2],
    /// Index of the start date in the (consecutive) weather days, and the days from the start
    /// to planting: day counts by index instead of calendar arithmetic in the daily loop.
    pub(super) start_index: u32,
    pub(super) start_to_plant_days: i64,
}

impl Setup {
    /// Everything derived once from the configuration and the weather's site and first day.
    pub(super) fn new(config: Arc<SimConfig>, weather: &WeatherSeries) -> Result<Setup, SimError> {
        let m = &config.management;
        validate(&config)?;
        check_weather_covers(&config, weather)?;
        let start = m.start_date;
        let layers = SoilLayers::from_profile(&config.soil).map_err(|message| {
            SimError::InvalidParameter {
                name: "soil".into(),
                message,
            }
        })?;
        let surface = SoilSurface::from_profile(&config.soil);
        let (sw0, _, _) = initial_layer_values(&layers, &m.initial_layers);
        let (tav_c, amp_c, lat_deg) = site_terms(&weather.site);
        let seed = layers.seed_layer(m.sowing_depth_cm);
        let seed_layers = [seed, (seed + 1).min(layers.n - 1)];
        let co2_ppm = config.co2_ppm.unwrap_or_else(|| mauna_loa_ppm(start.year));
        Ok(Setup {
            species: Species::mzcer048(),
            consts: SoilConstants::new(&layers),
            solar: solar_year(lat_deg),
            layers,
            surface,
            sw0,
            co2_ppm,
            lifac: light_extinction(m.row_spacing_cm, m.population_pl_m2),
            tav_c,
            amp_c,
            lat_deg,
            seed_layers,
            start_index: start_index(&config, weather),
            start_to_plant_days: start.days_until(m.plant_date),
            config,
        })
    }

    /// Whether this set-up is also that of `weather` (same site terms and first day), which
    /// covers the start date (`check_weather_covers`).
    pub(super) fn fits(&self, weather: &WeatherSeries) -> bool {
        let (tav_c, amp_c, lat_deg) = site_terms(&weather.site);
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
        same(tav_c, self.tav_c)
            && same(amp_c, self.amp_c)
            && same(lat_deg, self.lat_deg)
            && start_index(&self.config, weather) == self.start_index
    }
}

/// The site's annual mean temperature and amplitude (DSSAT's defaults when missing), °C, and
/// latitude, degrees.
fn site_terms(site: &cropcrl_weather::Site) -> (f64, f64, f64) {
    (
        site.tav_c.unwrap_or(DEFAULT_TAV_C),
        site.amp_c.unwrap_or(DEFAULT_AMP_C),
        site.lat_deg,
    )
}

/// Index of the start date in the weather's (consecutive) days; the weather covers it.
fn start_index(config: &SimConfig, weather: &WeatherSeries) -> u32 {
    weather
        .first_date()
        .days_until(config.management.start_date) as u32
}

/// The weather must cover the start date and last until planting, and no day from the start
/// on may have TMIN above TMAX (DSSAT-CSM's DailyWeatherCheck stops a run on such a day).
pub(super) fn check_weather_covers(
    config: &SimConfig,
    weather: &WeatherSeries,
) -> Result<(), SimError> {
    let m = &config.management;
    if weather.get(m.start_date).is_none() {
        return Err(SimError::WeatherStartsLate {
            weather_start: weather.first_date(),
            start: m.start_date,
        });
    }
    if weather.last_date() < m.plant_date {
        return Err(SimError::WeatherEndsEarly {
            weather_end: weather.last_date(),
            plant: m.plant_date,
        });
    }
    cropcrl_weather::plausibility::check_tmin_below_tmax(weather, m.start_date)?;
    Ok(())
}
