//! Plants of a sampled-data simulation and their propagation over one sample interval under a
//! zero-order hold.
//!
//! * [`Plant::Discrete`]: `x(k+1) = G x(k) + H w(k)`, exact at the samples (no intersample
//!   behaviour).
//! * [`Plant::ContinuousLti`]: `ẋ = A x + B w`, propagated exactly by the ZOH matrices
//!   `(e^{Aτ}, ∫₀^τ e^{As} ds B)` ([`Integrator::Exact`]) or numerically like a nonlinear model.
//! * [`Plant::Nonlinear`]: any [`ContinuousModel`] `ẋ = f(t, x, w)`, integrated by
//!   [`Integrator::Rk4`] (N fixed sub-steps) or [`Integrator::Dopri`] (adaptive).
//!
//! `w(k) = u(k) + ξ(k)` is the plant input held over `[kτ, (k+1)τ)`: the limited controller output
//! plus the matched disturbance.
//!
//! **Sampling convention.** `y(k) = h(kτ, x(k), w(k−1))`: the output is sampled at the instant
//! `kτ`, before the new input is applied (with `w(−1) = 0`). LTI plants must be strictly proper
//! (`D = 0`), so that no algebraic loop through the controller's feedthrough arises.

use crate::error::{Result, SimError};
use crate::integrate::{Dopri5, DopriSettings, Rk4, hermite};
use crate::model::ContinuousModel;
use crate::signal::ActuatorLimits;
use faer::Mat;
use odsmc_lti::StateSpace;
use odsmc_lti::expm::zoh;
use odsmc_lti::linalg::max_abs;

/// A continuous-time LTI system `ẋ = A x + B u`, `y = C x + D u` as a [`ContinuousModel`].
#[derive(Debug, Clone)]
pub struct LtiModel {
    sys: StateSpace,
}

impl LtiModel {
    /// Wraps a continuous-time state-space system.
    ///
    /// # Errors
    /// [`SimError::InvalidArgument`] if the system is discrete.
    pub fn new(sys: StateSpace) -> Result<Self> {
        if sys.is_discrete() {
            return Err(SimError::InvalidArgument {
                name: "plant".into(),
                reason: "LtiModel needs a continuous-time system; use Plant::Discrete for a discrete one".into(),
            });
        }
        Ok(Self { sys })
    }

    /// The wrapped system.
    pub fn system(&self) -> &StateSpace {
        &self.sys
    }
}

fn names_or(v: &[String], prefix: &str, n: usize) -> Vec<String> {
    if v.len() == n { v.to_vec() } else { (1..=n).map(|i| format!("{prefix}{i}")).collect() }
}

impl ContinuousModel for LtiModel {
    fn nx(&self) -> usize {
        self.sys.nstates()
    }
    fn nu(&self) -> usize {
        self.sys.ninputs()
    }
    fn ny(&self) -> usize {
        self.sys.noutputs()
    }
    fn derivative(&self, _t: f64, x: &[f64], u: &[f64], dx: &mut [f64]) {
        let (a, b) = (self.sys.a(), self.sys.b());
        for (i, d) in dx.iter_mut().enumerate() {
            let mut s = 0.0;
            for (j, v) in x.iter().enumerate() {
                s += a[(i, j)] * v;
            }
            for (j, v) in u.iter().enumerate() {
                s += b[(i, j)] * v;
            }
            *d = s;
        }
    }
    fn output(&self, _t: f64, x: &[f64], u: &[f64], y: &mut [f64]) {
        let (c, d) = (self.sys.c(), self.sys.d());
        for (i, o) in y.iter_mut().enumerate() {
            let mut s = 0.0;
            for (j, v) in x.iter().enumerate() {
                s += c[(i, j)] * v;
            }
            for (j, v) in u.iter().enumerate() {
                s += d[(i, j)] * v;
            }
            *o = s;
        }
    }
    fn state_names(&self) -> Vec<String> {
        names_or(&self.sys.state_names, "x", self.nx())
    }
    fn input_names(&self) -> Vec<String> {
        names_or(&self.sys.input_names, "u", self.nu())
    }
    fn output_names(&self) -> Vec<String> {
        names_or(&self.sys.output_names, "y", self.ny())
    }
}

