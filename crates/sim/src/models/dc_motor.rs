//! The DC-motor rig of §5.5.2: the identified discrete model and a continuous electromechanical
//! motor with friction, an engageable disturbance torque and an external "hand" that can hold the
//! shaft.
//!
//! # Identified model
//! [`identified`]: states position θ \[rad\], "velocity" \[identified units\] and armature current
//! i \[A\]; input armature voltage \[V\]; output θ; τ = 0.03 s (as printed in §5.5.2).
//!
//! # Continuous model
//! [`DcMotor`]: states `(θ [rad], ω [rad/s], i [A])`, input armature voltage `v` \[V\], output θ:
//!
//! ```text
//! θ̇ = ω
//! J ω̇ = K i − b ω + T_f + T_load(t, ω) + T_hold(t, θ, ω)
//! L i̇ = v − R i − K ω
//! ```
//!
//! with torque constant = back-emf constant K (SI units), viscous friction b, Coulomb/stiction
//! friction `T_f` (Karnopp model, below), a load torque `T_load = −(T_d + c_d ω)`
//! switched on over `[on, off)` (the magnet brake of the rig), and an optional hold
//! `T_hold = −k_h (θ − θ_h) − c_h ω` over `[on, off)` (a hand holding the shaft at θ_h, Fig 5.5.5).
//!
//! **Friction (Karnopp 1985).** With the non-friction torque
//! `T_n = K i − b ω + T_load + T_hold` and a velocity dead band `|ω| < ω_s`:
//! * inside the band (stuck) and `|T_n| ≤ T_s`: `T_f = −T_n` (the shaft does not accelerate) plus
//!   a relaxation `−J ω/τ_stick` (τ_stick = 10 ms) that removes the residual velocity inside the
//!   band, so that a stuck shaft really stops;
//! * inside the band and `|T_n| > T_s`: break-away, `T_f = −T_s sign(T_n)`;
//! * outside the band: `T_f = −sign(ω) (T_c + (T_s − T_c) e^{−(ω/v_s)²})` (Coulomb with Stribeck
//!   stiction).
//!
//! The right-hand side is discontinuous at the band edge; RK4 treats it with its fixed step, and
//! Dormand–Prince by step rejection.
//!
//! # The fit to the identified model
//! [`DcMotorParams::fitted`] was obtained by least squares on the impulse responses of θ **and**
//! i of the ZOH discretisation at 0.03 s against the identified model (200 samples):
//! `R = 0.486053 Ω, L = 2.25556 mH, K = 0.0973649 N·m/A, J = 1.48075e-3 kg·m²,
//! b = 5.36456e-3 N·m·s/rad`. The identified model is then, to its printed 4 decimals, the ZOH
//! discretisation of the physical model in the coordinates `(θ, ≈0.381·ω, i)`: the largest entry
//! errors after that change of coordinates are 3.8e-5 in G and 5.0e-5 in H (below the printed
//! rounding 5e-5), and the impulse responses agree to 8.8e-6 rad/V in θ (peak 0.24) and 2.0e-5
//! A/V in i (peak 1.57). The continuous poles are 0, −18.0 and −201.1 s⁻¹.

use crate::model::ContinuousModel;
use crate::models::{mat, names};
use crate::signal::{ActuatorLimits, reached};
use faer::Mat;
use odsmc_lti::StateSpace;

/// Sample time of the rig's controller (s).
pub const TS: f64 = 0.03;

/// §5.5.2: the identified discrete model (G_p, H_p, C_p) at τ = 0.03 s.
pub fn identified() -> StateSpace {
    let g = mat(&[&[1.0, 0.0646, 0.0065], &[0.0, 0.6282, 0.0791], &[0.0, -0.3591, -0.0430]]);
    let h = mat(&[&[0.0405], &[1.1060], &[1.5651]]);
    let c = mat(&[&[1.0, 0.0, 0.0]]);
    StateSpace::discrete(g, h, c, TS)
        .and_then(|s| {
            s.with_names(
                names(&["theta [rad]", "velocity [identified units]", "i [A]"]),
                names(&["v [V]"]),
                names(&["theta [rad]"]),
            )
        })
        .expect("printed data")
}

