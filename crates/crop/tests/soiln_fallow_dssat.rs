//! Soil N before the crop takes up N, against DSSAT 4.8 daily output (Ames, ISUV950008):
//! mineralization during the fallow from DOY 115, and for 150 kg N/ha of anhydrous ammonia at
//! planting (DOY 147, 20 cm) the NH4 pulse and its nitrification. Drivers: DSSAT's own daily
//! soil water (sw1..sw11), and a DSSAT-STEMP-like soil temperature from the day's weather.

mod soiln_common;

use cropcrl_crop::soil_nitrogen::SoilNitrogen;
use cropcrl_crop::soil_temperature::SoilTemperature;
use cropcrl_weather::{DailyWeather, Date};
use soiln_common::*;

struct Comparison {
    no3: Vec<(f64, f64)>,
    nh4: Vec<(f64, f64)>,
    last_doy: u16,
}

/// Run from the initial state to the last day before the crop's first N uptake.
/// Soil temperature driver of a run.
#[derive(Clone, Copy, PartialEq)]
enum Temperature {
    /// DSSAT SOILT with the 5-day memory of hourly-mean air temperature (test driver).
    AirMean,
    /// The crate's `SoilTemperature` (soil-water component).
    Crate,
}

fn run(file: &str, tav_c: f64, amp_c: f64) -> Comparison {
    run_with(file, tav_c, amp_c, Temperature::AirMean)
}

fn run_with(file: &str, tav_c: f64, amp_c: f64, source: Temperature) -> Comparison {
    let layers = reference_layers();
    let rows = read_reference(file);
    let mut soil_n = SoilNitrogen::new(&layers, &initial_layers(), 200.0);
    assert!(
        (soil_n.no3_total_kg_ha() - rows[0].no3_kg_ha).abs() < 0.06,
        "initial NO3 {}",
        soil_n.no3_total_kg_ha()
    );
    let mut temp = SimpleSoilTemperature::new(tav_c, amp_c);
    let mut crate_temp = SoilTemperature::new(&layers, tav_c, amp_c, 42.02, 115);
    let mut year = 1999;
    if file.contains("1983") {
        year = 1983;
    }
    let mut out = Comparison {
        no3: Vec::new(),
        nh4: Vec::new(),
        last_doy: 0,
    };
    for i in 1..rows.len() {
        let (before, day) = (&rows[i - 1], &rows[i]);
        if day.uptake_cum_kg_ha > 0.0 {
            break;
        }
        // DSSAT's soil N uses the start-of-day water and yesterday's soil temperature.
        let fert = day.n_applied_cum_kg_ha - before.n_applied_cum_kg_ha;
        if fert > 0.0 {
            soil_n.apply_fertilizer(&layers, fert, "FE004", 20.0);
        }
        let (fluxes, up) = fluxes_from_reference(&layers, before, day);
        soil_n.daily(&layers, &before.sw, &temp.st_c, &fluxes, &up);
        match source {
            Temperature::AirMean => temp.update(&layers, day, &day.sw, 0.09),
            Temperature::Crate => {
                let weather = DailyWeather {
                    date: Date::new(year, day.doy).expect("day of year"),
                    srad_mj_m2: day.srad_mj_m2,
                    tmax_c: day.tmax_c,
                    tmin_c: day.tmin_c,
                    rain_mm: day.rain_mm,
                    dewp_c: None,
                    wind_km_d: None,
                    par_mol_m2: None,
                    rhum_pct: None,
                };
                crate_temp.update(&layers, &before.sw, &weather, 0.09, tav_c, amp_c, 42.02);
                temp.st_c = crate_temp.st_c;
            }
        }
        out.no3.push((soil_n.no3_total_kg_ha(), day.no3_kg_ha));
        out.nh4.push((soil_n.nh4_total_kg_ha(), day.nh4_kg_ha));
        out.last_doy = day.doy;
        if std::env::var("SOILN_VERBOSE").is_ok() {
            println!(
                "{} st1 {:.1} st4 {:.1} no3 {:.2} ref {:.1} nh4 {:.2} ref {:.1}",
                day.doy,
                temp.st_c[0],
                temp.st_c[3],
                soil_n.no3_total_kg_ha(),
                day.no3_kg_ha,
                soil_n.nh4_total_kg_ha(),
                day.nh4_kg_ha
            );
        }
    }
    out
}

