//! Shooting and Floquet multipliers: a linear periodic system whose monodromy is known in
//! closed form, the beanie's undulation against its linearisation and against long runs.

use locomech::analysis::band::Theory;
use locomech::analysis::floquet::{FloquetError, multipliers, period_map, shoot};
use locomech::ode::{OdeOptions, OdeSystem};
use locomech::system::beanie::{BeanieParams, DriveLaw};
use nalgebra::{DMatrix, Matrix2};
use std::convert::Infallible;
use std::f64::consts::TAU;

/// `ẏ = (1 + ½ cos t) A₀ y + b(t)`: the coefficient matrices commute, so the monodromy over
/// `2π` is `exp(2π A₀)` exactly, and the forced orbit is periodic.
struct Commuting {
    a0: Matrix2<f64>,
}

impl OdeSystem<2> for Commuting {
    type Error = Infallible;
    fn rhs(&self, t: f64, y: &[f64; 2], d: &mut [f64; 2]) -> Result<(), Infallible> {
        let f = 1.0 + 0.5 * t.cos();
        let v = self.a0 * nalgebra::Vector2::new(y[0], y[1]) * f;
        d[0] = v[0] + t.sin();
        d[1] = v[1] + (2.0 * t).cos();
        Ok(())
    }
}

#[test]
fn multipliers_of_a_known_linear_periodic_system() {
    for a0 in [
        Matrix2::new(-0.1, 1.0, -2.0, -0.3), // a decaying rotation: complex multipliers
        Matrix2::new(0.05, 0.0, 0.3, -0.4),  // real, one outside the unit circle
    ] {
        let sys = Commuting { a0 };
        let ode = OdeOptions::with_tolerances(1e-12, 1e-14);
        let orbit = shoot::<_, 2, 6>(&sys, 0.0, &[0.0, 0.0], TAU, &ode, 1e-10, 10).unwrap();
        let want = multipliers(&DMatrix::from_fn(2, 2, |r, c| (a0 * TAU).exp()[(r, c)]));
        for (got, want) in orbit.multipliers.iter().zip(&want) {
            let err = (got[0] - want[0]).hypot(got[1] - want[1]);
            assert!(err < 1e-8 * want[0].hypot(want[1]), "{got:?} against {want:?}");
        }
        // a linear system: one Newton step
        assert!(orbit.iterations <= 2, "{orbit:?}");
        let (end, _) = period_map::<_, 2, 6>(&sys, 0.0, &orbit.initial, TAU, &ode).unwrap();
        assert!((end[0] - orbit.initial[0]).abs() < 1e-9 && (end[1] - orbit.initial[1]).abs() < 1e-9);
        assert_eq!(orbit.stable, a0[(0, 0)] < 0.0);
    }
}

#[test]
fn shooting_reports_failure_with_its_residual() {
    // ẏ = y + 1 has the periodic orbit y = −1 (multiplier e^{2π}); one Newton step is exact,
    // so with no steps allowed from a far guess the residual is reported
    struct Affine;
    impl OdeSystem<1> for Affine {
        type Error = Infallible;
        fn rhs(&self, _t: f64, y: &[f64; 1], d: &mut [f64; 1]) -> Result<(), Infallible> {
            d[0] = y[0] + 1.0;
            Ok(())
        }
    }
    let ode = OdeOptions::with_tolerances(1e-12, 1e-14);
    match shoot::<_, 1, 2>(&Affine, 0.0, &[3.0], TAU, &ode, 1e-10, 0) {
        Err(FloquetError::NotConverged { residual, .. }) => assert!(residual > 1.0),
        other => panic!("{other:?}"),
    }
    let orbit = shoot::<_, 1, 2>(&Affine, 0.0, &[3.0], TAU, &ode, 1e-10, 5).unwrap();
    assert!((orbit.initial[0] + 1.0).abs() < 1e-9 && !orbit.stable);
    // every orbit of a rotation is periodic: the guess is the orbit, its multipliers are on
    // the unit circle, and it is not called stable
    struct Rotation;
    impl OdeSystem<2> for Rotation {
        type Error = Infallible;
        fn rhs(&self, _t: f64, y: &[f64; 2], d: &mut [f64; 2]) -> Result<(), Infallible> {
            *d = [y[1], -y[0]];
            Ok(())
        }
    }
    let orbit = shoot::<_, 2, 6>(&Rotation, 0.0, &[1.0, 0.0], TAU, &ode, 1e-10, 5).unwrap();
    assert!((orbit.spectral_radius - 1.0).abs() < 1e-9 && !orbit.stable);
    // a drift ẏ = 1 has no periodic orbit and M = I: refused, not iterated
    struct Drift;
    impl OdeSystem<1> for Drift {
        type Error = Infallible;
        fn rhs(&self, _t: f64, _y: &[f64; 1], d: &mut [f64; 1]) -> Result<(), Infallible> {
            d[0] = 1.0;
            Ok(())
        }
    }
    assert!(matches!(
        shoot::<_, 1, 2>(&Drift, 0.0, &[0.0], TAU, &ode, 1e-10, 5),
        Err(FloquetError::Singular)
    ));
    assert!(shoot::<_, 1, 2>(&Affine, 0.0, &[f64::NAN], TAU, &ode, 1e-10, 5).is_err());
    assert!(shoot::<_, 1, 2>(&Affine, 0.0, &[0.0], -1.0, &ode, 1e-10, 5).is_err());
}

