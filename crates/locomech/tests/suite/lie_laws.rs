//! The SE(2) group-law suite, run once for `f64` and once for dual numbers (value and
//! derivative parts must both satisfy every law).

use locomech::Scalar;
use locomech::lie::{Pose, Twist, bracket};
use nalgebra::{SMatrix, SVector};
use num_dual::Dual64;

/// Compares scalars through all their parts.
trait Parts: Scalar {
    fn parts(&self) -> Vec<f64>;
}
impl Parts for f64 {
    fn parts(&self) -> Vec<f64> {
        vec![*self]
    }
}
impl Parts for Dual64 {
    fn parts(&self) -> Vec<f64> {
        vec![self.re, self.eps]
    }
}

fn close<T: Parts>(a: T, b: T, tol: f64) -> bool {
    a.parts()
        .iter()
        .zip(b.parts())
        .all(|(x, y)| (x - y).abs() <= tol * (1.0 + x.abs().max(y.abs())))
}

fn pose_close<T: Parts>(a: &Pose<T>, b: &Pose<T>, tol: f64) -> bool {
    close(a.x, b.x, tol) && close(a.y, b.y, tol) && close(a.theta, b.theta, tol)
}

fn mat_close<T: Parts, const R: usize, const C: usize>(a: &SMatrix<T, R, C>, b: &SMatrix<T, R, C>, tol: f64) -> bool {
    a.iter().zip(b.iter()).all(|(x, y)| close(*x, *y, tol))
}

fn samples<T: Scalar>(lift: &impl Fn(f64, f64) -> T) -> (Vec<Pose<T>>, Vec<Twist<T>>) {
    let raw = [
        (0.3, -1.2, 0.7, 0.11),
        (-2.0, 0.5, -2.9, -0.31),
        (1.5, 1.5, 3.1, 0.07),
        (0.0, 0.0, 1e-6, 0.5),
        (4.0, -3.0, -0.4, 1.3),
    ];
    let poses = raw
        .iter()
        .map(|&(x, y, th, d)| Pose::new(lift(x, d), lift(y, -d), lift(th, 2.0 * d)))
        .collect();
    let twists = raw
        .iter()
        .map(|&(x, y, th, d)| Twist::new(lift(y, d), lift(-x, 0.5 * d), lift(th / 2.0, -d)))
        .chain([Twist::new(lift(0.4, 0.2), lift(-0.3, 0.1), lift(1e-7, 0.3))])
        .collect();
    (poses, twists)
}

