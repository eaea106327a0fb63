//! The robot on a movable platform: the mechanical connection against an independent SymPy
//! derivation, its invariances, the momentum it encodes, rotated and representative
//! connections, inversion, drives and harmonic balance.

use locomech::analysis::drive::{DriveError, DriveOptions, PlatformInputs, StopReason, drive};
use locomech::analysis::harmonic::{HarmonicError, amplitude_phase, harmonic_balance};
use locomech::connection::rotated::Rotated;
use locomech::connection::{ConnectionError, LocalConnection, exterior_derivative};
use locomech::gait::{EllipseGait, push};
use locomech::ode::OdeOptions;
use locomech::system::platform::OnPlatform;
use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
use serde_json::Value;
use std::f64::consts::{FRAC_PI_2, PI};

fn platform(ml: f64, j: f64, mp: f64) -> OnPlatform<WheeledChain, 3> {
    OnPlatform::wheeled_chain(WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap(), ml, j, mp).unwrap()
}

fn shapes() -> Vec<[f64; 2]> {
    let mut v = Vec::new();
    for i in 0..15 {
        for j in 0..15 {
            let b = [-2.6 + 5.2 * i as f64 / 14.0, -2.6 + 5.2 * j as f64 / 14.0 + 0.017];
            if (b[0] - b[1]).abs() > 0.1 {
                v.push(b);
            }
        }
    }
    v
}

