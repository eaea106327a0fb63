//! The Chaplygin beanie on a platform: invariants of the passive system, SE(2) equivariance,
//! the asymptotic momentum, the stability analysis, platform laws, several beanies, sweeps.

use locomech::analysis::frequency::{Sweep, frequencies, mean_forward_momentum, sweep};
use locomech::analysis::stability::{StabilityError, stability};
use locomech::ode::OdeOptions;
use locomech::system::beanie::{
    BeanieParams, Beanies, DriveLaw, PlatformDrive, PlatformLaw, Request, SimulationError, simulate_one, simulate_two,
};
use nalgebra::SVector;
use std::f64::consts::PI;

fn unit() -> Beanies<1> {
    Beanies::new([BeanieParams::default()], 1.0).unwrap()
}

fn times(t_end: f64, n: usize) -> Vec<f64> {
    (0..=n).map(|k| t_end * k as f64 / n as f64).collect()
}

fn req(q0: [f64; 6], qd0: [f64; 6], t_end: f64, rtol: f64) -> Request<6> {
    Request {
        q0: SVector::from(q0),
        q_dot0: SVector::from(qd0),
        t_end,
        times: times(t_end, 200),
        ode: OdeOptions::with_tolerances(rtol, rtol * 1e-2),
    }
}

#[test]
fn passive_system_conserves_energy_momentum_and_its_constraint() {
    let p = BeanieParams::new(1.4, 0.7, 1.2, 2.0, 0.8).unwrap();
    let sys = Beanies::new([p], 2.3).unwrap();
    // a moving start: consistent lateral velocity ẏ = a θ̇ (θ = 0), platform drifting
    let r = req(
        [0.0, 0.0, 0.0, 1.2, 0.0, 0.0],
        [0.3, 0.8 * 0.5, 0.5, -0.2, 0.1, -0.3],
        100.0,
        1e-12,
    );
    let sim = simulate_one(&sys, &PlatformLaw::Passive, &r).unwrap();
    let s0 = &sim.samples[0];
    let qd = |s: &locomech::system::beanie::Sample| SVector::<f64, 6>::from_fn(|i, _| s.state[6 + i]);
    let p0 = sys.linear_momentum(&qd(s0));
    let jxy0 = s0.momenta[0].j_x.hypot(s0.momenta[0].j_y);
    for s in &sim.samples {
        assert!(
            (s.energy - s0.energy).abs() < 1e-10 * s0.energy,
            "energy at t = {}",
            s.t
        );
        let p = sys.linear_momentum(&qd(s));
        assert!(
            (p[0] - p0[0]).abs() < 1e-12 && (p[1] - p0[1]).abs() < 1e-12,
            "momentum at t = {}",
            s.t
        );
        let (sn, cs) = s.state[2].sin_cos();
        let residual = -s.state[6] * sn + s.state[7] * cs - sys.beanies()[0].a * s.state[8];
        assert!(residual.abs() < 1e-14, "constraint at t = {}: {residual}", s.t);
        // J_X² + J_Y² is the squared total momentum: invariant
        let jxy = s.momenta[0].j_x.hypot(s.momenta[0].j_y);
        assert!((jxy - jxy0).abs() < 1e-12, "J_X² + J_Y² at t = {}", s.t);
    }
}

