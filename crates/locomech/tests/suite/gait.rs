//! Gaits: exact reconstruction against a high-precision oracle, small-loop asymptotics,
//! reversal, the centred `B1 = B2` crossing, slant crossings, Stokes' theorem.

use locomech::connection::{LocalConnection, exterior_derivative, lie_bracket};
use locomech::gait::{EllipseGait, FourierGait, GaitError, Reversed, StokesStatus, reconstruct, stokes};
use locomech::lie::Pose;
use locomech::ode::OdeOptions;
use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
use serde_json::Value;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

fn snake() -> WheeledChain {
    WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap()
}

fn tight() -> OdeOptions {
    OdeOptions::with_tolerances(1e-12, 1e-14)
}

#[test]
fn displacements_match_the_high_precision_oracle() {
    let data: Value = serde_json::from_str(include_str!("../oracle/snake_reference.json")).unwrap();
    let gaits = data["gaits"].as_array().unwrap();
    assert_eq!(gaits.len(), 3);
    for g in gaits {
        let f = |k: &str| -> Vec<f64> { g[k].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect() };
        let (c, b, want) = (f("center"), f("amplitude"), f("displacement"));
        let gait = EllipseGait::new([c[0], c[1]], [b[0], b[1]], g["phase"].as_f64().unwrap(), 1.0).unwrap();
        let out = reconstruct(&snake(), &gait, &tight()).unwrap();
        let got: [f64; 3] = out.displacement.into();
        for k in 0..3 {
            assert!((got[k] - want[k]).abs() < 1e-11, "{g}: {got:?}");
        }
    }
}

#[test]
fn displacement_converges_under_tolerance_refinement() {
    let gait = EllipseGait::new([0.6, -0.6], [0.3, 0.2], 1.0, 1.0).unwrap();
    let reference: [f64; 3] = reconstruct(&snake(), &gait, &OdeOptions::with_tolerances(1e-13, 1e-15))
        .unwrap()
        .displacement
        .into();
    let mut last = f64::INFINITY;
    for rtol in [1e-5, 1e-7, 1e-9, 1e-11] {
        let got: [f64; 3] = reconstruct(&snake(), &gait, &OdeOptions::with_tolerances(rtol, rtol * 1e-2))
            .unwrap()
            .displacement
            .into();
        let err = (0..3).map(|k| (got[k] - reference[k]).abs()).fold(0.0, f64::max);
        assert!(err < 10.0 * rtol && err <= last, "rtol {rtol}: {err}");
        last = err;
    }
}

#[test]
fn small_loops_approach_the_bracket_corrected_curvature() {
    // A small counter-clockwise circle of radius ε about b0: g(T) / (π ε²) → −dA + [A1, A2].
    let s = snake();
    for b0 in [[0.6, -0.4], [-0.9, 0.3], [1.1, 0.2]] {
        let j = s.jacobian(b0).unwrap();
        let da = exterior_derivative(&s, b0).unwrap();
        let br = lie_bracket(&j.value);
        let want = [br[0] - da[0], br[1] - da[1], br[2] - da[2]];
        let mut errs = Vec::new();
        for eps in [0.04, 0.02, 0.01] {
            let gait = EllipseGait::new(b0, [eps, eps], FRAC_PI_2, 1.0).unwrap();
            let g: [f64; 3] = reconstruct(&s, &gait, &tight()).unwrap().displacement.into();
            let area = PI * eps * eps;
            let e = (0..3).map(|k| (g[k] / area - want[k]).abs()).fold(0.0, f64::max);
            errs.push(e);
        }
        // the error is O(ε): halving ε at least roughly halves it, and it ends small
        assert!(errs[1] < 0.7 * errs[0] && errs[2] < 0.7 * errs[1], "{b0:?}: {errs:?}");
        let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(errs[2] < 0.05 * scale, "{b0:?}: {errs:?} vs {want:?}");
        // Without the bracket the y component would be missed entirely.
        assert!(br[1].abs() > 0.1 * scale);
    }
}

