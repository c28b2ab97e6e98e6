//! Automatic choice of K for the static ODSMC (`K = "auto"`): a search for a gain making the
//! reduced triple (Ḡ11, Ḡ12, L̄1) stable, which the thesis leaves to the designer (Remark 3.3.9).
//!
//! The objective is the spectral radius ρ(Ḡ11 − Ḡ12 K L̄1), a continuous but nonsmooth function of
//! K. It is minimised by the Nelder–Mead simplex method (J. A. Nelder and R. Mead, Computer
//! Journal 7, 1965; derivative-free, so the kinks of ρ do not stall it) from several seeded
//! starting points: K = 0, the least-squares gain that best matches a stable target, and random
//! gains scaled to the data. The search stops early once ρ is below the requested pole radius
//! minus a margin, otherwise after its evaluation budget. Failure to find a stabilising K is
//! *not* a proof that none exists; the dynamic method of Chapter 4 always exists under A1–A2.

use crate::canonical::CanonicalForm;
use crate::error::{DesignError, Result};
use odsmc_lti::linalg::{frobenius, spectral_radius};
use odsmc_lti::{Mat, MatRef};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// Options of the automatic K search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AutoOptions {
    /// Required pole region: ρ(G̃11) < `pole_radius` (default 1, i.e. stability; e.g. 0.95 asks
    /// for a decay rate of 5 % per sample).
    pub pole_radius: f64,
    /// Seed of the random starting points (results are deterministic for a seed).
    pub seed: u64,
    /// Number of starting points (default 12).
    pub starts: usize,
    /// Objective evaluations per start (default 4000).
    pub evals_per_start: usize,
}

impl Default for AutoOptions {
    fn default() -> Self {
        Self { pole_radius: 1.0, seed: 0, starts: 12, evals_per_start: 4000 }
    }
}

/// Result of the search.
#[derive(Debug, Clone)]
pub struct AutoK {
    /// The best K found.
    pub k: Mat<f64>,
    /// ρ(G̃11) at K.
    pub spectral_radius: f64,
    /// Objective evaluations used.
    pub evaluations: usize,
}

fn rho(g11: MatRef<'_, f64>, b: MatRef<'_, f64>, c: MatRef<'_, f64>, x: &[f64], m: usize, r: usize) -> f64 {
    let k = Mat::from_fn(m, r, |i, j| x[i * r + j]);
    let a = g11.to_owned() - b * &k * c;
    spectral_radius(a.as_ref()).unwrap_or(f64::INFINITY)
}

/// Nelder–Mead minimisation of `f` from `x0` with initial step `step`; stops when f < `stop` or
/// after `budget` evaluations. Returns (x, f(x), evaluations).
fn nelder_mead(f: &dyn Fn(&[f64]) -> f64, x0: &[f64], step: f64, stop: f64, budget: usize) -> (Vec<f64>, f64, usize) {
    let d = x0.len();
    let mut simplex: Vec<Vec<f64>> = vec![x0.to_vec()];
    for i in 0..d {
        let mut x = x0.to_vec();
        x[i] += step;
        simplex.push(x);
    }
    let mut vals: Vec<f64> = simplex.iter().map(|x| f(x)).collect();
    let mut evals = d + 1;
    while evals < budget {
        let mut idx: Vec<usize> = (0..=d).collect();
        idx.sort_by(|&a, &b| vals[a].partial_cmp(&vals[b]).unwrap_or(core::cmp::Ordering::Equal));
        simplex = idx.iter().map(|&i| simplex[i].clone()).collect();
        vals = idx.iter().map(|&i| vals[i]).collect();
        if vals[0] < stop {
            break;
        }
        let spread = (vals[d] - vals[0]).abs();
        let size: f64 = simplex
            .iter()
            .skip(1)
            .map(|x| x.iter().zip(&simplex[0]).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max);
        if spread < 1e-12 && size < 1e-10 {
            break;
        }
        let centroid: Vec<f64> = (0..d).map(|j| simplex[..d].iter().map(|x| x[j]).sum::<f64>() / d as f64).collect();
        let along = |t: f64| -> Vec<f64> { (0..d).map(|j| centroid[j] + t * (simplex[d][j] - centroid[j])).collect() };
        let xr = along(-1.0);
        let fr = f(&xr);
        evals += 1;
        if fr < vals[0] {
            let xe = along(-2.0);
            let fe = f(&xe);
            evals += 1;
            if fe < fr {
                simplex[d] = xe;
                vals[d] = fe;
            } else {
                simplex[d] = xr;
                vals[d] = fr;
            }
        } else if fr < vals[d - 1] {
            simplex[d] = xr;
            vals[d] = fr;
        } else {
            let (xc, fc) = if fr < vals[d] {
                let x = along(-0.5);
                let v = f(&x);
                (x, v)
            } else {
                let x = along(0.5);
                let v = f(&x);
                (x, v)
            };
            evals += 1;
            if fc < vals[d].min(fr) {
                simplex[d] = xc;
                vals[d] = fc;
            } else {
                for i in 1..=d {
                    for j in 0..d {
                        simplex[i][j] = simplex[0][j] + 0.5 * (simplex[i][j] - simplex[0][j]);
                    }
                    vals[i] = f(&simplex[i]);
                }
                evals += d;
            }
        }
    }
    let best =
        (0..=d).min_by(|&a, &b| vals[a].partial_cmp(&vals[b]).unwrap_or(core::cmp::Ordering::Equal)).unwrap_or(0);
    (simplex[best].clone(), vals[best], evals)
}

