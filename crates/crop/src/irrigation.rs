//! Irrigation water of a day, after DSSAT-CSM IRRIG.for: the water applied (DSSAT's DEPIR,
//! summed into IRCM) and the part of it that reaches the soil, applied times the application
//! efficiency (IRRAMT = DEPIR * EFFIRR). The rest is lost before the soil (DSSAT books no
//! flow for it). The effective water joins the day's infiltration after the SCS runoff of the
//! rain (WATBAL: WINF = rain - runoff + IRRAMT), so irrigation itself makes no curve-number
//! runoff; what the soil cannot take (INFIL's excess) is added to runoff like rain's.

use crate::inputs::management::{
    AutoIrrigation, AutoIrrigationAmount, Irrigation, IrrigationEvent,
};
use crate::simulation::MAX_LAYERS;
use crate::soil_layers::SoilLayers;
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

/// The water of the managed depth (DSSAT SWDEFICIT): the top `depth_cm` of the profile, the
/// deepest layer it reaches counted by the part of it above `depth_cm`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManagedDepthWater {
    /// WET1: water the depth holds between LL and DUL, cm.
    pub capacity_cm: f64,
    /// TSWTOP: water above LL, cm.
    pub available_cm: f64,
}

impl ManagedDepthWater {
    /// The top `depth_cm` of `sw` (cm3/cm3) on `layers`.
    #[allow(clippy::needless_range_loop)] // parallel per-layer arrays
    pub fn of(layers: &SoilLayers, sw: &[f64; MAX_LAYERS], depth_cm: f64) -> ManagedDepthWater {
        let mut capacity_cm = 0.0;
        let mut available_cm = 0.0;
        let mut bottom_cm = 0.0;
        for l in 0..layers.n.min(MAX_LAYERS) {
            if bottom_cm >= depth_cm {
                break;
            }
            let top_cm = bottom_cm;
            bottom_cm += layers.thickness_cm[l];
            let counted_cm = if bottom_cm > depth_cm {
                depth_cm - top_cm
            } else {
                layers.thickness_cm[l]
            };
            capacity_cm += (layers.dul[l] - layers.ll[l]) * counted_cm;
            available_cm += (sw[l] - layers.ll[l]) * counted_cm;
        }
        ManagedDepthWater {
            capacity_cm,
            available_cm,
        }
    }

    /// ATHETA: the available water as a fraction of the capacity.
    pub fn fraction(&self) -> f64 {
        self.available_cm / self.capacity_cm
    }

    /// SWDEF: what refills the depth to `refill_pct` % of its capacity, cm (0 when above).
    pub fn deficit_cm(&self, refill_pct: f64) -> f64 {
        (self.capacity_cm * refill_pct * 0.01 - self.available_cm).max(0.0)
    }
}

/// DSSAT's allowance for the day's evaporation and transpiration added to a refill, mm.
pub const REFILL_ALLOWANCE_MM: f64 = 5.0;

/// Automatic irrigation of a day (DSSAT IRRIG, IIRRI = A or F), from the start-of-day water
/// `sw`: when the available water of the managed depth is at or below the threshold
/// (ATHETA <= ITHRL / 100), apply the refill to ITHRU % plus 5 mm (A: SWDEF * 10 + 5) or
/// the fixed IRAMT (F), at the efficiency IREFF; otherwise nothing. DSSAT checks every day from
/// the simulation start to maturity.
pub fn automatic(
    auto: &AutoIrrigation,
    layers: &SoilLayers,
    sw: &[f64; MAX_LAYERS],
) -> IrrigationDay {
    let water = ManagedDepthWater::of(layers, sw, auto.management_depth_cm);
    if water.fraction() > auto.threshold_pct * 0.01 {
        return IrrigationDay::default();
    }
    let applied_mm = match auto.amount {
        AutoIrrigationAmount::Refill => {
            (water.deficit_cm(auto.refill_pct) * 10.0 + REFILL_ALLOWANCE_MM).max(0.0)
        }
        AutoIrrigationAmount::FixedMm(mm) => mm,
    };
    IrrigationDay::at_efficiency(applied_mm, auto.efficiency)
}

