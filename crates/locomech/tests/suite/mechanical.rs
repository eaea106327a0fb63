//! Mechanical systems described as data: the general Lagrange–d'Alembert system against the
//! paper's beanies (same equations, same motion), the Chaplygin sleigh's closed-form solution,
//! energy and momentum conservation, the dampers' energy balance, and bad descriptions.

use locomech::dynamics::ConstrainedLagrangian;
use locomech::ode::OdeOptions;
use locomech::system::beanie::{
    BeanieParams, Beanies, DriveLaw, PlatformDrive, PlatformLaw, Request, SimulationError, simulate_one, simulate_two,
};
use locomech::system::mechanical::{KnifeEdge, Mechanical, MechanicalError, RevoluteJoint, RigidBody, simulate};
use nalgebra::{SMatrix, SVector};

fn body(name: &str, mass: f64, inertia: f64, com: [f64; 2]) -> RigidBody {
    RigidBody {
        name: name.into(),
        mass,
        inertia,
        center_of_mass: com,
    }
}

fn rotor_joint(parent: usize, k: f64, damping: f64) -> RevoluteJoint {
    RevoluteJoint {
        parent,
        child: parent + 1,
        at_parent: [0.0, 0.0],
        at_child: [0.0, 0.0],
        stiffness: k,
        rest_angle: 0.0,
        damping,
    }
}

/// Beanies as bodies: a cart carrying half the mass with the body inertia C, a rotor with the
/// other half and inertia B on a spring at the centre of mass, the knife edge a behind it.
fn as_bodies(beanies: &[BeanieParams], damping: f64) -> (Vec<RigidBody>, Vec<RevoluteJoint>, Vec<KnifeEdge>) {
    let (mut bodies, mut joints, mut edges) = (vec![], vec![], vec![]);
    for (i, p) in beanies.iter().enumerate() {
        bodies.push(body(&format!("cart{i}"), 0.5 * p.m, p.c, [0.0, 0.0]));
        bodies.push(body(&format!("rotor{i}"), 0.5 * p.m, p.b, [0.0, 0.0]));
        joints.push(rotor_joint(2 * i, p.k, damping));
        edges.push(KnifeEdge {
            body: 2 * i,
            point: [-p.a, 0.0],
            angle: 0.0,
        });
    }
    (bodies, joints, edges)
}

fn beanie_as_mechanical(p: BeanieParams, mm: f64, damping: f64) -> Mechanical<6, 1> {
    let (b, j, e) = as_bodies(&[p], damping);
    Mechanical::new(b, j, e, Some(mm)).unwrap()
}

fn params() -> BeanieParams {
    BeanieParams::new(1.4, 0.7, 1.2, 2.0, 0.8).unwrap()
}

fn request<const N: usize>(q0: SVector<f64, N>, qd0: SVector<f64, N>, t_end: f64, n: usize, rtol: f64) -> Request<N> {
    Request {
        q0,
        q_dot0: qd0,
        t_end,
        times: locomech::ode::linspace(0.0, t_end, n + 1),
        ode: OdeOptions::with_tolerances(rtol, rtol * 1e-2),
    }
}

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs())),
        "{what}: {a} vs {b}"
    );
}

#[test]
fn the_beanie_as_bodies_has_the_beanies_equations() {
    let p = params();
    let (mech, bean) = (beanie_as_mechanical(p, 2.3, 0.0), Beanies::new([p], 2.3).unwrap());
    for k in 0..20 {
        let f = |i: usize| (0.37 * (k * 6 + i) as f64).sin() * 2.0;
        let q = SVector::<f64, 6>::from_fn(|i, _| f(i));
        let qd = SVector::<f64, 6>::from_fn(|i, _| f(i + 7));
        let (m1, m2) = (
            mech.mass_matrix(&q),
            ConstrainedLagrangian::<6, 1>::mass_matrix(&bean, &q),
        );
        assert!((m1 - m2).amax() < 1e-14, "mass matrix {m1} {m2}");
        let (w1, w2): (SMatrix<f64, 1, 6>, SMatrix<f64, 1, 6>) = (mech.constraints(&q), bean.constraints(&q));
        assert!((w1 - w2).amax() < 1e-14, "constraints");
        assert!((mech.constraint_drift(&q, &qd) - bean.constraint_drift(&q, &qd)).amax() < 1e-13);
        assert!(
            (mech.potential_gradient(&q) - ConstrainedLagrangian::<6, 1>::potential_gradient(&bean, &q)).amax() < 1e-14
        );
        assert!(
            mech.velocity_terms(&q, &qd).amax() < 1e-14,
            "a beanie's mass matrix is constant"
        );
        let (j1, j2) = (mech.momenta(0, &q, &qd).unwrap(), bean.momenta(0, &q, &qd).unwrap());
        for (a, b) in [
            (j1.j_lt, j2.j_lt),
            (j1.j_rw, j2.j_rw),
            (j1.j_x, j2.j_x),
            (j1.j_y, j2.j_y),
        ] {
            close(a, b, 1e-14, "momenta");
        }
    }
}

