//! WGEN generation: determinism, seeds, physical bounds, and fit(generate(p)) recovering p.

mod wgen_support;

use cropcrl_weather::wgen::{
    fit, generate, try_generate, try_generate_at_climate_site, GenerateError, WgenClimate,
    WgenParams,
};
use cropcrl_weather::{Site, WeatherSeries};
use wgen_support::{month_stats, synthetic_params, M0, M1};

fn bits(s: &WeatherSeries) -> Vec<[u64; 4]> {
    s.days()
        .iter()
        .map(|d| {
            [
                d.srad_mj_m2.to_bits(),
                d.tmax_c.to_bits(),
                d.tmin_c.to_bits(),
                d.rain_mm.to_bits(),
            ]
        })
        .collect()
}

#[test]
fn same_seed_gives_bit_identical_series() {
    let p = synthetic_params();
    let a = generate(&p, &Site::ames(), 2001, 3, 42);
    let b = generate(&p, &Site::ames(), 2001, 3, 42);
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a, b);
}

#[test]
fn generating_at_the_climate_site_gives_the_same_series() {
    let params = WgenParams::ames();
    let site = Site::ames();
    let climate = params.climate_site(&site);
    let (tav, amp) = params.tav_amp_c();
    assert_eq!((climate.tav_c, climate.amp_c), (Some(tav), Some(amp)));
    for seed in [0, 7, 123_456] {
        let a = generate(&params, &site, 1999, 1, seed);
        let b = try_generate_at_climate_site(&params, &climate, 1999, 1, seed).unwrap();
        assert_eq!(a, b, "seed {seed}");
        assert_eq!(bits(&a), bits(&b));
    }
}

#[test]
fn different_seeds_give_different_weather() {
    let p = synthetic_params();
    let a = generate(&p, &Site::ames(), 2001, 1, 1);
    let b = generate(&p, &Site::ames(), 2001, 1, 2);
    let same_rain_days = a
        .days()
        .iter()
        .zip(b.days())
        .filter(|(x, y)| (x.rain_mm > 0.0) == (y.rain_mm > 0.0))
        .count();
    assert!(
        same_rain_days < 330,
        "{same_rain_days} of 365 days agree on wet/dry"
    );
    let differing_tmax = a
        .days()
        .iter()
        .zip(b.days())
        .filter(|(x, y)| x.tmax_c != y.tmax_c)
        .count();
    assert_eq!(differing_tmax, 365);
}

#[test]
fn covers_whole_years_including_leap_days() {
    let s = generate(&synthetic_params(), &Site::ames(), 1999, 2, 7);
    assert_eq!(s.days().len(), 365 + 366);
    assert_eq!(s.first_date().doy, 1);
    assert_eq!(s.last_date().year, 2000);
    assert_eq!(s.last_date().doy, 366);
}

#[test]
fn generated_values_are_physical() {
    let p = synthetic_params();
    let s = generate(&p, &Site::ames(), 2001, 50, 9);
    for d in s.days() {
        let ra = cropcrl_weather::wgen::solar::extraterrestrial_mj_m2(42.02, d.date.doy);
        assert!(d.tmin_c <= d.tmax_c, "{d:?}");
        assert!(
            d.srad_mj_m2 >= 0.03 * ra - 1e-9 && d.srad_mj_m2 <= 0.80 * ra + 1e-9,
            "{d:?}"
        );
        assert!(d.rain_mm == 0.0 || d.rain_mm >= p.wet_threshold_mm, "{d:?}");
    }
}

#[test]
fn bad_requests_are_errors_not_panics() {
    let mut p = synthetic_params();
    assert_eq!(
        try_generate(&p, &Site::ames(), 2001, 0, 1),
        Err(GenerateError::NoYears)
    );
    p.months[3].p_wet_after_dry = 1.5;
    let e = try_generate(&p, &Site::ames(), 2001, 1, 1).unwrap_err();
    assert!(e.to_string().contains("months[3].p_wet_after_dry"), "{e}");
}

#[test]
fn fit_of_generated_weather_recovers_the_parameters() {
    let truth = synthetic_params();
    let years = 150;
    let series = generate(&truth, &Site::ames(), 1901, years, 2024);
    let fitted = fit(std::slice::from_ref(&series)).unwrap();
    assert_eq!(fitted.years_fitted.len(), years as usize);
    for (t, f) in truth.months.iter().zip(&fitted.months) {
        assert!(
            (t.p_wet_after_wet - f.p_wet_after_wet).abs() < 0.05,
            "{t:?} vs {f:?}"
        );
        assert!(
            (t.p_wet_after_dry - f.p_wet_after_dry).abs() < 0.03,
            "{t:?} vs {f:?}"
        );
        let (tm, fm) = (t.mean_wet_day_mm(), f.mean_wet_day_mm());
        assert!(
            (tm - fm).abs() < 0.15 * tm,
            "mean wet-day rain {tm} vs {fm}"
        );
        // Generated wet days are floored at the 0.1 mm threshold, which removes the many tiny
        // amounts of a shape-0.75 gamma and so lifts the fitted (log-mean based) shape.
        assert!(f.gamma_shape > 0.7 && f.gamma_shape < 1.0, "{f:?}");
    }
    for doy in [15u16, 105, 196, 288] {
        for wet in [false, true] {
            let t = truth.tmax_c.mean(2001, doy, wet);
            let f = fitted.tmax_c.mean(2001, doy, wet);
            assert!(
                (t - f).abs() < 0.6,
                "Tmax mean day {doy} wet {wet}: {t} vs {f}"
            );
            let (ts, fs) = (
                truth.tmax_c.sd(2001, doy, wet, 0.0),
                fitted.tmax_c.sd(2001, doy, wet, 0.0),
            );
            assert!(
                (ts - fs).abs() < 0.1 * ts,
                "Tmax sd day {doy}: {ts} vs {fs}"
            );
        }
        let t = truth.tmin_c.mean(2001, doy, false);
        assert!((t - fitted.tmin_c.mean(2001, doy, false)).abs() < 0.6);
    }
    // Temperature residual correlations come back; Srad's are blurred by its clipping.
    let r = &fitted.residuals;
    for (i, j) in [(0, 1), (0, 0), (1, 1), (1, 0)] {
        assert!(
            (r.lag1[i][j] - M1[i][j]).abs() < 0.05,
            "M1[{i}][{j}] {} vs {}",
            r.lag1[i][j],
            M1[i][j]
        );
    }
    assert!(
        (r.lag0[0][1] - M0[0][1]).abs() < 0.05,
        "M0 Tmax-Tmin {}",
        r.lag0[0][1]
    );
}

