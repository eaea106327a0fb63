//! Minimum-perturbation body frames ("optimal coordinates", after Hatton and Choset): the
//! shape-dependent change of body frame `g' = g h(b)` that makes the local connection as small
//! as possible over a region of shape space, so that a gait's displacement is close to the
//! Stokes integral of its curvature.
//!
//! With `h = (p, θ_h)` the new connection is (`J` the quarter turn, `A^{xy}`, `A^θ` the rows)
//!
//! ```text
//! A'^{xy} = Rot(−θ_h) (A^{xy} + J p A^θ − ∂p/∂b),      A'^θ = A^θ − ∂θ_h/∂b .
//! ```
//!
//! The rotation does not change lengths, so `∫‖A'‖²` splits exactly into a problem for `θ_h`
//! alone (the gradient part of `A^θ`, the Hodge decomposition) and one for `p` alone, and both
//! are linear in the coefficients of `h` in a polynomial basis: two linear least-squares solves
//! (SVD) over sample shapes of the region, with no linearisation. Translational rows are
//! weighed in units of a length scale `L` (irrelevant to the minimiser, which separates).

// Indexing cannot panic here: monomial exponents have NB entries, coefficient vectors one per
// monomial, and shape vectors NB entries, all checked at construction.
#![allow(clippy::indexing_slicing)]

use super::LocalConnection;
use crate::Scalar;
use nalgebra::{DMatrix, DVector, SMatrix, SVector};

/// A body-frame change `h(b) = (p(b), θ(b))` with polynomial components in the normalised shape
/// `u = (b − c) / s` (per joint).
#[derive(Debug, Clone, PartialEq)]
pub struct PolynomialFrame {
    center: Vec<f64>,
    scale: Vec<f64>,
    /// Monomial exponents (one per joint), total degree 0 … degree.
    exponents: Vec<Vec<u8>>,
    x: Vec<f64>,
    y: Vec<f64>,
    theta: Vec<f64>,
}

/// Why a minimum-perturbation frame cannot be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrameFitError {
    /// The region or its sampling is unusable.
    #[error("invalid region: {reason}")]
    Region {
        /// What is wrong.
        reason: String,
    },
    /// The polynomial degree is out of range.
    #[error("the degree of the frame must lie in 1..=6, got {degree}")]
    Degree {
        /// The degree asked for.
        degree: usize,
    },
    /// Too few regular shapes in the region to determine the frame.
    #[error(
        "only {regular} of {total} sample shapes of the region are away from the singular set; {needed} are needed"
    )]
    TooFewShapes {
        /// Regular samples.
        regular: usize,
        /// All samples.
        total: usize,
        /// Samples needed.
        needed: usize,
    },
}

/// A box of shape space, sampled on a grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Region<const NB: usize> {
    /// Lower corner.
    pub lo: [f64; NB],
    /// Upper corner.
    pub hi: [f64; NB],
    /// Samples per joint (2 to 201; the grid has `samples^NB` points, at most 10⁶).
    pub samples: usize,
}

/// The fitted frame and how much it reduced the connection.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameFit {
    /// The frame change.
    pub frame: PolynomialFrame,
    /// Mean `‖A‖²` over the regular samples before (translation in units of `L`).
    pub cost_before: f64,
    /// Mean `‖A'‖²` after.
    pub cost_after: f64,
    /// Regular samples used.
    pub samples: usize,
    /// Samples left out as (near-)singular.
    pub excluded: usize,
}

/// Sample shapes nearer the singular set than this (in the connection's normalised
/// singularity measure) are left out of a fit.
pub const SINGULAR_MARGIN: f64 = 0.05;

