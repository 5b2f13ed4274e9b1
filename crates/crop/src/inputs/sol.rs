//! Reading and writing DSSAT `.SOL` soil profile files.
//!
//! A `.SOL` file holds many profiles, each starting with a `*ID  description` line:
//! ```text
//! *ISUV950008  AEES, AMES  -99     152 CLARION LOAM
//! @SITE        COUNTRY          LAT     LONG SCS FAMILY
//!  -99         -99            42.000     -99  TYPIC HAPLUDOLL, ...
//! @ SCOM  SALB  SLU1  SLDR  SLRO  SLNF  SLPF  SMHB  SMPX  SMKE
//!    -99  0.09   9.8  0.40  84.0  0.50  1.00 IB001 IB001 IB001
//! @  SLB  SLMH  SLLL  SDUL  SSAT  SRGF  SSKS  SBDM  SLOC  SLCL  SLSI  SLCF  SLNI  SLHW  SLHB  SCEC  SADC
//!      5   -99 0.110 0.300 0.361 1.000  3.30  1.45  2.03  21.0   -99   -99   -99   6.4   -99   -99   -99
//! ```
//! Columns are found by header name. Required, and an error (file, line, field) when absent or
//! `-99`: SALB SLU1 SLDR SLRO; SLB SLLL SDUL SSAT SRGF SBDM SLOC. SLNF and SLPF of `-99` (or
//! absent) are 1.0, DSSAT's default (no reduction). SSKS SLCL SLSI SLCF SLNI SLHW SLHB SCEC are
//! `None` when `-99`. SLMH and SADC are read past, not kept. Extra layer tables of a profile
//! (`@  SLB  SLPX  SLPT ...`) are skipped. Each layer must satisfy 0 <= SLLL < SDUL < SSAT <= 1,
//! 0 <= SRGF <= 1, and layer bottoms must increase.
//!
//! As DSSAT-CSM's SOILDYN, a bulk density SBDM that is -99 or below 0.001 g/cm3 is taken as
//! 1.2, and a pH SLHW outside 1..10 (other than -99) as 7.0, each listed in
//! [`SoilProfile::repaired`]. (A pH or CEC of -99 is SOILDYN's 7.0 or 15.5 cmol/kg in the
//! computational layers, `SoilLayers`.) An organic carbon SLOC below 0.001 % is refused: DSSAT estimates
//! it from texture, which cropcrl does not.

use crate::inputs::soil_profile::{SoilLayerInput, SoilProfile};
use dssat_format::{format_exact, is_missing, ColumnLayout, FormatError, Line, Location};
use std::fmt::Write as _;
use std::path::Path;

/// Read the profile `id` (e.g. `ISUV950008`) from a `.SOL` file. Only that profile is
/// parsed, as DSSAT reads only the profile it needs: another, broken profile of the file is
/// no error.
pub fn read_profile(path: &Path, id: &str) -> Result<SoilProfile, FormatError> {
    parse_profile(&FormatError::read_file(path)?, path, id)
}

/// Parse the profile `id` of a `.SOL` text; `file` names it in errors.
pub fn parse_profile(text: &str, file: &Path, id: &str) -> Result<SoilProfile, FormatError> {
    let mut ids = Vec::new();
    let mut selected = Vec::new();
    let mut inside = false;
    for line in Line::all(text) {
        if line.is_section() {
            let this = profile_id(line.text);
            inside = !this.eq_ignore_ascii_case("SOILS") && this.eq_ignore_ascii_case(id);
            if !this.eq_ignore_ascii_case("SOILS") {
                ids.push(this.to_string());
            }
        }
        if inside {
            selected.push(line);
        }
    }
    if let Some(p) = parse_lines(selected.into_iter(), file)?.into_iter().next() {
        return Ok(p);
    }
    Err(FormatError::Structure {
        at: Location::new(file, 0),
        message: format!(
            "no soil profile {id:?} (the file has: {})",
            if ids.is_empty() {
                "none".to_string()
            } else {
                ids.join(", ")
            }
        ),
    })
}

/// The id of a `*ID  description` line (`SOILS` for the file's `*SOILS:` title).
fn profile_id(text: &str) -> &str {
    let body = text.trim_start_matches('*');
    let id = body.split(char::is_whitespace).next().unwrap_or_default();
    if id.to_ascii_uppercase().starts_with("SOILS") {
        "SOILS"
    } else {
        id
    }
}

/// Every profile of a `.SOL` file, in file order; `file` names it in errors.
pub fn parse_profiles(text: &str, file: &Path) -> Result<Vec<SoilProfile>, FormatError> {
    parse_lines(Line::all(text), file)
}

