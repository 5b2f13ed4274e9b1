//! Reading and writing DSSAT `.CUL` cultivar and `.ECO` ecotype files (CERES-Maize).
//!
//! ```text
//! @VAR#  VRNAME.......... EXPNO   ECO#    P1    P2    P5    G2    G3 PHINT
//! IB1052 DK 611               . IB0001 260.0 0.100 800.0 980.0  5.70 48.00
//! @ECO#  ECONAME.........  TBASE  TOPT ROPT   P20  DJTI  GDDE  DSGFT  RUE   KCAN  TSEN  CDAY
//! IB0001 GENERIC MIDWEST1    8.0 34.0  34.0  12.5   4.0   6.0   170.  4.2   0.85   6.0  15.0
//! ```
//! The id is the first field. The name (VRNAME, ECONAME) is a fixed-width text that may hold
//! spaces (`DK 611`): it is the text under its header, from the header's start to the next
//! column's start. The fields after it are whitespace-separated and matched to the header's
//! names in order, so columns are found by name. All named parameters are required and a
//! located error when absent, blank, non-numeric or `-99`, except TSEN and CDAY of the `.ECO`,
//! absent from older files, which default to DSSAT's 6 °C and 15 days. The `.ECO` column may
//! be called `P20` or `P2O`. EXPNO is read past, not kept (written as `.`).

use crate::inputs::cultivar::{Cultivar, Ecotype};
use crate::inputs::genotype_plausibility::{cultivar_violation, ecotype_violation};
use dssat_format::{format_exact, is_missing, ColumnLayout, FormatError, Line, Location};
use std::fmt::Write as _;
use std::path::Path;

/// One data line of a `.CUL`/`.ECO` table: id, name and the named fields after the name.
struct Entry<'a> {
    file: &'a Path,
    line: usize,
    id: &'a str,
    name: &'a str,
    /// (header name, raw value) of the columns after the name.
    fields: Vec<(String, &'a str)>,
}

impl Entry<'_> {
    fn raw(&self, names: &[&str]) -> Option<&str> {
        self.fields
            .iter()
            .find(|(n, _)| names.iter().any(|x| n.eq_ignore_ascii_case(x)))
            .map(|(_, v)| *v)
    }

    fn number(&self, names: &[&str], default: Option<f64>) -> Result<f64, FormatError> {
        let at = Location::new(self.file, self.line);
        let Some(raw) = self.raw(names) else {
            return default.ok_or_else(|| FormatError::Truncated {
                at,
                field: names[0].into(),
                found: self.fields.len() + 2,
                expected: self.fields.len() + 3,
            });
        };
        let v = raw
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| FormatError::NotANumber {
                at: at.clone(),
                field: names[0].into(),
                value: raw.into(),
            })?;
        if is_missing(v) {
            return Err(FormatError::MissingValue {
                at,
                field: names[0].into(),
                value: raw.into(),
            });
        }
        Ok(v)
    }
}

/// Split a line into its name and the values after it. The name is the text under the name
/// header; a name longer than its column (`Base Garst808-wh403`) runs on until exactly
/// `n_values` whitespace-separated values are left.
fn name_and_values<'a>(
    text: &'a str,
    h: &ColumnLayout,
    n_values: usize,
) -> (&'a str, Vec<&'a str>) {
    let (_, rest) = h.text_field(text, 1);
    // Header columns count bytes: a name with a multi-byte character must not be cut inside it.
    let mut name_start = h.columns[1].start.min(rest);
    while !text.is_char_boundary(name_start) {
        name_start -= 1;
    }
    let tail: Vec<(usize, &str)> = text[rest..]
        .split_whitespace()
        .map(|t| (t.as_ptr() as usize - text.as_ptr() as usize, t))
        .collect();
    let overflow = tail.len().saturating_sub(n_values);
    let name_end = tail.get(overflow).map_or(text.len(), |t| t.0);
    let name = text[name_start.min(name_end)..name_end].trim();
    (name, tail[overflow..].iter().map(|t| t.1).collect())
}

