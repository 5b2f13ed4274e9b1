//! Biomass production (RUE, light interception, CO2, stresses) and partitioning to organs.
