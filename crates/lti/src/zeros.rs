//! Invariant zeros of square and non-square systems, by the method of A. Emami-Naeini and
//! P. Van Dooren, "Computation of zeros of linear multivariable systems", Automatica 18(4),
//! 415–430, 1982 (the method of SLICOT AB08ND).
//!
//! **Definition.** The invariant zeros of (A, B, C, D) are the finite values λ at which the
//! Rosenbrock system matrix
//! `R(λ) = [[A − λI, B], [C, D]]`
//! loses rank below its *normal rank* (its rank for almost every λ); see the proof of Lemma 3.3.3
//! of the thesis, which writes `[[zI − G, H], [−L, 0]]` (the same rank function). With this
//! definition the zeros **include decoupling zeros**, as far as the rank function can see them:
//! * an unobservable mode λ (output decoupling zero, `[A − λI; C] x = 0`) gives `R(λ)[x; 0] = 0`,
//!   so it is an invariant zero whenever the normal rank is `n + m` (full column rank: square
//!   invertible systems, and tall systems such as the thesis' fictitious triple (G, H, L) under
//!   assumption A2). Lemma 3.3.3 relies on exactly this: the unobservable modes of `(Ḡ₁₁, L̄₁)` are
//!   invariant zeros of (G, H, L);
//! * an uncontrollable mode (input decoupling zero, `yᴴ[A − λI, B] = 0`) is an invariant zero
//!   whenever the normal rank is `n + p` (square invertible and wide systems).
//!
//! For a square system with an invertible transfer matrix every decoupling zero is an invariant
//! zero; for a tall system an uncontrollable but observable mode generally is not (e.g. full state
//! measurement, C = I, has no zeros at all). For a minimal system the invariant zeros are the
//! transmission zeros.
//!
//! **Algorithm.** Orthogonal deflation of the pencil (procedure REDUCE of the paper): compress the
//! rows of D by an SVD; if D does not have full row rank, compress the columns of the rows of C
//! that meet the zero rows of D, which exhibits an invertible constant block in the pencil; delete
//! it (and any identically zero rows) by unimodular operations and read off a smaller system with
//! the same finite zeros. Repeat until D has full row rank, then apply the same procedure to the
//! dual system `(Aᵀ, Cᵀ, Bᵀ, Dᵀ)` until D is square and invertible. Finally an orthogonal column
//! compression of `[C D]` leaves a regular n_f×n_f pencil `A_z − λE_z` whose generalized eigenvalues,
//! computed by faer's real QZ algorithm, are the finite zeros. Every step uses orthogonal
//! transformations and SVD rank decisions.
//!
//! **Infinite zeros.** In the first reduction the rank σₖ of D after k deflation steps gives the
//! structure at infinity: σₖ − σₖ₋₁ infinite zeros of order k. [`Zeros::infinite`] counts them with
//! their orders, so that for a square system with a regular pencil
//! `finite.len() + infinite = n` (e.g. a SISO system of relative degree r has one infinite zero of
//! order r and at most n − r finite zeros).
//!
//! **Scaling and tolerance.** Zeros are invariant under state similarity and under nonsingular
//! input and output scaling, so the data are first balanced (default): a diagonal state scaling
//! by powers of 2 that equalises the off-diagonal row and column 1-norms of the system matrix
//! (the Osborne/Parlett–Reinsch iteration applied to `[[A, B], [C, D]]` as in SLICOT TB01ID), then
//! every column of `[B; D]` and every row of `[C D]` is scaled by a power of 2 to the norm of A.
//! A singular value counts as zero when it is below
//! `tol = max(n + p, n + m) · ε · ‖[[A, B], [C, D]]‖_F` (of the scaled data; the factor can be changed
//! with [`ZerosOptions::rel_tol`]). A generalized eigenvalue `α/β` of the final pencil is finite
//! when `|β|·‖A_z‖_F > n_f·ε·|α|·‖E_z‖_F`, i.e. when it is not beyond `1/(n_f ε)` times the scale of
//! the pencil; the others are counted in [`Zeros::numerically_infinite`].

