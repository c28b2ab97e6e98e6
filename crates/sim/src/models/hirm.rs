//! Longitudinal dynamics of the GARTEUR High Incidence Research Model (HIRM) as printed in the
//! thesis (the nonlinear HIRM data are not public).
//!
//! States `(α [rad], q [rad/s], θ [rad])` — angle of attack, pitch rate, pitch angle; input the
//! symmetric tailplane / elevator deflection \[rad\].
//!
//! * [`mach08_discrete`]: §4.4.1, Mach 0.8 at 5 000 ft, discretised at τ = 0.025 s, outputs flight
//!   path angle `γ = θ − α` \[rad\] and pitch rate q \[rad/s\].
//! * [`mach03_continuous`]: §7.3, Mach 0.3 at 5 000 ft, continuous (A, B), output θ \[rad\];
//!   [`mach03_discrete`] is its exact ZOH discretisation at τ = 0.025 s, and
//!   [`mach03_discrete_printed`] the 4-decimal matrices printed in §7.3 (for comparison).

use crate::models::{mat, names};
use odsmc_lti::StateSpace;

/// Sample time of both HIRM designs (s).
pub const TS: f64 = 0.025;

fn named(s: StateSpace, outputs: &[&str]) -> StateSpace {
    s.with_names(names(&["alpha [rad]", "q [rad/s]", "theta [rad]"]), names(&["dts [rad]"]), names(outputs))
        .expect("lengths")
}

/// §4.4.1: the discrete Mach 0.8 model (G_p, H_p, C_p) at τ = 0.025 s.
pub fn mach08_discrete() -> StateSpace {
    let g = mat(&[&[0.9619, 0.0238, 0.0], &[-0.1374, 0.9730, 0.0], &[-0.0017, 0.0247, 1.0]]);
    let h = mat(&[&[-0.0143], &[-0.5528], &[-0.0069]]);
    let c = mat(&[&[-1.0, 0.0, 1.0], &[0.0, 1.0, 0.0]]);
    named(StateSpace::discrete(g, h, c, TS).expect("printed data"), &["gamma [rad]", "q [rad/s]"])
}

/// §7.3: the continuous Mach 0.3 model (A, B, C = \[0 0 1\]).
pub fn mach03_continuous() -> StateSpace {
    let a = mat(&[&[-0.5430, 0.9826, 0.0], &[-1.0674, -0.4144, 0.0], &[0.0, 1.0, 0.0]]);
    let b = mat(&[&[-0.1114], &[-3.2599], &[0.0]]);
    let c = mat(&[&[0.0, 0.0, 1.0]]);
    named(StateSpace::continuous(a, b, c).expect("printed data"), &["theta [rad]"])
}

/// §7.3: the exact ZOH discretisation of [`mach03_continuous`] at τ = 0.025 s.
pub fn mach03_discrete() -> StateSpace {
    mach03_continuous().c2d(TS).expect("ZOH of a finite system")
}

/// §7.3: the discrete matrices as printed (4 decimals).
pub fn mach03_discrete_printed() -> StateSpace {
    let g = mat(&[&[0.9862, 0.0243, 0.0], &[-0.0264, 0.9894, 0.0], &[-0.0003, 0.0249, 1.0]]);
    let h = mat(&[&[-0.0038], &[-0.0810], &[-0.0010]]);
    let c = mat(&[&[0.0, 0.0, 1.0]]);
    named(StateSpace::discrete(g, h, c, TS).expect("printed data"), &["theta [rad]"])
}

#[cfg(test)]
mod tests {
    use super::*;
    use odsmc_lti::linalg::max_abs_diff;

    #[test]
    fn mach03_c2d_reproduces_the_printed_discrete_model() {
        // Printed to 4 decimals: agreement within half a unit of the last digit (5e-5), plus
        // a little for the rounding of A and B themselves.
        let (d, p) = (mach03_discrete(), mach03_discrete_printed());
        assert!(max_abs_diff(d.a(), p.a()) < 6e-5, "{:?}", d.a());
        assert!(max_abs_diff(d.b(), p.b()) < 6e-5, "{:?}", d.b());
        // Open-loop poles {1, 0.9878 ± 0.0252i} as printed.
        let poles = d.poles().unwrap();
        let want = [faer::c64::new(1.0, 0.0), faer::c64::new(0.9878, 0.0252), faer::c64::new(0.9878, -0.0252)];
        assert!(odsmc_lti::linalg::match_distance(&poles, &want) < 1e-4, "{poles:?}");
    }

    #[test]
    fn mach08_outputs_are_flight_path_angle_and_pitch_rate() {
        let s = mach08_discrete();
        assert_eq!(s.noutputs(), 2);
        assert_eq!(s.output_names[0], "gamma [rad]");
        // γ = θ − α.
        assert_eq!((s.c()[(0, 0)], s.c()[(0, 2)]), (-1.0, 1.0));
    }
}
