//! # odsmc-lmi — linear matrix inequalities for odsmc
//!
//! Small semidefinite programs (SDPs) over matrix variables, solved by Clarabel's interior-point
//! method and **verified afterwards**. These are the LMIs of N. O. Lai's thesis: Appendix B.2,
//! the optimal Lyapunov matrices of §3.3.5, the robustness bound of §4.3.3 in the linear form of
//! errata 7, and the §7.3 design.
//!
//! ## Problem class
//!
//! ```text
//! minimise / maximise   f(X₁, …, X_p) = c₀ + Σ_i ⟨C_i, F_i(X)⟩
//! subject to            E_c(X₁, …, X_p) ⪰ m_c · I     (c = 1, …)   semidefinite, margin m_c
//!                       E_e(X₁, …, X_p) = 0           (e = 1, …)   equalities
//! ```
//!
//! * The variables `X_i` are symmetric `n × n` ([`Problem::sym`]), general `r × c`
//!   ([`Problem::full`]) or scalar ([`Problem::scalar`]). Block-structured variables such as
//!   `P̃ = blkdiag(P̃₁, P̃₂)` are expressions of several symmetric variables
//!   ([`Problem::sym_block_diag`], [`Expr::block_diag`]).
//! * Every `E` and `F` is an affine [`Expr`]: constants, variables, `L·X·R` and `L·Xᵀ·R` with
//!   constant `L`, `R`, congruences `Mᵀ·X·M`, sums, differences, scalar multiples, `x·I` and
//!   `x·M` for scalar `x`, block matrices, transposes.
//! * A semidefinite constraint needs a square `E` that is symmetric for all values of the
//!   variables. Strict inequalities `E ≻ 0` ([`Problem::pd`]) are imposed with an explicit
//!   margin `E ⪰ m·I`, `m > 0`, since an interior-point method cannot express strictness
//!   otherwise.
//!
//! ## Pipeline
//!
//! 1. **Compile** ([`compile`]): when a constraint is added, the coefficient matrix of every
//!    scalar unknown is built from rank-one/two updates and packed as `svec` (upper triangle,
//!    column-wise, off-diagonals ×√2). Shapes, asymmetry and non-finite data are rejected with an
//!    [`LmiError`].
//! 2. **Rescale** ([`scaling`]): a diagonal congruence `D·E·D` of every semidefinite block, row
//!    scaling of equalities, column scaling of the unknowns and scaling of the objective, chosen by
//!    a symmetric Ruiz equilibration. The change of coordinates is exact and undone afterwards.
//! 3. **Solve** with Clarabel: sparse CSC data, `PSDTriangleConeT` and `ZeroConeT` cones. The
//!    BLAS/LAPACK routines its PSD cone needs come from [`lapack`], in Rust on faer.
//! 4. **Verify** ([`verify`]) in the *original* coordinates, independently of the compiled data.
//!
//! ## Verification policy
//!
//! Every constraint is recomputed in f64 from the returned variables, straight from its
//! expression (not from the compiled data Clarabel saw):
//!
//! * `E ⪰ m·I`: the smallest eigenvalue of `(E + Eᵀ)/2` must be at least `m − τ`, with
//!   `τ = verify_tol·u + rounding_tol·s`. Here `u = max(|m|, max|E₀|)` is the constraint's own data
//!   scale and `s` the magnitude of the pieces that add up to `E` at the solution (defaults `1e-9`
//!   and `1e-12`). This is a *forward* criterion: however much `P` and `GᵀPG` cancel in
//!   `P − GᵀPG ⪰ I`, the returned `P` satisfies it to 1e-9 of the margin, up to f64 rounding.
//!   Homogeneous constraints (`m = 0`, `E₀ = 0`, e.g. `μI − HᵀPH ⪰ 0`) have no scale of their
//!   own and use `τ = homogeneous_tol·s` (`1e-8`). A strict constraint also needs `λ_min > 0`.
//! * `E = 0`: `max|E_ij| ≤ eq_tol·max(max|E₀|, s)` (`1e-8`, backward error).
//! * **Optimality**: the duality gap at the returned point, bounded with the PSD-projected dual
//!   point in the original coordinates, must be at most `optimality_tol = 1e-6` of the objective.
//! * **Certificates** of infeasibility and unboundedness are re-checked in the original data,
//!   with the user's margins. An infeasibility certificate proves that no feasible point lies
//!   within `R ≥ 1/certificate_tol` natural units of the origin.
//!
//! Clarabel is asked for the margins plus a small backoff (`margin_backoff·|m|`), so that its
//! residual does not eat into them. With rescaling on, a solve that does not end verified optimal
//! is repeated (up to `refine_passes` times) on a scaling built from the previous point's
//! magnitudes. From the third pass on, constraints violated by the previous point are tightened
//! by twice the violation. The result is a [`Status`]:
//!
//! * [`Status::Optimal`]: Clarabel `Solved`, every constraint verified, optimality verified;
//! * [`Status::Feasible`]: every constraint verified, optimality not confirmed;
//! * [`Status::Infeasible`] / [`Status::Unbounded`]: the certificate passed its check;
//! * [`Status::NumericallyUncertain`]: anything else, with the reason. A point that violates a
//!   constraint is **never** reported as optimal or feasible.
//!
//! The objective in [`Solution::objective`] is recomputed from the returned variables. Every
//! number behind the status is kept in [`Solution::verification`] and [`Solution::info`].
//!
//! ## Cost
//!
//! A symmetric `n × n` unknown has `n(n+1)/2` scalars, and each one generally touches every entry
//! of an `n × n` LMI such as `Tᵀ(P − GᵀPG)T ⪰ I`. Clarabel's KKT matrix is then dense, of order
//! `≈ n²`, and every interior-point iteration costs `O(n⁶)`. Measured with this crate's `bench`
//! example (thesis-shaped, `m = 1`, release build, one core, end to end; usually two Clarabel
//! solves, the Ruiz-scaled one and one refinement): n = 10: 0.02 s, n = 15: 0.15 s,
//! n = 20: 0.3 s, n = 25: 1.8 s, n = 30: 5.5 s. Compiling the constraints
//! (rank-one/two updates) takes under 1 % of that.
//!
//! ## Example
//!
//! The discrete Lyapunov LMI: minimise `trace P` subject to `P − AᵀPA ⪰ I`. For a stable `A`
//! the optimum is the solution of the Stein equation `P − AᵀPA = I`.
//!
//! ```
//! use faer::mat;
//! use odsmc_lmi::{Expr, LinearFunction, Problem, Settings, Status};
//!
//! let a = mat![[0.5, 0.2], [0.0, -0.3]];
//! let mut p = Problem::new();
//! let P = p.sym("P", 2)?;
//! let lyap = Expr::from(&P).minus(&Expr::from(&P).congruence(&a)?)?; // P − AᵀPA
//! p.psd("P − AᵀPA ⪰ I", &lyap, 1.0)?;
//! p.minimize(&LinearFunction::trace(&Expr::from(&P))?)?;
//! let sol = p.solve(&Settings::default())?;
//! assert_eq!(sol.status, Status::Optimal);
//!
//! // the Stein residual P − AᵀPA − I vanishes at the optimum
//! let pv = sol.value(&P)?;
//! let residual = pv - a.transpose() * pv * &a - faer::Mat::<f64>::identity(2, 2);
//! assert!(residual.norm_max() < 1e-6);
//! // every constraint was re-checked at the returned point
//! assert!(sol.verification.constraints.iter().all(|c| c.satisfied));
//! # Ok::<(), odsmc_lmi::LmiError>(())
//! ```
//!
//! ## Linking
//!
//! [`lapack`] exports `dgemm_`, `dsyrk_`, `dsyr2k_`, `dpotrf_`, `dpotrs_`, `dsyevr_`, `dgesdd_` and
//! `dgesvd_` for Clarabel. They are linked into every binary that uses this crate. A crate that
//! depends on `odsmc-lmi` but calls Clarabel's SDP code directly, without touching anything here,
//! must still mention the crate (`use odsmc_lmi as _;`), so that rustc links it at all.
#![deny(missing_docs)]
#![allow(non_snake_case)]
// Index loops over CSC columns, svec rows and matrix entries mirror the formulas in the docs.
#![allow(clippy::needless_range_loop)]

pub mod compile;
pub mod error;
pub mod expr;
pub mod lapack;
pub mod problem;
pub mod scaling;
pub mod settings;
pub mod solve;
pub mod verify;

pub use error::{LmiError, Result};
pub use expr::{Expr, LinearFunction, Var, VarKind};
pub use problem::{ConstraintId, ConstraintKind, Problem, Sense};
pub use settings::Settings;
pub use solve::{ClarabelStatus, Solution, SolverInfo, Status};
pub use verify::{CertificateCheck, CertificateKind, ConstraintCheck, OptimalityCheck, Verification};
