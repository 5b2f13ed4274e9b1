//! `cropcrl season`: simulate one maize season, or a batch of them in parallel.

pub use crate::commands::simulate::Format;
use crate::output::write_atomic;
use crate::setup::{self, SeasonSpec, WeatherSource};
use anyhow::{bail, Context, Result};
use cropcrl_crop::inputs::management::{DEFAULT_FERT_DEPTH_CM, DEFAULT_FERT_MATERIAL};
use cropcrl_crop::{Cultivar, DailyState, Ecotype, SeasonResult, Simulation, SoilProfile};
use cropcrl_weather::Date;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// One season, a batch of seasons or the treatments of a FileX (the options of `cropcrl
/// season`, whose help explains each: [`crate::cli::SeasonRequest`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeasonRequest {
    /// Daily weather file (.WTH). Without it (and without `wgen_seed`), one WGEN Ames year with seed 0.
    pub weather: Option<PathBuf>,
    /// The seed of a season's weather generated from the embedded Ames WGEN parameters.
    pub wgen_seed: Option<u64>,
    /// Repair missing or duplicated weather records (each repair is reported) instead of failing.
    pub fill_missing: bool,
    /// Soil profile and cultivar.
    pub field: setup::FieldOptions,
    /// Simulation start (initial conditions). Default: day 115 of the weather year.
    pub start_date: Option<Date>,
    /// Planting date. Default: day 147 of the start year.
    pub plant_date: Option<Date>,
    /// Plant population, plants/m2.
    pub population: f64,
    /// Fertilizer as DAP:KG[,DAP:KG...] (days after planting : kg N/ha), or `none`.
    pub fert: String,
    /// DSSAT fertilizer material code (FE004 anhydrous ammonia, FE005 urea, FE001 ammonium nitrate...).
    pub fert_material: String,
    /// Fertilizer placement depth, cm.
    pub fert_depth: f64,
    /// Climate scenario applied to the weather, e.g. t+2 (°C on Tmax/Tmin), p-35 (% rain), t+2,p-35.
    pub scenario: String,
    /// Output format of the summary.
    pub format: Format,
    /// The CSV file the daily state is also written to.
    pub daily: Option<PathBuf>,
    /// Overwrite an existing `daily` file.
    pub force: bool,
    /// A CSV of seasons to run instead, one row each (columns named like the options; must
    /// have `id`), printed as one CSV row per input row.
    pub batch: Option<PathBuf>,
    /// A DSSAT FileX (.MZX) whose treatments to run instead, one CSV row each.
    pub filex: Option<PathBuf>,
    /// With `filex`: the DSSAT data folder holding Weather/, Soil/ and Genotype/.
    pub data_dir: Option<PathBuf>,
    /// With `filex`: run treatments that ask for what cropcrl does not simulate without it
    /// (each ignored item printed to stderr) instead of refusing them.
    pub ignore_unsupported: bool,
    /// With `filex`: the one treatment number to run (default: all).
    pub treatment: Option<u32>,
    /// Maximum number of threads for a batch (default: all cores).
    pub threads: Option<usize>,
}

impl Default for SeasonRequest {
    /// The defaults (those `cropcrl season` shows): the reference set-up at Ames without
    /// fertilizer, one WGEN year with seed 0.
    fn default() -> Self {
        SeasonRequest {
            weather: None,
            wgen_seed: None,
            fill_missing: false,
            field: setup::FieldOptions::default(),
            start_date: None,
            plant_date: None,
            population: setup::DEFAULT_POPULATION,
            fert: "none".into(),
            fert_material: DEFAULT_FERT_MATERIAL.into(),
            fert_depth: DEFAULT_FERT_DEPTH_CM,
            scenario: "none".into(),
            format: Format::Text,
            daily: None,
            force: false,
            batch: None,
            filex: None,
            data_dir: None,
            ignore_unsupported: false,
            treatment: None,
            threads: None,
        }
    }
}

fn parse_date(s: &str) -> std::result::Result<Date, String> {
    Date::parse_iso(s).ok_or_else(|| format!("{s:?} is not a date YYYY-MM-DD"))
}

