//! Policies: anything that maps observations to actions, learned or not. Baselines:
//!
//! | spec | what it does |
//! |---|---|
//! | `none` | no nitrogen |
//! | `farmer[:KG]` | one application at planting, `KG` kg N/ha (default 150) |
//! | `iuaf56`, `iuaf224` | the two rates of the IUAF9901 experiment (56, 224 kg N/ha), at planting |
//! | `split[:P:S[:V]]` | `P` kg at planting, then `S` kg on the first day the observed VSTAGE reaches `V` (default 40:80:6, a V6 side-dress) |
//! | `rainfed` | no irrigation |
//! | `irrigate:MM@EVERY_DAYS` | `MM` mm on the planting day and every `EVERY_DAYS` days after |
//! | `auto-irrigate:THRESHOLD_PCT` | DSSAT's automatic irrigation (IRRIG = A): when the available water of the top 30 cm falls to `THRESHOLD_PCT` % of its capacity (DUL - LL) or below, refill it to 100 % plus 5 mm (needs the `sw` layers in the observation) |
//! | `oracle` | the best open-loop schedule for the episode's weather ([`oracle`](crate::oracle)): N, and water in the irrigation and `all` modes |
//!
//! An N rule and a water rule combine with `+` (`farmer:150+auto-irrigate:50`); either alone
//! leaves the other at none (`none`, `rainfed`). A rule that applies what the action space
//! cannot give (N in the irrigation mode, water in the fertilization mode) is refused.
//!
//! A schedule is given by decision day (0 = planting day = DAP 0). An amount larger than one
//! action can give is spread over the following days (e.g. `iuaf224` in the 0..200 continuous
//! space: 200 then 24; 80 mm in the 0..50 mm levels: 50 then 30); in a discrete space the
//! remainder below one step is dropped (`iuaf224` in `Discrete(21)`: 200 then 20).

use crate::action::{Action, ActionSpace, DayManagement};
use crate::env::Env;
use crate::error::EnvError;
use crate::observation::ObservationSpace;
use crate::task::Task;
use cropcrl_crop::soil_layers::SoilLayers;
use cropcrl_crop::SeasonStatus;
use serde::Serialize;

/// What a policy learns about an episode before acting in it.
#[derive(Debug, Clone, Copy)]
pub struct EpisodeContext<'a> {
    pub seed: u64,
    pub observation_space: &'a ObservationSpace,
    pub action_space: &'a ActionSpace,
}

/// A policy, usable on any [`Env`] (with or without wrappers).
pub trait Policy: Send {
    fn name(&self) -> String;
    /// Called after `reset`, before the first `act` of an episode.
    fn begin_episode(&mut self, ctx: &EpisodeContext<'_>) -> Result<(), EnvError>;
    /// The action for this observation.
    fn act(&mut self, obs: &[f32]) -> Result<Action, EnvError>;
}

impl<P: Policy + ?Sized> Policy for Box<P> {
    fn name(&self) -> String {
        (**self).name()
    }
    fn begin_episode(&mut self, ctx: &EpisodeContext<'_>) -> Result<(), EnvError> {
        (**self).begin_episode(ctx)
    }
    fn act(&mut self, obs: &[f32]) -> Result<Action, EnvError> {
        (**self).act(obs)
    }
}

/// Turns amounts due into actions of the episode's space, carrying what one action cannot give.
#[derive(Debug, Clone, Default)]
struct Dispenser {
    space: Option<ActionSpace>,
    pending: DayManagement,
}

impl Dispenser {
    fn begin(&mut self, space: ActionSpace) {
        self.space = Some(space);
        self.pending = DayManagement::default();
    }

