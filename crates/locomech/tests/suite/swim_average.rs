//! Heading-averaged (representative) connections of a swimmer in a linear flow
//! (`analysis::swim::average`): the closed-form `⟨Rot θ⟩` and the 24-node Gauss–Legendre drift
//! against an independent composite quadrature (64 panels of 10 nodes), `d(−Ā)` against
//! central differences of `Ā`, the Jeffery rod's mean turning rate in closed form, a bent
//! shape's from its fitted drag constants, full turns, zero widths and bad ranges.

use locomech::analysis::swim::average::{
    AveragedConnection, HEADING_NODES, HeadingRange, HeadingRangeError, averaged_drift, averaged_heading_rate,
    heading_average, world_drift,
};
use locomech::analysis::swim::{LinearFlow, SwimError};
use locomech::connection::LocalConnection;
use locomech::lie::{Pose, rot};
use locomech::system::viscous_chain::ViscousChain;
use locomech::system::wheeled_chain::BodyFrame;
use nalgebra::{SMatrix, SVector};
use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::num::NonZeroUsize;

/// An independent rule: `panels` equal panels of a 10-node Gauss–Legendre rule, weights
/// summing to 1.
fn composite(lo: f64, hi: f64, panels: usize) -> Vec<(f64, f64)> {
    let rule = gauss_quad::GaussLegendre::new(NonZeroUsize::new(10).unwrap());
    let h = (hi - lo) / panels as f64;
    let mut out = Vec::new();
    for p in 0..panels {
        let mid = lo + h * (p as f64 + 0.5);
        for &(x, w) in rule.as_node_weight_pairs() {
            out.push((mid + 0.5 * h * x, 0.5 * w / panels as f64));
        }
    }
    out
}

fn direct(lo: f64, hi: f64) -> Vec<(f64, f64)> {
    composite(lo, hi, 64)
}

fn ranges() -> Vec<HeadingRange> {
    [
        (FRAC_PI_2, 2.0 * PI / 3.0),
        (PI, 7.0 * PI / 6.0),
        (0.3, 2.5),
        (-1.0, 4.0),
        (0.7, 0.7 + TAU),
    ]
    .iter()
    .map(|&(a, b)| HeadingRange::new(a, b).unwrap())
    .collect()
}

fn purcell() -> ViscousChain<2> {
    ViscousChain::purcell(2.0, BodyFrame::Middle).unwrap()
}

fn max_abs<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> f64 {
    m.iter().fold(0.0f64, |a, v| a.max(v.abs()))
}

/// The rule's error on the harmonics `cos kθ`, `sin kθ` (the drift's, `k ≤ 3`) against their
/// exact means, over every test range; and that it is not trivially exact for far higher ones.
#[test]
fn the_heading_rule_integrates_the_drift_harmonics_to_round_off() {
    let mut worst = 0.0f64;
    for r in ranges() {
        let nodes = r.heading_nodes();
        assert_eq!(nodes.len(), HEADING_NODES);
        let w = r.width();
        for k in 0..=3 {
            let kf = k as f64;
            let (c, s) = nodes.iter().fold((0.0, 0.0), |(c, s), (t, wt)| {
                (c + wt * (kf * t).cos(), s + wt * (kf * t).sin())
            });
            let (c0, s0) = if k == 0 {
                (1.0, 0.0)
            } else {
                (
                    ((kf * r.hi()).sin() - (kf * r.lo()).sin()) / (kf * w),
                    ((kf * r.lo()).cos() - (kf * r.hi()).cos()) / (kf * w),
                )
            };
            worst = worst.max((c - c0).abs()).max((s - s0).abs());
        }
    }
    eprintln!("24-node rule, harmonics k ≤ 3: worst error {worst:e}");
    assert!(worst < 1e-15, "{worst}");
    // a 4-node rule is visibly inexact for k = 3 over a full turn: the test can fail
    let r = HeadingRange::full_turn(0.0).unwrap();
    let four: f64 = r
        .nodes(NonZeroUsize::new(4).unwrap())
        .iter()
        .map(|(t, w)| w * (3.0 * t).cos())
        .sum();
    assert!(four.abs() > 1e-3, "{four}");
}

