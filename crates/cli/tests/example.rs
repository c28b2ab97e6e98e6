//! The printed figures of `odsmc example`: each example's physics through the library API
//! (`compute()`, no files), and one end-to-end `odsmc example --all` into a temporary folder.

use odsmc_cli::examples::{self, beaver_csmc, dc_motor, hirm_minmax, hirm_pitch, pvtol, switched_law};
use odsmc_lti::c64;
use odsmc_lti::linalg::match_distance;
use std::path::PathBuf;
use std::process::Command;

fn real(v: &[f64]) -> Vec<c64> {
    v.iter().map(|&x| c64::new(x, 0.0)).collect()
}

#[test]
fn beaver_zigzag_larger_zigzag_and_instability() {
    let r = beaver_csmc::compute().unwrap();
    // Our surface places the sliding poles {−1, −2} exactly; the printed S only nearly (errata).
    assert!(match_distance(&r.sliding_poles, &real(&[-1.0, -2.0])) < 1e-10, "{:?}", r.sliding_poles);
    assert!(match_distance(&r.printed_sliding_poles, &real(&[-1.0, -2.0])) < 0.1);
    let (hard, smooth) = (&r.continuous[0].0, &r.continuous[1].0);
    // δ = 1e-4 removes the switching: |Δu| per sample drops by > 1e6, s decays to ~0.
    assert!(hard.tail_max_du > 1e-2 && smooth.tail_max_du < 1e-6, "{hard:?} {smooth:?}");
    assert!(smooth.tail_max_abs_s < 1e-8 && hard.tail_max_abs_s < 2e-4);
    assert!(smooth.final_state_norm < 1e-6);
    let (t01, t025, t03) = (&r.sampled[0].0, &r.sampled[1].0, &r.sampled[2].0);
    // τ = 0.1: a band of about ρτ = 0.01 crossed at (almost) every sample; regulated.
    assert!(t01.tail_max_abs_s < 0.02 && t01.tail_max_abs_s > 1e-3 && t01.tail_crossing_fraction > 0.8, "{t01:?}");
    assert!(t01.final_state_norm < 0.02);
    // τ = 0.25: a far larger zig-zag that stays bounded.
    assert!(t025.tail_max_abs_s > 10.0 * t01.tail_max_abs_s && t025.max_state_norm < 10.0, "{t025:?}");
    // τ = 0.3: unstable — the sampled linear part has spectral radius > 1 (it is < 1 at 0.1 and
    // 0.25 s), and the states grow at about that rate (fit over 33 samples: within 10 %).
    assert!(t01.linear_spectral_radius < 1.0 && t025.linear_spectral_radius < 1.0);
    assert!(t03.linear_spectral_radius > 1.2, "{t03:?}");
    assert!(t03.final_state_norm > 1e3, "{t03:?}");
    assert!((t03.growth_per_sample / t03.linear_spectral_radius - 1.0).abs() < 0.1, "{t03:?}");
}

