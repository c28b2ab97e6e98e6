//! Discrete-time matrix equations: the Stein (discrete Lyapunov) equation and the discrete
//! algebraic Riccati equation, including the cheap-control (R = 0) min-max Riccati equation of the
//! thesis (§2.3.3, (4.2.7)).
//!
//! | function | equation | algorithm |
//! |---|---|---|
//! | [`dlyap`] | `A X Aᵀ − X + Q = 0` (python-control convention) | Bartels–Stewart on the complex QZ form |
//! | [`dlyap_t`] | `Aᵀ X A − X + Q = 0` (the thesis' form, Appendix B.1) | [`dlyap`] applied to Aᵀ |
//! | [`dare`], [`dare_cross`] | `AᵀXA − X − (AᵀXB + S)(R + BᵀXB)⁻¹(BᵀXA + Sᵀ) + Q = 0`, R ≻ 0 | structure-preserving doubling + one Newton step |
//! | [`dare_cheap`] | `P = Q + GᵀPG − GᵀPH(HᵀPH)⁻¹HᵀPG` ((4.2.7) with R = 0) | exact reduction to an order-(n − m) [`dare_cross`] |
//!
//! **Stein equation.** `A` is reduced by the QZ algorithm of faer applied to the pair `(A, I)` to
//! the complex generalized Schur form `A = Q S Zᴴ`, `I = Q T Zᴴ` (S, T upper triangular). With
//! `Y = Zᴴ X Z` the equation becomes `S Y Sᴴ − T Y Tᴴ + Qᴴ Q̂ Q = 0`, which is solved column by
//! column by back substitution in O(n³) operations (the Bartels–Stewart idea, R. H. Bartels and
//! G. W. Stewart, "Solution of the matrix equation AX + XB = C", Comm. ACM 15(9), 1972, in the
//! generalized triangular form of J. D. Gardiner, A. J. Laub, J. J. Amato and C. B. Moler,
//! "Solution of the Sylvester matrix equation AXBᵀ + CXDᵀ = E", ACM TOMS 18(2), 1992). The
//! equation has a unique solution iff `λᵢ λⱼ ≠ 1` for all eigenvalues of A: A need not be stable.
//! No Kronecker product is formed. Every solution is residual-checked.
//!
//! **Riccati equation.** The structure-preserving doubling algorithm (SDA) of E. K.-W. Chu,
//! H.-Y. Fan, W.-W. Lin and C.-S. Wang, "Structure-preserving algorithms for periodic discrete-time
//! algebraic Riccati equations", Int. J. Control 77(8), 2004, with the convergence theory of
//! W.-W. Lin and S.-F. Xu, SIAM J. Matrix Anal. Appl. 28(1), 2006: with `A₀ = A − BR⁻¹Sᵀ`,
//! `G₀ = BR⁻¹Bᵀ`, `H₀ = Q − SR⁻¹Sᵀ`,
//! `Aₖ₊₁ = Aₖ(I + GₖHₖ)⁻¹Aₖ`, `Gₖ₊₁ = Gₖ + Aₖ(I + GₖHₖ)⁻¹GₖAₖᵀ`, `Hₖ₊₁ = Hₖ + AₖᵀHₖ(I + GₖHₖ)⁻¹Aₖ`,
//! and `Hₖ → X` quadratically when the stabilising solution exists. One Newton (Hewer 1971) step,
//! a [`dlyap_t`] solve, then refines X; the result is kept only if the residual is small and the
//! closed loop `A − BK` is Schur stable.
//!
//! **Cheap control.** With R = 0 the Riccati equation (4.2.7) is singular, but it reduces exactly to
//! a regular one: in orthogonal coordinates where `H = [0; H₂]` the next value of the last m
//! coordinates is free, so `P̄ = Q̄ + [Ḡ₁₁ Ḡ₁₂]ᵀ S [Ḡ₁₁ Ḡ₁₂]`, where S is the stabilising solution
//! of the order-(n − m) DARE with `A = Ḡ₁₁`, `B = Ḡ₁₂`, `Q = Q̄₁₁`, `R = Q̄₂₂`, cross term `Q̄₁₂`
//! (derivation in [`dare_cheap`]). This is the reduced-order sliding dynamics of §2.3.3.

use crate::error::{LtiError, Result};
use crate::linalg::{
    EPS, check_finite, check_shape, eigenvalues, frobenius, max_abs_diff, max_eig_sym, min_eig_sym, rank, solve,
    svd_full, sym_part,
};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::gevd::gen_hessenberg::{
    GeneralizedHessenbergParams, generalized_hessenberg, generalized_hessenberg_scratch,
};
use faer::linalg::gevd::qz_cplx::{hessenberg_to_qz, hessenberg_to_qz_scratch};
use faer::linalg::gevd::{ComputeEigenvectors, GeneralizedSchurParams};
use faer::prelude::*;
use faer::{Auto, Mat, MatRef, Par, c64};

/// Relative residual accepted by the a-posteriori checks, as a multiple of `n·ε`.
///
/// The backward-stable building blocks used here give relative residuals of a few `n·ε`; the
/// check is meant to catch a failed computation (non-convergence, a nearly singular equation),
/// so it allows three orders of magnitude more.
const RESIDUAL_FACTOR: f64 = 1e3;

/// `x ≤ bound`, false for NaN (so that a NaN residual fails a check).
fn le(x: f64, bound: f64) -> bool {
    x <= bound
}

