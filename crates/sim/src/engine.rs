//! The sampled-data loop.
//!
//! At every sample `k = 0, 1, …, K` (`t = kτ`, `K = ⌊duration/τ⌋`):
//!
//! 1. sample the plant output `y_p(k) = h(kτ, x(k), w(k−1))` and add the noise n(k);
//! 2. evaluate the reference r(k) (steps apply for `kτ ≥` their time) and its prefilter;
//! 3. the control law computes `u(k)` from `y_p(k) + n(k)`, `r(k)` (and, for state-feedback laws,
//!    the plant state `x(k)`) and advances its state to `x_c(k+1)`;
//! 4. actuator limits (rate, then position) give the applied `u(k)`;
//! 5. record `t, r, y_p, u, x, x_c(k), s = S z, V = zᵀPz` with `z` assembled from `x(k)` and
//!    `x_c(k)` as the caller stated;
//! 6. hold `w(k) = u(k) + ξ(k)` (the matched disturbance enters as `H(u + ξ)`) and propagate the
//!    plant to `x(k+1)`.
//!
//! The loop runs one extra propagation after sample K so that `ΔV(K) = V(K+1) − V(K)` exists.
//! All buffers are allocated in [`Simulation::new`] and [`Simulation::new_trajectory`]:
//! [`Simulation::run_into`] does not allocate. Random terms are seeded, so results are
//! deterministic.

use crate::error::{Result, SimError, check_finite_slice, check_len};
use crate::law::{ControlLaw, StateLayout};
use crate::plant::{Integrator, Plant, Runner};
use crate::signal::{ActuatorLimits, Disturbance, DisturbanceState, Noise, NoiseState, Reference, ReferenceState};
use crate::trajectory::{DenseTrajectory, Signal, Trajectory};
use faer::Mat;
use odsmc_lti::linalg::check_shape;

/// Settings of one simulation run (the plant and the law are passed separately).
#[derive(Debug, Clone, Default)]
pub struct SimOptions {
    /// Sample time τ of the loop (s) — the controller's sample time.
    pub sample_time: f64,
    /// Duration (s); samples `k = 0 … ⌊duration/τ⌋` are recorded.
    pub duration: f64,
    /// Propagation of continuous plants (ignored for discrete ones). Default RK4, 10 sub-steps.
    pub integrator: Integrator,
    /// Intersample points per interval for dense output of continuous plants (0 = none).
    pub dense_points: usize,
    /// Initial plant state in physical coordinates (default zeros).
    pub initial_state: Option<Vec<f64>>,
    /// Initial controller state (default zeros).
    pub initial_controller_state: Option<Vec<f64>>,
    /// Reference (default r = 0 with the law's n_r channels).
    pub reference: Option<Reference>,
    /// Matched disturbance ξ(k) (default none).
    pub disturbance: Disturbance,
    /// Measurement noise (default none).
    pub noise: Option<Noise>,
    /// Actuator limits; `None` uses the model's own (if it defines any).
    pub limits: Option<ActuatorLimits>,
    /// Lyapunov matrix P and the state it refers to, for V and ΔV.
    pub lyapunov: Option<(Mat<f64>, StateLayout)>,
    /// Surface S and the state it acts on, for s = S z.
    pub surface: Option<(Mat<f64>, StateLayout)>,
}

/// A prepared simulation: plant runner, control law and all buffers.
pub struct Simulation {
    runner: Runner,
    law: Box<dyn ControlLaw + Send>,
    opts: SimOptions,
    nx: usize,
    nu: usize,
    ny: usize,
    nr: usize,
    nxc: usize,
    steps: usize,
    x0: Vec<f64>,
    names: (Vec<String>, Vec<String>, Vec<String>),
    limits: Option<ActuatorLimits>,
    ref_state: ReferenceState,
    dist_state: DisturbanceState,
    noise_state: Option<NoiseState>,
    // Work vectors.
    x: Vec<f64>,
    y: Vec<f64>,
    ym: Vec<f64>,
    r: Vec<f64>,
    u: Vec<f64>,
    u_prev: Vec<f64>,
    w: Vec<f64>,
    w_prev: Vec<f64>,
    xi: Vec<f64>,
    nv: Vec<f64>,
    xc: Vec<f64>,
    zp: Vec<f64>,
    zs: Vec<f64>,
    dense_buf: Vec<f64>,
}

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Simulation({} states, {} inputs, {} samples, {})", self.nx, self.nu, self.steps + 1, self.law.name())
    }
}

