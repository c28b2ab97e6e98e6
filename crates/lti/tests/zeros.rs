//! Invariant zeros: thesis examples (§3.4, §5.5.1, §5.5.2, §6.4, §7.3), hand-built square and
//! non-square systems with known answers, decoupling zeros, zeros at infinity, D ≠ 0, seeded
//! random systems with zeros known by construction, and invariance under similarity and scaling.

use odsmc_lti::linalg::{eigenvalues, inverse, match_distance, max_abs_diff};
use odsmc_lti::zeros::{Zeros, ZerosOptions, invariant_zeros, invariant_zeros_with};
use odsmc_lti::{LtiError, Mat, MatRef, StateSpace, c64};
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

fn zeros_of(a: MatRef<'_, f64>, b: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Zeros {
    invariant_zeros(a, b, c, Mat::<f64>::zeros(c.nrows(), b.ncols()).as_ref()).unwrap()
}

/// Smallest singular value of the Rosenbrock matrix R(z) relative to its largest.
fn rosenbrock_sv(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    z: c64,
    k: usize,
) -> f64 {
    let (n, mi, p) = (a.nrows(), b.ncols(), c.nrows());
    let rz = Mat::<c64>::from_fn(n + p, n + mi, |i, j| {
        let v = match (i < n, j < n) {
            (true, true) => a[(i, j)],
            (true, false) => b[(i, j - n)],
            (false, true) => c[(i - n, j)],
            (false, false) => d[(i - n, j - n)],
        };
        let shift = if i == j && i < n { z } else { c64::new(0.0, 0.0) };
        c64::new(v, 0.0) - shift
    });
    let s = rz.singular_values().unwrap();
    // k-th singular value (0-based) over the largest.
    s.get(k).copied().unwrap_or(0.0) / s[0]
}

/// A random orthogonal-times-diagonal similarity with condition number ≤ 10.
fn random_similarity(rng: &mut ChaCha8Rng, n: usize) -> (Mat<f64>, Mat<f64>) {
    let g = randn(rng, n, n);
    let (u, _, _) = odsmc_lti::linalg::svd_full(g.as_ref()).unwrap();
    let t = Mat::from_fn(n, n, |i, j| u[(i, j)] * (1.0 + 9.0 * (j as f64) / (n.max(2) - 1) as f64));
    let ti = inverse("T", t.as_ref(), "test").unwrap();
    (t, ti)
}

// ---------------------------------------------------------------------------------------------
// Thesis examples

/// §7.3 HIRM continuous longitudinal model (α, q, θ), input dts, output θ.
fn hirm_continuous() -> StateSpace {
    StateSpace::continuous(
        m(&[&[-0.5430, 0.9826, 0.0], &[-1.0674, -0.4144, 0.0], &[0.0, 1.0, 0.0]]),
        m(&[&[-0.1114], &[-3.2599], &[0.0]]),
        m(&[&[0.0, 0.0, 1.0]]),
    )
    .unwrap()
}

#[test]
fn hirm_zoh_poles_and_zeros_of_section_7_3() {
    let d = hirm_continuous().c2d(0.025).unwrap();
    // Printed Gp, Hp (4 decimals): agreement within half a unit of the 4th decimal.
    let gp = m(&[&[0.9862, 0.0243, 0.0], &[-0.0264, 0.9894, 0.0], &[-0.0003, 0.0249, 1.0000]]);
    let hp = m(&[&[-0.0038], &[-0.0810], &[-0.0010]]);
    assert!(max_abs_diff(d.a(), gp.as_ref()) <= 5e-5, "Gp = {:?}", d.a());
    assert!(max_abs_diff(d.b(), hp.as_ref()) <= 5e-5, "Hp = {:?}", d.b());
    // Printed poles {1.0000, 0.9878 ± 0.0252i} (4 decimals).
    let poles = d.poles().unwrap();
    assert!(
        match_distance(&poles, &[r(1.0), c64::new(0.9878, 0.0252), c64::new(0.9878, -0.0252)]) <= 5e-5 * 2f64.sqrt()
    );
    // Printed transmission zeros {−0.9962, 0.9874} (4 decimals).
    let z = d.zeros().unwrap();
    assert_eq!(z.finite.len(), 2);
    assert!(z.finite.iter().all(|x| x.im == 0.0));
    assert!(match_distance(&z.finite, &[r(-0.9962), r(0.9874)]) <= 5e-5, "{:?}", z.finite);
    // Independent value: scipy.linalg.eigvals of the square Rosenbrock pencil of the same ZOH
    // (printed there to 8 digits): 0.98741674, −0.9962494.
    assert!(match_distance(&z.finite, &[r(0.98741674), r(-0.9962494)]) <= 1e-7, "{:?}", z.finite);
    assert_eq!(z.infinite, 1);
}

