//! Whole-season water balance over real weather (IUAF9901.WTH, DOY 115-300):
//! rain = soil evaporation + transpiration + runoff + drainage + change in profile water (+ snow).
mod soilwater_support;

use cropcrl_crop::evapotranspiration::Canopy;
use cropcrl_crop::soil_temperature::SoilTemperature;
use cropcrl_crop::MAX_LAYERS;
use soilwater_support::*;

struct Balance {
    rain: f64,
    es: f64,
    ep: f64,
    runoff: f64,
    drainage: f64,
    storage_change: f64,
    snow: f64,
}

impl Balance {
    fn residual(&self) -> f64 {
        self.rain
            - (self.es + self.ep + self.runoff + self.drainage + self.storage_change + self.snow)
    }
}

/// LAI of a synthetic maize canopy: 0 until DOY 155, up to 4.5 by DOY 215, down to 2 by 290.
fn synthetic_lai(doy: u16) -> f64 {
    let d = f64::from(doy);
    if d < 155.0 {
        0.0
    } else if d < 215.0 {
        4.5 * (d - 155.0) / 60.0
    } else {
        4.5 - 2.5 * ((d - 215.0) / 75.0).min(1.0)
    }
}

fn run(with_crop: bool) -> Balance {
    let layers = layers();
    let surface = surface();
    let weather = read_wth("IUAF9901.WTH");
    let mut water = initial_soil_water(&layers);
    let mut temperature = SoilTemperature::new(&layers, 9.1, 15.5, 42.02, 115);
    let start = water.total_mm(&layers);
    let (mut rain, mut es, mut ep, mut runoff, mut drainage) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for day in weather
        .iter()
        .filter(|d| d.date.doy >= 115 && d.date.doy <= 300)
    {
        let (canopy, rlv) = if with_crop {
            let depth = (f64::from(day.date.doy) - 150.0).clamp(0.0, 150.0);
            (
                Canopy::new(synthetic_lai(day.date.doy), 0.85, 368.0),
                synthetic_rlv(&layers, 3.0, depth),
            )
        } else {
            (Canopy::bare(), [0.0; MAX_LAYERS])
        };
        let albedo = surface.albedo;
        temperature.update(&layers, &water.sw, day, albedo, 9.1, 15.5, 42.02);
        let water_in = water.snowfall(day.tmax_c, day.rain_mm);
        let f = water.infiltrate_and_drain(&layers, &surface, water_in, canopy.lai);
        let et = water.evapotranspire(&layers, &surface, day, &canopy, &rlv);
        rain += day.rain_mm;
        runoff += f.runoff_mm;
        drainage += f.drainage_mm;
        es += et.es_mm;
        ep += et.ep_mm;
        for l in 0..layers.n {
            assert!(
                water.sw[l] >= 0.3 * layers.ll[l] - 1e-9,
                "DOY {}",
                day.date.doy
            );
            assert!(water.sw[l] <= layers.sat[l] + 1e-9, "DOY {}", day.date.doy);
            assert!(et.uptake_mm[l] >= 0.0 && et.es_layer_mm[l] >= 0.0);
        }
        assert!(temperature.st_c[..layers.n].iter().all(|t| t.is_finite()));
    }
    // The state's own season totals agree with the daily sums.
    assert!((water.rain_cum_mm - rain).abs() < 1e-6);
    assert!((water.es_cum_mm - es).abs() < 1e-6 && (water.ep_cum_mm - ep).abs() < 1e-6);
    assert!((water.runoff_cum_mm - runoff).abs() < 1e-6);
    assert!((water.drainage_cum_mm - drainage).abs() < 1e-6);
    Balance {
        rain,
        es,
        ep,
        runoff,
        drainage,
        storage_change: water.total_mm(&layers) - start,
        snow: water.snow_mm,
    }
}

fn report(name: &str, b: &Balance) {
    eprintln!(
        "{name}: rain {:.1} = ES {:.1} + EP {:.1} + runoff {:.1} + drainage {:.1} + dSW {:.1} \
         + snow {:.1}; residual {:.2e} mm",
        b.rain,
        b.es,
        b.ep,
        b.runoff,
        b.drainage,
        b.storage_change,
        b.snow,
        b.residual()
    );
}

#[test]
fn season_water_balance_closes_bare_soil() {
    let b = run(false);
    report("bare", &b);
    assert!(b.rain > 300.0, "season rain {}", b.rain);
    assert_eq!(b.ep, 0.0);
    assert!(b.residual().abs() < 0.1, "residual {}", b.residual());
}

#[test]
fn season_water_balance_closes_with_crop() {
    let b = run(true);
    report("crop", &b);
    assert!(b.ep > 100.0, "transpiration {}", b.ep);
    assert!(b.residual().abs() < 0.1, "residual {}", b.residual());
    // A crop uses water: the profile ends drier and total ET is larger than on bare soil.
    let bare = run(false);
    assert!(b.storage_change < bare.storage_change - 50.0);
    assert!(b.es + b.ep > bare.es);
}
