//! The runtime against independent facts: the library's `Controller::step` (bitwise in `f64`), a
//! rigorous forward-error bound (`f32`), hand-derived saturation / anti-windup sequences, the
//! bumpless identity `C M = I`, the fault contract, and windup on the thesis's DC-motor rig
//! (§5.5.2, Fig 5.5.5).
// Index loops mirror the matrix formulas of the error bounds.
#![allow(clippy::needless_range_loop)]

mod common;

use common::{random_matrices, random_vec, rng, to_lti};
use odsmc_runtime::{Config, ConfigError, Controller, Fault, Matrices, ResetError, Saturation};

/// Runs the runtime (`f64`) and `odsmc_lti::Controller::step` side by side on `steps` seeded
/// random samples and returns the number of compared values; panics on the first difference in
/// any bit of `u` or `x_c`.
fn bitwise_vs_library<const NX: usize, const NY: usize, const NR: usize, const NU: usize>(
    seed: u64,
    n_int: usize,
    steps: usize,
) -> usize {
    let mut g = rng(seed);
    let m = random_matrices::<NX, NY, NR, NU>(&mut g, n_int);
    let lti = to_lti(&m);
    let mut k = Controller::new(Config::linear(m)).unwrap();
    let (mut xc, mut u, mut scratch) = (vec![0.0; NX], vec![0.0; NU], vec![0.0; NX]);
    let mut compared = 0;
    for step in 0..steps {
        let y = random_vec::<NY>(&mut g, 2.0);
        let r = random_vec::<NR>(&mut g, 2.0);
        let s = k.step(&y, &r);
        lti.step(&mut xc, &y, &r, &mut u, &mut scratch);
        assert!(s.is_ok());
        for i in 0..NU {
            assert_eq!(s.u[i].to_bits(), u[i].to_bits(), "seed {seed} step {step}: u[{i}] {} vs {}", s.u[i], u[i]);
        }
        for i in 0..NX {
            assert_eq!(k.state()[i].to_bits(), xc[i].to_bits(), "seed {seed} step {step}: x_c[{i}]");
        }
        compared += NU + NX;
    }
    compared
}

#[test]
fn f64_runtime_is_bitwise_identical_to_the_library() {
    // Same products, same summation order, no FMA in either: IEEE arithmetic gives identical bits.
    let mut n = 0;
    n += bitwise_vs_library::<3, 2, 1, 2>(1, 0, 20_000);
    n += bitwise_vs_library::<4, 1, 1, 1>(2, 1, 20_000);
    n += bitwise_vs_library::<5, 2, 2, 2>(3, 2, 20_000);
    n += bitwise_vs_library::<0, 2, 0, 1>(4, 0, 1_000);
    n += bitwise_vs_library::<2, 0, 1, 1>(5, 0, 1_000);
    assert!(n > 300_000);
}

/// `γ_k = k u / (1 − k u)` (Higham, Accuracy and Stability of Numerical Algorithms, (3.8)).
fn gamma(k: usize, unit_roundoff: f64) -> f64 {
    let ku = k as f64 * unit_roundoff;
    ku / (1.0 - ku)
}

