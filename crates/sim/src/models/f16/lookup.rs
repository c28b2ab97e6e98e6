//! Table look-up with the interpolation rule of Stevens & Lewis's F-16 program.
//!
//! The textbook's routines (CX, CZ, CM, DAMP, THRUST) use tables on uniform breakpoints and
//! interpolate linearly in each variable (bilinearly for two-variable tables). Outside the
//! table the first or last interval is extended, i.e. the edge segment is extrapolated
//! linearly. The textbook finds the segment by truncating `x/Δx` towards zero and stepping to
//! the neighbour on the side of the fractional part; for points inside the table this selects
//! the interval that contains `x` (at a breakpoint both neighbours give the same value), so
//! the rule below — "the interval containing `x`, clamped to the first/last interval" — is the
//! same function.

/// A uniform breakpoint axis `x_i = x0 + i·dx`, `i = 0, …, n−1` (`n ≥ 2`, `dx > 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Axis {
    /// First breakpoint.
    pub x0: f64,
    /// Spacing of the breakpoints.
    pub dx: f64,
    /// Number of breakpoints.
    pub n: usize,
}

impl Axis {
    /// The interval index `i ∈ [0, n−2]` used for `x` and the local coordinate
    /// `t = (x − x_i)/dx` (inside the table `t ∈ [0, 1]`; `t < 0` or `t > 1` extrapolates).
    /// A NaN argument selects interval 0 and returns `t = NaN`, so the result is NaN (no panic).
    pub(crate) fn locate(&self, x: f64) -> (usize, f64) {
        let s = (x - self.x0) / self.dx;
        let last = (self.n - 2) as f64;
        let i = if s.is_nan() { 0.0 } else { s.floor().clamp(0.0, last) };
        (i as usize, s - i)
    }

    /// The breakpoint `x_i`.
    pub(crate) fn point(&self, i: usize) -> f64 {
        self.x0 + (i as f64) * self.dx
    }
}

/// Linear interpolation (with linear extrapolation at the edges) in a one-variable table.
pub(crate) fn lookup1<const N: usize>(axis: Axis, table: &[f64; N], x: f64) -> f64 {
    debug_assert_eq!(axis.n, N);
    let (i, t) = axis.locate(x);
    table[i] + t * (table[i + 1] - table[i])
}

/// Bilinear interpolation (with linear extrapolation at the edges) in a two-variable table
/// `table[i_outer][i_inner]`.
pub(crate) fn lookup2<const NI: usize, const NO: usize>(
    outer: Axis,
    inner: Axis,
    table: &[[f64; NI]; NO],
    x_outer: f64,
    x_inner: f64,
) -> f64 {
    debug_assert_eq!(outer.n, NO);
    debug_assert_eq!(inner.n, NI);
    let (i, t) = outer.locate(x_outer);
    let (j, s) = inner.locate(x_inner);
    let lo = table[i][j] + s * (table[i][j + 1] - table[i][j]);
    let hi = table[i + 1][j] + s * (table[i + 1][j + 1] - table[i + 1][j]);
    lo + t * (hi - lo)
}

#[cfg(test)]
mod tests {
    use super::*;

    const AX: Axis = Axis { x0: -10.0, dx: 5.0, n: 4 };
    const T1: [f64; 4] = [1.0, 3.0, 2.0, 6.0];

    #[test]
    fn one_variable_hits_breakpoints_and_interpolates() {
        for (i, v) in T1.iter().enumerate() {
            assert_eq!(lookup1(AX, &T1, AX.point(i)), *v);
        }
        // Midpoints (exact in binary floating point).
        assert_eq!(lookup1(AX, &T1, -7.5), 2.0);
        assert_eq!(lookup1(AX, &T1, -2.5), 2.5);
        assert_eq!(lookup1(AX, &T1, 2.5), 4.0);
    }

    #[test]
    fn one_variable_extrapolates_the_edge_segments() {
        // Below −10 the segment [−10, −5] (slope 2/5) is extended; above 5 the segment [0, 5]
        // (slope 4/5).
        assert!((lookup1(AX, &T1, -15.0) - (-1.0)).abs() < 1e-15);
        assert!((lookup1(AX, &T1, 10.0) - 10.0).abs() < 1e-15);
    }

    #[test]
    fn nan_gives_nan_not_a_panic() {
        assert!(lookup1(AX, &T1, f64::NAN).is_nan());
    }

    #[test]
    fn two_variable_is_bilinear() {
        // table[i][j] = 2·x_i + 3·y_j + 1 is reproduced exactly by bilinear interpolation,
        // also outside the table (affine functions extrapolate exactly).
        let outer = Axis { x0: 0.0, dx: 1.0, n: 3 };
        let inner = Axis { x0: -1.0, dx: 0.5, n: 4 };
        let mut t = [[0.0; 4]; 3];
        for (i, row) in t.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = 2.0 * outer.point(i) + 3.0 * inner.point(j) + 1.0;
            }
        }
        for &(x, y) in &[(0.3, -0.7), (1.9, 0.4), (-0.5, -2.0), (2.7, 1.3)] {
            let v = lookup2(outer, inner, &t, x, y);
            assert!((v - (2.0 * x + 3.0 * y + 1.0)).abs() < 1e-13, "({x}, {y}) -> {v}");
        }
        // A bilinear (non-affine) table: value x·y is reproduced inside each cell.
        let mut p = [[0.0; 4]; 3];
        for (i, row) in p.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = outer.point(i) * inner.point(j);
            }
        }
        let v = lookup2(outer, inner, &p, 1.25, 0.1);
        assert!((v - 0.125).abs() < 1e-14);
    }
}
