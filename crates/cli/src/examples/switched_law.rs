//! §5.5.1: the static ODSMC with integral action on the non-minimum-phase Sharav-Schapiro plant
//! (spec `examples/sharav_schapiro_integral.toml`, K = −5), the linear law (5.5.6) against the
//! switched law (5.5.7) `u = (5.5.6) − η (HᵀPH)⁻¹ sign(S x)` for η ∈ {0.001, 0.01, 0.05}:
//!
//! * under the thesis's disturbance ξ(k) = 0.05 sin(5τk), r = 0 (Figs 5.5.2–5.5.4);
//! * under the worst-case matched disturbance |ξ(k)| ≤ 0.05: at each sample ξ(k) = ±0.05,
//!   whichever makes V(k+1) larger (V(k+1) is a convex quadratic in ξ, so the maximum over the
//!   interval is at an end point). This is the disturbance the min-max property is about.
//!
//! **Theory.** With `S = HᵀP` and the min-max law, `s(k+1) = SH ξ(k)` (Prop. 2.3.2, SH = HᵀPH) and
//! `ΔV = −xᵀQx + ξᵀHᵀPHξ`. Adding `w = −η(HᵀPH)⁻¹sign(s)` gives `s(k+1) = SH ξ(k) − η sign(s(k))`
//! and `ΔV = −xᵀQx + HᵀPH (ξ + w)²`: for any state the worst admissible ξ (same sign as w) makes
//! both larger, by `η` in |s| and `2bη + η²/HᵀPH` in ΔV (Prop. 2.3.1). A *given* slow sine is not
//! that adversary: ξ keeps its sign for about six samples, `sign(s(k)) = sign(ξ(k−1))`, so the
//! switched term mostly *cancels* part of ξ — small η can then lower all three maxima slightly.

use super::{ExampleReport, Output, Verdict, g4};
use crate::commands::simulate::{design_quantities, design_spec, run_spec_scenario, scenarios};
use crate::spec;
use odsmc::design::Design;
use odsmc_lti::Mat;
use odsmc_sim::plot::{Figure, Panel, Quantity, series, trajectory_figure};
use odsmc_sim::scenario::ScenarioRun;
use odsmc_sim::{Signal, StateLayout, Trajectory};
use std::path::Path;

/// The spec of the example (also usable with `odsmc simulate`).
pub const SPEC: &str = include_str!("../../../../examples/sharav_schapiro_integral.toml");
/// Path of [`SPEC`] in the repository.
pub const SPEC_PATH: &str = "examples/sharav_schapiro_integral.toml";
/// The switching gains compared with the linear law.
pub const ETAS: [f64; 3] = [0.001, 0.01, 0.05];
/// Bound of the worst-case disturbance (the sine's amplitude).
pub const XI_BOUND: f64 = 0.05;

/// Maxima of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Maxima {
    /// η (`None` = the linear law (5.5.6)).
    pub eta: Option<f64>,
    /// max |ΔV(k)|.
    pub max_abs_dv: f64,
    /// max ΔV(k) (signed: the worst increase of V).
    pub max_dv: f64,
    /// max V(k).
    pub max_v: f64,
    /// max |S x(k)|.
    pub max_abs_s: f64,
}

/// Everything the example computes.
#[derive(Debug, Clone)]
pub struct SwitchedResults {
    /// The design of the spec.
    pub design: Design,
    /// HᵀPH = SH in col(x_r, x_p).
    pub hph: f64,
    /// Unit step at t = 1 s with the linear law.
    pub step: ScenarioRun,
    /// The sine runs: linear, then each η.
    pub sine: Vec<(Maxima, Trajectory)>,
    /// The worst-case runs: linear, then each η.
    pub worst: Vec<(Maxima, Trajectory)>,
    /// Largest |s(k+1) − (SH ξ(k) − η sign s(k))| over every sine run (rounding only).
    pub surface_identity_residual: f64,
    /// Prop. 2.3.1 pointwise, per η: (η, min, max) over every state with s ≠ 0 visited by the
    /// sine and worst-case runs of that η of [max_ξ ΔV with the switched term − max_ξ ΔV of the
    /// linear law], |ξ| ≤ [`XI_BOUND`]; theory: 2·bound·η + η²/HᵀPH.
    pub pointwise: Vec<(f64, f64, f64)>,
}

fn r_tr(v: &[(Maxima, Trajectory)], i: usize) -> Trajectory {
    v[i].1.clone()
}

