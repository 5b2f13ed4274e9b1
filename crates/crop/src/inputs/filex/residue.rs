//! Crop residue: what lies on the field at the start (`*INITIAL CONDITIONS` ICRES ICREN
//! ICRIP ICRID) and the `*RESIDUES AND ORGANIC FERTILIZER` applications, as DSSAT-CSM reads
//! them (IPMAN.for `IPRES`): RESID = R on RDATE, D days after planting, N none; RAMT must be
//! given (>= 0), a missing RESN is 0 %, a missing RINP is no incorporation.

use super::table::{at_level, Row};
use crate::inputs::management::{OrganicApplication, SurfaceResidue};
use cropcrl_weather::Date;
use dssat_format::{FormatError, Location};

/// The initial surface residue of an initial-conditions row; `None` when ICRES is 0 or -99.
pub(super) fn initial_residue(ic: &Row<'_>) -> Result<Option<SurfaceResidue>, FormatError> {
    if !ic.has("ICRES") {
        return Ok(None);
    }
    let mass_kg_ha = match ic.number("ICRES")? {
        Some(m) if m > 0.0 => m,
        Some(m) if m < 0.0 => return Err(ic.invalid("ICRES", format!("{m} kg/ha is negative"))),
        _ => return Ok(None),
    };
    let (incorporated_pct, depth_cm) = incorporation(ic, "ICRIP", "ICRID")?;
    Ok(Some(SurfaceResidue {
        mass_kg_ha,
        n_pct: ic.non_negative("ICREN")?,
        incorporated_pct,
        depth_cm,
    }))
}

/// Share incorporated (%, missing: 0) and its depth (cm, required when the share is > 0).
fn incorporation(r: &Row<'_>, share: &str, depth: &str) -> Result<(f64, f64), FormatError> {
    let pct = r.number(share)?.unwrap_or(0.0);
    if !(0.0..=100.0).contains(&pct) {
        return Err(r.invalid(share, format!("{pct} % is not in 0..100")));
    }
    let depth_cm = if pct > 0.0 {
        r.non_negative(depth)?
    } else {
        r.number(depth)?.unwrap_or(0.0).max(0.0)
    };
    Ok((pct, depth_cm))
}

/// The applications of level `mr` under the RESID option (`None`: R).
pub(super) fn organic_applications(
    rows: &[Row<'_>],
    mr: u32,
    option: Option<&str>,
    plant_date: Date,
    start_date: Date,
    treatment_at: &Location,
) -> Result<Vec<OrganicApplication>, FormatError> {
    let days_after_planting = match option.unwrap_or("R") {
        _ if mr == 0 => return Ok(Vec::new()),
        "N" => return Ok(Vec::new()),
        "R" => false,
        "D" => true,
        // RESID = A is refused with the other simulation options.
        "A" => return Ok(Vec::new()),
        other => {
            return Err(FormatError::Invalid {
                at: treatment_at.clone(),
                field: "RESID".into(),
                message: format!("unknown residue option {other:?} (DSSAT: R, D, A, N)"),
            })
        }
    };
    let level_rows = at_level(rows, mr)?;
    if level_rows.is_empty() {
        return Err(FormatError::Invalid {
            at: treatment_at.clone(),
            field: "MR".into(),
            message: format!("level {mr}, which is not in *RESIDUES AND ORGANIC FERTILIZER"),
        });
    }
    level_rows
        .into_iter()
        .map(|r| {
            let date = r.date_or_dap("RDATE", days_after_planting.then_some(plant_date))?;
            if date < start_date {
                return Err(r.invalid(
                    "RDATE",
                    format!("{date} is before the simulation start {start_date}"),
                ));
            }
            let material = r.raw("RCOD")?.to_ascii_uppercase();
            if !is_residue_code(&material) {
                return Err(r.invalid(
                    "RCOD",
                    format!("{material:?} is not a DSSAT residue code RE001..RE998"),
                ));
            }
            let (incorporated_pct, depth_cm) = incorporation(r, "RINP", "RDEP")?;
            Ok(OrganicApplication {
                date,
                material,
                mass_kg_ha: r.non_negative("RAMT")?,
                n_pct: r.number("RESN")?.unwrap_or(0.0).max(0.0),
                incorporated_pct,
                depth_cm,
            })
        })
        .collect()
}

fn is_residue_code(code: &str) -> bool {
    code.len() == 5
        && code.starts_with("RE")
        && code[2..]
            .parse::<u32>()
            .is_ok_and(|n| (1..999).contains(&n))
}
