//! §4.4.1: the dynamic ODSMC of the HIRM at Mach 0.8 (spec `examples/hirm_m08_dynamic.toml`),
//! its nominal response from x_p(0) = [0, 0, 0.1] (Fig 4.4.1), and V(k), |ΔV(k)| under a
//! 1 rad/s matched sine for the min-max law (4.4.1) against the printed law (4.4.2) (Figs
//! 4.4.2–4.4.3).
//!
//! (4.4.2) keeps the compensator (Φ, Γ) of the design and replaces the output gain by the
//! printed `[−3.7741 −5.3136 2.5822 −1.0101]` on `y = col(x_c, y_p)`; our compensator
//! coordinates are those of the thesis (the designed (4.4.1) matches its printed gain), so the
//! printed gain applies as is. Both loops are scored with the same V = zᵀPz, the Lyapunov matrix
//! of the (4.4.1) design's robustness LMI (§4.3.3), z = col(x_c, x_p).

use super::{ExampleReport, Output, Verdict, g4};
use crate::commands::simulate::{design_quantities, design_spec, run_spec_scenario, scenarios};
use crate::spec;
use odsmc::design::Design;
use odsmc_lti::linalg::eigenvalues;
use odsmc_lti::{Controller, Mat, c64};
use odsmc_sim::plot::{Figure, Panel, Quantity, series};
use odsmc_sim::scenario::{ScenarioRun, run_scenario};
use odsmc_sim::{Plant, Trajectory};
use std::path::Path;

/// The spec of the example (also usable with `odsmc simulate`).
pub const SPEC: &str = include_str!("../../../../examples/hirm_m08_dynamic.toml");
/// Path of [`SPEC`] in the repository (for messages).
pub const SPEC_PATH: &str = "examples/hirm_m08_dynamic.toml";

/// The printed law (4.4.2) on y = col(x_c, y_p).
pub const LAW_4_4_2: [f64; 4] = [-3.7741, -5.3136, 2.5822, -1.0101];

/// Figures of one law under the sine.
#[derive(Debug, Clone, PartialEq)]
pub struct LawFigures {
    /// max V(k).
    pub max_v: f64,
    /// max |ΔV(k)|.
    pub max_abs_dv: f64,
    /// RMS of V over the last 2π·2 s (periodic steady state).
    pub rms_v_tail: f64,
    /// Mean |ΔV| over the same window.
    pub mean_abs_dv_tail: f64,
    /// max |u| (rad).
    pub max_abs_u: f64,
    /// Closed-loop poles (plant + controller).
    pub poles: Vec<c64>,
}

/// Everything the example computes.
#[derive(Debug, Clone)]
pub struct HirmMinMaxResults {
    /// The (4.4.1) design.
    pub design: Design,
    /// Law (4.4.1) on col(x_c, y_p).
    pub gain_441: Mat<f64>,
    /// Nominal response from x_p(0) = [0, 0, 0.1].
    pub nominal: ScenarioRun,
    /// Time after which ‖x_p‖ stays below 1 % of ‖x_p(0)‖ (s).
    pub nominal_1pct_time: Option<f64>,
    /// Sine amplitude (rad) and frequency (rad/s).
    pub sine: (f64, f64),
    /// Law (4.4.1) under the sine.
    pub sine_441: ScenarioRun,
    /// Law (4.4.2) under the sine.
    pub sine_442: ScenarioRun,
    /// Figures of (4.4.1).
    pub fig_441: LawFigures,
    /// Figures of (4.4.2).
    pub fig_442: LawFigures,
}

fn law_figures(run: &ScenarioRun, poles: Vec<c64>, omega: f64) -> LawFigures {
    let tr = &run.trajectory;
    let window = 2.0 * 2.0 * std::f64::consts::PI / omega;
    let t_end = tr.t.last().copied().unwrap_or(0.0);
    let k0 = tr.index_at((t_end - window).max(0.0));
    let n = (tr.len() - k0).max(1) as f64;
    LawFigures {
        max_v: run.run.max_v.unwrap_or(f64::NAN),
        max_abs_dv: run.run.max_abs_dv.unwrap_or(f64::NAN),
        rms_v_tail: (tr.v[k0..].iter().map(|v| v * v).sum::<f64>() / n).sqrt(),
        mean_abs_dv_tail: tr.dv[k0..].iter().map(|v| v.abs()).sum::<f64>() / n,
        max_abs_u: run.run.max_abs_u[0],
        poles,
    }
}

