//! The band of the actuated beanie: the small-amplitude theory, computed from the engine's
//! equations, against the SymPy oracle (`tests/oracle/band_oracle.py`), against the nonlinear
//! engine at small amplitude, and the large-momentum growth law against long runs.

use crate::oracle_json::nums;
use locomech::analysis::band::{BandError, Start, Theory};
use locomech::ode::OdeOptions;
use locomech::system::beanie::{BeanieParams, Beanies, DriveLaw, PlatformDrive, shape_momentum, shape_system};
use serde_json::Value;

fn reference() -> Value {
    serde_json::from_str(include_str!("../oracle/band_reference.json")).unwrap()
}

fn params(c: &Value) -> BeanieParams {
    let p = &c["params"];
    let g = |k: &str| p[k].as_f64().unwrap();
    BeanieParams::new(g("m"), g("B"), g("C"), g("k"), g("a")).unwrap()
}

fn rel(got: f64, want: f64) -> f64 {
    ((got - want) / want).abs()
}

fn paper() -> Theory {
    Theory::new(
        &BeanieParams::new(1.0, 1.0, 0.5, 1.0, 1.0).unwrap(),
        DriveLaw::RotatedSine,
    )
    .unwrap()
}

#[test]
fn growth_rate_band_and_resonance_match_the_oracle() {
    let data = reference();
    for case in data["cases"].as_array().unwrap() {
        let p = params(case);
        for law in [DriveLaw::RotatedSine, DriveLaw::RotatedSineVelocity] {
            let th = Theory::new(&p, law).unwrap();
            for pt in case["growth"].as_array().unwrap() {
                let (w, g) = (pt["omega"].as_f64().unwrap(), pt["g"].as_f64().unwrap());
                let got = th.growth(w).unwrap().rate;
                assert!(rel(got, g) < 1e-7, "{p:?} {law:?} ω = {w}: g = {got} against {g}");
            }
            let band = th.band(400).unwrap();
            let want = nums(&case["band"]);
            for (got, want) in band.band.iter().zip(&want) {
                assert!(rel(*got, *want) < 1e-9, "{p:?}: band {:?} against {want:?}", band.band);
            }
            assert!(rel(band.omega_nat, want[0]) < 1e-14 && rel(band.omega_mod, want[1]) < 1e-14);
            let primary = band.resonances.iter().find(|r| r.order == 1).unwrap().omega;
            assert!(rel(primary, case["omega_res"].as_f64().unwrap()) < 1e-9, "{primary}");
            assert!(band.band[0] < primary && primary < band.band[1]);
            // the band is where the scanned rate is positive
            for [w, g] in &band.scan {
                let inside = band.band[0] < *w && *w < band.band[1];
                assert_eq!(*g > 0.0, inside, "ω = {w}: g = {g}");
            }
        }
    }
}

#[test]
fn frozen_momentum_rate_and_its_large_momentum_law_match_the_oracle() {
    let data = reference();
    for case in data["cases"].as_array().unwrap() {
        let th = Theory::new(&params(case), DriveLaw::RotatedSine).unwrap();
        for pt in case["frozen"].as_array().unwrap() {
            let (w, j, g) = (
                pt["omega"].as_f64().unwrap(),
                pt["J"].as_f64().unwrap(),
                pt["G"].as_f64().unwrap(),
            );
            let got = th.frozen_rate(w, j).unwrap();
            assert!(rel(got, g) < 1e-7, "ω = {w}, J = {j}: G = {got} against {g}");
        }
        assert_eq!(case["large_J"]["p"].as_f64(), Some(2.0));
        for pt in case["large_J"]["c"].as_array().unwrap() {
            let (w, c) = (pt["omega"].as_f64().unwrap(), pt["c"].as_f64().unwrap());
            match th.asymptotic(w) {
                Ok(a) => {
                    assert_eq!(a.power, 2.0);
                    assert!((a.exponent - 2.0).abs() < 1e-5, "{a:?}");
                    assert!(
                        rel(a.coefficient, c) < 1e-5,
                        "ω = {w}: c = {} against {c}",
                        a.coefficient
                    );
                }
                // near ω_nat the expansion in 1/J needs J beyond any search: said, not guessed
                Err(BandError::NotConverged { .. }) => {
                    assert!(rel(w, case["omega_nat"].as_f64().unwrap()) < 0.06, "ω = {w}")
                }
                Err(e) => panic!("ω = {w}: {e}"),
            }
        }
    }
}

