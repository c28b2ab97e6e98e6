//! The eight BLAS/LAPACK routines that Clarabel's PSD cone calls, implemented in Rust on faer.
//!
//! Clarabel 0.11 with the `sdp` feature (and `blas-src`/`lapack-src` without a backend) links
//! against these Fortran-ABI symbols and nothing else:
//!
//! | symbol | computes | Clarabel uses | implemented here |
//! |---|---|---|---|
//! | `dgemm_` | `C ← α·op(A)·op(B) + β·C` | `N`/`T` × `N`/`T` | `N`, `T`, `C` (= `T` for reals) |
//! | `dsyrk_` | `C ← α·A·Aᵀ + β·C` or `α·Aᵀ·A + β·C`, one triangle | `U`/`L`, `N`/`T` | all |
//! | `dsyr2k_` | `C ← α(A·Bᵀ + B·Aᵀ) + β·C` or `α(Aᵀ·B + Bᵀ·A) + β·C`, one triangle | `U`, `N` | all |
//! | `dpotrf_` | Cholesky `A = L·Lᵀ` / `A = Uᵀ·U` in place | `L` | `L`, `U` |
//! | `dpotrs_` | `A·X = B` from the Cholesky factor | `L` | `L`, `U` |
//! | `dsyevr_` | symmetric eigenvalues (and vectors), ascending | `jobz` `N`/`V`, `range` `A`, `uplo` `U` | `jobz` `N`/`V`, `range` `A`/`V`/`I`, `uplo` `U`/`L` |
//! | `dgesdd_` | SVD `A = U·Σ·Vᵀ` (divide and conquer in LAPACK) | `jobz` `S` | `jobz` `N`/`S`/`A`/`O` |
//! | `dgesvd_` | SVD (QR iteration in LAPACK) | `S`, `S` | every `jobu`/`jobvt` in `N`/`S`/`A`/`O` except both `O` |
//!
//! # Calling convention
//! Reference Fortran 77 ABI as declared by the `blas-sys` 0.7 / `lapack-sys` 0.14 crates: every
//! argument by pointer (scalars included), character flags as `*const c_char` (one byte, compared
//! case-insensitively as LAPACK's `LSAME` does), integers as `c_int`, matrices column-major with a
//! leading dimension (`A(i, j)` at `a[i + j·lda]`), no hidden string-length arguments.
//!
//! # Behaviour
//! * **Argument errors.** The arguments are checked in the order and with the codes of the
//!   reference implementation. LAPACK routines return `info = −i` for a bad `i`-th argument and
//!   touch no output. BLAS routines have no `info`. Reference BLAS calls `XERBLA`, which prints and
//!   stops the program. Here they print the same one-line message to standard error, record it
//!   for [`take_last_blas_error`], and return without touching `C`. Null pointers count as illegal
//!   values of the argument they were passed for.
//! * **Numerical failure** is `info > 0` as in LAPACK: `dpotrf` returns the order `k` of the first
//!   leading minor that is not positive definite. `dsyevr`, `dgesdd` and `dgesvd` return `1` if
//!   faer's iteration did not converge.
//! * **Workspace queries** (`lwork = −1`, and `liwork = −1` for `dsyevr`) write LAPACK's
//!   documented minimum sizes to `work[0]` (and `iwork[0]`) and return. Calls with a smaller
//!   `lwork`/`liwork` are argument errors, as in LAPACK. The routines do not use the caller's
//!   workspace: faer gets its own scratch memory. So the reported sizes are the documented minimums,
//!   not tuned "optimal" sizes.
//! * **Quick returns** as in LAPACK: an SVD of an `m × n` matrix with `m = 0` or `n = 0` writes
//!   nothing (not even the square factor the job asks for), and `dsyevr` with `n = 0` sets `m = 0`.
//! * **Outputs that LAPACK leaves undefined** (the destroyed input `A` of `dsyevr`/`dgesdd`/
//!   `dgesvd`, `isuppz` beyond the first `2m` entries) are left untouched. `isuppz` holds the
//!   actual first and last non-zero row of each eigenvector. The triangle that `dsyrk`, `dsyr2k`
//!   and `dpotrf` do not reference is never read or written.
//! * **Results** agree with LAPACK to rounding error, but are not bitwise identical. Singular
//!   vectors and eigenvectors are unique only up to sign (and up to rotations within a repeated
//!   value). The `abstol` of `dsyevr` is ignored: faer always computes to full accuracy.
//! * **No unwinding into C.** Every body runs under [`std::panic::catch_unwind`]. An internal
//!   panic (there should be none) is reported as `info = `[`INFO_INTERNAL_PANIC`] by the LAPACK
//!   routines, and as a printed message plus [`take_last_blas_error`] by the BLAS routines.
//! * Everything runs single-threaded ([`faer::Par::Seq`]). Clarabel calls these on small dense
//!   blocks from inside its own loop, so threads would not pay off.
//!
//! The symbols are `#[unsafe(no_mangle)]` and `pub`, so every binary that links `odsmc-lmi`
//! exports them. [`link_symbols`] takes their addresses. [`crate::Problem::solve`] calls it, so the
//! object file holding them is always pulled into the link.
#![allow(clippy::too_many_arguments)]