    fn give(&mut self, due: DayManagement, policy: &str) -> Result<Action, EnvError> {
        let err = |message: String| EnvError::Policy {
            policy: policy.into(),
            message,
        };
        let space = self
            .space
            .ok_or_else(|| err("act() called before begin_episode()".into()))?;
        if due.n_kg_ha > 0.0 && space.max_kg_ha() == 0.0 {
            return Err(err(format!(
                "applies N, which the {:?} action mode does not give",
                space.mode()
            )));
        }
        if due.irrigation_mm > 0.0 && space.max_irrigation_mm() == 0.0 {
            return Err(err(format!(
                "irrigates, which the {:?} action mode does not do (use --actions irrigation or all)",
                space.mode()
            )));
        }
        self.pending.n_kg_ha += due.n_kg_ha;
        self.pending.irrigation_mm += due.irrigation_mm;
        let (action, given) = space.largest_within_day(self.pending);
        self.pending.n_kg_ha -= given.n_kg_ha;
        self.pending.irrigation_mm -= given.irrigation_mm;
        let smallest = space.smallest();
        if self.pending.n_kg_ha < smallest.n_kg_ha - 1e-9 {
            self.pending.n_kg_ha = 0.0;
        }
        if self.pending.irrigation_mm < smallest.irrigation_mm - 1e-9 {
            self.pending.irrigation_mm = 0.0;
        }
        Ok(action)
    }
}

/// One part of a baseline (its N or its water): the amount it wants applied on a decision day
/// (kg N/ha or mm), from the day and the observation.
trait DoseRule: Send {
    fn begin(&mut self, ctx: &EpisodeContext<'_>) -> Result<(), String>;
    fn due(&mut self, day: u32, obs: &[f32]) -> f64;
}

/// Amounts on given decision days.
#[derive(Debug, Clone)]
struct Dated(Vec<(u32, f64)>);

impl DoseRule for Dated {
    fn begin(&mut self, _ctx: &EpisodeContext<'_>) -> Result<(), String> {
        Ok(())
    }
    fn due(&mut self, day: u32, _obs: &[f32]) -> f64 {
        due_on(&self.0, day)
    }
}

/// What a dated list `(decision day, amount)` gives on `day`.
fn due_on(list: &[(u32, f64)], day: u32) -> f64 {
    list.iter().filter(|(d, _)| *d == day).map(|(_, a)| a).sum()
}

/// `amount` on decision day 0 and every `every_days` days after.
#[derive(Debug, Clone)]
struct Every {
    amount: f64,
    every_days: u32,
}

impl DoseRule for Every {
    fn begin(&mut self, _ctx: &EpisodeContext<'_>) -> Result<(), String> {
        Ok(())
    }
    fn due(&mut self, day: u32, _obs: &[f32]) -> f64 {
        if day.is_multiple_of(self.every_days) {
            self.amount
        } else {
            0.0
        }
    }
}

/// Planting dose plus a side-dress when the observed VSTAGE first reaches a leaf number.
#[derive(Debug, Clone)]
struct SideDress {
    at_planting_kg_ha: f64,
    side_dress_kg_ha: f64,
    at_vstage: f64,
    vstage_index: usize,
    vstage_scale: f64,
    side_dressed: bool,
}

impl DoseRule for SideDress {
    fn begin(&mut self, ctx: &EpisodeContext<'_>) -> Result<(), String> {
        let space = ctx.observation_space;
        self.vstage_index = space
            .index_of("vstage")
            .ok_or("needs the `vstage` field in the observation")?;
        self.vstage_scale = space.fields[self.vstage_index].scale as f64;
        self.side_dressed = false;
        Ok(())
    }
    fn due(&mut self, day: u32, obs: &[f32]) -> f64 {
        let mut due = if day == 0 {
            self.at_planting_kg_ha
        } else {
            0.0
        };
        let vstage = obs
            .get(self.vstage_index)
            .map(|v| *v as f64 * self.vstage_scale)
            .unwrap_or(0.0);
        if day > 0 && !self.side_dressed && vstage >= self.at_vstage {
            due += self.side_dress_kg_ha;
            self.side_dressed = true;
        }
        due
    }
}

/// Depth whose available water DSSAT's automatic irrigation manages by default (IMDEP), cm.
pub const AUTO_IRRIGATION_DEPTH_CM: f64 = 30.0;

/// DSSAT's automatic irrigation (DSSAT-CSM IRRIG.for, IRRIG = A, subroutine SWDEFICIT): the
/// available water of the managed depth, `sum (SW - LL) dz / sum (DUL - LL) dz`; at or below
/// the threshold, irrigate `sum (DUL - LL) dz - sum (SW - LL) dz` (refill to 100 %, ITHRU)
/// plus 5 mm for the day's evaporation and transpiration.
#[derive(Debug, Clone)]
struct AutoIrrigate {
    threshold_pct: f64,
    /// Per layer of the managed depth: (observation index of its `sw`, its scale, cm of the
    /// layer within the managed depth, LL, DUL).
    layers: Vec<(usize, f64, f64, f64, f64)>,
    soil: SoilLayers,
}

impl AutoIrrigate {
    fn new(threshold_pct: f64, task: &Task) -> Result<AutoIrrigate, String> {
        let soil = SoilLayers::from_profile(&task.field.soil)
            .map_err(|m| format!("the soil of task {}: {m}", task.name))?;
        Ok(AutoIrrigate {
            threshold_pct,
            layers: Vec::new(),
            soil,
        })
    }

