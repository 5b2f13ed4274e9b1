//! Soil temperature (DSSAT STEMP) behaviour over a real season.
mod soilwater_support;

use cropcrl_crop::soil_temperature::SoilTemperature;
use soilwater_support::*;

#[test]
fn soil_temperature_is_damped_with_depth() {
    let layers = layers();
    let surface = surface();
    let weather = read_wth("IUAF9901.WTH");
    let water = initial_soil_water(&layers);
    let mut st = SoilTemperature::new(&layers, 9.1, 15.5, 42.02, 115);
    let (mut top, mut deep) = (Vec::new(), Vec::new());
    for day in weather
        .iter()
        .filter(|d| d.date.doy >= 115 && d.date.doy <= 250)
    {
        let albedo = surface.albedo;
        st.update(&layers, &water.sw, day, albedo, 9.1, 15.5, 42.02);
        top.push(st.st_c[0]);
        deep.push(st.st_c[10]);
        assert!(st.st_c[0] > -5.0 && st.st_c[0] < 40.0, "{:?}", st.st_c);
    }
    let spread = |v: &[f64]| {
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
    };
    // Day-to-day variation shrinks with depth (the 5-day anomaly is damped by
    // exp(-z/DD), DD about 3.3 m here, so by about a third at 1.4 m); summer warms the top first.
    let day_to_day = |v: &[f64]| spread(&v.windows(2).map(|w| w[1] - w[0]).collect::<Vec<_>>());
    let ratio = day_to_day(&top) / day_to_day(&deep);
    assert!(
        ratio > 1.3 && ratio < 2.0,
        "top/deep day-to-day spread {ratio}"
    );
    assert!(
        top[60] > deep[60],
        "DOY 175: top {} deep {}",
        top[60],
        deep[60]
    );
}

#[test]
fn missing_tav_amp_use_dssat_defaults() {
    let layers = layers();
    let water = initial_soil_water(&layers);
    let weather = read_wth("IUAF9901.WTH");
    let day = weather.iter().find(|d| d.date.doy == 115).unwrap();
    let mut missing = SoilTemperature::new(&layers, -99.0, -99.0, 42.0, 115);
    let mut given = SoilTemperature::new(&layers, 20.0, 5.0, 42.0, 115);
    missing.update(&layers, &water.sw, day, 0.09, -99.0, -99.0, 42.0);
    given.update(&layers, &water.sw, day, 0.09, 20.0, 5.0, 42.0);
    assert_eq!(missing, given);
    let mut other = SoilTemperature::new(&layers, 9.1, 15.5, 42.0, 115);
    other.update(&layers, &water.sw, day, 0.09, 9.1, 15.5, 42.0);
    assert!((other.st_c[10] - given.st_c[10]).abs() > 1.0);
}

#[test]
fn hourly_mean_air_temperature_follows_parton_logan() {
    use cropcrl_crop::soil_temperature::{day_length_h, hourly_mean_air_temperature_c};
    // Equinox-like day at the equator: 12 h day.
    let (dayl, up, down) = day_length_h(80, 0.0);
    assert!((dayl - 12.0).abs() < 1e-9 && (up - 6.0).abs() < 1e-9 && (down - 18.0).abs() < 1e-9);
    // Ames mid-summer: about 15 h of daylight.
    let (dayl, _, _) = day_length_h(172, 42.0);
    assert!(dayl > 14.5 && dayl < 15.5, "{dayl}");
    // Constant temperature stays constant; otherwise the mean lies between TMIN and TMAX.
    assert!((hourly_mean_air_temperature_c(15.0, 15.0, 172, 42.0) - 15.0).abs() < 1e-9);
    let t = hourly_mean_air_temperature_c(30.0, 10.0, 172, 42.0);
    assert!(t > 10.0 && t < 30.0);
    let winter = hourly_mean_air_temperature_c(30.0, 10.0, 355, 42.0);
    assert!(
        t > winter,
        "long days are warmer on average: {t} vs {winter}"
    );
}
