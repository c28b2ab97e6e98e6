//! Compilation of constraints and objectives to coefficient columns (original coordinates).
//!
//! For a constraint on the expression `E(x) = E₀ + Σ_k x_k E_k` (`x` the stacked scalar unknowns
//! of all variables), compiling means producing `E₀` and every non-zero coefficient matrix
//! `E_k`, in the packed form Clarabel wants. The coefficient of unknown `k` is built straight from
//! the expression's terms: the basis matrix `B_k` of a symmetric variable is `e_i e_jᵀ + e_j e_iᵀ`,
//! so a term `c·L·X·R` contributes the rank-two matrix `c(l_i r_jᵀ + l_j r_iᵀ)`, where `l_i` is column
//! `i` of `L` and `r_j` is row `j` of `R`. Products are never formed, and zero entries of `L`
//! and `R` are skipped. That is what keeps compiling the `Tᵀ(P − GᵀPG)T` constraints of the
//! thesis cheap next to the solve.
//!
//! * **Semidefinite constraints** are packed as `svec`: the upper triangle column by column,
//!   off-diagonal entries times √2 (Clarabel's `PSDTriangleConeT`). Then
//!   `⟨svec A, svec B⟩ = trace(A·B)`. Every `E_k` and `E₀` must be symmetric to within
//!   [`SYMMETRY_TOL`] relative to its largest entry. The symmetric part is packed; a larger
//!   asymmetry is an [`LmiError::NotSymmetric`].
//! * **Equality constraints** `E(x) = 0` of a non-square `E` use every entry. For a square `E`
//!   they use the symmetric part (upper triangle) and, as separate rows, the antisymmetric part
//!   where it is non-zero. A symmetric equation therefore gives `n(n+1)/2` rows, not `n²`
//!   redundant ones, which would make the KKT system singular.

use crate::error::{LmiError, Result};
use crate::expr::{Expr, LinearFunction, Term, TermOp, Var, VarKind};

/// Relative tolerance on the asymmetry of a semidefinite constraint's data: `|E[i,j] − E[j,i]|`
/// must not exceed `SYMMETRY_TOL · max|E|`, for `E₀` and for every coefficient `E_k`. This is far
/// above the rounding of the products that build symmetric data (≈ 1e-16 relative), and far below
/// any modelling error.
pub const SYMMETRY_TOL: f64 = 1e-10;

/// The coefficients of one scalar unknown in one constraint: `(row, value)` pairs, rows ascending.
#[derive(Debug, Clone)]
pub(crate) struct SparseCol {
    /// Global index of the scalar unknown.
    pub(crate) index: usize,
    pub(crate) rows: Vec<u32>,
    pub(crate) vals: Vec<f64>,
}

/// What the rows of a compiled block mean.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum BlockKind {
    /// `svec` of an `n × n` symmetric matrix.
    Psd { n: usize },
    /// Equality rows; `rows` of them before empty rows are dropped.
    Eq,
}

/// A compiled constraint: `E(x) = constant + Σ_k x_k · col_k` in packed coordinates.
#[derive(Debug, Clone)]
pub(crate) struct Block {
    pub(crate) kind: BlockKind,
    pub(crate) n_rows: usize,
    pub(crate) constant: Vec<f64>,
    pub(crate) cols: Vec<SparseCol>,
}

