//! Statistics over training seeds: the mean of per-seed values and its 95 % confidence
//! interval (Student t with n - 1 degrees of freedom), and how such a summary is written.
//! One seed gives no interval: the report says "n = 1, no interval" instead of inventing one.

use crate::commands::evaluate::Interval;

/// A value per training seed, its mean and, with two or more seeds, its 95 % interval.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedSummary {
    pub mean: f64,
    /// (training seed, value), in seed order.
    pub per_seed: Vec<(u64, f64)>,
    /// Student-t 95 % interval of the mean over seeds; `None` with one seed.
    pub ci95: Option<(f64, f64)>,
}

/// The Student-t 95 % interval of the mean of `values` (n - 1 degrees of freedom); `None`
/// below two values, where no spread is known.
pub fn t_interval(values: &[f64]) -> Option<(f64, f64)> {
    if values.len() < 2 {
        return None;
    }
    let i = Interval::of(values);
    Some((i.ci95_low, i.ci95_high))
}

impl SeedSummary {
    /// The summary of per-seed values; `None` when there is none.
    pub fn of(per_seed: Vec<(u64, f64)>) -> Option<SeedSummary> {
        if per_seed.is_empty() {
            return None;
        }
        let values: Vec<f64> = per_seed.iter().map(|(_, v)| *v).collect();
        Some(SeedSummary {
            mean: values.iter().sum::<f64>() / values.len() as f64,
            ci95: t_interval(&values),
            per_seed,
        })
    }

    pub fn seeds(&self) -> usize {
        self.per_seed.len()
    }

    pub fn values(&self) -> Vec<f64> {
        self.per_seed.iter().map(|(_, v)| *v).collect()
    }

    /// `[low, high]`, or `n = 1, no interval`.
    pub fn interval_text(&self, digits: usize) -> String {
        match self.ci95 {
            Some((lo, hi)) => format!("[{lo:.digits$}, {hi:.digits$}]"),
            None => format!("n = {}, no interval", self.seeds()),
        }
    }

    /// The per-seed values, `s0 0.91 / s1 0.88`.
    pub fn per_seed_text(&self, digits: usize) -> String {
        self.per_seed
            .iter()
            .map(|(s, v)| format!("s{s} {v:.digits$}"))
            .collect::<Vec<_>>()
            .join(" / ")
    }

    /// The interval's bounds as CSV fields (empty with one seed).
    pub fn ci_fields(&self, digits: usize) -> (String, String) {
        match self.ci95 {
            Some((lo, hi)) => (format!("{lo:.digits$}"), format!("{hi:.digits$}")),
            None => (String::new(), String::new()),
        }
    }
}

/// The per-seed differences `a - b` over the seeds both have.
pub fn paired_difference(a: &SeedSummary, b: &SeedSummary) -> Option<SeedSummary> {
    SeedSummary::of(
        a.per_seed
            .iter()
            .filter_map(|(s, x)| {
                let y = b.per_seed.iter().find(|(t, _)| t == s)?.1;
                Some((*s, x - y))
            })
            .collect(),
    )
}

/// Whether an ordering `a > b` holds over training seeds, judged on the per-seed
/// differences `a - b`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Holds {
    /// Every seed's difference is positive.
    EverySeed,
    /// The mean difference is positive, but not every seed's.
    OnMean,
    /// The mean difference is zero or negative.
    No,
}

impl Holds {
    pub fn of(differences: &SeedSummary) -> Holds {
        if differences.per_seed.iter().all(|(_, d)| *d > 0.0) {
            Holds::EverySeed
        } else if differences.mean > 0.0 {
            Holds::OnMean
        } else {
            Holds::No
        }
    }

    /// The CSV word: `every_seed`, `mean`, `no`.
    pub fn key(self) -> &'static str {
        match self {
            Holds::EverySeed => "every_seed",
            Holds::OnMean => "mean",
            Holds::No => "no",
        }
    }
}

