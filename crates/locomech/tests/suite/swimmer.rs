//! Drag-dominated swimmers (resistive force theory): the connection, its exterior derivative,
//! brackets, power metric, gaits and flow drift against the SymPy oracle
//! `../oracle/swimmer_oracle.py` (which integrates the drag of every link element of an
//! explicit world-frame chain); symmetries of the connection and of gaits; the small-amplitude
//! law; bad input.

use crate::oracle_json::{array, case, flat, nums, rel_err};
use locomech::connection::{ConnectionError, LocalConnection, joint_pairs};
use locomech::gait::{FourierGait, Gait, Reversed, reconstruct, stokes};
use locomech::lie::Pose;
use locomech::ode::OdeOptions;
use locomech::system::viscous_chain::{Drag, ViscousChain, ViscousChainError, ViscousLink};
use locomech::system::wheeled_chain::BodyFrame;
use nalgebra::SVector;
use serde_json::Value;
use std::f64::consts::{FRAC_PI_2, PI};

const TOL: f64 = 1e-12;
const GAIT_TOL: f64 = 1e-10;

fn reference() -> Value {
    serde_json::from_str(include_str!("../oracle/swimmer_reference.json")).unwrap()
}

fn swimmer_of<const NB: usize>(case: &Value) -> ViscousChain<NB> {
    let links = case["links"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| ViscousLink {
            length: l["length"].as_f64().unwrap(),
            drag: Drag::new(l["tangential"].as_f64().unwrap(), l["normal"].as_f64().unwrap()).unwrap(),
        })
        .collect();
    let index = usize::try_from(case["frame"]["link"].as_u64().unwrap()).unwrap();
    let offset = case["frame"]["offset"].as_f64().unwrap();
    let frame = if index == 0 && offset == 0.0 {
        BodyFrame::Link1
    } else {
        BodyFrame::Link { index, offset }
    };
    ViscousChain::<NB>::from_links(links, frame).unwrap()
}

fn purcell() -> ViscousChain<2> {
    ViscousChain::purcell(2.0, BodyFrame::Middle).unwrap()
}

fn opts() -> OdeOptions {
    OdeOptions::with_tolerances(1e-12, 1e-15)
}

/// `[A, dA, bracket, power metric]` errors of a case, asserted below [`TOL`].
fn connection_errors<const NB: usize>(case: &Value) -> [f64; 4] {
    let sw = swimmer_of::<NB>(case);
    let pairs: Vec<(usize, usize)> = joint_pairs::<NB>().collect();
    let mut worst = [0.0f64; 4];
    for p in case["points"].as_array().unwrap() {
        let b = array::<NB>(&p["shape"]);
        let jac = sw.jacobian(b).unwrap();
        let a: Vec<f64> = (0..3)
            .flat_map(|i| (0..NB).map(move |k| (i, k)))
            .map(|ik| jac.value[ik])
            .collect();
        let direct = sw.connection_at(b).unwrap();
        let a2: Vec<f64> = (0..3)
            .flat_map(|i| (0..NB).map(move |k| (i, k)))
            .map(|ik| direct[ik])
            .collect();
        let want = flat(&p["A"]);
        let e_a = rel_err(&a, &want).max(rel_err(&a2, &want));
        let mut da = Vec::new();
        let mut da_default = Vec::new();
        let mut br = Vec::new();
        for &(i, j) in &pairs {
            da.extend(jac.pair(i, j).iter());
            da_default.extend(sw.exterior_derivative_pair(b, i, j).unwrap().iter());
            br.extend(jac.bracket(i, j).iter());
        }
        let e_da = rel_err(&da, &flat(&p["dA"])).max(rel_err(&da_default, &flat(&p["dA"])));
        let e_br = rel_err(&br, &flat(&p["bracket"]));
        let m = sw.power_metric(&SVector::<f64, NB>::from(b)).unwrap();
        let m: Vec<f64> = (0..NB)
            .flat_map(|i| (0..NB).map(move |k| (i, k)))
            .map(|ik| m[ik])
            .collect();
        let e_m = rel_err(&m, &flat(&p["power_metric"]));
        for (w, e) in worst.iter_mut().zip([e_a, e_da, e_br, e_m]) {
            *w = w.max(e);
        }
        assert!(
            [e_a, e_da, e_br, e_m].iter().all(|e| *e <= TOL),
            "{} at {b:?}: A {e_a:e}, dA {e_da:e}, bracket {e_br:e}, power metric {e_m:e}",
            case["name"]
        );
    }
    worst
}

#[test]
fn swimmer_connections_match_the_sympy_oracle() {
    let data = reference();
    for name in ["purcell-middle", "purcell-link1"] {
        let w = connection_errors::<2>(case(&data, name));
        eprintln!(
            "{name}: A {:.1e}, dA {:.1e}, bracket {:.1e}, M {:.1e}",
            w[0], w[1], w[2], w[3]
        );
    }
    let w = connection_errors::<3>(case(&data, "four-link-nonuniform"));
    eprintln!(
        "four-link: A {:.1e}, dA {:.1e}, bracket {:.1e}, M {:.1e}",
        w[0], w[1], w[2], w[3]
    );
}