#[test]
fn the_undulation_is_stable_for_positive_momentum_and_its_multipliers_are_its_linearisation() {
    let th = Theory::new(
        &BeanieParams::new(1.0, 1.0, 0.5, 1.0, 1.0).unwrap(),
        DriveLaw::RotatedSine,
    )
    .unwrap();
    let ode = OdeOptions::with_tolerances(1e-12, 1e-14);
    for (w, a, j) in [(1.2, 1.0, 0.2), (1.5, 0.3, 0.1), (0.8, 1.0, 0.05), (2.0, 2.0, 0.3)] {
        let und = th.undulation(w, a, j, &ode).unwrap();
        assert!(und.orbit.residual < 1e-8, "{und:?}");
        assert!(und.orbit.stable && !und.orbit.period_doubling, "{und:?}");
        // the fast equations are linear at fixed J: μ = exp(λ T)
        let t = TAU / w;
        let lambdas = th.fast_eigenvalues(j).unwrap();
        let mut want: Vec<[f64; 2]> = lambdas
            .iter()
            .map(|l| {
                let r = (l[0] * t).exp();
                [r * (l[1] * t).cos(), r * (l[1] * t).sin()]
            })
            .collect();
        want.sort_by(|a, b| b[0].hypot(b[1]).total_cmp(&a[0].hypot(a[1])));
        for (got, want) in und.orbit.multipliers.iter().zip(&want) {
            assert!(
                (got[0].hypot(got[1]) - want[0].hypot(want[1])).abs() < 1e-7,
                "{got:?} {want:?}"
            );
        }
        // and against runs of the flow: a perturbation δ is M^n δ after n periods, and over
        // many periods it shrinks by the largest multiplier's modulus per period
        let m = DMatrix::from_fn(3, 3, |r, c| und.orbit.monodromy[r][c]);
        let delta = [1e-6, 2e-6, -1e-6];
        let gap = |n: usize| {
            let start: [f64; 3] = std::array::from_fn(|i| und.initial[i] + delta[i]);
            let end = th.frozen_flow(w, a, j, &start, n as f64 * t, &ode).unwrap();
            nalgebra::DVector::from_fn(3, |i, _| end[i] - und.initial[i])
        };
        let mut md = nalgebra::DVector::from_column_slice(&delta);
        for _ in 0..3 {
            md = &m * md;
        }
        // the states of θ̇ and φ̇ are per unit time in the caller's units, the orbit's in the
        // beanie's: here m = a = k = 1, so the two agree
        let g3 = gap(3);
        assert!((&g3 - &md).norm() < 1e-5 * md.norm(), "ω = {w}: {g3} against {md}");
        let rate = (gap(24).norm() / gap(12).norm()).powf(1.0 / 12.0);
        assert!(
            (rate / und.orbit.spectral_radius - 1.0).abs() < 0.02,
            "ω = {w}: {rate} against {}",
            und.orbit.spectral_radius
        );
    }
    // with the wheel leading (J < 0) the same motion is unstable
    let und = th.undulation(1.2, 1.0, -2.0, &ode).unwrap();
    assert!(!und.orbit.stable && und.orbit.spectral_radius > 1.0);
}

/// Along ω and A: the undulation is stable at every positive momentum, never period-doubles,
/// and its multipliers do not depend on the amplitude (the fast equations are linear at fixed
/// `J_LT`, the platform only forces them).
#[test]
fn no_loss_of_stability_or_period_doubling_along_frequency_and_amplitude() {
    let th = Theory::new(
        &BeanieParams::new(1.0, 1.0, 0.5, 1.0, 1.0).unwrap(),
        DriveLaw::RotatedSine,
    )
    .unwrap();
    let ode = OdeOptions::with_tolerances(1e-11, 1e-13);
    for k in 0..12 {
        let w = 0.5 + 2.0 * k as f64 / 11.0;
        for j in [0.01, 1.0, 30.0] {
            let base = th.undulation(w, 0.1, j, &ode).unwrap();
            for a in [1.0, 3.0] {
                let und = th.undulation(w, a, j, &ode).unwrap();
                assert!(und.orbit.stable && !und.orbit.period_doubling, "{und:?}");
                for (x, y) in und.orbit.multipliers.iter().zip(&base.orbit.multipliers) {
                    assert!(
                        (x[0] - y[0]).hypot(x[1] - y[1]) < 1e-7,
                        "ω = {w}, J = {j}: {x:?} against {y:?}"
                    );
                }
            }
        }
    }
}
