//! Explicit Runge–Kutta integrators for `ẋ = f(t, x)`, allocation-free after construction.
//!
//! * [`Rk4`]: the classical fourth-order Runge–Kutta method with a fixed step (global error
//!   `O(h⁴)`), with cubic Hermite interpolation between steps for dense output (also `O(h⁴)`).
//! * [`Dopri5`]: the Dormand–Prince 5(4) embedded pair (Dormand & Prince 1980) with local
//!   extrapolation (the 5th-order solution is propagated), FSAL, the standard step-size controller
//!   and the 4th-order continuous extension of Shampine (1986) for dense output.
//!
//! **Error control of [`Dopri5`]** (Hairer, Nørsett & Wanner, *Solving Ordinary Differential
//! Equations I*, 2nd ed., §II.4, eq. (4.11)): a step of size h is accepted when
//! `err = sqrt( (1/n) Σᵢ (eᵢ / scᵢ)² ) ≤ 1` with `scᵢ = atol + rtol · max(|x₀ᵢ|, |x₁ᵢ|)`, where
//! `e` is the difference of the embedded 5th- and 4th-order solutions. The next step is
//! `h · min(5, max(0.2, 0.9 · err^(−1/5)))`. `rtol` and `atol` therefore bound the *local*
//! error per step relative to the state's size; the global error is typically a small multiple
//! of them for stable problems.
//!
//! # References
//! * J. R. Dormand, P. J. Prince, "A family of embedded Runge–Kutta formulae", *J. Comput. Appl.
//!   Math.* 6 (1980) 19–26.
//! * L. F. Shampine, "Some practical Runge–Kutta formulas", *Math. Comp.* 46 (1986) 135–150
//!   (the dense-output coefficients, as used in Hairer's `DOPRI5`).

// The kernels index several stage vectors in lockstep; iterator zips would obscure the formulas.
#![allow(clippy::needless_range_loop)]

use crate::error::{Result, SimError};

/// Scratch space and method of the classical fourth-order Runge–Kutta scheme.
#[derive(Debug, Clone)]
pub struct Rk4 {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    tmp: Vec<f64>,
}

impl Rk4 {
    /// Workspace for systems with `n` states.
    pub fn new(n: usize) -> Self {
        Self { k1: vec![0.0; n], k2: vec![0.0; n], k3: vec![0.0; n], k4: vec![0.0; n], tmp: vec![0.0; n] }
    }

    /// The slope `f(t, x)` at the start of the last step (valid after [`Rk4::step`]).
    pub fn start_slope(&self) -> &[f64] {
        &self.k1
    }

    /// One step `x ← x + h/6 (k₁ + 2k₂ + 2k₃ + k₄)` from time `t`.
    ///
    /// # Panics
    /// If `x` does not have the workspace length (a programming error).
    pub fn step<F: FnMut(f64, &[f64], &mut [f64])>(&mut self, f: &mut F, t: f64, h: f64, x: &mut [f64]) {
        let n = self.k1.len();
        assert_eq!(x.len(), n, "Rk4::step: state length differs from the workspace");
        f(t, x, &mut self.k1);
        for i in 0..n {
            self.tmp[i] = x[i] + 0.5 * h * self.k1[i];
        }
        f(t + 0.5 * h, &self.tmp, &mut self.k2);
        for i in 0..n {
            self.tmp[i] = x[i] + 0.5 * h * self.k2[i];
        }
        f(t + 0.5 * h, &self.tmp, &mut self.k3);
        for i in 0..n {
            self.tmp[i] = x[i] + h * self.k3[i];
        }
        f(t + h, &self.tmp, &mut self.k4);
        for i in 0..n {
            x[i] += h / 6.0 * (self.k1[i] + 2.0 * self.k2[i] + 2.0 * self.k3[i] + self.k4[i]);
        }
    }
}

/// Cubic Hermite interpolation on `[t₀, t₀ + h]` at `θ = (t − t₀)/h ∈ [0, 1]` from the end values
/// `x₀, x₁` and slopes `f₀, f₁` (error `O(h⁴)`, matching RK4).
pub fn hermite(theta: f64, h: f64, x0: &[f64], f0: &[f64], x1: &[f64], f1: &[f64], out: &mut [f64]) {
    let t2 = theta * theta;
    let t3 = t2 * theta;
    let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
    let h10 = t3 - 2.0 * t2 + theta;
    let h01 = -2.0 * t3 + 3.0 * t2;
    let h11 = t3 - t2;
    for i in 0..out.len() {
        out[i] = h00 * x0[i] + h10 * h * f0[i] + h01 * x1[i] + h11 * h * f1[i];
    }
}

