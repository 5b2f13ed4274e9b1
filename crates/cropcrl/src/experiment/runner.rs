//! Running an experiment's units: resumable (finished units are skipped), in parallel jobs,
//! one shard at a time, with a progress bar and ETA. Every unit folder holds `unit.json`
//! (what it runs) and, once finished, `done.json` (version, git commit, timings).
//!
//! Layout of an output folder:
//! - `experiment.json`: the spec, the resolved profile, the data folder, the plan;
//! - `weather/`: the prepared weather (stand-ins, fitted WGEN parameters, task files);
//! - `units/<id>/`: `unit.json`, `done.json`, `run/` (a training) or `episodes.csv` (an evaluation);
//! - `runs/shard-<i>-of-<n>.json`: provenance and timings of each `cropcrl run` call.

use super::inputs::{prepare_years, ResolvedYear};
use super::provenance::{unix_now, Provenance};
use super::queue::{self, UnitQueue};
use super::shard::{self, Shard};
use super::spec::{Profile, Spec};
use super::units::{plan, Plan, Unit, UnitKind, UnitRequest};
use crate::output::{write_atomic, write_json};
use crate::thread_count::check_thread_count;
use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

pub const EXPERIMENT_FILE: &str = "experiment.json";
pub const UNITS_DIR: &str = "units";
pub const UNIT_FILE: &str = "unit.json";
pub const DONE_FILE: &str = "done.json";
pub const EPISODES_FILE: &str = "episodes.csv";

/// What `cropcrl run` was asked.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub spec_file: PathBuf,
    pub spec: Spec,
    pub out: PathBuf,
    pub profile: String,
    pub shard: Shard,
    pub data_dir: Option<PathBuf>,
    pub force: bool,
    pub jobs: Option<usize>,
    pub reuse: Vec<PathBuf>,
    /// Commits (or prefixes) whose `reuse` trainings count as this commit's.
    pub reuse_commits: Vec<String>,
    pub quiet: bool,
}

/// `experiment.json`: everything needed to read the results back.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Resolved {
    pub spec_file: String,
    pub spec: Spec,
    pub profile_name: String,
    pub profile: Profile,
    pub data_dir: Option<String>,
    /// Where each year's weather comes from.
    pub years: BTreeMap<String, String>,
    pub plan: Plan,
}

impl Resolved {
    pub fn read(out: &Path) -> Result<Resolved> {
        let path = out.join(EXPERIMENT_FILE);
        let text = std::fs::read_to_string(&path).with_context(|| {
            format!(
                "{} is not an experiment results folder (cannot read {}; run `cropcrl run` first)",
                out.display(),
                path.display()
            )
        })?;
        serde_json::from_str(&text).with_context(|| path.display().to_string())
    }
}

/// `done.json` of a finished unit.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Done {
    pub provenance: Provenance,
    pub seconds: f64,
    pub finished_unix_s: u64,
    /// A training taken from another results folder (`--reuse`).
    #[serde(default)]
    pub reused_from: Option<PathBuf>,
}

/// Timings of one `cropcrl run` call (`runs/<shard>.json`).
#[derive(Debug, Serialize)]
struct RunRecord {
    provenance: Provenance,
    profile: String,
    shard: String,
    jobs: usize,
    units_planned: usize,
    units_run: Vec<(String, f64)>,
    units_skipped: usize,
    units_failed: Vec<(String, String)>,
    wall_s: f64,
}

pub struct RunSummary {
    pub run: usize,
    pub skipped: usize,
    pub wall_s: f64,
    /// Every unit of the plan (all shards) finished.
    pub complete: bool,
}