    /// Available water of the managed depth (fraction of its capacity) and the refill, mm.
    fn deficit(&self, obs: &[f32]) -> (f64, f64) {
        let (mut capacity_cm, mut water_cm) = (0.0, 0.0);
        for &(i, scale, dz, ll, dul) in &self.layers {
            let sw = obs.get(i).map(|v| *v as f64 * scale).unwrap_or(dul);
            capacity_cm += (dul - ll) * dz;
            water_cm += (sw - ll) * dz;
        }
        (
            water_cm / capacity_cm,
            (capacity_cm - water_cm).max(0.0) * 10.0,
        )
    }
}

impl DoseRule for AutoIrrigate {
    fn begin(&mut self, ctx: &EpisodeContext<'_>) -> Result<(), String> {
        let space = ctx.observation_space;
        let s = &self.soil;
        self.layers.clear();
        for l in 0..s.n {
            let dz = (s.bottom_cm[l].min(AUTO_IRRIGATION_DEPTH_CM) - s.top_cm[l]).max(0.0);
            if dz <= 0.0 {
                continue;
            }
            let name = format!("sw{}", l + 1);
            let i = space.index_of(&name).ok_or_else(|| {
                format!(
                    "needs the `{name}` field in the observation (the soil water of the top 30 cm)"
                )
            })?;
            let scale = space.fields[i].scale as f64;
            self.layers.push((i, scale, dz, s.ll[l], s.dul[l]));
        }
        if self.layers.iter().map(|l| (l.4 - l.3) * l.2).sum::<f64>() <= 0.0 {
            return Err("the top 30 cm of the soil hold no available water".into());
        }
        Ok(())
    }
    fn due(&mut self, _day: u32, obs: &[f32]) -> f64 {
        let (available, refill_mm) = self.deficit(obs);
        if available <= self.threshold_pct * 0.01 {
            refill_mm + 5.0
        } else {
            0.0
        }
    }
}

/// A baseline's N rule and water rule, played through the episode's action space.
struct RulePolicy {
    name: String,
    nitrogen: Box<dyn DoseRule>,
    water: Box<dyn DoseRule>,
    day: u32,
    dispenser: Dispenser,
}

impl Policy for RulePolicy {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn begin_episode(&mut self, ctx: &EpisodeContext<'_>) -> Result<(), EnvError> {
        let err = |message: String| EnvError::Policy {
            policy: self.name.clone(),
            message,
        };
        self.nitrogen.begin(ctx).map_err(err)?;
        self.water.begin(ctx).map_err(err)?;
        self.day = 0;
        self.dispenser.begin(*ctx.action_space);
        Ok(())
    }
    fn act(&mut self, obs: &[f32]) -> Result<Action, EnvError> {
        let due = DayManagement {
            n_kg_ha: self.nitrogen.due(self.day, obs),
            irrigation_mm: self.water.due(self.day, obs),
        };
        self.day += 1;
        self.dispenser.give(due, &self.name)
    }
}

/// An open-loop schedule: `(decision day, kg N/ha)` and `(decision day, mm)`, day 0 = planting.
#[derive(Debug, Clone)]
pub struct SchedulePolicy {
    name: String,
    schedule: Vec<(u32, f64)>,
    irrigation: Vec<(u32, f64)>,
    day: u32,
    dispenser: Dispenser,
}

impl SchedulePolicy {
    /// Fertilizer on these days, no irrigation.
    pub fn new(name: &str, schedule: Vec<(u32, f64)>) -> SchedulePolicy {
        SchedulePolicy {
            name: name.into(),
            schedule,
            irrigation: Vec::new(),
            day: 0,
            dispenser: Dispenser::default(),
        }
    }

    /// With irrigation `(decision day, mm)` too.
    pub fn with_irrigation(mut self, irrigation: Vec<(u32, f64)>) -> SchedulePolicy {
        self.irrigation = irrigation;
        self
    }

    pub fn schedule(&self) -> &[(u32, f64)] {
        &self.schedule
    }