use core::ffi::{c_char, c_int};
use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{LltError, LltRegularization, cholesky_in_place, cholesky_in_place_scratch};
use faer::linalg::evd::{ComputeEigenvectors, self_adjoint_evd, self_adjoint_evd_scratch};
use faer::linalg::matmul::matmul;
use faer::linalg::matmul::triangular::{self, BlockStructure};
use faer::linalg::svd::{ComputeSvdVectors, svd, svd_scratch};
use faer::linalg::triangular_solve::{solve_lower_triangular_in_place, solve_upper_triangular_in_place};
use faer::reborrow::ReborrowMut;
use faer::{Accum, Mat, MatMut, MatRef, Par};
use std::cell::Cell;
use std::io::Write as _;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The `info` value a LAPACK routine here returns if its body panicked (an internal bug; it is not
/// a valid argument index, so it cannot be mistaken for an argument error).
pub const INFO_INTERNAL_PANIC: c_int = -10_000;

const PAR: Par = Par::Seq;

/// A BLAS argument error, as reported by reference BLAS's `XERBLA`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BlasArgError {
    /// Routine name in upper case, e.g. `"DGEMM"`.
    pub routine: &'static str,
    /// 1-based position of the illegal argument. 0 means an internal panic was caught.
    pub arg: i32,
}

thread_local! {
    static LAST_BLAS_ERROR: Cell<Option<BlasArgError>> = const { Cell::new(None) };
}

/// Returns and clears the last BLAS argument error recorded on this thread.
///
/// BLAS routines cannot return an error code. [`dgemm_`], [`dsyrk_`] and [`dsyr2k_`] record an
/// illegal argument here, print reference BLAS's `XERBLA` message, and return without computing.
pub fn take_last_blas_error() -> Option<BlasArgError> {
    LAST_BLAS_ERROR.with(|c| c.take())
}

fn xerbla(routine: &'static str, arg: i32) {
    LAST_BLAS_ERROR.with(|c| c.set(Some(BlasArgError { routine, arg })));
    let msg = if arg == 0 {
        format!(" ** Internal error (caught panic) in {routine}; output not computed\n")
    } else {
        format!(" ** On entry to {routine} parameter number {arg} had an illegal value\n")
    };
    // Never panic here: a closed stderr is ignored.
    let _ = std::io::stderr().write_all(msg.as_bytes());
}

/// Takes the address of every exported routine, so that the object file holding them is part of
/// every link that uses this crate (a linker only pulls archive members that something
/// references). Called by [`crate::Problem::solve`]; cheap, call it yourself if you use Clarabel's
/// SDP support directly without going through [`crate::Problem`].
#[inline(never)]
pub fn link_symbols() -> usize {
    let addrs = [
        dgemm_ as *const () as usize,
        dsyrk_ as *const () as usize,
        dsyr2k_ as *const () as usize,
        dpotrf_ as *const () as usize,
        dpotrs_ as *const () as usize,
        dsyevr_ as *const () as usize,
        dgesdd_ as *const () as usize,
        dgesvd_ as *const () as usize,
    ];
    std::hint::black_box(addrs).iter().fold(0usize, |a, &b| a ^ b)
}

// ---------------------------------------------------------------------------------------------
// argument helpers
// ---------------------------------------------------------------------------------------------

/// Reads a character flag in upper case; `None` for a null pointer.
unsafe fn flag(p: *const c_char) -> Option<u8> {
    if p.is_null() { None } else { Some(unsafe { *p as u8 }.to_ascii_uppercase()) }
}

unsafe fn int(p: *const c_int) -> Option<i32> {
    if p.is_null() { None } else { Some(unsafe { *p }) }
}

unsafe fn real(p: *const f64) -> Option<f64> {
    if p.is_null() { None } else { Some(unsafe { *p }) }
}

/// Number of elements a column-major `nrows × ncols` array with leading dimension `ld` spans.
fn span(nrows: usize, ncols: usize, ld: usize) -> usize {
    if nrows == 0 || ncols == 0 { 0 } else { ld * (ncols - 1) + nrows }
}

/// A read-only view of a Fortran array. Dimensions must have been validated (`ld ≥ nrows`).
unsafe fn view<'a>(ptr: *const f64, nrows: usize, ncols: usize, ld: usize) -> MatRef<'a, f64> {
    let len = span(nrows, ncols, ld);
    if len == 0 {
        return MatRef::from_column_major_slice(&[], nrows, ncols);
    }
    let s = unsafe { std::slice::from_raw_parts(ptr, len) };
    MatRef::from_column_major_slice_with_stride(s, nrows, ncols, ld)
}

/// A mutable view of a Fortran array. Dimensions must have been validated (`ld ≥ nrows`).
unsafe fn view_mut<'a>(ptr: *mut f64, nrows: usize, ncols: usize, ld: usize) -> MatMut<'a, f64> {
    let len = span(nrows, ncols, ld);
    if len == 0 {
        return MatMut::from_column_major_slice_mut(&mut [], nrows, ncols);
    }
    let s = unsafe { std::slice::from_raw_parts_mut(ptr, len) };
    MatMut::from_column_major_slice_with_stride_mut(s, nrows, ncols, ld)
}

/// Whether a matrix argument is missing: a null pointer for a non-empty array.
fn missing<T>(p: *const T, nrows: i32, ncols: i32) -> bool {
    p.is_null() && nrows > 0 && ncols > 0
}

