//! CERES-Maize species parameters (DSSAT 4.8 `MZCER048.SPE`), typed, with embedded defaults.
//!
//! Only the parameters CERES-Maize reads are kept; the values are those of the shipped file.

use serde::{Deserialize, Serialize};

/// A four-point piecewise-linear temperature response (base, optimum from, optimum to, max), °C.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TemperatureCurve {
    pub base_c: f64,
    pub opt_low_c: f64,
    pub opt_high_c: f64,
    pub max_c: f64,
}

impl TemperatureCurve {
    /// DSSAT `CURV('LIN', ...)`: 0 below base and above max, 1 on the plateau, linear between.
    pub fn response(&self, t_c: f64) -> f64 {
        if t_c <= self.base_c || t_c >= self.max_c {
            0.0
        } else if t_c < self.opt_low_c {
            (t_c - self.base_c) / (self.opt_low_c - self.base_c)
        } else if t_c <= self.opt_high_c {
            1.0
        } else {
            (self.max_c - t_c) / (self.max_c - self.opt_high_c)
        }
    }
}

/// Species coefficients of CERES-Maize.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Species {
    /// PRFTC: temperature effect on photosynthesis (on 0.25*TMIN + 0.75*TMAX).
    pub prft: TemperatureCurve,
    /// RGFIL: temperature effect on relative grain filling rate (on mean temperature).
    pub rgfil: TemperatureCurve,
    /// PARSR: PAR / solar radiation.
    pub par_fraction: f64,
    /// CO2X, CO2Y: relative photosynthesis vs atmospheric CO2 (ppm).
    pub co2_ppm: [f64; 10],
    pub co2_effect: [f64; 10],
    /// FSLFW, FSLFN: leaf area senesced per day under full water / N stress.
    pub fslfw: f64,
    pub fslfn: f64,
    /// RSGR: relative grain fill rate below which the crop may mature early.
    pub rsgr: f64,
    /// RSGRT: consecutive days below RSGR that trigger early maturity.
    pub rsgrt_d: f64,
    /// CARBOT: consecutive days without assimilation that trigger early maturity.
    pub carbot_d: f64,
    /// DSGT: maximum days from sowing to germination.
    pub dsgt_d: f64,
    /// DGET: maximum thermal time germination to emergence, °C·d.
    pub dget: f64,
    /// SWCG: minimum available soil water for germination, cm3/cm3.
    pub swcg: f64,
    /// Organ weights at emergence, g/plant (STMWTE, RTWTE, LFWTE, SEEDRVE).
    pub stem_wt_emerg_g: f64,
    pub root_wt_emerg_g: f64,
    pub leaf_wt_emerg_g: f64,
    pub seed_reserve_emerg_g: f64,
    /// LEAFNOE: leaf number at emergence.
    pub leaf_no_emerg: f64,
    /// PLAE: leaf area at emergence, cm2/plant.
    pub leaf_area_emerg_cm2: f64,
    /// TMNC: tops minimum N concentration, g N/g.
    pub tmnc: f64,
    /// TANCE: tops N concentration at emergence, g N/g.
    pub tance: f64,
    /// RCNP: root critical N concentration, g N/g.
    pub rcnp: f64,
    /// RANCE: root N concentration at emergence, g N/g.
    pub rance: f64,
    /// CTCNP1, CTCNP2: critical tops N, TCNP = exp(CTCNP1 - CTCNP2 * XSTAGE) / 100.
    pub ctcnp1: f64,
    pub ctcnp2: f64,
    /// PORM: minimum air-filled pore volume for unstressed roots, cm3/cm3.
    pub pormin: f64,
    /// RLWR: root length per weight, 1e4 cm/g.
    pub rlwr: f64,
    /// RWUEP1: threshold of uptake / potential transpiration below which expansion is reduced.
    pub rwuep1: f64,
}

impl Species {
    /// The values of DSSAT 4.8 `MZCER048.SPE`.
    pub fn mzcer048() -> Species {
        Species {
            prft: TemperatureCurve {
                base_c: 6.2,
                opt_low_c: 16.5,
                opt_high_c: 33.0,
                max_c: 44.0,
            },
            rgfil: TemperatureCurve {
                base_c: 5.5,
                opt_low_c: 16.0,
                opt_high_c: 27.0,
                max_c: 35.0,
            },
            par_fraction: 0.5,
            co2_ppm: [
                0.0, 220.0, 280.0, 330.0, 400.0, 490.0, 570.0, 750.0, 990.0, 9999.0,
            ],
            co2_effect: [0.0, 0.85, 0.95, 1.00, 1.02, 1.04, 1.05, 1.06, 1.07, 1.08],
            fslfw: 0.05,
            fslfn: 0.05,
            rsgr: 0.1,
            rsgrt_d: 5.0,
            carbot_d: 7.0,
            dsgt_d: 21.0,
            dget: 150.0,
            swcg: 0.02,
            stem_wt_emerg_g: 0.20,
            root_wt_emerg_g: 0.20,
            leaf_wt_emerg_g: 0.20,
            seed_reserve_emerg_g: 0.20,
            leaf_no_emerg: 1.0,
            leaf_area_emerg_cm2: 1.0,
            tmnc: 0.0045,
            tance: 0.044,
            rcnp: 0.0106,
            rance: 0.022,
            ctcnp1: 1.52,
            ctcnp2: 0.16,
            pormin: 0.05,
            rlwr: 0.98,
            rwuep1: 1.5,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curve_is_zero_outside_and_one_on_plateau() {
        let c = Species::mzcer048().rgfil;
        assert_eq!(c.response(5.0), 0.0);
        assert_eq!(c.response(36.0), 0.0);
        assert_eq!(c.response(20.0), 1.0);
        assert!((c.response(10.75) - 0.5).abs() < 1e-12);
        assert!((c.response(31.0) - 0.5).abs() < 1e-12);
    }
}
