//! A-posteriori verification of a returned point, and of infeasibility certificates.
//!
//! **Primal point.** Every constraint is re-evaluated in f64 from the returned variable values,
//! straight from its [`crate::Expr`] (constant plus `L·op(X)·R` products). This path is
//! independent of the compiled coefficient matrices and of the scaling Clarabel saw. For
//! `E ⪰ m·I` the smallest eigenvalue of `(E + Eᵀ)/2` (faer's symmetric eigensolver) is compared to
//! `m` with the tolerance `τ = verify_tol · u + rounding_tol · s`. Here `u = max(|m|, max|E₀|)`
//! is the constraint's own data scale, and `s = max|E₀| + Σ_t max|term_t(X)|` is the size of
//! the pieces that add up to `E`, so the second part covers f64 rounding and nothing more. The
//! criterion is therefore a forward one: with the defaults, `λ_min ≥ m − 1e-9·u` up to rounding,
//! however much the pieces cancel. A homogeneous constraint (`m = 0`, `E₀ = 0`, like
//! `μI − HᵀPH ⪰ 0`) has no scale of its own. It gets `τ = homogeneous_tol · s`, a backward-error
//! criterion at Clarabel's accuracy. A strict constraint (`≻`) must also have `λ_min > 0`
//! outright. For `E = 0` the largest `|E_ij|`
//! must be at most `eq_tol · max(max|E₀|, s)`. This is a backward-error criterion, because an
//! equality cannot be backed off into an interior.
//!
//! **Optimality.** The dual point `z` is mapped back and its PSD blocks are projected onto the
//! cone. Then `gap = Σ_k |(Aᵀz + q)_k|·|x̂_k| + |⟨z, b − A·x̂⟩|` bounds `qᵀx̂ − (−bᵀz)` from
//! above, and `−bᵀz + (Aᵀz + q)ᵀx` is a lower bound of the objective at every feasible `x`. The
//! point counts as optimal if `gap ≤ optimality_tol · max(Σ_k|q_k x̂_k|, |bᵀz|)`. Taking `x̂` for
//! the unknown optimiser makes this a check, not a proof. It does catch Clarabel's `Solved` on
//! badly scaled problems, where the dual residual is small against `‖Aᵀz‖` but not against
//! the objective.
//!
//! **Infeasibility certificate** (Clarabel's `PrimalInfeasible`): `z` with `Aᵀz = 0`, `bᵀz < 0`,
//! `z ∈ K*`. Each PSD block of `z` (mapped back to the original coordinates) is projected onto
//! the PSD cone by clipping negative eigenvalues, so `z ∈ K*` holds exactly. Then `g = Aᵀz` and
//! `β = bᵀz` are recomputed from the original data, with the user's margins. For any feasible `x`,
//! `0 ≤ ⟨z, b − A·x⟩ = β − gᵀx`, so `|gᵀx| ≥ −β`, and therefore `max_k |x_k|/ν_k ≥ R :=
//! −β / Σ_k |g_k|·ν_k`. Here `ν_k = max(1, ‖b‖∞)/‖A_{:,k}‖∞` is the natural scale of unknown `k`.
//! The certificate is accepted if `β < 0` and `R ≥ 1/certificate_tol`. It then proves that no
//! feasible point exists within `R` natural units of the origin in any coordinate.
//!
//! **Unboundedness certificate** (`DualInfeasible`): a direction `d` with `qᵀd < 0`,
//! `E_c^lin(d) ⪰ 0` and `E_e^lin(d) = 0` (the homogeneous parts). It is accepted if, after
//! normalising `qᵀd = −1`, every PSD block has `λ_min ≥ −certificate_tol · s` and every equality
//! residual is at most `certificate_tol · s`, with `s` the magnitude of `|A|·|d|` in that block.

use crate::problem::{ConstraintKind, Problem};
use crate::settings::Settings;
use crate::solve::Assembled;
use faer::{Mat, Side};

/// The outcome of checking one constraint at the returned point.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstraintCheck {
    /// Name of the constraint.
    pub name: String,
    /// Its kind.
    pub kind: ConstraintKind,
    /// The margin `m` of `E ⪰ m·I` (0 for equalities).
    pub margin: f64,
    /// `λ_min((E + Eᵀ)/2)` at the returned point (NaN for equalities).
    pub min_eigenvalue: f64,
    /// The violation: `max(0, m − λ_min)` for semidefinite constraints, `max|E_ij|` for
    /// equalities.
    pub violation: f64,
    /// The magnitude `s` of the pieces of `E` (see the module docs).
    pub scale: f64,
    /// The allowed violation: `verify_tol · u + rounding_tol · s` with `u = max(|m|, max|E₀|)`
    /// for semidefinite constraints (`homogeneous_tol · s` if `u = 0`), `eq_tol · max(max|E₀|, s)`
    /// for equalities.
    pub tolerance: f64,
    /// `violation ≤ tolerance` (and `λ_min > 0` for strict constraints).
    pub satisfied: bool,
}