/// Runs a LAPACK body, converting a panic into `info = INFO_INTERNAL_PANIC`.
fn lapack_guard(info: *mut c_int, body: impl FnOnce() -> c_int) {
    let code = catch_unwind(AssertUnwindSafe(body)).unwrap_or(INFO_INTERNAL_PANIC);
    if !info.is_null() {
        unsafe { *info = code };
    }
}

/// Runs a BLAS body; `Err(i)` is an illegal `i`-th argument. Panics are caught.
fn blas_guard(routine: &'static str, body: impl FnOnce() -> Result<(), i32>) {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => {}
        Ok(Err(arg)) => xerbla(routine, arg),
        Err(_) => xerbla(routine, 0),
    }
}

/// `C ← β·C` on the whole matrix (β = 0 writes zeros, so NaNs in `C` do not survive).
fn scale_full(mut c: MatMut<'_, f64>, beta: f64) {
    if beta == 1.0 {
        return;
    }
    for j in 0..c.ncols() {
        for i in 0..c.nrows() {
            c[(i, j)] = if beta == 0.0 { 0.0 } else { beta * c[(i, j)] };
        }
    }
}

/// `C ← β·C` on the upper (`upper = true`) or lower triangle including the diagonal.
fn scale_triangle(mut c: MatMut<'_, f64>, upper: bool, beta: f64) {
    if beta == 1.0 {
        return;
    }
    let n = c.nrows();
    for j in 0..n {
        let rows = if upper { 0..j + 1 } else { j..n };
        for i in rows {
            c[(i, j)] = if beta == 0.0 { 0.0 } else { beta * c[(i, j)] };
        }
    }
}

fn is_trans(t: u8) -> bool {
    t == b'T' || t == b'C'
}

// ---------------------------------------------------------------------------------------------
// BLAS level 3
// ---------------------------------------------------------------------------------------------

/// `C ← α·op(A)·op(B) + β·C` with `op(X) = X` (`'N'`) or `Xᵀ` (`'T'`, `'C'`); `C` is `m × n`.
///
/// # Safety
/// Reference BLAS contract: every pointer valid for the array it describes (`A` spans
/// `lda × ka`, `B` `ldb × kb`, `C` `ldc × n`), `C` not aliasing `A` or `B`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dgemm_(
    transa: *const c_char,
    transb: *const c_char,
    m: *const c_int,
    n: *const c_int,
    k: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    b: *const f64,
    ldb: *const c_int,
    beta: *const f64,
    c: *mut f64,
    ldc: *const c_int,
) {
    blas_guard("DGEMM", || unsafe {
        let ta = flag(transa).filter(|t| matches!(t, b'N' | b'T' | b'C')).ok_or(1)?;
        let tb = flag(transb).filter(|t| matches!(t, b'N' | b'T' | b'C')).ok_or(2)?;
        let m = int(m).filter(|&v| v >= 0).ok_or(3)?;
        let n = int(n).filter(|&v| v >= 0).ok_or(4)?;
        let k = int(k).filter(|&v| v >= 0).ok_or(5)?;
        let alpha = real(alpha).ok_or(6)?;
        let (nrowa, ncola) = if is_trans(ta) { (k, m) } else { (m, k) };
        let (nrowb, ncolb) = if is_trans(tb) { (n, k) } else { (k, n) };
        if missing(a, nrowa, ncola) {
            return Err(7);
        }
        let lda = int(lda).filter(|&v| v >= nrowa.max(1)).ok_or(8)?;
        if missing(b, nrowb, ncolb) {
            return Err(9);
        }
        let ldb = int(ldb).filter(|&v| v >= nrowb.max(1)).ok_or(10)?;
        let beta = real(beta).ok_or(11)?;
        if missing(c, m, n) {
            return Err(12);
        }
        let ldc = int(ldc).filter(|&v| v >= m.max(1)).ok_or(13)?;
        if m == 0 || n == 0 || ((alpha == 0.0 || k == 0) && beta == 1.0) {
            return Ok(());
        }
        let (m, n, k) = (m as usize, n as usize, k as usize);
        let mut cm = view_mut(c, m, n, ldc as usize);
        if alpha == 0.0 || k == 0 {
            scale_full(cm, beta);
            return Ok(());
        }
        let am = view(a, nrowa as usize, ncola as usize, lda as usize);
        let bm = view(b, nrowb as usize, ncolb as usize, ldb as usize);
        let opa = if is_trans(ta) { am.transpose() } else { am };
        let opb = if is_trans(tb) { bm.transpose() } else { bm };
        debug_assert!(opa.nrows() == m && opa.ncols() == k && opb.ncols() == n);
        if beta == 0.0 {
            matmul(cm.rb_mut(), Accum::Replace, opa, opb, alpha, PAR);
        } else {
            scale_full(cm.rb_mut(), beta);
            matmul(cm.rb_mut(), Accum::Add, opa, opb, alpha, PAR);
        }
        Ok(())
    })
}

