//! The open-loop oracle: the best schedule of at most 1, 2 or 3 applications for one
//! episode's weather, by exhaustive search over a grid of days and amounts. It knows the
//! weather in advance: the bar a learned (closed-loop, weather-blind) policy must beat.
//!
//! Search: depth-first over the schedule tree. Each branch point is a clone of the env at the
//! start of a decision day, so shared prefixes are simulated once; each node runs one
//! zero-fertilizer tail to harvest (the schedule that stops there). Returns are computed by
//! the env itself (Eq. 2), so they are exactly what the schedule earns in the env.
//! The first-level branches run in parallel (rayon).
//!
//! With irrigation (the irrigation and `all` action modes, [`Oracle::with_irrigation`]), the
//! joint N and water schedule is found by coordinate ascent, since the joint tree is too large
//! to enumerate: (1) the exhaustive N search above, rainfed; (2) with that N schedule, a local
//! search on the water: sweeps over the irrigation grid days in order, each day set to the
//! best of none or each grid amount with the other days fixed, until a sweep changes nothing,
//! then the best change of any two days at once, until neither improves; (3) the exhaustive N
//! search again with that water; (2) and (3) repeat while the return improves. Every schedule
//! is scored by the env itself (Eq. 2 with the water cost). On the toy model's small
//! exhaustive case (tests/toy_env.rs) it finds the brute-force optimum.

use crate::action::{Action, ActionSpace};
use crate::env::{CropEnv, Env, EnvConfig};
use crate::error::EnvError;
use crate::model::Backend;
use crate::policy::{EpisodeContext, Policy, SchedulePolicy};
use crate::reward::RewardWeights;
use crate::task::Task;
use rayon::prelude::*;
use std::sync::Arc;

/// `(day after planting, amount)` of each application.
type Schedule = Vec<(u32, f64)>;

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

/// The irrigation days and amounts searched (one amount or none on each day).
#[derive(Debug, Clone, PartialEq)]
pub struct IrrigationGrid {
    /// Candidate irrigation days, as days after planting.
    pub days: Vec<u32>,
    /// Candidate amounts per irrigation, mm.
    pub amounts_mm: Vec<f64>,
    /// Most rounds of (irrigation sweeps, N search).
    pub rounds: usize,
}

impl Default for IrrigationGrid {
    /// Days 0, 7, ..., 105 after planting; 20 or 50 mm; up to 3 rounds.
    fn default() -> Self {
        IrrigationGrid {
            days: (0..=105).step_by(7).collect(),
            amounts_mm: vec![20.0, 50.0],
            rounds: 3,
        }
    }
}

impl IrrigationGrid {
    fn validate(&self) -> Result<(), EnvError> {
        let bad = |m: &str| EnvError::Config {
            name: "oracle irrigation grid".into(),
            message: m.into(),
        };
        if self.days.windows(2).any(|w| w[0] >= w[1]) {
            return Err(bad("days must be strictly increasing"));
        }
        if self.amounts_mm.iter().any(|a| !a.is_finite() || *a <= 0.0) {
            return Err(bad("amounts must be positive numbers"));
        }
        if self.rounds == 0 {
            return Err(bad("rounds must be at least 1"));
        }
        Ok(())
    }
}

/// A schedule and its return.
#[derive(Debug, Clone, PartialEq)]
pub struct ScoredSchedule {
    /// `(day after planting, kg N/ha)`.
    pub schedule: Vec<(u32, f64)>,
    /// `(day after planting, mm)` (empty without irrigation).
    pub irrigation: Vec<(u32, f64)>,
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
    /// The irrigation search, and whether N is searched too.
    irrigation: Option<(IrrigationGrid, bool)>,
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
                irrigation: Vec::new(),
                reward,
            });
        }
    }
    fn best(&self) -> Option<ScoredSchedule> {
        self.best_by_count
            .iter()
            .flatten()
            .max_by(|a, b| a.reward.total_cmp(&b.reward))
            .cloned()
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

/// An env positioned at the start of a decision day, with the irrigation it follows.
#[derive(Clone)]
struct Node<'w, B: Backend> {
    env: CropEnv<B>,
    day: u32,
    reward: f64,
    done: bool,
    /// `(day after planting, mm)`; the env's space is `[N, mm]` when this is searched.
    water: &'w [(u32, f64)],
    joint: bool,
}