/// Settings of the adaptive Dormand–Prince 5(4) integrator (see the module documentation for
/// the error norm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DopriSettings {
    /// Relative tolerance of the local error (default 1e-8).
    pub rtol: f64,
    /// Absolute tolerance of the local error, in state units (default 1e-10).
    pub atol: f64,
    /// Largest step in seconds (default: unbounded, i.e. the sample interval).
    pub h_max: f64,
    /// Smallest step in seconds before giving up (default 1e-12).
    pub h_min: f64,
    /// Largest number of attempted steps per call of [`Dopri5::integrate`] (default 100 000).
    pub max_steps: usize,
}

impl Default for DopriSettings {
    fn default() -> Self {
        Self { rtol: 1e-8, atol: 1e-10, h_max: f64::INFINITY, h_min: 1e-12, max_steps: 100_000 }
    }
}

impl DopriSettings {
    /// Checks the settings.
    ///
    /// # Errors
    /// [`SimError::InvalidArgument`] naming the offending field.
    pub fn validate(&self) -> Result<()> {
        let bad =
            |name: &str, reason: &str| Err(SimError::InvalidArgument { name: name.into(), reason: reason.into() });
        if !(self.rtol.is_finite() && self.rtol > 0.0) {
            return bad("rtol", "must be a finite positive number (e.g. 1e-8)");
        }
        if !(self.atol.is_finite() && self.atol > 0.0) {
            return bad("atol", "must be a finite positive number (e.g. 1e-10)");
        }
        if self.h_max.is_nan() || self.h_max <= 0.0 {
            return bad("h_max", "must be positive");
        }
        if !(self.h_min.is_finite() && self.h_min > 0.0 && self.h_min < self.h_max) {
            return bad("h_min", "must be finite, positive and smaller than h_max");
        }
        if self.max_steps == 0 {
            return bad("max_steps", "must be at least 1");
        }
        Ok(())
    }
}

// Dormand–Prince 5(4) tableau (Dormand & Prince 1980, Table 2; HNW I, Table II.5.2).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// e = b(5th) − b̂(4th).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Shampine 1986, as in Hairer's DOPRI5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Adaptive Dormand–Prince 5(4) integrator with dense output; allocation-free after
/// construction. The step size is kept between calls of [`Dopri5::integrate`].
#[derive(Debug, Clone)]
pub struct Dopri5 {
    /// The settings in force.
    pub settings: DopriSettings,
    k: [Vec<f64>; 7],
    y1: Vec<f64>,
    ytmp: Vec<f64>,
    cont: [Vec<f64>; 5],
    h: f64,
    /// Number of accepted steps since construction.
    pub accepted: usize,
    /// Number of rejected steps since construction.
    pub rejected: usize,
}

impl Dopri5 {
    /// Workspace for `n` states.
    ///
    /// # Errors
    /// Invalid settings (see [`DopriSettings::validate`]).
    pub fn new(n: usize, settings: DopriSettings) -> Result<Self> {
        settings.validate()?;
        let v = || vec![0.0; n];
        Ok(Self {
            settings,
            k: [v(), v(), v(), v(), v(), v(), v()],
            y1: v(),
            ytmp: v(),
            cont: [v(), v(), v(), v(), v()],
            h: 0.0,
            accepted: 0,
            rejected: 0,
        })
    }

    fn err_norm(&self, x0: &[f64]) -> f64 {
        let n = x0.len();
        if n == 0 {
            return 0.0;
        }
        let (rtol, atol) = (self.settings.rtol, self.settings.atol);
        let mut s = 0.0;
        for i in 0..n {
            let e = E1 * self.k[0][i]
                + E3 * self.k[2][i]
                + E4 * self.k[3][i]
                + E5 * self.k[4][i]
                + E6 * self.k[5][i]
                + E7 * self.k[6][i];
            let sc = atol + rtol * x0[i].abs().max(self.y1[i].abs());
            s += (self.h * e / sc).powi(2);
        }
        (s / n as f64).sqrt()
    }

