//! The quasi-velocity (Boltzmann–Hamel) path against the full Lagrange–d'Alembert path: the
//! same accelerations at every state, the same motion on every platform law and for two
//! beanies.

use locomech::dynamics::reduced::{QuasiVelocities, Reduced};
use locomech::dynamics::{Dynamics, Free, ServoLaw};
use locomech::ode::OdeOptions;
use locomech::system::beanie::{
    BeanieParams, Beanies, DriveLaw, PlatformDrive, PlatformLaw, Request, Simulation, simulate_one,
    simulate_one_reduced, simulate_two, simulate_two_reduced,
};
use nalgebra::{SMatrix, SVector};

fn params() -> BeanieParams {
    BeanieParams::new(1.4, 0.7, 1.2, 2.0, 0.8).unwrap()
}

fn laws() -> [DriveLaw; 3] {
    [
        DriveLaw::RotatedSine,
        DriveLaw::RotatedSineVelocity,
        DriveLaw::FixedSine,
    ]
}

/// A deterministic, spread-out state: configuration and quasi-velocities.
fn state<const N: usize, const NV: usize>(k: usize) -> (SVector<f64, N>, SVector<f64, NV>) {
    let f = |i: usize| (0.37 * (k * 31 + i) as f64 + 0.2).sin() * 2.0;
    (SVector::from_fn(|i, _| f(i)), SVector::from_fn(|i, _| f(N + i)))
}

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs())),
        "{what}: {a} vs {b}"
    );
}

/// At one state: the reduced velocity is admissible and equals the full path's, and the
/// reduced acceleration `q̈ = E ν̇ + Ė ν` (free rows; `Ė` here by a central difference of the
/// basis, independent of the dual numbers the path uses) equals the KKT path's `q̈`.
fn compare_at<Sys, L, const N: usize, const K: usize, const NS: usize, const NV: usize, const D: usize>(
    sys: &Sys,
    law: &L,
    t: f64,
    q: &SVector<f64, N>,
    nu: &SVector<f64, NV>,
) where
    Sys: QuasiVelocities<N, K, NV>,
    L: ServoLaw<N, NS>,
{
    let red = Reduced::<_, _, N, K, NS, NV>::new(sys, law);
    let full = Dynamics::<_, _, N, K, NS, D>::new(sys, law);
    let (v, nu_dot) = red.evaluate(t, q, nu).unwrap();
    // the reduced velocity is admissible
    let w = sys.constraints(q);
    for r in (w * v).iter() {
        assert!(r.abs() < 1e-13 * (1.0 + v.amax()), "constraint residual {r}");
    }
    let (v_full, acc) = full.evaluate(t, q, &v).unwrap();
    for i in 0..N {
        close(v[i], v_full[i], 1e-15, "velocity");
    }
    // q̈ = E ν̇ + Ė ν (free rows), by a central difference of E(q) along q̇ of step h: the
    // basis is smooth, so the O(h²) error is far below the tolerance
    let e = sys.basis(q);
    let h = 1e-5;
    let ep: SMatrix<f64, N, NV> = sys.basis(&(q + v * h));
    let em: SMatrix<f64, N, NV> = sys.basis(&(q - v * h));
    let q_ddot = e * nu_dot + (ep - em) / (2.0 * h) * nu;
    for i in 0..N - NS {
        close(q_ddot[i], acc.q_ddot[i], 1e-8, "free acceleration");
    }
}

#[test]
fn reduced_accelerations_are_the_lagrange_dalembert_accelerations() {
    let one = Beanies::new([params()], 2.3).unwrap();
    let two = Beanies::new([params(), BeanieParams::new(0.6, 1.3, 0.4, 0.9, 1.7).unwrap()], 0.7).unwrap();
    for k in 0..40 {
        let t = 0.3 * k as f64;
        let (q, nu) = state::<6, 5>(k);
        compare_at::<_, _, 6, 1, 0, 5, 7>(&one, &Free, t, &q, &nu);
        let (q, nu) = state::<10, 8>(k);
        compare_at::<_, _, 10, 2, 0, 8, 12>(&two, &Free, t, &q, &nu);
        for law in laws() {
            let d1 = PlatformDrive::<1>::new(law, 0.8, 1.7, 0).unwrap();
            let (q, nu) = state::<6, 3>(k);
            compare_at::<_, _, 6, 1, 2, 3, 5>(&one, &d1, t, &q, &nu);
            let d2 = PlatformDrive::<2>::new(law, 0.8, 1.7, k % 2).unwrap();
            let (q, nu) = state::<10, 6>(k);
            compare_at::<_, _, 10, 2, 2, 6, 10>(&two, &d2, t, &q, &nu);
        }
    }
}