/// Dense column-major scratch matrix.
struct Scratch {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

impl Scratch {
    fn new(rows: usize, cols: usize) -> Self {
        Scratch { rows, cols, data: vec![0.0; rows * cols] }
    }
    #[inline]
    fn at(&mut self, i: usize, j: usize) -> &mut f64 {
        &mut self.data[i + j * self.rows]
    }
    #[inline]
    fn get(&self, i: usize, j: usize) -> f64 {
        self.data[i + j * self.rows]
    }
    fn clear_rect(&mut self, r0: usize, c0: usize, rows: usize, cols: usize) {
        for j in c0..c0 + cols {
            let start = r0 + j * self.rows;
            self.data[start..start + rows].fill(0.0);
        }
    }
    fn max_abs(&self) -> f64 {
        self.data.iter().fold(0.0f64, |m, v| m.max(v.abs()))
    }
}

/// Adds `coef · (op-term for the basis position (a, b))` of term `t` into `s`.
fn apply_term(t: &Term, a: usize, b: usize, s: &mut Scratch) {
    let (r0, c0) = (t.row0, t.col0);
    match &t.op {
        TermOp::Sandwich { transpose, left, right } => {
            // op(B) = Bᵀ moves the 1 at (a, b) to (b, a).
            let (a, b) = if *transpose { (b, a) } else { (a, b) };
            let c = t.coef;
            match (left, right) {
                (None, None) => *s.at(r0 + a, c0 + b) += c,
                (Some(l), None) => {
                    let col = l.col_as_slice(a);
                    for (r, &v) in col.iter().enumerate() {
                        if v != 0.0 {
                            *s.at(r0 + r, c0 + b) += c * v;
                        }
                    }
                }
                (None, Some(rm)) => {
                    for q in 0..t.cols {
                        let v = rm[(b, q)];
                        if v != 0.0 {
                            *s.at(r0 + a, c0 + q) += c * v;
                        }
                    }
                }
                (Some(l), Some(rm)) => {
                    let col = l.col_as_slice(a);
                    for q in 0..t.cols {
                        let w = c * rm[(b, q)];
                        if w == 0.0 {
                            continue;
                        }
                        let start = r0 + (c0 + q) * s.rows;
                        let dst = &mut s.data[start..start + t.rows];
                        for (d, &v) in dst.iter_mut().zip(col) {
                            *d += w * v;
                        }
                    }
                }
            }
        }
        TermOp::ScalarTimes { mat } => match mat {
            None => {
                for i in 0..t.rows {
                    *s.at(r0 + i, c0 + i) += t.coef;
                }
            }
            Some(m) => {
                for q in 0..t.cols {
                    for r in 0..t.rows {
                        let v = m[(r, q)];
                        if v != 0.0 {
                            *s.at(r0 + r, c0 + q) += t.coef * v;
                        }
                    }
                }
            }
        },
    }
}

fn describe_basis(v: &Var, pairs: &[(usize, usize)]) -> String {
    let (i, j) = pairs[0];
    match v.kind {
        VarKind::Scalar => format!("the coefficient of '{}'", v.name),
        _ => format!("the coefficient of '{}'[{i}, {j}]", v.name),
    }
}

/// Calls `emit(var, pairs, k_global, scratch)` with the dense coefficient matrix `E_k` of every
/// scalar unknown that `expr` involves. Unknowns come in ascending global order.
fn for_each_coefficient(
    expr: &Expr,
    mut emit: impl FnMut(&Var, &[(usize, usize)], usize, &Scratch) -> Result<()>,
) -> Result<()> {
    let mut s = Scratch::new(expr.rows, expr.cols);
    for var in expr.variables() {
        let terms: Vec<&Term> = expr.terms.iter().filter(|t| t.var.index == var.index).collect();
        let mut result = Ok(());
        var.for_each_basis(|k, pairs| {
            if result.is_err() {
                return;
            }
            for t in &terms {
                s.clear_rect(t.row0, t.col0, t.rows, t.cols);
            }
            for t in &terms {
                for &(a, b) in pairs {
                    apply_term(t, a, b, &mut s);
                }
            }
            result = emit(&var, pairs, var.offset + k, &s);
        });
        result?;
        for t in &terms {
            s.clear_rect(t.row0, t.col0, t.rows, t.cols);
        }
    }
    Ok(())
}

fn constant_scratch(expr: &Expr) -> Scratch {
    let mut s = Scratch::new(expr.rows, expr.cols);
    if let Some(c) = &expr.constant {
        for j in 0..expr.cols {
            for i in 0..expr.rows {
                *s.at(i, j) = c[(i, j)];
            }
        }
    }
    s
}

/// Packs the symmetric part of the square scratch matrix into `svec` entries, checking symmetry.
fn pack_svec(s: &Scratch, constraint: &str, part: &dyn Fn() -> String, mut push: impl FnMut(usize, f64)) -> Result<()> {
    let n = s.rows;
    let tol = SYMMETRY_TOL * s.max_abs();
    let mut idx = 0;
    for j in 0..n {
        for i in 0..=j {
            let u = s.get(i, j);
            let v = if i == j {
                u
            } else {
                let l = s.get(j, i);
                if (u - l).abs() > tol {
                    return Err(LmiError::NotSymmetric {
                        constraint: constraint.to_string(),
                        part: part(),
                        row: i,
                        col: j,
                        upper: u,
                        lower: l,
                    });
                }
                0.5 * (u + l) * std::f64::consts::SQRT_2
            };
            if v != 0.0 {
                push(idx, v);
            }
            idx += 1;
        }
    }
    Ok(())
}

/// Compiles `E(x) ⪰ 0` (the margin is applied at assembly) for a square expression.
pub(crate) fn compile_psd(expr: &Expr, name: &str) -> Result<Block> {
    let n = expr.rows;
    let n_rows = n * (n + 1) / 2;
    let mut constant = vec![0.0; n_rows];
    pack_svec(&constant_scratch(expr), name, &|| "the constant term".to_string(), |i, v| constant[i] = v)?;
    let mut cols = Vec::new();
    for_each_coefficient(expr, |var, pairs, k, s| {
        let mut col = SparseCol { index: k, rows: Vec::new(), vals: Vec::new() };
        pack_svec(s, name, &|| describe_basis(var, pairs), |i, v| {
            col.rows.push(i as u32);
            col.vals.push(v);
        })?;
        if !col.rows.is_empty() {
            cols.push(col);
        }
        Ok(())
    })?;
    Ok(Block { kind: BlockKind::Psd { n }, n_rows, constant, cols })
}

/// Row layout of an equality constraint: `(row, value)` pairs from a dense matrix.
fn pack_eq(s: &Scratch, mut push: impl FnMut(usize, f64)) {
    let (r, c) = (s.rows, s.cols);
    if r != c {
        for j in 0..c {
            for i in 0..r {
                let v = s.get(i, j);
                if v != 0.0 {
                    push(i + j * r, v);
                }
            }
        }
        return;
    }
    let n = r;
    let nsym = n * (n + 1) / 2;
    let tol = SYMMETRY_TOL * s.max_abs();
    let mut idx = 0;
    for j in 0..n {
        for i in 0..=j {
            let u = s.get(i, j);
            let l = s.get(j, i);
            let sym = if i == j { u } else { 0.5 * (u + l) };
            if sym != 0.0 {
                push(idx, sym);
            }
            if i < j && (u - l).abs() > tol {
                push(nsym + j * (j - 1) / 2 + i, 0.5 * (u - l));
            }
            idx += 1;
        }
    }
}

/// Compiles `E(x) = 0`.
pub(crate) fn compile_eq(expr: &Expr) -> Result<Block> {
    let (r, c) = (expr.rows, expr.cols);
    let n_rows = if r == c { r * r } else { r * c };
    let mut constant = vec![0.0; n_rows];
    pack_eq(&constant_scratch(expr), |i, v| constant[i] = v);
    let mut cols = Vec::new();
    for_each_coefficient(expr, |_, _, k, s| {
        let mut entries: Vec<(u32, f64)> = Vec::new();
        pack_eq(s, |i, v| entries.push((i as u32, v)));
        if !entries.is_empty() {
            entries.sort_by_key(|e| e.0);
            cols.push(SparseCol {
                index: k,
                rows: entries.iter().map(|e| e.0).collect(),
                vals: entries.iter().map(|e| e.1).collect(),
            });
        }
        Ok(())
    })?;
    Ok(Block { kind: BlockKind::Eq, n_rows, constant, cols })
}

/// Compiles a linear function to a dense cost vector `q` (length `n_scalars`) and a constant,
/// with `f(x) = q₀ + qᵀx`. Uses the adjoint: `⟨C, L·B_k·R⟩ = ⟨Lᵀ·C·Rᵀ, B_k⟩`.
pub(crate) fn compile_objective(f: &LinearFunction, n_scalars: usize) -> (Vec<f64>, f64) {
    let mut q = vec![0.0; n_scalars];
    let mut q0 = f.constant;
    for (c, e) in &f.parts {
        if let Some(k) = &e.constant {
            for j in 0..e.cols {
                for i in 0..e.rows {
                    q0 += c[(i, j)] * k[(i, j)];
                }
            }
        }
        for t in &e.terms {
            let csub = c.as_ref().submatrix(t.row0, t.col0, t.rows, t.cols);
            match &t.op {
                TermOp::Sandwich { transpose, left, right } => {
                    // G = coef · Lᵀ·C·Rᵀ has the shape of op(X); for op(X) = Xᵀ use Gᵀ.
                    let lc = match left {
                        Some(l) => l.transpose() * csub,
                        None => csub.to_owned(),
                    };
                    let g = match right {
                        Some(r) => lc * r.transpose(),
                        None => lc,
                    } * t.coef;
                    let g = if *transpose { g.transpose().to_owned() } else { g };
                    t.var.for_each_basis(|k, pairs| {
                        q[t.var.offset + k] += pairs.iter().map(|&(a, b)| g[(a, b)]).sum::<f64>();
                    });
                }
                TermOp::ScalarTimes { mat } => {
                    let mut s = 0.0;
                    match mat {
                        None => {
                            for i in 0..t.rows {
                                s += csub[(i, i)];
                            }
                        }
                        Some(m) => {
                            for j in 0..t.cols {
                                for i in 0..t.rows {
                                    s += csub[(i, j)] * m[(i, j)];
                                }
                            }
                        }
                    }
                    q[t.var.offset] += t.coef * s;
                }
            }
        }
    }
    (q, q0)
}

#[cfg(test)]
mod tests {
    //! The compiled coefficient columns against direct evaluation of the expression: for every
    //! unknown `k`, `E(e_k) − E(0)` (evaluated from the expression's terms by matrix products)
    //! must equal the compiled column, and `E(0)` the compiled constant. Tolerance `1e-12` of the
    //! data scale (the two paths sum the same products in different orders).
    use super::*;
    use crate::Problem;
    use faer::Mat;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random(r: &mut ChaCha8Rng, m: usize, n: usize) -> Mat<f64> {
        Mat::from_fn(m, n, |_, _| r.random_range(-1.0..1.0))
    }

