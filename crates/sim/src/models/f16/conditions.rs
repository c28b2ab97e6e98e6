//! Two flight conditions of the F-16 analogous to the thesis's HIRM design points (Table 7.4.1:
//! M = 0.3 and M = 0.8 at h = 5000 ft, straight and level).
//!
//! # Choice and why the model supports it
//! * **Same altitude and true airspeed as Table 7.4.1**: h = 5000 ft (1524 m), V_t =
//!   100.3181 m/s and 267.5148 m/s. In this model's atmosphere (speed of sound 1096.9 ft/s at
//!   5000 ft) these are M = 0.30005 and M = 0.80013.
//! * **Inside the data**: the trims have α = 8.5° and α = −0.04°, well inside the aerodynamic
//!   tables (−10°…45°), the elevator is within ±4°, and both Mach numbers are inside the
//!   thrust tables (0…1; M = 0.80013 sits just above the M = 0.8 breakpoint, and the
//!   linearisation's airspeed step of 1e-3 m/s stays on one side of it). The tables contain **no compressibility effects** — exactly like the HIRM,
//!   whose data "does not include compressibility effects resulting from high subsonic speeds"
//!   (§7.2) — so M = 0.8 is as defensible here as it is for the HIRM: a test of the
//!   controller on a faster, stiffer and differently trimmed airframe, not a transonic model.
//! * **c.g. at 0.30 c̄** (the textbook's alternative position, Table 3.6-3): the HIRM is
//!   statically stable (§7.1); at the textbook's nominal 0.35 c̄ the F-16's relaxed static
//!   stability gives the M = 0.8 short period an unstable real pole (+0.88 rad/s), at 0.30 c̄
//!   both short periods are stable oscillations. At M = 0.3 the reduced model is then close to
//!   the thesis's HIRM model of §7.3 (short-period pair −0.72 ± 1.07j rad/s vs the HIRM's
//!   −0.48 ± 1.02j rad/s, B ≈ [−0.07, −3.9] vs [−0.11, −3.26] per rad).

use serde::{Deserialize, Serialize};

use super::F16Error;
use super::M_PER_FT;
use super::trim::{TrimCondition, TrimResult, trim};

/// c.g. position used for both thesis-analogous conditions (fraction of c̄).
pub const THESIS_XCG: f64 = 0.30;
/// Altitude of both conditions: 5000 ft.
pub const THESIS_ALT_FT: f64 = 5000.0;

/// The two flight conditions analogous to the thesis's M = 0.3 and M = 0.8 at 5000 ft.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ThesisCondition {
    /// V_t = 100.3181 m/s (329.13 ft/s) at 5000 ft: the design point (thesis M = 0.3).
    Mach03,
    /// V_t = 267.5148 m/s (877.67 ft/s) at 5000 ft: the off-design point (thesis M = 0.8).
    Mach08,
}

impl ThesisCondition {
    /// Both conditions, design point first.
    pub const ALL: [ThesisCondition; 2] = [ThesisCondition::Mach03, ThesisCondition::Mach08];

    /// The HIRM's nominal Mach number that this condition stands in for.
    pub fn nominal_mach(self) -> f64 {
        match self {
            Self::Mach03 => 0.3,
            Self::Mach08 => 0.8,
        }
    }

    /// True airspeed of Table 7.4.1 (m/s).
    pub fn vt_m_s(self) -> f64 {
        match self {
            Self::Mach03 => 100.3181,
            Self::Mach08 => 267.5148,
        }
    }

