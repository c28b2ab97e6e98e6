//! Structural properties: controllability, observability, minimality.
//!
//! **Decision** (is the pair controllable?) uses the orthogonal controllability staircase
//! (the algorithm of SLICOT AB01OD / Varga 1981): repeated SVD rank decisions on the input block and
//! the coupling blocks, all with orthogonal transformations, so that a mode counted as
//! uncontrollable is uncontrollable for a perturbation of (A, B) of the size of the tolerance. The
//! eigenvalues of the remaining block are the uncontrollable modes.
//!
//! **Tolerance** (scale-aware): the columns of B are first normalised to unit length (scaling an
//! input does not change controllability), and a singular value counts as zero when it is below
//! `n² · ε · max(‖A‖_F, ‖B̂‖_F)` (SLICOT's default). The same rule is applied to (Aᵀ, Cᵀ) for
//! observability, with the rows of C normalised.
//!
//! **Margins** (how far each mode is from being uncontrollable) are the Popov–Belevitch–Hautus
//! numbers `σ_min([λI − A, B̂]) / ‖[A B̂]‖_F` at each eigenvalue λ of A, reported for information.

use crate::error::Result;
use crate::linalg::{EPS, eigenvalues, frobenius, hstack, svd_full, vstack};
use faer::{Mat, MatRef, c64};

/// Result of the controllability staircase of (A, B).
#[derive(Debug, Clone)]
pub struct Staircase {
    /// Dimension of the controllable subspace.
    pub controllable_dim: usize,
    /// Sizes of the staircase blocks (their sum is `controllable_dim`).
    pub block_sizes: Vec<usize>,
    /// Eigenvalues of the uncontrollable part (empty when controllable).
    pub uncontrollable_modes: Vec<c64>,
    /// Orthogonal Z with `Zᵀ A Z` in staircase form; its first `controllable_dim` columns span the
    /// controllable subspace.
    pub z: Mat<f64>,
    /// The rank tolerance that was used.
    pub tol: f64,
}

fn normalise_columns(b: MatRef<'_, f64>) -> Mat<f64> {
    let mut out = b.to_owned();
    for j in 0..b.ncols() {
        let nrm = (0..b.nrows()).map(|i| b[(i, j)] * b[(i, j)]).sum::<f64>().sqrt();
        if nrm > 0.0 {
            for i in 0..b.nrows() {
                out[(i, j)] /= nrm;
            }
        }
    }
    out
}

/// Orthogonal controllability staircase of (A, B), with the scale-aware tolerance of the module
/// documentation unless `tol` is given.
pub fn controllability_staircase(a: MatRef<'_, f64>, b: MatRef<'_, f64>, tol: Option<f64>) -> Result<Staircase> {
    let n = a.nrows();
    let bh = normalise_columns(b);
    let tol = tol.unwrap_or_else(|| (n * n).max(1) as f64 * EPS * frobenius(a).max(frobenius(bh.as_ref())));
    let mut at = a.to_owned();
    let mut z = Mat::<f64>::identity(n, n);
    let mut bcur = bh;
    let mut off = 0usize;
    let mut blocks = Vec::new();
    while off < n && bcur.ncols() > 0 {
        let nr = n - off;
        let (u, s, _) = svd_full(bcur.as_ref())?;
        let r = s.iter().filter(|&&x| x > tol).count();
        if r == 0 {
            break;
        }
        // Rows off.. ← Uᵀ·rows, columns off.. ← columns·U, Z[:, off..] ← Z[:, off..]·U.
        let rows = at.as_ref().submatrix(off, 0, nr, n).to_owned();
        let new_rows = u.transpose() * &rows;
        at.as_mut().submatrix_mut(off, 0, nr, n).copy_from(&new_rows);
        let cols = at.as_ref().submatrix(0, off, n, nr).to_owned();
        let new_cols = &cols * &u;
        at.as_mut().submatrix_mut(0, off, n, nr).copy_from(&new_cols);
        let zc = z.as_ref().submatrix(0, off, n, nr).to_owned();
        let new_z = &zc * &u;
        z.as_mut().submatrix_mut(0, off, n, nr).copy_from(&new_z);
        blocks.push(r);
        let next_rows = nr - r;
        bcur = at.as_ref().submatrix(off + r, off, next_rows, r).to_owned();
        off += r;
    }
    let rest = n - off;
    let uncontrollable_modes =
        if rest > 0 { eigenvalues(at.as_ref().submatrix(off, off, rest, rest))? } else { Vec::new() };
    Ok(Staircase { controllable_dim: off, block_sizes: blocks, uncontrollable_modes, z, tol })
}