/// Symmetric rank-k update of one triangle of the `n × n` matrix `C`:
/// `C ← α·A·Aᵀ + β·C` (`trans = 'N'`, `A` is `n × k`) or `C ← α·Aᵀ·A + β·C` (`'T'`/`'C'`,
/// `A` is `k × n`). Only the `uplo` triangle of `C` is read or written.
///
/// # Safety
/// Reference BLAS contract (valid pointers for the described arrays, no aliasing of `C`).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dsyrk_(
    uplo: *const c_char,
    trans: *const c_char,
    n: *const c_int,
    k: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    beta: *const f64,
    c: *mut f64,
    ldc: *const c_int,
) {
    blas_guard("DSYRK", || unsafe {
        let ul = flag(uplo).filter(|t| matches!(t, b'U' | b'L')).ok_or(1)?;
        let tr = flag(trans).filter(|t| matches!(t, b'N' | b'T' | b'C')).ok_or(2)?;
        let n = int(n).filter(|&v| v >= 0).ok_or(3)?;
        let k = int(k).filter(|&v| v >= 0).ok_or(4)?;
        let alpha = real(alpha).ok_or(5)?;
        let (nrowa, ncola) = if is_trans(tr) { (k, n) } else { (n, k) };
        if missing(a, nrowa, ncola) {
            return Err(6);
        }
        let lda = int(lda).filter(|&v| v >= nrowa.max(1)).ok_or(7)?;
        let beta = real(beta).ok_or(8)?;
        if missing(c, n, n) {
            return Err(9);
        }
        let ldc = int(ldc).filter(|&v| v >= n.max(1)).ok_or(10)?;
        if n == 0 || ((alpha == 0.0 || k == 0) && beta == 1.0) {
            return Ok(());
        }
        let upper = ul == b'U';
        let mut cm = view_mut(c, n as usize, n as usize, ldc as usize);
        scale_triangle(cm.rb_mut(), upper, beta);
        if alpha == 0.0 || k == 0 {
            return Ok(());
        }
        let am = view(a, nrowa as usize, ncola as usize, lda as usize);
        let opa = if is_trans(tr) { am.transpose() } else { am }; // n × k
        let structure = if upper { BlockStructure::TriangularUpper } else { BlockStructure::TriangularLower };
        triangular::matmul(
            cm.rb_mut(),
            structure,
            Accum::Add,
            opa,
            BlockStructure::Rectangular,
            opa.transpose(),
            BlockStructure::Rectangular,
            alpha,
            PAR,
        );
        Ok(())
    })
}

/// Symmetric rank-2k update of one triangle of the `n × n` matrix `C`:
/// `C ← α(A·Bᵀ + B·Aᵀ) + β·C` (`trans = 'N'`, `A`, `B` are `n × k`) or
/// `C ← α(Aᵀ·B + Bᵀ·A) + β·C` (`'T'`/`'C'`, `A`, `B` are `k × n`). Only the `uplo` triangle of `C`
/// is read or written.
///
/// # Safety
/// Reference BLAS contract (valid pointers for the described arrays, no aliasing of `C`).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dsyr2k_(
    uplo: *const c_char,
    trans: *const c_char,
    n: *const c_int,
    k: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    b: *const f64,
    ldb: *const c_int,
    beta: *const f64,
    c: *mut f64,
    ldc: *const c_int,
) {
    blas_guard("DSYR2K", || unsafe {
        let ul = flag(uplo).filter(|t| matches!(t, b'U' | b'L')).ok_or(1)?;
        let tr = flag(trans).filter(|t| matches!(t, b'N' | b'T' | b'C')).ok_or(2)?;
        let n = int(n).filter(|&v| v >= 0).ok_or(3)?;
        let k = int(k).filter(|&v| v >= 0).ok_or(4)?;
        let alpha = real(alpha).ok_or(5)?;
        let (nrow, ncol) = if is_trans(tr) { (k, n) } else { (n, k) };
        if missing(a, nrow, ncol) {
            return Err(6);
        }
        let lda = int(lda).filter(|&v| v >= nrow.max(1)).ok_or(7)?;
        if missing(b, nrow, ncol) {
            return Err(8);
        }
        let ldb = int(ldb).filter(|&v| v >= nrow.max(1)).ok_or(9)?;
        let beta = real(beta).ok_or(10)?;
        if missing(c, n, n) {
            return Err(11);
        }
        let ldc = int(ldc).filter(|&v| v >= n.max(1)).ok_or(12)?;
        if n == 0 || ((alpha == 0.0 || k == 0) && beta == 1.0) {
            return Ok(());
        }
        let upper = ul == b'U';
        let mut cm = view_mut(c, n as usize, n as usize, ldc as usize);
        scale_triangle(cm.rb_mut(), upper, beta);
        if alpha == 0.0 || k == 0 {
            return Ok(());
        }
        let am = view(a, nrow as usize, ncol as usize, lda as usize);
        let bm = view(b, nrow as usize, ncol as usize, ldb as usize);
        let (opa, opb) = if is_trans(tr) { (am.transpose(), bm.transpose()) } else { (am, bm) }; // n × k
        let structure = if upper { BlockStructure::TriangularUpper } else { BlockStructure::TriangularLower };
        for (x, y) in [(opa, opb), (opb, opa)] {
            triangular::matmul(
                cm.rb_mut(),
                structure,
                Accum::Add,
                x,
                BlockStructure::Rectangular,
                y.transpose(),
                BlockStructure::Rectangular,
                alpha,
                PAR,
            );
        }
        Ok(())
    })
}