/// Run the units of one shard.
pub fn run(opts: &RunOptions) -> Result<RunSummary> {
    let started = Instant::now();
    let profile = opts.spec.profile(&opts.profile)?.clone();
    let jobs = match opts.jobs {
        Some(jobs) => check_thread_count("--jobs", jobs)?,
        None => check_thread_count(&format!("profiles.{}.jobs", opts.profile), profile.jobs)?,
    };
    check_thread_count(
        &format!("profiles.{}.threads", opts.profile),
        profile.threads,
    )?;
    crate::made_folder::create_out_folder(&opts.out)?;
    let years = prepare_years(&opts.spec, opts.data_dir.as_deref(), &opts.out)?;
    let plan = plan(&opts.spec, &profile, &years, &opts.out)?;
    let resolved = Resolved {
        spec_file: opts.spec_file.display().to_string(),
        spec: opts.spec.clone(),
        profile_name: opts.profile.clone(),
        profile,
        data_dir: opts.data_dir.as_ref().map(|d| d.display().to_string()),
        years: sources(&years),
        plan: plan.clone(),
    };
    write_resolved(&opts.out, &resolved, opts.force)?;
    let mine = shard::select(&plan.units, opts.shard)?;
    let mut pending = Vec::new();
    let mut skipped = 0;
    let reuse_from = Reuse {
        folders: &opts.reuse,
        commit: Provenance::now().git_commit,
        trusted: &opts.reuse_commits,
    };
    let mut notes = Vec::new();
    for u in &mine {
        if !opts.force && (is_done(&opts.out, u)? || reuse(&opts.out, u, &reuse_from, &mut notes)?)
        {
            skipped += 1;
        } else {
            pending.push(u.clone());
        }
    }
    if !opts.quiet {
        for note in &notes {
            eprintln!("{note}");
        }
        eprintln!(
            "{}: {} units ({} in {}), {} already done, {} to run with {jobs} job(s); profile {}",
            opts.spec.experiment.name,
            plan.units.len(),
            mine.len(),
            opts.shard.label(),
            skipped,
            pending.len(),
            opts.profile
        );
    }
    // Thread counts are process settings: set them here, before the workers exist (the
    // units' own calls then do nothing): a training's, or an evaluation's one thread.
    let trains = pending.iter().any(|u| u.kind != UnitKind::Evaluate);
    cropcrl_agents::bench::configure_cpu_threads(if trains { resolved.profile.threads } else { 1 });
    let outcome = execute_all(&opts.out, pending, jobs, opts.quiet);
    let record = RunRecord {
        provenance: Provenance::now(),
        profile: opts.profile.clone(),
        shard: opts.shard.label(),
        jobs,
        units_planned: mine.len(),
        units_run: outcome.ran.clone(),
        units_skipped: skipped,
        units_failed: outcome.failed.clone(),
        wall_s: started.elapsed().as_secs_f64(),
    };
    write_json(
        &opts
            .out
            .join("runs")
            .join(format!("{}.json", opts.shard.label())),
        &record,
    )?;
    if !outcome.failed.is_empty() {
        let list: Vec<String> = outcome
            .failed
            .iter()
            .map(|(id, e)| format!("  {id}: {e}"))
            .collect();
        bail!(
            "{} of {} units failed (the others are kept; rerun to retry):\n{}",
            outcome.failed.len(),
            mine.len(),
            list.join("\n")
        );
    }
    let complete = plan
        .units
        .iter()
        .all(|u| is_done(&opts.out, u).unwrap_or(false));
    Ok(RunSummary {
        run: outcome.ran.len(),
        skipped,
        wall_s: started.elapsed().as_secs_f64(),
        complete,
    })
}

fn sources(years: &BTreeMap<String, ResolvedYear>) -> BTreeMap<String, String> {
    years
        .iter()
        .map(|(k, y)| (k.clone(), y.source.clone()))
        .collect()
}

/// Writes `experiment.json`; a folder made with other settings is kept unless `force`.
fn write_resolved(out: &Path, resolved: &Resolved, force: bool) -> Result<()> {
    let path = out.join(EXPERIMENT_FILE);
    if path.exists() && !force && Resolved::read(out).is_err() {
        bail!(
            "{} exists but is not from this version of cropcrl run; choose another --out, or pass --force",
            path.display()
        );
    }
    if let Ok(old) = Resolved::read(out) {
        if &old == resolved {
            return Ok(());
        }
        if !force {
            let what = if old.profile_name != resolved.profile_name {
                format!(
                    "profile {} (now {})",
                    old.profile_name, resolved.profile_name
                )
            } else if old.data_dir != resolved.data_dir {
                format!(
                    "data folder {:?} (now {:?})",
                    old.data_dir, resolved.data_dir
                )
            } else {
                "another version of the spec".to_string()
            };
            bail!(
                "{} holds results of {what}; choose another --out, or pass --force to redo its units",
                out.display()
            );
        }
    }
    write_json(&path, resolved)
}

pub fn unit_dir(out: &Path, id: &str) -> PathBuf {
    out.join(UNITS_DIR).join(id)
}

/// The folder holding a unit's output: its own, or the one it was reused from.
pub fn unit_home(out: &Path, id: &str) -> PathBuf {
    let dir = unit_dir(out, id);
    read_done(&dir).and_then(|d| d.reused_from).unwrap_or(dir)
}

fn read_done(dir: &Path) -> Option<Done> {
    let text = std::fs::read_to_string(dir.join(DONE_FILE)).ok()?;
    serde_json::from_str(&text).ok()
}