/// `⟨Rot θ⟩ = sinc(w/2) Rot(θ̄)` against the composite rule; zero over a full turn; `Rot(θ0)`
/// over a zero width.
#[test]
fn the_mean_rotation_is_the_swim_average_of_the_rotation() {
    let mut worst = 0.0f64;
    for r in ranges() {
        let want = direct(r.lo(), r.hi())
            .iter()
            .fold(SMatrix::<f64, 2, 2>::zeros(), |m, (t, w)| m + rot(*t) * *w);
        worst = worst.max(max_abs(&(r.mean_rotation() - want)));
    }
    eprintln!("⟨Rot θ⟩ closed form vs composite rule: {worst:e}");
    assert!(worst < 1e-15, "{worst}");
    for lo in [0.0, 1.3, -2.0] {
        let turn = HeadingRange::full_turn(lo).unwrap().mean_rotation();
        assert!(max_abs(&turn) < 1e-16, "{turn}");
        let point = HeadingRange::new(lo, lo).unwrap().mean_rotation();
        assert_eq!(point, rot(lo));
    }
}

/// `Ā(b) = (⟨Rot θ⟩ A_xy, A_θ)` and `d(−Ā)` against the composite average of the pointwise
/// world-frame connection `Rot(θ) A_xy` and of its pointwise `Rot(θ) d(−A)_xy`; `d(−Ā)` also
/// against central differences of `Ā` (step 1e-5).
#[test]
fn the_swim_averaged_connection_and_its_exterior_derivative_match_direct_quadrature() {
    let sw = purcell();
    let (mut worst_a, mut worst_d, mut worst_fd) = (0.0f64, 0.0f64, 0.0f64);
    for r in ranges() {
        let avg = AveragedConnection::new(&sw, r);
        for b in [[0.5, -0.3], [1.0, 1.2], [-0.8, 0.2]] {
            let a = sw.connection_at(b).unwrap();
            let da = sw.exterior_derivative(b).unwrap();
            let (mut want, mut want_d) = (SMatrix::<f64, 3, 2>::zeros(), SVector::<f64, 3>::zeros());
            for (t, w) in direct(r.lo(), r.hi()) {
                let top = rot(t) * a.fixed_rows::<2>(0);
                let mut rows = want.fixed_rows_mut::<2>(0);
                rows += top * w;
                want[(2, 0)] += w * a[(2, 0)];
                want[(2, 1)] += w * a[(2, 1)];
                let dt = rot(t) * da.fixed_rows::<2>(0);
                want_d[0] += w * dt[0];
                want_d[1] += w * dt[1];
                want_d[2] += w * da[2];
            }
            let got = avg.connection_at(b).unwrap();
            worst_a = worst_a.max(max_abs(&(got - want)) / max_abs(&a));
            let d = avg.exterior_derivative(b).unwrap();
            worst_d = worst_d.max(max_abs(&(d - want_d)) / max_abs(&da));
            // central differences: dĀ = ∂Ā_{:,2}/∂α1 − ∂Ā_{:,1}/∂α2
            let h = 1e-5;
            let at = |db: [f64; 2]| avg.connection_at([b[0] + db[0], b[1] + db[1]]).unwrap();
            let d1 = (at([h, 0.0]) - at([-h, 0.0])) / (2.0 * h);
            let d2 = (at([0.0, h]) - at([0.0, -h])) / (2.0 * h);
            let fd = d1.column(1) - d2.column(0);
            worst_fd = worst_fd.max(max_abs(&(d - fd)) / max_abs(&da));
        }
    }
    eprintln!("Ā vs composite {worst_a:e}; d(Ā) vs composite {worst_d:e}; vs central differences {worst_fd:e}");
    assert!(worst_a < 1e-14, "{worst_a}");
    assert!(worst_d < 1e-14, "{worst_d}");
    assert!(worst_fd < 1e-8, "{worst_fd}");
}