#[test]
fn trajectories_are_se2_equivariant() {
    let sys = unit();
    let base = req([0.0, 0.0, -0.3, 1.0, 0.0, 0.0], [0.0; 6], 40.0, 1e-12);
    let a = simulate_one(&sys, &PlatformLaw::Passive, &base).unwrap();
    for (beta, shift) in [(0.7, [0.0, 0.0]), (-2.0, [3.0, -1.5])] {
        let (s, c) = f64::sin_cos(beta);
        let rot = |x: f64, y: f64| [c * x - s * y, s * x + c * y];
        let mut q0 = base.q0;
        q0[2] += beta;
        q0[0] = shift[0];
        q0[1] = shift[1];
        let r = Request { q0, ..base.clone() };
        let b = simulate_one(&sys, &PlatformLaw::Passive, &r).unwrap();
        for (sa, sb) in a.samples.iter().zip(&b.samples) {
            let (x, y) = (sa.state[0], sa.state[1]);
            let [rx, ry] = rot(x, y);
            assert!((sb.state[0] - rx - shift[0]).abs() < 1e-8 && (sb.state[1] - ry - shift[1]).abs() < 1e-8);
            assert!((sb.state[2] - sa.state[2] - beta).abs() < 1e-9);
            assert!((sb.state[3] - sa.state[3]).abs() < 1e-9);
            let [rxp, ryp] = rot(sa.state[4], sa.state[5]);
            assert!((sb.state[4] - rxp).abs() < 1e-8 && (sb.state[5] - ryp).abs() < 1e-8);
            // momenta are body-frame quantities: unchanged
            assert!((sb.momenta[0].j_lt - sa.momenta[0].j_lt).abs() < 1e-9);
        }
    }
}

#[test]
fn forward_momentum_tends_to_the_energy_balance_limit() {
    for (p, mm, phi0) in [
        (BeanieParams::default(), 1.0, PI),
        (BeanieParams::new(2.0, 0.5, 0.7, 1.5, 0.8).unwrap(), 3.0, PI),
        (BeanieParams::default(), 1.0, -1.0),
    ] {
        let sys = Beanies::new([p], mm).unwrap();
        let r = req([0.0, 0.0, 0.0, phi0, 0.0, 0.0], [0.0; 6], 200.0, 1e-12);
        let sim = simulate_one(&sys, &PlatformLaw::Passive, &r).unwrap();
        let last = sim.samples.last().unwrap();
        // the stability analysis's limit against the simulated motion (energy ½kφ0² ends up
        // as translation of beanie and platform with zero total momentum)
        let want = stability(&p, mm, phi0).unwrap().j_lt_inf;
        assert!(
            (last.momenta[0].j_lt - want).abs() < 1e-6 * want,
            "{} vs {want}",
            last.momenta[0].j_lt
        );
        assert!(last.momenta[0].j_rw.abs() < 1e-5 && last.state[3].abs() < 1e-5);
    }
}

#[test]
fn routh_hurwitz_holds_and_eigenvalues_solve_the_cubic() {
    for (m, b, c, k, a, mm) in [
        (1.0, 1.0, 1.0, 1.0, 1.0, 1.0),
        (2.0, 0.5, 0.7, 1.5, 0.8, 3.0),
        (0.3, 2.0, 0.1, 5.0, 2.0, 0.2),
    ] {
        let p = BeanieParams::new(m, b, c, k, a).unwrap();
        let st = stability(&p, mm, 0.9).unwrap();
        let kk = st.constants;
        assert!(st.routh_hurwitz);
        assert!(
            (st.hurwitz_determinant + kk.nu0 * kk.nu1 * kk.nu3 * st.r_c).abs() < 1e-12 * st.hurwitz_determinant.abs()
        );
        let [_, c2, c1, c0] = st.char_poly;
        assert!((c2 - (kk.nu0 * kk.nu3 - kk.lambda2) * st.r_c).abs() < 1e-12);
        assert!((c1 + kk.nu1).abs() < 1e-12 && (c0 - kk.lambda2 * kk.nu1 * st.r_c).abs() < 1e-12);
        assert_eq!(st.eigenvalues.len(), 3);
        for e in &st.eigenvalues {
            assert!(e[0] < 0.0, "stable");
            let z = nalgebra::Complex::new(e[0], e[1]);
            let v = z * z * z + z * z * c2 + z * c1 + c0;
            assert!(v.norm() < 1e-10, "root of the cubic");
        }
        // one real root and a complex pair
        assert_eq!(st.eigenvalues.iter().filter(|e| e[1].abs() < 1e-12).count(), 1);
    }
    for (mm, phi0, name) in [(1.0, 0.0, "phi0"), (-1.0, 1.0, "M"), (1.0, f64::NAN, "phi0")] {
        match stability(&BeanieParams::default(), mm, phi0) {
            Err(StabilityError::Parameter(p)) => assert_eq!(p.name, name),
            other => panic!("{other:?}"),
        }
    }
}

