//! Optimal gaits: the exact gradients against finite differences of the exact reconstruction,
//! the constraints on every returned gait, and the optimiser against a brute-force search over
//! ellipses.

use locomech::connection::LocalConnection;
use locomech::gait::optimize::{
    GaitProblem, Objective, OptimizeError, certify, coefficients, displacement_gradient, from_coefficients, optimize,
    path_length, slacks,
};
use locomech::gait::{EllipseGait, FourierGait, Gait, reconstruct};
use locomech::ode::OdeOptions;
use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
use nalgebra::SMatrix;
use rayon::prelude::*;
use std::f64::consts::TAU;

fn snake() -> WheeledChain {
    WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap()
}

/// A second-order gait below the singular line α1 = α2, away from it.
fn test_gait() -> FourierGait<2> {
    FourierGait::new(
        [0.35, -0.45],
        vec![[-0.3, -0.25], [0.04, -0.03]],
        vec![[0.2, 0.1], [0.02, 0.05]],
        1.0,
    )
    .unwrap()
}

fn x_of(c: &WheeledChain, p: &[f64], opts: &OdeOptions) -> [f64; 3] {
    let g = from_coefficients::<2>(p, 1.0).unwrap();
    reconstruct(c, &g, opts).unwrap().displacement.into()
}

#[test]
fn displacement_gradient_matches_finite_differences() {
    let c = snake();
    let gait = test_gait();
    let opts = OdeOptions::with_tolerances(1e-13, 1e-16);
    // Simpson's rule has converged: four times the nodes change nothing at this accuracy (512
    // nodes are not enough for this second-order gait: they differ from 2048 by 1.4e-10)
    let d = displacement_gradient(&c, &gait, 1024, &opts).unwrap();
    let fine = displacement_gradient(&c, &gait, 4096, &opts).unwrap();
    for k in 0..3 {
        for (a, b) in d.gradient[k].iter().zip(&fine.gradient[k]) {
            assert!((a - b).abs() < 1e-10, "{a} vs {b}");
        }
    }
    let exact: [f64; 3] = reconstruct(&c, &gait, &opts).unwrap().displacement.into();
    for k in 0..3 {
        assert!(
            (d.displacement[k] - exact[k]).abs() < 1e-12,
            "{k}: {:?} vs {exact:?}",
            d.displacement
        );
    }
    let p = coefficients(&gait);
    let h = 1e-5;
    for j in 0..p.len() {
        let (mut a, mut b) = (p.clone(), p.clone());
        a[j] += h;
        b[j] -= h;
        let (fa, fb) = (x_of(&c, &a, &opts), x_of(&c, &b, &opts));
        for k in 0..3 {
            let fd = (fa[k] - fb[k]) / (2.0 * h);
            let g = d.gradient[k][j];
            assert!(
                (fd - g).abs() < 1e-7 * (1.0 + g.abs()),
                "∂{k}/∂p{j}: exact {g}, finite differences {fd}"
            );
        }
    }
}

#[test]
fn path_length_and_slack_gradients_match_finite_differences() {
    let c = snake();
    let gait = test_gait();
    let metric = SMatrix::<f64, 2, 2>::new(2.0, 0.3, 0.3, 1.0);
    let problem = GaitProblem::<2>::new(Objective::X, 2, 1.0, 0.1).unwrap();
    let (len, dl) = path_length(&gait, &metric, 512);
    // the circle of radius r has length 2πr in the identity metric
    let circle = FourierGait::new([0.0, 0.0], vec![[0.3, 0.0]], vec![[0.0, 0.3]], 1.0).unwrap();
    assert!((path_length(&circle, &SMatrix::identity(), 64).0 - TAU * 0.3).abs() < 1e-14);
    let sl = slacks(&c, &gait, &problem, 1.0, 128);
    let p = coefficients(&gait);
    let h = 1e-6;
    for j in 0..p.len() {
        let (mut a, mut b) = (p.clone(), p.clone());
        a[j] += h;
        b[j] -= h;
        let (ga, gb) = (
            from_coefficients::<2>(&a, 1.0).unwrap(),
            from_coefficients::<2>(&b, 1.0).unwrap(),
        );
        let fd = (path_length(&ga, &metric, 512).0 - path_length(&gb, &metric, 512).0) / (2.0 * h);
        assert!((fd - dl[j]).abs() < 1e-7 * (1.0 + len), "∂L/∂p{j}: {} vs {fd}", dl[j]);
        let (sa, sb) = (slacks(&c, &ga, &problem, 1.0, 128), slacks(&c, &gb, &problem, 1.0, 128));
        for (k, s) in sl.iter().enumerate() {
            let fd = (sa[k].slack - sb[k].slack) / (2.0 * h);
            assert!(
                (fd - s.gradient[j]).abs() < 1e-6,
                "{}: ∂/∂p{j} {} vs {fd}",
                s.constraint,
                s.gradient[j]
            );
        }
    }
}

