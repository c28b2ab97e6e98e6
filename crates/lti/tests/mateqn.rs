//! Stein (discrete Lyapunov) and discrete Riccati equations: residuals on seeded random systems,
//! comparisons with independent methods (Kronecker solve, fixed-point iterations), and the
//! cheap-control Riccati equation (4.2.7) of §4.4.2.

use odsmc_lti::linalg::{EPS, eigenvalues, frobenius, max_abs, max_abs_diff, max_eig_sym, min_eig_sym};
use odsmc_lti::mateqn::{dare, dare_cheap, dare_cross, dlyap, dlyap_t};
use odsmc_lti::{LtiError, Mat, MatRef};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

fn randn(rng: &mut ChaCha8Rng, r: usize, c: usize) -> Mat<f64> {
    Mat::from_fn(r, c, |_, _| rng.sample::<f64, _>(StandardNormal))
}

fn scaled_to_radius(a: Mat<f64>, radius: f64) -> Mat<f64> {
    let rho = eigenvalues(a.as_ref()).unwrap().iter().map(|z| z.norm()).fold(0.0, f64::max);
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)] * radius / rho)
}

fn spd(rng: &mut ChaCha8Rng, n: usize) -> Mat<f64> {
    let w = randn(rng, n, n);
    &w * w.transpose() + Mat::<f64>::identity(n, n)
}

fn m(rows: &[&[f64]]) -> Mat<f64> {
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// Relative residual of A X Aᵀ − X + Q, normalised by ‖A‖_F²‖X‖_F + ‖X‖_F + ‖Q‖_F (the size of
/// the rounding errors committed in forming A X Aᵀ).
fn stein_res(a: MatRef<'_, f64>, x: MatRef<'_, f64>, q: MatRef<'_, f64>) -> f64 {
    let axa = a * x * a.transpose();
    let r = &axa - x + q;
    frobenius(r.as_ref()) / (frobenius(a).powi(2) * frobenius(x) + frobenius(x) + frobenius(q))
}

/// vec(X) = (I − A⊗A)⁻¹ vec(Q): the textbook O(n⁶) method, an independent reference for small n.
fn stein_kronecker(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Mat<f64> {
    let n = a.nrows();
    let nn = n * n;
    // vec(A X Aᵀ) = (A ⊗ A) vec(X) with column-major vec: index (i, j) ↦ i + n j.
    let k = Mat::from_fn(nn, nn, |r, c| {
        let (i, j) = (r % n, r / n);
        let (k, l) = (c % n, c / n);
        let id = if r == c { 1.0 } else { 0.0 };
        id - a[(i, k)] * a[(j, l)]
    });
    let rhs = Mat::from_fn(nn, 1, |r, _| q[(r % n, r / n)]);
    let v = odsmc_lti::linalg::solve("I − A⊗A", k.as_ref(), rhs.as_ref(), "test").unwrap();
    Mat::from_fn(n, n, |i, j| v[(i + n * j, 0)])
}

#[test]
fn stein_matches_kronecker_solution_for_stable_and_unstable_a() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for &(n, radius) in &[(1, 0.5), (2, 0.9), (3, 1.7), (4, 0.99), (5, 3.0), (6, 0.3)] {
        let a = scaled_to_radius(randn(&mut rng, n, n), radius);
        let q = randn(&mut rng, n, n); // non-symmetric Q is allowed
        let x = dlyap(a.as_ref(), q.as_ref()).unwrap();
        let xk = stein_kronecker(a.as_ref(), q.as_ref());
        // Both are backward-stable solves of the same well-posed linear system; the difference is
        // bounded by cond(I − A⊗A)·ε·‖X‖, here far below 1e-9 relative for these seeds.
        let rel = max_abs_diff(x.as_ref(), xk.as_ref()) / max_abs(xk.as_ref());
        assert!(rel < 1e-9, "n = {n}, radius {radius}: relative difference {rel:.3e}");
        assert!(stein_res(a.as_ref(), x.as_ref(), q.as_ref()) < 10.0 * n as f64 * EPS);
    }
}

#[test]
fn stein_residual_and_definiteness_up_to_n_120() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for &n in &[10, 40, 120] {
        let a = scaled_to_radius(randn(&mut rng, n, n), 0.97);
        let q = spd(&mut rng, n);
        let x = dlyap(a.as_ref(), q.as_ref()).unwrap();
        let res = stein_res(a.as_ref(), x.as_ref(), q.as_ref());
        // Bartels–Stewart: relative residual a small multiple of n·ε (observed ≲ 1e-15 here).
        assert!(res < 10.0 * n as f64 * EPS, "n = {n}: residual {res:.3e}");
        // Stable A and Q ≻ 0 ⇒ X = Σ Aᵏ Q Aᵀᵏ ⪰ Q ≻ 0, and X is symmetric.
        assert_eq!(max_abs_diff(x.as_ref(), x.transpose()), 0.0);
        let xmq = &x - &q;
        assert!(min_eig_sym(xmq.as_ref()).unwrap() > -1e-10 * max_abs(x.as_ref()));
        // Transposed form.
        let xt = dlyap_t(a.as_ref(), q.as_ref()).unwrap();
        let r = a.transpose() * &xt * &a - &xt + &q;
        let scale = frobenius(xt.as_ref()) * (1.0 + frobenius(a.as_ref()).powi(2)) + frobenius(q.as_ref());
        assert!(frobenius(r.as_ref()) < 10.0 * n as f64 * EPS * scale, "n = {n}");
    }
}