pub fn run(args: SeasonRequest) -> Result<()> {
    crate::thread_count::check_optional_thread_count("--threads", args.threads)?;
    if let Some(filex) = &args.filex {
        return crate::commands::filex_run::run(&args, filex);
    }
    let field = &args.field;
    let soil = field.load_soil()?;
    let cultivar = field.load_cultivar()?;
    if let Some(batch) = &args.batch {
        return run_batch(&args, batch, &soil, &cultivar);
    }
    let spec = SeasonSpec {
        weather: match (&args.weather, args.wgen_seed) {
            (Some(p), _) => WeatherSource::File(p.clone()),
            (None, Some(s)) => WeatherSource::Wgen(s),
            (None, None) => WeatherSource::Wgen(0),
        },
        start_date: args.start_date,
        plant_date: args.plant_date,
        population_pl_m2: args.population,
        fert: args.fert.clone(),
        fert_material: args.fert_material.clone(),
        fert_depth_cm: args.fert_depth,
        scenario: setup::parse_scenario(&args.scenario)?,
        management: None,
    };
    let (result, daily) = simulate_reporting(
        &spec,
        &soil,
        &cultivar,
        args.fill_missing,
        args.daily.is_some(),
        Some(""),
    )?;
    if let Some(path) = &args.daily {
        write_atomic(path, daily_csv(&daily).as_bytes(), args.force)?;
    }
    print!("{}", format_result(&result, args.format));
    Ok(())
}

/// Run one season; optionally keep every daily state.
pub fn simulate(
    spec: &SeasonSpec,
    soil: &SoilProfile,
    cultivar: &(Cultivar, Ecotype),
    fill_missing: bool,
    keep_daily: bool,
) -> Result<(SeasonResult, Vec<DailyState>)> {
    simulate_reporting(spec, soil, cultivar, fill_missing, keep_daily, None)
}

/// [`simulate`], printing to stderr each application dated after the season ended (prefixed
/// by `whose`) when `whose` is given.
pub fn simulate_reporting(
    spec: &SeasonSpec,
    soil: &SoilProfile,
    cultivar: &(Cultivar, Ecotype),
    fill_missing: bool,
    keep_daily: bool,
    whose: Option<&str>,
) -> Result<(SeasonResult, Vec<DailyState>)> {
    let weather = setup::load_weather(&spec.weather, spec.scenario.as_ref(), fill_missing)?;
    let config = setup::sim_config(spec, &weather, soil, cultivar)?;
    let management = whose.map(|w| (w, config.management.clone()));
    let mut sim =
        Simulation::new(Arc::new(config), Arc::new(weather)).map_err(|e| match &spec.weather {
            setup::WeatherSource::File(path) => anyhow::anyhow!("{}: {e}", path.display()),
            setup::WeatherSource::Wgen(_) => e.into(),
        })?;
    let mut daily = Vec::new();
    while !sim.is_done() {
        let s = sim.step(0.0);
        if keep_daily {
            daily.push(s);
        }
    }
    let result = sim.result();
    if let Some((whose, m)) = &management {
        crate::unapplied::report_unapplied(whose, m, &result);
    }
    Ok((result, daily))
}

/// The summary columns, in order (a stable contract).
pub const RESULT_COLUMNS: [&str; 10] = [
    "yield_kg_ha",
    "tops_kg_ha",
    "anthesis_dap",
    "maturity_dap",
    "n_uptake_kg_ha",
    "n_leached_kg_ha",
    "lai_max",
    "rain_mm",
    "et_mm",
    "status",
];

pub fn result_values(r: &SeasonResult) -> [String; 10] {
    let opt = |v: Option<i32>| v.map(|d| d.to_string()).unwrap_or_default();
    [
        format!("{:.0}", r.yield_kg_ha),
        format!("{:.0}", r.tops_kg_ha),
        opt(r.anthesis_dap),
        opt(r.maturity_dap),
        format!("{:.1}", r.n_uptake_kg_ha),
        format!("{:.2}", r.n_leached_kg_ha),
        format!("{:.2}", r.lai_max),
        format!("{:.1}", r.rain_mm),
        format!("{:.1}", r.et_mm),
        r.status.as_str().to_string(),
    ]
}

fn format_result(r: &SeasonResult, format: Format) -> String {
    match format {
        Format::Json => {
            let mut v = serde_json::to_value(r).expect("serialisable");
            v["status"] = serde_json::Value::String(r.status.as_str().into());
            serde_json::to_string_pretty(&v).expect("serialisable") + "\n"
        }
        Format::Csv => format!(
            "{}\n{}\n",
            RESULT_COLUMNS.join(","),
            result_values(r).join(",")
        ),
        Format::Text => RESULT_COLUMNS
            .iter()
            .zip(result_values(r))
            .map(|(k, v)| format!("{k:<16} {v}\n"))
            .collect(),
    }
}

