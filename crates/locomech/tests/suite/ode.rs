//! The integrator layer: convergence order, accuracy against closed forms, events, errors.

use locomech::ode::{Control, NoObserver, Observer, OdeError, OdeOptions, OdeSystem, Sampler, StepView, integrate};

/// `ẏ = cos(t) y`, `y = exp(sin t)`: time-dependent, so a wrong `c` node would show.
struct TimeDependent;
impl OdeSystem<1> for TimeDependent {
    type Error = std::convert::Infallible;
    fn rhs(&self, t: f64, y: &[f64; 1], dy: &mut [f64; 1]) -> Result<(), Self::Error> {
        dy[0] = t.cos() * y[0];
        Ok(())
    }
}

struct Oscillator;
impl OdeSystem<2> for Oscillator {
    type Error = std::convert::Infallible;
    fn rhs(&self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) -> Result<(), Self::Error> {
        dy[0] = y[1];
        dy[1] = -y[0];
        Ok(())
    }
}

#[test]
fn fixed_step_dop853_converges_with_order_eight() {
    let t1 = 4.0;
    let mut errors = Vec::new();
    for n in [8, 16, 32] {
        let opts = OdeOptions {
            fixed_step: Some(t1 / n as f64),
            ..OdeOptions::default()
        };
        let sol = integrate(&TimeDependent, 0.0, [1.0], t1, &opts, &mut NoObserver).unwrap();
        assert_eq!(sol.stats.accepted, n);
        errors.push((sol.y[0] - t1.sin().exp()).abs());
    }
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!((7.5..9.5).contains(&order), "observed order {order} from {errors:?}");
    }
}

#[test]
fn adaptive_error_tracks_the_tolerance() {
    let mut last = f64::INFINITY;
    for rtol in [1e-6, 1e-9, 1e-12] {
        let opts = OdeOptions::with_tolerances(rtol, rtol * 1e-2);
        let sol = integrate(&TimeDependent, 0.0, [1.0], 10.0, &opts, &mut NoObserver).unwrap();
        let err = (sol.y[0] - 10f64.sin().exp()).abs() / 10f64.sin().exp();
        assert!(err < 50.0 * rtol, "rtol {rtol}: error {err}");
        assert!(err < last);
        last = err;
    }
}

#[test]
fn dense_output_samples_are_accurate() {
    let times: Vec<f64> = (0..=50).map(|k| 0.2 * k as f64).collect();
    let mut sampler = Sampler::new(times.clone());
    integrate(
        &Oscillator,
        0.0,
        [0.0, 1.0],
        10.0,
        &OdeOptions::with_tolerances(1e-11, 1e-13),
        &mut sampler,
    )
    .unwrap();
    assert_eq!(sampler.samples.len(), times.len());
    for (t, y) in &sampler.samples {
        assert!((y[0] - t.sin()).abs() < 1e-9, "t = {t}");
        assert!((y[1] - t.cos()).abs() < 1e-9, "t = {t}");
    }
}

struct FirstZero;
impl Observer<2> for FirstZero {
    fn observe(&mut self, step: &mut StepView<'_, 2>) -> Control<2> {
        if step.t > step.t_prev
            && let Some((t, y)) = step.locate(|_, y| y[0])
        {
            return Control::StopAt(t, y);
        }
        Control::Continue
    }
}

#[test]
fn events_are_located_on_the_dense_output() {
    let sol = integrate(
        &Oscillator,
        0.0,
        [1.0, 0.0],
        10.0,
        &OdeOptions::with_tolerances(1e-12, 1e-14),
        &mut FirstZero,
    )
    .unwrap();
    assert!(sol.stopped);
    assert!((sol.t - std::f64::consts::FRAC_PI_2).abs() < 1e-10, "{}", sol.t);
}

struct Fails;
impl OdeSystem<1> for Fails {
    type Error = String;
    fn rhs(&self, t: f64, y: &[f64; 1], dy: &mut [f64; 1]) -> Result<(), String> {
        if t > 0.5 {
            return Err(format!("singular at y = {}", y[0]));
        }
        dy[0] = 1.0;
        Ok(())
    }
}

struct Blows;
impl OdeSystem<1> for Blows {
    type Error = std::convert::Infallible;
    fn rhs(&self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) -> Result<(), Self::Error> {
        dy[0] = y[0] * y[0];
        Ok(())
    }
}

#[test]
fn failures_are_typed_errors_not_panics() {
    let o = OdeOptions::default();
    match integrate(&Fails, 0.0, [0.0], 1.0, &o, &mut NoObserver) {
        Err(OdeError::System { t, source }) => {
            assert!(t > 0.5 && t <= 1.0);
            assert!(source.starts_with("singular"));
        }
        other => panic!("{other:?}"),
    }
    // y' = y², y(0) = 1 blows up at t = 1.
    assert!(matches!(
        integrate(&Blows, 0.0, [1.0], 2.0, &o, &mut NoObserver),
        Err(OdeError::StepSizeTooSmall { .. } | OdeError::NonFinite { .. } | OdeError::MaxSteps { .. })
    ));
    for (t0, t1) in [(1.0, 1.0), (1.0, 0.0), (0.0, f64::INFINITY), (f64::NAN, 1.0)] {
        assert!(matches!(
            integrate(&Oscillator, t0, [0.0, 1.0], t1, &o, &mut NoObserver),
            Err(OdeError::InvalidRequest { .. })
        ));
    }
    let bad = OdeOptions::with_tolerances(-1.0, 1e-9);
    for (opts, y0) in [(bad, [0.0, 1.0]), (o, [f64::NAN, 1.0])] {
        assert!(matches!(
            integrate(&Oscillator, 0.0, y0, 1.0, &opts, &mut NoObserver),
            Err(OdeError::InvalidRequest { .. })
        ));
    }
    let few = OdeOptions { max_steps: 3, ..o };
    assert!(matches!(
        integrate(&Oscillator, 0.0, [0.0, 1.0], 100.0, &few, &mut NoObserver),
        Err(OdeError::MaxSteps { .. })
    ));
}

