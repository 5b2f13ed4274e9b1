//! `cropcrl demo`: the README's main job. The continual-learning story on embedded defaults:
//! a policy learned for today's climate against one that keeps learning when a hot, dry
//! season comes (the experiment `experiments/demo.toml`, built in), in minutes, with progress,
//! ending with where its report and figures are. `--n-response` runs the first, seconds-long
//! demo of the nitrogen response instead.

use crate::experiment::report::{self, Results};
use crate::experiment::runner::{self, RunOptions};
use crate::experiment::shard::Shard;
use crate::experiment::spec::Spec;
use crate::experiment::stats::{holds_text, Holds};
use anyhow::{bail, Result};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The demo experiment, built into the binary (a fresh clone needs no file).
pub const DEMO_SPEC: &str = include_str!("../../../../experiments/demo.toml");

/// The demo experiment, or the N-response demo (the options of `cropcrl demo`, whose help
/// explains each: [`crate::cli::DemoArgs`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DemoRequest {
    /// Output folder.
    pub out: PathBuf,
    /// Replace the results in `out`.
    pub force: bool,
    /// Budget: demo (minutes), smoke (seconds), quick, paper.
    pub profile: String,
    /// Units run at the same time (default: the profile's).
    pub jobs: Option<usize>,
    /// Training seeds (default: the profile's, 0). Every learned policy is trained once per
    /// seed and the shares are means over the seeds (one seed is a sample).
    pub training_seeds: Option<Vec<u64>>,
    /// The N-response demo instead: yield and profit vs N at planting under two climates.
    pub n_response: bool,
    /// N-response demo: generated seasons per climate (the same seeds in both), 1..=2000.
    pub seasons: u32,
    /// N-response demo: the changed climate, applied to the generator's monthly statistics.
    pub scenario: String,
    /// N-response demo: first seed; season k uses seed + k.
    pub seed: u64,
}

impl Default for DemoRequest {
    /// The defaults (those `cropcrl demo` shows): the demo experiment at its own profile into
    /// cropcrl-demo/.
    fn default() -> Self {
        DemoRequest {
            out: PathBuf::from("cropcrl-demo"),
            force: false,
            profile: "demo".into(),
            jobs: None,
            training_seeds: None,
            n_response: false,
            seasons: 30,
            scenario: "t+2,p-35".into(),
            seed: 1,
        }
    }
}

pub fn run(args: DemoRequest) -> Result<()> {
    if args.n_response {
        return super::demo_n_response::run(super::demo_n_response::NResponseArgs {
            seasons: args.seasons,
            scenario: args.scenario,
            seed: args.seed,
            out: args.out,
            force: args.force,
        });
    }
    let mut spec = Spec::parse(DEMO_SPEC, "experiments/demo.toml (built in)")?;
    if let Some(seeds) = &args.training_seeds {
        set_training_seeds(&mut spec, &args.profile, seeds)?;
    }
    let not_empty = std::fs::read_dir(&args.out).is_ok_and(|mut d| d.next().is_some());
    if not_empty && !args.force {
        bail!(
            "{} already exists; pass --force to overwrite it (or --out another folder)",
            args.out.display()
        );
    }
    eprintln!(
        "cropcrl demo: DQN on a generated normal Ames season, then EWC / fine-tuning on the \
         same season at +3 °C and -50 % rain (profile {})",
        args.profile
    );
    let opts = RunOptions {
        spec_file: PathBuf::from("experiments/demo.toml"),
        spec,
        out: args.out.clone(),
        profile: args.profile,
        shard: Shard::ALL,
        data_dir: None,
        force: args.force,
        jobs: args.jobs,
        reuse: Vec::new(),
        reuse_commits: Vec::new(),
        quiet: false,
    };
    let summary = runner::run(&opts)?;
    let written = report::write(&args.out)?;
    let res = report::load(&args.out)?;
    print_summary(&res, summary.wall_s);
    println!("report: {}", written.report_md.display());
    println!("figures and tables: {}", written.dir.display());
    Ok(())
}

/// The shares of the oracle (means over the training seeds), the N each policy applied, the
/// claims over seeds, and one headline sentence of what holds on the mean.
fn print_summary(res: &Results, wall_s: f64) {
    let fig = &res.resolved.spec.report.figures[0];
    let seeds = res.resolved.profile.seeds.len();
    println!(
        "share of the oracle's reward, mean of {seeds} training seed(s) ({wall_s:.0} s); \
         N applied in kg/ha (mean, most of any seed):"
    );
    println!(
        "{:<12} {:>8} {:>8}   {:>14} {:>14}",
        "policy", "normal", "hot-dry", "N normal", "N hot-dry"
    );
    for p in &fig.policies {
        let share = |c: &str| {
            res.normalised(fig, p, c)
                .map_or_else(|| "n/a".into(), |x| format!("{x:.3}"))
        };
        let n = |c: &str| {
            res.cell(p, c).map_or_else(
                || "n/a".into(),
                |cell| {
                    let per_seed = cell.per_seed_mean(|e| e.n_applied_kg_ha);
                    let most = per_seed.iter().map(|(_, v)| *v).fold(0.0, f64::max);
                    let mean = cell.mean(|e| e.n_applied_kg_ha).unwrap_or(f64::NAN);
                    format!("{mean:.0} ({most:.0})")
                },
            )
        };
        println!(
            "{p:<12} {:>8} {:>8}   {:>14} {:>14}",
            share("normal"),
            share("hot-dry"),
            n("normal"),
            n("hot-dry")
        );
    }
    let mut held = Vec::new();
    let mut not_held = Vec::new();
    for c in &fig.claim {
        let (a, b, _) = report::claim_outcome(res, fig, c);
        let v = |x: Option<f64>| x.map_or("n/a".into(), |x| format!("{x:.3}"));
        let verdict = report::claim_seeds(res, fig, c);
        // the report's markdown emphasis means nothing on a terminal
        let text = verdict
            .as_ref()
            .map_or("n/a".into(), |d| holds_text(d).replace("**", ""));
        println!(
            "{} > {} on {} ({}): {text} ({} vs {})",
            c.better,
            c.than,
            c.on,
            c.source,
            v(a),
            v(b)
        );
        let phrase = format!(
            "{} beats {} on {} ({} vs {})",
            c.better,
            c.than,
            c.on,
            v(a),
            v(b)
        );
        match verdict.map(|d| Holds::of(&d)) {
            Some(Holds::EverySeed | Holds::OnMean) => held.push(phrase),
            Some(Holds::No) => not_held.push(phrase),
            None => {}
        }
    }
    let mut headline = format!("On the mean of {seeds} training seed(s): ");
    headline += &if held.is_empty() {
        "none of the claims holds".to_string()
    } else {
        held.join("; ")
    };
    if !not_held.is_empty() {
        headline += &format!(". Does not hold: {}", not_held.join("; "));
    }
    println!("{headline}.");
}

/// Replaces the training seeds of `profile` (distinct, at least one).
fn set_training_seeds(spec: &mut Spec, profile: &str, seeds: &[u64]) -> Result<()> {
    spec.profile(profile)?;
    let distinct: std::collections::BTreeSet<u64> = seeds.iter().copied().collect();
    if seeds.is_empty() || distinct.len() != seeds.len() {
        bail!("--training-seeds: give distinct seeds, e.g. 0,1,2 (got {seeds:?})");
    }
    if let Some(p) = spec.profiles.get_mut(profile) {
        p.seeds = seeds.to_vec();
    }
    Ok(())
}