/// The daily state as CSV: one row per simulated day.
pub fn daily_csv(days: &[DailyState]) -> String {
    let n = days.iter().map(|d| d.nlayr as usize).max().unwrap_or(0);
    let mut out = String::from(
        "date,year,doy,dap,istage,dtt,vstage,xlai,pltpop,topwt,grnwt,rtdep,pcngrn,swfac,turfac,nstres,\
         rain,srad,tmax,tmin,ep,es,eop,runoff,drain,cumsumfert,tleachd,cleach,tnoxd,trnu,wtnup,wtdep",
    );
    for l in 1..=n {
        out.push_str(&format!(",sw{l}"));
    }
    for l in 1..=n {
        out.push_str(&format!(",no3_{l}"));
    }
    for l in 1..=n {
        out.push_str(&format!(",nh4_{l}"));
    }
    out.push('\n');
    for d in days {
        out.push_str(&format!(
            "{},{},{},{},{},{:.3},{:.3},{:.4},{:.2},{:.2},{:.2},{:.2},{:.4},{:.4},{:.4},{:.4},\
             {:.2},{:.2},{:.2},{:.2},{:.4},{:.4},{:.4},{:.3},{:.3},{:.2},{:.5},{:.5},{:.5},{:.5},{:.4},{:.2}",
            d.date,
            d.date.year,
            d.date.doy,
            d.dap,
            d.istage,
            d.dtt,
            d.vstage,
            d.xlai,
            d.pltpop,
            d.topwt,
            d.grnwt,
            d.rtdep,
            d.pcngrn,
            d.swfac,
            d.turfac,
            d.nstres,
            d.rain,
            d.srad,
            d.tmax,
            d.tmin,
            d.ep,
            d.es,
            d.eop,
            d.runoff,
            d.drain,
            d.cumsumfert,
            d.tleachd,
            d.cleach,
            d.tnoxd,
            d.trnu,
            d.wtnup,
            d.wtdep
        ));
        for l in 0..n {
            out.push_str(&format!(",{:.4}", d.sw[l]));
        }
        for l in 0..n {
            out.push_str(&format!(",{:.4}", d.no3[l]));
        }
        for l in 0..n {
            out.push_str(&format!(",{:.4}", d.nh4[l]));
        }
        out.push('\n');
    }
    out
}

/// One row of a batch file, after parsing.
struct BatchRow {
    id: String,
    line: usize,
    spec: Result<SeasonSpec>,
}

fn run_batch(
    args: &SeasonRequest,
    path: &Path,
    soil: &SoilProfile,
    cultivar: &(Cultivar, Ecotype),
) -> Result<()> {
    let rows = read_batch(path, args)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .context("cannot start the thread pool")?;
    let results: Vec<Result<SeasonResult>> = pool.install(|| {
        rows.par_iter()
            .map(|row| match &row.spec {
                Ok(spec) => {
                    let whose = format!("{}:{}: row id={}: ", path.display(), row.line, row.id);
                    simulate_reporting(spec, soil, cultivar, args.fill_missing, false, Some(&whose))
                        .map(|r| r.0)
                }
                Err(e) => Err(anyhow::anyhow!("{e:#}")),
            })
            .collect()
    });
    // The csv writer quotes an id such as "quoted,id" so that it stays one field.
    let mut out = csv::Writer::from_writer(Vec::new());
    out.write_record(std::iter::once("id").chain(RESULT_COLUMNS.iter().copied()))?;
    let mut failed = 0;
    for (row, result) in rows.iter().zip(&results) {
        let values = match result {
            Ok(r) => result_values(r).to_vec(),
            Err(e) => {
                failed += 1;
                eprintln!("{}:{}: row id={}: {e:#}", path.display(), row.line, row.id);
                let mut blanks = vec![String::new(); RESULT_COLUMNS.len() - 1];
                blanks.push("error".into());
                blanks
            }
        };
        out.write_record(
            std::iter::once(row.id.as_str()).chain(values.iter().map(String::as_str)),
        )?;
    }
    print!("{}", String::from_utf8(out.into_inner()?)?);
    if failed > 0 {
        bail!(
            "{failed} of {} batch rows failed (see messages above)",
            rows.len()
        );
    }
    Ok(())
}

