//! Error statistics used to compare our simulator with DSSAT.

/// Root-mean-square error of `sim` against `obs`.
pub fn rmse(pairs: &[(f64, f64)]) -> f64 {
    if pairs.is_empty() {
        return f64::NAN;
    }
    (pairs.iter().map(|(o, s)| (s - o).powi(2)).sum::<f64>() / pairs.len() as f64).sqrt()
}

/// RMSE divided by the mean of the observations.
pub fn nrmse(pairs: &[(f64, f64)]) -> f64 {
    rmse(pairs) / mean(pairs.iter().map(|p| p.0))
}

pub fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        s / n as f64
    }
}

/// Pearson correlation of the pairs (NaN when either side has no variance).
pub fn pearson(pairs: &[(f64, f64)]) -> f64 {
    let mo = mean(pairs.iter().map(|p| p.0));
    let ms = mean(pairs.iter().map(|p| p.1));
    let (mut so, mut ss, mut sos) = (0.0, 0.0, 0.0);
    for (o, s) in pairs {
        so += (o - mo).powi(2);
        ss += (s - ms).powi(2);
        sos += (o - mo) * (s - ms);
    }
    sos / (so * ss).sqrt()
}

/// Median of the absolute differences.
pub fn median_abs_error(pairs: &[(f64, f64)]) -> f64 {
    let mut d: Vec<f64> = pairs.iter().map(|(o, s)| (s - o).abs()).collect();
    if d.is_empty() {
        return f64::NAN;
    }
    d.sort_by(f64::total_cmp);
    let n = d.len();
    if n % 2 == 1 {
        d[n / 2]
    } else {
        0.5 * (d[n / 2 - 1] + d[n / 2])
    }
}

/// Mean absolute percentage error, over pairs whose observation is not zero.
pub fn mape(pairs: &[(f64, f64)]) -> f64 {
    mean(
        pairs
            .iter()
            .filter(|(o, _)| *o != 0.0)
            .map(|(o, s)| ((s - o) / o).abs()),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_match_hand_values() {
        let p = [(1.0, 2.0), (2.0, 2.0), (3.0, 5.0)];
        assert!((rmse(&p) - (5.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert!((nrmse(&p) - (5.0f64 / 3.0).sqrt() / 2.0).abs() < 1e-12);
        assert_eq!(median_abs_error(&p), 1.0);
        assert!((mape(&p) - (1.0 + 0.0 + 2.0 / 3.0) / 3.0).abs() < 1e-12);
        let perfect = [(1.0, 3.0), (2.0, 5.0), (3.0, 7.0)];
        assert!((pearson(&perfect) - 1.0).abs() < 1e-12);
        let anti = [(1.0, 3.0), (2.0, 1.0)];
        assert!((pearson(&anti) + 1.0).abs() < 1e-12);
        assert!(pearson(&[(1.0, 1.0), (2.0, 1.0)]).is_nan());
        assert!(rmse(&[]).is_nan());
    }
}
