//! Extraterrestrial radiation, the physical bound for generated solar radiation
//! (FAO-56, Allen et al. 1998, eqs. 21-25).

/// Daily extraterrestrial radiation Ra (MJ/m2/day) at latitude `lat_deg` on day `doy`.
pub fn extraterrestrial_mj_m2(lat_deg: f64, doy: u16) -> f64 {
    use std::f64::consts::PI;
    const SOLAR_CONSTANT_MJ_M2_MIN: f64 = 0.0820;
    let j = doy as f64;
    let phi = lat_deg.to_radians();
    let dr = 1.0 + 0.033 * (2.0 * PI * j / 365.0).cos(); // inverse relative Earth-Sun distance
    let decl = 0.409 * (2.0 * PI * j / 365.0 - 1.39).sin();
    let ws = (-phi.tan() * decl.tan()).clamp(-1.0, 1.0).acos(); // sunset hour angle
    let ra = 24.0 * 60.0 / PI
        * SOLAR_CONSTANT_MJ_M2_MIN
        * dr
        * (ws * phi.sin() * decl.sin() + phi.cos() * decl.cos() * ws.sin());
    ra.max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_fao56_example_8() {
        // FAO-56 Example 8: 20 °S, 3 September (day 246): Ra = 32.2 MJ/m2/day.
        let ra = extraterrestrial_mj_m2(-20.0, 246);
        assert!((ra - 32.2).abs() < 0.1, "{ra}");
        // Polar night: no radiation at all.
        assert_eq!(extraterrestrial_mj_m2(80.0, 355), 0.0);
    }
}
