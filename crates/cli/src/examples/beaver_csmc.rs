//! §2.2.3 and §2.3: the continuous unit-vector sliding mode controller (2.2.25)–(2.2.27) on the
//! lateral DH-Beaver model (2.2.30), Φ = −8I, ρ = 0.1, x(0) = (0, 0, 0, 0.1):
//!
//! * "continuous" operation (sampled at 1 ms, Figs 2.2.1–2.2.4) with the discontinuous unit
//!   vector and with the smoothing δ = 1e-4 of (2.2.38);
//! * sample-and-hold at τ = 0.1, 0.25 and 0.3 s (Figs 2.3.3–2.3.6): zig-zag, larger zig-zag,
//!   instability.
//!
//! **Surface.** S = [K I] T from the regular form of §2.2.1 with σ(A11 − A12K) = {−1, −2}
//! ([`regular_form_surface`]): errata — the printed A does not give the printed A11, so the
//! printed S of (2.2.35) only places the sliding poles near {−1, −2} (reported).
//!
//! **Why the sampling period matters.** With u held over τ, the linear part gives
//! s(k+1) ≈ (I + τΦ) s(k) − τρ P₂s/‖P₂s‖: the factor 1 − 8τ is 0.2 at 0.1 s (a damped zig-zag of
//! size ≈ ρτ), −1 at 0.25 s (marginal: a sustained large zig-zag) and −1.4 at 0.3 s (unstable).
//! Exactly, the linear part of the sampled loop is e^{Aτ} − Γ (SB)⁻¹(SA − ΦS) (ZOH matrices
//! e^{Aτ}, Γ); its spectral radius (0.905, 0.929, 1.305) is reported: at 0.25 s the zig-zag is
//! sustained by the switched term, at 0.3 s the linear part itself is unstable.

use super::{ExampleReport, Output, Verdict, g4};
use odsmc_lti::linalg::{eigenvalues, inverse, spectral_radius};
use odsmc_lti::{Mat, c64};
use odsmc_sim::law::{StateLayout, UnitVectorSmc, regular_form_surface};
use odsmc_sim::models::dh_beaver;
use odsmc_sim::plot::{Figure, Panel, Quantity, Series, SeriesStyle, series};
use odsmc_sim::{Integrator, Plant, SimOptions, Trajectory, simulate};
use std::path::Path;

/// Sample time standing in for continuous operation (s).
pub const FAST: f64 = 0.001;
/// The sample-and-hold periods of §2.3 (s).
pub const SAMPLED: [f64; 3] = [0.1, 0.25, 0.3];

/// Figures of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunFigures {
    /// Sample period τ (s).
    pub ts: f64,
    /// Smoothing δ of (2.2.38).
    pub delta: f64,
    /// First time ‖s‖∞ ≤ 1e-3 (s), `None` if never.
    pub reach_time: Option<f64>,
    /// max ‖s‖∞ over the tail of the run (t ≥ half the duration).
    pub tail_max_abs_s: f64,
    /// max |u(k) − u(k−1)| over the tail (how hard the input switches).
    pub tail_max_du: f64,
    /// Fraction of tail samples at which s₁ changes sign (1 = a zig-zag across S every sample).
    pub tail_crossing_fraction: f64,
    /// max ‖x‖₂.
    pub max_state_norm: f64,
    /// ‖x‖₂ at the end.
    pub final_state_norm: f64,
    /// Measured growth of ‖x‖ per sample: exp of the least-squares slope of ln ‖x(k)‖ over the
    /// second half of the run.
    pub growth_per_sample: f64,
    /// Spectral radius of the linear part of the sampled loop, e^{Aτ} − Γ(SB)⁻¹(SA − ΦS) (the
    /// unit-vector term is bounded, so it decides the growth of large states).
    pub linear_spectral_radius: f64,
}

/// Everything the example computes.
#[derive(Debug, Clone)]
pub struct BeaverResults {
    /// Our surface S (2×4).
    pub s: Mat<f64>,
    /// Sliding poles of our S (eigenvalues of the projected dynamics, zeros removed).
    pub sliding_poles: Vec<c64>,
    /// Sliding poles the printed S of (2.2.35) gives with the printed A.
    pub printed_sliding_poles: Vec<c64>,
    /// Continuous operation without and with δ: (figures, trajectory).
    pub continuous: Vec<(RunFigures, Trajectory)>,
    /// Sample-and-hold at 0.1, 0.25, 0.3 s.
    pub sampled: Vec<(RunFigures, Trajectory)>,
}

