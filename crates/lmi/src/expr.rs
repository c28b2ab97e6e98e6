//! Decision variables and affine matrix expressions.
//!
//! An [`Expr`] is an affine function of the decision variables with a matrix value:
//!
//! ```text
//! E(X₁, …, X_p) = C + Σ_t c_t · place_t( L_t · op_t(X_{v(t)}) · R_t )  +  Σ_s c_s · place_s( x_s · M_s )
//! ```
//!
//! Here `op_t(X)` is `X` or `Xᵀ`, `L_t` and `R_t` are constant matrices (absent means identity),
//! `x_s` is a scalar (1×1) variable times a constant matrix `M_s` (absent means identity), and
//! `place` puts a term's value at a row/column offset inside the expression (block matrices).
//! Every operation of the algebra (sums, scalar multiples, constant left and right factors,
//! congruence, transposition, block matrices) maps this form to itself without expanding
//! anything. An expression stays a short list of terms, and the coefficient of every scalar
//! unknown is produced only when a constraint is compiled (see [`crate::Problem`]).
//!
//! Operations whose operands can disagree in shape return [`Result`]. The infallible ones are
//! [`Expr::scaled`], [`Expr::t`] and unary minus.

use crate::error::{LmiError, Result};
use faer::{Mat, MatRef};
use std::sync::Arc;

/// The structure of a matrix decision variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VarKind {
    /// A symmetric `n × n` matrix, with `n(n+1)/2` scalar unknowns: the upper triangle, column by
    /// column.
    Symmetric,
    /// A general `r × c` matrix, with `r·c` scalar unknowns, column-major.
    Full,
    /// A scalar (a 1×1 matrix), with one unknown.
    Scalar,
}

/// A matrix decision variable, created by [`crate::Problem::sym`], [`crate::Problem::full`],
/// [`crate::Problem::scalar`] or [`crate::Problem::sym_block_diag`].
///
/// A `Var` is a cheap handle. Use it in expressions via [`Expr::from`], and read its value from
/// [`crate::Solution::value`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Var {
    pub(crate) name: Arc<str>,
    pub(crate) problem: u64,
    pub(crate) index: usize,
    pub(crate) offset: usize,
    pub(crate) rows: usize,
    pub(crate) cols: usize,
    pub(crate) kind: VarKind,
}

impl Var {
    /// The name given at creation.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Row count.
    pub fn nrows(&self) -> usize {
        self.rows
    }
    /// Column count.
    pub fn ncols(&self) -> usize {
        self.cols
    }
    /// Symmetric, full or scalar.
    pub fn kind(&self) -> VarKind {
        self.kind
    }
    /// Number of scalar unknowns: `n(n+1)/2` (symmetric), `r·c` (full) or 1 (scalar).
    pub fn n_scalars(&self) -> usize {
        match self.kind {
            VarKind::Symmetric => self.rows * (self.rows + 1) / 2,
            VarKind::Full => self.rows * self.cols,
            VarKind::Scalar => 1,
        }
    }
    /// The matrix built from the variable's scalar unknowns `x` (`x.len() == self.n_scalars()`).
    pub(crate) fn assemble(&self, x: &[f64]) -> Mat<f64> {
        debug_assert_eq!(x.len(), self.n_scalars());
        match self.kind {
            VarKind::Symmetric => {
                let n = self.rows;
                let mut m = Mat::zeros(n, n);
                let mut k = 0;
                for j in 0..n {
                    for i in 0..=j {
                        m[(i, j)] = x[k];
                        m[(j, i)] = x[k];
                        k += 1;
                    }
                }
                m
            }
            VarKind::Full | VarKind::Scalar => Mat::from_fn(self.rows, self.cols, |i, j| x[i + j * self.rows]),
        }
    }
    /// Calls `f(k, pairs)` for each scalar unknown `k` of the variable, where `pairs` lists the
    /// positions `(a, b)` at which the basis matrix `B_k` (with `X = Σ x_k B_k`) has a 1.
    pub(crate) fn for_each_basis(&self, mut f: impl FnMut(usize, &[(usize, usize)])) {
        match self.kind {
            VarKind::Symmetric => {
                let mut k = 0;
                for j in 0..self.rows {
                    for i in 0..=j {
                        if i == j {
                            f(k, &[(i, i)]);
                        } else {
                            f(k, &[(i, j), (j, i)]);
                        }
                        k += 1;
                    }
                }
            }
            VarKind::Full | VarKind::Scalar => {
                for j in 0..self.cols {
                    for i in 0..self.rows {
                        f(i + j * self.rows, &[(i, j)]);
                    }
                }
            }
        }
    }
}

