//! The nonlinear closed loop: the F-16 longitudinal model (the public stand-in for the HIRM),
//! the pitch ODSMC acting on deviations from trim, command shaping, command-channel noise and
//! the throttle, advanced one controller sample at a time.
//!
//! At every sample `k` (`t = kτ`):
//!
//! 1. measure `y(k) = [θ, α, q, V_t, h, δe]` of the aircraft state `x(k)`;
//! 2. the pitch demand `d(k)` (rad, relative to the trim attitude θ_trim) comes from the pilot's
//!    stick or a scripted manoeuvre; the command-channel noise `n(k)` (Remark 7.5.1; drawn at
//!    every sample from the seeded generator, added only while the noise switch is on) gives
//!    `d(k) + n(k)`, which the command filter shapes into the reference `r(k)`;
//! 3. the ODSMC (an [`odsmc_lti::Controller`], state col(x_r, x_c)) computes
//!    `Δδe(k)` from `θ(k) − θ_trim` and `r(k)`; the elevator command is `δe,c = δe_trim + Δδe`
//!    (position- and rate-limited by the actuator inside the model); the throttle is held at its
//!    trim value or set by the PI auto-throttle;
//! 4. `x(k+1)` follows from classical RK4 over `[kτ, (k+1)τ]` with the inputs held (ZOH).
//!
//! The order is the one of [`odsmc_sim::Simulation`] (sample, compute, record, propagate); the
//! tests check that both give the same trajectory.

use odsmc_lti::Controller;
use odsmc_sim::ControlLaw;
use odsmc_sim::LtiLaw;
use odsmc_sim::integrate::Rk4;
use odsmc_sim::models::f16::model::{ALPHA, ALT, ELEVATOR, NX, POWER, Q, THETA, VT};
use odsmc_sim::models::f16::{F16Longitudinal, ThesisCondition, TrimResult};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::Serialize;

use super::FlyError;
use super::limits::{Envelope, EnvelopeMonitor, EnvelopeReport};
use super::spec::{CommandShaping, FlightSpec, PilotSpec, ThrottleSpec};

/// Command shaping: a discrete first-order lag and/or a rate limit (the same recursion as
/// [`odsmc_sim::signal::Prefilter`]): `r_f(k) = r_f(k−1) + sat_{ρτ}(a (r(k) − r_f(k−1)))` with
/// `a = 1 − e^{−τ/T_f}` (`a = 1` without a lag) and `r_f(0) = r(0)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommandFilter {
    gain: f64,
    max_step: f64,
    value: f64,
    started: bool,
}

impl CommandFilter {
    /// The filter of `shaping` at sample time `ts` (s).
    pub fn new(shaping: &CommandShaping, ts: f64) -> Self {
        let tf = shaping.prefilter_time_constant;
        let gain = if tf > 0.0 { 1.0 - (-ts / tf).exp() } else { 1.0 };
        let max_step = shaping.rate_limit_deg_s.map_or(f64::INFINITY, |r| r.to_radians() * ts);
        Self { gain, max_step, value: 0.0, started: false }
    }

    /// The shaped value for the input `r` at the next sample.
    pub fn apply(&mut self, r: f64) -> f64 {
        if !self.started {
            self.started = true;
            self.value = r;
            return r;
        }
        self.value += (self.gain * (r - self.value)).clamp(-self.max_step, self.max_step);
        self.value
    }
}

/// The throttle: held at trim, or the PI auto-throttle of [`ThrottleSpec`] holding V_trim.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThrottleLaw {
    auto: bool,
    kp: f64,
    ki: f64,
    trim: f64,
    v_trim: f64,
    integral: f64,
}

impl ThrottleLaw {
    /// The law of `spec` about the trim throttle `trim` and airspeed `v_trim` (m/s).
    pub fn new(spec: &ThrottleSpec, trim: f64, v_trim: f64) -> Self {
        Self { auto: spec.auto, kp: spec.kp, ki: spec.ki, trim, v_trim, integral: 0.0 }
    }

    /// The throttle for airspeed `v` (m/s); advances the integrator by `ts`. Clamped to [0, 1];
    /// the integrator stops while the output is clamped (conditional integration).
    pub fn compute(&mut self, v: f64, ts: f64) -> f64 {
        if !self.auto {
            return self.trim;
        }
        let e = self.v_trim - v;
        let out = self.trim + self.kp * e + self.ki * self.integral;
        let clamped = out.clamp(0.0, 1.0);
        if clamped == out || (out > 1.0 && e < 0.0) || (out < 0.0 && e > 0.0) {
            self.integral += e * ts;
        }
        clamped
    }
}