/// Over a full turn the translation rows of `Ā` and of `d(−Ā)` vanish; the rotation row is
/// the body connection's. Over a zero width everything is the pointwise value at `θ0`.
#[test]
fn full_turns_cancel_the_swim_translation_and_zero_widths_are_pointwise() {
    let sw = purcell();
    let b = [0.6, -0.9];
    let a = sw.connection_at(b).unwrap();
    let da = sw.exterior_derivative(b).unwrap();
    let shear = LinearFlow::shear(0.4).unwrap();
    for lo in [0.0, 2.2] {
        let turn = heading_average(&sw, &shear, [0.3, 1.0], b, HeadingRange::full_turn(lo).unwrap()).unwrap();
        let top = max_abs(&turn.connection.fixed_rows::<2>(0).into_owned()) / max_abs(&a);
        let ((i, j), d) = turn.neg_d_connection[0];
        assert_eq!((i, j), (0, 1));
        let dtop = d[0].abs().max(d[1].abs()) / max_abs(&da);
        eprintln!("full turn from {lo}: |Ā_xy|/|A| = {top:e}, |d(−Ā)_xy|/|dA| = {dtop:e}");
        assert!(top < 1e-15 && dtop < 1e-15, "{top} {dtop}");
        assert_eq!(turn.connection.row(2), a.row(2));
        assert!((d[2] + da[2]).abs() <= 1e-15 * max_abs(&da), "{} vs {}", d[2], da[2]);
    }
    let flow = LinearFlow::new([0.2, -0.1], [[0.1, 0.5], [-0.3, -0.1]]).unwrap();
    for th in [0.0, 1.1, -2.7] {
        let point = heading_average(&sw, &flow, [0.4, -1.2], b, HeadingRange::new(th, th).unwrap()).unwrap();
        let top = rot(th) * a.fixed_rows::<2>(0);
        assert!(max_abs(&(point.connection.fixed_rows::<2>(0) - top)) <= 1e-16 * max_abs(&a));
        let drift = world_drift(&sw, &flow, &Pose::new(0.4, -1.2, th), b).unwrap();
        let dev = max_abs(&(point.drift - drift)) / max_abs(&drift);
        assert!(dev < 1e-15, "θ {th}: {} vs {drift}", point.drift);
        assert_eq!(point.heading_rate, point.drift[2]);
    }
}

/// A straight rigid chain in shear turns at `θ̇ = −γ sin²θ` whatever its drag, so its mean
/// rate over `[θ0, θ1]` is `−γ/2 (1 − (sin 2θ1 − sin 2θ0)/(2(θ1 − θ0)))`, `−γ/2` over a turn;
/// with its centre at height `y` the mean drift is `(γ y, 0)`.
#[test]
fn a_straight_swimmer_in_shear_turns_at_the_averaged_jeffery_rate() {
    let mut worst = 0.0f64;
    for ratio in [1.5, 2.0, 4.0] {
        let sw = ViscousChain::purcell(ratio, BodyFrame::Middle).unwrap();
        for gamma in [0.1, -0.3, 2.0] {
            let shear = LinearFlow::shear(gamma).unwrap();
            for r in ranges() {
                let (t0, t1) = (r.lo(), r.hi());
                let want = -gamma / 2.0 * (1.0 - ((2.0 * t1).sin() - (2.0 * t0).sin()) / (2.0 * (t1 - t0)));
                let got = averaged_heading_rate(&sw, &shear, [0.0; 2], r).unwrap();
                worst = worst.max((got - want).abs() / gamma.abs());
                let y = 1.7;
                let d = averaged_drift(&sw, &shear, [-3.0, y], [0.0; 2], r).unwrap();
                assert!((d[0] - gamma * y).abs() < 1e-14 * gamma.abs(), "{d}");
                assert!(d[1].abs() < 1e-14 * gamma.abs(), "{d}");
            }
            let turn = averaged_heading_rate(&sw, &shear, [0.0; 2], HeadingRange::full_turn(0.4).unwrap()).unwrap();
            assert!((turn + gamma / 2.0).abs() < 1e-15 * gamma.abs(), "{turn}");
        }
    }
    eprintln!("mean Jeffery rate vs closed form: worst |error|/|γ| {worst:e}");
    assert!(worst < 1e-15, "{worst}");
}

