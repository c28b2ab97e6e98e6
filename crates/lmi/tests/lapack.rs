//! The BLAS/LAPACK replacement against direct faer computations on seeded random inputs.
//!
//! Every routine is called through its Fortran-ABI symbol exactly as Clarabel calls it (all
//! arguments by pointer, column-major with leading dimensions), for several sizes (including 0
//! and 1), every supported flag combination, and leading dimensions larger than the row count.
//! The padding rows are filled with a sentinel and checked to be untouched. The triangle a
//! routine must not reference is filled with NaN or a sentinel.
//!
//! Tolerances: products and factorisations are compared entrywise with
//! `TOL = 1e-12 · (1 + inner dimension) · (scale of the data)`, i.e. a few hundred ulps of
//! accumulated rounding. Eigen/singular values are compared to faer's to `1e-12 · ‖A‖`.
//! Vectors (unique only up to sign) are checked through residuals and orthonormality to the same
//! tolerance.
#![allow(non_snake_case)]
#![allow(clippy::needless_range_loop)]

use core::ffi::{c_char, c_int};
use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef, Side};
use odsmc_lmi::lapack::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const SENTINEL: f64 = 12345.678;

fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

fn random_mat(r: &mut ChaCha8Rng, m: usize, n: usize) -> Mat<f64> {
    Mat::from_fn(m, n, |_, _| r.random_range(-1.0..1.0))
}

fn random_sym(r: &mut ChaCha8Rng, n: usize) -> Mat<f64> {
    let a = random_mat(r, n, n);
    Mat::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]))
}

fn random_spd(r: &mut ChaCha8Rng, n: usize) -> Mat<f64> {
    let m = random_mat(r, n, n);
    let mut a = m.transpose() * &m;
    for i in 0..n {
        a[(i, i)] += n as f64 * 0.1 + 0.5;
    }
    a
}

/// A Fortran array: column-major storage with leading dimension `ld ≥ rows`, padding rows (and
/// anything not written) filled with `fill`.
struct Fortran {
    data: Vec<f64>,
    rows: usize,
    cols: usize,
    ld: usize,
}

impl Fortran {
    fn new(m: MatRef<'_, f64>, pad: usize, fill: f64) -> Self {
        let (rows, cols) = (m.nrows(), m.ncols());
        let ld = (rows + pad).max(1);
        let mut data = vec![fill; ld * cols.max(1)];
        for j in 0..cols {
            for i in 0..rows {
                data[i + j * ld] = m[(i, j)];
            }
        }
        Fortran { data, rows, cols, ld }
    }
    fn empty(rows: usize, cols: usize, pad: usize, fill: f64) -> Self {
        Self::new(Mat::<f64>::from_fn(rows, cols, |_, _| fill).as_ref(), pad, fill)
    }
    fn mat(&self) -> Mat<f64> {
        Mat::from_fn(self.rows, self.cols, |i, j| self.data[i + j * self.ld])
    }
    fn get(&self, i: usize, j: usize) -> f64 {
        self.data[i + j * self.ld]
    }
    fn ld(&self) -> c_int {
        self.ld as c_int
    }
    fn ptr(&mut self) -> *mut f64 {
        self.data.as_mut_ptr()
    }
    /// The padding rows still hold the sentinel.
    fn padding_untouched(&self) -> bool {
        (0..self.cols).all(|j| (self.rows..self.ld).all(|i| self.data[i + j * self.ld] == SENTINEL))
    }
}

fn max_abs(m: MatRef<'_, f64>) -> f64 {
    let mut v = 0.0f64;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            v = v.max(m[(i, j)].abs());
        }
    }
    v
}