impl PolynomialFrame {
    /// A frame change with the given coefficients of `x`, `y`, `θ` on the monomials of total
    /// degree `0..=degree` in `u = (b − center) / scale` (graded order, as
    /// [`Self::exponents`] lists them).
    ///
    /// # Errors
    /// [`FrameFitError`] for a degree outside `1..=6`, a non-finite centre, scales that are not
    /// positive, or coefficient lists of the wrong length or with non-finite entries.
    pub fn new<const NB: usize>(
        center: [f64; NB],
        scale: [f64; NB],
        degree: usize,
        coefficients: [Vec<f64>; 3],
    ) -> Result<Self, FrameFitError> {
        if !(1..=6).contains(&degree) {
            return Err(FrameFitError::Degree { degree });
        }
        if center.iter().any(|c| !c.is_finite()) || scale.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(FrameFitError::Region {
                reason: format!("centre {center:?} must be finite and scales {scale:?} positive"),
            });
        }
        let mut f = Self::zero(center, scale, degree);
        let m = f.exponents.len();
        let [x, y, theta] = coefficients;
        if [&x, &y, &theta]
            .iter()
            .any(|c| c.len() != m || c.iter().any(|v| !v.is_finite()))
        {
            return Err(FrameFitError::Region {
                reason: format!("each component needs {m} finite coefficients for degree {degree} in {NB} joints"),
            });
        }
        (f.x, f.y, f.theta) = (x, y, theta);
        Ok(f)
    }

    /// The identity frame change (no change of frame) with the basis of total degree `degree`.
    fn zero<const NB: usize>(center: [f64; NB], scale: [f64; NB], degree: usize) -> Self {
        let exponents = monomials(NB, degree);
        let n = exponents.len();
        Self {
            center: center.to_vec(),
            scale: scale.to_vec(),
            exponents,
            x: vec![0.0; n],
            y: vec![0.0; n],
            theta: vec![0.0; n],
        }
    }

    /// The number of joints the frame is defined for.
    pub fn joints(&self) -> usize {
        self.center.len()
    }

    /// Coefficients of `x`, `y` and `θ` on the monomials ([`Self::exponents`]).
    pub fn coefficients(&self) -> [&[f64]; 3] {
        [&self.x, &self.y, &self.theta]
    }

    /// The monomials' exponents, one per joint.
    pub fn exponents(&self) -> &[Vec<u8>] {
        &self.exponents
    }

    /// `h(b) = (p, θ)` and `∂p/∂b`, `∂θ/∂b` at `b` (any scalar), lengths times `unit`.
    pub fn evaluate<T: Scalar, const NB: usize>(&self, b: &SVector<T, NB>, unit: f64) -> FrameValue<T, NB> {
        let mut out = FrameValue {
            p: SVector::zeros(),
            theta: T::zero(),
            dp: SMatrix::zeros(),
            dtheta: SVector::zeros(),
        };
        if self.center.len() != NB {
            return out;
        }
        let u: [T; NB] = std::array::from_fn(|k| (b[k] - T::cst(self.center[k])) * (1.0 / self.scale[k]));
        for (m, e) in self.exponents.iter().enumerate() {
            // value and gradient of the monomial Π u_k^{e_k}
            let value = (0..NB).fold(T::one(), |acc, k| acc * powi(u[k], e[k]));
            let (cx, cy, ct) = (self.x[m] * unit, self.y[m] * unit, self.theta[m]);
            out.p[0] += value * cx;
            out.p[1] += value * cy;
            out.theta += value * ct;
            for j in 0..NB {
                if e[j] == 0 {
                    continue;
                }
                let d = (0..NB).fold(T::cst(f64::from(e[j]) / self.scale[j]), |acc, k| {
                    acc * powi(u[k], if k == j { e[k] - 1 } else { e[k] })
                });
                out.dp[(0, j)] += d * cx;
                out.dp[(1, j)] += d * cy;
                out.dtheta[j] += d * ct;
            }
        }
        out
    }

    /// The pose `h(b)` and `J_h = h⁻¹ ∂h/∂b = (Rot(−θ) ∂p/∂b, ∂θ/∂b)`, lengths times `unit`.
    pub fn pose_and_jacobian<T: Scalar, const NB: usize>(
        &self,
        b: &SVector<T, NB>,
        unit: f64,
    ) -> (crate::lie::Pose<T>, SMatrix<T, 3, NB>) {
        let v = self.evaluate(b, unit);
        let (s, c) = v.theta.sincos();
        let mut jh = SMatrix::<T, 3, NB>::zeros();
        for j in 0..NB {
            jh[(0, j)] = c * v.dp[(0, j)] + s * v.dp[(1, j)];
            jh[(1, j)] = -s * v.dp[(0, j)] + c * v.dp[(1, j)];
            jh[(2, j)] = v.dtheta[j];
        }
        (crate::lie::Pose::new(v.p[0], v.p[1], v.theta), jh)
    }
}