impl Simulation {
    /// Validates everything and allocates the buffers.
    ///
    /// # Errors
    /// Dimension mismatches between plant, law, reference, disturbance, noise, limits, P, S;
    /// invalid durations and sample times; integrator settings.
    pub fn new(plant: Plant, law: Box<dyn ControlLaw + Send>, opts: SimOptions) -> Result<Self> {
        let ts = opts.sample_time;
        if !(ts.is_finite() && ts > 0.0) {
            return Err(SimError::InvalidArgument {
                name: "sample_time".into(),
                reason: format!("must be a finite positive number of seconds, got {ts}"),
            });
        }
        if !(opts.duration.is_finite() && opts.duration >= 0.0) {
            return Err(SimError::InvalidArgument {
                name: "duration".into(),
                reason: format!("must be a finite number of seconds ≥ 0, got {}", opts.duration),
            });
        }
        let (nx, nu, ny) = (plant.nx(), plant.nu(), plant.ny());
        let names = (plant.state_names(), plant.input_names(), plant.output_names());
        if law.nu() != nu {
            return Err(SimError::DimensionMismatch {
                what: format!("control law `{}`", law.name()),
                expected: format!("{nu} outputs (the plant's inputs)"),
                found: format!("{} outputs", law.nu()),
            });
        }
        if let Some(lny) = law.ny() {
            if lny != ny {
                return Err(SimError::DimensionMismatch {
                    what: format!("control law `{}`", law.name()),
                    expected: format!("to read {ny} measured outputs (the plant's)"),
                    found: format!("reads {lny}"),
                });
            }
        }
        if let Some(lnx) = law.plant_state_dim() {
            if lnx != nx {
                return Err(SimError::DimensionMismatch {
                    what: format!("state-feedback law `{}`", law.name()),
                    expected: format!("to read {nx} plant states"),
                    found: format!("reads {lnx}"),
                });
            }
        }
        let nr = law.nr();
        let nxc = law.nstates();
        let steps = (opts.duration / ts * (1.0 + 1e-12)).floor() as usize;
        if steps > 50_000_000 {
            return Err(SimError::InvalidArgument {
                name: "duration".into(),
                reason: format!("{steps} samples is too many; shorten the run or raise the sample time"),
            });
        }
        let x0 = match &opts.initial_state {
            Some(v) => {
                check_len("initial_state", v.len(), nx)?;
                check_finite_slice("initial_state", v)?;
                v.clone()
            }
            None => vec![0.0; nx],
        };
        let mut law = law;
        if let Some(xc0) = &opts.initial_controller_state {
            law.set_initial_state(xc0)?;
        }
        let mut opts = opts;
        let reference = opts.reference.take().unwrap_or_else(|| Reference::zero(nr));
        if reference.width != nr {
            return Err(SimError::DimensionMismatch {
                what: "reference".into(),
                expected: format!("{nr} channels (the controller's reference inputs)"),
                found: format!("{} channels", reference.width),
            });
        }
        reference.validate()?;
        opts.reference = Some(reference);
        opts.disturbance.validate(nu)?;
        if let Some(n) = &opts.noise {
            check_len("noise level", n.level.len(), ny)?;
            check_finite_slice("noise level", &n.level)?;
        }
        let limits = opts.limits.clone().or_else(|| plant.actuator_limits());
        if let Some(l) = &limits {
            l.validate(nu)?;
        }
        let nz_of = |l: StateLayout| l.dim(nx, nxc);
        if let Some((p, l)) = &opts.lyapunov {
            let nz = nz_of(*l);
            check_shape("P", p.as_ref(), nz, nz, &format!("dim({}) square", l.describe()))?;
        }
        if let Some((s, l)) = &opts.surface {
            check_shape("S", s.as_ref(), s.nrows(), nz_of(*l), &format!("rows × dim({})", l.describe()))?;
        }
        let dense = if plant.is_continuous() { opts.dense_points } else { 0 };
        opts.dense_points = dense;
        let runner = Runner::new(plant, opts.integrator, ts, dense)?;
        let dist_state = DisturbanceState::new(&opts.disturbance);
        let noise_state = opts.noise.as_ref().map(NoiseState::new);
        let nzp = opts.lyapunov.as_ref().map_or(0, |(p, _)| p.nrows());
        let nzs = opts.surface.as_ref().map_or(0, |(s, _)| s.ncols());
        Ok(Self {
            runner,
            law,
            nx,
            nu,
            ny,
            nr,
            nxc,
            steps,
            x0,
            names,
            limits,
            ref_state: ReferenceState::new(nr),
            dist_state,
            noise_state,
            x: vec![0.0; nx],
            y: vec![0.0; ny],
            ym: vec![0.0; ny],
            r: vec![0.0; nr],
            u: vec![0.0; nu],
            u_prev: vec![0.0; nu],
            w: vec![0.0; nu],
            w_prev: vec![0.0; nu],
            xi: vec![0.0; nu],
            nv: vec![0.0; ny],
            xc: vec![0.0; nxc],
            zp: vec![0.0; nzp],
            zs: vec![0.0; nzs],
            dense_buf: vec![0.0; dense.saturating_sub(1) * nx],
            opts,
        })
    }

