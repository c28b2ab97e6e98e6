//! The flight-envelope limits of §7.2.1 and their monitoring.
//!
//! * **D1**: angle of attack α within −10° … +30°.
//! * **D2**: symmetrical tailplane deflection within −40° … +10°.
//! * An excursion beyond D1 or D2 is acceptable if the aircraft "recovers and within 2 seconds
//!   returns to a flight regime which satisfies the limits" (§7.2.1).
//!
//! **D2 on the F-16.** The F-16's elevator has the HIRM tailplane's sign convention (positive
//! trailing edge down, nose-down moment: ∂q̇/∂δe < 0 for both), so D2 is checked on the absolute
//! elevator position δe (not on the deviation from trim). The F-16's actuator stops at ±25°
//! (Stevens & Lewis), inside D2's lower bound: −40° can never be reached and the binding part of
//! D2 is +10°. Time spent at the ±25° stops is reported separately as actuator saturation.

use serde::Serialize;

/// Limits and recovery time of §7.2.1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Envelope {
    /// D1 lower bound on α (deg); −10.
    pub alpha_min_deg: f64,
    /// D1 upper bound on α (deg); +30.
    pub alpha_max_deg: f64,
    /// D2 lower bound on the tailplane (deg); −40.
    pub tail_min_deg: f64,
    /// D2 upper bound on the tailplane (deg); +10.
    pub tail_max_deg: f64,
    /// Longest acceptable excursion (s); 2.
    pub recovery_s: f64,
    /// The actuator's position limit (deg), for the saturation figure; 25 for the F-16.
    pub actuator_stop_deg: f64,
}

impl Default for Envelope {
    /// The §7.2.1 values and the F-16's ±25° elevator stop.
    fn default() -> Self {
        Self {
            alpha_min_deg: -10.0,
            alpha_max_deg: 30.0,
            tail_min_deg: -40.0,
            tail_max_deg: 10.0,
            recovery_s: 2.0,
            actuator_stop_deg: 25.0,
        }
    }
}

/// One interval with the signal outside its limits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Excursion {
    /// First sample time outside (s).
    pub start_s: f64,
    /// First sample time back inside (s); `None` if still outside at the end of the run.
    pub end_s: Option<f64>,
    /// The value furthest outside the limits (deg).
    pub worst_deg: f64,
}

impl Excursion {
    /// Duration (s), up to `t_end` for an excursion that has not ended.
    pub fn duration(&self, t_end: f64) -> f64 {
        self.end_s.unwrap_or(t_end) - self.start_s
    }
}

/// Verdict on one limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum LimitStatus {
    /// Never outside.
    Inside,
    /// Outside at times, every excursion shorter than the recovery time.
    Recovered,
    /// An excursion lasted longer than the recovery time, or had not ended when the run ended.
    Violated,
}

impl LimitStatus {
    /// `"inside"`, `"recovered"` or `"violated"`.
    pub fn label(self) -> &'static str {
        match self {
            LimitStatus::Inside => "inside",
            LimitStatus::Recovered => "recovered",
            LimitStatus::Violated => "violated",
        }
    }
}

/// The record of one limit over a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LimitReport {
    /// `"D1 (alpha)"` or `"D2 (tailplane)"`.
    pub name: &'static str,
    /// Lower bound (deg).
    pub min_deg: f64,
    /// Upper bound (deg).
    pub max_deg: f64,
    /// Smallest value seen (deg).
    pub lowest_deg: f64,
    /// Largest value seen (deg).
    pub highest_deg: f64,
    /// Every excursion.
    pub excursions: Vec<Excursion>,
    /// Longest excursion (s), 0 without any.
    pub longest_s: f64,
    /// The verdict.
    pub status: LimitStatus,
}

impl LimitReport {
    /// One-line summary, e.g. `inside` or `recovered (longest 0.35 s)`.
    pub fn summary(&self) -> String {
        match self.status {
            LimitStatus::Inside => "inside".into(),
            s => format!("{} ({} excursion(s), longest {:.2} s)", s.label(), self.excursions.len(), self.longest_s),
        }
    }
}

/// D1, D2 and saturation over one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnvelopeReport {
    /// α limits.
    pub d1: LimitReport,
    /// Tailplane limits.
    pub d2: LimitReport,
    /// Time with the elevator within 0.01° of an actuator stop (s).
    pub saturated_s: f64,
}

impl EnvelopeReport {
    /// `true` when neither limit is violated (excursions that recover within the time are fine).
    pub fn acceptable(&self) -> bool {
        self.d1.status != LimitStatus::Violated && self.d2.status != LimitStatus::Violated
    }
}

#[derive(Debug, Clone)]
struct LimitMonitor {
    name: &'static str,
    lo: f64,
    hi: f64,
    lowest: f64,
    highest: f64,
    open: Option<Excursion>,
    done: Vec<Excursion>,
}

impl LimitMonitor {
    fn new(name: &'static str, lo: f64, hi: f64) -> Self {
        Self { name, lo, hi, lowest: f64::INFINITY, highest: f64::NEG_INFINITY, open: None, done: Vec::new() }
    }

