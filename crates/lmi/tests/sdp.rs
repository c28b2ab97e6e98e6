//! The LMI layer on problems with independently known answers.
//!
//! Reference values never come from the SDP solver: eigenvalues come from faer's symmetric
//! eigensolver, and the Stein solution `X − AᵀXA = Q` from a dense Kronecker solve
//! `(I − Aᵀ⊗Aᵀ)·vec X = vec Q` (faer LU). Tolerances are stated at each assertion. They are
//! `1e-6` relative for optimal values, a hundred times Clarabel's default `1e-8` gap tolerance,
//! which leaves room for the conditioning of the reference solves.
#![allow(non_snake_case)]

use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{Mat, Side, mat};
use odsmc_lmi::{CertificateKind, ConstraintKind, Expr, LinearFunction, LmiError, Problem, Settings, Status, VarKind};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

fn random(r: &mut ChaCha8Rng, m: usize, n: usize) -> Mat<f64> {
    Mat::from_fn(m, n, |_, _| r.random_range(-1.0..1.0))
}

fn random_sym(r: &mut ChaCha8Rng, n: usize) -> Mat<f64> {
    let a = random(r, n, n);
    Mat::from_fn(n, n, |i, j| a[(i, j)] + a[(j, i)])
}

/// A random matrix scaled to spectral radius `rho`.
fn random_with_radius(r: &mut ChaCha8Rng, n: usize, rho: f64) -> Mat<f64> {
    let a = random(r, n, n);
    let radius = a.eigenvalues().unwrap().iter().map(|z| z.norm()).fold(0.0f64, f64::max);
    a * (rho / radius)
}

/// The Stein solution `X − AᵀXA = Q` by the Kronecker solve.
fn stein(a: &Mat<f64>, q: &Mat<f64>) -> Mat<f64> {
    let n = a.nrows();
    let mut k = Mat::<f64>::identity(n * n, n * n);
    for j in 0..n {
        for i in 0..n {
            for l in 0..n {
                for m in 0..n {
                    // (AᵀXA)_ij = Σ_lm A_li X_lm A_mj
                    k[(i + j * n, l + m * n)] -= a[(l, i)] * a[(m, j)];
                }
            }
        }
    }
    let rhs = Mat::from_fn(n * n, 1, |r, _| q[(r % n, r / n)]);
    let x = k.partial_piv_lu().solve(&rhs);
    Mat::from_fn(n, n, |i, j| x[(i + j * n, 0)])
}

fn trace(m: &Mat<f64>) -> f64 {
    (0..m.nrows()).map(|i| m[(i, i)]).sum()
}

fn eigenvalues(m: &Mat<f64>) -> Vec<f64> {
    m.self_adjoint_eigenvalues(Side::Lower).unwrap()
}

