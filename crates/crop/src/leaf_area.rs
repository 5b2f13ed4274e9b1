//! CERES-Maize leaf appearance, leaf area expansion and senescence (DSSAT 4.8 `MZ_GROSUB`).

use crate::inputs::species::Species;

/// Fraction of a phyllochron completed today (TI): the first five leaves appear faster
/// (PC = 0.66 + 0.068 * CUMPH below 5 leaves). CERES-Maize (Jones & Kiniry 1986).
pub fn phyllochron_fraction(dtt: f64, phint: f64, cumph: f64) -> f64 {
    let pc = if cumph < 5.0 {
        0.66 + 0.068 * cumph
    } else {
        1.0
    };
    dtt / (phint * pc)
}

/// Leaf area growth in the juvenile phase, cm2/plant/day (the first 4 leaves expand faster).
pub fn expansion_juvenile(xn: f64, ti: f64, stress: f64) -> f64 {
    if xn < 4.0 {
        4.0 * xn * ti * stress
    } else {
        3.0 * xn * xn * ti * stress
    }
}

/// Leaf area growth from end of juvenile phase to tassel initiation, cm2/plant/day.
pub fn expansion_induction(xn: f64, ti: f64, stress: f64) -> f64 {
    3.5 * xn * xn * ti * stress
}

/// Leaf area growth from tassel initiation to silking, cm2/plant/day: leaf size rises to a
/// plateau of 170 cm2/phyllochron (x 3.5) and falls for the last three leaves.
pub fn expansion_after_tassel_initiation(xn: f64, ti: f64, tlno: f64, stress: f64) -> f64 {
    if xn < 12.0 {
        3.5 * xn * xn * ti * stress
    } else if xn < tlno - 2.9999 {
        3.5 * 170.0 * ti * stress
    } else {
        170.0 * 3.5 / (xn + 3.0 - tlno).sqrt() * ti * stress
    }
}

/// Leaf area of a given leaf weight, cm2/plant (CERES-Maize allometry, 267 cm2/g^0.8).
pub fn area_of_leaf_weight(leaf_wt_g: f64) -> f64 {
    leaf_wt_g.max(0.0).powf(0.8) * 267.0
}

/// Inputs of the daily senescence factor.
#[derive(Debug, Clone, Copy)]
pub struct SenescenceDrivers {
    pub swfac: f64,
    pub agefac: f64,
    pub lai: f64,
    pub tmin_c: f64,
}

/// Fraction of green leaf area senesced today from water, N, shading and cold (PLAS / green area).
pub fn senescence_fraction(species: &Species, d: &SenescenceDrivers) -> f64 {
    let water = (1.0 - species.fslfw) + species.fslfw * d.swfac;
    let nitrogen = (1.0 - species.fslfn) + species.fslfn * d.agefac;
    let light = if d.lai > 4.0 {
        1.0 - 0.008 * (d.lai - 4.0)
    } else {
        1.0
    };
    // Cold: frost-like damage below 6 °C.
    let cold = if d.tmin_c <= 6.0 {
        (1.0 - 0.01 * (d.tmin_c - 6.0).powi(2)).max(0.0)
    } else {
        1.0
    };
    1.0 - water.min(nitrogen).min(light).min(cold)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_leaves_appear_faster() {
        let slow = phyllochron_fraction(10.0, 48.0, 6.0);
        let fast = phyllochron_fraction(10.0, 48.0, 0.0);
        assert!((slow - 10.0 / 48.0).abs() < 1e-12);
        assert!((fast - 10.0 / (48.0 * 0.66)).abs() < 1e-12);
    }

    #[test]
    fn expansion_peaks_then_declines_for_last_leaves() {
        let mid = expansion_after_tassel_initiation(14.0, 0.2, 20.0, 1.0);
        let last = expansion_after_tassel_initiation(19.5, 0.2, 20.0, 1.0);
        assert!((mid - 3.5 * 170.0 * 0.2).abs() < 1e-9);
        assert!(last < mid);
        assert_eq!(expansion_juvenile(5.0, 0.2, 0.0), 0.0);
    }

    #[test]
    fn senescence_from_stresses() {
        let s = Species::mzcer048();
        let none = SenescenceDrivers {
            swfac: 1.0,
            agefac: 1.0,
            lai: 3.0,
            tmin_c: 15.0,
        };
        assert_eq!(senescence_fraction(&s, &none), 0.0);
        let dry = SenescenceDrivers { swfac: 0.0, ..none };
        assert!((senescence_fraction(&s, &dry) - 0.05).abs() < 1e-12);
        let frost = SenescenceDrivers {
            tmin_c: -4.0,
            ..none
        };
        assert!((senescence_fraction(&s, &frost) - 1.0).abs() < 1e-12);
    }
}
