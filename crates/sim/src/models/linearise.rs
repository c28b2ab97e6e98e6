//! Numerical linearisation and deviation (trim) coordinates for [`ContinuousModel`]s.
//!
//! A linear design works in deviations from an equilibrium `(x_e, u_e)` with `f(x_e, u_e) = 0`:
//! `δx = x − x_e`, `δu = u − u_e`, `δy = y − y_e`. [`Deviation`] wraps a model so that the
//! simulation engine (and the controller) see exactly these deviations: the controller's output
//! δu is mapped to the model input `u = u_e + δu`, and the measured output is `y − y_e`. For the
//! PVTOL this is `u₂ = g + δu₂` (hover thrust), see [`crate::models::pvtol`].

use crate::error::{Result, SimError, check_finite_slice, check_len};
use crate::model::ContinuousModel;
use crate::signal::ActuatorLimits;
use faer::Mat;
use odsmc_lti::StateSpace;
use std::cell::RefCell;

/// Jacobians `(A, B, C, D) = (∂f/∂x, ∂f/∂u, ∂h/∂x, ∂h/∂u)` at `(t, x0, u0)` by central
/// differences with steps `hᵢ = 1e-6 · max(1, |zᵢ|)` (truncation error O(h²) ≈ 1e-12 relative for
/// smooth models, rounding error O(ε/h) ≈ 1e-10), returned as a continuous-time system with the
/// model's signal names.
///
/// # Errors
/// Wrong lengths, non-finite operating point, or non-finite derivatives.
pub fn linearise(model: &dyn ContinuousModel, t: f64, x0: &[f64], u0: &[f64]) -> Result<StateSpace> {
    let (n, m, p) = (model.nx(), model.nu(), model.ny());
    check_len("linearisation state", x0.len(), n)?;
    check_len("linearisation input", u0.len(), m)?;
    check_finite_slice("linearisation state", x0)?;
    check_finite_slice("linearisation input", u0)?;
    let (mut a, mut b, mut c, mut d) = (Mat::zeros(n, n), Mat::zeros(n, m), Mat::zeros(p, n), Mat::zeros(p, m));
    let (mut fp, mut fm, mut yp, mut ym) = (vec![0.0; n], vec![0.0; n], vec![0.0; p], vec![0.0; p]);
    let mut x = x0.to_vec();
    let mut u = u0.to_vec();
    for j in 0..n + m {
        let (z0, h) =
            if j < n { (x0[j], 1e-6 * x0[j].abs().max(1.0)) } else { (u0[j - n], 1e-6 * u0[j - n].abs().max(1.0)) };
        let set = |v: f64, x: &mut Vec<f64>, u: &mut Vec<f64>| if j < n { x[j] = v } else { u[j - n] = v };
        set(z0 + h, &mut x, &mut u);
        model.derivative(t, &x, &u, &mut fp);
        model.output(t, &x, &u, &mut yp);
        set(z0 - h, &mut x, &mut u);
        model.derivative(t, &x, &u, &mut fm);
        model.output(t, &x, &u, &mut ym);
        set(z0, &mut x, &mut u);
        for i in 0..n {
            let v = (fp[i] - fm[i]) / (2.0 * h);
            if j < n { a[(i, j)] = v } else { b[(i, j - n)] = v }
        }
        for i in 0..p {
            let v = (yp[i] - ym[i]) / (2.0 * h);
            if j < n { c[(i, j)] = v } else { d[(i, j - n)] = v }
        }
    }
    let sys = StateSpace::new(a, b, c, Some(d), odsmc_lti::Domain::Continuous).map_err(|e| {
        SimError::InvalidArgument { name: "linearisation".into(), reason: format!("non-finite Jacobian: {e}") }
    })?;
    Ok(sys.with_names(model.state_names(), model.input_names(), model.output_names())?)
}