    /// Number of recorded samples `K + 1`.
    pub fn samples(&self) -> usize {
        self.steps + 1
    }

    /// The options in force.
    pub fn options(&self) -> &SimOptions {
        &self.opts
    }

    /// The control law.
    pub fn law(&self) -> &dyn ControlLaw {
        self.law.as_ref()
    }

    /// An empty trajectory with every buffer allocated for this simulation.
    pub fn new_trajectory(&self) -> Trajectory {
        let rows = self.steps + 1;
        let has_v = self.opts.lyapunov.is_some();
        let ns = self.opts.surface.as_ref().map_or(0, |(s, _)| s.nrows());
        let idx = |p: &str, n: usize| (1..=n).map(|i| format!("{p}{i}")).collect::<Vec<_>>();
        let dense = if self.opts.dense_points > 0 {
            let m = self.opts.dense_points;
            let pts = self.steps * m + 1;
            Some(DenseTrajectory { t: vec![0.0; pts], x: Signal::with_rows(self.nx, pts, self.names.0.clone()) })
        } else {
            None
        };
        Trajectory {
            ts: self.opts.sample_time,
            t: vec![0.0; rows],
            r: Signal::with_rows(self.nr, rows, idx("r", self.nr)),
            y: Signal::with_rows(self.ny, rows, self.names.2.clone()),
            u: Signal::with_rows(self.nu, rows, self.names.1.clone()),
            x: Signal::with_rows(self.nx, rows, self.names.0.clone()),
            s: Signal::with_rows(ns, rows, idx("s", ns)),
            v: if has_v { vec![0.0; rows] } else { Vec::new() },
            dv: if has_v { vec![0.0; rows] } else { Vec::new() },
            xc: Signal::with_rows(self.nxc, rows, idx("xc", self.nxc)),
            xi: Signal::with_rows(self.nu, rows, idx("xi", self.nu)),
            noise: Signal::with_rows(if self.noise_state.is_some() { self.ny } else { 0 }, rows, idx("n", self.ny)),
            dense,
            diverged_at: None,
            law: self.law.name(),
            lyapunov_state: self.opts.lyapunov.as_ref().map(|(_, l)| *l),
            surface_state: self.opts.surface.as_ref().map(|(_, l)| *l),
        }
    }

    /// Runs the simulation from the initial conditions and returns the trajectory.
    ///
    /// # Errors
    /// [`SimError::Integration`] if the adaptive integrator fails.
    pub fn run(&mut self) -> Result<Trajectory> {
        let mut tr = self.new_trajectory();
        self.run_into(&mut tr)?;
        Ok(tr)
    }

    fn lyap(&mut self) -> f64 {
        let Some((p, l)) = &self.opts.lyapunov else { return 0.0 };
        l.assemble(&self.x, &self.xc, &mut self.zp);
        let n = self.zp.len();
        let mut v = 0.0;
        for i in 0..n {
            let mut s = 0.0;
            for j in 0..n {
                s += p[(i, j)] * self.zp[j];
            }
            v += self.zp[i] * s;
        }
        v
    }

