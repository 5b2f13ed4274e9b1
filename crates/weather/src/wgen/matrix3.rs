//! 3x3 matrix algebra for the multivariate lag-1 residual model (Matalas 1967):
//! products, inverse, Cholesky factor and a repair of matrices that are not positive definite.

/// A 3x3 matrix, row major: `m[row][col]`.
pub type Mat3 = [[f64; 3]; 3];

/// The identity matrix.
pub const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// Matrix product `a b`.
pub fn mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out = [[0.0; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, cell) in row.iter_mut().enumerate() {
            *cell = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    out
}

/// Matrix-vector product `a x`.
pub fn mul_vec(a: &Mat3, x: &[f64; 3]) -> [f64; 3] {
    [
        a[0][0] * x[0] + a[0][1] * x[1] + a[0][2] * x[2],
        a[1][0] * x[0] + a[1][1] * x[1] + a[1][2] * x[2],
        a[2][0] * x[0] + a[2][1] * x[1] + a[2][2] * x[2],
    ]
}

/// Transpose.
pub fn transpose(a: &Mat3) -> Mat3 {
    let mut out = [[0.0; 3]; 3];
    for (i, row) in a.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            out[j][i] = v;
        }
    }
    out
}

/// `a - b`.
pub fn sub(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out = *a;
    for (i, row) in out.iter_mut().enumerate() {
        for (j, cell) in row.iter_mut().enumerate() {
            *cell -= b[i][j];
        }
    }
    out
}

/// Inverse by the adjugate; `None` when the matrix is (numerically) singular.
pub fn inverse(a: &Mat3) -> Option<Mat3> {
    let cof =
        |r0: usize, r1: usize, c0: usize, c1: usize| a[r0][c0] * a[r1][c1] - a[r0][c1] * a[r1][c0];
    let c = [
        [cof(1, 2, 1, 2), -cof(1, 2, 0, 2), cof(1, 2, 0, 1)],
        [-cof(0, 2, 1, 2), cof(0, 2, 0, 2), -cof(0, 2, 0, 1)],
        [cof(0, 1, 1, 2), -cof(0, 1, 0, 2), cof(0, 1, 0, 1)],
    ];
    let det = a[0][0] * c[0][0] + a[0][1] * c[0][1] + a[0][2] * c[0][2];
    let scale = a.iter().flatten().map(|v| v.abs()).fold(0.0, f64::max);
    if !det.is_finite() || det.abs() <= 1e-12 * scale.powi(3).max(f64::MIN_POSITIVE) {
        return None;
    }
    // inverse = adjugate / det, adjugate = transpose of the cofactor matrix
    let mut inv = [[0.0; 3]; 3];
    for (i, row) in inv.iter_mut().enumerate() {
        for (j, cell) in row.iter_mut().enumerate() {
            *cell = c[j][i] / det;
        }
    }
    Some(inv)
}

/// Lower-triangular Cholesky factor `L` with `L L^T = a`; `None` if `a` is not positive definite.
pub fn cholesky(a: &Mat3) -> Option<Mat3> {
    let mut l = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..=i {
            let s: f64 = (0..j).map(|k| l[i][k] * l[j][k]).sum();
            if i == j {
                let d = a[i][i] - s;
                if !d.is_finite() || d <= 0.0 {
                    return None;
                }
                l[i][j] = d.sqrt();
            } else {
                l[i][j] = (a[i][j] - s) / l[j][j];
            }
        }
    }
    Some(l)
}

/// Eigenvalues and eigenvectors (columns of the returned matrix) of a symmetric matrix,
/// by cyclic Jacobi rotations.
pub fn symmetric_eigen(a: &Mat3) -> ([f64; 3], Mat3) {
    let mut m = symmetrize(a);
    let mut v = IDENTITY;
    for _sweep in 0..50 {
        let off = m[0][1].abs() + m[0][2].abs() + m[1][2].abs();
        if off < 1e-15 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if m[p][q].abs() < 1e-300 {
                continue;
            }
            let theta = (m[q][q] - m[p][p]) / (2.0 * m[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            let mut rot = IDENTITY;
            rot[p][p] = c;
            rot[q][q] = c;
            rot[p][q] = s;
            rot[q][p] = -s;
            m = mul(&transpose(&rot), &mul(&m, &rot));
            v = mul(&v, &rot);
        }
    }
    ([m[0][0], m[1][1], m[2][2]], v)
}

/// `(a + a^T) / 2`.
pub fn symmetrize(a: &Mat3) -> Mat3 {
    let mut out = *a;
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = 0.5 * (a[i][j] + a[j][i]);
        }
    }
    out
}

/// The nearest (in eigenvalues) positive definite matrix: eigenvalues below `min_eigen`
/// are raised to it. Returns the matrix and whether it had to be changed.
pub fn make_positive_definite(a: &Mat3, min_eigen: f64) -> (Mat3, bool) {
    let (values, vectors) = symmetric_eigen(a);
    if values.iter().all(|&l| l >= min_eigen) {
        return (symmetrize(a), false);
    }
    let mut d = [[0.0; 3]; 3];
    for (i, &l) in values.iter().enumerate() {
        d[i][i] = l.max(min_eigen);
    }
    let repaired = mul(&vectors, &mul(&d, &transpose(&vectors)));
    (symmetrize(&repaired), true)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Mat3, b: &Mat3, tol: f64) -> bool {
        (0..3).all(|i| (0..3).all(|j| (a[i][j] - b[i][j]).abs() < tol))
    }

    const SPD: Mat3 = [[1.0, 0.6, -0.2], [0.6, 1.0, -0.4], [-0.2, -0.4, 1.0]];

    #[test]
    fn inverse_times_matrix_is_identity() {
        let inv = inverse(&SPD).unwrap();
        assert!(close(&mul(&SPD, &inv), &IDENTITY, 1e-12));
        assert!(inverse(&[[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 1.0, 1.0]]).is_none());
    }

    #[test]
    fn cholesky_reconstructs_and_refuses_indefinite() {
        let l = cholesky(&SPD).unwrap();
        assert_eq!(l[0][1], 0.0);
        assert!(close(&mul(&l, &transpose(&l)), &SPD, 1e-12));
        let indefinite = [[1.0, 0.99, 0.0], [0.99, 1.0, 0.99], [0.0, 0.99, 1.0]];
        assert!(cholesky(&indefinite).is_none());
    }

    #[test]
    fn eigen_decomposition_reconstructs() {
        let (vals, vecs) = symmetric_eigen(&SPD);
        let mut d = [[0.0; 3]; 3];
        for i in 0..3 {
            d[i][i] = vals[i];
        }
        assert!(close(&mul(&vecs, &mul(&d, &transpose(&vecs))), &SPD, 1e-10));
        assert!((vals.iter().sum::<f64>() - 3.0).abs() < 1e-12);
    }

    #[test]
    fn repair_makes_indefinite_matrix_factorable() {
        let indefinite = [[1.0, 0.99, 0.0], [0.99, 1.0, 0.99], [0.0, 0.99, 1.0]];
        let (fixed, changed) = make_positive_definite(&indefinite, 1e-6);
        assert!(changed);
        assert!(cholesky(&fixed).is_some());
        let (same, changed) = make_positive_definite(&SPD, 1e-6);
        assert!(!changed);
        assert!(close(&same, &SPD, 1e-15));
    }
}