#[test]
fn the_beanie_as_bodies_moves_like_the_beanie() {
    let p = params();
    let mech = beanie_as_mechanical(p, 2.3, 0.0);
    let bean = Beanies::new([p], 2.3).unwrap();
    let q0 = SVector::<f64, 6>::new(0.0, 0.0, 0.3, 1.2, 0.0, 0.0);
    // moving and turning, ẏ from the wheel constraint −ẋ sin θ + ẏ cos θ − a θ̇ = 0
    let (s, c) = 0.3f64.sin_cos();
    let (xd, thd) = (0.3, 0.5);
    let qd0 = SVector::<f64, 6>::new(xd, (xd * s + 0.8 * thd) / c, thd, 0.0, 0.1, -0.3);
    let r = request(q0, qd0, 40.0, 80, 1e-11);
    let a = simulate::<6, 1, 7, 5, 12>(&mech, None, &r, &mut |_| {}).unwrap();
    let b = simulate_one(&bean, &PlatformLaw::Passive, &r).unwrap();
    for (x, y) in a.samples.iter().zip(&b.samples) {
        for (u, v) in x.state.iter().zip(&y.state) {
            close(*u, *v, 1e-8, "passive state");
        }
        close(x.momenta[0].j_lt, y.momenta[0].j_lt, 1e-8, "J_LT");
    }
    // driven, by the position law that follows the beanie's heading
    let drive = mech.drive(DriveLaw::RotatedSine, 0.8, 1.7, 0).unwrap();
    let law = PlatformLaw::Driven(PlatformDrive::<1>::new(DriveLaw::RotatedSine, 0.8, 1.7, 0).unwrap());
    let r = request(
        SVector::<f64, 6>::new(0.0, 0.0, 0.0, 0.4, 0.0, 0.0),
        SVector::zeros(),
        30.0,
        60,
        1e-11,
    );
    let a = simulate::<6, 1, 7, 5, 12>(&mech, Some(&drive), &r, &mut |_| {}).unwrap();
    let b = simulate_one(&bean, &law, &r).unwrap();
    for (x, y) in a.samples.iter().zip(&b.samples) {
        for (u, v) in x.state.iter().zip(&y.state) {
            close(*u, *v, 1e-8, "driven state");
        }
    }
}

#[test]
fn two_beanies_as_bodies_move_like_two_beanies() {
    let ps = [params(), BeanieParams::new(0.9, 1.3, 0.6, 1.5, 1.1).unwrap()];
    let (b, j, e) = as_bodies(&ps, 0.0);
    let mech = Mechanical::<10, 2>::new(b, j, e, Some(1.7)).unwrap();
    let bean = Beanies::new(ps, 1.7).unwrap();
    let mut q0 = SVector::<f64, 10>::zeros();
    q0[3] = 1.0;
    q0[4] = 2.0;
    q0[6] = 0.7;
    q0[7] = -0.5;
    let r = request(q0, SVector::zeros(), 30.0, 60, 1e-11);
    let x = simulate::<10, 2, 12, 10, 20>(&mech, None, &r, &mut |_| {}).unwrap();
    let y = simulate_two(&bean, &PlatformLaw::Passive, &r).unwrap();
    for (u, v) in x.samples.iter().zip(&y.samples) {
        for (a, b) in u.state.iter().zip(&v.state) {
            close(*a, *b, 1e-8, "two-beanie state");
        }
        assert_eq!(u.momenta.len(), 2);
    }
}

