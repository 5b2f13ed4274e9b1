//! WGEN stochastic weather generator (Richardson 1981; Richardson & Wright 1984).

pub mod fit;
pub mod fourier;
pub mod generate;
pub mod params;
