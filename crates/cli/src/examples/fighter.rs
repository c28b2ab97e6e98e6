//! `odsmc example fighter`: the flight case study of thesis Ch. 7 on the F-16 longitudinal model,
//! **the public stand-in for the HIRM**. The work is done by [`crate::fly::case_study`]; this
//! module registers it with the example runner.

pub use crate::fly::case_study::{FighterReport, FighterResults, STAND_IN, compute, run_fighter};
use crate::fly::case_study::{opt, pole_label};
use std::path::Path;

/// The registry adapter: runs the case study into `dir` and summarises it as an
/// [`super::ExampleReport`].
///
/// # Errors
/// As [`run_fighter`].
pub fn run(dir: &Path) -> anyhow::Result<super::ExampleReport> {
    let rep = run_fighter(dir)?;
    let r = &rep.results;
    let mut out = super::ExampleReport::new(
        "fighter",
        "flight case study on the F-16 (HIRM stand-in): N1–N4 at M0.3 and M0.8, D1/D2, raw vs prefiltered command",
        "Ch. 7 (§7.3–7.4)",
    );
    out.setup.push(STAND_IN.into());
    out.setup.push(format!(
        "Design: §6.3 dynamic tracking ODSMC with the §7.3 method on the F-16's (α, q, θ) model at M0.3, τ = {} s, \
         σ(G11 − ΩTG21) = {}, σ(G̃m) = {}, S_r = {}; the same controller flies both conditions on the nonlinear model, \
         on deviations from trim, throttle at trim. Full tables in metrics.md.",
        r.spec.design.sample_time,
        pole_label(&r.spec.design.omega_poles),
        pole_label(&r.spec.design.sliding_poles),
        r.spec.design.sr
    ));
    for l in &r.stability {
        out.figure(format!("spectral radius, {} at {}", l.poles, l.condition), format!("{:.4}", l.spectral_radius));
    }
    for run in &r.runs {
        out.figure(
            format!("{} ({}, {})", run.manoeuvre.name, run.manoeuvre.condition.label(), run.shaping),
            format!(
                "overshoot {}°, rise {} s, max |δe − trim| {:.2}°, α {:.1}° … {:.1}°, D1 {}, D2 {}",
                run.segments.first().map_or("—".into(), |m| format!("{:.2}", m.overshoot_deg)),
                run.segments.first().map_or("—".into(), |m| opt(m.rise_s, 2)),
                run.max_elevator_dev_deg,
                run.alpha_range_deg.0,
                run.alpha_range_deg.1,
                run.envelope.d1.summary(),
                run.envelope.d2.summary()
            ),
        );
    }
    let all_ok = r.runs.iter().all(|x| x.envelope.acceptable());
    out.claim(
        "§7.4.1: the ODSMC designed at M0.3 flies N1–N4 at M0.3 and M0.8 within the limits D1/D2 (§7.2.1)",
        if all_ok {
            "every run acceptable (excursions, raw command only, recover within 2 s)".to_string()
        } else {
            "some runs violate D1/D2 (see metrics.md)".to_string()
        },
        if all_ok { super::Verdict::Agrees } else { super::Verdict::Partly },
    );
    out.notes.push(
        "The raw command's tailplane kick comes from the feed-forward −H2⁻¹(K1Γ3 + τKr + Sr) of (6.3.18) (errata §7.3); \
         the prefilter removes it."
            .into(),
    );
    out.files = rep.files.clone();
    Ok(out)
}
