//! Shared fixtures of the thesis-example tests: plant data as printed in the thesis.
#![allow(dead_code)]

use odsmc::lti::{Mat, StateSpace, c64};

/// A matrix from row slices.
pub fn mat(rows: &[&[f64]]) -> Mat<f64> {
    Mat::from_fn(rows.len(), rows.first().map_or(0, |r| r.len()), |i, j| rows[i][j])
}

/// Discrete plant.
pub fn plant(g: &[&[f64]], h: &[&[f64]], c: &[&[f64]], ts: f64) -> StateSpace {
    StateSpace::discrete(mat(g), mat(h), mat(c), ts).unwrap()
}

/// Real poles as complex numbers.
pub fn real(v: &[f64]) -> Vec<c64> {
    v.iter().map(|&x| c64::new(x, 0.0)).collect()
}

/// Largest entry-wise difference.
pub fn diff(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    odsmc::lti::linalg::max_abs_diff(a.as_ref(), b.as_ref())
}

/// §3.4 discrete DH-Beaver (τ = 0.1 s).
pub fn beaver() -> StateSpace {
    odsmc_sim::models::dh_beaver::discrete()
}

/// §5.5.1 Sharav-Schapiro plant (τ = 0.1 s), zero at −1.5.
pub fn sharav_schapiro_551() -> StateSpace {
    odsmc_sim::models::sharav_schapiro::example_5_5_1()
}

/// §4.4.2 Sharav-Schapiro plant (1999).
pub fn sharav_schapiro_442() -> StateSpace {
    odsmc_sim::models::sharav_schapiro::example_4_4_2(0.1).unwrap()
}

/// §5.5.2 DC motor, identified model (τ = 0.03 s).
pub fn dc_motor() -> StateSpace {
    odsmc_sim::models::dc_motor::identified()
}

/// §4.4.1 HIRM at Mach 0.8, 5000 ft (τ = 0.025 s), physical coordinates.
pub fn hirm_m08() -> StateSpace {
    odsmc_sim::models::hirm::mach08_discrete()
}

/// §7.3 HIRM at Mach 0.3 from its continuous A, B, discretised at τ = 0.025 s.
pub fn hirm_m03() -> StateSpace {
    odsmc_sim::models::hirm::mach03_discrete()
}

/// §6.4 PVTOL linearised at θ = 0, u1 = 0, u2 = g, states (x, y, θ, ẋ, ẏ, θ̇), inputs (u1, u2),
/// outputs (x, y), discretised at τ = 0.2 s.
pub fn pvtol(eps: f64) -> StateSpace {
    odsmc_sim::models::pvtol::Pvtol::new(eps).linearise().c2d(0.2).unwrap()
}