/// The Chaplygin sleigh on fixed ground: `v̇ = a ω²`, `ω̇ = −(m a / J) v ω` with `J = I + m a²`,
/// so with `c² = 2E/m`, `v(t) = c tanh(a m c t / J + atanh(v0 / c))` and `J ω² = m (c² − v²)`:
/// the sleigh straightens out and moves on a line at speed `c`.
#[test]
fn the_chaplygin_sleigh_follows_its_closed_form_and_straightens_out() {
    let (m, inertia, a) = (1.3, 0.4, 0.6);
    let sleigh = Mechanical::<3, 1>::new(
        vec![body("sleigh", m, inertia, [0.0, 0.0])],
        vec![],
        vec![KnifeEdge {
            body: 0,
            point: [-a, 0.0],
            angle: 0.0,
        }],
        None,
    )
    .unwrap();
    let (v0, w0) = (0.2, 1.5);
    // at θ = 0 the constraint −ẋ sin θ + ẏ cos θ − a θ̇ = 0 gives ẏ = a ω
    let r = request(
        SVector::zeros(),
        SVector::<f64, 3>::new(v0, a * w0, w0),
        60.0,
        120,
        1e-12,
    );
    let out = simulate::<3, 1, 4, 2, 6>(&sleigh, None, &r, &mut |_| {}).unwrap();
    let jj = inertia + m * a * a;
    let e = 0.5 * m * (v0 * v0 + a * a * w0 * w0) + 0.5 * inertia * w0 * w0;
    let c = (2.0 * e / m).sqrt();
    for s in &out.samples {
        let (th, xd, yd, w) = (s.state[2], s.state[3], s.state[4], s.state[5]);
        let v = xd * th.cos() + yd * th.sin();
        let v_exact = c * (a * m * c * s.t / jj + (v0 / c).atanh()).tanh();
        close(v, v_exact, 1e-8, &format!("forward speed at t = {}", s.t));
        close(jj * w * w, m * (c * c - v * v), 1e-8, "angular speed");
        close(s.energy, e, 1e-10, "energy");
        close(s.momenta[0].j_lt, m * v, 1e-8, "J_LT is m v");
    }
    let last = out.samples.last().unwrap();
    assert!(last.state[5].abs() < 1e-6 * w0, "ω → 0: {}", last.state[5]);
}

/// Two bodies jointed off their centres of mass, three knife edges, a free platform: the mass
/// matrix depends on the joint angle, so the velocity terms are exercised; energy and the total
/// linear momentum are conserved.
#[test]
fn an_articulated_system_conserves_energy_and_linear_momentum() {
    let bodies = vec![
        body("front", 1.2, 0.3, [0.1, 0.05]),
        body("back", 0.8, 0.2, [-0.2, 0.0]),
        body("arm", 0.3, 0.05, [0.25, 0.0]),
    ];
    let joints = vec![
        RevoluteJoint {
            parent: 0,
            child: 1,
            at_parent: [-0.4, 0.0],
            at_child: [0.3, 0.0],
            stiffness: 1.5,
            rest_angle: 0.2,
            damping: 0.0,
        },
        RevoluteJoint {
            parent: 0,
            child: 2,
            at_parent: [0.2, 0.1],
            at_child: [0.0, 0.0],
            stiffness: 0.7,
            rest_angle: 0.0,
            damping: 0.0,
        },
    ];
    let edges = vec![
        KnifeEdge {
            body: 0,
            point: [0.3, 0.0],
            angle: 0.1,
        },
        KnifeEdge {
            body: 1,
            point: [-0.3, 0.0],
            angle: 0.0,
        },
    ];
    let sys = Mechanical::<7, 2>::new(bodies, joints, edges, Some(2.0)).unwrap();
    assert_eq!(
        sys.coordinate_names(),
        ["front.x", "front.y", "front.theta", "back.phi", "arm.phi", "xp", "yp"]
    );
    // start at rest with wound springs (rest is consistent with any constraint)
    let q0 = SVector::<f64, 7>::from_column_slice(&[0.0, 0.0, 0.3, 1.0, -0.8, 0.0, 0.0]);
    let r = request(q0, SVector::zeros(), 30.0, 60, 1e-12);
    let out = simulate::<7, 2, 9, 7, 14>(&sys, None, &r, &mut |_| {}).unwrap();
    let e0 = out.samples[0].energy;
    let moved = out
        .samples
        .iter()
        .map(|s| s.state[0].abs() + s.state[1].abs())
        .fold(0.0, f64::max);
    assert!(moved > 1e-3, "the system moves: {moved}");
    for s in &out.samples {
        close(s.energy, e0, 1e-9, "energy");
        let (q, qd) = (
            SVector::<f64, 7>::from_column_slice(&s.state[..7]),
            SVector::<f64, 7>::from_column_slice(&s.state[7..]),
        );
        let p = sys.linear_momentum(&q, &qd);
        assert!(
            p[0].abs() < 1e-9 && p[1].abs() < 1e-9,
            "linear momentum {p:?} at t = {}",
            s.t
        );
        assert!((sys.constraints(&q) * qd).amax() < 1e-10);
    }
}

