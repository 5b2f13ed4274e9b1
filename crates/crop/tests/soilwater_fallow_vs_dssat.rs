//! Bare-soil period (DOY 115 to emergence) vs DSSAT 4.8 daily output, 1999 and 1983.
mod soilwater_support;

use cropcrl_crop::evapotranspiration::Canopy;
use cropcrl_crop::MAX_LAYERS;
use soilwater_support::*;

struct Fallow {
    /// RMSE of sw per layer, cm3/cm3.
    rmse: [f64; 11],
    days: usize,
    drainage_ours_mm: f64,
    drainage_dssat_mm: f64,
    runoff_ours_mm: f64,
    runoff_dssat_mm: f64,
    total_rmse_mm: f64,
}

/// Run DOY 115..=`last_doy` with no crop and compare to the daily CSV.
fn run_fallow(wth: &str, csv: &str, last_doy: u16) -> Fallow {
    let layers = layers();
    let surface = surface();
    let weather = read_wth(wth);
    let rows = read_daily(csv);
    let mut water = initial_soil_water(&layers);
    let rlv = [0.0; MAX_LAYERS];
    let mut sq = [0.0; 11];
    let mut sq_total = 0.0;
    let mut days = 0;
    let mut last = (0.0, 0.0, 0.0, 0.0);
    for day in weather
        .iter()
        .filter(|d| d.date.doy >= 115 && d.date.doy <= last_doy)
    {
        let water_in = water.snowfall(day.tmax_c, day.rain_mm);
        water.infiltrate_and_drain(&layers, &surface, water_in, 0.0);
        water.evapotranspire(&layers, &surface, day, &Canopy::bare(), &rlv);
        let row = rows
            .iter()
            .find(|r| r["doy"] == day.date.doy.to_string())
            .expect("reference row");
        assert_eq!(
            num(row, "rain_mm"),
            day.rain_mm,
            "weather of DOY {}",
            day.date.doy
        );
        for (l, s) in sq.iter_mut().enumerate() {
            let d = water.sw[l] - num(row, &format!("sw{}", l + 1));
            *s += d * d;
        }
        let dt = water.total_mm(&layers) - num(row, "sw_total_mm");
        sq_total += dt * dt;
        days += 1;
        last = (
            water.drainage_cum_mm,
            num(row, "drainage_cum_mm"),
            water.runoff_cum_mm,
            num(row, "runoff_cum_mm"),
        );
    }
    let n = days as f64;
    Fallow {
        rmse: sq.map(|s| (s / n).sqrt()),
        days,
        drainage_ours_mm: last.0,
        drainage_dssat_mm: last.1,
        runoff_ours_mm: last.2,
        runoff_dssat_mm: last.3,
        total_rmse_mm: (sq_total / n).sqrt(),
    }
}

fn report(name: &str, f: &Fallow) {
    eprintln!(
        "{name}: {} days; sw RMSE per layer {:?}; profile water RMSE {:.2} mm; \
         drainage {:.1} vs DSSAT {:.1} mm; runoff {:.1} vs DSSAT {:.1} mm",
        f.days,
        f.rmse.map(|v| (v * 10000.0).round() / 10000.0),
        f.total_rmse_mm,
        f.drainage_ours_mm,
        f.drainage_dssat_mm,
        f.runoff_ours_mm,
        f.runoff_dssat_mm
    );
}

/// Measured (see the report in the test output): sw RMSE about 0.0003 cm3/cm3 in every layer,
/// i.e. DSSAT's 3-decimal print rounding; the limits leave room for single-precision drift.
fn check(f: &Fallow) {
    for l in 0..11 {
        assert!(f.rmse[l] < 0.002, "layer {} RMSE {}", l + 1, f.rmse[l]);
    }
    assert!(f.total_rmse_mm < 1.0, "profile RMSE {}", f.total_rmse_mm);
    assert!(
        (f.drainage_ours_mm - f.drainage_dssat_mm).abs() < 1.0,
        "drainage {} vs {}",
        f.drainage_ours_mm,
        f.drainage_dssat_mm
    );
    assert!(
        (f.runoff_ours_mm - f.runoff_dssat_mm).abs() < 1.0,
        "runoff {} vs {}",
        f.runoff_ours_mm,
        f.runoff_dssat_mm
    );
}

#[test]
fn fallow_1999_matches_dssat() {
    // Emergence in 1999 is on DOY 153 (LAI 0 until then).
    let f = run_fallow("IUAF9901.WTH", "daily_1999_pop7.5_N000_at_plant.csv", 152);
    report("1999", &f);
    check(&f);
}

#[test]
fn fallow_1983_matches_dssat() {
    let f = run_fallow("IUAF8301.WTH", "daily_1983_pop7.5_N000_at_plant.csv", 150);
    report("1983", &f);
    check(&f);
}
