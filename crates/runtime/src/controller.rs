//! The controller: matrices, configuration (saturation, anti-windup, safe output), the bounded-time
//! step and the resets. The mathematics is documented in the crate documentation.

use crate::error::{ConfigError, Fault, ResetError};
use crate::real::Real;

/// The matrices of a discrete LTI controller
///
/// ```text
/// x_c(k+1) = A x_c(k) + B_y y_p(k) + B_r r(k)
/// u(k)     = C x_c(k) + D_y y_p(k) + D_r r(k)
/// ```
///
/// as rows of fixed-size arrays (`a[i][j]` is `A(i, j)`), with `NX` controller states, `NY`
/// measurements, `NR` reference channels and `NU` plant inputs. This is the fixed-size copy of
/// `odsmc_lti::Controller` (same symbols, same JSON keys `A, B_y, B_r, C, D_y, D_r`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Matrices<T, const NX: usize, const NY: usize, const NR: usize, const NU: usize> {
    /// State matrix `A` (NX × NX).
    pub a: [[T; NX]; NX],
    /// Input matrix from the measurement, `B_y` (NX × NY).
    pub b_y: [[T; NY]; NX],
    /// Input matrix from the reference, `B_r` (NX × NR).
    pub b_r: [[T; NR]; NX],
    /// Output matrix `C` (NU × NX).
    pub c: [[T; NX]; NU],
    /// Feedthrough from the measurement, `D_y` (NU × NY).
    pub d_y: [[T; NY]; NU],
    /// Feedthrough from the reference, `D_r` (NU × NR).
    pub d_r: [[T; NR]; NU],
}

impl<T: Real, const NX: usize, const NY: usize, const NR: usize, const NU: usize> Matrices<T, NX, NY, NR, NU> {
    /// All-zero matrices (the controller `u = 0`).
    pub fn zeros() -> Self {
        Self {
            a: [[T::ZERO; NX]; NX],
            b_y: [[T::ZERO; NY]; NX],
            b_r: [[T::ZERO; NR]; NX],
            c: [[T::ZERO; NX]; NU],
            d_y: [[T::ZERO; NY]; NU],
            d_r: [[T::ZERO; NR]; NU],
        }
    }

    /// The same matrices in another precision, each entry rounded to nearest (e.g. the `f64`
    /// constants of an exported design run in `f32`).
    pub fn convert<U: Real>(&self) -> Matrices<U, NX, NY, NR, NU> {
        Matrices {
            a: convert_rows(&self.a),
            b_y: convert_rows(&self.b_y),
            b_r: convert_rows(&self.b_r),
            c: convert_rows(&self.c),
            d_y: convert_rows(&self.d_y),
            d_r: convert_rows(&self.d_r),
        }
    }

    /// The first non-finite entry, as `(matrix name, row, column)`.
    fn first_non_finite(&self) -> Option<(&'static str, usize, usize)> {
        first_non_finite_rows(&self.a)
            .map(|(i, j)| ("A", i, j))
            .or_else(|| first_non_finite_rows(&self.b_y).map(|(i, j)| ("B_y", i, j)))
            .or_else(|| first_non_finite_rows(&self.b_r).map(|(i, j)| ("B_r", i, j)))
            .or_else(|| first_non_finite_rows(&self.c).map(|(i, j)| ("C", i, j)))
            .or_else(|| first_non_finite_rows(&self.d_y).map(|(i, j)| ("D_y", i, j)))
            .or_else(|| first_non_finite_rows(&self.d_r).map(|(i, j)| ("D_r", i, j)))
    }
}

fn convert_rows<T: Real, U: Real, const R: usize, const C: usize>(m: &[[T; C]; R]) -> [[U; C]; R] {
    core::array::from_fn(|i| core::array::from_fn(|j| U::from_f64(m[i][j].to_f64())))
}

fn first_non_finite_rows<T: Real, const R: usize, const C: usize>(m: &[[T; C]; R]) -> Option<(usize, usize)> {
    for (i, row) in m.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            if !v.is_finite() {
                return Some((i, j));
            }
        }
    }
    None
}

