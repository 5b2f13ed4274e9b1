//! CERES-Maize kernel number, grain filling and grain N (DSSAT 4.8 `MZ_PHENOL` / `MZ_GROSUB`).

use crate::inputs::species::Species;

/// Kernels per plant (GPP) and ears per m2 set at the start of effective grain filling from the
/// mean assimilation rate between silking and then (PSKER), with barrenness.
pub fn kernel_number(sump_g: f64, days_in_stage4: u32, g2: f64, plants_m2: f64) -> (f64, f64) {
    let days = days_in_stage4.max(1) as f64;
    // Mean plant growth rate around silking, mg/plant/day scaled (PSKER).
    let psker = sump_g * 1000.0 / days * 3.4 / 5.0;
    let mut gpp = (g2 * psker / 7200.0 + 50.0).clamp(0.0, g2);
    let mut ears = plants_m2;
    gpp = gpp.max(51.0);
    if gpp < g2 * 0.15 {
        ears = plants_m2 * (gpp / (g2 * 0.15)).powf(0.33);
    } else if plants_m2 > 12.0 && gpp < g2 * 0.5 {
        // Barrenness at high density (CIMMYT, US & JTR).
        let barfac = 0.0085 * (1.0 - gpp / g2) * plants_m2.powf(1.5);
        ears = plants_m2 * (gpp / (g2 * 0.5)).powf(barfac);
    }
    (gpp, ears.max(0.0))
}

/// Relative grain filling rate from mean temperature (RGFILL, SPE `RGFIL`).
pub fn relative_fill_rate(species: &Species, tmean_c: f64) -> f64 {
    species.rgfil.response(tmean_c).clamp(0.0, 1.0)
}

/// Grain growth, g/plant/day: kernels * G3 (mg/kernel/day) * RGFILL, reduced by water stress.
pub fn grain_growth(rgfill: f64, gpp: f64, g3_mg: f64, swfac: f64) -> f64 {
    rgfill * gpp * g3_mg * 0.001 * (0.45 + 0.55 * swfac)
}

/// N concentration of new grain growth, g N/g: 1-1.8 %, raised by heat and drought, lowered by N stress.
pub fn grain_n_concentration(turfac: f64, tmean_c: f64, nfac: f64) -> f64 {
    let drought = 1.125 - 0.125 * turfac;
    let heat = 0.690 + 0.0125 * tmean_c;
    (0.004 + 0.013 * nfac) * drought.max(heat)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernels_from_growth_rate_capped_at_g2() {
        // 4 g/plant/day over 15 days of stage 4.
        let (gpp, ears) = kernel_number(60.0, 15, 980.0, 7.5);
        let psker: f64 = 60.0 * 1000.0 / 15.0 * 3.4 / 5.0;
        assert!((gpp - (980.0 * psker / 7200.0 + 50.0).min(980.0)).abs() < 1e-9);
        assert_eq!(ears, 7.5);
        let (gpp_max, _) = kernel_number(600.0, 10, 980.0, 7.5);
        assert_eq!(gpp_max, 980.0);
        let (gpp_low, ears_low) = kernel_number(0.0, 10, 980.0, 7.5);
        assert_eq!(gpp_low, 51.0);
        assert!(ears_low < 7.5);
    }

    #[test]
    fn grain_growth_and_n() {
        assert!((grain_growth(1.0, 500.0, 5.7, 1.0) - 2.85).abs() < 1e-12);
        assert!((grain_growth(1.0, 500.0, 5.7, 0.0) - 2.85 * 0.45).abs() < 1e-12);
        let gn = grain_n_concentration(1.0, 20.0, 1.0);
        assert!((gn - 0.017).abs() < 1e-12);
    }
}
