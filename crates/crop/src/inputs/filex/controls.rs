//! `*SIMULATION CONTROLS` of one level (DSSAT-CSM IPSIM.for): the `GENERAL` start date, the
//! `OPTIONS` and `METHODS` switches, the `MANAGEMENT` options (PLANT IRRIG FERTI RESID HARVS)
//! and the automatic-irrigation line of `AUTOMATIC MANAGEMENT`. Options the simulator does not
//! model are collected as [`Unsupported`].

use super::table::{at_level, Row, Section};
use super::unsupported::Unsupported;
use crate::inputs::management::SimulationSwitches;
use cropcrl_weather::Date;
use dssat_format::FormatError;
use std::path::Path;

/// The rows of one simulation-control level (`None` where the level has no such line).
pub(super) struct Controls<'r, 's> {
    pub general: Option<&'r Row<'s>>,
    pub options: Option<&'r Row<'s>>,
    pub methods: Option<&'r Row<'s>>,
    pub management: Option<&'r Row<'s>>,
    pub auto_irrigation: Option<&'r Row<'s>>,
}

/// Every line kind of the section, each table across all levels.
pub(super) struct ControlRows<'s> {
    general: Vec<Row<'s>>,
    options: Vec<Row<'s>>,
    methods: Vec<Row<'s>>,
    management: Vec<Row<'s>>,
    auto_irrigation: Vec<Row<'s>>,
}

impl<'s> ControlRows<'s> {
    pub fn new(section: &'s Section<'_>, file: &'s Path) -> ControlRows<'s> {
        ControlRows {
            general: section.rows(file, "SDATE"),
            options: section.rows(file, "WATER"),
            methods: section.rows(file, "EVAPO"),
            management: section.rows(file, "FERTI"),
            auto_irrigation: section.rows(file, "IMDEP"),
        }
    }

    /// The lines of level `sm`; level 0 has none (DSSAT's defaults apply).
    pub fn level(&self, sm: u32) -> Result<Controls<'_, 's>, FormatError> {
        let first = |rows: &'_ [Row<'s>]| -> Result<Option<usize>, FormatError> {
            for (i, r) in rows.iter().enumerate() {
                if sm != 0 && r.level()? == sm {
                    return Ok(Some(i));
                }
            }
            Ok(None)
        };
        Ok(Controls {
            general: first(&self.general)?.map(|i| &self.general[i]),
            options: first(&self.options)?.map(|i| &self.options[i]),
            methods: first(&self.methods)?.map(|i| &self.methods[i]),
            management: first(&self.management)?.map(|i| &self.management[i]),
            auto_irrigation: first(&self.auto_irrigation)?.map(|i| &self.auto_irrigation[i]),
        })
    }

    pub fn has_level(&self, sm: u32) -> Result<bool, FormatError> {
        Ok(!at_level(&self.general, sm)?.is_empty())
    }
}

impl Controls<'_, '_> {
    /// SDATE of the `GENERAL` line.
    pub fn start_date(&self) -> Result<Option<Date>, FormatError> {
        match self.general {
            Some(r) => r.date("SDATE"),
            None => Ok(None),
        }
    }

    /// A `MANAGEMENT` option (PLANT IRRIG FERTI RESID HARVS); `None` without the line or column.
    pub fn management(&self, name: &str) -> Result<Option<String>, FormatError> {
        match self.management {
            Some(r) => r.code(name),
            None => Ok(None),
        }
    }

    /// WATER and NITRO: `N` turns the limitation off; absent or `Y` keeps it.
    pub fn switches(&self) -> Result<SimulationSwitches, FormatError> {
        let on = |name: &str| -> Result<bool, FormatError> {
            let Some(r) = self.options else {
                return Ok(true);
            };
            match r.code(name)?.as_deref() {
                None | Some("Y") => Ok(true),
                Some("N") => Ok(false),
                Some(other) => Err(r.invalid(name, format!("{other:?} is not Y or N"))),
            }
        };
        Ok(SimulationSwitches {
            water: on("WATER")?,
            nitrogen: on("NITRO")?,
        })
    }

