//! The wheeled chain's connection: derived from its constraints by the generic Pfaffian engine,
//! checked against the paper's closed form, a SymPy oracle, finite differences, and the claims
//! the paper makes about Fig. TL-ED.

use locomech::connection::grid::{ShapeGrid, evaluate};
use locomech::connection::{ConnectionError, LocalConnection, exterior_derivative, lie_bracket};
use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
use nalgebra::{SMatrix, SVector};
use serde_json::Value;
use std::f64::consts::{FRAC_PI_2, PI};

/// The paper's Eq. TL-recon, which displays `−A` for equal links of length `R`.
fn paper_closed_form(a1: f64, a2: f64, r: f64) -> SMatrix<f64, 3, 2> {
    let d = 2.0 / r * (-a1.sin() - (a1 - a2).sin() + a2.sin());
    let minus_a = SMatrix::<f64, 3, 2>::new(
        a1.cos() + (a1 - a2).cos(),
        1.0 + a1.cos(),
        0.0,
        0.0,
        2.0 / r * (a1.sin() + (a1 - a2).sin()),
        2.0 / r * a1.sin(),
    ) / d;
    -minus_a
}

fn shapes() -> Vec<[f64; 2]> {
    let mut v = Vec::new();
    let n = 23;
    for i in 0..n {
        for j in 0..n {
            let a1 = -2.9 + 5.8 * i as f64 / (n - 1) as f64;
            let a2 = -2.9 + 5.8 * j as f64 / (n - 1) as f64 + 0.0123;
            if (a1 - a2).abs() > 0.05 {
                v.push([a1, a2]);
            }
        }
    }
    v
}

#[test]
fn derived_connection_matches_the_papers_closed_form() {
    for r in [1.0, 0.5, 2.7] {
        let snake = WheeledChain::three_link(r, BodyFrame::Link1).unwrap();
        for b in shapes() {
            let a = snake.connection_at(b).unwrap();
            let reference = paper_closed_form(b[0], b[1], r);
            let scale = reference.abs().max().max(1.0);
            assert!(
                (a - reference).abs().max() <= 1e-12 * scale,
                "shape {b:?}, R = {r}: {a} vs {reference}"
            );
        }
    }
}