    pub fn irrigation(&self) -> &[(u32, f64)] {
        &self.irrigation
    }
}

impl Policy for SchedulePolicy {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn begin_episode(&mut self, ctx: &EpisodeContext<'_>) -> Result<(), EnvError> {
        self.day = 0;
        self.dispenser.begin(*ctx.action_space);
        Ok(())
    }
    fn act(&mut self, _obs: &[f32]) -> Result<Action, EnvError> {
        let due = DayManagement {
            n_kg_ha: due_on(&self.schedule, self.day),
            irrigation_mm: due_on(&self.irrigation, self.day),
        };
        self.day += 1;
        self.dispenser.give(due, &self.name)
    }
}

/// The N part of a baseline named on the command line.
#[derive(Debug, Clone, PartialEq)]
pub enum NitrogenBaseline {
    NoNitrogen,
    Farmer(f64),
    Iuaf56,
    Iuaf224,
    Split {
        planting: f64,
        side_dress: f64,
        vstage: f64,
    },
    /// `(decision day, kg N/ha)` as written (`n:28=20,42=40`), day 0 = planting.
    Schedule(Vec<(u32, f64)>),
}

/// The water part of a baseline named on the command line.
#[derive(Debug, Clone, PartialEq)]
pub enum WaterBaseline {
    Rainfed,
    /// `mm` on the planting day and every `every_days` days after.
    Every {
        mm: f64,
        every_days: u32,
    },
    /// DSSAT's automatic irrigation at this threshold, % of the available water of the top 30 cm.
    Auto {
        threshold_pct: f64,
    },
    /// `(decision day, mm)` as written (`water:49=20,63=20`), day 0 = planting.
    Schedule(Vec<(u32, f64)>),
}

/// A baseline named on the command line: an N rule and a water rule, or the oracle (built
/// separately: it needs the task and the backend).
#[derive(Debug, Clone, PartialEq)]
pub enum Baseline {
    Rules {
        nitrogen: NitrogenBaseline,
        water: WaterBaseline,
    },
    Oracle,
}

/// Default amount of the farmer practice, kg N/ha at planting.
pub const FARMER_DEFAULT_KG_HA: f64 = 150.0;

const KNOWN: &str = "expected an N rule (none, farmer[:KG], iuaf56, iuaf224, split[:P:S[:V]], \
                     n:DAP=KG,...), a water rule (rainfed, irrigate:MM@EVERY_DAYS, \
                     auto-irrigate:THRESHOLD_PCT, water:DAP=MM,...), both joined by `+`, or oracle";

/// One part of a spec: an N rule or a water rule.
enum Part {
    Nitrogen(NitrogenBaseline),
    Water(WaterBaseline),
    Oracle,
}

fn parse_part(part: &str, err: &dyn Fn(&str) -> EnvError) -> Result<Part, EnvError> {
    let num = |s: &str, what: &str| -> Result<f64, EnvError> {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| err(&format!("{what} {s:?} is not a number")))?;
        if !(0.0..=1000.0).contains(&v) {
            return Err(err(&format!("{what} {v} is outside 0..1000")));
        }
        Ok(v)
    };
    let mut parts = part.split(':');
    let head = parts.next().unwrap_or("").trim();
    let rest: Vec<&str> = parts.collect();
    let no_args = |p: Part| {
        if rest.is_empty() {
            Ok(p)
        } else {
            Err(err(&format!("{head} takes no parameters")))
        }
    };
    let n = |b: NitrogenBaseline| Part::Nitrogen(b);
    match head {
        "none" | "no-n" | "non" => no_args(n(NitrogenBaseline::NoNitrogen)),
        "iuaf56" => no_args(n(NitrogenBaseline::Iuaf56)),
        "iuaf224" => no_args(n(NitrogenBaseline::Iuaf224)),
        "oracle" => no_args(Part::Oracle),
        "rainfed" => no_args(Part::Water(WaterBaseline::Rainfed)),
        "farmer" => match rest.as_slice() {
            [] => Ok(n(NitrogenBaseline::Farmer(FARMER_DEFAULT_KG_HA))),
            [kg] => Ok(n(NitrogenBaseline::Farmer(num(kg, "amount")?))),
            _ => Err(err("expected farmer or farmer:KG")),
        },
        "split" => {
            let (p, s, v) = match rest.as_slice() {
                [] => (40.0, 80.0, 6.0),
                [p, s] => (
                    num(p, "planting amount")?,
                    num(s, "side-dress amount")?,
                    6.0,
                ),
                [p, s, v] => (
                    num(p, "planting amount")?,
                    num(s, "side-dress amount")?,
                    num(v, "leaf stage")?,
                ),
                _ => return Err(err("expected split, split:P:S or split:P:S:V")),
            };
            Ok(n(NitrogenBaseline::Split {
                planting: p,
                side_dress: s,
                vstage: v,
            }))
        }
        "irrigate" => {
            let spec = match rest.as_slice() {
                [spec] => *spec,
                _ => return Err(err("expected irrigate:MM@EVERY_DAYS, e.g. irrigate:25@7")),
            };
            let (mm, every) = spec
                .split_once('@')
                .ok_or_else(|| err("expected irrigate:MM@EVERY_DAYS, e.g. irrigate:25@7"))?;
            let every_days: u32 = every
                .trim()
                .parse()
                .ok()
                .filter(|d| *d >= 1)
                .ok_or_else(|| err(&format!("EVERY_DAYS {every:?} is not a whole number >= 1")))?;
            Ok(Part::Water(WaterBaseline::Every {
                mm: num(mm, "irrigation amount")?,
                every_days,
            }))
        }
        "n" | "water" => {
            let [list] = rest.as_slice() else {
                return Err(err(&format!(
                    "expected {head}:DAP=AMOUNT,..., e.g. {head}:28=40,56=20"
                )));
            };
            let days = dated_list(list, &num, err)?;
            Ok(if head == "n" {
                n(NitrogenBaseline::Schedule(days))
            } else {
                Part::Water(WaterBaseline::Schedule(days))
            })
        }
        "auto-irrigate" => match rest.as_slice() {
            [t] => {
                let threshold_pct = num(t, "threshold")?;
                if threshold_pct > 100.0 {
                    return Err(err(&format!(
                        "threshold {threshold_pct} is outside 0..100 % of the available water"
                    )));
                }
                Ok(Part::Water(WaterBaseline::Auto { threshold_pct }))
            }
            _ => Err(err(
                "expected auto-irrigate:THRESHOLD_PCT, e.g. auto-irrigate:50",
            )),
        },
        _ => Err(err(&format!("unknown policy {head:?}; {KNOWN}"))),
    }
}

/// `DAP=AMOUNT,...` (days after planting, whole and strictly increasing).
fn dated_list(
    list: &str,
    num: &dyn Fn(&str, &str) -> Result<f64, EnvError>,
    err: &dyn Fn(&str) -> EnvError,
) -> Result<Vec<(u32, f64)>, EnvError> {
    let mut days: Vec<(u32, f64)> = Vec::new();
    for item in list.split(',') {
        let (day, amount) = item
            .split_once('=')
            .ok_or_else(|| err(&format!("{item:?} is not DAP=AMOUNT")))?;
        let day: u32 = day.trim().parse().map_err(|_| {
            err(&format!(
                "day {day:?} is not a whole number of days after planting"
            ))
        })?;
        if days.last().is_some_and(|(last, _)| *last >= day) {
            return Err(err(&format!("day {day} is not after the day before it")));
        }
        days.push((day, num(amount, "amount")?));
    }
    Ok(days)
}

impl std::str::FromStr for Baseline {
    type Err = EnvError;
    fn from_str(text: &str) -> Result<Baseline, EnvError> {
        let t = text.trim().to_ascii_lowercase();
        let err = |m: &str| EnvError::Policy {
            policy: text.into(),
            message: m.into(),
        };
        let (mut nitrogen, mut water, mut oracle) = (None, None, false);
        for part in t.split('+') {
            match parse_part(part, &err)? {
                Part::Nitrogen(b) if nitrogen.is_none() => nitrogen = Some(b),
                Part::Water(b) if water.is_none() => water = Some(b),
                Part::Oracle => oracle = true,
                _ => return Err(err("give at most one N rule and one water rule")),
            }
        }
        if oracle {
            return if nitrogen.is_none() && water.is_none() {
                Ok(Baseline::Oracle)
            } else {
                Err(err(
                    "the oracle searches N and water itself: give `oracle` alone",
                ))
            };
        }
        Ok(Baseline::Rules {
            nitrogen: nitrogen.unwrap_or(NitrogenBaseline::NoNitrogen),
            water: water.unwrap_or(WaterBaseline::Rainfed),
        })
    }
}

impl NitrogenBaseline {
    fn name(&self) -> String {
        match self {
            NitrogenBaseline::NoNitrogen => "none".into(),
            NitrogenBaseline::Farmer(kg) => format!("farmer:{kg}"),
            NitrogenBaseline::Iuaf56 => "iuaf56".into(),
            NitrogenBaseline::Iuaf224 => "iuaf224".into(),
            NitrogenBaseline::Split {
                planting,
                side_dress,
                vstage,
            } => format!("split:{planting}:{side_dress}:{vstage}"),
            NitrogenBaseline::Schedule(days) => format!("n:{}", dated_text(days)),
        }
    }

