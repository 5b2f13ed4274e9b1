//! The open-loop oracle: the best schedule of at most 1, 2 or 3 applications for one
//! episode's weather, by exhaustive search over a grid of days and amounts. It knows the
//! weather in advance: the bar a learned (closed-loop, weather-blind) policy must beat.
//!
//! Search: depth-first over the schedule tree. Each branch point is a clone of the env at the
//! start of a decision day, so shared prefixes are simulated once; each node runs one
//! zero-fertilizer tail to harvest (the schedule that stops there). Returns are computed by
//! the env itself (Eq. 2), so they are exactly what the schedule earns in the env.
//! The first-level branches run in parallel (rayon).

use crate::action::{Action, ActionSpace};
use crate::env::{CropEnv, Env, EnvConfig};
use crate::error::EnvError;
use crate::model::Backend;
use crate::policy::{EpisodeContext, Policy, SchedulePolicy};
use crate::reward::RewardWeights;
use crate::task::Task;
use rayon::prelude::*;
use std::sync::Arc;

/// The grid searched.
#[derive(Debug, Clone, PartialEq)]
pub struct OracleGrid {
    /// Candidate application days, as days after planting (decision day 0 = planting).
    pub days: Vec<u32>,
    /// Candidate amounts per application, kg N/ha.
    pub amounts_kg_ha: Vec<f64>,
    /// Most applications in a schedule.
    pub max_applications: usize,
}

impl Default for OracleGrid {
    /// Days 0, 14, ..., 70 after planting; 20, 40, ..., 200 kg N/ha; up to 3 applications
    /// (21,571 schedules).
    fn default() -> Self {
        OracleGrid {
            days: (0..=70).step_by(14).collect(),
            amounts_kg_ha: (1..=10).map(|k| 20.0 * k as f64).collect(),
            max_applications: 3,
        }
    }
}

impl OracleGrid {
    fn validate(&self) -> Result<(), EnvError> {
        let bad = |m: &str| EnvError::Config {
            name: "oracle grid".into(),
            message: m.into(),
        };
        if self.days.windows(2).any(|w| w[0] >= w[1]) {
            return Err(bad("days must be strictly increasing"));
        }
        if self
            .amounts_kg_ha
            .iter()
            .any(|a| !a.is_finite() || *a <= 0.0)
        {
            return Err(bad("amounts must be positive numbers"));
        }
        Ok(())
    }
}

/// A schedule and its return.
#[derive(Debug, Clone, PartialEq)]
pub struct ScoredSchedule {
    /// `(day after planting, kg N/ha)`.
    pub schedule: Vec<(u32, f64)>,
    pub reward: f64,
}

/// What the search found.
#[derive(Debug, Clone, PartialEq)]
pub struct OracleResult {
    pub best: ScoredSchedule,
    /// Best schedule with exactly `i` applications, `i = 0..=max_applications`
    /// (`None` where the grid allows none, e.g. the season ends first).
    pub best_by_count: Vec<Option<ScoredSchedule>>,
    pub schedules_evaluated: usize,
}

/// The oracle's search for a task on a backend.
#[derive(Clone)]
pub struct Oracle<B: Backend> {
    env: CropEnv<B>,
    grid: OracleGrid,
}

struct Frontier {
    best_by_count: Vec<Option<ScoredSchedule>>,
    evaluated: usize,
}

impl Frontier {
    fn new(max: usize) -> Frontier {
        Frontier {
            best_by_count: vec![None; max + 1],
            evaluated: 0,
        }
    }
    fn offer(&mut self, schedule: &[(u32, f64)], reward: f64) {
        self.evaluated += 1;
        let slot = &mut self.best_by_count[schedule.len()];
        if slot.as_ref().is_none_or(|b| reward > b.reward) {
            *slot = Some(ScoredSchedule {
                schedule: schedule.to_vec(),
                reward,
            });
        }
    }
    fn merge(mut self, other: Frontier) -> Frontier {
        self.evaluated += other.evaluated;
        for (mine, theirs) in self.best_by_count.iter_mut().zip(other.best_by_count) {
            if let Some(t) = theirs {
                if mine.as_ref().is_none_or(|m| t.reward > m.reward) {
                    *mine = Some(t);
                }
            }
        }
        self
    }
}

/// An env positioned at the start of a decision day.
#[derive(Clone)]
struct Node<B: Backend> {
    env: CropEnv<B>,
    day: u32,
    reward: f64,
    done: bool,
}

impl<B: Backend> Node<B> {
    fn step(&mut self, kg: f64, obs: &mut [f32]) -> Result<(), EnvError> {
        let core = self.env.step_into(Action::Continuous(kg), obs)?;
        self.reward += core.reward;
        self.day += 1;
        self.done = core.done();
        Ok(())
    }
}

impl<B: Backend> Oracle<B> {
    /// The oracle for `task` with reward `weights` and the env's truncation limit.
    pub fn new(
        task: Arc<Task>,
        backend: B,
        weights: RewardWeights,
        max_days_after_planting: u32,
        grid: OracleGrid,
    ) -> Result<Self, EnvError> {
        grid.validate()?;
        let max = grid.amounts_kg_ha.iter().cloned().fold(1.0, f64::max);
        let config = EnvConfig {
            observation: vec!["dap".into()],
            action: ActionSpace::Continuous { max_kg_ha: max },
            reward: weights,
            max_days_after_planting,
        };
        Ok(Oracle {
            env: CropEnv::new(task, backend, &config)?,
            grid,
        })
    }

