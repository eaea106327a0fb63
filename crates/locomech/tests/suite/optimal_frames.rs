//! Minimum-perturbation body frames: the change-of-frame formula against the chain's own
//! frame machinery, conjugate displacements, optimality of the least-squares fit, and the
//! improvement of Stokes estimates it is for.

use locomech::connection::LocalConnection;
use locomech::connection::optimal::{FrameFitError, PolynomialFrame, Region, minimum_perturbation, perturbation};
use locomech::gait::{EllipseGait, FourierGait, Gait, reconstruct, stokes};
use locomech::lie::Pose;
use locomech::ode::OdeOptions;
use locomech::system::wheeled_chain::{BodyFrame, Link, Wheel, WheeledChain};
use nalgebra::{SMatrix, SVector};
use std::f64::consts::FRAC_PI_2;

fn snake() -> WheeledChain {
    WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap()
}

/// A region below the singular line α1 = α2, centred on the antidiagonal.
fn region() -> Region<2> {
    Region {
        lo: [0.1, -1.1],
        hi: [1.1, -0.1],
        samples: 41,
    }
}

/// Some frame with every coefficient non-zero.
fn some_frame() -> PolynomialFrame {
    let m = 6; // monomials of degree ≤ 2 in two variables
    let c = |k: usize| {
        (0..m)
            .map(|i| 0.1 * ((i * 3 + k) as f64 * 0.7).sin())
            .collect::<Vec<_>>()
    };
    PolynomialFrame::new([0.3, -0.2], [0.5, 0.8], 2, [c(0), c(1), c(2)]).unwrap()
}

/// `A' = Rot(−θ)(A^{xy} + J p A^θ − ∂p/∂b)`, `A^θ − ∂θ/∂b`, written out independently.
fn reframed(a: &SMatrix<f64, 3, 2>, f: &PolynomialFrame, b: [f64; 2]) -> SMatrix<f64, 3, 2> {
    let v = f.evaluate(&SVector::from(b), 1.0);
    let (s, c) = v.theta.sin_cos();
    SMatrix::<f64, 3, 2>::from_fn(|r, j| {
        let x = a[(0, j)] - v.p[1] * a[(2, j)] - v.dp[(0, j)];
        let y = a[(1, j)] + v.p[0] * a[(2, j)] - v.dp[(1, j)];
        match r {
            0 => c * x + s * y,
            1 => -s * x + c * y,
            _ => a[(2, j)] - v.dtheta[j],
        }
    })
}

#[test]
fn a_polynomial_frame_transforms_the_connection_by_the_formula() {
    let base = snake();
    let f = some_frame();
    let chain = base.with_frame(BodyFrame::Polynomial(f.clone())).unwrap();
    for k in 0..25 {
        let b = [0.9 * (0.37 * k as f64).sin(), -0.8 * (0.53 * k as f64 + 1.0).cos()];
        let (Ok(a), Ok(a2)) = (base.connection_at(b), chain.connection_at(b)) else {
            continue;
        };
        let want = reframed(&a, &f, b);
        assert!((a2 - want).amax() < 1e-12 * (1.0 + want.amax()), "{a2} vs {want}");
    }
}

#[test]
fn displacements_in_two_frames_are_conjugate() {
    let base = snake();
    let f = some_frame();
    let chain = base.with_frame(BodyFrame::Polynomial(f.clone())).unwrap();
    let gait = EllipseGait::new([0.6, -0.6], [0.3, 0.3], -FRAC_PI_2, 1.0).unwrap();
    let opts = OdeOptions::with_tolerances(1e-12, 1e-15);
    let g = reconstruct(&base, &gait, &opts).unwrap().displacement;
    let g2 = reconstruct(&chain, &gait, &opts).unwrap().displacement;
    // g' = h(b0)⁻¹ g h(b0), b0 the gait's start
    let b0 = gait.shape(0.0);
    let v = f.evaluate(&b0, 1.0);
    let h = Pose::new(v.p[0], v.p[1], v.theta);
    let want = h.inverse().compose(&g).compose(&h);
    for (x, y) in [(g2.x, want.x), (g2.y, want.y), (g2.theta, want.theta)] {
        assert!((x - y).abs() < 1e-9, "{g2:?} vs {want:?}");
    }
}

/// The fit is the least-squares minimum: the mean perturbation has zero derivative along every
/// coefficient (it is quadratic in them, so central differences are exact up to round-off) and
/// any change of a coefficient makes it larger.
#[test]
fn the_fit_minimises_the_mean_perturbation() {
    let base = snake();
    let region = region();
    let fit = minimum_perturbation(&base, &region, 2, 1.0).unwrap();
    assert_eq!(fit.excluded, 0);
    assert!(
        fit.cost_after < 0.12 * fit.cost_before,
        "{} → {}",
        fit.cost_before,
        fit.cost_after
    );
    let shapes: Vec<(SVector<f64, 2>, SMatrix<f64, 3, 2>)> = (0..41 * 41)
        .map(|i| {
            let b = [0.1 + (i % 41) as f64 / 40.0, -1.1 + (i / 41) as f64 / 40.0];
            (SVector::from(b), base.connection_at(b).unwrap())
        })
        .collect();
    let cost = |f: &PolynomialFrame| {
        shapes
            .iter()
            .map(|(b, a)| perturbation(a, &f.evaluate(b, 1.0), 1.0))
            .sum::<f64>()
            / shapes.len() as f64
    };
    let c0 = cost(&fit.frame);
    assert!((c0 - fit.cost_after).abs() < 1e-12 * c0);
    let [x, y, t] = fit.frame.coefficients().map(<[f64]>::to_vec);
    let frame = |coefficients: [Vec<f64>; 3]| PolynomialFrame::new([0.6, -0.6], [0.5, 0.5], 2, coefficients).unwrap();
    for component in 0..3 {
        for k in 0..x.len() {
            let bump = |e: f64| {
                let mut c = [x.clone(), y.clone(), t.clone()];
                c[component][k] += e;
                cost(&frame(c))
            };
            let h = 1e-4;
            let slope = (bump(h) - bump(-h)) / (2.0 * h);
            assert!(slope.abs() < 1e-8, "∂cost/∂c[{component}][{k}] = {slope}");
            let (up, down) = (bump(0.01), bump(-0.01));
            if component == 2 && k == 0 {
                // a constant rotation turns the whole frame rigidly: the cost cannot change
                assert!((up - c0).abs() < 1e-12 * c0 && (down - c0).abs() < 1e-12 * c0);
            } else {
                assert!(up > c0 && down > c0, "c[{component}][{k}]: {up} {down} {c0}");
            }
        }
    }
}