/// Which certificate was checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CertificateKind {
    /// Primal infeasibility (Farkas): no point satisfies the constraints.
    Infeasibility,
    /// Dual infeasibility: an improving direction of recession.
    Unboundedness,
}

/// The outcome of checking a certificate (see the module docs for the tests).
#[derive(Debug, Clone, PartialEq)]
pub struct CertificateCheck {
    /// What the certificate claims.
    pub kind: CertificateKind,
    /// Infeasibility: `R`, no feasible point has `|x_k| < R·ν_k` for all `k`. Unboundedness: NaN.
    pub radius: f64,
    /// Infeasibility: `Σ|g_k|ν_k / (−β)`, i.e. `1/R`. Unboundedness: the worst violation relative
    /// to its scale.
    pub residual: f64,
    /// Whether the certificate passed.
    pub accepted: bool,
    /// A one-line summary of the numbers.
    pub detail: String,
}

/// The optimality check of a returned point (see the module docs). For a feasibility problem
/// (constant objective) it passes trivially.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimalityCheck {
    /// `Σ_k |(Aᵀz + q)_k|·|x̂_k|`: the dual residual of the PSD-projected dual point, weighted by
    /// the returned point.
    pub dual_residual: f64,
    /// `|⟨z, b − A·x̂⟩|`: the complementarity of the returned primal and dual points.
    pub complementarity: f64,
    /// `(dual_residual + complementarity) / max(Σ_k |q_k x̂_k|, |bᵀz|)`: a bound on the
    /// duality gap relative to the size of the objective.
    pub relative_gap: f64,
    /// `relative_gap ≤ optimality_tol`.
    pub accepted: bool,
}

/// Everything that was checked after the solve.
#[derive(Debug, Clone, PartialEq)]
pub struct Verification {
    /// One entry per constraint, in the order they were added. Empty if Clarabel returned no
    /// point (a certificate instead).
    pub constraints: Vec<ConstraintCheck>,
    /// The optimality check, if Clarabel returned a primal–dual point.
    pub optimality: Option<OptimalityCheck>,
    /// The certificate check, if Clarabel claimed infeasibility or unboundedness.
    pub certificate: Option<CertificateCheck>,
}

impl Verification {
    /// `true` if there are constraint checks and all of them passed.
    pub fn point_verified(&self) -> bool {
        !self.constraints.is_empty() && self.constraints.iter().all(|c| c.satisfied)
    }

    /// The constraint with the largest violation relative to its tolerance.
    pub fn worst(&self) -> Option<&ConstraintCheck> {
        self.constraints.iter().max_by(|a, b| ratio(a).total_cmp(&ratio(b)))
    }
}

fn ratio(c: &ConstraintCheck) -> f64 {
    if c.violation == 0.0 {
        0.0
    } else if c.tolerance == 0.0 {
        f64::INFINITY
    } else {
        c.violation / c.tolerance
    }
}

fn min_eigenvalue(m: &Mat<f64>) -> f64 {
    if m.nrows() == 0 {
        return f64::INFINITY;
    }
    match m.self_adjoint_eigenvalues(Side::Lower) {
        Ok(v) => v.first().copied().unwrap_or(f64::NAN),
        Err(_) => f64::NAN,
    }
}

/// Checks every constraint of `problem` at the point given by `values` (one matrix per variable).
pub(crate) fn check_point(problem: &Problem, values: &[Mat<f64>], settings: &Settings) -> Vec<ConstraintCheck> {
    let value = |v: &crate::expr::Var| values[v.index].as_ref();
    problem
        .constraints
        .iter()
        .map(|c| {
            let (e, scale) = c.expr.evaluate_with(value);
            let e0 = c.expr.constant.as_ref().map_or(0.0, |k| k.norm_max());
            let finite = (0..e.ncols()).all(|j| (0..e.nrows()).all(|i| e[(i, j)].is_finite()));
            match c.kind {
                ConstraintKind::Eq => {
                    let violation = if finite { e.norm_max() } else { f64::INFINITY };
                    let tolerance = settings.eq_tol * e0.max(scale);
                    ConstraintCheck {
                        name: c.name.clone(),
                        kind: c.kind,
                        margin: 0.0,
                        min_eigenvalue: f64::NAN,
                        violation,
                        scale,
                        tolerance,
                        satisfied: finite && violation <= tolerance,
                    }
                }
                ConstraintKind::Psd | ConstraintKind::Pd => {
                    let sym = Mat::from_fn(e.nrows(), e.ncols(), |i, j| 0.5 * (e[(i, j)] + e[(j, i)]));
                    let lmin = if finite { min_eigenvalue(&sym) } else { f64::NAN };
                    let unit = c.margin.abs().max(e0);
                    let tolerance = if unit > 0.0 {
                        settings.verify_tol * unit + settings.rounding_tol * scale
                    } else {
                        settings.homogeneous_tol * scale
                    };
                    let violation = if lmin.is_nan() { f64::INFINITY } else { (c.margin - lmin).max(0.0) };
                    let strict_ok = c.kind != ConstraintKind::Pd || lmin > 0.0;
                    ConstraintCheck {
                        name: c.name.clone(),
                        kind: c.kind,
                        margin: c.margin,
                        min_eigenvalue: lmin,
                        violation,
                        scale,
                        tolerance,
                        satisfied: violation <= tolerance && strict_ok,
                    }
                }
            }
        })
        .collect()
}

