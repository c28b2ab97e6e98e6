//! Pole placement by state feedback and, by duality, observer gains.
//!
//! Convention (python-control's `place`): the gain K (m×n) makes the eigenvalues of `A − BK`
//! equal to the requested poles; the control is `u = −K x`. Observer gains L (n×p) make the
//! eigenvalues of `A − LC` the requested poles (`place(Aᵀ, Cᵀ)ᵀ`).
//!
//! | case | algorithm |
//! |---|---|
//! | rank B = 1 (single input) | Schur-type orthogonal deflation (below); the gain is unique |
//! | rank B ≥ 2 | Kautsky–Nichols–Van Dooren method 0 (robust eigenstructure assignment) |
//! | B square invertible, real poles, exact diagonal | [`place_diagonal`]: `K = B⁻¹(A − diag(p))` |
//!
//! **Single input.** One pole (or one complex pair) at a time: the closed-loop eigenvector x for
//! λ is, whatever the gain, the null vector of `P(A − λI)` where the rows of P span the orthogonal
//! complement of b (computed by an SVD). The gain component along x (or along an orthonormal
//! basis Q₁ of span{Re x, Im x} for a pair) follows from the row b, and the problem deflates to
//! `(Q₂ᵀAQ₂, Q₂ᵀb)` on the orthogonal complement Q₂ — controllable again. Only orthogonal
//! transformations and SVDs are used; there is no characteristic polynomial and no Ackermann
//! formula. This is the deflation idea of C. Miminis and C. C. Paige, "An algorithm for pole
//! assignment of time invariant linear systems", Int. J. Control 35(2), 1982, and of P. Petkov,
//! N. Christov and M. Konstantinov, "A computational algorithm for pole assignment of linear
//! single-input systems", IEEE TAC 29(11), 1984 (without their Hessenberg bookkeeping: O(n⁴)
//! instead of O(n³), immaterial for the sizes of control design).
//!
//! **Multiple inputs.** J. Kautsky, N. K. Nichols and P. Van Dooren, "Robust pole assignment in
//! linear state feedback", Int. J. Control 41(5), 1985, method 0: with `B = U₀Z` (U₀ orthonormal)
//! and U₁ the orthogonal complement of U₀, the admissible eigenvectors of λⱼ span
//! `Sⱼ = null(U₁ᵀ(A − λⱼI))`; each sweep replaces every eigenvector by the projection onto Sⱼ of
//! the unit vector orthogonal to all other eigenvectors, which maximises |det X| over that column
//! for unit columns (a well-conditioned X makes the closed-loop poles insensitive). A complex pair
//! keeps conjugate eigenvectors (x, x̄) and is updated as a whole, by the exact maximiser of |det X|
//! over x ∈ Sⱼ (the top eigenvector of a small Hermitian matrix; the rank-2 update idea of A. L. Tits
//! and Y. Yang, "Globally convergent algorithms for robust pole assignment by state feedback",
//! IEEE TAC 41(10), 1996). The real closed loop `M = X_r Λ_r X_r⁻¹` uses the real basis
//! (Re x, Im x) and `K = Z⁻¹U₀ᵀ(A − M)`. The sweeps stop when |det X| changes by less than 10⁻³ relative (as in
//! SciPy's `place_poles`) or after 100 sweeps. A pole can be repeated at most rank(B) times (the
//! closed loop is then non-defective); beyond that placement is refused, as python-control does.
//!
//! **Uncontrollable modes.** The controllability staircase of [`crate::analysis`] finds the
//! uncontrollable modes. Placement succeeds when each of them is among the requested poles (within
//! `10⁻⁶·max(1, |λ|)`): the gain acts on the controllable part only and those modes stay where they
//! are. Otherwise [`LtiError::Uncontrollable`] names the mode that would have to move.
//!
//! **Verification.** Every gain is checked by recomputing `eig(A − BK)`: the matching distance to
//! the requested poles must not exceed `s·(10⁻⁷)^{1/k}` with `s = max(1, ‖A − BK‖_F)` and k the
//! largest multiplicity of a requested pole (a k-fold pole of a single-input loop is a Jordan
//! block, whose eigenvalues move like the k-th root of a perturbation); otherwise
//! [`LtiError::VerificationFailed`] reports the distance.

use crate::analysis::controllability_staircase;
use crate::error::{LtiError, Result};
use crate::linalg::{
    EPS, check_finite, check_shape, eigenvalues, frobenius, match_distance, solve, sort_complex, svd_full,
};
use faer::{Mat, MatRef, c64};

/// Which algorithm produced a gain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlaceMethod {
    /// Single-input orthogonal deflation (unique gain).
    SingleInputDeflation,
    /// Kautsky–Nichols–Van Dooren method 0 (multi-input, robust).
    KnvMethod0,
    /// `K = B⁻¹(A − diag(p))` for square invertible B and real poles ([`place_diagonal`]).
    ExactDiagonal,
    /// Nothing to place: every requested pole is an uncontrollable mode, K = 0.
    None,
}