/// Searches K (m×(p−m)) minimising ρ(Ḡ11 − Ḡ12 K L̄1) (see the module documentation).
///
/// # Errors
/// [`DesignError::NoStabilisingGain`] when no K with ρ < `pole_radius` was found within the
/// budget (the best ρ is reported); [`DesignError::InvalidParameter`] for a pole radius outside
/// (0, 1].
pub fn search_k(form: &CanonicalForm, opts: &AutoOptions) -> Result<AutoK> {
    if !(opts.pole_radius > 0.0 && opts.pole_radius <= 1.0) {
        return Err(DesignError::InvalidParameter {
            key: "pole_radius".into(),
            reason: format!("must be in (0, 1], got {}", opts.pole_radius),
        });
    }
    let (m, r) = (form.m, form.p - form.m);
    let l1 = form.l1();
    let (g11, g12) = (form.g11(), form.g12());
    let d = m * r;
    let f = |x: &[f64]| rho(g11, g12, l1.as_ref(), x, m, r);
    if d == 0 {
        let v = f(&[]);
        return if v < opts.pole_radius {
            Ok(AutoK { k: Mat::zeros(m, r), spectral_radius: v, evaluations: 1 })
        } else {
            Err(DesignError::NoStabilisingGain {
                best: v,
                target: opts.pole_radius,
                evaluations: 1,
                detail: "K is empty (p = m): the sliding poles are fixed".into(),
            })
        };
    }
    let scale = (frobenius(g11) / frobenius(g12).max(1e-300)).clamp(1e-6, 1e6);
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let mut starts: Vec<Vec<f64>> = vec![vec![0.0; d]];
    for _ in 1..opts.starts.max(1) {
        let s = scale * 10f64.powf(rng.random_range(-1.5..1.0));
        starts.push(
            (0..d)
                .map(|_| {
                    let z: f64 = StandardNormal.sample(&mut rng);
                    s * z
                })
                .collect::<Vec<f64>>(),
        );
    }
    // Stop early well inside the region, but keep improving while cheap.
    let stop = 0.98 * opts.pole_radius;
    let mut best: (Vec<f64>, f64) = (vec![0.0; d], f64::INFINITY);
    let mut evaluations = 0;
    for x0 in &starts {
        let step = scale * 0.5;
        let (x, v, e) = nelder_mead(&f, x0, step, stop, opts.evals_per_start);
        evaluations += e;
        // One restart from the result escapes a collapsed simplex.
        let (x, v) = {
            let (x2, v2, e2) = nelder_mead(&f, &x, step * 0.1, stop, opts.evals_per_start / 2);
            evaluations += e2;
            if v2 < v { (x2, v2) } else { (x, v) }
        };
        if v < best.1 {
            best = (x, v);
        }
        if best.1 < stop {
            break;
        }
    }
    if best.1 >= opts.pole_radius {
        return Err(DesignError::NoStabilisingGain {
            best: best.1,
            target: opts.pole_radius,
            evaluations,
            detail: format!("{} seeded starts (seed {})", starts.len(), opts.seed),
        });
    }
    Ok(AutoK { k: Mat::from_fn(m, r, |i, j| best.0[i * r + j]), spectral_radius: best.1, evaluations })
}
