//! The Lagrange–d'Alembert engine: the small dense solver, automatic-differentiation defaults
//! against closed forms, and a second, independent system — the three-link robot on a free
//! platform with its joints servoed — whose dynamics must reproduce the mechanical connection
//! and conserve momentum.

use locomech::Scalar;
use locomech::connection::LocalConnection;
use locomech::dynamics::{ConstrainedLagrangian, Dynamics, Free, ServoLaw, kkt};
use locomech::ode::{OdeOptions, Sampler, integrate};
use locomech::system::RigidBodies;
use locomech::system::beanie::{BeanieParams, Beanies};
use locomech::system::platform::OnPlatform;
use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
use nalgebra::{SMatrix, SVector};

#[test]
fn small_solver_agrees_with_nalgebra_and_detects_singular_systems() {
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    for _ in 0..200 {
        let a = SMatrix::<f64, 7, 7>::from_fn(|_, _| rnd());
        let b = SVector::<f64, 7>::from_fn(|_, _| rnd());
        let x = kkt::solve(a, b).unwrap();
        let y = a.lu().solve(&b).unwrap();
        let cond = a.norm() * a.try_inverse().unwrap().norm();
        assert!((x - y).norm() <= 1e-13 * cond * y.norm().max(1.0), "{}", (x - y).norm());
    }
    let mut s = SMatrix::<f64, 5, 5>::identity();
    s.set_row(3, &s.row(1).clone_owned());
    assert!(kkt::solve(s, SVector::repeat(1.0)).is_none());
    assert!(kkt::solve(SMatrix::<f64, 3, 3>::zeros(), SVector::repeat(1.0)).is_none());
}

/// A wrapper that forwards only the required methods, so the engine uses its AD defaults.
struct AdOnly<'a>(&'a Beanies<1>);
impl ConstrainedLagrangian<6, 1> for AdOnly<'_> {
    fn mass_matrix<T: Scalar>(&self, q: &SVector<T, 6>) -> SMatrix<T, 6, 6> {
        self.0.mass_matrix(q)
    }
    fn potential<T: Scalar>(&self, q: &SVector<T, 6>) -> T {
        self.0.potential(q)
    }
    fn constraints<T: Scalar>(&self, q: &SVector<T, 6>) -> SMatrix<T, 1, 6> {
        self.0.constraints(q)
    }
}

#[test]
fn closed_forms_of_the_beanie_equal_the_automatic_derivatives() {
    let p = BeanieParams::new(1.3, 0.6, 0.9, 2.1, 0.7).unwrap();
    let sys = Beanies::new([p], 2.5).unwrap();
    let ad = AdOnly(&sys);
    for k in 0..20 {
        let f = k as f64;
        let q = SVector::<f64, 6>::from_column_slice(&[0.3 * f, -0.2, 0.37 * f - 2.0, 0.1 * f - 1.0, 0.5, -0.4]);
        let qd = SVector::<f64, 6>::from_column_slice(&[0.4, -0.3 + 0.05 * f, 0.8, -1.1, 0.2 * f, 0.3]);
        assert!((sys.potential_gradient(&q) - ad.potential_gradient(&q)).norm() < 1e-14);
        assert!((sys.velocity_terms(&q, &qd) - ad.velocity_terms(&q, &qd)).norm() < 1e-14);
        assert!((sys.constraint_drift(&q, &qd) - ad.constraint_drift(&q, &qd)).norm() < 1e-14);
    }
}

/// The three-link robot on a free platform as a Lagrangian system:
/// `q = (x_p, y_p, x, y, θ, α1, α2)`, three wheel constraints (relative velocities), kinetic
/// energy with inertial velocities. Its joints are servoed.
struct SnakeOnPlatform {
    chain: WheeledChain,
    ml: f64,
    j: f64,
    mp: f64,
}

impl SnakeOnPlatform {
    /// World-frame velocity of link `i` relative to the platform, and its angular velocity, as
    /// linear maps of `q̇` (rows of the body Jacobian).
    fn jacobians<T: Scalar>(&self, q: &SVector<T, 7>) -> [(SMatrix<T, 2, 7>, SMatrix<T, 1, 7>, SVector<T, 2>); 3] {
        let b = SVector::<T, 2>::new(q[5], q[6]);
        let bodies = self.chain.bodies(&b);
        let (s, c) = q[4].sin_cos();
        let r = SMatrix::<T, 2, 2>::new(c, -s, s, c);
        bodies.map(|body| {
            let mut jv = SMatrix::<T, 2, 7>::zeros();
            jv[(0, 2)] = T::one();
            jv[(1, 3)] = T::one();
            // θ̇: d/dθ [Rot(θ) p] = Rot(θ) perp(p)
            let perp = r * SVector::<T, 2>::new(-body.position[1], body.position[0]);
            jv[(0, 4)] = perp[0];
            jv[(1, 4)] = perp[1];
            let dp = r * body.d_position;
            for k in 0..2 {
                jv[(0, 5 + k)] = dp[(0, k)];
                jv[(1, 5 + k)] = dp[(1, k)];
            }
            let mut jw = SMatrix::<T, 1, 7>::zeros();
            jw[(0, 4)] = T::one();
            jw[(0, 5)] = T::cst(body.d_heading[0]);
            jw[(0, 6)] = T::cst(body.d_heading[1]);
            let (sh, ch) = (q[4] + body.heading).sin_cos();
            (jv, jw, SVector::<T, 2>::new(-sh, ch))
        })
    }
}