/// The linear theory against the nonlinear engine: started on `A Y(0)`, the engine's solution
/// returns after one period up to `O(A²)` (the defect over `A` halves with `A`).
#[test]
fn the_periodic_response_is_a_periodic_orbit_of_the_engine_to_first_order() {
    let p = BeanieParams::new(1.0, 1.0, 0.5, 1.0, 1.0).unwrap();
    let th = Theory::new(&p, DriveLaw::RotatedSine).unwrap();
    let sys = Beanies::new([p], 1.0).unwrap();
    let ode = OdeOptions::with_tolerances(1e-13, 1e-15);
    for w in [0.6, 1.1, 1.6, 2.3] {
        let y1 = th.growth(w).unwrap().initial;
        let defect = |a: f64| {
            let drive = PlatformDrive::<1>::new(DriveLaw::RotatedSine, a, w, 0).unwrap();
            let shape = shape_system(&sys, &drive).unwrap();
            let y0 = y1.map(|v| a * v);
            let t = std::f64::consts::TAU / w;
            let end = locomech::ode::integrate(&shape, 0.0, y0, t, &ode, &mut locomech::ode::NoObserver).unwrap();
            // the fast variables come back; J_LT only drifts at O(A²)
            let fast = [0, 2, 3].iter().fold(0.0_f64, |m, &i| m.max((end.y[i] - y0[i]).abs()));
            let j = shape_momentum(&shape, &sys, t, &end.y) - shape_momentum(&shape, &sys, 0.0, &y0);
            (fast / a, j / a)
        };
        let (d1, j1) = defect(1e-3);
        let (d2, j2) = defect(5e-4);
        // the fast variables' O(A²) part vanishes by the symmetry (A, θ̇, φ) → −(A, θ̇, φ),
        // so the defect is O(A³)
        assert!(
            d1 < 1e-5 && (d1 / d2 - 4.0).abs() < 0.1,
            "ω = {w}: defects {d1:e}, {d2:e}"
        );
        assert!((j1 / j2 - 2.0).abs() < 0.05, "ω = {w}: J_LT drifts {j1:e}, {j2:e}");
    }
}

/// The check: on a 200-point sweep at small amplitude the sign of the early growth of
/// `J_LT` in the nonlinear engine is the theory's at every frequency away from the named
/// resonances, for both starts (on the response: `g`; at rest: `g` plus the free modes).
#[test]
fn early_growth_sign_matches_the_theory_on_a_200_point_sweep() {
    let th = paper();
    let band = th.band(200).unwrap();
    let ode = OdeOptions::with_tolerances(1e-11, 1e-13);
    let (a, n) = (0.01, 200);
    for start in [Start::Response, Start::Rest] {
        let mut excluded = Vec::new();
        let mut negative = 0;
        for k in 0..n {
            let w = 0.3 + 2.2 * k as f64 / (n - 1) as f64;
            let near = band.resonances.iter().find(|r| (w - r.omega).abs() < 0.03 * r.omega);
            let e = th.early_growth(w, a, 20, start, &ode).unwrap();
            if let Some(r) = near {
                excluded.push((w, r.order));
                continue;
            }
            assert_eq!(e.rate > 0.0, e.theory > 0.0, "{start:?} ω = {w}: measured {e:?}");
            // and the size, to the first correction in A, further from the resonances. From
            // rest two effects of the finite window remain: the free oscillation beats against
            // the forcing, which a window T_w averages out only to about 1/(|ω − ω_r| T_w), and
            // the J_LT the free modes make damps them (the heading rate decays like
            // exp(−a ∫J dt/(C + m a²)), an exponent of J̇ T_w²/(2 (C + m a²)) here)
            if band.resonances.iter().all(|r| (w - r.omega).abs() > 0.1 * r.omega) {
                let window = 20.0 * std::f64::consts::TAU / w;
                let tol = match start {
                    Start::Response => 0.01,
                    Start::Rest => {
                        let beat = 2.0 / ((w - band.resonances[0].omega).abs() * window);
                        let damping = e.theory * window * window / 1.5;
                        0.02 + beat + damping
                    }
                };
                assert!(rel(e.rate, e.theory) < tol, "{start:?} ω = {w}: {e:?}");
            }
            negative += usize::from(e.rate < 0.0);
        }
        // only the primary resonance's neighbourhood and its subharmonics are left out
        assert!(excluded.len() <= 20, "{start:?}: {excluded:?}");
        match start {
            // outside the band the forced response slows the beanie down
            Start::Response => assert!(negative > 100, "{negative}"),
            // from rest the free modes' energy drives it forward at every frequency at first
            Start::Rest => assert_eq!(negative, 0),
        }
    }
}

