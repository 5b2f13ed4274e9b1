//! The weather a simulation consumes: a site and an unbroken run of days.

use crate::Date;
use serde::{Deserialize, Serialize};

/// A weather station (the `@ INSI LAT LONG ELEV TAV AMP REFHT WNDHT CO2` line of a `.WTH`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Site {
    /// Institute + site code (INSI), e.g. `IUAF`.
    pub code: String,
    /// Free-text description (the `*WEATHER:` title), e.g. `AMES, IA, U.S.A.`.
    pub name: String,
    pub lat_deg: f64,
    pub long_deg: f64,
    /// Elevation, m (0 when the file gives -99; the simulator does not use it).
    pub elev_m: f64,
    /// Annual mean temperature (TAV, °C); `None` when the file has -99.
    pub tav_c: Option<f64>,
    /// Annual amplitude of monthly mean temperature (AMP, °C); `None` when -99.
    pub amp_c: Option<f64>,
    /// Height of temperature measurement (REFHT, m).
    pub refht_m: Option<f64>,
    /// Height of wind measurement (WNDHT, m).
    pub wndht_m: Option<f64>,
    /// Atmospheric CO2 (ppm) given in the header, if any.
    pub co2_ppm: Option<f64>,
}

impl Site {
    /// Ames, Iowa (the IUAF station of the shared DSSAT files): the embedded default.
    pub fn ames() -> Site {
        Site {
            code: "IUAF".into(),
            name: "AMES, IA, U.S.A.".into(),
            lat_deg: 42.02,
            long_deg: -93.75,
            elev_m: 335.0,
            tav_c: Some(9.1),
            amp_c: Some(15.5),
            refht_m: Some(1.5),
            wndht_m: Some(3.0),
            co2_ppm: None,
        }
    }
}

/// One day of weather, complete (missing values are resolved before a series is built).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DailyWeather {
    pub date: Date,
    /// Solar radiation, MJ/m2/day.
    pub srad_mj_m2: f64,
    /// Maximum air temperature, °C.
    pub tmax_c: f64,
    /// Minimum air temperature, °C.
    pub tmin_c: f64,
    /// Rainfall, mm/day.
    pub rain_mm: f64,
    /// Dew point temperature, °C (optional column DEWP).
    pub dewp_c: Option<f64>,
    /// Wind run, km/day (optional column WIND).
    pub wind_km_d: Option<f64>,
    /// Photosynthetically active radiation, mol/m2/day (optional column PAR).
    pub par_mol_m2: Option<f64>,
    /// Relative humidity, % (optional column RHUM).
    pub rhum_pct: Option<f64>,
}

/// A site and an unbroken, strictly increasing run of days.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WeatherSeries {
    pub site: Site,
    days: Vec<DailyWeather>,
}

/// Why a list of days cannot form a series.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SeriesError {
    #[error("weather series is empty")]
    Empty,
    #[error("day {next} follows {prev}: days must be consecutive")]
    Gap { prev: Date, next: Date },
}

impl WeatherSeries {
    /// Build a series; the days must be consecutive.
    pub fn new(site: Site, days: Vec<DailyWeather>) -> Result<WeatherSeries, SeriesError> {
        if days.is_empty() {
            return Err(SeriesError::Empty);
        }
        for w in days.windows(2) {
            if w[0].date.succ() != w[1].date {
                return Err(SeriesError::Gap {
                    prev: w[0].date,
                    next: w[1].date,
                });
            }
        }
        Ok(WeatherSeries { site, days })
    }

    pub fn days(&self) -> &[DailyWeather] {
        &self.days
    }

    /// Mutable access to the values of each day (dates must not be changed).
    pub fn values_mut(&mut self) -> impl Iterator<Item = &mut DailyWeather> {
        self.days.iter_mut()
    }

    pub fn first_date(&self) -> Date {
        self.days[0].date
    }

    pub fn last_date(&self) -> Date {
        self.days[self.days.len() - 1].date
    }

    /// The weather of `date`, if the series covers it (O(1)).
    pub fn get(&self, date: Date) -> Option<&DailyWeather> {
        let offset = self.first_date().days_until(date);
        if offset < 0 {
            return None;
        }
        self.days.get(offset as usize)
    }
}
