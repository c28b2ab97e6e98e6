//! Engine tests: ZOH propagation against `c2d`, integrator convergence, the CSV contract,
//! seeded determinism, divergence handling and dimension checks.

use faer::Mat;
use odsmc_lti::{Controller, StateSpace};
use odsmc_sim::integrate::DopriSettings;
use odsmc_sim::law::{ControlLaw, LtiLaw, StateLayout};
use odsmc_sim::signal::{Disturbance, DisturbanceTerm, Noise, NoiseKind, Reference};
use odsmc_sim::{Integrator, Plant, SimOptions, simulate};

fn m(rows: &[&[f64]]) -> Mat<f64> {
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// A lightly damped 3-state continuous plant (two inputs, one output) and a stabilising static
/// gain for it at τ = 0.05 (checked below through the closed-loop poles).
fn plant_and_law() -> (StateSpace, Controller) {
    let a = m(&[&[0.0, 1.0, 0.0], &[-4.0, -0.4, 1.0], &[0.0, 0.0, -3.0]]);
    let b = m(&[&[0.0, 0.0], &[1.0, 0.0], &[0.0, 2.0]]);
    let c = m(&[&[1.0, 0.0, 0.0], &[0.0, 1.0, 0.0]]);
    let sys = StateSpace::continuous(a, b, c).unwrap();
    let k = Controller::static_gain(0.05, m(&[&[-1.0, -1.5], &[0.0, -0.5]])).unwrap();
    (sys, k)
}

fn opts(duration: f64) -> SimOptions {
    SimOptions {
        sample_time: 0.05,
        duration,
        initial_state: Some(vec![0.5, -0.2, 0.3]),
        disturbance: Disturbance {
            terms: vec![DisturbanceTerm::Sine { amplitude: vec![0.3, -0.1], omega: 2.0, phase: 0.4 }],
        },
        ..Default::default()
    }
}

#[test]
fn static_gain_is_stabilising() {
    let (sys, k) = plant_and_law();
    let d = sys.c2d(0.05).unwrap();
    let (acl, _) = k.closed_loop(&d).unwrap();
    let rho = odsmc_lti::linalg::spectral_radius(acl.as_ref()).unwrap();
    assert!(rho < 0.99, "{rho}");
}

#[test]
fn zoh_continuous_lti_equals_discrete_c2d_simulation() {
    // The same loop on (a) the c2d model, (b) the continuous model propagated exactly, (c) the
    // continuous model integrated by Dormand–Prince with rtol = atol = 1e-13. (a) and (b) use
    // the same matrices up to rounding (1e-13); (c) is an independent integration whose global
    // error over 200 samples stays below 1e-10 at these tolerances.
    let (sys, k) = plant_and_law();
    let run = |plant: Plant, integrator: Integrator| {
        let o = SimOptions { integrator, ..opts(10.0) };
        simulate(plant, Box::new(LtiLaw::new(k.clone())), o).unwrap()
    };
    let a = run(Plant::Discrete(sys.c2d(0.05).unwrap()), Integrator::Exact);
    let b = run(Plant::ContinuousLti(sys.clone()), Integrator::Exact);
    let dop = DopriSettings { rtol: 1e-13, atol: 1e-13, ..Default::default() };
    let c = run(Plant::ContinuousLti(sys.clone()), Integrator::Dopri(dop));
    assert_eq!(a.len(), 201);
    let diff = |p: &odsmc_sim::Trajectory, q: &odsmc_sim::Trajectory| {
        p.x.data.iter().zip(&q.x.data).map(|(u, v)| (u - v).abs()).fold(0.0, f64::max)
    };
    assert!(diff(&a, &b) < 1e-13, "{}", diff(&a, &b));
    assert!(diff(&a, &c) < 1e-10, "{}", diff(&a, &c));
    // Not a trivially zero response: the states move by O(0.1).
    assert!(a.x.max_abs() > 0.1);
}

#[test]
fn rk4_sub_steps_converge_at_fourth_order() {
    // Error of RK4 with N sub-steps against the exact ZOH propagation: halving h divides it by
    // ≈ 16 (accept 12–20: the closed loop amplifies local errors slightly differently).
    let (sys, k) = plant_and_law();
    let exact = simulate(Plant::ContinuousLti(sys.clone()), Box::new(LtiLaw::new(k.clone())), opts(5.0)).unwrap();
    let err = |n: usize| {
        let o = SimOptions { integrator: Integrator::Rk4 { substeps: n }, ..opts(5.0) };
        let tr = simulate(Plant::ContinuousLti(sys.clone()), Box::new(LtiLaw::new(k.clone())), o).unwrap();
        tr.x.data.iter().zip(&exact.x.data).map(|(u, v)| (u - v).abs()).fold(0.0, f64::max)
    };
    let (e1, e2) = (err(1), err(2));
    assert!((12.0..20.0).contains(&(e1 / e2)), "{e1} {e2}");
    assert!(e2 < 1e-6);
}

#[test]
fn dense_output_matches_exact_intersample_states() {
    // Dense points of RK4 (Hermite) and DOPRI against the exact ZOH propagation to the same
    // intersample times (Integrator::Exact computes them with e^{A jτ/M}).
    let (sys, k) = plant_and_law();
    let run = |integ: Integrator| {
        let o = SimOptions { integrator: integ, dense_points: 5, ..opts(2.0) };
        simulate(Plant::ContinuousLti(sys.clone()), Box::new(LtiLaw::new(k.clone())), o).unwrap()
    };
    let ex = run(Integrator::Exact);
    let d_ex = ex.dense.as_ref().unwrap();
    assert_eq!(d_ex.t.len(), 40 * 5 + 1);
    assert!((d_ex.t[7] - 0.07).abs() < 1e-15);
    for (integ, tol) in [
        (Integrator::Rk4 { substeps: 10 }, 1e-8),
        (Integrator::Dopri(DopriSettings { rtol: 1e-10, atol: 1e-12, ..Default::default() }), 1e-8),
    ] {
        let tr = run(integ);
        let d = tr.dense.as_ref().unwrap();
        let e = d.x.data.iter().zip(&d_ex.x.data).map(|(u, v)| (u - v).abs()).fold(0.0, f64::max);
        assert!(e < tol, "{integ:?}: {e}");
    }
}

#[test]
fn csv_header_and_rows_follow_the_contract() {
    // Integrator with reference: x_c+ = x_c + τ(r − y), u = x_c on the discrete plant
    // x+ = 0.9x + 0.1u, y = x. P (2×2) on col(x_c, x_p), S = [1 1].
    let plant = StateSpace::discrete(m(&[&[0.9]]), m(&[&[0.1]]), m(&[&[1.0]]), 0.1).unwrap();
    let k = Controller::new(0.1, m(&[&[1.0]]), m(&[&[-0.1]]), m(&[&[0.1]]), m(&[&[1.0]]), m(&[&[0.0]]), m(&[&[0.0]]))
        .unwrap();
    let o = SimOptions {
        sample_time: 0.1,
        duration: 1.05,
        reference: Some(Reference::steps(1, vec![(0.5, vec![1.0])])),
        lyapunov: Some((m(&[&[2.0, 0.0], &[0.0, 1.0]]), StateLayout::ControllerPlant)),
        surface: Some((m(&[&[1.0, 1.0]]), StateLayout::ControllerPlant)),
        ..Default::default()
    };
    let tr = simulate(Plant::Discrete(plant), Box::new(LtiLaw::new(k)), o).unwrap();
    let csv = tr.to_csv();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "t,r_1,y_1,u_1,x_1,s_1,V,dV,xc_1,xi_1");
    // k = 0 … ⌊1.05/0.1⌋ = 10: 11 rows.
    assert_eq!(lines.len(), 1 + 11);
    let row = |k: usize| lines[1 + k].split(',').map(|v| v.parse::<f64>().unwrap()).collect::<Vec<_>>();
    for k in 0..11 {
        let r = row(k);
        assert!((r[0] - k as f64 * 0.1).abs() < 1e-12);
        // The step applies for kτ ≥ 0.5.
        assert_eq!(r[1], if k >= 5 { 1.0 } else { 0.0 });
        // u(k) = x_c(k); s = x_c + x_p; V = 2x_c² + x_p².
        assert_eq!(r[3], r[8]);
        assert!((r[5] - (r[8] + r[4])).abs() < 1e-15);
        assert!((r[6] - (2.0 * r[8] * r[8] + r[4] * r[4])).abs() < 1e-15);
        if k < 10 {
            assert!((r[7] - (row(k + 1)[6] - r[6])).abs() < 1e-15);
        }
    }
    // Hand recursion: x_c(6) = 0.1 (after r(5) = 1), x_p(7) = 0.01, x_c(7) = 0.1 + 0.1(1 − 0) = 0.2.
    assert!((row(6)[8] - 0.1).abs() < 1e-15);
    assert!((row(7)[4] - 0.01).abs() < 1e-15);
    assert!((row(7)[8] - 0.2).abs() < 1e-15);
    // The last dV uses V(K+1), computed by the extra propagation.
    let xc11 = row(10)[8] + 0.1 * (1.0 - row(10)[4]);
    let xp11 = 0.9 * row(10)[4] + 0.1 * row(10)[8];
    let v11 = 2.0 * xc11 * xc11 + xp11 * xp11;
    assert!((row(10)[7] - (v11 - row(10)[6])).abs() < 1e-14);
}

