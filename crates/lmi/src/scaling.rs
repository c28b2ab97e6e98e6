//! Rescaling of the conic problem before the solve.
//!
//! Clarabel solves `min qᵀx s.t. A·x + s = b, s ∈ K`, with `K` a product of zero cones
//! (equalities) and PSD cones in `svec` form. Its own equilibration has to keep every PSD cone
//! invariant, so it scales each PSD block by one scalar. That cannot fix LMIs whose data spans
//! orders of magnitude inside one block, such as §7.3 of the thesis with `H₂ ≈ 1e-3` and entries
//! of `G̃` near `1e2`: `H₂ᵀP₂H₂` is then ~1e-6 against ~1e4 elsewhere, and an unscaled solve
//! elsewhere returned a confident but infeasible answer.
//!
//! This module computes an exact change of coordinates that does fix it. With diagonal positive
//! matrices:
//!
//! * `D_c` (one per semidefinite block `c`, a **congruence**):
//!   `E_c(x) ⪰ m·I  ⇔  D_c·E_c(x)·D_c ⪰ m·D_c²`, because congruence by a nonsingular matrix
//!   preserves semidefiniteness. In `svec` coordinates, row `(i, j)` of the block is multiplied by
//!   `d_i·d_j`, which maps the PSD cone onto itself.
//! * `ρ` (equality rows): each equation is multiplied by `ρ_r`.
//! * `Σ` (unknowns): `x = Σ·y`, so that column `k` of `A` and `q_k` are multiplied by `σ_k`.
//! * `ω` (objective): the cost vector `Σ·q` is divided by its largest entry.
//!
//! The factors come from a symmetric Ruiz equilibration of `A`: each sweep divides `d_i`
//! (`ρ_r`) by the square root of the largest scaled entry in row/column `i` of the block (in
//! row `r`), then `σ_k` by the square root of the largest scaled entry of column `k`. Every
//! factor is clamped to `[1e-8, 1e8]`. After the sweeps every row and column of the scaled `A`
//! has its largest entry close to 1.
//!
//! The solve runs on `(R·A·Σ, R·b, ω·Σ·q)` with `R = diag(d_i d_j | ρ_r)`. Afterwards the primal
//! point is mapped back (`x = Σ·y`), and so is the dual point (`z = R·z_y / ω`, which for a PSD
//! block is `D·Z_y·D`, again positive semidefinite). Verification then runs on the original
//! problem in the original coordinates (see [`crate::verify`]). Scaling therefore changes only
//! the conditioning of what Clarabel sees, never what is checked.

/// What a row of the assembled matrix is.
#[derive(Debug, Clone, Copy)]
pub(crate) enum RowInfo {
    /// Entry `(i, j)`, `i ≤ j`, of semidefinite block `block`.
    Psd { block: u32, i: u32, j: u32 },
    /// An equality row.
    Eq,
}

/// The scaling factors (see the module docs).
#[derive(Debug, Clone)]
pub(crate) struct Scaling {
    /// Row factor `R_rr` (`d_i d_j` or `ρ_r`).
    pub(crate) row: Vec<f64>,
    /// Column factor `σ_k`.
    pub(crate) col: Vec<f64>,
    /// Objective factor `ω`.
    pub(crate) objective: f64,
}

const MIN_SCALE: f64 = 1e-8;
const MAX_SCALE: f64 = 1e8;

impl Scaling {
    /// No scaling.
    pub(crate) fn identity(m: usize, n: usize) -> Self {
        Scaling { row: vec![1.0; m], col: vec![1.0; n], objective: 1.0 }
    }

    /// Ruiz equilibration of the CSC matrix `(colptr, rowval, nzval)` with the row meaning
    /// `rows`, `psd_sizes[c]` the order of semidefinite block `c`, and cost `q`.
    pub(crate) fn equilibrate(
        colptr: &[usize],
        rowval: &[usize],
        nzval: &[f64],
        rows: &[RowInfo],
        psd_sizes: &[usize],
        q: &[f64],
        sweeps: u32,
    ) -> Self {
        let n = colptr.len() - 1;
        Self::ruiz(colptr, rowval, nzval, rows, psd_sizes, q, sweeps, vec![1.0; n], true)
    }