/// The beanies' closed-form `Ė` (from the entries of `E`) against the basis differentiated by
/// dual numbers, and their written-out `Eᵀ M` against the product, for one to four beanies,
/// prescribed and free platforms.
fn rate_matches_duals<Sys, const N: usize, const K: usize, const NV: usize>(sys: &Sys, k: usize)
where
    Sys: QuasiVelocities<N, K, NV>,
{
    let (q, mut q_dot) = state::<N, N>(k);
    // every heading turns
    for i in 0..K {
        q_dot[4 * i + 2] = 0.5 + 0.3 * i as f64;
    }
    let e = sys.basis(&q);
    let closed = sys.basis_rate(&q, &q_dot, &e);
    let qe: SVector<num_dual::Dual64, N> = SVector::from_fn(|i, _| num_dual::Dual64::new(q[i], q_dot[i]));
    let dual = sys.basis(&qe).map(|x| x.eps);
    for (a, b) in closed.iter().zip(dual.iter()) {
        close(*a, *b, 1e-15, "basis rate");
    }
    assert!(dual.amax() > 0.1, "the rate is not trivially zero");
    // and the written-out Eᵀ M against the product
    let product = e.transpose() * sys.mass_matrix(&q);
    let written = sys.basis_momentum_map(&q, &e);
    for (a, b) in written.iter().zip(product.iter()) {
        close(*a, *b, 1e-15, "Eᵀ M");
    }
}

#[test]
fn the_closed_form_basis_rate_and_momentum_map_are_the_generic_ones() {
    let p = [
        params(),
        BeanieParams::new(0.6, 1.3, 0.4, 0.9, 1.7).unwrap(),
        params(),
        params(),
    ];
    let one = Beanies::new([p[0]], 2.3).unwrap();
    let two = Beanies::new([p[0], p[1]], 0.7).unwrap();
    let three = Beanies::new([p[0], p[1], p[2]], 0.7).unwrap();
    let four = Beanies::new(p, 0.7).unwrap();
    for k in 0..20 {
        rate_matches_duals::<_, 6, 1, 3>(&one, k);
        rate_matches_duals::<_, 6, 1, 5>(&one, k);
        rate_matches_duals::<_, 10, 2, 6>(&two, k);
        rate_matches_duals::<_, 10, 2, 8>(&two, k);
        rate_matches_duals::<_, 14, 3, 9>(&three, k);
        rate_matches_duals::<_, 14, 3, 11>(&three, k);
        rate_matches_duals::<_, 18, 4, 12>(&four, k);
        rate_matches_duals::<_, 18, 4, 14>(&four, k);
    }
}

/// The comparison can fail: dropping `Ė ν` (a plausible slip) misses the KKT accelerations.
#[test]
fn a_reduced_path_without_the_basis_derivative_is_caught() {
    let one = Beanies::new([params()], 2.3).unwrap();
    let d = PlatformDrive::<1>::new(DriveLaw::RotatedSine, 0.8, 1.7, 0).unwrap();
    let (q, nu) = state::<6, 3>(3);
    let red = Reduced::<_, _, 6, 1, 2, 3>::new(&one, &d);
    let full = Dynamics::<_, _, 6, 1, 2, 5>::new(&one, &d);
    let (v, nu_dot) = red.evaluate(1.0, &q, &nu).unwrap();
    let (_, acc) = full.evaluate(1.0, &q, &v).unwrap();
    let wrong: SVector<f64, 6> = QuasiVelocities::<6, 1, 3>::basis(&one, &q) * nu_dot;
    let miss = (0..4).map(|i| (wrong[i] - acc.q_ddot[i]).abs()).fold(0.0, f64::max);
    assert!(miss > 1e-2, "{miss}");
}

