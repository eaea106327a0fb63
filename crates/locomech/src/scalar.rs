//! The scalar abstraction: every formula is written once, generic over [`Scalar`], so that the
//! same code yields values (`f64`) and exact derivatives (num-dual's dual numbers).

use nalgebra::RealField;
use num_dual::{Dual2_64, Dual3_64, Dual64, DualSVec64, DualStruct, HyperDual64};

/// A real scalar: `f64` or a num-dual dual number over `f64`.
///
/// Only the methods of nalgebra's [`RealField`] are used in generic code (trigonometry, square
/// roots, arithmetic), plus the methods below.
pub trait Scalar: RealField + Copy + Send + Sync {
    /// The real (value) part.
    fn value(&self) -> f64;
    /// A constant (all derivative parts zero).
    fn cst(x: f64) -> Self;
    /// `(sin, cos)`; for `f64`, [`crate::fastmath::sin_cos`].
    #[inline]
    fn sincos(self) -> (Self, Self) {
        self.sin_cos()
    }
}

impl Scalar for f64 {
    #[inline]
    fn value(&self) -> f64 {
        *self
    }
    #[inline]
    fn cst(x: f64) -> Self {
        x
    }
    #[inline]
    fn sincos(self) -> (Self, Self) {
        crate::fastmath::sin_cos(self)
    }
}

macro_rules! dual_scalar {
    ($($t:ty),*) => {$(
        impl Scalar for $t {
            #[inline]
            fn value(&self) -> f64 {
                DualStruct::re(self)
            }
            #[inline]
            fn cst(x: f64) -> Self {
                <$t>::from(x)
            }
        }
    )*};
}

dual_scalar!(Dual2_64, Dual3_64, HyperDual64);

impl Scalar for Dual64 {
    #[inline]
    fn value(&self) -> f64 {
        self.re
    }
    #[inline]
    fn cst(x: f64) -> Self {
        Dual64::from_re(x)
    }
    #[inline]
    fn sincos(self) -> (Self, Self) {
        let (s, c) = crate::fastmath::sin_cos(self.re);
        (Dual64::new(s, self.eps * c), Dual64::new(c, -self.eps * s))
    }
}

impl<const N: usize> Scalar for DualSVec64<N> {
    #[inline]
    fn value(&self) -> f64 {
        self.re
    }
    #[inline]
    fn cst(x: f64) -> Self {
        DualSVec64::<N>::from_re(x)
    }
    #[inline]
    fn sincos(self) -> (Self, Self) {
        let (s, c) = crate::fastmath::sin_cos(self.re);
        (
            DualSVec64::<N>::new(s, self.eps * c),
            DualSVec64::<N>::new(c, self.eps * (-s)),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;

    #[test]
    fn fast_sincos_of_duals_carries_the_derivative() {
        let x = Dual64::from_re(0.7).derivative();
        let (s, c) = x.sincos();
        assert!((s.re - 0.7f64.sin()).abs() < 1e-16 && (s.eps - 0.7f64.cos()).abs() < 1e-16);
        assert!((c.eps + 0.7f64.sin()).abs() < 1e-16);
        let v = DualSVec64::<2>::from_re(-1.3).derivative(1);
        let (s, c) = v.sincos();
        let ds = s.eps.0.unwrap();
        let dc = c.eps.0.unwrap();
        assert_eq!(ds[0], 0.0);
        assert!((ds[1] - (-1.3f64).cos()).abs() < 1e-16 && (dc[1] - 1.3f64.sin()).abs() < 1e-16);
    }

    #[test]
    fn constants_and_values_round_trip() {
        assert_eq!(<f64 as Scalar>::cst(2.5).value(), 2.5);
        let d = <Dual64 as Scalar>::cst(-1.5);
        assert_eq!(d.value(), -1.5);
        assert_eq!(d.eps, 0.0);
    }
}