fn report(name: &str, c: &Comparison) -> (f64, f64) {
    let (r3, r4) = (rmse(&c.no3), rmse(&c.nh4));
    println!(
        "{name}: {} days to DOY {}: RMSE NO3 {r3:.2} kg/ha, NH4 {r4:.2} kg/ha",
        c.no3.len(),
        c.last_doy
    );
    (r3, r4)
}

#[test]
fn fallow_mineralization_1999_matches_dssat() {
    let c = run("daily_1999_pop7.5_N000_at_plant.csv", 9.1, 15.5);
    let (r3, r4) = report("1999 N000", &c);
    assert!(c.no3.len() > 40);
    // Measured: RMSE NO3 0.05, NH4 0.04 kg/ha over 47 days (NO3 2.5 -> 11.6 kg/ha); DSSAT
    // prints one decimal, so 0.03 is the rounding floor.
    assert!(r3 < 0.12 && r4 < 0.1, "RMSE NO3 {r3}, NH4 {r4}");
}

#[test]
fn fallow_mineralization_1983_matches_dssat() {
    let c = run("daily_1983_pop7.5_N000_at_plant.csv", 9.1, 15.5);
    let (r3, r4) = report("1983 N000", &c);
    assert!(c.no3.len() > 40);
    // Measured: RMSE NO3 0.03, NH4 0.03 kg/ha.
    assert!(r3 < 0.12 && r4 < 0.1, "RMSE NO3 {r3}, NH4 {r4}");
}

#[test]
fn ammonium_pulse_and_nitrification_1999_matches_dssat() {
    let c = run("daily_1999_pop7.5_N150_at_plant.csv", 9.1, 15.5);
    let (r3, r4) = report("1999 N150", &c);
    // Measured: RMSE NO3 0.05, NH4 0.04 kg/ha (NH4 151.7 -> 7.7 kg/ha in 14 days).
    assert!(r3 < 0.2 && r4 < 0.2, "RMSE NO3 {r3}, NH4 {r4}");
}

#[test]
fn ammonium_pulse_and_nitrification_1983_matches_dssat() {
    let c = run("daily_1983_pop7.5_N150_at_plant.csv", 9.1, 15.5);
    let (r3, r4) = report("1983 N150", &c);
    // Measured: RMSE NO3 0.03, NH4 0.03 kg/ha.
    assert!(r3 < 0.2 && r4 < 0.2, "RMSE NO3 {r3}, NH4 {r4}");
}

/// The same runs driven by the crate's `SoilTemperature`. (With DSSAT's old radiation term in
/// the 5-day temperature memory, RMSE NO3 was 2.06 kg/ha (1999 N000) and 11.2 / 12.2 kg/ha
/// (1999 / 1983 N150): soil 5-7 °C too warm.)
#[test]
fn with_crate_soil_temperature() {
    for (file, limit) in [
        ("daily_1999_pop7.5_N000_at_plant.csv", 0.12),
        ("daily_1999_pop7.5_N150_at_plant.csv", 0.2),
        ("daily_1983_pop7.5_N150_at_plant.csv", 0.2),
    ] {
        let c = run_with(file, 9.1, 15.5, Temperature::Crate);
        let (r3, r4) = report(&format!("{file} (crate SoilTemperature)"), &c);
        assert!(r3 < limit && r4 < limit, "{file}: RMSE NO3 {r3}, NH4 {r4}");
    }
}
