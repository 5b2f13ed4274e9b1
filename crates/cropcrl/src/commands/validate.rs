//! `cropcrl validate`: our simulator against a grid of real DSSAT runs.

use crate::output::write_atomic;
use crate::setup;
use crate::validation::daily::{compare_file, DailyComparison};
use crate::validation::reference::{read_reference, ReferenceRow};
use crate::validation::targets::{summarize, Summary};
use crate::validation::{run_rows, RowOutcome};
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Our simulator against a grid of real DSSAT runs, or against DSSAT's runs of its own
/// experiments (the options of `cropcrl validate`, whose help explains each:
/// [`crate::cli::ValidateRequest`]).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ValidateRequest {
    /// The reference grid CSV (this or `sites` is needed).
    pub reference: Option<PathBuf>,
    /// Instead: a folder of DSSAT runs of DSSAT's own experiments (the layout of
    /// shared/reference/dssat-sites: one folder per experiment with its summary.csv, and
    /// ufga_grid/); each treatment runs through the FileX path.
    pub sites: Option<PathBuf>,
    /// With `sites`: the DSSAT data folder of the FileX files (Maize/, Weather/, Soil/).
    /// Default: ../../data/dssat-sites next to the sites folder.
    pub data_dir: Option<PathBuf>,
    /// Folder of the weather files named in the grid. Default: ../../data/dssat/Weather
    /// next to the reference file (the layout of the shared folder).
    pub weather_dir: Option<PathBuf>,
    /// Soil profile and cultivar (the reference set-up's by default).
    pub field: setup::FieldOptions,
    /// text: per-row table then summary; json: the summary (and targets) as JSON.
    pub format: Format,
    /// The CSV file that also gets one row per reference row (DSSAT and ours side by side).
    pub rows: Option<PathBuf>,
    /// Overwrite an existing `rows` file.
    pub force: bool,
    /// Folder of DSSAT daily trajectories to compare as well. Default: `daily/` next to the
    /// reference file, when it exists.
    pub daily_dir: Option<PathBuf>,
    /// Threads (default: all cores).
    pub threads: Option<usize>,
}

/// The output of `validate`.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Format {
    /// Per-row table, then the summary.
    #[default]
    Text,
    /// The summary (and targets) as JSON.
    Json,
}

pub fn run(args: ValidateRequest) -> Result<()> {
    if let Some(sites) = &args.sites {
        return super::validate_sites::run(
            sites,
            args.data_dir.as_deref(),
            args.format == Format::Json,
            args.threads,
        );
    }
    let reference = args
        .reference
        .clone()
        .context("--reference or --sites is required")?;
    let rows = read_reference(&reference)?;
    let weather_dir = match &args.weather_dir {
        Some(d) => d.clone(),
        None => {
            let d = reference
                .parent()
                .unwrap_or(std::path::Path::new("."))
                .join("../../data/dssat/Weather");
            if !d.is_dir() {
                bail!(
                    "no weather folder given and {} does not exist; pass --weather-dir",
                    d.display()
                );
            }
            d
        }
    };
    let field = &args.field;
    let soil = field.load_soil()?;
    let cultivar = field.load_cultivar()?;
    let threads = crate::thread_count::check_optional_thread_count("--threads", args.threads)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .context("cannot start the thread pool")?;
    let bar = indicatif::ProgressBar::new(rows.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} seasons {elapsed} eta {eta}")
            .expect("valid template"),
    );
    let t0 = std::time::Instant::now();
    let ours = pool.install(|| run_rows(&rows, &weather_dir, &soil, &cultivar, &bar));
    bar.finish_and_clear();
    let elapsed = t0.elapsed().as_secs_f64();
    let summary = summarize(&rows, &ours);
    let daily = compare_daily_dir(&args, &weather_dir, &soil, &cultivar)?;
    if let Some(path) = &args.rows {
        write_atomic(path, rows_csv(&rows, &ours).as_bytes(), args.force)?;
    }
    match args.format {
        Format::Json => {
            let mut v = serde_json::to_value(&summary)?;
            v["wall_seconds"] = serde_json::json!(elapsed);
            v["daily"] = serde_json::to_value(&daily)?;
            println!("{}", serde_json::to_string_pretty(&v)?);
        }
        Format::Text => {
            print!("{}", rows_table(&rows, &ours));
            print!("{}", summary_text(&summary));
            print!("{}", daily_text(&daily));
            println!("{} seasons in {elapsed:.2} s", rows.len());
        }
    }
    Ok(())
}