/// A model in deviation coordinates about `(x_e, u_e, y_e)`:
/// `δẋ = f(t, x_e + δx, u_e + δu)`, `δy = h(t, x_e + δx, u_e + δu) − y_e`.
///
/// Actuator limits of the inner model are shifted by `−u_e` so that they still bound the
/// physical input.
#[derive(Debug)]
pub struct Deviation<M> {
    /// The physical model.
    pub model: M,
    /// Equilibrium state x_e.
    pub x_eq: Vec<f64>,
    /// Equilibrium (trim) input u_e.
    pub u_eq: Vec<f64>,
    /// Output at the equilibrium y_e.
    pub y_eq: Vec<f64>,
    buf: RefCell<(Vec<f64>, Vec<f64>)>,
}

impl<M: ContinuousModel> Deviation<M> {
    /// Wraps `model` about `(x_eq, u_eq)`; `y_e = h(0, x_e, u_e)`.
    ///
    /// # Errors
    /// Wrong lengths or non-finite values.
    pub fn new(model: M, x_eq: Vec<f64>, u_eq: Vec<f64>) -> Result<Self> {
        check_len("equilibrium state", x_eq.len(), model.nx())?;
        check_len("equilibrium input", u_eq.len(), model.nu())?;
        check_finite_slice("equilibrium state", &x_eq)?;
        check_finite_slice("equilibrium input", &u_eq)?;
        let mut y_eq = vec![0.0; model.ny()];
        model.output(0.0, &x_eq, &u_eq, &mut y_eq);
        let buf = RefCell::new((vec![0.0; model.nx()], vec![0.0; model.nu()]));
        Ok(Self { model, x_eq, u_eq, y_eq, buf })
    }

    /// The physical input `u_e + δu` for a deviation input δu.
    pub fn physical_input(&self, du: &[f64]) -> Vec<f64> {
        self.u_eq.iter().zip(du).map(|(a, b)| a + b).collect()
    }
}

impl<M: ContinuousModel> ContinuousModel for Deviation<M> {
    fn nx(&self) -> usize {
        self.model.nx()
    }
    fn nu(&self) -> usize {
        self.model.nu()
    }
    fn ny(&self) -> usize {
        self.model.ny()
    }
    fn derivative(&self, t: f64, x: &[f64], u: &[f64], dx: &mut [f64]) {
        let mut b = self.buf.borrow_mut();
        let (xb, ub) = &mut *b;
        for i in 0..xb.len() {
            xb[i] = self.x_eq[i] + x[i];
        }
        for i in 0..ub.len() {
            ub[i] = self.u_eq[i] + u[i];
        }
        self.model.derivative(t, xb, ub, dx);
    }
    fn output(&self, t: f64, x: &[f64], u: &[f64], y: &mut [f64]) {
        let mut b = self.buf.borrow_mut();
        let (xb, ub) = &mut *b;
        for i in 0..xb.len() {
            xb[i] = self.x_eq[i] + x[i];
        }
        for i in 0..ub.len() {
            ub[i] = self.u_eq[i] + u[i];
        }
        self.model.output(t, xb, ub, y);
        for (o, e) in y.iter_mut().zip(&self.y_eq) {
            *o -= e;
        }
    }
    fn state_names(&self) -> Vec<String> {
        self.model.state_names().into_iter().map(|s| format!("δ{s}")).collect()
    }
    fn input_names(&self) -> Vec<String> {
        self.model.input_names().into_iter().map(|s| format!("δ{s}")).collect()
    }
    fn output_names(&self) -> Vec<String> {
        self.model.output_names().into_iter().map(|s| format!("δ{s}")).collect()
    }
    fn actuator_limits(&self) -> Option<ActuatorLimits> {
        self.model.actuator_limits().map(|l| ActuatorLimits {
            min: l.min.iter().zip(&self.u_eq).map(|(a, e)| a - e).collect(),
            max: l.max.iter().zip(&self.u_eq).map(|(a, e)| a - e).collect(),
            rate: l.rate,
        })
    }
}