#[test]
fn seeded_runs_are_deterministic_and_seeds_matter() {
    let (sys, k) = plant_and_law();
    let run = |seed: u64| {
        let o = SimOptions {
            disturbance: Disturbance { terms: vec![DisturbanceTerm::Random { bound: vec![0.2, 0.2], seed }] },
            noise: Some(Noise { level: vec![0.01, 0.02], kind: NoiseKind::Gaussian, seed: seed + 1 }),
            integrator: Integrator::Dopri(DopriSettings::default()),
            ..opts(3.0)
        };
        simulate(Plant::ContinuousLti(sys.clone()), Box::new(LtiLaw::new(k.clone())), o).unwrap()
    };
    let (a, b, c) = (run(3), run(3), run(4));
    assert_eq!(a.to_csv(), b.to_csv());
    assert_ne!(a.to_csv(), c.to_csv());
    assert!(a.csv_header().contains(&"n_2".to_string()));
}

#[test]
fn a_diverging_loop_is_reported_not_an_error() {
    // x+ = 2x + u with u = 0: grows like 2^k, overflows to ∞ after ~1024 samples.
    let plant = StateSpace::discrete(m(&[&[2.0]]), m(&[&[1.0]]), m(&[&[1.0]]), 1.0).unwrap();
    let k = Controller::static_gain(1.0, m(&[&[0.0]])).unwrap();
    let o = SimOptions { sample_time: 1.0, duration: 2000.0, initial_state: Some(vec![1.0]), ..Default::default() };
    let tr = simulate(Plant::Discrete(plant), Box::new(LtiLaw::new(k)), o).unwrap();
    let at = tr.diverged_at.expect("diverged");
    assert!((1020.0..1030.0).contains(&at), "{at}");
    assert_eq!(tr.len(), at as usize);
}