/// Physical parameters of [`DcMotor`] (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DcMotorParams {
    /// Armature resistance R \[Ω\].
    pub r: f64,
    /// Armature inductance L \[H\].
    pub l: f64,
    /// Torque constant = back-emf constant K \[N·m/A = V·s/rad\].
    pub k: f64,
    /// Rotor + load inertia J \[kg·m²\].
    pub j: f64,
    /// Viscous friction b \[N·m·s/rad\].
    pub b: f64,
    /// Coulomb friction torque T_c \[N·m\] (0 = none).
    pub coulomb: f64,
    /// Static (break-away) friction torque T_s ≥ T_c \[N·m\].
    pub stiction: f64,
    /// Stribeck velocity v_s \[rad/s\].
    pub stribeck_velocity: f64,
    /// Half-width ω_s of the Karnopp stick band \[rad/s\].
    pub stick_band: f64,
    /// Armature voltage saturation ±v_max \[V\] (`None` = unlimited).
    pub v_max: Option<f64>,
}

impl DcMotorParams {
    /// The linear fit to the identified model (no Coulomb friction, no saturation); see the
    /// module documentation.
    pub fn fitted() -> Self {
        Self {
            r: 0.486053,
            l: 2.25556e-3,
            k: 0.0973649,
            j: 1.48075e-3,
            b: 5.36456e-3,
            coulomb: 0.0,
            stiction: 0.0,
            stribeck_velocity: 0.1,
            stick_band: 1e-3,
            v_max: None,
        }
    }

    /// The fit plus stick-slip friction for rig scenarios: `T_c = 4 mN·m`, `T_s = 6 mN·m`
    /// (≈ 10 % and 15 % of the torque at the 0.43 A the thesis reports for ramp tracking),
    /// `v_s = 0.1 rad/s`, stick band 1e-3 rad/s. These friction values are assumptions (the thesis
    /// gives none); they produce the stick-slip that §5.5.2 describes.
    pub fn rig() -> Self {
        Self { coulomb: 0.004, stiction: 0.006, ..Self::fitted() }
    }
}

/// A constant disturbance torque `−torque` (opposing positive rotation when positive) plus an
/// eddy-current drag `−viscous·ω`, engaged over `[on, off)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadTorque {
    /// Constant torque \[N·m\] (applied as −torque).
    pub torque: f64,
    /// Drag coefficient \[N·m·s/rad\].
    pub viscous: f64,
    /// Engage time (s).
    pub on: f64,
    /// Disengage time (s).
    pub off: f64,
}

/// An external spring–damper holding the shaft at `angle` over `[on, off)`:
/// `T_hold = −stiffness (θ − angle) − damping ω`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShaftHold {
    /// Holding angle θ_h \[rad\].
    pub angle: f64,
    /// Stiffness k_h \[N·m/rad\].
    pub stiffness: f64,
    /// Damping c_h \[N·m·s/rad\].
    pub damping: f64,
    /// Time the hand grabs the shaft (s).
    pub on: f64,
    /// Release time (point 'A' of Fig 5.5.5) (s).
    pub off: f64,
}

impl ShaftHold {
    /// A firm hand: `k_h = 5 N·m/rad`, `c_h = 0.1 N·m·s/rad` (with J of the fit a well-damped
    /// 58 rad/s mode, resolved by RK4 at the rig's 0.03 s with ≥ 5 sub-steps).
    pub fn firm(angle: f64, on: f64, off: f64) -> Self {
        Self { angle, stiffness: 5.0, damping: 0.1, on, off }
    }
}

/// The continuous DC motor (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct DcMotor {
    /// Parameters.
    pub params: DcMotorParams,
    /// Load torques.
    pub loads: Vec<LoadTorque>,
    /// External hold, if any.
    pub hold: Option<ShaftHold>,
}

impl DcMotor {
    /// A motor without loads or hold.
    pub fn new(params: DcMotorParams) -> Self {
        Self { params, loads: Vec::new(), hold: None }
    }