fn sliding_poles(a: &Mat<f64>, b: &Mat<f64>, s: &Mat<f64>) -> anyhow::Result<Vec<c64>> {
    // Dynamics on S x = 0: (I − B(SB)⁻¹S) A has the sliding poles plus m zeros (Prop. 2.2.1).
    let sb = s * b;
    let proj =
        Mat::<f64>::identity(a.nrows(), a.nrows()) - b * inverse("SB", sb.as_ref(), "§2.2.1 needs SB invertible")? * s;
    let ev = eigenvalues((&proj * a).as_ref())?;
    let mut v: Vec<c64> = ev.into_iter().filter(|z| z.norm() > 1e-6).collect();
    v.sort_by(|x, y| y.re.total_cmp(&x.re));
    Ok(v)
}

fn run_one(s: &Mat<f64>, ts: f64, delta: f64, duration: f64) -> anyhow::Result<Trajectory> {
    let sys = dh_beaver::continuous();
    let ex = dh_beaver::csmc_example();
    let law = UnitVectorSmc::new(sys.a(), sys.b(), s.as_ref(), ex.phi.as_ref(), ex.rho, delta)?;
    let opts = SimOptions {
        sample_time: ts,
        duration,
        // RK4 steps of at most 5 ms: the fastest open-loop mode (≈ −3 s⁻¹) is resolved to ~1e-9.
        integrator: Integrator::Rk4 { substeps: ((ts / 0.005).ceil() as usize).max(1) },
        dense_points: if ts >= 0.05 { 10 } else { 0 },
        initial_state: Some(ex.x0.clone()),
        surface: Some((s.clone(), StateLayout::Plant)),
        ..Default::default()
    };
    Ok(simulate(Plant::ContinuousLti(sys), Box::new(law), opts)?)
}

/// Spectral radius of the sampled linear part e^{Aτ} − Γ (SB)⁻¹(SA − ΦS) of (2.2.26) under ZOH.
fn linear_part_radius(s: &Mat<f64>, ts: f64) -> anyhow::Result<f64> {
    let sys = dh_beaver::continuous();
    let phi = dh_beaver::csmc_example().phi;
    let d = sys.c2d(ts)?;
    let sb = s * sys.b();
    let k = inverse("SB", sb.as_ref(), "(2.2.26)")? * (s * sys.a() - &phi * s);
    Ok(spectral_radius((d.a() - d.b() * &k).as_ref())?)
}

fn figures(tr: &Trajectory, delta: f64, s: &Mat<f64>) -> anyhow::Result<RunFigures> {
    let n = tr.len();
    let k0 = n / 2;
    let smax = |k: usize| tr.s.row(k).iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    let norm = |k: usize| tr.x.row(k).iter().map(|v| v * v).sum::<f64>().sqrt();
    let reach_time = (0..n).find(|&k| smax(k) <= 1e-3).map(|k| tr.t[k]);
    let tail_max_abs_s = (k0..n).map(smax).fold(0.0, f64::max);
    let tail_max_du = (k0.max(1)..n)
        .flat_map(|k| (0..tr.u.width).map(move |i| (k, i)))
        .map(|(k, i)| (tr.u.at(k, i) - tr.u.at(k - 1, i)).abs())
        .fold(0.0, f64::max);
    let crossings = (k0.max(1)..n).filter(|&k| tr.s.at(k, 0) * tr.s.at(k - 1, 0) < 0.0).count();
    let tail_crossing_fraction = crossings as f64 / (n - k0.max(1)).max(1) as f64;
    // Least-squares slope of log ‖x(k)‖ over the second half: the growth factor per sample.
    let pts: Vec<(f64, f64)> = (k0..n).filter(|&k| norm(k) > 0.0).map(|k| (k as f64, norm(k).ln())).collect();
    let growth_per_sample = if pts.len() >= 2 {
        let m = pts.len() as f64;
        let (sx, sy) = pts.iter().fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
        let (mx, my) = (sx / m, sy / m);
        let (sxy, sxx) =
            pts.iter().fold((0.0, 0.0), |(a, b), (x, y)| (a + (x - mx) * (y - my), b + (x - mx) * (x - mx)));
        (sxy / sxx).exp()
    } else {
        f64::NAN
    };
    Ok(RunFigures {
        ts: tr.ts,
        delta,
        reach_time,
        tail_max_abs_s,
        tail_max_du,
        tail_crossing_fraction,
        max_state_norm: (0..n).map(norm).fold(0.0, f64::max),
        final_state_norm: if n > 0 { norm(n - 1) } else { f64::NAN },
        growth_per_sample,
        linear_spectral_radius: linear_part_radius(s, tr.ts)?,
    })
}

