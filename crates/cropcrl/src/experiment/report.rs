//! `cropcrl report`: merges the finished units of an experiment (of every shard) into CSV and
//! Markdown tables, SVG figures and `report.md`, which puts our numbers beside the paper's.
//!
//! - per policy and condition: mean reward, yield, N applied (and the most in any season) and
//!   N leached (`policies.csv`), each seed's means (`policies_seeds.csv`) and the reward's
//!   95 % interval over training seeds and, on generated conditions, over seeds x seasons;
//! - per figure: each policy's reward divided by the reference policy's reward in the same
//!   condition (ratio of means over training seeds and episodes), as the paper's Fig. 2-5,
//!   and beside it divided by the oracle's ([`super::normalise`]); every seed a point over
//!   its bar, the interval over seeds a whisker, each stated ordering judged on the mean and
//!   on every seed ([`super::stats`]);
//! - per table: relative differences of a policy from a reference policy, paired by training
//!   seed and episode seed (common random numbers), with a Student-t 95 % interval of the
//!   mean paired difference divided by the reference mean (as Tables 3-4).

use super::normalise::{oracle_baseline, NormKind, Normalisation};
use super::plots::{bars_with_intervals, grouped_bars, Series};
use super::runner::{unit_dir, unit_home, Resolved, EPISODES_FILE};
use super::spec::{Claim, FigureSpec, Published, TableSpec};
use super::stats::{holds_text, paired_difference, t_interval, Holds, SeedSummary};
use super::units::UnitKind;
use crate::commands::evaluate::Interval;
use crate::output::write_atomic;
use anyhow::{bail, Context, Result};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Sub-folder of the results folder the report is (re)written into.
pub const REPORT_DIR: &str = "report";

/// One evaluation episode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Episode {
    pub seed: u64,
    pub reward: f64,
    pub yield_kg_ha: f64,
    pub n_applied_kg_ha: f64,
    pub n_leached_kg_ha: f64,
    /// Water the policy applied (0 in folders written before the column existed).
    pub irrigation_mm: f64,
}

/// Reads one outcome of an episode.
pub type Metric = fn(&Episode) -> f64;

/// The four outcomes of the paper's tables.
pub const METRICS: [(&str, Metric); 4] = [
    ("reward", |e| e.reward),
    ("yield_kg_ha", |e| e.yield_kg_ha),
    ("n_applied_kg_ha", |e| e.n_applied_kg_ha),
    ("n_leached_kg_ha", |e| e.n_leached_kg_ha),
];

/// Episodes of a policy on a condition, by training seed.
#[derive(Debug, Clone, Default)]
pub struct Cell {
    pub by_seed: BTreeMap<u64, Vec<Episode>>,
}

impl Cell {
    pub fn mean(&self, f: fn(&Episode) -> f64) -> Option<f64> {
        let all: Vec<f64> = self.by_seed.values().flatten().map(f).collect();
        (!all.is_empty()).then(|| all.iter().sum::<f64>() / all.len() as f64)
    }
    /// The largest value of `f` in any episode of any seed (e.g. the most N of a season).
    pub fn max(&self, f: fn(&Episode) -> f64) -> Option<f64> {
        self.by_seed.values().flatten().map(f).reduce(f64::max)
    }
    fn episodes(&self) -> usize {
        self.by_seed.values().map(|v| v.len()).sum()
    }

    /// Per training seed, the mean of `f` over that seed's episodes.
    pub fn per_seed_mean(&self, f: fn(&Episode) -> f64) -> Vec<(u64, f64)> {
        self.by_seed
            .iter()
            .filter(|(_, eps)| !eps.is_empty())
            .map(|(s, eps)| (*s, eps.iter().map(f).sum::<f64>() / eps.len() as f64))
            .collect()
    }

    /// Whether each seed was evaluated on several seasons (a generated condition).
    fn stochastic(&self) -> bool {
        self.by_seed.values().any(|eps| eps.len() > 1)
    }
}

/// Everything the report reads.
pub struct Results {
    pub resolved: Resolved,
    pub cells: BTreeMap<(String, String), Cell>,
    pub missing: Vec<String>,
    pub unit_seconds: BTreeMap<String, f64>,
    /// Finished units per git commit of the cropcrl that computed them.
    pub unit_commits: BTreeMap<String, usize>,
}

fn read_episodes(path: &Path) -> Result<Vec<Episode>> {
    let mut reader =
        csv::Reader::from_path(path).with_context(|| format!("cannot read {}", path.display()))?;
    let irrigation_column = reader
        .headers()
        .with_context(|| format!("{}: line 1", path.display()))?
        .iter()
        .position(|h| h == "irrigation_mm");
    let mut out = Vec::new();
    for (i, row) in reader.records().enumerate() {
        let row = row.with_context(|| format!("{}: line {}", path.display(), i + 2))?;
        let num = |k: usize, name: &str| -> Result<f64> {
            row.get(k)
                .and_then(|v| v.parse().ok())
                .with_context(|| format!("{}: line {}: bad {name}", path.display(), i + 2))
        };
        out.push(Episode {
            seed: num(1, "seed")? as u64,
            reward: num(2, "reward")?,
            yield_kg_ha: num(3, "yield_kg_ha")?,
            n_applied_kg_ha: num(4, "n_applied_kg_ha")?,
            n_leached_kg_ha: num(5, "n_leached_kg_ha")?,
            irrigation_mm: match irrigation_column {
                Some(k) => num(k, "irrigation_mm")?,
                None => 0.0,
            },
        });
    }
    Ok(out)
}

