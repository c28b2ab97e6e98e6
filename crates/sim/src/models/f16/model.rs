//! The nonlinear longitudinal F-16 model as a [`ContinuousModel`]: rigid-body longitudinal
//! equations over a flat, non-rotating earth, engine lag and elevator actuator.
//!
//! With `u = V cos α`, `w = V sin α` (β = 0, wings level, p = r = 0) the textbook's
//! six-degree-of-freedom equations reduce exactly to
//!
//! $$ \dot u = −q w − g \sin θ + (\bar q S C_X + T)/m, \qquad \dot w = q u + g \cos θ + \bar q S C_Z/m, $$
//! $$ \dot V = (u\dot u + w\dot w)/V, \quad \dot α = (u\dot w − w\dot u)/V^2, \quad \dot θ = q, \quad
//!    \dot q = \bar q S \bar c\, C_m / I_{yy}, \quad \dot h = u \sin θ − w \cos θ, $$
//! $$ \dot P = \mathrm{pdot}(P, \mathrm{tgear}(δ_{th})), \qquad
//!    \dot δ_e = \mathrm{sat}_{\dot δ_{max}}\big(ω_a\,(\mathrm{sat}_{δ_{max}}(δ_{e,c}) − δ_e)\big). $$
//!
//! (The engine's angular momentum h_x = 160 slug·ft²/s of the textbook only couples through
//! p and r, which are zero here.)

use super::aero::longitudinal_coefficients;
use super::atmosphere::{AirData, air_data};
use super::data::{CHORD_FT, G_FT_S2, IYY_SLUG_FT2, MASS_SLUG, WEIGHT_LBF, WING_AREA_FT2};
use super::engine::{power_rate, tgear, thrust_lbf};
use super::{F16Error, M_PER_FT, N_PER_LBF, PA_PER_PSF};
use crate::model::ContinuousModel;

/// Number of states.
pub const NX: usize = 7;
/// Number of inputs.
pub const NU: usize = 2;
/// Number of outputs.
pub const NY: usize = 6;

/// Index of the true airspeed V_t (m/s) in the state vector.
pub const VT: usize = 0;
/// Index of the angle of attack α (rad) in the state vector.
pub const ALPHA: usize = 1;
/// Index of the pitch angle θ (rad) in the state vector.
pub const THETA: usize = 2;
/// Index of the pitch rate q (rad/s) in the state vector.
pub const Q: usize = 3;
/// Index of the altitude h (m) in the state vector.
pub const ALT: usize = 4;
/// Index of the engine power level P (percent, 0–100) in the state vector.
pub const POWER: usize = 5;
/// Index of the elevator (symmetrical tailplane) position δe (rad) in the state vector.
pub const ELEVATOR: usize = 6;

/// Index of the elevator command δe,c (rad) in the input vector.
pub const ELEVATOR_CMD: usize = 0;
/// Index of the throttle δth (0–1) in the input vector.
pub const THROTTLE: usize = 1;

/// Output order: θ first (the controlled output of the thesis, §7.3), then what a cockpit shows.
pub const OUTPUT_THETA: usize = 0;
/// Output index of α (rad).
pub const OUTPUT_ALPHA: usize = 1;
/// Output index of q (rad/s).
pub const OUTPUT_Q: usize = 2;
/// Output index of V_t (m/s).
pub const OUTPUT_VT: usize = 3;
/// Output index of h (m).
pub const OUTPUT_ALT: usize = 4;
/// Output index of the elevator position δe (rad).
pub const OUTPUT_ELEVATOR: usize = 5;

/// The elevator (symmetrical tailplane) actuator: a first-order lag with rate and position
/// limits. Defaults are the textbook's F-16 values (Stevens & Lewis: lag 20.2 rad/s, i.e. time
/// constant 0.0495 s, rate limit 60°/s, deflection limit ±25° — the elevator range of the
/// aerodynamic data). The thesis's HIRM limit D2 (−40°…+10°) is a flight-envelope requirement
/// checked on the simulation, not a property of this actuator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElevatorActuator {
    /// Bandwidth ω_a of the lag (rad/s); default 20.2.
    pub bandwidth_rad_s: f64,
    /// Rate limit |δ̇e| ≤ this (rad/s); default 60°/s.
    pub rate_limit_rad_s: f64,
    /// Position limit |δe,c| ≤ this, applied to the command (rad); default 25°.
    pub position_limit_rad: f64,
}

impl Default for ElevatorActuator {
    fn default() -> Self {
        Self { bandwidth_rad_s: 20.2, rate_limit_rad_s: 60f64.to_radians(), position_limit_rad: 25f64.to_radians() }
    }
}

