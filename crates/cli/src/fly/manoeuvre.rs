//! The nonlinear-model manoeuvres of Table 7.4.2 (N1–N4), flown on the F-16 (the public
//! stand-in for the HIRM), and their metrics.
//!
//! | name | condition | pitch demand (relative to the trim attitude) |
//! |---|---|---|
//! | N1 / N2 | M0.3 / M0.8 | +8° at t = 1 s, then **to −5°** at t = 7 s (a −13° step), 14 s |
//! | N1b / N2b | M0.3 / M0.8 | +8° at t = 1 s, then **back by 5° to +3°** at t = 7 s, 14 s |
//! | N3 / N4 | M0.3 / M0.8 | ramp +1.5°/s from t = 1 s, cut off at 3° (reached at t = 3 s), 10 s |
//!
//! Table 7.4.2's "−5° at t = 7 s" reads as the value −5° (N1/N2, the primary reading, parallel to
//! "+8°"); the thesis's N1 tailplane deflections (−9.28° / +6.60° relative to trim, §7.4.1) fit a
//! 5° step down better, so that reading is flown too (N1b/N2b). The ramp's start time is not
//! given in the thesis; it starts at 1 s like the steps.
//!
//! **Metrics** per step segment (from the step time to the next step or the end), on θ − θ_trim
//! against the segment's target (definitions of [`odsmc_sim::metrics`]): overshoot (% of the
//! step and in degrees), 10–90 % rise time, 2 % settling time, error at the segment's end. Per
//! manoeuvre: max |δe − δe_trim|, the range of α, and D1/D2 with the 2 s recovery rule.

use odsmc_sim::metrics::step_metrics;
use odsmc_sim::models::f16::ThesisCondition;
use odsmc_sim::signal::{Ramp, Reference};
use serde::Serialize;

use super::closed_loop::{FlightSetup, PilotCommand, Sample};
use super::limits::EnvelopeReport;

/// The shape of a manoeuvre's pitch demand.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Demand {
    /// Steps: `first_deg` at `first_at_s`, then the value `second_deg` at `second_at_s`.
    Steps {
        /// First demand (deg).
        first_deg: f64,
        /// Its time (s).
        first_at_s: f64,
        /// Second demand value (deg, not an increment).
        second_deg: f64,
        /// Its time (s).
        second_at_s: f64,
    },
    /// A ramp of `slope_deg_s` from `start_s`, held at `cutoff_deg`.
    Ramp {
        /// Start (s).
        start_s: f64,
        /// Slope (deg/s).
        slope_deg_s: f64,
        /// Final value (deg).
        cutoff_deg: f64,
    },
}

/// One manoeuvre.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Manoeuvre {
    /// Name (N1 …).
    pub name: String,
    /// Flight condition.
    pub condition: ThesisCondition,
    /// The demand.
    pub demand: Demand,
    /// Duration (s).
    pub duration_s: f64,
    /// One-line description.
    pub description: String,
}

impl Manoeuvre {
    /// The demand as an [`odsmc_sim::signal::Reference`] (rad, one channel).
    pub fn reference(&self) -> Reference {
        match self.demand {
            Demand::Steps { first_deg, first_at_s, second_deg, second_at_s } => Reference::steps(
                1,
                vec![(first_at_s, vec![first_deg.to_radians()]), (second_at_s, vec![second_deg.to_radians()])],
            ),
            Demand::Ramp { start_s, slope_deg_s, cutoff_deg } => Reference {
                width: 1,
                ramps: vec![Ramp {
                    start: start_s,
                    slope: vec![slope_deg_s.to_radians()],
                    cutoff: Some(vec![cutoff_deg.to_radians()]),
                    until: None,
                }],
                ..Default::default()
            },
        }
    }

    /// `(start, end, target_deg)` of each segment whose metrics are reported.
    pub fn segments(&self) -> Vec<(f64, f64, f64)> {
        match self.demand {
            Demand::Steps { first_deg, first_at_s, second_deg, second_at_s } => {
                vec![(first_at_s, second_at_s, first_deg), (second_at_s, self.duration_s, second_deg)]
            }
            Demand::Ramp { start_s, cutoff_deg, .. } => vec![(start_s, self.duration_s, cutoff_deg)],
        }
    }
}

/// The manoeuvres of Table 7.4.2 and the "back by 5°" variant, at both conditions, in the
/// order N1, N2, N1b, N2b, N3, N4.
pub fn table_7_4_2() -> Vec<Manoeuvre> {
    let mut v = Vec::new();
    let steps = |second: f64| Demand::Steps { first_deg: 8.0, first_at_s: 1.0, second_deg: second, second_at_s: 7.0 };
    for (names, second, what) in [
        (["N1", "N2"], -5.0, "+8° at 1 s, to −5° at 7 s"),
        (["N1b", "N2b"], 3.0, "+8° at 1 s, back by 5° to +3° at 7 s"),
    ] {
        for (name, c) in names.iter().zip(ThesisCondition::ALL) {
            v.push(Manoeuvre {
                name: (*name).into(),
                condition: c,
                demand: steps(second),
                duration_s: 14.0,
                description: what.into(),
            });
        }
    }
    for (name, c) in ["N3", "N4"].iter().zip(ThesisCondition::ALL) {
        v.push(Manoeuvre {
            name: (*name).into(),
            condition: c,
            demand: Demand::Ramp { start_s: 1.0, slope_deg_s: 1.5, cutoff_deg: 3.0 },
            duration_s: 10.0,
            description: "ramp +1.5°/s from 1 s, cut off at 3°".into(),
        });
    }
    v
}