/// PVTOL (6.4.1)–(6.4.3) linearised at θ = 0, u1 = 0, u2 = g: states (x, y, θ, ẋ, ẏ, θ̇),
/// inputs (u1, u2), outputs (x, y): ẍ = −gθ + εu1, ÿ = u2, θ̈ = u1.
fn pvtol(eps: f64, g: f64) -> StateSpace {
    let mut a = Mat::<f64>::zeros(6, 6);
    a[(0, 3)] = 1.0;
    a[(1, 4)] = 1.0;
    a[(2, 5)] = 1.0;
    a[(3, 2)] = -g;
    let mut b = Mat::<f64>::zeros(6, 2);
    b[(3, 0)] = eps;
    b[(4, 1)] = 1.0;
    b[(5, 0)] = 1.0;
    let mut c = Mat::<f64>::zeros(2, 6);
    c[(0, 0)] = 1.0;
    c[(1, 1)] = 1.0;
    StateSpace::continuous(a, b, c).unwrap()
}

#[test]
fn pvtol_zeros_of_section_6_4() {
    let (eps, g) = (0.9, 9.81);
    let sys = pvtol(eps, g);
    let z = sys.zeros().unwrap();
    // Transfer matrix diag((εs² − g)/s⁴, 1/s²): zeros ±√(g/ε) = ±3.3015 and two infinite zeros
    // of order 2 (CB = 0, CAB = diag(ε, 1) invertible).
    let w = (g / eps).sqrt();
    assert!(match_distance(&z.finite, &[r(w), r(-w)]) < 1e-12 * w, "{:?}", z.finite);
    assert!((w - 3.3015).abs() < 5e-5);
    assert_eq!(z.infinite_orders, vec![0, 2]);
    assert_eq!(z.finite.len() + z.infinite, 6);
    // ZOH at τ = 0.2: printed {−1, −1, 1.9359, 0.5166}.
    let dz = sys.c2d(0.2).unwrap().zeros().unwrap();
    assert_eq!(dz.finite.len(), 4, "{:?}", dz.finite);
    assert!(match_distance(&dz.finite, &[r(-1.0), r(-1.0), r(1.9359), r(0.5166)]) <= 5e-5, "{:?}", dz.finite);
    // Independent values (scipy QZ of the square pencil): 0.5165618, 1.93587681; the double zero
    // at −1 comes from two decoupled channels (semisimple), so it is computed accurately.
    assert!(match_distance(&dz.finite, &[r(-1.0), r(-1.0), r(1.93587681), r(0.5165618)]) <= 1e-7);
    assert_eq!(dz.infinite, 2);
}

