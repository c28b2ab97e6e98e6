//! The semidefinite program: variables, constraints and the objective.

use crate::compile::{Block, compile_eq, compile_objective, compile_psd};
use crate::error::{LmiError, Result};
use crate::expr::{Expr, LinearFunction, Var, VarKind};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

static NEXT_PROBLEM: AtomicU64 = AtomicU64::new(1);

/// The kind of a constraint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ConstraintKind {
    /// `E ⪰ margin·I` (any finite margin).
    Psd,
    /// `E ≻ 0`, imposed as `E ⪰ margin·I` with `margin > 0`. Verification also requires
    /// `λ_min(E) > 0` outright.
    Pd,
    /// `E = 0` (every entry).
    Eq,
}

/// Handle of a constraint; index into [`crate::Verification::constraints`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ConstraintId(pub usize);

/// Whether the objective is minimised or maximised.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sense {
    /// minimise `f`
    Minimize,
    /// maximise `f`
    Maximize,
}

#[derive(Debug, Clone)]
pub(crate) struct Constraint {
    pub(crate) name: String,
    pub(crate) kind: ConstraintKind,
    /// `E` for semidefinite constraints, `lhs − rhs` for equalities.
    pub(crate) expr: Expr,
    pub(crate) margin: f64,
    pub(crate) block: Block,
}

#[derive(Debug, Clone)]
pub(crate) struct Objective {
    pub(crate) sense: Sense,
    pub(crate) function: LinearFunction,
}

/// A semidefinite program over matrix variables:
///
/// ```text
/// minimise (or maximise)  f(X₁, …, X_p)              (affine, see LinearFunction)
/// subject to               E_c(X₁, …, X_p) ⪰ m_c · I  for each semidefinite constraint c
///                          E_e(X₁, …, X_p) = 0        for each equality constraint e
/// ```
///
/// with the `X_i` symmetric, general or scalar matrix variables and every `E` an affine [`Expr`].
/// Constraints are compiled when they are added, so modelling errors (shapes, asymmetry,
/// non-finite data) surface at the call that causes them.
///
/// ```
/// use odsmc_lmi::{Expr, LinearFunction, Problem, Settings, Status};
/// use faer::mat;
///
/// // minimise t subject to t·I − A ⪰ 0, i.e. t = λ_max(A)
/// let a = mat![[2.0, 1.0], [1.0, 2.0]];
/// let mut p = Problem::new();
/// let t = p.scalar("t")?;
/// let e = Expr::scaled_identity(&t, 2)?.minus(&Expr::constant(&a))?;
/// p.psd("t·I ⪰ A", &e, 0.0)?;
/// p.minimize(&LinearFunction::scalar(&t)?)?;
/// let sol = p.solve(&Settings::default())?;
/// assert_eq!(sol.status, Status::Optimal);
/// assert!((sol.objective - 3.0).abs() < 1e-6);
/// # Ok::<(), odsmc_lmi::LmiError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Problem {
    pub(crate) id: u64,
    pub(crate) vars: Vec<Var>,
    pub(crate) n_scalars: usize,
    pub(crate) constraints: Vec<Constraint>,
    pub(crate) objective: Option<Objective>,
}

impl Default for Problem {
    fn default() -> Self {
        Self::new()
    }
}

impl Problem {
    /// An empty problem.
    pub fn new() -> Self {
        Problem {
            id: NEXT_PROBLEM.fetch_add(1, Ordering::Relaxed),
            vars: Vec::new(),
            n_scalars: 0,
            constraints: Vec::new(),
            objective: None,
        }
    }

    fn add_var(&mut self, name: &str, rows: usize, cols: usize, kind: VarKind) -> Result<Var> {
        if rows == 0 || cols == 0 {
            return Err(LmiError::InvalidArgument {
                name: format!("size of variable '{name}'"),
                reason: format!("{rows}×{cols} is empty"),
            });
        }
        if self.vars.iter().any(|v| &*v.name == name) {
            return Err(LmiError::InvalidArgument {
                name: format!("variable name '{name}'"),
                reason: "already used in this problem".into(),
            });
        }
        let v = Var {
            name: Arc::from(name),
            problem: self.id,
            index: self.vars.len(),
            offset: self.n_scalars,
            rows,
            cols,
            kind,
        };
        self.n_scalars += v.n_scalars();
        self.vars.push(v.clone());
        Ok(v)
    }

    /// A symmetric `n × n` matrix variable (`n(n+1)/2` unknowns).
    pub fn sym(&mut self, name: &str, n: usize) -> Result<Var> {
        self.add_var(name, n, n, VarKind::Symmetric)
    }

    /// A general `rows × cols` matrix variable (`rows·cols` unknowns).
    pub fn full(&mut self, name: &str, rows: usize, cols: usize) -> Result<Var> {
        self.add_var(name, rows, cols, VarKind::Full)
    }

    /// A scalar variable (one unknown). Use it as `x·I` with [`Expr::scaled_identity`], or in an
    /// objective with [`LinearFunction::scalar`].
    pub fn scalar(&mut self, name: &str) -> Result<Var> {
        self.add_var(name, 1, 1, VarKind::Scalar)
    }

    /// A block-diagonal symmetric variable `blkdiag(P₁, …, P_k)` with `P_i` of size `sizes[i]`:
    /// creates the symmetric variables `name[0]`, …, `name[k−1]` and returns the block-diagonal
    /// expression with them (e.g. the thesis's `P̃ = blkdiag(P̃₁, P̃₂)`).
    pub fn sym_block_diag(&mut self, name: &str, sizes: &[usize]) -> Result<(Expr, Vec<Var>)> {
        if sizes.is_empty() {
            return Err(LmiError::InvalidArgument {
                name: format!("sizes of '{name}'"),
                reason: "no blocks given".into(),
            });
        }
        let mut parts = Vec::with_capacity(sizes.len());
        for (i, &n) in sizes.iter().enumerate() {
            parts.push(self.sym(&format!("{name}[{i}]"), n)?);
        }
        let blocks: Vec<Expr> = parts.iter().map(Expr::from).collect();
        Ok((Expr::block_diag(&blocks)?, parts))
    }