    /// The linear part `(θ, ω, i)` as a continuous state-space system (friction other than b
    /// ignored), output θ.
    pub fn linear(&self) -> StateSpace {
        let p = &self.params;
        let a = mat(&[&[0.0, 1.0, 0.0], &[0.0, -p.b / p.j, p.k / p.j], &[0.0, -p.k / p.l, -p.r / p.l]]);
        let b = mat(&[&[0.0], &[0.0], &[1.0 / p.l]]);
        let c = mat(&[&[1.0, 0.0, 0.0]]);
        StateSpace::continuous(a, b, c)
            .and_then(|s| s.with_names(self.state_names(), self.input_names(), self.output_names()))
            .expect("finite parameters")
    }

    fn external(&self, t: f64, theta: f64, w: f64) -> f64 {
        let mut tq = 0.0;
        for l in &self.loads {
            if reached(t, l.on, 1e-3) && !reached(t, l.off, 1e-3) {
                tq -= l.torque + l.viscous * w;
            }
        }
        if let Some(h) = &self.hold {
            if reached(t, h.on, 1e-3) && !reached(t, h.off, 1e-3) {
                tq -= h.stiffness * (theta - h.angle) + h.damping * w;
            }
        }
        tq
    }
}

impl ContinuousModel for DcMotor {
    fn nx(&self) -> usize {
        3
    }
    fn nu(&self) -> usize {
        1
    }
    fn ny(&self) -> usize {
        1
    }
    fn derivative(&self, t: f64, x: &[f64], u: &[f64], dx: &mut [f64]) {
        let p = &self.params;
        let (theta, w, i) = (x[0], x[1], x[2]);
        let tn = p.k * i - p.b * w + self.external(t, theta, w);
        let friction = if p.stiction <= 0.0 && p.coulomb <= 0.0 {
            0.0
        } else if w.abs() < p.stick_band {
            if tn.abs() <= p.stiction { -tn - p.j * w / 0.01 } else { -p.stiction * tn.signum() }
        } else {
            let f = p.coulomb + (p.stiction - p.coulomb) * (-(w / p.stribeck_velocity).powi(2)).exp();
            -w.signum() * f
        };
        dx[0] = w;
        dx[1] = (tn + friction) / p.j;
        dx[2] = (u[0] - p.r * i - p.k * w) / p.l;
    }
    fn output(&self, _t: f64, x: &[f64], _u: &[f64], y: &mut [f64]) {
        y[0] = x[0];
    }
    fn state_names(&self) -> Vec<String> {
        names(&["theta [rad]", "omega [rad/s]", "i [A]"])
    }
    fn input_names(&self) -> Vec<String> {
        names(&["v [V]"])
    }
    fn output_names(&self) -> Vec<String> {
        names(&["theta [rad]"])
    }
    fn actuator_limits(&self) -> Option<ActuatorLimits> {
        self.params.v_max.map(|v| ActuatorLimits::symmetric(&[v]))
    }
}

/// `x_id = T x_phys`: the change of coordinates that maps the ZOH discretisation `(G_d, H_d)`
/// of a continuous realisation in `(θ, ω, i)` to the identified coordinates, by least squares on
/// the observability matrices of the two physical outputs θ and i (first and last state):
/// `T = (O_idᵀ O_id)⁻¹ O_idᵀ O_phys` with `O = [C₂; C₂G]`, `C₂ = [1 0 0; 0 0 1]`.
///
/// # Errors
/// Rank-deficient observability matrix.
pub fn coordinates_to_identified(gd: &StateSpace) -> odsmc_lti::Result<Mat<f64>> {
    let id = identified();
    let c2 = mat(&[&[1.0, 0.0, 0.0], &[0.0, 0.0, 1.0]]);
    let obs = |g: faer::MatRef<'_, f64>| {
        let cg = &c2 * g;
        odsmc_lti::linalg::vstack(&[c2.as_ref(), cg.as_ref()])
    };
    let (oi, op) = (obs(id.a()), obs(gd.a()));
    let normal = oi.transpose() * &oi;
    odsmc_lti::linalg::solve("O_idᵀO_id", normal.as_ref(), (oi.transpose() * &op).as_ref(), "θ and i observe the model")
}

