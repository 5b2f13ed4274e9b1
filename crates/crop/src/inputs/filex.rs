//! Reading a DSSAT FileX (`.MZX`) experiment into one [`Management`] per treatment.
//!
//! Sections read (others are skipped), each table found by its header names:
//! - `*TREATMENTS`: `N R O C TNAME CU FL SA IC MP MI MF MR MC MT ME MH SM`; TNAME may hold
//!   spaces (it is the text under its header, up to the factor levels that end the line).
//! - `*CULTIVARS` (`C CR INGENO CNAME`): level CU -> cultivar id INGENO.
//! - `*FIELDS` (`L ID_FIELD WSTA ... ID_SOIL`): level FL -> weather station WSTA, soil ID_SOIL.
//! - `*INITIAL CONDITIONS`: level IC -> ICDAT, ICRT (root residue, kg/ha) and the
//!   `C ICBL SH2O SNH4 SNO3` layer table.
//! - `*PLANTING DETAILS`: level MP -> PDATE; the population is **PPOE** (plants/m2 at
//!   emergence, what CERES-Maize grows), or PPOP when PPOE is -99; PLRS row spacing (cm),
//!   PLDP sowing depth (cm).
//! - `*FERTILIZERS (INORGANIC)`: level MF -> every `FDATE FMCD FDEP FAMN` row of that level
//!   (MF = 0: no fertilizer). FDATE is a date when the simulation controls say FERTI = R
//!   (or give no FERTI), and days after planting when FERTI = D.
//! - `*HARVEST DETAILS`: level MH -> HDATE (`None` when MH = 0, HDATE = -99, or HARVS = M:
//!   harvest at maturity).
//! - `*SIMULATION CONTROLS`: level SM, `GENERAL` line -> SDATE; `MANAGEMENT` line -> FERTI
//!   and HARVS. Automatic planting or fertilization (PLANT = A, FERTI = A or N with
//!   fertilizer levels) is not simulated: PLANT = A is an error, FERTI = N drops fertilizer.
//!
//! [`Management::start_date`] is SDATE when the treatment has simulation controls, otherwise
//! ICDAT. Dates are `YYDDD` by DSSAT's rule (YY <= 35 is 20YY) or `YYYYDDD`.
//! A treatment that names a level absent from its section, or a required value that is
//! missing, is an error naming the file, line and field.

use crate::inputs::management::{
    FertilizerEvent, InitialLayer, Irrigation, Management, SimulationSwitches,
};
use cropcrl_weather::wth::parse_dssat_date;
use cropcrl_weather::Date;
use dssat_format::{is_missing, ColumnLayout, FormatError, Line, Location};
use std::collections::BTreeMap;
use std::path::Path;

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
}

/// Read every treatment of a FileX.
pub fn read_filex(path: &Path) -> Result<Vec<FilexTreatment>, FormatError> {
    parse_filex(&FormatError::read_file(path)?, path)
}

/// A data row of a FileX table: its line, its header and its whitespace tokens.
struct Row<'a> {
    file: &'a Path,
    line: Line<'a>,
    header: &'a ColumnLayout,
    tokens: Vec<&'a str>,
}

impl<'a> Row<'a> {
    fn at(&self) -> Location {
        Location::new(self.file, self.line.number)
    }

    /// Raw token of column `name`, assuming no column before it holds spaces.
    fn raw(&self, name: &str) -> Result<&'a str, FormatError> {
        let i = self.header.require(self.file, name)?;
        self.tokens
            .get(i)
            .copied()
            .ok_or_else(|| FormatError::Truncated {
                at: self.at(),
                field: name.into(),
                found: self.tokens.len(),
                expected: i + 1,
            })
    }

    /// A number, `None` for -99.
    fn number(&self, name: &str) -> Result<Option<f64>, FormatError> {
        let raw = self.raw(name)?;
        let v = raw
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| FormatError::NotANumber {
                at: self.at(),
                field: name.into(),
                value: raw.into(),
            })?;
        Ok((!is_missing(v)).then_some(v))
    }

    fn required(&self, name: &str) -> Result<f64, FormatError> {
        self.number(name)?.ok_or_else(|| FormatError::MissingValue {
            at: self.at(),
            field: name.into(),
            value: "-99".into(),
        })
    }

    fn level(&self) -> Result<u32, FormatError> {
        let name = self.header.columns[0].name.clone();
        let raw = self.tokens[0];
        raw.parse().map_err(|_| FormatError::NotANumber {
            at: self.at(),
            field: name,
            value: raw.into(),
        })
    }

    fn date(&self, name: &str) -> Result<Option<Date>, FormatError> {
        let raw = self.raw(name)?;
        if raw.parse::<f64>().is_ok_and(is_missing) {
            return Ok(None);
        }
        parse_dssat_date(raw)
            .map(Some)
            .map_err(|message| FormatError::Invalid {
                at: self.at(),
                field: name.into(),
                message,
            })
    }

    fn required_date(&self, name: &str) -> Result<Date, FormatError> {
        self.date(name)?.ok_or_else(|| FormatError::MissingValue {
            at: self.at(),
            field: name.into(),
            value: "-99".into(),
        })
    }
}

