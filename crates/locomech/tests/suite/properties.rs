//! Invariant properties over random parameters and states (proptest).

use locomech::connection::LocalConnection;
use locomech::gait::{EllipseGait, Reversed, reconstruct};
use locomech::lie::{Pose, Twist};
use locomech::ode::OdeOptions;
use locomech::system::RigidBodies;
use locomech::system::beanie::{BeanieParams, Beanies, PlatformLaw, Request, simulate_one};
use locomech::system::platform::OnPlatform;
use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
use nalgebra::SVector;
use proptest::prelude::*;

fn frame() -> impl Strategy<Value = BodyFrame> {
    prop_oneof![Just(BodyFrame::Link1), Just(BodyFrame::Middle)]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// The passive beanie on a free platform conserves energy and total linear momentum, and
    /// keeps its wheel constraint, for any parameters and consistent initial state.
    #[test]
    fn passive_beanie_invariants(
        m in 0.3f64..3.0, b in 0.3f64..3.0, c in 0.3f64..3.0, k in 0.3f64..3.0, a in 0.3f64..2.0, mm in 0.3f64..3.0,
        theta in -1.2f64..1.2, phi in -2.0f64..2.0, xd in -1.0f64..1.0, thd in -1.0f64..1.0,
        phid in -1.0f64..1.0, xpd in -1.0f64..1.0, ypd in -1.0f64..1.0,
    ) {
        let p = BeanieParams::new(m, b, c, k, a).unwrap();
        let sys = Beanies::new([p], mm).unwrap();
        let (s, cs) = theta.sin_cos();
        let yd = (a * thd + xd * s) / cs;
        let req = Request {
            q0: SVector::from_column_slice(&[0.0, 0.0, theta, phi, 0.0, 0.0]),
            q_dot0: SVector::from_column_slice(&[xd, yd, thd, phid, xpd, ypd]),
            t_end: 15.0,
            times: (0..=15).map(|i| i as f64).collect(),
            ode: OdeOptions::with_tolerances(1e-11, 1e-13),
        };
        let sim = simulate_one(&sys, &PlatformLaw::Passive, &req).unwrap();
        let e0 = sim.samples[0].energy;
        let qd = |st: &[f64]| SVector::<f64, 6>::from_fn(|i, _| st[6 + i]);
        let p0 = sys.linear_momentum(&qd(&sim.samples[0].state));
        for smp in &sim.samples {
            prop_assert!((smp.energy - e0).abs() <= 1e-8 * e0.abs().max(1e-3));
            let pm = sys.linear_momentum(&qd(&smp.state));
            prop_assert!((pm[0] - p0[0]).abs() < 1e-10 && (pm[1] - p0[1]).abs() < 1e-10);
            let (sn, cn) = smp.state[2].sin_cos();
            let r = -smp.state[6] * sn + smp.state[7] * cn - a * smp.state[8];
            prop_assert!(r.abs() < 1e-12, "constraint residual {}", r);
        }
    }

    /// Beanie trajectories are SE(2)-equivariant: rotating and translating the initial state
    /// rotates and translates the trajectory.
    #[test]
    fn beanie_trajectories_are_equivariant(beta in -3.0f64..3.0, tx in -2.0f64..2.0, ty in -2.0f64..2.0, phi in 0.3f64..2.5) {
        let sys = Beanies::new([BeanieParams::default()], 1.0).unwrap();
        let mk = |th: f64, x: f64, y: f64| Request {
            q0: SVector::from_column_slice(&[x, y, th, phi, 0.0, 0.0]),
            q_dot0: SVector::zeros(),
            t_end: 10.0,
            times: vec![2.5, 5.0, 10.0],
            ode: OdeOptions::with_tolerances(1e-12, 1e-14),
        };
        let a = simulate_one(&sys, &PlatformLaw::Passive, &mk(0.2, 0.0, 0.0)).unwrap();
        let b = simulate_one(&sys, &PlatformLaw::Passive, &mk(0.2 + beta, tx, ty)).unwrap();
        let (s, c) = beta.sin_cos();
        for (sa, sb) in a.samples.iter().zip(&b.samples) {
            let (x, y) = (sa.state[0], sa.state[1]);
            prop_assert!((sb.state[0] - (c * x - s * y + tx)).abs() < 1e-7);
            prop_assert!((sb.state[1] - (s * x + c * y + ty)).abs() < 1e-7);
            prop_assert!((sb.state[2] - sa.state[2] - beta).abs() < 1e-8);
            prop_assert!((sb.momenta[0].j_lt - sa.momenta[0].j_lt).abs() < 1e-8);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The snake's connection satisfies the wheel constraints in the world frame, for any pose
    /// (SE(2) equivariance of the kinematics), frame, link lengths and shape velocity: the
    /// world positions of the wheels, moved along `g(τ) = g0 exp(τ ξ)`, `b(τ) = b + τ ḃ`, have
    /// no velocity across their links (central differences of the positions themselves, so the
    /// whole pose `(x, y, θ)` enters through the group product).
    #[test]
    fn connection_satisfies_the_wheel_constraints_in_any_pose(
        x in -5.0f64..5.0, y in -5.0f64..5.0, th in -3.2f64..3.2,
        a1 in -2.5f64..2.5, a2 in -2.5f64..2.5, b1d in -1.0f64..1.0, b2d in -1.0f64..1.0,
        r1 in 0.5f64..2.0, r2 in 0.5f64..2.0, r3 in 0.5f64..2.0, fr in frame(),
    ) {
        let chain = WheeledChain::new([r1, r2, r3], fr).unwrap();
        let b = [a1, a2];
        prop_assume!(chain.singularity_measure(&SVector::<f64, 2>::from(b)).abs() > 1e-3);
        let a = chain.connection_at(b).unwrap();
        let bd = SVector::<f64, 2>::new(b1d, b2d);
        let xi = -(a * bd);
        let g0 = Pose::new(x, y, th);
        let wheels = |tau: f64| -> Vec<([f64; 2], f64)> {
            let g = g0.compose(&Pose::exp(&Twist::new(tau * xi[0], tau * xi[1], tau * xi[2])));
            let bt = SVector::<f64, 2>::new(a1 + tau * b1d, a2 + tau * b2d);
            chain.bodies(&bt).iter().map(|w| (g.act([w.position[0], w.position[1]]), g.theta + w.heading)).collect()
        };
        let h = 1e-5;
        let (plus, minus, now) = (wheels(h), wheels(-h), wheels(0.0));
        for ((p, m), (_, heading)) in plus.iter().zip(&minus).zip(&now) {
            let v = [(p.0[0] - m.0[0]) / (2.0 * h), (p.0[1] - m.0[1]) / (2.0 * h)];
            let lateral = -v[0] * heading.sin() + v[1] * heading.cos();
            prop_assert!(lateral.abs() < 1e-7 * (1.0 + xi.norm() + bd.norm()), "lateral wheel velocity {}", lateral);
        }
    }

    /// The mechanical connection encodes the platform momentum of the Lagrangian.
    #[test]
    fn a_ext_momentum_consistency(
        th in -3.2f64..3.2, a1 in -1.5f64..1.5, a2 in -1.5f64..1.5, b1d in -1.0f64..1.0, b2d in -1.0f64..1.0,
        px in -2.0f64..2.0, py in -2.0f64..2.0, ml in 0.1f64..3.0, mp in 0.1f64..5.0, j in 0.0f64..1.0,
    ) {
        let chain = WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap();
        prop_assume!((a1 - a2).abs() > 0.05);
        let sys = OnPlatform::wheeled_chain(chain.clone(), ml, j, mp).unwrap();
        let b = [a1, a2];
        let bd = [b1d, b2d];
        let xi = -(chain.connection_at(b).unwrap() * SVector::<f64, 2>::from(bd));
        let xp = sys.platform_velocity(th, b, bd, [px, py]).unwrap();
        let got = sys.momentum(th, b, [xi[0], xi[1], xi[2]], bd, xp);
        prop_assert!((got[0] - px).abs() < 1e-10 * (1.0 + px.abs()) && (got[1] - py).abs() < 1e-10 * (1.0 + py.abs()));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Reversing a gait inverts its displacement (and negates its loop integral), for gaits
    /// away from the singular set.
    #[test]
    fn gait_reversal_inverts_the_displacement(
        c1 in 0.3f64..1.2, c2 in -1.2f64..-0.3, b1 in 0.05f64..0.25, b2 in 0.05f64..0.25, phase in -3.1f64..3.1, w in 0.5f64..3.0,
    ) {
        let chain = WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap();
        let gait = EllipseGait::new([c1, c2], [b1, b2], phase, w).unwrap();
        let opts = OdeOptions::with_tolerances(1e-11, 1e-13);
        let fwd = reconstruct(&chain, &gait, &opts).unwrap();
        let rev = reconstruct(&chain, &Reversed(gait), &opts).unwrap();
        let e = fwd.displacement.compose(&rev.displacement);
        prop_assert!(e.x.abs() < 1e-9 && e.y.abs() < 1e-9 && e.theta.abs() < 1e-9);
        for k in 0..3 {
            prop_assert!((fwd.loop_integral[k] + rev.loop_integral[k]).abs() < 1e-9);
        }
    }
}
