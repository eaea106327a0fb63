//! Numerical building blocks: the sine kernel, the small dense solves, parameter checks.

/// `(sin, cos)` of values and of dual numbers.
mod scalar {
    use locomech::Scalar;
    use locomech::scalar::sin_cos;
    use num_dual::{Dual64, DualSVec64};

    #[test]
    fn fast_sincos_of_duals_carries_the_derivative() {
        let x = Dual64::from_re(0.7).derivative();
        let (s, c) = x.sincos();
        assert!((s.re - 0.7f64.sin()).abs() < 1e-16 && (s.eps - 0.7f64.cos()).abs() < 1e-16);
        assert!((c.eps + 0.7f64.sin()).abs() < 1e-16);
        let v = DualSVec64::<2>::from_re(-1.3).derivative(1);
        let (s, c) = v.sincos();
        let ds = s.eps.0.unwrap();
        let dc = c.eps.0.unwrap();
        assert_eq!(ds[0], 0.0);
        assert!((ds[1] - (-1.3f64).cos()).abs() < 1e-16 && (dc[1] - 1.3f64.sin()).abs() < 1e-16);
    }

    /// Against correctly rounded values from an mpmath oracle (`tests/oracle/trig_oracle.py`),
    /// over small, moderate and huge arguments (past the fallback limit) and the doubles
    /// nearest to multiples of π/2: within 2 ulp of 1 everywhere.
    #[test]
    fn agrees_with_the_high_precision_oracle() {
        let data: serde_json::Value = serde_json::from_str(include_str!("../oracle/trig_reference.json")).unwrap();
        let values = data["values"].as_array().unwrap();
        assert!(values.len() > 1000);
        for v in values {
            let x = v["x"].as_f64().unwrap();
            let (s, c) = sin_cos(x);
            let (s0, c0) = (v["sin"].as_f64().unwrap(), v["cos"].as_f64().unwrap());
            let e = (s - s0).abs().max((c - c0).abs()) / f64::EPSILON;
            assert!(e <= 2.0, "x = {x}: ({s}, {c}) vs ({s0}, {c0}): {e} ulp");
        }
    }

    #[test]
    fn constants_and_values_round_trip() {
        assert_eq!(<f64 as Scalar>::cst(2.5).value(), 2.5);
        let d = <Dual64 as Scalar>::cst(-1.5);
        assert_eq!(d.value(), -1.5);
        assert_eq!(d.eps, 0.0);
    }
}

/// The closed-form 3×3 solve, the row elimination and its power-of-two scaling.
mod kkt {
    use locomech::dynamics::kkt::{pow2_near, solve_rows, solve3};
    use nalgebra::{SMatrix, SVector};

    /// The closed form agrees with the elimination on well-conditioned systems of any scale,
    /// and both refuse singular ones.
    #[test]
    fn solve3_is_the_elimination() {
        for k in 0..200 {
            let f = |i: usize| ((k * 13 + i) as f64 * 0.7311).sin();
            let scale = 10f64.powi((k % 17) as i32 - 8);
            let a = SMatrix::<f64, 3, 3>::from_fn(|r, c| scale * (f(3 * r + c) + if r == c { 2.5 } else { 0.0 }));
            let b = SVector::<f64, 3>::from_fn(|r, _| f(20 + r));
            let x = solve3(&a, &b).unwrap();
            let rows: [[f64; 3]; 3] = std::array::from_fn(|r| std::array::from_fn(|c| a[(r, c)]));
            let y = solve_rows(rows, [b[0], b[1], b[2]]).unwrap();
            let y = SVector::<f64, 3>::from(y);
            assert!((x - y).amax() <= 1e-13 * y.amax(), "{k}: {x} vs {y}");
            // a residual at round-off
            assert!((a * x - b).amax() < 1e-13);
        }
        let singular = SMatrix::<f64, 3, 3>::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 1.0, 1.0);
        assert!(solve3(&singular, &SVector::from([1.0, 2.0, 3.0])).is_none());
        assert!(solve3(&(singular * 1e150), &SVector::from([1.0, 2.0, 3.0])).is_none());
        let mut nan = SMatrix::<f64, 3, 3>::identity();
        nan[(1, 2)] = f64::NAN;
        assert!(solve3(&nan, &SVector::from([1.0, 2.0, 3.0])).is_none());
    }

    /// The definition: `2^round(log₂ x)` clamped to `2^±1000`, for normal and subnormal `x`,
    /// across the whole exponent range and on both sides of every `√2 · 2^k` boundary.
    #[test]
    fn pow2_near_is_the_nearest_power_of_two() {
        let reference = |x: f64| 2f64.powi(x.log2().round().clamp(-1000.0, 1000.0) as i32);
        let mut xs = vec![
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE / 3.0,
            5e-324,
            f64::MAX,
            1.0,
            1.5,
            0.75,
        ];
        for k in -1074..=1023 {
            let b = std::f64::consts::SQRT_2 * 2f64.powi(k);
            if b.is_finite() && b > 0.0 {
                xs.extend([
                    b,
                    b.next_up(),
                    b.next_down(),
                    2f64.powi(k),
                    1.2 * 2f64.powi(k),
                    1.9 * 2f64.powi(k),
                ]);
            }
        }
        for x in xs.into_iter().filter(|x| x.is_finite() && *x > 0.0) {
            let (p, r) = (pow2_near(x), reference(x));
            // log₂ may round an argument within an ulp of √2 · 2^k either way
            let boundary = (x / (std::f64::consts::SQRT_2 * r)).ln().abs() < 1e-15
                || (x / (std::f64::consts::SQRT_2 * r / 2.0)).ln().abs() < 1e-15;
            assert!(p == r || boundary, "{x:e}: {p:e} vs {r:e}");
            assert!(p.is_finite() && p > 0.0 && (1.0 / p).is_finite());
        }
    }
}

/// Parameter validation.
mod param {
    use locomech::param::{non_negative, positive};

    #[test]
    fn rejects_what_it_should() {
        assert_eq!(positive("R", 1.0), Ok(1.0));
        assert_eq!(positive("R", 0.0).unwrap_err().reason, "must be positive");
        assert_eq!(positive("R", -1.0).unwrap_err().reason, "must be positive");
        assert_eq!(positive("R", f64::NAN).unwrap_err().reason, "must be a finite number");
        assert_eq!(
            positive("R", f64::INFINITY).unwrap_err().reason,
            "must be a finite number"
        );
        assert_eq!(non_negative("J", 0.0), Ok(0.0));
        assert_eq!(non_negative("J", -0.1).unwrap_err().reason, "must not be negative");
        let e = positive("Ml", -2.0).unwrap_err();
        assert_eq!(e.to_string(), "invalid parameter Ml = -2.0: must be positive");
    }
}