/// The tables of one `*` section: each `@` header with the rows under it.
#[derive(Default)]
struct Section<'a> {
    tables: Vec<(ColumnLayout, Vec<Line<'a>>)>,
}

impl<'a> Section<'a> {
    /// Rows of the first table whose header has `column`.
    fn rows<'s>(&'s self, file: &'s Path, column: &str) -> Vec<Row<'s>>
    where
        'a: 's,
    {
        self.tables
            .iter()
            .filter(|(h, _)| h.find(column).is_some())
            .take(1)
            .flat_map(|(h, lines)| {
                lines.iter().map(move |l| Row {
                    file,
                    line: *l,
                    header: h,
                    tokens: l.text.split_whitespace().collect(),
                })
            })
            .collect()
    }
}

/// Split the file into sections by their `*` title (upper case, first word(s) before `(`/`:`).
fn sections(text: &str) -> BTreeMap<String, (usize, Section<'_>)> {
    let mut out: BTreeMap<String, (usize, Section<'_>)> = BTreeMap::new();
    let mut current: Option<String> = None;
    for line in Line::all(text) {
        if line.is_blank() || line.is_comment() {
            continue;
        }
        if line.is_section() {
            let title = line.text.trim_start_matches('*');
            let key = title
                .split("  ")
                .next()
                .unwrap_or_default()
                .split(['(', ':'])
                .next()
                .unwrap_or_default()
                .trim()
                .to_ascii_uppercase();
            out.entry(key.clone())
                .or_insert((line.number, Section::default()));
            current = Some(key);
            continue;
        }
        let Some(section) = current.as_ref().and_then(|k| out.get_mut(k)) else {
            continue;
        };
        if line.is_header() {
            section
                .1
                .tables
                .push((ColumnLayout::parse(line), Vec::new()));
        } else if let Some((_, rows)) = section.1.tables.last_mut() {
            rows.push(line);
        }
    }
    out
}

/// Parse the text of a FileX; `file` names it in errors.
pub fn parse_filex(text: &str, file: &Path) -> Result<Vec<FilexTreatment>, FormatError> {
    let secs = sections(text);
    let section = |name: &str| -> Result<&Section<'_>, FormatError> {
        secs.get(name)
            .map(|s| &s.1)
            .ok_or_else(|| FormatError::Structure {
                at: Location::new(file, 0),
                message: format!("no *{name} section"),
            })
    };
    let empty = Section::default();
    let optional = |name: &str| secs.get(name).map_or(&empty, |s| &s.1);

    let treatments = section("TREATMENTS")?;
    let cultivars = section("CULTIVARS")?.rows(file, "INGENO");
    let fields = section("FIELDS")?.rows(file, "ID_SOIL");
    let initial = optional("INITIAL CONDITIONS");
    let ic_rows = initial.rows(file, "ICDAT");
    let ic_layers = initial.rows(file, "ICBL");
    let planting = section("PLANTING DETAILS")?.rows(file, "PDATE");
    let fert = optional("FERTILIZERS").rows(file, "FDATE");
    let harvest = optional("HARVEST DETAILS").rows(file, "HDATE");
    let controls = optional("SIMULATION CONTROLS").rows(file, "SDATE");
    let methods = optional("SIMULATION CONTROLS").rows(file, "FERTI");

    let mut out = Vec::new();
    for (header, lines) in treatments
        .tables
        .iter()
        .filter(|(h, _)| h.find("TNAME").is_some())
    {
        for line in lines {
            let t = TreatmentLine::parse(file, *line, header)?;
            out.push(resolve(
                file,
                &t,
                Levels {
                    cultivars: &cultivars,
                    fields: &fields,
                    ic_rows: &ic_rows,
                    ic_layers: &ic_layers,
                    planting: &planting,
                    fert: &fert,
                    harvest: &harvest,
                    controls: &controls,
                    methods: &methods,
                },
            )?);
        }
    }
    if out.is_empty() {
        return Err(FormatError::Structure {
            at: Location::new(file, secs.get("TREATMENTS").map_or(0, |s| s.0)),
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
}

struct Levels<'r, 's> {
    cultivars: &'r [Row<'s>],
    fields: &'r [Row<'s>],
    ic_rows: &'r [Row<'s>],
    ic_layers: &'r [Row<'s>],
    planting: &'r [Row<'s>],
    fert: &'r [Row<'s>],
    harvest: &'r [Row<'s>],
    controls: &'r [Row<'s>],
    methods: &'r [Row<'s>],
}

/// The rows of `rows` at `level`.
fn at_level<'r, 's>(rows: &'r [Row<'s>], level: u32) -> Result<Vec<&'r Row<'s>>, FormatError> {
    let mut out = Vec::new();
    for r in rows {
        if r.level()? == level {
            out.push(r);
        }
    }
    Ok(out)
}