    pub fn grid(&self) -> &OracleGrid {
        &self.grid
    }

    /// Search the grid for the episode of `seed`.
    pub fn search(&self, seed: u64) -> Result<OracleResult, EnvError> {
        let mut root_env = self.env.clone();
        let mut obs = [0.0f32; 1];
        root_env.reset_into(seed, &mut obs)?;
        let root = Node {
            env: root_env,
            day: 0,
            reward: 0.0,
            done: false,
        };
        let max = self.grid.max_applications;
        let mut frontier = Frontier::new(max);
        // First level: every (day, amount) branch, collected sequentially, then searched in parallel.
        let mut branches = Vec::new();
        let tail = self.expand(root, &[], 0, max, &mut |child, sched, next| {
            branches.push((child, sched, next));
            Ok(())
        })?;
        if let Some((sched, r)) = tail {
            frontier.offer(&sched, r);
        }
        let found = branches
            .into_par_iter()
            .map(|(child, sched, next)| {
                let mut f = Frontier::new(max);
                self.dfs(child, &sched, next, &mut f)?;
                Ok(f)
            })
            .try_reduce(|| Frontier::new(max), |a, b| Ok(a.merge(b)))?;
        frontier = frontier.merge(found);
        let best = frontier
            .best_by_count
            .iter()
            .flatten()
            .max_by(|a, b| a.reward.total_cmp(&b.reward))
            .cloned()
            .ok_or_else(|| EnvError::Simulator("the oracle evaluated no schedule".into()))?;
        Ok(OracleResult {
            best,
            best_by_count: frontier.best_by_count,
            schedules_evaluated: frontier.evaluated,
        })
    }

    /// Depth-first search below `node` (schedule `sched` so far, next grid day index `next`).
    fn dfs(
        &self,
        node: Node<B>,
        sched: &[(u32, f64)],
        next: usize,
        frontier: &mut Frontier,
    ) -> Result<(), EnvError> {
        let left = self.grid.max_applications - sched.len();
        let mut children = Vec::new();
        let tail = self.expand(node, sched, next, left, &mut |c, s, n| {
            children.push((c, s, n));
            Ok(())
        })?;
        if let Some((s, r)) = tail {
            frontier.offer(&s, r);
        }
        for (child, s, n) in children {
            self.dfs(child, &s, n, frontier)?;
        }
        Ok(())
    }

    /// Run `node` with no more fertilizer to harvest, handing out on the way one child per
    /// (later grid day, amount) when applications are `left`. Returns the zero-tail leaf.
    #[allow(clippy::type_complexity)]
    fn expand(
        &self,
        mut node: Node<B>,
        sched: &[(u32, f64)],
        next: usize,
        left: usize,
        emit: &mut dyn FnMut(Node<B>, Vec<(u32, f64)>, usize) -> Result<(), EnvError>,
    ) -> Result<Option<(Vec<(u32, f64)>, f64)>, EnvError> {
        let mut obs = [0.0f32; 1];
        let mut j = next;
        while !node.done {
            if left > 0 && j < self.grid.days.len() && self.grid.days[j] == node.day {
                for &kg in &self.grid.amounts_kg_ha {
                    let mut child = node.clone();
                    child.step(kg, &mut obs)?;
                    let mut s = sched.to_vec();
                    s.push((node.day, kg));
                    // a child that ended on its application day is a leaf (no grid day left)
                    let child_next = if child.done {
                        self.grid.days.len()
                    } else {
                        j + 1
                    };
                    emit(child, s, child_next)?;
                }
                j += 1;
            }
            node.step(0.0, &mut obs)?;
        }
        Ok(Some((sched.to_vec(), node.reward)))
    }
}

/// The oracle as a policy: at each episode start it searches the episode's seed, then plays
/// the best schedule (open loop).
pub struct OraclePolicy<B: Backend> {
    oracle: Oracle<B>,
    plan: SchedulePolicy,
    last: Option<OracleResult>,
}

impl<B: Backend> OraclePolicy<B> {
    pub fn new(oracle: Oracle<B>) -> Self {
        OraclePolicy {
            oracle,
            plan: SchedulePolicy::new("oracle", vec![]),
            last: None,
        }
    }

    /// The search result of the current episode.
    pub fn last_result(&self) -> Option<&OracleResult> {
        self.last.as_ref()
    }
}

impl<B: Backend + 'static> Policy for OraclePolicy<B> {
    fn name(&self) -> String {
        "oracle".into()
    }
    fn begin_episode(&mut self, ctx: &EpisodeContext<'_>) -> Result<(), EnvError> {
        let result = self.oracle.search(ctx.seed)?;
        self.plan = SchedulePolicy::new("oracle", result.best.schedule.clone());
        self.plan.begin_episode(ctx)?;
        self.last = Some(result);
        Ok(())
    }
    fn act(&mut self, obs: &[f32]) -> Result<Action, EnvError> {
        self.plan.act(obs)
    }
}