/// The entries of every table of `text` whose header has `id_col` and `name_col`.
fn entries<'a>(
    text: &'a str,
    file: &'a Path,
    id_col: &str,
    name_col: &str,
    required: &[&str],
) -> Result<Vec<Entry<'a>>, FormatError> {
    let mut out = Vec::new();
    let mut header: Option<ColumnLayout> = None;
    for line in Line::all(text) {
        if line.is_blank() || line.is_comment() || line.is_section() {
            continue;
        }
        if line.is_header() {
            let h = ColumnLayout::parse(line);
            header = if h.find(id_col).is_some() {
                let name_idx = h.require(file, name_col)?;
                for r in required {
                    h.require(file, r)?;
                }
                if name_idx != 1 {
                    return Err(FormatError::Structure {
                        at: Location::new(file, line.number),
                        message: format!("{name_col} must be the second column"),
                    });
                }
                Some(h)
            } else {
                None
            };
            continue;
        }
        let Some(h) = header.as_ref() else { continue };
        let id = line.text.split_whitespace().next().unwrap_or_default();
        let names: Vec<String> = h.names().skip(2).map(str::to_string).collect();
        let (name, values) = name_and_values(line.text, h, names.len());
        out.push(Entry {
            file,
            line: line.number,
            id,
            name,
            fields: names.into_iter().zip(values).collect(),
        });
    }
    Ok(out)
}

const CUL_PARAMS: [&str; 6] = ["P1", "P2", "P5", "G2", "G3", "PHINT"];

/// Every cultivar of a `.CUL` file, in file order.
pub fn parse_cultivars(text: &str, file: &Path) -> Result<Vec<Cultivar>, FormatError> {
    Ok(cultivar_lines(text, file)?
        .into_iter()
        .map(|(_, c)| c)
        .collect())
}

/// Every cultivar of a `.CUL` file with its line number.
fn cultivar_lines(text: &str, file: &Path) -> Result<Vec<(usize, Cultivar)>, FormatError> {
    let mut req = vec!["ECO#"];
    req.extend(CUL_PARAMS);
    entries(text, file, "VAR#", "VRNAME", &req)?
        .into_iter()
        .map(|e| {
            let n = |name: &str| e.number(&[name], None);
            let eco = e.raw(&["ECO#"]).ok_or_else(|| FormatError::Truncated {
                at: Location::new(file, e.line),
                field: "ECO#".into(),
                found: 2,
                expected: 4,
            })?;
            let c = Cultivar {
                id: e.id.to_string(),
                name: e.name.to_string(),
                ecotype_id: eco.to_string(),
                p1: n("P1")?,
                p2: n("P2")?,
                p5: n("P5")?,
                g2: n("G2")?,
                g3: n("G3")?,
                phint: n("PHINT")?,
            };
            Ok((e.line, plausible(c, cultivar_violation, file, e.line)?))
        })
        .collect()
}

/// Every ecotype of a `.ECO` file, in file order.
pub fn parse_ecotypes(text: &str, file: &Path) -> Result<Vec<Ecotype>, FormatError> {
    Ok(ecotype_lines(text, file)?
        .into_iter()
        .map(|(_, e)| e)
        .collect())
}

/// Every ecotype of a `.ECO` file with its line number.
fn ecotype_lines(text: &str, file: &Path) -> Result<Vec<(usize, Ecotype)>, FormatError> {
    let req = [
        "TBASE", "TOPT", "ROPT", "DJTI", "GDDE", "DSGFT", "RUE", "KCAN",
    ];
    entries(text, file, "ECO#", "ECONAME", &req)?
        .into_iter()
        .map(|e| {
            let n = |names: &[&str], default| e.number(names, default);
            let eco = Ecotype {
                id: e.id.to_string(),
                name: e.name.to_string(),
                tbase_c: n(&["TBASE"], None)?,
                topt_c: n(&["TOPT"], None)?,
                ropt_c: n(&["ROPT"], None)?,
                p20_h: n(&["P20", "P2O"], None)?,
                djti_d: n(&["DJTI"], None)?,
                gdde: n(&["GDDE"], None)?,
                dsgft: n(&["DSGFT"], None)?,
                rue_g_mj: n(&["RUE"], None)?,
                kcan: n(&["KCAN"], None)?,
                tsen_c: n(&["TSEN"], Some(6.0))?,
                cday: n(&["CDAY"], Some(15.0))?,
            };
            Ok((e.line, plausible(eco, ecotype_violation, file, e.line)?))
        })
        .collect()
}

