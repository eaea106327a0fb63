//! Probes of the public API at the inputs that used to panic or return NaN: each must now give
//! a typed error, `None`, or a finite value. (Wrong const sizes and bypassed constructors no
//! longer compile: `compile_fail` examples in the items' documentation show it.)

use locomech::Scalar;
use locomech::connection::grid::{GridField, ShapeGrid, evaluate};
use locomech::connection::{ConnectionError, LocalConnection};
use locomech::gait::{Crossing, EllipseGait, StokesStatus, stokes};
use locomech::system::beanie::{BeanieParams, Beanies, DriveLaw, PlatformDrive};
use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
use nalgebra::{SMatrix, SVector};

#[test]
fn grids_reject_unusable_sizes_and_answer_out_of_range_queries() {
    for n in [0, 1, 4002, usize::MAX] {
        assert!(ShapeGrid::new(-1.0, 1.0, n).is_err(), "n = {n}");
    }
    let grid = ShapeGrid::new(-1.0, 1.0, 3).unwrap();
    let field: GridField<2> = evaluate(&grid, |b| Ok([b[0], b[1]]));
    assert_eq!(field.get(2, 2), Some([1.0, 1.0]));
    assert_eq!(field.get(3, 0), None, "a column beyond the grid");
    assert_eq!(field.get(0, usize::MAX), None);
    assert!(field.component(2).iter().all(Option::is_none), "component beyond K");
    // a field whose values do not fill its grid answers None, not a panic
    let short = GridField::<2> { grid, values: vec![] };
    assert_eq!(short.get(1, 1), None);
    assert_eq!(grid.coordinate(usize::MAX), 1.0);
}

#[test]
fn stokes_with_short_crossings_and_overflowing_connections_never_panics_or_returns_nan() {
    let snake = WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap();
    let gait = EllipseGait::new([0.6, -0.6], [0.1, 0.1], 1.0, 1.0).unwrap();
    for shape in [vec![], vec![0.3]] {
        let c = Crossing {
            t: 0.1,
            phase: 0.1,
            shape,
        };
        let st = stokes(&snake, &gait, &[c], 1e-9);
        assert!(st.plain.is_none() && matches!(st.status, StokesStatus::CrossesSingularSet { .. }));
        assert!(!st.note().is_empty());
    }
    /// A connection whose exterior derivative overflows.
    struct Huge;
    impl LocalConnection<3, 2> for Huge {
        fn connection<T: Scalar>(&self, b: &SVector<T, 2>) -> Result<SMatrix<T, 3, 2>, ConnectionError> {
            let big = T::cst(1e300);
            Ok(SMatrix::<T, 3, 2>::new(
                big * b[1] * b[1],
                T::zero(),
                T::zero(),
                big * b[0] * b[0],
                T::zero(),
                T::zero(),
            ) * big)
        }
    }
    let st = stokes(&Huge, &gait, &[], 1e-9);
    for v in [st.plain, st.bracket_corrected].into_iter().flatten() {
        assert!(v.iter().all(|x| x.is_finite()), "{v:?}");
    }
}

#[test]
fn momenta_of_a_beanie_that_does_not_exist_are_none() {
    let sys = Beanies::new([BeanieParams::default(); 2], 1.0).unwrap();
    let q = SVector::<f64, 10>::zeros();
    assert!(sys.momenta(1, &q, &q).is_some());
    assert!(sys.momenta(2, &q, &q).is_none());
    assert!(sys.momenta(usize::MAX, &q, &q).is_none());
}

#[test]
fn drives_with_a_leader_that_does_not_exist_cannot_be_built() {
    for leader in [1, 7, usize::MAX] {
        let e = PlatformDrive::<1>::new(DriveLaw::RotatedSine, 1.0, 1.0, leader).unwrap_err();
        assert_eq!(e.name, "leader");
    }
    assert!(PlatformDrive::<2>::new(DriveLaw::RotatedSine, 1.0, 1.0, 1).is_ok());
}

#[test]
fn extreme_gaits_are_errors_not_nan() {
    // a period that overflows, and amplitudes whose motion overflows
    assert!(EllipseGait::new([0.0; 2], [1.0, 1.0], 1.0, 1e-308).is_err());
    let snake = WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap();
    let g = EllipseGait::new([0.0; 2], [1e300, 1e300], 1.0, 1.0).unwrap();
    match locomech::gait::reconstruct(&snake, &g, &Default::default()) {
        Ok(out) => assert!(<[f64; 3]>::from(out.displacement).iter().all(|v| v.is_finite())),
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}
