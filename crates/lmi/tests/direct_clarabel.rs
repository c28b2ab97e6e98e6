//! A crate that uses Clarabel's SDP support directly, without going through `odsmc_lmi::Problem`,
//! still links the BLAS/LAPACK routines of `odsmc_lmi::lapack`, as long as it mentions the crate.
//! A 5×5 PSD cone makes Clarabel take its BLAS/LAPACK path: it handles cones up to 3×3 with its
//! own code.
//!
//! Problem: `min trace X s.t. X ⪰ C, X ⪰ 0` for a symmetric `C`. Every feasible `X` has
//! `v_iᵀXv_i ≥ max(λ_i, 0)` on the eigenvectors of `C`, and `X = C₊` attains it, so the optimum is
//! `Σ max(λ_i(C), 0)`: checked to 1e-6 against faer's eigenvalues.
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use faer::{Mat, Side};
use odsmc_lmi as _;

#[test]
fn clarabel_sdp_runs_on_the_rust_lapack() {
    let n = 5;
    // a fixed indefinite symmetric matrix: a shifted tridiagonal one
    let c = Mat::from_fn(n, n, |i, j| {
        if i == j {
            i as f64 - 1.5
        } else if i.abs_diff(j) == 1 {
            0.7
        } else {
            0.0
        }
    });
    let nvec = n * (n + 1) / 2;
    // x = svec(X); s₁ = svec(X − C) ∈ PSD, s₂ = svec(X) ∈ PSD: A = [−I; −I], b = [−svec(C); 0]
    let sqrt2 = std::f64::consts::SQRT_2;
    let (mut q, mut b) = (vec![0.0; nvec], vec![0.0; 2 * nvec]);
    let mut k = 0;
    for j in 0..n {
        for i in 0..=j {
            q[k] = if i == j { 1.0 } else { 0.0 };
            b[k] = -if i == j { c[(i, i)] } else { c[(i, j)] * sqrt2 };
            k += 1;
        }
    }
    let colptr: Vec<usize> = (0..=nvec).map(|k| 2 * k).collect();
    let rowval: Vec<usize> = (0..nvec).flat_map(|k| [k, nvec + k]).collect();
    let a = CscMatrix::new(2 * nvec, nvec, colptr, rowval, vec![-1.0; 2 * nvec]);
    let p = CscMatrix::<f64>::zeros((nvec, nvec));
    let settings = DefaultSettingsBuilder::default().verbose(false).build().unwrap();
    let mut solver = DefaultSolver::new(
        &p,
        &q,
        &a,
        &b,
        &[SupportedConeT::PSDTriangleConeT(n), SupportedConeT::PSDTriangleConeT(n)],
        settings,
    )
    .unwrap();
    solver.solve();
    assert_eq!(solver.solution.status, SolverStatus::Solved);
    let ev = c.self_adjoint_eigenvalues(Side::Lower).unwrap();
    assert!(ev[0] < 0.0 && ev[n - 1] > 0.0, "C should be indefinite");
    let expected: f64 = c.self_adjoint_eigenvalues(Side::Lower).unwrap().iter().map(|l| l.max(0.0)).sum();
    assert!(
        (solver.solution.obj_val - expected).abs() <= 1e-6 * (1.0 + expected),
        "{} vs {expected}",
        solver.solution.obj_val
    );
}