#[test]
fn reversing_a_gait_inverts_its_displacement_and_negates_its_loop_integral() {
    let s = snake();
    for gait in [
        EllipseGait::new([0.6, -0.6], [0.3, 0.2], 1.0, 1.0).unwrap(),
        EllipseGait::new([0.0, 0.0], [0.8, 0.8], 2.0, 3.0).unwrap(),
    ] {
        let fwd = reconstruct(&s, &gait, &tight()).unwrap();
        let rev = reconstruct(&s, &Reversed(gait), &tight()).unwrap();
        let prod = fwd.displacement.compose(&rev.displacement);
        assert!(
            prod.x.abs() < 1e-10 && prod.y.abs() < 1e-10 && prod.theta.abs() < 1e-10,
            "{prod:?}"
        );
        let inv = fwd.displacement.inverse();
        assert!((rev.displacement.x - inv.x).abs() < 1e-10);
        for k in 0..3 {
            assert!((rev.loop_integral[k] + fwd.loop_integral[k]).abs() < 1e-10);
        }
    }
    // With zero net rotation the inverse is exactly the negation.
    let gait = EllipseGait::new([0.0, 0.0], [0.8, 0.8], 2.0, 3.0).unwrap();
    let fwd = reconstruct(&s, &gait, &tight()).unwrap().displacement;
    let rev = reconstruct(&s, &Reversed(gait), &tight()).unwrap().displacement;
    assert!((fwd.x + rev.x).abs() < 1e-10 && (fwd.y + rev.y).abs() < 1e-10);
}

#[test]
fn centred_equal_amplitude_gaits_cross_removably_and_do_not_rotate() {
    let s = snake();
    for (b, phi) in [(1.0, FRAC_PI_2), (0.5, 1.0), (1.2, -2.5), (0.3, 3.0)] {
        let gait = EllipseGait::new([0.0, 0.0], [b, b], phi, 1.0).unwrap();
        let out = reconstruct(&s, &gait, &tight()).unwrap();
        assert_eq!(out.crossings.len(), 2, "two removable crossings of α1 = α2");
        for c in &out.crossings {
            assert!((c.shape[0] - c.shape[1]).abs() < 1e-12);
        }
        assert!(
            out.displacement.theta.abs() < 1e-10,
            "net rotation {}",
            out.displacement.theta
        );
        assert!(out.displacement.x.is_finite() && out.displacement.y.is_finite());
        // The same gait as a Fourier series gives the same displacement.
        let f = FourierGait::<2>::from_ellipse(&gait);
        let g2 = reconstruct(&s, &f, &tight()).unwrap();
        assert!((g2.displacement.x - out.displacement.x).abs() < 1e-10);
        // and the Stokes integral does not exist: reported, not a number.
        let st = stokes(&s, &gait, &out.crossings, 1e-9);
        assert!(st.plain.is_none() && st.bracket_corrected.is_none());
        assert!(matches!(st.status, StokesStatus::CrossesSingularSet { .. }));
        assert!(st.note().contains("finite part"));
    }
}

#[test]
fn centred_counter_clockwise_circle_moves_the_robot_backwards() {
    let gait = EllipseGait::new([0.0, 0.0], [1.0, 1.0], FRAC_PI_2, 1.0).unwrap();
    let out = reconstruct(&snake(), &gait, &tight()).unwrap();
    assert!(out.displacement.x < -1.0, "{:?}", out.displacement);
    // the loop integral (the finite part of the divergent area integral) is negative too,
    // although the x curvature d(−A)_x ≥ R/4 > 0 everywhere
    assert!(out.loop_integral[0] < 0.0);
}

