//! The nonlinear PVTOL of §6.4 in the engine: trim handling through deviation coordinates, an
//! LQG regulator designed on the hover linearisation (ε = 0.9, τ = 0.2 s) applied to the
//! nonlinear model for several ε, and agreement of the RK4 and Dormand–Prince integrations.

use faer::Mat;
use odsmc_lti::mateqn::dare;
use odsmc_lti::{Controller, StateSpace};
use odsmc_sim::integrate::DopriSettings;
use odsmc_sim::law::LtiLaw;
use odsmc_sim::models::pvtol::Pvtol;
use odsmc_sim::{Integrator, Plant, SimOptions, Trajectory, simulate};

fn lqg(d: &StateSpace) -> Controller {
    let (g, h, c) = (d.a(), d.b(), d.c());
    let (n, m, p) = (d.nstates(), d.ninputs(), d.noutputs());
    let eye = |k: usize| Mat::<f64>::identity(k, k);
    let k = dare(g, h, eye(n).as_ref(), eye(m).as_ref()).unwrap().k;
    let (gt, ct) = (g.transpose().to_owned(), c.transpose().to_owned());
    let l = dare(gt.as_ref(), ct.as_ref(), eye(n).as_ref(), eye(p).as_ref()).unwrap().k.transpose().to_owned();
    Controller::new(d.ts().unwrap(), g - h * &k - &l * c, l, Mat::zeros(n, 0), -&k, Mat::zeros(m, p), Mat::zeros(m, 0))
        .unwrap()
}

fn run(eps: f64, integrator: Integrator) -> Trajectory {
    let k = lqg(&Pvtol::new(0.9).linearise().c2d(0.2).unwrap());
    let o = SimOptions {
        sample_time: 0.2,
        duration: 60.0,
        integrator,
        initial_state: Some(vec![0.2, -0.2, 0.05, 0.0, 0.0, 0.0]),
        ..Default::default()
    };
    simulate(Plant::nonlinear(Pvtol::new(eps).hover_deviation()), Box::new(LtiLaw::new(k)), o).unwrap()
}

#[test]
fn lqg_on_the_linearisation_regulates_the_nonlinear_pvtol() {
    // (This unit-weight LQG is not robust to ε = 0.25: it diverges there — a property of this test
    // controller, not of the model; the thesis's ODSMC is the design meant to cover ε ∈ [0.25, 0.9].)
    for eps in [0.9, 0.5] {
        let tr = run(eps, Integrator::Rk4 { substeps: 20 });
        let m = tr.run_metrics(0.0);
        // From 0.2 m offsets the loop returns to hover: ‖x‖ below 1e-3 after 60 s (the spectral
        // radius of the linear closed loop at τ = 0.2 s is 0.84, a time constant ≈ 1.2 s).
        assert!(m.final_state_norm < 1e-3, "ε = {eps}: {}", m.final_state_norm);
        // θ stays moderate (the non-minimum-phase x channel needs a roll excursion: ≈ 0.17 rad
        // per 0.2 m with this unit-weight LQG; 1 m offsets give ≈ 0.8 rad).
        let max_theta = tr.x.column(2).iter().fold(0.0_f64, |a, b| a.max(b.abs()));
        assert!(max_theta < 0.35, "ε = {eps}: {max_theta}");
    }
}

#[test]
fn rk4_and_dopri_agree_on_the_nonlinear_model() {
    // RK4 with 50 sub-steps (h = 4 ms, global error ~h⁴ ≈ 1e-9) against Dormand–Prince at
    // rtol = atol = 1e-11: agreement to 1e-7 on states of size ~1.
    let a = run(0.5, Integrator::Rk4 { substeps: 50 });
    let b = run(0.5, Integrator::Dopri(DopriSettings { rtol: 1e-11, atol: 1e-11, ..Default::default() }));
    let d = a.x.data.iter().zip(&b.x.data).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
    assert!(d < 1e-7, "{d}");
    // The deviation model applies u₂ = g + δu₂: at hover δu = 0 (checked in the unit tests) and
    // here the applied thrust deviation returns to 0.
    assert!(a.u.at(a.len() - 1, 1).abs() < 1e-3);
}
