//! Errors of the LMI layer.
//!
//! Only modelling mistakes and solver breakdowns are errors. An infeasible problem or an
//! unconvincing solution is a normal outcome and comes back as a [`crate::Status`].

use thiserror::Error;

/// Everything that can go wrong while building or solving a semidefinite program.
///
/// Each message names the variable, constraint or expression involved, so it can be shown to a
/// user as it is.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LmiError {
    /// Two operands of an expression operation, or an expression and its use, have incompatible
    /// shapes.
    #[error("dimension mismatch in {context}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// The operation or constraint, e.g. `"plus"` or `"constraint 'stability'"`.
        context: String,
        /// The required shape, e.g. `"4×4"`.
        expected: String,
        /// The shape that was given.
        found: String,
    },
    /// Data contains NaN or ±∞.
    #[error("{context} contains a non-finite number ({value}) at ({row}, {col})")]
    NonFinite {
        /// Where the value was found, e.g. `"left factor of a term of constraint 'c1'"`.
        context: String,
        /// Row index (0-based).
        row: usize,
        /// Column index (0-based).
        col: usize,
        /// The offending value.
        value: f64,
    },
    /// A semidefinite constraint whose matrix is not symmetric for every value of the variables.
    #[error(
        "constraint '{constraint}' is not symmetric: {part} has entry ({row}, {col}) = {upper:e} \
         but ({col}, {row}) = {lower:e}; write it as E + Eᵀ or use symmetric variables"
    )]
    NotSymmetric {
        /// Name of the constraint.
        constraint: String,
        /// The asymmetric part: `"the constant term"` or the coefficient of a variable entry.
        part: String,
        /// Row of the upper-triangle entry.
        row: usize,
        /// Column of the upper-triangle entry.
        col: usize,
        /// Value at `(row, col)`.
        upper: f64,
        /// Value at `(col, row)`.
        lower: f64,
    },
    /// An argument is outside its allowed range (zero-size variable, negative margin for a strict
    /// inequality, duplicate name, index out of range, …).
    #[error("invalid argument {name}: {reason}")]
    InvalidArgument {
        /// Name of the argument.
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A variable was used in a problem that did not create it.
    #[error("variable '{variable}' belongs to another problem")]
    ForeignVariable {
        /// Name of the variable.
        variable: String,
    },
    /// Clarabel rejected the problem data or its settings, or failed before producing a result.
    #[error("Clarabel failed: {0}")]
    Solver(String),
}

/// Result alias of the LMI layer.
pub type Result<T, E = LmiError> = core::result::Result<T, E>;