#[test]
fn nearly_singular_stein_equation_is_solved_with_a_small_residual() {
    // λ₁λ₂ = 0.99999·(1/0.99999 + 1e-9) = 1 + 1e-9·0.99999: solvable but with condition ≈ 1e9, so
    // X is large and only accurate to ≈ 1e9·ε relatively; the residual stays at rounding level.
    let a = m(&[&[0.99999, 1.0], &[0.0, 1.0 / 0.99999 + 1e-9]]);
    let q = Mat::<f64>::identity(2, 2);
    let x = dlyap(a.as_ref(), q.as_ref()).unwrap();
    assert!(max_abs(x.as_ref()) > 1e8);
    assert!(stein_res(a.as_ref(), x.as_ref(), q.as_ref()) < 10.0 * 2.0 * EPS);
}

#[test]
fn stein_agrees_with_the_series_for_a_jordan_block() {
    // A = [[0.5, 1], [0, 0.5]] (defective): X = Σ Aᵏ Q Aᵀᵏ converges geometrically (rate 0.25·k²).
    let a = m(&[&[0.5, 1.0], &[0.0, 0.5]]);
    let q = Mat::<f64>::identity(2, 2);
    let x = dlyap(a.as_ref(), q.as_ref()).unwrap();
    let mut s = Mat::<f64>::zeros(2, 2);
    let mut term = q.clone();
    for _ in 0..200 {
        s += &term;
        term = &a * &term * a.transpose();
    }
    // 200 terms: the tail is below 1e-50; the two sums agree to rounding (entries ≈ 10).
    assert!(max_abs_diff(x.as_ref(), s.as_ref()) < 1e-13 * max_abs(s.as_ref()));
}

#[test]
fn stein_rejects_bad_input() {
    let e = dlyap(Mat::<f64>::zeros(2, 3).as_ref(), Mat::<f64>::zeros(2, 2).as_ref()).unwrap_err();
    assert!(matches!(e, LtiError::DimensionMismatch { .. }));
    let e = dlyap(Mat::<f64>::identity(2, 2).as_ref(), Mat::<f64>::zeros(3, 3).as_ref()).unwrap_err();
    assert!(matches!(e, LtiError::DimensionMismatch { .. }));
    let mut a = Mat::<f64>::identity(2, 2);
    a[(0, 1)] = f64::NAN;
    assert!(matches!(dlyap(a.as_ref(), a.as_ref()).unwrap_err(), LtiError::NonFinite { .. }));
    // A = I: λ² = 1, no unique solution.
    let e = dlyap(Mat::<f64>::identity(2, 2).as_ref(), Mat::<f64>::identity(2, 2).as_ref()).unwrap_err();
    assert!(matches!(e, LtiError::Singular { .. }), "{e}");
}

