//! Maize cultivar (`.CUL`) and ecotype (`.ECO`) parameters of CERES-Maize.

use serde::{Deserialize, Serialize};

/// A CERES-Maize cultivar (one line of `MZCER048.CUL`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cultivar {
    /// VAR#, e.g. `IB1052`.
    pub id: String,
    /// VRNAME, e.g. `DK 611`.
    pub name: String,
    /// ECO#: the ecotype this cultivar uses.
    pub ecotype_id: String,
    /// P1: thermal time from emergence to end of juvenile phase, °C·d above 8 °C.
    pub p1: f64,
    /// P2: photoperiod sensitivity, days of delay per hour above the longest non-delaying day.
    pub p2: f64,
    /// P5: thermal time from silking to physiological maturity, °C·d above 8 °C.
    pub p5: f64,
    /// G2: maximum kernels per plant.
    pub g2: f64,
    /// G3: kernel filling rate under optimum conditions, mg/day.
    pub g3: f64,
    /// PHINT: phyllochron interval, °C·d per leaf tip.
    pub phint: f64,
}

/// A CERES-Maize ecotype (one line of `MZCER048.ECO`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ecotype {
    pub id: String,
    pub name: String,
    /// TBASE: base temperature for development, °C.
    pub tbase_c: f64,
    /// TOPT: optimum temperature for development, °C.
    pub topt_c: f64,
    /// ROPT: top of the optimum plateau, °C.
    pub ropt_c: f64,
    /// P20: critical daylength above which development is delayed, h.
    pub p20_h: f64,
    /// DJTI: minimum days from end of juvenile phase to tassel initiation.
    pub djti_d: f64,
    /// GDDE: thermal time per cm of sowing depth for emergence, °C·d/cm.
    pub gdde: f64,
    /// DSGFT: thermal time from silking to effective grain filling, °C·d.
    pub dsgft: f64,
    /// RUE: radiation use efficiency, g plant dry matter/MJ PAR.
    pub rue_g_mj: f64,
    /// KCAN: canopy light extinction coefficient for PAR.
    pub kcan: f64,
    /// TSEN: critical temperature below which leaf damage occurs, °C.
    pub tsen_c: f64,
    /// CDAY: number of cold days (below TSEN) after which the crop dies.
    pub cday: f64,
}

impl Cultivar {
    /// IB1052 "DK 611", as in DSSAT 4.8's `MZCER048.CUL` (the cultivar of the Ames study).
    pub fn ib1052() -> Cultivar {
        Cultivar {
            id: "IB1052".into(),
            name: "DK 611".into(),
            ecotype_id: "IB0001".into(),
            p1: 260.0,
            p2: 0.1,
            p5: 800.0,
            g2: 980.0,
            g3: 5.7,
            phint: 48.0,
        }
    }
}

impl Ecotype {
    /// IB0001 "GENERIC MIDWEST1", as in DSSAT 4.8's `MZCER048.ECO`.
    pub fn ib0001() -> Ecotype {
        Ecotype {
            id: "IB0001".into(),
            name: "GENERIC MIDWEST1".into(),
            tbase_c: 8.0,
            topt_c: 34.0,
            ropt_c: 34.0,
            p20_h: 12.5,
            djti_d: 4.0,
            gdde: 6.0,
            dsgft: 170.0,
            rue_g_mj: 4.2,
            kcan: 0.85,
            tsen_c: 6.0,
            cday: 15.0,
        }
    }
}