#[test]
fn slant_crossings_are_errors_that_name_where() {
    let gait = EllipseGait::new([0.0, 0.0], [1.0, 0.9], FRAC_PI_2, 1.0).unwrap();
    match reconstruct(&snake(), &gait, &tight()) {
        Err(GaitError::SlantCrossing { t, phase, shape }) => {
            assert!((shape[0] - shape[1]).abs() < 1e-12);
            assert_eq!(t, phase, "ω = 1");
            let (c, a) = (gait.center(), gait.amplitude());
            let b = [c[0] + a[0] * t.cos(), c[1] + a[1] * (t - gait.phase()).cos()];
            assert!((b[0] - shape[0]).abs() < 1e-12 && (b[1] - shape[1]).abs() < 1e-12);
            let msg = GaitError::SlantCrossing { t, phase, shape }.to_string();
            assert!(msg.contains("slant") && msg.contains("α1"), "{msg}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn gaits_on_the_singular_line_are_errors() {
    let gait = EllipseGait::new([0.0, 0.0], [0.7, 0.7], 0.0, 1.0).unwrap();
    assert!(matches!(
        reconstruct(&snake(), &gait, &tight()),
        Err(GaitError::OnSingularSet)
    ));
}

#[test]
fn loop_integral_equals_the_area_integral_of_minus_da_where_it_exists() {
    let s = snake();
    for gait in [
        EllipseGait::new([0.6, -0.6], [0.3, 0.2], 1.0, 1.0).unwrap(),
        EllipseGait::new([-0.8, 0.5], [0.25, 0.35], -2.0, 1.0).unwrap(),
        EllipseGait::new([1.0, -1.0], [0.4, 0.4], FRAC_PI_2, 2.0).unwrap(),
    ] {
        let out = reconstruct(&s, &gait, &tight()).unwrap();
        let st = stokes(&s, &gait, &out.crossings, 1e-11);
        let plain = st.plain.expect("regular region");
        for k in 0..3 {
            assert!(
                (plain[k] - out.loop_integral[k]).abs() < 1e-9,
                "{k}: {plain:?} vs {:?}",
                out.loop_integral
            );
        }
        // θ is exact in both; the bracket-corrected estimate is closer to g(T) in y
        let d: [f64; 3] = out.displacement.into();
        let corr = st.bracket_corrected.unwrap();
        assert!((d[2] - plain[2]).abs() < 1e-9);
        assert!((d[1] - corr[1]).abs() < (d[1] - plain[1]).abs());
    }
}

#[test]
fn a_gait_across_the_folded_singular_line_is_a_slant_crossing() {
    // A loop across α1 = π (the second link folded back onto the first).
    let gait = EllipseGait::new([2.9, -0.5], [0.4, 0.2], FRAC_PI_2, 1.0).unwrap();
    match reconstruct(&snake(), &gait, &tight()) {
        Err(GaitError::SlantCrossing { shape, .. }) => assert!((shape[0] - PI).abs() < 1e-12, "{shape:?}"),
        other => panic!("{other:?}"),
    }
}

/// A connection that is regular except on a small circle of shapes (its singularity measure
/// changes sign there), so that a loop can enclose singular shapes without crossing any.
struct SingularDisc;

impl LocalConnection<3, 2> for SingularDisc {
    fn connection<T: locomech::Scalar>(
        &self,
        b: &nalgebra::SVector<T, 2>,
    ) -> Result<nalgebra::SMatrix<T, 3, 2>, locomech::connection::ConnectionError> {
        let z = T::zero();
        Ok(nalgebra::SMatrix::<T, 3, 2>::new(b[1], z, z, b[0], z, z))
    }
    fn singularity_measure<T: locomech::Scalar>(&self, b: &nalgebra::SVector<T, 2>) -> T {
        let r2 = b[0] * b[0] + b[1] * b[1];
        r2 - T::cst(0.01)
    }
}

#[test]
fn stokes_reports_regions_that_contain_singular_shapes() {
    // The loop of radius 0.5 about the origin never meets the singular circle of radius 0.1,
    // but encloses it: no area integral, and the status says where.
    let gait = EllipseGait::new([0.0, 0.0], [0.5, 0.5], FRAC_PI_2, 1.0).unwrap();
    let st = stokes(&SingularDisc, &gait, &[], 1e-9);
    assert!(st.plain.is_none() && st.bracket_corrected.is_none());
    match st.status {
        // the reported shape lies across the singular circle from the loop's centroid
        StokesStatus::EnclosesSingularShapes { near } => {
            let r = near[0].hypot(near[1]);
            assert!(r > 0.1 && r < 0.2, "{near:?}");
        }
        other => panic!("{other:?}"),
    }
    // a loop beside the disc has its value
    let beside = EllipseGait::new([1.0, 0.0], [0.3, 0.3], FRAC_PI_2, 1.0).unwrap();
    let st = stokes(&SingularDisc, &beside, &[], 1e-9);
    assert!(matches!(st.status, StokesStatus::Converged { .. }), "{:?}", st.status);
}

#[test]
fn a_net_displacement_is_a_pose() {
    // g(0) = e, so a gait of zero amplitude in one coordinate does nothing in the plane... but a
    // gait that only moves α1 traces a segment (zero area) and returns to e exactly.
    let gait = EllipseGait::new([0.5, -0.5], [0.3, 0.0], 0.0, 1.0).unwrap();
    let out = reconstruct(&snake(), &gait, &tight()).unwrap();
    let e = Pose::<f64>::identity();
    assert!((out.displacement.x - e.x).abs() < 1e-12 && (out.displacement.theta).abs() < 1e-12);
}

/// The spectral cycle (`reconstruct`) against the step-by-step integration it replaces
/// (`reconstruct_integrated`), both at tight tolerances, on the gaits users run: ellipses on
/// and off the singular line (removable crossings, net rotations), Fourier gaits, a reversed
/// gait, a tiny loop, and a four-link chain. It must agree to 1e-10 of the motion's size and
/// use at most 256 connection evaluations, fewer than half the integrator's.
#[test]
fn the_spectral_cycle_is_the_integrators_with_a_fraction_of_the_evaluations() {
    use locomech::gait::{Gait, reconstruct_integrated};
    use locomech::system::wheeled_chain::{Link, Wheel};
    fn check<C, G, const NB: usize>(conn: &C, gait: &G, what: &str) -> f64
    where
        C: LocalConnection<3, NB>,
        G: Gait<NB>,
    {
        let opts = OdeOptions::with_tolerances(1e-12, 1e-14);
        let fast = reconstruct(conn, gait, &opts).unwrap();
        let slow = reconstruct_integrated(conn, gait, &opts).unwrap();
        let (a, b): ([f64; 3], [f64; 3]) = (fast.displacement.into(), slow.displacement.into());
        let size = slow.loop_integral.iter().chain(&b).fold(0.0f64, |m, v| m.max(v.abs()));
        // the net motion is what is left of excursions of about 2π|ξ|: round-off in their
        // cancellation bounds the accuracy of a tiny loop's displacement
        let excursion = TAU
            * locomech::gait::GaitVelocity::new(conn, gait, 64)
                .unwrap()
                .magnitude(64)
                .unwrap()
                .amax();
        let tol = 1e-10 * size + 1e-14 * excursion;
        for k in 0..3 {
            assert!((a[k] - b[k]).abs() <= tol, "{what}: {a:?} vs {b:?}");
            let (l, m) = (fast.loop_integral[k], slow.loop_integral[k]);
            assert!((l - m).abs() <= tol, "{what}: loop integral {l} vs {m}");
        }
        assert_eq!(fast.crossings, slow.crossings, "{what}");
        assert!(
            fast.stats.rhs_evals <= 256,
            "{what}: {} evaluations",
            fast.stats.rhs_evals
        );
        assert!(
            slow.stats.rhs_evals > 2 * fast.stats.rhs_evals,
            "{what}: {} evaluations",
            slow.stats.rhs_evals
        );
        b[2].abs()
    }
    let s = snake();
    let mut turned = 0.0f64;
    for (k, &(c, b, phase)) in [
        ([0.0, 0.0], [0.2, 0.2], FRAC_PI_2),
        ([0.0, 0.0], [1.0, 1.0], PI / 3.0),
        ([0.6, -0.6], [0.3, 0.2], 1.0),
        ([0.5, -0.3], [0.2, 0.3], 2.0),
        ([-0.7, 0.4], [0.2, 0.5], -0.7),
        ([0.3, -0.3], [1e-6, 1e-6], FRAC_PI_2),
    ]
    .iter()
    .enumerate()
    {
        let gait = EllipseGait::new(c, b, phase, 1.0).unwrap();
        turned = turned.max(check(&s, &gait, &format!("ellipse {k}")));
        check(&s, &Reversed(gait), &format!("reversed ellipse {k}"));
    }
    assert!(turned > 0.02, "some gait turns the robot: {turned}");
    let fourier = FourierGait::new(
        [0.4, -0.3],
        vec![[0.3, 0.1], [0.05, -0.08]],
        vec![[0.0, 0.3], [0.06, 0.02]],
        1.0,
    )
    .unwrap();
    check(&s, &fourier, "Fourier gait of order 2");
    let wheel = Some(Wheel::CENTRED);
    let links = [1.0, 0.8, 0.6, 1.1].map(|length| Link { length, wheel });
    let mut links = links.to_vec();
    links[2].wheel = None;
    let four = WheeledChain::<3>::from_links(links, BodyFrame::Link1).unwrap();
    let gait = FourierGait::new([0.3, -0.6, 0.4], vec![[0.15, 0.1, -0.1]], vec![[0.0, 0.1, 0.1]], 1.0).unwrap();
    check(&four, &gait, "four-link chain");
}

/// A loop that passes close to the singular line (without crossing it) puts a pole of the
/// velocity near the real phase axis: no 1024-node quadrature reaches the tolerance, and the
/// cycle is the integrator's.
#[test]
fn a_gait_the_quadrature_cannot_resolve_is_integrated() {
    use locomech::gait::reconstruct_integrated;
    // a circle about (0.3, −0.3): α1 − α2 = 0.6 − r√2 sin(s − π/4) comes within 1e-4 of the
    // singular line α1 = α2
    let r = (0.6 - 1e-4) / 2f64.sqrt();
    let near = EllipseGait::new([0.3, -0.3], [r, r], FRAC_PI_2, 1.0).unwrap();
    let opts = OdeOptions::with_tolerances(1e-9, 1e-11);
    let out = reconstruct(&snake(), &near, &opts).unwrap();
    let reference = reconstruct_integrated(&snake(), &near, &opts).unwrap();
    assert_eq!(out, reference);
    assert!(out.stats.rhs_evals > 1024, "{}", out.stats.rhs_evals);
}
