//! CERES-Maize phenology (DSSAT 4.8 `MZ_PHENOL`): daily thermal time and the ISTAGE sequence.
//!
//! Stages (DSSAT's ISTAGE numbers): 7 before planting, 8 planting to germination, 9 germination
//! to emergence, 1 emergence to end of juvenile phase, 2 to tassel initiation, 3 to silking,
//! 4 to beginning of effective grain filling, 5 effective grain filling, 6 to maturity.

use crate::inputs::cultivar::{Cultivar, Ecotype};

/// ISTAGE value once the crop is mature (DSSAT uses 10 so nothing is re-initialised).
pub const MATURE: u8 = 10;

/// Day length and civil-twilight day length, h (DSSAT-CSM SOLAR.for `DAYLEN` and `TWILIGHT`).
pub fn day_lengths_h(lat_deg: f64, doy: u16) -> (f64, f64) {
    let rad = std::f64::consts::PI / 180.0;
    // Solar declination, degrees (DSSAT's cosine approximation).
    let dec = -23.45 * (2.0 * std::f64::consts::PI * (doy as f64 + 10.0) / 365.0).cos();
    let soc = ((rad * dec).tan() * (rad * lat_deg).tan()).clamp(-1.0, 1.0);
    let dayl = 12.0 + 24.0 * soc.asin() / std::f64::consts::PI;
    (dayl, twilight_day_length_h(lat_deg, doy))
}

/// Twilight-to-twilight day length (sun 6 degrees below the horizon), h, as DSSAT-CSM's
/// SOLAR.for `TWILIGHT` computes it: its own sine declination and rounded constants, which
/// move the photoperiod of floral induction (MZ_PHENOL stage 2) by up to a few minutes.
pub fn twilight_day_length_h(lat_deg: f64, doy: u16) -> f64 {
    let (s1, c1) = ((lat_deg * 0.01745).sin(), (lat_deg * 0.01745).cos());
    let dec_rad = 0.4093 * (0.0172 * (doy as f64 - 82.2)).sin();
    let dlv = ((-s1 * dec_rad.sin() - 0.1047) / (c1 * dec_rad.cos())).clamp(-0.87, 1.0);
    7.639 * dlv.acos()
}

/// `sin(3.14 / 12 * i)` for the hours i = 1..=24 of DSSAT's hourly thermal time (MZ_PHENOL
/// writes pi as 3.14), the exact values of the libm calls (checked bit for bit by a test).
const HOURLY_SINE: [f64; 24] = [
    0.258690844053802,
    0.4997701026431024,
    0.7068251811053659,
    0.8657598394923444,
    0.965753859834238,
    0.9999996829318346,
    0.9661658646921224,
    0.8665558000562658,
    0.7079509086484321,
    0.5011489580136382,
    0.2602289552429616,
    0.0015926529164872723,
    -0.25715207668369555,
    -0.4983899795832508,
    -0.7056976606684765,
    -0.8649616828896994,
    -0.9653394052983055,
    -0.999997146387718,
    -0.9665754188268899,
    -0.8673495625624736,
    -0.7090748404422168,
    -0.50252654219733,
    -0.2617664063496864,
    -0.0031853017931388786,
];

/// Daily thermal time, °C·d (MZ_PHENOL, J.T. Ritchie / CIMMYT 1998-99 method).
///
/// `dopt_c` is TOPT before silking and ROPT after. Before leaf 10 the growing point is near the
/// soil surface, so a soil-like temperature weighted by day length is used; later, when TMIN is
/// below TBASE or TMAX above DOPT, 24 sinusoidal hourly temperatures are truncated to
/// [TBASE, DOPT]; otherwise the plain daily mean above TBASE.
pub fn thermal_time(
    tmax_c: f64,
    tmin_c: f64,
    srad_mj_m2: f64,
    dayl_h: f64,
    leaf_no: u32,
    tbase_c: f64,
    dopt_c: f64,
) -> f64 {
    let dtt = if tmax_c < tbase_c {
        0.0
    } else if tmin_c > dopt_c {
        dopt_c - tbase_c
    } else if leaf_no <= 10 {
        // Near-surface temperature: day part weighted by radiation, night part fixed weights.
        let acoef = 0.01061 * srad_mj_m2 + 0.5902;
        let mut t_day = acoef * tmax_c + (1.0 - acoef) * tmin_c;
        let t_night = (0.36354 * tmax_c + 0.63646 * tmin_c).max(tbase_c);
        if t_day < tbase_c {
            0.0
        } else {
            t_day = t_day.min(dopt_c);
            let t_mean = t_day * (dayl_h / 24.0) + t_night * ((24.0 - dayl_h) / 24.0);
            let d = if t_mean < tbase_c {
                (tbase_c + t_day) / 2.0 - tbase_c
            } else {
                (t_night + t_day) / 2.0 - tbase_c
            };
            d.min(dopt_c - tbase_c)
        }
    } else if tmin_c < tbase_c || tmax_c > dopt_c {
        // 24 hourly temperatures on a sine between TMIN and TMAX (DSSAT writes pi as 3.14).
        let mean = (tmax_c + tmin_c) / 2.0;
        let half = (tmax_c - tmin_c) / 2.0;
        HOURLY_SINE
            .iter()
            .map(|&s| {
                let th = (mean + half * s).clamp(tbase_c, dopt_c);
                (th - tbase_c) / 24.0
            })
            .sum()
    } else {
        (tmax_c + tmin_c) / 2.0 - tbase_c
    };
    dtt.max(0.0)
}

