//! The textbook's F-16 engine: throttle gearing (`tgear`), first-order power lag with a
//! variable time constant (`pdot`, `rtau`) and the thrust tables (`thrust`), Stevens & Lewis
//! §2.4 / Appendix A.
//!
//! The power level P (percent, 0–100) is the engine state: 0–50 % spans idle to military
//! (full dry) thrust, 50–100 % military to maximum afterburner. The throttle δth ∈ [0, 1] sets
//! the commanded power `P_c = tgear(δth)`; the lag drives P towards it, with the afterburner
//! light-up/cut-off modelled by intermediate targets of 60 % and 40 %.

use super::data::{ALT_FT, MACH, THRUST_IDLE, THRUST_MAX, THRUST_MIL};
use super::lookup::lookup2;

/// Throttle setting of the gearing's kink (military power is reached at δth = 0.77).
const TGEAR_KINK: f64 = 0.77;

/// Commanded power level (percent) for throttle `throttle` ∈ [0, 1]: `tgear`,
/// `P_c = 64.94 δth` for δth ≤ 0.77, `P_c = 217.38 δth − 117.38` above.
pub fn tgear(throttle: f64) -> f64 {
    if throttle <= TGEAR_KINK { 64.94 * throttle } else { 217.38 * throttle - 117.38 }
}

/// The throttle setting whose commanded power is `power` (percent): the inverse of [`tgear`]
/// (the printed coefficients leave a 0.001 % step at the kink; powers in it map to 0.77).
pub fn tgear_inverse(power: f64) -> f64 {
    if power <= 64.94 * TGEAR_KINK { power / 64.94 } else { ((power + 117.38) / 217.38).max(TGEAR_KINK) }
}

/// Reciprocal time constant (1/s) of the engine lag for a power change `dp` (percent): `rtau`,
/// 1 for dp ≤ 25, 0.1 for dp ≥ 50, linear `1.9 − 0.036 dp` in between.
pub fn rtau(dp: f64) -> f64 {
    if dp <= 25.0 {
        1.0
    } else if dp >= 50.0 {
        0.1
    } else {
        1.9 - 0.036 * dp
    }
}

/// Rate of change of the power level (percent/s) at power `power` with commanded power
/// `commanded`: the textbook's `pdot`.
///
/// In the same regime (both below or both at/above 50 %) P follows P_c with rate `rtau(P_c − P)`
/// (dry) or 5 1/s (afterburner). Crossing into afterburner the target is 60 % until P reaches
/// 50 %; crossing out of it the target is 40 % with rate 5 1/s.
pub fn power_rate(power: f64, commanded: f64) -> f64 {
    let (target, rate) = if commanded >= 50.0 {
        if power >= 50.0 { (commanded, 5.0) } else { (60.0, rtau(60.0 - power)) }
    } else if power >= 50.0 {
        (40.0, 5.0)
    } else {
        (commanded, rtau(commanded - power))
    };
    rate * (target - power)
}

/// Idle, military and maximum thrust (lbf) at altitude `alt_ft` (ft) and Mach `mach`
/// (bilinear in the tables, extrapolated outside 0–50 000 ft, 0–1).
pub fn thrust_levels_lbf(alt_ft: f64, mach: f64) -> (f64, f64, f64) {
    (
        lookup2(MACH, ALT_FT, &THRUST_IDLE, mach, alt_ft),
        lookup2(MACH, ALT_FT, &THRUST_MIL, mach, alt_ft),
        lookup2(MACH, ALT_FT, &THRUST_MAX, mach, alt_ft),
    )
}

/// Engine thrust (lbf) at power level `power` (percent), altitude `alt_ft` (ft) and Mach
/// `mach`: the textbook's `thrust`, linear between idle (0 %) and military (50 %) and between
/// military and maximum (100 %).
pub fn thrust_lbf(power: f64, alt_ft: f64, mach: f64) -> f64 {
    let (idle, mil, max) = thrust_levels_lbf(alt_ft, mach);
    if power < 50.0 { idle + (mil - idle) * power * 0.02 } else { mil + (max - mil) * (power - 50.0) * 0.02 }
}

