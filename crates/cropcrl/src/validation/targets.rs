//! The simulator's fidelity targets, computed from reference rows and our outcomes.

use super::metrics::{mape, mean, median_abs_error, nrmse, pearson, rmse};
use super::reference::ReferenceRow;
use super::RowOutcome;
use cropcrl_crop::SeasonResult;
use serde::Serialize;
use std::collections::BTreeMap;

/// Profit weights of the N-response target: 0.07087 * yield - 0.39 * N (the paper's w1, w2).
pub const W_YIELD: f64 = 0.07087;
pub const W_N: f64 = 0.39;

/// One compared quantity.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    pub n: usize,
    pub dssat_mean: f64,
    pub ours_mean: f64,
    pub rmse: f64,
    pub nrmse: f64,
    pub r: f64,
    pub median_abs_error: f64,
    pub mape: f64,
}

impl Comparison {
    pub fn of(pairs: &[(f64, f64)]) -> Comparison {
        Comparison {
            n: pairs.len(),
            dssat_mean: mean(pairs.iter().map(|p| p.0)),
            ours_mean: mean(pairs.iter().map(|p| p.1)),
            rmse: rmse(pairs),
            nrmse: nrmse(pairs),
            r: pearson(pairs),
            median_abs_error: median_abs_error(pairs),
            mape: mape(pairs),
        }
    }
}

/// One N-response curve (a year and population): the best single application of each model.
#[derive(Debug, Clone, Serialize)]
pub struct NResponse {
    pub year: i32,
    pub population_pl_m2: f64,
    pub dssat_best_n: f64,
    pub ours_best_n: f64,
    /// DSSAT's profit at our best N relative to DSSAT's best profit (1 = no loss).
    pub profit_ratio_on_dssat_curve: f64,
    pub pass: bool,
}

/// Yield change of one climate scenario relative to the baseline of its year.
#[derive(Debug, Clone, Serialize)]
pub struct ClimateResponse {
    pub year: i32,
    pub scenario: String,
    pub dssat_change_pct: f64,
    pub ours_change_pct: f64,
    pub pass: bool,
}

/// Everything `cropcrl validate` reports in its summary.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub rows: usize,
    pub rows_ok_in_dssat: usize,
    pub status_agreement: usize,
    pub yield_baseline: Comparison,
    pub yield_scenarios: Comparison,
    pub tops: Comparison,
    pub anthesis_dap: Comparison,
    pub maturity_dap: Comparison,
    pub n_uptake: Comparison,
    pub n_leached: Comparison,
    pub lai_max: Comparison,
    pub et: Comparison,
    /// Season rain (checks that scenarios are applied like DSSAT's ERAIN).
    pub rain: Comparison,
    pub n_response: Vec<NResponse>,
    pub climate_response: Vec<ClimateResponse>,
    pub targets: BTreeMap<String, TargetCheck>,
}

/// A target, its measured value and whether it is met.
#[derive(Debug, Clone, Serialize)]
pub struct TargetCheck {
    pub measured: f64,
    pub goal: String,
    pub pass: bool,
}

fn pairs(
    rows: &[ReferenceRow],
    ours: &[RowOutcome],
    keep: impl Fn(&ReferenceRow) -> bool,
    value: impl Fn(&ReferenceRow, &SeasonResult) -> Option<(f64, f64)>,
) -> Vec<(f64, f64)> {
    rows.iter()
        .zip(ours)
        .filter(|(r, _)| r.is_ok() && keep(r))
        .filter_map(|(r, o)| o.result.as_ref().ok().and_then(|s| value(r, s)))
        .collect()
}