/// Read every finished evaluation of a results folder.
pub fn load(out: &Path) -> Result<Results> {
    let resolved = Resolved::read(out)?;
    let mut cells: BTreeMap<(String, String), Cell> = BTreeMap::new();
    let mut missing = Vec::new();
    for e in &resolved.plan.evaluations {
        let path = unit_dir(out, &e.unit).join(EPISODES_FILE);
        if !unit_dir(out, &e.unit)
            .join(super::runner::DONE_FILE)
            .is_file()
        {
            if !missing.contains(&e.unit) {
                missing.push(e.unit.clone());
            }
            continue;
        }
        let episodes = read_episodes(&path)?;
        if episodes.is_empty() {
            bail!(
                "unit {} is marked done but {} holds no episodes (emptied?); run the experiment \
                 again after removing {}",
                e.unit,
                path.display(),
                unit_dir(out, &e.unit).display()
            );
        }
        cells
            .entry((e.policy.clone(), e.condition.clone()))
            .or_default()
            .by_seed
            .insert(e.seed, episodes);
    }
    let mut unit_seconds = BTreeMap::new();
    let mut unit_commits = BTreeMap::new();
    for u in &resolved.plan.units {
        let done = unit_dir(out, &u.id).join(super::runner::DONE_FILE);
        if let Ok(text) = std::fs::read_to_string(&done) {
            if let Ok(d) = serde_json::from_str::<super::runner::Done>(&text) {
                *unit_commits
                    .entry(d.provenance.git_commit.clone())
                    .or_default() += 1;
                let kind = match (u.kind, d.reused_from.is_some()) {
                    (_, true) => "reused",
                    (UnitKind::Train, _) => "train",
                    (UnitKind::Crl, _) => "crl",
                    (UnitKind::Evaluate, _) => "evaluate",
                };
                *unit_seconds.entry(kind.to_string()).or_default() += if d.reused_from.is_some() {
                    0.0
                } else {
                    d.seconds
                };
            }
        } else if !missing.contains(&u.id) {
            missing.push(u.id.clone());
        }
    }
    Ok(Results {
        resolved,
        cells,
        missing,
        unit_seconds,
        unit_commits,
    })
}

impl Results {
    pub fn cell(&self, policy: &str, condition: &str) -> Option<&Cell> {
        self.cells.get(&(policy.to_string(), condition.to_string()))
    }

    pub fn mean_reward(&self, policy: &str, condition: &str) -> Option<f64> {
        self.cell(policy, condition)?.mean(|e| e.reward)
    }

    /// Reward of `policy` divided by the reference policy's, on one condition of a figure.
    pub fn normalised(&self, f: &FigureSpec, policy: &str, condition: &str) -> Option<f64> {
        let reference = f.normalise_to.policy_for(condition)?;
        let r = self.mean_reward(reference, condition)?;
        let p = self.mean_reward(policy, condition)?;
        // a share of a loss means nothing: no ratio when the reference earns nothing
        (r > 1e-9).then(|| p / r)
    }

    /// Mean over the figure's conditions of the normalised reward.
    pub fn normalised_mean(&self, f: &FigureSpec, policy: &str) -> Option<f64> {
        let v: Vec<f64> = f
            .conditions
            .iter()
            .map(|c| self.normalised(f, policy, c))
            .collect::<Option<_>>()?;
        Some(v.iter().sum::<f64>() / v.len() as f64)
    }

    /// Paired relative difference (percent) of `policy` from `reference` on one metric,
    /// with its 95 % interval.
    pub fn paired(
        &self,
        policy: &str,
        reference: &str,
        condition: &str,
        f: fn(&Episode) -> f64,
    ) -> Option<Paired> {
        let p = self.cell(policy, condition)?;
        let r = self.cell(reference, condition)?;
        let mut diffs = Vec::new();
        let mut refs = Vec::new();
        for (seed, eps) in &p.by_seed {
            let Some(ref_eps) = r.by_seed.get(seed) else {
                continue;
            };
            for e in eps {
                if let Some(b) = ref_eps.iter().find(|b| b.seed == e.seed) {
                    diffs.push(f(e) - f(b));
                    refs.push(f(b));
                }
            }
        }
        if diffs.is_empty() {
            return None;
        }
        let d = Interval::of(&diffs);
        let ref_mean = refs.iter().sum::<f64>() / refs.len() as f64;
        let pct = |x: f64| 100.0 * x / ref_mean;
        Some(Paired {
            pairs: diffs.len(),
            policy_mean: ref_mean + d.mean,
            reference_mean: ref_mean,
            pct: pct(d.mean),
            ci_low_pct: pct(d.ci95_low).min(pct(d.ci95_high)),
            ci_high_pct: pct(d.ci95_low).max(pct(d.ci95_high)),
        })
    }
}

impl Results {
    /// Per training seed, the paired relative difference (percent) of `policy` from
    /// `reference` over that seed's episodes: the spread of Tables 3-4 over trainings.
    pub fn paired_by_seed(
        &self,
        policy: &str,
        reference: &str,
        condition: &str,
        f: fn(&Episode) -> f64,
    ) -> Option<SeedSummary> {
        let p = self.cell(policy, condition)?;
        let r = self.cell(reference, condition)?;
        let per_seed = p
            .by_seed
            .iter()
            .filter_map(|(seed, eps)| {
                let ref_eps = r.by_seed.get(seed)?;
                let pairs: Vec<(f64, f64)> = eps
                    .iter()
                    .filter_map(|e| {
                        let b = ref_eps.iter().find(|b| b.seed == e.seed)?;
                        Some((f(e) - f(b), f(b)))
                    })
                    .collect();
                let n = pairs.len() as f64;
                let d = pairs.iter().map(|(d, _)| d).sum::<f64>() / n;
                let base = pairs.iter().map(|(_, b)| b).sum::<f64>() / n;
                let pct = 100.0 * d / base;
                (!pairs.is_empty() && pct.is_finite()).then_some((*seed, pct))
            })
            .collect();
        SeedSummary::of(per_seed)
    }
}

