//! Nonholonomic momenta and the reduced equations of the beanie against an independent SymPy
//! derivation and against the full Lagrange–d'Alembert dynamics — including which of the
//! paper's printed equations are right.

// Component-wise comparisons read best with indices.
#![allow(clippy::needless_range_loop)]

use locomech::analysis::stability::{ReducedConstants, stability};
use locomech::dynamics::{ConstrainedLagrangian, Dynamics, Free};
use locomech::ode::OdeOptions;
use locomech::system::beanie::{BeanieParams, Beanies, Momenta, PlatformLaw, Request, simulate_one};
use nalgebra::SVector;
use num_dual::Dual64;
use serde_json::Value;

fn reference() -> Value {
    serde_json::from_str(include_str!("../oracle/beanie_reference.json")).unwrap()
}

fn vals(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn params(p: &Value) -> (BeanieParams, f64) {
    let g = |k: &str| p[k].as_f64().unwrap();
    (
        BeanieParams::new(g("m"), g("B"), g("C"), g("k"), g("a")).unwrap(),
        g("M"),
    )
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

fn momenta_of(v: &Value) -> [f64; 4] {
    ["J_LT", "J_RW", "J_X", "J_Y"].map(|k| v[k].as_f64().unwrap())
}

fn as_array(m: &Momenta) -> [f64; 4] {
    [m.j_lt, m.j_rw, m.j_x, m.j_y]
}

#[test]
fn accelerations_multipliers_and_momenta_match_the_oracle() {
    let data = reference();
    let cases = data["accelerations"].as_array().unwrap();
    assert!(cases.len() >= 6);
    for c in cases {
        let (p, mm) = params(&c["params"]);
        let sys = Beanies::new([p], mm).unwrap();
        let dynamics: Dynamics<'_, Beanies<1>, Free, 6, 1, 0, 7> = Dynamics::new(&sys, &Free);
        let q = SVector::<f64, 6>::from_vec(vals(&c["q"]));
        let qd = SVector::<f64, 6>::from_vec(vals(&c["qdot"]));
        let acc = dynamics.accelerations(0.0, &q, &qd).unwrap();
        let want = vals(&c["qddot"]);
        for i in 0..6 {
            assert!(close(acc.q_ddot[i], want[i], 1e-12), "{c}: q̈ {}", acc.q_ddot);
        }
        assert!(close(acc.lambda[0], c["lambda"].as_f64().unwrap(), 1e-12));
        let j = sys.momenta(0, &q, &qd).unwrap();
        for (got, want) in as_array(&j).iter().zip(momenta_of(&c["momenta"])) {
            assert!(close(*got, want, 1e-13));
        }
        assert!(close(sys.energy(&q, &qd), c["energy"].as_f64().unwrap(), 1e-13));
        // corrected and printed evolution equations
        let alpha = qd[3];
        let rates = p.evolution(mm, &j, alpha, q[3]);
        for (got, want) in as_array(&rates.momenta).iter().zip(momenta_of(&c["momenta_dot"])) {
            assert!(close(*got, want, 1e-12), "{c}");
        }
        assert!(close(rates.alpha.unwrap(), acc.q_ddot[3], 1e-12), "α̇ = φ̈");
        let printed = p.printed_evolution(mm, &j, alpha);
        for (got, want) in as_array(&printed.momenta)
            .iter()
            .zip(momenta_of(&c["printed_momenta_dot"]))
        {
            assert!(close(*got, want, 1e-12));
        }
    }
}

/// dJ/dt along the full Lagrange–d'Alembert dynamics (dual numbers along (q̇, q̈)).
fn momentum_rates_from_dynamics(sys: &Beanies<1>, q: &SVector<f64, 6>, qd: &SVector<f64, 6>) -> [f64; 4] {
    let dynamics: Dynamics<'_, Beanies<1>, Free, 6, 1, 0, 7> = Dynamics::new(sys, &Free);
    let acc = dynamics.accelerations(0.0, q, qd).unwrap().q_ddot;
    let p = &sys.beanies()[0];
    let mm = sys.platform_mass();
    let qe: [Dual64; 6] = std::array::from_fn(|i| Dual64::new(q[i], qd[i]));
    let ve: [Dual64; 6] = std::array::from_fn(|i| Dual64::new(qd[i], acc[i]));
    let (s, c) = nalgebra::ComplexField::sin_cos(qe[2]);
    let (xd, yd) = (ve[0] + ve[4], ve[1] + ve[5]);
    let j_lt = (xd * c + yd * s) * p.m;
    let j_rw = (-xd * s + yd * c) * (p.m * p.a) + ve[2] * (p.b + p.c) + ve[3] * p.b;
    let j_x = j_lt + (ve[4] * c + ve[5] * s) * mm;
    let j_y = (-xd * s + yd * c) * p.m + (-ve[4] * s + ve[5] * c) * mm;
    [j_lt.eps, j_rw.eps, j_x.eps, j_y.eps]
}

#[test]
fn corrected_evolution_equations_follow_from_the_full_dynamics() {
    for (m, b, c, k, a, mm) in [
        (1.0, 1.0, 1.0, 1.0, 1.0, 1.0),
        (2.5, 0.6, 0.9, 1.7, 0.7, 1.8),
        (0.4, 1.3, 0.2, 3.0, 1.5, 0.6),
    ] {
        let p = BeanieParams::new(m, b, c, k, a).unwrap();
        let sys = Beanies::new([p], mm).unwrap();
        for n in 0..15 {
            let f = n as f64;
            let theta = 0.3 * f - 1.7;
            let mut q = SVector::<f64, 6>::from_column_slice(&[0.1 * f, -0.3, theta, 0.2 * f - 1.0, 0.4, -0.1 * f]);
            q[2] = theta;
            let (s, cth) = theta.sin_cos();
            let (xd, thd) = (0.5 - 0.07 * f, 0.3 + 0.05 * f);
            // ẏ from the wheel constraint −ẋ sinθ + ẏ cosθ − aθ̇ = 0 (cosθ ≠ 0 here)
            let yd = (a * thd + xd * s) / cth;
            let qd = SVector::<f64, 6>::from_column_slice(&[xd, yd, thd, -0.4 + 0.1 * f, 0.2, 0.15 - 0.03 * f]);
            let j = sys.momenta(0, &q, &qd).unwrap();
            let truth = momentum_rates_from_dynamics(&sys, &q, &qd);
            let corrected = as_array(&p.evolution(mm, &j, qd[3], q[3]).momenta);
            let printed = as_array(&p.printed_evolution(mm, &j, qd[3]).momenta);
            for i in 0..4 {
                assert!(
                    close(corrected[i], truth[i], 1e-11),
                    "component {i}: {} vs {}",
                    corrected[i],
                    truth[i]
                );
            }
            // The printed J̇_LT, J̇_RW and J̇_Y are right — for every m, including m ≠ 1: the
            // factor m that the errata sheet says is missing from J̇_LT is there.
            for i in [0, 1, 3] {
                assert!(close(printed[i], truth[i], 1e-11), "printed component {i}");
            }
            // The printed J̇_X is wrong (sign of the w' term) whenever w' and J_Y are nonzero.
            let wp = j.j_rw - p.b * qd[3];
            let error = printed[2] - truth[2];
            let predicted = -2.0 * (m + mm) * j.j_y * wp / p.d(mm);
            assert!(
                close(error, predicted, 1e-10),
                "printed J̇_X error {error} vs {predicted}"
            );
        }
    }
}

#[test]
fn constants_and_stability_match_the_oracle() {
    let data = reference();
    for c in data["constants"].as_array().unwrap() {
        let (p, mm) = params(&c["params"]);
        let k = ReducedConstants::new(&p, mm);
        for (name, got) in [
            ("d", k.d),
            ("D", k.big_d),
            ("gamma1", k.gamma1),
            ("gamma2", k.gamma2),
            ("gamma3", k.gamma3),
            ("lambda1", k.lambda1),
            ("lambda2", k.lambda2),
            ("mu1", k.mu1),
            ("mu2", k.mu2),
            ("nu0", k.nu0),
            ("nu1", k.nu1),
            ("nu2", k.nu2),
            ("nu3", k.nu3),
            ("nu4", k.nu4),
            ("nu5", k.nu5),
        ] {
            assert!(
                close(got, c[name].as_f64().unwrap(), 1e-13),
                "{name}: {got} vs {}",
                c[name]
            );
        }
        // the printed ν2…ν5 are the corrected ones divided by d²
        let printed = k.printed_nu();
        assert!(close(printed[1] * k.d * k.d, k.nu3, 1e-14));
    }
    for c in data["stability"].as_array().unwrap() {
        let (p, mm) = params(&c["params"]);
        let st = stability(&p, mm, c["phi0"].as_f64().unwrap()).unwrap();
        assert!(close(st.j_lt_inf, c["J_LT_inf"].as_f64().unwrap(), 1e-13));
        assert!(close(st.r_c, c["r_c"].as_f64().unwrap(), 1e-13));
        let rows = c["jacobian"].as_array().unwrap();
        for r in 0..3 {
            let row = vals(&rows[r]);
            for col in 0..3 {
                assert!(close(st.jacobian[r][col], row[col], 1e-12));
            }
        }
        let cp = vals(&c["char_poly"]);
        for i in 0..4 {
            assert!(close(st.char_poly[i], cp[i], 1e-12));
        }
        for (e, want) in st.eigenvalues.iter().zip(c["eigenvalues"].as_array().unwrap()) {
            let w = vals(want);
            assert!(close(e[0], w[0], 1e-9) && close(e[1], w[1], 1e-9), "{e:?} vs {w:?}");
        }
        assert_eq!(st.routh_hurwitz, c["routh_hurwitz"].as_bool().unwrap());
    }
}

#[test]
fn passive_trajectory_matches_the_high_precision_oracle() {
    let data = reference();
    for c in data["trajectory"].as_array().unwrap() {
        let (p, mm) = params(&c["params"]);
        let sys = Beanies::new([p], mm).unwrap();
        let t = c["t"].as_f64().unwrap();
        let q0 = vals(&c["q0"]);
        let r = Request {
            q0: SVector::from_vec(q0),
            q_dot0: SVector::from_vec(vals(&c["qdot0"])),
            t_end: t,
            times: vec![t],
            ode: OdeOptions::with_tolerances(1e-13, 1e-15),
        };
        let sim = simulate_one(&sys, &PlatformLaw::Passive, &r).unwrap();
        let s = &sim.samples[0];
        let (q, qd) = (vals(&c["q"]), vals(&c["qdot"]));
        for i in 0..6 {
            assert!(
                (s.state[i] - q[i]).abs() < 1e-8 * (1.0 + q[i].abs()),
                "t = {t}: q[{i}] {} vs {}",
                s.state[i],
                q[i]
            );
            assert!(
                (s.state[6 + i] - qd[i]).abs() < 1e-8 * (1.0 + qd[i].abs()),
                "t = {t}: q̇[{i}]"
            );
        }
    }
}

#[test]
fn reduced_dynamics_reproduce_the_full_simulation() {
    // Integrate Eq. neaterdyn (corrected constants) from the reduced initial state and compare
    // with the reduced variables of the full simulation.
    let p = BeanieParams::new(1.5, 0.8, 1.1, 1.3, 0.9).unwrap();
    let mm = 2.0;
    let sys = Beanies::new([p], mm).unwrap();
    let k = ReducedConstants::new(&p, mm);
    let t_end = 20.0;
    let times: Vec<f64> = (0..=40).map(|i| 0.5 * i as f64).collect();
    let r = Request {
        q0: SVector::from_column_slice(&[0.0, 0.0, 0.3, 1.2, 0.0, 0.0]),
        // a moving platform: nonzero total momentum, so p_x, p_y ≠ 0
        q_dot0: SVector::from_column_slice(&[0.0, 0.0, 0.0, 0.0, 0.2, -0.1]),
        t_end,
        times: times.clone(),
        ode: OdeOptions::with_tolerances(1e-12, 1e-14),
    };
    let sim = simulate_one(&sys, &PlatformLaw::Passive, &r).unwrap();
    let reduce = |s: &locomech::system::beanie::Sample| {
        let j = s.momenta[0];
        let alpha = s.state[9];
        [
            j.j_lt / k.d,
            (j.j_rw - p.b * alpha) / k.d,
            j.j_x / k.d,
            j.j_y / k.d,
            s.state[3],
            alpha,
        ]
    };
    struct Reduced(ReducedConstants);
    impl locomech::ode::OdeSystem<6> for Reduced {
        type Error = std::convert::Infallible;
        fn rhs(&self, _t: f64, y: &[f64; 6], dy: &mut [f64; 6]) -> Result<(), Self::Error> {
            *dy = self.0.reduced_rhs(y);
            Ok(())
        }
    }
    let mut sampler = locomech::ode::Sampler::<6>::new(times);
    locomech::ode::integrate(
        &Reduced(k),
        0.0,
        reduce(&sim.samples[0]),
        t_end,
        &OdeOptions::with_tolerances(1e-12, 1e-14),
        &mut sampler,
    )
    .unwrap();
    for ((t, y), s) in sampler.samples.iter().zip(&sim.samples) {
        let full = reduce(s);
        for i in 0..6 {
            assert!(
                (y[i] - full[i]).abs() < 1e-8 * (1.0 + full[i].abs()),
                "t = {t}, component {i}: {} vs {}",
                y[i],
                full[i]
            );
        }
    }
    // with the printed ν2…ν5 the reduced dynamics drift away from the full ones
    let mut wrong = k;
    let [n2, n3, n4, n5] = k.printed_nu();
    (wrong.nu2, wrong.nu3, wrong.nu4, wrong.nu5) = (n2, n3, n4, n5);
    let mut sampler = locomech::ode::Sampler::<6>::new(vec![t_end]);
    locomech::ode::integrate(
        &Reduced(wrong),
        0.0,
        reduce(&sim.samples[0]),
        t_end,
        &OdeOptions::default(),
        &mut sampler,
    )
    .unwrap();
    let end = reduce(sim.samples.last().unwrap());
    assert!((sampler.samples[0].1[0] - end[0]).abs() > 1e-3);
}

#[test]
fn energy_is_the_papers_lagrangian_energy() {
    // ½ q̇ᵀ M q̇ reproduces the paper's kinetic energy term by term.
    let p = BeanieParams::new(1.3, 0.6, 0.9, 2.1, 0.7).unwrap();
    let mm = 2.5;
    let sys = Beanies::new([p], mm).unwrap();
    let q = SVector::<f64, 6>::from_column_slice(&[0.1, 0.2, 0.3, 0.4, 0.5, 0.6]);
    let qd = SVector::<f64, 6>::from_column_slice(&[0.7, -0.2, 0.4, -0.9, 0.3, 0.5]);
    let t = 0.5 * p.m * ((qd[0] + qd[4]).powi(2) + (qd[1] + qd[5]).powi(2))
        + 0.5 * p.c * qd[2].powi(2)
        + 0.5 * p.b * (qd[2] + qd[3]).powi(2)
        + 0.5 * mm * (qd[4].powi(2) + qd[5].powi(2));
    let v = 0.5 * p.k * q[3].powi(2);
    assert!((sys.energy(&q, &qd) - t - v).abs() < 1e-14);
}