#[test]
fn purcell_gaits_match_the_oracle() {
    let data = reference();
    let c = case(&data, "purcell-middle");
    let sw = swimmer_of::<2>(c);
    for g in c["gaits"].as_array().unwrap() {
        let gait = FourierGait::harmonic(
            array::<2>(&g["center"]),
            array::<2>(&g["amplitude"]),
            array::<2>(&g["phases"]),
            1.0,
        )
        .unwrap();
        let out = reconstruct(&sw, &gait, &opts()).unwrap();
        let got: [f64; 3] = out.displacement.into();
        let want = nums(&g["displacement"]);
        let e = rel_err(&got, &want);
        assert!(e <= GAIT_TOL, "{got:?} vs {want:?}: {e:e}");
    }
}

#[test]
fn flow_drift_matches_the_oracle() {
    let data = reference();
    let check = |sw_xi: &dyn Fn(&Value) -> SVector<f64, 3>, entries: &Value| {
        for e in entries.as_array().unwrap() {
            let got = sw_xi(e);
            let want = nums(&e["xi"]);
            let err = rel_err(got.as_slice(), &want);
            assert!(err <= TOL, "{e}: {got:?} vs {want:?}: {err:e}");
        }
    };
    let flow = |e: &Value| {
        let p = nums(&e["pose"]);
        let g = e["gradient"].as_array().unwrap();
        let row = |r: usize| -> [f64; 2] { array::<2>(&g[r]) };
        (
            Pose::new(p[0], p[1], p[2]),
            array::<2>(&e["velocity"]),
            [row(0), row(1)],
        )
    };
    let c = case(&data, "purcell-middle");
    let sw = swimmer_of::<2>(c);
    check(
        &|e| {
            let (pose, u, g) = flow(e);
            sw.flow_twist(array::<2>(&e["shape"]), &pose, u, g).unwrap()
        },
        &c["linear_flow"],
    );
    let c4 = case(&data, "four-link-nonuniform");
    let sw4 = swimmer_of::<3>(c4);
    check(
        &|e| {
            let (pose, u, g) = flow(e);
            sw4.flow_twist(array::<3>(&e["shape"]), &pose, u, g).unwrap()
        },
        &c4["linear_flow"],
    );
    // the heading rate of rigid shapes in shear, at several headings
    for s in c["shear"].as_array().unwrap() {
        let b = array::<2>(&s["shape"]);
        let gamma = s["gamma"].as_f64().unwrap();
        for r in s["rates"].as_array().unwrap() {
            let th = r["theta"].as_f64().unwrap();
            let xi = sw
                .flow_twist(b, &Pose::new(0.3, 0.0, th), [0.0; 2], [[0.0, gamma], [0.0, 0.0]])
                .unwrap();
            let want = r["theta_dot"].as_f64().unwrap();
            assert!((xi[2] - want).abs() <= 1e-14, "{b:?} θ = {th}: {} vs {want}", xi[2]);
        }
    }
}

/// `g⁻¹` as `[x, y, θ]`.
fn inverse(g: [f64; 3]) -> [f64; 3] {
    Pose::new(g[0], g[1], g[2]).inverse().into()
}

#[test]
fn reversing_a_gait_inverts_its_displacement_and_mirroring_mirrors_it() {
    let sw = purcell();
    for (c, amp, ph) in [
        ([0.0, 0.0], [1.0, 1.0], [0.0, FRAC_PI_2]),
        ([0.4, -0.3], [0.6, 0.9], [0.0, 2.1]),
        ([-0.2, 0.5], [0.3, 0.2], [0.0, -1.0]),
    ] {
        let gait = FourierGait::harmonic(c, amp, ph, 1.0).unwrap();
        let g: [f64; 3] = reconstruct(&sw, &gait, &opts()).unwrap().displacement.into();
        let back: [f64; 3] = reconstruct(&sw, &Reversed(gait.clone()), &opts())
            .unwrap()
            .displacement
            .into();
        let want = inverse(g);
        assert!(rel_err(&back, &want) < 1e-10, "reversed {back:?} vs g⁻¹ {want:?}");
        // the mirror image b → −b (reflection across the middle link's axis): (x, −y, −θ)
        let mirror = FourierGait::harmonic([-c[0], -c[1]], [-amp[0], -amp[1]], ph, 1.0).unwrap();
        let m: [f64; 3] = reconstruct(&sw, &mirror, &opts()).unwrap().displacement.into();
        assert!(rel_err(&m, &[g[0], -g[1], -g[2]]) < 1e-10, "mirror {m:?} vs {g:?}");
    }
}