#[test]
fn dc_motor_zeros_of_section_5_5_2() {
    let gp = m(&[&[1.0, 0.0646, 0.0065], &[0.0, 0.6282, 0.0791], &[0.0, -0.3591, -0.0430]]);
    let hp = m(&[&[0.0405], &[1.1060], &[1.5651]]);
    let cp = m(&[&[1.0, 0.0, 0.0]]);
    let z = zeros_of(gp.as_ref(), hp.as_ref(), cp.as_ref());
    // From the printed (rounded) data the zeros are {−1.39192, −0.03821}; the thesis prints
    // {−1.3911, −0.0376}. Perturbing every printed entry by ±5e-5 (its rounding) moves the zeros
    // over [−1.3984, −1.3852] and [−0.0398, −0.0367] (5000 samples, numpy), so the printed values
    // are only reproducible to 7e-3 and 2e-3 (errata: "very sensitive to the 4-decimal rounding").
    assert_eq!(z.finite.len(), 2);
    assert!((z.finite[0].re + 1.3911).abs() < 7e-3, "{:?}", z.finite);
    assert!((z.finite[1].re + 0.0376).abs() < 2e-3, "{:?}", z.finite);
    // Independent check on the same data (scipy QZ): −1.39192205, −0.03820511.
    assert!(match_distance(&z.finite, &[r(-1.39192205), r(-0.03820511)]) < 1e-7);
}

#[test]
fn sharav_schapiro_plant_of_section_5_5_1_has_a_zero_at_minus_1_5() {
    let g = m(&[&[0.0, 1.0], &[0.4, 0.2]]);
    let h = m(&[&[0.0], &[1.0]]);
    let c = m(&[&[1.5, 1.0]]);
    let z = zeros_of(g.as_ref(), h.as_ref(), c.as_ref());
    // c adj(zI − G) h = z + 1.5 exactly.
    assert_eq!(z.finite.len(), 1);
    assert!((z.finite[0] - r(-1.5)).norm() < 1e-14);
}

#[test]
fn beaver_fictitious_triple_of_section_3_4_has_no_zeros() {
    let g = m(&[
        &[0.9729, 0.0200, -0.0945, 0.0095],
        &[-1.1463, 0.8416, 0.1211, -0.0057],
        &[0.1728, -0.0054, 0.9727, 0.0008],
        &[-0.0574, 0.0920, 0.0262, 0.9998],
    ]);
    let h = m(&[&[-0.0008, 0.0174], &[-0.6082, 0.3055], &[-0.0771, -0.1958], &[-0.0320, 0.0139]]);
    let c = m(&[&[0.0, 1.0, 0.0, 0.0], &[0.0, 0.0, 1.0, 0.0], &[0.0, 0.0, 0.0, 1.0]]);
    let l = &c * inverse("G", g.as_ref(), "A1").unwrap();
    // §3.4: "the fictitious system (G, H, L), where L := CG⁻¹, does not have invariant zeros".
    let z = zeros_of(g.as_ref(), h.as_ref(), l.as_ref());
    assert!(z.finite.is_empty(), "{:?}", z.finite);
    assert_eq!(z.normal_rank, 4 + 2);
    assert_eq!(z.transfer_rank, 2);
    // A tall (3 outputs, 2 inputs) system: still no zeros for the measured outputs C.
    assert!(zeros_of(g.as_ref(), h.as_ref(), c.as_ref()).finite.is_empty());
}

// ---------------------------------------------------------------------------------------------
// Hand-built systems

/// Controllable canonical form of 1/den(s) with den monic of degree n (coefficients low to high,
/// without the leading 1): output row c gives numerator c₀ + c₁s + …
fn companion(den: &[f64]) -> (Mat<f64>, Mat<f64>) {
    let n = den.len();
    let a = Mat::from_fn(n, n, |i, j| {
        if i + 1 == j {
            1.0
        } else if i == n - 1 {
            -den[j]
        } else {
            0.0
        }
    });
    let b = Mat::from_fn(n, 1, |i, _| if i == n - 1 { 1.0 } else { 0.0 });
    (a, b)
}

