//! Platform-actuated design: the discrete efforts against an independent computation and
//! their gradients against finite differences; designed loops meet their targets exactly, keep
//! clear of both singular sets, cost less than the naive circle, and their inputs, driven
//! forward, reproduce them; bad input is a typed error. The beanie's amplitude and frequency
//! against a brute-force grid, for both platform laws.

use locomech::analysis::design::beanie::{self, BeanieProblem, Law, total_variation};
use locomech::analysis::design::{
    DesignError, Effort, LoopDesign, LoopProblem, TARGET_TOLERANCE, Target, design, evaluate, signed_area,
};
use locomech::analysis::drive::{DriveOptions, PlatformInput, drive_input_each};
use locomech::connection::LocalConnection;
use locomech::gait::optimize::{coefficients, from_coefficients};
use locomech::gait::{FourierGait, Gait, reconstruct};
use locomech::ode::OdeOptions;
use locomech::system::beanie::BeanieParams;
use locomech::system::platform::OnPlatform;
use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
use nalgebra::{SMatrix, SVector};
use std::f64::consts::TAU;

fn system() -> OnPlatform<WheeledChain, 3> {
    OnPlatform::wheeled_chain(WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap(), 1.0, 0.1, 1.0).unwrap()
}

/// A second-order loop in the wedge α1 > |α2|, clear of both singular sets, period 5.
fn test_loop() -> FourierGait<2> {
    FourierGait::new(
        [1.3, 0.1],
        vec![[0.3, 0.05], [0.03, -0.02]],
        vec![[0.05, 0.35], [-0.02, 0.04]],
        TAU / 5.0,
    )
    .unwrap()
}

fn effort_of(e: &locomech::analysis::design::Evaluation, effort: Effort) -> f64 {
    match effort {
        Effort::Acceleration => e.acceleration_effort,
        Effort::Velocity => e.velocity_effort,
    }
}

/// `b''(s)` of a Fourier loop from its coefficients.
fn second_derivative(g: &FourierGait<2>, s: f64) -> SVector<f64, 2> {
    let mut out = SVector::<f64, 2>::zeros();
    for (k, (c, sn)) in g.cos().iter().zip(g.sin()).enumerate() {
        let kf = (k + 1) as f64;
        let (sk, ck) = (kf * s).sin_cos();
        for i in 0..2 {
            out[i] -= kf * kf * (c[i] * ck + sn[i] * sk);
        }
    }
    out
}

