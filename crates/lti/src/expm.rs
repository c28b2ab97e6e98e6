//! Matrix exponential and zero-order-hold discretisation.
//!
//! `expm` is the scaling-and-squaring algorithm with a degree-13 Padé approximant
//! (N. J. Higham, "The scaling and squaring method for the matrix exponential revisited",
//! SIAM J. Matrix Anal. Appl. 26(4), 2005, Algorithm 2.3, without the lower-degree shortcuts).
//! Written here because faer provides no matrix exponential.
//!
//! Zero-order hold: with the input held constant over each sample interval τ, the exact
//! discrete-time system is `G = e^{Aτ}`, `H = ∫₀^τ e^{As} ds B`, obtained in one exponential
//! of the block matrix `[[A, B], [0, 0]]·τ` (Van Loan 1978).

use crate::error::{LtiError, Result};
use crate::linalg::{check_finite, check_shape};
use faer::prelude::*;
use faer::{Mat, MatRef};

/// Padé(13) coefficients b₀…b₁₃ (Higham 2005, Table 2.3 / eq. (2.11)).
const B13: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];
/// θ₁₃: the largest 1-norm for which Padé(13) meets unit roundoff in backward error.
const THETA13: f64 = 5.371920351148152;

fn norm1(m: MatRef<'_, f64>) -> f64 {
    (0..m.ncols()).map(|j| (0..m.nrows()).map(|i| m[(i, j)].abs()).sum::<f64>()).fold(0.0, f64::max)
}

/// The matrix exponential `e^A` of a square matrix.
///
/// # Errors
/// [`LtiError::DimensionMismatch`] if `a` is not square, [`LtiError::NonFinite`] for NaN/∞
/// entries, [`LtiError::InvalidArgument`] if the norm is so large that the result overflows.
pub fn expm(a: MatRef<'_, f64>) -> Result<Mat<f64>> {
    let n = a.nrows();
    check_shape("expm argument", a, n, n, "square")?;
    check_finite("expm argument", a)?;
    if n == 0 {
        return Ok(Mat::zeros(0, 0));
    }
    let nrm = norm1(a);
    let s = if nrm > THETA13 { (nrm / THETA13).log2().ceil() as i32 } else { 0 };
    if s > 1000 {
        return Err(LtiError::InvalidArgument {
            name: "expm argument".into(),
            reason: format!("1-norm {nrm:e} is too large for a finite exponential"),
        });
    }
    let scale = 0.5f64.powi(s);
    let a = Mat::from_fn(n, n, |i, j| a[(i, j)] * scale);
    let id = Mat::<f64>::identity(n, n);
    let a2 = &a * &a;
    let a4 = &a2 * &a2;
    let a6 = &a4 * &a2;
    let b = &B13;
    let u_inner = &a6 * (b[13] * &a6 + b[11] * &a4 + b[9] * &a2) + b[7] * &a6 + b[5] * &a4 + b[3] * &a2 + b[1] * &id;
    let u = &a * u_inner;
    let v = &a6 * (b[12] * &a6 + b[10] * &a4 + b[8] * &a2) + b[6] * &a6 + b[4] * &a4 + b[2] * &a2 + b[0] * &id;
    let p = &v + &u;
    let q = &v - &u;
    let mut r = q.partial_piv_lu().solve(&p);
    for _ in 0..s {
        r = &r * &r;
    }
    check_finite("expm result", r.as_ref()).map_err(|_| LtiError::InvalidArgument {
        name: "expm argument".into(),
        reason: "the exponential overflows".into(),
    })?;
    Ok(r)
}

