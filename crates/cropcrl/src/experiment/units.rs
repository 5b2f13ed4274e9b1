//! Resolving a spec + profile into independent units of work: single-task trainings
//! (`cropcrl train`), continual-learning sequences (`cropcrl crl`) and evaluations
//! (`cropcrl simulate`, for baselines and trained policies alike).
//!
//! A unit is named by what it computes (algorithm, task key, seed), so equal work in two
//! policies or two specs is one unit: the 1999 policy of Section 3.2 is both the fixed policy
//! and the per-condition optimum of t+0 and p-0, and Section 3.3 can reuse Section 3.2's
//! trainings (`cropcrl run --reuse results/sec32_climate`).

use super::inputs::{condition_key, joint_task_args, task_args, ResolvedYear};
use super::spec::{ConditionSpec, PolicyActions, PolicySpec, Profile, Spec};
use crate::commands::crl::CrlRequest;
use crate::commands::simulate::{SimulateRequest, TaskOptions};
use crate::commands::train::{HyperParams, TrainRequest};
use crate::trained_run::Algo;
use anyhow::{Context, Result};
use cropcrl_agents::PolicyKind;
use cropcrl_continual::Method;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Placeholder in an evaluation's policy option for the policy folder, resolved when it runs
/// (the training may live in a reused results folder).
pub const POLICY_PLACEHOLDER: &str = "@POLICY@";

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UnitKind {
    /// `cropcrl train`: its run folder is `<unit>/run`.
    Train,
    /// `cropcrl crl`: its output folder is `<unit>/run`, one policy per `task-<i>/`.
    Crl,
    /// `cropcrl simulate`: per-episode results in `<unit>/episodes.csv`.
    Evaluate,
}

/// What a unit runs: the typed options of `cropcrl train`, `crl` or `simulate`. Paths under
/// the experiment's output folder start with `@OUT@`, the evaluated policy is
/// [`POLICY_PLACEHOLDER`]; both are resolved when the unit runs ([`UnitRequest::resolve`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "command", rename_all = "snake_case")]
// a plan holds a few hundred of these records: their size does not matter
#[allow(clippy::large_enum_variant)]
pub enum UnitRequest {
    Train(TrainRequest),
    Crl(CrlRequest),
    Simulate(SimulateRequest),
}

impl UnitRequest {
    pub fn kind(&self) -> UnitKind {
        match self {
            UnitRequest::Train(_) => UnitKind::Train,
            UnitRequest::Crl(_) => UnitKind::Crl,
            UnitRequest::Simulate(_) => UnitKind::Evaluate,
        }
    }

    /// The request with `@OUT@` as `out` and the policy placeholder as `policy`.
    pub fn resolve(&self, out: &Path, policy: Option<&Path>) -> UnitRequest {
        let path = |p: &mut PathBuf| {
            if let Ok(rest) = p.strip_prefix(OUT_PLACEHOLDER) {
                *p = out.join(rest);
            }
        };
        let task = |t: &mut TaskOptions| {
            t.weather.as_mut().map(path);
            t.task_file.as_mut().map(path);
        };
        let mut r = self.clone();
        match &mut r {
            UnitRequest::Train(a) => {
                path(&mut a.out);
                task(&mut a.task_args);
            }
            UnitRequest::Crl(a) => {
                path(&mut a.out);
                a.base.as_mut().map(path);
                a.first_task_from.as_mut().map(path);
                task(&mut a.task_args);
                // a list of task files (`@OUT@/weather/a.WTH,@OUT@/weather/b.WTH`)
                if let Some(tasks) = &mut a.tasks {
                    *tasks = tasks.replace(OUT_PLACEHOLDER, &out.display().to_string());
                }
            }
            UnitRequest::Simulate(a) => {
                task(&mut a.task_args);
                if let (true, Some(p)) = (a.policy == POLICY_PLACEHOLDER, policy) {
                    a.policy = p.display().to_string();
                }
            }
        }
        r
    }
}

/// One independent piece of work.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unit {
    pub id: String,
    pub kind: UnitKind,
    pub request: UnitRequest,
    /// Units (trainings) this one needs, with the sub-folder of their output it reads.
    pub policy: Option<PolicyRef>,
    /// Shards keep a training and its evaluations together.
    pub group: String,
    /// Rough cost, in seconds of one core, for progress and shard balance.
    pub cost: f64,
}

