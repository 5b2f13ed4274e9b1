//! Seasonal curves as truncated Fourier series over the day of year (Richardson 1981 used one
//! annual harmonic, u(t) = u0 + C cos(0.0172 (t - T)); we allow several), fitted by least squares.

use crate::date::days_in_year;
use serde::{Deserialize, Serialize};

/// `value(t) = c0 + sum_k (c[2k-1] cos(k w) + c[2k] sin(k w))`, `w = 2 pi (doy - 0.5) / days_in_year`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct SeasonalCurve {
    /// `[c0, a1, b1, a2, b2, ...]`: mean, then cosine and sine coefficient of each harmonic.
    pub coefficients: Vec<f64>,
}

/// Phase angle (radians) of the middle of day `doy` of `year`.
pub fn day_angle(year: i32, doy: u16) -> f64 {
    2.0 * std::f64::consts::PI * (doy as f64 - 0.5) / days_in_year(year) as f64
}

/// Most harmonics a [`DayBasis`] holds; a curve with more computes its own.
pub const MAX_BASIS_HARMONICS: usize = 8;

/// `[cos w, sin w, cos 2w, sin 2w, ...]` of one day's phase angle, computed once and shared
/// by every curve evaluated that day (a generated day evaluates six); [`SeasonalCurve::at_basis`]
/// gives exactly [`SeasonalCurve::at_angle`]'s value, bit for bit.
#[derive(Debug, Clone, Copy)]
pub struct DayBasis {
    angle: f64,
    harmonics: usize,
    cos_sin: [f64; 2 * MAX_BASIS_HARMONICS],
}

impl DayBasis {
    /// The first `harmonics` (at most [`MAX_BASIS_HARMONICS`]) harmonics at `angle`.
    pub fn new(angle: f64, harmonics: usize) -> DayBasis {
        let harmonics = harmonics.min(MAX_BASIS_HARMONICS);
        let mut cos_sin = [0.0; 2 * MAX_BASIS_HARMONICS];
        for k in 1..=harmonics {
            let kw = k as f64 * angle;
            cos_sin[2 * k - 2] = kw.cos();
            cos_sin[2 * k - 1] = kw.sin();
        }
        DayBasis {
            angle,
            harmonics,
            cos_sin,
        }
    }
}

impl SeasonalCurve {
    /// Value at the day of `basis`: the same sum as [`SeasonalCurve::at_angle`] in the same
    /// order, with the shared cosines and sines.
    pub fn at_basis(&self, basis: &DayBasis) -> f64 {
        let h = self.harmonics();
        if h > basis.harmonics {
            return self.at_angle(basis.angle);
        }
        let c = &self.coefficients;
        let mut v = c.first().copied().unwrap_or(0.0);
        for k in 1..=h {
            v += c[2 * k - 1] * basis.cos_sin[2 * k - 2] + c[2 * k] * basis.cos_sin[2 * k - 1];
        }
        v
    }

    /// A curve that is `value` all year.
    pub fn constant(value: f64) -> SeasonalCurve {
        SeasonalCurve {
            coefficients: vec![value],
        }
    }

    /// Number of harmonics.
    pub fn harmonics(&self) -> usize {
        self.coefficients.len().saturating_sub(1) / 2
    }

    /// Value at phase angle `angle` (see [`day_angle`]).
    pub fn at_angle(&self, angle: f64) -> f64 {
        let mut v = self.coefficients.first().copied().unwrap_or(0.0);
        for k in 1..=self.harmonics() {
            let kw = k as f64 * angle;
            v += self.coefficients[2 * k - 1] * kw.cos() + self.coefficients[2 * k] * kw.sin();
        }
        v
    }

    /// Value on day `doy` of `year`.
    pub fn at(&self, year: i32, doy: u16) -> f64 {
        self.at_angle(day_angle(year, doy))
    }

    /// Add `delta` to the curve everywhere.
    pub fn shifted(&self, delta: f64) -> SeasonalCurve {
        let mut c = self.clone();
        if let Some(c0) = c.coefficients.first_mut() {
            *c0 += delta;
        }
        c
    }
}

/// Least-squares fit of a Fourier curve to observations `(angle, value)`, accumulated one by one
/// into the normal equations (no design matrix is stored).
pub struct CurveFitter {
    harmonics: usize,
    xtx: Vec<f64>,
    xty: Vec<f64>,
    count: usize,
}

impl CurveFitter {
    pub fn new(harmonics: usize) -> CurveFitter {
        let n = 1 + 2 * harmonics;
        CurveFitter {
            harmonics,
            xtx: vec![0.0; n * n],
            xty: vec![0.0; n],
            count: 0,
        }
    }

    /// The basis functions `[1, cos w, sin w, cos 2w, ...]` at `angle`.
    pub fn basis(&self, angle: f64) -> Vec<f64> {
        let mut x = Vec::with_capacity(1 + 2 * self.harmonics);
        x.push(1.0);
        for k in 1..=self.harmonics {
            let kw = k as f64 * angle;
            x.push(kw.cos());
            x.push(kw.sin());
        }
        x
    }

    /// Add one observation.
    pub fn add(&mut self, angle: f64, value: f64) {
        let x = self.basis(angle);
        let n = x.len();
        for i in 0..n {
            self.xty[i] += x[i] * value;
            for j in 0..n {
                self.xtx[i * n + j] += x[i] * x[j];
            }
        }
        self.count += 1;
    }

