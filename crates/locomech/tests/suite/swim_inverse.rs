//! Passive elastic swimmers and the inverse flow problem: the least-norm strain that makes a
//! swimmer with spring joints perform a wanted gait, checked against an independent world-frame
//! sum of the drag on every link element (explicit kinematics of Purcell's swimmer), by running
//! the passive swimmer forward in the flow found, and where no flow exists.

use locomech::analysis::swim::elastic::{ElasticSwimmer, InverseFlowError, LeastNormFlow, inverse_flow, passive_swim};
use locomech::gait::{FourierGait, Gait};
use locomech::lie::Pose;
use locomech::ode::OdeOptions;
use locomech::system::viscous_chain::{Drag, ViscousChain, ViscousLink};
use locomech::system::wheeled_chain::BodyFrame;
use std::f64::consts::{FRAC_PI_2, PI};

fn purcell() -> ViscousChain<2> {
    ViscousChain::purcell(2.0, BodyFrame::Middle).unwrap()
}

/// A gait in the region of bent shapes where a strain exerts torques of full rank (both joints
/// bent the same way, away from the straight and the Z shapes `α₁ = −α₂`).
fn bent_gait() -> FourierGait<2> {
    FourierGait::harmonic([1.0, 1.0], [0.5, 0.5], [0.0, FRAC_PI_2], 1.0).unwrap()
}

