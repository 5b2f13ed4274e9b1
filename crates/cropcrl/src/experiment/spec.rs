//! Experiment specs: the TOML files of `experiments/`, one per paper section.
//!
//! A spec names weather years, the conditions (tasks) built on them, the policies to learn,
//! where every policy is evaluated, what the report shows next to the paper's published
//! numbers, and profiles of budgets (`smoke`, `quick`, `paper`). Every table refuses unknown
//! keys; a bad file is reported with its path, line and field.

use crate::commands::crl::{CrlRequest, DistillLossName};
use crate::commands::simulate::SimulateRequest;
use crate::commands::train::HyperParams;
use anyhow::{bail, Context, Result};
use cropcrl_continual::DqnFisherObjective;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// One experiment file.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    pub experiment: Meta,
    /// Weather years by key (`"1982"`): a file of the data folder, or a generated stand-in.
    pub years: BTreeMap<String, YearSpec>,
    #[serde(rename = "condition")]
    pub conditions: Vec<ConditionSpec>,
    #[serde(default, rename = "policy")]
    pub policies: Vec<PolicySpec>,
    pub evaluation: EvaluationSpec,
    #[serde(default)]
    pub report: ReportSpec,
    pub profiles: BTreeMap<String, Profile>,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Meta {
    pub name: String,
    /// Paper section it reproduces, e.g. `3.1`.
    pub section: String,
    pub title: String,
    #[serde(default)]
    pub description: String,
    /// The agent's decisions in every unit (`fertilization`, the default, `irrigation` or
    /// `all`: `--actions`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actions: Option<crate::commands::simulate::Actions>,
    /// How exactly the agents observe the state in every unit (`exact`, the default, or
    /// `dssat`: `--observation-precision`).
    #[serde(default, skip_serializing_if = "is_exact")]
    pub observation_precision: cropcrl_env::ObservationPrecision,
}

fn is_exact(p: &cropcrl_env::ObservationPrecision) -> bool {
    *p == cropcrl_env::ObservationPrecision::Exact
}

/// A weather year: `file` inside `--data-dir`, or without a data folder a generated season.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct YearSpec {
    /// Path relative to the data folder, e.g. `Weather/IUAF8201.WTH`.
    pub file: PathBuf,
    /// A DSSAT FileX of the data folder whose treatment (`treatment`) makes the field, its
    /// management and its season on this year's weather (`file`, which replaces the
    /// treatment's own weather file); the stand-in without a data folder is on Ames.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub filex: Option<PathBuf>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub treatment: Option<u32>,
    /// Repair missing or duplicated records of the real file.
    #[serde(default)]
    pub fill_missing: bool,
    /// The generated year used on embedded defaults (no `--data-dir`).
    pub standin: Standin,
}

/// A WGEN Ames year standing in for a real one.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Standin {
    pub wgen_seed: u64,
    /// Calendar year of the generated season.
    pub calendar_year: i32,
    /// Climate scenario applied to the generator (e.g. `t+3,p-50` for a heat wave).
    #[serde(default = "none")]
    pub scenario: String,
}

fn none() -> String {
    "none".into()
}

/// A task: a year under a scenario, fixed (the year's own days) or generated (`wgen`: new
/// WGEN seasons per episode from parameters fitted to the year).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ConditionSpec {
    pub name: String,
    pub year: String,
    #[serde(default = "none")]
    pub scenario: String,
    #[serde(default)]
    pub wgen: bool,
}

/// One policy: exactly one of `train`, `train_each`, `joint`, `crl`, `stage`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PolicySpec {
    pub name: String,
    /// Single-task training on one condition (`cropcrl train`).
    pub train: Option<TrainSpec>,
    /// Single-task training on each evaluation condition: the per-condition optimum.
    pub train_each: Option<TrainEachSpec>,
    /// One training on all its conditions at once (each episode draws one of them): the
    /// multi-task bar a continual sequence over the same conditions is measured against.
    pub joint: Option<JointSpec>,
    /// A continual-learning sequence (`cropcrl crl`); the policy after its last task.
    pub crl: Option<CrlSpec>,
    /// The policy of another (crl) policy after one of its tasks, e.g. after task 0.
    pub stage: Option<StageSpec>,
    /// How the trained policy acts when it is evaluated: `greedy` (default: argmax Q, or a
    /// PPO policy's most probable action) or `sampled` (PPO only: drawn from the policy's
    /// distribution, seeded by the episode seed; `simulate --sample-actions`).
    #[serde(default)]
    pub actions: PolicyActions,
}

