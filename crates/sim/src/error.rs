//! Errors of the simulation layer.

use odsmc_lti::LtiError;
use thiserror::Error;

/// Everything that can go wrong in `odsmc-sim`.
///
/// Every variant names the argument, key or file involved and says what is wrong, so that the
/// message can be shown to a user as is.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// A vector or matrix has the wrong size.
    #[error("{what} has the wrong size: expected {expected}, found {found}")]
    DimensionMismatch {
        /// What was given, e.g. `"initial_state"`.
        what: String,
        /// The size that was required.
        expected: String,
        /// The size that was given.
        found: String,
    },
    /// An argument is outside its allowed range.
    #[error("invalid argument {name}: {reason}")]
    InvalidArgument {
        /// Name of the argument.
        name: String,
        /// What is wrong with it and how to fix it.
        reason: String,
    },
    /// A scenario key has an invalid value (the key path is given in spec notation).
    #[error("scenario key `{key}`: {reason}")]
    Scenario {
        /// Key path, e.g. `scenario[step].reference.steps[1]`.
        key: String,
        /// What is wrong and how to fix it.
        reason: String,
    },
    /// The step-size controller of the adaptive integrator gave up.
    #[error("integration failed at t = {t} s: {reason}")]
    Integration {
        /// Time at which it failed.
        t: f64,
        /// Why (step size underflow, too many steps, non-finite derivative).
        reason: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {reason}")]
    Io {
        /// The file.
        path: String,
        /// The operating-system message.
        reason: String,
    },
    /// A CSV file is malformed.
    #[error("{path}:{line}: {reason}")]
    Csv {
        /// The file.
        path: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// Drawing a figure failed.
    #[error("plot {path}: {reason}")]
    Plot {
        /// Output file.
        path: String,
        /// What failed.
        reason: String,
    },
    /// An error of the linear-systems layer (matrix shapes, singular matrices, ZOH).
    #[error(transparent)]
    Lti(#[from] LtiError),
}

/// Result alias of the simulation layer.
pub type Result<T, E = SimError> = core::result::Result<T, E>;

/// Fails with [`SimError::DimensionMismatch`] unless `len == expected`.
pub(crate) fn check_len(what: &str, len: usize, expected: usize) -> Result<()> {
    if len != expected {
        return Err(SimError::DimensionMismatch {
            what: what.to_string(),
            expected: format!("{expected} entries"),
            found: format!("{len} entries"),
        });
    }
    Ok(())
}

/// Fails with [`SimError::InvalidArgument`] unless every entry is finite.
pub(crate) fn check_finite_slice(what: &str, v: &[f64]) -> Result<()> {
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(SimError::InvalidArgument {
            name: what.to_string(),
            reason: format!("entry {i} is not a finite number ({x})"),
        });
    }
    Ok(())
}
