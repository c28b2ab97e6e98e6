//! Recorded signals of a simulation and their CSV export.
//!
//! One row per sample `k = 0 … K`, `K = ⌊duration/τ⌋`, `t = kτ`. The CSV columns are, in this
//! order (a contract used by external checks):
//!
//! `t`, `r_1…`, `y_1…`, `u_1…`, `x_1…`, `s_1…` (if a surface was given), `V`, `dV` (if a Lyapunov
//! matrix was given), then the extra signals `xc_1…` (controller state), `xi_1…` (matched
//! disturbance ξ(k)) and `n_1…` (measurement noise, if any).
//!
//! * `y_i` is the plant output `y_p(k)` (noise-free; the controller read `y_p(k) + n(k)`);
//! * `u_i` is the input applied over `[kτ, (k+1)τ)` after actuator limits (ξ not included);
//! * `x_i` is the plant state in the plant's physical coordinates;
//! * `V(k) = zᵀPz` and `dV(k) = V(k+1) − V(k)`, with z the state the caller said P refers to
//!   (see [`crate::law::StateLayout`]); the engine propagates one sample past the end so that the
//!   last row has a `dV`.

use crate::error::{Result, SimError};
use crate::law::StateLayout;
use std::fmt::Write as _;
use std::path::Path;

/// A vector signal sampled on the trajectory's time grid, stored row-major.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Signal {
    /// Number of channels.
    pub width: usize,
    /// Row-major samples (`rows × width`).
    pub data: Vec<f64>,
    /// Channel names (with units where known).
    pub names: Vec<String>,
}

impl Signal {
    pub(crate) fn with_rows(width: usize, rows: usize, names: Vec<String>) -> Self {
        Self { width, data: vec![0.0; width * rows], names }
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.data.len().checked_div(self.width).unwrap_or(0)
    }

    /// Row k.
    pub fn row(&self, k: usize) -> &[f64] {
        &self.data[k * self.width..(k + 1) * self.width]
    }

    pub(crate) fn row_mut(&mut self, k: usize) -> &mut [f64] {
        let w = self.width;
        &mut self.data[k * w..(k + 1) * w]
    }

    /// Channel i at sample k.
    pub fn at(&self, k: usize, i: usize) -> f64 {
        self.data[k * self.width + i]
    }

    /// Channel i over all samples.
    pub fn column(&self, i: usize) -> Vec<f64> {
        (0..self.rows()).map(|k| self.at(k, i)).collect()
    }

    /// Largest |entry| over all channels and samples (0 if empty; NaN-free data assumed).
    pub fn max_abs(&self) -> f64 {
        self.data.iter().fold(0.0, |m, v| m.max(v.abs()))
    }

    pub(crate) fn truncate(&mut self, rows: usize) {
        self.data.truncate(rows * self.width);
    }
}

/// States at the intersample grid `t = kτ + jτ/M` (dense output of the integrator).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DenseTrajectory {
    /// Time grid.
    pub t: Vec<f64>,
    /// Plant states on the grid.
    pub x: Signal,
}

/// Everything a simulation recorded.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// Sample time τ (s).
    pub ts: f64,
    /// Sample times `kτ`.
    pub t: Vec<f64>,
    /// Reference fed to the controller (after any prefilter).
    pub r: Signal,
    /// Plant outputs `y_p(k)` (noise-free).
    pub y: Signal,
    /// Applied inputs `u(k)` (after actuator limits).
    pub u: Signal,
    /// Plant states (physical coordinates).
    pub x: Signal,
    /// Sliding function `s(k) = S z(k)` (width 0 if no surface was given).
    pub s: Signal,
    /// `V(k)` (empty if no P was given).
    pub v: Vec<f64>,
    /// `ΔV(k) = V(k+1) − V(k)` (empty if no P was given).
    pub dv: Vec<f64>,
    /// Controller states `x_c(k)`.
    pub xc: Signal,
    /// Matched disturbance `ξ(k)`.
    pub xi: Signal,
    /// Measurement noise `n(k)` (width 0 if none).
    pub noise: Signal,
    /// Intersample states, if dense output was requested for a continuous plant.
    pub dense: Option<DenseTrajectory>,
    /// First sample time at which the state stopped being finite (the run stopped there and the
    /// signals end at the previous sample).
    pub diverged_at: Option<f64>,
    /// Description of the control law.
    pub law: String,
    /// The state P refers to, if V was recorded.
    pub lyapunov_state: Option<StateLayout>,
    /// The state S acts on, if s was recorded.
    pub surface_state: Option<StateLayout>,
}

fn push_num(out: &mut String, v: f64) {
    // `{}` prints the shortest representation that round-trips exactly.
    let _ = write!(out, ",{v}");
}

impl Trajectory {
    /// Number of recorded samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// `true` if nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The CSV header (see the module documentation for the column order).
    pub fn csv_header(&self) -> Vec<String> {
        let mut h = vec!["t".to_string()];
        let mut add = |p: &str, n: usize| h.extend((1..=n).map(|i| format!("{p}_{i}")));
        add("r", self.r.width);
        add("y", self.y.width);
        add("u", self.u.width);
        add("x", self.x.width);
        add("s", self.s.width);
        if !self.v.is_empty() {
            h.push("V".into());
            h.push("dV".into());
        }
        let mut add = |p: &str, n: usize| h.extend((1..=n).map(|i| format!("{p}_{i}")));
        add("xc", self.xc.width);
        add("xi", self.xi.width);
        add("n", self.noise.width);
        h
    }

    /// The whole trajectory as CSV text with a header row.
    pub fn to_csv(&self) -> String {
        let mut out = self.csv_header().join(",");
        out.push('\n');
        for k in 0..self.len() {
            let _ = write!(out, "{}", self.t[k]);
            for sig in [&self.r, &self.y, &self.u, &self.x, &self.s] {
                for i in 0..sig.width {
                    push_num(&mut out, sig.at(k, i));
                }
            }
            if !self.v.is_empty() {
                push_num(&mut out, self.v[k]);
                push_num(&mut out, self.dv[k]);
            }
            for sig in [&self.xc, &self.xi, &self.noise] {
                for i in 0..sig.width {
                    push_num(&mut out, sig.at(k, i));
                }
            }
            out.push('\n');
        }
        out
    }

    /// Writes [`Trajectory::to_csv`] to a file.
    ///
    /// # Errors
    /// [`SimError::Io`] if the file cannot be written.
    pub fn write_csv(&self, path: &Path) -> Result<()> {
        std::fs::write(path, self.to_csv())
            .map_err(|e| SimError::Io { path: path.display().to_string(), reason: e.to_string() })
    }

    /// Dense intersample CSV (`t`, `x_1…`), or `None` without dense output.
    pub fn dense_csv(&self) -> Option<String> {
        let d = self.dense.as_ref()?;
        let mut out = std::iter::once("t".to_string())
            .chain((1..=d.x.width).map(|i| format!("x_{i}")))
            .collect::<Vec<_>>()
            .join(",");
        out.push('\n');
        for (k, t) in d.t.iter().enumerate() {
            let _ = write!(out, "{t}");
            for i in 0..d.x.width {
                push_num(&mut out, d.x.at(k, i));
            }
            out.push('\n');
        }
        Some(out)
    }

    /// Index of the first sample with `t ≥ t0` (slack as in [`crate::signal::reached`]).
    pub fn index_at(&self, t0: f64) -> usize {
        self.t.partition_point(|&t| !crate::signal::reached(t, t0, self.ts))
    }
}
