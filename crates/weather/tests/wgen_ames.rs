//! The embedded Ames WGEN table: reproduced by our fit from the shared DSSAT files, and 500
//! generated years compared with the observed years it was fitted to.

mod wgen_support;

use cropcrl_weather::monthly::{monthly_stats, MonthStats};
use cropcrl_weather::scenario::Scenario;
use cropcrl_weather::wgen::{fit, generate, WgenParams};
use cropcrl_weather::wth::{read_file, ReadOptions};
use cropcrl_weather::{Site, WeatherSeries};
use std::path::PathBuf;
use wgen_support::{month_stats, tmax_lag1_autocorrelation, tmax_tmin_correlation};

const WEATHER_DIR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/dssat/Weather"
);
/// The files the header of `ames.toml` lists as used (whole years of station IUAF).
const USED: [&str; 11] = [
    "IUAF8001", "IUAF8101", "IUAF8201", "IUAF8301", "IUAF8401", "IUAF8501", "IUAF8601", "IUAF8701",
    "IUAF8801", "IUAF8901", "IUAF9901",
];

/// The observed years, read as `weather fit --fill-missing` reads them; `None` without the data.
fn observed() -> Option<Vec<WeatherSeries>> {
    let dir = PathBuf::from(WEATHER_DIR);
    if !dir.is_dir() {
        eprintln!(
            "shared DSSAT weather not found at {}: comparison skipped",
            dir.display()
        );
        return None;
    }
    Some(
        USED.iter()
            .map(|name| read_file(&dir.join(format!("{name}.WTH")), &ReadOptions::fill()).unwrap())
            .collect(),
    )
}

#[test]
fn embedded_table_is_valid_and_names_its_years() {
    let p = WgenParams::ames();
    p.validate().unwrap();
    assert_eq!(
        p.years_fitted,
        vec![1980, 1981, 1982, 1983, 1984, 1985, 1986, 1987, 1988, 1989, 1999]
    );
    let text = include_str!("../src/wgen/ames.toml");
    assert!(
        text.starts_with("# WGEN parameters"),
        "the table must say how it was made"
    );
    assert!(text.contains("# Command: cropcrl weather fit"));
}

#[test]
fn embedded_table_is_exactly_what_our_fit_gives() {
    let Some(obs) = observed() else { return };
    let refit = fit(&obs).unwrap();
    let ames = WgenParams::ames();
    // the CLI adds the file names to the description; everything else must be identical
    assert!(
        ames.description.starts_with(&refit.description),
        "{}",
        ames.description
    );
    let mut refit = refit;
    refit.description = ames.description.clone();
    assert_eq!(refit, ames);
}

fn get(v: Option<f64>) -> f64 {
    v.expect("every month has data")
}

#[test]
fn five_hundred_generated_years_match_the_observed_climate() {
    let Some(obs) = observed() else { return };
    let p = WgenParams::ames();
    let gen = [generate(&p, &Site::ames(), 2001, 500, 20260)];
    let (o, g): ([MonthStats; 12], [MonthStats; 12]) = (monthly_stats(&obs), monthly_stats(&gen));
    let mut report = String::from(
        "| month | Tmax obs | Tmax gen | Tmin obs | Tmin gen | Srad obs | Srad gen | rain obs mm | rain gen mm | wet frac obs | wet frac gen |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let mut failures = Vec::new();
    for m in 0..12 {
        let (ot, gt) = (get(o[m].tmax_mean_c), get(g[m].tmax_mean_c));
        let (on, gn) = (get(o[m].tmin_mean_c), get(g[m].tmin_mean_c));
        let (os, gs) = (get(o[m].srad_mean_mj_m2), get(g[m].srad_mean_mj_m2));
        let (or, gr) = (get(o[m].rain_total_mm), get(g[m].rain_total_mm));
        let (ow, gw) = (get(o[m].wet_day_fraction), get(g[m].wet_day_fraction));
        report += &format!(
            "| {} | {ot:.2} | {gt:.2} | {on:.2} | {gn:.2} | {os:.2} | {gs:.2} | {or:.1} | {gr:.1} | {ow:.3} | {gw:.3} |\n",
            m + 1
        );
        if (ot - gt).abs() > 0.5 {
            failures.push(format!("month {}: Tmax {ot:.2} vs {gt:.2}", m + 1));
        }
        if (on - gn).abs() > 0.5 {
            failures.push(format!("month {}: Tmin {on:.2} vs {gn:.2}", m + 1));
        }
        if (or - gr).abs() > 0.10 * or {
            failures.push(format!("month {}: rain {or:.1} vs {gr:.1} mm", m + 1));
        }
        if (ow - gw).abs() > 0.03 {
            failures.push(format!(
                "month {}: wet-day fraction {ow:.3} vs {gw:.3}",
                m + 1
            ));
        }
    }
    let (os, gs) = (month_stats(&obs, 0.1), month_stats(&gen, 0.1));
    let (oa, ga) = (
        tmax_lag1_autocorrelation(&obs, &os),
        tmax_lag1_autocorrelation(&gen, &gs),
    );
    let (oc, gc) = (
        tmax_tmin_correlation(&obs, &os),
        tmax_tmin_correlation(&gen, &gs),
    );
    report += &format!(
        "\nTmax lag-1 autocorrelation (anomalies from monthly means): obs {oa:.3}, gen {ga:.3}\n"
    );
    report += &format!("Tmax-Tmin same-day correlation (anomalies): obs {oc:.3}, gen {gc:.3}\n");
    eprintln!("{report}");
    if (oa - ga).abs() > 0.1 {
        failures.push(format!("Tmax lag-1 autocorrelation {oa:.3} vs {ga:.3}"));
    }
    if oc.signum() != gc.signum() {
        failures.push(format!("Tmax-Tmin correlation sign {oc:.3} vs {gc:.3}"));
    }
    assert!(failures.is_empty(), "{}\n{report}", failures.join("\n"));
}

#[test]
fn ames_scenarios_move_monthly_statistics() {
    let p = WgenParams::ames();
    let years = 200;
    let base = monthly_stats(&[generate(&p, &Site::ames(), 2001, years, 8)]);
    let hot: Scenario = "t+2".parse().unwrap();
    let dry: Scenario = "p-50".parse().unwrap();
    let hot_s = monthly_stats(&[generate(
        &hot.apply_to_params(&p),
        &Site::ames(),
        2001,
        years,
        8,
    )]);
    let dry_s = monthly_stats(&[generate(
        &dry.apply_to_params(&p),
        &Site::ames(),
        2001,
        years,
        8,
    )]);
    for m in 0..12 {
        let dt = get(hot_s[m].tmax_mean_c) - get(base[m].tmax_mean_c);
        assert!((dt - 2.0).abs() < 0.05, "month {}: Tmax +{dt}", m + 1);
        let ratio = get(dry_s[m].rain_total_mm) / get(base[m].rain_total_mm);
        assert!((ratio - 0.5).abs() < 0.02, "month {}: rain x{ratio}", m + 1);
    }
}
