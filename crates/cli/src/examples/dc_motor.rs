//! §5.5.2: the static ODSMC with integral action of the DC-motor rig (spec
//! `examples/dc_motor.toml`, K = −1.2), on
//!
//! * the identified discrete model (as printed) — and, where an external torque is needed, the
//!   continuous motor fitted to it ([`DcMotorParams::fitted`]: its ZOH discretisation equals the
//!   identified model to the printed 4 decimals, after a scaling of the velocity state);
//! * the same motor with Coulomb/stick-slip friction ([`DcMotorParams::rig`], T_c = 4 mN·m,
//!   T_s = 6 mN·m — assumed values, the thesis gives none).
//!
//! Fig 5.5.5: a hand grabs the shaft at 0.5 s, holds it at 0.5 rad (a stiff spring–damper,
//! [`ShaftHold::firm`]) and releases it at 3.5 s (point 'A'); the integrator winds up meanwhile.
//! Fig 5.5.6: a 0.5 rad/s ramp of the demand from 1 s to 5 s.

use super::{ExampleReport, Output, Verdict, g4, g4o};
use crate::commands::simulate::{design_quantities, design_spec, run_spec_scenario, scenarios};
use crate::spec;
use odsmc::design::Design;
use odsmc_lti::c64;
use odsmc_lti::linalg::match_distance;
use odsmc_sim::models::dc_motor::{DcMotor, DcMotorParams, ShaftHold};
use odsmc_sim::plot::{Figure, Panel, Quantity, series};
use odsmc_sim::scenario::{DesignQuantities, Scenario, ScenarioRun, run_scenario};
use odsmc_sim::{Plant, Trajectory};
use std::path::Path;

/// The spec of the example (also usable with `odsmc simulate`).
pub const SPEC: &str = include_str!("../../../../examples/dc_motor.toml");
/// Path of [`SPEC`] in the repository.
pub const SPEC_PATH: &str = "examples/dc_motor.toml";
/// Hold: angle (rad), grab and release times (s).
pub const HOLD: (f64, f64, f64) = (0.5, 0.5, 3.5);

/// The hold/release scenario on the physical motors (RK4, 10 sub-steps of 3 ms: the hand's
/// 58 rad/s mode and the 201 s⁻¹ electrical pole are resolved).
const HOLD_SCENARIO: &str = r#"
name = "hold-release"
duration = 8.0
integrator = { method = "rk4", substeps = 10 }
"#;

/// Figures of the hold/release run.
#[derive(Debug, Clone, PartialEq)]
pub struct HoldFigures {
    /// θ just before the release (rad).
    pub theta_at_release: f64,
    /// Integrator state x_r just before the release (windup).
    pub xr_at_release: f64,
    /// max |armature current| while held (A).
    pub max_current_held: f64,
    /// max |voltage| (V).
    pub max_voltage: f64,
    /// Time from the release until |θ| stays within 5 % of θ(release) (s).
    pub recovery_5pct: Option<f64>,
    /// The same for 2 %.
    pub recovery_2pct: Option<f64>,
    /// Undershoot below 0 after the release, in % of θ(release).
    pub overshoot_percent: f64,
    /// θ at the end (rad).
    pub final_theta: f64,
}

/// Figures of the ramp run.
#[derive(Debug, Clone, PartialEq)]
pub struct RampFigures {
    /// max |i| (A).
    pub max_current: f64,
    /// max |r − θ| while the ramp rises (rad).
    pub max_error_ramp: f64,
    /// |r − θ| at the end (rad).
    pub final_error: f64,
    /// First time θ moves by more than 1 mrad after the ramp starts (s).
    pub breakaway_time: Option<f64>,
    /// Sign reversals of Δu per second while the ramp rises, counting only steps |Δu| above 0.1 %
    /// of max |u| (the zig-zag of the control signal).
    pub du_reversals_per_s: f64,
}