/// Runs the design and the simulations (no files).
///
/// # Errors
/// Spec, design or simulation failures.
pub fn compute() -> anyhow::Result<HirmMinMaxResults> {
    let l = spec::parse(SPEC, SPEC_PATH)?;
    let d = design_spec(&l)?;
    let q = design_quantities(&l.plant, &d)?;
    let scs = scenarios(&l)?;
    let by_name = |n: &str| {
        scs.iter().find(|s| s.name == n).ok_or_else(|| anyhow::anyhow!("{SPEC_PATH}: scenario `{n}` missing"))
    };
    let nominal = run_spec_scenario(&l, &d, &q, by_name("nominal")?)?;
    let sine_sc = by_name("sine")?;
    let sine_441 = run_spec_scenario(&l, &d, &q, sine_sc)?;
    let c = &d.controller;
    let gain_441 = odsmc_lti::linalg::hstack(&[c.c.as_ref(), c.d_y.as_ref()]);
    let k = c.order();
    let law442 = Controller::new(
        c.ts,
        c.a.clone(),
        c.b_y.clone(),
        Mat::zeros(k, 0),
        Mat::from_fn(1, k, |_, j| LAW_4_4_2[j]),
        Mat::from_fn(1, 4 - k, |_, j| LAW_4_4_2[k + j]),
        Mat::zeros(1, 0),
    )?;
    let sine_442 = run_scenario(sine_sc, Plant::Discrete(l.plant.clone()), &law442, &q, None)?;
    let poles = |ctrl: &Controller| -> anyhow::Result<Vec<c64>> {
        let mut p = eigenvalues(ctrl.closed_loop(&l.plant)?.0.as_ref())?;
        p.sort_by(|a, b| a.re.total_cmp(&b.re));
        Ok(p)
    };
    let sine = sine_sc
        .disturbance
        .as_ref()
        .and_then(|d| d.sine.as_ref())
        .map(|s| (s.amplitude.expand(1, "amplitude").map(|v| v[0]).unwrap_or(f64::NAN), s.omega))
        .ok_or_else(|| anyhow::anyhow!("{SPEC_PATH}: scenario `sine` needs disturbance.sine"))?;
    let fig_441 = law_figures(&sine_441, poles(c)?, sine.1);
    let fig_442 = law_figures(&sine_442, poles(&law442)?, sine.1);
    let tr = &nominal.trajectory;
    let norm = |k: usize| tr.x.row(k).iter().map(|v| v * v).sum::<f64>().sqrt();
    let x0 = norm(0);
    let last_out = (0..tr.len()).rev().find(|&k| norm(k) > 0.01 * x0);
    let nominal_1pct_time = match last_out {
        Some(k) if k + 1 < tr.len() => Some(tr.t[k + 1]),
        Some(_) => None,
        None => Some(0.0),
    };
    Ok(HirmMinMaxResults {
        design: d,
        gain_441,
        nominal,
        nominal_1pct_time,
        sine,
        sine_441,
        sine_442,
        fig_441,
        fig_442,
    })
}

fn panel(title: &str, y: &str, series: Vec<odsmc_sim::plot::Series>) -> Panel {
    Panel { title: title.into(), x_label: "t [s]".into(), y_label: y.into(), series, y_range: None }
}

fn fmt_poles(v: &[c64]) -> String {
    v.iter()
        .map(|z| if z.im.abs() < 1e-9 { format!("{:.4}", z.re) } else { format!("{:.4}{:+.4}i", z.re, z.im) })
        .collect::<Vec<_>>()
        .join(", ")
}