fn max_diff(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> f64 {
    assert_eq!((a.nrows(), a.ncols()), (b.nrows(), b.ncols()));
    max_abs((a.to_owned() - b.to_owned()).as_ref())
}

fn ch(c: u8) -> c_char {
    c as c_char
}

fn op(m: &Mat<f64>, t: u8) -> Mat<f64> {
    if t == b'N' { m.clone() } else { m.transpose().to_owned() }
}

// ---------------------------------------------------------------------------------------------
// dgemm
// ---------------------------------------------------------------------------------------------

#[allow(clippy::too_many_arguments)]
fn call_dgemm(
    ta: u8,
    tb: u8,
    m: usize,
    n: usize,
    k: usize,
    alpha: f64,
    a: &mut Fortran,
    b: &mut Fortran,
    beta: f64,
    c: &mut Fortran,
) {
    let (m, n, k) = (m as c_int, n as c_int, k as c_int);
    let (lda, ldb, ldc) = (a.ld(), b.ld(), c.ld());
    unsafe {
        dgemm_(&ch(ta), &ch(tb), &m, &n, &k, &alpha, a.ptr(), &lda, b.ptr(), &ldb, &beta, c.ptr(), &ldc);
    }
}

#[test]
fn dgemm_matches_faer_for_all_transposes_sizes_and_scalars() {
    let mut r = rng(1);
    let sizes = [
        (0, 0, 0),
        (1, 1, 1),
        (0, 3, 2),
        (3, 0, 2),
        (3, 2, 0),
        (2, 3, 1),
        (4, 5, 3),
        (7, 3, 6),
        (17, 13, 11),
        (40, 33, 29),
    ];
    let mut cases = 0;
    for &(m, n, k) in &sizes {
        for ta in [b'N', b'T', b'C'] {
            for tb in [b'N', b'T', b'c'] {
                for &(alpha, beta) in &[(1.0, 0.0), (1.0, 1.0), (-0.7, 0.3), (0.0, 0.5), (2.5, 0.0), (0.0, 1.0)] {
                    for pad in [0, 3] {
                        let tbu = tb.to_ascii_uppercase();
                        let A = if ta == b'N' { random_mat(&mut r, m, k) } else { random_mat(&mut r, k, m) };
                        let B = if tbu == b'N' { random_mat(&mut r, k, n) } else { random_mat(&mut r, n, k) };
                        let C0 = random_mat(&mut r, m, n);
                        let mut a = Fortran::new(A.as_ref(), pad, SENTINEL);
                        let mut b = Fortran::new(B.as_ref(), pad, SENTINEL);
                        // β = 0: C must not be read, so start from NaN.
                        let mut c = if beta == 0.0 {
                            let mut c = Fortran::new(C0.as_ref(), pad, SENTINEL);
                            for j in 0..n {
                                for i in 0..m {
                                    c.data[i + j * c.ld] = f64::NAN;
                                }
                            }
                            c
                        } else {
                            Fortran::new(C0.as_ref(), pad, SENTINEL)
                        };
                        call_dgemm(ta, tb, m, n, k, alpha, &mut a, &mut b, beta, &mut c);
                        let mut expected = op(&A, ta) * op(&B, tbu) * alpha;
                        if beta != 0.0 {
                            expected += &C0 * beta;
                        }
                        let tol = 1e-12 * (1.0 + k as f64) * (1.0 + alpha.abs() + beta.abs());
                        let got = c.mat();
                        assert!(
                            max_diff(got.as_ref(), expected.as_ref()) <= tol,
                            "dgemm {}{} {m}x{n}x{k} α={alpha} β={beta} pad={pad}: error {:e}",
                            ta as char,
                            tb as char,
                            max_diff(got.as_ref(), expected.as_ref())
                        );
                        assert!(c.padding_untouched() && a.padding_untouched() && b.padding_untouched());
                        assert_eq!(a.mat(), A);
                        assert_eq!(b.mat(), B);
                        cases += 1;
                    }
                }
            }
        }
    }
    assert!(cases > 1000);
    assert_eq!(take_last_blas_error(), None);
}

#[test]
fn dgemm_argument_errors_are_reported_like_xerbla_and_leave_c_alone() {
    let mut r = rng(2);
    let A = random_mat(&mut r, 3, 3);
    let mut a = Fortran::new(A.as_ref(), 0, SENTINEL);
    let mut b = Fortran::new(A.as_ref(), 0, SENTINEL);
    let mut c = Fortran::new(A.as_ref(), 0, SENTINEL);
    let _ = take_last_blas_error();
    call_dgemm(b'X', b'N', 3, 3, 3, 1.0, &mut a, &mut b, 0.0, &mut c);
    assert_eq!(take_last_blas_error(), Some(BlasArgError { routine: "DGEMM", arg: 1 }));
    assert_eq!(c.mat(), A);
    // lda = 2 < m = 3 (A is 3×3 here, so the leading dimension is illegal)
    let (m, lda_bad) = (3 as c_int, 2 as c_int);
    let (ldb, ldc) = (3 as c_int, 3 as c_int);
    unsafe {
        dgemm_(&ch(b'N'), &ch(b'N'), &m, &m, &m, &1.0, a.ptr(), &lda_bad, b.ptr(), &ldb, &0.0, c.ptr(), &ldc);
    }
    assert_eq!(take_last_blas_error(), Some(BlasArgError { routine: "DGEMM", arg: 8 }));
    assert_eq!(c.mat(), A);
    // a negative dimension
    let neg = -1 as c_int;
    unsafe {
        dgemm_(&ch(b'N'), &ch(b'N'), &m, &neg, &m, &1.0, a.ptr(), &m, b.ptr(), &ldb, &0.0, c.ptr(), &ldc);
    }
    assert_eq!(take_last_blas_error(), Some(BlasArgError { routine: "DGEMM", arg: 4 }));
    assert_eq!(take_last_blas_error(), None);
}

// ---------------------------------------------------------------------------------------------
// dsyrk / dsyr2k
// ---------------------------------------------------------------------------------------------

/// The triangle of `got` selected by `upper` equals that of `expected`, and the other strict
/// triangle still holds `fill`.
fn check_triangle(got: &Fortran, expected: &Mat<f64>, upper: bool, tol: f64, what: &str) {
    let n = expected.nrows();
    for j in 0..n {
        for i in 0..n {
            let in_tri = if upper { i <= j } else { i >= j };
            if in_tri {
                let e = (got.get(i, j) - expected[(i, j)]).abs();
                assert!(e <= tol, "{what}: ({i},{j}) error {e:e} > {tol:e}");
            } else {
                assert_eq!(got.get(i, j), SENTINEL, "{what}: ({i},{j}) in the other triangle was written");
            }
        }
    }
    assert!(got.padding_untouched(), "{what}: padding written");
}

/// `C0` symmetric on the referenced triangle, sentinel on the other one.
fn triangle_only(c0: &Mat<f64>, upper: bool, pad: usize) -> Fortran {
    let n = c0.nrows();
    let mut f = Fortran::new(c0.as_ref(), pad, SENTINEL);
    for j in 0..n {
        for i in 0..n {
            if (upper && i > j) || (!upper && i < j) {
                f.data[i + j * f.ld] = SENTINEL;
            }
        }
    }
    f
}

#[test]
fn dsyrk_matches_faer_on_the_selected_triangle_only() {
    let mut r = rng(3);
    for n in [0usize, 1, 2, 5, 12, 37] {
        for k in [0usize, 1, 3, 8, 20] {
            for uplo in [b'U', b'L', b'u'] {
                for trans in [b'N', b'T', b'C'] {
                    for &(alpha, beta) in &[(1.0, 0.0), (1.0, 1.0), (-0.4, 2.0), (0.0, 0.3), (0.0, 1.0)] {
                        for pad in [0, 2] {
                            let upper = uplo.eq_ignore_ascii_case(&b'U');
                            let A = if trans == b'N' { random_mat(&mut r, n, k) } else { random_mat(&mut r, k, n) };
                            let C0 = random_sym(&mut r, n);
                            let mut a = Fortran::new(A.as_ref(), pad, SENTINEL);
                            let mut c = triangle_only(&C0, upper, pad);
                            let (nn, kk, lda, ldc) = (n as c_int, k as c_int, a.ld(), c.ld());
                            unsafe {
                                dsyrk_(&ch(uplo), &ch(trans), &nn, &kk, &alpha, a.ptr(), &lda, &beta, c.ptr(), &ldc);
                            }
                            let opa = op(&A, trans);
                            let mut expected = &opa * opa.transpose() * alpha;
                            if beta != 0.0 {
                                expected += &C0 * beta;
                            }
                            let tol = 1e-12 * (1.0 + k as f64) * (1.0 + alpha.abs() + beta.abs());
                            let what = format!(
                                "dsyrk {}{} n={n} k={k} α={alpha} β={beta} pad={pad}",
                                uplo as char, trans as char
                            );
                            check_triangle(&c, &expected, upper, tol, &what);
                            assert_eq!(a.mat(), A);
                        }
                    }
                }
            }
        }
    }
    assert_eq!(take_last_blas_error(), None);
}

#[test]
fn dsyr2k_matches_faer_on_the_selected_triangle_only() {
    let mut r = rng(4);
    for n in [0usize, 1, 2, 6, 13, 31] {
        for k in [0usize, 1, 4, 9] {
            for uplo in [b'U', b'L'] {
                for trans in [b'N', b'T', b'C'] {
                    for &(alpha, beta) in &[(1.0, 0.0), (1.0, 1.0), (0.6, -1.5), (0.0, 0.3)] {
                        for pad in [0, 3] {
                            let upper = uplo == b'U';
                            let (A, B) = if trans == b'N' {
                                (random_mat(&mut r, n, k), random_mat(&mut r, n, k))
                            } else {
                                (random_mat(&mut r, k, n), random_mat(&mut r, k, n))
                            };
                            let C0 = random_sym(&mut r, n);
                            let mut a = Fortran::new(A.as_ref(), pad, SENTINEL);
                            let mut b = Fortran::new(B.as_ref(), pad + 1, SENTINEL);
                            let mut c = triangle_only(&C0, upper, pad);
                            let (nn, kk, lda, ldb, ldc) = (n as c_int, k as c_int, a.ld(), b.ld(), c.ld());
                            unsafe {
                                dsyr2k_(
                                    &ch(uplo),
                                    &ch(trans),
                                    &nn,
                                    &kk,
                                    &alpha,
                                    a.ptr(),
                                    &lda,
                                    b.ptr(),
                                    &ldb,
                                    &beta,
                                    c.ptr(),
                                    &ldc,
                                );
                            }
                            let (oa, ob) = (op(&A, trans), op(&B, trans));
                            let mut expected = (&oa * ob.transpose() + &ob * oa.transpose()) * alpha;
                            if beta != 0.0 {
                                expected += &C0 * beta;
                            }
                            let tol = 2e-12 * (1.0 + k as f64) * (1.0 + alpha.abs() + beta.abs());
                            let what =
                                format!("dsyr2k {}{} n={n} k={k} α={alpha} β={beta}", uplo as char, trans as char);
                            check_triangle(&c, &expected, upper, tol, &what);
                        }
                    }
                }
            }
        }
    }
    // the other triangle's flag combination Clarabel does not use, with a bad argument
    let mut a = Fortran::empty(2, 2, 0, 1.0);
    let mut b = Fortran::empty(2, 2, 0, 1.0);
    let mut c = Fortran::empty(2, 2, 0, 1.0);
    let (n, k, lda, ldc, ldb_bad) = (2 as c_int, 2 as c_int, 2 as c_int, 2 as c_int, 1 as c_int);
    unsafe {
        dsyr2k_(&ch(b'U'), &ch(b'N'), &n, &k, &1.0, a.ptr(), &lda, b.ptr(), &ldb_bad, &0.0, c.ptr(), &ldc);
    }
    assert_eq!(take_last_blas_error(), Some(BlasArgError { routine: "DSYR2K", arg: 9 }));
    assert_eq!(c.mat(), Mat::<f64>::from_fn(2, 2, |_, _| 1.0));
}

// ---------------------------------------------------------------------------------------------
// dpotrf / dpotrs
// ---------------------------------------------------------------------------------------------

fn call_dpotrf(uplo: u8, a: &mut Fortran) -> c_int {
    let (n, lda) = (a.rows as c_int, a.ld());
    let mut info = 999;
    unsafe { dpotrf_(&ch(uplo), &n, a.ptr(), &lda, &mut info) };
    info
}

#[test]
fn dpotrf_and_dpotrs_match_faer_cholesky() {
    let mut r = rng(5);
    for n in [0usize, 1, 2, 3, 5, 20, 67] {
        for uplo in [b'L', b'U'] {
            for pad in [0, 4] {
                let A = random_spd(&mut r, n);
                let upper = uplo == b'U';
                let mut a = triangle_only(&A, upper, pad);
                assert_eq!(call_dpotrf(uplo, &mut a), 0, "dpotrf {} n={n}", uplo as char);
                // the factor, and nothing written outside its triangle
                let L = Mat::from_fn(n, n, |i, j| {
                    if upper {
                        if i >= j { a.get(j, i) } else { 0.0 }
                    } else if i >= j {
                        a.get(i, j)
                    } else {
                        0.0
                    }
                });
                for j in 0..n {
                    for i in 0..n {
                        if (upper && i > j) || (!upper && i < j) {
                            assert_eq!(a.get(i, j), SENTINEL);
                        }
                    }
                }
                assert!(a.padding_untouched());
                let tol = 1e-12 * (1.0 + n as f64) * (1.0 + max_abs(A.as_ref()));
                assert!(max_diff((&L * L.transpose()).as_ref(), A.as_ref()) <= tol);
                if n > 0 {
                    let faer_l = A.llt(Side::Lower).unwrap().L().to_owned();
                    assert!(max_diff(L.as_ref(), faer_l.as_ref()) <= tol, "factor differs from faer");
                }
                // dpotrs with several right-hand sides and a padded B
                for nrhs in [0usize, 1, 4] {
                    let Bm = random_mat(&mut r, n, nrhs);
                    let mut b = Fortran::new(Bm.as_ref(), pad + 1, SENTINEL);
                    let (nn, nr, lda, ldb) = (n as c_int, nrhs as c_int, a.ld(), b.ld());
                    let mut info = 999;
                    unsafe { dpotrs_(&ch(uplo), &nn, &nr, a.ptr(), &lda, b.ptr(), &ldb, &mut info) };
                    assert_eq!(info, 0);
                    let X = b.mat();
                    assert!(b.padding_untouched());
                    if n > 0 && nrhs > 0 {
                        let res = &A * &X - &Bm;
                        assert!(max_abs(res.as_ref()) <= 1e-10, "dpotrs residual {:e}", max_abs(res.as_ref()));
                        let xf = A.llt(Side::Lower).unwrap().solve(&Bm);
                        assert!(max_diff(X.as_ref(), xf.as_ref()) <= 1e-10);
                    }
                }
            }
        }
    }
}

#[test]
fn dpotrf_reports_the_order_of_the_first_non_positive_leading_minor() {
    let mut r = rng(6);
    for k in [1usize, 3, 5] {
        for uplo in [b'L', b'U'] {
            let mut A = random_spd(&mut r, 5);
            // the leading (k−1)×(k−1) block stays positive definite; the k-th pivot goes negative.
            A[(k - 1, k - 1)] = -100.0;
            let mut a = Fortran::new(A.as_ref(), 1, SENTINEL);
            assert_eq!(call_dpotrf(uplo, &mut a), k as c_int, "uplo {}", uplo as char);
        }
    }
    // exactly singular (rank one, order 2 fails)
    let A = Mat::from_fn(3, 3, |_, _| 1.0);
    let mut a = Fortran::new(A.as_ref(), 0, SENTINEL);
    assert_eq!(call_dpotrf(b'L', &mut a), 2);
}

#[test]
fn dpotrf_and_dpotrs_argument_errors() {
    let A = Mat::<f64>::identity(3, 3);
    let mut a = Fortran::new(A.as_ref(), 0, SENTINEL);
    assert_eq!(call_dpotrf(b'X', &mut a), -1);
    let (neg, n, lda_bad) = (-1 as c_int, 3 as c_int, 2 as c_int);
    let mut info = 0;
    unsafe { dpotrf_(&ch(b'L'), &neg, a.ptr(), &n, &mut info) };
    assert_eq!(info, -2);
    unsafe { dpotrf_(&ch(b'L'), &n, a.ptr(), &lda_bad, &mut info) };
    assert_eq!(info, -4);
    assert_eq!(a.mat(), A);
    let mut b = Fortran::new(A.as_ref(), 0, SENTINEL);
    unsafe { dpotrs_(&ch(b'L'), &n, &neg, a.ptr(), &n, b.ptr(), &n, &mut info) };
    assert_eq!(info, -3);
    unsafe { dpotrs_(&ch(b'L'), &n, &n, a.ptr(), &n, b.ptr(), &lda_bad, &mut info) };
    assert_eq!(info, -7);
    // a null matrix pointer is an illegal value of that argument
    unsafe { dpotrf_(&ch(b'L'), &n, std::ptr::null_mut(), &n, &mut info) };
    assert_eq!(info, -3);
}

// ---------------------------------------------------------------------------------------------
// dsyevr
// ---------------------------------------------------------------------------------------------

struct Evr {
    info: c_int,
    m: usize,
    w: Vec<f64>,
    z: Option<Fortran>,
    isuppz: Vec<c_int>,
}

#[allow(clippy::too_many_arguments)]
fn call_dsyevr(
    jobz: u8,
    range: u8,
    uplo: u8,
    a: &mut Fortran,
    vl: f64,
    vu: f64,
    il: c_int,
    iu: c_int,
    zpad: usize,
) -> Evr {
    let n = a.rows;
    let nn = n as c_int;
    let lda = a.ld();
    let mut m: c_int = -7;
    let mut w = vec![SENTINEL; n.max(1)];
    let mut z = if jobz == b'V' { Fortran::empty(n, n, zpad, SENTINEL) } else { Fortran::empty(1, 1, 0, SENTINEL) };
    let ldz = if jobz == b'V' { z.ld() } else { nn.max(1) };
    let mut isuppz = vec![-1 as c_int; 2 * n.max(1)];
    // workspace query first, exactly as Clarabel does it
    let mut work = vec![0.0f64];
    let mut iwork = vec![0 as c_int];
    let (mut lwork, mut liwork) = (-1 as c_int, -1 as c_int);
    let mut info = 999;
    for pass in 0..2 {
        unsafe {
            dsyevr_(
                &ch(jobz),
                &ch(range),
                &ch(uplo),
                &nn,
                a.ptr(),
                &lda,
                &vl,
                &vu,
                &il,
                &iu,
                &-1.0,
                &mut m,
                w.as_mut_ptr(),
                z.ptr(),
                &ldz,
                isuppz.as_mut_ptr(),
                work.as_mut_ptr(),
                &lwork,
                iwork.as_mut_ptr(),
                &liwork,
                &mut info,
            );
        }
        if info != 0 {
            break;
        }
        if pass == 0 {
            assert_eq!(work[0], (26 * n).max(1) as f64, "dsyevr lwork query");
            assert_eq!(iwork[0], (10 * n).max(1) as c_int, "dsyevr liwork query");
            lwork = work[0] as c_int;
            liwork = iwork[0];
            work.resize(lwork as usize, 0.0);
            iwork.resize(liwork as usize, 0);
        }
    }
    Evr { info, m: m.max(0) as usize, w, z: (jobz == b'V').then_some(z), isuppz }
}

#[test]
fn dsyevr_matches_faer_for_every_job_range_and_triangle() {
    let mut r = rng(7);
    for n in [0usize, 1, 2, 3, 4, 10, 31, 64] {
        let A = random_sym(&mut r, n);
        let reference = if n > 0 { A.self_adjoint_eigenvalues(Side::Lower).unwrap() } else { vec![] };
        let scale = 1.0 + max_abs(A.as_ref());
        for jobz in [b'N', b'V'] {
            for uplo in [b'U', b'L'] {
                for range in [b'A', b'V', b'I'] {
                    // what we ask for, and what faer says the answer is
                    let (vl, vu, il, iu, expect): (f64, f64, c_int, c_int, Vec<f64>) = match range {
                        b'A' => (0.0, 0.0, 0, 0, reference.clone()),
                        b'V' => {
                            let (lo, hi) = (-0.3, 0.6);
                            (lo, hi, 0, 0, reference.iter().copied().filter(|&x| x > lo && x <= hi).collect())
                        }
                        _ => {
                            if n == 0 {
                                (0.0, 0.0, 1, 0, vec![])
                            } else {
                                let (l, u) = ((n as c_int + 2) / 3, n as c_int - n as c_int / 4);
                                (0.0, 0.0, l, u, reference[(l - 1) as usize..u as usize].to_vec())
                            }
                        }
                    };
                    // the unreferenced triangle holds NaN: reading it would poison the result
                    let upper = uplo == b'U';
                    let mut a = Fortran::new(A.as_ref(), 2, SENTINEL);
                    for j in 0..n {
                        for i in 0..n {
                            if (upper && i > j) || (!upper && i < j) {
                                a.data[i + j * a.ld] = f64::NAN;
                            }
                        }
                    }
                    let out = call_dsyevr(jobz, range, uplo, &mut a, vl, vu, il, iu, 3);
                    let what = format!("dsyevr {}{}{} n={n}", jobz as char, range as char, uplo as char);
                    assert_eq!(out.info, 0, "{what}");
                    assert_eq!(out.m, expect.len(), "{what}: number of eigenvalues");
                    for (i, (&got, &e)) in out.w.iter().zip(&expect).enumerate() {
                        assert!((got - e).abs() <= 1e-12 * scale * (1.0 + n as f64), "{what}: λ{i} {got} vs {e}");
                    }
                    assert!(out.w[..out.m].windows(2).all(|p| p[0] <= p[1]), "{what}: not ascending");
                    if let Some(z) = &out.z {
                        assert!(z.padding_untouched());
                        let Z = Mat::from_fn(n, out.m, |i, j| z.get(i, j));
                        let W = Mat::from_fn(out.m, out.m, |i, j| if i == j { out.w[i] } else { 0.0 });
                        let res = &A * &Z - &Z * &W;
                        let tol = 1e-12 * scale * (1.0 + n as f64);
                        assert!(max_abs(res.as_ref()) <= tol, "{what}: A·Z − Z·Λ = {:e}", max_abs(res.as_ref()));
                        let orth = Z.transpose() * &Z - Mat::<f64>::identity(out.m, out.m);
                        assert!(max_abs(orth.as_ref()) <= tol, "{what}: ZᵀZ − I");
                        for col in 0..out.m {
                            let (first, last) = (out.isuppz[2 * col], out.isuppz[2 * col + 1]);
                            assert!(1 <= first && first <= last && last as usize <= n, "{what}: isuppz");
                            for row in 0..n {
                                if (row as c_int) < first - 1 || row as c_int > last - 1 {
                                    assert_eq!(Z[(row, col)], 0.0, "{what}: isuppz excludes a non-zero");
                                }
                            }
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn dsyevr_workspace_and_argument_errors() {
    let mut r = rng(8);
    let A = random_sym(&mut r, 5);
    let mut a = Fortran::new(A.as_ref(), 0, SENTINEL);
    let (n, lda) = (5 as c_int, 5 as c_int);
    let mut m = 0;
    let mut w = vec![0.0; 5];
    let mut z = vec![0.0; 25];
    let mut isuppz = vec![0; 10];
    let mut info = 0;
    let call = |jobz: u8,
                range: u8,
                vl: f64,
                vu: f64,
                il: c_int,
                iu: c_int,
                ldz: c_int,
                lwork: c_int,
                liwork: c_int,
                a: &mut Fortran,
                m: &mut c_int,
                w: &mut [f64],
                z: &mut [f64],
                isuppz: &mut [c_int],
                info: &mut c_int| {
        let mut work = vec![0.0; 200];
        let mut iwork = vec![0; 60];
        unsafe {
            dsyevr_(
                &ch(jobz),
                &ch(range),
                &ch(b'U'),
                &n,
                a.ptr(),
                &lda,
                &vl,
                &vu,
                &il,
                &iu,
                &0.0,
                m,
                w.as_mut_ptr(),
                z.as_mut_ptr(),
                &ldz,
                isuppz.as_mut_ptr(),
                work.as_mut_ptr(),
                &lwork,
                iwork.as_mut_ptr(),
                &liwork,
                info,
            );
        }
        work[0]
    };
    // too small lwork (26n = 130 needed) and liwork (10n = 50 needed)
    call(b'V', b'A', 0.0, 0.0, 0, 0, 5, 129, 50, &mut a, &mut m, &mut w, &mut z, &mut isuppz, &mut info);
    assert_eq!(info, -18);
    call(b'V', b'A', 0.0, 0.0, 0, 0, 5, 130, 49, &mut a, &mut m, &mut w, &mut z, &mut isuppz, &mut info);
    assert_eq!(info, -20);
    // liwork = −1 alone is a query too
    let q = call(b'V', b'A', 0.0, 0.0, 0, 0, 5, 130, -1, &mut a, &mut m, &mut w, &mut z, &mut isuppz, &mut info);
    assert_eq!((info, q), (0, 130.0));
    // bad flags, interval and index ranges, ldz
    call(b'Q', b'A', 0.0, 0.0, 0, 0, 5, 130, 50, &mut a, &mut m, &mut w, &mut z, &mut isuppz, &mut info);
    assert_eq!(info, -1);
    call(b'V', b'Q', 0.0, 0.0, 0, 0, 5, 130, 50, &mut a, &mut m, &mut w, &mut z, &mut isuppz, &mut info);
    assert_eq!(info, -2);
    call(b'V', b'V', 1.0, 1.0, 0, 0, 5, 130, 50, &mut a, &mut m, &mut w, &mut z, &mut isuppz, &mut info);
    assert_eq!(info, -8);
    call(b'V', b'I', 0.0, 0.0, 0, 3, 5, 130, 50, &mut a, &mut m, &mut w, &mut z, &mut isuppz, &mut info);
    assert_eq!(info, -9);
    call(b'V', b'I', 0.0, 0.0, 2, 6, 5, 130, 50, &mut a, &mut m, &mut w, &mut z, &mut isuppz, &mut info);
    assert_eq!(info, -10);
    call(b'V', b'A', 0.0, 0.0, 0, 0, 4, 130, 50, &mut a, &mut m, &mut w, &mut z, &mut isuppz, &mut info);
    assert_eq!(info, -15);
    // jobz = 'N' accepts ldz = 1 and never writes Z
    let mut z1 = vec![SENTINEL];
    call(b'N', b'A', 0.0, 0.0, 0, 0, 1, 130, 50, &mut a, &mut m, &mut w, &mut z1, &mut isuppz, &mut info);
    assert_eq!((info, m, z1[0]), (0, 5, SENTINEL));
}

// ---------------------------------------------------------------------------------------------
// dgesdd / dgesvd
// ---------------------------------------------------------------------------------------------

/// Output of an SVD call in LAPACK layout.
struct SvdOut {
    info: c_int,
    s: Vec<f64>,
    a: Fortran,
    u: Fortran,
    vt: Fortran,
}

/// Calls `dgesdd_` (`jobu = jobvt = jobz`) or `dgesvd_`, doing the workspace query first.
fn call_svd(divide: bool, jobu: u8, jobvt: u8, A: &Mat<f64>, pad: usize) -> SvdOut {
    let (m, n) = (A.nrows(), A.ncols());
    let mn = m.min(n);
    let mut a = Fortran::new(A.as_ref(), pad, SENTINEL);
    let mut s = vec![SENTINEL; mn.max(1)];
    let ucols = if jobu == b'A' { m } else { mn };
    let vtrows = if jobvt == b'A' || (divide && jobvt == b'O' && m >= n) { n } else { mn };
    let ucols = if divide && jobu == b'O' && m < n { m } else { ucols };
    let mut u = Fortran::empty(m, ucols, pad, SENTINEL);
    let mut vt = Fortran::empty(vtrows, n, pad, SENTINEL);
    let (mm, nn, lda, ldu, ldvt) = (m as c_int, n as c_int, a.ld(), u.ld(), vt.ld());
    let mut work = vec![0.0f64];
    let mut iwork = vec![0 as c_int; 8 * mn.max(1)];
    let mut lwork = -1 as c_int;
    let mut info = 999;
    for pass in 0..2 {
        unsafe {
            if divide {
                dgesdd_(
                    &ch(jobu),
                    &mm,
                    &nn,
                    a.ptr(),
                    &lda,
                    s.as_mut_ptr(),
                    u.ptr(),
                    &ldu,
                    vt.ptr(),
                    &ldvt,
                    work.as_mut_ptr(),
                    &lwork,
                    iwork.as_mut_ptr(),
                    &mut info,
                );
            } else {
                dgesvd_(
                    &ch(jobu),
                    &ch(jobvt),
                    &mm,
                    &nn,
                    a.ptr(),
                    &lda,
                    s.as_mut_ptr(),
                    u.ptr(),
                    &ldu,
                    vt.ptr(),
                    &ldvt,
                    work.as_mut_ptr(),
                    &lwork,
                    &mut info,
                );
            }
        }
        if info != 0 {
            break;
        }
        if pass == 0 {
            let (mx, mnf) = (m.max(n), mn);
            let expected = if mn == 0 {
                1
            } else if divide {
                match jobu {
                    b'N' => 3 * mnf + mx.max(7 * mnf),
                    b'O' => 3 * mnf + mx.max(5 * mnf * mnf + 4 * mnf),
                    b'S' => 4 * mnf * mnf + 7 * mnf,
                    _ => 4 * mnf * mnf + 6 * mnf + mx,
                }
            } else {
                (3 * mnf + mx).max(5 * mnf).max(1)
            };
            assert_eq!(work[0], expected as f64, "workspace query");
            lwork = work[0] as c_int;
            work.resize(lwork as usize, 0.0);
        }
    }
    SvdOut { info, s, a, u, vt }
}

/// Checks an SVD result: values against faer, vectors orthonormal, `A = U·Σ·Vᵀ` on the thin part.
fn check_svd(divide: bool, jobu: u8, jobvt: u8, A: &Mat<f64>, out: &SvdOut) {
    let (m, n) = (A.nrows(), A.ncols());
    let mn = m.min(n);
    let what = format!("{} {}{} {m}x{n}", if divide { "dgesdd" } else { "dgesvd" }, jobu as char, jobvt as char);
    assert_eq!(out.info, 0, "{what}");
    let tol = 1e-12 * (1.0 + m.max(n) as f64) * (1.0 + max_abs(A.as_ref()));
    if mn == 0 {
        // LAPACK's quick return: nothing is written, not even the square factor of a 0×n matrix.
        assert!(out.u.data.iter().chain(&out.vt.data).chain(&out.s).all(|&x| x == SENTINEL), "{what}");
        return;
    }
    {
        let reference = A.singular_values().unwrap();
        for i in 0..mn {
            assert!((out.s[i] - reference[i]).abs() <= tol, "{what}: σ{i}");
        }
    }
    // where U and Vᵀ ended up
    let u_in_a = jobu == b'O' && (!divide || m >= n);
    let vt_in_a = jobvt == b'O' && (!divide || m < n);
    let U: Option<Mat<f64>> = match jobu {
        b'N' => None,
        _ if u_in_a => Some(Mat::from_fn(m, mn, |i, j| out.a.get(i, j))),
        _ => Some(out.u.mat()),
    };
    let VT: Option<Mat<f64>> = match jobvt {
        b'N' => None,
        _ if vt_in_a => Some(Mat::from_fn(mn, n, |i, j| out.a.get(i, j))),
        _ => Some(out.vt.mat()),
    };
    if !u_in_a && !vt_in_a {
        assert_eq!(out.a.mat(), *A, "{what}: A was changed although nothing overwrites it");
    }
    if let Some(U) = &U {
        let k = U.ncols();
        assert_eq!(k, if jobu == b'A' || (divide && jobu == b'O' && m < n) { m } else { mn }, "{what}");
        let orth = U.transpose() * U - Mat::<f64>::identity(k, k);
        assert!(max_abs(orth.as_ref()) <= tol, "{what}: UᵀU − I");
        assert!(out.u.padding_untouched());
    }
    if let Some(VT) = &VT {
        let k = VT.nrows();
        let orth = VT * VT.transpose() - Mat::<f64>::identity(k, k);
        assert!(max_abs(orth.as_ref()) <= tol, "{what}: VᵀV − I");
        assert!(out.vt.padding_untouched());
    }
    if let (Some(U), Some(VT)) = (&U, &VT) {
        let S = Mat::from_fn(mn, mn, |i, j| if i == j { out.s[i] } else { 0.0 });
        let recon = U.subcols(0, mn) * &S * VT.subrows(0, mn);
        assert!(max_diff(recon.as_ref(), A.as_ref()) <= tol, "{what}: A − UΣVᵀ");
    }
    assert!(out.a.padding_untouched(), "{what}: padding of A");
}

const SVD_SIZES: [(usize, usize); 12] =
    [(0, 0), (1, 1), (0, 3), (3, 0), (1, 4), (4, 1), (2, 2), (5, 5), (8, 3), (3, 8), (20, 13), (13, 41)];

#[test]
fn dgesdd_matches_faer_for_every_job() {
    let mut r = rng(9);
    for &(m, n) in &SVD_SIZES {
        for job in [b'N', b'S', b'A', b'O'] {
            for pad in [0, 2] {
                let A = random_mat(&mut r, m, n);
                let out = call_svd(true, job, job, &A, pad);
                check_svd(true, job, job, &A, &out);
            }
        }
    }
}

#[test]
fn dgesvd_matches_faer_for_every_job_pair() {
    let mut r = rng(10);
    for &(m, n) in &SVD_SIZES {
        for jobu in [b'N', b'S', b'A', b'O'] {
            for jobvt in [b'N', b'S', b'A', b'O'] {
                if jobu == b'O' && jobvt == b'O' {
                    continue;
                }
                let A = random_mat(&mut r, m, n);
                let out = call_svd(false, jobu, jobvt, &A, 1);
                check_svd(false, jobu, jobvt, &A, &out);
            }
        }
    }
}

#[test]
fn svd_argument_errors() {
    let A = Mat::<f64>::identity(4, 3);
    let mut a = Fortran::new(A.as_ref(), 0, SENTINEL);
    let mut s = vec![0.0; 3];
    let mut u = vec![0.0; 16];
    let mut vt = vec![0.0; 9];
    let mut work = vec![0.0; 1000];
    let mut iwork = vec![0; 24];
    let (m, n, lda) = (4 as c_int, 3 as c_int, 4 as c_int);
    let mut info = 0;
    let mut sdd = |job: u8, ldu: c_int, ldvt: c_int, lwork: c_int, info: &mut c_int| unsafe {
        dgesdd_(
            &ch(job),
            &m,
            &n,
            a.ptr(),
            &lda,
            s.as_mut_ptr(),
            u.as_mut_ptr(),
            &ldu,
            vt.as_mut_ptr(),
            &ldvt,
            work.as_mut_ptr(),
            &lwork,
            iwork.as_mut_ptr(),
            info,
        );
    };
    sdd(b'X', 4, 3, 1000, &mut info);
    assert_eq!(info, -1);
    sdd(b'S', 3, 3, 1000, &mut info);
    assert_eq!(info, -8);
    sdd(b'S', 4, 2, 1000, &mut info);
    assert_eq!(info, -10);
    sdd(b'S', 4, 3, 4 * 9 + 7 * 3 - 1, &mut info);
    assert_eq!(info, -12);
    sdd(b'S', 4, 3, 4 * 9 + 7 * 3, &mut info);
    assert_eq!(info, 0);
    let mut a2 = Fortran::new(A.as_ref(), 0, SENTINEL);
    let mut svd = |ju: u8, jv: u8, lwork: c_int, info: &mut c_int| unsafe {
        let (ldu, ldvt) = (4 as c_int, 3 as c_int);
        dgesvd_(
            &ch(ju),
            &ch(jv),
            &m,
            &n,
            a2.ptr(),
            &lda,
            s.as_mut_ptr(),
            u.as_mut_ptr(),
            &ldu,
            vt.as_mut_ptr(),
            &ldvt,
            work.as_mut_ptr(),
            &lwork,
            info,
        );
    };
    svd(b'O', b'O', 100, &mut info);
    assert_eq!(info, -2);
    svd(b'S', b'S', 12, &mut info);
    assert_eq!(info, -13);
    svd(b'S', b'S', 15, &mut info);
    assert_eq!(info, 0);
}

#[test]
fn non_finite_input_terminates() {
    // LAPACK gives no guarantee for NaN input; what matters is that nothing hangs or unwinds.
    let mut A = Mat::<f64>::identity(6, 6);
    A[(2, 3)] = f64::NAN;
    A[(3, 2)] = f64::NAN;
    let out = call_svd(true, b'S', b'S', &A, 0);
    assert!(out.info == 0 || out.info == 1);
    let mut a = Fortran::new(A.as_ref(), 0, SENTINEL);
    let e = call_dsyevr(b'V', b'A', b'U', &mut a, 0.0, 0.0, 0, 0, 0);
    assert!(e.info == 0 || e.info == 1);
    let mut a = Fortran::new(A.as_ref(), 0, SENTINEL);
    let _ = call_dpotrf(b'L', &mut a);
}