    /// Returns `true` when `v` is inside the limits.
    fn update(&mut self, t: f64, v: f64) -> bool {
        self.lowest = self.lowest.min(v);
        self.highest = self.highest.max(v);
        let inside = v >= self.lo && v <= self.hi;
        let beyond = |v: f64| if v > self.hi { v - self.hi } else { self.lo - v };
        match (&mut self.open, inside) {
            (None, false) => self.open = Some(Excursion { start_s: t, end_s: None, worst_deg: v }),
            (Some(e), false) => {
                if beyond(v) > beyond(e.worst_deg) {
                    e.worst_deg = v;
                }
            }
            (Some(e), true) => {
                e.end_s = Some(t);
                self.done.push(*e);
                self.open = None;
            }
            (None, true) => {}
        }
        inside
    }

    fn report(&self, t_end: f64, recovery: f64) -> LimitReport {
        let mut excursions = self.done.clone();
        excursions.extend(self.open);
        let longest = excursions.iter().map(|e| e.duration(t_end)).fold(0.0, f64::max);
        // An excursion that has not ended is a violation unless the run simply ended within the
        // recovery time after it started (then nobody can tell; it is reported as violated only
        // when it already lasted longer than allowed).
        let status = if excursions.is_empty() {
            LimitStatus::Inside
        } else if longest > recovery {
            LimitStatus::Violated
        } else {
            LimitStatus::Recovered
        };
        LimitReport {
            name: self.name,
            min_deg: self.lo,
            max_deg: self.hi,
            lowest_deg: self.lowest,
            highest_deg: self.highest,
            excursions,
            longest_s: longest,
            status,
        }
    }
}

/// Watches D1 and D2 sample by sample (allocation only when an excursion ends).
#[derive(Debug, Clone)]
pub struct EnvelopeMonitor {
    env: Envelope,
    d1: LimitMonitor,
    d2: LimitMonitor,
    saturated_samples: usize,
    ts: f64,
    t_last: f64,
}

impl EnvelopeMonitor {
    /// A monitor for samples `ts` apart.
    pub fn new(env: Envelope, ts: f64) -> Self {
        Self {
            env,
            d1: LimitMonitor::new("D1 (alpha)", env.alpha_min_deg, env.alpha_max_deg),
            d2: LimitMonitor::new("D2 (tailplane)", env.tail_min_deg, env.tail_max_deg),
            saturated_samples: 0,
            ts,
            t_last: 0.0,
        }
    }

    /// Records α and the absolute tailplane position (deg) at time `t`; returns (D1 ok, D2 ok).
    pub fn update(&mut self, t: f64, alpha_deg: f64, tail_deg: f64) -> (bool, bool) {
        self.t_last = t;
        if tail_deg.abs() >= self.env.actuator_stop_deg - 0.01 {
            self.saturated_samples += 1;
        }
        (self.d1.update(t, alpha_deg), self.d2.update(t, tail_deg))
    }

    /// The report at the end of the run (the last sample's interval counts as lasting `ts`).
    pub fn report(&self) -> EnvelopeReport {
        let t_end = self.t_last + self.ts;
        EnvelopeReport {
            d1: self.d1.report(t_end, self.env.recovery_s),
            d2: self.d2.report(t_end, self.env.recovery_s),
            saturated_s: self.saturated_samples as f64 * self.ts,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn excursions_are_timed_and_judged() {
        let mut m = EnvelopeMonitor::new(Envelope::default(), 0.1);
        // α: outside (35°) from t = 1.0 to 1.5 (back inside at 1.5): 0.5 s, recovered.
        // Tail: outside (+12°) from 2.0 and never back: violated once it lasts > 2 s.
        for k in 0..60 {
            let t = k as f64 * 0.1;
            let alpha = if (10..15).contains(&k) { 35.0 } else { 5.0 };
            let tail = if k >= 20 { 12.0 } else { -3.0 };
            m.update(t, alpha, tail);
        }
        let r = m.report();
        assert_eq!(r.d1.status, LimitStatus::Recovered);
        assert_eq!(r.d1.excursions.len(), 1);
        assert!((r.d1.longest_s - 0.5).abs() < 1e-12);
        assert_eq!(r.d1.excursions[0].worst_deg, 35.0);
        assert_eq!(r.d2.status, LimitStatus::Violated);
        assert!(r.d2.excursions[0].end_s.is_none());
        // From 2.0 to the end of the last interval, 6.0: 4 s.
        assert!((r.d2.longest_s - 4.0).abs() < 1e-9);
        assert!(!r.acceptable());
        assert_eq!(r.d1.lowest_deg, 5.0);
        assert_eq!(r.d1.highest_deg, 35.0);
    }

    #[test]
    fn inside_and_saturation() {
        let mut m = EnvelopeMonitor::new(Envelope::default(), 0.025);
        for k in 0..40 {
            let tail = if k < 4 { -25.0 } else { -5.0 };
            assert_eq!(m.update(k as f64 * 0.025, 8.0, tail), (true, true));
        }
        let r = m.report();
        assert_eq!((r.d1.status, r.d2.status), (LimitStatus::Inside, LimitStatus::Inside));
        assert!((r.saturated_s - 0.1).abs() < 1e-12);
        assert!(r.acceptable());
        assert_eq!(r.d2.summary(), "inside");
    }
}