use crate::error::{LtiError, Result};
use crate::linalg::{EPS, check_finite, check_shape, frobenius, hstack, sort_complex, svd_full, vstack};
use crate::statespace::StateSpace;
use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::gevd::{ComputeEigenvectors, GevdParams, gevd_real, gevd_scratch};
use faer::linalg::temp_mat_scratch;
use faer::{Auto, Mat, MatRef, Par, Spec, c64};

/// The invariant zeros of a system and the structural information found on the way.
#[derive(Debug, Clone, PartialEq)]
pub struct Zeros {
    /// Finite invariant zeros (including the decoupling zeros the rank function sees, see the
    /// module documentation), sorted with
    /// [`crate::linalg::sort_complex`]; real zeros have an imaginary part of exactly 0 and complex
    /// zeros come in exact conjugate pairs.
    pub finite: Vec<c64>,
    /// Number of infinite zeros counted with their orders: `Σₖ k·infinite_orders[k−1]`.
    pub infinite: usize,
    /// `infinite_orders[k − 1]` is the number of infinite zeros of order k (empty if none).
    pub infinite_orders: Vec<usize>,
    /// Normal rank of the Rosenbrock matrix `[[A − λI, B], [C, D]]`, i.e. n plus the normal rank
    /// of the transfer matrix `C(λI − A)⁻¹B + D`.
    pub normal_rank: usize,
    /// Normal rank of the transfer matrix, `normal_rank − n`.
    pub transfer_rank: usize,
    /// Absolute rank tolerance that was used (on the balanced, scaled data).
    pub tol: f64,
    /// Eigenvalues of the final regular pencil discarded as numerically infinite (0 unless the
    /// problem is close to one with a different structure).
    pub numerically_infinite: usize,
}

/// Options of [`invariant_zeros_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZerosOptions {
    /// Relative rank tolerance: a singular value below `rel_tol · ‖[[A, B], [C, D]]‖_F` counts as
    /// zero. Default (`None`): `max(n + p, n + m) · ε`.
    pub rel_tol: Option<f64>,
    /// Balance the state coordinates and normalise inputs and outputs before the reduction
    /// (default `true`; the zeros do not depend on it, their accuracy may).
    pub balance: bool,
}

impl Default for ZerosOptions {
    fn default() -> Self {
        Self { rel_tol: None, balance: true }
    }
}

#[derive(Debug, Clone)]
struct Sys {
    a: Mat<f64>,
    b: Mat<f64>,
    c: Mat<f64>,
    d: Mat<f64>,
}

impl Sys {
    fn n(&self) -> usize {
        self.a.nrows()
    }
    fn m(&self) -> usize {
        self.b.ncols()
    }
    fn p(&self) -> usize {
        self.c.nrows()
    }
    /// The dual (pertransposed) system: `R(λ)ᵀ` is its Rosenbrock matrix.
    fn dual(&self) -> Sys {
        Sys {
            a: self.a.transpose().to_owned(),
            b: self.c.transpose().to_owned(),
            c: self.b.transpose().to_owned(),
            d: self.d.transpose().to_owned(),
        }
    }
}

struct Reduction {
    sys: Sys,
    /// Rank of D at the start of every deflation step.
    sigmas: Vec<usize>,
    /// Total rank removed with the deflated invertible blocks.
    removed_rank: usize,
}

fn rows(m: &Mat<f64>, start: usize, count: usize) -> Mat<f64> {
    m.as_ref().subrows(start, count).to_owned()
}