/// A state-feedback gain from [`place`] or [`place_diagonal`].
#[derive(Debug, Clone)]
pub struct Placement {
    /// The gain K (m×n): `A − BK` has the requested eigenvalues; `u = −K x`.
    pub k: Mat<f64>,
    /// The eigenvalues of `A − BK`, recomputed from K, sorted with
    /// [`crate::linalg::sort_complex`].
    pub achieved: Vec<c64>,
    /// Matching distance between the requested and the achieved poles
    /// ([`crate::linalg::match_distance`]).
    pub max_error: f64,
    /// Algorithm used.
    pub method: PlaceMethod,
    /// 2-norm condition number of the (unit-column) closed-loop eigenvector matrix for
    /// [`PlaceMethod::KnvMethod0`] and [`PlaceMethod::ExactDiagonal`] (1 there), the robustness
    /// measure of Kautsky et al.; `None` for single-input placement.
    pub cond: Option<f64>,
    /// KNV sweeps performed (0 for the other methods).
    pub iterations: usize,
}

/// An observer gain from [`place_observer`] or [`place_observer_diagonal`].
#[derive(Debug, Clone)]
pub struct ObserverPlacement {
    /// The gain L (n×p): `A − LC` has the requested eigenvalues.
    pub l: Mat<f64>,
    /// The eigenvalues of `A − LC`, recomputed from L, sorted.
    pub achieved: Vec<c64>,
    /// Matching distance between requested and achieved poles.
    pub max_error: f64,
    /// Algorithm used (on the dual pair (Aᵀ, Cᵀ)).
    pub method: PlaceMethod,
    /// As [`Placement::cond`].
    pub cond: Option<f64>,
    /// As [`Placement::iterations`].
    pub iterations: usize,
}

/// A requested real pole or complex pair (σ ± iω, ω > 0).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Group {
    Real(f64),
    Pair(c64),
}

const ZERO: c64 = c64 { re: 0.0, im: 0.0 };

fn fmt_c(z: c64) -> String {
    if z.im == 0.0 { format!("{:.6}", z.re) } else { format!("{:.6}{:+.6}i", z.re, z.im) }
}

/// Checks conjugate closure and groups the poles (in the given order) into reals and pairs.
fn group_poles(poles: &[c64]) -> Result<Vec<Group>> {
    for (i, p) in poles.iter().enumerate() {
        if !(p.re.is_finite() && p.im.is_finite()) {
            return Err(LtiError::InvalidArgument {
                name: "poles".into(),
                reason: format!("pole {i} is not a finite number ({p})"),
            });
        }
    }
    let tol = |z: c64| 1e-10 * z.norm().max(1.0);
    let mut used = vec![false; poles.len()];
    let mut groups = Vec::new();
    for i in 0..poles.len() {
        if used[i] {
            continue;
        }
        let p = poles[i];
        used[i] = true;
        if p.im.abs() <= tol(p) {
            groups.push(Group::Real(p.re));
            continue;
        }
        let partner = (0..poles.len())
            .filter(|&j| !used[j] && (poles[j] - p.conj()).norm() <= tol(p))
            .min_by(|&x, &y| (poles[x] - p.conj()).norm().total_cmp(&(poles[y] - p.conj()).norm()));
        match partner {
            Some(j) => {
                used[j] = true;
                let q = poles[j];
                groups.push(Group::Pair(c64::new(0.5 * (p.re + q.re), 0.5 * (p.im.abs() + q.im.abs()))));
            }
            None => {
                return Err(LtiError::InvalidArgument {
                    name: "poles".into(),
                    reason: format!(
                        "the requested poles must be closed under complex conjugation: {} has no partner {}",
                        fmt_c(p),
                        fmt_c(p.conj())
                    ),
                });
            }
        }
    }
    Ok(groups)
}

fn group_list(groups: &[Group]) -> Vec<c64> {
    let mut v = Vec::new();
    for g in groups {
        match *g {
            Group::Real(x) => v.push(c64::new(x, 0.0)),
            Group::Pair(z) => {
                v.push(z);
                v.push(z.conj());
            }
        }
    }
    v
}

fn largest_multiplicity(poles: &[c64]) -> usize {
    poles
        .iter()
        .map(|p| poles.iter().filter(|q| (*q - p).norm() <= 1e-8 * p.norm().max(1.0)).count())
        .max()
        .unwrap_or(1)
}

fn cmat(m: MatRef<'_, f64>) -> Mat<c64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| c64::new(m[(i, j)], 0.0))
}

/// Orthonormal basis of the right null space of a complex matrix with `dim` columns of kernel.
fn complex_null_space(m: MatRef<'_, c64>, dim: usize) -> Result<Mat<c64>> {
    let c = m.ncols();
    if m.nrows() == 0 {
        return Ok(Mat::<c64>::identity(c, c).as_ref().subcols(c - dim, dim).to_owned());
    }
    let svd = m.svd().map_err(|e| LtiError::NoConvergence {
        algorithm: "complex singular value decomposition".into(),
        detail: format!("{e:?}"),
    })?;
    Ok(svd.V().subcols(c - dim, dim).to_owned())
}