/// Weather and crop inputs phenology needs for one day.
#[derive(Debug, Clone, Copy)]
pub struct PhenologyInput {
    pub tmax_c: f64,
    pub tmin_c: f64,
    pub srad_mj_m2: f64,
    pub dayl_h: f64,
    pub twilen_h: f64,
    /// Leaf number (LEAFNO) of the previous day.
    pub leaf_no: u32,
    /// Soil water and lower limit of the seed layer and the one below, cm3/cm3.
    pub seed_sw: [f64; 2],
    pub seed_ll: [f64; 2],
    /// DSGT: days in dry soil without germination after which the seed dies.
    pub max_days_to_germinate: f64,
    /// DGET: largest germination-to-emergence thermal time the seed reserves allow, °C·d.
    pub max_emergence_tt: f64,
}

/// Phenological state (fixed size, `Copy`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Phenology {
    pub istage: u8,
    /// Thermal time of the day, °C·d.
    pub dtt: f64,
    /// Thermal time in the current stage (SUMDTT), °C·d.
    pub sumdtt: f64,
    /// Thermal time since planting, °C·d.
    pub sumdtt_total: f64,
    /// Thermal time since germination (CUMDTT), °C·d.
    pub cumdtt: f64,
    /// Germination-to-emergence requirement P9, °C·d.
    pub p9: f64,
    /// Tassel initiation to silking requirement P3, °C·d.
    pub p3: f64,
    /// Final leaf number TLNO.
    pub tlno: f64,
    /// Photoperiod induction sum SIND.
    pub sind: f64,
    /// Non-integer growth stage XSTAGE (drives N concentrations).
    pub xstage: f64,
    /// Days spent in stage 4 (IDURP) and days since sowing in stage 8 (NDAS).
    pub days_in_stage4: u32,
    pub days_no_germination: u32,
    /// The seed failed to germinate (dry soil) or to emerge (too deep): the crop is lost.
    pub seed_failed: bool,
    /// Stage completed today (STGDOY index), if any.
    pub completed_today: Option<u8>,
    /// Days after planting at which each stage (index = ISTAGE 1..9) was completed.
    pub completed_dap: [Option<i32>; 10],
}

impl Phenology {
    pub fn new() -> Phenology {
        Phenology {
            istage: 7,
            dtt: 0.0,
            sumdtt: 0.0,
            sumdtt_total: 0.0,
            cumdtt: 0.0,
            p9: 0.0,
            p3: 0.0,
            tlno: 0.0,
            sind: 0.0,
            xstage: 0.1,
            days_in_stage4: 0,
            days_no_germination: 0,
            seed_failed: false,
            completed_today: None,
            completed_dap: [None; 10],
        }
    }

    pub fn is_mature(&self) -> bool {
        self.istage == MATURE
    }

    fn complete(&mut self, stage: u8, dap: i32, next: u8) {
        self.completed_today = Some(stage);
        self.completed_dap[stage as usize % 10] = Some(dap);
        self.istage = next;
    }