#[test]
fn an_extra_output_removes_a_zero() {
    // den = (s + 1)(s + 2)(s + 4) = s³ + 7s² + 14s + 8; y₁ numerator (s − 0.5)(s − 3) = s² − 3.5s + 1.5.
    let (a, b) = companion(&[8.0, 14.0, 7.0]);
    let c1 = m(&[&[1.5, -3.5, 1.0]]);
    let z = zeros_of(a.as_ref(), b.as_ref(), c1.as_ref());
    assert!(match_distance(&z.finite, &[r(0.5), r(3.0)]) < 1e-13, "{:?}", z.finite);
    // y₂ numerator (s − 0.5)(s + 5) = s² + 4.5s − 2.5 shares the zero 0.5: the tall system keeps it.
    let c12 = m(&[&[1.5, -3.5, 1.0], &[-2.5, 4.5, 1.0]]);
    let z = zeros_of(a.as_ref(), b.as_ref(), c12.as_ref());
    assert!(match_distance(&z.finite, &[r(0.5)]) < 1e-13, "{:?}", z.finite);
    assert_eq!(z.transfer_rank, 1);
    // y₃ numerator 1 (no common factor): the zero disappears.
    let c13 = m(&[&[1.5, -3.5, 1.0], &[1.0, 0.0, 0.0]]);
    let z = zeros_of(a.as_ref(), b.as_ref(), c13.as_ref());
    assert!(z.finite.is_empty(), "{:?}", z.finite);
    // The wide dual system (Aᵀ, Cᵀ, Bᵀ) has the same zeros as the tall one.
    let at = a.transpose().to_owned();
    let z = zeros_of(at.as_ref(), c12.transpose(), b.transpose());
    assert!(match_distance(&z.finite, &[r(0.5)]) < 1e-13, "{:?}", z.finite);
}

#[test]
fn feedthrough_cases() {
    // Tall with D = [1; 1]: y₁ = (s − z₀)/(s + 1), y₂ = (s − z₀)/(s + 2) share the zero z₀ = 0.7.
    let z0 = 0.7;
    let a = m(&[&[-1.0, 0.0], &[0.0, -2.0]]);
    let b = m(&[&[1.0], &[1.0]]);
    let c = m(&[&[-z0 - 1.0, 0.0], &[0.0, -z0 - 2.0]]);
    let d = m(&[&[1.0], &[1.0]]);
    let z = invariant_zeros(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref()).unwrap();
    assert!(match_distance(&z.finite, &[r(z0)]) < 1e-14, "{:?}", z.finite);
    assert_eq!(z.infinite, 0);
    // Square, D invertible: the zeros are eig(A − BD⁻¹C) (here a complex pair).
    let a = m(&[&[0.0, 1.0], &[-2.0, -3.0]]);
    let b = m(&[&[0.0], &[1.0]]);
    let c = m(&[&[2.0, -1.0]]);
    let d = m(&[&[2.0]]);
    let z = invariant_zeros(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref()).unwrap();
    let reference = eigenvalues((&a - &b * &c * 0.5).as_ref()).unwrap();
    assert!(reference.iter().all(|x| x.im != 0.0));
    assert!(match_distance(&z.finite, &reference) < 1e-14);
    assert_eq!(z.finite[0], z.finite[1].conj(), "pairs are exact conjugates");
}

#[test]
fn zeros_at_infinity_only() {
    // Chain of 5 integrators: one infinite zero of order 5, no finite zeros.
    let n = 5;
    let a = Mat::from_fn(n, n, |i, j| if j == i + 1 { 1.0 } else { 0.0 });
    let b = Mat::from_fn(n, 1, |i, _| if i == n - 1 { 1.0 } else { 0.0 });
    let c = Mat::from_fn(1, n, |_, j| if j == 0 { 1.0 } else { 0.0 });
    let z = zeros_of(a.as_ref(), b.as_ref(), c.as_ref());
    assert!(z.finite.is_empty());
    assert_eq!(z.infinite_orders, vec![0, 0, 0, 0, 1]);
    assert_eq!(z.infinite, 5);
    // Two chains of lengths 2 and 3 driven separately: infinite zeros of orders 2 and 3.
    let a = odsmc_lti::linalg::blkdiag(&[
        m(&[&[0.0, 1.0], &[0.0, 0.0]]).as_ref(),
        m(&[&[0.0, 1.0, 0.0], &[0.0, 0.0, 1.0], &[0.0, 0.0, 0.0]]).as_ref(),
    ]);
    let b = m(&[&[0.0, 0.0], &[1.0, 0.0], &[0.0, 0.0], &[0.0, 0.0], &[0.0, 1.0]]);
    let c = m(&[&[1.0, 0.0, 0.0, 0.0, 0.0], &[0.0, 0.0, 1.0, 0.0, 0.0]]);
    let z = zeros_of(a.as_ref(), b.as_ref(), c.as_ref());
    assert!(z.finite.is_empty(), "{:?}", z.finite);
    assert_eq!(z.infinite_orders, vec![0, 1, 1]);
    assert_eq!(z.infinite, 5);
}

