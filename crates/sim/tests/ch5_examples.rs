//! §5.5 examples on the engine: the Sharav-Schapiro plant of §5.5.1 with the printed linear law
//! (5.5.6) and the switched law (5.5.7), and the DC-motor rig of §5.5.2 (identified model and the
//! physical motor with friction).

use faer::Mat;
use odsmc_lti::Controller;
use odsmc_sim::law::{ControlLaw, LtiLaw, StateLayout, SwitchedLti};
use odsmc_sim::models::dc_motor::{self, DcMotor, DcMotorParams, ShaftHold};
use odsmc_sim::models::sharav_schapiro;
use odsmc_sim::signal::{Disturbance, Ramp, Reference};
use odsmc_sim::{Integrator, Plant, SimOptions, Trajectory, simulate};

fn m(rows: &[&[f64]]) -> Mat<f64> {
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// The integral-action law `u = F col(x_r, y_p) + F_r r`, `x_r(k+1) = x_r + τ(r − y_p)`
/// (errata 9: the ordering col(x_r, y_p)).
fn integral_law(ts: f64, f: [f64; 2], fr: f64) -> Controller {
    Controller::new(ts, m(&[&[1.0]]), m(&[&[-ts]]), m(&[&[ts]]), m(&[&[f[0]]]), m(&[&[f[1]]]), m(&[&[fr]])).unwrap()
}

fn p551() -> Mat<f64> {
    m(&[&[20.8984, -1.6151, -4.2417], &[-1.6151, 1.4551, 0.2186], &[-4.2417, 0.2186, 3.2787]])
}

fn run_551(eta: Option<f64>) -> Trajectory {
    let k = integral_law(0.1, [1.2937, -0.3960], 0.1294);
    let s = m(&[&[-4.2417, 0.2186, 3.2787]]);
    let law: Box<dyn ControlLaw + Send> = match eta {
        None => Box::new(LtiLaw::new(k)),
        // H = [0; H_p] = e₃ in col(x_r, x_p), so HᵀPH = P₃₃ (errata 8: one set of coordinates).
        Some(e) => Box::new(
            SwitchedLti::new(k, s.clone(), m(&[&[3.2787]]).as_ref(), e, StateLayout::ControllerPlant, 2).unwrap(),
        ),
    };
    let o = SimOptions {
        sample_time: 0.1,
        duration: 20.0,
        disturbance: Disturbance::sine(1, 0.05, 5.0),
        lyapunov: Some((p551(), StateLayout::ControllerPlant)),
        surface: Some((s, StateLayout::ControllerPlant)),
        ..Default::default()
    };
    simulate(Plant::Discrete(sharav_schapiro::example_5_5_1()), law, o).unwrap()
}

#[test]
fn linear_law_551_is_min_max_and_the_switched_term_shifts_s_by_eta() {
    // The linear law (5.5.6) is the min-max law for S = HᵀP: s(k+1) = SH ξ(k) exactly
    // (Prop. 2.3.2, SH = HᵀPH = P₃₃ = 3.2787). The switched law (5.5.7) adds exactly
    // −η sign(s(k)). The printed law and S are rounded to 4 decimals, so S(G + HFC) ≈ 1e-4
    // instead of 0: with |x| ≲ 0.1 the residual stays below 1e-4 (s itself is ≈ 0.16).
    let sh = 3.2787;
    for eta in [None, Some(0.001), Some(0.01), Some(0.05)] {
        let tr = run_551(eta);
        let mut worst: f64 = 0.0;
        for k in 0..tr.len() - 1 {
            let (s0, s1, xi) = (tr.s.at(k, 0), tr.s.at(k + 1, 0), tr.xi.at(k, 0));
            let sw = eta.map_or(0.0, |e| {
                e * if s0 > 0.0 {
                    1.0
                } else if s0 < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            });
            worst = worst.max((s1 - (sh * xi - sw)).abs());
        }
        assert!(worst < 1e-4, "η {eta:?}: {worst}");
    }
    // Hence max|s| ≈ SH · max|ξ(k)| for the linear law (ξ(k) = 0.05 sin(0.5k), k ≤ 200).
    let lin = run_551(None).run_metrics(0.0);
    let max_xi = (0..200).map(|k| (0.05 * (0.5 * k as f64).sin()).abs()).fold(0.0, f64::max);
    assert!((lin.max_abs_s.unwrap() - sh * max_xi).abs() < 1e-4);
    // A large η overshoots the surface when ξ changes sign: max|s| grows (0.1687 > 0.1639).
    let big = run_551(Some(0.05)).run_metrics(0.0);
    assert!(big.max_abs_s.unwrap() > lin.max_abs_s.unwrap() + 0.004);
}

fn law_552() -> Controller {
    integral_law(0.03, [0.7538, -0.6675], 0.0226)
}

#[test]
fn dc_motor_law_has_the_printed_closed_loop_poles() {
    // §5.5.2: {0.8018 ± 0.1032i, 0.9545} and a deadbeat pole at 0 (Prop. 3.3.1); the printed
    // law is rounded to 4 decimals, which moves the poles by ≈ 2e-4.
    let (acl, _) = law_552().closed_loop(&dc_motor::identified()).unwrap();
    let ev = odsmc_lti::linalg::eigenvalues(acl.as_ref()).unwrap();
    let want = [
        faer::c64::new(0.9545, 0.0),
        faer::c64::new(0.8018, 0.1032),
        faer::c64::new(0.8018, -0.1032),
        faer::c64::new(0.0, 0.0),
    ];
    assert!(odsmc_lti::linalg::match_distance(&ev, &want) < 5e-4, "{ev:?}");
}

#[test]
fn shaft_held_then_released_returns_to_zero_with_windup() {
    // Fig 5.5.5: the shaft is held at 0.5 rad from 0.5 s to 3.5 s under closed-loop control;
    // the integrator winds up; after the release the loop brings the shaft back.
    for p in [DcMotorParams::fitted(), DcMotorParams::rig()] {
        let mut motor = DcMotor::new(p);
        motor.hold = Some(ShaftHold::firm(0.5, 0.5, 3.5));
        let o = SimOptions {
            sample_time: 0.03,
            duration: 8.0,
            integrator: Integrator::Rk4 { substeps: 10 },
            ..Default::default()
        };
        let tr = simulate(Plant::nonlinear(motor), Box::new(LtiLaw::new(law_552())), o).unwrap();
        let k_rel = tr.index_at(3.45);
        // Held near 0.5 rad (the hand is stiff but not rigid against the motor torque).
        assert!((tr.y.at(k_rel, 0) - 0.5).abs() < 0.1, "{}", tr.y.at(k_rel, 0));
        // Windup of x_r = τ Σ(0 − θ) ≈ −0.03 · 100 · 0.45 ≈ −1.35.
        assert!(tr.xc.at(k_rel, 0) < -1.0, "{}", tr.xc.at(k_rel, 0));
        // Back within 0.01 rad of zero 4.5 s after the release (with friction the integrator
        // must unwind through stiction, hence the slack).
        assert!(tr.y.at(tr.len() - 1, 0).abs() < 0.01, "{}", tr.y.at(tr.len() - 1, 0));
        let st = tr.step_metrics(0, None, Some(0.0), 3.5, None, 0.05).unwrap();
        assert!(st.settling_time_band.unwrap() < 4.0, "{st:?}");
    }
}

#[test]
fn ramp_tracking_on_identified_and_physical_models_agree() {
    // The identified model and the ZOH of the fitted physical motor are the same system up to
    // the 4-decimal rounding of the printed matrices, so the loops agree to ~1e-5 of the 2 rad
    // swing; the friction model deviates visibly (stick-slip) but still tracks.
    let ramp = Reference {
        width: 1,
        ramps: vec![Ramp { start: 1.0, slope: vec![0.5], cutoff: None, until: Some(5.0) }],
        ..Default::default()
    };
    let run = |plant: Plant| {
        let o = SimOptions { sample_time: 0.03, duration: 10.0, reference: Some(ramp.clone()), ..Default::default() };
        simulate(plant, Box::new(LtiLaw::new(law_552())), o).unwrap()
    };
    let id = run(Plant::Discrete(dc_motor::identified()));
    let fit = run(Plant::nonlinear(DcMotor::new(DcMotorParams::fitted())));
    let rig = run(Plant::nonlinear(DcMotor::new(DcMotorParams::rig())));
    let diff =
        |a: &Trajectory, b: &Trajectory| (0..a.len()).map(|k| (a.y.at(k, 0) - b.y.at(k, 0)).abs()).fold(0.0, f64::max);
    assert!(diff(&id, &fit) < 2e-4, "{}", diff(&id, &fit));
    assert!(diff(&id, &rig) > 1e-3);
    for tr in [&id, &rig] {
        // Final tracking error after the ramp stops at 2 rad (integral action).
        let e = tr.y.at(tr.len() - 1, 0) - tr.r.at(tr.len() - 1, 0);
        assert!(e.abs() < 0.01, "{e}");
    }
}