fn perp(v: [f64; 2]) -> [f64; 2] {
    [-v[1], v[0]]
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// The balance of Purcell's swimmer (unit links, `c_t = 1`, `c_n = 2`, the middle link's frame)
/// at world pose `(x, y, θ)`, shape `b`, shape velocity `bd` and body velocity `xi` in the flow
/// `u = U + Γ X`, written in the world frame from the explicit kinematics: link velocities by
/// differentiating `cᵢ + s uᵢ` by hand, drag densities `−(c_t (u·r) u + c_n (n·r) n)` of the
/// relative velocity `r`, integrated by five-point Gauss–Legendre (exact: the integrands are
/// polynomials of degree ≤ 2 in s). Returns `[F_x, F_y, T_origin, M_joint1, M_joint2]`, the
/// joint moments of the loads on the links beyond each joint.
fn world_balance(pose: Pose<f64>, b: [f64; 2], bd: [f64; 2], xi: [f64; 3], uf: [f64; 2], g: [[f64; 2]; 2]) -> [f64; 5] {
    let (ct, cn) = (1.0, 2.0);
    let psi = [pose.theta - b[0], pose.theta, pose.theta + b[1]];
    let rate = [xi[2] - bd[0], xi[2], xi[2] + bd[1]];
    let u: Vec<[f64; 2]> = psi.iter().map(|p| [p.cos(), p.sin()]).collect();
    let (s, c) = pose.theta.sin_cos();
    let c2 = [pose.x, pose.y];
    let v2 = [c * xi[0] - s * xi[1], s * xi[0] + c * xi[1]];
    let add = |a: [f64; 2], b: [f64; 2], k: f64| [a[0] + k * b[0], a[1] + k * b[1]];
    let centres = [
        add(add(c2, u[1], -0.5), u[0], -0.5),
        c2,
        add(add(c2, u[1], 0.5), u[2], 0.5),
    ];
    let vels = [
        add(add(v2, perp(u[1]), -0.5 * rate[1]), perp(u[0]), -0.5 * rate[0]),
        v2,
        add(add(v2, perp(u[1]), 0.5 * rate[1]), perp(u[2]), 0.5 * rate[2]),
    ];
    let joints = [add(c2, u[1], -0.5), add(c2, u[1], 0.5)];
    let nodes = [
        (0.0, 128.0 / 225.0),
        (0.538_469_310_105_683, 0.478_628_670_499_366_5),
        (-0.538_469_310_105_683, 0.478_628_670_499_366_5),
        (0.906_179_845_938_664, 0.236_926_885_056_189_1),
        (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    ];
    let mut out = [0.0; 5];
    for i in 0..3 {
        let n = perp(u[i]);
        for (x, w) in nodes {
            let s = 0.5 * x;
            let p = add(centres[i], u[i], s);
            let v = add(vels[i], n, s * rate[i]);
            let flow = [
                uf[0] + g[0][0] * p[0] + g[0][1] * p[1],
                uf[1] + g[1][0] * p[0] + g[1][1] * p[1],
            ];
            let r = [v[0] - flow[0], v[1] - flow[1]];
            let (rt, rn) = (u[i][0] * r[0] + u[i][1] * r[1], n[0] * r[0] + n[1] * r[1]);
            let df = [
                -(ct * rt * u[i][0] + cn * rn * n[0]),
                -(ct * rt * u[i][1] + cn * rn * n[1]),
            ];
            let ds = 0.5 * w;
            out[0] += df[0] * ds;
            out[1] += df[1] * ds;
            out[2] += cross(p, df) * ds;
            for (j, jp) in joints.iter().enumerate() {
                if i > j {
                    out[3 + j] += cross([p[0] - jp[0], p[1] - jp[1]], df) * ds;
                }
            }
        }
    }
    out
}

/// At shapes, shape velocities and poses across the full-rank region, the least-norm strain
/// satisfies the balance written independently in the world frame (net force and torque zero,
/// each joint's drag moment equal to its spring's), is traceless and symmetric, and is the
/// least-norm gradient: adding a rotation leaves the shape balance (the joints feel no
/// rotation) and only grows the norm. The link-by-link residual of the library is at round-off.
#[test]
fn the_least_norm_strain_satisfies_the_world_frame_drag_balance() {
    let elastic = ElasticSwimmer::new(purcell(), [0.7, 1.3], [0.2, -0.1]).unwrap();
    let mut worst = 0.0f64;
    let mut worst_lib = 0.0f64;
    for (b, bd) in [
        ([1.0, 1.0], [0.3, -0.2]),
        ([0.6, 1.4], [-0.5, 0.1]),
        ([1.5, 0.7], [0.0, 0.4]),
        ([-1.1, -0.8], [0.2, 0.2]),
    ] {
        for pose in [Pose::identity(), Pose::new(2.0, -1.0, 0.9), Pose::new(-0.5, 3.0, -2.4)] {
            let inv = elastic.least_norm_gradient(b, bd, &pose).unwrap();
            let g = inv.gradient;
            assert_eq!(g[0][0], -g[1][1]);
            assert_eq!(g[0][1], g[1][0]);
            let spring = elastic.spring_load(&b);
            let w = world_balance(pose, b, bd, inv.body_velocity, inv.velocity, g);
            let scale = spring.iter().chain(&inv.torques).fold(0.0f64, |m, v| m.max(v.abs()));
            let r = [w[0], w[1], w[2], w[3] - spring[0], w[4] - spring[1]];
            let err = r.iter().fold(0.0f64, |m, v| m.max(v.abs())) / scale;
            assert!(err < 1e-13, "{b:?} {bd:?} {pose:?}: world-frame residual {r:?}");
            worst = worst.max(err);
            let lib = elastic
                .balance_residual(b, bd, inv.body_velocity, &pose, inv.velocity, g)
                .unwrap();
            assert!(lib < 1e-13, "{lib}");
            worst_lib = worst_lib.max(lib);
            // a rotation of the fluid changes the body's spin, never the joints' balance
            let rot = [[g[0][0], g[0][1] - 0.4], [g[1][0] + 0.4, g[1][1]]];
            let (xi_rot, bd_rot) = elastic.velocities(b, &pose, inv.velocity, rot).unwrap();
            assert!((bd_rot[0] - bd[0]).abs() < 1e-12 && (bd_rot[1] - bd[1]).abs() < 1e-12);
            assert!((xi_rot[2] - inv.body_velocity[2] - 0.4).abs() < 1e-12);
            let norm = |m: [[f64; 2]; 2]| m.iter().flatten().map(|v| v * v).sum::<f64>();
            assert!(norm(rot) > norm(g));
        }
    }
    eprintln!("least-norm strain: world-frame residual ≤ {worst:.2e}, link-by-link ≤ {worst_lib:.2e}");
}

/// A two-link swimmer has one joint and the strain two components: the strain is then not
/// unique, and the least-norm one is orthogonal to the strains that exert no torque.
#[test]
fn with_one_joint_the_strain_is_the_least_norm_of_a_line_of_solutions() {
    let link = ViscousLink {
        length: 1.0,
        drag: Drag::with_ratio(2.0).unwrap(),
    };
    let two = ViscousChain::<1>::from_links(vec![link; 2], BodyFrame::Link1).unwrap();
    let elastic = ElasticSwimmer::uniform(two.clone(), 0.8).unwrap();
    for (b, bd, pose) in [(0.7, 0.3, Pose::identity()), (-1.2, 0.5, Pose::new(1.0, -2.0, 1.1))] {
        let inv = elastic.least_norm_gradient([b], [bd], &pose).unwrap();
        let e = [inv.gradient[0][0], inv.gradient[0][1]];
        let c: Vec<f64> = [[[1.0, 0.0], [0.0, -1.0]], [[0.0, 1.0], [1.0, 0.0]]]
            .iter()
            .map(|g| two.held_joint_torques([b], &pose, [0.0; 2], *g).unwrap()[0])
            .collect();
        // C e = τ and e ∥ Cᵀ (no component along the null strain (−C₂, C₁))
        assert!((c[0] * e[0] + c[1] * e[1] - inv.torques[0]).abs() < 1e-13 * inv.torques[0].abs());
        let along_null = (-c[1] * e[0] + c[0] * e[1]) / (c[0].hypot(c[1]) * e[0].hypot(e[1]));
        assert!(along_null.abs() < 1e-13, "{along_null}");
        let (_, got) = elastic.velocities([b], &pose, [0.0; 2], inv.gradient).unwrap();
        assert!((got[0] - bd).abs() < 1e-12);
    }
}

/// The forward check: the passive elastic swimmer, started at the gait's first shape and left
/// to the least-norm flow `Γ(t)` of the inverse problem, performs the wanted gait and turns
/// with the inverse problem's heading, to the integrator's accuracy (the error shrinks with
/// `rtol`); its position depends on the flow's uniform part, which the inverse leaves free
/// (it centres the flow on the swimmer) and the forward run sets to zero. The inverse's
/// balance residual stays at round-off along the gait, and its motion is the same from every start position.
#[test]
fn a_passive_swimmer_in_the_inverse_flow_performs_the_wanted_gait() {
    let elastic = ElasticSwimmer::new(purcell(), [0.5, 0.9], [0.0, 0.3]).unwrap();
    let gait = bent_gait();
    let start = Pose::new(0.4, -0.3, 0.6);
    let t_end = 2.0 * gait.period();
    let inv = inverse_flow(
        &elastic,
        &gait,
        start,
        t_end,
        40,
        &OdeOptions::with_tolerances(1e-12, 1e-15),
    )
    .unwrap();
    let strain = inv.samples.iter().fold(0.0f64, |m, s| {
        m.max(s.gradient.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs())))
    });
    assert!(inv.max_residual < 1e-13, "{}", inv.max_residual);
    // centred on the swimmer, the flow moves it the same way from every start position
    let shifted = Pose::new(start.x + 5.0, start.y - 3.0, start.theta);
    let other = inverse_flow(
        &elastic,
        &gait,
        shifted,
        t_end,
        40,
        &OdeOptions::with_tolerances(1e-12, 1e-15),
    )
    .unwrap();
    for (a, b) in inv.samples.iter().zip(&other.samples) {
        assert!((b.pose.x - a.pose.x - 5.0).abs() < 1e-9 && (b.pose.y - a.pose.y + 3.0).abs() < 1e-9);
        assert!((b.pose.theta - a.pose.theta).abs() < 1e-9);
        let dg = (0..4)
            .map(|k| (b.gradient[k / 2][k % 2] - a.gradient[k / 2][k % 2]).abs())
            .fold(0.0, f64::max);
        assert!(dg < 1e-9, "{dg}");
    }
    let flow = LeastNormFlow::new(&elastic, &gait, start.theta, t_end).unwrap();
    // the quadrature's heading is the integrated one
    for s in &inv.samples {
        assert!((flow.heading(s.t).unwrap() - s.pose.theta).abs() < 1e-10, "t {}", s.t);
    }
    let error = |rtol: f64| {
        let run = passive_swim(
            &elastic,
            &flow,
            start,
            gait.shape(0.0).into(),
            t_end,
            40,
            &OdeOptions::with_tolerances(rtol, rtol * 1e-3),
        )
        .unwrap();
        let mut shape = 0.0f64;
        let mut pose = 0.0f64;
        for (p, s) in run.samples.iter().zip(&inv.samples) {
            assert_eq!(p.t, s.t);
            let want: [f64; 2] = gait.shape(p.t).into();
            shape = shape
                .max((p.shape[0] - want[0]).abs())
                .max((p.shape[1] - want[1]).abs());
            pose = pose.max((p.pose.theta - s.pose.theta).abs());
        }
        (shape, pose)
    };
    let coarse = error(1e-7);
    let fine = error(1e-11);
    eprintln!(
        "inverse flow: max |Γ| {strain:.3}, max residual {:.2e}; forward check shape/heading error {:.2e}/{:.2e} (rtol 1e-7), {:.2e}/{:.2e} (rtol 1e-11)",
        inv.max_residual, coarse.0, coarse.1, fine.0, fine.1
    );
    // The passive motion amplifies errors along the gait (a deviation in heading turns the
    // strain the body feels): over two periods the error is about 1e4 rtol (measured: 1.2e-3
    // at rtol 1e-7, 1.8e-7 at rtol 1e-11). The check is that it is the integration's error —
    // proportional to rtol, falling by more than 1e3 when rtol falls by 1e4 — and small.
    assert!(
        fine.0 < 1e-3 * coarse.0 && fine.1 < 1e-3 * coarse.1,
        "{fine:?} vs {coarse:?}"
    );
    assert!(fine.0 < 1e-6 && fine.1 < 1e-6, "{fine:?}");
    // the flow really drives the swimmer: without it the springs relax it to rest
    let still = passive_swim(
        &elastic,
        &locomech::analysis::swim::LinearFlow::STILL,
        start,
        gait.shape(0.0).into(),
        t_end,
        4,
        &OdeOptions::with_tolerances(1e-10, 1e-13),
    )
    .unwrap();
    let last = still.samples.last().unwrap().shape;
    assert!((last[0] - 0.0).abs() < 0.1 && (last[1] - 0.3).abs() < 0.1, "{last:?}");
}

