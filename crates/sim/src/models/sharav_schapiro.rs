//! The second-order discrete plants of Sharav-Schapiro, Palmor & Shtessel used in §4.4.2 and §5.5.1:
//! `x(k+1) = G_p x(k) + H_p (u(k) + ξ(k))`, `y(k) = C_p x(k)` (dimensionless states and input).

use crate::models::{mat, names};
use odsmc_lti::StateSpace;

/// §4.4.2, (4.4.3)–(4.4.4): `G_p = [0 1; 0.24 0.2]`, `H_p = [0; 1]`, `C_p = [1 0]`.
///
/// The thesis gives no sample interval for this example (only k matters); `ts` is the caller's
/// choice (e.g. 0.1 s, as in §5.5.1) and only scales the time axis.
pub fn example_4_4_2(ts: f64) -> odsmc_lti::Result<StateSpace> {
    StateSpace::discrete(mat(&[&[0.0, 1.0], &[0.24, 0.2]]), mat(&[&[0.0], &[1.0]]), mat(&[&[1.0, 0.0]]), ts)?
        .with_names(names(&["x1", "x2"]), names(&["u"]), names(&["y"]))
}

/// §5.5.1, (5.5.1): `G_p = [0 1; 0.4 0.2]`, `H_p = [0; 1]`, `C_p = [1.5 1]`, τ = 0.1 s (the thesis
/// assumes it came from a sample-and-hold at 0.1 s). Non-minimum phase: zero at −1.5.
pub fn example_5_5_1() -> StateSpace {
    StateSpace::discrete(mat(&[&[0.0, 1.0], &[0.4, 0.2]]), mat(&[&[0.0], &[1.0]]), mat(&[&[1.5, 1.0]]), 0.1)
        .and_then(|s| s.with_names(names(&["x1", "x2"]), names(&["u"]), names(&["y"])))
        .expect("printed data are valid")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn example_5_5_1_has_its_zero_at_minus_1_5() {
        // C(zI − G)⁻¹H = (1.5 + z)/(z² − 0.2z − 0.4): for relative degree one (CH ≠ 0) the zeros
        // are the nonzero eigenvalues of G − H(CH)⁻¹CG.
        let s = example_5_5_1();
        let (g, h, c) = (s.a(), s.b(), s.c());
        let ch = (c * h)[(0, 0)];
        assert_eq!(ch, 1.0);
        let m = g - h * (c * g) * (1.0 / ch);
        let ev = odsmc_lti::linalg::eigenvalues(m.as_ref()).unwrap();
        assert!((ev[0].re + 1.5).abs() < 1e-14 && ev[0].im == 0.0);
        assert!(ev[1].norm() < 1e-14);
        let e = example_4_4_2(0.1).unwrap();
        assert_eq!(e.a()[(1, 0)], 0.24);
    }
}
