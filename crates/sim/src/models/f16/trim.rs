//! Trim of the longitudinal F-16 for straight flight at a given true airspeed, altitude, c.g.
//! and flight-path angle γ (γ = 0: straight and level), Stevens & Lewis §3.6.
//!
//! # Problem
//! Unknowns `z = (α, δe, δth)`; fixed `q = 0`, `θ = α + γ`, power at its equilibrium
//! `P = tgear(δth)`, elevator at its command. Trim is `V̇ = α̇ = q̇ = 0` (then `θ̇ = Ṗ = δ̇e = 0`
//! by construction and `ḣ = V sin γ`).
//!
//! # Method
//! 1. **Global bracketing.** For fixed α the balance is solved exactly for the other two
//!    unknowns: `q̇ = 0` is affine in δe between the elevator breakpoints (−12°, 0°, 12°), so its
//!    roots in `|δe| ≤ 25°` follow by linear interpolation; `V̇ = 0` is affine in the thrust,
//!    which fixes the power level (the thrust model is piecewise linear and monotone in P) and
//!    the throttle (`tgear⁻¹`). What is left is the scalar function `α ↦ α̇(α)`, scanned on a
//!    0.25° grid over the data range −10° ≤ α ≤ 45°; every sign change is bisected to 1e-14 rad.
//! 2. **Newton polish** on the full three-equation system with a central-difference Jacobian
//!    (steps 1e-7 in α (rad), δe (rad) and δth), at most 10 steps.
//! 3. **Residual check**: the result is accepted only if
//!    `‖(V̇, α̇, θ̇, q̇, Ṗ, δ̇e)‖₂ ≤ 1e-9` (SI units: m/s², rad/s, rad/s, rad/s², %/s, rad/s) and
//!    α, δe, δth are inside the data and control ranges.
//!
//! If several trims exist (possible near the stall), the one with the smallest α is returned
//! and the others are listed in [`TrimResult::other_alpha_rad`]. Two roots closer together than
//! the grid spacing can be missed; the residual check guarantees that what is returned is a trim.
//!
//! The textbook minimises `V̇² + 100(α̇² + q̇²)` with the simplex method instead; both methods
//! find the same equilibrium, and the bracketing scan can also report that no trim exists in
//! the data range.

use serde::{Deserialize, Serialize};

use super::aero::longitudinal_coefficients;
use super::atmosphere::air_data;
use super::data::{ALPHA_DEG, G_FT_S2, MASS_SLUG, WING_AREA_FT2};
use super::engine::{power_for_thrust, tgear, tgear_inverse, thrust_levels_lbf};
use super::model::{ALPHA, ELEVATOR, F16Longitudinal, NU, NX, Q, THETA, VT, check_xcg};
use super::{F16Error, M_PER_FT};

/// Lowest altitude of the model's envelope (ft): the engine tables start at sea level.
pub const MIN_ALT_FT: f64 = 0.0;
/// Highest altitude of the model's envelope (ft): the engine tables end at 50 000 ft.
pub const MAX_ALT_FT: f64 = 50_000.0;
/// Highest Mach number of the model's envelope: the thrust tables end at M = 1 and the
/// aerodynamic data contain no compressibility effects.
pub const MAX_MACH: f64 = 1.0;
/// Elevator range searched by the trim (deg): the deflection limit of the actuator and the
/// range of the aerodynamic data.
pub const TRIM_ELEVATOR_LIMIT_DEG: f64 = 25.0;
/// Acceptance threshold of the trim residual `‖(V̇, α̇, θ̇, q̇, Ṗ, δ̇e)‖₂` (SI units). Newton
/// typically ends at ~1e-14; 1e-9 leaves room for badly scaled conditions while still being
/// five orders of magnitude below anything visible in a simulation (1e-9 rad/s of α̇ is 0.2°
/// per 100 h).
pub const TRIM_TOLERANCE: f64 = 1e-9;