/// A frame change's value and first derivatives at one shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameValue<T, const NB: usize> {
    /// Origin `p(b)`.
    pub p: SVector<T, 2>,
    /// Heading `θ(b)`.
    pub theta: T,
    /// `∂p/∂b`.
    pub dp: SMatrix<T, 2, NB>,
    /// `∂θ/∂b`.
    pub dtheta: SVector<T, NB>,
}

fn powi<T: Scalar>(x: T, e: u8) -> T {
    (0..e).fold(T::one(), |acc, _| acc * x)
}

/// The exponents of every monomial in `n` variables of total degree `0..=degree`, in graded
/// order.
fn monomials(n: usize, degree: usize) -> Vec<Vec<u8>> {
    let mut out = vec![vec![0u8; n]];
    for d in 1..=degree {
        let mut level = Vec::new();
        fill(n, d, &mut vec![0u8; n], 0, &mut level);
        out.extend(level);
    }
    out
}

fn fill(n: usize, left: usize, cur: &mut Vec<u8>, k: usize, out: &mut Vec<Vec<u8>>) {
    if k + 1 == n {
        cur[k] = u8::try_from(left).unwrap_or(u8::MAX);
        out.push(cur.clone());
        cur[k] = 0;
        return;
    }
    for e in (0..=left).rev() {
        cur[k] = u8::try_from(e).unwrap_or(u8::MAX);
        fill(n, left - e, cur, k + 1, out);
    }
    cur[k] = 0;
}

/// `‖A'‖²` of the connection `a` (3 × NB) under the frame change `v`, translation in units of
/// `length`.
pub fn perturbation<const NB: usize>(a: &SMatrix<f64, 3, NB>, v: &FrameValue<f64, NB>, length: f64) -> f64 {
    let mut sum = 0.0;
    for j in 0..NB {
        let rx = a[(0, j)] - v.p[1] * a[(2, j)] - v.dp[(0, j)];
        let ry = a[(1, j)] + v.p[0] * a[(2, j)] - v.dp[(1, j)];
        let rt = a[(2, j)] - v.dtheta[j];
        sum += (rx * rx + ry * ry) / (length * length) + rt * rt;
    }
    sum
}