fn maxima(eta: Option<f64>, tr: &Trajectory) -> Maxima {
    let n = tr.dv.len();
    Maxima {
        eta,
        max_abs_dv: tr.dv.iter().fold(0.0, |m, v| m.max(v.abs())),
        max_dv: tr.dv[..n].iter().fold(f64::NEG_INFINITY, |m, &v| m.max(v)),
        max_v: tr.v.iter().fold(f64::NEG_INFINITY, |m, &v| m.max(v)),
        max_abs_s: tr.s.data.iter().fold(0.0, |m, v| m.max(v.abs())),
    }
}

fn sgn(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

fn quad(p: &Mat<f64>, z: &[f64]) -> f64 {
    let n = z.len();
    (0..n).map(|i| z[i] * (0..n).map(|j| p[(i, j)] * z[j]).sum::<f64>()).sum()
}

/// The discrete closed loop of §5.5.1 with the switched term, one sample at a time, for the
/// worst-case computations (the engine's disturbances cannot depend on the state).
struct Loop<'a> {
    design: &'a Design,
    plant: &'a odsmc_lti::StateSpace,
    p: &'a Mat<f64>,
    s: &'a Mat<f64>,
    hph: f64,
    bound: f64,
}

impl Loop<'_> {
    /// u(k), x_c(k+1) and s(k) of the law with gain η from (x_c(k), x_p(k)).
    fn law(&self, eta: f64, xc: &[f64], x: &[f64]) -> (f64, Vec<f64>, f64) {
        let c = &self.design.controller;
        let cp = self.plant.c();
        let z: Vec<f64> = xc.iter().chain(x.iter()).copied().collect();
        let sk: f64 = (0..z.len()).map(|j| self.s[(0, j)] * z[j]).sum();
        let y: Vec<f64> = (0..cp.nrows()).map(|i| (0..x.len()).map(|j| cp[(i, j)] * x[j]).sum()).collect();
        let (mut xn, mut u, mut scratch) = (xc.to_vec(), vec![0.0; 1], vec![0.0; xc.len()]);
        c.step(&mut xn, &y, &[0.0], &mut u, &mut scratch);
        (u[0] - eta / self.hph * sgn(sk), xn, sk)
    }

    /// The admissible ξ(k) = ±bound that maximises V(k+1) (V(k+1) is a convex quadratic in ξ,
    /// so its maximum over the interval is at an end point), with x_p(k+1) and V(k+1).
    fn worst_next(&self, u: f64, xcn: &[f64], x: &[f64]) -> (f64, Vec<f64>, f64) {
        let (g, h) = (self.plant.a(), self.plant.b());
        let n = x.len();
        let next = |xi: f64| -> Vec<f64> {
            (0..n).map(|i| (0..n).map(|j| g[(i, j)] * x[j]).sum::<f64>() + h[(i, 0)] * (u + xi)).collect()
        };
        let v = |xp: &[f64]| quad(self.p, &xcn.iter().chain(xp.iter()).copied().collect::<Vec<_>>());
        let (xp, xm) = (next(self.bound), next(-self.bound));
        let (vp, vm) = (v(&xp), v(&xm));
        if vp >= vm { (self.bound, xp, vp) } else { (-self.bound, xm, vm) }
    }

    /// max over |ξ| ≤ bound of ΔV(k) from the state (x_c, x_p) under the law with gain η.
    fn worst_dv(&self, eta: f64, xc: &[f64], x: &[f64]) -> f64 {
        let (u, xcn, _) = self.law(eta, xc, x);
        let v0 = quad(self.p, &xc.iter().chain(x.iter()).copied().collect::<Vec<_>>());
        self.worst_next(u, &xcn, x).2 - v0
    }

    /// Simulates the loop against the worst-case ξ for `duration` seconds.
    fn worst_case_run(&self, eta: f64, duration: f64) -> Trajectory {
        let c = &self.design.controller;
        let cp = self.plant.c();
        let (n, q) = (self.plant.nstates(), c.order());
        let ts = c.ts;
        let steps = (duration / ts * (1.0 + 1e-12)).floor() as usize;
        let mut tr = Trajectory {
            ts,
            law: if eta > 0.0 {
                format!("(5.5.6) + switched term (5.5.7), η = {eta}")
            } else {
                "(5.5.6) linear min-max".into()
            },
            lyapunov_state: Some(StateLayout::ControllerPlant),
            surface_state: Some(StateLayout::ControllerPlant),
            ..Default::default()
        };
        let sig = |w: usize, name: &str| Signal {
            width: w,
            data: Vec::new(),
            names: (1..=w).map(|i| format!("{name}{i}")).collect(),
        };
        (tr.r, tr.y, tr.u, tr.x, tr.s, tr.xc, tr.xi) =
            (sig(1, "r"), sig(1, "y"), sig(1, "u"), sig(n, "x"), sig(1, "s"), sig(q, "xc"), sig(1, "xi"));
        let (mut x, mut xc) = (vec![0.0; n], vec![0.0; q]);
        for k in 0..=steps {
            let (u, xcn, sk) = self.law(eta, &xc, &x);
            tr.t.push(k as f64 * ts);
            tr.r.data.push(0.0);
            tr.y.data.extend((0..cp.nrows()).map(|i| (0..n).map(|j| cp[(i, j)] * x[j]).sum::<f64>()));
            tr.x.data.extend_from_slice(&x);
            tr.xc.data.extend_from_slice(&xc);
            tr.s.data.push(sk);
            tr.v.push(quad(self.p, &xc.iter().chain(x.iter()).copied().collect::<Vec<_>>()));
            let (xi, xn, vn) = self.worst_next(u, &xcn, &x);
            tr.u.data.push(u);
            tr.xi.data.push(xi);
            tr.dv.push(vn - tr.v[k]);
            (x, xc) = (xn, xcn);
        }
        tr
    }
}