/// Grid spacing of the α scan (deg).
const ALPHA_GRID_DEG: f64 = 0.25;
/// Elevator breakpoints that bound the affine pieces of `q̇(δe)` (deg), extended to ±25°.
const ELEVATOR_PIECES_DEG: [f64; 5] = [-TRIM_ELEVATOR_LIMIT_DEG, -12.0, 0.0, 12.0, TRIM_ELEVATOR_LIMIT_DEG];

/// A trim request. Units: SI at the boundary (m/s, m, rad), x_cg as a fraction of c̄.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrimCondition {
    /// True airspeed V_t (m/s).
    pub vt_m_s: f64,
    /// Altitude h (m).
    pub alt_m: f64,
    /// c.g. position (fraction of the mean aerodynamic chord); textbook nominal 0.35.
    pub xcg: f64,
    /// Flight-path angle γ (rad); 0 for straight and level flight, positive climbing.
    pub gamma_rad: f64,
}

impl TrimCondition {
    /// Straight and level flight at `vt_m_s` (m/s) and `alt_m` (m), x_cg = 0.35.
    pub fn new(vt_m_s: f64, alt_m: f64) -> Self {
        Self { vt_m_s, alt_m, xcg: 0.35, gamma_rad: 0.0 }
    }

    /// Straight and level flight at `vt_ft_s` (ft/s) and `alt_ft` (ft), x_cg = 0.35 — the
    /// textbook's units (1 ft = 0.3048 m).
    pub fn from_imperial(vt_ft_s: f64, alt_ft: f64) -> Self {
        Self::new(vt_ft_s * M_PER_FT, alt_ft * M_PER_FT)
    }

    /// Sets the c.g. position (fraction of c̄).
    pub fn with_xcg(mut self, xcg: f64) -> Self {
        self.xcg = xcg;
        self
    }

    /// Sets the flight-path angle (rad).
    pub fn with_gamma(mut self, gamma_rad: f64) -> Self {
        self.gamma_rad = gamma_rad;
        self
    }

    /// True airspeed in ft/s.
    pub fn vt_ft_s(&self) -> f64 {
        self.vt_m_s / M_PER_FT
    }

    /// Altitude in ft.
    pub fn alt_ft(&self) -> f64 {
        self.alt_m / M_PER_FT
    }

    /// Checks the request against the model's envelope.
    ///
    /// # Errors
    /// [`F16Error::InvalidArgument`] for non-finite values, V_t ≤ 0, x_cg outside [0, 1] or
    /// |γ| ≥ 90°; [`F16Error::OutOfEnvelope`] for h outside 0…50 000 ft or M > 1.
    pub fn validate(&self) -> Result<(), F16Error> {
        if !(self.vt_m_s.is_finite() && self.vt_m_s > 0.0) {
            return Err(F16Error::InvalidArgument {
                name: "V_t".into(),
                reason: format!(
                    "the true airspeed must be finite and positive, got {} ft/s ({} m/s)",
                    short(self.vt_ft_s()),
                    short(self.vt_m_s)
                ),
            });
        }
        if !self.alt_m.is_finite() {
            return Err(F16Error::InvalidArgument {
                name: "altitude".into(),
                reason: format!("must be finite, got {}", self.alt_m),
            });
        }
        check_xcg(self.xcg)?;
        if !(self.gamma_rad.is_finite() && self.gamma_rad.abs() < std::f64::consts::FRAC_PI_2) {
            return Err(F16Error::InvalidArgument {
                name: "gamma".into(),
                reason: format!(
                    "the flight-path angle must satisfy |γ| < 90°, got {}°",
                    short(self.gamma_rad.to_degrees())
                ),
            });
        }
        let alt_ft = self.alt_ft();
        // 1e-6 ft absorbs the rounding of the m → ft conversion at the edges.
        if !(MIN_ALT_FT - 1e-6..=MAX_ALT_FT + 1e-6).contains(&alt_ft) {
            return Err(F16Error::OutOfEnvelope {
                detail: format!(
                    "altitude {alt_ft:.1} ft ({:.1} m) is outside the engine tables' range 0…50 000 ft",
                    self.alt_m
                ),
            });
        }
        let mach = air_data(self.vt_ft_s(), alt_ft).mach;
        if mach > MAX_MACH {
            return Err(F16Error::OutOfEnvelope {
                detail: format!(
                    "V_t = {:.1} ft/s is Mach {mach:.3} at {alt_ft:.0} ft; the model is subsonic (M ≤ 1: the thrust \
                     tables end at M = 1 and the aerodynamic data have no compressibility effects)",
                    self.vt_ft_s()
                ),
            });
        }
        Ok(())
    }
}