/// The smallest `side · σ − ε` and the largest joint excursion over `n` phases: an
/// independent check of a gait's constraints.
fn dense_check<G: Gait<2>>(c: &WheeledChain, g: &G, side: f64, n: usize) -> (f64, f64) {
    (0..n).fold((f64::INFINITY, 0.0f64), |(m, e), k| {
        let b = g.shape_at_phase(TAU * k as f64 / n as f64);
        (m.min(side * c.singularity_measure(&b)), e.max(b.amax()))
    })
}

#[test]
fn returned_gaits_keep_every_constraint() {
    let c = snake();
    for (objective, order, bound, clearance) in [
        (Objective::X, 1, 1.0, 0.1),
        (Objective::Theta, 1, 0.8, 0.2),
        (Objective::Efficiency, 1, 1.0, 0.05),
        (Objective::Y, 2, 1.0, 0.1),
    ] {
        let problem = GaitProblem::<2>::new(objective, order, bound, clearance).unwrap();
        let o = optimize(&c, &problem, None).unwrap();
        let (sigma, extent) = dense_check(&c, &o.gait, o.side, 20_000);
        assert!(sigma > clearance, "{objective:?}: σ {sigma} ≤ ε {clearance}");
        assert!(extent <= bound, "{objective:?}: a joint reaches {extent} > {bound}");
        assert!(o.slacks.iter().all(|s| s.slack > 0.0));
        // the optimum is reconstructed without any crossing of the singular set
        let out = reconstruct(&c, &o.gait, &problem.ode_options()).unwrap();
        assert!(out.crossings.is_empty());
        assert_eq!(<[f64; 3]>::from(out.displacement), o.displacement);
        assert!(o.objective > 0.0, "{objective:?}: {}", o.objective);
    }
}

#[test]
fn a_violating_gait_is_a_typed_error() {
    let c = snake();
    let problem = GaitProblem::<2>::new(Objective::X, 1, 1.0, 0.1).unwrap();
    // a centred circle crosses α1 = α2 (removably): it breaks the clearance
    let circle = FourierGait::new([0.0, 0.0], vec![[0.5, 0.0]], vec![[0.0, 0.5]], 1.0).unwrap();
    for side in [1.0, -1.0] {
        let e = certify(&c, &circle, &problem, side).unwrap_err();
        assert!(
            matches!(e, OptimizeError::ConstraintViolated { ref constraint, .. } if constraint.contains("clearance")),
            "{e}"
        );
    }
    // inside the clearance but beyond the joint bound
    let wide = FourierGait::new([0.6, -0.6], vec![[0.45, 0.0]], vec![[0.0, 0.1]], 1.0).unwrap();
    let e = certify(&c, &wide, &problem, 1.0).unwrap_err();
    assert!(
        matches!(e, OptimizeError::ConstraintViolated { ref constraint, .. } if constraint == "upper bound on joint 1"),
        "{e}"
    );
    for bad in [
        GaitProblem::<2>::new(Objective::X, 0, 1.0, 0.1),
        GaitProblem::<2>::new(Objective::X, 1, f64::NAN, 0.1),
        GaitProblem::<2>::new(Objective::X, 1, 1.0, 0.0),
        GaitProblem::<2>::new(Objective::X, 1, 1.0, 1.0),
    ] {
        assert!(matches!(bad, Err(OptimizeError::InvalidParameter { .. })));
    }
    let p = GaitProblem::<2>::new(Objective::X, 1, 1.0, 0.1).unwrap();
    assert!(
        p.clone()
            .with_metric(SMatrix::<f64, 2, 2>::new(1.0, 2.0, 2.0, 1.0))
            .is_err()
    );
    assert!(
        p.clone()
            .with_metric(SMatrix::<f64, 2, 2>::new(1.0, 0.1, 0.0, 1.0))
            .is_err()
    );
    assert!(p.with_max_iter(0).is_err());
    // no shape within B/2 = 0.05 of the straight snake keeps |σ| > 0.9
    let thin = GaitProblem::<2>::new(Objective::X, 1, 0.1, 0.9).unwrap();
    assert!(matches!(
        optimize(&c, &thin, None),
        Err(OptimizeError::NoFeasibleStart { .. })
    ));
}

/// Whether an ellipse keeps `side · σ > ε` on 1024 phases (an independent check).
fn clear(c: &WheeledChain, g: &EllipseGait, side: f64, clearance: f64) -> bool {
    dense_check(c, g, side, 1024).0 > clearance
}