    /// One day of development (call from the planting day on). `dap` is days after planting.
    pub fn update(
        &mut self,
        input: &PhenologyInput,
        cultivar: &Cultivar,
        ecotype: &Ecotype,
        sowing_depth_cm: f64,
        dap: i32,
    ) {
        self.completed_today = None;
        if self.is_mature() {
            self.dtt = 0.0;
            return;
        }
        // Development optimum: TOPT before silking, ROPT after.
        let dopt = if self.istage > 3 && self.istage <= 6 {
            ecotype.ropt_c
        } else {
            ecotype.topt_c
        };
        self.dtt = thermal_time(
            input.tmax_c,
            input.tmin_c,
            input.srad_mj_m2,
            input.dayl_h,
            input.leaf_no,
            ecotype.tbase_c,
            dopt,
        );
        self.sumdtt += self.dtt;
        self.sumdtt_total += self.dtt;
        self.cumdtt += self.dtt;
        match self.istage {
            7 => {
                // Sowing.
                self.complete(7, dap, 8);
                self.sumdtt = 0.0;
            }
            8 => {
                // Germination needs available water in the seed layer.
                if input.seed_sw[0] <= input.seed_ll[0] {
                    let swsd = (input.seed_sw[0] - input.seed_ll[0]) * 0.65
                        + (input.seed_sw[1] - input.seed_ll[1]) * 0.35;
                    self.days_no_germination += 1;
                    if self.days_no_germination as f64 >= input.max_days_to_germinate {
                        // "Crop failure because of lack of germination".
                        self.seed_failed = true;
                        self.terminate(dap);
                        return;
                    }
                    if swsd < 0.02 {
                        return;
                    }
                }
                self.complete(8, dap, 9);
                self.sumdtt = 0.0;
                self.cumdtt = 0.0;
                // Germination to emergence: 45 °C·d plus GDDE per cm of sowing depth.
                self.p9 = 45.0 + ecotype.gdde * sowing_depth_cm;
            }
            9 => {
                if self.sumdtt < self.p9 {
                    return;
                }
                if self.p9 > input.max_emergence_tt {
                    // "No emergence. Seed ran out of metabolite."
                    self.seed_failed = true;
                    self.terminate(dap);
                    return;
                }
                self.complete(9, dap, 1);
                self.sumdtt -= self.p9;
                self.tlno = 30.0;
            }
            1 => {
                self.xstage = self.sumdtt / cultivar.p1;
                if self.sumdtt < cultivar.p1 {
                    return;
                }
                self.complete(1, dap, 2);
                self.sind = 0.0;
            }
            2 => {
                self.xstage = 1.0 + 0.5 * self.sind;
                // Floral induction: one day per DJTI, slowed by P2 per hour above P20.
                let rate = if input.twilen_h > ecotype.p20_h {
                    1.0 / (ecotype.djti_d + cultivar.p2 * (input.twilen_h - ecotype.p20_h))
                } else {
                    1.0 / ecotype.djti_d
                };
                self.sind += rate;
                if self.sind < 1.0 {
                    return;
                }
                self.complete(2, dap, 3);
                // Final leaf number from thermal time to tassel initiation (CIMMYT 1999).
                self.tlno = self.sumdtt / (cultivar.phint * 0.5) + 5.0;
                self.p3 = (self.tlno + 0.5) * cultivar.phint - self.sumdtt;
                self.sumdtt = 0.0;
            }
            3 => {
                self.xstage = 1.5 + 3.0 * self.sumdtt / self.p3;
                if self.sumdtt < self.p3 {
                    return;
                }
                self.complete(3, dap, 4);
                self.sumdtt -= self.p3;
                self.days_in_stage4 = 0;
            }
            4 => {
                self.days_in_stage4 += 1;
                self.xstage = 4.5 + 5.5 * self.sumdtt / (cultivar.p5 * 0.95);
                if self.sumdtt < ecotype.dsgft {
                    return;
                }
                // Kernel number is set by the plant on this transition (grain.rs).
                self.complete(4, dap, 5);
            }
            5 => {
                self.xstage = 4.5 + 5.5 * self.sumdtt / cultivar.p5;
                // End of effective grain filling at 95 % of P5.
                if self.sumdtt < cultivar.p5 * 0.95 {
                    return;
                }
                self.complete(5, dap, 6);
            }
            6 => {
                if self.dtt < 2.0 {
                    self.sumdtt = cultivar.p5;
                }
                if self.sumdtt < cultivar.p5 {
                    return;
                }
                self.complete(6, dap, MATURE);
            }
            _ => {}
        }
    }

    /// DSSAT's early-maturity rules (slowed grain filling, no assimilation): jump to the end of P5.
    pub fn force_end_of_grain_fill(&mut self, cultivar: &Cultivar) {
        self.sumdtt = cultivar.p5;
    }

    /// Crop failure (cold, drought): the crop is finished today.
    pub fn terminate(&mut self, dap: i32) {
        self.completed_today = Some(6);
        self.completed_dap[6] = Some(dap);
        self.istage = MATURE;
    }
}

