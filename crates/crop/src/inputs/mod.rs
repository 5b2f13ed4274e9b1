//! Simulation inputs and their DSSAT file formats.

pub mod cultivar;
pub mod management;
pub mod soil_profile;
