//! Every WGEN parameter is range-checked, the error naming the field.

use cropcrl_weather::wgen::{ParamsError, WgenParams};

/// The Ames TOML with the first `key = ...` line after `[[months]]` number `month` (1-based,
/// or 0 for the top of the file) set to `value`.
fn ames_with(month: usize, key: &str, value: &str) -> String {
    let text = WgenParams::ames().to_toml();
    let mut seen = 0;
    let mut done = false;
    let lines: Vec<String> = text
        .lines()
        .map(|l| {
            if l.trim() == "[[months]]" {
                seen += 1;
            }
            if !done && seen == month && l.starts_with(&format!("{key} =")) {
                done = true;
                format!("{key} = {value}")
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(done, "no {key} in month {month}");
    lines.join("\n")
}

fn field_of(text: &str) -> (String, String) {
    match WgenParams::from_toml(text) {
        Err(ParamsError::Invalid { field, message }) => (field, message),
        other => panic!("expected a range error, got {other:?}"),
    }
}

#[test]
fn out_of_range_parameters_are_refused_naming_the_field() {
    let cases = [
        (4, "gamma_scale_mm", "1e300", "months[3].gamma_scale_mm"),
        (1, "gamma_scale_mm", "400.0", "months[0].gamma_scale_mm"),
        (2, "gamma_shape", "25.0", "months[1].gamma_shape"),
        (2, "gamma_shape", "-1.0", "months[1].gamma_shape"),
        (6, "p_wet_after_dry", "1.5", "months[5].p_wet_after_dry"),
        (0, "wet_threshold_mm", "1e9", "wet_threshold_mm"),
        (0, "srad_max_fraction", "1e300", "srad_max_fraction"),
        (0, "srad_min_fraction", "-0.1", "srad_min_fraction"),
    ];
    for (month, key, value, field) in cases {
        let (f, message) = field_of(&ames_with(month, key, value));
        assert_eq!(f, field, "{key} = {value}: {message}");
    }
    // a huge value is written as a person writes it, not as its 301 digits
    let (_, message) = field_of(&ames_with(4, "gamma_scale_mm", "1e300"));
    assert_eq!(message, "1e300 must be a positive number of at most 1000");
    // 400 mm scale x Ames's shape passes the scale bound but not the wet-day mean
    let (_, message) = field_of(&ames_with(1, "gamma_scale_mm", "400.0"));
    assert!(message.contains("mean wet-day rain"), "{message}");
}

#[test]
fn curves_and_correlations_outside_their_ranges_are_refused() {
    let mut p = WgenParams::ames();
    p.tmax_c.mean_dry.coefficients[0] = 150.0;
    let e = p.validate().unwrap_err().to_string();
    assert!(
        e.contains("tmax_c.mean_dry") && e.contains("outside -90..=70"),
        "{e}"
    );

    let mut p = WgenParams::ames();
    p.srad_mj_m2.mean_wet.coefficients[0] = -20.0;
    let e = p.validate().unwrap_err().to_string();
    assert!(e.contains("srad_mj_m2.mean_wet"), "{e}");

    let mut p = WgenParams::ames();
    p.tmin_c.sd_dry.coefficients[0] = 1e6;
    let e = p.validate().unwrap_err().to_string();
    assert!(
        e.contains("tmin_c.sd_dry") && e.contains("at most 30"),
        "{e}"
    );

    let mut p = WgenParams::ames();
    p.residuals.lag1[0][1] = 3.0;
    let e = p.validate().unwrap_err().to_string();
    assert!(
        e.contains("residuals.lag1") && e.contains("correlation"),
        "{e}"
    );

    let mut p = WgenParams::ames();
    let mut site = cropcrl_weather::Site::ames();
    site.lat_deg = 142.0;
    p.site = Some(site);
    let e = p.validate().unwrap_err().to_string();
    assert!(e.contains("site.lat_deg"), "{e}");
}

#[test]
fn the_embedded_parameters_and_their_climate_scenarios_pass() {
    let p = WgenParams::ames();
    p.validate().unwrap();
    // the most extreme scenarios accepted still give parameters in range
    for text in ["t+20,p+300", "t-20,p-99"] {
        let s: cropcrl_weather::scenario::Scenario = text.parse().unwrap();
        s.apply_to_params(&p)
            .validate()
            .unwrap_or_else(|e| panic!("{text}: {e}"));
    }
}