fn first_non_finite<T: Real, const N: usize>(v: &[T; N]) -> Option<usize> {
    v.iter().position(|x| !x.is_finite())
}

/// Output saturation `u_i ∈ [u_min_i, u_max_i]`. A one-sided limit uses `±T::INFINITY`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Saturation<T, const NU: usize> {
    /// Lower limits.
    pub u_min: [T; NU],
    /// Upper limits.
    pub u_max: [T; NU],
}

impl<T: Real, const NU: usize> Saturation<T, NU> {
    /// The same limits in another precision (infinite limits stay infinite).
    pub fn convert<U: Real>(&self) -> Saturation<U, NU> {
        Saturation {
            u_min: core::array::from_fn(|i| U::from_f64(self.u_min[i].to_f64())),
            u_max: core::array::from_fn(|i| U::from_f64(self.u_max[i].to_f64())),
        }
    }
}

/// Everything the runtime needs to execute a designed controller.
///
/// Build it with [`Config::linear`] and the `with_*` methods; it is validated by
/// [`Controller::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config<T, const NX: usize, const NY: usize, const NR: usize, const NU: usize> {
    /// The controller matrices.
    pub matrices: Matrices<T, NX, NY, NR, NU>,
    /// `integrator_states[i]` marks `x_c[i]` as an integrator state (the `x_r` of (5.2.3),
    /// `x_r(k+1) = x_r(k) + τ (r(k) − y_p(k))`, in integral designs). Conditional integration
    /// freezes only these states, and a bumpless reset moves only these states when it can.
    pub integrator_states: [bool; NX],
    /// Output saturation; `None` (the default) passes `u` through unclipped.
    pub saturation: Option<Saturation<T, NU>>,
    /// Conditional integration (clamping): while an output is saturated, an integrator state is
    /// not advanced if its increment would push a saturated output further beyond its limit.
    pub conditional_integration: bool,
    /// Back-calculation gain `K_aw` (NX × NU): `x_c(k+1) += K_aw (sat(u(k)) − u(k))`.
    pub back_calculation: Option<[[T; NU]; NX]>,
    /// The output produced while a fault is latched (default zero; must respect the limits).
    pub safe_output: [T; NU],
}

impl<T: Real, const NX: usize, const NY: usize, const NR: usize, const NU: usize> Config<T, NX, NY, NR, NU> {
    /// The plain linear controller: no integrator marks, no saturation, no anti-windup, safe output 0.
    pub fn linear(matrices: Matrices<T, NX, NY, NR, NU>) -> Self {
        Self {
            matrices,
            integrator_states: [false; NX],
            saturation: None,
            conditional_integration: false,
            back_calculation: None,
            safe_output: [T::ZERO; NU],
        }
    }

    /// Marks the integrator states.
    pub fn with_integrator_states(mut self, integrator_states: [bool; NX]) -> Self {
        self.integrator_states = integrator_states;
        self
    }

    /// Sets output saturation limits.
    pub fn with_saturation(mut self, saturation: Saturation<T, NU>) -> Self {
        self.saturation = Some(saturation);
        self
    }

    /// Turns conditional integration on or off.
    pub fn with_conditional_integration(mut self, on: bool) -> Self {
        self.conditional_integration = on;
        self
    }

    /// Sets the back-calculation gain `K_aw` (NX × NU).
    pub fn with_back_calculation(mut self, gain: [[T; NU]; NX]) -> Self {
        self.back_calculation = Some(gain);
        self
    }

    /// Sets the safe output.
    pub fn with_safe_output(mut self, safe_output: [T; NU]) -> Self {
        self.safe_output = safe_output;
        self
    }

    /// The same configuration in another precision.
    pub fn convert<U: Real>(&self) -> Config<U, NX, NY, NR, NU> {
        Config {
            matrices: self.matrices.convert(),
            integrator_states: self.integrator_states,
            saturation: self.saturation.map(|s| s.convert()),
            conditional_integration: self.conditional_integration,
            back_calculation: self.back_calculation.map(|g| convert_rows(&g)),
            safe_output: core::array::from_fn(|i| U::from_f64(self.safe_output[i].to_f64())),
        }
    }

