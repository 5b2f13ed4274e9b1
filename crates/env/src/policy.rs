//! Policies: anything that maps observations to actions, learned or not. Baselines:
//!
//! | spec | what it does |
//! |---|---|
//! | `none` | no nitrogen |
//! | `farmer[:KG]` | one application at planting, `KG` kg N/ha (default 150) |
//! | `iuaf56`, `iuaf224` | the two rates of the IUAF9901 experiment (56, 224 kg N/ha), at planting |
//! | `split[:P:S[:V]]` | `P` kg at planting, then `S` kg on the first day the observed VSTAGE reaches `V` (default 40:80:6, a V6 side-dress) |
//! | `oracle` | the best open-loop 1-, 2- or 3-application schedule for the episode's weather ([`oracle`](crate::oracle)) |
//!
//! A schedule is given by decision day (0 = planting day = DAP 0). An amount larger than one
//! action can give is spread over the following days (e.g. `iuaf224` in the 0..200 continuous
//! space: 200 then 24); in a discrete space the remainder below one step is dropped
//! (`iuaf224` in `Discrete(21)`: 200 then 20).

use crate::action::{Action, ActionSpace};
use crate::env::Env;
use crate::error::EnvError;
use crate::observation::ObservationSpace;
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

/// Turns kilograms due into actions of the episode's space, carrying what one action cannot give.
#[derive(Debug, Clone, Default)]
struct Dispenser {
    space: Option<ActionSpace>,
    pending_kg_ha: f64,
}

impl Dispenser {
    fn begin(&mut self, space: ActionSpace) {
        self.space = Some(space);
        self.pending_kg_ha = 0.0;
    }

    fn give(&mut self, due_kg_ha: f64, policy: &str) -> Result<Action, EnvError> {
        let space = self.space.ok_or_else(|| EnvError::Policy {
            policy: policy.into(),
            message: "act() called before begin_episode()".into(),
        })?;
        self.pending_kg_ha += due_kg_ha;
        let (action, given) = space.largest_within(self.pending_kg_ha);
        self.pending_kg_ha -= given;
        let smallest = match space {
            ActionSpace::Discrete { step_kg_ha, .. } => step_kg_ha,
            ActionSpace::Continuous { .. } => 1e-9,
        };
        if self.pending_kg_ha < smallest - 1e-9 {
            self.pending_kg_ha = 0.0;
        }
        Ok(action)
    }
}

/// An open-loop schedule: `(decision day, kg N/ha)`, day 0 = planting.
#[derive(Debug, Clone)]
pub struct SchedulePolicy {
    name: String,
    schedule: Vec<(u32, f64)>,
    day: u32,
    dispenser: Dispenser,
}

impl SchedulePolicy {
    pub fn new(name: &str, schedule: Vec<(u32, f64)>) -> SchedulePolicy {
        SchedulePolicy {
            name: name.into(),
            schedule,
            day: 0,
            dispenser: Dispenser::default(),
        }
    }

    pub fn schedule(&self) -> &[(u32, f64)] {
        &self.schedule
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
        let due: f64 = self
            .schedule
            .iter()
            .filter(|(d, _)| *d == self.day)
            .map(|(_, kg)| kg)
            .sum();
        self.day += 1;
        self.dispenser.give(due, &self.name)
    }
}

/// Planting dose plus a side-dress when the observed VSTAGE first reaches a leaf number.
#[derive(Debug, Clone)]
pub struct SplitPolicy {
    pub at_planting_kg_ha: f64,
    pub side_dress_kg_ha: f64,
    pub at_vstage: f64,
    vstage_index: usize,
    vstage_scale: f64,
    day: u32,
    side_dressed: bool,
    dispenser: Dispenser,
}

