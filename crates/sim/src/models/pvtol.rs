//! The planar vertical take-off and landing (PVTOL) aircraft of §6.4, equations (6.4.1)–(6.4.3):
//!
//! ```text
//! ẍ = −sin θ · u₂ + ε cos θ · u₁
//! ÿ =  cos θ · u₂ + ε sin θ · u₁ − g
//! θ̈ = u₁
//! ```
//!
//! States `(x [m], y [m], θ [rad], ẋ [m/s], ẏ [m/s], θ̇ [rad/s])`; inputs `u₁` roll acceleration
//! \[rad/s²\] and `u₂` thrust acceleration \[m/s²\] (thrust per unit mass); outputs `(x, y)` \[m\];
//! `g = 9.81 m/s²`; ε is the rolling-moment/lateral-acceleration coupling (the thesis designs at
//! ε = 0.9 and tests 0.5 and 0.25).
//!
//! **Trim.** Hover `x = y = θ = ẋ = ẏ = θ̇ = 0` needs `u₁ = 0`, `u₂ = g`. A linear design produces
//! deviations `δu = (u₁, u₂ − g)`; [`Pvtol::hover_deviation`] wraps the model so that the
//! controller's δu is applied as `u = (δu₁, g + δu₂)`. Its output is `(x, y)` itself (y_e = 0).
//!
//! The linearisation (errata: missing from the text) at hover is
//! `ẍ = −g θ + ε u₁`, `ÿ = δu₂`, `θ̈ = u₁`, whose transmission zeros are `±√(g/ε)`
//! (= ±3.3015 for ε = 0.9, as the thesis states).

use crate::model::ContinuousModel;
use crate::models::linearise::Deviation;
use crate::models::names;
use faer::Mat;
use odsmc_lti::StateSpace;

/// Acceleration of gravity used by the thesis (m/s²).
pub const G: f64 = 9.81;

/// The nonlinear PVTOL model (6.4.1)–(6.4.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pvtol {
    /// Coupling coefficient ε (≠ 0 for the non-minimum-phase behaviour; any finite value works).
    pub epsilon: f64,
    /// Gravity g (m/s²), default [`G`].
    pub g: f64,
}

impl Pvtol {
    /// The model with coupling ε and g = 9.81 m/s².
    pub fn new(epsilon: f64) -> Self {
        Self { epsilon, g: G }
    }

    /// The hover trim input `(u₁, u₂) = (0, g)`.
    pub fn hover_input(&self) -> [f64; 2] {
        [0.0, self.g]
    }

    /// The model in deviation coordinates about hover: input δu with `u = (δu₁, g + δu₂)`.
    pub fn hover_deviation(self) -> Deviation<Pvtol> {
        Deviation::new(self, vec![0.0; 6], self.hover_input().to_vec()).expect("hover is finite")
    }

    /// The analytic linearisation at hover (continuous time, states/inputs/outputs as the model,
    /// inputs as deviations `(u₁, u₂ − g)`).
    pub fn linearise(&self) -> StateSpace {
        let mut a = Mat::<f64>::zeros(6, 6);
        a[(0, 3)] = 1.0;
        a[(1, 4)] = 1.0;
        a[(2, 5)] = 1.0;
        a[(3, 2)] = -self.g;
        let mut b = Mat::<f64>::zeros(6, 2);
        b[(3, 0)] = self.epsilon;
        b[(4, 1)] = 1.0;
        b[(5, 0)] = 1.0;
        let c = Mat::from_fn(2, 6, |i, j| if i == j { 1.0 } else { 0.0 });
        StateSpace::continuous(a, b, c)
            .expect("finite")
            .with_names(self.state_names(), vec!["δu1 [rad/s^2]".into(), "δu2 [m/s^2]".into()], self.output_names())
            .expect("lengths")
    }
}

