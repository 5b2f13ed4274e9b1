//! Soil temperature per layer (DSSAT-CSM STEMP/SOILT, after EPIC): the annual air-temperature
//! wave from TAV/AMP, shifted by the recent 5-day surface temperature anomaly, damped with
//! depth over a damping depth that depends on bulk density and profile water.

use crate::simulation::MAX_LAYERS;
use crate::soil_layers::SoilLayers;
use cropcrl_weather::DailyWeather;

/// DSSAT's substitutes when the weather file gives no TAV/AMP (WEATHR: TAV 20 °C, AMP 5 °C).
pub const DEFAULT_TAV_C: f64 = 20.0;
pub const DEFAULT_AMP_C: f64 = 5.0;

/// Soil temperature state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoilTemperature {
    /// Temperature at each layer's centre, °C.
    pub st_c: [f64; MAX_LAYERS],
    /// Surface (litter) temperature, °C.
    pub surface_c: f64,
    /// Surface temperatures of the last 5 days, newest first (TMA), °C.
    pub recent_mean_c: [f64; 5],
    /// Sum of `recent_mean_c` (ATOT), °C.
    recent_sum_c: f64,
    /// Whether DSSAT's start-of-season spin-up has run (done on the first update).
    initialized: bool,
    /// Day of year of the first update or of `new`.
    doy: u16,
}

impl SoilTemperature {
    /// A state for the season starting on `start_doy`. The DSSAT initialization (8 spin-up
    /// iterations with the first day's weather and soil water) runs in the first `update`;
    /// until then `st_c` holds the climatological soil temperature of `start_doy`.
    pub fn new(layers: &SoilLayers, tav_c: f64, amp_c: f64, lat_deg: f64, start_doy: u16) -> Self {
        let (tav_c, amp_c) = defaults(tav_c, amp_c);
        let alx = annual_phase(start_doy, lat_deg);
        let ta = tav_c + amp_c * alx.cos() / 2.0;
        let mut st_c = [0.0; MAX_LAYERS];
        st_c[..layers.n].fill(ta);
        SoilTemperature {
            st_c,
            surface_c: ta,
            recent_mean_c: [ta; 5],
            recent_sum_c: 5.0 * ta,
            initialized: false,
            doy: start_doy,
        }
    }

    /// One day, with the start-of-day soil water `sw`. `_albedo` (SALB) is kept in the
    /// signature for surface-energy methods; DSSAT 4.8's SOILT no longer uses it (its 5-day
    /// memory is plain TAVG). `tav_c`/`amp_c` <= 0 mean missing (DSSAT defaults 20 and 5 °C).
    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        layers: &SoilLayers,
        sw: &[f64; MAX_LAYERS],
        weather: &DailyWeather,
        _albedo: f64,
        tav_c: f64,
        amp_c: f64,
        lat_deg: f64,
    ) {
        let (tav_c, amp_c) = defaults(tav_c, amp_c);
        let tavg_c = hourly_mean_air_temperature_c(
            weather.tmax_c,
            weather.tmin_c,
            weather.date.doy,
            lat_deg,
        );
        self.doy = weather.date.doy;
        let profile = ProfileDamping::new(layers, sw);
        let day = Day {
            doy: self.doy,
            lat_deg,
            tav_c,
            amp_c,
            tavg_c,
        };
        if !self.initialized {
            // STEMP seasonal initialization: memory set to today's mean, then 8 iterations.
            let t0 = round_to(tavg_c, 1e4);
            self.recent_mean_c = [t0; 5];
            self.recent_sum_c = 5.0 * t0;
            for _ in 0..8 {
                self.step(layers, &profile, &day);
            }
            self.initialized = true;
        }
        self.step(layers, &profile, &day);
    }

    /// One SOILT call.
    fn step(&mut self, layers: &SoilLayers, profile: &ProfileDamping, day: &Day) {
        let alx = annual_phase(day.doy, day.lat_deg);
        self.recent_sum_c -= self.recent_mean_c[4];
        self.recent_mean_c.copy_within(0..4, 1);
        // Surface temperature of the day from air temperature and radiation.
        // DSSAT-CSM 4.8 STEMP/SOILT: TMA(1) = TAVG (the older SRAD/albedo form is commented out
        // there; the reference soil N trajectories confirm it).
        let surface = day.tavg_c;
        self.recent_mean_c[0] = round_to(surface, 1e4);
        self.recent_sum_c += self.recent_mean_c[0];

        let ta = day.tav_c + day.amp_c * alx.cos() / 2.0;
        let dt = self.recent_sum_c / 5.0 - ta;
        let dd_mm = profile.damping_depth_mm();
        let mut depth_mid_mm = 0.0;
        for l in 0..layers.n {
            let dl_mm = layers.thickness_cm[l] * 10.0;
            let zd = -(depth_mid_mm + dl_mm / 2.0) / dd_mm;
            depth_mid_mm += dl_mm;
            let st = day.tav_c + (day.amp_c / 2.0 * (alx + zd).cos() + dt) * zd.exp();
            self.st_c[l] = round_to(st, 1e3);
        }
        self.surface_c = day.tav_c + (day.amp_c / 2.0 * alx.cos() + dt);
    }
}