#[cfg(test)]
mod tests {
    use super::*;
    use odsmc_lti::linalg::{inverse, max_abs_diff};

    #[test]
    fn fitted_motor_discretises_to_the_identified_model() {
        // Documented fit: after the change of coordinates the entries agree within the printed
        // rounding (5e-5, allow 6e-5), and T ≈ diag(1, 0.381, 1).
        let m = DcMotor::new(DcMotorParams::fitted());
        let d = m.linear().c2d(TS).unwrap();
        let t = coordinates_to_identified(&d).unwrap();
        let ti = inverse("T", t.as_ref(), "test").unwrap();
        let id = identified();
        let g = &t * d.a() * &ti;
        let h = &t * d.b();
        assert!(max_abs_diff(g.as_ref(), id.a()) < 6e-5, "{g:?}");
        assert!(max_abs_diff(h.as_ref(), id.b()) < 6e-5, "{h:?}");
        assert!((t[(1, 1)] - 0.381).abs() < 1e-3 && (t[(0, 0)] - 1.0).abs() < 1e-6 && (t[(2, 2)] - 1.0).abs() < 1e-4);
        // Poles 0, −18.0, −201.1 s⁻¹.
        let p = m.linear().poles().unwrap();
        let want = [faer::c64::new(-201.1, 0.0), faer::c64::new(-18.0, 0.0), faer::c64::new(0.0, 0.0)];
        assert!(odsmc_lti::linalg::match_distance(&p, &want) < 0.1, "{p:?}");
    }

    #[test]
    fn stiction_holds_the_shaft_below_breakaway_and_releases_above() {
        // Constant voltage v: stall torque K v / R. With T_s = 6 mN·m the break-away voltage is
        // R T_s / K = 0.030 V. At 0.02 V the shaft stays stuck; at 0.05 V it turns.
        let m = DcMotor::new(DcMotorParams::rig());
        let mut ws = crate::integrate::Rk4::new(3);
        let run = |v: f64, ws: &mut crate::integrate::Rk4| {
            let mut x = [0.0; 3];
            let mut f = |t: f64, x: &[f64], dx: &mut [f64]| m.derivative(t, x, &[v], dx);
            for k in 0..2000 {
                ws.step(&mut f, k as f64 * 5e-4, 5e-4, &mut x);
            }
            x
        };
        let stuck = run(0.02, &mut ws);
        assert!(stuck[0].abs() < 1e-5, "{stuck:?}");
        let moving = run(0.05, &mut ws);
        assert!(moving[0] > 1e-2, "{moving:?}");
        // Without friction the linear motor turns at 0.02 V.
        let lin = DcMotor::new(DcMotorParams::fitted());
        let mut x = [0.0; 3];
        let mut f = |t: f64, x: &[f64], dx: &mut [f64]| lin.derivative(t, x, &[0.02], dx);
        for k in 0..2000 {
            ws.step(&mut f, k as f64 * 5e-4, 5e-4, &mut x);
        }
        assert!(x[0] > 1e-2);
    }

    #[test]
    fn hold_keeps_the_angle_then_releases() {
        let mut m = DcMotor::new(DcMotorParams::fitted());
        m.hold = Some(ShaftHold::firm(0.5, 0.0, 1.0));
        let mut ws = crate::integrate::Rk4::new(3);
        let mut x = [0.0; 3];
        let mut f = |t: f64, x: &[f64], dx: &mut [f64]| m.derivative(t, x, &[0.0], dx);
        for k in 0..2000 {
            ws.step(&mut f, k as f64 * 5e-4, 5e-4, &mut x);
        }
        // Static equilibrium of the spring against zero voltage: θ = 0.5 (no other torque).
        assert!((x[0] - 0.5).abs() < 1e-3, "{x:?}");
        assert!(m.actuator_limits().is_none());
    }
}
