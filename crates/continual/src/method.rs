//! The paper's methods by name (Table 2): an algorithm plus the strategies around it.
//! `dqn` and `ppo` are plain fine-tuning across tasks (the forgetting baselines); `crl-dq` is
//! beyond the paper (policy distillation, [`crate::distillation`]), and so is `crl-dqs`
//! (CRL-DQ whose later tasks keep their validated best weights, [`crate::selection`]).

use serde::{Deserialize, Serialize};

use cropcrl_agents::PolicyKind;

use crate::distillation::{Distillation, DistillationConfig};
use crate::error::{ContinualError, Result};
use crate::ewc::{Ewc, EwcConfig};
use crate::rehearsal::{Rehearsal, RehearsalConfig};
use crate::strategy::Strategy;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// DQN fine-tuned task after task.
    Dqn,
    /// CRL-EQ: DQN + EWC.
    CrlEq,
    /// CRL-RQ: DQN + rehearsal.
    CrlRq,
    /// CRL-EP: PPO + EWC (actor and critic).
    CrlEp,
    /// PPO fine-tuned task after task.
    Ppo,
    /// CRL-DQ (beyond the paper): DQN + policy distillation on the old tasks' states.
    CrlDq,
    /// CRL-DQS (beyond the paper): CRL-DQ + validated selection of each later task's
    /// weights on the tasks seen so far.
    CrlDqs,
}

/// Settings of every strategy (those a method does not use are ignored).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StrategySettings {
    #[serde(default)]
    pub ewc: EwcConfig,
    #[serde(default)]
    pub rehearsal: RehearsalConfig,
    #[serde(default)]
    pub distillation: DistillationConfig,
}

impl Method {
    pub const ALL: [Method; 7] = [
        Method::Dqn,
        Method::CrlEq,
        Method::CrlRq,
        Method::CrlEp,
        Method::Ppo,
        Method::CrlDq,
        Method::CrlDqs,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Method::Dqn => "dqn",
            Method::CrlEq => "crl-eq",
            Method::CrlRq => "crl-rq",
            Method::CrlEp => "crl-ep",
            Method::Ppo => "ppo",
            Method::CrlDq => "crl-dq",
            Method::CrlDqs => "crl-dqs",
        }
    }

    pub fn algo(self) -> PolicyKind {
        match self {
            Method::Dqn | Method::CrlEq | Method::CrlRq | Method::CrlDq | Method::CrlDqs => {
                PolicyKind::Dqn
            }
            Method::CrlEp | Method::Ppo => PolicyKind::Ppo,
        }
    }

    /// The method's strategies, in the order they run.
    pub fn strategies(self, s: &StrategySettings) -> Result<Vec<Box<dyn Strategy>>> {
        Ok(match self {
            Method::Dqn | Method::Ppo => Vec::new(),
            Method::CrlEq | Method::CrlEp => vec![Box::new(Ewc::new(s.ewc.clone())?)],
            Method::CrlRq => vec![Box::new(Rehearsal::new(s.rehearsal.clone())?)],
            Method::CrlDq | Method::CrlDqs => {
                vec![Box::new(Distillation::new(s.distillation.clone())?)]
            }
        })
    }

    /// Whether the method keeps each later task's validated best weights.
    pub fn selects(self) -> bool {
        self == Method::CrlDqs
    }

    /// Whether the method uses policy distillation (its `--distill-*` options).
    pub fn distills(self) -> bool {
        matches!(self, Method::CrlDq | Method::CrlDqs)
    }

    /// Whether the agent after the first task is the one plain DQN training leaves (so that
    /// a sequence of another such method can start from it): no strategy changes the agent
    /// or its replay during a first task, and selection starts at the second.
    pub fn keeps_first_task_agent(self) -> bool {
        matches!(
            self,
            Method::Dqn | Method::CrlEq | Method::CrlDq | Method::CrlDqs
        )
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Method {
    type Err = ContinualError;
    fn from_str(s: &str) -> Result<Method> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                ContinualError::config(
                    "method",
                    format!(
                        "{s:?} is not a method (dqn, crl-eq, crl-rq, crl-ep, ppo, crl-dq, crl-dqs)"
                    ),
                )
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_pick_their_strategies() {
        for m in Method::ALL {
            assert_eq!(m.name().parse::<Method>().unwrap(), m);
        }
        let s = StrategySettings::default();
        let names = |m: Method| -> Vec<&str> {
            m.strategies(&s).unwrap().iter().map(|x| x.name()).collect()
        };
        assert_eq!(names(Method::CrlEq), vec!["ewc"]);
        assert_eq!(names(Method::CrlEp), vec!["ewc"]);
        assert_eq!(names(Method::CrlRq), vec!["rehearsal"]);
        assert_eq!(names(Method::CrlDq), vec!["distillation"]);
        assert_eq!(names(Method::CrlDqs), vec!["distillation"]);
        assert!(Method::CrlDqs.selects() && !Method::CrlDq.selects());
        assert_eq!(Method::CrlDq.algo(), PolicyKind::Dqn);
        assert!(names(Method::Dqn).is_empty());
        assert_eq!(Method::CrlEp.algo(), PolicyKind::Ppo);
        let e = "crl-xx".parse::<Method>().unwrap_err().to_string();
        assert!(e.contains("crl-eq"), "{e}");
    }
}