/// Single-input placement by orthogonal deflation: f with eig(A − b fᵀ) = the groups.
fn place_single(a: MatRef<'_, f64>, b: MatRef<'_, f64>, groups: &[Group]) -> Result<Mat<f64>> {
    let n = a.nrows();
    let mut ak = a.to_owned();
    let mut bk = b.to_owned();
    let mut qk = Mat::<f64>::identity(n, n);
    let mut f = Mat::<f64>::zeros(n, 1);
    for g in groups {
        let r = ak.nrows();
        let nb = frobenius(bk.as_ref());
        if nb <= EPS * frobenius(ak.as_ref()).max(f64::MIN_POSITIVE) || nb == 0.0 {
            return Err(LtiError::Uncontrollable {
                mode: "(deflated part)".into(),
                detail: "the input vanished during deflation; (A, B) is numerically uncontrollable".into(),
            });
        }
        let (ub, _, _) = svd_full(bk.as_ref())?;
        let u = ub.as_ref().subcols(0, 1);
        let ubt = u.transpose() * &bk; // 1×1: ±‖b‖
        let ub_scalar = ubt[(0, 0)];
        let perp = ub.as_ref().subcols(1, r - 1);
        let (q1, lam) = match *g {
            Group::Real(l) => {
                let x = if r == 1 {
                    Mat::<f64>::identity(1, 1)
                } else {
                    let shifted = &ak - Mat::<f64>::identity(r, r) * l;
                    let nmat = perp.transpose() * &shifted;
                    let (_, _, v) = svd_full(nmat.as_ref())?;
                    v.as_ref().subcols(r - 1, 1).to_owned()
                };
                (x, Mat::from_fn(1, 1, |_, _| l))
            }
            Group::Pair(z) => {
                if r < 2 {
                    return Err(LtiError::InvalidArgument {
                        name: "poles".into(),
                        reason: "internal: a complex pair left for a one-dimensional remainder".into(),
                    });
                }
                let shifted =
                    Mat::<c64>::from_fn(r, r, |i, j| c64::new(ak[(i, j)], 0.0) - if i == j { z } else { ZERO });
                let nmat = cmat(perp.transpose()) * &shifted;
                let x = complex_null_space(nmat.as_ref(), 1)?;
                // Rotate the phase so that Re x ⊥ Im x (best conditioned real basis).
                let mut s = ZERO;
                for i in 0..r {
                    s += x[(i, 0)] * x[(i, 0)];
                }
                let rot = c64::from_polar(1.0, -0.5 * s.arg());
                let xr = Mat::from_fn(r, 2, |i, j| {
                    let v = x[(i, 0)] * rot;
                    if j == 0 { v.re } else { v.im }
                });
                let qr = xr.qr();
                let q1 = qr.compute_thin_Q();
                let rr = qr.thin_R().to_owned();
                // A X = X Λ₂ on the projected rows with X = [Re x, Im x], Λ₂ = [[σ, ω], [−ω, σ]];
                // in the basis Q₁ = X R⁻¹: Λ = R Λ₂ R⁻¹.
                let l2 = Mat::from_fn(2, 2, |i, j| match (i, j) {
                    (0, 0) | (1, 1) => z.re,
                    (0, 1) => z.im,
                    _ => -z.im,
                });
                let rl = &rr * &l2;
                // Λ = (R Λ₂) R⁻¹: solve Rᵀ Λᵀ = (R Λ₂)ᵀ.
                let lt = solve("R", rr.transpose(), rl.transpose(), "complex pair basis")?;
                (q1, lt.transpose().to_owned())
            }
        };
        let k = q1.ncols();
        // fᵀQ₁ = uᵀ(A Q₁ − Q₁Λ)/(uᵀb).
        let resid = &ak * &q1 - &q1 * &lam;
        let gt = (u.transpose() * &resid) * (1.0 / ub_scalar); // 1×k
        f += &qk * &q1 * gt.transpose();
        if r == k {
            break;
        }
        let (uq, _, _) = svd_full(q1.as_ref())?;
        let q2 = uq.as_ref().subcols(k, r - k).to_owned();
        ak = q2.transpose() * &ak * &q2;
        bk = q2.transpose() * &bk;
        qk = &qk * &q2;
    }
    Ok(f.transpose().to_owned())
}