fn read_unit(dir: &Path) -> Option<Unit> {
    let text = std::fs::read_to_string(dir.join(UNIT_FILE)).ok()?;
    serde_json::from_str(&text).ok()
}

/// Finished with the same settings. A finished unit with other settings is an error.
pub fn is_done(out: &Path, unit: &Unit) -> Result<bool> {
    let dir = unit_dir(out, &unit.id);
    if read_done(&dir).is_none() {
        return Ok(false);
    }
    match read_unit(&dir) {
        Some(old) if old.request == unit.request => {}
        _ => bail!(
            "unit {} in {} was run with other settings; pass --force to redo it",
            unit.id,
            dir.display()
        ),
    }
    if unit.kind == UnitKind::Evaluate && episode_rows(&dir.join(EPISODES_FILE)) == 0 {
        bail!(
            "unit {} is marked done but {} holds no episodes (emptied or removed); remove {} \
             (or pass --force) to run it again",
            unit.id,
            dir.join(EPISODES_FILE).display(),
            dir.display()
        );
    }
    Ok(true)
}

/// Data rows of an episodes CSV (0 when it cannot be read).
fn episode_rows(path: &Path) -> usize {
    csv::Reader::from_path(path)
        .map(|mut r| r.records().count())
        .unwrap_or(0)
}

/// The `--reuse` folders, the commit of this cropcrl, and the others trusted to train alike
/// (`--reuse-commit`): the only ones whose trainings reuse.
struct Reuse<'a> {
    folders: &'a [PathBuf],
    commit: String,
    trusted: &'a [String],
}

impl Reuse<'_> {
    fn accepts(&self, commit: &str) -> bool {
        commit == self.commit
            || self
                .trusted
                .iter()
                .any(|t| !commit.ends_with("-dirty") && commit.starts_with(t.as_str()))
    }
}

/// Takes a finished training with the same settings from a `--reuse` folder, if the same code
/// trained it: the request does not hold the agents' defaults, which change between versions,
/// so a training of another commit is not reused (and `notes` says why).
fn reuse(out: &Path, unit: &Unit, from: &Reuse<'_>, notes: &mut Vec<String>) -> Result<bool> {
    if unit.kind == UnitKind::Evaluate {
        return Ok(false);
    }
    let ours = &from.commit;
    for other in from.folders {
        let dir = unit_dir(other, &unit.id);
        let same = read_unit(&dir).is_some_and(|u| u.request == unit.request);
        if let (true, Some(done)) = (same, read_done(&dir)) {
            let theirs = &done.provenance.git_commit;
            if !from.accepts(theirs) {
                notes.push(format!(
                    "not reusing {}: trained by commit {theirs}, this cropcrl is {ours} \
                     (--reuse-commit trusts another)",
                    dir.display()
                ));
                continue;
            }
            let home = std::fs::canonicalize(&dir).unwrap_or(dir);
            let mine = unit_dir(out, &unit.id);
            write_json(&mine.join(UNIT_FILE), unit)?;
            write_json(
                &mine.join(DONE_FILE),
                &Done {
                    reused_from: Some(done.reused_from.unwrap_or(home)),
                    ..done
                },
            )?;
            return Ok(true);
        }
    }
    Ok(false)
}

struct Outcome {
    ran: Vec<(String, f64)>,
    failed: Vec<(String, String)>,
}