#[test]
fn mismatched_dimensions_are_errors_naming_the_part() {
    let (sys, k) = plant_and_law();
    let e = simulate(
        Plant::ContinuousLti(sys.clone()),
        Box::new(LtiLaw::new(k.clone())),
        SimOptions { initial_state: Some(vec![0.0; 2]), ..opts(1.0) },
    )
    .unwrap_err();
    assert!(e.to_string().contains("initial_state"), "{e}");
    let e = simulate(Plant::Discrete(sys.c2d(0.1).unwrap()), Box::new(LtiLaw::new(k.clone())), opts(1.0)).unwrap_err();
    assert!(e.to_string().contains("sample time"), "{e}");
    let e = simulate(
        Plant::ContinuousLti(sys),
        Box::new(LtiLaw::new(k)),
        SimOptions { reference: Some(Reference::zero(1)), ..opts(1.0) },
    )
    .unwrap_err();
    assert!(e.to_string().contains("reference"), "{e}");
}

#[test]
fn user_defined_laws_plug_in() {
    // A bang-bang law written by a user: u = −0.1 sign(y).
    struct Relay;
    impl ControlLaw for Relay {
        fn name(&self) -> String {
            "relay".into()
        }
        fn nu(&self) -> usize {
            1
        }
        fn ny(&self) -> Option<usize> {
            Some(1)
        }
        fn nr(&self) -> usize {
            0
        }
        fn compute(&mut self, _t: f64, y: &[f64], _r: &[f64], _x: &[f64], u: &mut [f64]) {
            u[0] = -0.1 * y[0].signum();
        }
    }
    let plant = StateSpace::discrete(m(&[&[1.0]]), m(&[&[1.0]]), m(&[&[1.0]]), 0.1).unwrap();
    let o = SimOptions { sample_time: 0.1, duration: 2.0, initial_state: Some(vec![0.55]), ..Default::default() };
    let tr = simulate(Plant::Discrete(plant), Box::new(Relay), o).unwrap();
    // 0.55 → 0.45 → … → 0.05 → −0.05 → 0.05 …: a limit cycle of amplitude 0.05.
    assert!((tr.x.at(20, 0).abs() - 0.05).abs() < 1e-12);
    assert_eq!(tr.law, "relay");
}
