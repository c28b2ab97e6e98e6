//! The robustness bound as an H∞ norm: a fast, solver-free path to the optimum of the §3.3.5 /
//! §4.3.3 SDP, and an independent lower bound that confirms the SDP's optimum.
//!
//! **Why.** In the coordinates x̃ = (x̃1, x̃2) of the bound, G̃c = [[G̃11, G̃12], [0, 0]] and
//! P̃ = blkdiag(P̃1, P̃2) ([`crate::robustness`]). Write the normalisation `Rᵀ Q̃ R ⪰ Nᵀ N` as
//! `Q̃ ⪰ [C D]ᵀ[C D]` with `[C D] = N R⁻¹` (columns split n1 | m). P̃2 enters only the (2,2)
//! block of Q̃, with a plus sign, so at the optimum it is as large as `H2ᵀ P̃2 H2 ⪯ μ I` allows:
//! P̃2 = μ H2⁻ᵀH2⁻¹. With w = H2 v the constraint becomes the discrete bounded-real inequality
//!
//! ```text
//! [ G̃11ᵀP̃1G̃11 − P̃1 + CᵀC    G̃11ᵀP̃1B + CᵀD      ]
//! [ ·                       BᵀP̃1B + DᵀD − μ I  ]  ⪯ 0,      B = G̃12 H2,  D ← D H2,
//! ```
//!
//! which has a solution P̃1 ⪰ 0 exactly when μ ≥ ‖T‖²∞ for T(z) = C (zI − G̃11)⁻¹ B + D
//! (bounded-real lemma; G̃11 is Schur stable for every valid design). So the optimal μ of the SDP
//! **is** ‖T‖²∞.
//!
//! **How.** [`peak_gain`] evaluates σ_max(T(e^{jω})) on a grid (uniform, logarithmic near ω = 0,
//! and at the angles of the eigenvalues of G̃11) and refines the best points by golden-section
//! search: every value it returns is attained at a frequency, so its square is a rigorous
//! *lower* bound μ_lb on the optimal μ. [`bounded_real_riccati`] then solves the Riccati equation
//! of the inequality at μ = μ_lb (1 + δ) by the structure-preserving doubling algorithm (SDA,
//! quadratically convergent when μ exceeds the norm) with CᵀC + εI, which makes the inequality
//! strict. The caller certifies the resulting P̃ exactly as an SDP point (λ_min, recomputed μ),
//! so a wrong P̃ is rejected, never reported; a certified μ within a relative 1e-4 of μ_lb is the
//! optimum to that accuracy, whatever any solver says.
//!
//! Written here because no crate offers a discrete-time H∞ norm or an indefinite-weight Riccati
//! solver on faer; both are short.

use faer::linalg::solvers::DenseSolveCore;
use faer::prelude::*;
use odsmc_lti::linalg::{eigenvalues, max_eig_sym, sym_part};
use odsmc_lti::{Mat, MatRef};

/// A peak of σ_max(T(e^{jω})) found by [`peak_gain`].
#[derive(Debug, Clone, Copy)]
pub struct Peak {
    /// σ_max(T(e^{jω})) at `omega` (a value attained, hence a lower bound on ‖T‖∞).
    pub gain: f64,
    /// The frequency ω ∈ [0, π] (rad/sample).
    pub omega: f64,
}

