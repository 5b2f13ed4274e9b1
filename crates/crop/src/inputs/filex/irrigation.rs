//! `*IRRIGATION AND WATER MANAGEMENT` and the simulation-control option IRRIG, as DSSAT-CSM
//! reads them (IPMAN.for `IPIRR`, IRRIG.for):
//! - IRRIG = R: the level's `IDATE IROP IRVAL` rows on their dates; D: IDATE is days after
//!   planting; N: no irrigation. The level's EFIR is the application efficiency (<= 0: 1).
//! - IRRIG = A: automatic, refilling the managed depth to ITHRU; F: automatic with a fixed
//!   IRAMT per event. Both take IMDEP ITHRL ITHRU IROFF IMETH IRAMT IREFF from the
//!   `AUTOMATIC MANAGEMENT` `IRRIGATION` line of the simulation controls, with IRRIG.for's
//!   defaults (IMDEP < 1: 30 cm, ITHRL < 1: 50 %, ITHRU < ITHRL: 100 %, IREFF < 0: 1).
//! - Operations IR001-IR005 (furrow, alternating furrows, flood, sprinkler, drip) are
//!   simulated; the rice flood-depth, bund, puddling and water-table codes (IR006-IR011) are
//!   not; any other code is an error.

use super::table::{at_level, Row};
use super::unsupported::Unsupported;
use crate::inputs::management::{
    AutoIrrigation, AutoIrrigationAmount, Irrigation, IrrigationEvent,
};
use crate::irrigation::SIMULATED_OPERATIONS;
use cropcrl_weather::Date;
use dssat_format::{FormatError, Location};

/// Rice flood and water-table operations of DSSAT (IRRIG.for `IRRCOD` 6-11).
const FLOOD_OPERATIONS: [&str; 6] = ["IR006", "IR007", "IR008", "IR009", "IR010", "IR011"];

/// What the irrigation of one treatment is read from.
pub(super) struct IrrigationInputs<'r, 's> {
    /// The EFIR rows (one per level) and the IDATE rows of the section.
    pub headers: &'r [Row<'s>],
    pub events: &'r [Row<'s>],
    /// The treatment's MI level, its IRRIG option and its automatic-irrigation line.
    pub level: u32,
    pub option: Option<String>,
    pub auto_line: Option<&'r Row<'s>>,
    pub plant_date: Date,
    pub start_date: Date,
    /// Where a missing level or line is reported (the treatment line).
    pub treatment_at: Location,
}

/// The treatment's irrigation and the operations in it that are not simulated.
pub(super) fn read_irrigation(
    i: &IrrigationInputs<'_, '_>,
) -> Result<(Irrigation, Vec<Unsupported>), FormatError> {
    let mut unsupported = Vec::new();
    let option = i.option.as_deref().unwrap_or("R");
    let irrigation = match option {
        "N" => Irrigation::default(),
        "R" | "D" if i.level == 0 => Irrigation::default(),
        "R" | "D" => dated(i, option == "D", &mut unsupported)?,
        "A" | "F" => Irrigation {
            automatic: Some(automatic(i, option == "F", &mut unsupported)?),
            ..Irrigation::default()
        },
        other => {
            let what = match other {
                "P" => "irrigation as reported, then automatic (IRRIG = P)".to_string(),
                "W" => "irrigation as reported with a flood water table (IRRIG = W)".to_string(),
                "E" | "T" => format!("irrigation by ET accumulation (IRRIG = {other})"),
                _ => {
                    return Err(FormatError::Invalid {
                        at: i.treatment_at.clone(),
                        field: "IRRIG".into(),
                        message: format!(
                            "unknown irrigation option {other:?} (DSSAT: R, D, A, F, P, W, E, T, N)"
                        ),
                    })
                }
            };
            unsupported.push(Unsupported::new(i.treatment_at.clone(), "IRRIG", what));
            Irrigation::default()
        }
    };
    Ok((irrigation, unsupported))
}