    /// A short label, `"M0.3"` or `"M0.8"`.
    pub fn label(self) -> &'static str {
        match self {
            Self::Mach03 => "M0.3",
            Self::Mach08 => "M0.8",
        }
    }

    /// The trim request: straight and level at [`Self::vt_m_s`], 5000 ft, x_cg = 0.30.
    pub fn condition(self) -> TrimCondition {
        TrimCondition::new(self.vt_m_s(), THESIS_ALT_FT * M_PER_FT).with_xcg(THESIS_XCG)
    }

    /// The trimmed condition.
    ///
    /// # Errors
    /// As [`trim`] (does not happen for these two conditions; see the tests).
    pub fn trim(self) -> Result<TrimResult, F16Error> {
        trim(&self.condition())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::f16::atmosphere::air_data;
    use crate::models::f16::linearize::pitch_model;
    use crate::models::f16::model::F16Longitudinal;
    use crate::models::f16::trim::TRIM_TOLERANCE;
    use odsmc_lti::linalg::eigenvalues;

    #[test]
    fn both_conditions_trim_inside_the_data() {
        for (c, mach, alpha_deg) in [(ThesisCondition::Mach03, 0.30005, 8.5), (ThesisCondition::Mach08, 0.80013, -0.04)]
        {
            let t = c.trim().unwrap();
            assert!(t.residual <= TRIM_TOLERANCE);
            let m = air_data(c.condition().vt_ft_s(), THESIS_ALT_FT).mach;
            // Mach to the 5 decimals of the module doc.
            assert!((m - mach).abs() < 5e-6, "{}: M = {m}", c.label());
            // α to the precision quoted in the module doc.
            assert!(
                (t.alpha_rad.to_degrees() - alpha_deg).abs() < 0.05,
                "{}: α = {}",
                c.label(),
                t.alpha_rad.to_degrees()
            );
            assert!(t.elevator_deg.abs() < 4.0 && t.throttle > 0.0 && t.throttle < 0.77, "{t:?}");
        }
    }

    #[test]
    fn short_periods_are_stable_at_the_chosen_cg_and_not_at_the_nominal_one() {
        let sp = |c: &TrimCondition| {
            let t = crate::models::f16::trim::trim(c).unwrap();
            let m = F16Longitudinal::new(c.xcg).unwrap();
            let p = pitch_model(&m, &t).unwrap();
            eigenvalues(p.a().submatrix(0, 0, 2, 2)).unwrap()
        };
        // x_cg = 0.30: stable oscillations at both conditions; at M = 0.3 −0.72 ± 1.07j (doc).
        let lo = sp(&ThesisCondition::Mach03.condition());
        assert!(lo.iter().all(|z| z.re < 0.0 && z.im != 0.0), "{lo:?}");
        assert!(lo.iter().all(|z| (z.re + 0.72).abs() < 0.01 && (z.im.abs() - 1.07).abs() < 0.01), "{lo:?}");
        let hi = sp(&ThesisCondition::Mach08.condition());
        assert!(hi.iter().all(|z| z.re < 0.0 && z.im != 0.0), "{hi:?}");
        // At the textbook's nominal x_cg = 0.35 the M = 0.8 short period has a real unstable
        // pole near +0.88 1/s (the reason for x_cg = 0.30, see the module doc).
        let nominal = sp(&ThesisCondition::Mach08.condition().with_xcg(0.35));
        let unstable: Vec<_> = nominal.iter().filter(|z| z.re > 0.0).collect();
        assert_eq!(unstable.len(), 1);
        assert!((unstable[0].re - 0.88).abs() < 0.01 && unstable[0].im == 0.0, "{nominal:?}");
    }

    #[test]
    fn the_design_point_resembles_the_thesis_hirm_model() {
        // Thesis §7.3 (HIRM, M = 0.3, 5000 ft): B = [−0.1114, −3.2599] per rad. The F-16 at the
        // analogous point: same signs and magnitudes within a factor 1.7 — it is a stand-in,
        // not a copy.
        let t = ThesisCondition::Mach03.trim().unwrap();
        let p = pitch_model(&F16Longitudinal::new(THESIS_XCG).unwrap(), &t).unwrap();
        let (ba, bq) = (p.b()[(0, 0)], p.b()[(1, 0)]);
        assert!(ba < 0.0 && bq < 0.0);
        assert!((bq / -3.2599) > 1.0 / 1.7 && (bq / -3.2599) < 1.7, "{bq}");
        assert!((ba / -0.1114) > 1.0 / 1.7 && (ba / -0.1114) < 1.7, "{ba}");
    }
}
