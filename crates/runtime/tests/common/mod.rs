//! Shared fixtures of the runtime tests: seeded random controllers and their `odsmc_lti` twins.
#![allow(dead_code, clippy::needless_range_loop)]

use faer::Mat;
use odsmc_lti::Controller as LtiController;
use odsmc_runtime::Matrices;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Seeded generator.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A random controller whose first `n_int` states are integrators
/// (`x_k(k+1) = x_k(k) + τ (random combination of r − y)`) and whose other states form a stable
/// block (`‖A_c‖_∞ = 0.95`, so every eigenvalue has modulus ≤ 0.95), driven by everything.
pub fn random_matrices<const NX: usize, const NY: usize, const NR: usize, const NU: usize>(
    rng: &mut ChaCha8Rng,
    n_int: usize,
) -> Matrices<f64, NX, NY, NR, NU> {
    let tau = 0.03;
    let mut m = Matrices::<f64, NX, NY, NR, NU>::zeros();
    let u = |rng: &mut ChaCha8Rng| rng.random_range(-1.0..1.0);
    for k in 0..NX {
        if k < n_int {
            m.a[k][k] = 1.0;
            for j in 0..NY {
                m.b_y[k][j] = -tau * u(rng);
            }
            for j in 0..NR {
                m.b_r[k][j] = tau * u(rng);
            }
        } else {
            for j in 0..NX {
                m.a[k][j] = u(rng);
            }
            for j in 0..NY {
                m.b_y[k][j] = u(rng);
            }
            for j in 0..NR {
                m.b_r[k][j] = u(rng);
            }
        }
    }
    // Scale the compensator block so that its ∞-norm (max row sum over its own columns) is 0.95;
    // the integrator columns feed it but do not affect its eigenvalues (block triangular A).
    let norm = (n_int..NX).map(|k| (n_int..NX).map(|j| m.a[k][j].abs()).sum::<f64>()).fold(0.0, f64::max);
    if norm > 0.0 {
        for k in n_int..NX {
            for j in n_int..NX {
                m.a[k][j] *= 0.95 / norm;
            }
        }
    }
    for i in 0..NU {
        for j in 0..NX {
            m.c[i][j] = u(rng);
        }
        for j in 0..NY {
            m.d_y[i][j] = u(rng);
        }
        for j in 0..NR {
            m.d_r[i][j] = u(rng);
        }
    }
    m
}

fn mat<const R: usize, const C: usize>(m: &[[f64; C]; R]) -> Mat<f64> {
    Mat::from_fn(R, C, |i, j| m[i][j])
}

/// The same controller as an `odsmc_lti::Controller` (the reference implementation).
pub fn to_lti<const NX: usize, const NY: usize, const NR: usize, const NU: usize>(
    m: &Matrices<f64, NX, NY, NR, NU>,
) -> LtiController {
    LtiController::new(0.03, mat(&m.a), mat(&m.b_y), mat(&m.b_r), mat(&m.c), mat(&m.d_y), mat(&m.d_r)).unwrap()
}

/// A seeded random input vector with entries in [−s, s].
pub fn random_vec<const N: usize>(rng: &mut ChaCha8Rng, s: f64) -> [f64; N] {
    core::array::from_fn(|_| rng.random_range(-s..s))
}