/// σ_max(C (e^{jω} I − A)⁻¹ B + D), through the real form of the complex solve; `None` if the
/// solve breaks down (ω on a pole) or the result is not finite.
fn gain_at(a: MatRef<'_, f64>, b: MatRef<'_, f64>, c: MatRef<'_, f64>, d: MatRef<'_, f64>, omega: f64) -> Option<f64> {
    let n = a.nrows();
    let m = b.ncols();
    let (co, si) = (omega.cos(), omega.sin());
    // [cI − A, −sI; sI, cI − A] [Xr; Xi] = [B; 0]
    let k = Mat::from_fn(2 * n, 2 * n, |i, j| {
        let (bi, bj) = (i / n, j / n);
        let (ii, jj) = (i % n, j % n);
        let diag = if ii == jj { 1.0 } else { 0.0 };
        match (bi, bj) {
            (0, 0) | (1, 1) => co * diag - a[(ii, jj)],
            (0, 1) => -si * diag,
            _ => si * diag,
        }
    });
    let rhs = Mat::from_fn(2 * n, m, |i, j| if i < n { b[(i, j)] } else { 0.0 });
    let x = k.partial_piv_lu().solve(&rhs);
    // A backward-stable solve: the gain below is exact for a system within rounding of this one.
    // Refuse the frequency when even that fails (ω within rounding of a pole).
    let residual = (&k * &x - &rhs).norm_max();
    if !(residual.is_finite() && residual <= 1e-10 * (k.norm_max() * x.norm_max() + rhs.norm_max())) {
        return None;
    }
    let (xr, xi) = (x.submatrix(0, 0, n, m), x.submatrix(n, 0, n, m));
    let gr = c * xr + d;
    let gi = c * xi;
    let p = c.nrows();
    // σ_max(Gr + i Gi) = σ_max([Gr −Gi; Gi Gr]).
    let e = Mat::from_fn(2 * p, 2 * m, |i, j| match (i < p, j < m) {
        (true, true) => gr[(i, j)],
        (true, false) => -gi[(i, j - m)],
        (false, true) => gi[(i - p, j)],
        (false, false) => gr[(i - p, j - m)],
    });
    let g = max_eig_sym(sym_part((e.transpose() * &e).as_ref()).as_ref()).ok()?;
    (g.is_finite() && g >= 0.0).then(|| g.sqrt())
}

/// The peak gain sup_ω σ_max(T(e^{jω})) of T(z) = C (zI − A)⁻¹ B + D, from below: a grid of
/// ≈ 500 frequencies (uniform, logarithmic towards ω = 0 down to 1e−7, the eigenvalue angles of
/// A) and golden-section refinement around the three best grid points. The returned gain is
/// attained at the returned ω. `None` if no frequency could be evaluated.
pub fn peak_gain(a: MatRef<'_, f64>, b: MatRef<'_, f64>, c: MatRef<'_, f64>, d: MatRef<'_, f64>) -> Option<Peak> {
    let pi = std::f64::consts::PI;
    let mut grid: Vec<f64> = (0..=256).map(|k| pi * k as f64 / 256.0).collect();
    grid.extend((0..=200).map(|k| 1e-7 * (pi / 1e-7f64).powf(k as f64 / 200.0)));
    if let Ok(eigs) = eigenvalues(a) {
        for z in eigs {
            let w = z.im.atan2(z.re).abs();
            grid.extend([w, (w * (1.0 - 1e-3)).max(0.0), (w * (1.0 + 1e-3)).min(pi)]);
        }
    }
    grid.sort_by(f64::total_cmp);
    grid.dedup();
    let vals: Vec<Option<f64>> = grid.iter().map(|&w| gain_at(a, b, c, d, w)).collect();
    let mut order: Vec<usize> = (0..grid.len()).filter(|&i| vals[i].is_some()).collect();
    order.sort_by(|&i, &j| vals[j].unwrap_or(0.0).total_cmp(&vals[i].unwrap_or(0.0)));
    let mut best = Peak { gain: vals[*order.first()?]?, omega: grid[order[0]] };
    for &i in order.iter().take(3) {
        let (mut lo, mut hi) = (grid[i.saturating_sub(1)], grid[(i + 1).min(grid.len() - 1)]);
        let f = |w: f64| gain_at(a, b, c, d, w).unwrap_or(0.0);
        let r = 0.5 * (5f64.sqrt() - 1.0);
        let (mut x1, mut x2) = (hi - r * (hi - lo), lo + r * (hi - lo));
        let (mut f1, mut f2) = (f(x1), f(x2));
        for _ in 0..60 {
            if f1 >= f2 {
                hi = x2;
                (x2, f2) = (x1, f1);
                x1 = hi - r * (hi - lo);
                f1 = f(x1);
            } else {
                lo = x1;
                (x1, f1) = (x2, f2);
                x2 = lo + r * (hi - lo);
                f2 = f(x2);
            }
        }
        for (g, w) in [(f1, x1), (f2, x2)] {
            if g > best.gain {
                best = Peak { gain: g, omega: w };
            }
        }
    }
    Some(best)
}

