//! Performance figures of a response: step metrics and signal maxima.
//!
//! **Step metrics** of a response y(t) to a step from `y₀ = y(t_step)` towards the target value
//! `y*` (step size `Δ = y* − y₀ ≠ 0`), over the samples `t_step ≤ t ≤ t_end`:
//!
//! * overshoot `= max(0, maxₜ (y − y*)·sign Δ) / |Δ| · 100 %`;
//! * rise time (10–90 %) `= t₉₀ − t₁₀`, with `t_p` the first time `(y − y₀)/Δ ≥ p`, linearly
//!   interpolated between samples (`None` if 90 % is never reached);
//! * settling time for a band b (fraction of |Δ|) `= T − t_step`, with T the last time
//!   `|y − y*| = b|Δ|` is crossed from outside the band (interpolated), `0` if the response never
//!   leaves the band, `None` if it is outside the band at `t_end` (not settled within the window);
//! * steady-state error `= y* − y(t_end)`.

use crate::error::{Result, SimError};
use crate::trajectory::Trajectory;

/// Step-response figures (see the module documentation for the definitions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepMetrics {
    /// y at the step time.
    pub initial: f64,
    /// Target value y*.
    pub target: f64,
    /// Overshoot in percent of the step size.
    pub overshoot_percent: f64,
    /// Peak value of y in the direction of the step.
    pub peak: f64,
    /// 10–90 % rise time (s).
    pub rise_time: Option<f64>,
    /// 2 % settling time (s).
    pub settling_time_2pct: Option<f64>,
    /// The caller's band (fraction of |Δ|).
    pub band: f64,
    /// Settling time for the caller's band (s).
    pub settling_time_band: Option<f64>,
    /// `y* − y(t_end)`.
    pub steady_state_error: f64,
}

fn first_crossing(t: &[f64], f: &[f64], level: f64) -> Option<f64> {
    if f.first().is_some_and(|&v| v >= level) {
        return Some(t[0]);
    }
    for i in 1..f.len() {
        if f[i] >= level {
            let (a, b) = (f[i - 1], f[i]);
            let th = if b > a { (level - a) / (b - a) } else { 1.0 };
            return Some(t[i - 1] + th * (t[i] - t[i - 1]));
        }
    }
    None
}

fn settling(t: &[f64], e: &[f64], band: f64) -> Option<f64> {
    let n = e.len();
    let last_out = (0..n).rev().find(|&i| e[i] > band);
    match last_out {
        None => Some(0.0),
        Some(i) if i + 1 == n => None,
        Some(i) => {
            let (a, b) = (e[i], e[i + 1]);
            let th = if a > b { (a - band) / (a - b) } else { 1.0 };
            Some(t[i] + th * (t[i + 1] - t[i]) - t[0])
        }
    }
}

/// Step metrics of the samples `(t, y)` (the window starts at the step: `t[0] = t_step`)
/// towards `target`, with the 2 % band and the caller's `band` (fraction of the step size).
///
/// # Errors
/// [`SimError::InvalidArgument`] for fewer than 2 samples, mismatched lengths, a zero step size
/// or a band outside (0, 1).
pub fn step_metrics(t: &[f64], y: &[f64], target: f64, band: f64) -> Result<StepMetrics> {
    if t.len() != y.len() || t.len() < 2 {
        return Err(SimError::InvalidArgument {
            name: "step response".into(),
            reason: format!("needs ≥ 2 samples of t and y of equal length, got {} and {}", t.len(), y.len()),
        });
    }
    if !(band > 0.0 && band < 1.0) {
        return Err(SimError::InvalidArgument {
            name: "band".into(),
            reason: format!("the settling band is a fraction of the step size in (0, 1), got {band}"),
        });
    }
    let y0 = y[0];
    let delta = target - y0;
    if delta.abs() <= 1e-300 || !delta.is_finite() {
        return Err(SimError::InvalidArgument {
            name: "step".into(),
            reason: format!("the step size y* − y(t_step) = {delta} must be non-zero and finite"),
        });
    }
    let sg = delta.signum();
    let norm: Vec<f64> = y.iter().map(|v| (v - y0) / delta).collect();
    let err: Vec<f64> = y.iter().map(|v| (v - target).abs() / delta.abs()).collect();
    let (mut peak, mut over) = (y0, 0.0_f64);
    for &v in y {
        if (v - peak) * sg > 0.0 {
            peak = v;
        }
        over = over.max((v - target) * sg);
    }
    let rise = match (first_crossing(t, &norm, 0.1), first_crossing(t, &norm, 0.9)) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    Ok(StepMetrics {
        initial: y0,
        target,
        overshoot_percent: over / delta.abs() * 100.0,
        peak,
        rise_time: rise,
        settling_time_2pct: settling(t, &err, 0.02),
        band,
        settling_time_band: settling(t, &err, band),
        steady_state_error: target - y[y.len() - 1],
    })
}