impl ElevatorActuator {
    /// The surface rate δ̇e (rad/s) at position `position` (rad) for command `command` (rad):
    /// `sat_rate(ω_a (sat_pos(command) − position))`. A position that starts inside the limits
    /// stays inside them.
    pub fn rate(&self, position: f64, command: f64) -> f64 {
        let target = command.clamp(-self.position_limit_rad, self.position_limit_rad);
        (self.bandwidth_rad_s * (target - position)).clamp(-self.rate_limit_rad_s, self.rate_limit_rad_s)
    }

    fn validate(&self) -> Result<(), F16Error> {
        for (name, v) in [
            ("actuator bandwidth", self.bandwidth_rad_s),
            ("actuator rate limit", self.rate_limit_rad_s),
            ("actuator position limit", self.position_limit_rad),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(F16Error::InvalidArgument {
                    name: name.into(),
                    reason: format!("must be finite and positive, got {v}"),
                });
            }
        }
        Ok(())
    }
}

/// Derived quantities a cockpit or a log wants next to the state (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Auxiliary {
    /// Mach number.
    pub mach: f64,
    /// Dynamic pressure q̄ (Pa).
    pub dynamic_pressure_pa: f64,
    /// Engine thrust (N).
    pub thrust_n: f64,
    /// Normal load factor n_z = −Z_aero/W (g), positive when lift pulls up.
    pub load_factor: f64,
    /// Flight-path angle γ = θ − α (rad).
    pub gamma_rad: f64,
}

/// The nonlinear longitudinal F-16 of Stevens & Lewis (the public stand-in for the thesis's
/// HIRM, Ch. 7), in SI units at its boundary.
///
/// * States (SI): `[V_t (m/s), α (rad), θ (rad), q (rad/s), h (m), P (engine power, %), δe (rad)]`.
/// * Inputs: `[δe,c (elevator command, rad), δth (throttle, 0–1; saturated to [0, 1])]`.
/// * Outputs: `[θ (rad), α (rad), q (rad/s), V_t (m/s), h (m), δe (rad)]` (θ first).
///
/// Conversions at the boundary: V_t and h are divided by 0.3048 m/ft (exact) before the
/// textbook's imperial equations and their rates multiplied by it afterwards; angles are
/// converted to degrees for the table look-ups only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct F16Longitudinal {
    xcg: f64,
    actuator: ElevatorActuator,
}

impl Default for F16Longitudinal {
    /// The textbook's nominal c.g., x_cg = 0.35 c̄, with the default actuator.
    fn default() -> Self {
        Self { xcg: 0.35, actuator: ElevatorActuator::default() }
    }
}

impl F16Longitudinal {
    /// The model with c.g. at `xcg` (fraction of the mean aerodynamic chord c̄ aft of its
    /// leading edge; the textbook uses 0.30–0.38, reference 0.35).
    ///
    /// # Errors
    /// [`F16Error::InvalidArgument`] unless `0 ≤ xcg ≤ 1`.
    pub fn new(xcg: f64) -> Result<Self, F16Error> {
        check_xcg(xcg)?;
        Ok(Self { xcg, actuator: ElevatorActuator::default() })
    }

    /// Replaces the actuator parameters.
    ///
    /// # Errors
    /// [`F16Error::InvalidArgument`] unless every parameter is finite and positive.
    pub fn with_actuator(mut self, actuator: ElevatorActuator) -> Result<Self, F16Error> {
        actuator.validate()?;
        self.actuator = actuator;
        Ok(self)
    }

    /// The c.g. position (fraction of c̄).
    pub fn xcg(&self) -> f64 {
        self.xcg
    }

    /// The elevator actuator.
    pub fn actuator(&self) -> &ElevatorActuator {
        &self.actuator
    }

    /// Air data at state `x` (imperial, see [`AirData`]).
    pub fn air_data(&self, x: &[f64; NX]) -> AirData {
        air_data(x[VT] / M_PER_FT, x[ALT] / M_PER_FT)
    }

    /// Mach number, dynamic pressure, thrust, load factor and flight-path angle at state `x`
    /// (SI units; the throttle does not enter, the thrust follows the power state).
    pub fn auxiliary(&self, x: &[f64; NX]) -> Auxiliary {
        let vt = x[VT] / M_PER_FT;
        let h = x[ALT] / M_PER_FT;
        let ad = air_data(vt, h);
        let c = longitudinal_coefficients(x[ALPHA].to_degrees(), x[ELEVATOR].to_degrees(), x[Q], vt, self.xcg);
        Auxiliary {
            mach: ad.mach,
            dynamic_pressure_pa: ad.qbar_psf * PA_PER_PSF,
            thrust_n: thrust_lbf(x[POWER], h, ad.mach) * N_PER_LBF,
            load_factor: -ad.qbar_psf * WING_AREA_FT2 * c.cz / WEIGHT_LBF,
            gamma_rad: x[THETA] - x[ALPHA],
        }
    }