/// Zero-order-hold discretisation of `ẋ = Ax + Bu` at sample time `ts`: returns `(G, H)` with
/// `G = e^{A·ts}` and `H = ∫₀^{ts} e^{As} ds · B`, exact for inputs held over each interval.
///
/// # Errors
/// Shape errors, non-finite entries, and `ts` not finite and positive.
pub fn zoh(a: MatRef<'_, f64>, b: MatRef<'_, f64>, ts: f64) -> Result<(Mat<f64>, Mat<f64>)> {
    let n = a.nrows();
    check_shape("A", a, n, n, "n×n")?;
    if b.nrows() != n {
        return Err(LtiError::DimensionMismatch {
            matrix: "B".into(),
            expected: format!("{n} rows (n)"),
            found: format!("{}×{}", b.nrows(), b.ncols()),
        });
    }
    if !(ts.is_finite() && ts > 0.0) {
        return Err(LtiError::InvalidArgument {
            name: "sample_time".into(),
            reason: format!("must be a finite positive number of seconds, got {ts}"),
        });
    }
    let m = b.ncols();
    let mut big = Mat::<f64>::zeros(n + m, n + m);
    for j in 0..n {
        for i in 0..n {
            big[(i, j)] = a[(i, j)] * ts;
        }
    }
    for j in 0..m {
        for i in 0..n {
            big[(i, n + j)] = b[(i, j)] * ts;
        }
    }
    let e = expm(big.as_ref())?;
    let g = e.as_ref().submatrix(0, 0, n, n).to_owned();
    let h = e.as_ref().submatrix(0, n, n, m).to_owned();
    Ok((g, h))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::max_abs_diff;

    #[test]
    fn exponential_of_a_diagonal_matrix() {
        let a = Mat::from_fn(3, 3, |i, j| if i == j { [-1.0, 0.5, 3.0][i] } else { 0.0 });
        let e = expm(a.as_ref()).unwrap();
        for i in 0..3 {
            let x: f64 = [-1.0, 0.5, 3.0][i];
            // Relative accuracy of Padé(13) with scaling: a few ulps times the number of squarings.
            assert!((e[(i, i)] - x.exp()).abs() <= 1e-14 * x.exp().max(1.0));
        }
    }

    #[test]
    fn exponential_of_a_nilpotent_jordan_block() {
        // exp([[0,1],[0,0]] t) = [[1, t], [0, 1]] exactly.
        let t = 7.25;
        let a = Mat::from_fn(2, 2, |i, j| if i == 0 && j == 1 { t } else { 0.0 });
        let e = expm(a.as_ref()).unwrap();
        let want = Mat::from_fn(2, 2, |i, j| [[1.0, t], [0.0, 1.0]][i][j]);
        assert!(max_abs_diff(e.as_ref(), want.as_ref()) < 1e-13);
    }

    #[test]
    fn rotation_generator_gives_a_rotation() {
        let w = 20.0; // norm above θ₁₃: exercises scaling and squaring
        let a = Mat::from_fn(2, 2, |i, j| [[0.0, -w], [w, 0.0]][i][j]);
        let e = expm(a.as_ref()).unwrap();
        let want = Mat::from_fn(2, 2, |i, j| [[w.cos(), -w.sin()], [w.sin(), w.cos()]][i][j]);
        // 5 squarings amplify the Padé error a little: 1e-13 is ~500 ulps.
        assert!(max_abs_diff(e.as_ref(), want.as_ref()) < 1e-13);
    }

    #[test]
    fn zoh_of_a_double_integrator() {
        // ẍ = u: G = [[1, τ],[0, 1]], H = [τ²/2; τ].
        let a = Mat::from_fn(2, 2, |i, j| if i == 0 && j == 1 { 1.0 } else { 0.0 });
        let b = Mat::from_fn(2, 1, |i, _| if i == 1 { 1.0 } else { 0.0 });
        let (g, h) = zoh(a.as_ref(), b.as_ref(), 0.2).unwrap();
        assert!((g[(0, 1)] - 0.2).abs() < 1e-15 && (g[(0, 0)] - 1.0).abs() < 1e-15);
        assert!((h[(0, 0)] - 0.02).abs() < 1e-15 && (h[(1, 0)] - 0.2).abs() < 1e-15);
    }

    #[test]
    fn zoh_rejects_bad_sample_time() {
        let a = Mat::<f64>::zeros(1, 1);
        let b = Mat::<f64>::zeros(1, 1);
        assert!(zoh(a.as_ref(), b.as_ref(), 0.0).is_err());
        assert!(zoh(a.as_ref(), b.as_ref(), f64::NAN).is_err());
    }
}