#[test]
fn dense_output_converges_with_order_at_least_seven() {
    let t1 = 4.0;
    let mut errors = Vec::new();
    for n in [8usize, 16, 32] {
        let h = t1 / n as f64;
        let opts = OdeOptions {
            fixed_step: Some(h),
            ..OdeOptions::default()
        };
        // sample at 0.3 and 0.7 of every step
        let times: Vec<f64> = (0..n)
            .flat_map(|k| [(k as f64 + 0.3) * h, (k as f64 + 0.7) * h])
            .collect();
        let mut sampler = Sampler::new(times);
        integrate(&TimeDependent, 0.0, [1.0], t1, &opts, &mut sampler).unwrap();
        let e = sampler
            .samples
            .iter()
            .map(|(t, y)| (y[0] - t.sin().exp()).abs())
            .fold(0.0, f64::max);
        errors.push(e);
    }
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(order >= 7.0, "observed dense-output order {order} from {errors:?}");
    }
}

/// Hairer, Nørsett & Wanner's Brusselator and Arenstorf orbit against arbitrary-precision
/// reference solutions (`oracle/ode_oracle.py`): the global error follows the tolerance and
/// falls as it is tightened.
struct Brusselator;

impl OdeSystem<2> for Brusselator {
    type Error = std::convert::Infallible;
    fn rhs(&self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) -> Result<(), Self::Error> {
        dy[0] = 1.0 + y[0] * y[0] * y[1] - 4.0 * y[0];
        dy[1] = 3.0 * y[0] - y[0] * y[0] * y[1];
        Ok(())
    }
}

struct Arenstorf {
    mu: f64,
}

impl OdeSystem<4> for Arenstorf {
    type Error = std::convert::Infallible;
    fn rhs(&self, _t: f64, y: &[f64; 4], dy: &mut [f64; 4]) -> Result<(), Self::Error> {
        let (mu, nu) = (self.mu, 1.0 - self.mu);
        let d1 = ((y[0] + mu).powi(2) + y[1] * y[1]).powf(1.5);
        let d2 = ((y[0] - nu).powi(2) + y[1] * y[1]).powf(1.5);
        dy[0] = y[2];
        dy[1] = y[3];
        dy[2] = y[0] + 2.0 * y[3] - nu * (y[0] + mu) / d1 - mu * (y[0] - nu) / d2;
        dy[3] = y[1] - 2.0 * y[2] - nu * y[1] / d1 - mu * y[1] / d2;
        Ok(())
    }
}

fn reference() -> serde_json::Value {
    serde_json::from_str(include_str!("../oracle/ode_reference.json")).unwrap()
}

fn arr<const N: usize>(v: &serde_json::Value) -> [f64; N] {
    std::array::from_fn(|i| v[i].as_f64().unwrap())
}

/// `max_i |y_i − want_i|` at every reference time, for one tolerance.
fn worst_error<const N: usize, S: OdeSystem<N, Error = std::convert::Infallible>>(
    sys: &S,
    y0: [f64; N],
    sol: &serde_json::Value,
    rtol: f64,
) -> (f64, usize) {
    let points = sol.as_array().unwrap();
    let times: Vec<f64> = points.iter().map(|p| p["t"].as_f64().unwrap()).collect();
    let t_end = *times.last().unwrap();
    let mut sampler = Sampler::new(times);
    let out = integrate(
        sys,
        0.0,
        y0,
        t_end,
        &OdeOptions::with_tolerances(rtol, rtol),
        &mut sampler,
    )
    .unwrap();
    let mut worst = 0.0f64;
    for ((_, y), p) in sampler.samples.iter().zip(points) {
        let want: [f64; N] = arr(&p["y"]);
        for i in 0..N {
            worst = worst.max((y[i] - want[i]).abs());
        }
    }
    (worst, out.stats.rhs_evals)
}

#[test]
fn hairer_reference_problems_are_solved_to_their_tolerance() {
    let r = reference();
    let b = &r["brusselator"];
    let a = &r["arenstorf"];
    let arenstorf = Arenstorf {
        mu: a["mu"].as_f64().unwrap(),
    };
    let mut last = (f64::INFINITY, f64::INFINITY);
    for rtol in [1e-6, 1e-8, 1e-10, 1e-12] {
        let (eb, _) = worst_error(&Brusselator, arr(&b["y0"]), &b["solution"], rtol);
        let (ea, evals) = worst_error(&arenstorf, arr(&a["y0"]), &a["solution"], rtol);
        // the Brusselator's solution is O(1) and well conditioned; the Arenstorf orbit passes
        // close to the moon and amplifies local errors by about 10³ (HNW, Fig. II.10.4)
        assert!(eb < 10.0 * rtol, "Brusselator at {rtol:e}: {eb:e}");
        assert!(ea < 1e4 * rtol, "Arenstorf at {rtol:e}: {ea:e} ({evals} evaluations)");
        assert!(eb < last.0 && ea < last.1, "errors fall with the tolerance");
        last = (eb, ea);
        eprintln!("rtol {rtol:e}: Brusselator {eb:.1e}, Arenstorf {ea:.1e} ({evals} evaluations)");
    }
}
