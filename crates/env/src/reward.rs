//! The reward of the paper's Eq. 2 (Wang et al., Section 2.1) with a water cost:
//! each day `-w2*N - w3*L - w4*I`, plus `w1*Y` on the day of harvest (`I`: irrigation, mm;
//! 0 in the fertilization mode, where the reward is exactly Eq. 2).

use serde::{Deserialize, Serialize};

/// Weights of Eq. 2 and the water cost. Defaults: corn and N prices of 1999 (USDA), leaching
/// at five times N, water at [`DEFAULT_WATER_PER_MM`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RewardWeights {
    /// w1: value of grain, per kg/ha of yield.
    pub yield_per_kg: f64,
    /// w2: cost of fertilizer, per kg N/ha applied.
    pub n_per_kg: f64,
    /// w3: cost of nitrate leaching, per kg N/ha leached.
    pub leach_per_kg: f64,
    /// w4: cost of irrigation water, per mm applied on a hectare.
    pub water_per_mm: f64,
}

/// w4 default, USD per mm·ha: pumping a well onto a center pivot at about US$4 per acre-inch
/// (energy, repairs and maintenance; the order of the University of Nebraska extension's
/// irrigation cost estimates around 2000, consistent with the 1999 prices of w1-w3):
/// 4 / (0.4047 ha × 25.4 mm) = 0.389, rounded.
pub const DEFAULT_WATER_PER_MM: f64 = 0.39;

impl Default for RewardWeights {
    fn default() -> Self {
        RewardWeights {
            yield_per_kg: 0.07087,
            n_per_kg: 0.39,
            leach_per_kg: 1.95,
            water_per_mm: DEFAULT_WATER_PER_MM,
        }
    }
}

impl RewardWeights {
    /// Eq. 2, daily part: `-w2*N - w3*L` for `n_kg_ha` applied and `leached_kg_ha` leached that day.
    pub fn daily(&self, n_kg_ha: f64, leached_kg_ha: f64) -> f64 {
        -self.n_per_kg * n_kg_ha - self.leach_per_kg * leached_kg_ha
    }

    /// The daily part with water: `-w2*N - w3*L - w4*I` for `irrigation_mm` applied that day
    /// (with no water, exactly [`RewardWeights::daily`]).
    pub fn daily_with_water(&self, n_kg_ha: f64, leached_kg_ha: f64, irrigation_mm: f64) -> f64 {
        let daily = self.daily(n_kg_ha, leached_kg_ha);
        if irrigation_mm == 0.0 {
            daily
        } else {
            daily - self.water_per_mm * irrigation_mm
        }
    }

    /// Eq. 2, harvest part: `w1*Y` for a grain yield of `yield_kg_ha`.
    pub fn harvest(&self, yield_kg_ha: f64) -> f64 {
        self.yield_per_kg * yield_kg_ha
    }

    /// The return of a whole season, `w1*Y - w2*sum(N) - w3*sum(L)`.
    pub fn season(&self, yield_kg_ha: f64, n_kg_ha: f64, leached_kg_ha: f64) -> f64 {
        self.harvest(yield_kg_ha) + self.daily(n_kg_ha, leached_kg_ha)
    }

    /// The return of a whole season with water, `w1*Y - w2*sum(N) - w3*sum(L) - w4*sum(I)`.
    pub fn season_with_water(
        &self,
        yield_kg_ha: f64,
        n_kg_ha: f64,
        leached_kg_ha: f64,
        irrigation_mm: f64,
    ) -> f64 {
        self.season(yield_kg_ha, n_kg_ha, leached_kg_ha) - self.water_per_mm * irrigation_mm
    }

    /// Reject weights that are not finite.
    pub fn validate(&self) -> Result<(), crate::EnvError> {
        for (name, v) in [
            ("reward.yield_per_kg", self.yield_per_kg),
            ("reward.n_per_kg", self.n_per_kg),
            ("reward.leach_per_kg", self.leach_per_kg),
            ("reward.water_per_mm", self.water_per_mm),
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

    #[test]
    fn water_costs_w4_per_mm_and_nothing_without_water() {
        let w = RewardWeights::default();
        assert!((w.water_per_mm - 4.0 / (0.404686 * 25.4)).abs() < 0.01);
        // 100 mm of water cost 39 on top of Eq. 2
        assert!((w.season_with_water(8000.0, 150.0, 10.0, 100.0) - (488.96 - 39.0)).abs() < 1e-9);
        assert_eq!(w.daily_with_water(10.0, 0.5, 0.0), w.daily(10.0, 0.5));
        assert!((w.daily_with_water(0.0, 0.0, 25.0) + 9.75).abs() < 1e-12);
        let bad = RewardWeights {
            water_per_mm: f64::NAN,
            ..w
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("water_per_mm"));
    }
}