/// Procedure REDUCE: a system with the same finite zeros and D of full row rank.
fn reduce(mut s: Sys, tol: f64) -> Result<Reduction> {
    let mut sigmas = Vec::new();
    let mut removed_rank = 0;
    loop {
        let (n, p) = (s.n(), s.p());
        if p == 0 {
            sigmas.push(0);
            break;
        }
        // Row compression of D: Uᵀ D = [D₁; 0] with D₁ of full row rank σ.
        let (u, sv, _) = svd_full(s.d.as_ref())?;
        let sigma = sv.iter().filter(|&&x| x > tol).count();
        sigmas.push(sigma);
        s.c = u.transpose() * &s.c;
        s.d = u.transpose() * &s.d;
        for i in sigma..p {
            for j in 0..s.d.ncols() {
                s.d[(i, j)] = 0.0;
            }
        }
        if sigma == p {
            break;
        }
        if n == 0 {
            // The rows below σ are identically zero rows of the pencil: part of the left null
            // space, no zeros; delete them.
            s.c = rows(&s.c, 0, sigma);
            s.d = rows(&s.d, 0, sigma);
            break;
        }
        // Column compression of C₂ (the rows of C where D vanishes): C₂ V = [0, C̃₂], C̃₂ of full
        // column rank ρ.
        let c2 = rows(&s.c, sigma, p - sigma);
        let (_, sv2, v2) = svd_full(c2.as_ref())?;
        let rho = sv2.iter().filter(|&&x| x > tol).count();
        if rho == 0 {
            s.c = rows(&s.c, 0, sigma);
            s.d = rows(&s.d, 0, sigma);
            break;
        }
        let v = Mat::from_fn(n, n, |i, j| if j < n - rho { v2[(i, rho + j)] } else { v2[(i, j - (n - rho))] });
        let a = v.transpose() * &s.a * &v;
        let b = v.transpose() * &s.b;
        let c1 = rows(&s.c, 0, sigma) * &v;
        let nn = n - rho;
        // The ρ rows [0, Σ_ρ, 0] of the compressed C₂ form, with the last ρ state columns, an
        // invertible constant block: deleting it (unimodular row operations) leaves the pencil of
        // the system (A₁₁, B₁, [A₂₁; C₁₁], [B₂; D₁]).
        let new_c = vstack(&[a.as_ref().submatrix(nn, 0, rho, nn), c1.as_ref().subcols(0, nn)]);
        let new_d = vstack(&[b.as_ref().subrows(nn, rho), s.d.as_ref().subrows(0, sigma)]);
        s = Sys {
            a: a.as_ref().submatrix(0, 0, nn, nn).to_owned(),
            b: b.as_ref().subrows(0, nn).to_owned(),
            c: new_c,
            d: new_d,
        };
        removed_rank += rho;
    }
    Ok(Reduction { sys: s, sigmas, removed_rank })
}

