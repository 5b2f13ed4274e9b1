//! Soil temperature per layer (DSSAT-CSM STEMP/SOILT, after EPIC): the annual air-temperature
//! wave from TAV/AMP, shifted by the recent 5-day surface temperature anomaly, damped with
//! depth over a damping depth that depends on bulk density and profile water.

use crate::daylight::DayCurve;
use crate::fast_math;
use crate::simulation::MAX_LAYERS;
use crate::soil_constants::SoilConstants;
use crate::soil_layers::SoilLayers;
use cropcrl_weather::DailyWeather;

#[cfg(target_arch = "x86_64")]
mod avx2;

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
        let tavg_c = hourly_mean_air_temperature_c(
            weather.tmax_c,
            weather.tmin_c,
            weather.date.doy,
            lat_deg,
        );
        let consts = SoilConstants::new(layers);
        self.update_with(
            layers,
            &consts,
            sw,
            weather.date.doy,
            tavg_c,
            tav_c,
            amp_c,
            lat_deg,
        );
    }

    /// [`SoilTemperature::update`] with the layers' precomputed constants and the day's mean
    /// hourly air temperature `tavg_c` (DSSAT TAVG) already known.
    #[allow(clippy::too_many_arguments)]
    pub fn update_with(
        &mut self,
        layers: &SoilLayers,
        consts: &SoilConstants,
        sw: &[f64; MAX_LAYERS],
        doy: u16,
        tavg_c: f64,
        tav_c: f64,
        amp_c: f64,
        lat_deg: f64,
    ) {
        let (tav_c, amp_c) = defaults(tav_c, amp_c);
        self.doy = doy;
        let profile = ProfileDamping::new(layers, consts, sw);
        let day = Day {
            doy: self.doy,
            lat_deg,
            tav_c,
            amp_c,
            tavg_c,
        };
        let alx = annual_phase(day.doy, day.lat_deg);
        let dd_mm = profile.damping_depth_mm();
        let cos_alx = alx.cos();
        let n = layers.n.min(MAX_LAYERS);
        if !self.initialized {
            // STEMP seasonal initialization: memory set to today's mean, then 8 iterations.
            let t0 = round_to(tavg_c, 1e4);
            self.recent_mean_c = [t0; 5];
            self.recent_sum_c = 5.0 * t0;
            for _ in 0..9 {
                self.soilt(n, consts, &day, alx, cos_alx, dd_mm);
            }
            self.initialized = true;
            return;
        }
        // A day after the first: one SOILT call.
        self.soilt(n, consts, &day, alx, cos_alx, dd_mm);
    }

    /// One SOILT call: the 5-day memory advances and the layers follow the day's wave.
    fn soilt(
        &mut self,
        n: usize,
        consts: &SoilConstants,
        day: &Day,
        alx: f64,
        cos_alx: f64,
        dd_mm: f64,
    ) {
        let dt = self.advance_memory(day, cos_alx);
        let wave = LayerWave {
            dd_mm,
            alx,
            tav_c: day.tav_c,
            half_amp_c: day.amp_c / 2.0,
            dt_c: dt,
        };
        layer_temperatures(n, &consts.st_neg_mid_mm, &wave, &mut self.st_c);
        self.surface_c = day.tav_c + (day.amp_c / 2.0 * cos_alx + dt);
    }

    /// The 5-day memory of SOILT with today's surface temperature; returns its anomaly DT
    /// from the annual wave.
    fn advance_memory(&mut self, day: &Day, cos_alx: f64) -> f64 {
        self.recent_sum_c -= self.recent_mean_c[4];
        self.recent_mean_c.copy_within(0..4, 1);
        // Surface temperature of the day from air temperature and radiation.
        // DSSAT-CSM 4.8 STEMP/SOILT: TMA(1) = TAVG (the older SRAD/albedo form is commented out
        // there; the reference soil N trajectories confirm it).
        let surface = day.tavg_c;
        self.recent_mean_c[0] = round_to(surface, 1e4);
        self.recent_sum_c += self.recent_mean_c[0];
        let ta = day.tav_c + day.amp_c * cos_alx / 2.0;
        self.recent_sum_c / 5.0 - ta
    }
}

/// The day's wave: damping depth, annual phase, and the surface terms of SOILT.
struct LayerWave {
    dd_mm: f64,
    alx: f64,
    tav_c: f64,
    /// AMP / 2, °C.
    half_amp_c: f64,
    /// The 5-day surface anomaly DT, °C.
    dt_c: f64,
}

/// Today's temperature of each layer `l < n` whose centre lies `-neg_mid_mm[l]` deep (STEMP SOILT):
/// `TAV + (AMP/2 cos(ALX + ZD) + DT) exp(ZD)` with `ZD = -depth / DD`, kept to 0.001 °C. On
/// x86-64 CPUs with AVX2 four layers at a time (same bits; see `fast_math::avx2`).
fn layer_temperatures(
    n: usize,
    neg_mid_mm: &[f64; MAX_LAYERS],
    wave: &LayerWave,
    out: &mut [f64; MAX_LAYERS],
) {
    #[cfg(target_arch = "x86_64")]
    {
        if crate::fast_math::avx2_enabled() {
            // SAFETY: `avx2_enabled` implies the CPU supports AVX2.
            unsafe { avx2::layer_temperatures(n, neg_mid_mm, wave, out) };
            return;
        }
    }
    for l in 0..n.min(MAX_LAYERS) {
        out[l] = layer_temperature_scalar(neg_mid_mm[l], wave);
    }
}

