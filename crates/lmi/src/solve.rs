//! Solving: assembly of Clarabel's standard form, rescaling, the solve, mapping back, verification.

use crate::compile::BlockKind;
use crate::error::{LmiError, Result};
use crate::expr::{Expr, Var};
use crate::problem::{ConstraintId, ConstraintKind, Problem, Sense};
use crate::scaling::{RowInfo, Scaling};
use crate::settings::Settings;
use crate::verify::{
    CertificateCheck, CertificateKind, ConstraintCheck, Verification, check_infeasibility, check_optimality,
    check_point, check_unboundedness,
};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SupportedConeT};
use faer::Mat;
use std::time::Instant;

/// Clarabel's termination status (re-exported from `clarabel::solver::SolverStatus`).
pub use clarabel::solver::SolverStatus as ClarabelStatus;

/// The verified outcome of a solve.
///
/// Modelled on Clarabel's `SolverStatus`, but set only after this crate's own checks (see
/// [`crate::verify`]). A point that violates a constraint is never reported as `Optimal` or
/// `Feasible`.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    /// Clarabel converged to full accuracy (`Solved`) and every constraint holds at the returned
    /// point within the verification tolerance.
    Optimal,
    /// Every constraint holds at the returned point, but Clarabel did not certify optimality
    /// (reduced accuracy, iteration or time limit, numerical trouble): a valid, possibly
    /// sub-optimal point.
    Feasible {
        /// Why optimality is not confirmed.
        reason: String,
    },
    /// No point satisfies the constraints. Either Clarabel's infeasibility certificate passed
    /// the independent check, which proves that no feasible point lies within
    /// [`crate::CertificateCheck::radius`] `≥ 1/certificate_tol` natural units of the origin, or
    /// the problem has no unknowns and a constant constraint is violated.
    Infeasible,
    /// Clarabel's dual-infeasibility certificate passed the check: there is a direction of
    /// recession along which the objective decreases without bound, so the problem is unbounded
    /// if it is feasible at all.
    Unbounded,
    /// Nothing could be confirmed: the returned point violates a constraint, or a claimed
    /// certificate failed its check, or Clarabel failed.
    NumericallyUncertain {
        /// What failed, with the numbers.
        reason: String,
    },
}

impl Status {
    /// `true` for [`Status::Optimal`].
    pub fn is_optimal(&self) -> bool {
        matches!(self, Status::Optimal)
    }
    /// `true` for [`Status::Optimal`] and [`Status::Feasible`]: the returned point satisfies
    /// every constraint.
    pub fn has_verified_point(&self) -> bool {
        matches!(self, Status::Optimal | Status::Feasible { .. })
    }
}

/// What Clarabel reported, and the sizes and timings of the solve.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverInfo {
    /// Clarabel's own status (`Unsolved` if Clarabel was not called because the problem is
    /// trivial).
    pub clarabel_status: ClarabelStatus,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Clarabel's primal objective, mapped back to the user's objective (sense and constant
    /// included).
    pub primal_objective: f64,
    /// Clarabel's dual objective, mapped back likewise.
    pub dual_objective: f64,
    /// Clarabel's primal residual (on the problem it saw, i.e. rescaled).
    pub primal_residual: f64,
    /// Clarabel's dual residual (rescaled).
    pub dual_residual: f64,
    /// Whether this crate's rescaling was applied.
    pub rescaled: bool,
    /// Smallest and largest rescaling factor (row and column) of the reported solve, `(1, 1)`
    /// without rescaling.
    pub scaling_range: (f64, f64),
    /// Number of Clarabel solves (1, plus the refinement passes that were needed).
    pub solves: u32,
    /// Scalar unknowns (columns of `A`).
    pub n_unknowns: usize,
    /// Constraint rows (`svec` entries and equations).
    pub n_rows: usize,
    /// Non-zero coefficients of `A`.
    pub nnz: usize,
    /// Seconds spent inside Clarabel (setup and iterations, all solves).
    pub clarabel_time: f64,
    /// Seconds for the whole [`Problem::solve`] call (assembly, scaling, Clarabel,
    /// verification).
    pub total_time: f64,
}