/// A bent rigid shape turns at `θ̇ = −γ/2 + (γ/2)(B₁ cos 2θ + B₂ sin 2θ)`: `B₁`, `B₂` fitted
/// from the pointwise rate at `θ = 0` and `π/4` give the mean over the range in closed form.
#[test]
fn a_bent_swimmers_mean_heading_rate_follows_from_its_drag_constants() {
    let sw = purcell();
    let gamma = 0.25;
    let shear = LinearFlow::shear(gamma).unwrap();
    let mut worst = 0.0f64;
    for b in [[0.8, 0.8], [1.0, -0.4]] {
        let rate = |th: f64| world_drift(&sw, &shear, &Pose::new(0.0, 0.0, th), b).unwrap()[2];
        let b1 = (rate(0.0) + gamma / 2.0) * 2.0 / gamma;
        let b2 = (rate(PI / 4.0) + gamma / 2.0) * 2.0 / gamma;
        // the model holds (a third heading)
        let model = -gamma / 2.0 + gamma / 2.0 * (b1 * (2.0f64 * 1.1).cos() + b2 * (2.0f64 * 1.1).sin());
        assert!((rate(1.1) - model).abs() < 1e-15, "{} vs {model}", rate(1.1));
        for r in ranges() {
            let w = r.width();
            let c2 = ((2.0 * r.hi()).sin() - (2.0 * r.lo()).sin()) / (2.0 * w);
            let s2 = ((2.0 * r.lo()).cos() - (2.0 * r.hi()).cos()) / (2.0 * w);
            let want = -gamma / 2.0 + gamma / 2.0 * (b1 * c2 + b2 * s2);
            let got = averaged_heading_rate(&sw, &shear, b, r).unwrap();
            worst = worst.max((got - want).abs() / gamma);
        }
        eprintln!("bent {b:?}: B1 {b1}, B2 {b2}");
    }
    eprintln!("bent mean rate vs closed form: worst |error|/|γ| {worst:e}");
    assert!(worst < 1e-14, "{worst}");
}

/// The averaged drift of a bent swimmer in a shear (at two heights) and in a general linear
/// flow, against the composite average of the pointwise world-frame drift.
#[test]
fn the_swim_averaged_drift_matches_direct_quadrature() {
    let sw = purcell();
    let link1 = ViscousChain::purcell(3.0, BodyFrame::Link1).unwrap();
    let flows = [
        LinearFlow::shear(0.3).unwrap(),
        LinearFlow::new([0.2, -0.1], [[0.1, 0.5], [-0.3, -0.1]]).unwrap(),
    ];
    let mut worst = 0.0f64;
    for chain in [&sw, &link1] {
        for flow in &flows {
            for pos in [[0.0, 0.0], [0.5, 1.5]] {
                for b in [[0.7, -0.4], [1.1, 0.9]] {
                    for r in ranges() {
                        let mut want = SVector::<f64, 3>::zeros();
                        for (t, w) in direct(r.lo(), r.hi()) {
                            want += world_drift(chain, flow, &Pose::new(pos[0], pos[1], t), b).unwrap() * w;
                        }
                        let got = averaged_drift(chain, flow, pos, b, r).unwrap();
                        worst = worst.max(max_abs(&(got - want)) / max_abs(&want).max(1e-3));
                    }
                }
            }
        }
    }
    eprintln!("averaged drift vs composite rule: worst relative {worst:e}");
    assert!(worst < 1e-14, "{worst}");
    // the shear's drift depends on the height: (γ Δy, 0) more at y + Δy, at every heading
    let shear = &flows[0];
    let r = HeadingRange::new(0.3, 2.5).unwrap();
    let low = averaged_drift(&sw, shear, [0.0, 0.0], [0.7, -0.4], r).unwrap();
    let high = averaged_drift(&sw, shear, [0.0, 2.0], [0.7, -0.4], r).unwrap();
    assert!((high[0] - low[0] - 0.3 * 2.0).abs() < 1e-14 && (high[1] - low[1]).abs() < 1e-15);
    assert_eq!(high[2], low[2]);
}