/// Relative DARE residual, computed independently of the library.
fn dare_res(a: MatRef<'_, f64>, b: MatRef<'_, f64>, q: MatRef<'_, f64>, r: MatRef<'_, f64>, x: MatRef<'_, f64>) -> f64 {
    let rbxb = r + b.transpose() * x * b;
    let bxa = b.transpose() * x * a;
    let k = odsmc_lti::linalg::solve("R+BXB", rbxb.as_ref(), bxa.as_ref(), "test").unwrap();
    let axa = a.transpose() * x * a;
    let corr = bxa.transpose() * &k;
    let res = &axa - x - &corr + q;
    frobenius(res.as_ref())
        / (frobenius(a).powi(2) * frobenius(x) + frobenius(x) + frobenius(corr.as_ref()) + frobenius(q))
}

#[test]
fn dare_on_random_systems_matches_riccati_iteration() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    for &(n, mi) in &[(1, 1), (2, 1), (3, 2), (5, 1), (6, 3), (8, 2)] {
        let a = scaled_to_radius(randn(&mut rng, n, n), 1.3); // open-loop unstable
        let b = randn(&mut rng, n, mi);
        let c = randn(&mut rng, 1, n);
        let q = c.transpose() * &c + Mat::<f64>::identity(n, n) * 0.1;
        let r = spd(&mut rng, mi);
        let sol = dare(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
        assert!(dare_res(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), sol.x.as_ref()) < 10.0 * n as f64 * EPS);
        assert!(sol.poles.iter().all(|z| z.norm() < 1.0));
        assert!(min_eig_sym(sol.x.as_ref()).unwrap() > 0.0);
        // Independent reference: the Riccati difference equation from X₀ = 0 converges to the
        // stabilising solution ((A, B) stabilisable, Q ≻ 0); 3000 steps reach rounding level for
        // these closed-loop spectral radii (checked: the last update is < 1e-13 relative).
        let mut xi = Mat::<f64>::zeros(n, n);
        for _ in 0..3000 {
            let rbxb = &r + b.transpose() * &xi * &b;
            let bxa = b.transpose() * &xi * &a;
            let k = odsmc_lti::linalg::solve("R+BXB", rbxb.as_ref(), bxa.as_ref(), "test").unwrap();
            xi = odsmc_lti::linalg::sym_part((a.transpose() * &xi * &a - bxa.transpose() * &k + &q).as_ref());
        }
        let rel = max_abs_diff(sol.x.as_ref(), xi.as_ref()) / max_abs(xi.as_ref());
        assert!(rel < 1e-10, "n = {n}, m = {mi}: relative difference to the iteration {rel:.3e}");
    }
}

#[test]
fn dare_residuals_for_larger_random_systems() {
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    for &(n, mi) in &[(20, 3), (50, 5), (100, 10)] {
        let a = scaled_to_radius(randn(&mut rng, n, n), 1.1);
        let b = randn(&mut rng, n, mi);
        let q = spd(&mut rng, n);
        let r = spd(&mut rng, mi);
        let sol = dare(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
        let res = dare_res(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), sol.x.as_ref());
        assert!(res < 10.0 * n as f64 * EPS, "n = {n}: residual {res:.3e}");
        assert!(sol.poles.iter().all(|z| z.norm() < 1.0));
        assert!(sol.iterations < 40, "doubling converges quadratically: {} steps", sol.iterations);
    }
}