// ---------------------------------------------------------------------------------------------
// Cholesky
// ---------------------------------------------------------------------------------------------

/// Cholesky factorisation in place: `A = L·Lᵀ` (`uplo = 'L'`, `L` overwrites the lower triangle)
/// or `A = Uᵀ·U` (`'U'`, `U` overwrites the upper triangle). The other triangle is not referenced.
///
/// `info = k > 0`: the leading minor of order `k` is not positive definite and the factorisation
/// could not be completed (the referenced triangle then holds a partial result).
///
/// # Safety
/// Reference LAPACK contract: `a` valid for an `lda × n` array, `info` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dpotrf_(
    uplo: *const c_char,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    info: *mut c_int,
) {
    lapack_guard(info, || unsafe {
        let Some(ul) = flag(uplo).filter(|t| matches!(t, b'U' | b'L')) else { return -1 };
        let Some(n) = int(n).filter(|&v| v >= 0) else { return -2 };
        if missing(a, n, n) {
            return -3;
        }
        let Some(lda) = int(lda).filter(|&v| v >= n.max(1)) else { return -4 };
        if n == 0 {
            return 0;
        }
        let n = n as usize;
        let am = view_mut(a, n, n, lda as usize);
        // faer factors the lower triangle; the upper triangle of A is the lower triangle of Aᵀ,
        // and A = UᵀU with U = Lᵀ. faer uses the strict upper triangle as scratch space, so the
        // factorisation runs on a contiguous copy and only the referenced triangle is written back.
        let mut target = if ul == b'L' { am } else { am.transpose_mut() };
        let mut work = Mat::<f64>::zeros(n, n);
        for j in 0..n {
            for i in j..n {
                work[(i, j)] = target[(i, j)];
            }
        }
        let mut mem = MemBuffer::new(cholesky_in_place_scratch::<f64>(n, PAR, Default::default()));
        let result = cholesky_in_place(
            work.as_mut(),
            LltRegularization::default(),
            PAR,
            MemStack::new(&mut mem),
            Default::default(),
        );
        for j in 0..n {
            for i in j..n {
                target[(i, j)] = work[(i, j)];
            }
        }
        match result {
            Ok(_) => 0,
            Err(LltError::NonPositivePivot { index }) => index as c_int + 1,
        }
    })
}

/// Solves `A·X = B` for `X` (overwriting the `n × nrhs` matrix `B`) with the Cholesky factor from
/// [`dpotrf_`] (`uplo` as used there).
///
/// # Safety
/// Reference LAPACK contract: `a` valid for `lda × n`, `b` for `ldb × nrhs`, `info` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dpotrs_(
    uplo: *const c_char,
    n: *const c_int,
    nrhs: *const c_int,
    a: *const f64,
    lda: *const c_int,
    b: *mut f64,
    ldb: *const c_int,
    info: *mut c_int,
) {
    lapack_guard(info, || unsafe {
        let Some(ul) = flag(uplo).filter(|t| matches!(t, b'U' | b'L')) else { return -1 };
        let Some(n) = int(n).filter(|&v| v >= 0) else { return -2 };
        let Some(nrhs) = int(nrhs).filter(|&v| v >= 0) else { return -3 };
        if missing(a, n, n) {
            return -4;
        }
        let Some(lda) = int(lda).filter(|&v| v >= n.max(1)) else { return -5 };
        if missing(b, n, nrhs) {
            return -6;
        }
        let Some(ldb) = int(ldb).filter(|&v| v >= n.max(1)) else { return -7 };
        if n == 0 || nrhs == 0 {
            return 0;
        }
        let (n, nrhs) = (n as usize, nrhs as usize);
        let am = view(a, n, n, lda as usize);
        let mut bm = view_mut(b, n, nrhs, ldb as usize);
        // A = L·Lᵀ: L·Y = B, then Lᵀ·X = Y.  A = Uᵀ·U: Uᵀ·Y = B, then U·X = Y.
        let lower = if ul == b'L' { am } else { am.transpose() };
        solve_lower_triangular_in_place(lower, bm.rb_mut(), PAR);
        solve_upper_triangular_in_place(lower.transpose(), bm.rb_mut(), PAR);
        0
    })
}

// ---------------------------------------------------------------------------------------------
// Symmetric eigenvalues
// ---------------------------------------------------------------------------------------------