/// `Z` from the `svec` entries of an `n × n` block.
fn unsvec(v: &[f64], n: usize) -> Mat<f64> {
    let mut z = Mat::<f64>::zeros(n, n);
    let mut k = 0;
    for j in 0..n {
        for i in 0..=j {
            if i == j {
                z[(i, i)] = v[k];
            } else {
                let x = v[k] * std::f64::consts::FRAC_1_SQRT_2;
                z[(i, j)] = x;
                z[(j, i)] = x;
            }
            k += 1;
        }
    }
    z
}

fn svec_into(z: &Mat<f64>, out: &mut [f64]) {
    let n = z.nrows();
    let mut k = 0;
    for j in 0..n {
        for i in 0..=j {
            out[k] = if i == j { z[(i, i)] } else { (z[(i, j)] + z[(j, i)]) * std::f64::consts::FRAC_1_SQRT_2 };
            k += 1;
        }
    }
}

/// The projection of a symmetric matrix onto the PSD cone (negative eigenvalues set to 0).
fn psd_projection(z: &Mat<f64>) -> Option<Mat<f64>> {
    let evd = z.self_adjoint_eigen(Side::Lower).ok()?;
    let u = evd.U();
    let s = evd.S().column_vector();
    let n = z.nrows();
    let mut scaled = u.to_owned();
    for j in 0..n {
        let l = s[j].max(0.0);
        for i in 0..n {
            scaled[(i, j)] *= l;
        }
    }
    Some(&scaled * u.transpose())
}

/// Projects every PSD block of the dual vector `z` onto the PSD cone (`None` if an
/// eigendecomposition fails).
fn project_dual(data: &Assembled, z: &[f64]) -> Option<Vec<f64>> {
    let mut zp = z.to_vec();
    for cone in &data.cones {
        if let Some(n) = cone.psd {
            let block = &z[cone.offset..cone.offset + cone.len];
            let p = psd_projection(&unsvec(block, n))?;
            svec_into(&p, &mut zp[cone.offset..cone.offset + cone.len]);
        }
    }
    Some(zp)
}

/// Checks the optimality of the primal point `x` with the dual point `z` (both original
/// coordinates) for the cost `q` (see the module docs).
pub(crate) fn check_optimality(
    data: &Assembled,
    x: &[f64],
    z: &[f64],
    q: &[f64],
    settings: &Settings,
) -> OptimalityCheck {
    if q.iter().all(|&v| v == 0.0) {
        // a feasibility problem: every feasible point is optimal
        return OptimalityCheck { dual_residual: 0.0, complementarity: 0.0, relative_gap: 0.0, accepted: true };
    }
    let fail = OptimalityCheck {
        dual_residual: f64::INFINITY,
        complementarity: f64::INFINITY,
        relative_gap: f64::INFINITY,
        accepted: false,
    };
    let Some(zp) = project_dual(data, z) else { return fail };
    let mut s = data.b_user.clone();
    let mut dual_residual = 0.0;
    let mut objective_size = 0.0;
    for k in 0..data.n {
        let mut r = q[k];
        for p in data.colptr[k]..data.colptr[k + 1] {
            r += data.nzval[p] * zp[data.rowval[p]];
            s[data.rowval[p]] -= data.nzval[p] * x[k];
        }
        dual_residual += (r * x[k]).abs();
        objective_size += (q[k] * x[k]).abs();
    }
    let complementarity: f64 = zp.iter().zip(&s).map(|(a, b)| a * b).sum::<f64>().abs();
    let bz: f64 = data.b_user.iter().zip(&zp).map(|(a, b)| a * b).sum();
    let denom = objective_size.max(bz.abs());
    let gap = dual_residual + complementarity;
    let relative_gap = if gap == 0.0 {
        0.0
    } else if denom > 0.0 {
        gap / denom
    } else {
        f64::INFINITY
    };
    let relative_gap = if relative_gap.is_nan() { f64::INFINITY } else { relative_gap };
    OptimalityCheck { dual_residual, complementarity, relative_gap, accepted: relative_gap <= settings.optimality_tol }
}