fn request<const N: usize>(q0: SVector<f64, N>, qd0: SVector<f64, N>, t_end: f64) -> Request<N> {
    Request {
        q0,
        q_dot0: qd0,
        t_end,
        times: locomech::ode::linspace(0.0, t_end, 61),
        ode: OdeOptions::with_tolerances(1e-13, 1e-15),
    }
}

fn agree(a: &Simulation, b: &Simulation, tol: f64, what: &str) {
    assert_eq!(a.samples.len(), b.samples.len());
    for (x, y) in a.samples.iter().zip(&b.samples) {
        let scale = x.state.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for (u, v) in x.state.iter().zip(&y.state) {
            assert!((u - v).abs() <= tol * scale, "{what} at t = {}: {u} vs {v}", x.t);
        }
        for (j, k) in x.momenta.iter().zip(&y.momenta) {
            close(j.j_lt, k.j_lt, tol, what);
            close(j.j_rw, k.j_rw, tol, what);
        }
        close(x.energy, y.energy, tol, what);
    }
}

#[test]
fn reduced_simulations_follow_the_full_path_on_every_law() {
    let one = Beanies::new([params()], 2.3).unwrap();
    // passive: moving and turning on the wheel constraint
    let q0 = SVector::<f64, 6>::new(0.0, 0.0, 0.3, 1.2, 0.0, 0.0);
    let (s, c) = 0.3f64.sin_cos();
    let (xd, thd) = (0.3, 0.5);
    let qd0 = SVector::<f64, 6>::new(xd, (xd * s + 0.8 * thd) / c, thd, 0.0, 0.1, -0.3);
    let r = request(q0, qd0, 30.0);
    let law = PlatformLaw::Passive;
    agree(
        &simulate_one(&one, &law, &r).unwrap(),
        &simulate_one_reduced(&one, &law, &r).unwrap(),
        1e-10,
        "passive",
    );
    for dl in laws() {
        let law = PlatformLaw::Driven(PlatformDrive::<1>::new(dl, 0.8, 1.7, 0).unwrap());
        let q0 = SVector::<f64, 6>::new(0.0, 0.0, 0.0, 0.4, 0.0, 0.0);
        let r = request(q0, SVector::zeros(), 30.0);
        let a = simulate_one(&one, &law, &r).unwrap();
        let b = simulate_one_reduced(&one, &law, &r).unwrap();
        agree(&a, &b, 1e-10, &format!("{dl:?}"));
    }
}

#[test]
fn reduced_simulations_follow_the_full_path_for_two_beanies() {
    let two = Beanies::new([params(), BeanieParams::new(0.6, 1.3, 0.4, 0.9, 1.7).unwrap()], 0.7).unwrap();
    let mut q0 = SVector::<f64, 10>::zeros();
    q0[2] = 0.2;
    q0[3] = 0.6;
    q0[4] = 1.0;
    q0[6] = -0.5;
    q0[7] = -0.3;
    for law in [
        PlatformLaw::Passive,
        PlatformLaw::Driven(PlatformDrive::<2>::new(DriveLaw::RotatedSine, 0.5, 1.1, 1).unwrap()),
        PlatformLaw::Driven(PlatformDrive::<2>::new(DriveLaw::FixedSine, 0.5, 0.9, 0).unwrap()),
    ] {
        let r = request(q0, SVector::zeros(), 25.0);
        let a = simulate_two(&two, &law, &r).unwrap();
        let b = simulate_two_reduced(&two, &law, &r).unwrap();
        agree(&a, &b, 1e-10, &format!("two beanies, {law:?}"));
    }
}