/// KNV method 0 for (A, B) with B of full column rank r ≥ 1: returns (K, cond X, sweeps).
fn place_knv0(a: MatRef<'_, f64>, b: MatRef<'_, f64>, groups: &[Group]) -> Result<(Mat<f64>, f64, usize)> {
    let n = a.nrows();
    let r = b.ncols();
    let (u, s, v) = svd_full(b)?;
    let u0 = u.as_ref().subcols(0, r);
    let u1 = u.as_ref().subcols(r, n - r);
    // B = U₀ Z with Z = Σ Vᵀ (r×r).
    let z = Mat::from_fn(r, r, |i, j| s[i] * v[(j, i)]);
    // Slots: (eigenvalue, index of the conjugate partner slot for a pair).
    let mut lams: Vec<c64> = Vec::new();
    let mut pair_first: Vec<bool> = Vec::new();
    for g in groups {
        match *g {
            Group::Real(x) => {
                lams.push(c64::new(x, 0.0));
                pair_first.push(false);
            }
            Group::Pair(w) => {
                lams.push(w);
                pair_first.push(true);
                lams.push(w.conj());
                pair_first.push(false);
            }
        }
    }
    // Admissible subspaces Sⱼ = null(U₁ᵀ(A − λⱼI)), n×r; shared between equal poles.
    let u1c = cmat(u1.transpose());
    let mut bases: Vec<Mat<c64>> = Vec::with_capacity(n);
    let mut occurrence: Vec<usize> = Vec::with_capacity(n);
    for (j, &l) in lams.iter().enumerate() {
        let prev = (0..j).rev().find(|&i| (lams[i] - l).norm() <= 1e-8 * l.norm().max(1.0));
        if let Some(i) = prev {
            bases.push(bases[i].clone());
            occurrence.push(occurrence[i] + 1);
            continue;
        }
        let basis = if l.im == 0.0 {
            let shifted = a - Mat::<f64>::identity(n, n) * l.re;
            let nmat = u1.transpose() * &shifted;
            let sb = if n == r {
                Mat::<f64>::identity(n, n)
            } else {
                let (_, _, vv) = svd_full(nmat.as_ref())?;
                vv.as_ref().subcols(n - r, r).to_owned()
            };
            cmat(sb.as_ref())
        } else {
            let shifted = Mat::<c64>::from_fn(n, n, |i, jj| c64::new(a[(i, jj)], 0.0) - if i == jj { l } else { ZERO });
            let nmat = &u1c * &shifted;
            complex_null_space(nmat.as_ref(), r)?
        };
        bases.push(basis);
        occurrence.push(0);
    }
    // Initial eigenvectors: the occurrence-th basis vector of Sⱼ (distinct for repeated poles);
    // for a complex pole the combination s_c + i·s_{c+1} of two basis vectors, so that x and x̄
    // are independent even when the basis of Sⱼ is real (e.g. B square, Sⱼ = ℝⁿ): a real x
    // would make the pair (x, x̄) parallel, and the sweeps cannot leave that singular start.
    let mut x = Mat::<c64>::zeros(n, n);
    for j in 0..n {
        if j > 0 && pair_first[j - 1] {
            continue; // set with its partner
        }
        let col = occurrence[j] % r;
        if pair_first[j] {
            let col2 = (occurrence[j] + 1) % r;
            let h = std::f64::consts::FRAC_1_SQRT_2;
            for i in 0..n {
                x[(i, j)] = (bases[j][(i, col)] + c64::new(0.0, 1.0) * bases[j][(i, col2)]) * h;
            }
        } else {
            for i in 0..n {
                x[(i, j)] = bases[j][(i, col)];
            }
        }
        if pair_first[j] {
            for i in 0..n {
                x[(i, j + 1)] = x[(i, j)].conj();
            }
        }
    }
    let logdet = |x: &Mat<c64>| -> Result<f64> {
        let sv = x.singular_values().map_err(|e| LtiError::NoConvergence {
            algorithm: "complex singular value decomposition".into(),
            detail: format!("{e:?}"),
        })?;
        Ok(sv.iter().map(|s| s.max(f64::MIN_POSITIVE).ln()).sum())
    };
    let mut prev = logdet(&x)?;
    let mut sweeps = 0;
    const MAX_SWEEPS: usize = 100;
    while sweeps < MAX_SWEEPS {
        sweeps += 1;
        for j in 0..n {
            if j > 0 && pair_first[j - 1] {
                continue;
            }
            let width = if pair_first[j] { 2 } else { 1 };
            // W: real orthonormal basis of the orthogonal complement of the other eigenvectors.
            // Their span is closed under conjugation, so it is the span of the real matrix of
            // real parts and (Re x, Im x) pairs, and its complement has a real basis.
            let mut others = Mat::<f64>::zeros(n, n - width);
            let mut col = 0;
            let mut k = 0;
            while k < n {
                if k == j {
                    k += width;
                    continue;
                }
                if pair_first[k] {
                    for i in 0..n {
                        others[(i, col)] = x[(i, k)].re;
                        others[(i, col + 1)] = x[(i, k)].im;
                    }
                    col += 2;
                    k += 2;
                } else {
                    for i in 0..n {
                        others[(i, col)] = x[(i, k)].re;
                    }
                    col += 1;
                    k += 1;
                }
            }
            let w = if n == width {
                Mat::<f64>::identity(n, n)
            } else {
                let (uo, _, _) = svd_full(others.as_ref())?;
                uo.as_ref().subcols(n - width, width).to_owned()
            };
            let sj = &bases[j];
            // |det X| = |det[O, W]| · |det(Wᴴ [columns of slot j])| for unit columns: maximise the
            // last factor over the admissible unit vectors x = Sⱼ a.
            let a: Vec<c64> = if width == 1 {
                // Real pole: maximiser x ∝ Sⱼ Sⱼᴴ w (the KNV method 0 update).
                (0..r).map(|kk| (0..n).map(|i| sj[(i, kk)].conj() * w[(i, 0)]).sum()).collect()
            } else {
                // Complex pair (rank-2 update, as Tits & Yang do for pairs): with q_k = Sⱼᵀ w_k,
                // det(Wᵀ[x, x̄]) = aᴴ H a, H = conj(q₂) q₁ᵀ − conj(q₁) q₂ᵀ skew-Hermitian; the
                // maximiser of |aᴴHa| is the eigenvector of the Hermitian −iH of largest |λ|.
                let q: Vec<Vec<c64>> =
                    (0..2).map(|kk| (0..r).map(|l| (0..n).map(|i| sj[(i, l)] * w[(i, kk)]).sum()).collect()).collect();
                let herm = Mat::<c64>::from_fn(r, r, |l, jj| {
                    let h = q[1][l].conj() * q[0][jj] - q[0][l].conj() * q[1][jj];
                    c64::new(h.im, -h.re) // −i·h
                });
                let evd = herm.self_adjoint_eigen(faer::Side::Lower).map_err(|e| LtiError::NoConvergence {
                    algorithm: "Hermitian eigenvalue iteration".into(),
                    detail: format!("{e:?}"),
                })?;
                let sv = evd.S().column_vector();
                let best = (0..r).max_by(|&p, &qq| sv[p].re.abs().total_cmp(&sv[qq].re.abs())).unwrap_or(0);
                (0..r).map(|l| evd.U()[(l, best)]).collect()
            };
            let mut xn: Vec<c64> = (0..n).map(|i| (0..r).map(|kk| sj[(i, kk)] * a[kk]).sum()).collect();
            if width == 1 {
                for v in &mut xn {
                    v.im = 0.0;
                }
            }
            let nrm = xn.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
            if nrm <= 1e-12 {
                continue;
            }
            for i in 0..n {
                x[(i, j)] = xn[i] / nrm;
                if width == 2 {
                    x[(i, j + 1)] = x[(i, j)].conj();
                }
            }
        }
        let cur = logdet(&x)?;
        let change = (cur - prev).abs();
        prev = cur;
        if change < 1e-3 {
            break;
        }
    }
    let sv = x.singular_values().map_err(|e| LtiError::NoConvergence {
        algorithm: "complex singular value decomposition".into(),
        detail: format!("{e:?}"),
    })?;
    let cond = sv[0] / sv[n - 1].max(f64::MIN_POSITIVE);
    // Real basis and real block-diagonal Λ: M X_r = X_r Λ_r.
    let mut xr = Mat::<f64>::zeros(n, n);
    let mut lr = Mat::<f64>::zeros(n, n);
    let mut j = 0;
    while j < n {
        if pair_first[j] {
            for i in 0..n {
                xr[(i, j)] = x[(i, j)].re;
                xr[(i, j + 1)] = x[(i, j)].im;
            }
            let (sg, om) = (lams[j].re, lams[j].im);
            lr[(j, j)] = sg;
            lr[(j, j + 1)] = om;
            lr[(j + 1, j)] = -om;
            lr[(j + 1, j + 1)] = sg;
            j += 2;
        } else {
            for i in 0..n {
                xr[(i, j)] = x[(i, j)].re;
            }
            lr[(j, j)] = lams[j].re;
            j += 1;
        }
    }
    let xl = &xr * &lr;
    let mt = solve(
        "closed-loop eigenvector matrix X",
        xr.transpose(),
        xl.transpose(),
        "the eigenvectors chosen by KNV are linearly dependent (repeated poles beyond rank(B)?)",
    )?;
    let m = mt.transpose().to_owned();
    let rhs = u0.transpose() * (a - &m);
    let k = solve("Z (B = U₀Z)", z.as_ref(), rhs.as_ref(), "B must have full column rank")?;
    Ok((k, cond, sweeps))
}