/// Eigenvalues (`jobz = 'N'`) or eigenvalues and orthonormal eigenvectors (`'V'`) of the
/// symmetric `n × n` matrix given by its `uplo` triangle. `range = 'A'`: all; `'V'`: those in the
/// half-open interval `(vl, vu]`; `'I'`: the `il`-th through `iu`-th smallest (1-based). On exit
/// `m` is the number found, `w[0..m]` holds them in ascending order, and the columns of `Z` the
/// eigenvectors; `isuppz[2i], isuppz[2i+1]` are the first and last non-zero rows (1-based) of
/// eigenvector `i`.
///
/// Workspace: `lwork ≥ max(1, 26n)`, `liwork ≥ max(1, 10n)`; `lwork = −1` or `liwork = −1` is a
/// query that writes these sizes to `work[0]` and `iwork[0]`. `abstol` is ignored.
///
/// # Safety
/// Reference LAPACK contract for all arrays; `z` and `isuppz` are only written when `jobz = 'V'`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dsyevr_(
    jobz: *const c_char,
    range: *const c_char,
    uplo: *const c_char,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    vl: *const f64,
    vu: *const f64,
    il: *const c_int,
    iu: *const c_int,
    abstol: *const f64,
    m: *mut c_int,
    w: *mut f64,
    z: *mut f64,
    ldz: *const c_int,
    isuppz: *mut c_int,
    work: *mut f64,
    lwork: *const c_int,
    iwork: *mut c_int,
    liwork: *const c_int,
    info: *mut c_int,
) {
    let _ = abstol;
    lapack_guard(info, || unsafe {
        let Some(jz) = flag(jobz).filter(|t| matches!(t, b'N' | b'V')) else { return -1 };
        let Some(rg) = flag(range).filter(|t| matches!(t, b'A' | b'V' | b'I')) else { return -2 };
        let Some(ul) = flag(uplo).filter(|t| matches!(t, b'U' | b'L')) else { return -3 };
        let Some(n) = int(n).filter(|&v| v >= 0) else { return -4 };
        if missing(a, n, n) {
            return -5;
        }
        let Some(lda) = int(lda).filter(|&v| v >= n.max(1)) else { return -6 };
        let (mut lo, mut hi) = (0.0, 0.0);
        let (mut ilo, mut ihi) = (1, n);
        if rg == b'V' {
            let Some(l) = real(vl) else { return -7 };
            let Some(u) = real(vu) else { return -8 };
            // NaN bounds are rejected too.
            if n > 0 && (u <= l || u.is_nan() || l.is_nan()) {
                return -8;
            }
            (lo, hi) = (l, u);
        } else if rg == b'I' {
            let Some(l) = int(il).filter(|&v| v >= 1 && v <= n.max(1)) else { return -9 };
            let Some(u) = int(iu).filter(|&v| v >= n.min(l) && v <= n) else { return -10 };
            (ilo, ihi) = (l, u);
        }
        if m.is_null() {
            return -12;
        }
        if w.is_null() && n > 0 {
            return -13;
        }
        let wantz = jz == b'V';
        let Some(ldz) = int(ldz).filter(|&v| v >= 1 && (!wantz || v >= n)) else { return -15 };
        let lwmin = (26 * n).max(1);
        let liwmin = (10 * n).max(1);
        let (Some(lwork), Some(liwork)) = (int(lwork), int(liwork)) else {
            return if lwork.is_null() { -18 } else { -20 };
        };
        let query = lwork == -1 || liwork == -1;
        if work.is_null() {
            return -17;
        }
        if iwork.is_null() {
            return -19;
        }
        if lwork < lwmin && !query {
            return -18;
        }
        if liwork < liwmin && !query {
            return -20;
        }
        *work = lwmin as f64;
        *iwork = liwmin;
        if query {
            return 0;
        }
        *m = 0;
        if n == 0 {
            return 0;
        }
        let nn = n as usize;
        let am = view(a, nn, nn, lda as usize);
        // faer reads the lower triangle; the upper triangle of A is the lower triangle of Aᵀ.
        let lower = if ul == b'L' { am } else { am.transpose() };
        let mut s = Diag::<f64>::zeros(nn);
        let mut u = if wantz { Some(Mat::<f64>::zeros(nn, nn)) } else { None };
        let compute = if wantz { ComputeEigenvectors::Yes } else { ComputeEigenvectors::No };
        let mut mem = MemBuffer::new(self_adjoint_evd_scratch::<f64>(nn, compute, PAR, Default::default()));
        if self_adjoint_evd(
            lower,
            s.as_mut(),
            u.as_mut().map(|u| u.as_mut()),
            PAR,
            MemStack::new(&mut mem),
            Default::default(),
        )
        .is_err()
        {
            return 1;
        }
        let lam = s.column_vector();
        let selected: Vec<usize> = match rg {
            b'A' => (0..nn).collect(),
            b'V' => (0..nn).filter(|&i| lam[i] > lo && lam[i] <= hi).collect(),
            _ => ((ilo - 1) as usize..ihi as usize).collect(),
        };
        if !selected.is_empty() && wantz && (z.is_null() || isuppz.is_null()) {
            return if z.is_null() { -14 } else { -16 };
        }
        let wout = std::slice::from_raw_parts_mut(w, selected.len());
        for (dst, &i) in wout.iter_mut().zip(&selected) {
            *dst = lam[i];
        }
        if let Some(u) = u.as_ref().filter(|_| !selected.is_empty()) {
            let mut zm = view_mut(z, nn, selected.len(), ldz as usize);
            let supp = std::slice::from_raw_parts_mut(isuppz, 2 * selected.len());
            for (col, &i) in selected.iter().enumerate() {
                let v = u.col(i);
                let mut first = None;
                let mut last = 0;
                for r in 0..nn {
                    zm[(r, col)] = v[r];
                    if v[r] != 0.0 {
                        first.get_or_insert(r);
                        last = r;
                    }
                }
                supp[2 * col] = first.unwrap_or(0) as c_int + 1;
                supp[2 * col + 1] = last as c_int + 1;
            }
        }
        *m = selected.len() as c_int;
        0
    })
}

// ---------------------------------------------------------------------------------------------
// SVD
// ---------------------------------------------------------------------------------------------