/// How a term depends on its variable.
#[derive(Debug, Clone)]
pub(crate) enum TermOp {
    /// `L · op(X) · R` with `op(X) = Xᵀ` if `transpose`; `None` factors are identities.
    Sandwich { transpose: bool, left: Option<Mat<f64>>, right: Option<Mat<f64>> },
    /// `x · M` for a 1×1 variable `x`; `None` is the identity (then the term is square).
    ScalarTimes { mat: Option<Mat<f64>> },
}

/// One term `coef · place(op-term)` of an [`Expr`].
#[derive(Debug, Clone)]
pub(crate) struct Term {
    pub(crate) var: Var,
    pub(crate) coef: f64,
    /// Placement of the term's `rows × cols` value inside the expression.
    pub(crate) row0: usize,
    pub(crate) col0: usize,
    pub(crate) rows: usize,
    pub(crate) cols: usize,
    pub(crate) op: TermOp,
}

impl Term {
    /// Shape of `op(X)`.
    fn op_shape(&self) -> (usize, usize) {
        match &self.op {
            TermOp::Sandwich { transpose: true, .. } => (self.var.cols, self.var.rows),
            _ => (self.var.rows, self.var.cols),
        }
    }

    /// The term's `rows × cols` value (without placement) for the variable value `x`.
    pub(crate) fn value(&self, x: MatRef<'_, f64>) -> Mat<f64> {
        match &self.op {
            TermOp::Sandwich { transpose, left, right } => {
                let opx = if *transpose { x.transpose() } else { x };
                let lx = match left {
                    Some(l) => l * opx,
                    None => opx.to_owned(),
                };
                let lxr = match right {
                    Some(r) => lx * r,
                    None => lx,
                };
                lxr * self.coef
            }
            TermOp::ScalarTimes { mat } => {
                let s = self.coef * x[(0, 0)];
                match mat {
                    Some(m) => m * s,
                    None => Mat::<f64>::identity(self.rows, self.rows) * s,
                }
            }
        }
    }

    /// Applies `L_new · (term) ` where `l` is the `new_rows × self.rows` slice of the left factor
    /// that multiplies this term's rows. Returns `None` if the product is identically zero.
    fn left_mul(&self, l: MatRef<'_, f64>, new_rows: usize) -> Option<Term> {
        if is_zero(l) {
            return None;
        }
        let op = match &self.op {
            TermOp::Sandwich { transpose, left, right } => TermOp::Sandwich {
                transpose: *transpose,
                left: Some(match left {
                    Some(old) => l * old,
                    None => l.to_owned(),
                }),
                right: right.clone(),
            },
            TermOp::ScalarTimes { mat } => TermOp::ScalarTimes {
                mat: Some(match mat {
                    Some(old) => l * old,
                    None => l.to_owned(),
                }),
            },
        };
        Some(Term { row0: 0, rows: new_rows, op, ..self.clone() })
    }

    /// Applies `(term) · R_new` where `r` is the `self.cols × new_cols` slice of the right factor.
    fn right_mul(&self, r: MatRef<'_, f64>, new_cols: usize) -> Option<Term> {
        if is_zero(r) {
            return None;
        }
        let op = match &self.op {
            TermOp::Sandwich { transpose, left, right } => TermOp::Sandwich {
                transpose: *transpose,
                left: left.clone(),
                right: Some(match right {
                    Some(old) => old * r,
                    None => r.to_owned(),
                }),
            },
            TermOp::ScalarTimes { mat } => TermOp::ScalarTimes {
                mat: Some(match mat {
                    Some(old) => old * r,
                    None => r.to_owned(),
                }),
            },
        };
        Some(Term { col0: 0, cols: new_cols, op, ..self.clone() })
    }

