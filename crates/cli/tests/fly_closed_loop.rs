//! The nonlinear pitch loop of the flight case study (F-16, the public stand-in for the HIRM):
//! limits D1/D2 for the N1–N4-like manoeuvres at both conditions, agreement with the generic
//! simulation engine, trim equilibrium, determinism and the command-channel noise.

use odsmc_cli::fly::closed_loop::{FlightSetup, PilotCommand};
use odsmc_cli::fly::design::design_pitch;
use odsmc_cli::fly::limits::LimitStatus;
use odsmc_cli::fly::manoeuvre::{fly_manoeuvre, table_7_4_2};
use odsmc_cli::fly::spec::{CommandShaping, FlightSpec};
use odsmc_lti::Controller;
use odsmc_sim::models::f16::model::{NU, NY};
use odsmc_sim::models::f16::{F16Longitudinal, TrimResult};
use odsmc_sim::signal::Prefilter;
use odsmc_sim::{ControlLaw, Integrator, LtiLaw, Plant, SimOptions, simulate};

fn controller() -> Controller {
    design_pitch(&FlightSpec::default().design, false).unwrap().design.controller
}

fn setup(condition: &str, shaping: CommandShaping, c: &Controller) -> FlightSetup {
    let mut s = FlightSpec::default();
    s.aircraft.condition = condition.into();
    s.reference = shaping;
    FlightSetup::new(s, c.clone()).unwrap()
}

#[test]
fn n1_to_n4_at_both_conditions_stay_inside_d1_d2_or_recover_within_2_s() {
    let c = controller();
    for m in table_7_4_2() {
        for shaping in [CommandShaping::raw(), CommandShaping::default()] {
            let raw = shaping.prefilter_time_constant == 0.0;
            let r = fly_manoeuvre(&setup(m.condition.label(), shaping, &c), &m);
            let (d1, d2) = (&r.envelope.d1, &r.envelope.d2);
            let what =
                format!("{} {} raw={raw}: D1 {}, D2 {}", m.name, m.condition.label(), d1.summary(), d2.summary());
            assert!(r.exit.is_none(), "{what}");
            // The claim of the case study: with the prefilter every run stays inside both
            // limits; with the raw command the feed-forward kick may leave them, but every
            // excursion ends within the 2 s of §7.2.1.
            if raw {
                assert!(r.envelope.acceptable(), "{what}");
                assert!(d1.longest_s <= 2.0 && d2.longest_s <= 2.0, "{what}");
            } else {
                assert_eq!((d1.status, d2.status), (LimitStatus::Inside, LimitStatus::Inside), "{what}");
            }
            // The measured excursions (metrics.md): only the raw −13° step of N1 leaves D2 (on
            // its +10° side) at M0.3, and only the raw N2 leaves D1 (below −10°) and D2 at M0.8.
            let expect_d1 = raw && m.name == "N2";
            let expect_d2 = raw && (m.name == "N1" || m.name == "N2");
            assert_eq!(d1.status != LimitStatus::Inside, expect_d1, "{what}");
            assert_eq!(d2.status != LimitStatus::Inside, expect_d2, "{what}");
            if expect_d1 {
                assert!(d1.excursions.iter().all(|e| e.worst_deg < -10.0), "{what}");
            }
            if expect_d2 {
                assert!(d2.excursions.iter().all(|e| e.worst_deg > 10.0), "{what}");
            }
        }
    }
}

/// The pitch loop as a generic [`ControlLaw`] for `odsmc_sim::simulate`: reads the six F-16
/// outputs, feeds θ − θ_trim to the controller, adds the trim elevator and holds the throttle.
struct TrimmedPitchLaw {
    law: LtiLaw,
    theta_trim: f64,
    u_trim: [f64; NU],
}

impl ControlLaw for TrimmedPitchLaw {
    fn name(&self) -> String {
        "pitch ODSMC on deviations from trim".into()
    }
    fn nu(&self) -> usize {
        NU
    }
    fn ny(&self) -> Option<usize> {
        Some(NY)
    }
    fn nr(&self) -> usize {
        1
    }
    fn nstates(&self) -> usize {
        self.law.nstates()
    }
    fn state(&self) -> &[f64] {
        self.law.state()
    }
    fn reset(&mut self) {
        self.law.reset();
    }
    fn compute(&mut self, t: f64, y: &[f64], r: &[f64], x: &[f64], u: &mut [f64]) {
        let mut du = [0.0];
        self.law.compute(t, &[y[0] - self.theta_trim], r, x, &mut du);
        u[0] = self.u_trim[0] + du[0];
        u[1] = self.u_trim[1];
    }
}

