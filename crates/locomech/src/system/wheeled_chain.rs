//! The three-link kinematic wheeled chain ("wheeled snake").
//!
//! Links `i = 1, 2, 3` of lengths `R_i` carry a wheel at their centre that forbids motion
//! perpendicular to the link. Shape `b = (α1, α2)`: relative joint angles, `θ2 = θ1 + α1`,
//! `θ3 = θ2 + α2`. The fiber is the pose of the body frame: by default the paper's frame
//! ([`BodyFrame::Link1`]: centre of link 1, x-axis along link 1 towards link 2), optionally the
//! centre of the middle link ([`BodyFrame::Middle`], x-axis along link 2).
//!
//! The three wheel constraints give the reduced Pfaffian form `ω_ξ ξ + ω_b ḃ = 0` implemented
//! here; the local connection follows from the generic engine in
//! [`connection::pfaffian`](crate::connection::pfaffian). It is singular where the three
//! wheel axles meet in a point or are parallel: `α1 = α2` for equal links, and `α_i = ±π`.

// Indexing cannot panic here: fixed 2-vectors and 3×2 matrices indexed below their const dimensions.
#![allow(clippy::indexing_slicing)]

use crate::Scalar;
use crate::connection::PfaffianSystem;
use crate::param::{InvalidParameter, positive};
use crate::system::{Body, RigidBodies};
use nalgebra::{SMatrix, SVector};

/// Where the body frame sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum BodyFrame {
    /// Centre of link 1, x-axis along link 1 pointing to link 2 (the paper's frame).
    #[default]
    Link1,
    /// Centre of link 2, x-axis along link 2.
    Middle,
}

/// The three-link wheeled chain.
///
/// ```
/// use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
/// let snake = WheeledChain::new([1.0, 1.5, 1.0], BodyFrame::Link1).unwrap();
/// assert_eq!(snake.lengths(), [1.0, 1.5, 1.0]);
/// assert!(WheeledChain::three_link(-1.0, BodyFrame::Link1).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct WheeledChain {
    lengths: [f64; 3],
    frame: BodyFrame,
    /// The length scale `L` (the longest link) in whose units the constraints are written.
    #[cfg_attr(feature = "serde", serde(skip))]
    scale: f64,
}

impl WheeledChain {
    /// A chain with link lengths `[R1, R2, R3]`.
    ///
    /// # Errors
    /// [`InvalidParameter`] for a link length that is not finite and positive.
    pub fn new(lengths: [f64; 3], frame: BodyFrame) -> Result<Self, InvalidParameter> {
        for (i, r) in lengths.iter().enumerate() {
            positive(&format!("R{}", i + 1), *r)?;
        }
        let scale = lengths.iter().fold(0.0f64, |m, r| m.max(*r));
        Ok(Self { lengths, frame, scale })
    }

    /// The paper's robot: three links of length `R`.
    ///
    /// # Errors
    /// [`InvalidParameter`] for a link length that is not finite and positive.
    pub fn three_link(r: f64, frame: BodyFrame) -> Result<Self, InvalidParameter> {
        positive("R", r)?;
        Self::new([r; 3], frame)
    }

    /// Link lengths `[R1, R2, R3]`.
    pub fn lengths(&self) -> [f64; 3] {
        self.lengths
    }

    /// The body frame.
    pub fn frame(&self) -> BodyFrame {
        self.frame
    }

    /// The same chain with another body frame.
    pub fn with_frame(&self, frame: BodyFrame) -> Self {
        Self { frame, ..*self }
    }