/// The reduced path refuses what the full path refuses, with the same errors.
#[test]
fn reduced_simulations_check_their_requests() {
    let one = Beanies::new([params()], 2.3).unwrap();
    let law = PlatformLaw::Passive;
    let bad_velocity = request(
        SVector::zeros(),
        SVector::<f64, 6>::new(0.0, 1.0, 0.0, 0.0, 0.0, 0.0),
        1.0,
    );
    assert_eq!(
        simulate_one_reduced(&one, &law, &bad_velocity).unwrap_err(),
        simulate_one(&one, &law, &bad_velocity).unwrap_err()
    );
    let mut bad_times = request(SVector::zeros(), SVector::zeros(), 1.0);
    bad_times.times = vec![0.5, 0.2];
    assert_eq!(
        simulate_one_reduced(&one, &law, &bad_times).unwrap_err(),
        simulate_one(&one, &law, &bad_times).unwrap_err()
    );
}

/// The rotated laws turn the platform with the beanie, so the equations in quasi-velocities
/// see neither its position and heading nor the platform's position: the rates of `[φ, ν]` at
/// any pose are those at the identity. The fixed-axis law breaks the symmetry, and the same
/// comparison catches it.
#[test]
fn the_rotated_laws_leave_the_pose_ignorable() {
    let one = Beanies::new([params()], 2.3).unwrap();
    for law in laws() {
        let d = PlatformDrive::<1>::new(law, 0.8, 1.7, 0).unwrap();
        let red = Reduced::<_, _, 6, 1, 2, 3>::new(&one, &d);
        let mut worst = 0.0f64;
        for k in 0..40 {
            let t = 0.3 * k as f64;
            let (q, nu) = state::<6, 3>(k);
            let mut identity = SVector::<f64, 6>::zeros();
            identity[3] = q[3];
            let (v, nu_dot) = red.evaluate(t, &q, &nu).unwrap();
            let (v0, nu_dot0) = red.evaluate(t, &identity, &nu).unwrap();
            let scale = 1.0 + nu_dot.amax();
            worst = worst.max((v[3] - v0[3]).abs() / (1.0 + v[3].abs()));
            worst = worst.max((nu_dot - nu_dot0).amax() / scale);
            // the invariant forward momentum too
            let (j, j0) = (one.momenta(0, &q, &v).unwrap(), one.momenta(0, &identity, &v0).unwrap());
            worst = worst.max((j.j_lt - j0.j_lt).abs() / (1.0 + j.j_lt.abs()));
        }
        if law == DriveLaw::FixedSine {
            assert!(worst > 1e-3, "the fixed axis breaks the symmetry: {worst:e}");
        } else {
            assert!(worst <= 1e-14, "{law:?}: {worst:e}");
        }
    }
}

/// `J_LT` from `[φ, ν]` alone follows the full Lagrange–d'Alembert path (KKT solve, velocity
/// projection, all six coordinates) on every platform law, for two beanies, to 1e-10.
#[test]
fn the_forward_momentum_on_the_shape_alone_is_the_full_paths() {
    use locomech::system::beanie::forward_momentum;
    let beanies = [params(), BeanieParams::new(0.6, 1.3, 0.4, 0.9, 1.7).unwrap()];
    for (b, p) in beanies.into_iter().enumerate() {
        let one = Beanies::new([p], 2.3).unwrap();
        for dl in laws() {
            let d = PlatformDrive::<1>::new(dl, 0.8, 1.3 + 0.2 * b as f64, 0).unwrap();
            // a turned start, the rotor wound up: the heading is not the identity's
            let q0 = SVector::<f64, 6>::new(0.5, -0.2, 0.7, 0.4, 0.0, 0.0);
            let r = request(q0, SVector::zeros(), 30.0);
            let full = simulate_one(&one, &PlatformLaw::Driven(d), &r).unwrap();
            let fast = forward_momentum(&one, &d, &r).unwrap();
            assert_eq!(full.samples.len(), fast.samples.len());
            let mut moved = 0.0f64;
            for (x, &(t, j)) in full.samples.iter().zip(&fast.samples) {
                assert_eq!(x.t, t);
                close(j, x.momenta[0].j_lt, 1e-10, &format!("beanie {b}, {dl:?}, t = {t}"));
                moved = moved.max(j.abs());
            }
            assert!(moved > 1e-2, "the beanie moves: {moved}");
        }
    }
}