#[test]
fn agrees_with_the_generic_simulation_engine() {
    // Independent plumbing: odsmc_sim's sampled-data engine (its own sample/compute/propagate
    // loop, its own prefilter) against FlightSim, same model, RK4 with 10 sub-steps, N2 with the
    // prefilter. Both evaluate the same arithmetic, so they agree to rounding; 1e-10 rad allows
    // for a different order of the same operations over 560 samples of a stable loop.
    let c = controller();
    let m = table_7_4_2().into_iter().find(|m| m.name == "N2").unwrap();
    let s = setup("M0.8", CommandShaping::default(), &c);
    let mine = fly_manoeuvre(&s, &m);
    let trim: &TrimResult = &s.trim;
    let law = TrimmedPitchLaw { law: LtiLaw::new(c.clone()), theta_trim: trim.state[2], u_trim: trim.input };
    let mut reference = m.reference();
    reference.prefilter = Some(Prefilter { time_constant: Some(1.0), rate_limit: None });
    let opts = SimOptions {
        sample_time: c.ts,
        duration: m.duration_s,
        integrator: Integrator::Rk4 { substeps: 10 },
        initial_state: Some(trim.state.to_vec()),
        reference: Some(reference),
        ..Default::default()
    };
    let tr =
        simulate(Plant::nonlinear(F16Longitudinal::new(trim.condition.xcg).unwrap()), Box::new(law), opts).unwrap();
    assert_eq!(tr.len(), mine.samples.len());
    let mut worst = 0.0f64;
    for (k, s) in mine.samples.iter().enumerate() {
        worst = worst.max((tr.y.at(k, 0) - s.theta_deg.to_radians()).abs());
        worst = worst.max((tr.y.at(k, 1) - s.alpha_deg.to_radians()).abs());
        worst = worst.max((tr.r.at(k, 0) - s.command_deg.to_radians()).abs());
        worst = worst.max((tr.u.at(k, 0) - s.elevator_cmd_deg.to_radians()).abs());
    }
    assert!(worst < 1e-10, "largest difference {worst:e} rad");
}

#[test]
fn trim_is_an_equilibrium_of_the_closed_loop() {
    // Zero demand, zero controller state, the trimmed aircraft: nothing moves. The trim
    // residual is ≤ 1e-9 (TRIM_TOLERANCE), so θ drifts by at most ~1e-9 rad/s² · t² ≈ 1e-7 rad
    // in 10 s; 1e-6° bounds it.
    let c = controller();
    for cond in ["M0.3", "M0.8"] {
        let s = setup(cond, CommandShaping::default(), &c);
        let mut sim = s.start();
        for _ in 0..400 {
            let x = sim.step(PilotCommand { stick: 0.0, demand_rad: 0.0, noise_on: false });
            assert!(x.theta_dev_deg.abs() < 1e-6 && x.elevator_dev_deg.abs() < 1e-6, "{cond}: {x:?}");
        }
    }
}

#[test]
fn runs_are_deterministic_and_the_noise_is_seeded_and_aligned() {
    let c = controller();
    let mut spec = FlightSpec::default();
    spec.pilot.noise_deg = 0.3;
    let s = FlightSetup::new(spec.clone(), c.clone()).unwrap();
    let fly = |s: &FlightSetup, on_from: usize| {
        let mut sim = s.start();
        (0..600)
            .map(|k| sim.step(PilotCommand { stick: 0.1, demand_rad: 0.05, noise_on: k >= on_from }))
            .collect::<Vec<_>>()
    };
    let (a, b) = (fly(&s, 0), fly(&s, 0));
    assert_eq!(a, b, "same spec, same pilot input: identical flights");
    // Standard deviation of the applied noise: 600 samples estimate it within
    // ±3·0.3/√(2·600) ≈ ±0.026°; ±0.05° is a safe bound.
    let n: Vec<f64> = a.iter().map(|x| x.noise_deg).collect();
    let mean = n.iter().sum::<f64>() / n.len() as f64;
    let std = (n.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n.len() - 1) as f64).sqrt();
    assert!((std - 0.3).abs() < 0.05, "std {std}");
    // Switching the noise on at k = 100 gives exactly the same noise from then on.
    let late = fly(&s, 100);
    assert!(late[..100].iter().all(|x| x.noise_deg == 0.0));
    assert!(late[100..].iter().zip(&a[100..]).all(|(x, y)| x.noise_deg == y.noise_deg));
    // Another seed, another sequence.
    spec.pilot.seed += 1;
    let other = fly(&FlightSetup::new(spec, c).unwrap(), 0);
    assert!(other.iter().zip(&a).filter(|(x, y)| x.noise_deg != y.noise_deg).count() > 590);
}
