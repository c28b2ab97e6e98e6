//! Lateral dynamics of the De Havilland DHC-2 Beaver, trimmed in straight and level flight at
//! 50 m/s (data from Rauw's `Dhbeaver` model, as printed in the thesis).
//!
//! * [`continuous`]: (2.2.30), states `(β [rad], r [rad/s], p [rad/s], φ [rad])` — sideslip, yaw
//!   rate, roll rate, roll angle — with C = I₄. The inputs are not named in §2.2.3; from the
//!   columns of B they act as aileron (mainly on p) and rudder (mainly on r) deflections \[rad\].
//!   Errata: the printed A does not reproduce the printed A₁₁ of (2.2.31) (its (1,1) entry
//!   behaves like −0.1890, not −0.2110); this module keeps A as printed.
//! * [`discrete`]: §3.4, τ = 0.1 s, states "sideslip angle, roll rate, yaw rate and roll angle",
//!   inputs "differential tailplane and rudder", outputs the last three states. Errata: this is
//!   **not** the discretisation of (2.2.30); it is a different model and is kept as printed.
//! * [`csmc_example`]: the data of the continuous SMC example of §2.2.3, (2.2.34)–(2.2.37).

use crate::models::{mat, names};
use faer::Mat;
use odsmc_lti::StateSpace;

/// (2.2.30): the continuous lateral model.
pub fn continuous() -> StateSpace {
    let a = mat(&[
        &[-0.2110, -0.9801, -0.0047, 0.1950],
        &[0.1046, -0.3066, -0.4836, 0.0],
        &[-2.5016, 0.9980, -3.0010, 0.0],
        &[0.0, 0.0, 1.0000, 0.0],
    ]);
    let b = mat(&[&[-0.0076, 0.0299], &[-0.1179, -1.6084], &[-4.0206, 0.2457], &[0.0, 0.0]]);
    let c = Mat::identity(4, 4);
    StateSpace::continuous(a, b, c)
        .and_then(|s| {
            let st = names(&["beta [rad]", "r [rad/s]", "p [rad/s]", "phi [rad]"]);
            s.with_names(st.clone(), names(&["delta_a [rad]", "delta_r [rad]"]), st)
        })
        .expect("printed data")
}

/// §3.4: the discrete model at τ = 0.1 s (a different model from (2.2.30), see the errata).
pub fn discrete() -> StateSpace {
    let g = mat(&[
        &[0.9729, 0.0200, -0.0945, 0.0095],
        &[-1.1463, 0.8416, 0.1211, -0.0057],
        &[0.1728, -0.0054, 0.9727, 0.0008],
        &[-0.0574, 0.0920, 0.0262, 0.9998],
    ]);
    let h = mat(&[&[-0.0008, 0.0174], &[-0.6082, 0.3055], &[-0.0771, -0.1958], &[-0.0320, 0.0139]]);
    let c = mat(&[&[0.0, 1.0, 0.0, 0.0], &[0.0, 0.0, 1.0, 0.0], &[0.0, 0.0, 0.0, 1.0]]);
    StateSpace::discrete(g, h, c, 0.1)
        .and_then(|s| {
            s.with_names(
                names(&["beta [rad]", "p [rad/s]", "r [rad/s]", "phi [rad]"]),
                names(&["differential tailplane [rad]", "rudder [rad]"]),
                names(&["p [rad/s]", "r [rad/s]", "phi [rad]"]),
            )
        })
        .expect("printed data")
}

/// The continuous SMC example of §2.2.3 as printed.
#[derive(Debug, Clone)]
pub struct CsmcExample {
    /// The surface S of (2.2.35) (original coordinates).
    pub s: Mat<f64>,
    /// Φ = −8 I of (2.2.36).
    pub phi: Mat<f64>,
    /// P₂ = 0.0625 I of (2.2.37).
    pub p2: Mat<f64>,
    /// ρ = 0.1.
    pub rho: f64,
    /// δ = 1e-4 for the smoothed law (2.2.38) (Fig 2.2.4).
    pub delta: f64,
    /// x(0) = (0, 0, 0, 0.1).
    pub x0: Vec<f64>,
    /// The requested sliding poles {−1, −2}.
    pub sliding_poles: [f64; 2],
}

/// The printed data of §2.2.3.
pub fn csmc_example() -> CsmcExample {
    CsmcExample {
        s: mat(&[&[0.0243, -0.0288, -0.9996, -1.9930], &[0.8313, -0.9847, 0.0273, 0.2696]]),
        phi: mat(&[&[-8.0, 0.0], &[0.0, -8.0]]),
        p2: mat(&[&[0.0625, 0.0], &[0.0, 0.0625]]),
        rho: 0.1,
        delta: 1e-4,
        x0: vec![0.0, 0.0, 0.0, 0.1],
        sliding_poles: [-1.0, -2.0],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_discrete_model_is_not_the_discretisation_of_the_continuous_one() {
        // Errata: §3.4's G differs from e^{0.1 A} by far more than rounding.
        let d = continuous().c2d(0.1).unwrap();
        let diff = odsmc_lti::linalg::max_abs_diff(d.a(), discrete().a());
        assert!(diff > 0.1, "{diff}");
    }
}