    fn transposed(&self) -> Term {
        let op = match &self.op {
            TermOp::Sandwich { transpose, left, right } => TermOp::Sandwich {
                // a symmetric variable equals its transpose; keep it un-transposed
                transpose: if self.var.kind == VarKind::Symmetric { false } else { !*transpose },
                left: right.as_ref().map(|r| r.transpose().to_owned()),
                right: left.as_ref().map(|l| l.transpose().to_owned()),
            },
            TermOp::ScalarTimes { mat } => TermOp::ScalarTimes { mat: mat.as_ref().map(|m| m.transpose().to_owned()) },
        };
        Term {
            var: self.var.clone(),
            coef: self.coef,
            row0: self.col0,
            col0: self.row0,
            rows: self.cols,
            cols: self.rows,
            op,
        }
    }

    /// The constant matrices of the term with a description, for finiteness checks.
    pub(crate) fn data(&self) -> Vec<(&'static str, MatRef<'_, f64>)> {
        match &self.op {
            TermOp::Sandwich { left, right, .. } => {
                let mut v = Vec::new();
                if let Some(l) = left {
                    v.push(("left factor", l.as_ref()));
                }
                if let Some(r) = right {
                    v.push(("right factor", r.as_ref()));
                }
                v
            }
            TermOp::ScalarTimes { mat: Some(m) } => vec![("matrix multiplying a scalar variable", m.as_ref())],
            TermOp::ScalarTimes { mat: None } => vec![],
        }
    }
}

fn is_zero(m: MatRef<'_, f64>) -> bool {
    (0..m.ncols()).all(|j| (0..m.nrows()).all(|i| m[(i, j)] == 0.0))
}

fn shape(r: usize, c: usize) -> String {
    format!("{r}×{c}")
}

/// An affine matrix expression in the decision variables (see the [module docs](self)).
#[derive(Debug, Clone)]
pub struct Expr {
    pub(crate) rows: usize,
    pub(crate) cols: usize,
    pub(crate) constant: Option<Mat<f64>>,
    pub(crate) terms: Vec<Term>,
}

impl From<&Var> for Expr {
    /// The variable itself, `X`.
    fn from(v: &Var) -> Self {
        let op = match v.kind {
            VarKind::Scalar => TermOp::ScalarTimes { mat: None },
            _ => TermOp::Sandwich { transpose: false, left: None, right: None },
        };
        Expr {
            rows: v.rows,
            cols: v.cols,
            constant: None,
            terms: vec![Term { var: v.clone(), coef: 1.0, row0: 0, col0: 0, rows: v.rows, cols: v.cols, op }],
        }
    }
}

impl From<Var> for Expr {
    fn from(v: Var) -> Self {
        Expr::from(&v)
    }
}

impl Expr {
    /// The `rows × cols` zero matrix.
    pub fn zeros(rows: usize, cols: usize) -> Expr {
        Expr { rows, cols, constant: None, terms: vec![] }
    }

    /// The `n × n` identity matrix.
    pub fn identity(n: usize) -> Expr {
        Expr::constant(&Mat::<f64>::identity(n, n))
    }

    /// A constant matrix. (Finiteness is checked when the expression is used in a constraint or
    /// an objective.)
    pub fn constant(m: &Mat<f64>) -> Expr {
        Expr { rows: m.nrows(), cols: m.ncols(), constant: Some(m.clone()), terms: vec![] }
    }

    /// `x · M` for a scalar (1×1) variable `x` and a constant matrix `M`.
    pub fn scalar_times(x: &Var, m: &Mat<f64>) -> Result<Expr> {
        check_scalar(x, "scalar_times")?;
        Ok(Expr {
            rows: m.nrows(),
            cols: m.ncols(),
            constant: None,
            terms: vec![Term {
                var: x.clone(),
                coef: 1.0,
                row0: 0,
                col0: 0,
                rows: m.nrows(),
                cols: m.ncols(),
                op: TermOp::ScalarTimes { mat: Some(m.clone()) },
            }],
        })
    }