/// The single row of `level`, or an error at the treatment line.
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
        .ok_or_else(|| FormatError::Invalid {
            at: Location::new(file, t.line),
            field: factor.into(),
            message: format!(
                "treatment {} uses level {level}, which is not in *{section}",
                t.number
            ),
        })
}

fn resolve(
    file: &Path,
    t: &TreatmentLine,
    l: Levels<'_, '_>,
) -> Result<FilexTreatment, FormatError> {
    let cultivar = one(file, t, l.cultivars, "CU", "CULTIVARS")?;
    let field = one(file, t, l.fields, "FL", "FIELDS")?;
    let plant = one(file, t, l.planting, "MP", "PLANTING DETAILS")?;

    let (ic_date, residue, initial_layers) = if t.level("IC") == 0 {
        (None, 0.0, Vec::new())
    } else {
        let ic = one(file, t, l.ic_rows, "IC", "INITIAL CONDITIONS")?;
        let layers = at_level(l.ic_layers, t.level("IC"))?
            .into_iter()
            .map(|r| {
                Ok(InitialLayer {
                    bottom_cm: r.required("ICBL")?,
                    sw: r.required("SH2O")?,
                    nh4_ppm: r.number("SNH4")?.unwrap_or(0.0),
                    no3_ppm: r.number("SNO3")?.unwrap_or(0.0),
                })
            })
            .collect::<Result<Vec<_>, FormatError>>()?;
        (ic.date("ICDAT")?, ic.number("ICRT")?.unwrap_or(0.0), layers)
    };

    // Management options of the treatment's simulation controls (PLANT FERTI HARVS).
    let method = |name: &str| -> Result<Option<String>, FormatError> {
        match at_level(l.methods, t.level("SM"))?.first() {
            Some(r) if r.header.find(name).is_some() => Ok(Some(r.raw(name)?.to_ascii_uppercase())),
            _ => Ok(None),
        }
    };
    if method("PLANT")?.as_deref() == Some("A") {
        return Err(FormatError::Invalid {
            at: Location::new(file, t.line),
            field: "PLANT".into(),
            message: format!(
                "treatment {} uses automatic planting (PLANT = A), which cropcrl does not \
                 simulate: give planting on a date (PLANT = R)",
                t.number
            ),
        });
    }
    let ferti = method("FERTI")?;
    let fertilizer = if t.level("MF") == 0 || ferti.as_deref() == Some("N") {
        Vec::new()
    } else {
        let plant_date = plant.required_date("PDATE")?;
        let rows = at_level(l.fert, t.level("MF"))?;
        if rows.is_empty() {
            one(file, t, l.fert, "MF", "FERTILIZERS")?;
        }
        rows.into_iter()
            .map(|r| {
                let date = if ferti.as_deref() == Some("D") {
                    plant_date.add_days(r.required("FDATE")? as i64)
                } else {
                    r.required_date("FDATE")?
                };
                Ok(FertilizerEvent {
                    date,
                    n_kg_ha: r.number("FAMN")?.unwrap_or(0.0),
                    material: r.raw("FMCD")?.to_string(),
                    depth_cm: r.number("FDEP")?.unwrap_or(0.0),
                })
            })
            .collect::<Result<Vec<_>, FormatError>>()?
    };

    let harvest_date = match t.level("MH") {
        _ if method("HARVS")?.as_deref() == Some("M") => None,
        0 => None,
        _ => one(file, t, l.harvest, "MH", "HARVEST DETAILS")?.date("HDATE")?,
    };
    let sdate = match t.level("SM") {
        0 => None,
        _ => one(file, t, l.controls, "SM", "SIMULATION CONTROLS")?.date("SDATE")?,
    };
    let start_date = sdate.or(ic_date).ok_or_else(|| FormatError::Invalid {
        at: Location::new(file, t.line),
        field: "SM".into(),
        message: format!(
            "treatment {} has no simulation start: neither SDATE nor ICDAT is given",
            t.number
        ),
    })?;

    let population = match plant.number("PPOE")? {
        Some(p) => p,
        None => plant.required("PPOP")?,
    };
    Ok(FilexTreatment {
        number: t.number,
        name: t.name.clone(),
        cultivar_id: cultivar.raw("INGENO")?.to_string(),
        soil_id: field.raw("ID_SOIL")?.to_string(),
        weather_station: field.raw("WSTA")?.to_string(),
        management: Management {
            start_date,
            plant_date: plant.required_date("PDATE")?,
            population_pl_m2: population,
            row_spacing_cm: plant.required("PLRS")?,
            sowing_depth_cm: plant.required("PLDP")?,
            fertilizer,
            initial_layers,
            initial_root_residue_kg_ha: residue,
            irrigation: Irrigation::default(),
            initial_surface_residue: None,
            organic_applications: Vec::new(),
            switches: SimulationSwitches::default(),
        },
        harvest_date,
    })
}