/// The power level (percent, 0–100) that gives thrust `thrust` (lbf) at `alt_ft`, `mach`, or
/// `None` if the thrust is below idle or above maximum (or the tables are not monotone there).
pub fn power_for_thrust(thrust: f64, alt_ft: f64, mach: f64) -> Option<f64> {
    let (idle, mil, max) = thrust_levels_lbf(alt_ft, mach);
    if !(idle < mil && mil < max && thrust.is_finite()) {
        return None;
    }
    if (idle..=mil).contains(&thrust) {
        Some(50.0 * (thrust - idle) / (mil - idle))
    } else if thrust > mil && thrust <= max {
        Some(50.0 + 50.0 * (thrust - mil) / (max - mil))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tgear_and_its_inverse() {
        assert_eq!(tgear(0.0), 0.0);
        assert!((tgear(0.5) - 32.47).abs() < 1e-12);
        assert!((tgear(1.0) - 100.0).abs() < 1e-12);
        for th in [0.0, 0.1385, 0.5, 0.77, 0.8, 0.95, 1.0] {
            assert!((tgear_inverse(tgear(th)) - th).abs() < 1e-14, "{th}");
        }
    }

    #[test]
    fn rtau_pieces_are_continuous() {
        assert_eq!(rtau(0.0), 1.0);
        assert!((rtau(25.0) - (1.9 - 0.036 * 25.0)).abs() < 1e-12);
        assert!((rtau(50.0) - (1.9 - 0.036 * 50.0)).abs() < 1e-12);
        assert_eq!(rtau(80.0), 0.1);
    }

    #[test]
    fn power_lag_regimes() {
        // Dry, small step: first-order lag with time constant 1 s.
        assert!((power_rate(10.0, 20.0) - 10.0).abs() < 1e-12);
        // Dry, 40 % step: rtau(40) = 0.46.
        assert!((power_rate(0.0, 40.0) - 0.46 * 40.0).abs() < 1e-12);
        // Into afterburner from 20 %: target 60 %, rtau(40) = 0.46.
        assert!((power_rate(20.0, 90.0) - 0.46 * 40.0).abs() < 1e-12);
        // In afterburner: rate 5 towards the command.
        assert!((power_rate(60.0, 80.0) - 100.0).abs() < 1e-12);
        // Out of afterburner: target 40 % at rate 5.
        assert!((power_rate(70.0, 10.0) - 5.0 * (40.0 - 70.0)).abs() < 1e-12);
        // Equilibrium at P = P_c in both regimes.
        assert_eq!(power_rate(8.99, 8.99), 0.0);
        assert_eq!(power_rate(75.0, 75.0), 0.0);
    }

    #[test]
    fn thrust_at_table_points_and_inverse() {
        // Table entries: sea level, M = 0: idle 1060, mil 12680, max 20000 lbf.
        assert_eq!(thrust_lbf(0.0, 0.0, 0.0), 1060.0);
        assert_eq!(thrust_lbf(50.0, 0.0, 0.0), 12680.0);
        assert_eq!(thrust_lbf(100.0, 0.0, 0.0), 20000.0);
        // M = 0.6, h = 10 000 ft idle: −710 lbf (see data.rs).
        assert!((thrust_lbf(0.0, 10_000.0, 0.6) - (-710.0)).abs() < 1e-9);
        // Continuity at 50 %.
        let (a, b) = (thrust_lbf(50.0 - 1e-9, 3000.0, 0.37), thrust_lbf(50.0, 3000.0, 0.37));
        assert!((a - b).abs() < 1e-4);
        for p in [0.0, 8.99, 33.0, 50.0, 61.0, 100.0] {
            let t = thrust_lbf(p, 5000.0, 0.3);
            let back = power_for_thrust(t, 5000.0, 0.3).expect("inside the thrust range");
            assert!((back - p).abs() < 1e-10, "{p} -> {back}");
        }
        assert_eq!(power_for_thrust(1e6, 5000.0, 0.3), None);
        assert_eq!(power_for_thrust(-1e6, 5000.0, 0.3), None);
    }
}