/// Runs the runtime in `f32` against the library in `f64` and checks, every step, the rigorous
/// bound of the crate documentation ("Precision"): with `e₃₂` bounding the `f32` state error and
/// `e₆₄` the library's own (both against exact arithmetic on the `f64` data),
/// `e(k+1) ≤ |A| e(k) + γ_{n+2} (|A||x| + |B_y||y| + |B_r||r|)`, and the same with `C, D_y, D_r`
/// for `u`. Returns `(max |û − u|, max bound on it, max |u|)`.
fn f32_within_bound<const NX: usize, const NY: usize, const NR: usize, const NU: usize>(
    seed: u64,
    n_int: usize,
    steps: usize,
) -> (f64, f64, f64) {
    let mut g = rng(seed);
    let m = random_matrices::<NX, NY, NR, NU>(&mut g, n_int);
    let lti = to_lti(&m);
    let mut k32 = Controller::new(Config::linear(m.convert::<f32>())).unwrap();
    let (mut xc, mut u, mut scratch) = (vec![0.0; NX], vec![0.0; NU], vec![0.0; NX]);
    let n = NX + NY + NR;
    let (g32, g64) = (gamma(n + 2, f32::EPSILON as f64 / 2.0), gamma(n + 2, f64::EPSILON / 2.0));
    let (mut e32, mut e64) = ([0.0f64; NX], [0.0f64; NX]);
    let (mut worst_err, mut worst_bound, mut umax) = (0.0f64, 0.0f64, 0.0f64);
    for step in 0..steps {
        let y = random_vec::<NY>(&mut g, 2.0);
        let r = random_vec::<NR>(&mut g, 2.0);
        let x32: [f64; NX] = core::array::from_fn(|i| f64::from(k32.state()[i]));
        let x64: [f64; NX] = core::array::from_fn(|i| xc[i]);
        // |P| e + γ (|P||x| + |Q||y| + |R||r|) for one row set.
        let row_bound = |p: &[f64], q: &[f64], rr: &[f64], e: &[f64], x: &[f64], gm: f64| -> f64 {
            let mut prop = 0.0;
            let mut mag = 0.0;
            for j in 0..NX {
                prop += p[j].abs() * e[j];
                mag += p[j].abs() * x[j].abs();
            }
            for j in 0..NY {
                mag += q[j].abs() * y[j].abs();
            }
            for j in 0..NR {
                mag += rr[j].abs() * r[j].abs();
            }
            prop + gm * mag
        };
        let y32: [f32; NY] = core::array::from_fn(|i| y[i] as f32);
        let r32: [f32; NR] = core::array::from_fn(|i| r[i] as f32);
        let s = k32.step(&y32, &r32);
        lti.step(&mut xc, &y, &r, &mut u, &mut scratch);
        for i in 0..NU {
            let b = row_bound(&m.c[i], &m.d_y[i], &m.d_r[i], &e32, &x32, g32)
                + row_bound(&m.c[i], &m.d_y[i], &m.d_r[i], &e64, &x64, g64);
            let err = (f64::from(s.u[i]) - u[i]).abs();
            assert!(err <= b, "seed {seed} step {step}: |u32 − u64| = {err:e} > bound {b:e}");
            worst_err = worst_err.max(err);
            worst_bound = worst_bound.max(b);
            umax = umax.max(u[i].abs());
        }
        let mut n32 = [0.0; NX];
        let mut n64 = [0.0; NX];
        for i in 0..NX {
            n32[i] = row_bound(&m.a[i], &m.b_y[i], &m.b_r[i], &e32, &x32, g32);
            n64[i] = row_bound(&m.a[i], &m.b_y[i], &m.b_r[i], &e64, &x64, g64);
            let err = (f64::from(k32.state()[i]) - xc[i]).abs();
            assert!(err <= n32[i] + n64[i], "seed {seed} step {step}: state error {err:e} > bound");
        }
        e32 = n32;
        e64 = n64;
    }
    (worst_err, worst_bound, umax)
}

#[test]
fn f32_runtime_stays_within_the_forward_error_bound() {
    // Stable controllers: the bound stays at a few f32 ulps of the signal for all 20 000 steps.
    for (seed, (err, bound, umax)) in [
        (11, f32_within_bound::<3, 2, 1, 2>(11, 0, 20_000)),
        (12, f32_within_bound::<6, 3, 3, 3>(12, 0, 20_000)),
        (13, f32_within_bound::<0, 2, 0, 1>(13, 0, 2_000)),
    ] {
        eprintln!("f32 seed {seed}: max |û−u| = {err:.3e}, max bound = {bound:.3e}, max |u| = {umax:.3}");
        assert!(err <= bound);
        // A bound above 1e-4·max|u| would mean the f32 runtime is not fit for purpose here.
        assert!(bound <= 1e-4 * umax, "seed {seed}: bound {bound:e} vs max |u| {umax}");
    }
    // Integrator states (A = I rows) accumulate rounding: the bound grows linearly in k, the
    // actual error (a random walk) far more slowly.
    let (err, bound, umax) = f32_within_bound::<4, 1, 1, 1>(14, 1, 20_000);
    eprintln!("f32 with integrator: max |û−u| = {err:.3e}, max bound = {bound:.3e}, max |u| = {umax:.3}");
    assert!(err <= bound && err <= 1e-4 * umax.max(1.0), "err {err:e}, bound {bound:e}, max|u| {umax}");
}