/// The folder of a trained policy: a training unit and the path inside its output.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct PolicyRef {
    pub unit: String,
    pub sub: String,
}

/// Which evaluation unit gives (policy or baseline, condition, training seed).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct EvalKey {
    pub policy: String,
    pub condition: String,
    pub seed: u64,
    pub unit: String,
}

/// All units of an experiment, in execution order (trainings first).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Plan {
    pub units: Vec<Unit>,
    pub evaluations: Vec<EvalKey>,
}

/// Seconds per training episode on one core (measured: ~0.3-0.5 s with the paper's
/// network); evaluation and baseline episodes are far cheaper, the oracle searches.
const TRAIN_EPISODE_S: f64 = 0.4;
const EVAL_EPISODE_S: f64 = 0.02;
const ORACLE_EPISODE_S: f64 = 1.0;

/// The output folder placeholder at the start of a path.
pub const OUT_PLACEHOLDER: &str = "@OUT@";

struct Builder<'a> {
    spec: &'a Spec,
    profile: &'a Profile,
    years: &'a BTreeMap<String, ResolvedYear>,
    out: &'a Path,
    units: BTreeMap<String, Unit>,
    order: Vec<String>,
    evaluations: Vec<EvalKey>,
    /// With `share_first_task`: the crl unit lending its first task, by (first condition's
    /// key, seed).
    first_tasks: BTreeMap<(String, u64), String>,
}

/// Resolve the spec under `profile` (weather already prepared in `out`).
pub fn plan(
    spec: &Spec,
    profile: &Profile,
    years: &BTreeMap<String, ResolvedYear>,
    out: &Path,
) -> Result<Plan> {
    let mut b = Builder {
        spec,
        profile,
        years,
        out,
        units: BTreeMap::new(),
        order: Vec::new(),
        evaluations: Vec::new(),
        first_tasks: BTreeMap::new(),
    };
    for seed in &profile.seeds {
        for p in &spec.policies {
            b.policy(p, *seed)
                .with_context(|| format!("policy {:?}", p.name))?;
        }
    }
    for base in &spec.evaluation.baselines {
        for c in &spec.evaluation.conditions {
            let cond = spec.condition(c).expect("checked");
            let unit = b.evaluation(
                None,
                &format!("base-{}", sanitize(base)),
                base,
                cond,
                EVAL_EPISODE_S,
                false,
            )?;
            for seed in &profile.seeds {
                b.evaluations.push(EvalKey {
                    policy: base.clone(),
                    condition: c.clone(),
                    seed: *seed,
                    unit: unit.clone(),
                });
            }
        }
    }
    let mut units: Vec<Unit> = b.order.iter().map(|id| b.units[id].clone()).collect();
    units.sort_by_key(|u| u.kind == UnitKind::Evaluate);
    Ok(Plan {
        units,
        evaluations: b.evaluations,
    })
}