/// The result of [`Problem::solve`]: a verified status, the point, and the checks.
#[derive(Debug, Clone)]
pub struct Solution {
    /// The verified status.
    pub status: Status,
    /// The objective recomputed from the returned variable values (in the user's sense;
    /// 0 for a feasibility problem; NaN when there is no point, i.e. for `Infeasible`/`Unbounded`).
    pub objective: f64,
    /// The checks behind `status`.
    pub verification: Verification,
    /// Clarabel's report and timings.
    pub info: SolverInfo,
    problem: u64,
    vars: Vec<Var>,
    values: Vec<Mat<f64>>,
}

impl Solution {
    /// The value of a variable (NaN-filled for `Infeasible`/`Unbounded`).
    pub fn value(&self, v: &Var) -> Result<&Mat<f64>> {
        if v.problem != self.problem {
            return Err(LmiError::ForeignVariable { variable: v.name.to_string() });
        }
        Ok(&self.values[v.index])
    }

    /// The value of the variable with the given name.
    pub fn value_by_name(&self, name: &str) -> Option<&Mat<f64>> {
        self.vars.iter().position(|v| &*v.name == name).map(|i| &self.values[i])
    }

    /// The value of an expression at the returned point.
    pub fn evaluate(&self, e: &Expr) -> Result<Mat<f64>> {
        e.validate(self.problem, "the evaluated expression")?;
        Ok(e.evaluate_with(|v| self.values[v.index].as_ref()).0)
    }

    /// The check of one constraint.
    pub fn check(&self, id: ConstraintId) -> Option<&ConstraintCheck> {
        self.verification.constraints.get(id.0)
    }
}

/// One cone of the assembled problem.
#[derive(Debug, Clone)]
pub(crate) struct ConeInfo {
    pub(crate) offset: usize,
    pub(crate) len: usize,
    /// `Some(n)` for an `n × n` PSD cone, `None` for a zero cone.
    pub(crate) psd: Option<usize>,
}

/// Clarabel's standard form `A·x + s = b, s ∈ K` of a problem, original coordinates.
#[derive(Debug, Clone)]
pub(crate) struct Assembled {
    pub(crate) n: usize,
    pub(crate) m: usize,
    pub(crate) colptr: Vec<usize>,
    pub(crate) rowval: Vec<usize>,
    pub(crate) nzval: Vec<f64>,
    /// `b` with the user's margins.
    pub(crate) b_user: Vec<f64>,
    /// For each row: the constraint whose margin it carries (diagonal `svec` entries of
    /// semidefinite blocks), if any.
    pub(crate) margin_row: Vec<Option<usize>>,
    /// The initial backoff of each constraint (0 for equalities).
    pub(crate) backoff: Vec<f64>,
    pub(crate) cones: Vec<ConeInfo>,
    pub(crate) rows: Vec<RowInfo>,
    pub(crate) psd_sizes: Vec<usize>,
}

