//! Daily weather for cropcrl.
//!
//! - [`WeatherSeries`]: a contiguous, ordered run of [`DailyWeather`] records at a [`Site`].
//! - `wth`: read and write DSSAT `.WTH` files, with located errors and explicit repair.
//! - `wgen`: the WGEN stochastic generator (Richardson 1981; Richardson & Wright 1984).
//! - `plausibility`: the physical bounds of daily values, refused wherever weather enters.
//! - `scenario`: climate scenarios (`t+2,p-35`) applied to a series or to the generator.

pub mod date;
pub mod defects;
pub mod monthly;
pub mod plausibility;
pub mod repair;
pub mod scenario;
pub mod series;
pub mod wgen;
pub mod wth;

pub use date::Date;
pub use series::{DailyWeather, Site, WeatherSeries};