/// Both efforts by an independent route: `W = −A_ext b'` and `W'` by central differences of
/// `A_ext` along the loop (not its Jacobian), `Θ` by composite Simpson quadrature of `Θ'`
/// between the nodes, and Simpson's rule for every integral, on `n` intervals.
fn efforts_by_quadrature(sys: &OnPlatform<WheeledChain, 3>, g: &FourierGait<2>, n: usize) -> (f64, f64, [f64; 2]) {
    let w = g.omega();
    let h = TAU / n as f64;
    let ext = |b: SVector<f64, 2>| -> SMatrix<f64, 2, 2> { sys.connection_at([b[0], b[1]]).unwrap() };
    let big_w = |s: f64| -> SVector<f64, 2> {
        let (b, bd) = g.at_phase(s);
        -(ext(b) * bd)
    };
    let theta_rate = |s: f64| -> f64 {
        let (b, bd) = g.at_phase(s);
        -(sys.robot().connection_at([b[0], b[1]]).unwrap().row(2) * bd)[0]
    };
    let simpson = |k: usize| {
        if k == 0 || k == n {
            1.0
        } else if k % 2 == 1 {
            4.0
        } else {
            2.0
        }
    };
    // Θ at the nodes: Simpson on each interval with its midpoint
    let mut theta = vec![0.0; n + 1];
    for k in 0..n {
        let (a, b) = (h * k as f64, h * (k + 1) as f64);
        theta[k + 1] = theta[k] + (b - a) / 6.0 * (theta_rate(a) + 4.0 * theta_rate(0.5 * (a + b)) + theta_rate(b));
    }
    let (mut ea, mut ev, mut v) = (0.0, 0.0, SVector::<f64, 2>::zeros());
    let d = 1e-4;
    for (k, th) in theta.iter().enumerate() {
        let s = h * k as f64;
        let (b, bd) = g.at_phase(s);
        // W' = −(d/ds A_ext(b(s))) b' − A_ext b''
        let da = (ext(g.shape_at_phase(s + d)) - ext(g.shape_at_phase(s - d))) / (2.0 * d);
        let wp = -(da * bd) - ext(b) * second_derivative(g, s);
        let wk = big_w(s);
        let acc = wp + SVector::<f64, 2>::new(-wk[1], wk[0]) * theta_rate(s);
        let weight = simpson(k) * h / 3.0;
        ea += weight * acc.norm_squared();
        ev += weight * wk.norm_squared();
        let (sn, cs) = th.sin_cos();
        v += SVector::<f64, 2>::new(cs * wk[0] - sn * wk[1], sn * wk[0] + cs * wk[1]) * weight;
    }
    // ∫ Rot(θ) w dt = ∫ Rot(Θ) W ds, so v₀ = −(ω/2π) V
    let gauge = [-v[0] * w / TAU, -v[1] * w / TAU];
    (w.powi(3) * ea, w * ev - w / TAU * v.norm_squared(), gauge)
}

#[test]
fn discrete_efforts_match_an_independent_quadrature() {
    let sys = system();
    let g = test_loop();
    let (ea, ev, gauge) = efforts_by_quadrature(&sys, &g, 2000);
    for m in [64, 128, 512] {
        let e = evaluate(&sys, &g, Effort::Acceleration, m).unwrap();
        assert!(
            (e.acceleration_effort - ea).abs() < 1e-7 * ea,
            "{m}: {} vs {ea}",
            e.acceleration_effort
        );
        assert!(
            (e.velocity_effort - ev).abs() < 1e-7 * ev,
            "{m}: {} vs {ev}",
            e.velocity_effort
        );
        // the gauge leaves no net platform drift over a cycle: v₀ = −(1/T) ∫ Rot(θ) w dt
        let size = gauge[0].hypot(gauge[1]);
        assert!(
            (e.gauge[0] - gauge[0]).hypot(e.gauge[1] - gauge[1]) < 1e-6 * size,
            "{m}: {:?} vs {gauge:?}",
            e.gauge
        );
        // the body-frame input is −A_ext ḃ in time
        for n in e.nodes.iter().step_by(7) {
            let s = n.t * g.omega();
            let (b, bd) = g.at_phase(s);
            let want = -(sys.connection_at([b[0], b[1]]).unwrap() * bd) * g.omega();
            assert!((want[0] - n.body_velocity[0]).abs() < 1e-12 && (want[1] - n.body_velocity[1]).abs() < 1e-12);
        }
    }
    // a circle of radius r run k times as fast: E_a ∝ ω³, E_v ∝ ω
    let fast = FourierGait::new(g.mean(), g.cos().to_vec(), g.sin().to_vec(), 2.0 * g.omega()).unwrap();
    let e1 = evaluate(&sys, &g, Effort::Velocity, 128).unwrap();
    let e2 = evaluate(&sys, &fast, Effort::Velocity, 128).unwrap();
    assert!((e2.acceleration_effort / e1.acceleration_effort - 8.0).abs() < 1e-10);
    assert!((e2.velocity_effort / e1.velocity_effort - 2.0).abs() < 1e-10);
}

