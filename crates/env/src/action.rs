//! Actions: how much fertilizer N and irrigation water to apply today, in one of three modes
//! (gym-DSSAT's `fertilization`, `irrigation` and `all`), each discrete or continuous:
//!
//! | mode | discrete | continuous |
//! |---|---|---|
//! | fertilization (default) | [`ActionSpace::Discrete`]: `Discrete(21)`, action `k` = `10*k` kg N/ha (the paper) | [`ActionSpace::Continuous`]: `0..=200` kg N/ha, [`Action::Continuous`] |
//! | irrigation | [`ActionSpace::IrrigationDiscrete`]: `Discrete(6)`, action `k` = `10*k` mm | [`ActionSpace::IrrigationContinuous`]: `0..=50` mm, [`Action::Continuous`] |
//! | all | [`ActionSpace::AllDiscrete`]: `Discrete(21*6)`, flattened: `k = n_index * irrigation_levels + irrigation_index` | [`ActionSpace::AllContinuous`]: a Box `[N kg/ha, irrigation mm]`, [`Action::Joint`] |
//!
//! In `all`, action `k` applies `(k / irrigation_levels) * step_kg_ha` kg N/ha and
//! `(k % irrigation_levels) * step_mm` mm: with one irrigation level (0 mm) it is exactly the
//! fertilization space.

use crate::error::EnvError;
use serde::{Deserialize, Serialize};

/// One action, as a learned policy emits it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Action {
    /// Index into a discrete action space.
    Discrete(u32),
    /// An amount: kg N/ha (continuous fertilization) or mm (continuous irrigation).
    Continuous(f64),
    /// `[kg N/ha, irrigation mm]` (the continuous `all` space).
    Joint([f64; 2]),
}

impl std::fmt::Display for Action {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Action::Discrete(k) => write!(f, "Discrete({k})"),
            Action::Continuous(x) => write!(f, "Continuous({x})"),
            Action::Joint([n, w]) => write!(f, "Joint([{n}, {w}])"),
        }
    }
}

/// What the agent applies on one day: the simulator's own day management.
pub use cropcrl_crop::DayManagement;

/// A day of fertilizer N only, kg N/ha.
pub fn fertilizer(n_kg_ha: f64) -> DayManagement {
    DayManagement {
        n_kg_ha,
        irrigation_mm: 0.0,
    }
}

/// Which decisions the agent takes (gym-DSSAT's modes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionMode {
    /// Fertilizer N only (the paper's problem).
    #[default]
    Fertilization,
    /// Irrigation water only.
    Irrigation,
    /// Both, as one action.
    All,
}

impl std::str::FromStr for ActionMode {
    type Err = EnvError;
    fn from_str(s: &str) -> Result<ActionMode, EnvError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "fertilization" => Ok(ActionMode::Fertilization),
            "irrigation" => Ok(ActionMode::Irrigation),
            "all" => Ok(ActionMode::All),
            _ => Err(EnvError::Config {
                name: "actions".into(),
                message: format!("{s:?}: expected fertilization, irrigation or all"),
            }),
        }
    }
}

/// The irrigation levels of a discrete space: `0, step_mm, ..., (count - 1) * step_mm`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IrrigationLevels {
    pub count: u32,
    pub step_mm: f64,
}

impl Default for IrrigationLevels {
    /// 0, 10, ..., 50 mm.
    fn default() -> Self {
        IrrigationLevels {
            count: 6,
            step_mm: 10.0,
        }
    }
}

impl IrrigationLevels {
    /// The largest level, mm.
    pub fn max_mm(&self) -> f64 {
        self.count.saturating_sub(1) as f64 * self.step_mm
    }
}