/// Pointwise check of Prop. 2.3.1 along a trajectory: at every recorded state with s ≠ 0, the
/// worst-case ΔV of the law with gain η minus that of the linear law (min and max over the
/// states).
fn pointwise_margin(lp: &Loop<'_>, eta: f64, tr: &Trajectory) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..tr.len() {
        if tr.s.at(k, 0) == 0.0 {
            continue;
        }
        let d = lp.worst_dv(eta, tr.xc.row(k), tr.x.row(k)) - lp.worst_dv(0.0, tr.xc.row(k), tr.x.row(k));
        lo = lo.min(d);
        hi = hi.max(d);
    }
    (lo, hi)
}

/// Runs the design and the simulations (no files).
///
/// # Errors
/// Spec, design or simulation failures.
pub fn compute() -> anyhow::Result<SwitchedResults> {
    let l = spec::parse(SPEC, SPEC_PATH)?;
    let d = design_spec(&l)?;
    let q = design_quantities(&l.plant, &d)?;
    let scs = scenarios(&l)?;
    let find = |n: &str| {
        scs.iter().find(|s| s.name == n).ok_or_else(|| anyhow::anyhow!("{SPEC_PATH}: scenario `{n}` missing"))
    };
    let step = run_spec_scenario(&l, &d, &q, find("step")?)?;
    let (p, _) = q.lyapunov.clone().ok_or_else(|| anyhow::anyhow!("the design has no robustness certificate P"))?;
    let (s, _) = q.surface.clone().ok_or_else(|| anyhow::anyhow!("no surface"))?;
    let hph = q.hph.as_ref().map(|m| m[(0, 0)]).ok_or_else(|| anyhow::anyhow!("no HᵀPH"))?;
    let mut sine = Vec::new();
    let mut resid: f64 = 0.0;
    for eta in std::iter::once(None).chain(ETAS.iter().copied().map(Some)) {
        let name = eta.map_or_else(|| "sine-linear".to_string(), |e| format!("sine-eta-{e}"));
        let run = run_spec_scenario(&l, &d, &q, find(&name)?)?;
        let tr = run.trajectory;
        // s(k+1) = SH ξ(k) − η sign(s(k)) exactly for the exact min-max law (Prop. 2.3.2).
        for k in 0..tr.len() - 1 {
            let want = hph * tr.xi.at(k, 0) - eta.unwrap_or(0.0) * sgn(tr.s.at(k, 0));
            resid = resid.max((tr.s.at(k + 1, 0) - want).abs());
        }
        sine.push((maxima(eta, &tr), tr));
    }
    let duration = find("sine-linear")?.duration;
    let lp = Loop { design: &d, plant: &l.plant, p: &p, s: &s, hph, bound: XI_BOUND };
    let worst: Vec<(Maxima, Trajectory)> = std::iter::once(0.0)
        .chain(ETAS)
        .map(|eta| {
            let tr = lp.worst_case_run(eta, duration);
            (maxima((eta > 0.0).then_some(eta), &tr), tr)
        })
        .collect();
    let mut pointwise = Vec::new();
    for (i, eta) in ETAS.iter().enumerate() {
        let (a, b) = pointwise_margin(&lp, *eta, &r_tr(&sine, i + 1));
        let (c2, d2) = pointwise_margin(&lp, *eta, &r_tr(&worst, i + 1));
        pointwise.push((*eta, a.min(c2), b.max(d2)));
    }
    Ok(SwitchedResults { design: d, hph, step, sine, worst, surface_identity_residual: resid, pointwise })
}

