//! Scenarios on a daily series and on the generator, and common random numbers across them.

mod wgen_support;

use cropcrl_weather::scenario::Scenario;
use cropcrl_weather::wgen::generate;
use cropcrl_weather::Site;
use wgen_support::{month_stats, synthetic_params};

#[test]
fn series_scenario_shifts_temperature_and_scales_rain_daily() {
    let base = generate(&synthetic_params(), &Site::ames(), 1999, 1, 11);
    let mut s = base.clone();
    let sc: Scenario = "t+2,p-35".parse().unwrap();
    sc.apply_to_series(&mut s).unwrap();
    for (b, x) in base.days().iter().zip(s.days()) {
        assert_eq!(x.date, b.date);
        assert!((x.tmax_c - b.tmax_c - 2.0).abs() < 1e-12);
        assert!((x.tmin_c - b.tmin_c - 2.0).abs() < 1e-12);
        assert!((x.rain_mm - 0.65 * b.rain_mm).abs() < 1e-12);
        assert_eq!(x.srad_mj_m2, b.srad_mj_m2);
    }
    assert!((s.site.tav_c.unwrap() - base.site.tav_c.unwrap() - 2.0).abs() < 1e-12);
}

#[test]
fn applying_two_scenarios_equals_applying_their_composition() {
    let base = generate(&synthetic_params(), &Site::ames(), 1999, 1, 12);
    let (a, b): (Scenario, Scenario) = ("t+1,p-20".parse().unwrap(), "t+2,p-50".parse().unwrap());
    let mut twice = base.clone();
    a.apply_to_series(&mut twice).unwrap();
    b.apply_to_series(&mut twice).unwrap();
    let mut once = base.clone();
    a.then(&b).apply_to_series(&mut once).unwrap();
    for (x, y) in twice.days().iter().zip(once.days()) {
        assert!((x.tmax_c - y.tmax_c).abs() < 1e-9 && (x.rain_mm - y.rain_mm).abs() < 1e-9);
    }
}

#[test]
fn same_seed_gives_paired_seasons_under_every_scenario() {
    // Common random numbers: a generator scenario must consume the random streams exactly as
    // the baseline does, so the same days are wet and the residuals are the same.
    let p = synthetic_params();
    let base = generate(&p, &Site::ames(), 1999, 5, 99);
    for text in ["t+2", "p-50", "t+3,p-80", "t-1,p+20"] {
        let sc: Scenario = text.parse().unwrap();
        let gen = generate(&sc.apply_to_params(&p), &Site::ames(), 1999, 5, 99);
        let m = sc.rain_multiplier();
        for (b, g) in base.days().iter().zip(gen.days()) {
            assert_eq!(
                b.rain_mm > 0.0,
                g.rain_mm > 0.0,
                "{text}: wet days differ on {}",
                b.date
            );
            // rain is scaled (wet days are floored at the 0.1 mm threshold, before and after)
            let expected = (b.rain_mm * m).max(if b.rain_mm > 0.0 {
                p.wet_threshold_mm
            } else {
                0.0
            });
            let floored = b.rain_mm <= p.wet_threshold_mm || g.rain_mm <= p.wet_threshold_mm;
            assert!(
                floored || (g.rain_mm - expected).abs() < 1e-9,
                "{text} {}: {} vs {}",
                b.date,
                g.rain_mm,
                expected
            );
            // temperatures move by exactly dT (same residuals); Srad is the same value
            let (bt, gt) = ((b.tmax_c, b.tmin_c), (g.tmax_c, g.tmin_c));
            assert!(
                (gt.0 - bt.0 - sc.dtemp_c).abs() < 1e-9,
                "{text} {}: Tmax {} vs {}",
                b.date,
                gt.0,
                bt.0
            );
            assert!((gt.1 - bt.1 - sc.dtemp_c).abs() < 1e-9, "{text} {}", b.date);
            assert_eq!(g.srad_mj_m2, b.srad_mj_m2);
        }
    }
}

#[test]
fn generator_scenario_moves_monthly_statistics() {
    let p = synthetic_params();
    let years = 300;
    let base = month_stats(&[generate(&p, &Site::ames(), 2001, years, 3)], 0.1);
    let hot = Scenario {
        dtemp_c: 2.0,
        rain_change_pct: 0.0,
    };
    let dry = Scenario {
        dtemp_c: 0.0,
        rain_change_pct: -50.0,
    };
    let hot_s = month_stats(
        &[generate(
            &hot.apply_to_params(&p),
            &Site::ames(),
            2001,
            years,
            3,
        )],
        0.1,
    );
    let dry_s = month_stats(
        &[generate(
            &dry.apply_to_params(&p),
            &Site::ames(),
            2001,
            years,
            3,
        )],
        0.1,
    );
    for m in 0..12 {
        let dt = hot_s.tmax_mean_c[m] - base.tmax_mean_c[m];
        assert!((dt - 2.0).abs() < 0.05, "month {}: Tmax moved {dt}", m + 1);
        let dtn = hot_s.tmin_mean_c[m] - base.tmin_mean_c[m];
        assert!(
            (dtn - 2.0).abs() < 0.05,
            "month {}: Tmin moved {dtn}",
            m + 1
        );
        let ratio = dry_s.rain_total_mm[m] / base.rain_total_mm[m];
        assert!(
            (ratio - 0.5).abs() < 0.02,
            "month {}: rain ratio {ratio}",
            m + 1
        );
        assert_eq!(
            dry_s.wet_fraction[m], base.wet_fraction[m],
            "occurrence is unchanged"
        );
    }
}