#[test]
fn decoupling_zeros_follow_the_normal_rank() {
    // State 3 (mode 0.3) is not driven (input decoupling zero); state 4 (mode −0.6) is not seen
    // and drives nothing that is seen (output decoupling zero). An unobservable eigenvector x
    // gives R(λ)[x; 0] = 0, a rank drop iff the normal rank is n + m (full column rank); an
    // uncontrollable left eigenvector gives one iff the normal rank is n + p. So: square systems
    // have both, tall systems (p > m, like the thesis' (G, H, L)) the unobservable modes, wide
    // systems (m > p) the uncontrollable ones.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let a0 = m(&[&[0.5, 1.0, 0.3, 0.0], &[0.0, 0.2, -0.4, 0.0], &[0.0, 0.0, 0.3, 0.0], &[0.4, 0.1, 0.2, -0.6]]);
    let b_two = m(&[&[1.0, 0.0], &[0.0, 1.0], &[0.0, 0.0], &[0.3, 0.7]]);
    let b_one = m(&[&[1.0], &[0.5], &[0.0], &[0.3]]);
    let c_three = m(&[&[1.0, 0.0, 0.5, 0.0], &[0.0, 1.0, 0.0, 0.0], &[1.0, 1.0, 1.0, 0.0]]);
    let c_two = c_three.as_ref().subrows(0, 2).to_owned();
    let c_one = m(&[&[1.0, 1.0, 1.0, 0.0]]);
    let (t, ti) = random_similarity(&mut rng, 4);
    let hide = |b: &Mat<f64>, c: &Mat<f64>| (&ti * &a0 * &t, &ti * b, c * &t);
    let cases: [(&Mat<f64>, &Mat<f64>, Vec<c64>); 3] = [
        // Square, CB = I invertible: n − m = 2 finite zeros, which are the two decoupling zeros.
        (&b_two, &c_two, vec![r(0.3), r(-0.6)]),
        // Tall (3 outputs, 2 inputs): only the unobservable mode.
        (&b_two, &c_three, vec![r(-0.6)]),
        // Wide (1 output, 2 inputs): only the uncontrollable mode.
        (&b_two, &c_one, vec![r(0.3)]),
    ];
    for (b, c, expected) in cases {
        let (a, b, c) = hide(b, c);
        let unc = odsmc_lti::analysis::uncontrollable_modes(a.as_ref(), b.as_ref()).unwrap();
        let uno = odsmc_lti::analysis::unobservable_modes(a.as_ref(), c.as_ref()).unwrap();
        assert!(match_distance(&unc, &[r(0.3)]) < 1e-12 && match_distance(&uno, &[r(-0.6)]) < 1e-12);
        let z = zeros_of(a.as_ref(), b.as_ref(), c.as_ref());
        // Eigenvalues of a 1×1 block after a similarity with cond ≤ 10: ≈ 1e-15.
        assert!(match_distance(&z.finite, &expected) < 1e-12, "p = {}: {:?}", c.nrows(), z.finite);
    }
    // Single input, single output: both decoupling zeros and the transmission zeros.
    let (a, b, c) = hide(&b_one, &c_one);
    let z = zeros_of(a.as_ref(), b.as_ref(), c.as_ref());
    assert_eq!(z.finite.len() + z.infinite, 4);
    assert!(
        z.finite.iter().any(|x| (x - r(0.3)).norm() < 1e-12) && z.finite.iter().any(|x| (x - r(-0.6)).norm() < 1e-12)
    );
}

