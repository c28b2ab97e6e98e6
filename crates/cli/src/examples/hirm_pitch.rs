//! §7.3.2: the dynamic tracking ODSMC (7.3.3) of the HIRM at Mach 0.3 (spec
//! `examples/hirm_m03_tracking.toml`) on the linear model — the continuous (A, B) under
//! zero-order hold — for the manoeuvres L1–L3 of Table 7.3.1, with the reading of "−5°" made
//! explicit in the spec's scenarios.
//!
//! **The tailplane kick.** The law (7.3.3) feeds the demand through with −14.72 rad/rad: a raw
//! 5° step alone asks for 73.6° of tailplane at the step, far outside both the ±4° the thesis
//! reports and the limits D2 (−40° … +10°) of §7.2.1 (errata §7.3). The example reports the raw
//! steps as they are, the same steps with the tailplane limits, and the steps through a
//! first-order command prefilter (T_f = 1 s, spec key `reference.prefilter`), and measures the
//! effect of each on overshoot, rise time and max |dts|.

use super::{ExampleReport, Output, Verdict, deg, g4, g4o};
use crate::commands::simulate::{design_quantities, design_spec, run_spec_scenario, scenarios};
use crate::spec;
use odsmc::design::Design;
use odsmc_sim::plot::{Figure, Panel, Quantity, Series, series};
use odsmc_sim::scenario::{Scenario, ScenarioRun};
use std::path::Path;

/// The spec of the example (also usable with `odsmc simulate`).
pub const SPEC: &str = include_str!("../../../../examples/hirm_m03_tracking.toml");
/// Path of [`SPEC`] in the repository.
pub const SPEC_PATH: &str = "examples/hirm_m03_tracking.toml";
/// Tailplane limits D2 of §7.2.1 (degrees).
pub const D2: (f64, f64) = (-40.0, 10.0);

/// Figures of one manoeuvre (angles in degrees).
#[derive(Debug, Clone, PartialEq)]
pub struct ManoeuvreFigures {
    /// Scenario name.
    pub name: String,
    /// Overshoot of the first step beyond its target (°).
    pub overshoot_deg: f64,
    /// 10–90 % rise time of the first step (s).
    pub rise_time: Option<f64>,
    /// 2 % settling time of the first step (s).
    pub settling_2pct: Option<f64>,
    /// max |dts| over the whole manoeuvre (°).
    pub max_abs_dts_deg: f64,
    /// max |dts| during the first step only (the window of the scenario's `metrics`) (°).
    pub max_abs_dts_first_step_deg: f64,
    /// Most negative and most positive dts (°).
    pub dts_range_deg: (f64, f64),
    /// Time spent outside D2 (s).
    pub time_outside_d2: f64,
    /// max |α| (°).
    pub max_abs_alpha_deg: f64,
    /// |θ − r| at the end, r as fed to the controller (after any prefilter) (°).
    pub final_error_deg: f64,
}

/// Everything the example computes.
#[derive(Debug, Clone)]
pub struct HirmPitchResults {
    /// The design.
    pub design: Design,
    /// Every scenario of the spec: figures and run.
    pub runs: Vec<(ManoeuvreFigures, ScenarioRun)>,
}

impl HirmPitchResults {
    /// The figures of a scenario by name.
    pub fn get(&self, name: &str) -> Option<&ManoeuvreFigures> {
        self.runs.iter().map(|(f, _)| f).find(|f| f.name == name)
    }
}

fn figures(run: &ScenarioRun, sc: &Scenario) -> ManoeuvreFigures {
    let tr = &run.trajectory;
    let dts: Vec<f64> = tr.u.column(0).iter().map(|v| deg(*v)).collect();
    let (w0, w1) = match &sc.metrics {
        Some(m) => (tr.index_at(m.step_time), m.until.map_or(tr.len(), |u| tr.index_at(u + 0.5 * tr.ts).min(tr.len()))),
        None => (0, tr.len()),
    };
    let first = dts[w0..w1.max(w0)].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let lo = dts.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = dts.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let outside = dts.iter().filter(|v| **v < D2.0 || **v > D2.1).count() as f64 * tr.ts;
    let (over, rise, settle) = match &run.step {
        Some(s) => (deg(s.overshoot_percent / 100.0 * (s.target - s.initial).abs()), s.rise_time, s.settling_time_2pct),
        None => (f64::NAN, None, None),
    };
    let n = tr.len();
    ManoeuvreFigures {
        name: run.name.clone(),
        overshoot_deg: over,
        rise_time: rise,
        settling_2pct: settle,
        max_abs_dts_deg: lo.abs().max(hi.abs()),
        max_abs_dts_first_step_deg: first,
        dts_range_deg: (lo, hi),
        time_outside_d2: outside,
        max_abs_alpha_deg: deg(tr.x.column(0).iter().fold(0.0, |m: f64, v| m.max(v.abs()))),
        final_error_deg: deg((tr.y.at(n - 1, 0) - tr.r.at(n - 1, 0)).abs()),
    }
}