/// A trimmed flight condition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrimResult {
    /// The request.
    pub condition: TrimCondition,
    /// Angle of attack α (rad).
    pub alpha_rad: f64,
    /// Pitch angle θ = α + γ (rad).
    pub theta_rad: f64,
    /// Elevator deflection δe (deg, textbook convention: positive trailing edge down).
    pub elevator_deg: f64,
    /// Throttle δth (0–1).
    pub throttle: f64,
    /// Engine power level P = tgear(δth) (percent).
    pub power_percent: f64,
    /// `‖(V̇, α̇, θ̇, q̇, Ṗ, δ̇e)‖₂` at the trim (SI units), ≤ [`TRIM_TOLERANCE`].
    pub residual: f64,
    /// The trimmed state of [`F16Longitudinal`] (SI units).
    pub state: [f64; NX],
    /// The trim input `[δe,c (rad), δth]`.
    pub input: [f64; NU],
    /// Angles of attack (rad) of further trims found at this condition (empty as a rule).
    pub other_alpha_rad: Vec<f64>,
}

/// Why the balance at a fixed α has no solution inside the control ranges.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Infeasible {
    Elevator,
    ThrustAboveMaximum,
    ThrustBelowIdle,
}

/// The balance at fixed α: elevator and throttle that zero q̇ and V̇, and the α̇ that is left.
#[derive(Debug, Clone, Copy)]
struct Balance {
    alpha_dot: f64,
    elevator_deg: f64,
    throttle: f64,
}

struct Balancer {
    vt_ft_s: f64,
    alt_ft: f64,
    xcg: f64,
    gamma: f64,
    qbar_psf: f64,
    mach: f64,
}

impl Balancer {
    fn new(c: &TrimCondition) -> Self {
        let (vt_ft_s, alt_ft) = (c.vt_ft_s(), c.alt_ft());
        let ad = air_data(vt_ft_s, alt_ft);
        Self { vt_ft_s, alt_ft, xcg: c.xcg, gamma: c.gamma_rad, qbar_psf: ad.qbar_psf, mach: ad.mach }
    }

    /// Pitching-moment balance at q = 0: the root of Cm(α, δe) (affine between breakpoints)
    /// closest to δe = 0.
    fn elevator_for_moment(&self, alpha_deg: f64) -> Option<f64> {
        let cm = |de: f64| longitudinal_coefficients(alpha_deg, de, 0.0, self.vt_ft_s, self.xcg).cm;
        let mut best: Option<f64> = None;
        for w in ELEVATOR_PIECES_DEG.windows(2) {
            let (a, b) = (w[0], w[1]);
            let (ma, mb) = (cm(a), cm(b));
            let root = if ma == 0.0 {
                Some(a)
            } else if mb == 0.0 {
                Some(b)
            } else if ma * mb < 0.0 {
                Some(a - ma * (b - a) / (mb - ma))
            } else {
                None
            };
            if let Some(r) = root {
                if best.is_none_or(|x| r.abs() < x.abs()) {
                    best = Some(r);
                }
            }
        }
        best
    }

