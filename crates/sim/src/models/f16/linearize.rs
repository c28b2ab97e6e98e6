//! Numerical linearisation of the longitudinal F-16 at a trim point, and the reduced pitch
//! model (α, q, θ) with input δe and output θ that the thesis designs on (§7.3).
//!
//! # Jacobians
//! Central differences, `∂f/∂x_j ≈ (f(x + h_j e_j) − f(x − h_j e_j)) / (2 h_j)`, truncation
//! error `O(h_j²)`. The steps ([`JacobianSteps::default`]) are absolute and chosen per variable
//! at about 1e-5 of the variable's operating scale, where the truncation error (∝ h²) and the
//! rounding error (∝ ε/h) of f64 are both near 1e-10 relative:
//!
//! | variable | step | scale |
//! |---|---|---|
//! | V_t | 1e-3 m/s | 100–270 m/s |
//! | α, θ | 1e-6 rad | 0.01–0.2 rad |
//! | q | 1e-6 rad/s | 0.1 rad/s |
//! | h | 1e-2 m | 1 km (density scale height ≈ 9 km) |
//! | P | 1e-4 % | 10–100 % |
//! | δe | 1e-6 rad | 0.01–0.4 rad |
//! | δe,c, δth | 1e-6 rad, 1e-6 | 0.01–0.4 rad, 0–1 |
//!
//! The tables are piecewise linear: exactly at a breakpoint the central difference returns
//! the mean of the two one-sided slopes. The elevator steps stay far inside the actuator's
//! rate limit (20.2 · 1e-6 rad/s ≪ 60°/s), so the actuator row is its linear lag.

use faer::Mat;
use odsmc_lti::StateSpace;

use super::F16Error;
use super::model::{ALPHA, ELEVATOR, F16Longitudinal, NU, NX, NY, Q, THETA};
use super::trim::TrimResult;
use crate::model::ContinuousModel;

/// Central-difference steps, one per state and input (units of the variable).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JacobianSteps {
    /// Steps for `[V_t (m/s), α (rad), θ (rad), q (rad/s), h (m), P (%), δe (rad)]`.
    pub state: [f64; NX],
    /// Steps for `[δe,c (rad), δth]`.
    pub input: [f64; NU],
}

impl Default for JacobianSteps {
    /// The per-variable steps of the module doc.
    fn default() -> Self {
        Self { state: [1e-3, 1e-6, 1e-6, 1e-6, 1e-2, 1e-4, 1e-6], input: [1e-6, 1e-6] }
    }
}

impl JacobianSteps {
    /// All steps multiplied by `factor`.
    pub fn scaled(&self, factor: f64) -> Self {
        Self { state: self.state.map(|h| h * factor), input: self.input.map(|h| h * factor) }
    }
}

/// The Jacobians of `ẋ = f(x, u)`, `y = h(x, u)` at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct Jacobians {
    /// `A = ∂f/∂x` (NX × NX).
    pub a: Mat<f64>,
    /// `B = ∂f/∂u` (NX × NU).
    pub b: Mat<f64>,
    /// `C = ∂h/∂x` (NY × NX).
    pub c: Mat<f64>,
    /// `D = ∂h/∂u` (NY × NU).
    pub d: Mat<f64>,
}

fn finite_all(name: &str, v: &[f64]) -> Result<(), F16Error> {
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(F16Error::InvalidArgument { name: format!("{name}[{i}]"), reason: format!("not finite ({x})") });
    }
    Ok(())
}