#[derive(Debug, Clone, Copy, Serialize)]
pub struct Paired {
    pub pairs: usize,
    pub policy_mean: f64,
    pub reference_mean: f64,
    pub pct: f64,
    pub ci_low_pct: f64,
    pub ci_high_pct: f64,
}

fn fmt(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.digits$}"),
        _ => "n/a".into(),
    }
}

fn pct_text(p: &Paired) -> String {
    if p.pct.is_finite() {
        format!(
            "{:+.2} % [{:+.2}, {:+.2}]",
            p.pct, p.ci_low_pct, p.ci_high_pct
        )
    } else {
        "n/a (reference is 0)".into()
    }
}

/// Every policy and baseline of the spec, in spec order.
fn all_policies(res: &Results) -> Vec<String> {
    let spec = &res.resolved.spec;
    spec.policies
        .iter()
        .map(|p| p.name.clone())
        .chain(spec.evaluation.baselines.iter().cloned())
        .collect()
}

/// What a report wrote.
pub struct Written {
    pub dir: PathBuf,
    pub report_md: PathBuf,
    pub missing_units: usize,
    /// Every file written.
    pub files: Vec<PathBuf>,
}

/// Writes `<name>.csv|md|svg` of a figure or table; returns its section of report.md.
fn save_figure(
    save: &mut impl FnMut(&str, &str) -> Result<()>,
    name: &str,
    title: &str,
    csv: &str,
    table: &str,
    svg: &str,
) -> Result<String> {
    save(&format!("{name}.csv"), csv)?;
    save(&format!("{name}.md"), table)?;
    save(&format!("{name}.svg"), svg)?;
    Ok(format!(
        "## {title} ({name})\n\n![{name}]({name}.svg)\n\n{table}"
    ))
}

/// Write the report of a results folder into `<out>/report/`.
pub fn write(out: &Path) -> Result<Written> {
    let res = load(out)?;
    let dir = out.join(REPORT_DIR);
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut files = Vec::new();
    let mut save = |name: &str, text: &str| -> Result<()> {
        let p = dir.join(name);
        write_atomic(&p, text.as_bytes(), true)?;
        files.push(p);
        Ok(())
    };
    let spec = &res.resolved.spec;
    let mut md = header(&res);
    let (csv, table, by_seed) = policies_table(&res);
    save("policies.csv", &csv)?;
    save("policies.md", &table)?;
    save("policies_seeds.csv", &by_seed)?;
    md.push_str("## Every policy on every condition\n\n");
    md.push_str(&seeds_note(&res));
    md.push_str(&table);
    md.push_str(&baseline_check(&res));
    for f in &spec.report.figures {
        let out = figure(&res, f)?;
        for (name, text) in &out.files {
            save(name, text)?;
        }
        md.push_str(&out.section);
    }
    for t in &spec.report.tables {
        let (csv, table, svg) = paired_table(&res, t)?;
        md.push_str(&save_figure(
            &mut save, &t.name, &t.title, &csv, &table, &svg,
        )?);
    }
    md.push_str(&crl_matrices(out, &res));
    md.push_str(&timings(out, &res));
    save("report.md", &md)?;
    Ok(Written {
        report_md: dir.join("report.md"),
        dir,
        missing_units: res.missing.len(),
        files,
    })
}

fn header(res: &Results) -> String {
    let r = &res.resolved;
    let mut md = format!(
        "# {} (paper Section {})\n\n{}\n\n",
        r.spec.experiment.title, r.spec.experiment.section, r.spec.experiment.description
    );
    let _ = writeln!(
        md,
        "- spec: `{}`, profile **{}** ({} episodes for a single task or a sequence's first task, {} per later task; training seeds {:?}; {} episodes per generated condition)",
        r.spec_file,
        r.profile_name,
        r.profile.first_task_episodes,
        r.profile.later_task_episodes,
        r.profile.seeds,
        r.profile.wgen_eval_episodes
    );
    let _ = writeln!(
        md,
        "- weather: {}",
        match &r.data_dir {
            Some(d) => format!("real DSSAT files of `{d}`"),
            None => "embedded defaults (generated Ames seasons stand in for the real years)".into(),
        }
    );
    for (k, s) in &r.years {
        let _ = writeln!(md, "  - year {k}: {s}");
    }
    if !res.missing.is_empty() {
        let _ = writeln!(
            md,
            "- **incomplete**: {} units are not finished (other shards still running, or failed): {}",
            res.missing.len(),
            res.missing.join(", ")
        );
    }
    md.push('\n');
    md
}

