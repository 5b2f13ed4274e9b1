//! Whole season with DSSAT's own canopy: the water balance driven by the daily LAI of the DSSAT
//! reference run (yesterday's value, as SPAM uses it) and roots down to DSSAT's rooting depth.
//! In 1999 DSSAT reports no water stress, so transpiration equals its potential and the
//! profile water tests EO, its partition (KEP, CO2 ratio) and the evaporation under a canopy.
mod soilwater_support;

use cropcrl_crop::evapotranspiration::Canopy;
use cropcrl_crop::MAX_LAYERS;
use soilwater_support::*;

struct Season {
    total_rmse_mm: f64,
    max_total_error_mm: f64,
    et_ours_mm: f64,
    et_dssat_mm: f64,
    drain_ours_mm: f64,
    drain_dssat_mm: f64,
    runoff_ours_mm: f64,
    runoff_dssat_mm: f64,
    days: usize,
}

fn season(wth: &str, csv: &str, co2_ppm: f64) -> Season {
    let layers = layers();
    let surface = surface();
    let weather = read_wth(wth);
    let rows = read_daily(csv);
    let mut water = initial_soil_water(&layers);
    let start_mm = water.total_mm(&layers);
    let mut lai_yesterday = 0.0;
    let mut depth_yesterday_cm = 0.0;
    let (mut sq, mut max_err, mut days) = (0.0, 0.0_f64, 0);
    let mut et_mm = 0.0;
    let mut last = rows[0].clone();
    for row in rows.iter().skip(1) {
        let doy: u16 = row["doy"].parse().unwrap();
        let day = weather
            .iter()
            .find(|d| d.date.doy == doy)
            .expect("weather day");
        let canopy = Canopy::new(lai_yesterday, 0.85, co2_ppm);
        let rlv = if depth_yesterday_cm > 0.0 {
            synthetic_rlv(&layers, 3.0, depth_yesterday_cm)
        } else {
            [0.0; MAX_LAYERS]
        };
        let w = water.snowfall(day.tmax_c, day.rain_mm);
        water.infiltrate_and_drain(&layers, &surface, w, canopy.lai);
        let et = water.evapotranspire(&layers, &surface, day, &canopy, &rlv);
        et_mm += et.es_mm + et.ep_mm;
        let err = water.total_mm(&layers) - num(row, "sw_total_mm");
        sq += err * err;
        max_err = max_err.max(err.abs());
        days += 1;
        lai_yesterday = num(row, "lai");
        depth_yesterday_cm = num(row, "root_depth_m") * 100.0;
        last = row.clone();
    }
    // DSSAT's season ET from its own balance: rain - runoff - drainage - change in storage.
    let rain: f64 = rows.iter().skip(1).map(|r| num(r, "rain_mm")).sum();
    let et_dssat = rain
        - num(&last, "runoff_cum_mm")
        - num(&last, "drainage_cum_mm")
        - (num(&last, "sw_total_mm") - start_mm);
    Season {
        total_rmse_mm: (sq / days as f64).sqrt(),
        max_total_error_mm: max_err,
        et_ours_mm: et_mm,
        et_dssat_mm: et_dssat,
        drain_ours_mm: water.drainage_cum_mm,
        drain_dssat_mm: num(&last, "drainage_cum_mm"),
        runoff_ours_mm: water.runoff_cum_mm,
        runoff_dssat_mm: num(&last, "runoff_cum_mm"),
        days,
    }
}

fn report(name: &str, s: &Season) {
    eprintln!(
        "{name}: {} days; profile water RMSE {:.1} mm (max {:.1}); ET {:.0} vs DSSAT {:.0} mm; \
         drainage {:.1} vs {:.1}; runoff {:.1} vs {:.1}",
        s.days,
        s.total_rmse_mm,
        s.max_total_error_mm,
        s.et_ours_mm,
        s.et_dssat_mm,
        s.drain_ours_mm,
        s.drain_dssat_mm,
        s.runoff_ours_mm,
        s.runoff_dssat_mm
    );
}

#[test]
fn season_1999_with_dssat_canopy() {
    let s = season("IUAF9901.WTH", "daily_1999_pop7.5_N150_at_plant.csv", 368.0);
    report("1999 N150", &s);
    // Measured: RMSE 0.5 mm (max 1.7 mm), ET 628 vs 630 mm, drainage 46.5 vs 46, runoff 181.1 vs 181.
    assert!(s.total_rmse_mm < 2.0, "{}", s.total_rmse_mm);
    assert!((s.et_ours_mm - s.et_dssat_mm).abs() < 0.02 * s.et_dssat_mm);
    assert!((s.drain_ours_mm - s.drain_dssat_mm).abs() < 2.0);
    assert!((s.runoff_ours_mm - s.runoff_dssat_mm).abs() < 2.0);
}

#[test]
fn season_1983_with_dssat_canopy() {
    let s = season("IUAF8301.WTH", "daily_1983_pop7.5_N150_at_plant.csv", 343.0);
    report("1983 N150", &s);
    // A dry summer: uptake is limited, so our synthetic root profile matters (DSSAT's RLV is
    // not in the reference). Measured: RMSE 4.8 mm (max 9.9 mm), ET 602 vs 612 mm.
    assert!(s.total_rmse_mm < 8.0, "{}", s.total_rmse_mm);
    assert!((s.et_ours_mm - s.et_dssat_mm).abs() < 0.04 * s.et_dssat_mm);
    assert!((s.drain_ours_mm - s.drain_dssat_mm).abs() < 4.0);
    assert!((s.runoff_ours_mm - s.runoff_dssat_mm).abs() < 4.0);
}