impl SplitPolicy {
    pub fn new(at_planting_kg_ha: f64, side_dress_kg_ha: f64, at_vstage: f64) -> SplitPolicy {
        SplitPolicy {
            at_planting_kg_ha,
            side_dress_kg_ha,
            at_vstage,
            vstage_index: 0,
            vstage_scale: 1.0,
            day: 0,
            side_dressed: false,
            dispenser: Dispenser::default(),
        }
    }
}

impl Policy for SplitPolicy {
    fn name(&self) -> String {
        format!(
            "split:{}:{}:{}",
            self.at_planting_kg_ha, self.side_dress_kg_ha, self.at_vstage
        )
    }
    fn begin_episode(&mut self, ctx: &EpisodeContext<'_>) -> Result<(), EnvError> {
        let space = ctx.observation_space;
        self.vstage_index = space.index_of("vstage").ok_or_else(|| EnvError::Policy {
            policy: self.name(),
            message: "needs the `vstage` field in the observation".into(),
        })?;
        self.vstage_scale = space.fields[self.vstage_index].scale as f64;
        self.day = 0;
        self.side_dressed = false;
        self.dispenser.begin(*ctx.action_space);
        Ok(())
    }
    fn act(&mut self, obs: &[f32]) -> Result<Action, EnvError> {
        let mut due = if self.day == 0 {
            self.at_planting_kg_ha
        } else {
            0.0
        };
        let vstage = obs
            .get(self.vstage_index)
            .map(|v| *v as f64 * self.vstage_scale)
            .unwrap_or(0.0);
        if self.day > 0 && !self.side_dressed && vstage >= self.at_vstage {
            due += self.side_dress_kg_ha;
            self.side_dressed = true;
        }
        self.day += 1;
        self.dispenser.give(due, &self.name())
    }
}

/// A baseline named on the command line (the oracle is built separately: it needs the task).
#[derive(Debug, Clone, PartialEq)]
pub enum Baseline {
    NoNitrogen,
    Farmer(f64),
    Iuaf56,
    Iuaf224,
    Split {
        planting: f64,
        side_dress: f64,
        vstage: f64,
    },
    Oracle,
}

/// Default amount of the farmer practice, kg N/ha at planting.
pub const FARMER_DEFAULT_KG_HA: f64 = 150.0;

impl std::str::FromStr for Baseline {
    type Err = EnvError;
    fn from_str(text: &str) -> Result<Baseline, EnvError> {
        let t = text.trim().to_ascii_lowercase();
        let err = |m: &str| EnvError::Policy {
            policy: text.into(),
            message: m.into(),
        };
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
        let mut parts = t.split(':');
        let head = parts.next().unwrap_or("");
        let rest: Vec<&str> = parts.collect();
        let no_args = |b: Baseline| {
            if rest.is_empty() {
                Ok(b)
            } else {
                Err(err("takes no parameters"))
            }
        };
        match head {
            "none" | "no-n" | "non" => no_args(Baseline::NoNitrogen),
            "iuaf56" => no_args(Baseline::Iuaf56),
            "iuaf224" => no_args(Baseline::Iuaf224),
            "oracle" => no_args(Baseline::Oracle),
            "farmer" => match rest.as_slice() {
                [] => Ok(Baseline::Farmer(FARMER_DEFAULT_KG_HA)),
                [kg] => Ok(Baseline::Farmer(num(kg, "amount")?)),
                _ => Err(err("expected farmer or farmer:KG")),
            },
            "split" => {
                let (p, s, v) = match rest.as_slice() {
                    [] => (40.0, 80.0, 6.0),
                    [p, s] => (num(p, "planting amount")?, num(s, "side-dress amount")?, 6.0),
                    [p, s, v] => (
                        num(p, "planting amount")?,
                        num(s, "side-dress amount")?,
                        num(v, "leaf stage")?,
                    ),
                    _ => return Err(err("expected split, split:P:S or split:P:S:V")),
                };
                Ok(Baseline::Split {
                    planting: p,
                    side_dress: s,
                    vstage: v,
                })
            }
            _ => Err(err(
                "unknown policy; expected none, farmer[:KG], iuaf56, iuaf224, split[:P:S[:V]], oracle",
            )),
        }
    }
}