/// The pilot's (or a script's) command for one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PilotCommand {
    /// Stick position in [−1, 1] (recorded; 0 for scripted manoeuvres that give the demand).
    pub stick: f64,
    /// Pitch demand relative to the trim attitude (rad).
    pub demand_rad: f64,
    /// The command-channel noise switch.
    pub noise_on: bool,
}

/// Maps a stick position to a pitch demand: `+1 → +max_up`, `−1 → −max_down`, linear in
/// between, clamped to [−1, 1] (non-finite positions count as centred).
pub fn stick_to_demand_rad(pilot: &PilotSpec, stick: f64) -> f64 {
    let s = if stick.is_finite() { stick.clamp(-1.0, 1.0) } else { 0.0 };
    if s >= 0.0 { s * pilot.max_up_deg.to_radians() } else { s * pilot.max_down_deg.to_radians() }
}

/// Everything recorded at one sample (angles in degrees, see the field docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    /// Sample index k.
    pub k: u64,
    /// Time kτ (s).
    pub t: f64,
    /// Pilot stick position [−1, 1].
    pub stick: f64,
    /// Noise switch.
    pub noise_on: bool,
    /// Pitch demand relative to trim (deg).
    pub demand_deg: f64,
    /// Command-channel noise added (deg; 0 while the switch is off).
    pub noise_deg: f64,
    /// Shaped command r(k) the controller sees (deg, relative to trim).
    pub command_deg: f64,
    /// Pitch angle θ (deg).
    pub theta_deg: f64,
    /// θ − θ_trim (deg): the tracked output.
    pub theta_dev_deg: f64,
    /// Angle of attack α (deg).
    pub alpha_deg: f64,
    /// Pitch rate q (deg/s).
    pub q_deg_s: f64,
    /// True airspeed (m/s).
    pub vt_m_s: f64,
    /// Altitude (m).
    pub h_m: f64,
    /// Engine power (%).
    pub power_pct: f64,
    /// Elevator (symmetrical tailplane) position δe (deg).
    pub elevator_deg: f64,
    /// δe − δe_trim (deg).
    pub elevator_dev_deg: f64,
    /// Elevator command δe,c = δe_trim + Δδe (deg; before the actuator's limits).
    pub elevator_cmd_deg: f64,
    /// Throttle (0–1).
    pub throttle: f64,
    /// Controller state col(x_r, x_c) at this sample (up to 3 entries; NaN if absent).
    pub xc: [f64; 3],
    /// α inside D1.
    pub d1_ok: bool,
    /// Tailplane inside D2.
    pub d2_ok: bool,
}

/// The aircraft, its trim and the controller: everything a flight needs, built once.
#[derive(Debug, Clone)]
pub struct FlightSetup {
    /// The spec.
    pub spec: FlightSpec,
    /// The flown condition.
    pub condition: ThesisCondition,
    /// The aircraft model.
    pub model: F16Longitudinal,
    /// The trim of the flown condition (initial state and deviation origin).
    pub trim: TrimResult,
    /// The pitch controller (single input δe deviation, output θ deviation, one reference).
    pub controller: Controller,
    /// The flight-envelope limits monitored.
    pub envelope: Envelope,
}

impl FlightSetup {
    /// Trims the spec's aircraft condition and checks the controller's shape and sample time.
    ///
    /// # Errors
    /// [`FlyError::F16`] if the trim fails; [`FlyError::Controller`] if the controller does not
    /// read one output and one reference and drive one input at the spec's sample time.
    pub fn new(spec: FlightSpec, controller: Controller) -> Result<Self, FlyError> {
        let condition = spec.aircraft_condition();
        let trim = condition.trim()?;
        let model = F16Longitudinal::new(trim.condition.xcg)?;
        if controller.ny() != 1 || controller.nu() != 1 || controller.nr() != 1 {
            return Err(FlyError::Controller(format!(
                "the pitch controller must read θ (1 output) and one reference and drive δe (1 input); got {} \
                 outputs, {} references, {} inputs",
                controller.ny(),
                controller.nr(),
                controller.nu()
            )));
        }
        if (controller.ts - spec.design.sample_time).abs() > 1e-12 * spec.design.sample_time {
            return Err(FlyError::Controller(format!(
                "the controller's sample time {} s differs from design.sample_time = {} s",
                controller.ts, spec.design.sample_time
            )));
        }
        Ok(Self { spec, condition, model, trim, controller, envelope: Envelope::default() })
    }

