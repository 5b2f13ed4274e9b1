//! `cropcrl weather generate`: years of daily weather from WGEN.

use crate::output::write_atomic;
use anyhow::{bail, Context, Result};
use cropcrl_weather::scenario::Scenario;
use cropcrl_weather::wgen::{try_generate, WgenParams};
use cropcrl_weather::{wth, Site, WeatherSeries};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// First calendar year of generated weather when none is asked for.
pub const DEFAULT_FIRST_YEAR: i32 = 2001;
/// The most years one request generates.
pub const MAX_YEARS: u32 = 2000;

/// `cropcrl weather generate`: years of WGEN weather (the command's help explains each
/// field: [`crate::cli::weather::GenerateArgs`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenerateRequest {
    /// WGEN parameters (TOML, as `weather fit` writes them); none: the embedded Ames ones.
    pub params: Option<PathBuf>,
    /// Whole calendar years to generate (1 to [`MAX_YEARS`]).
    pub years: u32,
    /// Random seed; the same seed gives the same weather.
    pub seed: u64,
    /// First calendar year of the output (default [`DEFAULT_FIRST_YEAR`]).
    pub first_year: i32,
    /// Climate scenario applied to the generator.
    pub scenario: Scenario,
    /// Output file: .WTH or .csv.
    pub out: PathBuf,
    /// Replace `out` if it exists.
    pub force: bool,
}

pub fn run(args: GenerateRequest) -> Result<()> {
    if !(1..=MAX_YEARS).contains(&args.years) {
        bail!("years: {} is not in 1..={MAX_YEARS}", args.years);
    }
    let format = OutputFormat::of(&args.out)?;
    // the embedded Ames parameters go with the embedded Ames site; a fitted file carries its
    // station (the site of its first file), or Ames when it has none
    let (params, mut site) = match &args.params {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("cannot read {}", path.display()))?;
            let p = WgenParams::from_toml(&text).with_context(|| format!("{}", path.display()))?;
            let site = p.site.clone().unwrap_or_else(Site::ames);
            (p, site)
        }
        None => (WgenParams::ames(), Site::ames()),
    };
    let params = args.scenario.apply_to_params(&params);
    site.name = format!(
        "{} (WGEN seed {}, scenario {})",
        site.name, args.seed, args.scenario
    );
    let series = try_generate(&params, &site, args.first_year, args.years, args.seed)?;
    write_series(&series, &args.out, format, 1, args.force)?;
    eprintln!(
        "wrote {} year(s) {}-{} (seed {}, scenario {}) to {}",
        args.years,
        series.first_date().year,
        series.last_date().year,
        args.seed,
        args.scenario,
        args.out.display()
    );
    Ok(())
}

/// How a series is written, chosen by the file's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum OutputFormat {
    Wth,
    Csv,
}

impl OutputFormat {
    pub(super) fn of(path: &Path) -> Result<OutputFormat> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("wth") => Ok(OutputFormat::Wth),
            Some("csv") => Ok(OutputFormat::Csv),
            _ => bail!(
                "{}: cannot tell the output format; the name must end in .WTH or .csv",
                path.display()
            ),
        }
    }
}

/// Write `series` as `format`; .WTH values are first rounded to `wth_decimals` decimals
/// (rounding keeps Tmin <= Tmax, and rain of a wet day is at least 0.1 mm before rounding).
pub(super) fn write_series(
    series: &WeatherSeries,
    path: &Path,
    format: OutputFormat,
    wth_decimals: i32,
    force: bool,
) -> Result<()> {
    let text = match format {
        OutputFormat::Wth => {
            let mut s = series.clone();
            let scale = 10f64.powi(wth_decimals);
            let round = |v: f64| (v * scale).round() / scale;
            for d in s.values_mut() {
                d.srad_mj_m2 = round(d.srad_mj_m2);
                d.tmax_c = round(d.tmax_c);
                d.tmin_c = round(d.tmin_c);
                d.rain_mm = round(d.rain_mm);
                d.dewp_c = d.dewp_c.map(round);
            }
            s.site.tav_c = s.site.tav_c.map(|v| (v * 10.0).round() / 10.0);
            s.site.amp_c = s.site.amp_c.map(|v| (v * 10.0).round() / 10.0);
            wth::write_string(&s)
        }
        OutputFormat::Csv => csv_string(series),
    };
    write_atomic(path, text.as_bytes(), force)
}

fn csv_string(series: &WeatherSeries) -> String {
    let mut out = String::from("date,year,doy,srad_mj_m2,tmax_c,tmin_c,rain_mm\n");
    for d in series.days() {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{}",
            d.date, d.date.year, d.date.doy, d.srad_mj_m2, d.tmax_c, d.tmin_c, d.rain_mm
        );
    }
    out
}