/// What the frame is for: the plain Stokes estimate `∬(−dA)` of gaits in the region, measured
/// against their exact displacement, is far better in the minimum-perturbation frame than in
/// the paper's link-1 frame: 37 % to 69 % of the translation there, 0.05 % to 1.7 % here (the
/// figures docs/robot-files.md states).
#[test]
fn stokes_estimates_are_far_better_in_the_minimum_perturbation_frame() {
    let base = snake();
    let (mp, _) = base.minimum_perturbation(&region(), 3).unwrap();
    let opts = OdeOptions::with_tolerances(1e-12, 1e-15);
    let error = |c: &WheeledChain, g: &EllipseGait| {
        let r = reconstruct(c, g, &opts).unwrap();
        let s = stokes(c, g, &r.crossings, 1e-10).plain.unwrap();
        let d = r.displacement;
        // the rotation is exact in every frame (Stokes for the abelian row)
        assert!((s[2] - d.theta).abs() < 1e-8 * (1.0 + d.theta.abs()));
        ((d.x - s[0]).powi(2) + (d.y - s[1]).powi(2)).sqrt() / d.x.hypot(d.y)
    };
    for amp in [0.1, 0.2, 0.3, 0.4, 0.5] {
        let g = EllipseGait::new([0.6, -0.6], [amp, amp], -FRAC_PI_2, 1.0).unwrap();
        let (before, after) = (error(&base, &g), error(&mp, &g));
        assert!((0.36..0.70).contains(&before), "link-1 frame error {before}");
        assert!((0.0004..0.0175).contains(&after), "amplitude {amp}: {before} → {after}");
    }
}

#[test]
fn the_four_link_snake_has_a_minimum_perturbation_frame_too() {
    let w = Link {
        length: 1.0,
        wheel: Some(Wheel::CENTRED),
    };
    let bare = Link {
        length: 0.5,
        wheel: None,
    };
    let four = WheeledChain::<3>::from_links(vec![w, bare, w, w], BodyFrame::Link1).unwrap();
    let region = Region {
        lo: [0.2, -0.4, -1.0],
        hi: [0.8, 0.2, -0.4],
        samples: 9,
    };
    let (mp, fit) = four.minimum_perturbation(&region, 2).unwrap();
    assert!(fit.cost_after < fit.cost_before, "{fit:?}");
    let gait = FourierGait::harmonic([0.5, -0.1, -0.7], [0.2, 0.2, 0.2], [0.0, 1.2, 2.4], 1.0).unwrap();
    let opts = OdeOptions::with_tolerances(1e-12, 1e-15);
    let mut errors = vec![];
    for c in [&four, &mp] {
        let r = reconstruct(c, &gait, &opts).unwrap();
        let s = stokes(c, &gait, &r.crossings, 1e-10).plain.unwrap();
        let d = r.displacement;
        errors.push(((d.x - s[0]).powi(2) + (d.y - s[1]).powi(2)).sqrt() / d.x.hypot(d.y));
    }
    assert!(errors[1] < 0.2 * errors[0], "{errors:?}");
}

#[test]
fn bad_fits_are_typed_errors() {
    let base = snake();
    let r = region();
    assert!(matches!(
        minimum_perturbation(&base, &r, 0, 1.0),
        Err(FrameFitError::Degree { degree: 0 })
    ));
    let flat = Region {
        hi: [0.1, -0.1],
        ..r.clone()
    };
    assert!(matches!(
        minimum_perturbation(&base, &flat, 2, 1.0),
        Err(FrameFitError::Region { .. })
    ));
    let nan = Region {
        lo: [f64::NAN, 0.0],
        ..r.clone()
    };
    assert!(matches!(
        minimum_perturbation(&base, &nan, 2, 1.0),
        Err(FrameFitError::Region { .. })
    ));
    let huge = Region {
        samples: 100_000,
        ..r.clone()
    };
    assert!(matches!(
        minimum_perturbation(&base, &huge, 2, 1.0),
        Err(FrameFitError::Region { .. })
    ));
    // two samples per joint are the corners, and two of them are on the singular line
    let band = Region {
        lo: [-1.0, -1.0],
        hi: [1.0, 1.0],
        samples: 2,
    };
    assert!(matches!(
        minimum_perturbation(&base, &band, 2, 1.0),
        Err(FrameFitError::TooFewShapes { .. })
    ));
    let frame = PolynomialFrame::new([0.0, 0.0], [1.0, 1.0], 1, [vec![0.0; 3], vec![0.0; 3], vec![0.0; 2]]);
    assert!(frame.is_err());
    let three = PolynomialFrame::new([0.0; 3], [1.0; 3], 1, [vec![0.0; 4], vec![0.0; 4], vec![0.0; 4]]).unwrap();
    assert!(
        base.with_frame(BodyFrame::Polynomial(three)).is_err(),
        "a frame for three joints on a two-joint chain"
    );
}