    fn balance(&self, alpha_deg: f64) -> Result<Balance, Infeasible> {
        let elevator_deg = self.elevator_for_moment(alpha_deg).ok_or(Infeasible::Elevator)?;
        let c = longitudinal_coefficients(alpha_deg, elevator_deg, 0.0, self.vt_ft_s, self.xcg);
        let alpha = alpha_deg.to_radians();
        let theta = alpha + self.gamma;
        let qs = self.qbar_psf * WING_AREA_FT2;
        // Body accelerations without thrust (ft/s²).
        let a0 = -G_FT_S2 * theta.sin() + qs * c.cx / MASS_SLUG;
        let w0 = G_FT_S2 * theta.cos() + qs * c.cz / MASS_SLUG;
        // V̇ = cos α (a0 + T/m) + sin α w0 = 0  ⇒  T = −m (a0 + tan α · w0).
        let thrust = -MASS_SLUG * (a0 + alpha.tan() * w0);
        let power = power_for_thrust(thrust, self.alt_ft, self.mach).ok_or_else(|| {
            let (idle, _, _) = thrust_levels_lbf(self.alt_ft, self.mach);
            if thrust < idle { Infeasible::ThrustBelowIdle } else { Infeasible::ThrustAboveMaximum }
        })?;
        let throttle = tgear_inverse(power);
        if !(0.0..=1.0).contains(&throttle) {
            return Err(Infeasible::ThrustAboveMaximum);
        }
        let udot = a0 + thrust / MASS_SLUG;
        let alpha_dot = (alpha.cos() * w0 - alpha.sin() * udot) / self.vt_ft_s;
        Ok(Balance { alpha_dot, elevator_deg, throttle })
    }
}

/// State and input of the model for trim unknowns `z = (α [rad], δe [rad], δth)`.
fn assemble(c: &TrimCondition, z: [f64; 3]) -> ([f64; NX], [f64; NU]) {
    let [alpha, elevator, throttle] = z;
    ([c.vt_m_s, alpha, alpha + c.gamma_rad, 0.0, c.alt_m, tgear(throttle), elevator], [elevator, throttle])
}

/// The trim equations `(V̇, α̇, q̇)` (SI units).
fn equations(model: &F16Longitudinal, c: &TrimCondition, z: [f64; 3]) -> [f64; 3] {
    let (x, u) = assemble(c, z);
    let d = model.rates(&x, &u);
    [d[VT], d[ALPHA], d[Q]]
}

/// The full residual `‖(V̇, α̇, θ̇, q̇, Ṗ, δ̇e)‖₂` (ḣ = V sin γ is prescribed, not a residual).
fn residual(model: &F16Longitudinal, x: &[f64; NX], u: &[f64; NU]) -> f64 {
    let d = model.rates(x, u);
    d.iter().enumerate().filter(|(i, _)| *i != super::model::ALT).map(|(_, v)| v * v).sum::<f64>().sqrt()
}