#[test]
fn effort_and_area_gradients_match_central_differences() {
    let sys = system();
    let g = test_loop();
    let p0 = coefficients(&g);
    for effort in [Effort::Acceleration, Effort::Velocity] {
        let e = evaluate(&sys, &g, effort, 128).unwrap();
        let f = |p: &[f64]| {
            effort_of(
                &evaluate(&sys, &from_coefficients::<2>(p, g.omega()).unwrap(), effort, 128).unwrap(),
                effort,
            )
        };
        let scale = e.gradient.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for j in 0..p0.len() {
            let h = 1e-6;
            let (mut a, mut b) = (p0.clone(), p0.clone());
            a[j] += h;
            b[j] -= h;
            let fd = (f(&a) - f(&b)) / (2.0 * h);
            let exact = e.gradient[j];
            assert!(
                (fd - exact).abs() < 1e-6 * scale,
                "{effort:?} coefficient {j}: {exact} vs {fd}"
            );
        }
    }
    // the signed area: closed form against ½∮(α1 dα2 − α2 dα1) by quadrature, and its gradient
    let (area, grad) = signed_area(&g);
    let n = 4000;
    let quad: f64 = (0..n)
        .map(|k| {
            let (b, bd) = g.at_phase(TAU * k as f64 / n as f64);
            0.5 * (b[0] * bd[1] - b[1] * bd[0]) * TAU / n as f64
        })
        .sum();
    assert!((area - quad).abs() < 1e-12, "{area} vs {quad}");
    for j in 0..p0.len() {
        let h = 1e-5;
        let (mut a, mut b) = (p0.clone(), p0.clone());
        a[j] += h;
        b[j] -= h;
        let fa = signed_area(&from_coefficients::<2>(&a, 1.0).unwrap()).0;
        let fb = signed_area(&from_coefficients::<2>(&b, 1.0).unwrap()).0;
        assert!(((fa - fb) / (2.0 * h) - grad[j]).abs() < 1e-9, "area coefficient {j}");
    }
}

/// Every property a returned design must have, checked independently of the optimiser.
fn certify(sys: &OnPlatform<WheeledChain, 3>, problem: &LoopProblem, d: &LoopDesign) {
    let target = problem.target();
    // the target, met by an independent reconstruction
    let g = &d.gait;
    let achieved = match target {
        Target::Area(_) => signed_area(g).0,
        Target::Displacement { component, .. } => {
            let out = reconstruct(sys.robot(), g, &OdeOptions::with_tolerances(1e-13, 1e-16)).unwrap();
            <[f64; 3]>::from(out.displacement)[component]
        }
    };
    let want = match target {
        Target::Area(a) => a,
        Target::Displacement { value, .. } => value,
    };
    assert!(
        (achieved - want).abs() <= TARGET_TOLERANCE * want.abs(),
        "{achieved} vs {want}"
    );
    assert!((d.achieved - want).abs() <= TARGET_TOLERANCE * want.abs());
    // the naive circle meets it too, and costs more
    if let Target::Area(a) = target {
        assert!((signed_area(&d.naive).0 - a).abs() < 1e-12 * a.abs());
    }
    assert!(d.effort < d.naive_effort, "{} ≥ {}", d.effort, d.naive_effort);
    assert!(d.slacks.iter().all(|s| s.slack > 0.0));
    // dense sampling: both singular sets kept at their clearance on the sides chosen, joints bounded
    let n = 20_000;
    let (mut int_min, mut ext_min, mut extent) = (f64::INFINITY, f64::INFINITY, 0.0f64);
    for k in 0..n {
        let b = g.shape_at_phase(TAU * k as f64 / n as f64);
        int_min = int_min.min(d.sides[0] * sys.robot().singularity_measure(&b));
        ext_min = ext_min.min(d.sides[1] * sys.invertibility([b[0], b[1]]).unwrap());
        extent = extent.max(b.amax());
    }
    let eps = problem.clearance();
    assert!(int_min > eps, "A_int measure {int_min} ≤ {eps}");
    assert!(ext_min > eps, "A_ext invertibility {ext_min} ≤ {eps}");
    assert!(extent <= problem.bound(), "{extent}");
    // the efforts reported are those of the loop, at a finer resolution too
    let e = evaluate(sys, g, problem.effort(), 4 * problem.samples()).unwrap();
    assert!((effort_of(&e, problem.effort()) - d.effort).abs() < 1e-9 * d.effort);
}