/// The velocity terms by a second-order dual number equal the generic engine's default (from
/// the mass matrix by automatic differentiation).
#[test]
fn velocity_terms_match_the_engine_default() {
    struct Plain<'a>(&'a Mechanical<7, 2>);
    impl ConstrainedLagrangian<7, 2> for Plain<'_> {
        fn mass_matrix<T: locomech::Scalar>(&self, q: &SVector<T, 7>) -> SMatrix<T, 7, 7> {
            self.0.mass_matrix(q)
        }
        fn potential<T: locomech::Scalar>(&self, q: &SVector<T, 7>) -> T {
            self.0.potential(q)
        }
        fn constraints<T: locomech::Scalar>(&self, q: &SVector<T, 7>) -> SMatrix<T, 2, 7> {
            self.0.constraints(q)
        }
    }
    let bodies = vec![
        body("a", 1.0, 0.1, [0.2, -0.1]),
        body("b", 0.5, 0.3, [0.1, 0.3]),
        body("c", 0.7, 0.2, [-0.1, 0.0]),
    ];
    let j = |parent, child| RevoluteJoint {
        parent,
        child,
        at_parent: [0.5, 0.2],
        at_child: [-0.3, 0.1],
        stiffness: 1.0,
        rest_angle: 0.3,
        damping: 0.0,
    };
    let e = |body| KnifeEdge {
        body,
        point: [0.1, 0.2],
        angle: 0.4,
    };
    let sys = Mechanical::<7, 2>::new(bodies, vec![j(0, 1), j(1, 2)], vec![e(0), e(2)], Some(1.0)).unwrap();
    for k in 0..10 {
        let f = |i: usize| (0.71 * (k * 7 + i) as f64 + 0.2).sin() * 1.7;
        let q = SVector::<f64, 7>::from_fn(|i, _| f(i));
        let qd = SVector::<f64, 7>::from_fn(|i, _| f(i + 11));
        let ours = sys.velocity_terms(&q, &qd);
        let generic = Plain(&sys).velocity_terms(&q, &qd);
        assert!(
            (ours - generic).amax() < 1e-12 * (1.0 + generic.amax()),
            "{ours} vs {generic}"
        );
        let g = Plain(&sys).potential_gradient(&q);
        assert!((sys.potential_gradient(&q) - g).amax() < 1e-13);
    }
}

/// A beanie with a damper on its rotor joint loses energy at the rate `c φ̇²`: over a run, the
/// energy drop equals the dissipated work (Simpson's rule on fine samples).
#[test]
fn a_damped_beanie_loses_energy_at_the_rate_c_phi_dot_squared() {
    let damping = 0.15;
    let sys = beanie_as_mechanical(params(), 2.3, damping);
    let n = 4000;
    let r = request(
        SVector::<f64, 6>::new(0.0, 0.0, 0.0, 1.5, 0.0, 0.0),
        SVector::zeros(),
        20.0,
        n,
        1e-12,
    );
    let out = simulate::<6, 1, 7, 5, 12>(&sys, None, &r, &mut |_| {}).unwrap();
    let h = 20.0 / n as f64;
    let power: Vec<f64> = out
        .samples
        .iter()
        .map(|s| sys.dissipation(&SVector::<f64, 6>::from_column_slice(&s.state[6..])))
        .collect();
    assert!((power[0]).abs() < 1e-15, "at rest at first");
    let mut work = 0.0;
    for k in (0..n).step_by(2) {
        work += h / 3.0 * (power[k] + 4.0 * power[k + 1] + power[k + 2]);
    }
    let drop = out.samples[0].energy - out.samples[n].energy;
    assert!(drop > 0.1, "energy is lost: {drop}");
    close(drop, work, 1e-7, "energy drop vs dissipated work");
    // and the rate at one instant, by finite differences of the energy
    let k = n / 2;
    let rate = (out.samples[k + 1].energy - out.samples[k - 1].energy) / (2.0 * h);
    close(-rate, power[k], 1e-4, "instantaneous rate");
}