/// The largest `B2` for which the ellipse `(c1 + B1 cos s, c2 + B2 cos(s − φ))` with the upper
/// bound of joint 1 and the lower bound of joint 2 active (`c1 = B − B1`, `c2 = −B + B2`) keeps
/// the clearance (bisection); `None` if none does.
fn boundary_b2(c: &WheeledChain, b1: f64, phi: f64, bound: f64, clearance: f64, side: f64) -> Option<f64> {
    let ok = |b2: f64| {
        EllipseGait::new([bound - b1, -bound + b2], [b1, b2], phi, 1.0).is_ok_and(|g| clear(c, &g, side, clearance))
    };
    if !ok(1e-9) {
        return None;
    }
    let (mut lo, mut hi) = (1e-9, bound);
    if ok(hi) {
        return Some(hi);
    }
    for _ in 0..34 {
        let mid = 0.5 * (lo + hi);
        if ok(mid) { lo = mid } else { hi = mid }
    }
    Some(lo)
}

/// `x(T)` of that boundary ellipse started at phase `ψ` of joint 1 (the net displacement in
/// the initial frame depends on where the cycle starts: `g(T)` is conjugated by `g(ψ)`).
fn boundary_x(c: &WheeledChain, b1: f64, b2: f64, phi: f64, psi: f64, bound: f64) -> f64 {
    FourierGait::harmonic([bound - b1, -bound + b2], [b1, b2], [psi, psi + phi], 1.0)
        .ok()
        .and_then(|g| reconstruct(c, &g, &OdeOptions::with_tolerances(1e-10, 1e-13)).ok())
        .map_or(f64::NEG_INFINITY, |o| o.displacement.x)
}

/// A brute-force maximum of `x(T)` over the ellipses with both bounds and the clearance
/// active: an `n³` grid over `(B1, φ, ψ)`, then 3³ grids about the best, halving the spacing
/// whenever the centre stays best.
fn brute_force(c: &WheeledChain, bound: f64, clearance: f64, side: f64, n: usize) -> (f64, [f64; 3]) {
    let score = |v: [f64; 3]| {
        if !(v[0] > 0.0 && v[0] <= bound) {
            return f64::NEG_INFINITY;
        }
        boundary_b2(c, v[0], v[1], bound, clearance, side)
            .map_or(f64::NEG_INFINITY, |b2| boundary_x(c, v[0], b2, v[1], v[2], bound))
    };
    let axis = |k: usize, span: f64| span * k as f64 / n as f64;
    // the clearance does not depend on ψ: one bisection per (B1, φ)
    let curves: Vec<(f64, f64, Option<f64>)> = (0..n * n)
        .into_par_iter()
        .map(|i| {
            let (b1, phi) = (bound * ((i % n) as f64 + 0.5) / n as f64, axis(i / n, TAU));
            (b1, phi, boundary_b2(c, b1, phi, bound, clearance, side))
        })
        .collect();
    let pick = |a: (f64, [f64; 3]), b: (f64, [f64; 3])| if b.0 > a.0 { b } else { a };
    let mut best = curves
        .par_iter()
        .flat_map_iter(|&(b1, phi, b2)| {
            (0..n).map(move |k| {
                let psi = axis(k, TAU);
                (
                    b2.map_or(f64::NEG_INFINITY, |b2| boundary_x(c, b1, b2, phi, psi, bound)),
                    [b1, phi, psi],
                )
            })
        })
        .reduce(|| (f64::NEG_INFINITY, [0.0; 3]), pick);
    let mut h = [bound / n as f64, TAU / n as f64, TAU / n as f64];
    while h[0] > 1e-8 {
        let around: Vec<[f64; 3]> = (0..27)
            .map(|i| std::array::from_fn(|k| best.1[k] + h[k] * (((i / 3usize.pow(k as u32)) % 3) as f64 - 1.0)))
            .collect();
        let next = around.par_iter().map(|v| (score(*v), *v)).reduce(|| best, pick);
        if next.0 > best.0 {
            best = next;
        } else {
            h = h.map(|v| v * 0.5);
        }
    }
    best
}