#[test]
fn dare_with_cross_term_equals_the_completed_square_problem() {
    // Cross term S is equivalent to the S = 0 problem with A' = A − BR⁻¹Sᵀ, Q' = Q − SR⁻¹Sᵀ:
    // same X (an algebraic identity, so the two solutions agree to rounding).
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let (n, mi) = (4, 2);
    let a = randn(&mut rng, n, n);
    let b = randn(&mut rng, n, mi);
    let r = spd(&mut rng, mi);
    let s = randn(&mut rng, n, mi) * 0.3;
    let rinv = odsmc_lti::linalg::inverse("R", r.as_ref(), "test").unwrap();
    let q = spd(&mut rng, n) + &s * &rinv * s.transpose();
    let x1 = dare_cross(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), s.as_ref()).unwrap();
    let a2 = &a - &b * &rinv * s.transpose();
    let q2 = odsmc_lti::linalg::sym_part((&q - &s * &rinv * s.transpose()).as_ref());
    let x2 = dare(a2.as_ref(), b.as_ref(), q2.as_ref(), r.as_ref()).unwrap();
    assert!(max_abs_diff(x1.x.as_ref(), x2.x.as_ref()) < 1e-10 * max_abs(x2.x.as_ref()));
}

#[test]
fn dare_rejects_bad_weights() {
    let a = Mat::<f64>::identity(2, 2);
    let b = Mat::<f64>::identity(2, 1);
    let q = m(&[&[1.0, 2.0], &[0.0, 1.0]]);
    let e = dare(a.as_ref(), b.as_ref(), q.as_ref(), Mat::<f64>::identity(1, 1).as_ref()).unwrap_err();
    assert_eq!(e.to_string(), "invalid argument Q: must be symmetric");
    let e = dare(a.as_ref(), b.as_ref(), Mat::<f64>::identity(2, 2).as_ref(), m(&[&[-1.0]]).as_ref()).unwrap_err();
    assert!(e.to_string().starts_with("invalid argument R: must be positive definite"), "{e}");
    let e = dare(a.as_ref(), b.as_ref(), Mat::<f64>::identity(2, 2).as_ref(), Mat::<f64>::identity(2, 2).as_ref())
        .unwrap_err();
    assert!(matches!(e, LtiError::DimensionMismatch { .. }));
}

#[test]
fn cheap_control_riccati_of_section_4_4_2() {
    // §4.4.2, from Sharav-Schapiro et al. (1999): Gp = [[0, 1], [0.24, 0.2]], Hp = [0; 1], Q = I
    // gives P = diag(1, 2) and η = λmin(Q)/λmax(HᵀPH) = 0.5 exactly (checked by hand: with
    // P = diag(1, 2), HᵀPH = 2 and (4.2.7) holds identically).
    let g = m(&[&[0.0, 1.0], &[0.24, 0.2]]);
    let h = m(&[&[0.0], &[1.0]]);
    let s = dare_cheap(g.as_ref(), h.as_ref(), Mat::<f64>::identity(2, 2).as_ref()).unwrap();
    let p_ref = m(&[&[1.0, 0.0], &[0.0, 2.0]]);
    // Exact data and a 1-dimensional reduced equation: agreement to a few ulps.
    assert!(max_abs_diff(s.p.as_ref(), p_ref.as_ref()) < 1e-14, "P = {:?}", s.p);
    assert!((s.eta - 0.5).abs() < 1e-14);
    assert!((s.mu - 2.0).abs() < 1e-14);
    assert!((s.rho1 - 0.5f64.sqrt()).abs() < 1e-14);
    // Ideal sliding: G_c = G − H(HᵀPH)⁻¹HᵀPG = [[0, 1], [0, 0]] (both poles at 0).
    assert!(max_abs_diff(s.gc.as_ref(), m(&[&[0.0, 1.0], &[0.0, 0.0]]).as_ref()) < 1e-14);
}