impl std::str::FromStr for IrrigationLevels {
    type Err = EnvError;
    /// `0:MAX:STEP` mm (e.g. `0:50:10`: 0, 10, ..., 50): evenly spaced from 0.
    fn from_str(s: &str) -> Result<IrrigationLevels, EnvError> {
        let bad = |m: &str| EnvError::Config {
            name: "irrigation levels".into(),
            message: format!("{s:?}: {m}"),
        };
        let parts: Vec<f64> = s
            .split(':')
            .map(|p| p.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad("expected 0:MAX:STEP in mm, e.g. 0:50:10"))?;
        let [start, max, step] = parts.as_slice() else {
            return Err(bad("expected 0:MAX:STEP in mm, e.g. 0:50:10"));
        };
        if *start != 0.0 {
            return Err(bad("the levels start at 0 mm (no irrigation)"));
        }
        if !(step.is_finite() && *step > 0.0 && max.is_finite() && *max >= *step) {
            return Err(bad("STEP must be positive and MAX at least STEP"));
        }
        let steps = max / step;
        if (steps - steps.round()).abs() > 1e-9 || steps.round() > 1000.0 {
            return Err(bad("MAX must be a whole number (at most 1000) of STEPs"));
        }
        Ok(IrrigationLevels {
            count: steps.round() as u32 + 1,
            step_mm: *step,
        })
    }
}

/// The declared action space.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ActionSpace {
    /// Fertilization: `n` actions; action `k` applies `k * step_kg_ha` kg N/ha.
    Discrete { n: u32, step_kg_ha: f64 },
    /// Fertilization: an amount in `0..=max_kg_ha` kg N/ha.
    Continuous { max_kg_ha: f64 },
    /// Irrigation: `levels` actions; action `k` applies `k * step_mm` mm.
    IrrigationDiscrete { levels: u32, step_mm: f64 },
    /// Irrigation: an amount in `0..=max_mm` mm.
    IrrigationContinuous { max_mm: f64 },
    /// Both: `n_levels * irrigation_levels` actions, `k = n_index * irrigation_levels +
    /// irrigation_index`, applying `n_index * step_kg_ha` kg N/ha and `irrigation_index *
    /// step_mm` mm.
    AllDiscrete {
        n_levels: u32,
        step_kg_ha: f64,
        irrigation_levels: u32,
        step_mm: f64,
    },
    /// Both: `[kg N/ha in 0..=max_kg_ha, mm in 0..=max_mm]`.
    AllContinuous { max_kg_ha: f64, max_mm: f64 },
}

impl Default for ActionSpace {
    /// The paper's `Discrete(21)`: 0, 10, ..., 200 kg N/ha.
    fn default() -> Self {
        ActionSpace::Discrete {
            n: 21,
            step_kg_ha: 10.0,
        }
    }
}

/// Tolerance so that 60.0 / 10.0 is 6, not 5.999...
const GRID_EPS: f64 = 1e-9;

fn floor_index(amount: f64, step: f64, count: u32) -> u32 {
    (((amount + GRID_EPS) / step).floor().max(0.0) as u32).min(count.saturating_sub(1))
}

impl ActionSpace {
    /// The continuous option: 0..=200 kg N/ha.
    pub fn continuous() -> ActionSpace {
        ActionSpace::Continuous { max_kg_ha: 200.0 }
    }

    /// The space of `mode`, discrete or continuous, with the paper's N grid (0..=200 kg N/ha,
    /// 10 kg steps) and these irrigation levels (continuous: `0..=levels.max_mm()`).
    pub fn of(mode: ActionMode, continuous: bool, levels: IrrigationLevels) -> ActionSpace {
        let (n, step_kg_ha) = (21, 10.0);
        let max_kg_ha = 200.0;
        match (mode, continuous) {
            (ActionMode::Fertilization, false) => ActionSpace::Discrete { n, step_kg_ha },
            (ActionMode::Fertilization, true) => ActionSpace::Continuous { max_kg_ha },
            (ActionMode::Irrigation, false) => ActionSpace::IrrigationDiscrete {
                levels: levels.count,
                step_mm: levels.step_mm,
            },
            (ActionMode::Irrigation, true) => ActionSpace::IrrigationContinuous {
                max_mm: levels.max_mm(),
            },
            (ActionMode::All, false) => ActionSpace::AllDiscrete {
                n_levels: n,
                step_kg_ha,
                irrigation_levels: levels.count,
                step_mm: levels.step_mm,
            },
            (ActionMode::All, true) => ActionSpace::AllContinuous {
                max_kg_ha,
                max_mm: levels.max_mm(),
            },
        }
    }