fn label(m: &Maxima) -> String {
    m.eta.map_or_else(|| "linear (5.5.6)".into(), |e| format!("η = {e}"))
}

fn figure(title: &str, runs: &[(Maxima, Trajectory)]) -> Figure {
    let panel = |t: &str, y: &str, q: Quantity| Panel {
        title: t.into(),
        x_label: "t [s]".into(),
        y_label: y.into(),
        series: runs.iter().map(|(m, tr)| series(tr, q, &label(m))).collect(),
        y_range: None,
    };
    let mut f = Figure::new(
        title,
        vec![
            panel("|ΔV(k)| (Fig 5.5.2)", "|ΔV|", Quantity::AbsDv),
            panel("V(k) = xᵀPx, x = col(x_r, x_p) (Fig 5.5.3)", "V", Quantity::V),
            panel("S x(k) (Fig 5.5.4)", "S x", Quantity::Surface(0)),
            panel("input u(k)", "u", Quantity::Input(0)),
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
    out.plot(
        "sine.png",
        &figure("§5.5.1 ξ(k) = 0.05 sin(5τk), r = 0: linear law (5.5.6) vs switched law (5.5.7)", &r.sine),
    )?;
    out.plot(
        "worst_case.png",
        &figure("§5.5.1 worst-case ξ(k) = ±0.05 (maximises V(k+1) each sample): linear law vs switched law", &r.worst),
    )?;
    out.plot(
        "step.png",
        &trajectory_figure(&r.step.trajectory, "§5.5.1 unit step of r at t = 1 s, linear law (5.5.6)"),
    )?;
    out.csv("step.csv", &r.step.trajectory)?;
    for (m, tr) in r.sine.iter() {
        out.csv(&format!("sine_{}.csv", m.eta.map_or_else(|| "linear".into(), |e| format!("eta_{e}"))), tr)?;
    }
    for (m, tr) in r.worst.iter() {
        out.csv(&format!("worst_{}.csv", m.eta.map_or_else(|| "linear".into(), |e| format!("eta_{e}"))), tr)?;
    }
    let mut rep = ExampleReport::new(
        "switched-law",
        "linear min-max law (5.5.6) against the switched law (5.5.7) for several η",
        "§5.5.1",
    );
    let c = &r.design.controller;
    rep.setup.push(format!(
        "Design: `odsmc design {SPEC_PATH}` — static ODSMC with integral action, K = −5: u = [{:.4} {:.4}] \
         col(x_r, y_p) + {:.4} r (printed (5.5.6): [1.2937 −0.3960], 0.1294; errata 9: the ordering is col(x_r, y_p)).",
        c.c[(0, 0)],
        c.d_y[(0, 0)],
        c.d_r[(0, 0)]
    ));
    rep.setup.push(format!(
        "V = xᵀPx and S = HᵀP with P of the robustness LMI in col(x_r, x_p) (HᵀPH = {:.4}; printed P (5.5.5) gives \
         3.2787); (5.5.7) uses (HᵀPH)⁻¹ in the same coordinates (errata 8) and the true state x.",
        r.hph
    ));
    if let Some(rb) = &r.design.robustness {
        rep.figure("μ, ρ₁ = 1/√μ", format!("{}, {}  (thesis 3.2793, 0.5522)", g4(rb.mu), g4(rb.rho1)));
    }
    if let Some(st) = &r.step.step {
        rep.figure(
            "unit step: overshoot, rise time, steady-state error",
            format!("{:.2} %, {} s, {}", st.overshoot_percent, super::g4o(st.rise_time), g4(st.steady_state_error)),
        );
    }
    rep.figure("max |s(k+1) − (SH ξ(k) − η sign s(k))| (Prop. 2.3.2, rounding only)", g4(r.surface_identity_residual));
    for (m, _) in &r.sine {
        rep.figure(
            format!("sine, {}: max |ΔV|, max V, max |Sx|", label(m)),
            format!("{}, {}, {}", g4(m.max_abs_dv), g4(m.max_v), g4(m.max_abs_s)),
        );
    }
    for (m, _) in &r.worst {
        rep.figure(
            format!("worst-case ξ, {}: max ΔV, max V, max |Sx|", label(m)),
            format!("{}, {}, {}", g4(m.max_dv), g4(m.max_v), g4(m.max_abs_s)),
        );
    }
    let lin = r.sine[0].0;
    let sw: Vec<Maxima> = r.sine[1..].iter().map(|(m, _)| *m).collect();
    let beats = |f: fn(&Maxima) -> f64| sw.iter().filter(|m| f(m) < f(&lin)).map(label).collect::<Vec<_>>();
    let b_dv = beats(|m| m.max_abs_dv);
    let b_v = beats(|m| m.max_v);
    let b_s = beats(|m| m.max_abs_s);
    let verdict = |b: &Vec<String>| if b.is_empty() { Verdict::Agrees } else { Verdict::Disagrees };
    let list = |b: &Vec<String>| {
        if b.is_empty() { "no η does better".to_string() } else { format!("smaller with {}", b.join(", ")) }
    };
    rep.claim(
        "Fig 5.5.2: the linear law (5.5.6) comfortably out-performs (5.5.7) on |ΔV| (sine)",
        format!("linear max |ΔV| {}; {}", g4(lin.max_abs_dv), list(&b_dv)),
        verdict(&b_dv),
    );
    rep.claim(
        "Fig 5.5.3: no advantage in V from the switched term (sine)",
        format!("linear max V {}; {}", g4(lin.max_v), list(&b_v)),
        verdict(&b_v),
    );
    rep.claim(
        "Fig 5.5.4: the linear law gives the smaller boundary layer around Sx = 0 (sine)",
        format!("linear max |Sx| {}; {}", g4(lin.max_abs_s), list(&b_s)),
        verdict(&b_s),
    );
    let wl = r.worst[0].0;
    let theory = |e: f64| 2.0 * XI_BOUND * e + e * e / r.hph;
    // The margin is a difference of two V(k+1) of size ~1e-2 computed in f64: agreement with the
    // formula to 1e-12 absolute is rounding only.
    let pointwise_ok =
        r.pointwise.iter().all(|(e, lo, hi)| (lo - theory(*e)).abs() < 1e-12 && (hi - theory(*e)).abs() < 1e-12);
    rep.claim(
        "Prop. 2.3.1: from any state the linear law minimises the worst-case ΔV over the balanced set |ξ| ≤ b",
        format!(
            "at every state (s ≠ 0) visited by the runs, worst-case ΔV with the switched term exceeds the linear law's by {}",
            r.pointwise
                .iter()
                .map(|(e, lo, hi)| format!("{}…{} for η = {e} (theory 2bη + η²/HᵀPH = {})", g4(*lo), g4(*hi), g4(theory(*e))))
                .collect::<Vec<_>>()
                .join("; ")
        ),
        if pointwise_ok { Verdict::Agrees } else { Verdict::Disagrees },
    );
    let s_ok = r.worst[1..].iter().all(|(m, _)| (m.max_abs_s - wl.max_abs_s - m.eta.unwrap_or(0.0)).abs() < 1e-9);
    rep.claim(
        "Prop. 2.3.2: the linear law minimises the worst-case |Sx|",
        format!(
            "worst-case ξ: linear max |Sx| = SH·b = {}; {}",
            g4(wl.max_abs_s),
            r.worst[1..]
                .iter()
                .map(|(m, _)| format!("η = {}: +{}", m.eta.unwrap_or(0.0), g4(m.max_abs_s - wl.max_abs_s)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        if s_ok { Verdict::Agrees } else { Verdict::Disagrees },
    );
    rep.notes.push(
        "Measured honestly: for the thesis's slow sine (ωτ = 0.5 rad per sample) small η lowers max |ΔV|, max V and \
         max |Sx| slightly, and η = 0.05 lowers max V while raising |ΔV| and |Sx|. This does not contradict the theory: \
         the min-max property (Prop. 2.3.1) is a statement about the worst admissible ξ at each state, not about a \
         given signal. The sine keeps its sign for about six samples, so sign(Sx(k)) = sign(ξ(k−1)) ≈ sign(ξ(k)) and \
         the switched term subtracts from ξ most of the time (s(k+1) = SH ξ(k) − η sign(s(k)), checked above to \
         rounding). Against the worst-case ξ — the same bound 0.05, with the sign that hurts — the linear law wins: \
         from every visited state its worst-case ΔV is smaller by exactly 2·0.05·η + η²/HᵀPH, and its worst-case |Sx| \
         by η, as the proofs predict. (The maximum ΔV over a worst-case run is the same for small η because it occurs \
         at k = 0, where S x = 0 and the switched term is off; max V along a trajectory is not what the propositions \
         bound, and the one-step adversary used here is not the worst case for it.)"
            .into(),
    );
    rep.files = out.files;
    Ok(rep)
}