/// Compute the summary and every fidelity target.
pub fn summarize(rows: &[ReferenceRow], ours: &[RowOutcome]) -> Summary {
    let all = |_: &ReferenceRow| true;
    let baseline = |r: &ReferenceRow| r.scenario == "baseline";
    let scen = |r: &ReferenceRow| r.scenario != "baseline";
    let yield_of = |r: &ReferenceRow, s: &SeasonResult| Some((r.hwam, s.yield_kg_ha));
    let yield_baseline = Comparison::of(&pairs(rows, ours, baseline, yield_of));
    let yield_scenarios = Comparison::of(&pairs(rows, ours, scen, yield_of));
    let anthesis = Comparison::of(&pairs(rows, ours, all, |r, s| {
        Some((r.adat_dap?, s.anthesis_dap? as f64))
    }));
    let maturity = Comparison::of(&pairs(rows, ours, all, |r, s| {
        Some((r.mdat_dap?, s.maturity_dap? as f64))
    }));
    let n_uptake = Comparison::of(&pairs(rows, ours, all, |r, s| {
        Some((r.nucm, s.n_uptake_kg_ha))
    }));
    let n_leached = Comparison::of(&pairs(rows, ours, all, |r, s| {
        Some((r.nlcm, s.n_leached_kg_ha))
    }));
    let n_response = n_response(rows, ours);
    let climate_response = climate_response(rows, ours);
    let mut targets = BTreeMap::new();
    let mut check = |name: &str, measured: f64, goal: &str, pass: bool| {
        targets.insert(
            name.to_string(),
            TargetCheck {
                measured,
                goal: goal.to_string(),
                pass,
            },
        );
    };
    check(
        "yield_nrmse_baseline",
        yield_baseline.nrmse,
        "<= 0.12",
        yield_baseline.nrmse <= 0.12,
    );
    check(
        "yield_r_baseline",
        yield_baseline.r,
        ">= 0.90",
        yield_baseline.r >= 0.90,
    );
    check(
        "yield_nrmse_scenarios",
        yield_scenarios.nrmse,
        "<= 0.12",
        yield_scenarios.nrmse <= 0.12,
    );
    check(
        "yield_r_scenarios",
        yield_scenarios.r,
        ">= 0.90",
        yield_scenarios.r >= 0.90,
    );
    check(
        "anthesis_median_abs_days",
        anthesis.median_abs_error,
        "<= 3",
        anthesis.median_abs_error <= 3.0,
    );
    check(
        "maturity_median_abs_days",
        maturity.median_abs_error,
        "<= 3",
        maturity.median_abs_error <= 3.0,
    );
    check(
        "n_uptake_mape",
        n_uptake.mape,
        "<= 0.15",
        n_uptake.mape <= 0.15,
    );
    check("n_leached_r", n_leached.r, ">= 0.7", n_leached.r >= 0.7);
    let ratio = n_leached.ours_mean / n_leached.dssat_mean;
    check(
        "n_leached_mean_ratio",
        ratio,
        "0.1..10 (same order of magnitude)",
        (0.1..=10.0).contains(&ratio),
    );
    let frac = |v: &[bool]| v.iter().filter(|&&b| b).count() as f64 / v.len().max(1) as f64;
    let nr: Vec<bool> = n_response.iter().map(|n| n.pass).collect();
    check(
        "n_response_pass_fraction",
        frac(&nr),
        "1.0 (every year x population)",
        !nr.is_empty() && nr.iter().all(|&b| b),
    );
    let cr: Vec<bool> = climate_response.iter().map(|c| c.pass).collect();
    check(
        "climate_response_pass_fraction",
        frac(&cr),
        "1.0 (sign and within 10 points)",
        !cr.is_empty() && cr.iter().all(|&b| b),
    );
    Summary {
        rows: rows.len(),
        rows_ok_in_dssat: rows.iter().filter(|r| r.is_ok()).count(),
        status_agreement: rows
            .iter()
            .zip(ours)
            .filter(|(r, o)| r.status == o.status())
            .count(),
        yield_baseline,
        yield_scenarios,
        tops: Comparison::of(&pairs(rows, ours, all, |r, s| Some((r.cwam, s.tops_kg_ha)))),
        anthesis_dap: anthesis,
        maturity_dap: maturity,
        n_uptake,
        n_leached,
        lai_max: Comparison::of(&pairs(rows, ours, all, |r, s| Some((r.laix, s.lai_max)))),
        et: Comparison::of(&pairs(rows, ours, all, |r, s| Some((r.etcm, s.et_mm)))),
        rain: Comparison::of(&pairs(rows, ours, all, |r, s| Some((r.prcm, s.rain_mm)))),
        n_response,
        climate_response,
        targets,
    }
}

