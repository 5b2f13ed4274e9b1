//! `cropcrl weather summary`: monthly table of a `.WTH` file, with its defects.

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use cropcrl_weather::defects::{self, describe_day, Defect};
use cropcrl_weather::monthly::{monthly_stats, monthly_stats_of_file, MonthStats, WET_DAY_MM};
use cropcrl_weather::repair::{self, Repair};
use cropcrl_weather::wth::{self, RawWeatherFile};
use std::fmt::Write as _;
use std::path::PathBuf;

/// The long help of `cropcrl weather summary` (shown after the options).
const HELP: &str = "\
For each calendar month: mean TMAX, TMIN and SRAD over the days that have them; the mean
monthly rain total and the mean number of wet days (rain >= 0.1 mm), both over the
month-years that are complete; and the count of missing values (-99 or blank).

Defects are listed with their line: blank or -99 values, duplicate days, days out of order,
gaps, commented-out records, notes after the last column, impossible values (outside the
physical bounds: SRAD 0-45 MJ/m2, TMAX/TMIN -90-70 °C, RAIN 0-2000 mm and at most 10000 mm
in 31 days, DEWP as temperatures, WIND 0-4320 km, PAR 0-103.5 mol/m2, RHUM 0-100 %; refused
even with --fill-missing), implausible values (TMIN above TMAX, which a simulation refuses on
the days it uses, more than 35 °C between them, beyond ±50 °C), runs
of identical records (filler), TAV/AMP of -99, and a series that starts after January 1 or
ends before December 31. Lines marked `!` stop reading without --fill-missing; lines marked
`-` are reported only: the values are used as written, as DSSAT uses them.

Without --fill-missing the file is summarised as written (missing values left out of the
means). With --fill-missing it is first repaired, as --fill-missing does everywhere in
cropcrl, and each repair is listed: duplicate day -> the first record is kept
(as DSSAT does); day out of order -> moved to its place; absent day -> inserted; missing
SRAD/TMAX/TMIN -> linear interpolation between the nearest days that have a value (the
nearest value at the ends of the file); missing RAIN -> 0 mm.

Exit status: 0 when the file can be used as it is (it has no defect, or only ones that do
not stop a simulation, such as a short year) or --fill-missing was given; 1 when it has
defects that stop reading it without --fill-missing, or an impossible value (the table and
the defects are still printed first), or when it cannot be read at all.

Examples:
  cropcrl weather summary IUAF9701.WTH
  cropcrl weather summary IUAF9701.WTH --fill-missing --format json";

/// Monthly table of a DSSAT weather file and every defect in it.
#[derive(Args)]
#[command(after_help = HELP)]
pub struct SummaryArgs {
    /// The DSSAT weather file (.WTH) to summarise.
    pub file: PathBuf,
    /// Repair the defects that stop reading (see below) and list each repair.
    #[arg(long)]
    pub fill_missing: bool,
    /// Output: an aligned table, CSV of the monthly rows (defects go to stderr), or JSON with
    /// months, defects and repairs.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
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

pub fn run(args: SummaryArgs) -> Result<()> {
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
        Format::Table => print!("{}", table(&s)),
        Format::Csv => {
            print!("{}", csv_months(&s)?);
            for d in &s.defects {
                eprintln!("defect: {d}");
            }
            for r in &s.repairs {
                eprintln!("repair: {r}");
            }
        }
        Format::Json => println!("{}", serde_json::to_string_pretty(&json(&s))?),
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