/// The plant of a simulation.
pub enum Plant {
    /// A discrete-time LTI plant; its sample time must equal the controller's.
    Discrete(StateSpace),
    /// A continuous-time LTI plant under zero-order hold.
    ContinuousLti(StateSpace),
    /// A (nonlinear) continuous-time model under zero-order hold.
    Nonlinear(Box<dyn ContinuousModel + Send>),
}

impl std::fmt::Debug for Plant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Plant::Discrete(s) => f.debug_tuple("Discrete").field(s).finish(),
            Plant::ContinuousLti(s) => f.debug_tuple("ContinuousLti").field(s).finish(),
            Plant::Nonlinear(m) => write!(f, "Nonlinear({} states, {} inputs, {} outputs)", m.nx(), m.nu(), m.ny()),
        }
    }
}

impl Plant {
    /// A nonlinear plant from any model.
    pub fn nonlinear<M: ContinuousModel + Send + 'static>(m: M) -> Self {
        Plant::Nonlinear(Box::new(m))
    }

    /// A plant from a state-space system: discrete or continuous by its domain.
    pub fn lti(sys: StateSpace) -> Self {
        if sys.is_discrete() { Plant::Discrete(sys) } else { Plant::ContinuousLti(sys) }
    }

    /// Number of states.
    pub fn nx(&self) -> usize {
        match self {
            Plant::Discrete(s) | Plant::ContinuousLti(s) => s.nstates(),
            Plant::Nonlinear(m) => m.nx(),
        }
    }
    /// Number of inputs.
    pub fn nu(&self) -> usize {
        match self {
            Plant::Discrete(s) | Plant::ContinuousLti(s) => s.ninputs(),
            Plant::Nonlinear(m) => m.nu(),
        }
    }
    /// Number of outputs.
    pub fn ny(&self) -> usize {
        match self {
            Plant::Discrete(s) | Plant::ContinuousLti(s) => s.noutputs(),
            Plant::Nonlinear(m) => m.ny(),
        }
    }
    /// `true` for a continuous-time plant (intersample behaviour exists).
    pub fn is_continuous(&self) -> bool {
        !matches!(self, Plant::Discrete(_))
    }
    /// State names (with units where the model gives them).
    pub fn state_names(&self) -> Vec<String> {
        match self {
            Plant::Discrete(s) | Plant::ContinuousLti(s) => names_or(&s.state_names, "x", s.nstates()),
            Plant::Nonlinear(m) => m.state_names(),
        }
    }
    /// Input names.
    pub fn input_names(&self) -> Vec<String> {
        match self {
            Plant::Discrete(s) | Plant::ContinuousLti(s) => names_or(&s.input_names, "u", s.ninputs()),
            Plant::Nonlinear(m) => m.input_names(),
        }
    }
    /// Output names.
    pub fn output_names(&self) -> Vec<String> {
        match self {
            Plant::Discrete(s) | Plant::ContinuousLti(s) => names_or(&s.output_names, "y", s.noutputs()),
            Plant::Nonlinear(m) => m.output_names(),
        }
    }
    /// Actuator limits the model defines (none for LTI plants).
    pub fn actuator_limits(&self) -> Option<ActuatorLimits> {
        match self {
            Plant::Nonlinear(m) => m.actuator_limits(),
            _ => None,
        }
    }
}

/// How a continuous plant is propagated over one sample interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    /// Classical RK4 with this many equal sub-steps per sample interval (≥ 1).
    Rk4 {
        /// Sub-steps per sample interval.
        substeps: usize,
    },
    /// Adaptive Dormand–Prince 5(4).
    Dopri(DopriSettings),
    /// Exact ZOH propagation (matrix exponential); continuous LTI plants only.
    Exact,
}