/// Everything the example computes.
#[derive(Debug, Clone)]
pub struct DcMotorResults {
    /// The design.
    pub design: Design,
    /// Closed-loop poles with the identified model.
    pub poles: Vec<c64>,
    /// Distance of the poles from the printed {0.8018 ± 0.1032i, 0.9545, 0}.
    pub pole_distance: f64,
    /// Hold/release: (label, figures, run) for the fitted and the friction motor.
    pub hold: Vec<(String, HoldFigures, ScenarioRun)>,
    /// Ramp 0.5 rad/s: identified model, fitted motor, friction motor.
    pub ramp: Vec<(String, RampFigures, ScenarioRun)>,
    /// Ramp 0.05 rad/s: identified model, friction motor.
    pub slow_ramp: Vec<(String, RampFigures, ScenarioRun)>,
    /// 1 rad step on the identified model.
    pub step: ScenarioRun,
}

fn hold_figures(tr: &Trajectory) -> anyhow::Result<HoldFigures> {
    let (_, on, off) = HOLD;
    let k_rel = tr.index_at(off).saturating_sub(1);
    let k_on = tr.index_at(on);
    let st = tr.step_metrics(0, None, Some(0.0), off, None, 0.05)?;
    let max_current_held = (k_on..=k_rel).map(|k| tr.x.at(k, 2).abs()).fold(0.0, f64::max);
    Ok(HoldFigures {
        theta_at_release: tr.y.at(k_rel, 0),
        xr_at_release: tr.xc.at(k_rel, 0),
        max_current_held,
        max_voltage: tr.u.max_abs(),
        recovery_5pct: st.settling_time_band,
        recovery_2pct: st.settling_time_2pct,
        overshoot_percent: st.overshoot_percent,
        final_theta: tr.y.at(tr.len() - 1, 0),
    })
}

fn ramp_figures(tr: &Trajectory, window: (f64, f64)) -> RampFigures {
    let (k0, k1) = (tr.index_at(window.0), tr.index_at(window.1).min(tr.len() - 1));
    let err = |k: usize| (tr.r.at(k, 0) - tr.y.at(k, 0)).abs();
    let du: Vec<f64> = (k0 + 1..=k1).map(|k| tr.u.at(k, 0) - tr.u.at(k - 1, 0)).collect();
    // Reversals of Δu that are visible: |Δu| above 0.1 % of max |u| on the window (rounding-level
    // wiggles of a settled signal do not count).
    let umax = (k0..=k1).map(|k| tr.u.at(k, 0).abs()).fold(0.0, f64::max);
    let reversals = du.windows(2).filter(|w| w[0] * w[1] < 0.0 && w[1].abs() > 1e-3 * umax).count();
    let breakaway_time = (k0..=k1).find(|&k| (tr.y.at(k, 0) - tr.y.at(k0, 0)).abs() > 1e-3).map(|k| tr.t[k]);
    RampFigures {
        breakaway_time,
        max_current: tr.x.column(2).iter().fold(0.0, |m, v| m.max(v.abs())),
        max_error_ramp: (k0..=k1).map(err).fold(0.0, f64::max),
        final_error: err(tr.len() - 1),
        du_reversals_per_s: reversals as f64 / (tr.t[k1] - tr.t[k0]),
    }
}

