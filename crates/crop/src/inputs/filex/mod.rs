//! Reading a DSSAT FileX (`.MZX`) experiment into one [`Management`] per treatment, as
//! DSSAT-CSM reads it (InputModule `IPEXP`, `IPSIM`, `IPENV`, IPMAN.for).
//!
//! Sections read, each table found by its header names and every table of a section taken
//! (DSSAT repeats a table under each level, e.g. `@C ICBL SH2O SNH4 SNO3` per initial
//! condition):
//! - `*TREATMENTS`: `N R O C TNAME CU FL SA IC MP MI MF MR MC MT ME MH SM`; TNAME may hold
//!   spaces (it is the text under its header, up to the factor levels that end the line).
//! - `*CULTIVARS` (`C CR INGENO CNAME`): level CU -> cultivar id INGENO.
//! - `*FIELDS` (`L ID_FIELD WSTA ... ID_SOIL`): level FL -> weather station WSTA, soil ID_SOIL.
//! - `*INITIAL CONDITIONS`: level IC -> ICDAT, ICRT (root residue, kg/ha), the surface residue
//!   ICRES ICREN ICRIP ICRID and the `C ICBL SH2O SNH4 SNO3` layer table.
//! - `*PLANTING DETAILS`: level MP -> PDATE; the population is **PPOE** (plants/m2 at
//!   emergence, what CERES-Maize grows), or PPOP when PPOE is -99; PLRS row spacing (cm),
//!   PLDP sowing depth (cm).
//! - `*IRRIGATION AND WATER MANAGEMENT`: level MI, see [`irrigation`].
//! - `*FERTILIZERS (INORGANIC)`: level MF -> every `FDATE FMCD FDEP FAMN` row of that level
//!   (MF = 0: no fertilizer). FDATE is a date when FERTI = R (or no FERTI), days after
//!   planting when FERTI = D; FERTI = N drops the fertilizer, as DSSAT does.
//! - `*RESIDUES AND ORGANIC FERTILIZER`: level MR, see [`residue`].
//! - `*ENVIRONMENT MODIFICATIONS`: level ME, see [`environment`].
//! - `*HARVEST DETAILS`: level MH -> HDATE (`None` when MH = 0, HDATE = -99, or HARVS = M:
//!   harvest at maturity; HARVS = D: HDATE days after planting).
//! - `*SIMULATION CONTROLS`: level SM, see [`controls`]: SDATE, WATER/NITRO switches and the
//!   options and methods that are not simulated.
//!
//! [`Management::start_date`] is SDATE when the treatment has simulation controls, otherwise
//! ICDAT. Dates are `YYDDD` by DSSAT's rule (YY <= 35 is 20YY) or `YYYYDDD`.
//! A treatment that names a level absent from its section, or a required value that is
//! missing or implausible, is an error naming the file, line and field. What the simulator
//! does not model (pests, P, K, tillage, chemicals, automatic planting or fertilization, rice
//! floods, other methods) is refused under [`UnsupportedPolicy::Refuse`], or kept in
//! [`FilexTreatment::ignored`] under [`UnsupportedPolicy::Ignore`].

mod controls;
pub mod environment;
mod irrigation;
mod repaired;
mod residue;
mod table;
mod unsupported;

pub use environment::{Adjustment, EnvironmentModification};
pub use repaired::Repaired;
pub use unsupported::{Unsupported, UnsupportedPolicy};

use crate::fertilizer::{check_material, placement_of_method, Placement};
use crate::inputs::management::{FertilizerEvent, InitialLayer, Management};
use crate::inputs::soil_profile::SoilProfile;
use controls::{ControlRows, Controls};
use cropcrl_weather::Date;
use dssat_format::{ColumnLayout, FormatError, Line, Location};
use irrigation::{read_irrigation, IrrigationInputs};
use std::path::{Path, PathBuf};
use table::{at_level, sections, Row, Section};

