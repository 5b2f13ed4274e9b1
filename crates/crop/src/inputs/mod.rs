//! Simulation inputs and their DSSAT file formats.

pub mod cul_eco;
pub mod cultivar;
pub mod embedded_genotypes;
pub mod filea;
pub mod filex;
pub mod genotype_plausibility;
pub mod management;
pub mod soil_profile;
pub mod sol;
pub mod species;
