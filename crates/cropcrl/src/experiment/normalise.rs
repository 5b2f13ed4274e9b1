//! The two normalisations of a figure's rewards, and their values per training seed.
//!
//! - the paper's: reward divided by the reward of the figure's reference policy in the same
//!   condition (`normalise_to`: e.g. the per-condition optimal DQN, itself one training per
//!   seed, so its bar wobbles with the seeds);
//! - the oracle's: reward divided by the oracle's (the best open-loop schedule of the
//!   condition, knowing the weather: deterministic, the same on every seed).
//!
//! A bar is the ratio of the means over seeds and episodes. A seed's point is that seed's
//! mean reward divided by the reference's mean over every seed, so the points average to the
//! bar and their interval is the policy's spread over training seeds (the reference's own
//! spread is shown on its own row).

use super::report::Results;
use super::spec::{FigureSpec, Normaliser};
use super::stats::SeedSummary;
use std::collections::BTreeMap;

/// Which reference a normalisation divides by.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NormKind {
    /// A figure's `normalise_to` policies (the paper's normalisation of Fig. 2-5).
    Paper,
    /// The oracle baseline of each condition.
    Oracle,
}

/// The reference policy of every condition of a figure under one normalisation.
#[derive(Debug, Clone)]
pub struct Normalisation {
    pub kind: NormKind,
    /// Whether it is the figure's own (`normalise_to`) rather than the one shown beside it.
    pub own: bool,
    references: BTreeMap<String, String>,
}

/// The oracle baseline of the spec, if it evaluates one.
pub fn oracle_baseline(res: &Results) -> Option<String> {
    res.resolved
        .spec
        .evaluation
        .baselines
        .iter()
        .find(|b| b.starts_with("oracle"))
        .cloned()
}

impl Normalisation {
    /// The figure's own normalisation (`normalise_to`): the oracle's when it names the
    /// oracle in every condition, the paper's otherwise.
    pub fn paper(f: &FigureSpec) -> Normalisation {
        let references: BTreeMap<String, String> = f
            .conditions
            .iter()
            .filter_map(|c| Some((c.clone(), f.normalise_to.policy_for(c)?.to_string())))
            .collect();
        let all_oracle = references.values().all(|p| p.starts_with("oracle"));
        Normalisation {
            kind: if all_oracle {
                NormKind::Oracle
            } else {
                NormKind::Paper
            },
            own: true,
            references,
        }
    }

    /// Every condition of the figure normalised to `oracle`.
    pub fn oracle(f: &FigureSpec, oracle: &str) -> Normalisation {
        let references = f
            .conditions
            .iter()
            .map(|c| (c.clone(), oracle.to_string()))
            .collect();
        Normalisation {
            kind: NormKind::Oracle,
            own: false,
            references,
        }
    }

    /// The figure's normalisations: its own, and the oracle's beside it where the spec
    /// evaluates an oracle the figure does not already normalise to.
    pub fn of_figure(res: &Results, f: &FigureSpec) -> Vec<Normalisation> {
        let paper = Normalisation::paper(f);
        let mut out = Vec::new();
        let oracle = oracle_baseline(res).map(|o| Normalisation::oracle(f, &o));
        let same = oracle
            .as_ref()
            .is_some_and(|o| o.references == paper.references);
        out.push(paper);
        if let Some(o) = oracle.filter(|_| !same) {
            out.push(o);
        }
        out
    }

    pub fn reference(&self, condition: &str) -> Option<&str> {
        self.references.get(condition).map(|s| s.as_str())
    }

    /// One sentence: what every value is divided by.
    pub fn describe(&self, f: &FigureSpec) -> String {
        let refs = match &f.normalise_to {
            Normaliser::Policy(p) => format!("`{p}`"),
            Normaliser::PerCondition(m) => m
                .iter()
                .map(|(c, p)| format!("`{p}` in {c}"))
                .collect::<Vec<_>>()
                .join(", "),
        };
        let whose = if self.own {
            "this figure's own normalisation"
        } else {
            "a second normalisation, beside the figure's own"
        };
        match self.kind {
            NormKind::Paper => format!(
                "Reward normalised to {refs} in each condition (the paper's normalisation; \
                 {whose})"
            ),
            NormKind::Oracle => format!(
                "Reward normalised to the oracle (`{}`: the best open-loop schedule of each \
                 condition, deterministic) in each condition ({whose})",
                self.references.values().next().map_or("", |s| s.as_str())
            ),
        }
    }

    /// The y axis of its figure.
    pub fn y_desc(&self) -> &'static str {
        match self.kind {
            NormKind::Paper => "reward / reference policy's reward (paper)",
            NormKind::Oracle => "reward / oracle's reward",
        }
    }

    /// File stem of its figure: the figure's name for its own, `_oracle` appended for the
    /// oracle's beside it.
    pub fn stem(&self, figure: &str) -> String {
        if self.own {
            figure.to_string()
        } else {
            format!("{figure}_oracle")
        }
    }
}

impl Results {
    /// Whether `name` is a learned policy (trained once per seed) rather than a baseline.
    pub fn is_trained(&self, name: &str) -> bool {
        self.resolved.spec.policy(name).is_some()
    }

    /// Mean reward of `policy` on `condition` under `norm`: ratio of the means.
    pub fn normalised_by(
        &self,
        norm: &Normalisation,
        policy: &str,
        condition: &str,
    ) -> Option<f64> {
        let r = self.mean_reward(norm.reference(condition)?, condition)?;
        let p = self.mean_reward(policy, condition)?;
        // a share of a loss means nothing: no ratio when the reference earns nothing
        (r > 1e-9).then(|| p / r)
    }

    /// Per training seed: the seed's mean reward divided by the reference's mean reward.
    pub fn normalised_seeds(
        &self,
        norm: &Normalisation,
        policy: &str,
        condition: &str,
    ) -> Option<SeedSummary> {
        let r = self.mean_reward(norm.reference(condition)?, condition)?;
        if r <= 1e-9 {
            return None;
        }
        let cell = self.cell(policy, condition)?;
        SeedSummary::of(
            cell.per_seed_mean(|e| e.reward)
                .into_iter()
                .map(|(s, v)| (s, v / r))
                .collect(),
        )
    }

    /// Per training seed: the mean over `conditions` of the seed's normalised reward (only
    /// seeds evaluated on every condition).
    pub fn normalised_mean_seeds(
        &self,
        norm: &Normalisation,
        policy: &str,
        conditions: &[String],
    ) -> Option<SeedSummary> {
        let per_condition: Vec<BTreeMap<u64, f64>> = conditions
            .iter()
            .map(|c| {
                self.normalised_seeds(norm, policy, c)
                    .map(|s| s.per_seed.into_iter().collect())
            })
            .collect::<Option<_>>()?;
        let first = per_condition.first()?;
        let per_seed = first
            .keys()
            .filter_map(|seed| {
                let v: Vec<f64> = per_condition
                    .iter()
                    .map(|m| m.get(seed).copied())
                    .collect::<Option<_>>()?;
                Some((*seed, v.iter().sum::<f64>() / v.len() as f64))
            })
            .collect();
        SeedSummary::of(per_seed)
    }
}