    /// The value of `e` with every unknown 0 except unknown `k` (if given), which is 1.
    fn eval_at_unit(p: &Problem, e: &Expr, k: Option<usize>) -> Mat<f64> {
        let values: Vec<Mat<f64>> = p
            .variables()
            .iter()
            .map(|v| {
                let mut x = vec![0.0; v.n_scalars()];
                if let Some(k) = k.filter(|&k| k >= v.offset && k < v.offset + v.n_scalars()) {
                    x[k - v.offset] = 1.0;
                }
                v.assemble(&x)
            })
            .collect();
        e.evaluate_with(|v| values[v.index].as_ref()).0
    }

    fn svec(m: &Mat<f64>) -> Vec<f64> {
        let n = m.nrows();
        let mut out = Vec::new();
        for j in 0..n {
            for i in 0..=j {
                out.push(if i == j { m[(i, i)] } else { 0.5 * (m[(i, j)] + m[(j, i)]) * std::f64::consts::SQRT_2 });
            }
        }
        out
    }

    fn dense(col: &SparseCol, len: usize) -> Vec<f64> {
        let mut v = vec![0.0; len];
        for (&r, &x) in col.rows.iter().zip(&col.vals) {
            v[r as usize] = x;
        }
        v
    }

    /// A symmetric 7×7 expression using every kind of term, block placement and transpose:
    /// `[[Mᵀ P M + s·I + C, K·X·L + (Xᵀ)·…], [(…)ᵀ, D·Q·Dᵀ − 2·t·N]]` with `P`, `Q` symmetric,
    /// `X` full, `s`, `t` scalars.
    fn build(r: &mut ChaCha8Rng) -> (Problem, Expr) {
        let mut p = Problem::new();
        let pv = p.sym("P", 3).unwrap();
        let qv = p.sym("Q", 2).unwrap();
        let xv = p.full("X", 2, 3).unwrap();
        let s = p.scalar("s").unwrap();
        let t = p.scalar("t").unwrap();
        let m = random(r, 3, 4);
        let c = {
            let a = random(r, 4, 4);
            &a + a.transpose()
        };
        let n3 = {
            let a = random(r, 3, 3);
            &a * a.transpose()
        };
        let d = random(r, 3, 2);
        let k = random(r, 4, 2);
        let l = random(r, 3, 3);
        let top_left = Expr::from(&pv)
            .congruence(&m)
            .unwrap()
            .plus(&Expr::scaled_identity(&s, 4).unwrap())
            .unwrap()
            .plus(&Expr::constant(&c))
            .unwrap();
        // a 4×3 off-diagonal block mixing X and Xᵀ
        let x = Expr::from(&xv);
        let off = x
            .sandwich(&k, &l)
            .unwrap()
            .plus(&x.t().left_mul(&random(r, 4, 3)).unwrap().right_mul(&random(r, 2, 3)).unwrap())
            .unwrap();
        let bottom_right = Expr::from(&qv)
            .congruence(&d.transpose().to_owned())
            .unwrap()
            .minus(&Expr::scalar_times(&t, &n3).unwrap().scaled(2.0))
            .unwrap();
        let e = Expr::block(&[vec![top_left, off.clone()], vec![off.t(), bottom_right]]).unwrap();
        assert!(e.check_invariants());
        (p, e)
    }