fn assemble(problem: &Problem, settings: &Settings) -> Assembled {
    let n = problem.n_scalars;
    let mut b_user = Vec::new();
    let mut margin_row = Vec::new();
    let mut backoffs = Vec::new();
    let mut rows = Vec::new();
    let mut cones = Vec::new();
    let mut psd_sizes = Vec::new();
    // per constraint: local row → global row (None: dropped), and the sign of A
    let mut maps: Vec<(Vec<Option<usize>>, f64)> = Vec::with_capacity(problem.constraints.len());
    for (ci, c) in problem.constraints.iter().enumerate() {
        let blk = &c.block;
        let offset = b_user.len();
        match blk.kind {
            BlockKind::Psd { n: size } => {
                // s = svec(E₀ − m·I) + Σ x_k svec(E_k)  ⇒  A = −svec(E_k), b = svec(E₀ − m·I)
                backoffs.push(settings.margin_backoff * c.margin.abs());
                let block = psd_sizes.len() as u32;
                let mut idx = 0;
                for j in 0..size {
                    for i in 0..=j {
                        let v = blk.constant[idx];
                        if i == j {
                            b_user.push(v - c.margin);
                            margin_row.push(Some(ci));
                        } else {
                            b_user.push(v);
                            margin_row.push(None);
                        }
                        rows.push(RowInfo::Psd { block, i: i as u32, j: j as u32 });
                        idx += 1;
                    }
                }
                psd_sizes.push(size);
                cones.push(ConeInfo { offset, len: blk.n_rows, psd: Some(size) });
                maps.push(((0..blk.n_rows).map(|r| Some(offset + r)).collect(), -1.0));
            }
            BlockKind::Eq => {
                // E₀ + Σ x_k E_k = 0  ⇒  A = E_k, b = −E₀, s ∈ {0}
                let mut used = vec![false; blk.n_rows];
                for col in &blk.cols {
                    for &r in &col.rows {
                        used[r as usize] = true;
                    }
                }
                let mut map = vec![None; blk.n_rows];
                for r in 0..blk.n_rows {
                    if used[r] || blk.constant[r] != 0.0 {
                        map[r] = Some(b_user.len());
                        b_user.push(-blk.constant[r]);
                        margin_row.push(None);
                        rows.push(RowInfo::Eq);
                    }
                }
                backoffs.push(0.0);
                let len = b_user.len() - offset;
                if len > 0 {
                    cones.push(ConeInfo { offset, len, psd: None });
                }
                maps.push((map, 1.0));
            }
        }
    }
    let m = b_user.len();
    let mut counts = vec![0usize; n + 1];
    for (c, (map, _)) in problem.constraints.iter().zip(&maps) {
        for col in &c.block.cols {
            counts[col.index + 1] += col.rows.iter().filter(|&&r| map[r as usize].is_some()).count();
        }
    }
    for k in 0..n {
        counts[k + 1] += counts[k];
    }
    let colptr = counts;
    let nnz = colptr[n];
    let mut next = colptr.clone();
    let mut rowval = vec![0usize; nnz];
    let mut nzval = vec![0.0; nnz];
    for (c, (map, sign)) in problem.constraints.iter().zip(&maps) {
        for col in &c.block.cols {
            for (&r, &v) in col.rows.iter().zip(&col.vals) {
                if let Some(g) = map[r as usize] {
                    let p = next[col.index];
                    rowval[p] = g;
                    nzval[p] = sign * v;
                    next[col.index] += 1;
                }
            }
        }
    }
    Assembled { n, m, colptr, rowval, nzval, b_user, margin_row, backoff: backoffs, cones, rows, psd_sizes }
}

/// One Clarabel solve of the assembled problem under one scaling, with its verification.
struct Attempt {
    status: Status,
    values: Vec<Mat<f64>>,
    verification: Verification,
    /// The primal point in original coordinates, if Clarabel returned one (not a certificate).
    x: Option<Vec<f64>>,
    clarabel_status: ClarabelStatus,
    iterations: u32,
    primal_objective: f64,
    dual_objective: f64,
    primal_residual: f64,
    dual_residual: f64,
    scaling_range: (f64, f64),
    clarabel_time: f64,
}

impl Attempt {
    /// Preference order when several attempts are made: a verified optimum, then a verified
    /// point (lower objective first), then a verified certificate, then nothing.
    fn rank(&self) -> u8 {
        match self.status {
            Status::Optimal => 4,
            Status::Feasible { .. } => 3,
            Status::Infeasible | Status::Unbounded => 2,
            Status::NumericallyUncertain { .. } => 1,
        }
    }
}

fn values_from(problem: &Problem, x: &[f64]) -> Vec<Mat<f64>> {
    problem.vars.iter().map(|v| v.assemble(&x[v.offset..v.offset + v.n_scalars()])).collect()
}

fn nan_values(problem: &Problem) -> Vec<Mat<f64>> {
    problem.vars.iter().map(|v| Mat::from_fn(v.rows, v.cols, |_, _| f64::NAN)).collect()
}