    /// Link-centre positions and headings in the body frame (with shape derivatives).
    pub fn links<T: Scalar>(&self, b: &SVector<T, 2>) -> [Body<T, 2>; 3] {
        let half = |r: f64| T::cst(0.5 * r);
        let [r1, r2, r3] = self.lengths;
        let (s1, c1) = b[0].sincos();
        let (s2, c2) = b[1].sincos();
        // Unit vectors along the links: headings 0, α1, α1 + α2 (addition formulas, no extra trig).
        let u = [
            SVector::<T, 2>::new(T::one(), T::zero()),
            SVector::<T, 2>::new(c1, s1),
            SVector::<T, 2>::new(c1 * c2 - s1 * s2, s1 * c2 + c1 * s2),
        ];
        let heading = [T::zero(), b[0], b[0] + b[1]];
        let d_heading = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
        let perp = |v: &SVector<T, 2>| SVector::<T, 2>::new(-v[1], v[0]);
        let p1 = SVector::<T, 2>::zeros();
        let p2 = u[0] * half(r1) + u[1] * half(r2);
        let p3 = p2 + u[1] * half(r2) + u[2] * half(r3);
        let z = SVector::<T, 2>::zeros();
        let dp = [
            SMatrix::<T, 2, 2>::zeros(),
            SMatrix::<T, 2, 2>::from_columns(&[perp(&u[1]) * half(r2), z]),
            SMatrix::<T, 2, 2>::from_columns(&[
                perp(&u[1]) * T::cst(r2) + perp(&u[2]) * half(r3),
                perp(&u[2]) * half(r3),
            ]),
        ];
        let positions = [p1, p2, p3];
        let link1: [Body<T, 2>; 3] = std::array::from_fn(|i| Body {
            position: positions[i],
            heading: heading[i],
            direction: u[i],
            d_position: dp[i],
            d_heading: d_heading[i].into(),
        });
        match self.frame {
            BodyFrame::Link1 => link1,
            BodyFrame::Middle => {
                // Re-express in the frame h = (p2, α1): q = Rot(−α1)(p − p2), ψ = heading − α1,
                // ∂q/∂α_j = Rot(−α1)(∂p/∂α_j − ∂p2/∂α_j) − (∂α1/∂α_j) perp(q).
                let frame = link1[1];
                let (c, s) = (frame.direction[0], frame.direction[1]);
                let rot_t = SMatrix::<T, 2, 2>::new(c, s, -s, c);
                link1.map(|l| {
                    let q = rot_t * (l.position - frame.position);
                    let mut dq = rot_t * (l.d_position - frame.d_position);
                    for j in 0..2 {
                        let corr = perp(&q) * T::cst(frame.d_heading[j]);
                        let mut col = dq.column_mut(j);
                        col -= corr;
                    }
                    Body {
                        position: q,
                        heading: l.heading - frame.heading,
                        direction: rot_t * l.direction,
                        d_position: dq,
                        d_heading: l.d_heading - frame.d_heading,
                    }
                })
            }
        }
    }
}

impl RigidBodies<3, 2> for WheeledChain {
    /// The links, with their masses at the link centres.
    fn bodies<T: Scalar>(&self, b: &SVector<T, 2>) -> [Body<T, 2>; 3] {
        self.links(b)
    }
}

impl PfaffianSystem<2> for WheeledChain {
    /// Row `i`: the velocity of wheel `i` perpendicular to its link vanishes,
    /// `n_i · (ξ_lin + ξθ perp(p_i) + ∂p_i/∂b ḃ) = 0` with `n_i = (−sin ψ_i, cos ψ_i)`.
    ///
    /// In the link-1 frame, with `u_i` the unit vector along link `i`, the rows reduce to
    /// `[−sin ψ_i, cos ψ_i, u_i · p_i | u_i · ∂p_i/∂α1, u_i · ∂p_i/∂α2]` (since
    /// `n · perp(v) = u · v`); the middle-link frame follows by the change of body frame
    /// [`change_frame`](crate::connection::pfaffian::change_frame).
    #[inline]
    fn pfaffian<T: Scalar>(&self, b: &SVector<T, 2>) -> (SMatrix<T, 3, 3>, SMatrix<T, 3, 2>) {
        let [r1, r2, r3] = self.lengths.map(|r| T::cst(r / self.scale));
        let half = T::cst(0.5);
        let (s1, c1) = b[0].sincos();
        let (s2, c2) = b[1].sincos();
        let (s12, c12) = (s1 * c2 + c1 * s2, c1 * c2 - s1 * s2);
        let (o, l) = (T::zero(), T::one());
        // u2 · p2, u3 · p3 (p2 = R1/2 u1 + R2/2 u2, p3 = p2 + R2/2 u2 + R3/2 u3)
        let u2p2 = half * (r1 * c1 + r2);
        let u3p3 = half * (r1 * c12 + r2 * c2) + half * r2 * c2 + half * r3;
        let wx = SMatrix::<T, 3, 3>::new(o, l, o, -s1, c1, u2p2, -s12, c12, u3p3);
        // u2 · ∂p2 = (R2/2, 0); u3 · ∂p3 = (R2 cos α2 + R3/2, R3/2)
        let wb = SMatrix::<T, 3, 2>::new(o, o, half * r2, o, r2 * c2 + half * r3, half * r3);
        match self.frame {
            BodyFrame::Link1 => (wx, wb),
            BodyFrame::Middle => {
                // h = (p2, α1) in the link-1 frame; J_h = h⁻¹ ∂h/∂b = [[0, 0], [R2/2, 0], [1, 0]].
                let p2 = [half * (r1 + r2 * c1), half * r2 * s1];
                let jh = SMatrix::<T, 3, 2>::new(o, o, half * r2, o, l, o);
                crate::connection::pfaffian::change_frame(&wx, &wb, &crate::lie::Pose::new(p2[0], p2[1], b[0]), &jh)
            }
        }
    }

    fn length_scale(&self) -> f64 {
        self.scale
    }

    fn singularity_reason(&self) -> &'static str {
        "the three wheel axles meet in a point or are parallel (α1 = α2 for equal links, or α = ±π)"
    }
}