    /// Which decisions this space takes.
    pub fn mode(&self) -> ActionMode {
        match self {
            ActionSpace::Discrete { .. } | ActionSpace::Continuous { .. } => {
                ActionMode::Fertilization
            }
            ActionSpace::IrrigationDiscrete { .. } | ActionSpace::IrrigationContinuous { .. } => {
                ActionMode::Irrigation
            }
            ActionSpace::AllDiscrete { .. } | ActionSpace::AllContinuous { .. } => ActionMode::All,
        }
    }

    /// Number of actions of a discrete space (`None` when continuous).
    pub fn discrete_n(&self) -> Option<u32> {
        match *self {
            ActionSpace::Discrete { n, .. } => Some(n),
            ActionSpace::IrrigationDiscrete { levels, .. } => Some(levels),
            ActionSpace::AllDiscrete {
                n_levels,
                irrigation_levels,
                ..
            } => Some(n_levels.saturating_mul(irrigation_levels)),
            _ => None,
        }
    }

    /// The independent choices a discrete action combines, most significant first (`k = i0 *
    /// f1 + i1` for two): `[n_levels, irrigation_levels]` for `all`, one factor otherwise
    /// (`None` when continuous). Index 0 of each factor applies nothing.
    pub fn discrete_factors(&self) -> Option<Vec<usize>> {
        match *self {
            ActionSpace::AllDiscrete {
                n_levels,
                irrigation_levels,
                ..
            } => Some(vec![n_levels as usize, irrigation_levels as usize]),
            _ => self.discrete_n().map(|n| vec![n as usize]),
        }
    }

    /// Number of values of a continuous action (1, or 2 for `[N, irrigation]`; `None` when
    /// discrete).
    pub fn continuous_dim(&self) -> Option<usize> {
        match self {
            ActionSpace::Continuous { .. } | ActionSpace::IrrigationContinuous { .. } => Some(1),
            ActionSpace::AllContinuous { .. } => Some(2),
            _ => None,
        }
    }

    /// What an action applies, or why it is not in this space.
    pub fn day(&self, action: Action) -> Result<DayManagement, EnvError> {
        let bad = |reason: String| EnvError::InvalidAction {
            action: action.to_string(),
            reason,
        };
        let index = |k: u32, n: u32| {
            if k < n {
                Ok(k)
            } else {
                Err(bad(format!(
                    "the action space is Discrete({n}): 0..={}",
                    n.saturating_sub(1)
                )))
            }
        };
        let amount = |x: f64, max: f64, unit: &str| {
            if x.is_finite() && (0.0..=max).contains(&x) {
                Ok(x)
            } else {
                Err(bad(format!("the amount must be 0..={max} {unit}")))
            }
        };
        match (*self, action) {
            (ActionSpace::Discrete { n, step_kg_ha }, Action::Discrete(k)) => {
                Ok(fertilizer(index(k, n)? as f64 * step_kg_ha))
            }
            (ActionSpace::Continuous { max_kg_ha }, Action::Continuous(x)) => {
                Ok(fertilizer(amount(x, max_kg_ha, "kg N/ha")?))
            }
            (ActionSpace::IrrigationDiscrete { levels, step_mm }, Action::Discrete(k)) => {
                Ok(DayManagement {
                    n_kg_ha: 0.0,
                    irrigation_mm: index(k, levels)? as f64 * step_mm,
                })
            }
            (ActionSpace::IrrigationContinuous { max_mm }, Action::Continuous(x)) => {
                Ok(DayManagement {
                    n_kg_ha: 0.0,
                    irrigation_mm: amount(x, max_mm, "mm")?,
                })
            }
            (
                ActionSpace::AllDiscrete {
                    n_levels,
                    step_kg_ha,
                    irrigation_levels,
                    step_mm,
                },
                Action::Discrete(k),
            ) => {
                let k = index(k, n_levels.saturating_mul(irrigation_levels))?;
                Ok(DayManagement {
                    n_kg_ha: (k / irrigation_levels) as f64 * step_kg_ha,
                    irrigation_mm: (k % irrigation_levels) as f64 * step_mm,
                })
            }
            (ActionSpace::AllContinuous { max_kg_ha, max_mm }, Action::Joint([n, w])) => {
                Ok(DayManagement {
                    n_kg_ha: amount(n, max_kg_ha, "kg N/ha")?,
                    irrigation_mm: amount(w, max_mm, "mm")?,
                })
            }
            (space, _) => Err(bad(format!("the action space is {}", space.expects()))),
        }
    }