impl Default for Integrator {
    fn default() -> Self {
        Integrator::Rk4 { substeps: 10 }
    }
}

/// Propagation machinery, built once per simulation (all allocation happens here).
pub(crate) enum Runner {
    Discrete { g: Mat<f64>, h: Mat<f64>, c: Mat<f64>, tmp: Vec<f64> },
    Exact { phi: Mat<f64>, gam: Mat<f64>, c: Mat<f64>, dense: Vec<(Mat<f64>, Mat<f64>)>, tmp: Vec<f64> },
    Rk4 { model: Box<dyn ContinuousModel + Send>, ws: Rk4, substeps: usize, x0: Vec<f64>, f0: Vec<f64>, f1: Vec<f64> },
    Dopri { model: Box<dyn ContinuousModel + Send>, ws: Dopri5 },
}

fn lti_output(c: &Mat<f64>, x: &[f64], y: &mut [f64]) {
    for (i, o) in y.iter_mut().enumerate() {
        let mut s = 0.0;
        for (j, v) in x.iter().enumerate() {
            s += c[(i, j)] * v;
        }
        *o = s;
    }
}

fn lti_step(g: &Mat<f64>, h: &Mat<f64>, x: &[f64], w: &[f64], out: &mut [f64]) {
    for (i, o) in out.iter_mut().enumerate() {
        let mut s = 0.0;
        for (j, v) in x.iter().enumerate() {
            s += g[(i, j)] * v;
        }
        for (j, v) in w.iter().enumerate() {
            s += h[(i, j)] * v;
        }
        *o = s;
    }
}

fn strictly_proper(s: &StateSpace) -> Result<()> {
    if max_abs(s.d()) != 0.0 {
        return Err(SimError::InvalidArgument {
            name: "plant D".into(),
            reason: "the sampled-data simulation needs a strictly proper plant (D = 0): y(k) is sampled before \
                     u(k) is applied"
                .into(),
        });
    }
    Ok(())
}

impl Runner {
    /// `dense` = intersample points per interval (0 = none).
    pub(crate) fn new(plant: Plant, integrator: Integrator, ts: f64, dense: usize) -> Result<Self> {
        let nx = plant.nx();
        let numeric = |model: Box<dyn ContinuousModel + Send>| -> Result<Runner> {
            match integrator {
                Integrator::Rk4 { substeps } => {
                    if substeps == 0 {
                        return Err(SimError::InvalidArgument {
                            name: "substeps".into(),
                            reason: "RK4 needs at least 1 sub-step per sample interval".into(),
                        });
                    }
                    Ok(Runner::Rk4 {
                        model,
                        ws: Rk4::new(nx),
                        substeps,
                        x0: vec![0.0; nx],
                        f0: vec![0.0; nx],
                        f1: vec![0.0; nx],
                    })
                }
                Integrator::Dopri(s) => {
                    let s = DopriSettings { h_max: s.h_max.min(ts), ..s };
                    Ok(Runner::Dopri { model, ws: Dopri5::new(nx, s)? })
                }
                Integrator::Exact => Err(SimError::InvalidArgument {
                    name: "integrator".into(),
                    reason: "exact ZOH propagation is only available for LTI plants; use rk4 or dopri".into(),
                }),
            }
        };
        match plant {
            Plant::Discrete(s) => {
                strictly_proper(&s)?;
                let pts = s.ts().unwrap_or(ts);
                if (pts - ts).abs() > 1e-9 * ts {
                    return Err(SimError::InvalidArgument {
                        name: "sample_time".into(),
                        reason: format!(
                            "the discrete plant has sample time {pts} s but the loop runs at {ts} s; discretise \
                             the continuous model at the controller's sample time"
                        ),
                    });
                }
                Ok(Runner::Discrete {
                    g: s.a().to_owned(),
                    h: s.b().to_owned(),
                    c: s.c().to_owned(),
                    tmp: vec![0.0; nx],
                })
            }
            Plant::ContinuousLti(s) => {
                strictly_proper(&s)?;
                if integrator == Integrator::Exact {
                    let (phi, gam) = zoh(s.a(), s.b(), ts)?;
                    let mut dv = Vec::new();
                    for j in 1..dense.max(1) {
                        dv.push(zoh(s.a(), s.b(), ts * j as f64 / dense as f64)?);
                    }
                    Ok(Runner::Exact { phi, gam, c: s.c().to_owned(), dense: dv, tmp: vec![0.0; nx] })
                } else {
                    numeric(Box::new(LtiModel::new(s)?))
                }
            }
            Plant::Nonlinear(m) => numeric(m),
        }
    }