fn dc_motor_law(cfg: impl FnOnce(Config<f64, 1, 1, 1, 1>) -> Config<f64, 1, 1, 1, 1>) -> Controller<f64, 1, 1, 1, 1> {
    // The static integral ODSMC of §5.5.2: u = 0.7538 x_r − 0.6675 y_p + 0.0226 r,
    // x_r(k+1) = x_r(k) + τ (r(k) − y_p(k)), τ = 0.03 s (errata 9: y = col(x_r, y_p)).
    let tau = 0.03;
    let m = Matrices::<f64, 1, 1, 1, 1> {
        a: [[1.0]],
        b_y: [[-tau]],
        b_r: [[tau]],
        c: [[0.7538]],
        d_y: [[-0.6675]],
        d_r: [[0.0226]],
    };
    Controller::new(cfg(Config::linear(m).with_integrator_states([true]))).unwrap()
}

#[test]
fn saturation_clips_and_reports_without_touching_the_state() {
    let mut k = dc_motor_law(|c| c.with_saturation(Saturation { u_min: [-0.2], u_max: [f64::INFINITY] }));
    // u = −0.6675·1 = −0.6675 → clipped to −0.2; the integrator still integrates (no anti-windup).
    let s = k.step(&[1.0], &[0.0]);
    assert_eq!(s.u, [-0.2]);
    assert_eq!(s.saturated, [true]);
    assert!((k.state()[0] + 0.03).abs() < 1e-15);
    // Upper side unbounded: u = 0.6675 + 0.7538·(−0.03) passes.
    let s = k.step(&[-1.0], &[0.0]);
    assert_eq!(s.saturated, [false]);
    assert!((s.u[0] - (0.7538 * -0.03 + 0.6675)).abs() < 1e-15);
}

/// The shaft held at θ_h = 1 rad with r = 0 (Fig 5.5.5): x_r(k) = −0.03 k, so
/// u(k) = −0.7538·0.03·k − 0.6675, which first falls below −1 at k = 15 (0.3325/0.022614 = 14.7).
#[test]
fn conditional_integration_freezes_the_integrator_at_the_hand_derived_sample() {
    let sat = Saturation { u_min: [-1.0], u_max: [1.0] };
    let mut k = dc_motor_law(|c| c.with_saturation(sat).with_conditional_integration(true));
    for step in 0..200 {
        let s = k.step(&[1.0], &[0.0]);
        let expected_x = -0.03 * ((step + 1).min(15) as f64);
        assert!((k.state()[0] - expected_x).abs() < 1e-12, "step {step}: x_r = {}", k.state()[0]);
        assert_eq!(s.saturated[0], step >= 15, "step {step}");
    }
    // With y = −1 the law gives u = 0.7538·(−0.45) + 0.6675 = 0.328, inside the limits, so the
    // integrator advances again (+0.03).
    let s = k.step(&[-1.0], &[0.0]);
    assert!(!s.saturated[0]);
    assert!((k.state()[0] - (-0.45 + 0.03)).abs() < 1e-12);
}

/// Back-calculation with g = 1, K_aw = 1/C: once saturated, the next unsaturated output is
/// u_sat + C·Δ = −1 − 0.7538·0.03 exactly, and stays there while the shaft is held.
#[test]
fn back_calculation_holds_the_unsaturated_output_one_increment_beyond_the_limit() {
    let sat = Saturation { u_min: [-1.0], u_max: [1.0] };
    let mut k = dc_motor_law(|c| c.with_saturation(sat).with_back_calculation([[1.0 / 0.7538]]));
    let c = 0.7538;
    let mut first_sat = None;
    for step in 0..200 {
        let x_before = k.state()[0];
        let s = k.step(&[1.0], &[0.0]);
        let u_lin = c * x_before - 0.6675;
        if s.saturated[0] && first_sat.is_none() {
            first_sat = Some(step);
        }
        if let Some(k0) = first_sat
            && step > k0
        {
            assert!((u_lin - (-1.0 - c * 0.03)).abs() < 1e-12, "step {step}: u = {u_lin}");
        }
    }
    assert_eq!(first_sat, Some(15));
}

