//! `cropcrl weather summary`: monthly table of a `.WTH` file, with its defects.

use anyhow::{Context, Result};
use cropcrl_weather::defects::{self, describe_day, Defect};
use cropcrl_weather::monthly::{monthly_stats, monthly_stats_of_file, MonthStats, WET_DAY_MM};
use cropcrl_weather::repair::{self, Repair};
use cropcrl_weather::wth::{self, RawWeatherFile};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::PathBuf;

/// `cropcrl weather summary`: the monthly table of one weather file and its defects (the
/// command's help explains each: [`crate::cli::weather::SummaryArgs`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SummaryRequest {
    /// The DSSAT weather file (.WTH) to summarise.
    pub file: PathBuf,
    /// Repair the defects that stop reading and list each repair.
    pub fill_missing: bool,
    /// The table, CSV of the monthly rows (defects on stderr), or JSON.
    pub format: SummaryFormat,
}

/// How the summary is printed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SummaryFormat {
    #[default]
    Table,
    Csv,
    Json,
}

/// What the command found.
struct Summary {
    raw: RawWeatherFile,
    months: [MonthStats; 12],
    defects: Vec<Defect>,
    repairs: Vec<Repair>,
    fill: bool,
}

impl Summary {
    fn blocking(&self) -> usize {
        self.defects
            .iter()
            .filter(|d| d.kind.blocks_reading())
            .count()
    }
}

pub fn run(args: SummaryRequest) -> Result<()> {
    let text = dssat_format::FormatError::read_file(&args.file)?;
    let raw = wth::scan_str(&text, &args.file)?;
    let defects = defects::find(&raw);
    let (months, repairs) = if args.fill_missing {
        let (series, repairs) = repair::repair(&raw)?;
        (monthly_stats(std::slice::from_ref(&series)), repairs)
    } else {
        (monthly_stats_of_file(&raw), Vec::new())
    };
    let s = Summary {
        raw,
        months,
        defects,
        repairs,
        fill: args.fill_missing,
    };
    match args.format {
        SummaryFormat::Table => print!("{}", table(&s)),
        SummaryFormat::Csv => {
            print!("{}", csv_months(&s)?);
            for d in &s.defects {
                eprintln!("defect: {d}");
            }
            for r in &s.repairs {
                eprintln!("repair: {r}");
            }
        }
        SummaryFormat::Json => println!("{}", serde_json::to_string_pretty(&json(&s))?),
    }
    let impossible = s.defects.iter().filter(|d| d.kind.is_impossible()).count();
    if impossible > 0 {
        anyhow::bail!(
            "{}: {impossible} value(s) outside the physical bounds (listed above): no repair \
             can mend them; correct the file",
            args.file.display()
        );
    }
    let blocking = s.blocking();
    if blocking > 0 && !s.fill {
        anyhow::bail!(
            "{}: {blocking} defect(s) stop reading this file; rerun with --fill-missing to repair \
             them (each repair is listed)",
            args.file.display()
        );
    }
    Ok(())
}

const MONTHS: [&str; 12] = [
    "Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec",
];

/// A table cell: one decimal, or the short form of a value too large for the column (an
/// impossible one, listed among the defects).
fn opt(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| {
        if v.abs() < 1e6 {
            format!("{v:.1}")
        } else {
            cropcrl_weather::plausibility::short_number(v)
        }
    })
}

fn table(s: &Summary) -> String {
    let mut out = String::new();
    let site = &s.raw.site;
    let first = s.raw.records.iter().map(|r| r.date).min();
    let last = s.raw.records.iter().map(|r| r.date).max();
    let _ = writeln!(out, "{}", s.raw.file.display());
    let _ = writeln!(
        out,
        "site {} ({}), lat {} long {} elev {} m, TAV {} AMP {}",
        site.code,
        site.name,
        site.lat_deg,
        site.long_deg,
        site.elev_m,
        opt(site.tav_c),
        opt(site.amp_c)
    );
    if let (Some(a), Some(b)) = (first, last) {
        let _ = writeln!(
            out,
            "{} records, {} to {}{}",
            s.raw.records.len(),
            describe_day(a),
            describe_day(b),
            if s.fill {
                " (repaired)"
            } else {
                " (as written)"
            }
        );
    }
    let _ = writeln!(
        out,
        "\nmonth  days  tmax_c  tmin_c  srad_mj  rain_mm  wet_days  missing"
    );
    for m in &s.months {
        let _ = writeln!(
            out,
            "{:<5} {:>5} {:>7} {:>7} {:>8} {:>8} {:>9} {:>8}",
            MONTHS[(m.month - 1) as usize],
            m.days,
            opt(m.tmax_mean_c),
            opt(m.tmin_mean_c),
            opt(m.srad_mean_mj_m2),
            opt(m.rain_total_mm),
            opt(m.wet_days),
            m.missing_values
        );
    }
    let _ = writeln!(
        out,
        "(means over days with a value; rain and wet days (rain >= {WET_DAY_MM} mm) per complete month)"
    );
    let _ = writeln!(
        out,
        "\ndefects: {} ({} stop reading without --fill-missing)",
        s.defects.len(),
        s.blocking()
    );
    for d in &s.defects {
        let mark = if d.kind.blocks_reading() { "!" } else { "-" };
        let _ = writeln!(out, "  {mark} {d}");
    }
    if s.fill {
        let _ = writeln!(out, "\nrepairs: {}", s.repairs.len());
        for r in &s.repairs {
            let _ = writeln!(out, "  {r}");
        }
    }
    out
}

fn csv_months(s: &Summary) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "month",
        "days",
        "complete_months",
        "tmax_mean_c",
        "tmin_mean_c",
        "srad_mean_mj_m2",
        "rain_total_mm",
        "wet_days",
        "wet_day_fraction",
        "rain_per_wet_day_mm",
        "missing_values",
    ])?;
    let f = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.3}"));
    for m in &s.months {
        w.write_record([
            m.month.to_string(),
            m.days.to_string(),
            m.complete_months.to_string(),
            f(m.tmax_mean_c),
            f(m.tmin_mean_c),
            f(m.srad_mean_mj_m2),
            f(m.rain_total_mm),
            f(m.wet_days),
            f(m.wet_day_fraction),
            f(m.rain_per_wet_day_mm),
            m.missing_values.to_string(),
        ])?;
    }
    let bytes = w.into_inner().context("writing CSV")?;
    Ok(String::from_utf8(bytes)?)
}

fn json(s: &Summary) -> serde_json::Value {
    let defects: Vec<_> = s
        .defects
        .iter()
        .map(|d| {
            serde_json::json!({
                "line": d.at.line,
                "kind": d.kind.code(),
                "blocks_reading": d.kind.blocks_reading(),
                "message": d.kind.to_string(),
            })
        })
        .collect();
    let repairs: Vec<_> = s
        .repairs
        .iter()
        .map(|r| {
            serde_json::json!({
                "line": r.at.line,
                "date": r.date.to_string(),
                "message": r.to_string(),
            })
        })
        .collect();
    serde_json::json!({
        "file": s.raw.file.display().to_string(),
        "site": s.raw.site,
        "records": s.raw.records.len(),
        "fill_missing": s.fill,
        "wet_day_mm": WET_DAY_MM,
        "months": s.months,
        "defects": defects,
        "repairs": repairs,
    })
}
