//! The verdict of a sweep from hand-made chunk results: instability below ρ₁ is a violation,
//! above it only sets the conservatism ratio; undecided samples below ρ₁ are violations only when
//! the certified decay time fits the horizon.

use odsmc_cli::sweep::sim::{Kind, Outcome, Status};
use odsmc_cli::sweep::work::{CaseId, ChunkResult, Config, Stats};
use odsmc_cli::sweep::{CaseInfo, CertificateInfo, summarise};
use std::collections::BTreeMap;

fn config() -> Config {
    Config {
        cases: vec![CaseId { name: "c".into(), spec_hash: "0".into(), params: BTreeMap::new() }],
        rho: vec![0.5, 2.0],
        relative: true,
        kinds: vec![Kind::Random, Kind::ParamUnmatched],
        samples: 2,
        chunk_size: 2,
        seed: 0,
        horizon: 100,
        eps: 1e-6,
    }
}

fn info(decay_gen: f64) -> CaseInfo {
    CaseInfo {
        name: "c".into(),
        method: Some("static".into()),
        error: None,
        mu: Some(4.0),
        rho1: Some(0.5),
        threshold: Some(0.5),
        bounded_state: Some("x".into()),
        nx: 2,
        nominal_spectral_radius: Some(0.5),
        certificate: Some(CertificateInfo {
            rho1_loop: 0.5,
            mu_loop: 4.0,
            beta: 1.0,
            q_min: 1.0,
            cross_term: 0.0,
            decay_gen,
            kappa_p: 1.0,
            ok: true,
        }),
        small_gain_radius: Some(0.5),
        rho: vec![0.25, 1.0],
    }
}

/// Chunk index of (ρ index, class index) for this layout (one chunk per cell).
fn chunk(rho: usize, kind: usize, outcomes: &[Status]) -> ChunkResult {
    let mut stats = Stats::default();
    for (j, s) in outcomes.iter().enumerate() {
        stats.add(j as u64, &Outcome { status: *s, steps: 10, log_growth: 0.0, exact_sr: None });
    }
    ChunkResult { index: (rho * 2 + kind) as u64, stats }
}

#[test]
fn instability_below_rho1_is_a_violation_and_above_sets_the_conservatism() {
    let cfg = config();
    let all_stable = [Status::Stable, Status::Stable];
    let chunks = vec![
        chunk(0, 0, &[Status::Stable, Status::Unstable]), // ρ = ρ₁/2, random: a violation
        chunk(0, 1, &[Status::Unstable, Status::Unstable]), // unmatched: outside the theory
        chunk(1, 0, &[Status::Unstable, Status::Stable]), // ρ = 2ρ₁: allowed
        chunk(1, 1, &all_stable),
    ];
    let s = summarise(&cfg, &[info(0.5)], &chunks);
    assert_eq!(s.violations, 1);
    let c = &s.cases[0];
    assert_eq!(c.violations[0].kind, Some(Kind::Random));
    assert!(c.violations[0].what.contains("1 of 2 samples unstable below ρ₁ (first: sample 1)"));
    assert_eq!(c.first_unstable_rho, Some(0.25));
    assert_eq!(c.conservatism, Some(0.5));

    let chunks = vec![
        chunk(0, 0, &all_stable),
        chunk(0, 1, &all_stable),
        chunk(1, 0, &[Status::Unstable, Status::Stable]),
        chunk(1, 1, &all_stable),
    ];
    let s = summarise(&cfg, &[info(0.5)], &chunks);
    assert_eq!(s.violations, 0);
    assert_eq!(s.cases[0].conservatism, Some(2.0));
    assert_eq!(s.cases[0].last_all_stable_rho, Some(0.25));
}

#[test]
fn undecided_below_rho1_depends_on_the_certified_decay_time() {
    let cfg = config();
    let chunks = vec![
        chunk(0, 0, &[Status::Undecided, Status::Stable]),
        chunk(0, 1, &[Status::Stable, Status::Stable]),
        chunk(1, 0, &[Status::Stable, Status::Stable]),
        chunk(1, 1, &[Status::Stable, Status::Stable]),
    ];
    // decay_gen 0.5 at ρ = ρ₁/2: c = 0.75·0.5 = 0.375, k = ceil(ln(1e-12)/ln(0.625)) = 59 ≤ 100.
    let s = summarise(&cfg, &[info(0.5)], &chunks);
    assert_eq!(s.cases[0].rows[0].certified_steps, Some(59));
    assert_eq!(s.violations, 1);
    // decay_gen 0.01: c = 0.0075, k = 3671 > 100: only inconclusive.
    let s = summarise(&cfg, &[info(0.01)], &chunks);
    assert_eq!(s.violations, 0);
    assert_eq!(s.cases[0].inconclusive.len(), 1);
    assert!(s.cases[0].inconclusive[0].contains("raise --horizon"));
}

#[test]
fn a_failed_certificate_or_small_gain_radius_below_rho1_is_a_violation() {
    let cfg = config();
    let chunks: Vec<ChunkResult> = (0..4).map(|i| chunk(i / 2, i % 2, &[Status::Stable, Status::Stable])).collect();
    let mut bad = info(0.5);
    bad.certificate.as_mut().unwrap().ok = false;
    assert_eq!(summarise(&cfg, &[bad], &chunks).violations, 1);
    let mut bad = info(0.5);
    bad.small_gain_radius = Some(0.49);
    let s = summarise(&cfg, &[bad], &chunks);
    assert_eq!(s.violations, 1);
    assert!(s.cases[0].violations[0].what.contains("small-gain radius"));
}