#[test]
fn scaling_drag_keeps_the_connection_and_scaling_lengths_scales_translation() {
    let sw = purcell();
    let shapes = [[0.3, -0.7], [1.2, 0.4], [-2.0, 2.5], [0.0, 0.0]];
    for factor in [1e-6, 0.37, 5.0, 1e8] {
        let scaled = sw.with_drag_scaled(factor).unwrap();
        for b in shapes {
            let a = sw.connection_at(b).unwrap();
            let a2 = scaled.connection_at(b).unwrap();
            assert!((a - a2).amax() <= 4.0 * f64::EPSILON * a.amax(), "{factor} at {b:?}");
            // the power scales with the drag
            let m = sw.power_metric(&SVector::from(b)).unwrap();
            let m2 = scaled.power_metric(&SVector::from(b)).unwrap();
            assert!((m2 - m * factor).amax() <= 1e-14 * m2.amax(), "{factor} at {b:?}");
        }
    }
    for lambda in [1e-3, 0.5, 7.0, 1e4] {
        let links = vec![
            ViscousLink {
                length: lambda,
                drag: Drag::with_ratio(2.0).unwrap()
            };
            3
        ];
        let big = ViscousChain::<2>::from_links(links, BodyFrame::Middle).unwrap();
        for b in shapes {
            let a = sw.connection_at(b).unwrap();
            let a2 = big.connection_at(b).unwrap();
            for k in 0..2 {
                for r in 0..2 {
                    assert!((a2[(r, k)] - lambda * a[(r, k)]).abs() <= 1e-14 * lambda * a.amax());
                }
                assert!((a2[(2, k)] - a[(2, k)]).abs() <= 1e-14 * a.amax());
            }
            let m = sw.power_metric(&SVector::from(b)).unwrap();
            let m2 = big.power_metric(&SVector::from(b)).unwrap();
            assert!((m2 - m * lambda.powi(3)).amax() <= 1e-13 * m2.amax());
        }
        // a gait's translation scales with the lengths, its rotation does not
        let gait = FourierGait::harmonic([0.2, 0.1], [0.8, 0.7], [0.0, 1.7], 1.0).unwrap();
        let g: [f64; 3] = reconstruct(&sw, &gait, &opts()).unwrap().displacement.into();
        let g2: [f64; 3] = reconstruct(&big, &gait, &opts()).unwrap().displacement.into();
        assert!(rel_err(&g2, &[lambda * g[0], lambda * g[1], g[2]]) < 1e-10);
    }
}

#[test]
fn frames_change_the_connection_but_not_the_power_or_the_curvature_of_the_rotation() {
    let middle = purcell();
    let link1 = middle.with_frame(BodyFrame::Link1).unwrap();
    let com = middle
        .with_frame(BodyFrame::CentreOfMass {
            masses: vec![1.0, 1.0, 1.0],
        })
        .unwrap();
    for b in [[0.3, -0.7], [1.2, 0.4]] {
        let bv = SVector::from(b);
        let m = middle.power_metric(&bv).unwrap();
        for other in [&link1, &com] {
            assert!((other.power_metric(&bv).unwrap() - m).amax() < 1e-14);
            // dA_θ is the same in every frame whose heading differs by a function of the shape
            let d = middle.exterior_derivative(b).unwrap();
            let d2 = other.exterior_derivative(b).unwrap();
            assert!((d[2] - d2[2]).abs() < 1e-13, "{d} {d2}");
        }
        // the power of a shape velocity is positive
        assert!(middle.power(b, [0.3, -0.2]).unwrap() > 0.0);
    }
}

#[test]
fn small_gaits_move_by_the_stokes_coefficient_times_the_area() {
    let sw = purcell();
    for b0 in [[0.0, 0.0], [0.5, -0.4]] {
        let jac = sw.jacobian(b0).unwrap();
        // counter-clockwise circle of radius ε: g(T) ≈ π ε² (−dA + [A1, A2])
        let coefficient = (-jac.pair(0, 1) + jac.bracket(0, 1)) * PI;
        let mut errors = Vec::new();
        for eps in [1e-1, 1e-2, 1e-3] {
            let gait = FourierGait::harmonic(b0, [eps, eps], [0.0, FRAC_PI_2], 1.0).unwrap();
            let g: [f64; 3] = reconstruct(&sw, &gait, &opts()).unwrap().displacement.into();
            let per_area: Vec<f64> = g.iter().map(|v| v / (eps * eps)).collect();
            let e = rel_err(&per_area, coefficient.as_slice());
            errors.push(e);
            // and the engine's own Stokes estimate agrees with the loop to second order
            let st = stokes(&sw, &gait, &[], 1e-12);
            let plain = st.bracket_corrected.unwrap();
            assert!(rel_err(&plain, &g) < 10.0 * eps, "{b0:?} ε = {eps}: {plain:?} vs {g:?}");
        }
        // the per-area displacement converges to the coefficient at first order or better
        assert!(errors[2] < 1e-2 && errors[2] < 0.2 * errors[1], "{b0:?}: {errors:?}");
        eprintln!("{b0:?}: π(−dA + [A1,A2]) = {coefficient:?}, errors {errors:?}");
    }
}

#[test]
fn displacement_grows_with_the_square_of_the_amplitude() {
    let sw = purcell();
    let at = |a: f64| -> f64 {
        let gait = FourierGait::harmonic([0.0, 0.0], [a, a], [0.0, FRAC_PI_2], 1.0).unwrap();
        reconstruct(&sw, &gait, &opts()).unwrap().displacement.x
    };
    let (x1, x2) = (at(1e-2), at(2e-2));
    assert!((x2 / x1 - 4.0).abs() < 1e-2, "{x1} {x2}");
}