#[test]
fn bad_swim_heading_ranges_are_typed_errors() {
    assert!(matches!(
        HeadingRange::new(1.0, 0.5),
        Err(HeadingRangeError::Reversed { .. })
    ));
    for (a, b) in [
        (f64::NAN, 1.0),
        (0.0, f64::NAN),
        (0.0, f64::INFINITY),
        (f64::NEG_INFINITY, 0.0),
    ] {
        assert!(
            matches!(HeadingRange::new(a, b), Err(HeadingRangeError::NotFinite { .. })),
            "{a} {b}"
        );
    }
    assert!(matches!(
        HeadingRange::new(0.0, TAU + 1e-9),
        Err(HeadingRangeError::WiderThanTurn { .. })
    ));
    assert!(HeadingRange::new(-PI, PI).is_ok());
    // extreme ends are named briefly: 1e300, not its 301 digits
    let huge = HeadingRange::new(-1e300, 1e300).unwrap_err().to_string();
    assert!(matches!(
        HeadingRange::new(-1e300, 1e300),
        Err(HeadingRangeError::WiderThanTurn { .. })
    ));
    assert!(huge.len() < 120 && huge.contains("1e300"), "{huge}");
    assert!(HeadingRange::full_turn(f64::NAN).is_err());
    let e: SwimError = HeadingRange::new(2.0, 1.0).unwrap_err().into();
    let msg = e.to_string();
    assert!(!msg.contains('\n') && msg.contains("θ1 must not be below θ0"), "{msg}");
    let sw = purcell();
    let r = HeadingRange::new(0.0, 1.0).unwrap();
    let shear = LinearFlow::shear(0.1).unwrap();
    assert!(matches!(
        averaged_drift(&sw, &shear, [0.0, f64::NAN], [0.0; 2], r),
        Err(SwimError::Parameter(_))
    ));
    assert!(matches!(
        averaged_drift(&sw, &shear, [0.0; 2], [f64::NAN, 0.0], r),
        Err(SwimError::Connection(_))
    ));
}

/// The accuracy argument: in a linear flow the world-frame drift is a trigonometric polynomial
/// of degree ≤ 3 in `θ` (the heading rate of degree ≤ 2), so the harmonics `k ≥ 4` of 16
/// equally spaced samples are round-off, for bent shapes, two body frames and a general flow.
#[test]
fn the_swim_world_drift_has_no_harmonic_above_three() {
    let flow = LinearFlow::new([0.2, -0.1], [[0.1, 0.5], [-0.3, -0.1]]).unwrap();
    let n = 16;
    let (mut high, mut low, mut rate_high) = (0.0f64, 0.0f64, 0.0f64);
    for chain in [purcell(), ViscousChain::purcell(3.0, BodyFrame::Link1).unwrap()] {
        for b in [[0.7, -0.4], [1.1, 0.9]] {
            let samples: Vec<SVector<f64, 3>> = (0..n)
                .map(|j| {
                    let th = TAU * j as f64 / n as f64;
                    world_drift(&chain, &flow, &Pose::new(0.5, 1.5, th), b).unwrap()
                })
                .collect();
            for k in 0..=n / 2 {
                for comp in 0..3 {
                    let (c, s) = samples.iter().enumerate().fold((0.0, 0.0), |(c, s), (j, v)| {
                        let a = TAU * (k * j) as f64 / n as f64;
                        (c + v[comp] * a.cos(), s + v[comp] * a.sin())
                    });
                    let amp = c.hypot(s) / n as f64;
                    if k >= 4 {
                        high = high.max(amp);
                    } else {
                        low = low.max(amp);
                    }
                    if comp == 2 && k >= 3 {
                        rate_high = rate_high.max(amp);
                    }
                }
            }
        }
    }
    eprintln!("drift harmonics: largest k ≤ 3 {low:e}, largest k ≥ 4 {high:e}; heading rate k ≥ 3 {rate_high:e}");
    assert!(low > 1e-2, "{low}");
    assert!(high < 4e-15 * low.max(1.0), "{high}");
    assert!(rate_high < 4e-15 * low.max(1.0), "{rate_high}");
}