/// One layer of [`layer_temperatures`]. The inline kernels (within 1 ulp of std) cannot move
/// a temperature across the 0.001 °C rounding except within ~1e-14 °C of a rounding boundary.
fn layer_temperature_scalar(neg_mid_mm: f64, wave: &LayerWave) -> f64 {
    let zd = neg_mid_mm / wave.dd_mm;
    let cos_wave = fast_math::cos(wave.alx + zd);
    let damping = fast_math::exp(zd);
    round_to(
        wave.tav_c + (wave.half_amp_c * cos_wave + wave.dt_c) * damping,
        1e3,
    )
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
    fn new(layers: &SoilLayers, consts: &SoilConstants, sw: &[f64; MAX_LAYERS]) -> ProfileDamping {
        let n = layers.n.min(MAX_LAYERS);
        let tsw: f64 = (0..n).map(|l| sw[l] * layers.thickness_cm[l]).sum();
        let depth_cm = layers.depth_cm();
        let pesw_cm = (tsw - consts.st_tll_cm).max(0.0);
        // WC = PESW / (WW * CUMDPT) * 10 (corrected EPIC form; CUMDPT in mm).
        let wc = pesw_cm.max(0.01) / (consts.st_ww * depth_cm * 10.0) * 10.0;
        ProfileDamping {
            dp_mm: consts.st_dp_mm,
            b: consts.st_b,
            wc,
        }
    }

    fn damping_depth_mm(&self) -> f64 {
        let f = fast_math::exp(self.b * ((1.0 - self.wc) / (1.0 + self.wc)).powi(2));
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
/// night. DSSAT's TAVG, used by its soil temperature routine. (The engine takes the day's
/// curve from the per-latitude cache of [`crate::daylight`].)
pub fn hourly_mean_air_temperature_c(tmax_c: f64, tmin_c: f64, doy: u16, lat_deg: f64) -> f64 {
    DayCurve::new(doy, lat_deg).hourly_mean_air_temperature_c(tmax_c, tmin_c)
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
    round_half_away(x * scale) / scale
}

/// `f64::round` (half away from zero) without the libm call for |x| < 2^51: adding and
/// subtracting 1.5 * 2^52 rounds to the nearest integer (ties to even, exactly), then a tie
/// that went towards zero is moved away from it; the sign of a zero result follows `x`.
fn round_half_away(x: f64) -> f64 {
    const SHIFT: f64 = 6755399441055744.0;
    if x.abs() < 2_251_799_813_685_248.0 {
        let nearest = (x + SHIFT) - SHIFT;
        let rest = x - nearest;
        let rounded = if rest == 0.5 && x > 0.0 {
            nearest + 1.0
        } else if rest == -0.5 && x < 0.0 {
            nearest - 1.0
        } else {
            nearest
        };
        // keeps the sign of zero like `round` (-0.3 -> -0.0)
        rounded.copysign(x)
    } else {
        x.round()
    }
}

#[cfg(test)]
mod tests {
    use super::{layer_temperature_scalar, layer_temperatures, round_half_away, LayerWave};
    use crate::simulation::MAX_LAYERS;

    #[test]
    fn batched_layer_temperatures_are_the_per_layer_ones_bit_for_bit() {
        // Centres of 20 layers down to 2 m, one of them too deep for the fast exp.
        let mut neg_mid_mm: [f64; MAX_LAYERS] = std::array::from_fn(|l| -25.0 - 97.5 * l as f64);
        neg_mid_mm[13] = -1e9;
        let mut checked = 0;
        for dd_mm in [150.0, 487.3, 1000.0, 2345.6] {
            for k in 0..40 {
                let wave = LayerWave {
                    dd_mm,
                    alx: -7.0 + 0.37 * f64::from(k),
                    tav_c: 9.4 + 0.1 * f64::from(k),
                    half_amp_c: 14.2 - 0.2 * f64::from(k),
                    dt_c: -6.0 + 0.3 * f64::from(k),
                };
                for n in [MAX_LAYERS, 14, 11, 3] {
                    let mut out = [f64::NAN; MAX_LAYERS];
                    layer_temperatures(n, &neg_mid_mm, &wave, &mut out);
                    for (l, st) in out.iter().enumerate() {
                        if l >= n {
                            assert!(st.is_nan(), "layer {l} >= {n} written");
                            continue;
                        }
                        let want = layer_temperature_scalar(neg_mid_mm[l], &wave);
                        assert_eq!(st.to_bits(), want.to_bits(), "layer {l}: {st} vs {want}");
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 5000);
    }

    #[test]
    fn round_half_away_is_f64_round_bit_for_bit() {
        let mut cases = vec![
            0.0,
            -0.0,
            0.3,
            -0.3,
            0.5,
            -0.5,
            1.5,
            -2.5,
            0.49999999999999994,
            -0.49999999999999994,
            4_503_599_627_370_495.5,
            -4_503_599_627_370_495.5,
            4_503_599_627_370_497.0,
            2_251_799_813_685_247.5,
            -2_251_799_813_685_247.5,
            2_251_799_813_685_248.5,
            2.5,
            -3.5,
            0.5000000000000001,
            -1e-300,
            1e300,
            -1e300,
        ];
        // A sweep of soil-temperature-like values times 1e3 and 1e4.
        let mut x = -45.0;
        while x < 65.0 {
            cases.push(x * 1e3);
            cases.push(x * 1e4);
            x += 0.000_377;
        }
        for x in cases {
            assert_eq!(round_half_away(x).to_bits(), x.round().to_bits(), "{x}");
        }
    }
}