impl<B: Backend> Node<'_, B> {
    fn step(&mut self, kg: f64, obs: &mut [f32]) -> Result<(), EnvError> {
        let action = if self.joint {
            let mm = water_on(self.water, self.day);
            Action::Joint([kg, mm])
        } else {
            Action::Continuous(kg)
        };
        let core = self.env.step_into(action, obs)?;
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
            ..EnvConfig::default()
        };
        Ok(Oracle {
            env: CropEnv::new(task, backend, &config)?,
            grid,
            irrigation: None,
        })
    }

    /// The oracle searching water on `grid` too (coordinate ascent, see the module
    /// documentation), and N only when `search_n` (the `all` mode; the irrigation mode
    /// gives no N).
    pub fn with_irrigation(
        mut self,
        grid: IrrigationGrid,
        search_n: bool,
    ) -> Result<Self, EnvError> {
        grid.validate()?;
        let max_mm = grid.amounts_mm.iter().cloned().fold(1.0, f64::max);
        let max_kg_ha = self.env.action_space().max_kg_ha();
        let config = EnvConfig {
            observation: vec!["dap".into()],
            action: ActionSpace::AllContinuous { max_kg_ha, max_mm },
            reward: *self.env.reward_weights(),
            max_days_after_planting: self.env.max_days_after_planting(),
            ..EnvConfig::default()
        };
        self.env = CropEnv::new(self.env.task().clone(), self.env.backend().clone(), &config)?;
        if !search_n {
            self.grid.max_applications = 0;
        }
        self.irrigation = Some((grid, search_n));
        Ok(self)
    }

    pub fn grid(&self) -> &OracleGrid {
        &self.grid
    }

    /// Search for the episode of `seed`: N on the grid (rainfed), or N and water jointly
    /// when the oracle has an irrigation grid.
    pub fn search(&self, seed: u64) -> Result<OracleResult, EnvError> {
        let mut root_env = self.env.clone();
        let mut obs = [0.0f32; 1];
        root_env.reset_into(seed, &mut obs)?;
        let joint = self.irrigation.is_some();
        let root = Node {
            env: root_env,
            day: 0,
            reward: 0.0,
            done: false,
            water: &[],
            joint,
        };
        let Some((grid, search_n)) = &self.irrigation else {
            return self.search_n(&root);
        };
        let mut result = if *search_n {
            self.search_n(&root)?
        } else {
            self.single(&root, &[], &[])?
        };
        for _ in 0..grid.rounds {
            let best = &result.best;
            let (water, reward, evaluated) =
                self.sweep_irrigation(&root, grid, &best.schedule, &best.irrigation, best.reward)?;
            result.schedules_evaluated += evaluated;
            if reward <= result.best.reward {
                break; // converged: no water change improves this N schedule
            }
            result.best = ScoredSchedule {
                schedule: result.best.schedule.clone(),
                irrigation: water.clone(),
                reward,
            };
            if !*search_n {
                break; // water only: the sweeps ran to convergence
            }
            let watered = Node {
                water: &water,
                ..root.clone()
            };
            let mut again = self.search_n(&watered)?;
            again.schedules_evaluated += result.schedules_evaluated;
            let converged = again.best.reward <= result.best.reward;
            if converged {
                again.best = result.best.clone();
            }
            result = again;
            if converged {
                break;
            }
        }
        Ok(result)
    }

    /// The exhaustive N search below `root` (with the root's water).
    fn search_n(&self, root: &Node<'_, B>) -> Result<OracleResult, EnvError> {
        let max = self.grid.max_applications;
        let mut frontier = Frontier::new(max);
        // First level: every (day, amount) branch, collected sequentially, then searched in parallel.
        let mut branches = Vec::new();
        let tail = self.expand(root.clone(), &[], 0, max, &mut |child, sched, next| {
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
        for s in frontier.best_by_count.iter_mut().flatten() {
            s.irrigation = root.water.to_vec();
        }
        let best = frontier
            .best()
            .ok_or_else(|| EnvError::Simulator("the oracle evaluated no schedule".into()))?;
        Ok(OracleResult {
            best,
            best_by_count: frontier.best_by_count,
            schedules_evaluated: frontier.evaluated,
        })
    }

    /// One schedule played from `root`, as a result.
    fn single(
        &self,
        root: &Node<'_, B>,
        schedule: &[(u32, f64)],
        water: &[(u32, f64)],
    ) -> Result<OracleResult, EnvError> {
        let reward = self.play(root, schedule, water)?;
        let best = ScoredSchedule {
            schedule: schedule.to_vec(),
            irrigation: water.to_vec(),
            reward,
        };
        let mut best_by_count = vec![None; self.grid.max_applications.max(schedule.len()) + 1];
        best_by_count[schedule.len()] = Some(best.clone());
        Ok(OracleResult {
            best,
            best_by_count,
            schedules_evaluated: 1,
        })
    }

    /// The return of N `schedule` and `water` played from `root` to harvest.
    fn play(
        &self,
        root: &Node<'_, B>,
        schedule: &[(u32, f64)],
        water: &[(u32, f64)],
    ) -> Result<f64, EnvError> {
        let mut node = Node {
            water,
            ..root.clone()
        };
        let mut obs = [0.0f32; 1];
        while !node.done {
            let kg = water_on(schedule, node.day);
            node.step(kg, &mut obs)?;
        }
        Ok(node.reward)
    }

    /// Local search on the irrigation of the grid days (none or one grid amount each), the N
    /// schedule fixed, from `water` (return `reward`): sweeps changing one day at a time until
    /// a sweep changes nothing, then the best change of two days at once, until neither
    /// improves. Returns the water, its return, and the schedules played.
    fn sweep_irrigation(
        &self,
        root: &Node<'_, B>,
        grid: &IrrigationGrid,
        schedule: &[(u32, f64)],
        water: &[(u32, f64)],
        reward: f64,
    ) -> Result<(Schedule, f64, usize), EnvError> {
        let mut by_day: Vec<f64> = grid.days.iter().map(|d| water_on(water, *d)).collect();
        let options: Vec<f64> = std::iter::once(0.0)
            .chain(grid.amounts_mm.iter().copied())
            .collect();
        let mut best = reward;
        let mut evaluated = 0;
        let mut score = |moves: Vec<Vec<(usize, f64)>>, by_day: &[f64]| {
            evaluated += moves.len();
            moves
                .into_par_iter()
                .map(|m| {
                    let mut candidate = by_day.to_vec();
                    for &(i, mm) in &m {
                        candidate[i] = mm;
                    }
                    let r = self.play(root, schedule, &grid_water(grid, &candidate))?;
                    Ok((candidate, r))
                })
                .collect::<Result<Vec<_>, EnvError>>()
        };
        loop {
            let mut changed = false;
            for i in 0..grid.days.len() {
                let singles = options
                    .iter()
                    .filter(|mm| **mm != by_day[i])
                    .map(|mm| vec![(i, *mm)])
                    .collect();
                for (candidate, r) in score(singles, &by_day)? {
                    if r > best {
                        (best, by_day, changed) = (r, candidate, true);
                    }
                }
            }
            if changed {
                continue;
            }
            let mut pairs = Vec::new();
            for i in 0..grid.days.len() {
                for j in i + 1..grid.days.len() {
                    for a in options.iter().filter(|mm| **mm != by_day[i]) {
                        for b in options.iter().filter(|mm| **mm != by_day[j]) {
                            pairs.push(vec![(i, *a), (j, *b)]);
                        }
                    }
                }
            }
            let scored = score(pairs, &by_day)?;
            match scored.into_iter().max_by(|x, y| x.1.total_cmp(&y.1)) {
                Some((candidate, r)) if r > best => (best, by_day) = (r, candidate),
                _ => return Ok((grid_water(grid, &by_day), best, evaluated)),
            }
        }
    }

    /// Depth-first search below `node` (schedule `sched` so far, next grid day index `next`).
    fn dfs(
        &self,
        node: Node<'_, B>,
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
    fn expand<'w>(
        &self,
        mut node: Node<'w, B>,
        sched: &[(u32, f64)],
        next: usize,
        left: usize,
        emit: &mut dyn FnMut(Node<'w, B>, Vec<(u32, f64)>, usize) -> Result<(), EnvError>,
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

/// The water schedule of an amount per grid day (the days with none left out).
fn grid_water(grid: &IrrigationGrid, by_day: &[f64]) -> Vec<(u32, f64)> {
    grid.days
        .iter()
        .zip(by_day)
        .filter(|(_, mm)| **mm > 0.0)
        .map(|(d, mm)| (*d, *mm))
        .collect()
}

/// The amount a schedule gives on `day` (0 when none).
fn water_on(schedule: &[(u32, f64)], day: u32) -> f64 {
    schedule
        .iter()
        .filter(|(d, _)| *d == day)
        .map(|(_, a)| a)
        .sum()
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
        self.plan = SchedulePolicy::new("oracle", result.best.schedule.clone())
            .with_irrigation(result.best.irrigation.clone());
        self.plan.begin_episode(ctx)?;
        self.last = Some(result);
        Ok(())
    }
    fn act(&mut self, obs: &[f32]) -> Result<Action, EnvError> {
        self.plan.act(obs)
    }
}