/// The minimum-perturbation frame change of polynomial `degree` over `region`, relative to the
/// connection's own frame; `length` is the unit of the translational rows (e.g. the longest
/// link).
///
/// # Errors
/// [`FrameFitError`] for an empty or non-finite region, a degree outside `1..=6`, or too few
/// regular sample shapes.
pub fn minimum_perturbation<C: LocalConnection<3, NB>, const NB: usize>(
    conn: &C,
    region: &Region<NB>,
    degree: usize,
    length: f64,
) -> Result<FrameFit, FrameFitError> {
    if !(1..=6).contains(&degree) {
        return Err(FrameFitError::Degree { degree });
    }
    let bad = |reason: String| Err(FrameFitError::Region { reason });
    if region.lo.iter().chain(&region.hi).any(|v| !v.is_finite()) || (0..NB).any(|k| region.hi[k] <= region.lo[k]) {
        return bad(format!(
            "the corners {:?} and {:?} must be finite with lo < hi in every joint",
            region.lo, region.hi
        ));
    }
    let total = (region.samples as f64).powi(NB as i32);
    if region.samples < 2 || region.samples > 201 || total > 1e6 {
        return bad(format!(
            "{} samples per joint: expected 2 to 201, with at most 10⁶ in all",
            region.samples
        ));
    }
    if !(length.is_finite() && length > 0.0) {
        return bad(format!("the length scale {length:?} must be positive and finite"));
    }
    let center: [f64; NB] = std::array::from_fn(|k| 0.5 * (region.lo[k] + region.hi[k]));
    let scale: [f64; NB] = std::array::from_fn(|k| 0.5 * (region.hi[k] - region.lo[k]));
    let mut frame = PolynomialFrame::zero(center, scale, degree);
    // sample the region; keep the regular shapes
    let n = region.samples;
    let mut shapes: Vec<(SVector<f64, NB>, SMatrix<f64, 3, NB>)> = Vec::new();
    let total = n.pow(NB as u32);
    for idx in 0..total {
        let mut rest = idx;
        let b = SVector::<f64, NB>::from_fn(|k, _| {
            let i = rest % n;
            rest /= n;
            region.lo[k] + (region.hi[k] - region.lo[k]) * i as f64 / (n - 1) as f64
        });
        if conn.singularity_measure(&b).abs() < SINGULAR_MARGIN {
            continue;
        }
        if let Ok(a) = conn.connection(&b)
            && a.iter().all(|v| v.is_finite())
        {
            shapes.push((b, a));
        }
    }
    let m = frame.exponents.len();
    let needed = 2 * m;
    if shapes.len() < needed {
        return Err(FrameFitError::TooFewShapes {
            regular: shapes.len(),
            total,
            needed,
        });
    }
    // the monomials' gradients and values at every sample
    let basis: Vec<(Vec<f64>, Vec<[f64; NB]>)> = shapes
        .iter()
        .map(|(b, _)| {
            let mut values = Vec::with_capacity(m);
            let mut grads = Vec::with_capacity(m);
            for k in 0..m {
                let mut single = frame.clone();
                single.x = vec![0.0; m];
                single.x[k] = 1.0;
                let v = single.evaluate(b, 1.0);
                values.push(v.p[0]);
                grads.push(std::array::from_fn(|j| v.dp[(0, j)]));
            }
            (values, grads)
        })
        .collect();
    // θ: min Σ |A^θ − ∇θ_h|² over the non-constant monomials (the constant turns the frame
    // rigidly and changes nothing)
    let rows = shapes.len() * NB;
    let mut lhs = DMatrix::<f64>::zeros(rows, m - 1);
    let mut rhs = DVector::<f64>::zeros(rows);
    for (s, ((_, a), (_, grads))) in shapes.iter().zip(&basis).enumerate() {
        for j in 0..NB {
            let r = s * NB + j;
            rhs[r] = a[(2, j)];
            for k in 1..m {
                lhs[(r, k - 1)] = grads[k][j];
            }
        }
    }
    let theta = lstsq(lhs, rhs);
    frame.theta = std::iter::once(0.0).chain(theta.iter().copied()).collect();
    // p: min Σ |A^{xy} + J p A^θ − ∂p/∂b|² (rows x then y; unknowns x-coefficients, y-coefficients)
    let rows = shapes.len() * NB * 2;
    let mut lhs = DMatrix::<f64>::zeros(rows, 2 * m);
    let mut rhs = DVector::<f64>::zeros(rows);
    for (s, ((_, a), (values, grads))) in shapes.iter().zip(&basis).enumerate() {
        for j in 0..NB {
            let (rx, ry) = (2 * (s * NB + j), 2 * (s * NB + j) + 1);
            // r_x = A^x_j − p_y A^θ_j − ∂_j p_x ;  r_y = A^y_j + p_x A^θ_j − ∂_j p_y
            rhs[rx] = a[(0, j)] / length;
            rhs[ry] = a[(1, j)] / length;
            for k in 0..m {
                lhs[(rx, k)] = grads[k][j] / length;
                lhs[(rx, m + k)] = values[k] * a[(2, j)] / length;
                lhs[(ry, k)] = -values[k] * a[(2, j)] / length;
                lhs[(ry, m + k)] = grads[k][j] / length;
            }
        }
    }
    let p = lstsq(lhs, rhs);
    frame.x = p.iter().take(m).copied().collect();
    frame.y = p.iter().skip(m).copied().collect();
    let identity = PolynomialFrame::zero(center, scale, degree);
    let mean = |f: &PolynomialFrame| {
        shapes
            .iter()
            .map(|(b, a)| perturbation(a, &f.evaluate(b, 1.0), length))
            .sum::<f64>()
            / shapes.len() as f64
    };
    Ok(FrameFit {
        cost_before: mean(&identity),
        cost_after: mean(&frame),
        samples: shapes.len(),
        excluded: total - shapes.len(),
        frame,
    })
}

/// The least-squares solution of `lhs x ≈ rhs` (minimum norm where rank-deficient).
fn lstsq(lhs: DMatrix<f64>, rhs: DVector<f64>) -> DVector<f64> {
    let svd = lhs.svd(true, true);
    let tol = svd.singular_values.max() * 1e-12;
    svd.solve(&rhs, tol)
        .unwrap_or_else(|_| DVector::zeros(svd.singular_values.len()))
}