/// `x > bound`, false for NaN.
fn gt(x: f64, bound: f64) -> bool {
    x > bound
}

/// Complex generalized Schur form of `(A, I)`: `A = Q S Zᴴ`, `I = Q T Zᴴ`.
struct ComplexQz {
    s: Mat<c64>,
    t: Mat<c64>,
    q: Mat<c64>,
    z: Mat<c64>,
}

fn to_complex(m: MatRef<'_, f64>) -> Mat<c64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| c64::new(m[(i, j)], 0.0))
}

/// QZ of `(A, I)` with faer's complex Hessenberg-triangular reduction and QZ iteration.
fn qz_with_identity(a: MatRef<'_, f64>) -> Result<ComplexQz> {
    let n = a.nrows();
    let mut s = to_complex(a);
    let mut t = Mat::<c64>::identity(n, n);
    let mut q = Mat::<c64>::identity(n, n);
    let mut z = Mat::<c64>::identity(n, n);
    if n == 0 {
        return Ok(ComplexQz { s, t, q, z });
    }
    let par = Par::Seq;
    let hparams = <GeneralizedHessenbergParams as Auto<c64>>::auto();
    // faer's blocked (multishift, aggressive early deflation) complex QZ was measured to be 5–25×
    // slower than the small-bulge code for n = 75…120 (up to seconds); the unblocked sweep is used.
    let mut sparams = <GeneralizedSchurParams as Auto<c64>>::auto();
    sparams.blocking_threshold = usize::MAX;
    let req = StackReq::any_of(&[
        generalized_hessenberg_scratch::<c64>(n, hparams),
        hessenberg_to_qz_scratch::<c64>(n, par, sparams),
    ]);
    let mut mem = MemBuffer::new(req);
    let stack = MemStack::new(&mut mem);
    // (A, I): I is already upper triangular, as the Hessenberg-triangular reduction requires.
    generalized_hessenberg(s.as_mut(), t.as_mut(), Some(q.as_mut()), Some(z.as_mut()), par, stack, hparams);
    let mut alpha = Col::<c64>::zeros(n);
    let mut beta = Col::<c64>::zeros(n);
    hessenberg_to_qz(
        s.as_mut(),
        t.as_mut(),
        Some(q.as_mut()),
        Some(z.as_mut()),
        alpha.as_mut(),
        beta.as_mut(),
        ComputeEigenvectors::Yes,
        par,
        sparams,
        stack,
    );
    for j in 0..n {
        for i in j + 1..n {
            s[(i, j)] = c64::new(0.0, 0.0);
            t[(i, j)] = c64::new(0.0, 0.0);
        }
    }
    // A-posteriori check of the decomposition: ‖Q S Zᴴ − A‖ and ‖Q T Zᴴ − I‖ must be at rounding level.
    let rec_a = &q * &s * z.adjoint();
    let rec_i = &q * &t * z.adjoint();
    let mut err: f64 = 0.0;
    for j in 0..n {
        for i in 0..n {
            let ai = if i == j { 1.0 } else { 0.0 };
            err = err.max((rec_a[(i, j)] - c64::new(a[(i, j)], 0.0)).norm() / frobenius(a).max(1.0));
            err = err.max((rec_i[(i, j)] - c64::new(ai, 0.0)).norm());
            if !(rec_a[(i, j)].re.is_finite() && rec_a[(i, j)].im.is_finite()) {
                err = f64::INFINITY;
            }
        }
    }
    if !le(err, RESIDUAL_FACTOR * (n as f64) * EPS) {
        return Err(LtiError::NoConvergence {
            algorithm: "QZ iteration (complex generalized Schur form of (A, I))".into(),
            detail: format!("reconstruction error {err:.3e}"),
        });
    }
    Ok(ComplexQz { s, t, q, z })
}

/// Solves `S Y Sᴴ − T Y Tᴴ + C = 0` for upper-triangular S, T by column-wise back substitution.
///
/// Column j (from the last): `(conj(Sⱼⱼ) S − conj(Tⱼⱼ) T) yⱼ = −cⱼ − S Σ_{l>j} y_l conj(Sⱼₗ) + T Σ_{l>j} y_l conj(Tⱼₗ)`,
/// an upper-triangular system whose diagonal `conj(Sⱼⱼ)Sᵢᵢ − conj(Tⱼⱼ)Tᵢᵢ` vanishes iff `λᵢ conj(λⱼ) = 1`.
fn triangular_stein(s: MatRef<'_, c64>, t: MatRef<'_, c64>, c: MatRef<'_, c64>) -> Result<Mat<c64>> {
    let n = s.nrows();
    let zero = c64::new(0.0, 0.0);
    let mut y = Mat::<c64>::zeros(n, n);
    let mut w = vec![zero; n];
    let mut v = vec![zero; n];
    let mut rhs = vec![zero; n];
    for j in (0..n).rev() {
        w.iter_mut().for_each(|x| *x = zero);
        v.iter_mut().for_each(|x| *x = zero);
        for l in j + 1..n {
            let (sjl, tjl) = (s[(j, l)].conj(), t[(j, l)].conj());
            for i in 0..n {
                let yil = y[(i, l)];
                w[i] += yil * sjl;
                v[i] += yil * tjl;
            }
        }
        for i in 0..n {
            let mut acc = -c[(i, j)];
            for k in i..n {
                acc -= s[(i, k)] * w[k];
                acc += t[(i, k)] * v[k];
            }
            rhs[i] = acc;
        }
        let (sjj, tjj) = (s[(j, j)].conj(), t[(j, j)].conj());
        for i in (0..n).rev() {
            let mut acc = rhs[i];
            for k in i + 1..n {
                acc -= (sjj * s[(i, k)] - tjj * t[(i, k)]) * y[(k, j)];
            }
            let d = sjj * s[(i, i)] - tjj * t[(i, i)];
            let scale = s[(i, i)].norm() * s[(j, j)].norm() + t[(i, i)].norm() * t[(j, j)].norm();
            if !gt(d.norm(), 10.0 * (n as f64) * EPS * scale) {
                let li = s[(i, i)] / t[(i, i)];
                let lj = s[(j, j)] / t[(j, j)];
                return Err(LtiError::Singular {
                    matrix: "A".into(),
                    rcond: if scale > 0.0 { d.norm() / scale } else { 0.0 },
                    context: format!(
                        "the Stein equation A X Aᵀ − X + Q = 0 has no unique solution: the eigenvalues \
                         λ = {:.6}{:+.6}i and μ = {:.6}{:+.6}i of A satisfy λ·μ̄ ≈ 1",
                        li.re, li.im, lj.re, lj.im
                    ),
                });
            }
            y[(i, j)] = acc / d;
        }
    }
    Ok(y)
}