// ---------------------------------------------------------------------------------------------
// Random systems with zeros known by construction

#[test]
fn random_square_systems_with_invertible_d() {
    // A = M + B D⁻¹ C with M = U diag-blocks Uᵀ (U orthogonal) of chosen eigenvalues: the zeros are
    // exactly eig(M) = eig(A − BD⁻¹C), well conditioned because M is normal.
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for &(n, k) in &[(3, 1), (6, 2), (10, 3), (20, 2), (40, 4)] {
        let mut target = Vec::new();
        let mut mb = Mat::<f64>::zeros(n, n);
        let mut i = 0;
        while i < n {
            let re = rng.random_range(-0.95..0.95);
            if i + 1 < n && rng.random_range(0.0..1.0) < 0.5 {
                let im = rng.random_range(0.05..0.5);
                mb[(i, i)] = re;
                mb[(i + 1, i + 1)] = re;
                mb[(i, i + 1)] = im;
                mb[(i + 1, i)] = -im;
                target.push(c64::new(re, im));
                target.push(c64::new(re, -im));
                i += 2;
            } else {
                mb[(i, i)] = re;
                target.push(r(re));
                i += 1;
            }
        }
        let (u, _, _) = odsmc_lti::linalg::svd_full(randn(&mut rng, n, n).as_ref()).unwrap();
        let mm = &u * &mb * u.transpose();
        let b = randn(&mut rng, n, k);
        let c = randn(&mut rng, k, n);
        let d = randn(&mut rng, k, k) + Mat::<f64>::identity(k, k) * 3.0;
        let a = &mm + &b * inverse("D", d.as_ref(), "test").unwrap() * &c;
        let z = invariant_zeros(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref()).unwrap();
        // Backward-stable reduction + QZ on data of norm ‖A‖ ≈ 10: normal-matrix eigenvalues move
        // by ≲ n·ε·‖S‖·(condition of the reduction); 1e-9 leaves a wide margin.
        let dist = match_distance(&z.finite, &target);
        assert!(dist < 1e-9, "n = {n}, m = p = {k}: distance {dist:.3e}");
        assert_eq!(z.infinite, 0);
        assert_eq!(z.normal_rank, n + k);
    }
}