/// Central-difference Jacobians of `model` at `(x, u)` with the given steps.
///
/// # Errors
/// [`F16Error::InvalidArgument`] for non-finite `x`, `u`, non-positive steps, or a derivative
/// that is not finite (e.g. V_t = 0).
pub fn jacobians(
    model: &F16Longitudinal,
    x: &[f64; NX],
    u: &[f64; NU],
    steps: &JacobianSteps,
) -> Result<Jacobians, F16Error> {
    finite_all("x", x)?;
    finite_all("u", u)?;
    for (i, h) in steps.state.iter().chain(steps.input.iter()).enumerate() {
        if !(h.is_finite() && *h > 0.0) {
            return Err(F16Error::InvalidArgument {
                name: format!("step[{i}]"),
                reason: format!("finite-difference steps must be finite and positive, got {h}"),
            });
        }
    }
    let mut a = Mat::<f64>::zeros(NX, NX);
    let mut b = Mat::<f64>::zeros(NX, NU);
    let mut c = Mat::<f64>::zeros(NY, NX);
    let d = Mat::<f64>::zeros(NY, NU);
    for (j, &h) in steps.state.iter().enumerate() {
        let (mut xp, mut xm) = (*x, *x);
        xp[j] += h;
        xm[j] -= h;
        let (fp, fm) = (model.rates(&xp, u), model.rates(&xm, u));
        let (yp, ym) = (model.outputs(&xp), model.outputs(&xm));
        for i in 0..NX {
            a[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
        for i in 0..NY {
            c[(i, j)] = (yp[i] - ym[i]) / (2.0 * h);
        }
    }
    for (j, &h) in steps.input.iter().enumerate() {
        let (mut up, mut um) = (*u, *u);
        up[j] += h;
        um[j] -= h;
        let (fp, fm) = (model.rates(x, &up), model.rates(x, &um));
        for i in 0..NX {
            b[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    for (name, m) in [("A", &a), ("B", &b), ("C", &c)] {
        for i in 0..m.nrows() {
            for j in 0..m.ncols() {
                if !m[(i, j)].is_finite() {
                    return Err(F16Error::InvalidArgument {
                        name: "x".into(),
                        reason: format!("the Jacobian {name}[{i}][{j}] is not finite at this point (is V_t > 0?)"),
                    });
                }
            }
        }
    }
    Ok(Jacobians { a, b, c, d })
}

fn check_model_matches(model: &F16Longitudinal, trim: &TrimResult) -> Result<(), F16Error> {
    if model.xcg() != trim.condition.xcg {
        return Err(F16Error::InvalidArgument {
            name: "model".into(),
            reason: format!(
                "the model's x_cg = {} differs from the trim's x_cg = {}; linearise the model that was trimmed",
                model.xcg(),
                trim.condition.xcg
            ),
        });
    }
    Ok(())
}

/// The full linear model (7 states, 2 inputs, 6 outputs; SI units, continuous time) of
/// `model` at `trim`, with the model's signal names.
///
/// # Errors
/// [`F16Error::InvalidArgument`] if `model` has a different x_cg than the trim; errors of
/// [`jacobians`] and of the state-space construction.
pub fn linearize(model: &F16Longitudinal, trim: &TrimResult) -> Result<StateSpace, F16Error> {
    check_model_matches(model, trim)?;
    let j = jacobians(model, &trim.state, &trim.input, &JacobianSteps::default())?;
    let ss = StateSpace::new(j.a, j.b, j.c, Some(j.d), odsmc_lti::Domain::Continuous)?;
    Ok(ss.with_names(model.state_names(), model.input_names(), model.output_names())?)
}

/// The reduced (α, q, θ) pitch model of the thesis (§7.3): states `[α (rad), q (rad/s),
/// θ (rad)]`, input the elevator (symmetrical tailplane) deflection δe (rad) — the surface
/// position, the actuator is left out as in the thesis — and output θ (rad), `C = [0 0 1]`.
///
/// `A` and `B` are the (α, q, θ) rows and columns of the full Jacobian and its δe-position
/// column; V_t, h and P are frozen at the trim.
///
/// # Errors
/// As [`linearize`].
pub fn pitch_model(model: &F16Longitudinal, trim: &TrimResult) -> Result<StateSpace, F16Error> {
    check_model_matches(model, trim)?;
    let j = jacobians(model, &trim.state, &trim.input, &JacobianSteps::default())?;
    Ok(pitch_model_from(&j)?)
}

/// The (α, q, θ) / δe / θ model from full Jacobians (see [`pitch_model`]).
///
/// # Errors
/// Errors of the state-space construction (non-finite entries).
pub fn pitch_model_from(j: &Jacobians) -> Result<StateSpace, odsmc_lti::LtiError> {
    let idx = [ALPHA, Q, THETA];
    let a = Mat::from_fn(3, 3, |r, c| j.a[(idx[r], idx[c])]);
    let b = Mat::from_fn(3, 1, |r, _| j.a[(idx[r], ELEVATOR)]);
    let c = Mat::from_fn(1, 3, |_, c| if c == 2 { 1.0 } else { 0.0 });
    StateSpace::continuous(a, b, c)?.with_names(
        vec!["alpha [rad]".into(), "q [rad/s]".into(), "theta [rad]".into()],
        vec!["delta_e [rad]".into()],
        vec!["theta [rad]".into()],
    )
}
