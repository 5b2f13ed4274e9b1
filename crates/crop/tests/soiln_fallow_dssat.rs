//! Soil N before the crop takes up N, against DSSAT 4.8 daily output (Ames, ISUV950008):
//! mineralization during the fallow from DOY 115, and for 150 kg N/ha of anhydrous ammonia at
//! planting (DOY 147, 20 cm) the NH4 pulse and its nitrification. Drivers: DSSAT's own daily
//! soil water (sw1..sw11), and a DSSAT-STEMP-like soil temperature from the day's weather.

mod soiln_common;

use cropcrl_crop::soil_nitrogen::SoilNitrogen;
use soiln_common::*;

struct Comparison {
    no3: Vec<(f64, f64)>,
    nh4: Vec<(f64, f64)>,
    last_doy: u16,
}

/// Run from the initial state to the last day before the crop's first N uptake.
fn run(file: &str, tav_c: f64, amp_c: f64) -> Comparison {
    let layers = reference_layers();
    let rows = read_reference(file);
    let mut soil_n = SoilNitrogen::new(&layers, &initial_layers(), 200.0);
    assert!(
        (soil_n.no3_total_kg_ha() - rows[0].no3_kg_ha).abs() < 0.06,
        "initial NO3 {}",
        soil_n.no3_total_kg_ha()
    );
    let mut temp = SimpleSoilTemperature::new(tav_c, amp_c);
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
        soil_n.daily(&layers, &before.sw, &day.sw, &temp.st_c, &fluxes, &up);
        temp.update(&layers, day, &day.sw, 0.09);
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
    // Measured: RMSE NO3 0.10, NH4 0.05 kg/ha over 47 days (NO3 2.5 -> 11.6 kg/ha).
    assert!(r3 < 0.3 && r4 < 0.2, "RMSE NO3 {r3}, NH4 {r4}");
}

#[test]
fn fallow_mineralization_1983_matches_dssat() {
    let c = run("daily_1983_pop7.5_N000_at_plant.csv", 9.1, 15.5);
    let (r3, r4) = report("1983 N000", &c);
    assert!(c.no3.len() > 40);
    assert!(r3 < 0.3 && r4 < 0.2, "RMSE NO3 {r3}, NH4 {r4}");
}

#[test]
fn ammonium_pulse_and_nitrification_1999_matches_dssat() {
    let c = run("daily_1999_pop7.5_N150_at_plant.csv", 9.1, 15.5);
    let (r3, r4) = report("1999 N150", &c);
    // Measured: RMSE NO3 0.57, NH4 0.49 kg/ha (NH4 151.7 -> 7.7 kg/ha in 14 days).
    assert!(r3 < 1.5 && r4 < 1.5, "RMSE NO3 {r3}, NH4 {r4}");
}

#[test]
fn ammonium_pulse_and_nitrification_1983_matches_dssat() {
    let c = run("daily_1983_pop7.5_N150_at_plant.csv", 9.1, 15.5);
    let (r3, r4) = report("1983 N150", &c);
    // Measured: RMSE NO3 0.60, NH4 0.52 kg/ha.
    assert!(r3 < 1.5 && r4 < 1.5, "RMSE NO3 {r3}, NH4 {r4}");
}