    #[test]
    fn compiled_psd_columns_equal_direct_evaluation() {
        let mut r = ChaCha8Rng::seed_from_u64(11);
        for _ in 0..5 {
            let (p, e) = build(&mut r);
            let block = compile_psd(&e, "test").unwrap();
            let e0 = eval_at_unit(&p, &e, None);
            let c0 = svec(&e0);
            for (a, b) in block.constant.iter().zip(&c0) {
                assert!((a - b).abs() <= 1e-12 * (1.0 + b.abs()));
            }
            let mut cols = block.cols.iter().peekable();
            for k in 0..p.n_scalars() {
                let ek = eval_at_unit(&p, &e, Some(k)) - &e0;
                let expected = svec(&ek);
                let got = match cols.peek() {
                    Some(c) if c.index == k => dense(cols.next().unwrap(), block.n_rows),
                    _ => vec![0.0; block.n_rows],
                };
                for (i, (a, b)) in got.iter().zip(&expected).enumerate() {
                    assert!((a - b).abs() <= 1e-12 * 10.0, "unknown {k}, svec row {i}: compiled {a} vs evaluated {b}");
                }
            }
            assert!(cols.next().is_none());
        }
    }

    #[test]
    fn compiled_objective_equals_direct_evaluation() {
        let mut r = ChaCha8Rng::seed_from_u64(12);
        let (p, e) = build(&mut r);
        let w = random(&mut r, 7, 7);
        let f = LinearFunction::inner(&w, &e)
            .unwrap()
            .plus(&LinearFunction::trace(&e).unwrap().scaled(-0.5))
            .plus(&LinearFunction::constant(3.0));
        let (q, q0) = compile_objective(&f, p.n_scalars());
        let value = |k: Option<usize>| {
            let values: Vec<Mat<f64>> = p
                .variables()
                .iter()
                .map(|v| {
                    let mut x = vec![0.0; v.n_scalars()];
                    if let Some(k) = k.filter(|&k| k >= v.offset && k < v.offset + v.n_scalars()) {
                        x[k - v.offset] = 1.0;
                    }
                    v.assemble(&x)
                })
                .collect();
            f.evaluate_with(|v| values[v.index].as_ref())
        };
        let f0 = value(None);
        assert!((q0 - f0).abs() <= 1e-12 * (1.0 + f0.abs()));
        for (k, &qk) in q.iter().enumerate() {
            let expected = value(Some(k)) - f0;
            assert!((qk - expected).abs() <= 1e-11 * (1.0 + expected.abs()), "q[{k}] = {qk} vs {expected}");
        }
    }

