//! Pole placement: seeded random controllable systems (single and multi input, real and complex
//! targets, repeated poles), uncontrollable modes, observer duality, the exact diagonal variant
//! and the thesis numbers of §3.4, §4.4.1 and §7.3.

use odsmc_lti::linalg::{eigenvalues, frobenius, inverse, match_distance, max_abs, max_abs_diff};
use odsmc_lti::place::{PlaceMethod, place, place_diagonal, place_observer, place_observer_diagonal};
use odsmc_lti::{LtiError, Mat, MatRef, c64};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

fn m(rows: &[&[f64]]) -> Mat<f64> {
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn r(x: f64) -> c64 {
    c64::new(x, 0.0)
}

fn randn(rng: &mut ChaCha8Rng, r: usize, c: usize) -> Mat<f64> {
    Mat::from_fn(r, c, |_, _| rng.sample::<f64, _>(StandardNormal))
}

/// n target poles inside the unit disk: reals and (if `complex`) conjugate pairs.
fn targets(rng: &mut ChaCha8Rng, n: usize, complex: bool) -> Vec<c64> {
    let mut v = Vec::new();
    while v.len() < n {
        if complex && v.len() + 1 < n && rng.random_range(0.0..1.0) < 0.6 {
            let (re, im) = (rng.random_range(-0.8..0.8), rng.random_range(0.05..0.5));
            v.push(c64::new(re, im));
            v.push(c64::new(re, -im));
        } else {
            v.push(r(rng.random_range(-0.9..0.9)));
        }
    }
    v
}

fn closed_loop_poles(a: MatRef<'_, f64>, b: MatRef<'_, f64>, k: MatRef<'_, f64>) -> Vec<c64> {
    eigenvalues((a - b * k).as_ref()).unwrap()
}

/// Ackermann's formula K = e_nᵀ 𝒞⁻¹ φ(A) — numerically naive, used only as an independent
/// reference on small well-conditioned single-input problems.
fn ackermann(a: MatRef<'_, f64>, b: MatRef<'_, f64>, poles: &[c64]) -> Mat<f64> {
    let n = a.nrows();
    // φ(A) = Π (A − pᵢI), real because the poles are conjugate closed.
    let mut phi = Mat::<c64>::identity(n, n);
    for p in poles {
        let f =
            Mat::<c64>::from_fn(n, n, |i, j| c64::new(a[(i, j)], 0.0) - if i == j { *p } else { c64::new(0.0, 0.0) });
        phi = &phi * &f;
    }
    let phi = Mat::from_fn(n, n, |i, j| phi[(i, j)].re);
    let ctrb = odsmc_lti::analysis::ctrb(a, b);
    let en = Mat::from_fn(1, n, |_, j| if j == n - 1 { 1.0 } else { 0.0 });
    let ci = inverse("ctrb", ctrb.as_ref(), "test").unwrap();
    en * ci * phi
}

#[test]
fn single_input_random_systems_match_ackermann_and_place_exactly() {
    // Sizes stop at 16: a single-input closed loop with many real poles is intrinsically ill
    // conditioned. The gain is unique, so nothing can be chosen better: for n = 24 and these 24
    // random real poles the recomputed poles are off by 7e-3 (the same poles in companion form:
    // cond(X) ≈ 2e23, off by 2e-2), and `place` reports VerificationFailed instead of a gain.
    let mut rng = ChaCha8Rng::seed_from_u64(101);
    for &n in &[1usize, 2, 3, 4, 6, 10, 16] {
        for complex in [false, true] {
            let a = randn(&mut rng, n, n) * (1.0 / (n as f64).sqrt());
            let b = randn(&mut rng, n, 1);
            let poles = targets(&mut rng, n, complex);
            let p = place(a.as_ref(), b.as_ref(), &poles).unwrap();
            assert_eq!(p.method, PlaceMethod::SingleInputDeflation);
            // Closed-loop poles recomputed here: distinct poles of a single-input loop are
            // sensitive like 1/|∏(λᵢ − λⱼ)|; for these sizes the observed error is ≤ 1e-9.
            let err = match_distance(&closed_loop_poles(a.as_ref(), b.as_ref(), p.k.as_ref()), &poles);
            assert!(err < 1e-7, "n = {n}, complex = {complex}: pole error {err:.3e}");
            assert!((p.max_error - err).abs() <= 1e-12 + 1e-3 * err);
            if n <= 4 {
                // The single-input gain is unique: compare with Ackermann (1e-8 relative covers
                // the conditioning of the controllability matrix for these seeds).
                let ka = ackermann(a.as_ref(), b.as_ref(), &poles);
                let rel = max_abs_diff(p.k.as_ref(), ka.as_ref()) / max_abs(ka.as_ref()).max(1.0);
                assert!(rel < 1e-8, "n = {n}: K = {:?}, Ackermann {:?}", p.k, ka);
            }
        }
    }
}

#[test]
fn single_input_repeated_poles_and_deadbeat() {
    let mut rng = ChaCha8Rng::seed_from_u64(102);
    for &n in &[2usize, 3, 5] {
        let a = randn(&mut rng, n, n) * 0.5;
        let b = randn(&mut rng, n, 1);
        // Deadbeat: all poles at 0, so (A − BK)ⁿ = 0 (Cayley–Hamilton) — checked directly, which
        // is insensitive to the Jordan-block ill-conditioning of the eigenvalues themselves.
        let p = place(a.as_ref(), b.as_ref(), &vec![r(0.0); n]).unwrap();
        let cl = &a - &b * &p.k;
        let mut pw = Mat::<f64>::identity(n, n);
        for _ in 0..n {
            pw = &pw * &cl;
        }
        let scale = frobenius(cl.as_ref()).max(1.0).powi(n as i32);
        assert!(frobenius(pw.as_ref()) < 1e-11 * scale, "n = {n}: ‖(A − BK)ⁿ‖ = {:.3e}", frobenius(pw.as_ref()));
        // An n-fold pole at 0.5: eigenvalues of a Jordan block move like ε^{1/n}.
        let p = place(a.as_ref(), b.as_ref(), &vec![r(0.5); n]).unwrap();
        let bound = 1e-13f64.powf(1.0 / n as f64) * frobenius((&a - &b * &p.k).as_ref()).max(1.0) * 10.0;
        assert!(p.max_error < bound, "n = {n}: error {:.3e} > {bound:.3e}", p.max_error);
        let cl = &a - &b * &p.k - Mat::<f64>::identity(n, n) * 0.5;
        let mut pw = Mat::<f64>::identity(n, n);
        for _ in 0..n {
            pw = &pw * &cl;
        }
        assert!(frobenius(pw.as_ref()) < 1e-11 * frobenius(cl.as_ref()).max(1.0).powi(n as i32));
    }
}

#[test]
fn multi_input_random_systems_real_complex_and_repeated() {
    let mut rng = ChaCha8Rng::seed_from_u64(103);
    for &(n, mi) in &[(2usize, 2usize), (3, 2), (5, 2), (6, 3), (10, 3), (16, 4), (24, 5)] {
        for complex in [false, true] {
            let a = randn(&mut rng, n, n) * (1.0 / (n as f64).sqrt());
            let b = randn(&mut rng, n, mi);
            let mut poles = targets(&mut rng, n, complex);
            // Repeat one real pole min(m, n) times (allowed up to rank(B)).
            let rep = mi.min(n);
            let reals: Vec<usize> = (0..n).filter(|&i| poles[i].im == 0.0).collect();
            if reals.len() >= rep {
                for &i in &reals[1..rep] {
                    poles[i] = poles[reals[0]];
                }
            }
            let p = place(a.as_ref(), b.as_ref(), &poles).unwrap();
            assert_eq!(p.method, PlaceMethod::KnvMethod0);
            let cond = p.cond.unwrap();
            // KNV keeps the eigenvector matrix well conditioned, so the closed-loop poles are
            // insensitive: error ≲ cond·ε·‖A − BK‖ (observed ≤ 1e-13 for these seeds).
            let err = match_distance(&closed_loop_poles(a.as_ref(), b.as_ref(), p.k.as_ref()), &poles);
            let scale = frobenius((&a - &b * &p.k).as_ref()).max(1.0);
            assert!(err < 1e-12 * cond * scale, "n = {n}, m = {mi}: error {err:.3e}, cond {cond:.3e}");
            assert!(cond < 1e4, "n = {n}, m = {mi}: eigenvector condition {cond:.3e}");
        }
    }
}

#[test]
fn robustness_matches_scipy_on_its_documented_example() {
    // The 4-state, 2-input example of SciPy's `place_poles` documentation. SciPy's KNV0 gives an
    // eigenvector condition number (unit columns, numpy.linalg.cond) of 2.5266 for the real poles
    // and Tits–Yang 2.3668 for the poles with a complex pair; ours must be as good within 1%.
    let a = m(&[
        &[1.380, -0.2077, 6.715, -5.676],
        &[-0.5814, -4.290, 0.0, 0.6750],
        &[1.067, 4.273, -6.654, 5.893],
        &[0.0480, 4.273, 1.343, -2.104],
    ]);
    let b = m(&[&[0.0, 5.679], &[1.136, 1.136], &[0.0, 0.0], &[-3.146, 0.0]]);
    let real = [r(-0.2), r(-0.5), r(-5.0566), r(-8.6659)];
    let p = place(a.as_ref(), b.as_ref(), &real).unwrap();
    assert!(p.cond.unwrap() < 2.5266 * 1.01, "cond {:?}", p.cond);
    assert!(p.max_error < 1e-12);
    let cplx = [c64::new(-0.2, 0.5), c64::new(-0.2, -0.5), r(-5.0566), r(-8.6659)];
    let p = place(a.as_ref(), b.as_ref(), &cplx).unwrap();
    assert!(p.cond.unwrap() < 2.3668 * 1.01, "cond {:?}", p.cond);
    assert!(p.max_error < 1e-12);
}

#[test]
fn square_invertible_b_gives_a_normal_closed_loop() {
    // With B invertible every vector is admissible; KNV method 0 then finds orthonormal
    // eigenvectors for real poles: A − BK = X diag(p) Xᵀ is symmetric, cond(X) = 1.
    let mut rng = ChaCha8Rng::seed_from_u64(104);
    let n = 5;
    let a = randn(&mut rng, n, n);
    let b = randn(&mut rng, n, n);
    let poles: Vec<c64> = [0.1, 0.3, -0.2, 0.6, 0.9].iter().map(|&x| r(x)).collect();
    let p = place(a.as_ref(), b.as_ref(), &poles).unwrap();
    let cl = &a - &b * &p.k;
    assert!(max_abs_diff(cl.as_ref(), cl.transpose()) < 1e-12, "A − BK is not symmetric");
    assert!((p.cond.unwrap() - 1.0).abs() < 1e-6);
    assert!(p.max_error < 1e-13);
}

#[test]
fn repeated_pole_beyond_rank_b_is_refused() {
    let mut rng = ChaCha8Rng::seed_from_u64(105);
    let a = randn(&mut rng, 4, 4);
    let b = randn(&mut rng, 4, 2);
    let e = place(a.as_ref(), b.as_ref(), &[r(0.5), r(0.5), r(0.5), r(0.1)]).unwrap_err();
    assert!(matches!(e, LtiError::InvalidArgument { .. }));
    assert!(e.to_string().contains("more than rank(B) = 2"), "{e}");
}

#[test]
fn uncontrollable_modes_can_stay_but_not_move() {
    // diag(0.9, 0.5) with B = e₁: the mode 0.5 cannot move.
    let mut rng = ChaCha8Rng::seed_from_u64(106);
    let a0 = m(&[&[0.9, 0.3], &[0.0, 0.5]]);
    let b0 = m(&[&[1.0], &[0.0]]);
    let t = randn(&mut rng, 2, 2) + Mat::<f64>::identity(2, 2) * 2.0;
    let ti = inverse("T", t.as_ref(), "test").unwrap();
    let a = &ti * &a0 * &t;
    let b = &ti * &b0;
    let e = place(a.as_ref(), b.as_ref(), &[r(0.2), r(0.3)]).unwrap_err();
    assert!(matches!(e, LtiError::Uncontrollable { .. }));
    assert!(
        e.to_string()
            .starts_with("pole placement impossible: (A, B) is not controllable (uncontrollable mode near 0.500000)"),
        "{e}"
    );
    // Keeping the mode where it is is allowed: only the controllable part is moved.
    let p = place(a.as_ref(), b.as_ref(), &[r(0.2), r(0.5)]).unwrap();
    assert!(p.max_error < 1e-12);
    let err = match_distance(&closed_loop_poles(a.as_ref(), b.as_ref(), p.k.as_ref()), &[r(0.2), r(0.5)]);
    assert!(err < 1e-12);
    // B = 0: nothing can move; asking for the open-loop poles gives K = 0.
    let z = Mat::<f64>::zeros(2, 1);
    let p = place(a0.as_ref(), z.as_ref(), &[r(0.5), r(0.9)]).unwrap();
    assert_eq!(p.method, PlaceMethod::None);
    assert_eq!(max_abs(p.k.as_ref()), 0.0);
}

#[test]
fn observer_gains_by_duality() {
    let mut rng = ChaCha8Rng::seed_from_u64(107);
    for &(n, p) in &[(3usize, 1usize), (4, 2), (8, 3)] {
        let a = randn(&mut rng, n, n) * (1.0 / (n as f64).sqrt());
        let c = randn(&mut rng, p, n);
        let poles = targets(&mut rng, n, true);
        let o = place_observer(a.as_ref(), c.as_ref(), &poles).unwrap();
        assert_eq!((o.l.nrows(), o.l.ncols()), (n, p));
        let cl = &a - &o.l * &c;
        let err = match_distance(&eigenvalues(cl.as_ref()).unwrap(), &poles);
        assert!(err < 1e-8, "n = {n}, p = {p}: {err:.3e}");
        let at = a.transpose().to_owned();
        let ct = c.transpose().to_owned();
        let k = place(at.as_ref(), ct.as_ref(), &poles).unwrap().k;
        assert_eq!(max_abs_diff(o.l.as_ref(), k.transpose()), 0.0, "L = place(Aᵀ, Cᵀ)ᵀ");
    }
    // An unobservable mode cannot be moved by an observer.
    let a = m(&[&[0.9, 0.0], &[0.0, 0.5]]);
    let c = m(&[&[1.0, 0.0]]);
    let e = place_observer(a.as_ref(), c.as_ref(), &[r(0.1), r(0.2)]).unwrap_err();
    assert!(e.to_string().contains("not observable"), "{e}");
}

#[test]
fn exact_diagonal_placement() {
    let mut rng = ChaCha8Rng::seed_from_u64(108);
    let n = 4;
    let a = randn(&mut rng, n, n);
    let b = randn(&mut rng, n, n) + Mat::<f64>::identity(n, n) * 3.0;
    let poles = [r(0.9), r(-0.1), r(0.4), r(0.0)];
    let p = place_diagonal(a.as_ref(), b.as_ref(), &poles).unwrap();
    let cl = &a - &b * &p.k;
    let target = Mat::from_fn(n, n, |i, j| if i == j { poles[i].re } else { 0.0 });
    // One LU solve with B (cond ≈ 10): the closed loop equals diag(p) to ≈ 1e-15.
    assert!(max_abs_diff(cl.as_ref(), target.as_ref()) < 1e-13);
    assert_eq!(p.method, PlaceMethod::ExactDiagonal);
    let e =
        place_diagonal(a.as_ref(), b.as_ref(), &[c64::new(0.5, 0.1), c64::new(0.5, -0.1), r(0.0), r(0.0)]).unwrap_err();
    assert!(e.to_string().contains("needs real poles"), "{e}");
    let e = place_diagonal(a.as_ref(), b.as_ref().subcols(0, 2), &poles).unwrap_err();
    assert!(matches!(e, LtiError::DimensionMismatch { .. }));
    let e = place_diagonal(a.as_ref(), Mat::<f64>::zeros(n, n).as_ref(), &poles).unwrap_err();
    assert!(matches!(e, LtiError::Singular { .. }));
}

#[test]
fn input_errors() {
    let a = Mat::<f64>::identity(2, 2);
    let b = Mat::<f64>::identity(2, 1);
    let e = place(a.as_ref(), b.as_ref(), &[r(0.5)]).unwrap_err();
    assert_eq!(e.to_string(), "poles has the wrong size: expected 2 poles (one per state), found 1 poles");
    let e = place(a.as_ref(), Mat::<f64>::zeros(3, 1).as_ref(), &[r(0.5), r(0.1)]).unwrap_err();
    assert!(matches!(e, LtiError::DimensionMismatch { .. }));
    let e = place(a.as_ref(), b.as_ref(), &[r(f64::NAN), r(0.1)]).unwrap_err();
    assert!(matches!(e, LtiError::InvalidArgument { .. }));
}

// ---------------------------------------------------------------------------------------------
// Thesis numbers

#[test]
fn hirm_compensator_gains_of_section_4_4_1() {
    let g11 = m(&[&[0.9798, 0.0149], &[0.0248, 0.9823]]);
    let g12 = m(&[&[0.0336], &[0.0005]]);
    // σ(G₁₁ − G₁₂F_c) = {0.90, 0.96}, printed F_c = [3.0030 2.6203]. From the printed (rounded)
    // data the unique gain is [2.99977, 2.61520] (scipy.signal.place_poles gives 2.99977383,
    // 2.6151986); perturbing every printed entry by ±5e-5 moves it over [2.990, 3.009] ×
    // [2.601, 2.630] (2000 samples, numpy), which contains the printed value: 0.02 is the
    // reproducibility of the printed digits.
    let p = place(g11.as_ref(), g12.as_ref(), &[r(0.90), r(0.96)]).unwrap();
    assert!((p.k[(0, 0)] - 3.0030).abs() < 0.02 && (p.k[(0, 1)] - 2.6203).abs() < 0.02, "{:?}", p.k);
    assert!((p.k[(0, 0)] - 2.99977383).abs() < 1e-7 && (p.k[(0, 1)] - 2.6151986).abs() < 1e-7, "{:?}", p.k);
    // σ(G₁₁ − ΓC₁) = {0.50, 0.95} with C₁ square: the thesis used MATLAB's place, whose closed
    // loop is diag(poles) in the given order (errata); the printed Γ is reproduced by the order
    // (0.95, 0.50). Rounding of the printed data moves Γ by up to 8e-4 (numpy, 5000 samples).
    let c1 = m(&[&[0.0261, 0.9812], &[-0.0986, 0.0839]]);
    let gamma = place_observer_diagonal(g11.as_ref(), c1.as_ref(), &[r(0.95), r(0.50)]).unwrap();
    let printed = m(&[&[0.0401, -0.2913], &[0.5016, -0.1183]]);
    assert!(max_abs_diff(gamma.l.as_ref(), printed.as_ref()) < 1e-3, "Γ = {:?}", gamma.l);
    let cl = &g11 - &gamma.l * &c1;
    assert!(max_abs_diff(cl.as_ref(), m(&[&[0.95, 0.0], &[0.0, 0.5]]).as_ref()) < 1e-13);
    // The robust (KNV) observer places the same poles with a different, well-conditioned Γ.
    let robust = place_observer(g11.as_ref(), c1.as_ref(), &[r(0.50), r(0.95)]).unwrap();
    assert!(robust.max_error < 1e-12);
    assert_eq!(robust.method, PlaceMethod::KnvMethod0);
}

#[test]
fn beaver_reduced_order_observer_of_section_3_4() {
    // σ(Ḡ₁₁ − W L̄₁) = {0.9, 0.95}, L̄₁ = [0 1]: printed W = [0.0023; 0.1108] and
    // G̃₁₁ = [[0.9611, 0.0092], [−0.0735, 0.8889]] (errata: 0.0092, not 0.00092). The gain is
    // unique (one output); half a unit of the 4th decimal covers the printed rounding.
    let gb11 = m(&[&[0.9611, 0.0115], &[-0.0735, 0.9997]]);
    let l1 = m(&[&[0.0, 1.0]]);
    let w = place_observer(gb11.as_ref(), l1.as_ref(), &[r(0.9), r(0.95)]).unwrap();
    assert!(max_abs_diff(w.l.as_ref(), m(&[&[0.0023], &[0.1108]]).as_ref()) <= 5e-5, "W = {:?}", w.l);
    let gt11 = &gb11 - &w.l * &l1;
    assert!(max_abs_diff(gt11.as_ref(), m(&[&[0.9611, 0.0092], &[-0.0735, 0.8889]]).as_ref()) <= 5e-5);
}

#[test]
fn hirm_pitch_observer_gain_of_section_7_3() {
    // σ(G₁₁ − ΩTG₂₁) = {0.97, 0.98} with T = 1: printed Ω = [−4.5025; 80.2795]. From the printed
    // data the unique gain is [−4.4827; 80.3448]; G₂₁ = [−0.0003 0.0251] has one significant
    // digit in its first entry, and ±5e-5 perturbations of the printed data move Ω over
    // [−4.524, −4.428] × [80.18, 80.51] (numpy, 3000 samples): tolerances 0.05 and 0.2.
    let g11 = m(&[&[0.9874, -0.1166], &[-0.0003, 2.9806]]);
    let g21 = m(&[&[-0.0003, 0.0251]]);
    let om = place_observer(g11.as_ref(), g21.as_ref(), &[r(0.97), r(0.98)]).unwrap();
    assert!((om.l[(0, 0)] + 4.5025).abs() < 0.05 && (om.l[(1, 0)] - 80.2795).abs() < 0.2, "Ω = {:?}", om.l);
    assert!(om.max_error < 1e-10);
}
