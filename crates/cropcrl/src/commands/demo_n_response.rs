//! `cropcrl demo --n-response`: the nitrogen response under today's and a changed climate,
//! on embedded defaults, in seconds (the first demo of cropcrl).
//!
//! Generated Ames seasons (WGEN, common random numbers) under today's climate and a hotter,
//! drier one; for each, the nitrogen response of maize and the best single application at
//! planting. A policy tuned to today's climate is then scored in the new one: the gap is what
//! continual learning has to close.

use crate::output::write_atomic;
use crate::setup;
use anyhow::{Context, Result};
use cropcrl_crop::{run_season, Management, SimConfig, SoilProfile};
use cropcrl_weather::scenario::Scenario;
use cropcrl_weather::{wgen, Site};
use plotters::prelude::*;
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::Arc;

/// Paper Eq. 2 weights: profit = W_YIELD * yield - W_N * N - W_LEACH * leaching.
const W_YIELD: f64 = 0.07087;
const W_N: f64 = 0.39;
const W_LEACH: f64 = 1.95;

/// The options of the N-response demo (see `cropcrl demo --help`).
#[derive(Debug)]
pub struct NResponseArgs {
    pub seasons: u32,
    pub scenario: String,
    pub seed: u64,
    pub out: PathBuf,
    pub force: bool,
}

/// N rates of the response curve, kg N/ha at planting.
const N_LEVELS: [f64; 11] = [
    0.0, 25.0, 50.0, 75.0, 100.0, 125.0, 150.0, 175.0, 200.0, 225.0, 250.0,
];

#[derive(Debug, Clone, Serialize)]
struct CurvePoint {
    climate: String,
    n_kg_ha: f64,
    mean_yield_kg_ha: f64,
    mean_leached_kg_ha: f64,
    mean_profit: f64,
}

#[derive(Debug, Serialize)]
struct Summary {
    seasons_per_climate: u32,
    first_seed: u64,
    scenario: String,
    best_n_today_kg_ha: f64,
    best_n_changed_kg_ha: f64,
    profit_today_policy_in_changed_climate: f64,
    profit_changed_optimum: f64,
    /// Share of the changed climate's best profit that the policy tuned today keeps.
    fixed_policy_share: f64,
    version: &'static str,
    curve: Vec<CurvePoint>,
}

pub fn run(args: NResponseArgs) -> Result<()> {
    let scenario = setup::parse_scenario(&args.scenario)?.unwrap_or(Scenario {
        dtemp_c: 0.0,
        rain_change_pct: 0.0,
    });
    let today = wgen::WgenParams::ames();
    let changed = scenario.apply_to_params(&today);
    let climates = [("today", today), (args.scenario.as_str(), changed)];
    let files = ["results.csv", "summary.json", "n_response.svg"].map(|f| args.out.join(f));
    if !args.force {
        if let Some(f) = files.iter().find(|f| f.exists()) {
            anyhow::bail!(
                "{} already exists; pass --force to overwrite it",
                f.display()
            );
        }
    }
    let jobs: Vec<(usize, u64, usize)> = (0..climates.len())
        .flat_map(|c| {
            (0..args.seasons as u64).flat_map(move |k| (0..N_LEVELS.len()).map(move |n| (c, k, n)))
        })
        .collect();
    let bar = indicatif::ProgressBar::new(jobs.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} seasons {elapsed} eta {eta}")
            .expect("valid template"),
    );
    let soil = SoilProfile::isuv950008();
    let (cultivar, ecotype) = setup::load_cultivar(None, None)?;
    let rows: Vec<(usize, u64, usize, f64, f64)> = jobs
        .par_iter()
        .map(|&(c, k, n)| {
            let seed = args.seed + k;
            let weather = wgen::generate(&climates[c].1, &Site::ames(), setup::WGEN_YEAR, 1, seed);
            let mut m = Management::ames_reference(setup::WGEN_YEAR, setup::DEFAULT_POPULATION);
            if N_LEVELS[n] > 0.0 {
                m = m.with_fertilizer_at_dap(0, N_LEVELS[n]);
            }
            let config = SimConfig {
                site: weather.site.clone(),
                soil: soil.clone(),
                cultivar: cultivar.clone(),
                ecotype: ecotype.clone(),
                management: m,
                co2_ppm: None,
            };
            let r = run_season(Arc::new(config), Arc::new(weather))
                .with_context(|| format!("season seed {seed}"));
            bar.inc(1);
            r.map(|r| (c, seed, n, r.yield_kg_ha, r.n_leached_kg_ha))
        })
        .collect::<Result<_>>()?;
    bar.finish_and_clear();

    let mut csv = String::from("climate,seed,n_kg_ha,yield_kg_ha,n_leached_kg_ha,profit\n");
    for &(c, seed, n, y, l) in &rows {
        let _ = writeln!(
            csv,
            "{},{seed},{},{y:.1},{l:.3},{:.2}",
            climates[c].0,
            N_LEVELS[n],
            profit(y, N_LEVELS[n], l)
        );
    }
    let curve: Vec<CurvePoint> = (0..climates.len())
        .flat_map(|c| (0..N_LEVELS.len()).map(move |n| (c, n)))
        .map(|(c, n)| {
            let sel: Vec<_> = rows.iter().filter(|r| r.0 == c && r.2 == n).collect();
            let k = sel.len() as f64;
            let y = sel.iter().map(|r| r.3).sum::<f64>() / k;
            let l = sel.iter().map(|r| r.4).sum::<f64>() / k;
            CurvePoint {
                climate: climates[c].0.to_string(),
                n_kg_ha: N_LEVELS[n],
                mean_yield_kg_ha: y,
                mean_leached_kg_ha: l,
                mean_profit: profit(y, N_LEVELS[n], l),
            }
        })
        .collect();
    let best = |c: &str| {
        curve
            .iter()
            .filter(|p| p.climate == c)
            .max_by(|a, b| a.mean_profit.total_cmp(&b.mean_profit))
            .expect("non-empty curve")
    };
    let (best_today, best_changed) = (best(climates[0].0), best(climates[1].0));
    let fixed_in_changed = curve
        .iter()
        .find(|p| p.climate == climates[1].0 && p.n_kg_ha == best_today.n_kg_ha)
        .expect("same levels");
    let summary = Summary {
        seasons_per_climate: args.seasons,
        first_seed: args.seed,
        scenario: args.scenario.clone(),
        best_n_today_kg_ha: best_today.n_kg_ha,
        best_n_changed_kg_ha: best_changed.n_kg_ha,
        profit_today_policy_in_changed_climate: fixed_in_changed.mean_profit,
        profit_changed_optimum: best_changed.mean_profit,
        fixed_policy_share: fixed_in_changed.mean_profit / best_changed.mean_profit,
        version: env!("CARGO_PKG_VERSION"),
        curve,
    };
    write_atomic(&files[0], csv.as_bytes(), args.force)?;
    write_atomic(
        &files[1],
        serde_json::to_string_pretty(&summary)?.as_bytes(),
        args.force,
    )?;
    write_atomic(
        &files[2],
        plot_svg(&summary, &climates.map(|c| c.0))?.as_bytes(),
        args.force,
    )?;
    print!("{}", report(&summary));
    println!("results: {}", args.out.display());
    for f in &files {
        println!("  {}", f.display());
    }
    Ok(())
}