/// Diagonal state scaling by powers of 2 equalising the off-diagonal row and column 1-norms of
/// `[[A, B], [C, ·]]` (exact in floating point).
fn balance(a: &mut Mat<f64>, b: &mut Mat<f64>, c: &mut Mat<f64>) {
    let n = a.nrows();
    for _ in 0..100 {
        let mut changed = false;
        for i in 0..n {
            let mut col = 0.0;
            let mut row = 0.0;
            for k in 0..n {
                if k != i {
                    col += a[(k, i)].abs();
                    row += a[(i, k)].abs();
                }
            }
            for k in 0..c.nrows() {
                col += c[(k, i)].abs();
            }
            for k in 0..b.ncols() {
                row += b[(i, k)].abs();
            }
            if col == 0.0 || row == 0.0 {
                continue;
            }
            let e = (0.5 * (row / col).log2()).round().clamp(-64.0, 64.0) as i32;
            if e == 0 {
                continue;
            }
            let f = 2f64.powi(e);
            if col * f + row / f < 0.95 * (col + row) {
                // x = diag(d) x̃ with dᵢ = f: column i of A and C times f, row i of A and B over f.
                for k in 0..n {
                    a[(k, i)] *= f;
                }
                for k in 0..n {
                    a[(i, k)] /= f;
                }
                for k in 0..c.nrows() {
                    c[(k, i)] *= f;
                }
                for k in 0..b.ncols() {
                    b[(i, k)] /= f;
                }
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
}

/// Power of 2 closest to `target / value` (1 if `value` is 0).
fn pow2_ratio(target: f64, value: f64) -> f64 {
    if value == 0.0 || target == 0.0 {
        return 1.0;
    }
    2f64.powi((target / value).log2().round().clamp(-256.0, 256.0) as i32)
}

/// Scales every column of `[B; D]` and every row of `[C D]` to (about) the norm `s`.
fn normalise_io(b: &mut Mat<f64>, c: &mut Mat<f64>, d: &mut Mat<f64>, s: f64) {
    let (n, m, p) = (b.nrows(), b.ncols(), c.nrows());
    for j in 0..m {
        let nrm = ((0..n).map(|i| b[(i, j)] * b[(i, j)]).sum::<f64>()
            + (0..p).map(|i| d[(i, j)] * d[(i, j)]).sum::<f64>())
        .sqrt();
        let f = pow2_ratio(s, nrm);
        (0..n).for_each(|i| b[(i, j)] *= f);
        (0..p).for_each(|i| d[(i, j)] *= f);
    }
    for i in 0..p {
        let nrm = ((0..n).map(|j| c[(i, j)] * c[(i, j)]).sum::<f64>()
            + (0..m).map(|j| d[(i, j)] * d[(i, j)]).sum::<f64>())
        .sqrt();
        let f = pow2_ratio(s, nrm);
        (0..n).for_each(|j| c[(i, j)] *= f);
        (0..m).for_each(|j| d[(i, j)] *= f);
    }
}

/// Generalized eigenvalues (α, β) of the real pencil `A − λE` by faer's QZ (no eigenvectors).
fn generalized_eigenvalues(a: MatRef<'_, f64>, e: MatRef<'_, f64>) -> Result<Vec<(c64, f64)>> {
    let n = a.nrows();
    if n == 0 {
        return Ok(Vec::new());
    }
    let par = Par::Seq;
    let mut params = <GevdParams as Auto<f64>>::auto();
    // The unblocked QZ sweep: faster than the multishift code for the sizes met here.
    params.schur.blocking_threshold = usize::MAX;
    let params: Spec<GevdParams, f64> = Spec::new(params);
    // Right eigenvectors are requested (and discarded) because faer 0.24's eigenvalues-only path
    // returns wrong (zero) α, β for most eigenvalues once n ≳ 32 (observed for n = 40…80 on
    // random pencils); the path that also forms the generalized Schur vectors is correct.
    // faer's `gevd_scratch` does not include the workspace of the eigenvector back substitution
    // (two n-vectors of column norms, then at most three live n×2 blocks); it is added here.
    let vec_req = StackReq::all_of(&[
        temp_mat_scratch::<f64>(n, 1),
        temp_mat_scratch::<f64>(n, 1),
        temp_mat_scratch::<f64>(n, 2),
        temp_mat_scratch::<f64>(n, 2),
        temp_mat_scratch::<f64>(n, 2),
        temp_mat_scratch::<f64>(n, 2),
    ]);
    let req = gevd_scratch::<f64>(n, ComputeEigenvectors::No, ComputeEigenvectors::Yes, par, params).or(vec_req);
    let mut mem = MemBuffer::new(req);
    let stack = MemStack::new(&mut mem);
    let mut aa = a.to_owned();
    let mut ee = e.to_owned();
    let mut s_re = Diag::<f64>::zeros(n);
    let mut s_im = Diag::<f64>::zeros(n);
    let mut beta = Diag::<f64>::zeros(n);
    let mut vectors = Mat::<f64>::zeros(n, n);
    gevd_real(
        aa.as_mut(),
        ee.as_mut(),
        s_re.as_mut(),
        s_im.as_mut(),
        beta.as_mut(),
        None,
        Some(vectors.as_mut()),
        par,
        stack,
        params,
    )
    .map_err(|e| LtiError::NoConvergence { algorithm: "QZ iteration".into(), detail: format!("{e:?}") })?;
    let (re, im, be) = (s_re.column_vector(), s_im.column_vector(), beta.column_vector());
    // A complex pair occupies two consecutive entries. faer 0.24's unblocked real QZ
    // (`qz_real`, deflation of a 2×2 block) stores for the second entry of a pair the β of the
    // first but the α scaled by the β of the second, so α/β of the second entry is wrong by the
    // factor b₂/b₁ (LAPACK's DHGEQZ stores BETA(ILAST) = B2A). The first entry is right in all code
    // paths, so the pair is rebuilt as (α, β), (ᾱ, β) from it.
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        let alpha = c64::new(re[i], im[i]);
        if im[i] != 0.0 && i + 1 < n {
            out.push((alpha, be[i]));
            out.push((alpha.conj(), be[i]));
            i += 2;
        } else {
            out.push((alpha, be[i]));
            i += 1;
        }
    }
    Ok(out)
}

/// Makes conjugate pairs exact and reports pairs that are indistinguishable from a double real
/// zero (|Im| ≤ 10·√ε·max(1, |z|)) as real.
fn tidy_conjugates(z: &mut [c64]) {
    let k = z.len();
    let mut used = vec![false; k];
    for i in 0..k {
        if used[i] || z[i].im <= 0.0 {
            continue;
        }
        let mut best = usize::MAX;
        let mut dist = f64::INFINITY;
        for j in 0..k {
            if !used[j] && j != i && z[j].im < 0.0 {
                let d = (z[j] - z[i].conj()).norm();
                if d < dist {
                    dist = d;
                    best = j;
                }
            }
        }
        if best == usize::MAX {
            continue;
        }
        used[i] = true;
        used[best] = true;
        let re = 0.5 * (z[i].re + z[best].re);
        let im = 0.5 * (z[i].im - z[best].im);
        let snap = 10.0 * EPS.sqrt() * c64::new(re, im).norm().max(1.0);
        let im = if im <= snap { 0.0 } else { im };
        z[i] = c64::new(re, im);
        z[best] = c64::new(re, -im);
    }
}

/// Invariant zeros of (A, B, C, D) with the default options (see the module documentation for
/// the definition, the algorithm and the tolerance).
///
/// A is n×n, B n×m, C p×n, D p×m; m ≠ p is allowed. The zeros include the decoupling zeros
/// that make the Rosenbrock matrix lose normal rank: all of them for square invertible systems,
/// the unobservable modes of tall full-column-rank systems (the thesis' (G, H, L) under A2), the
/// uncontrollable modes of wide full-row-rank ones. For the fictitious triple (G, H, L) pass
/// `D = 0` (p×m).
///
/// # Errors
/// [`LtiError::DimensionMismatch`] for inconsistent sizes, [`LtiError::NonFinite`] for NaN/∞
/// entries, [`LtiError::NoConvergence`] if an SVD or the QZ iteration fails.
///
/// # References
/// A. Emami-Naeini, P. Van Dooren, Automatica 18(4), 1982; H. H. Rosenbrock, *State-space and
/// Multivariable Theory*, 1970 (the system matrix).
///
/// # Example
/// ```
/// use odsmc_lti::{Mat, zeros::invariant_zeros};
/// // §5.5.1 (Sharav-Schapiro et al.): (G, H, C) has a zero at −1.5.
/// let g = Mat::from_fn(2, 2, |i, j| [[0.0, 1.0], [0.4, 0.2]][i][j]);
/// let h = Mat::from_fn(2, 1, |i, _| [0.0, 1.0][i]);
/// let c = Mat::from_fn(1, 2, |_, j| [1.5, 1.0][j]);
/// let z = invariant_zeros(g.as_ref(), h.as_ref(), c.as_ref(), Mat::<f64>::zeros(1, 1).as_ref()).unwrap();
/// assert_eq!(z.finite.len(), 1);
/// assert!((z.finite[0].re + 1.5).abs() < 1e-14 && z.finite[0].im == 0.0);
/// assert_eq!(z.infinite, 1);
/// ```
pub fn invariant_zeros(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
) -> Result<Zeros> {
    invariant_zeros_with(a, b, c, d, &ZerosOptions::default())
}

/// Invariant zeros of (A, B, C, D) with explicit [`ZerosOptions`]; see [`invariant_zeros`].
///
/// # Errors
/// As [`invariant_zeros`], plus [`LtiError::InvalidArgument`] for a relative tolerance that is
/// negative or not finite.
pub fn invariant_zeros_with(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    opts: &ZerosOptions,
) -> Result<Zeros> {
    let n = a.nrows();
    check_shape("A", a, n, n, "square, n×n")?;
    if b.nrows() != n {
        return Err(LtiError::DimensionMismatch {
            matrix: "B".into(),
            expected: format!("{n} rows (n, as A)"),
            found: format!("{}×{}", b.nrows(), b.ncols()),
        });
    }
    if c.ncols() != n {
        return Err(LtiError::DimensionMismatch {
            matrix: "C".into(),
            expected: format!("{n} columns (n, as A)"),
            found: format!("{}×{}", c.nrows(), c.ncols()),
        });
    }
    let (m, p) = (b.ncols(), c.nrows());
    check_shape("D", d, p, m, "p×m")?;
    for (name, mat) in [("A", a), ("B", b), ("C", c), ("D", d)] {
        check_finite(name, mat)?;
    }
    if let Some(t) = opts.rel_tol {
        if !(t.is_finite() && t >= 0.0) {
            return Err(LtiError::InvalidArgument {
                name: "rel_tol".into(),
                reason: format!("must be a finite non-negative number, got {t}"),
            });
        }
    }
    let mut s = Sys { a: a.to_owned(), b: b.to_owned(), c: c.to_owned(), d: d.to_owned() };
    if opts.balance {
        balance(&mut s.a, &mut s.b, &mut s.c);
        let na = frobenius(s.a.as_ref());
        normalise_io(&mut s.b, &mut s.c, &mut s.d, if na > 0.0 { na } else { 1.0 });
    }
    let top = hstack(&[s.a.as_ref(), s.b.as_ref()]);
    let bottom = hstack(&[s.c.as_ref(), s.d.as_ref()]);
    let big = vstack(&[top.as_ref(), bottom.as_ref()]);
    let rel = opts.rel_tol.unwrap_or(((n + p).max(n + m)) as f64 * EPS);
    let tol = rel * frobenius(big.as_ref());

    // First reduction: D of full row rank; infinite zero structure from the ranks σₖ.
    let r1 = reduce(s, tol)?;
    let mut infinite_orders: Vec<usize> = r1.sigmas.windows(2).map(|w| w[1].saturating_sub(w[0])).collect();
    while infinite_orders.last() == Some(&0) {
        infinite_orders.pop();
    }
    let infinite = infinite_orders.iter().enumerate().map(|(k, &c)| (k + 1) * c).sum();
    let mut removed = r1.removed_rank;
    let mut cur = r1.sys;
    // Dual reductions until D is square (and, being of full row rank, invertible).
    let mut passes = 0;
    while cur.p() != cur.m() {
        passes += 1;
        if passes > 2 * n + 4 {
            return Err(LtiError::NoConvergence {
                algorithm: "zero-structure reduction (Emami-Naeini & Van Dooren)".into(),
                detail: format!("no square invertible feedthrough after {passes} passes"),
            });
        }
        let r = reduce(cur.dual(), tol)?;
        removed += r.removed_rank;
        cur = r.sys;
    }
    let (nf, pf) = (cur.n(), cur.p());
    let normal_rank = removed + nf + pf;
    let mut finite = Vec::new();
    let mut numerically_infinite = 0;
    if nf > 0 {
        // [C D] W = [0, R] with W orthogonal: the first n_f columns of W span null([C D]).
        let cd = hstack(&[cur.c.as_ref(), cur.d.as_ref()]);
        let (_, _, v) = svd_full(cd.as_ref())?;
        let w1 = v.as_ref().subcols(pf, nf);
        let ab = hstack(&[cur.a.as_ref(), cur.b.as_ref()]);
        let az = &ab * w1;
        let ez = w1.subrows(0, nf).to_owned();
        let (na, ne) = (frobenius(az.as_ref()), frobenius(ez.as_ref()));
        for (alpha, beta) in generalized_eigenvalues(az.as_ref(), ez.as_ref())? {
            if beta.abs() * na.max(f64::MIN_POSITIVE) > (nf as f64) * EPS * alpha.norm() * ne {
                finite.push(alpha / beta);
            } else {
                numerically_infinite += 1;
            }
        }
    }
    tidy_conjugates(&mut finite);
    sort_complex(&mut finite);
    Ok(Zeros {
        finite,
        infinite,
        infinite_orders,
        normal_rank,
        transfer_rank: normal_rank.saturating_sub(n),
        tol,
        numerically_infinite,
    })
}

impl StateSpace {
    /// Invariant zeros of the system (the values where its Rosenbrock matrix loses normal rank);
    /// see [`invariant_zeros`].
    ///
    /// # Errors
    /// [`LtiError::NoConvergence`] if an SVD or the QZ iteration fails.
    pub fn zeros(&self) -> Result<Zeros> {
        invariant_zeros(self.a(), self.b(), self.c(), self.d())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(rows: &[&[f64]]) -> Mat<f64> {
        Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
    }

    #[test]
    fn siso_zero_and_relative_degree() {
        // G(s) = (s − 2)/((s + 1)(s + 3)) in controllable form: zero at 2, one infinite zero.
        let a = m(&[&[0.0, 1.0], &[-3.0, -4.0]]);
        let b = m(&[&[0.0], &[1.0]]);
        let c = m(&[&[-2.0, 1.0]]);
        let z = invariant_zeros(a.as_ref(), b.as_ref(), c.as_ref(), Mat::<f64>::zeros(1, 1).as_ref()).unwrap();
        assert_eq!(z.finite.len(), 1);
        // A 1×1 generalized eigenvalue of orthogonally transformed data: a few ulps.
        assert!((z.finite[0] - c64::new(2.0, 0.0)).norm() < 1e-14, "{:?}", z.finite);
        assert_eq!(z.infinite_orders, vec![1]);
        assert_eq!(z.normal_rank, 3);
        assert_eq!(z.transfer_rank, 1);
    }

    #[test]
    fn zero_system_has_all_zeros_at_the_origin() {
        // [[−λI, 0], [0, 0]]: normal rank n, rank 0 at λ = 0.
        let z = invariant_zeros(
            Mat::<f64>::zeros(2, 2).as_ref(),
            Mat::<f64>::zeros(2, 1).as_ref(),
            Mat::<f64>::zeros(1, 2).as_ref(),
            Mat::<f64>::zeros(1, 1).as_ref(),
        )
        .unwrap();
        assert_eq!(z.finite, vec![c64::new(0.0, 0.0); 2]);
        assert_eq!(z.normal_rank, 2);
    }

    #[test]
    fn static_gain_has_no_zeros() {
        let z = invariant_zeros(
            Mat::<f64>::zeros(0, 0).as_ref(),
            Mat::<f64>::zeros(0, 2).as_ref(),
            Mat::<f64>::zeros(2, 0).as_ref(),
            m(&[&[1.0, 2.0], &[3.0, 4.0]]).as_ref(),
        )
        .unwrap();
        assert!(z.finite.is_empty());
        assert_eq!(z.normal_rank, 2);
    }

    #[test]
    fn conjugate_tidying() {
        let mut v =
            vec![c64::new(0.5, 0.3), c64::new(0.5 + 1e-17, -0.3 - 2e-17), c64::new(-1.0, 1e-9), c64::new(-1.0, -1e-9)];
        tidy_conjugates(&mut v);
        assert_eq!(v[0], v[1].conj());
        assert_eq!(v[2], c64::new(-1.0, 0.0));
        assert_eq!(v[3], c64::new(-1.0, 0.0));
    }
}