#[test]
fn bad_descriptions_are_typed_errors() {
    let ok = || body("a", 1.0, 0.1, [0.0, 0.0]);
    let edge = |b| KnifeEdge {
        body: b,
        point: [0.0, 0.0],
        angle: 0.0,
    };
    let e = Mechanical::<3, 1>::new(vec![body("a", -1.0, 0.1, [0.0, 0.0])], vec![], vec![edge(0)], None).unwrap_err();
    assert!(
        matches!(e, MechanicalError::Parameter(ref p) if p.name == "a.mass"),
        "{e}"
    );
    let e = Mechanical::<3, 1>::new(vec![ok()], vec![], vec![edge(3)], None).unwrap_err();
    assert!(
        matches!(
            e,
            MechanicalError::NoSuchBody {
                index: 3,
                bodies: 1,
                ..
            }
        ),
        "{e}"
    );
    let e = Mechanical::<4, 1>::new(vec![ok(), ok()], vec![rotor_joint(1, 1.0, 0.0)], vec![edge(0)], None).unwrap_err();
    assert!(matches!(e, MechanicalError::NoSuchBody { index: 2, .. }), "{e}");
    let mut back = rotor_joint(0, 1.0, 0.0);
    (back.parent, back.child) = (1, 0);
    let e = Mechanical::<4, 1>::new(vec![ok(), ok()], vec![back], vec![edge(0)], None).unwrap_err();
    assert!(matches!(e, MechanicalError::Tree { joint: 0, .. }), "{e}");
    let e = Mechanical::<3, 1>::new(vec![ok()], vec![], vec![edge(0)], Some(1.0)).unwrap_err();
    assert!(matches!(e, MechanicalError::Size { coordinates: 5, .. }), "{e}");
    let e = Mechanical::<3, 1>::new(vec![ok()], vec![], vec![edge(0)], Some(f64::NAN)).unwrap_err();
    assert!(
        matches!(e, MechanicalError::Size { .. } | MechanicalError::Parameter(_)),
        "{e}"
    );
    let e = Mechanical::<5, 1>::new(vec![ok()], vec![], vec![edge(0)], Some(f64::NAN)).unwrap_err();
    assert!(
        matches!(e, MechanicalError::Parameter(ref p) if p.name == "platform mass"),
        "{e}"
    );
    // a drive needs a platform and a root leader
    let sleigh = Mechanical::<3, 1>::new(vec![ok()], vec![], vec![edge(0)], None).unwrap();
    assert!(sleigh.drive(DriveLaw::RotatedSine, 1.0, 1.0, 0).is_err());
    let beanie = beanie_as_mechanical(params(), 1.0, 0.0);
    assert!(
        beanie.drive(DriveLaw::RotatedSine, 1.0, 1.0, 1).is_err(),
        "the rotor's heading is no coordinate"
    );
    // an initial velocity across a knife edge names it
    let r = request(SVector::zeros(), SVector::<f64, 3>::new(0.0, 1.0, 0.0), 1.0, 2, 1e-9);
    let e = simulate::<3, 1, 4, 2, 6>(&sleigh, None, &r, &mut |_| {}).unwrap_err();
    assert!(
        matches!(e, SimulationError::KnifeEdgeViolation { edge: 1, ref body, .. } if body == "a"),
        "{e}"
    );
}

/// A larger engine than the description needs: the inert coordinates stay at rest and the
/// motion is the same.
#[test]
fn inert_coordinates_change_nothing() {
    let p = params();
    let (b, j, e) = as_bodies(&[p], 0.0);
    let big = Mechanical::<9, 1>::new(b, j, e, Some(2.3)).unwrap();
    assert_eq!(big.coordinate_indices(), [0, 1, 2, 3, 7, 8]);
    let small = beanie_as_mechanical(p, 2.3, 0.0);
    let q_small = SVector::<f64, 6>::new(0.0, 0.0, 0.2, 1.0, 0.0, 0.0);
    let mut q_big = SVector::<f64, 9>::zeros();
    for (k, &i) in big.coordinate_indices().iter().enumerate() {
        q_big[i] = q_small[k];
    }
    let a = simulate::<6, 1, 7, 5, 12>(
        &small,
        None,
        &request(q_small, SVector::zeros(), 10.0, 20, 1e-11),
        &mut |_| {},
    )
    .unwrap();
    let b = simulate::<9, 1, 10, 8, 18>(
        &big,
        None,
        &request(q_big, SVector::zeros(), 10.0, 20, 1e-11),
        &mut |_| {},
    )
    .unwrap();
    for (x, y) in a.samples.iter().zip(&b.samples) {
        for (k, &i) in big.coordinate_indices().iter().enumerate() {
            close(x.state[k], y.state[i], 1e-9, "inert padding");
        }
        assert!(y.state[4..7].iter().chain(&y.state[13..16]).all(|v| *v == 0.0));
    }
}
