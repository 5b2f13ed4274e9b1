//! Continual-learning metrics of the accuracy matrix R (R[i][j]: mean greedy return on
//! task j after training task i), after Lopez-Paz & Ranzato (2017, GEM) and Chaudhry et
//! al. (2018, forgetting):
//! - average performance: mean_j R[T-1][j];
//! - forgetting of task j < T-1: max_{j <= i < T-1} R[i][j] - R[T-1][j] (and the mean);
//! - backward transfer: BWT = mean_{j < T-1} (R[T-1][j] - R[j][j]);
//! - forward transfer: FWT = mean_{j >= 1} (R[j-1][j] - b_j), b_j = the return of the
//!   untrained agent on task j.
//!
//! Normalised versions divide each column j (and b_j) by the single-task optimum of task j.

use serde::{Deserialize, Serialize};

use crate::error::{ContinualError, Result};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    pub tasks: usize,
    pub average_performance: f64,
    /// Mean forgetting over the tasks before the last (`None` with one task).
    pub forgetting: Option<f64>,
    pub forgetting_per_task: Vec<f64>,
    pub bwt: Option<f64>,
    /// `None` with one task or without the untrained agent's returns.
    pub fwt: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub average_performance_normalised: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub forgetting_normalised: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub forgetting_per_task_normalised: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bwt_normalised: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fwt_normalised: Option<f64>,
}

struct Raw {
    average: f64,
    forgetting: Option<f64>,
    forgetting_per_task: Vec<f64>,
    bwt: Option<f64>,
    fwt: Option<f64>,
}

fn mean(v: impl Iterator<Item = f64>) -> Option<f64> {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    (n > 0).then(|| s / n as f64)
}

fn raw(r: &[Vec<f64>], initial: Option<&[f64]>) -> Raw {
    let t = r.len();
    let last = &r[t - 1];
    let forgetting_per_task: Vec<f64> = (0..t - 1)
        .map(|j| {
            let best = (j..t - 1)
                .map(|i| r[i][j])
                .fold(f64::NEG_INFINITY, f64::max);
            best - last[j]
        })
        .collect();
    Raw {
        average: mean(last.iter().copied()).unwrap_or(f64::NAN),
        forgetting: mean(forgetting_per_task.iter().copied()),
        bwt: mean((0..t - 1).map(|j| last[j] - r[j][j])),
        fwt: initial.and_then(|b| mean((1..t).map(|j| r[j - 1][j] - b[j]))),
        forgetting_per_task,
    }
}

/// Metrics of a square matrix `r`; `initial` = returns of the untrained agent per task,
/// `optima` = single-task optimum per task (for the normalised versions).
pub fn metrics(r: &[Vec<f64>], initial: Option<&[f64]>, optima: Option<&[f64]>) -> Result<Metrics> {
    let t = r.len();
    if t == 0 || r.iter().any(|row| row.len() != t) {
        return Err(ContinualError::config(
            "matrix",
            format!("R must be square and non-empty, got {t} rows"),
        ));
    }
    for (what, v) in [("initial returns", initial), ("optima", optima)] {
        if let Some(v) = v {
            if v.len() != t {
                return Err(ContinualError::config(
                    what,
                    format!("need one value per task ({t}), got {}", v.len()),
                ));
            }
        }
    }
    if let Some(o) = optima {
        if let Some(bad) = o.iter().find(|x| !(x.is_finite() && **x != 0.0)) {
            return Err(ContinualError::config(
                "optima",
                format!("each optimum must be a finite non-zero return, got {bad}"),
            ));
        }
    }
    let m = raw(r, initial);
    let n = optima.map(|o| {
        let rn: Vec<Vec<f64>> = r
            .iter()
            .map(|row| row.iter().zip(o).map(|(x, opt)| x / opt).collect())
            .collect();
        let bn: Option<Vec<f64>> =
            initial.map(|b| b.iter().zip(o).map(|(x, opt)| x / opt).collect());
        raw(&rn, bn.as_deref())
    });
    Ok(Metrics {
        tasks: t,
        average_performance: m.average,
        forgetting: m.forgetting,
        forgetting_per_task: m.forgetting_per_task,
        bwt: m.bwt,
        fwt: m.fwt,
        average_performance_normalised: n.as_ref().map(|n| n.average),
        forgetting_normalised: n.as_ref().and_then(|n| n.forgetting),
        forgetting_per_task_normalised: n.as_ref().map(|n| n.forgetting_per_task.clone()),
        bwt_normalised: n.as_ref().and_then(|n| n.bwt),
        fwt_normalised: n.as_ref().and_then(|n| n.fwt),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_of_a_hand_computed_three_task_matrix() {
        let r = vec![
            vec![10.0, 2.0, 1.0],
            vec![6.0, 8.0, 3.0],
            vec![4.0, 7.0, 9.0],
        ];
        let b = [1.0, 1.0, 2.0];
        let m = metrics(&r, Some(&b), None).unwrap();
        assert!((m.average_performance - 20.0 / 3.0).abs() < 1e-12);
        // task 0: max(10, 6) - 4 = 6; task 1: 8 - 7 = 1
        assert_eq!(m.forgetting_per_task, vec![6.0, 1.0]);
        assert_eq!(m.forgetting, Some(3.5));
        // BWT: ((4 - 10) + (7 - 8)) / 2
        assert_eq!(m.bwt, Some(-3.5));
        // FWT: ((2 - 1) + (3 - 2)) / 2
        assert_eq!(m.fwt, Some(1.0));
        assert!(m.bwt_normalised.is_none());
        let o = [10.0, 10.0, 10.0];
        let n = metrics(&r, Some(&b), Some(&o)).unwrap();
        assert!((n.average_performance_normalised.unwrap() - 2.0 / 3.0).abs() < 1e-12);
        assert!((n.bwt_normalised.unwrap() + 0.35).abs() < 1e-12);
        assert!((n.fwt_normalised.unwrap() - 0.1).abs() < 1e-12);
        let json = serde_json::to_value(&n).unwrap();
        assert!(json.get("forgetting_normalised").is_some());
    }

    #[test]
    fn one_task_has_no_transfer_and_bad_shapes_are_refused() {
        let m = metrics(&[vec![5.0]], Some(&[1.0]), None).unwrap();
        assert_eq!((m.forgetting, m.bwt, m.fwt), (None, None, None));
        assert_eq!(m.average_performance, 5.0);
        let e = metrics(&[vec![1.0, 2.0]], None, None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("square"), "{e}");
        let e = metrics(&[vec![1.0]], None, Some(&[0.0]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("optim"), "{e}");
    }
}