/// How an evaluated policy picks its actions ([`PolicySpec::actions`]).
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum PolicyActions {
    #[default]
    Greedy,
    Sampled,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TrainSpec {
    pub algo: String,
    pub condition: String,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TrainEachSpec {
    pub algo: String,
}

/// Joint (multi-task) training: `cropcrl train --task FILE` on a task file of the conditions,
/// with the episodes of a sequence over them (the first task's budget plus the later tasks').
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    pub algo: String,
    pub conditions: Vec<String>,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CrlSpec {
    /// `dqn`, `crl-eq`, `crl-rq`, `crl-ep`, `ppo` or `crl-dq` (beyond the paper).
    pub method: String,
    pub conditions: Vec<String>,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StageSpec {
    pub of: String,
    pub task: usize,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EvaluationSpec {
    /// Conditions every policy and baseline is evaluated on.
    pub conditions: Vec<String>,
    /// Seed of the first evaluation episode, the same for every policy (common random numbers).
    pub seed: u64,
    /// Baseline policies of `cropcrl simulate`: `none`, `farmer:150`, `oracle`, ...
    pub baselines: Vec<String>,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ReportSpec {
    #[serde(default, rename = "figure")]
    pub figures: Vec<FigureSpec>,
    #[serde(default, rename = "table")]
    pub tables: Vec<TableSpec>,
}

/// A bar figure of rewards normalised per condition.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FigureSpec {
    pub name: String,
    pub title: String,
    pub conditions: Vec<String>,
    pub policies: Vec<String>,
    pub normalise_to: Normaliser,
    /// Numbers the paper publishes for this figure.
    #[serde(default)]
    pub published: Vec<Published>,
    /// Orderings the paper states (`better` beats `than` on a condition or on the mean).
    #[serde(default)]
    pub claim: Vec<Claim>,
}

/// The reference policy of each condition: one policy everywhere, or one per condition.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Normaliser {
    Policy(String),
    PerCondition(BTreeMap<String, String>),
}

impl Normaliser {
    pub fn policy_for(&self, condition: &str) -> Option<&str> {
        match self {
            Normaliser::Policy(p) => Some(p),
            Normaliser::PerCondition(map) => map.get(condition).map(|s| s.as_str()),
        }
    }
}

/// A published normalised reward (or, with `minus`, a gap between two policies).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Published {
    pub condition: String,
    pub policy: String,
    #[serde(default)]
    pub minus: Option<String>,
    pub value: f64,
    pub source: String,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Claim {
    pub better: String,
    pub than: String,
    /// A condition, or `mean` (the mean over the figure's conditions).
    pub on: String,
    pub source: String,
}

/// A table of relative differences of one policy from a reference policy (paired).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TableSpec {
    pub name: String,
    pub title: String,
    pub policy: String,
    pub relative_to: String,
    pub conditions: Vec<String>,
    #[serde(default)]
    pub published: Vec<PublishedRow>,
}

/// One published row: relative differences in percent.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PublishedRow {
    pub condition: String,
    pub reward_pct: f64,
    pub yield_pct: f64,
    pub n_pct: f64,
    pub leaching_pct: f64,
}

/// Budgets of one profile.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// Training episodes of a single-task policy and of the first task of a sequence.
    pub first_task_episodes: u64,
    /// Training episodes of every later task of a sequence.
    pub later_task_episodes: u64,
    /// Evaluation episodes on generated (`wgen`) conditions; fixed years need one.
    pub wgen_eval_episodes: u32,
    /// Training seeds: every learned policy is trained once per seed.
    pub seeds: Vec<u64>,
    /// Threads of one training unit.
    #[serde(default = "one")]
    pub threads: usize,
    /// Units run at the same time (`--jobs` overrides).
    #[serde(default = "one")]
    pub jobs: usize,
    #[serde(default)]
    pub checkpoint_every: Option<u64>,
    #[serde(default)]
    pub dqn: DqnHyper,
    #[serde(default)]
    pub ppo: PpoHyper,
    #[serde(default)]
    pub oracle: OracleSettings,
    /// The former list of extra `crl` command-line options: refused unless empty (`crl`
    /// replaces it); kept, empty, in `experiment.json` as results folders hold it.
    #[serde(default)]
    pub crl_args: Vec<String>,
    /// Strategy settings of every `cropcrl crl` unit (e.g. `crl = { ewc_lambda = 1000.0 }`);
    /// left out of `experiment.json` when none is set.
    #[serde(default, skip_serializing_if = "CrlOverrides::is_empty")]
    pub crl: CrlOverrides,
    /// DQN sequences of one seed that start with the same condition train that first task
    /// once: the first of them (fine-tuning, EWC or distillation) lends it to the others
    /// (`crl --first-task-from`), which end as if they had trained it themselves.
    #[serde(default)]
    pub share_first_task: bool,
}