impl Problem {
    fn user_objective(&self, values: &[Mat<f64>]) -> f64 {
        match &self.objective {
            None => 0.0,
            Some(o) => o.function.evaluate_with(|v: &Var| values[v.index].as_ref()),
        }
    }

    fn to_user_sense(&self, min_value: f64) -> f64 {
        match self.objective.as_ref().map(|o| o.sense) {
            Some(Sense::Maximize) => -min_value,
            _ => min_value,
        }
    }

    /// Solves the problem with Clarabel and verifies the result (see the crate docs for the
    /// pipeline and [`crate::verify`] for the checks).
    ///
    /// With [`Settings::rescale`], a solve that does not end verified optimal is repeated up to
    /// [`Settings::refine_passes`] times. Each repeat rescales the unknowns by the magnitudes of
    /// the previous point (see [`crate::scaling`]); the best verified result is returned.
    ///
    /// Returns `Err` only for invalid settings or if Clarabel rejects the data. Infeasibility,
    /// unboundedness and numerical trouble are reported through [`Solution::status`].
    pub fn solve(&self, settings: &Settings) -> Result<Solution> {
        settings.validate()?;
        crate::lapack::link_symbols();
        let start = Instant::now();
        let data = assemble(self, settings);
        let (q, q0) = self.cost();
        let mut info = SolverInfo {
            clarabel_status: ClarabelStatus::Unsolved,
            iterations: 0,
            primal_objective: f64::NAN,
            dual_objective: f64::NAN,
            primal_residual: f64::NAN,
            dual_residual: f64::NAN,
            rescaled: false,
            scaling_range: (1.0, 1.0),
            solves: 0,
            n_unknowns: data.n,
            n_rows: data.m,
            nnz: data.nzval.len(),
            clarabel_time: 0.0,
            total_time: 0.0,
        };
        let finish = |status: Status, values: Vec<Mat<f64>>, verification: Verification, mut info: SolverInfo| {
            let objective = if matches!(status, Status::Infeasible | Status::Unbounded) {
                f64::NAN
            } else {
                self.user_objective(&values)
            };
            info.total_time = start.elapsed().as_secs_f64();
            Solution { status, objective, verification, info, problem: self.id, vars: self.vars.clone(), values }
        };

        // Trivial problems: nothing to optimise over, or nothing to satisfy.
        if data.n == 0 || data.m == 0 {
            let unbounded = q.iter().any(|&v| v != 0.0);
            let x = vec![0.0; data.n];
            let values = values_from(self, &x);
            let checks = check_point(self, &values, settings);
            let ok = checks.iter().all(|c| c.satisfied);
            let (status, certificate) = if data.n > 0 && unbounded {
                let cert = CertificateCheck {
                    kind: CertificateKind::Unboundedness,
                    radius: f64::NAN,
                    residual: 0.0,
                    accepted: true,
                    detail: "no constraint involves the unknowns, and the objective is not constant".into(),
                };
                (Status::Unbounded, Some(cert))
            } else if ok {
                (Status::Optimal, None)
            } else {
                (Status::Infeasible, None)
            };
            let values = if status == Status::Unbounded { nan_values(self) } else { values };
            let verification = Verification { constraints: checks, optimality: None, certificate };
            return Ok(finish(status, values, verification, info));
        }

        let first = if settings.rescale {
            Scaling::equilibrate(
                &data.colptr,
                &data.rowval,
                &data.nzval,
                &data.rows,
                &data.psd_sizes,
                &q,
                settings.rescale_iterations,
            )
        } else {
            Scaling::identity(data.m, data.n)
        };
        info.rescaled = settings.rescale;
        let mut backoff = data.backoff.clone();
        let mut best = self.attempt(&data, &q, q0, &first, &backoff, settings)?;
        let mut last_checks = best.verification.constraints.clone();
        let mut last_x = best.x.clone();
        info.solves = 1;
        info.clarabel_time = best.clarabel_time;
        if settings.rescale {
            for pass in 0..settings.refine_passes {
                if best.status.is_optimal() {
                    break;
                }
                let Some(x) = last_x.as_ref() else { break };
                // From the third refinement on (the first two already ran on solution-based
                // scalings), a semidefinite constraint the last point violated is tightened by
                // twice the violation, which moves the next point inside.
                for (ci, chk) in last_checks.iter().enumerate() {
                    if pass > 1 && chk.kind != ConstraintKind::Eq && !chk.satisfied && chk.violation.is_finite() {
                        backoff[ci] = backoff[ci].max(2.0 * chk.violation);
                    }
                }
                let scaling = Scaling::from_point(
                    &self.vars,
                    x,
                    &first.col,
                    &data.colptr,
                    &data.rowval,
                    &data.nzval,
                    &data.rows,
                    &data.psd_sizes,
                    &q,
                    settings.rescale_iterations,
                );
                let next = self.attempt(&data, &q, q0, &scaling, &backoff, settings)?;
                info.solves += 1;
                info.clarabel_time += next.clarabel_time;
                if next.x.is_some() {
                    last_x = next.x.clone();
                    last_checks = next.verification.constraints.clone();
                }
                let better = next.rank() > best.rank()
                    || (next.rank() == best.rank()
                        && next.rank() == 3
                        && self.to_user_sense(self.user_objective(&next.values))
                            < self.to_user_sense(self.user_objective(&best.values)));
                if better {
                    best = next;
                }
            }
        }
        info.clarabel_status = best.clarabel_status;
        info.iterations = best.iterations;
        info.primal_objective = best.primal_objective;
        info.dual_objective = best.dual_objective;
        info.primal_residual = best.primal_residual;
        info.dual_residual = best.dual_residual;
        info.scaling_range = best.scaling_range;
        Ok(finish(best.status, best.values, best.verification, info))
    }