/// One treatment of a FileX, with its management resolved from the factor levels.
#[derive(Debug, Clone, PartialEq)]
pub struct FilexTreatment {
    /// Treatment number N.
    pub number: u32,
    /// TNAME.
    pub name: String,
    /// INGENO of the cultivar level, e.g. `IB1052`.
    pub cultivar_id: String,
    /// ID_SOIL of the field level, e.g. `ISUV950008`.
    pub soil_id: String,
    /// WSTA of the field level, e.g. `IUAF9901` (the weather file is `IUAF9901.WTH`).
    pub weather_station: String,
    pub management: Management,
    /// HDATE of the harvest level; `None` when not set or when HARVS = M (at maturity).
    pub harvest_date: Option<Date>,
    /// The environment modifications of level ME, in file order.
    pub environment: Vec<EnvironmentModification>,
    /// What the treatment asks for that is not simulated (only under
    /// [`UnsupportedPolicy::Ignore`]; reading refuses it otherwise).
    pub ignored: Vec<Unsupported>,
    /// What the FileX leaves missing that DSSAT fills in, filled in the same way.
    pub repaired: Vec<Repaired>,
    /// Where the dated inputs were read, for the checks against soil and weather.
    pub source: SourceLines,
}

/// File and line of each initial layer and dated event of a treatment.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SourceLines {
    pub file: PathBuf,
    /// The treatment line.
    pub treatment: usize,
    pub initial_layers: Vec<usize>,
    pub fertilizer: Vec<usize>,
    pub irrigation: Vec<usize>,
}

impl FilexTreatment {
    /// SH2O of every initial layer within 0..SSAT of the soil layer it starts in. Layers that
    /// start below the profile's bottom are not used (DSSAT maps the initial conditions onto
    /// the soil's layers), so they are not checked.
    pub fn check_initial_water(&self, soil: &SoilProfile) -> Result<(), FormatError> {
        let layers = &self.management.initial_layers;
        let mut top_cm = 0.0;
        for (layer, line) in layers.iter().zip(&self.source.initial_layers) {
            let soil_layer = soil.layers.iter().find(|s| s.bottom_cm > top_cm);
            if let Some(s) = soil_layer {
                if !(0.0..=s.sat).contains(&layer.sw) {
                    return Err(FormatError::Invalid {
                        at: Location::new(&self.source.file, *line),
                        field: "SH2O".into(),
                        message: format!(
                            "{} cm3/cm3 is not within 0..{} (SSAT of soil {} at {}-{} cm)",
                            layer.sw, s.sat, soil.id, top_cm, layer.bottom_cm
                        ),
                    });
                }
            }
            top_cm = layer.bottom_cm;
        }
        Ok(())
    }

    /// Every fertilizer and irrigation date on or before the harvest date (HDATE) and
    /// `last_day` (the end of the weather): an event after either would never be applied.
    pub fn check_dates_before(&self, last_day: Date) -> Result<(), FormatError> {
        let m = &self.management;
        let fert = m.fertilizer.iter().map(|f| f.date);
        let irr = m.irrigation.events.iter().map(|e| e.date);
        for (field, dates, lines) in [
            ("FDATE", fert.collect::<Vec<_>>(), &self.source.fertilizer),
            ("IDATE", irr.collect::<Vec<_>>(), &self.source.irrigation),
        ] {
            for (date, line) in dates.iter().zip(lines) {
                let message = match self.harvest_date {
                    Some(harvest) if *date > harvest => format!(
                        "{date} is after the harvest on {harvest} (HDATE): it would never be \
                         applied"
                    ),
                    _ if *date > last_day => {
                        format!("{date} is after the end of the season's weather ({last_day})")
                    }
                    _ => continue,
                };
                return Err(FormatError::Invalid {
                    at: Location::new(&self.source.file, *line),
                    field: field.into(),
                    message,
                });
            }
        }
        Ok(())
    }
}

/// Read every treatment of a FileX, refusing what is not simulated.
pub fn read_filex(path: &Path) -> Result<Vec<FilexTreatment>, FormatError> {
    read_filex_with(path, UnsupportedPolicy::Refuse)
}

/// Read every treatment of a FileX under `policy`.
pub fn read_filex_with(
    path: &Path,
    policy: UnsupportedPolicy,
) -> Result<Vec<FilexTreatment>, FormatError> {
    parse_filex_with(&FormatError::read_file(path)?, path, policy)
}

/// Parse the text of a FileX, refusing what is not simulated; `file` names it in errors.
pub fn parse_filex(text: &str, file: &Path) -> Result<Vec<FilexTreatment>, FormatError> {
    parse_filex_with(text, file, UnsupportedPolicy::Refuse)
}