    /// `ẋ = f(x, u)` on fixed-size arrays (SI units; see the type's doc). Never panics.
    pub fn rates(&self, x: &[f64; NX], u: &[f64; NU]) -> [f64; NX] {
        let vt = x[VT] / M_PER_FT;
        let h = x[ALT] / M_PER_FT;
        let (alpha, theta, q, power, elevator) = (x[ALPHA], x[THETA], x[Q], x[POWER], x[ELEVATOR]);
        let throttle = u[THROTTLE].clamp(0.0, 1.0);
        let ad = air_data(vt, h);
        let thrust = thrust_lbf(power, h, ad.mach);
        let c = longitudinal_coefficients(alpha.to_degrees(), elevator.to_degrees(), q, vt, self.xcg);
        let qs = ad.qbar_psf * WING_AREA_FT2;
        let (ub, wb) = (vt * alpha.cos(), vt * alpha.sin());
        let udot = -q * wb - G_FT_S2 * theta.sin() + (qs * c.cx + thrust) / MASS_SLUG;
        let wdot = q * ub + G_FT_S2 * theta.cos() + qs * c.cz / MASS_SLUG;
        let vtdot = (ub * udot + wb * wdot) / vt;
        let alphadot = (ub * wdot - wb * udot) / (vt * vt);
        let qdot = qs * CHORD_FT * c.cm / IYY_SLUG_FT2;
        let hdot = ub * theta.sin() - wb * theta.cos();
        [
            vtdot * M_PER_FT,
            alphadot,
            q,
            qdot,
            hdot * M_PER_FT,
            power_rate(power, tgear(throttle)),
            self.actuator.rate(elevator, u[ELEVATOR_CMD]),
        ]
    }

    /// `y = h(x)` on fixed-size arrays: `[θ, α, q, V_t, h, δe]`.
    pub fn outputs(&self, x: &[f64; NX]) -> [f64; NY] {
        [x[THETA], x[ALPHA], x[Q], x[VT], x[ALT], x[ELEVATOR]]
    }
}

pub(crate) fn check_xcg(xcg: f64) -> Result<(), F16Error> {
    if !(xcg.is_finite() && (0.0..=1.0).contains(&xcg)) {
        return Err(F16Error::InvalidArgument {
            name: "xcg".into(),
            reason: format!("the c.g. position is a fraction of the mean aerodynamic chord in [0, 1], got {xcg}"),
        });
    }
    Ok(())
}

impl ContinuousModel for F16Longitudinal {
    fn nx(&self) -> usize {
        NX
    }
    fn nu(&self) -> usize {
        NU
    }
    fn ny(&self) -> usize {
        NY
    }

    /// See [`F16Longitudinal::rates`]. Slices of the wrong length give NaN derivatives.
    fn derivative(&self, _t: f64, x: &[f64], u: &[f64], dx: &mut [f64]) {
        match (<&[f64; NX]>::try_from(x), <&[f64; NU]>::try_from(u), dx.len() == NX) {
            (Ok(x), Ok(u), true) => dx.copy_from_slice(&self.rates(x, u)),
            _ => dx.fill(f64::NAN),
        }
    }

    /// See [`F16Longitudinal::outputs`]. A state of the wrong length gives NaN outputs.
    fn output(&self, _t: f64, x: &[f64], _u: &[f64], y: &mut [f64]) {
        match (<&[f64; NX]>::try_from(x), y.len() == NY) {
            (Ok(x), true) => y.copy_from_slice(&self.outputs(x)),
            _ => y.fill(f64::NAN),
        }
    }

    fn state_names(&self) -> Vec<String> {
        ["V_t [m/s]", "alpha [rad]", "theta [rad]", "q [rad/s]", "h [m]", "P (engine power) [%]", "delta_e [rad]"]
            .map(String::from)
            .to_vec()
    }

    fn input_names(&self) -> Vec<String> {
        ["delta_e_cmd [rad]", "throttle [0..1]"].map(String::from).to_vec()
    }

    fn output_names(&self) -> Vec<String> {
        ["theta [rad]", "alpha [rad]", "q [rad/s]", "V_t [m/s]", "h [m]", "delta_e [rad]"].map(String::from).to_vec()
    }
}