fn validate(a: MatRef<'_, f64>, b: MatRef<'_, f64>, bname: &str, poles: &[c64]) -> Result<usize> {
    let n = a.nrows();
    check_shape("A", a, n, n, "square, n×n")?;
    if b.nrows() != n {
        return Err(LtiError::DimensionMismatch {
            matrix: bname.into(),
            expected: format!("{n} rows (n, as A)"),
            found: format!("{}×{}", b.nrows(), b.ncols()),
        });
    }
    check_finite("A", a)?;
    check_finite(bname, b)?;
    if poles.len() != n {
        return Err(LtiError::DimensionMismatch {
            matrix: "poles".into(),
            expected: format!("{n} poles (one per state)"),
            found: format!("{} poles", poles.len()),
        });
    }
    Ok(n)
}

fn verify(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    k: MatRef<'_, f64>,
    requested: &[c64],
    single: bool,
) -> Result<(Vec<c64>, f64)> {
    let cl = a - b * k;
    let mut achieved = eigenvalues(cl.as_ref())?;
    sort_complex(&mut achieved);
    let err = match_distance(requested, &achieved);
    let mult = if single { largest_multiplicity(requested) } else { 1 };
    let tol = frobenius(cl.as_ref()).max(1.0) * 1e-7f64.powf(1.0 / mult as f64);
    if err.is_nan() || err > tol {
        return Err(LtiError::VerificationFailed {
            what: "pole placement".into(),
            detail: format!(
                "the eigenvalues of A − BK are {:.3e} away from the requested poles (allowed {tol:.3e}); the \
                 placement problem is too ill conditioned for these poles",
                err
            ),
        });
    }
    Ok((achieved, err))
}