impl ConstrainedLagrangian<7, 3> for SnakeOnPlatform {
    fn mass_matrix<T: Scalar>(&self, q: &SVector<T, 7>) -> SMatrix<T, 7, 7> {
        let mut m = SMatrix::<T, 7, 7>::zeros();
        let mut jp = SMatrix::<T, 2, 7>::zeros();
        jp[(0, 0)] = T::one();
        jp[(1, 1)] = T::one();
        m += jp.transpose() * jp * T::cst(self.mp);
        for (jv, jw, _) in self.jacobians(q) {
            let v = jp + jv; // inertial velocity of the link centre
            m += v.transpose() * v * T::cst(self.ml) + jw.transpose() * jw * T::cst(self.j);
        }
        m
    }
    fn potential<T: Scalar>(&self, _q: &SVector<T, 7>) -> T {
        T::zero()
    }
    fn constraints<T: Scalar>(&self, q: &SVector<T, 7>) -> SMatrix<T, 3, 7> {
        let mut w = SMatrix::<T, 3, 7>::zeros();
        for (i, (jv, _, n)) in self.jacobians(q).iter().enumerate() {
            w.set_row(i, &(n.transpose() * jv));
        }
        w
    }
}

/// `α1 = B cos ωt`, `α2 = B cos(ωt − φ)` (a centred `B1 = B2` gait, which crosses α1 = α2
/// removably — here the shapes stay off the line for the times sampled).
struct Gait {
    b: f64,
    w: f64,
    phi: f64,
}

impl Gait {
    fn shape(&self, t: f64) -> [f64; 2] {
        [
            0.9 + self.b * (self.w * t).cos(),
            -0.6 + self.b * (self.w * t - self.phi).cos(),
        ]
    }
    fn rate(&self, t: f64) -> [f64; 2] {
        [
            -self.b * self.w * (self.w * t).sin(),
            -self.b * self.w * (self.w * t - self.phi).sin(),
        ]
    }
}

impl ServoLaw<7, 2> for Gait {
    fn velocities(&self, t: f64, _q: &SVector<f64, 7>, _qd: &SVector<f64, 7>) -> SVector<f64, 2> {
        SVector::from(self.rate(t))
    }
    fn accelerations(
        &self,
        t: f64,
        _q: &SVector<f64, 7>,
        _qd: &SVector<f64, 7>,
    ) -> (SMatrix<f64, 2, 7>, SVector<f64, 2>) {
        let w2 = self.w * self.w;
        (
            SMatrix::zeros(),
            SVector::<f64, 2>::new(
                -self.b * w2 * (self.w * t).cos(),
                -self.b * w2 * (self.w * t - self.phi).cos(),
            ),
        )
    }
    fn positions(&self, t: f64, _q: &SVector<f64, 7>) -> Option<SVector<f64, 2>> {
        Some(SVector::from(self.shape(t)))
    }
}

#[test]
fn servoed_snake_on_a_free_platform_reproduces_the_mechanical_connection() {
    // The Lagrangian's mass matrix contains the link inertia J; the mechanical connection does
    // not: the platform must move as A_ext says for every J (and for J = 0).
    for j in [0.0, 0.1, 7.0] {
        servoed_snake(j);
    }
}

