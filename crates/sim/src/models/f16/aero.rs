//! The longitudinal aerodynamic coefficient build-up of the textbook's F-16 (`CX`, `CZ`, `CM`,
//! `DAMP` and the c.g. transfer; Stevens & Lewis §2.4), restricted to β = 0.
//!
//! With α and δe in degrees, the pitch rate q in rad/s and `c_q = c̄ q/(2V)`:
//!
//! $$ C_X = C_X(α, δ_e) + c_q C_{Xq}(α), \qquad C_Z = C_Z(α) − 0.19\,δ_e/25 + c_q C_{Zq}(α), $$
//! $$ C_m = C_m(α, δ_e) + c_q C_{mq}(α) + C_Z\,(x_{cg,ref} − x_{cg}), $$
//!
//! where `C_Z` in the moment transfer already contains the damping term (as in the textbook).
//! The sign convention is the textbook's: positive δe is trailing edge down and pitches the
//! nose down (∂Cm/∂δe < 0).

use super::data::{ALPHA_DEG, CHORD_FT, CM, CMQ, CX, CXQ, CZ, CZ_ELEVATOR_PER_DEG, CZQ, ELEVATOR_DEG, XCG_REF};
use super::lookup::{lookup1, lookup2};

/// Body-axis longitudinal force and moment coefficients (dimensionless).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AeroCoefficients {
    /// Axial force coefficient C_X (positive forward).
    pub cx: f64,
    /// Normal force coefficient C_Z (positive down).
    pub cz: f64,
    /// Pitching-moment coefficient C_m about the actual c.g. (positive nose up).
    pub cm: f64,
}

/// The coefficients at angle of attack `alpha_deg` (deg), elevator `elevator_deg` (deg), pitch
/// rate `q_rad_s` (rad/s), true airspeed `vt_ft_s` (ft/s) and c.g. position `xcg` (fraction of
/// c̄). Tables are interpolated bilinearly and extrapolated linearly outside −10° ≤ α ≤ 45°,
/// |δe| ≤ 24°.
pub fn longitudinal_coefficients(
    alpha_deg: f64,
    elevator_deg: f64,
    q_rad_s: f64,
    vt_ft_s: f64,
    xcg: f64,
) -> AeroCoefficients {
    let cq = CHORD_FT * q_rad_s / (2.0 * vt_ft_s);
    let cx = lookup2(ELEVATOR_DEG, ALPHA_DEG, &CX, elevator_deg, alpha_deg) + cq * lookup1(ALPHA_DEG, &CXQ, alpha_deg);
    let cz = lookup1(ALPHA_DEG, &CZ, alpha_deg)
        + CZ_ELEVATOR_PER_DEG * elevator_deg
        + cq * lookup1(ALPHA_DEG, &CZQ, alpha_deg);
    let cm = lookup2(ELEVATOR_DEG, ALPHA_DEG, &CM, elevator_deg, alpha_deg)
        + cq * lookup1(ALPHA_DEG, &CMQ, alpha_deg)
        + cz * (XCG_REF - xcg);
    AeroCoefficients { cx, cz, cm }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_points_without_rate_at_the_reference_cg() {
        // α = 5°, δe = 0: CX = −0.004, CZ = −0.416, CM = −0.005 (table entries).
        let c = longitudinal_coefficients(5.0, 0.0, 0.0, 500.0, XCG_REF);
        assert!((c.cx - (-0.004)).abs() < 1e-15);
        assert!((c.cz - (-0.416)).abs() < 1e-15);
        assert!((c.cm - (-0.005)).abs() < 1e-15);
        // α = 20°, δe = −24°: CX = 0.097, CM = 0.245, CZ = −1.366 + 0.19·24/25.
        let c = longitudinal_coefficients(20.0, -24.0, 0.0, 500.0, XCG_REF);
        assert!((c.cx - 0.097).abs() < 1e-15);
        assert!((c.cm - 0.245).abs() < 1e-15);
        assert!((c.cz - (-1.366 + 0.19 * 24.0 / 25.0)).abs() < 1e-15);
    }

    #[test]
    fn damping_and_cg_transfer() {
        // α = 0 (a breakpoint), δe = 0, q = 0.1 rad/s, V = 500 ft/s: c_q = 11.32·0.1/1000.
        let cq = 11.32 * 0.1 / 1000.0;
        let c = longitudinal_coefficients(0.0, 0.0, 0.1, 500.0, 0.30);
        let cz = -0.100 + cq * (-28.9);
        assert!((c.cx - (-0.021 + cq * 0.308)).abs() < 1e-15);
        assert!((c.cz - cz).abs() < 1e-15);
        assert!((c.cm - (-0.009 + cq * (-5.23) + cz * 0.05)).abs() < 1e-15);
    }

    #[test]
    fn elevator_pitches_nose_down_and_cg_aft_destabilises() {
        let a = longitudinal_coefficients(3.0, -2.0, 0.0, 500.0, 0.35).cm;
        let b = longitudinal_coefficients(3.0, 2.0, 0.0, 500.0, 0.35).cm;
        assert!(b < a);
        // dCm/dα grows as the c.g. moves aft (x_cg larger): the transfer term −C_Z Δx.
        let slope = |xcg: f64| {
            (longitudinal_coefficients(3.5, 0.0, 0.0, 500.0, xcg).cm
                - longitudinal_coefficients(2.5, 0.0, 0.0, 500.0, xcg).cm)
                / 1.0
        };
        assert!(slope(0.38) > slope(0.35) && slope(0.35) > slope(0.30));
    }
}
