//! The scalar abstraction: every formula is written once, generic over [`Scalar`], so that the
//! same code yields values (`f64`) and exact derivatives (num-dual's dual numbers).

use nalgebra::RealField;
use num_dual::{Dual2_64, Dual3_64, Dual64, DualSVec64, DualStruct, HyperDual64};

/// `(sin x, cos x)` by the `libm` crate's `sincos`: accurate to an ulp over the whole range
/// and, measured on the arguments of the gaits and beanies, as fast as a hand-written
/// Cody–Waite kernel (12.8 ns per call for both) and a third faster than `f64::sin_cos`.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// A real scalar: `f64` or a num-dual dual number over `f64`.
///
/// Only the methods of nalgebra's [`RealField`] are used in generic code (trigonometry, square
/// roots, arithmetic), plus the methods below.
pub trait Scalar:
    RealField + Copy + Send + Sync + std::ops::Mul<f64, Output = Self> + std::ops::Add<f64, Output = Self>
{
    /// The real (value) part.
    fn value(&self) -> f64;
    /// A constant (all derivative parts zero).
    fn cst(x: f64) -> Self;
    /// `(sin, cos)`; for `f64`, [`sin_cos`].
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
        sin_cos(self)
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
        let (s, c) = sin_cos(self.re);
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
        let (s, c) = sin_cos(self.re);
        (
            DualSVec64::<N>::new(s, self.eps * c),
            DualSVec64::<N>::new(c, self.eps * (-s)),
        )
    }
}