#[test]
fn hirm_minmax_law_attenuates_the_sine_better_than_4_4_2() {
    let r = hirm_minmax::compute().unwrap();
    // (4.4.1): printed gain to 1e-2 (4-decimal canonical data), poles {0, 0.5, 0.9, 0.95, 0.96}.
    let printed = [-1.7073, -3.5647, 2.5010, -0.3255];
    for (j, p) in printed.iter().enumerate() {
        assert!((r.gain_441[(0, j)] - p).abs() < 1e-2, "{:?}", r.gain_441);
    }
    assert!(match_distance(&r.fig_441.poles, &real(&[0.0, 0.5, 0.9, 0.95, 0.96])) < 1e-6);
    // (4.4.2) as printed: the deadbeat pole goes to ≈ 0.40; 0.96 is not kept (errata).
    let p = &r.fig_442.poles;
    assert!(p.iter().any(|z| (z.re - 0.40).abs() < 5e-3 && z.im.abs() < 1e-9), "{p:?}");
    assert!(p.iter().any(|z| (z.re - 0.50).abs() < 5e-3 && z.im.abs() < 1e-9), "{p:?}");
    assert!(p.iter().all(|z| z.norm() < 0.96 && z.norm() > 0.3), "{p:?}");
    // The min-max law attenuates better: smaller maximum and steady-state RMS of V and |ΔV|, by
    // more than 25 % (measured ratios ≈ 1.36 and 1.40).
    let (a, b) = (&r.fig_441, &r.fig_442);
    assert!(b.max_v > 1.25 * a.max_v && b.rms_v_tail > 1.25 * a.rms_v_tail, "{a:?} {b:?}");
    assert!(b.max_abs_dv > 1.25 * a.max_abs_dv && b.mean_abs_dv_tail > 1.25 * a.mean_abs_dv_tail, "{a:?} {b:?}");
    // Nominal response: V decreases monotonically (ΔV = −zᵀQz), the state is regulated.
    let tr = &r.nominal.trajectory;
    assert!(tr.dv.iter().all(|d| *d <= 1e-12 * tr.v[0]));
    assert!(r.nominal.run.final_state_norm < 1e-3 * 0.1);
    // μ of (4.4.1) with N on the physical x_p (errata 6): independent value 18.3231.
    assert!((r.design.robustness.as_ref().unwrap().mu - 18.323).abs() < 0.05);
}

#[test]
fn switched_law_measured_honestly_and_the_min_max_property_holds_for_the_worst_case() {
    let r = switched_law::compute().unwrap();
    // s(k+1) = SH ξ(k) − η sign(s(k)) (Prop. 2.3.2 with the exact min-max law), to rounding.
    assert!(r.surface_identity_residual < 1e-12, "{}", r.surface_identity_residual);
    // HᵀPH = SH ≈ 3.2787 (printed P (5.5.5)).
    assert!((r.hph - 3.2787).abs() < 5e-3, "{}", r.hph);
    // Sine maxima of the linear law (independent run in odsmc-sim: 5.72e-3, 1.57e-2, 0.164).
    let lin = r.sine[0].0;
    assert!((lin.max_abs_dv - 5.72e-3).abs() < 2e-5 && (lin.max_v - 1.57e-2).abs() < 5e-5, "{lin:?}");
    // max |Sx| = SH · max|ξ(k)| exactly for the min-max law.
    let max_xi = (0..=200).map(|k| (0.05 * (0.5 * k as f64).sin()).abs()).fold(0.0, f64::max);
    assert!((lin.max_abs_s - r.hph * max_xi).abs() < 1e-12);
    // The honest result for the thesis's slow sine: η = 0.01 is below the linear law on all three
    // maxima (5.06e-3, 1.38e-2, 0.154), and η = 0.05 lowers V but raises |ΔV| and |Sx|.
    let e01 = r.sine.iter().find(|(m, _)| m.eta == Some(0.01)).unwrap().0;
    assert!(e01.max_abs_dv < lin.max_abs_dv && e01.max_v < lin.max_v && e01.max_abs_s < lin.max_abs_s, "{e01:?}");
    let e05 = r.sine.iter().find(|(m, _)| m.eta == Some(0.05)).unwrap().0;
    assert!(e05.max_v < lin.max_v && e05.max_abs_dv > lin.max_abs_dv && e05.max_abs_s > lin.max_abs_s, "{e05:?}");
    // The worst case (|ξ| ≤ 0.05): from every visited state the switched term raises the
    // worst-case ΔV by exactly 2bη + η²/HᵀPH (Prop. 2.3.1) — rounding only, 1e-12 —
    for (eta, lo, hi) in &r.pointwise {
        let theory = 2.0 * switched_law::XI_BOUND * eta + eta * eta / r.hph;
        assert!((lo - theory).abs() < 1e-12 && (hi - theory).abs() < 1e-12, "η {eta}: {lo} … {hi} vs {theory}");
    }
    // — and the worst-case |Sx| by exactly η (Prop. 2.3.2): SH·b for the linear law.
    let wl = r.worst[0].0;
    assert!((wl.max_abs_s - r.hph * switched_law::XI_BOUND).abs() < 1e-12);
    for (m, _) in &r.worst[1..] {
        assert!((m.max_abs_s - wl.max_abs_s - m.eta.unwrap()).abs() < 1e-9, "{m:?}");
    }
    // The integral action tracks a unit step without steady-state error.
    let st = r.step.step.unwrap();
    assert!(st.steady_state_error.abs() < 1e-9 && st.overshoot_percent < 1.0, "{st:?}");
}