fn parse_lines<'a>(
    lines: impl Iterator<Item = Line<'a>>,
    file: &Path,
) -> Result<Vec<SoilProfile>, FormatError> {
    let mut out = Vec::new();
    let mut current: Option<Builder> = None;
    let mut table = Table::None;
    for line in lines {
        if line.is_blank() || line.is_comment() {
            continue;
        }
        if line.is_section() {
            if let Some(b) = current.take() {
                out.push(b.finish(file)?);
            }
            table = Table::None;
            if !line.text.to_ascii_uppercase().starts_with("*SOILS") {
                current = Some(Builder::new(line));
            }
            continue;
        }
        let Some(b) = current.as_mut() else {
            return Err(FormatError::Structure {
                at: Location::new(file, line.number),
                message: "line outside any soil profile (profiles start with `*ID`)".into(),
            });
        };
        if line.is_header() {
            table = Table::classify(ColumnLayout::parse(line));
            continue;
        }
        match &table {
            Table::Site(h) => b.lat_deg = site_lat(file, line, h)?,
            Table::Surface(h) => b.surface = Some(surface(file, line, h)?),
            Table::Layers(h) => {
                let l = layer(file, line, h, &mut b.repaired)?;
                b.layers.push((line.number, l));
            }
            Table::Other => {}
            Table::None => {
                return Err(FormatError::Structure {
                    at: Location::new(file, line.number),
                    message: "data line before any @ header in the profile".into(),
                })
            }
        }
    }
    if let Some(b) = current.take() {
        out.push(b.finish(file)?);
    }
    Ok(out)
}

/// Which table the current `@` header starts.
enum Table {
    None,
    Site(ColumnLayout),
    Surface(ColumnLayout),
    Layers(ColumnLayout),
    /// A second layer table (`SLPX ...`) or anything else: skipped.
    Other,
}

impl Table {
    fn classify(h: ColumnLayout) -> Table {
        if h.find("SLLL").is_some() {
            Table::Layers(h)
        } else if h.find("SALB").is_some() {
            Table::Surface(h)
        } else if h.find("SITE").is_some() || h.find("LAT").is_some() {
            Table::Site(h)
        } else {
            Table::Other
        }
    }
}

struct Surface {
    albedo: f64,
    slu1_mm: f64,
    drainage_rate: f64,
    runoff_curve: f64,
    mineralization_factor: f64,
    fertility_factor: f64,
}

struct Builder {
    id: String,
    description: String,
    line: usize,
    lat_deg: Option<f64>,
    surface: Option<Surface>,
    layers: Vec<(usize, SoilLayerInput)>,
    repaired: Vec<String>,
}

impl Builder {
    fn new(line: Line<'_>) -> Builder {
        let body = line.text.trim_start_matches('*');
        let (id, description) = match body.split_once(char::is_whitespace) {
            Some((id, rest)) => (id, rest.trim()),
            None => (body.trim(), ""),
        };
        Builder {
            id: id.to_string(),
            description: description.to_string(),
            line: line.number,
            lat_deg: None,
            surface: None,
            layers: Vec::new(),
            repaired: Vec::new(),
        }
    }

    fn finish(self, file: &Path) -> Result<SoilProfile, FormatError> {
        let at = Location::new(file, self.line);
        let s = self.surface.ok_or_else(|| FormatError::Structure {
            at: at.clone(),
            message: format!(
                "profile {} has no surface line (@ SCOM SALB SLU1 ...)",
                self.id
            ),
        })?;
        if self.layers.is_empty() {
            return Err(FormatError::Structure {
                at,
                message: format!("profile {} has no layers (@  SLB  SLMH  SLLL ...)", self.id),
            });
        }
        check_depths(file, &self.layers)?;
        Ok(SoilProfile {
            id: self.id,
            description: self.description,
            albedo: s.albedo,
            slu1_mm: s.slu1_mm,
            drainage_rate: s.drainage_rate,
            runoff_curve: s.runoff_curve,
            mineralization_factor: s.mineralization_factor,
            fertility_factor: s.fertility_factor,
            lat_deg: self.lat_deg,
            layers: self.layers.into_iter().map(|(_, l)| l).collect(),
            repaired: self.repaired,
        })
    }
}

fn check_depths(file: &Path, layers: &[(usize, SoilLayerInput)]) -> Result<(), FormatError> {
    let mut top = 0.0;
    for (line, l) in layers {
        if l.bottom_cm <= top {
            return Err(FormatError::Invalid {
                at: Location::new(file, *line),
                field: "SLB".into(),
                message: format!(
                    "layer bottom {} cm is not below the layer above ({} cm): depths must increase",
                    l.bottom_cm, top
                ),
            });
        }
        top = l.bottom_cm;
    }
    Ok(())
}