    /// The options and methods of this level that the simulator does not model. Tillage and
    /// chemicals count only when the treatment uses levels of them (`uses_tillage`,
    /// `uses_chemicals`), as DSSAT applies them only then.
    pub fn unsupported(
        &self,
        uses_tillage: bool,
        uses_chemicals: bool,
    ) -> Result<Vec<Unsupported>, FormatError> {
        let mut out = Vec::new();
        if let Some(r) = self.options {
            for (name, what) in [
                ("SYMBI", "symbiotic N fixation (SYMBI = Y)"),
                ("PHOSP", "the phosphorus balance (PHOSP = Y)"),
                ("POTAS", "the potassium balance (POTAS = Y)"),
                (
                    "DISES",
                    "pests and diseases (DISES = Y, damage from the FileT)",
                ),
            ] {
                if r.code(name)?.as_deref() == Some("Y") {
                    out.push(Unsupported::new(r.at(), name, what.into()));
                }
            }
            if uses_chemicals && r.code("CHEM")?.as_deref() == Some("Y") {
                out.push(Unsupported::new(
                    r.at(),
                    "CHEM",
                    "chemical applications (CHEM = Y with a *CHEMICALS level)".into(),
                ));
            }
            if uses_tillage && r.code("TILL")?.as_deref() == Some("Y") {
                out.push(Unsupported::new(
                    r.at(),
                    "TILL",
                    "tillage (TILL = Y with a *TILLAGE level)".into(),
                ));
            }
            match r.code("CO2")?.as_deref() {
                None | Some("M") => {}
                Some(other) => out.push(Unsupported::new(
                    r.at(),
                    "CO2",
                    format!("CO2 option {other} (only M, the Mauna Loa record, is simulated)"),
                )),
            }
        }
        if let Some(r) = self.methods {
            out.extend(unsupported_methods(r)?);
        }
        if let Some(r) = self.management {
            for (name, code, what) in [
                ("PLANT", "A", "automatic planting (PLANT = A)"),
                ("FERTI", "A", "automatic fertilization (FERTI = A)"),
                ("RESID", "A", "automatic residue incorporation (RESID = A)"),
            ] {
                if r.code(name)?.as_deref() == Some(code) {
                    out.push(Unsupported::new(r.at(), name, what.into()));
                }
            }
        }
        Ok(out)
    }
}

/// The methods cropcrl simulates, each with the codes it accepts. PHOTO is not used by
/// CERES-Maize (radiation use efficiency whatever the code), so R and C both run as DSSAT does.
const METHODS: [(&str, &[&str], &str); 11] = [
    ("WTHER", &["M"], "measured weather"),
    ("INCON", &["M"], "initial conditions as reported"),
    ("LIGHT", &["E"], "the light interception of CERES"),
    ("EVAPO", &["R"], "Priestley-Taylor evapotranspiration"),
    ("INFIL", &["S"], "SCS infiltration"),
    ("PHOTO", &["R", "C"], "radiation use efficiency"),
    ("HYDRO", &["R"], "Ritchie's soil water"),
    ("NSWIT", &["1"], "the CERES nitrogen balance"),
    ("MESOM", &["G"], "Godwin's (CERES) soil organic matter"),
    ("MESEV", &["S"], "Suleiman-Ritchie soil evaporation"),
    ("MESOL", &["2"], "soil layer distribution 2"),
];

fn unsupported_methods(r: &Row<'_>) -> Result<Vec<Unsupported>, FormatError> {
    let mut out = Vec::new();
    for (name, accepted, simulated) in METHODS {
        let Some(code) = r.code(name)? else { continue };
        if !accepted.contains(&code.as_str()) && code != "-99" {
            out.push(Unsupported::new(
                r.at(),
                name,
                format!(
                    "method {name} = {code} (cropcrl simulates {simulated}: {name} = {})",
                    accepted.join(" or ")
                ),
            ));
        }
    }
    Ok(out)
}