fn is_symmetric(m: MatRef<'_, f64>) -> bool {
    let scale = frobenius(m);
    max_abs_diff(m, m.transpose()) <= 100.0 * EPS * scale.max(f64::MIN_POSITIVE)
}

/// Relative residual of `A X Aᵀ − X + Q`: `‖AXAᵀ − X + Q‖_F / (‖A‖_F²‖X‖_F + ‖X‖_F + ‖Q‖_F)`.
///
/// The normaliser is the size of the rounding errors a backward-stable method may commit in
/// forming `A X Aᵀ` (not ‖AXAᵀ‖, which can be much smaller when A is far from normal).
fn stein_residual(a: MatRef<'_, f64>, x: MatRef<'_, f64>, q: MatRef<'_, f64>) -> f64 {
    let axa = a * x * a.transpose();
    let r = &axa - x + q;
    let scale = frobenius(a).powi(2) * frobenius(x) + frobenius(x) + frobenius(q);
    if scale == 0.0 { 0.0 } else { frobenius(r.as_ref()) / scale }
}

fn check_square(name: &str, m: MatRef<'_, f64>) -> Result<usize> {
    let n = m.nrows();
    check_shape(name, m, n, n, "square")?;
    check_finite(name, m)?;
    Ok(n)
}

/// Solves the discrete Lyapunov (Stein) equation `A X Aᵀ − X + Q = 0` (python-control's
/// `dlyap(A, Q)` convention).
///
/// Bartels–Stewart on the complex generalized Schur form of `(A, I)` (module documentation).
/// A need not be stable: a unique solution exists iff `λᵢ(A)·λⱼ(A) ≠ 1` for all i, j. Q may be
/// non-symmetric; a symmetric Q gives a symmetric X (symmetrised on return). For a Schur-stable A
/// and `Q ⪰ 0`, `X = Σₖ Aᵏ Q (Aᵀ)ᵏ ⪰ 0`. Cost O(n³); no Kronecker product.
///
/// For the thesis' form `Aᵀ X A − X + Q = 0` (Appendix B.1, (3.3.23)) use [`dlyap_t`].
///
/// # Errors
/// [`LtiError::DimensionMismatch`] unless A and Q are n×n, [`LtiError::NonFinite`],
/// [`LtiError::Singular`] when `λᵢλⱼ ≈ 1` (no unique solution), [`LtiError::VerificationFailed`]
/// if the relative residual `‖AXAᵀ − X + Q‖_F / (‖A‖_F²‖X‖_F + ‖X‖_F + ‖Q‖_F)` exceeds
/// `10³·n·ε`.
///
/// # References
/// R. H. Bartels, G. W. Stewart, Comm. ACM 15(9), 1972; J. D. Gardiner et al., ACM TOMS 18(2), 1992.
///
/// # Example
/// ```
/// use odsmc_lti::{Mat, mateqn::dlyap};
/// let a = Mat::from_fn(2, 2, |i, j| [[0.5, 1.0], [0.0, -0.3]][i][j]);
/// let q = Mat::<f64>::identity(2, 2);
/// let x = dlyap(a.as_ref(), q.as_ref()).unwrap();
/// let r = &a * &x * a.transpose() - &x + &q;
/// assert!(odsmc_lti::linalg::max_abs(r.as_ref()) < 1e-13);
/// ```
pub fn dlyap(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<Mat<f64>> {
    let n = check_square("A", a)?;
    check_shape("Q", q, n, n, "n×n, as A")?;
    check_finite("Q", q)?;
    if n == 0 {
        return Ok(Mat::zeros(0, 0));
    }
    let qz = qz_with_identity(a)?;
    // S Y Sᴴ − T Y Tᴴ + Qᴴ Q̂ Q = 0 with Y = Zᴴ X Z.
    let ct = qz.q.adjoint() * to_complex(q) * &qz.q;
    let y = triangular_stein(qz.s.as_ref(), qz.t.as_ref(), ct.as_ref())?;
    let xc = &qz.z * &y * qz.z.adjoint();
    // For real data X is real; the imaginary part of the computed xc is rounding noise whose size
    // reflects the conditioning of the equation (a forward error), so it is dropped and only the
    // residual of the real part is checked.
    let mut x = Mat::from_fn(n, n, |i, j| xc[(i, j)].re);
    if is_symmetric(q) {
        x = sym_part(x.as_ref());
    }
    let res = stein_residual(a, x.as_ref(), q);
    let tol = RESIDUAL_FACTOR * (n as f64) * EPS;
    if !le(res, tol) {
        return Err(LtiError::VerificationFailed {
            what: "Stein equation A X Aᵀ − X + Q = 0".into(),
            detail: format!(
                "relative residual {res:.3e} exceeds {tol:.3e}; the equation is nearly singular (λᵢλⱼ ≈ 1)"
            ),
        });
    }
    Ok(x)
}

/// Solves the transposed Stein equation `Aᵀ X A − X + Q = 0`, the form used in the thesis
/// (Appendix B.1: `GᵀPG − P = −Q` certifies stability of G; (3.3.23)).
///
/// Equal to [`dlyap`]`(Aᵀ, Q)`; same conditions, errors and residual check.
///
/// # Example
/// ```
/// use odsmc_lti::{Mat, mateqn::dlyap_t};
/// let g = Mat::from_fn(2, 2, |i, j| [[0.9, 0.2], [0.0, 0.5]][i][j]);
/// let p = dlyap_t(g.as_ref(), Mat::<f64>::identity(2, 2).as_ref()).unwrap();
/// let r = g.transpose() * &p * &g - &p + Mat::<f64>::identity(2, 2);
/// assert!(odsmc_lti::linalg::max_abs(r.as_ref()) < 1e-13);
/// ```
pub fn dlyap_t(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<Mat<f64>> {
    let at = a.transpose().to_owned();
    dlyap(at.as_ref(), q).map_err(|e| match e {
        LtiError::VerificationFailed { detail, .. } => {
            LtiError::VerificationFailed { what: "Stein equation Aᵀ X A − X + Q = 0".into(), detail }
        }
        LtiError::Singular { matrix, rcond, context } => {
            LtiError::Singular { matrix, rcond, context: context.replace("A X Aᵀ", "Aᵀ X A") }
        }
        other => other,
    })
}

/// Solution of a discrete algebraic Riccati equation.
#[derive(Debug, Clone)]
pub struct Dare {
    /// The stabilising solution X (symmetric).
    pub x: Mat<f64>,
    /// The optimal gain `K = (R + BᵀXB)⁻¹(BᵀXA + Sᵀ)` (m×n); the control is `u = −K x`.
    pub k: Mat<f64>,
    /// Eigenvalues of the closed loop `A − BK` (all inside the unit circle), sorted as
    /// [`crate::linalg::sort_complex`].
    pub poles: Vec<c64>,
    /// Relative residual of the equation at X: ‖residual‖_F over
    /// `‖A‖_F²‖X‖_F + ‖X‖_F + ‖(AᵀXB + S)K‖_F + ‖Q‖_F`.
    pub residual: f64,
    /// Number of doubling steps.
    pub iterations: usize,
}

/// Maximum number of doubling steps. Each step doubles the horizon: 60 steps cover 2⁶⁰ steps of
/// the Riccati difference equation, so the limit is reached only when the closed loop has a pole
/// on the unit circle (no stabilising solution).
const SDA_MAX_ITER: usize = 60;

fn riccati_terms(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    s: MatRef<'_, f64>,
    x: MatRef<'_, f64>,
) -> Result<(Mat<f64>, f64)> {
    // K = (R + BᵀXB)⁻¹(BᵀXA + Sᵀ); residual AᵀXA − X − (AᵀXB + S)K + Q.
    let rbxb = r + b.transpose() * x * b;
    let bxa_s = b.transpose() * x * a + s.transpose();
    let k = solve("R + BᵀXB", rbxb.as_ref(), bxa_s.as_ref(), "the Riccati gain needs R + BᵀXB invertible")?;
    let axa = a.transpose() * x * a;
    let corr = bxa_s.transpose() * &k;
    let res = &axa - x - &corr + q;
    // Normalised as in the Stein residual: ‖A‖_F²‖X‖_F bounds the rounding in forming AᵀXA.
    let scale = frobenius(a).powi(2) * frobenius(x) + frobenius(x) + frobenius(corr.as_ref()) + frobenius(q);
    let rel = if scale == 0.0 { 0.0 } else { frobenius(res.as_ref()) / scale };
    Ok((k, rel))
}

/// Solves the discrete algebraic Riccati equation `AᵀXA − X − AᵀXB(R + BᵀXB)⁻¹BᵀXA + Q = 0` for
/// its stabilising solution (python-control's `dare(A, B, Q, R)`), R ≻ 0.
///
/// Equal to [`dare_cross`] with S = 0; see there for the algorithm and the errors. For the
/// cheap-control case R = 0 of (4.2.7) use [`dare_cheap`].
///
/// # Example
/// ```
/// use odsmc_lti::{Mat, mateqn::dare};
/// // Scalar case: x = a²x − a²x²b²/(r + b²x) + q with a = 2, b = 1, q = 1, r = 1.
/// let m = |v: f64| Mat::from_fn(1, 1, |_, _| v);
/// let s = dare(m(2.0).as_ref(), m(1.0).as_ref(), m(1.0).as_ref(), m(1.0).as_ref()).unwrap();
/// // x² − 4x − 1 = 0 → x = 2 + √5.
/// assert!((s.x[(0, 0)] - (2.0 + 5f64.sqrt())).abs() < 1e-12);
/// ```
pub fn dare(a: MatRef<'_, f64>, b: MatRef<'_, f64>, q: MatRef<'_, f64>, r: MatRef<'_, f64>) -> Result<Dare> {
    let s = Mat::<f64>::zeros(a.nrows(), b.ncols());
    dare_cross(a, b, q, r, s.as_ref())
}

/// Solves the discrete algebraic Riccati equation with cross term
/// `AᵀXA − X − (AᵀXB + S)(R + BᵀXB)⁻¹(BᵀXA + Sᵀ) + Q = 0` for its stabilising solution
/// (closed loop `A − BK`, `K = (R + BᵀXB)⁻¹(BᵀXA + Sᵀ)`, Schur stable). This is the LQ problem
/// `min Σ xᵀQx + 2xᵀSu + uᵀRu` for `x(k+1) = Ax + Bu`.
///
/// Algorithm: structure-preserving doubling (module documentation) started from
/// `A₀ = A − BR⁻¹Sᵀ`, `G₀ = BR⁻¹Bᵀ`, `H₀ = Q − SR⁻¹Sᵀ`, stopped when the relative change of Hₖ is
/// below `n·ε`, followed by one Newton step (a [`dlyap_t`] solve) that is kept when it lowers the
/// residual.
///
/// Requirements: Q and R symmetric, R ≻ 0, and the stabilising solution must exist — e.g.
/// (A, B) stabilisable and `[[Q, S], [Sᵀ, R]] ⪰ 0` with no unobservable mode of
/// `(A − BR⁻¹Sᵀ, Q − SR⁻¹Sᵀ)` on the unit circle.
///
/// # Errors
/// [`LtiError::DimensionMismatch`], [`LtiError::NonFinite`]; [`LtiError::InvalidArgument`] if Q
/// or R is not symmetric or R is not positive definite; [`LtiError::NoConvergence`] if the
/// doubling iteration does not converge (a closed-loop pole on the unit circle);
/// [`LtiError::VerificationFailed`] if the relative residual exceeds `10³·n·ε` or the closed loop
/// is not Schur stable.
///
/// # References
/// E. K.-W. Chu, H.-Y. Fan, W.-W. Lin, C.-S. Wang, Int. J. Control 77(8), 2004; W.-W. Lin,
/// S.-F. Xu, SIAM J. Matrix Anal. Appl. 28(1), 2006; G. A. Hewer, IEEE TAC 16(4), 1971.
pub fn dare_cross(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    s: MatRef<'_, f64>,
) -> Result<Dare> {
    let n = check_square("A", a)?;
    if b.nrows() != n {
        return Err(LtiError::DimensionMismatch {
            matrix: "B".into(),
            expected: format!("{n} rows (n, as A)"),
            found: format!("{}×{}", b.nrows(), b.ncols()),
        });
    }
    let m = b.ncols();
    check_finite("B", b)?;
    check_shape("Q", q, n, n, "n×n")?;
    check_finite("Q", q)?;
    check_shape("R", r, m, m, "m×m")?;
    check_finite("R", r)?;
    check_shape("S", s, n, m, "n×m")?;
    check_finite("S", s)?;
    if !is_symmetric(q) {
        return Err(LtiError::InvalidArgument { name: "Q".into(), reason: "must be symmetric".into() });
    }
    if !is_symmetric(r) {
        return Err(LtiError::InvalidArgument { name: "R".into(), reason: "must be symmetric".into() });
    }
    if m > 0 {
        let rmin = min_eig_sym(r)?;
        let rmax = max_eig_sym(r)?;
        if !gt(rmin, (m as f64) * EPS * rmax.abs()) || !gt(rmin, 0.0) {
            return Err(LtiError::InvalidArgument {
                name: "R".into(),
                reason: format!(
                    "must be positive definite (λ_min(R) = {rmin:.3e}); for the cheap-control case R = 0 \
                     of (4.2.7) use dare_cheap"
                ),
            });
        }
    }
    if n == 0 {
        return Ok(Dare { x: Mat::zeros(0, 0), k: Mat::zeros(m, 0), poles: Vec::new(), residual: 0.0, iterations: 0 });
    }
    let rinv_bt = solve("R", r, b.transpose(), "R must be invertible")?;
    let rinv_st = solve("R", r, s.transpose(), "R must be invertible")?;
    let mut ak = a - b * &rinv_st;
    let mut gk = sym_part((b * &rinv_bt).as_ref());
    let mut hk = sym_part((q - s * &rinv_st).as_ref());
    let eye = Mat::<f64>::identity(n, n);
    let mut iterations = 0;
    let mut converged = false;
    for it in 1..=SDA_MAX_ITER {
        iterations = it;
        let w = &eye + &gk * &hk;
        let lu = w.partial_piv_lu();
        let v1 = lu.solve(&ak);
        let v2 = lu.solve(&gk);
        let a_next = &ak * &v1;
        let g_next = sym_part((&gk + &ak * &v2 * ak.transpose()).as_ref());
        let h_next = sym_part((&hk + ak.transpose() * &hk * &v1).as_ref());
        let change = frobenius((&h_next - &hk).as_ref());
        let size = frobenius(h_next.as_ref());
        let finite =
            frobenius(a_next.as_ref()).is_finite() && size.is_finite() && frobenius(g_next.as_ref()).is_finite();
        if !finite {
            return Err(LtiError::NoConvergence {
                algorithm: "structure-preserving doubling for the DARE".into(),
                detail: format!("non-finite iterate at step {it}: no stabilising solution"),
            });
        }
        ak = a_next;
        gk = g_next;
        hk = h_next;
        if change <= (n as f64) * EPS * size || size == 0.0 && change == 0.0 {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(LtiError::NoConvergence {
            algorithm: "structure-preserving doubling for the DARE".into(),
            detail: format!(
                "no convergence in {SDA_MAX_ITER} doubling steps: the Hamiltonian pencil has eigenvalues on the \
                 unit circle, so no stabilising solution exists (check that (A, B) is stabilisable and (Q, A) has \
                 no unobservable mode on the unit circle)"
            ),
        });
    }
    let mut x = hk;
    let (mut k, mut res) = riccati_terms(a, b, q, r, s, x.as_ref())?;
    // One Newton (Kleinman–Hewer) step: (A − BK)ᵀ X⁺ (A − BK) − X⁺ + Q − SK − KᵀSᵀ + KᵀRK = 0.
    let acl = a - b * &k;
    let qn = sym_part((q - s * &k - k.transpose() * s.transpose() + k.transpose() * r * &k).as_ref());
    if let Ok(xn) = dlyap_t(acl.as_ref(), qn.as_ref()) {
        if let Ok((kn, resn)) = riccati_terms(a, b, q, r, s, xn.as_ref()) {
            if resn < res {
                x = xn;
                k = kn;
                res = resn;
            }
        }
    }
    let acl = a - b * &k;
    let poles = eigenvalues(acl.as_ref())?;
    let rho = poles.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let tol = RESIDUAL_FACTOR * (n as f64) * EPS;
    if !le(res, tol) {
        return Err(LtiError::VerificationFailed {
            what: "discrete algebraic Riccati equation".into(),
            detail: format!("relative residual {res:.3e} exceeds {tol:.3e}"),
        });
    }
    if !gt(1.0, rho) {
        return Err(LtiError::VerificationFailed {
            what: "discrete algebraic Riccati equation".into(),
            detail: format!(
                "the solution is not stabilising: spectral radius of A − BK is {rho:.6} ≥ 1 (no stabilising \
                 solution exists)"
            ),
        });
    }
    Ok(Dare { x, k, poles, residual: res, iterations })
}

/// Solution of the cheap-control (R = 0) min-max Riccati equation (4.2.7) of the thesis.
#[derive(Debug, Clone)]
pub struct CheapDare {
    /// The stabilising solution P ≻ 0 of `P = Q + GᵀPG − GᵀPH(HᵀPH)⁻¹HᵀPG` ((4.2.7), (2.3.20)).
    pub p: Mat<f64>,
    /// The min-max state feedback gain `K = (HᵀPH)⁻¹HᵀPG` of (2.3.19): `u = −K x`.
    pub k: Mat<f64>,
    /// The closed loop `G_c = G − H(HᵀPH)⁻¹HᵀPG` of (2.3.22).
    pub gc: Mat<f64>,
    /// Eigenvalues of `G_c`: m of them at 0 (ideal sliding on `S = HᵀP`), the others those of the
    /// reduced-order sliding motion.
    pub poles: Vec<c64>,
    /// The robustness measure `η = λ_min(Q)/λ_max(HᵀPH)` of (3.3.26) (§4.4.2 reports η).
    pub eta: f64,
    /// `μ = 1/η = λ_max(HᵀPH)/λ_min(Q)`, the quantity the LMI designs minimise (errata item 10).
    pub mu: f64,
    /// The allowable matched-uncertainty gain `ρ₁ = √η = 1/√μ` (‖ξ‖ < ρ₁‖x‖ keeps the loop stable).
    pub rho1: f64,
    /// Relative residual of (4.2.7) at P.
    pub residual: f64,
}

/// Solves the cheap-control (R = 0) discrete Riccati equation of the state-feedback min-max
/// problem, (4.2.7) / (2.3.20) read as an equation for P with Q given:
/// `P = Q + GᵀPG − GᵀPH(HᵀPH)⁻¹HᵀPG`, Q ≻ 0, H of full column rank m, and returns P with the
/// bound `η = λ_min(Q)/λ_max(HᵀPH)` of (3.3.26) (§4.4.2 uses Q = I).
///
/// **Method (exact reduction).** Let `T = [T₁ T₂]` be orthogonal with `T₁ᵀH = 0` (from a QR
/// factorisation of H), and write `Ḡ = TᵀGT`, `Q̄ = TᵀQT`, `P̄ = TᵀPT`, `H̄ = TᵀH = [0; H₂]`. Then
/// `P̄ − P̄H̄(H̄ᵀP̄H̄)⁻¹H̄ᵀP̄ = blkdiag(S, 0)` with `S = P̄₁₁ − P̄₁₂P̄₂₂⁻¹P̄₂₁`, so (4.2.7) reads
/// `P̄ = Q̄ + [Ḡ₁₁ Ḡ₁₂]ᵀ S [Ḡ₁₁ Ḡ₁₂]`; substituting into the definition of S gives the regular
/// order-(n − m) Riccati equation solved by [`dare_cross`] with `A = Ḡ₁₁`, `B = Ḡ₁₂`, `Q = Q̄₁₁`,
/// `R = Q̄₂₂ ≻ 0`, cross term `Q̄₁₂`. The closed loop `G_c` has m eigenvalues at 0 and the others
/// equal to those of the reduced closed loop, so P is stabilising iff S is.
///
/// # Errors
/// [`LtiError::DimensionMismatch`], [`LtiError::NonFinite`]; [`LtiError::InvalidArgument`] if H
/// does not have full column rank or Q is not symmetric positive definite; the errors of
/// [`dare_cross`] for the reduced equation (e.g. (G, H) not stabilisable);
/// [`LtiError::VerificationFailed`] if the residual of (4.2.7) exceeds `10³·n·ε` or `G_c` is not
/// Schur stable.
///
/// # Example
/// ```
/// use odsmc_lti::{Mat, mateqn::dare_cheap};
/// // §4.4.2 (Sharav-Schapiro et al. 1999): P = diag(1, 2) and η = 0.5.
/// let g = Mat::from_fn(2, 2, |i, j| [[0.0, 1.0], [0.24, 0.2]][i][j]);
/// let h = Mat::from_fn(2, 1, |i, _| [0.0, 1.0][i]);
/// let s = dare_cheap(g.as_ref(), h.as_ref(), Mat::<f64>::identity(2, 2).as_ref()).unwrap();
/// assert!((s.p[(1, 1)] - 2.0).abs() < 1e-12 && (s.eta - 0.5).abs() < 1e-12);
/// ```
pub fn dare_cheap(g: MatRef<'_, f64>, h: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<CheapDare> {
    let n = check_square("G", g)?;
    if h.nrows() != n {
        return Err(LtiError::DimensionMismatch {
            matrix: "H".into(),
            expected: format!("{n} rows (n, as G)"),
            found: format!("{}×{}", h.nrows(), h.ncols()),
        });
    }
    let m = h.ncols();
    check_finite("H", h)?;
    check_shape("Q", q, n, n, "n×n")?;
    check_finite("Q", q)?;
    if m == 0 || rank(h, None)? < m {
        return Err(LtiError::InvalidArgument {
            name: "H".into(),
            reason: format!("must have full column rank m = {m} ≥ 1 (§2.3.3 assumes H full rank)"),
        });
    }
    if !is_symmetric(q) {
        return Err(LtiError::InvalidArgument { name: "Q".into(), reason: "must be symmetric".into() });
    }
    let qmin = min_eig_sym(q)?;
    let qmax = max_eig_sym(q)?;
    if !gt(qmin, (n as f64) * EPS * qmax.abs()) || !gt(qmin, 0.0) {
        return Err(LtiError::InvalidArgument {
            name: "Q".into(),
            reason: format!("must be positive definite (λ_min(Q) = {qmin:.3e}) for (4.2.7) with R = 0"),
        });
    }
    // T = [T₁ T₂]: T₂ spans range(H), T₁ its orthogonal complement (left singular vectors of H).
    let (u, _, _) = svd_full(h)?;
    let nr = n - m;
    let t = Mat::from_fn(n, n, |i, j| if j < nr { u[(i, m + j)] } else { u[(i, j - nr)] });
    let gb = t.transpose() * g * &t;
    let qb = sym_part((t.transpose() * q * &t).as_ref());
    let g11 = gb.as_ref().submatrix(0, 0, nr, nr);
    let g12 = gb.as_ref().submatrix(0, nr, nr, m);
    let q11 = qb.as_ref().submatrix(0, 0, nr, nr);
    let q12 = qb.as_ref().submatrix(0, nr, nr, m);
    let q22 = qb.as_ref().submatrix(nr, nr, m, m);
    let red = dare_cross(g11, g12, q11, q22, q12).map_err(|e| match e {
        LtiError::VerificationFailed { detail, .. } => LtiError::VerificationFailed {
            what: "reduced Riccati equation of the cheap-control problem (4.2.7)".into(),
            detail,
        },
        other => other,
    })?;
    let gtop = gb.as_ref().submatrix(0, 0, nr, n);
    let pb = &qb + gtop.transpose() * &red.x * gtop;
    let p = sym_part((&t * &pb * t.transpose()).as_ref());
    let hph = sym_part((h.transpose() * &p * h).as_ref());
    let hpg = h.transpose() * &p * g;
    let k = solve("HᵀPH", hph.as_ref(), hpg.as_ref(), "(2.3.19) needs HᵀPH invertible")?;
    let gc = g - h * &k;
    let poles = eigenvalues(gc.as_ref())?;
    let gpg = g.transpose() * &p * g;
    let corr = hpg.transpose() * &k;
    let res_m = &p - q - &gpg + &corr;
    let scale =
        frobenius(p.as_ref()) + frobenius(q) + frobenius(g).powi(2) * frobenius(p.as_ref()) + frobenius(corr.as_ref());
    let residual = frobenius(res_m.as_ref()) / scale;
    let tol = RESIDUAL_FACTOR * (n as f64) * EPS;
    if !le(residual, tol) {
        return Err(LtiError::VerificationFailed {
            what: "cheap-control Riccati equation (4.2.7)".into(),
            detail: format!("relative residual {residual:.3e} exceeds {tol:.3e}"),
        });
    }
    let rho = poles.iter().map(|z| z.norm()).fold(0.0, f64::max);
    if !gt(1.0, rho) {
        return Err(LtiError::VerificationFailed {
            what: "cheap-control Riccati equation (4.2.7)".into(),
            detail: format!("G − H(HᵀPH)⁻¹HᵀPG has spectral radius {rho:.6} ≥ 1"),
        });
    }
    let eta = qmin / max_eig_sym(hph.as_ref())?;
    Ok(CheapDare { p, k, gc, poles, eta, mu: 1.0 / eta, rho1: eta.sqrt(), residual })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::max_abs;

    fn m(rows: &[&[f64]]) -> Mat<f64> {
        Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
    }

    #[test]
    fn scalar_stein_equation() {
        // a²x − x + q = 0 → x = q/(1 − a²); a = 2 (unstable) is allowed: x = −1/3.
        for (a, q) in [(0.5, 1.0), (2.0, 1.0), (-0.9, 3.0)] {
            let x = dlyap(m(&[&[a]]).as_ref(), m(&[&[q]]).as_ref()).unwrap();
            // One division: a couple of ulps of x.
            assert!((x[(0, 0)] - q / (1.0 - a * a)).abs() < 1e-14 * (q / (1.0 - a * a)).abs().max(1.0));
        }
    }

    #[test]
    fn stein_with_unit_product_is_singular() {
        // eigenvalues 2 and 0.5: λ₁λ₂ = 1, no unique solution.
        let a = m(&[&[2.0, 1.0], &[0.0, 0.5]]);
        let e = dlyap(a.as_ref(), Mat::<f64>::identity(2, 2).as_ref()).unwrap_err();
        assert!(matches!(e, LtiError::Singular { .. }), "{e}");
        assert!(e.to_string().contains("λ·μ̄ ≈ 1"), "{e}");
    }

    #[test]
    fn transposed_form() {
        let a = m(&[&[0.9, 0.3, 0.0], &[-0.2, 0.7, 0.1], &[0.0, 0.4, -0.5]]);
        let q = m(&[&[2.0, 0.5, 0.0], &[0.5, 1.0, 0.0], &[0.0, 0.0, 1.0]]);
        let x = dlyap_t(a.as_ref(), q.as_ref()).unwrap();
        let r = a.transpose() * &x * &a - &x + &q;
        // Entries of X are O(10); residual at rounding level.
        assert!(max_abs(r.as_ref()) < 1e-13);
        assert!(max_abs_diff(x.as_ref(), x.transpose()) == 0.0);
    }

    #[test]
    fn scalar_dare_with_cross_term() {
        // n = m = 1: x = a²x + q − (axb + s)²/(r + b²x). a = 1.2, b = 0.5, q = 2, r = 1, s = 0.3.
        let (a, b, q, r, s) = (1.2, 0.5, 2.0, 1.0, 0.3);
        let sol = dare_cross(
            m(&[&[a]]).as_ref(),
            m(&[&[b]]).as_ref(),
            m(&[&[q]]).as_ref(),
            m(&[&[r]]).as_ref(),
            m(&[&[s]]).as_ref(),
        )
        .unwrap();
        // Checked by the scalar residual and the stabilising property (no closed form needed).
        let x = sol.x[(0, 0)];
        let res = a * a * x - x - (a * x * b + s).powi(2) / (r + b * b * x) + q;
        assert!(res.abs() < 1e-13 * x.abs().max(1.0));
        let k = (b * x * a + s) / (r + b * b * x);
        assert!((a - b * k).abs() < 1.0);
        assert!((sol.k[(0, 0)] - k).abs() < 1e-13);
    }

    #[test]
    fn dare_rejects_singular_r() {
        let e = dare(m(&[&[0.5]]).as_ref(), m(&[&[1.0]]).as_ref(), m(&[&[1.0]]).as_ref(), m(&[&[0.0]]).as_ref())
            .unwrap_err();
        assert!(e.to_string().contains("dare_cheap"), "{e}");
    }

    #[test]
    fn dare_detects_missing_stabilising_solution() {
        // (A, B) = (2, 0) is not stabilisable.
        let e = dare(m(&[&[2.0]]).as_ref(), m(&[&[0.0]]).as_ref(), m(&[&[1.0]]).as_ref(), m(&[&[1.0]]).as_ref())
            .unwrap_err();
        assert!(matches!(e, LtiError::NoConvergence { .. } | LtiError::VerificationFailed { .. }), "{e}");
    }

    #[test]
    fn cheap_control_with_square_h_is_deadbeat() {
        // m = n: P = Q and G_c = 0.
        let g = m(&[&[0.5, 1.0], &[-1.0, 2.0]]);
        let h = m(&[&[1.0, 0.2], &[0.0, 1.0]]);
        let q = m(&[&[2.0, 0.1], &[0.1, 1.0]]);
        let s = dare_cheap(g.as_ref(), h.as_ref(), q.as_ref()).unwrap();
        assert!(max_abs_diff(s.p.as_ref(), q.as_ref()) < 1e-14);
        assert!(max_abs(s.gc.as_ref()) < 1e-13);
    }
}