/// The stabilising solution P ⪰ εI of the bounded-real Riccati equation
///
/// ```text
/// P = AᵀPA + CᵀC + εI + (AᵀPB + CᵀD)(μI − DᵀD − BᵀPB)⁻¹(BᵀPA + DᵀC),
/// ```
///
/// i.e. the bounded-real inequality above with equality of its Schur complement, by the
/// structure-preserving doubling algorithm on the equivalent form
/// P = ÂᵀP(I + ĜP)⁻¹Â + Ĥ with Â = A + B Γ⁻¹DᵀC, Ĝ = −BΓ⁻¹Bᵀ, Ĥ = Cᵀ(I + DΓ⁻¹Dᵀ)C + εI,
/// Γ = μI − DᵀD. `None` when μI − DᵀD is not positive definite or the iteration breaks down
/// or does not converge in 60 doublings (μ at or below ‖T‖²∞). The result is not checked here:
/// the caller certifies it.
pub fn bounded_real_riccati(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    mu: f64,
    eps: f64,
) -> Option<Mat<f64>> {
    let (n, m) = (a.nrows(), b.ncols());
    let gamma = Mat::from_fn(m, m, |i, j| if i == j { mu } else { 0.0 }) - d.transpose() * d;
    let gamma = sym_part(gamma.as_ref());
    if gamma.as_ref().llt(faer::Side::Lower).is_err() {
        return None;
    }
    let gi = gamma.partial_piv_lu().inverse();
    let mut ak = a + b * &gi * d.transpose() * c;
    let mut gk = sym_part((-(b * &gi * b.transpose())).as_ref());
    let p = c.nrows();
    let inner = Mat::<f64>::identity(p, p) + d * &gi * d.transpose();
    let mut hk = sym_part((c.transpose() * inner * c + Mat::<f64>::identity(n, n) * eps).as_ref());
    let eye = Mat::<f64>::identity(n, n);
    for _ in 0..60 {
        let w = (&eye + &gk * &hk).partial_piv_lu().inverse();
        let a_next = &ak * &w * &ak;
        let g_next = sym_part((&gk + &ak * &w * &gk * ak.transpose()).as_ref());
        let h_next = sym_part((&hk + ak.transpose() * &hk * &w * &ak).as_ref());
        if !(h_next.norm_max().is_finite() && g_next.norm_max().is_finite() && a_next.norm_max().is_finite()) {
            return None;
        }
        let change = (&h_next - &hk).norm_max() / h_next.norm_max().max(1.0);
        (ak, gk, hk) = (a_next, g_next, h_next);
        if change <= 1e-15 {
            return Some(hk);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// First-order T(z) = b c/(z − a) + d: the peak is at ω = 0 for a > 0, |bc/(1 − a) + d|
    /// (hand-derived; d has the sign of bc/(1 − a) so the peak is at ω = 0). Tolerance 1e-10:
    /// the grid contains ω = 0 exactly.
    #[test]
    fn peak_gain_of_a_first_order_system() {
        let (a, b, c, d) = (
            Mat::from_fn(1, 1, |_, _| 0.9),
            Mat::from_fn(1, 1, |_, _| 2.0),
            Mat::from_fn(1, 1, |_, _| 0.5),
            Mat::from_fn(1, 1, |_, _| 0.3),
        );
        let p = peak_gain(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref()).unwrap();
        assert!((p.gain - (1.0 / 0.1 + 0.3)).abs() < 1e-10, "{p:?}");
        assert!(p.omega.abs() < 1e-6);
    }

    /// A lightly damped pair z = 0.999 e^{±0.7j}: the peak sits near ω = 0.7 and the refined
    /// value beats every grid value; the Riccati solution exists just above the squared peak and
    /// not just below it.
    #[test]
    fn resonant_peak_and_riccati_threshold() {
        let (r, th) = (0.999f64, 0.7f64);
        let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) | (1, 1) => r * th.cos(),
            (0, 1) => -r * th.sin(),
            _ => r * th.sin(),
        });
        let b = Mat::from_fn(2, 1, |i, _| if i == 0 { 1.0 } else { 0.0 });
        let c = Mat::from_fn(1, 2, |_, j| if j == 0 { 1.0 } else { 0.5 });
        let d = Mat::<f64>::zeros(1, 1);
        let p = peak_gain(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref()).unwrap();
        assert!((p.omega - th).abs() < 2e-3, "{p:?}");
        for k in 0..=2000 {
            let w = std::f64::consts::PI * k as f64 / 2000.0;
            let g = gain_at(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref(), w).unwrap();
            assert!(g <= p.gain * (1.0 + 1e-9), "ω = {w}: {g} > peak {}", p.gain);
        }
        let mu = p.gain * p.gain;
        assert!(
            bounded_real_riccati(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref(), mu * (1.0 + 1e-6), 1e-9).is_some()
        );
        assert!(
            bounded_real_riccati(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref(), mu * (1.0 - 1e-3), 1e-9).is_none()
        );
    }
}