/// Trainings first (all jobs), then evaluations (which read them).
fn execute_all(out: &Path, pending: Vec<Unit>, jobs: usize, quiet: bool) -> Outcome {
    let total_cost: f64 = pending.iter().map(|u| u.cost).sum();
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new((total_cost * 10.0).ceil().max(1.0) as u64)
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:30} {percent:>3}% {msg} | {elapsed_precise} elapsed, eta {eta_precise}",
        )
        .expect("valid template"),
    );
    bar.enable_steady_tick(std::time::Duration::from_secs(1));
    let units_total = pending.len();
    let started = Instant::now();
    let state = Mutex::new(Outcome {
        ran: Vec::new(),
        failed: Vec::new(),
    });
    let (train, eval): (Vec<Unit>, Vec<Unit>) = pending
        .into_iter()
        .partition(|u| u.kind != UnitKind::Evaluate);
    // sequences that start from another's first task wait for their lender (the queue)
    let (borrow, mut train): (Vec<Unit>, Vec<Unit>) =
        train.into_iter().partition(|u| queue::lender(u).is_some());
    train.extend(borrow);
    for phase in [train, eval] {
        let queue = UnitQueue::new(phase);
        std::thread::scope(|s| {
            for _ in 0..jobs {
                s.spawn(|| {
                    while let Some(unit) = queue.next() {
                        let result = execute(out, &unit);
                        queue.finished(&unit.id);
                        let mut st = state.lock().unwrap_or_else(|e| e.into_inner());
                        let line = match result {
                            Ok(secs) => {
                                st.ran.push((unit.id.clone(), secs));
                                format!("done   {} ({secs:.1} s)", unit.id)
                            }
                            Err(e) => {
                                st.failed.push((unit.id.clone(), format!("{e:#}")));
                                format!("FAILED {}: {e:#}", unit.id)
                            }
                        };
                        let finished = st.ran.len() + st.failed.len();
                        drop(st);
                        bar.inc((unit.cost * 10.0).round() as u64);
                        let done_cost = bar.position() as f64 / 10.0;
                        let elapsed = started.elapsed().as_secs_f64();
                        let eta = if done_cost > 0.0 {
                            elapsed * (total_cost - done_cost).max(0.0) / done_cost
                        } else {
                            f64::NAN
                        };
                        let line = format!(
                        "[{finished}/{units_total}] {line} | {elapsed:.0} s elapsed, eta {eta:.0} s"
                    );
                        if !quiet && bar.is_hidden() {
                            eprintln!("{line}");
                        } else if !quiet {
                            bar.println(line);
                        }
                        bar.set_message(format!("{finished}/{units_total} units"));
                    }
                });
            }
        });
    }
    bar.finish_and_clear();
    state.into_inner().unwrap_or_else(|e| e.into_inner())
}

/// The folder of the policy a unit evaluates, if any.
fn policy_dir(out: &Path, unit: &Unit) -> Result<Option<PathBuf>> {
    let Some(p) = &unit.policy else {
        return Ok(None);
    };
    let dir = unit_home(out, &p.unit).join(&p.sub);
    if !dir.is_dir() {
        bail!(
            "the policy {} of training unit {} is missing (did that unit fail, or run on another shard?)",
            dir.display(),
            p.unit
        );
    }
    Ok(Some(dir))
}

/// Runs one unit; returns its wall time.
fn execute(out: &Path, unit: &Unit) -> Result<f64> {
    let started = Instant::now();
    let dir = unit_dir(out, &unit.id);
    crate::made_folder::remove_made_folder(&dir, UNIT_FILE, "experiment unit")?;
    write_json(&dir.join(UNIT_FILE), unit)?;
    let policy = policy_dir(out, unit)?;
    let provenance = Provenance::now();
    match unit.request.resolve(out, policy.as_deref()) {
        UnitRequest::Train(args) => crate::commands::train::run(args)?,
        UnitRequest::Crl(args) => crate::commands::crl::run(args)?,
        UnitRequest::Simulate(args) => {
            let rows = crate::commands::simulate::episodes(&args)?;
            write_atomic(&dir.join(EPISODES_FILE), &episodes_csv(&rows)?, true)?;
        }
    }
    let seconds = started.elapsed().as_secs_f64();
    write_json(
        &dir.join(DONE_FILE),
        &Done {
            provenance,
            seconds,
            finished_unix_s: unix_now(),
            reused_from: None,
        },
    )?;
    Ok(seconds)
}

/// Columns of an evaluation unit's `episodes.csv`; `irrigation_mm` and `irrigations` (`DAP:mm`
/// of each irrigation) came last, and folders written before them are still read.
pub const EPISODES_HEADER: &str = "task,seed,reward,yield_kg_ha,n_applied_kg_ha,n_leached_kg_ha,\
     applications,status,irrigation_mm,irrigations";

fn episodes_csv(
    rows: &[(
        std::sync::Arc<cropcrl_env::Task>,
        cropcrl_env::EpisodeSummary,
    )],
) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(EPISODES_HEADER.split(','))?;
    let dated = |events: &[(i32, f64)]| -> String {
        let text: Vec<String> = events.iter().map(|(d, x)| format!("{d}:{x}")).collect();
        text.join(";")
    };
    for (task, s) in rows {
        w.write_record([
            task.name.clone(),
            s.seed.to_string(),
            format!("{:.6}", s.reward),
            format!("{:.3}", s.yield_kg_ha),
            format!("{:.3}", s.n_applied_kg_ha),
            format!("{:.5}", s.n_leached_kg_ha),
            dated(&s.applications),
            s.status.as_str().to_string(),
            format!("{:.3}", s.irrigation_mm),
            dated(&s.irrigations),
        ])?;
    }
    Ok(w.into_inner()?)
}