    /// The kind of action this space takes, for error messages.
    fn expects(&self) -> String {
        match (self.discrete_n(), self.continuous_dim()) {
            (Some(n), _) => format!("Discrete({n}); give Action::Discrete(k)"),
            (None, Some(1)) => {
                "continuous (one amount); give Action::Continuous(amount)".to_string()
            }
            _ => "a Box [kg N/ha, irrigation mm]; give Action::Joint([kg, mm])".to_string(),
        }
    }

    /// Kilograms of N/ha an action applies, or why it is not in this space.
    pub fn kg_ha(&self, action: Action) -> Result<f64, EnvError> {
        self.day(action).map(|d| d.n_kg_ha)
    }

    /// The largest amount of N one action can apply, kg N/ha (0 in the irrigation mode).
    pub fn max_kg_ha(&self) -> f64 {
        match *self {
            ActionSpace::Discrete { n, step_kg_ha } => n.saturating_sub(1) as f64 * step_kg_ha,
            ActionSpace::Continuous { max_kg_ha }
            | ActionSpace::AllContinuous { max_kg_ha, .. } => max_kg_ha,
            ActionSpace::AllDiscrete {
                n_levels,
                step_kg_ha,
                ..
            } => n_levels.saturating_sub(1) as f64 * step_kg_ha,
            ActionSpace::IrrigationDiscrete { .. } | ActionSpace::IrrigationContinuous { .. } => {
                0.0
            }
        }
    }

    /// The largest amount of water one action can apply, mm (0 in the fertilization mode).
    pub fn max_irrigation_mm(&self) -> f64 {
        match *self {
            ActionSpace::IrrigationDiscrete { levels, step_mm } => {
                levels.saturating_sub(1) as f64 * step_mm
            }
            ActionSpace::AllDiscrete {
                irrigation_levels,
                step_mm,
                ..
            } => irrigation_levels.saturating_sub(1) as f64 * step_mm,
            ActionSpace::IrrigationContinuous { max_mm }
            | ActionSpace::AllContinuous { max_mm, .. } => max_mm,
            ActionSpace::Discrete { .. } | ActionSpace::Continuous { .. } => 0.0,
        }
    }

    /// The smallest non-zero N and water one action can give (a grid step; a tiny amount in
    /// a continuous space; 0 where the space does not give it).
    pub fn smallest(&self) -> DayManagement {
        const TINY: f64 = 1e-9;
        match *self {
            ActionSpace::Discrete { step_kg_ha, .. } => fertilizer(step_kg_ha),
            ActionSpace::Continuous { .. } => fertilizer(TINY),
            ActionSpace::IrrigationDiscrete { step_mm, .. } => DayManagement {
                n_kg_ha: 0.0,
                irrigation_mm: step_mm,
            },
            ActionSpace::IrrigationContinuous { .. } => DayManagement {
                n_kg_ha: 0.0,
                irrigation_mm: TINY,
            },
            ActionSpace::AllDiscrete {
                step_kg_ha,
                step_mm,
                ..
            } => DayManagement {
                n_kg_ha: step_kg_ha,
                irrigation_mm: step_mm,
            },
            ActionSpace::AllContinuous { .. } => DayManagement {
                n_kg_ha: TINY,
                irrigation_mm: TINY,
            },
        }
    }

    /// The largest action applying at most `kg_ha` N (0 when none does), and what it applies
    /// (no water).
    pub fn largest_within(&self, kg_ha: f64) -> (Action, f64) {
        let (action, day) = self.largest_within_day(fertilizer(kg_ha));
        (action, day.n_kg_ha)
    }