/// `policies.csv` and its Markdown table: per policy and condition the means over seeds and
/// episodes, with the reward's 95 % interval over training seeds and, on generated conditions,
/// over seeds x seasons; `policies_seeds.csv`: every learned policy's means per seed.
fn policies_table(res: &Results) -> (String, String, String) {
    let spec = &res.resolved.spec;
    let mut csv = String::from(
        "policy,condition,episodes,reward,yield_kg_ha,n_applied_kg_ha,n_leached_kg_ha,\
         seeds,reward_ci95_seeds_low,reward_ci95_seeds_high,\
         reward_ci95_seeds_seasons_low,reward_ci95_seeds_seasons_high,irrigation_mm,\
         n_applied_max_kg_ha\n",
    );
    let mut by_seed = String::from(
        "policy,condition,seed,episodes,reward,yield_kg_ha,n_applied_kg_ha,n_leached_kg_ha,\
         irrigation_mm,n_applied_max_kg_ha\n",
    );
    let water = irrigates(res);
    let mut md = String::from(
        "| policy | condition | episodes | reward | reward 95 % CI over seeds | reward per seed | reward 95 % CI over seeds x seasons | yield kg/ha | N kg/ha | most N kg/ha in a season | leached kg/ha |",
    );
    md.push_str(if water {
        " water mm |\n|---|---|---:|---:|---|---|---|---:|---:|---:|---:|---:|\n"
    } else {
        "\n|---|---|---:|---:|---|---|---|---:|---:|---:|---:|\n"
    });
    for p in all_policies(res) {
        let trained = res.is_trained(&p);
        for c in &spec.evaluation.conditions {
            let Some(cell) = res.cell(&p, c) else {
                continue;
            };
            let m: Vec<Option<f64>> = METRICS.iter().map(|(_, f)| cell.mean(*f)).collect();
            let seeds = SeedSummary::of(cell.per_seed_mean(|e| e.reward)).filter(|_| trained);
            let pooled = pooled_reward_interval(cell, trained);
            let (seed_lo, seed_hi) = seeds.as_ref().map(|s| s.ci_fields(4)).unwrap_or_default();
            let (pool_lo, pool_hi) = pooled
                .map(|(lo, hi)| (format!("{lo:.4}"), format!("{hi:.4}")))
                .unwrap_or_default();
            let _ = writeln!(
                csv,
                "{p},{c},{},{},{},{},{},{},{seed_lo},{seed_hi},{pool_lo},{pool_hi},{},{}",
                cell.episodes(),
                fmt(m[0], 4),
                fmt(m[1], 1),
                fmt(m[2], 1),
                fmt(m[3], 3),
                seeds.as_ref().map_or(0, |s| s.seeds()),
                fmt(cell.mean(|e| e.irrigation_mm), 1),
                fmt(cell.max(|e| e.n_applied_kg_ha), 1),
            );
            let (seed_ci, per_seed) = match &seeds {
                Some(s) => (s.interval_text(2), s.per_seed_text(2)),
                None => ("baseline: not trained".into(), "-".into()),
            };
            let pooled_text = match (pooled, cell.stochastic()) {
                (Some((lo, hi)), _) => format!("[{lo:.2}, {hi:.2}]"),
                (None, true) => "n/a".into(),
                (None, false) => "- (one fixed season)".into(),
            };
            let _ = write!(
                md,
                "| {p} | {c} | {} | {} | {seed_ci} | {per_seed} | {pooled_text} | {} | {} | {} | {} |",
                cell.episodes(),
                fmt(m[0], 2),
                fmt(m[1], 0),
                fmt(m[2], 1),
                fmt(cell.max(|e| e.n_applied_kg_ha), 0),
                fmt(m[3], 2)
            );
            if water {
                let _ = write!(md, " {} |", fmt(cell.mean(|e| e.irrigation_mm), 0));
            }
            md.push('\n');
            if trained {
                for (seed, eps) in &cell.by_seed {
                    let mean = |f: Metric| eps.iter().map(f).sum::<f64>() / eps.len() as f64;
                    let _ = writeln!(
                        by_seed,
                        "{p},{c},{seed},{},{:.4},{:.1},{:.1},{:.3},{:.1},{:.1}",
                        eps.len(),
                        mean(METRICS[0].1),
                        mean(METRICS[1].1),
                        mean(METRICS[2].1),
                        mean(METRICS[3].1),
                        mean(|e| e.irrigation_mm),
                        eps.iter()
                            .map(|e| e.n_applied_kg_ha)
                            .fold(f64::MIN, f64::max)
                    );
                }
            }
        }
    }
    md.push('\n');
    (csv, md, by_seed)
}

/// Whether any policy or baseline of the experiment applied water (the tables then show it).
fn irrigates(res: &Results) -> bool {
    res.cells
        .values()
        .flat_map(|c| c.by_seed.values().flatten())
        .any(|e| e.irrigation_mm > 0.0)
}

/// The reward's 95 % interval over every evaluation episode of a generated condition (seeds
/// x seasons, taken as independent draws; a baseline's seasons once, as it is not trained);
/// `None` on a fixed season.
fn pooled_reward_interval(cell: &Cell, trained: bool) -> Option<(f64, f64)> {
    if !cell.stochastic() {
        return None;
    }
    let rewards: Vec<f64> = if trained {
        cell.by_seed.values().flatten().map(|e| e.reward).collect()
    } else {
        let first = cell.by_seed.values().next()?;
        first.iter().map(|e| e.reward).collect()
    };
    t_interval(&rewards)
}

/// What the means and intervals of the report are over.
fn seeds_note(res: &Results) -> String {
    let seeds = &res.resolved.profile.seeds;
    let intervals = if seeds.len() > 1 {
        format!(
            "Intervals over training seeds are Student-t 95 % intervals of the mean of the {} \
             per-seed values ({} degrees of freedom).",
            seeds.len(),
            seeds.len() - 1
        )
    } else {
        "One training seed (n = 1, no interval): every value is one training's.".to_string()
    };
    format!(
        "Mean over training seeds {seeds:?} and evaluation episodes; reward is the paper's \
         Eq. 2. {intervals} On a generated condition (several seasons per seed) the interval \
         over seeds x seasons takes every episode as an independent draw. Baselines are not \
         trained: one value, the same for every seed. Each learned policy's means per seed: \
         `policies_seeds.csv`.\n\n"
    )
}

/// Whether learning pays: none < farmer <= oracle on every condition.
fn baseline_check(res: &Results) -> String {
    let spec = &res.resolved.spec;
    let find = |prefix: &str| {
        spec.evaluation
            .baselines
            .iter()
            .find(|b| b.starts_with(prefix))
            .cloned()
    };
    let (Some(none), Some(farmer), Some(oracle)) = (find("none"), find("farmer"), find("oracle"))
    else {
        return String::new();
    };
    let mut md = format!("Baseline ordering `{none}` < `{farmer}` <= `{oracle}` (reward):\n\n");
    for c in &spec.evaluation.conditions {
        let r = |p: &str| res.mean_reward(p, c);
        if let (Some(a), Some(b), Some(o)) = (r(&none), r(&farmer), r(&oracle)) {
            let ok = a < b && b <= o + 1e-9;
            let _ = writeln!(
                md,
                "- {c}: {a:.1} < {b:.1} <= {o:.1}: {}",
                if ok { "holds" } else { "**does not hold**" }
            );
        }
    }
    md.push('\n');
    md
}