/// The brute force searches the ellipses on which the optimiser's optimum lies (upper bound of
/// joint 1, lower bound of joint 2 and the clearance active, as its slacks show) by grids and
/// bisection alone: no gradient, no optimiser, an independent clearance check.
#[test]
fn optimiser_reaches_the_brute_force_optimum_over_ellipses() {
    let c = snake();
    let (bound, clearance) = (1.0, 0.1);
    let problem = GaitProblem::<2>::new(Objective::X, 1, bound, clearance).unwrap();
    let o = optimize(&c, &problem, None).unwrap();
    assert!(o.converged, "{}", o.stop);
    let slack = |name: &str| o.slacks.iter().find(|s| s.constraint == name).unwrap().slack;
    for active in [
        "upper bound on joint 1",
        "lower bound on joint 2",
        "clearance from the singular set",
    ] {
        assert!(slack(active) < 1e-5, "{active}: {}", slack(active));
    }
    let n = if std::env::var_os("LOCOMECH_FULL_TESTS").is_some() {
        32
    } else {
        10
    };
    let (x, v) = brute_force(&c, bound, clearance, o.side, n);
    assert!(
        (x - o.displacement[0]).abs() < 1e-4,
        "brute force {x} at (B1, φ, ψ) = {v:?}, optimiser {} at {:?}",
        o.displacement[0],
        coefficients(&o.gait)
    );
}

/// An ellipse below the singular line, inside `|b_i| ≤ 1` and clear of the line: its
/// displacement is a target known to be reachable, at its own path length or less.
fn known_gait() -> FourierGait<2> {
    FourierGait::harmonic([0.45, -0.45], [0.3, 0.3], [0.0, -1.2], 1.0).unwrap()
}

#[test]
fn a_target_is_reached_at_least_cost() {
    let c = snake();
    let opts = OdeOptions::with_tolerances(1e-12, 1e-15);
    let known = known_gait();
    let (bound, clearance) = (1.0, 0.1);
    assert!(dense_check(&c, &known, 1.0, 4096).0 > clearance);
    let goal: [f64; 3] = reconstruct(&c, &known, &opts).unwrap().displacement.into();
    let (known_cost, _) = path_length(&known, &SMatrix::identity(), 1024);
    let mut costs = Vec::new();
    for scale in [1.0, 0.5] {
        let target = goal.map(|v| v * scale);
        let problem = GaitProblem::<2>::reach(target, 1, bound, clearance).unwrap();
        let o = optimize(&c, &problem, None).unwrap();
        assert!(o.converged, "{}", o.stop);
        // an independent reconstruction at a tighter tolerance reaches the target
        let reached: [f64; 3] = reconstruct(&c, &o.gait, &opts).unwrap().displacement.into();
        for k in 0..3 {
            assert!(
                (reached[k] - target[k]).abs() < 2e-7,
                "scale {scale}: reached {reached:?}, target {target:?}"
            );
        }
        let (sigma, extent) = dense_check(&c, &o.gait, o.side, 20_000);
        assert!(sigma > clearance && extent <= bound, "σ {sigma}, extent {extent}");
        // the reported cost is the gait's path length, and the objective is that cost
        let (len, _) = path_length(&o.gait, &SMatrix::identity(), 1024);
        assert!((len - o.cost).abs() < 1e-12 && o.objective == o.cost);
        costs.push(o.cost);
    }
    // the known gait reaches the full target: the least cost is no larger
    assert!(
        costs[0] <= known_cost + 1e-9,
        "{} vs the known gait's {known_cost}",
        costs[0]
    );
    assert!(costs[1] < costs[0], "half the target costs {} ≥ {}", costs[1], costs[0]);
}

#[test]
fn an_unreachable_target_is_a_typed_error() {
    let c = snake();
    // the largest x per cycle of an order-1 gait within |b_i| ≤ 1 is about 2.08
    let problem = GaitProblem::<2>::reach([5.0, 0.0, 0.0], 1, 1.0, 0.1).unwrap();
    match optimize(&c, &problem, None) {
        Err(OptimizeError::Unreachable {
            target,
            closest,
            residual,
        }) => {
            assert_eq!(target, [5.0, 0.0, 0.0]);
            assert!(residual > 1.0 && closest[0] < 4.0, "{closest:?} {residual}");
            let msg = OptimizeError::Unreachable {
                target,
                closest,
                residual,
            }
            .to_string();
            assert!(msg.contains("not reached") && !msg.contains('\n'), "{msg}");
        }
        other => panic!("{other:?}"),
    }
    for bad in [[0.0; 3], [f64::NAN, 0.0, 0.0]] {
        assert!(matches!(
            GaitProblem::<2>::reach(bad, 1, 1.0, 0.1),
            Err(OptimizeError::InvalidParameter { name: "target", .. })
        ));
    }
    assert!(matches!(
        GaitProblem::<2>::new(Objective::Target, 1, 1.0, 0.1),
        Err(OptimizeError::InvalidParameter { name: "objective", .. })
    ));
    let p = GaitProblem::<2>::reach([0.5, 0.0, 0.0], 1, 1.0, 0.1).unwrap();
    assert!(p.clone().with_target_tolerance(0.0).is_err());
    assert_eq!(p.with_target_tolerance(1e-6).unwrap().target_tolerance(), 1e-6);
}