/// Why an irrigation set-up cannot be simulated: the offending field and the reason.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IrrigationError {
    pub field: String,
    pub message: String,
}

/// Refuse what the water balance does not simulate or cannot mean: operation codes other than
/// [`SIMULATED_OPERATIONS`], negative or non-finite amounts, efficiencies outside (0, 1],
/// automatic irrigation with impossible terms, and dated events together with automatic
/// irrigation (DSSAT's IRRIG = P and W, reported events then automatic, are not simulated;
/// under IRRIG = A or F DSSAT applies no dated event).
pub fn validate(irrigation: &Irrigation) -> Result<(), IrrigationError> {
    check_efficiency("irrigation.efficiency", irrigation.efficiency)?;
    for (i, event) in irrigation.events.iter().enumerate() {
        check_event(i, event)?;
    }
    if let Some(auto) = &irrigation.automatic {
        if !irrigation.events.is_empty() {
            return Err(IrrigationError {
                field: "irrigation.automatic".into(),
                message: "dated events together with automatic irrigation are not simulated".into(),
            });
        }
        check_automatic(auto)?;
    }
    Ok(())
}

fn check_automatic(auto: &AutoIrrigation) -> Result<(), IrrigationError> {
    let bad = |name: &str, message: String| {
        Err(IrrigationError {
            field: format!("irrigation.automatic.{name}"),
            message,
        })
    };
    if !(auto.management_depth_cm > 0.0 && auto.management_depth_cm.is_finite()) {
        return bad(
            "management_depth_cm",
            format!("{} cm must be > 0", auto.management_depth_cm),
        );
    }
    if !(auto.threshold_pct > 0.0 && auto.threshold_pct <= 100.0) {
        return bad(
            "threshold_pct",
            format!("{} % is not in (0, 100]", auto.threshold_pct),
        );
    }
    if !(auto.refill_pct >= auto.threshold_pct && auto.refill_pct.is_finite()) {
        return bad(
            "refill_pct",
            format!(
                "{} % is below the threshold {} %",
                auto.refill_pct, auto.threshold_pct
            ),
        );
    }
    if !is_growth_stage_code(&auto.end_stage) {
        return bad(
            "end_stage",
            format!("{:?} is not a growth stage code GSnnn", auto.end_stage),
        );
    }
    if !SIMULATED_OPERATIONS.contains(&auto.operation.as_str()) {
        return bad(
            "operation",
            format!(
                "{} is not simulated (only {})",
                auto.operation,
                SIMULATED_OPERATIONS.join(", ")
            ),
        );
    }
    if let AutoIrrigationAmount::FixedMm(mm) = auto.amount {
        if !(mm > 0.0 && mm.is_finite()) {
            return bad("amount", format!("a fixed {mm} mm must be > 0"));
        }
    }
    check_efficiency("irrigation.automatic.efficiency", auto.efficiency)
}