/// Best single-application N level of each (year, population) baseline curve, ours vs DSSAT.
fn n_response(rows: &[ReferenceRow], ours: &[RowOutcome]) -> Vec<NResponse> {
    // (year, population bits) -> [(N applied, DSSAT yield, our yield)]
    type Curve = Vec<(f64, f64, f64)>;
    let mut curves: BTreeMap<(i32, u64), Curve> = BTreeMap::new();
    for (r, o) in rows.iter().zip(ours) {
        if r.scenario != "baseline" || !r.is_single_at_plant() || !r.is_ok() {
            continue;
        }
        if let Ok(s) = &o.result {
            curves
                .entry((r.year, r.population_pl_m2.to_bits()))
                .or_default()
                .push((r.n_total_kg_ha, r.hwam, s.yield_kg_ha));
        }
    }
    let profit = |y: f64, n: f64| W_YIELD * y - W_N * n;
    curves
        .into_iter()
        .filter(|(_, c)| c.len() >= 3)
        .map(|((year, pop), c)| {
            let best = |f: &dyn Fn(&(f64, f64, f64)) -> f64| {
                *c.iter()
                    .max_by(|a, b| f(a).total_cmp(&f(b)))
                    .expect("non-empty curve")
            };
            let d = best(&|p| profit(p.1, p.0));
            let o = best(&|p| profit(p.2, p.0));
            let ratio = profit(o.1, o.0) / profit(d.1, d.0);
            NResponse {
                year,
                population_pl_m2: f64::from_bits(pop),
                dssat_best_n: d.0,
                ours_best_n: o.0,
                profit_ratio_on_dssat_curve: ratio,
                pass: (o.0 - d.0).abs() <= 25.0 || ratio >= 0.98,
            }
        })
        .collect()
}

/// Yield change of each one-factor climate scenario against its year's baseline, summed over
/// all treatments of the grid, ours vs DSSAT.
fn climate_response(rows: &[ReferenceRow], ours: &[RowOutcome]) -> Vec<ClimateResponse> {
    // key -> (dssat sum, ours sum) over treatments that are ok in both the baseline and scenario
    let treatment = |r: &ReferenceRow| (r.year, r.population_pl_m2.to_bits(), r.n_schedule.clone());
    let mut base: BTreeMap<(i32, u64, String), (f64, f64)> = BTreeMap::new();
    for (r, o) in rows.iter().zip(ours) {
        if r.scenario == "baseline" && r.is_ok() {
            if let Ok(s) = &o.result {
                base.insert(treatment(r), (r.hwam, s.yield_kg_ha));
            }
        }
    }
    let mut sums: BTreeMap<(i32, String), [f64; 4]> = BTreeMap::new();
    for (r, o) in rows.iter().zip(ours) {
        let one_factor = r.scenario_kind == "temp_only" || r.scenario_kind == "rain_only";
        if !one_factor || !r.is_ok() {
            continue;
        }
        if let (Ok(s), Some(b)) = (&o.result, base.get(&treatment(r))) {
            let e = sums.entry((r.year, r.scenario.clone())).or_default();
            e[0] += r.hwam;
            e[1] += s.yield_kg_ha;
            e[2] += b.0;
            e[3] += b.1;
        }
    }
    sums.into_iter()
        .map(|((year, scenario), [d, o, db, ob])| {
            let dc = 100.0 * (d / db - 1.0);
            let oc = 100.0 * (o / ob - 1.0);
            let same_sign = dc.signum() == oc.signum() || dc.abs() < 2.0;
            ClimateResponse {
                year,
                scenario,
                dssat_change_pct: dc,
                ours_change_pct: oc,
                pass: same_sign && (dc - oc).abs() <= 10.0,
            }
        })
        .collect()
}
