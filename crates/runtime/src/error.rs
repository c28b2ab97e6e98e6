//! Errors of the runtime: configuration errors (found once, at construction), faults (found by a
//! step, latched) and reset errors. All are plain `Copy` values with a `Display` that names the
//! offending matrix entry or channel; none allocates.

use core::fmt;

/// A controller configuration the runtime refuses to run (returned by
/// [`Controller::new`](crate::Controller::new)).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfigError {
    /// A matrix entry is NaN or infinite.
    NonFinite {
        /// Matrix name: `"A"`, `"B_y"`, `"B_r"`, `"C"`, `"D_y"`, `"D_r"` or `"back-calculation gain"`.
        matrix: &'static str,
        /// Row index (0-based).
        row: usize,
        /// Column index (0-based).
        col: usize,
    },
    /// A saturation limit is NaN.
    SaturationNaN {
        /// Input channel (0-based).
        channel: usize,
    },
    /// `u_min > u_max`, `u_min = +∞` or `u_max = −∞`: no admissible value of the channel.
    SaturationEmpty {
        /// Input channel (0-based).
        channel: usize,
    },
    /// The safe output is NaN or infinite.
    SafeOutputNonFinite {
        /// Input channel (0-based).
        channel: usize,
    },
    /// The safe output lies outside the saturation limits.
    SafeOutputOutsideLimits {
        /// Input channel (0-based).
        channel: usize,
    },
    /// Anti-windup was requested without output saturation: there is nothing to wind up against.
    AntiWindupWithoutSaturation,
    /// Conditional integration was requested but no state is marked as an integrator.
    ConditionalWithoutIntegrators,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NonFinite { matrix, row, col } => {
                write!(f, "controller matrix {matrix} has a non-finite entry at ({row}, {col})")
            }
            Self::SaturationNaN { channel } => write!(f, "saturation limit of input {channel} is NaN"),
            Self::SaturationEmpty { channel } => write!(
                f,
                "saturation limits of input {channel} admit no value (need u_min ≤ u_max, u_min < +∞, u_max > −∞)"
            ),
            Self::SafeOutputNonFinite { channel } => write!(f, "safe output of input {channel} is not finite"),
            Self::SafeOutputOutsideLimits { channel } => {
                write!(f, "safe output of input {channel} lies outside its saturation limits")
            }
            Self::AntiWindupWithoutSaturation => {
                f.write_str("anti-windup needs output saturation limits (without them u is never clipped)")
            }
            Self::ConditionalWithoutIntegrators => {
                f.write_str("conditional integration needs at least one controller state marked as an integrator")
            }
        }
    }
}

impl core::error::Error for ConfigError {}

/// Why a step produced the safe output instead of the control law. A fault is latched: every
/// later step also outputs the safe value and leaves the state alone, until
/// [`Controller::clear_fault`](crate::Controller::clear_fault),
/// [`Controller::reset`](crate::Controller::reset) or a successful
/// [`Controller::bumpless_reset`](crate::Controller::bumpless_reset).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    /// The measurement `y_p[index]` was NaN or infinite.
    Measurement {
        /// Measurement channel (0-based).
        index: usize,
    },
    /// The reference `r[index]` was NaN or infinite.
    Reference {
        /// Reference channel (0-based).
        index: usize,
    },
    /// Finite inputs gave a non-finite output or next state (floating-point overflow, i.e. the
    /// loop has diverged far beyond any physical range).
    Overflow,
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::Measurement { index } => write!(f, "measurement y_p[{index}] is not finite"),
            Self::Reference { index } => write!(f, "reference r[{index}] is not finite"),
            Self::Overflow => f.write_str("controller output or state overflowed (non-finite)"),
        }
    }
}

impl core::error::Error for Fault {}

/// Why a reset was refused (the controller is left exactly as it was).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResetError {
    /// An argument (state, measurement, reference or current actuator value) is NaN or infinite.
    NonFiniteInput,
    /// No state assignment reproduces an arbitrary `u`: `C` restricted to the reset states does
    /// not have full row rank `n_u` (e.g. a static controller, order 0).
    NotReachable,
    /// The computed state overflowed.
    Overflow,
}

impl fmt::Display for ResetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NonFiniteInput => f.write_str("reset argument is not finite"),
            Self::NotReachable => f.write_str(
                "bumpless reset impossible: C restricted to the reset states does not have full row rank n_u",
            ),
            Self::Overflow => f.write_str("reset state overflowed"),
        }
    }
}

impl core::error::Error for ResetError {}