    /// `x · I_n` for a scalar (1×1) variable `x`.
    pub fn scaled_identity(x: &Var, n: usize) -> Result<Expr> {
        check_scalar(x, "scaled_identity")?;
        Ok(Expr {
            rows: n,
            cols: n,
            constant: None,
            terms: vec![Term {
                var: x.clone(),
                coef: 1.0,
                row0: 0,
                col0: 0,
                rows: n,
                cols: n,
                op: TermOp::ScalarTimes { mat: None },
            }],
        })
    }

    /// Row count.
    pub fn nrows(&self) -> usize {
        self.rows
    }

    /// Column count.
    pub fn ncols(&self) -> usize {
        self.cols
    }

    /// `true` if the expression involves no variable.
    pub fn is_constant(&self) -> bool {
        self.terms.is_empty()
    }

    /// The distinct variables the expression involves, in creation order.
    pub fn variables(&self) -> Vec<Var> {
        let mut v: Vec<Var> = Vec::new();
        for t in &self.terms {
            if !v.iter().any(|u| u.problem == t.var.problem && u.index == t.var.index) {
                v.push(t.var.clone());
            }
        }
        v.sort_by_key(|u| (u.problem, u.index));
        v
    }

    fn same_shape(&self, other: &Expr, context: &str) -> Result<()> {
        if (self.rows, self.cols) != (other.rows, other.cols) {
            return Err(LmiError::DimensionMismatch {
                context: context.to_string(),
                expected: shape(self.rows, self.cols),
                found: shape(other.rows, other.cols),
            });
        }
        Ok(())
    }

    /// `self + other`.
    pub fn plus(&self, other: &Expr) -> Result<Expr> {
        self.same_shape(other, "plus")?;
        let constant = match (&self.constant, &other.constant) {
            (Some(a), Some(b)) => Some(a + b),
            (Some(a), None) => Some(a.clone()),
            (None, Some(b)) => Some(b.clone()),
            (None, None) => None,
        };
        let mut terms = self.terms.clone();
        terms.extend(other.terms.iter().cloned());
        Ok(Expr { rows: self.rows, cols: self.cols, constant, terms })
    }

    /// `self − other`.
    pub fn minus(&self, other: &Expr) -> Result<Expr> {
        self.same_shape(other, "minus")?;
        self.plus(&other.scaled(-1.0))
    }

    /// `c · self`.
    pub fn scaled(&self, c: f64) -> Expr {
        Expr {
            rows: self.rows,
            cols: self.cols,
            constant: self.constant.as_ref().map(|m| m * c),
            terms: self.terms.iter().map(|t| Term { coef: t.coef * c, ..t.clone() }).collect(),
        }
    }

    /// The transpose `selfᵀ`.
    pub fn t(&self) -> Expr {
        Expr {
            rows: self.cols,
            cols: self.rows,
            constant: self.constant.as_ref().map(|m| m.transpose().to_owned()),
            terms: self.terms.iter().map(Term::transposed).collect(),
        }
    }

    /// `L · self` for a constant `L` with `self.nrows()` columns.
    pub fn left_mul(&self, l: &Mat<f64>) -> Result<Expr> {
        if l.ncols() != self.rows {
            return Err(LmiError::DimensionMismatch {
                context: "left_mul (L·E needs L with as many columns as E has rows)".into(),
                expected: format!("L with {} columns", self.rows),
                found: shape(l.nrows(), l.ncols()),
            });
        }
        let new_rows = l.nrows();
        let terms =
            self.terms.iter().filter_map(|t| t.left_mul(l.as_ref().subcols(t.row0, t.rows), new_rows)).collect();
        Ok(Expr { rows: new_rows, cols: self.cols, constant: self.constant.as_ref().map(|c| l * c), terms })
    }