    /// The action applying the most N and water within `want` on each (each floored to the
    /// space's grid and capped at one action's maximum), and what it applies.
    pub fn largest_within_day(&self, want: DayManagement) -> (Action, DayManagement) {
        let kg = want.n_kg_ha.clamp(0.0, self.max_kg_ha());
        let mm = want.irrigation_mm.clamp(0.0, self.max_irrigation_mm());
        match *self {
            ActionSpace::Discrete { n, step_kg_ha } => {
                let k = floor_index(kg, step_kg_ha, n);
                (Action::Discrete(k), fertilizer(k as f64 * step_kg_ha))
            }
            ActionSpace::Continuous { .. } => (Action::Continuous(kg), fertilizer(kg)),
            ActionSpace::IrrigationDiscrete { levels, step_mm } => {
                let k = floor_index(mm, step_mm, levels);
                let day = DayManagement {
                    n_kg_ha: 0.0,
                    irrigation_mm: k as f64 * step_mm,
                };
                (Action::Discrete(k), day)
            }
            ActionSpace::IrrigationContinuous { .. } => (
                Action::Continuous(mm),
                DayManagement {
                    n_kg_ha: 0.0,
                    irrigation_mm: mm,
                },
            ),
            ActionSpace::AllDiscrete {
                n_levels,
                step_kg_ha,
                irrigation_levels,
                step_mm,
            } => {
                let i = floor_index(kg, step_kg_ha, n_levels);
                let j = floor_index(mm, step_mm, irrigation_levels);
                let day = DayManagement {
                    n_kg_ha: i as f64 * step_kg_ha,
                    irrigation_mm: j as f64 * step_mm,
                };
                (Action::Discrete(i * irrigation_levels + j), day)
            }
            ActionSpace::AllContinuous { .. } => (
                Action::Joint([kg, mm]),
                DayManagement {
                    n_kg_ha: kg,
                    irrigation_mm: mm,
                },
            ),
        }
    }