/// Which singular vectors a job flag asks for, and where they go.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Job {
    /// none
    None,
    /// the first min(m, n) vectors, into the separate output array
    Thin,
    /// all vectors, into the separate output array
    All,
    /// the first min(m, n) vectors, overwriting `A`
    Overwrite,
}

fn job_of(c: u8) -> Option<Job> {
    match c {
        b'N' => Some(Job::None),
        b'S' => Some(Job::Thin),
        b'A' => Some(Job::All),
        b'O' => Some(Job::Overwrite),
        _ => None,
    }
}

/// Computes the SVD of the `m × n` array `a` and writes `s`, `U` (per `ju`) and `Vᵀ` (per `jv`) in
/// LAPACK layout. Dimensions and pointers must already be validated. Returns LAPACK's `info`.
unsafe fn svd_into(
    m: usize,
    n: usize,
    a: *mut f64,
    lda: usize,
    s: *mut f64,
    ju: Job,
    u: *mut f64,
    ldu: usize,
    jv: Job,
    vt: *mut f64,
    ldvt: usize,
) -> c_int {
    let mn = m.min(n);
    if mn == 0 {
        return 0;
    }
    let am = unsafe { view(a, m, n, lda) }.to_owned();
    let ucols = match ju {
        Job::None => 0,
        Job::All => m,
        Job::Thin | Job::Overwrite => mn,
    };
    let vcols = match jv {
        Job::None => 0,
        Job::All => n,
        Job::Thin | Job::Overwrite => mn,
    };
    let cu = match ju {
        Job::None => ComputeSvdVectors::No,
        Job::All => ComputeSvdVectors::Full,
        _ => ComputeSvdVectors::Thin,
    };
    let cv = match jv {
        Job::None => ComputeSvdVectors::No,
        Job::All => ComputeSvdVectors::Full,
        _ => ComputeSvdVectors::Thin,
    };
    let mut sd = Diag::<f64>::zeros(mn);
    let mut um = (ju != Job::None).then(|| Mat::<f64>::zeros(m, ucols));
    let mut vm = (jv != Job::None).then(|| Mat::<f64>::zeros(n, vcols));
    let mut mem = MemBuffer::new(svd_scratch::<f64>(m, n, cu, cv, PAR, Default::default()));
    if svd(
        am.as_ref(),
        sd.as_mut(),
        um.as_mut().map(|x| x.as_mut()),
        vm.as_mut().map(|x| x.as_mut()),
        PAR,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .is_err()
    {
        return 1;
    }
    let sout = unsafe { std::slice::from_raw_parts_mut(s, mn) };
    for (i, dst) in sout.iter_mut().enumerate() {
        *dst = sd.column_vector()[i];
    }
    if let Some(um) = um {
        let (ptr, ld) = if ju == Job::Overwrite { (a, lda) } else { (u, ldu) };
        let mut dst = unsafe { view_mut(ptr, m, ucols, ld) };
        dst.copy_from(um.as_ref());
    }
    if let Some(vm) = vm {
        let (ptr, ld) = if jv == Job::Overwrite { (a, lda) } else { (vt, ldvt) };
        let mut dst = unsafe { view_mut(ptr, vcols, n, ld) };
        dst.copy_from(vm.transpose());
    }
    0
}

/// Singular value decomposition `A = U·Σ·Vᵀ` of the `m × n` matrix `A`, singular values in
/// non-increasing order (LAPACK computes it by divide and conquer; here faer's SVD).
///
/// `jobz = 'N'`: values only. `'S'`: the first `min(m, n)` columns of `U` into `u` and rows of `Vᵀ`
/// into `vt`. `'A'`: all of `U` (`m × m`) and `Vᵀ` (`n × n`). `'O'`: like `'S'`, except that `U`
/// overwrites `A` when `m ≥ n` (then `vt` gets all of the square `Vᵀ`), and `Vᵀ` overwrites `A`
/// when `m < n` (then `u` gets the square `U`).
///
/// Workspace: LAPACK 3.12's documented minimum `lwork` (with `mx = max(m,n)`, `mn = min(m,n)`):
/// `N`: `3mn + max(mx, 7mn)`; `O`: `3mn + max(mx, 5mn² + 4mn)`; `S`: `4mn² + 7mn`;
/// `A`: `4mn² + 6mn + mx` (1 if `mn = 0`). `lwork = −1` queries it. `iwork` (`8·mn`) is not used.
///
/// # Safety
/// Reference LAPACK contract for all arrays.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dgesdd_(
    jobz: *const c_char,
    m: *const c_int,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    s: *mut f64,
    u: *mut f64,
    ldu: *const c_int,
    vt: *mut f64,
    ldvt: *const c_int,
    work: *mut f64,
    lwork: *const c_int,
    iwork: *mut c_int,
    info: *mut c_int,
) {
    lapack_guard(info, || unsafe {
        let Some(job) = flag(jobz).and_then(job_of) else { return -1 };
        let Some(m) = int(m).filter(|&v| v >= 0) else { return -2 };
        let Some(n) = int(n).filter(|&v| v >= 0) else { return -3 };
        if missing(a, m, n) {
            return -4;
        }
        let Some(lda) = int(lda).filter(|&v| v >= m.max(1)) else { return -5 };
        let mn = m.min(n);
        let mx = m.max(n);
        // Where U and Vᵀ go, and how big the separate arrays must be.
        let (ju, jv) = match job {
            Job::None => (Job::None, Job::None),
            Job::Thin => (Job::Thin, Job::Thin),
            Job::All => (Job::All, Job::All),
            Job::Overwrite if m >= n => (Job::Overwrite, Job::All),
            Job::Overwrite => (Job::All, Job::Overwrite),
        };
        let need_u = matches!(ju, Job::Thin | Job::All);
        let need_vt = matches!(jv, Job::Thin | Job::All);
        let ldu_min = if need_u { m.max(1) } else { 1 };
        let ldvt_min = match jv {
            Job::All => n.max(1),
            Job::Thin => mn.max(1),
            _ => 1,
        };
        let Some(ldu) = int(ldu).filter(|&v| v >= ldu_min) else { return -8 };
        let Some(ldvt) = int(ldvt).filter(|&v| v >= ldvt_min) else { return -10 };
        let lwmin = if mn == 0 {
            1
        } else {
            match job {
                Job::None => 3 * mn + mx.max(7 * mn),
                Job::Overwrite => 3 * mn + mx.max(5 * mn * mn + 4 * mn),
                Job::Thin => 4 * mn * mn + 7 * mn,
                Job::All => 4 * mn * mn + 6 * mn + mx,
            }
        };
        let Some(lwork) = int(lwork) else { return -12 };
        if work.is_null() {
            return -11;
        }
        let query = lwork == -1;
        if lwork < lwmin && !query {
            return -12;
        }
        if iwork.is_null() && !query && mn > 0 {
            return -13;
        }
        *work = lwmin as f64;
        if query || mn == 0 {
            return 0;
        }
        if s.is_null() {
            return -6;
        }
        if need_u && u.is_null() {
            return -7;
        }
        if need_vt && vt.is_null() {
            return -9;
        }
        svd_into(m as usize, n as usize, a, lda as usize, s, ju, u, ldu as usize, jv, vt, ldvt as usize)
    })
}

