//! Simulation throughput (a benchmark, not a test): samples per second of
//!
//! 1. the HIRM closed loop, linear, 6 states: the Mach 0.3 model of §7.3 discretised at 0.025 s
//!    (3 states) with an observer-based LQG controller (3 states), on the discrete plant and on the
//!    continuous plant (exact ZOH and RK4 with 10 sub-steps);
//! 2. the nonlinear PVTOL (§6.4, ε = 0.9) under an LQG controller designed on its hover
//!    linearisation at 0.2 s, with RK4 sub-steps and with Dormand–Prince.
//!
//! Run with `cargo bench -p odsmc-sim --bench throughput`; the table is printed and written to
//! `target/bench-sim.md` (under `CARGO_TARGET_DIR` when set), followed by the same HIRM loop written
//! in numpy (`benches/throughput.py`) when python3 with numpy and scipy is available.

use faer::Mat;
use odsmc_lti::mateqn::dare;
use odsmc_lti::{Controller, StateSpace};
use odsmc_sim::integrate::DopriSettings;
use odsmc_sim::law::LtiLaw;
use odsmc_sim::models::{hirm, pvtol::Pvtol};
use odsmc_sim::signal::{Disturbance, Reference};
use odsmc_sim::{Integrator, Plant, SimOptions, Simulation};
use std::fmt::Write as _;
use std::time::Instant;

/// Observer-based LQG regulator `x̂(k+1) = (G − HK − LC) x̂ + L y`, `u = −K x̂` with unit weights.
fn lqg(d: &StateSpace) -> Controller {
    let (g, h, c) = (d.a(), d.b(), d.c());
    let (n, m, p) = (d.nstates(), d.ninputs(), d.noutputs());
    let k = dare(g, h, Mat::<f64>::identity(n, n).as_ref(), Mat::<f64>::identity(m, m).as_ref()).unwrap().k;
    let gt = g.transpose().to_owned();
    let ct = c.transpose().to_owned();
    let l = dare(gt.as_ref(), ct.as_ref(), Mat::<f64>::identity(n, n).as_ref(), Mat::<f64>::identity(p, p).as_ref())
        .unwrap()
        .k
        .transpose()
        .to_owned();
    let a = g - h * &k - &l * c;
    Controller::new(d.ts().unwrap(), a, l, Mat::zeros(n, 0), -&k, Mat::zeros(m, p), Mat::zeros(m, 0)).unwrap()
}

fn measure(name: &str, plant: impl Fn() -> Plant, k: &Controller, opts: SimOptions, out: &mut String) {
    let mut sim = Simulation::new(plant(), Box::new(LtiLaw::new(k.clone())), opts).unwrap();
    let mut tr = sim.new_trajectory();
    sim.run_into(&mut tr).unwrap(); // warm-up
    assert!(tr.diverged_at.is_none() && tr.x.max_abs().is_finite());
    let samples = sim.samples();
    let mut reps = 0usize;
    let start = Instant::now();
    while start.elapsed().as_secs_f64() < 1.0 || reps < 3 {
        sim.run_into(&mut tr).unwrap();
        reps += 1;
    }
    let secs = start.elapsed().as_secs_f64();
    let rate = (samples * reps) as f64 / secs;
    let line = format!("| {name} | {samples} | {reps} | {:.3} | {:.3e} |", secs / reps as f64 * 1e3, rate);
    println!("{line}");
    let _ = writeln!(out, "{line}");
}

fn main() {
    let mut out = String::new();
    let _ = writeln!(out, "# odsmc-sim throughput\n");
    let _ =
        writeln!(out, "Samples (controller steps) per second of `Simulation::run_into`, allocation-free, one core.\n");
    let _ = writeln!(out, "| loop | samples per run | runs | ms per run | samples/s |");
    let _ = writeln!(out, "|---|---|---|---|---|");

    let hc = hirm::mach03_continuous();
    let hd = hirm::mach03_discrete();
    let k = lqg(&hd);
    let base = SimOptions {
        sample_time: hirm::TS,
        duration: 250.0, // 10 000 samples
        initial_state: Some(vec![0.05, 0.0, 0.1]),
        disturbance: Disturbance::sine(1, 0.01, 1.0),
        ..Default::default()
    };
    measure("HIRM Mach 0.3, 6 states, discrete plant", || Plant::Discrete(hd.clone()), &k, base.clone(), &mut out);
    measure(
        "HIRM Mach 0.3, 6 states, continuous plant, exact ZOH",
        || Plant::ContinuousLti(hc.clone()),
        &k,
        SimOptions { integrator: Integrator::Exact, ..base.clone() },
        &mut out,
    );
    measure(
        "HIRM Mach 0.3, 6 states, continuous plant, RK4 × 10",
        || Plant::ContinuousLti(hc.clone()),
        &k,
        SimOptions { integrator: Integrator::Rk4 { substeps: 10 }, ..base.clone() },
        &mut out,
    );

    let p = Pvtol::new(0.9);
    let kp = lqg(&p.linearise().c2d(0.2).unwrap());
    let pv = SimOptions {
        sample_time: 0.2,
        duration: 400.0, // 2 000 samples
        initial_state: Some(vec![0.5, -0.5, 0.05, 0.0, 0.0, 0.0]),
        reference: Some(Reference::zero(0)),
        ..Default::default()
    };
    for n in [10, 50] {
        measure(
            &format!("PVTOL nonlinear, 6 + 6 states, RK4 × {n}"),
            || Plant::nonlinear(Pvtol::new(0.9).hover_deviation()),
            &kp,
            SimOptions { integrator: Integrator::Rk4 { substeps: n }, ..pv.clone() },
            &mut out,
        );
    }
    measure(
        "PVTOL nonlinear, 6 + 6 states, Dormand–Prince rtol 1e-8",
        || Plant::nonlinear(Pvtol::new(0.9).hover_deviation()),
        &kp,
        SimOptions { integrator: Integrator::Dopri(DopriSettings::default()), ..pv.clone() },
        &mut out,
    );
    // The same loop in numpy, if python3 with numpy/scipy is installed (informational).
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/throughput.py");
    match std::process::Command::new("python3").arg(&script).output() {
        Ok(o) if o.status.success() => {
            let line = String::from_utf8_lossy(&o.stdout).trim().to_string();
            println!("{line}");
            let _ = writeln!(out, "{line}");
        }
        _ => {
            let _ = writeln!(out, "\n(numpy comparison skipped: `python3 benches/throughput.py` did not run)");
        }
    }
    let _ = writeln!(
        out,
        "\nMachine: {} logical cores (shared with other jobs); numbers vary by a few tens of percent between runs.",
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    let target = std::env::var("CARGO_TARGET_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|_| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target"));
    std::fs::create_dir_all(&target).ok();
    let path = target.join("bench-sim.md");
    std::fs::write(&path, &out).unwrap();
    println!("written to {}", path.display());
}