/// The files of one figure (name, text) and its section of report.md.
struct FigureOut {
    files: Vec<(String, String)>,
    section: String,
}

/// A figure under the paper's normalisation and, beside it, the oracle's: `<name>.csv` (both,
/// one row per condition and policy), `<name>_seeds.csv` (per training seed), `<name>.md`,
/// `<name>.svg` (paper's) and `<name>_oracle.svg`, and the comparison with the paper.
fn figure(res: &Results, f: &FigureSpec) -> Result<FigureOut> {
    let norms = Normalisation::of_figure(res, f);
    let mut files = vec![
        (format!("{}.csv", f.name), figure_csv(res, f)),
        (format!("{}_seeds.csv", f.name), figure_seeds_csv(res, f)),
        (format!("{}_claims.csv", f.name), claims_csv(res, f)?),
    ];
    let mut section = format!("## {} ({})\n\n", f.title, f.name);
    let mut tables = String::new();
    for n in &norms {
        let stem = n.stem(&f.name);
        let table = figure_table(res, f, n);
        files.push((format!("{stem}.svg"), figure_svg(res, f, n)?));
        let _ = write!(section, "![{stem}]({stem}.svg)\n\n{table}");
        tables.push_str(&table);
    }
    if oracle_baseline(res).is_none() {
        section.push_str(
            "No oracle baseline in this spec's evaluation: no normalisation to the oracle.\n\n",
        );
    }
    files.push((format!("{}.md", f.name), tables));
    section.push_str(&figure_comparison(res, f));
    Ok(FigureOut { files, section })
}

/// One row per condition and policy: the paper's normalisation (the first six columns) and
/// the oracle's, each with its 95 % interval over training seeds (empty for a baseline or a
/// single seed).
fn figure_csv(res: &Results, f: &FigureSpec) -> String {
    let paper = Normalisation::paper(f);
    let oracle = oracle_baseline(res).map(|o| Normalisation::oracle(f, &o));
    let mut csv = String::from(
        "condition,policy,reward,reference,reference_reward,normalised,\
         seeds,normalised_ci95_low,normalised_ci95_high,\
         oracle,oracle_reward,normalised_to_oracle,\
         normalised_to_oracle_ci95_low,normalised_to_oracle_ci95_high\n",
    );
    for p in &f.policies {
        let trained = res.is_trained(p);
        for c in &f.conditions {
            let reference = paper.reference(c).unwrap_or_default();
            let seeds = |n: &Normalisation| res.normalised_seeds(n, p, c).filter(|_| trained);
            let ci =
                |s: &Option<SeedSummary>| s.as_ref().map(|s| s.ci_fields(4)).unwrap_or_default();
            let paper_seeds = seeds(&paper);
            let (lo, hi) = ci(&paper_seeds);
            let _ = write!(
                csv,
                "{c},{p},{},{reference},{},{},{},{lo},{hi},",
                fmt(res.mean_reward(p, c), 4),
                fmt(res.mean_reward(reference, c), 4),
                fmt(res.normalised_by(&paper, p, c), 4),
                trained_seeds(res, p, c),
            );
            match &oracle {
                Some(o) => {
                    let name = o.reference(c).unwrap_or_default();
                    let (olo, ohi) = ci(&seeds(o));
                    let _ = writeln!(
                        csv,
                        "{name},{},{},{olo},{ohi}",
                        fmt(res.mean_reward(name, c), 4),
                        fmt(res.normalised_by(o, p, c), 4),
                    );
                }
                None => csv.push_str(",,,,\n"),
            }
        }
    }
    csv
}

/// How many training seeds evaluated a learned policy on a condition (0 for a baseline).
fn trained_seeds(res: &Results, policy: &str, condition: &str) -> usize {
    match res.cell(policy, condition) {
        Some(cell) if res.is_trained(policy) => cell.per_seed_mean(|e| e.reward).len(),
        _ => 0,
    }
}

/// Each learned policy's normalised reward per training seed (both normalisations).
fn figure_seeds_csv(res: &Results, f: &FigureSpec) -> String {
    let paper = Normalisation::paper(f);
    let oracle = oracle_baseline(res).map(|o| Normalisation::oracle(f, &o));
    let mut csv = String::from("condition,policy,seed,reward,normalised,normalised_to_oracle\n");
    for p in f.policies.iter().filter(|p| res.is_trained(p)) {
        for c in &f.conditions {
            let Some(cell) = res.cell(p, c) else {
                continue;
            };
            let by = |n: Option<&Normalisation>| -> BTreeMap<u64, f64> {
                n.and_then(|n| res.normalised_seeds(n, p, c))
                    .map(|s| s.per_seed.into_iter().collect())
                    .unwrap_or_default()
            };
            let (paper_by, oracle_by) = (by(Some(&paper)), by(oracle.as_ref()));
            for (seed, reward) in cell.per_seed_mean(|e| e.reward) {
                let v = |m: &BTreeMap<u64, f64>| fmt(m.get(&seed).copied(), 4);
                let _ = writeln!(
                    csv,
                    "{c},{p},{seed},{reward:.4},{},{}",
                    v(&paper_by),
                    v(&oracle_by)
                );
            }
        }
    }
    csv
}

/// A cell of a figure's table: the mean, its interval over seeds and each seed's value.
fn seed_cell(mean: Option<f64>, seeds: Option<&SeedSummary>) -> String {
    match seeds {
        Some(s) if s.seeds() > 1 => format!(
            "{} {}<br>{}",
            fmt(mean, 3),
            s.interval_text(3),
            s.per_seed_text(3)
        ),
        _ => fmt(mean, 3),
    }
}