    /// Checks the configuration (see [`ConfigError`] for the conditions).
    pub fn validate(&self) -> Result<(), ConfigError> {
        if let Some((matrix, row, col)) = self.matrices.first_non_finite() {
            return Err(ConfigError::NonFinite { matrix, row, col });
        }
        if let Some(g) = &self.back_calculation
            && let Some((row, col)) = first_non_finite_rows(g)
        {
            return Err(ConfigError::NonFinite { matrix: "back-calculation gain", row, col });
        }
        if let Some(channel) = first_non_finite(&self.safe_output) {
            return Err(ConfigError::SafeOutputNonFinite { channel });
        }
        if let Some(sat) = &self.saturation {
            for channel in 0..NU {
                let (lo, hi) = (sat.u_min[channel], sat.u_max[channel]);
                if lo.is_nan() || hi.is_nan() {
                    return Err(ConfigError::SaturationNaN { channel });
                }
                if lo > hi || lo == T::INFINITY || hi == -T::INFINITY {
                    return Err(ConfigError::SaturationEmpty { channel });
                }
                let s = self.safe_output[channel];
                if s < lo || s > hi {
                    return Err(ConfigError::SafeOutputOutsideLimits { channel });
                }
            }
        } else if self.conditional_integration || self.back_calculation.is_some() {
            return Err(ConfigError::AntiWindupWithoutSaturation);
        }
        if self.conditional_integration && !self.integrator_states.iter().any(|&b| b) {
            return Err(ConfigError::ConditionalWithoutIntegrators);
        }
        Ok(())
    }
}

/// The result of one [`Controller::step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step<T, const NU: usize> {
    /// The control to apply, `u(k)` (after saturation; the safe output when `fault` is set).
    pub u: [T; NU],
    /// `saturated[i]`: the control law's `u_i(k)` was outside its limits and was clipped.
    pub saturated: [bool; NU],
    /// `Some` if the safe output was produced because a fault is latched (the first cause).
    pub fault: Option<Fault>,
}

impl<T, const NU: usize> Step<T, NU> {
    /// `true` if the control law ran (no fault latched).
    pub fn is_ok(&self) -> bool {
        self.fault.is_none()
    }
}

/// A validated controller and its state `x_c`, ready to run.
///
/// `T` is `f32` or `f64`; `NX, NY, NR, NU` are the controller order and the numbers of
/// measurements, reference channels and plant inputs. The value is `Copy`, lives on the stack or
/// in a `static`, and never allocates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controller<T, const NX: usize, const NY: usize, const NR: usize, const NU: usize> {
    config: Config<T, NX, NY, NR, NU>,
    /// `M = C_Sᵀ (C_S C_Sᵀ)⁻¹` (NX × NU, zero rows outside S) and the mask of S, for the
    /// bumpless reset, if it exists.
    reset_map: Option<([[T; NU]; NX], [bool; NX])>,
    x: [T; NX],
    fault: Option<Fault>,
}

impl<T: Real, const NX: usize, const NY: usize, const NR: usize, const NU: usize> Controller<T, NX, NY, NR, NU> {
    /// Validates `config` and returns the controller with `x_c = 0` and no fault.
    ///
    /// Also precomputes the bumpless-reset map (crate documentation, "Bumpless reset"), in
    /// `O(NU³ + NU² NX)` operations, so that a reset costs only matrix–vector products.
    ///
    /// # Errors
    /// [`ConfigError`]: a non-finite matrix entry, inconsistent saturation limits, a safe output
    /// outside the limits, anti-windup without saturation, or conditional integration without
    /// integrator states.
    pub fn new(config: Config<T, NX, NY, NR, NU>) -> Result<Self, ConfigError> {
        config.validate()?;
        let reset_map = reset_map(&config.matrices.c, &config.integrator_states);
        Ok(Self { config, reset_map, x: [T::ZERO; NX], fault: None })
    }

    /// The configuration it runs.
    pub fn config(&self) -> &Config<T, NX, NY, NR, NU> {
        &self.config
    }

    /// The controller state `x_c(k)`.
    pub fn state(&self) -> &[T; NX] {
        &self.x
    }