    /// Sample time τ (s).
    pub fn ts(&self) -> f64 {
        self.controller.ts
    }

    /// A fresh simulation at the trim.
    pub fn start(&self) -> FlightSim {
        FlightSim::new(self)
    }
}

/// A running closed loop (see the module documentation). Allocation-free per step.
#[derive(Debug, Clone)]
pub struct FlightSim {
    model: F16Longitudinal,
    theta_trim: f64,
    elevator_trim: f64,
    law: LtiLaw,
    ts: f64,
    substeps: usize,
    x: [f64; NX],
    k: u64,
    filter: CommandFilter,
    noise: ChaCha8Rng,
    noise_std_rad: f64,
    throttle: ThrottleLaw,
    rk: Rk4,
    monitor: EnvelopeMonitor,
    exit: Option<String>,
}

impl FlightSim {
    /// Starts at the trimmed state with zero controller state.
    pub fn new(setup: &FlightSetup) -> Self {
        let ts = setup.ts();
        let spec = &setup.spec;
        Self {
            model: setup.model,
            theta_trim: setup.trim.state[THETA],
            elevator_trim: setup.trim.input[0],
            law: LtiLaw::new(setup.controller.clone()),
            ts,
            substeps: spec.simulation.substeps.max(1),
            x: setup.trim.state,
            k: 0,
            filter: CommandFilter::new(&spec.reference, ts),
            noise: ChaCha8Rng::seed_from_u64(spec.pilot.seed),
            noise_std_rad: spec.pilot.noise_deg.to_radians(),
            throttle: ThrottleLaw::new(&spec.throttle, setup.trim.input[1], setup.trim.state[VT]),
            rk: Rk4::new(NX),
            monitor: EnvelopeMonitor::new(setup.envelope, ts),
            exit: None,
        }
    }

    /// The aircraft state `[V_t, α, θ, q, h, P, δe]` (SI units) at the next sample.
    pub fn state(&self) -> &[f64; NX] {
        &self.x
    }

    /// Index of the next sample.
    pub fn next_index(&self) -> u64 {
        self.k
    }

    /// Why the aircraft left the model's range of validity, if it did (the run should stop).
    pub fn exit_reason(&self) -> Option<&str> {
        self.exit.as_deref()
    }

    /// The D1/D2 record so far.
    pub fn envelope(&self) -> EnvelopeReport {
        self.monitor.report()
    }

    /// One controller sample: measures, computes the control, records and propagates the
    /// aircraft to the next sample.
    pub fn step(&mut self, cmd: PilotCommand) -> Sample {
        let t = self.k as f64 * self.ts;
        let x = self.x;
        // The noise generator advances at every sample, so that switching noise on or off does
        // not shift the sequence (replays stay aligned).
        let n: f64 = StandardNormal.sample(&mut self.noise);
        let noise = if cmd.noise_on { n * self.noise_std_rad } else { 0.0 };
        let r = self.filter.apply(cmd.demand_rad + noise);
        let y = [x[THETA] - self.theta_trim];
        let mut xc = [f64::NAN; 3];
        for (o, v) in xc.iter_mut().zip(self.law.state()) {
            *o = *v;
        }
        let mut du = [0.0];
        self.law.compute(t, &y, &[r], &[], &mut du);
        let elevator_cmd = self.elevator_trim + du[0];
        let throttle = self.throttle.compute(x[VT], self.ts);
        let (d1_ok, d2_ok) = self.monitor.update(t, x[ALPHA].to_degrees(), x[ELEVATOR].to_degrees());
        let sample = Sample {
            k: self.k,
            t,
            stick: cmd.stick,
            noise_on: cmd.noise_on,
            demand_deg: cmd.demand_rad.to_degrees(),
            noise_deg: noise.to_degrees(),
            command_deg: r.to_degrees(),
            theta_deg: x[THETA].to_degrees(),
            theta_dev_deg: y[0].to_degrees(),
            alpha_deg: x[ALPHA].to_degrees(),
            q_deg_s: x[Q].to_degrees(),
            vt_m_s: x[VT],
            h_m: x[ALT],
            power_pct: x[POWER],
            elevator_deg: x[ELEVATOR].to_degrees(),
            elevator_dev_deg: (x[ELEVATOR] - self.elevator_trim).to_degrees(),
            elevator_cmd_deg: elevator_cmd.to_degrees(),
            throttle,
            xc,
            d1_ok,
            d2_ok,
        };
        if self.exit.is_none() {
            let u = [elevator_cmd, throttle];
            let h = self.ts / self.substeps as f64;
            let model = &self.model;
            let mut f = |_t: f64, xs: &[f64], dx: &mut [f64]| {
                use odsmc_sim::ContinuousModel;
                model.derivative(0.0, xs, &u, dx)
            };
            for i in 0..self.substeps {
                self.rk.step(&mut f, t + i as f64 * h, h, &mut self.x);
            }
            self.exit = validity(&self.x);
        }
        self.k += 1;
        sample
    }
}