/// Parse the text of a FileX under `policy`; `file` names it in errors.
pub fn parse_filex_with(
    text: &str,
    file: &Path,
    policy: UnsupportedPolicy,
) -> Result<Vec<FilexTreatment>, FormatError> {
    let secs = sections(text);
    // A section is found by the start of its title, as DSSAT's FIND does (`*TILLAGE AND
    // ROTATIONS`, `*TILLAGE`).
    let find = |name: &str| secs.iter().find(|(k, _)| k.starts_with(name)).map(|s| s.1);
    let section = |name: &str| -> Result<&Section<'_>, FormatError> {
        find(name).ok_or_else(|| FormatError::Structure {
            at: Location::new(file, 0),
            message: format!("no *{name} section"),
        })
    };
    let empty = Section::default();
    let optional = |name: &str| find(name).unwrap_or(&empty);

    let treatments = section("TREATMENTS")?;
    let initial = optional("INITIAL");
    let irrigation = optional("IRRIGATION");
    let levels = Levels {
        cultivars: section("CULTIVARS")?.rows(file, "INGENO"),
        fields: section("FIELDS")?.rows(file, "ID_SOIL"),
        ic_rows: initial.rows(file, "ICDAT"),
        ic_layers: initial.rows(file, "ICBL"),
        planting: section("PLANTING")?.rows(file, "PDATE"),
        irrigation_headers: irrigation.rows(file, "EFIR"),
        irrigation_events: irrigation.rows(file, "IDATE"),
        fert: optional("FERTILIZERS").rows(file, "FDATE"),
        residues: optional("RESIDUES").rows(file, "RDATE"),
        tillage: optional("TILLAGE").all_rows(file),
        chemicals: optional("CHEMICALS").all_rows(file),
        environment: optional("ENVIRONMENT").rows(file, "ODATE"),
        harvest: optional("HARVEST").rows(file, "HDATE"),
        controls: ControlRows::new(optional("SIMULATION"), file),
    };

    let mut out = Vec::new();
    for (header, lines) in treatments
        .tables
        .iter()
        .filter(|(h, _)| h.find("TNAME").is_some())
    {
        for line in lines {
            let t = TreatmentLine::parse(file, *line, header)?;
            let treatment = resolve(file, &t, &levels)?;
            if policy == UnsupportedPolicy::Refuse {
                if let Some(u) = treatment.ignored.first() {
                    return Err(u.to_error());
                }
            }
            out.push(treatment);
        }
    }
    if out.is_empty() {
        return Err(FormatError::Structure {
            at: Location::new(file, secs.get("TREATMENTS").map_or(0, |s| s.line)),
            message: "no treatment lines under `@N R O C TNAME ...`".into(),
        });
    }
    Ok(out)
}

/// A treatment line: number, name and factor levels by name.
struct TreatmentLine {
    line: usize,
    number: u32,
    name: String,
    levels: Vec<(String, u32)>,
}

impl TreatmentLine {
    fn parse(file: &Path, line: Line<'_>, h: &ColumnLayout) -> Result<TreatmentLine, FormatError> {
        let at = || Location::new(file, line.number);
        let name_idx = h.require(file, "TNAME")?;
        let level_names: Vec<&str> = h.names().skip(name_idx + 1).collect();
        let tokens: Vec<&str> = line.text.split_whitespace().collect();
        let n_after = level_names.len();
        if tokens.len() < name_idx + n_after {
            return Err(FormatError::Truncated {
                at: at(),
                field: level_names.last().copied().unwrap_or("TNAME").into(),
                found: tokens.len(),
                expected: name_idx + n_after + 1,
            });
        }
        let levels_raw = &tokens[tokens.len() - n_after..];
        let name_tokens = &tokens[name_idx..tokens.len() - n_after];
        let number_raw = tokens[0];
        let number = number_raw.parse().map_err(|_| FormatError::NotANumber {
            at: at(),
            field: "N".into(),
            value: number_raw.into(),
        })?;
        let mut levels = Vec::new();
        for (name, raw) in level_names.iter().zip(levels_raw) {
            let v = raw.parse().map_err(|_| FormatError::NotANumber {
                at: at(),
                field: (*name).into(),
                value: (*raw).into(),
            })?;
            levels.push((name.to_string(), v));
        }
        Ok(TreatmentLine {
            line: line.number,
            number,
            name: name_tokens.join(" "),
            levels,
        })
    }

    fn level(&self, name: &str) -> u32 {
        self.levels
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
            .map_or(0, |l| l.1)
    }

    fn at(&self, file: &Path) -> Location {
        Location::new(file, self.line)
    }
}