    /// The latched fault, if any.
    pub fn fault(&self) -> Option<Fault> {
        self.fault
    }

    /// `true` if [`Controller::bumpless_reset`] can match any actuator value (the selected `C_S`
    /// has full row rank).
    pub fn bumpless_available(&self) -> bool {
        self.reset_map.is_some()
    }

    /// The bumpless-reset map `M = C_Sᵀ (C_S C_Sᵀ)⁻¹` (NX × NU, zero rows outside `S`) and the
    /// mask of the reset states `S`, if the reset is possible.
    pub fn reset_map(&self) -> Option<(&[[T; NU]; NX], &[bool; NX])> {
        self.reset_map.as_ref().map(|(m, s)| (m, s))
    }

    /// One sample, in bounded time (every loop runs a fixed number of iterations set by the
    /// const-generic sizes):
    ///
    /// 1. a latched fault → the safe output, the state is not touched;
    /// 2. a NaN/±∞ in `y` or `r` → latch [`Fault::Measurement`] / [`Fault::Reference`], safe output;
    /// 3. `u = C x_c + D_y y + D_r r`, `x⁺ = A x_c + B_y y + B_r r` (summed in the order of
    ///    `odsmc_lti::Controller::step`, so `f64` results are bitwise identical to the library's);
    ///    a non-finite result → latch [`Fault::Overflow`], safe output;
    /// 4. with saturation: `u_sat = clamp(u, u_min, u_max)`, then conditional integration (freeze)
    ///    and back-calculation `x⁺ += K_aw (u_sat − u)` if configured;
    /// 5. `x_c ← x⁺`, return `u_sat`.
    pub fn step(&mut self, y: &[T; NY], r: &[T; NR]) -> Step<T, NU> {
        if let Some(f) = self.fault {
            return self.safe(f);
        }
        if let Some(index) = first_non_finite(y) {
            return self.latch(Fault::Measurement { index });
        }
        if let Some(index) = first_non_finite(r) {
            return self.latch(Fault::Reference { index });
        }
        let m = &self.config.matrices;
        let u = affine(&m.c, &self.x, &m.d_y, y, &m.d_r, r);
        let mut xn = affine(&m.a, &self.x, &m.b_y, y, &m.b_r, r);
        if first_non_finite(&u).is_some() || first_non_finite(&xn).is_some() {
            return self.latch(Fault::Overflow);
        }
        let mut saturated = [false; NU];
        let mut u_sat = u;
        if let Some(sat) = &self.config.saturation {
            // dir[i] = +1 above the upper limit, −1 below the lower one, 0 inside.
            let mut dir = [0i8; NU];
            for i in 0..NU {
                if u[i] > sat.u_max[i] {
                    u_sat[i] = sat.u_max[i];
                    dir[i] = 1;
                } else if u[i] < sat.u_min[i] {
                    u_sat[i] = sat.u_min[i];
                    dir[i] = -1;
                }
                saturated[i] = dir[i] != 0;
            }
            if self.config.conditional_integration {
                for k in 0..NX {
                    if !self.config.integrator_states[k] {
                        continue;
                    }
                    // The increment moves u_i by C(i,k)·Δ at the next sample; freeze x_c[k] if that
                    // pushes any saturated u_i further out.
                    let delta = xn[k] - self.x[k];
                    let mut freeze = false;
                    for i in 0..NU {
                        let push = m.c[i][k] * delta;
                        freeze |= (dir[i] > 0 && push > T::ZERO) || (dir[i] < 0 && push < T::ZERO);
                    }
                    if freeze {
                        xn[k] = self.x[k];
                    }
                }
            }
            if let Some(g) = &self.config.back_calculation {
                for k in 0..NX {
                    let mut s = xn[k];
                    for i in 0..NU {
                        s = s + g[k][i] * (u_sat[i] - u[i]);
                    }
                    xn[k] = s;
                }
                if first_non_finite(&xn).is_some() {
                    return self.latch(Fault::Overflow);
                }
            }
        }
        self.x = xn;
        Step { u: u_sat, saturated, fault: None }
    }

    /// Sets `x_c = 0` and clears any fault (the state of a freshly constructed controller).
    pub fn reset(&mut self) {
        self.x = [T::ZERO; NX];
        self.fault = None;
    }

