//! `cropcrl weather fit`: WGEN parameters from observed `.WTH` files.

use crate::output::write_atomic;
use anyhow::{bail, Result};
use clap::Args;
use cropcrl_weather::wgen::{check_series, fit};
use cropcrl_weather::wth::{self, ReadOptions};
use cropcrl_weather::WeatherSeries;
use std::path::{Path, PathBuf};

/// Fit WGEN stochastic weather generator parameters to daily weather files
///
/// WGEN (Richardson 1981; Richardson & Wright 1984): monthly two-state Markov chain of wet
/// days, monthly gamma distribution of wet-day rain, and Tmax/Tmin/Srad as seasonal Fourier
/// means and standard deviations (different on wet and dry days) with lag-1 correlated
/// residuals (Matalas 1967). The result is a TOML file for `weather generate --params`.
///
/// Every file must hold whole calendar years of one station. A file that cannot be used is
/// SKIPPED with its reason printed (the fit goes on with the others):
///   - it cannot be read (a -99 or blank value, a duplicate or missing day ...) and
///     --fill-missing is not given;
///   - it does not cover 1 January to 31 December, or has implausible values;
///   - it repeats a year of an earlier file (the first file given wins);
///   - its station is more than 0.1 degree from that of the first usable file (unless
///     --any-station).
///
/// The TOML file starts with a comment naming the command, the files used and those skipped.
///
/// Examples:
///   cropcrl weather fit IUAF8*.WTH IUAF9901.WTH --fill-missing --out ames.toml
///   cropcrl weather fit station/*.WTH --out params.toml --force
#[derive(Args)]
#[command(verbatim_doc_comment)]
pub struct FitArgs {
    /// Daily weather files (.WTH), one or more years each.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Where to write the parameters (TOML).
    #[arg(long)]
    pub out: PathBuf,
    /// Replace --out if it exists.
    #[arg(long)]
    pub force: bool,
    /// Repair defects while reading (duplicate day: first kept; absent day inserted; missing
    /// SRAD/TMAX/TMIN interpolated; missing RAIN = 0) and print each repair.
    #[arg(long)]
    pub fill_missing: bool,
    /// Accept files from stations more than 0.1 degree apart.
    #[arg(long)]
    pub any_station: bool,
}

/// A file that was used, with its years.
struct Used {
    file: PathBuf,
    series: WeatherSeries,
}

pub fn run(args: FitArgs) -> Result<()> {
    let opts = if args.fill_missing {
        ReadOptions::fill()
    } else {
        ReadOptions::default()
    };
    let mut used: Vec<Used> = Vec::new();
    let mut skipped: Vec<String> = Vec::new();
    let mut repairs: Vec<String> = Vec::new();
    for file in &args.files {
        match screen(file, &opts, &used, args.any_station) {
            Ok((series, file_repairs)) => {
                for r in file_repairs {
                    eprintln!("repaired {r}");
                    repairs.push(r);
                }
                used.push(Used {
                    file: file.clone(),
                    series,
                });
            }
            Err(reason) => {
                let line = format!("{}: {reason}", file.display());
                eprintln!("skipped {line}");
                skipped.push(line);
            }
        }
    }
    if used.is_empty() {
        bail!(
            "none of the {} file(s) can be fitted (see the reasons above)",
            args.files.len()
        );
    }
    let series: Vec<WeatherSeries> = used.iter().map(|u| u.series.clone()).collect();
    let mut params = fit(&series)?;
    let names: Vec<String> = used.iter().map(|u| file_name(&u.file)).collect();
    params.description = format!("{}; fitted to {}", params.description, names.join(" "));
    let text = format!("{}{}", header(&used, &skipped, &repairs), params.to_toml());
    write_atomic(&args.out, text.as_bytes(), args.force)?;
    eprintln!(
        "fitted WGEN to {} year(s) from {} file(s) ({} skipped): {}",
        params.years_fitted.len(),
        used.len(),
        skipped.len(),
        args.out.display()
    );
    Ok(())
}

/// Read one file and decide whether it can join the fit.
fn screen(
    file: &Path,
    opts: &ReadOptions,
    used: &[Used],
    any_station: bool,
) -> std::result::Result<(WeatherSeries, Vec<String>), String> {
    let (series, repairs) = wth::read_file_reporting(file, opts).map_err(|e| {
        let message = e.to_string();
        let hint =
            if opts.missing == wth::MissingPolicy::Error && !message.contains("--fill-missing") {
                " (--fill-missing repairs it)"
            } else {
                ""
            };
        format!("{message}{hint}")
    })?;
    check_series(&series).map_err(|e| e.to_string())?;
    let (first, last) = (series.first_date().year, series.last_date().year);
    for u in used {
        let (uf, ul) = (u.series.first_date().year, u.series.last_date().year);
        if first <= ul && uf <= last {
            return Err(format!(
                "year {} already given by {}",
                first.max(uf),
                u.file.display()
            ));
        }
    }
    if let (Some(reference), false) = (used.first(), any_station) {
        let (a, b) = (&reference.series.site, &series.site);
        if (a.lat_deg - b.lat_deg).abs() > 0.1 || (a.long_deg - b.long_deg).abs() > 0.1 {
            return Err(format!(
                "station {} at {:.2}, {:.2} is not station {} at {:.2}, {:.2} of {} (--any-station accepts it)",
                b.code,
                b.lat_deg,
                b.long_deg,
                a.code,
                a.lat_deg,
                a.long_deg,
                reference.file.display()
            ));
        }
    }
    Ok((series, repairs.iter().map(|r| r.to_string()).collect()))
}

fn file_name(p: &std::path::Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| p.display().to_string())
}

/// The comment block that says how the file was made.
fn header(used: &[Used], skipped: &[String], repairs: &[String]) -> String {
    let command: Vec<String> = std::env::args()
        .skip(1)
        .map(|a| a.replace('\n', " "))
        .collect();
    let mut h = String::new();
    h.push_str("# WGEN parameters (Richardson 1981; Richardson & Wright 1984), written by `cropcrl weather fit`.\n");
    h.push_str(&format!("# Command: cropcrl {}\n", command.join(" ")));
    h.push_str("# Used:\n");
    for u in used {
        h.push_str(&format!(
            "#   {} ({} to {})\n",
            u.file.display(),
            u.series.first_date(),
            u.series.last_date()
        ));
    }
    if !repairs.is_empty() {
        h.push_str("# Repaired while reading (--fill-missing):\n");
        for r in repairs {
            h.push_str(&format!("#   {r}\n"));
        }
    }
    if !skipped.is_empty() {
        h.push_str("# Skipped:\n");
        for s in skipped {
            h.push_str(&format!("#   {s}\n"));
        }
    }
    h.push('\n');
    h
}