    fn rule(&self) -> Box<dyn DoseRule> {
        let at_planting = |kg: f64| Box::new(Dated(vec![(0, kg)]));
        match self {
            NitrogenBaseline::NoNitrogen => Box::new(Dated(vec![])),
            NitrogenBaseline::Farmer(kg) => at_planting(*kg),
            NitrogenBaseline::Iuaf56 => at_planting(56.0),
            NitrogenBaseline::Iuaf224 => at_planting(224.0),
            NitrogenBaseline::Schedule(days) => Box::new(Dated(days.clone())),
            NitrogenBaseline::Split {
                planting,
                side_dress,
                vstage,
            } => Box::new(SideDress {
                at_planting_kg_ha: *planting,
                side_dress_kg_ha: *side_dress,
                at_vstage: *vstage,
                vstage_index: 0,
                vstage_scale: 1.0,
                side_dressed: false,
            }),
        }
    }
}

impl WaterBaseline {
    fn name(&self) -> String {
        match self {
            WaterBaseline::Rainfed => "rainfed".into(),
            WaterBaseline::Every { mm, every_days } => format!("irrigate:{mm}@{every_days}"),
            WaterBaseline::Auto { threshold_pct } => format!("auto-irrigate:{threshold_pct}"),
            WaterBaseline::Schedule(days) => format!("water:{}", dated_text(days)),
        }
    }

