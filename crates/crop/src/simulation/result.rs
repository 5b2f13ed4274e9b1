//! The season summary.

use super::SeasonStatus;
use cropcrl_weather::Date;
use serde::{Deserialize, Serialize};

/// Season summary, named like DSSAT's Summary.OUT where one exists.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeasonResult {
    pub status: SeasonStatus,
    /// HWAM: grain yield, kg dry matter/ha.
    pub yield_kg_ha: f64,
    /// CWAM: tops dry weight, kg/ha.
    pub tops_kg_ha: f64,
    /// ADAT: silking (anthesis) as days after planting.
    pub anthesis_dap: Option<i32>,
    /// MDAT: physiological maturity as days after planting.
    pub maturity_dap: Option<i32>,
    /// EDAT: emergence as days after planting.
    pub emergence_dap: Option<i32>,
    /// NUCM: season plant N uptake, kg N/ha.
    pub n_uptake_kg_ha: f64,
    /// NLCM: nitrate leached below the profile, start to harvest, kg N/ha.
    pub n_leached_kg_ha: f64,
    /// LAIX: maximum LAI.
    pub lai_max: f64,
    /// PRCM: rain from simulation start to harvest, mm.
    pub rain_mm: f64,
    /// IRCM: irrigation applied from simulation start to harvest (before the application
    /// efficiency), mm.
    #[serde(default)]
    pub irrigation_mm: f64,
    /// ETCM: evapotranspiration from start to harvest, mm.
    pub et_mm: f64,
    /// DRCM, ROCM: drainage and runoff, mm.
    pub drainage_mm: f64,
    pub runoff_mm: f64,
    /// H#AM: kernels per m2; HWUM: kernel weight, g.
    pub kernels_m2: f64,
    pub kernel_wt_g: f64,
    /// CNAM, GNAM: tops N and grain N at maturity, kg N/ha.
    pub tops_n_kg_ha: f64,
    pub grain_n_kg_ha: f64,
    /// NICM: fertilizer N applied, kg N/ha.
    pub n_applied_kg_ha: f64,
    /// Date of the last simulated day.
    pub last_date: Date,
}