/// Drives the passive robot with the design's input for one period from the loop's first shape:
/// the largest distance of the joints from the loop and of the final pose from the loop's
/// displacement, or `None` if the drive stopped at a singular set.
fn drive_error(sys: &OnPlatform<WheeledChain, 3>, d: &LoopDesign, period: f64) -> Option<f64> {
    let g = &d.gait;
    let b0 = g.shape(0.0);
    let opts = DriveOptions {
        sample_dt: period / 200.0,
        ..DriveOptions::default()
    };
    let mut worst: f64 = 0.0;
    let end = drive_input_each(sys, &d.input, [b0[0], b0[1]], period, &opts, &mut |s| {
        let want = g.shape(s.t);
        worst = worst
            .max((s.shape[0] - want[0]).abs())
            .max((s.shape[1] - want[1]).abs());
        assert_eq!(s.input, d.input.input(s.t));
    })
    .unwrap();
    if end.stopped.is_some() {
        return None;
    }
    for (a, b) in end.last.pose.iter().zip(d.displacement) {
        worst = worst.max((a - b).abs());
    }
    Some(worst)
}

/// The drive gain decides whether the open-loop input reproduces its loop: below 1e6 it does
/// (to 1e-6), above 1e12 the integration error is amplified past it.
fn drive_reproduces(sys: &OnPlatform<WheeledChain, 3>, d: &LoopDesign, period: f64) {
    assert!(d.drive_gain >= 1.0 && d.drive_gain.is_finite(), "{}", d.drive_gain);
    let err = drive_error(sys, d, period);
    if d.drive_gain < 1e6 {
        assert!(
            err.is_some_and(|e| e < 1e-6),
            "gain {}: drive error {err:?}",
            d.drive_gain
        );
    } else if d.drive_gain > 1e12 {
        assert!(
            err.is_none_or(|e| e > 1e-6),
            "gain {}: drive error {err:?}",
            d.drive_gain
        );
    }
}

#[test]
fn area_designs_meet_their_target_clear_both_singular_sets_beat_the_circle_and_drive_back() {
    let sys = system();
    let mut reproduced = 0;
    for effort in [Effort::Acceleration, Effort::Velocity] {
        let problem = LoopProblem::new(effort, Target::Area(-0.5), TAU, 3, 2.5, 0.05).unwrap();
        let d = design(&sys, &problem, None).unwrap();
        assert!(d.converged, "{}", d.stop);
        certify(&sys, &problem, &d);
        // well below the circle: the optimum moves along directions A_ext nearly annihilates
        assert!(d.effort < 0.2 * d.naive_effort, "{} vs {}", d.effort, d.naive_effort);
        drive_reproduces(&sys, &d, TAU);
        // the counter-clockwise target, further from the singular set of A_ext: reproducible
        let ccw = LoopProblem::new(effort, Target::Area(0.3), 4.0, 1, 2.0, 0.1).unwrap();
        let d = design(&sys, &ccw, None).unwrap();
        certify(&sys, &ccw, &d);
        assert!(d.drive_gain < 1e6, "{}", d.drive_gain);
        drive_reproduces(&sys, &d, 4.0);
        reproduced += 1;
    }
    assert_eq!(reproduced, 2);
}

#[test]
fn displacement_design_meets_its_target_and_drives_back() {
    let sys = system();
    let problem = LoopProblem::new(
        Effort::Acceleration,
        Target::Displacement {
            component: 0,
            value: 0.05,
        },
        TAU,
        2,
        2.5,
        0.05,
    )
    .unwrap();
    let d = design(&sys, &problem, None).unwrap();
    certify(&sys, &problem, &d);
    assert!((d.displacement[0] - 0.05).abs() <= TARGET_TOLERANCE * 0.05);
    drive_reproduces(&sys, &d, TAU);
    assert!(d.drive_gain < 1e6, "{}", d.drive_gain);
}