#[test]
fn simulated_decay_matches_the_linearisation() {
    let sys = unit();
    let r = Request {
        times: times(60.0, 6000),
        ..req([0.0, 0.0, 0.0, PI, 0.0, 0.0], [0.0; 6], 60.0, 1e-12)
    };
    let sim = simulate_one(&sys, &PlatformLaw::Passive, &r).unwrap();
    let peaks: Vec<(f64, f64)> = sim
        .samples
        .windows(3)
        .filter(|w| {
            w[1].t > 15.0
                && w[1].t < 45.0
                && w[1].state[3].abs() > w[0].state[3].abs()
                && w[1].state[3].abs() >= w[2].state[3].abs()
        })
        .map(|w| (w[1].t, w[1].state[3].abs().ln()))
        .collect();
    let n = peaks.len() as f64;
    let (mt, my) = (
        peaks.iter().map(|p| p.0).sum::<f64>() / n,
        peaks.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let slope = peaks.iter().map(|p| (p.0 - mt) * (p.1 - my)).sum::<f64>()
        / peaks.iter().map(|p| (p.0 - mt).powi(2)).sum::<f64>();
    let st = stability(&BeanieParams::default(), 1.0, PI).unwrap();
    let slowest = st.eigenvalues.iter().map(|e| e[0]).fold(f64::NEG_INFINITY, f64::max);
    assert!((slope - slowest).abs() < 0.03 * slowest.abs(), "{slope} vs {slowest}");
}

fn driven(omega: f64, law: fn(f64, f64) -> PlatformDrive<1>, rtol: f64) -> locomech::system::beanie::Simulation {
    let r = req([0.0, 0.0, 0.4, 0.0, 0.0, 0.0], [0.0; 6], 60.0, rtol);
    simulate_one(&unit(), &PlatformLaw::Driven(law(1.0, omega)), &r).unwrap()
}

fn rotated(a: f64, w: f64) -> PlatformDrive<1> {
    PlatformDrive::new(DriveLaw::RotatedSine, a, w, 0).unwrap()
}

fn rotated_velocity(a: f64, w: f64) -> PlatformDrive<1> {
    PlatformDrive::new(DriveLaw::RotatedSineVelocity, a, w, 0).unwrap()
}

#[test]
fn position_and_velocity_readings_give_the_same_beanie_motion() {
    // The wheel only feels the platform's lateral velocity, and the two readings differ by a
    // longitudinal term: the beanie's inertial motion is the same.
    for omega in [0.8, 1.2] {
        let a = driven(omega, rotated, 1e-12);
        let b = driven(omega, rotated_velocity, 1e-12);
        for (sa, sb) in a.samples.iter().zip(&b.samples) {
            assert!((sa.state[2] - sb.state[2]).abs() < 1e-8, "θ at t = {}", sa.t);
            assert!((sa.state[3] - sb.state[3]).abs() < 1e-8, "φ at t = {}", sa.t);
            for k in 0..2 {
                let ia = sa.state[k] + sa.state[4 + k];
                let ib = sb.state[k] + sb.state[4 + k];
                assert!((ia - ib).abs() < 1e-7, "inertial position at t = {}", sa.t);
            }
            assert!((sa.momenta[0].j_lt - sb.momenta[0].j_lt).abs() < 1e-8);
        }
        // the relative positions do differ
        let la = a.samples.last().unwrap();
        let lb = b.samples.last().unwrap();
        assert!((la.state[4] - lb.state[4]).abs() + (la.state[5] - lb.state[5]).abs() > 1e-3);
    }
}

#[test]
fn driven_runs_converge_under_tolerance_refinement() {
    let reference = driven(1.2, rotated, 1e-13).samples.last().unwrap().momenta[0].j_lt;
    let mut last = f64::INFINITY;
    for rtol in [1e-6, 1e-8, 1e-10] {
        let j = driven(1.2, rotated, rtol).samples.last().unwrap().momenta[0].j_lt;
        let err = (j - reference).abs();
        assert!(
            err < 1e3 * rtol * reference.abs().max(1.0) && err < last,
            "rtol {rtol}: {err}"
        );
        last = err;
    }
}

#[test]
fn a_follower_does_not_change_the_leader() {
    // With a prescribed platform, beanie 1 moves as it would alone.
    let p = BeanieParams::default();
    let two = Beanies::new([p, p], 1.0).unwrap();
    let mut q0 = SVector::<f64, 10>::zeros();
    q0[2] = 0.4;
    q0[4] = 3.0;
    q0[6] = 1.5;
    let law = PlatformLaw::Driven(PlatformDrive::<2>::new(DriveLaw::RotatedSine, 1.0, 0.7, 0).unwrap());
    let r2 = Request {
        q0,
        q_dot0: SVector::zeros(),
        t_end: 60.0,
        times: times(60.0, 200),
        ode: OdeOptions::with_tolerances(1e-12, 1e-14),
    };
    let both = simulate_two(&two, &law, &r2).unwrap();
    let alone = simulate_one(
        &unit(),
        &PlatformLaw::Driven(rotated(1.0, 0.7)),
        &req([0.0, 0.0, 0.4, 0.0, 0.0, 0.0], [0.0; 6], 60.0, 1e-12),
    )
    .unwrap();
    for (a, b) in alone.samples.iter().zip(&both.samples) {
        for k in 0..4 {
            assert_eq!(a.t, b.t);
            assert!((a.state[k] - b.state[k]).abs() < 1e-8, "t = {} k = {k}", a.t);
        }
    }
    // and the follower is a different beanie with its own motion
    let l = both.samples.last().unwrap();
    assert!((l.state[6] - l.state[2]).abs() > 1e-3);
    // a leader that does not exist cannot be built
    let bad = PlatformDrive::<2>::new(DriveLaw::RotatedSine, 1.0, 0.7, 2).unwrap_err();
    assert_eq!(bad.name, "leader");
}

#[test]
fn bad_requests_are_typed_errors() {
    let sys = unit();
    let ok = req([0.0; 6], [0.0; 6], 1.0, 1e-10);
    for t_end in [0.0, -1.0, f64::NAN, 1e12] {
        let r = Request {
            t_end,
            times: vec![],
            ..ok.clone()
        };
        assert!(matches!(
            simulate_one(&sys, &PlatformLaw::Passive, &r),
            Err(SimulationError::Times { .. })
        ));
    }
    let r = Request {
        times: vec![0.5, 0.2],
        ..ok.clone()
    };
    assert!(matches!(
        simulate_one(&sys, &PlatformLaw::Passive, &r),
        Err(SimulationError::Times { .. })
    ));
    let r = req([0.0; 6], [0.0, 1.0, 0.0, 0.0, 0.0, 0.0], 1.0, 1e-10);
    match simulate_one(&sys, &PlatformLaw::Passive, &r) {
        Err(SimulationError::ConstraintViolation { beanie: 1, residual }) => assert!((residual - 1.0).abs() < 1e-15),
        other => panic!("{other:?}"),
    }
    let r = req([0.0, 0.0, 0.0, 0.0, 0.5, 0.0], [0.0; 6], 1.0, 1e-10);
    assert!(matches!(
        simulate_one(&sys, &PlatformLaw::Driven(rotated(1.0, 1.0)), &r),
        Err(SimulationError::PlatformPosition { .. })
    ));
    for (bad, name) in [
        (BeanieParams::new(-1.0, 1.0, 1.0, 1.0, 1.0), "m"),
        (BeanieParams::new(1.0, 0.0, 1.0, 1.0, 1.0), "B"),
        (BeanieParams::new(1.0, 1.0, f64::NAN, 1.0, 1.0), "C"),
        (BeanieParams::new(1.0, 1.0, 1.0, -2.0, 1.0), "k"),
        (BeanieParams::new(1.0, 1.0, 1.0, 1.0, f64::INFINITY), "a"),
        (
            Beanies::new([BeanieParams::default()], 0.0).map(|_| BeanieParams::default()),
            "M",
        ),
    ] {
        assert_eq!(bad.unwrap_err().name, name);
    }
    // unusable drives cannot be built
    for (a, w, name) in [(1.0, 0.0, "omega"), (f64::NAN, 1.0, "A"), (1.0, 1e-320, "omega")] {
        let e = PlatformDrive::<1>::new(DriveLaw::RotatedSine, a, w, 0).unwrap_err();
        assert_eq!(e.name, name);
    }
}

fn sweep_settings() -> Sweep {
    Sweep {
        beanie: BeanieParams::default(),
        platform_mass: 1.0,
        amplitude: 1.0,
        t_end: 60.0,
        initial: (0.0, 0.0),
        ode: OdeOptions::with_tolerances(1e-8, 1e-10),
        velocity_law: false,
    }
}

#[test]
fn sweeps_are_deterministic_whatever_the_thread_count() {
    let s = sweep_settings();
    let om = frequencies(0.5, 1.8, 12).unwrap();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| sweep(&s, &om, &|_| {}))
    };
    let (a, b) = (run(1), run(2));
    for (x, y) in a.iter().zip(&b) {
        let (x, y) = (x.as_ref().unwrap(), y.as_ref().unwrap());
        assert_eq!(x.mean_j_lt.to_bits(), y.mean_j_lt.to_bits());
    }
    // and each point equals the sequential computation
    let single = mean_forward_momentum(&s, om[5]).unwrap();
    assert_eq!(single.mean_j_lt.to_bits(), a[5].as_ref().unwrap().mean_j_lt.to_bits());
}

