//! WGEN stochastic weather generator (Richardson 1981; Richardson & Wright 1984).
//!
//! - [`fit`]: parameters from whole years of observed daily weather.
//! - [`generate`]: any number of years from a seed, bit-identical for the same seed.
//! - [`WgenParams`]: the parameters, stored as TOML; [`WgenParams::ames`] is embedded.

pub mod fit;
pub mod fourier;
pub mod generate;
pub mod matrix3;
pub mod params;
pub mod solar;

pub use fit::{check_series, fit, fit_with, FitError, FitOptions, SeriesDefect};
pub use generate::{
    generate, try_generate, try_generate_at_climate_site, GenerateError, WgenClimate, WgenGenerator,
};
pub use params::{ConditionedCurves, MonthRain, ParamsError, ResidualModel, WgenParams};