/// Runs the design and every scenario of the spec (no files).
///
/// # Errors
/// Spec, design or simulation failures.
pub fn compute() -> anyhow::Result<HirmPitchResults> {
    let l = spec::parse(SPEC, SPEC_PATH)?;
    let d = design_spec(&l)?;
    let q = design_quantities(&l.plant, &d)?;
    let mut runs = Vec::new();
    for sc in scenarios(&l)? {
        let run = run_spec_scenario(&l, &d, &q, &sc)?;
        runs.push((figures(&run, &sc), run));
    }
    Ok(HirmPitchResults { design: d, runs })
}

fn in_deg(mut s: Series) -> Series {
    for v in s.y.iter_mut() {
        *v = deg(*v);
    }
    s
}

fn manoeuvre_figure(r: &HirmPitchResults, title: &str, names: &[&str], all_refs: bool) -> Figure {
    let runs: Vec<&ScenarioRun> =
        names.iter().filter_map(|n| r.runs.iter().find(|(f, _)| f.name == *n).map(|(_, run)| run)).collect();
    let mut theta = Panel {
        title: "pitch angle θ and demand r".into(),
        x_label: "t [s]".into(),
        y_label: "θ  [deg]".into(),
        ..Default::default()
    };
    for run in &runs {
        theta.series.push(in_deg(series(&run.trajectory, Quantity::Output(0), &format!("θ ({})", run.name))));
    }
    for run in &runs {
        if all_refs || run.name.ends_with("-shaped") || run.name.ends_with("-rate-limited") || run.name == names[0] {
            theta.series.push(in_deg(series(
                &run.trajectory,
                Quantity::Reference(0),
                &format!("r fed to the controller ({})", run.name),
            )));
        }
    }
    let mut dts = Panel {
        title: "symmetric tailplane dts (limits D2: −40° … +10°)".into(),
        x_label: "t [s]".into(),
        y_label: "dts  [deg]".into(),
        ..Default::default()
    };
    for run in &runs {
        dts.series.push(in_deg(series(&run.trajectory, Quantity::Input(0), &run.name)));
    }
    let mut zoom = dts.clone();
    zoom.title = "dts, zoom to ±15°".into();
    zoom.y_range = Some((-15.0, 15.0));
    let mut alpha = Panel {
        title: "angle of attack α".into(),
        x_label: "t [s]".into(),
        y_label: "α  [deg]".into(),
        ..Default::default()
    };
    for run in &runs {
        alpha.series.push(in_deg(series(&run.trajectory, Quantity::State(0), &run.name)));
    }
    let mut f = Figure::new(title, vec![theta, alpha, dts, zoom]);
    f.columns = 2;
    f.width = 1500;
    f
}

