//! Atmospheric CO2 by year (Mauna Loa annual means) and its effect on growth.
//!
//! DSSAT's CO2 option `M` reads the observed Mauna Loa record (`CO2048.WDA`). We embed the
//! NOAA annual means (ppm) for 1958-2025 and clamp outside that range.

use crate::inputs::species::Species;

const FIRST_YEAR: i32 = 1958;

/// NOAA/GML Mauna Loa annual mean CO2, ppm, 1958..=2025 (1958 and 2025 are partial years).
const MAUNA_LOA_PPM: [f64; 68] = [
    315.98, 315.98, 316.91, 317.64, 318.45, 318.99, 319.62, 320.04, 321.37, 322.18, // 1958-67
    323.05, 324.62, 325.68, 326.32, 327.46, 329.68, 330.19, 331.13, 332.03, 333.84, // 1968-77
    335.41, 336.84, 338.76, 340.12, 341.48, 343.15, 344.87, 346.35, 347.61, 349.31, // 1978-87
    351.69, 353.20, 354.45, 355.70, 356.54, 357.21, 358.96, 360.97, 362.74, 363.88, // 1988-97
    366.84, 368.54, 369.71, 371.32, 373.45, 375.98, 377.70, 379.98, 382.09, 384.02, // 1998-07
    385.83, 387.64, 390.10, 391.85, 394.06, 396.74, 398.81, 401.01, 404.41, 406.76, // 2008-17
    408.72, 411.65, 414.21, 416.41, 418.53, 421.08, 424.61, 427.00, // 2018-25
];

/// Mauna Loa annual mean CO2 for `year`, ppm (nearest covered year outside 1958-2025).
pub fn mauna_loa_ppm(year: i32) -> f64 {
    let last = FIRST_YEAR + MAUNA_LOA_PPM.len() as i32 - 1;
    let y = year.clamp(FIRST_YEAR, last);
    MAUNA_LOA_PPM[(y - FIRST_YEAR) as usize]
}

/// DSSAT `TABEX`: linear interpolation in a table, clamped at its ends.
pub fn table_lookup(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    if x <= xs[0] {
        return ys[0];
    }
    for i in 1..xs.len() {
        if x <= xs[i] {
            let f = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
            return ys[i - 1] + f * (ys[i] - ys[i - 1]);
        }
    }
    ys[ys.len() - 1]
}

/// CERES-Maize relative photosynthesis at `co2_ppm` (SPE `CO2X`/`CO2Y`, PCO2).
pub fn co2_effect(species: &Species, co2_ppm: f64) -> f64 {
    table_lookup(&species.co2_ppm, &species.co2_effect, co2_ppm)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mauna_loa_covers_reference_years_and_rises() {
        assert!((mauna_loa_ppm(1999) - 368.54).abs() < 1e-9);
        assert!((mauna_loa_ppm(1981) - 340.12).abs() < 1e-9);
        assert_eq!(mauna_loa_ppm(1900), mauna_loa_ppm(1958));
        assert_eq!(mauna_loa_ppm(2100), mauna_loa_ppm(2025));
        for y in 1959..2025 {
            assert!(mauna_loa_ppm(y + 1) >= mauna_loa_ppm(y));
        }
    }

    #[test]
    fn co2_effect_interpolates_spe_table() {
        let s = Species::mzcer048();
        assert!((co2_effect(&s, 330.0) - 1.0).abs() < 1e-12);
        assert!((co2_effect(&s, 365.0) - 1.01).abs() < 1e-12);
        assert!((co2_effect(&s, 20000.0) - 1.08).abs() < 1e-12);
    }
}