    /// Integrates from `t0` to `t1 > t0`, overwriting `x`. After each accepted step from `ta` to
    /// `tb`, `on_step(ta, tb, self)` is called so that the caller can evaluate the dense output
    /// [`Dopri5::dense`] at any time in `[ta, tb]`.
    ///
    /// # Errors
    /// [`SimError::Integration`] if the step size falls below `h_min`, the step budget is
    /// exhausted or the derivative is not finite.
    pub fn integrate<F, G>(&mut self, f: &mut F, t0: f64, t1: f64, x: &mut [f64], mut on_step: G) -> Result<()>
    where
        F: FnMut(f64, &[f64], &mut [f64]),
        G: FnMut(f64, f64, &Self),
    {
        let n = x.len();
        assert_eq!(n, self.y1.len(), "Dopri5::integrate: state length differs from the workspace");
        let span = t1 - t0;
        if span <= 0.0 {
            return Ok(());
        }
        let h_max = self.settings.h_max.min(span);
        f(t0, x, &mut self.k[0]);
        if self.h <= 0.0 {
            self.h = self.initial_step(f, t0, x, h_max);
        }
        let mut t = t0;
        let mut steps = 0usize;
        let mut last_rejected = false;
        while t < t1 {
            if steps >= self.settings.max_steps {
                return Err(SimError::Integration {
                    t,
                    reason: format!(
                        "more than {} steps for one interval; loosen rtol/atol or use RK4 sub-steps",
                        self.settings.max_steps
                    ),
                });
            }
            steps += 1;
            let h_prop = self.h.min(h_max);
            let mut h = h_prop;
            let mut final_step = false;
            if t + h >= t1 - 1e-12 * span {
                h = t1 - t;
                final_step = true;
            }
            if h < self.settings.h_min {
                return Err(SimError::Integration {
                    t,
                    reason: format!("step size {h:.3e} s below h_min = {:.3e} s", self.settings.h_min),
                });
            }
            self.stages(f, t, h, x);
            self.h = h;
            let err = self.err_norm(x);
            if !err.is_finite() {
                // Non-finite derivative or overflow: shrink hard, fail once below h_min.
                self.h = h * 0.1;
                self.rejected += 1;
                last_rejected = true;
                if self.h < self.settings.h_min {
                    return Err(SimError::Integration {
                        t,
                        reason: "the derivative is not finite (the state diverged or the model returned NaN)".into(),
                    });
                }
                continue;
            }
            let fac = if err == 0.0 { 5.0 } else { (0.9 * err.powf(-0.2)).clamp(0.2, 5.0) };
            if err <= 1.0 {
                // Dense-output coefficients.
                for i in 0..n {
                    let ydiff = self.y1[i] - x[i];
                    let bspl = h * self.k[0][i] - ydiff;
                    self.cont[0][i] = x[i];
                    self.cont[1][i] = ydiff;
                    self.cont[2][i] = bspl;
                    self.cont[3][i] = ydiff - h * self.k[6][i] - bspl;
                    self.cont[4][i] = h
                        * (D1 * self.k[0][i]
                            + D3 * self.k[2][i]
                            + D4 * self.k[3][i]
                            + D5 * self.k[4][i]
                            + D6 * self.k[5][i]
                            + D7 * self.k[6][i]);
                }
                let tb = if final_step { t1 } else { t + h };
                x.copy_from_slice(&self.y1);
                // FSAL: the last stage is f(t + h, y1).
                let (first, rest) = self.k.split_at_mut(1);
                first[0].copy_from_slice(&rest[5]);
                self.accepted += 1;
                let ta = t;
                t = tb;
                on_step(ta, tb, self);
                let fac = if last_rejected { fac.min(1.0) } else { fac };
                last_rejected = false;
                if !final_step {
                    self.h = h * fac;
                } else {
                    // A step truncated to hit t1 says little about the next interval: keep the
                    // larger of the untruncated proposal and the controller's new value.
                    self.h = (h * fac).max(h_prop);
                }
            } else {
                self.rejected += 1;
                last_rejected = true;
                self.h = h * fac.min(1.0);
            }
        }
        Ok(())
    }