#[test]
fn dc_motor_hold_release_recovery_and_ramp_tracking() {
    let r = dc_motor::compute().unwrap();
    // §5.5.2 poles {0.8018 ± 0.1032i, 0.9545} and 0; the 4-decimal data move them by ~1e-3.
    assert!(r.pole_distance < 2e-3, "{:?}", r.poles);
    for (label, f, _) in &r.hold {
        // Held near 0.5 rad (a stiff hand against the motor torque), integrator wound up.
        assert!((f.theta_at_release - 0.5).abs() < 0.1, "{label}: {f:?}");
        assert!(f.xr_at_release < -1.0, "{label}: {f:?}");
        // After the release the loop brings the shaft back: within 5 % in < 4 s, |θ| < 0.01 rad at 8 s.
        assert!(f.recovery_5pct.is_some_and(|t| t < 4.0), "{label}: {f:?}");
        assert!(f.final_theta.abs() < 0.01, "{label}: {f:?}");
    }
    // Ramp: the identified model and the fitted motor agree to the rounding of the printed model;
    // every plant tracks the held demand (integral action) within 0.01 rad.
    let (id, fit) = (&r.ramp[0].2.trajectory, &r.ramp[1].2.trajectory);
    let diff = (0..id.len()).map(|k| (id.y.at(k, 0) - fit.y.at(k, 0)).abs()).fold(0.0, f64::max);
    assert!(diff < 2e-4, "{diff}");
    for (label, f, _) in r.ramp.iter().chain(r.slow_ramp.iter()) {
        assert!(f.final_error < 0.01, "{label}: {f:?}");
    }
    // Friction makes the linear law's control signal oscillate on the slow ramp (break-away, then a
    // decaying oscillation: 3 visible reversals in 8 s); without friction it does not reverse at all
    // while the ramp rises. The friction model sticks first: it breaks away later.
    let (a, b) = (&r.slow_ramp[0].1, &r.slow_ramp[1].1);
    assert!(a.du_reversals_per_s == 0.0 && b.du_reversals_per_s > 0.2, "{a:?} {b:?}");
    assert!(b.breakaway_time.unwrap() > a.breakaway_time.unwrap() + 0.5, "{a:?} {b:?}");
}

#[test]
fn pvtol_tracks_20_and_30_metres_for_every_epsilon() {
    let r = pvtol::compute().unwrap();
    assert_eq!(r.flights.len(), 3);
    for (f, _) in &r.flights {
        assert!(f.diverged_at.is_none() && f.tracks, "{f:?}");
        assert!(f.final_error.iter().all(|e| *e <= pvtol::TOLERANCE), "{f:?}");
        // θ stays bounded: measured ≈ 0.11 rad for every ε.
        assert!(f.max_abs_theta < 0.2, "{f:?}");
    }
    // The linear model with the same controller tracks to 1e-2 m as well.
    let tr = &r.linear.trajectory;
    let n = tr.len() - 1;
    assert!((tr.y.at(n, 0) - 20.0).abs() < 1e-2 && (tr.y.at(n, 1) - 30.0).abs() < 1e-2);
}

