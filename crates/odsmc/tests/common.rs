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
    plant(
        &[
            &[0.9729, 0.0200, -0.0945, 0.0095],
            &[-1.1463, 0.8416, 0.1211, -0.0057],
            &[0.1728, -0.0054, 0.9727, 0.0008],
            &[-0.0574, 0.0920, 0.0262, 0.9998],
        ],
        &[&[-0.0008, 0.0174], &[-0.6082, 0.3055], &[-0.0771, -0.1958], &[-0.0320, 0.0139]],
        &[&[0.0, 1.0, 0.0, 0.0], &[0.0, 0.0, 1.0, 0.0], &[0.0, 0.0, 0.0, 1.0]],
        0.1,
    )
}

/// §5.5.1 Sharav-Schapiro plant (τ = 0.1 s), zero at −1.5.
pub fn sharav_schapiro_551() -> StateSpace {
    plant(&[&[0.0, 1.0], &[0.4, 0.2]], &[&[0.0], &[1.0]], &[&[1.5, 1.0]], 0.1)
}

/// §4.4.2 Sharav-Schapiro plant (1999).
pub fn sharav_schapiro_442() -> StateSpace {
    plant(&[&[0.0, 1.0], &[0.24, 0.2]], &[&[0.0], &[1.0]], &[&[1.0, 0.0]], 0.1)
}

/// §5.5.2 DC motor, identified model (τ = 0.03 s).
pub fn dc_motor() -> StateSpace {
    plant(
        &[&[1.0, 0.0646, 0.0065], &[0.0, 0.6282, 0.0791], &[0.0, -0.3591, -0.043]],
        &[&[0.0405], &[1.106], &[1.5651]],
        &[&[1.0, 0.0, 0.0]],
        0.03,
    )
}

/// §4.4.1 HIRM at Mach 0.8, 5000 ft (τ = 0.025 s), physical coordinates.
pub fn hirm_m08() -> StateSpace {
    plant(
        &[&[0.9619, 0.0238, 0.0], &[-0.1374, 0.9730, 0.0], &[-0.0017, 0.0247, 1.0]],
        &[&[-0.0143], &[-0.5528], &[-0.0069]],
        &[&[-1.0, 0.0, 1.0], &[0.0, 1.0, 0.0]],
        0.025,
    )
}

/// §7.3 HIRM at Mach 0.3 from its continuous A, B, discretised at τ = 0.025 s.
pub fn hirm_m03() -> StateSpace {
    let a = mat(&[&[-0.5430, 0.9826, 0.0], &[-1.0674, -0.4144, 0.0], &[0.0, 1.0, 0.0]]);
    let b = mat(&[&[-0.1114], &[-3.2599], &[0.0]]);
    let c = mat(&[&[0.0, 0.0, 1.0]]);
    StateSpace::continuous(a, b, c).unwrap().c2d(0.025).unwrap()
}

/// §6.4 PVTOL linearised at θ = 0, u1 = 0, u2 = g, states (x, y, θ, ẋ, ẏ, θ̇), inputs (u1, u2),
/// outputs (x, y), discretised at τ = 0.2 s.
pub fn pvtol(eps: f64) -> StateSpace {
    let g = 9.81;
    let mut a = Mat::<f64>::zeros(6, 6);
    a[(0, 3)] = 1.0;
    a[(1, 4)] = 1.0;
    a[(2, 5)] = 1.0;
    a[(3, 2)] = -g;
    let mut b = Mat::<f64>::zeros(6, 2);
    b[(3, 0)] = eps;
    b[(4, 1)] = 1.0;
    b[(5, 0)] = 1.0;
    let mut c = Mat::<f64>::zeros(2, 6);
    c[(0, 0)] = 1.0;
    c[(1, 1)] = 1.0;
    StateSpace::continuous(a, b, c).unwrap().c2d(0.2).unwrap()
}