/// Columns a batch file may have.
const BATCH_COLUMNS: [&str; 10] = [
    "id",
    "weather",
    "wgen_seed",
    "start_date",
    "plant_date",
    "population",
    "fert",
    "fert_material",
    "fert_depth",
    "scenario",
];

fn read_batch(path: &Path, args: &SeasonRequest) -> Result<Vec<BatchRow>> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .flexible(true)
        .from_path(path)
        .with_context(|| format!("cannot read batch file {}", path.display()))?;
    let headers = reader
        .headers()
        .with_context(|| format!("{}:1: cannot read the header", path.display()))?
        .clone();
    for h in headers.iter() {
        if !BATCH_COLUMNS.contains(&h) {
            bail!(
                "{}:1: unknown column {h:?}; known columns: {}",
                path.display(),
                BATCH_COLUMNS.join(", ")
            );
        }
    }
    if !headers.iter().any(|h| h == "id") {
        bail!("{}:1: the batch file needs an `id` column", path.display());
    }
    let base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut rows = Vec::new();
    let mut id_lines: std::collections::HashMap<String, usize> = Default::default();
    for (i, record) in reader.records().enumerate() {
        let line = i + 2;
        let record =
            record.with_context(|| format!("{}:{line}: malformed CSV row", path.display()))?;
        let get = |name: &str| {
            headers
                .iter()
                .position(|h| h == name)
                .and_then(|k| record.get(k))
                .filter(|v| !v.is_empty())
        };
        let id = get("id").unwrap_or("").to_string();
        if let Some(first) = id_lines.insert(id.clone(), line) {
            bail!(
                "{}:{line}: id {id:?} is already the id of line {first}: each row needs its own \
                 id (the results are keyed by it)",
                path.display()
            );
        }
        let spec = if record.len() != headers.len() {
            Err(anyhow::anyhow!(
                "{} fields where the header has {} (quote values that contain commas, e.g. \"t+2,p-35\")",
                record.len(),
                headers.len()
            ))
        } else {
            batch_spec(&get, args, &base_dir)
        };
        rows.push(BatchRow { id, line, spec });
    }
    Ok(rows)
}

fn batch_spec<'a>(
    get: &dyn Fn(&str) -> Option<&'a str>,
    args: &SeasonRequest,
    base_dir: &Path,
) -> Result<SeasonSpec> {
    let date = |name: &str| -> Result<Option<Date>> {
        get(name)
            .map(|v| parse_date(v).map_err(|e| anyhow::anyhow!("{name}: {e}")))
            .transpose()
    };
    let weather = match (get("weather"), get("wgen_seed")) {
        (Some(w), _) => {
            let p = PathBuf::from(w);
            let p = if p.is_relative() && !p.exists() {
                base_dir.join(p)
            } else {
                p
            };
            WeatherSource::File(p)
        }
        (None, Some(s)) => WeatherSource::Wgen(
            s.parse()
                .with_context(|| format!("wgen_seed {s:?} is not a whole number"))?,
        ),
        (None, None) => match (&args.weather, args.wgen_seed) {
            (Some(p), _) => WeatherSource::File(p.clone()),
            (None, s) => WeatherSource::Wgen(s.unwrap_or(0)),
        },
    };
    let population = match get("population") {
        Some(v) => v
            .parse()
            .with_context(|| format!("population {v:?} is not a number"))?,
        None => args.population,
    };
    let fert_depth_cm = match get("fert_depth") {
        Some(v) => v
            .parse()
            .with_context(|| format!("fert_depth {v:?} is not a number"))?,
        None => args.fert_depth,
    };
    Ok(SeasonSpec {
        weather,
        start_date: date("start_date")?.or(args.start_date),
        plant_date: date("plant_date")?.or(args.plant_date),
        population_pl_m2: population,
        fert: get("fert").unwrap_or(&args.fert).to_string(),
        fert_material: get("fert_material")
            .unwrap_or(&args.fert_material)
            .to_string(),
        fert_depth_cm,
        scenario: setup::parse_scenario(get("scenario").unwrap_or(&args.scenario))?,
        management: None,
    })
}