    /// `self · R` for a constant `R` with `self.ncols()` rows.
    pub fn right_mul(&self, r: &Mat<f64>) -> Result<Expr> {
        if r.nrows() != self.cols {
            return Err(LmiError::DimensionMismatch {
                context: "right_mul (E·R needs R with as many rows as E has columns)".into(),
                expected: format!("R with {} rows", self.cols),
                found: shape(r.nrows(), r.ncols()),
            });
        }
        let new_cols = r.ncols();
        let terms =
            self.terms.iter().filter_map(|t| t.right_mul(r.as_ref().subrows(t.col0, t.cols), new_cols)).collect();
        Ok(Expr { rows: self.rows, cols: new_cols, constant: self.constant.as_ref().map(|c| c * r), terms })
    }

    /// `L · self · R`.
    pub fn sandwich(&self, l: &Mat<f64>, r: &Mat<f64>) -> Result<Expr> {
        self.left_mul(l)?.right_mul(r)
    }

    /// The congruence `Mᵀ · self · M`, which keeps a symmetric expression symmetric (and
    /// definiteness if `M` is nonsingular).
    pub fn congruence(&self, m: &Mat<f64>) -> Result<Expr> {
        self.left_mul(&m.transpose().to_owned())?.right_mul(m)
    }

    /// The block matrix `[[E11, E12, …], [E21, E22, …], …]` given as rows of blocks.
    ///
    /// Every block row needs the same number of blocks. Blocks in one block row need equal
    /// heights, and blocks in one block column equal widths. Use [`Expr::zeros`] for zero blocks.
    pub fn block(blocks: &[Vec<Expr>]) -> Result<Expr> {
        let nbc = blocks.first().map_or(0, Vec::len);
        if blocks.is_empty() || nbc == 0 {
            return Err(LmiError::InvalidArgument { name: "blocks".into(), reason: "no blocks given".into() });
        }
        let mut heights = Vec::with_capacity(blocks.len());
        for (bi, row) in blocks.iter().enumerate() {
            if row.len() != nbc {
                return Err(LmiError::DimensionMismatch {
                    context: format!("block row {bi}"),
                    expected: format!("{nbc} blocks (as block row 0)"),
                    found: format!("{} blocks", row.len()),
                });
            }
            heights.push(row[0].rows);
        }
        let widths: Vec<usize> = blocks[0].iter().map(|b| b.cols).collect();
        for (bi, row) in blocks.iter().enumerate() {
            for (bj, b) in row.iter().enumerate() {
                if b.rows != heights[bi] || b.cols != widths[bj] {
                    return Err(LmiError::DimensionMismatch {
                        context: format!("block ({bi}, {bj})"),
                        expected: shape(heights[bi], widths[bj]),
                        found: shape(b.rows, b.cols),
                    });
                }
            }
        }
        let rows: usize = heights.iter().sum();
        let cols: usize = widths.iter().sum();
        let mut constant: Option<Mat<f64>> = None;
        let mut terms = Vec::new();
        let mut r0 = 0;
        for (bi, row) in blocks.iter().enumerate() {
            let mut c0 = 0;
            for (bj, b) in row.iter().enumerate() {
                if let Some(c) = &b.constant {
                    let target = constant.get_or_insert_with(|| Mat::zeros(rows, cols));
                    target.as_mut().submatrix_mut(r0, c0, b.rows, b.cols).copy_from(c);
                }
                terms.extend(b.terms.iter().map(|t| Term { row0: t.row0 + r0, col0: t.col0 + c0, ..t.clone() }));
                c0 += widths[bj];
            }
            r0 += heights[bi];
        }
        Ok(Expr { rows, cols, constant, terms })
    }

    /// The block-diagonal matrix `blkdiag(E1, E2, …)`; the blocks need not be square.
    pub fn block_diag(blocks: &[Expr]) -> Result<Expr> {
        if blocks.is_empty() {
            return Err(LmiError::InvalidArgument { name: "blocks".into(), reason: "no blocks given".into() });
        }
        let grid: Vec<Vec<Expr>> = (0..blocks.len())
            .map(|i| {
                (0..blocks.len())
                    .map(|j| if i == j { blocks[i].clone() } else { Expr::zeros(blocks[i].rows, blocks[j].cols) })
                    .collect()
            })
            .collect();
        Expr::block(&grid)
    }