#[test]
fn cheap_control_riccati_on_random_systems() {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    for &(n, mi) in &[(2, 1), (3, 1), (4, 2), (6, 2), (9, 3), (12, 4)] {
        let g = scaled_to_radius(randn(&mut rng, n, n), 1.2);
        let h = randn(&mut rng, n, mi);
        let q = spd(&mut rng, n);
        let s = dare_cheap(g.as_ref(), h.as_ref(), q.as_ref()).unwrap();
        // Residual of (4.2.7), computed here from its definition.
        let hph = h.transpose() * &s.p * &h;
        let hpg = h.transpose() * &s.p * &g;
        let k = odsmc_lti::linalg::solve("HPH", hph.as_ref(), hpg.as_ref(), "test").unwrap();
        let r = &s.p - &q - g.transpose() * &s.p * &g + hpg.transpose() * &k;
        assert!(
            frobenius(r.as_ref())
                < 100.0 * n as f64 * EPS * frobenius(s.p.as_ref()) * (1.0 + frobenius(g.as_ref()).powi(2))
        );
        // (2.3.21): Q ≡ P − G_cᵀ P G_c, with G_c Schur stable and m poles at the origin.
        let id = &s.p - s.gc.transpose() * &s.p * &s.gc;
        assert!(max_abs_diff(id.as_ref(), q.as_ref()) < 1e-9 * max_abs(s.p.as_ref()));
        let mut mods: Vec<f64> = s.poles.iter().map(|z| z.norm()).collect();
        mods.sort_by(f64::total_cmp);
        assert!(mods[n - 1] < 1.0);
        // The m zero eigenvalues of G_c (rank G_c ≤ n − m) are computed to ≈ ε·‖G_c‖.
        assert!(mods[mi - 1] < 1e-10 * frobenius(s.gc.as_ref()), "{mods:?}");
        // P ⪰ Q ≻ 0 and η = λmin(Q)/λmax(HᵀPH).
        assert!(min_eig_sym((&s.p - &q).as_ref()).unwrap() > -1e-10 * max_abs(s.p.as_ref()));
        let eta = min_eig_sym(q.as_ref()).unwrap() / max_eig_sym(hph.as_ref()).unwrap();
        assert!((s.eta - eta).abs() < 1e-12 * eta);
        // Independent reference: the cheap-control Riccati iteration from P₀ = Q.
        let mut pi = q.clone();
        for _ in 0..4000 {
            let hph = h.transpose() * &pi * &h;
            let hpg = h.transpose() * &pi * &g;
            let k = odsmc_lti::linalg::solve("HPH", hph.as_ref(), hpg.as_ref(), "test").unwrap();
            pi = odsmc_lti::linalg::sym_part((&q + g.transpose() * &pi * &g - hpg.transpose() * &k).as_ref());
        }
        let rel = max_abs_diff(s.p.as_ref(), pi.as_ref()) / max_abs(pi.as_ref());
        assert!(rel < 1e-9, "n = {n}, m = {mi}: relative difference to the iteration {rel:.3e}");
    }
}

#[test]
fn cheap_control_rejects_rank_deficient_h_and_indefinite_q() {
    let g = Mat::<f64>::identity(3, 3);
    let h = m(&[&[1.0, 2.0], &[1.0, 2.0], &[0.0, 0.0]]);
    let e = dare_cheap(g.as_ref(), h.as_ref(), Mat::<f64>::identity(3, 3).as_ref()).unwrap_err();
    assert!(e.to_string().contains("full column rank"), "{e}");
    let h = m(&[&[1.0], &[0.0], &[0.0]]);
    let q = m(&[&[1.0, 0.0, 0.0], &[0.0, 0.0, 0.0], &[0.0, 0.0, 1.0]]);
    let e = dare_cheap(g.as_ref(), h.as_ref(), q.as_ref()).unwrap_err();
    assert!(e.to_string().contains("positive definite"), "{e}");
    // (G, H) not stabilisable: the mode 2 is not reached by H.
    let g = m(&[&[2.0, 0.0], &[0.0, 0.5]]);
    let h = m(&[&[0.0], &[1.0]]);
    assert!(dare_cheap(g.as_ref(), h.as_ref(), Mat::<f64>::identity(2, 2).as_ref()).is_err());
}
