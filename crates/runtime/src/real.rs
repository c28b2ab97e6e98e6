//! The scalar type the runtime computes in: `f32` or `f64`.

use core::fmt::Debug;
use core::ops::{Add, Div, Mul, Neg, Sub};

mod sealed {
    /// Only `f32` and `f64` implement [`super::Real`].
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
}

/// An IEEE-754 binary floating-point type (`f32` or `f64`) with the few operations the runtime
/// needs. Everything here is in `core`: no `libm`, no `sqrt`, no transcendental functions.
///
/// The trait is sealed: the error analysis of the runtime (see the crate documentation) assumes
/// round-to-nearest IEEE arithmetic with unit roundoff `u = EPSILON / 2`.
pub trait Real:
    sealed::Sealed
    + Copy
    + PartialOrd
    + Debug
    + Default
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + 'static
{
    /// Additive identity.
    const ZERO: Self;
    /// Multiplicative identity.
    const ONE: Self;
    /// Machine epsilon (distance from 1 to the next larger number), `2u`.
    const EPSILON: Self;
    /// Positive infinity (an unbounded saturation limit).
    const INFINITY: Self;
    /// Converts from `f64`, rounding to nearest (exact for `f64`).
    fn from_f64(v: f64) -> Self;
    /// Converts to `f64` (exact for both types).
    fn to_f64(self) -> f64;
    /// `true` unless the value is NaN or ±∞.
    fn is_finite(self) -> bool;
    /// `true` if the value is NaN.
    fn is_nan(self) -> bool;
    /// Absolute value (clears the sign bit).
    fn abs(self) -> Self;
    /// The integer `n` as this type (exact for `n < 2²⁴`; the runtime only uses matrix sizes).
    fn from_usize(n: usize) -> Self;
}

impl Real for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const EPSILON: Self = f32::EPSILON;
    const INFINITY: Self = f32::INFINITY;
    #[inline]
    fn from_f64(v: f64) -> Self {
        v as f32
    }
    #[inline]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline]
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
    #[inline]
    fn is_nan(self) -> bool {
        f32::is_nan(self)
    }
    #[inline]
    fn abs(self) -> Self {
        f32::from_bits(self.to_bits() & 0x7fff_ffff)
    }
    #[inline]
    fn from_usize(n: usize) -> Self {
        n as f32
    }
}

impl Real for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const EPSILON: Self = f64::EPSILON;
    const INFINITY: Self = f64::INFINITY;
    #[inline]
    fn from_f64(v: f64) -> Self {
        v
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline]
    fn is_nan(self) -> bool {
        f64::is_nan(self)
    }
    #[inline]
    fn abs(self) -> Self {
        f64::from_bits(self.to_bits() & 0x7fff_ffff_ffff_ffff)
    }
    #[inline]
    fn from_usize(n: usize) -> Self {
        n as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn abs_and_classification() {
        assert_eq!(Real::abs(-2.5f32), 2.5);
        assert_eq!(Real::abs(-0.0f64).to_bits(), 0.0f64.to_bits());
        assert!(!Real::is_finite(f64::NAN) && !Real::is_finite(f32::NEG_INFINITY) && Real::is_finite(1e300f64));
        assert!(Real::is_nan(f32::NAN) && !Real::is_nan(f32::INFINITY));
        assert_eq!(<f32 as Real>::from_f64(0.1), 0.1f32);
        assert_eq!(<f64 as Real>::from_usize(7), 7.0);
    }
}