/// How a verdict over seeds reads: on every seed, on the mean (k of n seeds), or not, and
/// whether the interval of the difference excludes 0.
pub fn holds_text(differences: &SeedSummary) -> String {
    let n = differences.seeds();
    let k = differences
        .per_seed
        .iter()
        .filter(|(_, d)| *d > 0.0)
        .count();
    let verdict = match (Holds::of(differences), n) {
        (Holds::EverySeed, 1) => "yes (one seed)".to_string(),
        (Holds::No, 1) => "**no** (one seed)".to_string(),
        (Holds::EverySeed, _) => format!("on every seed ({n} of {n})"),
        (Holds::OnMean, _) => format!("on the mean only ({k} of {n} seeds)"),
        (Holds::No, _) => format!("**no** ({k} of {n} seeds)"),
    };
    let interval = match differences.ci95 {
        Some((lo, _)) if lo > 0.0 => "; the interval excludes 0",
        Some((_, hi)) if hi < 0.0 => "; the interval is below 0",
        Some(_) => "; the interval includes 0",
        None => "",
    };
    format!("{verdict}{interval}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_t_interval_of_one_two_three_is_the_hand_computed_one() {
        // mean 2, sample standard deviation 1, t(0.975, 2 df) = 4.303:
        // half width 4.303 / sqrt(3) = 2.48434
        let (lo, hi) = t_interval(&[1.0, 2.0, 3.0]).unwrap();
        let half = 4.303 / 3f64.sqrt();
        assert!((lo - (2.0 - half)).abs() < 1e-9, "{lo}");
        assert!((hi - (2.0 + half)).abs() < 1e-9, "{hi}");
        assert!((hi - 4.48434).abs() < 1e-5, "{hi}");
        // two seeds: 1 df, t = 12.706; values 0.8 and 1.0: sd 0.141421, half 12.706 * 0.1
        let (lo, hi) = t_interval(&[0.8, 1.0]).unwrap();
        assert!((lo - (0.9 - 1.2706)).abs() < 1e-9 && (hi - (0.9 + 1.2706)).abs() < 1e-9);
    }

    #[test]
    fn one_seed_has_no_interval_and_says_so() {
        assert_eq!(t_interval(&[3.0]), None);
        let s = SeedSummary::of(vec![(4, 0.75)]).unwrap();
        assert_eq!(s.mean, 0.75);
        assert_eq!(s.ci95, None);
        assert_eq!(s.interval_text(3), "n = 1, no interval");
        assert_eq!(s.ci_fields(3), (String::new(), String::new()));
        assert_eq!(s.per_seed_text(2), "s4 0.75");
        assert_eq!(holds_text(&s), "yes (one seed)");
        assert_eq!(SeedSummary::of(Vec::new()), None);
    }

    #[test]
    fn a_summary_over_seeds_gives_mean_interval_and_per_seed_values() {
        let s = SeedSummary::of(vec![(0, 1.0), (1, 2.0), (2, 3.0)]).unwrap();
        assert_eq!(s.mean, 2.0);
        assert_eq!(s.interval_text(2), "[-0.48, 4.48]");
        assert_eq!(s.per_seed_text(1), "s0 1.0 / s1 2.0 / s2 3.0");
        assert_eq!(s.ci_fields(3), ("-0.484".into(), "4.484".into()));
    }

    #[test]
    fn orderings_hold_on_every_seed_on_the_mean_or_not() {
        let every = SeedSummary::of(vec![(0, 0.1), (1, 0.2), (2, 0.3)]).unwrap();
        assert_eq!(Holds::of(&every), Holds::EverySeed);
        // mean 0.2, sd 0.1, half 4.303 * 0.1 / sqrt 3 = 0.248: includes 0
        assert_eq!(
            holds_text(&every),
            "on every seed (3 of 3); the interval includes 0"
        );
        let tight = SeedSummary::of(vec![(0, 1.0), (1, 1.01), (2, 0.99)]).unwrap();
        assert!(holds_text(&tight).ends_with("the interval excludes 0"));
        let mean_only = SeedSummary::of(vec![(0, 0.5), (1, -0.1), (2, 0.2)]).unwrap();
        assert_eq!(Holds::of(&mean_only), Holds::OnMean);
        assert!(holds_text(&mean_only).starts_with("on the mean only (2 of 3 seeds)"));
        let not = SeedSummary::of(vec![(0, 0.1), (1, -0.3)]).unwrap();
        assert_eq!(Holds::of(&not), Holds::No);
        assert_eq!(Holds::of(&not).key(), "no");
        assert!(holds_text(&not).starts_with("**no** (1 of 2 seeds)"));
        let a = SeedSummary::of(vec![(0, 1.0), (1, 0.5), (2, 0.9)]).unwrap();
        let b = SeedSummary::of(vec![(0, 0.25), (2, 1.0)]).unwrap();
        let d = paired_difference(&a, &b).unwrap();
        assert_eq!(d.per_seed.len(), 2, "seed 1 has no pair: {d:?}");
        assert!((d.per_seed[0].1 - 0.75).abs() < 1e-12 && (d.per_seed[1].1 + 0.1).abs() < 1e-12);
        assert_eq!(Holds::of(&d), Holds::OnMean);
        let tie = SeedSummary::of(vec![(0, 0.0)]).unwrap();
        assert_eq!(holds_text(&tie), "**no** (one seed)");
    }
}