/// Runs the designs and simulations (no files).
///
/// # Errors
/// Law construction or simulation failures.
pub fn compute() -> anyhow::Result<BeaverResults> {
    let sys = dh_beaver::continuous();
    let ex = dh_beaver::csmc_example();
    let (a, b) = (sys.a().to_owned(), sys.b().to_owned());
    let (s, _t) = regular_form_surface(a.as_ref(), b.as_ref(), &ex.sliding_poles)?;
    let sliding = sliding_poles(&a, &b, &s)?;
    let printed = sliding_poles(&a, &b, &ex.s)?;
    let mut continuous = Vec::new();
    for delta in [0.0, ex.delta] {
        let tr = run_one(&s, FAST, delta, 10.0)?;
        continuous.push((figures(&tr, delta, &s)?, tr));
    }
    let mut sampled = Vec::new();
    for ts in SAMPLED {
        let tr = run_one(&s, ts, 0.0, 20.0)?;
        sampled.push((figures(&tr, 0.0, &s)?, tr));
    }
    Ok(BeaverResults { s, sliding_poles: sliding, printed_sliding_poles: printed, continuous, sampled })
}

const STATES: [&str; 4] = ["β sideslip", "r yaw rate", "p roll rate", "φ roll angle"];

fn states_panel(tr: &Trajectory, title: &str) -> Panel {
    Panel {
        title: title.into(),
        x_label: "t [s]".into(),
        y_label: "x  [rad, rad/s]".into(),
        series: (0..4).map(|i| series(tr, Quantity::State(i), STATES[i])).collect(),
        y_range: None,
    }
}

fn s_panel(tr: &Trajectory, title: &str) -> Panel {
    Panel {
        title: title.into(),
        x_label: "t [s]".into(),
        y_label: "s = S x  [rad/s]".into(),
        series: vec![series(tr, Quantity::Surface(0), "s1"), series(tr, Quantity::Surface(1), "s2")],
        y_range: None,
    }
}

fn log_norm_panel(runs: &[(RunFigures, Trajectory)]) -> Panel {
    Panel {
        title: "log₁₀ ‖x(kτ)‖ for the three sampling periods".into(),
        x_label: "t [s]".into(),
        y_label: "log₁₀ ‖x‖".into(),
        series: runs
            .iter()
            .map(|(f, tr)| Series {
                label: format!("τ = {} s", f.ts),
                x: tr.t.clone(),
                y: (0..tr.len()).map(|k| tr.x.row(k).iter().map(|v| v * v).sum::<f64>().sqrt().log10()).collect(),
                style: SeriesStyle::Line,
            })
            .collect(),
        y_range: None,
    }
}

fn u_panel(tr: &Trajectory, title: &str) -> Panel {
    Panel {
        title: title.into(),
        x_label: "t [s]".into(),
        y_label: "u  [rad]".into(),
        series: vec![series(tr, Quantity::Input(0), "δa aileron"), series(tr, Quantity::Input(1), "δr rudder")],
        y_range: None,
    }
}

fn fmt_poles(v: &[c64]) -> String {
    v.iter()
        .map(|z| if z.im.abs() < 1e-12 { format!("{:.4}", z.re) } else { format!("{:.4}{:+.4}i", z.re, z.im) })
        .collect::<Vec<_>>()
        .join(", ")
}