#[test]
fn the_growth_exponent_is_one_third_and_does_not_depend_on_the_tolerance() {
    let th = paper();
    let w = 1.4;
    let c = th.asymptotic(w).unwrap().coefficient;
    let fits: Vec<_> = [1e-7, 1e-9]
        .iter()
        .map(|&rtol| {
            th.long_run(w, 1.0, 1e4, &OdeOptions::with_tolerances(rtol, rtol * 1e-2))
                .unwrap()
        })
        .collect();
    for f in &fits {
        assert!(
            (f.exponent - 1.0 / 3.0).abs() < 0.02,
            "{} ± {}",
            f.exponent,
            f.exponent_se
        );
        // J³ ≈ 3 c A² t: the averaged law's rate, measured
        assert!(rel(f.rate, c) < 0.01, "{} against {c}", f.rate);
    }
    assert!((fits[0].exponent - fits[1].exponent).abs() < 0.02);
}

#[test]
fn bad_requests_are_errors() {
    let th = paper();
    let band = th.band(64).unwrap();
    let wr = band.resonances[0].omega;
    assert!(matches!(th.growth(wr), Err(BandError::Resonance { .. })));
    assert!(th.growth(-1.0).is_err() && th.growth(0.0).is_err() && th.growth(f64::NAN).is_err());
    assert!(matches!(
        Theory::new(&BeanieParams::default(), DriveLaw::FixedSine),
        Err(BandError::FixedAxis)
    ));
    let bad = BeanieParams {
        m: -1.0,
        ..BeanieParams::default()
    };
    assert!(matches!(
        Theory::new(&bad, DriveLaw::RotatedSine),
        Err(BandError::Parameter(_))
    ));
    let ode = OdeOptions::default();
    assert!(th.early_growth(1.2, 0.0, 20, Start::Rest, &ode).is_err());
    assert!(th.early_growth(1.2, 0.1, 1, Start::Rest, &ode).is_err());
    assert!(th.long_run(1.2, 1.0, 10.0, &ode).is_err());
    assert!(th.long_run(1.2, 1.0, 1e7, &ode).is_err());
    // extreme but representable parameters: the same band in scaled units
    let big = BeanieParams::new(1e150, 1e150, 0.5e150, 1.0, 1.0).unwrap();
    let scaled = Theory::new(&big, DriveLaw::RotatedSine).unwrap().band(64).unwrap();
    let unit = paper().band(64).unwrap();
    // the time unit √(m a²/k) is 1e75
    for (s, u) in scaled.band.iter().zip(&unit.band) {
        assert!(rel(s * 1e75, *u) < 1e-9, "{:?} against {:?}", scaled.band, unit.band);
    }
    let extreme = BeanieParams::new(1e-300, 1e300, 1e300, 1e-300, 1e300).unwrap();
    assert!(matches!(
        Theory::new(&extreme, DriveLaw::RotatedSine),
        Err(BandError::OutOfRange { .. })
    ));
}

/// Outside the band `J_LT` reverses (the forced response drains it, the wheel comes to lead,
/// the beanie turns); inside it grows and never does.
#[test]
fn j_lt_reverses_outside_the_band_and_never_inside() {
    let th = paper();
    let ode = OdeOptions::with_tolerances(1e-8, 1e-10);
    for w in [0.5, 0.8, 1.2, 1.5, 1.9, 2.2] {
        let r = th.reversals(w, 1.0, 2000.0, 10, &ode).unwrap();
        let inside = 1.0 < w && w < 3f64.sqrt();
        assert_eq!(r.momentum_reversals == 0, inside, "{r:?}");
        assert_eq!(r.momentum_time.is_none(), inside, "{r:?}");
        if inside {
            assert!(r.final_momentum > 5.0, "{r:?}");
        } else {
            // many reversals, tens of seconds apart
            assert!(r.momentum_reversals > 20 && r.momentum_time.unwrap() < 100.0, "{r:?}");
        }
    }
    assert!(matches!(
        th.reversals(0.5, 1.0, 100.0, 10, &ode),
        Err(BandError::TooShort { .. })
    ));
}
