//! Why a simulation cannot be built.

use cropcrl_weather::Date;

/// Why a simulation cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error("weather starts {weather_start} but the simulation starts {start}")]
    WeatherStartsLate { weather_start: Date, start: Date },
    #[error("weather ends {weather_end}, before planting {plant}")]
    WeatherEndsEarly { weather_end: Date, plant: Date },
    #[error("invalid parameter {name}: {message}")]
    InvalidParameter { name: String, message: String },
    /// A day the season may reach has weather DSSAT refuses (TMIN above TMAX).
    #[error(transparent)]
    ImplausibleWeather(#[from] cropcrl_weather::plausibility::ImplausibleDay),
}