#[test]
fn random_non_square_systems_with_known_decoupling_zeros() {
    // Wide (m > p): A = [[A₁, A₁₂], [0, A₂]], B = [B₁; 0], so the modes of A₂ are uncontrollable
    // (input decoupling zeros). Tall (p > m): A = [[A₁, 0], [A₂₁, A₂]], C = [C₁, 0], so they are
    // unobservable (output decoupling zeros). Either way they are zeros (see the test above) and
    // the only ones, because the rest is a generic non-square system (no transmission zeros).
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for &(n1, n2, mi, p) in &[(3, 1, 1, 2), (5, 2, 2, 3), (6, 3, 3, 1), (8, 2, 1, 3), (12, 4, 4, 2)] {
        let n = n1 + n2;
        let a2 = Mat::from_fn(n2, n2, |i, j| {
            if i == j {
                -0.8 + 1.5 * (i as f64) / n2 as f64
            } else if j == i + 1 {
                0.3
            } else {
                0.0
            }
        });
        let mut a = randn(&mut rng, n, n) * 0.3;
        let mut b = randn(&mut rng, n, mi);
        let mut c = randn(&mut rng, p, n);
        for i in 0..n2 {
            for j in 0..n2 {
                a[(n1 + i, n1 + j)] = a2[(i, j)];
            }
            if mi > p {
                (0..n1).for_each(|j| a[(n1 + i, j)] = 0.0);
                (0..mi).for_each(|j| b[(n1 + i, j)] = 0.0);
            } else {
                (0..n1).for_each(|j| a[(j, n1 + i)] = 0.0);
                (0..p).for_each(|j| c[(j, n1 + i)] = 0.0);
            }
        }
        let target: Vec<c64> = (0..n2).map(|i| r(a2[(i, i)])).collect();
        let (t, ti) = random_similarity(&mut rng, n);
        let at = &ti * &a * &t;
        let bt = &ti * &b;
        let ct = &c * &t;
        let z = zeros_of(at.as_ref(), bt.as_ref(), ct.as_ref());
        // The hidden block is a Jordan-like upper bidiagonal with distinct eigenvalues; its
        // eigenvalues are computed to ≈ 1e-13 after the cond ≤ 10 similarity.
        let dist = match_distance(&z.finite, &target);
        assert!(dist < 1e-9, "n = {n}, m = {mi}, p = {p}: zeros {:?}", z.finite);
        assert_eq!(z.normal_rank, n + mi.min(p));
        for zz in &z.finite {
            // Rank drop of R(z) below the normal rank, checked directly.
            let s = rosenbrock_sv(
                at.as_ref(),
                bt.as_ref(),
                ct.as_ref(),
                Mat::<f64>::zeros(p, mi).as_ref(),
                *zz,
                z.normal_rank - 1,
            );
            assert!(s < 1e-10, "σ_{{r}}(R(z))/σ_1 = {s:.3e} at z = {zz}");
        }
    }
}

#[test]
fn random_square_systems_without_feedthrough_satisfy_the_degree_identity() {
    // For square systems with a regular pencil: #finite zeros + Σ orders of infinite zeros = n.
    // Each finite zero is checked by the rank drop of R(z); the normal rank by R at a random point.
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for &(n, k) in &[(4, 1), (6, 2), (9, 3), (15, 2), (25, 5)] {
        let a = randn(&mut rng, n, n) * (1.0 / (n as f64).sqrt());
        let b = randn(&mut rng, n, k);
        let c = randn(&mut rng, k, n);
        let d = Mat::<f64>::zeros(k, k);
        let z = invariant_zeros(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref()).unwrap();
        assert_eq!(z.finite.len() + z.infinite, n, "n = {n}, m = p = {k}");
        assert_eq!(z.infinite_orders, vec![k], "generic CB is invertible: k infinite zeros of order 1");
        assert_eq!(z.normal_rank, n + k);
        let s_generic = rosenbrock_sv(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref(), c64::new(0.37, 0.61), n + k - 1);
        assert!(s_generic > 1e-6);
        for zz in &z.finite {
            let s = rosenbrock_sv(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref(), *zz, n + k - 1);
            assert!(s < 1e-11, "n = {n}: σ_min(R(z))/σ_max = {s:.3e} at z = {zz}");
        }
        // Invariance under a similarity transformation (cond ≤ 10); zeros of random systems can
        // be moderately ill conditioned, hence the relative 1e-8.
        let (t, ti) = random_similarity(&mut rng, n);
        let z2 = zeros_of((&ti * &a * &t).as_ref(), (&ti * &b).as_ref(), (&c * &t).as_ref());
        let scale = z.finite.iter().map(|x| x.norm()).fold(1.0, f64::max);
        assert!(match_distance(&z.finite, &z2.finite) < 1e-8 * scale, "n = {n}");
    }
}

