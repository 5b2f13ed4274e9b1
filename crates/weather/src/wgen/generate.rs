//! Generating daily weather from WGEN parameters (Richardson 1981; Richardson & Wright 1984).
//!
//! Each day: (1) wet or dry from the monthly Markov chain, (2) wet-day rain from the monthly
//! gamma distribution, (3) residuals `chi_t = A chi_{t-1} + B eps_t` (Matalas 1967), turned into
//! Tmax, Tmin, Srad by the seasonal mean and sd of a wet or a dry day.
//!
//! Random numbers come from three independent ChaCha8 streams of one seed: occurrence, amounts,
//! residuals. Every day draws one uniform for occurrence and three normals for the residuals,
//! and every wet day one standard gamma variate (scale 1, multiplied by the month's scale), so a
//! scenario that shifts means or scales amounts consumes the streams identically: the same seed
//! gives the same wet days and the same residuals under any scenario (common random numbers).

use super::fourier::{day_angle, DayBasis};
use super::matrix3::{cholesky, mul_vec, Mat3};
use super::params::{ParamsError, WgenParams};
use super::solar::extraterrestrial_mj_m2;
use crate::plausibility;
use crate::{DailyWeather, Date, Site, WeatherSeries};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Gamma, StandardNormal};
use std::borrow::Cow;

const OCCURRENCE_STREAM: u64 = 1;
const AMOUNT_STREAM: u64 = 2;
const RESIDUAL_STREAM: u64 = 3;
/// Smallest standard deviation used to turn residuals into values.
const MIN_SD: f64 = 1e-3;

/// Why weather cannot be generated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GenerateError {
    #[error("the number of years to generate must be at least 1")]
    NoYears,
    #[error("first year {0} is outside 1..=9999")]
    BadYear(i32),
    #[error(
        "the last year generated, {last_year} ({years} years from {first_year}), is after 9999"
    )]
    LastYearTooLate {
        first_year: i32,
        years: u32,
        last_year: i64,
    },
    #[error("the first day to keep, {0}, is after the last generated year")]
    KeepFromAfterEnd(Date),
    #[error(transparent)]
    Params(#[from] ParamsError),
}

/// A running generator: call [`WgenGenerator::day`] for consecutive dates.
pub struct WgenGenerator<'p> {
    params: &'p WgenParams,
    lat_deg: f64,
    checked: Cow<'p, Checked>,
    occurrence: ChaCha8Rng,
    amounts: ChaCha8Rng,
    residuals: ChaCha8Rng,
    chi: [f64; 3],
    wet: bool,
    /// Each day's seed-independent terms, precomputed (see [`WgenClimate`]); `None`: computed
    /// day by day.
    days: Option<&'p ClimateDays>,
}

/// What every generator of validated parameters needs, computed once: the monthly rain-amount
/// gamma distributions, the Cholesky factor of the residuals' stationary covariance M0 (for
/// the first day's previous state) and the harmonics of the daily basis the curves share.
#[derive(Debug, Clone, PartialEq)]
struct Checked {
    gammas: Vec<Gamma<f64>>,
    lag0_cholesky: Mat3,
    harmonics: usize,
}

impl Checked {
    /// Validates `params` first.
    fn new(params: &WgenParams) -> Result<Self, ParamsError> {
        params.validate()?;
        let gammas = params
            .months
            .iter()
            .map(|m| Gamma::new(m.gamma_shape, 1.0))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| ParamsError::Invalid {
                field: "months.gamma_shape".into(),
                message: e.to_string(),
            })?;
        Ok(Checked {
            gammas,
            lag0_cholesky: cholesky(&params.residuals.lag0)
                .expect("validated: lag0 is positive definite"),
            harmonics: max_harmonics(params),
        })
    }
}

/// The part of a generated day that no random number touches: the seasonal mean and sd of
/// Tmax, Tmin and Srad for a dry and a wet day, and the extraterrestrial radiation that bounds
/// Srad. It depends only on the day of year, the year's length and the latitude.
#[derive(Debug, Clone, Copy, PartialEq)]
struct DayTerms {
    /// `[mean dry, mean wet, sd dry, sd wet]` (sds at least `MIN_SD`) of Tmax, Tmin, Srad.
    curves: [[f64; 4]; 3],
    ra_mj_m2: f64,
}

