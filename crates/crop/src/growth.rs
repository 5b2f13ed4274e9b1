//! CERES-Maize assimilation (DSSAT 4.8 `MZ_GROSUB`, "Daily Photosynthesis Rate").
//!
//! CARBO = intercepted PAR per plant * RUE * f(CO2) * min(PRFT, SWFAC, NSTRES) * SLPF.

use crate::inputs::species::Species;
use crate::simulation::MAX_LAYERS;
use crate::soil_layers::SoilLayers;

/// Light interception coefficient from row spacing and population (LIFAC, JIL 2006).
pub fn light_extinction(row_spacing_cm: f64, plants_m2: f64) -> f64 {
    1.5 - 0.768 * ((row_spacing_cm * 0.01).powi(2) * plants_m2).powf(0.1)
}

/// Inputs of the daily assimilation.
#[derive(Debug, Clone, Copy)]
pub struct AssimilationInput {
    pub srad_mj_m2: f64,
    pub tmax_c: f64,
    pub tmin_c: f64,
    pub lai: f64,
    pub plants_m2: f64,
    /// Light interception coefficient LIFAC ([`light_extinction`] of the row spacing and
    /// population, computed once per season).
    pub lifac: f64,
    pub rue_g_mj: f64,
    pub co2_factor: f64,
    pub swfac: f64,
    pub nstres: f64,
    pub slpf: f64,
}

/// Potential (PCARB) and actual (CARBO) assimilation, g/plant/day.
pub fn assimilation(species: &Species, a: &AssimilationInput) -> (f64, f64) {
    if a.plants_m2 <= 0.0 {
        return (0.0, 0.0);
    }
    let par = a.srad_mj_m2 * species.par_fraction;
    // Intercepted PAR, MJ/plant/day (Beer's law).
    let ipar = par / a.plants_m2 * (1.0 - (-a.lifac * a.lai).exp());
    let pcarb = ipar * a.rue_g_mj * a.co2_factor;
    // Temperature response on a day-weighted temperature.
    let prft = species
        .prft
        .response(0.25 * a.tmin_c + 0.75 * a.tmax_c)
        .clamp(0.0, 1.0);
    // CO2 x water interaction term of DSSAT 4.8 (ozone off): min(1, PCO2 / SWFAC).
    let co2_water = if a.swfac < 0.0001 {
        1.0
    } else {
        (a.co2_factor / a.swfac).min(1.0)
    };
    let carbo = pcarb * prft.min(a.swfac).min(a.nstres).min(co2_water) * a.slpf;
    (pcarb, carbo.max(0.0))
}

/// Waterlogging factor SATFAC (0 none .. 1 full), with per-layer saturated-day counters.
/// Roots suffer after 2 days with less than PORMIN air-filled pore space.
pub fn saturation_factor(
    layers: &SoilLayers,
    sw: &[f64; MAX_LAYERS],
    rlv: &[f64; MAX_LAYERS],
    pormin: f64,
    saturated_days: &mut [f64; MAX_LAYERS],
) -> f64 {
    let mut sum_ex = 0.0;
    let mut sum_rl = 0.0;
    for l in 0..layers.n.min(MAX_LAYERS) {
        if layers.sat[l] - sw[l] >= pormin {
            saturated_days[l] = 0.0;
        } else {
            saturated_days[l] += 1.0;
        }
        let swexf = if saturated_days[l] > 2.0 {
            ((layers.sat[l] - sw[l]) / pormin).max(0.0)
        } else {
            1.0
        }
        .min(1.0);
        sum_ex += layers.thickness_cm[l] * rlv[l] * (1.0 - swexf);
        sum_rl += layers.thickness_cm[l] * rlv[l];
    }
    if sum_rl > 0.0 {
        (sum_ex / sum_rl).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input() -> AssimilationInput {
        AssimilationInput {
            srad_mj_m2: 20.0,
            tmax_c: 28.0,
            tmin_c: 16.0,
            lai: 4.0,
            plants_m2: 7.5,
            lifac: light_extinction(76.0, 7.5),
            rue_g_mj: 4.2,
            co2_factor: 1.0,
            swfac: 1.0,
            nstres: 1.0,
            slpf: 1.0,
        }
    }

    #[test]
    fn light_extinction_at_reference_density() {
        let k = light_extinction(76.0, 7.5);
        assert!((k - 0.611).abs() < 0.002, "{k}");
    }

    #[test]
    fn assimilation_scales_with_stress() {
        let s = Species::mzcer048();
        let (pc, c) = assimilation(&s, &input());
        let k = light_extinction(76.0, 7.5);
        let expect = 10.0 / 7.5 * (1.0 - (-k * 4.0).exp()) * 4.2;
        assert!((pc - expect).abs() < 1e-9);
        assert!((c - pc).abs() < 1e-9);
        let (_, half) = assimilation(
            &s,
            &AssimilationInput {
                nstres: 0.5,
                ..input()
            },
        );
        assert!((half - 0.5 * pc).abs() < 1e-9);
        let (_, cold) = assimilation(
            &s,
            &AssimilationInput {
                tmax_c: 5.0,
                tmin_c: 0.0,
                ..input()
            },
        );
        assert_eq!(cold, 0.0);
    }
}