#[test]
fn zeros_are_invariant_under_similarity_and_io_scaling() {
    let mut rng = ChaCha8Rng::seed_from_u64(10);
    let sys = pvtol(0.9, 9.81).c2d(0.2).unwrap();
    let z0 = sys.zeros().unwrap();
    let (t, ti) = random_similarity(&mut rng, 6);
    let a = &ti * sys.a() * &t;
    let b = &ti * sys.b();
    let c = sys.c() * &t;
    // Badly scaled inputs and outputs (1e-6, 1e5): balancing removes the scaling.
    let su = m(&[&[1e-6, 0.0], &[0.0, 3.0]]);
    let sy = m(&[&[1e5, 0.0], &[0.0, 0.2]]);
    let z1 = zeros_of(a.as_ref(), (&b * &su).as_ref(), (&sy * &c).as_ref());
    assert!(match_distance(&z0.finite, &z1.finite) < 1e-8, "{:?} vs {:?}", z0.finite, z1.finite);
    assert_eq!(z0.infinite_orders, z1.infinite_orders);
    // The option `balance: false` is honoured and gives the same zeros on well-scaled data.
    let z2 = invariant_zeros_with(
        a.as_ref(),
        b.as_ref(),
        c.as_ref(),
        Mat::<f64>::zeros(2, 2).as_ref(),
        &ZerosOptions { balance: false, ..Default::default() },
    )
    .unwrap();
    assert!(match_distance(&z0.finite, &z2.finite) < 1e-8);
}

#[test]
fn the_rank_tolerance_decides_the_structure() {
    // G(s) = (δs + 1)/(s² + 3s + 2) with δ = 1e-9: relative degree 1 and a finite zero at −1/δ for
    // the default tolerance (≈ 4ε‖S‖ ≪ δ); with a relative tolerance above δ, CB = δ counts as
    // zero: relative degree 2, no finite zero.
    let a = m(&[&[0.0, 1.0], &[-2.0, -3.0]]);
    let b = m(&[&[0.0], &[1.0]]);
    let c = m(&[&[1.0, 1e-9]]);
    let d = Mat::<f64>::zeros(1, 1);
    let tight = invariant_zeros(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref()).unwrap();
    assert_eq!(tight.finite.len(), 1);
    // The zero −1e9 of a polynomial with coefficients 1e-9 and 1: relative accuracy ≈ 1e-7.
    assert!((tight.finite[0].re + 1e9).abs() < 1e-6 * 1e9, "{:?}", tight.finite);
    assert_eq!(tight.infinite_orders, vec![1]);
    let opts = ZerosOptions { rel_tol: Some(1e-6), ..Default::default() };
    let loose = invariant_zeros_with(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref(), &opts).unwrap();
    assert!(loose.tol > tight.tol);
    assert!(loose.finite.is_empty(), "{:?}", loose.finite);
    assert_eq!(loose.infinite_orders, vec![0, 1]);
    let opts = ZerosOptions { rel_tol: Some(-1.0), ..Default::default() };
    let e = invariant_zeros_with(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref(), &opts).unwrap_err();
    assert!(matches!(e, LtiError::InvalidArgument { .. }));
}

#[test]
fn dimension_and_value_errors() {
    let a = Mat::<f64>::identity(2, 2);
    let e = invariant_zeros(
        a.as_ref(),
        Mat::<f64>::zeros(3, 1).as_ref(),
        Mat::<f64>::zeros(1, 2).as_ref(),
        Mat::<f64>::zeros(1, 1).as_ref(),
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "B has the wrong size: expected 2 rows (n, as A), found 3×1");
    let e = invariant_zeros(
        a.as_ref(),
        Mat::<f64>::zeros(2, 1).as_ref(),
        Mat::<f64>::zeros(1, 2).as_ref(),
        Mat::<f64>::zeros(2, 1).as_ref(),
    )
    .unwrap_err();
    assert!(matches!(e, LtiError::DimensionMismatch { .. }));
    let mut c = Mat::<f64>::zeros(1, 2);
    c[(0, 1)] = f64::INFINITY;
    let e = invariant_zeros(a.as_ref(), Mat::<f64>::zeros(2, 1).as_ref(), c.as_ref(), Mat::<f64>::zeros(1, 1).as_ref())
        .unwrap_err();
    assert!(matches!(e, LtiError::NonFinite { .. }));
}
