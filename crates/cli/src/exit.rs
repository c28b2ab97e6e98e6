//! Exit codes of `odsmc` and the error that selects exit code 1.
//!
//! | code | meaning |
//! |---|---|
//! | 0 | success (a plant that violates an assumption is still a successful `analyze`) |
//! | 1 | the request is well formed but no controller exists (e.g. assumption A1 fails, an unstable fictitious zero), or a run failed its own acceptance check |
//! | 2 | error: unreadable or malformed input, invalid option, I/O failure |

use std::fmt;

/// Exit code for success.
pub const SUCCESS: u8 = 0;
/// Exit code when no controller exists or a run failed its acceptance check.
pub const NO_CONTROLLER: u8 = 1;
/// Exit code for errors (bad input, I/O).
pub const ERROR: u8 = 2;

/// Marks an error as "well-formed request, but the answer is no" (exit code 1).
#[derive(Debug)]
pub struct NoController(pub String);

impl fmt::Display for NoController {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for NoController {}

/// The exit code for an error returned by a subcommand.
pub fn code_for(e: &anyhow::Error) -> u8 {
    if e.chain().any(|c| c.downcast_ref::<NoController>().is_some()) { NO_CONTROLLER } else { ERROR }
}