/// `true` if (A, B) is controllable (staircase decision, see module docs).
pub fn is_controllable(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Result<bool> {
    Ok(controllability_staircase(a, b, None)?.controllable_dim == a.nrows())
}

/// `true` if (A, C) is observable (the staircase of the dual pair (Aᵀ, Cᵀ)).
pub fn is_observable(a: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Result<bool> {
    let at = a.transpose().to_owned();
    let ct = c.transpose().to_owned();
    Ok(controllability_staircase(at.as_ref(), ct.as_ref(), None)?.controllable_dim == a.nrows())
}

/// Unobservable modes of (A, C): eigenvalues of the unobservable part.
pub fn unobservable_modes(a: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Result<Vec<c64>> {
    let at = a.transpose().to_owned();
    let ct = c.transpose().to_owned();
    Ok(controllability_staircase(at.as_ref(), ct.as_ref(), None)?.uncontrollable_modes)
}

/// Uncontrollable modes of (A, B).
pub fn uncontrollable_modes(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Result<Vec<c64>> {
    Ok(controllability_staircase(a, b, None)?.uncontrollable_modes)
}

/// `true` if the triple is both controllable and observable.
pub fn is_minimal(a: MatRef<'_, f64>, b: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Result<bool> {
    Ok(is_controllable(a, b)? && is_observable(a, c)?)
}

/// PBH controllability margin of every eigenvalue λ of A:
/// `σ_min([λI − A, B̂]) / ‖[A B̂]‖_F` with B̂ the column-normalised B. Small means nearly
/// uncontrollable. Returned as (λ, margin) pairs in the order of [`eigenvalues`].
pub fn pbh_controllability_margins(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Result<Vec<(c64, f64)>> {
    let n = a.nrows();
    let bh = normalise_columns(b);
    let scale = frobenius(hstack(&[a, bh.as_ref()]).as_ref()).max(f64::MIN_POSITIVE);
    let mut out = Vec::new();
    for lam in eigenvalues(a)? {
        let m = Mat::<c64>::from_fn(n, n + b.ncols(), |i, j| {
            if j < n {
                let d = if i == j { lam } else { c64::new(0.0, 0.0) };
                d - c64::new(a[(i, j)], 0.0)
            } else {
                c64::new(bh[(i, j - n)], 0.0)
            }
        });
        let s = m.singular_values().map_err(|e| crate::error::LtiError::NoConvergence {
            algorithm: "complex SVD".into(),
            detail: format!("{e:?}"),
        })?;
        out.push((lam, s.last().copied().unwrap_or(0.0) / scale));
    }
    Ok(out)
}

/// PBH observability margins: the controllability margins of (Aᵀ, Cᵀ).
pub fn pbh_observability_margins(a: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Result<Vec<(c64, f64)>> {
    let at = a.transpose().to_owned();
    let ct = c.transpose().to_owned();
    pbh_controllability_margins(at.as_ref(), ct.as_ref())
}

/// Controllability matrix `[B, AB, …, A^{n−1}B]` (for small systems and tests; the staircase is
/// the reliable decision procedure).
pub fn ctrb(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let n = a.nrows();
    let mut blocks = Vec::with_capacity(n);
    let mut cur = b.to_owned();
    for _ in 0..n {
        let next = a * &cur;
        blocks.push(cur);
        cur = next;
    }
    let refs: Vec<MatRef<'_, f64>> = blocks.iter().map(|m| m.as_ref()).collect();
    hstack(&refs)
}

/// Observability matrix `[C; CA; …; CA^{n−1}]`.
pub fn obsv(a: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Mat<f64> {
    let n = a.nrows();
    let mut blocks = Vec::with_capacity(n);
    let mut cur = c.to_owned();
    for _ in 0..n {
        let next = &cur * a;
        blocks.push(cur);
        cur = next;
    }
    let refs: Vec<MatRef<'_, f64>> = blocks.iter().map(|m| m.as_ref()).collect();
    vstack(&refs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(rows: &[&[f64]]) -> Mat<f64> {
        Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
    }

    #[test]
    fn double_integrator_is_controllable_from_force_not_from_a_decoupled_state() {
        let a = m(&[&[0.0, 1.0], &[0.0, 0.0]]);
        assert!(is_controllable(a.as_ref(), m(&[&[0.0], &[1.0]]).as_ref()).unwrap());
        // Input on the position only: the Jordan block is still reached? No: B = e1 gives AB = 0.
        assert!(!is_controllable(a.as_ref(), m(&[&[1.0], &[0.0]]).as_ref()).unwrap());
    }

    #[test]
    fn uncontrollable_mode_is_reported() {
        // Diagonal system, input reaches only the first state: mode 0.5 is uncontrollable.
        let a = m(&[&[0.9, 0.0], &[0.0, 0.5]]);
        let b = m(&[&[1.0], &[0.0]]);
        let s = controllability_staircase(a.as_ref(), b.as_ref(), None).unwrap();
        assert_eq!(s.controllable_dim, 1);
        assert_eq!(s.uncontrollable_modes.len(), 1);
        assert!((s.uncontrollable_modes[0].re - 0.5).abs() < 1e-14);
    }

    #[test]
    fn repeated_eigenvalue_with_two_inputs() {
        // A = I₂: controllable only with rank B = 2.
        let a = Mat::<f64>::identity(2, 2);
        assert!(!is_controllable(a.as_ref(), m(&[&[1.0], &[1.0]]).as_ref()).unwrap());
        assert!(is_controllable(a.as_ref(), Mat::<f64>::identity(2, 2).as_ref()).unwrap());
    }

    #[test]
    fn decision_is_invariant_to_input_scaling() {
        let a = m(&[&[0.9, 0.1], &[0.0, 0.8]]);
        for s in [1e-9, 1.0, 1e9] {
            let b = m(&[&[0.0], &[s]]);
            assert!(is_controllable(a.as_ref(), b.as_ref()).unwrap(), "scale {s}");
        }
    }

    #[test]
    fn observability_by_duality() {
        let a = m(&[&[0.9, 0.0], &[0.0, 0.5]]);
        assert!(!is_observable(a.as_ref(), m(&[&[1.0, 0.0]]).as_ref()).unwrap());
        assert!(is_observable(a.as_ref(), m(&[&[1.0, 1.0]]).as_ref()).unwrap());
        let modes = unobservable_modes(a.as_ref(), m(&[&[1.0, 0.0]]).as_ref()).unwrap();
        assert!((modes[0].re - 0.5).abs() < 1e-14);
    }

    #[test]
    fn pbh_margin_is_zero_for_an_uncontrollable_mode() {
        let a = m(&[&[0.9, 0.0], &[0.0, 0.5]]);
        let b = m(&[&[1.0], &[0.0]]);
        let mg = pbh_controllability_margins(a.as_ref(), b.as_ref()).unwrap();
        let at_half = mg.iter().find(|(l, _)| (l.re - 0.5).abs() < 1e-12).unwrap();
        assert!(at_half.1 < 1e-15);
    }
}