    /// `y = h(t, x, w_prev)`.
    pub(crate) fn output(&self, t: f64, x: &[f64], w_prev: &[f64], y: &mut [f64]) {
        match self {
            Runner::Discrete { c, .. } | Runner::Exact { c, .. } => lti_output(c, x, y),
            Runner::Rk4 { model, .. } | Runner::Dopri { model, .. } => model.output(t, x, w_prev, y),
        }
    }

    /// Advances `x` from `t0` to `t0 + ts` with the held input `w`. If `dense` is non-empty it
    /// receives the states at `t0 + j·ts/M`, `j = 1 … M−1` (row-major, `(M−1)·nx` entries).
    pub(crate) fn advance(&mut self, t0: f64, ts: f64, x: &mut [f64], w: &[f64], dense: &mut [f64]) -> Result<()> {
        let nx = x.len();
        let m_pts = dense.len().checked_div(nx).map_or(0, |q| q + 1);
        match self {
            Runner::Discrete { g, h, tmp, .. } => {
                lti_step(g, h, x, w, tmp);
                x.copy_from_slice(tmp);
            }
            Runner::Exact { phi, gam, dense: dm, tmp, .. } => {
                for (j, (p, g)) in dm.iter().enumerate() {
                    if (j + 1) * nx <= dense.len() {
                        lti_step(p, g, x, w, &mut dense[j * nx..(j + 1) * nx]);
                    }
                }
                lti_step(phi, gam, x, w, tmp);
                x.copy_from_slice(tmp);
            }
            Runner::Rk4 { model, ws, substeps, x0, f0, f1 } => {
                let n = *substeps;
                let h = ts / n as f64;
                let mut f = |t: f64, xs: &[f64], dx: &mut [f64]| model.derivative(t, xs, w, dx);
                let mut next = 1usize; // next dense grid index
                for i in 0..n {
                    let ta = t0 + i as f64 * h;
                    x0.copy_from_slice(x);
                    ws.step(&mut f, ta, h, x);
                    if m_pts > 1 {
                        f0.copy_from_slice(ws.start_slope());
                        f(ta + h, x, f1);
                        // Grid points t0 + j ts/M inside (ta, ta + h].
                        while next < m_pts {
                            let tj = next as f64 * ts / m_pts as f64;
                            let th = (tj - i as f64 * h) / h;
                            if th > 1.0 + 1e-12 {
                                break;
                            }
                            hermite(th.clamp(0.0, 1.0), h, x0, f0, x, f1, &mut dense[(next - 1) * nx..next * nx]);
                            next += 1;
                        }
                    }
                }
            }
            Runner::Dopri { model, ws } => {
                let mut f = |t: f64, xs: &[f64], dx: &mut [f64]| model.derivative(t, xs, w, dx);
                let mut next = 1usize;
                ws.integrate(&mut f, t0, t0 + ts, x, |ta, tb, s| {
                    while next < m_pts {
                        let tj = t0 + next as f64 * ts / m_pts as f64;
                        if tj > tb + 1e-12 * ts {
                            break;
                        }
                        let th = if tb > ta { ((tj - ta) / (tb - ta)).clamp(0.0, 1.0) } else { 1.0 };
                        s.dense(th, &mut dense[(next - 1) * nx..next * nx]);
                        next += 1;
                    }
                })?;
            }
        }
        Ok(())
    }
}
