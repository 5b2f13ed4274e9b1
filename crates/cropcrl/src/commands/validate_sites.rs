//! `cropcrl validate --sites DIR`: every experiment of DSSAT's own maize data run through the
//! FileX path, against DSSAT's summary and the FileA's observed yields.

use crate::validation::sites::{
    experiments, run_experiments, summarize, SitesSummary, TreatmentOutcome,
};
use anyhow::{bail, Context, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The data folder of a sites folder: `--data-dir`, or `../../data/dssat-sites` beside it
/// (the layout of the shared folder).
fn data_dir(sites: &Path, given: Option<&Path>) -> Result<PathBuf> {
    let d = match given {
        Some(d) => d.to_path_buf(),
        None => sites.join("../../data/dssat-sites"),
    };
    if !d.join("Maize").is_dir() {
        bail!(
            "{} has no Maize/ folder of FileX files; pass --data-dir",
            d.display()
        );
    }
    Ok(d)
}

/// Run and print (text or JSON).
pub fn run(
    sites: &Path,
    given_data_dir: Option<&Path>,
    json: bool,
    threads: Option<usize>,
) -> Result<()> {
    let data = data_dir(sites, given_data_dir)?;
    let exps = experiments(sites, &data)?;
    if exps.is_empty() {
        bail!(
            "{}: no experiment folder with a summary.csv",
            sites.display()
        );
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .context("cannot start the thread pool")?;
    let t0 = std::time::Instant::now();
    let outcomes = pool.install(|| run_experiments(&exps, &data));
    let elapsed = t0.elapsed().as_secs_f64();
    let summary = summarize(&outcomes);
    if json {
        let mut v = serde_json::to_value(&summary)?;
        v["treatments"] = serde_json::to_value(&outcomes)?;
        v["wall_seconds"] = serde_json::json!(elapsed);
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        print!("{}", treatments_text(&outcomes));
        print!("{}", summary_text(&summary));
        println!("{} treatments in {elapsed:.2} s", outcomes.len());
    }
    Ok(())
}

fn opt(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |x| format!("{x:.0}"))
}

fn treatments_text(outcomes: &[TreatmentOutcome]) -> String {
    let mut t = format!(
        "{:<22} {:>3} {:>13} {:>13} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}  status\n",
        "experiment",
        "trt",
        "HWAM dssat/us",
        "CWAM dssat/us",
        "ADAT",
        "MDAT",
        "IRCM",
        "NUCM",
        "NLCM",
        "ETCM"
    );
    for o in outcomes {
        let r = &o.reference;
        let (ours, status) = match (&o.refused, &o.result) {
            (Some(why), _) => (None, format!("refused: {why}")),
            (_, Some(Ok(s))) => (Some(s), s.status.as_str().to_string()),
            (_, Some(Err(e))) => (None, format!("failed: {}", e.replace('\n', " "))),
            _ => (None, String::new()),
        };
        let pair = |d: Option<f64>, us: Option<f64>| format!("{}/{}", opt(d), opt(us));
        let _ = writeln!(
            t,
            "{:<22} {:>3} {:>13} {:>13} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}  {status}",
            o.experiment,
            o.trno,
            pair(r.hwam, ours.map(|s| s.yield_kg_ha)),
            pair(r.cwam, ours.map(|s| s.tops_kg_ha)),
            pair(r.adat_dap, ours.and_then(|s| s.anthesis_dap.map(f64::from))),
            pair(r.mdat_dap, ours.and_then(|s| s.maturity_dap.map(f64::from))),
            pair(r.ircm, ours.map(|s| s.irrigation_mm)),
            pair(r.nucm, ours.map(|s| s.n_uptake_kg_ha)),
            pair(r.nlcm, ours.map(|s| s.n_leached_kg_ha)),
            pair(r.etcm, ours.map(|s| s.et_mm)),
        );
    }
    t
}

fn summary_text(s: &SitesSummary) -> String {
    let mut t = String::from("\nexperiments:\n");
    for e in &s.experiments {
        let state = match &e.refused {
            Some(why) => format!("refused: {why}"),
            None => format!(
                "{} of {} treatments ran, {} failed",
                e.ran, e.treatments, e.failed
            ),
        };
        let _ = writeln!(t, "  {:<22} {state}", e.name);
    }
    let _ = writeln!(
        t,
        "\n{:<18} {:>5} {:>4} {:>10} {:>10} {:>7} {:>7} {:>11} {:>9}",
        "variable", "dssat", "n", "dssat mean", "our mean", "nRMSE", "r", "median |e|", "max |e|"
    );
    let rows = s.vs_dssat.iter().map(|(k, v)| (k.as_str(), v));
    for (name, v) in rows.chain(
        s.vs_observed_yield
            .as_ref()
            .map(|v| ("yield vs observed", v)),
    ) {
        let c = &v.comparison;
        let _ = writeln!(
            t,
            "{name:<18} {:>5} {:>4} {:>10.1} {:>10.1} {:>7.3} {:>7.3} {:>11.1} {:>9.1}",
            v.dssat,
            c.n,
            c.dssat_mean,
            c.ours_mean,
            c.nrmse,
            c.r,
            c.median_abs_error,
            v.max_abs_error
        );
    }
    let _ = writeln!(
        t,
        "{} treatments ran, {} failed, {} refused as not simulated",
        s.treatments_run, s.treatments_failed, s.treatments_refused
    );
    t
}
