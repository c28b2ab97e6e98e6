//! §2.2.3 / §2.3: the continuous unit-vector SMC on the DH-Beaver (2.2.30), run continuously
//! (fast sampling) and with sample-and-hold at 0.1, 0.25 and 0.3 s (Figs 2.2.1–2.2.4, 2.3.3–2.3.6).
//!
//! The surface comes from our own regular-form design, `law::regular_form_surface` (errata: the
//! printed A of (2.2.30) does not reproduce the printed A₁₁, so the printed S is not used for
//! the physics checks): T orthogonal from the SVD of B with `T B = [0; B₂]`,
//! `K = A₁₂⁻¹ (A₁₁ − diag(−1, −2))` so that `σ(A₁₁ − A₁₂K) = {−1, −2}`, `S = [K I] T`.

use faer::Mat;
use odsmc_lti::linalg::{eigenvalues, inverse, match_distance};
use odsmc_sim::law::{StateLayout, UnitVectorSmc, regular_form_surface};
use odsmc_sim::models::dh_beaver;
use odsmc_sim::{Integrator, Plant, SimOptions, Trajectory, simulate};

fn beaver_data() -> (Mat<f64>, Mat<f64>) {
    let sys = dh_beaver::continuous();
    let (s, t) = regular_form_surface(sys.a(), sys.b(), &[-1.0, -2.0]).unwrap();
    // Checks of the construction: T orthogonal, T B = [0; B₂], sliding poles {−1, −2} (the
    // eigenvalues of the projected dynamics (I − B(SB)⁻¹S)A other than the m zeros).
    let tt = &t * t.transpose();
    assert!((&tt - Mat::<f64>::identity(4, 4)).norm_max() < 1e-14);
    assert!((&t * sys.b()).as_ref().submatrix(0, 0, 2, 2).norm_max() < 1e-14);
    let sb = &s * sys.b();
    let proj = Mat::<f64>::identity(4, 4) - sys.b() * inverse("SB", sb.as_ref(), "test").unwrap() * &s;
    let ev = eigenvalues((&proj * sys.a()).as_ref()).unwrap();
    let nonzero: Vec<_> = ev.iter().filter(|z| z.norm() > 1e-9).copied().collect();
    assert!(match_distance(&nonzero, &[faer::c64::new(-1.0, 0.0), faer::c64::new(-2.0, 0.0)]) < 1e-12, "{ev:?}");
    (s, dh_beaver::csmc_example().phi)
}

fn run(ts: f64, delta: f64, duration: f64) -> Trajectory {
    let (s, phi) = beaver_data();
    let sys = dh_beaver::continuous();
    let ex = dh_beaver::csmc_example();
    let law = UnitVectorSmc::new(sys.a(), sys.b(), s.as_ref(), phi.as_ref(), ex.rho, delta).unwrap();
    let opts = SimOptions {
        sample_time: ts,
        duration,
        integrator: Integrator::Rk4 { substeps: ((ts / 0.005).ceil() as usize).max(1) },
        initial_state: Some(ex.x0.clone()),
        surface: Some((s, StateLayout::Plant)),
        ..Default::default()
    };
    simulate(Plant::ContinuousLti(sys), Box::new(law), opts).unwrap()
}

fn tail_max_abs_s(tr: &Trajectory, from: f64) -> f64 {
    tr.run_metrics(from).max_abs_s.unwrap()
}

fn max_du(tr: &Trajectory, from: f64) -> f64 {
    let k0 = tr.index_at(from);
    (k0 + 1..tr.len())
        .flat_map(|k| (0..tr.u.width).map(move |i| (k, i)))
        .map(|(k, i)| (tr.u.at(k, i) - tr.u.at(k - 1, i)).abs())
        .fold(0.0, f64::max)
}