    #[test]
    fn compiled_equality_rows_reproduce_the_equation() {
        // E(x) = 0 ⇔ A·x = −constant, for a square non-symmetric and a non-square expression
        let mut r = ChaCha8Rng::seed_from_u64(13);
        let mut p = Problem::new();
        let xv = p.full("X", 3, 3).unwrap();
        let yv = p.full("Y", 2, 3).unwrap();
        let sq = Expr::from(&xv)
            .left_mul(&random(&mut r, 3, 3))
            .unwrap()
            .plus(&Expr::constant(&random(&mut r, 3, 3)))
            .unwrap();
        let rect = Expr::from(&yv).right_mul(&random(&mut r, 3, 4)).unwrap();
        for e in [sq, rect] {
            let block = compile_eq(&e).unwrap();
            let x: Vec<f64> = (0..p.n_scalars()).map(|_| r.random_range(-1.0..1.0)).collect();
            let values: Vec<Mat<f64>> =
                p.variables().iter().map(|v| v.assemble(&x[v.offset..v.offset + v.n_scalars()])).collect();
            let ev = e.evaluate_with(|v| values[v.index].as_ref()).0;
            // rows: constant + Σ x_k col_k must be the packed value of E(x)
            let mut rows = block.constant.clone();
            for c in &block.cols {
                for (&i, &v) in c.rows.iter().zip(&c.vals) {
                    rows[i as usize] += v * x[c.index];
                }
            }
            let mut expected = vec![0.0; block.n_rows];
            let s = Scratch {
                rows: ev.nrows(),
                cols: ev.ncols(),
                data: (0..ev.ncols())
                    .flat_map(|j| (0..ev.nrows()).map(move |i| (i, j)))
                    .map(|(i, j)| ev[(i, j)])
                    .collect(),
            };
            pack_eq(&s, |i, v| expected[i] = v);
            for (a, b) in rows.iter().zip(&expected) {
                assert!((a - b).abs() <= 1e-12 * 10.0);
            }
        }
    }
}