/// DSSAT's IROFF codes: `GS` and the stage number (DSSAT reads characters 4-5 as the stage).
fn is_growth_stage_code(code: &str) -> bool {
    code.len() == 5 && code.starts_with("GS") && code[2..].bytes().all(|b| b.is_ascii_digit())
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

    fn sand() -> SoilLayers {
        use crate::inputs::soil_profile::SoilProfile;
        SoilLayers::from_profile(&SoilProfile::isuv950008()).unwrap()
    }

    fn auto(amount: AutoIrrigationAmount) -> AutoIrrigation {
        AutoIrrigation {
            management_depth_cm: 30.0,
            threshold_pct: 50.0,
            refill_pct: 100.0,
            end_stage: "GS000".into(),
            operation: "IR001".into(),
            amount,
            efficiency: 0.9,
        }
    }

    /// Water at `fraction` of the available water (DUL - LL) in every layer.
    #[allow(clippy::needless_range_loop)] // parallel per-layer arrays
    fn at_fraction(layers: &SoilLayers, fraction: f64) -> [f64; MAX_LAYERS] {
        let mut sw = [0.0; MAX_LAYERS];
        for l in 0..layers.n {
            sw[l] = layers.ll[l] + fraction * (layers.dul[l] - layers.ll[l]);
        }
        sw
    }

    #[test]
    fn the_managed_depth_counts_the_part_of_the_layer_it_reaches() {
        let layers = sand();
        let sw = at_fraction(&layers, 0.5);
        // 25 cm: the layers above it whole, the next one down to 25 cm.
        let w = ManagedDepthWater::of(&layers, &sw, 25.0);
        let mut capacity = 0.0;
        let mut depth = 0.0;
        for l in 0..layers.n {
            let counted = layers.thickness_cm[l].min(25.0 - depth).max(0.0);
            capacity += (layers.dul[l] - layers.ll[l]) * counted;
            depth += layers.thickness_cm[l];
        }
        assert!((w.capacity_cm - capacity).abs() < 1e-12);
        assert!((w.fraction() - 0.5).abs() < 1e-12);
        assert!((w.deficit_cm(100.0) - 0.5 * capacity).abs() < 1e-12);
        assert_eq!(w.deficit_cm(40.0), 0.0);
    }

    #[test]
    fn refill_at_the_threshold_and_nothing_above_it() {
        let layers = sand();
        let refill = auto(AutoIrrigationAmount::Refill);
        let wet = automatic(&refill, &layers, &at_fraction(&layers, 0.51));
        assert_eq!(wet, IrrigationDay::default());
        let sw = at_fraction(&layers, 0.3);
        let day = automatic(&refill, &layers, &sw);
        let deficit_mm = ManagedDepthWater::of(&layers, &sw, 30.0).deficit_cm(100.0) * 10.0;
        assert!(deficit_mm > 10.0);
        assert!((day.applied_mm - (deficit_mm + REFILL_ALLOWANCE_MM)).abs() < 1e-12);
        assert!((day.effective_mm - 0.9 * day.applied_mm).abs() < 1e-12);
        let fixed = automatic(&auto(AutoIrrigationAmount::FixedMm(10.0)), &layers, &sw);
        assert_eq!(fixed.applied_mm, 10.0);
        // The threshold itself triggers (ATHETA <= ITHRL).
        let sw = at_fraction(&layers, 0.5);
        let at = ManagedDepthWater::of(&layers, &sw, 30.0).fraction();
        let mut exact = refill.clone();
        exact.threshold_pct = at * 100.0;
        assert!(automatic(&exact, &layers, &sw).applied_mm > 0.0);
    }

    #[test]
    fn automatic_terms_that_cannot_be_simulated_are_refused() {
        let mut irrigation = Irrigation {
            automatic: Some(auto(AutoIrrigationAmount::Refill)),
            ..Irrigation::default()
        };
        assert_eq!(validate(&irrigation), Ok(()));
        type Spoil = fn(&mut AutoIrrigation);
        let cases: [(&str, Spoil); 6] = [
            ("management_depth_cm", |a| a.management_depth_cm = 0.0),
            ("threshold_pct", |a| a.threshold_pct = 150.0),
            ("refill_pct", |a| a.refill_pct = 40.0),
            ("end_stage", |a| a.end_stage = "maturity".into()),
            ("operation", |a| a.operation = "IR008".into()),
            ("amount", |a| a.amount = AutoIrrigationAmount::FixedMm(-1.0)),
        ];
        for (field, spoil) in cases {
            let mut bad = irrigation.clone();
            spoil(bad.automatic.as_mut().unwrap());
            let e = validate(&bad).unwrap_err();
            assert_eq!(
                e.field,
                format!("irrigation.automatic.{field}"),
                "{}",
                e.message
            );
        }
        irrigation.events.push(event(70, 10.0, "IR001"));
        assert_eq!(
            validate(&irrigation).unwrap_err().field,
            "irrigation.automatic"
        );
    }
}
