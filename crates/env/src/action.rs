//! Actions: how much fertilizer N to apply today.
//!
//! - [`ActionSpace::Discrete`]: `Discrete(21)` by default, action `k` = `10*k` kg N/ha (the paper).
//! - [`ActionSpace::Continuous`]: any amount in `0..=max_kg_ha` kg N/ha (default 200).

use crate::error::EnvError;
use serde::{Deserialize, Serialize};

/// One action, as a learned policy emits it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Action {
    /// Index into a discrete action space.
    Discrete(u32),
    /// An amount of N, kg N/ha (continuous action space).
    Continuous(f64),
}

impl std::fmt::Display for Action {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Action::Discrete(k) => write!(f, "Discrete({k})"),
            Action::Continuous(x) => write!(f, "Continuous({x})"),
        }
    }
}

/// The declared action space.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ActionSpace {
    /// `n` actions; action `k` applies `k * step_kg_ha` kg N/ha.
    Discrete { n: u32, step_kg_ha: f64 },
    /// An amount in `0..=max_kg_ha` kg N/ha.
    Continuous { max_kg_ha: f64 },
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

impl ActionSpace {
    /// The continuous option: 0..=200 kg N/ha.
    pub fn continuous() -> ActionSpace {
        ActionSpace::Continuous { max_kg_ha: 200.0 }
    }

    /// Kilograms of N/ha an action applies, or why it is not in this space.
    pub fn kg_ha(&self, action: Action) -> Result<f64, EnvError> {
        let bad = |reason: String| EnvError::InvalidAction {
            action: action.to_string(),
            reason,
        };
        match (*self, action) {
            (ActionSpace::Discrete { n, step_kg_ha }, Action::Discrete(k)) => {
                if k < n {
                    Ok(k as f64 * step_kg_ha)
                } else {
                    Err(bad(format!(
                        "the action space is Discrete({n}): 0..={}",
                        n - 1
                    )))
                }
            }
            (ActionSpace::Continuous { max_kg_ha }, Action::Continuous(x)) => {
                if x.is_finite() && (0.0..=max_kg_ha).contains(&x) {
                    Ok(x)
                } else {
                    Err(bad(format!("the amount must be 0..={max_kg_ha} kg N/ha")))
                }
            }
            (ActionSpace::Discrete { n, .. }, Action::Continuous(_)) => Err(bad(format!(
                "the action space is Discrete({n}); give Action::Discrete(k)"
            ))),
            (ActionSpace::Continuous { .. }, Action::Discrete(_)) => Err(bad(
                "the action space is continuous; give Action::Continuous(kg)".into(),
            )),
        }
    }

    /// The largest amount one action can apply, kg N/ha.
    pub fn max_kg_ha(&self) -> f64 {
        match *self {
            ActionSpace::Discrete { n, step_kg_ha } => (n.saturating_sub(1)) as f64 * step_kg_ha,
            ActionSpace::Continuous { max_kg_ha } => max_kg_ha,
        }
    }

    /// The largest action applying at most `kg_ha` (0 when none does), and what it applies.
    pub fn largest_within(&self, kg_ha: f64) -> (Action, f64) {
        let kg = kg_ha.clamp(0.0, self.max_kg_ha());
        match *self {
            ActionSpace::Discrete { step_kg_ha, .. } => {
                // small tolerance so that 60.0 / 10.0 is 6, not 5.999...
                let k = ((kg + 1e-9) / step_kg_ha).floor() as u32;
                (Action::Discrete(k), k as f64 * step_kg_ha)
            }
            ActionSpace::Continuous { .. } => (Action::Continuous(kg), kg),
        }
    }

    /// Check the space itself (at least one action, finite positive amounts).
    pub fn validate(&self) -> Result<(), EnvError> {
        let ok = match *self {
            ActionSpace::Discrete { n, step_kg_ha } => {
                n >= 1 && step_kg_ha.is_finite() && step_kg_ha > 0.0
            }
            ActionSpace::Continuous { max_kg_ha } => max_kg_ha.is_finite() && max_kg_ha > 0.0,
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
}