#[test]
fn frequency_lists_and_windows_are_validated() {
    let f = frequencies(0.3, 2.0, 100).unwrap();
    assert_eq!(f.len(), 100);
    assert_eq!(f[0], 0.3);
    assert_eq!(f[99], 2.0);
    assert_eq!(frequencies(1.0, 1.0, 1).unwrap(), vec![1.0]);
    for (lo, hi, n) in [
        (2.0, 0.3, 10),
        (0.3, 0.3, 10),
        (0.0, 1.0, 10),
        (-1.0, 1.0, 3),
        (0.3, 2.0, 0),
        (f64::NAN, 1.0, 3),
    ] {
        assert!(frequencies(lo, hi, n).is_err(), "{lo}:{hi}:{n}");
    }
    let mut s = sweep_settings();
    s.t_end = 5.0;
    assert!(
        mean_forward_momentum(&s, 0.3).is_err(),
        "three periods do not fit before T"
    );
}

#[test]
fn the_band_is_where_forward_momentum_builds_up() {
    let mut s = sweep_settings();
    s.t_end = 150.0;
    let inside = mean_forward_momentum(&s, 1.2).unwrap().mean_j_lt;
    let below = mean_forward_momentum(&s, 0.6).unwrap().mean_j_lt;
    let above = mean_forward_momentum(&s, 1.9).unwrap().mean_j_lt;
    assert!(inside > 5.0, "{inside}");
    assert!(below.abs() < 1.0 && above.abs() < 2.0, "{below} {above}");
    let p = BeanieParams::default();
    assert_eq!(p.omega_nat(), 1.0);
    assert!((p.omega_mod() - 2f64.sqrt()).abs() < 1e-15);
}