fn profit(yield_kg_ha: f64, n_kg_ha: f64, leached_kg_ha: f64) -> f64 {
    W_YIELD * yield_kg_ha - W_N * n_kg_ha - W_LEACH * leached_kg_ha
}

fn report(s: &Summary) -> String {
    let mut t = format!(
        "Maize N response at Ames, {} generated seasons per climate (seeds {}..{}):\n\n{:>8}",
        s.seasons_per_climate,
        s.first_seed,
        s.first_seed + s.seasons_per_climate as u64 - 1,
        "N kg/ha"
    );
    let climates: Vec<&str> = {
        let mut v: Vec<&str> = s.curve.iter().map(|p| p.climate.as_str()).collect();
        v.dedup();
        v
    };
    for c in &climates {
        let _ = write!(t, " {:>12} {:>9}", format!("{c} yield"), "profit");
    }
    t.push('\n');
    for n in N_LEVELS {
        let _ = write!(t, "{n:>8}");
        for c in &climates {
            let p = s
                .curve
                .iter()
                .find(|p| p.climate == *c && p.n_kg_ha == n)
                .expect("point");
            let _ = write!(t, " {:>12.0} {:>9.1}", p.mean_yield_kg_ha, p.mean_profit);
        }
        t.push('\n');
    }
    let _ = writeln!(
        t,
        "\nbest N today: {} kg/ha; best N under {}: {} kg/ha",
        s.best_n_today_kg_ha, s.scenario, s.best_n_changed_kg_ha
    );
    let _ = writeln!(
        t,
        "today's best rate applied under {} keeps {:.1} % of that climate's best profit",
        s.scenario,
        100.0 * s.fixed_policy_share
    );
    t
}

fn plot_svg(s: &Summary, climates: &[&str; 2]) -> Result<String> {
    let mut svg = String::new();
    {
        crate::figures::register_font();
        let root = SVGBackend::with_string(&mut svg, (720, 450)).into_drawing_area();
        root.fill(&WHITE)?;
        let (lo, hi) = s.curve.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| {
            (lo.min(p.mean_profit), hi.max(p.mean_profit))
        });
        let pad = 0.05 * (hi - lo).max(1.0);
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "Profit vs N at planting (paper Eq. 2 weights)",
                ("sans-serif", 20),
            )
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..250.0, (lo - pad)..(hi + pad))?;
        chart
            .configure_mesh()
            .x_desc("N applied at planting, kg/ha")
            .y_desc("mean profit, $/ha")
            .draw()?;
        for (i, c) in climates.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            let pts: Vec<(f64, f64)> = s
                .curve
                .iter()
                .filter(|p| p.climate == *c)
                .map(|p| (p.n_kg_ha, p.mean_profit))
                .collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))?
                .label(*c)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
        root.present()?;
    }
    Ok(svg)
}
