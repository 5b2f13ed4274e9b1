//! Per-day solar quantities of a latitude, computed once per latitude and shared by all
//! simulations of the process: day lengths for phenology (DSSAT DAYLEN/TWILIGHT) and the
//! hour-by-hour shape of the Parton & Logan (1981) air temperature curve (DSSAT HMET/HTEMP) used
//! for the soil temperature's TAVG.
//!
//! The curve of a day depends on the date and latitude only; TMAX and TMIN scale it. Caching
//! the sines and exponentials of the 24 hours gives exactly the values of
//! [`hourly_mean_air_temperature_c`](crate::soil_temperature::hourly_mean_air_temperature_c),
//! which is itself computed through [`DayCurve`].

use crate::phenology::day_lengths_h;
use crate::soil_temperature::day_length_h;
use std::sync::{Arc, Mutex, OnceLock};

/// Parton & Logan constants (DSSAT HTEMP): TMAX lag after solar noon, night decay, TMIN lag
/// after sunrise, h.
const LAG_TMAX_H: f64 = 2.0;
const NIGHT_DECAY: f64 = 2.2;
const LAG_TMIN_H: f64 = 1.0;

/// Solar quantities of one day at one latitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DayCurve {
    /// Day length and civil-twilight day length for phenology, h (`phenology::day_lengths_h`).
    pub dayl_h: f64,
    pub twilen_h: f64,
    /// sin of the daytime phase at sunset.
    sin_sunset: f64,
    /// Per hour 1..=24: the daytime sine or the night-time exponential decay factor.
    weight: [f64; 24],
    /// Bit h-1 set: hour h is on the daytime sine.
    daytime: u32,
    /// TAVG as a linear function of the day's extremes: `tavg = tmax_weight TMAX +
    /// tmin_weight TMIN` (every hourly value is linear in TMAX and TMIN).
    tmax_weight: f64,
    tmin_weight: f64,
}

impl DayCurve {
    /// The curve of day-of-year `doy` at `lat_deg`.
    pub fn new(doy: u16, lat_deg: f64) -> DayCurve {
        let pi = std::f64::consts::PI;
        let (dayl_h, twilen_h) = day_lengths_h(lat_deg, doy);
        let (dayl, snup, sndn) = day_length_h(doy, lat_deg);
        let t_min = snup + LAG_TMIN_H;
        let t_max = t_min + dayl / 2.0 + LAG_TMAX_H;
        let sin_sunset = (0.5 * pi * (sndn - t_min) / (t_max - t_min)).sin();
        let hdecay = 24.0 + LAG_TMIN_H - dayl;
        let mut weight = [0.0; 24];
        let mut daytime = 0u32;
        for (i, w) in weight.iter_mut().enumerate() {
            let hs = (i + 1) as f64;
            if hs >= snup + LAG_TMIN_H && hs <= sndn {
                *w = (0.5 * pi * (hs - t_min) / (t_max - t_min)).sin();
                daytime |= 1 << i;
            } else {
                let t = if hs < snup + LAG_TMIN_H {
                    24.0 + hs - sndn
                } else {
                    hs - sndn
                };
                *w = (-NIGHT_DECAY * t / hdecay).exp();
            }
        }
        let mut curve = DayCurve {
            dayl_h,
            twilen_h,
            sin_sunset,
            weight,
            daytime,
            tmax_weight: 0.0,
            tmin_weight: 0.0,
        };
        // The mean of a linear function of (TMAX, TMIN): its values at (1, 0) and (0, 1).
        curve.tmax_weight = curve.hourly_mean_air_temperature_c(1.0, 0.0);
        curve.tmin_weight = curve.hourly_mean_air_temperature_c(0.0, 1.0);
        curve
    }