/// IRRIG = R or D: the level's events.
fn dated(
    i: &IrrigationInputs<'_, '_>,
    days_after_planting: bool,
    unsupported: &mut Vec<Unsupported>,
) -> Result<Irrigation, FormatError> {
    let header = at_level(i.headers, i.level)?
        .into_iter()
        .next()
        .ok_or_else(|| FormatError::Invalid {
            at: i.treatment_at.clone(),
            field: "MI".into(),
            message: format!(
                "level {}, which is not in *IRRIGATION AND WATER MANAGEMENT",
                i.level
            ),
        })?;
    let efficiency = match header.number("EFIR")? {
        Some(e) if e > 0.0 => e,
        _ => 1.0,
    };
    if efficiency > 1.0 {
        return Err(header.invalid("EFIR", format!("{efficiency} is not in (0, 1]")));
    }
    let mut events = Vec::new();
    for r in at_level(i.events, i.level)? {
        let date = r.date_or_dap("IDATE", days_after_planting.then_some(i.plant_date))?;
        if !days_after_planting && date < i.start_date {
            return Err(r.invalid(
                "IDATE",
                format!("{date} is before the simulation start {}", i.start_date),
            ));
        }
        let operation = operation(r, "IROP", unsupported)?;
        events.push(IrrigationEvent {
            date,
            amount_mm: r.non_negative("IRVAL")?,
            operation,
        });
    }
    Ok(Irrigation {
        events,
        efficiency,
        automatic: None,
    })
}

/// IRRIG = A (refill) or F (fixed amount).
fn automatic(
    i: &IrrigationInputs<'_, '_>,
    fixed: bool,
    unsupported: &mut Vec<Unsupported>,
) -> Result<AutoIrrigation, FormatError> {
    let r = i.auto_line.ok_or_else(|| FormatError::Invalid {
        at: i.treatment_at.clone(),
        field: "SM".into(),
        message: "automatic irrigation (IRRIG = A or F) needs the `@N IRRIGATION IMDEP ITHRL \
                  ITHRU IROFF IMETH IRAMT IREFF` line of its simulation controls"
            .into(),
    })?;
    let or = |v: Option<f64>, default: f64, bad: fn(f64) -> bool| match v {
        Some(v) if !bad(v) => v,
        _ => default,
    };
    let threshold_pct = or(r.number("ITHRL")?, 50.0, |v| v < 1.0);
    let refill_pct = match r.number("ITHRU")? {
        Some(v) if v >= threshold_pct => v,
        _ => 100.0,
    };
    let amount = if fixed {
        let mm = r.required("IRAMT")?;
        if mm <= 0.0 {
            return Err(r.invalid(
                "IRAMT",
                format!("{mm} mm: IRRIG = F needs a positive amount"),
            ));
        }
        AutoIrrigationAmount::FixedMm(mm)
    } else {
        AutoIrrigationAmount::Refill
    };
    let efficiency = or(r.number("IREFF")?, 1.0, |v| v <= 0.0);
    if efficiency > 1.0 {
        return Err(r.invalid("IREFF", format!("{efficiency} is not in (0, 1]")));
    }
    Ok(AutoIrrigation {
        management_depth_cm: or(r.number("IMDEP")?, 30.0, |v| v < 1.0),
        threshold_pct,
        refill_pct,
        end_stage: r.code("IROFF")?.unwrap_or_else(|| "GS000".into()),
        operation: operation(r, "IMETH", unsupported)?,
        amount,
        efficiency,
    })
}

/// An operation code: simulated, not simulated (recorded), or an error when unknown.
fn operation(
    r: &Row<'_>,
    field: &str,
    unsupported: &mut Vec<Unsupported>,
) -> Result<String, FormatError> {
    let mut code = r.raw(field)?.to_ascii_uppercase();
    if field == "IMETH" && code == "-99" {
        // IPIRR's default method.
        code = "IR001".into();
    }
    if FLOOD_OPERATIONS.contains(&code.as_str()) {
        unsupported.push(Unsupported::new(
            r.at(),
            field,
            format!("irrigation operation {code} (rice flood, bund or water table)"),
        ));
    } else if !SIMULATED_OPERATIONS.contains(&code.as_str()) {
        return Err(r.invalid(
            field,
            format!(
                "unknown irrigation operation {code:?} (DSSAT IR001-IR011; simulated: {})",
                SIMULATED_OPERATIONS.join(", ")
            ),
        ));
    }
    Ok(code)
}