/// Pole placement by state feedback: K (m×n) such that `eig(A − BK)` are the requested poles
/// (python-control's `place(A, B, p)`; `u = −Kx`).
///
/// Single input (rank B = 1): orthogonal deflation, unique gain; repeated poles of any
/// multiplicity allowed (they form one Jordan block). Multiple inputs: KNV method 0 (robust,
/// `Placement::cond` reports the eigenvector conditioning), each pole at most rank(B) times. A
/// rank-deficient B is compressed to its range first. See the module documentation for the
/// algorithms, the treatment of uncontrollable modes and the verification.
///
/// # Errors
/// [`LtiError::DimensionMismatch`] (A n×n, B n×m, n poles), [`LtiError::NonFinite`];
/// [`LtiError::InvalidArgument`] if the poles are not closed under conjugation or a pole is
/// repeated more than rank(B) times with rank(B) ≥ 2; [`LtiError::Uncontrollable`] if an
/// uncontrollable mode is not among the requested poles; [`LtiError::VerificationFailed`] if the
/// recomputed closed-loop poles are off.
///
/// # References
/// J. Kautsky, N. K. Nichols, P. Van Dooren, Int. J. Control 41(5), 1985; C. Miminis,
/// C. C. Paige, Int. J. Control 35(2), 1982.
///
/// # Example
/// ```
/// use odsmc_lti::{Mat, c64, place::place};
/// // §4.4.1: (G₁₁, G₁₂) of the HIRM canonical form, σ(G₁₁ − G₁₂F_c) = {0.90, 0.96}.
/// let g11 = Mat::from_fn(2, 2, |i, j| [[0.9798, 0.0149], [0.0248, 0.9823]][i][j]);
/// let g12 = Mat::from_fn(2, 1, |i, _| [0.0336, 0.0005][i]);
/// let p = place(g11.as_ref(), g12.as_ref(), &[c64::new(0.9, 0.0), c64::new(0.96, 0.0)]).unwrap();
/// assert!(p.max_error < 1e-10);
/// assert!((p.k[(0, 0)] - 3.0030).abs() < 0.02 && (p.k[(0, 1)] - 2.6203).abs() < 0.02);
/// ```
pub fn place(a: MatRef<'_, f64>, b: MatRef<'_, f64>, poles: &[c64]) -> Result<Placement> {
    let n = validate(a, b, "B", poles)?;
    let m = b.ncols();
    let groups = group_poles(poles)?;
    let requested = group_list(&groups);
    if n == 0 {
        return Ok(Placement {
            k: Mat::zeros(m, 0),
            achieved: Vec::new(),
            max_error: 0.0,
            method: PlaceMethod::None,
            cond: None,
            iterations: 0,
        });
    }
    // Uncontrollable modes must be among the requested poles; they are kept.
    let st = controllability_staircase(a, b, None)?;
    let nc = st.controllable_dim;
    let mut remaining = requested.clone();
    for mu in &st.uncontrollable_modes {
        let best = remaining.iter().enumerate().map(|(i, p)| (i, (p - mu).norm())).min_by(|x, y| x.1.total_cmp(&y.1));
        match best {
            Some((i, d)) if d <= 1e-6 * mu.norm().max(1.0) => {
                remaining.remove(i);
            }
            _ => {
                return Err(LtiError::Uncontrollable {
                    mode: fmt_c(*mu),
                    detail: format!(
                        "{} of the {n} modes cannot be moved by B; request them among the poles to keep them, \
                         or change B",
                        n - nc
                    ),
                });
            }
        }
    }
    let zt = st.z.transpose().to_owned();
    let at = &zt * a * &st.z;
    let bt = &zt * b;
    let ac = at.as_ref().submatrix(0, 0, nc, nc).to_owned();
    let bc = bt.as_ref().subrows(0, nc).to_owned();
    let (kc, method, cond, iterations) = if nc == 0 {
        (Mat::<f64>::zeros(m, 0), PlaceMethod::None, None, 0)
    } else {
        let rem_groups = group_poles(&remaining)?;
        // Compress B to its range: B V_r has full column rank r.
        let (_, sv, v) = svd_full(bc.as_ref())?;
        let tol = (nc.max(m) as f64) * EPS * sv.first().copied().unwrap_or(0.0);
        let r = sv.iter().filter(|&&s| s > tol).count().max(1);
        let vr = v.as_ref().subcols(0, r).to_owned();
        let bh = &bc * &vr;
        if r == 1 {
            let kh = place_single(ac.as_ref(), bh.as_ref(), &rem_groups)?;
            (&vr * kh, PlaceMethod::SingleInputDeflation, None, 0)
        } else {
            let rem_list = group_list(&rem_groups);
            for p in &rem_list {
                let k = rem_list.iter().filter(|q| (*q - p).norm() <= 1e-8 * p.norm().max(1.0)).count();
                if k > r {
                    return Err(LtiError::InvalidArgument {
                        name: "poles".into(),
                        reason: format!(
                            "{} is requested {k} times, more than rank(B) = {r}: robust (KNV) placement assigns a \
                             pole at most rank(B) times",
                            fmt_c(*p)
                        ),
                    });
                }
            }
            let (kh, cond, it) = place_knv0(ac.as_ref(), bh.as_ref(), &rem_groups)?;
            (&vr * kh, PlaceMethod::KnvMethod0, Some(cond), it)
        }
    };
    // K = [K_c 0] Zᵀ.
    let mut kz = Mat::<f64>::zeros(m, n);
    kz.as_mut().subcols_mut(0, nc).copy_from(&kc);
    let k = &kz * &zt;
    let single = method == PlaceMethod::SingleInputDeflation;
    let (achieved, max_error) = verify(a, b, k.as_ref(), &requested, single)?;
    Ok(Placement { k, achieved, max_error, method, cond, iterations })
}