/// Runs the example into `dir`.
///
/// # Errors
/// Simulation, plotting or I/O failures.
pub fn run(dir: &Path) -> anyhow::Result<ExampleReport> {
    let r = compute()?;
    let mut out = Output::new(dir)?;
    let (hard, smooth) = (&r.continuous[0], &r.continuous[1]);
    let mut fig = Figure::new(
        "§2.2.3 DH-Beaver, continuous unit-vector SMC (τ = 1 ms), Φ = −8I, ρ = 0.1",
        vec![
            states_panel(&hard.1, "Fig 2.2.1: states x(t)"),
            s_panel(&hard.1, "Fig 2.2.2: switching function s(t), δ = 0"),
            u_panel(&hard.1, "Fig 2.2.3: input u(t) without smoothing (δ = 0)"),
            u_panel(&smooth.1, "Fig 2.2.4: input u(t) with smoothing δ = 1e-4 (2.2.38)"),
        ],
    );
    fig.columns = 2;
    fig.width = 1400;
    out.plot("continuous.png", &fig)?;
    let (t01, t025, t03) = (&r.sampled[0], &r.sampled[1], &r.sampled[2]);
    let mut fig = Figure::new(
        "§2.3 DH-Beaver, the same law with sample-and-hold (states with intersample output)",
        vec![
            states_panel(&t01.1, "Fig 2.3.3: states, τ = 0.1 s"),
            s_panel(&t01.1, "Fig 2.3.4: s(k), τ = 0.1 s (zig-zag)"),
            states_panel(&t025.1, "Fig 2.3.5: states, τ = 0.25 s"),
            s_panel(&t025.1, "s(k), τ = 0.25 s (larger zig-zag)"),
            states_panel(&t03.1, "Fig 2.3.6: states, τ = 0.3 s (unstable)"),
            log_norm_panel(&r.sampled),
        ],
    );
    fig.columns = 2;
    fig.width = 1400;
    out.plot("sampled.png", &fig)?;
    out.csv("continuous_delta0.csv", &hard.1)?;
    out.csv("continuous_delta1e-4.csv", &smooth.1)?;
    for (f, tr) in &r.sampled {
        out.csv(&format!("sampled_{}s.csv", f.ts), tr)?;
    }
    let mut rep = ExampleReport::new(
        "beaver-csmc",
        "continuous SMC on the DH-Beaver: smoothing δ, and sample-and-hold at 0.1 / 0.25 / 0.3 s",
        "§2.2.3, §2.3",
    );
    rep.setup.push(
        "Plant: lateral DH-Beaver (2.2.30), states (β, r, p, φ), inputs (δa, δr), continuous, driven through a \
         zero-order hold and integrated by RK4 (steps ≤ 5 ms). Law: unit-vector SMC (2.2.25)–(2.2.27) with Φ = −8I, \
         P₂ = 0.0625 I from (2.2.21), ρ = 0.1, x(0) = (0, 0, 0, 0.1); it uses the full state."
            .into(),
    );
    rep.setup.push(format!(
        "Surface: S = [K I]T from our regular form (§2.2.1) with sliding poles {} (errata: the printed A does not \
         reproduce the printed A₁₁; the printed S (2.2.35) gives sliding poles {} with this A).",
        fmt_poles(&r.sliding_poles),
        fmt_poles(&r.printed_sliding_poles)
    ));
    rep.figure("continuous, δ = 0: first ‖s‖∞ ≤ 1e-3", format!("{} s", super::g4o(hard.0.reach_time)));
    rep.figure("continuous, δ = 0: tail max ‖s‖∞ (t ≥ 5 s)", g4(hard.0.tail_max_abs_s));
    rep.figure("continuous, δ = 0: tail max |Δu| per sample", format!("{} rad", g4(hard.0.tail_max_du)));
    rep.figure("continuous, δ = 1e-4: tail max ‖s‖∞", g4(smooth.0.tail_max_abs_s));
    rep.figure("continuous, δ = 1e-4: tail max |Δu| per sample", format!("{} rad", g4(smooth.0.tail_max_du)));
    for (f, _) in &r.sampled {
        rep.figure(
            format!("τ = {} s: tail max ‖s‖∞ (t ≥ 10 s), sign changes of s₁", f.ts),
            format!("{}, {:.0} % of samples", g4(f.tail_max_abs_s), 100.0 * f.tail_crossing_fraction),
        );
        rep.figure(
            format!("τ = {} s: max ‖x‖, final ‖x‖ (20 s)", f.ts),
            format!("{}, {}", g4(f.max_state_norm), g4(f.final_state_norm)),
        );
    }
    for (f, _) in &r.sampled {
        rep.figure(
            format!("τ = {} s: spectral radius of the sampled linear part (2.2.26)", f.ts),
            g4(f.linear_spectral_radius),
        );
    }
    rep.figure("τ = 0.3 s: measured growth of ‖x‖ per sample (fit over t ≥ 10 s)", g4(t03.0.growth_per_sample));
    rep.claim(
        "δ = 1e-4 smooths the control action (Figs 2.2.3/2.2.4)",
        format!(
            "tail |Δu| per sample {} rad (δ = 0) → {} rad (δ = 1e-4); s → {}",
            g4(hard.0.tail_max_du),
            g4(smooth.0.tail_max_du),
            g4(smooth.0.tail_max_abs_s)
        ),
        if smooth.0.tail_max_du < 1e-3 * hard.0.tail_max_du { Verdict::Agrees } else { Verdict::Disagrees },
    );
    rep.claim(
        "τ = 0.1 s: the states zig-zag about the surface (Figs 2.3.3/2.3.4)",
        format!(
            "s₁ changes sign at {:.0} % of the tail samples, band {}; states regulated (final ‖x‖ {})",
            100.0 * t01.0.tail_crossing_fraction,
            g4(t01.0.tail_max_abs_s),
            g4(t01.0.final_state_norm)
        ),
        if t01.0.tail_crossing_fraction > 0.8 && t01.0.final_state_norm < 0.02 {
            Verdict::Agrees
        } else {
            Verdict::Disagrees
        },
    );
    rep.claim(
        "τ = 0.25 s: excessive zig-zagging (Fig 2.3.5)",
        format!(
            "tail band {} = {:.0} × that of τ = 0.1 s, bounded (max ‖x‖ {})",
            g4(t025.0.tail_max_abs_s),
            t025.0.tail_max_abs_s / t01.0.tail_max_abs_s,
            g4(t025.0.max_state_norm)
        ),
        if t025.0.tail_max_abs_s > 10.0 * t01.0.tail_max_abs_s && t025.0.max_state_norm < 10.0 {
            Verdict::Agrees
        } else {
            Verdict::Disagrees
        },
    );
    rep.claim(
        "τ = 0.3 s: instability (Fig 2.3.6)",
        format!(
            "‖x‖ grows from 0.1 to {} in 20 s ({} per sample; linear part {})",
            g4(t03.0.final_state_norm),
            g4(t03.0.growth_per_sample),
            g4(t03.0.linear_spectral_radius)
        ),
        if t03.0.final_state_norm > 100.0 { Verdict::Agrees } else { Verdict::Disagrees },
    );
    rep.notes.push(
        format!(
            "To first order, holding u for τ gives s(k+1) ≈ (I + τΦ)s(k) − τρP₂s/‖P₂s‖: with Φ = −8I the factor 1 − 8τ is \
             0.2, −1 and −1.4 for τ = 0.1, 0.25 and 0.3 s. Exactly, the linear part of the sampled loop, \
             e^{{Aτ}} − Γ(SB)⁻¹(SA − ΦS), has spectral radius {}, {} and {}: at 0.25 s it is still (barely) stable and \
             the large sustained zig-zag is driven by the switched term, whose size ρ never shrinks; at 0.3 s the linear \
             part is unstable and the bounded switched term cannot stop the growth (measured {} per sample). Continuous \
             SMC relies on switching at an infinite rate; this is what motivates the discrete-time designs of Chapters 3–6.",
            g4(t01.0.linear_spectral_radius),
            g4(t025.0.linear_spectral_radius),
            g4(t03.0.linear_spectral_radius),
            g4(t03.0.growth_per_sample)
        ),
    );
    rep.files = out.files;
    Ok(rep)
}
