//! `cropcrl weather fit`: WGEN parameters from observed `.WTH` files.

use crate::output::write_atomic;
use anyhow::{bail, Result};
use cropcrl_weather::wgen::{check_series, fit};
use cropcrl_weather::wth::{self, ReadOptions};
use cropcrl_weather::WeatherSeries;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// `cropcrl weather fit`: WGEN parameters fitted to weather files (the command's help
/// explains each field and which files are skipped: [`crate::cli::weather::FitArgs`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitRequest {
    /// Daily weather files (.WTH), one or more years each.
    pub files: Vec<PathBuf>,
    /// Where to write the parameters (TOML).
    pub out: PathBuf,
    /// Replace `out` if it exists.
    pub force: bool,
    /// Repair defects while reading, printing each repair.
    pub fill_missing: bool,
    /// Accept files from stations more than 0.1 degree apart.
    pub any_station: bool,
}

impl FitRequest {
    /// The command line that makes this request, recorded in the parameter file.
    pub fn command_line(&self) -> String {
        let mut words = vec!["cropcrl".to_string(), "weather".into(), "fit".into()];
        words.extend(self.files.iter().map(|f| f.display().to_string()));
        words.extend(["--out".into(), self.out.display().to_string()]);
        for (flag, on) in [
            ("--force", self.force),
            ("--fill-missing", self.fill_missing),
            ("--any-station", self.any_station),
        ] {
            if on {
                words.push(flag.into());
            }
        }
        words.join(" ").replace('\n', " ")
    }
}

/// A file that was used, with its years.
struct Used {
    file: PathBuf,
    series: WeatherSeries,
}

pub fn run(args: FitRequest) -> Result<()> {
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
    let text = format!(
        "{}{}",
        header(&args, &used, &skipped, &repairs),
        params.to_toml()
    );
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
fn header(request: &FitRequest, used: &[Used], skipped: &[String], repairs: &[String]) -> String {
    let mut h = String::new();
    h.push_str("# WGEN parameters (Richardson 1981; Richardson & Wright 1984), written by `cropcrl weather fit`.\n");
    h.push_str(&format!("# Command: {}\n", request.command_line()));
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