    /// One Clarabel solve under `scaling`, mapped back and verified.
    fn attempt(
        &self,
        data: &Assembled,
        q: &[f64],
        q0: f64,
        scaling: &Scaling,
        backoff: &[f64],
        settings: &Settings,
    ) -> Result<Attempt> {
        let mut nz_s = data.nzval.clone();
        for k in 0..data.n {
            for p in data.colptr[k]..data.colptr[k + 1] {
                nz_s[p] *= scaling.row[data.rowval[p]] * scaling.col[k];
            }
        }
        // b with every margin raised by its backoff, then scaled
        let b_s: Vec<f64> = (0..data.m)
            .map(|r| (data.b_user[r] - data.margin_row[r].map_or(0.0, |c| backoff[c])) * scaling.row[r])
            .collect();
        let q_s: Vec<f64> = q.iter().zip(&scaling.col).map(|(v, s)| v * s * scaling.objective).collect();
        let a = CscMatrix::new(data.m, data.n, data.colptr.clone(), data.rowval.clone(), nz_s);
        let p = CscMatrix::<f64>::zeros((data.n, data.n));
        let cones: Vec<SupportedConeT<f64>> = data
            .cones
            .iter()
            .map(|c| match c.psd {
                Some(n) => SupportedConeT::PSDTriangleConeT(n),
                None => SupportedConeT::ZeroConeT(c.len),
            })
            .collect();
        let clarabel_settings = DefaultSettingsBuilder::default()
            .max_iter(settings.max_iter)
            .time_limit(settings.time_limit)
            .verbose(settings.verbose)
            .tol_gap_abs(settings.tol_gap_abs)
            .tol_gap_rel(settings.tol_gap_rel)
            .tol_feas(settings.tol_feas)
            .tol_infeas_abs(settings.tol_infeas_abs)
            .tol_infeas_rel(settings.tol_infeas_rel)
            .equilibrate_enable(settings.clarabel_equilibration)
            .build()
            .map_err(|e| LmiError::Solver(format!("settings: {e}")))?;
        let clarabel_start = Instant::now();
        let mut solver = DefaultSolver::new(&p, &q_s, &a, &b_s, &cones, clarabel_settings)
            .map_err(|e| LmiError::Solver(e.to_string()))?;
        solver.solve();
        let clarabel_time = clarabel_start.elapsed().as_secs_f64();
        let sol = &solver.solution;

        // back to the original coordinates: x = Σ·y, z = R·z_y/ω
        let x: Vec<f64> = sol.x.iter().zip(&scaling.col).map(|(y, s)| y * s).collect();
        let z: Vec<f64> = sol.z.iter().zip(&scaling.row).map(|(zy, r)| zy * r / scaling.objective).collect();

        use ClarabelStatus as C;
        let status_name = format!("{:?}", sol.status);
        let (status, values, verification, x_out) = match sol.status {
            C::PrimalInfeasible | C::AlmostPrimalInfeasible => {
                certified(Status::Infeasible, check_infeasibility(data, &z, settings), &status_name, nan_values(self))
            }
            C::DualInfeasible | C::AlmostDualInfeasible => {
                certified(Status::Unbounded, check_unboundedness(data, &x, q, settings), &status_name, nan_values(self))
            }
            other => {
                let values = values_from(self, &x);
                let checks = check_point(self, &values, settings);
                let optimality = check_optimality(data, &x, &z, q, settings);
                let verification =
                    Verification { constraints: checks, optimality: Some(optimality.clone()), certificate: None };
                let status = if verification.point_verified() {
                    if other == C::Solved && optimality.accepted {
                        Status::Optimal
                    } else if other == C::Solved {
                        Status::Feasible {
                            reason: format!(
                                "Clarabel reported Solved and every constraint holds at the returned point, but the \
                                 duality gap bound in the original coordinates is {:.3e} of the objective (needs ≤ {:.1e})",
                                optimality.relative_gap, settings.optimality_tol
                            ),
                        }
                    } else {
                        Status::Feasible {
                            reason: format!(
                                "Clarabel stopped with {status_name} after {} iterations; every constraint holds at the \
                                 returned point, but optimality is not certified",
                                sol.iterations
                            ),
                        }
                    }
                } else {
                    let worst = verification.worst().map_or_else(String::new, describe_violation);
                    Status::NumericallyUncertain {
                        reason: format!(
                            "Clarabel reported {status_name}, but the returned point fails verification: {worst}"
                        ),
                    }
                };
                let finite = x.iter().all(|v| v.is_finite());
                (status, values, verification, finite.then_some(x))
            }
        };
        Ok(Attempt {
            status,
            values,
            verification,
            x: x_out,
            clarabel_status: sol.status,
            iterations: sol.iterations,
            primal_objective: self.to_user_sense(sol.obj_val / scaling.objective + q0),
            dual_objective: self.to_user_sense(sol.obj_val_dual / scaling.objective + q0),
            primal_residual: sol.r_prim,
            dual_residual: sol.r_dual,
            scaling_range: scaling.range(),
            clarabel_time,
        })
    }
}

/// The outcome of a claimed infeasibility or unboundedness certificate: `claimed` if it passed
/// its independent check, otherwise numerically uncertain with the check's detail.
fn certified(
    claimed: Status,
    cert: CertificateCheck,
    status_name: &str,
    values: Vec<Mat<f64>>,
) -> (Status, Vec<Mat<f64>>, Verification, Option<Vec<f64>>) {
    let status = if cert.accepted {
        claimed
    } else {
        Status::NumericallyUncertain {
            reason: format!("Clarabel reported {status_name}, but its certificate failed the check: {}", cert.detail),
        }
    };
    (status, values, Verification { constraints: vec![], optimality: None, certificate: Some(cert) }, None)
}

fn describe_violation(c: &ConstraintCheck) -> String {
    match c.kind {
        ConstraintKind::Eq => format!(
            "equality '{}' has residual {:.3e} > tolerance {:.3e} (scale {:.3e})",
            c.name, c.violation, c.tolerance, c.scale
        ),
        _ => format!(
            "'{}' has λ_min = {:.6e} < margin {:.6e} − tolerance {:.3e} (scale {:.3e})",
            c.name, c.min_eigenvalue, c.margin, c.tolerance, c.scale
        ),
    }
}
