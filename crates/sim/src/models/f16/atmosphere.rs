//! The textbook's standard atmosphere and air-data computer (`adc`, Stevens & Lewis §2.4).
//!
//! Temperature falls linearly with altitude up to the tropopause and is constant above it;
//! density follows the power law of the same linear model:
//!
//! $$ T_f = 1 − 0.703·10^{−5}\,h, \quad T = 519\,T_f \ (h < 35\,000\ \text{ft}),\ T = 390 \ (h ≥ 35\,000\ \text{ft}), $$
//! $$ ρ = 2.377·10^{−3}\,T_f^{4.14}, \quad a = \sqrt{1.4 · 1716.3 · T}, \quad M = V/a, \quad \bar q = ½ ρ V^2 $$
//!
//! with h in ft, T in °R, ρ in slug/ft³, a and V in ft/s, q̄ in lbf/ft². The density law keeps
//! its power form above 35 000 ft (as the textbook does); it is meant for 0 ≤ h ≤ 50 000 ft,
//! the range of the engine tables.

/// Air data at one flight condition (imperial units, as in the textbook).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirData {
    /// Air density ρ (slug/ft³).
    pub density_slug_ft3: f64,
    /// Static temperature T (°R).
    pub temperature_r: f64,
    /// Speed of sound a (ft/s).
    pub speed_of_sound_ft_s: f64,
    /// Mach number M = V/a.
    pub mach: f64,
    /// Dynamic pressure q̄ = ½ρV² (lbf/ft²).
    pub qbar_psf: f64,
}

/// Sea-level density of the model (slug/ft³).
const RHO0_SLUG_FT3: f64 = 2.377e-3;
/// Temperature lapse factor (1/ft).
const LAPSE_PER_FT: f64 = 0.703e-5;
/// Sea-level temperature (°R).
const T0_R: f64 = 519.0;
/// Temperature above the tropopause (°R).
const T_STRAT_R: f64 = 390.0;
/// Tropopause altitude (ft).
const TROPOPAUSE_FT: f64 = 35_000.0;
/// Ratio of specific heats of air.
const GAMMA_AIR: f64 = 1.4;
/// Gas constant of air (ft·lbf/(slug·°R)).
const R_AIR: f64 = 1716.3;

/// Air data (density, temperature, speed of sound, Mach number, dynamic pressure) for true
/// airspeed `vt_ft_s` (ft/s) at altitude `alt_ft` (ft): the textbook's `adc` routine.
///
/// Never panics; altitudes above ≈142 000 ft (where `T_f < 0`) give NaN.
pub fn air_data(vt_ft_s: f64, alt_ft: f64) -> AirData {
    let tfac = 1.0 - LAPSE_PER_FT * alt_ft;
    let temperature_r = if alt_ft >= TROPOPAUSE_FT { T_STRAT_R } else { T0_R * tfac };
    let density_slug_ft3 = RHO0_SLUG_FT3 * tfac.powf(4.14);
    let speed_of_sound_ft_s = (GAMMA_AIR * R_AIR * temperature_r).sqrt();
    AirData {
        density_slug_ft3,
        temperature_r,
        speed_of_sound_ft_s,
        mach: vt_ft_s / speed_of_sound_ft_s,
        qbar_psf: 0.5 * density_slug_ft3 * vt_ft_s * vt_ft_s,
    }
}

/// Speed of sound (ft/s) of the model atmosphere at altitude `alt_ft` (ft).
pub fn speed_of_sound_ft_s(alt_ft: f64) -> f64 {
    air_data(0.0, alt_ft).speed_of_sound_ft_s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sea_level_values_follow_from_the_constants() {
        // Hand computation: a0 = sqrt(1.4·1716.3·519) = 1116.72 ft/s; q̄ at 502 ft/s =
        // ½·0.002377·502² = 299.507 lbf/ft².
        let d = air_data(502.0, 0.0);
        assert_eq!(d.density_slug_ft3, 2.377e-3);
        assert!((d.speed_of_sound_ft_s - (1.4f64 * 1716.3 * 519.0).sqrt()).abs() < 1e-12);
        assert!((d.speed_of_sound_ft_s - 1116.72).abs() < 0.005);
        assert!((d.qbar_psf - 299.507).abs() < 0.0005);
        assert!((d.mach - 502.0 / d.speed_of_sound_ft_s).abs() < 1e-15);
    }

    #[test]
    fn five_thousand_feet_and_the_tropopause() {
        // h = 5000 ft: T_f = 0.96485, T = 500.76 °R, ρ = 2.377e-3·0.96485^4.14 = 2.0497e-3.
        let d = air_data(0.0, 5000.0);
        assert!((d.temperature_r - 500.757).abs() < 1e-3);
        assert!((d.density_slug_ft3 - 2.0497e-3).abs() < 1e-7);
        assert!((speed_of_sound_ft_s(5000.0) - 1096.92).abs() < 0.01);
        // Constant temperature above 35 000 ft, density keeps falling.
        let a = air_data(0.0, 36_000.0);
        let b = air_data(0.0, 40_000.0);
        assert_eq!(a.temperature_r, 390.0);
        assert_eq!(b.temperature_r, 390.0);
        assert!(b.density_slug_ft3 < a.density_slug_ft3);
    }
}