#[test]
fn hirm_pitch_raw_step_kicks_the_tailplane_and_shaping_removes_it() {
    let r = hirm_pitch::compute().unwrap();
    let dr = r.design.controller.d_r[(0, 0)];
    assert!((dr + 14.7186).abs() < 0.01, "{dr}");
    let raw = r.get("L1").unwrap();
    // At the step, x = 0 and x_c = 0: u = D_r r exactly, |D_r| · 5° = 73.6° of tailplane.
    assert!((raw.max_abs_dts_first_step_deg - dr.abs() * 5.0).abs() < 0.05, "{raw:?}");
    assert!(raw.time_outside_d2 > 0.0);
    // The 2 s prefilter gives the thesis's L1 figures: overshoot < 0.2°, rise 2.5 ± 0.5 s, ±4°.
    let sh = r.get("L1-shaped").unwrap();
    assert!(sh.overshoot_deg < 0.2 && sh.rise_time.is_some_and(|t| (t - 2.5).abs() < 0.5), "{sh:?}");
    assert!(sh.max_abs_dts_first_step_deg < 4.0 && sh.time_outside_d2 == 0.0, "{sh:?}");
    // Saturating the raw step at D2 keeps dts within limits (by construction) and still tracks.
    let sat = r.get("L1-saturated").unwrap();
    assert!(sat.dts_range_deg.0 >= -40.0 - 1e-9 && sat.dts_range_deg.1 <= 10.0 + 1e-9, "{sat:?}");
    // Every manoeuvre ends on the demand fed to the controller (integral action). The slowest
    // closed-loop pole 0.98 (time constant 1.24 s) leaves e^{−8/1.24}·13° ≈ 0.02° 8 s after L2's
    // last step: raw demands within 0.05°. Shaped demands still move at the end — the 2 s lag has
    // e^{−8/2}·13° ≈ 0.24° to go in L2 — so θ lags r: within 0.3°.
    for (f, _) in &r.runs {
        let raw = !["-shaped", "-rate-limited"].iter().any(|s| f.name.ends_with(s));
        assert!(f.final_error_deg < if raw { 0.05 } else { 0.3 }, "{f:?}");
    }
    // L3 needs little tailplane.
    assert!(r.get("L3").unwrap().max_abs_dts_deg < 5.0);
}

#[test]
fn example_all_end_to_end_writes_only_into_out() {
    let cwd = std::env::temp_dir().join(format!("odsmc-example-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&cwd);
    std::fs::create_dir_all(&cwd).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_odsmc"))
        .current_dir(&cwd)
        .args(["example", "--all", "--out", "results"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    // Only `results/` was created in the working directory.
    let entries: Vec<String> =
        std::fs::read_dir(&cwd).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(entries, vec!["results".to_string()]);
    let root = cwd.join("results");
    let index = std::fs::read_to_string(root.join("index.md")).unwrap();
    for e in examples::registry() {
        assert!(stdout.contains(&format!("== {} (", e.name)), "{}", e.name);
        let summary = std::fs::read_to_string(root.join(e.name).join("summary.md")).unwrap();
        assert!(summary.contains("## Key figures") && summary.contains("## Thesis claims"), "{}", e.name);
        assert!(index.contains(&format!("[{0}]({0}/summary.md)", e.name)));
        let pngs: Vec<PathBuf> = std::fs::read_dir(root.join(e.name))
            .unwrap()
            .map(|f| f.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "png"))
            .collect();
        assert!(!pngs.is_empty(), "{}", e.name);
        for p in pngs {
            let b = std::fs::read(&p).unwrap();
            assert!(b.len() > 10_000 && b.starts_with(b"\x89PNG"), "{}", p.display());
        }
    }
    // --list: one name per line, in registry order; an unknown name exits 2 and lists them.
    let list = Command::new(env!("CARGO_BIN_EXE_odsmc")).args(["example", "--list"]).output().unwrap();
    let names: Vec<&str> = std::str::from_utf8(&list.stdout).unwrap().lines().collect();
    assert_eq!(names, examples::registry().iter().map(|e| e.name).collect::<Vec<_>>());
    let bad = Command::new(env!("CARGO_BIN_EXE_odsmc")).current_dir(&cwd).args(["example", "nope"]).output().unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("available: beaver-csmc"));
    assert!(!cwd.join("out").exists());
}