    /// [`DayCurve::hourly_mean_air_temperature_c`] from the precomputed weights of TMAX and
    /// TMIN: the same linear function, summed in another order, so it can differ in the last
    /// bits (below 5e-14 °C for |T| < 60 °C). For STEMP, which keeps TAVG to 0.0001 °C.
    pub fn stemp_tavg_c(&self, tmax_c: f64, tmin_c: f64) -> f64 {
        self.tmax_weight * tmax_c + self.tmin_weight * tmin_c
    }

    /// Daily mean of the 24 hourly air temperatures, °C (DSSAT TAVG): a sine from TMIN one
    /// hour after sunrise to TMAX 2 h after solar noon, an exponential decay at night.
    pub fn hourly_mean_air_temperature_c(&self, tmax_c: f64, tmin_c: f64) -> f64 {
        let e_b = (-NIGHT_DECAY).exp();
        let tsndn = tmin_c + (tmax_c - tmin_c) * self.sin_sunset;
        let tmini = (tmin_c - tsndn * e_b) / (1.0 - e_b);
        let hourly = |i: usize| {
            if self.daytime & (1 << i) != 0 {
                tmin_c + (tmax_c - tmin_c) * self.weight[i]
            } else {
                tmini + (tsndn - tmini) * self.weight[i]
            }
        };
        (0..24).map(hourly).sum::<f64>() / 24.0
    }
}

/// The day curves of a whole year (day of year 1..=366) at one latitude.
#[derive(Debug)]
pub struct SolarYear {
    lat_deg: f64,
    days: Vec<DayCurve>,
}

impl SolarYear {
    fn new(lat_deg: f64) -> SolarYear {
        SolarYear {
            lat_deg,
            days: (0..=366u16)
                .map(|doy| DayCurve::new(doy, lat_deg))
                .collect(),
        }
    }

    /// The curve of day-of-year `doy` (computed on the spot outside 0..=366).
    pub fn day(&self, doy: u16) -> DayCurve {
        match self.days.get(usize::from(doy)) {
            Some(d) => *d,
            None => DayCurve::new(doy, self.lat_deg),
        }
    }

    /// [`DayCurve::hourly_mean_air_temperature_c`] of day-of-year `doy`, without copying the
    /// cached curve.
    pub fn hourly_mean_air_temperature_c(&self, doy: u16, tmax_c: f64, tmin_c: f64) -> f64 {
        match self.days.get(usize::from(doy)) {
            Some(d) => d.hourly_mean_air_temperature_c(tmax_c, tmin_c),
            None => DayCurve::new(doy, self.lat_deg).hourly_mean_air_temperature_c(tmax_c, tmin_c),
        }
    }

    /// [`DayCurve::stemp_tavg_c`] of day-of-year `doy`.
    pub fn stemp_tavg_c(&self, doy: u16, tmax_c: f64, tmin_c: f64) -> f64 {
        match self.days.get(usize::from(doy)) {
            Some(d) => d.stemp_tavg_c(tmax_c, tmin_c),
            None => DayCurve::new(doy, self.lat_deg).stemp_tavg_c(tmax_c, tmin_c),
        }
    }

    /// Day length and civil-twilight day length of day-of-year `doy`, h.
    pub fn day_lengths_h(&self, doy: u16) -> (f64, f64) {
        match self.days.get(usize::from(doy)) {
            Some(d) => (d.dayl_h, d.twilen_h),
            None => day_lengths_h(self.lat_deg, doy),
        }
    }
}

/// Latitudes kept in the process-wide cache (further ones are computed but not kept).
const MAX_CACHED_LATITUDES: usize = 64;

