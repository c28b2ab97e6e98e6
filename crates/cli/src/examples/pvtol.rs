//! §6.4: the dynamic tracking ODSMC of the PVTOL designed on the hover linearisation at ε = 0.9
//! (spec `examples/pvtol.toml`, from the stated poles — errata: the printed Ω, K1, Kr do not
//! place them and diverge), flown on the nonlinear model (6.4.1)–(6.4.3) for ε = 0.9, 0.5 and
//! 0.25: x → 20 m, y → 30 m, θ → 0 from hover at the origin (Figs 6.4.1–6.4.3).
//!
//! The controller acts on deviations from hover: it reads (x, y) and its δu is applied as
//! `u = (δu₁, g + δu₂)` ([`Pvtol::hover_deviation`]). RK4 with 20 sub-steps of 10 ms.

use super::{ExampleReport, Output, Verdict, g4};
use crate::commands::simulate::{design_quantities, design_spec, run_spec_scenario, scenarios};
use crate::spec;
use odsmc::design::Design;
use odsmc_sim::models::pvtol::Pvtol;
use odsmc_sim::plot::{Figure, Panel, Quantity, series};
use odsmc_sim::scenario::{DesignQuantities, IntegratorSpec, ScenarioRun, run_scenario};
use odsmc_sim::{Plant, Trajectory};
use std::path::Path;

/// The spec of the example (also usable with `odsmc simulate`).
pub const SPEC: &str = include_str!("../../../../examples/pvtol.toml");
/// Path of [`SPEC`] in the repository.
pub const SPEC_PATH: &str = "examples/pvtol.toml";
/// The coupling coefficients flown.
pub const EPSILONS: [f64; 3] = [0.9, 0.5, 0.25];
/// Tracking tolerance on x and y at the end of the run (m).
pub const TOLERANCE: f64 = 0.05;
/// |θ| above which a run is called divergent (rad): beyond ±π/2 the thrust points downwards.
pub const THETA_LIMIT: f64 = std::f64::consts::FRAC_PI_2;

/// Figures of one flight.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightFigures {
    /// ε of the flown model.
    pub epsilon: f64,
    /// |x − 20|, |y − 30| at the end (m).
    pub final_error: [f64; 2],
    /// max |θ| (rad).
    pub max_abs_theta: f64,
    /// max |δu₁| (rad/s²), max |δu₂| (m/s²).
    pub max_abs_du: [f64; 2],
    /// Time after which |x − 20| and |y − 30| stay below [`TOLERANCE`] (s).
    pub settled_at: Option<f64>,
    /// Largest initial move of x against the command, min(x) (m) — the non-minimum-phase dip.
    pub min_x: f64,
    /// Whether the run stayed within the tolerance at the end and |θ| < [`THETA_LIMIT`].
    pub tracks: bool,
    /// The engine stopped the run (state not finite) at this time.
    pub diverged_at: Option<f64>,
}

/// Everything the example computes.
#[derive(Debug, Clone)]
pub struct PvtolResults {
    /// The ε = 0.9 design.
    pub design: Design,
    /// The linear model with the same scenario.
    pub linear: ScenarioRun,
    /// Nonlinear flights.
    pub flights: Vec<(FlightFigures, ScenarioRun)>,
}

fn flight_figures(eps: f64, tr: &Trajectory, target: [f64; 2]) -> FlightFigures {
    let n = tr.len();
    let e = |k: usize| [(tr.y.at(k, 0) - target[0]).abs(), (tr.y.at(k, 1) - target[1]).abs()];
    let max_abs_theta =
        tr.x.column(2).iter().fold(0.0_f64, |m, v| if v.is_finite() { m.max(v.abs()) } else { f64::INFINITY });
    let final_error = if n > 0 { e(n - 1) } else { [f64::INFINITY; 2] };
    let last_out = (0..n).rev().find(|&k| e(k).iter().any(|v| *v > TOLERANCE));
    let settled_at = match last_out {
        None => Some(0.0),
        Some(k) if k + 1 < n => Some(tr.t[k + 1]),
        Some(_) => None,
    };
    let tracks = tr.diverged_at.is_none() && final_error.iter().all(|v| *v <= TOLERANCE) && max_abs_theta < THETA_LIMIT;
    FlightFigures {
        epsilon: eps,
        final_error,
        max_abs_theta,
        max_abs_du: [
            tr.u.column(0).iter().fold(0.0, |m: f64, v| m.max(v.abs())),
            tr.u.column(1).iter().fold(0.0, |m: f64, v| m.max(v.abs())),
        ],
        settled_at,
        min_x: tr.y.column(0).iter().fold(f64::INFINITY, |m, &v| m.min(v)),
        tracks,
        diverged_at: tr.diverged_at,
    }
}