#[test]
fn continuous_operation_slides_and_delta_removes_the_chatter() {
    // Fast sampling (1 ms) approximates continuous operation (Figs 2.2.1–2.2.4). s(0) = S x(0)
    // ≈ (−0.2, 0.02); with Φ = −8 I and ρ = 0.1 the surface is reached within ~1 s.
    let hard = run(0.001, 0.0, 10.0);
    let smooth = run(0.001, 1e-4, 10.0);
    // Discontinuous law: s stays in a band of the size of one sample's switching, ρτ‖…‖ ≈ 1e-4.
    assert!(tail_max_abs_s(&hard, 5.0) < 2e-4, "{}", tail_max_abs_s(&hard, 5.0));
    // Smoothed law (2.2.38): s decays to (numerically) zero…
    assert!(tail_max_abs_s(&smooth, 5.0) < 1e-8, "{}", tail_max_abs_s(&smooth, 5.0));
    // …and the input no longer switches: the discontinuous law jumps by ~2ρ‖(SB)⁻¹‖ ≈ 0.05 per
    // sample, the smooth one by less than 1e-6.
    assert!(max_du(&hard, 5.0) > 1e-2, "{}", max_du(&hard, 5.0));
    assert!(max_du(&smooth, 5.0) < 1e-6, "{}", max_du(&smooth, 5.0));
    // The states are regulated (Fig 2.2.1).
    assert!(smooth.run_metrics(9.0).final_state_norm < 1e-6);
}

#[test]
fn sampling_at_0_1_0_25_0_3_gives_zigzag_larger_zigzag_and_instability() {
    // With the input held over τ, s(k+1) ≈ (1 + τΦ) s(k) − τρ P₂s/‖P₂s‖ (Φ = −8I): a damped
    // zig-zag of size ~ρτ at τ = 0.1 (1 + τΦ = 0.2), a marginal one at τ = 0.25 (−1), and an
    // unstable one at τ = 0.3 (−1.4): Figs 2.3.3–2.3.6.
    let t01 = run(0.1, 0.0, 20.0);
    let t025 = run(0.25, 0.0, 20.0);
    let t03 = run(0.3, 0.0, 20.0);
    let (a01, a025) = (tail_max_abs_s(&t01, 10.0), tail_max_abs_s(&t025, 10.0));
    // τ = 0.1: a band of about ρτ = 0.01 around s = 0, crossed at (almost) every sample.
    assert!(a01 < 0.02 && a01 > 1e-3, "{a01}");
    let k0 = t01.index_at(10.0);
    let crossings = (k0 + 1..t01.len()).filter(|&k| t01.s.at(k, 0) * t01.s.at(k - 1, 0) < 0.0).count();
    assert!(crossings as f64 > 0.8 * (t01.len() - k0 - 1) as f64, "{crossings}");
    assert!(t01.run_metrics(10.0).final_state_norm < 0.02);
    // τ = 0.25: a much larger zig-zag that does not settle, but stays bounded.
    assert!(a025 > 10.0 * a01, "{a025} vs {a01}");
    assert!(t025.run_metrics(0.0).max_state_norm < 10.0);
    // τ = 0.3: unstable (growth ≈ 1.4 per sample ⇒ ≫ 1000 × ‖x(0)‖ = 0.1 after 20 s).
    assert!(t03.run_metrics(0.0).final_state_norm > 100.0, "{}", t03.run_metrics(0.0).final_state_norm);
}

#[test]
fn printed_surface_is_close_to_a_valid_design() {
    // The printed S of (2.2.35) with the printed A: the sliding poles (invariant zeros of
    // (A, B, S)) are only near {−1, −2} because of the A₁₁ erratum. The reduced dynamics on
    // S x = 0 are A restricted: eig((I − B(SB)⁻¹S) A) = sliding poles ∪ {0, 0}.
    let sys = dh_beaver::continuous();
    let ex = dh_beaver::csmc_example();
    let sb = &ex.s * sys.b();
    let proj = Mat::<f64>::identity(4, 4) - sys.b() * inverse("SB", sb.as_ref(), "test").unwrap() * &ex.s;
    let ev = eigenvalues((&proj * sys.a()).as_ref()).unwrap();
    let mut nonzero: Vec<_> = ev.iter().filter(|z| z.norm() > 1e-6).copied().collect();
    nonzero.sort_by(|a, b| b.re.partial_cmp(&a.re).unwrap());
    assert_eq!(nonzero.len(), 2);
    // Within 0.1 of {−1, −2} (the erratum moves them by a few hundredths), stable.
    assert!(match_distance(&nonzero, &[faer::c64::new(-1.0, 0.0), faer::c64::new(-2.0, 0.0)]) < 0.1, "{nonzero:?}");
}