impl Default for Phenology {
    fn default() -> Self {
        Phenology::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hourly_sine_table_is_the_libm_sine_bit_for_bit() {
        #[allow(clippy::approx_constant)]
        const DSSAT_PI: f64 = 3.14;
        for (i, &s) in HOURLY_SINE.iter().enumerate() {
            let hour = std::hint::black_box((i + 1) as f64);
            let libm = (DSSAT_PI / 12.0 * hour).sin();
            assert_eq!(s.to_bits(), libm.to_bits(), "hour {}", i + 1);
        }
    }

    #[test]
    fn thermal_time_plain_mean_when_within_range() {
        // After leaf 10, temperatures inside [TBASE, TOPT]: mean - TBASE.
        let d = thermal_time(30.0, 16.0, 20.0, 14.0, 12, 8.0, 34.0);
        assert!((d - 15.0).abs() < 1e-12);
    }

    #[test]
    fn thermal_time_hourly_truncation_and_extremes() {
        assert_eq!(thermal_time(7.0, 0.0, 20.0, 14.0, 12, 8.0, 34.0), 0.0);
        assert!((thermal_time(40.0, 35.0, 20.0, 14.0, 12, 8.0, 34.0) - 26.0).abs() < 1e-12);
        // Cool night: hourly method gives more than (mean - TBASE) because hours below TBASE count as 0.
        let d = thermal_time(20.0, 2.0, 20.0, 14.0, 12, 8.0, 34.0);
        assert!(d > 11.0 - 8.0 && d < 20.0 - 8.0, "{d}");
    }

    fn day(seed_sw: f64) -> PhenologyInput {
        PhenologyInput {
            tmax_c: 28.0,
            tmin_c: 14.0,
            srad_mj_m2: 20.0,
            dayl_h: 14.5,
            twilen_h: 15.5,
            leaf_no: 0,
            seed_sw: [seed_sw, seed_sw],
            seed_ll: [0.11, 0.11],
            max_days_to_germinate: 21.0,
            max_emergence_tt: 150.0,
        }
    }

    #[test]
    fn seed_dies_in_a_dry_seed_bed_after_dsgt_days() {
        let (cul, eco) = (Cultivar::ib1052(), Ecotype::ib0001());
        let mut ph = Phenology::new();
        for dap in 0..21 {
            ph.update(&day(0.10), &cul, &eco, 4.0, dap);
            assert!(!ph.seed_failed, "failed on day {dap}");
        }
        ph.update(&day(0.10), &cul, &eco, 4.0, 21);
        assert!(ph.seed_failed && ph.is_mature());
        // A moist seed bed germinates the day after sowing and emerges after 45 + 6 * 4 °C·d.
        let mut ph = Phenology::new();
        ph.update(&day(0.25), &cul, &eco, 4.0, 0);
        ph.update(&day(0.25), &cul, &eco, 4.0, 1);
        assert_eq!(ph.istage, 9);
        assert!((ph.p9 - 69.0).abs() < 1e-12);
    }

    #[test]
    fn day_length_at_ames() {
        let (dayl, twilen) = day_lengths_h(42.0, 172);
        assert!((dayl - 15.1).abs() < 0.2, "{dayl}");
        assert!(twilen > dayl + 0.5 && twilen < dayl + 1.5, "{twilen}");
        let (d_eq, _) = day_lengths_h(42.0, 80);
        assert!((d_eq - 12.0).abs() < 0.3);
    }

    #[test]
    fn twilight_as_dssat_solar_for() {
        // SOLAR.for TWILIGHT at Gainesville (29.63 N), DOY 97: 7.639 acos(DLV) by hand.
        let dec = 0.4093 * (0.0172f64 * (97.0 - 82.2)).sin();
        let s1 = (29.63f64 * 0.01745).sin();
        let c1 = (29.63f64 * 0.01745).cos();
        let by_hand = 7.639 * ((-s1 * dec.sin() - 0.1047) / (c1 * dec.cos())).acos();
        assert_eq!(twilight_day_length_h(29.63, 97), by_hand);
        assert!((by_hand - 13.381).abs() < 1e-3, "{by_hand}");
        // Polar day: DLV is held at -0.87, so the twilight day never reaches 24 h.
        let polar = twilight_day_length_h(80.0, 172);
        assert!((polar - 7.639 * (-0.87f64).acos()).abs() < 1e-12, "{polar}");
    }
}
