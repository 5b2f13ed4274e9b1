//! What a simulation is built from: the configuration (site, soil, cultivar, management,
//! CO2), the caller's decision of one day, and the checks that refuse what the model cannot
//! run.

use super::SimError;
use crate::inputs::cultivar::{Cultivar, Ecotype};
use crate::inputs::management::Management;
use crate::inputs::soil_profile::SoilProfile;
use crate::{irrigation, residue};
use cropcrl_weather::Site;
use serde::{Deserialize, Serialize};

/// Everything needed to build a simulation, except the weather.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimConfig {
    pub site: Site,
    pub soil: SoilProfile,
    pub cultivar: Cultivar,
    pub ecotype: Ecotype,
    pub management: Management,
    /// Atmospheric CO2, ppm (DSSAT's Mauna Loa value for the year when `None`).
    pub co2_ppm: Option<f64>,
}

impl SimConfig {
    /// The embedded Ames field of the reference set-up (Clarion loam ISUV950008, cultivar
    /// IB1052 with ecotype IB0001, Mauna Loa CO2) at `site` with `management`.
    pub fn ames_reference(site: Site, management: Management) -> SimConfig {
        SimConfig {
            site,
            soil: SoilProfile::isuv950008(),
            cultivar: Cultivar::ib1052(),
            ecotype: Ecotype::ib0001(),
            management,
            co2_ppm: None,
        }
    }
}

/// Maximum number of computational soil layers.
pub const MAX_LAYERS: usize = 20;

/// What the caller decides for one day, on top of the scheduled management
/// ([`Simulation::step_with`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DayManagement {
    /// Fertilizer N applied today (FE004 at 20 cm, as the reference runs), kg N/ha.
    pub n_kg_ha: f64,
    /// Irrigation applied today, mm, before the treatment's application efficiency
    /// ([`Irrigation::efficiency`](crate::Irrigation)); it joins the scheduled events of the day.
    pub irrigation_mm: f64,
}

/// Reject parameters the model cannot run with.
pub(super) fn validate(config: &SimConfig) -> Result<(), SimError> {
    let bad = |name: &str, message: String| {
        Err(SimError::InvalidParameter {
            name: name.into(),
            message,
        })
    };
    let positive = |v: f64| v > 0.0 && v.is_finite();
    let m = &config.management;
    if !(m.population_pl_m2 > 0.0 && m.population_pl_m2 <= 100.0) {
        return bad(
            "population_pl_m2",
            format!("{} is not in (0, 100]", m.population_pl_m2),
        );
    }
    if !(m.sowing_depth_cm > 0.0 && m.sowing_depth_cm < 30.0) {
        return bad(
            "sowing_depth_cm",
            format!("{} is not in (0, 30)", m.sowing_depth_cm),
        );
    }
    if !positive(m.row_spacing_cm) {
        return bad(
            "row_spacing_cm",
            format!("{} must be > 0", m.row_spacing_cm),
        );
    }
    if m.plant_date < m.start_date {
        return bad(
            "plant_date",
            format!(
                "planting {} is before the start {}",
                m.plant_date, m.start_date
            ),
        );
    }
    let c = &config.cultivar;
    for (name, v) in [
        ("P1", c.p1),
        ("P5", c.p5),
        ("G2", c.g2),
        ("G3", c.g3),
        ("PHINT", c.phint),
    ] {
        if !positive(v) {
            return bad(name, format!("{v} must be > 0"));
        }
    }
    irrigation::validate(&m.irrigation).map_err(|e| SimError::InvalidParameter {
        name: e.field,
        message: e.message,
    })?;
    if let Some(r) = &m.initial_surface_residue {
        residue::validate(r).map_err(|e| SimError::InvalidParameter {
            name: e.field,
            message: e.message,
        })?;
    }
    validate_unsimulated(m)?;
    let e = &config.ecotype;
    if !positive(e.djti_d) || !positive(e.topt_c - e.tbase_c) || !positive(e.ropt_c - e.tbase_c) {
        return bad(
            "ecotype",
            "needs DJTI > 0 and TOPT, ROPT above TBASE".into(),
        );
    }
    Ok(())
}

/// Refuse the management the simulator does not model yet (rather than ignore it).
fn validate_unsimulated(m: &Management) -> Result<(), SimError> {
    let refuse = |name: &str, message: &str| {
        Err(SimError::InvalidParameter {
            name: name.into(),
            message: message.into(),
        })
    };
    if let Some(a) = m.organic_applications.first() {
        return refuse(
            "organic_applications",
            &format!(
                "{} of {} kg/ha on {}: residue and organic fertilizer applications are not \
                 simulated",
                a.material, a.mass_kg_ha, a.date
            ),
        );
    }
    if !m.switches.water {
        return refuse(
            "switches.water",
            "WATER = N (no soil water balance, no water stress) is not simulated",
        );
    }
    if !m.switches.nitrogen {
        return refuse(
            "switches.nitrogen",
            "NITRO = N (no soil N balance, no N stress) is not simulated",
        );
    }
    Ok(())
}