/// Runs the design and the simulations (no files).
///
/// # Errors
/// Spec, design or simulation failures.
pub fn compute() -> anyhow::Result<DcMotorResults> {
    let l = spec::parse(SPEC, SPEC_PATH)?;
    let d = design_spec(&l)?;
    let q = design_quantities(&l.plant, &d)?;
    let scs = scenarios(&l)?;
    let find = |n: &str| {
        scs.iter().find(|s| s.name == n).ok_or_else(|| anyhow::anyhow!("{SPEC_PATH}: scenario `{n}` missing"))
    };
    let poles = d.closed_loop_poles.clone();
    let printed = [c64::new(0.8018, 0.1032), c64::new(0.8018, -0.1032), c64::new(0.9545, 0.0), c64::new(0.0, 0.0)];
    let pole_distance = match_distance(&poles, &printed);
    let hold_sc: Scenario = toml::from_str(HOLD_SCENARIO)?;
    // The physical motors have states (θ, ω, i), not the identified coordinates: no V, s.
    let none = DesignQuantities::default();
    let mut hold = Vec::new();
    for (label, params) in [
        ("fitted motor (≡ identified model)", DcMotorParams::fitted()),
        ("motor with stick-slip friction", DcMotorParams::rig()),
    ] {
        let mut motor = DcMotor::new(params);
        motor.hold = Some(ShaftHold::firm(HOLD.0, HOLD.1, HOLD.2));
        let run = run_scenario(&hold_sc, Plant::nonlinear(motor), &d.controller, &none, None)?;
        hold.push((label.to_string(), hold_figures(&run.trajectory)?, run));
    }
    let ramps =
        |name: &str, motors: &[(&str, DcMotorParams)]| -> anyhow::Result<Vec<(String, RampFigures, ScenarioRun)>> {
            let sc = find(name)?;
            let ramp = sc
                .reference
                .as_ref()
                .and_then(|r| r.ramp.as_ref())
                .ok_or_else(|| anyhow::anyhow!("{SPEC_PATH}: scenario `{name}` needs reference.ramp"))?;
            let window = (ramp.start, ramp.until.unwrap_or(sc.duration));
            let mut rk4 = sc.clone();
            rk4.integrator = hold_sc.integrator.clone();
            let id = run_spec_scenario(&l, &d, &q, sc)?;
            let mut out = vec![("identified model".to_string(), ramp_figures(&id.trajectory, window), id)];
            for (label, params) in motors {
                let run = run_scenario(&rk4, Plant::nonlinear(DcMotor::new(*params)), &d.controller, &none, None)?;
                out.push((label.to_string(), ramp_figures(&run.trajectory, window), run));
            }
            Ok(out)
        };
    let friction = ("motor with stick-slip friction", DcMotorParams::rig());
    let ramp = ramps("ramp", &[("fitted motor", DcMotorParams::fitted()), friction])?;
    let slow_ramp = ramps("ramp-slow", &[friction])?;
    let step = run_spec_scenario(&l, &d, &q, find("step")?)?;
    Ok(DcMotorResults { design: d, poles, pole_distance, hold, ramp, slow_ramp, step })
}

fn panel(title: &str, y: &str, series: Vec<odsmc_sim::plot::Series>) -> Panel {
    Panel { title: title.into(), x_label: "t [s]".into(), y_label: y.into(), series, y_range: None }
}

fn hold_figure(r: &DcMotorResults) -> Figure {
    let runs: Vec<(&String, &Trajectory)> = r.hold.iter().map(|(l, _, run)| (l, &run.trajectory)).collect();
    let mut f = Figure::new(
        "§5.5.2 Fig 5.5.5: shaft held at 0.5 rad from 0.5 s, released at 3.5 s ('A'), under closed-loop control",
        vec![
            panel("position θ", "θ  [rad]", runs.iter().map(|(l, tr)| series(tr, Quantity::Output(0), l)).collect()),
            panel(
                "control signal (armature voltage)",
                "v  [V]",
                runs.iter().map(|(l, tr)| series(tr, Quantity::Input(0), l)).collect(),
            ),
            panel(
                "integrator state x_r (windup while held)",
                "x_r  [rad·s]",
                runs.iter().map(|(l, tr)| series(tr, Quantity::ControllerState(0), l)).collect(),
            ),
            panel("armature current", "i  [A]", runs.iter().map(|(l, tr)| series(tr, Quantity::State(2), l)).collect()),
        ],
    );
    f.columns = 2;
    f.width = 1400;
    f
}