/// Maxima of a run over `t ≥ from`.
#[derive(Debug, Clone, PartialEq)]
pub struct RunMetrics {
    /// max |u_i| per input.
    pub max_abs_u: Vec<f64>,
    /// max |s_i| over all channels (`None` without a surface).
    pub max_abs_s: Option<f64>,
    /// max V (`None` without P).
    pub max_v: Option<f64>,
    /// max |ΔV| (`None` without P).
    pub max_abs_dv: Option<f64>,
    /// max ‖x‖₂ of the plant state.
    pub max_state_norm: f64,
    /// ‖x‖₂ at the last sample.
    pub final_state_norm: f64,
}

fn max_abs(it: impl Iterator<Item = f64>) -> f64 {
    it.fold(0.0, |m, v| if v.is_nan() { f64::NAN } else { m.max(v.abs()) })
}

impl Trajectory {
    /// Maxima over the samples with `t ≥ from` (NaN propagates, so a diverged run shows).
    pub fn run_metrics(&self, from: f64) -> RunMetrics {
        let k0 = self.index_at(from);
        let rows = k0..self.len();
        let norm = |k: usize| self.x.row(k).iter().map(|v| v * v).sum::<f64>().sqrt();
        RunMetrics {
            max_abs_u: (0..self.u.width).map(|i| max_abs(rows.clone().map(|k| self.u.at(k, i)))).collect(),
            max_abs_s: (self.s.width > 0).then(|| max_abs(rows.clone().flat_map(|k| self.s.row(k).to_vec()))),
            max_v: (!self.v.is_empty()).then(|| self.v[k0..].iter().fold(f64::NEG_INFINITY, |m, &v| m.max(v))),
            max_abs_dv: (!self.dv.is_empty()).then(|| max_abs(self.dv[k0..].iter().copied())),
            max_state_norm: rows.clone().map(norm).fold(0.0, f64::max),
            final_state_norm: if self.is_empty() { 0.0 } else { norm(self.len() - 1) },
        }
    }