/// Runs the design and the flights (no files).
///
/// # Errors
/// Spec, design or simulation failures.
pub fn compute() -> anyhow::Result<PvtolResults> {
    let l = spec::parse(SPEC, SPEC_PATH)?;
    let d = design_spec(&l)?;
    let q = design_quantities(&l.plant, &d)?;
    let scs = scenarios(&l)?;
    let sc = scs
        .iter()
        .find(|s| s.name == "track")
        .ok_or_else(|| anyhow::anyhow!("{SPEC_PATH}: scenario `track` missing"))?;
    let linear = run_spec_scenario(&l, &d, &q, sc)?;
    let target = [20.0, 30.0];
    let mut nl = sc.clone();
    nl.integrator = Some(IntegratorSpec { method: Some("rk4".into()), substeps: Some(20), ..Default::default() });
    let mut flights = Vec::new();
    for eps in EPSILONS {
        let run = run_scenario(
            &nl,
            Plant::nonlinear(Pvtol::new(eps).hover_deviation()),
            &d.controller,
            &DesignQuantities::default(),
            None,
        )?;
        flights.push((flight_figures(eps, &run.trajectory, target), run));
    }
    Ok(PvtolResults { design: d, linear, flights })
}

fn panel(title: &str, y: &str, series: Vec<odsmc_sim::plot::Series>) -> Panel {
    Panel { title: title.into(), x_label: "t [s]".into(), y_label: y.into(), series, y_range: None }
}

fn flights_figure(r: &PvtolResults) -> Figure {
    let runs: Vec<(String, &Trajectory)> =
        r.flights.iter().map(|(f, run)| (format!("ε = {}", f.epsilon), &run.trajectory)).collect();
    let lin = &r.linear.trajectory;
    let with_linear = |q: Quantity, name: &str| {
        let mut v: Vec<_> = runs.iter().map(|(l, tr)| series(tr, q, l)).collect();
        v.push(series(lin, q, &format!("linear model ({name})")));
        v
    };
    let mut f = Figure::new(
        "§6.4 PVTOL, ODSMC designed at ε = 0.9, flown on the nonlinear model: x → 20 m, y → 30 m",
        vec![
            panel("Fig 6.4.1: horizontal position x", "x  [m]", with_linear(Quantity::Output(0), "ε = 0.9")),
            panel("Fig 6.4.2: altitude y", "y  [m]", with_linear(Quantity::Output(1), "ε = 0.9")),
            panel("Fig 6.4.3: roll angle θ", "θ  [rad]", with_linear(Quantity::State(2), "ε = 0.9")),
            panel(
                "roll acceleration input δu₁",
                "δu₁  [rad/s²]",
                runs.iter().map(|(l, tr)| series(tr, Quantity::Input(0), l)).collect(),
            ),
            panel(
                "thrust acceleration input δu₂ = u₂ − g",
                "δu₂  [m/s²]",
                runs.iter().map(|(l, tr)| series(tr, Quantity::Input(1), l)).collect(),
            ),
            panel("trajectory in the plane (y against x)", "y  [m]", {
                runs.iter()
                    .map(|(l, tr)| {
                        let mut s = series(tr, Quantity::Output(1), l);
                        s.x = tr.y.column(0);
                        s
                    })
                    .collect()
            }),
        ],
    );
    f.panels[5].x_label = "x  [m]".into();
    f.columns = 2;
    f.width = 1400;
    f
}