/// `value` when `violation` finds nothing wrong with it, else the error at `file:line`.
fn plausible<T>(
    value: T,
    violation: impl Fn(&T) -> Option<(&'static str, String)>,
    file: &Path,
    line: usize,
) -> Result<T, FormatError> {
    match violation(&value) {
        None => Ok(value),
        Some((field, message)) => Err(FormatError::Invalid {
            at: Location::new(file, line),
            field: field.into(),
            message,
        }),
    }
}

/// The entry `id` of `all` (read from `path`; `what` names its kind, `field` its id column).
/// An id written on several lines with different values is refused: which one a run would
/// use is not what the file says (identical repeated lines are harmless).
fn pick<T: Clone + PartialEq>(
    path: &Path,
    (what, field): (&str, &str),
    id: &str,
    all: Vec<(usize, T)>,
    id_of: impl Fn(&T) -> &str,
) -> Result<T, FormatError> {
    let mut matching = all
        .iter()
        .filter(|(_, x)| id_of(x).eq_ignore_ascii_case(id));
    let Some((first_line, first)) = matching.next() else {
        return Err(FormatError::Structure {
            at: Location::new(path, 0),
            message: format!("no {what} {id:?} (the file has {} of them)", all.len()),
        });
    };
    if let Some((line, _)) = matching.find(|(_, x)| x != first) {
        return Err(FormatError::Invalid {
            at: Location::new(path, *line),
            field: field.into(),
            message: format!(
                "{what} {id} is also on line {first_line} with other values: one id, one \
                 line (rename or remove one of them)"
            ),
        });
    }
    Ok(first.clone())
}

/// Read cultivar `id` (e.g. `IB1052`) from a `.CUL` file.
pub fn read_cultivar(path: &Path, id: &str) -> Result<Cultivar, FormatError> {
    let all = cultivar_lines(&FormatError::read_file(path)?, path)?;
    pick(path, ("cultivar", "VAR#"), id, all, |c| &c.id)
}

/// Read ecotype `id` (e.g. `IB0001`) from a `.ECO` file.
pub fn read_ecotype(path: &Path, id: &str) -> Result<Ecotype, FormatError> {
    let all = ecotype_lines(&FormatError::read_file(path)?, path)?;
    pick(path, ("ecotype", "ECO#"), id, all, |e| &e.id)
}

/// `@VAR#  VRNAME..........` with the name column as wide as the longest name (16 at least).
fn name_header(key: &str, name: &str, width: usize) -> String {
    format!("@{key:<4}  {:.<width$}", name)
}

/// A `.CUL` file with these cultivars. Numbers use the fewest decimals (at least DSSAT's
/// 1/3/1/1/2/2) that read back exactly: `parse_cultivars(write_cultivars(c)) == c`.
pub fn write_cultivars(cultivars: &[Cultivar]) -> String {
    let width = cultivars
        .iter()
        .map(|c| c.name.len())
        .max()
        .unwrap_or(0)
        .max(16);
    let mut out = String::from("*MAIZE CULTIVAR COEFFICIENTS: MZCER048 MODEL\n\n");
    let _ = writeln!(
        out,
        "{} EXPNO   ECO#    P1    P2    P5    G2    G3 PHINT",
        name_header("VAR#", "VRNAME", width)
    );
    for c in cultivars {
        let _ = write!(
            out,
            "{:<6} {:<width$}     . {:<6}",
            c.id, c.name, c.ecotype_id
        );
        for (v, dec) in [
            (c.p1, 1),
            (c.p2, 3),
            (c.p5, 1),
            (c.g2, 1),
            (c.g3, 2),
            (c.phint, 2),
        ] {
            let _ = write!(out, " {:>5}", format_exact(v, dec));
        }
        out.push('\n');
    }
    out
}

/// A `.ECO` file with these ecotypes; `parse_ecotypes(write_ecotypes(e)) == e`.
pub fn write_ecotypes(ecotypes: &[Ecotype]) -> String {
    let width = ecotypes
        .iter()
        .map(|c| c.name.len())
        .max()
        .unwrap_or(0)
        .max(16);
    let mut out = String::from("*MAIZE ECOTYPE COEFFICIENTS: MZCER048 MODEL\n\n");
    let _ = writeln!(
        out,
        "{}  TBASE  TOPT  ROPT   P20  DJTI  GDDE DSGFT   RUE  KCAN  TSEN  CDAY",
        name_header("ECO#", "ECONAME", width)
    );
    for e in ecotypes {
        let _ = write!(out, "{:<6} {:<width$} ", e.id, e.name);
        let values = [
            (e.tbase_c, 1),
            (e.topt_c, 1),
            (e.ropt_c, 1),
            (e.p20_h, 1),
            (e.djti_d, 1),
            (e.gdde, 1),
            (e.dsgft, 0),
            (e.rue_g_mj, 1),
            (e.kcan, 2),
            (e.tsen_c, 1),
            (e.cday, 1),
        ];
        for (v, dec) in values {
            let _ = write!(out, " {:>5}", format_exact(v, dec));
        }
        out.push('\n');
    }
    out
}
