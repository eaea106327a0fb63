//! The scalar abstraction: every formula is written once, generic over [`Scalar`], so that the
//! same code yields values (`f64`) and exact derivatives (num-dual's dual numbers).

use nalgebra::RealField;
use num_dual::{DualNum, DualStruct};

/// A real scalar: `f64` or any num-dual dual number over `f64`.
///
/// Only the methods of nalgebra's [`RealField`] are used in generic code (trigonometry, square
/// roots, arithmetic), plus the two conversions below.
pub trait Scalar: RealField + Copy + Send + Sync {
    /// The real (value) part.
    fn value(&self) -> f64;
    /// A constant (all derivative parts zero).
    fn cst(x: f64) -> Self;
}

impl<T> Scalar for T
where
    T: RealField + Copy + Send + Sync + DualNum<Primitive = f64>,
{
    #[inline]
    fn value(&self) -> f64 {
        DualStruct::re(self)
    }
    #[inline]
    fn cst(x: f64) -> Self {
        T::from(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;

    #[test]
    fn constants_and_values_round_trip() {
        assert_eq!(<f64 as Scalar>::cst(2.5).value(), 2.5);
        let d = <Dual64 as Scalar>::cst(-1.5);
        assert_eq!(d.value(), -1.5);
        assert_eq!(d.eps, 0.0);
    }
}