/// Runs the example into `dir`.
///
/// # Errors
/// Design, simulation, plotting or I/O failures.
pub fn run(dir: &Path) -> anyhow::Result<ExampleReport> {
    let r = compute()?;
    let mut out = Output::new(dir)?;
    out.plot("L1.png", &manoeuvre_figure(&r, "§7.3.2 L1 (Fig 7.3.1): +5° at 2 s, to −5° at 10 s — raw, saturated (D2), prefiltered (T_f = 2 s), rate-limited (2°/s)", &["L1", "L1-saturated", "L1-shaped", "L1-rate-limited"], false))?;
    out.plot(
        "L2.png",
        &manoeuvre_figure(
            &r,
            "§7.3.2 L2 (Fig 7.3.2): +8° at 1 s, to −5° at 7 s — raw and prefiltered (T_f = 2 s)",
            &["L2", "L2-shaped"],
            false,
        ),
    )?;
    out.plot(
        "L3.png",
        &manoeuvre_figure(&r, "§7.3.2 L3 (Fig 7.3.3): ramp +1.5°/s from 1 s, cut off at 3°", &["L3"], false),
    )?;
    out.plot(
        "readings_of_minus_5.png",
        &manoeuvre_figure(
            &r,
            "§7.3.2 the two readings of \"−5°\": to −5° (L1, L2) or by −5° (-return)",
            &["L1", "L1-return", "L2", "L2-return"],
            true,
        ),
    )?;
    for (f, run) in &r.runs {
        out.csv(&format!("{}.csv", crate::commands::simulate::file_part(&f.name)), &run.trajectory)?;
    }
    let mut rep = ExampleReport::new(
        "hirm-pitch",
        "HIRM pitch tracking (Mach 0.3), manoeuvres L1–L3: raw steps against command shaping",
        "§7.3.2",
    );
    let c = &r.design.controller;
    rep.setup.push(format!(
        "Design: `odsmc design {SPEC_PATH}` — dynamic tracking ODSMC (Ch. 6, §7.3 method) with σ(G11 − ΩTG21) = \
         {{0.97, 0.98}}, σ(G̃m) = {{0.8, 0.9, 0.98}}, S_r = 0.005. Basis-invariant gains: {:.4} on x_r, {:.4} on θ, {:.4} \
         on r (printed (7.3.3): 124.8638, 95.2110, −14.7186).",
        c.c[(0, 0)],
        c.d_y[(0, 0)],
        c.d_r[(0, 0)]
    ));
    rep.setup.push(
        "Plant: the continuous Mach 0.3 model (α, q, θ) under zero-order hold (exact propagation), τ = 0.025 s. \
         Reading of Table 7.3.1: \"−5° at t = 10 s\" is taken as the demand going to −5° (scenarios L1, L2); the \
         alternative reading, a step by −5°, is scenario L1-return (back to 0°) / L2-return (to 3°). Overshoot and rise \
         time are those of the first step."
            .into(),
    );
    rep.figure(
        "closed-loop poles",
        r.design.closed_loop_poles.iter().map(|z| format!("{:.3}", z.re)).collect::<Vec<_>>().join(", "),
    );
    if let Some(rb) = &r.design.robustness {
        rep.figure(
            "μ, ρ₁ = 1/√μ (certified; thesis μ = 2.7792, not reproducible — errata)",
            format!("{}, {}", g4(rb.mu), g4(rb.rho1)),
        );
    }
    for (f, _) in &r.runs {
        rep.figure(
            format!("{}: overshoot, rise (10–90 %), 2 % settling", f.name),
            format!("{}°, {} s, {} s", g4(f.overshoot_deg), g4o(f.rise_time), g4o(f.settling_2pct)),
        );
        rep.figure(
            format!("{}: dts range, max |dts| in the first step, time outside D2, max |α|", f.name),
            format!(
                "{:.2}° … {:.2}°, {:.2}°, {} s, {}°",
                f.dts_range_deg.0,
                f.dts_range_deg.1,
                f.max_abs_dts_first_step_deg,
                g4(f.time_outside_d2),
                g4(f.max_abs_alpha_deg)
            ),
        );
    }
    if let (Some(raw), Some(sh), Some(rl), Some(sat)) =
        (r.get("L1"), r.get("L1-shaped"), r.get("L1-rate-limited"), r.get("L1-saturated"))
    {
        let verdict = |raw_ok: bool, shaped_ok: bool| {
            if raw_ok {
                Verdict::Agrees
            } else if shaped_ok {
                Verdict::Partly
            } else {
                Verdict::Disagrees
            }
        };
        rep.claim(
            "L1: overshoot less than 0.2°",
            format!(
                "raw {}°, saturated {}°; prefiltered T_f = 2 s {}°, rate-limited {}°",
                g4(raw.overshoot_deg),
                g4(sat.overshoot_deg),
                g4(sh.overshoot_deg),
                g4(rl.overshoot_deg)
            ),
            verdict(raw.overshoot_deg < 0.2, sh.overshoot_deg < 0.2),
        );
        let near = |t: Option<f64>| t.is_some_and(|t| (t - 2.5).abs() <= 0.5);
        rep.claim(
            "L1: rise time approximately 2.5 s",
            format!(
                "raw {} s; prefiltered {} s, rate-limited {} s",
                g4o(raw.rise_time),
                g4o(sh.rise_time),
                g4o(rl.rise_time)
            ),
            verdict(near(raw.rise_time), near(sh.rise_time)),
        );
        rep.claim(
            "L1: maximum tailplane deflection ±4°, well within D2 (−40° … 10°)",
            format!(
                "raw: {:.1}° at the first step, {:.1}° at the second ({} s outside D2); prefiltered {:.2}° / {:.2}°; \
                 rate-limited {:.2}° / {:.2}°",
                raw.max_abs_dts_first_step_deg,
                raw.max_abs_dts_deg,
                g4(raw.time_outside_d2),
                sh.max_abs_dts_first_step_deg,
                sh.max_abs_dts_deg,
                rl.max_abs_dts_first_step_deg,
                rl.max_abs_dts_deg
            ),
            verdict(raw.max_abs_dts_first_step_deg <= 4.5, sh.max_abs_dts_first_step_deg <= 4.5),
        );
    }
    if let Some(l3) = r.get("L3") {
        rep.claim(
            "L3: a relatively small dts is needed to track the ramp",
            format!("max |dts| {:.2}°, final error {:.2e}°", l3.max_abs_dts_deg, l3.final_error_deg),
            if l3.max_abs_dts_deg < 5.0 { Verdict::Agrees } else { Verdict::Disagrees },
        );
    }
    rep.notes.push(
        "The raw-step tailplane kick is the feed-through D_r = −H2⁻¹(K1Γ3 + τKr + S_r) of (6.3.18): H2 ≈ 0.001 is \
         tiny because one sample of tailplane barely moves θ, so any demand step is amplified ~15×. No reading of the \
         table removes it; the thesis's ±4° is only consistent with a shaped command. The prefilter leaves the loop \
         (and its robustness bound) unchanged and only reshapes r; the `-saturated` run shows what the limits D2 do to \
         a raw step."
            .into(),
    );
    rep.files = out.files;
    Ok(rep)
}