/// Compare every `daily_*.csv` of the daily folder (if any).
fn compare_daily_dir(
    args: &ValidateRequest,
    weather_dir: &std::path::Path,
    soil: &cropcrl_crop::SoilProfile,
    cultivar: &(cropcrl_crop::Cultivar, cropcrl_crop::Ecotype),
) -> Result<Vec<DailyComparison>> {
    let dir = match &args.daily_dir {
        Some(d) => d.clone(),
        None => match args.reference.as_deref().and_then(|r| r.parent()) {
            Some(p) if p.join("daily").is_dir() => p.join("daily"),
            _ => return Ok(Vec::new()),
        },
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .with_context(|| format!("cannot read {}", dir.display()))?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "csv"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|f| compare_file(f, weather_dir, soil, cultivar))
        .collect()
}

fn daily_text(daily: &[DailyComparison]) -> String {
    let mut t = String::new();
    for d in daily {
        let _ = writeln!(t, "\ndaily {} ({} days), RMSE:", d.file, d.days_compared);
        for (c, v) in &d.rmse {
            let _ = writeln!(t, "  {c:<26} {v:>10.4}");
        }
    }
    t
}

/// Side-by-side CSV of every row.
fn rows_csv(rows: &[ReferenceRow], ours: &[RowOutcome]) -> String {
    let mut s = String::from(
        "line,year,population_pl_m2,n_schedule,scenario,dssat_status,our_status,\
         dssat_yield,our_yield,dssat_tops,our_tops,dssat_adat,our_adat,dssat_mdat,our_mdat,\
         dssat_nucm,our_nucm,dssat_nlcm,our_nlcm,dssat_laix,our_laix,dssat_etcm,our_etcm,error\n",
    );
    for (r, o) in rows.iter().zip(ours) {
        let opt = |v: Option<f64>| v.map(|d| format!("{d:.0}")).unwrap_or_default();
        let (ours_cols, err) = match &o.result {
            Ok(x) => (
                [
                    format!("{:.0}", x.yield_kg_ha),
                    format!("{:.0}", x.tops_kg_ha),
                    opt(x.anthesis_dap.map(f64::from)),
                    opt(x.maturity_dap.map(f64::from)),
                    format!("{:.1}", x.n_uptake_kg_ha),
                    format!("{:.2}", x.n_leached_kg_ha),
                    format!("{:.2}", x.lai_max),
                    format!("{:.1}", x.et_mm),
                ],
                String::new(),
            ),
            Err(e) => (Default::default(), e.replace([',', '\n'], ";")),
        };
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.line,
            r.year,
            r.population_pl_m2,
            r.n_schedule,
            r.scenario,
            r.status,
            o.status(),
            r.hwam,
            ours_cols[0],
            r.cwam,
            ours_cols[1],
            opt(r.adat_dap),
            ours_cols[2],
            opt(r.mdat_dap),
            ours_cols[3],
            r.nucm,
            ours_cols[4],
            r.nlcm,
            ours_cols[5],
            r.laix,
            ours_cols[6],
            r.etcm,
            ours_cols[7],
            err
        );
    }
    s
}