/// Singular value decomposition `A = U·Σ·Vᵀ` of the `m × n` matrix `A` (LAPACK computes it by QR
/// iteration; here faer's SVD), singular values in non-increasing order.
///
/// `jobu`: `'A'` all `m` columns of `U` into `u`; `'S'` the first `min(m, n)` into `u`; `'O'` the
/// first `min(m, n)` overwrite `A`; `'N'` none. `jobvt` likewise for the rows of `Vᵀ` (`'A'`: `n`
/// rows into `vt`). `jobu` and `jobvt` cannot both be `'O'`.
///
/// Workspace: `lwork ≥ max(1, 3·min(m,n) + max(m,n), 5·min(m,n))` (LAPACK's minimum); `lwork = −1`
/// queries it. On success `work[0]` holds the query value; LAPACK's unconverged superdiagonal in
/// `work[1..]` is not produced (faer either converges or returns `info = 1`).
///
/// # Safety
/// Reference LAPACK contract for all arrays.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dgesvd_(
    jobu: *const c_char,
    jobvt: *const c_char,
    m: *const c_int,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    s: *mut f64,
    u: *mut f64,
    ldu: *const c_int,
    vt: *mut f64,
    ldvt: *const c_int,
    work: *mut f64,
    lwork: *const c_int,
    info: *mut c_int,
) {
    lapack_guard(info, || unsafe {
        let Some(ju) = flag(jobu).and_then(job_of) else { return -1 };
        let Some(jv) = flag(jobvt).and_then(job_of).filter(|&j| !(j == Job::Overwrite && ju == Job::Overwrite)) else {
            return -2;
        };
        let Some(m) = int(m).filter(|&v| v >= 0) else { return -3 };
        let Some(n) = int(n).filter(|&v| v >= 0) else { return -4 };
        if missing(a, m, n) {
            return -5;
        }
        let Some(lda) = int(lda).filter(|&v| v >= m.max(1)) else { return -6 };
        let mn = m.min(n);
        let mx = m.max(n);
        let ldu_min = if matches!(ju, Job::Thin | Job::All) { m.max(1) } else { 1 };
        let ldvt_min = match jv {
            Job::All => n.max(1),
            Job::Thin => mn.max(1),
            _ => 1,
        };
        let Some(ldu) = int(ldu).filter(|&v| v >= ldu_min) else { return -9 };
        let Some(ldvt) = int(ldvt).filter(|&v| v >= ldvt_min) else { return -11 };
        let lwmin = if mn == 0 { 1 } else { (3 * mn + mx).max(5 * mn) };
        let Some(lwork) = int(lwork) else { return -13 };
        if work.is_null() {
            return -12;
        }
        let query = lwork == -1;
        if lwork < lwmin && !query {
            return -13;
        }
        *work = lwmin as f64;
        if query || mn == 0 {
            return 0;
        }
        if s.is_null() {
            return -7;
        }
        if matches!(ju, Job::Thin | Job::All) && u.is_null() {
            return -8;
        }
        if matches!(jv, Job::Thin | Job::All) && vt.is_null() {
            return -10;
        }
        svd_into(m as usize, n as usize, a, lda as usize, s, ju, u, ldu as usize, jv, vt, ldvt as usize)
    })
}
