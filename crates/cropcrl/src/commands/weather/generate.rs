//! `cropcrl weather generate`: years of daily weather from WGEN.

use crate::output::write_atomic;
use anyhow::{bail, Context, Result};
use clap::Args;
use cropcrl_weather::scenario::Scenario;
use cropcrl_weather::wgen::{try_generate, WgenParams};
use cropcrl_weather::{wth, Site, WeatherSeries};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Generate years of daily weather with the WGEN stochastic weather generator
///
/// Without --params the embedded Ames, Iowa parameters are used (fitted by `weather fit` to
/// the whole years of the Ames DSSAT files 1980-1999). The same --seed always gives the same
/// weather, bit for bit.
///
/// --scenario changes the generator, not the days (paper Section 3.3): Tmax and Tmin means
/// move by dT and wet-day rain amounts are scaled, so monthly means and totals follow the
/// scenario while days stay random. The wet days and the random residuals are the same for one
/// seed under every scenario, so policies can be compared on paired seasons.
/// Scenario syntax: t+2 (°C), p-35 (% rain), t+2,p-35, none.
///
/// The output format follows the extension of --out: .WTH (DSSAT, values rounded to 0.1 as
/// DSSAT files are) or .csv (date,year,doy,srad_mj_m2,tmax_c,tmin_c,rain_mm, full precision).
/// The file is written atomically and an existing file is kept unless --force.
///
/// Examples:
///   cropcrl weather generate --years 3 --seed 42 --scenario t+2,p-35 --out ames_t+2_p-35.WTH
///   cropcrl weather generate --params my.toml --years 100 --seed 7 --first-year 2030 --out w.csv
#[derive(Args)]
#[command(verbatim_doc_comment)]
pub struct GenerateArgs {
    /// WGEN parameters (TOML, as written by `weather fit`); default: embedded Ames.
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Number of whole calendar years to generate (1-2000).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=2000))]
    pub years: u32,
    /// Random seed; the same seed gives the same weather.
    #[arg(long)]
    pub seed: u64,
    /// First calendar year of the output.
    #[arg(long, default_value_t = 2001)]
    pub first_year: i32,
    /// Climate scenario: t+2, p-35, t+2,p-35 or none.
    #[arg(long, default_value = "none")]
    pub scenario: Scenario,
    /// Output file: .WTH or .csv.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace --out if it exists.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: GenerateArgs) -> Result<()> {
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
