//! Irrigation water of a day, after DSSAT-CSM IRRIG.for: the water applied (DSSAT's DEPIR,
//! summed into IRCM) and the part of it that reaches the soil, applied times the application
//! efficiency (IRRAMT = DEPIR * EFFIRR). The rest is lost before the soil (DSSAT books no
//! flow for it). The effective water joins the day's infiltration after the SCS runoff of the
//! rain (WATBAL: WINF = rain - runoff + IRRAMT), so irrigation itself makes no curve-number
//! runoff; what the soil cannot take (INFIL's excess) is added to runoff like rain's.

use crate::inputs::management::{Irrigation, IrrigationEvent};
use cropcrl_weather::Date;

/// Operation codes (IROP) of water given to an upland field that the water balance simulates:
/// furrow, alternating furrows, flood, sprinkler and drip or trickle of a given amount (DSSAT
/// IRRCOD 1 to 5). DSSAT's other codes (IR006 flood depth, IR007 water table, IR008
/// percolation, IR009 bund height, IR010 puddling, IR011 constant flood depth) need the
/// flooded-field model, which is not simulated.
pub const SIMULATED_OPERATIONS: [&str; 5] = ["IR001", "IR002", "IR003", "IR004", "IR005"];

/// Irrigation of one day, mm.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct IrrigationDay {
    /// Water applied (DSSAT DEPIR).
    pub applied_mm: f64,
    /// Water reaching the soil: applied times the efficiency (DSSAT IRRAMT).
    pub effective_mm: f64,
}

impl IrrigationDay {
    /// `applied_mm` of water at application efficiency `efficiency` (0..1).
    pub fn at_efficiency(applied_mm: f64, efficiency: f64) -> IrrigationDay {
        IrrigationDay {
            applied_mm,
            effective_mm: applied_mm * efficiency,
        }
    }

    /// Both days' water together.
    pub fn plus(self, other: IrrigationDay) -> IrrigationDay {
        IrrigationDay {
            applied_mm: self.applied_mm + other.applied_mm,
            effective_mm: self.effective_mm + other.effective_mm,
        }
    }
}

/// The dated applications of `date` at the treatment's efficiency (DSSAT IRRIG, IIRRI = R:
/// every record of the day adds its amount).
pub fn scheduled(irrigation: &Irrigation, date: Date) -> IrrigationDay {
    // (A fold from +0: an empty `sum` of f64 is -0.)
    let applied_mm = irrigation
        .events
        .iter()
        .filter(|e| e.date == date)
        .fold(0.0, |mm, e| mm + e.amount_mm);
    IrrigationDay::at_efficiency(applied_mm, irrigation.efficiency)
}

/// Why an irrigation set-up cannot be simulated: the offending field and the reason.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IrrigationError {
    pub field: String,
    pub message: String,
}

/// Refuse what the water balance does not simulate or cannot mean: operation codes other than
/// [`SIMULATED_OPERATIONS`], negative or non-finite amounts, efficiencies outside (0, 1].
pub fn validate(irrigation: &Irrigation) -> Result<(), IrrigationError> {
    check_efficiency("irrigation.efficiency", irrigation.efficiency)?;
    for (i, event) in irrigation.events.iter().enumerate() {
        check_event(i, event)?;
    }
    Ok(())
}

fn check_event(i: usize, event: &IrrigationEvent) -> Result<(), IrrigationError> {
    let field = |name: &str| format!("irrigation.events[{i}].{name}");
    if !SIMULATED_OPERATIONS.contains(&event.operation.as_str()) {
        return Err(IrrigationError {
            field: field("operation"),
            message: format!(
                "{} on {} is not simulated (only {})",
                event.operation,
                event.date,
                SIMULATED_OPERATIONS.join(", ")
            ),
        });
    }
    if !(event.amount_mm >= 0.0 && event.amount_mm.is_finite()) {
        return Err(IrrigationError {
            field: field("amount_mm"),
            message: format!("{} mm on {} must be >= 0", event.amount_mm, event.date),
        });
    }
    Ok(())
}

pub(crate) fn check_efficiency(field: &str, efficiency: f64) -> Result<(), IrrigationError> {
    if efficiency > 0.0 && efficiency <= 1.0 {
        Ok(())
    } else {
        Err(IrrigationError {
            field: field.into(),
            message: format!("{efficiency} is not in (0, 1]"),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn event(doy: u16, amount_mm: f64, operation: &str) -> IrrigationEvent {
        IrrigationEvent {
            date: Date::new(1982, doy).unwrap(),
            amount_mm,
            operation: operation.into(),
        }
    }

    #[test]
    fn records_of_a_day_add_up_and_lose_the_inefficient_part() {
        let irrigation = Irrigation {
            events: vec![
                event(63, 13.0, "IR001"),
                event(63, 7.0, "IR004"),
                event(77, 10.0, "IR001"),
            ],
            efficiency: 0.75,
            automatic: None,
        };
        let day = scheduled(&irrigation, Date::new(1982, 63).unwrap());
        assert_eq!(day.applied_mm, 20.0);
        assert_eq!(day.effective_mm, 15.0);
        assert_eq!(
            scheduled(&irrigation, Date::new(1982, 64).unwrap()),
            IrrigationDay::default()
        );
    }

    #[test]
    fn flood_and_water_table_codes_are_refused() {
        let mut irrigation = Irrigation {
            events: vec![event(63, 13.0, "IR001"), event(70, 50.0, "IR007")],
            ..Irrigation::default()
        };
        let e = validate(&irrigation).unwrap_err();
        assert_eq!(e.field, "irrigation.events[1].operation");
        assert!(e.message.contains("IR007"), "{}", e.message);
        irrigation.events[1] = event(70, -5.0, "IR005");
        let e = validate(&irrigation).unwrap_err();
        assert_eq!(e.field, "irrigation.events[1].amount_mm");
        irrigation.events.pop();
        irrigation.efficiency = 0.0;
        assert_eq!(
            validate(&irrigation).unwrap_err().field,
            "irrigation.efficiency"
        );
        irrigation.efficiency = 1.0;
        assert_eq!(validate(&irrigation), Ok(()));
    }
}