/// Per-row errors as a fixed-width table.
fn rows_table(rows: &[ReferenceRow], ours: &[RowOutcome]) -> String {
    let mut s = format!(
        "{:>5} {:>4} {:>4} {:<18} {:<12} {:>7} {:>7} {:>6} {:>4} {:>4} {:>6} {:>6}  status (dssat/ours)\n",
        "line", "year", "pop", "n_schedule", "scenario", "HWAM", "ours", "err%", "dA", "dM", "NUCM", "ours"
    );
    for (r, o) in rows.iter().zip(ours) {
        let (y, e, da, dm, nu) = match &o.result {
            Ok(x) => (
                format!("{:.0}", x.yield_kg_ha),
                if r.hwam > 0.0 {
                    format!("{:+.1}", 100.0 * (x.yield_kg_ha / r.hwam - 1.0))
                } else {
                    "-".into()
                },
                diff(r.adat_dap, x.anthesis_dap),
                diff(r.mdat_dap, x.maturity_dap),
                format!("{:.0}", x.n_uptake_kg_ha),
            ),
            Err(_) => ("-".into(), "-".into(), "-".into(), "-".into(), "-".into()),
        };
        let _ = writeln!(
            s,
            "{:>5} {:>4} {:>4} {:<18} {:<12} {:>7.0} {:>7} {:>6} {:>4} {:>4} {:>6.0} {:>6}  {}/{}",
            r.line,
            r.year,
            r.population_pl_m2,
            r.n_schedule,
            r.scenario,
            r.hwam,
            y,
            e,
            da,
            dm,
            r.nucm,
            nu,
            r.status,
            o.status()
        );
    }
    s
}

fn diff(dssat: Option<f64>, ours: Option<i32>) -> String {
    match (dssat, ours) {
        (Some(d), Some(o)) => format!("{:+}", o as i64 - d as i64),
        _ => "-".into(),
    }
}

/// The summary as text.
pub fn summary_text(s: &Summary) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "\nrows {}, ok in DSSAT {}, same status {}",
        s.rows, s.rows_ok_in_dssat, s.status_agreement
    );
    let _ = writeln!(
        t,
        "{:<18} {:>5} {:>9} {:>9} {:>9} {:>7} {:>6} {:>8} {:>7}",
        "quantity", "n", "dssat", "ours", "rmse", "nrmse", "r", "med|e|", "mape"
    );
    for (name, c) in [
        ("yield baseline", &s.yield_baseline),
        ("yield scenarios", &s.yield_scenarios),
        ("tops", &s.tops),
        ("anthesis dap", &s.anthesis_dap),
        ("maturity dap", &s.maturity_dap),
        ("N uptake", &s.n_uptake),
        ("N leached", &s.n_leached),
        ("LAI max", &s.lai_max),
        ("ET", &s.et),
        ("rain", &s.rain),
    ] {
        let _ = writeln!(
            t,
            "{:<18} {:>5} {:>9.1} {:>9.1} {:>9.2} {:>7.3} {:>6.3} {:>8.2} {:>7.3}",
            name, c.n, c.dssat_mean, c.ours_mean, c.rmse, c.nrmse, c.r, c.median_abs_error, c.mape
        );
    }
    let _ = writeln!(
        t,
        "\nN response (best single application, profit 0.07087*Y - 0.39*N):"
    );
    for n in &s.n_response {
        let _ = writeln!(
            t,
            "  {} pop {:>3}: DSSAT {:>5.0} ours {:>5.0} profit ratio {:.3} {}",
            n.year,
            n.population_pl_m2,
            n.dssat_best_n,
            n.ours_best_n,
            n.profit_ratio_on_dssat_curve,
            if n.pass { "pass" } else { "FAIL" }
        );
    }
    let _ = writeln!(t, "\nclimate response (yield change vs baseline, %):");
    for c in &s.climate_response {
        let _ = writeln!(
            t,
            "  {} {:<12} DSSAT {:>+7.1} ours {:>+7.1} {}",
            c.year,
            c.scenario,
            c.dssat_change_pct,
            c.ours_change_pct,
            if c.pass { "pass" } else { "FAIL" }
        );
    }
    let _ = writeln!(t, "\ntargets:");
    for (k, v) in &s.targets {
        let _ = writeln!(
            t,
            "  {:<32} {:>9.3}  goal {:<34} {}",
            k,
            v.measured,
            v.goal,
            if v.pass { "pass" } else { "FAIL" }
        );
    }
    t
}