fn reference() -> Value {
    let text = include_str!("../oracle/snake_reference.json");
    serde_json::from_str(text).unwrap()
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn connection_exterior_derivative_and_bracket_match_the_sympy_oracle() {
    let data = reference();
    let cases = data["connections"].as_array().unwrap();
    assert!(cases.len() >= 30);
    for case in cases {
        let frame = match case["frame"].as_str().unwrap() {
            "link1" => BodyFrame::Link1,
            _ => BodyFrame::Middle,
        };
        let l = vec_of(&case["lengths"]);
        let b = vec_of(&case["shape"]);
        let snake = WheeledChain::new([l[0], l[1], l[2]], frame).unwrap();
        let a = snake.connection_at([b[0], b[1]]).unwrap();
        let rows = case["A"].as_array().unwrap();
        for i in 0..3 {
            let row = vec_of(&rows[i]);
            for j in 0..2 {
                assert!((a[(i, j)] - row[j]).abs() <= 1e-12 * (1.0 + row[j].abs()), "{case}");
            }
        }
        let da = exterior_derivative(&snake, [b[0], b[1]]).unwrap();
        let br = lie_bracket(&a);
        for (got, want) in [
            (da.as_slice(), vec_of(&case["dA"])),
            (br.as_slice(), vec_of(&case["bracket"])),
        ] {
            for k in 0..3 {
                assert!(
                    (got[k] - want[k]).abs() <= 1e-11 * (1.0 + want[k].abs()),
                    "{case}: {got:?} vs {want:?}"
                );
            }
        }
    }
}

/// Eighth-order central differences.
fn fd_partial(snake: &WheeledChain, b: [f64; 2], k: usize, h: f64) -> SMatrix<f64, 3, 2> {
    let c = [4.0 / 5.0, -1.0 / 5.0, 4.0 / 105.0, -1.0 / 280.0];
    let mut d = SMatrix::<f64, 3, 2>::zeros();
    for (m, w) in c.iter().enumerate() {
        let s = (m + 1) as f64 * h;
        let mut p = b;
        let mut q = b;
        p[k] += s;
        q[k] -= s;
        d += (snake.connection_at(p).unwrap() - snake.connection_at(q).unwrap()) * (*w / h);
    }
    d
}

#[test]
fn exact_derivatives_match_high_order_finite_differences_away_from_the_singular_line() {
    for frame in [BodyFrame::Link1, BodyFrame::Middle] {
        let snake = WheeledChain::new([1.0, 1.3, 0.8], frame.clone()).unwrap();
        for b in shapes().into_iter().step_by(7) {
            let s = snake.singularity_measure(&SVector::<f64, 2>::from(b));
            if s.abs() < 0.05 {
                continue;
            }
            let jac = snake.jacobian(b).unwrap();
            for k in 0..2 {
                let fd = fd_partial(&snake, b, k, 1e-3);
                let scale = fd.abs().max().max(1.0);
                assert!(
                    (jac.partials[k] - fd).abs().max() <= 1e-8 * scale,
                    "{frame:?} {b:?} ∂{k}: {} vs {fd}",
                    jac.partials[k]
                );
            }
        }
    }
}

/// A wrapper that only forwards `connection`, so its `jacobian` is the trait's default (dual
/// numbers pushed through the LU solve).
struct Generic(WheeledChain);
impl LocalConnection<3, 2> for Generic {
    fn connection<T: locomech::Scalar>(&self, b: &SVector<T, 2>) -> Result<SMatrix<T, 3, 2>, ConnectionError> {
        self.0.connection(b)
    }
}

#[test]
fn fast_pfaffian_derivative_equals_dual_numbers_through_the_solve() {
    let snake = WheeledChain::new([1.0, 0.9, 1.4], BodyFrame::Middle).unwrap();
    let generic = Generic(snake.clone());
    for b in shapes() {
        let fast = snake.jacobian(b).unwrap();
        let slow = generic.jacobian(b).unwrap();
        for k in 0..2 {
            let scale = slow.partials[k].abs().max().max(1.0);
            assert!((fast.partials[k] - slow.partials[k]).abs().max() <= 1e-12 * scale);
        }
    }
}

#[test]
fn middle_frame_changes_a_but_not_da() {
    let link1 = WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap();
    let middle = link1.with_frame(BodyFrame::Middle).unwrap();
    let b = [0.4, -0.7];
    let a1 = link1.connection_at(b).unwrap();
    let a2 = middle.connection_at(b).unwrap();
    assert!((a1 - a2).abs().max() > 0.1);
    // The θ row differs by the exact form dα1: A_mid,θ = A_link1,θ − (1, 0).
    assert!((a2[(2, 0)] - (a1[(2, 0)] - 1.0)).abs() < 1e-12);
    assert!((a2[(2, 1)] - a1[(2, 1)]).abs() < 1e-12);
    for b in shapes() {
        let d1 = exterior_derivative(&link1, b).unwrap();
        let d2 = exterior_derivative(&middle, b).unwrap();
        assert!((d1 - d2).abs().max() <= 1e-10 * d1.abs().max().max(1.0), "{b:?}");
    }
}

#[test]
fn singular_shapes_are_typed_errors() {
    let snake = WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap();
    for b in [[0.3, 0.3], [0.0, 0.0], [-1.1, -1.1], [PI, 0.2], [0.4, -PI]] {
        match snake.connection_at(b) {
            Err(ConnectionError::SingularShape { shape, .. }) => assert_eq!(shape, b.to_vec()),
            other => panic!("{b:?}: expected a singular shape, got {other:?}"),
        }
        assert!(matches!(snake.jacobian(b), Err(ConnectionError::SingularShape { .. })));
    }
    assert!(matches!(
        snake.connection_at([f64::NAN, 0.1]),
        Err(ConnectionError::NonFiniteShape { .. })
    ));
    let msg = snake.connection_at([0.3, 0.3]).unwrap_err().to_string();
    assert!(msg.contains("(α1, α2) = (0.3, 0.3)"), "{msg}");
}

#[test]
fn fig_tl_ed_claims_hold_on_the_plotted_range() {
    let grid = ShapeGrid::new(-FRAC_PI_2, FRAC_PI_2, 101).unwrap();
    for r in [1.0, 2.0] {
        let snake = WheeledChain::three_link(r, BodyFrame::Link1).unwrap();
        let field = evaluate(&grid, |b| exterior_derivative(&snake, b).map(|d| [-d[0], -d[1], -d[2]]));
        // The diagonal α1 = α2 is singular and masked (not NaN-poisoned).
        assert_eq!(field.masked(), 101);
        let n = grid.n();
        let mut min_x = f64::INFINITY;
        for i2 in 0..n {
            for i1 in 0..n {
                let Some(v) = field.get(i1, i2) else {
                    assert_eq!(i1, i2);
                    continue;
                };
                min_x = min_x.min(v[0]);
                // body y component vanishes identically
                assert!(v[1].abs() < 1e-9 * v[0].abs().max(1.0));
                // symmetric about α1 = α2 (both components)
                let t = field.get(i2, i1).unwrap();
                assert!((v[0] - t[0]).abs() <= 1e-9 * v[0].abs().max(1.0));
                assert!((v[2] - t[2]).abs() <= 1e-9 * v[2].abs().max(1.0));
                // θ antisymmetric about α1 = −α2: (α1, α2) → (−α2, −α1)
                if let Some(u) = field.get(n - 1 - i2, n - 1 - i1) {
                    assert!((v[2] + u[2]).abs() <= 1e-9 * v[2].abs().max(1.0));
                }
            }
        }
        // x plot of d(−A) ≥ R/4, with equality at (±π/2, ∓π/2).
        assert!(min_x >= r / 4.0 * (1.0 - 1e-12), "min {min_x}");
        assert!((min_x - r / 4.0).abs() < 1e-9 * r);
    }
}

#[test]
fn x_curvature_is_r_over_four_sin_squared_everywhere() {
    // Simplifying the closed form: d(−A)_x = R / (4 sin²((α1 − α2)/2)) ≥ R/4 on the whole torus
    // (equality where |α1 − α2| = π), so the paper's "non-negative everywhere" holds globally.
    for r in [1.0, 0.6] {
        let snake = WheeledChain::three_link(r, BodyFrame::Link1).unwrap();
        for b in shapes() {
            if (b[0].abs() - PI).abs() < 0.05 || (b[1].abs() - PI).abs() < 0.05 {
                continue;
            }
            let d = exterior_derivative(&snake, b).unwrap();
            let want = r / (4.0 * ((b[0] - b[1]) / 2.0).sin().powi(2));
            assert!((-d[0] - want).abs() <= 1e-10 * want, "{b:?}: {} vs {want}", -d[0]);
        }
    }
}