fn group_laws<T: Parts>(lift: impl Fn(f64, f64) -> T) {
    let tol = 1e-12;
    let (poses, twists) = samples(&lift);
    let e = Pose::<T>::identity();
    for g in &poses {
        assert!(pose_close(&g.compose(&e), g, tol), "right identity");
        assert!(pose_close(&e.compose(g), g, tol), "left identity");
        assert!(pose_close(&g.compose(&g.inverse()), &e, tol), "inverse");
        assert!(pose_close(&g.inverse().compose(g), &e, tol), "inverse (left)");
        // The matrix representation is a homomorphism.
        for h in &poses {
            assert!(
                mat_close(&(g.to_matrix() * h.to_matrix()), &g.compose(h).to_matrix(), tol),
                "homomorphism"
            );
            for k in &poses {
                assert!(
                    pose_close(&g.compose(h).compose(k), &g.compose(&h.compose(k)), tol),
                    "associativity"
                );
            }
            // Ad is a homomorphism.
            assert!(
                mat_close(&(g.adjoint() * h.adjoint()), &g.compose(h).adjoint(), tol),
                "Ad homomorphism"
            );
        }
        // exp ∘ log = id (up to the heading's 2π ambiguity).
        let back = Pose::exp(&g.log());
        let g_mat = g.to_matrix();
        assert!(mat_close(&back.to_matrix(), &g_mat, 1e-11), "exp(log g) = g");
        // T_eL_g maps body to world velocities: d/dt (g exp(tξ)) at 0 = T_eL_g ξ.
        for xi in &twists {
            let world = g.left_lift() * xi.to_vector();
            let d = xi_derivative(g, xi);
            assert!(mat_close(&world, &d, 1e-7), "T_eL_g");
            // g exp(ξ) g⁻¹ = exp(Ad_g ξ)
            let lhs = g.compose(&Pose::exp(xi)).compose(&g.inverse());
            let rhs = Pose::exp(&Twist::from_vector(&(g.adjoint() * xi.to_vector())));
            assert!(
                mat_close(&lhs.to_matrix(), &rhs.to_matrix(), 1e-11),
                "adjoint conjugation"
            );
            // Ad preserves the bracket.
            for eta in &twists {
                let l = g.adjoint() * bracket(&xi.to_vector(), &eta.to_vector());
                let r = bracket(&(g.adjoint() * xi.to_vector()), &(g.adjoint() * eta.to_vector()));
                assert!(mat_close(&l, &r, tol), "Ad preserves the bracket");
            }
        }
    }
    for xi in &twists {
        // log ∘ exp = id for |ω| < π.
        let back = Pose::exp(xi).log();
        assert!(mat_close(&back.to_vector(), &xi.to_vector(), 1e-11), "log(exp ξ) = ξ");
        // exp agrees with the matrix exponential of the se(2) matrix.
        let m = xi.to_matrix().map(|v| v.value()).exp();
        let g = Pose::exp(xi).to_matrix().map(|v| v.value());
        assert!((m - g).norm() < 1e-12, "matrix exponential");
        for eta in &twists {
            // The bracket is the matrix commutator, and antisymmetric.
            let comm = xi.to_matrix() * eta.to_matrix() - eta.to_matrix() * xi.to_matrix();
            assert!(mat_close(&xi.bracket(eta).to_matrix(), &comm, tol), "commutator");
            let anti = eta.bracket(xi).to_vector() + xi.bracket(eta).to_vector();
            assert!(anti.iter().all(|v| close(*v, T::zero(), tol)), "antisymmetry");
            for zeta in &twists {
                let (a, b, c) = (xi.to_vector(), eta.to_vector(), zeta.to_vector());
                let j = bracket(&a, &bracket(&b, &c)) + bracket(&b, &bracket(&c, &a)) + bracket(&c, &bracket(&a, &b));
                assert!(j.iter().all(|v| close(*v, T::zero(), 1e-11)), "Jacobi identity");
            }
        }
    }
}

/// Central difference of `s ↦ g exp(s ξ)` at 0 (values only).
fn xi_derivative<T: Scalar>(g: &Pose<T>, xi: &Twist<T>) -> SVector<T, 3> {
    let h = 1e-6;
    let scaled = |s: f64| Twist::new(xi.vx * T::cst(s), xi.vy * T::cst(s), xi.omega * T::cst(s));
    let p = g.compose(&Pose::exp(&scaled(h)));
    let m = g.compose(&Pose::exp(&scaled(-h)));
    (p.to_vector() - m.to_vector()) / T::cst(2.0 * h)
}

#[test]
fn se2_group_laws_hold_for_f64() {
    group_laws(|v, _| v);
}

#[test]
fn se2_group_laws_hold_for_dual_numbers() {
    group_laws(Dual64::new);
}

#[test]
fn exponential_derivative_at_zero_is_the_twist() {
    // d/ds exp(s ξ) at s = 0 is ξ, exactly, with dual numbers.
    let xi = Twist::new(0.7, -0.2, 0.9);
    let s = Dual64::from_re(0.0).derivative();
    let g = Pose::exp(&Twist::new(s * xi.vx, s * xi.vy, s * xi.omega));
    assert_eq!([g.x.eps, g.y.eps, g.theta.eps], [xi.vx, xi.vy, xi.omega]);
}

#[test]
fn small_angle_branches_are_continuous() {
    for w in [0.99e-4, 1.01e-4] {
        let xi = Twist::new(0.3, 0.4, w);
        let g = Pose::exp(&xi);
        let m = xi.to_matrix().exp();
        assert!((g.to_matrix() - m).norm() < 1e-15);
        let back = g.log();
        assert!((back.to_vector() - xi.to_vector()).norm() < 1e-15);
    }
}