fn parse_num(file: &Path, line: usize, field: &str, raw: &str) -> Result<f64, FormatError> {
    raw.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| FormatError::NotANumber {
            at: Location::new(file, line),
            field: field.into(),
            value: raw.into(),
        })
}

/// Reads named numeric fields of one data line.
struct Row<'a> {
    file: &'a Path,
    line: usize,
    header: &'a ColumnLayout,
    fields: Vec<Option<&'a str>>,
}

impl<'a> Row<'a> {
    fn new(
        file: &'a Path,
        line: Line<'a>,
        header: &'a ColumnLayout,
    ) -> Result<Row<'a>, FormatError> {
        Ok(Row {
            file,
            line: line.number,
            header,
            fields: header.fields(file, line)?,
        })
    }

    /// `None` when the column is absent, blank or -99.
    fn optional(&self, name: &str) -> Result<Option<f64>, FormatError> {
        let Some(raw) = self.header.find(name).and_then(|i| self.fields[i]) else {
            return Ok(None);
        };
        let v = parse_num(self.file, self.line, name, raw)?;
        Ok((!is_missing(v)).then_some(v))
    }

    fn required(&self, name: &str) -> Result<f64, FormatError> {
        let i = self.header.require(self.file, name)?;
        let at = Location::new(self.file, self.line);
        let raw = self.fields[i].ok_or_else(|| FormatError::Blank {
            at: at.clone(),
            field: name.into(),
        })?;
        let v = parse_num(self.file, self.line, name, raw)?;
        if is_missing(v) {
            return Err(FormatError::MissingValue {
                at,
                field: name.into(),
                value: raw.into(),
            });
        }
        Ok(v)
    }

    fn invalid(&self, field: &str, message: String) -> FormatError {
        FormatError::Invalid {
            at: Location::new(self.file, self.line),
            field: field.into(),
            message,
        }
    }
}

fn site_lat(file: &Path, line: Line<'_>, h: &ColumnLayout) -> Result<Option<f64>, FormatError> {
    let Some(i) = h.find("LAT") else {
        return Ok(None);
    };
    let Some(raw) = h.overlapping_token(line.text, i) else {
        return Ok(None);
    };
    let v = parse_num(file, line.number, "LAT", raw)?;
    Ok((!is_missing(v)).then_some(v))
}

fn surface(file: &Path, line: Line<'_>, h: &ColumnLayout) -> Result<Surface, FormatError> {
    let row = Row::new(file, line, h)?;
    Ok(Surface {
        albedo: row.required("SALB")?,
        slu1_mm: row.required("SLU1")?,
        drainage_rate: row.required("SLDR")?,
        runoff_curve: row.required("SLRO")?,
        mineralization_factor: row.optional("SLNF")?.unwrap_or(1.0),
        fertility_factor: row.optional("SLPF")?.unwrap_or(1.0),
    })
}

fn layer(
    file: &Path,
    line: Line<'_>,
    h: &ColumnLayout,
    repaired: &mut Vec<String>,
) -> Result<SoilLayerInput, FormatError> {
    let row = Row::new(file, line, h)?;
    let l = SoilLayerInput {
        bottom_cm: row.required("SLB")?,
        ll: row.required("SLLL")?,
        dul: row.required("SDUL")?,
        sat: row.required("SSAT")?,
        srgf: row.required("SRGF")?,
        ksat_cm_h: row.optional("SSKS")?,
        bulk_density_g_cm3: bulk_density(&row, repaired)?,
        org_carbon_pct: row.required("SLOC")?,
        clay_pct: row.optional("SLCL")?,
        silt_pct: row.optional("SLSI")?,
        coarse_pct: row.optional("SLCF")?,
        total_n_pct: row.optional("SLNI")?,
        ph_water: ph_water(&row, repaired)?,
        ph_buffer: row.optional("SLHB")?,
        cec_cmol_kg: row.optional("SCEC")?,
    };
    if !(0.0 <= l.ll && l.ll < l.dul) {
        return Err(row.invalid(
            "SLLL",
            format!("lower limit {} must be >= 0 and below SDUL {}", l.ll, l.dul),
        ));
    }
    if !(l.dul < l.sat && l.sat <= 1.0) {
        return Err(row.invalid(
            "SSAT",
            format!(
                "saturation {} must be above SDUL {} and at most 1",
                l.sat, l.dul
            ),
        ));
    }
    if !(0.0..=1.0).contains(&l.srgf) {
        return Err(row.invalid(
            "SRGF",
            format!("root growth factor {} must be in 0-1", l.srgf),
        ));
    }
    if l.org_carbon_pct < 0.001 {
        return Err(row.invalid(
            "SLOC",
            format!(
                "organic carbon {} % is below 0.001 %: DSSAT-CSM estimates it from the \
                 texture (Adiku), which cropcrl does not; give the layer's organic carbon",
                l.org_carbon_pct
            ),
        ));
    }
    Ok(l)
}