impl ContinuousModel for Pvtol {
    fn nx(&self) -> usize {
        6
    }
    fn nu(&self) -> usize {
        2
    }
    fn ny(&self) -> usize {
        2
    }
    fn derivative(&self, _t: f64, x: &[f64], u: &[f64], dx: &mut [f64]) {
        let (s, c) = x[2].sin_cos();
        dx[0] = x[3];
        dx[1] = x[4];
        dx[2] = x[5];
        dx[3] = -s * u[1] + self.epsilon * c * u[0];
        dx[4] = c * u[1] + self.epsilon * s * u[0] - self.g;
        dx[5] = u[0];
    }
    fn output(&self, _t: f64, x: &[f64], _u: &[f64], y: &mut [f64]) {
        y[0] = x[0];
        y[1] = x[1];
    }
    fn state_names(&self) -> Vec<String> {
        names(&["x [m]", "y [m]", "theta [rad]", "xdot [m/s]", "ydot [m/s]", "thetadot [rad/s]"])
    }
    fn input_names(&self) -> Vec<String> {
        names(&["u1 roll accel [rad/s^2]", "u2 thrust accel [m/s^2]"])
    }
    fn output_names(&self) -> Vec<String> {
        names(&["x [m]", "y [m]"])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::linearise::linearise;
    use odsmc_lti::linalg::max_abs_diff;

    #[test]
    fn analytic_linearisation_equals_the_numerical_jacobian() {
        // Central differences on a smooth model: error O(h²)·‖f'''‖ + O(ε/h) ≈ 1e-9 with h = 1e-6.
        for eps in [0.9, 0.5, 0.25] {
            let p = Pvtol::new(eps);
            let num = linearise(&p, 0.0, &[0.0; 6], &p.hover_input()).unwrap();
            let ana = p.linearise();
            for (n, a) in [(num.a(), ana.a()), (num.b(), ana.b()), (num.c(), ana.c())] {
                assert!(max_abs_diff(n, a) < 1e-8, "ε = {eps}");
            }
            assert!(odsmc_lti::linalg::max_abs(num.d()) < 1e-12);
        }
        // Away from hover the Jacobian differs (sanity: the check can fail).
        let p = Pvtol::new(0.9);
        let off = linearise(&p, 0.0, &[0.0, 0.0, 0.3, 0.0, 0.0, 0.0], &p.hover_input()).unwrap();
        assert!(max_abs_diff(off.a(), p.linearise().a()) > 0.1);
    }

    #[test]
    fn hover_is_an_equilibrium_and_the_zeros_are_plus_minus_sqrt_g_over_eps() {
        let p = Pvtol::new(0.9);
        let mut dx = [1.0; 6];
        p.derivative(0.0, &[0.0; 6], &p.hover_input(), &mut dx);
        assert!(dx.iter().all(|v| *v == 0.0));
        // Transmission zeros: the Rosenbrock matrix [zI − A, −B; C, 0] is singular at z = ±3.3015
        // (printed in §6.4, 4 decimals) and regular elsewhere.
        let lin = p.linearise();
        let ros = |z: f64| {
            let m = Mat::from_fn(8, 8, |i, j| match (i < 6, j < 6) {
                (true, true) => (if i == j { z } else { 0.0 }) - lin.a()[(i, j)],
                (true, false) => -lin.b()[(i, j - 6)],
                (false, true) => lin.c()[(i - 6, j)],
                (false, false) => 0.0,
            });
            m.determinant()
        };
        for z in [3.3015_f64, -3.3015] {
            // det is linear in (z − z₀) near the zero: |det(3.3015)| ≈ |d det/dz|·|3.3015 − √(g/ε)|.
            assert!(ros(z).abs() < 1e-3 * ros(z + 0.5).abs(), "{}", ros(z));
        }
        // The deviation model maps δu₂ = 0 to hover thrust.
        let d = p.hover_deviation();
        d.derivative(0.0, &[0.0; 6], &[0.0, 0.0], &mut dx);
        assert!(dx.iter().all(|v| *v == 0.0));
    }
}