#[test]
fn bad_design_input_is_a_typed_error() {
    let area = Target::Area(0.5);
    let bad = |r: Result<LoopProblem, DesignError>, name: &str| match r {
        Err(DesignError::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
        Err(DesignError::Optimize(e)) => assert!(e.to_string().contains(name), "{e}"),
        other => panic!("{name}: {other:?}"),
    };
    let a = Effort::Acceleration;
    bad(LoopProblem::new(a, Target::Area(f64::NAN), 5.0, 1, 1.5, 0.05), "target");
    bad(LoopProblem::new(a, Target::Area(0.0), 5.0, 1, 1.5, 0.05), "target");
    bad(
        LoopProblem::new(
            a,
            Target::Displacement {
                component: 3,
                value: 0.1,
            },
            5.0,
            1,
            1.5,
            0.05,
        ),
        "component",
    );
    bad(
        LoopProblem::new(
            a,
            Target::Displacement {
                component: 0,
                value: f64::INFINITY,
            },
            5.0,
            1,
            1.5,
            0.05,
        ),
        "target",
    );
    for period in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e-320] {
        bad(LoopProblem::new(a, area, period, 1, 1.5, 0.05), "period");
    }
    for bound in [0.0, -1.0, f64::NAN] {
        bad(LoopProblem::new(a, area, 5.0, 1, bound, 0.05), "bound");
    }
    for clearance in [0.0, 1.0, f64::NAN] {
        bad(LoopProblem::new(a, area, 5.0, 1, 1.5, clearance), "clearance");
    }
    for order in [0, 6] {
        bad(LoopProblem::new(a, area, 5.0, order, 1.5, 0.05), "order");
    }
    let ok = LoopProblem::new(a, area, 5.0, 1, 1.5, 0.05).unwrap();
    bad(ok.clone().with_center([2.0, 0.0]), "center");
    bad(ok.clone().with_center([f64::NAN, 0.0]), "center");
    bad(ok.clone().with_samples(33), "samples");
    bad(ok.clone().with_samples(8), "samples");
    bad(ok.clone().with_max_iter(0), "max-iter");
    // unreachable: an area larger than the box, a displacement no loop in the box gives
    let sys = system();
    for target in [
        Target::Area(10.0),
        Target::Displacement {
            component: 0,
            value: 5.0,
        },
    ] {
        let p = LoopProblem::new(a, target, 5.0, 1, 1.5, 0.05).unwrap();
        match design(&sys, &p, None) {
            Err(e @ DesignError::NoFeasibleStart { .. }) => assert!(e.to_string().contains("unreachable"), "{e}"),
            other => panic!("{target:?}: {other:?}"),
        }
    }
    // a loop through the singular set of A_int cannot be evaluated
    let through = FourierGait::new([0.0, 0.0], vec![[1.0, 0.0]], vec![[0.0, 1.0]], 1.0).unwrap();
    assert!(evaluate(&sys, &through, a, 64).is_err());
}

#[test]
fn energy_total_variation_is_the_absolute_work() {
    // E = sin t + t/10 over four periods: ∫|E'| = ∫|cos t + 0.1| dt
    let n = 4 * 64;
    let e: Vec<f64> = (0..=n)
        .map(|k| {
            let t = 4.0 * TAU * k as f64 / n as f64;
            t.sin() + 0.1 * t
        })
        .collect();
    // per period: ∫|cos t + c| = 4 √(1 − c²) + c (2 arcsin c·2 … ) — by fine quadrature
    let m = 4_000_000;
    let exact: f64 = (0..m)
        .map(|k| {
            let t = 4.0 * TAU * (k as f64 + 0.5) / m as f64;
            (t.cos() + 0.1).abs() * 4.0 * TAU / m as f64
        })
        .sum();
    let tv = total_variation(&e);
    assert!((tv - exact).abs() < 1e-5 * exact, "{tv} vs {exact}");
    // a monotone record is its net change
    assert!((total_variation(&[0.0, 1.0, 3.0, 3.5]) - 3.5).abs() < 1e-15);
}