fn one() -> usize {
    1
}

/// `cropcrl train --algo dqn` options; unset ones keep the command's defaults.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DqnHyper {
    pub lr: Option<f64>,
    pub gamma: Option<f64>,
    pub batch_size: Option<usize>,
    pub learning_starts: Option<u64>,
    pub train_freq: Option<u64>,
    pub buffer_size: Option<usize>,
    pub eps_decay_steps: Option<u64>,
    pub target_update_interval: Option<u64>,
    /// Steps of the TD return (`--n-step`).
    pub n_step: Option<usize>,
    /// Double DQN targets (van Hasselt et al. 2016; `--double-dqn`).
    #[serde(default)]
    pub double_dqn: bool,
    /// Dueling Q-network head (Wang et al. 2016; `--dueling`).
    #[serde(default)]
    pub dueling: bool,
}

/// `cropcrl train --algo ppo` options.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PpoHyper {
    pub lr: Option<f64>,
    pub gamma: Option<f64>,
    pub batch_size: Option<usize>,
    pub n_steps: Option<usize>,
    pub n_epochs: Option<usize>,
    pub gae_lambda: Option<f64>,
    /// The untrained policy applies nothing with this probability each day
    /// (`--initial-noop-prob`, an action prior on the actor's last layer).
    pub initial_noop_prob: Option<f64>,
}

/// `cropcrl crl` strategy options (named as its long options, `_` for `-`); unset ones keep
/// the command's defaults, and the command refuses those its method does not use.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CrlOverrides {
    pub ewc_lambda: Option<f64>,
    pub fisher_samples: Option<usize>,
    pub fisher_objective: Option<DqnFisherObjective>,
    pub online_ewc_decay: Option<f64>,
    pub memory_size: Option<usize>,
    pub rehearsal_conservative: Option<f64>,
    pub distill_weight: Option<f64>,
    pub distill_memory: Option<usize>,
    pub distill_loss: Option<DistillLossName>,
    pub distill_temperature: Option<f32>,
    pub select_every: Option<u64>,
}

impl CrlOverrides {
    /// No option set.
    pub fn is_empty(&self) -> bool {
        self == &CrlOverrides::default()
    }

    /// Set the strategy options of a crl request (unset ones keep its values).
    pub fn apply(&self, r: &mut CrlRequest) {
        r.ewc_lambda = self.ewc_lambda.or(r.ewc_lambda);
        r.fisher_samples = self.fisher_samples.or(r.fisher_samples);
        r.fisher_objective = self.fisher_objective.or(r.fisher_objective);
        r.online_ewc_decay = self.online_ewc_decay.or(r.online_ewc_decay);
        r.memory_size = self.memory_size.or(r.memory_size);
        r.rehearsal_conservative = self.rehearsal_conservative.or(r.rehearsal_conservative);
        r.distill_weight = self.distill_weight.or(r.distill_weight);
        r.distill_memory = self.distill_memory.or(r.distill_memory);
        r.distill_loss = self.distill_loss.or(r.distill_loss);
        r.distill_temperature = self.distill_temperature.or(r.distill_temperature);
        r.select_every = self.select_every.or(r.select_every);
    }
}

