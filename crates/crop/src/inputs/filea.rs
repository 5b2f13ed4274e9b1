//! Reading a DSSAT FileA (`.MZA`): observed season values per treatment (`@TRNO HWAM ...`).

use dssat_format::{is_missing, FormatError, HeaderLine, Line, Location};
use std::collections::BTreeMap;
use std::path::Path;

/// Observed values of one treatment, by DSSAT variable name (HWAM, CWAM, LAIX...).
/// Values written as -99 are left out.
#[derive(Debug, Clone, PartialEq)]
pub struct ObservedTreatment {
    pub trno: u32,
    pub values: BTreeMap<String, f64>,
}

/// Read every treatment row of a FileA.
pub fn read_filea(path: &Path) -> Result<Vec<ObservedTreatment>, FormatError> {
    parse_filea(&FormatError::read_file(path)?, path)
}

/// Parse FileA text; `file` names the source in errors.
pub fn parse_filea(text: &str, file: &Path) -> Result<Vec<ObservedTreatment>, FormatError> {
    let mut header: Option<HeaderLine> = None;
    let mut out = Vec::new();
    for line in Line::all(text) {
        if line.is_blank() || line.is_comment() || line.is_section() {
            continue;
        }
        if line.is_header() {
            let h = HeaderLine::parse(line);
            if h.find("TRNO") != Some(0) {
                return Err(FormatError::MissingColumn {
                    at: Location::new(file, line.number),
                    column: "TRNO".into(),
                });
            }
            header = Some(h);
            continue;
        }
        let Some(h) = &header else {
            return Err(FormatError::Structure {
                at: Location::new(file, line.number),
                message: "data line before the @TRNO header".into(),
            });
        };
        let fields = line.fields();
        let trno = line.number(file, &fields, 0, "TRNO")?;
        let mut values = BTreeMap::new();
        for (i, name) in h.names.iter().enumerate().skip(1) {
            let v = line.number(file, &fields, i, name)?;
            if !is_missing(v) {
                values.insert(name.clone(), v);
            }
        }
        out.push(ObservedTreatment {
            trno: trno as u32,
            values,
        });
    }
    if out.is_empty() {
        return Err(FormatError::Structure {
            at: Location::new(file, 0),
            message: "no treatment rows".into(),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_rows_and_locates_errors() {
        let text = "*EXP. DATA (A)\n@TRNO   HWAM  LAIX\n     1  5551  1.93\n     2   -99  2.82\n";
        let rows = parse_filea(text, Path::new("X.MZA")).unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0].values["HWAM"], 5551.0);
        assert!(!rows[1].values.contains_key("HWAM"));
        let bad = "@TRNO   HWAM  LAIX\n     1  55x1  1.93\n";
        let e = parse_filea(bad, Path::new("X.MZA")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "X.MZA:2: field HWAM: cannot read \"55x1\" as a number"
        );
        let short = "@TRNO   HWAM  LAIX\n     1  5551\n";
        let e = parse_filea(short, Path::new("X.MZA")).unwrap_err();
        assert!(e.to_string().contains("field LAIX is missing"), "{e}");
    }
}