fn figure_table(res: &Results, f: &FigureSpec, n: &Normalisation) -> String {
    let seeds = res.resolved.profile.seeds.len();
    let how = if seeds > 1 {
        format!(
            "the mean over {seeds} training seeds, its 95 % interval over seeds \
             (Student t) and every seed's value; baselines are not trained (one value)"
        )
    } else {
        "one training seed's value (n = 1, no interval)".to_string()
    };
    let mut md = format!("{}. Each cell: {how}.\n\n| policy |", n.describe(f));
    for c in &f.conditions {
        let _ = write!(md, " {c} |");
    }
    md.push_str(" mean |\n|---|");
    md.push_str(&"---:|".repeat(f.conditions.len() + 1));
    md.push('\n');
    for p in &f.policies {
        let trained = res.is_trained(p);
        let _ = write!(md, "| {p} |");
        for c in &f.conditions {
            let s = res.normalised_seeds(n, p, c).filter(|_| trained);
            let _ = write!(
                md,
                " {} |",
                seed_cell(res.normalised_by(n, p, c), s.as_ref())
            );
        }
        let mean = res.normalised_mean_seeds(n, p, &f.conditions);
        let _ = writeln!(
            md,
            " {} |",
            seed_cell(
                mean.as_ref().map(|s| s.mean),
                mean.as_ref().filter(|_| trained)
            )
        );
    }
    md.push('\n');
    md
}

/// Bars of the means, each training seed as a point over its bar, the seeds' 95 % interval
/// as a whisker.
fn figure_svg(res: &Results, f: &FigureSpec, n: &Normalisation) -> Result<String> {
    let series: Vec<Series> = f
        .policies
        .iter()
        .map(|p| {
            let trained = res.is_trained(p);
            let seeds: Vec<Option<SeedSummary>> = f
                .conditions
                .iter()
                .map(|c| res.normalised_seeds(n, p, c).filter(|_| trained))
                .collect();
            Series {
                name: p.clone(),
                values: f
                    .conditions
                    .iter()
                    .map(|c| res.normalised_by(n, p, c))
                    .collect(),
                points: seeds
                    .iter()
                    .map(|s| s.as_ref().map(|s| s.values()).unwrap_or_default())
                    .collect(),
                intervals: seeds
                    .iter()
                    .map(|s| s.as_ref().and_then(|s| s.ci95))
                    .collect(),
            }
        })
        .collect();
    let title = match (n.own, n.kind) {
        (true, _) => f.title.clone(),
        (false, NormKind::Paper) => format!("{} (the paper's normalisation)", f.title),
        (false, NormKind::Oracle) => format!("{} (normalised to the oracle)", f.title),
    };
    grouped_bars(&title, n.y_desc(), &f.conditions, &series, Some(1.0))
}

/// The figure's published numbers and stated orderings next to ours (the paper's
/// normalisation), with the spread over training seeds.
fn figure_comparison(res: &Results, f: &FigureSpec) -> String {
    let paper = Normalisation::paper(f);
    let mut md = String::new();
    if !f.published.is_empty() {
        md.push_str(
            "Paper vs ours (on the figure's own normalisation):\n\n| what | paper | ours | verdict | ours: 95 % CI over seeds | per seed | paper inside our CI |\n|---|---:|---:|---|---|---|---|\n",
        );
        for p in &f.published {
            let ours = res
                .normalised(f, &p.policy, &p.condition)
                .and_then(|a| match &p.minus {
                    Some(b) => res.normalised(f, b, &p.condition).map(|b| a - b),
                    None => Some(a),
                });
            let what = match &p.minus {
                Some(b) => format!("{} - {} in {}", p.policy, b, p.condition),
                None => format!("{} in {}", p.policy, p.condition),
            };
            let seeds = published_seeds(res, &paper, p);
            let (ci, per_seed, inside) = match &seeds {
                Some(s) => (
                    s.interval_text(3),
                    s.per_seed_text(3),
                    match s.ci95 {
                        Some((lo, hi)) if (lo..=hi).contains(&p.value) => "yes",
                        Some(_) => "**no**",
                        None => "-",
                    },
                ),
                None => ("n/a".into(), "n/a".into(), "-"),
            };
            let _ = writeln!(
                md,
                "| {what} ({}) | {:.3} | {} | {} | {ci} | {per_seed} | {inside} |",
                p.source,
                p.value,
                fmt(ours, 3),
                verdict(p.value, ours, p.minus.is_some())
            );
        }
        md.push('\n');
    }
    if !f.claim.is_empty() {
        md.push_str(
            "Orderings the paper states (on the figure's own normalisation; a claim holds on every seed, on the mean only, or not; the interval is that of the per-seed difference):\n\n| claim | source | ours | difference: mean, 95 % CI over seeds | per seed | holds here |\n|---|---|---|---|---|---|\n",
        );
        for c in &f.claim {
            let (a, b, _) = claim_outcome(res, f, c);
            let diff = claim_seeds(res, f, c);
            let (ci, per_seed, holds) = match &diff {
                Some(d) => (
                    format!("{:+.3} {}", d.mean, d.interval_text(3)),
                    d.per_seed_text(3),
                    holds_text(d),
                ),
                None => ("n/a".into(), "n/a".into(), "n/a".into()),
            };
            let _ = writeln!(
                md,
                "| {} > {} on {} | {} | {} vs {} | {ci} | {per_seed} | {holds} |",
                c.better,
                c.than,
                c.on,
                c.source,
                fmt(a, 3),
                fmt(b, 3)
            );
        }
        md.push('\n');
    }
    md
}

/// A published value's counterpart per training seed (a gap: paired by seed).
fn published_seeds(res: &Results, n: &Normalisation, p: &Published) -> Option<SeedSummary> {
    let a = res.normalised_seeds(n, &p.policy, &p.condition)?;
    match &p.minus {
        Some(b) => paired_difference(&a, &res.normalised_seeds(n, b, &p.condition)?),
        None => Some(a),
    }
}

