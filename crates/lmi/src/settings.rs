//! Solver settings.

use crate::error::{LmiError, Result};

/// Settings of [`crate::Problem::solve`]: Clarabel's stopping rules, the rescaling, and the
/// tolerances of the a-posteriori verification.
///
/// `Settings::default()` is the documented configuration. Struct-update syntax changes a field:
/// `Settings { verbose: true, ..Settings::default() }`.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Clarabel's iteration limit. Default `200`.
    pub max_iter: u32,
    /// Clarabel's wall-clock limit in seconds. Default `f64::INFINITY` (none).
    pub time_limit: f64,
    /// Print Clarabel's iteration log to stdout. Default `false`.
    pub verbose: bool,
    /// Clarabel's absolute duality-gap tolerance (on the rescaled problem). Default `1e-10`,
    /// tighter than Clarabel's own `1e-8`: at `1e-8` the thesis-shaped LMIs with `H₂ ≈ 1e-3`
    /// often end only [`crate::Status::Feasible`], because the optimality check in the original
    /// coordinates is stricter than Clarabel's check in the scaled ones.
    pub tol_gap_abs: f64,
    /// Clarabel's relative duality-gap tolerance. Default `1e-10`.
    pub tol_gap_rel: f64,
    /// Clarabel's primal/dual feasibility tolerance (on the rescaled problem). Default `1e-10`.
    pub tol_feas: f64,
    /// Clarabel's absolute infeasibility-detection tolerance. Default `1e-8`.
    pub tol_infeas_abs: f64,
    /// Clarabel's relative infeasibility-detection tolerance. Default `1e-8`.
    pub tol_infeas_rel: f64,
    /// Rescale the problem before the solve (diagonal congruence of every semidefinite block,
    /// row scaling of equalities, column scaling of the unknowns, objective scaling; see
    /// [`crate::scaling`]). Default `true`.
    pub rescale: bool,
    /// Number of equilibration sweeps of the rescaling. Default `15`.
    pub rescale_iterations: u32,
    /// With `rescale`, how many times a solve that did not end verified optimal is repeated with
    /// the unknowns rescaled by the magnitudes of the previous point (see
    /// [`crate::scaling`]). Default `3`.
    pub refine_passes: u32,
    /// Also let Clarabel run its own (cone-uniform) equilibration. Default `true`.
    pub clarabel_equilibration: bool,
    /// Slack of the verification of semidefinite constraints, relative to the constraint's data
    /// scale `u = max(|m|, max|E₀|)`. `E ⪰ m·I` counts as satisfied if
    /// `λ_min(sym E) ≥ m − (verify_tol · u + rounding_tol · s)`, where `s = max|E₀| + Σ_t max|term_t|`
    /// is the magnitude of the pieces that add up to `E` at the returned point. Default `1e-9`.
    pub verify_tol: f64,
    /// Rounding allowance of the verification, relative to the magnitude `s` of the pieces of
    /// `E`. The error with which `E` itself can be computed in f64 (≈ n·ε·s) is far below
    /// `rounding_tol · s`. Default `1e-12`.
    pub rounding_tol: f64,
    /// Slack for homogeneous semidefinite constraints (`m = 0` and `E₀ = 0`, such as
    /// `μ·I − HᵀPH ⪰ 0`). They have no data scale of their own, so the slack is
    /// `homogeneous_tol · s`, a backward-error criterion at the level of Clarabel's accuracy.
    /// Default `1e-8`.
    pub homogeneous_tol: f64,
    /// Tolerance of equality constraints: `max|E_ij| ≤ eq_tol · max(max|E₀|, s)`. An equality
    /// cannot be backed off into a strict interior, so this is of the order of Clarabel's own
    /// accuracy (a backward-error criterion). Default `1e-8`.
    pub eq_tol: f64,
    /// Safety offset of the solve: Clarabel is asked for `E ⪰ (m + margin_backoff·|m|)·I`, so
    /// that its `tol_feas`-sized residual does not push the returned point below the margin that
    /// the user asked for. A refinement pass after a failed verification raises the offset of each
    /// violated constraint to twice its violation. Verification always uses the user's margin `m`.
    /// Default `1e-7`.
    pub margin_backoff: f64,
    /// Acceptance threshold of the optimality check (see [`crate::OptimalityCheck`]): the
    /// duality gap at the returned point, bounded with the PSD-projected dual point in the
    /// original coordinates, relative to the size of the objective. Default `1e-6`.
    pub optimality_tol: f64,
    /// Acceptance threshold of Clarabel's infeasibility (and unboundedness) certificates, checked
    /// independently in the original coordinates (see [`crate::CertificateCheck`]). An
    /// infeasibility certificate is accepted if it proves that no feasible point lies within
    /// `1/certificate_tol` natural units of the origin in every coordinate. Default `1e-8`: a
    /// "feasible" point farther out than that could not be confirmed in f64 anyway, because its
    /// constraints would cancel pieces about `1e8` times larger than their margins.
    pub certificate_tol: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_iter: 200,
            time_limit: f64::INFINITY,
            verbose: false,
            tol_gap_abs: 1e-10,
            tol_gap_rel: 1e-10,
            tol_feas: 1e-10,
            tol_infeas_abs: 1e-8,
            tol_infeas_rel: 1e-8,
            rescale: true,
            rescale_iterations: 15,
            refine_passes: 3,
            clarabel_equilibration: true,
            verify_tol: 1e-9,
            rounding_tol: 1e-12,
            homogeneous_tol: 1e-8,
            eq_tol: 1e-8,
            margin_backoff: 1e-7,
            optimality_tol: 1e-6,
            certificate_tol: 1e-8,
        }
    }
}

impl Settings {
    /// Checks that every tolerance is positive and finite (the time limit may be `∞`) and that
    /// the backoff is non-negative.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("tol_gap_abs", self.tol_gap_abs),
            ("tol_gap_rel", self.tol_gap_rel),
            ("tol_feas", self.tol_feas),
            ("tol_infeas_abs", self.tol_infeas_abs),
            ("tol_infeas_rel", self.tol_infeas_rel),
            ("verify_tol", self.verify_tol),
            ("rounding_tol", self.rounding_tol),
            ("homogeneous_tol", self.homogeneous_tol),
            ("eq_tol", self.eq_tol),
            ("optimality_tol", self.optimality_tol),
            ("certificate_tol", self.certificate_tol),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(LmiError::InvalidArgument {
                    name: format!("Settings::{name}"),
                    reason: format!("{v} is not a positive finite number"),
                });
            }
        }
        if !(self.margin_backoff.is_finite() && self.margin_backoff >= 0.0) {
            return Err(LmiError::InvalidArgument {
                name: "Settings::margin_backoff".into(),
                reason: format!("{} is not a non-negative finite number", self.margin_backoff),
            });
        }
        if self.time_limit.is_nan() || self.time_limit <= 0.0 {
            return Err(LmiError::InvalidArgument {
                name: "Settings::time_limit".into(),
                reason: format!("{} is not positive", self.time_limit),
            });
        }
        if self.max_iter == 0 {
            return Err(LmiError::InvalidArgument {
                name: "Settings::max_iter".into(),
                reason: "must be at least 1".into(),
            });
        }
        Ok(())
    }
}