    /// The scaling of a refinement pass: the unknowns are scaled by the magnitudes of a previous
    /// point `x`, and then only the rows are equilibrated.
    ///
    /// * A symmetric variable `P` gets the congruence `P = S·P̂·S` with `S = diag(√|P_ii|)`
    ///   (`σ_ij = s_i s_j`), so that `P̂` has a unit diagonal.
    /// * A general variable `X` gets `σ_ij = u_i v_j` with `u_i = √(max_j |X_ij|)`, `v_j = √(max_i |X_ij|)`.
    /// * A scalar gets `σ = |x|`.
    ///
    /// Where the previous value is below `1e-3` of the first pass's (Ruiz) factor `natural`, the
    /// Ruiz factor is kept.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn from_point(
        vars: &[crate::expr::Var],
        x: &[f64],
        natural: &[f64],
        colptr: &[usize],
        rowval: &[usize],
        nzval: &[f64],
        rows: &[RowInfo],
        psd_sizes: &[usize],
        q: &[f64],
        sweeps: u32,
    ) -> Self {
        use crate::expr::VarKind;
        let mut sigma = natural.to_vec();
        let pick = |value: f64, base: f64| if value.is_finite() && value >= 1e-3 * base { value } else { base };
        for v in vars {
            let o = v.offset;
            let xs = &x[o..o + v.n_scalars()];
            match v.kind {
                VarKind::Symmetric => {
                    let n = v.rows;
                    let diag = |i: usize| i * (i + 1) / 2 + i;
                    let s: Vec<f64> = (0..n).map(|i| pick(xs[diag(i)].abs(), natural[o + diag(i)]).sqrt()).collect();
                    let mut k = 0;
                    for j in 0..n {
                        for i in 0..=j {
                            sigma[o + k] = s[i] * s[j];
                            k += 1;
                        }
                    }
                }
                VarKind::Full => {
                    let (r, c) = (v.rows, v.cols);
                    let u: Vec<f64> =
                        (0..r).map(|i| (0..c).fold(0.0f64, |a, j| a.max(xs[i + j * r].abs())).sqrt()).collect();
                    let w: Vec<f64> =
                        (0..c).map(|j| (0..r).fold(0.0f64, |a, i| a.max(xs[i + j * r].abs())).sqrt()).collect();
                    for j in 0..c {
                        for i in 0..r {
                            let k = o + i + j * r;
                            sigma[k] = pick(u[i] * w[j], natural[k]);
                        }
                    }
                }
                VarKind::Scalar => sigma[o] = pick(xs[0].abs(), natural[o]),
            }
        }
        for s in sigma.iter_mut() {
            *s = s.clamp(MIN_SCALE, MAX_SCALE);
        }
        Self::ruiz(colptr, rowval, nzval, rows, psd_sizes, q, sweeps, sigma, false)
    }

    /// Ruiz sweeps from the column factors `sigma`; the columns are updated only if
    /// `update_columns`.
    #[allow(clippy::too_many_arguments)]
    fn ruiz(
        colptr: &[usize],
        rowval: &[usize],
        nzval: &[f64],
        rows: &[RowInfo],
        psd_sizes: &[usize],
        q: &[f64],
        sweeps: u32,
        mut sigma: Vec<f64>,
        update_columns: bool,
    ) -> Self {
        let m = rows.len();
        let n = colptr.len() - 1;
        let mut d: Vec<Vec<f64>> = psd_sizes.iter().map(|&s| vec![1.0; s]).collect();
        let mut rho = vec![1.0; m];
        let row_factor = |d: &Vec<Vec<f64>>, rho: &Vec<f64>, r: usize| match rows[r] {
            RowInfo::Psd { block, i, j } => d[block as usize][i as usize] * d[block as usize][j as usize],
            RowInfo::Eq => rho[r],
        };
        let mut dnorm: Vec<Vec<f64>> = psd_sizes.iter().map(|&s| vec![0.0; s]).collect();
        let mut rnorm = vec![0.0; m];
        let mut rf = vec![1.0; m];
        for _ in 0..sweeps {
            // row norms under the current scaling, then the norms of each PSD index i (the
            // largest entry in row or column i of the block)
            rnorm.fill(0.0);
            for k in 0..n {
                let sk = sigma[k];
                for p in colptr[k]..colptr[k + 1] {
                    let r = rowval[p];
                    let v = (nzval[p] * rf[r] * sk).abs();
                    if v > rnorm[r] {
                        rnorm[r] = v;
                    }
                }
            }
            dnorm.iter_mut().for_each(|v| v.fill(0.0));
            for (r, info) in rows.iter().enumerate() {
                if let RowInfo::Psd { block, i, j } = *info {
                    let dn = &mut dnorm[block as usize];
                    dn[i as usize] = dn[i as usize].max(rnorm[r]);
                    dn[j as usize] = dn[j as usize].max(rnorm[r]);
                }
            }
            for (db, nb) in d.iter_mut().zip(&dnorm) {
                for (x, &nv) in db.iter_mut().zip(nb) {
                    if nv > 0.0 {
                        *x = (*x / nv.sqrt()).clamp(MIN_SCALE, MAX_SCALE);
                    }
                }
            }
            for (r, info) in rows.iter().enumerate() {
                if matches!(info, RowInfo::Eq) && rnorm[r] > 0.0 {
                    rho[r] = (rho[r] / rnorm[r].sqrt()).clamp(MIN_SCALE, MAX_SCALE);
                }
            }
            for (r, f) in rf.iter_mut().enumerate() {
                *f = row_factor(&d, &rho, r);
            }
            // column norms under the updated row scaling
            if !update_columns {
                continue;
            }
            for k in 0..n {
                let mut cn = 0.0f64;
                for p in colptr[k]..colptr[k + 1] {
                    cn = cn.max((nzval[p] * rf[rowval[p]]).abs());
                }
                cn *= sigma[k];
                if cn > 0.0 {
                    sigma[k] = (sigma[k] / cn.sqrt()).clamp(MIN_SCALE, MAX_SCALE);
                }
            }
        }
        let row: Vec<f64> = (0..m).map(|r| row_factor(&d, &rho, r)).collect();
        let qmax = q.iter().zip(&sigma).fold(0.0f64, |a, (qk, s)| a.max((qk * s).abs()));
        let objective = if qmax > 0.0 { (1.0 / qmax).clamp(MIN_SCALE, MAX_SCALE) } else { 1.0 };
        Scaling { row, col: sigma, objective }
    }

    /// `(min, max)` over all row and column factors, for the report.
    pub(crate) fn range(&self) -> (f64, f64) {
        self.row.iter().chain(&self.col).fold((f64::INFINITY, 0.0f64), |(lo, hi), &v| (lo.min(v), hi.max(v)))
    }
}
