//! Timing of the thesis-shaped LMI (§4.3.3 / errata 7) against the plant order n:
//!
//! minimise μ  s.t.  Tᵀ(P̃ − G̃cᵀP̃G̃c)T ⪰ I,  H₂ᵀP̃₂H₂ ⪯ μI,  P̃ = blkdiag(P̃₁, P̃₂) ≻ 0
//!
//! with a random stable G̃c (poles in [0, 0.98]), P̃₁ of order n − m, P̃₂ of order m, a random
//! well-conditioned T and H₂ ≈ 1e-3. Run with
//! `cargo run --release -p odsmc-lmi --example bench -- 5 10 20 40 60`.
#![allow(non_snake_case)]

use faer::Mat;
use faer::linalg::solvers::DenseSolveCore;
use odsmc_lmi::{Expr, LinearFunction, Problem, Settings};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

fn main() -> odsmc_lmi::Result<()> {
    let sizes: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let sizes = if sizes.is_empty() { vec![5, 10, 20, 30] } else { sizes };
    let m = 1;
    for n in sizes {
        let mut r = ChaCha8Rng::seed_from_u64(n as u64);
        // G̃c = [G̃11 G̃12; 0 G̃22] (the block-triangular closed loop of the canonical form):
        // G̃11 = V·diag(λ)·V⁻¹ with poles in (0, 0.98] and a mildly non-normal V, G̃22 = 0.5·I
        let k = n - m;
        let v = Mat::from_fn(k, k, |i, j| if i == j { 1.0 } else { 0.3 * r.random_range(-1.0..1.0f64) });
        let lam = Mat::from_fn(k, k, |i, j| if i == j { 0.98 * (i as f64 + 1.0) / k as f64 } else { 0.0 });
        let g11 = &v * &lam * v.partial_piv_lu().inverse();
        let gc = Mat::from_fn(n, n, |i, j| match (i < k, j < k) {
            (true, true) => g11[(i, j)],
            (true, false) => r.random_range(-1.0..1.0f64),
            (false, true) => 0.0,
            (false, false) => {
                if i == j {
                    0.5
                } else {
                    0.0
                }
            }
        });
        let t = Mat::from_fn(n, n, |i, j| if i == j { 1.0 } else { 0.1 * r.random_range(-1.0..1.0f64) });
        let h2 = Mat::from_fn(m, m, |i, j| if i == j { 1e-3 } else { 0.0 });
        let start = Instant::now();
        let mut p = Problem::new();
        let (Pt, parts) = p.sym_block_diag("P", &[n - m, m])?;
        let mu = p.scalar("mu")?;
        let q = Pt.minus(&Pt.congruence(&gc)?)?.congruence(&t)?;
        p.psd("Q ⪰ I", &q, 1.0)?;
        p.le("H2ᵀP2H2 ⪯ μI", &Expr::from(&parts[1]).congruence(&h2)?, &Expr::scaled_identity(&mu, m)?, 0.0)?;
        p.pd("P ≻ 0", &Pt, 1e-8)?;
        p.minimize(&LinearFunction::scalar(&mu)?)?;
        let built = start.elapsed().as_secs_f64();
        let mut settings = Settings { verbose: std::env::var("LMI_VERBOSE").is_ok(), ..Settings::default() };
        if let Some(tol) = std::env::var("LMI_TOL").ok().and_then(|v| v.parse::<f64>().ok()) {
            (settings.tol_feas, settings.tol_gap_abs, settings.tol_gap_rel) = (tol, tol, tol);
        }
        let sol = p.solve(&settings)?;
        println!(
            "n = {n:3}: unknowns {:5}, rows {:5}, nnz {:8}: {:?}, μ = {:.6e}, {} solve(s), {} iterations; \
             build {built:.3} s, Clarabel {:.3} s, total {:.3} s",
            sol.info.n_unknowns,
            sol.info.n_rows,
            sol.info.nnz,
            sol.status,
            sol.objective,
            sol.info.solves,
            sol.info.iterations,
            sol.info.clarabel_time,
            built + sol.info.total_time
        );
    }
    Ok(())
}