impl DayTerms {
    fn of(params: &WgenParams, lat_deg: f64, harmonics: usize, year: i32, doy: u16) -> Self {
        let basis = DayBasis::new(day_angle(year, doy), harmonics);
        let terms = |c: &super::params::ConditionedCurves| {
            [
                c.mean_on(&basis, false),
                c.mean_on(&basis, true),
                c.sd_on(&basis, false, MIN_SD),
                c.sd_on(&basis, true, MIN_SD),
            ]
        };
        DayTerms {
            curves: [
                terms(&params.tmax_c),
                terms(&params.tmin_c),
                terms(&params.srad_mj_m2),
            ],
            ra_mj_m2: extraterrestrial_mj_m2(lat_deg, doy),
        }
    }

    /// The variable's value for a wet or dry day with standardized residual `chi`.
    fn value(&self, variable: usize, wet: bool, chi: f64) -> f64 {
        let c = &self.curves[variable];
        let w = usize::from(wet);
        c[w] + c[2 + w] * chi
    }
}

/// [`DayTerms`] of every day of a common (365-day) and a leap year.
#[derive(Debug, Clone, PartialEq)]
struct ClimateDays {
    common: Vec<DayTerms>,
    leap: Vec<DayTerms>,
}

impl ClimateDays {
    fn get(&self, date: Date) -> &DayTerms {
        let year = if crate::date::days_in_year(date.year) == 366 {
            &self.leap
        } else {
            &self.common
        };
        &year[usize::from(date.doy) - 1]
    }
}

/// WGEN parameters at a site, with each day's seed-independent terms computed once
/// ([`WgenClimate::generate`] gives exactly [`try_generate`]'s series, bit for bit): for
/// callers that generate many seasons from one climate, such as an RL task drawing a fresh
/// year per episode, where these terms (a dozen cosines and sines a day) would otherwise cost
/// more than the random draws.
#[derive(Debug, Clone, PartialEq)]
pub struct WgenClimate {
    params: WgenParams,
    site: Site,
    checked: Checked,
    days: ClimateDays,
}

impl WgenClimate {
    /// `site`'s TAV and AMP are replaced by the climate's, as [`try_generate`] does.
    pub fn new(params: &WgenParams, site: &Site) -> Result<Self, GenerateError> {
        let checked = Checked::new(params)?;
        Ok(Self::at_climate_site(
            params,
            checked,
            params.climate_site(site),
        ))
    }

    /// [`WgenClimate::new`] for checked `params` at a site that already carries their TAV
    /// and AMP.
    fn at_climate_site(params: &WgenParams, checked: Checked, site: Site) -> Self {
        let harmonics = checked.harmonics;
        // 2001 is a common year, 2004 a leap year (only the length of the year matters).
        let year_terms = |year: i32, len: u16| {
            (1..=len)
                .map(|doy| DayTerms::of(params, site.lat_deg, harmonics, year, doy))
                .collect()
        };
        WgenClimate {
            params: params.clone(),
            checked,
            days: ClimateDays {
                common: year_terms(2001, 365),
                leap: year_terms(2004, 366),
            },
            site,
        }
    }

    pub fn params(&self) -> &WgenParams {
        &self.params
    }

    /// The site with the climate's TAV and AMP.
    pub fn site(&self) -> &Site {
        &self.site
    }

    /// `years` whole calendar years from 1 January `first_year` from `seed`.
    pub fn generate(
        &self,
        first_year: i32,
        years: u32,
        seed: u64,
    ) -> Result<WeatherSeries, GenerateError> {
        self.generate_kept(first_year, years, seed, None)
    }

    /// [`WgenClimate::generate`] keeping only the days from `keep_from` on: the generator still
    /// runs from 1 January (the same random stream, so the same days), but a season that
    /// starts in spring does not store, and a reader does not touch, the winter before it.
    /// All days are kept when `keep_from` is before 1 January `first_year`; none is dropped
    /// after it, so `keep_from` must lie in the generated years.
    pub fn generate_from(
        &self,
        first_year: i32,
        years: u32,
        seed: u64,
        keep_from: Date,
    ) -> Result<WeatherSeries, GenerateError> {
        self.generate_kept(first_year, years, seed, Some(keep_from))
    }

