//! Existence analysis (§3.3.1–3.3.4, step 1–2 of §3.3.4): which ODSMC methods a plant admits.
//!
//! * A1: G nonsingular (σ_min/σ_max > n·ε);
//! * A2: rank C G⁻¹ H = m (no invariant zero at the origin, Remark 3.3.3);
//! * (G, H) controllable and (G, C) observable (staircase decisions of `odsmc_lti::analysis`);
//! * the invariant zeros of (G, H, C) and of the fictitious triple (G, H, L), L = C G⁻¹: a static
//!   ODSMC needs every fictitious zero strictly inside the unit disk (Lemma 3.3.3); the dynamic
//!   method needs only A1 and A2 (Prop. 4.3.1).

use crate::error::Result;
use odsmc_lti::analysis::{is_controllable, is_observable, uncontrollable_modes};
use odsmc_lti::linalg::{EPS, inverse, rcond, singular_values};
use odsmc_lti::zeros::invariant_zeros;
use odsmc_lti::{Mat, StateSpace, c64};

/// The structural facts about a discrete plant that decide which ODSMC exists.
#[derive(Debug, Clone)]
pub struct Existence {
    /// Number of states n.
    pub n: usize,
    /// Number of inputs m.
    pub m: usize,
    /// Number of outputs p.
    pub p: usize,
    /// Poles (eigenvalues of G).
    pub poles: Vec<c64>,
    /// Invariant zeros of (G, H, C) (finite ones).
    pub zeros: Vec<c64>,
    /// Number of zeros at infinity of (G, H, C) (with orders).
    pub infinite_zeros: usize,
    /// A1: G nonsingular.
    pub a1: bool,
    /// σ_min(G)/σ_max(G).
    pub g_rcond: f64,
    /// A2: rank C G⁻¹ H = m (false when A1 fails).
    pub a2: bool,
    /// rank C G⁻¹ H (None when A1 fails).
    pub rank_cginvh: Option<usize>,
    /// Singular values of C G⁻¹ H (conditioning of A2).
    pub cginvh_singular_values: Vec<f64>,
    /// (G, H) controllable.
    pub controllable: bool,
    /// Uncontrollable modes of (G, H).
    pub uncontrollable_modes: Vec<c64>,
    /// (G, C) observable.
    pub observable: bool,
    /// Controllable and observable.
    pub minimal: bool,
    /// Invariant zeros of (G, H, L = C G⁻¹) (None when A1 fails).
    pub fictitious_zeros: Option<Vec<c64>>,
    /// A static ODSMC can exist: A1, A2, controllable, m ≤ p < n, and every fictitious zero inside
    /// the unit disk (necessary; sufficiency also needs a stabilising K, Remark 3.3.9).
    pub static_possible: bool,
    /// The dynamic ODSMC of Ch. 4 exists: A1, A2, minimal, m ≤ p < n.
    pub dynamic_possible: bool,
    /// Human-readable reasons for each "no".
    pub notes: Vec<String>,
}

/// Analyses a discrete plant.
///
/// # Errors
/// Only numerical failures (non-convergence); a plant violating an assumption is reported, not an
/// error.
pub fn analyse(plant: &StateSpace) -> Result<Existence> {
    let (g, h, c, d) = (plant.a(), plant.b(), plant.c(), plant.d());
    let (n, m, p) = (plant.nstates(), plant.ninputs(), plant.noutputs());
    let poles = plant.poles()?;
    let z = invariant_zeros(g, h, c, d)?;
    let g_rcond = rcond(g)?;
    let a1 = g_rcond > (n.max(1) as f64) * EPS;
    let mut notes = Vec::new();
    let (a2, rank_cginvh, cginvh_singular_values, fictitious_zeros) = if a1 {
        let ginv = inverse("G", g, "A1")?;
        let l = c * &ginv;
        let lh = &l * h;
        let r = crate::canonical::rank_lh(l.as_ref(), h)?;
        let fz = invariant_zeros(g, h, l.as_ref(), Mat::<f64>::zeros(p, m).as_ref())?;
        (r == m, Some(r), singular_values(lh.as_ref())?, Some(fz.finite))
    } else {
        notes.push(format!("A1 fails: G is singular (rcond {g_rcond:.2e}), so L = C G⁻¹ does not exist (§3.3)"));
        (false, None, Vec::new(), None)
    };
    if a1 && !a2 {
        notes.push(format!(
            "A2 fails: rank C G⁻¹ H = {} < m = {m} (an invariant zero at the origin, Remark 3.3.3)",
            rank_cginvh.unwrap_or(0)
        ));
    }
    let controllable = is_controllable(g, h)?;
    let unc = if controllable { Vec::new() } else { uncontrollable_modes(g, h)? };
    if !controllable {
        notes.push(format!("(G, H) is not controllable: modes {}", crate::error::fmt_cs(&unc)));
    }
    let observable = is_observable(g, c)?;
    if !observable {
        notes.push("(G, C) is not observable".into());
    }
    let dims_ok = m >= 1 && m <= p && p < n;
    if !dims_ok {
        notes.push(format!("the thesis's ODSMC needs 1 ≤ m ≤ p < n; here m = {m}, p = {p}, n = {n}"));
    }
    let fz_stable = fictitious_zeros.as_ref().is_some_and(|fz| fz.iter().all(|z| z.norm() < 1.0));
    if let Some(fz) = &fictitious_zeros {
        if let Some(bad) = fz.iter().find(|z| z.norm() >= 1.0) {
            notes.push(format!(
                "no static ODSMC: the fictitious triple (G, H, C G⁻¹) has an invariant zero at {} (|z| = {:.4} ≥ 1, Lemma 3.3.3); the dynamic method (Ch. 4) still applies",
                crate::error::fmt_c(*bad),
                bad.norm()
            ));
        }
    }
    let static_possible = a1 && a2 && controllable && dims_ok && fz_stable;
    let dynamic_possible = a1 && a2 && controllable && observable && dims_ok;
    Ok(Existence {
        n,
        m,
        p,
        poles,
        zeros: z.finite,
        infinite_zeros: z.infinite,
        a1,
        g_rcond,
        a2,
        rank_cginvh,
        cginvh_singular_values,
        controllable,
        uncontrollable_modes: unc,
        observable,
        minimal: controllable && observable,
        fictitious_zeros,
        static_possible,
        dynamic_possible,
        notes,
    })
}