#[derive(Clone, Copy)]
struct Day {
    doy: u16,
    lat_deg: f64,
    tav_c: f64,
    amp_c: f64,
    tavg_c: f64,
}

/// Damping depth terms of the profile (EPIC, DSSAT STEMP): maximum damping depth DP from the
/// mean bulk density, scaled by the water content relative to WW = 0.356 - 0.144 BD.
struct ProfileDamping {
    dp_mm: f64,
    b: f64,
    wc: f64,
}

impl ProfileDamping {
    fn new(layers: &SoilLayers, sw: &[f64; MAX_LAYERS]) -> ProfileDamping {
        let n = layers.n;
        let depth_sum = |f: &dyn Fn(usize) -> f64| -> f64 {
            (0..n).map(|l| f(l) * layers.thickness_cm[l]).sum()
        };
        let tbd = depth_sum(&|l| layers.bulk_density[l]);
        let tll = depth_sum(&|l| layers.ll[l]);
        let tsw = depth_sum(&|l| sw[l]);
        let depth_cm = layers.depth_cm();
        let abd = tbd / depth_cm;
        let fx = abd / (abd + 686.0 * (-5.63 * abd).exp());
        let dp_mm = 1000.0 + 2500.0 * fx;
        let ww = 0.356 - 0.144 * abd;
        let b = (500.0 / dp_mm).ln();
        let pesw_cm = (tsw - tll).max(0.0);
        // WC = PESW / (WW * CUMDPT) * 10 (corrected EPIC form; CUMDPT in mm).
        let wc = pesw_cm.max(0.01) / (ww * depth_cm * 10.0) * 10.0;
        ProfileDamping { dp_mm, b, wc }
    }

    fn damping_depth_mm(&self) -> f64 {
        let f = (self.b * ((1.0 - self.wc) / (1.0 + self.wc)).powi(2)).exp();
        f * self.dp_mm
    }
}

/// Day length and sunrise/sunset hours, h (DSSAT DAYLEN: declination
/// -23.45 cos(2 pi (DOY + 10) / 365), no twilight).
pub fn day_length_h(doy: u16, lat_deg: f64) -> (f64, f64, f64) {
    let pi = std::f64::consts::PI;
    let rad = pi / 180.0;
    let dec = -23.45 * (2.0 * pi * (f64::from(doy) + 10.0) / 365.0).cos();
    let soc = ((rad * dec).tan() * (rad * lat_deg).tan()).clamp(-1.0, 1.0);
    let dayl = 12.0 + 24.0 * soc.asin() / pi;
    (dayl, 12.0 - dayl / 2.0, 12.0 + dayl / 2.0)
}

/// Daily mean of 24 hourly air temperatures (DSSAT HMET/HTEMP, Parton & Logan 1981): a sine
/// from TMIN one hour after sunrise to TMAX 2 h after solar noon, an exponential decay at
/// night. DSSAT's TAVG, used by its soil temperature routine.
pub fn hourly_mean_air_temperature_c(tmax_c: f64, tmin_c: f64, doy: u16, lat_deg: f64) -> f64 {
    const A: f64 = 2.0;
    const B: f64 = 2.2;
    const C: f64 = 1.0;
    let pi = std::f64::consts::PI;
    let (dayl, snup, sndn) = day_length_h(doy, lat_deg);
    let t_min = snup + C;
    let t_max = t_min + dayl / 2.0 + A;
    let tsndn = tmin_c + (tmax_c - tmin_c) * (0.5 * pi * (sndn - t_min) / (t_max - t_min)).sin();
    let tmini = (tmin_c - tsndn * (-B).exp()) / (1.0 - (-B).exp());
    let hdecay = 24.0 + C - dayl;
    let hourly = |hs: f64| {
        if hs >= snup + C && hs <= sndn {
            tmin_c + (tmax_c - tmin_c) * (0.5 * pi * (hs - t_min) / (t_max - t_min)).sin()
        } else {
            let t = if hs < snup + C {
                24.0 + hs - sndn
            } else {
                hs - sndn
            };
            tmini + (tsndn - tmini) * (-B * t / hdecay).exp()
        }
    };
    (1..=24).map(|h| hourly(f64::from(h))).sum::<f64>() / 24.0
}

/// Phase of the annual wave: (DOY - hottest day) * 0.0174, hottest day 200 (north) or 20.
fn annual_phase(doy: u16, lat_deg: f64) -> f64 {
    let hottest = if lat_deg < 0.0 { 20.0 } else { 200.0 };
    (f64::from(doy) - hottest) * 0.0174
}

fn defaults(tav_c: f64, amp_c: f64) -> (f64, f64) {
    let tav = if tav_c <= 0.0 { DEFAULT_TAV_C } else { tav_c };
    let amp = if amp_c <= 0.0 { DEFAULT_AMP_C } else { amp_c };
    (tav, amp)
}

/// DSSAT keeps 4 (memory) or 3 (layers) decimals to make builds agree.
fn round_to(x: f64, scale: f64) -> f64 {
    (x * scale).round() / scale
}