/// The rows of every section a treatment draws on.
struct Levels<'s> {
    cultivars: Vec<Row<'s>>,
    fields: Vec<Row<'s>>,
    ic_rows: Vec<Row<'s>>,
    ic_layers: Vec<Row<'s>>,
    planting: Vec<Row<'s>>,
    irrigation_headers: Vec<Row<'s>>,
    irrigation_events: Vec<Row<'s>>,
    fert: Vec<Row<'s>>,
    residues: Vec<Row<'s>>,
    tillage: Vec<Row<'s>>,
    chemicals: Vec<Row<'s>>,
    environment: Vec<Row<'s>>,
    harvest: Vec<Row<'s>>,
    controls: ControlRows<'s>,
}

/// The single row of the treatment's level of `factor`, or an error at the treatment line.
fn one<'r, 's>(
    file: &Path,
    t: &TreatmentLine,
    rows: &'r [Row<'s>],
    factor: &str,
    section: &str,
) -> Result<&'r Row<'s>, FormatError> {
    let level = t.level(factor);
    at_level(rows, level)?
        .into_iter()
        .next()
        .ok_or_else(|| missing_level(file, t, factor, section))
}

fn missing_level(file: &Path, t: &TreatmentLine, factor: &str, section: &str) -> FormatError {
    FormatError::Invalid {
        at: t.at(file),
        field: factor.into(),
        message: format!(
            "treatment {} uses level {}, which is not in *{section}",
            t.number,
            t.level(factor)
        ),
    }
}

/// Initial conditions of level IC: ICDAT, layers (with their lines), ICRT and surface residue.
struct Initial {
    date: Option<Date>,
    layers: Vec<InitialLayer>,
    lines: Vec<usize>,
    root_residue_kg_ha: f64,
    surface_residue: Option<crate::inputs::management::SurfaceResidue>,
}

fn initial_conditions(
    file: &Path,
    t: &TreatmentLine,
    l: &Levels<'_>,
) -> Result<Initial, FormatError> {
    if t.level("IC") == 0 {
        return Ok(Initial {
            date: None,
            layers: Vec::new(),
            lines: Vec::new(),
            root_residue_kg_ha: 0.0,
            surface_residue: None,
        });
    }
    let ic = one(file, t, &l.ic_rows, "IC", "INITIAL CONDITIONS")?;
    let rows = at_level(&l.ic_layers, t.level("IC"))?;
    let mut layers = Vec::new();
    let mut top_cm = 0.0;
    for r in &rows {
        let bottom_cm = r.required("ICBL")?;
        if bottom_cm <= top_cm {
            return Err(r.invalid(
                "ICBL",
                format!("layer bottom {bottom_cm} cm must be below the previous {top_cm} cm"),
            ));
        }
        top_cm = bottom_cm;
        layers.push(InitialLayer {
            bottom_cm,
            sw: r.required("SH2O")?,
            nh4_ppm: non_negative_or_zero(r, "SNH4")?,
            no3_ppm: non_negative_or_zero(r, "SNO3")?,
        });
    }
    Ok(Initial {
        date: ic.date("ICDAT")?,
        lines: rows.iter().map(|r| r.line.number).collect(),
        layers,
        root_residue_kg_ha: non_negative_or_zero(ic, "ICRT")?,
        surface_residue: residue::initial_residue(ic)?,
    })
}

fn non_negative_or_zero(r: &Row<'_>, name: &str) -> Result<f64, FormatError> {
    match r.number(name)? {
        Some(v) if v < 0.0 => Err(r.invalid(name, format!("{v} must not be negative"))),
        v => Ok(v.unwrap_or(0.0)),
    }
}

