//! Nitrification of ammonium to nitrate.
//!
//! DSSAT-CSM `SoilNi.for` (since 2002, after Gilmour 1984): a first-order rate on the layer's
//! ammonium at the start of the day, `NFAC = TFACTOR * WF2 * PHFACT` (the flood lag TLAG is 1
//! on upland soils), with
//! - temperature `TFACTOR = exp(-6572 / (ST + 273) + 21.4)`,
//! - water from the water-filled fraction of saturation `WFPL = SW / SAT`: above DUL
//!   `WF2 = 2.55 - 2.5 WFPL`, else `3.15 WFPL - 0.1` below `WFPL` 0.4 and 1 above,
//! - pH `PHFACT = min(1, 0.33 pH - 1.36)`,
//!   all limited to 0-1.

/// Fraction of the layer's ammonium nitrified in one day, 0-1.
pub fn nitrification_fraction(st_c: f64, sw: f64, dul: f64, sat: f64, ph: f64) -> f64 {
    let t_factor = (-6572.0 / (st_c + 273.0) + 21.4).exp();
    let wfpl = sw / sat;
    let w_factor = if sw > dul {
        -2.5 * wfpl + 2.55
    } else if wfpl > 0.4 {
        1.0
    } else {
        3.15 * wfpl - 0.1
    }
    .clamp(0.0, 1.0);
    let ph_factor = (0.33 * ph - 1.36).min(1.0);
    (t_factor * w_factor * ph_factor).clamp(0.0, 1.0)
}