    fn rule(&self, task: &Task) -> Result<Box<dyn DoseRule>, String> {
        Ok(match self {
            WaterBaseline::Rainfed => Box::new(Dated(vec![])),
            WaterBaseline::Every { mm, every_days } => Box::new(Every {
                amount: *mm,
                every_days: *every_days,
            }),
            WaterBaseline::Auto { threshold_pct } => {
                Box::new(AutoIrrigate::new(*threshold_pct, task)?)
            }
            WaterBaseline::Schedule(days) => Box::new(Dated(days.clone())),
        })
    }
}

/// `DAP=AMOUNT,...` as the spec writes it.
fn dated_text(days: &[(u32, f64)]) -> String {
    let items: Vec<String> = days.iter().map(|(d, x)| format!("{d}={x}")).collect();
    items.join(",")
}

impl Baseline {
    /// The N-only baseline of a rule (rainfed).
    pub fn nitrogen(rule: NitrogenBaseline) -> Baseline {
        Baseline::Rules {
            nitrogen: rule,
            water: WaterBaseline::Rainfed,
        }
    }

    /// The policy on `task` (whose soil the automatic irrigation reads); `None` for the oracle,
    /// which also needs a backend: see [`crate::oracle::OraclePolicy`].
    pub fn policy(&self, task: &Task) -> Result<Option<Box<dyn Policy>>, EnvError> {
        let Baseline::Rules { nitrogen, water } = self else {
            return Ok(None);
        };
        let name = match water {
            WaterBaseline::Rainfed => nitrogen.name(),
            _ if *nitrogen == NitrogenBaseline::NoNitrogen => water.name(),
            _ => format!("{}+{}", nitrogen.name(), water.name()),
        };
        let water = water.rule(task).map_err(|message| EnvError::Policy {
            policy: name.clone(),
            message,
        })?;
        Ok(Some(Box::new(RulePolicy {
            name,
            nitrogen: nitrogen.rule(),
            water,
            day: 0,
            dispenser: Dispenser::default(),
        })))
    }
}

/// The outcome of one episode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EpisodeSummary {
    pub seed: u64,
    pub reward: f64,
    pub yield_kg_ha: f64,
    pub n_applied_kg_ha: f64,
    pub n_leached_kg_ha: f64,
    /// `(DAP, kg N/ha)` of each non-zero application.
    pub applications: Vec<(i32, f64)>,
    /// Irrigation applied by the policy, mm.
    #[serde(skip_serializing_if = "is_zero")]
    pub irrigation_mm: f64,
    /// `(DAP, mm)` of each irrigation.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub irrigations: Vec<(i32, f64)>,
    pub steps: u32,
    pub status: SeasonStatus,
    pub terminated: bool,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// Run one episode of `policy` on `env` from `seed`.
pub fn run_episode<E: Env + ?Sized, P: Policy + ?Sized>(
    env: &mut E,
    policy: &mut P,
    seed: u64,
) -> Result<EpisodeSummary, EnvError> {
    let mut obs = vec![0.0; env.observation_space().dim()];
    env.reset_into(seed, &mut obs)?;
    let space = *env.action_space();
    policy.begin_episode(&EpisodeContext {
        seed,
        observation_space: env.observation_space(),
        action_space: &space,
    })?;
    let mut reward = 0.0;
    let (mut applications, mut irrigations) = (Vec::new(), Vec::new());
    loop {
        let action = policy.act(&obs)?;
        let day = space.day(action)?;
        let core = env.step_into(action, &mut obs)?;
        reward += core.reward;
        if day.n_kg_ha > 0.0 || day.irrigation_mm > 0.0 {
            let dap = env.info()?.summary.dap;
            if day.n_kg_ha > 0.0 {
                applications.push((dap, day.n_kg_ha));
            }
            if day.irrigation_mm > 0.0 {
                irrigations.push((dap, day.irrigation_mm));
            }
        }
        if core.done() {
            let info = env.info()?;
            return Ok(EpisodeSummary {
                seed,
                reward,
                yield_kg_ha: info.summary.yield_kg_ha,
                n_applied_kg_ha: info.summary.n_applied_kg_ha,
                n_leached_kg_ha: info.summary.leached_kg_ha,
                applications,
                irrigation_mm: info.summary.irrigation_mm,
                irrigations,
                steps: info.summary.steps,
                status: info.summary.status,
                terminated: core.terminated,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rules(n: NitrogenBaseline, w: WaterBaseline) -> Baseline {
        Baseline::Rules {
            nitrogen: n,
            water: w,
        }
    }

    #[test]
    fn baselines_parse_with_clear_errors() {
        let parse = |s: &str| s.parse::<Baseline>();
        use NitrogenBaseline as N;
        assert_eq!(parse("none").unwrap(), Baseline::nitrogen(N::NoNitrogen));
        assert_eq!(
            parse("farmer").unwrap(),
            Baseline::nitrogen(N::Farmer(150.0))
        );
        assert_eq!(
            parse("Farmer:90").unwrap(),
            Baseline::nitrogen(N::Farmer(90.0))
        );
        assert_eq!(
            parse("split:60:90:8").unwrap(),
            Baseline::nitrogen(N::Split {
                planting: 60.0,
                side_dress: 90.0,
                vstage: 8.0
            })
        );
        assert_eq!(parse("oracle").unwrap(), Baseline::Oracle);
        let e = parse("farmer:lots").unwrap_err().to_string();
        assert!(e.contains("\"lots\" is not a number"), "{e}");
        let e = parse("magic").unwrap_err().to_string();
        assert!(e.contains("unknown policy") && e.contains("iuaf224"), "{e}");
        assert!(e.contains("auto-irrigate:THRESHOLD_PCT"), "{e}");
        assert!(parse("iuaf56:3").is_err());
        assert!(parse("farmer:-5").is_err());
    }

    #[test]
    fn water_rules_parse_and_combine_with_n_rules() {
        let parse = |s: &str| s.parse::<Baseline>();
        use NitrogenBaseline as N;
        use WaterBaseline as W;
        assert_eq!(
            parse("farmer:150+auto-irrigate:50").unwrap(),
            rules(
                N::Farmer(150.0),
                W::Auto {
                    threshold_pct: 50.0
                }
            )
        );
        assert_eq!(
            parse("irrigate:25@7").unwrap(),
            rules(
                N::NoNitrogen,
                W::Every {
                    mm: 25.0,
                    every_days: 7
                }
            )
        );
        assert_eq!(
            parse("rainfed+split").unwrap(),
            parse("split:40:80:6").unwrap()
        );
        for (bad, why) in [
            ("irrigate:25", "MM@EVERY_DAYS"),
            ("irrigate:25@0", ">= 1"),
            ("irrigate:x@7", "not a number"),
            ("auto-irrigate:150", "0..100"),
            ("auto-irrigate", "THRESHOLD_PCT"),
            ("farmer+iuaf56", "at most one N rule"),
            ("rainfed+auto-irrigate:50", "one water rule"),
            ("oracle+auto-irrigate:50", "`oracle` alone"),
        ] {
            let e = parse(bad).unwrap_err().to_string();
            assert!(e.contains(why), "{bad}: {e}");
        }
    }

    #[test]
    fn dated_schedules_parse_name_themselves_and_refuse_disorder() {
        let parse = |s: &str| s.parse::<Baseline>();
        use NitrogenBaseline as N;
        use WaterBaseline as W;
        let both = parse("n:28=20,42=40.5+water:49=20,63=50").unwrap();
        assert_eq!(
            both,
            rules(
                N::Schedule(vec![(28, 20.0), (42, 40.5)]),
                W::Schedule(vec![(49, 20.0), (63, 50.0)])
            )
        );
        assert_eq!(N::Schedule(vec![(0, 150.0)]).name(), "n:0=150");
        assert_eq!(W::Schedule(vec![(49, 20.0)]).name(), "water:49=20");
        for (bad, why) in [
            ("n:28", "not DAP=AMOUNT"),
            ("n:42=40,28=20", "day 28 is not after"),
            ("n:42=40,42=20", "day 42 is not after"),
            ("water:x=20", "\"x\" is not a whole number"),
            ("water:10=-5", "outside 0..1000"),
            ("n", "n:DAP=AMOUNT"),
            ("magic", "water:DAP=MM"),
        ] {
            let e = parse(bad).unwrap_err().to_string();
            assert!(e.contains(why), "{bad}: {e}");
        }
    }

    #[test]
    fn dispenser_spreads_large_doses() {
        let mut d = Dispenser::default();
        let n = crate::action::fertilizer;
        d.begin(ActionSpace::continuous());
        assert_eq!(d.give(n(224.0), "t").unwrap(), Action::Continuous(200.0));
        assert_eq!(d.give(n(0.0), "t").unwrap(), Action::Continuous(24.0));
        assert_eq!(d.give(n(0.0), "t").unwrap(), Action::Continuous(0.0));
        d.begin(ActionSpace::default());
        assert_eq!(d.give(n(224.0), "t").unwrap(), Action::Discrete(20));
        assert_eq!(d.give(n(0.0), "t").unwrap(), Action::Discrete(2));
        assert_eq!(d.give(n(0.0), "t").unwrap(), Action::Discrete(0));
        assert_eq!(d.give(n(56.0), "t").unwrap(), Action::Discrete(5));
        assert_eq!(d.give(n(0.0), "t").unwrap(), Action::Discrete(0));
    }

    #[test]
    fn dispenser_spreads_water_and_refuses_what_the_mode_cannot_give() {
        use crate::action::{ActionMode, IrrigationLevels};
        let levels = IrrigationLevels::default();
        let water = |mm: f64| DayManagement {
            n_kg_ha: 0.0,
            irrigation_mm: mm,
        };
        let mut d = Dispenser::default();
        d.begin(ActionSpace::of(ActionMode::All, false, levels));
        let both = DayManagement {
            n_kg_ha: 30.0,
            irrigation_mm: 80.0,
        };
        // k = n_index * 6 + irrigation_index
        assert_eq!(d.give(both, "t").unwrap(), Action::Discrete(3 * 6 + 5));
        assert_eq!(d.give(water(0.0), "t").unwrap(), Action::Discrete(3));
        assert_eq!(d.give(water(0.0), "t").unwrap(), Action::Discrete(0));
        d.begin(ActionSpace::of(ActionMode::Irrigation, true, levels));
        assert_eq!(d.give(water(12.5), "t").unwrap(), Action::Continuous(12.5));
        let e = d
            .give(crate::action::fertilizer(10.0), "farmer")
            .unwrap_err();
        assert!(e.to_string().contains("applies N"), "{e}");
        d.begin(ActionSpace::default());
        let e = d.give(water(10.0), "irrigate").unwrap_err().to_string();
        assert!(e.contains("irrigates") && e.contains("--actions"), "{e}");
    }
}