/// Exact diagonal placement for square invertible B and real poles:
/// `K = B⁻¹(A − diag(p₁, …, pₙ))`, so that `A − BK = diag(p)` **in the given order**.
///
/// This reproduces the closed loops of the thesis designs made with MATLAB's `place` and a square
/// B (errata, "Pole placement"). It is not the robust choice in general (the closed loop is
/// diagonal in the given coordinates); [`place`] returns the KNV gain instead.
///
/// # Errors
/// [`LtiError::DimensionMismatch`] unless A and B are n×n and there are n poles;
/// [`LtiError::InvalidArgument`] for a non-real pole; [`LtiError::Singular`] for a singular B;
/// [`LtiError::VerificationFailed`] as [`place`].
///
/// # Example
/// ```
/// use odsmc_lti::{Mat, c64, place::place_diagonal};
/// let a = Mat::from_fn(2, 2, |i, j| [[1.0, 2.0], [3.0, 4.0]][i][j]);
/// let b = Mat::from_fn(2, 2, |i, j| [[1.0, 0.5], [0.0, 2.0]][i][j]);
/// let p = place_diagonal(a.as_ref(), b.as_ref(), &[c64::new(0.5, 0.0), c64::new(0.2, 0.0)]).unwrap();
/// let cl = &a - &b * &p.k;
/// assert!((cl[(0, 0)] - 0.5).abs() < 1e-14 && (cl[(1, 1)] - 0.2).abs() < 1e-14 && cl[(0, 1)].abs() < 1e-14);
/// ```
pub fn place_diagonal(a: MatRef<'_, f64>, b: MatRef<'_, f64>, poles: &[c64]) -> Result<Placement> {
    let n = validate(a, b, "B", poles)?;
    check_shape("B", b, n, n, "n×n: the exact diagonal placement needs a square B")?;
    for (i, p) in poles.iter().enumerate() {
        if p.im != 0.0 || !p.re.is_finite() {
            return Err(LtiError::InvalidArgument {
                name: "poles".into(),
                reason: format!("the exact diagonal placement needs real poles; pole {i} is {}", fmt_c(*p)),
            });
        }
    }
    let target = Mat::from_fn(n, n, |i, j| if i == j { poles[i].re } else { 0.0 });
    let k =
        solve("B", b, (a - &target).as_ref(), "the exact diagonal placement K = B⁻¹(A − diag(p)) needs B invertible")?;
    let requested: Vec<c64> = poles.to_vec();
    let (achieved, max_error) = verify(a, b, k.as_ref(), &requested, false)?;
    Ok(Placement { k, achieved, max_error, method: PlaceMethod::ExactDiagonal, cond: Some(1.0), iterations: 0 })
}

