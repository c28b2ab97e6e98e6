//! The interface of continuous-time (possibly nonlinear) plant models.
//!
//! A model is `ẋ = f(t, x, u)`, `y = h(t, x, u)` in the model's own physical units (documented on
//! each model). The simulation engine holds `u` constant between samples (zero-order hold) and
//! integrates `f` with RK4 sub-steps or Dormand–Prince.

/// A continuous-time plant `ẋ = f(t, x, u)`, `y = h(t, x, u)`.
pub trait ContinuousModel {
    /// Number of states.
    fn nx(&self) -> usize;
    /// Number of inputs.
    fn nu(&self) -> usize;
    /// Number of measured outputs.
    fn ny(&self) -> usize;
    /// Writes `f(t, x, u)` into `dx` (length `nx`). Must not allocate or panic for finite inputs.
    fn derivative(&self, t: f64, x: &[f64], u: &[f64], dx: &mut [f64]);
    /// Writes `h(t, x, u)` into `y` (length `ny`).
    fn output(&self, t: f64, x: &[f64], u: &[f64], y: &mut [f64]);
    /// Names of the states with units, e.g. `"alpha [rad]"` (default: `x1`, `x2`, …).
    fn state_names(&self) -> Vec<String> {
        (1..=self.nx()).map(|i| format!("x{i}")).collect()
    }
    /// Names of the inputs with units (default: `u1`, …).
    fn input_names(&self) -> Vec<String> {
        (1..=self.nu()).map(|i| format!("u{i}")).collect()
    }
    /// Names of the outputs with units (default: `y1`, …).
    fn output_names(&self) -> Vec<String> {
        (1..=self.ny()).map(|i| format!("y{i}")).collect()
    }
    /// Actuator limits of the model's inputs (position saturation and rate limits), which the
    /// simulation engine applies to the controller output unless the caller overrides them.
    /// Default: none.
    fn actuator_limits(&self) -> Option<crate::signal::ActuatorLimits> {
        None
    }
}