fn ramp_figure(ramp: &[(String, RampFigures, ScenarioRun)], title: &str) -> Figure {
    let runs: Vec<(&String, &Trajectory)> = ramp.iter().map(|(l, _, run)| (l, &run.trajectory)).collect();
    let mut pos = panel(
        "position θ and demand r",
        "θ  [rad]",
        runs.iter().map(|(l, tr)| series(tr, Quantity::Output(0), l)).collect(),
    );
    pos.series.push(series(runs[0].1, Quantity::Reference(0), "demand r"));
    let mut f = Figure::new(
        title,
        vec![
            pos,
            panel(
                "control signal (armature voltage)",
                "v  [V]",
                runs.iter().map(|(l, tr)| series(tr, Quantity::Input(0), l)).collect(),
            ),
            panel(
                "tracking error r − θ",
                "r − θ  [rad]",
                runs.iter()
                    .map(|(l, tr)| {
                        let mut s = series(tr, Quantity::Output(0), l);
                        for (k, v) in s.y.iter_mut().enumerate() {
                            *v = tr.r.at(k, 0) - *v;
                        }
                        s
                    })
                    .collect(),
            ),
            panel("armature current", "i  [A]", runs.iter().map(|(l, tr)| series(tr, Quantity::State(2), l)).collect()),
        ],
    );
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
    out.plot("hold_release.png", &hold_figure(&r))?;
    out.plot(
        "ramp.png",
        &ramp_figure(&r.ramp, "§5.5.2 Fig 5.5.6: tracking a ramped demand (0.5 rad/s from 1 s to 5 s)"),
    )?;
    out.plot(
        "ramp_slow.png",
        &ramp_figure(&r.slow_ramp, "§5.5.2 a slow ramp (0.05 rad/s from 1 s to 9 s): stick-slip with friction"),
    )?;
    out.csv("hold_release_fitted.csv", &r.hold[0].2.trajectory)?;
    out.csv("hold_release_friction.csv", &r.hold[1].2.trajectory)?;
    out.csv("ramp_identified.csv", &r.ramp[0].2.trajectory)?;
    out.csv("ramp_fitted.csv", &r.ramp[1].2.trajectory)?;
    out.csv("ramp_friction.csv", &r.ramp[2].2.trajectory)?;
    out.csv("ramp_slow_identified.csv", &r.slow_ramp[0].2.trajectory)?;
    out.csv("ramp_slow_friction.csv", &r.slow_ramp[1].2.trajectory)?;
    out.csv("step_identified.csv", &r.step.trajectory)?;
    let mut rep = ExampleReport::new(
        "dc-motor",
        "DC-motor rig: shaft held and released, ramp tracking, identified and friction models",
        "§5.5.2",
    );
    let c = &r.design.controller;
    rep.setup.push(format!(
        "Design: `odsmc design {SPEC_PATH}` — static ODSMC with integral action, K = −1.2: u = {:.4} x_r {:+.4} θ \
         {:+.4} r (printed 0.7538, −0.6675, 0.0226).",
        c.c[(0, 0)],
        c.d_y[(0, 0)],
        c.d_r[(0, 0)]
    ));
    rep.setup.push(
        "Plants: the identified discrete model; the continuous motor fitted to it (R = 0.486 Ω, L = 2.26 mH, \
         K = 0.0974 N·m/A, J = 1.48e-3 kg·m², b = 5.36e-3 N·m·s/rad; poles 0, −18.0, −201.1 s⁻¹), which can be held \
         by a torque; and that motor with Karnopp stick-slip friction T_c = 4 mN·m, T_s = 6 mN·m (assumed: the \
         thesis gives no friction data). The hand is a spring–damper (5 N·m/rad, 0.1 N·m·s/rad) pulling to 0.5 rad."
            .into(),
    );
    rep.figure(
        "closed-loop poles (identified model)",
        r.poles
            .iter()
            .map(|z| if z.im.abs() < 1e-9 { format!("{:.4}", z.re) } else { format!("{:.4}{:+.4}i", z.re, z.im) })
            .collect::<Vec<_>>()
            .join(", "),
    );
    if let Some(rb) = &r.design.robustness {
        rep.figure("μ, ρ₁ = 1/√μ", format!("{}, {}  (thesis 16.7278, 0.2445)", g4(rb.mu), g4(rb.rho1)));
    }
    for (label, f, _) in &r.hold {
        rep.figure(
            format!("hold ({label}): θ, x_r just before release"),
            format!("{} rad, {}", g4(f.theta_at_release), g4(f.xr_at_release)),
        );
        rep.figure(
            format!("hold ({label}): max current held, max |v|"),
            format!("{} A, {} V", g4(f.max_current_held), g4(f.max_voltage)),
        );
        rep.figure(
            format!("release ({label}): back within 5 % / 2 %, undershoot"),
            format!("{} s / {} s, {:.1} %", g4o(f.recovery_5pct), g4o(f.recovery_2pct), f.overshoot_percent),
        );
    }
    for (what, runs) in [("ramp 0.5 rad/s", &r.ramp), ("ramp 0.05 rad/s", &r.slow_ramp)] {
        for (label, f, _) in runs.iter() {
            rep.figure(format!("{what} ({label}): max current"), format!("{} A", g4(f.max_current)));
            rep.figure(
                format!("{what} ({label}): max |r − θ| while rising, final |r − θ|"),
                format!("{} rad, {} rad", g4(f.max_error_ramp), g4(f.final_error)),
            );
            rep.figure(
                format!("{what} ({label}): sign reversals of Δu while rising"),
                format!("{:.1} per s", f.du_reversals_per_s),
            );
        }
    }
    if let Some(st) = &r.step.step {
        rep.figure(
            "1 rad step (identified): overshoot, rise time, 5 % settling",
            format!("{:.2} %, {} s, {} s", st.overshoot_percent, g4o(st.rise_time), g4o(st.settling_time_band)),
        );
    }
    rep.claim(
        "closed-loop poles {0.8018 ± 0.1032i, 0.9545} (and 0)",
        format!("distance from the printed set {}", g4(r.pole_distance)),
        if r.pole_distance < 1e-3 { Verdict::Agrees } else { Verdict::Disagrees },
    );
    for (label, f, _) in &r.hold {
        let ok = f.recovery_5pct.is_some_and(|t| t < 4.0) && f.final_theta.abs() < 0.01;
        rep.claim(
            format!("Fig 5.5.5: after the release the shaft returns to zero in about two seconds ({label})"),
            format!(
                "within 5 % after {} s, 2 % after {} s; final θ {} rad",
                g4o(f.recovery_5pct),
                g4o(f.recovery_2pct),
                g4(f.final_theta)
            ),
            if ok && f.recovery_5pct.is_some_and(|t| t <= 2.5) {
                Verdict::Agrees
            } else if ok {
                Verdict::Partly
            } else {
                Verdict::Disagrees
            },
        );
    }
    let (id, fr) = (&r.slow_ramp[0].1, &r.slow_ramp[1].1);
    rep.claim(
        "Fig 5.5.6: the zig-zag of the control signal comes from stick-slip, not chattering (the law is linear)",
        format!(
            "slow ramp: visible Δu reversals {:.2}/s without friction, {:.2}/s with the friction model (a break-away \
             jump at t ≈ {} s and a decaying oscillation, not a sustained zig-zag)",
            id.du_reversals_per_s,
            fr.du_reversals_per_s,
            g4o(r.slow_ramp[1].1.breakaway_time)
        ),
        if fr.du_reversals_per_s > 0.0 && id.du_reversals_per_s == 0.0 { Verdict::Partly } else { Verdict::Disagrees },
    );
    rep.notes.push(
        "With the assumed friction (T_c = 4 mN·m, T_s = 6 mN·m) the shaft sticks until the integrator has built up the \
         break-away torque, then jumps and oscillates; once moving at the ramp speed it does not stick again, so the \
         control signal settles. The rig's persistent zig-zag needs friction the thesis does not quantify; the point \
         that survives is that the linear law itself does not chatter (no reversals without friction)."
            .into(),
    );
    rep.notes.push(
        "The thesis's ramp slope, hold angle and timing are not stated; these are our choices (above). The maximum \
         current therefore is not comparable with the rig's 0.4346 A beyond its order of magnitude."
            .into(),
    );
    rep.files = out.files;
    Ok(rep)
}