    /// Step metrics of output `output` for the step at `t_step`, over `t_step ≤ t ≤ t_end`
    /// (default: the end of the run). The target is reference channel `reference` at the end of
    /// the window, or `target` if given (for plants whose output is not the reference channel).
    ///
    /// # Errors
    /// Indices out of range, an empty window, or as [`step_metrics`].
    pub fn step_metrics(
        &self,
        output: usize,
        reference: Option<usize>,
        target: Option<f64>,
        t_step: f64,
        t_end: Option<f64>,
        band: f64,
    ) -> Result<StepMetrics> {
        if output >= self.y.width {
            return Err(SimError::InvalidArgument {
                name: "output".into(),
                reason: format!("index {output} out of range (the plant has {} outputs)", self.y.width),
            });
        }
        let k0 = self.index_at(t_step);
        let k1 = t_end.map_or(self.len(), |te| self.index_at(te + 0.5 * self.ts).min(self.len()));
        if k1 <= k0 + 1 {
            return Err(SimError::InvalidArgument {
                name: "window".into(),
                reason: format!("no samples between t = {t_step} s and the window end"),
            });
        }
        let tgt = match (target, reference) {
            (Some(v), _) => v,
            (None, Some(j)) if j < self.r.width => self.r.at(k1 - 1, j),
            _ => {
                return Err(SimError::InvalidArgument {
                    name: "reference".into(),
                    reason: "give a target value or a valid reference channel".into(),
                });
            }
        };
        let y: Vec<f64> = (k0..k1).map(|k| self.y.at(k, output)).collect();
        step_metrics(&self.t[k0..k1], &y, tgt, band)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_order_step_has_textbook_figures() {
        // y = 1 − e^{−t/T}, T = 0.5: rise time 10–90 % = T ln 9, 2 % settling = T ln 50,
        // no overshoot. Sampled at 1 ms: interpolation error ≤ (1 ms)²/T-order ≈ 1e-6 s.
        let tc = 0.5;
        let t: Vec<f64> = (0..=5000).map(|k| k as f64 * 1e-3).collect();
        let y: Vec<f64> = t.iter().map(|t| 1.0 - (-t / tc).exp()).collect();
        let m = step_metrics(&t, &y, 1.0, 0.05).unwrap();
        assert!((m.rise_time.unwrap() - tc * 9f64.ln()).abs() < 1e-5);
        assert!((m.settling_time_2pct.unwrap() - tc * 50f64.ln()).abs() < 1e-5);
        assert!((m.settling_time_band.unwrap() - tc * 20f64.ln()).abs() < 1e-5);
        assert_eq!(m.overshoot_percent, 0.0);
        assert!((m.steady_state_error - (-5f64 / tc).exp()).abs() < 1e-12);
    }

    #[test]
    fn overshoot_of_a_hand_made_signal() {
        // Downward step 2 → 0 with a 10 % undershoot below 0 that dies out.
        let t = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let y = [2.0, 1.0, -0.2, 0.05, 0.0, 0.0];
        let m = step_metrics(&t, &y, 0.0, 0.05).unwrap();
        assert!((m.overshoot_percent - 10.0).abs() < 1e-12);
        assert_eq!(m.peak, -0.2);
        // |e|/|Δ| = [1, .5, .1, .025, 0, 0]: last out of the 5 % band at t = 2, crossing at
        // 2 + (0.1 − 0.05)/(0.1 − 0.025) = 2.6667.
        assert!((m.settling_time_band.unwrap() - (2.0 + 0.05 / 0.075)).abs() < 1e-12);
        // 2 % band: last out at t = 3 (0.025), crossing at 3 + (0.025 − 0.02)/0.025 = 3.2.
        assert!((m.settling_time_2pct.unwrap() - 3.2).abs() < 1e-12);
        // Rise: 10 % at (0.1/0.5)·1 = 0.2 s; 90 % between t = 1 (0.5) and 2 (1.1): 1 + 0.4/0.6.
        assert!((m.rise_time.unwrap() - (1.0 + 0.4 / 0.6 - 0.2)).abs() < 1e-12);
    }

    #[test]
    fn unsettled_and_degenerate_cases() {
        let t = [0.0, 1.0, 2.0];
        let m = step_metrics(&t, &[0.0, 0.5, 0.7], 1.0, 0.05).unwrap();
        assert_eq!(m.settling_time_2pct, None);
        assert_eq!(m.rise_time, None);
        assert!((m.steady_state_error - 0.3).abs() < 1e-15);
        assert!(step_metrics(&t, &[1.0, 1.0, 1.0], 1.0, 0.05).is_err());
        assert!(step_metrics(&t, &[0.0, 0.5, 0.7], 1.0, 1.5).unwrap_err().to_string().contains("band"));
    }
}