    fn generate_kept(
        &self,
        first_year: i32,
        years: u32,
        seed: u64,
        keep_from: Option<Date>,
    ) -> Result<WeatherSeries, GenerateError> {
        check_years(first_year, years)?;
        if let Some(k) = keep_from.filter(|k| k.year as i64 > first_year as i64 + years as i64 - 1)
        {
            return Err(GenerateError::KeepFromAfterEnd(k));
        }
        // The parameters were checked once, at construction.
        let gen = WgenGenerator::start(
            &self.params,
            Cow::Borrowed(&self.checked),
            Some(&self.days),
            self.site.lat_deg,
            seed,
        );
        Ok(run_years(gen, &self.site, first_year, years, keep_from))
    }
}

fn max_harmonics(params: &WgenParams) -> usize {
    [&params.tmax_c, &params.tmin_c, &params.srad_mj_m2]
        .iter()
        .map(|c| c.max_harmonics())
        .max()
        .unwrap_or(0)
}

fn stream(seed: u64, id: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(id);
    rng
}

fn normals(rng: &mut ChaCha8Rng) -> [f64; 3] {
    [
        StandardNormal.sample(rng),
        StandardNormal.sample(rng),
        StandardNormal.sample(rng),
    ]
}

impl<'p> WgenGenerator<'p> {
    /// Start a generator at latitude `lat_deg` (for the radiation bounds) from `seed`. The first
    /// day's previous state is drawn from the January long-run wet fraction and the stationary
    /// residual distribution (covariance M0).
    pub fn new(params: &'p WgenParams, lat_deg: f64, seed: u64) -> Result<Self, ParamsError> {
        let checked = Cow::Owned(Checked::new(params)?);
        Ok(Self::start(params, checked, None, lat_deg, seed))
    }

    /// A generator of `params` (already `checked`), with each day's terms from `days` or
    /// computed day by day.
    fn start(
        params: &'p WgenParams,
        checked: Cow<'p, Checked>,
        days: Option<&'p ClimateDays>,
        lat_deg: f64,
        seed: u64,
    ) -> Self {
        let mut occurrence = stream(seed, OCCURRENCE_STREAM);
        let mut residuals = stream(seed, RESIDUAL_STREAM);
        let wet = occurrence.random::<f64>() < params.months[0].wet_fraction();
        let chi = mul_vec(&checked.lag0_cholesky, &normals(&mut residuals));
        WgenGenerator {
            params,
            lat_deg,
            checked,
            occurrence,
            amounts: stream(seed, AMOUNT_STREAM),
            residuals,
            chi,
            wet,
            days,
        }
    }

    /// The weather of `date` (call with consecutive dates).
    pub fn day(&mut self, date: Date) -> DailyWeather {
        let p = self.params;
        let m = date.month() as usize - 1;
        let month = &p.months[m];
        // Richardson (1981): first-order Markov chain of wet/dry days
        let p_wet = if self.wet {
            month.p_wet_after_wet
        } else {
            month.p_wet_after_dry
        };
        let u: f64 = self.occurrence.random();
        self.wet = u < p_wet;
        let rain_mm = if self.wet {
            let g = self.checked.gammas[m].sample(&mut self.amounts);
            // a gamma tail can pass any bound: no day rains more than is physically possible
            (g * month.gamma_scale_mm)
                .max(p.wet_threshold_mm)
                .min(plausibility::MAX_RAIN_MM)
        } else {
            0.0
        };
        // Matalas (1967): chi_t = A chi_{t-1} + B eps_t
        let a_chi = mul_vec(&p.residuals.a, &self.chi);
        let b_eps = mul_vec(&p.residuals.b, &normals(&mut self.residuals));
        self.chi = [
            a_chi[0] + b_eps[0],
            a_chi[1] + b_eps[1],
            a_chi[2] + b_eps[2],
        ];
        let wet = self.wet;
        let computed;
        let terms = match self.days {
            Some(days) => days.get(date),
            None => {
                computed =
                    DayTerms::of(p, self.lat_deg, self.checked.harmonics, date.year, date.doy);
                &computed
            }
        };
        // normal residuals have no bound: temperatures are kept within the physical ones
        let physical = |t: f64| t.clamp(plausibility::MIN_TEMP_C, plausibility::MAX_TEMP_C);
        let mut tmax_c = physical(terms.value(0, wet, self.chi[0]));
        let mut tmin_c = physical(terms.value(1, wet, self.chi[1]));
        if tmin_c > tmax_c {
            // independent draws can cross; swapping keeps both values and their mean
            std::mem::swap(&mut tmax_c, &mut tmin_c);
        }
        let ra = terms.ra_mj_m2;
        let srad_mj_m2 = terms
            .value(2, wet, self.chi[2])
            .clamp(p.srad_min_fraction * ra, p.srad_max_fraction * ra);
        DailyWeather {
            date,
            srad_mj_m2,
            tmax_c,
            tmin_c,
            rain_mm,
            dewp_c: None,
            wind_km_d: None,
            par_mol_m2: None,
            rhum_pct: None,
        }
    }
}