    /// Clears a latched fault and keeps the state (which a fault never changes). Usually a
    /// [`Controller::bumpless_reset`] is the better way back into closed loop.
    pub fn clear_fault(&mut self) {
        self.fault = None;
    }

    /// Sets the state `x_c` (the fault flag is not changed).
    ///
    /// # Errors
    /// [`ResetError::NonFiniteInput`] if an entry is NaN or infinite (nothing is changed).
    pub fn set_state(&mut self, x: &[T; NX]) -> Result<(), ResetError> {
        if first_non_finite(x).is_some() {
            return Err(ResetError::NonFiniteInput);
        }
        self.x = *x;
        Ok(())
    }

    /// Bumpless reset: re-initialises `x_c` so that the next [`Controller::step`] with the same
    /// `y` and `r` outputs `u_now` (the value the actuator holds now). The reset states `S` get
    /// the minimum-norm solution of `C_S x_S = u_now − C_S̄ x_S̄ − D_y y − D_r r`, i.e.
    /// `x_S ← M (u_now − C_S̄ x_S̄ − D_y y − D_r r)` with `M = C_Sᵀ (C_S C_Sᵀ)⁻¹`; the other
    /// states `S̄` keep their values (crate documentation, "Bumpless reset"). Clears any fault.
    ///
    /// # Errors
    /// [`ResetError::NonFiniteInput`] for a NaN/∞ argument, [`ResetError::NotReachable`] if no
    /// state reproduces an arbitrary `u` (`C_S` rank-deficient, e.g. order 0),
    /// [`ResetError::Overflow`] if the new state is not finite. On error nothing is changed.
    pub fn bumpless_reset(&mut self, y: &[T; NY], r: &[T; NR], u_now: &[T; NU]) -> Result<(), ResetError> {
        if first_non_finite(y).is_some() || first_non_finite(r).is_some() || first_non_finite(u_now).is_some() {
            return Err(ResetError::NonFiniteInput);
        }
        let (map, sel) = self.reset_map.as_ref().ok_or(ResetError::NotReachable)?;
        let m = &self.config.matrices;
        // v = u_now − C_S̄ x_S̄ − D_y y − D_r r (the kept states' x is zeroed on S).
        let mut kept = self.x;
        for k in 0..NX {
            if sel[k] {
                kept[k] = T::ZERO;
            }
        }
        let u_kept = affine(&m.c, &kept, &m.d_y, y, &m.d_r, r);
        let mut v = [T::ZERO; NU];
        for i in 0..NU {
            v[i] = u_now[i] - u_kept[i];
        }
        let mut xn = self.x;
        for k in 0..NX {
            if sel[k] {
                let mut s = T::ZERO;
                for i in 0..NU {
                    s = s + map[k][i] * v[i];
                }
                xn[k] = s;
            }
        }
        if first_non_finite(&xn).is_some() {
            return Err(ResetError::Overflow);
        }
        self.x = xn;
        self.fault = None;
        Ok(())
    }

    fn safe(&self, f: Fault) -> Step<T, NU> {
        Step { u: self.config.safe_output, saturated: [false; NU], fault: Some(f) }
    }

    fn latch(&mut self, f: Fault) -> Step<T, NU> {
        self.fault = Some(f);
        self.safe(f)
    }
}

/// `P x + Q y + R r`, each row summed left to right starting from zero, in the order
/// `P` terms, then `Q` terms, then `R` terms (the order of `odsmc_lti::Controller::step`).
#[inline]
fn affine<T: Real, const N: usize, const NX: usize, const NY: usize, const NR: usize>(
    p: &[[T; NX]; N],
    x: &[T; NX],
    q: &[[T; NY]; N],
    y: &[T; NY],
    rm: &[[T; NR]; N],
    r: &[T; NR],
) -> [T; N] {
    let mut out = [T::ZERO; N];
    for i in 0..N {
        let mut s = T::ZERO;
        for j in 0..NX {
            s = s + p[i][j] * x[j];
        }
        for j in 0..NY {
            s = s + q[i][j] * y[j];
        }
        for j in 0..NR {
            s = s + rm[i][j] * r[j];
        }
        out[i] = s;
    }
    out
}