/// The oracle's search grid (`cropcrl simulate --oracle-*`).
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OracleSettings {
    pub days: Option<String>,
    pub amounts: Option<String>,
    pub max_applications: Option<usize>,
}

impl DqnHyper {
    /// The agent settings these give (unset ones keep the command's defaults).
    pub fn hyper_params(&self) -> HyperParams {
        HyperParams {
            lr: self.lr,
            gamma: self.gamma,
            batch_size: self.batch_size,
            learning_starts: self.learning_starts,
            train_freq: self.train_freq,
            buffer_size: self.buffer_size,
            eps_decay_steps: self.eps_decay_steps,
            target_update_interval: self.target_update_interval,
            n_step: self.n_step,
            double_dqn: self.double_dqn,
            dueling: self.dueling,
            ..HyperParams::default()
        }
    }
}

impl PpoHyper {
    /// The agent settings these give (unset ones keep the command's defaults).
    pub fn hyper_params(&self) -> HyperParams {
        HyperParams {
            lr: self.lr,
            gamma: self.gamma,
            batch_size: self.batch_size,
            n_steps: self.n_steps,
            n_epochs: self.n_epochs,
            gae_lambda: self.gae_lambda,
            initial_noop_prob: self.initial_noop_prob,
            ..HyperParams::default()
        }
    }
}

impl OracleSettings {
    /// Set the oracle's search grid of an evaluation (unset ones keep its defaults).
    pub fn apply(&self, r: &mut SimulateRequest) {
        if let Some(d) = &self.days {
            r.oracle_days = d.clone();
        }
        if let Some(a) = &self.amounts {
            r.oracle_amounts = a.clone();
        }
        if let Some(m) = self.max_applications {
            r.oracle_max_applications = m;
        }
    }
}

/// The algorithms units can name (continual methods: `cropcrl_continual::Method`).
pub const ALGOS: [&str; 2] = ["dqn", "ppo"];