#[test]
fn monthly_statistics_follow_the_parameters() {
    let p = synthetic_params();
    let s = generate(&p, &Site::ames(), 2001, 500, 5);
    let st = month_stats(&[s], p.wet_threshold_mm);
    for (m, mr) in p.months.iter().enumerate() {
        let expect = mr.wet_fraction();
        assert!(
            (st.wet_fraction[m] - expect).abs() < 0.02,
            "month {}: {} vs {expect}",
            m + 1,
            st.wet_fraction[m]
        );
    }
    // July (doy 196 is mid-month): mixing of wet- and dry-day means
    let wet = p.months[6].wet_fraction();
    let tmax = wet * p.tmax_c.mean(2001, 196, true) + (1.0 - wet) * p.tmax_c.mean(2001, 196, false);
    assert!(
        (st.tmax_mean_c[6] - tmax).abs() < 0.3,
        "{} vs {tmax}",
        st.tmax_mean_c[6]
    );
}

#[test]
fn a_precomputed_climate_generates_the_same_bits_and_checks_its_inputs() {
    for params in [WgenParams::ames(), synthetic_params()] {
        let climate = WgenClimate::new(&params, &Site::ames()).unwrap();
        assert_eq!(climate.site(), &params.climate_site(&Site::ames()));
        // (years > 2 use the table in `try_generate` too: compare those year by year with
        // the day-by-day path, which one- and two-year calls take)
        for (first_year, years, seed) in [(2001, 1, 7), (2003, 2, 42), (2000, 1, 0)] {
            // 2000 and 2004 are leap years: both day tables are used
            let a = try_generate(&params, &Site::ames(), first_year, years, seed).unwrap();
            let b = climate.generate(first_year, years, seed).unwrap();
            assert_eq!(bits(&a), bits(&b), "{first_year}+{years} seed {seed}");
            assert_eq!(a, b);
        }
        // a long series (table in both) equals its years generated as one run day by day
        let long = try_generate(&params, &Site::ames(), 2003, 3, 42).unwrap();
        let head = try_generate(&params, &Site::ames(), 2003, 2, 42).unwrap();
        assert_eq!(bits(&head), bits(&long)[..head.days().len()]);
    }
    let climate = WgenClimate::new(&WgenParams::ames(), &Site::ames()).unwrap();
    assert_eq!(climate.generate(2001, 0, 1), Err(GenerateError::NoYears));
    assert_eq!(climate.generate(0, 1, 1), Err(GenerateError::BadYear(0)));
    // a first year that is fine, with too many years after it: the last year is named
    let e = climate.generate(9998, 3, 1).unwrap_err();
    assert_eq!(
        e.to_string(),
        "the last year generated, 10000 (3 years from 9998), is after 9999"
    );
    let mut bad = WgenParams::ames();
    bad.months[0].p_wet_after_dry = 1.5;
    assert!(matches!(
        WgenClimate::new(&bad, &Site::ames()),
        Err(GenerateError::Params(_))
    ));
}

#[test]
fn generating_from_a_day_keeps_the_same_days_from_it_on() {
    use cropcrl_weather::Date;
    let climate = WgenClimate::new(&WgenParams::ames(), &Site::ames()).unwrap();
    let whole = climate.generate(2003, 2, 9).unwrap();
    for (year, doy) in [(2003, 115), (2004, 1), (2004, 366), (2003, 1)] {
        let keep_from = Date::new(year, doy).unwrap();
        let part = climate.generate_from(2003, 2, 9, keep_from).unwrap();
        assert_eq!(part.first_date(), keep_from);
        let skipped = whole.first_date().days_until(keep_from) as usize;
        assert_eq!(bits(&part), bits(&whole)[skipped..], "from {keep_from}");
        assert_eq!(part.site, whole.site);
    }
    // Before the first year: everything; after the last: refused.
    let all = climate
        .generate_from(2003, 2, 9, Date::new(1999, 200).unwrap())
        .unwrap();
    assert_eq!(all, whole);
    let late = Date::new(2005, 1).unwrap();
    assert_eq!(
        climate.generate_from(2003, 2, 9, late),
        Err(GenerateError::KeepFromAfterEnd(late))
    );
}