fn nominal_figure(tr: &Trajectory) -> Figure {
    let mut f = Figure::new(
        "§4.4.1 HIRM Mach 0.8, dynamic ODSMC (4.4.1): nominal response from x_p(0) = [0, 0, 0.1] (Fig 4.4.1)",
        vec![
            panel(
                "states",
                "x  [rad, rad/s]",
                vec![
                    series(tr, Quantity::State(0), "α angle of attack"),
                    series(tr, Quantity::State(1), "q pitch rate"),
                    series(tr, Quantity::State(2), "θ pitch angle"),
                ],
            ),
            panel("input", "elevator  [rad]", vec![series(tr, Quantity::Input(0), "u (held)")]),
            panel(
                "compensator states",
                "x_c",
                vec![
                    series(tr, Quantity::ControllerState(0), "x_c1"),
                    series(tr, Quantity::ControllerState(1), "x_c2"),
                ],
            ),
            panel("V(k) = zᵀPz, z = col(x_c, x_p)", "V", vec![series(tr, Quantity::V, "V")]),
        ],
    );
    f.columns = 2;
    f.width = 1400;
    f
}

fn sine_figure(a: &Trajectory, b: &Trajectory, amp: f64, omega: f64) -> Figure {
    let mut f = Figure::new(
        &format!(
            "§4.4.1 HIRM Mach 0.8 under a matched sine ξ = {amp} sin({omega} t) rad: min-max law (4.4.1) vs (4.4.2)"
        ),
        vec![
            panel(
                "Fig 4.4.2: V(k) = zᵀPz (P of the (4.4.1) LMI)",
                "V",
                vec![series(a, Quantity::V, "(4.4.1) min-max"), series(b, Quantity::V, "(4.4.2)")],
            ),
            panel(
                "Fig 4.4.3: |ΔV(k)|",
                "|ΔV|",
                vec![series(a, Quantity::AbsDv, "(4.4.1) min-max"), series(b, Quantity::AbsDv, "(4.4.2)")],
            ),
            panel(
                "pitch angle",
                "θ  [rad]",
                vec![series(a, Quantity::State(2), "(4.4.1)"), series(b, Quantity::State(2), "(4.4.2)")],
            ),
            panel(
                "elevator",
                "u  [rad]",
                vec![series(a, Quantity::Input(0), "(4.4.1)"), series(b, Quantity::Input(0), "(4.4.2)")],
            ),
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
    out.plot("nominal.png", &nominal_figure(&r.nominal.trajectory))?;
    out.plot("sine_V_dV.png", &sine_figure(&r.sine_441.trajectory, &r.sine_442.trajectory, r.sine.0, r.sine.1))?;
    out.csv("nominal.csv", &r.nominal.trajectory)?;
    out.csv("sine_law_4_4_1.csv", &r.sine_441.trajectory)?;
    out.csv("sine_law_4_4_2.csv", &r.sine_442.trajectory)?;
    let mut rep = ExampleReport::new(
        "hirm-minmax",
        "dynamic ODSMC on the HIRM (Mach 0.8): min-max law (4.4.1) against (4.4.2)",
        "§4.4.1",
    );
    let rob = r.design.robustness.as_ref();
    rep.setup.push(format!(
        "Design: `odsmc design {SPEC_PATH}` — dynamic ODSMC (Ch. 4) with σ(G11 − G12Fc) = {{0.90, 0.96}} and \
         σ(G11 − ΓC1) = {{0.95, 0.50}}; law (4.4.1) on col(x_c, y_p) = [{}] (printed [−1.7073 −3.5647 2.5010 \
         −0.3255]).",
        r.gain_441.row(0).iter().map(|v| format!("{v:.4}")).collect::<Vec<_>>().join(" ")
    ));
    rep.setup.push(format!(
        "Disturbance: matched ξ(k) = {} sin({} rad/s · kτ) rad from x(0) = 0, {} s (amplitude not given in the \
         thesis; the loops are linear, so V and ΔV scale with its square). Both laws are scored with the same P.",
        r.sine.0,
        r.sine.1,
        r.sine_441.trajectory.t.last().copied().unwrap_or(0.0)
    ));
    if let Some(rb) = rob {
        rep.figure(
            "μ, ρ₁ = 1/√μ of (4.4.1) (§4.3.3, N on the physical x_p)",
            format!("{}, {}  (thesis 18.3554, 0.2334)", g4(rb.mu), g4(rb.rho1)),
        );
    }
    rep.figure("closed-loop poles of (4.4.1)", fmt_poles(&r.fig_441.poles));
    rep.figure("closed-loop poles of (4.4.2) as printed (measured)", fmt_poles(&r.fig_442.poles));
    rep.figure(
        "nominal: max |u|, ‖x_p‖ < 1 % of ‖x_p(0)‖ after",
        format!("{} rad, {} s", g4(r.nominal.run.max_abs_u[0]), super::g4o(r.nominal_1pct_time)),
    );
    for (name, f) in [("(4.4.1)", &r.fig_441), ("(4.4.2)", &r.fig_442)] {
        rep.figure(format!("sine, law {name}: max V, max |ΔV|"), format!("{}, {}", g4(f.max_v), g4(f.max_abs_dv)));
        rep.figure(
            format!("sine, law {name}: RMS V, mean |ΔV| (last two periods)"),
            format!("{}, {}", g4(f.rms_v_tail), g4(f.mean_abs_dv_tail)),
        );
        rep.figure(format!("sine, law {name}: max |u|"), format!("{} rad", g4(f.max_abs_u)));
    }
    let (a, b) = (&r.fig_441, &r.fig_442);
    let better_v = a.max_v < b.max_v && a.rms_v_tail < b.rms_v_tail;
    let better_dv = a.max_abs_dv < b.max_abs_dv && a.mean_abs_dv_tail < b.mean_abs_dv_tail;
    rep.claim(
        "Fig 4.4.2: the disturbance is better attenuated by the min-max controller (4.4.1) (V)",
        format!("max V {} vs {} ((4.4.2)), ratio {:.2}", g4(a.max_v), g4(b.max_v), b.max_v / a.max_v),
        if better_v { Verdict::Agrees } else { Verdict::Disagrees },
    );
    rep.claim(
        "Fig 4.4.3: (4.4.1) out-performs (4.4.2) on |ΔV| even for a sine",
        format!("max |ΔV| {} vs {}, ratio {:.2}", g4(a.max_abs_dv), g4(b.max_abs_dv), b.max_abs_dv / a.max_abs_dv),
        if better_dv { Verdict::Agrees } else { Verdict::Disagrees },
    );
    let has04 = b.poles.iter().any(|z| (z.re - 0.4).abs() < 5e-3 && z.im.abs() < 5e-3);
    let has096 = b.poles.iter().any(|z| (z.re - 0.96).abs() < 5e-3 && z.im.abs() < 5e-3);
    rep.claim(
        "(4.4.2): the pole at 0 is moved to 0.4, the other poles of (4.4.1) are kept",
        format!("measured poles {}", fmt_poles(&b.poles)),
        if has04 && has096 { Verdict::Agrees } else { Verdict::Partly },
    );
    rep.notes.push(
        "Why (4.4.1) wins: with S = HᵀP the law (4.4.1) minimises the worst-case ΔV over matched ξ (Prop. 2.3.1 \
         applied to the augmented system of Ch. 4); (4.4.2) gives up the deadbeat pole that makes the sliding \
         motion reached in one step, so the sine pushes the state further from the surface."
            .into(),
    );
    if !has096 {
        rep.notes.push(
            "Errata: the printed (4.4.2) places {0.40, 0.50, 0.90, 0.94, 0.95}; the text says the non-zero poles of \
             (4.4.1) (0.5, 0.9, 0.95, 0.96) are kept, but 0.96 becomes 0.94 — the comparison is with the law as \
             printed."
                .into(),
        );
    }
    rep.files = out.files;
    Ok(rep)
}