/// Generate `years` whole calendar years from 1 January `first_year`, at `site`, from `seed`.
/// The same inputs give a bit-identical series. The site's TAV and AMP are replaced by those of
/// the generator's climate (so a soil-temperature model sees the climate it is given).
///
/// Panics if `years` is 0 or `params` are invalid; use [`try_generate`] for user input.
pub fn generate(
    params: &WgenParams,
    site: &Site,
    first_year: i32,
    years: u32,
    seed: u64,
) -> WeatherSeries {
    try_generate(params, site, first_year, years, seed).unwrap_or_else(|e| panic!("generate: {e}"))
}

/// [`generate`], with errors instead of panics.
pub fn try_generate(
    params: &WgenParams,
    site: &Site,
    first_year: i32,
    years: u32,
    seed: u64,
) -> Result<WeatherSeries, GenerateError> {
    try_generate_at_climate_site(params, &params.climate_site(site), first_year, years, seed)
}

/// [`try_generate`] at a site that already carries the generator's TAV and AMP
/// ([`WgenParams::climate_site`]): the same series, without recomputing the climate's monthly
/// means for every season when many seasons come from the same parameters.
pub fn try_generate_at_climate_site(
    params: &WgenParams,
    climate_site: &Site,
    first_year: i32,
    years: u32,
    seed: u64,
) -> Result<WeatherSeries, GenerateError> {
    check_years(first_year, years)?;
    if years > 2 {
        // The day table (two years of terms) pays for itself over more than two years; the
        // day-by-day path computes a dry and a wet day's terms for every day.
        let checked = Checked::new(params)?;
        return WgenClimate::at_climate_site(params, checked, climate_site.clone())
            .generate(first_year, years, seed);
    }
    let gen = WgenGenerator::new(params, climate_site.lat_deg, seed)?;
    Ok(run_years(gen, climate_site, first_year, years, None))
}

/// At least one year, all within 1..=9999.
fn check_years(first_year: i32, years: u32) -> Result<(), GenerateError> {
    if years == 0 {
        return Err(GenerateError::NoYears);
    }
    let last_year = first_year as i64 + years as i64 - 1;
    if !(1..=9999).contains(&first_year) {
        return Err(GenerateError::BadYear(first_year));
    }
    if last_year > 9999 {
        return Err(GenerateError::LastYearTooLate {
            first_year,
            years,
            last_year,
        });
    }
    Ok(())
}

/// The days of `years` calendar years from 1 January `first_year` (checked by
/// `check_years`), those before `keep_from` generated but not kept.
fn run_years(
    mut gen: WgenGenerator<'_>,
    site: &Site,
    first_year: i32,
    years: u32,
    keep_from: Option<Date>,
) -> WeatherSeries {
    let last_year = first_year as i64 + years as i64 - 1;
    let mut date = Date::new(first_year, 1).expect("day 1 exists");
    let keep_from = keep_from.map_or(date, |k| k.max(date));
    let skipped = date.days_until(keep_from).max(0) as usize;
    let mut days = Vec::with_capacity((years as usize * 366).saturating_sub(skipped));
    while (date.year as i64) <= last_year {
        let day = gen.day(date);
        if date >= keep_from {
            days.push(day);
        }
        date = date.succ();
    }
    WeatherSeries::new(site.clone(), days).expect("generated days are consecutive")
}