/// `Some(reason)` when the state leaves the range where the F-16 data mean anything.
fn validity(x: &[f64; NX]) -> Option<String> {
    if x.iter().any(|v| !v.is_finite()) {
        return Some("the aircraft state is no longer finite".into());
    }
    let alpha = x[ALPHA].to_degrees();
    if !(-20.0..=90.0).contains(&alpha) {
        return Some(format!("α = {alpha:.1}° left the aerodynamic data (−10°…45°) far behind"));
    }
    if x[VT] < 30.0 {
        return Some(format!("the airspeed fell to {:.1} m/s", x[VT]));
    }
    if x[ALT] < 0.0 {
        return Some("the aircraft reached the ground (h < 0)".into());
    }
    if x[ALT] > 15_240.0 {
        return Some("the aircraft climbed above 50 000 ft, the top of the engine tables".into());
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filter_matches_the_recursion() {
        let shaping = CommandShaping { prefilter_time_constant: 0.5, rate_limit_deg_s: Some(2.0) };
        let mut f = CommandFilter::new(&shaping, 0.1);
        assert_eq!(f.apply(0.0), 0.0);
        let a = 1.0 - (-0.2f64).exp();
        let step = 2f64.to_radians() * 0.1;
        // Input 1 rad: the lag asks for a·1 ≈ 0.18, the rate limit allows 0.0035 per sample.
        assert!((f.apply(1.0) - step).abs() < 1e-15);
        // A small input is inside the rate limit: plain lag.
        let mut g = CommandFilter::new(&CommandShaping { rate_limit_deg_s: None, ..shaping }, 0.1);
        g.apply(0.0);
        assert!((g.apply(0.01) - a * 0.01).abs() < 1e-15);
        let mut raw = CommandFilter::new(&CommandShaping::raw(), 0.1);
        raw.apply(0.0);
        assert_eq!(raw.apply(0.3), 0.3);
    }

    #[test]
    fn stick_mapping_is_asymmetric_and_clamped() {
        let p = PilotSpec::default();
        assert!((stick_to_demand_rad(&p, 1.0) - 30f64.to_radians()).abs() < 1e-15);
        assert!((stick_to_demand_rad(&p, -0.5) + 5f64.to_radians()).abs() < 1e-15);
        assert_eq!(stick_to_demand_rad(&p, 7.0), stick_to_demand_rad(&p, 1.0));
        assert_eq!(stick_to_demand_rad(&p, f64::NAN), 0.0);
    }

    #[test]
    fn auto_throttle_pushes_against_a_speed_loss_and_holds_at_the_stop() {
        let spec = ThrottleSpec { auto: true, kp: 0.1, ki: 0.5 };
        let mut t = ThrottleLaw::new(&spec, 0.3, 100.0);
        assert_eq!(t.compute(100.0, 0.1), 0.3);
        // 2 m/s slow: 0.3 + 0.1·2 = 0.5, then the integral adds 0.5·2·0.1 = 0.1 per sample.
        assert!((t.compute(98.0, 0.1) - 0.5).abs() < 1e-15);
        assert!((t.compute(98.0, 0.1) - 0.6).abs() < 1e-15);
        // Far too slow: clamped at 1 and the integrator stops winding up.
        for _ in 0..100 {
            assert!(t.compute(50.0, 0.1) <= 1.0);
        }
        let wound = t.integral;
        t.compute(50.0, 0.1);
        assert_eq!(t.integral, wound);
        let held = ThrottleLaw::new(&ThrottleSpec::default(), 0.3, 100.0).compute(50.0, 0.1);
        assert_eq!(held, 0.3);
    }
}