    /// The variables in creation order.
    pub fn variables(&self) -> &[Var] {
        &self.vars
    }

    /// Total number of scalar unknowns.
    pub fn n_scalars(&self) -> usize {
        self.n_scalars
    }

    /// Number of constraints.
    pub fn n_constraints(&self) -> usize {
        self.constraints.len()
    }

    fn check_name(&self, name: &str) -> Result<()> {
        if self.constraints.iter().any(|c| c.name == name) {
            return Err(LmiError::InvalidArgument {
                name: format!("constraint name '{name}'"),
                reason: "already used in this problem".into(),
            });
        }
        Ok(())
    }

    fn add_semidefinite(&mut self, name: &str, e: &Expr, margin: f64, kind: ConstraintKind) -> Result<ConstraintId> {
        self.check_name(name)?;
        let context = format!("constraint '{name}'");
        if e.rows != e.cols || e.rows == 0 {
            return Err(LmiError::DimensionMismatch {
                context,
                expected: "a non-empty square matrix".into(),
                found: format!("{}×{}", e.rows, e.cols),
            });
        }
        if !margin.is_finite() {
            return Err(LmiError::InvalidArgument {
                name: format!("margin of {context}"),
                reason: format!("{margin} is not finite"),
            });
        }
        if kind == ConstraintKind::Pd && margin <= 0.0 {
            return Err(LmiError::InvalidArgument {
                name: format!("margin of {context}"),
                reason: format!(
                    "a strict inequality E ≻ 0 is imposed as E ⪰ margin·I and needs margin > 0, got {margin}"
                ),
            });
        }
        e.validate(self.id, &context)?;
        let block = compile_psd(e, name)?;
        self.constraints.push(Constraint { name: name.to_string(), kind, expr: e.clone(), margin, block });
        Ok(ConstraintId(self.constraints.len() - 1))
    }

    /// `E ⪰ margin·I` for a square expression `E` that is symmetric for all values of the
    /// variables. `margin` may be any finite number (0 for plain semidefiniteness).
    pub fn psd(&mut self, name: &str, e: &Expr, margin: f64) -> Result<ConstraintId> {
        self.add_semidefinite(name, e, margin, ConstraintKind::Psd)
    }

    /// `E ≻ 0`, imposed as `E ⪰ margin·I` with an explicit `margin > 0` (an interior point method
    /// cannot express strictness otherwise). Verification also requires `λ_min(E) > 0` outright.
    pub fn pd(&mut self, name: &str, e: &Expr, margin: f64) -> Result<ConstraintId> {
        self.add_semidefinite(name, e, margin, ConstraintKind::Pd)
    }

    /// `lhs ⪯ rhs − margin·I`, i.e. `rhs − lhs ⪰ margin·I`.
    pub fn le(&mut self, name: &str, lhs: &Expr, rhs: &Expr, margin: f64) -> Result<ConstraintId> {
        let e = rhs.minus(lhs).map_err(|err| retag(err, name))?;
        self.psd(name, &e, margin)
    }

    /// `lhs = rhs`, entry by entry.
    pub fn eq(&mut self, name: &str, lhs: &Expr, rhs: &Expr) -> Result<ConstraintId> {
        self.check_name(name)?;
        let context = format!("constraint '{name}'");
        let e = lhs.minus(rhs).map_err(|err| retag(err, name))?;
        if e.rows == 0 || e.cols == 0 {
            return Err(LmiError::DimensionMismatch {
                context,
                expected: "a non-empty matrix".into(),
                found: format!("{}×{}", e.rows, e.cols),
            });
        }
        e.validate(self.id, &context)?;
        let block = compile_eq(&e)?;
        self.constraints.push(Constraint {
            name: name.to_string(),
            kind: ConstraintKind::Eq,
            expr: e,
            margin: 0.0,
            block,
        });
        Ok(ConstraintId(self.constraints.len() - 1))
    }

    /// Sets the objective to "minimise `f`" (replacing any previous one). Without an objective
    /// the problem is a feasibility problem.
    pub fn minimize(&mut self, f: &LinearFunction) -> Result<()> {
        f.validate(self.id)?;
        self.objective = Some(Objective { sense: Sense::Minimize, function: f.clone() });
        Ok(())
    }

    /// Sets the objective to "maximise `f`" (replacing any previous one).
    pub fn maximize(&mut self, f: &LinearFunction) -> Result<()> {
        f.validate(self.id)?;
        self.objective = Some(Objective { sense: Sense::Maximize, function: f.clone() });
        Ok(())
    }

    /// The cost vector and constant of the *minimised* function (`−f` when maximising).
    pub(crate) fn cost(&self) -> (Vec<f64>, f64) {
        match &self.objective {
            None => (vec![0.0; self.n_scalars], 0.0),
            Some(o) => {
                let (q, q0) = compile_objective(&o.function, self.n_scalars);
                match o.sense {
                    Sense::Minimize => (q, q0),
                    Sense::Maximize => (q.iter().map(|v| -v).collect(), -q0),
                }
            }
        }
    }
}

fn retag(err: LmiError, name: &str) -> LmiError {
    match err {
        LmiError::DimensionMismatch { expected, found, .. } => {
            LmiError::DimensionMismatch { context: format!("constraint '{name}' (lhs and rhs)"), expected, found }
        }
        other => other,
    }
}