#[test]
fn faults_latch_give_the_safe_output_and_keep_the_state() {
    let mut k = dc_motor_law(|c| c.with_safe_output([0.125]));
    k.step(&[0.5], &[0.0]);
    let x = *k.state();
    for (y, r, fault) in [
        ([f64::NAN], [0.0], Fault::Measurement { index: 0 }),
        ([0.0], [f64::INFINITY], Fault::Reference { index: 0 }),
        ([f64::NEG_INFINITY], [f64::NAN], Fault::Measurement { index: 0 }),
    ] {
        k.clear_fault();
        let s = k.step(&y, &r);
        assert_eq!((s.u, s.fault, k.fault()), ([0.125], Some(fault), Some(fault)));
        assert_eq!(k.state(), &x);
        // Latched: a good sample still gets the safe output, the state is untouched.
        let s = k.step(&[0.1], &[0.0]);
        assert_eq!((s.u, s.fault), ([0.125], Some(fault)));
        assert_eq!(k.state(), &x);
    }
    k.clear_fault();
    assert!(k.step(&[0.1], &[0.0]).is_ok());

    // Finite inputs, overflowing arithmetic: 1e300·1e300 = ∞ → Overflow, state kept.
    let m = Matrices::<f64, 1, 1, 0, 1> { a: [[1e300]], b_y: [[1.0]], b_r: [[]], c: [[1.0]], d_y: [[0.0]], d_r: [[]] };
    let mut k = Controller::new(Config::linear(m)).unwrap();
    k.step(&[1e300], &[]);
    assert_eq!(k.state(), &[1e300]);
    let s = k.step(&[0.0], &[]);
    assert_eq!((s.u, s.fault), ([0.0], Some(Fault::Overflow)));
    assert_eq!(k.state(), &[1e300]);
    // Bumpless reset is the way back in: continuous at u = 0.5.
    k.bumpless_reset(&[0.0], &[], &[0.5]).unwrap();
    assert_eq!(k.fault(), None);
    assert_eq!(k.step(&[0.0], &[]).u, [0.5]);
}