/// The shared year of day curves at `lat_deg` (built on first use per latitude).
pub fn solar_year(lat_deg: f64) -> Arc<SolarYear> {
    static CACHE: OnceLock<Mutex<Vec<Arc<SolarYear>>>> = OnceLock::new();
    let cache = CACHE.get_or_init(|| Mutex::new(Vec::new()));
    let find = |v: &[Arc<SolarYear>]| {
        v.iter()
            .find(|y| y.lat_deg.to_bits() == lat_deg.to_bits())
            .cloned()
    };
    if let Ok(v) = cache.lock() {
        if let Some(y) = find(&v) {
            return y;
        }
    }
    let year = Arc::new(SolarYear::new(lat_deg));
    if let Ok(mut v) = cache.lock() {
        if let Some(y) = find(&v) {
            return y;
        }
        if v.len() < MAX_CACHED_LATITUDES {
            v.push(Arc::clone(&year));
        }
    }
    year
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hour-by-hour formula evaluated directly (DSSAT HTEMP), as a reference.
    fn direct_tavg(tmax_c: f64, tmin_c: f64, doy: u16, lat_deg: f64) -> f64 {
        let pi = std::f64::consts::PI;
        let (a, b, c): (f64, f64, f64) = (2.0, 2.2, 1.0);
        let (dayl, snup, sndn) = day_length_h(doy, lat_deg);
        let t_min = snup + c;
        let t_max = t_min + dayl / 2.0 + a;
        let tsndn =
            tmin_c + (tmax_c - tmin_c) * (0.5 * pi * (sndn - t_min) / (t_max - t_min)).sin();
        let tmini = (tmin_c - tsndn * (-b).exp()) / (1.0 - (-b).exp());
        let hdecay = 24.0 + c - dayl;
        let hourly = |hs: f64| {
            if hs >= snup + c && hs <= sndn {
                tmin_c + (tmax_c - tmin_c) * (0.5 * pi * (hs - t_min) / (t_max - t_min)).sin()
            } else {
                let t = if hs < snup + c {
                    24.0 + hs - sndn
                } else {
                    hs - sndn
                };
                tmini + (tsndn - tmini) * (-b * t / hdecay).exp()
            }
        };
        (1..=24).map(|h| hourly(f64::from(h))).sum::<f64>() / 24.0
    }

    #[test]
    fn cached_curves_match_the_direct_computation_bit_for_bit() {
        for lat in [42.02, -33.5, 0.0, 66.0] {
            let year = solar_year(lat);
            for doy in 1u16..=366 {
                let d = year.day(doy);
                assert_eq!((d.dayl_h, d.twilen_h), day_lengths_h(lat, doy));
                assert_eq!(year.day_lengths_h(doy), day_lengths_h(lat, doy));
                for (tmax, tmin) in [(30.0, 15.0), (5.0, -8.0), (20.0, 20.0), (33.3, 21.7)] {
                    let cached = d.hourly_mean_air_temperature_c(tmax, tmin);
                    let direct = direct_tavg(tmax, tmin, doy, lat);
                    assert_eq!(cached.to_bits(), direct.to_bits(), "lat {lat} doy {doy}");
                    let by_ref = year.hourly_mean_air_temperature_c(doy, tmax, tmin);
                    assert_eq!(by_ref.to_bits(), direct.to_bits(), "lat {lat} doy {doy}");
                }
            }
        }
        let year = solar_year(42.02);
        assert!(Arc::ptr_eq(&year, &solar_year(42.02)));
        assert!(!Arc::ptr_eq(&year, &solar_year(-10.0)));
    }

    #[test]
    fn linear_tavg_is_within_5e_14_of_the_hourly_mean() {
        for lat in [42.02, -33.5, 0.0, 66.0] {
            let year = solar_year(lat);
            for doy in 1u16..=366 {
                let mut tmin = -25.0;
                while tmin < 35.0 {
                    for range in [0.0, 0.7, 8.3, 17.9] {
                        let tmax = tmin + range;
                        let direct = direct_tavg(tmax, tmin, doy, lat);
                        let linear = year.stemp_tavg_c(doy, tmax, tmin);
                        let err = (linear - direct).abs();
                        assert!(err < 5e-14, "lat {lat} doy {doy} {tmax} {tmin}: {err:e}");
                    }
                    tmin += 3.7;
                }
            }
        }
    }
}
