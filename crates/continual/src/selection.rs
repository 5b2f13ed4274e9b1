//! Validated selection (beyond the paper): a later task is trained in stretches of
//! `every_episodes` episodes, the greedy policy is scored after each stretch on every task
//! seen so far (the current one included, on their training environments), and the task
//! ends with the weights that scored best, the policy that entered the task being the first
//! candidate. An update that makes the policy worse on average over the tasks it has met is
//! never kept: the returns the sequence has reached on its tasks can only rise (on the
//! selection's episodes), whatever the training of the moment does.
//!
//! This is the accept-only-improvements rule of conservative policy iteration (Kakade &
//! Langford 2002) and of safe policy improvement against a baseline (Laroche et al. 2019),
//! with the average over seen tasks, continual learning's "average performance"
//! (Lopez-Paz & Ranzato 2017), as the objective; within one task it is what Stable-Baselines3's
//! EvalCallback does when it keeps the best model.

use serde::{Deserialize, Serialize};

use cropcrl_agents::VecEnvLike;

use crate::error::{ContinualError, Result};
use crate::learner::Learner;

/// First seed of the selection's greedy episodes (apart from the evaluation's 1 000 000..).
pub const SELECTION_SEED: u64 = 3_000_000;

fn default_every() -> u64 {
    50
}

fn default_episodes() -> usize {
    1
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SelectionConfig {
    /// Training episodes between two candidates (default 50).
    #[serde(default = "default_every")]
    pub every_episodes: u64,
    /// Greedy episodes per seen task that score a candidate (default 1: the tasks'
    /// weather is deterministic).
    #[serde(default = "default_episodes")]
    pub episodes: usize,
}

impl Default for SelectionConfig {
    fn default() -> Self {
        SelectionConfig {
            every_episodes: default_every(),
            episodes: default_episodes(),
        }
    }
}

impl SelectionConfig {
    pub fn validate(&self) -> Result<()> {
        if self.every_episodes == 0 || self.episodes == 0 {
            return Err(ContinualError::config(
                "selection",
                format!(
                    "every_episodes and episodes must be at least 1, got {} and {}",
                    self.every_episodes, self.episodes
                ),
            ));
        }
        Ok(())
    }
}

/// One scored candidate: the task's training episodes behind it and its greedy return on
/// each seen task.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    pub episodes: u64,
    pub returns: Vec<f64>,
}

impl Candidate {
    /// The selection's objective: the mean return over the seen tasks.
    pub fn score(&self) -> f64 {
        self.returns.iter().sum::<f64>() / self.returns.len().max(1) as f64
    }
}

/// What a selected task went through: every candidate, and which one was kept.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SelectionLog {
    pub candidates: Vec<Candidate>,
    pub chosen: usize,
}

impl SelectionLog {
    /// `episodes,selected,<seen task names>` then one row per candidate.
    pub fn to_csv(&self, names: &[String]) -> String {
        let mut s = String::from("episodes,selected");
        for n in names {
            s.push(',');
            s.push_str(n);
        }
        s.push('\n');
        for (i, c) in self.candidates.iter().enumerate() {
            s.push_str(&format!("{},{}", c.episodes, u8::from(i == self.chosen)));
            for r in &c.returns {
                s.push_str(&format!(",{r:.6}"));
            }
            s.push('\n');
        }
        s
    }
}

/// Trains `learner` for `episodes` episodes on `env` in stretches, scoring each candidate
/// on `seen` (the seen tasks' environments), and leaves it with the best one's weights.
pub fn train_selected(
    learner: &mut Learner,
    env: &mut dyn VecEnvLike,
    seen: &mut [Box<dyn VecEnvLike>],
    episodes: u64,
    config: &SelectionConfig,
    mut on_episode: impl FnMut(&cropcrl_agents::EpisodeRecord),
) -> Result<SelectionLog> {
    config.validate()?;
    let mut score = |l: &Learner, episodes: u64| -> Result<Candidate> {
        let returns = seen
            .iter_mut()
            .map(|e| Ok(l.evaluate(e.as_mut(), config.episodes, SELECTION_SEED)?))
            .collect::<Result<Vec<f64>>>()?;
        Ok(Candidate { episodes, returns })
    };
    let mut log = SelectionLog {
        candidates: vec![score(learner, 0)?],
        chosen: 0,
    };
    let mut best = learner.snapshot()?;
    let mut trained = 0;
    while trained < episodes {
        let n = config.every_episodes.min(episodes - trained);
        learner.train(env, n, &mut on_episode)?;
        trained += n;
        let candidate = score(learner, trained)?;
        // ties keep the earlier candidate: a change must earn its place
        if candidate.score() > log.candidates[log.chosen].score() {
            log.chosen = log.candidates.len();
            best = learner.snapshot()?;
        }
        log.candidates.push(candidate);
    }
    learner.restore(&best)?;
    Ok(log)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_log_marks_the_kept_candidate_and_scores_by_the_mean() {
        let log = SelectionLog {
            candidates: vec![
                Candidate {
                    episodes: 0,
                    returns: vec![1.0, 3.0],
                },
                Candidate {
                    episodes: 50,
                    returns: vec![4.0, 2.0],
                },
            ],
            chosen: 1,
        };
        assert_eq!(log.candidates[1].score(), 3.0);
        let csv = log.to_csv(&["a".into(), "b".into()]);
        assert_eq!(
            csv,
            "episodes,selected,a,b\n0,0,1.000000,3.000000\n50,1,4.000000,2.000000\n"
        );
        let bad = SelectionConfig {
            every_episodes: 0,
            episodes: 1,
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("every_episodes"));
    }
}