/// A swimmer relaxing in still fluid: `M ḃ = −K (b − b_rest)` conserves nothing and dissipates
/// the spring energy at the power `ḃᵀ M ḃ`: `d/dt ½ Σ k (b − b_rest)² = −ḃᵀ M ḃ`.
#[test]
fn relaxing_in_still_fluid_dissipates_the_spring_energy_at_the_drag_power() {
    let elastic = ElasticSwimmer::new(purcell(), [0.5, 0.9], [0.0, 0.3]).unwrap();
    let pose = Pose::new(0.1, 0.2, 0.3);
    for b in [[1.0, -0.4], [0.3, 1.2], [-0.7, -0.7]] {
        let (_, bd) = elastic.velocities(b, &pose, [0.0; 2], [[0.0; 2]; 2]).unwrap();
        let spring = elastic.spring_load(&b);
        let de = spring[0] * bd[0] + spring[1] * bd[1];
        let power = elastic.chain().power(b, bd).unwrap();
        assert!((de + power).abs() < 1e-14 * power, "{de} vs {power}");
    }
}

/// Where no flow exists: a strain cannot bend a straight swimmer (rank 0), nor, generically, set
/// five joint torques with its two components; a gait that needs either is a typed error naming
/// the time and shape. Bad stiffnesses and starts are typed errors.
#[test]
fn impossible_gaits_and_bad_input_are_typed_errors() {
    let elastic = ElasticSwimmer::uniform(purcell(), 1.0).unwrap();
    let e = elastic
        .least_norm_gradient([0.0; 2], [0.1, 0.2], &Pose::identity())
        .unwrap_err();
    assert!(matches!(e, InverseFlowError::Unreachable { rank: 0, .. }), "{e}");
    // at any heading (the strain's torques there are round-off, not a direction)
    let e = elastic
        .least_norm_gradient([0.0; 2], [0.2, 0.3], &Pose::new(1.0, 2.0, 0.4))
        .unwrap_err();
    assert!(matches!(e, InverseFlowError::Unreachable { rank: 0, .. }), "{e}");
    // held straight at rest, nothing is needed: the zero flow
    let z = elastic
        .least_norm_gradient([0.0; 2], [0.0; 2], &Pose::identity())
        .unwrap();
    assert_eq!(z.gradient, [[0.0; 2]; 2]);
    // a gait through the straight shape (b(s) = B cos(s − φ) passes through 0 at s = π/2)
    let through = FourierGait::harmonic([0.0; 2], [1.0, 1.0], [0.0, 0.0], 1.0).unwrap();
    let o = OdeOptions::with_tolerances(1e-10, 1e-13);
    let e = inverse_flow(&elastic, &through, Pose::identity(), PI, 8, &o).unwrap_err();
    eprintln!("{e}");
    assert!(matches!(e, InverseFlowError::Unreachable { .. }), "{e}");
    // five joints, two strain components
    let link = ViscousLink {
        length: 1.0 / 6.0,
        drag: Drag::with_ratio(2.0).unwrap(),
    };
    let six = ViscousChain::<5>::from_links(vec![link; 6], BodyFrame::Middle).unwrap();
    let six = ElasticSwimmer::uniform(six, 0.01).unwrap();
    let wave = FourierGait::harmonic([0.0; 5], [0.6; 5], [0.0, 1.0, 2.0, 3.0, 4.0], 1.0).unwrap();
    let e = inverse_flow(&six, &wave, Pose::identity(), 1.0, 4, &o).unwrap_err();
    eprintln!("{e}");
    assert!(
        matches!(e, InverseFlowError::Unreachable { t: Some(_), rank: 2, residual, .. } if residual > 1e-3),
        "{e}"
    );
    assert!(ElasticSwimmer::uniform(purcell(), 0.0).is_err());
    assert!(ElasticSwimmer::uniform(purcell(), -1.0).is_err());
    assert!(ElasticSwimmer::new(purcell(), [1.0, f64::INFINITY], [0.0; 2]).is_err());
    assert!(ElasticSwimmer::new(purcell(), [1.0, 1.0], [f64::NAN, 0.0]).is_err());
    let gait = bent_gait();
    for (start, t, n) in [
        (Pose::new(f64::NAN, 0.0, 0.0), 1.0, 4),
        (Pose::identity(), 0.0, 4),
        (Pose::identity(), f64::NAN, 4),
        (Pose::identity(), 1.0, 0),
    ] {
        let e = inverse_flow(&elastic, &gait, start, t, n, &o).unwrap_err();
        assert!(matches!(e, InverseFlowError::Parameter(_)), "{e}");
        let e = passive_swim(
            &elastic,
            &locomech::analysis::swim::LinearFlow::STILL,
            start,
            [0.0; 2],
            t,
            n,
            &o,
        )
        .unwrap_err();
        assert!(matches!(e, InverseFlowError::Parameter(_)), "{e}");
    }
    assert!(
        elastic
            .least_norm_gradient([1.0, 1.0], [f64::NAN, 0.0], &Pose::identity())
            .is_err()
    );
    // the inverse flow outside its interval is NaN, which a passive swim reports
    let flow = LeastNormFlow::new(&elastic, &gait, 0.0, 1.0).unwrap();
    assert!(flow.heading(2.0).is_err());
    assert!(passive_swim(&elastic, &flow, Pose::identity(), gait.shape(0.0).into(), 2.0, 4, &o).is_err());
}