#[test]
fn bad_swimmers_are_typed_errors() {
    assert!(ViscousChain::purcell(0.0, BodyFrame::Middle).is_err());
    assert!(ViscousChain::purcell(-2.0, BodyFrame::Middle).is_err());
    assert!(ViscousChain::purcell(f64::NAN, BodyFrame::Middle).is_err());
    assert!(Drag::new(-1.0, 2.0).is_err() && Drag::new(1.0, 0.0).is_err() && Drag::new(f64::INFINITY, 1.0).is_err());
    let link = |length: f64| ViscousLink {
        length,
        drag: Drag::with_ratio(2.0).unwrap(),
    };
    let e = ViscousChain::<2>::from_links(vec![link(1.0), link(f64::NAN), link(1.0)], BodyFrame::Middle).unwrap_err();
    assert!(matches!(e, ViscousChainError::Chain(_)), "{e}");
    assert!(e.to_string().contains("R2"), "{e}");
    assert!(ViscousChain::<2>::from_links(vec![link(1.0), link(1.0)], BodyFrame::Middle).is_err());
    assert!(ViscousChain::<2>::from_links(vec![link(1.0); 3], BodyFrame::Link { index: 3, offset: 0.0 }).is_err());
    // a drag that does not slow sliding along the links: the straight shape is singular
    let slide = ViscousLink {
        length: 1.0,
        drag: Drag::new(0.0, 2.0).unwrap(),
    };
    let sw = ViscousChain::<2>::from_links(vec![slide; 3], BodyFrame::Middle).unwrap();
    match sw.connection_at([0.0, 0.0]) {
        Err(ConnectionError::SingularShape { shape, reason }) => {
            assert_eq!(shape, vec![0.0, 0.0]);
            assert!(reason.contains("drag"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    assert!(sw.power_metric(&SVector::from([0.0, 0.0])).is_err());
    assert!(
        sw.flow_twist([0.0, 0.0], &Pose::identity(), [1.0, 0.0], [[0.0; 2]; 2])
            .is_err()
    );
    // and a bent one is not
    assert!(sw.connection_at([0.5, 0.2]).is_ok());
    assert!(sw.singularity_measure(&SVector::from([0.0, 0.0])).abs() < 1e-12);
    // non-finite shapes and flows
    assert!(purcell().connection_at([f64::NAN, 0.0]).is_err());
    assert!(
        purcell()
            .flow_twist([0.1, 0.2], &Pose::identity(), [f64::NAN, 0.0], [[0.0; 2]; 2])
            .is_err()
    );
    assert!(purcell().power_metric(&SVector::from([f64::INFINITY, 0.0])).is_err());
}

#[test]
fn a_two_link_swimmer_cannot_swim_scallop_theorem() {
    let link = ViscousLink {
        length: 1.0,
        drag: Drag::with_ratio(2.0).unwrap(),
    };
    let sw = ViscousChain::<1>::from_links(vec![link, link], BodyFrame::Link1).unwrap();
    let gait = FourierGait::harmonic([0.3], [0.9], [0.0], 1.0).unwrap();
    let g = reconstruct(&sw, &gait, &opts()).unwrap().displacement;
    assert!(g.x.abs() < 1e-12 && g.y.abs() < 1e-12 && g.theta.abs() < 1e-12, "{g:?}");
    assert_eq!(gait.period(), 2.0 * PI);
}

#[test]
fn power_metric_partials_and_path_length_gradient_match_finite_differences() {
    use locomech::connection::metric::{MetricField, ShapeMetric};
    use locomech::gait::optimize::{coefficients, from_coefficients, path_length, path_length_in};
    let sw = purcell();
    let b = [0.4, -0.9];
    let (m, dm) = sw.metric_with_partials(b).unwrap();
    let h = 1e-6;
    for k in 0..2 {
        let (mut bp, mut bm) = (b, b);
        bp[k] += h;
        bm[k] -= h;
        let fd =
            (sw.power_metric(&SVector::from(bp)).unwrap() - sw.power_metric(&SVector::from(bm)).unwrap()) / (2.0 * h);
        assert!((fd - dm[k]).amax() < 1e-8, "∂M/∂b{k}: {} vs {fd}", dm[k]);
    }
    assert!(m.cholesky().is_some(), "the power metric is positive definite: {m}");
    let metric = ShapeMetric::Field(std::sync::Arc::new(sw.clone()));
    assert_eq!(metric.name(), "power");
    let gait = FourierGait::new(
        [0.2, -0.1],
        vec![[0.5, 0.3], [0.05, -0.02]],
        vec![[0.1, -0.4], [0.03, 0.01]],
        1.0,
    )
    .unwrap();
    let (len, grad) = path_length_in(&gait, &metric, 512).unwrap();
    let (fine, _) = path_length_in(&gait, &metric, 2048).unwrap();
    assert!((len - fine).abs() < 1e-12 * len, "{len} vs {fine}");
    let p = coefficients(&gait);
    let h = 1e-6;
    for j in 0..p.len() {
        let (mut a, mut c) = (p.clone(), p.clone());
        a[j] += h;
        c[j] -= h;
        let la = path_length_in(&from_coefficients::<2>(&a, 1.0).unwrap(), &metric, 512)
            .unwrap()
            .0;
        let lc = path_length_in(&from_coefficients::<2>(&c, 1.0).unwrap(), &metric, 512)
            .unwrap()
            .0;
        let fd = (la - lc) / (2.0 * h);
        assert!(
            (fd - grad[j]).abs() < 1e-7 * (1.0 + grad[j].abs()),
            "∂L/∂p{j}: {} vs {fd}",
            grad[j]
        );
    }
    // a constant metric gives the plain path length
    let g = nalgebra::SMatrix::<f64, 2, 2>::new(2.0, 0.3, 0.3, 1.0);
    assert_eq!(
        path_length_in(&gait, &ShapeMetric::Constant(g), 256).unwrap(),
        path_length(&gait, &g, 256)
    );
}

#[test]
fn the_most_efficient_gait_in_the_power_metric_is_certified_and_costs_its_path_length() {
    use locomech::gait::optimize::{GaitProblem, Objective, optimize, path_length_in};
    use locomech::system::kinematic::KinematicChain;
    let chain = KinematicChain::from(purcell());
    let metric = chain.power_metric().unwrap();
    let problem = GaitProblem::<2>::new(Objective::Efficiency, 1, 1.0, 0.1)
        .unwrap()
        .with_rtol(1e-8)
        .unwrap()
        .with_shape_metric(metric.clone())
        .unwrap();
    let o = optimize(&chain, &problem, None).unwrap();
    assert!(o.converged, "{}", o.stop);
    let (cost, _) = path_length_in(&o.gait, &metric, 1024).unwrap();
    assert!((cost - o.cost).abs() < 1e-9 * cost);
    assert!((o.efficiency - o.displacement[0] / o.cost).abs() < 1e-12);
    // each optimum is the more efficient in its own metric
    let plain = optimize(&chain, &problem_identity().with_rtol(1e-8).unwrap(), None).unwrap();
    let plain_in_power = plain.displacement[0] / path_length_in(&plain.gait, &metric, 1024).unwrap().0;
    let power_in_identity = o.displacement[0] / path_length_in(&o.gait, problem_identity().metric(), 1024).unwrap().0;
    assert!(o.efficiency > plain_in_power, "{} vs {plain_in_power}", o.efficiency);
    assert!(
        plain.efficiency > power_in_identity,
        "{} vs {power_in_identity}",
        plain.efficiency
    );
    eprintln!(
        "power: x = {}, cost {}, efficiency {}; identity: x = {}, cost {}, efficiency {}",
        o.displacement[0], o.cost, o.efficiency, plain.displacement[0], plain.cost, plain.efficiency
    );
}

fn problem_identity() -> locomech::gait::optimize::GaitProblem<2> {
    locomech::gait::optimize::GaitProblem::<2>::new(locomech::gait::optimize::Objective::Efficiency, 1, 1.0, 0.1)
        .unwrap()
}

// --- a moving medium ------------------------------------------------------------------------

mod flows {
    use super::*;
    use locomech::analysis::swim::{FlowFn, LinearFlow, RigidShape, SwimError, swim};

    const T: f64 = 2.0 * PI;

    fn circle() -> FourierGait<2> {
        FourierGait::harmonic([0.0, 0.0], [1.0, 1.0], [0.0, FRAC_PI_2], 1.0).unwrap()
    }

    fn o() -> OdeOptions {
        OdeOptions::with_tolerances(1e-12, 1e-14)
    }

    /// `x(t) = x_still(t) + ∫₀ᵗ U`, `θ(t) = θ_still(t)`, for a time-dependent `U(t)` and a start
    /// away from the origin: the heading's equation does not see a uniform flow, so the flow's
    /// translation adds to the still-fluid motion in the world frame.
    #[test]
    fn a_uniform_flow_adds_its_own_displacement() {
        let sw = purcell();
        let start = Pose::new(0.3, -1.2, 0.7);
        let u = |t: f64| [0.2 + 0.1 * (1.3 * t).cos(), -0.15 * (0.7 * t).sin()];
        let flow = FlowFn(move |t: f64| (u(t), [[0.0; 2]; 2]));
        let integral = |t: f64| {
            [
                0.2 * t + 0.1 * (1.3 * t).sin() / 1.3,
                -0.15 * (1.0 - (0.7 * t).cos()) / 0.7,
            ]
        };
        let still = swim(&sw, &circle(), &LinearFlow::STILL, start, 3.0 * T, 90, &o()).unwrap();
        let moving = swim(&sw, &circle(), &flow, start, 3.0 * T, 90, &o()).unwrap();
        for (a, b) in still.samples.iter().zip(&moving.samples) {
            let shift = integral(a.t);
            assert!((b.pose.x - a.pose.x - shift[0]).abs() < 1e-9, "t = {}", a.t);
            assert!((b.pose.y - a.pose.y - shift[1]).abs() < 1e-9, "t = {}", a.t);
            assert!((b.pose.theta - a.pose.theta).abs() < 1e-10, "t = {}", a.t);
            assert_eq!(a.shape, b.shape);
        }
        // the still-fluid swim is the reconstruction, from any start (left invariance)
        let one = swim(&sw, &circle(), &LinearFlow::STILL, start, T, 10, &o()).unwrap();
        let g: [f64; 3] = reconstruct(&sw, &circle(), &opts()).unwrap().displacement.into();
        let rel: [f64; 3] = one.relative.into();
        assert!(rel_err(&rel, &g) < 1e-9, "{rel:?} vs {g:?}");
    }

    /// The equivalence with the platform construction, as the module documentation states it:
    /// in a uniform flow `U(t)` the swimmer moves as in still fluid, translated by the flow's own
    /// displacement, `x(t) = x_still(t) + ∫₀ᵗ U`, `θ(t) = θ_still(t)`, for a genuinely
    /// time-dependent `U(t) = (0.3 cos 1.7t, −0.2 sin 0.9t)` (incommensurate with the gait) and
    /// starts away from the identity, in two body frames. `∫U` is the closed form, not an
    /// integration. The two runs take different steps, so they agree to the integration's
    /// accuracy: the error is bounded by a multiple of `rtol` and shrinks with it.
    #[test]
    fn a_time_dependent_uniform_flow_translates_the_still_fluid_motion_like_a_servoed_platform() {
        let u = |t: f64| [0.3 * (1.7 * t).cos(), -0.2 * (0.9 * t).sin()];
        let integral = |t: f64| [0.3 * (1.7 * t).sin() / 1.7, -0.2 * (1.0 - (0.9 * t).cos()) / 0.9];
        let flow = FlowFn(move |t: f64| (u(t), [[0.0; 2]; 2]));
        let gait = FourierGait::harmonic([0.2, -0.1], [0.9, 1.1], [0.0, 1.3], 1.4).unwrap();
        let error = |sw: &ViscousChain<2>, start: Pose<f64>, rtol: f64| {
            let o = OdeOptions::with_tolerances(rtol, rtol * 1e-3);
            let still = swim(sw, &gait, &LinearFlow::STILL, start, 4.0 * T, 120, &o).unwrap();
            let moving = swim(sw, &gait, &flow, start, 4.0 * T, 120, &o).unwrap();
            let mut worst = 0.0f64;
            for (a, b) in still.samples.iter().zip(&moving.samples) {
                assert_eq!(a.t, b.t);
                assert_eq!(a.shape, b.shape);
                let shift = integral(a.t);
                worst = worst
                    .max((b.pose.x - a.pose.x - shift[0]).abs())
                    .max((b.pose.y - a.pose.y - shift[1]).abs())
                    .max((b.pose.theta - a.pose.theta).abs());
            }
            // the flow really moved the swimmer: the check is not of two equal runs
            let moved = (moving.displacement[0] - still.displacement[0]).abs()
                + (moving.displacement[1] - still.displacement[1]).abs();
            assert!(moved > 0.05, "{moved}");
            worst
        };
        for frame in [BodyFrame::Middle, BodyFrame::Link { index: 2, offset: 0.3 }] {
            let sw = ViscousChain::purcell(2.0, frame.clone()).unwrap();
            for start in [Pose::new(0.3, -1.2, 0.7), Pose::new(-4.0, 2.5, -2.6)] {
                let coarse = error(&sw, start, 1e-8);
                let fine = error(&sw, start, 1e-12);
                eprintln!(
                    "{frame:?} {start:?}: uniform-flow equivalence error {coarse:.2e} (rtol 1e-8), {fine:.2e} (rtol 1e-12)"
                );
                // lengths of order 1 to 5: a hundred times rtol times the size of the motion
                assert!(coarse < 100.0 * 1e-8 * 5.0, "{coarse}");
                assert!(fine < 100.0 * 1e-12 * 5.0, "{fine}");
                assert!(fine < coarse, "{fine} vs {coarse}");
            }
        }
    }

    /// Why the inverse problem has no solution in a uniform flow: carried along by the flow at
    /// its drift, a swimmer held at any shape feels no net load and no torque at any joint — the
    /// drag is summed link by link ([`ViscousChain::drag_loads`]) at the drift that
    /// [`ViscousChain::flow_twist`] solves for. The same holds for a rigid rotation of the fluid;
    /// a strain does load the joints (so the zero is not the check's own), with the body still
    /// in balance.
    #[test]
    fn a_uniform_flow_loads_no_joint_of_a_swimmer_held_at_any_shape() {
        let six = {
            let link = ViscousLink {
                length: 1.0 / 6.0,
                drag: Drag::with_ratio(2.0).unwrap(),
            };
            ViscousChain::<5>::from_links(vec![link; 6], BodyFrame::CentreOfMass { masses: vec![1.0; 6] }).unwrap()
        };
        let three = [
            purcell(),
            ViscousChain::purcell(5.0, BodyFrame::Link { index: 0, offset: -0.2 }).unwrap(),
        ];
        let poses = [
            Pose::new(0.0, 0.0, 0.0),
            Pose::new(1.5, -2.0, 2.2),
            Pose::new(-3.0, 0.7, -0.9),
        ];
        let shapes2 = [[0.0, 0.0], [0.7, -0.4], [-1.2, -1.1], [2.0, 0.3]];
        let flows = |size: f64| {
            [
                ("uniform", [0.3, -0.8], [[0.0; 2]; 2], true),
                ("rotation", [0.1, 0.2], [[0.0, -0.6], [0.6, 0.0]], true),
                ("strain", [0.0; 2], [[0.0, 0.6], [0.6, 0.0]], false),
                ("shear", [0.0; 2], [[0.0, 0.6 * size], [0.0, 0.0]], false),
            ]
        };
        let mut strained = 0.0f64;
        let check = |loads: locomech::system::viscous_chain::DragLoads<2>, torques: [f64; 2], scale: f64| {
            (
                loads.wrench.iter().fold(0.0f64, |m, v| m.max(v.abs())) / scale,
                torques.iter().fold(0.0f64, |m, v| m.max(v.abs())) / scale,
            )
        };
        for sw in &three {
            // torque unit: drag × length³ × rate (c_n = ratio, L = 1, rates and velocities ~ 1)
            let scale = sw.links()[0].drag.normal;
            for pose in &poses {
                for b in shapes2 {
                    for (name, u, g, rigid) in flows(1.0) {
                        let xi = sw.flow_twist(b, pose, u, g).unwrap();
                        let loads = sw.drag_loads(b, [0.0; 2], xi.into(), pose, u, g).unwrap();
                        let torques = sw.held_joint_torques(b, pose, u, g).unwrap();
                        assert_eq!(torques, loads.joint_torques);
                        let (wrench, joints) = check(loads, torques, scale);
                        assert!(wrench < 1e-14, "{name} {b:?} {pose:?}: net load {:?}", loads.wrench);
                        if rigid {
                            assert!(joints < 1e-14, "{name} {b:?} {pose:?}: joint torques {torques:?}");
                        } else if b != [0.0, 0.0] {
                            strained = strained.max(joints);
                        }
                    }
                }
            }
        }
        assert!(
            strained > 1e-2,
            "a strain loads the joints of a bent swimmer: {strained}"
        );
        // the six-link body: five joints, any shape; its torques measured against the strain's
        for pose in &poses {
            for k in 0..4 {
                let b: [f64; 5] = std::array::from_fn(|j| 0.8 * ((k * 5 + j) as f64 * 1.3).sin());
                let max = |t: [f64; 5]| t.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let strain = max(six
                    .held_joint_torques(b, pose, [0.0; 2], [[0.0, 0.6], [0.6, 0.0]])
                    .unwrap());
                assert!(strain > 1e-4, "{b:?}: {strain}");
                for (name, u, g, rigid) in flows(1.0) {
                    if rigid {
                        let worst = max(six.held_joint_torques(b, pose, u, g).unwrap());
                        assert!(worst < 1e-13 * strain, "{name} {b:?}: {worst} vs the strain's {strain}");
                    }
                }
            }
        }
    }

    /// A straight rigid chain in shear `u = (γ y, 0)` turns at `θ̇ = −γ sin²θ` (Jeffery's orbit
    /// of an infinitely slender rod: `cot θ = cot θ₀ + γ t`), whatever its drag ratio, length
    /// or frame, and wherever it is.
    #[test]
    fn straight_rigid_chains_turn_like_slender_rods_whatever_their_drag() {
        let gamma = 0.1;
        let shear = LinearFlow::shear(gamma).unwrap();
        for ratio in [1.1, 2.0, 5.0, 40.0] {
            for frame in [
                BodyFrame::Middle,
                BodyFrame::Link1,
                BodyFrame::Link { index: 2, offset: 0.3 },
            ] {
                let sw = ViscousChain::purcell(ratio, frame.clone()).unwrap();
                for th in [0.0, 0.4, 1.3, 2.9, -0.8] {
                    for y in [0.0, 2.5] {
                        let xi = sw
                            .flow_twist([0.0, 0.0], &Pose::new(1.0, y, th), [0.0; 2], shear.gradient())
                            .unwrap();
                        let want = -gamma * th.sin().powi(2);
                        assert!(
                            (xi[2] - want).abs() < 1e-15,
                            "ratio {ratio} {frame:?} θ {th}: {} vs {want}",
                            xi[2]
                        );
                    }
                }
                let th0 = 2.0;
                let run = swim(
                    &sw,
                    &RigidShape([0.0, 0.0]),
                    &shear,
                    Pose::new(0.0, 0.5, th0),
                    60.0,
                    12,
                    &o(),
                )
                .unwrap();
                for s in &run.samples {
                    let cot = 1.0 / th0.tan() + gamma * s.t;
                    let want = (1.0f64).atan2(cot);
                    assert!(
                        (s.pose.theta - want).abs() < 1e-9,
                        "ratio {ratio} t {}: {} vs {want}",
                        s.t,
                        s.pose.theta
                    );
                }
            }
        }
    }

    /// A bent rigid shape turns at `θ̇ = −γ/2 + (γ/2)(B₁ cos 2θ + B₂ sin 2θ)` with the constants
    /// of its drag tensor (the oracle's), so it turns by π in `2π / (γ √(1 − B²))`.
    #[test]
    fn bent_rigid_shapes_turn_with_the_period_of_their_drag_tensor() {
        let data = reference();
        let c = case(&data, "purcell-middle");
        let sw = swimmer_of::<2>(c);
        let mut checked = 0;
        for s in c["shear"].as_array().unwrap() {
            let Some(half) = s["half_turn_time"].as_f64() else {
                continue;
            };
            let b = array::<2>(&s["shape"]);
            let gamma = s["gamma"].as_f64().unwrap();
            let flow = LinearFlow::shear(gamma).unwrap();
            for th0 in [0.0, 1.0] {
                let run = swim(&sw, &RigidShape(b), &flow, Pose::new(0.0, 0.0, th0), half, 4, &o()).unwrap();
                let turned = run.displacement[2];
                assert!((turned + PI).abs() < 1e-8, "{b:?}: turned {turned} in {half}");
            }
            checked += 1;
        }
        assert_eq!(checked, 2);
    }

    /// In shear the net motion of a gait depends on where it starts: on `θ₀` through the flow's
    /// strain and vorticity seen by the body, and on `y₀` exactly through the extra uniform
    /// flow `(γ y₀, 0)`, which adds `γ y₀ T` to `x` and nothing else. In still fluid the body-frame
    /// displacement is the same from every start.
    #[test]
    fn in_shear_a_gaits_displacement_depends_on_its_start() {
        let sw = purcell();
        let gamma = 0.1;
        let shear = LinearFlow::shear(gamma).unwrap();
        let run = |flow: &LinearFlow, y0: f64, th0: f64| {
            swim(&sw, &circle(), flow, Pose::new(0.0, y0, th0), T, 4, &o()).unwrap()
        };
        let still: Vec<[f64; 3]> = [0.0, FRAC_PI_2, 2.0]
            .iter()
            .map(|th| run(&LinearFlow::STILL, 0.7, *th).relative.into())
            .collect();
        for s in &still[1..] {
            assert!(rel_err(s, &still[0]) < 1e-9, "{s:?} vs {:?}", still[0]);
        }
        let a: [f64; 3] = run(&shear, 0.0, 0.0).relative.into();
        let b: [f64; 3] = run(&shear, 0.0, FRAC_PI_2).relative.into();
        let spread = (0..3).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max);
        assert!(spread > 1e-2, "{a:?} vs {b:?}");
        for th0 in [0.0, 1.1] {
            let low = run(&shear, 0.0, th0);
            let high = run(&shear, 1.5, th0);
            assert!((high.displacement[0] - low.displacement[0] - gamma * 1.5 * T).abs() < 1e-9);
            assert!((high.displacement[1] - low.displacement[1]).abs() < 1e-10);
            assert!((high.displacement[2] - low.displacement[2]).abs() < 1e-10);
        }
        eprintln!("still g(T) = {:?}; shear θ0 = 0: {a:?}, θ0 = π/2: {b:?}", still[0]);
    }

    #[test]
    fn bad_flows_and_swims_are_typed_errors() {
        assert!(LinearFlow::shear(f64::NAN).is_err());
        assert!(LinearFlow::uniform([f64::INFINITY, 0.0]).is_err());
        assert!(LinearFlow::new([0.0; 2], [[0.0, f64::NAN], [0.0, 0.0]]).is_err());
        let sw = purcell();
        let flow = LinearFlow::STILL;
        for (t, n, start) in [
            (0.0, 10, Pose::identity()),
            (-1.0, 10, Pose::identity()),
            (f64::NAN, 10, Pose::identity()),
            (1.0, 0, Pose::identity()),
            (1.0, 10, Pose::new(f64::NAN, 0.0, 0.0)),
        ] {
            let e = swim(&sw, &circle(), &flow, start, t, n, &o()).unwrap_err();
            assert!(matches!(e, SwimError::Parameter(_)), "{e}");
        }
        // a flow that turns NaN midway is reported, not integrated
        let bad = FlowFn(|t: f64| ([if t > 1.0 { f64::NAN } else { 0.0 }, 0.0], [[0.0; 2]; 2]));
        assert!(swim(&sw, &circle(), &bad, Pose::identity(), 2.0, 4, &o()).is_err());
        // the singular drag balance of a chain without tangential drag, held straight
        let slide = ViscousLink {
            length: 1.0,
            drag: Drag::new(0.0, 2.0).unwrap(),
        };
        let sliding = ViscousChain::<2>::from_links(vec![slide; 3], BodyFrame::Middle).unwrap();
        let e = swim(
            &sliding,
            &RigidShape([0.0, 0.0]),
            &LinearFlow::shear(0.1).unwrap(),
            Pose::identity(),
            1.0,
            4,
            &o(),
        );
        assert!(e.is_err());
    }
}