/// Relative pivot threshold of the Gram factorisation: a row of `C_S` counts as independent of
/// the previous rows if the squared sine of its angle to their span exceeds `16 · NU · ε`
/// (rounding in the `LDLᵀ` pivots is a few `ε` relative to the diagonal entry).
fn gram_tolerance<T: Real, const NU: usize>() -> T {
    T::from_usize(16 * NU) * T::EPSILON
}

/// The bumpless-reset map: the integrator states if any are marked and `C_I` has full row rank,
/// else all states if `C` has full row rank, else `None`.
fn reset_map<T: Real, const NX: usize, const NU: usize>(
    c: &[[T; NX]; NU],
    integrators: &[bool; NX],
) -> Option<([[T; NU]; NX], [bool; NX])> {
    if integrators.iter().any(|&b| b)
        && let Some(m) = min_norm_map(c, integrators)
    {
        return Some((m, *integrators));
    }
    min_norm_map(c, &[true; NX]).map(|m| (m, [true; NX]))
}

/// `M = C_Sᵀ (C_S C_Sᵀ)⁻¹` with `C_S` the columns of `C` selected by `sel` (rows of `M` outside
/// `sel` are zero), via an `LDLᵀ` factorisation of the Gram matrix `G = C_S C_Sᵀ` (no square
/// roots, so no `libm`). `None` if a pivot fails the test of [`gram_tolerance`].
fn min_norm_map<T: Real, const NX: usize, const NU: usize>(
    c: &[[T; NX]; NU],
    sel: &[bool; NX],
) -> Option<[[T; NU]; NX]> {
    let mut g = [[T::ZERO; NU]; NU];
    for i in 0..NU {
        for j in 0..NU {
            let mut s = T::ZERO;
            for k in 0..NX {
                if sel[k] {
                    s = s + c[i][k] * c[j][k];
                }
            }
            g[i][j] = s;
        }
    }
    // G = L D Lᵀ, L unit lower triangular (Golub & Van Loan, Matrix Computations, Alg. 4.1.2).
    let tol = gram_tolerance::<T, NU>();
    let mut l = [[T::ZERO; NU]; NU];
    let mut d = [T::ZERO; NU];
    for j in 0..NU {
        let mut dj = g[j][j];
        for k in 0..j {
            dj = dj - l[j][k] * l[j][k] * d[k];
        }
        // Rejects NaN too: a NaN pivot is neither finite nor above the threshold.
        let independent = dj.is_finite() && dj > tol * g[j][j];
        if !independent {
            return None;
        }
        d[j] = dj;
        l[j][j] = T::ONE;
        for i in (j + 1)..NU {
            let mut s = g[i][j];
            for k in 0..j {
                s = s - l[i][k] * l[j][k] * d[k];
            }
            l[i][j] = s / dj;
        }
    }
    // G⁻¹ column by column: L z = e_col, D w = z, Lᵀ v = w.
    let mut ginv = [[T::ZERO; NU]; NU];
    for col in 0..NU {
        let mut z = [T::ZERO; NU];
        for i in 0..NU {
            let mut s = if i == col { T::ONE } else { T::ZERO };
            for k in 0..i {
                s = s - l[i][k] * z[k];
            }
            z[i] = s;
        }
        for i in 0..NU {
            z[i] = z[i] / d[i];
        }
        for ii in 0..NU {
            let i = NU - 1 - ii;
            let mut s = z[i];
            for k in (i + 1)..NU {
                s = s - l[k][i] * z[k];
            }
            z[i] = s;
        }
        for i in 0..NU {
            ginv[i][col] = z[i];
        }
    }
    let mut map = [[T::ZERO; NU]; NX];
    for k in 0..NX {
        if !sel[k] {
            continue;
        }
        for col in 0..NU {
            let mut s = T::ZERO;
            for i in 0..NU {
                s = s + c[i][k] * ginv[i][col];
            }
            map[k][col] = s;
        }
    }
    if map.iter().any(|row| first_non_finite(row).is_some()) {
        return None;
    }
    Some(map)
}