/// The fertilizer of level MF under the FERTI option, each event with its line. A method DSSAT
/// does not recognise (FACD -99 or outside AP001..AP020) is read as AP001, surface broadcast,
/// as DSSAT's IPMAN does, and reported; a method cropcrl does not place is not simulated.
fn fertilizer(
    file: &Path,
    t: &TreatmentLine,
    l: &Levels<'_>,
    ferti: Option<&str>,
    plant_date: Date,
    notes: &mut ReadNotes,
) -> Result<Vec<(FertilizerEvent, usize)>, FormatError> {
    // FERTI = A is refused with the simulation options; N: DSSAT applies none.
    if t.level("MF") == 0 || matches!(ferti, Some("N") | Some("A")) {
        return Ok(Vec::new());
    }
    let rows = at_level(&l.fert, t.level("MF"))?;
    if rows.is_empty() {
        return Err(missing_level(file, t, "MF", "FERTILIZERS"));
    }
    let dap = (ferti == Some("D")).then_some(plant_date);
    let mut out = Vec::new();
    for r in rows {
        let material = r.raw("FMCD")?.to_ascii_uppercase();
        check_material(&material).map_err(|m| r.invalid("FMCD", m))?;
        let Some(placement) = fertilizer_method(r, notes)? else {
            continue;
        };
        let event = FertilizerEvent {
            date: r.date_or_dap("FDATE", dap)?,
            n_kg_ha: non_negative_or_zero(r, "FAMN")?,
            material,
            depth_cm: non_negative_or_zero(r, "FDEP")?,
            placement,
        };
        out.push((event, r.line.number));
    }
    Ok(out)
}

/// The placement of a fertilizer row's FACD (`None`: not simulated, noted as ignored).
fn fertilizer_method(r: &Row<'_>, notes: &mut ReadNotes) -> Result<Option<Placement>, FormatError> {
    let raw = if r.has("FACD") { r.raw("FACD")? } else { "-99" };
    let code = raw.to_ascii_uppercase();
    // IPMAN reads the number of characters 3-5 and takes AP001 outside 1..20.
    let number = code.get(2..5).and_then(|n| n.trim().parse::<u32>().ok());
    let method = match number {
        Some(m) if (1..=20).contains(&m) => m,
        _ => {
            notes.repaired.push(Repaired {
                at: r.at(),
                field: "FACD".into(),
                what: format!("application method {raw} read as AP001, broadcast on the surface, not incorporated"),
            });
            1
        }
    };
    match placement_of_method(method) {
        Ok(p) => Ok(Some(p)),
        Err(why) => {
            notes.ignored.push(Unsupported::new(
                r.at(),
                "FACD",
                format!("fertilizer application method {code}: {why}"),
            ));
            Ok(None)
        }
    }
}

/// What reading a treatment refused (kept under `--ignore-unsupported`) and repaired.
#[derive(Default)]
struct ReadNotes {
    ignored: Vec<Unsupported>,
    repaired: Vec<Repaired>,
}

/// HDATE under the HARVS option: M (or no level) at maturity, R on the date, D days after
/// planting; other options are not simulated.
fn harvest_date(
    file: &Path,
    t: &TreatmentLine,
    l: &Levels<'_>,
    c: &Controls<'_, '_>,
    plant_date: Date,
    ignored: &mut Vec<Unsupported>,
) -> Result<Option<Date>, FormatError> {
    let harvs = c.management("HARVS")?;
    match harvs.as_deref() {
        Some("M") => return Ok(None),
        None | Some("R") | Some("D") => {}
        Some(other) => {
            let at = c.management.map_or(t.at(file), |r| r.at());
            ignored.push(Unsupported::new(
                at,
                "HARVS",
                format!("harvest option {other} (simulated: M at maturity, R or D on a date)"),
            ));
            return Ok(None);
        }
    }
    if t.level("MH") == 0 {
        return Ok(None);
    }
    let r = one(file, t, &l.harvest, "MH", "HARVEST DETAILS")?;
    if harvs.as_deref() == Some("D") {
        return Ok(r.number("HDATE")?.map(|d| plant_date.add_days(d as i64)));
    }
    r.date("HDATE")
}

/// The environment modifications of level ME (with the ones not simulated).
fn environment(
    file: &Path,
    t: &TreatmentLine,
    l: &Levels<'_>,
    start: Date,
    ignored: &mut Vec<Unsupported>,
) -> Result<Vec<EnvironmentModification>, FormatError> {
    if t.level("ME") == 0 {
        return Ok(Vec::new());
    }
    let rows = at_level(&l.environment, t.level("ME"))?;
    if rows.is_empty() {
        return Err(missing_level(file, t, "ME", "ENVIRONMENT MODIFICATIONS"));
    }
    let mods = rows
        .into_iter()
        .map(|r| Ok((r, environment::parse_modification(r)?)))
        .collect::<Result<Vec<_>, FormatError>>()?;
    ignored.extend(environment::unsupported_modifications(&mods, start));
    Ok(mods.into_iter().map(|(_, m)| m).collect())
}