    /// The value of the expression for given variable values (`value(var)` returns the matrix of
    /// `var`), and the magnitude `Σ max|piece|` of the constant and of each term's value. That
    /// magnitude is the scale of the rounding error in the result.
    pub(crate) fn evaluate_with<'a>(&self, value: impl Fn(&Var) -> MatRef<'a, f64>) -> (Mat<f64>, f64) {
        let mut out = Mat::<f64>::zeros(self.rows, self.cols);
        let mut magnitude = 0.0;
        if let Some(c) = &self.constant {
            out += c;
            magnitude += c.norm_max();
        }
        for t in &self.terms {
            let v = t.value(value(&t.var));
            magnitude += v.norm_max();
            let mut dst = out.as_mut().submatrix_mut(t.row0, t.col0, t.rows, t.cols);
            dst += &v;
        }
        (out, magnitude)
    }

    /// Checks the expression's constant data for NaN/∞ and its variables' ownership.
    pub(crate) fn validate(&self, problem: u64, context: &str) -> Result<()> {
        if let Some(c) = &self.constant {
            check_finite(c.as_ref(), &format!("the constant term of {context}"))?;
        }
        for t in &self.terms {
            if t.var.problem != problem {
                return Err(LmiError::ForeignVariable { variable: t.var.name.to_string() });
            }
            if !t.coef.is_finite() {
                return Err(LmiError::NonFinite {
                    context: format!("the coefficient of '{}' in {context}", t.var.name),
                    row: 0,
                    col: 0,
                    value: t.coef,
                });
            }
            for (what, m) in t.data() {
                check_finite(m, &format!("the {what} of a term in '{}' of {context}", t.var.name))?;
            }
        }
        Ok(())
    }

    /// Debug-only structural check of the term shapes.
    #[allow(dead_code)]
    pub(crate) fn check_invariants(&self) -> bool {
        self.terms.iter().all(|t| {
            let (or, oc) = t.op_shape();
            let ok_op = match &t.op {
                TermOp::Sandwich { left, right, .. } => {
                    left.as_ref().map_or(t.rows == or, |l| l.nrows() == t.rows && l.ncols() == or)
                        && right.as_ref().map_or(t.cols == oc, |r| r.nrows() == oc && r.ncols() == t.cols)
                }
                TermOp::ScalarTimes { mat } => {
                    mat.as_ref().map_or(t.rows == t.cols, |m| m.nrows() == t.rows && m.ncols() == t.cols)
                }
            };
            ok_op && t.row0 + t.rows <= self.rows && t.col0 + t.cols <= self.cols
        })
    }
}

impl std::ops::Neg for &Expr {
    type Output = Expr;
    fn neg(self) -> Expr {
        self.scaled(-1.0)
    }
}

impl std::ops::Neg for Expr {
    type Output = Expr;
    fn neg(self) -> Expr {
        self.scaled(-1.0)
    }
}

fn check_scalar(x: &Var, context: &str) -> Result<()> {
    if x.rows != 1 || x.cols != 1 {
        return Err(LmiError::DimensionMismatch {
            context: format!("{context} (needs a scalar variable)"),
            expected: "1×1".into(),
            found: format!("'{}' of size {}", x.name, shape(x.rows, x.cols)),
        });
    }
    Ok(())
}

pub(crate) fn check_finite(m: MatRef<'_, f64>, context: &str) -> Result<()> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            let v = m[(i, j)];
            if !v.is_finite() {
                return Err(LmiError::NonFinite { context: context.to_string(), row: i, col: j, value: v });
            }
        }
    }
    Ok(())
}