fn norm3(r: &[f64; 3]) -> f64 {
    (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt()
}

/// Solves the 3×3 system `J s = r` by Gaussian elimination with partial pivoting; `None` if
/// `J` is (numerically) singular.
fn solve3(mut j: [[f64; 3]; 3], mut r: [f64; 3]) -> Option<[f64; 3]> {
    let scale = j.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    for col in 0..3 {
        let piv = (col..3).max_by(|&a, &b| j[a][col].abs().total_cmp(&j[b][col].abs()))?;
        let pivot = j[piv][col].abs();
        if pivot.is_nan() || pivot <= 1e-14 * scale {
            return None;
        }
        j.swap(col, piv);
        r.swap(col, piv);
        let pivot_row = j[col];
        for row in col + 1..3 {
            let f = j[row][col] / pivot_row[col];
            for (v, p) in j[row].iter_mut().zip(pivot_row.iter()).skip(col) {
                *v -= f * p;
            }
            r[row] -= f * r[col];
        }
    }
    let mut s = [0.0; 3];
    for row in (0..3).rev() {
        let mut acc = r[row];
        for k in row + 1..3 {
            acc -= j[row][k] * s[k];
        }
        s[row] = acc / j[row][row];
    }
    Some(s)
}

/// Newton iteration on the trim equations from `z` (central-difference Jacobian, step 1e-7;
/// a step is taken only if it reduces ‖r‖).
fn newton_polish(model: &F16Longitudinal, c: &TrimCondition, mut z: [f64; 3]) -> [f64; 3] {
    const STEP: f64 = 1e-7;
    let mut r = equations(model, c, z);
    for _ in 0..10 {
        if norm3(&r) < 1e-15 {
            break;
        }
        let mut jac = [[0.0; 3]; 3];
        for k in 0..3 {
            let (mut zp, mut zm) = (z, z);
            zp[k] += STEP;
            zm[k] -= STEP;
            let (rp, rm) = (equations(model, c, zp), equations(model, c, zm));
            for i in 0..3 {
                jac[i][k] = (rp[i] - rm[i]) / (2.0 * STEP);
            }
        }
        let Some(s) = solve3(jac, r) else { break };
        let zn = [z[0] - s[0], z[1] - s[1], z[2] - s[2]];
        let rn = equations(model, c, zn);
        let (new_norm, old_norm) = (norm3(&rn), norm3(&r));
        if new_norm.is_nan() || new_norm >= old_norm {
            break;
        }
        z = zn;
        r = rn;
    }
    z
}

/// Trims the longitudinal F-16 at `condition` (see the module doc for the method).
///
/// # Errors
/// * [`F16Error::InvalidArgument`] / [`F16Error::OutOfEnvelope`] from
///   [`TrimCondition::validate`];
/// * [`F16Error::NoTrim`] if no equilibrium exists with −10° ≤ α ≤ 45°, |δe| ≤ 25° and
///   0 ≤ δth ≤ 1 (e.g. below the minimum speed, or a climb steeper than the thrust allows),
///   with the reason found on the α grid.
///
/// # References
/// Stevens & Lewis, *Aircraft Control and Simulation*, 2nd ed., 2003, §3.6 (trim of the F-16,
/// Tables 3.6-2 and 3.6-3, which this function reproduces; see the tests).
pub fn trim(condition: &TrimCondition) -> Result<TrimResult, F16Error> {
    condition.validate()?;
    let model = F16Longitudinal::new(condition.xcg)?;
    let bal = Balancer::new(condition);
    let n = ((ALPHA_DEG.point(ALPHA_DEG.n - 1) - ALPHA_DEG.x0) / ALPHA_GRID_DEG).round() as usize;
    let grid: Vec<f64> = (0..=n).map(|k| ALPHA_DEG.x0 + k as f64 * ALPHA_GRID_DEG).collect();
    let values: Vec<Result<Balance, Infeasible>> = grid.iter().map(|&a| bal.balance(a)).collect();

    let mut candidates: Vec<[f64; 3]> = Vec::new();
    let to_z = |a_deg: f64, b: &Balance| [a_deg.to_radians(), b.elevator_deg.to_radians(), b.throttle];
    for k in 0..grid.len() {
        let Ok(bk) = values[k] else { continue };
        if bk.alpha_dot == 0.0 {
            candidates.push(to_z(grid[k], &bk));
            continue;
        }
        let Some(Ok(bn)) = values.get(k + 1) else { continue };
        if bk.alpha_dot * bn.alpha_dot >= 0.0 {
            continue;
        }
        // Bisection on α (deg) inside [grid[k], grid[k+1]].
        let (mut lo, mut hi, mut glo) = (grid[k], grid[k + 1], bk.alpha_dot);
        let mut last = None;
        let mut ok = true;
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi || (hi - lo).to_radians() < 1e-14 {
                break;
            }
            match bal.balance(mid) {
                Ok(bm) => {
                    last = Some((mid, bm));
                    if bm.alpha_dot == 0.0 {
                        break;
                    }
                    if glo * bm.alpha_dot < 0.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                        glo = bm.alpha_dot;
                    }
                }
                Err(_) => {
                    ok = false;
                    break;
                }
            }
        }
        if let (true, Some((a, b))) = (ok, last) {
            candidates.push(to_z(a, &b));
        }
    }

    let alpha_range = ALPHA_DEG.x0.to_radians()..=ALPHA_DEG.point(ALPHA_DEG.n - 1).to_radians();
    let elevator_limit = TRIM_ELEVATOR_LIMIT_DEG.to_radians();
    let mut accepted: Vec<([f64; NX], [f64; NU], f64)> = Vec::new();
    for z0 in candidates {
        let z = newton_polish(&model, condition, z0);
        let (x, u) = assemble(condition, z);
        let res = residual(&model, &x, &u);
        let inside = alpha_range.contains(&z[0]) && z[1].abs() <= elevator_limit && (0.0..=1.0).contains(&z[2]);
        if inside && res <= TRIM_TOLERANCE && !accepted.iter().any(|(xa, _, _)| (xa[ALPHA] - z[0]).abs() < 1e-8) {
            accepted.push((x, u, res));
        }
    }
    accepted.sort_by(|a, b| a.0[ALPHA].total_cmp(&b.0[ALPHA]));
    let Some((x, u, res)) = accepted.first().copied() else {
        return Err(no_trim(condition, &values));
    };
    Ok(TrimResult {
        condition: *condition,
        alpha_rad: x[ALPHA],
        theta_rad: x[THETA],
        elevator_deg: x[ELEVATOR].to_degrees(),
        throttle: u[1],
        power_percent: x[super::model::POWER],
        residual: res,
        state: x,
        input: u,
        other_alpha_rad: accepted.iter().skip(1).map(|(x, _, _)| x[ALPHA]).collect(),
    })
}