    /// Add one averaged observation with weight `n`: `mean_basis` is the mean of
    /// [`CurveFitter::basis`] over the `n` days averaged, `mean_value` their mean value. The
    /// fitted curve then matches such means (e.g. monthly means, after Epstein 1991).
    pub fn add_mean(&mut self, mean_basis: &[f64], mean_value: f64, n: usize) {
        let k = mean_basis.len();
        assert_eq!(k, 1 + 2 * self.harmonics, "basis length");
        let w = n as f64;
        for i in 0..k {
            self.xty[i] += w * mean_basis[i] * mean_value;
            for j in 0..k {
                self.xtx[i * k + j] += w * mean_basis[i] * mean_basis[j];
            }
        }
        self.count += 1;
    }

    /// Number of observations added.
    pub fn count(&self) -> usize {
        self.count
    }

    /// The least-squares curve; `None` if the observations cannot determine it
    /// (too few, or all at the same time of year).
    pub fn solve(&self) -> Option<SeasonalCurve> {
        let n = 1 + 2 * self.harmonics;
        if self.count < n {
            return None;
        }
        solve_linear(self.xtx.clone(), self.xty.clone(), n)
            .map(|coefficients| SeasonalCurve { coefficients })
    }
}

impl CurveFitter {
    /// Like [`CurveFitter::solve`], also when there are fewer (averaged) observations than
    /// coefficients: the smallest-norm curve that fits them (a ridge of 1e-9 of the largest
    /// diagonal term picks it). Twelve monthly means and six harmonics (13 coefficients) give a
    /// curve through every monthly mean (Epstein 1991).
    pub fn solve_min_norm(&self) -> Option<SeasonalCurve> {
        let n = 1 + 2 * self.harmonics;
        if self.count == 0 {
            return None;
        }
        let mut xtx = self.xtx.clone();
        let ridge = 1e-9 * (0..n).map(|i| xtx[i * n + i]).fold(0.0, f64::max);
        for i in 0..n {
            xtx[i * n + i] += ridge;
        }
        solve_linear(xtx, self.xty.clone(), n).map(|coefficients| SeasonalCurve { coefficients })
    }
}

/// Solve the dense system `a x = b` (`a` row major, `n x n`) by Gaussian elimination with
/// partial pivoting; `None` if singular.
fn solve_linear(mut a: Vec<f64>, mut b: Vec<f64>, n: usize) -> Option<Vec<f64>> {
    let scale = a.iter().map(|v| v.abs()).fold(0.0, f64::max);
    for col in 0..n {
        let pivot =
            (col..n).max_by(|&i, &j| a[i * n + col].abs().total_cmp(&a[j * n + col].abs()))?;
        if a[pivot * n + col].abs() <= 1e-12 * scale {
            return None;
        }
        if pivot != col {
            for k in 0..n {
                a.swap(pivot * n + k, col * n + k);
            }
            b.swap(pivot, col);
        }
        for row in col + 1..n {
            let f = a[row * n + col] / a[col * n + col];
            for k in col..n {
                a[row * n + k] -= f * a[col * n + k];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = vec![0.0; n];
    for row in (0..n).rev() {
        let s: f64 = (row + 1..n).map(|k| a[row * n + k] * x[k]).sum();
        x[row] = (b[row] - s) / a[row * n + row];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_shared_day_basis_gives_each_curve_exactly_its_own_value() {
        let six = SeasonalCurve {
            coefficients: (0..13).map(|i| (i as f64 * 0.731).sin() * 7.0).collect(),
        };
        let two = SeasonalCurve {
            coefficients: vec![3.0, -1.25, 0.5, 0.125, -2.0],
        };
        let flat = SeasonalCurve::constant(4.5);
        for year in [1999, 2000] {
            for doy in 1..=crate::date::days_in_year(year) {
                let angle = day_angle(year, doy);
                let basis = DayBasis::new(angle, 6);
                for c in [&six, &two, &flat] {
                    assert_eq!(c.at_basis(&basis).to_bits(), c.at_angle(angle).to_bits());
                }
                // a curve with more harmonics than the basis computes its own
                let short = DayBasis::new(angle, 2);
                assert_eq!(
                    six.at_basis(&short).to_bits(),
                    six.at_angle(angle).to_bits()
                );
            }
        }
    }

    #[test]
    fn recovers_known_two_harmonic_curve() {
        let truth = SeasonalCurve {
            coefficients: vec![10.0, -12.0, 3.0, 1.5, -0.5],
        };
        let mut f = CurveFitter::new(2);
        for year in [1999, 2000] {
            for doy in 1..=crate::date::days_in_year(year) {
                f.add(day_angle(year, doy), truth.at(year, doy));
            }
        }
        let fitted = f.solve().unwrap();
        for (a, b) in fitted.coefficients.iter().zip(&truth.coefficients) {
            assert!((a - b).abs() < 1e-9, "{fitted:?}");
        }
        assert_eq!(fitted.harmonics(), 2);
    }

    #[test]
    fn refuses_underdetermined_fit() {
        let mut f = CurveFitter::new(2);
        for _ in 0..20 {
            f.add(1.0, 3.0); // one time of year only
        }
        assert!(f.solve().is_none());
        assert!(CurveFitter::new(1).solve().is_none());
    }

    #[test]
    fn shift_moves_every_day_by_delta() {
        let c = SeasonalCurve {
            coefficients: vec![1.0, 2.0, 3.0],
        };
        let s = c.shifted(2.5);
        for doy in [1, 100, 200, 365] {
            assert!((s.at(2001, doy) - c.at(2001, doy) - 2.5).abs() < 1e-12);
        }
    }
}
