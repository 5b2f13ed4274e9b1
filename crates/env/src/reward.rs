//! The reward of the paper's Eq. 2 (Wang et al., Section 2.1):
//! each day `-w2*N - w3*L`, plus `w1*Y` on the day of harvest.

use serde::{Deserialize, Serialize};

/// Weights of Eq. 2. Defaults: corn and N prices of 1999 (USDA), leaching at five times N.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RewardWeights {
    /// w1: value of grain, per kg/ha of yield.
    pub yield_per_kg: f64,
    /// w2: cost of fertilizer, per kg N/ha applied.
    pub n_per_kg: f64,
    /// w3: cost of nitrate leaching, per kg N/ha leached.
    pub leach_per_kg: f64,
}

impl Default for RewardWeights {
    fn default() -> Self {
        RewardWeights {
            yield_per_kg: 0.07087,
            n_per_kg: 0.39,
            leach_per_kg: 1.95,
        }
    }
}

impl RewardWeights {
    /// Eq. 2, daily part: `-w2*N - w3*L` for `n_kg_ha` applied and `leached_kg_ha` leached that day.
    pub fn daily(&self, n_kg_ha: f64, leached_kg_ha: f64) -> f64 {
        -self.n_per_kg * n_kg_ha - self.leach_per_kg * leached_kg_ha
    }

    /// Eq. 2, harvest part: `w1*Y` for a grain yield of `yield_kg_ha`.
    pub fn harvest(&self, yield_kg_ha: f64) -> f64 {
        self.yield_per_kg * yield_kg_ha
    }

    /// The return of a whole season, `w1*Y - w2*sum(N) - w3*sum(L)`.
    pub fn season(&self, yield_kg_ha: f64, n_kg_ha: f64, leached_kg_ha: f64) -> f64 {
        self.harvest(yield_kg_ha) + self.daily(n_kg_ha, leached_kg_ha)
    }

    /// Reject weights that are not finite.
    pub fn validate(&self) -> Result<(), crate::EnvError> {
        for (name, v) in [
            ("reward.yield_per_kg", self.yield_per_kg),
            ("reward.n_per_kg", self.n_per_kg),
            ("reward.leach_per_kg", self.leach_per_kg),
        ] {
            if !v.is_finite() {
                return Err(crate::EnvError::Config {
                    name: name.into(),
                    message: format!("{v} is not a finite number"),
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_weights_and_formula() {
        let w = RewardWeights::default();
        assert_eq!(
            (w.yield_per_kg, w.n_per_kg, w.leach_per_kg),
            (0.07087, 0.39, 1.95)
        );
        assert!((w.leach_per_kg - 5.0 * w.n_per_kg).abs() < 1e-12);
        // 8000 kg/ha, 150 kg N, 10 kg leached: 566.96 - 58.5 - 19.5
        assert!((w.season(8000.0, 150.0, 10.0) - 488.96).abs() < 1e-9);
        assert!((w.daily(10.0, 0.5) - (-3.9 - 0.975)).abs() < 1e-12);
    }
}
