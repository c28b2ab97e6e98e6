//! Errors of the linear-systems layer.

use thiserror::Error;

/// Everything that can go wrong in `odsmc-lti`.
///
/// Every variant names the matrix (or argument) involved and the condition that failed, so that the
/// message can be shown to a user as is.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LtiError {
    /// A matrix has the wrong shape.
    #[error("{matrix} has the wrong size: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Name of the offending matrix, e.g. `"H"`.
        matrix: String,
        /// The shape that was required, e.g. `"4×2 (n×m)"`.
        expected: String,
        /// The shape that was given, e.g. `"3×2"`.
        found: String,
    },
    /// A matrix contains NaN or ±∞.
    #[error("{matrix}[{row}][{col}] is not a finite number ({value})")]
    NonFinite {
        /// Name of the offending matrix.
        matrix: String,
        /// Row index (0-based).
        row: usize,
        /// Column index (0-based).
        col: usize,
        /// The offending value.
        value: f64,
    },
    /// A matrix that must be invertible is (numerically) singular.
    #[error("{matrix} is singular (reciprocal condition number {rcond:.3e}): {context}")]
    Singular {
        /// Name of the singular matrix.
        matrix: String,
        /// Estimated reciprocal condition number (σ_min/σ_max).
        rcond: f64,
        /// Why it needed to be invertible.
        context: String,
    },
    /// An argument is outside its allowed range.
    #[error("invalid argument {name}: {reason}")]
    InvalidArgument {
        /// Name of the argument.
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// Pole placement was asked to move a mode that the input cannot reach.
    #[error("pole placement impossible: (A, B) is not controllable (uncontrollable mode near {mode}); {detail}")]
    Uncontrollable {
        /// An uncontrollable eigenvalue, formatted.
        mode: String,
        /// What the caller can do about it.
        detail: String,
    },
    /// An iterative algorithm did not converge.
    #[error("{algorithm} did not converge: {detail}")]
    NoConvergence {
        /// The algorithm, e.g. `"Schur decomposition"`.
        algorithm: String,
        /// Iterations, residual or other diagnostics.
        detail: String,
    },
    /// A computed result failed its a-posteriori check (residual, eigenvalues).
    #[error("{what} failed verification: {detail}")]
    VerificationFailed {
        /// What was computed.
        what: String,
        /// The failed check with its numbers.
        detail: String,
    },
}

/// Result alias of the linear-systems layer.
pub type Result<T, E = LtiError> = core::result::Result<T, E>;