fn no_trim(c: &TrimCondition, values: &[Result<Balance, Infeasible>]) -> F16Error {
    let count = |w: Infeasible| values.iter().filter(|v| matches!(v, Err(e) if *e == w)).count();
    let (el, hi, lo) =
        (count(Infeasible::Elevator), count(Infeasible::ThrustAboveMaximum), count(Infeasible::ThrustBelowIdle));
    F16Error::NoTrim {
        detail: format!(
            "no equilibrium at V_t = {:.1} ft/s ({:.2} m/s), h = {:.0} ft, x_cg = {}, γ = {}° with −10° ≤ α ≤ 45°, \
             |δe| ≤ 25°, 0 ≤ throttle ≤ 1 (on the {}-point α grid: no elevator balances the pitching moment at \
             {el} points, the thrust needed exceeds maximum afterburner at {hi} and is below idle at {lo}; \
             {} feasible points without a root of α̇)",
            c.vt_ft_s(),
            c.vt_m_s,
            c.alt_ft(),
            c.xcg,
            short(c.gamma_rad.to_degrees()),
            values.len(),
            values.len() - el - hi - lo,
        ),
    }
}

/// A number for messages: at most 6 decimals, trailing zeros dropped, so that a value that went
/// through a unit conversion (−60° → rad → °) prints as the user typed it.
fn short(x: f64) -> String {
    if !x.is_finite() {
        return x.to_string();
    }
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::f16::model::{ALT, POWER};

    fn level(vt_ft_s: f64, alt_ft: f64, xcg: f64) -> TrimResult {
        trim(&TrimCondition::from_imperial(vt_ft_s, alt_ft).with_xcg(xcg)).expect("trim exists")
    }

    /// |value − printed| ≤ half a unit in the printed value's last place (the printed numbers
    /// are rounded; a correct model must round to them).
    fn rounds_to(value: f64, printed: f64, last_place: f64) -> bool {
        (value - printed).abs() <= 0.5 * last_place + 1e-12
    }

    #[test]
    fn textbook_table_3_6_3_nominal_and_cg_variations() {
        // Stevens & Lewis Table 3.6-3: V_t = 502 ft/s, h = 0, γ = 0.
        // x_cg = 0.35: α = 0.03691 rad, δth = 0.1385, δe = −0.7588°.
        let t = level(502.0, 0.0, 0.35);
        assert!(rounds_to(t.alpha_rad, 0.03691, 1e-5), "{}", t.alpha_rad);
        assert!(rounds_to(t.throttle, 0.1385, 1e-4), "{}", t.throttle);
        assert!(rounds_to(t.elevator_deg, -0.7588, 1e-4), "{}", t.elevator_deg);
        assert_eq!(t.theta_rad, t.alpha_rad);
        assert!(t.residual <= TRIM_TOLERANCE, "{}", t.residual);
        // x_cg = 0.30: α = 0.03936 rad, δth = 0.1485, δe = −1.931°.
        let t = level(502.0, 0.0, 0.30);
        assert!(rounds_to(t.alpha_rad, 0.03936, 1e-5), "{}", t.alpha_rad);
        assert!(rounds_to(t.throttle, 0.1485, 1e-4), "{}", t.throttle);
        assert!(rounds_to(t.elevator_deg, -1.931, 1e-3), "{}", t.elevator_deg);
        // x_cg = 0.38: α = 0.03544 rad, δth = 0.1325, δe = −0.05590°.
        let t = level(502.0, 0.0, 0.38);
        assert!(rounds_to(t.alpha_rad, 0.03544, 1e-5), "{}", t.alpha_rad);
        assert!(rounds_to(t.throttle, 0.1325, 1e-4), "{}", t.throttle);
        assert!(rounds_to(t.elevator_deg, -0.05590, 1e-5), "{}", t.elevator_deg);
    }

    #[test]
    fn textbook_table_3_6_2_speed_sweep() {
        // Stevens & Lewis Table 3.6-2: sea level, x_cg = 0.35, straight and level.
        // (V_t ft/s, throttle, α deg, δe deg) with the last printed places.
        let rows: [(f64, f64, f64, f64, f64, f64); 15] = [
            (140.0, 0.736, 40.3, -1.36, 0.1, 0.01),
            (150.0, 0.619, 34.6, 0.173, 0.1, 0.001),
            (170.0, 0.464, 27.2, 0.621, 0.1, 0.001),
            (200.0, 0.287, 19.7, 0.723, 0.1, 0.001),
            (260.0, 0.148, 11.6, -0.090, 0.1, 0.001),
            (300.0, 0.122, 8.49, -0.591, 0.01, 0.001),
            (350.0, 0.107, 5.87, -0.539, 0.01, 0.001),
            (400.0, 0.108, 4.16, -0.591, 0.01, 0.001),
            (440.0, 0.113, 3.19, -0.671, 0.01, 0.001),
            (500.0, 0.137, 2.14, -0.756, 0.01, 0.001),
            (540.0, 0.160, 1.63, -0.798, 0.01, 0.001),
            (600.0, 0.200, 1.04, -0.846, 0.01, 0.001),
            (640.0, 0.230, 0.742, -0.871, 0.001, 0.001),
            (700.0, 0.282, 0.382, -0.900, 0.001, 0.001),
            (800.0, 0.378, -0.045, -0.943, 0.001, 0.001),
        ];
        for (vt, th, a, de, a_place, de_place) in rows {
            let t = level(vt, 0.0, 0.35);
            let a_deg = t.alpha_rad.to_degrees();
            assert!(rounds_to(t.throttle, th, 0.001), "{vt} ft/s: throttle {} vs {th}", t.throttle);
            assert!(rounds_to(a_deg, a, a_place), "{vt} ft/s: α {a_deg} vs {a}");
            assert!(rounds_to(t.elevator_deg, de, de_place), "{vt} ft/s: δe {} vs {de}", t.elevator_deg);
            assert!(t.residual <= TRIM_TOLERANCE);
        }
    }

    #[test]
    fn the_130_ft_s_row_needs_alpha_beyond_the_data() {
        // The textbook's first row (130 ft/s: α = 45.6°) lies beyond the last α breakpoint
        // (45°), on the table's linear extrapolation; this trim only accepts α inside the data.
        match trim(&TrimCondition::from_imperial(130.0, 0.0)) {
            Err(F16Error::NoTrim { detail }) => assert!(detail.contains("130.0 ft/s"), "{detail}"),
            other => panic!("expected NoTrim, got {other:?}"),
        }
        // Far below the stall speed: no trim either, and the message says why.
        match trim(&TrimCondition::from_imperial(80.0, 0.0)) {
            Err(F16Error::NoTrim { detail }) => assert!(detail.contains("α grid"), "{detail}"),
            other => panic!("expected NoTrim, got {other:?}"),
        }
    }

    #[test]
    fn climbing_trim_needs_the_extra_thrust_w_sin_gamma() {
        let base = TrimCondition::from_imperial(502.0, 0.0);
        let level = trim(&base).unwrap();
        let gamma = 3f64.to_radians();
        let climb = trim(&base.with_gamma(gamma)).unwrap();
        assert!((climb.theta_rad - climb.alpha_rad - gamma).abs() < 1e-15);
        assert!(climb.residual <= TRIM_TOLERANCE);
        let model = F16Longitudinal::default();
        let d = model.rates(&climb.state, &climb.input);
        assert!((d[ALT] - climb.condition.vt_m_s * gamma.sin()).abs() < 1e-9);
        // Along the flight path T cos α − D = W sin γ (small α change): the thrust increment
        // is W sin γ = 1072 lbf up to the change in drag with the lift coefficient (≲ 5 %).
        let mach = air_data(502.0, 0.0).mach;
        let thrust = |p: f64| super::super::engine::thrust_lbf(p, 0.0, mach);
        let dt = thrust(climb.state[POWER]) - thrust(level.state[POWER]);
        let w_sin = super::super::data::WEIGHT_LBF * gamma.sin();
        assert!((dt - w_sin).abs() < 0.05 * w_sin, "ΔT = {dt}, W sin γ = {w_sin}");
    }

    #[test]
    fn the_trim_is_an_equilibrium_of_the_simulated_model() {
        // RK4 (dt = 0.01 s) from the 502 ft/s trim for 5 s: the state must not move. The
        // x_cg = 0.35 airframe has an unstable real mode (+0.098 1/s), which amplifies the
        // ≈1e-14 residual by ≤ e^0.5; 1e-10 leaves margin for rounding in 500 steps.
        let t = level(502.0, 0.0, 0.35);
        let m = F16Longitudinal::default();
        let mut x = t.state;
        let h = 0.01;
        for _ in 0..500 {
            let k1 = m.rates(&x, &t.input);
            let add = |x: &[f64; NX], k: &[f64; NX], s: f64| std::array::from_fn::<f64, NX, _>(|i| x[i] + s * k[i]);
            let k2 = m.rates(&add(&x, &k1, h / 2.0), &t.input);
            let k3 = m.rates(&add(&x, &k2, h / 2.0), &t.input);
            let k4 = m.rates(&add(&x, &k3, h), &t.input);
            x = std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        }
        for (i, (v, v0)) in x.iter().zip(t.state.iter()).enumerate() {
            assert!((v - v0).abs() < 1e-10 * v0.abs().max(1.0), "state {i}: {v} vs {v0}");
        }
    }

    #[test]
    fn invalid_and_out_of_envelope_requests() {
        let e = TrimCondition::from_imperial(-1.0, 0.0).validate().unwrap_err();
        assert_eq!(
            e.to_string(),
            "invalid argument V_t: the true airspeed must be finite and positive, got -1 ft/s (-0.3048 m/s)"
        );
        assert!(matches!(trim(&TrimCondition::from_imperial(502.0, 60_000.0)), Err(F16Error::OutOfEnvelope { .. })));
        assert!(matches!(trim(&TrimCondition::from_imperial(502.0, -100.0)), Err(F16Error::OutOfEnvelope { .. })));
        let e = trim(&TrimCondition::from_imperial(1200.0, 0.0)).unwrap_err();
        assert!(matches!(e, F16Error::OutOfEnvelope { .. }) && e.to_string().contains("Mach 1.07"), "{e}");
        assert!(matches!(
            trim(&TrimCondition::from_imperial(502.0, 0.0).with_xcg(1.5)),
            Err(F16Error::InvalidArgument { .. })
        ));
        assert!(matches!(
            trim(&TrimCondition::from_imperial(502.0, 0.0).with_gamma(2.0)),
            Err(F16Error::InvalidArgument { .. })
        ));
        assert!(matches!(trim(&TrimCondition::new(f64::NAN, 0.0)), Err(F16Error::InvalidArgument { .. })));
        // The envelope edges themselves are accepted (50 000 ft, given in metres).
        assert!(TrimCondition::new(250.0, 50_000.0 * M_PER_FT).validate().is_ok());
    }

    #[test]
    fn small_linear_solver() {
        let j = [[2.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 4.0]];
        let s = solve3(j, [3.0, 5.0, 5.0]).unwrap();
        for (v, e) in s.iter().zip([1.0, 1.0, 1.0]) {
            assert!((v - e).abs() < 1e-14);
        }
        assert!(solve3([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]], [1.0, 2.0, 3.0]).is_none());
    }
}