/// The sweep runs on the shape alone: its in-band mean `J_LT` is the full path's, computed
/// here independently (full KKT simulation, Simpson's rule over the final three periods).
#[test]
fn the_sweep_metric_is_the_full_paths() {
    use locomech::analysis::frequency::{Sweep, mean_forward_momentum};
    let s = Sweep {
        beanie: BeanieParams::default(),
        platform_mass: 1.0,
        amplitude: 1.0,
        t_end: 120.0,
        initial: (0.0, 0.0),
        ode: OdeOptions::with_tolerances(1e-10, 1e-12),
        velocity_law: false,
    };
    let one = Beanies::new([s.beanie], 1.0).unwrap();
    for omega in [1.05, 1.2, 1.35] {
        let window = 3.0 * std::f64::consts::TAU / omega;
        let n = 600;
        let r = Request {
            q0: SVector::<f64, 6>::zeros(),
            q_dot0: SVector::zeros(),
            t_end: s.t_end,
            times: locomech::ode::linspace(s.t_end - window, s.t_end, n + 1),
            ode: s.ode,
        };
        let law = PlatformLaw::Driven(PlatformDrive::<1>::new(DriveLaw::RotatedSine, 1.0, omega, 0).unwrap());
        let sim = simulate_one(&one, &law, &r).unwrap();
        let simpson: f64 = sim
            .samples
            .iter()
            .enumerate()
            .map(|(i, x)| {
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * x.momenta[0].j_lt
            })
            .sum::<f64>()
            * (window / n as f64)
            / 3.0
            / window;
        let fast = mean_forward_momentum(&s, omega).unwrap().mean_j_lt;
        assert!(simpson.abs() > 1e-2, "in band, J_LT grows: {simpson}");
        close(fast, simpson, 1e-7, &format!("ω = {omega}"));
    }
}

/// Masses, inertias and stiffnesses all ×10^e (e = −6..8) are the same system in other units:
/// the reduced accelerations must not change, and the closed-form solve must not call the
/// reduced mass matrix singular.
#[test]
fn scaling_every_mass_leaves_the_reduced_accelerations_unchanged() {
    let base = params();
    let d = PlatformDrive::<1>::new(DriveLaw::RotatedSine, 0.8, 1.7, 0).unwrap();
    let (q, nu) = state::<6, 3>(5);
    let rate = |scale: f64| {
        let p = BeanieParams::new(base.m * scale, base.b * scale, base.c * scale, base.k * scale, base.a).unwrap();
        let sys = Beanies::new([p], 2.3 * scale).unwrap();
        Reduced::<_, _, 6, 1, 2, 3>::new(&sys, &d)
            .evaluate(0.4, &q, &nu)
            .unwrap_or_else(|e| panic!("scale {scale:e}: {e}"))
            .1
    };
    let reference = rate(1.0);
    for e in -6..=8 {
        let r = rate(10f64.powi(e));
        let rel = (r - reference).norm() / reference.norm();
        assert!(rel <= 1e-12, "10^{e}: {rel:e}");
    }
}

/// At extreme scales the reduced equations overflow or lose their digits before the KKT form
/// does (they carry products like `m a²`): the sweep then answers from the reference path.
#[test]
fn sweeps_at_extreme_scales_still_answer() {
    use locomech::analysis::frequency::{Sweep, mean_forward_momentum};
    for (a, m) in [(1e160, 1.0), (1.0, 1e300), (1e-150, 1.0)] {
        let s = Sweep {
            beanie: BeanieParams::new(m, 1.0, 1.0, 1.0, a).unwrap(),
            platform_mass: 1.0,
            amplitude: 1.0,
            t_end: 30.0,
            initial: (0.0, 0.0),
            ode: OdeOptions::with_tolerances(1e-8, 1e-10),
            velocity_law: false,
        };
        let p = mean_forward_momentum(&s, 1.2).unwrap_or_else(|e| panic!("a = {a:e}, m = {m:e}: {e}"));
        assert!(
            p.mean_j_lt.is_finite() && p.mean_j_lt != 0.0,
            "a = {a:e}, m = {m:e}: {}",
            p.mean_j_lt
        );
    }
}