fn vals(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn mechanical_connection_matches_the_sympy_lagrangian_derivation() {
    let data: Value = serde_json::from_str(include_str!("../oracle/platform_reference.json")).unwrap();
    let cases = data["cases"].as_array().unwrap();
    assert!(cases.len() >= 15);
    for c in cases {
        let p = &c["params"];
        let g = |k: &str| p[k].as_f64().unwrap();
        let chain = WheeledChain::new([g("R1"), g("R2"), g("R3")], BodyFrame::Link1).unwrap();
        let sys = OnPlatform::wheeled_chain(chain, g("Ml"), g("J"), g("Mp")).unwrap();
        let b = vals(&c["shape"]);
        let a = sys.connection_at([b[0], b[1]]).unwrap();
        let want = c["A_ext"].as_array().unwrap();
        for i in 0..2 {
            let row = vals(&want[i]);
            for j in 0..2 {
                assert!((a[(i, j)] - row[j]).abs() < 1e-12 * (1.0 + row[j].abs()), "{c}: {a}");
            }
        }
        let da = exterior_derivative(&sys, [b[0], b[1]]).unwrap();
        let want = vals(&c["dA_ext"]);
        for i in 0..2 {
            assert!((da[i] - want[i]).abs() < 1e-10 * (1.0 + want[i].abs()), "{c}: {da}");
        }
        let det = c["det"].as_f64().unwrap();
        assert!((a.determinant() - det).abs() < 1e-12 * (1.0 + det.abs()));
    }
    for m in data["momentum"].as_array().unwrap() {
        let p = &m["params"];
        let g = |k: &str| p[k].as_f64().unwrap();
        let chain = WheeledChain::new([g("R1"), g("R2"), g("R3")], BodyFrame::Link1).unwrap();
        let sys = OnPlatform::wheeled_chain(chain, g("Ml"), g("J"), g("Mp")).unwrap();
        let (b, bd, pm) = (vals(&m["shape"]), vals(&m["shape_rate"]), vals(&m["p"]));
        let v = sys
            .platform_velocity(
                m["theta"].as_f64().unwrap(),
                [b[0], b[1]],
                [bd[0], bd[1]],
                [pm[0], pm[1]],
            )
            .unwrap();
        let want = vals(&m["platform_velocity"]);
        assert!(
            (v[0] - want[0]).abs() < 1e-12 && (v[1] - want[1]).abs() < 1e-12,
            "{m}: {v:?}"
        );
    }
}

#[test]
fn a_ext_scales_with_the_mass_ratio() {
    let base = platform(1.0, 0.1, 1.0);
    for b in shapes() {
        let a = base.connection_at(b).unwrap();
        // (independence of J is checked against the Lagrangian dynamics, whose mass matrix
        // does contain J: tests/dynamics.rs)
        // A_ext · M / M^l is the same for every mass pair
        for (ml, mp) in [(2.0, 5.0), (0.3, 0.01), (10.0, 100.0)] {
            let other = platform(ml, 0.0, mp).connection_at(b).unwrap();
            let scale = (3.0 * ml + mp) / ml / 4.0;
            assert!((other * scale - a).abs().max() < 1e-12 * a.abs().max().max(1.0));
        }
    }
}

#[test]
fn a_ext_encodes_the_platform_momentum_of_the_lagrangian() {
    // With the robot's wheels enforced (ξ = −A_int ḃ) and ẋ_p = −Rot(θ) A_ext ḃ + p/M, the
    // momentum ∂L/∂ẋ_p computed body by body is p, whatever θ.
    let sys = platform(1.3, 0.2, 2.1);
    for (k, b) in shapes().into_iter().enumerate().step_by(5) {
        let theta = -3.0 + 0.37 * k as f64;
        let bd = [0.4 - 0.01 * k as f64, -0.7];
        let p = [0.3, -1.1 + 0.02 * k as f64];
        let a = sys.robot().connection_at(b).unwrap();
        let xi = -(a * nalgebra::SVector::<f64, 2>::from(bd));
        let xp = sys.platform_velocity(theta, b, bd, p).unwrap();
        let got = sys.momentum(theta, b, [xi[0], xi[1], xi[2]], bd, xp);
        assert!(
            (got[0] - p[0]).abs() < 1e-12 && (got[1] - p[1]).abs() < 1e-12,
            "{got:?} vs {p:?}"
        );
    }
}

#[test]
fn u_p_curvature_is_negative_where_the_robots_x_curvature_is_positive() {
    // On the plotted range |α| ≤ π/2 the sign relation of the paper holds...
    let sys = platform(1.0, 0.1, 1.0);
    let mut checked = 0;
    for b in shapes()
        .into_iter()
        .filter(|b| b[0].abs() <= FRAC_PI_2 && b[1].abs() <= FRAC_PI_2)
    {
        let di = exterior_derivative(sys.robot(), b).unwrap();
        let de = exterior_derivative(&sys, b).unwrap();
        if -di[0] > 0.0 {
            assert!(-de[0] < 0.0, "{b:?}: d(−A)_x = {}, d(−A_ext)_u = {}", -di[0], -de[0]);
            checked += 1;
        }
    }
    assert!(checked > 40);
    // ...but not on the whole torus: far out the two curvatures share their sign.
    let b = [-2.6, -0.7258571428571429];
    let di = exterior_derivative(sys.robot(), b).unwrap();
    let de = exterior_derivative(&sys, b).unwrap();
    assert!(-di[0] > 0.0 && -de[0] > 0.0);
}

#[test]
fn rotated_connection_identities_at_90_and_180_degrees() {
    let sys = platform(1.0, 0.1, 1.0);
    for b in shapes() {
        let d0 = exterior_derivative(&sys, b).unwrap();
        let d90 = exterior_derivative(
            &Rotated {
                inner: &sys,
                theta: FRAC_PI_2,
            },
            b,
        )
        .unwrap();
        let d180 = exterior_derivative(&Rotated { inner: &sys, theta: PI }, b).unwrap();
        let s = 1e-13 * (1.0 + d0.abs().max());
        assert!(
            (d90[0] + d0[1]).abs() < s && (d90[1] - d0[0]).abs() < s,
            "x_p = −v_p, y_p = u_p"
        );
        assert!(
            (d180[0] + d0[0]).abs() < s && (d180[1] + d0[1]).abs() < s,
            "both inverted"
        );
    }
}

#[test]
fn inversion_reports_the_antidiagonal_as_singular() {
    let sys = platform(1.0, 0.1, 1.0);
    for a in [0.4, -1.1, 2.0] {
        let b = [a, -a];
        assert!(sys.invertibility(b).unwrap().abs() < 1e-12, "det A_ext = 0 on α1 = −α2");
        match sys.shape_velocity(b, [0.1, 0.2]) {
            Err(ConnectionError::SingularShape { shape, reason }) => {
                assert_eq!(shape, b.to_vec());
                assert!(reason.contains("not invertible"));
            }
            other => panic!("{other:?}"),
        }
    }
    // away from it, inversion is exact
    let b = [0.5, -0.2];
    let w = [0.3, -0.4];
    let bd = sys.shape_velocity(b, w).unwrap();
    let back = -(sys.connection_at(b).unwrap() * nalgebra::SVector::<f64, 2>::from(bd));
    assert!((back[0] - w[0]).abs() < 1e-12 && (back[1] - w[1]).abs() < 1e-12);
}

#[test]
fn pushed_gait_mean_equals_the_loop_integral_of_a_ext() {
    // Off the singular line the mean platform velocity is −(1/T)∮A_ext = −(1/T)∬dA_ext.
    let sys = platform(1.0, 0.1, 1.0);
    let gait = EllipseGait::new([0.6, -0.6], [0.2, 0.2], FRAC_PI_2, 1.0).unwrap();
    let out = push(&sys, &gait, 64, &OdeOptions::with_tolerances(1e-12, 1e-14)).unwrap();
    // small loop: ∬ dA ≈ area · dA(centre)
    let da = exterior_derivative(&sys, [0.6, -0.6]).unwrap();
    let area = PI * 0.04;
    let t = 2.0 * PI;
    for k in 0..2 {
        let approx = -area * da[k] / t;
        assert!(
            (out.mean[k] - approx).abs() < 0.05 * approx.abs().max(1e-3),
            "{k}: {} vs {approx}",
            out.mean[k]
        );
    }
    // and the series is finite at the removable crossings of a centred B1 = B2 gait
    let centred = EllipseGait::new([0.0, 0.0], [1.0, 1.0], -FRAC_PI_2, 1.0).unwrap();
    let out = push(&sys, &centred, 400, &OdeOptions::default()).unwrap();
    assert!(out.series.iter().all(|s| s.2.iter().all(|v| v.is_finite())));
    assert!(out.mean[0] < -0.1, "a constant backwards offset in u̇_p");
    assert!(out.mean[1].abs() < 1e-10);
}

#[test]
fn drives_stop_cleanly_before_singular_shapes() {
    let sys = platform(1.0, 0.1, 1.0);
    let inputs = PlatformInputs {
        amplitude: 1.0,
        omega: 1.0,
        phase: 0.5,
        phase_rate: 0.0,
    };
    let out = drive(&sys, inputs, [-0.6, -0.15], 20.0, &DriveOptions::default()).unwrap();
    let stop = out.stopped.expect("unit inputs reach a singular shape");
    assert!(stop.t < 1.0 && matches!(stop.reason, StopReason::ExternalSingularity { .. }));
    assert!(
        out.series
            .iter()
            .all(|s| s.shape.iter().chain(&s.pose).all(|v| v.is_finite()))
    );
    assert_eq!(out.last.t, stop.t);
    // small inputs run to the end and stay in their wedge between α1 = ±α2
    let small = PlatformInputs {
        amplitude: 5e-4,
        ..inputs
    };
    let out = drive(&sys, small, [-0.6, -0.15], 30.0, &DriveOptions::default()).unwrap();
    assert!(out.stopped.is_none());
    assert!((out.last.t - 30.0).abs() < 1e-9);
    for s in &out.series {
        assert!(s.shape[0] < s.shape[1] && s.shape[0] < -s.shape[1], "{:?}", s.shape);
    }
    // a singular start is an error, not a run
    for b0 in [[0.3, 0.3], [0.3, -0.3]] {
        assert!(matches!(
            drive(&sys, small, b0, 1.0, &DriveOptions::default()),
            Err(DriveError::Connection(ConnectionError::SingularShape { .. }))
        ));
    }
    for t_end in [0.0, -1.0, f64::NAN, 1e9] {
        assert!(matches!(
            drive(&sys, small, [-0.6, -0.15], t_end, &DriveOptions::default()),
            Err(DriveError::Invalid { .. })
        ));
    }
}

#[test]
fn drive_is_consistent_with_the_mechanical_connection() {
    // Along a drive, −A_ext ḃ reproduces the prescribed platform velocities.
    let sys = platform(1.0, 0.1, 1.0);
    let inputs = PlatformInputs {
        amplitude: 0.002,
        omega: 1.3,
        phase: 1.0,
        phase_rate: 0.05,
    };
    let out = drive(
        &sys,
        inputs,
        [0.9, 0.1],
        10.0,
        &DriveOptions {
            sample_dt: 0.5,
            ..DriveOptions::default()
        },
    )
    .unwrap();
    assert!(out.stopped.is_none());
    // The joints must move so that −A_ext ḃ equals the prescribed inputs, and the robot as
    // −A_int ḃ says: check with shape and pose velocities from finite differences of the
    // sampled trajectory (fourth-order central differences), not by re-inverting A_ext.
    let h = 1e-3;
    let fine = drive(
        &sys,
        inputs,
        [0.9, 0.1],
        10.0,
        &DriveOptions {
            sample_dt: h,
            ..DriveOptions::default()
        },
    )
    .unwrap();
    let s = &fine.series;
    let d = |k: usize, f: &dyn Fn(&locomech::analysis::drive::DriveSample) -> f64| {
        (-f(&s[k + 2]) + 8.0 * f(&s[k + 1]) - 8.0 * f(&s[k - 1]) + f(&s[k - 2])) / (12.0 * h)
    };
    for k in (2..s.len() - 2).step_by(997) {
        let bd = nalgebra::SVector::<f64, 2>::new(d(k, &|x| x.shape[0]), d(k, &|x| x.shape[1]));
        let w = -(sys.connection_at(s[k].shape).unwrap() * bd);
        let scale = s[k].input[0].hypot(s[k].input[1]).max(1e-3);
        assert!((w[0] - s[k].input[0]).abs() < 1e-6 * scale && (w[1] - s[k].input[1]).abs() < 1e-6 * scale);
        // the pose relative to the platform: ġ = T_eL_g ξ with ξ = −A_int ḃ
        let xi = -(sys.robot().connection_at(s[k].shape).unwrap() * bd);
        let th = s[k].pose[2];
        let gd = [d(k, &|x| x.pose[0]), d(k, &|x| x.pose[1]), d(k, &|x| x.pose[2])];
        let want = [
            th.cos() * xi[0] - th.sin() * xi[1],
            th.sin() * xi[0] + th.cos() * xi[1],
            xi[2],
        ];
        for i in 0..3 {
            assert!(
                (gd[i] - want[i]).abs() < 1e-6 * xi.norm().max(1e-6),
                "{gd:?} vs {want:?}"
            );
        }
    }
}

#[test]
fn harmonic_balance_agrees_with_a_fit_of_the_sampled_heading() {
    // An independent reference: θ(t) sampled along the reconstructed trajectory and projected on
    // {1, cos t, sin t} by the trapezoidal rule (exact for trigonometric polynomials of low
    // degree, spectrally accurate for the smooth periodic heading).
    let chain = WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap();
    let opts = OdeOptions::with_tolerances(1e-12, 1e-14);
    for (c, b, phi) in [
        ([0.0, 0.0], 0.37, -FRAC_PI_2),
        ([0.6, -0.6], 0.3, 1.0),
        ([0.0, 0.0], 0.8, 2.5),
    ] {
        let gait = EllipseGait::new(c, [b, b], phi, 1.0).unwrap();
        let hb = harmonic_balance(&chain, &gait, &opts).unwrap();
        let n = 512;
        let tr = locomech::gait::trajectory(&chain, &gait, 1, n, &opts).unwrap();
        let (mut m, mut a, mut s) = (0.0, 0.0, 0.0);
        for (t, _, g) in tr.iter().take(n) {
            m += g.theta / n as f64;
            a += 2.0 * g.theta * t.cos() / n as f64;
            s += 2.0 * g.theta * t.sin() / n as f64;
        }
        assert!((hb.c - m).abs() < 1e-9, "C {} vs {m}", hb.c);
        assert!(
            (hb.theta_amplitude - a.hypot(s)).abs() < 1e-9,
            "Θ {} vs {}",
            hb.theta_amplitude,
            a.hypot(s)
        );
        let dpsi = (s.atan2(a) - hb.psi + PI).rem_euclid(2.0 * PI) - PI;
        assert!(dpsi.abs() < 1e-8, "ψ {} vs {}", hb.psi, s.atan2(a));
    }
}

#[test]
fn harmonic_balance_round_trips_and_fits() {
    let chain = WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap();
    for (b, phi) in [(0.37, -FRAC_PI_2), (0.8, 1.0), (1.0, FRAC_PI_2), (0.5, 2.5)] {
        let gait = EllipseGait::new([0.0, 0.0], [b, b], phi, 1.0).unwrap();
        let hb = harmonic_balance(&chain, &gait, &OdeOptions::with_tolerances(1e-12, 1e-14)).unwrap();
        let (theta, psi) = amplitude_phase(hb.a1, hb.a2, b, b, phi);
        assert!((theta - hb.theta_amplitude).abs() < 1e-12, "Θ round trip");
        let dpsi = (psi - hb.psi + PI).rem_euclid(2.0 * PI) - PI;
        assert!(dpsi.abs() < 1e-12, "ψ round trip {psi} vs {}", hb.psi);
        assert!(hb.net_rotation.abs() < 1e-9, "centred B1 = B2 gaits do not rotate");
        assert!(hb.residual_rms < 0.2 * hb.theta_amplitude, "first harmonic dominates");
    }
    // a segment (sin φ = 0) leaves a1, a2 undetermined
    let gait = EllipseGait::new([0.0, 0.0], [0.5, 0.4], 0.0, 1.0).unwrap();
    assert!(matches!(
        harmonic_balance(&chain, &gait, &OdeOptions::default()),
        Err(HarmonicError::Degenerate { .. })
    ));
}