    /// Check the space itself (at least one action, finite positive amounts).
    pub fn validate(&self) -> Result<(), EnvError> {
        let step = |x: f64| x.is_finite() && x > 0.0;
        let ok = match *self {
            ActionSpace::Discrete { n, step_kg_ha } => n >= 1 && step(step_kg_ha),
            ActionSpace::Continuous { max_kg_ha } => step(max_kg_ha),
            ActionSpace::IrrigationDiscrete { levels, step_mm } => levels >= 1 && step(step_mm),
            ActionSpace::IrrigationContinuous { max_mm } => step(max_mm),
            ActionSpace::AllDiscrete {
                n_levels,
                step_kg_ha,
                irrigation_levels,
                step_mm,
            } => {
                n_levels >= 1
                    && irrigation_levels >= 1
                    && n_levels.checked_mul(irrigation_levels).is_some()
                    && step(step_kg_ha)
                    && step(step_mm)
            }
            ActionSpace::AllContinuous { max_kg_ha, max_mm } => step(max_kg_ha) && step(max_mm),
        };
        if ok {
            Ok(())
        } else {
            Err(EnvError::Config {
                name: "action".into(),
                message: format!("{self:?} is not a usable action space"),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn discrete_21_is_ten_kg_steps() {
        let s = ActionSpace::default();
        assert_eq!(s.kg_ha(Action::Discrete(0)).unwrap(), 0.0);
        assert_eq!(s.kg_ha(Action::Discrete(20)).unwrap(), 200.0);
        assert_eq!(s.max_kg_ha(), 200.0);
        let e = s.kg_ha(Action::Discrete(21)).unwrap_err().to_string();
        assert!(e.contains("Discrete(21)") && e.contains("0..=20"), "{e}");
        assert!(s.kg_ha(Action::Continuous(10.0)).is_err());
        assert_eq!(
            ActionSpace::of(
                ActionMode::Fertilization,
                false,
                IrrigationLevels::default()
            ),
            s
        );
    }

    #[test]
    fn continuous_rejects_out_of_range_and_nan() {
        let s = ActionSpace::continuous();
        assert_eq!(s.kg_ha(Action::Continuous(37.5)).unwrap(), 37.5);
        for bad in [-1.0, 200.5, f64::NAN, f64::INFINITY] {
            assert!(s.kg_ha(Action::Continuous(bad)).is_err(), "{bad}");
        }
        assert!(s.kg_ha(Action::Discrete(1)).is_err());
    }

    #[test]
    fn largest_within_floors_to_the_grid() {
        let s = ActionSpace::default();
        assert_eq!(s.largest_within(60.0), (Action::Discrete(6), 60.0));
        assert_eq!(s.largest_within(24.0), (Action::Discrete(2), 20.0));
        assert_eq!(s.largest_within(224.0), (Action::Discrete(20), 200.0));
        let c = ActionSpace::continuous();
        assert_eq!(c.largest_within(224.0), (Action::Continuous(200.0), 200.0));
    }

    #[test]
    fn all_discrete_flattens_n_major_irrigation_minor() {
        let s = ActionSpace::of(ActionMode::All, false, IrrigationLevels::default());
        assert_eq!(s.discrete_n(), Some(21 * 6));
        for n_index in 0..21u32 {
            for irr_index in 0..6u32 {
                let day = s.day(Action::Discrete(n_index * 6 + irr_index)).unwrap();
                assert_eq!(day.n_kg_ha, 10.0 * n_index as f64);
                assert_eq!(day.irrigation_mm, 10.0 * irr_index as f64);
                // the action that gives this day is the same index
                assert_eq!(
                    s.largest_within_day(day).0,
                    Action::Discrete(n_index * 6 + irr_index)
                );
            }
        }
        let e = s.day(Action::Discrete(126)).unwrap_err().to_string();
        assert!(e.contains("Discrete(126)") && e.contains("0..=125"), "{e}");
        assert_eq!(
            s.largest_within_day(DayManagement {
                n_kg_ha: 35.0,
                irrigation_mm: 80.0
            }),
            (
                Action::Discrete(3 * 6 + 5),
                DayManagement {
                    n_kg_ha: 30.0,
                    irrigation_mm: 50.0
                }
            )
        );
    }

    #[test]
    fn irrigation_spaces_give_water_only() {
        let levels: IrrigationLevels = "0:30:5".parse().unwrap();
        assert_eq!(
            levels,
            IrrigationLevels {
                count: 7,
                step_mm: 5.0
            }
        );
        let d = ActionSpace::of(ActionMode::Irrigation, false, levels);
        assert_eq!(d.discrete_n(), Some(7));
        assert_eq!(d.day(Action::Discrete(3)).unwrap().irrigation_mm, 15.0);
        assert_eq!(d.max_kg_ha(), 0.0);
        let c = ActionSpace::of(ActionMode::Irrigation, true, levels);
        assert_eq!(c.continuous_dim(), Some(1));
        let day = c.day(Action::Continuous(12.5)).unwrap();
        assert_eq!((day.n_kg_ha, day.irrigation_mm), (0.0, 12.5));
        let e = c.day(Action::Continuous(31.0)).unwrap_err().to_string();
        assert!(e.contains("0..=30 mm"), "{e}");
        let b = ActionSpace::of(ActionMode::All, true, levels);
        assert_eq!(b.continuous_dim(), Some(2));
        let day = b.day(Action::Joint([40.0, 20.0])).unwrap();
        assert_eq!((day.n_kg_ha, day.irrigation_mm), (40.0, 20.0));
        let e = b.day(Action::Continuous(4.0)).unwrap_err().to_string();
        assert!(e.contains("Box [kg N/ha, irrigation mm]"), "{e}");
        assert!(b.day(Action::Joint([40.0, f64::NAN])).is_err());
    }

    #[test]
    fn irrigation_levels_parse_with_clear_errors() {
        assert_eq!(
            "0:50:10".parse::<IrrigationLevels>().unwrap(),
            IrrigationLevels::default()
        );
        for (bad, why) in [
            ("5:50:10", "start at 0"),
            ("0:45:10", "whole number"),
            ("0:50", "0:MAX:STEP"),
            ("0:x:10", "0:MAX:STEP"),
            ("0:50:0", "positive"),
        ] {
            let e = bad.parse::<IrrigationLevels>().unwrap_err().to_string();
            assert!(e.contains(why) && e.contains(bad), "{bad}: {e}");
        }
        let e = "watering".parse::<ActionMode>().unwrap_err().to_string();
        assert!(e.contains("fertilization, irrigation or all"), "{e}");
    }
}