fn beanie_problem() -> BeanieProblem {
    BeanieProblem::new(BeanieParams::default(), 1.0, 40.0, [0.2, 1.5], [0.6, 2.4])
        .unwrap()
        .with_grid(6)
        .unwrap()
}

#[test]
fn beanie_design_beats_a_brute_force_grid_for_both_laws() {
    let p = beanie_problem();
    let mut best = Vec::new();
    for law in Law::BOTH {
        let d = beanie::design(&p, law, None).unwrap();
        assert_eq!(d.law, law);
        assert_eq!(d.grid.len(), 36);
        assert!(d.best.efficiency >= d.grid_best.efficiency);
        // an independent, finer grid offset from the design's
        let n = 11;
        let mut brute = f64::NEG_INFINITY;
        for i in 0..n {
            for j in 0..n {
                let a = 0.2 + 1.3 * (i as f64 + 0.5) / n as f64;
                let w = 0.6 + 1.8 * (j as f64 + 0.5) / n as f64;
                let pt = beanie::evaluate(&p, law, a, w).unwrap();
                brute = brute.max(pt.efficiency);
            }
        }
        assert!(
            d.best.efficiency >= brute,
            "{law:?}: design {} below the brute-force grid's {brute}",
            d.best.efficiency
        );
        // the optimum is a simulated point: evaluating it again gives it back
        let again = beanie::evaluate(&p, law, d.best.amplitude, d.best.omega).unwrap();
        assert_eq!(again, d.best);
        assert!(d.best.momentum > 0.0 && d.best.work > 0.0);
        best.push(d.best);
    }
    // the two laws are different designs
    assert_ne!(best[0], best[1]);
}

#[test]
fn bad_beanie_design_input_is_a_typed_error() {
    let b = BeanieParams::default();
    for (amp, freq, t) in [
        ([0.0, 1.0], [0.5, 2.0], 50.0),
        ([1.0, 0.5], [0.5, 2.0], 50.0),
        ([0.2, f64::NAN], [0.5, 2.0], 50.0),
        ([0.2, 1.0], [-0.5, 2.0], 50.0),
        ([0.2, 1.0], [0.5, 2.0], f64::NAN),
        ([0.2, 1.0], [0.5, 2.0], 10.0),
        ([0.2, 1.0], [0.5, 1e9], 50.0),
    ] {
        assert!(
            matches!(
                BeanieProblem::new(b, 1.0, t, amp, freq),
                Err(DesignError::InvalidParameter { .. })
            ),
            "{amp:?} {freq:?} {t}"
        );
    }
    let bad_beanie = BeanieParams { m: -1.0, ..b };
    assert!(BeanieProblem::new(bad_beanie, 1.0, 50.0, [0.2, 1.0], [0.5, 2.0]).is_err());
    assert!(BeanieProblem::new(b, 0.0, 50.0, [0.2, 1.0], [0.5, 2.0]).is_err());
    let p = beanie_problem();
    assert!(p.clone().with_grid(1).is_err());
    assert!(p.clone().with_initial(f64::NAN, 0.0).is_err());
    assert!(p.clone().with_rtol(1.0).is_err());
    assert!(matches!(
        beanie::evaluate(&p, Law::FixedAxis, f64::NAN, 1.0),
        Err(DesignError::InvalidParameter { .. })
    ));
    assert!(matches!(
        beanie::evaluate(&p, Law::FixedAxis, 0.5, 0.1),
        Err(DesignError::InvalidParameter { .. })
    ));
}