/// A linear (affine) scalar function of the decision variables, used as the objective:
/// `f = c₀ + Σ_i ⟨C_i, E_i⟩` with `⟨C, E⟩ = Σ_jk C_jk E_jk = trace(Cᵀ E)`.
#[derive(Debug, Clone, Default)]
pub struct LinearFunction {
    pub(crate) parts: Vec<(Mat<f64>, Expr)>,
    pub(crate) constant: f64,
}

impl LinearFunction {
    /// The zero function (a feasibility problem).
    pub fn zero() -> Self {
        Self::default()
    }

    /// A constant.
    pub fn constant(c: f64) -> Self {
        LinearFunction { parts: vec![], constant: c }
    }

    /// The value of a scalar (1×1) variable.
    pub fn scalar(x: &Var) -> Result<Self> {
        check_scalar(x, "LinearFunction::scalar")?;
        Ok(Self::inner_unchecked(Mat::<f64>::identity(1, 1), Expr::from(x)))
    }

    /// `trace(E)` of a square expression.
    pub fn trace(e: &Expr) -> Result<Self> {
        if e.rows != e.cols {
            return Err(LmiError::DimensionMismatch {
                context: "trace (needs a square expression)".into(),
                expected: "n×n".into(),
                found: shape(e.rows, e.cols),
            });
        }
        Ok(Self::inner_unchecked(Mat::<f64>::identity(e.rows, e.rows), e.clone()))
    }

    /// The entry `E[i, j]`.
    pub fn entry(e: &Expr, i: usize, j: usize) -> Result<Self> {
        if i >= e.rows || j >= e.cols {
            return Err(LmiError::InvalidArgument {
                name: "(i, j)".into(),
                reason: format!("({i}, {j}) is outside the {} expression", shape(e.rows, e.cols)),
            });
        }
        let mut c = Mat::<f64>::zeros(e.rows, e.cols);
        c[(i, j)] = 1.0;
        Ok(Self::inner_unchecked(c, e.clone()))
    }

    /// `⟨C, E⟩ = Σ_jk C_jk E_jk` for a constant `C` of the same shape as `E`.
    pub fn inner(c: &Mat<f64>, e: &Expr) -> Result<Self> {
        if (c.nrows(), c.ncols()) != (e.rows, e.cols) {
            return Err(LmiError::DimensionMismatch {
                context: "inner product ⟨C, E⟩".into(),
                expected: shape(e.rows, e.cols),
                found: shape(c.nrows(), c.ncols()),
            });
        }
        Ok(Self::inner_unchecked(c.clone(), e.clone()))
    }

    fn inner_unchecked(c: Mat<f64>, e: Expr) -> Self {
        LinearFunction { parts: vec![(c, e)], constant: 0.0 }
    }

    /// `self + other`.
    pub fn plus(&self, other: &LinearFunction) -> Self {
        let mut parts = self.parts.clone();
        parts.extend(other.parts.iter().cloned());
        LinearFunction { parts, constant: self.constant + other.constant }
    }

    /// `c · self`.
    pub fn scaled(&self, c: f64) -> Self {
        LinearFunction {
            parts: self.parts.iter().map(|(m, e)| (m * c, e.clone())).collect(),
            constant: self.constant * c,
        }
    }

    /// The value for given variable values.
    pub(crate) fn evaluate_with<'a>(&self, value: impl Fn(&Var) -> MatRef<'a, f64> + Copy) -> f64 {
        let mut f = self.constant;
        for (c, e) in &self.parts {
            let (v, _) = e.evaluate_with(value);
            for j in 0..v.ncols() {
                for i in 0..v.nrows() {
                    f += c[(i, j)] * v[(i, j)];
                }
            }
        }
        f
    }

    /// Checks finiteness and ownership.
    pub(crate) fn validate(&self, problem: u64) -> Result<()> {
        if !self.constant.is_finite() {
            return Err(LmiError::NonFinite {
                context: "the objective constant".into(),
                row: 0,
                col: 0,
                value: self.constant,
            });
        }
        for (c, e) in &self.parts {
            check_finite(c.as_ref(), "an objective weight matrix")?;
            e.validate(problem, "the objective")?;
        }
        Ok(())
    }
}