/// Metrics of one step segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SegmentMetrics {
    /// Segment start (s).
    pub from_s: f64,
    /// Target (deg, relative to trim).
    pub target_deg: f64,
    /// Overshoot (% of the step).
    pub overshoot_pct: f64,
    /// Overshoot (deg).
    pub overshoot_deg: f64,
    /// 10–90 % rise time (s).
    pub rise_s: Option<f64>,
    /// 2 % settling time (s).
    pub settling_s: Option<f64>,
    /// Target − θ at the segment's end (deg).
    pub final_error_deg: f64,
}

/// A flown manoeuvre.
#[derive(Debug, Clone, Serialize)]
pub struct ManoeuvreResult {
    /// The manoeuvre.
    pub manoeuvre: Manoeuvre,
    /// `"raw"` or a description of the command shaping.
    pub shaping: String,
    /// Metrics per segment.
    pub segments: Vec<SegmentMetrics>,
    /// max |δe − δe_trim| (deg).
    pub max_elevator_dev_deg: f64,
    /// min and max of δe − δe_trim (deg).
    pub elevator_dev_range_deg: (f64, f64),
    /// min and max of α (deg).
    pub alpha_range_deg: (f64, f64),
    /// Peak-to-peak of δe over the last 3 s of the run (deg): residual tailplane activity, large
    /// for a loop that ends in a limit cycle.
    pub residual_elevator_p2p_deg: f64,
    /// D1/D2.
    pub envelope: EnvelopeReport,
    /// The samples.
    #[serde(skip)]
    pub samples: Vec<Sample>,
    /// Why the run stopped early, if it did.
    pub exit: Option<String>,
}

/// A short description of the command shaping of `setup`.
pub fn shaping_label(setup: &FlightSetup) -> String {
    let r = &setup.spec.reference;
    match (r.prefilter_time_constant > 0.0, r.rate_limit_deg_s) {
        (false, None) => "raw".into(),
        (true, None) => format!("lag T_f = {} s", r.prefilter_time_constant),
        (false, Some(l)) => format!("rate ≤ {l}°/s"),
        (true, Some(l)) => format!("lag T_f = {} s, rate ≤ {l}°/s", r.prefilter_time_constant),
    }
}

/// Flies `m` with the controller and command shaping of `setup` (whose condition must be
/// `m.condition`; the caller builds one setup per condition).
pub fn fly_manoeuvre(setup: &FlightSetup, m: &Manoeuvre) -> ManoeuvreResult {
    let ts = setup.ts();
    let reference = m.reference();
    let n = (m.duration_s / ts * (1.0 + 1e-12)).floor() as u64;
    let mut sim = setup.start();
    let mut samples = Vec::with_capacity(n as usize + 1);
    let mut r = [0.0];
    for k in 0..=n {
        reference.raw(k as f64 * ts, ts, &mut r);
        samples.push(sim.step(PilotCommand { stick: 0.0, demand_rad: r[0], noise_on: false }));
        if sim.exit_reason().is_some() {
            break;
        }
    }
    let t: Vec<f64> = samples.iter().map(|s| s.t).collect();
    let y: Vec<f64> = samples.iter().map(|s| s.theta_dev_deg).collect();
    let mut segments = Vec::new();
    for (a, b, target) in m.segments() {
        let k0 = ((a / ts) - 1e-9).ceil().max(0.0) as usize;
        let k1 = (((b / ts) + 1e-9).floor() as usize + 1).min(samples.len());
        if k1 <= k0 + 1 {
            continue;
        }
        if let Ok(sm) = step_metrics(&t[k0..k1], &y[k0..k1], target, 0.05) {
            let over_deg = sm.overshoot_percent / 100.0 * (target - sm.initial).abs();
            segments.push(SegmentMetrics {
                from_s: a,
                target_deg: target,
                overshoot_pct: sm.overshoot_percent,
                overshoot_deg: over_deg,
                rise_s: sm.rise_time,
                settling_s: sm.settling_time_2pct,
                final_error_deg: sm.steady_state_error,
            });
        }
    }
    let fold = |f: &dyn Fn(&Sample) -> f64| {
        samples.iter().map(f).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)))
    };
    let de = fold(&|s: &Sample| s.elevator_dev_deg);
    let t_last = samples.last().map_or(0.0, |s| s.t);
    let (lo, hi) = samples
        .iter()
        .filter(|s| s.t >= t_last - 3.0)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| (lo.min(s.elevator_deg), hi.max(s.elevator_deg)));
    ManoeuvreResult {
        manoeuvre: m.clone(),
        shaping: shaping_label(setup),
        segments,
        max_elevator_dev_deg: de.0.abs().max(de.1.abs()),
        elevator_dev_range_deg: de,
        alpha_range_deg: fold(&|s: &Sample| s.alpha_deg),
        residual_elevator_p2p_deg: hi - lo,
        envelope: sim.envelope(),
        exit: sim.exit_reason().map(String::from),
        samples,
    }
}