fn sanitize(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "+-.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

impl Builder<'_> {
    fn add(&mut self, unit: Unit) -> String {
        let id = unit.id.clone();
        if !self.units.contains_key(&id) {
            self.order.push(id.clone());
            self.units.insert(id.clone(), unit);
        }
        id
    }

    fn cond(&self, name: &str) -> &ConditionSpec {
        self.spec.condition(name).expect("checked by the spec")
    }

    /// The named conditions, and their keys joined with `.` (a sequence's or joint task's name).
    fn conditions(&self, names: &[String]) -> Result<(Vec<&ConditionSpec>, String)> {
        let conds: Vec<&ConditionSpec> = names.iter().map(|n| self.cond(n)).collect();
        let keys = conds
            .iter()
            .map(|c| condition_key(c))
            .collect::<Result<Vec<_>>>()?;
        Ok((conds, keys.join(".")))
    }

    fn task_args(&self, c: &ConditionSpec) -> Result<TaskOptions> {
        let mut t = task_args(c, self.years, self.out)?;
        t.action.actions = self.spec.experiment.actions;
        t.observation_precision = self.spec.experiment.observation_precision;
        Ok(self.placeholders(t))
    }

    /// Paths under the output folder as `@OUT@/...`, so that equal work compares equal
    /// across output folders.
    fn placeholder(&self, path: &Path) -> PathBuf {
        match path.strip_prefix(self.out) {
            Ok(rest) => Path::new(OUT_PLACEHOLDER).join(rest),
            Err(_) => path.to_path_buf(),
        }
    }

    fn placeholders(&self, mut t: TaskOptions) -> TaskOptions {
        t.weather = t.weather.map(|p| self.placeholder(&p));
        t.task_file = t.task_file.map(|p| self.placeholder(&p));
        t
    }

    /// The profile's agent settings for `algo`.
    fn hyper(&self, algo: Algo) -> HyperParams {
        match algo {
            Algo::Ppo => self.profile.ppo.hyper_params(),
            Algo::Dqn => self.profile.dqn.hyper_params(),
        }
    }

    fn train_unit(&mut self, algo: &str, c: &ConditionSpec, seed: u64) -> Result<String> {
        let id = format!("train-{algo}-{}-s{seed}", condition_key(c)?);
        let task = self.task_args(c)?;
        self.add_training(id, algo, self.profile.first_task_episodes, seed, task)
    }

    /// Joint training on `conditions` with the episodes of a sequence over them.
    fn joint_unit(&mut self, algo: &str, conditions: &[String], seed: u64) -> Result<String> {
        let (conds, keys) = self.conditions(conditions)?;
        let id = format!("joint-{algo}-{keys}-s{seed}");
        let p = self.profile;
        let episodes = p.first_task_episodes + p.later_task_episodes * (conds.len() as u64 - 1);
        let mut task = self.placeholders(joint_task_args(&conds, self.years, self.out)?);
        task.action.actions = self.spec.experiment.actions;
        task.observation_precision = self.spec.experiment.observation_precision;
        self.add_training(id, algo, episodes, seed, task)
    }

    /// A `cropcrl train` unit on the task options `task`.
    fn add_training(
        &mut self,
        id: String,
        algo: &str,
        episodes: u64,
        seed: u64,
        task: TaskOptions,
    ) -> Result<String> {
        let algo: Algo = algo.parse().map_err(|e: String| anyhow::anyhow!("{e}"))?;
        let mut r = TrainRequest::new(algo, episodes, self.run_dir(&id));
        r.seed = seed;
        r.threads = self.profile.threads;
        r.quiet = true;
        r.force = true;
        if let Some(k) = self.profile.checkpoint_every {
            r.checkpoint_every = k;
        }
        r.task_args = task;
        r.hyper = self.hyper(algo);
        Ok(self.add(Unit {
            id: id.clone(),
            kind: UnitKind::Train,
            request: UnitRequest::Train(r),
            policy: None,
            group: id,
            cost: episodes as f64 * TRAIN_EPISODE_S,
        }))
    }

    fn crl_unit(&mut self, method: &str, conditions: &[String], seed: u64) -> Result<String> {
        let (conds, keys) = self.conditions(conditions)?;
        let id = format!("crl-{method}-{keys}-s{seed}");
        let p = self.profile;
        let budgets: Vec<String> = (0..conds.len())
            .map(|i| {
                if i == 0 {
                    p.first_task_episodes
                } else {
                    p.later_task_episodes
                }
                .to_string()
            })
            .collect();
        let method_value: Method = method.parse().map_err(|e| anyhow::anyhow!("{e}"))?;
        let mut r = CrlRequest {
            method: Some(method_value),
            ..CrlRequest::default()
        };
        r.episodes = Some(budgets.join(","));
        r.seed = seed;
        r.threads = p.threads;
        r.eval_episodes = 1;
        r.quiet = true;
        r.force = true;
        r.out = self.run_dir(&id);
        self.crl_tasks(&conds, &mut r)?;
        r.task_args.action.actions = self.spec.experiment.actions;
        r.task_args.observation_precision = self.spec.experiment.observation_precision;
        r.hyper = self.hyper(match method_value.algo() {
            PolicyKind::Ppo => Algo::Ppo,
            PolicyKind::Dqn => Algo::Dqn,
        });
        p.crl.apply(&mut r);
        let mut episodes: u64 = budgets.iter().map(|b| b.parse::<u64>().unwrap_or(0)).sum();
        let mut group = id.clone();
        if p.share_first_task && method_value.algo() == PolicyKind::Dqn {
            let first = keys.split('.').next().unwrap_or_default().to_string();
            let key = (first, seed);
            match self.first_tasks.get(&key) {
                Some(source) => {
                    r.first_task_from = Some(self.run_dir(source));
                    // a shard runs the lender with its borrowers
                    group = self.units[source].group.clone();
                    episodes -= p.first_task_episodes;
                }
                None if method_value.keeps_first_task_agent() => {
                    self.first_tasks.insert(key, id.clone());
                }
                None => {}
            }
        }
        Ok(self.add(Unit {
            id: id.clone(),
            kind: UnitKind::Crl,
            request: UnitRequest::Crl(r),
            policy: None,
            group,
            cost: episodes as f64 * TRAIN_EPISODE_S,
        }))
    }

    /// `cropcrl crl` task options: scenarios on one base year (`--base F --tasks t+0,t+1`),
    /// or weather files (`--tasks A.WTH,B.WTH`).
    fn crl_tasks(&self, conds: &[&ConditionSpec], r: &mut CrlRequest) -> Result<()> {
        if conds.iter().any(|c| c.wgen) {
            anyhow::bail!("crl.conditions: generated (wgen) conditions cannot be crl tasks");
        }
        let year = |c: &ConditionSpec| &self.years[&c.year];
        let same_year = conds.iter().all(|c| c.year == conds[0].year);
        let scenarios: Vec<String> = conds
            .iter()
            .map(|c| Ok(super::inputs::canonical_scenario(&c.scenario)?.to_string()))
            .collect::<Result<_>>()?;
        let y0 = year(conds[0]);
        if same_year && conds.len() > 1 && scenarios.iter().any(|s| s != "none") {
            // `cropcrl crl` separates tasks with ',' and the parts of one scenario with ';'
            let tokens: Vec<String> = scenarios
                .iter()
                .map(|s| {
                    if s == "none" {
                        "t+0".into()
                    } else {
                        s.replace(',', ";")
                    }
                })
                .collect();
            r.base = Some(self.placeholder(&y0.wth));
            r.tasks = Some(tokens.join(","));
        } else {
            if scenarios.iter().any(|s| s != "none") {
                anyhow::bail!(
                    "crl.conditions: scenarios are supported on one base year only \
                     (all conditions of the sequence on the same year)"
                );
            }
            let files: Vec<String> = conds
                .iter()
                .map(|c| self.placeholder(&year(c).wth).display().to_string())
                .collect();
            r.tasks = Some(files.join(","));
        }
        if conds.iter().any(|c| year(c).fill_missing) {
            r.task_args.fill_missing = true;
        }
        let filex = |c: &&ConditionSpec| &year(c).filex;
        if conds.iter().any(|c| filex(c) != filex(&conds[0])) {
            anyhow::bail!(
                "crl.conditions: the tasks of a sequence share one FileX treatment, or none"
            );
        }
        super::inputs::set_filex(&mut r.task_args, y0);
        Ok(())
    }

    /// The run folder of a training unit, under the output placeholder.
    fn run_dir(&self, id: &str) -> PathBuf {
        Path::new(OUT_PLACEHOLDER)
            .join("units")
            .join(id)
            .join("run")
    }

    /// An evaluation of a policy folder (or a baseline when `policy` is None) on one condition;
    /// `sampled`: a PPO policy drawing its actions (`simulate --sample-actions`).
    fn evaluation(
        &mut self,
        policy: Option<PolicyRef>,
        what: &str,
        policy_arg: &str,
        c: &ConditionSpec,
        per_episode_s: f64,
        sampled: bool,
    ) -> Result<String> {
        let key = condition_key(c)?;
        let suffix = if sampled { "-sampled" } else { "" };
        let id = format!("eval-{what}{suffix}@{key}");
        let episodes = if c.wgen {
            self.profile.wgen_eval_episodes
        } else {
            1
        };
        let per_episode_s = if policy_arg == "oracle" {
            ORACLE_EPISODE_S
        } else {
            per_episode_s
        };
        let mut r = SimulateRequest {
            policy: policy_arg.into(),
            episodes,
            seed: self.spec.evaluation.seed,
            quiet: true,
            task_args: self.task_args(c)?,
            sample_actions: sampled,
            ..SimulateRequest::default()
        };
        if policy_arg == "oracle" {
            self.profile.oracle.apply(&mut r);
        }
        // with the training it evaluates (and that training's lender, if any)
        let group = match &policy {
            Some(p) => self
                .units
                .get(&p.unit)
                .map_or_else(|| p.unit.clone(), |u| u.group.clone()),
            None => id.clone(),
        };
        Ok(self.add(Unit {
            id,
            kind: UnitKind::Evaluate,
            request: UnitRequest::Simulate(r),
            policy,
            group,
            cost: episodes as f64 * per_episode_s,
        }))
    }

    fn evaluate_policy(
        &mut self,
        p: &PolicySpec,
        seed: u64,
        source: PolicyRef,
        conditions: &[String],
    ) -> Result<()> {
        let sampled = p.actions == PolicyActions::Sampled;
        let what = if source.sub == "run" {
            source.unit.clone()
        } else {
            format!("{}-{}", source.unit, source.sub.trim_start_matches("run/"))
        };
        for cname in conditions {
            let c = self.cond(cname).clone();
            let unit = self.evaluation(
                Some(source.clone()),
                &what,
                POLICY_PLACEHOLDER,
                &c,
                EVAL_EPISODE_S,
                sampled,
            )?;
            self.evaluations.push(EvalKey {
                policy: p.name.clone(),
                condition: cname.clone(),
                seed,
                unit,
            });
        }
        Ok(())
    }

    fn policy(&mut self, p: &PolicySpec, seed: u64) -> Result<()> {
        let all = self.spec.evaluation.conditions.clone();
        // One training evaluated everywhere: single-task or joint.
        let trained = match (&p.train, &p.joint) {
            (Some(t), _) => {
                let c = self.cond(&t.condition).clone();
                Some(self.train_unit(&t.algo, &c, seed)?)
            }
            (_, Some(j)) => Some(self.joint_unit(&j.algo, &j.conditions, seed)?),
            _ => None,
        };
        if let Some(unit) = trained {
            return self.evaluate_policy(
                p,
                seed,
                PolicyRef {
                    unit,
                    sub: "run".into(),
                },
                &all,
            );
        }
        if let Some(t) = &p.train_each {
            for cname in &all {
                let c = self.cond(cname).clone();
                let unit = self.train_unit(&t.algo, &c, seed)?;
                self.evaluate_policy(
                    p,
                    seed,
                    PolicyRef {
                        unit,
                        sub: "run".into(),
                    },
                    std::slice::from_ref(cname),
                )?;
            }
            return Ok(());
        }
        let (crl, task) = match (&p.crl, &p.stage) {
            (Some(c), _) => (c.clone(), c.conditions.len() - 1),
            (None, Some(s)) => {
                let of = self.spec.policy(&s.of).and_then(|o| o.crl.clone());
                (of.expect("checked by the spec"), s.task)
            }
            _ => unreachable!("the spec checks one kind per policy"),
        };
        let unit = self.crl_unit(&crl.method, &crl.conditions, seed)?;
        self.evaluate_policy(
            p,
            seed,
            PolicyRef {
                unit,
                sub: format!("run/task-{task}"),
            },
            &all,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::commands::simulate::Actions;
    use crate::experiment::inputs::prepare_years;

    const SPEC: &str = r#"
[experiment]
name = "t"
section = "3.2"
title = "t"
[years.base]
file = "Weather/IUAF9901.WTH"
standin = { wgen_seed = 3, calendar_year = 1999 }
[[condition]]
name = "t+0"
year = "base"
scenario = "t+0"
[[condition]]
name = "t+2"
year = "base"
scenario = "t+2"
[[condition]]
name = "p-0"
year = "base"
scenario = "p-0"
[[policy]]
name = "fixed"
train = { algo = "dqn", condition = "t+0" }
[[policy]]
name = "optimal"
train_each = { algo = "dqn" }
[[policy]]
name = "EQT"
crl = { method = "crl-eq", conditions = ["t+0", "t+2"] }
[[policy]]
name = "after-first"
stage = { of = "EQT", task = 0 }
[evaluation]
conditions = ["t+0", "t+2", "p-0"]
seed = 5
baselines = ["none", "oracle"]
[profiles.smoke]
first_task_episodes = 4
later_task_episodes = 2
wgen_eval_episodes = 3
seeds = [0, 1]
dqn = { eps_decay_steps = 100 }
"#;

    #[test]
    fn equal_work_is_one_unit_and_every_cell_has_an_evaluation() {
        let spec = Spec::parse(SPEC, "t.toml").unwrap();
        let dir = tempfile::tempdir().unwrap();
        let years = prepare_years(&spec, None, dir.path()).unwrap();
        let plan = plan(&spec, spec.profile("smoke").unwrap(), &years, dir.path()).unwrap();
        let trains: Vec<&Unit> = plan
            .units
            .iter()
            .filter(|u| u.kind == UnitKind::Train)
            .collect();
        // per seed: base (fixed = optimal t+0 = optimal p-0) and base_t+2
        assert_eq!(trains.len(), 4, "{trains:#?}");
        let crls = plan
            .units
            .iter()
            .filter(|u| u.kind == UnitKind::Crl)
            .count();
        assert_eq!(crls, 2);
        // trainings come before evaluations
        let first_eval = plan
            .units
            .iter()
            .position(|u| u.kind == UnitKind::Evaluate)
            .unwrap();
        assert!(plan.units[first_eval..]
            .iter()
            .all(|u| u.kind == UnitKind::Evaluate));
        // 4 policies x 3 conditions x 2 seeds, minus optimal (1 condition each) ... + baselines
        let cells = |p: &str| plan.evaluations.iter().filter(|e| e.policy == p).count();
        assert_eq!(cells("fixed"), 6);
        assert_eq!(cells("optimal"), 6);
        assert_eq!(cells("EQT"), 6);
        assert_eq!(cells("oracle"), 6);
        // fixed and optimal on t+0 read the same evaluation
        let unit = |p: &str, c: &str| {
            plan.evaluations
                .iter()
                .find(|e| e.policy == p && e.condition == c && e.seed == 0)
                .unwrap()
                .unit
                .clone()
        };
        assert_eq!(unit("fixed", "t+0"), unit("optimal", "p-0"));
        assert_ne!(unit("EQT", "t+0"), unit("after-first", "t+0"));
        let crl = plan.units.iter().find(|u| u.kind == UnitKind::Crl).unwrap();
        let UnitRequest::Crl(r) = &crl.request else {
            panic!("{crl:?}")
        };
        assert_eq!(r.tasks.as_deref(), Some("t+0,t+2"));
        assert_eq!(r.base.as_deref(), Some(Path::new("@OUT@/weather/base.WTH")));
        assert_eq!(r.episodes.as_deref(), Some("4,2"));
        assert_eq!(r.hyper.eps_decay_steps, Some(100));
        assert_eq!(r.method, Some(Method::CrlEq));
        // resolved at run time into the output folder
        let UnitRequest::Crl(resolved) = crl.request.resolve(Path::new("/x/out"), None) else {
            unreachable!()
        };
        assert_eq!(
            resolved.base.as_deref(),
            Some(Path::new("/x/out/weather/base.WTH"))
        );
        assert_eq!(
            resolved.out,
            Path::new("/x/out/units").join(&crl.id).join("run")
        );
        // a unit is stored as its typed request, and read back equal
        let json = serde_json::to_string(crl).unwrap();
        assert!(json.contains(r#""command":"crl""#), "{json}");
        assert_eq!(&serde_json::from_str::<Unit>(&json).unwrap(), crl);
        assert!(std::fs::read_to_string(dir.path().join("weather/base.WTH"))
            .unwrap()
            .contains("*WEATHER"));
    }

    /// The task options of every unit of a plan (a crl unit's template).
    fn unit_task_args(u: &Unit) -> &TaskOptions {
        match &u.request {
            UnitRequest::Train(r) => &r.task_args,
            UnitRequest::Crl(r) => &r.task_args,
            UnitRequest::Simulate(r) => &r.task_args,
        }
    }

    #[test]
    fn a_filex_year_gives_every_unit_its_treatment_and_the_specs_actions() {
        let text = SPEC
            .replace("title = \"t\"", "title = \"t\"\nactions = \"all\"")
            .replace(
                "file = \"Weather/IUAF9901.WTH\"",
                "file = \"Weather/IUAF9901.WTH\"\nfilex = \"Maize/X.MZX\"\ntreatment = 3",
            )
            .replace(
                "[evaluation]",
                "[[policy]]\nname = \"joint\"\njoint = { algo = \"dqn\", conditions = [\"t+0\", \"t+2\"] }\n[evaluation]",
            );
        let spec = Spec::parse(&text, "t.toml").unwrap();
        let data = tempfile::tempdir().unwrap();
        for (sub, body) in [
            ("Weather/IUAF9901.WTH", "*WEATHER"),
            ("Maize/X.MZX", "*EXP"),
        ] {
            let path = data.path().join(sub);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(path, body).unwrap();
        }
        let dir = tempfile::tempdir().unwrap();
        let years = prepare_years(&spec, Some(data.path()), dir.path()).unwrap();
        assert!(years["base"]
            .source
            .contains("field and management of Maize/X.MZX treatment 3"));
        let plan = plan(&spec, spec.profile("smoke").unwrap(), &years, dir.path()).unwrap();
        let filex = data.path().join("Maize/X.MZX");
        for u in &plan.units {
            let t = unit_task_args(u);
            assert_eq!(t.action.actions, Some(Actions::All), "{}", u.id);
            if u.id.starts_with("joint-") {
                // the joint task file names the treatment in each table
                let file = t
                    .task_file
                    .as_ref()
                    .unwrap()
                    .strip_prefix(OUT_PLACEHOLDER)
                    .unwrap();
                let written = std::fs::read_to_string(dir.path().join(file)).unwrap();
                assert!(
                    written.contains("X.MZX") && written.contains("treatment = 3"),
                    "{written}"
                );
            } else {
                assert_eq!(t.filex.as_deref(), Some(filex.as_path()), "{}", u.id);
                assert_eq!(t.treatment, Some(3), "{}", u.id);
            }
        }
        // without a data folder the stand-in is an Ames season on the Ames field
        let standin = prepare_years(&spec, None, dir.path()).unwrap();
        let plan = plan_of(&spec, &standin, dir.path());
        assert!(plan.units.iter().all(|u| unit_task_args(u).filex.is_none()));
        // `treatment` alone is refused
        let lone = Spec::parse(
            &SPEC.replace(
                "file = \"Weather/IUAF9901.WTH\"",
                "file = \"Weather/IUAF9901.WTH\"\ntreatment = 3",
            ),
            "t.toml",
        )
        .unwrap();
        let e = prepare_years(&lone, Some(data.path()), dir.path()).unwrap_err();
        assert!(format!("{e}").contains("years.base.treatment"), "{e}");
    }

    fn plan_of(spec: &Spec, years: &BTreeMap<String, ResolvedYear>, out: &Path) -> Plan {
        plan(spec, spec.profile("smoke").unwrap(), years, out).unwrap()
    }

    #[test]
    fn a_joint_policy_trains_once_on_a_task_file_of_its_conditions() {
        let text = SPEC.replace(
            "[evaluation]",
            "[[policy]]\nname = \"joint\"\njoint = { algo = \"dqn\", conditions = [\"t+0\", \"t+2\"] }\n[evaluation]",
        );
        let spec = Spec::parse(&text, "t.toml").unwrap();
        let dir = tempfile::tempdir().unwrap();
        let years = prepare_years(&spec, None, dir.path()).unwrap();
        let plan = plan(&spec, spec.profile("smoke").unwrap(), &years, dir.path()).unwrap();
        let joint: Vec<&Unit> = plan
            .units
            .iter()
            .filter(|u| u.id.starts_with("joint-"))
            .collect();
        assert_eq!(joint.len(), 2, "one per seed: {joint:#?}");
        let u = joint.iter().find(|u| u.id.ends_with("-s0")).unwrap();
        assert_eq!(u.id, "joint-dqn-base.base_t+2-s0");
        assert_eq!(u.kind, UnitKind::Train);
        let UnitRequest::Train(r) = &u.request else {
            panic!("{u:?}")
        };
        // the episodes of the sequence over the same conditions: 4 + 2
        assert_eq!(r.episodes, 6);
        let file = "@OUT@/weather/joint-base.base_t+2.task.toml";
        assert_eq!(r.task_args.task_file.as_deref(), Some(Path::new(file)));
        assert_eq!(r.hyper.eps_decay_steps, Some(100));
        // the file holds both conditions, each on its year with its scenario
        let path = dir.path().join("weather/joint-base.base_t+2.task.toml");
        let tasks =
            cropcrl_env::task::read_task_file(&path, &Default::default()).expect("task file");
        let names: Vec<&str> = tasks.iter().map(|t| t.name.as_str()).collect();
        assert_eq!(names, ["t+0", "t+2"]);
        let written = std::fs::read_to_string(&path).unwrap();
        assert!(written.contains("weather = \"base.WTH\""), "{written}");
        assert!(written.contains("scenario = \"t+2\""), "{written}");
        // evaluated like any policy: every condition, every seed
        let cells = plan
            .evaluations
            .iter()
            .filter(|e| e.policy == "joint")
            .count();
        assert_eq!(cells, 3 * 2);
    }

    #[test]
    fn joint_policies_need_two_fixed_year_conditions() {
        let with = |joint: &str, extra: &str| {
            let text = SPEC.replace(
                "[evaluation]",
                &format!("{extra}[[policy]]\nname = \"joint\"\njoint = {joint}\n[evaluation]"),
            );
            Spec::parse(&text, "t.toml").unwrap_err().to_string()
        };
        let e = with(r#"{ algo = "dqn", conditions = ["t+0"] }"#, "");
        assert!(e.contains("at least two conditions"), "{e}");
        let e = with(r#"{ algo = "dqn", conditions = ["t+0", "t+0"] }"#, "");
        assert!(e.contains("\"t+0\" is listed twice"), "{e}");
        let e = with(r#"{ algo = "sac", conditions = ["t+0", "t+2"] }"#, "");
        assert!(e.contains("\"sac\" is not one of dqn, ppo"), "{e}");
        let gen = "[[condition]]\nname = \"gen\"\nyear = \"base\"\nwgen = true\n";
        let e = with(r#"{ algo = "dqn", conditions = ["t+0", "gen"] }"#, gen);
        assert!(e.contains("\"gen\" is generated (wgen)"), "{e}");
        let e = with(
            r#"{ algo = "dqn", conditions = ["t+0", "t+2"] }
train = { algo = "dqn", condition = "t+0" }"#,
            "",
        );
        assert!(e.contains("exactly one of"), "{e}");
    }

    #[test]
    fn a_sampled_ppo_policy_is_its_own_evaluation_with_sample_actions() {
        let text = SPEC.replace(
            "[evaluation]",
            "[[policy]]\nname = \"EP\"\ncrl = { method = \"crl-ep\", conditions = [\"t+0\", \"t+2\"] }\n\
             [[policy]]\nname = \"EP-sampled\"\ncrl = { method = \"crl-ep\", conditions = [\"t+0\", \"t+2\"] }\n\
             actions = \"sampled\"\n[evaluation]",
        );
        let spec = Spec::parse(&text, "t.toml").unwrap();
        let dir = tempfile::tempdir().unwrap();
        let years = prepare_years(&spec, None, dir.path()).unwrap();
        let plan = plan(&spec, spec.profile("smoke").unwrap(), &years, dir.path()).unwrap();
        let unit = |p: &str| {
            let key = plan
                .evaluations
                .iter()
                .find(|e| e.policy == p && e.condition == "t+2" && e.seed == 0)
                .unwrap();
            plan.units.iter().find(|u| u.id == key.unit).unwrap()
        };
        let (greedy, sampled) = (unit("EP"), unit("EP-sampled"));
        // the same trained sequence, evaluated twice
        assert_eq!(greedy.policy, sampled.policy);
        assert_ne!(greedy.id, sampled.id);
        let samples = |u: &Unit| match &u.request {
            UnitRequest::Simulate(r) => r.sample_actions,
            other => panic!("{other:?}"),
        };
        assert!(samples(sampled), "{sampled:?}");
        assert!(!samples(greedy), "{greedy:?}");
        assert!(!samples(unit("EQT")));
    }

    #[test]
    fn a_profiles_ppo_prior_reaches_ppo_trainings_only() {
        let text = SPEC
            .replace(
                "[evaluation]",
                "[[policy]]\nname = \"fixed-PPO\"\ntrain = { algo = \"ppo\", condition = \"t+0\" }\n[evaluation]",
            )
            .replace(
                "dqn = { eps_decay_steps = 100 }",
                "dqn = { eps_decay_steps = 100 }\nppo = { initial_noop_prob = 0.9 }",
            );
        let spec = Spec::parse(&text, "t.toml").unwrap();
        let dir = tempfile::tempdir().unwrap();
        let years = prepare_years(&spec, None, dir.path()).unwrap();
        let plan = plan_of(&spec, &years, dir.path());
        let priors: Vec<(Algo, Option<f64>)> = plan
            .units
            .iter()
            .filter_map(|u| match &u.request {
                UnitRequest::Train(r) => r.algo.map(|a| (a, r.hyper.initial_noop_prob)),
                _ => None,
            })
            .collect();
        assert!(priors.contains(&(Algo::Ppo, Some(0.9))), "{priors:?}");
        assert!(
            priors
                .iter()
                .all(|&(algo, p)| (algo == Algo::Ppo) == p.is_some()),
            "{priors:?}"
        );
    }
}