/// Checks a primal infeasibility certificate `z` (original coordinates, one entry per row of
/// `data`) against the original data with the user's margins.
pub(crate) fn check_infeasibility(data: &Assembled, z: &[f64], settings: &Settings) -> CertificateCheck {
    let Some(zp) = project_dual(data, z) else {
        return CertificateCheck {
            kind: CertificateKind::Infeasibility,
            radius: 0.0,
            residual: f64::INFINITY,
            accepted: false,
            detail: "the eigenvalue decomposition of the certificate failed".into(),
        };
    };
    let beta: f64 = data.b_user.iter().zip(&zp).map(|(b, z)| b * z).sum();
    let bnorm = data.b_user.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1.0);
    let mut weighted = 0.0;
    for k in 0..data.n {
        let (mut g, mut colmax) = (0.0, 0.0f64);
        for p in data.colptr[k]..data.colptr[k + 1] {
            g += data.nzval[p] * zp[data.rowval[p]];
            colmax = colmax.max(data.nzval[p].abs());
        }
        if colmax > 0.0 {
            weighted += g.abs() * bnorm / colmax;
        }
    }
    let finite = beta.is_finite() && weighted.is_finite();
    let radius = if finite && beta < 0.0 { if weighted > 0.0 { -beta / weighted } else { f64::INFINITY } } else { 0.0 };
    let accepted = finite && beta < 0.0 && radius >= 1.0 / settings.certificate_tol;
    CertificateCheck {
        kind: CertificateKind::Infeasibility,
        radius,
        residual: if radius > 0.0 { 1.0 / radius } else { f64::INFINITY },
        accepted,
        detail: format!(
            "bᵀz = {beta:.3e} (must be < 0), Σ|(Aᵀz)_k|·ν_k = {weighted:.3e}: no feasible point with |x_k| < {radius:.3e}·ν_k \
             (needs ≥ {:.1e})",
            1.0 / settings.certificate_tol
        ),
    }
}

/// Checks an unboundedness certificate `d` (original coordinates) against the cost `q`.
pub(crate) fn check_unboundedness(data: &Assembled, d: &[f64], q: &[f64], settings: &Settings) -> CertificateCheck {
    let qd: f64 = q.iter().zip(d).map(|(a, b)| a * b).sum();
    let fail = |detail: String| CertificateCheck {
        kind: CertificateKind::Unboundedness,
        radius: f64::NAN,
        residual: f64::INFINITY,
        accepted: false,
        detail,
    };
    if !(qd.is_finite() && qd < 0.0) {
        return fail(format!("qᵀd = {qd:.3e} is not negative"));
    }
    let d: Vec<f64> = d.iter().map(|v| v / -qd).collect();
    let mut ad = vec![0.0; data.m];
    let mut mag = vec![0.0; data.m];
    for k in 0..data.n {
        for p in data.colptr[k]..data.colptr[k + 1] {
            ad[data.rowval[p]] += data.nzval[p] * d[k];
            mag[data.rowval[p]] += (data.nzval[p] * d[k]).abs();
        }
    }
    let mut worst = 0.0f64;
    for cone in &data.cones {
        let rows = cone.offset..cone.offset + cone.len;
        let scale = mag[rows.clone()].iter().fold(0.0f64, |a, &v| a.max(v));
        let violation = match cone.psd {
            // s = −A·d must be PSD
            Some(n) => {
                let neg: Vec<f64> = ad[rows].iter().map(|v| -v).collect();
                (-min_eigenvalue(&unsvec(&neg, n))).max(0.0)
            }
            None => ad[rows].iter().fold(0.0f64, |a, &v| a.max(v.abs())),
        };
        let rel = if violation == 0.0 {
            0.0
        } else if scale > 0.0 {
            violation / scale
        } else {
            f64::INFINITY
        };
        worst = worst.max(if rel.is_nan() { f64::INFINITY } else { rel });
    }
    let accepted = worst <= settings.certificate_tol;
    CertificateCheck {
        kind: CertificateKind::Unboundedness,
        radius: f64::NAN,
        residual: worst,
        accepted,
        detail: format!(
            "direction with qᵀd = −1 violates its homogeneous constraints by {worst:.3e} relative (needs ≤ {:.1e})",
            settings.certificate_tol
        ),
    }
}