/// Runs the example into `dir`.
///
/// # Errors
/// Design, simulation, plotting or I/O failures.
pub fn run(dir: &Path) -> anyhow::Result<ExampleReport> {
    let r = compute()?;
    let mut out = Output::new(dir)?;
    out.plot("flights.png", &flights_figure(&r))?;
    out.csv("linear.csv", &r.linear.trajectory)?;
    for (f, run) in &r.flights {
        out.csv(&format!("nonlinear_eps_{}.csv", f.epsilon), &run.trajectory)?;
    }
    let mut rep = ExampleReport::new(
        "pvtol",
        "nonlinear PVTOL: x → 20 m, y → 30 m for ε = 0.9, 0.5, 0.25 with the ε = 0.9 design",
        "§6.4",
    );
    rep.setup.push(format!(
        "Design: `odsmc design {SPEC_PATH}` — dynamic tracking ODSMC on the hover linearisation at ε = 0.9, τ = 0.2 s, \
         with σ(G11 − ΩTG21) = {{0.8, 0.82, 0.86, 0.88}} and σ(G̃m) = {{0.8, 0.85, 0.875, 0.825, 0.9, 0.95}}, S_r = 0 \
         (not stated). Closed-loop poles (verified): {}.",
        r.design.closed_loop_poles.iter().map(|z| format!("{:.3}", z.re)).collect::<Vec<_>>().join(", ")
    ));
    rep.setup.push(format!(
        "Flights: the nonlinear model (6.4.1)–(6.4.3), g = 9.81 m/s², from hover at the origin, steps x → 20 m, \
         y → 30 m at t = 0, 40 s, RK4 (10 ms). Tracking tolerance: |x − 20|, |y − 30| ≤ {TOLERANCE} m at the end; \
         a run with |θ| ≥ π/2 is called divergent."
    ));
    if r.design.robustness.is_none() {
        rep.notes.push(format!(
            "No robustness bound: {}",
            r.design.robustness_error.clone().unwrap_or_else(|| "robustness disabled".into())
        ));
    }
    let lin = flight_figures(0.9, &r.linear.trajectory, [20.0, 30.0]);
    rep.figure(
        "linear model: final |x − 20|, |y − 30|; max |θ|",
        format!("{} m, {} m; {} rad", g4(lin.final_error[0]), g4(lin.final_error[1]), g4(lin.max_abs_theta)),
    );
    for (f, _) in &r.flights {
        let state = match f.diverged_at {
            Some(t) => format!("DIVERGED at t = {t} s"),
            None if f.tracks => "tracks".to_string(),
            None => "does not track".to_string(),
        };
        rep.figure(
            format!("ε = {}: final |x − 20|, |y − 30|", f.epsilon),
            format!("{} m, {} m ({state})", g4(f.final_error[0]), g4(f.final_error[1])),
        );
        rep.figure(
            format!("ε = {}: max |θ|, within {TOLERANCE} m after", f.epsilon),
            format!(
                "{} rad ({:.1}°), {} s",
                g4(f.max_abs_theta),
                f.max_abs_theta.to_degrees(),
                super::g4o(f.settled_at)
            ),
        );
        rep.figure(
            format!("ε = {}: min x (non-minimum-phase dip), max |δu₁|, max |δu₂|", f.epsilon),
            format!("{} m, {} rad/s², {} m/s²", g4(f.min_x), g4(f.max_abs_du[0]), g4(f.max_abs_du[1])),
        );
    }
    let all = r.flights.iter().all(|(f, _)| f.tracks);
    rep.claim(
        "Figs 6.4.1–6.4.3: tracking is good and θ well regulated as ε varies from 0.9 to 0.25",
        r.flights
            .iter()
            .map(|(f, _)| {
                format!(
                    "ε = {}: {} (max |θ| {:.1}°)",
                    f.epsilon,
                    if f.tracks { "tracks" } else { "fails" },
                    f.max_abs_theta.to_degrees()
                )
            })
            .collect::<Vec<_>>()
            .join("; "),
        if all {
            Verdict::Agrees
        } else if r.flights.iter().any(|(f, _)| f.tracks) {
            Verdict::Partly
        } else {
            Verdict::Disagrees
        },
    );
    let dx: f64 = r.flights.iter().map(|(f, _)| f.final_error[0]).fold(0.0, f64::max);
    rep.claim(
        "as ε varies, the horizontal position is affected very minimally",
        format!(
            "x(40 s) within {} m of 20 m for every ε; max |θ| ranges {:.1}°–{:.1}°",
            g4(dx),
            r.flights.iter().map(|(f, _)| f.max_abs_theta.to_degrees()).fold(f64::INFINITY, f64::min),
            r.flights.iter().map(|(f, _)| f.max_abs_theta.to_degrees()).fold(0.0, f64::max)
        ),
        if all { Verdict::Agrees } else { Verdict::Partly },
    );
    rep.notes.push(
        "The x channel is non-minimum phase (zeros ±√(g/ε)): to move right the aircraft first rolls, which pushes it \
         left (ẍ = −g θ + ε u₁); the dip of x below 0 at the start is that zero, not a fault of the controller."
            .into(),
    );
    rep.files = out.files;
    Ok(rep)
}