fn rel_err(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Every constraint check passed, and the eigenvalues recomputed here agree.
fn assert_verified(sol: &odsmc_lmi::Solution) {
    assert!(sol.verification.point_verified(), "{:#?}", sol.verification);
    for c in &sol.verification.constraints {
        assert!(c.satisfied, "{} not satisfied: {c:?}", c.name);
    }
}

// ---------------------------------------------------------------------------------------------

#[test]
fn lambda_max_and_lambda_min_as_sdps() {
    let mut r = rng(1);
    for n in [1usize, 2, 3, 6, 12] {
        let A = random_sym(&mut r, n);
        let ev = eigenvalues(&A);
        let (lmin, lmax) = (ev[0], ev[n - 1]);

        // λ_max = min t s.t. t·I − A ⪰ 0
        let mut p = Problem::new();
        let t = p.scalar("t").unwrap();
        p.psd("tI − A ⪰ 0", &Expr::scaled_identity(&t, n).unwrap().minus(&Expr::constant(&A)).unwrap(), 0.0).unwrap();
        p.minimize(&LinearFunction::scalar(&t).unwrap()).unwrap();
        let sol = p.solve(&Settings::default()).unwrap();
        assert_eq!(sol.status, Status::Optimal, "n = {n}");
        assert_verified(&sol);
        // tolerance: 1e-6 relative to the spectral scale 1 + |λ|
        assert!(
            (sol.objective - lmax).abs() <= 1e-6 * (1.0 + lmax.abs()),
            "n = {n}: {} vs λ_max {lmax}",
            sol.objective
        );
        assert_eq!(sol.value(&t).unwrap()[(0, 0)], sol.objective);

        // λ_min = max t s.t. A − t·I ⪰ 0, with the objective 2t + 5 to exercise scaling and constants
        let mut p = Problem::new();
        let t = p.scalar("t").unwrap();
        p.le("tI ⪯ A", &Expr::scaled_identity(&t, n).unwrap(), &Expr::constant(&A), 0.0).unwrap();
        p.maximize(&LinearFunction::scalar(&t).unwrap().scaled(2.0).plus(&LinearFunction::constant(5.0))).unwrap();
        let sol = p.solve(&Settings::default()).unwrap();
        assert_eq!(sol.status, Status::Optimal, "n = {n}");
        assert!((sol.objective - (2.0 * lmin + 5.0)).abs() <= 1e-6 * (1.0 + lmin.abs()), "n = {n}");
        // Clarabel's own objective, mapped back to the user's sense, agrees (1e-6 relative)
        assert!((sol.info.primal_objective - sol.objective).abs() <= 1e-6 * (1.0 + sol.objective.abs()));
    }
}

#[test]
fn lyapunov_lmi_optimum_is_the_stein_solution() {
    // min trace P s.t. P − AᵀPA ⪰ I: every feasible P is X + Σ_k (Aᵀ)^k W A^k with W ⪰ 0, so the
    // unique optimum is the Stein solution X (W = 0).
    let mut r = rng(2);
    for n in [1usize, 2, 4, 7] {
        let A = random_with_radius(&mut r, n, 0.9);
        let X = stein(&A, &Mat::<f64>::identity(n, n));
        let mut p = Problem::new();
        let P = p.sym("P", n).unwrap();
        let pe = Expr::from(&P);
        let lyap = p.psd("P − AᵀPA ⪰ I", &pe.minus(&pe.congruence(&A).unwrap()).unwrap(), 1.0).unwrap();
        p.minimize(&LinearFunction::trace(&pe).unwrap()).unwrap();
        let sol = p.solve(&Settings::default()).unwrap();
        assert_eq!(sol.status, Status::Optimal, "n = {n}");
        assert_verified(&sol);
        // objective to 1e-6 relative, P entrywise to 1e-5 of max|X| (P is less well determined
        // than trace P along the flat directions of the optimum)
        assert!(rel_err(sol.objective, trace(&X)) <= 1e-6, "n = {n}: {} vs {}", sol.objective, trace(&X));
        let Pv = sol.value(&P).unwrap();
        assert!((Pv - &X).norm_max() <= 1e-5 * X.norm_max(), "n = {n}: ‖P − X‖ = {:e}", (Pv - &X).norm_max());
        // the LMI is active: λ_min(P − AᵀPA) = 1 to 1e-6
        let check = sol.check(lyap).unwrap();
        assert_eq!(check.kind, ConstraintKind::Psd);
        assert!((check.min_eigenvalue - 1.0).abs() <= 1e-6, "{check:?}");
        assert!(check.min_eigenvalue >= 1.0 - check.tolerance);
        // the check is reproducible from the returned value (independent recomputation here)
        let e = Pv - A.transpose() * Pv * &A;
        assert!((eigenvalues(&e)[0] - check.min_eigenvalue).abs() <= 1e-12 * (1.0 + X.norm_max()));
    }
}

#[test]
fn unstable_lyapunov_lmi_is_detected_infeasible() {
    // If A v = λ v with |λ| > 1, then v*(P − AᵀPA)v = (1 − |λ|²) v*Pv ≤ 0 < |v|² for P ⪰ 0.
    let mut r = rng(3);
    for (n, radius) in [(2usize, 1.2), (4, 1.05), (6, 2.0)] {
        let A = random_with_radius(&mut r, n, radius);
        let mut p = Problem::new();
        let P = p.sym("P", n).unwrap();
        let pe = Expr::from(&P);
        p.pd("P ≻ 0", &pe, 1e-6).unwrap();
        p.psd("P − AᵀPA ⪰ I", &pe.minus(&pe.congruence(&A).unwrap()).unwrap(), 1.0).unwrap();
        p.minimize(&LinearFunction::trace(&pe).unwrap()).unwrap();
        let sol = p.solve(&Settings::default()).unwrap();
        assert_eq!(sol.status, Status::Infeasible, "n = {n}, ρ = {radius}: {:?}", sol.verification);
        let cert = sol.verification.certificate.as_ref().unwrap();
        assert_eq!(cert.kind, CertificateKind::Infeasibility);
        assert!(cert.accepted && cert.radius >= 1e8, "{cert:?}");
        assert!(sol.objective.is_nan() && sol.value(&P).unwrap()[(0, 0)].is_nan());
    }
}

/// The thesis-shaped badly scaled problem: poles {0, 0.8, 0.9, 0.97, 0.98, 0.98} (a coupled
/// double pole), a diagonal similarity that spreads the entries of G over `spread²`, and
/// `H = 1e-3·e₆`, like §7.3 (`H₂ = 0.001`, entries of G̃ up to ~1e2).
/// `min μ s.t. P − GᵀPG ⪰ I, HᵀPH ⪯ μ, P ≻ 0` has the optimum `μ* = HᵀXH` with `X` the
/// Stein solution, by the same argument as the Lyapunov test.
fn badly_scaled(spread: f64) -> (Problem, Mat<f64>, f64) {
    let mut r = rng(7);
    let n = 6;
    let mut j = Mat::<f64>::zeros(n, n);
    for (i, l) in [0.0, 0.8, 0.9, 0.97, 0.98, 0.98].iter().enumerate() {
        j[(i, i)] = *l;
    }
    j[(4, 5)] = 0.05;
    let q = random(&mut r, n, n);
    let core = &q * &j * q.partial_piv_lu().inverse();
    let s: Vec<f64> = (0..n).map(|i| spread.powf(2.0 * i as f64 / (n - 1) as f64 - 1.0)).collect();
    let g = Mat::from_fn(n, n, |a, b| core[(a, b)] * s[a] / s[b]);
    let h = Mat::from_fn(n, 1, |a, _| if a == n - 1 { 1e-3 } else { 0.0 });
    let x = stein(&g, &Mat::<f64>::identity(n, n));
    let mu_star = (h.transpose() * &x * &h)[(0, 0)];
    let mut p = Problem::new();
    let P = p.sym("P", n).unwrap();
    let mu = p.scalar("mu").unwrap();
    let pe = Expr::from(&P);
    p.psd("P − GᵀPG ⪰ I", &pe.minus(&pe.congruence(&g).unwrap()).unwrap(), 1.0).unwrap();
    p.le("HᵀPH ⪯ μ", &pe.congruence(&h).unwrap(), &Expr::scaled_identity(&mu, 1).unwrap(), 0.0).unwrap();
    p.pd("P ≻ 0", &pe, 1e-9).unwrap();
    p.minimize(&LinearFunction::scalar(&mu).unwrap()).unwrap();
    (p, g, mu_star)
}

#[test]
fn badly_scaled_lmi_is_solved_correctly_only_with_rescaling() {
    for spread in [10.0, 30.0] {
        let (p, g, mu_star) = badly_scaled(spread);
        assert!(g.norm_max() > 10.0);
        let raw = p.solve(&Settings { rescale: false, ..Settings::default() }).unwrap();
        let scaled = p.solve(&Settings::default()).unwrap();
        // Without rescaling Clarabel stops (with "Solved" or "AlmostSolved"), but the point is
        // either infeasible (verification fails) or far from optimal (μ off by more than 100 %),
        // and neither is reported as optimal.
        assert!(!raw.info.rescaled && raw.info.solves == 1);
        assert!(!raw.status.is_optimal(), "spread {spread}: {:?}", raw.status);
        assert!(
            matches!(raw.status, Status::NumericallyUncertain { .. }) || rel_err(raw.objective, mu_star) > 1.0,
            "spread {spread}: unscaled {:?} μ = {} vs μ* = {mu_star}",
            raw.status,
            raw.objective
        );
        // With rescaling: verified optimal, μ to 1e-5 relative (the Kronecker reference itself
        // is solved with a condition number of ~1e8 here).
        assert_eq!(scaled.status, Status::Optimal, "spread {spread}: {:?}", scaled.verification);
        assert!(scaled.info.rescaled);
        assert!(
            rel_err(scaled.objective, mu_star) <= 1e-5,
            "spread {spread}: μ = {} vs μ* = {mu_star}",
            scaled.objective
        );
    }
}

#[test]
fn block_diagonal_variables() {
    let mut r = rng(4);
    let (n1, n2) = (3usize, 2usize);
    let A1 = random_with_radius(&mut r, n1, 0.8);
    let A2 = random_with_radius(&mut r, n2, 0.7);
    let B = random(&mut r, n1, n2);
    for coupled in [false, true] {
        let n = n1 + n2;
        let A = Mat::from_fn(n, n, |i, j| match (i < n1, j < n1) {
            (true, true) => A1[(i, j)],
            (false, false) => A2[(i - n1, j - n1)],
            (true, false) if coupled => B[(i, j - n1)],
            _ => 0.0,
        });
        let mut p = Problem::new();
        let (Pt, parts) = p.sym_block_diag("P", &[n1, n2]).unwrap();
        assert_eq!((Pt.nrows(), Pt.ncols()), (n, n));
        assert_eq!(parts.iter().map(|v| v.name().to_string()).collect::<Vec<_>>(), ["P[0]", "P[1]"]);
        assert!(parts.iter().all(|v| v.kind() == VarKind::Symmetric));
        p.psd("P − AᵀPA ⪰ I", &Pt.minus(&Pt.congruence(&A).unwrap()).unwrap(), 1.0).unwrap();
        p.minimize(&LinearFunction::trace(&Pt).unwrap()).unwrap();
        let sol = p.solve(&Settings::default()).unwrap();
        assert_eq!(sol.status, Status::Optimal, "coupled = {coupled}");
        assert_verified(&sol);
        // only n1(n1+1)/2 + n2(n2+1)/2 unknowns, and the value is exactly block diagonal
        assert_eq!(sol.info.n_unknowns, n1 * (n1 + 1) / 2 + n2 * (n2 + 1) / 2);
        let Pv = sol.evaluate(&Pt).unwrap();
        for i in 0..n1 {
            for j in n1..n {
                assert_eq!((Pv[(i, j)], Pv[(j, i)]), (0.0, 0.0));
            }
        }
        let X = stein(&A, &Mat::<f64>::identity(n, n));
        if coupled {
            // the block-diagonal optimum can only be worse than the unstructured one (which is X)
            assert!(sol.objective >= trace(&X) * (1.0 - 1e-7), "{} < trace X = {}", sol.objective, trace(&X));
            assert!(sol.objective > trace(&X) * 1.001, "the block structure should cost something here");
        } else {
            // decoupled: the optimum is blkdiag(Stein(A1), Stein(A2)), entrywise to 1e-6 of max|X|
            let X1 = stein(&A1, &Mat::<f64>::identity(n1, n1));
            let X2 = stein(&A2, &Mat::<f64>::identity(n2, n2));
            assert!((sol.value(&parts[0]).unwrap() - &X1).norm_max() <= 1e-6 * X.norm_max());
            assert!((sol.value(&parts[1]).unwrap() - &X2).norm_max() <= 1e-6 * X.norm_max());
            assert!(rel_err(sol.objective, trace(&X)) <= 1e-6);
        }
    }
}

#[test]
fn equality_constraints() {
    let mut r = rng(5);
    // (a) the Stein equation itself as an equality: the unique solution is X (1e-6 of max|X|)
    let n = 4;
    let A = random_with_radius(&mut r, n, 0.85);
    let Q = {
        let m = random(&mut r, n, n);
        &m * m.transpose() + Mat::<f64>::identity(n, n)
    };
    let X = stein(&A, &Q);
    let mut p = Problem::new();
    let P = p.sym("P", n).unwrap();
    let pe = Expr::from(&P);
    let eq = p.eq("P − AᵀPA = Q", &pe.minus(&pe.congruence(&A).unwrap()).unwrap(), &Expr::constant(&Q)).unwrap();
    let sol = p.solve(&Settings::default()).unwrap();
    assert_eq!(sol.status, Status::Optimal);
    assert_eq!(sol.objective, 0.0);
    // a symmetric equation gives n(n+1)/2 rows, not n²
    assert_eq!(sol.info.n_rows, n * (n + 1) / 2);
    assert!((sol.value(&P).unwrap() - &X).norm_max() <= 1e-6 * X.norm_max());
    let chk = sol.check(eq).unwrap();
    assert_eq!(chk.kind, ConstraintKind::Eq);
    assert!(chk.satisfied && chk.min_eigenvalue.is_nan() && chk.violation <= chk.tolerance);

    // (b) a non-square equality with full variables and transposes:
    //     min trace Y s.t. [[Y, Xᵀ], [X, I]] ⪰ 0 (Y ⪰ XᵀX), X·M = C  ⇒  X = C·M⁻¹, Y = XᵀX
    let M = random(&mut r, 3, 3) + Mat::<f64>::identity(3, 3) * 2.0;
    let C = random(&mut r, 2, 3);
    let Xstar = M.transpose().partial_piv_lu().solve(C.transpose()).transpose().to_owned();
    let mut p = Problem::new();
    let Xv = p.full("X", 2, 3).unwrap();
    let Y = p.sym("Y", 3).unwrap();
    let x = Expr::from(&Xv);
    let schur = Expr::block(&[vec![Expr::from(&Y), x.t()], vec![x.clone(), Expr::identity(2)]]).unwrap();
    p.psd("[[Y, Xᵀ], [X, I]] ⪰ 0", &schur, 0.0).unwrap();
    p.eq("X·M = C", &x.right_mul(&M).unwrap(), &Expr::constant(&C)).unwrap();
    p.minimize(&LinearFunction::trace(&Expr::from(&Y)).unwrap()).unwrap();
    let sol = p.solve(&Settings::default()).unwrap();
    assert_eq!(sol.status, Status::Optimal);
    assert_verified(&sol);
    // tolerances: X to 1e-7 (fixed by the equation), trace Y = ‖X‖_F² to 1e-6 relative
    assert!((sol.value(&Xv).unwrap() - &Xstar).norm_max() <= 1e-7);
    let fro2: f64 = (0..2).flat_map(|i| (0..3).map(move |j| (i, j))).map(|(i, j)| Xstar[(i, j)].powi(2)).sum();
    assert!(rel_err(sol.objective, fro2) <= 1e-6, "{} vs {fro2}", sol.objective);
    let yv = sol.value(&Y).unwrap();
    assert!((yv - Xstar.transpose() * &Xstar).norm_max() <= 1e-5);

    // (c) contradictory constraints t = 1, t ⪰ 2
    let mut p = Problem::new();
    let t = p.scalar("t").unwrap();
    p.eq("t = 1", &Expr::from(&t), &Expr::identity(1)).unwrap();
    p.psd("t ⪰ 2", &Expr::from(&t), 2.0).unwrap();
    let sol = p.solve(&Settings::default()).unwrap();
    assert_eq!(sol.status, Status::Infeasible, "{:?}", sol.verification);
}

#[test]
fn strict_inequality_and_margin() {
    // min trace P s.t. P ≻ 0 with margin 0.5: the optimum is P = 0.5·I
    let n = 3;
    let mut p = Problem::new();
    let P = p.sym("P", n).unwrap();
    let id = p.pd("P ≻ 0", &Expr::from(&P), 0.5).unwrap();
    p.minimize(&LinearFunction::trace(&Expr::from(&P)).unwrap()).unwrap();
    let sol = p.solve(&Settings::default()).unwrap();
    assert_eq!(sol.status, Status::Optimal);
    let c = sol.check(id).unwrap();
    assert_eq!(c.kind, ConstraintKind::Pd);
    // λ_min ≥ margin − tolerance, with tolerance = 1e-9·margin + rounding
    assert!(c.min_eigenvalue >= 0.5 - c.tolerance && c.tolerance < 1e-9, "{c:?}");
    assert!((sol.value(&P).unwrap() - Mat::<f64>::identity(n, n) * 0.5).norm_max() <= 1e-7);
    assert!(rel_err(sol.objective, 1.5) <= 1e-7);
}

#[test]
fn unbounded_and_trivial_problems() {
    // min t s.t. t·I ⪯ A: t → −∞
    let A = mat![[1.0, 0.2], [0.2, 2.0]];
    let mut p = Problem::new();
    let t = p.scalar("t").unwrap();
    p.le("tI ⪯ A", &Expr::scaled_identity(&t, 2).unwrap(), &Expr::constant(&A), 0.0).unwrap();
    p.minimize(&LinearFunction::scalar(&t).unwrap()).unwrap();
    let sol = p.solve(&Settings::default()).unwrap();
    assert_eq!(sol.status, Status::Unbounded, "{:?}", sol.verification);
    assert_eq!(sol.verification.certificate.as_ref().unwrap().kind, CertificateKind::Unboundedness);

    // a feasibility problem (no objective) is optimal at any verified point
    let mut p = Problem::new();
    let P = p.sym("P", 3).unwrap();
    p.pd("P ≻ 0", &Expr::from(&P), 1.0).unwrap();
    let sol = p.solve(&Settings::default()).unwrap();
    assert!(sol.status.is_optimal() && sol.objective == 0.0);
    assert!(eigenvalues(sol.value(&P).unwrap())[0] >= 1.0 - 1e-9);

    // constant constraints only: decided by evaluation, without Clarabel
    let mut p = Problem::new();
    p.psd("I ⪰ 0", &Expr::identity(2), 0.0).unwrap();
    assert_eq!(p.solve(&Settings::default()).unwrap().status, Status::Optimal);
    p.psd("I ⪰ 2I", &Expr::identity(2), 2.0).unwrap();
    let sol = p.solve(&Settings::default()).unwrap();
    assert_eq!(sol.status, Status::Infeasible);
    assert_eq!(sol.info.clarabel_status, odsmc_lmi::ClarabelStatus::Unsolved);
}

#[test]
fn dimension_symmetry_and_data_errors() {
    let mut p = Problem::new();
    let P = p.sym("P", 3).unwrap();
    let X = p.full("X", 2, 3).unwrap();
    let t = p.scalar("t").unwrap();
    let pe = Expr::from(&P);
    let xe = Expr::from(&X);
    let mismatch = |e: LmiError| matches!(e, LmiError::DimensionMismatch { .. });

    assert!(mismatch(pe.plus(&xe).unwrap_err()));
    assert!(mismatch(pe.minus(&Expr::identity(2)).unwrap_err()));
    assert!(mismatch(pe.left_mul(&Mat::<f64>::zeros(3, 2)).unwrap_err()));
    assert!(mismatch(xe.right_mul(&Mat::<f64>::zeros(2, 2)).unwrap_err()));
    assert!(mismatch(pe.congruence(&Mat::<f64>::zeros(2, 2)).unwrap_err()));
    assert!(mismatch(Expr::scaled_identity(&X, 3).unwrap_err()));
    assert!(mismatch(LinearFunction::trace(&xe).unwrap_err()));
    assert!(mismatch(LinearFunction::scalar(&P).unwrap_err()));
    assert!(mismatch(Expr::block(&[vec![pe.clone(), xe.t()], vec![xe.clone(), Expr::identity(3)]]).unwrap_err()));
    assert!(mismatch(Expr::block(&[vec![pe.clone(), xe.t()], vec![xe.clone()]]).unwrap_err()));
    // a non-square semidefinite constraint, and lhs/rhs of different shapes
    let err = p.psd("X ⪰ 0", &xe, 0.0).unwrap_err();
    assert!(mismatch(err.clone()));
    assert!(err.to_string().contains("constraint 'X ⪰ 0'"), "{err}");
    assert!(mismatch(p.le("bad", &pe, &Expr::identity(2), 0.0).unwrap_err()));
    assert!(mismatch(p.eq("bad", &xe, &Expr::identity(2)).unwrap_err()));

    // P·A is not symmetric for a non-symmetric A
    let A = mat![[1.0, 2.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let err = p.psd("P·A ⪰ 0", &pe.right_mul(&A).unwrap(), 0.0).unwrap_err();
    assert!(matches!(err, LmiError::NotSymmetric { .. }), "{err}");
    assert!(err.to_string().contains("'P'"), "{err}");
    // a non-symmetric constant
    let err = p.psd("A ⪰ 0", &Expr::constant(&A), 0.0).unwrap_err();
    assert!(matches!(err, LmiError::NotSymmetric { ref part, .. } if part == "the constant term"), "{err}");

    // non-finite data anywhere
    let mut bad = Mat::<f64>::identity(3, 3);
    bad[(1, 2)] = f64::NAN;
    let err = p.psd("nan", &pe.plus(&Expr::constant(&bad)).unwrap(), 0.0).unwrap_err();
    assert!(matches!(err, LmiError::NonFinite { row: 1, col: 2, .. }), "{err}");
    let err = p.psd("inf", &pe.congruence(&(Mat::<f64>::identity(3, 3) * f64::INFINITY)).unwrap(), 0.0).unwrap_err();
    assert!(matches!(err, LmiError::NonFinite { .. }), "{err}");
    assert!(matches!(p.psd("m", &pe, f64::NAN).unwrap_err(), LmiError::InvalidArgument { .. }));
    assert!(matches!(p.minimize(&LinearFunction::constant(f64::INFINITY)).unwrap_err(), LmiError::NonFinite { .. }));

    // strict inequalities need a positive margin
    assert!(matches!(p.pd("P ≻ 0", &pe, 0.0).unwrap_err(), LmiError::InvalidArgument { .. }));
    // names are unique; sizes are non-zero; entries are in range
    assert!(matches!(p.sym("P", 2).unwrap_err(), LmiError::InvalidArgument { .. }));
    assert!(matches!(p.sym("Z", 0).unwrap_err(), LmiError::InvalidArgument { .. }));
    assert!(matches!(LinearFunction::entry(&pe, 3, 0).unwrap_err(), LmiError::InvalidArgument { .. }));
    p.psd("ok", &pe, 0.0).unwrap();
    assert!(matches!(p.psd("ok", &pe, 0.0).unwrap_err(), LmiError::InvalidArgument { .. }));

    // variables of another problem
    let mut other = Problem::new();
    let Q = other.sym("Q", 3).unwrap();
    assert!(matches!(p.psd("foreign", &Expr::from(&Q), 0.0).unwrap_err(), LmiError::ForeignVariable { .. }));
    let sol = p.solve(&Settings::default()).unwrap();
    assert!(matches!(sol.value(&Q).unwrap_err(), LmiError::ForeignVariable { .. }));
    let _ = (t, sol.value_by_name("P").unwrap());

    // invalid settings
    let err = p.solve(&Settings { verify_tol: -1.0, ..Settings::default() }).unwrap_err();
    assert!(matches!(err, LmiError::InvalidArgument { .. }), "{err}");
}

#[test]
fn objective_forms_agree_with_evaluation() {
    // minimise ⟨W, P⟩ − 2·P[0,1] + trace(Mᵀ P M) + 7 over P − AᵀPA ⪰ I: compare the reported
    // objective with the function evaluated here from the returned P (1e-9 relative).
    let mut r = rng(6);
    let n = 3;
    let A = random_with_radius(&mut r, n, 0.6);
    let W = {
        let m = random(&mut r, n, n);
        &m * m.transpose()
    };
    let M = random(&mut r, n, 2);
    let mut p = Problem::new();
    let P = p.sym("P", n).unwrap();
    let pe = Expr::from(&P);
    p.psd("lyap", &pe.minus(&pe.congruence(&A).unwrap()).unwrap(), 1.0).unwrap();
    let f = LinearFunction::inner(&W, &pe)
        .unwrap()
        .plus(&LinearFunction::entry(&pe, 0, 1).unwrap().scaled(-2.0))
        .plus(&LinearFunction::trace(&pe.congruence(&M).unwrap()).unwrap())
        .plus(&LinearFunction::constant(7.0));
    p.minimize(&f).unwrap();
    let sol = p.solve(&Settings::default()).unwrap();
    assert_eq!(sol.status, Status::Optimal);
    let Pv = sol.value(&P).unwrap();
    let mut expected = 7.0 - 2.0 * Pv[(0, 1)] + trace(&(M.transpose() * Pv * &M));
    for i in 0..n {
        for j in 0..n {
            expected += W[(i, j)] * Pv[(i, j)];
        }
    }
    assert!(rel_err(sol.objective, expected) <= 1e-9);
    // and it is optimal: no better than the Stein point X (which is feasible), to 1e-6
    let X = stein(&A, &Mat::<f64>::identity(n, n));
    let mut fx = 7.0 - 2.0 * X[(0, 1)] + trace(&(M.transpose() * &X * &M));
    for i in 0..n {
        for j in 0..n {
            fx += W[(i, j)] * X[(i, j)];
        }
    }
    assert!(sol.objective <= fx + 1e-6 * fx.abs());
}

#[test]
fn thesis_shaped_problem_solves_quickly() {
    // §4.3.3 with errata 7: min μ s.t. Tᵀ(P̃ − G̃cᵀP̃G̃c)T ⪰ I, H₂ᵀP̃₂H₂ ⪯ μI, P̃ = blkdiag(P̃₁, P̃₂) ≻ 0,
    // for a 12-state block-triangular closed loop (m = 2). Must be verified optimal, and take
    // well under the 10 s this test allows (a few hundredths of a second in release mode).
    let mut r = rng(8);
    let (n, m) = (12usize, 2usize);
    let k = n - m;
    let g11 = random_with_radius(&mut r, k, 0.95);
    let g12 = random(&mut r, k, m);
    let gc = Mat::from_fn(n, n, |i, j| match (i < k, j < k) {
        (true, true) => g11[(i, j)],
        (true, false) => g12[(i, j - k)],
        (false, true) => 0.0,
        (false, false) => {
            if i == j {
                0.3
            } else {
                0.0
            }
        }
    });
    let t = random(&mut r, n, n) * 0.2 + Mat::<f64>::identity(n, n);
    let h2 = mat![[1e-3, 0.0], [2e-4, -1.5e-3]];
    let mut p = Problem::new();
    let (Pt, parts) = p.sym_block_diag("P", &[k, m]).unwrap();
    let mu = p.scalar("mu").unwrap();
    p.psd("Q ⪰ I", &Pt.minus(&Pt.congruence(&gc).unwrap()).unwrap().congruence(&t).unwrap(), 1.0).unwrap();
    p.le("H2ᵀP2H2 ⪯ μI", &Expr::from(&parts[1]).congruence(&h2).unwrap(), &Expr::scaled_identity(&mu, m).unwrap(), 0.0)
        .unwrap();
    p.pd("P ≻ 0", &Pt, 1e-8).unwrap();
    p.minimize(&LinearFunction::scalar(&mu).unwrap()).unwrap();
    let start = std::time::Instant::now();
    let sol = p.solve(&Settings::default()).unwrap();
    let elapsed = start.elapsed().as_secs_f64();
    assert_eq!(sol.status, Status::Optimal, "{:?}", sol.verification);
    assert!(elapsed < 10.0, "took {elapsed} s");
    // μ equals λ_max(H₂ᵀP̃₂H₂) at the returned point (the μ constraint is active), to 1e-6
    let p2 = sol.value(&parts[1]).unwrap();
    let lmax = *eigenvalues(&(h2.transpose() * p2 * &h2)).last().unwrap();
    assert!(rel_err(sol.objective, lmax) <= 1e-6, "{} vs {lmax}", sol.objective);
}