fn observer_from(p: Placement, a: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Result<ObserverPlacement> {
    let l = p.k.transpose().to_owned();
    let cl = a - &l * c;
    let achieved = eigenvalues(cl.as_ref())?;
    let max_error = p.max_error.max(match_distance(&p.achieved, &achieved));
    Ok(ObserverPlacement { l, achieved, max_error, method: p.method, cond: p.cond, iterations: p.iterations })
}

/// Observer gain L (n×p) such that `eig(A − LC)` are the requested poles, by duality:
/// `L = place(Aᵀ, Cᵀ, poles).kᵀ`. Same algorithms, conditions and errors as [`place`]
/// (an unobservable mode plays the role of an uncontrollable one).
///
/// # Errors
/// As [`place`] for the pair (Aᵀ, Cᵀ).
///
/// # Example
/// ```
/// use odsmc_lti::{Mat, c64, place::place_observer};
/// // §3.4: W for (Ḡ₁₁, L̄₁ = [0 1]) with σ(Ḡ₁₁ − W L̄₁) = {0.9, 0.95}; printed W = [0.0023; 0.1108].
/// let g11 = Mat::from_fn(2, 2, |i, j| [[0.9611, 0.0115], [-0.0735, 0.9997]][i][j]);
/// let l1 = Mat::from_fn(1, 2, |_, j| [0.0, 1.0][j]);
/// let w = place_observer(g11.as_ref(), l1.as_ref(), &[c64::new(0.9, 0.0), c64::new(0.95, 0.0)]).unwrap();
/// assert!((w.l[(0, 0)] - 0.0023).abs() < 5e-5 && (w.l[(1, 0)] - 0.1108).abs() < 5e-5);
/// ```
pub fn place_observer(a: MatRef<'_, f64>, c: MatRef<'_, f64>, poles: &[c64]) -> Result<ObserverPlacement> {
    let n = a.nrows();
    check_shape("A", a, n, n, "square, n×n")?;
    if c.ncols() != n {
        return Err(LtiError::DimensionMismatch {
            matrix: "C".into(),
            expected: format!("{n} columns (n, as A)"),
            found: format!("{}×{}", c.nrows(), c.ncols()),
        });
    }
    let at = a.transpose().to_owned();
    let ct = c.transpose().to_owned();
    let p = place(at.as_ref(), ct.as_ref(), poles).map_err(|e| match e {
        LtiError::Uncontrollable { mode, detail } => LtiError::Uncontrollable {
            mode,
            detail: format!("(A, C) is not observable: this mode cannot be moved by an observer gain; {detail}"),
        },
        other => other,
    })?;
    observer_from(p, a, c)
}

/// Exact diagonal observer placement for square invertible C and real poles:
/// `L = (A − diag(p))C⁻¹`, so that `A − LC = diag(p)` in the given order (the dual of
/// [`place_diagonal`]; e.g. Γ of §4.4.1 with C₁ square).
///
/// # Errors
/// As [`place_diagonal`] for (Aᵀ, Cᵀ).
pub fn place_observer_diagonal(a: MatRef<'_, f64>, c: MatRef<'_, f64>, poles: &[c64]) -> Result<ObserverPlacement> {
    let n = a.nrows();
    check_shape("A", a, n, n, "square, n×n")?;
    check_shape("C", c, n, n, "n×n: the exact diagonal placement needs a square C")?;
    let at = a.transpose().to_owned();
    let ct = c.transpose().to_owned();
    let p = place_diagonal(at.as_ref(), ct.as_ref(), poles)?;
    observer_from(p, a, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(rows: &[&[f64]]) -> Mat<f64> {
        Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
    }

    fn r(x: f64) -> c64 {
        c64::new(x, 0.0)
    }

    #[test]
    fn double_integrator_deadbeat() {
        // x⁺ = [[1, 1], [0, 1]]x + [0; 1]u: deadbeat K = [1, 2] (characteristic polynomial z²).
        let a = m(&[&[1.0, 1.0], &[0.0, 1.0]]);
        let b = m(&[&[0.0], &[1.0]]);
        let p = place(a.as_ref(), b.as_ref(), &[r(0.0), r(0.0)]).unwrap();
        assert_eq!(p.method, PlaceMethod::SingleInputDeflation);
        assert!((p.k[(0, 0)] - 1.0).abs() < 1e-14 && (p.k[(0, 1)] - 2.0).abs() < 1e-14, "{:?}", p.k);
    }

    #[test]
    fn complex_pair_single_input() {
        // Oscillator, target 0.5 ± 0.5i: char. poly z² − z + 0.5.
        let a = m(&[&[0.0, 1.0], &[-1.0, 0.0]]);
        let b = m(&[&[0.0], &[1.0]]);
        let p = place(a.as_ref(), b.as_ref(), &[c64::new(0.5, 0.5), c64::new(0.5, -0.5)]).unwrap();
        // A − bk = [[0, 1], [−1 − k₀, −k₁]]: trace −k₁ = 1, det 1 + k₀ = 0.5.
        assert!((p.k[(0, 0)] + 0.5).abs() < 1e-14 && (p.k[(0, 1)] + 1.0).abs() < 1e-14, "{:?}", p.k);
    }

    #[test]
    fn poles_must_be_conjugate_closed() {
        let a = Mat::<f64>::identity(2, 2);
        let b = Mat::<f64>::identity(2, 2);
        let e = place(a.as_ref(), b.as_ref(), &[c64::new(0.5, 0.1), c64::new(0.5, 0.2)]).unwrap_err();
        assert!(e.to_string().contains("closed under complex conjugation"), "{e}");
    }
}