/// Tillage or chemical rows at the treatment's level (those DSSAT would apply).
fn uses_level(rows: &[Row<'_>], level: u32) -> Result<bool, FormatError> {
    if level == 0 {
        return Ok(false);
    }
    for r in rows {
        if r.tokens.first().and_then(|t| t.parse::<u32>().ok()) == Some(level) {
            return Ok(true);
        }
    }
    Ok(false)
}

fn resolve(file: &Path, t: &TreatmentLine, l: &Levels<'_>) -> Result<FilexTreatment, FormatError> {
    let cultivar = one(file, t, &l.cultivars, "CU", "CULTIVARS")?;
    let field = one(file, t, &l.fields, "FL", "FIELDS")?;
    let plant = one(file, t, &l.planting, "MP", "PLANTING DETAILS")?;
    let plant_date = plant.required_date("PDATE")?;
    let initial = initial_conditions(file, t, l)?;

    if t.level("SM") != 0 && !l.controls.has_level(t.level("SM"))? {
        return Err(missing_level(file, t, "SM", "SIMULATION CONTROLS"));
    }
    let c = l.controls.level(t.level("SM"))?;
    let tillage = uses_level(&l.tillage, t.level("MT"))?;
    let mut ignored = c.unsupported(tillage, uses_level(&l.chemicals, t.level("MC"))?)?;
    if tillage && c.options.is_none() {
        ignored.push(Unsupported::new(
            t.at(file),
            "MT",
            "tillage (a *TILLAGE level)".into(),
        ));
    }

    let start_date = c
        .start_date()?
        .or(initial.date)
        .ok_or_else(|| FormatError::Invalid {
            at: t.at(file),
            field: "SM".into(),
            message: format!(
                "treatment {} has no simulation start: neither SDATE nor ICDAT is given",
                t.number
            ),
        })?;

    let ferti = c.management("FERTI")?;
    let mut notes = ReadNotes::default();
    let fert = fertilizer(file, t, l, ferti.as_deref(), plant_date, &mut notes)?;
    ignored.append(&mut notes.ignored);
    let (irrigation, irrigation_ignored) = read_irrigation(&IrrigationInputs {
        headers: &l.irrigation_headers,
        events: &l.irrigation_events,
        level: t.level("MI"),
        option: c.management("IRRIG")?,
        auto_line: c.auto_irrigation,
        plant_date,
        start_date,
        treatment_at: t.at(file),
    })?;
    ignored.extend(irrigation_ignored);
    let irrigation_lines = at_level(&l.irrigation_events, t.level("MI"))?
        .iter()
        .map(|r| r.line.number)
        .take(irrigation.events.len())
        .collect();
    let organic_applications = residue::organic_applications(
        &l.residues,
        t.level("MR"),
        c.management("RESID")?.as_deref(),
        plant_date,
        start_date,
        &t.at(file),
    )?;
    let harvest_date = harvest_date(file, t, l, &c, plant_date, &mut ignored)?;
    let environment = environment(file, t, l, start_date, &mut ignored)?;

    let population = match plant.number("PPOE")? {
        Some(p) => p,
        None => plant.required("PPOP")?,
    };
    if population <= 0.0 {
        let field = if plant.number("PPOE")?.is_some() {
            "PPOE"
        } else {
            "PPOP"
        };
        return Err(plant.invalid(
            field,
            format!("population {population} plants/m2 must be positive"),
        ));
    }
    Ok(FilexTreatment {
        number: t.number,
        name: t.name.clone(),
        cultivar_id: cultivar.raw("INGENO")?.to_string(),
        soil_id: field.raw("ID_SOIL")?.to_string(),
        weather_station: field.raw("WSTA")?.to_string(),
        management: Management {
            start_date,
            plant_date,
            population_pl_m2: population,
            row_spacing_cm: plant.required("PLRS")?,
            sowing_depth_cm: plant.required("PLDP")?,
            fertilizer: fert.iter().map(|(f, _)| f.clone()).collect(),
            initial_layers: initial.layers,
            initial_root_residue_kg_ha: initial.root_residue_kg_ha,
            irrigation,
            initial_surface_residue: initial.surface_residue,
            organic_applications,
            switches: c.switches()?,
        },
        harvest_date,
        environment,
        ignored,
        repaired: notes.repaired,
        source: SourceLines {
            file: file.to_path_buf(),
            treatment: t.line,
            initial_layers: initial.lines,
            fertilizer: fert.iter().map(|(_, line)| *line).collect(),
            irrigation: irrigation_lines,
        },
    })
}