/// A claim's per-seed differences `better - than` (normalised as the figure).
pub fn claim_seeds(res: &Results, f: &FigureSpec, c: &Claim) -> Option<SeedSummary> {
    let n = Normalisation::paper(f);
    let value = |p: &str| {
        if c.on == "mean" {
            res.normalised_mean_seeds(&n, p, &f.conditions)
        } else {
            res.normalised_seeds(&n, p, &c.on)
        }
    };
    paired_difference(&value(&c.better)?, &value(&c.than)?)
}

/// Every claim of a figure with its verdict over seeds (`holds`: every_seed, mean, no, or
/// empty when a value is missing).
fn claims_csv(res: &Results, f: &FigureSpec) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "better",
        "than",
        "on",
        "source",
        "better_value",
        "than_value",
        "difference",
        "difference_ci95_low",
        "difference_ci95_high",
        "seeds",
        "seeds_holding",
        "holds",
    ])?;
    for c in &f.claim {
        let (a, b, _) = claim_outcome(res, f, c);
        let d = claim_seeds(res, f, c);
        let (lo, hi) = d.as_ref().map(|d| d.ci_fields(4)).unwrap_or_default();
        let seeds = d.as_ref().map_or(0, |d| d.seeds());
        let holding = d
            .as_ref()
            .map_or(0, |d| d.per_seed.iter().filter(|(_, v)| *v > 0.0).count());
        let difference = d.as_ref().map(|d| d.mean);
        w.write_record([
            c.better.clone(),
            c.than.clone(),
            c.on.clone(),
            c.source.clone(),
            fmt(a, 4),
            fmt(b, 4),
            fmt(difference, 4),
            lo,
            hi,
            seeds.to_string(),
            holding.to_string(),
            d.as_ref()
                .map_or(String::new(), |d| Holds::of(d).key().to_string()),
        ])?;
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

/// A claim's two normalised values (`better`, `than`) and whether it holds (`None` when a
/// value is missing).
pub fn claim_outcome(
    res: &Results,
    f: &FigureSpec,
    c: &Claim,
) -> (Option<f64>, Option<f64>, Option<bool>) {
    let value = |p: &str| {
        if c.on == "mean" {
            res.normalised_mean(f, p)
        } else {
            res.normalised(f, p, &c.on)
        }
    };
    let (a, b) = (value(&c.better), value(&c.than));
    let holds = a.zip(b).map(|(a, b)| a > b);
    (a, b, holds)
}

/// Agreement of one number with the paper's: within 0.05 (5 points of normalised reward).
pub fn verdict(paper: f64, ours: Option<f64>, is_gap: bool) -> String {
    let Some(ours) = ours.filter(|v| v.is_finite()) else {
        return "not computed".into();
    };
    let diff = ours - paper;
    if diff.abs() <= 0.05 {
        "agrees (within 0.05)".into()
    } else if is_gap && ours.signum() == paper.signum() {
        format!("same sign, size differs by {diff:+.3}")
    } else if is_gap {
        "opposite sign".into()
    } else {
        format!("differs by {diff:+.3}")
    }
}

fn paired_table(res: &Results, t: &TableSpec) -> Result<(String, String, String)> {
    let mut csv = String::from(
        "condition,metric,pairs,policy_mean,reference_mean,relative_pct,ci95_low_pct,ci95_high_pct,paper_pct,\
         seeds,seed_ci95_low_pct,seed_ci95_high_pct\n",
    );
    let mut md = format!(
        "Relative difference of `{}` from `{}` (not normalised: a percentage of `{}`'s mean; \
         paired by training seed and season), ours / paper. The interval in the four metric \
         columns is the Student-t 95 % interval over every seeds x seasons pair; the last \
         column gives the reward's difference per training seed and its interval over seeds{}:\n\n\
         | condition | reward | corn yield | N inputs | nitrate leaching | reward sign vs paper | reward over training seeds |\n|---|---|---|---|---|---|---|\n",
        t.policy,
        t.relative_to,
        t.relative_to,
        if res.resolved.profile.seeds.len() > 1 {
            ""
        } else {
            " (one training seed: n = 1, no interval)"
        }
    );
    let mut ours_reward = Vec::new();
    let mut paper_reward = Vec::new();
    let mut seed_points = Vec::new();
    for c in &t.conditions {
        let published = t.published.iter().find(|r| &r.condition == c);
        let paper_values = published.map(|r| [r.reward_pct, r.yield_pct, r.n_pct, r.leaching_pct]);
        let _ = write!(md, "| {c} |");
        let mut reward_pct = None;
        for (k, (name, f)) in METRICS.iter().enumerate() {
            let p = res.paired(&t.policy, &t.relative_to, c, *f);
            let paper = paper_values.map(|v| v[k]);
            let seeds = res.paired_by_seed(&t.policy, &t.relative_to, c, *f);
            if let Some(p) = &p {
                let (lo, hi) = seeds.as_ref().map(|s| s.ci_fields(3)).unwrap_or_default();
                let _ = writeln!(
                    csv,
                    "{c},{name},{},{:.4},{:.4},{},{},{},{},{},{lo},{hi}",
                    p.pairs,
                    p.policy_mean,
                    p.reference_mean,
                    fmt(Some(p.pct), 3),
                    fmt(Some(p.ci_low_pct), 3),
                    fmt(Some(p.ci_high_pct), 3),
                    fmt(paper, 2),
                    seeds.as_ref().map_or(0, |s| s.seeds()),
                );
                if k == 0 && p.pct.is_finite() {
                    reward_pct = Some((p.pct, p.ci_low_pct, p.ci_high_pct));
                }
            }
            let _ = write!(
                md,
                " {} / {} |",
                p.as_ref().map(pct_text).unwrap_or_else(|| "n/a".into()),
                paper
                    .map(|v| format!("{v:+.2} %"))
                    .unwrap_or_else(|| "-".into())
            );
        }
        let paper_r = paper_values.map(|v| v[0]);
        let sign = match (reward_pct, paper_r) {
            (Some((m, lo, hi)), Some(pr)) => {
                let same = (m >= 0.0) == (pr >= 0.0);
                let sig = lo > 0.0 || hi < 0.0;
                format!(
                    "{}{}",
                    if same { "same" } else { "opposite" },
                    if sig { "" } else { " (our CI includes 0)" }
                )
            }
            _ => "-".into(),
        };
        let by_seed = res.paired_by_seed(&t.policy, &t.relative_to, c, METRICS[0].1);
        let seeds_text = by_seed.as_ref().map_or("n/a".into(), |s| {
            format!(
                "{:+.2} % {}<br>{}",
                s.mean,
                s.interval_text(2),
                s.per_seed_text(2)
            )
        });
        let _ = writeln!(md, " {sign} | {seeds_text} |");
        ours_reward.push(reward_pct);
        paper_reward.push(paper_r);
        seed_points.push(by_seed.map(|s| s.values()).unwrap_or_default());
    }
    md.push('\n');
    let svg = bars_with_intervals(
        &format!("{} (reward, % of {})", t.title, t.relative_to),
        "reward difference, %",
        &t.conditions,
        &ours_reward,
        &paper_reward,
        &seed_points,
    )?;
    Ok((csv, md, svg))
}

/// The accuracy matrix R[i][j] of each finished continual-learning unit.
fn crl_matrices(out: &Path, res: &Results) -> String {
    let mut md = String::new();
    for u in &res.resolved.plan.units {
        if u.kind != UnitKind::Crl {
            continue;
        }
        let path = unit_home(out, &u.id).join("run").join("matrix.csv");
        let Ok(mut reader) = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_path(&path)
        else {
            continue;
        };
        if md.is_empty() {
            md.push_str("## Continual-learning sequences: R[i][j] (reward on task j after training task i)\n\n");
        }
        let _ = writeln!(md, "`{}`:\n", u.id);
        for (i, record) in reader.records().enumerate() {
            let Ok(record) = record else { break };
            let cells: Vec<&str> = record.iter().collect();
            let _ = writeln!(md, "| {} |", cells.join(" | "));
            if i == 0 {
                let _ = writeln!(md, "|{}", "---|".repeat(cells.len()));
            }
        }
        md.push('\n');
    }
    md
}

fn timings(out: &Path, res: &Results) -> String {
    let mut md = String::from("## Compute\n\n");
    for (kind, s) in &res.unit_seconds {
        let _ = writeln!(md, "- {kind} units: {s:.0} s in total");
    }
    if res.unit_commits.len() > 1 {
        let list: Vec<String> = res
            .unit_commits
            .iter()
            .map(|(commit, n)| format!("{commit} ({n} units)"))
            .collect();
        let _ = writeln!(
            md,
            "- **the units were computed by {} versions of cropcrl**: {}",
            res.unit_commits.len(),
            list.join(", ")
        );
    } else if let Some(commit) = res.unit_commits.keys().next() {
        let _ = writeln!(md, "- every unit computed by cropcrl {commit}");
    }
    if let Ok(entries) = std::fs::read_dir(out.join("runs")) {
        let mut rows: Vec<String> = entries
            .flatten()
            .filter_map(|e| {
                let text = std::fs::read_to_string(e.path()).ok()?;
                let v: serde_json::Value = serde_json::from_str(&text).ok()?;
                Some(format!(
                    "- last `cropcrl run` of {}: {:.0} s wall, {} units run, {} skipped, {} jobs, git {}",
                    v["shard"].as_str()?,
                    v["wall_s"].as_f64()?,
                    v["units_run"].as_array()?.len(),
                    v["units_skipped"].as_u64()?,
                    v["jobs"].as_u64()?,
                    v["provenance"]["git_commit"].as_str()?
                ))
            })
            .collect();
        rows.sort();
        for r in rows {
            let _ = writeln!(md, "{r}");
        }
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A folder written before the water columns existed reads as no water; a new one reads
    /// its water; a broken water field names the file and line.
    #[test]
    fn episodes_read_with_and_without_the_water_columns() {
        let tmp = tempfile::tempdir().unwrap();
        let old = tmp.path().join("old.csv");
        std::fs::write(
            &old,
            "task,seed,reward,yield_kg_ha,n_applied_kg_ha,n_leached_kg_ha,applications,status\n\
             t,3,10.5,9000,120,4.5,20:120,matured\n",
        )
        .unwrap();
        let e = read_episodes(&old).unwrap();
        assert_eq!((e[0].seed, e[0].irrigation_mm), (3, 0.0));
        let new = tmp.path().join("new.csv");
        let row = "t,3,10.5,9000,120,4.5,20:120,matured";
        let header = super::super::runner::EPISODES_HEADER;
        std::fs::write(&new, format!("{header}\n{row},75.000,30:40;41:35\n")).unwrap();
        assert_eq!(read_episodes(&new).unwrap()[0].irrigation_mm, 75.0);
        std::fs::write(&new, format!("{header}\n{row},lots,30:40\n")).unwrap();
        let err = format!("{:#}", read_episodes(&new).unwrap_err());
        assert!(err.contains("new.csv: line 2: bad irrigation_mm"), "{err}");
    }

    #[test]
    fn verdicts_compare_within_five_points() {
        assert_eq!(verdict(0.66, Some(0.70), false), "agrees (within 0.05)");
        assert_eq!(verdict(0.66, Some(0.80), false), "differs by +0.140");
        assert_eq!(
            verdict(0.265, Some(0.1), true),
            "same sign, size differs by -0.165"
        );
        assert_eq!(verdict(0.265, Some(-0.1), true), "opposite sign");
        assert_eq!(verdict(0.5, None, false), "not computed");
    }
}