impl Spec {
    /// Read and check a spec file.
    pub fn read(path: &Path) -> Result<Spec> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read the experiment spec {}", path.display()))?;
        Spec::parse(&text, &path.display().to_string())
    }

    /// Parse and check a spec; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Spec> {
        let spec: Spec = toml::from_str(text).map_err(|e| anyhow::anyhow!("{origin}: {e}"))?;
        spec.check().map_err(|e| anyhow::anyhow!("{origin}: {e}"))?;
        Ok(spec)
    }

    pub fn condition(&self, name: &str) -> Option<&ConditionSpec> {
        self.conditions.iter().find(|c| c.name == name)
    }

    pub fn policy(&self, name: &str) -> Option<&PolicySpec> {
        self.policies.iter().find(|p| p.name == name)
    }

    /// The profile of that name, or an error listing the known ones.
    pub fn profile(&self, name: &str) -> Result<&Profile> {
        self.profiles.get(name).with_context(|| {
            format!(
                "experiment {}: no profile {name:?} (known: {})",
                self.experiment.name,
                self.profiles.keys().cloned().collect::<Vec<_>>().join(", ")
            )
        })
    }

    /// Every cross-reference resolves, every name is unique.
    fn check(&self) -> Result<()> {
        unique("condition", self.conditions.iter().map(|c| c.name.as_str()))?;
        unique("policy", self.policies.iter().map(|p| p.name.as_str()))?;
        for c in &self.conditions {
            if !self.years.contains_key(&c.year) {
                bail!(
                    "condition {:?}: year: unknown year {:?} (known: {})",
                    c.name,
                    c.year,
                    self.years.keys().cloned().collect::<Vec<_>>().join(", ")
                );
            }
            cropcrl_env::task::parse_scenario(&c.scenario)
                .map_err(|e| anyhow::anyhow!("condition {:?}: scenario: {e}", c.name))?;
            if c.name.is_empty() || c.name.contains(['/', ',', ' ']) {
                bail!(
                    "condition {:?}: name: give a short name without '/', ',' or spaces",
                    c.name
                );
            }
        }
        for (key, y) in &self.years {
            cropcrl_env::task::parse_scenario(&y.standin.scenario)
                .map_err(|e| anyhow::anyhow!("years.{key}.standin.scenario: {e}"))?;
        }
        let cond = |what: &str, name: &str| -> Result<()> {
            if self.condition(name).is_none() {
                bail!(
                    "{what}: unknown condition {name:?} (known: {})",
                    self.conditions
                        .iter()
                        .map(|c| c.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
            Ok(())
        };
        for c in &self.evaluation.conditions {
            cond("evaluation.conditions", c)?;
        }
        for b in &self.evaluation.baselines {
            b.parse::<cropcrl_env::Baseline>()
                .map_err(|e| anyhow::anyhow!("evaluation.baselines: {b:?}: {e}"))?;
        }
        for p in &self.policies {
            self.check_policy(p, &cond)?;
        }
        let known = |name: &str| {
            self.policy(name).is_some() || self.evaluation.baselines.iter().any(|b| b == name)
        };
        for f in &self.report.figures {
            let what = format!("report.figure {:?}", f.name);
            for c in &f.conditions {
                cond(&format!("{what}: conditions"), c)?;
                if !self.evaluation.conditions.contains(c) {
                    bail!("{what}: conditions: {c:?} is not in evaluation.conditions");
                }
                if f.normalise_to.policy_for(c).is_none() {
                    bail!("{what}: normalise_to: no policy for condition {c:?}");
                }
            }
            let mut names: Vec<&str> = f.policies.iter().map(|s| s.as_str()).collect();
            for c in &f.conditions {
                names.extend(f.normalise_to.policy_for(c));
            }
            names.extend(f.published.iter().map(|p| p.policy.as_str()));
            names.extend(f.published.iter().filter_map(|p| p.minus.as_deref()));
            names.extend(
                f.claim
                    .iter()
                    .flat_map(|c| [c.better.as_str(), c.than.as_str()]),
            );
            for n in names {
                if !known(n) {
                    bail!("{what}: unknown policy or baseline {n:?}");
                }
            }
            for c in &f.claim {
                if c.on != "mean" && !f.conditions.contains(&c.on) {
                    bail!(
                        "{what}: claim.on: {:?} is neither `mean` nor a figure condition",
                        c.on
                    );
                }
            }
        }
        for t in &self.report.tables {
            let what = format!("report.table {:?}", t.name);
            for n in [&t.policy, &t.relative_to] {
                if !known(n) {
                    bail!("{what}: unknown policy or baseline {n:?}");
                }
            }
            for c in t
                .conditions
                .iter()
                .chain(t.published.iter().map(|r| &r.condition))
            {
                cond(&format!("{what}: conditions"), c)?;
                if !self.evaluation.conditions.contains(c) {
                    bail!("{what}: {c:?} is not in evaluation.conditions");
                }
            }
        }
        if self.profiles.is_empty() {
            bail!("profiles: give at least one profile (smoke, quick, paper)");
        }
        for (name, p) in &self.profiles {
            if p.first_task_episodes == 0 || p.later_task_episodes == 0 {
                bail!("profiles.{name}: episode budgets must be at least 1");
            }
            if p.seeds.is_empty() {
                bail!("profiles.{name}: seeds: give at least one seed");
            }
            if p.threads == 0 || p.jobs == 0 || p.wgen_eval_episodes == 0 {
                bail!("profiles.{name}: threads, jobs and wgen_eval_episodes must be at least 1");
            }
            if !p.crl_args.is_empty() {
                bail!(
                    "profiles.{name}: crl_args (a list of command-line options) is replaced by \
                     the table `crl`, its options named with `_` for `-`, e.g. \
                     crl = {{ ewc_lambda = 1000.0 }}"
                );
            }
        }
        Ok(())
    }

    fn check_policy(&self, p: &PolicySpec, cond: &dyn Fn(&str, &str) -> Result<()>) -> Result<()> {
        let what = format!("policy {:?}", p.name);
        let kinds = [
            p.train.is_some(),
            p.train_each.is_some(),
            p.joint.is_some(),
            p.crl.is_some(),
            p.stage.is_some(),
        ];
        if kinds.iter().filter(|k| **k).count() != 1 {
            bail!("{what}: give exactly one of `train`, `train_each`, `joint`, `crl`, `stage`");
        }
        if self.evaluation.baselines.contains(&p.name) {
            bail!("{what}: the name is also a baseline");
        }
        let algo = |a: &str| -> Result<()> {
            if !ALGOS.contains(&a) {
                bail!("{what}: algo: {a:?} is not one of {}", ALGOS.join(", "));
            }
            Ok(())
        };
        if let Some(t) = &p.train {
            algo(&t.algo)?;
            cond(&format!("{what}: train.condition"), &t.condition)?;
        }
        if let Some(t) = &p.train_each {
            algo(&t.algo)?;
        }
        if let Some(j) = &p.joint {
            algo(&j.algo)?;
            if j.conditions.len() < 2 {
                bail!("{what}: joint.conditions: joint training needs at least two conditions");
            }
            for (i, n) in j.conditions.iter().enumerate() {
                if j.conditions[..i].contains(n) {
                    bail!("{what}: joint.conditions: {n:?} is listed twice");
                }
                cond(&format!("{what}: joint.conditions"), n)?;
                if self.condition(n).is_some_and(|c| c.wgen) {
                    bail!(
                        "{what}: joint.conditions: {n:?} is generated (wgen); joint training \
                         draws among fixed years only"
                    );
                }
            }
        }
        if let Some(c) = &p.crl {
            if c.method.parse::<cropcrl_continual::Method>().is_err() {
                let names: Vec<&str> = cropcrl_continual::Method::ALL
                    .iter()
                    .map(|m| m.name())
                    .collect();
                bail!(
                    "{what}: crl.method: {:?} is not one of {}",
                    c.method,
                    names.join(", ")
                );
            }
            if c.conditions.len() < 2 {
                bail!("{what}: crl.conditions: a sequence needs at least two conditions");
            }
            for n in &c.conditions {
                cond(&format!("{what}: crl.conditions"), n)?;
            }
        }
        if p.actions == PolicyActions::Sampled && !self.is_ppo(p) {
            bail!(
                "{what}: actions = \"sampled\" needs a PPO policy (train algo \"ppo\", crl \
                 method \"crl-ep\" or \"ppo\"); a DQN acts greedily"
            );
        }
        if let Some(s) = &p.stage {
            let Some(crl) = self.policy(&s.of).and_then(|o| o.crl.as_ref()) else {
                bail!("{what}: stage.of: {:?} is not a crl policy", s.of);
            };
            if s.task >= crl.conditions.len() {
                bail!(
                    "{what}: stage.task: {} but {:?} has {} tasks (0..{})",
                    s.task,
                    s.of,
                    crl.conditions.len(),
                    crl.conditions.len() - 1
                );
            }
        }
        Ok(())
    }
}

impl Spec {
    /// Whether the policy `p` is trained by PPO (a stage: its sequence's method).
    fn is_ppo(&self, p: &PolicySpec) -> bool {
        let crl_is_ppo = |c: &CrlSpec| matches!(c.method.as_str(), "crl-ep" | "ppo");
        if let Some(j) = &p.joint {
            return j.algo == "ppo";
        }
        match (&p.train, &p.train_each, &p.crl, &p.stage) {
            (Some(t), ..) => t.algo == "ppo",
            (_, Some(t), ..) => t.algo == "ppo",
            (_, _, Some(c), _) => crl_is_ppo(c),
            (_, _, _, Some(s)) => self
                .policy(&s.of)
                .and_then(|o| o.crl.as_ref())
                .is_some_and(crl_is_ppo),
            _ => false,
        }
    }
}

fn unique<'a>(what: &str, names: impl Iterator<Item = &'a str>) -> Result<()> {
    let mut seen = BTreeSet::new();
    for n in names {
        if !seen.insert(n) {
            bail!("{what} {n:?} is defined twice");
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) const MINI: &str = r#"
[experiment]
name = "mini"
section = "3.1"
title = "mini"

[years.a]
file = "Weather/IUAF8201.WTH"
standin = { wgen_seed = 1, calendar_year = 1982 }

[[condition]]
name = "a"
year = "a"

[[condition]]
name = "a-hot"
year = "a"
scenario = "t+3"

[[policy]]
name = "fixed"
train = { algo = "dqn", condition = "a" }

[evaluation]
conditions = ["a", "a-hot"]
seed = 7
baselines = ["none", "farmer:150"]

[[report.figure]]
name = "fig"
title = "t"
conditions = ["a", "a-hot"]
policies = ["fixed", "none"]
normalise_to = "fixed"

[profiles.smoke]
first_task_episodes = 2
later_task_episodes = 1
wgen_eval_episodes = 2
seeds = [0]
"#;

    #[test]
    fn a_valid_spec_parses_with_its_defaults() {
        let s = Spec::parse(MINI, "mini.toml").unwrap();
        assert_eq!(s.conditions[0].scenario, "none");
        assert_eq!(s.profile("smoke").unwrap().jobs, 1);
        assert_eq!(
            s.report.figures[0].normalise_to.policy_for("a-hot"),
            Some("fixed")
        );
        let e = s.profile("paper").unwrap_err().to_string();
        assert!(e.contains("known: smoke"), "{e}");
    }

    #[test]
    fn a_profile_dqn_table_becomes_train_options() {
        let spec = MINI.replace(
            "seeds = [0]\n",
            "seeds = [0]\ndqn = { batch_size = 128, n_step = 10, double_dqn = true, dueling = true }\n",
        );
        let s = Spec::parse(&spec, "mini.toml").unwrap();
        let hyper = s.profile("smoke").unwrap().dqn.hyper_params();
        assert_eq!(hyper.batch_size, Some(128));
        assert!(hyper.double_dqn && hyper.dueling);
        assert_eq!(
            hyper,
            HyperParams {
                batch_size: Some(128),
                n_step: Some(10),
                double_dqn: true,
                dueling: true,
                ..HyperParams::default()
            }
        );
        let plain = Spec::parse(MINI, "mini.toml").unwrap();
        assert_eq!(
            plain.profile("smoke").unwrap().dqn.hyper_params(),
            HyperParams::default()
        );
    }

    #[test]
    fn a_profile_crl_table_sets_the_crl_options_and_crl_args_is_refused() {
        let spec = MINI.replace(
            "seeds = [0]\n",
            "seeds = [0]\ncrl = { ewc_lambda = 1000.0, distill_loss = \"kl\", fisher_objective = \"td-loss\" }\n",
        );
        let s = Spec::parse(&spec, "mini.toml").unwrap();
        let mut r = CrlRequest {
            memory_size: Some(5),
            ..CrlRequest::default()
        };
        s.profile("smoke").unwrap().crl.apply(&mut r);
        assert_eq!(
            r,
            CrlRequest {
                ewc_lambda: Some(1000.0),
                distill_loss: Some(DistillLossName::Kl),
                fisher_objective: Some(DqnFisherObjective::TdLoss),
                memory_size: Some(5),
                ..CrlRequest::default()
            }
        );
        // experiment.json holds the profile: as before without crl options, read back equal
        let with = s.profile("smoke").unwrap();
        let json = serde_json::to_string(with).unwrap();
        assert_eq!(&serde_json::from_str::<Profile>(&json).unwrap(), with);
        let plain = Spec::parse(MINI, "mini.toml").unwrap();
        let json = serde_json::to_string(plain.profile("smoke").unwrap()).unwrap();
        assert!(
            json.contains(r#""crl_args":[],"share_first_task""#),
            "{json}"
        );
        let typo = MINI.replace("seeds = [0]\n", "seeds = [0]\ncrl = { ewc_lamda = 1.0 }\n");
        let e = Spec::parse(&typo, "x.toml").unwrap_err().to_string();
        assert!(
            e.starts_with("x.toml") && e.contains("unknown field `ewc_lamda`"),
            "{e}"
        );
        let loss = MINI.replace(
            "seeds = [0]\n",
            "seeds = [0]\ncrl = { distill_loss = \"l1\" }\n",
        );
        let e = Spec::parse(&loss, "x.toml").unwrap_err().to_string();
        assert!(e.contains("unknown variant `l1`"), "{e}");
        let old = MINI.replace(
            "seeds = [0]\n",
            "seeds = [0]\ncrl_args = [\"--ewc-lambda\", \"1000\"]\n",
        );
        let e = Spec::parse(&old, "x.toml").unwrap_err().to_string();
        assert!(
            e.starts_with("x.toml: profiles.smoke: crl_args") && e.contains("crl = {"),
            "{e}"
        );
    }

    #[test]
    fn unknown_fields_are_named_with_the_file_and_line() {
        let bad = MINI.replace("seed = 7", "seed = 7\nepisodes = 3");
        let e = Spec::parse(&bad, "x.toml").unwrap_err().to_string();
        assert!(e.starts_with("x.toml"), "{e}");
        assert!(e.contains("unknown field `episodes`"), "{e}");
        assert!(e.contains("line"), "{e}");
    }

    #[test]
    fn broken_references_are_reported_by_field() {
        let cases = [
            (
                MINI.replace("condition = \"a\" }", "condition = \"b\" }"),
                "policy \"fixed\": train.condition: unknown condition \"b\"",
            ),
            (
                MINI.replace("scenario = \"t+3\"", "scenario = \"x+3\""),
                "condition \"a-hot\": scenario",
            ),
            (
                MINI.replace("\"farmer:150\"]", "\"farmer:150\", \"magic\"]"),
                "evaluation.baselines: \"magic\"",
            ),
            (
                MINI.replace("policies = [\"fixed\", \"none\"]", "policies = [\"ghost\"]"),
                "report.figure \"fig\": unknown policy or baseline \"ghost\"",
            ),
            (
                MINI.replace("algo = \"dqn\"", "algo = \"sarsa\""),
                "algo: \"sarsa\" is not one of dqn, ppo",
            ),
        ];
        for (text, want) in cases {
            let e = Spec::parse(&text, "x.toml").unwrap_err().to_string();
            assert!(e.contains(want), "{e}\nwanted: {want}");
        }
    }

    #[test]
    fn sampled_actions_need_a_ppo_policy() {
        let policy = |algo: &str, actions: &str| {
            MINI.replace(
                "train = { algo = \"dqn\", condition = \"a\" }",
                &format!("train = {{ algo = \"{algo}\", condition = \"a\" }}\nactions = {actions}"),
            )
        };
        let e = Spec::parse(&policy("dqn", "\"sampled\""), "x.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("policy \"fixed\": actions = \"sampled\" needs a PPO policy"),
            "{e}"
        );
        let ppo = Spec::parse(&policy("ppo", "\"sampled\""), "x.toml").unwrap();
        assert_eq!(ppo.policies[0].actions, PolicyActions::Sampled);
        let greedy = Spec::parse(&policy("dqn", "\"greedy\""), "x.toml").unwrap();
        assert_eq!(greedy.policies[0].actions, PolicyActions::Greedy);
        let e = Spec::parse(&policy("ppo", "\"random\""), "x.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown variant `random`"), "{e}");
        // A stage inherits its sequence's method.
        let crl = |method: &str| {
            MINI.replace(
                "train = { algo = \"dqn\", condition = \"a\" }",
                &format!(
                    "crl = {{ method = \"{method}\", conditions = [\"a\", \"a-hot\"] }}\n\n\
                     [[policy]]\nname = \"first\"\nstage = {{ of = \"fixed\", task = 0 }}\n\
                     actions = \"sampled\""
                ),
            )
        };
        Spec::parse(&crl("crl-ep"), "x.toml").unwrap();
        let e = Spec::parse(&crl("crl-eq"), "x.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("policy \"first\": actions"), "{e}");
    }

    #[test]
    fn the_shipped_specs_parse() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../experiments");
        let mut n = 0;
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                let spec = Spec::read(&path).unwrap();
                for p in ["smoke", "quick", "paper"] {
                    spec.profile(p).unwrap();
                }
                // the medium runs of the paper's sections train three seeds, so their reports
                // give intervals over seeds
                if let Ok(medium) = spec.profile("medium") {
                    assert_eq!(medium.seeds, vec![0, 1, 2], "{}", path.display());
                }
                n += 1;
            }
        }
        assert!(n >= 3, "{n} specs");
        for section in ["sec31_heatwave", "sec32_climate", "sec33_uncertainty"] {
            let spec = Spec::read(&Path::new(dir).join(format!("{section}.toml"))).unwrap();
            assert!(
                spec.profile("medium").is_ok(),
                "{section} has a medium profile"
            );
        }
    }
}