    /// Dense output of the last accepted step `[ta, ta + h]` at `θ = (t − ta)/h ∈ [0, 1]`
    /// (fourth-order continuous extension).
    pub fn dense(&self, theta: f64, out: &mut [f64]) {
        let t1 = 1.0 - theta;
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.cont[0][i]
                + theta * (self.cont[1][i] + t1 * (self.cont[2][i] + theta * (self.cont[3][i] + t1 * self.cont[4][i])));
        }
    }

    /// The step size the controller proposes next.
    pub fn step_size(&self) -> f64 {
        self.h
    }

    fn stages<F: FnMut(f64, &[f64], &mut [f64])>(&mut self, f: &mut F, t: f64, h: f64, x: &[f64]) {
        let n = x.len();
        let [k1, k2, k3, k4, k5, k6, k7] = &mut self.k;
        let y = &mut self.ytmp;
        for i in 0..n {
            y[i] = x[i] + h * A21 * k1[i];
        }
        f(t + C2 * h, y, k2);
        for i in 0..n {
            y[i] = x[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        f(t + C3 * h, y, k3);
        for i in 0..n {
            y[i] = x[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        f(t + C4 * h, y, k4);
        for i in 0..n {
            y[i] = x[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        f(t + C5 * h, y, k5);
        for i in 0..n {
            y[i] = x[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        f(t + h, y, k6);
        for i in 0..n {
            self.y1[i] = x[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        }
        f(t + h, &self.y1, k7);
    }

    /// Initial step guess (HNW I, §II.4, "Starting step size"), using `k[0] = f(t0, x)`.
    fn initial_step<F: FnMut(f64, &[f64], &mut [f64])>(&mut self, f: &mut F, t0: f64, x: &[f64], h_max: f64) -> f64 {
        let n = x.len();
        if n == 0 {
            return h_max;
        }
        let (rtol, atol) = (self.settings.rtol, self.settings.atol);
        let (mut d0, mut d1) = (0.0, 0.0);
        for i in 0..n {
            let sc = atol + rtol * x[i].abs();
            d0 += (x[i] / sc).powi(2);
            d1 += (self.k[0][i] / sc).powi(2);
        }
        let (d0, d1) = ((d0 / n as f64).sqrt(), (d1 / n as f64).sqrt());
        let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
        let h0 = h0.min(h_max);
        for i in 0..n {
            self.ytmp[i] = x[i] + h0 * self.k[0][i];
        }
        f(t0 + h0, &self.ytmp, &mut self.k[1]);
        let mut d2 = 0.0;
        for i in 0..n {
            let sc = atol + rtol * x[i].abs();
            d2 += ((self.k[1][i] - self.k[0][i]) / sc).powi(2);
        }
        let d2 = (d2 / n as f64).sqrt() / h0;
        let h1 = if d1.max(d2) <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / d1.max(d2)).powf(0.2) };
        (100.0 * h0).min(h1).min(h_max).max(self.settings.h_min * 10.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ẋ = A x with A = `[[0, 1], [−1, 0]]` (harmonic oscillator), x(t) = (cos t, −sin t) from (1, 0).
    fn osc(_t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -x[0];
    }

    fn rk4_error(steps: usize) -> f64 {
        let mut ws = Rk4::new(2);
        let mut x = [1.0, 0.0];
        let t_end = 2.0;
        let h = t_end / steps as f64;
        for i in 0..steps {
            ws.step(&mut osc, i as f64 * h, h, &mut x);
        }
        ((x[0] - t_end.cos()).powi(2) + (x[1] + t_end.sin()).powi(2)).sqrt()
    }

    #[test]
    fn rk4_is_fourth_order() {
        // Halving h divides the global error by 2⁴ = 16 in the asymptotic regime; accept 14..18
        // (the next error term changes the ratio by O(h)).
        let (e1, e2, e3) = (rk4_error(20), rk4_error(40), rk4_error(80));
        let (r1, r2) = (e1 / e2, e2 / e3);
        assert!((14.0..18.0).contains(&r1), "ratio {r1}");
        assert!((15.0..17.0).contains(&r2), "ratio {r2}");
        // Known constant: for the oscillator the RK4 amplification error is h⁵/120 per step in
        // modulus, so the global error after 2 s with h = 0.025 is ≈ 80 · 0.025⁵/120·(…) < 1e-7.
        assert!(e3 < 1e-7, "{e3}");
    }

    #[test]
    fn hermite_interpolates_cubics_exactly() {
        // x(t) = t³ − 2t on [1, 1.5]: cubic Hermite reproduces cubics up to rounding.
        let (t0, h) = (1.0_f64, 0.5_f64);
        let x = |t: f64| t.powi(3) - 2.0 * t;
        let f = |t: f64| 3.0 * t * t - 2.0;
        let mut out = [0.0];
        for th in [0.0, 0.3, 0.5, 0.77, 1.0] {
            hermite(th, h, &[x(t0)], &[f(t0)], &[x(t0 + h)], &[f(t0 + h)], &mut out);
            assert!((out[0] - x(t0 + th * h)).abs() < 1e-14);
        }
    }

    #[test]
    fn dopri_meets_its_tolerance_and_dense_output_is_accurate() {
        // ẋ = −2 t x², x(0) = 1 ⇒ x(t) = 1/(1 + t²).
        let mut f = |t: f64, x: &[f64], dx: &mut [f64]| dx[0] = -2.0 * t * x[0] * x[0];
        let exact = |t: f64| 1.0 / (1.0 + t * t);
        for rtol in [1e-6, 1e-9] {
            let mut d = Dopri5::new(1, DopriSettings { rtol, atol: rtol * 1e-2, ..Default::default() }).unwrap();
            let mut x = [1.0];
            let mut worst_dense: f64 = 0.0;
            let mut buf = [0.0];
            d.integrate(&mut f, 0.0, 5.0, &mut x, |ta, tb, s| {
                for j in 1..4 {
                    let th = j as f64 / 4.0;
                    s.dense(th, &mut buf);
                    worst_dense = worst_dense.max((buf[0] - exact(ta + th * (tb - ta))).abs());
                }
            })
            .unwrap();
            let err = (x[0] - exact(5.0)).abs();
            // Global error a modest multiple of the local tolerance (x ≤ 1): allow 50·rtol.
            assert!(err < 50.0 * rtol, "rtol {rtol}: end error {err}");
            // The 4th-order interpolant is one order less accurate than the steps: allow 500·rtol.
            assert!(worst_dense < 500.0 * rtol, "rtol {rtol}: dense error {worst_dense}");
            assert!(d.accepted > 3);
        }
    }

    #[test]
    fn dopri_global_error_shrinks_like_tol() {
        // Linear oscillator over 10 s: error vs tolerance — the proportionality (Tolerance
        // proportionality, HNW I §II.4) shows as error(1e-10)/error(1e-6) ≪ 1e-2.
        let run = |tol: f64| {
            let mut d = Dopri5::new(2, DopriSettings { rtol: tol, atol: tol, ..Default::default() }).unwrap();
            let mut x = [1.0, 0.0];
            d.integrate(&mut osc, 0.0, 10.0, &mut x, |_, _, _| {}).unwrap();
            ((x[0] - 10f64.cos()).powi(2) + (x[1] + 10f64.sin()).powi(2)).sqrt()
        };
        let (e6, e10) = (run(1e-6), run(1e-10));
        assert!(e6 < 1e-4, "{e6}");
        assert!(e10 < 1e-8, "{e10}");
        assert!(e10 < 1e-2 * e6);
    }

    #[test]
    fn dopri_reports_a_finite_time_blow_up() {
        // ẋ = x², x(0) = 1 blows up at t = 1.
        let mut f = |_t: f64, x: &[f64], dx: &mut [f64]| dx[0] = x[0] * x[0];
        let mut d = Dopri5::new(1, DopriSettings { max_steps: 10_000, ..Default::default() }).unwrap();
        let mut x = [1.0];
        let e = d.integrate(&mut f, 0.0, 2.0, &mut x, |_, _, _| {}).unwrap_err();
        assert!(matches!(e, SimError::Integration { .. }), "{e}");
    }

    #[test]
    fn invalid_settings_name_the_field() {
        let e = Dopri5::new(1, DopriSettings { rtol: -1.0, ..Default::default() }).unwrap_err();
        assert!(e.to_string().contains("rtol"));
    }
}