/// DSSAT-CSM SOILDYN's bulk density for a layer without one, g/cm3.
const DEFAULT_BULK_DENSITY_G_CM3: f64 = 1.2;

/// SBDM, or SOILDYN's 1.2 g/cm3 (reported) when it is -99 or below 0.001.
fn bulk_density(row: &Row<'_>, repaired: &mut Vec<String>) -> Result<f64, FormatError> {
    row.header.require(row.file, "SBDM")?;
    match row.optional("SBDM")? {
        Some(v) if v >= 0.001 => Ok(v),
        v => {
            let found = v.map_or("-99".to_string(), |v| v.to_string());
            repaired.push(format!(
                "{}: field SBDM: bulk density {found} g/cm3 read as {DEFAULT_BULK_DENSITY_G_CM3} g/cm3 (as DSSAT-CSM does)",
                Location::new(row.file, row.line)
            ));
            Ok(DEFAULT_BULK_DENSITY_G_CM3)
        }
    }
}

/// SLHW, with SOILDYN's 7.0 (reported) for a value outside 1..10; `None` for -99 (the layers
/// then take 7.0 too).
fn ph_water(row: &Row<'_>, repaired: &mut Vec<String>) -> Result<Option<f64>, FormatError> {
    match row.optional("SLHW")? {
        Some(v) if v <= 1.0 || v > 10.0 => {
            repaired.push(format!(
                "{}: field SLHW: pH {v} read as 7.0 (as DSSAT-CSM does)",
                Location::new(row.file, row.line)
            ));
            Ok(Some(7.0))
        }
        v => Ok(v),
    }
}

/// ` {value:>5}` with the fewest decimals >= `min_dec` that read back exactly; `-99` for `None`.
fn cell(out: &mut String, value: Option<f64>, min_dec: usize) {
    let text = value.map_or("-99".to_string(), |v| format_exact(v, min_dec));
    let _ = write!(out, " {text:>5}");
}

/// Write one profile as a `.SOL` block (no `*SOILS` title line). Values are written with the
/// fewest decimals that read back exactly, so `parse_profiles(write_profile(p)) == [p]`.
pub fn write_profile(p: &SoilProfile) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "*{}  {}", p.id, p.description);
    let lat = p.lat_deg.map_or("-99".to_string(), |v| format_exact(v, 3));
    let _ = writeln!(out, "@SITE        COUNTRY          LAT     LONG SCS FAMILY");
    let _ = writeln!(out, " -99         -99{lat:>17}{:>9}  -99", "-99");
    let _ = writeln!(out, "@ SCOM  SALB  SLU1  SLDR  SLRO  SLNF  SLPF");
    out.push_str("   -99");
    cell(&mut out, Some(p.albedo), 2);
    cell(&mut out, Some(p.slu1_mm), 1);
    cell(&mut out, Some(p.drainage_rate), 2);
    cell(&mut out, Some(p.runoff_curve), 1);
    cell(&mut out, Some(p.mineralization_factor), 2);
    cell(&mut out, Some(p.fertility_factor), 2);
    out.push('\n');
    let _ = writeln!(
        out,
        "@  SLB  SLMH  SLLL  SDUL  SSAT  SRGF  SSKS  SBDM  SLOC  SLCL  SLSI  SLCF  SLNI  SLHW  SLHB  SCEC"
    );
    for l in &p.layers {
        let _ = write!(out, "{:>6}", format_exact(l.bottom_cm, 0));
        out.push_str("   -99");
        cell(&mut out, Some(l.ll), 3);
        cell(&mut out, Some(l.dul), 3);
        cell(&mut out, Some(l.sat), 3);
        cell(&mut out, Some(l.srgf), 3);
        cell(&mut out, l.ksat_cm_h, 2);
        cell(&mut out, Some(l.bulk_density_g_cm3), 2);
        cell(&mut out, Some(l.org_carbon_pct), 2);
        cell(&mut out, l.clay_pct, 1);
        cell(&mut out, l.silt_pct, 1);
        cell(&mut out, l.coarse_pct, 1);
        cell(&mut out, l.total_n_pct, 2);
        cell(&mut out, l.ph_water, 1);
        cell(&mut out, l.ph_buffer, 1);
        cell(&mut out, l.cec_cmol_kg, 1);
        out.push('\n');
    }
    out
}