impl Baseline {
    /// The policy (`None` for the oracle, which needs a task: see [`crate::oracle::OraclePolicy`]).
    pub fn policy(&self) -> Option<Box<dyn Policy>> {
        Some(match *self {
            Baseline::NoNitrogen => Box::new(SchedulePolicy::new("none", vec![])),
            Baseline::Farmer(kg) => {
                Box::new(SchedulePolicy::new(&format!("farmer:{kg}"), vec![(0, kg)]))
            }
            Baseline::Iuaf56 => Box::new(SchedulePolicy::new("iuaf56", vec![(0, 56.0)])),
            Baseline::Iuaf224 => Box::new(SchedulePolicy::new("iuaf224", vec![(0, 224.0)])),
            Baseline::Split {
                planting,
                side_dress,
                vstage,
            } => Box::new(SplitPolicy::new(planting, side_dress, vstage)),
            Baseline::Oracle => return None,
        })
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
    pub steps: u32,
    pub status: SeasonStatus,
    pub terminated: bool,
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
    let mut applications = Vec::new();
    loop {
        let action = policy.act(&obs)?;
        let kg = space.kg_ha(action)?;
        let core = env.step_into(action, &mut obs)?;
        reward += core.reward;
        if kg > 0.0 {
            applications.push((env.info()?.dap, kg));
        }
        if core.done() {
            let info = env.info()?;
            return Ok(EpisodeSummary {
                seed,
                reward,
                yield_kg_ha: info.yield_kg_ha,
                n_applied_kg_ha: info.n_applied_kg_ha,
                n_leached_kg_ha: info.leached_kg_ha,
                applications,
                steps: info.steps,
                status: info.status,
                terminated: core.terminated,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn baselines_parse_with_clear_errors() {
        assert_eq!("none".parse::<Baseline>().unwrap(), Baseline::NoNitrogen);
        assert_eq!(
            "farmer".parse::<Baseline>().unwrap(),
            Baseline::Farmer(150.0)
        );
        assert_eq!(
            "Farmer:90".parse::<Baseline>().unwrap(),
            Baseline::Farmer(90.0)
        );
        assert_eq!(
            "split:60:90:8".parse::<Baseline>().unwrap(),
            Baseline::Split {
                planting: 60.0,
                side_dress: 90.0,
                vstage: 8.0
            }
        );
        let e = "farmer:lots".parse::<Baseline>().unwrap_err().to_string();
        assert!(e.contains("\"lots\" is not a number"), "{e}");
        let e = "magic".parse::<Baseline>().unwrap_err().to_string();
        assert!(e.contains("unknown policy") && e.contains("iuaf224"), "{e}");
        assert!("iuaf56:3".parse::<Baseline>().is_err());
        assert!("farmer:-5".parse::<Baseline>().is_err());
    }

    #[test]
    fn dispenser_spreads_large_doses() {
        let mut d = Dispenser::default();
        d.begin(ActionSpace::continuous());
        assert_eq!(d.give(224.0, "t").unwrap(), Action::Continuous(200.0));
        assert_eq!(d.give(0.0, "t").unwrap(), Action::Continuous(24.0));
        assert_eq!(d.give(0.0, "t").unwrap(), Action::Continuous(0.0));
        d.begin(ActionSpace::default());
        assert_eq!(d.give(224.0, "t").unwrap(), Action::Discrete(20));
        assert_eq!(d.give(0.0, "t").unwrap(), Action::Discrete(2));
        assert_eq!(d.give(0.0, "t").unwrap(), Action::Discrete(0));
        assert_eq!(d.give(56.0, "t").unwrap(), Action::Discrete(5));
        assert_eq!(d.give(0.0, "t").unwrap(), Action::Discrete(0));
    }
}