fn servoed_snake(j: f64) {
    let chain = WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap();
    let (ml, mp) = (1.0, 1.5);
    let sys = SnakeOnPlatform {
        chain: chain.clone(),
        ml,
        j,
        mp,
    };
    let gait = Gait {
        b: 0.25,
        w: 1.3,
        phi: 1.2,
    };
    let dynamics: Dynamics<'_, SnakeOnPlatform, Gait, 7, 3, 2, 8> = Dynamics::new(&sys, &gait);
    // from rest: q̇ consistent with the constraints, platform and robot at rest
    let b0 = gait.shape(0.0);
    let bd0 = gait.rate(0.0);
    let a_int = chain.connection_at(b0).unwrap();
    let xi = -(a_int * SVector::<f64, 2>::from(bd0));
    // the platform model, with a different J on purpose
    let platform = OnPlatform::wheeled_chain(chain.clone(), ml, 0.5, mp).unwrap();
    let xp = platform.platform_velocity(0.0, b0, bd0, [0.0, 0.0]).unwrap();
    let mut y0 = [0.0; 14];
    y0[5] = b0[0];
    y0[6] = b0[1];
    let v0 = [xp[0], xp[1], xi[0], xi[1], xi[2], bd0[0], bd0[1]];
    y0[7..].copy_from_slice(&v0);
    let times: Vec<f64> = (0..=20).map(|k| 0.5 * k as f64).collect();
    let mut sampler = Sampler::<14>::new(times);
    integrate(
        &dynamics,
        0.0,
        y0,
        10.0,
        &OdeOptions::with_tolerances(1e-11, 1e-13),
        &mut sampler,
    )
    .unwrap();
    for (t, y) in &sampler.samples {
        let q = SVector::<f64, 7>::from_fn(|i, _| y[i]);
        // dense-output samples lie within the integration tolerance of the constraint manifold;
        // projecting them (as the simulations do before reporting) brings them to round-off
        let raw = SVector::<f64, 7>::from_fn(|i, _| y[7 + i]);
        assert!((sys.constraints(&q) * dynamics.velocities(*t, &q, &raw)).norm() < 1e-9);
        let qd = dynamics.project_velocity(*t, &q, &raw).unwrap();
        // total linear momentum = ∂L/∂(ẋ_p, ẏ_p) stays zero
        let p = (sys.mass_matrix(&q) * qd).fixed_rows::<2>(0).into_owned();
        assert!(p.norm() < 1e-9, "t = {t}: momentum {p}");
        // constraints hold to round-off
        assert!(
            (sys.constraints(&q) * qd).norm() < 1e-12,
            "t = {t}: {}",
            (sys.constraints(&q) * qd).norm()
        );
        // the platform moves as the mechanical connection says: ẋ_p = −Rot(θ) A_ext ḃ
        let b = [q[5], q[6]];
        let pred = platform.platform_velocity(q[4], b, [qd[5], qd[6]], [0.0, 0.0]).unwrap();
        assert!(
            (qd[0] - pred[0]).abs() < 1e-8 && (qd[1] - pred[1]).abs() < 1e-8,
            "t = {t}: {qd} vs {pred:?}"
        );
        // and the robot as its own connection says: ξ = −A_int ḃ
        let (s, c) = q[4].sin_cos();
        let xi_body = [c * qd[2] + s * qd[3], -s * qd[2] + c * qd[3], qd[4]];
        let want = -(chain.connection_at(b).unwrap() * SVector::<f64, 2>::new(qd[5], qd[6]));
        for k in 0..3 {
            assert!((xi_body[k] - want[k]).abs() < 1e-8, "t = {t}");
        }
    }
}

#[test]
fn scaling_every_mass_inertia_and_stiffness_leaves_the_accelerations_unchanged() {
    // m, B, C, M and k all multiplied by 10^e is the same system in other mass units: q̈ must
    // not change, λ scales with the masses. The KKT solve must not call it singular.
    let base = BeanieParams::new(1.3, 0.6, 0.9, 2.1, 0.7).unwrap();
    let q = SVector::<f64, 6>::from_column_slice(&[0.3, -0.2, 0.7, -0.4, 0.5, -0.4]);
    let mut qd = SVector::<f64, 6>::from_column_slice(&[0.4, -0.3, 0.8, -1.1, 0.2, 0.3]);
    // on the constraint: −ẋ sin θ + ẏ cos θ − a θ̇ = 0
    let (s, c) = q[2].sin_cos();
    qd[1] = (qd[0] * s + base.a * qd[2]) / c;
    let accelerations = |scale: f64| {
        let p = BeanieParams::new(base.m * scale, base.b * scale, base.c * scale, base.k * scale, base.a).unwrap();
        let sys = Beanies::new([p], 2.5 * scale).unwrap();
        Dynamics::<'_, _, _, 6, 1, 0, 7>::new(&sys, &Free)
            .accelerations(0.0, &q, &qd)
            .unwrap_or_else(|e| panic!("scale {scale:e}: {e}"))
    };
    let reference = accelerations(1.0);
    for e in -6..=8 {
        let scale = 10f64.powi(e);
        let a = accelerations(scale);
        let rel = (a.q_ddot - reference.q_ddot).norm() / reference.q_ddot.norm();
        assert!(rel <= 1e-12, "10^{e}: {rel:e}");
        let rel_l = (a.lambda / scale - reference.lambda).norm() / reference.lambda.norm();
        assert!(rel_l <= 1e-12, "10^{e}: λ {rel_l:e}");
    }
}