fn bumpless_case<const NX: usize, const NY: usize, const NR: usize, const NU: usize>(seed: u64, n_int: usize) {
    let mut g = rng(seed);
    let m = random_matrices::<NX, NY, NR, NU>(&mut g, n_int);
    let ints: [bool; NX] = core::array::from_fn(|i| i < n_int);
    let mut k = Controller::new(Config::linear(m).with_integrator_states(ints)).unwrap();
    for _ in 0..50 {
        k.step(&random_vec(&mut g, 1.0), &random_vec(&mut g, 1.0));
    }
    let (map, sel) = k.reset_map().map(|(m, s)| (*m, *s)).expect("random C has full row rank");
    // C M = I on the selected columns (the identity the reset relies on), to 1e-12: M is built
    // from an LDLᵀ of a well-conditioned random Gram matrix.
    for i in 0..NU {
        for j in 0..NU {
            let cm: f64 = (0..NX).map(|q| m.c[i][q] * map[q][j]).sum();
            assert!((cm - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12, "seed {seed}: (CM)[{i}][{j}] = {cm}");
        }
    }
    let before = *k.state();
    let (y, r, u_now) = (random_vec::<NY>(&mut g, 1.0), random_vec::<NR>(&mut g, 1.0), random_vec::<NU>(&mut g, 3.0));
    k.bumpless_reset(&y, &r, &u_now).unwrap();
    // Integrator-only reset when C_I has full row rank (random C_I: iff n_int ≥ NU); the
    // states outside S are kept bitwise.
    let only_int = n_int >= NU;
    for q in 0..NX {
        assert_eq!(sel[q], !only_int || q < n_int, "seed {seed}: reset set");
        if !sel[q] {
            assert_eq!(k.state()[q], before[q]);
        }
    }
    let s = k.step(&y, &r);
    for i in 0..NU {
        assert!((s.u[i] - u_now[i]).abs() < 1e-12, "seed {seed}: u = {:?} vs {:?}", s.u, u_now);
    }
}

#[test]
fn bumpless_reset_makes_the_next_output_equal_the_held_actuator_value() {
    bumpless_case::<3, 2, 1, 2>(21, 0);
    bumpless_case::<5, 2, 2, 2>(22, 2); // integrators only
    bumpless_case::<4, 1, 1, 1>(23, 1);
    bumpless_case::<4, 3, 3, 3>(24, 1); // C_I rank 1 < 3: falls back to all states
    // Order 0: nothing to reset, refused, nothing changed.
    let m = Matrices::<f64, 0, 1, 0, 1> { a: [], b_y: [], b_r: [], c: [[]], d_y: [[2.0]], d_r: [[]] };
    let mut k = Controller::new(Config::linear(m)).unwrap();
    assert!(!k.bumpless_available());
    assert_eq!(k.bumpless_reset(&[1.0], &[], &[0.0]), Err(ResetError::NotReachable));
    // Rank-deficient C (two equal rows, two states) → refused.
    let m = Matrices::<f64, 2, 1, 0, 2> {
        a: [[0.5, 0.0], [0.0, 0.5]],
        b_y: [[1.0], [1.0]],
        b_r: [[], []],
        c: [[1.0, 2.0], [1.0, 2.0]],
        d_y: [[0.0], [0.0]],
        d_r: [[], []],
    };
    let mut k = Controller::new(Config::linear(m)).unwrap();
    assert_eq!(k.bumpless_reset(&[1.0], &[], &[0.0, 0.0]), Err(ResetError::NotReachable));
    let mut k = dc_motor_law(|c| c);
    assert_eq!(k.bumpless_reset(&[f64::NAN], &[0.0], &[0.0]), Err(ResetError::NonFiniteInput));
    assert_eq!(k.set_state(&[f64::INFINITY]), Err(ResetError::NonFiniteInput));
}

#[test]
fn invalid_configurations_are_typed_errors_with_clear_messages() {
    let m = || Matrices::<f64, 1, 1, 1, 1> {
        a: [[1.0]],
        b_y: [[1.0]],
        b_r: [[1.0]],
        c: [[1.0]],
        d_y: [[1.0]],
        d_r: [[1.0]],
    };
    let mut bad = m();
    bad.d_r[0][0] = f64::NAN;
    let e = Controller::new(Config::linear(bad)).unwrap_err();
    assert_eq!(e, ConfigError::NonFinite { matrix: "D_r", row: 0, col: 0 });
    assert_eq!(e.to_string(), "controller matrix D_r has a non-finite entry at (0, 0)");
    let sat = |lo: f64, hi: f64| Saturation { u_min: [lo], u_max: [hi] };
    let cases: [(Config<f64, 1, 1, 1, 1>, ConfigError); 7] = [
        (Config::linear(m()).with_saturation(sat(1.0, -1.0)), ConfigError::SaturationEmpty { channel: 0 }),
        (
            Config::linear(m()).with_saturation(sat(f64::INFINITY, f64::INFINITY)),
            ConfigError::SaturationEmpty { channel: 0 },
        ),
        (Config::linear(m()).with_saturation(sat(f64::NAN, 1.0)), ConfigError::SaturationNaN { channel: 0 }),
        (Config::linear(m()).with_saturation(sat(0.5, 1.0)), ConfigError::SafeOutputOutsideLimits { channel: 0 }),
        (Config::linear(m()).with_safe_output([f64::INFINITY]), ConfigError::SafeOutputNonFinite { channel: 0 }),
        (Config::linear(m()).with_conditional_integration(true), ConfigError::AntiWindupWithoutSaturation),
        (
            Config::linear(m()).with_saturation(sat(-1.0, 1.0)).with_conditional_integration(true),
            ConfigError::ConditionalWithoutIntegrators,
        ),
    ];
    for (cfg, err) in cases {
        assert_eq!(Controller::new(cfg).unwrap_err(), err);
    }
    assert_eq!(
        ConfigError::AntiWindupWithoutSaturation.to_string(),
        "anti-windup needs output saturation limits (without them u is never clipped)"
    );
    let cfg = Config::linear(m()).with_saturation(sat(-1.0, 1.0)).with_back_calculation([[f64::NAN]]);
    assert_eq!(
        Controller::new(cfg).unwrap_err(),
        ConfigError::NonFinite { matrix: "back-calculation gain", row: 0, col: 0 }
    );
}

/// The thesis's DC-motor model (§5.5.2, τ = 0.03 s; states position, velocity, current).
struct Motor {
    x: [f64; 3],
}

impl Motor {
    const G: [[f64; 3]; 3] = [[1.0, 0.0646, 0.0065], [0.0, 0.6282, 0.0791], [0.0, -0.3591, -0.0430]];
    const H: [f64; 3] = [0.0405, 1.1060, 1.5651];
    fn step(&mut self, u: f64, held_at: Option<f64>) {
        let x = self.x;
        for i in 0..3 {
            self.x[i] = (0..3).map(|j| Self::G[i][j] * x[j]).sum::<f64>() + Self::H[i] * u;
        }
        if let Some(theta) = held_at {
            // Held shaft: position pinned, no motion; the current still responds to u.
            self.x[0] = theta;
            self.x[1] = 0.0;
        }
    }
}

/// Displace-and-hold (Fig 5.5.5): shaft held at 1 rad for 3 s under |u| ≤ 1, then released for
/// 12 s. Returns (x_r at release, most negative position after release, |y| at the end).
fn hold_and_release(mut k: Controller<f64, 1, 1, 1, 1>) -> (f64, f64, f64) {
    let mut p = Motor { x: [1.0, 0.0, 0.0] };
    let (hold, release) = (100, 400);
    let mut x_release = 0.0;
    let mut undershoot: f64 = 0.0;
    for step in 0..hold + release {
        let s = k.step(&[p.x[0]], &[0.0]);
        assert!(s.is_ok());
        p.step(s.u[0], (step < hold).then_some(1.0));
        if step + 1 == hold {
            x_release = k.state()[0];
        }
        if step >= hold {
            undershoot = undershoot.min(p.x[0]);
        }
    }
    (x_release, undershoot, p.x[0].abs())
}

#[test]
fn anti_windup_limits_the_integrator_and_the_overshoot_after_the_shaft_is_released() {
    let sat = Saturation { u_min: [-1.0], u_max: [1.0] };
    let (x_plain, under_plain, end_plain) = hold_and_release(dc_motor_law(|c| c.with_saturation(sat)));
    let (x_cond, under_cond, end_cond) =
        hold_and_release(dc_motor_law(|c| c.with_saturation(sat).with_conditional_integration(true)));
    let (x_bc, under_bc, end_bc) =
        hold_and_release(dc_motor_law(|c| c.with_saturation(sat).with_back_calculation([[1.0 / 0.7538]])));
    eprintln!(
        "x_r at release / undershoot / final |y|: plain {x_plain:.4} {under_plain:.4} {end_plain:.1e}, conditional {x_cond:.4} {under_cond:.4} {end_cond:.1e}, back-calculation {x_bc:.4} {under_bc:.4} {end_bc:.1e}"
    );
    // Without anti-windup the integrator integrates the full 1 rad error for 100 samples.
    assert!((x_plain + 3.0).abs() < 1e-12, "x_r = {x_plain}");
    // Conditional integration: frozen at sample 15 (hand-derived above).
    assert!((x_cond + 0.45).abs() < 1e-12, "x_r = {x_cond}");
    // Back-calculation: C x_r − 0.6675 = −1 − 0.7538·0.03 ⇒ x_r = (−0.3325 − 0.022614)/0.7538.
    assert!((x_bc - (-0.3325 - 0.7538 * 0.03) / 0.7538).abs() < 1e-12, "x_r = {x_bc}");
    // Windup shows as overshoot past the reference after release; anti-windup removes most of it.
    assert!(under_plain < -0.1, "plain undershoot {under_plain}");
    assert!(under_cond > 0.5 * under_plain && under_bc > 0.5 * under_plain, "{under_cond}, {under_bc}");
    // All three settle back to the reference (the loop is stable: poles 0.80 ± 0.10i, 0.95, 0).
    for end in [end_plain, end_cond, end_bc] {
        assert!(end < 1e-3, "final |y| = {end}");
    }
}