    /// Runs into a trajectory made by [`Simulation::new_trajectory`] (allocation-free).
    ///
    /// If the plant state stops being finite, the run stops: the trajectory is truncated to the
    /// samples recorded so far and [`Trajectory::diverged_at`] is set.
    ///
    /// # Errors
    /// [`SimError::Integration`] if the adaptive integrator fails; [`SimError::DimensionMismatch`]
    /// if `tr` was made by another simulation.
    pub fn run_into(&mut self, tr: &mut Trajectory) -> Result<()> {
        if tr.t.len() != self.steps + 1 || tr.x.width != self.nx {
            return Err(SimError::DimensionMismatch {
                what: "trajectory buffer".into(),
                expected: format!("{} rows from Simulation::new_trajectory", self.steps + 1),
                found: format!("{} rows", tr.t.len()),
            });
        }
        let ts = self.opts.sample_time;
        let reference = self.opts.reference.take().expect("reference set in new");
        self.x.copy_from_slice(&self.x0);
        self.law.reset();
        self.ref_state.reset();
        self.dist_state.reset(&self.opts.disturbance);
        if let Some(n) = &self.opts.noise {
            self.noise_state = Some(NoiseState::new(n));
        }
        self.u_prev.fill(0.0);
        self.w_prev.fill(0.0);
        tr.diverged_at = None;
        let m = self.opts.dense_points;
        let result = (|| -> Result<()> {
            for k in 0..=self.steps + 1 {
                let t = k as f64 * ts;
                self.xc.copy_from_slice(self.law.state());
                let v_now = self.lyap();
                if k > 0 && !tr.v.is_empty() {
                    tr.dv[k - 1] = v_now - tr.v[k - 1];
                }
                if k == self.steps + 1 {
                    break;
                }
                if self.x.iter().any(|v| !v.is_finite()) {
                    tr.diverged_at = Some(t);
                    self.truncate(tr, k);
                    return Ok(());
                }
                self.runner.output(t, &self.x, &self.w_prev, &mut self.y);
                self.ym.copy_from_slice(&self.y);
                if let (Some(ns), Some(n)) = (self.noise_state.as_mut(), self.opts.noise.as_ref()) {
                    ns.eval(n, &mut self.nv);
                    for (a, b) in self.ym.iter_mut().zip(&self.nv) {
                        *a += b;
                    }
                }
                self.ref_state.eval(&reference, t, ts, &mut self.r);
                self.law.compute(t, &self.ym, &self.r, &self.x, &mut self.u);
                if let Some(l) = &self.limits {
                    l.apply(&mut self.u, &self.u_prev, ts);
                }
                self.dist_state.eval(&self.opts.disturbance, t, ts, &mut self.xi);
                if k <= self.steps {
                    tr.t[k] = t;
                    tr.r.row_mut(k).copy_from_slice(&self.r);
                    tr.y.row_mut(k).copy_from_slice(&self.y);
                    tr.u.row_mut(k).copy_from_slice(&self.u);
                    tr.x.row_mut(k).copy_from_slice(&self.x);
                    tr.xc.row_mut(k).copy_from_slice(&self.xc);
                    tr.xi.row_mut(k).copy_from_slice(&self.xi);
                    if tr.noise.width > 0 {
                        tr.noise.row_mut(k).copy_from_slice(&self.nv);
                    }
                    if !tr.v.is_empty() {
                        tr.v[k] = v_now;
                    }
                    if let Some((s, l)) = &self.opts.surface {
                        l.assemble(&self.x, &self.xc, &mut self.zs);
                        let row = tr.s.row_mut(k);
                        for (i, o) in row.iter_mut().enumerate() {
                            let mut acc = 0.0;
                            for (j, z) in self.zs.iter().enumerate() {
                                acc += s[(i, j)] * z;
                            }
                            *o = acc;
                        }
                    }
                    if let Some(d) = tr.dense.as_mut() {
                        d.t[k * m] = t;
                        d.x.row_mut(k * m).copy_from_slice(&self.x);
                    }
                }
                for i in 0..self.nu {
                    self.w[i] = self.u[i] + self.xi[i];
                }
                self.runner.advance(t, ts, &mut self.x, &self.w, &mut self.dense_buf)?;
                if let Some(d) = tr.dense.as_mut() {
                    if k < self.steps {
                        for j in 1..m {
                            let idx = k * m + j;
                            d.t[idx] = t + j as f64 * ts / m as f64;
                            d.x.row_mut(idx).copy_from_slice(&self.dense_buf[(j - 1) * self.nx..j * self.nx]);
                        }
                    }
                }
                self.u_prev.copy_from_slice(&self.u);
                self.w_prev.copy_from_slice(&self.w);
            }
            Ok(())
        })();
        self.opts.reference = Some(reference);
        result
    }

    fn truncate(&self, tr: &mut Trajectory, rows: usize) {
        tr.t.truncate(rows);
        for s in [&mut tr.r, &mut tr.y, &mut tr.u, &mut tr.x, &mut tr.s, &mut tr.xc, &mut tr.xi, &mut tr.noise] {
            s.truncate(rows);
        }
        if !tr.v.is_empty() {
            tr.v.truncate(rows);
            tr.dv.truncate(rows);
            if let Some(last) = tr.dv.last_mut() {
                *last = f64::NAN;
            }
        }
        if let Some(d) = tr.dense.as_mut() {
            let keep = if rows == 0 { 0 } else { (rows - 1) * self.opts.dense_points + 1 };
            d.t.truncate(keep);
            d.x.truncate(keep);
        }
    }
}

/// One-call convenience: builds a [`Simulation`] and runs it.
///
/// # Errors
/// As [`Simulation::new`] and [`Simulation::run`].
pub fn simulate(plant: Plant, law: Box<dyn ControlLaw + Send>, opts: SimOptions) -> Result<Trajectory> {
    Simulation::new(plant, law, opts)?.run()
}
